"""Tests of monorail_sim.record: MCAP and Rerun recordings of a run.

A synthetic run (known sinusoids, a vehicle moving along a straight + clothoid + circle
route) is written, read back and checked against the values it was made of.
"""

from __future__ import annotations

import ctypes.util
import re
import shutil
import subprocess
from pathlib import Path
from types import SimpleNamespace as NS

import numpy as np
import pytest

from monorail_sim.record import (McapRecorder, open_recorders, read_mcap,
                                 read_metadata, read_poses, view, write_result)
from monorail_sim.record import scene, topics
from monorail_sim.result import Poses, RunResult
from monorail_sim.track.alignment import Alignment
from monorail_sim.track.guideway import Guideway
from monorail_sim.vehicle import layout, names
from monorail_sim.vehicle.params import load_params

RATE = 1000.0  # sample rate of the synthetic run [Hz]
POSE_RATE = 50.0  # pose rate [Hz]
SPEED = 12.0  # [m/s]
RERUN = shutil.which("rerun")
needs_rerun = pytest.mark.skipif(RERUN is None, reason="the rerun CLI is not installed")
# Mesa's software Vulkan driver (lavapipe) and the Vulkan loader: what a headless screenshot
# renders with on a machine without a GPU (Debian mesa-vulkan-drivers, libvulkan1)
MESA = (any(Path(d).glob("lvp_icd*.json") for d in ("/usr/share/vulkan/icd.d",
                                                      "/etc/vulkan/icd.d"))
        and ctypes.util.find_library("vulkan") is not None)
needs_mesa = pytest.mark.skipif(
    not MESA, reason="Mesa's software Vulkan renderer is not installed (Debian/Ubuntu: "
    "apt-get install mesa-vulkan-drivers libvulkan1, as .ci/run does)")

#: channel -> (unit, amplitude, frequency [Hz], offset): value = offset + a sin(2 pi f t)
SINES = {
    "car_body/station": ("m", 0.0, 0.0, 0.0),  # replaced by 10 m + SPEED t
    "car_body/lateral": ("m", 0.01, 0.5, 0.0),
    "bogie_front/lateral": ("m", 0.004, 1.1, 0.0),
    "bogie_rear/lateral": ("m", 0.004, 1.3, 0.0),
    "car_body/roll": ("rad", 0.01, 0.7, 0.0),
    "car_body/accel_centre/track_y": ("m/s^2", 0.3, 2.0, 0.0),
    "car_body/accel_centre/track_z": ("m/s^2", 0.2, 3.0, 9.81),
    "tire/bogie_front/run_FL/normal_force": ("N", 3000.0, 1.7, 32000.0),
    "tire/bogie_front/guide_FL/normal_force": ("N", 4000.0, 0.9, 9750.0),
    "tire/bogie_front/guide_FL/contact": ("-", 0.0, 0.0, 1.0),
    "damper/mr_front_lateral/voltage": ("V", 2.0, 0.3, 2.0),
    "damper/mr_front_lateral/force": ("N", 800.0, 0.8, 0.0),
    "speed": ("m/s", 0.0, 0.0, SPEED),
}


def make_guideway(circle: float = 60.0) -> Guideway:
    """Straight 40 m, clothoid 20 m, right-hand circle R = 80 m, 8 % cant, ``circle`` m."""
    segments = [NS(type="straight", length=40.0), NS(type="transition", length=20.0),
                NS(type="circular", length=circle, radius=80.0, cant=0.08, hand="right")]
    return Guideway(Alignment.from_segments(segments), None)


def vehicle_poses(alignment, time: np.ndarray) -> Poses:
    """Car body, bogies and wheels riding the canted track frame at SPEED."""
    p = load_params()
    bodies = names.body_names()
    roots, wheels = layout.root_positions(p), layout.wheels(p)
    pos = np.zeros((time.size, len(bodies), 3))
    quat = np.zeros((time.size, len(bodies), 4))
    for body, dx in ((names.CAR_BODY, 0.0), ("bogie_front", p.geometry.Lx1),
                     ("bogie_rear", -p.geometry.Lx2)):
        s = 10.0 + SPEED * time + dx
        origin, rot = alignment.frame(s)
        st = alignment.evaluate(s)
        yaw = np.stack([np.cos(st.heading / 2), 0 * s, 0 * s, np.sin(st.heading / 2)], -1)
        roll = np.stack([np.cos(st.cant / 2), np.sin(st.cant / 2), 0 * s, 0 * s], -1)
        i = bodies.index(body)
        pos[:, i] = origin + rot[:, :, 2] * roots[body][2]
        quat[:, i] = scene.quat_mul(yaw, roll)
        if body != names.CAR_BODY:
            for w in wheels:
                j = bodies.index(names.wheel(body, w.tire))
                pos[:, j] = pos[:, i] + np.einsum("nij,j->ni", rot, w.centre)
                quat[:, j] = quat[:, i]
    return Poses(time, tuple(bodies), pos, quat)


