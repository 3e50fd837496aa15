"""Skyhook control and the body-motion estimator: quarter car and full vehicle."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from conftest import whole_r200
from monorail_sim.control import Design
from controllers.basic import Passive
from controllers.skyhook import (
    FilterBank,
    Skyhook,
    SkyhookParams,
    damper_geometry,
    motion_filter,
)
from monorail_sim.quarter_car.loop import run_quarter_car
from monorail_sim.quarter_car.params import load_quarter_car
from monorail_sim.quarter_car.road import iso8608_road
from monorail_sim.vehicle import names

SCENARIO = "scenarios/thesis_sec6_1_r200_passive.yaml"


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


@pytest.fixture(scope="module")
def road():
    q = load_quarter_car()
    return iso8608_road(10.0, 20.0, q.sample_time, 64e-6, seed=1)  # ISO 8608 class B, 10 m/s


@pytest.fixture(scope="module")
def runs(road):
    out = {"passive": run_quarter_car(Passive(Passive.Params()), road)}
    for mode in ("continuous", "on_off"):
        out[mode] = run_quarter_car(Skyhook(SkyhookParams(mode=mode)), road)
    return out


# ---- the estimator -------------------------------------------------------------------
@pytest.mark.parametrize("f", [0.44, 1.36, 9.0])
def test_filter_integrates_an_acceleration_as_its_band_pass(f):
    # a = sin(w t) -> v = sin(w t - 90 deg) / w; the estimate is F v with
    # |F| = (f / sqrt(f^2 + fc^2))^4 / sqrt(1 + (f / fl)^2), arg F = 4 atan(fc / f) - atan(f / fl)
    fc, fl, dt = 0.1, 30.0, 0.001
    bank = FilterBank(1, fc, fl, dt)
    t = np.arange(0.0, 60.0, dt)
    out = np.zeros_like(t)
    y = np.zeros(1)
    for k, tk in enumerate(t):
        bank.update(np.array([math.sin(2 * math.pi * f * tk)]))
        out[k] = bank.output(3, y)[0]
    tail = slice(-20000, None)
    basis = np.column_stack([np.sin(2 * np.pi * f * t[tail]), np.cos(2 * np.pi * f * t[tail])])
    s, c = np.linalg.lstsq(basis, out[tail], rcond=None)[0]
    gain = (f / math.hypot(f, fc)) ** 4 / math.hypot(1.0, f / fl) / (2 * math.pi * f)
    phase = 4 * math.atan(fc / f) - math.atan(f / fl) - math.pi / 2
    assert math.hypot(s, c) == pytest.approx(gain, rel=5e-3)
    # the output is the state at the end of the held sample: half a sample of lead
    assert math.atan2(c, s) == pytest.approx(phase + math.pi * f * dt, abs=2e-3)


def test_filter_removes_gravity_and_a_ramp_of_acceleration():
    # F(s) / s has s^3 in its numerator: constants and ramps of a give no velocity
    dt = 0.001
    bank = FilterBank(1, 0.1, 30.0, dt, from_rest=True)
    y = np.zeros(1)
    for tk in np.arange(0.0, 80.0, dt):
        bank.update(np.array([9.81 + 0.3 * tk]))
    assert abs(bank.output(3, y)[0]) < 1e-4
    assert abs(bank.output(2, y)[0]) < 1e-4


def test_motion_filter_outputs_are_derivatives_of_each_other():
    Ad, Bd, C = motion_filter(0.1, 30.0, 0.004)
    w = 2 * math.pi * 0.1
    # y_(k+1) = s y_k: the rows follow (s + w) x_j = x_(j-1); y_1 = x3 - w x4
    np.testing.assert_allclose(C[0], [0, 0, 0, 0, 1])
    np.testing.assert_allclose(C[1], [0, 0, 0, 1, -w])
    np.testing.assert_allclose(C[2], [0, 0, 1, -2 * w, w * w])
    assert np.all(np.abs(np.linalg.eigvals(Ad)) < 1.0)


def vehicle_design():
    from monorail_sim.control import design
    from monorail_sim.dampers import load_params as load_damper
    from monorail_sim.vehicle.params import load_params

    return design.vehicle_design(load_params(), load_damper(), "lugre", 15.0, 0.001, None)


def test_vehicle_geometry_by_rigid_body_kinematics():
    from monorail_sim.vehicle.params import load_params

    p = load_params()
    g, d = p.geometry, p.mr_dampers
    geo = damper_geometry(vehicle_design())
    xf, xr = g.Lx1, g.Lx2                      # bogie centres: accelerometers and damper tops
    zf = g.floor_height - g.body_cog_height    # accelerometer height from the body COG
    zl = -g.Lz1                                # lateral damper top (suspension plane)
    FR, FM, FL, RR, RM, RL = range(6)

    def readings(v=(0, 0, 0), w=(0, 0, 0)):
        # accelerometer velocity readings of a rigid body: v + w x p, at p = (x, 0, zf)
        return np.concatenate([np.asarray(v, float) + np.cross(w, [x, 0.0, zf])
                               for x in (xf, 0.0, -xr)])

    heave = geo.G_acc @ readings(v=(0, 0, 0.1))
    np.testing.assert_allclose(heave[[FR, FL, RR, RL]], 0.1, atol=1e-12)
    np.testing.assert_allclose(heave[[FM, RM]], 0.0, atol=1e-12)
    pitch = geo.G_acc @ readings(w=(0, 0.01, 0))  # nose down: the front tops go down
    np.testing.assert_allclose(pitch[[FR, FL]], -0.01 * xf, atol=1e-12)
    np.testing.assert_allclose(pitch[[RR, RL]], 0.01 * xr, atol=1e-12)
    yaw = geo.G_acc @ readings(w=(0, 0, 0.01))  # turning left: the front moves left
    np.testing.assert_allclose(yaw[[FM, RM]], [0.01 * xf, -0.01 * xr], atol=1e-12)
    np.testing.assert_allclose(yaw[[FR, FL, RR, RL]], 0.0, atol=1e-12)
    # roll of the body alone (bogies held): the accelerometers read -zf w on y, the vertical
    # strokes open by +-a w (left up); the lateral tops move by -zl w
    w = 0.01
    stroke_rate = np.zeros(6)
    stroke_rate[[FL, RL]], stroke_rate[[FR, RR]] = d.b * w, -d.a * w
    roll = geo.G_acc @ readings(w=(w, 0, 0)) + geo.G_roll * (geo.roll @ stroke_rate)
    np.testing.assert_allclose(roll[[FL, RL]], d.b * w, atol=1e-12)
    np.testing.assert_allclose(roll[[FR, RR]], -d.a * w, atol=1e-12)
    np.testing.assert_allclose(roll[[FM, RM]], -zl * w, atol=1e-12)
    np.testing.assert_allclose(geo.tilt[1::3], 9.80665)


def test_quarter_car_estimate_is_the_band_passed_velocity(runs):
    q = load_quarter_car()
    r = runs["continuous"]
    Ad, Bd, C = motion_filter(0.1, 30.0, q.sample_time)
    x = np.zeros(5)
    fv = np.zeros(r.time.size)
    for k, vk in enumerate(r["sprung/velocity"]):
        x = Ad @ x + Bd * vk
        fv[k] = C[4] @ x
    est = r["controller/quarter_car/body_velocity"]
    # integrating the acceleration through F(s)/s gives F v
    assert np.corrcoef(est, fv)[0, 1] > 0.999
    assert rms(est - fv) < 0.03 * rms(fv)


def test_estimator_waits_for_the_first_reading():
    from monorail_sim.control import Measurements

    sky = Skyhook(SkyhookParams())

    sky.reset(vehicle_design())
    zero = Measurements(0.0, np.zeros((3, 3)), np.zeros(6), np.zeros(6))
    rest = Measurements(0.001, np.array([[0.0, 0.0, 9.80665]] * 3), np.zeros(6), np.zeros(6))
    for m in (zero, rest, rest):
        sky.step(m)
    # an all-zero first sample (before the sensors exist) is not a 1 g drop
    np.testing.assert_allclose(sky.estimator.velocity, 0.0, atol=1e-12)


# ---- skyhook on the quarter car ------------------------------------------------------
def test_continuous_skyhook_is_more_comfortable_than_passive(runs):
    # the rig's damper at 0 V already damps the body mode at zeta ~ 0.3 (c + sigma_2 =
    # 1403 N s/m on 248 kg, 18 kN/m): skyhook can only add force where it removes energy
    # from the body, and gains about 1 % here
    sky = rms(runs["continuous"]["sprung/acceleration"])
    passive = rms(runs["passive"]["sprung/acceleration"])
    assert sky < passive


def test_voltages_and_the_semi_active_condition(runs):
    v_max = 2.0
    for mode in ("continuous", "on_off"):
        r = runs[mode]
        v = r["damper/quarter_car/voltage_command"]
        assert v.min() >= 0.0 and v.max() <= v_max
        active = r["controller/quarter_car/body_velocity"] * r["damper/quarter_car/velocity"] > 0
        assert np.all(v[~active] == 0.0)
        assert 0.2 < active.mean() < 0.8
    on_off = runs["on_off"]["damper/quarter_car/voltage_command"]
    assert set(np.unique(on_off)) == {0.0, v_max}
    cont = runs["continuous"]["damper/quarter_car/voltage_command"]
    assert np.mean((cont > 0.0) & (cont < v_max)) > 0.1  # continuous: between the ends


def test_default_sky_damping_is_the_damper_at_v_max():
    from monorail_sim.dampers import load_params

    d = load_params().with_scale(1.0)
    sky = Skyhook(SkyhookParams())
    q = load_quarter_car()
    from monorail_sim.control.design import quarter_car_design

    sky.reset(quarter_car_design(q, d, "lugre", q.sample_time))
    # thesis Table 2.1: sigma_1 + sigma_2 + sigma_b V_max = 3.21 + 1153.3 + 315 x 2
    assert sky.c_sky == pytest.approx(1786.51)


@pytest.mark.parametrize("params, match", [
    ({"mode": "sometimes"}, "mode"), ({"c_sky": -1.0}, "c_sky"),
    ({"highpass_frequency": 0.0}, "highpass"), ({"lowpass_frequency": 0.5}, "lowpass"),
    ({"c_sky_": 1.0}, "unknown parameter"),
])
def test_parameters_are_validated(params, match):
    with pytest.raises(ValueError, match=match):
        Skyhook.from_config(params)


def test_design_without_geometry_is_refused():
    from monorail_sim.dampers import load_params

    with pytest.raises(ValueError, match=r"skyhook needs Design.accelerometers"):
        Skyhook(SkyhookParams()).reset(Design(0.001, ("d",), 2.0,
                                              damper_params=load_params()))


# ---- skyhook on the full vehicle -----------------------------------------------------
def run_vehicle(duration, params=None):
    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.scenario import load, override

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = override(load(SCENARIO), {"controller.name": "skyhook",
                                       "controller.params": params or {}})
    sim = CoSimulation(sc)
    return sim, sim.run(duration=duration)


def check_vehicle(sim, r):
    assert r.status == "complete"
    for d in names.MR_DAMPERS:
        v = r[f"damper/{d}/voltage_command"]
        assert v.min() >= 0.0 and v.max() <= sim.damper_params.v_max
        assert np.all(np.isfinite(r[f"damper/{d}/force"]))
        assert np.all(np.isfinite(r[f"controller/{d}/body_velocity"]))
        assert v.max() > 0.0


def test_r200_route_first_seconds():
    sim, r = run_vehicle(5.0)
    check_vehicle(sim, r)
    # the vertical body-end velocities are those of a rolling, pitching, heaving body:
    # of the order of the roughness-driven motion, not a drift
    assert rms(r["controller/mr_front_vertical_R/body_velocity"]) < 0.05


@pytest.fixture(scope="module")
def r200_skyhook():
    return whole_r200("skyhook")


def test_lowers_vertical_vibration_against_passive_on_the_r200_route(r200_skyhook,
                                                                       r200_passive):
    """Skyhook exists to calm the car body's vertical motion, and it does, a little.

    The whole Sec. 6.1 R 200 m route (15 m/s, 5 % cant, ISO 8608 roughness, seed 1),
    default parameters, against the dampers at 0 V:
    ``comfort_vertical_wk`` 0.03602 against 0.03710 m/s^2 (-2.9 %; on seed 2 0.03588 against
    0.03710, -3.3 %), ``body_vertical_accel_rms`` 0.07062 against 0.07317 m/s^2 (-3.5 %).
    """
    ours, passive = r200_skyhook[0]["metrics"], r200_passive[0]["metrics"]
    for key in ("comfort_vertical_wk", "body_vertical_accel_rms"):
        assert ours[key] < 0.98 * passive[key], (key, ours[key], passive[key])


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["continuous", "on_off"])
def test_r200_route_whole(mode):
    sim, r = run_vehicle(None, {"mode": mode})
    check_vehicle(sim, r)


def test_public_docstrings_have_short_summaries():
    import inspect

    import controllers.skyhook as module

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
