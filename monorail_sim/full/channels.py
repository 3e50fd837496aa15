"""The full vehicle's recorded channels, derived from its model and computed in blocks.

Every physics step the loop keeps two raw rows: ``sensordata`` of the step (MuJoCo
computes the sensors from the step's start state) and ``plugin_state`` after it (the
dampers' applied voltage and coil power), plus the voltage command and the controller's
logged states held over the step. :meth:`Channels.fill` gathers a block of them into the
recorded rows at once: every column is a sensor's value (the bodies' motion relative to
the track is the ``monorail.track_motion`` sensor's, see :func:`track_motion_config`),
the plugin state, the command or the controller's. The columns and where each comes from
are read from the model by sensor name, so the layout is kept in one place.
:func:`body_motion` is the same motion in numpy, for any rows of ``qpos`` (the tests hold
the sensor to it).

Columns (SI units): for the car body and both bogies ``station, lateral, vertical, roll,
pitch, yaw`` relative to the track (the body's reference point projected onto the track,
offsets in the canted track frame at its own station, orientation relative to that frame
split z-y-x; stations are the route's, run-in negative); the three floor accelerometers
(specific force, car-body axes x, y, z, and in the canted track axes at the car body's
station, track_y and track_z); per tire the contact plugin's normal, longitudinal and
lateral force, aligning moment, deflection, slip angle and ratio and contact flag; per
suspension element its deflection and force in bogie axes; per MR damper its stroke, rate,
force, voltage command, applied voltage and coil power; the controller's logged states;
the drive's speed along the track and traction force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from monorail_sim.track.alignment import ProjectionError
from monorail_sim import contact as contact_sensor
from monorail_sim.vehicle import names
from monorail_sim.vehicle.mjcf import TRACK_INSTANCE, guideway_config

BODIES = (names.CAR_BODY,) + names.BOGIES
MOTIONS = ("station", "lateral", "vertical", "roll", "pitch", "yaw")
MOTION_UNITS = ("m", "m", "m", "rad", "rad", "rad")
TIRE_QUANTITIES = (("normal_force", "N"), ("longitudinal_force", "N"), ("lateral_force", "N"),
                   ("aligning_moment", "N m"), ("deflection", "m"), ("slip_angle", "rad"),
                   ("slip_ratio", "-"), ("contact", "-"))
DAMPER_QUANTITIES = (("stroke", "m"), ("velocity", "m/s"), ("force", "N"),
                     ("voltage_command", "V"), ("voltage", "V"), ("power", "W"))


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) of unit quaternions (N, 4), MuJoCo's w, x, y, z order."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


@dataclass
class Motion:
    """Bodies relative to the track, per row: (N, 3 bodies) arrays.

    ``axes`` (N, 3, 3, 3): the canted track axes (columns t, ey, ez) at each body's station
    (None from the sensor: :meth:`Channels.motion`).
    ``ok`` (N,): every body projected onto the route (False where a position is not finite
    or off the route).
    """

    station: np.ndarray
    lateral: np.ndarray
    vertical: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    yaw: np.ndarray
    axes: np.ndarray | None
    ok: np.ndarray


def track_motion_config(guideway_file=None, straight_beam=None) -> dict[str, str]:
    """Configuration of the ``monorail.track_motion`` sensor of the recorded bodies.

    Parameters
    ----------
    guideway_file : path-like, optional
        The scenario's guideway file.
    straight_beam : (float, float), optional
        Instead: a straight level test beam, start x and length [m].

    Returns
    -------
    dict
        The car body and both bogies, and the three floor accelerometers (expressed in
        the track axes at the car body's station).
    """
    return {**guideway_config(guideway_file, straight_beam), "bodies": " ".join(BODIES),
            "accelerometers": " ".join(f"{names.CAR_BODY}/{a}" for a in names.ACCELEROMETERS)}


def body_motion(alignment, qpos: np.ndarray, qpos_adr: np.ndarray, s_guess=None) -> Motion:
    """Car body and bogies relative to the track for rows of ``qpos`` (N, nq).

    The free joints' qpos are the bodies' world positions and orientations; ``s_guess``
    (nb,) or (N, nb) starts the projections' Newton iterations.
    """
    n, nb = qpos.shape[0], len(qpos_adr)
    pos = np.stack([qpos[:, a:a + 3] for a in qpos_adr], axis=1)  # (N, nb, 3)
    quat = np.stack([qpos[:, a + 3:a + 7] for a in qpos_adr], axis=1)
    ok = np.isfinite(pos).all(axis=(1, 2)) & np.isfinite(quat).all(axis=(1, 2))
    out = {k: np.full((n, nb), np.nan) for k in MOTIONS}
    axes = np.full((n, nb, 3, 3), np.nan)
    rows = np.flatnonzero(ok)
    if rows.size:
        p = pos[rows].reshape(-1, 3)
        guess = None if s_guess is None else np.broadcast_to(
            np.asarray(s_guess, dtype=float), (n, nb))[rows].ravel()
        try:
            s, y, z = alignment.project(p, s_guess=guess)
        except ProjectionError:  # one off the route: find which, row by row
            s, y, z = (np.full(p.shape[0], np.nan) for _ in range(3))
            for i in range(p.shape[0]):
                try:
                    s[i], y[i], z[i] = (v[0] for v in alignment.project(p[i:i + 1]))
                except ProjectionError:
                    pass
        _, T = alignment.frame(np.nan_to_num(s))
        R = quat_to_mat(quat[rows].reshape(-1, 4))
        rel = np.einsum("nji,njk->nik", T, R)
        shape = (rows.size, nb)
        out["station"][rows], out["lateral"][rows] = s.reshape(shape), y.reshape(shape)
        out["vertical"][rows] = z.reshape(shape)
        out["roll"][rows] = np.arctan2(rel[:, 2, 1], rel[:, 2, 2]).reshape(shape)
        out["pitch"][rows] = -np.arcsin(np.clip(rel[:, 2, 0], -1.0, 1.0)).reshape(shape)
        out["yaw"][rows] = np.arctan2(rel[:, 1, 0], rel[:, 0, 0]).reshape(shape)
        axes[rows] = T.reshape(rows.size, nb, 3, 3)
        ok[rows] &= np.isfinite(s.reshape(shape)).all(axis=1)
    return Motion(**out, axes=axes, ok=ok)


class Channels:
    """The recorded columns of a full-vehicle model and how to gather them from blocks.

    Parameters
    ----------
    model : mujoco.MjModel
        The vehicle with its plugins (contact, bushings, dampers, drive, track motion).
    tire_names : sequence of str
        Wheel names in the contact plugin's order.
    element_names : sequence of str
        Suspension element names.
    damper : DamperActuators
        The MR dampers' actuators (sensor and state indices).
    controller_states : sequence of str
        Names of the controller's logged states; ``controller_units`` their units.
    run_in : float
        Run-in length [m]: the route's station 0 is the alignment's ``run_in``.
    """

    def __init__(self, model, tire_names, element_names, damper, controller_states,
                 controller_units, run_in: float) -> None:
        m = model
        self.run_in = float(run_in)
        self.qpos_adr = np.array([m.jnt_qposadr[m.joint(names.free_joint(b)).id]
                                  for b in BODIES])
        nb, na = len(BODIES), len(names.ACCELEROMETERS)
        track = m.sensor(TRACK_INSTANCE)
        if int(track.dim[0]) != len(MOTIONS) * nb + 3 * na + 1:
            raise RuntimeError(f"the track-motion sensor has {int(track.dim[0])} values, "
                               f"expected {len(MOTIONS) * nb + 3 * na + 1}")
        t0 = int(track.adr[0])
        self._motion = slice(t0, t0 + len(MOTIONS) * nb)
        self._motion_status = t0 + len(MOTIONS) * nb + 3 * na
        accel_adr = [int(m.sensor(f"{names.CAR_BODY}/{a}").adr[0]) for a in names.ACCELEROMETERS]
        accel_cols = []
        for j, adr in enumerate(accel_adr):
            track_axes = t0 + len(MOTIONS) * nb + 3 * j
            accel_cols += [adr, adr + 1, adr + 2, track_axes + 1, track_axes + 2]
        contact = m.sensor("guideway")
        nt = len(tire_names)
        tire_cols = int(contact.adr[0]) + np.array(
            [contact_sensor.sensor_block(q) * nt + i for q, _ in TIRE_QUANTITIES
             for i in range(nt)])
        susp_cols = np.array(
            [m.sensor(f"suspension/{e}").adr[0] + k for q in (0, 6) for e in element_names
             for k in range(q, q + 3)])
        self.damper = damper
        # the columns taken from sensordata, in order; the stations and strokes are
        # shifted to the route's stations and the installed lengths
        self._sensor_cols = np.concatenate([
            np.arange(self._motion.start, self._motion.stop), accel_cols, tire_cols, susp_cols,
            damper.sensors[:, 0], damper.sensors[:, 1], damper.sensors[:, 2]]).astype(np.int64)
        self._station_cols = len(MOTIONS) * np.arange(nb)
        first_stroke = self._sensor_cols.size - 3 * len(names.MR_DAMPERS)
        self._stroke_cols = first_stroke + np.arange(len(names.MR_DAMPERS))
        self._state_cols = np.concatenate([damper.index("voltage"),
                                           damper.index("power")]).astype(np.int64)
        drive = m.sensor("drive")
        self._drive_cols = int(drive.adr[0]) + np.arange(2)
        out, units = [], []
        for body in BODIES:
            out += [f"{body}/{q}" for q in MOTIONS]
            units += list(MOTION_UNITS)
        for a in names.ACCELEROMETERS:
            out += [f"{names.CAR_BODY}/{a}/{axis}" for axis in ("x", "y", "z", "track_y",
                                                                 "track_z")]
            units += ["m/s^2"] * 5
        for q, u in TIRE_QUANTITIES:
            out += [f"tire/{w}/{q}" for w in tire_names]
            units += [u] * nt
        for q, u in (("deflection", "m"), ("force", "N")):
            out += [f"suspension/{e}/{q}_{axis}" for e in element_names for axis in "xyz"]
            units += [u] * (3 * len(element_names))
        for q, u in DAMPER_QUANTITIES:
            out += [f"damper/{d}/{q}" for d in names.MR_DAMPERS]
            units += [u] * len(names.MR_DAMPERS)
        out += [f"controller/{s}" for s in controller_states]
        units += [controller_units.get(s, "-") for s in controller_states]
        out += ["speed", "traction_force"]
        units += ["m/s", "N"]
        self.names, self.units = out, units

    def motion(self, sensordata: np.ndarray) -> Motion:
        """The bodies' motion relative to the track in rows (N, nsensordata) of sensordata
        (the track-motion sensor's; stations the alignment's, ``axes`` not given)."""
        n, nb = sensordata.shape[0], len(BODIES)
        block = sensordata[:, self._motion].reshape(n, nb, len(MOTIONS))
        ok = (sensordata[:, self._motion_status] < 0) & np.isfinite(block).all(axis=(1, 2))
        return Motion(*(block[:, :, k] for k in range(len(MOTIONS))), axes=None, ok=ok)

    def fill(self, out, sensordata, plugin_state, command, controller) -> None:
        """Write the recorded rows of a block of raw rows into ``out``.

        Parameters
        ----------
        out : numpy.ndarray
            (N, columns), written in place: a slab of the run's column-major buffer.
        sensordata : numpy.ndarray
            (N, nsensordata) of each step.
        plugin_state : numpy.ndarray
            (N, npluginstate) after each step.
        command : numpy.ndarray
            (N, 6) the damper voltage commands held over each step [V].
        controller : numpy.ndarray
            (N, n_states) the controller's logged states.

        Each group of columns is gathered as rows of the transposed block straight into the
        buffer's columns (0.11 ms a 0.5 s block, where gathering rows and writing them into
        the column-major buffer took 0.59).
        """
        n, at = sensordata.shape[0], 0
        columns = out.T  # (columns, N): every channel one contiguous row

        def put(source, which=None):
            nonlocal at
            rows = source.T if which is None else source.T[which]
            columns[at:at + rows.shape[0]] = rows
            at += rows.shape[0]

        put(sensordata, self._sensor_cols)
        columns[self._station_cols] -= self.run_in
        columns[self._stroke_cols] -= self.damper.installed_length[:, None]
        put(command)
        put(plugin_state, self._state_cols)
        put(controller.reshape(n, -1))
        put(sensordata, self._drive_cols)
        if at != out.shape[1]:
            raise RuntimeError(f"{at} columns written, the buffer has {out.shape[1]}")
