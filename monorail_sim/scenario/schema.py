"""The scenario schema: every field of a scenario YAML file, typed and checked.

Field units are SI and stated in each field's description (see ``schema_reference``).
Design-rule findings (thesis eq. 2.15, 2.18, and how transitions are placed) are warnings
(:class:`ScenarioWarning`) or, with ``track.strict: true``, errors.
"""

from __future__ import annotations

import functools
import math
import re
import warnings
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar, Literal

from pydantic import PrivateAttr, ValidationInfo, field_validator, model_validator

from monorail_sim import registry
from monorail_sim.scenario.base import (StrictModel, check_finite, existing_file, quantity,
                                        rule_error)
from monorail_sim.scenario.errors import ScenarioWarning, format_path
from monorail_sim.scenario.road import STAGES, Road
from monorail_sim.scenario.roughness import RoughnessSpec
from monorail_sim.scenario.track import Track, geometry_findings

# The vehicle parameter file shipped with the package (monorail_sim/params/vehicle.yaml).
SHIPPED_VEHICLE = Path(str(resources.files("monorail_sim").joinpath("params", "vehicle.yaml")))
# The MR damper parameter file shipped with the package (monorail_sim/params/mr_damper.yaml).
SHIPPED_DAMPER = Path(str(resources.files("monorail_sim").joinpath("params", "mr_damper.yaml")))
# The aerodynamic coefficient table shipped with the package (monorail_sim/params/aero.yaml).
SHIPPED_AERO = Path(str(resources.files("monorail_sim").joinpath("params", "aero.yaml")))
# The quarter-car rig's parameter file (monorail_sim/params/quarter_car.yaml, Table 5.1).
SHIPPED_QUARTER_CAR = Path(str(resources.files("monorail_sim").joinpath("params",
                                                                         "quarter_car.yaml")))
REGIONS = ("straight", "transition", "circular")
# Largest pre-compression preload / K of the guide and stabilizing tires, as a share of their
# radius. estimate: a 730 mm tire on a 20-inch rim has a 111 mm section, a quarter of its
# radius is 91 mm, where a pneumatic tire is near its rim; the thesis's 9.75 kN is 30 mm
# (0.08 of the radius), Table 2.5's 13 kN 40 mm: the bound is 29.7 kN with the shipped file.
MAX_PRECOMPRESSION = 0.25
# Longest scenario name [bytes]: the file-name limit of ext4, APFS and NTFS.
MAX_NAME_BYTES = 255
# Physics steps a run may take, settling included: the co-simulation keeps every recorded
# step in memory (2.9 kB a step with the flagship's 364 channels: 2.9 GB at the bound) and
# makes about 13 000 steps a second recording them (the flagship with BLF: 39 333 steps in
# 3.0 s), so the bound is some 80 s of wall time, 25 times the flagship run.
MAX_PHYSICS_STEPS = 1_000_000
# Relative tolerance on "whole multiple" of the physics step (float round-off of 1/rate).
_MULTIPLE_RTOL = 1e-9


def _check_parameter_file(path: Path, model: str) -> None:
    """The ``vehicle`` file must read as the model's parameters (vehicle or quarter car)."""
    try:
        _parameters(path, model)
    except ValueError as exc:  # ParameterError: file:line key: message
        raise rule_error(f"not a {'quarter-car' if model == 'quarter_car' else 'vehicle'}"
                         f" parameter file: {exc}", ("vehicle",)) from None


def _parameters(path: Path, model: str):
    """The parameters in ``path`` read as the model's (read once per file version)."""
    return _read_parameters(path, path.stat().st_mtime_ns, model == "quarter_car")


@functools.lru_cache(maxsize=16)
def _read_parameters(path: Path, mtime_ns: int, quarter_car: bool):
    # imported here: the readers pull in numpy, not needed for the rest of the schema
    if quarter_car:
        from monorail_sim.quarter_car.params import load_quarter_car

        return load_quarter_car(path)
    from monorail_sim.vehicle.params import load_params

    return load_params(path)


def _damper_parameters(path: Path):
    """The MR damper parameters in ``path`` (read once per file version)."""
    return _read_damper_parameters(path, path.stat().st_mtime_ns)


@functools.lru_cache(maxsize=16)
def _read_damper_parameters(path: Path, mtime_ns: int):
    from monorail_sim.dampers import load_params  # numpy, not needed for the rest

    return load_params(path)


