"""Tests of monorail_sim.tires: the three tire models, slip relaxation and their C++ twins.

Group parameters: thesis Appendix B for the stiffnesses and dampings (running tire K2, C2,
Ky2, Ktz; guide tire K3, C3, Ky3). Longitudinal slip stiffness, friction, relaxation lengths
and the guide tire's aligning stiffness are test values only (the thesis gives none).
"""

from __future__ import annotations

import ctypes
import inspect
import math

import numpy as np
import pytest

import monorail_plugins
from monorail_sim import registry
from monorail_sim.tires import layout, slip
from monorail_sim.tires.base import TireGroupParams, TireModel, TireParameterError
from monorail_sim.tires.fiala import FialaTire
from monorail_sim.tires.linear import LinearTire
from monorail_sim.tires.magic_formula import MagicFormulaTire, magic_formula

RUNNING = dict(
    radial_stiffness=509580.0,  # thesis Appendix B, K2
    radial_damping=13050.0,  # thesis Appendix B, C2
    cornering_stiffness=255820.0,  # thesis Appendix B, Ky2
    aligning_stiffness=25582.0,  # thesis Appendix B, Ktz
    longitudinal_stiffness=3.0e5,  # test value
    friction=0.7,  # test value
    relaxation_length_lateral=0.5,  # test value
    relaxation_length_longitudinal=0.3,  # test value
)
GUIDE = dict(
    radial_stiffness=325000.0,  # thesis Appendix B, K3
    radial_damping=92750.0,  # thesis Appendix B, C3
    cornering_stiffness=55820.0,  # thesis Appendix B, Ky3
    aligning_stiffness=5582.0,  # test value (0.1 m trail)
    longitudinal_stiffness=1.0e5,  # test value
    friction=0.7,  # test value
    relaxation_length_lateral=0.4,  # test value
    relaxation_length_longitudinal=0.2,  # test value
)
MODELS = [LinearTire, FialaTire, MagicFormulaTire]
NAMES = {"linear": LinearTire, "fiala": FialaTire, "magic_formula": MagicFormulaTire}


def group(base=RUNNING, **changes):
    return TireGroupParams(**{**base, **changes})


def one(model, delta, slip_angle=0.0, slip_ratio=0.0, delta_rate=0.0):
    f = model.forces([delta], [delta_rate], [slip_angle], [slip_ratio])
    return f.Fn[0], f.Fx[0], f.Fy[0], f.Mz[0], bool(f.in_contact[0])


# ---------------------------------------------------------------- small slip: all models agree


@pytest.mark.parametrize("cls", MODELS)
@pytest.mark.parametrize("base, delta", [(RUNNING, 0.1), (GUIDE, 0.03)])
def test_small_slip_slopes_equal_group_stiffnesses(cls, base, delta):
    g = group(base)
    model = cls(g)
    eps = 1e-4
    _, fx, fy, mz, _ = one(model, delta, slip_angle=eps, slip_ratio=eps)
    assert -fy / eps == pytest.approx(g.cornering_stiffness, rel=1e-3)
    assert mz / eps == pytest.approx(g.aligning_stiffness, rel=1e-3)
    assert fx / eps == pytest.approx(g.longitudinal_stiffness, rel=1e-3)


@pytest.mark.parametrize("cls", [FialaTire, MagicFormulaTire])
def test_nonlinear_models_equal_linear_at_small_slip(cls):
    alpha = np.array([-1e-4, -3e-5, 0.0, 2e-5, 1e-4])
    args = (np.full(5, 0.1), np.zeros(5), alpha, alpha)
    lin, other = LinearTire(group()).forces(*args), cls(group()).forces(*args)
    for name in ("Fn", "Fx", "Fy", "Mz"):
        np.testing.assert_allclose(getattr(other, name), getattr(lin, name), rtol=1e-3, atol=1e-12)


