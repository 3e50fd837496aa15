"""BLF adaptive backstepping (controllers.blf, thesis Sec. 4.2): quarter car and vehicle."""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import fields

import numpy as np
import pytest
from conftest import ROOT, whole_r200
from scipy import signal

from monorail_sim.control import Design
from controllers.basic import Constant, Passive
from controllers.blf import (
    BLF,
    ESTIMATES,
    BLFParams,
    event_fractions,
    filter_rate,
    vehicle_loops,
)
from monorail_sim.dampers import load_params as load_damper_params
from monorail_sim.quarter_car.loop import run_quarter_car
from monorail_sim.quarter_car.params import load_quarter_car
from monorail_sim.quarter_car.road import iso8608_road
from monorail_sim.vehicle import names

QC = load_quarter_car()
DAMPER = load_damper_params().with_scale(1.0)  # the rig's damper, Table 2.1
SCALED = ("sigma_a", "sigma_0", "sigma_1", "sigma_2", "sigma_b")


def road(level: float, speed: float, duration: float = 20.0, seed: int = 1):
    """ISO 8608 road at the rig's 250 Hz (Sec. 5.1), the thesis road's band."""
    return iso8608_road(speed, duration, QC.sample_time, level,
                        band=(QC.road["band_low"], QC.road["band_high"]), seed=seed)


@pytest.fixture(scope="module")
def class_b():
    return road(64e-6, 10.0)  # ISO class B, 10 m/s (thesis Sec. 5.1)


@pytest.fixture(scope="module")
def class_c():
    return road(256e-6, 20.0)  # ISO class C, 20 m/s (Fig. 5.11-5.12)


@pytest.fixture(scope="module")
def blf_class_c(class_c):
    return run_quarter_car(BLF(BLFParams()), class_c)


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def test_defaults_are_table_5_5_with_units_and_sources():
    p = BLFParams()
    assert (p.kappa1, p.kappa2, p.K1, p.epsilon) == (800.0, 800.0, 100.0, 0.01)
    assert (p.m1, p.m2) == (0.0175, 0.005)  # 17.5 mm, 5 mm
    for f in fields(p):
        assert f.metadata["unit"] and f.metadata["source"].startswith(("thesis", "estimate:"))
    with pytest.raises(ValueError, match="m1: must be > 0 m"):
        BLFParams(m1=0.0)
    with pytest.raises(ValueError, match="gamma1: must be >= 0"):
        BLFParams(gamma1=-1.0)
    with pytest.raises(ValueError, match="unknown parameter.*kapa1"):
        BLF.from_config({"kapa1": 800})
    with pytest.raises(ValueError, match=r"BLF needs Design.vehicle"):
        BLF(BLFParams()).reset(Design(0.001, ("d",), 2.0, damper_params=DAMPER))


def test_filter_rate_dead_zone_and_growth():
    # eq. 4.15-4.16 by hand: h = eps inside |S| <= m1, eps + K1 ((|S| - m1) / m2)^2 outside
    p = BLFParams()
    assert filter_rate(0.0, 0.3, p) == (0.01, 0.0)
    assert filter_rate(-p.m1, 0.3, p) == (0.01, 0.0)
    h, hdot = filter_rate(p.m1 + p.m2, 0.1, p)
    assert h == pytest.approx(100.01) and hdot == pytest.approx(100 * 2 / 0.005 * 0.1)
    h, hdot = filter_rate(-(p.m1 + 2 * p.m2), 0.1, p)
    assert h == pytest.approx(400.01) and hdot == pytest.approx(-100 * 2 * 2 / 0.005 * 0.1)


def test_vehicle_loops_split_the_body_mass():
    from monorail_sim.control.design import vehicle_design
    from monorail_sim.vehicle.params import load_params

    design = vehicle_design(load_params(), DAMPER, "lugre", 15.0, 0.001, None)
    loops = {lp.name: lp for lp in vehicle_loops(design)}
    # by hand: 14220 kg, Lx1 = Lx2 = 4.8 m -> 7110 kg per bogie; a = b = 0.6 m -> 3555 kg
    assert loops["mr_front_vertical_R"].sprung_mass == pytest.approx(3555.0)
    assert loops["mr_rear_vertical_L"].sprung_mass == pytest.approx(3555.0)
    assert loops["mr_front_lateral"].sprung_mass == pytest.approx(7110.0)
    assert loops["mr_rear_vertical_R"].stiffness == 900e3  # K1
    assert loops["mr_rear_lateral"].stiffness == pytest.approx(980e3 + 2 * 150e3)  # K5 + 2 K6
    assert loops["mr_front_lateral"].accel_axis == 1  # y
    assert loops["mr_front_vertical_L"].accel_axis == 2  # z
    assert loops["mr_rear_lateral"].accel_row == 2  # accel_rear


