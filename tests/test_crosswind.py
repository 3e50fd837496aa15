"""The monorail.crosswind engine plugin against monorail_sim.wind, its numpy reference."""

from __future__ import annotations

import warnings
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest
from test_wind import HEADER

import monorail_sim  # noqa: F401  (registers the plugins)
from monorail_sim.track import guideway_file
from monorail_sim.track import kernels as track_kernels
from monorail_sim.track.alignment import Alignment
from monorail_sim.vehicle.params import load_params
from monorail_sim.wind import AeroCoverageWarning, Wind, parse_aero_table

THREE_ROWS = HEADER + """\
coefficients:
  - {beta_deg: 0.0,  Cx: 0.30, Cy: 0.0,  Cz: 0.0, Cax: 0.0, Cay: 0.0, Caz: 0.0}
  - {beta_deg: 40.0, Cx: 0.20, Cy: -6.4, Cz: 6.8, Cax: 3.8, Cay: 3.4, Caz: 4.8}
  - {beta_deg: 90.0, Cx: 0.10, Cy: -8.0, Cz: 4.0, Cax: 2.0, Cay: 1.0, Caz: -1.0}
"""
MODEL = """\
<mujoco>
  <extension><plugin plugin="monorail.crosswind"><instance name="crosswind">
    {config}
  </instance></plugin></extension>
  <option gravity="0 0 0"/>
  <worldbody>
    <body name="car_body"><freejoint/><inertial pos="0 0 0" mass="3e4" diaginertia="5e4 9e5 9e5"/></body>
  </worldbody>
  <sensor><plugin name="crosswind" instance="crosswind"/></sensor>
</mujoco>
"""
RUN_START = 1.5  # s of MuJoCo time before run time 0


@pytest.fixture(scope="module")
def track(tmp_path_factory):
    """A curving guideway (straight, clothoid, 80 m circle): the heading turns 0.6 rad."""
    segments = [SimpleNamespace(type="straight", length=10.0),
                SimpleNamespace(type="transition", length=20.0),
                SimpleNamespace(type="circular", length=40.0, radius=80.0, cant=0.05,
                                hand="left")]
    alignment = Alignment.from_segments(segments)
    tab = track_kernels.pack(alignment.table)
    z = np.zeros((6, 2))
    path = guideway_file.write(tmp_path_factory.mktemp("gw") / "curve.guideway", tab,
                               track_kernels.GX, track_kernels.GW, z, z, 0.0,
                               alignment.length)
    return SimpleNamespace(path=path, alignment=alignment, length=alignment.length)


def _wind(speed=6.0, direction=70.0, gust=True, table=None, include_vehicle_speed=True):
    g = SimpleNamespace(profile="chinese_hat", peak_speed=speed + 9.0, start=0.4,
                        duration=1.2) if gust else None
    table = parse_aero_table(THREE_ROWS, "three_rows.yaml") if table is None else table
    return Wind(speed, direction, params=load_params(), table=table, gust=g,
                include_vehicle_speed=include_vehicle_speed)


def _config_xml(config: dict) -> str:
    return "".join(f'<config key="{k}" value="{v}"/>' for k, v in config.items()
                   if v is not None)


def _model(config: dict) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(MODEL.format(config=_config_xml(config)))


def _random_state(rng, m, d, track):
    """The car body somewhere over the route, moving and rotated; returns its station."""
    s = rng.uniform(2.0, track.length - 2.0)
    x, y, h = _plan(track, s)
    lat = rng.uniform(-0.3, 0.3)
    d.qpos[:3] = [x - lat * np.sin(h), y + lat * np.cos(h), rng.uniform(0.5, 2.0)]
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, [rng.normal(0, 0.05), rng.normal(0, 0.05),
                                 h + rng.normal(0, 0.05)], "xyz")
    d.qpos[3:7] = quat
    speed = rng.uniform(0.0, 25.0)
    d.qvel[:3] = [speed * np.cos(h), speed * np.sin(h), 0.0] + rng.normal(0, 0.5, 3)
    d.qvel[3:] = rng.normal(0, 0.1, 3)
    d.time = RUN_START + rng.uniform(-0.5, 2.0)  # before, in and after the gust
    d.plugin_state[0] = s + rng.normal(0, 1.0)  # Newton start near the body
    return s


def _plan(track, s):
    st = track.alignment.evaluate(s)
    return st.x[0], st.y[0], st.heading[0]


@pytest.mark.parametrize("gust, include_vehicle_speed", [(True, True), (False, True),
                                                         (True, False)])
