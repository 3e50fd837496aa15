"""Bad input and faults (issue 14): each class gets a clear answer, located, and loses nothing.

One test per class, named after it; each asserts the message a user sees.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

import pytest
from click.testing import CliRunner

from monorail_sim.control import Controller
from controllers.basic import Passive

from monorail_sim.cli import main
from monorail_sim.scenario import load, override
from monorail_sim.sweep import SweepError, loads_sweep

# A short smooth route (lines 1-6), valid as it stands.
BASE = """\
name: short
speed: 10.0
track:
  segments:
    - {type: straight, length: 30}
settle: 0.2
"""


def _write(folder: Path, text: str, name: str = "s.yaml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("name", ["../../x", "/tmp/x", "a/b", "..", "a\\\\b"])
def test_scenario_name_that_escapes_the_output_folder_is_refused(tmp_path, name):
    path = _write(tmp_path, BASE.replace("name: short", f"name: '{name}'"))
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 1
    assert f"{path}:1 name: must be a plain file name" in result.output
    with pytest.raises(SweepError, match=r"sweep.yaml:1 name: must be a plain file name"):
        loads_sweep(f"name: '{name}'\nbase: {path}\ngrid:\n  seed: [1]\n",
                    str(tmp_path / "sweep.yaml"))
    assert [p.name for p in tmp_path.iterdir()] == ["s.yaml"]


@pytest.mark.parametrize("command", ["run", "compare"])
@pytest.mark.parametrize("value, message", [
    ("inf", "--duration: duration: must be finite, got inf"),
    ("-1", "--duration: duration: must be > 0 s or 'to_end', got -1.0"),
    ("1000", "--duration: duration: 1000 s at 10 m/s runs 10000 m, past the route's end at 30 m"),
])
def test_run_duration_inf_is_refused(tmp_path, command, value, message):
    path = _write(tmp_path, BASE)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, [command, str(path), "--out", str(out), "--duration", value])
    assert result.exit_code == 1
    assert result.output.strip().splitlines()[-1] == f"error: {message}"
    assert not out.exists()


def test_roughness_n_components_huge_is_refused_with_the_memory_it_implies(tmp_path):
    path = _write(tmp_path, BASE + "roughness:\n  running: {psd: iso8608, class: A}\n"
                                   "  n_components: 100000000\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 1
    assert (f"{path}:9 roughness.n_components: must be <= 20000 (the profile's tabulation holds"
            " about 32 kB per component: 20000 need 0.6 GB), got 100000000") in result.output
    load(_write(tmp_path, BASE + "roughness:\n  n_components: 20000\n"))


def _alias_bomb(levels: int = 9, width: int = 9) -> str:
    lines = ['l0: &l0 "boom"']
    for level in range(1, levels):
        lines.append(f"l{level}: &l{level} [{', '.join([f'*l{level - 1}'] * width)}]")
    return "\n".join(lines) + "\n"


def test_yaml_alias_bomb_is_refused_before_it_expands(tmp_path):
    # 9 levels of 9 aliases: level k has 1 + 9 (level k-1) nodes, level 8 48 427 561; the
    # levels 54 481 014 with their keys, the scenario 16, description and its level 8 again
    path = _write(tmp_path, _alias_bomb() + BASE + "description: *l8\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 1
    assert result.output == (
        f"error: {path}:9: the document expands to 102908592 YAML nodes, more than the 200000"
        " a scenario, sweep or parameter file may have; the node on line 9 is repeated"
        " through aliases\n")
    with pytest.raises(SweepError, match=r"sweep.yaml:9: the document expands to \d+ YAML"):
        loads_sweep(_alias_bomb() + f"base: {path}\ngrid:\n  seed: *l8\n",
                    str(tmp_path / "sweep.yaml"))
    # the same in the vehicle parameter file the scenario names
    _write(tmp_path, _alias_bomb() + "x: *l8\n", "vehicle.yaml")
    named = _write(tmp_path, BASE + "vehicle: vehicle.yaml\n", "named.yaml")
    result = CliRunner().invoke(main, ["validate", str(named)])
    assert result.exit_code == 1
    assert (f"error: {named}:7 vehicle: not a vehicle parameter file: {tmp_path / 'vehicle.yaml'}"
            ":9: the document expands to ") in result.output
    # an alias inside its own anchor would expand without end
    loop = _write(tmp_path, BASE + "description: &self [*self]\n", "loop.yaml")
    result = CliRunner().invoke(main, ["validate", str(loop)])
    assert result.exit_code == 1
    assert result.output == (f"error: {loop}:7: a node holds itself through an alias (its"
                             " expansion has no end)\n")
    # a few aliases are fine
    few = load(_write(tmp_path, BASE.replace("name: short\n", "description: &text ab\n")
                      + "name: *text\n", "few.yaml"))
    assert few.name == few.description == "ab"


@pytest.mark.parametrize("section, line, message", [
    ("controller: {name: blf, params: {kappa1: -800}}", "controller.params.kappa1",
     "must be > 0 1/(m^2 s), got -800 (controller blf)"),
    ("controller: {name: blf, params: {bogus: 1}}", "controller.params.bogus",
     "unknown parameter(s) bogus; expected one of: K1, barrier_margin"),
    ("controller: {name: blf, params: {kappa1: fast}}", "controller.params.kappa1",
     "must be a finite number [1/(m^2 s)], got 'fast' (controller blf)"),
    ("controller: {name: constant, params: {voltage: 50}}", "controller.params.voltage",
     "must be <= v_max = 2 V of the damper, got 50 (controller constant)"),
    ("controller: {name: constant, params: {voltage: -3}}", "controller.params.voltage",
     "must be a finite number >= 0 V, got -3 (controller constant)"),
    ("controller: {name: skyhook, params: {mode: banana}}", "controller.params.mode",
     "must be one of on_off, continuous, got 'banana' (controller skyhook)"),
    ("controller: {name: passive, params: {voltage: 1}}", "controller.params.voltage",
     "unknown parameter(s) voltage; expected one of: (none) (controller passive)"),
    ("controller: {name: skyhook, params: {lowpass_frequency: 800}}",
     "controller.params.lowpass_frequency",
     "must be below the Nyquist frequency 500 Hz of the 0.001 s sample period, got 800"),
    ("tires: {running: {model: fiala, params: {bogus: 1}}}", "tires.running.params.bogus",
     "unknown parameter(s) bogus; expected one of:"),
])
def test_controller_and_tire_parameters_are_checked_at_validation(tmp_path, section, line,
                                                                   message):
    path = _write(tmp_path, BASE + section + "\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 1
    assert f"error: {path}:7 {line}: {message}" in result.output
    sweep = _write(tmp_path, f"base: {tmp_path / 'ok.yaml'}\nruns:\n  - {{seed: 1}}\n"
                             f"  - {{{section.replace(': ', '.', 1).replace('.{', ': {', 1)}}}\n",
                   "sweep.yaml")
    _write(tmp_path, BASE, "ok.yaml")
    with pytest.raises(SweepError) as refused:  # a sweep's up-front validation: the same
        loads_sweep(sweep.read_text(), str(sweep))
    assert f"{sweep}:4 runs[1]" in str(refused.value) and f"{line}: {message}" in str(
        refused.value)


def test_damper_parameter_file_with_a_wrong_unit_is_refused_at_validation(tmp_path):
    from monorail_sim.scenario.schema import SHIPPED_DAMPER

    text = SHIPPED_DAMPER.read_text()
    number = next(i for i, row in enumerate(text.splitlines(), 1) if "unit: N/m" in row)
    damper = _write(tmp_path, text.replace("unit: N/m", "unit: kN/m", 1), "damper.yaml")
    path = _write(tmp_path, BASE + "dampers: {params: damper.yaml}\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 1
    assert (f"error: {path}:7 dampers.params: not an MR damper parameter file: {damper}:{number}"
            in result.output)
    assert "unit" in result.output and "kN/m" in result.output


def _last_error(result) -> str:
    return result.output.strip().splitlines()[-1]


def test_out_that_is_a_file_or_cannot_be_written_is_refused(tmp_path):
    path = _write(tmp_path, BASE + "outputs: {mcap: false, rerun: false}\n")
    taken = _write(tmp_path, "not a folder\n", "taken")
    runs = tmp_path / "runs"
    made = CliRunner().invoke(main, ["run", str(path), "--out", str(runs / "short"), "--quiet",
                                     "--duration", "0.1"])
    assert made.exit_code == 0, made.output  # something for the report to take
    for command in (["run", str(path)], ["compare", str(path)], ["report", str(runs)]):
        result = CliRunner().invoke(main, [*command, "--out", str(taken)])
        assert result.exit_code == 1, command
        assert _last_error(result) == f"error: --out: {taken}: is a file, not a folder"
        result = CliRunner().invoke(main, [*command, "--out", str(taken / "run")])
        assert result.exit_code == 1, command
        assert _last_error(result) == (f"error: --out: {taken / 'run'}: cannot create the"
                                       " folder (Not a directory)")
    assert taken.read_text() == "not a folder\n"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_out_folder_without_write_permission_is_refused(tmp_path):
    path = _write(tmp_path, BASE)
    locked_out = tmp_path / "ro"
    locked_out.mkdir(mode=0o500)
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(locked_out)])
    assert result.exit_code == 1
    assert _last_error(result) == (f"error: --out: {locked_out}: cannot write in this folder"
                                   " (Permission denied)")


def test_view_of_an_empty_folder_or_a_scenario_file_is_refused(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    path = _write(tmp_path, BASE)
    result = CliRunner().invoke(main, ["view", str(empty), "--screenshot", str(tmp_path / "a.png")])
    assert result.exit_code == 1
    assert _last_error(result) == f"error: {empty}: no run.rrd or run.mcap in this folder"
    result = CliRunner().invoke(main, ["view", str(path)])
    assert result.exit_code == 1
    assert _last_error(result) == (f"error: {path}: not a recording (expected .rrd or .mcap, or"
                                   " a run folder)")


def test_second_run_into_the_same_out_is_refused_while_the_first_holds_it(tmp_path):
    from monorail_sim.folder import locked

    path = _write(tmp_path, BASE + "outputs: {mcap: false, rerun: false}\n")
    out = tmp_path / "out"
    with locked(out):  # the first run, from this process
        (out / "summary.json").write_text('{"status": "running"}\n')
        result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"])
        assert result.exit_code == 1
        assert _last_error(result) == (
            f"error: --out: {out}: another run (pid {os.getpid()}) is writing into this folder;"
            " wait for it to end or choose another output folder")
        assert (out / "summary.json").read_text() == '{"status": "running"}\n'
    # once the first ends, the folder is free again (the lock file left behind is no lock)
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet",
                                       "--duration", "0.1"])
    assert result.exit_code == 0, result.output
    assert json.loads((out / "summary.json").read_text())["status"] == "complete"


class _Boom(Controller):
    """A controller that fails at its first sample (a plugin's bug)."""

    Params = Passive.Params

    def step(self, meas):
        raise RuntimeError("boom at the first sample")


def test_run_that_fails_leaves_a_summary_that_says_failed_and_why(tmp_path):
    from monorail_sim import registry

    registry.register(registry.CONTROLLERS, "test_boom", _Boom)
    try:
        path = _write(tmp_path, BASE + "controller: test_boom\n"
                                       "outputs: {mcap: false, rerun: false}\n")
        out = tmp_path / "out"
        result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"])
    finally:
        registry.unregister(registry.CONTROLLERS, "test_boom")
    assert result.exit_code == 1
    assert _last_error(result) == (f"error: {path}: the run failed: RuntimeError: boom at the"
                                   f" first sample ({out / 'summary.json'} says failed)")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert summary["message"] == "RuntimeError: boom at the first sample"


def test_sweep_whose_runs_fail_exits_non_zero_naming_them(tmp_path):
    _write(tmp_path, BASE + "duration: 0.1\noutputs: {mcap: false, rerun: false}\n", "base.yaml")
    sweep = _write(tmp_path, "base: base.yaml\ngrid:\n  seed: [1, 2]\n", "sweep.yaml")
    out = tmp_path / "out"
    out.mkdir()
    (out / "seed=2").write_text("a file where the run's folder goes\n")
    result = CliRunner().invoke(main, ["sweep", str(sweep), "--out", str(out), "--workers", "1",
                                       "--quiet"])
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert lines[-3].startswith("2 runs: 1 complete, 1 failed; wrote")
    assert lines[-2] == (f"run 1 seed=2 failed: FileExistsError: [Errno 17] File exists:"
                         f" '{out / 'seed=2'}'")
    assert lines[-1] == (f"error: 1 of 2 runs of {sweep} did not finish (listed above); a rerun"
                         " redoes only them")


def test_roughness_band_above_the_nyquist_figure_of_speed_and_step_is_refused(tmp_path):
    rough = "roughness:\n  running: {psd: iso8608, class: A}\n  band: [0.01, 1.0e+6]\n"
    path = _write(tmp_path, BASE.replace("speed: 10.0", "speed: 15.0") + rough)
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 1
    # 15 m/s x 1 ms = 15 mm between samples: 1 / (2 x 0.015 m) = 33.33 cycles/m
    assert _last_error(result) == (
        f"error: {path}:9 roughness.band[1]: n_max 1e+06 cycles/m is above the Nyquist figure"
        " 33.33 cycles/m of the tires' sampling: at 15 m/s a physics_step of 0.001 s samples"
        " the guideway every 0.015 m, and 1/(2 v dt) is the shortest wave it resolves; lower"
        " n_max or physics_step")
    load(_write(tmp_path, BASE.replace("speed: 10.0", "speed: 15.0")
                + rough.replace("1.0e+6", "33.0"), "ok.yaml"))
    smooth = rough.replace("iso8608, class: A", "none")  # nothing to sample
    load(_write(tmp_path, BASE + smooth, "smooth.yaml"))


def test_preload_outside_its_physical_range_is_refused(tmp_path):
    path = _write(tmp_path, BASE + "preload: 1.0e+9\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 1
    # shipped vehicle: K3 = 325 kN/m, guide-tire radius 0.365 m: 0.25 x 0.365 x 325e3 = 29656 N
    assert _last_error(result) == (
        f"error: {path}:7 preload: must be <= 29656 N: it would compress the guide tires by"
        " preload / K = 3076923 mm, more than 0.25 of their radius 0.365 m")
    assert load(_write(tmp_path, BASE + "preload: 29000\n", "ok.yaml")).preload == 29000


def _vehicle(tmp_path: Path, old: str, new: str) -> Path:
    from monorail_sim.scenario import SHIPPED_VEHICLE

    text = SHIPPED_VEHICLE.read_text()
    assert text.count(old) == 1
    return _write(tmp_path, text.replace(old, new), "vehicle.yaml")


def test_tire_deflection_beyond_the_tire_radius_is_a_divergence(tmp_path):
    # running tires of 5 kN/m (for 509.58): the static sag alone is 6.5 m
    _vehicle(tmp_path, "K2: {value: 509580.0", "K2: {value: 5000.0")
    path = _write(tmp_path, BASE + "vehicle: vehicle.yaml\n")
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"])
    assert result.exit_code == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged"
    assert summary["message"].startswith(
        "diverged at t = 0.0000 s: while settling, at t = -0.2000 s: tire bogie_front/run_FL is"
        " compressed by"
        " 6.529 m, more than its radius 0.503 m; state: ")
    assert _last_error(result) == f"error: {summary['message']}"


@pytest.mark.parametrize("case, change", [
    ("wind", "wind: {speed: 300}\n"),
    ("light body", "vehicle: vehicle.yaml\n"),
])
def test_divergence_while_settling_is_the_runs_diverged_result(tmp_path, case, change):
    if case == "light body":
        _vehicle(tmp_path, "mass: {value: 14220.0", "mass: {value: 14.22")  # t read as kg
    path = _write(tmp_path, BASE + change)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"])
    assert result.exit_code == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged"
    assert summary["message"].startswith("diverged at t = 0.0000 s: while settling, at t = -0.")
    assert _last_error(result) == f"error: {summary['message']}"
    assert {"run.mcap", "run.rrd"} <= {p.name for p in out.iterdir()}  # closed, not running


def test_report_takes_only_runs_that_cover_the_studys_region(tmp_path):
    from monorail_sim.report import build_report
    from monorail_sim.run import run_scenario

    root = Path(__file__).resolve().parents[1]
    sc = load(root / "scenarios" / "thesis_sec6_1_r300_passive.yaml")
    quick = {"settle": 0.2, "outputs.mcap": False, "outputs.rerun": False}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the route's design-rule findings
        # stopped short of the route (run --duration 2): its metrics are of 30 m of 560 m
        _, short = run_scenario(override(sc, quick), tmp_path / "runs" / "short", duration=2.0)
        # the same 2 s measured over the 30 m it covers
        _, covering = run_scenario(override(sc, {**quick, "metrics.region": [0, 30]}),
                                   tmp_path / "runs" / "covering", duration=2.0)
    assert short["scenario_data"]["duration"] == 2.0  # the duration actually run
    report = build_report([tmp_path / "runs"], tmp_path / "report")
    assert [s.reason for s in report.skipped] == [
        "ran 2 s, to 30 m: short of the end of the route at 560 m, so it is no cell of the"
        " study its scenario matches"]
    assert report.skipped[0].folder == tmp_path / "runs" / "short"
    assert report.runs == [tmp_path / "runs" / "covering"]
    cell = report.table("table_6_1").cell("300", "Passive [m]")
    assert cell.ours == covering["metrics"]["front_bogie_lateral_ptp"]
    assert "short of the end of the route at 560 m" in report.markdown.read_text()


def test_physics_step_that_implies_too_many_steps_is_refused(tmp_path):
    # (settle 0.2 s + 30 m at 10 m/s = 3 s) / 1e-9 s = 3.2e9 steps, for a bound of 1e6
    path = _write(tmp_path, BASE + "physics_step: 1.0e-9\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 1
    assert _last_error(result) == (
        f"error: {path}:7 physics_step: the run takes 3.2e+09 physics steps (settle 0.2 s + run"
        " 3 s) / physics_step 1e-09 s, more than the 1000000 a run may take (about 2 min and"
        " 2.9 GB of recorded steps); raise physics_step or shorten the run")
    # settling counts: 1000 s of it at 1 ms is 1e6 steps and the run's 3 s more
    long = _write(tmp_path, BASE.replace("settle: 0.2", "settle: 1000"), "long.yaml")
    result = CliRunner().invoke(main, ["validate", str(long)])
    assert result.exit_code == 1
    assert _last_error(result).startswith(f"error: {long}:6 settle: the run takes 1.003e+06")
    # --duration is checked as the field it sets
    fine = BASE + "physics_step: 1.0e-6\nsensors: {rate: 1000}\noutputs: {pose_rate: 100}\n"
    short = _write(tmp_path, fine + "duration: 0.5\n", "d.yaml")  # 7e5 steps
    result = CliRunner().invoke(main, ["run", str(short), "--duration", "2",
                                       "--out", str(tmp_path / "out")])
    assert result.exit_code == 1
    assert _last_error(result).startswith("error: --duration: physics_step: the run takes"
                                          " 2.2e+06 physics steps (settle 0.2 s + run 2 s)")
    assert not (tmp_path / "out").exists()
    # below the bound it loads: 3.2 s at 4 us is 8e5 steps
    ok = load(_write(tmp_path, fine.replace("1.0e-6", "4.0e-6"), "ok.yaml"))
    assert ok.physics_step == 4.0e-6


def _start_run(tmp_path: Path, text: str, *args: str):
    """``monorail-sim run`` in a process of its own, and its output folder."""
    import subprocess
    import sys

    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "monorail_sim.cli", "run",
                             str(_write(tmp_path, text)), "--out", str(out), "--quiet", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return proc, out


def _wait_for(check, proc, seconds: float = 60.0) -> None:
    import time

    end = time.monotonic() + seconds
    while not check():
        assert proc.poll() is None, proc.communicate()[0]
        assert time.monotonic() < end, "timed out"
        time.sleep(0.02)


def _stop(proc, signum, out: Path) -> tuple[float, str]:
    """Send ``signum``; the seconds until the summary no longer says running, and the
    output of the process (which must end within a few seconds more)."""
    import time

    sent = time.monotonic()
    proc.send_signal(signum)
    while _status(out).get("status") in (None, "running") and time.monotonic() - sent < 30:
        time.sleep(0.005)
    took = time.monotonic() - sent
    output = proc.communicate(timeout=5)[0]
    return took, output


def _status(out: Path) -> dict:
    try:
        return json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):  # not there yet, or being written
        return {}


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_signal_during_settling_stops_the_run_within_a_second(tmp_path, signame):
    import signal
    import time

    # settle 900 s: 900 000 steps, 10 s and more of settling at 80 000 steps a second,
    # before anything is recorded
    proc, out = _start_run(tmp_path, BASE.replace("settle: 0.2", "settle: 900"))
    _wait_for(lambda: _status(out).get("status") == "running", proc)
    time.sleep(2.5)  # past the set-up (about 1.5 s), well inside the settling
    took, output = _stop(proc, getattr(signal, signame), out)
    assert took < 1.0, output
    assert proc.returncode == 1
    message = (f"interrupted by {signame} during set-up and settling, before t = 0: nothing"
               " recorded")
    assert output.strip().splitlines()[-1] == f"error: {message}"
    summary = _status(out)
    assert (summary["status"], summary["message"]) == ("interrupted", message)
    assert summary["simulated_time_s"] == 0.0


def test_signal_during_set_up_stops_before_the_model_is_built(tmp_path):
    import signal

    proc, out = _start_run(tmp_path, BASE)
    _wait_for(lambda: _status(out).get("status") == "running", proc)
    took, output = _stop(proc, signal.SIGTERM, out)  # building the model, or settling (0.2 s)
    assert took < 1.0, output
    assert proc.returncode == 1
    summary = _status(out)
    assert summary["status"] == "interrupted"
    assert summary["message"] == ("interrupted by SIGTERM during set-up and settling, before"
                                  " t = 0: nothing recorded")


def test_signal_during_the_run_keeps_what_it_recorded(tmp_path):
    import signal

    from monorail_sim.run import load_run

    # 2 km: some 4 min at the recording's pace, of which a few seconds run
    proc, out = _start_run(tmp_path, BASE.replace("length: 30", "length: 2000"))
    _wait_for(lambda: (out / "run.mcap").is_file()
              and (out / "run.mcap").stat().st_size > 200_000, proc)
    took, output = _stop(proc, signal.SIGTERM, out)
    assert took < 1.0, output
    assert proc.returncode == 1
    summary = _status(out)
    assert summary["status"] == "interrupted"
    assert summary["message"].startswith("interrupted at t = ")
    reached = summary["simulated_time_s"]
    assert reached > 0.1
    result = load_run(out)
    assert result.status == "interrupted"
    assert result.time[-1] == pytest.approx(reached - 0.001, abs=1e-9)


def test_signal_while_writing_the_results_ends_the_run_interrupted_with_them_whole(
        tmp_path, monkeypatch):
    import signal

    from monorail_sim import run as run_module
    from monorail_sim.run import load_run, run_scenario

    metrics = run_module.scenario_metrics

    def signalled(*args):  # the signal arrives as the metrics are computed
        os.kill(os.getpid(), signal.SIGINT)
        return metrics(*args)

    monkeypatch.setattr(run_module, "scenario_metrics", signalled)
    result, summary = run_scenario(load(_write(tmp_path, BASE)), tmp_path / "out", duration=0.2)
    assert summary["status"] == "interrupted"
    assert summary["message"] == ("interrupted by SIGINT while writing the results; the run had"
                                  " completed to t = 0.2000 s and its recordings are whole")
    assert _status(tmp_path / "out")["status"] == "interrupted"
    recorded = load_run(tmp_path / "out")
    assert recorded.status == "complete" and recorded.time.size == 200
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # given back


def _sweep_files(tmp_path: Path, base: str, grid: str) -> Path:
    (tmp_path / "base.yaml").write_text(base)
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"base: base.yaml\ngrid:\n  seed: {grid}\n")
    return sweep


# The short route, 0.1 s recorded, no recordings.
SHORT_BASE = BASE + "duration: 0.1\noutputs: {mcap: false, rerun: false}\n"


def test_sweep_states_its_run_count_and_estimate_before_starting(tmp_path):
    sweep = _sweep_files(tmp_path, SHORT_BASE, "[1, 2, 3]")
    result = CliRunner().invoke(main, ["sweep", str(sweep), "--out", str(tmp_path / "out"),
                                       "--workers", "2"])
    assert result.exit_code == 0, result.output
    # (0.2 s settle + 0.1 s) / 1 ms = 300 steps of 9e-5 s: 0.027 s; 2 rounds on 2 workers
    assert result.output.splitlines()[0] == (
        f"{sweep}: 3 runs of about 0.027 s each: about 0:00:00 on 2 workers")
    assert result.output.splitlines()[1].startswith("0/3 runs")


def test_sweep_above_the_run_limit_is_refused_unless_yes(tmp_path, monkeypatch):
    from monorail_sim import sweep as sweeps

    sweep = _sweep_files(tmp_path, SHORT_BASE, "[" + ", ".join(map(str, range(1001))) + "]")
    planned = []
    monkeypatch.setattr(sweeps, "_plan", lambda *a: planned.append(a) or ([], []))
    result = CliRunner().invoke(main, ["sweep", str(sweep), "--out", str(tmp_path / "out")])
    assert result.exit_code == 1
    last = result.output.strip().splitlines()[-1]
    assert last.startswith(f"error: {sweep}:2 grid: 1001 runs of about 0.027 s each: about ")
    assert last.endswith(", more than the 1000 runs a sweep starts without being told to:"
                         " give --yes (yes=True) to start it")
    assert planned == [] and not (tmp_path / "out").exists()  # refused before validating
    monkeypatch.undo()
    monkeypatch.setattr(sweeps, "MAX_RUNS", 2)
    small = _sweep_files(tmp_path, SHORT_BASE, "[1, 2, 3]")
    result = CliRunner().invoke(main, ["sweep", str(small), "--out", str(tmp_path / "out"),
                                       "--workers", "1"])
    assert result.exit_code == 1
    assert "3 runs of about 0.027 s each: about 0:00:00 on 1 worker, more than the 2 runs" \
        in result.output
    result = CliRunner().invoke(main, ["sweep", str(small), "--out", str(tmp_path / "out"),
                                       "--workers", "1", "--yes", "--quiet"])
    assert result.exit_code == 0, result.output
    assert "3 runs: 3 complete" in result.output


def test_sigint_stops_a_sweep_cleanly(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    import pandas as pd

    # runs of some 25 s each: two are under way when the sweep is stopped, two not started
    sweep = _sweep_files(tmp_path, SHORT_BASE.replace("length: 30", "length: 2000")
                         .replace("duration: 0.1", "duration: 180")
                         .replace("{mcap: false, rerun: false}", "{rerun: false}"),
                         "[1, 2, 3, 4]")
    out = tmp_path / "out"
    # a Ctrl-C on a terminal reaches the whole process group: so does this
    proc = subprocess.Popen([sys.executable, "-m", "monorail_sim.cli", "sweep", str(sweep),
                             "--out", str(out), "--workers", "2"], start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    end = time.monotonic() + 120
    while len(list(out.glob("*/run.mcap"))) < 2:
        assert proc.poll() is None, proc.communicate()[0]
        assert time.monotonic() < end
        time.sleep(0.05)
    time.sleep(0.5)
    sent = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    output = proc.communicate(timeout=60)[0]
    took = time.monotonic() - sent
    assert proc.returncode == 1, output
    assert took < 10, output
    assert "Traceback" not in output and "leaked" not in output, output
    lines = output.strip().splitlines()
    assert lines[-1] == (f"error: the sweep was stopped by SIGINT: 4 of 4 runs of {sweep} did not"
                         " finish (listed above); a rerun redoes only them")
    assert "run 2 seed=3 interrupted: not started: the sweep was stopped by SIGINT" in lines
    assert "run 3 seed=4 interrupted: not started: the sweep was stopped by SIGINT" in lines
    table = pd.read_csv(out / "results.csv")
    assert list(table["status"]) == ["interrupted"] * 4
    for folder in (out / "seed=1", out / "seed=2"):
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["status"] == "interrupted"
        assert summary["message"].startswith("interrupted at t = ")
    assert not (out / "seed=3").exists() and not (out / ".stop").exists()


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory) -> Path:
    """A complete 3 s run's folder (several MCAP chunks), written by `run`."""
    tmp = tmp_path_factory.mktemp("finished")
    path = _write(tmp, BASE.replace("length: 30", "length: 100"))
    out = tmp / "run"
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--duration", "3",
                                       "--quiet"])
    assert result.exit_code == 0, result.output
    return out


