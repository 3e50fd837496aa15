"""Streaming MCAP writer that takes messages in whole blocks.

The ``mcap`` package's Writer takes one message per call (about 7 us each); a run writes
a million messages a minute of simulated time. This writer takes the records of many
messages as one byte block (built with numpy by the caller), and writes the same file
format: a chunked, compressed data section with message indexes, then the summary
(schemas, channels, statistics, chunk and metadata indexes, summary offsets) and the
footer. Schemas, channels and metadata go into the data section outside chunks as soon as
they are registered, and every chunk is written and flushed to the OS when it is full, so
a killed process leaves a file whose completed chunks any MCAP stream reader can read.
The records themselves are serialized with the ``mcap`` package's record classes.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Metadata,
                          MetadataIndex, Schema, Statistics, SummaryOffset)

MAGIC = b"\x89MCAP0\r\n"
#: Bytes before a message's payload: opcode, length, channel, sequence, log and publish time.
MESSAGE_HEADER = struct.Struct("<BQHIQQ")
#: numpy layout of :data:`MESSAGE_HEADER`.
HEADER_DTYPE = np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"),
                         ("sequence", "<u4"), ("log_time", "<u8"), ("publish_time", "<u8")])
# estimate: 1 MiB is the mcap package's default chunk size, a good compression/latency mix
DEFAULT_CHUNK_SIZE = 1 << 20


def _compressor(name: str):
    if name == "zstd":
        import zstandard

        # measured on the flagship's chunks: level 3 (zstd's default) compressed them in
        # 0.25 s, level 1 in 0.13 s; the fast level -1 in 0.08 s to a file 2 % larger
        # (53.1 MB against 52.0, 21 December 2026)
        return zstandard.ZstdCompressor(level=-1).compress
    if name == "lz4":
        import lz4.frame

        return lz4.frame.compress
    raise ValueError(f"compression: must be 'zstd' or 'lz4', got {name!r}")


class BlockWriter:
    """Chunked MCAP writer fed with blocks of message records.

    Parameters
    ----------
    path : path-like
        File to create (overwritten).
    compression : str
        ``zstd`` or ``lz4``.
    chunk_size : int
        Uncompressed bytes after which a chunk is written [B].
    library : str
        Writer name stored in the header.
    """

    def __init__(self, path, *, compression: str = "zstd", chunk_size: int = DEFAULT_CHUNK_SIZE,
                 library: str = "monorail-sim"):
        self._compress = _compressor(compression)
        self.compression = compression
        self.chunk_size = int(chunk_size)
        self._file = open(Path(path), "wb")
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = {}
        self._t_min, self._t_max, self._n_messages = None, None, 0
        self._pending: list[bytes] = []  # record blocks of the chunk being built
        self._pending_bytes = 0
        self._index: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._closed = False
        self._file.write(MAGIC)
        self._write_record(Header(profile="", library=library))

    # -- records outside chunks -------------------------------------------------------
    def _write_record(self, record) -> tuple[int, int]:
        builder = RecordBuilder()
        record.write(builder)
        data = builder.end()
        offset = self._file.tell()
        self._file.write(data)
        return offset, len(data)

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Write a schema record; returns its id (1, 2, ...)."""
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._write_record(schema)
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str] | None = None) -> int:
        """Write a channel record; returns its id (1, 2, ...)."""
        channel = Channel(id=len(self._channels) + 1, topic=topic,
                          message_encoding=message_encoding, schema_id=schema_id,
                          metadata=dict(metadata or {}))
        self._channels.append(channel)
        self._counts[channel.id] = 0
        self._write_record(channel)
        return channel.id

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Write a metadata record after the chunk in progress."""
        self.flush()
        offset, length = self._write_record(Metadata(name=name, metadata=dict(data)))
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=length, name=name))
        self._file.flush()

    # -- messages ---------------------------------------------------------------------
    def add_block(self, block: bytes, channels: np.ndarray, times: np.ndarray,
                  offsets: np.ndarray) -> None:
        """Append message records to the chunk in progress.

        Parameters
        ----------
        block : bytes
            Complete message records (header and payload), back to back.
        channels, times, offsets : numpy.ndarray
            Per message: channel id, log time [ns] and offset of its record in ``block`` [B].
        """
        if self._closed:
            raise ValueError("the MCAP file is closed")
        if not len(block):
            return
        channels = np.asarray(channels, np.int64)
        times = np.asarray(times, np.uint64)
        offsets = np.asarray(offsets, np.uint64) + np.uint64(self._pending_bytes)
        self._pending.append(block)
        self._pending_bytes += len(block)
        self._index.append((channels, times, offsets))
        if self._pending_bytes >= self.chunk_size:
            self.flush()

    def flush(self) -> None:
        """Write the chunk in progress and flush the file to the OS."""
        if self._pending_bytes:
            self._write_chunk()
        self._file.flush()

    def _write_chunk(self) -> None:
        data = b"".join(self._pending)
        channels = np.concatenate([c for c, _, _ in self._index])
        times = np.concatenate([t for _, t, _ in self._index])
        offsets = np.concatenate([o for _, _, o in self._index])
        self._pending, self._pending_bytes, self._index = [], 0, []
        t0, t1 = int(times.min()), int(times.max())
        compressed = self._compress(data)
        chunk = Chunk(compression=self.compression, data=compressed, message_start_time=t0,
                      message_end_time=t1, uncompressed_crc=zlib.crc32(data),
                      uncompressed_size=len(data))
        chunk_offset, chunk_length = self._write_record(chunk)
        # message indexes: one record per channel, entries in log-time order
        index_start = self._file.tell()
        index_offsets, parts = {}, []
        order = np.lexsort((offsets, times, channels))
        channels, times, offsets = channels[order], times[order], offsets[order]
        bounds = np.flatnonzero(np.diff(channels)) + 1
        position = index_start
        for ch, t, o in zip(np.split(channels, bounds), np.split(times, bounds),
                            np.split(offsets, bounds), strict=True):
            cid = int(ch[0])
            entries = np.column_stack([t, o]).astype("<u8").tobytes()
            record = (struct.pack("<BQHI", Opcode.MESSAGE_INDEX, 6 + len(entries), cid,
                                  len(entries)) + entries)
            index_offsets[cid] = position
            position += len(record)
            parts.append(record)
            self._counts[cid] = self._counts.get(cid, 0) + ch.size
        self._file.write(b"".join(parts))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=t0, message_end_time=t1, chunk_start_offset=chunk_offset,
            chunk_length=chunk_length, message_index_offsets=index_offsets,
            message_index_length=position - index_start, compression=self.compression,
            compressed_size=len(compressed), uncompressed_size=len(data)))
        self._t_min = t0 if self._t_min is None else min(self._t_min, t0)
        self._t_max = t1 if self._t_max is None else max(self._t_max, t1)
        self._n_messages += int(channels.size)

    # -- end --------------------------------------------------------------------------
    def close(self) -> None:
        """Write the last chunk, summary and footer; close the file."""
        if self._closed:
            return
        self.flush()
        self._write_record(DataEnd(data_section_crc=0))
        summary_start = self._file.tell()
        builder = RecordBuilder()
        groups = []

        def group(opcode, records):
            start = builder.count
            for r in records:
                r.write(builder)
            if builder.count > start:
                groups.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + start,
                                            group_length=builder.count - start))

        group(Opcode.SCHEMA, self._schemas)
        group(Opcode.CHANNEL, self._channels)
        group(Opcode.STATISTICS, [Statistics(
            message_count=self._n_messages, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=self._t_min or 0, message_end_time=self._t_max or 0,
            channel_message_counts=dict(self._counts))])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        offsets_start = summary_start + builder.count
        for g in groups:
            g.write(builder)
        summary = builder.end()
        crc = zlib.crc32(summary)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, offsets_start), crc)
        self._file.write(summary)
        self._write_record(Footer(summary_start=summary_start, summary_offset_start=offsets_start,
                                  summary_crc=crc))
        self._file.write(MAGIC)
        self._file.close()
        self._closed = True

    @property
    def pending_bytes(self) -> int:
        """Bytes of message records in the chunk in progress."""
        return self._pending_bytes

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed


def message_records(channel: int, log_times: np.ndarray, payloads: np.ndarray,
                    sequence: np.ndarray | None = None, out: np.ndarray | None = None
                    ) -> np.ndarray:
    """Message records of one channel with fixed-size payloads.

    Parameters
    ----------
    channel : int
        Channel id.
    log_times : numpy.ndarray
        (n,) log (and publish) times [ns].
    payloads : numpy.ndarray
        (n,) structured array of encoded messages, all of one size.
    sequence : numpy.ndarray, optional
        (n,) sequence numbers; default 0.
    out : numpy.ndarray, optional
        (n,) records (fields ``h`` and ``p``) to write into, e.g. a field of a larger
        record: no copy of them.

    Returns
    -------
    numpy.ndarray
        (n,) records; ``.tobytes()`` is the byte block of the n messages.
    """
    n, size = payloads.shape[0], payloads.dtype.itemsize
    if out is None:
        out = np.empty(n, np.dtype([("h", HEADER_DTYPE), ("p", payloads.dtype)]))
    h = out["h"]
    h["op"] = Opcode.MESSAGE
    h["length"] = 22 + size
    h["channel"] = channel
    h["sequence"] = 0 if sequence is None else sequence
    h["log_time"] = log_times
    h["publish_time"] = log_times
    out["p"] = payloads
    return out


def message_record(channel: int, log_time: int, payload: bytes, sequence: int = 0) -> bytes:
    """One message record (header and payload)."""
    return MESSAGE_HEADER.pack(Opcode.MESSAGE, 22 + len(payload), channel, sequence,
                               log_time, log_time) + payload
