"""Every shipped scenario runs: briefly in the default suite, end to end in the slow one."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from conftest import SCENARIOS
from monorail_sim.run import run_scenario
from monorail_sim.scenario import load, override

#: The shipped scenarios meant to diverge, by name: where the run stops [s] and why. Every
#: other scenario must run to its end.
DIVERGING = {
    # README, "R 60 m at 15 m/s (Table 6.1's first row) leaves the beam": the unbalanced
    # acceleration (eq. 2.58) is 3.26 m/s^2, 3.7 times the 0.88 m/s^2 at which a
    # stabilizing tire unloads with 9.75 kN preload on a 5 % cant; in the clothoid the
    # inner stabilizing and guide tires lose contact, the bogie rolls on its outer guide
    # tire, and entering the circle it is 0.25 m off the centreline. The thesis itself calls
    # 15 m/s too high below R 200 m (Sec. 6.1).
    "thesis_sec6_1_r060_passive": 8.54,
}


def _scenario(path, **changes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load(path)
        return override(sc, {"outputs.mcap": False, "outputs.rerun": False, **changes})


def _check_end(sc, summary):
    """A listed scenario diverges where the README says; any other one runs to its end."""
    if sc.name in DIVERGING:
        assert summary["status"] == "diverged", f"{sc.name} is listed as diverging, but it " \
            f"ran {summary['status']}: update DIVERGING and the README"
        assert summary["simulated_time_s"] == pytest.approx(DIVERGING[sc.name], abs=0.02)
        assert "bogie_front is" in summary["message"] and "off the centreline" \
            in summary["message"], summary["message"]
    else:
        assert summary["status"] == "complete", summary["message"]
        assert summary["simulated_time_s"] == pytest.approx(sc.end_time, abs=2e-3)


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_scenario_starts(path, tmp_path):
    quarter_car = "model: quarter_car" in path.read_text()  # starts at rest: no settling
    sc = _scenario(path, **({} if quarter_car else {"settle": 0.2}))
    result, summary = run_scenario(sc, tmp_path / "run", duration=0.3)
    assert summary["status"] == "complete", summary["message"]
    body = "sprung/displacement" if sc.model == "quarter_car" else "car_body/lateral"
    assert np.all(np.isfinite(result[body]))


@pytest.mark.parametrize("name", sorted(DIVERGING))
def test_the_listed_scenarios_diverge_where_the_readme_says(name):
    """The runs meant to diverge stop within seconds: checked in the default suite too."""
    shipped = [sc for sc in map(_scenario, SCENARIOS) if sc.name == name]
    assert len(shipped) == 1, f"{name}: listed in DIVERGING, but no shipped scenario has it"
    sc = shipped[0]
    _, summary = run_scenario(sc)
    _check_end(sc, summary)


@pytest.mark.slow
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_scenario_runs_to_the_end(path, tmp_path):
    sc = _scenario(path)
    _, summary = run_scenario(sc, tmp_path / "run")
    _check_end(sc, summary)
