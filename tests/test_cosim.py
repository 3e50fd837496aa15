"""The full vehicle in the co-simulation loop: equilibrium, straight running, steady
curving, divergence and energy (checks against closed forms and static balances)."""

from __future__ import annotations

import dataclasses
import warnings

import mujoco
import numpy as np
import pytest

from monorail_sim.full.cosim import CoSimulation, DivergenceError, Switches
from monorail_sim.scenario import loads
from monorail_sim.vehicle import names
from monorail_sim.vehicle.params import load_params

G = 9.81


def scenario(segments: str, speed: float = 15.0, extra: str = ""):
    text = f"name: t\nspeed: {speed}\ntrack:\n  segments:\n{segments}{extra}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return loads(text, "test.yaml")


STRAIGHT = "    - {type: straight, length: 200}\n"
CURVE = ("    - {type: straight, length: 20}\n    - {type: transition, length: 40}\n"
         "    - {type: circular, length: 400, radius: 200, cant: 0.05, hand: right}\n")


@pytest.fixture(scope="module")
def straight_run():
    sim = CoSimulation(scenario(STRAIGHT))
    return sim, sim.run(duration=2.0)


def test_static_equilibrium_loads(straight_run):
    sim, r = straight_run
    p = sim.params
    weight = float(np.sum(sim.model.body_mass)) * G
    fn = {w: r[f"tire/{w}/normal_force"][-1] for w in sim.tires.names}
    run = sim.tires.slices["running"]
    running = np.array(list(fn.values()))[run]
    assert running.sum() == pytest.approx(weight, rel=0.005)
    # split between the bogies by the car body's centre of mass (lever rule on Lx1, Lx2)
    g = p.geometry
    for bogie, share in (("bogie_front", g.Lx2), ("bogie_rear", g.Lx1)):
        expected = (p.body.mass * share / (g.Lx1 + g.Lx2) + p.bogie.mass) * G
        got = sum(fn[names.wheel(bogie, t)] for t in names.RUNNING_TIRES)
        assert got == pytest.approx(expected, rel=0.005)
    # guide and stabilizing tires carry the preload, left equal to right
    preload = float(sim.scenario.preload)
    for bogie in names.BOGIES:
        for tire in names.GUIDE_TIRES + names.STAB_TIRES:
            assert fn[names.wheel(bogie, tire)] == pytest.approx(preload, rel=0.02)
        for left, right in (("guide_FL", "guide_FR"), ("guide_RL", "guide_RR"),
                            ("stab_L", "stab_R")):
            assert fn[names.wheel(bogie, left)] == pytest.approx(fn[names.wheel(bogie, right)],
                                                                 rel=1e-6)


def test_straight_track_runs_centred_at_speed(straight_run):
    _, r = straight_run
    for bogie in names.BOGIES:
        assert np.max(np.abs(r[f"{bogie}/lateral"])) < 1e-3
    assert np.max(np.abs(r["car_body/roll"])) < 1e-4
    assert np.max(np.abs(r["speed"] - 15.0)) < 0.05


def test_steady_curve_unbalanced_acceleration_and_tire_force_balance():
    sim = CoSimulation(scenario(CURVE))
    r = sim.run(duration=11.0)  # 165 m: 105 m into the circle
    theta = np.arctan(0.05)
    a_nc = 15.0**2 / 200.0 * np.cos(theta) - G * np.sin(theta)  # thesis eq. 2.58
    steady = r.time > 9.0
    # an accelerometer reads the specific force: toward the outside is +y (left) here
    a_meas = -np.mean(r["car_body/accel_centre/track_y"][steady])
    assert a_meas == pytest.approx(a_nc, rel=0.05)
    # all tires together hold the vehicle on the curve: sum of track-frame lateral forces
    lateral = sim.tire_forces_world() @ sim.track_axes()[:, 1]
    mass = float(np.sum(sim.model.body_mass))
    assert -lateral.sum() == pytest.approx(mass * a_nc, rel=0.02)


