"""Crosswind loads on the car body (thesis Sec. 6.2, eq. 6.1).

Forces and moments about the car-body COG from the relative wind,

    F_i = 1/2 rho V_rel^2 A_i C_i(beta),   M_i = 1/2 rho V_rel^2 A_i L C_ai(beta),

with the coefficients a table over the yaw angle beta (``params/aero.yaml``: its header
gives the sign of every coefficient and the reference areas; the shipped table is thesis
Table 6.2's single row at beta = 40 deg, used unchanged at every angle with a warning).

Frames (ISO 8855): car-body axes x forward, y left, z up; world z up. The wind is
horizontal: ``direction_deg`` is where it blows FROM, counter-clockwise from the local
track direction (0 head wind, 90 from the left, 270 from the right), so it turns with the
track. The relative wind is u = wind velocity - body velocity, taken in car-body axes;
V_rel = |u| and the yaw angle is beta = atan2(-u_y, -u_x) (the direction u comes from,
seen from the car: 0 head-on, +90 from the left, -90 from the right). Rows of the table
are for a wind from the left; a wind from the right uses the mirror image of the
symmetric body (Cy, Cax, Caz change sign).

Gust: the EN 14067-6 "Chinese hat" (:func:`chinese_hat`) on top of the mean speed, along
the mean direction.

No wind (speed 0 and no gust) means no aerodynamic load at all: the vehicle's own drag
is the drive's business, as in the thesis's 0 m/s case. With wind, the relative wind
includes the vehicle's own speed, so a moving car also feels drag and a smaller yaw angle.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from monorail_sim import params_file
from monorail_sim.params_file import ParameterError

#: The shipped coefficient table.
DEFAULT_TABLE = Path(__file__).resolve().parent / "params" / "aero.yaml"
#: Coefficient names, in column order: drag, side, lift, roll, pitch, yaw.
COEFFICIENTS = ("Cx", "Cy", "Cz", "Cax", "Cay", "Caz")
#: The reduced model's wind inputs (``monorail_sim.reduced.elements.WIND_INPUTS``).
WIND_INPUTS = ("force_y", "force_z", "moment_x", "moment_y", "moment_z")

_TOP_KEYS = ("source", "air_density", "reference", "tolerance_deg", "gust_shape",
             "coefficients")
# source prefixes of the entries (the coefficient data is the user's: standards and papers)
_SOURCES = ("thesis", "literature:", "estimate:")
# mirror sign of each coefficient for a wind from the right (left-right symmetric body)
_ODD = np.array([0.0, 1.0, 0.0, 1.0, 0.0, 1.0])
# sign of each load along the body axes: drag Cx is positive rearward
_AXIS_SIGN = np.array([-1.0, 1.0, 1.0, 1.0, 1.0, 1.0])


class AeroTableError(ParameterError):
    """An aerodynamic coefficient file is malformed.

    Parameters
    ----------
    file : str
        Path of the file (or a label for text input).
    line : int or None
        1-based line of the offending key, when known.
    path : str
        Key path, e.g. ``coefficients[1].beta_deg``.
    message : str
        What is wrong.
    """


class AeroCoverageWarning(UserWarning):
    """The yaw angle left the coefficient table's range."""


@dataclass(frozen=True)
class AeroTable:
    """Coefficients over the yaw angle, and the references they use.

    Attributes
    ----------
    path : str
        The file the table came from.
    beta_deg : numpy.ndarray
        (n,) yaw angles [deg], strictly increasing in [0, 180].
    values : numpy.ndarray
        (n, 6) coefficients in ``COEFFICIENTS`` order [-], wind from the left.
    air_density : float
        rho [kg/m^3].
    area : tuple
        Reference area per coefficient: a vehicle-parameter key (``body.side_area``) or a
        number [m^2].
    length : str or float
        Reference length of the moments: a vehicle-parameter key or a number [m].
    tolerance_deg : float
        Warn when |beta| is farther than this outside the table's range [deg].
    gust_decay : float
        Decay constant of the Chinese-hat flanks [-].
    """

    path: str
    beta_deg: np.ndarray
    values: np.ndarray
    air_density: float
    area: tuple
    length: str | float
    tolerance_deg: float
    gust_decay: float

    def coefficients(self, beta_deg) -> np.ndarray:
        """Coefficients at yaw angles, linear between rows.

        Parameters
        ----------
        beta_deg : float or array_like
            |beta| [deg], in [0, 180]; held at the end rows outside the table.

        Returns
        -------
        numpy.ndarray
            (6,) for a scalar, else (N, 6), ``COEFFICIENTS`` order, wind from the left.
        """
        b = np.asarray(beta_deg, dtype=float)
        xp, fp = self.beta_deg, self.values
        if xp.size == 1:
            return np.broadcast_to(fp[0], b.shape + (6,)).copy()
        bc = np.clip(b, xp[0], xp[-1])
        k = np.clip(np.searchsorted(xp, bc, side="right") - 1, 0, xp.size - 2)
        w = ((bc - xp[k]) / (xp[k + 1] - xp[k]))[..., None]
        return fp[k] * (1.0 - w) + fp[k + 1] * w


