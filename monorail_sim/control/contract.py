"""The contract between a model's control loop and a semi-active controller.

A controller is given at reset what a designer would have (:class:`Design`) and at each
sample only what sensors on the vehicle give (:class:`Measurements`). It returns one voltage
per MR damper, held by the loop until the next sample (zero-order hold). The full vehicle,
the 15-DOF reduced model and the quarter car all close their loop through this contract
(:class:`monorail_sim.control.loop.ControlLoop`); controllers import it from here and the
models never import a controller.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import numpy as np

if TYPE_CHECKING:  # types only: the contract imports no model
    from monorail_sim.dampers.params import DamperParams
    from monorail_sim.quarter_car.params import QuarterCarParams
    from monorail_sim.vehicle.params import VehicleParams

#: What a controller may be designed for: the monorail (full or reduced model) or the rig.
Plant = Literal["vehicle", "quarter_car"]


@dataclass(frozen=True)
class Mount:
    """Where a sensor or a damper is mounted on the sprung mass.

    Parameters
    ----------
    name : str
        The accelerometer's or damper's name.
    position : numpy.ndarray
        (3,) position relative to the sprung mass's centre of gravity, in its frame [m]
        (for a damper: its upper attachment).
    axis : numpy.ndarray
        (3,) unit vector in that frame: a damper's line, bottom to top (extension
        positive); an accelerometer's is unused (it reads three axes).
    """

    name: str
    position: np.ndarray
    axis: np.ndarray


@dataclass(frozen=True)
class Design:
    """What a controller designer knows before the run: every field is named.

    Parameters
    ----------
    sample_time : float
        Controller sample period [s].
    damper_names : tuple of str
        Damper names, in the order of the voltages (the vehicle's: thesis eq. 2.50, front
        vertical right, front lateral, front vertical left, then the rear ones).
    v_max : float
        Largest voltage a damper accepts [V].
    plant : str
        ``vehicle`` (the full or the reduced model) or ``quarter_car`` (the rig).
    accelerometers : tuple of Mount
        The accelerometers, in the order of ``Measurements.accel``'s rows.
    dampers : tuple of Mount
        The dampers' sites and lines, in ``damper_names`` order.
    damper_params : DamperParams or None
        The MR damper parameters of the plant (its force scale applied by the model).
    damper_model : str
        ``lugre`` or ``bouc_wen``: the model the plant's dampers run.
    vehicle : VehicleParams or None
        The vehicle's parameters (``plant`` vehicle).
    speed : float or None
        The run's speed [m/s] (``plant`` vehicle).
    quarter_car : QuarterCarParams or None
        The rig's parameters (``plant`` quarter_car).
    reduced_model : callable or None
        Builds the 15-DOF reduced model at the run's speed
        (:class:`monorail_sim.reduced.ReducedModel`, ``plant`` vehicle); called only by a
        controller that designs on it.

    A design for a scenario's validation has no parameters (they are None): a
    controller's :meth:`Controller.check` must need only the first three fields.
    """

    sample_time: float
    damper_names: tuple[str, ...]
    v_max: float
    plant: Plant = "vehicle"
    accelerometers: tuple[Mount, ...] = ()
    dampers: tuple[Mount, ...] = ()
    damper_params: DamperParams | None = None
    damper_model: str = "lugre"
    vehicle: VehicleParams | None = None
    speed: float | None = None
    quarter_car: QuarterCarParams | None = None
    reduced_model: Callable[[], Any] | None = None

    def need(self, field: str, who: str) -> Any:
        """The value of ``field``, or a ValueError saying ``who`` needs it.

        Raises
        ------
        ValueError
            ``<who> needs Design.<field> (plant <plant>)`` when the field is None or empty.
        """
        value = getattr(self, field)
        if value is None or (isinstance(value, tuple) and not value):
            raise ValueError(f"{who} needs Design.{field}, which this design (plant "
                             f"{self.plant}) does not have")
        return value


@dataclass(frozen=True)
class Measurements:
    """One sample of the vehicle's sensors.

    Parameters
    ----------
    t : float
        Time of the sample [s].
    accel : numpy.ndarray
        Accelerometer readings (specific force), shape (n_accelerometers, 3), in the
        sprung mass's frame [m/s^2]: on the vehicle (full and reduced model) the z axis
        reads +g at rest; the quarter car's rig zeroes its one reading at rest.
    stroke : numpy.ndarray
        Damper deflection per damper (LVDT), extension positive [m].
    stroke_rate : numpy.ndarray
        Damper deflection rate per damper [m/s].
    """

    t: float
    accel: np.ndarray
    stroke: np.ndarray
    stroke_rate: np.ndarray


class Controller:
    """Base class of the semi-active controllers.

    Subclasses set ``Params`` (a dataclass of their parameters with defaults) and implement
    :meth:`reset` and :meth:`step`. ``attached`` is False only for the controller that removes
    the dampers from the vehicle. ``sampled`` is False for a controller whose voltages do not
    depend on the measurements (it is asked once, and the full model then steps MuJoCo in
    blocks with no Python per step).
    """

    Params: ClassVar[type]
    attached: ClassVar[bool] = True
    sampled: ClassVar[bool] = True

    def __init__(self, params: Any) -> None:
        self.params = params

    @classmethod
    def from_config(cls, params: dict[str, Any]) -> "Controller":
        """Build the controller from the scenario's ``controller.params`` mapping.

        Raises
        ------
        ValueError
            For an unknown parameter, naming it and listing the valid ones.
        """
        valid = set(cls.Params.__dataclass_fields__)
        unknown = sorted(set(params) - valid)
        if unknown:
            raise ValueError(
                f"unknown parameter(s) {', '.join(unknown)}; expected one of: "
                f"{', '.join(sorted(valid)) or '(none)'}")
        return cls(cls.Params(**params))

    def check(self, design: Design) -> None:
        """Refuse parameters that do not fit the design.

        The design's v_max, sample time, dampers and plant. :meth:`reset` calls it first;
        a scenario's validation calls it too, with a Design that has no parameters, so a
        scenario that validates has parameters its run takes.

        Raises
        ------
        ValueError
            Naming the parameter (``voltage: must be <= v_max = 2 V, got 50``).
        """

    def reset(self, design: Design) -> None:
        """Prepare for a run with what the designer knows."""
        self.check(design)
        self.design = design

    def step(self, meas: Measurements) -> np.ndarray:
        """Return one voltage per damper [V] for this sample."""
        raise NotImplementedError

    def internal_state(self) -> dict[str, float]:
        """Named internal states to log each sample (adaptive estimates, filters).

        The names must stay the same through a run (they are recorded as channels
        ``controller/<name>``).
        """
        return {}

    def internal_values(self, out: np.ndarray) -> None:
        """Write the logged states' values into ``out``, in the order of their names.

        The loop calls this at every sample (``internal_state`` once, for the names); a
        controller with many states may override it with a copy into ``out``.

        Parameters
        ----------
        out : numpy.ndarray
            (n_states,) values, in the order of :meth:`internal_state`'s names.

        Raises
        ------
        ValueError
            If the names changed since the run began.
        """
        state = self.internal_state()
        if len(state) != out.size:
            raise ValueError(f"changed its logged states to {tuple(state)}")
        if state:
            out[:] = list(state.values())

    def state_units(self) -> dict[str, str]:
        """SI unit of each internal state (``-`` where none is given)."""
        return {}

    def summary(self) -> dict:
        """What the controller reports about its run, for ``summary.json`` (JSON-able)."""
        return {}
