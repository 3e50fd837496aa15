"""Tests of monorail_sim.dampers: LuGre and Bouc-Wen MR dampers, lag, coil, set, C step.

Expectations are closed forms of the models (thesis eq. 2.6-2.13, 3.3, 5.1; Spencer et al.
1997), derived in each test's docstring.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from monorail_sim.dampers import (
    MRDamperSet,
    desired_voltage,
    load_params,
    nominal_parameters,
    parse_params,
)
from monorail_sim.dampers import bouc_wen, lugre
from monorail_sim.dampers.params import DEFAULT_PATH
from monorail_sim.vehicle.params import ParameterError

P = load_params()
LG = P.lugre_scaled()
BW = P.bouc_wen_scaled()
R, L = P.coil.resistance, P.coil.inductance
DT = 1e-3


def run_constant(model, stroke_rate, voltage, steps, dt=DT, use_kernel=True, stroke0=0.0):
    """Drive a set at constant stroke rates and voltages; return forces (steps, n)."""
    xd = np.atleast_1d(np.asarray(stroke_rate, float))
    s = MRDamperSet(model, P, xd.size, use_kernel=use_kernel)
    s.reset(stroke=stroke0)
    x = np.full(xd.size, stroke0)
    out = np.empty((steps, xd.size))
    for k in range(steps):
        out[k] = s.step(x, xd, voltage, dt)
        x = x + xd * dt
    return s, out


# --- parameters -------------------------------------------------------------------------


def test_parameter_file_scaled_coefficients():
    """Every force coefficient is the published one times force_scale; a0 and lag are not."""
    assert P.v_max == 2.0 and P.lugre.lag_time_constant == 1e-3
    k = P.force_scale
    assert k == 10.0
    for name in ("sigma_a", "sigma_0", "sigma_1", "sigma_2", "sigma_b"):
        assert getattr(LG, name) == pytest.approx(k * getattr(P.lugre, name), rel=1e-15)
    assert LG.a0 == P.lugre.a0 == 1400.0
    for name in ("alpha_a", "alpha_b", "c0a", "c0b", "c1a", "c1b", "k0", "k1"):
        assert getattr(BW, name) == pytest.approx(k * getattr(P.bouc_wen, name), rel=1e-15)
    for name in ("x0", "gamma", "beta", "A", "n", "eta"):
        assert getattr(BW, name) == getattr(P.bouc_wen, name)
    assert all(src.startswith(("thesis", "literature:", "estimate:")) for src in P.sources.values())
    assert len(P.sources) == 2 + 2 + 7 + 14


@pytest.mark.parametrize(
    "edit, key, message",
    [
        (("  a0: {", "  a0x: {"), "lugre.a0x", "unknown key"),
        (("  eta: {value: 190.0", "  #"), "bouc_wen.eta", "missing key"),
        (("unit: ohm", "unit: kohm"), "coil.resistance", "unit must be 'ohm'"),
        (("value: 0.001, unit: s", "value: -0.001, unit: s"), "lugre.lag_time_constant", ">= 0"),
    ],
)
def test_loader_is_strict(edit, key, message):
    """An unknown, missing, mis-united or out-of-range key raises naming the key and file."""
    text = DEFAULT_PATH.read_text()
    assert edit[0] in text
    with pytest.raises(ParameterError) as err:
        parse_params(text.replace(edit[0], edit[1], 1), "custom.yaml")
    assert key in str(err.value) and message in str(err.value)
    assert str(err.value).startswith("custom.yaml")


# --- LuGre: steady force, voltage, sign --------------------------------------------------


def test_lugre_steady_force_closed_form():
    """At steady velocity z = sign(x_dot) / a0, z_dot = 0 and eq. 2.6 gives
    f = (sigma_a + sigma_0 v) sign(x_dot) / a0 + (sigma_2 + sigma_b v) x_dot; force = -f."""
    xd = np.array([0.01, 0.1, 0.3, 1.0, -0.01, -0.1, -0.3, -1.0])
    for v in (0.0, 1.0, 2.0):
        # slowest z time constant 1 / (a0 |x_dot|) = 71 ms: 5 s is 70 of them (the update is
        # exact at any step, so a 10 ms step does).
        s, f = run_constant("lugre", xd, v, 500, dt=0.01)
        expected = -((LG.sigma_a + LG.sigma_0 * v) * np.sign(xd) / LG.a0
                     + (LG.sigma_2 + LG.sigma_b * v) * xd)  # fmt: skip
        np.testing.assert_allclose(f[-1], expected, rtol=0.01)
        np.testing.assert_allclose(f[-1], expected, rtol=1e-9)
        np.testing.assert_allclose(s.z, np.sign(xd) / LG.a0, rtol=1e-12)


def test_lugre_documented_forces():
    """The 0 / 2 V forces at 0.1 and 0.3 m/s stated in mr_damper.yaml (x10 scale)."""
    f = lugre.steady_tension(LG, np.array([0.1, 0.1, 0.3, 0.3]), np.array([0.0, 2.0, 0.0, 2.0]))
    np.testing.assert_allclose(f, [1224.7, 6426.2, 3531.3, 9992.8], atol=0.06)
    # Lab damper (scale 1): one tenth.
    f1 = lugre.steady_tension(P.lugre, 0.3, 2.0)
    assert f1 == pytest.approx(999.3, abs=0.05)


def test_lugre_force_rises_with_voltage():
    """d f / d v = sigma_0 z + sigma_b x_dot > 0 at steady state (z has the sign of x_dot):
    the resisting force grows strictly with the voltage at any fixed velocity."""
    volts = np.linspace(0.0, 2.0, 11)
    for xd in (0.005, 0.05, 0.2, -0.05, -0.2):
        s, f = run_constant("lugre", np.full(volts.size, xd), volts, 1000, dt=0.01)
        resist = -np.sign(xd) * f[-1]  # magnitude of the force opposing the motion
        assert np.all(np.diff(resist) > 0.0)
        slope = (LG.sigma_0 / LG.a0 + LG.sigma_b * abs(xd))
        np.testing.assert_allclose(np.diff(resist), slope * np.diff(volts), rtol=1e-9)


def test_sign_convention_push_apart():
    """Extending (stroke_rate > 0) the damper pulls its ends together: force < 0; the
    tension (thesis f) is -force; a steady damper dissipates: force * stroke_rate < 0."""
    xd = np.array([0.1, -0.1])
    s, f = run_constant("lugre", xd, 1.0, 500)
    assert f[-1, 0] < 0.0 < f[-1, 1]
    np.testing.assert_array_equal(s.tension, -s.force)
    assert np.all(f[-1] * xd < 0.0)
    sb, fb = run_constant("bouc_wen", xd, 1.0, 100)
    assert fb[-1, 0] < 0.0 < fb[-1, 1]


def test_force_scale_is_linear():
    """All force coefficients times k, a0 unchanged: the force scales by k, z does not."""
    half = P.with_scale(5.0)
    a = MRDamperSet("lugre", P, 3)
    b = MRDamperSet("lugre", half, 3)
    rng = np.random.default_rng(3)
    for _ in range(200):
        xd, v = rng.normal(0.0, 0.2, 3), rng.uniform(0.0, 2.0, 3)
        fa, fb = a.step(0.0, xd, v, DT).copy(), b.step(0.0, xd, v, DT)
        np.testing.assert_allclose(fb, 0.5 * fa, rtol=1e-12, atol=1e-9)
        np.testing.assert_array_equal(a.z, b.z)
    with pytest.raises(ValueError, match="force_scale"):
        P.with_scale(0.0)


# --- LuGre: internal state --------------------------------------------------------------


@pytest.mark.parametrize("use_kernel", [True, False])
def test_lugre_z_bounded_at_any_speed(use_kernel):
    """z_new is a convex combination of z and sign(x_dot) / a0: |z| <= 1 / a0 at a 1 ms step
    for speeds from 0.001 to 10 m/s in random order and sign."""
    rng = np.random.default_rng(7)
    n = 40
    s = MRDamperSet("lugre", P, n, use_kernel=use_kernel)
    zmax = 0.0
    for _ in range(1500):
        speed = 10.0 ** rng.uniform(-3.0, 1.0, n) * rng.choice([-1.0, 1.0], n)
        s.step(0.0, speed, rng.uniform(0.0, 2.0, n), DT)
        zmax = max(zmax, np.abs(s.z).max())
    assert zmax <= (1.0 + 1e-12) / LG.a0
    assert zmax > 0.999 / LG.a0  # the fast samples do saturate it


def test_lugre_z_equals_analytic_solution():
    """Constant x_dot from z0: z(t) = z_inf + (z0 - z_inf) exp(-a0 |x_dot| t), z_inf =
    sign(x_dot) / a0, at every sample; from z = 1 / a0, reversing to x_dot = -v."""
    xd = np.array([0.001, 0.02, 0.3, -0.05, -4.0, 0.0])
    s = MRDamperSet("lugre", P, xd.size)
    s.z[:] = z0 = np.array([0.0, 0.5, -1.0, 1.0, 0.3, 0.4]) / LG.a0
    for k in range(1, 301):
        s.step(0.0, xd, 0.0, DT)
        z_inf = np.sign(xd) / LG.a0
        expected = z_inf + (z0 - z_inf) * np.exp(-LG.a0 * np.abs(xd) * k * DT)
        np.testing.assert_allclose(s.z, expected, rtol=1e-11, atol=1e-18)
    # Small-rate limit: z += x_dot h, no cancellation (expm1).
    z1 = lugre.z_update(np.zeros(1), np.array([1e-12]), DT, LG.a0)
    assert z1[0] == pytest.approx(1e-15, rel=1e-9)


def test_lugre_exact_at_any_step():
    """With the inputs held, one step of h equals 100 steps of h / 100: z, lag, coil and
    energy are all advanced by exact solutions."""
    xd = np.array([0.05, -0.2, 1.5])
    v = np.array([0.5, 2.0, 1.2])
    a = MRDamperSet("lugre", P, 3)
    b = MRDamperSet("lugre", P, 3)
    a.z[:] = b.z[:] = np.array([-0.5, 0.7, 0.0]) / LG.a0
    fa = a.step(0.0, xd, v, 0.01).copy()
    for _ in range(100):
        fb = b.step(0.0, xd, v, 1e-4)
    for name in ("z", "voltage_applied", "current", "energy", "power"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-11, atol=1e-18)
    np.testing.assert_allclose(fa, fb, rtol=1e-11)


def test_lugre_hysteresis_loop():
    """Sinusoidal stroke x = X sin(w t), stroke rate the mean over each step (so the stroke
    is exact at the samples). Along a stroke of one sign z obeys dz/dx = sign - a0 z whatever
    the speed, so on the steady cycle z(-X) = -Z, z(+X) = Z with Z = tanh(a0 X) / a0, and on
    the extension branch z(x) = 1/a0 - (Z + 1/a0) exp(-a0 (x + X)). Two steps with the same
    stroke rate, before and after the velocity peak, then differ only in z:
    f_dec - f_acc = (sigma_a + sigma_0 v - sigma_1 a0 |x_dot|) (z_dec - z_acc) (eq. 2.6-2.7),
    bounded by 2 (sigma_a + sigma_0 v + sigma_1 a0 |x_dot|) / a0. At the reversals (x_dot ~ 0)
    the width is 2 (sigma_a + sigma_0 v) Z."""
    X, freq, v = 1e-3, 1.0, 2.0
    n_steps = 4000  # four cycles at 1 ms
    t = np.arange(n_steps + 1) * DT
    x = X * np.sin(2 * np.pi * freq * t)
    xd = np.diff(x) / DT
    s = MRDamperSet("lugre", P, 1)
    f, zs = np.empty(n_steps), np.empty(n_steps)
    for k in range(n_steps):
        f[k] = s.step(x[k], xd[k], v, DT)[0]
        zs[k] = s.z[0]
    Z = math.tanh(LG.a0 * X) / LG.a0

    def z_ext(xx):
        return 1.0 / LG.a0 - (Z + 1.0 / LG.a0) * math.exp(-LG.a0 * (xx + X))

    # Velocity peak at t = 4.0 s - 1 s = 3.0 s (x = 0 rising). Step k ends at t[k + 1].
    k_peak = 3000
    for j in (50, 120, 200):
        k_acc, k_dec = k_peak - j - 1, k_peak + j  # steps [t-j-1, t-j] and [t+j, t+j+1]
        assert xd[k_acc] == pytest.approx(xd[k_dec], rel=1e-9)
        za, zd = z_ext(x[k_acc + 1]), z_ext(x[k_dec + 1])
        assert zs[k_acc] == pytest.approx(za, rel=1e-6)
        assert zs[k_dec] == pytest.approx(zd, rel=1e-6)
        rate = abs(xd[k_acc])
        # force = -f: the decelerating branch resists more (z further along).
        diff = f[k_acc] - f[k_dec]
        expected = (LG.sigma_a + LG.sigma_0 * v - LG.sigma_1 * LG.a0 * rate) * (zd - za)
        assert diff == pytest.approx(expected, rel=1e-6)
        assert 0.0 < diff <= 2.0 * (LG.sigma_a + LG.sigma_0 * v + LG.sigma_1 * LG.a0 * rate) / LG.a0
    # Reversals: the step ending at the top (t = 3.25 s, decelerating) and the one starting
    # at the bottom (3.75 s, accelerating) have the same tiny stroke rate.
    k_top, k_bot = 3249, 3750
    assert xd[k_top] == pytest.approx(xd[k_bot], rel=1e-6)
    width = -(f[k_top] - f[k_bot])  # tension at the top minus tension at the bottom
    assert width == pytest.approx(2.0 * (LG.sigma_a + LG.sigma_0 * v) * Z, rel=2e-3)


# --- voltage: clipping and lag ----------------------------------------------------------


@pytest.mark.parametrize("model", ["lugre", "bouc_wen"])
def test_voltage_clipping_is_counted(model):
    """Commands outside [0, v_max] are clipped and counted per damper, never silently."""
    cmd = np.array([-1.0, 0.0, 1.0, 2.0, 3.0])
    s = MRDamperSet(model, P, 5, names=["a", "b", "c", "d", "e"])
    for _ in range(3):
        s.step(0.0, 0.1, cmd, DT)
    np.testing.assert_array_equal(s.voltage_command, [0.0, 0.0, 1.0, 2.0, 2.0])
    np.testing.assert_array_equal(s.clipped_count, [3, 0, 0, 0, 3])
    assert np.all(s.voltage_applied <= 2.0) and np.all(s.voltage_applied >= 0.0)
    with pytest.raises(ValueError, match="c: non-finite input"):
        s.step(0.0, 0.1, [0.0, 0.0, np.nan, 0.0, 0.0], DT)
    np.testing.assert_array_equal(s.clipped_count, [3, 0, 0, 0, 3])  # state untouched
    with pytest.raises(ValueError, match="dt"):
        s.step(0.0, 0.1, cmd, 0.0)
    s.reset()
    assert s.clipped_count.sum() == 0


@pytest.mark.parametrize("dt", [1e-4, 1e-3, 4e-3])
def test_voltage_lag_step_response(dt):
    """Eq. 3.3, 1 / (D s + 1) with D = 1 ms, discretised exactly: after a step to V at t = 0
    the applied voltage is V (1 - exp(-t / D)) at every sample, at any step size."""
    s = MRDamperSet("lugre", P, 2)
    k = np.arange(1, 41)
    got = np.empty((k.size, 2))
    for j in range(k.size):
        s.step(0.0, 0.05, [2.0, 5.0], dt)
        got[j] = s.voltage_applied
    expected = 2.0 * (1.0 - np.exp(-k * dt / 1e-3))
    np.testing.assert_allclose(got[:, 0], expected, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got[:, 1], expected, rtol=1e-12, atol=1e-15)  # 5 V clipped to 2
    # The force sees the lagged voltage.
    f = lugre.tension(LG, s.z, np.full(2, 0.05), s.voltage_applied)
    np.testing.assert_allclose(s.force, -f, rtol=1e-12)


def test_bouc_wen_filter_step_response():
    """Spencer's u_dot = -eta (u - v), exact: u = V (1 - exp(-eta t)) at the samples."""
    s = MRDamperSet("bouc_wen", P, 1)
    for k in range(1, 30):
        s.step(0.0, 0.0, 1.5, DT)
        assert s.voltage_applied[0] == pytest.approx(1.5 * (1.0 - math.exp(-BW.eta * k * DT)), rel=1e-12)


