"""Benchmarks: the co-simulation beside MuJoCo's bare step, the flagship command, sweeps.

``bench`` times, in one process, ``seconds`` of the co-simulation's recorded run (the loop,
the plugins and the block recording; no files), MuJoCo's ``mj_step`` of the same model
from the same settled state (``plugin_step``: the physics with its plugins), and
``mj_step`` of the same vehicle with every plugin removed (``bare``: bodies, joints and
accelerometers), both in one ``mj_step(nstep=n)`` call as the run's rollout steps (no
Python a step): ``overhead_ratio`` = co-simulation / bare, the figure of issue 12, and
``plugin_ratio`` = co-simulation / plugin_step, what the Python loop adds to MuJoCo. All
three run with MuJoCo's profiling timer off, as a run does (``engine.step_timer_off``).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from monorail_sim.engine import step_timer_off
from monorail_sim.full.cosim import CoSimulation
from monorail_sim.vehicle.mjcf import build_model


class _Best:
    """The best wall and CPU time of repeated timings [s] (the CPU time of this process:
    on a shared machine the wall time also counts the waits for a core)."""

    def __init__(self) -> None:
        self.wall = self.cpu = float("inf")

    def __enter__(self):
        self._start = (time.perf_counter(), time.process_time())
        return self

    def __exit__(self, *exc) -> None:
        self.wall = min(self.wall, time.perf_counter() - self._start[0])
        self.cpu = min(self.cpu, time.process_time() - self._start[1])


@step_timer_off()
def _time_steps(model, data, n: int, repeats: int) -> _Best:
    """Best wall and CPU time of n steps in one ``mj_step(nstep=n)`` call (MuJoCo's own
    loop, as the run's rollout: no Python a step) from the data's state, restored each
    time."""
    start_state = np.empty(mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_INTEGRATION))
    mujoco.mj_getState(model, data, start_state, mujoco.mjtState.mjSTATE_INTEGRATION)
    best = _Best()
    for _ in range(repeats):
        mujoco.mj_setState(model, data, start_state, mujoco.mjtState.mjSTATE_INTEGRATION)
        with best:
            mujoco.mj_step(model, data, nstep=n)
    return best


def _plugin_and_bare_steps(sim, settled, n: int, repeats: int) -> tuple[_Best, _Best]:
    """n ``mj_step`` calls of the simulation's model (plugins included) and of the same
    vehicle without any plugin, from the settled ``(qpos, qvel, plugin_state)``."""
    model, data = sim.model, mujoco.MjData(sim.model)
    data.qpos[:], data.qvel[:], data.plugin_state[:] = settled
    plugin = _time_steps(model, data, n, repeats)
    bare_model = build_model(sim.params, engine_plugins=False)
    bare_model.opt.timestep = sim.dt
    bare_data = mujoco.MjData(bare_model)
    bare_data.qpos[:], bare_data.qvel[:] = settled[:2]
    return plugin, _time_steps(bare_model, bare_data, n, repeats)


def bench(scenario, seconds: float = 10.0, repeats: int = 3) -> dict:
    """Time ``seconds`` of simulated time, best of ``repeats``.

    Returns
    -------
    dict
        ``steps_per_s`` and ``real_time_factor`` of the co-simulation's run;
        ``plugin_step_real_time_factor`` of ``mj_step`` of its model (plugins included)
        and ``bare_real_time_factor`` of ``mj_step`` of the vehicle without plugins, from
        the same settled state; ``overhead_ratio`` = run step time / bare step time and
        ``plugin_ratio`` = run step time / plugin step time, all by wall time; ``cpu``: the
        same figures by this process's CPU time (steadier on a shared machine).
    """
    if not seconds > 0:
        raise ValueError(f"seconds: must be > 0, got {seconds}")
    sim = CoSimulation(scenario)
    dt = sim.dt
    n = int(round(seconds / dt))
    settled = (sim.data.qpos.copy(), sim.data.qvel.copy(), sim.data.plugin_state.copy())
    run = _Best()
    for i in range(repeats):
        fresh = sim if i == 0 else CoSimulation(scenario)
        with run:
            fresh.run(duration=n * dt)
    plugin, bare = _plugin_and_bare_steps(sim, settled, n, repeats)

    def figures(best: float, plugin: float, bare: float) -> dict:
        return {"steps_per_s": n / best, "real_time_factor": n * dt / best,
                "plugin_step_real_time_factor": n * dt / plugin, "bare_steps_per_s": n / bare,
                "bare_real_time_factor": n * dt / bare, "overhead_ratio": best / bare,
                "plugin_ratio": best / plugin}

    return {"scenario": scenario.name, "physics_step_s": dt, "simulated_s": n * dt,
            **figures(run.wall, plugin.wall, bare.wall),
            "cpu": figures(run.cpu, plugin.cpu, bare.cpu)}


_FLAGSHIP = """
import time
t0, c0 = time.perf_counter(), time.process_time()
import json, sys, warnings
from pathlib import Path
warnings.simplefilter("ignore")
from monorail_sim import scenario
from monorail_sim.full import cosim
from monorail_sim.run import run_scenario
first = []
place = cosim.CoSimulation._place
def timed_place(self):
    first.append((time.perf_counter(), time.process_time()))
    place(self)
cosim.CoSimulation._place = timed_place
sc = scenario.load(sys.argv[1])
if sc.outputs.rerun:  # as the command does (cli.run)
    from monorail_sim.run import convert_without_pandas
    convert_without_pandas()
_, summary = run_scenario(sc, Path(sys.argv[2]))
end, cpu = time.perf_counter(), time.process_time()
simulated = float(sc.settle) + summary["simulated_time_s"]
print(json.dumps({"setup_s": first[0][0] - t0, "run_s": end - first[0][0],
                  "setup_cpu_s": first[0][1] - c0, "run_cpu_s": cpu - first[0][1],
                  "simulated_s": simulated, "status": summary["status"]}))
"""


def bench_flagship(scenario_path, repeats: int = 3, scenario=None) -> dict:
    """The flagship command's two parts, in a fresh interpreter each time (best of repeats).

    ``setup_s``: from the interpreter's start to the first physics step (imports,
    validation, guideway and model); ``run_s``: from there (settling included) to
    ``summary.json`` written, recordings included; ``run_real_time_factor`` = simulated
    time (settling included) / ``run_s``; ``setup_cpu_s``, ``run_cpu_s`` and
    ``run_cpu_real_time_factor`` the same by the process's CPU time (all its threads).
    Beside them, measured in this process from the settled start of the same scenario
    (``scenario``, loaded from the path when not given): ``plugin_step_real_time_factor``
    and ``bare_real_time_factor`` of 10 s of ``mj_step`` (as :func:`bench`), and
    ``run_vs_bare`` = ``run_s`` / the bare steps' time for the same simulated time.
    """
    best: dict | None = None
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            text = subprocess.run([sys.executable, "-c", _FLAGSHIP, str(scenario_path), out],
                                  check=True, capture_output=True, text=True).stdout
            wall = time.perf_counter() - start
        got = json.loads(text.strip().splitlines()[-1])
        got["command_s"] = wall
        if best is None or got["setup_s"] + got["run_s"] < best["setup_s"] + best["run_s"]:
            best = got
    best["run_real_time_factor"] = best["simulated_s"] / best["run_s"]
    best["run_cpu_real_time_factor"] = best["simulated_s"] / best["run_cpu_s"]
    best["scenario"] = str(scenario_path)
    if scenario is None:
        from monorail_sim import scenario as scenario_api

        scenario = scenario_api.load(scenario_path)
    sim = CoSimulation(scenario)
    n = int(round(10.0 / sim.dt))
    settled = (sim.data.qpos.copy(), sim.data.qvel.copy(), sim.data.plugin_state.copy())
    plugin, bare = _plugin_and_bare_steps(sim, settled, n, repeats)
    best["plugin_step_real_time_factor"] = n * sim.dt / plugin.wall
    best["bare_real_time_factor"] = n * sim.dt / bare.wall
    best["run_vs_bare"] = best["run_s"] / (best["simulated_s"] / best["bare_real_time_factor"])
    return best


def bench_sweep(sweep_file, workers: int | None = None, out=None) -> dict:
    """Time a whole sweep on ``workers`` local worker processes and on one.

    Every run is made twice from scratch (each timing in its own empty folder, so nothing
    is skipped), recordings included as the sweep file asks: the wall time is what a user
    waits for ``monorail-sim sweep``, Dask start-up included.

    Parameters
    ----------
    sweep_file : path-like
        The sweep (``scenarios/sweeps/thesis_table_6_1.yaml`` for the README's figure).
    workers : int, optional
        Worker processes of the parallel timing; default the core count.
    out : path-like, optional
        Parent folder of the two sweeps' outputs; default a temporary folder, removed.

    Returns
    -------
    dict
        ``runs``; ``workers``; ``wall_time_s`` (parallel) and ``serial_wall_time_s`` (one
        worker); ``speedup`` = serial / parallel; ``parallel_efficiency`` = speedup /
        workers; ``run_wall_time_s`` the median wall time of one run; ``failed`` runs.
    """
    import os
    import shutil
    import tempfile

    import numpy as np

    from monorail_sim.sweep import load_sweep, run_sweep

    sweep = load_sweep(sweep_file)
    workers = min(os.cpu_count() or 1, len(sweep.runs)) if workers is None else int(workers)
    parent = Path(tempfile.mkdtemp(prefix="monorail-bench-")) if out is None else Path(out)
    try:
        timings = {}
        for label, n in (("parallel", workers), ("serial", 1)):
            folder = parent / f"{label}_{n}"
            if folder.exists():
                shutil.rmtree(folder)
            table = run_sweep(sweep, folder, workers=n)
            timings[label] = table
        par, ser = timings["parallel"], timings["serial"]
        t_par, t_ser = par.attrs["wall_time_s"], ser.attrs["wall_time_s"]
        return {
            "sweep": sweep.name, "runs": len(sweep.runs), "workers": workers,
            "wall_time_s": t_par, "serial_wall_time_s": t_ser,
            "speedup": t_ser / t_par, "parallel_efficiency": t_ser / t_par / workers,
            "run_wall_time_s": float(np.median(ser["wall_time_s"].astype(float))),
            "failed": int(par.attrs["failed"] + ser.attrs["failed"]),
        }
    finally:
        if out is None:
            shutil.rmtree(parent, ignore_errors=True)
