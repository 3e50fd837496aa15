"""H-infinity synthesis for the six MR dampers (thesis chapter 3).

The generalised plant of thesis Fig. 3.8 on the reduced 15-DOF model, its balanced
truncation, the checks of the SB10AD assumptions and the synthesis in a worker process
with a time limit. :mod:`controllers.hinf` caches, discretises and runs the result.

Generalised plant, inputs [w_m (6), d (9), n (18), u (6)], outputs [z (15), y (18)]::

    w_m  actuator uncertainty, eq. 3.4: enters each actuator as alpha w_m (alpha: a scalar
         D-scale, ``uncertainty_scale``), leaves as z_m = W_m u / alpha (eq. 3.5)
    d    disturbances, constant weights W_r: the roughness RATE of the running and of the
         guide surface of each bogie side (8, both axles of a side together) through a
         leaky integrator to the roughness height, and the curve's unbalanced lateral
         acceleration of the three bodies' frames (1) through a 1 rad/s low-pass
    n    sensor noise: w_n(s) (eq. 3.6) times each channel's noise scale (monorail_sim.control.sensors)
    u    desired damper tensions / N_ACT (eq. 2.50 order) -> 1 ms lag (eq. 3.3) and the
         hold of the sampled loop -> the model's damper forces
    z    [z_m (6), rho W_p [body vertical acceleration, lateral acceleration, yaw rate] (3)
         (eq. 3.7 case 1, eq. 3.8 case 2), W_u u (6) (eq. 3.9-3.10)]
    y    washed-out [specific force y, z at accel_front, accel_centre, accel_rear (6),
         damper strokes (6), stroke rates (6)] + noise, each over 0.1 x its noise scale

Reading of the thesis's weights: eq. 3.7-3.8 print the INVERSE performance weights
w_p^-1 (the bounds Fig. 3.7 plots), so W_p = w_p, their reciprocals; eq. 3.9-3.10 print
w_u and W_u = diag(1 / w_u), high-pass (the damper cannot follow fast force commands);
w_n is the noise magnitude (1e-3 at low, 0.1 at high frequency). N_ACT = 10 * 1360 N is
the thesis's actuator gain (eq. 3.3, force per volt of its linearised damper): W_u and W_m
act on u = tension / N_ACT, the signal the thesis weighted, and the controller outputs the
tension N_ACT u. ``performance_scale`` rho = 1 is the thesis; gamma < 1, which rho < 1 can
buy, also proves robust stability against the W_m uncertainty.

Body accelerations and yaw rate are the model's track-frame ones. An accelerometer row adds
to the site's acceleration the frame's specific force (input ``accel_y``) and the gravity
of the body's roll, as the car's accelerometers read them (gravity removed from z).

Parametric uncertainty (running tires +-15 %, masses +-10 %, thesis Sec. 3.1) is not
synthesised (no mu-synthesis; Matlab's hinfsyn also designs an uncertain model on its
nominal value): the design is nominal with the actuator-uncertainty channels, and
:mod:`controllers.hinf` checks the closed loop at the four corners of the parametric box on
the unreduced plant.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from monorail_sim.reduced.elements import GRAVITY, N_DOF, Builder, inertial_loads
from monorail_sim.reduced.model import accelerometer_rows
from monorail_sim.control.sensors import NOISE_DEN, NOISE_NUM, STROKE_RATE_SCALE, STROKE_SCALE
from monorail_sim.vehicle import names

# thesis eq. 3.3: G_m(s) = N / (D s + 1) = 10 * 1360 / (0.001 s + 1)
N_ACT = 10.0 * 1360.0
ACT_TAU = 0.001
# thesis eq. 3.5: multiplicative uncertainty weight of each damper
WM_NUM, WM_DEN = (0.5146, 10220.0, 4.92e6), (1.0, 20050.0, 2.345e7)
# thesis eq. 3.9-3.10: w_uV = w_uL = (0.08395 s + 110.4) / (s + 7.353); W_u = 1 / w_u
WU_NUM, WU_DEN = (1.0, 7.353), (0.08395, 110.4)
# thesis eq. 3.7 (case 1) and 3.8 (case 2) as printed, (numerator, denominator) of w_p^-1
# for the body vertical acceleration, lateral acceleration and yaw rate
WP_INVERSE = {
    1: (((1.0, 23.62, 175.0), (31.36, 673.9, 1726.0)),
        ((0.1, 0.1753, 0.164), (9.747, 9.53, 7.115)),
        ((0.9, 2.447, 2.82), (0.2019, 0.4346, 0.3009))),
    2: (((1.0, 23.62, 175.0), (3.136, 67.39, 172.6)),
        ((0.1, 0.1753, 0.164), (0.9747, 0.953, 0.7115)),
        ((0.9, 2.447, 2.82), (0.02019, 0.04346, 0.03009))),
}
# estimate: measurements are divided by 0.1 x their noise scale (0.1 = w_n at high
# frequency, eq. 3.6), so that the noise feedthrough D21 is the identity
Y_UNIT = 0.1
# estimate: the sampled loop's delay in sample periods (half for the hold, half for the
# sampling), carried by the design's actuator as a first-order Pade
HOLD_DELAY = 1.0
# estimate: DC gain eps / wc of the measurement washout (s + eps) / (s + wc); a zero at
# s = 0 would break assumption A4 of the synthesis
WASHOUT_LEAK = 0.01
# estimate: the roughness band's lower edge in the thesis scenarios [cycles/m], the corner
# of the leaky integrator from roughness rate to height
ROUGHNESS_CORNER = 0.01
# estimate: a 30 m transition at 15 m/s ramps the curve's lateral acceleration in 2 s; a
# constant weight would put a floor W_p(inf) W_r on gamma (it reaches the relative lateral
# acceleration directly) [rad/s]
CURVE_BANDWIDTH = 1.0
# estimate: balanced-truncation error bound (twice the discarded Hankel singular values,
# relative to the largest) that picks the plant order when none is given
REDUCTION_TOL = 0.03
# estimate: relative accuracy of the gamma bisection
GTOL = 1e-2
# estimate: smallest SB10AD rcond accepted (sound designs give 1e-8 .. 1; 1e-16 marks a
# numerically singular Riccati solution, whose controller misses its gamma)
RCOND_MIN = 1e-11
# estimate: range of the gamma search [-]
GAMMA_MIN, GAMMA_MAX = 1e-6, 1e8
# estimate: smallest singular value ratio accepted for D12, D21, the PBH and jw tests
RANK_TOL = 1e-9
# estimate: a pole must lie left of -1e-6 rad/s to count as stable
STABLE_TOL = 1e-6
# thread-count variables of the BLAS libraries numpy and slycot may load, set to 1 for the
# synthesis subprocess when not set already
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

#: Disturbance channels d, in column order.
DISTURBANCES = tuple(f"{kind}/{b}/{side}" for kind in ("run", "guide") for b in names.BOGIES
                     for side in ("L", "R")) + ("track/accel_y",)
#: Measurements y (the controller's inputs), in order.
MEASUREMENTS = (tuple(f"{a}/{ax}" for a in names.ACCELEROMETERS for ax in ("y", "z"))
                + tuple(f"damper/{d}/stroke" for d in names.MR_DAMPERS)
                + tuple(f"damper/{d}/stroke_rate" for d in names.MR_DAMPERS))
#: Performance signals weighted by W_p.
PERFORMANCE = ("car_body/vertical_accel", "car_body/lateral_accel", "car_body/yaw_rate")


class PlantError(ValueError):
    """A generalised plant that violates the SB10AD assumptions."""


class SynthesisTimeout(TimeoutError):
    """The synthesis did not finish within its time limit."""


class SynthesisError(RuntimeError):
    """SB10AD failed, or its controller does not pass the checks."""


@dataclass(frozen=True)
class DesignInputs:
    """What the synthesis depends on besides the vehicle model.

    Parameters
    ----------
    case : int
        Performance weights: 1 (eq. 3.7) or 2 (eq. 3.8).
    plant_order : int, optional
        Order of the balanced-truncated vehicle plant; None picks the smallest within
        ``REDUCTION_TOL``.
    gamma_margin : float
        The controller is computed at (1 + gamma_margin) x the optimal gamma [-].
    roughness_running, roughness_guide : float
        Constant weights W_r, roughness-rate amplitude of the surfaces [m/s].
    lateral_accel : float
        Constant weight W_r of the unbalanced lateral acceleration [m/s^2].
    uncertainty_scale : float, optional
        D-scale alpha of the actuator-uncertainty channel [-]; None balances it
        (:func:`uncertainty_scale`).
    sample_time : float
        Controller sample period [s] (the design's hold delay).
    washout : float
        Corner of the measurement washout [Hz]; 0 for none.
    performance_scale : float
        Factor rho on W_p [-]; 1 is the thesis.
    """

    case: int = 2
    plant_order: int | None = None
    gamma_margin: float = 0.1
    roughness_running: float = 0.05
    roughness_guide: float = 0.035
    lateral_accel: float = 1.0
    uncertainty_scale: float | None = None
    sample_time: float = 1e-3
    washout: float = 0.1
    performance_scale: float = 1.0

    def __post_init__(self) -> None:
        if self.case not in WP_INVERSE or isinstance(self.case, bool):
            raise ValueError(f"case: must be 1 (eq. 3.7) or 2 (eq. 3.8), got {self.case!r}")
        order = self.plant_order
        if order is not None and (isinstance(order, bool) or not isinstance(order, int)
                                  or order < 2):
            raise ValueError(f"plant_order: must be an integer >= 2 or None, got {order!r}")
        for name in ("gamma_margin", "roughness_running", "roughness_guide", "lateral_accel",
                     "uncertainty_scale", "sample_time", "washout", "performance_scale"):
            value = getattr(self, name)
            if (value is None and name == "uncertainty_scale") or (name == "washout"
                                                                  and value == 0.0):
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not np.isfinite(value) or value <= 0:
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")


def weights(case: int) -> dict:
    """Weighting functions of the design (thesis eq. 3.3-3.10).

    Parameters
    ----------
    case : int
        1 (eq. 3.7) or 2 (eq. 3.8).

    Returns
    -------
    dict of str to control.TransferFunction
        ``wp`` (the three W_p), ``wu`` (W_u), ``wm`` (:func:`wm_first_order`), ``wn``
        (the noise shape w_n) and ``act`` (the unit-gain 1 ms lag).
    """
    import control

    return {"wp": [control.tf(d, n) for n, d in WP_INVERSE[case]],
            "wu": control.tf(WU_NUM, WU_DEN), "wm": wm_first_order(),
            "wn": control.tf(NOISE_NUM, NOISE_DEN), "act": control.tf([1.0], [ACT_TAU, 1.0])}


def wm_first_order():
    """W_m of eq. 3.5 without its near-cancelling fast pole-zero pair.

    Eq. 3.5 factors as 0.5146 (s + 493.7)(s + 19366) / ((s + 1247.2)(s + 18803)); the pair
    near -1.9e4 rad/s, far beyond the 500 Hz Nyquist frequency of a 1 kHz controller,
    nearly cancels and makes the synthesis' Riccati equations ill-conditioned. Without it,
    and with the DC gain kept, the weight lies 0 to 3 % above eq. 3.5 at every frequency.

    Returns
    -------
    control.TransferFunction
        k (s - z) / (s - p).
    """
    import control

    z = np.sort(np.roots(WM_NUM).real)[-1]
    p = np.sort(np.roots(WM_DEN).real)[-1]
    k = (WM_NUM[-1] / WM_DEN[-1]) * p / z
    return control.tf([k, -k * z], [1.0, -p])


def noise_scale() -> np.ndarray:
    """Noise scale of each of the ``MEASUREMENTS`` [SI unit]."""
    return np.concatenate([np.ones(6), np.full(6, STROKE_SCALE), np.full(6, STROKE_RATE_SCALE)])


def perturbed(model, tire: float = 1.0, mass: float = 1.0):
    """The reduced model with scaled running tires and masses.

    Parameters
    ----------
    model : ReducedModel
        Nominal model.
    tire : float
        Factor on the running tires' radial stiffness and damping (K2, C2) [-].
    mass : float
        Factor on the masses and inertias of the body and both bogies [-].

    Returns
    -------
    ReducedModel
        A copy with M, K_elastic, C_elastic and L changed.
    """
    K, C, L = model.K_elastic.copy(), model.C_elastic.copy(), model.L.copy()
    running = {f"{b}/{t}" for b in names.BOGIES for t in names.RUNNING_TIRES}
    for el in model.elements:
        if el.name in running:
            K += (tire - 1.0) * el.stiffness * np.outer(el.J, el.J)
            C += (tire - 1.0) * el.damping * np.outer(el.J, el.J)
            L -= (tire - 1.0) * (el.stiffness * np.outer(el.J, el.G)
                                 + el.damping * np.outer(el.J, el.G_rate))
    L += (mass - 1.0) * inertial_loads(Builder(model.params, model.speed), model.M)
    return dataclasses.replace(model, M=mass * model.M, K_elastic=K, C_elastic=C, L=L)


def vehicle_plant(model, inputs: DesignInputs):
    """The vehicle and its disturbance filters, in physical units.

    Parameters
    ----------
    model : ReducedModel
        The 15-DOF model at the run's speed.
    inputs : DesignInputs
        Gives the constant weights W_r.

    Returns
    -------
    control.StateSpace
        39 states (the model's [q, qdot], the 8 roughness heights r, r' = -w0 r + W_r v,
        w0 = 2 pi ROUGHNESS_CORNER V, and the curve's a, a' = -wc a + wc W_r v); inputs
        [6 tensions N, the 9 unit disturbances v (``DISTURBANCES``)]; outputs
        [``PERFORMANCE`` m/s^2, m/s^2, rad/s, ``MEASUREMENTS`` m/s^2, m, m/s].
    """
    import control

    A, B, C, D = model.matrices()
    n = A.shape[0] // 2
    col = {name: i for i, name in enumerate(model.disturbance_names)}
    Bu, Du, Bw, Dw = B[:, :6], D[:, :6], B[:, 6:], D[:, 6:]
    nw = Bw.shape[1]
    z, y, yaw, roll = 0, 1, 2, 4  # car-body DOFs (eq. 2.49 order)
    eye = np.eye(2 * n)

    def unit(keys):
        e = np.zeros(nw)
        for key in keys:
            e[col[key]] += 1.0
        return e

    # body vertical and lateral accelerations and yaw rate, then the accelerometers: their
    # site accelerations, the y readings with the frame's specific force and the roll's g phi
    Cx, Ax_u, Ax_w = accelerometer_rows(model)
    Cx, Ax_w = Cx.copy(), Ax_w.copy()
    Cx[0::2] += GRAVITY * eye[roll]
    Ax_w[0::2] += unit([f"{names.CAR_BODY}/accel_y"])
    Cy = np.vstack([A[n + z], A[n + y], eye[n + yaw], Cx, C[N_DOF:]])  # then strokes, rates
    Dyu = np.vstack([Bu[n + z], Bu[n + y], np.zeros(6), Ax_u, Du[N_DOF:]])
    Dyw = np.vstack([Bw[n + z], Bw[n + y], np.zeros(nw), Ax_w, Dw[N_DOF:]])
    # channel k moves the inputs Ed[:, k] r_k + Ev[:, k] r'_k
    Ed, Ev, wr = [], [], []
    for tires, amp in ((names.RUNNING_TIRES, inputs.roughness_running),
                       (names.GUIDE_TIRES, inputs.roughness_guide)):
        for b in names.BOGIES:
            for side in ("L", "R"):
                sel = [f"{b}/{t}" for t in tires if t[-1] == side]
                Ed.append(unit(f"{t}/roughness" for t in sel))
                Ev.append(unit(f"{t}/roughness_rate" for t in sel))
                wr.append(amp)
    Ed.append(unit(f"{b}/accel_y" for b in (names.CAR_BODY,) + names.BOGIES))
    Ev.append(np.zeros(nw))
    wr.append(inputs.lateral_accel)
    Ed, Ev, wr = np.array(Ed).T, np.array(Ev).T, np.array(wr)
    nr = wr.size
    poles = np.append(np.full(nr - 1, 2.0 * np.pi * ROUGHNESS_CORNER * model.speed),
                      CURVE_BANDWIDTH)
    gains = wr * np.append(np.ones(nr - 1), CURVE_BANDWIDTH)
    Er = Ed - Ev * poles  # the inputs in terms of r, with r' = -poles r + gains v
    Aa = np.block([[A, Bw @ Er], [np.zeros((nr, 2 * n)), -np.diag(poles)]])
    Ba = np.block([[Bu, Bw @ Ev * gains], [np.zeros((nr, 6)), np.diag(gains)]])
    Ca = np.hstack([Cy, Dyw @ Er])
    Da = np.hstack([Dyu, Dyw @ Ev * gains])
    return control.ss(Aa, Ba, Ca, Da,
                      inputs=[f"tension/{d}" for d in names.MR_DAMPERS] + list(DISTURBANCES),
                      outputs=list(PERFORMANCE) + list(MEASUREMENTS), name="vehicle")


def design_plant(model, inputs: DesignInputs):
    """The unreduced design plant: vehicle plant and washout.

    :func:`vehicle_plant` with the washout on its measurements.
    Each measurement passes (s + eps) / (s + wc), wc = 2 pi ``inputs.washout``, eps =
    ``WASHOUT_LEAK`` wc: the controller's own washout (:mod:`controllers.hinf`).

    Returns
    -------
    control.StateSpace
        18 states more than :func:`vehicle_plant` (none more without washout).
    """
    import control

    G = vehicle_plant(model, inputs)
    if inputs.washout == 0.0:
        return G
    wc = 2.0 * np.pi * inputs.washout
    A, B, C, D = abcd(G)
    n, nm = A.shape[0], C.shape[0] - 3
    Aw = np.block([[A, np.zeros((n, nm))], [wc * C[3:], -wc * np.eye(nm)]])
    Bw = np.vstack([B, wc * D[3:]])
    Cw = np.block([[C[:3], np.zeros((3, nm))], [C[3:], -(1.0 - WASHOUT_LEAK) * np.eye(nm)]])
    return control.ss(Aw, Bw, Cw, D, inputs=G.input_labels, outputs=G.output_labels,
                      name="vehicle_washed")


def abcd(sys) -> tuple:
    """(A, B, C, D) of a state-space system as float arrays."""
    return tuple(np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))


def reduce_plant(G, order: int | None, case: int):
    """Balanced truncation of the vehicle plant, on scaled channels.

    Controls are scaled by N_ACT, the performance outputs by the peak of their W_p and the
    measurements by their noise level, so that the Hankel singular values weigh what the
    design weighs.

    Parameters
    ----------
    G : control.StateSpace
        From :func:`design_plant` (stable).
    order : int or None
        States kept; None: the smallest order within ``REDUCTION_TOL``.
    case : int
        Weight case.

    Returns
    -------
    Gr : control.StateSpace
        Reduced plant, same channels and units as ``G``.
    hsv : numpy.ndarray
        Hankel singular values of the scaled plant, descending.
    """
    import control

    if order is not None and order > G.nstates:
        raise ValueError(f"plant_order: must be <= {G.nstates}, got {order}")
    if np.max(np.linalg.eigvals(G.A).real) >= 0.0:
        raise PlantError("the vehicle plant is not stable; balanced truncation needs it")
    wp = [peak_gain(*abcd(realise(w))) for w in weights(case)["wp"]]
    su = np.concatenate([np.full(6, N_ACT), np.ones(G.ninputs - 6)])
    so = np.concatenate([wp, 1.0 / (Y_UNIT * noise_scale())])
    Gs = control.ss(G.A, G.B * su, so[:, None] * G.C, so[:, None] * G.D * su)
    with np.errstate(invalid="ignore"):  # round-off makes the smallest sqrt(-tiny)
        hsv = np.sort(np.nan_to_num(np.real(np.asarray(control.hsvd(Gs)))))[::-1]
    if order is None:
        tail = 2.0 * (hsv.sum() - np.cumsum(hsv))
        order = int(np.argmax(tail <= REDUCTION_TOL * hsv[0])) + 1
    Gr = control.balred(Gs, order, method="truncate")
    return control.ss(Gr.A, Gr.B / su, Gr.C / so[:, None], Gr.D / su / so[:, None],
                      inputs=G.input_labels, outputs=G.output_labels, name="reduced"), hsv


def generalised_plant(G, inputs: DesignInputs):
    """The generalised plant of thesis Fig. 3.8 (module docstring).

    Parameters
    ----------
    G : control.StateSpace
        Vehicle plant (:func:`design_plant` or :func:`reduce_plant`).
    inputs : DesignInputs
        Weight case and scales.

    Returns
    -------
    P : control.StateSpace
        Inputs [w_m (6), d (9), n (18), u (6)], outputs [z_m (6), z_p (3), z_u (6), y (18)].
    nmeas, ncon : int
        18 and 6.
    """
    import control

    w = weights(inputs.case)
    nd, nm = len(DISTURBANCES), len(MEASUREMENTS)
    hold = control.tf([-HOLD_DELAY * inputs.sample_time / 2.0, 1.0],
                      [HOLD_DELAY * inputs.sample_time / 2.0, 1.0])
    su = np.concatenate([np.full(6, N_ACT), np.ones(nd)])
    blocks = control.append(_copies(w["act"] * hold, 6),
                            control.ss(G.A, G.B * su, G.C, G.D * su),
                            _copies(w["wm"], 6), _copies(w["wu"], 6),
                            control.append(*[realise(x) for x in w["wp"]]),
                            _copies(w["wn"], nm))
    alpha = (uncertainty_scale(G, inputs) if inputs.uncertainty_scale is None
             else inputs.uncertainty_scale)
    scale = 1.0 / (Y_UNIT * noise_scale())
    # block inputs [act 6, G u 6, G d nd, Wm 6, Wu 6, Wp 3, Wn nm] = Q outputs + R external;
    # block outputs [act 6, G perf 3, G meas nm, Wm 6, Wu 6, Wp 3, Wn nm]
    i_act, i_gu, i_gd, i_wm, i_wu, i_wp, i_wn = np.cumsum([0, 6, 6, nd, 6, 6, 3])
    o_act, o_perf, o_meas, o_wm, o_wu, o_wp, o_wn = np.cumsum([0, 6, 3, nm, 6, 6, 3])
    e_wm, e_d, e_n, e_u = np.cumsum([0, 6, nd, nm])
    Q = np.zeros((blocks.ninputs, blocks.noutputs))
    R = np.zeros((blocks.ninputs, e_u + 6))
    S = np.zeros((15 + nm, blocks.noutputs))
    R[i_act:i_act + 6, e_wm:e_wm + 6] = alpha * np.eye(6)
    R[i_act:i_act + 6, e_u:e_u + 6] = np.eye(6)
    Q[i_gu:i_gu + 6, o_act:o_act + 6] = np.eye(6)
    R[i_gd:i_gd + nd, e_d:e_d + nd] = np.eye(nd)
    R[i_wm:i_wm + 6, e_u:e_u + 6] = np.eye(6)
    R[i_wu:i_wu + 6, e_u:e_u + 6] = np.eye(6)
    Q[i_wp:i_wp + 3, o_perf:o_perf + 3] = inputs.performance_scale * np.eye(3)
    R[i_wn:i_wn + nm, e_n:e_n + nm] = np.eye(nm)
    S[0:6, o_wm:o_wm + 6] = np.eye(6) / alpha
    S[6:9, o_wp:o_wp + 3] = np.eye(3)
    S[9:15, o_wu:o_wu + 6] = np.eye(6)
    S[15:, o_meas:o_meas + nm] = np.diag(scale)
    S[15:, o_wn:o_wn + nm] = np.diag(scale * noise_scale())
    A, B, C, D = abcd(blocks)
    F = np.linalg.inv(np.eye(D.shape[0]) - D @ Q)  # no algebraic loop: F = I + D Q
    P = control.ss(A + B @ Q @ F @ C, B @ (Q @ F @ D @ R + R), S @ F @ C, S @ F @ D @ R,
                   inputs=([f"w_m/{d}" for d in names.MR_DAMPERS]
                           + [f"d/{d}" for d in DISTURBANCES] + [f"n/{m}" for m in MEASUREMENTS]
                           + [f"u/{d}" for d in names.MR_DAMPERS]),
                   outputs=([f"z_m/{d}" for d in names.MR_DAMPERS]
                            + [f"z_p/{p}" for p in PERFORMANCE]
                            + [f"z_u/{d}" for d in names.MR_DAMPERS]
                            + [f"y/{m}" for m in MEASUREMENTS]), name="P")
    return P, nm, 6


def _copies(tf, k: int):
    import control

    return control.append(*([realise(tf)] * k))


def realise(tf):
    """A balanced state-space realisation of a SISO weight, the same with or without slycot.

    ``control.ss(tf)`` realises through SLICOT's TD04AD when slycot is installed and
    through scipy's companion form otherwise; the companion form of the actuator lag with
    the hold's Pade term has entries of 2e6, and the generalised plant built from it is
    ill-scaled enough to fail the rank tests of :func:`check_plant` (it did, on a fresh
    install without slycot). Here: scipy's controllable form, then a diagonal similarity
    that balances the square system matrix [A B; C D] (``scipy.linalg.matrix_balance``, no
    permutation); for one input and one output the transfer function is unchanged.

    Parameters
    ----------
    tf : control.TransferFunction
        SISO, proper.

    Returns
    -------
    control.StateSpace
    """
    import control
    from scipy.linalg import matrix_balance
    from scipy.signal import tf2ss

    num, den = control.tfdata(tf)
    A, B, C, D = tf2ss(np.asarray(num[0][0], dtype=float), np.asarray(den[0][0], dtype=float))
    n = A.shape[0]
    if n == 0:
        return control.ss([], [], [], D)
    Z = np.block([[A, B], [C, D]])
    _, (scale, _) = matrix_balance(Z, permute=False, separate=True)
    t = scale[:n] / scale[n]
    return control.ss(A * t[None, :] / t[:, None], B / t[:, None], C * t[None, :], D)


def peak_gain(A, B, C, D, freqs=None) -> float:
    """Largest singular value over a frequency grid.

    A numpy estimate of the H-infinity norm.

    Parameters
    ----------
    A, B, C, D : numpy.ndarray
        A stable continuous system.
    freqs : numpy.ndarray, optional
        Angular frequencies [rad/s]; 0 and 300 points over 1e-2 to 1e4 by default.
    """
    freqs = np.concatenate([[0.0], np.logspace(-2, 4, 300)]) if freqs is None else freqs
    eye = np.eye(A.shape[0])
    H = np.array([C @ np.linalg.solve(1j * w * eye - A, B) + D for w in freqs])
    return float(np.linalg.svd(H, compute_uv=False)[:, 0].max())


def uncertainty_scale(G, inputs: DesignInputs) -> float:
    """Scalar D-scale alpha of the actuator-uncertainty channel.

    The channel enters as alpha w_m and leaves as z_m / alpha, which leaves the robust
    stability block w_m -> z_m unchanged; alpha balances the open-loop peak gains from the
    disturbances and from w_m to the weighted performance outputs, as one scalar D step
    of a D-K iteration would.

    Parameters
    ----------
    G : control.StateSpace
        Vehicle plant (performance outputs first).
    inputs : DesignInputs
        Weight case.

    Returns
    -------
    float
        alpha [-].
    """
    import control

    w = weights(inputs.case)
    wp = control.append(*[realise(x) for x in w["wp"]])
    Gp = control.ss(G.A, G.B, G.C[:3], G.D[:3])
    Gu = wp * Gp[:, :6] * (N_ACT * _copies(w["act"], 6))
    return peak_gain(*abcd(wp * Gp[:, 6:])) / peak_gain(*abcd(Gu))


def partition(P, nmeas: int, ncon: int) -> tuple:
    """Blocks (A, B1, B2, C1, C2, D11, D12, D21, D22) of a plant."""
    A, B, C, D = abcd(P)
    nz, nw = C.shape[0] - nmeas, B.shape[1] - ncon
    return (A, B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:], D[nz:, :nw],
            D[nz:, nw:])


def _sv_ratio(M) -> float:
    s = np.linalg.svd(M, compute_uv=False)
    return float(s[-1] / s[0]) if s.size and s[0] > 0 else 0.0


def check_plant(P, nmeas: int, ncon: int) -> dict:
    """Check the SB10AD assumptions A1-A4 before any synthesis.

    Parameters
    ----------
    P : control.StateSpace
        Generalised plant, controls last among the inputs, measurements last among the
        outputs.
    nmeas, ncon : int
        Numbers of measurements and controls.

    Returns
    -------
    dict
        ``states``, ``rank_D12``, ``rank_D21``, ``rcond_D12``, ``rcond_D21`` (smallest
        over largest singular value), ``jw_rcond_A3``, ``jw_rcond_A4`` (worst on a grid).

    Raises
    ------
    PlantError
        Naming the assumption that fails: non-finite matrices, D22 not zero, D12 not of
        full column rank, D21 not of full row rank, (A, B2) not stabilizable, (C2, A) not
        detectable, or a rank loss on the imaginary axis.
    """
    A, B1, B2, C1, C2, D11, D12, D21, D22 = partition(P, nmeas, ncon)
    n = A.shape[0]
    if not all(np.all(np.isfinite(m)) for m in (A, B1, B2, C1, C2, D11, D12, D21, D22)):
        raise PlantError("the generalised plant has non-finite entries")
    if np.any(D22 != 0.0):
        raise PlantError("D22 (measurements x controls) must be zero: put a lag in front of "
                         "the plant")
    out = {"states": n}
    for name, M, full, what, hint in (
            ("D12", D12, ncon, "column", "weight every control directly (W_u needs a "
             "non-zero high-frequency gain)"),
            ("D21", D21, nmeas, "row", "put noise with a direct feedthrough on every "
             "measurement (W_n)")):
        rank = int(np.linalg.matrix_rank(M, tol=RANK_TOL * max(np.abs(M).max(), 1e-300)))
        out[f"rank_{name}"], out[f"rcond_{name}"] = rank, _sv_ratio(M)
        if rank < full or out[f"rcond_{name}"] < RANK_TOL:
            raise PlantError(f"{name} {M.shape} must have full {what} rank {full}, has rank "
                             f"{rank} (singular value ratio {out[f'rcond_{name}']:.2e}): {hint}")
    lam = np.linalg.eigvals(A)
    for mode in lam[lam.real >= -STABLE_TOL]:
        if _sv_ratio(np.hstack([A - mode * np.eye(n), B2])) < RANK_TOL:
            raise PlantError(f"(A, B2) is not stabilizable: mode {mode:.4g} is uncontrollable")
        if _sv_ratio(np.vstack([A - mode * np.eye(n), C2])) < RANK_TOL:
            raise PlantError(f"(C2, A) is not detectable: mode {mode:.4g} is unobservable")
    worst3 = worst4 = np.inf  # no invariant zero on the imaginary axis (grid and 0)
    for w in np.concatenate([[0.0], np.logspace(-2, 5, 36)]):
        Aw = A - 1j * w * np.eye(n)
        worst3 = min(worst3, _sv_ratio(np.block([[Aw, B2], [C1, D12]])))
        worst4 = min(worst4, _sv_ratio(np.block([[Aw, B1], [C2, D21]])))
    out["jw_rcond_A3"], out["jw_rcond_A4"] = float(worst3), float(worst4)
    for name, worst in (("A3 [A - jwI, B2; C1, D12]", worst3),
                        ("A4 [A - jwI, B1; C2, D21]", worst4)):
        if worst < RANK_TOL**2:
            raise PlantError(f"{name} loses rank on the imaginary axis (singular value "
                             f"ratio {worst:.2e})")
    return out


def lft(P, K, nmeas: int, ncon: int) -> tuple:
    """Closed loop of P with u = K y (SLICOT's sign), D22 = 0.

    Returns
    -------
    tuple of numpy.ndarray
        (A, B, C, D) of w -> z; states [plant, controller].
    """
    A, B1, B2, C1, C2, D11, D12, D21, _ = partition(P, nmeas, ncon)
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(m, dtype=float)) for m in K)
    return (np.block([[A + B2 @ Dk @ C2, B2 @ Ck], [Bk @ C2, Ak]]),
            np.vstack([B1 + B2 @ Dk @ D21, Bk @ D21]),
            np.hstack([C1 + D12 @ Dk @ C2, D12 @ Ck]), D11 + D12 @ Dk @ D21)


def _synthesize_here(P, nmeas, ncon, margin, gamma0):
    """Bisection on gamma over SB10AD's suboptimal controllers.

    Runs in the subprocess (SB10AD job 4).

    A gamma is accepted when SB10AD succeeds, its four rcond exceed ``RCOND_MIN`` and its
    closed loop is stable. The controller is recomputed at (1 + margin) x the smallest
    accepted gamma and its closed-loop norm verified (gamma relaxed until it is).
    """
    import control
    from slycot import sb10ad, tb01id
    from slycot.exceptions import SlycotError

    A, B, C, D = P
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    t0 = time.perf_counter()
    # diagonal state scaling: the weights' realisations span 1e-2 .. 1e4 rad/s
    _, A, B, C, _ = tb01id(n, m, p, 0.0, A.copy(), B.copy(), C.copy(), job="A")
    calls = 0

    def attempt(gamma):
        nonlocal calls
        calls += 1
        try:
            out = sb10ad(n, m, p, ncon, nmeas, gamma, A, B, C, D, job=4)
        except SlycotError:
            return None
        if np.min(out[9]) < RCOND_MIN or np.linalg.eigvals(out[5]).real.max() >= -STABLE_TOL:
            return None
        return out

    hi = float(gamma0)
    while attempt(hi) is None:
        hi *= 10.0
        if hi > GAMMA_MAX:
            raise SynthesisError(f"no admissible controller up to gamma = {GAMMA_MAX:g}")
    while hi > GAMMA_MIN and attempt(hi / 4.0) is not None:
        hi /= 4.0
    lo = hi / 4.0
    while hi / lo > 1.0 + GTOL:
        mid = np.sqrt(hi * lo)
        hi, lo = (mid, lo) if attempt(mid) is not None else (hi, mid)
    gamma = (1.0 + margin) * hi
    for _ in range(8):
        out = attempt(gamma)
        if out is not None:
            norm = float(control.linfnorm(control.ss(*out[5:9]))[0])
            if norm <= gamma * (1.0 + GTOL):
                break
        gamma *= 1.0 + margin
    else:
        raise SynthesisError(f"no verified controller between gamma {hi:.4g} and {gamma:.4g}")
    return {"gamma_opt": float(hi), "gamma": float(gamma), "Ak": out[1], "Bk": out[2],
            "Ck": out[3], "Dk": out[4], "rcond": np.asarray(out[9], dtype=float),
            "seconds": time.perf_counter() - t0, "norm": norm, "calls": calls,
            "max_re": float(np.linalg.eigvals(out[5]).real.max())}


def _child_main(folder: str) -> None:
    """Entry point of the synthesis subprocess.

    Reads ``in.npz``, writes ``out.npz`` or ``error.txt``.
    """
    folder = Path(folder)
    with np.load(folder / "in.npz") as f:
        args = ((f["A"], f["B"], f["C"], f["D"]), int(f["nmeas"]), int(f["ncon"]),
                float(f["margin"]), float(f["gamma0"]))
    try:
        out = _synthesize_here(*args)
    except Exception as exc:  # reported to the parent, which raises it
        (folder / "error.txt").write_text(f"{type(exc).__name__}: {exc}")
        raise SystemExit(1) from None
    np.savez(folder / "out.npz", **{k: np.asarray(v) for k, v in out.items()})


def _run_worker(args: tuple, timeout: float, states: int) -> dict:
    """Run :func:`_synthesize_here` in a subprocess, time-limited.

    The matrices travel through files in a temporary folder, so that nothing blocks before
    the time limit starts.
    """
    (A, B, C, D), nmeas, ncon, margin, gamma0 = args
    with tempfile.TemporaryDirectory(prefix="monorail-hinf-") as tmp:
        tmp = Path(tmp)
        np.savez(tmp / "in.npz", A=A, B=B, C=C, D=D, nmeas=nmeas, ncon=ncon, margin=margin,
                 gamma0=gamma0)
        root = str(Path(__file__).resolve().parents[1])  # the folder holding controllers/
        code = (f"import sys; sys.path.insert(0, {root!r}); "
                f"from controllers.hinf_design import _child_main; _child_main({str(tmp)!r})")
        # one BLAS thread unless told otherwise: the matrices are small, and OpenBLAS's
        # spinning threads slow a shared machine down tenfold
        env = {**{k: "1" for k in BLAS_THREADS}, **os.environ}
        proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, env=env)
        try:
            _, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            raise SynthesisTimeout(
                f"H-infinity synthesis did not finish within {timeout:g} s (generalised "
                f"plant of {states} states; process killed): raise timeout or lower "
                f"plant_order") from None
        if (tmp / "error.txt").is_file():
            raise SynthesisError(f"H-infinity synthesis failed: {(tmp / 'error.txt').read_text()}")
        if not (tmp / "out.npz").is_file():
            raise SynthesisError(f"the synthesis process exited with code {proc.returncode}: "
                                 f"{err.decode(errors='replace')[-2000:]}")
        with np.load(tmp / "out.npz") as f:
            out = {k: f[k] for k in f.files}
    for key in ("gamma_opt", "gamma", "seconds", "norm", "max_re"):
        out[key] = float(out[key])
    out["calls"] = int(out["calls"])
    return out


def synthesize(P, nmeas: int, ncon: int, timeout: float = 120.0, margin: float = 0.1,
               gamma0: float = 1e3) -> dict:
    """H-infinity controller of a plant, with a time limit.

    ``control.hinfsyn`` wraps SLICOT SB10AD with gamma = 1e100 and returns the controller
    at the end of SB10AD's own search, which can be unstable or miss its gamma without an
    error. Here SB10AD runs in a subprocess (a hung SLICOT call cannot be interrupted
    in-thread), the gamma search accepts only stable, well-conditioned controllers, and the
    result's closed-loop norm is verified.

    Parameters
    ----------
    P : control.StateSpace
        Generalised plant (:func:`generalised_plant`).
    nmeas, ncon : int
        Numbers of measurements and controls.
    timeout : float
        Time limit [s], > 0.
    margin : float
        Relative distance above the optimal gamma [-], > 0.
    gamma0 : float
        First gamma tried (raised x10 while not admissible) [-].

    Returns
    -------
    dict
        ``Ak, Bk, Ck, Dk`` (u = K y), ``gamma_opt``, ``gamma``, ``norm`` (verified),
        ``rcond`` (SB10AD's four), ``max_re`` (largest closed-loop pole real part
        [rad/s]), ``seconds`` (synthesis), ``wall`` (with the worker's start), ``calls``
        (SB10AD calls), ``checks`` (:func:`check_plant`).

    Raises
    ------
    PlantError
        From :func:`check_plant`, before SLICOT is called.
    SynthesisTimeout
        When the time limit passes.
    SynthesisError
        When no admissible, stable, verified controller is found.
    ImportError
        Without slycot.
    """
    if isinstance(timeout, bool) or not np.isfinite(timeout) or timeout <= 0:
        raise ValueError(f"timeout: must be a finite number > 0 s, got {timeout!r}")
    checks = check_plant(P, nmeas, ncon)
    require_slycot()
    t0 = time.perf_counter()
    result = _run_worker((abcd(P), nmeas, ncon, margin, gamma0), timeout, checks["states"])
    result["wall"], result["checks"] = time.perf_counter() - t0, checks
    return result


def require_slycot() -> None:
    """Raise a clear ImportError when slycot is missing."""
    try:
        import slycot  # noqa: F401
    except ImportError:
        raise ImportError("the H-infinity synthesis needs slycot (GPL-2.0, optional): "
                          "pip install monorail-sim[hinf]") from None
