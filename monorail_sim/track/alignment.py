"""Guideway alignment: plan, curvature and cant along the station.

The route is a chain of straight, clothoid transition and circular segments (thesis
Sec. 2.3, eq. 2.14-2.17). It starts at the world origin heading along +x; the centreline is
level (z = 0). Frames follow ISO 8855: the track frame at station s has x along the tangent,
y to the left, z up. Curvature is positive for a left-hand curve. The signed cant angle is the
roll of the track frame about its own x axis, positive raising the left side, so a right-hand
curve has a positive one (thesis: "positive cant for right-hand curve"); the beam rotates
about the track centreline (thesis Fig. 2.11 b).

Inside a segment curvature and cant angle are linear in station, so the heading is exactly
quadratic and the clothoid is exact (not the truncated series of eq. 2.14). The geometry is
held in a node table (`NodeTable`) with a node at every segment joint and at most
`NODE_SPACING` apart; inside a node interval the position is the node position plus the
integral of (cos, sin) of the heading, by Gauss-Legendre quadrature (`plane_pose`). The
engine plugins evaluate the same table with the same rule (``plugins/src/guideway.cc``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

REGIONS = ("straight", "transition", "circular")
"""Region names; `TrackState.region` holds indices into this tuple."""

# monorail spec: nodes at every segment joint and at most 1 m apart
NODE_SPACING = 1.0
# estimate: 8-point Gauss-Legendre is exact to degree 15; over 1 m with |kappa| <= 1 1/m the
# error bound of cos/sin of a quadratic heading is ~1e-23 m, far below the 1e-12 m target
GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(8)
# estimate: Newton converges quadratically; 1e-10 m is well above the float noise (2e-12 m) of
# coordinates up to 10 km and 10x below the 1e-9 m accuracy promised by `project`
PROJECT_TOL = 1e-10
# estimate: 50 iterations with steps of up to PROJECT_MAX_STEP cover a guess 100 m off
PROJECT_MAX_ITER = 50
# estimate: 2 m keeps a Newton step within the neighbouring node intervals of a poor guess
PROJECT_MAX_STEP = 2.0
# estimate: points closer than 10 % of the radius to the centre of curvature are far off
# the beam; below this slope Newton takes a plain tangent step instead of dividing by ~0
PROJECT_MIN_SLOPE = 0.1
# estimate: point-node distances computed at a time by `_seed` (2 MB of float64 each)
SEED_BLOCK = 1 << 18


class ProjectionError(ValueError):
    """A world point could not be projected onto the track."""


class Piece(NamedTuple):
    """One segment resolved to its end values, linear in between."""

    region: int  # index into REGIONS
    length: float  # [m]
    curvature0: float  # at the start [1/m]
    curvature1: float  # at the end [1/m]
    cant0: float  # signed cant angle at the start [rad]
    cant1: float  # signed cant angle at the end [rad]


@dataclass(frozen=True)
class NodeTable:
    """Node table of the alignment, one row per node.

    Every field is a contiguous, read-only float64 array of shape (M,).

    Node k describes the interval [s[k], s[k+1]); inside it, with u = s - s[k],
    curvature = curvature[k] + curvature_rate[k] u, heading = heading[k] + curvature[k] u
    + curvature_rate[k] u^2 / 2 and cant = cant[k] + cant_rate[k] u. The last row is the end
    of the route and carries the rates of the last interval.

    Attributes
    ----------
    s : numpy.ndarray
        Node station [m], strictly increasing, s[0] = 0, s[-1] = length.
    x, y : numpy.ndarray
        Node position in the world frame [m].
    heading : numpy.ndarray
        Tangent angle from world +x toward +y [rad], unwrapped (continuous).
    curvature : numpy.ndarray
        Curvature at the node, from the right [1/m]; > 0 for a left-hand curve.
    curvature_rate : numpy.ndarray
        d curvature / ds in the interval [1/m^2].
    cant : numpy.ndarray
        Signed cant angle at the node [rad], positive raising the left side.
    cant_rate : numpy.ndarray
        d cant / ds in the interval [rad/m].
    """

    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    curvature_rate: np.ndarray
    cant: np.ndarray
    cant_rate: np.ndarray


@dataclass(frozen=True)
class TrackState:
    """Alignment at a set of stations; every field has shape (N,).

    Attributes
    ----------
    s : numpy.ndarray
        Station [m].
    x, y, z : numpy.ndarray
        Centreline position in the world frame [m] (z = 0: level centreline).
    heading : numpy.ndarray
        Tangent angle from world +x toward +y [rad], unwrapped.
    curvature : numpy.ndarray
        Plan curvature [1/m], > 0 for a left-hand curve.
    curvature_rate : numpy.ndarray
        d curvature / ds [1/m^2].
    cant : numpy.ndarray
        Signed cant angle [rad], roll about the track x axis, positive raising the left side.
    cant_rate : numpy.ndarray
        d cant / ds [rad/m].
    cant_rate2 : numpy.ndarray
        d^2 cant / ds^2 [rad/m^2]; zero, cant being piecewise linear.
    region : numpy.ndarray
        Region index into `REGIONS` (int).
    """

    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    curvature_rate: np.ndarray
    cant: np.ndarray
    cant_rate: np.ndarray
    cant_rate2: np.ndarray
    region: np.ndarray


def _end_values(seg, i: int) -> tuple[float, float]:
    """Curvature [1/m] and signed cant [rad] of a non-transition."""
    if seg.type == "straight":
        return 0.0, 0.0
    radius, cant, hand = float(seg.radius), float(seg.cant), seg.hand
    if not np.isfinite(radius) or radius <= 0:
        raise ValueError(f"segments[{i}].radius: must be > 0 m, got {radius}")
    if not np.isfinite(cant) or cant < 0:
        raise ValueError(f"segments[{i}].cant: must be >= 0 (ratio), got {cant}")
    if hand not in ("left", "right"):
        raise ValueError(f"segments[{i}].hand: must be 'left' or 'right', got {hand!r}")
    sign = 1.0 if hand == "left" else -1.0
    # positive cant raises the outer side: the right side of a left-hand curve
    return sign / radius, -sign * float(np.arctan(cant))


def resolve_segments(segments) -> list[Piece]:
    """Resolve segments to their end curvature and signed cant.

    Parameters
    ----------
    segments : sequence
        Objects with ``type`` ("straight" | "transition" | "circular") and ``length`` [m];
        circular ones also ``radius`` [m], ``cant`` (superelevation ratio [-]) and ``hand``
        ("left" | "right"). A transition joins the curvature and signed cant of the segment
        before it to the one after it (a straight, or no segment, counts as 0).

    Returns
    -------
    list of Piece
        One per segment, in order.
    """
    segments = list(segments)
    if not segments:
        raise ValueError("segments: must hold at least one segment, got none")
    ends: list[tuple[float, float] | None] = []
    for i, seg in enumerate(segments):
        if seg.type not in REGIONS:
            raise ValueError(f"segments[{i}].type: must be one of {REGIONS}, got {seg.type!r}")
        length = float(seg.length)
        if not np.isfinite(length) or length <= 0:
            raise ValueError(f"segments[{i}].length: must be > 0 m, got {length}")
        ends.append(None if seg.type == "transition" else _end_values(seg, i))
    pieces = []
    for i, seg in enumerate(segments):
        region = REGIONS.index(seg.type)
        if ends[i] is not None:
            curvature, cant = ends[i]
            pieces.append(Piece(region, float(seg.length), curvature, curvature, cant, cant))
            continue
        before = ends[i - 1] if i > 0 else (0.0, 0.0)
        after = ends[i + 1] if i + 1 < len(segments) else (0.0, 0.0)
        if before is None or after is None:
            raise ValueError(
                f"segments[{i}].type: a transition must not adjoin another transition "
                "(its end values would be undefined)"
            )
        pieces.append(Piece(region, float(seg.length), before[0], after[0], before[1], after[1]))
    return pieces


def plane_pose(table: NodeTable, k: np.ndarray, u: np.ndarray):
    """Plan position and heading at offset u into node interval k.

    On a straight or a circle (no curvature rate) the heading is linear in u and the chord
    has a closed form, 2 sin(c u / 2) / c along the mean heading (u on a straight): the
    integral the quadrature evaluates, in three trigonometric calls instead of 16 (the
    plugins' rule, ``plugins/src/guideway.cc``). Clothoids take the quadrature.

    Parameters
    ----------
    table : NodeTable
        The node table.
    k : numpy.ndarray
        Node index per point (int, shape (N,)).
    u : numpy.ndarray
        Offset from node station s[k] [m], shape (N,).

    Returns
    -------
    x, y, heading : numpy.ndarray
        World position [m] and heading [rad], shape (N,).
    """
    h0, c0, dc = table.heading[k], table.curvature[k], table.curvature_rate[k]
    half = 0.5 * c0 * u
    arc = c0 != 0.0
    chord = u.copy()
    chord[arc] = np.sin(half[arc]) / (0.5 * c0[arc])
    mean = h0 + half
    x = table.x[k] + chord * np.cos(mean)
    y = table.y[k] + chord * np.sin(mean)
    spiral = np.flatnonzero(dc != 0.0)
    if spiral.size:
        x[spiral], y[spiral] = _quadrature(table, k[spiral], u[spiral])[:2]
    return x, y, h0 + u * (c0 + 0.5 * dc * u)


def _quadrature(table: NodeTable, k: np.ndarray, u: np.ndarray):
    """:func:`plane_pose` by Gauss-Legendre quadrature of (cos, sin) of the heading (exact
    for the clothoid to ~1e-23 m over a node interval)."""
    h0, c0, dc = table.heading[k], table.curvature[k], table.curvature_rate[k]
    t = 0.5 * u[:, None] * (1.0 + GAUSS_X)
    theta = h0[:, None] + t * (c0[:, None] + 0.5 * dc[:, None] * t)
    w = 0.5 * u[:, None] * GAUSS_W
    x = table.x[k] + (w * np.cos(theta)).sum(axis=1)
    y = table.y[k] + (w * np.sin(theta)).sum(axis=1)
    return x, y, h0 + u * (c0 + 0.5 * dc * u)


def _build_table(pieces: list[Piece]) -> NodeTable:
    """Place the nodes and chain heading and position from the origin."""
    cols = {name: [] for name in ("s", "curvature", "curvature_rate", "cant", "cant_rate")}
    start = 0.0
    for p in pieces:
        n = int(np.ceil(p.length / NODE_SPACING - 1e-12))
        frac = np.arange(n) / n
        cols["s"].append(start + p.length * frac)
        cols["curvature"].append(p.curvature0 + (p.curvature1 - p.curvature0) * frac)
        cols["curvature_rate"].append(np.full(n, (p.curvature1 - p.curvature0) / p.length))
        cols["cant"].append(p.cant0 + (p.cant1 - p.cant0) * frac)
        cols["cant_rate"].append(np.full(n, (p.cant1 - p.cant0) / p.length))
        start += p.length
    last = pieces[-1]
    end = {"s": start, "curvature": last.curvature1, "cant": last.cant1,
           "curvature_rate": cols["curvature_rate"][-1][-1],
           "cant_rate": cols["cant_rate"][-1][-1]}
    a = {key: np.append(np.concatenate(v), end[key]) for key, v in cols.items()}
    du = np.diff(a["s"])
    m = a["s"].size
    # heading increments are exact; each interval's (dx, dy) depends on its start heading
    # only, so chaining node to node from the origin is a cumulative sum
    dh = du * (a["curvature"][:-1] + 0.5 * a["curvature_rate"][:-1] * du)
    heading = np.concatenate(([0.0], np.cumsum(dh)))
    zero = np.zeros(m)
    local = NodeTable(x=zero, y=zero, heading=heading, **a)
    dx, dy, _ = _quadrature(local, np.arange(m - 1), du)  # the table as it always was
    x = np.concatenate(([0.0], np.cumsum(dx)))
    y = np.concatenate(([0.0], np.cumsum(dy)))
    fields = dict(a, x=x, y=y, heading=heading)
    for key, arr in fields.items():
        arr = np.ascontiguousarray(arr, dtype=np.float64)
        arr.flags.writeable = False
        fields[key] = arr
    return NodeTable(**fields)


def _as_points(points) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points: must have shape (N, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points: must be finite")
    return p


class Alignment:
    """Plan and cant of a route, evaluated at any station.

    Build it with `Alignment.from_segments`. All methods are vectorised over stations.

    Attributes
    ----------
    length : float
        Total length of the route [m].
    table : NodeTable
        Node table the geometry is evaluated from.
    segment_start : numpy.ndarray
        Station where each segment starts [m], shape (n_segments,).
    """

    def __init__(self, pieces: list[Piece]):
        self.table = _build_table(pieces)
        self.length = float(self.table.s[-1])
        lengths = np.array([p.length for p in pieces])
        self.segment_start = np.concatenate(([0.0], np.cumsum(lengths)[:-1]))
        self.segment_start.flags.writeable = False
        self._regions = np.array([p.region for p in pieces], dtype=np.int64)

    @classmethod
    def from_segments(cls, segments) -> "Alignment":
        """Build the alignment of a chain of segments.

        Parameters
        ----------
        segments : sequence
            Segment objects (see `resolve_segments`); the route starts at the world origin
            heading along +x.

        Returns
        -------
        Alignment
        """
        return cls(resolve_segments(segments))

    def _stations(self, s) -> np.ndarray:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if s.ndim != 1:
            raise ValueError(f"s: must be a scalar or 1-D array of stations, got shape {s.shape}")
        bad = ~((s >= 0.0) & (s <= self.length))  # also catches NaN
        if np.any(bad):
            raise ValueError(
                f"station {s[bad][0]!r} m is outside the track [0, {self.length!r}] m "
                f"({int(bad.sum())} station(s) out of range)"
            )
        return s

    def _locate(self, s: np.ndarray):
        k = np.searchsorted(self.table.s, s, side="right") - 1
        k = np.minimum(k, self.table.s.size - 2)
        return k, s - self.table.s[k]

    def segment_index(self, s) -> np.ndarray:
        """Index of the segment holding each station.

        Parameters
        ----------
        s : array_like
            Station [m], in [0, length]; a joint belongs to the segment after it, the end of
            the route to the last segment.

        Returns
        -------
        numpy.ndarray
            Segment index (int), shape (N,).
        """
        s = self._stations(s)
        i = np.searchsorted(self.segment_start, s, side="right") - 1
        return np.minimum(i, self.segment_start.size - 1)

    def region(self, s) -> np.ndarray:
        """Region name at each station.

        Parameters
        ----------
        s : array_like
            Station [m], in [0, length].

        Returns
        -------
        numpy.ndarray
            "straight", "transition" or "circular" (str), shape (N,).
        """
        return np.asarray(REGIONS)[self._regions[self.segment_index(s)]]

    def evaluate(self, s) -> TrackState:
        """Centreline position, heading, curvature and cant at stations.

        Parameters
        ----------
        s : array_like
            Station [m], scalar or 1-D, in [0, length] (ValueError otherwise).

        Returns
        -------
        TrackState
            Every field of shape (N,), in the world frame.
        """
        s = self._stations(s)
        t = self.table
        k, u = self._locate(s)
        x, y, heading = plane_pose(t, k, u)
        zeros = np.zeros_like(s)
        return TrackState(
            s=s, x=x, y=y, z=zeros, heading=heading,
            curvature=t.curvature[k] + t.curvature_rate[k] * u,
            curvature_rate=t.curvature_rate[k].copy(),
            cant=t.cant[k] + t.cant_rate[k] * u,
            cant_rate=t.cant_rate[k].copy(),
            cant_rate2=zeros.copy(),
            region=self._regions[self.segment_index(s)],
        )

    def frame(self, s):
        """Canted track frame at stations.

        Parameters
        ----------
        s : array_like
            Station [m], in [0, length].

        Returns
        -------
        origin : numpy.ndarray
            Frame origin on the centreline, world frame [m], shape (N, 3).
        R : numpy.ndarray
            Rotation, shape (N, 3, 3); its columns are the frame's x (tangent), y (left,
            rolled by the cant) and z (up, rolled by the cant) axes in the world frame.
        """
        st = self.evaluate(s)
        ch, sh = np.cos(st.heading), np.sin(st.heading)
        cc, sc = np.cos(st.cant), np.sin(st.cant)
        zeros = np.zeros_like(ch)
        ex = np.stack([ch, sh, zeros], axis=-1)
        ey = np.stack([-sh * cc, ch * cc, sc], axis=-1)
        ez = np.stack([sh * sc, -ch * sc, cc], axis=-1)
        return np.stack([st.x, st.y, st.z], axis=-1), np.stack([ex, ey, ez], axis=-1)

    def to_world(self, s, y, z) -> np.ndarray:
        """World position of a point given in the canted track frame.

        Parameters
        ----------
        s : array_like
            Station [m], in [0, length].
        y : array_like
            Lateral offset along the canted frame's y axis (left) [m].
        z : array_like
            Offset along the canted frame's z axis (up) [m].

        Returns
        -------
        numpy.ndarray
            World position [m], shape (N, 3).
        """
        s, y, z = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, float)) for a in (s, y, z)))
        origin, rot = self.frame(s)
        return origin + rot[:, :, 1] * y[:, None] + rot[:, :, 2] * z[:, None]

    def _seed(self, p: np.ndarray) -> np.ndarray:
        """Station of the node nearest to each point in plan [m].

        The squared distance to every node, a block of points at a time: nodes are at most
        a metre apart (561 on the flagship's 560 m route), and a k-d tree would bring
        scipy.spatial with scipy.sparse and scipy.special (9 MB of resident memory).
        """
        t = self.table
        k = np.empty(p.shape[0], dtype=np.intp)
        rows = max(1, SEED_BLOCK // t.x.size)
        for i in range(0, p.shape[0], rows):
            dx = p[i:i + rows, 0, None] - t.x
            dy = p[i:i + rows, 1, None] - t.y
            k[i:i + rows] = np.argmin(dx * dx + dy * dy, axis=1)
        return t.s[k]

    def project(self, points, s_guess=None, max_iter: int = PROJECT_MAX_ITER):
        """Station and canted-frame offsets of world points.

        The inverse of `to_world`.

        Solves (p - c(s)) . t(s) = 0 for s by vectorised Newton iteration, with c the
        centreline and t the tangent; iterates move freely across node intervals and
        segment joints.

        Parameters
        ----------
        points : array_like
            World positions [m], shape (N, 3).
        s_guess : array_like, optional
            Starting station per point [m] (e.g. last step's result; 2-3 iterations then).
            Guesses outside [0, length] are moved to the nearest end. Without it, each point
            starts from the plan-nearest node.
        max_iter : int
            Iteration bound.

        Returns
        -------
        s, y, z : numpy.ndarray
            Station [m] and offsets along the canted frame's y and z axes [m], shape (N,).

        Raises
        ------
        ProjectionError
            If a point does not converge within ``max_iter`` iterations, or projects beyond
            an end of the route.
        """
        p = _as_points(points)
        n = p.shape[0]
        if s_guess is None:
            s = self._seed(p)
        else:
            s = np.broadcast_to(np.asarray(s_guess, dtype=float), (n,)).copy()
            if not np.all(np.isfinite(s)):
                raise ValueError("s_guess: must be finite")
            s = np.clip(s, 0.0, self.length)  # only a starting value
        active = np.arange(n)
        t = self.table
        for _ in range(max_iter):
            if active.size == 0:
                break
            sa = s[active]
            k, u = self._locate(sa)
            x, y, h = plane_pose(t, k, u)
            dx, dy = p[active, 0] - x, p[active, 1] - y
            ch, sh = np.cos(h), np.sin(h)
            along = dx * ch + dy * sh
            slope = 1.0 - (t.curvature[k] + t.curvature_rate[k] * u) * (dy * ch - dx * sh)
            slope = np.where(slope > PROJECT_MIN_SLOPE, slope, 1.0)
            step = np.clip(along / slope, -PROJECT_MAX_STEP, PROJECT_MAX_STEP)
            s_new = np.clip(sa + step, 0.0, self.length)
            s[active] = s_new
            active = active[np.abs(s_new - sa) >= PROJECT_TOL]
        if active.size:
            i = active[0]
            raise ProjectionError(
                f"projection did not converge in {max_iter} iterations for {active.size} "
                f"point(s), e.g. point {i} at {p[i].tolist()} m (last station {s[i]!r} m)"
            )
        origin, rot = self.frame(s)
        local = np.einsum("nij,ni->nj", rot, p - origin)
        # a converged interior point has |along| < PROJECT_TOL; more means s is held at an end
        off = np.abs(local[:, 0]) > 1e3 * PROJECT_TOL
        if np.any(off):
            i = int(np.flatnonzero(off)[0])
            raise ProjectionError(
                f"point {i} at {p[i].tolist()} m projects beyond the track ends "
                f"[0, {self.length!r}] m ({local[i, 0]!r} m along the tangent at s = {s[i]!r} m)"
            )
        return s, local[:, 1], local[:, 2]
