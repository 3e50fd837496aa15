"""Tests of monorail_sim.reduced: the 15-DOF linear model and the quarter car."""

from __future__ import annotations

import math
import time

import control
import numpy as np
import pytest
from scipy.linalg import expm
from scipy.signal import welch

from monorail_sim import scenario
from monorail_sim.quarter_car.model import QuarterCar, QuarterCarSimulation
from monorail_sim.quarter_car.params import load_quarter_car
from monorail_sim.quarter_car.road import iso8608_road, thesis_road
from monorail_sim.reduced import (
    DOF_NAMES,
    ReducedModel,
    ReducedSimulation,
    discretize,
    disturbance_names,
    run,
    track_at,
)
from monorail_sim.reduced.model import GRAVITY
from monorail_sim.quarter_car.model import CHANNELS
from monorail_sim.reduced.simulate import zoh_response
from monorail_sim.track.guideway import Guideway
from monorail_sim.vehicle.params import load_params

P = load_params()
W = {n: i for i, n in enumerate(disturbance_names())}
Q = {n: i for i, n in enumerate(DOF_NAMES)}
BODIES = ("car_body", "bogie_front", "bogie_rear")


@pytest.fixture(scope="module")
def model():
    return ReducedModel.from_params(P, speed=10.0)


@pytest.fixture(scope="module")
def elastic():
    return ReducedModel.from_params(P, speed=10.0, slip=False)


def _w(**named):
    w = np.zeros(len(W))
    for key, value in named.items():
        w[W[key.replace("__", "/")]] = value
    return w


def _steady_curve(kappa, cant, V):
    """Disturbances of a steady circle: every body on the same curvature and cant."""
    w = np.zeros(len(W))
    for b in BODIES:
        w[W[f"{b}/curvature"]] = kappa
        w[W[f"{b}/cant"]] = cant
        w[W[f"{b}/accel_y"]] = V * V * kappa * math.cos(cant) + GRAVITY * math.sin(cant)
        w[W[f"{b}/accel_z"]] = -V * V * kappa * math.sin(cant) - GRAVITY * (1 - math.cos(cant))
    return w


STRAIGHT = """
name: straight
speed: 10.0
track:
  segments:
    - {type: straight, length: 60}
duration: 3.0
"""


# ---- matrices ---------------------------------------------------------------------------

def test_mass_matrix_is_symmetric_positive_definite_with_the_parameter_file_values(model):
    M = model.M
    assert np.array_equal(M, M.T)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    # eq. 2.26, state order z y thz thy thx
    assert M[Q["car_body/vertical"], Q["car_body/vertical"]] == P.body.mass
    assert M[Q["car_body/yaw"], Q["car_body/yaw"]] == P.body.Izz
    assert M[Q["bogie_rear/roll"], Q["bogie_rear/roll"]] == P.bogie.Ixx
    assert np.count_nonzero(M - np.diag(np.diag(M))) == 0


def test_elastic_stiffness_and_damping_are_symmetric_and_stiffness_nonsingular(model):
    for A in (model.K_elastic, model.C_elastic):
        assert np.abs(A - A.T).max() <= 1e-12 * np.abs(A).max()
    # K x = 0 only for x = 0: positive definite, so nonsingular
    assert np.linalg.eigvalsh(model.K_elastic).min() > 0
    assert np.linalg.matrix_rank(model.K) == 15
    # the slip heading terms make the full K non-symmetric: they are there
    assert np.abs(model.K - model.K.T).max() > 1e3


def test_slip_damping_of_bogie_lateral_is_four_cornering_stiffnesses_over_speed():
    # only the 4 running tires of a bogie slip laterally: C = 4 Ky2 / V (eq. 2.35, 2.44)
    for V in (5.0, 20.0):
        m = ReducedModel.from_params(P, speed=V)
        i = Q["bogie_front/lateral"]
        assert m.C_slip[i, i] == pytest.approx(4 * P.tires.running.Ky2 / V, rel=1e-12)
        # heading term: a yawed bogie gets 4 Ky2 theta of lateral force (Q = -K q)
        assert m.K_slip[i, Q["bogie_front/yaw"]] == pytest.approx(-4 * P.tires.running.Ky2)


def test_undamped_frequencies_are_real_and_positive(elastic):
    lam = np.linalg.eigvals(np.linalg.solve(elastic.M, elastic.K))
    assert np.abs(lam.imag).max() == 0.0 or np.abs(lam.imag).max() < 1e-9 * np.abs(lam).max()
    assert lam.real.min() > 0
    freq, _, labels = elastic.natural_frequencies()
    assert np.all(np.diff(freq) >= 0) and len(labels) == 15


