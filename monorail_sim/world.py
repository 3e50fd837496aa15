"""What a run is made of, built once: parameters, dampers, guideway and wind.

``monorail_sim.run`` builds the world of a scenario once and hands it to the model, the
recorders and the metrics; nothing reads the vehicle file or builds the guideway again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from monorail_sim.dampers import load_params as load_damper_params


@dataclass(frozen=True)
class World:
    """The run's parameters and surroundings.

    Attributes
    ----------
    params : VehicleParams or QuarterCarParams
        The scenario's ``vehicle`` file (the quarter car's: Table 5.1).
    damper_params : DamperParams
        The scenario's damper file at the scenario's force scale (the file's on the
        vehicle, 1 on the quarter car unless ``dampers.force_scale`` says otherwise).
    guideway : Guideway or None
        The route and its roughness (None on the quarter car's road).
    stages : dict or None
        The quarter car's road stages, name -> (t_start, t_end) [s].
    wind : Wind or None
        The crosswind (None on the quarter car; falsy in calm air).
    """

    params: Any
    damper_params: Any
    guideway: Any = None
    wind: Any = None
    stages: dict | None = None

    def metric_params(self) -> dict:
        """The keyword arguments of ``metrics.compute_metrics`` this world gives."""
        if self.guideway is None:  # the quarter car's road
            return {"quarter_car_params": self.params, "stages": self.stages}
        return {"vehicle_params": self.params}

    @classmethod
    def build(cls, scenario, params=None) -> World:
        """The world of a validated scenario.

        Parameters
        ----------
        scenario : Scenario
            Any model's scenario.
        params : VehicleParams, optional
            Parameters to use instead of the scenario's file (checks that vary them).
        """
        dampers = load_damper_params(scenario.dampers.params)
        if scenario.model == "quarter_car":
            from monorail_sim.quarter_car.params import load_quarter_car

            scale = 1.0 if scenario.dampers.force_scale is None else scenario.dampers.force_scale
            return cls(params if params is not None else load_quarter_car(scenario.vehicle),
                       dampers.with_scale(scale), stages=scenario.road_stages())
        from monorail_sim.track.guideway import Guideway
        from monorail_sim.vehicle.params import load_params
        from monorail_sim.wind import Wind

        params = params if params is not None else load_params(scenario.vehicle)
        if scenario.dampers.force_scale is not None:
            dampers = dampers.with_scale(scenario.dampers.force_scale)
        return cls(params, dampers, Guideway.from_scenario(scenario),
                   Wind.from_scenario(scenario, params))
