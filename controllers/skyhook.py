"""Skyhook control of the MR dampers, and the body-motion estimator.

Skyhook after Karnopp, Crosby and Harwood (1974).

Skyhook asks every damper for the force of a damper hung from the sky on the body end,
tension f = c_sky v_b (the thesis's sign, eq. 2.6: f > 0 pulls the two ends together),
v_b the absolute velocity of the body end of the damper along the damper axis (bottom ->
top: +z for the vertical dampers, +y for the lateral ones; extension positive). A damper
can give that force only while it dissipates, tension with the sign of the stroke rate:
the semi-active condition v_b * stroke_rate > 0. There the voltage is

- ``continuous``: the inverse of the damper model (thesis eq. 2.13,
  :func:`monorail_sim.dampers.desired_voltage`) for f = c_sky v_b, with the internal state z
  from the observer z_dot = x_dot - a0 |x_dot| z (thesis eq. 4.32), clipped to [0, V_max]
  (every clipped sample counted);
- ``on_off``: V_max;

and 0 V everywhere else.

The body velocity is not measured: :class:`BodyMotionEstimator` integrates the
accelerometers through the band-pass F(s) of :func:`motion_filter` (it takes out gravity,
the quasi-static curving acceleration and the integrators' drift) and carries the three
accelerometers' readings over to each damper's body end by rigid-body kinematics.

Limits of the estimate on the vehicle: the three accelerometers stand on the floor's
centreline, so the roll of the car body is taken from the vertical dampers' strokes, i.e.
relative to the bogies. The bogies roll with the body in the low sway-roll mode (0.44 Hz,
both about 4 mrad on the R 200 m route), so the lateral body-end velocity keeps the part
of the accelerometers' tilt g sin(roll) and of the roll rate that the bogies share. And an
accelerometer cannot tell the curving acceleration (V^2 kappa less g sin(cant)) from the
body's own: F removes it where it is steady or grows linearly, but its corners at the ends
of the transitions leave transients of the high-pass poles. On the R 200 m route at 15 m/s
the lateral estimate is 0.013 m/s RMS on the first straight and swings to 0.16 m/s at the
transitions, the vertical ones stay at 0.007-0.010 m/s RMS throughout (they correlate at
0.91-0.93 with the band-passed true velocity).
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from controllers.kernels import library
from monorail_sim.control import Controller, Design, Measurements
from monorail_sim.dampers import lugre, nominal_parameters
from monorail_sim.vehicle import names

#: Skyhook modes.
MODES = ("on_off", "continuous")
# ISO 80000-3 standard acceleration of gravity [m/s^2]: the accelerometers' z reading at rest
STANDARD_GRAVITY = 9.80665
# logged states per damper and their units (tension_desired is 0 in on_off mode)
_STATES = {"body_velocity": "m/s", "tension_desired": "N", "clipped": "-"}


# ---- the estimator ----------------------------------------------------------------------
def motion_filter(highpass: float, lowpass: float, dt: float):
    """Discrete filter bank behind the body-motion estimate.

    Continuous cascade (exact zero-order-hold discretisation at ``dt``)::

        x0' = w_h (u - x0),   x_j' = x_{j-1} - w x_j   (j = 1..4)
        x4 = w_h / ((s + w_h) (s + w)^4) u,   w = 2 pi highpass, w_h = 2 pi lowpass

    with outputs y_k = s^k x4 (k = 0..4). From an acceleration a, k = 2, 3, 4 give the
    estimates F x, F v, F a of the position, velocity and acceleration, for the band-pass
    F(s) = (s / (s + w))^4 w_h / (s + w_h); from any signal u, k = 4 gives F u. F passes
    the band of the suspension modes nearly unchanged (gain 0.90 and a 50 deg lead at
    0.44 Hz, 0.99 and 14 deg at 1.36 Hz for the defaults 0.1 and 30 Hz) and removes
    constants and ramps of the acceleration (gravity, the curve's steady lateral
    acceleration and its growth along a transition).

    Parameters
    ----------
    highpass : float
        Corner of the four high-pass poles [Hz].
    lowpass : float
        Corner of the low-pass pole [Hz].
    dt : float
        Sample period [s].

    Returns
    -------
    Ad : numpy.ndarray
        (5, 5) discrete state matrix.
    Bd : numpy.ndarray
        (5,) discrete input vector.
    C : numpy.ndarray
        (5, 5) output rows for y_0..y_4 (y_k = s^k x4; all strictly proper).
    """
    w, wh = 2.0 * math.pi * highpass, 2.0 * math.pi * lowpass
    A = np.zeros((5, 5))
    A[0, 0] = -wh
    for j in range(1, 5):
        A[j, j - 1], A[j, j] = 1.0, -w
    B = np.zeros(5)
    B[0] = wh
    # s^k x4 = ((s + w) - w)^k x4 = sum_j C(k, j) (-w)^(k-j) x_(4-j), as (s + w) x_j = x_(j-1)
    C = np.zeros((5, 5))
    for k in range(5):
        for j in range(k + 1):
            C[k, 4 - j] += math.comb(k, j) * (-w) ** (k - j)
    aug = np.zeros((6, 6))
    aug[:5, :5], aug[:5, 5] = A * dt, B * dt
    e = expm(aug)
    return e[:5, :5], e[:5, 5].copy(), C


class FilterBank:
    """The :func:`motion_filter` applied to several signals at once.

    Parameters
    ----------
    n : int
        Number of signals.
    highpass, lowpass : float
        Corners [Hz].
    dt : float
        Sample period [s].
    from_rest : bool
        Start from zero states; otherwise from the steady state of the first input (as
        if it had been held since ever).
    """

    def __init__(self, n: int, highpass: float, lowpass: float, dt: float,
                 from_rest: bool = False) -> None:
        self.Ad, self.B, self.C = (np.ascontiguousarray(m)
                                   for m in motion_filter(highpass, lowpass, dt))
        self.x = np.zeros((n, 5))
        self._bind_kernel()
        self._started = bool(from_rest)
        self._from_rest = bool(from_rest)
        # steady state for a constant input: x = (I - Ad)^-1 Bd u
        self._steady = np.linalg.solve(np.eye(5) - self.Ad, self.B)

    def _bind_kernel(self) -> None:
        """The compiled step's operands (``plugins/src/filters.cc``): the bank's arrays."""
        self._step_args = (self.x.shape[0], self.x.ctypes.data, self.Ad.ctypes.data,
                           self.B.ctypes.data)

    def reset(self) -> None:
        """Forget the inputs (the next one is taken as held since ever)."""
        self.x[...] = 0.0
        self._started = self._from_rest

    def update(self, u: np.ndarray) -> None:
        """Advance one sample with the input ``u`` held over it."""
        if not self._started:  # no start-up transient: as if u had always been there
            np.multiply(u[:, None], self._steady[None, :], out=self.x)
            self._started = True
        library().monorail_bank_step(*self._step_args, _pointer(u, self.x.shape[0]))

    def output(self, k: int, out: np.ndarray | None = None) -> np.ndarray:
        """Output y_k = s^k x4 of every signal (:func:`motion_filter`)."""
        out = np.zeros(self.x.shape[0]) if out is None else out
        library().monorail_bank_output(self.x.shape[0], self.x.ctypes.data,
                                        self.C[k].ctypes.data, _pointer(out, out.size, True))
        return out


def _pointer(a: np.ndarray, size: int, writable: bool = False) -> int:
    """Address of a float64 C-contiguous array of ``size`` values, for the kernels."""
    if (a.dtype != np.float64 or not a.flags.c_contiguous or a.size != size
            or (writable and not a.flags.writeable)):
        raise ValueError(f"expected a C-contiguous float64 array of {size} values, got "
                         f"{a.dtype} {a.shape}")
    return a.ctypes.data


@dataclass(frozen=True)
class DamperGeometry:
    """Linear maps from the sensors to the dampers' body-end motion.

    Attributes
    ----------
    G_acc : numpy.ndarray
        (n_dampers, 3 n_accelerometers): body-end motion along the damper axis per
        flattened accelerometer channel (row-major: sensor, then x, y, z).
    G_roll : numpy.ndarray
        (n_dampers,): body-end motion per unit body roll (rad, rad/s, rad/s^2).
    roll : numpy.ndarray
        (n_dampers,): body roll relative to the bogies from the strokes, roll = roll . stroke
        [rad/m] (zeros where no vertical damper pair exists).
    tilt : numpy.ndarray
        (3 n_accelerometers,): the reading of each channel per unit body roll at rest,
        g on the y channels (a rolled accelerometer reads g sin(roll) on its y axis).
    """

    G_acc: np.ndarray
    G_roll: np.ndarray
    roll: np.ndarray
    tilt: np.ndarray


def damper_geometry(design: Design) -> DamperGeometry:
    """Maps from the sensors to the dampers' body-end motion.

    Rigid car body with the motion u = [v (3), omega (3)] of its COG, body axes. An
    accelerometer at p reads (after integration) e_j . v + (p x e_j) . omega on axis j;
    the body end r of a damper with axis n moves along it with n . v + (r x n) . omega.
    The three accelerometers stand on the car floor's centreline, so they see every body
    motion except the roll rate omega_x (it enters their y readings only together with
    v_y); the roll is taken from the vertical dampers' strokes,
    roll ~ (stroke_L - stroke_R) / (y_L - y_R), averaged over the bogies (the roll of the
    bogie, held by the guide and stabilizing tires, 6.7 Hz, neglected). The same roll
    corrects the lateral readings for the tilt of the accelerometers, g sin(roll).

    Parameters
    ----------
    design : Design
        Plant ``quarter_car`` (one sensor on the sprung mass, its vertical reading is the
        damper's top motion) or ``vehicle`` (its ``accelerometers`` and ``dampers``
        mounts).

    Returns
    -------
    DamperGeometry

    Raises
    ------
    ValueError
        If the design has not the mounts.
    """
    if design.plant == "quarter_car":
        if len(design.damper_names) != 1:
            raise ValueError("quarter car: expected one damper, got "
                             f"{len(design.damper_names)}")
        return DamperGeometry(np.array([[0.0, 0.0, 1.0]]), np.zeros(1), np.zeros(1),
                              np.zeros(3))
    acc = [a.position for a in design.need("accelerometers", "skyhook")]
    mounts = {m.name: m for m in design.need("dampers", "skyhook")}
    nd = len(design.damper_names)
    r = np.array([mounts[d].position for d in design.damper_names], dtype=float).reshape(nd, 3)
    n = np.array([mounts[d].axis for d in design.damper_names], dtype=float).reshape(nd, 3)
    eye = np.eye(3)
    rows = [np.concatenate([eye[j], np.cross(pk, eye[j])]) for pk in acc for j in range(3)]
    M = np.vstack(rows + [np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0])])
    roll = np.zeros(nd)
    index = {d: i for i, d in enumerate(design.damper_names)}
    pairs = 0
    for bogie in names.BOGIES:
        right, _, left = names.mr_dampers(bogie)
        if right in index and left in index:
            iR, iL = index[right], index[left]
            span = r[iL, 1] - r[iR, 1]
            roll[iL] += 1.0 / span
            roll[iR] -= 1.0 / span
            pairs += 1
    roll /= max(pairs, 1)
    J = np.hstack([n, np.cross(r, n)])
    G = J @ np.linalg.pinv(M)
    tilt = np.zeros(3 * len(acc))
    tilt[1::3] = STANDARD_GRAVITY
    return DamperGeometry(np.ascontiguousarray(G[:, :-1]), G[:, -1].copy(), roll, tilt)


class BodyMotionEstimator:
    """Motion of every damper's body end, from the sensors.

    Position, velocity and acceleration estimates F x, F v, F a (the band-pass F(s) of
    :func:`motion_filter`) of the body end, absolute (track frame), along the damper axis,
    extension direction, from the accelerometers and the strokes (:func:`damper_geometry`).
    The stroke rates enter the same filters as the accelerometers, as the acceleration
    (stroke_rate_k - stroke_rate_(k-1)) / dt whose held integral is the stroke rate
    itself (piecewise linear between the samples).

    Parameters
    ----------
    design : Design
        What the controller was given at reset.
    highpass, lowpass : float
        Filter corners [Hz].

    Attributes
    ----------
    position, velocity, acceleration : numpy.ndarray
        (n_dampers,) estimates after the last :meth:`update` [m, m/s, m/s^2].
    """

    def __init__(self, design: Design, highpass: float, lowpass: float) -> None:
        geo = damper_geometry(design)
        self.geometry = geo
        G_acc = geo.G_acc
        G_stroke = np.outer(geo.G_roll, geo.roll)
        nd, na = G_acc.shape
        self.n_channels = na
        self.dt = design.sample_time
        self.use_strokes = bool(np.any(G_stroke))
        # specific force of the body at rest (z channels of the vehicle's accelerometers);
        # the quarter car's reading is already relative to its static equilibrium
        self.gravity = np.zeros(na)
        if design.plant == "vehicle":
            self.gravity[2::3] = STANDARD_GRAVITY
        self.G = np.ascontiguousarray(np.hstack([G_acc, G_stroke]) if self.use_strokes
                                      else G_acc)
        self._bank = FilterBank(self.G.shape[1], highpass, lowpass, self.dt, from_rest=True)
        self._u = np.zeros(self.G.shape[1])
        self._last_rate = np.zeros(nd)
        self._started = False
        self.position = np.zeros(nd)
        self.velocity = np.zeros(nd)
        self.acceleration = np.zeros(nd)
        # this sample's readings, in a buffer of the kernels' (all fixed arrays)
        self._reading = np.zeros(na + 2 * nd)
        self._tilt, self._roll = (np.ascontiguousarray(v, dtype=float) for v in (geo.tilt,
                                                                                   geo.roll))
        self._bind_kernel()

    def _bind_kernel(self) -> None:
        """The compiled kernels' operands (``plugins/src/filters.cc``): its arrays."""
        na, nd, r, bank = self.n_channels, self.position.size, self._reading, self._bank
        # one call a sample (monorail_estimator_update): ctypes converts few arguments fast
        self._sizes = np.array([na, nd, self._u.size, nd, 0], dtype=np.intc)
        arrays = (r, r[na:], r[na + nd:], self.gravity, self._tilt, self._roll,
                  self._last_rate, self._u, bank.x, bank.Ad, bank.B, self.G, bank.C,
                  self.position, self.velocity, self.acceleration)
        for a in arrays:
            _pointer(a, a.size)
        self._arrays = (ctypes.c_void_p * len(arrays))(*(a.ctypes.data for a in arrays))
        self._update = library().monorail_estimator_update

    def reset(self) -> None:
        """Forget the past."""
        self._bank.reset()
        self._started = False
        for a in (self.position, self.velocity, self.acceleration):
            a[:] = 0.0

    def update(self, meas: Measurements) -> None:
        """Take one sample of the sensors."""
        a = np.ascontiguousarray(meas.accel, dtype=float).reshape(-1)
        if a.size != self.n_channels:
            raise ValueError(f"accel: expected {self.n_channels // 3} accelerometers, "
                             f"got shape {meas.accel.shape}")
        if not self._started and not np.any(a):
            # no reading yet (the co-simulation's first sample comes before MuJoCo has
            # computed its sensors): the body is taken at rest until the first one
            return
        na, nd, r = self.n_channels, self.position.size, self._reading
        r[:na], r[na:na + nd], r[na + nd:] = a, meas.stroke, meas.stroke_rate
        self._sizes[4] = self._started
        self._update(self._sizes.ctypes.data, self.dt, ctypes.addressof(self._arrays))
        self._started = True