def test_body_bounce_matches_the_two_mass_closed_form(elastic):
    # body on 4 air springs, both bogies (in phase, Lx1 = Lx2) on 8 running tires:
    # m1 m2 w^4 - (k1 m2 + (k1 + k2) m1) w^2 + k1 k2 = 0, lower root
    m1, k1 = P.body.mass, 4 * P.suspension.K1
    m2, k2 = 2 * P.bogie.mass, 8 * P.tires.running.K2
    b = k1 * m2 + (k1 + k2) * m1
    w2 = (b - math.sqrt(b * b - 4 * m1 * m2 * k1 * k2)) / (2 * m1 * m2)
    expected = math.sqrt(w2) / (2 * math.pi)
    freq, shapes, labels = elastic.natural_frequencies()
    j = labels.index("car_body/vertical")
    assert freq[j] == pytest.approx(expected, rel=0.01)
    # the bogies are not light: sqrt(k_eff / m1), tires in series, is 11 % high (1.85 Hz)
    k_eff = k1 * k2 / (k1 + k2)
    assert math.sqrt(k_eff / m1) / (2 * math.pi) > 1.05 * freq[j]


def test_model_is_stable_at_speed(model):
    assert np.linalg.eigvals(model.matrices()[0]).real.max() < 0


def test_rejects_non_positive_speed():
    with pytest.raises(ValueError, match="speed"):
        ReducedModel.from_params(P, speed=0.0)


def test_frame_inertial_loads_are_the_dalembert_forces_of_each_body(model):
    # a body at height h above the roll axis (the centreline) in a frame that rolls by
    # cant: its absolute lateral position is y - h cant, its roll thx + cant, its yaw
    # thz + heading (d heading/dt = V kappa); so m yddot = ... + m h cant_ddot,
    # Ix thxddot = ... - Ix cant_ddot, Iz thzddot = ... - Iz V kappa_dot (eq. 2.39-2.42)
    from monorail_sim.reduced.elements import Builder, inertial_loads

    g = P.geometry
    L = inertial_loads(Builder(P, model.speed), model.M)
    for b, m, h, Ix, Iz in (("car_body", P.body.mass, g.body_cog_height, P.body.Ixx, P.body.Izz),
                            ("bogie_rear", P.bogie.mass, g.bogie_cog_height, P.bogie.Ixx,
                             P.bogie.Izz)):
        assert L[Q[f"{b}/lateral"], W[f"{b}/accel_y"]] == -m
        assert L[Q[f"{b}/vertical"], W[f"{b}/accel_z"]] == -m
        assert L[Q[f"{b}/lateral"], W[f"{b}/cant_accel"]] == pytest.approx(m * h)
        assert L[Q[f"{b}/roll"], W[f"{b}/cant_accel"]] == -Ix
        assert L[Q[f"{b}/yaw"], W[f"{b}/curvature_rate"]] == pytest.approx(-Iz * model.speed)
        # the model's L carries them: the unbalanced acceleration loads only the COG
        col = model.L[:, W[f"{b}/accel_y"]]
        assert col[Q[f"{b}/lateral"]] == -m and np.count_nonzero(col) == 1
    assert np.count_nonzero(L) == 15  # 5 loads per body, nothing else


# ---- static hand checks -----------------------------------------------------------------

def test_uniform_running_roughness_lifts_the_whole_vehicle(model):
    # every running surface raised by r (positive = toward the tire = up): rigid lift
    r = 2e-3
    w = np.zeros(len(W))
    for b in BODIES[1:]:
        for t in ("run_FL", "run_FR", "run_RL", "run_RR"):
            w[W[f"{b}/{t}/roughness"]] = r
    q = model.static_response(w)
    expected = np.zeros(15)
    for b in BODIES:
        expected[Q[f"{b}/vertical"]] = r
    assert np.allclose(q, expected, atol=1e-12)


def test_beam_shifted_left_by_side_roughness_moves_the_vehicle_left(model):
    # beam shifted +d: left faces move outward (+d), right faces inward (-d)
    d = 1e-3
    w = np.zeros(len(W))
    for b in BODIES[1:]:
        for t in ("guide_FL", "guide_RL", "stab_L"):
            w[W[f"{b}/{t}/roughness"]] = d
        for t in ("guide_FR", "guide_RR", "stab_R"):
            w[W[f"{b}/{t}/roughness"]] = -d
    q = model.static_response(w)
    expected = np.zeros(15)
    for b in BODIES:
        expected[Q[f"{b}/lateral"]] = d
    assert np.allclose(q, expected, atol=1e-12)