def _plugin_error(exc: Exception, what: str, at: tuple, params: dict):
    """A plugin's refusal of its parameters, pointed at the parameter it names."""
    text = str(exc)
    head, sep, rest = text.partition(": ")
    key = head.rsplit(".", 1)[-1]
    unknown = re.search(r"unknown parameter\(s\) ([^;,\s]+)", text)
    if sep and key in params:
        return rule_error(f"{rest} ({what})", (*at, "params", key))
    if unknown and unknown.group(1) in params:
        return rule_error(f"{text[unknown.start():]} ({what})",
                          (*at, "params", unknown.group(1)))
    return rule_error(f"{what}: {text}", at)


def check_file_name(name: str) -> str:
    """A name that is used as a folder name must stay inside its parent folder."""
    control = any(ord(c) < 32 for c in name)
    if "/" in name or "\\" in name or name in (".", "..") or control:
        raise rule_error("must be a plain file name (it names the output folder runs/<name>):"
                         " no '/' or '\\', no control characters, not '.' or '..';"
                         f" got {name!r}")
    if len(name.encode()) > MAX_NAME_BYTES:
        raise rule_error(f"must be at most {MAX_NAME_BYTES} bytes (a file name), got"
                         f" {len(name.encode())}")
    return name


class _PluginSpec(StrictModel):
    """An installed plugin, named by the field ``KEY``, and its ``params``.

    A bare name stands for ``{KEY: name}``; the name must be installed in the entry-point
    group ``GROUP`` and the parameters finite.
    """

    KEY: ClassVar[str]
    GROUP: ClassVar[str]
    KIND: ClassVar[str]

    @model_validator(mode="before")
    @classmethod
    def _shorthand(cls, data: Any) -> Any:
        return {cls.KEY: data} if isinstance(data, str) else data

    @model_validator(mode="after")
    def _installed(self) -> _PluginSpec:
        name = getattr(self, self.KEY)
        installed = registry.names(self.GROUP)
        if name not in installed:
            raise rule_error(f"unknown {self.KIND} {name!r}; installed: {', '.join(installed)}",
                             (self.KEY,))
        return self

    @field_validator("params", check_fields=False)
    @classmethod
    def _finite(cls, params: dict[str, Any]) -> dict[str, Any]:
        check_finite(params)
        return params


class TireSpec(_PluginSpec):
    """Tire model of one group: a plugin name and its parameters."""

    KEY, GROUP, KIND = "model", registry.TIRE_MODELS, "tire model"

    model: str = quantity("Tire model plugin (entry point `monorail_sim.tire_models`).", "")
    params: dict[str, Any] = quantity(
        "Parameters passed to the tire model, in its own SI units.", "", default_factory=dict
    )


class TiresSpec(StrictModel):
    """Tire model per group: a plugin name or {model, params}."""

    running: TireSpec = quantity(
        "Running tires (vertical load, traction).",
        "",
        default_factory=lambda: TireSpec(model="fiala"),
    )
    guide: TireSpec = quantity(
        "Guide tires (upper sides of the beam).",
        "",
        default_factory=lambda: TireSpec(model="linear"),
    )
    stabilizing: TireSpec = quantity(
        "Stabilizing tires (lower sides of the beam).",
        "",
        default_factory=lambda: TireSpec(model="linear"),
    )


class ControllerSpec(_PluginSpec):
    """Damper controller: an installed plugin and its parameters."""

    KEY, GROUP, KIND = "name", registry.CONTROLLERS, "controller"

    name: str = quantity("Controller plugin (entry point `monorail_sim.controllers`).", "")
    params: dict[str, Any] = quantity(
        "Parameters passed to the controller, in its own SI units.", "", default_factory=dict
    )


class GustSpec(StrictModel):
    """A gust on top of the mean wind."""

    profile: Literal["chinese_hat"] = quantity(
        "Gust time history: the EN 14067-6 'Chinese hat'.", "", "chinese_hat"
    )
    peak_speed: float = quantity(
        "Wind speed at the top of the gust (not the increment); > wind.speed.", "m/s", gt=0
    )
    start: float = quantity("Run time at which the gust begins (t = 0 after settling).", "s", ge=0)
    duration: float = quantity("Duration of the gust, rise to fall.", "s", gt=0)