def test_linear_signs_and_no_saturation():
    g = group()
    _, fx, fy, mz, _ = one(LinearTire(g), 0.1, slip_angle=0.5, slip_ratio=-0.8)
    # alpha > 0 (sliding toward +y): Fy < 0 opposes it, Mz > 0 turns the tire toward +y.
    assert fy == -255820.0 * 0.5
    assert mz == 25582.0 * 0.5
    assert fx == -3.0e5 * 0.8
    assert abs(fy) > g.friction * 50958.0  # no saturation by design


# ---------------------------------------------------------------- Fiala closed forms


def test_fiala_mid_slip_closed_form():
    # Fn = K2 * 0.1 m = 50958 N; mu Fn = 35670.6 N; S_y* = 3 mu Fn / Ky2 = 0.418309; a = 3 Ktz/Ky2 = 0.3 m.
    # tan(alpha) = S_y*/2 gives H = 1/2: Fy = -mu Fn (1 - 1/8), Mz = mu Fn a (1/2)(1/8).
    # kappa = 2 S_x* = mu Fn / C_x = 0.118902: Fx = mu Fn - (mu Fn)^2 / (4 * 2 S_x* C_x) = 0.75 mu Fn.
    model = FialaTire(group())
    alpha = math.atan(0.41830896724259244781 / 2)
    fn, fx, fy, mz, contact = one(model, 0.1, slip_angle=alpha, slip_ratio=0.118902)
    assert contact and fn == pytest.approx(50958.0, rel=1e-14)
    assert model.contact_half_length == pytest.approx(0.3, rel=1e-14)
    assert fy == pytest.approx(-31211.775, rel=1e-12)
    assert mz == pytest.approx(668.82375, rel=1e-12)
    assert fx == pytest.approx(26752.95, rel=1e-12)
    # below S_x* = 0.059451 the longitudinal force is linear: 3e5 * 0.05
    assert one(model, 0.1, slip_ratio=0.05)[1] == pytest.approx(15000.0, rel=1e-14)


def test_fiala_saturates_at_mu_fn():
    model = FialaTire(group())
    mu_fn = 35670.6
    alpha = np.array([0.5, 1.0, -1.0, 1.5])  # all beyond atan(S_y*) = 0.3863 rad
    f = model.forces(np.full(4, 0.1), np.zeros(4), alpha, [1e3, 1e6, -1e6, 10.0])
    np.testing.assert_allclose(f.Fy, [-mu_fn, -mu_fn, mu_fn, -mu_fn], rtol=1e-14)
    np.testing.assert_array_equal(f.Mz, 0.0)
    # Fx = mu Fn - (mu Fn)^2 / (4 |kappa| C_x) -> mu Fn
    assert f.Fx[1] == pytest.approx(mu_fn, rel=1e-7) and f.Fx[2] == pytest.approx(-mu_fn, rel=1e-7)
    assert f.Fx[3] == pytest.approx(mu_fn - mu_fn**2 / (4 * 10.0 * 3e5), rel=1e-14)
    assert np.all(np.abs(f.Fx) <= mu_fn) and np.all(np.abs(f.Fy) <= mu_fn * (1 + 1e-15))


def test_fiala_continuous_at_critical_slip():
    model = FialaTire(group())
    s_y = 0.41830896724259244781
    f = model.forces(np.full(2, 0.1), np.zeros(2), np.arctan([s_y * (1 - 1e-9), s_y * (1 + 1e-9)]),
                     [0.059451 * (1 - 1e-9), 0.059451 * (1 + 1e-9)])  # fmt: skip
    assert f.Fy[0] == pytest.approx(f.Fy[1], rel=1e-8)
    assert f.Fx[0] == pytest.approx(f.Fx[1], rel=1e-8)
    assert f.Fx[0] == pytest.approx(35670.6 / 2, rel=1e-8)  # mu Fn / 2 at S_x*


# ---------------------------------------------------------------- Magic Formula hand points


