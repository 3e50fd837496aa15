"""Quasi-static stabilizing-tire contact limit and curving speed (thesis Sec. 2.5).

In a steady curve the vehicle carries a constant unbalanced lateral acceleration a_nc
(eq. 2.58) and leans outward. The guide and stabilizing tires are pressed onto both beam
faces with a preload P (an interference P / K), so while both faces touch each tire pair
adds 2 K of lateral stiffness. The tire on face n (+1 outer, -1 inner) is compressed by
P / K - n u, u the outward displacement of its contact point, and loses contact when that
reaches zero. As the vehicle leans out, the bogie's lower part swings INWARD (u < 0 at the
stabilizing tires), so the first tire to unload is the inner stabilizing tire (eq. 2.54,
the thesis's "same side of the applied force": the side the force pushes from). The
largest a_nc before that sets the curving speed (eq. 2.59).

Frame: the canted track frame at the vehicle, lateral axis y OUTWARD (toward the outside
of the curve), z normal to the beam top, roll positive raising the outer side; a_nc > 0
outward; "outer" / "inner" name the beam faces; displacements are from the equilibrium at
a_nc = 0.

Form "a": thesis eq. 2.52-2.57, the 6x6 lateral/roll system in (y11, y21, y22, thx11,
thx21, thx22) from the stiffness terms of eq. 2.39-2.40, 2.44-2.45 and the deformations
eq. 2.29-2.33. The readings of the printed equation:

- stiffness, the thesis's own sums per bogie: one K5 on R5 = y11 + thx11 Lz1 - y2i +
  thx2i Lz2; two K1 at +-Ly2 (body-bogie roll); four running tires K2 at +-Ly4; four
  guide tires K3 at Lz3 and two stabilizing tires K4 at Lz3 + Lz4 below the bogie COG
  (sums over j and both sides n: the tires of a pair act in parallel, both preloaded).
  Cornering (Ky) and curve-offset (Lx4^2 / 2R) terms carry no static load: left out;
- loads: F_c = m11 a_nc at the body COG and m2 a_nc at each bogie COG (eq. 2.39 and
  2.44 each carry their own centrifugal term); on the body-roll row the printed moment
  F_c (Lz1 + Lz2) in the overturning sense (-F_c (Lz1 + Lz2) here: the body's force
  acting Lz1 + Lz2 above the bogie COGs); on the bogie rows the printed preload terms,
  zero for equal preloads;
- contact loss (eq. 2.54-2.55): |y2i + thx2i (Lz3 + Lz4)| = P / K4, so P = a_bar F_c +
  b_bar (eq. 2.56) with b_bar = 0, and a_nc = (P - b_bar) / (m11 a_bar) (eq. 2.57).

This gives 0.0905 (m/s^2)/kN against Table 2.4's 0.0896 (+1.0 %). Other readings: the
printed moment with its printed sign (restoring in a right-handed frame) 0.211, no moment
0.127, body load alone with the moment 0.113, the arm Lz1 alone 0.093. The moment is a
double count: R5 takes the body's roll about its own COG, where its centrifugal force has
no moment; the arms Lz1 and Lz2 already pass the overturning moment to the bogies. Form
"a" reproduces the thesis; it is not the vehicle's physics.

Form "b": the full MuJoCo model's statics, planar, per bogie. Car body and bogies rigid,
loaded at their COGs by m a_nc laterally and m g_n normal to the beam (g_n = g cos(theta)
+ V^2 / R sin(theta); the body's share on each bogie by the lever rule on Lx1, Lx2); the
force elements as the model builds them: air springs as bushings in the bogie's axes (K1
vertical, K6 shear, the body's weight as preload), the lateral air suspension K5, the
running tires as unilateral radial springs K2 at their rim contact (no cornering force in
the steady state: no lateral slip), guide and stabilizing tires as unilateral radial
springs K3, K4 with the preload interference at their rim contact on the faces
(:mod:`monorail_sim.contact`). The equilibrium at a_nc = 0 (settled under the weight) is
solved exactly; the response to a_nc is its linearisation, or with ``nonlinear=True`` the
exact large-angle equilibrium with unilateral contacts.

Where "b" departs from "a" (slopes in (m/s^2)/kN with the shipped parameters):

1. no double-counted moment: the elastic response of "b" (``geometric=False``) is the
   thesis's system without it, 0.127 (+40 %);
2. gravity on the leaning masses (P-delta, -sum W h about the running contacts, the
   body's part through its roll on K1): 0.083 (-34 %). The guide and stabilizing tires
   give the bogie little roll stiffness about their elastic centre; the weight's moment
   takes a third of it;
3. the preloaded contacts slide along the faces as the bogie rolls, a restoring couple
   2 P Ly1 per radian and tire pair: +1.4 % at 1.625 kN to +12 % at 13 kN, so "b" is
   not proportional to the preload (0.084 to 0.093);
4. the exact large-angle equilibrium adds +0.4 % to +4 %;
5. K6 and the body-bogie lateral split change nothing (the body's loads reach the
   bogies by statics); K1 acts through (2).

In both forms the stabilizing tire unloads before any guide tire.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from monorail_sim.vehicle.mjcf import GRAVITY

FORMS = ("a", "b")

# thesis Table 2.4: preloads of the guide and stabilizing tires [N]
TABLE_2_4_PRELOADS = (1625.0, 3250.0, 6500.0, 9750.0, 13000.0)
# thesis Table 2.4: critical unbalanced acceleration [m/s^2]
TABLE_2_4_A_NC = (0.1456, 0.2912, 0.5824, 0.8737, 1.1649)

# Newton iteration of form "b": residual tolerance relative to the vehicle's weight,
# finite-difference step of the Jacobian [m, rad] (estimate: 1e-7 keeps truncation and
# round-off errors below 1e-9 of the stiffnesses), iteration cap.
_TOL = 1e-11
_STEP = 1e-7
_MAX_ITER = 50


@dataclass(frozen=True)
class TireLoads:
    """Normal load of each tire, per bogie [N].

    Every attribute has shape ``(..., 2)``: the leading shape of ``a_nc``, then front and
    rear bogie. ``guide_*`` and ``running_*`` are the load of ONE tire (each bogie has two
    per side), ``stab_*`` of the one stabilizing tire per side. In the linear forms a
    negative value means the tire would pull: the linear model no longer holds there.
    """

    guide_outer: np.ndarray
    guide_inner: np.ndarray
    stab_outer: np.ndarray
    stab_inner: np.ndarray
    running_outer: np.ndarray
    running_inner: np.ndarray


@dataclass(frozen=True)
class ContactLimit:
    """The state at which the first stabilizing tire loses contact.

    Attributes
    ----------
    form : str
        ``"a"`` or ``"b"``.
    preload : float
        Guide and stabilizing tire preload [N].
    a_nc : float
        Critical unbalanced lateral acceleration, outward [m/s^2].
    side : str
        ``"inner"`` or ``"outer"``: the stabilizing tire that loses contact.
    lateral : numpy.ndarray
        (y11, y21, y22) at the limit: body and bogie COGs, outward [m].
    roll : numpy.ndarray
        (thx11, thx21, thx22) at the limit, positive raising the outer side [rad].
    stab_shift : numpy.ndarray
        Outward displacement of the stabilizing-tire contacts, front and rear [m]
        (eq. 2.54 in the linear forms).
    loads : TireLoads
        Tire loads at the limit (a leading shape of ``()``).
    guide_a_nc : float
        Where the first guide tire would lose contact, same model [m/s^2].
    """

    form: str
    preload: float
    a_nc: float
    side: str
    lateral: np.ndarray
    roll: np.ndarray
    stab_shift: np.ndarray
    loads: TireLoads
    guide_a_nc: float


def _check_preload(preload: float) -> float:
    preload = float(preload)
    if not math.isfinite(preload) or preload <= 0.0:
        raise ValueError(f"preload must be a finite force > 0 N, got {preload!r}")
    return preload


def _check_curvature(form: str, curvature) -> float:
    curvature = float(curvature)
    if not np.isfinite(curvature) or curvature < 0.0:
        raise ValueError(f"curvature: must be a finite magnitude >= 0 1/m, got {curvature}")
    if form == "a" and curvature != 0.0:
        raise ValueError("curvature: form 'a' (eq. 2.52) has no chord term; use form 'b'")
    return curvature


def _check(preload, form, cant, nonlinear, geometric) -> tuple[float, float]:
    """Validated (preload [N], cant [-]); raises ValueError."""
    if form not in FORMS:
        raise ValueError(f"form must be one of {FORMS}, got {form!r}")
    cant = float(cant)
    if not math.isfinite(cant) or cant < 0.0:
        raise ValueError(f"cant must be a finite superelevation ratio >= 0, got {cant!r}")
    if form == "a" and (nonlinear or not geometric):
        raise ValueError("form 'a' is the thesis's linear eq. 2.52 without geometric "
                         "stiffness: nonlinear and geometric apply to form 'b'")
    if nonlinear and not geometric:
        raise ValueError("nonlinear=True is the exact geometry: it needs geometric=True")
    return _check_preload(preload), cant


# --------------------------------------------------------------------------- form "a"

def stiffness_2_52(params) -> np.ndarray:
    """Lateral/roll stiffness matrix S of thesis eq. 2.52.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.

    Returns
    -------
    numpy.ndarray
        (6, 6) [N/m, N/rad, N m/rad] in (y11, y21, y22, thx11, thx21, thx22), the
        module's frame (y outward, roll raising the outer side).
    """
    g, s, t = params.geometry, params.suspension, params.tires
    rows, gains = [], []
    for y2, th2 in ((1, 4), (2, 5)):  # front, rear bogie
        for gain, entries in (
            # eq. 2.33: one lateral air suspension per bogie
            (s.K5, {0: 1.0, 3: g.Lz1, y2: -1.0, th2: g.Lz2}),
            # eq. 2.29: two vertical air springs at +-Ly2
            (2.0 * s.K1, {3: g.Ly2, th2: -g.Ly2}),
            # eq. 2.30: four running tires at +-Ly4
            (4.0 * t.running.K2, {th2: g.Ly4}),
            # eq. 2.31: four guide tires (j = 1, 2; n = 1, 2), Lz3 below the bogie COG
            (4.0 * t.guide.K3, {y2: 1.0, th2: g.Lz3}),
            # eq. 2.32: two stabilizing tires (j = 1; n = 1, 2), Lz3 + Lz4 below
            (2.0 * t.stabilizing.K4, {y2: 1.0, th2: g.Lz3 + g.Lz4}),
        ):
            r = np.zeros(6)
            r[list(entries)] = list(entries.values())
            rows.append(r)
            gains.append(gain)
    R = np.array(rows)
    return R.T @ (np.array(gains)[:, None] * R)


def load_2_52(params, a_nc: float, preload: float) -> np.ndarray:
    """Right-hand side F_ext of thesis eq. 2.52 (module's reading).

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.
    a_nc : float
        Unbalanced lateral acceleration, outward [m/s^2].
    preload : float
        Preload of every guide and stabilizing tire [N].

    Returns
    -------
    numpy.ndarray
        (6,) [N, N m]: m11 a_nc on y11, m2 a_nc on y21 and y22, -m11 a_nc (Lz1 + Lz2)
        on thx11, and the printed preload terms (zero for equal preloads) on the bogies.
    """
    g = params.geometry
    fc = params.body.mass * a_nc
    fgl = fgr = fsl = fsr = _check_preload(preload)
    bogie_force = 2.0 * fgl - 2.0 * fgr + fsl - fsr
    bogie_moment = 2.0 * g.Lz3 * (fgl - fgr) + (g.Lz3 + g.Lz4) * (fsl - fsr)
    fb = params.bogie.mass * a_nc + bogie_force
    return np.array([fc, fb, fb, -fc * (g.Lz1 + g.Lz2), bogie_moment, bogie_moment])


def coefficients_2_56(params, preload: float) -> tuple[float, float]:
    """Constants a_bar, b_bar of thesis eq. 2.56: P = a_bar F_c + b_bar.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.
    preload : float
        Preload of every guide and stabilizing tire [N] (enters b_bar only).

    Returns
    -------
    tuple of float
        a_bar [-] (per N of F_c = m11 a_nc, the bogies' own loads riding along) and
        b_bar [N] (0 for equal preloads).
    """
    K4, arm = params.tires.stabilizing.K4, params.geometry.Lz3 + params.geometry.Lz4
    x0, x1 = _response_a(params, preload)
    shift1 = x1[1] + x1[4] * arm  # eq. 2.54 per unit a_nc
    sign = -1.0 if shift1 < 0.0 else 1.0  # the tire whose compression falls
    a_bar = K4 * sign * shift1 / params.body.mass
    b_bar = K4 * sign * (x0[1] + x0[4] * arm) + 0.0  # + 0.0: no signed zero
    return float(a_bar), float(b_bar)


def _response_a(params, preload: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 2.53 split as x = x0 + a_nc x1."""
    S, F0 = stiffness_2_52(params), load_2_52(params, 0.0, preload)
    return np.linalg.solve(S, F0), np.linalg.solve(S, load_2_52(params, 1.0, preload) - F0)


def _limit_a(params, preload: float) -> ContactLimit:
    g, K3 = params.geometry, params.tires.guide.K3
    a_bar, b_bar = coefficients_2_56(params, preload)
    a_nc = (preload - b_bar) / (params.body.mass * a_bar)  # eq. 2.57
    x0, x1 = _response_a(params, preload)
    x = x0 + a_nc * x1
    loads = _loads_a(params, preload, x)
    guide = np.abs(x1[1:3] + x1[4:6] * g.Lz3).max() * K3  # guide-load change per a_nc
    shift = x[1:3] + x[4:6] * (g.Lz3 + g.Lz4)
    return ContactLimit("a", preload, float(a_nc), "inner" if shift[0] < 0 else "outer",
                        x[0:3], x[3:6], shift, loads, float(preload / guide))


def _loads_a(params, preload: float, x: np.ndarray) -> TireLoads:
    g, t = params.geometry, params.tires
    y2, th2 = x[..., 1:3], x[..., 4:6]
    guide = t.guide.K3 * (y2 + th2 * g.Lz3)
    stab = t.stabilizing.K4 * (y2 + th2 * (g.Lz3 + g.Lz4))
    share = np.array([g.Lx2, g.Lx1]) / (g.Lx1 + g.Lx2)
    static = (params.body.mass * share + params.bogie.mass) * GRAVITY / 4.0
    run = t.running.K2 * g.Ly4 * th2
    return TireLoads(preload - guide, preload + guide, preload - stab, preload + stab,
                     static - run, static + run)


# --------------------------------------------------------------------------- form "b"

def _rot(theta: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate planar (y, z) vectors ``v`` (..., 2) by angles ``theta`` (...)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def _cross(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Planar moment about x of forces ``f`` at arms ``r`` (..., 2)."""
    return r[..., 0] * f[..., 1] - r[..., 1] * f[..., 0]


class _Planar:
    """Exact planar statics of the full model's force elements, one preload.

    Coordinates q (11,), displacements from the nominal (unloaded) pose: the body's COG
    line at the front and rear bogie station (y, z) x 2, the body roll, then per bogie
    (y, z, theta). The body's COG splits between the stations by the lever rule.
    """

    def __init__(self, params, preload: float, elastic: bool = False, curvature: float = 0.0):
        g, t, s = params.geometry, params.tires, params.suspension
        # elastic: no preloads and bilateral tires, for the stiffness without geometry
        self.elastic = elastic
        self.share = np.array([g.Lx2, g.Lx1]) / (g.Lx1 + g.Lx2)
        self.m_body, self.m_bogie = params.body.mass, params.bogie.mass
        self.origin_body = np.array([0.0, g.body_cog_height])
        self.origin_bogie = np.array([0.0, g.bogie_cog_height])
        # tires: per bogie running, guide, stabilizing, each outer (+1) then inner (-1)
        group = np.tile(np.repeat([0, 1, 2], 2), 2)
        self.group = group
        self.bogie = np.repeat([0, 1], 6)
        side = np.tile([1.0, -1.0], 6)
        self.side = side
        # wheels per entry: running tires at x = +-Lx3 and guide tires at +-Lx4 on each
        # side, one stabilizing tire per side (layout.wheels)
        self.count = np.array([2.0, 2.0, 1.0])[group]
        radius = np.array([t.running.radius, t.guide.radius, t.stabilizing.radius])
        self.k = np.array([t.running.K2, t.guide.K3, t.stabilizing.K4])[group]
        interference = np.array([0.0, preload / t.guide.K3, preload / t.stabilizing.K4])
        interference *= 0.0 if elastic else 1.0
        self.radius = (radius + interference)[group]
        lateral = np.array([g.Ly4, g.Ly1 + t.guide.radius, g.Ly1 + t.stabilizing.radius])
        height = np.array([g.Lz5 - g.Lz6, -g.Lz3, -g.Lz3 - g.Lz4])
        self.centre = np.stack([side * lateral[group], height[group]], axis=-1)
        running = group == 0
        self.axis = np.where(running[:, None], [1.0, 0.0], [0.0, 1.0])
        self.normal = np.where(running[:, None], [0.0, 1.0], np.stack(
            [side, np.zeros_like(side)], axis=-1))
        self.face = np.where(running, 0.0, g.Ly1)
        # a rigid bogie tangent to the curve at its centre: at its guide tires (x = +-Lx4)
        # the beam lies Lx4^2 kappa / 2 toward the curve centre (inward, -y here; the
        # Lx4^2 / (2R) term of thesis eq. 2.44): the outer faces recede, the inner approach,
        # so the guide tires push the bogie's guide level inward
        chord = 0.5 * g.Lx4**2 * curvature
        self.face = self.face - np.where(group == 1, side * chord, 0.0)
        # bushings per bogie (layout.attachment_sites, suspension.SuspensionElements.build): air
        # springs outer and inner, then the lateral air suspension. The air springs act
        # at their midpoint in the suspension plane: a shear force applied at end sites
        # air_spring_height apart would add a couple h F_shear that no element carries.
        hl = g.lateral_spring_length / 2.0
        self.bush_bogie = np.repeat([0, 1], 3)
        ys = np.tile([g.Ly2, -g.Ly2, 0.0], 2)
        lat = np.tile([0.0, 0.0, hl], 2)
        self.top = np.stack([ys + lat, np.full(6, -g.Lz1)], axis=-1)
        self.bottom = np.stack([ys - lat, np.full(6, g.Lz2)], axis=-1)
        self.rest = self.top - self.bottom + np.stack(
            [np.zeros(6), np.full(6, g.Lz1 + g.Lz2)], axis=-1)
        spring = np.array([[s.K6, s.K1], [s.K6, s.K1], [s.K5, 0.0]])
        self.bush_k = np.tile(spring, (2, 1))
        # the air springs carry the car body at the model's gravity (suspension.py)
        weight = self.m_body * GRAVITY * self.share / 2.0 * (0.0 if elastic else 1.0)
        self.bush_f0 = np.stack([np.zeros(6), np.repeat(weight, 3) * np.tile([1, 1, 0], 2)],
                                axis=-1)
        # generalized-coordinate indices (y, z, theta) of each body station and bogie
        self.idx_body = np.array([[0, 1, 4], [2, 3, 4]])
        self.idx_bogie = np.array([[5, 6, 7], [8, 9, 10]])

    def _poses(self, q: np.ndarray):
        body = self.origin_body + q[[[0, 1], [2, 3]]]
        bogie = self.origin_bogie + q[[[5, 6], [8, 9]]]
        return body, q[4], bogie, q[[7, 10]]

    def tires(self, q: np.ndarray):
        """Deflection [m], normal load per wheel [N], contact point, bogie origin."""
        _, _, bogie, theta = self._poses(q)
        o, th = bogie[self.bogie], theta[self.bogie]
        c = o + _rot(th, self.centre)
        a = _rot(th, self.axis)
        gap = np.where(self.group == 0, c[:, 1], self.side * c[:, 0] - self.face)
        an = np.sum(a * self.normal, axis=-1)
        qf = np.sqrt(1.0 - an * an)
        delta = self.radius * qf - gap  # contact.contact_kinematics
        # unilateral radial spring (tires.kernels._normal)
        load = self.k * (delta if self.elastic else np.maximum(delta, 0.0))
        p = c + (gap / qf)[:, None] * (-self.normal + an[:, None] * a) / qf[:, None]
        return delta, load, p, o

    def residual(self, q: np.ndarray, a_nc: float, g_n: float) -> np.ndarray:
        """Generalized force on every coordinate (zero at equilibrium) [N, N m]."""
        out = np.zeros(11)
        body, th_body, bogie, th_bogie = self._poses(q)
        _, load, p, o = self.tires(q)
        f = (self.count * load)[:, None] * self.normal
        idx = self.idx_bogie[self.bogie]
        np.add.at(out, idx[:, 0], f[:, 0])
        np.add.at(out, idx[:, 1], f[:, 1])
        np.add.at(out, idx[:, 2], _cross(p - o, f))
        # bushings: deflection and force in the bogie's axes (suspension.bushing_forces)
        ob, ot = bogie[self.bush_bogie], body[self.bush_bogie]
        thb = th_bogie[self.bush_bogie]
        pt = ot + _rot(np.full(6, th_body), self.top)
        pb = ob + _rot(thb, self.bottom)
        d = _rot(-thb, pt - pb) - self.rest
        fw = _rot(thb, -self.bush_k * d + self.bush_f0)
        ib, ig = self.idx_body[self.bush_bogie], self.idx_bogie[self.bush_bogie]
        for k in (0, 1):
            np.add.at(out, ib[:, k], fw[:, k])
            np.add.at(out, ig[:, k], -fw[:, k])
        np.add.at(out, ib[:, 2], _cross(pt - ot, fw))
        np.add.at(out, ig[:, 2], -_cross(pb - ob, fw))
        return out + self.external(a_nc, g_n)

    def external(self, a_nc: float, g_n: float) -> np.ndarray:
        """Centrifugal and gravity loads at the COGs, per coordinate [N]."""
        out = np.zeros(11)
        m_body = self.m_body * self.share
        out[[0, 2]] = m_body * a_nc
        out[[1, 3]] = -m_body * g_n
        out[[5, 8]] = self.m_bogie * a_nc
        out[[6, 9]] = -self.m_bogie * g_n
        return out

    def jacobian(self, fun, q: np.ndarray) -> np.ndarray:
        """Central-difference Jacobian of ``fun`` at ``q``."""
        cols = []
        for j in range(q.size):
            dq = np.zeros(q.size)
            dq[j] = _STEP
            cols.append((fun(q + dq) - fun(q - dq)) / (2.0 * _STEP))
        return np.stack(cols, axis=-1)

    def solve(self, a_nc: float, g_n: float, q: np.ndarray | None = None) -> np.ndarray:
        """Equilibrium pose by Newton's method from ``q`` (or a settled guess)."""
        if q is None:
            q = np.zeros(11)
            sink = (self.m_body * self.share + self.m_bogie) * g_n / (4.0 * self.k[0])
            q[[1, 3]] = q[[6, 9]] = sink * -1.0
        scale = (self.m_body + 2.0 * self.m_bogie) * GRAVITY
        for _ in range(_MAX_ITER):
            r = self.residual(q, a_nc, g_n)
            if np.max(np.abs(r)) < _TOL * scale:
                return q
            J = self.jacobian(lambda x: self.residual(x, a_nc, g_n), q)
            dq = np.linalg.solve(J, r)
            q = q - dq
            if np.max(np.abs(dq)) < _TOL:  # [m, rad]: at round-off (very stiff elements)
                return q
        raise RuntimeError(f"static equilibrium not found at a_nc = {a_nc:g} m/s^2 "
                           f"(residual {np.max(np.abs(r)):.3g} N after {_MAX_ITER} steps)")

    def summary(self, q: np.ndarray, q0: np.ndarray):
        """(lateral (3,), roll (3,)) of pose q relative to q0, thesis order."""
        dq = q - q0
        y11 = self.share @ dq[[0, 2]]
        return np.array([y11, dq[5], dq[8]]), dq[[4, 7, 10]]


def _normal_gravity(cant: float, a_nc) -> np.ndarray:
    """g_n of the canted frame at a given a_nc [m/s^2] (eq. 2.58, exact form)."""
    th = math.atan(cant)
    return (GRAVITY + np.asarray(a_nc, float) * math.sin(th)) / math.cos(th)


def _entry_loads(load: np.ndarray) -> TireLoads:
    """TireLoads from per-entry wheel loads (..., 12) in _Planar order."""
    per = np.moveaxis(load.reshape(*load.shape[:-1], 2, 6), -2, -1)  # (..., 6, 2)
    return TireLoads(guide_outer=per[..., 2, :], guide_inner=per[..., 3, :],
                     stab_outer=per[..., 4, :], stab_inner=per[..., 5, :],
                     running_outer=per[..., 0, :], running_inner=per[..., 1, :])


class _LinearB:
    """Form "b" linearised about its equilibrium at a_nc = 0 on a cant.

    With ``geometric=False`` the response uses the elastic stiffness alone (the Jacobian
    of the model without gravity and preloads, at the nominal pose): no P-delta and no
    geometric stiffness of the side-tire preloads.
    """

    def __init__(self, params, preload: float, cant: float, geometric: bool = True,
                 curvature: float = 0.0):
        self.model = m = _Planar(params, preload, curvature=curvature)
        g_n = float(_normal_gravity(cant, 0.0))
        self.q0 = m.solve(0.0, g_n)
        self.load0 = m.tires(self.q0)[1]
        # d(load)/d(a_nc) with g_n following eq. 2.58: dg_n/da_nc = tan(theta) = cant
        dload = m.external(1.0, cant) - m.external(0.0, 0.0)
        if geometric:
            lin, at, g_lin = m, self.q0, g_n
        else:
            lin, at, g_lin = (_Planar(params, preload, elastic=True, curvature=curvature),
                              np.zeros(11), 0.0)
        J = lin.jacobian(lambda x: lin.residual(x, 0.0, g_lin), at)
        self.q1 = -np.linalg.solve(J, dload)
        self.load1 = lin.jacobian(lambda x: lin.tires(x)[1], at) @ self.q1

    def first_loss(self, group: int, direction: float = 1.0) -> float:
        """|a_nc| at which the first tire of ``group`` unloads, a_nc of sign ``direction``
        (+1 outward, -1 inward) [m/s^2]."""
        l1 = direction * self.load1
        sel = (self.model.group == group) & (l1 < 0.0)
        return float(np.min(-self.load0[sel] / l1[sel]))


def _limit_b(params, preload: float, cant: float, nonlinear: bool,
             geometric: bool, curvature: float = 0.0) -> ContactLimit:
    lin = _LinearB(params, preload, cant, geometric, curvature)
    m = lin.model
    a = lin.first_loss(2)
    q = lin.q0 + a * lin.q1
    delta, load = m.tires(lin.q0)[0] + a * (lin.load1 / m.k), lin.load0 + a * lin.load1
    if nonlinear:
        from scipy.optimize import brentq

        def margin(a):
            q = m.solve(a, float(_normal_gravity(cant, a)), lin.q0 + a * lin.q1)
            return float(np.min(m.tires(q)[0][m.group == 2]))

        hi = 1.5 * a
        while margin(hi) > 0.0:
            hi *= 1.5
        a = brentq(margin, 0.0, hi, xtol=1e-12, rtol=1e-12)
        q = m.solve(a, float(_normal_gravity(cant, a)), lin.q0 + a * lin.q1)
        delta, load, _, _ = m.tires(q)
    lost = int(np.argmin(np.where(m.group == 2, delta, np.inf)))
    lateral, roll = m.summary(q, lin.q0)
    dd = (delta - m.tires(lin.q0)[0]).reshape(2, 6)
    shift = (dd[:, 5] - dd[:, 4]) / 2.0
    side = "outer" if m.side[lost] > 0 else "inner"
    return ContactLimit("b", preload, float(a), side, lateral, roll, shift,
                        _entry_loads(load), lin.first_loss(1))


# --------------------------------------------------------------------------- public API

def contact_limit(preload: float, params, form: str = "b", cant: float = 0.0,
                  nonlinear: bool = False, geometric: bool = True,
                  curvature: float = 0.0) -> ContactLimit:
    """State at which the first stabilizing tire loses contact.

    Parameters
    ----------
    preload : float
        Preload of every guide and stabilizing tire [N].
    params : VehicleParams
        Vehicle parameters.
    form : {"b", "a"}, optional
        ``"a"`` thesis eq. 2.52-2.57 (cant-free), ``"b"`` the full model's statics
        (module docstring).
    cant : float, optional
        Superelevation ratio [-], form "b": sets the normal load
        g_n = (g + a_nc sin(theta)) / cos(theta), theta = arctan(cant).
    nonlinear : bool, optional
        Form "b": the exact large-angle equilibrium instead of its linearisation.
    geometric : bool, optional
        Form "b", linear: False drops the geometric stiffness (gravity P-delta and
        side-tire preloads), leaving the elastic response.
    curvature : float, optional
        Form "b": track curvature magnitude [1/m]. The guide tires at the bogie's ends
        then stand Lx4^2 kappa / 2 off the curved beam faces (eq. 2.44's chord term),
        which pushes the bogie's guide level inward; 0 (default) is the straight-beam
        statics.

    Returns
    -------
    ContactLimit
        The critical a_nc [m/s^2] and the vehicle's state there.

    Raises
    ------
    ValueError
        On a non-positive preload, a negative cant, an unknown form or a flag the
        form does not have.
    """
    preload, cant = _check(preload, form, cant, nonlinear, geometric)
    curvature = _check_curvature(form, curvature)
    if form == "a":
        return _limit_a(params, preload)
    return _limit_b(params, preload, cant, nonlinear, geometric, curvature)


def critical_acceleration(preload: float, params, form: str = "b", cant: float = 0.0,
                          nonlinear: bool = False, geometric: bool = True,
                          curvature: float = 0.0) -> float:
    """Unbalanced acceleration at which a stabilizing tire unloads.

    Parameters
    ----------
    preload : float
        Preload of every guide and stabilizing tire [N].
    params : VehicleParams
        Vehicle parameters.
    form : {"b", "a"}, optional
        As :func:`contact_limit`.
    cant : float, optional
        Superelevation ratio [-] (form "b").
    nonlinear, geometric : bool, optional
        As :func:`contact_limit`.
    curvature : float, optional
        Track curvature magnitude [1/m] (form "b"), as :func:`contact_limit`.

    Returns
    -------
    float
        Critical a_nc, outward in the canted frame [m/s^2] (thesis eq. 2.57).
    """
    return contact_limit(preload, params, form, cant, nonlinear, geometric, curvature).a_nc


def tire_loads(a_nc, preload: float, params, form: str = "b", cant: float = 0.0,
               nonlinear: bool = False, geometric: bool = True,
               curvature: float = 0.0) -> TireLoads:
    """Normal load on every tire as a function of a_nc.

    Parameters
    ----------
    a_nc : float or array_like
        Unbalanced lateral acceleration, outward in the canted frame [m/s^2].
    preload : float
        Preload of every guide and stabilizing tire [N].
    params : VehicleParams
        Vehicle parameters.
    form : {"b", "a"}, optional
        As :func:`contact_limit`.
    cant : float, optional
        Superelevation ratio [-] (form "b").
    nonlinear : bool, optional
        Form "b": exact equilibria with unilateral contacts, valid past the first loss
        of contact (one Newton solve per value, from the linear prediction).
    geometric : bool, optional
        As :func:`contact_limit`.
    curvature : float, optional
        Track curvature magnitude [1/m] (form "b"), as :func:`contact_limit`.

    Returns
    -------
    TireLoads
        Loads [N] of shape ``np.shape(a_nc) + (2,)``.
    """
    preload, cant = _check(preload, form, cant, nonlinear, geometric)
    curvature = _check_curvature(form, curvature)
    a = np.asarray(a_nc, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError("a_nc must be finite")
    if form == "a":
        x0, x1 = _response_a(params, preload)
        return _loads_a(params, preload, x0 + a[..., None] * x1)
    lin = _LinearB(params, preload, cant, geometric, curvature)
    if not nonlinear:
        return _entry_loads(lin.load0 + a[..., None] * lin.load1)
    m, out = lin.model, []
    for value in a.ravel():  # Newton from the linear prediction
        q = m.solve(float(value), float(_normal_gravity(cant, value)), lin.q0 + value * lin.q1)
        out.append(m.tires(q)[1])
    return _entry_loads(np.array(out).reshape(*a.shape, 12))


def unbalanced_acceleration(speed, radius, cant, exact: bool = True):
    """Unbalanced lateral acceleration in a curve, thesis eq. 2.58.

    Parameters
    ----------
    speed : float or array_like
        Vehicle speed [m/s].
    radius : float or array_like
        Curve radius [m], > 0.
    cant : float or array_like
        Superelevation ratio [-]; cant angle theta = arctan(cant).
    exact : bool, optional
        True: a_nc = V^2 / R cos(theta) - g sin(theta), the lateral component in the
        canted frame; False: the thesis's small-angle a_nc = V^2 / R - g theta.

    Returns
    -------
    float or numpy.ndarray
        a_nc, outward [m/s^2].
    """
    v, r, th = _curve_args(speed, radius, cant)
    if exact:
        return v**2 / r * np.cos(th) - GRAVITY * np.sin(th)
    return v**2 / r - GRAVITY * th


def _curve_args(speed, radius, cant):
    v, r, c = (np.asarray(x, dtype=float) for x in (speed, radius, cant))
    if not (np.all(np.isfinite(v)) and np.all(v >= 0.0)):
        raise ValueError(f"speed must be finite and >= 0 m/s, got {speed!r}")
    if not (np.all(np.isfinite(r)) and np.all(r > 0.0)):
        raise ValueError(f"radius must be finite and > 0 m, got {radius!r}")
    if not (np.all(np.isfinite(c)) and np.all(c >= 0.0)):
        raise ValueError(f"cant must be a finite superelevation ratio >= 0, got {cant!r}")
    return v, r, np.arctan(c)


def max_curving_speed_quasistatic(radius: float, cant: float, preload: float, params,
                                  form: str = "b", exact: bool = True) -> float:
    """Highest speed before a stabilizing tire unloads, eq. 2.59.

    The thesis's eq. 2.59, V = sqrt(((P - b_bar) / (m11 a_bar) +- g theta_se) R), is
    eq. 2.58 solved for V at a_nc = +-a_crit: the + sign (net outward a_nc = a_crit) is
    the maximum speed, the - sign (net inward, on a cant steeper than the speed needs)
    the minimum, :func:`min_curving_speed_quasistatic`.

    Parameters
    ----------
    radius : float
        Curve radius [m].
    cant : float
        Superelevation ratio [-]; theta = arctan(cant).
    preload : float
        Preload of every guide and stabilizing tire [N].
    params : VehicleParams
        Vehicle parameters.
    form : {"b", "a"}, optional
        Which critical a_nc (:func:`contact_limit`).
    exact : bool, optional
        True: V = sqrt(R (a_crit + g sin(theta)) / cos(theta)) (eq. 2.58 exact);
        False: V = sqrt(R (a_crit + g theta)), the thesis's small-angle form.

    Returns
    -------
    float
        Maximum quasi-static curving speed [m/s].
    """
    _, r, th = _curve_args(0.0, radius, cant)
    # form "b" on the circle carries its chord term (curvature 1/R)
    kappa = 1.0 / r if form == "b" else 0.0
    a = critical_acceleration(preload, params, form, float(cant), curvature=kappa)
    if exact:
        return float(np.sqrt(r * (a + GRAVITY * np.sin(th)) / np.cos(th)))
    return float(np.sqrt(r * (a + GRAVITY * th)))


def min_curving_speed_quasistatic(radius: float, cant: float, preload: float, params,
                                  form: str = "b", exact: bool = True) -> float:
    """Lowest speed before a stabilizing tire unloads on a cant.

    The - sign of eq. 2.59: the net inward a_nc at which the outer stabilizing tire
    unloads (form "a" is mirror-symmetric, -a_crit; form "b" on the circle is not: the
    chord term pushes the guide level inward); 0 when the vehicle can stand on the cant.

    Parameters
    ----------
    radius, cant, preload, params, form, exact
        As :func:`max_curving_speed_quasistatic`.

    Returns
    -------
    float
        Minimum quasi-static curving speed [m/s].
    """
    _, r, th = _curve_args(0.0, radius, cant)
    if form == "b":
        preload, cant_ = _check(preload, form, cant, False, True)
        a = _LinearB(params, preload, cant_, True, 1.0 / r).first_loss(2, -1.0)
    else:
        a = critical_acceleration(preload, params, form, float(cant))
    lift = GRAVITY * (np.sin(th) if exact else th)
    if lift <= a:
        return 0.0
    if exact:
        return float(np.sqrt(r * (lift - a) / np.cos(th)))
    return float(np.sqrt(r * (lift - a)))


def table_2_4(params) -> list[tuple[float, float, float, float]]:
    """Thesis Table 2.4 recomputed with forms "a" and "b".

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.

    Returns
    -------
    list of tuple
        Per preload of Table 2.4: (pre-compression P / K4 [mm], preload [kN],
        a_crit form "a" [m/s^2], a_crit form "b" [m/s^2]).
    """
    K4 = params.tires.stabilizing.K4
    return [(1e3 * P / K4, P / 1e3, critical_acceleration(P, params, "a"),
             critical_acceleration(P, params, "b")) for P in TABLE_2_4_PRELOADS]