def test_predictor_is_exact_when_the_design_is_the_plant():
    # Initial estimates = the plant's own parameters: the prediction error is zero (the z
    # observer and the damper model step exactly like the plant's), nothing moves.
    init = dict(QC.initial, blf={"sprung_mass": QC.sprung_mass, "suspension_stiffness":
                                 QC.suspension_stiffness, "suspension_damping":
                                 QC.suspension_damping})
    design = dataclasses.replace(QC, initial=init)
    r = run_quarter_car(BLF(BLFParams()), road(64e-6, 10.0, duration=5.0), design_params=design)
    for key, _ in ESTIMATES:
        x = r[f"controller/quarter_car/{key}"]
        assert np.allclose(x, x[0], rtol=1e-9, atol=1e-12), key


def _uncertain_plant():
    """10 % heavier (full load), damper 15 % weaker: thesis Sec. 5.3, Fig. 5.10."""
    plant = dataclasses.replace(QC, sprung_mass=1.1 * QC.sprung_mass,
                                unsprung_mass=1.1 * QC.unsprung_mass)
    lg = DAMPER.lugre
    weak = dataclasses.replace(lg, **{k: 0.85 * getattr(lg, k) for k in SCALED})
    return plant, dataclasses.replace(DAMPER, lugre=weak)


def _estimate_errors(r, plant, damper):
    """Relative errors of the identifiable per-mass estimates, over time."""
    m, lg = plant.sprung_mass, damper.lugre
    est = {k: r[f"controller/quarter_car/{k}"] for k, _ in ESTIMATES}
    pairs = {
        "k/m": (est["k_m"], plant.suspension_stiffness / m),
        "(c + sigma1 + sigma2)/m": (est["c_m"] + est["theta21_m"],
                                    (plant.suspension_damping + lg.sigma_1 + lg.sigma_2) / m),
        "sigma_a/m": (est["theta11_m"], lg.sigma_a / m),
        "sigma_0/m": (est["theta12_m"], lg.sigma_0 / m),
        "sigma_b/m": (est["theta22_m"], lg.sigma_b / m),
    }
    return {k: np.abs(x / true - 1.0) for k, (x, true) in pairs.items()}


def test_estimates_converge_with_mass_and_damper_errors(class_b):
    plant, damper = _uncertain_plant()
    r = run_quarter_car(BLF(BLFParams()), class_b, design_params=QC, plant_params=plant,
                        design_damper=DAMPER, plant_damper=damper)
    assert r.time[-1] == pytest.approx(20.0)
    for name, e in _estimate_errors(r, plant, damper).items():
        assert e[0] > 0.05, name  # they start wrong (6.5 % for k/m, 29 % for the rest)
        assert e[-1] <= 0.5 * e[0], f"{name}: {e[0]:.3f} -> {e[-1]:.3f}"


def test_without_excitation_the_estimates_stay_wrong():
    # the same check fails on a flat road: nothing to learn from
    plant, damper = _uncertain_plant()
    flat = road(64e-6, 10.0, duration=5.0)
    flat = dataclasses.replace(flat, height=0.0 * flat.height, rate=0.0 * flat.rate)
    r = run_quarter_car(BLF(BLFParams()), flat, design_params=QC, plant_params=plant,
                        design_damper=DAMPER, plant_damper=damper)
    for name, e in _estimate_errors(r, plant, damper).items():
        assert e[-1] == pytest.approx(e[0]), name


def test_peak_travel_below_passive_on_class_c(class_c, blf_class_c):
    # thesis Fig. 5.12: the barrier restricts suspension travel on poor roads
    passive = run_quarter_car(Passive(Passive.Params()), class_c)
    peak_blf = np.abs(blf_class_c["suspension/travel"]).max()
    peak_passive = np.abs(passive["suspension/travel"]).max()
    assert peak_blf < 0.95 * peak_passive, (peak_blf, peak_passive)


def test_peak_travel_below_qlf_on_class_c(class_c, blf_class_c):
    qlf = pytest.importorskip("controllers.qlf",
                              reason="MISSING MODULE controllers.qlf (QLF, thesis Sec. 4.1): "
                                     "blf vs qlf peak travel (Fig. 5.12) not checked")
    other = run_quarter_car(qlf.QLF(qlf.QLF.Params()), class_c)
    assert (np.abs(blf_class_c["suspension/travel"]).max()
            < np.abs(other["suspension/travel"]).max())


