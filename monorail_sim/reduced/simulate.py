"""Discrete-time simulation of the reduced model (exact ZOH).

The zero-order hold is exact, at the physics step.

``ReducedSimulation`` holds x_k = [q, qdot] at t_k = k dt and steps
x_{k+1} = Ad x_k + Bd [f_k, w_k] with (Ad, Bd) the exact ZOH of the continuous model
(matrix exponential of the augmented matrix), inputs held over [t_k, t_{k+1}). A
controller closes the loop step by step: read ``strokes`` / ``stroke_rates`` at t_k,
choose f_k, call ``step(f_k)``. ``run`` does the whole route at once with given (default
zero) damper forces: the inputs for all steps are one matrix product and the recursion runs
per mode of Ad (diagonalised, one first-order filter per eigenvalue), which takes
milliseconds for a route of minutes.
"""

from __future__ import annotations

import ctypes

import numpy as np
from scipy.linalg import expm

from monorail_sim.reduced.inputs import disturbance_rows
from monorail_sim.reduced.elements import disturbance_names
from monorail_sim.reduced.model import BODIES, DOF_NAMES, MOTIONS, ReducedModel
from monorail_sim.reduced.preload import static_sag
from monorail_sim.vehicle import names as names_

# estimate: above this condition number of Ad's eigenvectors the modal recursion could lose
# more than ~1e-8 relative accuracy; fall back to the plain step-by-step loop
_MODAL_MAX_COND = 1e7
_MOTION_UNITS = {"vertical": "m", "lateral": "m", "yaw": "rad", "pitch": "rad", "roll": "rad"}


def discretize(A, B, dt: float):
    """Exact zero-order-hold discretisation.

    Parameters
    ----------
    A : array_like
        (n, n) continuous state matrix [1/s].
    B : array_like
        (n, m) continuous input matrix.
    dt : float
        Sample period [s], > 0.

    Returns
    -------
    Ad, Bd : numpy.ndarray
        x_{k+1} = Ad x_k + Bd u_k for u held constant over the step.
    """
    A, B = np.asarray(A, float), np.asarray(B, float)
    if not np.isfinite(dt) or dt <= 0.0:
        raise ValueError(f"dt: must be a finite number > 0 s, got {dt!r}")
    n, m = B.shape
    if m <= n:
        aug = np.zeros((n + m, n + m))
        aug[:n, :n], aug[:n, n:] = A, B
        E = expm(aug * dt)
        return E[:n, :n], E[:n, n:]
    # many inputs (the 15-DOF model's disturbances): expm([[A, I], [0, 0]] dt) =
    # [[Ad, Gamma], [0, I]] with Gamma = int_0^dt e^(A t) dt, and Bd = Gamma B, one
    # (2n)^2 exponential instead of an (n + m)^2 one
    aug = np.zeros((2 * n, 2 * n))
    aug[:n, :n], aug[:n, n:] = A, np.eye(n)
    E = expm(aug * dt)
    return E[:n, :n], E[:n, n:] @ B