def make_result(duration: float = 3.0, guideway: Guideway | None = None) -> RunResult:
    """Synthetic run: the sinusoids of SINES at RATE, poses at POSE_RATE on ``guideway``."""
    n = int(round(duration * RATE))
    t = np.arange(n + 1) / RATE
    channels = {}
    for name, (_, a, f, c) in SINES.items():
        channels[name] = c + a * np.sin(2 * np.pi * f * t)
    channels["car_body/station"] = 10.0 + SPEED * t
    lost = (t > 1.0) & (t < 1.5)  # the guide tire leaves the beam for half a second
    channels["tire/bogie_front/guide_FL/normal_force"][lost] = 0.0
    channels["tire/bogie_front/guide_FL/contact"][lost] = 0.0
    pose_t = np.arange(int(round(duration * POSE_RATE)) + 1) / POSE_RATE
    meta = {"scenario": "synthetic", "model": "full", "controller": "passive", "seed": 7}
    return RunResult(t, channels, {k: v[0] for k, v in SINES.items()}, meta, "complete", "",
                     vehicle_poses((guideway or make_guideway()).alignment, pose_t))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> tuple[Path, RunResult]:
    """A run folder with run.mcap (CDR numeric topics) and run.rrd of the synthetic run."""
    folder = tmp_path_factory.mktemp("run")
    result = make_result()
    write_result(result, folder, guideway=make_guideway(), scenario_text="name: synthetic\n",
                 params_text="", versions={"monorail-sim": "test"})
    return folder, result


@pytest.fixture(scope="module")
def protobuf_dir(tmp_path_factory) -> tuple[Path, RunResult]:
    """The synthetic run's run.mcap with protobuf numeric topics."""
    folder = tmp_path_factory.mktemp("run_protobuf")
    result = make_result()
    write_result(result, folder, guideway=make_guideway(), versions={}, rerun=False,
                 numeric_encoding="protobuf")
    return folder, result


def expected(name: str, values: np.ndarray) -> np.ndarray:
    """What the MCAP stores: float64 for stations, float32 otherwise."""
    return values if topics.is_float64(name) else values.astype(np.float32).astype(np.float64)


# -- MCAP ----------------------------------------------------------------------------
def test_topic_of_groups_channels_by_name():
    assert topics.topic_of("car_body/lateral") == ("/vehicle/motion", "car_body_lateral")
    assert topics.topic_of("car_body/accel_front/track_y") == ("/vehicle/accel",
                                                               "car_body_accel_front_track_y")
    assert topics.topic_of("tire/bogie_front/run_FL/normal_force") == (
        "/tires", "bogie_front_run_FL_normal_force")
    assert topics.topic_of("suspension/bogie_rear/air_spring_L/force_z") == (
        "/suspension", "bogie_rear_air_spring_L_force_z")
    assert topics.topic_of("damper/mr_front_lateral/voltage") == ("/dampers",
                                                                  "mr_front_lateral_voltage")
    assert topics.topic_of("speed") == ("/vehicle/drive", "speed")
    assert topics.topic_of("controller/force_demand/front") == ("/controller",
                                                                "force_demand_front")


def test_cdr_field_names_are_valid_ros2_names():
    """Foxglove's ros2msg parser takes field names matching ^[a-z](_?[a-z0-9]+)*$ only."""
    import re

    chans = ["car_body/accel_front/track_y", "tire/bogie_front/run_FL/normal_force",
             "suspension/bogie_rear/air_spring_L/force_z", "damper/mr_front_vertical_R/voltage",
             "controller/3rd__term", "speed"]
    codecs = topics.build_codecs(chans, ["-"] * len(chans), "cdr")
    fields = [f for c in codecs for f in c.fields]
    assert "bogie_front_run_fl_normal_force" in fields
    assert all(re.fullmatch(r"[a-z](?:_?[a-z0-9]+)*", f) for f in fields), fields
    schema = next(c for c in codecs if c.topic == "/tires").schema().decode()
    line = "float32 bogie_front_run_fl_normal_force  # tire/bogie_front/run_FL/normal_force [-]"
    assert line in schema.splitlines()


