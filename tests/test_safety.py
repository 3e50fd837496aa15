"""Running safety: static loads, unloading and overturning on a statically tilted vehicle."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

from monorail_sim import quasistatic as qs
from monorail_sim.metrics import compute_metrics, safety
from monorail_sim.vehicle.params import load_params

G = 9.81  # the model's gravity
CANT = 0.02
RADIUS = 20000.0
SPEED = 3.0


def test_static_running_load_by_the_lever_rule():
    p = load_params()
    # (m11 / 2 + m2) g / 4 with Lx1 = Lx2: (7110 + 6200) 9.81 / 4
    assert safety.static_running_load(p, "bogie_front") == pytest.approx(32642.775)
    geometry = dataclasses.replace(p.geometry, Lx1=3.0, Lx2=6.0)
    q = dataclasses.replace(p, geometry=geometry)
    assert safety.static_running_load(q, "bogie_front") == pytest.approx(
        (14220 * 6 / 9 + 6200) * G / 4)
    assert safety.static_running_load(q, "bogie_rear") == pytest.approx(
        (14220 * 3 / 9 + 6200) * G / 4)
    with pytest.raises(ValueError, match="bogie"):
        safety.static_running_load(p, "bogie_middle")


@pytest.fixture(scope="module")
def tilted():
    # at 3 m/s on a 2 % cant of radius 20 km the vehicle stands statically tilted: the
    # unbalanced acceleration is V^2/R cos(theta) - g sin(theta) = -0.196 m/s^2
    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.scenario import loads
    from monorail_sim.track.guideway import Guideway

    text = ("name: tilted\nspeed: 3.0\ncontroller: uncontrolled\nsettle: 0.5\ntrack:\n"
            "  segments:\n    - {type: straight, length: 5}\n"
            "    - {type: transition, length: 10}\n"
            f"    - {{type: circular, length: 100, radius: {RADIUS}, cant: {CANT}, hand: right}}\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario = loads(text, "tilted.yaml")
    sim = CoSimulation(scenario)
    result = sim.run(duration=12.0)
    region = (31.0, 36.0)  # the last 5 s but a bit: both bogies on the circle, settled
    return sim, result, compute_metrics(result, Guideway.from_scenario(scenario), region), region


def test_load_reduction_and_overturning_equal_the_static_load_transfer(tilted):
    sim, result, m, (s0, s1) = tilted
    p = sim.params
    theta = math.atan(CANT)
    inside = (result["car_body/station"] >= s0) & (result["car_body/station"] <= s1)
    k2, ly4 = p.tires.running.K2, p.geometry.Ly4
    for bogie in ("bogie_front", "bogie_rear"):
        # by hand: the four tires share M g cos(theta); the bogie's roll phi relative to the
        # beam compresses the low (right, inner) side's tires by Ly4 phi and relieves the
        # high side's: a transfer of K2 Ly4 phi per tire
        p_static = safety.static_running_load(p, bogie)
        mean = p_static * math.cos(theta)
        phi = float(np.mean(result[f"{bogie}/roll"][inside]))
        transfer = k2 * ly4 * phi
        assert transfer > 0.02 * mean  # the tilt is felt: 3.4 % load transfer
        for tire in ("run_FL", "run_RL"):  # the high (outer, left) side unloads
            expected = (p_static - (mean - transfer)) / p_static
            assert m["running_tire_load_reduction_peak"][f"{bogie}/{tire}"] == pytest.approx(
                expected, rel=0.01)
        for tire in ("run_FR", "run_RR"):  # the low side carries more: a negative reduction
            assert m["running_tire_load_reduction_peak"][f"{bogie}/{tire}"] == pytest.approx(
                (p_static - (mean + transfer)) / p_static, abs=0.01 * transfer / p_static)
        assert m["overturning_coefficient_peak"][bogie] == pytest.approx(transfer / mean,
                                                                         rel=0.01)


def test_stabilizing_pair_overturning_matches_the_quasistatic_statics(tilted):
    sim, _, m, _ = tilted
    theta = math.atan(CANT)
    a_nc = SPEED**2 / RADIUS * math.cos(theta) - G * math.sin(theta)
    loads = qs.tire_loads(a_nc, float(sim.scenario.preload), sim.params, "b", cant=CANT,
                          nonlinear=True, curvature=1 / RADIUS)
    outer, inner = float(loads.stab_outer[0]), float(loads.stab_inner[0])
    expected = abs(inner - outer) / (inner + outer)  # 0.22: the inner one carries more
    for bogie in ("bogie_front", "bogie_rear"):
        # the planar statics (form "b") neglect the bogie's pitch and the body's spread
        assert m["stab_overturning_coefficient_peak"][bogie] == pytest.approx(expected,
                                                                              rel=0.05)


def test_side_tire_peaks_and_margins(tilted):
    sim, result, m, (s0, s1) = tilted
    inside = (result["car_body/station"] >= s0) & (result["car_body/station"] <= s1)
    rated = sim.params.tires.guide.rated_load
    for wheel, peak in m["guide_tire_force_peak"].items():
        assert peak == np.max(result[f"tire/{wheel}/normal_force"][inside])
        assert m["guide_tire_load_margin"][wheel] == pytest.approx(1 - peak / rated)
    assert set(m["stab_tire_load_margin"]) == set(m["stab_tire_force_peak"]) == {
        f"{b}/{s}" for b in ("bogie_front", "bogie_rear") for s in ("stab_L", "stab_R")}
