"""The 15-DOF reduced model of a scenario, in closed loop with its controller.

The thesis designed and first tested its controllers on this model (chapter 4, MATLAB-
Simulink). Here the scenario's controller closes the loop through the same
:class:`~monorail_sim.control.ControlLoop` (sensors, noise, sample time, voltage hold) and
the same MR damper model (:class:`~monorail_sim.dampers.MRDamperSet`, the
``monorail.mr_damper`` plugin's step) as on the full vehicle. Per physics step k:

    readings at t_k (strokes, rates; accelerometers with the force held since t_k-1) ->
    controller sample when due -> damper force f_k from the stroke rate at t_k and the held
    voltage -> x_k+1 = Ad x_k + Bd [-f_k (tension), w_k] (exact ZOH)

Accelerometers (three on the car floor, as on the vehicle): the specific force at each site
from the model's accelerations q'' = A x + B [u, w] (:func:`~monorail_sim.reduced.model.
accelerometer_rows`) and the moving track frame's own specific force (``car_body/accel_y``,
``accel_z``): ``track_z`` = g + z''_site + accel_z, ``track_y`` = y''_site + accel_y, and in
car-body axes y adds the body roll's g phi (z = track_z to first order). The model has no
longitudinal motion: x reads 0 and is not recorded.

The run starts at the static equilibrium of the track under the car at t = 0 (no settling).
A controller that removes the dampers (``uncontrolled``) runs the same loop with no damper
force, so that its run has the same channels.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from monorail_sim.control import ControlError, ControlLoop
from monorail_sim.control.design import vehicle_design
from monorail_sim.dampers import MRDamperSet
from monorail_sim.model import DivergenceError, write_whole
from monorail_sim.reduced.elements import GRAVITY
from monorail_sim.reduced.model import DOF_NAMES, ReducedModel, accelerometer_rows
from monorail_sim.reduced.simulate import ReducedSimulation
from monorail_sim.vehicle import names

# Damper channels, as the full vehicle records them (monorail_sim.full.channels).
_DAMPER_UNITS = {"force": "N", "voltage_command": "V", "voltage": "V", "power": "W"}


class ReducedVehicle:
    """The reduced model of a scenario with the scenario's controller.

    Parameters
    ----------
    scenario : Scenario
        ``model: reduced`` (any scenario with a route).
    world : World
        The run's parameters, dampers and guideway (:class:`monorail_sim.world.World`).
    controller : Controller
        The scenario's controller, not yet reset.
    """

    name = "reduced"

    def __init__(self, scenario, world, controller) -> None:
        self.scenario, self.world, self.controller = scenario, world, controller
        self.stop_requested = False
        params, speed = world.params, float(scenario.speed)
        self.model = ReducedModel.from_params(params, speed=speed,
                                              side_preload=float(scenario.preload))
        self.dt = float(scenario.physics_step)
        design = vehicle_design(params, world.damper_params, scenario.dampers.model, speed,
                                1.0 / float(scenario.sensors.rate), lambda: self.model)
        self.control = ControlLoop(controller, design, self.dt, scenario.sensors.noise,
                                   int(scenario.seed), scenario.controller.name)

    def _simulation(self, duration: float) -> ReducedSimulation:
        sc, world = self.scenario, self.world
        loads = None
        if world.wind:  # the same crosswind as the full model's, in the body's track frame
            t = self.dt * np.arange(int(round(duration / self.dt)) + 1)
            alignment = world.guideway.alignment
            s = np.clip(sc.speed * t, 0.0, alignment.length)
            loads = world.wind.body_load(t, sc.speed, alignment.evaluate(s).cant)
        return ReducedSimulation(self.model, world.guideway, self.dt, duration, wind=loads)

    def run(self, duration: float | None = None, progress=None, record=None):
        """Run from t = 0 for ``duration`` seconds (default: the scenario's).

        Parameters
        ----------
        duration : float, optional
            Run time [s].
        progress : callable, optional
            ``progress(t, t_end)`` about 20 times a simulated second.
        record : callable, optional
            ``record(names, units, bodies)`` returns the sinks the finished run is written
            to (``write_samples``), see :mod:`monorail_sim.model`.

        Returns
        -------
        RunResult
            The body motions (displacements from the static equilibrium, track frame),
            stations, floor accelerometers, per damper ``stroke``, ``velocity``, ``force``
            (pushing the ends apart, as on the full vehicle), ``voltage_command``,
            ``voltage``, ``power``, and ``controller/<state>``.

        Raises
        ------
        DivergenceError
            If the controller fails or the state stops being finite; its ``result`` holds
            the steps before.
        """
        sc = self.scenario
        t_end = float(sc.end_time if duration is None else duration)
        sim = self._simulation(t_end)
        loop, n = self.control, sim.n_steps
        m = self.model
        nq = len(DOF_NAMES)
        acc_x, acc_f, acc_w = accelerometer_rows(m)  # (6, 30), (6, 6), (6, n_w)
        acc_w_k = sim.through(acc_w)  # (6, N + 1): the disturbances' share of the readings
        # the moving frame's own specific force, lateral and vertical (rows of the inputs)
        frame = np.zeros((2, len(m.disturbance_names)))
        for row, axis in enumerate(("accel_y", "accel_z")):
            frame[row, m.disturbance_names.index(f"{names.CAR_BODY}/{axis}")] = 1.0
        frame_y, frame_z = sim.through(frame)
        roll = DOF_NAMES.index(f"{names.CAR_BODY}/roll")
        dampers = MRDamperSet(sc.dampers.model, self.world.damper_params, n=6,
                              names=tuple(names.MR_DAMPERS))
        na = len(names.ACCELEROMETERS)
        log = {k: np.zeros((n + 1, 6)) for k in _DAMPER_UNITS}
        accel_log = np.zeros((n + 1, na, 2))  # track y, track z per accelerometer
        body_y = np.zeros((n + 1, na))
        ctrl = np.zeros((n + 1, loop.values.size))
        accel = np.zeros((na, 3))
        tension, no_force = np.zeros(6), np.zeros(6)
        every = max(1, int(round(0.05 / self.dt)))
        status, message, kept = "complete", "", n + 1
        y = sim.y
        for k in range(n + 1):
            stroke, rate = y[nq:nq + 6], y[nq + 6:nq + 12]
            # the readings at t_k: the accelerations with the force held since t_k-1
            a = acc_x @ sim.x + acc_f @ tension + acc_w_k[:, k]
            ty, tz = a[0::2] + frame_y[k], a[1::2] + GRAVITY + frame_z[k]
            accel[:, 1] = ty + GRAVITY * sim.x[roll]  # car-body axes: the body's roll tilts y
            accel[:, 2] = tz
            accel_log[k, :, 0], accel_log[k, :, 1], body_y[k] = ty, tz, accel[:, 1]
            if loop.due(k):
                try:
                    loop.sample(k * self.dt, accel, stroke, rate)
                except ControlError as exc:
                    status, kept = "diverged", k
                    message = f"diverged at t = {k * self.dt:.4f} s: {exc}"
                    break
            if loop.attached:
                force = dampers.step(stroke, rate, loop.voltage, self.dt)
                log["voltage"][k], log["power"][k] = dampers.voltage_applied, dampers.power
            else:  # the dampers removed: no force, no current
                force = no_force
            log["force"][k], log["voltage_command"][k] = force, loop.voltage
            ctrl[k] = loop.values
            np.negative(force, out=tension)
            if k < n:
                y = sim.step(tension)
                if not np.isfinite(y).all():
                    status, kept = "diverged", k + 1
                    message = (f"diverged at t = {(k + 1) * self.dt:.4f} s: the state is not"
                               " finite")
                    break
            if progress is not None and k % every == 0:
                progress(k * self.dt, t_end)
            if self.stop_requested:
                status, kept = "interrupted", k + 1
                message = f"interrupted at t = {k * self.dt:.4f} s"
                break
        # (values, unit) of the channels the vehicle records and the linear model has not
        series = {f"damper/{d}/{q}": (log[q][:kept, j], unit) for q, unit in _DAMPER_UNITS.items()
                  for j, d in enumerate(names.MR_DAMPERS)}
        for i, acc in enumerate(names.ACCELEROMETERS):
            base = f"{names.CAR_BODY}/{acc}"
            for axis, values in (("y", body_y[:, i]), ("z", accel_log[:, i, 1]),
                                 ("track_y", accel_log[:, i, 0]),
                                 ("track_z", accel_log[:, i, 1])):
                series[f"{base}/{axis}"] = (values[:kept], "m/s^2")
        for i, (s, unit) in enumerate(zip(loop.states, loop.state_units())):
            series[f"controller/{s}"] = (ctrl[:kept, i], unit)
        result = sim.result(self._meta())
        if kept < result.time.size:  # the step that failed (or was not taken) is not kept
            result = result.window(-np.inf, (kept - 0.5) * self.dt)
        return self._finish(result, series, dampers, status, message, record)

    def _finish(self, result, series, dampers, status, message, record):
        """The run's RunResult, with the vehicle's damper and accelerometer channels."""
        channels, units = dict(result.channels), dict(result.units)
        for d in names.MR_DAMPERS:  # the vehicle's name of the stroke rate
            channels[f"damper/{d}/velocity"] = channels.pop(f"damper/{d}/stroke_rate")
            units[f"damper/{d}/velocity"] = units.pop(f"damper/{d}/stroke_rate")
        for key, (values, unit) in series.items():
            channels[key], units[key] = values, unit
        meta = dict(result.meta)
        meta["voltage_clipped_samples"] = [int(c) for c in dampers.clipped_count]
        meta["time_reached"] = float(result.time[-1]) if result.time.size else 0.0
        if status == "complete":  # the linear model's own check: every output finite
            status, message = result.status, result.message
        out = dataclasses.replace(result, channels=channels, units=units, meta=meta,
                                  status=status, message=message)
        if record is not None:
            write_whole(record, out, ())
        if out.status == "diverged":
            raise DivergenceError(out.message, out)
        return out

    def _meta(self) -> dict:
        sc = self.scenario
        return {"scenario": sc.name, "seed": sc.seed, "controller": sc.controller.name,
                "dampers": sc.dampers.model if self.control.attached else "removed",
                "sample_time": self.control.design.sample_time,
                "sensor_noise": sc.sensors.noise}


def run(scenario, params=None, duration: float | None = None):
    """Run a scenario on the reduced model with its controller.

    Parameters
    ----------
    scenario : Scenario or str or pathlib.Path
        A loaded scenario or its YAML file.
    params : VehicleParams, optional
        Vehicle parameters; the scenario's ``vehicle`` file by default.
    duration : float, optional
        Run time [s]; ``scenario.end_time`` by default.

    Returns
    -------
    RunResult
        As :meth:`ReducedVehicle.run`; a diverged run's result has ``status`` diverged.
    """
    from monorail_sim import registry
    from monorail_sim import scenario as scenario_mod
    from monorail_sim.world import World

    if isinstance(scenario, (str, Path)):
        scenario = scenario_mod.load(scenario)
    scenario.require_route("the reduced model")
    vehicle = ReducedVehicle(scenario, World.build(scenario, params),
                             registry.controller(scenario.controller))
    try:
        return vehicle.run(duration)
    except DivergenceError as exc:
        return exc.result
