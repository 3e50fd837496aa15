"""Every shipped scenario runs: briefly in the default suite, end to end in the slow one."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from conftest import SCENARIOS
from monorail_sim.run import run_scenario
from monorail_sim.scenario import load, override



def _scenario(path, **changes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load(path)
        return override(sc, {"outputs.mcap": False, "outputs.rerun": False, **changes})


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_scenario_starts(path, tmp_path):
    quarter_car = "model: quarter_car" in path.read_text()  # starts at rest: no settling
    sc = _scenario(path, **({} if quarter_car else {"settle": 0.2}))
    result, summary = run_scenario(sc, tmp_path / "run", duration=0.3)
    assert summary["status"] == "complete", summary["message"]
    body = "sprung/displacement" if sc.model == "quarter_car" else "car_body/lateral"
    assert np.all(np.isfinite(result[body]))


@pytest.mark.slow
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_scenario_runs_to_the_end(path, tmp_path):
    sc = _scenario(path)
    result, summary = run_scenario(sc, tmp_path / "run")
    assert summary["status"] in ("complete", "diverged"), summary["message"]
    if summary["status"] == "complete":
        assert summary["simulated_time_s"] == pytest.approx(sc.end_time, abs=2e-3)
