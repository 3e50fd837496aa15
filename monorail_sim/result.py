"""RunResult: the named time series of one run, in SI units.

The full 38-DOF model, the reduced 15-DOF model and the quarter car all return this shape,
so metrics, plots and recorders work on all three. Channel names follow one scheme:

- ``<body>/<motion>`` for ``car_body``, ``bogie_front``, ``bogie_rear`` with motion
  ``station`` [m], ``lateral`` and ``vertical`` offset in the canted track frame at the
  body's station [m], ``roll`` relative to the track plane, ``pitch``, ``yaw`` relative to
  the track heading [rad];
- ``car_body/accel_<site>/<x|y|z>``: accelerometer readings (specific force, car-body
  axes) [m/s^2]; ``car_body/accel_<site>/track_<y|z>`` the same in track axes;
- ``tire/<wheel>/<quantity>`` per tire (``tire/bogie_front/run_FL/normal_force``);
- ``suspension/<element>/<quantity>``, ``damper/<name>/<quantity>``;
- ``speed`` [m/s], ``traction_force`` [N].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

STATUSES = ("complete", "interrupted", "diverged")


@dataclass
class Poses:
    """World poses of the vehicle's bodies, decimated for the 3D recordings.

    Attributes
    ----------
    time : numpy.ndarray
        (M,) [s].
    names : tuple of str
        Body names (``car_body``, the bogies, then every wheel).
    pos : numpy.ndarray
        (M, n_bodies, 3) world positions [m], route station 0 at the origin.
    quat : numpy.ndarray
        (M, n_bodies, 4) orientations, quaternion w, x, y, z.
    """

    time: np.ndarray
    names: tuple[str, ...]
    pos: np.ndarray
    quat: np.ndarray


@dataclass
class RunResult:
    """Time series of one run.

    Attributes
    ----------
    time : numpy.ndarray
        Sample times [s], shape (N,); t = 0 is the end of settling.
    channels : dict of str to numpy.ndarray
        Channel name -> values, each of shape (N,).
    units : dict of str to str
        Channel name -> SI unit.
    meta : dict
        Scenario name, model, controller, seed, and whatever the model adds.
    status : str
        ``complete``, ``interrupted`` or ``diverged``.
    message : str
        Why a run stopped early (empty when complete).
    """

    time: np.ndarray
    channels: dict[str, np.ndarray]
    units: dict[str, str]
    meta: dict[str, Any] = field(default_factory=dict)
    status: str = "complete"
    message: str = ""
    poses: Poses | None = None

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status: must be one of {STATUSES}, got {self.status!r}")
        n = self.time.shape[0]
        for name, values in self.channels.items():
            if values.shape != (n,):
                raise ValueError(f"channel {name!r}: shape {values.shape}, expected ({n},)")
        missing = set(self.channels) - set(self.units)
        if missing:
            raise ValueError(f"channels without a unit: {sorted(missing)}")

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(f"no channel {name!r}; channels: {', '.join(sorted(self.channels))}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.channels

    @property
    def names(self) -> list[str]:
        """Channel names in recording order."""
        return list(self.channels)

    def window(self, t_start: float, t_end: float) -> "RunResult":
        """The samples with t_start <= t <= t_end [s]."""
        keep = (self.time >= t_start) & (self.time <= t_end)
        poses = None
        if self.poses is not None:
            pk = (self.poses.time >= t_start) & (self.poses.time <= t_end)
            poses = Poses(self.poses.time[pk], self.poses.names, self.poses.pos[pk],
                          self.poses.quat[pk])
        return RunResult(self.time[keep], {k: v[keep] for k, v in self.channels.items()},
                         dict(self.units), dict(self.meta), self.status, self.message, poses)


class ChannelBuffer:
    """Preallocated rows of channel samples, filled step by step.

    Parameters
    ----------
    names : sequence of str
        Channel names, in column order.
    units : sequence of str
        Their SI units.
    capacity : int
        Number of rows to hold.
    """

    def __init__(self, names, units, capacity: int) -> None:
        if len(names) != len(set(names)):
            raise ValueError("channel names must be unique")
        self.names = list(names)
        self.units = list(units)
        # column-major: every channel is one contiguous column, handed out without a copy;
        # only the rows filled (``count``) are ever read, so none is filled beforehand
        self.data = np.empty((capacity, len(self.names)), order="F")
        self.time = np.empty(capacity)
        self.count = 0
        self.index = {n: i for i, n in enumerate(self.names)}

    def columns(self, prefix: str) -> slice:
        """Contiguous column slice of the channels whose names start with ``prefix``."""
        idx = [i for i, n in enumerate(self.names) if n.startswith(prefix)]
        if not idx or idx != list(range(idx[0], idx[-1] + 1)):
            raise ValueError(f"channels {prefix!r}* are not one contiguous block")
        return slice(idx[0], idx[-1] + 1)

    def to_result(self, meta=None, status="complete", message="", poses=None,
                  copy: bool = True) -> RunResult:
        """The rows filled so far as a RunResult.

        ``copy`` False hands out the buffer's own columns (the run that made them is over:
        the buffer is not written again), saving a second copy of every channel.
        """
        n = self.count
        channels = {name: (self.data[:n, i].copy() if copy else self.data[:n, i])
                    for i, name in enumerate(self.names)}
        return RunResult(self.time[:n].copy(), channels, dict(zip(self.names, self.units)),
                         dict(meta or {}), status, message, poses)
