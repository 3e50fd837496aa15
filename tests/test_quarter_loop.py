"""Controllers on the quarter car: the loop's plumbing and the passive baselines."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.basic import Constant, Passive, Uncontrolled
from monorail_sim.quarter_car.loop import run_quarter_car
from monorail_sim.quarter_car.params import load_quarter_car
from monorail_sim.quarter_car.road import iso8608_road


@pytest.fixture(scope="module")
def road():
    p = load_quarter_car()
    return iso8608_road(10.0, 10.0, p.sample_time, 64e-6, seed=1)  # ISO class B, 10 m/s


def test_uncontrolled_is_the_linear_quarter_car(road):
    r = run_quarter_car(Uncontrolled(Uncontrolled.Params()), road)
    assert not r["damper/quarter_car/force"].any()
    assert r.meta["dampers"] == "removed"


def test_higher_voltage_means_less_travel_and_more_force(road):
    # the thesis's observation (Sec. 5.2, 7): a constant voltage trades comfort for travel
    p = run_quarter_car(Passive(Passive.Params()), road)
    c = run_quarter_car(Constant(Constant.Params(1.5)), road)
    assert np.ptp(c["suspension/travel"]) < np.ptp(p["suspension/travel"])
    assert np.std(c["damper/quarter_car/force"]) > 2 * np.std(p["damper/quarter_car/force"])
    assert (np.sqrt(np.mean(c["sprung/acceleration"] ** 2))
            > np.sqrt(np.mean(p["sprung/acceleration"] ** 2)))
    # a damper dissipates: the mean of force x velocity is negative
    assert np.mean(p["damper/quarter_car/force"] * p["damper/quarter_car/velocity"]) < 0


def test_sample_rate_must_divide_the_step(road):
    with pytest.raises(ValueError, match="whole multiple"):
        run_quarter_car(Passive(Passive.Params()), road, sample_rate=300.0)


class _FailsAt(Constant):
    """1.5 V until the sample at ``t_fail``, then NaN."""

    t_fail = 2.0

    def step(self, meas):
        return np.array([np.nan if meas.t >= self.t_fail else 1.5])


def test_a_diverging_controller_ends_the_run_and_keeps_what_came_before(road):
    good = run_quarter_car(Constant(Constant.Params(1.5)), road)
    bad = run_quarter_car(_FailsAt(Constant.Params(1.5)), road)
    assert bad.status == "diverged" and "t = 2.0000 s" in bad.message
    assert "finite voltage" in bad.message
    assert bad.time[-1] == pytest.approx(2.0 - road.time[1])  # the last sample before
    for name in ("sprung/acceleration", "damper/quarter_car/force", "suspension/travel"):
        np.testing.assert_array_equal(bad[name], good[name][:bad.time.size])
    assert good.status == "complete" and good.message == ""