def load_aero_table(path: str | Path | None = None) -> AeroTable:
    """Load and validate an aerodynamic coefficient file.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        YAML file in the layout of ``params/aero.yaml``; the shipped file when omitted.

    Returns
    -------
    AeroTable
        As :func:`parse_aero_table` gives it, which also says what it raises (an
        unreadable file is an AeroTableError too).
    """
    return params_file.load(path, DEFAULT_TABLE, parse_aero_table, AeroTableError)


def parse_aero_table(text: str, filename: str = "<string>") -> AeroTable:
    """Parse and validate an aerodynamic table from YAML text.

    Parameters
    ----------
    text : str
        YAML document in the layout of ``params/aero.yaml``.
    filename : str, optional
        Name used in error messages.

    Returns
    -------
    AeroTable
        The validated table.

    Raises
    ------
    AeroTableError
        On an unknown or missing key, a wrong unit, a non-finite number, beta_deg not
        strictly increasing or outside [0, 180]; the message names file, line and key.
    """
    data, ctx = params_file.parse(text, filename, AeroTableError)
    fail = ctx.error
    _keys(data, "<top level>", _TOP_KEYS, _TOP_KEYS, fail)
    rho = _quantity(data["air_density"], "air_density", "kg/m^3", ctx)
    tol = _quantity(data["tolerance_deg"], "tolerance_deg", "deg", ctx, "nonnegative")
    _keys(data["gust_shape"], "gust_shape", ("chinese_hat_decay",), ("chinese_hat_decay",),
          fail)
    decay = _quantity(data["gust_shape"]["chinese_hat_decay"], "gust_shape.chinese_hat_decay",
                      "-", ctx)
    ref = data["reference"]
    _keys(ref, "reference", ("area", "length"), ("area", "length"), fail)
    _keys(ref["area"], "reference.area", COEFFICIENTS, COEFFICIENTS, fail)
    area = tuple(_reference(ref["area"][c], f"reference.area.{c}", "m^2", ctx)
                 for c in COEFFICIENTS)
    length = _reference(ref["length"], "reference.length", "m", ctx)
    rows = data["coefficients"]
    if not isinstance(rows, list) or not rows:
        raise fail("coefficients", "must be a non-empty list of rows {beta_deg, Cx, ...}")
    names = ("beta_deg",) + COEFFICIENTS
    table = np.empty((len(rows), 7))
    for i, row in enumerate(rows):
        where = f"coefficients[{i}]"
        _keys(row, where, names, names, fail)
        for j, key in enumerate(names):
            table[i, j] = _number(row[key], f"{where}.{key}", fail)
    beta = table[:, 0]
    for i in range(len(rows)):
        if not 0.0 <= beta[i] <= 180.0:
            raise fail(f"coefficients[{i}].beta_deg",
                       f"must be in [0, 180] deg (|yaw angle|), got {beta[i]!r}")
        if i and beta[i] <= beta[i - 1]:
            raise fail(f"coefficients[{i}].beta_deg",
                       f"must increase strictly, got {beta[i]!r} after {beta[i - 1]!r}")
    beta, values = beta.copy(), table[:, 1:].copy()
    beta.setflags(write=False)
    values.setflags(write=False)
    return AeroTable(path=filename, beta_deg=beta, values=values,
                     air_density=rho, area=area, length=length, tolerance_deg=tol,
                     gust_decay=decay)


