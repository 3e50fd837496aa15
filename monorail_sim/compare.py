"""Full 38-DOF model beside the 15-DOF model on one scenario (``monorail-sim compare``).

Both models run the scenario from t = 0; the 15 motions (car body, front and rear bogie:
vertical, lateral, yaw, pitch, roll, each relative to the canted track frame at the body's
own station) are compared sample by sample, in the thesis's layout (Fig. 2.18-2.22: one
figure per motion, body, front bogie and rear bogie panels, full model solid, reduced
dotted).

What is compared
----------------
- The reference: every motion is a deviation from the vehicle's static equilibrium on a
  straight level track. The reduced model's DOFs are that by construction. The full
  model's lateral and angles are zero there as well; its ``vertical`` is the COG's height
  above the beam top, so the height of that equilibrium is subtracted: the reduced run's
  ``meta["nominal_height"]`` (the loaded heights, nominal minus the running tires' static
  sag, which is where the full model settles: it places the vehicle so and the tests
  check the settled state against it). Subtracting each run's value at t = 0 instead
  would hide the initial offsets when a route starts on a curve.
- The window: from t = 0 until the first tire reaches the route's end (the front guide
  tires lead the car body's COG by Lx1 + Lx4). The full model's run-out beyond the end
  is a straight joined without a transition, the reduced model holds the last curvature
  and cant: past that instant they no longer run on the same track. The figures show the
  whole run and shade what the numbers leave out.
- Per DOF: the Pearson correlation of the two signals; the normalised RMS error
  NRMSE = RMS(full - reduced) / RMS(full), both as deviations from the equilibrium.
  RMS(full) rather than the peak-to-peak: on a curving route most of a signal is its
  steady offset on each circle, and an offset wrong by a factor is an error by that
  factor in NRMSE, while peak-to-peak normalisation would also count the excursion of a
  transient and flatter a steady error (it is reported too, as ``nrmse_ptp``); the peak
  (largest magnitude, with its sign and time) and the RMS of each model's signal.
- The dampers: both models run the scenario's controller through the same control loop,
  MR damper model, sensors and noise (:func:`monorail_sim.reduced.run`, the reduced model
  in closed loop); ``compare.json`` names the controller and each run's damper energy.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from monorail_sim.reduced import BODIES, DOF_NAMES, MOTIONS

#: Figure file of each motion, thesis Fig. 2.18-2.22 in its order.
FIGURES = {"vertical": "compare_vertical.png", "lateral": "compare_lateral.png",
           "yaw": "compare_yaw.png", "pitch": "compare_pitch.png", "roll": "compare_roll.png"}
_PANEL = {"car_body": "car body", "bogie_front": "front bogie", "bogie_rear": "rear bogie"}
# plot scale of each motion: mm for displacements, mrad for angles
_SCALE = {"vertical": (1e3, "mm"), "lateral": (1e3, "mm"), "yaw": (1e3, "mrad"),
          "pitch": (1e3, "mrad"), "roll": (1e3, "mrad")}


def _load(scenario):
    from monorail_sim import scenario as scenario_mod

    return scenario if hasattr(scenario, "track") else scenario_mod.load(scenario)


def window_end(scenario, params, duration: float) -> float:
    """Last time both models run on the same track [s].

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    params : VehicleParams
        Vehicle parameters (the lead of the front guide tires, Lx1 + Lx4).
    duration : float
        Recorded time [s].

    Returns
    -------
    float
        min(duration, (route length - Lx1 - Lx4) / speed).
    """
    g = params.geometry
    lead = g.Lx1 + g.Lx4
    return float(min(duration, (float(scenario.route_length) - lead) / float(scenario.speed)))


def dof_metrics(full: np.ndarray, reduced: np.ndarray, time_s: np.ndarray) -> dict:
    """Agreement of two signals of one DOF.

    Parameters
    ----------
    full, reduced : numpy.ndarray
        (N,) deviations from the equilibrium of the full and the reduced model [m, rad].
    time_s : numpy.ndarray
        (N,) sample times [s].

    Returns
    -------
    dict
        ``correlation`` (None if a signal is constant), ``nrmse`` (RMS error / RMS of the
        full model's signal; None if that is zero), ``nrmse_ptp`` (/ its peak-to-peak),
        ``rms_error``, and per model ``peak`` (signed value of largest magnitude),
        ``peak_time`` [s] and ``rms``.
    """
    full, reduced = np.asarray(full, float), np.asarray(reduced, float)
    err = full - reduced
    rms_e = float(np.sqrt(np.mean(err**2)))
    rms_f = float(np.sqrt(np.mean(full**2)))
    ptp = float(np.ptp(full))
    sf, sr = float(np.std(full)), float(np.std(reduced))
    corr = float(np.corrcoef(full, reduced)[0, 1]) if sf > 0.0 and sr > 0.0 else None

    def side(x):
        k = int(np.argmax(np.abs(x)))
        return {"peak": float(x[k]), "peak_time": float(time_s[k]),
                "rms": float(np.sqrt(np.mean(x**2)))}

    return {"correlation": corr, "nrmse": rms_e / rms_f if rms_f > 0.0 else None,
            "nrmse_ptp": rms_e / ptp if ptp > 0.0 else None, "rms_error": rms_e,
            "full": side(full), "reduced": side(reduced)}


def _deviations(full, red) -> tuple[np.ndarray, dict, dict]:
    """Common samples and every DOF as a deviation from the straight-track equilibrium."""
    n = min(full.time.size, red.time.size)
    t = full.time[:n]
    if not np.allclose(t, red.time[:n], rtol=0.0, atol=1e-9):
        raise ValueError("the full and the reduced run are not sampled at the same times")
    heights = red.meta["nominal_height"]
    f, r = {}, {}
    for name in DOF_NAMES:
        body, motion = name.split("/")
        f[name] = full[name][:n] - (heights[body] if motion == "vertical" else 0.0)
        r[name] = red[name][:n]
    return t, f, r


def plot(out: Path, time_s: np.ndarray, full: dict, reduced: dict, t_end: float,
         title: str) -> list[str]:
    """Draw the five overlay figures (thesis Fig. 2.18-2.22 layout).

    Parameters
    ----------
    out : pathlib.Path
        Folder to write into.
    time_s : numpy.ndarray
        (N,) times [s].
    full, reduced : dict of str to numpy.ndarray
        DOF name -> deviation [m, rad].
    t_end : float
        End of the compared window [s]; later samples are shaded.
    title : str
        Scenario name for the figure titles.

    Returns
    -------
    list of str
        File names written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for motion in MOTIONS:
        scale, unit = _SCALE[motion]
        fig, axes = plt.subplots(3, 1, figsize=(8.0, 8.0), sharex=True)
        for ax, body in zip(axes, BODIES, strict=True):
            name = f"{body}/{motion}"
            ax.plot(time_s, scale * full[name], "-", color="C0", lw=1.2, label="full 38-DOF")
            ax.plot(time_s, scale * reduced[name], ":", color="C3", lw=1.8,
                    label="reduced 15-DOF")
            if t_end < time_s[-1]:
                ax.axvspan(t_end, time_s[-1], color="0.85", lw=0, label="not compared")
            # scale to the compared window: what lies beyond may leave the panel
            inside = time_s <= t_end
            lo = scale * min(full[name][inside].min(), reduced[name][inside].min())
            hi = scale * max(full[name][inside].max(), reduced[name][inside].max())
            pad = 0.08 * (hi - lo) if hi > lo else max(1e-9, 0.1 * abs(hi)) + 1e-6
            ax.set_ylim(lo - pad, hi + pad)
            ax.set_ylabel(f"{_PANEL[body]}\n{motion} [{unit}]")
            ax.grid(True, lw=0.3)
        axes[0].legend(loc="best", fontsize=8)
        axes[0].set_title(f"{title}: {motion}")
        axes[-1].set_xlabel("time [s]")
        fig.tight_layout()
        path = out / FIGURES[motion]
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path.name)
    return written


