"""The full model's maximum curving speed as a continuous function of the parameters.

``monorail-sim max-speed`` (:mod:`monorail_sim.maxspeed`) bisects a yes/no check, "did a
stabilizing tire lose its load on the circle", to 0.05 m/s: right for a table, but a step
function of the vehicle's parameters, which a sensitivity estimator or a least-squares fit
cannot differentiate. The same check read as a number is continuous: the **margin** [N],
the smallest radial force the stabilizing tires' springs and dampers give while a bogie
runs on the circle, ``K4 delta + C4 d(delta)/dt`` before the clip at zero that makes a tire
unilateral (thesis eq. 2.2; the rate differenced from the recorded deflection). It goes
through zero where the first stabilizing tire loses its load; its sign is taken from the
check itself (the recorded normal forces: > 0 exactly when none reaches zero, at least 1 N
either way), so its root, found by a bracketed secant (:func:`scipy.optimize.brentq`) to
``tolerance``, is the speed at which the first stabilizing tire loses its load, and it is
continuous in the parameters.

The route, window and speed bracket are those of :mod:`monorail_sim.maxspeed` (straight
``LEAD``, a clothoid sized by eq. 2.15 at the quasi-static speed, the circle of ``CIRCLE``
less ``END_MARGIN``; passive dampers; smooth guideway), so the root lies within the
bisection's tolerance of its answer. A warm start (``guess``, e.g. the speed of the
previous calibration step) brackets the root in two or three runs.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from monorail_sim import maxspeed

# First step from the start speed toward the root [share of the speed], without and with a
# guess (a warm start lies near the root); later steps follow the secant through the last
# two speeds, kept between the shares of STEP_RANGE.
FIRST_STEP = 0.03
GUESS_STEP = 0.005
STEP_RANGE = (0.005, 0.2)
# Most runs spent on bracketing the root before giving up.
MAX_BRACKET_RUNS = 12


@dataclass
class CurvingSpeed:
    """The maximum curving speed of one curve and every run it took.

    Attributes
    ----------
    speed : float
        Root of the margin [m/s].
    quasi_static : float
        Eq. 2.59 (form b) with the same parameters [m/s].
    evaluated : list of (float, float)
        (speed [m/s], margin [N]) of every run, in run order.
    """

    speed: float
    quasi_static: float
    evaluated: list = field(default_factory=list)

    def to_json(self) -> dict:
        """As data: speed, quasi_static, evaluated."""
        return {"speed": self.speed, "quasi_static": self.quasi_static,
                "evaluated": [{"speed": v, "margin_n": m} for v, m in self.evaluated]}


class Stopped(RuntimeError):
    """The study was told to stop between two runs."""


def route(case, speed: float, transition: float, vehicle: Path,
          damper_params: Path | None = None, changes: dict | None = None):
    """The scenario of one margin run: :func:`monorail_sim.maxspeed.route_yaml` with the
    given parameter files and scenario field changes."""
    from monorail_sim.scenario import loads, override

    text = maxspeed.route_yaml(case.radius, case.cant, speed, case.preload, transition)
    text += f"vehicle: {json.dumps(str(vehicle))}\n"
    if damper_params is not None:
        text += f"dampers: {{params: {json.dumps(str(damper_params))}}}\n"
    text += "outputs: {mcap: false, rerun: false}\n"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the check's clothoid breaks the rules above v_q
        scenario = loads(text, "max-speed.yaml")
        return override(scenario, changes) if changes else scenario


def margin(case, speed: float, transition: float, vehicle: Path,
           damper_params: Path | None = None, changes: dict | None = None) -> float:
    """The margin of one run [N] (see above): > 0 exactly when no stabilizing tire loses
    its load while a bogie is on the circle (:func:`monorail_sim.maxspeed.loses_contact`).

    A run that leaves the beam (diverges) lost contact; one that does so before the
    circle's window is -preload.
    """
    from monorail_sim.full.cosim import CoSimulation, DivergenceError
    from monorail_sim.tireset import group_params
    from monorail_sim.vehicle.params import load_params

    scenario = route(case, speed, transition, vehicle, damper_params, changes)
    try:
        result = CoSimulation(scenario).run()
    except DivergenceError as exc:
        result = exc.result
    stab = group_params(load_params(scenario.vehicle), "stabilizing")
    start = maxspeed.LEAD + transition
    end = start + maxspeed.CIRCLE - maxspeed.END_MARGIN
    spring, lost, seen = math.inf, result.status == "diverged", False
    for bogie in ("bogie_front", "bogie_rear"):
        station = result[f"{bogie}/station"]
        on_circle = (station >= start) & (station <= end)
        if not on_circle.any():
            continue
        seen = True
        for side in ("L", "R"):
            tire = f"tire/{bogie}/stab_{side}"
            lost |= bool(np.min(result[f"{tire}/normal_force"][on_circle]) <= 0.0)
            delta = result[f"{tire}/deflection"]
            force = (stab.radial_stiffness * delta
                     + stab.radial_damping * np.gradient(delta, result.time))
            spring = min(spring, float(np.min(force[on_circle])))
    if not seen:
        return -case.preload
    return min(spring, -1.0) if lost else max(spring, 1.0)


def quasi_static(case, vehicle: Path) -> float:
    """Eq. 2.59 (form b) for the curve with the parameters of ``vehicle`` [m/s]."""
    from monorail_sim import quasistatic as qs
    from monorail_sim.vehicle.params import load_params

    return qs.max_curving_speed_quasistatic(case.radius, case.cant, case.preload,
                                            load_params(vehicle), form="b")


def max_speed(case, vehicle: Path, damper_params: Path | None = None,
              changes: dict | None = None, guess: float | None = None,
              tolerance: float = 0.01, should_stop=None) -> CurvingSpeed:
    """The root of the margin: the highest speed at which every stabilizing tire keeps
    its load on the circle [m/s].

    Parameters
    ----------
    case : MaxSpeedCase
        Radius [m], cant [-] and preload [N] of the curve.
    vehicle, damper_params : pathlib.Path
        The parameter files (damper: the shipped one if None).
    changes : dict, optional
        Scenario field changes (path -> value) applied to every run.
    guess : float, optional
        Start speed [m/s]; default 0.95 x the quasi-static speed.
    tolerance : float
        Width of the final bracket [m/s].
    should_stop : callable, optional
        Asked before each run; a true value raises :class:`Stopped`.

    Raises
    ------
    RuntimeError
        If no sign change is found within ``MAX_BRACKET_RUNS`` runs.
    """
    from scipy.optimize import brentq

    v_q = quasi_static(case, vehicle)
    transition = maxspeed.transition_length(case.radius, v_q)
    out = CurvingSpeed(math.nan, v_q)
    cache: dict[float, float] = {}

    def f(v: float) -> float:
        key = round(v, 9)
        if key not in cache:
            if should_stop is not None and should_stop():
                raise Stopped(f"stopped during the maximum speed of {case.label}")
            cache[key] = margin(case, v, transition, vehicle, damper_params, changes)
            out.evaluated.append((v, cache[key]))
        return cache[key]

    warm = guess is not None and guess > 0
    a = guess if warm else 0.95 * v_q
    fa = f(a)
    first = GUESS_STEP if warm else FIRST_STEP
    b = a * (1 + first if fa > 0 else 1 - first)
    for _ in range(MAX_BRACKET_RUNS):
        fb = f(b)
        if (fa > 0) != (fb > 0):
            break
        slope = (fb - fa) / (b - a)
        step = -fb / slope if slope != 0 and math.isfinite(slope) else math.inf
        low, high = STEP_RANGE[0] * b, STEP_RANGE[1] * b
        direction = 1.0 if fb > 0 else -1.0
        if not (step * direction > 0):  # the secant points away: take the largest step
            step = direction * high
        step = direction * min(max(abs(step) * 1.2, low), high)  # overshoot a little
        a, fa, b = b, fb, max(0.5, b + step)
    else:
        raise RuntimeError(f"{case.label}: no speed where the margin changes sign near"
                           f" {a:.3f} m/s after {len(out.evaluated)} runs")
    low, high = sorted((a, b))
    out.speed = float(brentq(f, low, high, xtol=tolerance))
    return out
