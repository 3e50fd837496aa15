"""The quarter car's parameters (thesis Table 5.1) and the numbers of its road (Fig. 5.3).

Read from ``params/quarter_car.yaml`` through the one reader of parameter files
(:mod:`monorail_sim.params_file`), every entry with its unit and source. The thesis gives no
ramp or bump numbers; the YAML states the chosen ones and why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from monorail_sim import params_file

#: The shipped parameter file.
DEFAULT_PATH = Path(__file__).resolve().parents[1] / "params" / "quarter_car.yaml"
_MASS_KEYS = {"sprung_mass": "kg", "unsprung_mass": "kg", "suspension_stiffness": "N/m",
              "suspension_damping": "N s/m", "tire_stiffness": "N/m"}
_KEYS = {**_MASS_KEYS, "tire_damping": "N s/m", "sample_time": "s"}
_ROAD_KEYS = {"speed": "m/s", "iso_level": "m^3/cycle", "band_low": "cycles/m",
              "band_high": "cycles/m", "random_duration": "s", "ramp_duration": "s",
              "ramp_delay": "s", "ramp_height": "m", "ramp_time": "s", "bump_duration": "s",
              "bump_delay": "s", "bump_height": "m", "bump_time": "s"}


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



def stage_times(params: QuarterCarParams) -> dict[str, tuple[float, float]]:
    """Stage name -> (t_start, t_end) [s] of the Fig. 5.3 road of ``params``."""
    r = params.road
    t_r = r["random_duration"]
    t_a = t_r + r["ramp_duration"]
    return {"random": (0.0, t_r), "ramp": (t_r, t_a), "bump": (t_a, t_a + r["bump_duration"])}


