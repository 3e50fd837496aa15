"""Calibration of estimated parameters against reference values (scipy least squares).

A study file (``monorail-sim calibrate FILE.yaml``)::

    # scenarios/studies/calibrate_table_2_5.yaml
    vehicle: ../../monorail_sim/params/vehicle.yaml    # the file calibrated (default)
    targets:
      - {max_speed: {radius: 50, cant: 0.03, preload: 13000}, value: 9.15, unit: m/s,
         source: "thesis Table 2.5, UM column"}
      - {scenario: ../thesis_sec6_1_r200_passive.yaml, metric: body_roll_ptp, value: 0.05,
         unit: rad, source: "..."}
    free:                                              # estimates only
      vehicle.suspension.K6: {range: [1.0e+5, 2.0e+5], reason: "metro air springs"}
    loss: linear                                       # scipy.optimize.least_squares

The objective is the vector of relative errors ``model / reference - 1`` of every target,
minimised in the least-squares sense by :func:`scipy.optimize.least_squares` (trust-region
reflective, inside the ranges) over the free parameters scaled to [0, 1]. Its Jacobian is
a forward difference of ``step`` of each range, every column's runs made at once on Dask
with the point's own; a maximum-speed target is the root of the stabilizing-tire margin
(:mod:`monorail_sim.study.curving`) started from the speed of the last point, so that each
is a few runs. Only entries the file gives as estimates (``estimate:``, or ``calibrated:``
from an earlier calibration) may be freed: a thesis or literature value is an error naming
it. Every corner of the ranges is checked with the file's reader before anything runs.

Each evaluation has its folder under ``evaluations/``, named by what decides its result, so
a killed calibration rerun into the same folder replays the same steps from what it kept.
The folder then holds ``calibration.json`` (targets before and after, the parameters
against their ranges, every point the optimiser asked for) and the calibrated parameter
file, in which every calibrated entry's source reads ``calibrated: <targets' source>,
residual <rms> %`` and a comment above it keeps the value and source it replaced.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from monorail_sim.study import evaluate
from monorail_sim.study.evaluate import StudyStopped, metric_value
from monorail_sim.study.plan import Planner
from monorail_sim.study.schema import CalibrationSpec, StudyError, read, stem

KIND = "calibration"
# Forward-difference step of the Jacobian [share of each range]: well above the root
# tolerance's effect on a speed, well below the ranges.
STEP = 0.1
# Most corners of the ranges checked before the run (2^D up to D = 8; more: a sample).
MAX_CORNERS = 256


@dataclass(frozen=True)
class Calibration:
    """A loaded calibration, its targets and ranges checked.

    Attributes
    ----------
    path : pathlib.Path or None
        The study file.
    name : str
        Its name.
    spec : CalibrationSpec
        The file's fields.
    planner : Planner
        What writes trial values into copies of the parameter files.
    names : list of str
        The free parameters' paths.
    low, high, start : numpy.ndarray
        Their ranges and the file's values.
    scenarios : dict
        Target index -> its scenario (metric targets).
    label : str
        The targets' sources, for the calibrated entries' source.
    """

    path: Path | None
    name: str
    spec: CalibrationSpec
    planner: Planner
    names: list
    low: np.ndarray
    high: np.ndarray
    start: np.ndarray
    scenarios: dict
    label: str

    def values(self, z: np.ndarray) -> dict[str, float]:
        """Parameter path -> value at the scaled point ``z`` (0 low, 1 high)."""
        return {n: float(self.spec.free[n].at(float(v))) for n, v in zip(self.names, z)}

    @property
    def z_start(self) -> np.ndarray:
        """The file's values, scaled."""
        return np.array([self.spec.free[n].share(v) for n, v in zip(self.names, self.start)])