def test_damper_tension_pulls_the_body_down_at_its_corner(model):
    f = np.zeros(6)
    f[0] = 1000.0  # front vertical right, tension
    q = model.static_response(np.zeros(len(W)), f)
    assert q[Q["car_body/vertical"]] < 0
    assert q[Q["car_body/roll"]] > 0  # right side down, left up: positive roll
    assert q[Q["car_body/pitch"]] > 0  # front down: nose-down pitch is positive
    stroke = model.J_damper @ q
    assert stroke[0] < 0  # tension contracts the damper
    # lateral damper in tension pulls the body right (-y) relative to the bogie
    f = np.zeros(6)
    f[1] = 1000.0
    q = model.static_response(np.zeros(len(W)), f)
    assert (model.J_damper @ q)[1] < 0
    assert q[Q["car_body/lateral"]] - q[Q["bogie_front/lateral"]] < 0


def _planar_hand_calc(kappa, cant, V):
    """Steady lateral offset of the car body on a circle, planar half-vehicle statics.

    One bogie and half the car body in the cross-section, unknowns (y1, roll1, y2, roll2),
    each element R = a . x + c with the levers written out: lateral spring K5 (body end
    Lz1 below the body COG, bogie end Lz2 above the bogie COG), two air springs' shear K6
    (ends air_spring_height / 2 inside the suspension plane) and vertical K1 (+-Ly2), four
    running tires K2 (+-Ly4), four guide tires K3 (Lz3 below the bogie COG, their face
    shifted kappa Lx4^2 / 2 by the chord), two stabilizing tires K4. The body end of every
    suspension element is shifted -e = -kappa Lx1^2 / 2 laterally (the bogie's track frame
    lies e to the side of the body's). Loads: -m a_y at each COG.
    """
    g, s, t = P.geometry, P.suspension, P.tires
    a_y = V * V * kappa * math.cos(cant) + GRAVITY * math.sin(cant)
    e = kappa * g.Lx1**2 / 2
    h = g.air_spring_height / 2
    zg, zs = -g.Lz3, -(g.Lz3 + g.Lz4)
    chord = kappa * g.Lx4**2 / 2
    els = [  # (k, a over (y1, r1, y2, r2), c)
        (s.K5, [1, g.Lz1, -1, g.Lz2], -e),
        (2 * s.K6, [1, g.Lz1 - h, -1, g.Lz2 - h], -e),
        (s.K1, [0, g.Ly2, 0, -g.Ly2], 0.0), (s.K1, [0, -g.Ly2, 0, g.Ly2], 0.0),
        (2 * t.running.K2, [0, 0, 0, g.Ly4], 0.0), (2 * t.running.K2, [0, 0, 0, -g.Ly4], 0.0),
        (4 * t.guide.K3, [0, 0, 1, -zg], -chord),
        (2 * t.stabilizing.K4, [0, 0, 1, -zs], 0.0),
    ]
    K = sum(k * np.outer(a, a) for k, a, _ in els)
    F = -sum(k * np.asarray(a, float) * c for k, a, c in els)
    F += [-P.body.mass / 2 * a_y, 0, -P.bogie.mass * a_y, 0]
    return np.linalg.solve(K, F)


@pytest.mark.parametrize("radius,hand,cant,V", [(200.0, "right", 0.02, 15.0),
                                                (100.0, "left", 0.06, 8.0)])
def test_steady_curve_lateral_offset_matches_planar_statics(elastic, radius, hand, cant, V):
    kappa = 1 / radius if hand == "left" else -1 / radius
    phi = math.atan(cant) * (1 if hand == "right" else -1)  # cant raises the outer side
    m = ReducedModel.from_params(P, speed=V, slip=False)
    q = m.static_response(_steady_curve(kappa, phi, V))
    y1, r1, y2, r2 = _planar_hand_calc(kappa, phi, V)
    assert q[Q["car_body/lateral"]] == pytest.approx(y1, rel=1e-9)
    assert q[Q["car_body/roll"]] == pytest.approx(r1, rel=1e-9)
    for b in BODIES[1:]:
        assert q[Q[f"{b}/lateral"]] == pytest.approx(y2, rel=1e-9)
        assert q[Q[f"{b}/roll"]] == pytest.approx(r2, rel=1e-9)
    # the unbalanced acceleration is what loads the guide and stabilizing tires: their
    # total lateral force balances the vehicle's inertial load
    a_y = V * V * kappa * math.cos(phi) + GRAVITY * math.sin(phi)
    g = P.geometry
    guide = 4 * P.tires.guide.K3 * (y2 - (-g.Lz3) * r2 - kappa * g.Lx4**2 / 2)
    stab = 2 * P.tires.stabilizing.K4 * (y2 - (-(g.Lz3 + g.Lz4)) * r2)
    assert guide + stab == pytest.approx(-(P.body.mass / 2 + P.bogie.mass) * a_y, rel=1e-9)


