"""Which runs make which thesis table or figure, decided from the scenario's content.

A run belongs to a study by what its scenario describes (model, route, roughness, wind,
road), never by its name:

- Table 4.1, 4.2 and Fig. 4.3-4.5: full model on the Sec. 4.1 route (straight 50 m,
  transition 50 m, circle R 150 m of 206 m), smooth guideway; the tables again from the
  reduced model's runs of that route, beside the full model's;
- Table 4.3: full (and, beside it, reduced) model on the Sec. 4.2.1 route (straight 50 m, then circles R 350, 200,
  150 m of 100 m joined by 20 m transitions) with roughness;
- Table 5.2-5.4: quarter car on the Fig. 5.3 road (``road.profile: thesis_fig5_3``);
  Fig. 5.11-5.13: quarter car on ISO 8608 roads (``road.profile: iso8608``);
- Table 6.1, Fig. 6.4-6.10: full model on the Sec. 6.1 route (straight 100, transition 30,
  circle of 300 m with 5 % cant, transition 30, straight 100, 15 m/s) without wind;
  Fig. 6.12-6.14: the same route with R 200 m, by wind speed;
- Table 2.5: ``max-speed --json`` tables, else runs on the max-speed route
  (:mod:`monorail_sim.maxspeed`: straight, clothoid, circle of 120 m, passive).

Every other run appears in a table of its sweep (or of the single runs): its varied fields
and headline metrics.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from monorail_sim import registry
from monorail_sim.report.collect import Collection, MaxSpeedFile, RunRecord, SkippedRun
from monorail_sim.report.tables import Cell, Row, Table
from monorail_sim.report.thesis import (
    NO_THESIS,
    NOT_PRINTED,
    WITHHELD,
    availability,
    thesis_value,
)

# Relative tolerance when a route's lengths, radii and cants are compared with a study's.
RTOL = 1e-6
# Controllers in the order the thesis's columns have them; others follow by name.
ORDER = ("uncontrolled", "passive", "constant", "hinf", "skyhook", "qlf", "blf")
# Headline metrics of the generic table of a sweep that matches no thesis study.
HEADLINE = ("body_vertical_accel_rms", "body_lateral_accel_rms", "comfort_vertical_wk",
            "comfort_lateral_wd", "front_bogie_lateral_ptp", "body_roll_ptp",
            "suspension_travel_ptp", "dlc")
STAGES = ("random", "ramp", "bump")
STAGE_NAMES = {"random": "Random stage", "ramp": "Steep ramp stage", "bump": "Bump stage"}
# Units of the metrics this module reads that the metric reference may not list yet.
_UNITS = {"unsprung_vertical_accel_rms": "m/s^2"}


@dataclass(frozen=True)
class Column:
    """A controller column: key, header and the controller id it takes runs from."""

    key: str
    header: str
    controller: str


@dataclass(frozen=True)
class PlotSpec:
    """A time-history figure: signals of several runs overlaid.

    Attributes
    ----------
    key : str
        File stem of the PNG (``fig_6_5``).
    title : str
        Caption, with the thesis's figure number.
    signal : str
        Signal key of :mod:`monorail_sim.report.figures` (``body_lateral`` ...).
    runs : tuple of (str, RunRecord)
        Legend label and run, in legend order.
    """

    key: str
    title: str
    signal: str
    runs: tuple[tuple[str, RunRecord], ...]


@dataclass(frozen=True)
class BarSpec:
    """A grouped bar chart of a table: rows are groups, columns are bars."""

    key: str
    title: str
    table: Table
    ylabel: str


@dataclass
class Studies:
    """What the runs make: tables, bar charts, time histories, notes.

    Attributes
    ----------
    tables : list of Table
    bars : list of BarSpec
    plots : list of PlotSpec
    notes : list of str
        Figures that could not be drawn and why.
    used : set of str
        Folders of the runs some study used.
    short : dict of str to SkippedRun
        Runs a study matched but left out, by folder: complete runs that stopped before
        the end of their metrics region (:func:`uncovered`).
    """

    tables: list[Table] = field(default_factory=list)
    bars: list[BarSpec] = field(default_factory=list)
    plots: list[PlotSpec] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    used: set[str] = field(default_factory=set)
    short: dict[str, SkippedRun] = field(default_factory=dict)


# -- what a scenario is ------------------------------------------------------------------

def _close(value: float | None, target: float) -> bool:
    return value is not None and math.isclose(value, target, rel_tol=RTOL, abs_tol=1e-12)


def _segment(seg, kind: str, length: float | None = None, radius: float | None = None,
             cant: float | None = None) -> bool:
    if seg.type != kind:
        return False
    checks = ((length, getattr(seg, "length", None)), (radius, getattr(seg, "radius", None)),
              (cant, getattr(seg, "cant", None)))
    return all(want is None or _close(got, want) for want, got in checks)


def _route(scenario, pattern: Sequence[tuple]) -> bool:
    """Whether the track's segments are ``pattern`` ((type, length, radius, cant), None = any)."""
    track = getattr(scenario, "track", None)
    segments = list(getattr(track, "segments", None) or [])
    return len(segments) == len(pattern) and all(
        _segment(s, *p) for s, p in zip(segments, pattern))


