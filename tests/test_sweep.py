"""Tests of monorail_sim.sweep: sweep files, Dask execution, results and resuming."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pandas as pd
import pytest

from monorail_sim import registry
from monorail_sim.run import run_scenario
from monorail_sim.scenario import ScenarioError, load, loads
from monorail_sim.sweep import (
    SweepError,
    flatten_metrics,
    fingerprint,
    load_sweep,
    run_name,
    run_sweep,
)

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = sorted((ROOT / "scenarios" / "sweeps").glob("*.yaml"))

# A short route (57 m at 10 m/s, within eq. 2.15 and 2.18): 1 s recorded after 0.2 s settling, rough running surface
# so that the seed changes the result; no recordings (they cost wall time, not checked here).
BASE = """\
name: sweep_test
speed: 10.0
track:
  segments:
    - {type: straight, length: 12}
    - {type: transition, length: 25}
    - {type: circular, length: 20, radius: 150, cant: 0.068, hand: right}
  strict: false
roughness:
  running: {psd: iso8608, left: 3.0e-6, right: 3.0e-6}
  band: [0.1, 10.0]
controller: passive
settle: 0.2
duration: 1.0
seed: 1
outputs: {mcap: false, rerun: false}
"""


@pytest.fixture
def base(tmp_path: Path) -> Path:
    path = tmp_path / "base.yaml"
    path.write_text(BASE)
    return path


def _sweep(folder: Path, text: str, name: str = "sweep.yaml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def _mtimes(out: Path) -> dict[str, int]:
    return {p.parent.name: p.stat().st_mtime_ns for p in out.glob("*/summary.json")}


def _metrics(folder) -> dict:
    return json.loads((Path(folder) / "summary.json").read_text())["metrics"]


def _same(a, b) -> bool:
    """Exactly equal, NaN equal to NaN and to None (a missing metric)."""
    na = a is None or (isinstance(a, float) and math.isnan(a))
    nb = b is None or (isinstance(b, float) and math.isnan(b))
    return (na and nb) or a == b


# -- sweep files --------------------------------------------------------------------------

def test_run_name_is_made_of_the_values():
    values = {"track.segments[2].radius": 100, "controller.name": "blf"}
    assert run_name(values) == "track.segments.2.radius=100__controller.name=blf"
    assert run_name({"track.segments[2].radius": 100.0}) == run_name(
        {"track.segments[2].radius": 100})
    assert run_name({"wind.speed": 2.5, "seed": 3}) == "wind.speed=2.5__seed=3"


def test_run_name_hashes_what_it_cannot_keep():
    a = run_name({"controller.params": {"voltage": 1.5}})
    b = run_name({"controller.params": {"voltage": 1.25}})
    assert a != b
    assert a.startswith("controller.params=") and a[-9] == "~"
    assert a == run_name({"controller.params": {"voltage": 1.5}})  # stable
    long = run_name({f"controller.params.k{i}": 1.0 * i for i in range(20)})
    assert len(long) <= 120 and long[-9] == "~"


def test_grid_is_the_cartesian_product(tmp_path, base):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep = load_sweep(_sweep(tmp_path, "base: base.yaml\nset: {settle: 0.1}\nduration: 0.5\n"
                                  "grid:\n  wind.speed: [0, 2.5]\n"
                                  "  controller.name: [passive, constant]\n"))
    assert [r.values for r in sweep.runs] == [
        {"wind.speed": 0, "controller.name": "passive"},
        {"wind.speed": 0, "controller.name": "constant"},
        {"wind.speed": 2.5, "controller.name": "passive"},
        {"wind.speed": 2.5, "controller.name": "constant"}]
    assert sweep.keys == ["wind.speed", "controller.name"]
    last = sweep.runs[3].scenario
    assert (last.wind.speed, last.controller.name, last.settle, last.duration) == (
        2.5, "constant", 0.1, 0.5)
    assert sweep.name == "sweep"


def test_runs_list_and_fingerprint(tmp_path, base):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep = load_sweep(_sweep(tmp_path, 'base: base.yaml\nruns:\n  - {seed: 4}\n'
                                  '  - {"track.segments[2].radius": 120, seed: 4}\n'))
    one, two = sweep.runs
    assert two.scenario.track.segments[2].radius == 120.0
    assert one.fingerprint != two.fingerprint
    assert one.fingerprint == fingerprint(loads(BASE.replace("seed: 1", "seed: 4"),
                                                str(base)))
    assert sweep.keys == ["seed", "track.segments[2].radius"]


BAD = [
    # (name, sweep text, line, path, words of the message)
    ("unknown field path", "base: base.yaml\ngrid:\n  controller.name: [passive]\n"
     "  wind.sped:\n    - 1\n", 4, "grid.wind.sped", ["unknown field 'sped'", "run 0",
                                                       "base.yaml wind.sped"]),
    ("unknown list item", "base: base.yaml\ngrid:\n  track.segments[7].radius: [100]\n", 3,
     "grid.track.segments[7].radius", ["no list item [7]"]),
    ("unknown key", "base: base.yaml\ngrids:\n  wind.speed: [1]\n", 2, "grids",
     ["unknown field 'grids'", "grid, runs"]),
    ("empty grid", "base: base.yaml\ngrid: {}\n", 2, "grid", ["must not be empty"]),
    ("empty values", "base: base.yaml\ngrid:\n  wind.speed: []\n", 3, "grid.wind.speed",
     ["must not be empty"]),
    ("malformed YAML", "base: base.yaml\ngrid:\n  wind.speed: [1, 2\n", 4, "",
     ["malformed YAML"]),
    ("unquoted brackets", "base: base.yaml\nruns:\n  - {track.segments[2].radius: 100}\n", 3,
     "", ["malformed YAML", 'quote a field path with brackets']),
    ("bad value", "base: base.yaml\ngrid:\n  controller.name: [passive]\n"
     "  track.segments[2].radius:\n    - 100\n    - -5\n", 6,
     "grid.track.segments[2].radius[1]",
     ["run 1 (controller.name=passive, track.segments[2].radius=-5)",
      "track.segments[2].radius: must be > 0 m, got -5"]),
    ("bad run", "base: base.yaml\nruns:\n  - {wind.speed: 1}\n  - {wind.speed: -1}\n", 4,
     "runs[1].wind.speed", ["run 1 (wind.speed=-1)", "must be >= 0 m/s"]),
    ("unknown controller", "base: base.yaml\ngrid:\n  controller.name: [passive, nope]\n", 3,
     "grid.controller.name[1]", ["unknown controller 'nope'"]),
    ("bad field path", "base: base.yaml\ngrid:\n  'wind..speed': [1]\n", 3, "grid.wind..speed",
     ["field path must look like"]),
    ("both forms", "base: base.yaml\ngrid: {wind.speed: [1]}\nruns: [{wind.speed: 1}]\n", 3,
     "runs", ["not both"]),
    ("neither form", "base: base.yaml\n", 1, "", ["give grid"]),
    ("missing base", "base: nope.yaml\ngrid: {wind.speed: [1]}\n", 1, "base",
     ["file not found"]),
    ("repeated run", "base: base.yaml\nruns:\n  - {wind.speed: 1}\n  - {wind.speed: 1.0}\n", 4,
     "runs[1]", ["repeats run 0"]),
    ("past the route", "base: base.yaml\nduration: 100\ngrid: {wind.speed: [1]}\n", 2,
     "duration", ["past the route's end"]),
    ("duplicate key", "base: base.yaml\ngrid:\n  wind.speed: [1]\n  wind.speed: [2]\n", 4,
     "grid.wind.speed", ["duplicate key"]),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_sweep_files_say_where(tmp_path, base, case):
    _, text, line, path, words = case
    file = _sweep(tmp_path, text, "bad.yaml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(SweepError) as info:
            load_sweep(file)
    error = info.value
    assert (error.file, error.line, error.path) == (str(file), line, path)
    assert str(error).startswith(f"{file}:{line}")
    for word in words:
        assert word in str(error)


def test_base_errors_name_the_base(tmp_path):
    (tmp_path / "base.yaml").write_text(BASE.replace("speed: 10.0", "speed: -1"))
    with pytest.raises(ScenarioError) as info:
        load_sweep(_sweep(tmp_path, "base: base.yaml\ngrid: {seed: [1]}\n"))
    assert f"{tmp_path / 'base.yaml'}:2 speed" in str(info.value)


def test_flatten_metrics():
    flat = flatten_metrics({"a": 1.0, "dlc": {"bogie_front/run_FL": 0.5}, "b": None,
                            "c": {"x": {"y": 2}}})
    assert flat == {"a": 1.0, "dlc[bogie_front/run_FL]": 0.5, "b": None, "c[x][y]": 2}


EXPECTED_RUNS = {"thesis_table_6_1": 16, "thesis_fig_6_12": 16, "thesis_table_2_5": 20,
                 "thesis_table_4_1": 8, "thesis_quarter_car": 4, "thesis_sec5_4": 48,
                 "thesis_table_4_3": 8}


@pytest.mark.parametrize("path", SWEEPS, ids=[p.stem for p in SWEEPS])
def test_shipped_sweeps_validate(path):
    text = path.read_text()
    missing = [c for c in ("qlf", "blf", "hinf", "skyhook")
               if c in text and c not in registry.names(registry.CONTROLLERS)]
    if missing:
        pytest.skip(f"{path.name}: controller(s) {', '.join(missing)} not installed yet")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep = load_sweep(path)
    assert len(sweep.runs) == EXPECTED_RUNS[path.stem]
    assert len({r.name for r in sweep.runs}) == len(sweep.runs)


def _dump(scenario) -> dict:
    data = scenario.model_dump(mode="json")
    return {k: v for k, v in data.items() if k not in ("name", "description")}


@pytest.mark.parametrize("sweep_file, values, scenario_file", [
    ("thesis_table_6_1", {"track.segments[2].radius": 60, "controller.name": "passive"},
     "thesis_sec6_1_r060_passive"),
    ("thesis_table_6_1", {"track.segments[2].radius": 200, "controller.name": "blf"},
     "thesis_sec6_1_r200_blf"),
    ("thesis_fig_6_12", {"wind.speed": 3, "controller.name": "passive"},
     "thesis_sec6_2_wind_3ms"),
    ("thesis_table_4_1", {"model": "full", "controller.name": "passive"}, "thesis_sec4_1"),
])
def test_shipped_sweeps_reproduce_the_thesis_scenarios(sweep_file, values, scenario_file):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep = load_sweep(ROOT / "scenarios" / "sweeps" / f"{sweep_file}.yaml")
        shipped = load(ROOT / "scenarios" / f"{scenario_file}.yaml")
    run = next(r for r in sweep.runs if r.values == values)
    assert _dump(run.scenario) == _dump(shipped)


def test_table_2_5_runs_the_max_speed_route():
    from monorail_sim import maxspeed, quasistatic
    from monorail_sim.vehicle.params import load_params

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep = load_sweep(ROOT / "scenarios" / "sweeps" / "thesis_table_2_5.yaml")
    params = load_params()
    pairs = [(r, c) for r in (50, 100, 150, 200, 300) for c in (0.03, 0.05, 0.08, 0.12)]
    assert [(r.scenario.track.segments[2].radius, r.scenario.track.segments[2].cant)
            for r in sweep.runs] == pairs
    for run in sweep.runs:
        sc = run.scenario
        circle = sc.track.segments[2]
        v = quasistatic.max_curving_speed_quasistatic(circle.radius, circle.cant, 13000.0,
                                                      params, form="b")
        assert v - 0.01 < sc.speed <= v  # rounded down to 0.01 m/s
        length = maxspeed.transition_length(circle.radius, v)
        assert length <= sc.track.segments[1].length < length + 0.1
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            check = loads(maxspeed.route_yaml(circle.radius, circle.cant, sc.speed, 13000.0,
                                              sc.track.segments[1].length))
        assert _dump(sc) == _dump(check)


# -- running ------------------------------------------------------------------------------

GRID8 = ("base: base.yaml\ngrid:\n  controller.name: [uncontrolled, passive]\n"
         "  seed: [1, 2]\n  wind.speed: [0, 4]\n")


def test_sweep_on_two_workers_equals_runs_one_by_one(tmp_path, base):
    calls, saved_rows = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep = load_sweep(_sweep(tmp_path, GRID8))
    out = tmp_path / "out"

    def progress(p) -> None:
        calls.append(p)
        if p.last is not None:  # the table is on disk before each report
            saved_rows.append(len(pd.read_csv(out / "results.csv")))

    table = run_sweep(sweep, out, workers=2, progress=progress)
    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        alone = [run_scenario(run.scenario)[1]["metrics"] for run in sweep.runs]
    serial = time.perf_counter() - started
    print(f"\n8 runs: sweep on 2 workers {table.attrs['wall_time_s']:.1f} s (cluster start "
          f"included), one by one {serial:.1f} s")
    assert len(table) == 8 and list(table["index"]) == list(range(8))
    assert (table["status"] == "complete").all() and not table["skipped"].any()
    assert len({m["body_lateral_accel_rms"] for m in alone}) == 8  # every run differs
    for (_, row), run, metrics in zip(table.iterrows(), sweep.runs, alone):
        assert row["run"] == run.name and Path(row["folder"]) == out / run.name
        assert _metrics(out / run.name) == metrics  # bit for bit, every metric
        for key, value in flatten_metrics(metrics).items():
            assert _same(row[key], value), key
        assert row["controller.name"] == run.values["controller.name"]
    for name, reader in (("results.csv", pd.read_csv), ("results.parquet", pd.read_parquet)):
        saved = reader(out / name)
        assert list(saved["run"]) == list(table["run"])
        assert (saved["body_roll_ptp"] == table["body_roll_ptp"]).all()
    assert (calls[0].done, calls[0].total, calls[0].eta_s) == (0, 8, None)
    assert [c.done for c in calls] == list(range(9))
    assert calls[-1].eta_s == 0.0 and all(c.eta_s is not None for c in calls[1:])
    assert saved_rows == list(range(1, 9))


def test_workers_or_scheduler(tmp_path, base):
    with pytest.raises(ValueError, match="not both"):
        run_sweep(_sweep(tmp_path, GRID8), tmp_path / "out", workers=2,
                  scheduler="tcp://127.0.0.1:1")
    with pytest.raises(ValueError, match="workers must be >= 1"):
        run_sweep(_sweep(tmp_path, GRID8), tmp_path / "out", workers=0)


def test_killed_worker_loses_nothing_and_rerun_skips(tmp_path, base):
    from dask.distributed import Client, LocalCluster

    text = ("base: base.yaml\nduration: 1.5\ngrid:\n  controller.name: [passive, constant]\n"
            "  seed: [1, 2, 3]\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep = load_sweep(_sweep(tmp_path, text))
    out = tmp_path / "out"
    killed = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:

        def kill_one(progress) -> None:
            if progress.last is None or killed:
                return
            busy = [w for w, keys in client.processing().items() if keys]
            pids = client.run(os.getpid)
            os.kill(pids[busy[0]], signal.SIGKILL)  # a worker in the middle of a run
            killed.append(busy[0])

        table = run_sweep(sweep, out, scheduler=cluster.scheduler_address, progress=kill_one)
        assert killed
        assert sorted(table["run"]) == sorted(r.name for r in sweep.runs)  # each once
        assert (table["status"] == "complete").all()

        before = _mtimes(out)
        again = run_sweep(sweep, out, scheduler=cluster.scheduler_address)
        assert again.attrs["skipped"] == 6 and again.attrs["executed"] == 0
        assert again["skipped"].all() and _mtimes(out) == before
        diff = [c for c in table.columns if not again[c].equals(table[c])]
        assert diff == ["skipped"], (diff, [(again[c].tolist(), table[c].tolist()) for c in diff])

        # partial runs are redone: a summary left 'running', a missing one, a changed scenario
        partial, missing, changed = (out / sweep.runs[i].name for i in (0, 1, 2))
        summary = json.loads((partial / "summary.json").read_text())
        (partial / "summary.json").write_text(json.dumps(summary | {"status": "running"}))
        (missing / "summary.json").unlink()
        meta = json.loads((changed / "sweep_run.json").read_text())
        (changed / "sweep_run.json").write_text(json.dumps(meta | {"fingerprint": "0" * 64}))
        before = _mtimes(out)
        redone = run_sweep(sweep, out, scheduler=cluster.scheduler_address)
    assert redone.attrs["skipped"] == 3 and redone.attrs["executed"] == 3
    after = _mtimes(out)
    assert {n for n in after if after[n] != before.get(n)} == {
        partial.name, missing.name, changed.name}
    timing = ["skipped", "wall_time_s"]  # the rest is the same, bit for bit
    assert redone.drop(columns=timing).equals(table.drop(columns=timing))


def _start(args: list[str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def test_sweep_on_an_existing_scheduler(tmp_path, base):
    from dask.distributed import Client

    file = tmp_path / "scheduler.json"
    procs = []
    try:
        procs.append(_start(["scheduler", "--host", "127.0.0.1", "--port", "0",
                             "--no-dashboard", "--scheduler-file", str(file)]))
        deadline = time.monotonic() + 60
        while not file.is_file() or not file.read_text().strip():
            if time.monotonic() > deadline or procs[0].poll() is not None:
                pytest.fail("dask scheduler did not start")
            time.sleep(0.2)
        address = json.loads(file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(_start(["worker", address, "--nworkers", "1", "--nthreads", "1",
                             "--no-dashboard"]))
        with Client(address) as client:
            client.wait_for_workers(1, timeout=60)
        # the second run's parameter file is valid when the sweep is validated and broken
        # before it runs: the run fails in the worker, the sweep goes on
        from monorail_sim.scenario import SHIPPED_VEHICLE

        vehicle = tmp_path / "vehicle.yaml"
        vehicle.write_text(SHIPPED_VEHICLE.read_text())
        text = ("base: base.yaml\nset: {outputs.mcap: true, outputs.rerun: true}\n"
                "runs:\n  - {controller.name: constant}\n"
                "  - {vehicle: vehicle.yaml}\n")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sweep = load_sweep(_sweep(tmp_path, text))
        vehicle.write_text("not: a vehicle\n")
        out = tmp_path / "out"
        table = run_sweep(sweep, out, scheduler=address)
        ok, bad = table.iloc[0], table.iloc[1]
        assert ok["status"] == "complete"
        assert {"summary.json", "run.mcap", "run.rrd", "sweep_run.json"} <= {
            p.name for p in (out / ok["run"]).iterdir()}
        assert bad["status"] == "failed" and str(vehicle) in bad["message"]
        assert bad["message"].startswith("ParameterError")
        assert json.loads((out / bad["run"] / "summary.json").read_text())["status"] == "failed"
        assert table.attrs["failed"] == 1
        again = run_sweep(sweep, out, scheduler=address)  # the failed run is made again
        assert again.attrs["skipped"] == 1 and again.attrs["executed"] == 1
        assert list(again["status"]) == ["complete", "failed"]
    finally:
        for proc in reversed(procs):  # the worker first; each in its own process group
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for proc in reversed(procs):
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