def test_curving_with_slip_settles_to_the_static_response_of_the_last_circle():
    sc = scenario.load("scenarios/thesis_sec2_4_validation.yaml")
    g = Guideway.from_scenario(sc)
    m = ReducedModel.from_params(P, speed=sc.speed)
    sim = ReducedSimulation(m, g, sc.physics_step, sc.end_time)
    res = sim.run()
    q_end = np.array([res[d][-1] for d in DOF_NAMES])
    q_static = m.static_response(sim.w[-1])
    assert np.allclose(q_end, q_static, atol=1e-6)
    # the car body is a chord of the R 150 m right-hand circle: its centre lies inside
    # (-y) by about Lx1^2 / (2 R) = 77 mm, plus the suspension's own deflection
    assert q_end[Q["car_body/lateral"]] == pytest.approx(-P.geometry.Lx1**2 / 300, rel=0.15)


# ---- state space and discretisation -----------------------------------------------------

def test_exports_a_control_statespace_with_named_inputs_and_outputs(model):
    sys = model.state_space()
    assert isinstance(sys, control.StateSpace)
    assert (sys.nstates, sys.ninputs, sys.noutputs) == (30, 6 + len(W), 27)
    assert sys.input_labels[0] == "damper/mr_front_vertical_R/force"
    assert sys.output_labels[15] == "damper/mr_front_vertical_R/stroke"
    assert np.all(control.poles(sys).real < 0)
    # the DC gain from body accel_y is the static response
    j = 6 + W["car_body/accel_y"]
    dc = control.dcgain(sys[:15, j])
    w = np.zeros(len(W))
    w[W["car_body/accel_y"]] = 1.0
    assert np.allclose(np.ravel(dc), model.static_response(w), rtol=1e-8, atol=1e-14)


def test_zoh_matches_the_continuous_step_response(model):
    A, B, C, D = model.matrices()
    dt, n = 0.001, 500
    u = np.zeros(B.shape[1])
    u[0] = 2000.0  # front vertical right damper force
    u[6 + W["car_body/accel_y"]] = 0.5
    u[6 + W["bogie_rear/run_FL/roughness"]] = 1e-3
    Ad, Bd = discretize(A, B, dt)
    x = np.zeros(A.shape[0])
    xs = []
    for _ in range(n):
        x = Ad @ x + Bd @ u
        xs.append(x)
    xs = np.array(xs)
    # exact: x(t) = A^-1 (e^{At} - I) B u
    Bu = B @ u
    for k in (0, 9, 99, n - 1):
        t = (k + 1) * dt
        exact = np.linalg.solve(A, (expm(A * t) - np.eye(A.shape[0])) @ Bu)
        assert np.abs(xs[k] - exact).max() <= 1e-9 * np.abs(exact).max()
    # the vectorised (modal) recursion gives the same states
    fast = zoh_response(Ad, Bd, np.zeros(A.shape[0]), np.tile(u, (n, 1)))
    assert np.abs(fast - xs).max() <= 1e-9 * np.abs(xs).max()


def test_step_interface_matches_the_vectorised_run_with_forces():
    sc = scenario.loads(STRAIGHT)
    m = ReducedModel.from_params(P, speed=sc.speed)
    sim = ReducedSimulation(m, Guideway.from_scenario(sc), 0.001, 0.5)
    F = np.zeros((sim.n_steps + 1, 6))
    F[100:300, 1] = 500.0
    F[200:, 3] = -800.0
    res = sim.run(F)
    sim.reset()
    ys = [sim.y.copy()]
    for k in range(sim.n_steps):
        ys.append(sim.step(F[k]))
    ys = np.array(ys)
    assert np.allclose(ys[:, 15:21], np.column_stack(
        [res[f"damper/{d}/stroke"] for d in m.damper_names]), atol=1e-12)
    stepped = sim.result()
    for name in res.names:
        assert np.allclose(stepped[name], res[name], atol=1e-12), name
    assert np.allclose(sim.strokes, ys[-1, 15:21]) and np.allclose(sim.stroke_rates, ys[-1, 21:])
    assert np.abs(ys[:, :15]).max() > 1e-5  # the forces did move the vehicle
    with pytest.raises(ValueError, match="ends"):
        sim.step(np.zeros(6))
    sim.reset()
    with pytest.raises(ValueError, match="damper_forces"):
        sim.step(np.zeros(5))


