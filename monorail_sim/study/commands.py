"""What ``monorail-sim sensitivity``, ``calibrate`` and ``tune`` print: the bodies of the
commands, on top of the API (:mod:`monorail_sim.cli` declares their options)."""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path

import click

from monorail_sim.sweep import MAX_RUNS


def fail(message: str) -> None:
    """Print ``error: message`` on stderr and exit with status 1."""
    click.echo(f"error: {message}", err=True)
    sys.exit(1)


def _progress(total: int, quiet: bool, what: str = "evaluations"):
    from monorail_sim.progress import ItemProgress

    shown = ItemProgress(what, total, bar=False if quiet else None,
                         echo=(lambda line: None) if quiet else None)

    def progress(row: dict, done: int, of: int) -> None:
        shown.total = of
        shown.advance(f"{row.get('run')} {row.get('status')}")

    return shown, progress


def _run(run, *args):
    """``run(*args)``; a folder, study or stop error is the command's error."""
    from monorail_sim.folder import FolderError
    from monorail_sim.study.evaluate import StudyStopped
    from monorail_sim.study.schema import StudyError

    try:
        return run(*args)
    except FolderError as exc:
        fail(f"--out: {exc}")
    except (StudyError, StudyStopped) as exc:
        fail(str(exc))


def _batches(quiet: bool, what: str):
    """A line per finished evaluation of batches of unknown number (calibrate, tune)."""
    made = []

    def progress(row: dict, done: int, of: int) -> None:
        made.append(row)
        if not quiet:
            click.echo(f"{what} {len(made)} ({done}/{of} of its batch): {row.get('run')}"
                       f" {row.get('status')}", err=True)

    return progress


def _load(loader, path: Path, **kwargs):
    from monorail_sim.scenario import ScenarioError

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            study = loader(path, **kwargs)
        except ScenarioError as exc:  # StudyError, or the base scenario's own
            fail(str(exc))
    for w in {str(w.message) for w in caught}:
        click.echo(f"warning: {w}", err=True)
    return study


def _workers(workers: int | None, scheduler: str | None) -> None:
    if workers is not None and workers < 1:
        fail(f"--workers: must be >= 1, got {workers}")
    if workers is not None and scheduler is not None:
        fail("give --workers (a local cluster) or --scheduler (an existing one), not both")


def sensitivity(study_file: Path, out: Path | None, workers: int | None,
                scheduler: str | None, quiet: bool, yes: bool) -> None:
    """``monorail-sim sensitivity``."""
    from monorail_sim.folder import FolderError
    from monorail_sim.study.sensitivity import load_sensitivity, run_sensitivity

    _workers(workers, scheduler)
    n = workers or os.cpu_count() or 1

    def announce(runs: int) -> None:
        click.echo(f"{study_file}: {runs} evaluations on {n if scheduler is None else 'the'}"
                   " worker(s)", err=True)

    study = _load(load_sensitivity, study_file, max_runs=None if yes else MAX_RUNS,
                  announce=announce)
    shown, progress = _progress(study.runs, quiet)
    try:
        with shown:
            result = run_sensitivity(study, out, workers, scheduler, progress)
    except FolderError as exc:
        fail(f"--out: {exc}")
    lost = result.results[result.results["status"] != "complete"]
    if result.stopped is not None or len(lost):
        for row in lost.itertuples():
            click.echo(f"sample {row.run} {row.status}: {row.message}", err=True)
        fail(("" if result.stopped is None else f"stopped by {result.stopped}: ")
             + f"{len(lost)} of {len(result.results)} samples did not finish; a rerun"
             f" into {result.folder} makes only them")
    click.echo(_indices_text(result.indices))
    click.echo(f"{len(result.results)} samples in {result.wall_time_s:.1f} s; wrote"
               f" {result.folder / 'indices.csv'}, indices.parquet, results.csv and"
               f" {len(result.figures)} figure(s) in {result.folder / 'figures'}")


def _indices_text(indices) -> str:
    lines = []
    method_cols = [c for c in ("mu_star", "mu_star_conf", "sigma", "S1", "S1_conf", "ST",
                               "ST_conf") if c in indices.columns]
    for metric, group in indices.groupby("metric", sort=False):
        unit = group["unit"].iloc[0]
        lines.append(f"{metric} [{unit}]")
        order = group.sort_values(method_cols[0], ascending=False)
        for row in order.itertuples():
            cells = "  ".join(f"{c} {getattr(row, c):.3g}" for c in method_cols)
            lines.append(f"  {row.parameter:<40} {cells}")
        note = group["note"].iloc[0]
        if note:
            lines.append(f"  ({note})")
    return "\n".join(lines)


def calibrate(study_file: Path, out: Path | None, workers: int | None, scheduler: str | None,
              quiet: bool) -> None:
    """``monorail-sim calibrate``."""
    from monorail_sim.study.calibration import load_calibration, run_calibration

    _workers(workers, scheduler)
    cal = _load(load_calibration, study_file)
    click.echo(f"{study_file}: {len(cal.spec.targets)} targets, {len(cal.names)} free"
               " parameters; every point the optimiser asks for runs every target", err=True)
    result = _run(run_calibration, cal, out, workers, scheduler, _batches(quiet, "evaluation"))
    click.echo(result.summary)
    click.echo(f"{result.evaluations} points in {result.wall_time_s:.1f} s; wrote"
               f" {result.folder / 'calibration.json'} and calibration.md")


def tune(study_file: Path, out: Path | None, workers: int | None, scheduler: str | None,
         quiet: bool) -> None:
    """``monorail-sim tune``."""
    from monorail_sim.study.tuning import load_tuning, run_tuning

    _workers(workers, scheduler)
    tuning = _load(load_tuning, study_file)
    result = _run(run_tuning, tuning, out, workers, scheduler, _batches(quiet, "run"))
    click.echo(result.summary)
    click.echo(f"{result.runs} search runs in {result.wall_time_s:.1f} s; wrote"
               f" {result.folder / 'tune.json'} and {result.folder / 'controller.yaml'}")
