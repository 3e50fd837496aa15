"""Parameter sweeps: a grid of scenarios run in parallel on Dask.

A sweep file names a base scenario and the runs, by scenario field path::

    # scenarios/sweeps/thesis_table_6_1.yaml
    base: ../thesis_sec6_1_r200_passive.yaml    # relative to the sweep file
    set: {settle: 1.0}                          # optional: changed in every run
    duration: 10.0                              # optional: recorded time [s] or to_end
    grid:                                       # cartesian product, first key outermost
      track.segments[2].radius: [60, 100, 200, 300]
      controller.name: [uncontrolled, passive, qlf, blf]

or ``runs:`` (instead of ``grid:``), an explicit list of mappings of field path to value
(quote paths with brackets inside flow mappings: ``{"track.segments[2].radius": 100}``).
Every run is ``override(base, set + duration + its values)``, validated when the sweep is
loaded: a combination the scenario schema refuses is a :class:`SweepError` naming the sweep
file, the line of the offending value, the run and the scenario's message; nothing runs.

Each run writes the folder ``out/<run name>`` as ``monorail-sim run`` does (summary.json,
run.mcap, run.rrd) plus ``sweep_run.json`` (its values and the fingerprint of its full
scenario). The run name is made of its values only (:func:`run_name`), so it is the same on
every rerun. A rerun skips a run whose folder holds the same fingerprint and a summary with
status ``complete`` or ``diverged`` (a divergence is a result); it redoes failed runs and
partial ones (summary ``running`` or ``interrupted``, or none). ``out/results.csv`` and
``out/results.parquet`` (one row per run) are rewritten after every finished run.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import os
import re
import time
import traceback
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field, ValidationInfo, field_validator, model_validator

from monorail_sim.folder import locked
from monorail_sim.progress import clock
from monorail_sim.scenario import Scenario, ScenarioError, load, override, parse_path
from monorail_sim.scenario.base import StrictModel, existing_file, quantity, rule_error
from monorail_sim.scenario.document import read_spec
from monorail_sim.scenario.errors import format_path
from monorail_sim.yaml_lines import LineMap
from monorail_sim.scenario.schema import check_file_name

# Summary statuses that are results: a rerun keeps them (everything else is redone).
KEPT_STATUSES = ("complete", "diverged")
# Columns of the results table before the values and the metrics.
FIXED_COLUMNS = ("index", "run")
# Columns after the values, before the metrics.
RUN_COLUMNS = ("status", "message", "skipped", "wall_time_s", "simulated_time_s", "folder")
# Longest run name kept readable [characters]; longer ones are cut and hashed.
MAX_NAME = 120
# Characters kept in a run name; any other becomes "_" (and the name gets a hash).
_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]")
# Runs a sweep starts without being told to (``yes=True``, ``--yes``): 1000 runs of the
# flagship's length are some 45 min on 2 workers; a typo in a grid (a range of 10 000 seeds)
# is refused before its runs are even validated.
MAX_RUNS = 1000
# Wall time per physics step, by model, for the estimate a sweep gives before it starts [s].
# full: the flagship with BLF, 39 333 steps in 3.5 s with set-up (imports excluded, as in a
# worker), settling and both recordings (README, Speed, `bench --flagship`, 21 December;
# the heaviest shipped case, so an upper estimate); reduced: the
# 41 s route's 41 000 steps in 54 ms, build included (README, Speed); quarter_car: the Fig.
# 5.3 road with BLF, 40 000 steps in 0.86 s (measured on the 2-core CI machine).
SECONDS_PER_STEP = {"full": 9e-5, "reduced": 1.3e-6, "quarter_car": 2.1e-5}


class SweepError(ScenarioError):
    """A sweep file that cannot be run, located by file, line and field path."""


class SweepSpec(StrictModel):
    """The fields of a sweep file."""

    base: Path = quantity("Base scenario file, relative to the sweep file.", "", strict=False)
    name: str | None = quantity("Name of the sweep; default: the file's stem.", "", None,
                                min_length=1)
    description: str = quantity("Free text describing the sweep.", "", "")
    fixed: dict[str, Any] = quantity(
        "Field changes applied to every run, by field path.", "", default_factory=dict,
        alias="set")
    duration: Any = quantity("Recorded run time of every run: to_end or seconds > 0.", "s", None,
                             label="to_end | float > 0")
    grid: dict[str, Annotated[list[Any], Field(min_length=1)]] | None = quantity(
        "Values per field path; the runs are their cartesian product.", "", None, min_length=1)
    runs: list[Annotated[dict[str, Any], Field(min_length=1)]] | None = quantity(
        "Explicit runs: each a mapping of field path to value.", "", None, min_length=1)

    @field_validator("base")
    @classmethod
    def _base_exists(cls, path: Path, info: ValidationInfo) -> Path:
        return existing_file(path, info)

    @field_validator("name")
    @classmethod
    def _plain_name(cls, name: str | None) -> str | None:
        return None if name is None else check_file_name(name)

    @field_validator("duration", mode="plain")
    @classmethod
    def _duration(cls, value: Any) -> Any:
        if value is None or value == "to_end":
            return value
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not number or not math.isfinite(value) or value <= 0:
            raise rule_error(f"must be 'to_end' or a number of seconds > 0, got {value!r}")
        return float(value)

    @field_validator("fixed", "grid")
    @classmethod
    def _paths(cls, mapping: dict | None) -> dict | None:
        for key in mapping or {}:
            _check_path(key, (key,))
        return mapping

    @field_validator("runs")
    @classmethod
    def _run_paths(cls, runs: list | None) -> list | None:
        for index, run in enumerate(runs or []):
            for key in run:
                _check_path(key, (index, key))
        return runs

    @model_validator(mode="after")
    def _one_form(self) -> SweepSpec:
        if (self.grid is None) == (self.runs is None):
            both = self.grid is not None
            raise rule_error("give grid (a cartesian product) or runs (a list)"
                             + (", not both" if both else ""), ("runs",) if both else ())
        for index, run in enumerate(self.runs or [self.grid]):
            for key in run:
                if key in self.fixed:
                    at = ("grid", key) if self.grid is not None else ("runs", index, key)
                    raise rule_error(f"{key} is also given under set; give it in one place", at)
        return self


def _check_path(key: str, at: tuple) -> None:
    try:
        parse_path(key)
    except ValueError as exc:
        raise rule_error(str(exc), at) from None


@dataclass(frozen=True)
class SweepRun:
    """One run of a sweep: its values and its validated scenario.

    Attributes
    ----------
    index : int
        Position in the sweep (grid order, first key outermost).
    name : str
        Folder name, from the values alone (:func:`run_name`).
    values : dict
        Field path -> value, as the sweep file gives them.
    scenario : Scenario
        ``override(base, set + duration + values)``.
    fingerprint : str
        SHA-256 of the full scenario (its JSON dump); a rerun keeps a run only if it matches.
    """

    index: int
    name: str
    values: dict[str, Any]
    scenario: Scenario
    fingerprint: str


@dataclass(frozen=True)
class Sweep:
    """A loaded sweep file: every run validated.

    Attributes
    ----------
    path : pathlib.Path or None
        The sweep file (None for text).
    name : str
        The sweep's name (``name:``, or the file's stem).
    spec : SweepSpec
        The file's fields.
    base : Scenario
        The base scenario.
    keys : list of str
        Every field path the runs vary, in file order (the value columns).
    runs : list of SweepRun
        The runs, in sweep order.
    """

    path: Path | None
    name: str
    spec: SweepSpec
    base: Scenario
    keys: list[str]
    runs: list[SweepRun]


@dataclass(frozen=True)
class SweepProgress:
    """Where a sweep stands, passed to the ``progress`` callback.

    Attributes
    ----------
    done, total : int
        Runs finished (skipped ones included) and runs in the sweep.
    skipped, failed : int
        Runs kept from an earlier sweep; runs that raised.
    elapsed_s : float
        Wall time since the sweep started [s].
    eta_s : float or None
        Estimated wall time to the end [s] (None before the first run finishes).
    last : dict or None
        Table row of the run that just finished (None for the first report).
    """

    done: int
    total: int
    skipped: int
    failed: int
    elapsed_s: float
    eta_s: float | None
    last: dict | None

    def __str__(self) -> str:
        eta = "" if self.eta_s is None else f", ETA {clock(self.eta_s)}"
        return (f"{self.done}/{self.total} runs ({self.skipped} skipped, {self.failed} failed)"
                f", {clock(self.elapsed_s)} elapsed{eta}")


@dataclass(frozen=True)
class SweepSize:
    """How many runs a sweep makes and about how long they take.

    Attributes
    ----------
    runs : int
        Runs in the sweep.
    run_s : float
        Estimated wall time of one run [s] (:data:`SECONDS_PER_STEP` times its steps).
    workers : int
        Runs made at once.
    """

    runs: int
    run_s: float
    workers: int

    @property
    def total_s(self) -> float:
        """Estimated wall time of the whole sweep [s]."""
        return math.ceil(self.runs / self.workers) * self.run_s

    def __str__(self) -> str:
        plural = "s" if self.workers > 1 else ""
        return (f"{self.runs} runs of about {self.run_s:.3g} s each: about"
                f" {clock(self.total_s)} on {self.workers} worker{plural}")


def run_seconds(scenario: Scenario) -> float:
    """Estimated wall time of one run of ``scenario`` [s] (see :data:`SECONDS_PER_STEP`)."""
    settle = scenario.settle if scenario.model == "full" else 0.0
    return (settle + scenario.end_time) / scenario.physics_step * SECONDS_PER_STEP[scenario.model]




def load_sweep(path: str | os.PathLike[str], max_runs: int | None = None,
               announce: Callable[[SweepSize], None] | None = None,
               workers: int = 1) -> Sweep:
    """Read a sweep file and validate every run it describes.

    Parameters
    ----------
    path : str or path-like
        The sweep YAML file; ``base`` is resolved against its folder.
    max_runs : int, optional
        Refuse a sweep of more runs, before validating them (default: no limit).
    announce : callable, optional
        ``announce(SweepSize)``, before the runs are validated: their count and an
        estimate from the base scenario (with ``set`` and ``duration``).
    workers : int
        Runs made at once, for the estimate.

    Raises
    ------
    SweepError
        A malformed file, an unknown key, an empty grid, or a run the scenario schema
        refuses; the message names the sweep file, the line and the field path.
    ScenarioError
        The base scenario itself does not load (named by its own file and line).
    """
    file = os.fspath(path)
    try:
        text = Path(file).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SweepError(file, None, "", "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(file, None, "", f"cannot read the file ({exc})") from None
    return loads_sweep(text, file, max_runs, announce, workers)


def loads_sweep(text: str, filename: str = "<string>", max_runs: int | None = None,
                announce: Callable[[SweepSize], None] | None = None,
                workers: int = 1) -> Sweep:
    """Validate the sweep of YAML text (see :func:`load_sweep`).

    Parameters
    ----------
    text : str
        The YAML document.
    filename : str
        Name used in messages; ``base`` is resolved against its folder (the working
        folder if it looks like ``<string>``).
    max_runs, announce, workers
        As :func:`load_sweep`.
    """
    spec, lines = read_spec(text, filename, SweepSpec, SweepError,
                            "sweep fields (base, and grid or runs)", _bracket_hint)
    stem = "sweep" if filename.startswith("<") else Path(filename).stem
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        base = load(spec.base)
        size = _size(spec, base, workers)
        if max_runs is not None and size.runs > max_runs:
            at = ("runs",) if spec.runs is not None else ("grid",)
            raise SweepError(filename, lines.key_line(at), format_path(at),
                             f"{size}, more than the {max_runs} runs a sweep starts without"
                             " being told to: give --yes (yes=True) to start it")
        if announce is not None:
            announce(size)
        runs, keys = _plan(spec, base, lines, filename)
    seen = set()
    for item in caught:  # the same design-rule finding for every run: say it once
        w = item.message
        key = (getattr(w, "path", None), getattr(w, "message", str(w)))
        if key not in seen:
            seen.add(key)
            warnings.warn(w, stacklevel=2)
    return Sweep(None if filename.startswith("<") else Path(filename).resolve(),
                 spec.name or stem, spec, base, keys, runs)


def _bracket_hint(problem: str) -> str:
    """A flow mapping of field paths with unquoted brackets: say how to write it."""
    if "got '['" in problem and "'}'" in problem:
        return ' (inside { } quote a field path with brackets: "track.segments[2].radius")'
    return ""


def _combinations(spec: SweepSpec) -> list[tuple[dict, dict]]:
    """Every run's values, with the sweep-file path of each value (for error lines)."""
    if spec.runs is not None:
        return [(dict(run), {k: ("runs", i, k) for k in run}) for i, run in enumerate(spec.runs)]
    keys = list(spec.grid)
    combos = itertools.product(*(list(enumerate(spec.grid[k])) for k in keys))
    return [({k: v for k, (_, v) in zip(keys, combo)},
             {k: ("grid", k, i) for k, (i, _) in zip(keys, combo)}) for combo in combos]


