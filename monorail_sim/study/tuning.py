"""Tuning of a controller's parameters for a metric under constraints.

A study file (``monorail-sim tune FILE.yaml``)::

    # scenarios/studies/tune_blf_r200.yaml
    base: ../thesis_sec6_1_r200_blf.yaml    # the route the controller is tuned on
    controller: blf
    params:
      kappa1: {range: [50, 5000], reason: "...", log: true}
      kappa2: {range: [50, 5000], reason: "...", log: true}
    objective: comfort_vertical_wk           # minimised
    constraints: ["nsd_ptp <= 1", "front_bogie_lateral_ptp <= 0.07"]
    models: [reduced, full]                  # optimised on the first, verified on all

The search is :func:`scipy.optimize.differential_evolution` (seeded, a population of
``POPSIZE`` x the parameter count, started from the controller's defaults) over the
parameters' shares of their ranges, on the first model; each generation's runs are made at
once on Dask (:mod:`monorail_sim.study.evaluate`). A point that breaks a constraint ranks
behind every point that keeps them all, by how far it breaks them (relative to the bound).
The best point is then run on every model beside the controller's defaults and passive
dampers: ``tune.json`` holds that table and the tuned controller block, ``controller.yaml``
the block ready to paste into a scenario.

Every corner of the ranges is checked with the controller's own checks on every model
before anything runs; the same scenario on the reduced model leaves out what only the full
model has (its tire models, its settling).
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from monorail_sim.study import evaluate
from monorail_sim.study.evaluate import StudyStopped, metric_value
from monorail_sim.study.schema import StudyError, TuneSpec, metric_unit, read, stem

KIND = "tune"
# Population of the differential evolution per tuned parameter.
POPSIZE = 5
# Rank of a point that breaks a constraint: behind every feasible one.
INFEASIBLE = 1.0e6
# Most corners of the ranges checked before the run.
MAX_CORNERS = 64


def on_model(scenario, model: str):
    """The scenario on another model: the fields that model has not are left out."""
    from monorail_sim.scenario import from_data, to_data
    from monorail_sim.scenario.schema import scenario_class

    if scenario.model == model:
        return scenario
    data = {**to_data(scenario), "model": model}
    keep = scenario_class(data).model_fields
    data = {k: v for k, v in data.items() if k in keep}
    base = scenario.source_path.parent if scenario.source_path else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the route's findings were given at its load
        moved = from_data(data, str(scenario.source_path or "<tune>"), base)
    moved._source_path, moved._source_text = scenario.source_path, scenario.source_text
    return moved


@dataclass(frozen=True)
class Tuning:
    """A loaded tuning, every corner of its ranges checked.

    Attributes
    ----------
    path : pathlib.Path or None
        The study file.
    name : str
        Its name.
    spec : TuneSpec
        The file's fields.
    bases : dict
        Model -> the base scenario on it, the controller to tune in it (no recordings).
    default : dict
        The controller's parameters before tuning (the base's, if it runs this controller).
    start : dict
        The tuned parameters' values before tuning (``default``, else the controller's own
        defaults): the search's first point where they lie in the ranges.
    """

    path: Path | None
    name: str
    spec: TuneSpec
    bases: dict
    default: dict
    start: dict

    def params(self, z) -> dict:
        """The controller's parameters at the scaled point ``z``."""
        return {**self.default, **{n: float(r.at(float(v))) for (n, r), v in
                                   zip(self.spec.params.items(), z)}}

    def scenario(self, model: str, params: dict | None, controller: str | None = None):
        """The base on ``model`` with the controller's parameters (or another controller)."""
        from monorail_sim.scenario import override

        spec = {"name": controller or self.spec.controller,
                "params": {} if controller else dict(params or {})}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return override(self.bases[model], {"controller": spec})


