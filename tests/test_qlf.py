"""QLF adaptive control (thesis Sec. 4.1): the control law, adaptation, quarter car, vehicle."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

from conftest import whole_r200
from monorail_sim.control import Design
from controllers.basic import Constant, Passive
from controllers.qlf import QLF, QLFParams, _qlf_step, local_models
from monorail_sim.dampers import load_params, nominal_parameters
from monorail_sim.quarter_car.loop import run_quarter_car
from monorail_sim.quarter_car.params import load_quarter_car
from monorail_sim.quarter_car.road import iso8608_road
from monorail_sim.vehicle import names

SCENARIO = "scenarios/thesis_sec6_1_r200_passive.yaml"
#: estimates the thesis shows converging (Fig. 5.10: mass, damper parameters) that the
#: road identifies; theta13 = sigma_1 a0 carries sigma_1 |S_dot| ~ 0.1 N of the damper's
#: ~200 N and is not identifiable from the accelerations (checked only to stay bounded)
CONVERGING = ("mass", "theta11", "theta12", "theta21", "theta22")


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


@pytest.fixture(scope="module")
def road():
    q = load_quarter_car()
    return iso8608_road(10.0, 20.0, q.sample_time, 64e-6, seed=1)  # ISO 8608 class B, 10 m/s


@pytest.fixture(scope="module")
def rig():
    """Design: Table 5.1 and Table 2.1; plant: 10 % more sprung mass, damper x 0.85."""
    q = load_quarter_car()
    design_damper = load_params().with_scale(1.0)
    plant = dataclasses.replace(q, sprung_mass=1.1 * q.sprung_mass)
    return dict(design_params=q, plant_params=plant, design_damper=design_damper,
                plant_damper=design_damper.with_scale(0.85))


def truth(rig) -> dict[str, float]:
    th1, th2 = nominal_parameters(rig["plant_damper"])
    p = rig["plant_params"]
    return dict(mass=p.sprung_mass, stiffness=p.suspension_stiffness,
                damping=p.suspension_damping, theta11=th1[0], theta12=th1[1], theta13=th1[2],
                theta21=th2[0], theta22=th2[1])


def designed(rig) -> dict[str, float]:
    th1, th2 = nominal_parameters(rig["design_damper"])
    p = rig["design_params"]
    return dict(mass=p.sprung_mass, stiffness=p.suspension_stiffness,
                damping=p.suspension_damping, theta11=th1[0], theta12=th1[1], theta13=th1[2],
                theta21=th2[0], theta22=th2[1])


@pytest.fixture(scope="module")
def adapted(road, rig):
    return run_quarter_car(QLF(QLFParams()), road, **rig)


# ---- the control law -----------------------------------------------------------------
def test_voltage_is_eq_4_10():
    # one sample by hand: thesis eq. 4.10 with H = -1 (the tension pulls the body down)
    m, k, c = 250.0, 18000.0, 250.0
    t11, t12, t13, t21, t22 = 10000.0, 320000.0, 4494.0, 1156.51, 315.0
    alpha, K, T, a0 = 1.0, 1000.0, 0.004, 1400.0
    x, xd, S, Sd = 0.01, 0.02, 0.001, 0.01
    zeta = np.array([[1e-5], [2e-5], [3e-5]])
    z = (1.0 - math.exp(-a0 * Sd * T)) / a0  # eq. 4.32 over the sample from z = 0
    r = xd + alpha * x                                          # eq. 4.2
    H = -1.0
    chi = t11 * z - t13 * abs(Sd) * z + t21 * Sd                # eq. 4.7
    psi_phi = m * alpha * xd - k * S - c * Sd                   # eq. 4.3-4.5
    v = -(K * r + H * chi + psi_phi + H * (t11 * zeta[0, 0] - t13 * abs(Sd) * zeta[2, 0])) \
        / (H * (t12 * z + t22 * Sd + t12 * zeta[1, 0]))         # eq. 4.10
    est = np.array([[m, k, c, t11, t12, t13, t21, t22]])
    out = {name: np.zeros(1) for name in ("z", "voltage", "r", "clipped")}
    Fy = np.zeros((7, 1))
    Fy[0, 0], Fy[1, 0] = S, Sd
    _qlf_step(np.array([x]), np.array([xd]), np.zeros(1), np.array([S]), np.array([Sd]), Fy,
              alpha, T, a0, 2.0, 1.0, False, False, 1.0, 1.0, np.array([K]), np.zeros((1, 8)),
              est.copy(), 0.1 * est, 10 * est, est, np.zeros((1, 6, 6)), out["z"], zeta,
              np.zeros((5, 1)), out["voltage"], out["r"], out["clipped"])
    assert out["z"][0] == pytest.approx(z, rel=1e-12)
    assert 0.0 < v < 2.0
    assert out["voltage"][0] == pytest.approx(v, rel=1e-12)
    assert out["r"][0] == pytest.approx(r) and out["clipped"][0] == 0.0


def test_auxiliary_filters_follow_eq_4_40():
    # zeta_dot = lambda H r - a0 |S_dot| zeta etc., exact over a sample with S_dot held
    a0, T, Sd, r, v = 1400.0, 0.004, -0.02, 0.05, 0.0
    est = np.array([[250.0, 18000.0, 250.0, 1e4, 3.2e5, 4494.0, 1156.51, 315.0]])
    zeta = np.array([[1e-4], [-2e-4], [5e-5]])
    z0 = zeta.copy()
    K = np.array([0.0])  # target 0: with S_dot < 0 the eq. 4.10 voltage is negative -> v = 0
    _qlf_step(np.array([0.0]), np.array([r]), np.zeros(1), np.zeros(1), np.array([Sd]),
              np.zeros((7, 1)), 0.0, T, a0, 2.0, 1.0, False, False, 1.0, 1.0, K,
              np.zeros((1, 8)), est.copy(), 0.1 * est, 10 * est, est.copy(), np.zeros((1, 6, 6)),
              np.zeros(1), zeta, np.zeros((5, 1)), np.zeros(1), np.zeros(1), np.zeros(1))
    k = a0 * abs(Sd)
    decay, hold = math.exp(-k * T), (1.0 - math.exp(-k * T)) / k
    Hr = -r
    assert zeta[0, 0] == pytest.approx(z0[0, 0] * decay + Hr * hold, rel=1e-12)
    assert zeta[1, 0] == pytest.approx(z0[1, 0] * decay + v * Hr * hold, rel=1e-12)
    assert zeta[2, 0] == pytest.approx(z0[2, 0] * decay - abs(Sd) * Hr * hold, rel=1e-12)


# ---- adaptation on the quarter car ---------------------------------------------------
def test_estimates_converge_with_10_pct_mass_and_15_pct_damper_error(adapted, rig):
    true, start = truth(rig), designed(rig)
    for name in CONVERGING:
        x = adapted[f"controller/quarter_car/{name}"]
        e0 = abs(start[name] - true[name]) / true[name]   # 9.1 % (mass), 17.6 % (theta)
        e20 = abs(x[-1] - true[name]) / true[name]
        assert e0 > 0.09
        assert e20 <= 0.5 * e0, f"{name}: error {e0:.3f} at 0 s, {e20:.3f} at 20 s"
    # k and c are the anchors of the scale (not identifiable without a force sensor)
    for name in ("stiffness", "damping"):
        np.testing.assert_array_equal(adapted[f"controller/quarter_car/{name}"], start[name])
    t13 = adapted["controller/quarter_car/theta13"]
    assert np.all((t13 >= 0.5 * start["theta13"]) & (t13 <= 2.0 * start["theta13"]))


def test_without_a_force_sensor_only_ratios_to_the_anchor_converge(road):
    # Table 5.1's Initial QLF column has k 15 % high: the identifier then finds every other
    # parameter 15 % high as well (m x_dd + k S + c S_dot + f = 0 is homogeneous), i.e.
    # the ratios m / k and theta / k converge to the plant's
    q = load_quarter_car()
    d = load_params().with_scale(1.0)
    r = run_quarter_car(QLF(QLFParams(initial="thesis_table_5_1")), road, design_params=q,
                        design_damper=d, plant_damper=d.with_scale(0.85))
    k = r["controller/quarter_car/stiffness"][-1]
    assert k == pytest.approx(1.15 * q.suspension_stiffness, rel=1e-3)
    th1, th2 = nominal_parameters(d.with_scale(0.85))
    for name, true in (("mass", q.sprung_mass), ("theta12", th1[1]), ("theta21", th2[0])):
        ratio = r[f"controller/quarter_car/{name}"][-1] / k
        assert ratio == pytest.approx(true / q.suspension_stiffness, rel=0.03)


def test_voltages_bounded_and_clips_counted(adapted):
    v = adapted["damper/quarter_car/voltage_command"]
    assert v.min() >= 0.0 and v.max() <= 2.0
    clipped = adapted["controller/quarter_car/clipped"]
    new = np.diff(clipped, prepend=0.0) > 0
    assert np.all((v[new] == 0.0) | (v[new] == 2.0))
    assert 0 < clipped[-1] < v.size
    assert np.mean((v > 0.0) & (v < 2.0)) > 0.05  # eq. 4.10 is applied as it stands too


def test_rms_acceleration_below_the_thesis_passive(road):
    # Table 5.2: QLF 0.735 < passive 1.151 m/s^2, the thesis's passive being the damper held
    # at 1.5 V (Sec. 5). Against the damper left at 0 V the QLF is about 1.5 % worse here:
    # it regulates displacement (thesis Sec. 4.1) and the rig's 0 V damper is already at
    # zeta ~ 0.3
    qlf = rms(run_quarter_car(QLF(QLFParams()), road)["sprung/acceleration"])
    held = rms(run_quarter_car(Constant(Constant.Params(1.5)), road)["sprung/acceleration"])
    off = rms(run_quarter_car(Passive(Passive.Params()), road)["sprung/acceleration"])
    assert qlf < 0.6 * held
    assert qlf < 1.05 * off


@pytest.mark.parametrize("params, match", [
    ({"alpha": 0.0}, "alpha"), ({"kappa": -1.0}, "kappa"), ({"bounds": (1.2, 2.0)}, "bounds"),
    ({"identifier": "yes"}, "identifier"), ({"initial": "table"}, "initial"),
    ({"forgetting_time": float("nan")}, "forgetting_time"), ({"gain": 1.0}, "unknown"),
])
def test_parameters_are_validated(params, match):
    with pytest.raises(ValueError, match=match):
        QLF.from_config(params)


# ---- the vehicle ---------------------------------------------------------------------
def test_vehicle_local_models_are_apparent_mass_and_point_stiffness():
    from monorail_sim.reduced import ReducedModel
    from monorail_sim.vehicle.params import load_params as vehicle_params

    p = vehicle_params()
    model = ReducedModel.from_params(p, speed=15.0)
    loc = local_models(Design(0.001, names.MR_DAMPERS, 2.0, reduced_model=lambda: model))
    b, g, d = p.body, p.geometry, p.mr_dampers
    # a vertical damper top at (Lx1, -a): 1 / m_app = 1/m + Lx1^2 / Iyy + a^2 / Ixx
    m_vert = 1.0 / (1.0 / b.mass + g.Lx1 ** 2 / b.Iyy + d.a ** 2 / b.Ixx)
    # the lateral one at (Lx1, 0, -Lz1) along y: 1/m + Lx1^2 / Izz + Lz1^2 / Ixx
    m_lat = 1.0 / (1.0 / b.mass + g.Lx1 ** 2 / b.Izz + g.Lz1 ** 2 / b.Ixx)
    np.testing.assert_allclose(loc[[0, 2], 0], m_vert, rtol=1e-9)
    np.testing.assert_allclose(loc[1, 0], m_lat, rtol=1e-9)
    assert np.all(loc > 0.0)


def run_vehicle(duration):
    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.scenario import load, override

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = override(load(SCENARIO), {"controller.name": "qlf"})
    sim = CoSimulation(sc)
    return sim, sim.run(duration=duration)


def check_vehicle(sim, r):
    assert r.status == "complete"
    lo, hi = sim.controller.lo, sim.controller.hi
    for i, d in enumerate(names.MR_DAMPERS):
        v = r[f"damper/{d}/voltage_command"]
        assert v.min() >= 0.0 and v.max() <= sim.damper_params.v_max
        assert v.max() > 0.0
        assert np.all(np.isfinite(r[f"damper/{d}/force"]))
        for j, name in enumerate(("mass", "stiffness", "damping", "theta11", "theta12",
                                  "theta13", "theta21", "theta22")):
            x = r[f"controller/{d}/{name}"]
            assert np.all((x >= lo[i, j]) & (x <= hi[i, j]))
    assert r.units["controller/mr_front_lateral/theta12"] == "N/(m V)"


def test_r200_route_first_seconds():
    sim, r = run_vehicle(5.0)
    check_vehicle(sim, r)


@pytest.fixture(scope="module")
def r200_qlf():
    return whole_r200("qlf")


def test_lowers_the_body_vertical_displacement_against_passive(r200_qlf, r200_passive):
    """QLF regulates the car body's displacement: vertically it does, laterally hardly.

    Its design drives the tracking error of the body's displacement to zero (thesis Sec.
    4.1, eq. 4.1-4.2: e = x_s - x_sd, x_sd = 0; "the adaptive controller is designed to
    minimize displacement"), here per damper at the body end (``controllers/qlf.py``). The
    whole Sec. 6.1 R 200 m route (15 m/s, 5 % cant, ISO 8608 roughness, seed 1), default
    parameters, against the dampers at 0 V:

    - the body's vertical displacement relative to the track (``car_body/vertical``):
      7.208 mm peak to peak against 7.547 mm (-4.5 %), standard deviation 1.2145 mm
      against 1.2554 mm (-3.3 %);
    - its lateral displacement and roll are left as they were: ``body_lateral_ptp`` 60.29
      against 60.43 mm (-0.24 %), ``body_roll_ptp`` 53.18 against 53.26 mrad (-0.16 %),
      asserted as measured (within 1 %): the lateral loops' design goal is not reached;
    - the price, as the thesis's Table 4.2 reports for its adaptive control:
      ``comfort_vertical_wk`` 0.04004 against 0.03710 m/s^2 (+7.9 %), not asserted.
    """
    (summary, body), (passive_summary, passive_body) = r200_qlf, r200_passive
    z, z0 = body["car_body/vertical"], passive_body["car_body/vertical"]
    assert np.ptp(z) < 0.97 * np.ptp(z0), (np.ptp(z), np.ptp(z0))
    assert np.std(z) < 0.98 * np.std(z0), (np.std(z), np.std(z0))
    ours, passive = summary["metrics"], passive_summary["metrics"]
    for key in ("body_lateral_ptp", "body_roll_ptp"):
        assert ours[key] == pytest.approx(passive[key], rel=0.01), key


@pytest.mark.slow
def test_r200_route_whole():
    sim, r = run_vehicle(None)
    check_vehicle(sim, r)


def test_public_docstrings_have_short_summaries():
    import inspect

    import controllers.qlf as module

    checked = 0
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        members = [obj] + ([m for a, m in vars(obj).items() if not a.startswith("_")
                            and callable(m)] if inspect.isclass(obj) else [])
        for member in members:
            doc = inspect.getdoc(member)
            assert doc, f"{name}: no docstring"
            assert len(doc.splitlines()[0]) < 64, f"{name}: summary too long"
            checked += 1
    assert checked >= 5
