"""The 15-DOF reduced model of thesis Sec. 2.4 (eq. 2.25-2.51).

>>> from monorail_sim.reduced import ReducedModel, run
>>> model = ReducedModel.from_params(speed=10.0)          # shipped vehicle.yaml
>>> sys = model.state_space()                              # control.StateSpace
>>> result = run(scenario)                                 # RunResult, meta model "reduced"

The model takes damper forces step by step (``ReducedSimulation.step``) and closes the loop
with the scenario's controller (:class:`~monorail_sim.reduced.vehicle.ReducedVehicle`).
The quarter car of chapter 5 is :mod:`monorail_sim.quarter_car`.
"""

from monorail_sim.reduced.inputs import disturbance_sequence, track_at
from monorail_sim.reduced.model import (
    BODIES,
    DOF_NAMES,
    MOTIONS,
    ReducedModel,
    disturbance_names,
)
from monorail_sim.reduced.simulate import ReducedSimulation, discretize
from monorail_sim.reduced.vehicle import ReducedVehicle, run

__all__ = [
    "BODIES",
    "DOF_NAMES",
    "MOTIONS",
    "ReducedModel",
    "ReducedSimulation",
    "ReducedVehicle",
    "discretize",
    "disturbance_names",
    "disturbance_sequence",
    "run",
    "track_at",
]