# --- Bouc-Wen ---------------------------------------------------------------------------


def test_bouc_wen_explicit_euler_would_fail():
    """The stiffness the implicit update handles: near saturation d z_dot / dz = -n (gamma +
    beta) |w| z_max, so explicit Euler's factor 1 + h dg/dz leaves [-1, 1] at 1 ms once
    |w| > 2 / (h n (gamma + beta) z_max) ~ 0.02 m/s."""
    w = 0.1
    rate = BW.n * (BW.gamma + BW.beta) * BW.z_max ** (BW.n - 1) * w
    assert 1.0 - DT * rate < -1.0
    z = np.array([0.9 * BW.z_max])
    z_imp = bouc_wen.z_implicit(BW, z, np.array([w]), DT)
    assert abs(z_imp[0]) <= BW.z_max
    z_exp = z + DT * bouc_wen.z_rate(BW, z, np.array([w]))
    assert abs(z_exp[0]) > BW.z_max  # overshoots the bound


def test_bouc_wen_stable_at_1ms():
    """At a 1 ms step and random stroke rates from 0.001 to 10 m/s the state stays bounded,
    |z| <= z_max = (A / (gamma + beta))^(1/n), and the force finite (the numpy reference
    does the same arithmetic: test_kernel_equals_numpy_reference)."""
    rng = np.random.default_rng(11)
    n = 12
    s = MRDamperSet("bouc_wen", P, n)
    x = np.zeros(n)
    for _ in range(300):
        xd = 10.0 ** rng.uniform(-3.0, 1.0, n) * rng.choice([-1.0, 1.0], n)
        xd *= np.where(np.abs(x) > 0.05, -np.sign(x) * np.sign(xd), 1.0)  # stay within 5 cm
        f = s.step(x, xd, rng.uniform(0.0, 2.0, n), DT)
        x += xd * DT
        assert np.all(np.isfinite(f))
        assert np.abs(s.z).max() <= BW.z_max * (1.0 + 1e-12)