class ModalZOH:
    """x_{k+1} = Ad x_k + Bd u_k for all steps, mode by mode.

    Ad is diagonalised once (Ad = V diag(lambda) V^-1); each mode is then a first-order
    recursion z_{k+1} = lambda z_k + c_k (a compiled scan), and the outputs
    are recombined from one mode of each complex-conjugate pair. If the eigenvectors are
    ill-conditioned the plain loop is used instead.

    Parameters
    ----------
    Ad, Bd : numpy.ndarray
        Discrete system (n, n), (n, m).
    """

    def __init__(self, Ad, Bd):
        self.Ad, self.Bd = np.asarray(Ad, float), np.asarray(Bd, float)
        lam, vec = np.linalg.eig(self.Ad)
        self.modal = bool(np.linalg.cond(vec) <= _MODAL_MAX_COND)
        if self.modal:
            keep = lam.imag >= 0.0
            self.inv = np.linalg.inv(vec)[keep]
            self.lam = lam[keep]
            self.vec = vec[:, keep] * np.where(self.lam.imag > 0.0, 2.0, 1.0)

    def response(self, x0, U, C=None, columns=None, out=None):
        """Outputs C x_1 .. C x_N and the final state.

        Parameters
        ----------
        x0 : numpy.ndarray
            (n,) initial state.
        U : numpy.ndarray
            (m_used, N) inputs u_0 .. u_{N-1}, one row per used input (transposed).
        C : numpy.ndarray, optional
            (p, n) output matrix; the identity (states) by default.
        columns : array_like of int, optional
            Columns of Bd the rows of U drive; all by default.
        out : numpy.ndarray, optional
            (p, N) array to write Y into.

        Returns
        -------
        Y : numpy.ndarray
            (p, N): column k is C x_{k+1}.
        x_last : numpy.ndarray
            (n,) the state x_N.
        """
        Bd = self.Bd if columns is None else self.Bd[:, columns]
        C = np.eye(self.Ad.shape[0]) if C is None else np.asarray(C, float)
        x0 = np.asarray(x0, dtype=float)
        if not self.modal:
            b = (Bd @ U).T
            x, X = x0.copy(), np.empty_like(b)
            for k in range(b.shape[0]):
                x = self.Ad @ x + b[k]
                X[k] = x
            Y = C @ X.T
            if out is not None:
                out[...] = Y
                Y = out
            return Y, x
        Bm = self.inv @ Bd
        n = Bm.shape[0]
        c = np.vstack([Bm.real, Bm.imag]) @ U  # modal inputs, real parts then imaginary
        z0 = self.inv @ x0
        _modal_scan(self.lam.real.copy(), self.lam.imag.copy(), z0.real.copy(),
                    z0.imag.copy(), c[:n], c[n:])
        Cv = C @ self.vec
        x_last = self.vec.real @ c[:n, -1] - self.vec.imag @ c[n:, -1]
        return np.matmul(np.hstack([Cv.real, -Cv.imag]), c, out=out), x_last


def _modal_scan(lr, li, zr0, zi0, cr, ci) -> None:
    """In place: c[:, k] <- z_{k+1} = lambda z_k + c_k, complex as (real, imag) pairs
    (the plugins' library, ``plugins/src/modal_scan.cc``)."""
    global _SCAN
    if _SCAN is None:
        from monorail_plugins import load

        _SCAN = load().monorail_modal_scan
        p = ctypes.c_void_p
        _SCAN.argtypes, _SCAN.restype = [ctypes.c_int, ctypes.c_long, p, p, p, p, p, p], None
    arrays = [np.ascontiguousarray(a, dtype=float) for a in (lr, li, zr0, zi0)]
    for a in (cr, ci):
        if not (a.flags.c_contiguous and a.dtype == np.float64):
            raise ValueError("the modal inputs must be C-contiguous float64 (written in place)")
    _SCAN(cr.shape[0], cr.shape[1], *(a.ctypes.data for a in arrays), cr.ctypes.data,
          ci.ctypes.data)


_SCAN = None


def zoh_response(Ad, Bd, x0, U) -> np.ndarray:
    """States x_1..x_N of x_{k+1} = Ad x_k + Bd u_k, all at once.

    Parameters
    ----------
    Ad, Bd : numpy.ndarray
        Discrete system.
    x0 : numpy.ndarray
        (n,) initial state.
    U : numpy.ndarray
        (N, m) inputs u_0..u_{N-1}.

    Returns
    -------
    numpy.ndarray
        (N, n): row k is x_{k+1}.
    """
    return ModalZOH(Ad, Bd).response(x0, np.asarray(U, float).T)[0].T


