"""Tuning: the study file's errors, a constrained optimum known in advance, the tuned
controller block, the tuned/default/passive table and the command."""

from __future__ import annotations

import json
import warnings

import pytest
from conftest import ROOT
from test_calibrate import BASE

from monorail_sim.scenario import load, override
from monorail_sim.study import StudyError
from monorail_sim.study.tuning import load_tuning, on_model, run_tuning

# A constant voltage on the reduced model's short rough route: the more voltage, the less
# suspension travel (checked below). Minimising the travel with the travel at least that of
# 1 V has its optimum at 1 V exactly.
TUNE = """base: base.yaml
controller: constant
params:
  voltage: {range: [0.0, 2.0], reason: "the damper's voltage range"}
objective: suspension_travel_ptp
constraints: ["suspension_travel_ptp >= {bound}"]
models: [reduced]
max_evaluations: 15
seed: 4
"""


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """base.yaml, and the travel at 0, 1 and 2 V."""
    from monorail_sim.run import run_scenario

    path = tmp_path_factory.mktemp("tune")
    (path / "base.yaml").write_text(BASE)
    travel = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for volts in (0.0, 1.0, 2.0):
            _, summary = run_scenario(override(load(path / "base.yaml"), {
                "controller": {"name": "constant", "params": {"voltage": volts}}}))
            travel[volts] = max(summary["metrics"]["suspension_travel_ptp"].values())
    assert travel[0.0] > travel[1.0] > travel[2.0]  # the premise of the test
    return path, travel


def _file(path, text: str, name: str = "tune.yaml"):
    file = path / name
    file.write_text(text)
    return file


def test_the_constrained_optimum_is_found_and_verified(folder):
    path, travel = folder
    tuning = load_tuning(_file(path, TUNE.replace("{bound}", repr(travel[1.0]))))
    result = run_tuning(tuning, path / "out", workers=2)
    volts = result.params["voltage"]
    assert 0.8 <= volts <= 1.0 + 1e-6  # the largest voltage the constraint allows is 1 V
    rows = {r["controller"]: r for r in result.table}
    assert set(rows) == {"tuned", "default", "passive"} and rows["tuned"]["feasible"]
    assert rows["default"]["params"] == {} and not rows["default"]["feasible"]  # 1.5 V
    tuned = rows["tuned"]["values"]["suspension_travel_ptp"]
    assert travel[1.0] <= tuned < rows["passive"]["values"]["suspension_travel_ptp"]
    assert result.block == f"controller: {{name: constant, params: {{voltage: " \
                           f"{float(f'{volts:.4g}')!r}}}}}\n"
    assert (path / "out" / "controller.yaml").read_text() == result.block
    data = json.loads((path / "out" / "tune.json").read_text())
    assert data["kind"] == "tune" and len(data["rows"]) == 3
    # a rerun replays the search from the runs it kept
    again = run_tuning(tuning, path / "out", workers=2)
    assert again.params == result.params


BAD = [
    ("unknown controller", ("controller: constant", "controller: nope"), 2, "controller",
     ["unknown controller 'nope'", "passive"]),
    ("unknown parameter", ("  voltage: {range", "  volts: {range"), 4, "params.volts",
     ["constant has no parameter 'volts'", "voltage"]),
    ("a corner the controller refuses", ("[0.0, 2.0]", "[0.0, 3.0]"), 4, "params.voltage",
     ["corner 1 of the ranges", "reduced model"]),
    ("unknown objective", ("objective: suspension_travel_ptp", "objective: travel"), 5,
     "objective", ["unknown metric 'travel'"]),
    ("malformed constraint", ('["suspension_travel_ptp >= {bound}"]', '["travel < 1"]'), 6,
     "constraints[0]", ["must read 'metric <= value'"]),
    ("constraint on no metric", ('["suspension_travel_ptp >= {bound}"]', '["x <= 1"]'), 6,
     "constraints[0]", ["unknown metric 'x'"]),
    ("unknown model", ("models: [reduced]", "models: [reduced, quarter_car]"), 7,
     "models[1]", ["'reduced' or 'full'"]),
    ("missing base", ("base: base.yaml", "base: nope.yaml"), 1, "base", ["file not found"]),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_tune_files_say_where(folder, case):
    path, _ = folder
    _, (old, new), line, where, words = case
    assert old in TUNE
    file = _file(path, TUNE.replace(old, new).replace("{bound}", "0.004"), "bad.yaml")
    with pytest.raises(StudyError) as info:
        load_tuning(file)
    error = info.value
    assert (error.line, error.path) == (line, where), str(error)
    for word in words:
        assert word in str(error)


def test_the_reduced_model_leaves_out_what_only_the_full_model_has():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = load(ROOT / "scenarios" / "thesis_sec6_1_r200_blf.yaml")
        reduced = on_model(full, "reduced")
    assert reduced.model == "reduced" and not hasattr(reduced, "tires")
    assert reduced.track == full.track and reduced.controller == full.controller


def test_shipped_tunings_check():
    for path in sorted((ROOT / "scenarios" / "studies").glob("tune_*.yaml")):
        tuning = load_tuning(path)
        assert tuning.spec.models[0] == "reduced" and "full" in tuning.spec.models