def test_comfort_ordering_of_table_5_2_on_class_b(class_b):
    # Table 5.2 (random stage, class B at 10 m/s): RMS x1'' of BLF below the thesis's
    # "passive", which is the damper held at 1.5 V (Sec. 5: "passive stands for the case
    # when the MR damper is supplied with constant 1.5 V").
    blf = run_quarter_car(BLF(BLFParams()), class_b)
    held = run_quarter_car(Constant(Constant.Params(1.5)), class_b)
    assert rms(blf["sprung/acceleration"]) < 0.8 * rms(held["sprung/acceleration"])
    # Against the project's passive (0 V) BLF wins at the body mode (Fig. 5.7), not in
    # the overall RMS (see the module report): the 0.5-2.5 Hz band power is halved.
    off = run_quarter_car(Passive(Passive.Params()), class_b)

    def body_band(r):
        f, P = signal.welch(r["sprung/acceleration"], fs=1 / QC.sample_time, nperseg=1024)
        band = (f >= 0.5) & (f <= 2.5)
        return np.sqrt(np.trapezoid(P[band], f[band]))

    assert body_band(blf) < 0.7 * body_band(off)


def test_event_fractions_match_a_count_from_the_record(blf_class_c):
    r, m1, v_max = blf_class_c, BLFParams().m1, DAMPER.v_max
    frac = event_fractions(r)["quarter_car"]
    assert 0.0 < frac["barrier_exceeded"] < 1.0 and 0.0 < frac["force_outside"] <= 1.0
    stroke = r["damper/quarter_car/stroke"]
    assert frac["barrier_exceeded"] == pytest.approx(np.mean(np.abs(stroke[1:]) >= m1))
    # per sample: counted when the voltage was clipped or the force had the wrong sign
    # (a push-apart force asked while the damper extends)
    flag = np.diff(r["controller/quarter_car/force_outside"])
    v = r["damper/quarter_car/voltage_command"][1:]
    wrong = r["controller/quarter_car/force_desired"][1:] * r["damper/quarter_car/velocity"][1:] > 0
    np.testing.assert_array_equal(flag == 1, (v <= 0.0) | (v >= v_max) | wrong)
    with pytest.raises(KeyError, match="not a BLF run"):
        event_fractions(run_quarter_car(Passive(Passive.Params()), road(64e-6, 10.0, 1.0)))


def test_voltages_within_range_and_states_logged(class_b, blf_class_c):
    plant, damper = _uncertain_plant()
    runs = [blf_class_c, run_quarter_car(BLF(BLFParams()), class_b, sample_rate=50.0,
                                         plant_params=plant, plant_damper=damper)]
    for r in runs:
        v = r["damper/quarter_car/voltage_command"]
        assert v.min() >= 0.0 and v.max() <= DAMPER.v_max
        assert v.max() == DAMPER.v_max and np.mean(v > 0) > 0.1  # it does use the range
        for key, unit in ESTIMATES:
            assert np.all(np.isfinite(r[f"controller/quarter_car/{key}"]))
            assert r.units[f"controller/quarter_car/{key}"] == unit
        assert np.ptp(r["controller/quarter_car/z_hat"]) > 0


def _vehicle(duration=None):
    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.scenario import load, override

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the thesis route breaks eq. 2.15, 2.18 (it warns)
        sc = load("scenarios/thesis_sec6_1_r200_passive.yaml")
        sc = override(sc, {"controller.name": "blf"})
    sim = CoSimulation(sc)
    return sim, sim.run(duration=duration)


def _check_vehicle(sim, r):
    assert r.status == "complete", r.message
    v_max = sim.damper_params.v_max
    for d in names.MR_DAMPERS:
        v, f = r[f"damper/{d}/voltage_command"], r[f"damper/{d}/force"]
        assert v.min() >= 0.0 and v.max() <= v_max and v.max() > 0.0, d
        assert np.all(np.isfinite(f)) and np.abs(f).max() < 20e3, d  # the x10 damper: 10 kN
        assert np.all(np.isfinite(r[f"controller/{d}/z_hat"]))
    fr = event_fractions(r)
    assert set(fr) == set(names.MR_DAMPERS)
    assert all(0.0 <= x[k] <= 1.0 for x in fr.values() for k in x)
    assert all(c == 0 for c in r.meta["voltage_clipped_samples"])  # never out of range


def test_runs_the_r200_route_on_the_full_vehicle():
    sim, r = _vehicle(duration=5.0)
    assert r.time[-1] == pytest.approx(5.0, abs=0.01)
    _check_vehicle(sim, r)