class WindSpec(StrictModel):
    """Crosswind: mean speed and direction, and an optional gust."""

    speed: float = quantity("Mean wind speed over the ground.", "m/s", 0.0, ge=0)
    direction_deg: float = quantity(
        "Direction the wind blows FROM, measured from the direction of travel (local track x),"
        " counter-clockwise seen from above: 0 head wind, 90 from the left, 180 tail wind,"
        " 270 from the right. It turns with the track.",
        "deg",
        90.0,
        ge=0,
        lt=360,
    )
    gust: GustSpec | None = quantity("Optional gust; none by default.", "", None)
    coefficients: Path = quantity(
        "Aerodynamic coefficient table over the yaw angle (layout of the shipped file),"
        " relative to the scenario file; default: the shipped monorail_sim/params/aero.yaml,"
        " thesis Table 6.2's single row at 40 deg, used at every angle with a warning.",
        "", SHIPPED_AERO, strict=False)

    @field_validator("coefficients")
    @classmethod
    def _table_reads(cls, path: Path, info: ValidationInfo) -> Path:
        # imported here: the table reader pulls in numpy, not needed to read a scenario
        from monorail_sim.wind import AeroTableError, load_aero_table

        path = existing_file(path, info)
        try:
            load_aero_table(path)
        except AeroTableError as exc:
            raise rule_error(str(exc)) from None
        return path

    @model_validator(mode="after")
    def _gust_above_mean(self) -> WindSpec:
        if self.gust is not None and self.gust.peak_speed <= self.speed:
            raise rule_error(
                f"must exceed the mean wind speed {self.speed!r} m/s, got {self.gust.peak_speed!r}",
                ("gust", "peak_speed"),
            )
        return self


class DampersSpec(StrictModel):
    """The six MR dampers (per bogie vertical right, lateral, vertical left, eq. 2.50)."""

    model: Literal["lugre", "bouc_wen"] = quantity(
        "Damper model: the modified LuGre model of eq. 2.6-2.7 (Table 2.1) or Spencer's"
        " Bouc-Wen model.", "", "lugre")
    params: Path = quantity(
        "Damper parameter file, relative to the scenario file; default: the shipped"
        " monorail_sim/params/mr_damper.yaml (scaled mid-size damper, V_max 2 V).",
        "", SHIPPED_DAMPER, strict=False)
    force_scale: float | None = quantity(
        "Force scale of the damper, overriding the parameter file's force_scale; default: the"
        " file's (10, the monorail's damper) on the vehicle, 1 (the lab damper of Table 2.1"
        " as on the rig) on the quarter car.", "-", None, gt=0)

    @field_validator("params")
    @classmethod
    def _params_read(cls, path: Path, info: ValidationInfo) -> Path:
        path = existing_file(path, info)
        try:
            _damper_parameters(path)
        except ValueError as exc:  # ParameterError: file:line key: message
            raise rule_error(f"not an MR damper parameter file: {exc}") from None
        return path


class SensorsSpec(StrictModel):
    """What the controller's sensors give it."""

    rate: float = quantity(
        "Sample rate of the measurements and the controller; its period must be a whole"
        " multiple of physics_step.",
        "Hz",
        1000.0,
        gt=0,
    )
    noise: Literal["none", "thesis_eq3_6"] = quantity(
        "Measurement noise model: none, or the thesis eq. 3.6 sensor noise.", "", "none"
    )


class OutputsSpec(StrictModel):
    """Which recordings a run writes."""

    mcap: bool = quantity("Write run.mcap (Foxglove).", "", True)
    rerun: bool = quantity("Write run.rrd (Rerun).", "", True)
    pose_rate: float = quantity(
        "Rate at which body poses are recorded; its period must be a whole multiple of"
        " physics_step.",
        "Hz",
        50.0,
        gt=0,
    )


class MetricsSpec(StrictModel):
    """Where the run's metrics are evaluated."""

    region: Any = quantity(
        "straight, transition or circular (every segment of that type), or [s_start, s_end]"
        " in m; default: the whole route. Quarter car: a road stage (random, ramp, bump) or"
        " [t_start, t_end] in s.",
        "m",
        None,
        label="straight | transition | circular | [s_start, s_end]",
    )

    @field_validator("region", mode="plain")
    @classmethod
    def _region(cls, value: Any) -> Any:
        if value is None or value in REGIONS + STAGES:
            return value
        numbers = isinstance(value, list) and len(value) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
        )
        if not numbers:
            raise rule_error(
                f"must be one of: {', '.join(REGIONS)}, or [s_start, s_end] in m (quarter car:"
                f" {', '.join(STAGES)} or [t_start, t_end] in s); got {value!r}"
            )
        start, end = (float(v) for v in value)
        if not (math.isfinite(start) and math.isfinite(end)) or not 0 <= start < end:
            raise rule_error(f"must be [start, end] with 0 <= start < end, got {value!r}")
        return [start, end]


