"""The 15-DOF reduced model in closed loop with the scenario's controller (issue 13).

Checked against closed forms (the steady reading of the floor accelerometers in a canted
circle), the dampers' energy balance, the control loop's own contract, and the full run
command (``model: reduced`` with ``blf`` writes damper forces and energy into summary.json).
"""

from __future__ import annotations

import contextlib
import json
import math
import warnings
from dataclasses import dataclass

import numpy as np
import pytest

from monorail_sim import reduced, scenario
from monorail_sim.reduced.elements import GRAVITY
from monorail_sim.run import run_scenario
from monorail_sim.vehicle import names

V, R, CANT = 15.0, 200.0, 0.05

CIRCLE = f"""
name: reduced_circle
model: reduced
speed: {V}
track:
  segments:
    - {{type: straight, length: 20}}
    - {{type: transition, length: 60}}
    - {{type: circular, length: 220, radius: {R}, cant: {CANT}, hand: right}}
controller: passive
"""

ROUGH = """
name: reduced_rough
model: reduced
speed: 15.0
track:
  segments:
    - {type: straight, length: 120}
roughness:
  running: {psd: iso8608, class: B}
  guide: {psd: iso8608, class: B}
  stabilizing: {psd: iso8608, class: B}
controller: CONTROLLER
seed: 3
"""


@contextlib.contextmanager
def _quiet():
    """The scenarios' design-rule warnings (short transitions) are not what is tested."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def rough(controller: str, **extra):
    with _quiet():
        sc = scenario.loads(ROUGH.replace("CONTROLLER", controller), "rough.yaml")
        return scenario.override(sc, extra) if extra else sc


@pytest.fixture(scope="module")
def circle():
    with _quiet():
        return reduced.run(scenario.loads(CIRCLE, "circle.yaml"))


def test_steady_circle_accelerometers_read_the_closed_form(circle):
    # in the steady circle the body's accelerations vanish: the floor accelerometers read
    # the canted frame's specific force alone, in track axes
    #   lateral  V^2/R cos(theta) - g sin(theta)      (the unbalanced acceleration, eq. 2.58)
    #   vertical V^2/R sin(theta) + g cos(theta)      (0.044 m/s^2 above g here)
    theta = math.atan(CANT)  # cant given as a slope
    a_c = V * V / R
    s = circle["car_body/station"]
    last = s > s.max() - 40.0  # the last 40 m of the circle, transients gone
    lateral = a_c * math.cos(theta) - GRAVITY * math.sin(theta)
    vertical = a_c * math.sin(theta) + GRAVITY * math.cos(theta)
    for acc in names.ACCELEROMETERS:
        ty = circle[f"car_body/{acc}/track_y"][last]
        tz = circle[f"car_body/{acc}/track_z"][last]
        assert abs(abs(ty).mean() - abs(lateral)) < 2e-3, acc
        assert tz.mean() == pytest.approx(vertical, abs=2e-3), acc


def test_passive_dampers_dissipate(circle):
    # the MR damper at 0 V only takes energy out: force x stroke rate <= 0 (LuGre's
    # stiffness terms aside, a few mJ), and the recorded force is the push-apart force
    for d in names.MR_DAMPERS:
        work = np.trapezoid(circle[f"damper/{d}/force"] * circle[f"damper/{d}/velocity"],
                            circle.time)
        assert work < 1e-3, d
    assert np.abs(circle["damper/mr_front_lateral/force"]).max() > 10.0


def test_same_seed_same_numbers():
    a = reduced.run(rough("skyhook"), duration=2.0)
    b = reduced.run(rough("skyhook"), duration=2.0)
    for name in a.names:
        assert np.array_equal(a[name], b[name]), name


def test_blf_run_writes_damper_forces_and_energy(tmp_path):
    """``monorail-sim run`` of a reduced-model scenario with ``blf``: the controller acts."""
    result, summary = run_scenario(rough("blf", outputs={"mcap": False, "rerun": False}),
                                   out=tmp_path / "run", duration=3.0)
    written = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert written["model"] == "reduced" and written["controller"] == "blf"
    assert written["status"] == "complete"
    energy = written["metrics"]["damper_energy_j"]
    assert set(energy) == set(names.MR_DAMPERS) and all(e > 0 for e in energy.values())
    for d in names.MR_DAMPERS:
        assert np.abs(result[f"damper/{d}/force"]).max() > 1.0, d
        assert result[f"damper/{d}/voltage"].max() > 0.0, d
    assert any(n.startswith("controller/") for n in result.names)
    assert "comfort_vertical_wk" in written["metrics"]


def test_a_failing_controller_ends_the_run_keeping_what_came_before():
    from monorail_sim import registry
    from monorail_sim.control import Controller

    @dataclass(frozen=True)
    class NoParams:
        pass

    class Bad(Controller):
        Params = NoParams

        def step(self, meas):
            return np.full(6, np.nan) if meas.t > 0.5 else np.zeros(6)

    registry.register(registry.CONTROLLERS, "bad_for_reduced", Bad)
    try:
        result = reduced.run(rough("bad_for_reduced"), duration=2.0)
    finally:
        registry.unregister(registry.CONTROLLERS, "bad_for_reduced")
    assert result.status == "diverged"
    assert "returned" in result.message and "finite voltages" in result.message
    assert 0.49 < result.time[-1] < 0.51


def test_uncontrolled_keeps_every_sample_and_the_vehicles_channels():
    # the dampers removed: no force, and the same channels as a controlled run (Table 4.1's
    # reductions are against it), every step kept to the end
    result = reduced.run(rough("uncontrolled"), duration=1.0)
    assert result.status == "complete" and result.time.size == 1001
    assert result.meta["time_reached"] == pytest.approx(1.0)
    for d in names.MR_DAMPERS:
        assert np.all(result[f"damper/{d}/force"] == 0.0)
        assert np.all(result[f"damper/{d}/power"] == 0.0)
    passive = reduced.run(rough("passive"), duration=1.0)
    assert set(result.names) == set(passive.names)