def _full(run: RunRecord) -> bool:
    return run.scenario.model == "full"


def _vehicle(run: RunRecord) -> bool:
    """The full or the reduced model: chapter 4 tested its controllers on both."""
    return run.scenario.model in ("full", "reduced")


def on_model(table: Table, model: str) -> Table:
    """A chapter-4 table of one model's runs: the reduced model's gets its own key."""
    if model == "full":
        return table
    return dataclasses.replace(
        table, key=f"{table.key}_reduced",
        title=f"{table.title}, reduced 15-DOF model",
        notes=table.notes + ["Reduced 15-DOF model (thesis Sec. 2.4, its chapter-4 MATLAB"
                             " model) with the same controllers, MR damper model, sensors "
                             "and noise as the full vehicle; beside the full model's table."])


def _road(run: RunRecord) -> Any:
    return getattr(run.scenario, "road", None)


def is_sec4_1(run: RunRecord) -> bool:
    """Full or reduced model on the Sec. 4.1 route, smooth guideway."""
    return _vehicle(run) and run.scenario.roughness is None and _route(run.scenario, (
        ("straight", 50.0), ("transition", 50.0), ("circular", 206.0, 150.0)))


def is_sec4_2_1(run: RunRecord) -> bool:
    """Full or reduced model on the Sec. 4.2.1 rough route (Table 4.3)."""
    return _vehicle(run) and run.scenario.roughness is not None and _route(run.scenario, (
        ("straight", 50.0), ("transition", 20.0), ("circular", 100.0, 350.0, 0.0292),
        ("transition", 20.0), ("circular", 100.0, 200.0, 0.051), ("transition", 20.0),
        ("circular", 100.0, 150.0, 0.068)))


def is_sec6_1(run: RunRecord) -> bool:
    """Full model on the Sec. 6.1 route (any radius) at 15 m/s."""
    return _full(run) and _close(run.scenario.speed, 15.0) and _route(run.scenario, (
        ("straight", 100.0), ("transition", 30.0), ("circular", 300.0, None, 0.05),
        ("transition", 30.0), ("straight", 100.0)))


def is_max_speed_route(run: RunRecord) -> bool:
    """Full model on the route ``monorail-sim max-speed`` checks, passive dampers."""
    from monorail_sim import maxspeed

    return (_full(run) and run.scenario.roughness is None
            and run.scenario.controller.name == "passive" and _route(run.scenario, (
                ("straight", maxspeed.LEAD), ("transition", None),
                ("circular", maxspeed.CIRCLE))))


def is_quarter_car(run: RunRecord, profile: str) -> bool:
    """Quarter-car run on the road profile ``profile``."""
    road = _road(run)
    return run.scenario.model == "quarter_car" and getattr(road, "profile", None) == profile


def region_end(scenario) -> float:
    """Where a run must get to for its metrics region to be whole: the station [m] on a
    route (the region's end; the route's without a region), the time [s] on the quarter
    car (a stage's or the window's end; the road's without a region)."""
    region = scenario.metrics.region
    if isinstance(region, list):
        return float(region[1])
    if getattr(scenario, "track", None) is None:  # the quarter car: a road
        if isinstance(region, str):
            return float(scenario.road_stages()[region][1])
        return float(max(end for _, end in scenario.road_stages().values()))
    if region is None:
        return float(scenario.route_length)
    end, at = 0.0, 0.0
    for segment in scenario.track.segments:
        at += segment.length
        end = at if segment.type == region else end
    return end


def uncovered(run: RunRecord) -> str | None:
    """Why a complete run does not cover its metrics region, or None if it does.

    A diverged run is a result however far it got; a complete one that was stopped short
    (``run --duration``) measured only part of what the study compares.
    """
    if run.summary.get("status") != "complete":
        return None
    sc = run.scenario
    ran = float(run.summary.get("simulated_time_s") or 0.0)
    end = region_end(sc)
    if getattr(sc, "track", None) is None:
        reached, unit, slack = ran, "s", sc.physics_step
    else:
        reached, unit, slack = ran * sc.speed, "m", sc.speed * sc.physics_step
    if reached >= end - slack:
        return None
    where = "the route" if sc.metrics.region is None else f"metrics region {sc.metrics.region}"
    return (f"ran {ran:g} s, to {reached:g} {unit}: short of the end of {where} at {end:g}"
            f" {unit}, so it is no cell of the study its scenario matches")


def radius(run: RunRecord) -> float:
    """Radius of the route's first circle [m]."""
    return next(s.radius for s in run.scenario.track.segments if s.type == "circular")


def controller_params(scenario) -> dict:
    """The controller's parameters that differ from its defaults."""
    cls = registry.load(registry.CONTROLLERS, scenario.controller.name)
    given = dict(scenario.controller.params)
    params = getattr(cls, "Params", None)
    if params is None or not dataclasses.is_dataclass(params):
        return given
    defaults = {f.name: f.default for f in dataclasses.fields(params)}
    return {k: v for k, v in sorted(given.items()) if defaults.get(k, object()) != v}


