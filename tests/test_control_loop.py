"""Dampers and controllers in the full vehicle: attachment, sampling and hold, plugins."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pytest

from monorail_sim.control import Controller, Measurements
from monorail_sim import registry
from monorail_sim.full.cosim import CoSimulation
from monorail_sim.scenario import loads
from monorail_sim.vehicle import names

ROUTE = """name: loop
speed: 15.0
track:
  segments:
    - {type: straight, length: 30}
    - {type: transition, length: 30}
    - {type: circular, length: 100, radius: 200, cant: 0.05, hand: right}
roughness:
  running: {psd: iso8608, class: A}
  guide: {psd: iso8608, level: 1.5e-6}
settle: 0.5
"""


def scenario(extra: str = ""):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return loads(ROUTE + extra, "loop.yaml")


def test_uncontrolled_removes_the_dampers_passive_attaches_them():
    free = CoSimulation(scenario("controller: uncontrolled\n")).run(duration=2.0)
    passive = CoSimulation(scenario("controller: passive\n")).run(duration=2.0)
    for d in names.MR_DAMPERS:
        assert not free[f"damper/{d}/force"].any()
        assert np.ptp(free[f"damper/{d}/stroke"]) > 0  # the LVDT still measures
        # an attached damper at 0 V dissipates: mean power F v is negative (eq. 2.6 at 0 V)
        f, v = passive[f"damper/{d}/force"], passive[f"damper/{d}/velocity"]
        assert np.abs(f).max() > 10.0
        assert np.mean(f * v) < 0.0
    assert free.meta["dampers"] == "removed" and passive.meta["dampers"] == "lugre"


@dataclass(frozen=True)
class _RampParams:
    slope: float = 10.0  # V/s


class _Ramp(Controller):
    """Test controller: voltage = slope * t, logged as a state."""

    Params = _RampParams

    def reset(self, design):
        super().reset(design)
        self.samples = 0

    def step(self, meas: Measurements) -> np.ndarray:
        self.samples += 1
        assert meas.accel.shape == (3, 3) and meas.stroke.shape == (6,)
        self.last = self.params.slope * meas.t
        return np.full(len(self.design.damper_names), self.last)

    def internal_state(self):
        return {"voltage": getattr(self, "last", 0.0), "samples": getattr(self, "samples", 0)}

    def state_units(self):
        return {"voltage": "V"}


@pytest.fixture
def ramp():
    registry.register(registry.CONTROLLERS, "test_ramp", _Ramp)
    yield _Ramp
    registry.unregister(registry.CONTROLLERS, "test_ramp")


def test_registered_controller_by_name_sampled_at_250_hz_with_hold(ramp):
    sim = CoSimulation(scenario("controller: {name: test_ramp, params: {slope: 1.0}}\n"
                                "sensors: {rate: 250}\n"))
    r = sim.run(duration=1.0)
    cmd = r["damper/mr_front_vertical_R/voltage_command"]
    # held for 4 physics steps (250 Hz at 1 ms), the value of the sample's time
    changes = np.nonzero(np.diff(cmd))[0] + 1
    assert np.all(np.diff(changes) == 4)
    k = changes[5]
    assert cmd[k] == pytest.approx(r.time[k], abs=1e-9)
    assert r.units["controller/voltage"] == "V"
    np.testing.assert_array_equal(r["controller/voltage"], cmd)
    # the applied voltage lags the command by the 1 ms first-order lag (eq. 3.3)
    applied = r["damper/mr_front_vertical_R/voltage"]
    assert np.all(applied <= cmd + 1e-12) and applied[-1] > 0.9 * cmd[-1]


def test_voltage_above_vmax_is_clipped_and_counted(ramp):
    sim = CoSimulation(scenario("controller: {name: test_ramp, params: {slope: 10.0}}\n"))
    r = sim.run(duration=0.5)  # commands up to 5 V against V_max = 2 V
    v = r["damper/mr_front_lateral/voltage"]
    assert v.max() <= sim.damper_params.v_max + 1e-12
    assert all(c > 0 for c in r.meta["voltage_clipped_samples"])


def test_nan_voltage_stops_the_run_naming_the_controller(ramp):
    """A NaN command never reaches the dampers (MuJoCo would zero every control and the
    plugin would drive 0 V): the run ends at that sample, naming the controller, and keeps
    what came before."""
    from monorail_sim.full.cosim import DivergenceError

    class Broken(_Ramp):
        def step(self, meas):
            v = super().step(meas)
            return v * np.nan if meas.t > 0.1 else v

    registry.register(registry.CONTROLLERS, "test_broken", Broken)
    try:
        sim = CoSimulation(scenario("controller: {name: test_broken, params: {slope: 1.0}}\n"))
        with pytest.raises(DivergenceError, match="controller test_broken returned") as err:
            sim.run(duration=0.5)
    finally:
        registry.unregister(registry.CONTROLLERS, "test_broken")
    assert err.value.result.time[-1] == pytest.approx(0.1, abs=2e-3)
    assert np.isfinite(sim.data.ctrl).all() and np.isfinite(sim.data.plugin_state).all()


def test_unknown_controller_parameter_is_an_error(ramp):
    # refused when the scenario is validated, before any model is built
    with pytest.raises(ValueError, match=r"controller\.params\.slop: unknown parameter\(s\) slop"):
        scenario("controller: {name: test_ramp, params: {slop: 1.0}}\n")


def test_constant_voltage_damps_more_than_passive():
    # 1.5 V (the rig's setting) against 0 V: more force for the same motion
    p = CoSimulation(scenario("controller: passive\n")).run(duration=3.0)
    c = CoSimulation(scenario("controller: {name: constant, params: {voltage: 1.5}}\n")).run(duration=3.0)
    for d in names.MR_DAMPERS:
        assert np.std(c[f"damper/{d}/force"]) > 1.5 * np.std(p[f"damper/{d}/force"])


def test_first_sample_sees_the_supported_vehicle(ramp):
    # at the first sample the accelerometers read about +1 g upward (carried by the tires),
    # not the 0 g of a free fall
    seen = {}

    class First(_Ramp):
        def step(self, meas):
            seen.setdefault("accel", meas.accel.copy())
            return super().step(meas)

    registry.register(registry.CONTROLLERS, "test_first", First)
    try:
        CoSimulation(scenario("controller: {name: test_first, params: {slope: 0.0}}\n"))
    finally:
        registry.unregister(registry.CONTROLLERS, "test_first")
    np.testing.assert_allclose(seen["accel"][:, 2], 9.81, rtol=0.02)