def test_divergence_stops_with_time_body_and_state():
    # 20 m/s on a 40 m flat circle: a_nc = 10 m/s^2, far past every tire's preload
    segs = "    - {type: straight, length: 20}\n    - {type: circular, length: 200, radius: 40, hand: left}\n"
    sc = scenario(segs, speed=20.0, extra="settle: 0.5\n")
    sim = CoSimulation(sc)
    with pytest.raises(DivergenceError) as info:
        sim.run()
    err = info.value
    assert err.result.status == "diverged"
    assert 0 < err.result.time.size < int(sc.end_time / sc.physics_step)
    assert np.all(np.isfinite(err.result["car_body/lateral"]))
    text = str(err)
    assert "diverged at t = " in text and "bogie" in text and "car_body: s=" in text
    # the run checks the bodies' motion a block of rows at a time: it must stop at the
    # first row past the limit (reported after that row's step), keeping every row before
    t_stop = float(text.split("diverged at t = ")[1].split(" s")[0])
    assert err.result.time[-1] == pytest.approx(t_stop - 2 * sc.physics_step, abs=1e-9)
    off = np.abs(np.column_stack([err.result["bogie_front/lateral"],
                                  err.result["bogie_rear/lateral"]]))
    assert (off < 0.25).all() and off[-1].max() > 0.24  # it stopped at the crossing
    reported = [abs(float(v)) for v in text.split(" is [")[1].split("]")[0].split()]
    assert max(reported) >= 0.25


def test_energy_is_conserved_without_dissipation():
    """No damping, slip forces or drive: a vehicle released at rest above its equilibrium
    keeps its mechanical energy (kinetic + gravity + tire and suspension springs)."""
    p = load_params()
    tires = p.tires
    p = dataclasses.replace(
        p,
        suspension=dataclasses.replace(p.suspension, C1=0.0, C5=0.0, C6=0.0, C_traction=0.0),
        tires=dataclasses.replace(
            tires, running=dataclasses.replace(tires.running, C2=0.0),
            guide=dataclasses.replace(tires.guide, C3=0.0),
            stabilizing=dataclasses.replace(tires.stabilizing, C4=0.0)),
    )
    sc = scenario(STRAIGHT, speed=1.0, extra="settle: 0.0\ncontroller: uncontrolled\n")
    sim = CoSimulation(sc, params=p, switches=Switches(slip_forces=False, drive=False))
    m, d = sim.model, sim.data
    m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    d.qvel[:] = 0.0
    for body, lift in ((names.CAR_BODY, 0.02), ("bogie_front", 0.01), ("bogie_rear", 0.005)):
        d.qpos[m.jnt_qposadr[m.joint(f"{body}/free").id] + 2] += lift
    mujoco.mj_forward(m, d)
    k = {g: sim.tires.models[g].plugin_params[0] for g in sim.tires.slices}

    def energy():
        elastic = 0.0
        for g, sl in sim.tires.slices.items():
            delta = np.maximum(sim._kin["delta"][sl], 0.0)
            elastic += 0.5 * k[g] * float(np.sum(delta**2))
        elastic += sim.suspension.potential_energy(sim._susp["deflection"])
        return float(d.energy[0] + d.energy[1]) + elastic

    values = []
    for _ in range(10_000):  # 10 s
        sim.step()
        values.append(energy())
    values = np.array(values)
    # reference: the energy of the static equilibrium (oscillation energy = E - E_eq)
    sim_eq = CoSimulation(sc, params=p, switches=Switches(slip_forces=False, drive=False))
    sim_eq.model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    sim_eq.data.qvel[:] = 0.0
    mujoco.mj_forward(sim_eq.model, sim_eq.data)
    for _ in range(2):
        sim_eq.step()
    sim, d = sim_eq, sim_eq.data
    e_eq = energy()
    swing = values[0] - e_eq
    assert swing > 100.0  # the lift stores a few hundred joules
    assert np.max(np.abs(values - values[0])) < 0.01 * swing


def test_poses_recorded_at_pose_rate_in_route_coordinates(straight_run):
    sim, r = straight_run
    poses = r.poses
    assert poses.names[:3] == ("car_body", "bogie_front", "bogie_rear") and len(poses.names) == 23
    rate = float(sim.scenario.outputs.pose_rate)
    np.testing.assert_allclose(np.diff(poses.time), 1.0 / rate, atol=1e-9)
    # the car body's world x is its route station on this straight (station 0 at the origin)
    inside = poses.time <= r.time[-1]
    car = poses.pos[inside, 0]
    stations = np.interp(poses.time[inside], r.time, r["car_body/station"])
    np.testing.assert_allclose(car[:, 0], stations, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(poses.quat, axis=2), 1.0, atol=1e-9)


