"""Read a run back from its MCAP file, complete or cut short.

The file is read front to back as a stream of records (no summary, footer or index is
needed), so a file cut by a killed process gives back every chunk completed before the
cut. Records are parsed with the ``mcap`` package's record classes; the messages inside
chunks are located by one pass over their lengths and decoded per topic in one numpy operation
(:mod:`monorail_sim.record.topics`).
"""

from __future__ import annotations

import json
import mmap
import struct
import warnings
import zlib
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path

import numpy as np
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Metadata, Schema, Statistics

from monorail_sim.record.mcap_file import MAGIC
from monorail_sim.record.mcap_writer import RUN_METADATA, STATUS_METADATA, TF_TOPIC
from monorail_sim.record.topics import codec_from_channel
from monorail_sim.result import Poses, RunResult

TRUNCATED_MESSAGE = ("the recording has no status record: the run was killed or the file "
                     "is truncated")
#: bytes of the footer record and the closing magic at the end of a complete file
_FOOTER_BYTES = 1 + 8 + 20 + len(MAGIC)


class DamagedRecordingWarning(UserWarning):
    """An MCAP recording was cut or damaged: only the part before the damage is read."""


_LENGTH = struct.Struct("<Q").unpack_from


def _walk(buf, start, end):
    """Offsets and lengths of the complete records in buf[start:end] (the records are
    a chain of opcode, length, body: read one length after the other)."""
    view = memoryview(buf)
    offsets, lengths = [], []
    pos = start
    while pos + 9 <= end:
        (length,) = _LENGTH(view, pos + 1)
        if length >= 1 << 63 or pos + 9 + length > end:
            break
        offsets.append(pos)
        lengths.append(length)
        pos += 9 + length
    view.release()
    return np.array(offsets, np.int64), np.array(lengths, np.int64)


def _gather(buf: np.ndarray, starts: np.ndarray, size: int) -> np.ndarray:
    """(n, size) bytes of buf at each start."""
    return buf[starts[:, None] + np.arange(size)]


@dataclass
class _Contents:
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    # channel id -> list of (log times (n,), payload matrix (n, L) or list of bytes)
    messages: dict[int, list] = field(default_factory=dict)
    complete: bool = False
    data_end: bool = False  # the data section was read to its end record
    size: int = 0  # bytes of the file
    stopped_at: int | None = None  # byte where reading stopped early, if it did
    damage: str = ""  # why it stopped there
    footer: bool = False  # the file ends with a footer (it was closed; damage is inside)
    statistics: Statistics | None = None  # from the summary, when it is readable


def _record(cls, body: bytes):
    return cls.read(ReadDataStream(BytesIO(body)))


def _add_messages(out: _Contents, buf: np.ndarray, offsets: np.ndarray, lengths: np.ndarray):
    ops = buf[offsets]
    msg = ops == Opcode.MESSAGE
    for op, off, ln in zip(ops[~msg].tolist(), offsets[~msg].tolist(), lengths[~msg].tolist()):
        body = buf[off + 9:off + 9 + ln].tobytes()
        if op == Opcode.SCHEMA:
            s = _record(Schema, body)
            out.schemas[s.id] = s
        elif op == Opcode.CHANNEL:
            c = _record(Channel, body)
            out.channels[c.id] = c
    offsets, lengths = offsets[msg], lengths[msg]
    if offsets.size == 0:
        return
    channel = _gather(buf, offsets + 9, 2).copy().view("<u2").ravel()
    times = _gather(buf, offsets + 15, 8).copy().view("<u8").ravel()
    for cid in np.unique(channel).tolist():
        pick = channel == cid
        off, ln, t = offsets[pick], lengths[pick] - 22, times[pick]
        if np.all(ln == ln[0]):
            payload = _gather(buf, off + 31, int(ln[0]))
        else:
            payload = [buf[o + 31:o + 31 + n].tobytes() for o, n in zip(off.tolist(), ln.tolist())]
        out.messages.setdefault(cid, []).append((t, payload))


def _chunk_records(chunk: Chunk) -> bytes | None:
    """The records of a chunk, or None if its data is corrupt."""
    if chunk.compression not in ("zstd", "lz4", ""):
        raise ValueError(f"unsupported MCAP chunk compression {chunk.compression!r}")
    try:
        if chunk.compression == "zstd":
            import zstandard

            data = zstandard.ZstdDecompressor().decompress(
                chunk.data, max_output_size=chunk.uncompressed_size)
        elif chunk.compression == "lz4":
            import lz4.frame

            data = lz4.frame.decompress(chunk.data)
        else:
            data = chunk.data
    except Exception:  # noqa: BLE001 - corrupt data fails in the decompressor's own way
        return None
    if len(data) != chunk.uncompressed_size:
        return None
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        return None
    return data


