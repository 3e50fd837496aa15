"""A scenario as a MuJoCo model of its own: scene, vehicle, guideway file and a keyframe.

``monorail-sim export SCENARIO --out DIR`` writes

- ``DIR/monorail.xml``: the vehicle (bodies, bushings, MR dampers, sensors), as
  ``mjcf/monorail.xml`` but with the scenario's dampers (model, parameters; removed for a
  controller that removes them);
- ``DIR/<name>.guideway``: the scenario's guideway (alignment with its run-in and run-out,
  cant, warp and roughness; ``track/guideway_file.py``);
- ``DIR/scene.xml``: includes the vehicle, adds the guideway-contact plugin on that file
  with the scenario's tire models and preload, the drive holding the scenario's speed, the
  crosswind with its gust (run time 0 at the keyframe), the beam drawn along the guideway,
  and the keyframe ``start``: the vehicle settled (``scenario.settle``) at the route's
  station 0 at speed, its static equilibrium there, the dampers at the scenario's fixed
  voltage (``constant``) or 0 V.

Any MuJoCo program that has the plugins registered (``import mujoco`` in the environment
monorail-sim is installed in) rides it: ``python -m mujoco.viewer --mjcf DIR/scene.xml``,
then load the keyframe ``start``. The scene carries the tires, the suspension, the drive,
the crosswind and the MR dampers (``ctrl`` = their voltages, held from ``start``); the
controller stays with the co-simulation.

The contact plugin reads the guideway file by the absolute path written into the scene
(MuJoCo gives a plugin no folder of its model): move the folder and export again.

``python -m monorail_sim.export --committed`` rewrites ``mjcf/monorail.xml`` and
``mjcf/scene.xml`` (the vehicle on a straight 400 m test beam, keyframe ``start`` at 15 m/s).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np

from monorail_sim import scenario as scenario_api
from monorail_sim.full.cosim import CoSimulation
from monorail_sim.vehicle import mjcf

# Length of the visual beam segments drawn along a guideway [m].
BEAM_SEGMENT = 5.0
# The committed scene's straight test beam: from x = 0 [m], this long [m], and its speed.
TEST_BEAM_LENGTH = 400.0
TEST_SPEED = 15.0


def start_state(sim: CoSimulation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The co-simulation's state now (after its settling: t = 0), as (qpos, qvel, ctrl).

    ``ctrl``: the damper voltages of a controller that holds them fixed (``constant``,
    ``passive``), 0 V for one that needs its samples (the exported scene has no controller).
    """
    fixed = not type(sim.controller).sampled
    ctrl = sim.data.ctrl.copy() if fixed else np.zeros(sim.model.nu)
    return sim.data.qpos.copy(), sim.data.qvel.copy(), ctrl


def beam_segments(alignment, depth: float, spacing: float = BEAM_SEGMENT) -> list:
    """Visual beam boxes along an alignment: (centre, quaternion, half length) each.

    The boxes follow heading and cant (the beam rotates about the track centreline); their
    top is the running surface.
    """
    import mujoco

    n = max(1, int(np.ceil(alignment.length / spacing)))
    edges = np.linspace(0.0, alignment.length, n + 1)
    mids = 0.5 * (edges[:-1] + edges[1:])
    origin, R = alignment.frame(mids)
    out = []
    for i in range(n):
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(R[i]).ravel())
        centre = origin[i] - 0.5 * depth * R[i][:, 2]
        out.append((tuple(centre), tuple(quat), 0.5 * (edges[i + 1] - edges[i])))
    return out


def export(sc, out: Path) -> dict[str, Path]:
    """Write a scenario's scene, vehicle, guideway file and keyframe ``start`` into ``out``.

    Parameters
    ----------
    sc : Scenario
        A validated full-vehicle scenario.
    out : pathlib.Path
        Folder (created).

    Returns
    -------
    dict
        ``scene``, ``vehicle``, ``guideway``: the files written.
    """
    sc.require_route("export")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sim = CoSimulation(sc)
    guideway = out / f"{sc.name}.guideway"
    shutil.copyfile(sim.guideway_file, guideway)
    vehicle = out / "monorail.xml"
    vehicle.write_text(mjcf.build_mjcf(sim.params, dampers=sim.damper_setup), encoding="utf-8")
    scene = out / "scene.xml"
    # the scene's clock starts at the keyframe: run time 0
    plugins = sim.plugin_configs(guideway.resolve(), run_start=0.0)
    scene.write_text(mjcf.build_scene_mjcf(
        sim.params, vehicle.name, **plugins, start=start_state(sim),
        beam=beam_segments(sim.alignment, sim.params.geometry.beam_depth),
        comment=f" Scenario {sc.name} exported by `monorail-sim export`: the vehicle on its"
                f" guideway ({guideway.name}); keyframe start: settled at station 0 at"
                f" {float(sc.speed):g} m/s. "), encoding="utf-8")
    return {"scene": scene, "vehicle": vehicle, "guideway": guideway}


def committed_scene_text() -> str:
    """The text of ``mjcf/scene.xml``: the vehicle on a straight test beam, riding."""
    sc = scenario_api.loads(
        f"name: test_beam\nspeed: {TEST_SPEED}\n"
        f"track:\n  segments:\n    - {{type: straight, length: {TEST_BEAM_LENGTH - 40.0}}}\n"
        "settle: 0\n", "mjcf/scene.xml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = CoSimulation(sc)  # settle 0: the static placement at speed, no steps
    depth = sim.params.geometry.beam_depth
    beam = [((0.5 * TEST_BEAM_LENGTH, 0.0, -0.5 * depth), (1.0, 0.0, 0.0, 0.0),
             0.5 * TEST_BEAM_LENGTH)]
    contact = sim.tires.plugin_config(straight_beam=(0.0, TEST_BEAM_LENGTH))
    return mjcf.build_scene_mjcf(
        sim.params, "monorail.xml", contact=contact, start=start_state(sim), beam=beam,
        comment=" Viewer scene: the vehicle on a straight 400 m test beam, its tires on the"
                " guideway-contact plugin; keyframe start: static equilibrium at 15 m/s."
                " Generated by `python -m monorail_sim.export --committed`; do not edit by"
                " hand. ")


def write_committed(out_dir: Path = mjcf.MJCF_DIR) -> list[Path]:
    """Rewrite the committed ``monorail.xml`` and ``scene.xml``."""
    written = mjcf.write_files(None, out_dir)
    scene = Path(out_dir) / "scene.xml"
    scene.write_text(committed_scene_text(), encoding="utf-8")
    return written + [scene]


def main(argv: list[str] | None = None) -> int:
    """Command line: ``--committed`` rewrites mjcf/monorail.xml and mjcf/scene.xml."""
    parser = argparse.ArgumentParser(prog="python -m monorail_sim.export",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--committed", action="store_true", required=True,
                        help="rewrite mjcf/monorail.xml and mjcf/scene.xml")
    parser.parse_args(argv)
    for path in write_committed():
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
