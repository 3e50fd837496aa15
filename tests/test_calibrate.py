"""Calibration: the study file's errors, the recovery of known parameters from targets made
with them, the calibrated file, the rerun and the command."""

from __future__ import annotations

import json
import warnings

import pytest
from conftest import ROOT
from test_sensitivity import BASE as SHORT_ROUTE

from monorail_sim.scenario import SHIPPED_VEHICLE, load, override
from monorail_sim.study import StudyError
from monorail_sim.study.calibration import load_calibration, run_calibration
from monorail_sim.study.parameters import ParameterFile
from monorail_sim.vehicle.params import load_params

# The reduced model on the sensitivity tests' short route, made rough (20 ms a run).
BASE = SHORT_ROUTE.replace("name: reduced_short", "name: reduced_rough").replace(
    "controller: passive\n", "roughness:\n  running: {psd: iso8608, left: 3.0e-6, right:"
    " 3.0e-6}\n  band: [0.01, 10.0]\ncontroller: passive\nseed: 2\n")
# The body's roll inertia moves its roll acceleration, the air springs' shear stiffness
# the lateral offsets: three targets made with both changed pin both down.
TRUE = {"body.Ixx": 32000.0, "suspension.K6": 120000.0}
METRICS = (("body_roll_accel_rms", "rad/s^2"), ("body_lateral_ptp", "m"),
           ("front_bogie_lateral_ptp", "m"))
FREE = """free:
  vehicle.body.Ixx: {range: [2.0e+4, 3.5e+4], reason: "uniform box +-30 %"}
  vehicle.suspension.K6: {range: [1.0e+5, 2.0e+5], reason: "metro air springs"}
"""