def _size(spec: SweepSpec, base: Scenario, workers: int) -> SweepSize:
    """The run count, and the estimate of one run from the base with the common changes."""
    count = len(spec.runs) if spec.runs is not None else math.prod(map(len, spec.grid.values()))
    common = dict(spec.fixed) | ({} if spec.duration is None else {"duration": spec.duration})
    try:
        typical = override(base, common) if common else base
    except ScenarioError:  # said, located, when the runs are validated
        typical = base
    return SweepSize(count, run_seconds(typical), max(1, min(workers, count)))


def _plan(spec: SweepSpec, base: Scenario, lines: LineMap, file: str):
    common = dict(spec.fixed)
    if spec.duration is not None:
        common["duration"] = spec.duration
    runs: list[SweepRun] = []
    keys: list[str] = []
    names: dict[str, int] = {}
    for index, (values, where) in enumerate(_combinations(spec)):
        keys += [k for k in values if k not in keys]
        name = run_name(values)
        label = ", ".join(f"{k}={_text(v)}" for k, v in values.items())
        run_at = ("runs", index) if spec.runs is not None else ("grid",)
        if name in names:
            raise SweepError(file, lines.value_line(run_at), format_path(run_at),
                             f"run {index} ({label}) repeats run {names[name]}")
        names[name] = index
        try:
            scenario = override(base, {**common, **values})
        except ScenarioError as exc:
            at = _blame(exc, values, where, spec, run_at)
            line = lines.key_line(at) if _about_path(exc) else lines.value_line(at)
            raise SweepError(file, line, format_path(at),
                             f"run {index} ({label}): {exc}") from None
        runs.append(SweepRun(index, name, values, scenario, fingerprint(scenario)))
    return runs, keys


