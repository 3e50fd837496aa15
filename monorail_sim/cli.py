"""The ``monorail-sim`` command line: a thin layer over the Python API."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import click

from monorail_sim import __version__


def _fail(message: str) -> None:
    click.echo(f"error: {message}", err=True)
    sys.exit(1)


def _load(path: Path):
    """Load a scenario, turning its warnings into messages on stderr."""
    from monorail_sim.scenario import load

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scenario = load(path)
    for w in caught:
        click.echo(f"warning: {w.message}", err=True)
    return scenario


def program() -> None:
    """The ``monorail-sim`` program (the console script): the command line in a process of
    its own, which ends with the command.

    Unlike :func:`main` called from Python (a notebook, click's test runner), a command may
    then change what the process imports: ``run`` has pyarrow convert without pandas
    (:func:`~monorail_sim.run.convert_without_pandas`).
    """
    main(obj={"own_process": True})


def _own_process() -> bool:
    """Whether the command runs in a process of its own (:func:`program`)."""
    return bool((click.get_current_context().obj or {}).get("own_process"))


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="monorail-sim")
def main() -> None:
    """Co-simulation of straddle-type monorail vehicles with semi-active MR dampers."""


@main.command()
@click.argument("files", nargs=-1, required=True, type=click.Path(path_type=Path))
def validate(files: tuple[Path, ...]) -> None:
    """Check scenario files; stop with the first error (file:line field: message)."""
    from monorail_sim.scenario import ScenarioError

    for path in files:
        try:
            _load(path)
        except ScenarioError as exc:
            _fail(str(exc))
        click.echo(f"ok {path}")


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path))
@click.option("--out", "out", type=click.Path(path_type=Path), default=Path("track.csv"),
              show_default=True, help="CSV file to write.")
@click.option("--step", type=float, default=0.1, show_default=True, help="Station spacing [m].")
@click.option("--plot", "plot_path", type=click.Path(path_type=Path), default=None,
              help="Also draw plan view, curvature/cant and roughness to this PNG.")
def track(scenario: Path, out: Path, step: float, plot_path: Path | None) -> None:
    """Export a scenario's guideway (geometry and roughness) as CSV."""
    from monorail_sim.scenario import ScenarioError
    from monorail_sim.track import export
    from monorail_sim.track.guideway import Guideway

    try:
        sc = _load(scenario)
    except ScenarioError as exc:
        _fail(str(exc))
    if not step > 0:
        _fail(f"--step: must be > 0 m, got {step}")
    _route(sc, "track export")
    guideway = Guideway.from_scenario(sc)
    columns = export.sample(guideway, step)
    out.parent.mkdir(parents=True, exist_ok=True)
    export.write_csv(out, columns)
    click.echo(f"wrote {out} ({len(columns['s'])} rows, {guideway.alignment.length:.1f} m)")
    if plot_path is not None:
        plot_path.parent.mkdir(parents=True, exist_ok=True)
        export.plot(plot_path, columns, title=sc.name)
        click.echo(f"wrote {plot_path}")


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path))
@click.option("--out", "out", type=click.Path(path_type=Path), default=None,
              help="Output folder (default: runs/<scenario name>).")
@click.option("--duration", type=float, default=None, help="Recorded time [s] (default: to the end).")
@click.option("--controller", default=None, help="Override the scenario's controller by name.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--region", default=None,
              help="Metrics over straight, transition, circular, or S_START,S_END [m]; "
                   "quarter car: random, ramp, bump or T_START,T_END [s].")
