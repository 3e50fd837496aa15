"""BLF adaptive backstepping control of the MR dampers (Sec. 4.2).

One loop per damper, as the thesis does it ("performed for a single MR damper ... while the
rest are assumed to be stationary"): the upper attachment point (on the car body, or the
sprung mass of the quarter car) with displacement x1 and velocity x2, the lower one (bogie,
unsprung mass) x3, the suspension travel S = x1 - x3 = the damper's stroke (extension
positive) and the damper's tension f (thesis eq. 2.6; ``force`` of the damper set is -f).

What is implemented (thesis eq. 4.13-4.40)
-----------------------------------------
- Nonlinear filter (4.14-4.16): h = epsilon + K1 phi(S), phi = ((|S| - m1) / m2)^2 outside
  the dead zone |S| <= m1. With x3 - x3_bar = z1 - S, the regulated variable
  z1 = x1 - x3_bar (4.13) obeys z1' = x2 - h (z1 - S) (4.17), which is integrated directly
  (exactly for inputs held over a sample: h reaches K1 phi ~ 200 1/s); no absolute
  displacement is needed.
- Backstepping (4.18-4.22): alpha = h (z1 - S) - kappa1 z1 (m1^2 - z1^2), z2 = x2 - alpha;
  alpha' from the analytic derivatives (h' = K1 phi'(S) S').
- Control (4.28-4.29): the desired tension per unit sprung mass
  F = [Y phi_hat + d_hat + c_f] - alpha' + kappa2 z2 + mu z1 / (m1^2 - z1^2),
  turned into a voltage by the estimated damper model evaluated at z_hat + zeta_j (4.29):
  v = (F - theta11 (z+zeta1) + theta13 |S'| (z+zeta3) - theta21 S') /
  (theta12 (z+zeta2) + theta22 S'), clipped to [0, V_max] (v = 0 where the denominator is
  exactly zero: the voltage has no effect there).
- z observer (4.32): z_hat' = S' - a0 |S'| z_hat, exact for a held stroke rate (as the plant
  damper of :mod:`monorail_sim.dampers.lugre`), a0 known as in the thesis.
- Filters (4.40) and gradient update laws (4.38) for phi = [k, c] and theta_1, theta_2
  (eq. 2.11), with the thesis's force gain h = -1 per unit mass (see 1 and 2 below).
- The barrier on the suspension travel: m1 is the travel limit (Table 5.5: 17.5 mm); the
  controller counts the samples with |S| >= m1 and those whose asked force the damper could
  not give (voltage clipped, or the force has the wrong sign: tension while compressing).

Departures, each derived from the Lyapunov functions of the thesis
------------------------------------------------------------------
1. Two h's. The thesis writes h for the filter rate (4.15) and for the gain of the force in
   x2' = Y phi + h f (4.23-4.40). Here h is the filter rate; the force enters as
   x2' = Y phi - f / m (tension pulls the upper end toward the lower one), Y = [-S, -S'].
2. Per unit sprung mass. Scaling m, k, c and theta together leaves every measured signal
   unchanged, so with the 10 % mass uncertainty the thesis assumes, only ratios can be
   identified (the thesis takes h = 1/m known). Every estimate is per unit sprung mass
   (k/m, c/m, theta/m), the force gain is then exactly -1, and eq. 4.38 and 4.40 hold with
   h = -1 and the mass absorbed into the gains. The design mass only sets initial values
   (and scales the logged ``force_desired``).
3. The update laws and filters are driven by the prediction error z2_bar, not by z2. The
   proof (4.35-4.42) assumes the damper delivers the designed force; a semi-active damper
   seldom does (clipping, dissipativity) and with the Table 5.5 gains almost never
   (kappa2 m = 200 kN s/m on the rig's 248 kg: the asked force is out of reach in 97-99 %
   of the samples). z2 then carries the unreachable part and 4.38 on z2 drifts the estimates.
   Writing z2 = z2_bar + xi, with xi' = -kappa2 xi - (F_hat(v) - F) - mu z1/(m1^2 - z1^2)
   (what the clipping and the barrier coupling put into z2), the remainder obeys
   z2_bar' = -kappa2 z2_bar + Y phi_tilde + d_tilde - (f/m - F_hat(v)),
   i.e. z2_bar is the error of the series-parallel predictor
   x2_hat' = Y phi_hat + d_hat - F_hat(v) + kappa2 (x2 - x2_hat), computed from the
   accelerometer: z2_bar' = a - (Y phi_hat + d_hat - F_hat(v)) - kappa2 z2_bar. With the
   thesis's 4.38 and 4.40 on z2_bar (the voltage v the damper actually got), the function
   W = z2_bar^2/2 + z_tilde^2/2 + phi_tilde' Gamma^-1 phi_tilde/2 + ... +
   sum theta_1j (z_tilde - zeta_j)^2 / 2 (thesis 4.34 without V1) has
   W' = -kappa2 z2_bar^2 - a0 |S'| (z_tilde^2 + sum theta_1j (z_tilde - zeta_j)^2) <= 0
   (thesis 4.41) whatever the voltage; the estimates stay bounded and converge under
   persistent excitation. The control law (4.28-4.29) is the thesis's, on z2.
4. A constant term d (regressor 1, gain ``gain_bias``): on the vehicle the accelerometer
   reads specific force (g on the vertical, the curving load on the lateral); initialised
   from the first reading, it stays ~0 on the quarter car. The thesis's rig measured
   positions (LVDTs on both masses); here the sensors are those of a vehicle.
5. x2 is not measured: a complementary, band-limited estimate
   x2 = s^(N-1) / (s + w)^N a + (1 - s^N / (s + w)^N) S' (N = 3): the integrated
   acceleration above the crossover w, the stroke rate below it (the lower body barely moves
   at low frequency). It is drift-free for a constant or ramped acceleration offset. Its
   derivative is the filtered acceleration, so the model term of the control gets the
   matching correction c_f (the quasi-static part of the reading removed). The lateral
   loops cross over at 1 Hz: a curve's quasi-static lateral specific force (0.6 m/s^2 in
   2 s at R 200 m) integrated at 0.2 Hz pushes z1 to +-150 mm; at 1 Hz z1 follows the
   quasi-static stroke.
6. The barrier at and beyond |z1| = m1 (where V1 is undefined and both barrier terms change
   sign; a semi-active damper cannot keep z1 inside): the terms are evaluated at z1 held to
   (1 - barrier_margin) m1, and the kappa1 term's derivative is dropped while held.
7. Units. Table 5.5 gives m1 = 17.5 and m2 = 5 without units: millimetres (Fig. 4.12 is
   drawn for +-25 mm of working space). V2 (4.34) adds the dimensionless V1 to z2^2 / 2
   [m^2/s^2]: its weight mu = ``barrier_weight`` [m^2/s^2] (1 in SI, the thesis as printed)
   scales the coupling term mu z1 / (m1^2 - z1^2) of 4.28; kappa1 is in 1/(m^2 s).
8. Printed slips. 4.30 writes theta11_hat (z_hat - zeta1) where 4.29, 4.31 and 4.38 (and the
   proof) need z_hat + zeta1 (same for zeta2, zeta3); 4.34 drops the tildes of the parameter
   errors; 4.35/4.37 transpose a vector derivative. The consistent forms are used.
9. Identifiability on the rig's model: c and sigma_1 + sigma_2 multiply the same stroke
   rate, so only (c + sigma_1 + sigma_2)/m is identified (the split stays where the initial
   errors put it); theta13 = sigma_1 a0 multiplies -|S'| z ~ -S'/a0 once z saturates
   (correlation -0.91 with S' on the thesis road) and carries 0.3 % of the viscous force:
   its law (4.38) is implemented but off by default (gamma3 = 0; at the other gains' rate
   it drifts by several hundred per cent). The adaptation gains are not in the thesis:
   Gamma_i ~ r kappa2 / E[Y_i^2] with r = 0.5 1/s and the regressor levels of the thesis
   road (class B, 10 m/s: rms S 4.5 mm, S' 76 mm/s, z 0.56 mm, v z 0.54 mm V,
   S' v 82 mm V/s), then tuned on that road (gamma1 13x lower: at the full rate sigma_a/m,
   2 % of the damper force, absorbs the early viscous error and swings to the projection
   bound; theta22 10x, k 2.5x, theta12 2x higher). Estimates are projected on
   [estimate_min, estimate_max] x their initial values, zeta_j on +-2/a0 (|z_tilde| <= 2/a0):
   both keep W non-increasing.
10. Timing (sampled loop): the reading at t_k results from the voltage held since t_k-1
    (through the damper's own first-order lag, ``lag_time_constant``) and the stroke rate
    of t_k-1, as in the co-simulation and the quarter-car loop; the predictor uses those.

Loops and their sprung mass
---------------------------
Quarter car (``Design.quarter_car``): one loop, the sprung mass of Table 5.1 and
the "Initial BLF" column (k_s 15422 N/m, c 287.5 N s/m; masses nominal), the sprung-mass
accelerometer. Vehicle (``Design.vehicle``): the car-body mass m11 split
over the bogies by the lever rule (front Lx2 / (Lx1 + Lx2)); each vertical damper carries
its bogie's share split between the sides by moment balance (right, at -a: b / (a + b);
left, at +b: a / (a + b)) over one air spring (K1, C1); each lateral damper carries its
bogie's whole share over the lateral air suspension and the two air springs' shear
(K5 + 2 K6, C5 + 2 C6). With the shipped vehicle.yaml: 3555 kg per vertical damper,
7110 kg per lateral one. The accelerometer above the damper's bogie (``accel_front``,
``accel_rear``): its z axis for the vertical dampers, its y axis for the lateral ones. It
sits on the centreline at floor height, so the roll seen at the vertical dampers' +-0.6 m
arm and the 0.5 m height difference to the lateral dampers are not in the loop (the coupling
the thesis's per-damper view leaves out).

The loops initialise on the first sample (filters steady, the constant term such that the
model predicts the reading, z1 = S). If that first reading is exactly zero on every
accelerometer axis it counts as no reading (the co-simulation's first sample comes before
MuJoCo has computed an acceleration) and the loops initialise again on the second.
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np
from scipy.linalg import expm

from controllers.kernels import library
from monorail_sim.control import Controller, Design, Measurements


def _p(default: float, unit: str, source: str, rule: str = "positive"):
    return field(default=default, metadata={"unit": unit, "source": source, "rule": rule})


@dataclass(frozen=True)
class BLFParams:
    """Parameters of :class:`BLF`.

    Parameters
    ----------
    kappa1 : float
        Gain of the barrier step, eq. 4.21 [1/(m^2 s)]; thesis Table 5.5: 800.
    kappa2 : float
        Gain of the velocity step, eq. 4.28 [1/s]; thesis Table 5.5: 800.
    K1 : float
        Scale of the filter rate outside the dead zone, eq. 4.15 [1/s]; Table 5.5: 100.
    epsilon : float
        Filter rate inside the dead zone, eq. 4.15 [1/s]; Table 5.5: 0.01.
    m1 : float
        Travel limit of the barrier and dead zone of the filter, eq. 4.16, 4.19 [m];
        Table 5.5: 17.5 mm.
    m2 : float
        Width scale of the filter beyond m1, eq. 4.16 [m]; Table 5.5: 5 mm.
    barrier_weight : float
        Weight mu of V1 in V2 (eq. 4.34) [m^2/s^2]; 1 = the thesis as printed, in SI.
    velocity_cutoff : float
        Crossover of the complementary velocity estimate, vertical loops [Hz].
    lateral_velocity_cutoff : float
        The same for the lateral loops [Hz].
    velocity_order : int
        Order N of that filter [-], 2 or 3.
    barrier_margin : float
        The barrier terms are held at (1 - margin) m1 beyond it [-], in (0, 1).
    gain_k, gain_c : float
        Gamma_phi of eq. 4.38 for k/m [1/(m^2 s^2)] and c/m [1/m^2].
    gain_bias : float
        Gain of the constant term [1/s^2].
    gamma1, gamma2, gamma3 : float
        Gains of theta11/m [1/(m^2 s^2)], theta12/m [1/(m^2 s^2 V^2)], theta13/m [1/m^4]
        (eq. 4.38).
    gain_theta21, gain_theta22 : float
        Gamma_2 of eq. 4.38 for theta21/m [1/m^2] and theta22/m [1/(m^2 V^2)].
    estimate_min, estimate_max : float
        Projection box of the estimates, factors on their initial values [-].
    """

    # thesis Table 5.5: kappa_1 = 800 (SI)
    kappa1: float = _p(800.0, "1/(m^2 s)", "thesis Table 5.5: kappa_1 = 800")
    # thesis Table 5.5: kappa_2 = 800
    kappa2: float = _p(800.0, "1/s", "thesis Table 5.5: kappa_2 = 800")
    # thesis Table 5.5: K_1 = 100
    K1: float = _p(100.0, "1/s", "thesis Table 5.5: K_1 = 100")
    # thesis Table 5.5: epsilon = 0.01
    epsilon: float = _p(0.01, "1/s", "thesis Table 5.5: epsilon = 0.01")
    # thesis Table 5.5: m_1 = 17.5 (mm, Fig. 4.12: +-25 mm working space)
    m1: float = _p(0.0175, "m", "thesis Table 5.5: m_1 = 17.5 mm")
    # thesis Table 5.5: m_2 = 5 (mm)
    m2: float = _p(0.005, "m", "thesis Table 5.5: m_2 = 5 mm")
    # estimate: eq. 4.34 adds V1 and z2^2 / 2 with weight 1 (the thesis as printed, SI)
    barrier_weight: float = _p(1.0, "m^2/s^2", "estimate: weight 1 of V1 in eq. 4.34, SI")
    # estimate: a decade below the rig's body mode (1.36 Hz)
    velocity_cutoff: float = _p(0.2, "Hz", "estimate: a decade below the 1.4-2.5 Hz body modes")
    # estimate: curving load 0.6 m/s^2 in 2 s keeps z1 within the stroke at 1 Hz
    lateral_velocity_cutoff: float = _p(1.0, "Hz", "estimate: quasi-static curving load")
    # estimate: 3 rejects a ramped acceleration offset (curve transitions)
    velocity_order: int = _p(3, "-", "estimate: rejects ramped offsets")
    # estimate: keeps the barrier terms finite at and beyond |z1| = m1
    barrier_margin: float = _p(0.02, "-", "estimate: barrier held at 0.98 m1")
    # estimate: r kappa2 / E[S^2] = 2.0e7 (module docstring, 9), x2.5
    gain_k: float = _p(5.0e7, "1/(m^2 s^2)", "estimate: tuned, thesis road", "nonnegative")
    # estimate: r kappa2 / E[S'^2] = 6.9e4
    gain_c: float = _p(7.0e4, "1/m^2", "estimate: tuned, thesis road", "nonnegative")
    # estimate: r kappa2 / 1 = 400
    gain_bias: float = _p(400.0, "1/s^2", "estimate: tuned, thesis road", "nonnegative")
    # estimate: r kappa2 / E[z^2] = 1.3e9, /13
    gamma1: float = _p(1.0e8, "1/(m^2 s^2)", "estimate: tuned, thesis road", "nonnegative")
    # estimate: r kappa2 / E[(v z)^2] = 1.4e9, x2
    gamma2: float = _p(3.0e9, "1/(m^2 s^2 V^2)", "estimate: tuned, thesis road",
                       "nonnegative")
    # estimate: off (collinear with theta21's regressor, module docstring, 9)
    gamma3: float = _p(0.0, "1/m^4", "estimate: off, not identifiable", "nonnegative")
    # estimate: r kappa2 / E[S'^2] = 6.9e4
    gain_theta21: float = _p(7.0e4, "1/m^2", "estimate: tuned, thesis road", "nonnegative")
    # estimate: r kappa2 / E[(S' v)^2] = 6.0e4, x10
    gain_theta22: float = _p(6.0e5, "1/(m^2 V^2)", "estimate: tuned, thesis road",
                             "nonnegative")
    # estimate: a tenth to ten times the design values
    estimate_min: float = _p(0.1, "-", "estimate: projection box, lower factor")
    # estimate: a tenth to ten times the design values
    estimate_max: float = _p(10.0, "-", "estimate: projection box, upper factor")

    def __post_init__(self) -> None:
        for f in fields(self):
            v, unit = getattr(self, f.name), f.metadata["unit"]
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"{f.name}: must be a finite number [{unit}], got {v!r}")
            if f.metadata["rule"] == "positive" and v <= 0:
                raise ValueError(f"{f.name}: must be > 0 {unit}, got {v!r}")
            if f.metadata["rule"] == "nonnegative" and v < 0:
                raise ValueError(f"{f.name}: must be >= 0 {unit}, got {v!r}")
        if self.velocity_order not in (2, 3):
            raise ValueError(f"velocity_order: must be 2 or 3, got {self.velocity_order!r}")
        if self.barrier_margin >= 1.0:
            raise ValueError(f"barrier_margin: must be < 1, got {self.barrier_margin!r}")
        if not self.estimate_min < 1.0 < self.estimate_max:
            raise ValueError(f"estimate_min < 1 < estimate_max required, got "
                             f"{self.estimate_min!r}, {self.estimate_max!r}")


#: Adaptive estimates per unit sprung mass (logged per damper), state order, units.
ESTIMATES = (("k_m", "1/s^2"), ("c_m", "1/s"), ("bias", "m/s^2"),
             ("theta11_m", "1/s^2"), ("theta12_m", "1/(s^2 V)"), ("theta13_m", "1/(m s)"),
             ("theta21_m", "1/s"), ("theta22_m", "1/(s V)"))
#: Further logged states per damper, with units (counts are cumulative sample counts).
STATES = (("z_hat", "m"), ("z1", "m"), ("z2", "m/s"), ("force_desired", "N"),
          ("barrier_exceeded", "-"), ("force_outside", "-"))
# columns of the per-loop state matrix
_ZHAT, _Z1, _ZBAR2, _ZETA, _V, _VAPP, _RATE, _APREV, _Z2, _FDES = 0, 1, 2, 3, 6, 7, 8, 9, 10, 11
_NSTATE = 12
# entries of the kernel's constants vector
(_DT, _A0, _LAG, _DECAY2, _GAIN2, _KAPPA1, _KAPPA2, _K1, _EPS, _M1, _M2, _MU, _MARGIN,
 _VMAX) = range(14)


def _filter_rate(s, sd, eps, K1, m1, m2):
    """h of eq. 4.15-4.16 and its time derivative."""
    out = abs(s) - m1
    if out <= 0.0:
        return eps, 0.0
    sign = 1.0 if s > 0.0 else -1.0
    return eps + K1 * (out / m2) ** 2, K1 * 2.0 * out / (m2 * m2) * sign * sd


def filter_rate(stroke: float, stroke_rate: float, params: BLFParams) -> tuple[float, float]:
    """Rate h of the nonlinear filter, eq. 4.15-4.16, and dh/dt.

    Parameters
    ----------
    stroke : float
        Suspension travel S, extension positive [m].
    stroke_rate : float
        Its rate [m/s].
    params : BLFParams
        epsilon, K1, m1, m2.

    Returns
    -------
    h : float
        epsilon + K1 phi(S) [1/s].
    h_dot : float
        K1 phi'(S) S' [1/s^2].
    """
    p = params
    return _filter_rate(float(stroke), float(stroke_rate), p.epsilon, p.K1, p.m1, p.m2)


@dataclass(frozen=True)
class Loop:
    """What one damper's loop is designed on.

    Parameters
    ----------
    name : str
        Damper name.
    sprung_mass : float
        Mass above the damper [kg] (sets the initial per-mass estimates).
    stiffness, damping : float
        Initial estimates of the suspension beside the damper [N/m], [N s/m].
    accel_row, accel_axis : int
        Accelerometer (row of ``Measurements.accel``) and its axis (1 y, 2 z).
    """

    name: str
    sprung_mass: float
    stiffness: float
    damping: float
    accel_row: int
    accel_axis: int


def quarter_car_loops(design: Design) -> list[Loop]:
    """The quarter car's loop: Table 5.1, its "Initial BLF" column.

    Parameters
    ----------
    design : Design
        With ``quarter_car`` (:class:`~monorail_sim.reduced.QuarterCarParams`).
    """
    qc = design.need("quarter_car", "BLF")
    init = qc.initial.get("blf", {})
    return [Loop(design.damper_names[0], init.get("sprung_mass", qc.sprung_mass),
                 init.get("suspension_stiffness", qc.suspension_stiffness),
                 init.get("suspension_damping", qc.suspension_damping), 0, 2)]


def vehicle_loops(design: Design) -> list[Loop]:
    """The vehicle's six loops: the body mass split over the dampers.

    Parameters
    ----------
    design : Design
        With ``vehicle`` (:class:`~monorail_sim.vehicle.params.VehicleParams`)
        and ``accelerometers``; damper names ``mr_<front|rear>_<vertical_R|
        lateral|vertical_L>``.
    """
    p = design.need("vehicle", "BLF")
    accel = tuple(a.name for a in design.need("accelerometers", "BLF"))
    g, s, d = p.geometry, p.suspension, p.mr_dampers
    # lever rule between the bogie centres
    share = {"front": g.Lx2 / (g.Lx1 + g.Lx2), "rear": g.Lx1 / (g.Lx1 + g.Lx2)}
    loops = []
    for name in design.damper_names:
        pos = "front" if "_front_" in name else "rear"
        row = accel.index(f"accel_{pos}")
        m_bogie = p.body.mass * share[pos]
        if name.endswith("_lateral"):
            loops.append(Loop(name, m_bogie, s.K5 + 2 * s.K6, s.C5 + 2 * s.C6, row, 1))
        elif name.endswith("_R"):
            loops.append(Loop(name, m_bogie * d.b / (d.a + d.b), s.K1, s.C1, row, 2))
        elif name.endswith("_L"):
            loops.append(Loop(name, m_bogie * d.a / (d.a + d.b), s.K1, s.C1, row, 2))
        else:
            raise ValueError(f"BLF: damper {name!r} is neither vertical (_R, _L) nor lateral")
    return loops


class BLF(Controller):
    """BLF adaptive backstepping (Sec. 4.2), one loop per MR damper.

    Parameters
    ----------
    params : BLFParams
        Gains (thesis Table 5.5) and the estimator's settings.

    Attributes
    ----------
    loops : list of Loop
        What each loop was designed on (after :meth:`reset`).
    """

    Params = BLFParams

    def reset(self, design: Design) -> None:
        """Set the loops up from what the designer knows.

        Parameters
        ----------
        design : Design
            With ``quarter_car`` (plant quarter_car) or ``vehicle`` and ``accelerometers``,
            and ``damper_params`` (the LuGre model of the design, thesis Table 2.1 scaled by
            ``force_scale``).

        Raises
        ------
        ValueError
            If the design lacks them.
        """
        super().reset(design)
        p = self.params
        loops = quarter_car_loops(design) if design.plant == "quarter_car" else vehicle_loops(
            design)
        self.loops = loops
        n, dt = len(loops), design.sample_time
        lg = design.need("damper_params", "BLF (its LuGre model)").lugre_scaled()
        self.mass = np.array([lp.sprung_mass for lp in loops])
        est = np.zeros((n, len(ESTIMATES)))
        est[:, 0] = [lp.stiffness for lp in loops]
        est[:, 1] = [lp.damping for lp in loops]
        est[:, 3:6] = [lg.sigma_a, lg.sigma_0, lg.sigma_1 * lg.a0]       # eq. 2.11
        est[:, 6:8] = [lg.sigma_1 + lg.sigma_2, lg.sigma_b]
        self.est = est / self.mass[:, None]
        self.lo, self.hi = self.est * p.estimate_min, self.est * p.estimate_max
        # estimate: the constant term within +-5 g
        self.lo[:, 2], self.hi[:, 2] = -49.0, 49.0
        self.gain = dt * np.array([p.gain_k, p.gain_c, p.gain_bias, p.gamma1, p.gamma2,
                                   p.gamma3, p.gain_theta21, p.gain_theta22])
        self.rows = np.array([lp.accel_row for lp in loops])
        self.axes = np.array([lp.accel_axis for lp in loops])
        N = int(p.velocity_order)
        self.Ad, self.Bd, self.cq = np.zeros((n, N, N)), np.zeros((n, N)), np.zeros((n, N))
        for i, lp in enumerate(loops):
            fc = p.lateral_velocity_cutoff if lp.accel_axis == 1 else p.velocity_cutoff
            w = 2 * math.pi * fc
            coef = np.array([math.comb(N, j) * w ** (N - j) for j in range(N)])  # (s+w)^N - s^N
            A = np.zeros((N, N))
            A[:-1, 1:] = np.eye(N - 1)
            A[-1, :] = -coef
            M = np.zeros((N + 1, N + 1))
            M[:N, :N], M[N - 1, N] = A * dt, dt
            E = expm(M)  # exact zero-order hold of the companion form 1 / (s + w)^N
            self.Ad[i], self.Bd[i], self.cq[i] = E[:N, :N], E[:N, N], coef
        self.q = np.zeros((n, 2, N))
        c = self.c = np.zeros(14)
        c[_DT], c[_A0] = dt, lg.a0
        c[_LAG] = math.exp(-dt / lg.lag_time_constant) if lg.lag_time_constant > 0 else 0.0
        c[_DECAY2] = math.exp(-p.kappa2 * dt)
        c[_GAIN2] = -math.expm1(-p.kappa2 * dt) / p.kappa2
        c[_KAPPA1], c[_KAPPA2], c[_K1], c[_EPS] = p.kappa1, p.kappa2, p.K1, p.epsilon
        c[_M1], c[_M2], c[_MU], c[_MARGIN] = p.m1, p.m2, p.barrier_weight, p.barrier_margin
        c[_VMAX] = design.v_max
        self.st = np.zeros((n, _NSTATE))
        self.cnt = np.zeros((n, 2), dtype=np.int64)
        self.v_out = np.zeros(n)
        # this sample's readings (acceleration, stroke, rate) and the logged values, in
        # buffers the kernel reads and writes in place
        self._inputs = np.zeros((3, n))
        self._accel_index = self.rows * 3 + self.axes
        self._log = np.zeros(n * (len(ESTIMATES) + len(STATES)) + 1)
        self.samples = 0
        self._log_rows()
        self._bind_kernel()
        self._first_zero = False
        self._keys = [f"{lp.name}/{k}" for lp in loops for k, _ in ESTIMATES + STATES]
        self._keys.append("samples")

    def _bind_kernel(self) -> None:
        """The compiled sample's operands (``plugins/src/blf.cc``: the same arithmetic as
        the equations of the module docstring, operation for operation)."""
        arrays = (self._inputs[0], self._inputs[1], self._inputs[2], self.c, self.est,
                  self.lo, self.hi, self.gain, self.q, self.Ad, self.Bd, self.cq, self.st,
                  self.cnt, self.v_out, self.mass, self._log)
        for arr in arrays:
            if not arr.flags.c_contiguous:
                raise RuntimeError("BLF: the kernel's arrays must be C-contiguous")
        n, ne = self.est.shape
        self._sizes = np.array([n, ne, self.q.shape[2]], dtype=np.intc)
        self._arrays = (ctypes.c_void_p * len(arrays))(*(arr.ctypes.data for arr in arrays))
        self._args = (self._sizes.ctypes.data, ctypes.addressof(self._arrays))
        self._kernel = library().monorail_blf_step

    def step(self, meas: Measurements) -> np.ndarray:
        """Voltages of this sample [V], each in [0, V_max].

        Parameters
        ----------
        meas : Measurements
            Accelerometers (car-body axes), strokes and stroke rates.
        """
        inputs = self._inputs
        meas.accel.take(self._accel_index, out=inputs[0])
        inputs[1], inputs[2] = meas.stroke, meas.stroke_rate
        init = self.samples == 0 or (self.samples == 1 and self._first_zero)
        if self._kernel(init, *self._args) != 0:
            raise RuntimeError("BLF: the velocity filter's order is beyond the kernel's")
        if self.samples == 0:
            self._first_zero = not np.any(meas.accel)
        self.samples += 1
        self._log[-1] = self.samples
        return self.v_out.copy()

    def internal_state(self) -> dict[str, float]:
        """Per damper: estimates, z_hat, z1, z2, asked force, counts.

        ``<damper>/force_desired`` is the force asked for, pushing the ends apart (the sign
        of ``damper/<name>/force``), in newtons with the design's sprung mass;
        ``<damper>/barrier_exceeded`` and ``<damper>/force_outside`` count the samples
        since :meth:`reset`, ``samples`` counts them all.
        """
        st = self.st
        vals = np.concatenate([self.est, st[:, [_ZHAT, _Z1, _Z2]],
                               (-st[:, _FDES] * self.mass)[:, None], self.cnt], axis=1)
        return dict(zip(self._keys, vals.ravel().tolist() + [float(self.samples)]))

    def internal_values(self, out: np.ndarray) -> None:
        """The logged states' values into ``out`` (:meth:`internal_state`'s order)."""
        out[:] = self._log  # the kernel writes them with every sample

    def _log_rows(self) -> None:
        """The logged values of the states as they are (after :meth:`reset`)."""
        st, n, ne = self.st, self.est.shape[0], self.est.shape[1]
        rows = self._log[:-1].reshape(n, -1)
        rows[:, :ne] = self.est
        rows[:, ne:ne + 3] = st[:, [_ZHAT, _Z1, _Z2]]
        rows[:, ne + 3] = -st[:, _FDES] * self.mass
        rows[:, ne + 4:] = self.cnt
        self._log[-1] = self.samples

    def state_units(self) -> dict[str, str]:
        """SI unit of each logged state."""
        units = {f"{lp.name}/{k}": u for lp in self.loops for k, u in ESTIMATES + STATES}
        units["samples"] = "-"
        return units

    def summary(self) -> dict:
        """Per damper, the fractions of samples with the barrier exceeded and with the
        asked force out of the damper's reach (the summary's ``controller`` entry)."""
        return {"event_fractions": self.fractions(), "samples": int(self.samples)}

    def fractions(self) -> dict[str, dict[str, float]]:
        """Fractions of the samples so far with each event.

        Returns
        -------
        dict
            Damper name -> ``{"barrier_exceeded": f, "force_outside": f}`` [-].
        """
        total = max(self.samples, 1)
        return {lp.name: {"barrier_exceeded": self.cnt[i, 0] / total,
                          "force_outside": self.cnt[i, 1] / total}
                for i, lp in enumerate(self.loops)}


def event_fractions(result, damper_names: Sequence[str] | None = None
                    ) -> dict[str, dict[str, float]]:  # fmt: skip
    """How often the barrier was exceeded and the force out of reach.

    Parameters
    ----------
    result : RunResult
        A run with the BLF controller (channels ``controller/<damper>/barrier_exceeded``,
        ``controller/<damper>/force_outside`` and ``controller/samples``).
    damper_names : sequence of str, optional
        Dampers to report; every damper the run logged when omitted.

    Returns
    -------
    dict
        Damper name -> ``{"barrier_exceeded": f, "force_outside": f}``: the fractions [-]
        of the controller samples in the recorded window (each count's increase over the
        window over the samples' increase), each in [0, 1].

    Raises
    ------
    KeyError
        If the run has no BLF counters.
    """
    if damper_names is None:
        damper_names = [k[len("controller/"):-len("/barrier_exceeded")] for k in result.names
                        if k.startswith("controller/") and k.endswith("/barrier_exceeded")]
    if not damper_names or "controller/samples" not in result:
        raise KeyError("no controller/<damper>/barrier_exceeded channel: not a BLF run")
    samples = result["controller/samples"]
    total = max(float(samples[-1] - samples[0]), 1.0)
    return {d: {kind: float(result[f"controller/{d}/{kind}"][-1]
                            - result[f"controller/{d}/{kind}"][0]) / total
                for kind in ("barrier_exceeded", "force_outside")} for d in damper_names}
