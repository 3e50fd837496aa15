"""The quarter car of thesis chapter 5: two masses on a line.

Displacements from static equilibrium, z up:

    m_s zdd_s = -k_s (z_s - z_u) - c (zd_s - zd_u) - f
    m_u zdd_u =  k_s (z_s - z_u) + c (zd_s - zd_u) + f - k_t (z_u - z_r) - c_t (zd_u - zd_r)

with the MR damper force f between the masses, TENSION positive (it pulls the sprung mass
down and the unsprung mass up; a passive damper gives f = c_mr * travel rate), the
suspension travel z_s - z_u (extension positive) and the road z_r. State
x = [z_s, z_u, zd_s, zd_u], input u = [f, z_r, zd_r]. Parameters: Table 5.1
(``params/quarter_car.yaml``, :mod:`monorail_sim.quarter_car.params`).
"""

from __future__ import annotations

import math

import numpy as np

from monorail_sim.quarter_car.params import QuarterCarParams, load_quarter_car
from monorail_sim.quarter_car.road import RoadProfile
from monorail_sim.reduced.simulate import ModalZOH, discretize
from monorail_sim.result import ChannelBuffer, RunResult

#: Output channels of the quarter car, in output order, with units.
CHANNELS = (("sprung/displacement", "m"), ("sprung/velocity", "m/s"),
            ("sprung/acceleration", "m/s^2"), ("unsprung/displacement", "m"),
            ("unsprung/acceleration", "m/s^2"), ("suspension/travel", "m"),
            ("suspension/travel_rate", "m/s"), ("tire/deflection", "m"),
            ("tire/dynamic_force", "N"))




class QuarterCar:
    """Linear quarter car with one MR-damper force input.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Table 5.1 values; the shipped file by default.
    """

    state_names = ("sprung/displacement", "unsprung/displacement", "sprung/velocity",
                   "unsprung/velocity")
    input_names = ("damper/force", "road/profile", "road/rate")

    def __init__(self, params: QuarterCarParams | None = None):
        self.params = load_quarter_car() if params is None else params

    def matrices(self):
        """(A, B, C, D) with outputs in ``CHANNELS`` order."""
        p = self.params
        ms, mu = p.sprung_mass, p.unsprung_mass
        ks, c, kt, ct = (p.suspension_stiffness, p.suspension_damping, p.tire_stiffness,
                         p.tire_damping)
        A = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                      [-ks / ms, ks / ms, -c / ms, c / ms],
                      [ks / mu, -(ks + kt) / mu, c / mu, -(c + ct) / mu]], dtype=float)
        B = np.array([[0, 0, 0], [0, 0, 0], [-1 / ms, 0, 0], [1 / mu, kt / mu, ct / mu]])
        C = np.array([[1, 0, 0, 0], [0, 0, 1, 0], A[2], [0, 1, 0, 0], A[3],
                      [1, -1, 0, 0], [0, 0, 1, -1], [0, -1, 0, 0], [0, -kt, 0, -ct]])
        D = np.zeros((C.shape[0], 3))
        D[2], D[4] = B[2], B[3]
        D[7, 1] = 1.0
        D[8, 1:] = kt, ct
        return A, B, C, D

    def state_space(self):
        """The model as a named ``control.StateSpace``."""
        import control

        A, B, C, D = self.matrices()
        return control.ss(A, B, C, D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=[c for c, _ in CHANNELS],
                          name="quarter_car")


