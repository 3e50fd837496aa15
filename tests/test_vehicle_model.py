"""Tests of the vehicle parameters (params.py) and the MJCF model (mjcf.py)."""

from __future__ import annotations

import inspect
from pathlib import Path

import copy

import mujoco
import numpy as np
import pytest
import yaml

from monorail_sim.vehicle import layout, mjcf, names
from monorail_sim.vehicle.params import (
    DEFAULT_PATH,
    ParameterError,
    VehicleParams,
    load_params,
    parse_params,
)

ROOT = Path(__file__).resolve().parents[1]
MJCF_DIR = ROOT / "mjcf"
G = 9.81


@pytest.fixture(scope="module")
def params() -> VehicleParams:
    return load_params()


@pytest.fixture(scope="module")
def model(params) -> mujoco.MjModel:
    return mjcf.build_model(params)


@pytest.fixture()
def home(model) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return data


def _id(model, objtype, name) -> int:
    i = mujoco.mj_name2id(model, objtype, name)
    assert i >= 0, f"{name} not found"
    return i


# --- parameter file ------------------------------------------------------------------------


def test_thesis_values_in_si(params):
    # thesis Appendix B and Table 2.4, converted by hand: t -> kg, kN/m -> N/m, kN s/m -> N s/m
    p = params
    assert p.body.mass == 14220.0 and p.bogie.mass == 6200.0
    assert (p.suspension.K1, p.suspension.C1) == (900e3, 22.8e3)
    assert (p.suspension.K5, p.suspension.C5) == (980e3, 333.6e3)
    r, gd, st = p.tires.running, p.tires.guide, p.tires.stabilizing
    assert (r.K2, r.C2, r.Ky2, r.Ktz) == (509.58e3, 13.05e3, 255.82e3, 25.582e3)
    assert (gd.K3, gd.C3, gd.Ky3) == (325e3, 92.75e3, 55.82e3)
    assert (st.K4, st.C4, st.Ky4) == (325e3, 92.75e3, 55.82e3)
    g = p.geometry
    assert (g.Lz1, g.Lz2, g.Lz3, g.Lz4, g.Ly2, g.Ly4) == (0.885, 0.1, 0.8375, 0.97, 0.949, 0.17)
    assert p.tires.preload == 9750.0
    # Table 2.4: 9.75 kN is the 30 mm pre-compression of a 325 kN/m side tire
    assert p.tires.preload / gd.K3 == pytest.approx(0.030)


def test_every_value_has_a_source(params):
    text = DEFAULT_PATH.read_text()
    assert len(params.sources) == text.count("source:")
    for path, source in params.sources.items():
        assert source.startswith(("thesis", "estimate: ")), path
    estimates = [k for k, s in params.sources.items() if s.startswith("estimate")]
    # the brief's estimates are all present and marked as such
    for key in ("suspension.K6", "suspension.K_traction", "tires.running.Kx",
                "tires.running.mu", "geometry.Lx1", "geometry.Lz6", "mr_dampers.a"):
        assert key in estimates


def test_derived_heights(params):
    g = params.geometry
    # body COG = bogie COG + Lz2 + Lz1 = 0.53 + 0.1 + 0.885
    assert g.body_cog_height == pytest.approx(1.515, abs=1e-12)
    assert g.suspension_height == pytest.approx(0.63, abs=1e-12)
    assert g.guide_height == pytest.approx(0.53 - 0.8375, abs=1e-12)
    assert g.stab_height == pytest.approx(0.53 - 0.8375 - 0.97, abs=1e-12)


def _dump_with(change) -> str:
    data = yaml.safe_load(DEFAULT_PATH.read_text())
    change(data)
    return yaml.safe_dump(data, sort_keys=False)


def _set(path, value):
    def change(data):
        *head, last = path.split(".")
        for key in head:
            data = data[key]
        data[last] = value
    return change


def _delete(path):
    def change(data):
        *head, last = path.split(".")
        for key in head:
            data = data[key]
        del data[last]
    return change