def controller_id(scenario) -> str:
    """``name`` or ``name(k=v, ...)`` with the parameters that differ from the defaults.

    A ``constant`` controller always shows its voltage: ``constant(voltage=1.5)``.
    """
    name = scenario.controller.name
    params = controller_params(scenario)
    if name == "constant" and "voltage" not in params:
        cls = registry.load(registry.CONTROLLERS, name)
        params = {"voltage": cls.Params().voltage, **params}
    if not params:
        return name
    return f"{name}({', '.join(f'{k}={_text(v)}' for k, v in sorted(params.items()))})"


def _text(value: Any) -> str:
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    if isinstance(value, (int, float, str, bool)) or value is None:
        return str(value)
    return json.dumps(value, sort_keys=True)


def _order(ids) -> list[str]:
    def key(cid: str):
        name = cid.split("(")[0]
        return (ORDER.index(name) if name in ORDER else len(ORDER), cid)
    return sorted(set(ids), key=key)


# -- values ------------------------------------------------------------------------------

def _unit(metric: str) -> str:
    from monorail_sim.metrics import METRICS

    units = {m.name: m.unit for m in METRICS}
    return units.get(metric, _UNITS.get(metric, "-"))


def value(metrics: dict, name: str) -> float | None:
    """A metric from a metrics dict; a per-damper or per-wheel dict of one entry gives it."""
    got = (metrics or {}).get(name)
    if isinstance(got, dict):
        if "quarter_car" in got:
            got = got["quarter_car"]
        elif len(got) == 1:
            got = next(iter(got.values()))
        else:
            return None
    if isinstance(got, bool) or not isinstance(got, (int, float)):
        return None
    return float(got)


def _stage(run: RunRecord, stage: str) -> dict:
    return ((run.summary.get("stage_metrics") or {}).get(stage)) or {}


class _Grid:
    """Runs by (row key, column key); the first run of a cell is used, others noted."""

    def __init__(self, table: Table) -> None:
        self.table = table
        self.cells: dict[tuple, list[RunRecord]] = {}

    def add(self, row: Any, column: str, run: RunRecord) -> None:
        self.cells.setdefault((row, column), []).append(run)

    def run(self, row: Any, column: str) -> RunRecord | None:
        runs = self.cells.get((row, column))
        return runs[0] if runs else None

    def note_duplicates(self, describe: Callable[[Any, str], str]) -> None:
        from monorail_sim.sweep import fingerprint

        same = 0
        for (row, column), runs in self.cells.items():
            if len(runs) < 2:
                continue
            if len({fingerprint(r.scenario) for r in runs}) == 1:
                same += 1  # one scenario made twice (e.g. by two sweeps): one result
                continue
            others = ", ".join(str(r.folder) for r in runs[1:])
            self.table.notes.append(
                f"{describe(row, column)}: {len(runs)} different runs; the table shows "
                f"{runs[0].folder}, not {others}.")
        if same:
            self.table.notes.append(
                f"{same} cell(s) come from a scenario run in more than one folder (the same "
                "scenario and seed give the same numbers); the first folder is shown.")


def _cell(run: RunRecord | None, ours: float | None, table: str, row: str, column: str,
          mark: str) -> Cell:
    printed = thesis_value(table, row, column)
    if run is not None and run.diverged:  # its metrics cover only the part it ran
        ours = run.diverged
    return Cell(ours, printed.value if printed else None, mark,
                (str(run.folder),) if run is not None else ())


def _columns(runs: list[RunRecord], thesis: list[Column]) -> list[Column]:
    """The thesis's controller columns, then one per other controller the runs have."""
    known = {c.controller for c in thesis}
    extra = _order(controller_id(r.scenario) for r in runs
                   if controller_id(r.scenario) not in known)
    return thesis + [Column(f"x:{cid}", cid, cid) for cid in extra]


def _reduction(unc: float | None, ours: float | None) -> float | None:
    if unc is None or ours is None or unc == 0:
        return None
    return (unc - ours) / unc * 100.0


# -- the thesis's tables -----------------------------------------------------------------

CH4 = [Column("uncontrolled", "Uncontrolled", "uncontrolled"),
       Column("passive", "Passive", "passive"),
       Column("hinf", "H∞", "hinf"),
       Column("adaptive", "Adaptive", "qlf")]
CH4_3 = [Column("uncontrolled", "Uncontrolled", "uncontrolled"),
         Column("hinf_position", "H∞ position", "hinf"),
         Column("hinf_acc", "H∞ acc.", "hinf"),
         Column("qlf", "QLF", "qlf"),
         Column("blf", "BLF", "blf")]
CH5 = [Column("uncontrolled", "Uncontrolled", "uncontrolled"),
       Column("passive", "Passive (1.5 V)", "constant(voltage=1.5)"),
       Column("qlf", "QLF", "qlf"),
       Column("blf", "BLF", "blf")]
CH6 = [Column("uncontrolled", "Uncontrolled", "uncontrolled"),
       Column("passive", "Passive", "passive"),
       Column("qlf", "QLF", "qlf"),
       Column("blf", "BLF", "blf")]

