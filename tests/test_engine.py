"""The engine plugin library: registration, version check, and its errors."""

from __future__ import annotations

import subprocess
import sys

import mujoco
import numpy as np
import pytest
from conftest import ROOT

import monorail_plugins
from monorail_sim import engine
from monorail_sim.track import kernels as track_kernels
from monorail_sim.track.guideway_file import write


def test_plain_mujoco_registers_the_plugins_through_the_entry_point(tmp_path):
    # a fresh interpreter that imports only mujoco, in a folder away from the sources
    code = ("import mujoco\n"
            f"m = mujoco.MjModel.from_xml_path({str(ROOT / 'mjcf' / 'monorail.xml')!r})\n"
            "d = mujoco.MjData(m)\n"
            "mujoco.mj_resetDataKeyframe(m, d, m.key('home').id)\n"
            "mujoco.mj_forward(m, d)\n"
            "print(m.nplugin, d.qfrc_passive[2])\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, check=True).stdout.split()
    assert int(out[0]) == 8 + 6  # the secondary suspension's eight bushings, six MR dampers
    assert float(out[1]) == pytest.approx(139498.2, rel=1e-6)  # they carry the car body


def test_library_built_for_another_mujoco_is_refused_with_how_to_rebuild(monkeypatch):
    monkeypatch.setattr(monorail_plugins, "build_version", lambda: 4001000)
    with pytest.raises(engine.PluginLibraryError,
                       match=r"built for MuJoCo 4\.1\.0, but mujoco 4\.2\.0 is installed.*"
                             r"pip install --force-reinstall --no-deps -e \."):
        engine.register()


def test_missing_library_names_the_compiler_to_install(monkeypatch):
    def missing():
        raise FileNotFoundError(f"{monorail_plugins.LIBRARY} was not built: reinstall "
                                "monorail-sim; the build needs a C++17 compiler, e.g. Debian g++")

    monkeypatch.setattr(monorail_plugins, "library_path", missing)
    with pytest.raises(engine.PluginLibraryError, match="C\\+\\+17 compiler, e.g. Debian g\\+\\+"):
        engine.register()


BUSHING = """<mujoco><extension><plugin plugin="monorail.bushing"><instance name="spring">
{config}</instance></plugin></extension>
<worldbody><body name="a"><freejoint/><geom size=".1"/><site name="t"/></body>
<site name="b" pos="0 0 -1"/></worldbody></mujoco>"""
GOOD = {"top_site": "t", "bottom_site": "b", "stiffness_N_per_m": "1 2 3",
        "damping_Ns_per_m": "0 0 0", "rest_m": "0 0 1", "preload_N": "0 0 0"}


def _bushing(**changes):
    config = {**GOOD, **changes}
    text = "".join(f'<config key="{k}" value="{v}"/>' for k, v in config.items() if v is not None)
    return mujoco.MjModel.from_xml_string(BUSHING.format(config=text))


@pytest.mark.parametrize("changes, match", [
    ({"rest_m": None}, "key 'rest_m': missing"),
    ({"stiffness_N_per_m": "1 nan 3"}, "key 'stiffness_N_per_m': value nan is outside"),
    ({"damping_Ns_per_m": "0 -5 0"}, "key 'damping_Ns_per_m': value -5 is outside"),
    ({"preload_N": "1 2"}, "key 'preload_N': expected 3 numbers, got 2"),
    ({"top_site": "nowhere"}, "key 'top_site': no site named 'nowhere'"),
])
def test_bad_bushing_attribute_fails_the_compile_naming_plugin_instance_and_key(changes, match):
    with pytest.raises(ValueError, match=f"plugin monorail.bushing, instance 'spring', {match}"):
        _bushing(**changes)


def test_unknown_attribute_fails_the_compile():
    with pytest.raises(ValueError, match="unrecognized attribute 'plugin:rest_mm'"):
        _bushing(rest_m=None, rest_mm="0 0 1")


@pytest.fixture
def guideway(tmp_path):
    """A straight 100 m guideway file, smooth."""
    nodes = np.zeros((8, 2))
    nodes[0], nodes[1] = [0.0, 100.0], [0.0, 100.0]
    z = np.zeros((6, 11))
    return write(tmp_path / "straight.guideway", nodes, track_kernels.GX, track_kernels.GW,
                 z, z, 0.0, 10.0)


def _contact_model(path):
    import warnings

    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.scenario import loads
    from monorail_sim.vehicle.mjcf import build_mjcf

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = CoSimulation(loads("name: g\nspeed: 5\ntrack:\n  segments:\n"
                                 "    - {type: straight, length: 20}\nsettle: 0\n", "g.yaml"))
    return mujoco.MjModel.from_xml_string(build_mjcf(sim.params, sim.tires.plugin_config(path)))


def test_guideway_file_errors_name_the_file(guideway, tmp_path):
    assert _contact_model(guideway).nplugin == 15  # eight bushings, six dampers, the contact
    data = guideway.read_bytes()
    cases = {"missing.guideway": None, "short.guideway": data[:-8],
             "long.guideway": data + b"\0" * 8,
             "v2.guideway": data[:8] + (2).to_bytes(4, "little") + data[12:]}
    expected = {"missing.guideway": "cannot be opened", "short.guideway": "truncated",
                "long.guideway": "longer than its header says",
                "v2.guideway": "format version 2, this library reads 1"}
    for name, content in cases.items():
        path = tmp_path / name
        if content is not None:
            path.write_bytes(content)
        with pytest.raises(ValueError, match=f"guideway file '{path}': {expected[name]}"):
            _contact_model(path)


def test_step_timer_off_stops_the_profiling_timer_and_restores_it():
    # MuJoCo fills d.timer only through mjcb_time: off, the steps leave it at zero, and the
    # physics is the same bit for bit (the timer only reads the clock)
    m = mujoco.MjModel.from_xml_path(str(ROOT / "mjcf" / "monorail.xml"))
    runs = []
    for timer in (True, False):
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
        if timer:
            for _ in range(20):
                mujoco.mj_step(m, d)
        else:
            with engine.step_timer_off():
                for _ in range(20):
                    mujoco.mj_step(m, d)
        runs.append((d.qpos.copy(), d.timer[mujoco.mjtTimer.mjTIMER_STEP].number,
                     d.timer[mujoco.mjtTimer.mjTIMER_STEP].duration))
    assert runs[0][1] == runs[1][1] == 20  # MuJoCo still counts the steps
    assert runs[0][2] > 0 and runs[1][2] == 0
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    d = mujoco.MjData(m)  # restored after the block
    mujoco.mj_step(m, d)
    assert d.timer[mujoco.mjtTimer.mjTIMER_STEP].duration > 0
