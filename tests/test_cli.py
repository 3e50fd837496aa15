"""The command line: validate and track export, through click's test runner."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import ROUTE_SCENARIOS, SCENARIOS
from monorail_sim.cli import main
from monorail_sim.scenario import load
from monorail_sim.track.guideway import Guideway


def test_validate_every_shipped_scenario():
    result = CliRunner().invoke(main, ["validate", *map(str, SCENARIOS)])
    assert result.exit_code == 0, result.output
    assert result.output.count("ok ") == len(SCENARIOS)


def test_validate_stops_at_first_bad_file_with_location(tmp_path):
    good = SCENARIOS[0]
    bad = tmp_path / "r200.yaml"
    bad.write_text(
        "name: r200\nspeed: 15.0\ntrack:\n  segments:\n"
        "    - {type: straight, length: 100}\n"
        "    - type: circular\n      length: 300\n      radius: -200\n      hand: right\n"
    )
    never = tmp_path / "never.yaml"
    never.write_text("name: [unclosed\n")
    result = CliRunner().invoke(main, ["validate", str(good), str(bad), str(never)])
    assert result.exit_code == 1
    assert f"ok {good}" in result.output
    assert f"{bad}:8 track.segments[1].radius: must be > 0" in result.output
    assert "got -200" in result.output
    assert str(never) not in result.output


def test_validate_missing_file_fails(tmp_path):
    result = CliRunner().invoke(main, ["validate", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 1
    assert "nope.yaml" in result.output


@pytest.mark.parametrize("command", [["track", "--out", "t.csv"], ["compare", "--out", "c"],
                                     ["bench", "--seconds", "0.1"]], ids=lambda c: c[0])
def test_route_commands_on_a_quarter_car_scenario_say_it_has_no_route(tmp_path, command):
    scenario = next(p for p in SCENARIOS if p not in ROUTE_SCENARIOS)
    args = [command[0], str(scenario)] + [str(tmp_path / a) if a in ("t.csv", "c") else a
                                          for a in command[1:]]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 1, result.output
    assert f"{scenario}: " in result.output and "needs a route (track:)" in result.output
    assert "Traceback" not in result.output
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("scenario", ROUTE_SCENARIOS, ids=lambda p: p.stem)
def test_track_export_every_scenario(tmp_path, scenario):
    out = tmp_path / "track.csv"
    result = CliRunner().invoke(main, ["track", str(scenario), "--out", str(out)])
    assert result.exit_code == 0, result.output
    with out.open() as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header == ["s", "x", "y", "z", "heading", "curvature", "cant",
                      "rough_run_L", "rough_run_R", "rough_guide_L", "rough_guide_R",
                      "rough_stab_L", "rough_stab_R"]
    data = np.array(rows[1:], dtype=float)
    guideway = Guideway.from_scenario(load(scenario))
    length = guideway.alignment.length
    # every 0.1 m from 0, the end included
    assert data[0, 0] == 0.0 and data[-1, 0] == pytest.approx(length, abs=1e-9)
    assert np.allclose(np.diff(data[:-1, 0]), 0.1)
    # columns are the guideway's own values, written losslessly
    st = guideway.alignment.evaluate(data[:, 0])
    np.testing.assert_array_equal(data[:, 1], st.x)
    np.testing.assert_array_equal(data[:, 6], st.cant)
    if guideway.roughness is not None:
        np.testing.assert_array_equal(data[:, 7], guideway.roughness.evaluate("run_L", data[:, 0]))


def test_track_step_option_and_plot(tmp_path):
    scenario = next(p for p in SCENARIOS if "sec6_1" in p.name)
    out, png = tmp_path / "t.csv", tmp_path / "t.png"
    result = CliRunner().invoke(main, ["track", str(scenario), "--out", str(out),
                                       "--step", "0.5", "--plot", str(png)])
    assert result.exit_code == 0, result.output
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.allclose(np.diff(data[:, 0]), 0.5)
    assert png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_track_rejects_nonpositive_step(tmp_path):
    result = CliRunner().invoke(main, ["track", str(SCENARIOS[0]), "--out",
                                       str(tmp_path / "t.csv"), "--step", "0"])
    assert result.exit_code == 1
    assert "--step: must be > 0 m, got 0.0" in result.output


def test_controllers_lists_installed():
    result = CliRunner().invoke(main, ["controllers"])
    assert result.exit_code == 0
    for name in ("uncontrolled", "passive", "constant"):
        assert f"{name}:" in result.output
    assert "voltage = 1.5" in result.output


def test_run_writes_summary(tmp_path):
    import json

    scenario = next(p for p in SCENARIOS if "sec2_4" in p.name)
    out = tmp_path / "run"
    result = CliRunner().invoke(main, ["run", str(scenario), "--out", str(out),
                                       "--duration", "1.0", "--quiet"])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "complete"
    assert summary["simulated_time_s"] == pytest.approx(1.0)
    assert summary["real_time_factor"] > 0
    assert summary["scenario"] == "thesis_sec2_4_validation"
    assert summary["figures"]["channels"]["speed"]["mean"] == pytest.approx(10.0, abs=0.05)
    assert len(summary["figures"]["tires"]) == 20


def test_the_program_runs_without_pandas(tmp_path):
    """``monorail-sim run`` in its own process writes run.rrd and never imports pandas.

    pyarrow would import it on rerun's first conversion (40 MB of resident memory); click's
    test runner (``main``, in this process) leaves the process as it is.
    """
    import subprocess
    import sys

    scenario = next(p for p in SCENARIOS if "sec2_4" in p.name)
    out = tmp_path / "run"
    argv = ["monorail-sim", "run", str(scenario), "--out", str(out), "--duration", "0.5",
            "--quiet"]
    code = ("import atexit, sys\n"
            "atexit.register(lambda: print('pandas imported:', 'pandas' in sys.modules))\n"
            f"sys.argv = {argv!r}\n"
            "from monorail_sim.cli import program\n"
            "program()\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "pandas imported: False" in proc.stdout
    assert (out / "run.rrd").stat().st_size > 0


def test_bench_prints_the_four_figures(tmp_path):
    import json

    scenario = next(p for p in SCENARIOS if "sec2_4" in p.name)
    result = CliRunner().invoke(main, ["bench", str(scenario), "--seconds", "0.2",
                                       "--repeats", "1"])
    assert result.exit_code == 0, result.output
    figures = json.loads(result.output[result.output.index("{"):])
    for key in ("steps_per_s", "real_time_factor", "bare_real_time_factor", "overhead_ratio"):
        assert figures[key] > 0
    assert figures["overhead_ratio"] > 1.0


def test_bench_flagship_times_set_up_and_run_beside_the_bare_step(tmp_path):
    import json

    scenario = next(p for p in SCENARIOS if "sec2_4" in p.name)
    short = tmp_path / "short.yaml"
    short.write_text(scenario.read_text().replace("duration: to_end", "duration: 0.5"))
    result = CliRunner().invoke(main, ["bench", str(short), "--flagship", "--repeats", "1"])
    assert result.exit_code == 0, result.output
    figures = json.loads(result.output[result.output.index("{"):])
    assert figures["status"] == "complete"
    assert 0 < figures["setup_s"] < figures["command_s"]
    assert figures["simulated_s"] == pytest.approx(load(short).settle + 0.5)
    # the run with its recordings is dearer than MuJoCo's step, which is dearer bare
    assert figures["run_vs_bare"] > 1.0
    assert figures["bare_real_time_factor"] > figures["plugin_step_real_time_factor"] > 0


def test_run_reduced_model_from_the_scenario(tmp_path):
    import json

    scenario = next(p for p in SCENARIOS if "sec2_4" in p.name)
    text = scenario.read_text().replace("model: full", "model: reduced")
    assert "model: reduced" in text
    path = tmp_path / "reduced.yaml"
    path.write_text(text)
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(tmp_path / "r"), "--quiet"])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["model"] == "reduced" and summary["status"] == "complete"
    assert summary["simulated_time_s"] == pytest.approx(load(scenario).end_time, abs=0.01)


def test_sigint_stops_the_run_cleanly(tmp_path):
    import json
    import signal
    import subprocess
    import sys
    import time

    # 200 s at 15 m/s of a sampled controller (about 10 s of running; an open-loop run now
    # takes 3): still running when the signal comes
    scenario = tmp_path / "long.yaml"
    scenario.write_text("name: long\nspeed: 15.0\ntrack:\n  segments:\n"
                        "    - {type: straight, length: 3000}\nsettle: 0.5\n"
                        "controller: {name: blf}\n")
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "monorail_sim.cli", "run", str(scenario),
                             "--out", str(out), "--quiet"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60.0
    while not (out / "summary.json").exists() and time.monotonic() < deadline:
        time.sleep(0.1)  # run_scenario has started (its signal handlers are in place)
    time.sleep(5.0)  # set-up and settling, then into the 200 s run
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted", (stdout, stderr)
    assert 0.0 < summary["simulated_time_s"] < 200.0
    assert proc.returncode == 1 and "interrupted at t = " in stderr


def test_bench_reduced_model(tmp_path):
    import json

    scenario = next(p for p in SCENARIOS if "sec2_4" in p.name)
    result = CliRunner().invoke(main, ["bench", str(scenario), "--model", "reduced",
                                       "--repeats", "1"])
    assert result.exit_code == 0, result.output
    figures = json.loads(result.output[result.output.index("{"):])
    assert figures["model"] == "reduced" and figures["real_time_factor"] > 0


def test_compare_writes_json_and_overlays(tmp_path):
    import json

    scenario = next(p for p in SCENARIOS if "sec2_4" in p.name)
    out = tmp_path / "cmp"
    result = CliRunner().invoke(main, ["compare", str(scenario), "--out", str(out),
                                       "--duration", "8"])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "compare.json").read_text())
    assert "car_body/lateral" in json.dumps(data)
    for motion in ("vertical", "lateral", "yaw", "pitch", "roll"):
        assert (out / f"compare_{motion}.png").stat().st_size > 10_000


def test_sweep_command_runs_a_small_grid(tmp_path):
    import pandas as pd

    base = tmp_path / "base.yaml"
    base.write_text("name: b\nspeed: 12.0\ntrack:\n  segments:\n    - {type: straight, length: 30}\n"
                    "settle: 0.2\nduration: 0.5\noutputs: {mcap: false, rerun: false}\n")
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: base.yaml\ngrid:\n  controller.name: [uncontrolled, passive]\n")
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["sweep", str(sweep), "--out", str(out), "--workers", "1",
                                       "--quiet"])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out / "results.csv")
    assert sorted(table["controller.name"]) == ["passive", "uncontrolled"]
    assert set(table["status"]) == {"complete"}
    assert (out / "results.parquet").is_file()


def test_bench_sweep_times_the_sweep_parallel_and_serial(tmp_path):
    import json

    base = next(p for p in SCENARIOS if "sec2_4" in p.name)
    sweep = tmp_path / "tiny.yaml"
    sweep.write_text(f"base: {base}\nduration: 0.2\n"
                     "set: {settle: 0.2, outputs.mcap: false, outputs.rerun: false}\n"
                     "grid:\n  seed: [1, 2]\n")
    result = CliRunner().invoke(main, ["bench", "--sweep", str(sweep), "--workers", "2"])
    assert result.exit_code == 0, result.output
    figures = json.loads(result.output[result.output.index("{"):])
    assert (figures["runs"], figures["workers"], figures["failed"]) == (2, 2, 0)
    assert figures["speedup"] == pytest.approx(
        figures["serial_wall_time_s"] / figures["wall_time_s"])
    assert figures["parallel_efficiency"] == pytest.approx(figures["speedup"] / 2)
    assert 0 < figures["run_wall_time_s"] < figures["serial_wall_time_s"]
    bad = CliRunner().invoke(main, ["bench", "--sweep", str(tmp_path / "nope.yaml")])
    assert bad.exit_code == 1 and "nope.yaml" in bad.output
