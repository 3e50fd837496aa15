"""H-infinity control (thesis chapter 3): design, cache, runs."""

from __future__ import annotations

import subprocess
import sys
import warnings

import control
import numpy as np
import pytest
from conftest import whole_r200

from controllers import hinf
from controllers import hinf_design as hd
from monorail_sim.control import Design, Measurements
from monorail_sim.reduced import ReducedModel

SKIP = "the H-infinity synthesis needs slycot: pip install monorail-sim[hinf]"
# a small design for the default suite: no washout states, 18 plant states (a few seconds)
QUICK = {"plant_order": 18, "washout": 0.0}
SCENARIO = "scenarios/thesis_sec6_1_r200_passive.yaml"


@pytest.fixture(scope="module")
def model():
    return ReducedModel.from_params(speed=15.0)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """One cache folder for the module, set by the environment.

    The 5 s run reuses the design the cache test makes.
    """
    root = tmp_path_factory.mktemp("cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MONORAIL_SIM_CACHE", str(root))
        yield root / "hinf"


@pytest.fixture
def slycot():
    return pytest.importorskip("slycot", reason=SKIP)


def quick_plant(model, case):
    inputs = hd.DesignInputs(case=case, **QUICK)
    G = hd.design_plant(model, inputs)
    return hd.generalised_plant(hd.reduce_plant(G, inputs.plant_order, case)[0], inputs)


def gain(tf, s):
    return complex(np.squeeze(tf(s)))


def test_weights_are_the_thesis_functions():
    w1, w2 = hd.weights(1), hd.weights(2)
    # W_p = 1 / (w_p^-1 printed in eq. 3.7 / 3.8): DC and high-frequency gains
    assert gain(w1["wp"][0], 0) == pytest.approx(1726.0 / 175.0)
    assert abs(gain(w1["wp"][0], 1e9j)) == pytest.approx(31.36, rel=1e-6)
    assert gain(w1["wp"][1], 0) == pytest.approx(7.115 / 0.164)
    assert gain(w1["wp"][2], 0) == pytest.approx(0.3009 / 2.82)
    for a, b in zip(w1["wp"], w2["wp"], strict=True):  # case 2 is case 1 / 10
        assert gain(b, 3j) == pytest.approx(gain(a, 3j) / 10.0)
    # W_u = 1 / w_u (eq. 3.9): 7.353 / 110.4 at DC, 1 / 0.08395 at high frequency
    assert gain(w1["wu"], 0) == pytest.approx(7.353 / 110.4)
    assert abs(gain(w1["wu"], 1e9j)) == pytest.approx(1.0 / 0.08395, rel=1e-5)
    # w_n (eq. 3.6): 1e-3 at low and 0.1 at high frequency
    assert gain(w1["wn"], 0) == pytest.approx(1e-3)
    assert abs(gain(w1["wn"], 1e9j)) == pytest.approx(0.1, rel=1e-6)
    # W_m: eq. 3.5's DC gain, and never below eq. 3.5 nor more than 3 % above it
    assert gain(w1["wm"], 0) == pytest.approx(4.92e6 / 2.345e7)
    eq35 = control.tf(hd.WM_NUM, hd.WM_DEN)
    s = 1j * np.logspace(-1, 6, 200)
    ratio = np.abs(w1["wm"](s)) / np.abs(eq35(s))
    assert ratio.min() >= 1.0 - 1e-9 and ratio.max() <= 1.03


def test_tension_reaches_the_accelerometers_by_newton(model):
    # D of the design plant: a unit tension's instantaneous specific force at each site
    p = model.params
    G = hd.vehicle_plant(model, hd.DesignInputs())
    row = {name: i for i, name in enumerate(G.output_labels)}
    m, Ixx, Iyy, Izz = p.body.mass, p.body.Ixx, p.body.Iyy, p.body.Izz
    g = p.geometry
    z_site = g.floor_height - g.body_cog_height
    # front right vertical damper: -1 N on the body at (Lx1, -a): pitch Lx1 / Iyy
    for site, x in (("accel_front", g.Lx1), ("accel_centre", 0.0), ("accel_rear", -g.Lx2)):
        expected = -1.0 / m - x * g.Lx1 / Iyy
        assert G.D[row[f"{site}/z"], 0] == pytest.approx(expected, rel=1e-9)
        # front lateral damper: -1 N laterally at (Lx1, 0, -Lz1): yaw -Lx1 / Izz, roll
        # -Lz1 / Ixx; a site at (x, 0, z_site) reads y'' + x psi'' - z_site phi''
        expected = -1.0 / m - x * g.Lx1 / Izz + z_site * g.Lz1 / Ixx
        assert G.D[row[f"{site}/y"], 1] == pytest.approx(expected, rel=1e-9)
    # the performance outputs: body COG vertical acceleration from the tension
    assert G.D[row["car_body/vertical_accel"], 0] == pytest.approx(-1.0 / m, rel=1e-9)
    assert G.D[row["car_body/yaw_rate"], 0] == 0.0


