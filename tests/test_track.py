"""Tests of monorail_sim.track.alignment and monorail_sim.track.rules."""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import fresnel

from monorail_sim.track import rules
from monorail_sim.track.alignment import NODE_SPACING, Alignment, ProjectionError


def straight(length):
    return SimpleNamespace(type="straight", length=length)


def transition(length):
    return SimpleNamespace(type="transition", length=length)


def circle(length, radius, cant=0.0, hand="left"):
    return SimpleNamespace(type="circular", length=length, radius=radius, cant=cant, hand=hand)


def fig29(hand="left", cant=0.05):
    """Thesis Fig. 2.9 route, closed by a transition and a straight."""
    return [straight(30.0), transition(20.0), circle(100.0, 50.0, cant, hand), transition(20.0),
            straight(15.0)]


def compound():
    """Straight, transitions, compound and reverse curves and a direct circle joint."""
    return [straight(12.5), transition(17.3), circle(40.0, 80.0, 0.06, "right"),
            transition(9.7), circle(25.0, 120.0, 0.03, "right"), circle(20.0, 60.0, 0.08, "left"),
            transition(30.0), straight(5.2)]


def reference_plan(segments, s_end):
    """Heading and position at s_end by solve_ivp on the curvature, segment by segment."""
    bounds = np.concatenate(([0.0], np.cumsum([seg.length for seg in segments])))
    kappa = []
    for seg in segments:
        kappa.append(0.0 if seg.type == "straight" else
                     None if seg.type == "transition" else
                     (1.0 if seg.hand == "left" else -1.0) / seg.radius)
    state = np.zeros(3)  # x, y, heading
    for i, seg in enumerate(segments):
        a, b = bounds[i], min(bounds[i + 1], s_end)
        if b <= a:
            break
        if kappa[i] is None:
            k0 = kappa[i - 1] if i > 0 else 0.0
            k1 = kappa[i + 1] if i + 1 < len(segments) else 0.0
        else:
            k0 = k1 = kappa[i]

        def rhs(s, q, a=a, k0=k0, k1=k1, length=seg.length):
            k = k0 + (k1 - k0) * (s - a) / length
            return [np.cos(q[2]), np.sin(q[2]), k]

        state = solve_ivp(rhs, (a, b), state, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
    return state


# --- clothoid and joints --------------------------------------------------------------------

def test_clothoid_curvature_reaches_one_over_radius():
    a = Alignment.from_segments(fig29())
    st = a.evaluate([30.0, 50.0 - 1e-12, 50.0])
    np.testing.assert_allclose(st.curvature, [0.0, 1 / 50, 1 / 50], rtol=1e-12, atol=1e-15)
    assert st.curvature[2] == 1 / 50  # the circle's own node holds 1/R exactly


@pytest.mark.parametrize("segments", [fig29(), compound()], ids=["fig29", "compound"])
def test_heading_and_position_continuous_at_joints(segments):
    a = Alignment.from_segments(segments)
    joints = a.segment_start[1:]
    left, right = a.evaluate(joints - 1e-10), a.evaluate(joints)
    for name in ("x", "y", "heading"):
        np.testing.assert_allclose(getattr(left, name), getattr(right, name), atol=1e-9)


def test_fig29_end_point_matches_independent_integration():
    segments = fig29()[:3]
    a = Alignment.from_segments(segments)
    st = a.evaluate(a.length)
    ref = reference_plan(segments, a.length)
    # hand: heading at the end = 20 m / (2 R) + 100 m / R = 0.2 + 2.0 rad
    assert st.heading[0] == pytest.approx(2.2, abs=1e-12)
    assert np.hypot(st.x[0] - ref[0], st.y[0] - ref[1]) < 1e-9
    assert st.heading[0] == pytest.approx(ref[2], abs=1e-10)


def test_compound_route_matches_independent_integration():
    segments = compound()
    a = Alignment.from_segments(segments)
    for s_end in (20.0, 75.0, a.length):
        st, ref = a.evaluate(s_end), reference_plan(segments, s_end)
        assert np.hypot(st.x[0] - ref[0], st.y[0] - ref[1]) < 1e-9


def test_clothoid_matches_fresnel_closed_form():
    radius, lclo, lead = 60.0, 40.0, 10.0
    a = Alignment.from_segments([straight(lead), transition(lclo), circle(30.0, radius)])
    u = np.linspace(0.0, lclo, 41)
    st = a.evaluate(lead + u)
    # heading u^2 / (2 A^2), A^2 = R l: x = A sqrt(pi) C(z), y = A sqrt(pi) S(z), z = u / (A sqrt(pi))
    scale = np.sqrt(np.pi * radius * lclo)
    fs, fc = fresnel(u / scale)
    np.testing.assert_allclose(st.x, lead + scale * fc, atol=1e-10)
    np.testing.assert_allclose(st.y, scale * fs, atol=1e-10)
    np.testing.assert_allclose(st.heading, u**2 / (2 * radius * lclo), atol=1e-13)


def test_circle_radius_from_three_points():
    for radius in (50.0, 350.0):
        a = Alignment.from_segments([straight(5.0), circle(120.0, radius, 0.04, "right")])
        st = a.evaluate([7.0, 61.3, 124.0])
        p = np.column_stack([st.x, st.y])
        ab, bc, ca = (np.linalg.norm(p[i] - p[j]) for i, j in ((0, 1), (1, 2), (2, 0)))
        d1, d2 = p[1] - p[0], p[2] - p[0]
        area = 0.5 * abs(d1[0] * d2[1] - d1[1] * d2[0])
        assert ab * bc * ca / (4 * area) == pytest.approx(radius, rel=1e-6)


# --- hand, cant, regions, table --------------------------------------------------------------

def test_left_and_right_hand_mirror():
    s = np.linspace(0.0, 185.0, 371)
    left = Alignment.from_segments(fig29("left")).evaluate(s)
    right = Alignment.from_segments(fig29("right")).evaluate(s)
    np.testing.assert_allclose(right.x, left.x, atol=1e-12)
    for name in ("y", "heading", "curvature", "curvature_rate", "cant", "cant_rate"):
        np.testing.assert_allclose(getattr(right, name), -getattr(left, name), atol=1e-12)
    assert np.all(left.y[s > 31.0] > 0)  # a left-hand curve turns toward +y


def test_signed_cant_positive_for_right_hand_and_raises_left_side():
    a = Alignment.from_segments(fig29("right", cant=0.05))
    st = a.evaluate(100.0)
    assert st.cant[0] == pytest.approx(np.arctan(0.05), rel=1e-14)
    left_edge, right_edge = a.to_world([100.0, 100.0], [0.425, -0.425], [0.0, 0.0])
    assert left_edge[2] == pytest.approx(0.425 * np.sin(np.arctan(0.05)), rel=1e-12)
    assert right_edge[2] < 0  # beam rotates about the centreline (Fig. 2.11 b)
    np.testing.assert_allclose(a.to_world(100.0, 0.0, 0.0)[0, :2], [st.x[0], st.y[0]], atol=0)


def test_cant_rate_is_cant_over_length_in_transitions():
    a = Alignment.from_segments(fig29("right", cant=0.08))
    st = a.evaluate([35.0, 40.0, 160.0, 185.0, 10.0, 100.0])
    theta = np.arctan(0.08)
    np.testing.assert_allclose(st.cant_rate[:3], [theta / 20, theta / 20, -theta / 20], rtol=1e-14)
    np.testing.assert_allclose(st.cant[1], theta / 2, rtol=1e-14)  # linear: half way, half cant
    np.testing.assert_array_equal(st.cant_rate[4:], [0.0, 0.0])
    np.testing.assert_array_equal(st.cant_rate2, np.zeros(6))
    np.testing.assert_allclose(st.curvature_rate[:3], [-1 / 1000, -1 / 1000, 1 / 1000], rtol=1e-14)


def test_regions_and_segment_index():
    a = Alignment.from_segments(fig29())
    s = [0.0, 29.9, 30.0, 49.9, 50.0, 149.9, 150.0, 170.0, 185.0]
    assert a.region(s).tolist() == ["straight", "straight", "transition", "transition",
                                    "circular", "circular", "transition", "straight", "straight"]
    assert a.segment_index(s).tolist() == [0, 0, 1, 1, 2, 2, 3, 4, 4]
    assert a.evaluate(s).region.tolist() == [0, 0, 1, 1, 2, 2, 1, 0, 0]


def test_node_table_layout():
    a = Alignment.from_segments(compound())
    t = a.table
    assert np.all(np.diff(t.s) <= NODE_SPACING + 1e-12) and np.all(np.diff(t.s) > 0)
    assert set(np.round(a.segment_start, 9)) <= set(np.round(t.s, 9))
    assert t.s[0] == 0.0 and t.s[-1] == a.length == pytest.approx(159.7, abs=1e-12)
    for name in ("s", "x", "y", "heading", "curvature", "curvature_rate", "cant", "cant_rate"):
        arr = getattr(t, name)
        assert arr.dtype == np.float64 and arr.flags.c_contiguous and arr.shape == t.s.shape


def test_stations_outside_the_track_raise():
    a = Alignment.from_segments(fig29())
    for bad in (-1e-9, 185.5, np.nan):
        with pytest.raises(ValueError, match=r"outside the track \[0, 185.0\] m"):
            a.evaluate([10.0, bad])
    with pytest.raises(ValueError, match="185.5"):
        a.frame(185.5)


def test_bad_segments_raise():
    with pytest.raises(ValueError, match=r"segments\[1\].radius: must be > 0 m"):
        Alignment.from_segments([straight(5.0), circle(10.0, -200.0)])
    with pytest.raises(ValueError, match=r"segments\[1\].type: a transition must not adjoin"):
        Alignment.from_segments([straight(5.0), transition(5.0), transition(5.0)])


# --- projection -------------------------------------------------------------------------------

def _offset_points(a, rng, n):
    s = np.concatenate([rng.uniform(0.0, a.length, n), a.segment_start[1:], [0.0, a.length]])
    y = rng.uniform(-1.2, 1.2, s.size)
    z = rng.uniform(-0.8, 1.5, s.size)
    return s, y, z


@pytest.mark.parametrize("segments", [fig29("right", 0.1), compound()], ids=["fig29", "compound"])
def test_project_recovers_track_coordinates(segments):
    a = Alignment.from_segments(segments)
    s, y, z = _offset_points(a, np.random.default_rng(3), 400)
    origin, rot = a.frame(s)
    # built by hand from the frame axes: centreline + lateral + vertical offset
    points = origin + y[:, None] * rot[:, :, 1] + z[:, None] * rot[:, :, 2]
    np.testing.assert_allclose(a.to_world(s, y, z), points, atol=1e-12)
    guess = np.clip(s + np.random.default_rng(4).uniform(-0.5, 0.5, s.size), 0.0, a.length)
    for s_guess in (None, guess, s):
        ps, py, pz = a.project(points, s_guess=s_guess)
        np.testing.assert_allclose(ps, s, atol=1e-9)
        np.testing.assert_allclose(py, y, atol=1e-9)
        np.testing.assert_allclose(pz, z, atol=1e-9)


def _plugin_project(a, tmp_path, points, s_guess):
    """The plugin library's projection (Guideway::Project) of world points onto the
    alignment, through its C API: (N, 4) station, y, z, converged."""
    import ctypes

    import monorail_plugins
    from monorail_sim.track import guideway_file, kernels

    path = guideway_file.write(tmp_path / "g.guideway", kernels.pack(a.table), kernels.GX,
                               kernels.GW, np.zeros((6, 2)), np.zeros((6, 2)), 0.0, a.length)
    points = np.ascontiguousarray(points, dtype=float)
    s_guess = np.ascontiguousarray(s_guess, dtype=float)
    out = np.empty((points.shape[0], 4))
    c = ctypes.POINTER(ctypes.c_double)
    status = monorail_plugins.load().monorail_project(
        str(path).encode(), points.shape[0], points.ctypes.data_as(c),
        s_guess.ctypes.data_as(c), out.ctypes.data_as(c))
    assert status == 0
    return out


@pytest.mark.parametrize("segments", [fig29("right", 0.1), compound()], ids=["fig29", "compound"])
def test_plugin_projection_recovers_track_coordinates(segments, tmp_path):
    """The plugin's projection inverts the reference's to_world to 1e-10 m: from a step's
    travel behind (Newton), from a metre off and from the answer itself, at random stations
    and on the clothoids' tabulated rows (every 0.5 m from a node), their nodes and ends."""
    a = Alignment.from_segments(segments)
    s, y, z = _offset_points(a, np.random.default_rng(3), 400)
    t = a.table
    clothoid = np.flatnonzero(t.curvature_rate[:-1] != 0.0)
    rows = np.concatenate([t.s[k] + np.arange(0.0, t.s[k + 1] - t.s[k], 0.5) for k in clothoid])
    rows = np.concatenate([rows, rows + 1e-9, rows - 1e-9, t.s[clothoid + 1] - 1e-12])
    rows = rows[(rows > 0.0) & (rows < a.length)]
    s = np.concatenate([s, rows])
    rng = np.random.default_rng(5)
    y = np.concatenate([y, rng.uniform(-1.2, 1.2, rows.size)])
    z = np.concatenate([z, rng.uniform(-0.8, 1.5, rows.size)])
    points = a.to_world(s, y, z)
    for guess in (s - 0.015, s + rng.uniform(-1.0, 1.0, s.size), s):
        out = _plugin_project(a, tmp_path, points, np.clip(guess, 0.0, a.length))
        assert out[:, 3].all()
        np.testing.assert_allclose(out[:, 0], s, rtol=0, atol=1e-10)
        np.testing.assert_allclose(out[:, 1], y, rtol=0, atol=1e-10)
        np.testing.assert_allclose(out[:, 2], z, rtol=0, atol=1e-10)


def test_project_crosses_segment_joints_from_a_guess():
    a = Alignment.from_segments(compound())
    joints = a.segment_start[1:]
    s = np.concatenate([joints + 0.3, joints - 0.3])
    points = a.to_world(s, 0.7, 0.4)
    guess = np.concatenate([joints - 1.5, joints + 1.5])  # across the joint, other interval
    ps, py, pz = a.project(points, s_guess=guess)
    np.testing.assert_allclose(ps, s, atol=1e-9)
    np.testing.assert_allclose(py, 0.7, atol=1e-9)
    np.testing.assert_allclose(pz, 0.4, atol=1e-9)


def test_project_round_trip():
    a = Alignment.from_segments(fig29("left", 0.12))
    rng = np.random.default_rng(7)
    points = a.to_world(rng.uniform(1.0, 184.0, 50), rng.uniform(-1, 1, 50), rng.uniform(0, 1, 50))
    back = a.to_world(*a.project(points))
    np.testing.assert_allclose(back, points, atol=1e-9)


def test_project_errors_are_clear():
    a = Alignment.from_segments(fig29())
    beyond = np.array([[-2.0, 0.1, 0.0]])
    with pytest.raises(ProjectionError, match="beyond the track ends"):
        a.project(beyond)
    far = a.to_world(120.0, 0.2, 0.0)
    with pytest.raises(ProjectionError, match="did not converge in 1 iterations"):
        a.project(far, s_guess=10.0, max_iter=1)
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        a.project(np.zeros((4, 2)))


# --- rules ------------------------------------------------------------------------------------

# hand: V = 10 m/s = 36 km/h; eq. 2.15 on R 200 m: 36^3 / (14 200) = 46656 / 2800 = 16.663 m;
# eq. 2.18: 36^2 / (1.27 200) = 1296 / 254 = 5.102 %
def route(lclo=17.0, cant=0.051, radius=200.0):
    return [straight(50.0), transition(lclo), circle(100.0, radius, cant, "right"),
            transition(lclo), straight(50.0)]


def test_rules_compliant_route_has_no_findings():
    assert rules.check(route(), speed=10.0) == []
    # the thesis Sec. 2.4 validation route at 10 m/s: 2.92, 5.1, 6.8 % on R 350, 200, 150 m
    thesis = [straight(50.0), transition(20.0), circle(100.0, 350.0, 0.0292), transition(20.0),
              circle(100.0, 200.0, 0.051), transition(20.0), circle(100.0, 150.0, 0.068)]
    assert rules.check(thesis, speed=10.0) == []


def test_rules_short_transition():
    found = rules.check(route(lclo=16.0), speed=10.0)
    assert [(f.segment_index, f.field) for f in found] == [(1, "length"), (3, "length")]
    assert "16.00 m" in found[0].message and "16.66 m" in found[0].message
    assert "36.0 km/h" in found[0].message


def test_rules_cant_far_from_standard():
    found = rules.check(route(cant=0.02), speed=10.0)
    assert [(f.segment_index, f.field) for f in found] == [(2, "cant")]
    assert "2.00 %" in found[0].message and "5.10 %" in found[0].message
    assert rules.check(route(cant=0.0595), speed=10.0) == []  # within 1 percentage point
    assert [f.field for f in rules.check(route(cant=0.0615), speed=10.0)] == ["cant"]


def test_rules_cant_above_maximum_and_too_tight_curve():
    found = rules.check(route(cant=0.13, lclo=200.0, radius=60.0), speed=10.0)
    # 1296 / (1.27 60) = 17.0 % standard cant: capped at 12 %, the curve too tight for 36 km/h
    # 13 % is within 1 percentage point of the capped standard cant: two findings, not three
    assert [(f.segment_index, f.field) for f in found] == [(2, "cant"), (2, "radius")]
    assert "13.00 %" in found[0].message and "12 %" in found[0].message
    assert "17.01 %" in found[1].message
    found = rules.check(route(cant=0.05, lclo=200.0, radius=60.0), speed=10.0)
    assert [f.field for f in found] == ["radius", "cant"]
    assert "differs from the standard cant 12.00 %" in found[1].message


def test_rules_curvature_jump_without_transition():
    segments = [straight(50.0), circle(100.0, 200.0, 0.051, "right"), straight(50.0)]
    found = rules.check(segments, speed=10.0)
    assert [(f.segment_index, f.field) for f in found] == [(1, "type"), (2, "type")]
    assert "16.66 m" in found[0].message