class ReducedSimulation:
    """Step-by-step ZOH simulation of the reduced model.

    Parameters
    ----------
    model : ReducedModel
        The linear model (its speed is the run's speed).
    guideway : Guideway
        Route and roughness the disturbances are sampled from.
    dt : float
        Physics step [s].
    duration : float
        Run time [s]; the disturbances are precomputed for every step.
    wind : numpy.ndarray, optional
        (N + 1, 5) wind loads per sample (zero if None).
    """

    def __init__(self, model: ReducedModel, guideway, dt: float, duration: float, wind=None):
        self.model, self.guideway, self.dt = model, guideway, float(dt)
        self.n_steps = int(round(duration / self.dt))
        if self.n_steps < 1:
            raise ValueError(f"duration: must cover at least one step of {dt} s, got {duration}")
        self.times = self.dt * np.arange(self.n_steps + 1)
        rows = disturbance_rows(model, guideway, self.times, wind=wind)
        names = disturbance_names()
        self._w_used = np.array([i for i, n in enumerate(names) if n in rows], dtype=int)
        self._wT = np.empty((self._w_used.size, self.times.size))  # the non-zero inputs
        for r, i in enumerate(self._w_used):
            self._wT[r] = rows[names[i]]
        self._nw = len(names)
        A, B, self.Cy, self.Dy = model.matrices()
        self.Ad, self.Bd = discretize(A, B, self.dt)
        self._zoh = ModalZOH(self.Ad, self.Bd)
        self.reset()

    @property
    def w(self) -> np.ndarray:
        """All disturbances (N + 1, n_w), built on demand.

        Columns in ``disturbance_names`` order.
        """
        w = np.zeros((self.times.size, self._nw))
        w[:, self._w_used] = self._wT.T
        return w

    def through(self, D) -> np.ndarray:
        """``D w_k`` for every sample: (p, N + 1) from a (p, n_w) matrix, over the non-zero
        disturbances only."""
        return np.asarray(D, float)[:, self._w_used] @ self._wT

    def disturbance(self, k: int) -> np.ndarray:
        """The disturbance vector at sample k, (n_w,)."""
        w = np.zeros(self._nw)
        w[self._w_used] = self._wT[:, k]
        return w

    def reset(self, equilibrium: bool = True) -> np.ndarray:
        """Go back to t = 0; returns the outputs there.

        Parameters
        ----------
        equilibrium : bool
            Start at the static equilibrium of the initial disturbances (zero on a straight
            smooth start); False starts at the zero state.
        """
        self.k = 0
        self.f = np.zeros(6)
        self.x = np.zeros(self.Ad.shape[0])
        if equilibrium:
            self.x[:15] = self.model.static_response(self.disturbance(0))
        self.y = self._outputs(self.f)
        self._Y = self._F = None  # history of the stepped samples, allocated on first step
        return self.y

    def _outputs(self, f) -> np.ndarray:
        return self.Cy @ self.x + self.Dy @ np.concatenate([f, self.disturbance(self.k)])

    @property
    def time(self) -> float:
        """Current time t_k [s]."""
        return float(self.times[self.k])

    @property
    def q(self) -> np.ndarray:
        """Current 15 DOFs (``DOF_NAMES``) [m, rad]."""
        return self.x[:15].copy()

    @property
    def strokes(self) -> np.ndarray:
        """Current damper strokes, extension positive, eq. 2.50 order [m]."""
        return self.y[15:21].copy()

    @property
    def stroke_rates(self) -> np.ndarray:
        """Current damper stroke rates [m/s]."""
        return self.y[21:27].copy()

    def step(self, damper_forces) -> np.ndarray:
        """Advance one physics step with damper forces held over it.

        Parameters
        ----------
        damper_forces : array_like
            (6,) forces, eq. 2.50 order, tension positive [N].

        Returns
        -------
        numpy.ndarray
            Outputs at the new time (``model.output_names``: q, strokes, stroke rates).
        """
        f = np.asarray(damper_forces, dtype=float)
        if f.shape != (6,) or not np.all(np.isfinite(f)):
            raise ValueError(f"damper_forces: expected 6 finite forces in N, got {f!r}")
        if self.k >= self.n_steps:
            raise ValueError(f"the run ends at t = {self.times[-1]:g} s; reset() to start over")
        if self._Y is None:
            self._Y = np.full((self.Cy.shape[0], self.n_steps + 1), np.nan)
            self._F = np.full((self.n_steps + 1, 6), np.nan)
            self._Y[:, 0] = self.y
        self._F[self.k] = f
        self.x = self.Ad @ self.x + self.Bd @ np.concatenate([f, self.disturbance(self.k)])
        self.k += 1
        self.f = f
        self.y = self._outputs(f)
        self._Y[:, self.k], self._F[self.k] = self.y, f  # force held until the next step
        return self.y

    def result(self, meta=None):
        """The samples stepped so far (t_0 .. t_k) as a RunResult.

        Sample k holds the outputs at t_k and the damper force applied from t_k on (the
        last sample: the force still held).
        """
        if self._Y is None:  # nothing stepped yet
            return self._result(self.y[:, None], self.f[None, :], meta)
        n = self.k + 1
        return self._result(self._Y[:, :n], self._F[:n], meta)

    def run(self, damper_forces=None, meta=None):
        """Whole run from t = 0 with given damper forces, vectorised.

        Parameters
        ----------
        damper_forces : numpy.ndarray, optional
            (N + 1, 6) forces per sample, tension positive [N] (force k is held over
            [t_k, t_k+1); the last row only enters the recorded force); zero if None.
        meta : dict, optional
            Extra RunResult metadata.

        Returns
        -------
        RunResult
            One sample per physics step, t = 0 .. N dt.
        """
        self.reset()
        N = self.n_steps
        F = np.zeros((N + 1, 6)) if damper_forces is None else np.asarray(damper_forces, float)
        if F.shape != (N + 1, 6) or not np.all(np.isfinite(F)):
            raise ValueError(f"damper_forces: expected finite forces of shape ({N + 1}, 6), "
                             f"got {F.shape}")
        f_used = np.flatnonzero(np.any(F != 0.0, axis=0))
        cols = np.concatenate([f_used, 6 + self._w_used])
        U = np.vstack([F[:, f_used].T, self._wT]) if f_used.size else self._wT
        Y = np.empty((self.Cy.shape[0], N + 1))
        Y[:, 0] = self.y
        x_last = self._zoh.response(self.x, U[:, :-1], self.Cy, cols, out=Y[:, 1:])[1]
        D = self.Dy[:, cols]
        used = np.flatnonzero(np.any(D != 0.0, axis=1))  # only the strokes see w directly
        if used.size:
            rows = slice(used[0], used[-1] + 1)
            Y[rows, 1:] += D[rows] @ U[:, 1:]
        self.k, self.x, self.y, self.f = N, x_last, Y[:, -1].copy(), F[-1].copy()
        self._Y, self._F = Y, F.copy()
        return self._result(Y, F, meta)

    def _result(self, Y, F, meta):
        """RunResult from outputs Y (27, N + 1) and forces F (N + 1, 6)."""
        from monorail_sim.result import RunResult

        m = self.model
        g = m.params.geometry
        offsets = (0.0, g.Lx1, -g.Lx2)
        sag = static_sag(m.params) if m.geometric else dict.fromkeys(names_.BOGIES, 0.0)
        body_sag = float(np.mean(list(sag.values())))
        times = self.times[:Y.shape[1]].copy()
        channels, units = {}, {}
        for i, b in enumerate(BODIES):
            for mo in MOTIONS:
                channels[f"{b}/{mo}"] = Y[DOF_NAMES.index(f"{b}/{mo}")]
                units[f"{b}/{mo}"] = _MOTION_UNITS[mo]
            channels[f"{b}/station"] = m.speed * times + offsets[i]
            units[f"{b}/station"] = "m"
        Ft = np.ascontiguousarray(F.T)
        for j, d in enumerate(m.damper_names):
            for key, row, unit in (("stroke", Y[15 + j], "m"), ("stroke_rate", Y[21 + j], "m/s"),
                                   ("force", Ft[j], "N")):
                channels[f"damper/{d}/{key}"] = row
                units[f"damper/{d}/{key}"] = unit
        channels["speed"] = np.full(times.size, m.speed)
        units["speed"] = "m/s"
        info = {"model": "reduced", "dofs": 15, "speed": m.speed, "physics_step": self.dt,
                "vertical_reference": "static equilibrium on a straight level track",
                # heights above the beam top of that equilibrium: the loaded ones (nominal
                # less the running tires' static sag) when built about it
                "nominal_height": {"car_body": g.body_cog_height - body_sag,
                                   "bogie_front": g.bogie_cog_height - sag["bogie_front"],
                                   "bogie_rear": g.bogie_cog_height - sag["bogie_rear"]},
                "geometric": m.geometric,
                "parameters": str(m.params.path)}
        info.update(meta or {})
        status = "complete" if np.all(np.isfinite(Y)) else "diverged"
        return RunResult(times, channels, units, info, status,
                         "" if status == "complete" else "non-finite outputs")

