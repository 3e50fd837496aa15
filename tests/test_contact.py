"""Compiled contact kinematics and suspension forces against their numpy references, on
the states of a real run (transition, cant, roughness), and the deflection rate against a
finite difference of the deflection."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from monorail_sim import contact
from monorail_sim.full.cosim import CoSimulation
from monorail_sim.scenario import loads, override
from monorail_sim.track.roughness import SURFACES, RoughnessTable

ROUTE = """name: c
speed: 12.0
track:
  segments:
    - {type: straight, length: 10}
    - {type: transition, length: 30}
    - {type: circular, length: 100, radius: 100, cant: 0.08, hand: left}
roughness:
  running: {psd: iso8608, class: B}
  guide: {psd: iso8608, level: 1.5e-6}
  stabilizing: {psd: lee2005}
settle: 0.5
"""


@pytest.fixture(scope="module")
def sim():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = CoSimulation(loads(ROUTE, "c.yaml"))
    for _ in range(1500):  # 1.5 s: into the transition, the bogies yawed and rolled
        s.step()
    return s


def _reference(sim):
    d, m = sim.data, sim.model
    z, dz, s0, ds = sim._rough
    table = RoughnessTable(SURFACES, s0, ds, z, dz)
    return contact.contact_reference(sim.alignment, table, d.xipos, d.xmat, d.cvel,
                                     d.subtree_com, m.body_rootid, sim.tires,
                                     s_guess=sim._station)


def test_contact_plugin_matches_reference_on_the_run(sim):
    import mujoco

    mujoco.mj_forward(sim.model, sim.data)  # the plugin's outputs for the state now
    ref = _reference(sim)
    np.testing.assert_allclose(sim._station, ref["station"], rtol=0, atol=1e-9)
    for key in ("delta", "delta_rate", "v_lat", "v_long", "v_roll"):
        np.testing.assert_allclose(sim._kin[key], ref[key], rtol=1e-9, atol=1e-9, err_msg=key)
    np.testing.assert_allclose(sim._frame, ref["frame"], rtol=0, atol=1e-9)


# rough: the profile's third derivative (up to 10 cycles/m at 12 m/s) makes the midpoint
# rule's O(dt^2) error about 3 mm/s at 1 ms, so that case runs at 0.1 ms
@pytest.mark.parametrize("rough, step, tol", [(True, 1e-4, 1e-4), (False, 1e-3, 1e-6)],
                         ids=["rough", "smooth"])
def test_deflection_rate_is_the_derivative_of_deflection(rough, step, tol):
    """The rate is the approach to the fixed, canted, warped and rough surface.

    MuJoCo's Euler moves q along a straight chord with the new velocity v1, so the
    difference quotient of the deflection over one step equals the rate at the chord's
    midpoint with v1 to second order in the step (a first-order comparison would see the
    chord's own V^2 kappa dt / 2 against the curving track).
    """
    import mujoco

    text = ROUTE if rough else ROUTE.split("roughness:")[0] + "settle: 0.5\n"
    text += f"physics_step: {step}\n"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = CoSimulation(loads(text, "c.yaml"))
    for _ in range(int(round(1.5 / step))):
        s.step()
    m, d = s.model, s.data
    mujoco.mj_forward(m, d)  # the contact plugin's outputs for this state
    q0, delta0 = d.qpos.copy(), s._kin["delta"].copy()
    s.step()
    mujoco.mj_forward(m, d)
    q1, v1, delta1 = d.qpos.copy(), d.qvel.copy(), s._kin["delta"].copy()
    fd = (delta1 - delta0) / s.dt
    mid = q0.copy()
    mujoco.mj_integratePos(m, mid, v1, 0.5 * s.dt)
    d.qpos[:], d.qvel[:] = mid, v1
    mujoco.mj_forward(m, d)
    rate = s._kin["delta_rate"]
    assert np.max(np.abs(rate)) > 1e-3  # the tires do move
    np.testing.assert_allclose(rate, fd, rtol=0, atol=tol)
    d.qpos[:] = q1


def _random_states(sim, n, seed):
    """The settled state with random displacements (mm, mrad) and velocities (cm/s)."""
    import mujoco

    m, d = sim.model, sim.data
    rng = np.random.default_rng(seed)
    q0, v0 = d.qpos.copy(), d.qvel.copy()
    for _ in range(n):
        d.qpos[:] = q0
        mujoco.mj_integratePos(m, d.qpos, rng.normal(0.0, 2e-3, m.nv), 1.0)
        d.qvel[:] = v0 + rng.normal(0.0, 5e-2, m.nv)
        mujoco.mj_forward(m, d)
        yield
    d.qpos[:], d.qvel[:] = q0, v0
    mujoco.mj_forward(m, d)


def _generalised(m, d, wrenches):
    import mujoco

    q = np.zeros(m.nv)
    for b in np.flatnonzero(np.any(wrenches != 0.0, axis=1)):
        mujoco.mj_applyFT(m, d, wrenches[b, :3].copy(), wrenches[b, 3:].copy(),
                          d.xipos[b].copy(), int(b), q)
    return q


@pytest.fixture(scope="module")
def vehicle(sim):
    """The vehicle without the guideway contact: its passive forces are the bushings'."""
    import mujoco

    from monorail_sim.vehicle.mjcf import build_model

    m = build_model(sim.params)
    return m, mujoco.MjData(m)


def _copy_state(sim, vehicle):
    import mujoco

    m, d = vehicle
    d.qpos[:], d.qvel[:] = sim.data.qpos, sim.data.qvel
    mujoco.mj_forward(m, d)
    return m, d


def test_bushing_plugin_matches_reference_on_random_states(sim, vehicle):
    """monorail.bushing against the numpy law of suspension.py: every element's
    deflection, rate and force (its sensor) and the generalised force it applies
    (qfrc_passive of the vehicle without the guideway contact)."""
    sp = sim.suspension
    for _ in _random_states(sim, 5, seed=3):
        m, d = _copy_state(sim, vehicle)
        ref_d, ref_v, ref_f = sp.reference_forces(d.site_xpos, d.xipos, d.xmat, d.cvel,
                                                  d.subtree_com, m.body_rootid)
        got_d, got_v, got_f = sp.outputs(d.sensordata)
        np.testing.assert_allclose(got_d, ref_d, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(got_v, ref_v, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(got_f, ref_f, rtol=1e-9, atol=1e-9)
        assert np.abs(got_f).max() > 3e4  # the air springs carry the car body
        ref_q = _generalised(m, d, sp.reference_wrenches(d.site_xpos, d.xipos, d.xmat, d.cvel,
                                                         d.subtree_com, m.body_rootid))
        scale = np.abs(ref_q).max()
        np.testing.assert_allclose(d.qfrc_passive, ref_q, rtol=0, atol=1e-9 * scale)


def test_suspension_forces_are_internal_in_force_and_moment(sim, vehicle):
    """Body-bogie elements act equal and opposite along one line: the resultant force and
    the resultant moment about any point vanish (Newton's third law, strong form), so
    the suspension's generalised force does no work on any rigid motion of the whole
    vehicle (a translation, a rotation about the world origin)."""
    for _ in _random_states(sim, 3, seed=4):
        m, d = _copy_state(sim, vehicle)
        q = d.qfrc_passive.copy()
        assert np.abs(q).max() > 1e3
        for k in range(3):
            e = np.eye(3)[k]
            translation, rotation = np.zeros(m.nv), np.zeros(m.nv)
            for body in ("car_body", "bogie_front", "bogie_rear"):
                dof = m.jnt_dofadr[m.joint(f"{body}/free").id]
                bid = m.body(body).id
                translation[dof:dof + 3] = e
                rotation[dof:dof + 3] = np.cross(e, d.xpos[bid])
                rotation[dof + 3:dof + 6] = d.xmat[bid].reshape(3, 3).T @ e
            scale = np.abs(q).sum() * (1.0 + np.abs(d.xpos).max())
            assert abs(q @ translation) <= 1e-12 * scale
            assert abs(q @ rotation) <= 1e-12 * scale


TIRE_SETS = {"scenario": None,
             "magic_formula": {g: "magic_formula" for g in ("running", "guide", "stabilizing")},
             "fiala": {g: "fiala" for g in ("running", "guide", "stabilizing")},
             "linear": {g: "linear" for g in ("running", "guide", "stabilizing")}}


@pytest.fixture(scope="module", params=list(TIRE_SETS))
def plugin(sim, request):
    """The vehicle with ``monorail.guideway_contact`` on the run's guideway file, with the
    scenario's tire models or one model for every group."""
    import mujoco

    from monorail_sim.tireset import TireSet
    from monorail_sim.vehicle.mjcf import build_model

    tires = sim.tires
    if TIRE_SETS[request.param] is not None:
        spec = override(sim.scenario, {f"tires.{g}": v
                                       for g, v in TIRE_SETS[request.param].items()}).tires
        tires = TireSet.build(sim.model, sim.params, spec, float(sim.scenario.preload))
    m = build_model(sim.params, tires.plugin_config(sim.guideway_file))
    m.opt.timestep = sim.dt
    return m, mujoco.MjData(m), tires


def test_guideway_contact_plugin_matches_reference_on_random_states(sim, plugin):
    """Every tire of the plugin against contact_reference (kinematics) and the numpy tire
    models with the numpy slip update (forces), on random states of a run in a canted
    transition with roughness, to 1e-9 relative."""
    import mujoco

    from monorail_sim.tires import slip as slip_mod

    m, d, tires = plugin
    n = tires.n
    inst = int(m.sensor_plugin[m.sensor("guideway").id])
    adr = int(m.plugin_stateadr[inst])
    sensor = int(m.sensor_adr[m.sensor("guideway").id])
    rng = np.random.default_rng(7)
    for _ in _random_states(sim, 4, seed=5):
        ref = _reference(sim)
        d.qpos[:], d.qvel[:] = sim.data.qpos, sim.data.qvel
        u_lat, u_long = rng.normal(0, 1e-3, n), rng.normal(0, 1e-3, n)
        state = d.plugin_state[adr:adr + 4 * n].reshape(n, 4)
        state[:, 0], state[:, 1], state[:, 2], state[:, 3] = u_lat, u_long, ref["station"], 0
        mujoco.mj_forward(m, d)
        out = d.sensordata[sensor:sensor + 25 * n + 1]
        block = out[:-1].reshape(25, n)
        assert out[-1] == -1
        np.testing.assert_allclose(block[8], ref["station"], rtol=0, atol=1e-9)
        for row, key in ((4, "delta"), (9, "delta_rate"), (10, "v_lat"), (11, "v_long"),
                         (12, "v_roll")):
            np.testing.assert_allclose(block[row], ref[key], rtol=1e-9, atol=1e-12,
                                       err_msg=key)
        np.testing.assert_allclose(block[13:].T, ref["frame"], rtol=0, atol=1e-12)
        for group, g in tires.slices.items():
            sig_lat, sig_long = tires.sigma[group]
            st = slip_mod.SlipState(g.stop - g.start)
            st.u_lat[:], st.u_long[:] = u_lat[g], u_long[g]
            sl = slip_mod.update(st, ref["v_lat"][g], ref["v_long"][g], ref["v_roll"][g],
                                 sim.dt, sig_lat, sig_long)
            f = tires.models[group].forces(ref["delta"][g], ref["delta_rate"][g], *sl)
            np.testing.assert_allclose(block[5, g], sl[0], rtol=1e-9, atol=1e-15)
            np.testing.assert_allclose(block[6, g], sl[1], rtol=1e-9, atol=1e-15)
            for row, key in ((0, "Fn"), (1, "Fx"), (2, "Fy"), (3, "Mz")):
                scale = np.abs(getattr(f, key)).max() + 1.0
                np.testing.assert_allclose(block[row, g], getattr(f, key), rtol=1e-9,
                                           atol=1e-9 * scale, err_msg=f"{group} {key}")
        assert block[0].max() > 1e4  # the running tires carry the vehicle


@pytest.mark.parametrize("changes, match", [
    ({"max_deflection_m": None}, "key 'max_deflection_m': missing"),
    ({"max_deflection_m": "0"}, "key 'max_deflection_m': value 0 is outside"),
    ({"max_deflection_m": "0.5 0.5"}, "key 'max_deflection_m': expected 20 numbers, got 2"),
    ({"radius_m": "nan " * 20}, "key 'radius_m': value nan is outside"),
    ({"wheels": "nowhere"}, "key 'wheels': no body named 'nowhere'"),
])
def test_bad_contact_attribute_fails_the_compile_naming_plugin_instance_and_key(sim, changes,
                                                                               match):
    import mujoco

    from monorail_sim.vehicle.mjcf import build_mjcf

    config = {**sim.tires.plugin_config(sim.guideway_file), **changes}
    config = {k: v.strip() for k, v in config.items() if v is not None}
    with pytest.raises(ValueError, match=f"plugin monorail.guideway_contact, instance "
                                         f"'guideway', {match}"):
        mujoco.MjModel.from_xml_string(build_mjcf(sim.params, config))


def test_a_tire_past_its_deflection_limit_is_flagged_by_the_plugin(sim):
    """The status says which tire is compressed beyond its max_deflection_m: n + i."""
    import mujoco

    from monorail_sim.vehicle.mjcf import build_model, config_numbers

    config = sim.tires.plugin_config(sim.guideway_file)
    limits = sim.tires.max_deflection.copy()
    limits[5] = 1e-3  # below tire 5's static deflection
    config["max_deflection_m"] = config_numbers(limits)
    m = build_model(sim.params, config)
    d = mujoco.MjData(m)
    d.qpos[:] = sim.data.qpos
    mujoco.mj_forward(m, d)
    sensor = m.sensor("guideway")
    n = sim.tires.n
    assert d.sensordata[sensor.adr[0] + sensor.dim[0] - 1] == n + 5
    assert d.sensordata[sensor.adr[0] + contact.sensor_block("deflection") * n + 5] > 1e-3
