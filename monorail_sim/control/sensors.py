"""The vehicle's sensors: what a controller is given at each sample.

Accelerometers on the car floor (above each bogie and at the centre, three axes, car-body
axes, specific force as a real accelerometer reads it) and a displacement transducer (LVDT)
across every MR damper, with its rate. No force sensor.

Noise ``thesis_eq3_6``: each channel gets white noise shaped by the thesis's sensor-noise
weight w_n(s) = 1e-3 (10 s + 1) / (0.1 s + 1) (eq. 3.6: 1e-3 at low frequency, 0.1 at high),
discretised exactly (zero-order hold) at the sample period, in the channel's SI unit for the
accelerometers [m/s^2]. The thesis gives no figure for the displacement sensors: estimate,
the same shape scaled to a displacement transducer's resolution, 1e-3 of it for the stroke
[m] (1 um at low frequency, 0.1 mm at high) and 1e-2 for its rate [m/s]. The noise comes
from its own random stream of the scenario seed, so the same seed gives the same noise.
"""

from __future__ import annotations

import numpy as np

from monorail_sim.control.contract import Measurements

# thesis eq. 3.6: w_n(s) = 1e-3 (10 s + 1) / (0.1 s + 1)
NOISE_NUM = (1e-2, 1e-3)
NOISE_DEN = (0.1, 1.0)
# estimate: displacement-transducer noise relative to the accelerometers' (module docstring)
STROKE_SCALE = 1e-3
STROKE_RATE_SCALE = 1e-2
# stream index of the sensor noise within the scenario seed (roughness uses its own)
NOISE_STREAM = 101


class Sensors:
    """Samples the vehicle's sensors, with the scenario's noise.

    Parameters
    ----------
    n_accel : int
        Number of accelerometers (three axes each).
    n_dampers : int
        Number of damper LVDTs.
    sample_time : float
        Sample period [s].
    noise : str
        ``none`` or ``thesis_eq3_6``.
    seed : int
        Scenario seed.
    """

    def __init__(self, n_accel: int, n_dampers: int, sample_time: float, noise: str,
                 seed: int) -> None:
        if noise not in ("none", "thesis_eq3_6"):
            raise ValueError(f"noise: must be none or thesis_eq3_6, got {noise!r}")
        self.n_accel, self.n_dampers = n_accel, n_dampers
        self.noise = noise
        n = 3 * n_accel + 2 * n_dampers
        self._scale = np.concatenate([np.ones(3 * n_accel), np.full(n_dampers, STROKE_SCALE),
                                      np.full(n_dampers, STROKE_RATE_SCALE)])
        self._abcd = None
        if noise != "none":  # scipy.signal (0.4-0.7 s, 48 MB to import) only for noise
            from scipy import signal

            A, B, C, D, _ = signal.cont2discrete(signal.tf2ss(NOISE_NUM, NOISE_DEN),
                                                 sample_time, method="zoh")
            self._abcd = (float(A[0, 0]), float(B[0, 0]), float(C[0, 0]), float(D[0, 0]))
        self._state = np.zeros(n)
        self._rng = np.random.default_rng(np.random.SeedSequence([seed, NOISE_STREAM]))

    def _noise(self) -> np.ndarray:
        if self.noise == "none":
            return np.zeros_like(self._state)
        a, b, c, d = self._abcd
        w = self._rng.standard_normal(self._state.size)
        out = c * self._state + d * w
        self._state = a * self._state + b * w
        return out * self._scale

    def sample(self, t: float, accel: np.ndarray, stroke: np.ndarray,
               stroke_rate: np.ndarray) -> Measurements:
        """One sample: the true values plus noise.

        Parameters
        ----------
        t : float
            Time [s].
        accel : numpy.ndarray
            (n_accel, 3) specific force in car-body axes [m/s^2].
        stroke, stroke_rate : numpy.ndarray
            (n_dampers,) damper extension [m] and its rate [m/s].
        """
        if self.noise == "none":  # the true values, copied (a controller may keep them)
            return Measurements(t, np.array(accel, dtype=float).reshape(self.n_accel, 3),
                                np.array(stroke, dtype=float), np.array(stroke_rate, dtype=float))
        e = self._noise()
        na = 3 * self.n_accel
        nd = self.n_dampers
        return Measurements(
            t=t,
            accel=np.asarray(accel, dtype=float).reshape(self.n_accel, 3) + e[:na].reshape(-1, 3),
            stroke=np.asarray(stroke, dtype=float) + e[na:na + nd],
            stroke_rate=np.asarray(stroke_rate, dtype=float) + e[na + nd:],
        )
