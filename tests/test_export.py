"""A scenario exported as a MuJoCo scene rides in plain MuJoCo (issue 12, item 4)."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import ROOT

from monorail_sim import scenario
from monorail_sim.cli import main
from monorail_sim.export import committed_scene_text, export
from monorail_sim.track.alignment import Alignment

RIDE = """import json, sys
import mujoco
m = mujoco.MjModel.from_xml_path(sys.argv[1])
d = mujoco.MjData(m)
mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
mujoco.mj_forward(m, d)
car = m.body("car_body").id
path = [d.xpos[car].tolist()]
for _ in range(50):
    mujoco.mj_step(m, d, nstep=100)
    mujoco.mj_kinematics(m, d)
    path.append(d.xpos[car].tolist())
print(json.dumps({"path": path, "bad": int(d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number)}))
"""


def _ride(scene, cwd):
    """5 s of mj_step in a fresh interpreter that imports only mujoco."""
    out = subprocess.run([sys.executable, "-c", RIDE, str(scene)], cwd=cwd, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = scenario.load(ROOT / "scenarios" / "thesis_sec6_1_r200_passive.yaml")
    out = tmp_path_factory.mktemp("export")
    return sc, export(sc, out)


def test_exported_scene_rides_in_plain_mujoco(exported, tmp_path):
    """Reset to start, 5 s (75 m, on the roughness of the Sec. 6.1 route's straight):
    the car body stays within 10 mm of its start height above the beam and 20 mm of the
    centreline, with no bad acceleration."""
    sc, files = exported
    ride = _ride(files["scene"], tmp_path)
    assert ride["bad"] == 0
    path = np.array(ride["path"])
    assert path[-1, 0] - path[0, 0] > 70.0  # it rolls on, at about 15 m/s
    # the guideway of the file: the co-simulation's alignment with its run-in
    from monorail_sim.full.cosim import RUN_IN_MARGIN, _run_out
    from types import SimpleNamespace

    run_in = float(sc.speed) * float(sc.settle) + RUN_IN_MARGIN
    alignment = Alignment.from_segments(
        [SimpleNamespace(type="straight", length=run_in)] + list(sc.track.segments)
        + [_run_out(sc.track.segments[-1], float(sc.speed))])
    _, y, z = alignment.project(path)
    assert np.abs(z - z[0]).max() < 0.010
    assert np.abs(y).max() < 0.020


def test_exported_folder_holds_scene_vehicle_and_guideway(exported):
    _, files = exported
    text = files["scene"].read_text()
    assert '<include file="monorail.xml"/>' in text and 'name="start"' in text
    assert str(files["guideway"].resolve()) in text
    assert text.count('type="box"') > 100  # the beam drawn along the route, 5 m a box


def test_committed_scene_is_generated(root):
    assert (root / "mjcf" / "scene.xml").read_text() == committed_scene_text()


def test_committed_scene_rides_its_straight_test_beam(root, tmp_path):
    ride = _ride(root / "mjcf" / "scene.xml", tmp_path)
    path = np.array(ride["path"])
    assert ride["bad"] == 0 and path[-1, 0] - path[0, 0] > 70.0
    assert np.abs(path[:, 2] - path[0, 2]).max() < 0.010
    assert np.abs(path[:, 1]).max() < 0.020


def test_export_command_refuses_a_file_as_folder(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    result = CliRunner().invoke(main, ["export", str(ROOT / "scenarios" / "thesis_sec6_1_r200_passive.yaml"),
                                       "--out", str(target)])
    assert result.exit_code == 1 and "is a file, not a folder" in result.output


def test_exported_start_holds_a_constant_controllers_voltage(tmp_path):
    """The keyframe start carries the dampers' voltages of a fixed-voltage controller (and
    0 V for one that needs its samples, which the scene does not have)."""
    import mujoco

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = scenario.override(scenario.load(ROOT / "scenarios" / "thesis_sec6_1_r200_passive.yaml"),
                               {"controller": {"name": "constant", "params": {"voltage": 1.5}},
                                "settle": 0.2})
    files = export(sc, tmp_path)
    m = mujoco.MjModel.from_xml_path(str(files["scene"]))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    np.testing.assert_array_equal(d.ctrl, np.full(6, 1.5))