class QuarterCarSimulation:
    """ZOH simulation of the quarter car over a road, steppable.

    Parameters
    ----------
    model : QuarterCar
        The model.
    road : RoadProfile
        Road samples; their spacing is the step.
    """

    def __init__(self, model: QuarterCar, road: RoadProfile):
        self.model, self.road = model, road
        t = road.time
        if t.size < 2:
            raise ValueError("road: needs at least two samples")
        self.dt = float(t[1] - t[0])
        A, B, self.C, self.D = model.matrices()
        self.Ad, self.Bd = discretize(A, B, self.dt)
        self.n_steps = t.size - 1
        self.reset()

    def reset(self) -> np.ndarray:
        """Back to t = 0, at rest on the initial road height."""
        self.k = 0
        z0 = self.road.height[0]
        self.x = np.array([z0, z0, 0.0, 0.0])
        self.buffer = ChannelBuffer([c for c, _ in CHANNELS] + ["road/profile", "damper/force"],
                                    [u for _, u in CHANNELS] + ["m", "N"], self.n_steps + 1)
        self.y = self._record(0.0)
        return self.y

    def _u(self, f):
        return np.array([f, self.road.height[self.k], self.road.rate[self.k]])

    def _record(self, f) -> np.ndarray:
        y = self.C @ self.x + self.D @ self._u(f)
        b = self.buffer
        b.data[self.k, :len(CHANNELS)] = y
        b.data[self.k, len(CHANNELS):] = self.road.height[self.k], f
        b.time[self.k] = self.road.time[self.k]
        b.count = self.k + 1
        return y

    @property
    def travel(self) -> float:
        """Suspension travel z_s - z_u now, extension positive [m]."""
        return float(self.x[0] - self.x[1])

    @property
    def travel_rate(self) -> float:
        """Suspension travel rate now [m/s]."""
        return float(self.x[2] - self.x[3])

    def step(self, damper_force: float) -> np.ndarray:
        """Advance one step with the damper force held over it.

        Parameters
        ----------
        damper_force : float
            MR damper force, tension positive [N].

        Returns
        -------
        numpy.ndarray
            Outputs at the new time, ``CHANNELS`` order, with this force still held.
            The record of the new sample is completed (its acceleration with the next
            force) by the next ``step``; sample k of a RunResult holds the force applied
            from t_k on, as in :meth:`run`.
        """
        f = float(damper_force)
        if not math.isfinite(f):
            raise ValueError(f"damper_force: must be finite, got {damper_force!r}")
        if self.k >= self.n_steps:
            raise ValueError("the road ends here; reset() to start over")
        self._record(f)  # sample k is complete once the force from t_k on is known
        self.x = self.Ad @ self.x + self.Bd @ self._u(f)
        self.k += 1
        self.y = self._record(f)  # provisional: the force held
        return self.y

    def result(self, meta=None) -> RunResult:
        """What has been stepped so far, as a RunResult."""
        info = {"model": "quarter_car", "physics_step": self.dt}
        info.update(meta or {})
        return self.buffer.to_result(meta=info)

    def run(self, damper_forces=None, meta=None) -> RunResult:
        """Whole road at once with given damper forces (zero by default).

        Parameters
        ----------
        damper_forces : array_like, optional
            (N + 1,) forces per sample, tension positive [N].
        meta : dict, optional
            Extra metadata.

        Returns
        -------
        RunResult
            Channels ``CHANNELS`` + ``road/profile``, ``damper/force``.
        """
        self.reset()
        N = self.n_steps
        f = np.zeros(N + 1) if damper_forces is None else np.asarray(damper_forces, float)
        if f.shape != (N + 1,) or not np.all(np.isfinite(f)):
            raise ValueError(f"damper_forces: expected {N + 1} finite forces, got {f.shape}")
        U = np.vstack([f, self.road.height, self.road.rate])
        Y = np.empty((self.C.shape[0], N + 1))
        Y[:, 0] = self.y
        Y[:, 1:], self.x = ModalZOH(self.Ad, self.Bd).response(self.x, U[:, :-1], self.C)
        Y[:, 1:] += self.D @ U[:, 1:]
        b = self.buffer
        b.data[:, :len(CHANNELS)] = Y.T
        b.data[:, len(CHANNELS):] = np.column_stack([self.road.height, f])
        b.time[:] = self.road.time
        b.count, self.k, self.y = N + 1, N, Y[:, -1].copy()
        return self.result(meta)
