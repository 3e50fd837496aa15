"""Tests of monorail_sim.wind: eq. 6.1 loads, sign conventions, gust, coefficient table."""

from __future__ import annotations

import math
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from monorail_sim import scenario
from monorail_sim.vehicle.params import load_params
from monorail_sim.wind import (
    DEFAULT_TABLE,
    WIND_INPUTS,
    AeroCoverageWarning,
    AeroTableError,
    Wind,
    chinese_hat,
    load_aero_table,
    parse_aero_table,
)

RHO = 1.2  # thesis Sec. 6.2
# thesis Table 6.2, beta = 40 deg
CX, CY, CZ, CAX, CAY, CAZ = 0.200, -6.368, 6.806, 3.773, 3.443, 4.840

HEADER = """\
source: "test table"
air_density: {value: 1.2, unit: kg/m^3, source: "thesis Sec. 6.2"}
reference:
  area: {Cx: body.front_area, Cy: body.side_area, Cz: body.side_area,
         Cax: body.side_area, Cay: body.side_area, Caz: body.side_area}
  length: body.length
tolerance_deg: {value: 5.0, unit: deg, source: "estimate: test"}
gust_shape:
  chinese_hat_decay: {value: 3.0, unit: "-", source: "estimate: test"}
"""
# two rows for interpolation: a head-on row (no odd loads) and a beam-wind row
TWO_ROWS = HEADER + """\
coefficients:
  - {beta_deg: 0.0,  Cx: 0.30, Cy: 0.0,  Cz: 0.0, Cax: 0.0, Cay: 0.0, Caz: 0.0}
  - {beta_deg: 90.0, Cx: 0.10, Cy: -8.0, Cz: 4.0, Cax: 2.0, Cay: 1.0, Caz: -1.0}
"""


# EN 14067-6:2010 reference area [m^2] and length [m] of the shipped table
A_REF, L_REF = 10.0, 3.0


@pytest.fixture(scope="module")
def params():
    return load_params()


@pytest.fixture(scope="module")
def two_rows():
    return parse_aero_table(TWO_ROWS, "two_rows.yaml")


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def test_static_lateral_force_at_rest(params):
    # vehicle at rest, 10 m/s from the left: V_rel = 10 m/s, beta = 90 deg
    wind = Wind(10.0, 90.0, params=params)
    with pytest.warns(AeroCoverageWarning, match=r"aero\.yaml.*90\.0 deg"):
        f, m = wind.force_moment(0.0, 0.0, np.zeros(3), np.eye(3))
    q = 0.5 * RHO * 10.0**2
    # the shipped table uses EN 14067-6's reference area 10 m^2 and length 3 m
    assert f[1] == pytest.approx(q * A_REF * CY, rel=0.01)
    assert f[0] == pytest.approx(-q * A_REF * CX, rel=0.01)
    assert f[2] == pytest.approx(q * A_REF * CZ, rel=0.01)
    assert m == pytest.approx(q * A_REF * L_REF * np.array([CAX, CAY, CAZ]), rel=0.01)


def test_crosswind_on_moving_vehicle(params):
    # 15 m/s along a track heading 0.7 rad, 5 m/s from the left: V_rel^2 = 15^2 + 5^2
    heading = 0.7
    R = rot_z(heading)
    v = R @ np.array([15.0, 0.0, 0.0])
    wind = Wind(5.0, 90.0, params=params)
    with pytest.warns(AeroCoverageWarning, match=r"18\.4 deg"):
        f, m = wind.force_moment(3.0, heading, v, R)
    q = 0.5 * RHO * (15.0**2 + 5.0**2)
    f_body = q * A_REF * np.array([-CX, CY, CZ])
    m_body = q * A_REF * L_REF * np.array([CAX, CAY, CAZ])
    np.testing.assert_allclose(R.T @ f, f_body, rtol=0.01)
    np.testing.assert_allclose(R.T @ m, m_body, rtol=0.01)