def load_tuning(path) -> Tuning:
    """Read a tuning file and check it.

    Raises
    ------
    StudyError
        A malformed file, an unknown controller or parameter, or a corner of the ranges
        the controller's checks refuse on some model.
    """
    from monorail_sim import registry
    from monorail_sim.scenario import ScenarioError, load, override

    spec, lines, file = read(path, TuneSpec)
    name = spec.name or stem(file)

    def error(at: tuple, message: str, key: bool = False) -> StudyError:
        from monorail_sim.scenario.errors import format_path

        line = lines.key_line(at) if key else lines.value_line(at)
        return StudyError(file, line, format_path(at), message)

    installed = registry.names(registry.CONTROLLERS)
    if spec.controller not in installed:
        raise error(("controller",), f"unknown controller {spec.controller!r}; installed:"
                    f" {', '.join(installed)}")
    cls = registry.load(registry.CONTROLLERS, spec.controller)
    fields = {f.name: f for f in dataclasses.fields(cls.Params)}
    for key in spec.params:
        if key not in fields:
            raise error(("params", key), f"{spec.controller} has no parameter {key!r}; its"
                        f" parameters: {', '.join(fields) or 'none'}", key=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = load(spec.base)
    default = dict(base.controller.params) if base.controller.name == spec.controller else {}
    quiet = {"outputs.mcap": False, "outputs.rerun": False}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            start = override(base, quiet)
            bases = {m: on_model(start, m) for m in spec.models}
    except ScenarioError as exc:
        raise error(("base",), f"the base on the models {spec.models}: {exc}") from None
    start = {k: default.get(k, fields[k].default) for k in spec.params}
    tuning = Tuning(None if file.startswith("<") else Path(file).resolve(), name, spec,
                    bases, default, start)
    corners = list(itertools.product((0.0, 1.0), repeat=len(spec.params)))[:MAX_CORNERS]
    for index, corner in enumerate(corners):
        params = tuning.params(corner)
        for model in spec.models:
            try:
                tuning.scenario(model, params)
            except ScenarioError as exc:
                key = next((k for k in spec.params if k in exc.message), next(iter(spec.params)))
                raise error(("params", key), f"corner {index} of the ranges ({params}) on the"
                            f" {model} model: {exc.message}") from None
    return tuning


@dataclass
class _Search:
    """The first model's runs, batch by batch, and the rank of every point."""

    tuning: Tuning
    runner: evaluate.Runner
    out: Path
    ranks: dict = field(default_factory=dict)    # scaled point -> rank
    rows: dict = field(default_factory=dict)     # scaled point -> metrics row
    order: list = field(default_factory=list)

    def jobs(self, model: str, params_list: list[dict], controller: str | None = None):
        jobs = []
        for index, params in enumerate(params_list):
            key = json.dumps([model, controller or self.tuning.spec.controller, params],
                             sort_keys=True)
            name = f"{model}-{hashlib.sha256(key.encode()).hexdigest()[:16]}"
            jobs.append(evaluate.run_job(index, name, params, self.tuning.scenario(
                model, params, controller), self.out / "evaluations" / name,
                self.runner.stop_file))
        return jobs

    def run(self, jobs: list) -> list[dict]:
        rows = self.runner.run(jobs)
        if self.runner.stopped is not None:
            raise StudyStopped(f"stopped by {self.runner.stopped}: a rerun into {self.out}"
                               " goes on from the runs it kept")
        spec = self.tuning.spec
        file = str(self.tuning.path or "<string>")
        for row, job in zip(rows, jobs):
            if row.get("status") != "complete":
                raise StudyError(file, None, "params", f"the run with {job.values}"
                                 f" {row.get('status')}: {row.get('message')} ({job.folder})")
            for metric in [spec.objective] + [c.metric for c in spec.parsed_constraints]:
                if not math.isfinite(metric_value(row, metric)):
                    raise StudyError(file, None, "objective", f"the {job.scenario.model}"
                                     f" model's run gives no {metric} ({job.folder})")
        return rows

    def rank(self, row: dict) -> float:
        spec = self.tuning.spec
        broken = 0.0
        for c in spec.parsed_constraints:
            value = metric_value(row, c.metric)
            excess = value - c.value if c.op == "<=" else c.value - value
            broken += max(0.0, excess) / max(abs(c.value), 1e-12)
        objective = metric_value(row, spec.objective)
        return objective if broken == 0.0 else INFEASIBLE * (1.0 + broken)

    def __call__(self, _func, population) -> list[float]:
        """The ``workers`` map of differential evolution: one batch per generation."""
        points = [tuple(map(float, z)) for z in population]
        new = [z for z in dict.fromkeys(points) if z not in self.ranks]
        if new:
            model = self.tuning.spec.models[0]
            rows = self.run(self.jobs(model, [self.tuning.params(z) for z in new]))
            for z, row in zip(new, rows):
                self.rows[z], self.ranks[z] = row, self.rank(row)
                self.order.append(z)
        return [self.ranks[z] for z in points]


@dataclass
class TuneResult:
    """What a tuning made.

    Attributes
    ----------
    params : dict
        The tuned controller parameters.
    block : str
        The controller block, ready to paste into a scenario.
    table : list of dict
        Per model and controller (tuned, default, passive): the objective and the
        constrained metrics.
    folder : pathlib.Path
        The study folder.
    runs : int
        Runs of the search.
    wall_time_s : float
        Wall time [s].
    summary : str
        The text the command prints.
    """

    params: dict
    block: str
    table: list
    folder: Path
    runs: int
    wall_time_s: float
    summary: str = ""


def run_tuning(tuning, out=None, workers: int | None = None, scheduler=None,
               progress=None) -> TuneResult:
    """Tune the controller on the first model, verify on every model, write the results.

    ``tuning`` is a :class:`Tuning` or its file; ``out`` (default ``runs/<name>``),
    ``workers``, ``scheduler`` and ``progress`` are those of
    :func:`monorail_sim.study.calibration.run_calibration`, and so are the errors
    (:class:`StudyError` for a file that does not check or a failed run,
    :class:`StudyStopped` for a signal: a rerun goes on from the runs it kept).
    """
    from scipy.optimize import differential_evolution

    start = time.perf_counter()
    tuning = tuning if isinstance(tuning, Tuning) else load_tuning(tuning)
    spec = tuning.spec
    out = (Path("runs") / tuning.name if out is None else Path(out)).resolve()
    ranges = list(spec.params.values())
    with evaluate.Runner(out, workers, scheduler, progress) as runner:
        search = _Search(tuning, runner, out)
        d = len(ranges)
        generations = max(1, spec.max_evaluations // (POPSIZE * d) - 1)
        x0 = [r.share(tuning.start[n]) if isinstance(tuning.start[n], (int, float))
              and r.range[0] <= tuning.start[n] <= r.range[1] else None
              for n, r in spec.params.items()]
        fit = differential_evolution(
            lambda z: search.ranks[tuple(map(float, z))], [(0.0, 1.0)] * d,
            popsize=POPSIZE, maxiter=generations, seed=spec.seed, polish=False,
            updating="deferred", workers=search, tol=0.0,
            init="sobol" if d > 1 else "latinhypercube", x0=None if None in x0 else x0)
        best = min(search.ranks, key=search.ranks.get)
        tuned = tuning.params(best)
        table = verify(tuning, search, tuned)
        block = controller_block(spec.controller, tuned)
        result = TuneResult(tuned, block, table, out, len(search.order),
                            time.perf_counter() - start)
        result.summary = summary(tuning, result, str(fit.message))
        _write(tuning, result, search, out)
    return result


def verify(tuning: Tuning, search: _Search, tuned: dict) -> list[dict]:
    """Tuned, default and passive on every model: the objective and the constraints."""
    spec = tuning.spec
    metrics = [spec.objective] + [c.metric for c in spec.parsed_constraints]
    table = []
    for model in spec.models:
        cases = (("tuned", tuned, None), ("default", tuning.default, None),
                 ("passive", {}, "passive"))
        jobs = [search.jobs(model, [params], controller)[0] for _, params, controller in cases]
        for (label, params, _), row in zip(cases, search.run(jobs)):
            table.append({"model": model, "controller": label, "params": params,
                          "values": {m: metric_value(row, m) for m in dict.fromkeys(metrics)},
                          "feasible": search.rank(row) < INFEASIBLE})
    return table


def controller_block(name: str, params: dict) -> str:
    """The controller block of a scenario, four significant digits a gain."""
    shown = ", ".join(f"{k}: {float(f'{v:.4g}')!r}" if isinstance(v, float) else f"{k}: {v!r}"
                      for k, v in params.items())
    return f"controller: {{name: {name}, params: {{{shown}}}}}\n"


def summary(tuning: Tuning, result: TuneResult, message: str) -> str:
    """The tuned parameters and the tuned/default/passive table."""
    spec = tuning.spec
    metrics = list(dict.fromkeys([spec.objective] + [c.metric for c in
                                                     spec.parsed_constraints]))
    lines = [f"tuning {tuning.name}: {spec.controller} for {spec.objective}"
             f" ({result.runs} runs of the {spec.models[0]} model; {message})", "",
             "model: controller | " + " | ".join(f"{m} [{metric_unit(m)}]" for m in metrics),
             "---|" + "---|" * len(metrics)]
    for row in result.table:
        cells = " | ".join(f"{row['values'][m]:.4g}" for m in metrics)
        mark = "" if row["feasible"] else " (breaks a constraint)"
        lines.append(f"{row['model']}: {row['controller']}{mark} | {cells}")
    lines += ["", "constraints: " + (", ".join(spec.constraints) or "none"), "",
              "paste into a scenario:", result.block.rstrip()]
    return "\n".join(lines)


def _write(tuning: Tuning, result: TuneResult, search: _Search, out: Path) -> None:
    spec = tuning.spec
    metrics = list(dict.fromkeys([spec.objective] + [c.metric for c in
                                                     spec.parsed_constraints]))
    data = {"kind": KIND, "study": tuning.name, "file": str(tuning.path or ""),
            "controller": spec.controller, "objective": spec.objective,
            "constraints": spec.constraints, "models": spec.models, "params": result.params,
            "block": result.block, "runs": result.runs, "wall_time_s": result.wall_time_s,
            "columns": [f"{m} [{metric_unit(m)}]" for m in metrics],
            "rows": [{"label": f"{r['model']}: {r['controller']}",
                      "values": [r["values"][m] for m in metrics]} for r in result.table],
            "table": result.table,
            "notes": [f"tuned on the {spec.models[0]} model, {result.runs} runs;"
                      f" constraints: {', '.join(spec.constraints) or 'none'}",
                      f"tuned: {result.block.strip()}"],
            "ranges": {n: {"range": r.range, "log": r.log, "reason": r.reason}
                       for n, r in spec.params.items()},
            "search": [{"params": tuning.params(z), "rank": search.ranks[z]}
                       for z in search.order]}
    (out / "tune.json").write_text(json.dumps(data, indent=2, default=float) + "\n")
    (out / "controller.yaml").write_text(result.block)
    (out / "tune.md").write_text(result.summary + "\n")
