"""Tests of monorail_sim.report: runs and sweeps turned into the thesis's tables."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import pytest
from click.testing import CliRunner

from monorail_sim.cli import main
from monorail_sim.report import ReportError, build_report
from monorail_sim.report.render import cell_text
from monorail_sim.run import run_scenario
from monorail_sim.scenario import loads
from monorail_sim.sweep import run_sweep

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = ROOT / "scenarios" / "sweeps"

# Four short runs of the Sec. 6.1 route: R 200 / 300 m x passive / blf, 1 s each, their
# metrics over the 15 m they cover (a short run of the whole route is no thesis cell).
SMALL_SWEEP = f"""\
base: {ROOT / 'scenarios' / 'thesis_sec6_1_r200_passive.yaml'}
set: {{settle: 0.2, outputs.rerun: false, metrics.region: [0, 15]}}
duration: 1.0
grid:
  track.segments[2].radius: [200, 300]
  controller.name: [passive, blf]
"""


@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("report_sweep")
    (folder / "sweep.yaml").write_text(SMALL_SWEEP)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        table = run_sweep(folder / "sweep.yaml", folder / "out", workers=2)
    assert (table["status"] == "complete").all(), table[["run", "status", "message"]]
    return folder / "out"


@pytest.fixture(scope="module")
def small_report(small_sweep, tmp_path_factory):
    return build_report([small_sweep], tmp_path_factory.mktemp("report") / "report")


def _summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


def test_report_files_are_written_and_self_contained(small_report):
    assert small_report.markdown.is_file() and small_report.html.is_file()
    page = small_report.html.read_text()
    links = re.findall(r"""(?:src|href)\s*=\s*["']([^"']*)["']""", page)
    assert links and all(link.startswith("data:image/png;base64,") for link in links)
    images = re.findall(r"<img[^>]*>", page)
    assert len(images) == len(small_report.figures) > 0
    assert all('src="data:image/png;base64,' in img for img in images)
    assert "http://" not in page and "https://" not in page and "<link" not in page
    md = small_report.markdown.read_text()
    for figure in small_report.figures:
        assert figure.is_file() and figure.parent.name == "figures"
        assert f"](figures/{figure.name})" in md


def test_table_6_1_holds_the_runs_values(small_sweep, small_report):
    table = small_report.table("table_6_1")
    assert [r.label for r in table.rows] == ["60", "100", "200", "300"]
    assert table.columns == ["Uncontrolled [m]", "Passive [m]", "QLF [m]", "BLF [m]"]
    expected = {}
    for folder in small_sweep.iterdir():
        if (folder / "summary.json").is_file():
            meta = json.loads((folder / "sweep_run.json").read_text())["values"]
            column = {"passive": "Passive [m]", "blf": "BLF [m]"}[meta["controller.name"]]
            row = str(meta["track.segments[2].radius"])
            expected[(row, column)] = _summary(folder)["metrics"]["front_bogie_lateral_ptp"]
    assert len(expected) == 4
    for row in table.rows:
        for column, cell in zip(table.columns, row.cells):
            if (row.label, column) in expected:
                assert cell.ours == expected[(row.label, column)]
                assert cell.mark == "withheld" and cell.thesis is None
                ours, thesis = cell_text(cell)
                assert thesis == "(thesis: withheld)" and "diff" not in ours
            else:
                assert not cell.filled, (row.label, column)
    md = small_report.markdown.read_text()
    assert "(thesis: withheld)" in md and "Runs not used or failed" in md


def test_the_same_scenario_in_two_folders_is_one_result(small_sweep, tmp_path):
    import shutil

    shutil.copytree(small_sweep, tmp_path / "copy")
    report = build_report([small_sweep, tmp_path / "copy"], tmp_path / "report")
    table = report.table("table_6_1")
    assert any(n.startswith("4 cell(s) come from a scenario run in more than one folder")
               for n in table.notes), table.notes
    assert not any("different runs" in n for n in table.notes)
    assert table.cell("200", "BLF [m]").ours == _summary(
        small_sweep / "track.segments.2.radius=200__controller.name=blf")["metrics"][
        "front_bogie_lateral_ptp"]


# -- quarter-car runs (fast: the rig's road of 40 s in about 2 s) ------------------------------

QC_ISO = f"""\
base: {ROOT / 'scenarios' / 'thesis_sec5_4_iso_c_20ms_blf.yaml'}
set: {{outputs.mcap: false, outputs.rerun: false}}
duration: 5.0
grid:
  road.class: [A, B]
  speed: [10.0]
  controller: [{{name: constant, params: {{voltage: 1.5}}}}, blf]
