"""Find runs and max-speed tables under folders, and load what they say.

A folder given to the report may be a run folder (``summary.json``), a sweep folder
(``sweep.json``, ``results.csv`` and one run folder per run) or any folder holding such
folders; it is searched recursively. Each run's scenario is validated again from the
``scenario_data`` its summary carries (the scenario as run: a sweep's values and ``run
--controller`` included; :func:`monorail_sim.scenario.from_data`); a sweep run's values
come from its ``sweep_run.json``. JSON files written by ``monorail-sim max-speed --json``
are picked up for Table 2.5.

Complete runs and diverged ones (a divergence is a result: the vehicle left the beam) are
used; runs with another status, or whose scenario does not validate, are kept as
:class:`SkippedRun` with the reason: the report lists them.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from monorail_sim.scenario import Scenario, ScenarioError, from_data

# Run statuses that are results (monorail_sim.sweep.KEPT_STATUSES).
USED_STATUSES = ("complete", "diverged")
# JSON files in a run or sweep folder that are never a max-speed table.
_KNOWN_JSON = {"summary.json", "sweep_run.json", "sweep.json", "compare.json", "modes.json"}
# Keys every row of a ``max-speed --json`` file has (monorail_sim.maxspeed.to_json).
MAX_SPEED_KEYS = frozenset({"radius", "cant", "preload", "quasi_static", "dynamic"})


class ReportError(ValueError):
    """Input the report cannot use: the message names the folder or file and the field."""


@dataclass(frozen=True)
class RunRecord:
    """One complete or diverged run, with its validated scenario.

    Attributes
    ----------
    folder : pathlib.Path
        The run folder (holding ``summary.json``).
    summary : dict
        The parsed ``summary.json``.
    scenario : Scenario
        The scenario the run was made with.
    sweep : str or None
        Name of the sweep the run belongs to (``sweep.json`` of the parent folder).
    values : dict
        The sweep's values of this run (field path -> value); empty for a single run.
    """

    folder: Path
    summary: dict
    scenario: Scenario
    sweep: str | None = None
    values: dict = field(default_factory=dict)

    @property
    def diverged(self) -> str | None:
        """``diverged at t = ... s`` for a run that diverged, else None."""
        if self.summary.get("status") != "diverged":
            return None
        return f"diverged at t = {float(self.summary.get('simulated_time_s') or 0.0):.2f} s"

    @property
    def metrics(self) -> dict:
        """The run's metrics (``summary.json`` ``metrics``)."""
        return self.summary.get("metrics") or {}

    @property
    def has_recording(self) -> bool:
        """Whether the folder holds ``run.mcap``."""
        return (self.folder / "run.mcap").is_file()


@dataclass(frozen=True)
class SkippedRun:
    """A run folder not used, and why."""

    folder: Path
    status: str
    reason: str


@dataclass(frozen=True)
class MaxSpeedFile:
    """A table written by ``monorail-sim max-speed --json``.

    Attributes
    ----------
    path : pathlib.Path
        The JSON file.
    rows : list of dict
        Rows with ``radius`` [m], ``cant`` [-], ``preload`` [N], ``quasi_static`` and
        ``dynamic`` [m/s] (``dynamic`` None when only eq. 2.59 was computed).
    """

    path: Path
    rows: list[dict]


@dataclass(frozen=True)
class SweepSource:
    """A sweep folder found: its name and the sweep file it was made from."""

    folder: Path
    name: str
    file: str


@dataclass
class Collection:
    """Everything found under the report's folders.

    Attributes
    ----------
    paths : list of pathlib.Path
        The folders (or files) given.
    runs : list of RunRecord
        Complete runs, in path order.
    skipped : list of SkippedRun
        Runs not used (not complete, or not loadable), with the reason.
    max_speed : list of MaxSpeedFile
        Max-speed tables found.
    sweeps : list of SweepSource
        Sweep folders found.
    studies : list of pathlib.Path
        Study folders found (:mod:`monorail_sim.study.report`); their runs are theirs.
    """

    paths: list[Path]
    runs: list[RunRecord] = field(default_factory=list)
    skipped: list[SkippedRun] = field(default_factory=list)
    max_speed: list[MaxSpeedFile] = field(default_factory=list)
    sweeps: list[SweepSource] = field(default_factory=list)
    studies: list[Path] = field(default_factory=list)

    @property
    def versions(self) -> dict[str, list[str]]:
        """Package name -> the distinct versions the runs' summaries name."""
        out: dict[str, set] = {}
        for run in self.runs:
            for key, value in (run.summary.get("versions") or {}).items():
                out.setdefault(key, set()).add(str(value))
            if run.summary.get("commit"):
                out.setdefault("commit", set()).add(str(run.summary["commit"]))
        return {k: sorted(v) for k, v in sorted(out.items())}