def test_stop_request_ends_run_as_interrupted_and_sinks_get_every_sample():
    class Sink:
        def __init__(self):
            self.rows, self.poses = 0, 0

        def write_samples(self, time, rows):
            self.rows += len(time)

        def write_poses(self, time, pos, quat):
            self.poses += len(time)

    sim = CoSimulation(scenario(STRAIGHT, extra="settle: 0.2\n"))
    sink = Sink()

    def progress(t, t_end):
        if t > 0.7:
            sim.stop_requested = True

    r = sim.run(duration=5.0, progress=progress, sinks=[sink])
    assert r.status == "interrupted" and "interrupted at t = " in r.message
    # passive dampers: MuJoCo steps a flush block (0.5 s) per call, the stop comes at the
    # end of the block in which it was asked for (some 12 ms of wall time)
    assert r.meta["time_reached"] == pytest.approx(1.0, abs=1e-9)
    assert sink.rows == r.time.size and sink.poses == r.poses.time.size


def test_first_stabilizing_tire_unloads_near_the_quasistatic_limit():
    """A 400 m clothoid at 12 m/s raises a_nc slowly (0.04 m/s^3) up to 1.44 m/s^2: the
    first stabilizing tire to lose its load must do so within 10 % of the a_nc that the
    quasi-static form (b) predicts at the preload (9.75 kN) and the curvature there."""
    from monorail_sim import quasistatic as qs

    v, radius, length = 12.0, 100.0, 400.0
    segs = (f"    - {{type: straight, length: 20}}\n    - {{type: transition, length: {length}}}\n"
            f"    - {{type: circular, length: 50, radius: {radius}, hand: right}}\n")
    sim = CoSimulation(scenario(segs, speed=v))
    r = sim.run(duration=(20 + length) / v)
    first = None
    for wheel in sim.tires.names:
        if "/stab_" in wheel:
            lost = np.nonzero(r[f"tire/{wheel}/normal_force"] <= 0.0)[0]
            if lost.size and (first is None or lost[0] < first[1]):
                first = (wheel, lost[0])
    assert first is not None, "no stabilizing tire lost its load"
    wheel, k = first
    station = r[f"{wheel.split('/')[0]}/station"][k]
    kappa = np.clip((station - 20.0) / length, 0.0, 1.0) / radius
    a_dynamic = v**2 * kappa  # no cant: eq. 2.58 at the bogie's own station
    a_b = qs.critical_acceleration(float(sim.scenario.preload), sim.params, "b", curvature=kappa)
    assert wheel.endswith("stab_R")  # the inner one (right-hand curve)
    assert a_dynamic == pytest.approx(a_b, rel=0.10)


def test_route_ending_on_a_circle_runs_out_on_the_same_circle():
    # the front guide tires lead the car body by 6 m: at the route's end they must not
    # meet a step in curvature or cant that the route does not have
    segs = ("    - {type: straight, length: 20}\n    - {type: transition, length: 30}\n"
            "    - {type: circular, length: 60, radius: 150, cant: 0.068, hand: right}\n")
    sim = CoSimulation(scenario(segs, speed=10.0, extra="settle: 0.5\ncontroller: uncontrolled\n"))
    r = sim.run()
    late = r.time > r.time[-1] - 2.0  # the last two seconds, on the circle
    assert np.ptp(r["bogie_front/roll"][late]) < 2e-3
    assert np.ptp(r["car_body/roll"][late]) < 2e-3


def test_open_loop_blocks_equal_the_step_by_step_loop(monkeypatch):
    """A controller that needs no samples (passive) runs in mujoco.rollout blocks with no
    Python per step; the same run stepped one step at a time gives the same rows, bit for
    bit, across block ends (0.5 s) and the pose rows between them."""
    import controllers.basic as basic

    segs = "    - {type: straight, length: 10}\n    - {type: transition, length: 30}\n"
    sc = scenario(segs, speed=12.0, extra="settle: 0.3\n")
    blocks = CoSimulation(sc).run(duration=1.3)
    monkeypatch.setattr(basic.Passive, "sampled", True)
    steps = CoSimulation(sc).run(duration=1.3)
    assert blocks.time.size == steps.time.size == 1300
    for name in blocks.channels:
        np.testing.assert_array_equal(blocks[name], steps[name], err_msg=name)
    np.testing.assert_array_equal(blocks.poses.pos, steps.poses.pos)
    np.testing.assert_allclose(blocks.time, steps.time, rtol=0, atol=1e-12)
