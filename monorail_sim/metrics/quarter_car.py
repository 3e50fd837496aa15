"""Metrics of the quarter car (thesis chapter 5).

The figures of Table 5.2-5.4 and Fig. 5.11. The quarter car's channels are displacements
from static equilibrium, so ``sprung/acceleration`` is already the dynamic vertical
acceleration and ``tire/dynamic_force`` the tire force less the static load. Its one damper
is named ``quarter_car`` (``monorail_sim.quarter_car.loop``); per-damper and per-tire metrics
use that key.

- ``dlc`` (Table 5.2, [Mucka 2017]): std(``tire/dynamic_force``) / ((m_s + m_u) g), the
  static tire load from the quarter-car parameters (Table 5.1);
- ``nsd_ptp``: ptp(``suspension/travel``) / m1, m1 = 17.5 mm the BLF barrier of Table 5.5
  (the working space the controller keeps the travel within);
- ``damper_energy_j`` (eq. 5.1): the trapezoidal integral of ``damper/quarter_car/power``
  (v i of the coil), when the run has the damper.
"""

from __future__ import annotations

from monorail_sim.metrics import iso2631, stats
from monorail_sim.metrics.vehicle import limit_for
from monorail_sim.vehicle.mjcf import GRAVITY

DAMPER = "quarter_car"
# thesis Table 5.5: BLF barrier m1 = 17.5, read in mm (the barrier on the suspension travel
# of the rig, eq. 4.19; the thesis's example damper works within +-25 mm, Fig. 4.12)
TRAVEL_LIMIT = 0.0175


def static_tire_load(params=None) -> float:
    """Static tire load (m_s + m_u) g [N] of the quarter car.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant parameters; the shipped ``params/quarter_car.yaml`` (Table 5.1) by default.
    """
    if params is None:
        from monorail_sim.quarter_car.params import load_quarter_car

        params = load_quarter_car()
    return (params.sprung_mass + params.unsprung_mass) * GRAVITY


def is_quarter_car(result) -> bool:
    """Whether a run comes from the quarter car."""
    return "sprung/acceleration" in result or result.meta.get("model") == "quarter_car"


def quarter_car_metrics(result, mask, *, params=None, travel_limit=None) -> dict:
    """Every metric a quarter-car run allows (see the package table).

    Parameters
    ----------
    result : RunResult
        A quarter-car run (``QuarterCarSimulation`` or ``run_quarter_car``).
    mask : numpy.ndarray
        (N,) bool, the samples to use.
    params : QuarterCarParams, optional
        Plant parameters for the static tire load; Table 5.1 by default.
    travel_limit : float or mapping, optional
        Suspension travel limit [m] (or ``{"quarter_car": limit}``); ``TRAVEL_LIMIT``
        (m1 of Table 5.5) by default.

    Returns
    -------
    dict
        Metric name -> float, or dict ``{"quarter_car": float}`` for the per-damper and
        per-tire ones.
    """
    f = stats.as_float
    out: dict = {}
    if "sprung/acceleration" in result:
        acc = result["sprung/acceleration"]
        out["body_vertical_accel_rms"] = f(stats.rms(acc, mask))
        out["body_vertical_accel_ptp"] = f(stats.ptp(acc, mask))
        weighted = iso2631.weight(acc, stats.uniform_rate(result.time), "Wk")
        out["comfort_vertical_wk"] = f(stats.rms(weighted, mask))
    if "unsprung/acceleration" in result:
        acc = result["unsprung/acceleration"]
        out["unsprung_vertical_accel_rms"] = f(stats.rms(acc, mask))
        out["unsprung_vertical_accel_ptp"] = f(stats.ptp(acc, mask))
    if "suspension/travel" in result:
        limit = limit_for(travel_limit, DAMPER, TRAVEL_LIMIT)
        travel = stats.ptp(result["suspension/travel"], mask)
        out["suspension_travel_ptp"] = {DAMPER: f(travel)}
        out["nsd_ptp"] = {DAMPER: f(travel / limit)}
    if "tire/dynamic_force" in result:
        dlc = stats.std(result["tire/dynamic_force"], mask) / static_tire_load(params)
        out["dlc"] = {DAMPER: f(dlc)}
    power = f"damper/{DAMPER}/power"
    if power in result:
        out["damper_energy_j"] = {DAMPER: f(stats.integrate(result.time, result[power], mask))}
    return out
