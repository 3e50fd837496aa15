"""Foxglove messages of a run: SceneUpdate, FrameTransforms.

Both are protobuf-encoded with Foxglove's own schemas (``foxglove-schemas-protobuf``),
which Foxglove draws in its 3D panel and Rerun decodes (transforms) when it opens the MCAP.
"""

from __future__ import annotations

import functools
import struct

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf.descriptor import FieldDescriptor
from google.protobuf.descriptor_pb2 import FileDescriptorSet

from monorail_sim.record import scene

WORLD_FRAME = "world"
# a cylinder's axis is its z axis; a running tire spins about y: rotate z onto y (-90 deg about x)
_Z_TO_Y = (np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0)


def file_descriptor_set(message_class) -> bytes:
    """Serialized FileDescriptorSet of a message class and its deps."""
    fds, seen = FileDescriptorSet(), set()

    def add(fd):
        for dep in fd.dependencies:
            if dep.name not in seen:
                seen.add(dep.name)
                add(dep)
        fd.CopyToProto(fds.file.add())

    add(message_class.DESCRIPTOR.file)
    return fds.SerializeToString()


def _colour(msg: Color, rgba) -> None:
    msg.r, msg.g, msg.b, msg.a = rgba


def _pose(msg, position=(0.0, 0.0, 0.0), quat=(1.0, 0.0, 0.0, 0.0)) -> None:
    msg.position.x, msg.position.y, msg.position.z = (float(v) for v in position)
    (msg.orientation.w, msg.orientation.x, msg.orientation.y,
     msg.orientation.z) = (float(v) for v in quat)


def scene_update(guideway, shapes: scene.VehicleShapes, body_names) -> SceneUpdate:
    """Beam, centreline and vehicle shapes attached to body frames.

    Parameters
    ----------
    guideway : Guideway
        Its alignment gives the beam with cant, in the world frame.
    shapes : scene.VehicleShapes
        What to draw per body.
    body_names : sequence of str
        Bodies whose frames the poses carry; only these get entities.

    Returns
    -------
    SceneUpdate
        Entities with infinite lifetime (lifetime unset), timestamp 0.
    """
    update = SceneUpdate()
    vertices, _, triangles = scene.beam_mesh(guideway.alignment, shapes.beam_width,
                                             shapes.beam_depth)
    beam = update.entities.add(frame_id=WORLD_FRAME, id="guideway/beam")
    tri = beam.triangles.add()
    _pose(tri.pose)
    _colour(tri.color, scene.COLOURS["beam"])
    for x, y, z in vertices:
        tri.points.add(x=x, y=y, z=z)
    tri.indices.extend(int(i) for i in triangles.ravel())
    line_entity = update.entities.add(frame_id=WORLD_FRAME, id="guideway/centreline")
    line = line_entity.lines.add(type=LinePrimitive.LINE_STRIP, thickness=0.03,
                                 scale_invariant=False)
    _pose(line.pose)
    _colour(line.color, scene.COLOURS["centreline"])
    for x, y, z in scene.centreline(guideway.alignment) + [0.0, 0.0, 0.005]:
        line.points.add(x=x, y=y, z=z)
    for body in body_names:
        entity = update.entities.add(frame_id=body, id=body, frame_locked=True)
        kind = shapes.kind(body)
        for box in shapes.boxes.get(body, []):
            cube = entity.cubes.add()
            _pose(cube.pose, box.centre)
            cube.size.x, cube.size.y, cube.size.z = box.size
            _colour(cube.color, scene.COLOURS["body" if kind == "body" else "bogie"])
        tire = shapes.tires.get(body)
        if tire is not None:
            cyl = entity.cylinders.add(bottom_scale=1.0, top_scale=1.0)
            _pose(cyl.pose, quat=_Z_TO_Y if tire.axis == "y" else (1.0, 0.0, 0.0, 0.0))
            cyl.size.x = cyl.size.y = 2 * tire.radius
            cyl.size.z = tire.width
            _colour(cyl.color, scene.COLOURS["tire"])
    return update