def compare(scenario, out: Path | None = None, duration: float | None = None) -> dict:
    """Run the full and the reduced model on a scenario and compare them.

    Parameters
    ----------
    scenario : Scenario or str or pathlib.Path
        A loaded scenario or its YAML file.
    out : pathlib.Path, optional
        Folder for ``compare.json`` and the five PNG overlays (created); nothing is
        written without it.
    duration : float, optional
        Recorded time [s]; the scenario's by default.

    Returns
    -------
    dict
        What ``compare.json`` holds: ``scenario``, ``window`` [s], the runs' ``full`` and
        ``reduced`` (status, wall time), ``reference`` (the vertical reference heights
        [m]), ``dofs`` (per DOF name: unit and :func:`dof_metrics`), ``figures``.

    Raises
    ------
    DivergenceError
        If the full model diverges (its ``result`` holds what it computed).
    """
    from monorail_sim import reduced
    from monorail_sim import registry
    from monorail_sim.full.cosim import CoSimulation
    from monorail_sim.model import DivergenceError
    from monorail_sim.world import World

    sc = _load(scenario)
    world = World.build(sc)  # one guideway and parameter set for both models
    t0 = time.perf_counter()
    sim = CoSimulation(sc, world=world)
    full = sim.run(duration=duration)
    wall_full = time.perf_counter() - t0
    t0 = time.perf_counter()
    try:
        red = reduced.ReducedVehicle(sc, world, registry.controller(sc.controller)).run(duration)
    except DivergenceError as exc:  # compared as far as it got
        red = exc.result
    wall_red = time.perf_counter() - t0
    t, f, r = _deviations(full, red)
    t_end = window_end(sc, sim.params, float(t[-1]))
    keep = t <= t_end + 0.5 * sim.dt
    dofs = {}
    for name in DOF_NAMES:
        entry = {"unit": red.units[name]}
        entry.update(dof_metrics(f[name][keep], r[name][keep], t[keep]))
        dofs[name] = entry
    result = {
        "scenario": sc.name,
        "speed": float(sc.speed),
        "physics_step": sim.dt,
        "window": [0.0, t_end],
        "window_note": "until the front guide tires reach the route's end (Lx1 + Lx4 ahead "
                       "of the car body's COG)",
        "full": {"status": full.status, "wall_time_s": wall_full,
                 "controller": sc.controller.name, "dampers": full.meta.get("dampers"),
                 "damper_energy_j": _damper_energy(full)},
        "reduced": {"status": red.status, "wall_time_s": wall_red,
                    "controller": sc.controller.name, "dampers": red.meta.get("dampers"),
                    "damper_energy_j": _damper_energy(red)},
        "reference": {"vertical": "deviation from the straight-track equilibrium height",
                      "height": dict(red.meta["nominal_height"])},
        "normalisation": "nrmse = RMS(full - reduced) / RMS(full); nrmse_ptp = "
                         "RMS(full - reduced) / peak-to-peak(full)",
        "dofs": dofs,
        "figures": [],
    }
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        result["figures"] = plot(out, t, f, r, t_end, sc.name)
        (out / "compare.json").write_text(json.dumps(_jsonable(result), indent=2) + "\n")
    return result


