"""The co-simulation loop of the full 38-DOF vehicle.

The physics is MuJoCo's: the secondary suspension, the tire contact, the crosswind and the
drive run inside it as engine plugins (``monorail.bushing``, ``monorail.guideway_contact``,
``monorail.crosswind``, ``monorail.drive``: passive forces of ``mj_step1``), the MR dampers
as actuator plugins (``monorail.mr_damper``). This loop owns the order of a step and closes
the control loop (:class:`~monorail_sim.control.ControlLoop`) at its samples:

    mj_step1 (positions, velocities; suspension, tires, wind, drive; the dampers' LVDTs) ->
    controller sample (writes d.ctrl, the damper voltages) -> mj_step2 (the
    ``monorail.mr_damper`` actuators, accelerations, integration) -> record

The vehicle starts on a straight run-in before the route's station 0 in its static
equilibrium, at speed, and settles for ``scenario.settle`` seconds before t = 0; the
settling is not recorded. Stations in the results are the route's own (run-in negative).
"""

from __future__ import annotations

import tempfile
import time as _time
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import mujoco
import mujoco.rollout as rollout
import numpy as np

from monorail_sim import contact, drive, engine, registry
from monorail_sim.dampers import actuator as damper_actuator
from monorail_sim.control import ControlError, ControlLoop
from monorail_sim.control.design import vehicle_design
from monorail_sim.full.channels import Channels, body_motion, track_motion_config
from monorail_sim.model import DivergenceError
from monorail_sim.result import ChannelBuffer, Poses, RunResult
from monorail_sim.suspension import SuspensionElements
from monorail_sim.tireset import GROUPS, TireSet
from monorail_sim.track import guideway_file
from monorail_sim.track import kernels as track_kernels
from monorail_sim.track.alignment import Alignment
from monorail_sim.vehicle import names
from monorail_sim.vehicle.mjcf import (CONTACT_INSTANCE, DRIVE_INSTANCE, TRACK_INSTANCE,
                                       WIND_INSTANCE, build_model)
from monorail_sim.world import World

# Run-in ahead of the settling start: the rear guide tires stand Lx2 + Lx4 = 6.05 m behind
# the car body's COG; 12 m keeps every tire on the beam with margin.
RUN_IN_MARGIN = 12.0
# Run-out after the route's end, plus one second of travel: the front guide tires lead the
# car body's COG by Lx1 + Lx4 = 6.05 m.
RUN_OUT = 15.0
# Spacing of the roughness table [m]: 0.01 m resolves the shortest wavelength of the
# default band (0.1 m at 10 cycles/m) with a Hermite error below 1e-7 m (roughness tests).
ROUGHNESS_DS = 0.01
# A bogie this far from the beam's centreline has left the beam (guide tires 30 mm preload,
# tire radius 0.365 m): stop the run as diverged.
MAX_BOGIE_OFFSET = 0.25
# While settling (nothing recorded) the bodies' motion is checked this often [s].
MOTION_CHECK = 0.05
# Steps of one mujoco.rollout block while an open-loop controller's run settles.
SETTLE_BLOCK = 500
BODIES = (names.CAR_BODY,) + names.BOGIES


def _run_out(last, speed: float):
    """The track after the route's end: its last segment continued (a circle goes on as
    the same circle, anything else ends level and straight), so the front tires that lead
    the car body see no step in curvature or cant the route does not have."""
    length = RUN_OUT + speed
    if last.type == "circular":
        return SimpleNamespace(type="circular", length=length, radius=last.radius,
                               cant=last.cant, hand=last.hand)
    return SimpleNamespace(type="straight", length=length)


@dataclass(frozen=True)
class Switches:
    """Parts of the physics that a check can switch off (all on in a normal run).

    Parameters
    ----------
    slip_forces : bool
        Tangential tire forces (lateral, longitudinal, aligning); off leaves the normal
        forces only (a frictionless beam).
    drive : bool
        The speed controller's traction torque.
    """

    slip_forces: bool = True
    drive: bool = True