def test_magic_formula_hand_points():
    # B = 10, C = 1.3, D = 1000, E = -0.5, x = 0.1: B x = 1, atan 1 = 0.785398163;
    # 1 + 0.5 (1 - 0.785398163) = 1.107300918; atan = 0.836272876; * 1.3 = 1.087154739;
    # sin = 0.885307436 -> 885.307436.
    assert magic_formula(0.1, 10.0, 1.3, 1000.0, -0.5) == pytest.approx(885.30743581086116, rel=1e-13)
    # x = 0.3: B x = 3, atan 3 = 1.249045772; 3 + 0.5 (3 - 1.249045772) = 3.875477114;
    # atan = 1.318271838; * 1.3 = 1.713753390; sin = 0.989799030 -> 989.799030.
    assert magic_formula(0.3, 10.0, 1.3, 1000.0, -0.5) == pytest.approx(989.79902973991018, rel=1e-13)
    # E = 0: the peak D where C atan(B x) = pi/2, x = tan(pi / 2.6) / 10 = 0.263678330.
    assert magic_formula(0.26367832955817600, 10.0, 1.3, 1000.0, 0.0) == pytest.approx(1000.0, rel=1e-14)
    # shifts: Y(x) = D sin(...)(x + S_h) + S_v
    shifted = magic_formula(0.0, 10.0, 1.3, 1000.0, -0.5, S_h=0.1, S_v=5.0)
    assert shifted == pytest.approx(890.30743581086116, rel=1e-13)


def test_magic_formula_tire_reproduces_hand_points():
    # Fn = 1e4 N/m * 0.1 m = 1000 N, mu = 1: D = 1000 N.
    # Fy: B = C_alpha / (C D) = 13000 / 1300 = 10. Fx: B = 33000 / (1.65 * 1000) = 20, E = 0.2,
    # kappa = 0.05: B x = 1, 1 - 0.2 (1 - 0.785398163) = 0.957079633; atan = 0.763470855;
    # * 1.65 = 1.259726911; sin = 0.952006791 -> 952.006791.
    # Mz: D = 0.5 * 1000 * (2600 / 13000) = 100 N m, B = 13000 / (2 * 0.5 * 1000) = 13, C = 2,
    # E = 0, alpha = 0.1: sin(2 atan 1.3) = 2 * 1.3 / (1 + 1.3^2) = 0.966542751 -> 96.6542751.
    g = group(radial_stiffness=1.0e4, radial_damping=0.0, cornering_stiffness=13000.0,
              aligning_stiffness=2600.0, longitudinal_stiffness=33000.0, friction=1.0)  # fmt: skip
    extra = dict(C_fy=1.3, E_fy=-0.5, C_fx=1.65, E_fx=0.2, C_mz=2.0, E_mz=0.0, peak_mz_factor=0.5)
    model = MagicFormulaTire.from_config(g, extra)
    fn, fx, fy, mz, _ = one(model, 0.1, slip_angle=0.1, slip_ratio=0.05)
    assert fn == pytest.approx(1000.0, rel=1e-14)
    assert fy == pytest.approx(-885.30743581086116, rel=1e-13)
    assert fx == pytest.approx(952.00679087354854, rel=1e-13)
    assert mz == pytest.approx(2.6 / 2.69 * 100.0, rel=1e-13)
    # odd in slip (no shifts)
    assert one(model, 0.1, slip_angle=-0.3)[2] == pytest.approx(989.79902973991018, rel=1e-13)


def test_magic_formula_peak_scales_with_normal_force():
    model = MagicFormulaTire(group())
    alpha_peak = np.tan(np.pi / 2.6) / (255820.0 / (1.3 * 0.7 * np.array([50958.0, 2 * 50958.0])))
    f = model.forces([0.1, 0.2], [0.0, 0.0], alpha_peak, [0.0, 0.0])
    np.testing.assert_allclose(f.Fy, [-0.7 * 50958.0, -0.7 * 2 * 50958.0], rtol=1e-13)


