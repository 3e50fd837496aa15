"""Global sensitivity of run metrics to a study's parameters (SALib's Morris and Sobol).

A study file (``monorail-sim sensitivity FILE.yaml``)::

    # scenarios/studies/sensitivity_r200_passive.yaml
    base: ../thesis_sec6_1_r200_passive.yaml   # relative to the study file
    set: {settle: 1.0}                         # optional: changed in every run
    method: morris                             # or sobol
    samples: 10                                # morris: trajectories; sobol: N (power of 2)
    seed: 1
    parameters:                                # a scenario field or a parameter-file entry
      vehicle.suspension.K6: {range: [1.0e+5, 2.0e+5], reason: "metro air springs ..."}
      dampers.force_scale: {range: [5, 20], reason: "..."}
    metrics: [front_bogie_lateral_ptp, body_roll_ptp, {max_speed: {radius: 50, cant: 0.05}}]

SALib draws the samples (Morris trajectories on ``levels`` levels, or Saltelli's sequence)
and computes the indices: Morris's mu* (the mean absolute elementary effect
``dy / (dx / range)``: the metric's change per move across the parameter's whole range, in
the metric's unit) with its bootstrap 95 % interval, mu (signed) and sigma; Sobol's S1 and
ST (shares of the variance) with their intervals. Every sample is
checked before anything runs (the parameter files with their readers, every scenario with
the schema); the runs are made as a sweep makes them (:mod:`monorail_sim.study.evaluate`).
The runs record no MCAP or Rerun file unless ``set`` asks for them.

The study folder holds ``study.json`` (the study, its samples and run names), ``params/``
(the derived parameter files), ``runs/<run>/`` (scenario runs), ``speeds/<run>/``
(maximum speeds), ``results.csv``/``.parquet`` (one row per sample: values, metrics,
status), ``indices.csv``/``.parquet`` and ``figures/<metric>.png``.
"""

from __future__ import annotations

import json
import math
import os
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from monorail_sim.study import evaluate
from monorail_sim.study.charts import COLUMNS, draw_bars
from monorail_sim.study.evaluate import metric_value, number
from monorail_sim.study.plan import Planner
from monorail_sim.study.schema import SensitivitySpec, StudyError, metric_label, read, stem

# What study.json's ``kind`` says, for the report.
KIND = "sensitivity"
# Bootstrap resamples of the confidence intervals, and their level.
RESAMPLES, CONFIDENCE = 1000, 0.95


@dataclass(frozen=True)
class Sensitivity:
    """A loaded sensitivity study, every sample checked.

    Attributes
    ----------
    path : pathlib.Path or None
        The study file.
    name : str
        Its name (``name:`` or the file's stem).
    spec : SensitivitySpec
        The file's fields.
    base : Scenario or None
        The base scenario.
    problem : dict
        SALib's problem: ``num_vars``, ``names`` (the parameter paths), ``bounds`` (the
        unit cube: each parameter's share of its range, log-scaled where ``log``).
    unit, samples : numpy.ndarray
        The samples on the unit cube and as parameter values, one row each (SALib's order).
    sets : list of ParameterSet
        The samples as checked scenario changes and derived files.
    planner : Planner
        What turns a set into its scenario.
    """

    path: Path | None
    name: str
    spec: SensitivitySpec
    base: object
    problem: dict
    unit: np.ndarray
    samples: np.ndarray
    sets: list
    planner: Planner

    @property
    def run_names(self) -> list[str]:
        """Folder name of each sample: ``0000``, ``0001``, ..."""
        return [f"{i:04d}" for i in range(len(self.samples))]

    @property
    def runs(self) -> int:
        """Model evaluations the study makes (a maximum speed counts as one)."""
        kinds = bool(self.spec.scenario_metrics) + bool(self.spec.speed_cases)
        return len(self.samples) * kinds


def draw(spec: SensitivitySpec) -> tuple[dict, np.ndarray, np.ndarray]:
    """SALib's problem (on the unit cube), its samples, and the parameter values."""
    names = list(spec.parameters)
    problem = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    if spec.method == "morris":
        from SALib.sample.morris import sample

        unit = sample(problem, spec.samples, num_levels=spec.levels, seed=spec.seed)
    else:
        from SALib.sample.sobol import sample

        unit = sample(problem, spec.samples, calc_second_order=spec.second_order,
                      seed=spec.seed)
    unit = np.asarray(unit, dtype=float)
    ranges = list(spec.parameters.values())
    values = np.array([[r.at(z) for r, z in zip(ranges, row)] for row in unit])
    return problem, unit, values.reshape(unit.shape)