def _about_path(exc: ScenarioError) -> bool:
    """True if the error is about the field path itself, not its value."""
    return exc.message.startswith(("unknown field", "no list item")) or (
        "is not inside a mapping" in exc.message)


def _blame(exc: ScenarioError, values: dict, where: dict, spec: SweepSpec, run_at: tuple):
    """Sweep-file path of the value a scenario error is about."""
    def covers(key: str) -> bool:
        return exc.path == key or exc.path.startswith((f"{key}.", f"{key}["))

    for key in values:
        if covers(key):
            return where[key][:-1] if _about_path(exc) and where[key][0] == "grid" else where[key]
    for key in spec.fixed:
        if covers(key):
            return ("set", key)
    if exc.path == "duration" and spec.duration is not None:
        return ("duration",)
    return run_at


def _text(value: Any) -> str:
    """A value as written in a run name: YAML-like, whole floats without ".0"."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    if isinstance(value, (int, float, str)):
        return str(value) if not isinstance(value, float) else repr(value)
    if isinstance(value, Mapping):  # {name: constant, params: {voltage: 1.5}}
        return "+".join(f"{k}-{_text(v)}" for k, v in value.items())  # name-constant+params-...
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def run_name(values: Mapping[str, Any]) -> str:
    """The folder name of a run, from its values alone.

    ``{"track.segments[2].radius": 100, "controller.name": "blf"}`` gives
    ``track.segments.2.radius=100__controller.name=blf``: ``path=value`` pairs in the
    run's order joined by ``__``, list indices written ``.i``. Where a character outside
    ``A-Z a-z 0-9 . _ + -`` had to be replaced (by ``_``), or the name is longer than
    120 characters, or a value is a mapping (written ``key-value`` joined by ``+``:
    ``controller=name-constant+params-voltage-1.5~...``), it is cut and ends in ``~`` and 8
    hex digits of the SHA-256 of the values, so that distinct values never share a folder.

    Parameters
    ----------
    values : mapping of str to Any
        Field path -> value.
    """
    parts, lossy = [], False
    for key, value in values.items():
        label = re.sub(r"\[(\d+)\]", r".\1", key)
        text = _text(value)
        safe = _UNSAFE.sub("_", text)
        # a mapping's text is not one-to-one (its keys and values may hold "-" or "+")
        lossy |= (safe != text or _UNSAFE.search(label) is not None
                  or isinstance(value, Mapping))
        parts.append(f"{_UNSAFE.sub('_', label)}={safe}")
    name = "__".join(parts)
    if lossy or len(name) > MAX_NAME:
        canon = json.dumps({k: _text(v) for k, v in values.items()}, sort_keys=True)
        name = f"{name[:MAX_NAME - 9]}~{hashlib.sha256(canon.encode()).hexdigest()[:8]}"
    return name


def fingerprint(scenario: Scenario) -> str:
    """SHA-256 of a scenario's full JSON dump (every field, defaults included)."""
    dump = json.dumps(scenario.model_dump(mode="json", by_alias=True), sort_keys=True)
    return hashlib.sha256(dump.encode()).hexdigest()