def _keys(data: Any, where: str, allowed: tuple, required: tuple, fail) -> None:
    """Refuse a non-mapping, unknown keys and missing keys."""
    if not isinstance(data, Mapping):
        raise fail(where, f"must be a mapping, got {data!r}")
    prefix = "" if where == "<top level>" else f"{where}."
    for key in data:
        if key not in allowed:
            raise fail(f"{prefix}{key}", f"unknown key (expected one of: {', '.join(allowed)})")
    for key in required:
        if key not in data:
            raise fail(f"{prefix}{key}", "missing key")


def _number(value: Any, key: str, fail) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise fail(key, f"must be a number, got {value!r}")
    if not math.isfinite(value):
        raise fail(key, f"must be finite, got {value!r}")
    return float(value)


def _quantity(entry: Any, key: str, unit: str, ctx, rule: str = "positive") -> float:
    """One ``{value, unit, source}`` entry."""
    return params_file.quantity(entry, key, unit, ctx, rule, _SOURCES)


def _reference(entry: Any, key: str, unit: str, ctx) -> str | float:
    """A vehicle-parameter key (``body.side_area``) or a positive quantity."""
    if isinstance(entry, str):
        group, _, name = entry.partition(".")
        if not group or not name or "." in name:
            raise ctx.error(key, f"must be a vehicle.yaml key like body.side_area, got {entry!r}")
        return entry
    return _quantity(entry, key, unit, ctx)


def chinese_hat(t, mean: float, peak: float, start: float, duration: float,
                decay: float = 3.0):
    """Wind speed of the EN 14067-6 'Chinese hat' gust.

    EN 14067-6:2010 (after Carrarini's crosswind work and Bierbooms and Cheng's extreme
    gust) specifies a deterministic gust that rises from the mean speed to its peak and
    falls back, each flank an exponential decay away from the peak, exp(-c |t - t_peak|):
    the cusp and the concave flanks give the hat its name. In the standard the decay rate
    follows from the turbulence (gust frequency, coherence decay constants, mean wind and
    vehicle speed) and the flanks only approach the mean. The scenario gives a finite
    duration instead, so the exponential is cut at the gust's ends and rescaled to meet
    the mean there exactly (no step):

        tau = (t - start - duration / 2) / (duration / 2)         in [-1, 1]
        g   = (exp(-decay |tau|) - exp(-decay)) / (1 - exp(-decay)),   0 outside
        u   = mean + (peak - mean) g

    so u = mean at t = start and t = start + duration, u = peak at start + duration / 2,
    continuous everywhere (with a kink at the peak, the hat's tip).

    Parameters
    ----------
    t : float or array_like
        Time [s].
    mean : float
        Mean wind speed [m/s].
    peak : float
        Wind speed at the top of the gust [m/s].
    start : float
        Time the gust begins [s].
    duration : float
        Rise plus fall [s], > 0.
    decay : float, optional
        Exponential decay over half the gust, > 0 [-] (``aero.yaml`` gust_shape).

    Returns
    -------
    float or numpy.ndarray
        Wind speed [m/s], the shape of t.
    """
    if not duration > 0.0 or not decay > 0.0:
        raise ValueError(f"duration and decay must be > 0, got {duration!r}, {decay!r}")
    half = 0.5 * duration
    tau = np.abs((np.asarray(t, dtype=float) - start - half) / half)
    floor = math.exp(-decay)
    g = np.where(tau <= 1.0, (np.exp(-decay * np.minimum(tau, 1.0)) - floor) / (1.0 - floor),
                 0.0)
    u = mean + (peak - mean) * g
    return float(u) if u.ndim == 0 else u


