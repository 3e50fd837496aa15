"""Scenario files: a strict, typed schema for scenario YAML and its loader.

>>> from monorail_sim import scenario
>>> run = scenario.load("scenarios/thesis_sec4_1.yaml")
>>> run.track.segments[2].radius
150.0

Errors are :class:`ScenarioError` (a ``ValueError``) whose message names the file, the
line and the field path, e.g. ``scenarios/r200.yaml:14 track.segments[2].radius: must be
> 0 m, got -200``; design-rule findings are :class:`ScenarioWarning` (errors with
``track.strict: true``).
"""

from monorail_sim.scenario.errors import ScenarioError, ScenarioWarning
from monorail_sim.scenario.loader import load, loads
from monorail_sim.scenario.override import from_data, override, parse_path, to_data
from monorail_sim.scenario.reference import schema_reference
from monorail_sim.scenario.roughness import RoughnessGroup, RoughnessSpec
from monorail_sim.scenario.schema import (
    SHIPPED_VEHICLE,
    ControllerSpec,
    GustSpec,
    MetricsSpec,
    OutputsSpec,
    FullScenario,
    QuarterCarScenario,
    ReducedScenario,
    Scenario,
    SensorsSpec,
    TireSpec,
    TiresSpec,
    WindSpec,
)
from monorail_sim.scenario.track import Circular, Segment, Straight, Track, Transition

__all__ = [
    "SHIPPED_VEHICLE",
    "Circular",
    "ControllerSpec",
    "GustSpec",
    "MetricsSpec",
    "OutputsSpec",
    "RoughnessGroup",
    "RoughnessSpec",
    "FullScenario",
    "QuarterCarScenario",
    "ReducedScenario",
    "Scenario",
    "ScenarioError",
    "ScenarioWarning",
    "Segment",
    "SensorsSpec",
    "Straight",
    "TireSpec",
    "TiresSpec",
    "Track",
    "Transition",
    "WindSpec",
    "from_data",
    "load",
    "loads",
    "override",
    "parse_path",
    "schema_reference",
    "to_data",
]
