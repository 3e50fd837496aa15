"""Evaluation metrics: comfort, curving and suspension (SI).

>>> from monorail_sim.metrics import compute_metrics, comfort_series, metrics_reference
>>> m = compute_metrics(result, guideway, region="circular")   # JSON-able dict
>>> series = comfort_series(result)                             # running 1 s comfort values

``compute_metrics`` works on all three models' RunResults; a metric whose channels a model
does not record (tires on the quarter car, accelerometers on the reduced model) is absent,
not zero. Values are plain floats (None where the input was not finite), or small dicts
wheel -> float and damper -> float.

Regions (:mod:`monorail_sim.metrics.regions`): ``region`` = ``straight`` | ``transition`` |
``circular`` | (s_start, s_end) [m] restricts every metric to the samples whose car-body
station (``car_body/station``) lies in it; stations outside [0, length] are in no named
region. RMS, peak-to-peak, peaks, minima and times use the region's samples alone;
filtered or differentiated signals (comfort weightings, roll acceleration) are computed
over the whole run first and then sampled in the region, so that filter start-up stays
outside; energies integrate the intervals with both ends in the region. A quarter-car run
has no station: evaluate a stage with ``compute_metrics(result.window(t0, t1))``.

Definitions: :mod:`~monorail_sim.metrics.vehicle` (body accelerations, the unbalanced
acceleration), :mod:`~monorail_sim.metrics.quarter_car` (DLC, NSD),
:mod:`~monorail_sim.metrics.iso2631` (W_k, W_d, W_b weightings),
:mod:`~monorail_sim.metrics.ride` (Sperling, EN 12299 N_MV),
:mod:`~monorail_sim.metrics.safety` (unloading, overturning, side-tire loads). The table below (from
``metrics_reference()``, F full, R reduced, Q quarter car):

"""

from __future__ import annotations

import numpy as np

from monorail_sim.metrics import iso2631, quarter_car, regions, ride, safety, stats, vehicle
from monorail_sim.metrics.reference import METRICS, Metric, metrics_reference
from monorail_sim.metrics.regions import region_mask

__all__ = [
    "METRICS",
    "Metric",
    "comfort_series",
    "compute_metrics",
    "iso2631",
    "metrics_reference",
    "region_mask",
    "regions",
    "ride",
    "safety",
    "stats",
]

__doc__ += metrics_reference()


def compute_metrics(result, guideway=None, region=None, *, vehicle_params=None,
                    travel_limit=None, quarter_car_params=None, stages=None) -> dict:
    """Every metric a run allows, as a JSON-able dict.

    Parameters
    ----------
    result : RunResult
        A full, reduced or quarter-car run.
    guideway : Guideway or Alignment, optional
        The route; needed for ``unbalanced_accel_peak`` and for a named region.
    region : str or (float, float), optional
        ``straight`` | ``transition`` | ``circular`` or a car-body station range
        (s_start, s_end) [m]; None for the whole run.
    vehicle_params : VehicleParams, optional
        Vehicle parameters for the accelerometer spacing and the static and rated tire
        loads; the shipped file by default.
    travel_limit : float or mapping, optional
        Damper travel limit [m] for ``nsd_ptp``, one for all or per damper name; default
        25 mm on the vehicle, 17.5 mm (m1 of Table 5.5) on the quarter car.
    quarter_car_params : QuarterCarParams, optional
        Quarter-car plant parameters for the static tire load of ``dlc``; Table 5.1 by
        default.
    stages : mapping, optional
        A road's stages, name -> (t_start, t_end) [s]. On a run without stations (the
        quarter car) ``region`` is one of them or a time window (t_start, t_end) [s].

    Returns
    -------
    dict
        Metric name -> float or None, or dict of wheel / damper -> float or None; the
        names and definitions are those of :data:`METRICS`.

    Raises
    ------
    ValueError
        On a bad region, a region without samples, or non-uniform sampling where a filter
        needs it.
    """
    if region is not None and "car_body/station" not in result:  # a road: time windows
        if isinstance(region, str) and region not in (stages or {}):
            raise ValueError(f"region: {region!r} is not a stage of the road (stages: "
                             f"{', '.join(stages or ()) or 'none given'}); a run without a "
                             "route takes a stage or a time window (t_start, t_end) [s]")
        start, end = stages[region] if isinstance(region, str) else region
        result, region = result.window(start, end), None
    mask = region_mask(result, guideway, region)
    if quarter_car.is_quarter_car(result):
        return quarter_car.quarter_car_metrics(result, mask, params=quarter_car_params,
                                               travel_limit=travel_limit)
    return vehicle.vehicle_metrics(result, guideway, mask,
                                   spacing=vehicle.accelerometer_spacing(vehicle_params),
                                   travel_limit=travel_limit, vehicle=vehicle_params)


def comfort_series(result, tau: float = stats.RUNNING_TAU) -> dict[str, np.ndarray]:
    """ISO 2631-1 comfort values as time series (Fig. 4.7).

    Parameters
    ----------
    result : RunResult
        A full or quarter-car run (the reduced model has no accelerometers: empty).
    tau : float
        Running-RMS integration time and block length [s]; ISO 2631-1's 1 s by default.

    Returns
    -------
    dict of str to numpy.ndarray
        ``time`` (N,) [s], ``station`` (N,) [m] when the run has it, and per direction
        (``vertical``: W_k, ``lateral``: W_d) ``comfort_<dir>_weighted`` a_w(t) (N,),
        ``comfort_<dir>_running`` the running RMS over the last tau (N,) [m/s^2]
        (ISO 2631-1 eq. 2), and ``comfort_<dir>_1s`` the RMS over consecutive blocks of
        tau starting at ``interval_start`` [s] (M,).
    """
    if quarter_car.is_quarter_car(result):
        weighted = {}
        if "sprung/acceleration" in result:
            weighted["vertical"] = iso2631.weight(result["sprung/acceleration"],
                                                  stats.uniform_rate(result.time), "Wk")
    else:
        weighted = vehicle.comfort_signals(result)
    out = {"time": np.asarray(result.time, dtype=float)}
    if "car_body/station" in result:
        out["station"] = np.asarray(result["car_body/station"], dtype=float)
    if not weighted:
        return out
    fs = stats.uniform_rate(result.time)
    for key, a_w in weighted.items():
        out[f"comfort_{key}_weighted"] = a_w
        out[f"comfort_{key}_running"] = stats.running_rms(a_w, fs, tau)
        start, values = stats.block_rms(result.time, a_w, tau)
        out["interval_start"] = start
        out[f"comfort_{key}_1s"] = values
    return out
