"""The models a scenario's ``model`` names, built by the one protocol of
:mod:`monorail_sim.model`."""

from __future__ import annotations

import importlib

from monorail_sim import registry
from monorail_sim.world import World

#: ``model`` -> (module, class) of its implementation, one folder each.
MODELS = {
    "full": ("monorail_sim.full.cosim", "CoSimulation"),
    "reduced": ("monorail_sim.reduced.vehicle", "ReducedVehicle"),
    "quarter_car": ("monorail_sim.quarter_car.loop", "QuarterCarRig"),
}


def build(scenario, world: World | None = None):
    """The scenario's model with its controller, ready to run.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.
    world : World, optional
        The run's world; built from the scenario when omitted.

    Returns
    -------
    Model
        :class:`~monorail_sim.model.Model`.
    """
    module, name = MODELS[scenario.model]
    cls = getattr(importlib.import_module(module), name)
    world = World.build(scenario) if world is None else world
    return cls(scenario, world=world, controller=registry.controller(scenario.controller))