_ACCEL_ROWS = (("vertical", "z̈11 vertical [m/s^2]", "body_vertical_accel"),
               ("lateral", "ÿ11 lateral [m/s^2]", "body_lateral_accel"),
               ("roll", "θ̈x11 roll [rad/s^2]", "body_roll_accel"),
               ("yaw", "θ̈z11 yaw [rad/s^2]", "body_yaw_accel"))


def _by_controller(runs: list[RunRecord], columns: list[Column], table: Table) -> _Grid:
    grid = _Grid(table)
    for run in runs:
        cid = controller_id(run.scenario)
        for col in columns:
            if col.controller == cid:
                grid.add(None, col.key, run)
    grid.note_duplicates(lambda _, c: f"column {c}")
    return grid


def _grouped_rows(table: Table, grid: _Grid, columns: list[Column], rows, groups,
                  thesis_table: str, value_of: Callable, reduction: bool = False) -> None:
    """One row per (key, label, metric) of ``rows``, cells over group x controller column.

    A cell is ``value_of(run, group, metric)``, or with ``reduction`` its reduction in %
    from the uncontrolled run's (row key ``reduction_<key>``, label ``Reduction (<first
    word of the label>) [%]``); its thesis column key is ``<group>/<column>``, or the
    column's key alone where the group is None.
    """
    unc_run = grid.run(None, "uncontrolled")
    for key, label, metric in rows:
        cells = []
        for group in groups:
            unc = value_of(unc_run, group, metric) if unc_run else None
            for col in columns:
                run = grid.run(None, col.key)
                ours = value_of(run, group, metric) if run else None
                if reduction:
                    ours = _reduction(unc, ours)
                cells.append(_cell(run, ours, thesis_table,
                                   f"reduction_{key}" if reduction else key,
                                   col.key if group is None else f"{group}/{col.key}",
                                   NOT_PRINTED))
        table.rows.append(Row(f"Reduction ({label.split()[0]}) [%]" if reduction else label,
                              cells))


def _metric(run: RunRecord, _group, metric: str) -> float | None:
    return value(run.metrics, metric)


def table_4_1(runs: list[RunRecord]) -> Table:
    """Table 4.1: RMS and peak-to-peak body accelerations, reductions vs uncontrolled."""
    columns = _columns(runs, list(CH4))
    table = Table("table_4_1", "Table 4.1: RMS and peak to peak values of the monorail body "
                  "accelerations (Sec. 4.1 route)", "quantity [unit]",
                  [f"{kind.upper()} {c.header}" for kind in ("rms", "ptp") for c in columns])
    grid = _by_controller(runs, columns, table)
    def accel(run, kind, metric):
        return value(run.metrics, f"{metric}_{kind}")

    for reduction in (False, True):
        _grouped_rows(table, grid, columns, _ACCEL_ROWS, ("rms", "ptp"), "4.1", accel,
                      reduction)
    table.notes.append(
        "The thesis prints the columns Passive, H∞ and Adaptive for RMS and for peak to peak "
        "(global max - global min), with reductions in % relative to the uncontrolled case "
        "(which it does not print). Our columns: Uncontrolled = `uncontrolled` (dampers "
        "removed; ours alone), Passive = `passive` (0 V), H∞ = `hinf`, Adaptive = `qlf` "
        "(the QLF-based adaptive controller); reduction = (uncontrolled - ours) / "
        "uncontrolled x 100.")
    return table


def table_4_2(runs: list[RunRecord]) -> Table:
    """Table 4.2: ISO 2631-1 weighted RMS comfort values per controller."""
    columns = _columns(runs, list(CH4))
    table = Table("table_4_2", "Table 4.2: Effect of control approaches on ride comfort: "
                  "weighted RMS values (Sec. 4.1 route)", "direction",
                  [f"{c.header} [m/s^2]" for c in columns])
    grid = _by_controller(runs, columns, table)
    _grouped_rows(table, grid, columns, (("vertical", "Vertical (W_k)", "comfort_vertical_wk"),
                                         ("lateral", "Lateral (W_d)", "comfort_lateral_wd")),
                  (None,), "4.2", _metric)
    table.notes.append("Columns: Passive = `passive` (0 V), H∞ Control = `hinf`, Adaptive "
                       "Control = `qlf`, Uncontrolled = `uncontrolled`.")
    return table


def table_4_3(runs: list[RunRecord]) -> Table:
    """Table 4.3: RMS body accelerations on the rough Sec. 4.2.1 route."""
    columns = _columns(runs, list(CH4_3))
    table = Table("table_4_3", "Table 4.3: RMS values of the monorail body accelerations "
                  "(Sec. 4.2.1 rough route)", "quantity [unit]",
                  [f"{c.header}" + (" [m/s^2 | %]") for c in columns])
    grid = _by_controller(runs, columns, table)
    rows = (("vertical", "z̈11 vertical RMS [m/s^2]", "body_vertical_accel_rms"),
            ("lateral", "ÿ11 lateral RMS [m/s^2]", "body_lateral_accel_rms"))
    for reduction in (False, True):
        _grouped_rows(table, grid, columns, rows, (None,), "4.3", _metric, reduction)
    table.notes.append(
        "The thesis prints two H∞ designs, 'H∞ position' and 'H∞ acc.'; controllers/hinf.py "
        "has no parameter that selects a position or an acceleration objective (its `case` "
        "picks the weights of eq. 3.7 or 3.8), so our one `hinf` run is shown against both "
        "columns. Reductions are relative to our `uncontrolled` run (ours alone; the thesis "
        "does not print it).")
    return table


