"""Recordings of a run folder: open them, or write a result."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from monorail_sim.record.base import Recorders, package_versions
from monorail_sim.record.mcap_writer import McapRecorder
from monorail_sim.record.rerun_writer import RerunRecorder

MCAP_NAME = "run.mcap"
RRD_NAME = "run.rrd"
# the co-simulation's flush interval: blocks a finished result is written in [s]
BLOCK = 0.5


def open_recorders(folder, *, meta: dict, channel_names, units, body_names, guideway,
                   scenario_text: str = "", params_text: str = "",
                   versions: dict | None = None, mcap: bool = True,
                   rerun: bool = True, numeric_encoding: str = "cdr") -> Recorders:
    """Create run.mcap and run.rrd in a folder, as one recorder.

    Parameters
    ----------
    folder : path-like
        Run folder (created).
    meta, channel_names, units, body_names, guideway, scenario_text, params_text, versions
        As for :class:`McapRecorder` and :class:`RerunRecorder`.
    mcap, rerun : bool
        Which files to write.
    numeric_encoding : str
        MCAP encoding of the numeric topics, ``cdr`` or ``protobuf``.

    Returns
    -------
    Recorders
        ``write_samples``, ``write_poses`` and ``close`` go to both.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    versions = package_versions() if versions is None else versions
    kw = dict(meta=meta, channel_names=channel_names, units=units, body_names=body_names,
              guideway=guideway, scenario_text=scenario_text, params_text=params_text,
              versions=versions)
    out = []
    if mcap:
        out.append(McapRecorder(folder / MCAP_NAME, numeric_encoding=numeric_encoding, **kw))
    if rerun:
        out.append(RerunRecorder(folder / RRD_NAME, **kw))
    return Recorders(out)


def write_result(result, folder, *, guideway, scenario_text: str = "", params_text: str = "",
                 versions: dict | None = None, mcap: bool = True, rerun: bool = True,
                 block: float = BLOCK, numeric_encoding: str = "cdr") -> Path:
    """Write a finished RunResult as a run folder's recordings.

    For models that return a result rather than streaming (the reduced models), and for
    tests. The samples go in blocks of ``block`` simulated seconds, as a run streams them.

    Parameters
    ----------
    result : RunResult
        Channels, meta, status and, if present, ``result.poses``.
    folder : path-like
        Run folder (created).
    guideway : Guideway or None
        The run's route; None for the quarter car (no 3-D scene).
    block : float
        Block length [s].
    numeric_encoding : str
        MCAP encoding of the numeric topics, ``cdr`` or ``protobuf``.

    Returns
    -------
    pathlib.Path
        The folder.
    """
    poses = getattr(result, "poses", None)
    names = list(result.channels)
    data = (np.stack([result.channels[n] for n in names], 1) if names
            else np.zeros((result.time.size, 0)))
    rec = open_recorders(folder, meta=result.meta, channel_names=names,
                         units=[result.units[n] for n in names],
                         body_names=list(poses.names) if poses is not None else [],
                         guideway=guideway, scenario_text=scenario_text,
                         params_text=params_text, versions=versions, mcap=mcap, rerun=rerun,
                         numeric_encoding=numeric_encoding)
    t = result.time
    starts = [a[0] for a in (t, poses.time if poses is not None else t) if a.size]
    ends = [a[-1] for a in (t, poses.time if poses is not None else t) if a.size]
    if starts:
        t0 = min(starts)
        n = int(np.floor((max(ends) - t0) / block)) + 1
        for k in range(n):
            a, b = t0 + k * block, t0 + (k + 1) * block
            rows = (t >= a) & (t < b)
            rec.write_samples(t[rows], data[rows])
            if poses is not None:
                sel = (poses.time >= a) & (poses.time < b)
                rec.write_poses(poses.time[sel], poses.pos[sel], poses.quat[sel])
    rec.close(result.status, result.message, result.meta)
    return Path(folder)