# ---- skyhook ----------------------------------------------------------------------------
def check_corners(highpass: float, lowpass: float) -> None:
    """Validate the estimator's corners [Hz].

    Raises
    ------
    ValueError
        Unless both are finite and > 0 and the low-pass is above 10 x the high-pass.
    """
    for name, value in (("highpass_frequency", highpass), ("lowpass_frequency", lowpass)):
        if isinstance(value, bool) or not isinstance(value, int | float) \
                or not math.isfinite(value) or value <= 0.0:  # fmt: skip
            raise ValueError(f"{name}: must be a finite number > 0 Hz, got {value!r}")
    if lowpass <= 10.0 * highpass:
        raise ValueError(f"lowpass_frequency: must exceed 10 x highpass_frequency "
                         f"({10 * highpass:g} Hz) to leave a pass band, got {lowpass:g}")


def check_sample_time(design: Design, lowpass: float) -> None:
    """Refuse a sample rate too slow for the low-pass corner.

    Raises
    ------
    ValueError
        If ``lowpass`` is not below the Nyquist frequency of ``design.sample_time``.
    """
    nyquist = 0.5 / design.sample_time
    if lowpass >= nyquist:
        raise ValueError(f"lowpass_frequency: must be below the Nyquist frequency "
                         f"{nyquist:g} Hz of the {design.sample_time:g} s sample period, "
                         f"got {lowpass:g}")


