"""The study files: sensitivity, calibration and tuning, typed and checked.

A study file is YAML, validated like a scenario or a sweep: unknown keys, wrong types and
broken rules are a :class:`StudyError` naming the file, the line and the field path
(``study.yaml:12 parameters.vehicle.suspension.K6.range: ...``). What a study's parameters
do to its scenarios (every sample, every trial value) is checked when the study is loaded,
by :mod:`monorail_sim.study.sensitivity`, :mod:`~monorail_sim.study.calibration` and
:mod:`~monorail_sim.study.tuning`, before anything runs.

Metrics are named as in ``summary.json`` (:data:`monorail_sim.metrics.METRICS`): a scalar
metric by its name, one value of a per-wheel, per-damper or per-bogie metric as
``name[key]`` (``nsd_ptp[mr_front_lateral]``), and a per-key metric without a key is its
largest value over the keys (``nsd_ptp``: the damper nearest its travel limit). The full
model's maximum curving speed (:mod:`monorail_sim.study.curving`) is the metric
``{max_speed: {radius, cant, preload}}``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Literal

from pydantic import ValidationInfo, field_validator, model_validator
from pydantic_core import PydanticCustomError

from monorail_sim.scenario import ScenarioError, parse_path
from monorail_sim.scenario.base import StrictModel, existing_file, quantity, rule_error
from monorail_sim.yaml_lines import LineMap
from monorail_sim.scenario.schema import SHIPPED_DAMPER, SHIPPED_VEHICLE, check_file_name
from monorail_sim.study.parameters import split

# a metric name, with an optional [key] of a per-wheel, per-damper or per-bogie metric
_METRIC = re.compile(r"^([a-z0-9_]+)(?:\[([^\[\]]+)\])?$")


class StudyError(ScenarioError):
    """A study file that cannot be run, located by file, line and field path."""


def _check_paths(mapping: dict) -> dict:
    """Every key of ``mapping`` is a field path (a rule error at the key otherwise)."""
    for key in mapping:
        try:
            parse_path(key)
        except ValueError as exc:
            raise rule_error(str(exc), (key,)) from None
    return mapping


def _at(index, check, value) -> None:
    """``check(value)``, its rule error moved to ``index`` of the list being validated."""
    try:
        check(value)
    except PydanticCustomError as exc:
        raise rule_error(exc.message(), (index,)) from None


def metric_unit(name: str) -> str:
    """Unit of a metric of :data:`monorail_sim.metrics.METRICS` (``m/s`` for max_speed)."""
    from monorail_sim.metrics import METRICS

    base = _METRIC.match(name)
    units = {m.name: m.unit for m in METRICS}
    return units[base.group(1)] if base and base.group(1) in units else "-"


def check_metric(name: str) -> str:
    """A metric name the runs' summaries carry, or a rule error listing them."""
    from monorail_sim.metrics import METRICS

    match = _METRIC.match(name)
    names = [m.name for m in METRICS]
    if match is None or match.group(1) not in names:
        raise rule_error(f"unknown metric {name!r}; metrics: {', '.join(names)}, or "
                         "{max_speed: {radius, cant, preload}}")
    per = {m.name: m.per for m in METRICS}[match.group(1)]
    if match.group(2) and not per:
        raise rule_error(f"{match.group(1)} is one number per run, not per key: drop"
                         f" [{match.group(2)}]")
    return name


class MaxSpeedCase(StrictModel):
    """The full model's maximum curving speed on one curve (Table 2.5's layout)."""

    radius: float = quantity("Radius of the circle.", "m", gt=0)
    cant: float = quantity("Superelevation ratio of the circle.", "-", ge=0, le=0.12)
    preload: float = quantity("Preload of the guide and stabilizing tires.", "N", 13000.0,
                              gt=0)

    @property
    def label(self) -> str:
        """``max_speed[R50/5%/13kN]``: the metric's column name."""
        return (f"max_speed[R{self.radius:g}/{100 * self.cant:g}%/"
                f"{self.preload / 1000:g}kN]")


class MaxSpeedMetric(StrictModel):
    """``{max_speed: {radius, cant, preload}}``."""

    max_speed: MaxSpeedCase = quantity("The curve.", "")


def metric_label(metric: str | MaxSpeedMetric) -> str:
    """The column name of a metric: its name, or ``max_speed[...]``."""
    return metric if isinstance(metric, str) else metric.max_speed.label


