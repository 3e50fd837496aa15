"""H-infinity control of the six MR dampers (thesis chapter 3).

The controller is synthesised on the reduced 15-DOF model at the run's speed
(:mod:`controllers.hinf_design`), checked on the unreduced plant and at the corners of the
thesis's parametric box, cached on disk, discretised at the controller's sample time and
run on what the vehicle's sensors give: the y and z specific force of the three
accelerometers (gravity removed from z) and the six damper strokes and stroke rates, each
through a first-order washout (the static strokes and the steady curving load are not
the linear design's business; the design includes the washout). Its output is a desired
tension per damper; the nominal LuGre model (eq. 2.13 inverted,
:func:`monorail_sim.dampers.desired_voltage`) turns it into a voltage in [0, V_max], with
the damper's internal state z estimated from the measured stroke rate (eq. 2.7). A force
the damper cannot give (it would have to push energy in, or needs more than V_max) is
clipped and counted.

Cache: one ``<hash>.npz`` per design in :func:`cache_dir`, keyed by the design plant's
matrices and every design input; a second run with the same inputs reads it (and needs no
slycot). The synthesis needs slycot (GPL-2.0): ``pip install monorail-sim[hinf]``. The
quarter car has no reduced 15-DOF model: ``reset`` refuses it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from controllers import hinf_design as hd
from monorail_sim.control import Controller, Design, Measurements
from monorail_sim.dampers import desired_voltage, z_update
from monorail_sim.reduced.elements import GRAVITY

# bump when the design, its checks or the stored fields change (part of the cache key)
DESIGN_VERSION = 1
# estimate: loop gains the sampled loop is checked at (clipping only lowers the gain)
LOOP_GAINS = (0.1, 0.25, 0.5, 0.75, 1.0)
# thesis Sec. 3.1: running tires +-15 %, car body and bogie masses +-10 %
CORNERS = tuple((t, m) for t in (0.85, 1.15) for m in (0.9, 1.1))


@dataclass(frozen=True)
class HInfParams:
    """Parameters of :class:`HInfinity`.

    Parameters
    ----------
    case : int
        Performance weights: 1 (thesis eq. 3.7) or 2 (eq. 3.8, ten times lower).
    plant_order : int, optional
        States of the balanced-truncated vehicle plant (of 57: 30 model, 9 disturbance
        filter, 18 washout states); None picks the smallest order whose error bound is
        within 3 % (``hinf_design.REDUCTION_TOL``).
    gamma_margin : float
        The controller is computed at (1 + gamma_margin) x the optimal gamma [-].
    timeout : float
        Time limit of the synthesis [s].
    cache_dir : str, optional
        Folder of the cached designs (:func:`cache_dir`).
    roughness_running, roughness_guide : float
        Constant weights W_r, roughness-rate amplitude of the running and guide surfaces
        [m/s]. Estimate: the rms roughness rate of ISO 8608 at 15 m/s over 0-150 Hz,
        sqrt(4 pi^2 n0^2 G_d(n0) V 150 Hz), G_d(n0) = 3e-6 and 1.5e-6 m^3 (thesis Sec. 2.3).
    lateral_accel : float
        Constant weight W_r of the curve's unbalanced lateral acceleration [m/s^2].
        Estimate: R 200 m at 15 m/s with 5 % cant gives 0.64 m/s^2.
    uncertainty_scale : float, optional
        D-scale of the actuator-uncertainty channel [-]; None balances it.
    washout : float
        Corner of the measurement washout [Hz]; 0 for none.
    performance_scale : float
        Factor on W_p [-]; 1 is the thesis. Lower values trade performance for gamma < 1,
        i.e. robust stability against the W_m uncertainty.
    discretization : str
        ``zoh`` (step-invariant, default) or ``tustin``. Tustin folds the controller's modes
        beyond the Nyquist frequency (up to 1e4 rad/s) onto z = -1, which destabilises the
        case 1 loop at 1 kHz; the step-invariant map keeps them as fast decaying modes.
    """

    case: int = 2
    plant_order: int | None = None
    gamma_margin: float = 0.1
    timeout: float = 120.0
    cache_dir: str | None = None
    roughness_running: float = 0.05
    roughness_guide: float = 0.035
    lateral_accel: float = 1.0
    uncertainty_scale: float | None = None
    washout: float = 0.1
    performance_scale: float = 1.0
    discretization: str = "zoh"

    def __post_init__(self) -> None:
        self.design_inputs(1e-3)  # validates the design fields
        if isinstance(self.timeout, bool) or not isinstance(self.timeout, (int, float)) \
                or not np.isfinite(self.timeout) or self.timeout <= 0:
            raise ValueError(f"timeout: must be a finite number > 0 s, got {self.timeout!r}")
        if self.discretization not in ("zoh", "tustin"):
            raise ValueError(f"discretization: must be zoh or tustin, got {self.discretization!r}")

    def design_inputs(self, sample_time: float) -> hd.DesignInputs:
        """The fields the synthesis depends on, for a sample time [s]."""
        fields = {f.name for f in dataclasses.fields(hd.DesignInputs)} - {"sample_time"}
        return hd.DesignInputs(sample_time=sample_time,
                               **{k: getattr(self, k) for k in sorted(fields)})


@dataclass(frozen=True)
class HInfDesign:
    """A synthesised controller in physical units, with its report.

    Attributes
    ----------
    Ak, Bk, Ck, Dk : numpy.ndarray
        Continuous controller, tension = K y: inputs the washed-out ``MEASUREMENTS``
        [m/s^2, m, m/s], outputs the 6 desired tensions [N] (eq. 2.50 order).
    gamma : float
        Closed-loop H-infinity norm bound the controller was computed for [-].
    report : dict
        Orders, Hankel singular values, checks, gammas, rcond, times, closed-loop poles.
    cached : bool
        True when read from the cache.
    path : pathlib.Path
        The cache file.
    """

    Ak: np.ndarray
    Bk: np.ndarray
    Ck: np.ndarray
    Dk: np.ndarray
    gamma: float
    report: dict
    cached: bool
    path: Path


def cache_dir(override: str | os.PathLike | None = None) -> Path:
    """Folder of the cached designs.

    Parameters
    ----------
    override : str or path-like, optional
        The folder itself; wins over the environment.

    Returns
    -------
    pathlib.Path
        ``override``, else ``$MONORAIL_SIM_CACHE/hinf``, else
        ``$XDG_CACHE_HOME/monorail-sim/hinf``, else ``~/.cache/monorail-sim/hinf``.
    """
    if override is not None:
        return Path(override).expanduser()
    if os.environ.get("MONORAIL_SIM_CACHE"):
        return Path(os.environ["MONORAIL_SIM_CACHE"]).expanduser() / "hinf"
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).expanduser() / "monorail-sim" / "hinf"


def cache_key(model, inputs: hd.DesignInputs) -> str:
    """Hash of everything a design depends on (24 hex characters)."""
    G = hd.design_plant(model, inputs)
    constants = {k: getattr(hd, k) for k in dir(hd) if k.isupper()}
    header = {"version": DESIGN_VERSION, "inputs": dataclasses.asdict(inputs),
              "constants": repr(sorted(constants.items())), "corners": CORNERS}
    h = hashlib.sha256(json.dumps(header, sort_keys=True).encode())
    for m in (*hd.abcd(G), model.M, model.K_elastic, model.C_elastic):
        h.update(np.ascontiguousarray(m, dtype=float).tobytes())
    return h.hexdigest()[:24]


def design_for(model, inputs: hd.DesignInputs, timeout: float = 120.0,
               folder: str | os.PathLike | None = None) -> HInfDesign:
    """H-infinity controller for a model, cached or synthesised.

    Parameters
    ----------
    model : ReducedModel
        The 15-DOF model at the run's speed.
    inputs : DesignInputs
        Weights, orders, sample time.
    timeout : float
        Time limit of the synthesis [s].
    folder : str or path-like, optional
        Cache folder (:func:`cache_dir` when None).

    Returns
    -------
    HInfDesign

    Raises
    ------
    ImportError
        Without slycot, when the design is not cached.
    PlantError, SynthesisTimeout, SynthesisError
        From :func:`hinf_design.synthesize`, or when the controller destabilises the
        unreduced plant or a corner of the parametric box.
    """
    path = cache_dir(folder) / f"{cache_key(model, inputs)}.npz"
    if path.is_file():
        with np.load(path, allow_pickle=False) as f:
            report = json.loads(str(f["report"]))
            return HInfDesign(f["Ak"], f["Bk"], f["Ck"], f["Dk"], float(f["gamma"]),
                              {**report, "cached": True}, True, path)
    hd.require_slycot()
    t0 = time.perf_counter()
    G = hd.design_plant(model, inputs)
    Gr, hsv = hd.reduce_plant(G, inputs.plant_order, inputs.case)
    P, nmeas, ncon = hd.generalised_plant(Gr, inputs)
    syn = hd.synthesize(P, nmeas, ncon, timeout=timeout, margin=inputs.gamma_margin)
    K = (syn["Ak"], syn["Bk"], syn["Ck"], syn["Dk"])
    # the reduced design on the unreduced plant, nominal and at the corners of the box
    P_full = hd.generalised_plant(G, inputs)[0]
    Acl, Bcl, Ccl, Dcl = hd.lft(P_full, K, nmeas, ncon)
    poles = {"nominal": float(np.linalg.eigvals(Acl).real.max())}
    for tire, mass in CORNERS:
        Pc = hd.generalised_plant(hd.design_plant(hd.perturbed(model, tire, mass), inputs),
                                  inputs)[0]
        poles[f"tire {tire:g}, mass {mass:g}"] = float(
            np.linalg.eigvals(hd.lft(Pc, K, nmeas, ncon)[0]).real.max())
    bad = [k for k, v in poles.items() if not v < -hd.STABLE_TOL]
    if bad:
        raise hd.SynthesisError(
            f"the design on the {Gr.nstates}-state reduced plant destabilises the unreduced "
            f"plant ({', '.join(bad)}: pole real parts {[poles[k] for k in bad]} rad/s); "
            f"raise plant_order")
    sy = 1.0 / (hd.Y_UNIT * hd.noise_scale())
    Ak, Bk, Ck, Dk = K[0], K[1] * sy, hd.N_ACT * K[2], hd.N_ACT * K[3] * sy
    alpha = (inputs.uncertainty_scale if inputs.uncertainty_scale is not None
             else hd.uncertainty_scale(G, inputs))
    report = {
        "case": inputs.case, "inputs": dataclasses.asdict(inputs), "uncertainty_scale": alpha,
        "vehicle_order": G.nstates, "plant_order": Gr.nstates,
        "generalised_order": P.nstates, "controller_order": int(Ak.shape[0]),
        "hankel": hsv.tolist(), "reduction_bound": float(2.0 * hsv[Gr.nstates:].sum() / hsv[0]),
        "gamma_opt": syn["gamma_opt"], "gamma": syn["gamma"], "norm": syn["norm"],
        "rcond": syn["rcond"].tolist(), "checks": syn["checks"],
        "synthesis_seconds": syn["seconds"], "worker_seconds": syn["wall"],
        "sb10ad_calls": syn["calls"], "reduced_max_re": syn["max_re"],
        "unreduced_max_re": poles,
        # ||W_m T_i||: the w_m -> z_m block, < 1 for robust stability against W_m
        "robust_stability_index": hd.peak_gain(Acl, Bcl[:, :6], Ccl[:6], Dcl[:6, :6]),
        "design_seconds": time.perf_counter() - t0, "cached": False,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")
    np.savez(tmp, Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, gamma=syn["gamma"], report=json.dumps(report))
    os.replace(tmp, path)
    return HInfDesign(Ak, Bk, Ck, Dk, float(syn["gamma"]), report, False, path)


def _needs_vehicle(design: Design) -> None:
    raise ValueError(
        "hinf needs the full vehicle: the reduced 15-DOF model "
        "(Design.reduced_model) and its six MR dampers; the quarter car "
        f"has neither (dampers: {', '.join(design.damper_names)})")


class HInfinity(Controller):
    """Thesis chapter 3 H-infinity control through the damper model.

    Logged states: ``gamma`` (the design's bound), ``state_norm`` (Euclidean norm of the
    discrete controller's state, mixed units), ``clipped`` (dampers clipped at this
    sample), ``clipped_total`` (damper-samples clipped so far) and
    ``tension_demand/<damper>`` [N].
    """

    Params = HInfParams

    def check(self, design: Design) -> None:
        if len(design.damper_names) != 6:
            _needs_vehicle(design)

    def reset(self, design: Design) -> None:
        """Synthesise (or load) the design and discretise it.

        Raises
        ------
        ValueError
            Without the reduced 15-DOF model (the quarter car) or six dampers.
        ImportError
            Without slycot when the design is not cached.
        SynthesisError
            When the sampled loop is unstable at a loop gain in (0, 1].
        """
        import control

        if design.reduced_model is None:
            _needs_vehicle(design)
        super().reset(design)
        model = design.reduced_model()
        Ts = float(design.sample_time)
        self.result = r = design_for(model, self.params.design_inputs(Ts),
                                     timeout=self.params.timeout, folder=self.params.cache_dir)
        method = {"zoh": "zoh", "tustin": "bilinear"}[self.params.discretization]
        Kd = control.sample_system(control.ss(r.Ak, r.Bk, r.Ck, r.Dk), Ts, method=method)
        self._K = tuple(np.asarray(m, dtype=float) for m in (Kd.A, Kd.B, Kd.C, Kd.D))
        fc = self.params.washout
        self._alpha = -np.expm1(-2.0 * np.pi * fc * Ts) if fc > 0 else 0.0
        self._leak = 1.0 - hd.WASHOUT_LEAK
        radii = {g: sampled_radius(model, self._K, Ts, self._alpha, self._leak, g)
                 for g in LOOP_GAINS}
        self.sampled_radius = max(radii.values())
        if not self.sampled_radius < 1.0:
            bad = ", ".join(f"{g:g}" for g, r in radii.items() if not r < 1.0)
            raise hd.SynthesisError(
                f"the sampled loop (Ts = {Ts:g} s, {self.params.discretization}) is unstable "
                f"at loop gain(s) {bad} (spectral radius {self.sampled_radius:.6f}); try "
                f"discretization zoh, case 2 or a lower performance_scale")
        dampers = design.damper_params
        if dampers is None:  # the shipped damper file
            from monorail_sim.dampers import load_params

            dampers = load_params()
        self._dampers, self._a0 = dampers, dampers.lugre_scaled().a0
        self._x = np.zeros(self._K[0].shape[0])
        self._low = None
        self._z = np.zeros(6)
        self._demand = np.zeros(6)
        self._clipped = self._clipped_total = 0
        self._names = tuple(f"tension_demand/{d}" for d in design.damper_names)

    @staticmethod
    def measurement_vector(meas: Measurements) -> np.ndarray:
        """The 18 design measurements of a sample.

        In ``hinf_design.MEASUREMENTS`` order [m/s^2, m, m/s].
        """
        acc = np.asarray(meas.accel, dtype=float)
        yz = np.column_stack([acc[:, 1], acc[:, 2] - GRAVITY]).ravel()
        return np.concatenate([yz, meas.stroke, meas.stroke_rate])

    def step(self, meas: Measurements) -> np.ndarray:
        """Voltages [V] for a sample: washout, controller, damper inverse."""
        y = self.measurement_vector(meas)
        if self._alpha > 0.0:  # washout (s + eps) / (s + wc), started at the first sample
            if self._low is None:
                self._low = y.copy()
            self._low += self._alpha * (y - self._low)
            y = y - self._leak * self._low
        Ad, Bd, Cd, Dd = self._K
        self._demand = Cd @ self._x + Dd @ y
        self._x = Ad @ self._x + Bd @ y
        rate = np.asarray(meas.stroke_rate, dtype=float)
        voltage, clipped = desired_voltage(-self._demand, rate, self._z, self._dampers)
        self._z = z_update(self._z, rate, self.design.sample_time, self._a0)
        self._clipped = int(np.count_nonzero(clipped))
        self._clipped_total += self._clipped
        return voltage

    def internal_state(self) -> dict[str, float]:
        """The logged states (class docstring), fixed names."""
        state = {"gamma": self.result.gamma, "state_norm": float(np.linalg.norm(self._x)),
                 "clipped": float(self._clipped), "clipped_total": float(self._clipped_total)}
        state.update({n: float(v) for n, v in zip(self._names, self._demand, strict=True)})
        return state

    def state_units(self) -> dict[str, str]:
        """SI unit of each logged state."""
        units = {"gamma": "-", "state_norm": "-", "clipped": "-", "clipped_total": "-"}
        units.update({n: "N" for n in self._names})
        return units


def loop_plant(model) -> tuple:
    """Unreduced loop plant: desired tensions -> measurements.

    The actuator lag included.

    Returns
    -------
    tuple of numpy.ndarray
        (A, B, C, D), D = 0: 39 + 6 states, inputs the 6 desired tensions [N], outputs the
        18 ``MEASUREMENTS`` (not washed out) [m/s^2, m, m/s].
    """
    A, B, C, D = hd.abcd(hd.vehicle_plant(model, hd.DesignInputs()))
    B, C, D = B[:, :6], C[3:], D[3:, :6]
    n = A.shape[0]
    Aa = np.block([[A, B], [np.zeros((6, n)), -np.eye(6) / hd.ACT_TAU]])
    Ba = np.vstack([np.zeros((n, 6)), np.eye(6) / hd.ACT_TAU])
    return Aa, Ba, np.hstack([C, D]), np.zeros((C.shape[0], 6))


def sampled_radius(model, K, Ts: float, alpha: float, k: float, gain: float = 1.0) -> float:
    """Spectral radius of the sampled loop.

    ZOH plant, washout, discrete controller.

    Parameters
    ----------
    model : ReducedModel
        The unreduced plant (:func:`loop_plant`).
    K : tuple of numpy.ndarray
        (Ad, Bd, Cd, Dd) of the discrete controller.
    Ts : float
        Sample period [s].
    alpha, k : float
        Washout l+ = l + alpha (y - l), y_w = y - k l (none for alpha = 0).
    gain : float
        Factor on the controller's output (a semi-active damper gives at most the demand).
    """
    from scipy.signal import cont2discrete

    Ap, Bp, Cp, _, _ = cont2discrete(loop_plant(model), Ts, method="zoh")
    Ad, Bd, Cd, Dd = K
    Bp = gain * Bp
    ny, nk = Cp.shape[0], Ad.shape[0]
    if alpha == 0.0:  # states [plant, controller]
        M = np.block([[Ap + Bp @ Dd @ Cp, Bp @ Cd], [Bd @ Cp, Ad]])
    else:  # states [plant, washout low-pass, controller]
        M = np.block([[Ap + Bp @ Dd @ Cp, -k * Bp @ Dd, Bp @ Cd],
                      [alpha * Cp, (1.0 - alpha) * np.eye(ny), np.zeros((ny, nk))],
                      [Bd @ Cp, -k * Bd, Ad]])
    return float(np.abs(np.linalg.eigvals(M)).max())