def degenerate(P, what):
    A, B, C, D = hd.abcd(P)
    nw = B.shape[1] - 6
    if what == "D12":  # the first control reaches no performance output directly
        D = D.copy()
        D[:15, nw] = 0.0
    elif what == "D12-ill":  # ... or only at 1e-13 of the others
        D = D.copy()
        D[:15, nw] *= 1e-13
    elif what == "D21":  # the first measurement has no noise feedthrough
        D = D.copy()
        D[15, :nw] = 0.0
    elif what == "stabilizable":  # an unstable mode the controls cannot reach
        n = A.shape[0]
        A = np.block([[A, np.zeros((n, 1))], [np.zeros((1, n)), np.ones((1, 1))]])
        B = np.vstack([B, np.r_[np.ones(nw), np.zeros(6)][None, :]])
        C = np.hstack([C, np.ones((C.shape[0], 1))])
    return control.ss(A, B, C, D)


@pytest.mark.parametrize("what, match", [("D12", "D12 .* full column rank 6, has rank 5"),
                                         ("D12-ill", r"D12 .*\(singular value ratio 1.00e-13\)"),
                                         ("D21", "D21 .* full row rank 18, has rank 17"),
                                         ("stabilizable", "not stabilizable")])
def test_degenerate_plant_is_refused_before_slycot(monkeypatch, what, match):
    # the thesis's weights around a small stable stand-in for the vehicle (4 states)
    rng = np.random.default_rng(1)
    A = -np.diag([1.0, 2.0, 3.0, 4.0]) + 0.1 * rng.standard_normal((4, 4))
    G = control.ss(A, rng.standard_normal((4, 15)), rng.standard_normal((21, 4)),
                   np.zeros((21, 15)))
    inputs = hd.DesignInputs(washout=0.0, uncertainty_scale=1.0)
    P, nmeas, ncon = hd.generalised_plant(G, inputs)
    checks = hd.check_plant(P, nmeas, ncon)  # the sound plant passes
    assert checks["rank_D12"] == 6 and checks["rank_D21"] == 18 and checks["states"] == 52

    def no_slycot(*args, **kwargs):
        raise AssertionError("SLICOT was called")

    monkeypatch.setattr(hd, "_run_worker", no_slycot)
    with pytest.raises(hd.PlantError, match=match):
        hd.synthesize(degenerate(P, what), nmeas, ncon)


@pytest.mark.parametrize("case", [1, 2])
def test_synthesis_gives_a_stable_loop_and_finite_gamma(model, slycot, case):
    P, nmeas, ncon = quick_plant(model, case)
    r = hd.synthesize(P, nmeas, ncon, timeout=120.0)
    assert np.isfinite(r["gamma"]) and r["gamma_opt"] <= r["gamma"]
    assert r["norm"] <= r["gamma"] * (1 + hd.GTOL)
    assert r["wall"] < 120.0 and min(r["rcond"]) >= hd.RCOND_MIN
    assert r["checks"]["rank_D12"] == 6 and r["checks"]["rank_D21"] == 18
    # our own closed loop (u = K y) agrees: stable, and its norm is the verified one
    Acl, Bcl, Ccl, Dcl = hd.lft(P, (r["Ak"], r["Bk"], r["Ck"], r["Dk"]), nmeas, ncon)
    assert np.linalg.eigvals(Acl).real.max() < -hd.STABLE_TOL
    assert control.linfnorm(control.ss(Acl, Bcl, Ccl, Dcl))[0] == pytest.approx(r["norm"],
                                                                                 rel=1e-3)