def frame_transforms(body_names, t_ns: int, pos: np.ndarray, quat: np.ndarray) -> bytes:
    """Encoded FrameTransforms of all bodies at one time.

    Written on the wire directly (the field numbers checked against Foxglove's schema at
    import): building the message field by field took 56 us a pose of 23 bodies, a third
    of the MCAP writer's time. Every double is written, zeros too, which protobuf readers
    take as the same message (``tests/test_record.py`` decodes it against the message
    built with the protobuf API).

    Parameters
    ----------
    body_names : sequence of str
        Child frame names.
    t_ns : int
        Time [ns], >= 0.
    pos, quat : numpy.ndarray
        (n_bodies, 3) world positions [m] and (n_bodies, 4) quaternions (w, x, y, z).
    """
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    stamp = (b"\x08" + _varint(sec) if sec else b"") + (b"\x10" + _varint(nsec) if nsec else b"")
    stamp = b"\x0a" + _varint(len(stamp)) + stamp
    out, fixed = [], len(stamp) + _POSE.size
    for head, p, q in zip(_frame_heads(tuple(body_names)), pos.tolist(), quat.tolist(),
                          strict=True):
        out += (b"\x0a", _varint(fixed + len(head)), stamp, head,
                _POSE.pack(0x22, 27, 0x09, p[0], 0x11, p[1], 0x19, p[2], 0x2A, 36, 0x09, q[1],
                           0x11, q[2], 0x19, q[3], 0x21, q[0]))
    return b"".join(out)


# translation (field 4: x, y, z) and rotation (field 5: x, y, z, w), every double tagged
_POSE = struct.Struct("<BBBdBdBdBBBdBdBdBd")


@functools.lru_cache(maxsize=4096)  # lengths, seconds and the poses' nanoseconds repeat
def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        byte, n = n & 0x7F, n >> 7
        if n:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


@functools.cache
def _frame_heads(body_names: tuple[str, ...]) -> tuple[bytes, ...]:
    """parent_frame_id (field 2) and child_frame_id (field 3) of each body's transform."""
    parent = WORLD_FRAME.encode()
    return tuple(b"\x12" + _varint(len(parent)) + parent + b"\x1a" + _varint(len(c)) + c
                 for c in (b.encode() for b in body_names))


def _check_wire_layout() -> None:
    """The field numbers and types frame_transforms writes, against the schema."""
    def fields(descriptor):
        return {f.name: (f.number, f.type) for f in descriptor.fields}

    d, t = FieldDescriptor.TYPE_DOUBLE, FrameTransforms.DESCRIPTOR.fields_by_name["transforms"]
    tr = t.message_type
    expected = {
        FrameTransforms.DESCRIPTOR: {"transforms": (1, FieldDescriptor.TYPE_MESSAGE)},
        tr: {"timestamp": (1, FieldDescriptor.TYPE_MESSAGE),
             "parent_frame_id": (2, FieldDescriptor.TYPE_STRING),
             "child_frame_id": (3, FieldDescriptor.TYPE_STRING),
             "translation": (4, FieldDescriptor.TYPE_MESSAGE),
             "rotation": (5, FieldDescriptor.TYPE_MESSAGE)},
        tr.fields_by_name["timestamp"].message_type: {"seconds": (1, FieldDescriptor.TYPE_INT64),
                                                      "nanos": (2, FieldDescriptor.TYPE_INT32)},
        tr.fields_by_name["translation"].message_type: {"x": (1, d), "y": (2, d), "z": (3, d)},
        tr.fields_by_name["rotation"].message_type: {"x": (1, d), "y": (2, d), "z": (3, d),
                                                     "w": (4, d)},
    }
    for descriptor, want in expected.items():
        if fields(descriptor) != want:
            raise RuntimeError(f"foxglove schema {descriptor.full_name} has fields "
                               f"{fields(descriptor)}, frame_transforms writes {want}")


_check_wire_layout()
