"""A semi-active controller closing the loop on the quarter car (thesis chapter 5).

The controller sees what the rig's sensors give (Sec. 5.1): the sprung mass's vertical
acceleration, the suspension travel (LVDT) and its rate, at its sample rate, with the
scenario's noise; it returns the voltage of the one MR damper, held until the next sample.
The controller is designed with the nominal parameters (``design_params``,
``design_damper``) while the plant may carry others (``plant_params``, ``plant_damper``):
that is how the model-error checks of Fig. 4.10-4.11 and 5.10 are run.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from monorail_sim.control import ControlError, ControlLoop, Controller
from monorail_sim.control.design import QUARTER_CAR_DAMPER, quarter_car_design
from monorail_sim.dampers import MRDamperSet
from monorail_sim.dampers import load_params as load_damper_params
from monorail_sim.model import DivergenceError, write_whole
from monorail_sim.quarter_car.model import QuarterCar, QuarterCarSimulation
from monorail_sim.quarter_car.params import load_quarter_car
from monorail_sim.quarter_car.road import RoadProfile
from monorail_sim.result import RunResult

DAMPER = QUARTER_CAR_DAMPER


def run_quarter_car(controller: Controller, road, *, design_params=None, plant_params=None,
                    damper_model: str = "lugre", design_damper=None, plant_damper=None,
                    sample_rate: float | None = None, noise: str = "none", seed: int = 0,
                    attached: bool | None = None, should_stop=None) -> RunResult:
    """Run ``controller`` on the quarter car over ``road``.

    Parameters
    ----------
    controller : Controller
        A controller instance (``reset`` is called here).
    road : RoadProfile
        Road under the wheel; its sample spacing is the physics step.
    design_params, plant_params : QuarterCarParams, optional
        Parameters the controller is told / the simulated plant has (default: Table 5.1).
    damper_model : str
        ``lugre`` or ``bouc_wen``.
    design_damper, plant_damper : DamperParams, optional
        Damper parameters the controller is told / the plant's damper has. Default: the
        lab damper of Table 2.1 unscaled (force scale 1), as on the thesis's rig.
    sample_rate : float, optional
        Controller sample rate [Hz]; its period must be a whole multiple of the road's
        step. Default: every step (the rig's 250 Hz with the shipped parameters).
    noise : str
        Sensor noise, ``none`` or ``thesis_eq3_6``.
    seed : int
        Noise seed.
    attached : bool, optional
        Damper present; default: the controller class's ``attached``.
    should_stop : callable, optional
        Polled after every step; True ends the run there with status ``interrupted``,
        keeping the samples so far.

    Returns
    -------
    RunResult
        The quarter car's channels plus ``damper/quarter_car/<stroke, velocity, force,
        voltage_command, voltage, power>`` (force pushing the ends apart, as on the full
        model) and ``controller/<state>``. A controller that returns a non-finite
        voltage, or changes the names of its states, ends the run there: the result keeps
        the samples before, with ``status`` ``diverged`` and the reason in ``message``.
    """
    design_params = load_quarter_car() if design_params is None else design_params
    plant_params = design_params if plant_params is None else plant_params
    if design_damper is None:
        # the rig's own damper: Table 2.1 as identified, unscaled (the vehicle's scale of
        # mr_damper.yaml would overdamp the 248 kg sprung mass of Table 5.1)
        design_damper = load_damper_params().with_scale(1.0)
    plant_damper = design_damper if plant_damper is None else plant_damper
    attached = type(controller).attached if attached is None else attached
    sim = QuarterCarSimulation(QuarterCar(plant_params), road)
    dt = sim.dt
    sample_rate = 1.0 / dt if sample_rate is None else float(sample_rate)
    try:
        loop = ControlLoop(controller, quarter_car_design(design_params, design_damper,
                                                          damper_model, 1.0 / sample_rate),
                           dt, noise, seed, getattr(controller, "name", ""))
    except ValueError as exc:
        if "whole multiple" not in str(exc):
            raise
        raise ValueError(f"sample_rate: its period must be a whole multiple of the road's "
                         f"step {dt} s, got {sample_rate} Hz") from None
    every = loop.every
    dampers = MRDamperSet(damper_model, plant_damper, n=1, names=(DAMPER,))
    states = loop.states
    n = sim.n_steps
    log = {k: np.zeros(n + 1) for k in ("stroke", "velocity", "force", "voltage_command",
                                        "voltage", "power")}
    ctrl = np.zeros((n + 1, len(states)))
    y = sim.y
    voltage = np.zeros(1)
    accel_index = [c for c, _ in _channels()].index("sprung/acceleration")
    status, message, kept = "complete", "", n + 1
    for k in range(n + 1):
        stroke, rate = np.array([sim.travel]), np.array([sim.travel_rate])
        if loop.due(k):
            accel = np.array([[0.0, 0.0, y[accel_index]]])
            try:
                voltage = loop.sample(k * dt, accel, stroke, rate)
            except ControlError as exc:  # a diverged run keeps the samples before this one
                status, kept = "diverged", k
                message = f"diverged at t = {k * dt:.4f} s: {exc}"
                break
        ctrl[k] = loop.values
        if attached:
            force = float(dampers.step(stroke, rate, voltage, dt)[0])
            power = float(dampers.power[0])
            applied = float(dampers.voltage_applied[0])
        else:
            force, power, applied = 0.0, 0.0, 0.0
        for key, value in (("stroke", stroke[0]), ("velocity", rate[0]), ("force", force),
                           ("voltage_command", voltage[0]), ("voltage", applied),
                           ("power", power)):
            log[key][k] = value
        if k < n:
            y = sim.step(-force)  # the quarter car takes tension positive
        if should_stop is not None and k < n and should_stop():
            status, kept = "interrupted", k + 1
            message = f"interrupted at t = {k * dt:.4f} s"
            break
    result = sim.result(meta={"controller": getattr(controller, "name", type(controller).__name__),
                              "dampers": damper_model if attached else "removed",
                              "sample_time": every * dt, "sensor_noise": noise,
                              "voltage_clipped_samples": [int(c) for c in dampers.clipped_count]})
    if kept < n + 1:
        result = result.window(-math.inf, (kept - 0.5) * dt)
        log = {key: values[:kept] for key, values in log.items()}
        ctrl = ctrl[:kept]
    units = {"stroke": "m", "velocity": "m/s", "force": "N", "voltage_command": "V",
             "voltage": "V", "power": "W"}
    channels = dict(result.channels)
    channels.pop("damper/force", None)
    unit_map = {k: v for k, v in result.units.items() if k != "damper/force"}
    for key, values in log.items():
        channels[f"damper/{DAMPER}/{key}"] = values
        unit_map[f"damper/{DAMPER}/{key}"] = units[key]
    state_units = controller.state_units()
    for i, name in enumerate(states):
        channels[f"controller/{name}"] = ctrl[:, i]
        unit_map[f"controller/{name}"] = state_units.get(name, "-")
    return dataclasses.replace(result, channels=channels, units=unit_map, status=status,
                               message=message)


def scenario_road(scenario, params, duration: float | None = None):
    """The road of a quarter-car scenario, sampled at its physics step.

    Parameters
    ----------
    scenario : Scenario
        ``model: quarter_car``; its ``road``, ``speed``, ``physics_step`` and ``seed``.
    params : QuarterCarParams
        The scenario's parameter file (the Fig. 5.3 road's stage numbers).
    duration : float, optional
        Run time [s] to sample; default the scenario's.

    Returns
    -------
    RoadProfile
    """
    from monorail_sim.quarter_car.road import iso8608_road, thesis_road
    from monorail_sim.scenario.road import ISO_BAND
    from monorail_sim.track.roughness import ISO8608

    road, dt = scenario.road, scenario.physics_step
    end = scenario.end_time if duration is None else float(duration)
    if road.profile == "thesis_fig5_3":
        profile = thesis_road(params, dt=dt, seed=scenario.seed, speed=scenario.speed)
        n = int(round(end / dt)) + 1
        if n < profile.time.size:
            profile = RoadProfile(profile.time[:n], profile.height[:n], profile.rate[:n],
                                  profile.stages)
        return profile
    level = road.level if road.class_ is None else ISO8608.from_class(road.class_).level
    band = tuple(road.band) if road.band is not None else ISO_BAND
    return iso8608_road(scenario.speed, end, dt, level, band, seed=scenario.seed)


class QuarterCarRig:
    """A ``model: quarter_car`` scenario: the rig with the scenario's controller.

    The scenario's parameter file (``vehicle``) is the plant and the controller's design
    alike; its damper (``dampers``) runs at the world's force scale, 1 by default (the lab
    damper of Table 2.1, as on the rig); the controller samples at ``sensors.rate`` with
    ``sensors.noise``; the road is :func:`scenario_road`.

    Parameters
    ----------
    scenario : Scenario
        A validated quarter-car scenario.
    world : World
        Its parameters and damper (:class:`monorail_sim.world.World`).
    controller : Controller
        The scenario's controller, not yet reset.
    """

    name = "quarter_car"

    def __init__(self, scenario, world, controller) -> None:
        self.scenario, self.world, self.controller = scenario, world, controller
        self.stop_requested = False  # set by a signal: the run ends after its step

    def run(self, duration: float | None = None, progress=None, record=None) -> RunResult:
        """Run over the scenario's road (the protocol of :mod:`monorail_sim.model`).

        Raises
        ------
        DivergenceError
            If the controller fails; its ``result`` holds the samples before.
        """
        sc, world = self.scenario, self.world
        road = scenario_road(sc, world.params, duration)
        result = run_quarter_car(self.controller, road, design_params=world.params,
                                 damper_model=sc.dampers.model,
                                 design_damper=world.damper_params,
                                 sample_rate=sc.sensors.rate, noise=sc.sensors.noise,
                                 seed=sc.seed, should_stop=lambda: self.stop_requested)
        meta = {**result.meta, "scenario": sc.name, "seed": sc.seed, "controller":
                sc.controller.name, "road": sc.road.profile, "stages": road.stages,
                "time_reached": float(result.time[-1]) if result.time.size else 0.0}
        result = dataclasses.replace(result, meta=meta)
        if record is not None:
            write_whole(record, result, ())
        if result.status == "diverged":
            raise DivergenceError(result.message, result)
        return result


def _channels():
    from monorail_sim.quarter_car.model import CHANNELS

    return CHANNELS