class Ranged(StrictModel):
    """A parameter a study varies or frees: its range and why."""

    range: list[float] = quantity("Lowest and highest value, in the parameter's unit.", "",
                                  min_length=2, max_length=2)
    reason: str = quantity("Why this range: its source or the physical bounds.", "",
                           min_length=1)
    log: bool = quantity("Sample, search and step the range on a log scale (a gain over"
                         " decades); both ends > 0.", "", False)

    @field_validator("range")
    @classmethod
    def _ordered(cls, pair: list[float]) -> list[float]:
        if not pair[0] < pair[1]:
            raise rule_error(f"must be [low, high] with low < high, got {pair}")
        return [float(v) for v in pair]

    @model_validator(mode="after")
    def _positive_on_log(self) -> Ranged:
        if self.log and self.range[0] <= 0:
            raise rule_error(f"a log range needs low > 0, got {self.range[0]:g}", ("range",))
        return self

    def at(self, z: float) -> float:
        """The value at the share ``z`` of the range (0 low, 1 high; log scale if log)."""
        low, high = self.range
        return low * (high / low) ** z if self.log else low + z * (high - low)

    def share(self, value: float) -> float:
        """Where ``value`` lies in the range (the inverse of :meth:`at`)."""
        low, high = self.range
        if self.log:
            return math.log(value / low) / math.log(high / low)
        return (value - low) / (high - low)


class _Study(StrictModel):
    """Fields every study file has."""

    name: str | None = quantity("Name of the study; default: the file's stem.", "", None,
                                min_length=1)
    description: str = quantity("Free text describing the study.", "", "")

    @field_validator("name")
    @classmethod
    def _plain_name(cls, name: str | None) -> str | None:
        return None if name is None else check_file_name(name)


class SensitivitySpec(_Study):
    """A sensitivity study: parameters with ranges, metrics, a SALib method."""

    base: Path | None = quantity(
        "Base scenario file, relative to the study file; needed for scenario metrics.", "",
        None, strict=False)
    fixed: dict[str, Any] = quantity("Scenario field changes applied to every run.", "",
                                     default_factory=dict, alias="set")
    duration: float | None = quantity("Recorded time of every run (default the base's).",
                                      "s", None, gt=0)
    method: Literal["morris", "sobol"] = quantity(
        "morris (elementary effects: mu*, sigma) or sobol (Saltelli: S1, ST), from SALib.", "")
    samples: int = quantity(
        "morris: trajectories r (r (D + 1) runs); sobol: base sample N, a power of 2"
        " (N (D + 2) runs, N (2 D + 2) with second_order).", "", ge=2)
    levels: int = quantity("morris: levels of the grid each parameter takes.", "", 4, ge=2)
    second_order: bool = quantity("sobol: also the second-order indices S2.", "", False)
    seed: int = quantity("Seed of the sampler and of the bootstrap of the intervals.", "", 0,
                         ge=0)
    tolerance: float = quantity("max_speed metrics: root tolerance of the speed.", "m/s",
                                0.02, gt=0, le=0.05)
    parameters: dict[str, Ranged] = quantity(
        "Parameter path (a scenario field, or vehicle.<entry>, dampers.params.<entry>) ->"
        " {range, reason}.", "", min_length=1)
    metrics: list[str | MaxSpeedMetric] = quantity(
        "Metrics of the runs' summaries, or {max_speed: {radius, cant, preload}}.", "",
        min_length=1)

    @field_validator("base")
    @classmethod
    def _base(cls, path: Path | None, info: ValidationInfo) -> Path | None:
        return None if path is None else existing_file(path, info)

    @field_validator("fixed", "parameters")
    @classmethod
    def _paths(cls, mapping: dict) -> dict:
        return _check_paths(mapping)

    @field_validator("metrics")
    @classmethod
    def _metrics(cls, metrics: list) -> list:
        seen: dict[str, int] = {}
        for index, metric in enumerate(metrics):
            if isinstance(metric, str):
                _at(index, check_metric, metric)
            label = metric_label(metric)
            if label in seen:
                raise rule_error(f"{label} is also metric {seen[label]}", (index,))
            seen[label] = index
        return metrics

    @model_validator(mode="after")
    def _consistent(self) -> SensitivitySpec:
        if self.base is None:
            for index, metric in enumerate(self.metrics):
                if isinstance(metric, str):
                    raise rule_error(f"{metric} is a metric of a scenario's run: give base",
                                     ("metrics", index))
            for key in self.fixed:
                raise rule_error("changes a base scenario: give base", ("set", key))
        if self.method == "sobol" and self.samples & (self.samples - 1):
            raise rule_error("must be a power of 2 for sobol (Saltelli's sequence: 8, 16, 32"
                             f", ...), got {self.samples}", ("samples",))
        for key in self.parameters:
            if key in self.fixed:
                raise rule_error(f"{key} is also given under set; give it in one place",
                                 ("parameters", key))
        return self

    @property
    def scenario_metrics(self) -> list[str]:
        """The metrics of a scenario's run."""
        return [m for m in self.metrics if isinstance(m, str)]

    @property
    def speed_cases(self) -> list[MaxSpeedCase]:
        """The maximum-speed metrics' curves."""
        return [m.max_speed for m in self.metrics if not isinstance(m, str)]