class Scenario(StrictModel):
    """One run: the fields every model has.

    A scenario file is validated as the class of its ``model`` (:func:`scenario_class`):
    :class:`FullScenario`, :class:`ReducedScenario` or :class:`QuarterCarScenario`. A field
    another model has and this one has not is refused, naming the model.
    """

    name: str = quantity(
        "Name of the scenario: a plain file name (it names the output folder runs/<name>).",
        "", min_length=1)
    description: str = quantity("Free text describing the scenario.", "", "")
    vehicle: Path = quantity(
        "Vehicle parameter file, relative to the scenario file; default: the shipped"
        " monorail_sim/params/vehicle.yaml (quarter car: monorail_sim/params/quarter_car.yaml,"
        " Table 5.1).",
        "",
        SHIPPED_VEHICLE,
        strict=False,
    )
    model: Literal["full", "reduced", "quarter_car"] = quantity(
        "Vehicle model: full 38-DOF MuJoCo, reduced 15-DOF linear (eq. 2.25-2.51) or quarter car"
        " (chapter 5).",
        "",
        "full",
    )
    speed: float = quantity("Vehicle speed along the track (quarter car: over the road), held"
                            " constant.", "m/s", gt=0)
    controller: ControllerSpec = quantity(
        "Damper controller: a plugin name or {name, params}.",
        "",
        default_factory=lambda: ControllerSpec(name="passive"),
    )
    dampers: DampersSpec = quantity("The MR damper model and parameters.", "", default_factory=DampersSpec)
    sensors: SensorsSpec = quantity("Controller measurements.", "", default_factory=SensorsSpec)
    physics_step: float = quantity("Physics (MuJoCo) time step.", "s", 0.001, gt=0, le=0.01)
    duration: Any = quantity(
        "Recorded run time: to_end (the route's end at the scenario speed) or seconds > 0.",
        "s",
        "to_end",
        label="to_end | float > 0",
    )
    seed: int = quantity("Seed of every random draw (roughness phases, sensor noise).", "", 0, ge=0)
    outputs: OutputsSpec = quantity("Recordings.", "", default_factory=OutputsSpec)
    metrics: MetricsSpec = quantity("Where metrics are evaluated.", "", default_factory=MetricsSpec)

    _source_path: Path | None = PrivateAttr(default=None)
    _source_text: str | None = PrivateAttr(default=None)

    @property
    def source_path(self) -> Path | None:
        """The file this scenario was loaded from (None for text)."""
        return self._source_path

    @property
    def source_text(self) -> str | None:
        """The YAML text this scenario was loaded from."""
        return self._source_text

    @property
    def route_length(self) -> float:
        """Total length of the route [m] (quarter car: the road's length at ``speed``)."""
        track = getattr(self, "track", None)
        if track is None:
            return self.end_time * self.speed
        return track.length

    @property
    def end_time(self) -> float:
        """Recorded run time [s]: ``duration``, or the route's end at ``speed`` (quarter car on
        the Fig. 5.3 road: the end of its last stage)."""
        if self.duration != "to_end":
            return self.duration
        if getattr(self, "track", None) is None:
            return self.road_stages()["bump"][1]
        return self.route_length / self.speed

    def require_route(self, what: str) -> None:
        """Raise ValueError unless the scenario has a route (``what`` needs one)."""
        if getattr(self, "track", None) is None:
            where = self.source_path or self.name
            raise ValueError(f"{where}: {what} needs a route (track:); model {self.model} runs "
                             "over a road")

    def road_stages(self) -> dict[str, tuple[float, float]]:
        """Quarter car: stage name -> (t_start, t_end) [s] of the road (one ``random`` stage
        on an ISO 8608 road)."""
        road = getattr(self, "road", None)
        if road is None:
            raise ValueError("road_stages: not a quarter-car scenario")
        if road.profile == "iso8608":
            return {"random": (0.0, float(self.duration))}
        from monorail_sim.quarter_car.params import stage_times

        return stage_times(_parameters(self.vehicle, self.model))

    @model_validator(mode="before")
    @classmethod
    def _quarter_car_parameters(cls, data: Any) -> Any:
        if isinstance(data, dict) and data.get("model") == "quarter_car" and "vehicle" not in data:
            return {**data, "vehicle": SHIPPED_QUARTER_CAR}
        return data

    @field_validator("name")
    @classmethod
    def _plain_name(cls, name: str) -> str:
        return check_file_name(name)

    @field_validator("vehicle")
    @classmethod
    def _vehicle_exists(cls, path: Path, info: ValidationInfo) -> Path:
        return existing_file(path, info)

    @field_validator("duration", mode="plain")
    @classmethod
    def _duration(cls, value: Any) -> Any:
        if value == "to_end":
            return value
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise rule_error(f"must be 'to_end' or a number of seconds > 0, got {value!r}")
        if not math.isfinite(value):
            raise rule_error(f"must be finite, got {value!r}")
        if value <= 0:
            raise rule_error(f"must be > 0 s or 'to_end', got {value!r}")
        return float(value)

    @model_validator(mode="before")
    @classmethod
    def _fields_of_the_model(cls, data: Any) -> Any:
        """A field of another model, or a section this one needs, named with the model."""
        if not isinstance(data, dict) or cls is Scenario:
            return data
        for key in data:
            if key not in cls.model_fields and key in _MODEL_FIELDS:
                raise rule_error(cls.UNUSED.get(key, f"not used by model {cls.MODEL}"
                                                     f" ({cls.UNUSED_WHY})"), (key,))
        for key in cls.REQUIRED:
            if data.get(key) is None:
                raise rule_error(f"required for model {cls.MODEL}", (key,))
        return data

    @model_validator(mode="after")
    def _consistent(self, info: ValidationInfo) -> Scenario:
        _check_parameter_file(self.vehicle, self.model)
        for section, name in (("sensors", "rate"), ("outputs", "pose_rate")):
            rate = getattr(getattr(self, section), name)
            # point at the rate if the file gives it, else at physics_step if given
            given = section in self.model_fields_set and (
                name in getattr(self, section).model_fields_set)
            step_given = "physics_step" in self.model_fields_set
            at = ("physics_step",) if step_given and not given else (section, name)
            ratio = 1.0 / rate / self.physics_step
            if round(ratio) < 1 or abs(ratio - round(ratio)) > _MULTIPLE_RTOL * ratio:
                raise rule_error(
                    f"the {section}.{name} period 1/{rate:g} Hz = {1.0 / rate:.6g} s is not a"
                    f" whole multiple of physics_step {self.physics_step:g} s",
                    at,
                )
        self._check_model(info)
        self._check_steps()
        self._check_controller()
        return self

    def _check_model(self, info: ValidationInfo) -> None:
        """The checks of the model's own fields (its class's)."""

    def _check_steps(self) -> None:
        """The physics steps the run implies, settling included, must stay countable."""
        settle = getattr(self, "settle", 0.0)  # the full model's alone
        steps = (settle + self.end_time) / self.physics_step
        if steps <= MAX_PHYSICS_STEPS:
            return
        given = self.model_fields_set
        route = ("track",) if getattr(self, "track", None) is not None else ("road",)
        at = next(((f,) for f in ("physics_step", "duration", "settle")
                   if f in given and (f != "settle" or settle)), route)
        span = (f"(settle {settle:g} s + run {self.end_time:.4g} s)" if settle
                else f"(run {self.end_time:.4g} s)")
        raise rule_error(
            f"the run takes {steps:.4g} physics steps {span} / physics_step"
            f" {self.physics_step:g} s, more than the {MAX_PHYSICS_STEPS} a run may take (about"
            " 2 min and 2.9 GB of recorded steps); raise physics_step or shorten the run", at)

    def _check_controller(self) -> None:
        """The controller's parameters, checked as a run checks them."""
        # imported here: the plugins pull in numpy, not needed to read a scenario
        from monorail_sim.control import Design
        from monorail_sim.vehicle.names import MR_DAMPERS

        spec = self.controller
        what = f"controller {spec.name}"
        dampers = ("quarter_car",) if self.model == "quarter_car" else tuple(MR_DAMPERS)
        design = Design(sample_time=1.0 / self.sensors.rate, damper_names=dampers,
                        v_max=float(_damper_parameters(self.dampers.params).v_max),
                        plant="quarter_car" if self.model == "quarter_car" else "vehicle")
        try:
            registry.load(registry.CONTROLLERS, spec.name).from_config(
                dict(spec.params)).check(design)
        except (TypeError, ValueError) as exc:
            raise _plugin_error(exc, what, ("controller",), spec.params) from None

