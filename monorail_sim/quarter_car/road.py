"""The road under the quarter car, in time (thesis Fig. 5.3 and Sec. 5.4).

Fig. 5.3: a random stage (ISO 8608 class B at 10 m/s, through
:class:`~monorail_sim.track.roughness.Roughness`), a steep-ramp stage (the road rises
``ramp_height`` in ``ramp_time`` with a smoothstep, a cubic with zero end slopes, and
stays up) and a bump stage (a 1 - cos bump of ``bump_height`` over ``bump_time`` on top
of the ramp's level), with the numbers of the parameter file. Sec. 5.4: one ISO 8608 road.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from monorail_sim.quarter_car.params import QuarterCarParams, load_quarter_car, stage_times

# estimate: 1 s (1.4 body-mode periods) to fade the random stage out before the ramp
_FADE = 1.0


@dataclass(frozen=True)
class RoadProfile:
    """A road under the quarter car, sampled in time.

    Attributes
    ----------
    time : numpy.ndarray
        Sample times [s], uniform.
    height : numpy.ndarray
        Road height z_r [m].
    rate : numpy.ndarray
        dz_r/dt [m/s].
    stages : dict
        Stage name -> (t_start, t_end) [s].
    """

    time: np.ndarray
    height: np.ndarray
    rate: np.ndarray
    stages: dict = field(default_factory=dict)


def iso8608_road(speed: float, duration: float, dt: float, level: float,
                 band=(0.011, 2.83), seed: int = 0) -> RoadProfile:
    """Random ISO 8608 road (eq. 2.21) under a wheel, in time.

    Parameters
    ----------
    speed : float
        Vehicle speed [m/s], > 0.
    duration : float
        Length of the record [s].
    dt : float
        Sample period [s].
    level : float
        G_d(n0) at n0 = 0.1 cycles/m [m^3/cycle] (class B: 64e-6).
    band : tuple of float
        Spatial band [cycles/m].
    seed : int
        Random-phase seed.

    Returns
    -------
    RoadProfile
        One stage, ``random``.
    """
    from monorail_sim.track.roughness import ISO8608, Roughness

    n = int(round(duration / dt)) + 1
    rough = Roughness({"run_L": ISO8608(level)}, band=band, seed=seed)
    table = rough.tabulate(speed * dt * (n - 1), ds=speed * dt)  # nodes = the samples
    t = dt * np.arange(n)
    return RoadProfile(t, table.z[0, :n].copy(), speed * table.dzds[0, :n],
                       {"random": (0.0, float(t[-1]))})


def _smoothstep(u):
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u)



def thesis_road(params: QuarterCarParams | None = None, dt: float | None = None,
                seed: int = 0, speed: float | None = None) -> RoadProfile:
    """The road of thesis Fig. 5.3: random, steep ramp, bump.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Road numbers (``params.road``); the shipped file by default.
    dt : float, optional
        Sample period [s]; ``params.sample_time`` by default.
    seed : int
        Random-phase seed of the ISO stage.
    speed : float, optional
        Speed of the random stage [m/s]; ``params.road["speed"]`` by default.

    Returns
    -------
    RoadProfile
        Stages ``random``, ``ramp``, ``bump``.
    """
    p = load_quarter_car() if params is None else params
    r, dt = p.road, p.sample_time if dt is None else dt
    speed = r["speed"] if speed is None else speed
    stages = stage_times(p)
    t_r, t_a, t_end = stages["random"][1], stages["ramp"][1], stages["bump"][1]
    rnd = iso8608_road(speed, t_end, dt, r["iso_level"], (r["band_low"], r["band_high"]),
                       seed)
    t = rnd.time
    z = np.where(t < t_r, rnd.height, 0.0)
    zd = np.where(t < t_r, rnd.rate, 0.0)
    # fade the random stage out linearly so the ramp starts from a level road
    fade = np.clip((t_r - t) / _FADE, 0.0, 1.0)
    fading = (t > t_r - _FADE) & (t < t_r)
    z, zd = z * fade, zd * fade - z * fading / _FADE
    s, ds = _smoothstep((t - t_r - r["ramp_delay"]) / r["ramp_time"])
    z = z + r["ramp_height"] * s
    zd = zd + r["ramp_height"] * ds / r["ramp_time"]
    u = (t - t_a - r["bump_delay"]) / r["bump_time"]
    inside = (u >= 0.0) & (u <= 1.0)
    z = z + np.where(inside, 0.5 * r["bump_height"] * (1.0 - np.cos(2 * np.pi * u)), 0.0)
    zd = zd + np.where(inside, np.pi * r["bump_height"] / r["bump_time"]
                       * np.sin(2 * np.pi * u), 0.0)
    return RoadProfile(t, z, zd, stages)