class CoSimulation:
    """The full vehicle on a scenario's guideway.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario (``monorail_sim.scenario.load``).
    params : VehicleParams, optional
        Vehicle parameters; default: the scenario's vehicle file.
    switches : Switches, optional
        Physics switches for checks.
    world : World, optional
        The run's parameters, dampers, guideway and wind (``monorail_sim.world``); built
        from the scenario (and ``params``) when omitted.
    controller : Controller, optional
        The scenario's controller, not yet reset; default: the one the scenario names.
    """

    name = "full"

    def __init__(self, scenario, params=None, switches: Switches = Switches(), world=None,
                 controller=None):
        scenario.require_route("the full model")
        self.scenario = scenario
        self.world = world if world is not None else World.build(scenario, params)
        self.params = self.world.params
        self.switches = switches
        self.controller = (controller if controller is not None
                           else registry.controller(scenario.controller))
        self.dt = float(scenario.physics_step)
        v = float(scenario.speed)
        self.run_in = v * float(scenario.settle) + RUN_IN_MARGIN
        segments = ([SimpleNamespace(type="straight", length=self.run_in)]
                    + list(scenario.track.segments) + [_run_out(scenario.track.segments[-1], v)])
        self.alignment = Alignment.from_segments(segments)
        self.route_length = float(scenario.route_length)
        self._tab = track_kernels.pack(self.alignment.table)
        self._rough = self._roughness_table()
        # the guideway file the contact plugin reads lives as long as this simulation
        self._files = tempfile.TemporaryDirectory(prefix="monorail-guideway-")
        self.guideway_file = guideway_file.write(
            Path(self._files.name) / f"{scenario.name}.guideway", self._tab, track_kernels.GX,
            track_kernels.GW, *self._rough)
        self.tires = TireSet.build(build_model(self.params), self.params, scenario.tires,
                                   float(scenario.preload))
        self.wind = self.world.wind
        # MuJoCo's clock starts with the settling: run time 0 is after its last step
        run_start = _settle_steps(float(scenario.settle), self.dt) * self.dt
        self.model = build_model(self.params, **self.plugin_configs(self.guideway_file,
                                                                     run_start),
                                 dampers=self._damper_setup())
        self.model.opt.timestep = self.dt
        self.data = mujoco.MjData(self.model)
        self.suspension = SuspensionElements.build(self.model, self.params)
        self.stop_requested = False
        self._setup_control()
        self._allocate()
        self._settle_error = None
        try:
            self._place()
        except _Diverged as exc:  # the run's result: run() ends with it at t = 0
            t = getattr(self, "time", -float(scenario.settle))
            self._settle_error = _Diverged(f"while settling, at t = {t:.4f} s: {exc}")
            self.time = 0.0

    def plugin_configs(self, guideway, run_start: float) -> dict[str, dict | None]:
        """The configurations of the contact, crosswind and drive plugins of this run.

        Parameters
        ----------
        guideway : path-like
            The guideway file they read.
        run_start : float
            MuJoCo's time at run time 0 [s] (the gust's clock).

        Returns
        -------
        dict
            ``contact``, ``wind`` (None in calm air), ``drive``, ``track`` (the bodies'
            motion relative to the track, a sensor): the keyword arguments of
            ``vehicle.mjcf.build_model`` and ``build_scene_mjcf``.
        """
        sw, running = self.switches, self.tires.slices["running"]
        return {
            "contact": self.tires.plugin_config(guideway, tangential=sw.slip_forces),
            "wind": self.wind.plugin_config(guideway, run_start) if self.wind else None,
            "drive": drive.plugin_config(self.params,
                                         [f"{w}/spin" for w in self.tires.names[running]],
                                         float(self.scenario.speed), guideway,
                                         traction=sw.drive),
            "track": track_motion_config(guideway),
        }

    # -- set-up -------------------------------------------------------------------------
    def _damper_setup(self) -> damper_actuator.Setup:
        """The controller plugin and the MR dampers the model is built with (removed when
        the controller does not attach them)."""
        sc = self.scenario
        self.dampers_attached = bool(type(self.controller).attached)
        self.damper_params = self.world.damper_params
        self.damper_setup = damper_actuator.Setup(sc.dampers.model, self.damper_params,
                                                  removed=not self.dampers_attached)
        return self.damper_setup

    def _setup_control(self) -> None:
        """The six MR dampers' actuators (monorail.mr_damper) and the control loop."""
        sc = self.scenario
        self.dampers = damper_actuator.DamperActuators.find(self.model, names.MR_DAMPERS)
        params, speed = self.params, float(sc.speed)

        def reduced_model():
            from monorail_sim.reduced import ReducedModel

            return ReducedModel.from_params(params, speed=speed)

        design = vehicle_design(params, self.damper_params, sc.dampers.model, speed,
                                1.0 / float(sc.sensors.rate), reduced_model)
        self.control = ControlLoop(self.controller, design, self.dt, sc.sensors.noise,
                                   int(sc.seed), sc.controller.name)
        n = len(names.MR_DAMPERS)
        self._stroke, self._stroke_rate = np.zeros(n), np.zeros(n)
        self._steps = 0

    def _sample(self) -> None:
        """One controller sample: sensors -> controller -> voltages held until the next."""
        sensors = self._sensordata
        length, rate = self._lvdt_index  # the LVDTs: the damper actuators' sensors
        np.subtract(sensors[length], self.dampers.installed_length, out=self._stroke)
        self._stroke_rate[:] = sensors[rate]
        accel = sensors[self._accel_window].reshape(-1, 3)
        try:
            v = self.control.sample(self.time, accel, self._stroke, self._stroke_rate)
        except ControlError as exc:
            raise _Diverged(str(exc)) from None
        # held until the next sample; the plugin clips to [0, v_max] and counts
        self._ctrl[self._ctrl_window] = v

    def _roughness_table(self):
        total = self.alignment.length
        rough = self.world.guideway.roughness  # the scenario's, built once for the run
        if rough is None:
            return np.zeros((6, 2)), np.zeros((6, 2)), 0.0, total
        table = rough.tabulate(total, ROUGHNESS_DS, start=-self.run_in)
        # the kernel works in run-in stations (route station + run_in)
        return table.z, table.dzds, table.s0 + self.run_in, table.ds

    def _allocate(self) -> None:
        """Views of the plugins' outputs and states in MjData (fixed buffers: the views
        follow every step without a copy)."""
        m, d, n = self.model, self.data, self.tires.n
        sensor = m.sensor(CONTACT_INSTANCE)
        adr = int(m.sensor_adr[sensor.id])
        if int(sensor.dim[0]) != contact.sensor_size(n):
            raise RuntimeError(f"the contact plugin's sensor has {int(sensor.dim[0])} values,"
                               f" monorail_sim.contact.SENSOR_BLOCKS expects "
                               f"{contact.sensor_size(n)}: library and package disagree")
        nb = len(contact.SENSOR_BLOCKS)
        block = d.sensordata[adr:adr + nb * n].reshape(nb, n)
        at = {q: block[contact.sensor_block(q)] for q in contact.SENSOR_BLOCKS}
        self._contact_status = adr + nb * n
        self._force = {k: at[q] for k, q in (("Fn", "normal_force"), ("Fx", "longitudinal_force"),
                                             ("Fy", "lateral_force"),
                                             ("Mz", "aligning_moment"))}
        self._kin = {"delta": at["deflection"], "delta_rate": at["deflection_rate"],
                     "v_lat": at["v_lat"], "v_long": at["v_long"], "v_roll": at["v_roll"]}
        self._station = at["station"]  # alignment (run-in) stations
        self._frame = block[contact.FRAME_BLOCK:contact.FRAME_BLOCK + 12].T
        self._contact = at["contact"]
        sadr = int(m.plugin_stateadr[m.sensor_plugin[sensor.id]])
        state = d.plugin_state[sadr:sadr + 4 * n].reshape(n, 4)
        self._newton_start = state[:, 2]
        self._slip = {"u_lat": state[:, 0], "u_long": state[:, 1], "alpha": at["slip_angle"],
                      "kappa": at["slip_ratio"]}
        sp = self.suspension
        first = int(sp.sensor_adr[0])
        if not np.array_equal(sp.sensor_adr, first + 9 * np.arange(len(sp.names))):
            raise RuntimeError("the bushing sensors are expected one after the other")
        susp = d.sensordata[first:first + 9 * len(sp.names)].reshape(-1, 9)
        self._susp = {"deflection": susp[:, 0:3], "rate": susp[:, 3:6], "force": susp[:, 6:9]}
        self._delta_columns = adr + contact.sensor_block("deflection") * n + np.arange(n)
        self._station_columns = adr + contact.sensor_block("station") * n + np.arange(n)
        self._state_slices = _state_slices(m)
        self._rollout_state = np.empty((1, 0, 0))  # the rollouts' state rows
        # the kinematics of the states a rollout passed through, for the pose rows (an
        # MjData of this model costs 2-7 ms: made once, in the set-up)
        self._pose_data = mujoco.MjData(m)
        joints = [self.model.joint(f"{w}/spin").id for w in self.tires.names]
        self._spin_dof = np.array([self.model.jnt_dofadr[j] for j in joints], dtype=np.int64)
        # the drive's sensor (speed, traction force) and state (integral, Newton start)
        self._drive_out = self._sensor(DRIVE_INSTANCE, len(drive.SENSOR))
        self.drive_state = self._plugin_state(DRIVE_INSTANCE, len(drive.STATE))
        # the track-motion sensor's Newton starts (station, node per body)
        self._track_state = self._plugin_state(TRACK_INSTANCE, 2 * len(BODIES)).reshape(-1, 2)
        # the crosswind's sensor: force, moment, V_rel, |beta|, ground speed, first uncovered
        self._wind_out = self._sensor(WIND_INSTANCE, 10) if self.wind else None
        self._wind_state = self._plugin_state(WIND_INSTANCE, 3) if self.wind else None
        self._accel_adr = np.array(
            [self.model.sensor_adr[self.model.sensor(f"{names.CAR_BODY}/{a}").id]
             for a in names.ACCELEROMETERS], dtype=np.int64)
        self._accel_index = (self._accel_adr[:, None] + np.arange(3)).ravel()
        # a live view of MuJoCo's bad-acceleration warning (its counter)
        self._bad_qacc = self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC]
        self._bind()

    def _sensor(self, name: str, size: int) -> np.ndarray:
        """View of a sensor's values in ``d.sensordata``."""
        sensor = self.model.sensor(name)
        if int(sensor.dim[0]) != size:
            raise RuntimeError(f"sensor {name}: {int(sensor.dim[0])} values, expected {size}")
        adr = int(sensor.adr[0])
        return self.data.sensordata[adr:adr + size]

    def _plugin_state(self, instance: str, size: int) -> np.ndarray:
        """View of a plugin instance's state in ``d.plugin_state`` (by its sensor)."""
        m = self.model
        plugin = int(m.sensor_plugin[m.sensor(instance).id])
        if int(m.plugin_statenum[plugin]) != size:
            raise RuntimeError(f"plugin {instance}: {int(m.plugin_statenum[plugin])} states, "
                               f"expected {size}")
        adr = int(m.plugin_stateadr[plugin])
        return self.data.plugin_state[adr:adr + size]

    def _bind(self) -> None:
        """Indices into MjData's fixed buffers, found once by name."""
        dm, d = self.dampers, self.data
        # MjData's buffers are fixed: views made once (making one costs about 0.1 us), and
        # index runs as slices (a slice is a view, an index array a gather)
        self._sensordata, self._plugin_state_all, self._ctrl = d.sensordata, d.plugin_state, d.ctrl
        self._lvdt_index = (_window(dm.sensors[:, 0]), _window(dm.sensors[:, 1]))
        self._accel_window = _window(self._accel_index)
        self._ctrl_window = _window(dm.ctrl)
        self.record = Channels(self.model, self.tires.names, self.suspension.names, dm,
                               self.control.states, dict(zip(self.control.states,
                                                             self.control.state_units())),
                               self.run_in)

    def _static_sag(self) -> dict[str, float]:
        """Running-tire static deflection of each bogie on a level track [m]."""
        p, g = self.params, self.params.geometry
        grav = -self.model.opt.gravity[2]
        share = {"bogie_front": g.Lx2 / (g.Lx1 + g.Lx2), "bogie_rear": g.Lx1 / (g.Lx1 + g.Lx2)}
        k2 = p.tires.running.K2
        return {b: (p.body.mass * share[b] + p.bogie.mass) * grav / (4 * k2) for b in names.BOGIES}

    @engine.step_timer_off()
    def _place(self) -> None:
        """Static equilibrium at speed at the start of the run-in, then settle."""
        m, d = self.model, self.data
        mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
        sag = self._static_sag()
        v = float(self.scenario.speed)
        for body in BODIES:
            adr = m.jnt_qposadr[m.joint(f"{body}/free").id]
            dof = m.jnt_dofadr[m.joint(f"{body}/free").id]
            d.qpos[adr] += RUN_IN_MARGIN
            # the car body rides on preloaded air springs: it sinks with the bogies
            d.qpos[adr + 2] -= np.mean(list(sag.values())) if body == names.CAR_BODY else sag[body]
            d.qvel[dof:dof + 3] = (v, 0.0, 0.0)
        self._newton_start[:] = RUN_IN_MARGIN
        self._track_state[:, 0] = RUN_IN_MARGIN
        self.drive_state[1] = RUN_IN_MARGIN
        if self.wind:
            self._wind_state[0] = RUN_IN_MARGIN
        mujoco.mj_forward(m, d)
        self._check_contact()
        # wheels roll without slip: omega a x r = -v_centre along the rolling direction
        for i in range(self.tires.n):
            b = self.tires.body[i]
            axis = d.xmat[b].reshape(3, 3) @ self.tires.axis_local[i]
            r = self._frame[i, contact.P] - d.xipos[b]
            ar = np.cross(axis, r)
            x = self._frame[i, contact.X]
            d.qvel[self._spin_dof[i]] = -v * (x @ x) / (ar @ x)
        # the sensors' first reading sees the vehicle carried by its tires and springs
        mujoco.mj_forward(m, d)
        self.time = -float(self.scenario.settle)
        check = max(1, int(round(MOTION_CHECK / self.dt)))
        if self.control.sampled:
            while self.time < -0.5 * self.dt:
                self.step()
                if self._steps % check == 0:  # the track-motion sensor, as the blocks below
                    self._check_motion(self.record.motion(self._sensordata[None, :]))
        else:  # one sample sets the voltages; then MuJoCo settles in blocks
            remaining = _settle_steps(float(self.scenario.settle), self.dt)
            if remaining:
                self.step()
                remaining -= 1
            raw = [np.empty((SETTLE_BLOCK, n)) for n in (m.nsensordata, m.npluginstate)]
            while remaining > 0:
                k = min(SETTLE_BLOCK, remaining)
                kept, failure = self._rollout(k, *raw, k + 1, 0, None)
                if failure is not None:
                    raise _Diverged(failure)
                self._check_motion(self.record.motion(raw[0][check - 1:kept:check]))
                remaining -= k
        self._warn_wind()

    # -- one physics step ---------------------------------------------------------------
    def _check_contact(self) -> None:
        """Stop if the contact plugin found a tire off the guideway in this step, or one
        compressed beyond its radius (its status)."""
        row = self._sensordata
        if row[self._contact_status] >= 0:
            raise _Diverged(self._contact_failure(row))

    def _contact_failure(self, row: np.ndarray) -> str | None:
        """Why a step's sensordata row fails the contact checks (the contact plugin's
        status: a tire off the guideway, or one compressed beyond its radius), or None."""
        status, n = row[self._contact_status], self.tires.n
        if status < 0:
            return None
        i = int(status)
        if i < n:
            return (f"tire {self.tires.names[i]} left the guideway "
                    f"(station {row[self._station_columns[i]] - self.run_in:.3f} m)")
        i -= n  # flat to its hub: not a tire
        return (f"tire {self.tires.names[i]} is compressed by "
                f"{row[self._delta_columns[i]]:.4g} m, more than its radius "
                f"{self.tires.max_deflection[i]:g} m")

    def _warn_wind(self) -> None:
        """The wind's coverage warning, once per run, from the crosswind plugin's report."""
        if self.wind:
            self.wind.warn_uncovered(float(self._wind_out[9]), stacklevel=3)

    @property
    def speed(self) -> float:
        """The car body's speed along the track at the last step [m/s] (drive sensor)."""
        return float(self._drive_out[0])

    def step(self) -> None:
        """Advance the vehicle by one physics step (a controller sample when one is due).

        The physics is MuJoCo's, plugins included; at a sample the loop splits the step
        (mj_step1, the controller reads the sensors of the step's start and writes the
        damper voltages, mj_step2), otherwise it is one mj_step.
        """
        m, d = self.model, self.data
        if self.control.due(self._steps):
            mujoco.mj_step1(m, d)
            self._check_contact()
            self._sample()
            mujoco.mj_step2(m, d)
        else:
            mujoco.mj_step(m, d)
            self._check_contact()
        self._steps += 1
        self.time += self.dt
        if self._bad_qacc.number > 0:
            raise _Diverged("MuJoCo reported a bad acceleration")

    def motion(self):
        """Car body and bogies relative to the track now, with the track axes (numpy)."""
        return body_motion(self.alignment, self.data.qpos[None, :], self.record.qpos_adr)

    def _check_motion(self, mo, raise_now: bool = True) -> int:
        """Index of the first row whose bodies left the guideway or whose bogie is
        ``MAX_BOGIE_OFFSET`` off the centreline (NaN fails too); -1 if none. With
        ``raise_now`` (the current state) it raises instead."""
        off = mo.lateral[:, 1:]
        bad = ~mo.ok | ~(np.abs(off) < MAX_BOGIE_OFFSET).all(axis=1)
        if not bad.any():
            return -1
        j = int(np.argmax(bad))
        if raise_now:
            raise _Diverged(self._motion_reason(mo, j))
        return j

    @staticmethod
    def _motion_reason(mo, j: int) -> str:
        if not mo.ok[j]:
            return "a body left the guideway"
        k = 1 + int(np.argmax(~(np.abs(mo.lateral[j, 1:]) < MAX_BOGIE_OFFSET)))
        return f"{BODIES[k]} is {mo.lateral[j, 1:]} m off the centreline"

    def tire_forces_world(self) -> np.ndarray:
        """Force of every tire on its wheel at this step, world frame [N], shape (20, 3)."""
        f, fr = self._force, self._frame
        return (f["Fn"][:, None] * fr[:, contact.N] + f["Fx"][:, None] * fr[:, contact.X]
                + f["Fy"][:, None] * fr[:, contact.Y])

    def track_axes(self) -> np.ndarray:
        """Canted track axes (columns x, y, z) at the car body's station, world frame."""
        return self.motion().axes[0, 0]

    # -- recording ----------------------------------------------------------------------
    def channels(self) -> tuple[list[str], list[str]]:
        """Names and units of the recorded channels, in column order (``channels.py``)."""
        return list(self.record.names), list(self.record.units)

    def pose_names(self) -> tuple[str, ...]:
        """Bodies whose world poses are recorded: car body, bogies, then every wheel."""
        return BODIES + tuple(self.tires.names)

    @engine.step_timer_off()
    def run(self, duration: float | None = None, progress=None, record=None, sinks=(),
            flush_every: float = 0.5) -> RunResult:
        """Run from t = 0 for ``duration`` seconds (default: the scenario's) and record.

        Parameters
        ----------
        duration : float, optional
            Recorded time [s]; default ``scenario.end_time`` (the route's end at speed).
        progress : callable, optional
            Called as ``progress(t, t_end)`` about 20 times a simulated second (with an
            open-loop controller once per flush block, ``flush_every``).
        record : callable, optional
            ``record(channel_names, units, body_names)`` returns recorders to add to
            ``sinks`` (the protocol of :mod:`monorail_sim.model`).
        sinks : sequence of recorders
            Each gets ``write_samples(time, rows)`` and ``write_poses(time, pos, quat)``
            with the new samples every ``flush_every`` simulated seconds and at the end, so
            a run that is interrupted or killed keeps what it wrote.
        flush_every : float
            Simulated time between flushes to the sinks [s].

        Setting ``stop_requested`` (a signal handler does) ends the run after the current
        step with status ``interrupted``.

        Raises
        ------
        DivergenceError
            If the vehicle leaves the physical range; its ``result`` holds the samples so far.
        """
        t_end = float(self.scenario.end_time if duration is None else duration)
        n_steps = int(round(t_end / self.dt))
        names_, units = self.channels()
        if record is not None:
            sinks = [*sinks, *record(names_, units, list(self.pose_names()))]
        buf = ChannelBuffer(names_, units, n_steps)
        pose_every = max(1, int(round(1.0 / (float(self.scenario.outputs.pose_rate) * self.dt))))
        n_poses = n_steps // pose_every + 1
        bodies = np.array([self.model.body(b).id for b in self.pose_names()], dtype=np.int64)
        pose_t = np.zeros(n_poses)
        pose_p = np.zeros((n_poses, bodies.size, 3))
        pose_q = np.zeros((n_poses, bodies.size, 4))
        shift = np.array([self.run_in, 0.0, 0.0])
        every = max(1, int(round(0.05 / self.dt)))
        flush = max(1, int(round(flush_every / self.dt)))
        m, d = self.model, self.data
        # the raw rows of one block (channels.py gathers the recorded rows from them)
        raw_s = np.empty((flush, m.nsensordata))
        raw_p = np.empty((flush, m.npluginstate))
        raw_c = np.empty((flush, self.control.voltage.size))
        raw_k = np.empty((flush, self.control.values.size))
        wall = _time.perf_counter()
        self.time = 0.0 if abs(self.time) < 0.5 * self.dt else self.time
        n_pose = 0
        sent = [0, 0]
        status, message = "complete", ""

        def take_pose():
            nonlocal n_pose
            pose_t[n_pose] = self.time
            pose_p[n_pose] = d.xpos[bodies] - shift
            pose_q[n_pose] = d.xquat[bodies]
            n_pose += 1

        def record(k: int) -> None:
            """The block's k rows into the buffer; a body off the track ends the run."""
            if k == 0:
                return
            t0 = buf.count
            mo = self.record.motion(raw_s[:k])
            bad = self._check_motion(mo, raise_now=False)
            keep = k if bad < 0 else bad
            self.record.fill(buf.data[t0:t0 + keep], raw_s[:keep], raw_p[:keep], raw_c[:keep],
                             raw_k[:keep])
            buf.time[t0:t0 + keep] = (t0 + np.arange(keep)) * self.dt  # row r: step r's start
            buf.count += keep
            if bad >= 0:
                # the run ended at the step after row `bad`: report it there
                self.time -= self.dt * (k - bad - 1)
                self._last_motion = (mo, bad)
                stop = _Diverged(self._motion_reason(mo, bad))
                stop.recorded = True  # this block's rows are in the buffer already
                raise stop

        scratch = self._pose_data

        def take_pose_of(qpos, time):
            """A pose row of a state the rollout passed through."""
            nonlocal n_pose
            scratch.qpos[:] = qpos
            mujoco.mj_kinematics(m, scratch)
            pose_t[n_pose] = time
            pose_p[n_pose] = scratch.xpos[bodies] - shift
            pose_q[n_pose] = scratch.xquat[bodies]
            n_pose += 1

        def send():
            for sink in sinks:
                if buf.count > sent[0]:
                    sink.write_samples(buf.time[sent[0]:buf.count], buf.data[sent[0]:buf.count])
                if n_pose > sent[1]:
                    sink.write_poses(pose_t[sent[1]:n_pose], pose_p[sent[1]:n_pose],
                                     pose_q[sent[1]:n_pose])
            sent[0], sent[1] = buf.count, n_pose

        mujoco.mj_kinematics(m, d)
        take_pose()
        k = 0
        open_loop = not self.control.sampled
        try:
            if self._settle_error is not None:
                raise self._settle_error
            i = 0
            while i < n_steps:
                if open_loop:  # steps in MuJoCo, a flush block at a time (a call costs
                    # 0.3 ms beyond its steps: one per 50 steps was 6 us a step)
                    c = min(flush - k, n_steps - i)
                    kept, failure = self._rollout(c, raw_s[k:], raw_p[k:],
                                                  pose_every, i, take_pose_of)
                    raw_c[k:k + kept] = self.control.voltage
                    raw_k[k:k + kept] = self.control.values
                    k += kept
                    i += kept
                    if failure is not None:
                        raise _Diverged(failure)
                else:
                    self.step()
                    raw_s[k] = self._sensordata
                    raw_p[k] = self._plugin_state_all
                    raw_c[k] = self.control.voltage
                    raw_k[k] = self.control.values
                    k += 1
                    i += 1
                    if i % pose_every == 0:
                        mujoco.mj_kinematics(m, d)
                        take_pose()
                if k == flush or i == n_steps:
                    record(k)
                    k = 0
                    send()
                if progress is not None and (open_loop or i % every == 0):
                    progress(self.time, t_end)
                if self.stop_requested:
                    status = "interrupted"
                    message = f"interrupted at t = {self.time:.4f} s"
                    break
            record(k)
            k = 0
        except _Diverged as exc:
            if not getattr(exc, "recorded", False):
                try:
                    record(k)  # what the block computed before the step that failed
                except _Diverged as earlier:  # a body had left the track before it
                    exc = earlier
            status = "diverged"
            message = f"diverged at t = {self.time:.4f} s: {exc}; state: {self._state_text()}"
        send()
        self._warn_wind()
        wall = _time.perf_counter() - wall
        poses = Poses(pose_t[:n_pose].copy(), self.pose_names(), pose_p[:n_pose].copy(),
                      pose_q[:n_pose].copy())
        result = buf.to_result(self._meta(wall), status, message, poses, copy=False)
        if status == "diverged":
            raise DivergenceError(message, result)
        return result

    def _rollout(self, k: int, raw_s, raw_p, pose_every: int, done: int,
                 take_pose) -> tuple[int, str | None]:
        """k steps with the held damper voltages in one ``mujoco.rollout``.

        Fills the raw rows (each step's sensordata, the plugin state after it) and the pose
        rows, and checks every step as :meth:`step` does.

        Returns
        -------
        (int, str or None)
            The rows kept (all k, or those before the first step that failed) and the
            failure's reason.
        """
        m, d = self.model, self.data
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        start = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, start, spec)
        if self._rollout_state.shape[1] < k:  # grown once to a block, then reused
            self._rollout_state = np.empty((1, k, start.size))
        sens = raw_s[:k]  # the rollout writes the sensor rows straight into the raw rows
        if not sens.flags.c_contiguous:
            raise RuntimeError("the raw sensor rows must be C-contiguous")
        state, _ = rollout.rollout(m, d, start, d.ctrl[None, None, :].copy(), nstep=k,
                                   state=self._rollout_state[:, :k],
                                   sensordata=sens.reshape(1, k, -1))
        state = state[0]
        q, p = self._state_slices
        raw_p[:k] = state[:, p]
        status = sens[:, self._contact_status]
        bad = (status >= 0) | ~np.isfinite(state).all(axis=1)
        kept = int(np.argmax(bad)) if bad.any() else k
        end = state[kept - 1] if kept else start
        mujoco.mj_setState(m, d, end, spec)
        mujoco.mj_forward(m, d)
        for j in range(kept):
            if (done + j + 1) % pose_every == 0:
                take_pose(state[j, q], self.time + (j + 1) * self.dt)
        self._steps += kept
        self.time += kept * self.dt
        if kept == k:
            return k, None
        self.time += self.dt  # the failed step, as the step-by-step loop reports it
        reason = self._contact_failure(sens[kept])
        return kept, reason or "MuJoCo reported a bad acceleration (the state is not finite)"

    def _state_text(self) -> str:
        mo, j = getattr(self, "_last_motion", (None, 0))
        if mo is None:
            mo, j = self.motion(), 0
        return "; ".join(
            f"{b}: s={mo.station[j, i] - self.run_in:.3f} m y={mo.lateral[j, i]:.4f} m "
            f"z={mo.vertical[j, i]:.4f} m roll={mo.roll[j, i]:.4f} rad"
            for i, b in enumerate(BODIES))

    def _meta(self, wall: float) -> dict:
        sc = self.scenario
        return {
            "scenario": sc.name, "model": "full", "controller": sc.controller.name,
            "seed": sc.seed, "speed_target": sc.speed, "physics_step": self.dt,
            "tires": {g: sc.tires.__getattribute__(g).model for g in GROUPS},
            "preload": sc.preload, "wall_time": wall, "time_reached": self.time,
            "dampers": sc.dampers.model if self.dampers_attached else "removed",
            "sample_time": self.control.design.sample_time, "sensor_noise": sc.sensors.noise,
            "voltage_clipped_samples": [
                int(c) for c in self.data.plugin_state[self.dampers.index("clipped_steps")]],
        }