def _stage_value(run: RunRecord | None, stage: str, metric: str) -> float | None:
    return value(_stage(run, stage), metric) if run is not None else None


_QC_ROWS = (("sprung_accel_rms", "RMS ẍ1 sprung [m/s^2]", "body_vertical_accel_rms"),
            ("unsprung_accel_rms", "RMS ẍ3 unsprung [m/s^2]", "unsprung_vertical_accel_rms"),
            ("nsd_ptp", "PTP NSD [-]", "nsd_ptp"),
            ("dlc", "DLC [-]", "dlc"))
_CH5_NOTE = ("Thesis chapter 5 column names: 'Passive' is the MR damper at a constant 1.5 V "
             "(our `constant`, voltage 1.5), 'Uncontrolled' the damper removed (our "
             "`uncontrolled`). Values are per stage of the Fig. 5.3 road "
             "(summary.json `stage_metrics`).")


def table_5_2(runs: list[RunRecord]) -> Table:
    """Table 5.2: quarter car, random stage of the Fig. 5.3 road."""
    columns = _columns(runs, list(CH5))
    table = Table("table_5_2", "Table 5.2: Summary of results for the random road (quarter "
                  "car, random stage)", "quantity [unit]", [c.header for c in columns])
    grid = _by_controller(runs, columns, table)
    _grouped_rows(table, grid, columns, _QC_ROWS, (None,), "5.2",
                  lambda run, _, metric: _stage_value(run, "random", metric))
    table.notes.append(_CH5_NOTE)
    return table


def table_5_3(runs: list[RunRecord]) -> Table:
    """Table 5.3: quarter car, steep ramp and bump stages."""
    columns = _columns(runs, list(CH5))
    table = Table("table_5_3", "Table 5.3: Summary of results in steep ramp and bump stages "
                  "(quarter car)", "quantity [unit]",
                  [f"{STAGE_NAMES[s]}: {c.header}" for s in ("ramp", "bump") for c in columns])
    grid = _by_controller(runs, columns, table)
    _grouped_rows(table, grid, columns, _QC_ROWS, ("ramp", "bump"), "5.3", _stage_value)
    table.notes.append(_CH5_NOTE)
    return table


def table_5_4(runs: list[RunRecord]) -> Table:
    """Table 5.4: damper energy per stage [J] (controllers as rows)."""
    columns = [c for c in _columns(runs, list(CH5)) if c.key != "uncontrolled"]
    table = Table("table_5_4", "Table 5.4: Total energy consumption results (quarter car)",
                  "controller", [f"{STAGE_NAMES[s]} [J]" for s in STAGES])
    grid = _by_controller(runs, columns, table)
    for col in columns:
        run = grid.run(None, col.key)
        table.rows.append(Row(col.header, [
            _cell(run, _stage_value(run, s, "damper_energy_j"), "5.4", col.key, s, NOT_PRINTED)
            for s in STAGES]))
    table.notes.append(_CH5_NOTE + " The uncontrolled case has no damper and no energy row.")
    return table


def _controller_grid(key: str, title: str, row_header: str, unit: str, runs, thesis_cols,
                     row_of: Callable[[RunRecord], Any], row_label: Callable[[Any], str],
                     ours: Callable[[RunRecord], float | None], mark: str,
                     rows: Sequence[Any] = ()) -> Table:
    """Rows by a scenario quantity, columns by controller, one metric."""
    columns = _columns(runs, list(thesis_cols))
    table = Table(key, title, row_header, [f"{c.header} [{unit}]" for c in columns])
    grid = _Grid(table)
    by_id = {c.controller: c.key for c in columns}
    for run in runs:
        grid.add(row_of(run), by_id[controller_id(run.scenario)], run)
    grid.note_duplicates(lambda r, c: f"{row_label(r)}, {c}")
    keys = sorted(set(rows) | {row_of(r) for r in runs}, key=_sort_key)
    for row in keys:
        cells = []
        for c in columns:
            run = grid.run(row, c.key)
            value_ = None if run is None else run.diverged or ours(run)
            cells.append(Cell(value_, None, mark, (str(run.folder),) if run else ()))
        table.rows.append(Row(row_label(row), cells))
    return table


def _sort_key(value: Any):
    return value if isinstance(value, tuple) else (value,)


def table_6_1(runs: list[RunRecord]) -> Table:
    """Table 6.1: PTP front-bogie lateral displacement by radius and controller."""
    table = _controller_grid(
        "table_6_1", "Table 6.1: Peak to peak values of the front bogie lateral displacement "
        "(Sec. 6.1 route, no wind)", "Radius [m]", "m", runs, CH6, radius, _number,
        lambda r: value(r.metrics, "front_bogie_lateral_ptp"), WITHHELD,
        rows=(60.0, 100.0, 200.0, 300.0))
    table.notes.append("Chapter 6 columns: Passive = `passive` (0 V). The thesis withholds "
                       "this table's values: ours stand alone.")
    return table