def _jsonable(value):
    """Floats that JSON can hold (NaN, inf -> None)."""
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def format_compare(result: dict) -> str:
    """The per-DOF figures of :func:`compare` as a text table.

    Parameters
    ----------
    result : dict
        What :func:`compare` returns.
    """
    lines = [f"{result['scenario']}: full vs reduced, t = {result['window'][0]:g} .. "
             f"{result['window'][1]:.3f} s",
             f"{'DOF':<22}{'corr':>7}{'NRMSE':>8}{'peak full':>12}{'peak red':>12}  unit"]
    for name, d in result["dofs"].items():
        corr = "-" if d["correlation"] is None else f"{d['correlation']:.3f}"
        nrmse = "-" if d["nrmse"] is None else f"{d['nrmse']:.3f}"
        lines.append(f"{name:<22}{corr:>7}{nrmse:>8}{d['full']['peak']:>12.4g}"
                     f"{d['reduced']['peak']:>12.4g}  {d['unit']}")
    return "\n".join(lines)


def bench_reduced(scenario, repeats: int = 3) -> dict:
    """Time the reduced model's run of a scenario, best of ``repeats``.

    One untimed run first compiles the recursion. Each timed run is the whole of
    :func:`monorail_sim.reduced.run`: the model's assembly, the disturbances, the
    discretisation and the run.

    Parameters
    ----------
    scenario : Scenario or str or pathlib.Path
        A loaded scenario or its YAML file.
    repeats : int
        Timed runs, >= 1.

    Returns
    -------
    dict
        ``scenario``, ``model``, ``physics_step_s``, ``simulated_s``, ``steps``,
        ``wall_s`` (best), ``wall_s_all``, ``build_s`` and ``run_s`` (best split: model,
        disturbances and discretisation / the recursion), ``steps_per_s``,
        ``real_time_factor`` (simulated / best wall time), ``repeats``. JSON-able.

    Raises
    ------
    ValueError
        If ``repeats`` < 1.
    """
    from monorail_sim import reduced
    from monorail_sim.track.guideway import Guideway
    from monorail_sim.vehicle.params import load_params

    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValueError(f"repeats: must be an integer >= 1, got {repeats!r}")
    sc = _load(scenario)
    params = load_params(sc.vehicle)
    walls, builds, runs = [], [], []
    for _ in range(repeats + 1):  # the first is the warm-up (first calls, caches)
        start = time.perf_counter()
        model = reduced.ReducedModel.from_params(params, speed=sc.speed,
                                                 side_preload=float(sc.preload))
        sim = reduced.ReducedSimulation(model, Guideway.from_scenario(sc), sc.physics_step,
                                        sc.end_time)
        built = time.perf_counter()
        result = sim.run()
        done = time.perf_counter()
        walls.append(done - start)
        builds.append(built - start)
        runs.append(done - built)
    walls, builds, runs = walls[1:], builds[1:], runs[1:]
    best = int(np.argmin(walls))
    simulated = float(result.time[-1])
    steps = int(result.time.size - 1)
    return {
        "scenario": sc.name, "model": "reduced", "physics_step_s": float(sc.physics_step),
        "simulated_s": simulated, "steps": steps, "wall_s": walls[best],
        "wall_s_all": walls, "build_s": builds[best], "run_s": runs[best],
        "steps_per_s": steps / walls[best], "real_time_factor": simulated / walls[best],
        "repeats": repeats,
    }


def _damper_energy(result) -> dict[str, float]:
    """Electrical energy of each damper over the whole run [J] (eq. 5.1)."""
    from monorail_sim.metrics import stats

    return {n.split("/")[1]: float(stats.integrate(result.time, result[n]))
            for n in result.names if n.startswith("damper/") and n.endswith("/power")}