@dataclass(frozen=True)
class SkyhookParams:
    """Parameters of :class:`Skyhook`.

    Parameters
    ----------
    mode : str
        ``continuous`` (force c_sky v_b through the damper model) or ``on_off``
        (V_max or 0 V).
    c_sky : float, optional
        Sky damping coefficient [N s/m] (continuous mode). Default: the design damper's
        own viscous damping at V_max, sigma_1 + sigma_2 + sigma_b V_max of its scaled
        LuGre model (thesis eq. 2.6, Table 2.1): 1786 N s/m for the rig's damper, 17.9
        kN s/m for the vehicle's x10 damper.
    highpass_frequency : float
        Corner of the estimator's high-pass poles [Hz]. Estimate: 0.1 Hz, a decade below
        the quarter car's body mode (1.36 Hz) and a quarter of the vehicle's lowest
        (lateral, 0.44 Hz).
    lowpass_frequency : float
        Corner of the estimator's low-pass pole [Hz]. Estimate: 30 Hz, above the wheel-hop
        (9 Hz) and bogie modes (<= 6.8 Hz), takes out sensor noise.
    """

    mode: str = "continuous"
    c_sky: float | None = None
    highpass_frequency: float = 0.1
    lowpass_frequency: float = 30.0

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode: must be one of {', '.join(MODES)}, got {self.mode!r}")
        c = self.c_sky
        if c is not None and (isinstance(c, bool) or not isinstance(c, int | float)
                              or not math.isfinite(c) or c <= 0.0):  # fmt: skip
            raise ValueError(f"c_sky: must be a finite number > 0 N s/m, got {self.c_sky!r}")
        check_corners(self.highpass_frequency, self.lowpass_frequency)