def _wind_key(run: RunRecord) -> tuple[float, float]:
    wind = run.scenario.wind
    return (float(wind.speed), float(wind.direction_deg) if wind.speed > 0 else 0.0)


def _wind_label(key: tuple[float, float], directions: set[float]) -> str:
    speed, direction = key
    if len(directions - {0.0}) > 1 and speed > 0:
        return f"{_number(speed)} (from {_number(direction)} deg)"
    return _number(speed)


def wind_tables(runs: list[RunRecord]) -> list[Table]:
    """Fig. 6.12 and 6.13 as tables: PTP roll and front-bogie lateral by wind speed."""
    directions = {_wind_key(r)[1] for r in runs}

    def label(key):
        return _wind_label(key, directions)

    out = []
    for key, fig, title, metric, unit in (
            ("fig_6_12", "6.12", "Fig. 6.12: Peak-to-peak values of body roll angle at "
             "different wind speeds (R 200 m)", "body_roll_ptp", "rad"),
            ("fig_6_13", "6.13", "Fig. 6.13: Peak-to-peak values of front bogie lateral "
             "displacement at different wind speeds (R 200 m)", "front_bogie_lateral_ptp",
             "m")):
        table = _controller_grid(key, title, "Wind speed [m/s]", unit, runs, CH6, _wind_key,
                                 label, lambda r, m=metric: value(r.metrics, m),
                                 availability(fig))
        table.notes.append("Bars of the thesis's figure; its values are "
                           f"{availability(fig)}: ours stand alone.")
        out.append(table)
    return out


def _number(value: float) -> str:
    return _text(float(value))


def quarter_car_iso_tables(runs: list[RunRecord]) -> list[Table]:
    """Fig. 5.11-5.13 as tables: by ISO 8608 class and speed, per controller."""
    def row_of(run):
        road = _road(run)
        grade = getattr(road, "class_", None)
        return (f"class {grade}" if grade else f"G_d(n0) {road.level:g} m^3",
                float(run.scenario.speed))

    def label(key):
        return f"{key[0]}, {_number(key[1])} m/s"

    # the thesis's figures have no fixed column set: the controllers the runs have
    present = {controller_id(r.scenario) for r in runs}
    columns = [c for c in CH5 if c.controller in present]
    out = []
    for key, fig, title, metric, unit in (
            ("fig_5_11", "5.11", "Fig. 5.11: RMS value of the frequency-weighted (W_k) "
             "acceleration of the sprung mass", "comfort_vertical_wk", "m/s^2"),
            ("fig_5_12", "5.12", "Fig. 5.12: Peak to peak suspension travel",
             "suspension_travel_ptp", "m"),
            ("fig_5_13", "5.13", "Fig. 5.13: Dynamic load coefficient", "dlc", "-")):
        table = _controller_grid(key, title, "ISO 8608 class, speed", unit, runs, columns,
                                 row_of, label, lambda r, m=metric: value(r.metrics, m),
                                 availability(fig))
        table.notes.append(_CH5_NOTE.split(" Values are")[0] + " Whole-run metrics; the "
                           "thesis does not print these values: ours stand alone.")
        out.append(table)
    return out


def table_2_5_from_max_speed(files: list[MaxSpeedFile]) -> Table:
    """Table 2.5 from ``max-speed --json`` tables: eq. 2.59 and full-model speeds."""
    rows = [r for f in files for r in f.rows]
    cants = sorted({float(r["cant"]) for r in rows} | {0.03, 0.05, 0.08, 0.12})
    radii = sorted({float(r["radius"]) for r in rows} | {50.0, 100.0, 150.0, 200.0, 300.0})
    preloads = sorted({float(r["preload"]) for r in rows})
    table = Table("table_2_5", "Table 2.5: Maximum curving speed with "
                  + ", ".join(f"{p / 1000:g} kN" for p in preloads) + " preload",
                  "Curve radius [m]",
                  [f"{100 * c:g} %: {kind} [m/s]" for c in cants
                   for kind in ("(2.59)", "full model")])
    by = {}
    for f in files:
        for r in f.rows:
            by.setdefault((float(r["radius"]), float(r["cant"])), (f, r))
    for radius_ in radii:
        cells = []
        for cant in cants:
            f, r = by.get((radius_, cant), (None, None))
            src = (str(f.path),) if f else ()
            cells.append(Cell(_float(r, "quasi_static"), None, WITHHELD, src))
            cells.append(Cell(_float(r, "dynamic"), None, WITHHELD, src))
        table.rows.append(Row(f"R-{_number(radius_)}", cells))
    table.notes.append("From " + ", ".join(str(f.path) for f in files) + " (monorail-sim "
                       "max-speed --json). The thesis's 'UM' column is our full model; the "
                       "thesis withholds the values: ours stand alone.")
    return table