def load_calibration(path) -> Calibration:
    """Read a calibration file and check it.

    Raises
    ------
    StudyError
        A malformed file; a freed entry that names nothing, is not an estimate, or whose
        file value lies outside its range; a corner of the ranges the parameter file's
        reader refuses; a metric target whose scenario uses another vehicle file.
    """
    from monorail_sim.scenario import load

    spec, lines, file = read(path, CalibrationSpec)
    name = spec.name or stem(file)
    planner = Planner(file, lines, ("free",), list(spec.free), None, {},
                      f"calibration {name}",
                      sources={"vehicle": spec.vehicle, "dampers.params": spec.damper_params})
    for path_, entry in planner.entries.items():
        if not entry.estimated:
            raise planner.error(path_, f"{entry.key} of {entry.file.name} is not an estimate"
                                f" (source: {entry.source!r}): only estimated entries may be"
                                " freed", key_line=True)
        low, high = spec.free[path_].range
        if not low <= entry.value <= high:
            raise planner.error(path_, f"the file's value {entry.value:g} {entry.unit} lies"
                                f" outside the range [{low:g}, {high:g}]")
    names = list(spec.free)
    low = np.array([spec.free[n].range[0] for n in names])
    high = np.array([spec.free[n].range[1] for n in names])
    start = np.array([planner.entries[n].value for n in names])
    corners = list(itertools.product((0.0, 1.0), repeat=len(names)))
    if len(corners) > MAX_CORNERS:
        corners = [tuple(c) for c in np.random.default_rng(0).integers(0, 2, (MAX_CORNERS,
                                                                            len(names)))]
    for index, corner in enumerate(corners):
        planner.check({n: spec.free[n].at(float(z)) for n, z in zip(names, corner)},
                      f"corner {index} of the ranges", scenario=False)
    scenarios = {}
    for index, target in enumerate(spec.targets):
        if target.scenario is None:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scenario = load(target.scenario)
        if Path(scenario.vehicle).resolve() != Path(spec.vehicle).resolve():
            raise StudyError(file, lines.value_line(("targets", index, "scenario")),
                             f"targets[{index}].scenario",
                             f"runs the vehicle file {scenario.vehicle}, not the calibrated"
                             f" {spec.vehicle}")
        scenarios[index] = scenario
    label = "; ".join(dict.fromkeys(t.source for t in spec.targets))
    return Calibration(None if file.startswith("<") else Path(file).resolve(), name, spec,
                       planner, names, low, high, start, scenarios, label)


@dataclass
class Point:
    """One point the optimiser asked for: values, the model's values, relative errors."""

    values: dict
    model: list
    residuals: list

    @property
    def rms_pct(self) -> float:
        """RMS of the relative errors [%]."""
        return 100.0 * math.sqrt(float(np.mean(np.square(self.residuals))))


@dataclass
class _Objective:
    """The relative errors at scaled points, evaluated in batches on the runner."""

    cal: Calibration
    runner: evaluate.Runner
    out: Path
    points: dict = field(default_factory=dict)   # scaled point (tuple) -> Point
    order: list = field(default_factory=list)    # the points in the order asked
    guesses: dict = field(default_factory=dict)  # target index -> last speed [m/s]
    trials: int = 0
    checkpoint: object = None                    # called after every batch

    def batch(self, zs: list[np.ndarray]) -> list[Point]:
        new = [z for z in dict.fromkeys(tuple(map(float, z)) for z in zs)
               if z not in self.points]
        jobs, where = [], []
        guesses = dict(self.guesses)  # one warm start for the whole batch
        for z in new:
            self.trials += 1
            pset = self.cal.planner.check(self.cal.values(np.array(z)), f"trial {self.trials}",
                                          scenario=False)
            files = pset.files(self.out / "params", self.cal.planner)
            for index, target in enumerate(self.cal.spec.targets):
                jobs.append(self._job(index, target, pset, files, guesses.get(index)))
                where.append((z, index))
        rows = self.runner.run(jobs)
        if self.runner.stopped is not None:
            raise StudyStopped(f"stopped by {self.runner.stopped}: a rerun into {self.out}"
                               " goes on from the evaluations it kept")
        model: dict = {z: [math.nan] * len(self.cal.spec.targets) for z in new}
        for (z, index), row, job in zip(where, rows, jobs):
            target = self.cal.spec.targets[index]
            if row.get("status") != "complete":
                raise StudyError(str(self.cal.path or "<string>"), None,
                                 f"targets[{index}]", f"{target.label} at"
                                 f" {self.cal.values(np.array(z))}: the evaluation"
                                 f" {row.get('status')}: {row.get('message')} ({job.folder})")
            model[z][index] = metric_value(row, target.label if target.max_speed else
                                           target.metric)
        for z in new:
            reference = np.array([t.value for t in self.cal.spec.targets])
            values = np.array(model[z])
            self.points[z] = Point(self.cal.values(np.array(z)), values.tolist(),
                                   (values / reference - 1.0).tolist())
        if new:  # the next batch starts its roots from this one's first point
            for index, target in enumerate(self.cal.spec.targets):
                if target.max_speed is not None:
                    self.guesses[index] = self.points[new[0]].model[index]
        for z in zs:
            self.order.append(self.points[tuple(map(float, z))])
        if new and self.checkpoint is not None:
            self.checkpoint()
        return [self.points[tuple(map(float, z))] for z in zs]

    def _job(self, index: int, target, pset, files: dict, guess):
        """One target's evaluation at one point, its folder named by what decides it."""
        from monorail_sim.scenario import override

        spec = self.cal.spec
        stop = self.runner.stop_file
        vehicle, dampers = str(files["vehicle"]), str(files["dampers.params"])
        key = [vehicle, dampers, target.label] + (
            [guess, spec.tolerance] if target.max_speed is not None else [])
        name = f"{index:02d}-{hashlib.sha256(json.dumps(key).encode()).hexdigest()[:16]}"
        folder = self.out / "evaluations" / name
        if target.max_speed is not None:
            return evaluate.SpeedJob(index, name, pset.values, (target.max_speed,), vehicle,
                                     dampers, {}, (guess,), spec.tolerance, str(folder),
                                     str(stop))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the scenario's findings were given at its load
            scenario = override(self.cal.scenarios[index], {
                "vehicle": vehicle, "dampers.params": dampers, "outputs.mcap": False,
                "outputs.rerun": False})
        return evaluate.run_job(index, name, pset.values, scenario, folder, stop)

    def fun(self, z: np.ndarray) -> np.ndarray:
        return np.array(self.batch([z])[0].residuals)

    def jac(self, z: np.ndarray) -> np.ndarray:
        steps = [STEP if z[j] + STEP <= 1.0 else -STEP for j in range(len(z))]
        shifted = []
        for j, h in enumerate(steps):
            moved = np.array(z, dtype=float)
            moved[j] += h
            shifted.append(moved)
        points = self.batch([z, *shifted])
        base = np.array(points[0].residuals)
        return np.column_stack([(np.array(p.residuals) - base) / h
                                for p, h in zip(points[1:], steps)])