def flatten_metrics(metrics: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Scalar metrics as columns: ``dlc[bogie_front/run_FL]`` for a per-tire metric."""
    flat: dict[str, Any] = {}
    items = metrics.items() if isinstance(metrics, Mapping) else enumerate(metrics)
    for key, value in items:
        name = f"{prefix}[{key}]" if prefix else str(key)
        if isinstance(value, (Mapping, list, tuple)):
            flat.update(flatten_metrics(value, name))
        else:
            flat[name] = value
    return flat


@dataclass(frozen=True)
class _Job:
    """What a worker needs to make one run."""

    index: int
    name: str
    values: dict
    scenario: Scenario
    fingerprint: str
    folder: str
    stop_file: str


def _stop_reason(stop_file: str) -> str | None:
    """The signal that stopped the sweep, if its stop file is there."""
    try:
        return Path(stop_file).read_text().strip() or "a stop"
    except OSError:
        return None


def _row(job: _Job, summary: dict, skipped: bool) -> dict:
    row = {"index": job.index, "run": job.name}
    row.update({k: _cell(v) for k, v in job.values.items()})
    row.update({"status": summary.get("status"), "message": summary.get("message") or "",
                "skipped": skipped, "wall_time_s": summary.get("wall_time_s"),
                "simulated_time_s": summary.get("simulated_time_s"), "folder": job.folder})
    for key, value in flatten_metrics(summary.get("metrics") or {}).items():
        row[f"metrics.{key}" if key in row else key] = value
    return row


def _cell(value: Any) -> Any:
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return json.dumps(value, sort_keys=True)


def _execute(job: _Job) -> dict:
    """Make one run in a worker; every exception becomes a failed row."""
    from monorail_sim.run import run_scenario

    folder = Path(job.folder)
    wall = time.perf_counter()
    reason = _stop_reason(job.stop_file)
    if reason is not None:  # stopped before this run began: its folder stays as it was
        return _row(job, {"status": "interrupted", "wall_time_s": 0.0,
                          "message": f"not started: the sweep was stopped by {reason}"}, False)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "summary.json").unlink(missing_ok=True)  # never pair a new fingerprint
        (folder / "sweep_run.json").write_text(json.dumps(  # with an old summary
            {"index": job.index, "name": job.name, "values": job.values,
             "fingerprint": job.fingerprint,
             "scenario": job.scenario.model_dump(mode="json", by_alias=True)},
            indent=2, default=str) + "\n")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _, summary = run_scenario(job.scenario, folder,
                                      should_stop=lambda: _stop_reason(job.stop_file))
    except Exception as exc:  # a failed run is a row; the sweep goes on
        summary = {"scenario": job.scenario.name, "status": "failed",
                   "message": f"{type(exc).__name__}: {exc}",
                   "traceback": traceback.format_exc(),
                   "wall_time_s": time.perf_counter() - wall}
        with contextlib.suppress(OSError):
            (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return _row(job, summary, skipped=False)


def _cost(job: _Job) -> tuple[bool, float]:
    """What orders the runs of a sweep, the dearest first: a controller that Python samples
    every period (the full model's step costs about three times an open-loop one), then
    the estimated wall time."""
    from monorail_sim import registry

    try:
        sampled = bool(registry.load(registry.CONTROLLERS, job.scenario.controller.name).sampled)
    except Exception:  # noqa: BLE001 - the run reports it; only its place in line is at stake
        sampled = True
    return job.scenario.model == "full" and sampled, run_seconds(job.scenario)


def _kept(job: _Job) -> dict | None:
    """The summary of an earlier run of this job worth keeping, else None."""
    folder = Path(job.folder)
    try:
        meta = json.loads((folder / "sweep_run.json").read_text())
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if meta.get("fingerprint") != job.fingerprint or summary.get("status") not in KEPT_STATUSES:
        return None
    return summary


def _frame(sweep: Sweep, rows: dict[int, dict]):
    import pandas as pd

    table = [rows[i] for i in sorted(rows)]
    head = [*FIXED_COLUMNS, *sweep.keys, *RUN_COLUMNS]
    rest = list(dict.fromkeys(c for row in table for c in row if c not in head))
    frame = pd.DataFrame(table, columns=head + rest)
    for column in frame.columns[frame.dtypes == object]:
        kinds = {type(v) for v in frame[column] if v is not None and v == v}
        if len(kinds) > 1:  # parquet needs one type per column
            frame[column] = [None if v is None else str(v) for v in frame[column]]
    return frame


def _write_tables(out: Path, frame) -> None:
    for name, write in (("results.csv", lambda p: frame.to_csv(p, index=False)),
                        ("results.parquet", lambda p: frame.to_parquet(p, index=False))):
        partial = out / f".{name}.partial"
        write(partial)
        os.replace(partial, out / name)


# Written into the sweep folder when the sweep is stopped: every run polls it.
STOP_FILE = ".stop"
# Time the runs under way get to stop and write what they made, once told to [s]; one
# that takes longer (a long settling) is cut as its worker closes, and its folder says so.
STOP_GRACE_S = 20.0


class _SweepStop:
    """SIGINT or SIGTERM to a sweep: tell every run through the stop file, then wait."""

    def __init__(self, stop_file: Path) -> None:
        self.stop_file = stop_file
        self.requested: str | None = None
        self._since = 0.0

    def __call__(self, name: str) -> None:
        if self.requested is None:
            self.requested, self._since = name, time.monotonic()
            self.stop_file.write_text(name + "\n")

    def overdue(self) -> bool:
        """True once the runs had their time to stop."""
        return self.requested is not None and time.monotonic() - self._since > STOP_GRACE_S


def _cut(job: _Job, stop: _SweepStop) -> dict:
    """The summary of a run its worker's close cut: its folder says interrupted, not running."""
    folder = Path(job.folder)
    summary = {"scenario": job.scenario.name, "status": "interrupted",
               "message": f"cut when the sweep stopped ({stop.requested}): it did not end"
                          f" within {STOP_GRACE_S:g} s; its recordings hold what it wrote"}
    try:
        if json.loads((folder / "summary.json").read_text()).get("status") == "running":
            (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    except (OSError, ValueError):
        pass
    return summary


@contextlib.contextmanager
def _stop_on_signals(stop: _SweepStop):
    """SIGINT and SIGTERM call ``stop`` (main thread only; elsewhere nothing is installed)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, lambda signum, frame: stop(signal.Signals(signum).name))
                for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


@contextlib.contextmanager
def _client(workers: int | None, scheduler, needed: int):
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler, set_as_default=False) as client:
            yield client
        return
    n = min(workers or os.cpu_count() or 1, needed)
    with _workers_ignore_sigint(), LocalCluster(n_workers=n, threads_per_worker=1,
                                                processes=True, dashboard_address=None) as cluster, \
            Client(cluster, set_as_default=False) as client:
        yield client


@contextlib.contextmanager
def _workers_ignore_sigint():
    """Start worker processes that ignore SIGINT (a Ctrl-C reaches the whole process group):
    the sweep's own process tells them to stop, and they write what they made."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # inherited by spawned processes
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run_sweep(path, out=None, workers: int | None = None, scheduler=None,
              progress: Callable[[SweepProgress], None] | None = None):
    """Run every run of a sweep on Dask and write the results table.

    Parameters
    ----------
    path : str, path-like or Sweep
        The sweep file (or a sweep from :func:`load_sweep`).
    out : str or path-like, optional
        Output folder: one folder per run, ``results.csv``, ``results.parquet``,
        ``sweep.json``; default ``runs/<sweep name>``. With ``scheduler``, workers
        must see the same path (a shared file system).
    workers : int, optional
        Worker processes of the local Dask cluster (one thread each); default the core
        count (at most the number of runs to make).
    scheduler : str or Cluster, optional
        Address of an existing Dask scheduler (``tcp://host:port``), or a cluster object,
        instead of a local cluster.
    progress : callable, optional
        ``progress(SweepProgress)``: once at the start, then after every finished run.

    Returns
    -------
    pandas.DataFrame
        One row per run in sweep order: ``index``, ``run`` (folder name), the varied
        values (one column per field path), ``status`` (complete, diverged, failed,
        interrupted), ``message``, ``skipped`` (kept from an earlier sweep),
        ``wall_time_s``, ``simulated_time_s``, ``folder``, then every scalar metric
        (``metric`` or ``metric[key]``). ``attrs`` holds ``skipped``, ``executed``,
        ``failed``, ``wall_time_s`` (of the whole sweep) and ``stopped`` (the signal that
        stopped it, or None).

    A SIGINT or SIGTERM (main thread only) stops the sweep: no further run starts, the runs
    under way stop as ``monorail-sim run`` does and write what they made (one that takes
    longer than ``STOP_GRACE_S`` is cut, its folder saying so), and the table lists them
    ``interrupted``; worker processes ignore SIGINT, so a Ctrl-C reaches only this one.

    Raises
    ------
    SweepError
        If the sweep file does not validate (nothing runs).
    FolderError
        If ``out`` is a file, cannot be written, or another sweep is writing into it.
    """
    start = time.perf_counter()
    if workers is not None and scheduler is not None:
        raise ValueError("give workers (a local cluster) or scheduler (an existing one), not both")
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    sweep = path if isinstance(path, Sweep) else load_sweep(path)
    out = (Path("runs") / sweep.name if out is None else Path(out)).resolve()
    with locked(out, "sweep"):
        return _run_sweep(sweep, out, workers, scheduler, progress, start)


def _run_sweep(sweep: Sweep, out: Path, workers, scheduler, progress, start: float):
    (out / "sweep.json").write_text(json.dumps({
        "sweep": sweep.name, "file": str(sweep.path or ""), "base": str(sweep.spec.base),
        "runs": [{"index": r.index, "name": r.name, "values": r.values,
                  "fingerprint": r.fingerprint} for r in sweep.runs]},
        indent=2, default=str) + "\n")
    stop_file = out / STOP_FILE
    stop_file.unlink(missing_ok=True)  # left by a sweep that was stopped
    jobs = [_Job(r.index, r.name, r.values, r.scenario, r.fingerprint, str(out / r.name),
                 str(stop_file)) for r in sweep.runs]
    rows: dict[int, dict] = {}
    todo = []
    for job in jobs:
        summary = _kept(job)
        if summary is None:
            todo.append(job)
        else:
            rows[job.index] = _row(job, summary, skipped=True)
    skipped, failed = len(rows), 0
    first: list[float] = []  # wall clock of the first finished run
    parallel = 1

    def report(last: dict | None) -> None:
        if progress is None:
            return
        now = time.perf_counter()
        made, left = len(rows) - skipped, len(jobs) - len(rows)
        if last is not None and not first:
            first.append(now)
        eta = None
        if left == 0:
            eta = 0.0
        elif made >= 2:  # the pace since the first run finished (start-up excluded)
            eta = (now - first[0]) / (made - 1) * left
        elif made == 1 and isinstance(last.get("wall_time_s"), float):
            eta = last["wall_time_s"] * left / parallel
        progress(SweepProgress(len(rows), len(jobs), skipped, failed, now - start, eta, last))

    report(None)
    stop = _SweepStop(stop_file)
    todo.sort(key=_cost, reverse=True)  # the longest first: no long run left for the end
    if todo:
        with _client(workers, scheduler, len(todo)) as client, _stop_on_signals(stop):
            parallel = max(1, sum(w.get("nthreads", 1) for w in
                                  client.scheduler_info().get("workers", {}).values()))
            futures = client.map(_execute, todo, pure=False)
            pending = dict(zip(futures, todo))
            while pending and not stop.overdue():
                finished = [f for f in pending if f.done()]
                if not finished:
                    time.sleep(0.05)
                for future in finished:
                    job = pending.pop(future)
                    try:
                        row = future.result()
                    except Exception as exc:  # e.g. KilledWorker: the run is lost, not the sweep
                        row = _row(job, {"status": "failed",
                                         "message": f"{type(exc).__name__}: {exc}"}, False)
                    # drop the result from the cluster: a worker lost later must not make
                    # Dask compute it again (rewriting the folder, perhaps as the sweep ends)
                    future.release()
                    rows[job.index] = row
                    failed += row["status"] == "failed"
                    _write_tables(out, _frame(sweep, rows))
                    report(row)
            for job in pending.values():  # runs that did not stop in time: cut by the close
                rows[job.index] = _row(job, _cut(job, stop), False)
    stop_file.unlink(missing_ok=True)
    frame = _frame(sweep, rows)
    _write_tables(out, frame)
    frame.attrs.update(skipped=skipped, executed=len(todo), failed=failed,
                       wall_time_s=time.perf_counter() - start, stopped=stop.requested)
    return frame