def _float(row: dict | None, key: str) -> float | None:
    if row is None or row.get(key) is None:
        return None
    return float(row[key])


def table_2_5_from_runs(runs: list[RunRecord]) -> Table:
    """Table 2.5 from runs at the eq. 2.59 speed: that speed, and whether contact held."""
    def circle(run):
        seg = run.scenario.track.segments[2]
        return float(seg.radius), float(seg.cant)

    cants = sorted({circle(r)[1] for r in runs})
    table = Table("table_2_5", "Table 2.5: Maximum curving speed: full model at the eq. "
                  "2.59 speed", "Curve radius [m]",
                  [f"{100 * c:g} %: {kind}" for c in cants
                   for kind in ("(2.59) [m/s]", "full model at it [contact]")])
    grid = _Grid(table)
    for run in runs:
        grid.add(circle(run)[0], f"{circle(run)[1]!r}", run)
    grid.note_duplicates(lambda r, c: f"R {_number(r)} m, cant {c}")
    for radius_ in sorted({circle(r)[0] for r in runs}):
        cells = []
        for cant in cants:
            run = grid.run(radius_, f"{cant!r}")
            src = (str(run.folder),) if run else ()
            cells.append(Cell(float(run.scenario.speed) if run else None, None, WITHHELD, src))
            cells.append(Cell(_contact(run) if run else None, None, WITHHELD, src))
        table.rows.append(Row(f"R-{_number(radius_)}", cells))
    table.notes.append(
        "No max-speed --json table was found: these are the runs of "
        "scenarios/sweeps/thesis_table_2_5.yaml, one full-model run per pair at the eq. 2.59 "
        "speed (the run's speed, rounded down). 'kept' = no stabilizing tire lost its load "
        "(stab_tire_contact_loss_s zero for all four, over the recorded run); 'lost' gives "
        "the longest loss. The bisected full-model speed needs monorail-sim max-speed.")
    return table


def _contact(run: RunRecord) -> str:
    if run.diverged:
        return run.diverged
    losses = run.metrics.get("stab_tire_contact_loss_s")
    if not isinstance(losses, dict) or not losses:
        return "unknown (no stab_tire_contact_loss_s)"
    worst = max(float(v) for v in losses.values() if v is not None)
    return "kept" if worst <= 0 else f"lost ({worst:.3f} s)"


def generic_table(key: str, title: str, runs: list[RunRecord]) -> Table:
    """A table of runs matching no thesis study: varied fields and headline metrics."""
    fields = _varied(runs)
    metrics = [m for m in HEADLINE if any(value(r.metrics, m) is not None for r in runs)]
    table = Table(key, title, "run",
                  [f"{f}" for f in fields] + [f"{m} [{_unit(m)}]" for m in metrics])
    for run in runs:
        cells = [Cell(_text(_field(run, f)), None, NO_THESIS, (str(run.folder),))
                 for f in fields]
        cells += [Cell(run.diverged or value(run.metrics, m), None, NO_THESIS,
                       (str(run.folder),)) for m in metrics]
        table.rows.append(Row(run.folder.name, cells))
    notes = [m for m in metrics if any(isinstance(r.metrics.get(m), dict)
                                       and len(r.metrics[m]) > 1 for r in runs)]
    if notes:
        table.notes.append(f"{', '.join(notes)}: per-wheel or per-damper metrics are in "
                           "summary.json; a cell shows a value only where there is one entry.")
    return table


def _dump(run: RunRecord) -> dict:
    return _flat(run.scenario.model_dump(mode="json", by_alias=True))