def run(scenario: Path, out: Path | None, duration: float | None, controller: str | None,
        quiet: bool, region: str | None) -> None:
    """Run a scenario and write summary.json (with its metrics)."""
    from monorail_sim.folder import FolderError
    from monorail_sim.scenario import ScenarioError

    try:
        sc = _load(scenario)
    except ScenarioError as exc:
        _fail(str(exc))
    # each option is checked as the scenario's own field would be
    sc = _option(sc, "--controller", "controller.name", controller)
    sc = _option(sc, "--region", "metrics.region", None if region is None else _region(region))
    sc = _option(sc, "--duration", "duration", duration)
    out = out if out is not None else Path("runs") / sc.name
    if sc.outputs.rerun and _own_process():  # it ends with the run: pyarrow without pandas
        from monorail_sim.run import convert_without_pandas

        convert_without_pandas()
    try:
        result, summary = _run_with_progress(sc, out, not quiet and sys.stderr.isatty())
    except FolderError as exc:
        _fail(f"--out: {exc}")
    except Exception as exc:  # the summary says failed, with the same reason
        _fail(f"{scenario}: the run failed: {type(exc).__name__}: {exc}"
              f" ({out / 'summary.json'} says failed)")
    click.echo(f"{summary['status']}: {summary['simulated_time_s']:.2f} s simulated in "
               f"{summary['wall_time_s']:.1f} s ({summary['real_time_factor']:.1f}x real time); "
               f"wrote {out / 'summary.json'}")
    if summary["status"] != "complete":
        _fail(summary["message"])


def _run_with_progress(sc, out: Path, show: bool):
    """``run_scenario`` with a progress bar on stderr if ``show``."""
    from monorail_sim.run import run_scenario

    if show:
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        columns = (TextColumn("{task.description}"), BarColumn(),
                   TextColumn("{task.completed:.1f}/{task.total:.1f} s sim"),
                   TextColumn("{task.fields[rtf]}"), TimeRemainingColumn())
        with Progress(*columns, transient=True) as bar:
            task = bar.add_task(sc.name, total=sc.end_time, rtf="")
            start = [None]

            def progress(t: float, t_end: float) -> None:
                import time as _t

                now = _t.perf_counter()
                start[0] = start[0] or now
                rtf = f"{t / (now - start[0]):.1f}x real time" if now > start[0] else ""
                bar.update(task, completed=t, rtf=rtf)

            return run_scenario(sc, out, progress=progress)
    return run_scenario(sc, out)


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path), required=False)
@click.option("--model", type=click.Choice(["full", "reduced"]), default="full",
              show_default=True, help="full: beside the bare mj_step; reduced: the whole route.")
@click.option("--seconds", type=float, default=10.0, show_default=True,
              help="Simulated time per repeat [s] (full model).")
@click.option("--repeats", type=int, default=3, show_default=True)
@click.option("--sweep", "sweep_file", type=click.Path(path_type=Path), default=None,
              help="Instead: time this sweep on --workers processes and on one "
                   "(scenarios/sweeps/thesis_table_6_1.yaml for the README's figure).")
@click.option("--workers", type=int, default=None, help="Workers of --sweep (default: cores).")
@click.option("--flagship", is_flag=True,
              help="Time the flagship command in a fresh interpreter: set-up, then the run.")
def bench(scenario: Path | None, model: str, seconds: float, repeats: int,
          sweep_file: Path | None, workers: int | None, flagship: bool) -> None:
    """Time the co-simulation (or the reduced model, or a sweep); print JSON."""
    import json

    from monorail_sim.bench import bench as run_bench
    from monorail_sim.scenario import ScenarioError

    if sweep_file is not None:
        from monorail_sim.bench import bench_sweep
        from monorail_sim.sweep import SweepError

        try:
            click.echo(json.dumps(bench_sweep(sweep_file, workers=workers), indent=2))
        except (SweepError, ValueError) as exc:
            _fail(str(exc))
        return

    default = ("thesis_sec6_1_r200_blf.yaml" if flagship else "thesis_sec6_1_r200_passive.yaml"
               if model == "full" else "thesis_sec2_4_validation.yaml")
    path = scenario or Path(__file__).resolve().parents[1] / "scenarios" / default
    try:
        sc = _load(path)
    except ScenarioError as exc:
        _fail(str(exc))
    _route(sc, "bench")
    if model == "reduced":
        from monorail_sim.compare import bench_reduced

        click.echo(json.dumps(bench_reduced(sc, repeats=repeats), indent=2))
        return
    if flagship:
        from monorail_sim.bench import bench_flagship

        click.echo(json.dumps(bench_flagship(path, repeats=repeats, scenario=sc), indent=2))
        return
    click.echo(json.dumps(run_bench(sc, seconds=seconds, repeats=repeats), indent=2))


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path))
@click.option("--out", "out", type=click.Path(path_type=Path), default=None,
              help="Folder for compare.json and the overlays (default: runs/<name>/compare).")