"""


@pytest.fixture(scope="module")
def quarter_car_runs(tmp_path_factory) -> Path:
    """The Table 5.2-5.4 sweep as shipped, a small Sec. 5.4 sweep, a diverged run and a run
    of no thesis study."""
    runs = tmp_path_factory.mktemp("qc")
    sweep = runs / "iso.yaml"
    sweep.write_text(QC_ISO)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for file, out in ((SWEEPS / "thesis_quarter_car.yaml", runs / "rig"),
                          (sweep, runs / "iso")):
            table = run_sweep(file, out, workers=2)
            assert (table["status"] == "complete").all(), table[["run", "status", "message"]]
        own = loads("name: my_route\nspeed: 12.0\ntrack:\n  segments:\n"
                    "    - {type: straight, length: 80}\ncontroller: passive\nsettle: 0.2\n"
                    "outputs: {mcap: false, rerun: false}\n", "my_route.yaml")
        run_scenario(own, runs / "single" / "my_route", duration=0.5)
    # a run that left the beam: its metrics cover only what it ran
    folder = runs / "rig" / "controller=blf"
    summary = _summary(folder)
    summary.update(status="diverged", message="diverged at t = 12.3400 s: ...",
                   simulated_time_s=12.34)
    diverged = runs / "diverged" / "blf"
    diverged.mkdir(parents=True)
    (diverged / "summary.json").write_text(json.dumps(summary))
    return runs


def test_thesis_printed_cell_shows_ours_theirs_and_the_difference(quarter_car_runs,
                                                                  tmp_path):
    report = build_report([quarter_car_runs / "rig"], tmp_path / "report")
    table = report.table("table_5_2")
    assert table.columns == ["Uncontrolled", "Passive (1.5 V)", "QLF", "BLF"]
    blf = _summary(quarter_car_runs / "rig" / "controller=blf")["stage_metrics"]
    cell = table.cell("RMS ẍ1 sprung [m/s^2]", "BLF")
    ours = blf["random"]["body_vertical_accel_rms"]
    assert cell.ours == ours and cell.thesis == 0.6423 and cell.mark == "printed"
    assert cell.difference == pytest.approx(ours - 0.6423)
    assert cell.difference_pct == pytest.approx((ours - 0.6423) / 0.6423 * 100)
    text, thesis = cell_text(cell)
    assert thesis.startswith("thesis 0.6423; diff ")
    assert f"{text} {thesis}" in report.markdown.read_text()
    assert thesis in report.html.read_text()
    passive = table.cell("RMS ẍ1 sprung [m/s^2]", "Passive (1.5 V)")  # `constant` at 1.5 V
    constant = next(f for f in (quarter_car_runs / "rig").iterdir()
                    if f.name.startswith("controller=name-constant"))
    assert passive.ours == _summary(constant)["stage_metrics"]["random"][
        "body_vertical_accel_rms"] and passive.thesis == 1.1513
    ramp = report.table("table_5_3").cell("DLC [-]", "Steep ramp stage: QLF")
    qlf = _summary(quarter_car_runs / "rig" / "controller=qlf")["stage_metrics"]
    assert ramp.ours == qlf["ramp"]["dlc"]["quarter_car"] and ramp.thesis == 0.033
    energy = report.table("table_5_4")
    assert [r.label for r in energy.rows] == ["Passive (1.5 V)", "QLF", "BLF"]
    assert energy.cell("BLF", "Bump stage [J]").thesis == 0.174
    assert energy.cell("BLF", "Bump stage [J]").ours == blf["bump"]["damper_energy_j"][
        "quarter_car"]
    assert all(t.filled for t in report.tables if t.key.startswith("table_5"))


def test_not_printed_cells_diverged_and_other_runs(quarter_car_runs, tmp_path):
    report = build_report([quarter_car_runs / "iso", quarter_car_runs / "single",
                           quarter_car_runs / "diverged"], tmp_path / "report")
    comfort = report.table("fig_5_11")
    assert [r.label for r in comfort.rows] == ["class A, 10 m/s", "class B, 10 m/s"]
    cell = comfort.cell("class B, 10 m/s", "BLF [m/s^2]")
    b_blf = next(f for f in (quarter_car_runs / "iso").iterdir()
                 if f.name.startswith("road.class=B") and f.name.endswith("controller=blf"))
    assert cell.ours == _summary(b_blf)["metrics"]["comfort_vertical_wk"]
    assert cell.thesis is None and cell_text(cell)[1] == "(not printed)"
    assert any(f.name == "fig_5_11_bars.png" for f in report.figures)
    generic = report.table("runs")
    assert [r.label for r in generic.rows] == ["my_route"]
    assert "front_bogie_lateral_ptp [m]" in generic.columns
    # a diverged run is a result: its cells say so, and it is not "not used"
    rig = report.table("table_5_2")
    assert rig.cell("RMS ẍ1 sprung [m/s^2]", "BLF").ours == "diverged at t = 12.34 s"
    assert report.skipped == []
    assert "diverged at t = 12.34 s" in report.markdown.read_text()


def test_table_4_1_reductions_are_from_the_uncontrolled_run(tmp_path):
    sweep = tmp_path / "sec4_1.yaml"
    sweep.write_text(f"base: {ROOT / 'scenarios' / 'thesis_sec4_1.yaml'}\n"
                     "set: {settle: 0.2, outputs.mcap: false, outputs.rerun: false,"
                     " metrics.region: [0, 10]}\n"  # the 10 m it covers
                     "duration: 1.0\ngrid:\n  controller.name: [uncontrolled, passive]\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run_sweep(sweep, tmp_path / "runs", workers=2)
    report = build_report([tmp_path / "runs"], tmp_path / "report")
    table = report.table("table_4_1")
    m = {name.split("=")[1]: _summary(tmp_path / "runs" / name)["metrics"]
         for name in ("controller.name=uncontrolled", "controller.name=passive")}
    unc, ours = (m[c]["body_vertical_accel_rms"] for c in ("uncontrolled", "passive"))
    cell = table.cell("Reduction (z̈11) [%]", "RMS Passive")
    assert cell.ours == pytest.approx((unc - ours) / unc * 100.0)
    assert cell.thesis == 49.47  # Table 4.1, passive, RMS z11
    assert table.cell("z̈11 vertical [m/s^2]", "RMS Passive").ours == ours
    assert table.cell("z̈11 vertical [m/s^2]", "RMS Passive").thesis == 0.014
    assert table.cell("Reduction (z̈11) [%]", "RMS Uncontrolled").ours == 0.0
    assert not table.cell("z̈11 vertical [m/s^2]", "RMS H∞").filled  # no hinf run here
    comfort = report.table("table_4_2")
    assert comfort.cell("Vertical (W_k)", "Uncontrolled [m/s^2]").ours == m["uncontrolled"][
        "comfort_vertical_wk"]
    assert comfort.cell("Vertical (W_k)", "Uncontrolled [m/s^2]").thesis == 0.0085


def test_table_4_1_of_the_reduced_model_stands_beside_the_full_models(tmp_path):
    # chapter 4 tested its controllers on the 15-DOF model first: its runs of the Sec. 4.1
    # route fill a table of their own, with the same rows and thesis columns
    sweep = tmp_path / "sec4_1_reduced.yaml"
    sweep.write_text(f"base: {ROOT / 'scenarios' / 'thesis_sec4_1.yaml'}\n"
                     "set: {model: reduced, outputs.mcap: false, outputs.rerun: false,"
                     " metrics.region: [0, 20]}\n"
                     "duration: 2.0\ngrid:\n  controller.name: [uncontrolled, passive]\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run_sweep(sweep, tmp_path / "runs", workers=2)
    report = build_report([tmp_path / "runs"], tmp_path / "report")
    keys = [t.key for t in report.tables]
    assert "table_4_1_reduced" in keys and "table_4_2_reduced" in keys
    assert "table_4_1" not in keys  # no full-model run here
    table = report.table("table_4_1_reduced")
    assert "reduced 15-DOF model" in table.title
    m = {name.split("=")[1]: _summary(tmp_path / "runs" / name)["metrics"]
         for name in ("controller.name=uncontrolled", "controller.name=passive")}
    ours = m["passive"]["body_vertical_accel_rms"]
    assert table.cell("z̈11 vertical [m/s^2]", "RMS Passive").ours == ours
    assert table.cell("z̈11 vertical [m/s^2]", "RMS Passive").thesis == 0.014


def test_empty_folder_is_an_error(tmp_path):
    with pytest.raises(ReportError, match=re.escape(f"{tmp_path}: no run found")):
        build_report([tmp_path], tmp_path / "report")
    result = CliRunner().invoke(main, ["report", str(tmp_path), "--out",
                                       str(tmp_path / "report")])
    assert result.exit_code == 1
    assert f"error: {tmp_path}: no run found" in result.output
    assert not (tmp_path / "report").exists()


def test_cli_report_writes_where_it_says(small_sweep, tmp_path):
    out = tmp_path / "cli_report"
    result = CliRunner().invoke(main, ["report", str(small_sweep), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert f"wrote {out / 'report.md'} and {out / 'report.html'}" in result.output


# -- the thesis's sweeps, in full ------------------------------------------------------------

FULL_SWEEPS = ("thesis_table_6_1", "thesis_fig_6_12", "thesis_table_4_1", "thesis_table_4_3",
               "thesis_quarter_car", "thesis_sec5_4")


@pytest.mark.slow
def test_report_of_the_full_thesis_sweeps(tmp_path):
    from monorail_sim import maxspeed

    pytest.importorskip("slycot", reason="Table 4.1 and 4.3 need hinf: pip install .[hinf]")
    files = [SWEEPS / f"{name}.yaml" for name in FULL_SWEEPS]
    runs = tmp_path / "runs"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for file in files:
            table = run_sweep(file, runs / file.stem)
            bad = table[table["status"] != "complete"]
            # at 15 m/s the R 60 m circle rolls the bogie off the beam (thesis Sec. 6.1: the
            # speed is too high below R 200 m; test_scenarios_run.DIVERGING): those four
            # runs diverge, and no other; a divergence is a result, shown in its cell
            assert (bad["status"] == "diverged").all(), bad[["run", "status", "message"]]
            meant = (table[table["track.segments[2].radius"] == 60]
                     if file.stem == "thesis_table_6_1" else table.iloc[:0])
            assert list(bad["run"]) == list(meant["run"]), bad[["run", "message"]]
        rows = maxspeed.max_speed_table([50, 100, 150, 200, 300], [0.03, 0.05, 0.08, 0.12],
                                        13000.0)
    (runs / "table_2_5.json").write_text(json.dumps(maxspeed.to_json(rows)))
    report = build_report([runs], tmp_path / "report")
    keys = {t.key for t in report.tables}
    for key in ("table_2_5", "table_4_1", "table_4_2", "table_4_3", "table_5_2", "table_5_3",
                "table_5_4", "table_6_1", "fig_6_12", "fig_6_13"):
        assert key in keys, f"{key} missing; tables: {sorted(keys)}"
    empty = [(t.key, r.label, c) for t in report.tables for r in t.rows
             for c, cell in zip(t.columns, r.cells) if not cell.filled]
    assert not empty, empty
    assert report.skipped == []
    assert len(report.figures) >= 10


def test_ride_and_running_safety_table_per_sweep(small_sweep, small_report):
    import pandas as pd

    tables = [t for t in small_report.tables if t.key.startswith("ride_safety_")]
    assert len(tables) == 1 and tables[0].title.startswith("Ride and running safety: sweep")
    table = tables[0]
    assert table.columns == ["value [-, N]", "limit or rating", "verdict"]
    results = pd.read_csv(small_sweep / "results.csv")
    for column in ("sperling_vertical[worst]", "comfort_nmv_blocks",
                   "running_tire_load_reduction_peak[bogie_front/run_FL]",
                   "overturning_coefficient_peak[bogie_rear]",
                   "stab_overturning_coefficient_peak[bogie_front]",
                   "guide_tire_force_peak[bogie_front/guide_FL]", "ride_rating[sperling_lateral]"):
        assert column in results.columns, column
    for folder in small_sweep.iterdir():
        if not (folder / "summary.json").is_file():
            continue
        m = _summary(folder)["metrics"]
        rows = {r.label.split(": ", 1)[1]: r.cells for r in table.rows
                if r.label.startswith(folder.name + ": ")}
        cells = rows["sperling_vertical (worst position)"]
        assert cells[0].ours == m["sperling_vertical"]["worst"]
        assert cells[1].ours.startswith(m["ride_rating"]["sperling_vertical"])
        assert cells[2].ours == ("pass" if m["sperling_vertical"]["worst"] <= 3.0 else "fail")
        worst = max(m["overturning_coefficient_peak"].values())
        cells = rows["overturning_coefficient_peak (worst)"]
        assert cells[0].ours == worst and cells[1].ours == "limit 0.8"
        assert cells[2].ours == ("pass" if worst <= 0.8 else "fail")
        # 1 s runs: shorter than one EN 12299 block, and the table says so
        cells = rows["comfort_nmv (worst position)"]
        assert cells[0].ours == "no full 5 s block" and "over 0 of the standard's 60" in \
            cells[1].ours


def test_ride_and_running_safety_table_per_run(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario = loads((ROOT / "scenarios" / "thesis_sec6_1_r200_passive.yaml").read_text()
                         + "\noutputs: {mcap: false, rerun: false}\nsettle: 0.2\n",
                         "run.yaml")
    _, summary = run_scenario(scenario, tmp_path / "run", duration=6.0)
    report = build_report([tmp_path / "run"], tmp_path / "report")
    table = report.table("ride_safety")
    m = summary["metrics"]
    nmv = table.cell("run: comfort_nmv (worst position)", "value [-, N]")
    assert nmv.ours == m["comfort_nmv"]["worst"] and m["comfort_nmv_blocks"] == 1.0
    assert "over 1 of the standard's 60" in table.cell("run: comfort_nmv (worst position)",
                                                        "limit or rating").ours
    reduction = max(m["running_tire_load_reduction_peak"].values())
    assert table.cell("run: running_tire_load_reduction_peak (worst)",
                      "value [-, N]").ours == reduction
    assert "Ride and running safety" in report.markdown.read_text()
