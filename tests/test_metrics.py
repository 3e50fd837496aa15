"""Metrics: ISO 2631-1 weightings, statistics, regions, unbalanced acceleration, models."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import signal

import monorail_sim.metrics as metrics
from monorail_sim.metrics import comfort_series, compute_metrics, iso2631, stats
from monorail_sim.metrics.reference import METRICS, metrics_reference
from monorail_sim.quarter_car.params import load_quarter_car
from monorail_sim.result import RunResult
from monorail_sim.track.alignment import Alignment

G = 9.81  # the model's gravity (monorail_sim.vehicle.mjcf.GRAVITY, mjcf option)
FREQS = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5)
# ISO 2631-1:1997 Table 3 (band-limited weighting factors, x 1000 in the standard). The brief
# remembered W_k 4 Hz 1.024, 16 Hz 0.624, 31.5 Hz 0.323 and W_d 8 Hz 0.258, 31.5 Hz 0.0626;
# the standard's own transfer function (Annex A) gives 0.967, 0.768, 0.405, 0.253, 0.0632,
# which are the tabulated values; the formula is trusted.
TABLE3 = {
    "Wk": (0.418, 0.482, 0.531, 0.967, 1.036, 0.768, 0.405),
    "Wd": (0.853, 1.011, 0.890, 0.512, 0.253, 0.125, 0.0632),
}


def _run(time, channels, meta=None) -> RunResult:
    time = np.asarray(time, dtype=float)
    chans = {k: np.broadcast_to(np.asarray(v, dtype=float), time.shape).copy()
             for k, v in channels.items()}
    return RunResult(time, chans, {k: "-" for k in chans}, dict(meta or {"model": "full"}))


def _segments(*specs):
    out = []
    for spec in specs:
        kind, length, *rest = spec
        seg = SimpleNamespace(type=kind, length=length)
        if kind == "circular":
            seg.radius, seg.cant, seg.hand = rest
        out.append(seg)
    return out


# ---------------------------------------------------------------- ISO 2631-1 weightings


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_weighting_magnitude_matches_iso2631_table3(name):
    analogue = np.abs(iso2631.response(name, FREQS))
    np.testing.assert_allclose(analogue, TABLE3[name], rtol=0.02)
    _, h = signal.sosfreqz(iso2631.digital_sos(name, 1000.0), worN=np.array(FREQS), fs=1000.0)
    np.testing.assert_allclose(np.abs(h), TABLE3[name], rtol=0.02)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_prewarped_sections_keep_the_analogue_magnitude(name):
    # every corner prewarped at its own frequency: within 0.3 % up to 31.5 Hz at 1 kHz
    _, h = signal.sosfreqz(iso2631.digital_sos(name, 1000.0), worN=np.array(FREQS), fs=1000.0)
    np.testing.assert_allclose(np.abs(h), np.abs(iso2631.response(name, FREQS)), rtol=3e-3)


def test_upward_step_and_band_limits_of_wk():
    # DC gain of the step (w5/w6)^2 = (2.37/3.35)^2, high-frequency gain 1: between the
    # band limits W_k is flat at 0.5 well below 2.37 Hz (times the high-pass)
    f = 1.0
    hp = 1.0 / math.sqrt(1.0 + (0.4 / f) ** 4)
    expected = hp * (2.37 / 3.35) ** 2
    assert abs(iso2631.response("Wk", [0.01])[0]) < 1e-3  # high-pass: ~ (0.01/0.4)^2
    assert abs(iso2631.response("Wk", [f])[0]) == pytest.approx(expected, rel=0.05)


def test_weighted_sinusoid_has_the_weighted_rms():
    fs, f, amplitude = 1000.0, 4.0, 0.7
    t = np.arange(int(12 * fs)) / fs
    a_w = iso2631.weight(amplitude * np.sin(2 * np.pi * f * t), fs, "Wk")
    steady = a_w[t >= 4.0]  # 8 s, 32 whole periods, after the 0.4 Hz high-pass settles
    expected = abs(iso2631.response("Wk", [f])[0]) * amplitude / math.sqrt(2)
    assert stats.rms(steady) == pytest.approx(expected, rel=1e-3)


def test_weighting_of_a_constant_is_zero_from_the_start():
    y = iso2631.weight(np.full(2000, 3.0), 1000.0, "Wd")
    assert np.max(np.abs(y)) < 1e-9


def test_low_pass_left_out_below_200_hz_and_bad_rates_raise():
    assert iso2631.digital_sos("Wk", 1000.0).shape == (4, 6)
    assert iso2631.digital_sos("Wk", 150.0).shape == (3, 6)  # f2 = 100 Hz above Nyquist
    with pytest.raises(ValueError, match="above Nyquist"):
        iso2631.digital_sos("Wk", 5.0)  # the 3.35 Hz step section above 2.5 Hz
    with pytest.raises(ValueError, match="weighting"):
        iso2631.response("Wz", [1.0])


# ---------------------------------------------------------------- statistics


def test_sinusoid_rms_and_ptp_are_analytic():
    fs, f, amp = 1000.0, 2.0, 0.3
    t = np.arange(int(5 * fs)) / fs  # 10 whole periods; the peaks fall on samples
    s = 10.0 * t
    x = amp * np.sin(2 * np.pi * f * t)
    r = _run(t, {"car_body/station": s, "car_body/accel_centre/track_y": x,
                 "car_body/accel_centre/track_z": G + x,
                 "car_body/accel_front/y": x, "car_body/accel_rear/y": -x,
                 "car_body/roll": x / 100.0, "car_body/lateral": x})
    m = compute_metrics(r)
    root2 = math.sqrt(2.0)
    assert m["body_lateral_accel_rms"] == pytest.approx(amp / root2, rel=1e-12)
    assert m["body_lateral_accel_ptp"] == pytest.approx(2 * amp, rel=1e-12)
    assert m["body_vertical_accel_rms"] == pytest.approx(amp / root2, rel=1e-9)
    assert m["body_vertical_accel_ptp"] == pytest.approx(2 * amp, rel=1e-9)
    assert m["body_lateral_ptp"] == pytest.approx(2 * amp, rel=1e-12)
    # yaw: front and rear 9.6 m apart (Lx1 + Lx2) in antiphase
    assert m["body_yaw_accel_rms"] == pytest.approx(2 * amp / 9.6 / root2, rel=1e-12)
    assert m["body_yaw_accel_ptp"] == pytest.approx(4 * amp / 9.6, rel=1e-12)
    # roll: second derivative of (amp/100) sin(w t), amplitude (amp/100) w^2
    w2 = (2 * np.pi * f) ** 2
    assert m["body_roll_accel_rms"] == pytest.approx(amp / 100 * w2 / root2, rel=2e-3)
    assert m["body_roll_accel_ptp"] == pytest.approx(2 * amp / 100 * w2, rel=2e-3)
    assert m["body_roll_ptp"] == pytest.approx(2 * amp / 100, rel=1e-12)
    # the comfort value of a 2 Hz lateral sine, after the filter settles
    a_w = comfort_series(r)["comfort_lateral_weighted"]
    expected = abs(iso2631.response("Wd", [f])[0]) * amp / root2
    assert stats.rms(a_w[t >= 3.0]) == pytest.approx(expected, rel=2e-3)


def test_running_rms_of_a_step():
    fs = 100.0
    x = np.concatenate([np.zeros(200), np.ones(300)])  # 0 for 2 s, then 1
    run = stats.running_rms(x, fs, tau=1.0)
    assert run[199] == 0.0
    assert run[249] == pytest.approx(math.sqrt(0.5))  # half of the last second is 1
    assert run[-1] == pytest.approx(1.0)
    starts, blocks = stats.block_rms(np.arange(500) / fs, x, 1.0)
    np.testing.assert_allclose(starts, [0, 1, 2, 3, 4])
    np.testing.assert_allclose(blocks, [0, 0, 1, 1, 1])


def test_integral_counts_intervals_inside_the_mask():
    t = np.arange(11) * 0.1
    mask = (t > 0.25) & (t < 0.75)  # samples 0.3 .. 0.7: four intervals
    assert stats.integrate(t, np.full(11, 5.0), mask) == pytest.approx(5.0 * 0.4)


def test_filters_need_uniform_sampling():
    t = np.concatenate([np.arange(100) * 0.001, 0.2 + np.arange(100) * 0.001])
    r = _run(t, {"car_body/accel_centre/track_y": np.sin(t)})
    with pytest.raises(ValueError, match="uniform"):
        compute_metrics(r)


# ---------------------------------------------------------------- regions


@pytest.fixture(scope="module")
def route():
    """Straight 100, transition 50, circle 100 (R 500 m, 5 %, right), transition 50,
    straight 100 m; driven at 10 m/s, sampled at 100 Hz, with 2 s before station 0."""
    alignment = Alignment.from_segments(_segments(
        ("straight", 100.0), ("transition", 50.0), ("circular", 100.0, 500.0, 0.05, "right"),
        ("transition", 50.0), ("straight", 100.0)))
    fs, v = 100.0, 10.0
    t = np.arange(int(42 * fs) + 1) / fs
    s = v * (t - 2.0)  # stations -20 .. 400 m
    joints = [s < 0, s < 100, s < 150, s < 250, s < 300]
    amplitude = np.select(joints, [5.0, 0.1, 0.2, 0.4, 0.2], default=0.1)
    level = np.select(joints, [9.0, 0, 1, 2, 1], default=0)
    x = amplitude * np.sin(2 * np.pi * 1.0 * t)
    power = np.where(s < 0, 100.0, 3.0)
    r = _run(t, {"car_body/station": s, "car_body/accel_centre/track_y": x,
                 "car_body/lateral": level, "damper/mr_front_lateral/stroke": level * 1e-3,
                 "damper/mr_front_lateral/power": power, "speed": v})
    return SimpleNamespace(result=r, alignment=alignment, guideway=SimpleNamespace(
        alignment=alignment), t=t, s=s)


def test_a_region_uses_only_its_samples(route):
    r, g = route.result, route.guideway
    circle = compute_metrics(r, g, region="circular")
    # the circle holds stations [150, 250): 10 s, 10 whole periods of amplitude 0.4
    assert circle["body_lateral_accel_rms"] == pytest.approx(0.4 / math.sqrt(2), rel=1e-9)
    assert circle["body_lateral_ptp"] == 0.0
    assert circle["suspension_travel_ptp"]["mr_front_lateral"] == 0.0
    transition = compute_metrics(r, g, region="transition")
    assert transition["body_lateral_accel_rms"] == pytest.approx(0.2 / math.sqrt(2), rel=1e-9)
    straight = compute_metrics(r, g, region="straight")
    # 1000 + 501 samples (the route's end belongs to the last straight), amplitude 0.1;
    # the samples before station 0 (amplitude 5, level 9) are in no region
    assert straight["body_lateral_accel_rms"] == pytest.approx(0.1 / math.sqrt(2), rel=1e-3)
    assert straight["body_lateral_ptp"] == 0.0
    ranged = compute_metrics(r, g, region=(160.0, 240.0))
    assert ranged["body_lateral_accel_ptp"] == pytest.approx(0.8, rel=1e-9)
    whole = compute_metrics(r, g)
    assert whole["body_lateral_ptp"] == 9.0
    assert whole["body_lateral_accel_ptp"] == pytest.approx(10.0, rel=1e-9)


def test_a_filtered_metric_filters_the_whole_run_then_samples_the_region(route):
    r, g = route.result, route.guideway
    mask = metrics.region_mask(r, g, "circular")
    a_w = iso2631.weight(r["car_body/accel_centre/track_y"], 100.0, "Wd")
    m = compute_metrics(r, g, region="circular")
    assert m["comfort_lateral_wd"] == pytest.approx(stats.rms(a_w[mask]), rel=1e-12)
    # not the same as filtering the region's samples alone (the filter start-up differs)
    alone = stats.rms(iso2631.weight(r["car_body/accel_centre/track_y"][mask], 100.0, "Wd"))
    assert abs(alone - m["comfort_lateral_wd"]) > 1e-4


def test_energy_integrates_the_region(route):
    r, g = route.result, route.guideway
    m = compute_metrics(r, g, region=(100.0, 150.0))
    # stations 100 .. 150 m at 10 m/s: 5 s at 3 W
    assert m["damper_energy_j"]["mr_front_lateral"] == pytest.approx(15.0, rel=1e-9)


def test_bad_regions_raise(route):
    r, g = route.result, route.guideway
    with pytest.raises(ValueError, match="one of"):
        compute_metrics(r, g, region="spiral")
    with pytest.raises(ValueError, match="guideway"):
        compute_metrics(r, None, region="circular")
    with pytest.raises(ValueError, match="no sample"):
        compute_metrics(r, g, region=(1000.0, 1100.0))
    with pytest.raises(ValueError, match="s_start < s_end"):
        compute_metrics(r, g, region=(150.0, 100.0))


# ---------------------------------------------------------------- unbalanced acceleration


@pytest.mark.parametrize("hand", ["left", "right"])
def test_unbalanced_acceleration_on_a_steady_circle(hand):
    radius, cant, v = 300.0, 0.06, 20.0
    alignment = Alignment.from_segments(_segments(("circular", 400.0, radius, cant, hand)))
    t = np.arange(1001) * 0.01
    r = _run(t, {"car_body/station": 50.0 + v * t, "speed": v})
    m = compute_metrics(r, SimpleNamespace(alignment=alignment))
    th = math.atan(cant)
    expected = v**2 / radius * math.cos(th) - G * math.sin(th)
    assert m["unbalanced_accel_peak"] == pytest.approx(expected, rel=1e-9)
    # without the guideway it is absent, not zero
    assert "unbalanced_accel_peak" not in compute_metrics(r)


# ---------------------------------------------------------------- tires


def test_tire_metrics_from_known_channels():
    fs = 1000.0
    t = np.arange(1000) / fs
    fn_stab = np.where((t >= 0.2) & (t < 0.45), 0.0, 9750.0)  # 250 samples without load
    fz = 33000.0 + 3300.0 * np.sin(2 * np.pi * 5.0 * t)
    slip = 0.01 * np.sin(2 * np.pi * 2.0 * t) - 0.02 * (t > 0.9)
    r = _run(t, {"tire/bogie_front/stab_L/normal_force": fn_stab,
                 "tire/bogie_front/stab_L/deflection": 0.03 - 0.03 * (fn_stab == 0),
                 "tire/bogie_front/run_FL/normal_force": fz,
                 "tire/bogie_front/run_FL/slip_angle": slip})
    m = compute_metrics(r)
    assert m["stab_tire_contact_loss_s"] == {"bogie_front/stab_L": pytest.approx(0.25)}
    assert m["stab_tire_min_deflection"] == {"bogie_front/stab_L": 0.0}
    assert m["running_tire_vertical_force_peak"]["bogie_front/run_FL"] == pytest.approx(
        36300.0, rel=1e-9)
    assert m["running_tire_slip_angle_peak"]["bogie_front/run_FL"] == pytest.approx(
        0.02 + 0.01 * abs(min(np.sin(2 * np.pi * 2.0 * t[t > 0.9]))), rel=1e-9)
    # 5 whole periods: std 3300 / sqrt(2) over the mean 33000
    assert m["dlc"]["bogie_front/run_FL"] == pytest.approx(0.1 / math.sqrt(2), rel=1e-9)
    assert "running_tire_slip_angle_peak" in m and "bogie_front/stab_L" not in m["dlc"]


def test_non_finite_input_gives_none():
    t = np.arange(200) * 0.001
    x = np.sin(t)
    x[150] = np.nan  # a diverged run's last rows
    r = _run(t, {"car_body/lateral": x, "tire/bogie_front/run_FL/normal_force": 0.0,
                 "tire/bogie_front/run_FL/slip_angle": 0.0})
    m = compute_metrics(r)
    assert m["body_lateral_ptp"] is None
    assert m["dlc"]["bogie_front/run_FL"] is None  # no load: no coefficient
    assert json.loads(json.dumps(m, allow_nan=False))["body_lateral_ptp"] is None


# ---------------------------------------------------------------- quarter car


def _quarter_car(amp_force=500.0, amp_travel=0.005, power=2.0):
    fs = 250.0
    t = np.arange(int(8 * fs)) / fs  # 8 s, whole periods of 1 and 2 Hz
    return _run(t, {"sprung/acceleration": 0.5 * np.sin(2 * np.pi * 2.0 * t),
                    "unsprung/acceleration": 3.0 * np.cos(2 * np.pi * 2.0 * t),
                    "suspension/travel": amp_travel * np.sin(2 * np.pi * 1.0 * t + 0.3),
                    "tire/dynamic_force": amp_force * np.sin(2 * np.pi * 2.0 * t),
                    "damper/quarter_car/power": power},
                meta={"model": "quarter_car"})


def test_quarter_car_dlc_nsd_and_energy():
    r = _quarter_car()
    m = compute_metrics(r)
    qc = load_quarter_car()
    static = (qc.sprung_mass + qc.unsprung_mass) * G  # Table 5.1: (248 + 70.1) kg g
    assert m["dlc"] == {"quarter_car": pytest.approx(500.0 / math.sqrt(2) / static, rel=1e-9)}
    ptp = np.ptp(r["suspension/travel"])
    assert ptp == pytest.approx(0.01, rel=1e-3)
    assert m["suspension_travel_ptp"] == {"quarter_car": pytest.approx(ptp)}
    assert m["nsd_ptp"] == {"quarter_car": pytest.approx(ptp / 0.0175)}  # m1 = 17.5 mm
    assert compute_metrics(r, travel_limit=0.01)["nsd_ptp"]["quarter_car"] == pytest.approx(
        ptp / 0.01)
    assert m["damper_energy_j"] == {"quarter_car": pytest.approx(2.0 * r.time[-1])}
    assert m["body_vertical_accel_rms"] == pytest.approx(0.5 / math.sqrt(2), rel=1e-9)
    assert m["unsprung_vertical_accel_rms"] == pytest.approx(3.0 / math.sqrt(2), rel=1e-9)
    assert m["unsprung_vertical_accel_ptp"] == pytest.approx(np.ptp(r["unsprung/acceleration"]))
    assert m["unsprung_vertical_accel_ptp"] == pytest.approx(6.0, rel=1e-3)
    assert "comfort_vertical_wk" in m
    # what the quarter car has not, it does not get
    for name in ("stab_tire_min_deflection", "body_lateral_accel_rms", "comfort_lateral_wd",
                 "unbalanced_accel_peak", "front_bogie_lateral_ptp"):
        assert name not in m
    with pytest.raises(ValueError, match="window"):
        compute_metrics(r, region="straight")
    series = comfort_series(r)
    assert set(series) == {"time", "comfort_vertical_weighted", "comfort_vertical_running",
                           "interval_start", "comfort_vertical_1s"}
    assert series["comfort_vertical_1s"].shape == (8,)


def test_quarter_car_stage_via_time_window():
    r = _quarter_car()
    first = compute_metrics(r.window(0.0, 3.996))
    assert first["damper_energy_j"]["quarter_car"] == pytest.approx(2.0 * 3.996)


# ---------------------------------------------------------------- reference table


def _flat_values(m):
    for v in m.values():
        yield from (v.values() if isinstance(v, dict) else (v,))


def test_reference_table_is_the_module_docstring_table():
    table = metrics_reference()
    assert table in metrics.__doc__
    rows = table.strip().splitlines()[2:]
    assert len(rows) == len(METRICS) == len({m.name for m in METRICS})
    for row, m in zip(rows, METRICS, strict=True):
        assert row.count("|") == 6 and f"`{m.name}`" in row and m.unit and m.definition


def test_quarter_car_names_are_the_q_rows():
    names = set(compute_metrics(_quarter_car()))
    assert names == {m.name for m in METRICS if "Q" in m.models}


# ---------------------------------------------------------------- the full model


@pytest.fixture(scope="module")
def full_run():
    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.scenario import load
    from monorail_sim.track.guideway import Guideway
    root = Path(__file__).resolve().parents[1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the thesis's route breaks eq. 2.15, 2.18: it warns
        scenario = load(root / "scenarios" / "thesis_sec6_1_r200_passive.yaml")
    result = CoSimulation(scenario).run(duration=3.0)
    return result, Guideway.from_scenario(scenario)


def test_full_model_returns_every_metric(full_run):
    result, guideway = full_run
    m = compute_metrics(result, guideway)
    assert set(m) == {x.name for x in METRICS if "F" in x.models}
    # 3 s: shorter than one 5 s block, so EN 12299's N_MV has none to take (None, 0 blocks)
    assert m["comfort_nmv_blocks"] == 0.0 and m["ride_rating"]["comfort_nmv"] is None
    assert set(m.pop("comfort_nmv").values()) == {None}
    assert all(isinstance(v, str) for v in m.pop("ride_rating").values() if v is not None)
    values = list(_flat_values(m))
    assert all(isinstance(v, float) and math.isfinite(v) for v in values)
    m = compute_metrics(result, guideway)
    json.dumps(m, allow_nan=False)
    assert set(m["stab_tire_min_deflection"]) == {
        f"{b}/{s}" for b in ("bogie_front", "bogie_rear") for s in ("stab_L", "stab_R")}
    assert len(m["running_tire_slip_angle_peak"]) == 8 and len(m["nsd_ptp"]) == 6
    # 3 s at 15 m/s: all on the first straight, where the unbalanced acceleration is 0
    assert m["unbalanced_accel_peak"] == 0.0
    # the straight: every sample but those a hair before station 0 after settling
    straight = compute_metrics(result, guideway, region="straight")
    on_route = result["car_body/station"] >= 0.0
    assert straight["body_lateral_ptp"] == stats.ptp(result["car_body/lateral"], on_route)
    series = comfort_series(result)
    n = result.time.size
    assert series["comfort_vertical_running"].shape == (n,) == series["station"].shape
    assert series["comfort_lateral_1s"].shape == (3,)
