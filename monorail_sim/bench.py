"""Benchmark: the full co-simulation beside the bare ``mj_step`` of the same model.

Both are timed in one process on the same compiled model, after settling (and so after
the numba kernels are compiled), so that ``overhead_ratio`` is what the co-simulation adds
to MuJoCo's own step.
"""

from __future__ import annotations

import time

import mujoco

from monorail_sim.cosim import CoSimulation


def bench(scenario, seconds: float = 10.0, repeats: int = 3) -> dict:
    """Time ``seconds`` of simulated time, best of ``repeats``.

    Returns
    -------
    dict
        ``steps_per_s`` and ``real_time_factor`` of the co-simulation,
        ``bare_steps_per_s`` and ``bare_real_time_factor`` of ``mj_step`` alone, and
        ``overhead_ratio`` = co-simulation step time / bare step time.
    """
    if not seconds > 0:
        raise ValueError(f"seconds: must be > 0, got {seconds}")
    sim = CoSimulation(scenario)
    dt = sim.dt
    n = int(round(seconds / dt))
    best = float("inf")
    for _ in range(repeats):
        fresh = CoSimulation(scenario) if _ else sim
        start = time.perf_counter()
        for _i in range(n):
            fresh.step()
        best = min(best, time.perf_counter() - start)
    model, data = sim.model, mujoco.MjData(sim.model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    bare = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _i in range(n):
            mujoco.mj_step(model, data)
        bare = min(bare, time.perf_counter() - start)
    return {
        "scenario": scenario.name,
        "physics_step_s": dt,
        "simulated_s": n * dt,
        "steps_per_s": n / best,
        "real_time_factor": n * dt / best,
        "bare_steps_per_s": n / bare,
        "bare_real_time_factor": n * dt / bare,
        "overhead_ratio": best / bare,
    }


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
    from pathlib import Path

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
