"""MJCF writer: the vehicle model and its viewer scene from the parameters.

``python -m monorail_sim.vehicle.mjcf`` rewrites ``mjcf/monorail.xml`` from
``monorail_sim/params/vehicle.yaml`` (``python -m monorail_sim.export --committed``
rewrites it and ``mjcf/scene.xml``); a test checks that the committed files equal what
the generators make.

The model: a car body and two bogies on free joints and ten wheels per bogie on
hinges (nv = 6 + 12 + 20 = 38). All geometry is visual; MuJoCo contacts are
disabled, because the guideway is analytic. The secondary suspension is inside
the model, as ``monorail.bushing`` engine-plugin instances (``suspension.py``);
the tire contact, the crosswind and the drive are plugins too (``monorail.guideway_contact``,
``monorail.crosswind``, ``monorail.drive``) when their configuration is given, and the
six MR dampers are actuators of the ``monorail.mr_damper`` plugin (``ctrl`` the voltage;
:mod:`monorail_sim.dampers.actuator`).
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from monorail_sim import suspension
from monorail_sim.dampers import actuator as damper_actuator
from monorail_sim.vehicle import layout, names
from monorail_sim.vehicle.params import DEFAULT_PATH, VehicleParams, load_params

#: Where the committed MJCF files live (the repository's ``mjcf/`` folder).
MJCF_DIR = Path(__file__).resolve().parents[2] / "mjcf"

# The co-simulation's default physics step, the default of a scenario's physics_step
# (monorail_sim/scenario/schema.py), which overrides model.opt.timestep.
TIMESTEP = 0.001
# Standard gravity as used by the thesis (g = 9.81 m/s^2, eq. 2.38-2.44).
GRAVITY = 9.81
# Semi-implicit Euler: every force is computed outside MuJoCo (no joint damping, no
# actuators), so implicitfast would reduce to the same update at extra cost; Euler also
# works with the mj_step1 / mj_step2 split (RK4 would silently fall back to Euler there).
INTEGRATOR = "Euler"

# Viewer-only presentation (no physics): colours, site size, frame member size, beam length.
_RGBA = {
    "body_shell": "0.82 0.85 0.9 0.3",
    "bogie_frame": "0.35 0.37 0.4 1",
    "tire": "0.1 0.1 0.1 1",
    "site": "1 0.45 0 1",
}
_SITE_SIZE = 0.03
_MEMBER_HALF = 0.06
_BEAM_VIEW_LENGTH = 80.0

# The guideway-contact plugin and the name of its instance and sensor.
CONTACT_PLUGIN = "monorail.guideway_contact"
CONTACT_INSTANCE = "guideway"
# The crosswind and drive plugins and the names of their instances and sensors.
WIND_PLUGIN = "monorail.crosswind"
WIND_INSTANCE = "crosswind"
DRIVE_PLUGIN = "monorail.drive"
DRIVE_INSTANCE = "drive"
# The bodies' and accelerometers' motion relative to the track (a sensor plugin).
TRACK_PLUGIN = "monorail.track_motion"
TRACK_INSTANCE = "track_motion"

_TIRE_CLASS = {"running": "running_tire", "guide": "guide_tire", "stabilizing": "stab_tire"}


def _fmt(*values: float) -> str:
    """Numbers as MJCF text: 10 significant digits, no negative zero."""
    out = []
    for v in values:
        v = float(v)
        out.append("0" if abs(v) < 1e-12 else f"{v:.10g}")
    return " ".join(out)


def _sub(parent: ET.Element, tag: str, **attrib: str) -> ET.Element:
    return ET.SubElement(parent, tag, {k.rstrip("_"): v for k, v in attrib.items()})


def _to_text(root: ET.Element) -> str:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode").replace(" />", "/>") + "\n"


def build_mjcf(params: VehicleParams, contact: dict[str, str] | None = None,
               wind: dict[str, str] | None = None, drive: dict[str, str] | None = None,
               track: dict[str, str] | None = None, *, dampers: damper_actuator.Setup | None = None,
               engine_plugins: bool = True) -> str:
    """Generate the MJCF text of the vehicle model.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters (masses, inertias, geometry).
    contact : dict, optional
        Configuration of a ``monorail.guideway_contact`` instance (``guideway``, with the
        sensor ``guideway``), as :meth:`monorail_sim.tireset.TireSet.plugin_config` gives
        it; none by default.
    wind : dict, optional
        Configuration of a ``monorail.crosswind`` instance (``crosswind``, with the sensor
        ``crosswind``), as :meth:`monorail_sim.wind.Wind.plugin_config` gives it.
    drive : dict, optional
        Configuration of a ``monorail.drive`` instance (``drive``, with the sensor
        ``drive``), as :func:`monorail_sim.drive.plugin_config` gives it.
    track : dict, optional
        Configuration of a ``monorail.track_motion`` sensor (``track_motion``), as
        :func:`monorail_sim.full.channels.track_motion_config` gives it.
    dampers : monorail_sim.dampers.actuator.Setup, optional
        The MR dampers' model and parameters; the shipped LuGre dampers when omitted.
    engine_plugins : bool, optional
        False: the bodies, joints and accelerometers alone, without any plugin, tendon or
        actuator (the bare model ``monorail-sim bench`` times MuJoCo's own step on).

    Returns
    -------
    str
        MJCF XML: the car body, two bogies and 20 wheels, with the ``home``
        keyframe at the nominal position on a beam whose top is at z = 0.
    """
    p = params
    root = ET.Element("mujoco", model="monorail")
    root.append(ET.Comment(
        " Straddle-type monorail (Hitachi large type, 850 mm beam): car body, two bogies,"
        " 20 wheels; nv = 38. Generated by `python -m monorail_sim.vehicle.mjcf` from"
        " monorail_sim/params/vehicle.yaml: do not edit by hand. See mjcf/README.md. "))
    _sub(root, "compiler", angle="radian", autolimits="true", inertiafromgeom="false")
    option = _sub(root, "option", timestep=_fmt(TIMESTEP), gravity=_fmt(0, 0, -GRAVITY),
                  integrator=INTEGRATOR)
    _sub(option, "flag", contact="disable")
    _defaults(root, p)
    asset = _sub(root, "asset")
    for material in ("body_shell", "bogie_frame", "tire"):
        _sub(asset, "material", name=material, rgba=_RGBA[material])

    world = _sub(root, "worldbody")
    origins = layout.root_positions(p)
    qpos = []
    car = _root_body(world, names.CAR_BODY, origins[names.CAR_BODY], qpos)
    _inertial(car, layout.Inertial(p.body.mass, np.zeros(3),
                                   np.array([p.body.Ixx, p.body.Iyy, p.body.Izz])))
    _sub(car, "geom", name=f"{names.CAR_BODY}/shell", class_="visual", type="box",
         size=_fmt(p.body.length / 2, p.body.width / 2, p.body.height / 2), material="body_shell")
    for site in layout.body_sites(p):
        _site(car, site)
    frame = layout.bogie_frame(p)
    wheels = layout.wheels(p)
    for bogie in names.BOGIES:
        sites = layout.attachment_sites(p, bogie)
        for site in sites:
            if site.body == names.CAR_BODY:
                _site(car, site)
        body = _root_body(world, bogie, origins[bogie], qpos)
        _inertial(body, frame)
        _bogie_visual(body, p)
        for site in sites:
            if site.body == bogie:
                _site(body, site)
        for w in wheels:  # contact sites stay on the (non-spinning) bogie
            _site(body, layout.Site(f"{names.wheel(bogie, w.tire)}/contact", bogie, w.contact,
                                    None if w.group == "running" else tuple(w.normal)))
        for w in wheels:
            _wheel(body, bogie, w, qpos)

    # accelerometers on the car floor: specific force (a - g) in the site (car-body) frame
    sensor = _sub(root, "sensor")
    for site in layout.body_sites(p):
        _sub(sensor, "accelerometer", name=site.name, site=site.name)
    keyframe = _sub(root, "keyframe")
    _sub(keyframe, "key", name="home", qpos=_fmt(*qpos))
    if engine_plugins:
        _plugins(root, sensor, p, {CONTACT_PLUGIN: (CONTACT_INSTANCE, contact),
                                   WIND_PLUGIN: (WIND_INSTANCE, wind),
                                   DRIVE_PLUGIN: (DRIVE_INSTANCE, drive),
                                   TRACK_PLUGIN: (TRACK_INSTANCE, track)},
                 dampers or damper_actuator.Setup())
    return _to_text(root)


def config_numbers(values) -> str:
    """Numbers as plugin configuration text: shortest round-trip form, exact in float64.

    Parameters
    ----------
    values : float or array_like
        The numbers, flattened in C order.

    Returns
    -------
    str
        Space-separated numbers.
    """
    return " ".join(repr(float(v)) for v in np.ravel(values))


def guideway_config(guideway_file=None, straight_beam=None) -> dict[str, str]:
    """The attributes that give a plugin instance its guideway (``Guideway::Configured``
    in ``plugins/src/guideway.h``): a guideway file, or a straight level smooth test beam
    along world x, ``(x0, length)`` [m].

    Raises
    ------
    ValueError
        Unless exactly one of them is given.
    """
    if (guideway_file is None) == (straight_beam is None):
        raise ValueError("give either guideway_file or straight_beam")
    if guideway_file is not None:
        return {"guideway_file": str(guideway_file)}
    return {"straight_beam_m": config_numbers(straight_beam)}


def _exact(*values: float) -> str:
    return config_numbers(values)


def _plugins(root: ET.Element, sensor: ET.Element, p: VehicleParams,
             configured: dict[str, tuple[str, dict[str, str] | None]],
             dampers: damper_actuator.Setup) -> None:
    """The engine plugins' instances and their sensors.

    ``configured`` maps a plugin to its instance name and configuration (None: left out);
    each instance gets a sensor of its own name.

    The bushings' rest vectors come from the skeleton compiled without them (the sites at
    the ``home`` keyframe), so that the plugin's rest geometry is the model's to the bit.
    """
    skeleton = mujoco.MjModel.from_xml_string(_to_text(root))
    rows = suspension.elements(p, GRAVITY)
    rest = suspension.rest_vectors(skeleton, [r.name for r in rows])
    extension = ET.Element("extension")
    root.insert(list(root).index(root.find("option")) + 1, extension)
    bushing = _sub(extension, "plugin", plugin=suspension.PLUGIN)
    for row, r in zip(rows, rest):
        instance = _sub(bushing, "instance", name=row.name)
        for key, value in (("top_site", f"{row.name}/top"), ("bottom_site", f"{row.name}/bottom"),
                           ("stiffness_N_per_m", _exact(*row.stiffness)),
                           ("damping_Ns_per_m", _exact(*row.damping)),
                           ("rest_m", _exact(*r)), ("preload_N", _exact(*row.preload))):
            _sub(instance, "config", key=key, value=value)
        _sub(sensor, "plugin", name=suspension.sensor_name(row.name), instance=row.name)
    for plugin, (name, config) in configured.items():
        if config is None:
            continue
        instance = _sub(_sub(extension, "plugin", plugin=plugin), "instance", name=name)
        for key, value in config.items():
            _sub(instance, "config", key=key, value=value)
        _sub(sensor, "plugin", name=name, instance=name)
    _dampers(root, extension, sensor, skeleton, dampers)


def _dampers(root: ET.Element, extension: ET.Element, sensor: ET.Element,
             skeleton: mujoco.MjModel, setup: damper_actuator.Setup) -> None:
    """The MR dampers: a tendon between the ends, a plugin actuator on it, its sensors."""
    params = setup.parameters()
    lengths = damper_actuator.installed_lengths(skeleton, names.MR_DAMPERS)
    if setup.removed:
        root.find("option").set("actuatorgroupdisable", str(damper_actuator.GROUP))
    plugin = _sub(extension, "plugin", plugin=damper_actuator.PLUGIN)
    tendon = ET.Element("tendon")
    actuator = ET.Element("actuator")
    at = list(root).index(sensor)
    root.insert(at, actuator)
    root.insert(at, tendon)
    for name, length in zip(names.MR_DAMPERS, lengths):
        instance = _sub(plugin, "instance", name=name)
        for key, value in damper_actuator.attributes(setup.model, params, length):
            _sub(instance, "config", key=key, value=value)
        spatial = _sub(tendon, "spatial", name=name, width="0.02", rgba=_RGBA["site"])
        _sub(spatial, "site", site=f"{name}/top")
        _sub(spatial, "site", site=f"{name}/bottom")
        # ctrlrange for viewers' sliders: the plugin reads ctrl unclamped, clips and counts
        _sub(actuator, "plugin", name=name, plugin=damper_actuator.PLUGIN, instance=name,
             tendon=name, group=str(damper_actuator.GROUP),
             ctrlrange=_fmt(0, params.v_max))
        for kind, quantity in (("actuatorpos", "length"), ("actuatorvel", "velocity"),
                               ("actuatorfrc", "force")):
            _sub(sensor, kind, name=f"{name}/{quantity}", actuator=name)


def _defaults(root: ET.Element, p: VehicleParams) -> None:
    """Nested default classes: monorail > visual > tire classes, attach."""
    top = _sub(_sub(root, "default"), "default", class_="monorail")
    visual = _sub(top, "default", class_="visual")
    _sub(visual, "geom", group="2", contype="0", conaffinity="0")
    for group, cls in _TIRE_CLASS.items():
        gp = getattr(p.tires, group)
        tire = _sub(visual, "default", class_=cls)
        spin_axis = "0 1 0" if group == "running" else "0 0 1"
        _sub(tire, "joint", type="hinge", axis=spin_axis, armature=_fmt(gp.armature),
             damping="0")
        geom = {"type": "cylinder", "size": _fmt(gp.radius, gp.width / 2), "material": "tire"}
        if group == "running":
            geom["zaxis"] = "0 1 0"
        _sub(tire, "geom", **geom)
    attach = _sub(top, "default", class_="attach")
    _sub(attach, "site", group="4", size=_fmt(_SITE_SIZE), rgba=_RGBA["site"])


def _root_body(world: ET.Element, name: str, pos: np.ndarray, qpos: list) -> ET.Element:
    body = _sub(world, "body", name=name, pos=_fmt(*pos), childclass="monorail")
    _sub(body, "freejoint", name=names.free_joint(name))
    qpos += [*pos, 1.0, 0.0, 0.0, 0.0]
    return body


def _inertial(body: ET.Element, inertial: layout.Inertial) -> None:
    _sub(body, "inertial", pos=_fmt(*inertial.com), mass=_fmt(inertial.mass),
         diaginertia=_fmt(*inertial.inertia))


def _site(body: ET.Element, site: layout.Site) -> None:
    attrib = {"name": site.name, "class_": "attach", "pos": _fmt(*site.pos)}
    if site.zaxis is not None:
        attrib["zaxis"] = _fmt(*site.zaxis)
    _sub(body, "site", **attrib)


def _wheel(bogie_body: ET.Element, bogie: str, w: layout.Wheel, qpos: list) -> None:
    """A wheel body on its hinge, with a site at its centre."""
    name = names.wheel(bogie, w.tire)
    body = _sub(bogie_body, "body", name=name, pos=_fmt(*w.centre),
                childclass=_TIRE_CLASS[w.group])
    _sub(body, "joint", name=names.spin_joint(bogie, w.tire))
    _inertial(body, layout.Inertial(w.mass, np.zeros(3), w.inertia))
    _sub(body, "geom", name=f"{name}/tire")
    _site(body, layout.Site(f"{name}/centre", name, np.zeros(3)))
    qpos.append(0.0)


def _bogie_visual(body: ET.Element, p: VehicleParams) -> None:
    """Frame members: side beams over the side tires, a transom, hangers, axles."""
    g, t = p.geometry, _MEMBER_HALF
    y_side = g.Ly1 + p.tires.guide.radius
    z_top = g.Lz2  # the members run in the secondary-suspension plane

    def box(pos, half):
        _sub(body, "geom", class_="visual", type="box", size=_fmt(*half), pos=_fmt(*pos),
             material="bogie_frame")

    for s in (1.0, -1.0):
        box([0, s * y_side, z_top], [p.bogie.length / 2, t, t])
    box([0, 0, z_top], [t, y_side, t])
    for x, z_tire in ((g.Lx4, -g.Lz3), (-g.Lx4, -g.Lz3), (0.0, -g.Lz3 - g.Lz4)):
        for s in (1.0, -1.0):
            box([x, s * y_side, (z_top + z_tire) / 2], [t, t, (z_top - z_tire) / 2])
    for x in (g.Lx3, -g.Lx3):
        box([x, 0, g.Lz5 - g.Lz6], [t, g.Ly4, t])


def build_scene_mjcf(params: VehicleParams, vehicle_file: str = "monorail.xml",
                     contact: dict[str, str] | None = None, start=None, beam=None,
                     comment: str | None = None, wind: dict[str, str] | None = None,
                     drive: dict[str, str] | None = None,
                     track: dict[str, str] | None = None) -> str:
    """Generate a scene: the vehicle, light, floor and its beam.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters (beam width and depth come from ``geometry``).
    vehicle_file : str, optional
        File name of the vehicle MJCF to include, relative to the scene file.
    contact : dict, optional
        The guideway-contact plugin's configuration (instance and sensor ``guideway``):
        with it the vehicle rides in plain MuJoCo.
    wind : dict, optional
        The crosswind plugin's configuration, as for :func:`build_mjcf`.
    drive : dict, optional
        The drive plugin's configuration, as for :func:`build_mjcf`.
    track : dict, optional
        The track-motion sensor's configuration, as for :func:`build_mjcf`.
    start : (qpos, qvel) or (qpos, qvel, ctrl), optional
        The keyframe ``start`` (the vehicle's static equilibrium at speed; ``ctrl`` the
        damper voltages it holds).
    beam : sequence of (pos, quat, half_length), optional
        Visual beam segments (centre [m], orientation, half length along x [m]); default
        one 80 m segment on the x axis.
    comment : str, optional
        The file's header comment.

    Returns
    -------
    str
        MJCF XML of the scene; the beam's top is the guideway's running surface, the floor
        lies under it.
    """
    g = params.geometry
    root = ET.Element("mujoco", model="monorail scene")
    root.append(ET.Comment(comment or (
        " Viewer scene: the vehicle on a visual stretch of beam. Generated by"
        " `python -m monorail_sim.vehicle.mjcf`; do not edit by hand. ")))
    _sub(root, "include", file=vehicle_file)
    configured = [(plugin, name, config) for plugin, name, config in (
        (CONTACT_PLUGIN, CONTACT_INSTANCE, contact), (WIND_PLUGIN, WIND_INSTANCE, wind),
        (DRIVE_PLUGIN, DRIVE_INSTANCE, drive), (TRACK_PLUGIN, TRACK_INSTANCE, track))
        if config is not None]
    if configured:
        extension = _sub(root, "extension")
        for plugin, name, config in configured:
            instance = _sub(_sub(extension, "plugin", plugin=plugin), "instance", name=name)
            for key, value in config.items():
                _sub(instance, "config", key=key, value=value)
    _sub(root, "statistic", center=_fmt(0, 0, 1), extent="12")
    visual = _sub(root, "visual")
    _sub(visual, "headlight", diffuse="0.6 0.6 0.6", ambient="0.3 0.3 0.3", specular="0 0 0")
    _sub(visual, "global", azimuth="150", elevation="-20")
    asset = _sub(root, "asset")
    _sub(asset, "texture", type="skybox", builtin="gradient", rgb1="0.3 0.5 0.7", rgb2="0 0 0",
         width="512", height="3072")
    _sub(asset, "texture", type="2d", name="groundplane", builtin="checker", mark="edge",
         rgb1="0.2 0.3 0.4", rgb2="0.1 0.2 0.3", markrgb="0.8 0.8 0.8", width="300",
         height="300")
    _sub(asset, "material", name="groundplane", texture="groundplane", texuniform="true",
         texrepeat="5 5", reflectance="0.2")
    _sub(asset, "material", name="beam", rgba="0.62 0.62 0.6 1")
    world = _sub(root, "worldbody")
    _sub(world, "light", pos="0 0 20", dir="0 0 -1", directional="true")
    _sub(world, "geom", name="floor", type="plane", size="0 0 0.05",
         pos=_fmt(0, 0, -g.beam_depth), material="groundplane", contype="0", conaffinity="0")
    segments = beam if beam is not None else [((0.0, 0.0, -g.beam_depth / 2), (1, 0, 0, 0),
                                               _BEAM_VIEW_LENGTH / 2)]
    for i, (pos, quat, half) in enumerate(segments):
        _sub(world, "geom", name="beam" if len(segments) == 1 else f"beam/{i}", type="box",
             size=_fmt(half, g.beam_width / 2, g.beam_depth / 2), pos=_fmt(*pos),
             quat=_fmt(*quat), material="beam", contype="0", conaffinity="0")
    if configured:
        sensor = _sub(root, "sensor")
        for _, name, _ in configured:
            _sub(sensor, "plugin", name=name, instance=name)
    if start is not None:
        qpos, qvel, *ctrl = start
        key = {"qpos": _exact(*qpos), "qvel": _exact(*qvel)}
        if ctrl:
            key["ctrl"] = _exact(*ctrl[0])
        _sub(_sub(root, "keyframe"), "key", name="start", **key)
    return _to_text(root)


def build_model(params: VehicleParams, contact: dict[str, str] | None = None,
                wind: dict[str, str] | None = None,
                drive: dict[str, str] | None = None,
                track: dict[str, str] | None = None, *,
                dampers: damper_actuator.Setup | None = None,
                engine_plugins: bool = True) -> mujoco.MjModel:
    """Compile the vehicle model.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.
    contact : dict, optional
        The guideway-contact plugin's configuration (:func:`build_mjcf`).
    wind : dict, optional
        The crosswind plugin's configuration (:func:`build_mjcf`).
    drive : dict, optional
        The drive plugin's configuration (:func:`build_mjcf`).
    track : dict, optional
        The track-motion sensor's configuration (:func:`build_mjcf`).
    dampers : monorail_sim.dampers.actuator.Setup, optional
        The MR dampers (as :func:`build_mjcf`).
    engine_plugins : bool, optional
        False: without any plugin (:func:`build_mjcf`).

    Returns
    -------
    mujoco.MjModel
        The compiled model of :func:`build_mjcf` (nv = 38).
    """
    return mujoco.MjModel.from_xml_string(build_mjcf(params, contact, wind, drive, track,
                                                     dampers=dampers,
                                                     engine_plugins=engine_plugins))


def write_files(params_path: Path | None = None, out_dir: Path = MJCF_DIR) -> list[Path]:
    """Write ``monorail.xml`` from a parameter file.

    ``mjcf/scene.xml`` (the vehicle riding a test beam: it needs a settled state) is written
    by ``python -m monorail_sim.export --committed``.

    Parameters
    ----------
    params_path : pathlib.Path, optional
        Parameter file; the shipped one when omitted.
    out_dir : pathlib.Path, optional
        Output folder; the repository's ``mjcf/`` by default.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    params = load_params(params_path)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "monorail.xml"
    path.write_text(build_mjcf(params), encoding="utf-8")
    return [path]


def main(argv: list[str] | None = None) -> int:
    """Command line: regenerate the MJCF files from the parameters."""
    parser = argparse.ArgumentParser(prog="python -m monorail_sim.vehicle.mjcf",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=DEFAULT_PATH, help="parameter YAML")
    parser.add_argument("--out", type=Path, default=MJCF_DIR, help="output folder")
    args = parser.parse_args(argv)
    for path in write_files(args.params, args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