BAD_INPUTS = {
    "negative stiffness": (_set("suspension.K1.value", -900000.0), "suspension.K1", "> 0"),
    "zero cornering": (_set("tires.running.Ky2.value", 0.0), "tires.running.Ky2", "> 0"),
    "negative damping": (_set("suspension.C5.value", -1.0), "suspension.C5", ">= 0"),
    "missing key": (_delete("geometry.Lx3"), "geometry.Lx3", "missing key"),
    "missing group": (_delete("mr_dampers"), "mr_dampers", "missing key"),
    "unknown key": (_set("bogie.colour", {"value": 1.0, "unit": "-", "source": "thesis"}),
                    "bogie.colour", "unknown key"),
    "wrong unit": (_set("suspension.K1.unit", "kN/m"), "suspension.K1", "unit must be 'N/m'"),
    "text value": (_set("body.mass.value", "9.0e5"), "body.mass", "write 1.0e+6"),
    "no source": (_delete("geometry.Lx1.source"), "geometry.Lx1.source", "missing key"),
    "bare estimate": (_set("geometry.Lx1.source", "estimate:"), "geometry.Lx1", "reason"),
    "bad source": (_set("geometry.Lx1.source", "guess"), "geometry.Lx1", "must start with"),
    "not an entry": (_set("body.Ixx", 27000.0), "body.Ixx", "must be a mapping"),
    # a body COG 1.85 m up (vehicle.yaml's header): bogie COG 0.865 m puts the guide tires
    # above the beam
    "guide above beam": (_set("geometry.Lz6.value", 0.865), "geometry.Lz6", "above the beam top"),
    "Lz5 not radius": (_set("geometry.Lz5.value", 0.45), "geometry.Lz5", "tires.running.radius"),
    "Ly1 not half beam": (_set("geometry.Ly1.value", 0.4), "geometry.Ly1", "beam_width / 2"),
    "heavy wheels": (_set("tires.running.mass.value", 1600.0), "bogie.mass", "no less than"),
    "tiny bogie inertia": (_set("bogie.Ixx.value", 500.0), "bogie.Ixx", "not physical"),
    # a flat body: MuJoCo would refuse it when it compiles (A + B >= C)
    "body Izz above Ixx + Iyy": (_set("body.Izz.value", 3.2e5), "body.Izz",
                                 "exceeds the sum of the other two"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_parameter_file_raises_with_key_path(case, tmp_path):
    change, key, fragment = BAD_INPUTS[case]
    path = tmp_path / "vehicle.yaml"
    path.write_text(_dump_with(change))
    with pytest.raises(ParameterError) as info:
        load_params(path)
    err = info.value
    assert err.path == key
    where = f"{path}:{err.line}" if err.line else f"{path}"
    assert str(err) == f"{where} {key}: {err.message}"
    assert err.line is not None or key == "mr_dampers"  # a missing top-level group has no line
    assert fragment in err.message


def test_duplicate_key_raises_with_line():
    text = DEFAULT_PATH.read_text()
    line = '  Lx2: {value: 4.8, unit: m, source: "estimate: x"}\n'
    bad = text.replace("  Lx3:", line + "  Lx3:", 1)
    with pytest.raises(ParameterError, match="duplicate key") as info:
        parse_params(bad, "dup.yaml")
    assert info.value.path == "geometry.Lx2"
    assert bad.splitlines()[info.value.line - 1].startswith("  Lx2:")


def test_error_points_at_the_line_of_the_key(tmp_path):
    text = DEFAULT_PATH.read_text().replace("K1: {value: 900000.0", "K1: {value: -1.0")
    with pytest.raises(ParameterError) as info:
        parse_params(text, "x.yaml")
    assert text.splitlines()[info.value.line - 1].strip().startswith("K1:")


def test_broken_yaml_and_empty_file_raise():
    with pytest.raises(ParameterError, match="invalid YAML") as info:
        parse_params("body:\n  mass: {value: [1,\n", "broken.yaml")
    assert info.value.file == "broken.yaml" and info.value.line is not None
    with pytest.raises(ParameterError, match="must be a mapping"):
        parse_params("", "empty.yaml")


# --- the compiled model -------------------------------------------------------------------


def test_dof_count(model):
    # car body free (6) + 2 bogies free (12) + 2 x 10 wheel hinges (20)
    assert model.nv == 38
    assert model.nq == 3 * 7 + 20
    assert model.nbody == 1 + 3 + 20
    assert model.neq == 0
    # the MR dampers: a tendon between the ends and a monorail.mr_damper actuator on it
    assert model.nu == model.ntendon == len(names.MR_DAMPERS)
    for damper in names.MR_DAMPERS:
        assert model.actuator_trnid[model.actuator(damper).id, 0] == model.tendon(damper).id


def test_names_found_and_unique(model):
    kinds = {
        mujoco.mjtObj.mjOBJ_BODY: (names.body_names(), model.nbody, 1),
        mujoco.mjtObj.mjOBJ_JOINT: (names.joint_names(), model.njnt, 0),
        mujoco.mjtObj.mjOBJ_SITE: (names.site_names(), model.nsite, 0),
    }
    for objtype, (expected, count, first) in kinds.items():
        assert len(expected) == len(set(expected))
        present = [mujoco.mj_id2name(model, objtype, i) for i in range(first, count)]
        assert sorted(present) == sorted(expected)
        for name in expected:
            _id(model, objtype, name)
    # 3 accelerometers + per bogie 7 elements x 2 ends + 10 wheels x 2 sites
    assert model.nsite == 3 + 2 * (7 * 2 + 10 * 2)
    assert names.MR_DAMPERS == ("mr_front_vertical_R", "mr_front_lateral", "mr_front_vertical_L",
                                "mr_rear_vertical_R", "mr_rear_lateral", "mr_rear_vertical_L")
    for bogie in names.BOGIES:  # joint order = qpos order: free joint then its 10 wheels
        j = model.joint(names.free_joint(bogie)).id
        assert [model.joint(j + 1 + k).name for k in range(10)] == [
            names.spin_joint(bogie, t) for t in names.WHEELS]


def test_committed_files_match_the_parameters(params):
    # scene.xml: tests/test_export.py::test_committed_scene_is_generated
    assert (MJCF_DIR / "monorail.xml").read_text() == mjcf.build_mjcf(params)


def test_write_files_round_trip(tmp_path, params):
    written = mjcf.write_files(None, tmp_path)
    assert sorted(p.name for p in written) == ["monorail.xml"]
    assert (tmp_path / "monorail.xml").read_text() == mjcf.build_mjcf(params)


def test_masses(model, params):
    body = _id(model, mujoco.mjtObj.mjOBJ_BODY, names.CAR_BODY)
    assert model.body_mass[body] == 14220.0
    assert model.body_subtreemass[body] == 14220.0
    run, side = params.tires.running.mass, params.tires.guide.mass
    for bogie in names.BOGIES:
        b = _id(model, mujoco.mjtObj.mjOBJ_BODY, bogie)
        assert model.body_subtreemass[b] == pytest.approx(6200.0, abs=1e-9)
        assert model.body_mass[b] == pytest.approx(6200.0 - 4 * run - 6 * side, abs=1e-9)
        assert model.body(names.wheel(bogie, "run_FL")).mass[0] == run
        assert model.body(names.wheel(bogie, "stab_R")).mass[0] == side
    assert model.body_subtreemass[0] == pytest.approx(14220.0 + 2 * 6200.0, abs=1e-9)


def _inertia_about(model, data, bodies, point):
    """Sum of body inertias about a world point, world axes."""
    total = np.zeros((3, 3))
    for b in bodies:
        rot = data.ximat[b].reshape(3, 3)
        r = data.xipos[b] - point
        m = model.body_mass[b]
        total += rot @ np.diag(model.body_inertia[b]) @ rot.T
        total += m * (r @ r * np.eye(3) - np.outer(r, r))
    return total


def test_bogie_assembly_inertia_equals_parameters(model, home, params):
    # frame + 10 wheels about the bogie COG must give back the assembly estimate
    for bogie in names.BOGIES:
        b = model.body(bogie).id
        subtree = [i for i in range(model.nbody) if i == b or model.body_parentid[i] == b]
        assert len(subtree) == 11
        np.testing.assert_allclose(home.subtree_com[b], home.xpos[b], atol=1e-12)
        inertia = _inertia_about(model, home, subtree, home.xpos[b])
        expected = np.diag([params.bogie.Ixx, params.bogie.Iyy, params.bogie.Izz])
        np.testing.assert_allclose(inertia, expected, atol=1e-6)
    car = model.body(names.CAR_BODY).id
    np.testing.assert_allclose(_inertia_about(model, home, [car], home.xpos[car]),
                               np.diag([27000.0, 280000.0, 270000.0]), atol=1e-6)


def test_wheel_inertia_hand_computed(model):
    # running tire: spin 18 about y, transverse 18/2 + 150 * 0.3^2 / 12 = 10.125
    rot = model.body("bogie_front/run_FL")
    frame = np.diag(_world_inertia_at_home(model, rot.id))
    np.testing.assert_allclose(frame, [10.125, 18.0, 10.125], atol=1e-9)
    # guide tire: spin 3 about z, transverse 3/2 + 50 * 0.2^2 / 12 = 1.6666...
    guide = model.body("bogie_front/guide_FL")
    np.testing.assert_allclose(np.diag(_world_inertia_at_home(model, guide.id)),
                               [1.5 + 50 * 0.04 / 12, 1.5 + 50 * 0.04 / 12, 3.0], atol=1e-9)


def _world_inertia_at_home(model, body):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    rot = data.ximat[body].reshape(3, 3)
    return rot @ np.diag(model.body_inertia[body]) @ rot.T


def test_home_keyframe_positions(model, home, params):
    g = params.geometry
    np.testing.assert_allclose(model.key("home").qpos, model.qpos0, atol=0)
    np.testing.assert_allclose(home.body(names.CAR_BODY).xpos, [0, 0, 1.515], atol=1e-12)
    np.testing.assert_allclose(home.body("bogie_front").xpos, [4.8, 0, 0.53], atol=1e-12)
    np.testing.assert_allclose(home.body("bogie_rear").xpos, [-4.8, 0, 0.53], atol=1e-12)
    r_run, r_side = params.tires.running.radius, params.tires.guide.radius
    for bogie, xb in (("bogie_front", g.Lx1), ("bogie_rear", -g.Lx2)):
        for tire, sx, sy in (("run_FL", 1, 1), ("run_FR", 1, -1), ("run_RL", -1, 1),
                             ("run_RR", -1, -1)):
            name = names.wheel(bogie, tire)
            # running tires just touch the beam top (z = 0) at y = +-Ly4
            np.testing.assert_allclose(home.site(f"{name}/contact").xpos,
                                       [xb + sx * 0.75, sy * 0.17, 0.0], atol=1e-12)
            np.testing.assert_allclose(home.site(f"{name}/centre").xpos,
                                       [xb + sx * 0.75, sy * 0.17, r_run], atol=1e-12)
        for tire, sx, sy, z in (("guide_FL", 1, 1, -0.3075), ("guide_RR", -1, -1, -0.3075),
                                ("stab_L", 0, 1, -1.2775), ("stab_R", 0, -1, -1.2775)):
            name = names.wheel(bogie, tire)
            # side tires just touch the beam faces y = +-0.425
            np.testing.assert_allclose(home.site(f"{name}/contact").xpos,
                                       [xb + sx * 1.25, sy * 0.425, z], atol=1e-12)
            np.testing.assert_allclose(home.site(f"{name}/centre").xpos,
                                       [xb + sx * 1.25, sy * (0.425 + r_side), z], atol=1e-12)
            # the contact frame's z axis is the beam face's outward normal
            zaxis = home.site(f"{name}/contact").xmat.reshape(3, 3)[:, 2]
            np.testing.assert_allclose(zaxis, [0, sy, 0], atol=1e-12)


def test_attachment_sites(home, params):
    g, d = params.geometry, params.mr_dampers
    z_s = 0.53 + 0.1  # the secondary-suspension plane: Lz6 + Lz2 = body COG - Lz1
    h, lv = g.air_spring_height, d.vertical_length
    for bogie, pos, xb in (("bogie_front", "front", 4.8), ("bogie_rear", "rear", -4.8)):
        expected = {
            f"{bogie}/air_spring_L/top": [xb, 0.949, z_s + h / 2],
            f"{bogie}/air_spring_L/bottom": [xb, 0.949, z_s - h / 2],
            f"{bogie}/air_spring_R/top": [xb, -0.949, z_s + h / 2],
            f"{bogie}/air_spring_R/bottom": [xb, -0.949, z_s - h / 2],
            f"{bogie}/lateral_spring/top": [xb, g.lateral_spring_length / 2, z_s],
            f"{bogie}/lateral_spring/bottom": [xb, -g.lateral_spring_length / 2, z_s],
            f"{bogie}/traction/top": [xb + g.traction_link_length / 2, 0, z_s],
            f"{bogie}/traction/bottom": [xb - g.traction_link_length / 2, 0, z_s],
            f"mr_{pos}_vertical_R/top": [xb, -d.a, z_s + lv / 2],
            f"mr_{pos}_vertical_R/bottom": [xb, -d.a, z_s - lv / 2],
            f"mr_{pos}_vertical_L/top": [xb, d.b, z_s + lv / 2],
            f"mr_{pos}_vertical_L/bottom": [xb, d.b, z_s - lv / 2],
            f"mr_{pos}_lateral/top": [xb, d.lateral_length / 2, z_s],
            f"mr_{pos}_lateral/bottom": [xb, -d.lateral_length / 2, z_s],
        }
        for site, xyz in expected.items():
            np.testing.assert_allclose(home.site(site).xpos, xyz, atol=1e-12, err_msg=site)
            carrier = names.CAR_BODY if site.endswith("/top") else bogie
            assert home.model.site(site).bodyid[0] == home.model.body(carrier).id
    for accel, x in (("accel_front", 4.8), ("accel_centre", 0.0), ("accel_rear", -4.8)):
        np.testing.assert_allclose(home.site(f"car_body/{accel}").xpos, [x, 0, g.floor_height],
                                   atol=1e-12)


def test_spin_sign_convention(model, params):
    # README: forward rolling = positive spin for running and right side tires, negative
    # for left side tires. Rolling means the wheel's material point at the contact is at rest.
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    speed = 10.0
    for bogie in names.BOGIES:
        data.qvel[model.joint(names.free_joint(bogie)).dofadr[0]] = speed
        for tire in names.WHEELS:
            group = "running" if tire.startswith("run") else "guide"
            sign = -1.0 if group == "guide" and tire.endswith("L") else 1.0
            radius = getattr(params.tires, group).radius
            data.qvel[model.joint(names.spin_joint(bogie, tire)).dofadr[0]] = sign * speed / radius
    mujoco.mj_forward(model, data)
    jacp = np.zeros((3, model.nv))
    for bogie in names.BOGIES:
        for tire in names.WHEELS:
            wheel = names.wheel(bogie, tire)
            point = data.site(f"{wheel}/contact").xpos
            mujoco.mj_jac(model, data, jacp, None, point, model.body(wheel).id)
            np.testing.assert_allclose(jacp @ data.qvel, 0.0, atol=1e-9, err_msg=wheel)


def test_collisions_off(model):
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert not model.geom_contype.any() and not model.geom_conaffinity.any()
    assert set(model.geom_group) == {2}
    assert model.opt.timestep == 0.001
    np.testing.assert_array_equal(model.opt.gravity, [0, 0, -G])
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    assert not model.dof_damping.any()


def test_mass_matrix_has_no_coupling_between_root_bodies(model, home, params):
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, home, full)  # mujoco 4.0: (m, d, dst); mjData.qM is gone
    car = model.joint(names.free_joint(names.CAR_BODY)).dofadr[0]
    block = full[car:car + 6, car:car + 6]
    np.testing.assert_allclose(block, np.diag([14220.0] * 3 + [27000.0, 280000.0, 270000.0]),
                               atol=1e-6)
    others = np.delete(np.arange(model.nv), np.arange(car, car + 6))
    assert not full[np.ix_(np.arange(car, car + 6), others)].any()
    front = model.joint(names.free_joint("bogie_front")).dofadr[0]
    rear = model.joint(names.free_joint("bogie_rear")).dofadr[0]
    assert not full[front:front + 16, rear:rear + 16].any()
    np.testing.assert_allclose(np.diag(full)[front:front + 3], 6200.0, atol=1e-9)


def test_free_fall_at_g(model):
    # no forces but gravity: every free body falls at g, no wheel spins, nothing else moves.
    # Semi-implicit Euler: v_n = -g n h, z_n = z_0 - g h^2 n (n + 1) / 2. The suspension's
    # bushings are passive-force plugins of the model, the MR dampers actuator plugins:
    # switched off here.
    model = copy.copy(model)
    model.opt.disableflags |= (mujoco.mjtDisableBit.mjDSBL_SPRING
                               | mujoco.mjtDisableBit.mjDSBL_DAMPER
                               | mujoco.mjtDisableBit.mjDSBL_ACTUATION)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    expected = np.zeros(model.nv)
    for body in (names.CAR_BODY, *names.BOGIES):
        expected[model.joint(names.free_joint(body)).dofadr[0] + 2] = -G
    np.testing.assert_allclose(data.qacc, expected, atol=1e-9)
    n, h = 500, model.opt.timestep
    start = data.xpos.copy()
    for _ in range(n):
        mujoco.mj_step(model, data)
    mujoco.mj_kinematics(model, data)  # xpos after mj_step is that of the step's start
    drop = G * h**2 * n * (n + 1) / 2
    np.testing.assert_allclose(data.xpos[1:] - start[1:], [[0, 0, -drop]] * (model.nbody - 1),
                               atol=1e-9)
    assert data.ncon == 0 and data.nefc == 0


def test_vehicle_centre_of_mass_falls_at_g_with_its_suspension(model):
    # with the bushings on, body and bogies push each other (the air springs' preload),
    # but internal forces cancel: the centre of mass of the whole vehicle falls at g.
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    assert np.abs(data.qfrc_passive).max() > 1e5  # the air springs carry the car body
    start = data.subtree_com[0].copy()
    n, h = 500, model.opt.timestep
    for _ in range(n):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    drop = G * h**2 * n * (n + 1) / 2
    np.testing.assert_allclose(data.subtree_com[0] - start, [0, 0, -drop], atol=1e-9)


def _warnings(data) -> dict[str, int]:
    return {mujoco.mjtWarning(i).name: data.warning[i].number
            for i in range(mujoco.mjtWarning.mjNWARNING.value) if data.warning[i].number}


def test_scene_loads_and_steps_with_random_inputs():
    # Menagerie model_test.py style: 1 s of random forces, no MuJoCo warning allowed
    model = mujoco.MjModel.from_xml_path(str(MJCF_DIR / "scene.xml"))
    assert model.nv == 38
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)  # riding its test beam
    rng = np.random.default_rng(0)
    scale = np.maximum(model.body_mass, 1.0)[:, None]
    steps = round(1.0 / model.opt.timestep)
    for _ in range(steps):
        mujoco.mj_step1(model, data)
        data.xfrc_applied[:, :3] = rng.normal(0.0, 2.0, (model.nbody, 3)) * scale
        data.xfrc_applied[:, 3:] = rng.normal(0.0, 1.0, (model.nbody, 3)) * scale
        data.qfrc_applied[:] = rng.normal(0.0, 50.0, model.nv)
        mujoco.mj_step2(model, data)
    assert data.time == pytest.approx(1.0)
    assert not _warnings(data)
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()


def test_readme_exists():
    readme = MJCF_DIR / "README.md"
    text = readme.read_text()
    for word in ("38", "Appendix B", "estimate", "home", "bogie_front/run_FL"):
        assert word in text


def test_layout_wheels_symmetric(params):
    ws = layout.wheels(params)
    assert [w.tire for w in ws] == list(names.WHEELS)
    # mirror symmetry is what makes the bogie frame's products of inertia vanish
    total = sum(w.mass * w.centre[[0, 1]] for w in ws)
    np.testing.assert_allclose(total, 0.0, atol=1e-12)


PUBLIC = [load_params, mjcf.build_mjcf, mjcf.build_scene_mjcf, mjcf.build_model,
          mjcf.write_files, layout.wheels, layout.bogie_frame]


@pytest.mark.parametrize("func", PUBLIC, ids=lambda f: f.__name__)
def test_public_docstrings(func):
    doc = inspect.getdoc(func)
    summary = doc.splitlines()[0]
    assert len(summary) < 64 and summary.endswith(".")
    for section in ("Parameters", "Returns"):
        assert f"{section}\n----------" in doc or f"{section}\n-------" in doc
    for name in inspect.signature(func).parameters:
        assert f"{name} :" in doc, name
