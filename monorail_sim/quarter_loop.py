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

from controllers.base import Controller, Design
from monorail_sim.dampers import MRDamperSet
from monorail_sim.dampers import load_params as load_damper_params
from monorail_sim.reduced.quarter_car import (QuarterCar, QuarterCarSimulation, RoadProfile,
                                              load_quarter_car)
from monorail_sim.result import RunResult
from monorail_sim.sensors import Sensors

DAMPER = "quarter_car"


def run_quarter_car(controller: Controller, road, *, design_params=None, plant_params=None,
                    damper_model: str = "lugre", design_damper=None, plant_damper=None,
                    sample_rate: float | None = None, noise: str = "none", seed: int = 0,
                    attached: bool | None = None) -> RunResult:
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
    every = int(round(1.0 / (sample_rate * dt)))
    if every < 1 or abs(every * dt * sample_rate - 1.0) > 1e-9:
        raise ValueError(f"sample_rate: its period must be a whole multiple of the road's "
                         f"step {dt} s, got {sample_rate} Hz")
    dampers = MRDamperSet(damper_model, plant_damper, n=1, names=(DAMPER,))
    sensors = Sensors(1, 1, every * dt, noise, seed)
    design = Design(sample_time=every * dt, damper_names=(DAMPER,),
                    v_max=float(design_damper.v_max),
                    extra={"quarter_car": design_params, "damper_params": design_damper,
                           "damper_model": damper_model, "accelerometers": ("sprung",)})
    controller.reset(design)
    states = tuple(controller.internal_state())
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
        if k % every == 0:
            accel = np.array([[0.0, 0.0, y[accel_index]]])
            meas = sensors.sample(k * dt, accel, stroke, rate)
            voltage = np.asarray(controller.step(meas), dtype=float).reshape(-1)
            state = controller.internal_state()
            problem = None
            if voltage.shape != (1,) or not np.isfinite(voltage).all():
                problem = f"controller returned {voltage!r}, expected one finite voltage"
            elif tuple(state) != states:
                problem = f"controller changed its logged states to {tuple(state)}"
            if problem is not None:  # a diverged run keeps the samples before this one
                status, kept = "diverged", k
                message = f"diverged at t = {k * dt:.4f} s: {problem}"
                break
            values = np.array([float(v) for v in state.values()])
        ctrl[k] = values if states else ctrl[k]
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
    from monorail_sim.reduced.quarter_car import iso8608_road, thesis_road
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


def run_quarter_car_scenario(scenario, duration: float | None = None):
    """Run a ``model: quarter_car`` scenario.

    The scenario's parameter file (``vehicle``) is the plant and the controller's design
    alike; its damper (``dampers``) runs at ``dampers.force_scale``, 1 by default (the lab
    damper of Table 2.1, as on the rig); the controller samples at ``sensors.rate`` with
    ``sensors.noise``; the road is :func:`scenario_road`.

    Parameters
    ----------
    scenario : Scenario
        A validated quarter-car scenario.
    duration : float, optional
        Run time [s]; default the scenario's.

    Returns
    -------
    (RunResult, dict)
        The run and the controller's own report (``Controller.summary()``).
    """
    from monorail_sim import registry
    from monorail_sim.reduced.quarter_car import load_quarter_car

    params = load_quarter_car(scenario.vehicle)
    damper = load_damper_params(scenario.dampers.params)
    damper = damper.with_scale(1.0 if scenario.dampers.force_scale is None
                               else scenario.dampers.force_scale)
    controller = registry.controller(scenario.controller)
    road = scenario_road(scenario, params, duration)
    result = run_quarter_car(controller, road, design_params=params,
                             damper_model=scenario.dampers.model, design_damper=damper,
                             sample_rate=scenario.sensors.rate, noise=scenario.sensors.noise,
                             seed=scenario.seed)
    meta = {**result.meta, "scenario": scenario.name, "seed": scenario.seed,
            "road": scenario.road.profile, "stages": road.stages}
    return dataclasses.replace(result, meta=meta), controller.summary()


def _channels():
    from monorail_sim.reduced.quarter_car import CHANNELS

    return CHANNELS
