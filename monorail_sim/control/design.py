"""The designs the models give their controllers: the vehicle's and the rig's."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from monorail_sim.control.contract import Design, Mount
from monorail_sim.vehicle import layout, names

#: The quarter car's one damper.
QUARTER_CAR_DAMPER = "quarter_car"


def vehicle_design(params, damper_params, damper_model: str, speed: float,
                   sample_time: float, reduced_model: Callable | None) -> Design:
    """The vehicle's design: six MR dampers, three accelerometers on the car floor.

    Parameters
    ----------
    params : VehicleParams
        The vehicle.
    damper_params : DamperParams
        The dampers, at the run's force scale.
    damper_model : str
        ``lugre`` or ``bouc_wen``.
    speed : float
        The run's speed [m/s].
    sample_time : float
        The controller's sample period [s].
    reduced_model : callable or None
        Builds the 15-DOF model at ``speed``.
    """
    mounts = layout.damper_mounts(params)
    accel = tuple(Mount(s.name.split("/")[-1], s.pos, np.array([0.0, 0.0, 1.0]))
                  for s in layout.body_sites(params))
    return Design(sample_time=float(sample_time), damper_names=tuple(names.MR_DAMPERS),
                  v_max=float(damper_params.v_max), plant="vehicle", accelerometers=accel,
                  dampers=tuple(Mount(d, *mounts[d]) for d in names.MR_DAMPERS),
                  damper_params=damper_params, damper_model=damper_model, vehicle=params,
                  speed=float(speed), reduced_model=reduced_model)


def quarter_car_design(params, damper_params, damper_model: str, sample_time: float) -> Design:
    """The rig's design: one damper under the sprung mass, one accelerometer on it.

    Parameters
    ----------
    params : QuarterCarParams
        The rig (Table 5.1).
    damper_params : DamperParams
        Its damper, at the run's force scale.
    damper_model : str
        ``lugre`` or ``bouc_wen``.
    sample_time : float
        The controller's sample period [s].
    """
    up, origin = np.array([0.0, 0.0, 1.0]), np.zeros(3)
    return Design(sample_time=float(sample_time), damper_names=(QUARTER_CAR_DAMPER,),
                  v_max=float(damper_params.v_max), plant="quarter_car",
                  accelerometers=(Mount("sprung", origin, up),),
                  dampers=(Mount(QUARTER_CAR_DAMPER, origin, up),),
                  damper_params=damper_params, damper_model=damper_model, quarter_car=params)
