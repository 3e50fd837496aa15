"""Numeric channels as MCAP topics: grouping, schemas, codecs.

Channels are grouped into a few topics by name (:func:`topic_of`), one message per topic
and sample, one named field per channel, so Foxglove plots them by field name
(``/vehicle/motion.car_body_lateral``) and Rerun decodes them from the schema.

Two encodings, both with a schema in the file:

- ``cdr`` (default): ROS 2 messages (schema encoding ``ros2msg``, message encoding
  ``cdr``), which Foxglove reads natively and Rerun decodes by reflection. A message is
  the 4-byte CDR header and the values back to back: 4 bytes a value. ROS 2 field names
  are lower case (``bogie_front_run_fl_normal_force``).
- ``protobuf``: a message type per topic built at run time (``descriptor_pb2``), every
  field written (zeros too) so the layout is fixed. Each value carries a 1-2 byte key
  that does not compress between random-looking floats: a minute of 280 channels at
  1 kHz is ~25 % larger than with ``cdr``.

Values are float32, except the stations (``*/station``), float64 because float32 would
round a station of 1 km to 0.06 mm and of 10 km to 1 mm. The channel metadata keeps the
original channel names and units in field order. Messages of one topic all have one
layout, so they are encoded and decoded as numpy structured arrays, not one by one.

Few topics keep files small: every message costs a 31-byte record header and a 16-byte
index entry, so the tires (160 channels) are one topic, not one per quantity.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

#: The bodies whose ``<body>/<motion>`` channels form ``/vehicle/motion``.
VEHICLE_BODIES = ("car_body", "bogie_front", "bogie_rear")
#: Channel groups that hold quantities per element: ``<group>/<element>/<quantity>``.
ELEMENT_GROUPS = {"tire": "/tires", "suspension": "/suspension", "damper": "/dampers"}
#: Topic of channels with a one-word name (``speed``, ``traction_force``).
DRIVE_TOPIC = "/vehicle/drive"
#: Package of the generated message types.
PACKAGE = "monorail_sim"
ENCODINGS = ("cdr", "protobuf")
#: CDR encapsulation header: plain CDR, little endian (OMG DDS-XTypes 7.6.3.1.2).
CDR_LE = b"\x00\x01\x00\x00"

_WIRE_FIXED32, _WIRE_FIXED64 = 5, 1


def is_float64(channel: str) -> bool:
    """Whether a channel is stored as float64 (the stations)."""
    return channel.endswith("/station")


def _ident(text: str) -> str:
    """A protobuf identifier from a channel name part."""
    out = re.sub(r"[^0-9A-Za-z_]", "_", text)
    return f"_{out}" if not out or out[0].isdigit() else out


def _ros2_ident(text: str) -> str:
    """A ROS 2 field name: lower case, starting with a letter."""
    out = re.sub(r"_+", "_", re.sub(r"[^0-9a-z]", "_", text.lower())).strip("_")
    return f"f_{out}" if not out or not out[0].isalpha() else out


def topic_of(channel: str) -> tuple[str, str]:
    """Topic and field name of one channel.

    Parameters
    ----------
    channel : str
        Channel name in the RunResult scheme.

    Returns
    -------
    topic : str
        ``/vehicle/motion`` (``<body>/<motion>``), ``/vehicle/accel``
        (``car_body/accel_<site>/<axis>``), ``/tires``, ``/suspension``, ``/dampers``
        (``<group>/<element>/<quantity>``), ``/vehicle/drive`` (one-word names) or
        ``/<first part>`` (``controller/...``).
    field : str
        Field name, an identifier (``car_body_lateral``, ``bogie_front_run_FL_normal_force``);
        the ``cdr`` codec lower-cases it.
    """
    parts = channel.split("/")
    if len(parts) == 1:
        return DRIVE_TOPIC, _ident(channel)
    head = parts[0]
    if head in VEHICLE_BODIES:
        topic = "/vehicle/motion" if len(parts) == 2 else "/vehicle/accel"
        return topic, _ident("_".join(parts))
    if head in ELEMENT_GROUPS and len(parts) >= 3:
        return ELEMENT_GROUPS[head], _ident("_".join(parts[1:]))
    return "/" + _ident(head), _ident("_".join(parts[1:]))


def message_name(topic: str) -> str:
    """Message type name of a topic (VehicleMotion)."""
    words = re.split(r"[/_]+", topic.strip("/"))
    return "".join(w[:1].upper() + w[1:] for w in words if w) or "Channels"


def _tag(number: int, wire: int) -> bytes:
    """Varint-encoded protobuf field key."""
    key, out = (number << 3) | wire, bytearray()
    while True:
        byte = key & 0x7F
        key >>= 7
        out.append(byte | (0x80 if key else 0))
        if not key:
            return bytes(out)


@dataclass
class TopicCodec:
    """One topic: its channels, schema and fixed message layout.

    Attributes
    ----------
    topic : str
        MCAP topic.
    channels : list of str
        Channel names in field order (cdr: float64 fields first, for alignment).
    fields : list of str
        Field names, in field order.
    units : list of str
        SI unit of each channel.
    columns : numpy.ndarray
        Column of each channel in the recorder's sample rows (int).
    encoding : str
        ``cdr`` or ``protobuf``.
    """

    topic: str
    channels: list[str]
    fields: list[str]
    units: list[str]
    columns: np.ndarray
    encoding: str = "cdr"

    def __post_init__(self) -> None:
        if self.encoding not in ENCODINGS:
            raise ValueError(f"encoding: must be one of {ENCODINGS}, got {self.encoding!r}")
        self.wide = [is_float64(c) for c in self.channels]
        spec = {"names": [], "formats": [], "offsets": []}
        self._keys: list[bytes] = []
        offset = 0
        if self.encoding == "cdr":
            spec["names"].append("k_header")
            spec["formats"].append("V4")
            spec["offsets"].append(0)
            self._keys.append(CDR_LE)
            offset = 4
        for i, f64 in enumerate(self.wide):
            if self.encoding == "protobuf":
                tag = _tag(i + 1, _WIRE_FIXED64 if f64 else _WIRE_FIXED32)
                spec["names"].append(f"k{i}")
                spec["formats"].append(f"V{len(tag)}")
                spec["offsets"].append(offset)
                self._keys.append(tag)
                offset += len(tag)
            spec["names"].append(f"v{i}")
            spec["formats"].append("<f8" if f64 else "<f4")
            spec["offsets"].append(offset)
            offset += 8 if f64 else 4
        spec["itemsize"] = offset
        self.dtype = np.dtype(spec)
        self.size = offset
        self.template = np.zeros(1, self.dtype)
        key_names = [n for n in spec["names"] if n.startswith("k")]
        for name, key in zip(key_names, self._keys, strict=True):
            self.template[name] = np.void(key)
        self._key_names = key_names
        # cdr with the float64 fields first: the same bytes as two blocks of values (one
        # cast each), where a field at a time took 420 assignments a block
        n64 = sum(self.wide)
        self._blocks = None
        if self.encoding == "cdr" and self.wide == [True] * n64 + [False] * (len(self.wide) - n64):
            self._blocks = (np.dtype({"names": ["k_header", "f64", "f32"],
                                      "formats": ["V4", ("<f8", (n64,)),
                                                  ("<f4", (len(self.wide) - n64,))],
                                      "offsets": [0, 4, 4 + 8 * n64], "itemsize": offset}),
                            np.asarray(self.columns[:n64]), np.asarray(self.columns[n64:]))

    @property
    def name(self) -> str:
        """Schema name (monorail_sim/msg/VehicleMotion for cdr)."""
        sep = "/msg/" if self.encoding == "cdr" else "."
        return f"{PACKAGE}{sep}{message_name(self.topic)}"

    @property
    def schema_encoding(self) -> str:
        """MCAP schema encoding (``ros2msg`` or ``protobuf``)."""
        return "ros2msg" if self.encoding == "cdr" else "protobuf"

    def schema(self) -> bytes:
        """The schema: ROS 2 .msg text or a FileDescriptorSet."""
        if self.encoding == "cdr":
            lines = [f"# monorail-sim channels of {self.topic}: field  # channel [unit]"]
            lines += [f"{'float64' if w else 'float32'} {f}  # {c} [{u}]"
                      for f, c, u, w in zip(self.fields, self.channels, self.units, self.wide,
                                            strict=True)]
            return ("\n".join(lines) + "\n").encode()
        fds = descriptor_pb2.FileDescriptorSet()
        fd = fds.file.add()
        fd.name = f"{PACKAGE}/{message_name(self.topic)}.proto"
        fd.package = PACKAGE
        fd.syntax = "proto3"
        msg = fd.message_type.add()
        msg.name = message_name(self.topic)
        for i, (field, f64) in enumerate(zip(self.fields, self.wide, strict=True)):
            fp = msg.field.add()
            fp.name, fp.number = field, i + 1
            fp.type = fp.TYPE_DOUBLE if f64 else fp.TYPE_FLOAT
            fp.label = fp.LABEL_OPTIONAL
        return fds.SerializeToString()

    def metadata(self) -> dict[str, str]:
        """Channel metadata: names, units, float64 channels (JSON)."""
        return {"channels": json.dumps(self.channels), "units": json.dumps(self.units),
                "float64": json.dumps([c for c, w in zip(self.channels, self.wide) if w])}

    def encode(self, rows: np.ndarray) -> np.ndarray:
        """Encoded messages of sample rows.

        Parameters
        ----------
        rows : numpy.ndarray
            (n, n_channels) samples of all recorder channels.

        Returns
        -------
        numpy.ndarray
            (n,) structured array; ``.tobytes()`` of one element is one message.
        """
        if self._blocks is not None:
            dtype, wide, narrow = self._blocks
            out = np.empty(rows.shape[0], dtype)
            out["k_header"] = np.void(CDR_LE)
            out["f64"] = rows[:, wide]
            out["f32"] = rows[:, narrow]
            return out.view(self.dtype)
        out = np.repeat(self.template, rows.shape[0])
        for i, col in enumerate(self.columns):
            out[f"v{i}"] = rows[:, col]
        return out

    def decode(self, payload: bytes, count: int) -> np.ndarray | None:
        """Values of concatenated messages, (count, n_fields).

        Returns None when the bytes do not have this codec's fixed layout (a protobuf
        message from another writer, which :meth:`decode_generic` reads).
        """
        if count == 0:
            return np.zeros((0, len(self.fields)))
        if len(payload) != count * self.size:
            return None
        arr = np.frombuffer(payload, self.dtype, count)
        for name, key in zip(self._key_names, self._keys, strict=True):
            if not np.all(arr[name] == np.void(key)):
                return None
        return np.stack([arr[f"v{i}"].astype(np.float64) for i in range(len(self.fields))], 1)

    def decode_generic(self, schema: bytes, messages: list[bytes]) -> np.ndarray:
        """Values of any valid protobuf messages, via the runtime."""
        if self.encoding != "protobuf":
            raise ValueError(f"{self.topic}: CDR messages of {self.size} bytes expected")
        cls = message_class(self.name, schema)
        out = np.zeros((len(messages), len(self.fields)))
        for k, data in enumerate(messages):
            msg = cls.FromString(data)
            out[k] = [getattr(msg, f) for f in self.fields]
        return out


def message_class(full_name: str, schema: bytes):
    """A protobuf message class built from a FileDescriptorSet."""
    fds = descriptor_pb2.FileDescriptorSet.FromString(schema)
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(full_name))


def build_codecs(channel_names, units, encoding: str = "cdr") -> list[TopicCodec]:
    """Group channels into topics, in order of first appearance.

    Parameters
    ----------
    channel_names : sequence of str
        Channel names, in the column order of the sample rows.
    units : sequence of str
        Their SI units.
    encoding : str
        ``cdr`` or ``protobuf``.

    Raises
    ------
    ValueError
        If names repeat, units and names differ in number, or the encoding is unknown.
    """
    channel_names, units = list(channel_names), list(units)
    if len(channel_names) != len(units):
        raise ValueError(f"{len(channel_names)} channel names but {len(units)} units")
    if len(set(channel_names)) != len(channel_names):
        raise ValueError("channel names must be unique")
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding: must be one of {ENCODINGS}, got {encoding!r}")
    ident = _ros2_ident if encoding == "cdr" else (lambda s: s)
    groups: dict[str, dict] = {}
    for col, (name, unit) in enumerate(zip(channel_names, units, strict=True)):
        topic, field = topic_of(name)
        groups.setdefault(topic, {"items": []})["items"].append((name, ident(field), unit, col))
    out = []
    for topic, g in groups.items():
        items = g["items"]
        if encoding == "cdr":  # float64 first: every field is then aligned to its size
            items = sorted(items, key=lambda i: not is_float64(i[0]))  # stable
        fields, seen = [], set()
        for _, field, _, _ in items:
            base, k = field, 2
            while field in seen:  # sanitising can merge names: keep fields unique
                field, k = f"{base}_{k}", k + 1
            seen.add(field)
            fields.append(field)
        out.append(TopicCodec(topic, [i[0] for i in items], fields, [i[2] for i in items],
                              np.array([i[3] for i in items], int), encoding))
    return out


def codec_from_channel(topic: str, metadata: dict[str, str], message_encoding: str) -> TopicCodec:
    """Rebuild a topic's codec from its MCAP channel record."""
    channels = json.loads(metadata["channels"])
    units = json.loads(metadata["units"])
    rebuilt = {c.topic: c for c in build_codecs(channels, units, message_encoding)}
    if topic not in rebuilt or len(rebuilt) != 1:
        raise ValueError(f"channel {topic!r}: its channel list does not map to this topic")
    codec = rebuilt[topic]
    if codec.channels != channels:
        raise ValueError(f"channel {topic!r}: stored field order differs from the codec's")
    return codec