class _RouteScenario(Scenario):
    """A route and its surroundings: the full and the reduced model."""

    REQUIRED: ClassVar[tuple[str, ...]] = ("track",)
    UNUSED: ClassVar[dict[str, str]] = {
        "road": "quarter car only (model: quarter_car); the vehicle runs on track"}

    track: Track = quantity("The route: its segments and whether the design rules are errors.", "")
    roughness: RoughnessSpec | None = quantity(
        "Guideway roughness per tire group; default: smooth surfaces.", "", None
    )
    wind: WindSpec = quantity("Crosswind.", "", default_factory=WindSpec)
    preload: float = quantity(
        "Pre-pressure of the guide and stabilizing tires (thesis Table 2.4); at most what"
        " compresses them by a quarter of their radius (29.7 kN with the shipped vehicle).",
        "N", 9750.0, gt=0
    )

    def _check_model(self, info: ValidationInfo) -> None:
        self._check_route(info)

    def _check_sampling(self) -> None:
        """The roughness band must lie below the Nyquist figure of the tires' sampling."""
        rough = self.roughness
        if rough is None or all(getattr(rough, g).psd == "none"
                                for g in ("running", "guide", "stabilizing")):
            return
        spacing = self.speed * self.physics_step  # the guideway moves this far per step
        nyquist = 0.5 / spacing
        if rough.band[1] > nyquist:
            raise rule_error(
                f"n_max {rough.band[1]:g} cycles/m is above the Nyquist figure {nyquist:.4g}"
                f" cycles/m of the tires' sampling: at {self.speed:g} m/s a physics_step of"
                f" {self.physics_step:g} s samples the guideway every {spacing:g} m, and"
                " 1/(2 v dt) is the shortest wave it resolves; lower n_max or physics_step",
                ("roughness", "band", 1))

    def _check_preload(self) -> None:
        """The side tires' preload must leave them a tire (a route model's)."""
        from monorail_sim.tireset import group_params

        vehicle = _parameters(self.vehicle, self.model)
        for group in ("guide", "stabilizing"):
            stiffness = group_params(vehicle, group).radial_stiffness
            radius = getattr(vehicle.tires, group).radius
            limit = MAX_PRECOMPRESSION * radius * stiffness
            if self.preload > limit:
                raise rule_error(
                    f"must be <= {limit:.0f} N: it would compress the {group} tires by"
                    f" preload / K = {self.preload / stiffness * 1e3:.0f} mm, more than"
                    f" {MAX_PRECOMPRESSION:g} of their radius {radius:g} m", ("preload",))

    def _check_route(self, info: ValidationInfo) -> None:
        """A route model's duration, region, roughness sampling and design rules."""
        if self.duration != "to_end":
            run = self.duration * self.speed
            if run > self.route_length * (1 + 1e-9):
                raise rule_error(
                    f"{self.duration:g} s at {self.speed:g} m/s runs {run:g} m, past the route's"
                    f" end at {self.route_length:g} m",
                    ("duration",),
                )
        self._check_metrics()
        self._check_sampling()
        self._check_preload()
        self._check_rules(info)

    def _check_metrics(self) -> None:
        region = self.metrics.region
        if region in STAGES:
            raise rule_error(f"{region!r} is a quarter-car road stage; on a route use one of "
                             f"{', '.join(REGIONS)} or [s_start, s_end] in m",
                             ("metrics", "region"))
        if isinstance(region, str) and all(s.type != region for s in self.track.segments):
            raise rule_error(f"no {region} segment in track.segments", ("metrics", "region"))
        if isinstance(region, list) and region[1] > self.route_length * (1 + 1e-9):
            raise rule_error(
                f"s_end must be <= the route length {self.route_length:g} m, got {region[1]:g}",
                ("metrics", "region", 1),
            )

    def _check_rules(self, info: ValidationInfo) -> None:
        findings = geometry_findings(self.track.segments)
        for index, field, message, hard in findings:
            if hard:
                raise rule_error(message, ("track", "segments", index, field))
        findings += [(f.segment_index, f.field, f.message, False) for f in _rule_findings(self)]
        collected = (info.context or {}).get("findings")
        for index, field, message, _ in findings:
            at = ("track", "segments") + (() if index is None else (index,)) + (
                () if not field else (field,))
            if self.track.strict:
                raise rule_error(message, at)
            if collected is not None:
                collected.append((at, message))
            else:
                warnings.warn(ScenarioWarning(None, None, format_path(at), message), stacklevel=2)