class Target(StrictModel):
    """One value the calibrated model must reproduce, and where it comes from."""

    max_speed: MaxSpeedCase | None = quantity("A maximum curving speed: the curve.", "", None)
    scenario: Path | None = quantity("A metric's scenario file, relative to the study file.",
                                     "", None, strict=False)
    metric: str | None = quantity("The metric of the scenario's run.", "", None)
    value: float = quantity("The reference value, in the metric's unit.", "")
    unit: str = quantity("Unit of value: m/s for a speed, the metric's own otherwise.", "")
    source: str = quantity("Where the value comes from.", "", min_length=1)

    @field_validator("scenario")
    @classmethod
    def _scenario(cls, path: Path | None, info: ValidationInfo) -> Path | None:
        return None if path is None else existing_file(path, info)

    @field_validator("metric")
    @classmethod
    def _metric(cls, name: str | None) -> str | None:
        return None if name is None else check_metric(name)

    @model_validator(mode="after")
    def _one_kind(self) -> Target:
        if (self.max_speed is None) == (self.metric is None):
            raise rule_error("give max_speed, or scenario and metric (one of the two)")
        if self.metric is not None and self.scenario is None:
            raise rule_error("the metric's scenario is missing", ("scenario",))
        if self.max_speed is not None and self.scenario is not None:
            raise rule_error("a max_speed target runs its own route: drop scenario",
                             ("scenario",))
        unit = "m/s" if self.max_speed is not None else metric_unit(self.metric)
        if self.unit != unit:
            raise rule_error(f"must be {unit!r} (the unit of {self.label}), got {self.unit!r}",
                             ("unit",))
        if self.value == 0 or not math.isfinite(self.value):
            raise rule_error("must be a finite number other than 0 (the error is relative)",
                             ("value",))
        return self

    @property
    def label(self) -> str:
        """``max_speed[R50/5%/13kN]`` or ``<scenario stem>:<metric>``."""
        if self.max_speed is not None:
            return self.max_speed.label
        return f"{self.scenario.stem}:{self.metric}"


class CalibrationSpec(_Study):
    """A calibration: targets with sources, free estimated parameters with bounds."""

    vehicle: Path = quantity("Vehicle parameter file to calibrate, relative to the study"
                             " file; default the shipped one.", "", SHIPPED_VEHICLE,
                             strict=False)
    damper_params: Path = quantity("MR damper parameter file (dampers.params.<entry>);"
                                   " default the shipped one.", "", SHIPPED_DAMPER,
                                   strict=False)
    targets: list[Target] = quantity("The reference values.", "", min_length=1)
    free: dict[str, Ranged] = quantity(
        "Freed entries (vehicle.<entry> or dampers.params.<entry>, estimates only) ->"
        " {range, reason}.", "", min_length=1)
    loss: Literal["linear", "soft_l1", "huber", "cauchy", "arctan"] = quantity(
        "Loss of scipy.optimize.least_squares on the relative errors (linear: least"
        " squares).", "", "linear")
    max_evaluations: int = quantity("Most objective evaluations (each runs every target).",
                                    "", 40, ge=1)
    tolerance: float = quantity("Maximum-speed targets: root tolerance of the speed.", "m/s",
                                0.01, gt=0, le=0.05)
    output: str | None = quantity("File name of the calibrated vehicle file written into the"
                                  " output folder; default <name>.yaml.", "", None,
                                  min_length=1)

    @field_validator("vehicle", "damper_params")
    @classmethod
    def _files(cls, path: Path, info: ValidationInfo) -> Path:
        return existing_file(path, info)

    @field_validator("output")
    @classmethod
    def _output(cls, name: str | None) -> str | None:
        return None if name is None else check_file_name(name)

    @field_validator("free")
    @classmethod
    def _entries(cls, free: dict) -> dict:
        for key in free:
            if split(key)[0] is None:
                raise rule_error("calibrate frees parameter-file entries: vehicle.<entry>"
                                 f" or dampers.params.<entry>, got {key!r}", (key,))
        return free

    @model_validator(mode="after")
    def _unique(self) -> CalibrationSpec:
        seen: dict[str, int] = {}
        for index, target in enumerate(self.targets):
            if target.label in seen:
                raise rule_error(f"{target.label} is also target {seen[target.label]}",
                                 ("targets", index))
            seen[target.label] = index
        return self


