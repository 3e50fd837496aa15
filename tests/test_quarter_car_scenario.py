"""Quarter-car scenarios (thesis chapter 5): the road section, its checks, and the run."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import ROOT
from monorail_sim.cli import main
from monorail_sim.metrics import compute_metrics
from monorail_sim.quarter_car.loop import run_quarter_car, scenario_road
from monorail_sim.quarter_car.model import QuarterCar
from monorail_sim.quarter_car.params import load_quarter_car
from monorail_sim.quarter_car.road import iso8608_road
from monorail_sim.run import run_scenario
from monorail_sim.scenario import ScenarioError, loads, override
from monorail_sim.scenario.schema import SHIPPED_QUARTER_CAR

RIG = ROOT / "scenarios" / "thesis_sec5_1_rig_road_blf.yaml"
ISO = ROOT / "scenarios" / "thesis_sec5_4_iso_c_20ms_blf.yaml"
BASE = ("name: q\nmodel: quarter_car\nspeed: 10.0\n"
        "outputs: {mcap: false, rerun: false}\n")


def _q(text: str):
    return loads(BASE + text, "q.yaml")


def test_a_quarter_car_reads_table_5_1_by_default():
    sc = _q("road: {profile: thesis_fig5_3}\n")
    assert sc.vehicle == SHIPPED_QUARTER_CAR and not hasattr(sc, "track")
    # the three stages of Fig. 5.3, end to end, from the parameter file
    r = load_quarter_car().road
    assert sc.road_stages() == {
        "random": (0.0, r["random_duration"]),
        "ramp": (r["random_duration"], r["random_duration"] + r["ramp_duration"]),
        "bump": (r["random_duration"] + r["ramp_duration"],
                 r["random_duration"] + r["ramp_duration"] + r["bump_duration"])}
    assert sc.end_time == pytest.approx(sum(r[f"{s}_duration"] for s in ("random", "ramp",
                                                                          "bump")))


@pytest.mark.parametrize("text, where, message", [
    ("", "q.yaml:1 road", "required for model quarter_car"),
    ("road: {profile: iso8608}\nduration: 5.0\n", "road.class", "needs class (A-H) or level"),
    ("road: {profile: iso8608, class: B, level: 1.0e-5}\nduration: 5.0\n", "road.level",
     "not both"),
    ("road: {profile: thesis_fig5_3, class: B}\n", "road.class", "not used by profile"),
    ("road: {profile: iso8608, class: B, band: [2.0, 1.0]}\nduration: 5.0\n", "road.band",
     "0 < n_low < n_high"),
    ("road: {profile: iso8608, class: B}\n", "duration", "has no end"),
    ("road: {profile: thesis_fig5_3}\nduration: 41.0\n", "duration", "past the end"),
    ("road: {profile: thesis_fig5_3}\npreload: 9000\n", "preload", "not used by model"),
    ("road: {profile: thesis_fig5_3}\nsettle: 1.0\n", "settle", "not used by model"),
    ("road: {profile: thesis_fig5_3}\nwind: {speed: 3.0}\n", "wind", "not used by model"),
    ("road: {profile: thesis_fig5_3}\ntrack: {segments: [{type: straight, length: 10}]}\n",
     "track", "not used by model"),
    ("road: {profile: thesis_fig5_3}\nmetrics: {region: circular}\n", "metrics.region",
     "stage of the thesis_fig5_3 road"),
    ("road: {profile: iso8608, class: A}\nduration: 5.0\nmetrics: {region: ramp}\n",
     "metrics.region", "stage of the iso8608 road"),
    ("road: {profile: iso8608, class: A}\nduration: 5.0\nmetrics: {region: [1.0, 6.0]}\n",
     "metrics.region[1]", "t_end must be <= the run time 5 s"),
])
def test_bad_quarter_car_scenarios_name_the_field(text, where, message):
    with pytest.raises(ScenarioError) as info:
        _q(text)
    assert where in str(info.value) and message in str(info.value)


def test_the_vehicle_runs_on_a_track_not_a_road():
    text = ("name: v\nspeed: 10.0\nroad: {profile: thesis_fig5_3}\n"
            "track: {segments: [{type: straight, length: 50}]}\n")
    with pytest.raises(ScenarioError, match="road: quarter car only"):
        loads(text, "v.yaml")
    with pytest.raises(ScenarioError, match="track: required for model full"):
        loads("name: v\nspeed: 10.0\n", "v.yaml")
    with pytest.raises(ScenarioError, match="quarter-car road stage"):
        loads("name: v\nspeed: 10.0\ntrack: {segments: [{type: straight, length: 50}]}\n"
              "metrics: {region: bump}\n", "v.yaml")


def test_an_iso_class_is_its_geometric_mean_level():
    """Class C is G_d(n0) = 256e-6 m^3/cycle (ISO 8608, thesis Table 2.2): the same road as
    the level itself, sample for sample."""
    by_class = _q("road: {profile: iso8608, class: C}\nduration: 3.0\nseed: 4\n")
    by_level = _q("road: {profile: iso8608, level: 2.56e-4}\nduration: 3.0\nseed: 4\n")
    params = load_quarter_car()
    a, b = scenario_road(by_class, params), scenario_road(by_level, params)
    np.testing.assert_array_equal(a.height, b.height)
    ref = iso8608_road(10.0, 3.0, 0.001, 256e-6, (0.011, 2.83), seed=4)
    np.testing.assert_array_equal(a.height, ref.height)
    assert a.time[1] - a.time[0] == pytest.approx(0.001)  # the physics step


def test_uncontrolled_response_matches_the_iso_psd_through_the_transfer_function():
    """Dampers removed, the quarter car is linear: the sprung-mass acceleration variance is
    the integral of |H(j 2 pi f)|^2 G_t(f) over the band, G_t(f) = G_d(f / V) / V (ISO 8608,
    eq. 2.21). An independent closed form of the road and the model together."""
    sc = _q("road: {profile: iso8608, class: B}\nduration: 60.0\ncontroller: uncontrolled\n"
            "seed: 2\n")
    result, summary = run_scenario(sc)
    A, B, C, D = QuarterCar(load_quarter_car()).matrices()
    v, g0 = sc.speed, 64e-6
    n = np.geomspace(0.011, 2.83, 4000)
    f = n * v
    out = {"sprung/acceleration": 2, "suspension/travel": 5}
    for channel, row in out.items():
        h = np.array([(C[row] @ np.linalg.solve(2j * np.pi * fk * np.eye(4) - A, B[:, 1])
                       + D[row, 1]) for fk in f])
        gt = g0 * (n / 0.1) ** -2 / v
        expected = math.sqrt(np.trapezoid(np.abs(h) ** 2 * gt, f))
        steady = result.time > 5.0  # past the start from rest
        got = float(np.sqrt(np.mean(result[channel][steady] ** 2)))
        assert got == pytest.approx(expected, rel=0.1), channel
    assert summary["metrics"]["body_vertical_accel_rms"] == pytest.approx(
        float(np.sqrt(np.mean(result["sprung/acceleration"] ** 2))))


def test_a_scenario_run_is_the_loop_it_describes():
    """run_scenario on the rig's road is run_quarter_car with the file's road, plant,
    unscaled lab damper, 250 Hz sampling, noise and seed: bit for bit."""
    from controllers.blf import BLF
    from monorail_sim.dampers import load_params

    sc = override(loads(RIG.read_text(), str(RIG)), {"outputs.mcap": False,
                                                     "outputs.rerun": False})
    result, summary = run_scenario(sc, duration=3.0)
    params = load_quarter_car()
    road = scenario_road(sc, params, 3.0)
    direct = run_quarter_car(BLF.from_config({}), road, design_params=params,
                             design_damper=load_params().with_scale(1.0), sample_rate=250.0,
                             noise="thesis_eq3_6", seed=1)
    for name in direct.names:
        np.testing.assert_array_equal(result[name], direct[name], err_msg=name)
    assert result.time[-1] == pytest.approx(3.0)
    assert summary["status"] == "complete"


def test_stage_metrics_take_each_stage_alone(tmp_path):
    sc = override(loads(RIG.read_text(), str(RIG)), {"outputs.rerun": False})
    result, summary = run_scenario(sc, tmp_path / "run")
    stages = summary["stage_metrics"]
    assert list(stages) == ["random", "ramp", "bump"]
    for stage, (start, end) in sc.road_stages().items():
        assert stages[stage] == compute_metrics(result.window(start, end))
    # the ramp and the bump excite the rig after the random stage has faded out
    assert stages["bump"]["suspension_travel_ptp"]["quarter_car"] > 0.01
    on_disk = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert on_disk["stage_metrics"]["random"]["dlc"] == stages["random"]["dlc"]
    assert (tmp_path / "run" / "run.mcap").is_file()
    # a region in the scenario restricts `metrics` to it
    ramp = override(sc, {"metrics.region": "ramp", "outputs.mcap": False})
    _, s2 = run_scenario(ramp)
    assert s2["metrics"] == stages["ramp"]


def test_cli_runs_a_quarter_car_scenario(tmp_path):
    out = tmp_path / "iso"
    result = CliRunner().invoke(main, ["run", str(ISO), "--out", str(out), "--duration", "2",
                                       "--quiet"])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "quarter_car" and summary["status"] == "complete"
    assert set(summary["stage_metrics"]) == {"random"}
    assert {"run.mcap", "run.rrd"} <= {p.name for p in out.iterdir()}
    from monorail_sim.run import load_run

    recorded = load_run(out)
    assert "sprung/acceleration" in recorded.names and "road/profile" in recorded.names


def test_cli_region_is_checked_like_the_scenario_field(tmp_path):
    out = tmp_path / "rig"
    bad = CliRunner().invoke(main, ["run", str(RIG), "--out", str(out), "--region", "circular"])
    assert bad.exit_code == 1
    assert "--region" in bad.output and "stage of the thesis_fig5_3 road" in bad.output
    assert not out.exists()
    ok = CliRunner().invoke(main, ["run", str(RIG), "--out", str(out), "--region", "20,30",
                                   "--quiet"])
    assert ok.exit_code == 0, ok.output
    summary = json.loads((out / "summary.json").read_text())
    scenario = loads(summary["scenario_text"], "rig.yaml")
    result = run_scenario(override(scenario, {"outputs.mcap": False, "outputs.rerun": False}))[0]
    assert summary["metrics"] == compute_metrics(result.window(20.0, 30.0))


def test_the_route_models_refuse_a_quarter_car_scenario():
    from monorail_sim import reduced
    from monorail_sim.full.cosim import CoSimulation

    sc = loads(RIG.read_text(), str(RIG))
    for make, what in ((CoSimulation, "the full model"), (reduced.run, "the reduced model")):
        with pytest.raises(ValueError, match=f"{what} needs a route"):
            make(sc)


def test_a_parameter_file_of_the_other_model_is_refused_at_validation():
    from monorail_sim.scenario.schema import SHIPPED_VEHICLE

    with pytest.raises(ScenarioError) as info:
        _q(f"vehicle: {SHIPPED_VEHICLE}\nroad: {{profile: iso8608, class: A}}\nduration: 2.0\n")
    assert "q.yaml:5 vehicle: not a quarter-car parameter file" in str(info.value)
    assert "vehicle.yaml:" in str(info.value) and "unknown key" in str(info.value)
    with pytest.raises(ScenarioError, match="vehicle: not a vehicle parameter file"):
        loads(f"name: v\nspeed: 10.0\nvehicle: {SHIPPED_QUARTER_CAR}\n"
              "track: {segments: [{type: straight, length: 50}]}\n", "v.yaml")


def test_a_stop_request_ends_the_rig_after_its_step():
    # a signal sets stop_requested (monorail_sim.run): the run ends there, keeping the rest
    from monorail_sim.quarter_car.loop import run_quarter_car
    from monorail_sim.quarter_car.params import load_quarter_car
    from monorail_sim.quarter_car.road import iso8608_road
    from controllers.basic import Passive

    polls = []
    road = iso8608_road(10.0, 2.0, 0.001, 16e-6, seed=1)
    result = run_quarter_car(Passive(Passive.Params()), road, design_params=load_quarter_car(),
                             should_stop=lambda: polls.append(1) or len(polls) >= 500)
    assert result.status == "interrupted" and "interrupted at t = 0.4990 s" in result.message
    assert result.time.size == 500 and result.time[-1] == pytest.approx(0.499)