def test_timeout_kills_the_worker(model, slycot, monkeypatch):
    P, nmeas, ncon = quick_plant(model, 2)
    started = []

    class Recorded(subprocess.Popen):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            started.append(self)

    monkeypatch.setattr(hd.subprocess, "Popen", Recorded)
    with pytest.raises(hd.SynthesisTimeout, match="did not finish within 0.05 s"):
        hd.synthesize(P, nmeas, ncon, timeout=0.05)
    assert len(started) == 1 and started[0].returncode is not None  # killed and reaped


def test_second_design_comes_from_the_cache(model, slycot, cache, monkeypatch):
    inputs = hd.DesignInputs(case=2, **QUICK)
    first = hinf.design_for(model, inputs, timeout=120.0)
    assert not first.cached and first.path.parent == cache and first.path.is_file()
    assert first.report["plant_order"] == 18 and first.report["vehicle_order"] == 39
    assert all(v < 0 for v in first.report["unreduced_max_re"].values())
    def no_synthesis(*args, **kwargs):
        raise AssertionError("the second design must come from the cache")

    monkeypatch.setattr(hd, "synthesize", no_synthesis)
    second = hinf.design_for(model, inputs, timeout=120.0)
    assert second.cached and second.report["cached"]
    np.testing.assert_array_equal(second.Ak, first.Ak)
    assert second.gamma == first.gamma
    # another weight case is another design
    other = hinf.cache_key(model, hd.DesignInputs(case=1, **QUICK))
    assert other != first.path.stem == hinf.cache_key(model, inputs)