def test_bouc_wen_accurate_at_1ms():
    """The sub-stepped implicit update at 1 ms matches 100 sub-steps of 10 us with the same
    held inputs (stroke 10 mm at 2 and 10 Hz, 2 V): rms within 0.5 %, peak within 5 %."""
    for freq in (2.0, 10.0):
        w, X = 2 * np.pi * freq, 0.01
        coarse = MRDamperSet("bouc_wen", P, 1)
        fine = MRDamperSet("bouc_wen", P, 1)
        fc, ff = [], []
        for k in range(int(1.0 / freq / DT)):
            x, xd = X * math.sin(w * k * DT), X * w * math.cos(w * k * DT)
            fc.append(coarse.step(x, xd, 2.0, DT)[0])
            for j in range(100):
                out = fine.step(x + xd * j * DT / 100, xd, 2.0, DT / 100)[0]
            ff.append(out)
        fc, ff = np.array(fc), np.array(ff)
        scale = np.abs(ff).max()
        assert np.sqrt(np.mean((fc - ff) ** 2)) < 0.005 * scale
        assert np.abs(fc - ff).max() < 0.05 * scale


def test_bouc_wen_hysteresis():
    """Force-velocity hysteresis of Spencer's model near zero velocity. With gamma = beta the
    z equation is linear while z unloads (z w < 0): z_dot = A w, w = x_dot - y_dot. Then
    dw/dt = (c1 / c) x_ddot - (alpha A + k0) / c w, c = c0 + c1, so w lags the acceleration,
    w -> (c1 / c) x_ddot c / (alpha A + k0), and F = c1 (x_dot - w) + k1 (x - x0). At the same
    x_dot near the top (decelerating, x = +X) and the bottom (accelerating, x = -X) of a
    sinusoid, x_ddot = -/+ X w^2 and the tensions differ by
    2 c1^2 X w^2 / (alpha A + k0) + 2 k1 X (= 572 + 100 N at 10 mm, 2 Hz, 2 V).
    The z-y time constant c / (alpha A) = 0.66 ms is below 1 ms: with the stroke rate held
    over each 1 ms step part of the width relaxes within the step, so the full width is
    checked at a 0.1 ms step and the 1 ms step must show a smaller, still clear loop."""
    X, freq, v = 0.01, 2.0, 2.0
    alpha, c1 = BW.alpha_a + BW.alpha_b * v, BW.c1a + BW.c1b * v
    expected = 2.0 * c1**2 * X * (2 * np.pi * freq) ** 2 / (alpha * BW.A + BW.k0) + 2 * BW.k1 * X
    widths = {}
    for dt in (1e-4, DT):
        n_steps = int(round(1.0 / freq / dt)) * 2  # two cycles
        t = np.arange(n_steps + 1) * dt
        x = X * np.sin(2 * np.pi * freq * t)
        xd = np.diff(x) / dt  # mean rate over each step: the stroke is exact at the samples
        s = MRDamperSet("bouc_wen", P, 1)
        tension = np.empty(n_steps)
        for k in range(n_steps):
            tension[k] = -s.step(x[k], xd[k], v, dt)[0]
            assert abs(s.z[0]) <= BW.z_max * (1.0 + 1e-12)
        te = t[1:]
        dec = (te > 0.55) & (te <= 0.625)  # second cycle, before the top
        acc = (te > 0.875) & (te < 0.95)  # after the bottom
        w = [np.interp(q, xd[dec][::-1], tension[dec][::-1]) - np.interp(q, xd[acc], tension[acc])
             for q in (0.0, 0.005)]  # fmt: skip
        widths[dt] = w
        # The loop dissipates: minus the work of the push-apart force over the last cycle.
        half = n_steps // 2
        assert np.sum(tension[half:] * np.diff(x)[half:]) > 0.0
    assert np.allclose(widths[1e-4], expected, rtol=0.2)
    assert all(0.2 * expected < w < expected for w in widths[DT])


