"""The report's PNGs: grouped bar charts of tables and overlaid time histories.

Drawn with matplotlib's Agg backend (no display). A time history reads each run's
``run.mcap`` once (:func:`monorail_sim.run.load_run`), keeps the few channels it needs,
and plots them against the car body's station (``car_body/station``) when the run has it,
else against time.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from monorail_sim.report.studies import BarSpec, PlotSpec
from monorail_sim.vehicle import names

# Most points drawn per line (longer series are decimated).
MAX_POINTS = 4000


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _body(kind: str) -> Callable:
    def signal(result, run):
        from monorail_sim.metrics import vehicle

        return vehicle.body_accelerations(result, vehicle.accelerometer_spacing())[kind]
    return signal


def _channel(name: str) -> Callable:
    return lambda result, run: result[name]


def _stab_inner(result, run):
    circle = next(s for s in run.scenario.track.segments if s.type == "circular")
    side = "R" if circle.hand == "right" else "L"
    return result[f"tire/{names.BOGIES[0]}/stab_{side}/deflection"]


def _dampers(quantity: str) -> list[tuple[str, Callable]]:
    return [(d, _channel(f"damper/{d}/{quantity}")) for d in names.MR_DAMPERS]


#: Signal key -> (y label with unit, [(panel title, signal(result, run) -> (N,) array)]).
SIGNALS: dict[str, tuple[str, list[tuple[str, Callable]]]] = {
    "body_roll_accel": ("roll acceleration [rad/s^2]", [("car body", _body("roll"))]),
    "body_lateral_accel": ("lateral acceleration [m/s^2]", [("car body", _body("lateral"))]),
    "body_vertical": ("vertical displacement [m]", [("car body",
                                                    _channel("car_body/vertical"))]),
    "body_lateral": ("lateral displacement [m]", [("car body", _channel("car_body/lateral"))]),
    "body_roll": ("roll angle to the track plane [rad]", [("car body",
                                                         _channel("car_body/roll"))]),
    "stab_deflection_inner": ("stabilizing tire deflection [m]",
                              [("front bogie, inner side", _stab_inner)]),
    "damper_voltage": ("voltage [V]", _dampers("voltage")),
    "damper_force": ("force [N]", _dampers("force")),
    "slip_angle_front_left": ("slip angle [rad]",
                              [("bogie_front/run_FL", _channel(
                                  "tire/bogie_front/run_FL/slip_angle"))]),
}


def _decimate(values: np.ndarray) -> np.ndarray:
    step = max(1, values.size // MAX_POINTS)
    return np.asarray(values[::step], dtype=float)


def time_histories(plots: list[PlotSpec], folder: Path) -> tuple[list[Path], list[str]]:
    """Draw every time-history figure into ``folder``.

    Parameters
    ----------
    plots : list of PlotSpec
        The figures and their runs.
    folder : pathlib.Path
        Where the PNGs go (created).

    Returns
    -------
    (list of pathlib.Path, list of str)
        The PNGs written, and notes on runs or channels that could not be read.
    """
    from monorail_sim.run import load_run

    needed: dict[str, list[tuple[PlotSpec, str]]] = {}
    runs = {}
    for plot in plots:
        for label, run in plot.runs:
            needed.setdefault(str(run.folder), []).append((plot, label))
            runs[str(run.folder)] = run
    series: dict[tuple[str, str], tuple[np.ndarray, list[np.ndarray | None], str]] = {}
    notes: list[str] = []
    for key, wants in needed.items():
        run = runs[key]
        try:
            result = load_run(run.folder)
        except (OSError, ValueError) as exc:
            notes.append(f"{run.folder}/run.mcap: not read ({exc})")
            continue
        station = "car_body/station" in result
        x = result["car_body/station"] if station else result.time
        xlabel = "station [m]" if station else "time [s]"
        for plot, label in wants:
            panels = []
            for title, signal in SIGNALS[plot.signal][1]:
                try:
                    panels.append(_decimate(signal(result, run)))
                except (KeyError, ValueError) as exc:
                    notes.append(f"{plot.title}, {label}: {title} not drawn ({exc})")
                    panels.append(None)
            series[(plot.key, label)] = (_decimate(x), panels, xlabel)
        del result
    plt = _pyplot()
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for plot in plots:
        ylabel, panels = SIGNALS[plot.signal]
        rows = len(panels)
        cols = 3 if rows == 6 else 1
        fig, axes = plt.subplots(rows // cols, cols, figsize=(10 if cols == 1 else 13,
                                 max(3.2, 2.6 * rows // cols)), squeeze=False, sharex=True)
        drawn = False
        xlabel = "station [m]"
        for index, (title, _) in enumerate(panels):
            ax = axes.flat[index]
            for label, _run in plot.runs:
                got = series.get((plot.key, label))
                if got is None or got[1][index] is None:
                    continue
                x, values, xlabel = got
                ax.plot(x, values[index], label=label, linewidth=0.9)
                drawn = True
            ax.set_title(title, fontsize=9)
            ax.set_ylabel(ylabel, fontsize=8)
            ax.grid(True, alpha=0.3)
        for ax in axes[-1]:
            ax.set_xlabel(xlabel)
        if not drawn:
            plt.close(fig)
            continue
        axes.flat[0].legend(fontsize=8)
        fig.suptitle(plot.title, fontsize=10)
        fig.tight_layout()
        path = folder / f"{plot.key}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    return written, notes


def bar_chart(bar: BarSpec, folder: Path) -> Path | None:
    """Draw a table as grouped bars (rows are groups, columns are bars); None if empty.

    Parameters
    ----------
    bar : BarSpec
        The table and its caption.
    folder : pathlib.Path
        Where the PNG goes (created).
    """
    table = bar.table
    columns = [i for i, _ in enumerate(table.columns)
               if any(r.cells[i].number is not None for r in table.rows)]
    rows = [r for r in table.rows if any(r.cells[i].number is not None for i in columns)]
    if not columns or not rows:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(max(6.0, 1.2 * len(rows) + 3), 3.8))
    width = 0.8 / len(columns)
    for k, i in enumerate(columns):
        heights = [np.nan if r.cells[i].number is None else r.cells[i].number for r in rows]
        ax.bar(np.arange(len(rows)) + (k - (len(columns) - 1) / 2) * width, heights, width,
               label=table.columns[i].split(" [")[0])
    ax.set_xticks(np.arange(len(rows)), [r.label for r in rows], fontsize=8)
    ax.set_xlabel(table.row_header)
    ax.set_ylabel(f"[{bar.ylabel}]")
    ax.set_title(bar.title, fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{bar.key}_bars.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