class Wind:
    """Mean crosswind, optional gust, and its car-body loads.

    Parameters
    ----------
    speed : float
        Mean wind speed over the ground [m/s], >= 0.
    direction_deg : float
        Where the wind blows FROM, counter-clockwise from the local track direction [deg]
        (0 head wind, 90 from the left, 270 from the right).
    params : VehicleParams, optional
        Vehicle parameters (reference areas and length); the shipped file when omitted.
    table : AeroTable or str or pathlib.Path, optional
        Coefficient table or its file; the shipped ``params/aero.yaml`` when omitted.
    gust : object, optional
        The scenario's gust: ``profile`` ('chinese_hat'), ``peak_speed`` [m/s], ``start``
        [s], ``duration`` [s]; none when omitted.
    include_vehicle_speed : bool, optional
        True (default, physical): the relative wind is wind velocity - body velocity.
        False: the body's own motion is left out and V_rel is the wind over the ground,
        one reading of the thesis's "relative wind speed of 0, 1, 3 and 5 m/s" (Sec. 6.2),
        for reproducing its runs.

    Notes
    -----
    ``bool(wind)`` is False when there is no wind (speed 0, no gust): every load is then
    zero and the loop can skip the call. The first yaw angle outside the table's range
    (plus tolerance) issues one :class:`AeroCoverageWarning` per Wind.
    """

    def __init__(self, speed: float, direction_deg: float = 90.0, params=None, table=None,
                 gust=None, include_vehicle_speed: bool = True):
        if not (math.isfinite(speed) and speed >= 0.0):
            raise ValueError(f"wind speed: must be >= 0 m/s, got {speed!r}")
        if not math.isfinite(direction_deg):
            raise ValueError(f"wind direction_deg: must be finite, got {direction_deg!r}")
        if not isinstance(table, AeroTable):
            table = load_aero_table(table)
        if params is None:
            from monorail_sim.vehicle.params import load_params
            params = load_params()
        self.speed = float(speed)
        self.direction_deg = float(direction_deg)
        self.table = table
        self.gust = gust
        if gust is not None:
            if gust.profile != "chinese_hat":
                raise ValueError(f"wind gust profile: unknown {gust.profile!r} "
                                 "(expected chinese_hat)")
            if not gust.peak_speed > self.speed:
                raise ValueError(f"wind gust peak_speed: must exceed the mean speed "
                                 f"{self.speed!r} m/s, got {gust.peak_speed!r}")
            if not gust.duration > 0.0:
                raise ValueError(f"wind gust duration: must be > 0 s, got {gust.duration!r}")
        self.active = self.speed > 0.0 or gust is not None
        self.include_vehicle_speed = bool(include_vehicle_speed)
        self._moving = 1.0 if self.include_vehicle_speed else 0.0
        phi = math.radians(self.direction_deg)
        self._cos, self._sin = math.cos(phi), math.sin(phi)
        area = np.array([_resolve(params, a, "m^2") for a in table.area])
        length = _resolve(params, table.length, "m")
        # 1/2 rho A (L) per load, drag sign included: load = scale * V_rel^2 * C
        self._scale = 0.5 * table.air_density * area * np.r_[1.0, 1.0, 1.0, length,
                                                              length, length] * _AXIS_SIGN
        self._area, self._length = area, length
        self._single = table.beta_deg.size == 1
        self._lo = table.beta_deg[0] - table.tolerance_deg
        self._hi = table.beta_deg[-1] + table.tolerance_deg
        self._warned = False

    @classmethod
    def from_scenario(cls, scenario, params=None, table=None,
                      include_vehicle_speed: bool = True) -> Wind:
        """The wind of a scenario.

        Parameters
        ----------
        scenario : Scenario
            Validated scenario; its ``wind`` section is read.
        params : VehicleParams, optional
            Vehicle parameters; loaded from ``scenario.vehicle`` when omitted.
        table : AeroTable or str or pathlib.Path, optional
            Coefficient table; the scenario's ``wind.coefficients`` when omitted.
        include_vehicle_speed : bool, optional
            As for :class:`Wind`; True by default.

        Returns
        -------
        Wind
            Falsy (``bool(wind) is False``, zero loads) when speed is 0 and there is no
            gust.
        """
        if params is None:
            from monorail_sim.vehicle.params import load_params
            params = load_params(getattr(scenario, "vehicle", None))
        w = scenario.wind
        table = getattr(w, "coefficients", None) if table is None else table
        return cls(w.speed, w.direction_deg, params=params, table=table, gust=w.gust,
                   include_vehicle_speed=include_vehicle_speed)

    def __bool__(self) -> bool:
        return self.active

    def __repr__(self) -> str:
        gust = "" if self.gust is None else (
            f", gust to {self.gust.peak_speed} m/s at {self.gust.start} s"
            f" for {self.gust.duration} s")
        return f"Wind({self.speed} m/s from {self.direction_deg} deg{gust})"

    def speed_at(self, t):
        """Wind speed over the ground at run time t.

        Parameters
        ----------
        t : float or array_like
            Run time [s] (t = 0 after settling).

        Returns
        -------
        float or numpy.ndarray
            Speed [m/s]: the mean, plus the gust while it blows.
        """
        g = self.gust
        if g is None:
            return self.speed if np.ndim(t) == 0 else np.full(np.shape(t), self.speed)
        if np.ndim(t) == 0 and not g.start < t < g.start + g.duration:
            return self.speed
        return chinese_hat(t, self.speed, g.peak_speed, g.start, g.duration,
                           self.table.gust_decay)

    def force_moment(self, t: float, heading_track: float, body_velocity_world,
                     body_rotation_world) -> tuple[np.ndarray, np.ndarray]:
        """Wind force and moment on the car body, world frame.

        Parameters
        ----------
        t : float
            Run time [s].
        heading_track : float
            Heading of the track's x axis at the car's station, world frame, from world x
            counter-clockwise [rad]; the wind direction is measured from it.
        body_velocity_world : array_like
            (3,) velocity of the car-body COG, world frame [m/s].
        body_rotation_world : array_like
            (3, 3) or (9,) rotation of the car body (MuJoCo ``xmat``: columns are the
            body's x, y, z axes in world) [-].

        Returns
        -------
        force_world : numpy.ndarray
            (3,) force on the car body, world frame [N].
        moment_world : numpy.ndarray
            (3,) moment about the car-body COG, world frame [N m]; together with the force
            ready for ``xfrc_applied`` (force, torque at the COM).
        """
        if not self.active:
            return np.zeros(3), np.zeros(3)
        u_ground = self.speed_at(t)
        ch, sh = math.cos(heading_track), math.sin(heading_track)
        # direction the wind blows FROM in world: heading + direction; it blows toward -that
        wx = -u_ground * (ch * self._cos - sh * self._sin)
        wy = -u_ground * (sh * self._cos + ch * self._sin)
        v = np.asarray(body_velocity_world, dtype=float) * self._moving
        rot = np.asarray(body_rotation_world, dtype=float).reshape(3, 3)
        rel = np.array([wx - v[0], wy - v[1], -v[2]])
        u = rot.T @ rel
        loads = self._loads(u[0], u[1], u[2])
        return rot @ loads[:3], rot @ loads[3:]

    def _loads(self, ux: float, uy: float, uz: float) -> np.ndarray:
        """Six loads (F_x, F_y, F_z, M_x, M_y, M_z) in body axes from u in body axes."""
        v2 = ux * ux + uy * uy + uz * uz
        if v2 == 0.0:
            return np.zeros(6)
        beta = math.degrees(math.atan2(abs(uy), -ux))
        if (beta < self._lo or beta > self._hi) and not self._warned:
            self._warn(beta, stacklevel=4)
        c = self.table.values[0] if self._single else self.table.coefficients(beta)
        # from the left: -u_y > 0; exactly head-on or tail-on: no odd loads
        side = -math.copysign(1.0, uy) if uy != 0.0 else 0.0
        mirror = 1.0 + (side - 1.0) * _ODD
        return self._scale * v2 * c * mirror

    def body_load(self, t, V, cant=0.0) -> np.ndarray:
        """Wind inputs of the reduced model at many times, track axes.

        The car body moves at V along the track's x axis with its axes those of the
        canted track frame (the reduced model's small-displacement assumption); the
        horizontal wind is taken into the canted frame.

        Parameters
        ----------
        t : array_like
            (N,) run times [s].
        V : float or array_like
            Vehicle speed along the track, scalar or (N,) [m/s].
        cant : float or array_like, optional
            Signed cant angle of the track frame at the body, scalar or (N,) [rad]
            (positive raises the left side).

        Returns
        -------
        numpy.ndarray
            (N, 5) ``WIND_INPUTS``: force y, z [N] and moment x, y, z [N m] on the
            car-body COG in the track frame; zeros when there is no wind.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.ndim != 1:
            raise ValueError(f"t: must be 1-D times in s, got shape {t.shape}")
        if not self.active:
            return np.zeros((t.size, 5))
        u_ground = self.speed_at(t)
        V = np.broadcast_to(np.asarray(V, dtype=float), t.shape)
        cant = np.broadcast_to(np.asarray(cant, dtype=float), t.shape)
        wy = -u_ground * self._sin
        ux = -u_ground * self._cos - V * self._moving
        uy = wy * np.cos(cant)
        uz = -wy * np.sin(cant)
        v2 = ux * ux + uy * uy + uz * uz
        beta = np.degrees(np.arctan2(np.abs(uy), -ux))
        out = (beta < self._lo) | (beta > self._hi)
        out &= v2 > 0.0
        if out.any() and not self._warned:
            self._warn(float(beta[np.argmax(out)]), stacklevel=3)
        c = self.table.coefficients(beta)
        side = -np.sign(uy)
        mirror = 1.0 + (side[:, None] - 1.0) * _ODD
        loads = self._scale * v2[:, None] * c * mirror
        return loads[:, 1:].copy()

    def plugin_config(self, guideway_file, run_start: float, body: str = "car_body"
                      ) -> dict[str, str]:
        """Configuration of the ``monorail.crosswind`` engine plugin for this wind.

        The plugin computes :meth:`force_moment` inside MuJoCo (``plugins/src/crosswind.h``),
        the track heading from its own projection of the body onto the guideway file.

        Parameters
        ----------
        guideway_file : path-like
            The scenario's guideway file.
        run_start : float
            MuJoCo time ``d.time`` at run time t = 0 [s] (the gust's clock).
        body : str, optional
            The car body's name.

        Returns
        -------
        dict
            Attribute name to value text, shortest round-trip numbers.
        """
        from monorail_sim.vehicle.mjcf import config_numbers as numbers

        table = self.table
        config = {
            "body": body, "guideway_file": str(guideway_file),
            "air_density_kg_per_m3": numbers([table.air_density]),
            "area_m2": numbers(self._area), "length_m": numbers([self._length]),
            "beta_deg": numbers(table.beta_deg), "coefficients": numbers(table.values),
            "tolerance_deg": numbers([table.tolerance_deg]),
            "speed_m_per_s": numbers([self.speed]),
            "direction_deg": numbers([self.direction_deg]),
            "include_vehicle_speed": "1" if self.include_vehicle_speed else "0",
            "run_start_s": numbers([run_start]),
            "gust_profile": "none" if self.gust is None else self.gust.profile,
        }
        if self.gust is not None:
            g = self.gust
            config.update({"gust_peak_m_per_s": numbers([g.peak_speed]),
                           "gust_start_s": numbers([g.start]),
                           "gust_duration_s": numbers([g.duration]),
                           "gust_decay": numbers([table.gust_decay])})
        return config

    def warn_uncovered(self, beta_deg: float, stacklevel: int = 2) -> None:
        """Issue the coverage warning for a yaw angle outside the table, once per Wind.

        Parameters
        ----------
        beta_deg : float
            |beta| [deg] outside the table's range plus tolerance (the crosswind plugin
            reports the first one of a run in its sensor); negative: none, no warning.
        stacklevel : int, optional
            As for :func:`warnings.warn`.
        """
        if beta_deg >= 0.0 and not self._warned:
            self._warn(float(beta_deg), stacklevel=stacklevel + 1)

    def _warn(self, beta: float, stacklevel: int) -> None:
        self._warned = True
        lo, hi = self.table.beta_deg[0], self.table.beta_deg[-1]
        span = f"{lo:g} deg" if lo == hi else f"[{lo:g}, {hi:g}] deg"
        warnings.warn(
            f"{self.table.path}: yaw angle |beta| = {beta:.1f} deg is outside the aerodynamic "
            f"coefficient table ({span}, tolerance {self.table.tolerance_deg:g} deg); the "
            f"coefficients at the nearest row are used unchanged. Supply coefficients over "
            f"beta for your vehicle (see the file's header). Warned once per run.",
            AeroCoverageWarning, stacklevel=stacklevel)


def _resolve(params, ref: str | float, unit: str) -> float:
    """A reference quantity: a number, or a vehicle-parameter key."""
    if not isinstance(ref, str):
        return float(ref)
    group, _, name = ref.partition(".")
    try:
        value = getattr(getattr(params, group), name)
    except AttributeError:
        raise ValueError(f"aerodynamic reference {ref!r}: no such vehicle parameter "
                         f"(expected e.g. body.side_area)") from None
    value = float(value)
    if not value > 0.0:
        raise ValueError(f"aerodynamic reference {ref!r}: must be > 0 {unit}, got {value!r}")
    return value