@dataclass
class CalibrationResult:
    """What a calibration made.

    Attributes
    ----------
    before, after : Point
        The file's values and the calibrated ones.
    files : dict
        Scenario field (``vehicle``, ``dampers.params``) -> the calibrated file written.
    folder : pathlib.Path
        The study folder.
    evaluations : int
        Points the optimiser asked for (each runs every target).
    message : str
        The optimiser's own account of why it stopped.
    wall_time_s : float
        Wall time [s].
    summary : str
        The before/after text the command prints.
    """

    before: Point
    after: Point
    files: dict
    folder: Path
    evaluations: int
    message: str
    wall_time_s: float
    summary: str = ""


def run_calibration(cal, out=None, workers: int | None = None, scheduler=None,
                    progress=None) -> CalibrationResult:
    """Calibrate the free parameters to the targets and write the calibrated file.

    Parameters
    ----------
    cal : Calibration, str or path-like
        A loaded calibration or its file.
    out : path-like, optional
        The study folder; default ``runs/<name>``.
    workers, scheduler, progress
        As :func:`monorail_sim.study.sensitivity.run_sensitivity`.

    Raises
    ------
    StudyError
        If the file does not check, or an evaluation fails (the message names it).
    StudyStopped
        If SIGINT or SIGTERM stopped it (a rerun goes on from what was kept).
    """
    from scipy.optimize import least_squares

    start = time.perf_counter()
    cal = cal if isinstance(cal, Calibration) else load_calibration(cal)
    out = (Path("runs") / cal.name if out is None else Path(out)).resolve()
    with evaluate.Runner(out, workers, scheduler, progress) as runner:
        objective = _Objective(cal, runner, out)
        before = objective.batch([cal.z_start])[0]

        def write(message: str) -> CalibrationResult:
            """The best point so far as the result: files, calibration.json, summary."""
            best = min(objective.points.values(),
                       key=lambda p: float(np.sum(np.square(p.residuals))))
            result = CalibrationResult(before, best, write_calibrated(cal, best, out), out,
                                       len(objective.points), message,
                                       time.perf_counter() - start)
            result.summary = summary(cal, result)
            _write_json(cal, result, objective, out)
            (out / "calibration.md").write_text(result.summary + "\n")
            return result

        # after every batch: a killed calibration leaves its best point so far
        objective.checkpoint = lambda: write("running: the best point so far")
        fit = least_squares(objective.fun, cal.z_start, jac=objective.jac, bounds=(0.0, 1.0),
                            loss=cal.spec.loss, max_nfev=cal.spec.max_evaluations,
                            xtol=1e-3, ftol=1e-4, gtol=1e-6, x_scale=1.0)
        result = write(str(fit.message))
    return result