def test_direction_conventions(params):
    wind_l = Wind(8.0, 90.0, params=params)
    wind_r = Wind(8.0, 270.0, params=params)
    with pytest.warns(AeroCoverageWarning):
        fl, ml = wind_l.force_moment(0.0, 0.0, np.zeros(3), np.eye(3))
        fr, mr = wind_r.force_moment(0.0, 0.0, np.zeros(3), np.eye(3))
    # from the left: pushed to -y, rolled to leeward (+M_x turns the roof toward -y)
    assert fl[1] < 0.0 and ml[0] > 0.0
    # from the right: the mirror image
    assert fr[1] > 0.0 and mr[0] < 0.0
    np.testing.assert_allclose(fr * [1, -1, 1], fl, rtol=1e-12)
    np.testing.assert_allclose(mr * [-1, 1, -1], ml, rtol=1e-12)
    # a car running toward world -x: its left is world -y; a wind from its left pushes +y
    R = rot_z(math.pi)
    with pytest.warns(AeroCoverageWarning):
        fw, mw = Wind(8.0, 90.0, params=params).force_moment(0.0, math.pi, np.zeros(3), R)
    assert fw[1] > 0.0 and mw[0] < 0.0


def test_head_wind_gives_drag(params, two_rows):
    wind = Wind(10.0, 0.0, params=params, table=two_rows)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f, m = wind.force_moment(0.0, 0.0, np.zeros(3), np.eye(3))
    q = 0.5 * RHO * 100.0
    np.testing.assert_allclose(f, [-q * 10.0 * 0.30, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(m, 0.0, atol=1e-9)
    # still air and a moving car is a head wind too, but with no wind there are no loads
    calm = Wind(0.0, 0.0, params=params, table=two_rows)
    assert not calm
    assert np.all(calm.force_moment(0.0, 0.0, [15.0, 0, 0], np.eye(3))[0] == 0.0)


def test_interpolation_between_rows(params, two_rows):
    np.testing.assert_allclose(two_rows.coefficients(30.0),
                               [0.3 - 0.2 / 3, -8.0 / 3, 4.0 / 3, 2.0 / 3, 1.0 / 3, -1.0 / 3])
    np.testing.assert_allclose(two_rows.coefficients([0.0, 45.0, 90.0, 120.0])[:, 1],
                               [0.0, -4.0, -8.0, -8.0])
    # at rest, a wind from 30 deg comes in at beta = 30 deg: no warning, interpolated row
    wind = Wind(6.0, 30.0, params=params, table=two_rows)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f, _ = wind.force_moment(0.0, 0.0, np.zeros(3), np.eye(3))
    assert f[1] == pytest.approx(0.5 * RHO * 36.0 * 52.0 * (-8.0 / 3), rel=1e-9)


def test_shipped_table_is_table_6_2():
    table = load_aero_table()
    assert table.path == str(DEFAULT_TABLE)
    np.testing.assert_array_equal(table.beta_deg, [40.0])
    np.testing.assert_array_equal(table.values[0], [CX, CY, CZ, CAX, CAY, CAZ])
    assert table.air_density == RHO
    assert all(a == A_REF for a in table.area)
    assert table.length == L_REF


def test_loader_rejects_non_monotonic_beta():
    rows = HEADER + """\
coefficients:
  - {beta_deg: 40.0, Cx: 0.2, Cy: -6.0, Cz: 6.0, Cax: 3.0, Cay: 3.0, Caz: 4.0}
  - {beta_deg: 30.0, Cx: 0.2, Cy: -6.0, Cz: 6.0, Cax: 3.0, Cay: 3.0, Caz: 4.0}
"""
    with pytest.raises(AeroTableError, match=r"t\.yaml:12 coefficients\[1\]\.beta_deg: "
                                             r"must increase strictly"):
        parse_aero_table(rows, "t.yaml")
    with pytest.raises(AeroTableError, match="must increase strictly"):
        parse_aero_table(rows.replace("30.0", "40.0"), "t.yaml")
    with pytest.raises(AeroTableError, match=r"must be in \[0, 180\]"):
        parse_aero_table(rows.replace("30.0", "190.0"), "t.yaml")


@pytest.mark.parametrize("text, where", [
    (TWO_ROWS.replace("Caz: -1.0", "Caz: -1.0, Cw: 1.0"), r"coefficients\[1\]\.Cw: unknown"),
    (TWO_ROWS.replace(", Caz: -1.0", ""), r"coefficients\[1\]\.Caz: missing"),
    (TWO_ROWS + "speed: 3\n", "speed: unknown key"),
    (TWO_ROWS.replace("unit: kg/m^3", "unit: g/l"), "air_density: unit must be 'kg/m"),
    (TWO_ROWS.replace("Cy: -8.0", "Cy: big"), r"coefficients\[1\]\.Cy: must be a number"),
    (TWO_ROWS.replace("length: body.length", "length: length"), "reference.length: must be"),
], ids=["unknown_coefficient", "missing_coefficient", "unknown_top_key", "wrong_unit",
        "not_a_number", "bad_reference"])
def test_loader_rejects_bad_keys(text, where):
    with pytest.raises(AeroTableError, match=where):
        parse_aero_table(text, "t.yaml")


def test_unknown_reference_names_the_key(params):
    table = parse_aero_table(TWO_ROWS.replace("length: body.length", "length: body.lenght"))
    with pytest.raises(ValueError, match="body.lenght"):
        Wind(5.0, 90.0, params=params, table=table)


def test_warns_once_per_wind(params):
    wind = Wind(5.0, 90.0, params=params)
    with pytest.warns(AeroCoverageWarning) as record:
        for t in (0.0, 1.0, 2.0):
            wind.force_moment(t, 0.0, np.zeros(3), np.eye(3))
        wind.body_load(np.arange(3.0), 15.0)
    assert len(record) == 1
    assert str(DEFAULT_TABLE) in str(record[0].message)
    # a yaw angle within the tolerance of the 40 deg row does not warn
    near = Wind(15.0 * math.tan(math.radians(37.0)), 90.0, params=params)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        near.force_moment(0.0, 0.0, [15.0, 0.0, 0.0], np.eye(3))


GUST = SimpleNamespace(profile="chinese_hat", peak_speed=15.0, start=2.0, duration=4.0)


def test_gust_peak_ends_and_continuity(params):
    wind = Wind(5.0, 90.0, params=params, gust=GUST)
    assert wind.speed_at(4.0) == pytest.approx(15.0, abs=1e-12)
    for t in (0.0, 2.0, 6.0, 9.0, -1.0):
        assert wind.speed_at(t) == pytest.approx(5.0, abs=1e-12)
    # hand value a quarter of the way: tau = 0.5, g = (e^-1.5 - e^-3) / (1 - e^-3)
    g = (math.exp(-1.5) - math.exp(-3.0)) / (1.0 - math.exp(-3.0))
    assert wind.speed_at(3.0) == pytest.approx(5.0 + 10.0 * g, rel=1e-12)
    assert wind.speed_at(5.0) == pytest.approx(5.0 + 10.0 * g, rel=1e-12)
    # continuous: no step larger than the steepest flank (at the tip) allows
    dt = 1e-4
    t = np.arange(0.0, 8.0, dt)
    u = wind.speed_at(t)
    slope = 10.0 * 3.0 / (1.0 - math.exp(-3.0)) / 2.0
    assert np.max(np.abs(np.diff(u))) <= slope * dt * (1.0 + 1e-9)
    # rises to the peak, falls after it
    assert np.all(np.diff(u[(t > 2.0) & (t < 4.0)]) > 0.0)
    assert np.all(np.diff(u[(t > 4.0) & (t < 6.0)]) < 0.0)
    # the vectorised and the scalar paths agree
    np.testing.assert_allclose(u[::997], [wind.speed_at(float(x)) for x in t[::997]],
                               rtol=1e-12)


def test_chinese_hat_rejects_bad_duration():
    with pytest.raises(ValueError, match="duration"):
        chinese_hat(1.0, 5.0, 10.0, 0.0, 0.0)


def test_from_scenario(params):
    text = """\
name: w
speed: 15.0
track:
  segments:
    - {type: straight, length: 100}
wind: {speed: 5.0, direction_deg: 270,
       gust: {profile: chinese_hat, peak_speed: 12, start: 1, duration: 3}}
"""
    wind = Wind.from_scenario(scenario.loads(text, "w.yaml"), params)
    assert wind and wind.direction_deg == 270.0
    assert wind.speed_at(2.5) == pytest.approx(12.0)
    calm = Wind.from_scenario(scenario.loads(text.split("wind:")[0], "c.yaml"), params)
    assert not calm
    assert calm.body_load(np.arange(4.0), 15.0).shape == (4, 5)
    assert not calm.body_load(np.arange(4.0), 15.0).any()


def test_body_load_matches_full_model(params):
    # the reduced model's inputs equal the full model's loads with the body in the
    # (canted) track frame, moving at V along it
    assert WIND_INPUTS == ("force_y", "force_z", "moment_x", "moment_y", "moment_z")
    from monorail_sim.reduced.elements import WIND_INPUTS as REDUCED

    assert WIND_INPUTS == REDUCED
    wind = Wind(6.0, 250.0, params=params, table=parse_aero_table(TWO_ROWS),
                gust=GUST)
    t = np.array([0.0, 3.0, 4.0])
    cant = np.array([0.0, 0.05, -0.08])
    loads = wind.body_load(t, 15.0, cant)
    for i in range(t.size):
        R = rot_x(cant[i])
        f, m = wind.force_moment(t[i], 0.0, np.array([15.0, 0.0, 0.0]), R)
        np.testing.assert_allclose(loads[i], np.r_[R.T @ f, R.T @ m][1:], rtol=1e-12)
    # wind from the right pushes +y
    assert np.all(loads[:, 0] > 0.0)


def test_without_vehicle_speed(params):
    # the thesis reading: V_rel is the wind over the ground, beta 90 deg for a crosswind
    wind = Wind(5.0, 90.0, params=params, include_vehicle_speed=False)
    with pytest.warns(AeroCoverageWarning, match=r"90\.0 deg"):
        f, _ = wind.force_moment(0.0, 0.0, np.array([15.0, 0.0, 0.0]), np.eye(3))
    assert f[1] == pytest.approx(0.5 * RHO * 25.0 * A_REF * CY, rel=1e-12)
    np.testing.assert_allclose(wind.body_load(np.zeros(1), 15.0)[0, 0], f[1], rtol=1e-12)


def test_a_scenario_brings_its_own_coefficient_table(tmp_path):
    """wind.coefficients: the user's table (relative to the scenario) is the one used."""
    from monorail_sim.scenario import ScenarioError, loads
    from monorail_sim.wind import Wind

    (tmp_path / "tunnel.yaml").write_text(TWO_ROWS)
    text = ("name: w\nspeed: 10.0\ntrack: {segments: [{type: straight, length: 50}]}\n"
            "wind: {speed: 3.0, direction_deg: 90, coefficients: tunnel.yaml}\n")
    (tmp_path / "w.yaml").write_text(text)
    from monorail_sim.scenario import load

    sc = load(tmp_path / "w.yaml")
    assert sc.wind.coefficients == (tmp_path / "tunnel.yaml").resolve()
    wind = Wind.from_scenario(sc)
    assert wind.table.beta_deg.tolist() == [0.0, 90.0]
    default = Wind.from_scenario(loads(text.replace(", coefficients: tunnel.yaml", ""), "d.yaml"))
    assert default.table.beta_deg.tolist() == [40.0]
    (tmp_path / "bad.yaml").write_text(TWO_ROWS.replace("Cy: -8.0", "Cy: big"))
    with pytest.raises(ScenarioError) as info:
        loads(text.replace("tunnel.yaml", "bad.yaml"), str(tmp_path / "w.yaml"))
    message = str(info.value)
    assert "wind.coefficients" in message and "bad.yaml:" in message
    assert "coefficients[1].Cy: must be a number" in message
