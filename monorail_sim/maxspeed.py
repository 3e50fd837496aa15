"""Maximum curving speed (thesis Sec. 2.5, Table 2.5): quasi-static and dynamic.

Quasi-static: eq. 2.59, the speed at which the unbalanced acceleration of eq. 2.58 reaches
the critical a_nc of :mod:`monorail_sim.quasistatic` (form "b": the full model's own
constants). Dynamic: the highest speed, bisected to ``tolerance`` (0.05 m/s), at which no
stabilizing tire loses its load while the bogies run on the circle in the full model, on
a smooth route of a straight, a clothoid and the circle. The clothoid is long enough for
the design rule of eq. 2.15 at the quasi-static speed (at least 30 m), so that the check is
about the circle, not the entry.

Every evaluated speed is kept: ``lowest_loss`` is the lowest speed at which a run lost
contact, so a consistent bisection has ``dynamic >= lowest_loss - tolerance``.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass, field

import numpy as np

from monorail_sim import quasistatic as qs
from monorail_sim.track.rules import KMH_PER_MS

# straight before the clothoid [m]: room for the settled vehicle to enter
LEAD = 20.0
# circle length [m]: several body lengths of steady curving after the entry
CIRCLE = 120.0
# the check stops this far before the circle's end [m]: beyond the route the loop's
# run-out straight (no cant, no curvature) would load the bogie with a jump no route has
END_MARGIN = 10.0


@dataclass
class MaxSpeedRow:
    """One (radius, cant) pair of the maximum-speed table.

    Attributes
    ----------
    radius, cant, preload : float
        Curve radius [m], superelevation ratio [-], side-tire preload [N].
    quasi_static : float
        Eq. 2.59 speed [m/s].
    dynamic : float or None
        Highest speed without stabilizing-tire contact loss in the full model [m/s].
    lowest_loss : float or None
        Lowest evaluated speed at which contact was lost [m/s].
    evaluated : dict
        Speed [m/s] -> whether contact was lost.
    """

    radius: float
    cant: float
    preload: float
    quasi_static: float
    dynamic: float | None = None
    lowest_loss: float | None = None
    evaluated: dict = field(default_factory=dict)


def route_yaml(radius: float, cant: float, speed: float, preload: float,
               transition: float) -> str:
    """The scenario text of one dynamic check."""
    return (f"name: max_speed_R{radius:g}_c{cant:g}_v{speed:.3f}\n"
            f"speed: {speed!r}\npreload: {preload!r}\ncontroller: passive\n"
            f"track:\n  segments:\n    - {{type: straight, length: {LEAD}}}\n"
            f"    - {{type: transition, length: {transition!r}}}\n"
            f"    - {{type: circular, length: {CIRCLE}, radius: {radius!r}, cant: {cant!r}, "
            f"hand: right}}\n  strict: false\nsettle: 1.0\n")


def loses_contact(radius: float, cant: float, speed: float, preload: float,
                  transition: float) -> bool:
    """True if a stabilizing tire loses its load while its bogie is on the circle.

    The run stops at the first such sample (:class:`_ContactWatch`): what comes after it
    cannot change the answer.
    """
    from monorail_sim.full.cosim import CoSimulation, DivergenceError
    from monorail_sim.scenario import loads

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = loads(route_yaml(radius, cant, speed, preload, transition), "max-speed.yaml")
    start = LEAD + transition
    sim = CoSimulation(sc)
    watch = _ContactWatch(sim, start, start + CIRCLE - END_MARGIN)
    try:
        sim.run(sinks=[watch])
    except DivergenceError:
        return True  # derailed: certainly lost contact
    return watch.lost


class _ContactWatch:
    """A recorder of :meth:`CoSimulation.run` that looks for a stabilizing tire without
    load while its bogie is on the circle (stations ``start`` to ``end`` [m]), and stops
    the run when it finds one."""

    def __init__(self, sim, start: float, end: float) -> None:
        column = {name: i for i, name in enumerate(sim.channels()[0])}
        self.sim, self.start, self.end = sim, start, end
        self.checks = [(column[f"{bogie}/station"],
                        [column[f"tire/{bogie}/stab_{side}/normal_force"] for side in "LR"])
                       for bogie in ("bogie_front", "bogie_rear")]
        self.lost = False

    def write_samples(self, time, rows) -> None:
        for station, forces in self.checks:
            st = rows[:, station]
            fn = rows[(st >= self.start) & (st <= self.end)][:, forces]
            if fn.size and np.min(fn) <= 0.0:
                self.lost = True
                self.sim.stop_requested = True

    def write_poses(self, time, pos, quat) -> None:
        pass


def transition_length(radius: float, speed: float) -> float:
    """Clothoid length for the check: eq. 2.15 at ``speed`` [m/s], at least 30 m."""
    v_kmh = speed * KMH_PER_MS
    return max(30.0, v_kmh**3 / (14.0 * radius))


def dynamic_max_speed(radius: float, cant: float, preload: float, v_quasi: float,
                      tolerance: float = 0.05, evaluate=loses_contact) -> MaxSpeedRow:
    """Bisect the full model's highest speed without stabilizing-tire contact loss.

    The bracket starts at [0.5, 1.5] x the quasi-static speed and widens until its ends
    differ; the clothoid is sized once, for the quasi-static speed.
    """
    row = MaxSpeedRow(radius, cant, preload, v_quasi)
    transition = transition_length(radius, v_quasi)

    def lost(v: float) -> bool:
        key = round(v, 6)
        if key not in row.evaluated:
            row.evaluated[key] = bool(evaluate(radius, cant, v, preload, transition))
        return row.evaluated[key]

    lo, hi = 0.5 * v_quasi, 1.5 * v_quasi
    while lost(lo) and lo > 0.5:
        lo *= 0.5
    while not lost(hi) and hi < 100.0:
        hi *= 1.5
    if lost(lo) or not lost(hi):
        raise RuntimeError(f"no contact-loss bracket for R {radius} m, cant {cant}")
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        if lost(mid):
            hi = mid
        else:
            lo = mid
    row.dynamic = lo
    losses = [v for v, l in row.evaluated.items() if l]
    row.lowest_loss = min(losses) if losses else None
    return row


def _pair(args):
    radius, cant, preload, v_quasi, tolerance, evaluate = args
    return dynamic_max_speed(radius, cant, preload, v_quasi, tolerance, evaluate)


def max_speed_table(radii, cants, preload: float, params=None, dynamic: bool = True,
                    workers: int | None = None, scheduler: str | None = None,
                    tolerance: float = 0.05, progress=None,
                    evaluate=loses_contact) -> list[MaxSpeedRow]:
    """The table of Table 2.5 for every (radius, cant) pair.

    Parameters
    ----------
    radii, cants : sequence of float
        Radii [m] and superelevation ratios [-].
    preload : float
        Side-tire preload [N] (Table 2.5: 13 kN).
    params : VehicleParams, optional
        Vehicle parameters (default: the shipped file).
    dynamic : bool
        Also bisect the full model's speed (one full run per evaluation).
    workers : int, optional
        Worker processes of a local Dask cluster (default: the core count).
    scheduler : str, optional
        Address of an existing Dask scheduler instead of a local cluster.
    tolerance : float
        Bisection tolerance [m/s].
    progress : callable, optional
        ``progress(row)`` as each (radius, cant) pair's bisection finishes, in any order.
    evaluate : callable
        The contact check of one speed, ``evaluate(radius, cant, speed, preload,
        transition) -> bool`` (lost); default one full-model run (:func:`loses_contact`).
    """
    from monorail_sim.vehicle.params import load_params

    params = load_params() if params is None else params
    rows = [MaxSpeedRow(r, c, preload,
                        qs.max_curving_speed_quasistatic(r, c, preload, params, form="b"))
            for r in radii for c in cants]
    if not dynamic:
        return rows
    jobs = [(row.radius, row.cant, preload, row.quasi_static, tolerance, evaluate)
            for row in rows]
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler) as client:
            return _gather(client, jobs, progress)
    n = min(workers or __import__("os").cpu_count() or 1, len(jobs))
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        return _gather(client, jobs, progress)


def _gather(client, jobs: list, progress) -> list[MaxSpeedRow]:
    """The rows of ``jobs`` in their order, reporting each as it finishes."""
    from dask.distributed import as_completed

    futures = client.map(_pair, jobs, pure=False)
    for future in as_completed(futures):
        if progress is not None:
            progress(future.result())
    return client.gather(futures)


def format_table(rows: list[MaxSpeedRow]) -> str:
    """Table 2.5's layout: radius rows, cant columns, (eq. 2.59 | full model) per cant."""
    radii = sorted({r.radius for r in rows})
    cants = sorted({r.cant for r in rows})
    by = {(r.radius, r.cant): r for r in rows}
    head = "| Curve radius | " + " | ".join(f"{100 * c:g} %: (2.59) | full model" for c in cants) + " |"
    sep = "|---|" + "---|---|" * len(cants)
    lines = [f"Maximum curving speed (m/s) with {rows[0].preload / 1000:g} kN preload", "",
             head, sep]
    for r in radii:
        cells = []
        for c in cants:
            row = by[(r, c)]
            dyn = "-" if row.dynamic is None else f"{row.dynamic:.2f}"
            cells += [f"{row.quasi_static:.2f}", dyn]
        lines.append(f"| R-{r:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def to_json(rows: list[MaxSpeedRow]) -> list[dict]:
    """Rows as data: radius, cant, quasi-static and dynamic speed, every evaluation."""
    out = []
    for row in rows:
        d = asdict(row)
        d["evaluated"] = [{"speed": v, "contact_lost": l} for v, l in row.evaluated.items()]
        out.append(d)
    return out