def test_zero_inputs_on_a_straight_give_exactly_zero():
    # at rest in the static equilibrium: no motion, no damper force; the accelerometers'
    # vertical axes read the specific force of gravity alone
    res = run(scenario.loads(STRAIGHT))
    for name in res.names:
        if name.endswith("station") or name == "speed":
            continue
        expected = GRAVITY if name.endswith(("/z", "/track_z")) else 0.0
        assert np.all(res[name] == expected), name


# ---- disturbances ------------------------------------------------------------------------

def test_track_is_held_at_its_end_values_beyond_the_route():
    sc = scenario.load("scenarios/thesis_sec2_4_validation.yaml")
    al = Guideway.from_scenario(sc).alignment
    tr = track_at(al, [-5.0, 0.0, al.length, al.length + 5.0])
    assert tr["curvature"][3] == pytest.approx(-1 / 150)
    assert tr["cant"][3] == pytest.approx(math.atan(0.068))
    assert tr["cant_rate"][0] == 0.0 and tr["cant_rate"][3] == 0.0


def test_cant_acceleration_impulses_carry_the_change_of_cant_rate():
    sc = scenario.load("scenarios/thesis_sec2_4_validation.yaml")
    m = ReducedModel.from_params(P, speed=sc.speed)
    sim = ReducedSimulation(m, Guideway.from_scenario(sc), sc.physics_step, 8.0)
    w, dt = sim.w, sim.dt
    for b in BODIES:
        rate = w[:, W[f"{b}/cant_rate"]]
        area = np.cumsum(w[:, W[f"{b}/cant_accel"]]) * dt
        assert np.allclose(rate[1:] - rate[0], area[:-1], atol=1e-12)
    # the first transition (20 m from 0 to 2.92 % cant) seen by the car body
    rate = w[:, W["car_body/cant_rate"]]
    assert rate.max() == pytest.approx(sc.speed * math.atan(0.0292) / 20, rel=1e-9)


def test_roughness_inputs_are_sampled_at_each_tires_station():
    text = STRAIGHT + "roughness:\n  running: {psd: iso8608, class: B}\nseed: 3\n"
    sc = scenario.loads(text)
    g = Guideway.from_scenario(sc)
    m = ReducedModel.from_params(P, speed=sc.speed)
    sim = ReducedSimulation(m, g, 0.001, 0.2)
    s = sc.speed * sim.times + P.geometry.Lx1 + P.geometry.Lx3
    z = sim.w[:, W["bogie_front/run_FL/roughness"]]
    assert np.allclose(z, g.roughness.evaluate("run_L", s), atol=2e-6 * np.abs(z).max())
    zr = sim.w[:, W["bogie_front/run_FR/roughness_rate"]]
    assert np.allclose(zr, sc.speed * g.roughness.slope("run_R", s), rtol=1e-3,
                       atol=1e-3 * np.abs(zr).max())
    assert not sim.w[:, W["bogie_rear/guide_FL/roughness"]].any()  # guide surfaces smooth


# ---- the validation route ------------------------------------------------------------------

def test_validation_route_runs_far_faster_than_real_time():
    sc = scenario.load("scenarios/thesis_sec2_4_validation.yaml")
    g = Guideway.from_scenario(sc)
    run(sc)  # warm up (compiled recursion)
    t0 = time.perf_counter()
    m = ReducedModel.from_params(P, speed=sc.speed)
    res = ReducedSimulation(m, g, sc.physics_step, sc.end_time).run()
    elapsed = time.perf_counter() - t0
    assert res.status == "complete" and res.meta["model"] == "reduced"
    assert res.time[-1] == pytest.approx(sc.end_time)
    for d in DOF_NAMES:
        assert np.all(np.isfinite(res[d])), d
    # >= 1000x on an idle core; 100x leaves room for a loaded CI machine
    assert res.time[-1] / elapsed > 100.0