# ---------------------------------------------------------------- contact and normal force


@pytest.mark.parametrize("cls", MODELS)
def test_no_force_out_of_contact_and_never_pulling(cls):
    model = cls(group())
    delta = np.array([-0.01, 0.0, 0.01, 0.01, 0.02])
    # third: K2 * 0.01 + C2 * (-10) = 5095.8 - 130500 < 0 -> unloaded while touching
    rate = np.array([-5.0, 5.0, -10.0, 0.2, 0.0])
    f = model.forces(delta, rate, np.full(5, 0.2), np.full(5, 0.3))
    np.testing.assert_array_equal(f.in_contact, [False, False, True, True, True])
    for name in ("Fn", "Fx", "Fy", "Mz"):
        np.testing.assert_array_equal(getattr(f, name)[:3], 0.0)
    assert f.Fn[3] == pytest.approx(509580.0 * 0.01 + 13050.0 * 0.2, rel=1e-14)
    assert f.Fn[4] == pytest.approx(509580.0 * 0.02, rel=1e-14)
    assert np.all(f.Fn >= 0.0)
    fn, contact = model.normal_force([-1.0, 0.5], [100.0, -1e6])
    np.testing.assert_array_equal(fn, [0.0, 0.0])
    np.testing.assert_array_equal(contact, [False, True])