class FullScenario(_RouteScenario):
    """The full 38-DOF MuJoCo vehicle."""

    MODEL: ClassVar[str] = "full"
    UNUSED_WHY: ClassVar[str] = ""

    tires: TiresSpec = quantity("Tire model per tire group.", "", default_factory=TiresSpec)
    settle: float = quantity("Settling time before t = 0, not recorded.", "s", 2.0, ge=0)

    def _check_model(self, info: ValidationInfo) -> None:
        self._check_route(info)
        self._check_tires()

    def _check_tires(self) -> None:
        """The tire models' parameters, checked as a run checks them (the full model's)."""
        from monorail_sim.tireset import GROUPS, group_params

        vehicle = _parameters(self.vehicle, self.model)
        for group in GROUPS:
            tire = getattr(self.tires, group)
            try:
                registry.load(registry.TIRE_MODELS, tire.model).from_config(
                    group_params(vehicle, group), dict(tire.params))
            except (TypeError, ValueError) as exc:
                raise _plugin_error(exc, f"tire model {tire.model}", ("tires", group),
                                    tire.params) from None


class ReducedScenario(_RouteScenario):
    """The 15-DOF reduced model (thesis Sec. 2.4)."""

    MODEL: ClassVar[str] = "reduced"
    UNUSED_WHY: ClassVar[str] = ("its tires are the vehicle file's linear ones, and it starts "
                                 "in its static equilibrium: no tire models, no settling")


