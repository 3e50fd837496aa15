"""Tests of monorail_sim.modes: the full model linearised beside the 15-DOF model."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from monorail_sim import scenario
from monorail_sim.full.cosim import CoSimulation
from monorail_sim.modes import (
    clusters,
    format_modes,
    linearize,
    mac,
    modes,
    static_stiffness,
    straight_variant,
)
from monorail_sim.reduced import DOF_NAMES, ReducedModel
from monorail_sim.vehicle.params import load_params

VALIDATION = "scenarios/thesis_sec2_4_validation.yaml"
P = load_params()
Q = {n: i for i, n in enumerate(DOF_NAMES)}
BODY_KINDS = ("car_body/lateral", "car_body/roll", "car_body/yaw", "car_body/vertical")


def _short_relaxation(p, length=0.02):
    """Parameters with every tire's relaxation length shortened to ``length`` [m]."""
    t = p.tires
    groups = {g: dataclasses.replace(getattr(t, g), relaxation_length=length)
              for g in ("running", "guide", "stabilizing")}
    return dataclasses.replace(p, tires=dataclasses.replace(t, **groups))


@pytest.fixture(scope="module")
def settled():
    sim = CoSimulation(straight_variant(scenario.load(VALIDATION)))
    return sim, linearize(sim, "transition")


@pytest.fixture(scope="module")
def shipped():
    return modes(VALIDATION)


@pytest.fixture(scope="module")
def instantaneous_slip():
    return modes(VALIDATION, params=_short_relaxation(P))


def test_transition_fd_composition_equals_the_differenced_step(settled):
    # the mechanical block from mjd_transitionFD of the plugin model (slip and drive
    # states held), their rows and columns from the step, against central differences of
    # the whole CoSimulation.step
    sim, lin = settled
    step = linearize(sim, "step")
    assert np.abs(lin.A - step.A).max() <= 1e-5 * np.abs(step.A).max()
    # and the state was restored: linearising again gives the same map
    again = linearize(sim, "transition")
    assert np.array_equal(again.A, lin.A)
    # a stable map: no mode grows (neutral ones sit on the unit circle)
    assert np.abs(np.linalg.eigvals(lin.A)).max() <= 1.0 + 1e-6


def test_reduced_stiffness_equals_the_full_models_static_stiffness(settled):
    # the 15-DOF model built about the loaded equilibrium with the preload terms has the
    # full model's quasi-static stiffness in every entry outside pitch (the traction
    # link, which the 15-DOF model leaves out, couples pitch to the longitudinal DOFs)
    sim, lin = settled
    K_full = static_stiffness(lin)
    red = ReducedModel.from_params(P, speed=10.0)
    scale = np.sqrt(np.abs(np.outer(np.diag(red.K), np.diag(red.K))))
    pitch = [Q[f"{b}/pitch"] for b in ("car_body", "bogie_front", "bogie_rear")]
    keep = np.ones((15, 15), bool)
    keep[pitch, :] = keep[:, pitch] = False
    assert (np.abs(K_full - red.K) / scale)[keep].max() < 1e-3
    # the hand-derived preload terms the thesis form lacks, bogie yaw and roll
    g, t, s = P.geometry, P.tires, P.suspension
    thesis = ReducedModel.from_params(P, speed=10.0, geometric=False)
    preload = 9750.0
    yaw, roll = Q["bogie_front/yaw"], Q["bogie_front/roll"]
    # the side tires' contacts slide along the faces as the bogie yaws: 2 P (Ly1 + r) a pair
    expected_yaw = 2 * preload * (g.Ly1 + t.guide.radius) * 2 + 2 * preload * (
        g.Ly1 + t.stabilizing.radius)
    # (finite differences resolve the full model's stiffness to ~1e-5 of its diagonal)
    tol = 1e-4 * K_full[yaw, yaw]
    assert K_full[yaw, yaw] - thesis.K[yaw, yaw] == pytest.approx(expected_yaw, abs=tol)
    # roll: the running loads' P-delta at the loaded COG height, the side preloads' couple,
    # the air springs' weight at their moving midpoint and their shear measured at the
    # top site in bogie axes (the thesis form's shear is site to site)
    N0 = (P.body.mass / 2 + P.bogie.mass) * 9.81 / 4
    sag = N0 / t.running.K2
    W, h = P.body.mass * 9.81 / 4, g.air_spring_height
    expected_roll = (-4 * N0 * (g.Lz6 - sag) + 6 * preload * g.Ly1
                     + 2 * W * (g.Lz2 / 2 + h / 4)
                     + 2 * s.K6 * (g.Lz2 * (g.Lz2 + h / 2) - (g.Lz2 - h / 2) ** 2))
    tol = 1e-4 * K_full[roll, roll]
    assert K_full[roll, roll] - thesis.K[roll, roll] == pytest.approx(expected_roll, abs=tol)