@pytest.fixture(scope="module")
def targets(tmp_path_factory):
    """Target lines made with the TRUE parameters, and the folder of base.yaml."""
    from monorail_sim.run import run_scenario

    folder = tmp_path_factory.mktemp("calibrate")
    (folder / "base.yaml").write_text(BASE)
    pfile = ParameterFile(SHIPPED_VEHICLE, "vehicle")
    true = folder / "true_vehicle.yaml"
    true.write_text(pfile.derived_text(TRUE, {k: "estimate: the truth" for k in TRUE}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, summary = run_scenario(override(load(folder / "base.yaml"), {"vehicle": str(true)}))
    lines = [f"  - {{scenario: base.yaml, metric: {m}, value: {summary['metrics'][m]!r},"
             f" unit: {u}, source: \"made with Ixx 32000, K6 120000\"}}" for m, u in METRICS]
    return folder, "targets:\n" + "\n".join(lines) + "\n"


def _file(folder, text: str, name: str = "cal.yaml"):
    path = folder / name
    path.write_text(text)
    return path


def test_calibration_recovers_the_parameters_the_targets_were_made_with(targets):
    folder, lines = targets
    cal = load_calibration(_file(folder, lines + FREE))
    result = run_calibration(cal, folder / "out", workers=2)
    assert result.before.rms_pct > 0.5  # the file's values miss the targets
    assert result.after.rms_pct < 0.01
    assert result.after.values["vehicle.body.Ixx"] == pytest.approx(32000.0, rel=2e-3)
    assert result.after.values["vehicle.suspension.K6"] == pytest.approx(120000.0, rel=2e-3)
    # the calibrated file: its own reader takes it, the sources and comments say what moved
    calibrated = result.files["vehicle"]
    params = load_params(calibrated)
    assert params.body.Ixx == pytest.approx(32000.0, rel=2e-3)
    source = params.sources["suspension.K6"]
    assert source.startswith("calibrated: made with Ixx 32000, K6 120000, residual ")
    text = calibrated.read_text()
    assert "# calibration cal (was 150000 N/m, source 'estimate: air-spring shear" in text
    assert params.sources["suspension.K5"].startswith("thesis")  # the rest as it was
    data = json.loads((folder / "out" / "calibration.json").read_text())
    assert data["kind"] == "calibration" and len(data["targets"]) == 3
    assert data["rms_after_pct"] == pytest.approx(result.after.rms_pct)
    assert "| 20 %" in result.summary and "K6" in result.summary
    # a rerun into the folder replays the same steps from the evaluations it kept
    again = run_calibration(cal, folder / "out", workers=2)
    assert again.after.values == result.after.values and again.evaluations == result.evaluations


BAD = [
    # (name, (old, new) in the good file, line, path, words)
    ("a thesis value freed", ("vehicle.suspension.K6: {range: [1.0e+5, 2.0e+5]",
                              "vehicle.suspension.K5: {range: [5.0e+5, 1.5e+6]"), 7,
     "free.vehicle.suspension.K5", ["suspension.K5 of vehicle.yaml is not an estimate",
                                    "thesis Appendix B: K5 = 980 kN/m"]),
    ("a scenario field freed", ("vehicle.suspension.K6", "dampers.force_scale"), 7,
     "free.dampers.force_scale", ["parameter-file entries"]),
    ("unknown entry", ("vehicle.suspension.K6", "vehicle.suspension.K66"), 7,
     "free.vehicle.suspension.K66", ["no entry suspension.K66"]),
    ("file value outside the range", ("[1.0e+5, 2.0e+5]", "[1.6e+5, 2.0e+5]"), 7,
     "free.vehicle.suspension.K6", ["150000 N/m lies outside the range"]),
    ("a corner the file refuses", ("vehicle.suspension.K6: {range: [1.0e+5, 2.0e+5]",
                                   "vehicle.geometry.Lz6: {range: [0.5, 0.8]"), 7,
     "free.vehicle.geometry.Lz6", ["corner 1 of the ranges", "guide tires' upper edge"]),
    ("wrong unit", ("unit: m, ", "unit: mm, "), 3, "targets[1].unit",
     ["must be 'm' (the unit of base:body_lateral_ptp)"]),
    ("a stray key", ("metric: body_lateral_ptp, value: ",
                     "metric: body_lateral_ptp, value: 0, x: "), 3, "targets[1].x",
     ["unknown field"]),
    ("both kinds", ("{scenario: base.yaml, metric: body_lateral_ptp,",
                    "{max_speed: {radius: 50, cant: 0.05}, scenario: base.yaml, metric:"
                    " body_lateral_ptp,"), 3, "targets[1]", ["one of the two"]),
    ("no metric's scenario", ("{scenario: base.yaml, metric: body_lateral_ptp,",
                              "{metric: body_lateral_ptp,"), 3, "targets[1].scenario",
     ["scenario is missing"]),
    ("repeated target", ("metric: front_bogie_lateral_ptp", "metric: body_lateral_ptp"), 4,
     "targets[2]", ["also target 1"]),
    ("unknown loss", (FREE, FREE + "loss: l2\n"), 8, "loss", ["linear, soft_l1"]),
    ("no free parameter", (FREE, "free: {}\n"), 5, "free", ["must not be empty"]),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_calibration_files_say_where(targets, case):
    folder, lines = targets
    _, (old, new), line, path, words = case
    text = lines + FREE
    assert old in text
    file = _file(folder, text.replace(old, new, 1), "bad.yaml")
    with pytest.raises(StudyError) as info:
        load_calibration(file)
    error = info.value
    assert (error.line, error.path) == (line, path), str(error)
    for word in words:
        assert word in str(error)


def test_a_reference_of_zero_and_another_vehicle_are_errors(targets):
    folder, lines = targets
    text = ("targets:\n  - {scenario: base.yaml, metric: body_roll_ptp, value: 0, unit: rad,"
            " source: x}\n" + FREE)
    with pytest.raises(StudyError, match="targets.0..value: must be a finite number other"
                                         " than 0"):
        load_calibration(_file(folder, text, "zero.yaml"))
    other = folder / "other.yaml"
    other.write_text(BASE.replace("model: reduced", f"model: reduced\nvehicle: "
                                  f"{folder / 'true_vehicle.yaml'}"))
    text = lines.replace("scenario: base.yaml", "scenario: other.yaml") + FREE
    with pytest.raises(StudyError, match="runs the vehicle file .*true_vehicle.yaml, not the"
                                         " calibrated"):
        load_calibration(_file(folder, text, "other_cal.yaml"))


def test_the_command_calibrates_and_fails_on_a_thesis_value(targets):
    from click.testing import CliRunner

    from monorail_sim.cli import main

    folder, lines = targets
    runner = CliRunner()
    bad = _file(folder, lines + FREE.replace("body.Ixx", "body.mass"), "bad_cmd.yaml")
    result = runner.invoke(main, ["calibrate", str(bad)])
    assert result.exit_code == 1
    assert "free.vehicle.body.mass: body.mass of vehicle.yaml is not an estimate" in \
        result.output


def test_shipped_calibrations_check():
    for path in sorted((ROOT / "scenarios" / "studies").glob("calibrate_*.yaml")):
        cal = load_calibration(path)
        assert all(cal.planner.entries[n].estimated for n in cal.names)
        assert all(t.source for t in cal.spec.targets)


@pytest.mark.slow
def test_the_margin_root_is_the_bisected_maximum_speed():
    """The continuous margin's root and `max-speed`'s bisection answer the same check."""
    from monorail_sim import maxspeed
    from monorail_sim.study.curving import max_speed
    from monorail_sim.study.schema import MaxSpeedCase

    case = MaxSpeedCase(radius=200.0, cant=0.05, preload=13000.0)
    found = max_speed(case, SHIPPED_VEHICLE, tolerance=0.005)
    row = maxspeed.dynamic_max_speed(200.0, 0.05, 13000.0, found.quasi_static)
    # the bisection's answer is the highest speed it saw keep the load, within 0.05 m/s
    assert row.dynamic - 0.01 <= found.speed <= row.dynamic + maxspeed_tolerance(row)
    # every run's margin has the sign of the check at its speed
    for speed, margin in found.evaluated:
        lost = maxspeed.loses_contact(200.0, 0.05, speed, 13000.0,
                                      maxspeed.transition_length(200.0, found.quasi_static))
        assert (margin <= 0) == lost, (speed, margin)


def maxspeed_tolerance(row) -> float:
    """The width of the bisection's last bracket [m/s]."""
    return (row.lowest_loss - row.dynamic) + 0.01 if row.lowest_loss else 0.06


def test_the_shipped_calibrated_file_reads_and_says_what_moved():
    path = ROOT / "monorail_sim" / "params" / "vehicle_calibrated_table_2_5.yaml"
    calibrated, default = load_params(path), load_params()
    moved = {k for k, v in calibrated.sources.items() if v.startswith("calibrated:")}
    assert moved == {"geometry.Lx4", "suspension.K6", "geometry.Lx3", "geometry.Lz6"}
    for key in moved:
        assert "residual 5.3 %" in calibrated.sources[key]
        assert default.sources[key].startswith("estimate:")  # only estimates were freed
    same = set(default.sources) - moved
    assert all(calibrated.sources[k] == default.sources[k] for k in same)
    assert "was 150000 N/m, source 'estimate: air-spring shear" in path.read_text()