def scan(path) -> _Contents:
    """Every complete record of an MCAP file, in file order, up to any damage.

    Reading stops at the first record that cannot be read (cut, corrupt chunk, record
    running past the end); ``stopped_at`` and ``damage`` say where and why. If the file
    still ends with a footer, its summary's statistics are read to tell what is missing.
    """
    path = Path(path)
    out = _Contents()
    with open(path, "rb") as fh:
        size = path.stat().st_size
        out.size = size
        if size < len(MAGIC):
            out.stopped_at, out.damage = 0, "the file is shorter than the MCAP magic"
            return out
        with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            if mm[:len(MAGIC)] != MAGIC:
                raise ValueError(f"{path}: not an MCAP file (bad magic)")
            buf = np.frombuffer(mm, np.uint8)
            try:
                _read_footer(out, mm, buf, size)
                offsets, lengths = _walk(buf, len(MAGIC), size)
                end = len(MAGIC)
                for op, off, ln in zip(buf[offsets].tolist(), offsets.tolist(), lengths.tolist()):
                    if op == Opcode.FOOTER:
                        out.complete = True
                        break
                    if op == 0 or Opcode.DATA_END < op < 0x80:  # reserved: garbage
                        out.stopped_at, out.damage = off, f"invalid record opcode 0x{op:02x}"
                        break
                    try:
                        if not _read_record(out, buf, op, off, ln):
                            out.stopped_at, out.damage = off, "a chunk's data are corrupt"
                            break
                    except Exception as exc:  # noqa: BLE001 - any garbage fails its own way
                        out.stopped_at = off
                        out.damage = f"a record cannot be read ({type(exc).__name__}: {exc})"
                        break
                    end = off + 9 + ln
                else:
                    if end < size or not out.complete:
                        out.stopped_at = end
                        out.damage = ("a record runs past the end of the file" if end < size
                                      else "the file ends without a footer")
            finally:
                del buf
    return out


def _read_record(out: _Contents, buf, op: int, off: int, ln: int) -> bool:
    """Add one record to out; False if it is a chunk with corrupt data."""
    if op == Opcode.CHUNK:
        chunk = _record(Chunk, buf[off + 9:off + 9 + ln].tobytes())
        records = _chunk_records(chunk)
        if records is None:
            return False
        inner = np.frombuffer(records, np.uint8)
        _add_messages(out, inner, *_walk(inner, 0, inner.size))
    elif op in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
        _add_messages(out, buf, np.array([off]), np.array([ln]))
    elif op == Opcode.METADATA:
        m = _record(Metadata, buf[off + 9:off + 9 + ln].tobytes())
        out.metadata[m.name] = m.metadata
    elif op == Opcode.DATA_END:
        out.data_end = True
    return True


def _read_footer(out: _Contents, mm, buf, size: int) -> None:
    """Note whether the file ends with a footer, and read the summary's statistics."""
    at = size - _FOOTER_BYTES
    if at < len(MAGIC) or mm[size - len(MAGIC):] != MAGIC or mm[at] != Opcode.FOOTER:
        return
    length, summary_start, _, _ = struct.unpack_from("<QQQI", mm, at + 1)
    if length != 20:
        return
    out.footer = True
    if not len(MAGIC) <= summary_start < at:
        return
    try:
        offsets, lengths = _walk(buf, summary_start, at)
        for op, off, ln in zip(buf[offsets].tolist(), offsets.tolist(), lengths.tolist()):
            if op == Opcode.STATISTICS:
                out.statistics = _record(Statistics, buf[off + 9:off + 9 + ln].tobytes())
    except Exception:  # noqa: BLE001 - a damaged summary only loses the figures
        out.statistics = None


def _damage_report(path, contents: _Contents, time: np.ndarray) -> str | None:
    """What a cut or damaged recording lost, or None if it was read whole."""
    if contents.stopped_at is None or contents.data_end:
        return None  # nothing, or only the summary after the data, is unread
    where = f"byte {contents.stopped_at} of {contents.size}"
    read = (f"samples read up to t = {time[-1]:.3f} s" if time.size
            else "no samples could be read")
    if contents.footer:
        head = f"{path}: the recording is damaged at {where} ({contents.damage}); {read}"
        stats = contents.statistics
        if stats is not None:
            n_read = sum(sum(len(t) for t, _ in parts) for parts in contents.messages.values())
            head += (f"; missing: the samples after it up to t = "
                     f"{stats.message_end_time * 1e-9:.3f} s "
                     f"({stats.message_count - n_read} of {stats.message_count} messages)")
        else:
            head += "; missing: everything after it (the summary is unreadable too)"
    else:
        head = (f"{path}: the recording is cut at {where} ({contents.damage}: the run was "
                f"killed or the file is truncated); {read}; missing: everything later")
    if STATUS_METADATA not in contents.metadata:
        head += ", and the run's status record"
    return head


def damage(path) -> str | None:
    """What a cut or damaged MCAP lost (as :func:`read_mcap` warns it), or None if whole."""
    contents = scan(path)
    times = [np.concatenate([t for t, _ in contents.messages.get(cid, [])] or
                            [np.zeros(0, np.uint64)])
             for cid, ch in contents.channels.items() if "channels" in ch.metadata]
    time = min(times, key=len) if times else np.zeros(0, np.uint64)
    return _damage_report(path, contents, time.astype(np.float64) * 1e-9)