def _pairs_by_kind(result, kinds):
    out = []
    for p in result["pairs"]:
        r = result["reduced"][p["reduced"]]
        if r["dominant"] in kinds:
            out.append((r, result["full"][p["full"]], p))
    return out


def test_body_modes_match_within_10_percent_with_the_reduced_models_slip(instantaneous_slip):
    # the 15-DOF model's slip forces act at once (thesis eq. 2.35-2.37): beside the full
    # model with its relaxation lengths shortened to 2 cm every mode dominated by body
    # lateral, roll, yaw and vertical motion matches in shape and within 10 % in frequency
    pairs = _pairs_by_kind(instantaneous_slip, BODY_KINDS)
    assert {r["dominant"] for r, _, _ in pairs} == set(BODY_KINDS)
    assert len(pairs) >= 7
    for r, f, p in pairs:
        assert p["mac"] >= 0.9, (r, f, p)
        assert abs(p["frequency_error"]) <= 0.10, (r, f, p)
        assert abs(f["damping"] - r["damping"]) <= 0.05, (r, f, p)


def test_body_modes_with_the_shipped_relaxation_lengths(shipped, instantaneous_slip):
    # with the shipped 0.35-0.5 m relaxation lengths the lateral, roll and vertical modes
    # still match within 10 %, as do the real (overdamped) yaw modes; the tire lag moves
    # the heavily damped body-yaw mode (zeta 0.6) up by about 10 %, and only it
    for r, f, p in _pairs_by_kind(shipped, BODY_KINDS):
        assert p["mac"] >= 0.9, (r, f, p)
        if r["dominant"] != "car_body/yaw" or r["damping"] > 0.999:
            assert abs(p["frequency_error"]) <= 0.10, (r, f, p)
    lag = [p for r, _, p in _pairs_by_kind(shipped, ("car_body/yaw",)) if r["damping"] < 0.999]
    quick = [p for r, _, p in _pairs_by_kind(instantaneous_slip, ("car_body/yaw",))
             if r["damping"] < 0.999]
    assert len(lag) == len(quick) == 1
    assert lag[0]["frequency_error"] > 0.05
    assert abs(quick[0]["frequency_error"]) < 0.01


def test_modes_result_is_json_and_the_table_lists_every_pair(shipped):
    text = json.dumps(shipped)
    assert "shape" not in text
    table = format_modes(shipped)
    assert len(shipped["pairs"]) == len(shipped["reduced"])
    for p in shipped["pairs"]:
        assert f"{shipped['reduced'][p['reduced']]['frequency']:7.3f}" in table
        assert f"{shipped['full'][p['full']]['frequency']:7.3f}" in table
    # the full model's list holds body modes only: no slip relaxation at V / sigma
    for f in shipped["full"]:
        assert f["body_share"] >= 0.25 and f["mechanical_share"] >= 0.5
        for sigma in (0.5, 0.35):
            assert abs(f["frequency"] - 10.0 / sigma / (2 * np.pi)) > 1e-3 or f["damping"] < 1


def test_mac_hand_values():
    w = np.array([2.0, 1.0, 3.0])
    a = np.array([1.0, 2.0, 0.0])
    assert mac(a, a, w) == pytest.approx(1.0)
    assert mac(a, (2 - 3j) * a, w) == pytest.approx(1.0)  # blind to complex scaling
    assert mac(a, np.array([0.0, 0.0, 1.0]), w) == 0.0
    # weighted: a . W b = 2*1*1 + 1*2*1 = 4, |a|_W^2 = 6, |b|_W^2 = 3 -> 16 / 18
    assert mac(a, np.array([1.0, 1.0, 0.0]), w) == pytest.approx(16 / 18)
    # against a subspace that contains it: 1
    basis = np.column_stack([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    assert mac(a, basis, w) == pytest.approx(1.0)
    rows = [{"frequency": 2.0, "damping": 0.1}, {"frequency": 2.0005, "damping": 0.1},
            {"frequency": 3.0, "damping": 0.1}]
    assert clusters(rows) == [[0, 1], [2]]