class Constraint(StrictModel):
    """``metric <= value`` or ``metric >= value``."""

    metric: str
    op: Literal["<=", ">="]
    value: float

    @property
    def text(self) -> str:
        """The constraint as written."""
        return f"{self.metric} {self.op} {self.value:g}"


_CONSTRAINT = re.compile(r"^\s*(\S+)\s*(<=|>=)\s*(\S+)\s*$")


def parse_constraint(text: str) -> Constraint:
    """``"nsd_ptp <= 1"`` as a Constraint (a rule error if it is not of that form)."""
    match = _CONSTRAINT.match(text) if isinstance(text, str) else None
    if match is None:
        raise rule_error(f"must read 'metric <= value' or 'metric >= value', got {text!r}")
    try:
        value = float(match.group(3))
    except ValueError:
        raise rule_error(f"the bound must be a number, got {match.group(3)!r}") from None
    if not math.isfinite(value):
        raise rule_error(f"the bound must be finite, got {value}")
    metric = match.group(1)
    check_metric(metric)
    return Constraint(metric=metric, op=match.group(2), value=value)


class TuneSpec(_Study):
    """A tuning: a controller's parameters optimised for a metric under constraints."""

    base: Path = quantity("Scenario file the controller is tuned on, relative to the study"
                          " file.", "", strict=False)
    controller: str = quantity("The controller plugin to tune (its defaults are the"
                               " start).", "")
    params: dict[str, Ranged] = quantity("Controller parameter -> {range, reason}.", "",
                                       min_length=1)
    objective: str = quantity("Metric to minimise.", "")
    constraints: list[str] = quantity(
        "Constraints 'metric <= value' or 'metric >= value' on the runs' metrics.", "",
        default_factory=list)
    models: list[Literal["reduced", "full"]] = quantity(
        "Models, in order: the first is optimised, every one is verified.", "",
        default_factory=lambda: ["reduced", "full"], min_length=1)
    max_evaluations: int = quantity("About the most runs of the search (whole generations of"
                                    " the differential evolution).", "", 60, ge=2)
    seed: int = quantity("Seed of the differential evolution.", "", 0, ge=0)

    @field_validator("base")
    @classmethod
    def _base(cls, path: Path, info: ValidationInfo) -> Path:
        return existing_file(path, info)

    @field_validator("objective")
    @classmethod
    def _objective(cls, name: str) -> str:
        return check_metric(name)

    @field_validator("constraints")
    @classmethod
    def _constraints(cls, items: list[str]) -> list[str]:
        for index, text in enumerate(items):
            _at(index, parse_constraint, text)
        return items

    @property
    def parsed_constraints(self) -> list[Constraint]:
        """The constraints as data."""
        return [parse_constraint(c) for c in self.constraints]


def read(path, kind: type[StrictModel]) -> tuple[StrictModel, LineMap, str]:
    """Read and validate a study file: ``(spec, lines, file name)``.

    Raises
    ------
    StudyError
        The file cannot be read or parsed, or a field breaks the schema.
    """
    file = str(path)
    try:
        text = Path(file).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        missing = isinstance(exc, FileNotFoundError)
        raise StudyError(file, None, "", "file not found" if missing else
                         f"cannot read the file ({exc})") from None
    return reads(text, kind, file)


def reads(text: str, kind: type[StrictModel], file: str = "<string>"):
    """Validate the study of YAML text (see :func:`read`); paths resolve against the file's
    folder (the working folder for ``<string>``)."""
    from monorail_sim.scenario.document import read_spec

    spec, lines = read_spec(text, file, kind, StudyError, "study fields")
    return spec, lines, file


def stem(file: str) -> str:
    """A study's default name: its file's stem."""
    return "study" if file.startswith("<") else Path(file).stem


__all__ = ["CalibrationSpec", "Constraint", "MaxSpeedCase", "Ranged",
           "SensitivitySpec", "StudyError", "Target", "TuneSpec", "check_metric",
           "metric_label", "metric_unit", "parse_constraint", "read", "reads", "stem"]
