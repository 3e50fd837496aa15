"""A study's model evaluations on Dask: one folder each, kept across reruns, kill-safe.

Two kinds of evaluation, both run in worker processes as ``monorail-sim sweep`` runs its
runs (:mod:`monorail_sim.sweep`: the same local cluster or ``--scheduler``, the same stop
file and signal handling):

- a scenario run (:class:`monorail_sim.sweep` jobs as they are: ``summary.json``,
  ``sweep_run.json``, kept when its fingerprint matches and its status is complete or
  diverged);
- a maximum-speed evaluation (:class:`SpeedJob`): the root of the stabilizing-tire margin
  for one or more curves (:func:`monorail_sim.study.curving.max_speed`), written to
  ``speeds.json`` when every curve is done, kept when its fingerprint matches.

A killed study leaves each folder whole or marked unfinished; a rerun makes only those.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from monorail_sim import sweep as sweeps
from monorail_sim.folder import locked

SPEEDS_FILE = "speeds.json"


@dataclass(frozen=True)
class SpeedJob:
    """The maximum curving speeds of one parameter set.

    Attributes
    ----------
    index : int
        Position in the study.
    name : str
        Folder name.
    values : dict
        Parameter path -> value of this evaluation.
    cases : tuple of MaxSpeedCase
        The curves.
    vehicle, damper_params : str
        The parameter files.
    changes : dict
        Scenario field changes of every run.
    guesses : tuple of float or None
        Start speed per curve [m/s] (None: 0.95 x eq. 2.59).
    tolerance : float
        Root tolerance [m/s].
    folder, stop_file : str
        Where it writes; the file whose presence stops it.
    """

    index: int
    name: str
    values: dict
    cases: tuple
    vehicle: str
    damper_params: str
    changes: dict
    guesses: tuple
    tolerance: float
    folder: str
    stop_file: str

    @property
    def fingerprint(self) -> str:
        """SHA-256 of what decides the result (the files by content)."""
        data = {"cases": [c.model_dump() for c in self.cases], "changes": self.changes,
                "guesses": list(self.guesses), "tolerance": self.tolerance,
                "vehicle": _digest_file(self.vehicle),
                "damper_params": _digest_file(self.damper_params)}
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()


def _digest_file(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _speed_row(job: SpeedJob, data: dict, skipped: bool) -> dict:
    row = {"index": job.index, "run": job.name, **{k: v for k, v in job.values.items()},
           "status": data.get("status"), "message": data.get("message") or "",
           "skipped": skipped, "wall_time_s": data.get("wall_time_s"), "folder": job.folder}
    for case, speed in zip(job.cases, data.get("speeds") or []):
        row[case.label] = speed.get("speed")
    return row


def _run_speeds(job: SpeedJob) -> dict:
    """Make one maximum-speed evaluation in a worker; every exception is a failed row."""
    import warnings

    from monorail_sim.study.curving import Stopped, max_speed

    folder = Path(job.folder)
    wall = time.perf_counter()
    head = {"index": job.index, "name": job.name, "values": job.values,
            "fingerprint": job.fingerprint, "cases": [c.label for c in job.cases]}
    if sweeps._stop_reason(job.stop_file) is not None:
        return _speed_row(job, {"status": "interrupted", "message": "not started: the study"
                                " was stopped"}, False)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        _write(folder / SPEEDS_FILE, {**head, "status": "running"})
        speeds = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for case, guess in zip(job.cases, job.guesses):
                found = max_speed(case, Path(job.vehicle), Path(job.damper_params),
                                  job.changes or None, guess, job.tolerance,
                                  should_stop=lambda: sweeps._stop_reason(job.stop_file))
                speeds.append({"case": case.label, **found.to_json()})
        data = {**head, "status": "complete", "speeds": speeds,
                "wall_time_s": time.perf_counter() - wall}
    except Stopped as exc:
        data = {**head, "status": "interrupted", "message": str(exc)}
    except Exception as exc:  # a failed evaluation is a row; the study goes on
        data = {**head, "status": "failed", "message": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc()}
    data.setdefault("wall_time_s", time.perf_counter() - wall)
    with contextlib.suppress(OSError):
        _write(folder / SPEEDS_FILE, data)
    return _speed_row(job, data, False)


def _write(path: Path, data: dict) -> None:
    partial = path.with_name(f".{path.name}.partial")
    partial.write_text(json.dumps(data, indent=2, default=str) + "\n")
    os.replace(partial, path)


def _kept_speeds(job: SpeedJob) -> dict | None:
    try:
        data = json.loads((Path(job.folder) / SPEEDS_FILE).read_text())
    except (OSError, ValueError):
        return None
    if data.get("fingerprint") != job.fingerprint or data.get("status") != "complete":
        return None
    return data


def kept(job) -> dict | None:
    """The row of an earlier evaluation of ``job`` worth keeping, else None."""
    if isinstance(job, SpeedJob):
        data = _kept_speeds(job)
        return None if data is None else _speed_row(job, data, True)
    summary = sweeps._kept(job)
    return None if summary is None else sweeps._row(job, summary, True)


def execute(job) -> dict:
    """Make one evaluation (in a worker): a scenario run or a maximum-speed evaluation."""
    return _run_speeds(job) if isinstance(job, SpeedJob) else sweeps._execute(job)


def run_job(index: int, name: str, values: dict, scenario, folder: Path, stop_file: Path):
    """A scenario run of a study, as :mod:`monorail_sim.sweep` makes it."""
    return sweeps._Job(index, name, values, scenario, sweeps.fingerprint(scenario),
                       str(folder), str(stop_file))


def metric_value(row: dict, label: str) -> float:
    """A metric of an evaluation's row; a per-key metric without a key is its largest
    value (NaN where the row has none)."""
    if label in row and row[label] is not None:
        return number(row[label])
    keyed = [number(v) for k, v in row.items() if k.startswith(label + "[")]
    keyed = [v for v in keyed if math.isfinite(v)]
    return max(keyed) if keyed else math.nan


def number(value) -> float:
    """A cell as a float (NaN for text or None)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