def _join(parts):
    times = np.concatenate([t for t, _ in parts]) if parts else np.zeros(0, np.uint64)
    arrays = all(isinstance(p, np.ndarray) for _, p in parts)
    if arrays and len({p.shape[1] for _, p in parts}) <= 1:
        payload = np.concatenate([p for _, p in parts]) if parts else None
        return times, payload
    flat = []
    for _, p in parts:
        flat += [row.tobytes() for row in p] if isinstance(p, np.ndarray) else list(p)
    return times, flat


def read_metadata(path) -> dict:
    """Run and status metadata of a recording, JSON decoded."""
    contents = scan(path)
    return _metadata(contents)


def _metadata(contents: _Contents) -> dict:
    run = dict(contents.metadata.get(RUN_METADATA, {}))
    for key in ("versions", "seed", "meta", "bodies", "channels", "units"):
        if key in run:
            run[key] = json.loads(run[key])
    status = contents.metadata.get(STATUS_METADATA)
    run["status"] = status["status"] if status else "interrupted"
    run["message"] = status["message"] if status else TRUNCATED_MESSAGE
    if contents.footer and contents.stopped_at is not None and not contents.data_end:
        run["message"] = ("the recording is damaged: " + contents.damage +
                          f" at byte {contents.stopped_at}")
    if status and "meta" in status:  # the final metadata, given at close
        run["meta"] = json.loads(status["meta"])
    return run


def read_mcap(path) -> RunResult:
    """The numeric channels (and poses) of a recording as a RunResult.

    Parameters
    ----------
    path : path-like
        ``run.mcap``, complete or cut short.

    Returns
    -------
    RunResult
        Channels in recording order as float64 (values stored as float32 come back as
        their float32 values), times to the nanosecond; ``poses`` from ``/tf``; status
        ``interrupted`` when the file has no status record (killed or truncated).

    Warns
    -----
    DamagedRecordingWarning
        If the file is cut or damaged before the end of its data: it names the file, the
        byte where reading stopped and why, and what is missing (from the file's summary
        when it survives: messages and time range; the status record).

    Raises
    ------
    ValueError
        If the file is not MCAP or its numeric topics disagree on the sample times.
    """
    contents = scan(path)
    meta = _metadata(contents)
    channels, units, time = {}, {}, None
    for cid, ch in contents.channels.items():
        if "channels" not in ch.metadata:
            continue
        codec = codec_from_channel(ch.topic, ch.metadata, ch.message_encoding)
        times, payload = _join(contents.messages.get(cid, []))
        if isinstance(payload, np.ndarray) or payload is None:
            values = codec.decode(b"" if payload is None else payload.tobytes(), times.size)
        else:
            values = None
        if values is None:
            values = codec.decode_generic(contents.schemas[ch.schema_id].data,
                                          payload if isinstance(payload, list) else
                                          [row.tobytes() for row in payload])
        if time is None:
            time = times
        n = min(time.size, times.size)
        if not np.array_equal(time[:n], times[:n]):
            raise ValueError(f"{path}: topic {ch.topic!r} has other sample times than the rest")
        time = time[:n]
        channels = {k: v[:n] for k, v in channels.items()}
        for j, name in enumerate(codec.channels):
            channels[name] = values[:n, j]
            units[name] = codec.units[j]
    time = np.zeros(0) if time is None else time.astype(np.float64) * 1e-9
    channels = {k: v[:time.size] for k, v in channels.items()}
    report = _damage_report(path, contents, time)
    if report is not None:
        warnings.warn(report, DamagedRecordingWarning, stacklevel=2)
    order = meta.get("channels") or list(channels)
    ordered = {name: channels[name] for name in order if name in channels}
    ordered.update({k: v for k, v in channels.items() if k not in ordered})
    return RunResult(time, ordered, {k: units[k] for k in ordered}, meta.get("meta", {}),
                     meta["status"], meta["message"], _poses(contents))


def read_poses(path) -> Poses | None:
    """Body poses of a recording (``/tf``), or None."""
    return _poses(scan(path))


def _poses(contents: _Contents) -> Poses | None:
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

    tf = [cid for cid, ch in contents.channels.items() if ch.topic == TF_TOPIC]
    if not tf:
        return None
    channel = contents.channels[tf[0]]
    names = json.loads(channel.metadata.get("bodies", "[]"))
    times, payload = _join(contents.messages.get(tf[0], []))
    messages = ([row.tobytes() for row in payload] if isinstance(payload, np.ndarray)
                else payload or [])
    index = {b: i for i, b in enumerate(names)}
    pos = np.zeros((len(messages), len(names), 3))
    quat = np.zeros((len(messages), len(names), 4))
    for k, data in enumerate(messages):
        for tr in FrameTransforms.FromString(data).transforms:
            i = index.setdefault(tr.child_frame_id, len(index))
            if i >= pos.shape[1]:
                raise ValueError(f"/tf: frame {tr.child_frame_id!r} is not in the body list")
            pos[k, i] = tr.translation.x, tr.translation.y, tr.translation.z
            quat[k, i] = tr.rotation.w, tr.rotation.x, tr.rotation.y, tr.rotation.z
    return Poses(times.astype(np.float64) * 1e-9, tuple(names), pos, quat)
