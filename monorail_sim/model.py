"""The one protocol of the vehicle models: build from a scenario, run, return a RunResult.

Three models implement it, one folder each: the full 38-DOF MuJoCo vehicle
(:class:`monorail_sim.full.cosim.CoSimulation`), the 15-DOF reduced model
(:class:`monorail_sim.reduced.vehicle.ReducedVehicle`) and the quarter car
(:class:`monorail_sim.quarter_car.loop.QuarterCarRig`). Each is built from the scenario,
the run's :class:`~monorail_sim.world.World` (parameters, dampers, guideway: built once per
run) and the scenario's controller, and closes its loop through
:class:`~monorail_sim.control.ControlLoop`. ``monorail_sim.run`` knows no model: it asks
:func:`monorail_sim.models.build` for the scenario's and calls :meth:`Model.run`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

import numpy as np

from monorail_sim.result import RunResult

#: ``record(channel_names, units, body_names)`` -> the sinks a model writes its samples to
#: (each with ``write_samples(time, rows)`` and ``write_poses(time, pos, quat)``).
Record = Callable[[Sequence[str], Sequence[str], Sequence[str]], Sequence]
# Simulated seconds of samples per write of a finished run (a streaming run's flush).
BLOCK = 0.5


class DivergenceError(RuntimeError):
    """The simulation left the physical range; ``result`` holds what was computed."""

    def __init__(self, message: str, result: RunResult):
        super().__init__(message)
        self.result = result


class Model(Protocol):
    """A vehicle model of one scenario, ready to run.

    Attributes
    ----------
    name : str
        ``full``, ``reduced`` or ``quarter_car`` (the scenario's ``model``).
    controller : Controller
        The scenario's controller (reset by the model); its ``summary()`` goes into the
        run's summary.
    stop_requested : bool
        Set (by a signal handler) to end the run after the current step with status
        ``interrupted``.
    """

    name: str
    stop_requested: bool

    def run(self, duration: float | None = None, progress=None,
            record: Record | None = None) -> RunResult:
        """Run for ``duration`` seconds (default: the scenario's).

        ``progress(t, t_end)`` is called during the run; ``record`` is called once the
        model knows its channels and returns the sinks it writes its samples to (a model
        that streams writes as it goes, so an interrupted or killed run keeps them).

        Raises
        ------
        DivergenceError
            If the run left the physical range; ``result`` holds what came before.
        """


def write_whole(record: Record, result: RunResult, body_names: Sequence[str]) -> list:
    """Write a finished result into ``record``'s sinks, ``BLOCK`` seconds at a time.

    For the models that compute a run whole (the reduced model, the quarter car).

    Returns
    -------
    list
        The sinks (the caller closes them).
    """
    names = list(result.names)
    sinks = list(record(names, [result.units[n] for n in names], list(body_names)))
    data = (np.stack([result.channels[n] for n in names], 1) if names
            else np.zeros((result.time.size, 0)))
    t = result.time
    if t.size and sinks:
        edges = np.floor((t - t[0]) / BLOCK).astype(np.int64)
        for k in np.unique(edges):
            rows = edges == k
            for sink in sinks:
                sink.write_samples(t[rows], data[rows])
    return sinks
