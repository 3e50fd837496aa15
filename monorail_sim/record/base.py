"""Recorder interface of the MCAP and Rerun writers; a fan-out.

A recorder streams one run to a file: the co-simulation calls ``write_samples`` with the
new rows of numeric channels (full rate) and ``write_poses`` with the new world poses of
the bodies (decimated to the pose rate) every flush interval, then ``close`` once. A run
that is interrupted or killed keeps what was written.
"""

from __future__ import annotations

import importlib.metadata
import platform
from typing import Protocol

import numpy as np

from monorail_sim.result import STATUSES

#: Packages whose versions a recording stores by default.
VERSION_PACKAGES = ("monorail-sim", "mujoco", "numpy", "scipy", "mcap",
                    "mcap-protobuf-support", "foxglove-schemas-protobuf", "protobuf",
                    "rerun-sdk")


class Recorder(Protocol):
    """What the co-simulation loop calls on every sink."""

    def write_samples(self, time: np.ndarray, data: np.ndarray) -> None:
        """Append rows: time (n,) [s], data (n, n_channels)."""

    def write_poses(self, time: np.ndarray, pos: np.ndarray, quat: np.ndarray) -> None:
        """Append world poses (m,) [s], (m, n, 3) [m], (m, n, 4) wxyz."""

    def close(self, status: str = "complete", message: str = "", meta: dict | None = None) -> None:
        """Finish the file with the run's status (and its final metadata)."""


def package_versions(packages=VERSION_PACKAGES) -> dict[str, str]:
    """Installed versions of the packages a run depends on."""
    out = {"python": platform.python_version()}
    for name in packages:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def check_samples(time, data, n_channels: int) -> tuple[np.ndarray, np.ndarray]:
    """Validated float64 copies of a block of samples."""
    time = np.asarray(time, dtype=float).reshape(-1)
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape != (time.size, n_channels):
        raise ValueError(f"samples: data shape {data.shape}, expected ({time.size}, {n_channels})")
    if not np.all(np.isfinite(time)):
        raise ValueError("samples: time must be finite")
    return time, data


def check_poses(time, pos, quat, n_bodies: int):
    """Validated float64 copies of a block of poses."""
    time = np.asarray(time, dtype=float).reshape(-1)
    pos, quat = np.asarray(pos, dtype=float), np.asarray(quat, dtype=float)
    m = time.size
    if pos.shape != (m, n_bodies, 3) or quat.shape != (m, n_bodies, 4):
        raise ValueError(f"poses: shapes {pos.shape} and {quat.shape}, expected "
                         f"({m}, {n_bodies}, 3) and ({m}, {n_bodies}, 4)")
    if not np.all(np.isfinite(time)):
        raise ValueError("poses: time must be finite")
    return time, pos, quat


def check_status(status: str) -> None:
    """Raise unless status is one of the RunResult statuses."""
    if status not in STATUSES:
        raise ValueError(f"status: must be one of {STATUSES}, got {status!r}")


def run_label(meta: dict) -> str:
    """Name of a run in overlaid plots: its controller."""
    controller = meta.get("controller", "run")
    if isinstance(controller, dict):
        controller = controller.get("name", "run")
    text = str(controller) or "run"
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in text)


class Recorders:
    """Several recorders behind one recorder interface.

    Parameters
    ----------
    recorders : sequence of Recorder
        Called in order.
    """

    def __init__(self, recorders):
        self.recorders = list(recorders)

    def write_samples(self, time, data) -> None:
        """Pass samples to every recorder."""
        for r in self.recorders:
            r.write_samples(time, data)

    def write_poses(self, time, pos, quat) -> None:
        """Pass poses to every recorder."""
        for r in self.recorders:
            r.write_poses(time, pos, quat)

    def close(self, status: str = "complete", message: str = "", meta: dict | None = None) -> None:
        """Close every recorder; raise the first error after."""
        error = None
        for r in self.recorders:
            try:
                r.close(status, message, meta)
            except Exception as exc:  # noqa: BLE001 - re-raised below
                error = error or exc
        if error is not None:
            raise error

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close("interrupted" if exc_type else "complete",
                   f"{exc_type.__name__}: {exc}" if exc_type else "")
