"""The quarter car of thesis chapter 5 and its road (Fig. 5.3).

Two masses on a line, z up, displacements from static equilibrium:

    m_s zdd_s = -k_s (z_s - z_u) - c (zd_s - zd_u) - f
    m_u zdd_u =  k_s (z_s - z_u) + c (zd_s - zd_u) + f - k_t (z_u - z_r) - c_t (zd_u - zd_r)

with the MR damper force f between the masses, TENSION positive (it pulls the sprung mass
down and the unsprung mass up; a passive damper gives f = c_mr * travel rate), the
suspension travel z_s - z_u (extension positive) and the road z_r. State
x = [z_s, z_u, zd_s, zd_u], input u = [f, z_r, zd_r]. Parameters: Table 5.1
(``params/quarter_car.yaml``).

Road (Fig. 5.3): a random stage (ISO 8608 class B at 10 m/s, through
:class:`~monorail_sim.track.roughness.Roughness`), a steep-ramp stage (the road rises
``ramp_height`` in ``ramp_time`` with a smoothstep, a cubic with zero end slopes, and
stays up) and a bump stage (a 1 - cos bump of ``bump_height`` over ``bump_time`` on top
of the ramp's level). The thesis gives no ramp or bump numbers; the YAML states the
chosen ones and why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from monorail_sim import params_file
from monorail_sim.reduced.simulate import ModalZOH, discretize
from monorail_sim.result import ChannelBuffer, RunResult

#: The shipped parameter file.
DEFAULT_PATH = Path(__file__).resolve().parents[1] / "params" / "quarter_car.yaml"
_MASS_KEYS = {"sprung_mass": "kg", "unsprung_mass": "kg", "suspension_stiffness": "N/m",
              "suspension_damping": "N s/m", "tire_stiffness": "N/m"}
_KEYS = {**_MASS_KEYS, "tire_damping": "N s/m", "sample_time": "s"}
_ROAD_KEYS = {"speed": "m/s", "iso_level": "m^3/cycle", "band_low": "cycles/m",
              "band_high": "cycles/m", "random_duration": "s", "ramp_duration": "s",
              "ramp_delay": "s", "ramp_height": "m", "ramp_time": "s", "bump_duration": "s",
              "bump_delay": "s", "bump_height": "m", "bump_time": "s"}
# estimate: 1 s (1.4 body-mode periods) to fade the random stage out before the ramp
_FADE = 1.0
#: Output channels of the quarter car, in output order, with units.
CHANNELS = (("sprung/displacement", "m"), ("sprung/velocity", "m/s"),
            ("sprung/acceleration", "m/s^2"), ("unsprung/displacement", "m"),
            ("unsprung/acceleration", "m/s^2"), ("suspension/travel", "m"),
            ("suspension/travel_rate", "m/s"), ("tire/deflection", "m"),
            ("tire/dynamic_force", "N"))


@dataclass(frozen=True)
class QuarterCarParams:
    """Quarter-car parameters (thesis Table 5.1).

    Attributes
    ----------
    sprung_mass, unsprung_mass : float
        m_s, m_u [kg].
    suspension_stiffness, suspension_damping : float
        k_s [N/m], c [N s/m].
    tire_stiffness, tire_damping : float
        k_t [N/m], c_t [N s/m].
    sample_time : float
        Rig sampling period [s].
    road : dict
        Road stage parameters (``_ROAD_KEYS``), SI.
    initial : dict
        ``{"blf": {...}, "qlf": {...}}`` initial estimates of the adaptive controllers.
    sources : dict
        Dotted key -> source text.
    """

    sprung_mass: float
    unsprung_mass: float
    suspension_stiffness: float
    suspension_damping: float
    tire_stiffness: float
    tire_damping: float
    sample_time: float
    road: dict = field(default_factory=dict)
    initial: dict = field(default_factory=dict)
    sources: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def body_frequency(self) -> float:
        """sqrt(k_s / m_s) / 2 pi [Hz]."""
        return math.sqrt(self.suspension_stiffness / self.sprung_mass) / (2 * math.pi)


def load_quarter_car(path=None) -> QuarterCarParams:
    """Load and validate a quarter-car parameter file.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        YAML file; the shipped ``params/quarter_car.yaml`` by default.

    Returns
    -------
    QuarterCarParams

    Raises
    ------
    ParameterError
        On a missing or unknown key, a wrong unit, a missing source or a bad value; the
        message names the file, line and key path.
    """
    path = Path(DEFAULT_PATH if path is None else path)
    data, ctx = params_file.parse(params_file.read_text(path), str(path))
    sections = ("initial_blf", "initial_qlf", "road")
    if not isinstance(data, dict):
        raise ctx.error("<top level>", f"must be a mapping of keys, got {type(data).__name__}")

    def group(prefix: str, keys: dict, others: tuple = ()) -> dict:
        """The entries ``keys`` (name -> unit) of one section, keys strict."""
        section = data if not prefix else data.get(prefix)
        if not isinstance(section, dict):
            raise ctx.error(prefix, "missing key" if section is None else
                            f"must be a mapping of keys, got {type(section).__name__}")
        names = (*keys, *others)
        for key in section:
            if key not in names:
                raise ctx.error(params_file.join(prefix, str(key)),
                                f"unknown key (expected one of: {', '.join(names)})")
        out = {}
        for key, unit in keys.items():
            where = params_file.join(prefix, key)
            if key not in section:
                raise ctx.error(where, "missing key", line_of=prefix or None)
            # a damping may be zero (Table 5.1 gives no tire damping); all else is > 0
            rule = "nonnegative" if unit == "N s/m" else "positive"
            out[key] = params_file.quantity(section[key], where, unit, ctx, rule)
        return out

    top = group("", _KEYS, sections)
    road = group("road", _ROAD_KEYS)
    initial = {name: group(f"initial_{name}", _MASS_KEYS) for name in ("blf", "qlf")}
    src = ctx.sources
    if road["band_high"] <= road["band_low"]:
        raise ctx.error("road.band_high", "must exceed road.band_low")
    return QuarterCarParams(**top, road=road, initial=initial, sources=src)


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


def stage_times(params: QuarterCarParams) -> dict[str, tuple[float, float]]:
    """Stage name -> (t_start, t_end) [s] of the Fig. 5.3 road of ``params``."""
    r = params.road
    t_r = r["random_duration"]
    t_a = t_r + r["ramp_duration"]
    return {"random": (0.0, t_r), "ramp": (t_r, t_a), "bump": (t_a, t_a + r["bump_duration"])}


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


class QuarterCar:
    """Linear quarter car with one MR-damper force input.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Table 5.1 values; the shipped file by default.
    """

    state_names = ("sprung/displacement", "unsprung/displacement", "sprung/velocity",
                   "unsprung/velocity")
    input_names = ("damper/force", "road/profile", "road/rate")

    def __init__(self, params: QuarterCarParams | None = None):
        self.params = load_quarter_car() if params is None else params

    def matrices(self):
        """(A, B, C, D) with outputs in ``CHANNELS`` order."""
        p = self.params
        ms, mu = p.sprung_mass, p.unsprung_mass
        ks, c, kt, ct = (p.suspension_stiffness, p.suspension_damping, p.tire_stiffness,
                         p.tire_damping)
        A = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                      [-ks / ms, ks / ms, -c / ms, c / ms],
                      [ks / mu, -(ks + kt) / mu, c / mu, -(c + ct) / mu]], dtype=float)
        B = np.array([[0, 0, 0], [0, 0, 0], [-1 / ms, 0, 0], [1 / mu, kt / mu, ct / mu]])
        C = np.array([[1, 0, 0, 0], [0, 0, 1, 0], A[2], [0, 1, 0, 0], A[3],
                      [1, -1, 0, 0], [0, 0, 1, -1], [0, -1, 0, 0], [0, -kt, 0, -ct]])
        D = np.zeros((C.shape[0], 3))
        D[2], D[4] = B[2], B[3]
        D[7, 1] = 1.0
        D[8, 1:] = kt, ct
        return A, B, C, D

    def state_space(self):
        """The model as a named ``control.StateSpace``."""
        import control

        A, B, C, D = self.matrices()
        return control.ss(A, B, C, D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=[c for c, _ in CHANNELS],
                          name="quarter_car")


class QuarterCarSimulation:
    """ZOH simulation of the quarter car over a road, steppable.

    Parameters
    ----------
    model : QuarterCar
        The model.
    road : RoadProfile
        Road samples; their spacing is the step.
    """

    def __init__(self, model: QuarterCar, road: RoadProfile):
        self.model, self.road = model, road
        t = road.time
        if t.size < 2:
            raise ValueError("road: needs at least two samples")
        self.dt = float(t[1] - t[0])
        A, B, self.C, self.D = model.matrices()
        self.Ad, self.Bd = discretize(A, B, self.dt)
        self.n_steps = t.size - 1
        self.reset()

    def reset(self) -> np.ndarray:
        """Back to t = 0, at rest on the initial road height."""
        self.k = 0
        z0 = self.road.height[0]
        self.x = np.array([z0, z0, 0.0, 0.0])
        self.buffer = ChannelBuffer([c for c, _ in CHANNELS] + ["road/profile", "damper/force"],
                                    [u for _, u in CHANNELS] + ["m", "N"], self.n_steps + 1)
        self.y = self._record(0.0)
        return self.y

    def _u(self, f):
        return np.array([f, self.road.height[self.k], self.road.rate[self.k]])

    def _record(self, f) -> np.ndarray:
        y = self.C @ self.x + self.D @ self._u(f)
        b = self.buffer
        b.data[self.k, :len(CHANNELS)] = y
        b.data[self.k, len(CHANNELS):] = self.road.height[self.k], f
        b.time[self.k] = self.road.time[self.k]
        b.count = self.k + 1
        return y

    @property
    def travel(self) -> float:
        """Suspension travel z_s - z_u now, extension positive [m]."""
        return float(self.x[0] - self.x[1])

    @property
    def travel_rate(self) -> float:
        """Suspension travel rate now [m/s]."""
        return float(self.x[2] - self.x[3])

    def step(self, damper_force: float) -> np.ndarray:
        """Advance one step with the damper force held over it.

        Parameters
        ----------
        damper_force : float
            MR damper force, tension positive [N].

        Returns
        -------
        numpy.ndarray
            Outputs at the new time, ``CHANNELS`` order, with this force still held.
            The record of the new sample is completed (its acceleration with the next
            force) by the next ``step``; sample k of a RunResult holds the force applied
            from t_k on, as in :meth:`run`.
        """
        f = float(damper_force)
        if not math.isfinite(f):
            raise ValueError(f"damper_force: must be finite, got {damper_force!r}")
        if self.k >= self.n_steps:
            raise ValueError("the road ends here; reset() to start over")
        self._record(f)  # sample k is complete once the force from t_k on is known
        self.x = self.Ad @ self.x + self.Bd @ self._u(f)
        self.k += 1
        self.y = self._record(f)  # provisional: the force held
        return self.y

    def result(self, meta=None) -> RunResult:
        """What has been stepped so far, as a RunResult."""
        info = {"model": "quarter_car", "physics_step": self.dt}
        info.update(meta or {})
        return self.buffer.to_result(meta=info)

    def run(self, damper_forces=None, meta=None) -> RunResult:
        """Whole road at once with given damper forces (zero by default).

        Parameters
        ----------
        damper_forces : array_like, optional
            (N + 1,) forces per sample, tension positive [N].
        meta : dict, optional
            Extra metadata.

        Returns
        -------
        RunResult
            Channels ``CHANNELS`` + ``road/profile``, ``damper/force``.
        """
        self.reset()
        N = self.n_steps
        f = np.zeros(N + 1) if damper_forces is None else np.asarray(damper_forces, float)
        if f.shape != (N + 1,) or not np.all(np.isfinite(f)):
            raise ValueError(f"damper_forces: expected {N + 1} finite forces, got {f.shape}")
        U = np.vstack([f, self.road.height, self.road.rate])
        Y = np.empty((self.C.shape[0], N + 1))
        Y[:, 0] = self.y
        Y[:, 1:], self.x = ModalZOH(self.Ad, self.Bd).response(self.x, U[:, :-1], self.C)
        Y[:, 1:] += self.D @ U[:, 1:]
        b = self.buffer
        b.data[:, :len(CHANNELS)] = Y.T
        b.data[:, len(CHANNELS):] = np.column_stack([self.road.height, f])
        b.time[:] = self.road.time
        b.count, self.k, self.y = N + 1, N, Y[:, -1].copy()
        return self.result(meta)