@click.option("--modes", "with_modes", is_flag=True,
              help="Also linearise the full model and match its modes to the reduced model's.")
@click.option("--duration", type=float, default=None, help="Compared time [s].")
def compare(scenario: Path, out: Path | None, with_modes: bool, duration: float | None) -> None:
    """Run the full and the reduced model on one scenario and compare them."""
    import json

    from monorail_sim import compare as cmp
    from monorail_sim import modes as md
    from monorail_sim.scenario import ScenarioError

    try:
        sc = _load(scenario)
    except ScenarioError as exc:
        _fail(str(exc))
    _route(sc, "compare (the full and the reduced model)")
    sc = _option(sc, "--duration", "duration", duration)
    out = _out_folder(out if out is not None else Path("runs") / sc.name / "compare")
    result = cmp.compare(sc, out, duration=duration)
    click.echo(cmp.format_compare(result))
    click.echo(f"wrote {out / 'compare.json'}")
    if with_modes:
        found = md.modes(sc)
        click.echo(md.format_modes(found))
        (out / "modes.json").write_text(json.dumps(found, indent=2, default=float) + "\n")
        click.echo(f"wrote {out / 'modes.json'}")


def _option(scenario, option: str, field: str, value):
    """The scenario with the field an option sets (None: not given), or stop naming it."""
    if value is None:
        return scenario
    from monorail_sim.scenario import ScenarioError, override

    try:
        with warnings.catch_warnings():  # the file's findings were given when it was loaded
            warnings.simplefilter("ignore")
            return override(scenario, {field: value})
    except ScenarioError as exc:
        _fail(f"{option}: {exc.path or field}: {exc.message}")


def _out_folder(out: Path) -> Path:
    """The ``--out`` folder, created and writable, or stop saying why not."""
    from monorail_sim.folder import FolderError, prepare

    try:
        return prepare(out)
    except FolderError as exc:
        _fail(f"--out: {exc}")


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path))
@click.option("--out", "out", type=click.Path(path_type=Path), required=True,
              help="Folder for scene.xml, monorail.xml and the guideway file.")
def export(scenario: Path, out: Path) -> None:
    """Write a scenario as a MuJoCo scene that rides in plain MuJoCo."""
    from monorail_sim import export as exp
    from monorail_sim.scenario import ScenarioError

    try:
        sc = _load(scenario)
    except ScenarioError as exc:
        _fail(str(exc))
    _route(sc, "export")
    files = exp.export(sc, _out_folder(out))
    for path in files.values():
        click.echo(f"wrote {path}")
    click.echo(f"view: python -m mujoco.viewer --mjcf {files['scene']} (keyframe start)")


def _route(scenario, what: str) -> None:
    """Stop unless the scenario has a route (the quarter car runs over a road)."""
    try:
        scenario.require_route(what)
    except ValueError as exc:
        _fail(str(exc))


def _region(text: str):
    """``--region``: a region name, or ``START,END`` (m on a route, s on the quarter car)."""
    if "," not in text:
        return text
    try:
        start, end = (float(v) for v in text.split(","))
    except ValueError:
        _fail(f"--region: expected a region name or START,END, got {text!r}")
    return [start, end]