def test_load_run_of_an_mcap_overwritten_in_the_middle_warns_naming_the_file_and_what_is_missing(
        finished_run, tmp_path):
    import re

    from monorail_sim.record.mcap_reader import DamagedRecordingWarning
    from monorail_sim.run import load_run

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the whole file loads without a word
        whole = load_run(finished_run)
    assert whole.status == "complete"
    data = bytearray((finished_run / "run.mcap").read_bytes())
    middle = len(data) // 2
    data[middle:middle + 4096] = bytes(4096)  # overwritten in the middle
    damaged = tmp_path / "run.mcap"
    damaged.write_bytes(bytes(data))
    with pytest.warns(DamagedRecordingWarning) as caught:
        back = load_run(damaged)
    assert len(caught) == 1
    message = str(caught[0].message)
    match = re.fullmatch(
        re.escape(f"{damaged}: the recording is damaged at byte ") + r"(\d+)"
        + re.escape(f" of {len(data)} (a chunk's data are corrupt); samples read up to t = ")
        + r"([0-9.]+) s; missing: the samples after it up to t = ([0-9.]+) s \((\d+) of (\d+)"
        r" messages\), and the run's status record", message)
    assert match, message
    at, read_to, end, lost, total = (float(g) for g in match.groups())
    assert at <= middle and lost > 0 and total > lost
    assert read_to == pytest.approx(back.time[-1], abs=1e-3) and read_to < end
    assert end == pytest.approx(whole.time[-1], abs=2e-3)
    assert 0 < back.time.size < whole.time.size
    assert back.status == "interrupted"
    assert back.message == f"the recording is damaged: a chunk's data are corrupt at byte {at:.0f}"


def test_view_screenshot_of_a_damaged_runs_mcap_exits_non_zero_saying_what_is_missing(
        finished_run, tmp_path):
    data = bytearray((finished_run / "run.mcap").read_bytes())
    middle = len(data) // 2
    data[middle:middle + 4096] = bytes(4096)
    damaged = tmp_path / "run.mcap"  # no run.rrd beside it
    damaged.write_bytes(bytes(data))
    png = tmp_path / "x.png"
    result = CliRunner().invoke(main, ["view", str(damaged), "--screenshot", str(png)])
    assert result.exit_code == 1
    last = _last_error(result)
    assert last.startswith(f"error: {damaged}: the recording is damaged at byte "), last
    assert " (a chunk's data are corrupt); samples read up to t = " in last
    assert "; missing: the samples after it up to t = " in last
    assert last.endswith(" messages), and the run's status record. The viewer cannot show a "
                         "cut or damaged MCAP (it would be empty): monorail_sim.run.load_run "
                         "reads the part before it"), last
    assert not png.exists()