def test_inputs_are_validated():
    model = FialaTire(group())
    with pytest.raises(ValueError, match="shape"):
        model.forces([0.1, 0.1], [0.0], [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        model.forces([np.nan], [0.0], [0.0], [0.0])
    with pytest.raises(ValueError, match="slip_angle"):
        model.forces([0.1], [0.0], [np.pi / 2], [0.0])


# ---------------------------------------------------------------- slip relaxation


def test_relaxation_steady_state_is_tan_alpha():
    state = slip.SlipState(3)
    v_roll = np.array([20.0, -15.0, 5.0])
    v_lat = np.array([0.5, 0.3, -0.2])
    v_long = np.array([0.1, -0.6, 0.05])
    for _ in range(2000):  # 2 s: at least 10 m rolled, 20 sigma_lat
        out = slip.update(state, v_lat, v_long, v_roll, 1e-3, 0.5, 0.3)
    np.testing.assert_allclose(np.tan(out.slip_angle), v_lat / np.abs(v_roll), rtol=1e-8)
    np.testing.assert_allclose(out.slip_ratio, v_long / np.abs(v_roll), rtol=1e-8)
    assert np.tan(out.slip_angle[0]) == pytest.approx(0.025, rel=1e-8)
    ss = slip.steady_state(v_lat, v_long, v_roll)
    np.testing.assert_allclose(ss.slip_angle, out.slip_angle, rtol=1e-8)
    with pytest.raises(ValueError, match="v_roll"):
        slip.steady_state(0.1, 0.0, 0.0)


def test_relaxation_exact_update_equals_analytic_solution():
    # u(t) = u_inf + (u0 - u_inf) exp(-V t / sigma), u_inf = sigma v / V, for constant inputs.
    state = slip.SlipState(1)
    state.u_lat[:] = 0.01
    state.u_long[:] = -0.02
    for _ in range(137):
        out = slip.update(state, [0.3], [0.12], [10.0], 1e-3, 0.5, 0.25)
    t = 0.137
    u_lat = 0.015 + (0.01 - 0.015) * math.exp(-10.0 * t / 0.5)
    u_long = 0.003 + (-0.02 - 0.003) * math.exp(-10.0 * t / 0.25)
    assert state.u_lat[0] == pytest.approx(u_lat, rel=1e-12)
    assert state.u_long[0] == pytest.approx(u_long, rel=1e-12)
    assert out.slip_angle[0] == pytest.approx(math.atan(u_lat / 0.5), rel=1e-12)
    assert out.slip_ratio[0] == pytest.approx(u_long / 0.25, rel=1e-12)


def test_relaxation_bounded_for_steps_much_longer_than_sigma_over_v():
    state = slip.SlipState(2)
    state.u_lat[:] = [0.4, -0.4]
    # dt = 10 s, V = 20 m/s, sigma = 0.5 m: V dt / sigma = 400; an explicit Euler step would
    # multiply u by (1 - 400). The exact step lands on the steady state u = sigma v / V.
    for sign in (1.0, -1.0, 1.0):
        out = slip.update(state, [sign * 0.5, 0.0], [0.0, sign * 1.0], [20.0, 20.0], 10.0, 0.5, 0.3)
        np.testing.assert_allclose(state.u_lat, [sign * 0.0125, 0.0], atol=1e-15)
        np.testing.assert_allclose(out.slip_ratio, [0.0, sign * 0.05], rtol=1e-14)


@pytest.mark.parametrize("cls", MODELS)
def test_finite_forces_at_standstill(cls):
    # V = 0: the contact patch is dragged 1 mm sideways at 1 mm/s for 1 s; u integrates it.
    state = slip.SlipState(1)
    for _ in range(1000):
        out = slip.update(state, [0.001], [0.0], [0.0], 1e-3, 0.5, 0.3)
    assert state.u_lat[0] == pytest.approx(0.001, rel=1e-12)
    assert out.slip_angle[0] == pytest.approx(math.atan(0.002), rel=1e-12)
    f = cls(group()).forces([0.1], [0.0], out.slip_angle, out.slip_ratio)
    assert np.all(np.isfinite([f.Fn, f.Fx, f.Fy, f.Mz]))
    # a spring of stiffness C_alpha / sigma: -255820 / 0.5 * 0.001 = -511.64 N (to 1 %: Fiala's
    # 1 - H^3 falls short of linear by about C_alpha tan(alpha) / (3 mu Fn) = 0.5 %)
    assert f.Fy[0] == pytest.approx(-511.64, rel=1e-2)
    # no slip velocity at standstill: the state stays put
    slip.update(state, [0.0], [0.0], [0.0], 1e-3, 0.5, 0.3)
    assert state.u_lat[0] == pytest.approx(0.001, rel=1e-15)
    # dragged on far beyond the friction limit, Fiala and Magic Formula stay bounded by mu Fn
    for _ in range(1000):
        out = slip.update(state, [1.0], [0.0], [0.0], 1e-3, 0.5, 0.3)
    f = cls(group()).forces([0.1], [0.0], out.slip_angle, out.slip_ratio)
    assert np.isfinite(f.Fy[0]) and abs(out.slip_angle[0]) < np.pi / 2
    if cls is not LinearTire:
        assert abs(f.Fy[0]) <= 0.7 * 50958.0 * (1 + 1e-12)


def test_slip_state_reset_and_validation():
    state = slip.SlipState(3)
    state.u_lat[:] = 1.0
    state.u_long[:] = 2.0
    state.reset([True, False, True])
    np.testing.assert_array_equal(state.u_lat, [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(state.u_long, [0.0, 2.0, 0.0])
    with pytest.raises(ValueError, match="dt"):
        slip.update(state, 0.0, 0.0, 1.0, 0.0, 0.5, 0.3)
    with pytest.raises(ValueError, match="sigma_lat"):
        slip.update(state, 0.0, 0.0, 1.0, 1e-3, -0.5, 0.3)
    with pytest.raises(ValueError, match="v_roll"):
        slip.update(state, 0.0, 0.0, [1.0, 2.0], 1e-3, 0.5, 0.3)


# ------------------------------------------------ the C++ models of the contact plugin


def random_inputs(rng, n):
    delta = rng.uniform(-0.02, 0.12, n)
    delta[:4] = [0.0, -0.0, 0.05, 0.05]
    rate = rng.normal(0.0, 1.0, n)
    rate[3] = -100.0  # unloaded while touching
    alpha = rng.uniform(-1.4, 1.4, n)
    alpha[::7] = rng.normal(0.0, 0.01, alpha[::7].size)
    alpha[4] = 0.0
    kappa = rng.uniform(-2.0, 2.0, n)
    kappa[::5] = rng.normal(0.0, 0.01, kappa[::5].size)
    kappa[4] = 0.0
    return delta, rate, alpha, kappa


def _c(a):
    """A double* to the array's own memory (it must outlive the call: no conversion)."""
    assert a.dtype == np.float64 and a.flags.c_contiguous
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def plugin_forces(model, delta, rate, alpha, kappa):
    """The plugin library's forces of a tire model (plugins/src/tires/), through its C API."""
    lib = monorail_plugins.load()
    n = delta.size
    out = np.zeros((5, n))
    p = np.ascontiguousarray(model.plugin_params)
    status = lib.monorail_tire_forces(model.name.encode(), _c(p), p.size, n, _c(delta),
                                      _c(rate), _c(alpha), _c(kappa), _c(out))
    assert status == 0, status
    return out


@pytest.mark.parametrize("cls", MODELS)
@pytest.mark.parametrize("base", [RUNNING, GUIDE])
def test_plugin_tire_models_equal_numpy_reference(cls, base):
    rng = np.random.default_rng(20240611)
    extra = {"E_fy": -0.7, "Sh_fx": 0.01, "Sv_mz": 3.0} if cls is MagicFormulaTire else {}
    model = cls.from_config(base, extra)
    inputs = random_inputs(rng, 2000)
    ref = model.forces(*inputs)
    out = plugin_forces(model, *inputs)
    np.testing.assert_array_equal(out[4] == 1.0, ref.in_contact)
    for row, name in enumerate(("Fn", "Fx", "Fy", "Mz")):
        r, k = getattr(ref, name), out[row]
        scale = np.max(np.abs(r))
        # 1e-12 relative; near a sign change, 1e-12 of the output's scale
        np.testing.assert_allclose(k, r, rtol=1e-12, atol=1e-12 * scale, err_msg=name)


def test_plugin_knows_each_model_by_its_name_and_parameter_count():
    lib = monorail_plugins.load()
    one = np.zeros(1)
    for cls in MODELS:
        model = cls(group())
        p = np.ascontiguousarray(model.plugin_params)
        assert lib.monorail_tire_forces(cls.name.encode(), _c(p), p.size, 0, _c(one),
                                        _c(one), _c(one), _c(one), _c(one)) == 0
        assert lib.monorail_tire_forces(cls.name.encode(), _c(p), p.size - 1, 0, _c(one),
                                        _c(one), _c(one), _c(one), _c(one)) == -2
    assert lib.monorail_tire_forces(b"bogus", _c(one), 6, 0, _c(one), _c(one), _c(one),
                                    _c(one), _c(one)) == -1
    model = MagicFormulaTire(group())
    assert model.plugin_params.shape == (layout.N_COMMON + len(layout.MF_FIELDS),)
    assert model.plugin_params[layout.P_CORNERING_STIFFNESS] == 255820.0


def test_plugin_slip_relaxation_equals_numpy_reference():
    lib = monorail_plugins.load()
    rng = np.random.default_rng(7)
    n = 500
    u0, v_slip = rng.normal(0, 0.05, n), rng.normal(0, 0.5, n)
    v_roll = rng.uniform(-30, 30, n)
    v_roll[:5] = [0.0, 1e-300, -1e-12, 1e-3, 1e4]
    for dt in (1e-3, 0.7):
        ref = slip.SlipState(n)
        ref.u_lat[:] = u0
        slip.update(ref, v_slip, np.zeros(n), v_roll, dt, 0.5, 0.3)
        out = np.zeros(n)
        lib.monorail_relax_slip(n, _c(u0), _c(v_slip), _c(v_roll), ctypes.c_double(0.5),
                                ctypes.c_double(dt), _c(out))
        np.testing.assert_allclose(out, ref.u_lat, rtol=1e-12,
                                   atol=1e-12 * np.max(np.abs(ref.u_lat)))


# ---------------------------------------------------------------- plugins and configuration


@pytest.mark.parametrize("name", sorted(NAMES))
def test_plugins_load_through_the_registry(name):
    cls = registry.load(registry.TIRE_MODELS, name)
    assert cls is NAMES[name] and cls.name == name
    assert issubclass(cls, TireModel)
    assert isinstance(cls.from_config(RUNNING, {}), cls)


@pytest.mark.parametrize("cls", MODELS)
def test_from_config_rejects_unknown_keys_and_lists_valid_ones(cls):
    with pytest.raises(TireParameterError, match=r"unknown parameter\(s\) bogus; expected one of: ") as err:
        cls.from_config(RUNNING, {"bogus": 1.0})
    if cls is MagicFormulaTire:
        assert "C_fy" in str(err.value) and "peak_mz_factor" in str(err.value)
    else:
        assert "none" in str(err.value)


def test_group_params_validation_names_the_field():
    with pytest.raises(TireParameterError, match="TireGroupParams.radial_stiffness: must be > 0 N/m"):
        group(radial_stiffness=-1.0)
    with pytest.raises(TireParameterError, match="radial_damping: must be >= 0"):
        group(radial_damping=-1.0)
    with pytest.raises(TireParameterError, match="friction: must be finite"):
        group(friction=float("inf"))
    with pytest.raises(TireParameterError, match="relaxation_length_lateral: must be a number"):
        group(relaxation_length_lateral="0.5")
    with pytest.raises(TireParameterError, match="missing parameter\\(s\\) friction"):
        TireGroupParams.from_dict({k: v for k, v in RUNNING.items() if k != "friction"})
    with pytest.raises(TireParameterError, match="unknown parameter\\(s\\) stiffness"):
        TireGroupParams.from_dict({**RUNNING, "stiffness": 1.0})
    assert TireGroupParams.from_dict(RUNNING).pneumatic_trail == pytest.approx(0.1, rel=1e-15)


def test_magic_formula_params_validation():
    with pytest.raises(TireParameterError, match="C_fy: must be <= 2.0"):
        MagicFormulaTire.Params(C_fy=2.5)
    with pytest.raises(TireParameterError, match="E_mz: must be <= 1.0"):
        MagicFormulaTire.Params(E_mz=1.5)
    with pytest.raises(TireParameterError, match="peak_mz_factor: must be > 0"):
        MagicFormulaTire.from_config(RUNNING, {"peak_mz_factor": 0.0})
    p = MagicFormulaTire.Params()
    assert (p.C_fy, p.C_fx, p.C_mz, p.peak_mz_factor) == (1.3, 1.65, 2.4, 81 / 256)


def _public_callables(module):
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        yield name, obj
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, (classmethod, staticmethod)):
                    member = member.__func__
                elif isinstance(member, property):
                    member = member.fget
                if inspect.isfunction(member) or inspect.isclass(member):
                    yield f"{name}.{attr}", member


def test_public_api_docstrings():
    from monorail_sim.tires import base, fiala, linear
    from monorail_sim.tires import magic_formula as mf_module

    checked = 0
    for module in (base, linear, fiala, mf_module, slip):
        for name, obj in _public_callables(module):
            doc = inspect.getdoc(obj)
            assert doc, f"{module.__name__}.{name} has no docstring"
            assert len(doc.splitlines()[0]) < 64, f"{module.__name__}.{name}: summary too long"
            checked += 1
    assert checked >= 27  # the walker finds the whole public API (27 callables)