def test_loads_match_the_numpy_reference_on_random_states(track, gust, include_vehicle_speed):
    wind = _wind(gust=gust, include_vehicle_speed=include_vehicle_speed)
    m = _model(wind.plugin_config(track.path, RUN_START))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(12)
    for _ in range(200):
        s = _random_state(rng, m, d, track)
        mujoco.mj_forward(m, d)
        station = track.alignment.project(d.xipos[1:2], s_guess=[s])[0]
        heading = track.alignment.evaluate(station).heading[0]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AeroCoverageWarning)
            f, mo = wind.force_moment(d.time - RUN_START, heading, d.cvel[1, 3:], d.xmat[1])
        out = d.sensordata
        scale = np.abs(np.r_[f, mo]).max()
        np.testing.assert_allclose(out[:3], f, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(out[3:6], mo, rtol=1e-9, atol=1e-9 * scale)
        assert out[8] == pytest.approx(wind.speed_at(d.time - RUN_START), rel=1e-12)
        # applied to the body at its COM: the free joint's generalized force
        R = d.xmat[1].reshape(3, 3)
        np.testing.assert_allclose(d.qfrc_passive[:3], f, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(d.qfrc_passive[3:], R.T @ mo, rtol=1e-9, atol=1e-9 * scale)


def test_calm_air_gives_no_load_even_on_a_moving_car(track):
    wind = _wind(speed=0.0, gust=False)
    m = _model(wind.plugin_config(track.path, RUN_START))
    d = mujoco.MjData(m)
    _random_state(np.random.default_rng(3), m, d, track)
    d.qvel[:3] = [20.0, 1.0, 0.0]
    mujoco.mj_forward(m, d)
    assert not np.any(d.sensordata[:7]) and not np.any(d.qfrc_passive)


def test_the_first_uncovered_yaw_angle_is_kept_in_the_state(track):
    # the shipped one-row table (beta = 40 deg, tolerance 5 deg): at rest, a wind from
    # 90 deg comes in at beta = 90 deg
    wind = Wind(8.0, 90.0, params=load_params())
    m = _model(wind.plugin_config(track.path, 0.0))
    d = mujoco.MjData(m)
    mujoco.mj_resetData(m, d)
    d.qpos[:3] = [5.0, 0.0, 1.0]
    mujoco.mj_step(m, d)
    assert d.sensordata[7] == pytest.approx(90.0, abs=1e-6)
    assert d.plugin_state[2] == pytest.approx(90.0, abs=1e-6)
    d.qvel[:3] = [15.0, 0.0, 0.0]  # now beta = 28 deg: still the first one is kept
    mujoco.mj_step(m, d)
    assert d.sensordata[7] == pytest.approx(28.07, abs=0.01)
    assert d.plugin_state[2] == pytest.approx(90.0, abs=1e-6)
    with pytest.warns(AeroCoverageWarning, match=r"90\.0 deg"):
        wind.warn_uncovered(float(d.sensordata[9]))
    mujoco.mj_resetData(m, d)
    assert d.plugin_state[2] == -1.0


def test_the_co_simulation_warns_once_about_table_coverage():
    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.scenario import loads

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = loads("name: w\nspeed: 15.0\ntrack:\n  segments:\n    - {type: straight, "
                   "length: 60}\nwind: {speed: 5, direction_deg: 90}\nsettle: 0.05\n", "w.yaml")
    with pytest.warns(AeroCoverageWarning, match=r"18\.4 deg") as record:
        sim = CoSimulation(sc)
        sim.run(duration=0.05)
    assert sum(issubclass(w.category, AeroCoverageWarning) for w in record) == 1


@pytest.mark.parametrize("key, value, match", [
    ("area_m2", "10 10 10 10 -1 10", "key 'area_m2': value -1 is outside"),
    ("air_density_kg_per_m3", "nan", "key 'air_density_kg_per_m3': value nan is outside"),
    ("beta_deg", "0 40 30", "key 'beta_deg': must increase strictly"),
    ("coefficients", "1 2 3", "key 'coefficients': expected 18 numbers, got 3"),
    ("speed_m_per_s", None, "key 'speed_m_per_s': missing"),
    ("gust_profile", "sine", "key 'gust_profile': unknown gust profile 'sine'"),
    ("gust_peak_m_per_s", "5", "key 'gust_peak_m_per_s': must exceed the mean speed"),
    ("body", "nobody", "key 'body': no body named 'nobody'"),
    ("include_vehicle_speed", "2", "key 'include_vehicle_speed': value 2 is outside"),
])
def test_bad_attribute_fails_the_compile_naming_plugin_instance_and_key(track, key, value,
                                                                        match):
    config = _wind().plugin_config(track.path, RUN_START)
    config[key] = value
    with pytest.raises(ValueError, match=f"plugin monorail.crosswind, instance 'crosswind', "
                                         f"{match}"):
        _model(config)


def test_gust_keys_without_a_gust_are_refused(track):
    config = _wind(gust=False).plugin_config(track.path, RUN_START)
    config["gust_start_s"] = "1.0"
    with pytest.raises(ValueError, match="key 'gust_start_s': only with gust_profile "
                                         "chinese_hat"):
        _model(config)


def test_a_missing_guideway_file_is_named(track, tmp_path):
    config = _wind().plugin_config(tmp_path / "none.guideway", RUN_START)
    with pytest.raises(ValueError, match="key 'guideway_file': guideway file .*none.guideway"):
        _model(config)