class Skyhook(Controller):
    """Skyhook control, continuous or on-off, one damper at a time."""

    Params = SkyhookParams

    def check(self, design: Design) -> None:
        check_sample_time(design, self.params.lowpass_frequency)

    def reset(self, design: Design) -> None:
        super().reset(design)
        p = self.params
        self.damper = design.need("damper_params", "skyhook")
        self.model = self.damper.lugre_scaled()
        self.a0 = self.model.a0
        _, theta2 = nominal_parameters(self.damper)
        self.c_sky = (float(theta2[0] + theta2[1] * design.v_max) if p.c_sky is None
                      else float(p.c_sky))
        self.estimator = BodyMotionEstimator(design, p.highpass_frequency,
                                             p.lowpass_frequency)
        n = len(design.damper_names)
        self.z = np.zeros(n)
        self.tension_desired = np.zeros(n)
        self.voltage = np.zeros(n)
        self.clipped = np.zeros(n)
        self._keys = [(f"{d}/{k}", k, i) for i, d in enumerate(design.damper_names)
                      for k in _STATES]

    def step(self, meas: Measurements) -> np.ndarray:
        est = self.estimator
        est.update(meas)
        rate = np.asarray(meas.stroke_rate, dtype=float)
        # the observer's z at the end of the coming step, where the damper model is evaluated
        self.z[:] = lugre.z_update(self.z, rate, self.design.sample_time, self.a0)
        vb = est.velocity
        active = vb * rate > 0.0
        if self.params.mode == "on_off":
            self.voltage[:] = np.where(active, self.design.v_max, 0.0)
            return self.voltage.copy()
        tension = np.where(active, self.c_sky * vb, 0.0)
        self.tension_desired[:] = tension
        # monorail_sim.dampers.desired_voltage of the design damper (its scaled LuGre model)
        v, clipped = lugre.desired_voltage(self.model, self.design.v_max, tension, rate, self.z)
        v = np.where(active, v, 0.0)
        self.clipped += active & clipped
        self.voltage[:] = v
        return self.voltage.copy()

    def internal_state(self) -> dict[str, float]:
        """Per damper: body velocity, desired tension, clipped samples."""
        values = {"body_velocity": self.estimator.velocity,
                  "tension_desired": self.tension_desired, "clipped": self.clipped}
        return {key: float(values[k][i]) for key, k, i in self._keys}

    def state_units(self) -> dict[str, str]:
        return {key: _STATES[k] for key, k, _ in self._keys}