def test_cache_folder(monkeypatch, tmp_path):
    monkeypatch.delenv("MONORAIL_SIM_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert hinf.cache_dir() == tmp_path / "xdg" / "monorail-sim" / "hinf"
    monkeypatch.setenv("MONORAIL_SIM_CACHE", str(tmp_path / "env"))
    assert hinf.cache_dir() == tmp_path / "env" / "hinf"
    assert hinf.cache_dir(tmp_path / "mine") == tmp_path / "mine"


def test_quarter_car_is_refused():
    controller = hinf.HInfinity.from_config({})
    design = Design(sample_time=1e-3, damper_names=("damper",), v_max=2.0,
                    plant="quarter_car", quarter_car=object())
    with pytest.raises(ValueError, match="reduced 15-DOF model"):
        controller.reset(design)


def test_missing_slycot_names_the_extra(model, tmp_path, monkeypatch):
    monkeypatch.setenv("MONORAIL_SIM_CACHE", str(tmp_path))  # an empty cache
    monkeypatch.setitem(sys.modules, "slycot", None)  # import slycot -> ImportError
    design = Design(sample_time=1e-3, damper_names=tuple(f"d{i}" for i in range(6)),
                    v_max=2.0, reduced_model=lambda: model)
    with pytest.raises(ImportError, match=r"pip install monorail-sim\[hinf\]"):
        hinf.HInfinity.from_config(QUICK).reset(design)


@pytest.mark.parametrize("params, match", [({"case": 3}, "case"),
                                           ({"discretization": "euler"}, "discretization"),
                                           ({"timeout": 0}, "timeout"),
                                           ({"plant_order": 1}, "plant_order"),
                                           ({"performance_scale": -1.0}, "performance_scale"),
                                           ({"gamma": 1.0}, "unknown parameter")])
def test_bad_parameters(params, match):
    with pytest.raises(ValueError, match=match):
        hinf.HInfinity.from_config(params)


def test_measurement_vector_removes_gravity():
    accel = np.array([[0.1, 0.2, 9.91], [0.0, -0.3, 9.81], [0.5, 0.4, 9.71]])
    meas = Measurements(t=0.0, accel=accel, stroke=np.arange(6.0), stroke_rate=-np.arange(6.0))
    y = hinf.HInfinity.measurement_vector(meas)
    assert y.shape == (len(hd.MEASUREMENTS),)
    np.testing.assert_allclose(y[:6], [0.2, 0.1, -0.3, 0.0, 0.4, -0.1], atol=1e-12)
    np.testing.assert_array_equal(y[6:12], np.arange(6.0))
    np.testing.assert_array_equal(y[12:], -np.arange(6.0))


def run_r200(params, duration):
    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.scenario import load, override

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the thesis route breaks eq. 2.15 / 2.18 (warns)
        scenario = override(load(SCENARIO), {"controller.name": "hinf"})
        if params:
            scenario = override(scenario, {"controller.params": params})
    sim = CoSimulation(scenario)
    return sim, sim.run(duration=duration)


def check_run(sim, r):
    v_max = sim.damper_params.v_max
    for d in sim.control.design.damper_names:
        v = r[f"damper/{d}/voltage_command"]
        assert v.min() >= 0.0 and v.max() <= v_max
        assert np.all(np.isfinite(r[f"damper/{d}/force"]))
        assert np.all(np.isfinite(r[f"controller/tension_demand/{d}"]))
    assert r.meta["voltage_clipped_samples"] == [0] * 6  # never asked for more than V_max
    np.testing.assert_array_equal(r["controller/gamma"], sim.controller.result.gamma)
    total = r["controller/clipped_total"]
    assert np.all(np.diff(total) >= 0) and total[-1] > 0
    assert r.units["controller/tension_demand/mr_front_lateral"] == "N"
    assert sim.controller.sampled_radius < 1.0


def test_r200_route_for_5_s(root, monkeypatch, cache, slycot):
    monkeypatch.chdir(root)
    sim, r = run_r200(QUICK, 5.0)
    check_run(sim, r)
    assert r.time[-1] == pytest.approx(5.0, abs=2e-3)


@pytest.mark.slow
@pytest.mark.parametrize("case", [1, 2])
def test_default_design_passes_its_checks(model, slycot, cache, case):
    d = hinf.design_for(model, hd.DesignInputs(case=case), timeout=300.0)
    rep = d.report
    assert np.isfinite(d.gamma) and rep["reduction_bound"] <= hd.REDUCTION_TOL
    assert rep["vehicle_order"] == 57 and rep["generalised_order"] == rep["plant_order"] + 48
    assert all(v < 0 for v in rep["unreduced_max_re"].values())
    assert rep["synthesis_seconds"] < 300.0


def test_effect_against_passive_on_the_r200_route(cache, slycot, r200_passive):
    """H-infinity calms the body's yaw but not its vertical acceleration, against passive.

    Its design minimises the weighted body vertical acceleration, lateral acceleration and
    yaw rate (thesis eq. 3.7, case 1: ``controllers/hinf_design.py``, output z). The whole
    Sec. 6.1 R 200 m route (15 m/s, 5 % cant, ISO 8608 roughness, seed 1), the default
    design, against the dampers at 0 V:

    - yaw rate (d/dt of ``car_body/yaw``), RMS about its mean: 0.5628 against 0.6150
      mrad/s (-8.5 %);
    - lateral: ``body_lateral_accel_rms`` 0.4859 against 0.4875 m/s^2 (-0.33 %; the
      quasi-static curving part dominates it), ``comfort_lateral_wd`` 0.02153 against
      0.02103 m/s^2 (+2.3 %): not asserted;
    - vertical, the design goal NOT reached: ``body_vertical_accel_rms`` 0.07589 against
      0.07317 m/s^2 (+3.7 %), ``comfort_vertical_wk`` 0.04608 against 0.03710 m/s^2
      (+24 %; seed 2: 0.04489 against 0.03710, +21 %), asserted as measured.
    """
    (summary, body), (passive_summary, passive_body) = whole_r200("hinf"), r200_passive

    def yaw_rate_rms(b):
        rate = np.gradient(b["car_body/yaw"], 1e-3)  # recorded at the 1 ms physics step
        return np.std(rate)

    assert yaw_rate_rms(body) < 0.95 * yaw_rate_rms(passive_body)
    ours, passive = summary["metrics"], passive_summary["metrics"]
    assert ours["body_vertical_accel_rms"] > passive["body_vertical_accel_rms"]
    assert ours["comfort_vertical_wk"] > 1.1 * passive["comfort_vertical_wk"]


@pytest.mark.slow
def test_r200_whole_route(root, monkeypatch, cache, slycot):
    monkeypatch.chdir(root)
    sim, r = run_r200({}, None)
    check_run(sim, r)
