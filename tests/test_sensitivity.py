"""Sensitivity studies: the study file's errors, SALib's indices on a cheap model whose
answers are known, resumable runs and the command."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from conftest import ROOT

from monorail_sim.study import StudyError, load_sensitivity, run_sensitivity
from monorail_sim.study.schema import MaxSpeedCase

# A short route on the reduced model (20 ms a run): the answers below are exact for it.
BASE = """name: reduced_short
model: reduced
speed: 15.0
track:
  segments:
    - {type: straight, length: 20}
    - {type: transition, length: 30}
    - {type: circular, length: 60, radius: 200, cant: 0.05, hand: right}
  strict: false
controller: passive
"""
# rated_load enters only the guide-tire load-margin metric, never the dynamics: its
# elementary effects on the body's motion are exactly zero. K5 carries the lateral load.
STUDY = """base: base.yaml
method: morris
samples: 4
seed: 3
parameters:
  vehicle.tires.guide.rated_load: {range: [1.5e+4, 3.0e+4], reason: "metric only"}
  vehicle.suspension.K5: {range: [5.0e+5, 1.5e+6], reason: "lateral air suspension"}
metrics: [body_lateral_ptp, body_roll_ptp]
"""


def _write(tmp_path, text: str, name: str = "study.yaml"):
    (tmp_path / "base.yaml").write_text(BASE)
    path = tmp_path / name
    path.write_text(text)
    return path


def _load(path, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_sensitivity(path, **kwargs)


BAD = [
    # (name, change of STUDY (old, new) or a whole text, line, path, words of the message)
    ("range reversed", ("[1.5e+4, 3.0e+4]", "[3.0e+4, 1.5e+4]"), 6,
     "parameters.vehicle.tires.guide.rated_load.range", ["low < high"]),
    ("a log range through zero", ('reason: "lateral air suspension"}',
                                  'reason: "x", log: true}\n  wind.speed: {range: [0, 5],'
                                  ' reason: "y", log: true}'), 8, "parameters.wind.speed.range",
     ["a log range needs low > 0"]),
    ("no reason", (', reason: "metric only"', ""), 6,
     "parameters.vehicle.tires.guide.rated_load.reason", ["missing required field"]),
    ("unknown metric", ("[body_lateral_ptp, body_roll_ptp]", "[body_lateral_ptp, roll]"), 8,
     "metrics[1]", ["unknown metric 'roll'", "body_roll_ptp"]),
    ("key on a scalar metric", ("[body_lateral_ptp, body_roll_ptp]",
                                '[body_lateral_ptp, "body_roll_ptp[x]"]'), 8, "metrics[1]",
     ["one number per run"]),
    ("repeated metric", ("[body_lateral_ptp, body_roll_ptp]",
                         "[body_lateral_ptp, body_lateral_ptp]"), 8, "metrics[1]",
     ["also metric 0"]),
    ("unknown entry", ("vehicle.suspension.K5", "vehicle.suspension.K7"), 7,
     "parameters.vehicle.suspension.K7", ["no entry suspension.K7", "K1, C1, K5"]),
    ("unknown group", ("vehicle.suspension.K5", "vehicle.suspensions.K5"), 7,
     "parameters.vehicle.suspensions.K5", ["top level: body, bogie, suspension"]),
    ("unknown scenario field", ("vehicle.suspension.K5", "wind.sped"), 7,
     "parameters.wind.sped", ["sample 0", "unknown field 'sped'"]),
    ("sample the parameter file refuses", (
        'vehicle.suspension.K5: {range: [5.0e+5, 1.5e+6], reason: "lateral air suspension"}',
        'vehicle.geometry.Lz6: {range: [0.5, 0.9], reason: "too high"}'), 7,
     "parameters.vehicle.geometry.Lz6", ["sample ", "vehicle.geometry.Lz6=0.",
                                         "guide tires' upper edge"]),
    ("sample the scenario refuses", (
        'vehicle.suspension.K5: {range: [5.0e+5, 1.5e+6], reason: "lateral air suspension"}',
        'preload: {range: [1.0e+4, 4.0e+4], reason: "too much"}'), 7, "parameters.preload",
     ["sample ", "preload: must be <= 29"]),
    ("sobol needs a power of 2", ("method: morris\nsamples: 4", "method: sobol\nsamples: 6"),
     3, "samples", ["power of 2"]),
    ("unknown method", ("method: morris", "method: fast"), 2, "method", ["morris", "sobol"]),
    ("a scenario metric without base", ("base: base.yaml\n", ""), 7, "metrics[0]",
     ["give base"]),
    ("parameter also under set", ("method: morris",
                                  "set: {vehicle.suspension.K5: 9.0e+5}\nmethod: morris"),
     8, "parameters.vehicle.suspension.K5", ["also given under set"]),
    ("a bad field path", ("vehicle.suspension.K5", "'wind..speed'"), 7,
     "parameters.wind..speed", ["field path must look like"]),
    ("malformed YAML", ("metrics: [body_lateral_ptp, body_roll_ptp]", "metrics: [a, b"), 9,
     "", ["malformed YAML"]),
    ("missing base file", ("base: base.yaml", "base: nope.yaml"), 1, "base",
     ["file not found"]),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_study_files_say_where(tmp_path, case):
    _, (old, new), line, path, words = case
    assert old in STUDY
    file = _write(tmp_path, STUDY.replace(old, new))
    with pytest.raises(StudyError) as info:
        _load(file)
    error = info.value
    assert (error.line, error.path) == (line, path), str(error)
    assert str(error).startswith(f"{file}:{line}")
    for word in words:
        assert word in str(error)


def test_a_study_of_too_many_runs_is_refused_before_it_is_checked(tmp_path):
    file = _write(tmp_path, STUDY)
    with pytest.raises(StudyError, match="12 evaluations, more than the 10 a study"):
        _load(file, max_runs=10)


def test_morris_on_the_reduced_model_finds_what_is_known(tmp_path):
    study = _load(_write(tmp_path, STUDY))
    assert study.samples.shape == (4 * 3, 2)  # r (D + 1)
    result = run_sensitivity(study, tmp_path / "out", workers=2)
    assert (result.results["status"] == "complete").all()
    idx = result.indices.set_index(["metric", "parameter"])
    for metric in ("body_lateral_ptp", "body_roll_ptp"):
        # no effect at all: every elementary effect is exactly zero
        assert idx.loc[(metric, "vehicle.tires.guide.rated_load"), "mu_star"] == 0.0
        assert idx.loc[(metric, "vehicle.tires.guide.rated_load"), "sigma"] == 0.0
        assert idx.loc[(metric, "vehicle.suspension.K5"), "mu_star"] > 1e-4
    # a stiffer lateral suspension holds the body nearer the bogies: mu < 0, |mu| = mu*
    k5 = idx.loc[("body_lateral_ptp", "vehicle.suspension.K5")]
    assert k5["mu"] == pytest.approx(-k5["mu_star"])
    # mu* by hand from the trajectories: mean |dy / (dx / range)|
    res = result.results
    x = res["vehicle.suspension.K5"].to_numpy()
    y = res["body_lateral_ptp"].to_numpy()
    effects = []
    for t in range(4):
        rows = slice(3 * t, 3 * t + 3)
        xs, ys = x[rows], y[rows]
        step = np.flatnonzero(np.diff(xs))[0]
        effects.append((ys[step + 1] - ys[step]) / ((xs[step + 1] - xs[step]) / 1.0e6))
    assert k5["mu_star"] == pytest.approx(np.mean(np.abs(effects)), rel=1e-9)
    # every derived parameter file is in the study folder, the runs point at them
    summary = json.loads((result.folder / "runs" / "0000" / "summary.json").read_text())
    vehicle = summary["scenario_data"]["vehicle"]
    assert vehicle.startswith(str(result.folder / "params"))
    assert "estimate: sensitivity study study, sample 0" in open(vehicle).read()
    assert {p.name for p in result.figures} == {"body_lateral_ptp.png", "body_roll_ptp.png"}
    for name in ("indices.csv", "indices.parquet", "results.csv", "study.json"):
        assert (result.folder / name).is_file()

    # the report's section: a table per metric with its chart; the study's runs are its own
    from monorail_sim.report import build_report

    report = build_report([result.folder], tmp_path / "report")
    table = report.table("study_body_lateral_ptp")
    assert table.rows[0].label.startswith("vehicle.suspension.K5")  # sorted by mu*
    assert table.cell(table.rows[0].label, "mu* [m]").number == pytest.approx(k5["mu_star"])
    assert table.figures and report.runs == []

    # a rerun keeps every run; one whose summary is gone or unfinished is made again
    again = run_sensitivity(study, tmp_path / "out", workers=2)
    assert again.executed == 0 and again.indices.equals(result.indices)
    (result.folder / "runs" / "0003" / "summary.json").unlink()
    summary = result.folder / "runs" / "0005" / "summary.json"
    summary.write_text(json.dumps(json.loads(summary.read_text()) | {"status": "running"}))
    redone = run_sensitivity(study, tmp_path / "out", workers=2)
    assert redone.executed == 2 and redone.indices.equals(result.indices)


def test_sobol_gives_the_active_parameter_all_the_variance(tmp_path):
    text = STUDY.replace("method: morris\nsamples: 4", "method: sobol\nsamples: 8")
    study = _load(_write(tmp_path, text))
    assert study.samples.shape == (8 * (2 + 2), 2)  # N (D + 2)
    result = run_sensitivity(study, tmp_path / "out", workers=2)
    idx = result.indices.set_index(["metric", "parameter"])
    for metric in ("body_lateral_ptp", "body_roll_ptp"):
        inert = idx.loc[(metric, "vehicle.tires.guide.rated_load")]
        assert inert["S1"] == 0.0 and inert["ST"] == 0.0
        # the only parameter that acts has all the variance (1 up to the estimators' error)
        active = idx.loc[(metric, "vehicle.suspension.K5")]
        assert 0.8 < active["S1"] < 1.2 and 0.8 < active["ST"] < 1.2


def test_the_command_writes_the_indices_and_fails_on_a_bad_file(tmp_path):
    from click.testing import CliRunner

    from monorail_sim.cli import main

    file = _write(tmp_path, STUDY.replace("samples: 4", "samples: 2"))
    runner = CliRunner()
    result = runner.invoke(main, ["sensitivity", str(file), "--out", str(tmp_path / "o"),
                                  "--workers", "1", "--quiet"])
    assert result.exit_code == 0, result.output
    assert "body_lateral_ptp [m]" in result.output and "mu_star" in result.output
    assert (tmp_path / "o" / "indices.csv").is_file()
    bad = _write(tmp_path, STUDY.replace("K5", "K7"), "bad.yaml")
    result = runner.invoke(main, ["sensitivity", str(bad)])
    assert result.exit_code == 1 and f"error: {bad}:7 parameters.vehicle.suspension.K7" in \
        result.output


def test_shipped_studies_check(tmp_path):
    for path in sorted((ROOT / "scenarios" / "studies").glob("sensitivity_*.yaml")):
        study = _load(path)
        assert study.runs == len(study.samples) * (bool(study.spec.scenario_metrics)
                                                   + bool(study.spec.speed_cases))
        for name, entry in study.planner.entries.items():
            assert entry.estimated or name.startswith("dampers."), name


def test_scenario_fields_are_checked_on_the_max_speed_route(tmp_path):
    text = ("method: morris\nsamples: 2\nparameters:\n"
            "  vehicle.suspension.K6: {range: [1.0e+5, 2.0e+5], reason: x}\n"
            "  preload: {range: [1.0e+4, 4.0e+4], reason: y}\n"
            "metrics: [{max_speed: {radius: 50, cant: 0.05}}]\n")
    with pytest.raises(StudyError) as info:
        _load(_write(tmp_path, text))
    assert info.value.path == "parameters.preload"
    assert "on the max_speed[R50/5%/13kN] route" in str(info.value)


def test_max_speed_case_label():
    assert MaxSpeedCase(radius=50, cant=0.05).label == "max_speed[R50/5%/13kN]"


@pytest.mark.slow
def test_the_shipped_r200_study_ranks_the_guide_tire_spacing_first(tmp_path):
    """The issue's speed figure: 8 parameters, 10 trajectories, 90 full-model runs of the
    Sec. 6.1 R 200 m route (README, Studies: about 2 min on 2 idle cores)."""
    study = _load(ROOT / "scenarios" / "studies" / "sensitivity_r200_passive.yaml")
    assert len(study.samples) == 90
    result = run_sensitivity(study, tmp_path / "out", workers=2)
    assert (result.results["status"] == "complete").all()
    idx = result.indices[result.indices["metric"] == "front_bogie_lateral_ptp"]
    top = idx.sort_values("mu_star", ascending=False)["parameter"].tolist()
    # the guide tires' spacing sets the bogie's yaw stiffness on the beam, K6 the body's
    # pull on it: together they set how far the bogie sits out in the circle
    assert top[:2] == ["vehicle.geometry.Lx4", "vehicle.suspension.K6"]