def _floats(option: str, text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        _fail(f"{option}: expected comma-separated numbers, got {text!r}")
    return values


@main.command("max-speed")
@click.option("--radius", "radii", required=True, help="Radii [m], comma-separated.")
@click.option("--cant", "cants", required=True,
              help="Superelevation ratios, comma-separated (0.05 = 5 %).")
@click.option("--preload", type=float, default=13000.0, show_default=True,
              help="Guide and stabilizing tire preload [N] (Table 2.5: 13 kN).")
@click.option("--quasi-static-only", is_flag=True, help="Only eq. 2.59, no full-model runs.")
@click.option("--workers", type=int, default=None, help="Local Dask worker processes.")
@click.option("--scheduler", default=None, help="Address of an existing Dask scheduler.")
@click.option("--json", "json_path", type=click.Path(path_type=Path), default=None,
              help="Also write the table as data.")
def max_speed(radii: str, cants: str, preload: float, quasi_static_only: bool,
              workers: int | None, scheduler: str | None, json_path: Path | None) -> None:
    """Maximum curving speed per radius and cant (thesis Sec. 2.5, Table 2.5)."""
    import json

    from monorail_sim import maxspeed

    r, c = _floats("--radius", radii), _floats("--cant", cants)
    if any(v <= 0 for v in r):
        _fail(f"--radius: every radius must be > 0 m, got {radii}")
    if any(not 0 <= v <= 0.12 for v in c):
        _fail(f"--cant: every cant must lie in [0, 0.12], got {cants}")
    if not preload > 0:
        _fail(f"--preload: must be > 0 N, got {preload}")
    from monorail_sim.progress import ItemProgress

    with ItemProgress("pairs", len(r) * len(c)) as shown:
        def progress(row) -> None:
            shown.advance(f"R {row.radius:g} m, cant {row.cant:g}: {row.dynamic:.2f} m/s"
                          f" (quasi-static {row.quasi_static:.2f} m/s,"
                          f" {len(row.evaluated)} runs)")

        rows = maxspeed.max_speed_table(r, c, preload, dynamic=not quasi_static_only,
                                        workers=workers, scheduler=scheduler,
                                        progress=progress)
    click.echo(maxspeed.format_table(rows))
    if json_path is not None:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(maxspeed.to_json(rows), indent=2) + "\n")
        click.echo(f"wrote {json_path}")