# ---- quarter car -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def qc_params():
    return load_quarter_car()


def test_quarter_car_parameters_are_table_5_1(qc_params):
    assert (qc_params.sprung_mass, qc_params.unsprung_mass) == (248.0, 70.1)
    assert qc_params.suspension_stiffness == 18144.0 and qc_params.tire_stiffness == 203860.0
    assert qc_params.suspension_damping == 250.0
    assert qc_params.initial["qlf"]["tire_stiffness"] == 234439.0
    assert all(s.startswith(("thesis", "estimate:")) for s in qc_params.sources.values())


def test_quarter_car_dc_gain_and_statespace(qc_params):
    sys = QuarterCar(qc_params).state_space()
    assert (sys.nstates, sys.ninputs, sys.noutputs) == (4, 3, len(CHANNELS))
    dc = control.dcgain(sys)
    out = [c for c, _ in CHANNELS]
    # a raised road raises both masses by as much; tension shortens the suspension
    assert dc[out.index("sprung/displacement"), 1] == pytest.approx(1.0)
    assert dc[out.index("unsprung/displacement"), 1] == pytest.approx(1.0)
    assert dc[out.index("suspension/travel"), 0] == pytest.approx(
        -1 / qc_params.suspension_stiffness)


def test_quarter_car_acceleration_psd_peaks_at_the_body_mode(qc_params):
    dt = qc_params.sample_time
    road = iso8608_road(10.0, 200.0, dt, qc_params.road["iso_level"],
                        (qc_params.road["band_low"], qc_params.road["band_high"]), seed=2)
    res = QuarterCarSimulation(QuarterCar(qc_params), road).run()
    f, psd = welch(res["sprung/acceleration"], fs=1 / dt, nperseg=int(20.0 / dt))
    peak = f[np.argmax(psd)]
    assert peak == pytest.approx(qc_params.body_frequency, rel=0.15)


def test_quarter_car_steep_ramp_settles_to_the_ramp_height(qc_params):
    road = thesis_road(qc_params)
    res = QuarterCarSimulation(QuarterCar(qc_params), road).run()
    t0, t1 = road.stages["ramp"]
    h = qc_params.road["ramp_height"]
    end = np.searchsorted(res.time, t1) - 1
    assert res["road/profile"][end] == pytest.approx(h)
    tail = (res.time > t1 - 1.0) & (res.time <= t1)
    assert res["sprung/displacement"][tail] == pytest.approx(h, rel=0.03)
    assert res["unsprung/displacement"][tail] == pytest.approx(h, rel=0.01)
    # the ramp did excite it: it overshoots on the way
    ramp = (res.time > t0) & (res.time < t1)
    assert res["sprung/displacement"][ramp].max() > 1.2 * h


def test_quarter_car_step_matches_run(qc_params):
    road = iso8608_road(10.0, 2.0, 0.001, qc_params.road["iso_level"], seed=4)
    sim = QuarterCarSimulation(QuarterCar(qc_params), road)
    f = 50.0 * np.sin(np.arange(road.time.size) * 0.01)
    f[-1] = f[-2]  # stepping ends with the last force still held
    res = sim.run(f)
    sim.reset()
    states = [sim.x]
    for k in range(sim.n_steps):
        sim.step(f[k])
        states.append(sim.x)
    stepped = sim.result()
    # run() recurs mode by mode (Ad = V diag(lambda) V^-1), step() multiplies by Ad: both
    # are exact, and they part by round-off that the modal basis amplifies by cond(V) and
    # that the slowest mode carries for about 1 / (1 - |lambda|max) steps. Output i then
    # differs by at most eps cond(V) memory (sum_j |C_ij| max|x_j| + sum_j |D_ij| max|u_j|).
    lam, vec = np.linalg.eig(sim.Ad)
    amplification = np.linalg.cond(vec) / (1.0 - np.abs(lam).max())
    x_max = np.abs(np.array(states)).max(0)
    u_max = np.array([np.abs(f).max(), np.abs(road.height).max(), np.abs(road.rate).max()])
    scale = np.abs(sim.C) @ x_max + np.abs(sim.D) @ u_max
    for i, (name, _) in enumerate(CHANNELS):
        bound = np.finfo(float).eps * amplification * scale[i]
        assert np.abs(stepped[name] - res[name]).max() <= bound, name
    assert sim.travel == pytest.approx(res["suspension/travel"][-1])