class QuarterCarScenario(Scenario):
    """The quarter car over a road (thesis chapter 5)."""

    MODEL: ClassVar[str] = "quarter_car"
    UNUSED_WHY: ClassVar[str] = "it runs over road:"
    REQUIRED: ClassVar[tuple[str, ...]] = ("road",)
    UNUSED: ClassVar[dict[str, str]] = {}

    road: Road = quantity("The road under the quarter car.", "")

    def _check_model(self, info: ValidationInfo) -> None:
        self._check_road()

    def _check_road(self) -> None:
        """The quarter car's road, duration and region."""
        if self.road.profile == "iso8608" and self.duration == "to_end":
            raise rule_error("an iso8608 road has no end: give the run time in s", ("duration",))
        region = self.metrics.region
        if isinstance(region, str) and region not in self.road.stages:
            raise rule_error(f"must be a stage of the {self.road.profile} road "
                             f"({', '.join(self.road.stages)}) or [t_start, t_end] in s,"
                             f" got {region!r}", ("metrics", "region"))
        end = self.end_time
        if self.road.profile == "thesis_fig5_3" and self.duration != "to_end":
            road_end = self.road_stages()["bump"][1]
            if self.duration > road_end * (1 + 1e-9):
                raise rule_error(f"{self.duration:g} s runs past the end of the Fig. 5.3 road"
                                 f" at {road_end:g} s", ("duration",))
        if isinstance(region, list) and region[1] > end * (1 + 1e-9):
            raise rule_error(f"t_end must be <= the run time {end:g} s, got {region[1]:g}",
                             ("metrics", "region", 1))


#: ``model`` -> the class its scenarios are validated as.
MODELS: dict[str, type[Scenario]] = {
    "full": FullScenario, "reduced": ReducedScenario, "quarter_car": QuarterCarScenario}
# Every field some model has: one a scenario's own model lacks is named as such.
_MODEL_FIELDS = frozenset(name for cls in MODELS.values() for name in cls.model_fields)


def scenario_class(data: Any) -> type[Scenario]:
    """The class a scenario's data is validated as, by its ``model`` (``full`` if none).

    An unknown ``model`` is validated as a full scenario, whose ``model`` field then names
    the three.
    """
    model = data.get("model", "full") if isinstance(data, dict) else "full"
    return MODELS.get(model, FullScenario) if isinstance(model, str) else FullScenario



def _rule_findings(scenario: Scenario) -> list:
    """Findings of ``monorail_sim.track.rules.check`` (eq. 2.15, 2.18) for the route."""
    # imported here: the rules pull in the alignment (numpy), not needed to read a file
    from monorail_sim.track import rules

    return list(rules.check(scenario.track.segments, scenario.speed))
