"""The one control loop of every model: sample the sensors, ask the controller, hold.

The full vehicle, the 15-DOF reduced model and the quarter car each give the loop their
sensors' true values at a sample; the loop adds the scenario's noise (:class:`Sensors`),
asks the controller for the damper voltages, checks them and holds them until the next
sample (zero-order hold), and keeps the controller's logged states. What the voltages do
(the MR damper model) is the model's.
"""

from __future__ import annotations

import math

import numpy as np

from monorail_sim.control.contract import Controller, Design
from monorail_sim.control.sensors import Sensors

# Relative tolerance on "whole multiple" of the physics step (float round-off of 1/rate).
_MULTIPLE_RTOL = 1e-9


class ControlError(RuntimeError):
    """The controller returned what the loop cannot hold; the run ends there."""


class ControlLoop:
    """A controller closing the loop at its sample time.

    Parameters
    ----------
    controller : Controller
        The controller, not yet reset (``reset(design)`` is called here).
    design : Design
        What its designer knows; ``len(design.accelerometers)`` accelerometers (one at
        least) and one LVDT per damper are sampled.
    physics_step : float
        The model's step [s]; the sample time must be a whole multiple of it.
    noise : str
        Sensor noise, ``none`` or ``thesis_eq3_6`` (:mod:`monorail_sim.control.sensors`).
    seed : int
        The scenario seed (the noise's stream).
    name : str
        The controller's name in messages.

    Raises
    ------
    ValueError
        If the sample time is not a whole multiple of the physics step, or the controller
        refuses the design.
    """

    def __init__(self, controller: Controller, design: Design, physics_step: float,
                 noise: str = "none", seed: int = 0, name: str = "") -> None:
        ratio = design.sample_time / physics_step
        if round(ratio) < 1 or abs(ratio - round(ratio)) > _MULTIPLE_RTOL * ratio:
            raise ValueError(f"sample_time: {design.sample_time:g} s is not a whole multiple of"
                             f" the physics step {physics_step:g} s")
        self.every = int(round(ratio))
        self.controller, self.design = controller, design
        self.name = name or type(controller).__name__
        controller.reset(design)
        n = len(design.damper_names)
        self.sensors = Sensors(max(1, len(design.accelerometers)), n, design.sample_time, noise,
                               seed)
        self.voltage = np.zeros(n)
        self.states = tuple(controller.internal_state())
        self.values = np.zeros(len(self.states))
        self.controller.internal_values(self.values)
        self.sampled = bool(type(controller).sampled)
        self.attached = bool(type(controller).attached)

    def due(self, step: int) -> bool:
        """True when physics step ``step`` (from the start of the loop) begins a sample."""
        return step % self.every == 0

    def sample(self, t: float, accel: np.ndarray, stroke: np.ndarray,
               stroke_rate: np.ndarray) -> np.ndarray:
        """One sample: the readings with noise to the controller, its voltages held.

        Parameters
        ----------
        t : float
            Time of the sample [s].
        accel : numpy.ndarray
            (n_accelerometers, 3) true specific forces [m/s^2].
        stroke, stroke_rate : numpy.ndarray
            (n_dampers,) true damper strokes [m] and rates [m/s].

        Returns
        -------
        numpy.ndarray
            The held voltages (this loop's own array: copy it to keep it).

        Raises
        ------
        ControlError
            For voltages that are not one finite number per damper, or logged states
            whose names changed.
        """
        meas = self.sensors.sample(t, accel, stroke, stroke_rate)
        v = np.asarray(self.controller.step(meas), dtype=float)
        # math.isfinite on the list: 0.2 us where np.isfinite(v).all() took 1.3 a sample
        if v.shape != self.voltage.shape or not all(map(math.isfinite, v.tolist())):
            raise ControlError(f"controller {self.name} returned {v!r}; expected "
                               f"{self.voltage.size} finite voltages")
        self.voltage[:] = v
        try:
            self.controller.internal_values(self.values)
        except ValueError as exc:
            raise ControlError(f"controller {self.name} {exc} (they were {self.states})") from None
        return self.voltage

    def state_units(self) -> tuple[str, ...]:
        """SI unit of each logged state, in :attr:`states` order (``-`` where none)."""
        units = self.controller.state_units()
        return tuple(units.get(s, "-") for s in self.states)