@pytest.mark.parametrize("which", ["run_dir", "protobuf_dir"])
def test_mcap_round_trip_equals_the_result(which, request):
    folder, result = request.getfixturevalue(which)
    back = read_mcap(folder / "run.mcap")
    assert back.names == result.names
    assert back.units == result.units
    assert back.meta == result.meta
    assert (back.status, back.message) == ("complete", "")
    np.testing.assert_allclose(back.time, result.time, rtol=0, atol=1e-9)  # ns log times
    for name in result.names:
        np.testing.assert_array_equal(back[name], expected(name, result[name]), err_msg=name)
    # the float32 rounding is real: the lateral channel differs from its float64 value
    assert not np.array_equal(back["car_body/lateral"], result["car_body/lateral"])
    poses = read_poses(folder / "run.mcap")
    assert poses.names == result.poses.names
    np.testing.assert_allclose(poses.time, result.poses.time, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(poses.pos, result.poses.pos)  # protobuf doubles
    np.testing.assert_array_equal(poses.quat, result.poses.quat)
    assert back.poses is not None and back.poses.pos.shape == (151, 23, 3)


def test_mcap_message_counts_match_the_rates(run_dir):
    from mcap.reader import make_reader

    folder, _ = run_dir
    with open(folder / "run.mcap", "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        counts = {ch.topic: summary.statistics.channel_message_counts[cid]
                  for cid, ch in summary.channels.items()}
        indexed = sum(1 for _ in reader.iter_messages(topics=["/tf"]))
        compressions = {c.compression for c in summary.chunk_indexes}
    n_samples = 3 * 1000 + 1  # 3 s at 1 kHz, both ends
    n_poses = 3 * 50 + 1  # 3 s at 50 Hz
    numeric = {t for t in counts if t not in ("/tf", "/scene")}
    assert numeric == {"/vehicle/motion", "/vehicle/accel", "/tires", "/dampers",
                       "/vehicle/drive"}
    assert all(counts[t] == n_samples for t in numeric)
    assert counts["/tf"] == n_poses == indexed
    assert counts["/scene"] == 1
    assert compressions == {"zstd"}
    assert len(summary.chunk_indexes) > 1


def test_mcap_decodes_with_the_protobuf_runtime(run_dir, protobuf_dir):
    """Foxglove's way: the schema in the file decodes every field by name."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    folder, result = protobuf_dir
    with open(folder / "run.mcap", "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        motion = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/vehicle/motion"])]
        tires = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/tires"])]
    k = 1234
    assert motion[k].car_body_lateral == np.float32(result["car_body/lateral"][k])
    assert motion[k].car_body_station == result["car_body/station"][k]
    assert tires[k].bogie_front_guide_FL_contact == result["tire/bogie_front/guide_FL/contact"][k]
    folder, result = run_dir
    with open(folder / "run.mcap", "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        (_, _, _, update), = list(reader.iter_decoded_messages(topics=["/scene"]))
        frames = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/tf"])]
    ids = {e.id for e in update.entities}
    assert {"guideway/beam", "guideway/centreline"} | set(names.body_names()) <= ids
    beam = next(e for e in update.entities if e.id == "guideway/beam").triangles[0]
    n_sections = scene.stations(make_guideway().alignment).size
    assert n_sections == 121  # 120 m in 1 m steps, both ends
    assert len(beam.indices) == 3 * 8 * (n_sections - 1)  # 4 faces x 2 triangles per step
    assert len(beam.points) == 8 * n_sections
    wheel = next(e for e in update.entities if e.id == "bogie_front/run_FL")
    assert wheel.frame_id == "bogie_front/run_FL" and wheel.frame_locked
    assert wheel.cylinders[0].size.x == pytest.approx(2 * 0.503)  # running-tire diameter
    tf = frames[10].transforms
    assert [t.child_frame_id for t in tf] == names.body_names()
    assert {t.parent_frame_id for t in tf} == {"world"}
    assert tf[0].translation.x == result.poses.pos[10, 0, 0]


@pytest.mark.parametrize("t_ns", [0, 7, 999_999_999, 1_000_000_000, 123_456_789_012])
def test_frame_transforms_on_the_wire_decode_as_the_protobuf_message(t_ns):
    """The hand-written wire bytes decode to the message the protobuf API builds, zeros,
    negative zeros and whole seconds included."""
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

    from monorail_sim.record import foxglove_scene

    bodies = names.body_names()
    rng = np.random.default_rng(3)
    pos, quat = rng.normal(size=(len(bodies), 3)), rng.normal(size=(len(bodies), 4))
    pos[0], quat[1, 2] = 0.0, -0.0
    want = FrameTransforms()
    sec, nsec = divmod(t_ns, 1_000_000_000)
    for body, p, q in zip(bodies, pos.tolist(), quat.tolist()):
        tr = want.transforms.add(parent_frame_id="world", child_frame_id=body)
        tr.timestamp.seconds, tr.timestamp.nanos = sec, nsec
        tr.translation.x, tr.translation.y, tr.translation.z = p
        tr.rotation.w, tr.rotation.x, tr.rotation.y, tr.rotation.z = q
    got = FrameTransforms.FromString(foxglove_scene.frame_transforms(bodies, t_ns, pos, quat))
    assert got == want
    assert [t.rotation.z for t in got.transforms] == quat[:, 3].tolist()


def test_read_mcap_decodes_protobuf_from_another_writer(tmp_path):
    """Messages the protobuf runtime wrote (zeros left out) decode through the schema."""
    from mcap.writer import Writer

    chans = ["car_body/lateral", "car_body/station"]
    codec, = topics.build_codecs(chans, ["m", "m"], "protobuf")
    cls = topics.message_class(codec.name, codec.schema())
    with open(tmp_path / "other.mcap", "wb") as fh:
        w = Writer(fh)
        w.start()
        sid = w.register_schema(codec.name, "protobuf", codec.schema())
        cid = w.register_channel(codec.topic, "protobuf", sid, codec.metadata())
        for k, (lat, st) in enumerate([(0.0, 5.0), (0.25, 0.0), (-0.5, 7.5)]):
            msg = cls(car_body_lateral=lat, car_body_station=st)
            w.add_message(cid, k * 1_000_000, msg.SerializeToString(), k * 1_000_000)
        w.finish()
    back = read_mcap(tmp_path / "other.mcap")
    np.testing.assert_array_equal(back.time, [0.0, 1e-3, 2e-3])
    np.testing.assert_array_equal(back["car_body/lateral"], [0.0, 0.25, -0.5])
    np.testing.assert_array_equal(back["car_body/station"], [5.0, 0.0, 7.5])


def test_beam_mesh_follows_the_cant():
    """In the circle (cant 8 %) the beam's left top edge is raised by h sin(theta)."""
    g = make_guideway()
    vertices, normals, triangles = scene.beam_mesh(g.alignment, 0.85, 1.5)
    s = scene.stations(g.alignment)
    k = int(np.searchsorted(s, 100.0))  # station 100 m: inside the circle
    top_left = vertices.reshape(-1, 8, 3)[k, 1]
    theta = np.arctan(0.08)  # right-hand curve: positive cant raises the left side
    assert top_left[2] == pytest.approx(0.425 * np.sin(theta), abs=1e-12)
    assert normals.reshape(-1, 8, 3)[k, 0] @ [0, 0, 1] == pytest.approx(np.cos(theta))
    assert triangles.max() == vertices.shape[0] - 1


def test_mcap_metadata_holds_the_inputs(run_dir):
    folder, _ = run_dir
    meta = read_metadata(folder / "run.mcap")
    assert meta["scenario"] == "name: synthetic\n"
    assert meta["params"] == ""
    assert meta["versions"] == {"monorail-sim": "test"}
    assert meta["seed"] == 7
    assert meta["meta"]["controller"] == "passive"
    assert meta["status"] == "complete"


def test_truncated_mcap_keeps_the_flushed_chunks(tmp_path):
    """A file cut at 60 % of its bytes (SIGKILL) gives back every completed chunk."""
    result = make_result(duration=6.0)
    path = tmp_path / "run.mcap"
    names_ = result.names
    data = np.stack([result[n] for n in names_], 1)
    rec = McapRecorder(path, meta=result.meta, channel_names=names_,
                       units=[result.units[n] for n in names_], body_names=list(result.poses.names),
                       guideway=make_guideway(), versions={})
    progress = []  # (file size, samples readable) after each flush interval
    for a in np.arange(0.0, 6.0 + 1e-9, 0.5):
        rows = (result.time >= a) & (result.time < a + 0.5)
        rec.write_samples(result.time[rows], data[rows])
        sel = (result.poses.time >= a) & (result.poses.time < a + 0.5)
        rec.write_poses(result.poses.time[sel], result.poses.pos[sel], result.poses.quat[sel])
        copy = tmp_path / "copy.mcap"
        shutil.copyfile(path, copy)
        progress.append((copy.stat().st_size, read_mcap(copy).time.size))
    rec.close("complete")
    total = path.stat().st_size
    cut = int(0.6 * total)
    (tmp_path / "cut.mcap").write_bytes(path.read_bytes()[:cut])
    back = read_mcap(tmp_path / "cut.mcap")
    flushed = max(n for size, n in progress if size <= cut)
    assert flushed > 0
    assert back.time.size >= flushed
    assert back.time.size < result.time.size  # the cut lost the tail
    assert back.status == "interrupted"
    for name in names_:
        np.testing.assert_array_equal(back[name], expected(name, result[name][:back.time.size]))
    assert back.poses.time.size > 0
    np.testing.assert_array_equal(back.poses.pos, result.poses.pos[:back.poses.time.size])


def test_recorder_rejects_bad_input(tmp_path):
    result = make_result(duration=0.2)
    rec = McapRecorder(tmp_path / "x.mcap", meta={}, channel_names=result.names,
                       units=[result.units[n] for n in result.names], body_names=[],
                       guideway=make_guideway(), versions={})
    with pytest.raises(ValueError, match="data shape"):
        rec.write_samples(result.time, np.zeros((result.time.size, 2)))
    with pytest.raises(ValueError, match=">= 0 s"):
        rec.write_samples([-1.0], np.zeros((1, len(result.names))))
    rec.write_samples([0.5], np.zeros((1, len(result.names))))
    with pytest.raises(ValueError, match="must not decrease"):
        rec.write_samples([0.4], np.zeros((1, len(result.names))))
    with pytest.raises(ValueError, match="status"):
        rec.close("finished")
    rec.close("interrupted", "stopped by the test")
    assert read_mcap(tmp_path / "x.mcap").message == "stopped by the test"


# -- Rerun ---------------------------------------------------------------------------
def _entity_paths(rrd: Path) -> set[str]:
    from rerun.chunk import RrdReader

    return {c.entity_path for c in RrdReader(rrd).stream()}


@needs_rerun
def test_rrd_verifies_and_holds_the_scene(run_dir):
    folder, _ = run_dir
    proc = subprocess.run([RERUN, "rrd", "verify", str(folder / "run.rrd")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    paths = _entity_paths(folder / "run.rrd")
    run = "/world/passive/vehicle"
    assert {"/world/guideway/beam", "/world/guideway/centreline", "/world/passive/path",
            f"{run}/car_body", f"{run}/bogie_front", f"{run}/bogie_rear/stab_R",
            f"{run}/bogie_front/run_FL", f"{run}/bogie_front/tire_forces",
            f"{run}/bogie_front/lost_contact", "/plots/lateral/passive", "/plots/roll/passive",
            "/plots/accel/track_y/passive", "/plots/damper/voltage/passive",
            "/plots/damper/force/passive", "/plots/tire/normal_force/passive"} <= paths


def test_rrd_highlights_the_lost_contact(run_dir):
    """The guide tire off the beam for 1 s < t < 1.5 s turns magenta, sampled at 50 Hz."""
    from rerun.chunk import RrdReader

    folder, _ = run_dir
    rows = []
    for c in RrdReader(folder / "run.rrd").stream():
        if c.entity_path.endswith("/bogie_front/guide_FL") and not c.is_static:
            rb = c.to_record_batch()
            times = [t.total_seconds() for t in rb.column("time").to_pylist()]
            rows += list(zip(times, rb.column("Cylinders3D:colors").to_pylist(), strict=True))
    magenta = 0xFF00FFFF  # LOST_COLOUR as RGBA u32
    assert [t for t, _ in rows] == pytest.approx([0.0, 1.02, 1.5])  # first 50 Hz sample after 1 s
    assert [c[0] == magenta for _, c in rows] == [False, True, False]


@needs_rerun
def test_rerun_converts_the_mcap_transforms(run_dir, tmp_path):
    """`rerun mcap convert` decodes /tf (foxglove.FrameTransforms) to Transform3D."""
    from rerun.chunk import RrdReader

    folder, result = run_dir
    out = tmp_path / "converted.rrd"
    proc = subprocess.run([RERUN, "mcap", "convert", str(folder / "run.mcap"), "-o", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    chunks = list(RrdReader(out).stream())
    tf = [c for c in chunks if c.entity_path == "/tf"
          and "Transform3D:child_frame" in c.to_record_batch().schema.names]
    assert tf
    children = set()
    for c in tf:
        column = c.to_record_batch().column("Transform3D:child_frame").to_pylist()
        children |= {v for row in column for v in (row or [])}
    assert children == set(names.body_names())
    # the CDR numeric topics decode by reflection of their ros2msg schemas
    motion = [c.to_record_batch() for c in chunks if c.entity_path == "/vehicle/motion"]
    column = "monorail_sim.msg.VehicleMotion:message"
    rows = [r[0] for rb in motion if column in rb.schema.names
            for r in rb.column(column).to_pylist()]
    assert len(rows) == 3001
    k = 1234
    assert rows[k]["car_body_lateral"] == np.float32(result["car_body/lateral"][k])
    assert rows[k]["car_body_station"] == result["car_body/station"][k]
    assert {"/tires", "/dampers"} <= {c.entity_path for c in chunks}


def _stream_rrd(path: Path, result: RunResult, guideway: Guideway, *, compact: bool):
    """Write a result to a .rrd as a run streams it (0.5 s blocks); its recorder."""
    from monorail_sim.record import RerunRecorder

    chans = result.names
    data = np.stack([result[n] for n in chans], 1)
    rec = RerunRecorder(path, meta=result.meta, channel_names=chans,
                        units=[result.units[n] for n in chans],
                        body_names=list(result.poses.names), guideway=guideway, versions={},
                        recording_id="run", compact=compact)
    for a in np.arange(0.0, result.time[-1] + 1e-9, 0.5):
        rows = (result.time >= a) & (result.time < a + 0.5)
        rec.write_samples(result.time[rows], data[rows])
        sel = (result.poses.time >= a) & (result.poses.time < a + 0.5)
        rec.write_poses(result.poses.time[sel], result.poses.pos[sel], result.poses.quat[sel])
    rec.close("complete")
    return rec


def _rows(rrd: Path) -> dict:
    """Every row of a .rrd's recording: (entity, row id) -> its non-null columns."""
    from rerun.chunk import RrdReader

    out = {}
    for c in RrdReader(rrd).stream():
        columns = c.to_record_batch().to_pydict()
        ids = columns.pop("rerun.controls.RowId")
        for k, row in enumerate(ids):
            out[c.entity_path, row] = {n: v[k] for n, v in columns.items() if v[k] is not None}
    return out


@pytest.fixture(scope="module")
def long_rrds(tmp_path_factory) -> tuple[Path, Path]:
    """A 20 s synthetic run's .rrd as streamed and the same file compacted."""
    from monorail_sim.record.rerun_writer import compact

    folder = tmp_path_factory.mktemp("long")
    route = make_guideway(circle=220.0)  # 280 m: 20 s at SPEED from station 10 m
    rec = _stream_rrd(folder / "streamed.rrd", make_result(20.0, route), route, compact=False)
    compacted = folder / "run.rrd"
    shutil.copyfile(rec.path, compacted)
    compact(compacted, recording_id=rec.recording_id, default_blueprint=rec.blueprint)
    return rec.path, compacted


def test_rrd_of_a_20_s_run_has_one_chunk_per_entity(long_rrds):
    """Closing the file merges each entity's chunks: the count meets its lower bound.

    The bound: a chunk holds one entity, so a recording has at least one temporal chunk
    per entity with data over time, and more only where an entity's data outgrows rerun's
    object-store chunk (2 MiB, 65536 rows); here the largest, 20 s of the plots at 200 Hz,
    is 4001 rows and well under 1 MiB, so the bound is the number of such entities.
    As streamed, each entity has a chunk every 2 s send (and the tire colours one per
    contact change), ten times as many.
    """
    from rerun.chunk import RrdReader

    streamed, compacted = long_rrds
    counts = {}
    for name, rrd in (("streamed", streamed), ("compacted", compacted)):
        temporal = [c for c in RrdReader(rrd).stream() if not c.is_static]
        counts[name] = len(temporal)
        assert max(c.num_rows for c in temporal) < 65536
        bound = len({c.entity_path for c in temporal})
    print(f"\ntemporal chunks of 20 s: {counts}, lower bound {bound}")
    assert bound >= 10  # plots, bodies, tire forces, lost contacts, path, a tire's colour
    assert counts["streamed"] >= 8 * bound
    assert bound <= counts["compacted"] <= 1.1 * bound


def test_compacting_keeps_every_row(long_rrds):
    """Same entities, row ids, times and values; the layout and properties stay."""
    from rerun.chunk import RrdReader

    streamed, compacted = long_rrds
    before, after = _rows(streamed), _rows(compacted)
    assert after.keys() == before.keys()
    assert after == before
    assert len({e for e, _ in before}) > 20
    assert "/__properties" in {e for e, _ in after}  # the recording's name and start time
    assert len(RrdReader(compacted).blueprints()) == 1  # the default layout


def _rrd_stats_chunks(rrd: Path) -> tuple[int, int]:
    """``rerun rrd stats``' lower bound and effective count of the chunks over time."""
    stats = subprocess.run([RERUN, "rrd", "stats", str(rrd)], capture_output=True, text=True,
                           check=True).stdout
    figures = [re.search(rf"{key}:\s*([\d ]+) chunks", stats)
               for key in ("theoretical lower bound", "effective")]
    assert all(figures), stats[-2000:]
    return tuple(int(m[1].replace(" ", "")) for m in figures)


@needs_rerun
def test_rrd_stats_finds_the_compacted_file_at_its_lower_bound(long_rrds):
    """rerun's own check (``rerun rrd stats``) agrees with the count above."""
    from rerun.chunk import RrdReader

    streamed, compacted = long_rrds
    temporal = {c.entity_path for c in RrdReader(compacted).stream() if not c.is_static}
    bound, effective = _rrd_stats_chunks(compacted)
    assert bound == len(temporal)
    assert bound <= effective <= 1.1 * bound
    assert _rrd_stats_chunks(streamed)[1] >= 8 * bound


@needs_rerun
@needs_mesa
def test_screenshot_of_a_20_s_run_shows_the_scene_and_the_plots(long_rrds, tmp_path):
    """The headless viewer's picture (Mesa's software Vulkan) has the 3D scene and lines."""
    from PIL import Image

    _, compacted = long_rrds
    png = view([compacted], screenshot=tmp_path / "shot.png", timeout=90.0)
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    h, w, _ = image.shape
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 1000
    view3d = image[int(0.05 * h):int(0.7 * h), :int(0.55 * w)]  # the vehicle view
    bright = view3d.mean(axis=2) > 100  # beam, car body, path; the background is dark
    assert bright.mean() > 0.02, f"only {bright.mean():.1%} of the 3D view is lit"
    # the plots' series are coloured lines on grey: a plot without its data has none
    coloured = _coloured_share_of_the_plots(png)
    assert coloured > 0.01, f"only {coloured:.2%} of the plots is coloured"


def _coloured_share_of_the_plots(png: Path) -> float:
    """Share of the plot column's pixels that are coloured (series lines; axes are grey)."""
    from PIL import Image

    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    h, w, _ = image.shape
    plots = image[int(0.05 * h):int(0.95 * h), int(0.62 * w):]
    return float(((plots.max(axis=2) - plots.min(axis=2)) > 80).mean())


@pytest.mark.slow
@needs_rerun
@needs_mesa
def test_the_flagship_run_is_compact_and_its_screenshot_shows_the_plots(root, tmp_path):
    """The README's commands on the 37 s flagship run: lower-bound chunks, a loaded picture."""
    import sys

    out, png = tmp_path / "r200", tmp_path / "r200.png"
    cli = [sys.executable, "-m", "monorail_sim.cli"]
    subprocess.run(cli + ["run", str(root / "scenarios" / "thesis_sec6_1_r200_blf.yaml"),
                          "--out", str(out), "--quiet"], check=True, capture_output=True)
    bound, effective = _rrd_stats_chunks(out / "run.rrd")
    assert bound <= effective <= 1.1 * bound
    subprocess.run(cli + ["view", str(out), "--screenshot", str(png)], check=True,
                   capture_output=True)
    assert _coloured_share_of_the_plots(png) > 0.01


@needs_rerun
def test_runs_overlay_under_their_controller_names(tmp_path):
    """Two controllers' runs merge into one recording; a killed run's cut .rrd is read too."""
    from monorail_sim.record.view import load_runs, merge_runs

    folders = []
    for controller in ("passive", "blf"):
        result = make_result(duration=1.0)
        result.meta["controller"] = controller
        folders.append(write_result(result, tmp_path / controller, guideway=make_guideway(),
                                    versions={}, mcap=False))
    rrd = folders[1] / "run.rrd"
    rrd.write_bytes(rrd.read_bytes()[:int(0.8 * rrd.stat().st_size)])  # killed: no footer
    cut = subprocess.run([RERUN, "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert cut.returncode != 0  # the cut file is damaged
    chunks, layout = load_runs([f / "run.rrd" for f in folders])
    paths = {c.entity_path for c in chunks}
    assert {"/plots/lateral/passive", "/plots/lateral/blf", "/world/passive/vehicle/car_body",
            "/world/blf/vehicle/car_body"} <= paths
    merged = merge_runs([f / "run.rrd" for f in folders], tmp_path / "runs.rrd")
    proc = subprocess.run([RERUN, "rrd", "verify", str(merged)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    with pytest.raises(ValueError, match="both runs named 'passive'"):
        load_runs([folders[0] / "run.rrd", folders[0] / "run.rrd"])


def test_size_of_a_minute_stays_well_under_100_mb(tmp_path):
    """60 s at 1 kHz of the co-simulation's 279 channels and 50 Hz poses of 23 bodies."""
    chans = [f"{b}/{m}" for b in topics.VEHICLE_BODIES
             for m in ("station", "lateral", "vertical", "roll", "pitch", "yaw")]
    chans += [f"car_body/{a}/{x}" for a in names.ACCELEROMETERS
              for x in ("x", "y", "z", "track_y", "track_z")]
    wheels = [b for b in names.body_names() if "/" in b]
    chans += [f"tire/{w}/{q}" for q in ("normal_force", "longitudinal_force", "lateral_force",
                                         "aligning_moment", "deflection", "slip_angle",
                                         "slip_ratio", "contact") for w in wheels]
    chans += [f"suspension/{e}/{q}_{x}" for q in ("deflection", "force")
              for b in names.BOGIES for e in names.force_elements(b) for x in "xyz"]
    chans += ["speed", "traction_force"]
    assert 250 <= len(chans) <= 300
    rng = np.random.default_rng(1)
    freq, amp = rng.uniform(0.2, 20.0, len(chans)), rng.uniform(1e-3, 1e4, len(chans))
    # 860 m, long enough for a minute at SPEED
    long_route = Guideway(Alignment.from_segments(
        [NS(type="straight", length=300.0), NS(type="transition", length=60.0),
         NS(type="circular", length=500.0, radius=300.0, cant=0.05, hand="right")]), None)
    rec = open_recorders(tmp_path, meta={"controller": "passive", "scenario": "size"},
                         channel_names=chans, units=["-"] * len(chans),
                         body_names=names.body_names(), guideway=long_route, versions={})
    for a in np.arange(0.0, 60.0, 0.5):
        t = a + np.arange(500) / RATE
        noise = amp * 1e-3 * rng.standard_normal((t.size, len(chans)))
        rec.write_samples(t, amp * np.sin(2 * np.pi * np.outer(t, freq)) + noise)
        tp = a + np.arange(25) / POSE_RATE
        poses = vehicle_poses(long_route.alignment, tp)
        rec.write_poses(tp, poses.pos, poses.quat)
    rec.close("complete")
    mcap_mb = (tmp_path / "run.mcap").stat().st_size / 1e6
    rrd_mb = (tmp_path / "run.rrd").stat().st_size / 1e6
    print(f"\n{len(chans)} channels, 60 s: run.mcap {mcap_mb:.1f} MB, run.rrd {rrd_mb:.1f} MB")
    # float32 values alone: 279 x 60000 x 4 B = 67 MB, and noisy floats barely compress
    assert mcap_mb < 80.0
    assert mcap_mb + rrd_mb < 100.0
    assert rrd_mb < 20.0