@pytest.fixture(scope="module")
def r200_blf():
    return whole_r200("blf")


def test_lowers_the_travel_and_the_lateral_motion_against_passive(r200_blf, r200_passive):
    """BLF keeps every damper's travel and the lateral motion below passive's.

    Its design regulates z1 = x1 - x3_bar under a barrier Lyapunov function on the
    suspension travel (thesis Sec. 4.2, eq. 4.13-4.22: "suspension rattle space usage ...
    should be restricted"), and the thesis shows it on the front bogie's lateral
    displacement (Sec. 6.1, Table 6.1) and the body's (Fig. 6.5). The whole Sec. 6.1
    R 200 m route (15 m/s, 5 % cant, ISO 8608 roughness, seed 1), default parameters,
    against the dampers at 0 V:

    - ``nsd_ptp`` (travel peak to peak over 25 mm) of every damper: front vertical R
      0.1483 against 0.1765 (-16.0 %), front lateral 0.2441 / 0.2553 (-4.4 %), front
      vertical L 0.1282 / 0.1525 (-15.9 %), rear vertical R 0.1941 / 0.2395 (-19.0 %), rear
      lateral 0.2404 / 0.2536 (-5.2 %), rear vertical L 0.1732 / 0.2032 (-14.7 %);
    - ``body_lateral_ptp`` 58.96 against 60.43 mm (-2.4 %);
    - ``front_bogie_lateral_ptp`` (Table 6.1) 62.93 against 63.21 mm: lower, by 0.44 %
      only;
    - the price (the thesis: "acceleration related dynamics are disregarded"):
      ``comfort_vertical_wk`` 0.04825 against 0.03710 m/s^2 (+30 %), not asserted.
    """
    ours, passive = r200_blf[0]["metrics"], r200_passive[0]["metrics"]
    for d in names.MR_DAMPERS:
        assert ours["nsd_ptp"][d] < 0.97 * passive["nsd_ptp"][d], d
    assert ours["body_lateral_ptp"] < 0.985 * passive["body_lateral_ptp"]
    assert ours["front_bogie_lateral_ptp"] < passive["front_bogie_lateral_ptp"]


@pytest.mark.slow
def test_runs_the_whole_r200_route():
    sim, r = _vehicle()
    assert r.time[-1] > 35.0  # 560 m at 15 m/s
    _check_vehicle(sim, r)
    # the lateral loops' z1 follows the quasi-static curving stroke, not the integrated
    # curving acceleration (1 Hz crossover)
    for d in ("mr_front_lateral", "mr_rear_lateral"):
        assert np.abs(r[f"controller/{d}/z1"]).max() < BLFParams().m1


def test_summary_reports_the_event_fractions(tmp_path):
    import json
    import warnings

    from monorail_sim.run import run_scenario
    from monorail_sim.scenario import load, override

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = override(load("scenarios/thesis_sec6_1_r200_passive.yaml"),
                      {"controller.name": "blf", "outputs.mcap": False, "outputs.rerun": False})
    _, summary = run_scenario(sc, tmp_path / "run", duration=1.0)
    written = json.loads((tmp_path / "run" / "summary.json").read_text())
    fractions = written["controller_report"]["event_fractions"]
    assert set(fractions) == {"mr_front_vertical_R", "mr_front_lateral", "mr_front_vertical_L",
                              "mr_rear_vertical_R", "mr_rear_lateral", "mr_rear_vertical_L"}
    for f in fractions.values():
        assert 0.0 <= f["barrier_exceeded"] <= 1.0 and 0.0 <= f["force_outside"] <= 1.0
    # one sample a millisecond through the settling and the recorded second
    assert written["controller_report"]["samples"] == round((sc.settle + 1.0) * 1000)


def test_internal_values_copy_the_named_states_in_order():
    """The loop logs BLF's 85 states each sample through internal_values, a copy into an
    array; it must hold exactly what internal_state names, in its order."""

    from monorail_sim import scenario as scenario_api
    from monorail_sim.full.cosim import CoSimulation

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = scenario_api.override(
            scenario_api.load(ROOT / "scenarios" / "thesis_sec6_1_r200_blf.yaml"),
            {"settle": 0.2})
        sim = CoSimulation(sc)
    for _ in range(200):
        sim.step()
    out = np.full(len(sim.control.states), np.nan)
    sim.controller.internal_values(out)
    state = sim.controller.internal_state()
    assert tuple(state) == sim.control.states
    np.testing.assert_array_equal(out, np.array(list(state.values())))
    assert out[-1] == state["samples"] > 0