# --- the plugin's C step ----------------------------------------------------------------


@pytest.mark.parametrize("model", ["lugre", "bouc_wen"])
def test_kernel_equals_numpy_reference(model):
    """The plugin's C step (monorail_mr_damper_step, the physics of monorail.mr_damper)
    repeats the numpy reference operation for operation, six dampers at a time."""
    rng = np.random.default_rng(5)
    n = 6
    a = MRDamperSet(model, P, n, use_kernel=True)
    b = MRDamperSet(model, P, n, use_kernel=False)
    x = np.zeros(n)
    for k in range(150):
        xd = rng.normal(0.0, 0.3, n) * (20.0 if k % 50 == 0 else 1.0)  # a few fast steps
        v = rng.uniform(-0.5, 2.5, n)  # includes clipped commands
        fa = a.step(x, xd, v, DT).copy()
        fb = b.step(x, xd, v, DT)
        np.testing.assert_allclose(fa, fb, rtol=1e-12, atol=1e-9)
        x += xd * DT
    for name in ("z", "y", "voltage_applied", "voltage_command", "current", "energy", "power"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(a.clipped_count, b.clipped_count)
    assert a.clipped_count.sum() > 0


# --- electrics --------------------------------------------------------------------------


@pytest.mark.parametrize("dt", [1e-4, 1e-3])
def test_energy_is_integral_of_power(dt):
    """Coil L di/dt = v - R i from i = 0 at constant v: P = v i = v^2 / R (1 - e^(-t/tau_e)),
    W = v^2 / R (t - tau_e (1 - e^(-t/tau_e))), tau_e = L / R; steady P = v^2 / R (eq. 5.1).
    A 3 V command is clipped to 2 V and draws 2 V's power."""
    cmd = np.array([1.5, 2.0, 0.0, 3.0])
    v = np.minimum(cmd, 2.0)
    s = MRDamperSet("lugre", P, 4)
    tau_e = L / R
    steps = int(round(0.03 / dt))
    power = np.empty((steps + 1, 4))
    power[0] = 0.0
    for k in range(1, steps + 1):
        s.step(0.0, 0.1, cmd, dt)
        power[k] = s.power
        t = k * dt
        np.testing.assert_allclose(s.power, v**2 / R * (1 - math.exp(-t / tau_e)), rtol=1e-12)
        np.testing.assert_allclose(
            s.energy, v**2 / R * (t - tau_e * (1 - math.exp(-t / tau_e))), rtol=1e-12, atol=1e-18
        )
    np.testing.assert_allclose(s.power, v**2 / R, rtol=1e-12)  # 30 tau_e: steady
    trapezoid = np.sum(0.5 * (power[1:] + power[:-1]), axis=0) * dt
    # Trapezoid error <= T dt^2 max|P''| / 12, P'' = v^2 / (R tau_e^2) at most.
    bound = 0.03 * dt**2 * (v**2 / (R * tau_e**2)) / 12.0 + 1e-15
    assert np.all(np.abs(trapezoid - s.energy) <= bound)
    assert s.energy[2] == 0.0


# --- controller helpers -----------------------------------------------------------------


def test_nominal_parameters_reproduce_force():
    """theta_1 = [sigma_a, sigma_0, sigma_1 a0], theta_2 = [sigma_1 + sigma_2, sigma_b]
    (eq. 2.11), and rho_1 theta_1 + rho_2 theta_2 (eq. 2.9) is the tension of eq. 2.6."""
    th1, th2 = nominal_parameters()
    np.testing.assert_allclose(th1, [1.0e5, 3.2e6, 32.1 * 1400.0], rtol=1e-14)
    np.testing.assert_allclose(th2, [32.1 + 11533.0, 3150.0], rtol=1e-14)
    s = MRDamperSet("lugre", P, 2)
    for a, b in zip(s.nominal_parameters(), (th1, th2)):
        np.testing.assert_array_equal(a, b)
    rng = np.random.default_rng(2)
    z, xd, v = rng.uniform(-1, 1, 50) / LG.a0, rng.normal(0, 0.3, 50), rng.uniform(0, 2, 50)
    rho1 = np.stack([z, v * z, -np.abs(xd) * z], axis=1)
    rho2 = np.stack([xd, xd * v], axis=1)
    np.testing.assert_allclose(rho1 @ th1 + rho2 @ th2, lugre.tension(LG, z, xd, v), rtol=1e-12)
    with pytest.raises(ValueError, match="LuGre"):
        MRDamperSet("bouc_wen", P, 2).nominal_parameters()


def test_desired_voltage_round_trip_and_clip():
    """Eq. 2.13 is affine in v, f = a + b v: v = (f - a) / b inverts it wherever the force is
    achievable with v in [0, 2]; beyond, the voltage is clipped to the nearer end and flagged."""
    rng = np.random.default_rng(4)
    n = 200
    z = rng.uniform(-1.0, 1.0, n) / LG.a0
    xd = rng.normal(0.0, 0.3, n)
    v = rng.uniform(0.0, 2.0, n)
    force = -lugre.tension(LG, z, xd, v)
    v_back, clipped = desired_voltage(force, xd, z)
    np.testing.assert_allclose(v_back, v, atol=1e-9)
    assert not clipped.any()
    # Beyond the range: 20 % above the 2 V force magnitude and 20 % beyond zero force.
    f0, f2 = -lugre.tension(LG, z, xd, 0.0), -lugre.tension(LG, z, xd, 2.0)
    lo, hi = np.minimum(f0, f2), np.maximum(f0, f2)
    span = hi - lo
    for target, end in ((hi + 0.2 * span, np.where(f2 > f0, 2.0, 0.0)),
                        (lo - 0.2 * span, np.where(f2 > f0, 0.0, 2.0))):  # fmt: skip
        vc, clipped = desired_voltage(target, xd, z)
        assert clipped.all()
        np.testing.assert_array_equal(vc, end)
    # No authority (x_dot = 0, z = 0): 0 V, flagged unless the force asked for is the 0 N there.
    vc, clipped = desired_voltage(np.array([0.0, 100.0]), np.zeros(2), np.zeros(2))
    np.testing.assert_array_equal(vc, [0.0, 0.0])
    np.testing.assert_array_equal(clipped, [False, True])
    # The set's method uses its own z by default.
    s, f = run_constant("lugre", np.full(3, 0.1), 1.3, 300)
    vs, cs = s.desired_voltage(f[-1], np.full(3, 0.1))
    np.testing.assert_allclose(vs, 1.3, rtol=1e-9)
    assert not cs.any()


def test_unknown_model_and_bad_shapes():
    """An unknown model lists the installed ones; a wrong input shape raises."""
    with pytest.raises(ValueError, match="lugre, bouc_wen"):
        MRDamperSet("bingham", P, 6)
    s = MRDamperSet("lugre", P, 6)
    with pytest.raises(ValueError, match=r"shape \(6,\)"):
        s.step(np.zeros(5), np.zeros(6), 0.0, DT)
