"""The ``monorail.track_motion`` sensor against the numpy reference ``body_motion``.

The recorded motion of the car body and the bogies relative to the track (station, offsets
in the canted track frame, roll, pitch, yaw) and the floor accelerometers in the track axes
are the sensor's; ``channels.body_motion`` computes the same from ``qpos`` in numpy with
the Python alignment. On random states along a route with a straight, a clothoid and a
canted circle, the two agree to round-off.
"""

from __future__ import annotations

import warnings

import mujoco
import numpy as np
import pytest

from monorail_sim.full.channels import BODIES, body_motion, quat_to_mat
from monorail_sim.full.cosim import CoSimulation
from monorail_sim.scenario import loads
from monorail_sim.vehicle import names

ROUTE = ("name: t\nspeed: 15.0\nsettle: 0.2\ntrack:\n  segments:\n"
         "    - {type: straight, length: 20}\n    - {type: transition, length: 40}\n"
         "    - {type: circular, length: 200, radius: 150, cant: 0.08, hand: left}\n")


@pytest.fixture(scope="module")
def sim():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return CoSimulation(loads(ROUTE, "test.yaml"))




def test_sensor_motion_equals_the_numpy_reference_on_random_states(sim):
    m = sim.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(7)
    start = sim.data.qpos.copy()
    got, want, accel_got, accel_want = [], [], [], []
    for station in np.linspace(sim.run_in - 5.0, sim.run_in + 250.0, 60):
        # the settled vehicle carried along the route: each body translated and turned
        # with the track's plan pose, then perturbed
        d.qpos[:] = start
        there, here = sim.alignment.evaluate([station]), sim.alignment.evaluate([sim.run_in])
        x, y, x0, y0 = there.x, there.y, here.x, here.y
        turn_angle = there.heading[0] - here.heading[0]
        c, s = np.cos(turn_angle), np.sin(turn_angle)
        turn = np.array([np.cos(0.5 * turn_angle), 0, 0, np.sin(0.5 * turn_angle)])
        for body in BODIES:
            a = m.jnt_qposadr[m.joint(names.free_joint(body)).id]
            px, py = d.qpos[a] - x0[0], d.qpos[a + 1] - y0[0]
            d.qpos[a:a + 2] = (x[0] + c * px - s * py, y[0] + s * px + c * py)
            q = np.empty(4)
            mujoco.mju_mulQuat(q, turn, d.qpos[a + 3:a + 7].copy())
            d.qpos[a:a + 3] += rng.normal(0.0, [0.02, 0.05, 0.05])
            q += rng.normal(0.0, 0.02, 4)
            d.qpos[a + 3:a + 7] = q / np.linalg.norm(q)
        d.plugin_state[:] = sim.data.plugin_state
        sim_state = sim.model.sensor_plugin[m.sensor("track_motion").id]
        first_state = m.plugin_stateadr[sim_state]
        d.plugin_state[first_state:first_state + 2 * len(BODIES):2] = station  # Newton starts
        mujoco.mj_forward(m, d)
        row = d.sensordata[None, :].copy()
        mo = sim.record.motion(row)
        assert mo.ok[0]
        got.append(np.stack([mo.station, mo.lateral, mo.vertical, mo.roll, mo.pitch, mo.yaw]))
        ref = body_motion(sim.alignment, d.qpos[None, :], sim.record.qpos_adr)
        want.append(np.stack([ref.station, ref.lateral, ref.vertical, ref.roll, ref.pitch,
                              ref.yaw]))
        # the accelerometers' readings in the track axes at the car body's station
        R = quat_to_mat(d.qpos[None, sim.record.qpos_adr[0] + 3:sim.record.qpos_adr[0] + 7])[0]
        T = ref.axes[0, 0]
        for a in names.ACCELEROMETERS:
            sensor = m.sensor(f"{names.CAR_BODY}/{a}")
            accel_want.append(T.T @ (R @ d.sensordata[sensor.adr[0]:sensor.adr[0] + 3]))
        track = m.sensor("track_motion")
        first = track.adr[0] + 6 * len(BODIES)
        accel_got.append(row[0, first:first + 9].reshape(3, 3))
    got, want = np.array(got), np.array(want)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    # the perturbations were real: lateral offsets of centimetres, rolls of degrees
    assert np.abs(want[:, 1]).max() > 0.03 and np.abs(want[:, 3]).max() > 0.01
    np.testing.assert_allclose(np.concatenate(accel_got), np.array(accel_want), rtol=0,
                               atol=1e-9)


def test_a_body_off_the_route_is_flagged_not_projected(sim):
    m = sim.model
    d = mujoco.MjData(m)
    d.qpos[:] = sim.data.qpos
    d.plugin_state[:] = sim.data.plugin_state
    a = m.jnt_qposadr[m.joint(names.free_joint(names.BOGIES[1])).id]
    d.qpos[a] = -50.0  # behind the run-in's start
    mujoco.mj_forward(m, d)
    mo = sim.record.motion(d.sensordata[None, :].copy())
    assert not mo.ok[0]
    track = m.sensor("track_motion")
    assert d.sensordata[track.adr[0] + track.dim[0] - 1] == 2  # the rear bogie


@pytest.mark.parametrize("changes, match", [
    ({"bodies": None}, "key 'bodies': missing"),
    ({"bodies": "car_body nobody"}, "key 'bodies': no body named 'nobody'"),
    ({"accelerometers": "guideway"}, "key 'accelerometers': sensor 'guideway' is not an "
                                     "accelerometer"),
    ({"straight_beam_m": "0 100"}, "key 'guideway_file': give either guideway_file or "
                                   "straight_beam_m"),
    ({"guideway_file": None, "straight_beam_m": "0 -3"}, "key 'straight_beam_m': length must "
                                                         "be > 0"),
])
def test_bad_attribute_fails_the_compile_naming_plugin_instance_and_key(sim, changes, match):
    from monorail_sim.full.channels import track_motion_config
    from monorail_sim.vehicle.mjcf import build_mjcf

    config = {**track_motion_config(sim.guideway_file), **changes}
    config = {k: v for k, v in config.items() if v is not None}
    text = build_mjcf(sim.params, sim.tires.plugin_config(sim.guideway_file), track=config)
    with pytest.raises(ValueError, match=f"plugin monorail.track_motion, instance "
                                         f"'track_motion', {match}"):
        mujoco.MjModel.from_xml_string(text)


def test_no_accelerometers_is_a_dash(sim):
    from monorail_sim.full.channels import track_motion_config
    from monorail_sim.vehicle.mjcf import build_model

    config = {**track_motion_config(sim.guideway_file), "accelerometers": "-"}
    m = build_model(sim.params, sim.tires.plugin_config(sim.guideway_file), track=config)
    assert m.sensor("track_motion").dim[0] == 6 * len(BODIES) + 1