def load_sensitivity(path, max_runs: int | None = None, announce=None) -> Sensitivity:
    """Read a sensitivity study and check every sample.

    Parameters
    ----------
    path : str or path-like
        The study file.
    max_runs : int, optional
        Refuse a study of more evaluations, before checking them.
    announce : callable, optional
        ``announce(runs)`` with the number of evaluations, before they are checked.

    Raises
    ------
    StudyError
        A malformed file, a parameter path that names nothing, or a sample the parameter
        files or the scenario schema refuse; located by file, line and field path.
    ScenarioError
        The base scenario does not load (named by its own file and line).
    """
    from monorail_sim.scenario import load

    spec, lines, file = read(path, SensitivitySpec)
    name = spec.name or stem(file)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        base = None if spec.base is None else load(spec.base)
    for item in {str(w.message): w for w in caught}.values():
        warnings.warn(item.message, stacklevel=2)
    problem, unit, samples = draw(spec)
    common = dict(spec.fixed)
    if spec.duration is not None:
        common["duration"] = spec.duration
    if base is not None:  # no recordings unless the study asks for them
        common = {"outputs.mcap": False, "outputs.rerun": False, **common}
    planner = Planner(file, lines, ("parameters",), problem["names"], base, common,
                      f"sensitivity study {name}")
    kinds = bool(spec.scenario_metrics) + bool(spec.speed_cases)
    if max_runs is not None and len(samples) * kinds > max_runs:
        raise StudyError(file, lines.key_line(("samples",)), "samples",
                         f"{len(samples) * kinds} evaluations, more than the {max_runs} a study"
                         " starts without being told to: give --yes (yes=True) to start it")
    if announce is not None:
        announce(len(samples) * kinds)
    sets = [planner.check(dict(zip(problem["names"], map(float, row))), f"sample {i}",
                          scenario=bool(spec.scenario_metrics))
            for i, row in enumerate(samples)]
    if spec.speed_cases and any(s.changes for s in sets):  # scenario fields on the route
        from monorail_sim.study import curving

        for case in spec.speed_cases:
            route = curving.route(case, 10.0, 30.0, planner.source("vehicle"),
                                  planner.source("dampers.params"))
            for i, pset in enumerate(sets):
                planner.scenario(pset, planner.scratch, f"sample {i} on the {case.label} route",
                                 base=route)
    return Sensitivity(None if file.startswith("<") else Path(file).resolve(), name, spec,
                       base, problem, unit, samples, sets, planner)


@dataclass
class SensitivityResult:
    """What a sensitivity study made.

    Attributes
    ----------
    results : pandas.DataFrame
        One row per sample: the parameter values, every metric, the runs' status.
    indices : pandas.DataFrame
        One row per (metric, parameter): the method's indices with their intervals.
    figures : list of pathlib.Path
        One bar chart per metric.
    folder : pathlib.Path
        The study folder.
    wall_time_s : float
        Wall time of the whole study [s].
    executed : int
        Evaluations made (the others were kept from an earlier run into the folder).
    stopped : str or None
        The signal that stopped it (the indices are then not computed).
    """

    results: object
    indices: object
    figures: list
    folder: Path
    wall_time_s: float
    executed: int = 0
    stopped: str | None = None


def run_sensitivity(study, out=None, workers: int | None = None, scheduler=None,
                    progress=None) -> SensitivityResult:
    """Make a sensitivity study's runs on Dask and compute its indices.

    Parameters
    ----------
    study : Sensitivity, str or path-like
        A loaded study or its file.
    out : path-like, optional
        The study folder; default ``runs/<study name>``. A rerun keeps the evaluations
        already made there.
    workers : int, optional
        Local Dask worker processes (default: the cores).
    scheduler : str, optional
        Address of an existing Dask scheduler instead (workers must see ``out``).
    progress : callable, optional
        ``progress(row, done, total)`` after every finished evaluation.

    Raises
    ------
    StudyError
        If the study file does not check (nothing runs).
    FolderError
        If ``out`` cannot be written or another study is writing into it.
    """
    start = time.perf_counter()
    study = study if isinstance(study, Sensitivity) else load_sensitivity(study)
    out = (Path("runs") / study.name if out is None else Path(out)).resolve()
    with evaluate.Runner(out, workers, scheduler, progress) as runner:
        _write_study(study, out)
        jobs = _jobs(study, out, runner.stop_file)
        rows = runner.run(jobs)
        results = _results(study, rows)
        _tables(out, "results", results)
        stopped = runner.stopped
        indices, figures = None, []
        if stopped is None:
            indices = analyse(study, results)
            _tables(out, "indices", indices)
            figures = bar_charts(study, indices, out / "figures")
    return SensitivityResult(results, indices, figures, out, time.perf_counter() - start,
                             runner.evaluations, stopped)


