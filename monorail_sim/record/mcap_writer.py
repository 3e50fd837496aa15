"""MCAP recorder of a run (run.mcap), streamed as it goes.

Topics:

- numeric channels, one topic per group (:mod:`monorail_sim.record.topics`):
  ``/vehicle/motion``, ``/vehicle/accel``, ``/tires``, ``/suspension``, ``/dampers``,
  ``/vehicle/drive``, ``/controller``, ...; one message per sample (full rate), one field
  per channel, float32 (stations float64); ROS 2 CDR with ``ros2msg`` schemas by default,
  protobuf on request; each channel's metadata lists the channel names and units in
  field order;
- ``/tf``: ``foxglove.FrameTransforms`` (protobuf), one message per pose sample, parent ``world``,
  child the body name (car body, bogies, every wheel);
- ``/scene``: ``foxglove.SceneUpdate`` (protobuf) at t = 0: the beam with cant (triangle list) and
  the centreline in ``world``, and the shapes of every body attached to its frame.

Metadata records: ``monorail_sim.run`` (scenario text, parameter text, versions, seed,
meta as JSON, body names) at the start; ``monorail_sim.status`` (status, message) at close.
Log times are the simulated time in nanoseconds (t >= 0).

Messages are written in log-time order: samples and poses are merged, and whatever is
older than the latest time both streams have reached is written. A chunk is completed
and flushed to the OS once it holds ``chunk_size`` bytes or spans ``max_chunk_span``
simulated seconds, so a killed run loses at most about that much.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

from monorail_sim.record import base, foxglove_scene, scene
from monorail_sim.record.mcap_file import (DEFAULT_CHUNK_SIZE, HEADER_DTYPE, BlockWriter,
                                           message_record, message_records)
from monorail_sim.record.topics import build_codecs

TF_TOPIC = "/tf"
SCENE_TOPIC = "/scene"
RUN_METADATA = "monorail_sim.run"
STATUS_METADATA = "monorail_sim.status"
# estimate: a killed run loses at most ~1 s of simulated time beyond the 0.5 s flush interval
MAX_CHUNK_SPAN = 1.0
# estimate: if one stream stops (a model without poses), write the other after 2 s anyway
MAX_MERGE_LAG = 2.0


def to_ns(time: np.ndarray) -> np.ndarray:
    """Simulated time [s] as MCAP log time [ns]; t < 0 raises."""
    if np.any(time < 0.0):
        raise ValueError(f"MCAP log times must be >= 0 s, got {time.min()!r} s")
    return np.round(time * 1e9).astype(np.uint64)


class McapRecorder:
    """Stream a run to an MCAP file.

    Parameters
    ----------
    path : path-like
        File to write (``run.mcap``), overwritten.
    meta : dict
        Run metadata (scenario, model, controller, seed, ...), stored as JSON.
    channel_names, units : list of str
        Numeric channels in the column order of ``write_samples`` rows, and their units.
    body_names : list of str
        Bodies in the order of ``write_poses`` arrays.
    guideway : Guideway or None
        Route and roughness; the beam is drawn from its alignment. None (the quarter
        car): no 3-D scene.
    scenario_text, params_text : str
        The scenario file and the vehicle parameter file, verbatim.
    versions : dict, optional
        Package versions; default :func:`base.package_versions`.
    compression : str
        ``zstd`` or ``lz4``.
    chunk_size : int
        Uncompressed chunk size [B].
    numeric_encoding : str
        ``cdr`` (ROS 2, default) or ``protobuf`` for the numeric topics.
    """

    def __init__(self, path, *, meta: dict, channel_names, units, body_names, guideway,
                 scenario_text: str = "", params_text: str = "", versions: dict | None = None,
                 compression: str = "zstd", chunk_size: int = DEFAULT_CHUNK_SIZE,
                 numeric_encoding: str = "cdr"):
        self.path = Path(path)
        self.channel_names = list(channel_names)
        units = list(units)
        self.body_names = list(body_names)
        self._codecs = build_codecs(self.channel_names, units, numeric_encoding)
        versions = base.package_versions() if versions is None else dict(versions)
        self._file = BlockWriter(self.path, compression=compression, chunk_size=chunk_size,
                                 library=f"monorail-sim {versions.get('monorail-sim', '')}")
        f = self._file
        ids = []
        for codec in self._codecs:
            sid = f.register_schema(codec.name, codec.schema_encoding, codec.schema())
            ids.append(f.register_channel(codec.topic, codec.encoding, sid, codec.metadata()))
        self._tf = None
        if self.body_names:
            sid = f.register_schema(FrameTransforms.DESCRIPTOR.full_name, "protobuf",
                                    foxglove_scene.file_descriptor_set(FrameTransforms))
            self._tf = f.register_channel(TF_TOPIC, "protobuf", sid,
                                          {"bodies": json.dumps(self.body_names)})
        f.add_metadata(RUN_METADATA, {
            "scenario": scenario_text or "", "params": params_text or "",
            "versions": json.dumps(versions), "seed": json.dumps(meta.get("seed")),
            "meta": json.dumps(meta, default=str), "bodies": json.dumps(self.body_names),
            "channels": json.dumps(self.channel_names), "units": json.dumps(units)})
        if guideway is not None:  # the quarter car has no guideway and no 3-D scene
            sid = f.register_schema(SceneUpdate.DESCRIPTOR.full_name, "protobuf",
                                    foxglove_scene.file_descriptor_set(SceneUpdate))
            scene_channel = f.register_channel(SCENE_TOPIC, "protobuf", sid)
            shapes = scene.vehicle_shapes(scene.load_vehicle_params(params_text))
            update = foxglove_scene.scene_update(guideway, shapes,
                                                 self.body_names).SerializeToString()
            f.add_block(message_record(scene_channel, 0, update), [scene_channel], [0], [0])
        f.flush()
        # the messages of one sample row: one record per topic, back to back
        self._row_dtype = np.dtype([(f"r{j}", [("h", HEADER_DTYPE), ("p", c.dtype)])
                                    for j, c in enumerate(self._codecs)])
        self._row_size = self._row_dtype.itemsize
        self._row_channels = np.array(ids, np.int64)
        self._row_offsets = np.array([self._row_dtype.fields[f"r{j}"][1]
                                      for j in range(len(ids))], np.int64)
        self._rows_t: list[np.ndarray] = []
        self._rows: list[np.ndarray] = []
        self._poses: list[tuple[int, bytes]] = []
        self._last = {"samples": -np.inf, "poses": -np.inf}
        self._n_rows = 0
        self._chunk_t0 = None
        self.closed = False

    # -- input ------------------------------------------------------------------------
    def write_samples(self, time, data) -> None:
        """Append rows of the numeric channels.

        Parameters
        ----------
        time : array_like
            (n,) sample times [s], non-decreasing, >= 0.
        data : array_like
            (n, n_channels) values in ``channel_names`` order [SI units].
        """
        time, data = base.check_samples(time, data, len(self.channel_names))
        if time.size == 0:
            return
        t_ns = to_ns(time)
        self._check_order("samples", time)
        rows = np.empty(time.size, self._row_dtype)
        for j, codec in enumerate(self._codecs):  # each topic's records into their field
            message_records(int(self._row_channels[j]), t_ns, codec.encode(data),
                            out=rows[f"r{j}"])
        self._n_rows += time.size
        self._rows_t.append(t_ns)
        self._rows.append(rows)
        self._emit()

    def write_poses(self, time, pos, quat) -> None:
        """Append world poses of the bodies.

        Parameters
        ----------
        time : array_like
            (m,) times [s], non-decreasing, >= 0.
        pos : array_like
            (m, n_bodies, 3) world positions [m].
        quat : array_like
            (m, n_bodies, 4) orientations, quaternion w, x, y, z.
        """
        time, pos, quat = base.check_poses(time, pos, quat, len(self.body_names))
        if time.size == 0 or self._tf is None:
            return
        t_ns = to_ns(time)
        self._check_order("poses", time)
        for t, p, q in zip(t_ns.tolist(), pos, quat, strict=True):
            payload = foxglove_scene.frame_transforms(self.body_names, t, p, q)
            self._poses.append((t, message_record(self._tf, t, payload)))
        self._emit()

    def _check_order(self, stream: str, time: np.ndarray) -> None:
        if self.closed:
            raise ValueError(f"{self.path}: recorder is closed")
        if time[0] < self._last[stream] or np.any(np.diff(time) < 0.0):
            raise ValueError(f"{stream}: times must not decrease (got {time[0]!r} s after "
                             f"{self._last[stream]!r} s)")
        self._last[stream] = float(time[-1])

    # -- output -----------------------------------------------------------------------
    def _watermark(self) -> float:
        latest = [self._last["samples"]] if self.channel_names else []
        if self._tf is not None:
            latest.append(self._last["poses"])
        reached = min(latest) if latest else np.inf
        return max(reached, max(self._last.values()) - MAX_MERGE_LAG)

    def _emit(self, final: bool = False) -> None:
        """Write the pending messages up to the watermark, in time order."""
        mark = self._watermark()
        if final or not np.isfinite(mark):
            limit = np.iinfo(np.uint64).max
        else:
            limit = to_ns(np.array([max(mark, 0.0)]))[0]
        rows_t, rows = _joined(self._rows_t, np.uint64), _joined(self._rows, self._row_dtype)
        k = int(np.searchsorted(rows_t, limit, side="right"))
        n_poses = int(np.searchsorted([t for t, _ in self._poses], limit, side="right"))
        if k == 0 and n_poses == 0:
            return
        poses, self._poses = self._poses[:n_poses], self._poses[n_poses:]
        self._rows_t, self._rows = ([rows_t[k:]], [rows[k:]]) if k < rows_t.size else ([], [])
        rows_t, rows = rows_t[:k], rows[:k]
        pose_t = np.array([t for t, _ in poses], np.uint64)
        pose_size = np.array([len(r) for _, r in poses], np.int64)
        at = np.searchsorted(rows_t, pose_t, side="right")  # a pose follows rows of its time
        before = np.zeros(k + 1, np.int64)
        np.add.at(before, at, pose_size)
        row_start = np.arange(k) * self._row_size + np.cumsum(before)[:k]
        pose_start = at * self._row_size + np.concatenate(([0], np.cumsum(pose_size)[:-1]))
        pieces, prev = [], 0
        raw = rows.view(np.uint8).reshape(k, self._row_size)  # the rows' bytes, not a copy
        for i, (_, record) in zip(at.tolist(), poses, strict=True):
            pieces.append(raw[prev:i].data)
            pieces.append(record)
            prev = i
        pieces.append(raw[prev:].data)
        n_topics = self._row_channels.size
        channels = np.concatenate([np.tile(self._row_channels, k),
                                   np.full(pose_t.size, self._tf or 0, np.int64)])
        times = np.concatenate([np.repeat(rows_t, n_topics), pose_t])
        offsets = np.concatenate([(row_start[:, None] + self._row_offsets).ravel(), pose_start])
        self._file.add_block(b"".join(pieces), channels, times, offsets)
        if self._file.pending_bytes == 0:  # the writer completed the chunk itself
            self._chunk_t0 = None
            return
        t_first = min(int(rows_t[0]) if k else int(limit),
                      int(pose_t[0]) if pose_t.size else int(limit))
        t_last = max(int(rows_t[-1]) if k else 0, int(pose_t[-1]) if pose_t.size else 0)
        self._chunk_t0 = t_first if self._chunk_t0 is None else self._chunk_t0
        if final or t_last - self._chunk_t0 >= MAX_CHUNK_SPAN * 1e9:
            self.flush()

    def flush(self) -> None:
        """Complete the chunk in progress and flush it to the OS."""
        self._file.flush()
        self._chunk_t0 = None

    def close(self, status: str = "complete", message: str = "", meta: dict | None = None) -> None:
        """Write what is pending, the status and summary; close.

        Parameters
        ----------
        status : str
            ``complete``, ``interrupted`` or ``diverged``.
        message : str
            Why the run stopped early.
        meta : dict, optional
            The run's final metadata (wall time, time reached...); :func:`read_mcap`
            returns it in place of the metadata given at the start.
        """
        base.check_status(status)
        if self.closed:
            return
        self._emit(final=True)
        record = {"status": status, "message": message, "samples": str(self._n_rows)}
        if meta is not None:
            record["meta"] = json.dumps(meta, default=str)
        self._file.add_metadata(STATUS_METADATA, record)
        self._file.close()
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close("interrupted" if exc_type else "complete",
                   f"{exc_type.__name__}: {exc}" if exc_type else "")


def _joined(parts: list, dtype) -> np.ndarray:
    """The pending arrays as one (the one itself when there is one: no copy)."""
    if not parts:
        return np.zeros(0, dtype)
    return parts[0] if len(parts) == 1 else np.concatenate(parts)