def write_calibrated(cal: Calibration, best: Point, out: Path) -> dict:
    """Write the calibrated parameter file(s) into ``out``: every calibrated entry's source
    says so, a comment above it keeps what it replaced."""
    residual = f"residual {best.rms_pct:.2g} %"
    source = {p: f"calibrated: {cal.label}, {residual}" for p in cal.names}
    comment = {}
    for path in cal.names:
        entry = cal.planner.entries[path]
        comment[path] = (f"calibration {cal.name} (was {entry.value:g} {entry.unit},"
                         f" source {entry.source!r})")
    values = {p: float(f"{v:.5g}") for p, v in best.values.items()}  # what the data carry
    pset = cal.planner.check(values, "the calibrated values", source=source,
                             comment=comment, scenario=False)
    written = {}
    study = cal.name + (f", {cal.path.name}" if cal.path else "")
    head = (f"# Calibrated by `monorail-sim calibrate` ({study}) from"
            f" {Path(cal.planner.source('vehicle')).name}: the entries it moved say so in\n"
            "# their source, the value and source they replaced in the comment above them."
            f" RMS of the targets'\n# relative errors: {best.rms_pct:.2f} %.\n")
    for field_, text in pset.texts.items():
        text = head + text
        stem_ = cal.spec.output or f"{cal.name}.yaml"
        if field_ != "vehicle":
            stem_ = stem_.replace(".yaml", "") + "_mr_damper.yaml"
        target = out / stem_
        target.write_text(text, encoding="utf-8")
        written[field_] = target
    return written


def summary(cal: Calibration, result: CalibrationResult) -> str:
    """The before/after table of the targets and the parameters against their ranges."""
    lines = [f"calibration {cal.name}: {result.evaluations} points ({result.message})",
             "", "target | reference | before | after", "---|---|---|---"]
    for index, target in enumerate(cal.spec.targets):
        b, a = result.before.model[index], result.after.model[index]
        lines.append(f"{target.label} | {target.value:g} {target.unit} | {b:.4g}"
                     f" ({100 * result.before.residuals[index]:+.2f} %) | {a:.4g}"
                     f" ({100 * result.after.residuals[index]:+.2f} %)")
    lines.append(f"RMS of the relative errors | | {result.before.rms_pct:.2f} % |"
                 f" {result.after.rms_pct:.2f} %")
    lines += ["", "parameter | range | file | calibrated | where in the range",
              "---|---|---|---|---"]
    for name, low, high, old in zip(cal.names, cal.low, cal.high, cal.start):
        new = result.after.values[name]
        share = cal.spec.free[name].share(new)
        where = ("at the lower bound" if share < 0.01 else "at the upper bound" if share > 0.99
                 else f"{100 * share:.0f} %")
        unit = cal.planner.entries[name].unit
        lines.append(f"{name} | [{low:g}, {high:g}] {unit} | {old:g} | {new:.5g} | {where}")
    lines += ["", "wrote " + ", ".join(str(p) for p in result.files.values())]
    return "\n".join(lines)


def _write_json(cal: Calibration, result: CalibrationResult, objective: _Objective,
                out: Path) -> None:
    targets = []
    for index, target in enumerate(cal.spec.targets):
        targets.append({"label": target.label, "value": target.value, "unit": target.unit,
                        "source": target.source,
                        "before": result.before.model[index],
                        "after": result.after.model[index],
                        "before_error": result.before.residuals[index],
                        "after_error": result.after.residuals[index]})
    parameters = [{"path": n, "range": [float(lo), float(hi)], "file": float(v),
                   "calibrated": result.after.values[n],
                   "share": cal.spec.free[n].share(result.after.values[n]),
                   "unit": cal.planner.entries[n].unit,
                   "reason": cal.spec.free[n].reason}
                  for n, lo, hi, v in zip(cal.names, cal.low, cal.high, cal.start)]
    data = {"kind": KIND, "study": cal.name, "file": str(cal.path or ""),
            "description": cal.spec.description, "loss": cal.spec.loss,
            "message": result.message, "evaluations": result.evaluations,
            "wall_time_s": result.wall_time_s,
            "rms_before_pct": result.before.rms_pct, "rms_after_pct": result.after.rms_pct,
            "targets": targets, "parameters": parameters,
            "files": {k: str(v) for k, v in result.files.items()},
            "points": [{"values": p.values, "model": p.model, "rms_pct": p.rms_pct}
                       for p in objective.order]}
    (out / "calibration.json").write_text(json.dumps(data, indent=2) + "\n")