def _write_study(study: Sensitivity, out: Path) -> None:
    spec = study.spec
    data = {"kind": KIND, "study": study.name, "file": str(study.path or ""),
            "description": spec.description, "method": spec.method, "samples": spec.samples,
            "levels": spec.levels, "seed": spec.seed,
            "base": None if spec.base is None else str(spec.base),
            "parameters": {p: {"range": r.range, "reason": r.reason}
                           for p, r in spec.parameters.items()},
            "metrics": [metric_label(m) for m in spec.metrics],
            "units": {metric_label(m): _unit(m) for m in spec.metrics},
            "runs": [{"name": n, "values": s.values}
                     for n, s in zip(study.run_names, study.sets)]}
    (out / "study.json").write_text(json.dumps(data, indent=2, default=str) + "\n")


def _unit(metric) -> str:
    from monorail_sim.study.schema import metric_unit

    return "m/s" if not isinstance(metric, str) else metric_unit(metric)


def _jobs(study: Sensitivity, out: Path, stop_file: Path) -> list:
    jobs = []
    params = out / "params"
    for index, (name, pset) in enumerate(zip(study.run_names, study.sets)):
        if study.spec.scenario_metrics:
            scenario = study.planner.scenario(pset, params, f"sample {index}")
            jobs.append(evaluate.run_job(index, name, pset.values, scenario,
                                         out / "runs" / name, stop_file))
        if study.spec.speed_cases:
            files = pset.files(params, study.planner)
            jobs.append(evaluate.SpeedJob(
                index, name, pset.values, tuple(study.spec.speed_cases),
                str(files["vehicle"]), str(files["dampers.params"]), pset.changes,
                (None,) * len(study.spec.speed_cases), study.spec.tolerance,
                str(out / "speeds" / name),
                str(stop_file)))
    return jobs


def _results(study: Sensitivity, rows: list[dict]):
    import pandas as pd

    labels = [metric_label(m) for m in study.spec.metrics]
    table = []
    for index, name in enumerate(study.run_names):
        mine = [r for r in rows if r.get("index") == index]
        merged = {k: v for r in mine for k, v in r.items()}
        status = "complete" if mine and all(r.get("status") in ("complete", "diverged")
                                            for r in mine) else "failed"
        if any(r.get("status") == "interrupted" for r in mine):
            status = "interrupted"
        row = {"index": index, "run": name, **study.sets[index].values,
               **{label: metric_value(merged, label) for label in labels},
               "status": status,
               "diverged": any(r.get("status") == "diverged" for r in mine),
               "message": "; ".join(r.get("message") or "" for r in mine if r.get("message")),
               "wall_time_s": sum(number(r.get("wall_time_s")) for r in mine
                                  if r.get("wall_time_s") is not None)}
        table.append(row)
    return pd.DataFrame(table)


def analyse(study: Sensitivity, results):
    """The indices of every metric from the results table (SALib).

    A metric missing in any sample (a failed run, or a run that diverged before the metric
    could be taken) has no indices: its rows are NaN and ``note`` names the samples.
    """
    import pandas as pd

    spec = study.spec
    rows = []
    for metric in spec.metrics:
        label = metric_label(metric)
        y = results[label].to_numpy(dtype=float)
        missing = [str(r) for r, v in zip(results["run"], y) if not math.isfinite(v)]
        note = f"no value in sample(s) {', '.join(missing)}" if missing else ""
        indices = {c: [math.nan] * len(study.problem["names"]) for c in COLUMNS[spec.method]}
        if not missing:
            indices = _indices(spec, study.problem, study.unit, y)
        for i, name in enumerate(study.problem["names"]):
            rows.append({"metric": label, "unit": _unit(metric), "parameter": name,
                         **{c: float(indices[c][i]) for c in COLUMNS[spec.method]},
                         "note": note})
    return pd.DataFrame(rows)


def _indices(spec: SensitivitySpec, problem: dict, x: np.ndarray, y: np.ndarray) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a constant metric: 0 / 0 variance
        if spec.method == "morris":
            from SALib.analyze.morris import analyze

            return analyze(problem, x, y, num_resamples=RESAMPLES, conf_level=CONFIDENCE,
                           num_levels=spec.levels, seed=spec.seed)
        from SALib.analyze.sobol import analyze

        return analyze(problem, y, calc_second_order=spec.second_order,
                       num_resamples=RESAMPLES, conf_level=CONFIDENCE, seed=spec.seed)


def _tables(out: Path, stem_: str, frame) -> None:
    for suffix, write in ((".csv", lambda p: frame.to_csv(p, index=False)),
                          (".parquet", lambda p: frame.to_parquet(p, index=False))):
        partial = out / f".{stem_}{suffix}.partial"
        write(partial)
        os.replace(partial, out / f"{stem_}{suffix}")


def bar_charts(study: Sensitivity, indices, folder: Path) -> list[Path]:
    """One horizontal bar chart per metric: mu* and sigma (Morris) or S1 and ST (Sobol),
    each with its 95 % interval, parameters sorted by the first."""
    return draw_bars(study.name, study.spec.method, indices, folder)