def collect(paths) -> Collection:
    """Find and load every run and max-speed table under ``paths``.

    Parameters
    ----------
    paths : sequence of str or path-like
        Run folders, sweep folders, folders holding them (searched recursively), or
        ``max-speed --json`` files.

    Returns
    -------
    Collection

    Raises
    ------
    ReportError
        A path that does not exist, a file that is not a max-speed table, or a
        ``summary.json`` that is not JSON.
    """
    found = Collection([Path(p) for p in paths])
    seen: set[Path] = set()
    for path in found.paths:
        if not path.exists():
            raise ReportError(f"{path}: no such folder or file")
        if path.is_file():
            table = _max_speed(path)
            if table is None:
                raise ReportError(f"{path}: not a run folder, a sweep folder or a "
                                  "max-speed --json file")
            found.max_speed.append(table)
            continue
        from monorail_sim.study.report import study_folders

        studies = study_folders(path)
        found.studies += [s for s in studies if s not in found.studies]
        for summary in sorted(path.rglob("summary.json")):
            folder = summary.parent.resolve()
            if folder in seen or any(s in folder.parents for s in studies):
                continue
            seen.add(folder)
            _load_run(summary.parent, found)
        for sweep in sorted(path.rglob("sweep.json")):
            source = _sweep_source(sweep)
            if source is not None and source.folder not in {s.folder for s in found.sweeps}:
                found.sweeps.append(source)
        for candidate in sorted(path.rglob("*.json")):
            if candidate.name in _KNOWN_JSON:
                continue
            table = _max_speed(candidate)
            if table is not None:
                found.max_speed.append(table)
    return found


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ReportError(f"{path}: cannot read the file ({exc})") from None
    except ValueError as exc:
        raise ReportError(f"{path}: not valid JSON ({exc})") from None


def _max_speed(path: Path) -> MaxSpeedFile | None:
    """The file as a max-speed table, or None if it is not one."""
    if path.suffix != ".json":
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not (isinstance(data, list) and data and all(isinstance(r, dict) for r in data)):
        return None
    if not all(MAX_SPEED_KEYS <= set(r) for r in data):
        return None
    return MaxSpeedFile(path, data)


def _sweep_source(path: Path) -> SweepSource | None:
    data = _read_json(path)
    if not isinstance(data, dict) or "sweep" not in data:
        return None
    return SweepSource(path.parent.resolve(), str(data["sweep"]), str(data.get("file") or ""))


def _load_run(folder: Path, found: Collection) -> None:
    summary = _read_json(folder / "summary.json")
    if not isinstance(summary, dict):
        raise ReportError(f"{folder / 'summary.json'}: expected a JSON object, "
                          f"got {type(summary).__name__}")
    status = str(summary.get("status", "missing"))
    if status not in USED_STATUSES:
        message = summary.get("message") or ""
        found.skipped.append(SkippedRun(folder, status, f"status {status}"
                                        + (f": {message}" if message else "")))
        return
    metrics = summary.get("metrics")
    if status == "complete" and isinstance(metrics, dict) and "error" in metrics:
        found.skipped.append(SkippedRun(folder, status, str(metrics["error"])))
        return
    try:
        scenario, sweep, values = run_scenario_of(folder, summary)
    except ReportError as exc:
        found.skipped.append(SkippedRun(folder, status, str(exc)))
        return
    found.runs.append(RunRecord(folder, summary, scenario, sweep, values))


def run_scenario_of(folder: Path, summary: dict) -> tuple[Scenario, str | None, dict]:
    """The scenario a run was made with, from its summary (and sweep_run.json).

    Parameters
    ----------
    folder : pathlib.Path
        The run folder.
    summary : dict
        Its parsed ``summary.json``.

    Returns
    -------
    (Scenario, str or None, dict)
        The scenario, the sweep's name (None for a single run) and the sweep's values.

    Raises
    ------
    ReportError
        No ``scenario_data``, or data the schema refuses.
    """
    file = folder / "summary.json"
    data = summary.get("scenario_data")
    if not isinstance(data, dict):
        raise ReportError(f"{file} scenario_data: missing; the run's scenario is unknown")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # design-rule findings were reported at run time
        try:
            scenario = from_data(data, f"{file} scenario_data")
        except ScenarioError as exc:
            raise ReportError(f"{file} scenario_data: does not validate: {exc}") from None
    meta_file = folder / "sweep_run.json"
    if not meta_file.is_file():
        return scenario, None, {}
    meta = _read_json(meta_file)
    values = meta.get("values") if isinstance(meta, dict) else None
    sweep_file = folder.parent / "sweep.json"
    sweep = None
    if sweep_file.is_file():
        info = _read_json(sweep_file)
        sweep = str(info.get("sweep")) if isinstance(info, dict) else None
    return scenario, sweep or folder.parent.name, dict(values or {})