class StudyStopped(RuntimeError):
    """SIGINT or SIGTERM stopped the study; its finished evaluations are kept."""


@dataclass
class Runner:
    """Runs batches of evaluations on one Dask cluster, held for the study's duration.

    Parameters
    ----------
    out : pathlib.Path
        The study folder (locked while the runner is open).
    workers : int, optional
        Local worker processes (default: the cores).
    scheduler : str, optional
        Address of an existing Dask scheduler instead.
    progress : callable, optional
        ``progress(row, done, total)`` after every finished evaluation of a batch.
    """

    out: Path
    workers: int | None = None
    scheduler: str | None = None
    progress: Callable | None = None
    evaluations: int = 0
    _stack: contextlib.ExitStack = field(default_factory=contextlib.ExitStack)
    _client: object = None

    @property
    def stop_file(self) -> Path:
        """The file that tells every evaluation under way to stop."""
        return self.out / sweeps.STOP_FILE

    def __enter__(self) -> Runner:
        if self.workers is not None and self.scheduler is not None:
            raise ValueError("give workers (a local cluster) or scheduler (an existing one),"
                             " not both")
        if self.workers is not None and self.workers < 1:
            raise ValueError(f"workers must be >= 1, got {self.workers}")
        self.out = self._stack.enter_context(locked(self.out, "study"))
        self.stop_file.unlink(missing_ok=True)
        self._stop = sweeps._SweepStop(self.stop_file)
        self._stack.enter_context(sweeps._stop_on_signals(self._stop))
        return self

    def __exit__(self, *exc) -> None:
        self._stack.close()
        self.stop_file.unlink(missing_ok=True)

    @property
    def stopped(self) -> str | None:
        """The signal that stopped the study, if one did."""
        return self._stop.requested

    def run(self, jobs: list) -> list[dict]:
        """Every job's row, in job order; kept ones are not made again.

        A signal during the batch (:attr:`stopped`) lets what is under way end and starts
        nothing more: the jobs not made have rows ``interrupted``.
        """
        rows: dict[int, dict] = {}
        todo = []
        for position, job in enumerate(jobs):
            row = kept(job)
            if row is None:
                todo.append((position, job))
            else:
                rows[position] = row
        if todo and self._stop.requested is None:
            from dask.distributed import as_completed

            if self._client is None:
                needed = self.workers or os.cpu_count() or 1
                self._client = self._stack.enter_context(
                    sweeps._client(self.workers, self.scheduler, needed))
            futures = {self._client.submit(execute, job, pure=False): (position, job)
                       for position, job in todo}
            for future in as_completed(futures, loop=self._client.loop):
                position, job = futures[future]
                try:
                    row = future.result()
                except Exception as exc:  # e.g. KilledWorker: this evaluation is lost
                    row = {"index": job.index, "run": job.name, "status": "failed",
                           "message": f"{type(exc).__name__}: {exc}"}
                future.release()
                rows[position] = row
                self.evaluations += 1
                if self.progress is not None:
                    self.progress(row, len(rows), len(jobs))
        for position, job in todo:
            rows.setdefault(position, {"index": job.index, "run": job.name,
                                       "status": "interrupted", "message": "not started"})
        return [rows[i] for i in range(len(jobs))]