@main.command()
@click.argument("paths", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--web", is_flag=True, help="Serve the web viewer on localhost instead.")
@click.option("--screenshot", type=click.Path(path_type=Path), default=None,
              help="Render headless to this PNG and exit.")
def view(paths: tuple[Path, ...], web: bool, screenshot: Path | None) -> None:
    """Open run folders, .rrd or .mcap files in the Rerun viewer (overlaid)."""
    from monorail_sim.record import ViewerError
    from monorail_sim.record import view as open_view

    for p in paths:
        if not p.exists():
            _fail(f"{p}: no such run folder or file")
    try:
        shown = open_view(list(paths), web=web, screenshot=screenshot)
    except (ViewerError, FileNotFoundError, ValueError) as exc:  # not a recording, none in it
        _fail(str(exc))
    if screenshot is not None:
        click.echo(f"wrote {shown}")
    elif hasattr(shown, "wait"):
        shown.wait()


@main.command()
@click.argument("sweep_file", type=click.Path(path_type=Path))
@click.option("--out", "out", type=click.Path(path_type=Path), default=None,
              help="Sweep folder (default: runs/<sweep name>).")
@click.option("--workers", type=int, default=None, help="Local Dask worker processes.")
@click.option("--scheduler", default=None, help="Address of an existing Dask scheduler.")
@click.option("--quiet", is_flag=True, help="No progress lines.")
@click.option("--yes", is_flag=True, help="Start a sweep of more than 1000 runs.")
def sweep(sweep_file: Path, out: Path | None, workers: int | None, scheduler: str | None,
          quiet: bool, yes: bool) -> None:
    """Run a grid of scenarios in parallel on Dask; write results.csv and .parquet."""
    import os

    from monorail_sim import sweep as sweeps
    from monorail_sim.folder import FolderError
    from monorail_sim.scenario import ScenarioError
    from monorail_sim.sweep import KEPT_STATUSES, load_sweep, run_sweep

    if workers is not None and workers < 1:
        _fail(f"--workers: must be >= 1, got {workers}")

    def announce(size) -> None:  # before the runs are validated
        click.echo(f"{sweep_file}: {size}" + ("" if scheduler is None else
                                             " (on the scheduler: as many as it has)"), err=True)

    try:
        sw = load_sweep(sweep_file, max_runs=None if yes else sweeps.MAX_RUNS,
                        announce=announce, workers=workers or os.cpu_count() or 1)
    except ScenarioError as exc:
        _fail(str(exc))

    from monorail_sim.progress import ItemProgress

    shown = ItemProgress("runs", len(sw.runs), bar=False if quiet else None,
                         echo=(lambda line: None) if quiet else None)

    def progress(p) -> None:
        if p.last is None:  # the start, with the runs kept from an earlier sweep
            shown.done = p.done
            if not shown.bar:
                shown.echo(str(p))
            return
        row = p.last
        text = f"run {row['index']} {row['run']} {row['status']}"
        shown.advance(text, p.done, line=f"{p}: {text}")

    try:
        with shown:
            table = run_sweep(sw, out, workers=workers, scheduler=scheduler, progress=progress)
    except FolderError as exc:
        _fail(f"--out: {exc}")
    folder = out if out is not None else Path("runs") / sw.name
    counts = table["status"].value_counts().to_dict()
    click.echo(f"{len(table)} runs: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
               + f"; wrote {folder / 'results.csv'} and {folder / 'results.parquet'}")
    lost = table[~table["status"].isin(KEPT_STATUSES)]  # a divergence is a result
    if len(lost):
        for row in lost.itertuples():
            click.echo(f"run {row.index} {row.run} {row.status}: {row.message}", err=True)
        stopped = table.attrs.get("stopped")
        _fail(("" if stopped is None else f"the sweep was stopped by {stopped}: ")
              + f"{len(lost)} of {len(table)} runs of {sweep_file} did not finish (listed"
              " above); a rerun redoes only them")


def _study_options(command):
    """The options of the study commands: output folder, workers, scheduler, quiet."""
    for option in reversed((
            click.option("--out", "out", type=click.Path(path_type=Path), default=None,
                         help="Study folder (default: runs/<study name>)."),
            click.option("--workers", type=int, default=None,
                         help="Local Dask worker processes."),
            click.option("--scheduler", default=None,
                         help="Address of an existing Dask scheduler."),
            click.option("--quiet", is_flag=True, help="No progress lines."))):
        command = option(command)
    return command


@main.command()
@click.argument("study_file", type=click.Path(path_type=Path))
@_study_options
@click.option("--yes", is_flag=True, help="Start a study of more than 1000 evaluations.")
def sensitivity(study_file: Path, out: Path | None, workers: int | None,
                scheduler: str | None, quiet: bool, yes: bool) -> None:
    """Sensitivity of run metrics to parameters (Morris or Sobol, SALib) on Dask."""
    from monorail_sim.study import commands

    commands.sensitivity(study_file, out, workers, scheduler, quiet, yes)


@main.command()
@click.argument("study_file", type=click.Path(path_type=Path))
@_study_options
def calibrate(study_file: Path, out: Path | None, workers: int | None, scheduler: str | None,
              quiet: bool) -> None:
    """Calibrate estimated parameters to reference values (least squares) on Dask."""
    from monorail_sim.study import commands

    commands.calibrate(study_file, out, workers, scheduler, quiet)


@main.command()
@click.argument("study_file", type=click.Path(path_type=Path))
@_study_options
def tune(study_file: Path, out: Path | None, workers: int | None, scheduler: str | None,
         quiet: bool) -> None:
    """Tune a controller's parameters for a metric under constraints on Dask."""
    from monorail_sim.study import commands

    commands.tune(study_file, out, workers, scheduler, quiet)


@main.command()
@click.argument("paths", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--out", "out", type=click.Path(path_type=Path), default=Path("report"),
              show_default=True, help="Folder for report.md, report.html and figures/.")
def report(paths: tuple[Path, ...], out: Path) -> None:
    """Turn runs and sweeps into tables and plots beside the thesis's (Markdown + HTML)."""
    from monorail_sim.folder import FolderError
    from monorail_sim.report import ReportError, build_report

    try:
        built = build_report(list(paths), out)
    except ReportError as exc:
        _fail(str(exc))
    except FolderError as exc:
        _fail(f"--out: {exc}")
    click.echo(f"{len(built.runs)} runs, {len(built.tables)} tables, {len(built.figures)} "
               f"figures; wrote {built.markdown} and {built.html}")
    if built.skipped:
        click.echo(f"{len(built.skipped)} run(s) not used (listed in the report)", err=True)


@main.command("controllers")
def list_controllers() -> None:
    """List the installed controllers with their parameters and defaults."""
    import dataclasses

    from monorail_sim import registry

    for name in registry.names(registry.CONTROLLERS):
        cls = registry.load(registry.CONTROLLERS, name)
        doc = (cls.__doc__ or "").strip().splitlines()[0] if cls.__doc__ else ""
        click.echo(f"{name}: {doc}")
        for f in dataclasses.fields(cls.Params):
            click.echo(f"    {f.name} = {f.default!r}")


if __name__ == "__main__":
    program()