def _window(index: np.ndarray):
    """An index array as the slice it spans when its entries step on evenly (indexing
    then gives a view), else the array itself."""
    index = np.asarray(index, dtype=np.int64)
    if index.size < 2:
        return slice(int(index[0]), int(index[0]) + 1) if index.size else index
    step = int(index[1] - index[0])
    if step > 0 and np.array_equal(index, index[0] + step * np.arange(index.size)):
        return slice(int(index[0]), int(index[-1]) + 1, step)
    return index


def _settle_steps(settle: float, dt: float) -> int:
    """Number of physics steps of the settling (the loop of :meth:`CoSimulation._place`)."""
    t, n = -settle, 0
    while t < -0.5 * dt:
        t += dt
        n += 1
    return n


def _state_slices(model) -> tuple[slice, slice]:
    """Where qpos and the plugin state lie in an mjSTATE_FULLPHYSICS state vector."""
    spec = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
    at, out = 0, {}
    for bit in range(spec.bit_length()):
        part = 1 << bit
        if spec & part:
            size = mujoco.mj_stateSize(model, part)
            out[part] = slice(at, at + size)
            at += size
    return (out[int(mujoco.mjtState.mjSTATE_QPOS)], out[int(mujoco.mjtState.mjSTATE_PLUGIN)])


class _Diverged(Exception):
    """Internal: raised inside a step, turned into DivergenceError by :meth:`run`."""
