"""QLF adaptive control of the MR dampers (thesis Sec. 4.1).

Adaptive control based on a quadratic Lyapunov function, eq. 4.1-4.10.

What is implemented
-------------------
One loop per MR damper on the local suspension dynamics of the damper's body end (the
quarter car's sprung mass; on the vehicle, the car body seen at each damper's top), in the
thesis's notation with the damper tension f (eq. 2.6, f > 0 pulls the ends together) and
H = -1 (the tension pulls the body end down the damper axis)::

    m x_dd = -k S - c S_dot + H f                       (local model, S the stroke)
    e = x - x_d, x_d = 0                                 (eq. 4.1)
    r = e_dot + alpha e                                  (eq. 4.2)
    m r_dot = psi phi + H f,  psi = [alpha x_dot, -S, -S_dot],  phi = [m, k, c]   (4.3-4.5)
    f = rho_1 theta_1 + rho_2 theta_2                    (eq. 2.8-2.11)
    z_hat_dot = S_dot - a0 |S_dot| z_hat                 (observer, eq. 4.32)
    chi = th11 z_hat - th13 |S_dot| z_hat + th21 S_dot   (eq. 4.7)
    u = (th12 z_hat + th22 S_dot) v                      (eq. 4.8)
    H u = -{K r + H chi + psi phi_hat + H (th11 zeta_1 + th12 zeta_2 v - th13 |S_dot| zeta_3)}
                                                         (eq. 4.9)
    v = -(K r + H chi + psi phi_hat + H (th11 zeta_1 - th13 |S_dot| zeta_3))
        / (H (th12 z_hat + th22 S_dot + th12 zeta_2))    (eq. 4.10)

(all theta hatted), v clipped to [0, V_max] (clipped samples counted). The thesis prints no
update laws for Sec. 4.1 (they are in Yildiz et al. 2015, its ref. A4); the ones used here
are those of its Sec. 4.2 (eq. 4.32-4.41) with z_2 -> r and h -> H, which make the QLF
V = 1/2 m r^2 + 1/2 phi~' G_phi^-1 phi~ + 1/2 theta2~' G_2^-1 theta2~
    + sum_j [theta1j~^2 / (2 g_j) + theta1j (z~ - zeta_j)^2 / (2 lambda)] + 1/2 z~^2
decrease as V_dot = -K r^2 - a0 |S_dot| (z~^2 + sum_j theta1j (z~ - zeta_j)^2 / lambda)::

    phi_hat_dot    = G_phi psi' r                 th21,22_hat_dot = G_2 rho_2' H r
    th11_hat_dot   = g_1 (z_hat + zeta_1) H r     th12_hat_dot    = g_2 v (z_hat + zeta_2) H r
    th13_hat_dot   = -g_3 |S_dot| (z_hat + zeta_3) H r
    zeta_1_dot = lambda H r - a0 |S_dot| zeta_1,  zeta_2_dot = lambda v H r - a0 |S_dot| zeta_2,
    zeta_3_dot = -lambda |S_dot| H r - a0 |S_dot| zeta_3               (eq. 4.38, 4.40)

(lambda = 1 in the thesis; it is the weight of the filter terms in V, free in the proof).

Departures, and why
-------------------
1. Printing slips: eq. 4.3 writes + C x_dot + K x for the restoring terms (they are -C x_dot
   - K x, eq. 2.48 has the same slip); eq. 4.34 writes theta_2, theta_1j for their errors
   theta~ and calls G_phi G_1; eq. 4.37-4.38 carry a transpose on theta2~_dot. Corrected.
2. Eq. 4.9-4.10 divide by H, a 15 x 6 matrix on the vehicle: six voltages cannot cancel
   fifteen error equations, and the 15-DOF states (bogie pitch and yaw, absolute roll) are
   not observable from three centreline accelerometers and six strokes. So the vehicle
   runs one loop per damper on its local dynamics, as the thesis's own BLF does (Sec. 4.2,
   eq. 4.23): m, k, c of damper i start from the 15-DOF model as the body's apparent mass
   1 / (J_i M^-1 J_i'), and the suspension's point stiffness and damping
   1 / (J_i K^-1 J_i'), 1 / (J_i C^-1 J_i') (bogies held) at its top along its axis.
3. The positions and velocities are estimated (:class:`~controllers.skyhook.
   BodyMotionEstimator`): x, x_dot, x_dd are the band-passed F x, F v, F a, and S, S_dot in
   psi are F S, F S_dot (the static and curving offsets of the strokes removed).
4. A semi-active damper cannot give the force of eq. 4.9 whenever it would have to push
   energy in: v is clipped, and then V_dot = -K r^2 + r H b (v - v_eq4.10) with no sign.
   The thesis's (tracking-error) laws are applied only on the samples where eq. 4.10 was
   not clipped, where its Lyapunov argument holds exactly.
5. Without a force sensor the estimates are not identifiable as a whole: m x_dd + k S +
   c S_dot + f = 0 is homogeneous in (m, k, c, theta), so lambda (m, k, c, theta) fits the
   data as well, and in closed loop r -> 0 stops the tracking laws wherever phi_hat is
   along phi. k (and, by default, c, which shares the regressor S_dot with theta_21) is
   therefore held at its design value as the anchor of the scale, and the estimates of m
   and theta converge through a composite term (Slotine and Li 1989, composite adaptive
   control): a least-squares identifier on the prediction error of the band-passed local
   equation, F(m x_dd + k S + c S_dot + f) = 0, added to the tracking laws. With the
   identifier's covariance P it adds -e^2 / (1 + w' P w) to V_dot of the parameter part
   1/2 p~' P^-1 p~. Estimates are kept in [bounds] x their initial values (projection).
   The identifier's row pairs this sample's acceleration and strokes with the damper
   regressors of the previous sample (the force they gave acted in between).
6. z in rho_1 is the observer's z_hat (eq. 4.32, a0 known) evaluated at the end of the
   coming sample, where the damper model gives its force; the same z_hat enters chi, u.

What it gives (tests/test_qlf.py; ISO 8608 class B, 10 m/s, 20 s, rig of Table 5.1 with
the Table 2.1 damper): with 10 % more sprung mass and a damper 0.85 x the design's, the
errors of m, theta11, theta12, theta21, theta22 fall from 9.1 / 17.6 % to 0.2-2 % (theta13
= sigma_1 a0, whose force sigma_1 |S_dot| is ~0.1 N of ~200 N, is not identified). The
thesis's laws alone (``identifier: off``) hardly move at the default gain and drift to the
bounds at gains >= 300. Sensor noise (``thesis_eq3_6``) biases the identifier (errors in
the regressors): m then ends 9 % off with the 30 Hz estimator, 4 % with a 10 Hz one. The
QLF regulates the body's displacement (thesis Sec. 4.1): its RMS sprung acceleration is
about 1.5 % above that of the damper left at 0 V and half that of the damper held at
1.5 V (the thesis's passive, Table 5.2).
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

import numpy as np

from controllers.kernels import library
from monorail_sim.control import Controller, Design, Measurements
from controllers.skyhook import (
    BodyMotionEstimator,
    FilterBank,
    check_corners,
    check_sample_time,
)
from monorail_sim.dampers import nominal_parameters

#: Estimated parameters per damper, in state order, with units.
ESTIMATES = {"mass": "kg", "stiffness": "N/m", "damping": "N s/m", "theta11": "N/m",
             "theta12": "N/(m V)", "theta13": "N s/m^2", "theta21": "N s/m",
             "theta22": "N s/(m V)"}
_NAMES = tuple(ESTIMATES)
#: Other logged states per damper.
OTHER_STATES = {"z_hat": "m", "r": "m/s", "clipped": "-"}
INITIAL = ("design", "thesis_table_5_1")
IDENTIFIER = ("auto", "on", "off")
# identified by the least-squares identifier: m and the damper parameters (k, c anchored)
_IDENTIFIED = np.array([0, 3, 4, 5, 6, 7], dtype=np.int64)


def _positive(name: str, value, unit: str, allow_zero: bool = False) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) \
            or value < 0.0 or (value == 0.0 and not allow_zero):  # fmt: skip
        rule = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name}: must be a finite number {rule} {unit}, got {value!r}")


@dataclass(frozen=True)
class QLFParams:
    """Parameters of :class:`QLF`.

    Parameters
    ----------
    alpha : float
        Gain alpha of the filtered error r = e_dot + alpha e (eq. 4.2) [1/s]. Estimate:
        the thesis gives none; 1 1/s keeps r close to the body velocity in the band of the
        suspension modes (0.44-2.5 Hz) while pulling slow drifts of the body back.
    kappa : float
        Feedback gain per unit mass, K = kappa m_0 (eq. 4.9) [1/s]: the rate at which eq.
        4.9 asks r to decay. Estimate: the thesis gives none for the QLF; 5 1/s (see the
        module docstring: larger gains cost comfort on the rig).
    tracking_gain : float
        gamma of the tracking (thesis) update laws [s^3/m^2]: G_j = gamma Phi0_j^2 / m_0
        for every adapted parameter j (Phi0 its initial value), so that the relative rate of
        estimate j is gamma (its force share / m_0) r. Estimate: 1.
    identifier : str
        The least-squares identifier of departure 5 (composite adaptation): ``on``,
        ``off`` (the thesis's tracking laws alone) or ``auto``: on where the local model is
        the plant's own equation (the quarter car), off on the vehicle, where the local
        model leaves out the coupling of the car body's motions and the identifier would
        fit effective values that are no physical parameter (it pins them to the bounds).
    forgetting_time : float
        Memory of the identifier (forgetting factor exp(-T / forgetting_time)) [s].
        Estimate: 10 s, a few hundred body-mode periods.
    prior_std : float
        Relative standard deviation of the initial estimates [-]. Estimate: 0.3, twice the
        thesis's largest assumed error (15 %).
    equation_error : float
        Expected error of the local equation per unit mass [m/s^2]. Estimate: 0.01 m/s^2,
        about 1 % of the body's acceleration on an ISO B road.
    adapt_stiffness, adapt_damping : bool
        Adapt k, c with the tracking laws (they are never identified: departure 5).
    bounds : tuple of float
        Estimates are kept in [bounds[0], bounds[1]] x their initial values [-].
    zeta_gain : float
        lambda of the auxiliary filters [-] (the thesis's choice: 1).
    initial : str
        ``design`` (the design values) or ``thesis_table_5_1`` (the quarter car's Initial
        QLF column of Table 5.1 for m and c, k; quarter car only).
    highpass_frequency, lowpass_frequency : float
        Corners of the motion estimator [Hz] (:class:`~controllers.skyhook.SkyhookParams`).
    """

    alpha: float = 1.0
    kappa: float = 5.0
    tracking_gain: float = 1.0
    identifier: str = "auto"
    forgetting_time: float = 10.0
    prior_std: float = 0.3
    equation_error: float = 0.01
    adapt_stiffness: bool = False
    adapt_damping: bool = False
    bounds: tuple[float, float] = (0.5, 2.0)
    zeta_gain: float = 1.0
    initial: str = "design"
    highpass_frequency: float = 0.1
    lowpass_frequency: float = 30.0

    def __post_init__(self) -> None:
        _positive("alpha", self.alpha, "1/s")
        _positive("kappa", self.kappa, "1/s")
        _positive("tracking_gain", self.tracking_gain, "s^3/m^2", allow_zero=True)
        _positive("forgetting_time", self.forgetting_time, "s")
        _positive("prior_std", self.prior_std, "")
        _positive("equation_error", self.equation_error, "m/s^2")
        _positive("zeta_gain", self.zeta_gain, "")
        if self.identifier not in IDENTIFIER:
            raise ValueError(f"identifier: must be one of {', '.join(IDENTIFIER)}, "
                             f"got {self.identifier!r}")
        for name in ("adapt_stiffness", "adapt_damping"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name}: must be true or false, got {getattr(self, name)!r}")
        b = self.bounds
        if (not isinstance(b, tuple | list) or len(b) != 2
                or not all(isinstance(x, int | float) and math.isfinite(x) for x in b)
                or not 0.0 < b[0] <= 1.0 <= b[1]):  # fmt: skip
            raise ValueError(f"bounds: must be (low, high) with 0 < low <= 1 <= high, got {b!r}")
        if self.initial not in INITIAL:
            raise ValueError(f"initial: must be one of {', '.join(INITIAL)}, got {self.initial!r}")
        check_corners(self.highpass_frequency, self.lowpass_frequency)


def local_models(design: Design, initial: str = "design") -> np.ndarray:
    """Initial m, k, c of every damper's local model.

    Parameters
    ----------
    design : Design
        With ``quarter_car`` (Table 5.1, plant quarter_car) or ``reduced_model`` (the vehicle).
    initial : str
        ``design`` or ``thesis_table_5_1`` (quarter car: Table 5.1 Initial QLF column).

    Returns
    -------
    numpy.ndarray
        (n_dampers, 3): m [kg], k [N/m], c [N s/m].

    Raises
    ------
    ValueError
        If the design has neither, or ``thesis_table_5_1`` is asked for the vehicle.
    """
    if design.plant == "quarter_car":
        q = design.need("quarter_car", "qlf")
        if initial == "thesis_table_5_1":
            i = q.initial["qlf"]
            return np.array([[i["sprung_mass"], i["suspension_stiffness"],
                              i["suspension_damping"]]])
        return np.array([[q.sprung_mass, q.suspension_stiffness, q.suspension_damping]])
    if initial != "design":
        raise ValueError(f"initial: {initial!r} exists for the quarter car only")
    model = design.need("reduced_model", "qlf")()
    nb = 5  # the car body's DOFs come first (thesis eq. 2.49)
    J = model.J_damper[:, :nb]
    out = np.zeros((J.shape[0], 3))
    for col, matrix in enumerate((model.M, model.K_elastic, model.C_elastic)):
        block = matrix[:nb, :nb]
        out[:, col] = 1.0 / np.einsum("ij,ji->i", J, np.linalg.solve(block, J.T))
    return out


class QLF(Controller):
    """QLF adaptive control (thesis Sec. 4.1), one loop per damper."""

    Params = QLFParams

    def check(self, design: Design) -> None:
        check_sample_time(design, self.params.lowpass_frequency)

    def reset(self, design: Design) -> None:
        super().reset(design)
        p = self.params
        damper = design.need("damper_params", "qlf")
        self.a0 = damper.lugre_scaled().a0
        self.T = float(design.sample_time)
        n = len(design.damper_names)
        self.n = n
        theta1, theta2 = nominal_parameters(damper)
        phi0 = local_models(design, p.initial)
        if phi0.shape[0] != n:
            raise ValueError(f"local models for {phi0.shape[0]} dampers, design has {n}")
        self.initial = np.hstack([phi0, np.tile(np.concatenate([theta1, theta2]), (n, 1))])
        self.est = self.initial.copy()  # (n, 8) in ESTIMATES order
        self.lo, self.hi = p.bounds[0] * self.initial, p.bounds[1] * self.initial
        self.m0 = phi0[:, 0].copy()
        self.K = p.kappa * self.m0
        gain = p.tracking_gain * self.initial ** 2 / self.m0[:, None]
        gain[:, 1] *= p.adapt_stiffness
        gain[:, 2] *= p.adapt_damping
        self.gain = gain
        self.estimator = BodyMotionEstimator(design, p.highpass_frequency, p.lowpass_frequency)
        # the band-pass F of the estimator applied to the sampled S, S_dot and the damper
        # regressors rho = [z, v z, -|S_dot| z, S_dot, S_dot v], per damper
        self.bank = FilterBank(7 * n, p.highpass_frequency, p.lowpass_frequency, self.T)
        self._bank_u = np.zeros((7, n))
        self._bank_flat = self._bank_u.reshape(-1)  # a view: filled through _bank_u
        self._fy = np.zeros(7 * n)
        self._fy_view = self._fy.reshape(7, n)
        self._rho = np.zeros((5, n))
        ni = _IDENTIFIED.size
        self.P0 = (p.prior_std / p.equation_error) ** 2
        self.P = np.tile(np.eye(ni) * self.P0, (n, 1, 1))
        self.forget = math.exp(-self.T / p.forgetting_time)
        self.identify = (p.identifier == "on"
                         or (p.identifier == "auto" and design.plant == "quarter_car"))
        self.z = np.zeros(n)
        self.zeta = np.zeros((3, n))
        self.r = np.zeros(n)
        self.voltage = np.zeros(n)
        self.clipped = np.zeros(n)
        # this sample's strokes and rates, and the compiled sample's operands
        self._strokes = np.zeros((2, n))
        self._bind_kernel()
        self._keys = ([(f"{d}/{k}", k, i) for i, d in enumerate(design.damper_names)
                       for k in (*_NAMES, *OTHER_STATES)])
        self._flat_keys = [key for key, _, _ in self._keys]
        self._log = np.zeros((n, len(_NAMES) + len(OTHER_STATES)))

    def _bind_kernel(self) -> None:
        """The compiled sample's operands (``plugins/src/filters.cc``): its arrays."""
        p, est = self.params, self.estimator
        self._args, self._arg_buffers = _step_args(
            est.position, est.velocity, est.acceleration, self._strokes[0], self._strokes[1],
            self._fy_view, p.alpha, self.T, self.a0, self.design.v_max, p.zeta_gain,
            p.tracking_gain > 0.0, self.identify, self.forget, self.P0, self.K, self.gain,
            self.initial, self.lo, self.hi, self.est, self.P, self.z, self.zeta, self._rho,
            self.voltage, self.r, self.clipped)
        self._kernel = library().monorail_qlf_step

    # ---- one sample -----------------------------------------------------------------
    def step(self, meas: Measurements) -> np.ndarray:
        est = self.estimator
        est.update(meas)
        strokes = self._strokes
        strokes[0], strokes[1] = meas.stroke, meas.stroke_rate
        # F of this sample's stroke and of the damper regressors of the last sample (the
        # force they gave acted over the last sample and shows in this acceleration)
        u = self._bank_u
        u[0], u[1], u[2:] = strokes[0], strokes[1], self._rho
        bank = self.bank
        bank.update(self._bank_flat)
        bank.output(4, self._fy)
        if self._kernel(*self._args) != 0:
            raise RuntimeError("qlf: the identifier is larger than the kernel's")
        return self.voltage.copy()

    # ---- logging --------------------------------------------------------------------
    def internal_state(self) -> dict[str, float]:
        """Per damper: eight estimates, z_hat, r, clipped samples."""
        return dict(zip(self._flat_keys, self._logged().tolist(), strict=True))

    def internal_values(self, out: np.ndarray) -> None:
        """The logged states' values into ``out``, in their names' order.

        The same values as :meth:`internal_state` without building its dictionary (which
        took 8 us a sample).
        """
        out[:] = self._logged()

    def _logged(self) -> np.ndarray:
        log = self._log
        log[:, :8] = self.est
        log[:, 8], log[:, 9], log[:, 10] = self.z, self.r, self.clipped
        return log.ravel()

    def state_units(self) -> dict[str, str]:
        units = {**ESTIMATES, **OTHER_STATES}
        return {key: units[k] for key, k, _ in self._keys}


def _step_args(x, xd, Fa, S, Sd, Fy, alpha, T, a0, v_max, lam, track, identify, forget, P0,
               K, gain, initial, lo, hi, est, P, z, zeta, rho, voltage, r_out, clipped):
    """The compiled sample's arguments (``plugins/src/filters.cc``, monorail_qlf_step) for
    these arrays, and the buffers they point into: the addresses of the packed sizes,
    numbers and array addresses stay valid while the arrays and those buffers live."""
    n, ne = est.shape
    arrays = [x, xd, Fa, S, Sd, Fy, K, gain, initial, lo, hi, est, P, z, zeta, rho, voltage,
              r_out, clipped]
    for a in arrays:
        if a.dtype != np.float64 or not a.flags.c_contiguous:
            raise ValueError(f"qlf: the kernel takes C-contiguous float64 arrays, got "
                             f"{a.dtype} {a.shape}")
    ni = _IDENTIFIED.size
    if Fy.shape != (1 + ni, n) or P.shape != (n, ni, ni):
        raise ValueError(f"qlf: Fy {Fy.shape} and P {P.shape} do not fit {n} dampers")
    sizes = np.array([n, ne, ni, int(bool(track)), int(bool(identify))], dtype=np.intc)
    numbers = np.array([alpha, T, a0, v_max, lam, forget, P0], dtype=float)
    pointers = (ctypes.c_void_p * (1 + len(arrays)))(
        _IDENTIFIED.ctypes.data, *(a.ctypes.data for a in arrays))
    return ((sizes.ctypes.data, numbers.ctypes.data, ctypes.addressof(pointers)),
            (sizes, numbers, pointers))


def _qlf_step(x, xd, Fa, S, Sd, Fy, alpha, T, a0, v_max, lam, track, identify, forget, P0,
              K, gain, initial, lo, hi, est, P, z, zeta, rho, voltage, r_out, clipped):
    """One sample of every damper's loop (see the module docstring), in place."""
    args, buffers = _step_args(x, xd, Fa, S, Sd, Fy, alpha, T, a0, v_max, lam, track, identify,
                               forget, P0, K, gain, initial, lo, hi, est, P, z, zeta, rho,
                               voltage, r_out, clipped)
    status = library().monorail_qlf_step(*args)
    del buffers  # what args points into, alive until the call returned
    if status != 0:
        raise RuntimeError("qlf: the identifier is larger than the kernel's")