def _flat(data: Any, prefix: str = "") -> dict:
    out = {}
    if isinstance(data, dict):
        for k, v in data.items():
            out.update(_flat(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.update(_flat(v, f"{prefix}[{i}]"))
    else:
        out[prefix] = data
    return out


def _varied(runs: list[RunRecord]) -> list[str]:
    keys = list(dict.fromkeys(k for r in runs for k in r.values))
    if keys:
        return keys
    dumps = [_dump(r) for r in runs]
    names = list(dict.fromkeys(k for d in dumps for k in d))
    return [k for k in names if k not in ("name", "description")
            and len({json.dumps(d.get(k), sort_keys=True) for d in dumps}) > 1]


def _field(run: RunRecord, path: str) -> Any:
    if path in run.values:
        return run.values[path]
    return _dump(run).get(path)


# -- all studies -------------------------------------------------------------------------

def _plot(out: Studies, key: str, title: str, signal: str, runs: list[RunRecord],
          where: str) -> None:
    recorded = [r for r in runs if r.has_recording]
    if not recorded:
        out.notes.append(f"{title}: not drawn: no run {where} with a recording (run.mcap).")
        return
    by: dict[str, RunRecord] = {}
    for run in recorded:
        by.setdefault(controller_id(run.scenario), run)
    out.plots.append(PlotSpec(key, title, signal, tuple((cid, by[cid]) for cid in _order(by))))


def build_studies(found: Collection) -> Studies:
    """Every table and figure the collected runs make.

    Parameters
    ----------
    found : Collection
        The runs and max-speed tables (:func:`monorail_sim.report.collect.collect`).

    Returns
    -------
    Studies
    """
    out = Studies()
    runs = found.runs

    def use(selected: list[RunRecord]) -> list[RunRecord]:
        out.used.update(str(r.folder) for r in selected)
        covering = []
        for run in selected:
            reason = uncovered(run)
            if reason is None:
                covering.append(run)
            else:
                out.short[str(run.folder)] = SkippedRun(run.folder, "complete", reason)
        return covering

    sec41 = use([r for r in runs if is_sec4_1(r)])
    for model in ("full", "reduced"):  # the two models' tables side by side
        of_model = [r for r in sec41 if r.scenario.model == model]
        if of_model:
            out.tables += [on_model(table_4_1(of_model), model),
                           on_model(table_4_2(of_model), model)]
    sec41 = [r for r in sec41 if _full(r)]
    if sec41:
        _plot(out, "fig_4_3", "Fig. 4.3: Vehicle body roll acceleration", "body_roll_accel",
              sec41, "on the Sec. 4.1 route")
        _plot(out, "fig_4_4", "Fig. 4.4: Vehicle body lateral acceleration",
              "body_lateral_accel", sec41, "on the Sec. 4.1 route")
        _plot(out, "fig_4_5", "Fig. 4.5: Vehicle body vertical displacement",
              "body_vertical", sec41, "on the Sec. 4.1 route")
    sec421 = use([r for r in runs if is_sec4_2_1(r)])
    for model in ("full", "reduced"):
        of_model = [r for r in sec421 if r.scenario.model == model]
        if of_model:
            out.tables.append(on_model(table_4_3(of_model), model))
    fig53 = use([r for r in runs if is_quarter_car(r, "thesis_fig5_3")])
    if fig53:
        out.tables += [table_5_2(fig53), table_5_3(fig53), table_5_4(fig53)]
    iso = use([r for r in runs if is_quarter_car(r, "iso8608")])
    if iso:
        for table in quarter_car_iso_tables(iso):
            out.tables.append(table)
            out.bars.append(BarSpec(table.key, table.title, table, table.columns[0]
                                    .split("[")[-1].rstrip("]")))
    sec61 = [r for r in runs if is_sec6_1(r)]
    calm = use([r for r in sec61 if r.scenario.wind.speed == 0])
    if calm:
        table = table_6_1(calm)
        out.tables.append(table)
        out.bars.append(BarSpec("fig_6_4", "Fig. 6.4: Front bogie lateral displacement "
                                "(peak to peak) by curve radius", table, "m"))
        at = {rad: [r for r in calm if _close(radius(r), rad)] for rad in (100.0, 200.0, 300.0)}
        _plot(out, "fig_6_5", "Fig. 6.5: Monorail body lateral displacement, R 300 m",
              "body_lateral", at[300.0], "at R 300 m without wind")
        _plot(out, "fig_6_6", "Fig. 6.6: Monorail body rolling angle, R 300 m", "body_roll",
              at[300.0], "at R 300 m without wind")
        _plot(out, "fig_6_7", "Fig. 6.7: Stabilizing tire deflection (front bogie, inner "
              "side), R 200 m", "stab_deflection_inner", at[200.0], "at R 200 m without wind")
        _plot(out, "fig_6_9", "Fig. 6.9: Voltage to the MR dampers, R 100 m",
              "damper_voltage", at[100.0], "at R 100 m without wind")
        _plot(out, "fig_6_10", "Fig. 6.10: MR damper forces, R 100 m", "damper_force",
              at[100.0], "at R 100 m without wind")
    windy = use([r for r in sec61 if _close(radius(r), 200.0)])
    if len({r.scenario.wind.speed for r in windy}) > 1 or any(
            r.scenario.wind.speed > 0 for r in windy):
        for table in wind_tables(windy):
            out.tables.append(table)
            out.bars.append(BarSpec(table.key, table.title, table,
                                    table.columns[0].split("[")[-1].rstrip("]")))
        _plot(out, "fig_6_14", "Fig. 6.14: Lateral slip of the front bogie's left running "
              "tire at a 3 m/s wind", "slip_angle_front_left",
              [r for r in windy if _close(r.scenario.wind.speed, 3.0)],
              "at R 200 m with a 3 m/s wind")
    if found.max_speed:
        out.tables.append(table_2_5_from_max_speed(found.max_speed))
    max_route = use([r for r in runs if is_max_speed_route(r)])
    if max_route and not found.max_speed:
        out.tables.append(table_2_5_from_runs(max_route))
    from monorail_sim.report.ride import ride_safety_tables

    out.tables += ride_safety_tables([r for r in runs if not r.diverged])
    rest = [r for r in runs if str(r.folder) not in out.used]
    groups: dict[str, list[RunRecord]] = {}
    for run in rest:
        groups.setdefault(run.sweep or "", []).append(run)
    for name, members in groups.items():
        key = "runs_" + "".join(c if c.isalnum() else "_" for c in name) if name else "runs"
        title = f"Sweep {name}: runs matching no thesis study" if name else \
            "Runs matching no thesis study"
        out.tables.append(generic_table(key, title, members))
    return out
