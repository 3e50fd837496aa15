"""Guideway roughness: random-phase sinusoid profiles from a PSD.

Each of the six guideway surfaces (``SURFACES``) carries an independent
stationary profile z(s) [m] along the station s [m], positive outward along
the surface's outward normal (toward the tire). A profile is the sum

    z(s) = sum_i a_i cos(2 pi n_i s + psi_i),   a_i = sqrt(2 G_d(n_i) dn_i),

over ``n_components`` spatial frequencies n_i [cycles/m] in the band
[n_min, n_max]. G_d is the one-sided displacement PSD [m^3/cycle], so each
component carries the variance a_i^2 / 2 = G_d(n_i) dn_i and the profile's
variance is the integral of G_d over the band (Parseval).

Thesis eq. 2.22 and 2.23 print the amplitude with the factor (n/n0) and
(n0/n) respectively; both are typos for the ISO 8608 form of eq. 2.21,
G_d(n) = G_d(n0) (n/n0)^-w. This module uses a_i = sqrt(2 G_d(n_i) dn_i)
with G_d from eq. 2.21 (or eq. 2.24), which is ISO 8608's own expression.

Frequencies. The band is cut into ``n_components`` bins of equal width in
log n, and n_i is drawn log-uniformly inside bin i (dn_i is the bin width).
Equal relative resolution dn/n = ln(n_max/n_min)/N puts the same number of
lines inside the half-power bandwidth 2 zeta f of every vehicle mode, at any
speed: at least ten lines need N >= 5 ln(n_max/n_min)/zeta, i.e. N ~ 1700
for zeta = 2 % over the default three decades. Hence the default
N = 2000. The jitter inside the bins removes the quasi-period 1/dn that an
exactly regular grid would repeat.

Randomness. Surface k (its index in ``SURFACES``) draws from
``np.random.default_rng(np.random.SeedSequence([seed, k]))``: first the N
in-bin positions, then the N phases psi_i ~ U[0, 2 pi). Surfaces are thus
independent of each other and of which other surfaces are switched on.

Eq. 2.24 (Lee 2005 measured PSD), G_d(n) = alpha / (n^p + beta^p): the
thesis gives no unit. Here n is in cycles/m (as in Lee 2005 and as the n of
eq. 2.21), beta in cycles/m, and the tabulated alpha (0.0005, 0.0006) is
read in cm^2/(cycle/m), the unit of the Japanese bridge-roughness
literature that Lee 2005 follows, i.e. multiplied by 1e-4 to give m^3/cycle.
Read as m^3/cycle the running surface would have G_d(n0) = 1.1e-2
m^3/cycle (ISO class E/F, 7 cm rms over the band), against the thesis's
ISO-equivalent 3e-6. Read in cm^2 it gives 1.1e-6 at n0 and 4.8e-8 at
1 cycle/m, against 3e-6 and 3e-8 from the ISO-equivalent level: the same
order, which is what the thesis states. Reading Omega in rad/m instead
would put the 1 cycle/m level 40 times below the ISO-equivalent value, so
cycles/m it is. ``Lee2005.alpha`` itself is SI: m^2 (cycles/m)^(p-1).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from numbers import Integral, Real

import numpy as np
from threadpoolctl import threadpool_limits

# Surface names, shared with the export columns (interface contract).
SURFACES = ("run_L", "run_R", "guide_L", "guide_R", "stab_L", "stab_R")
# Scenario groups and the (left, right) surfaces they set.
GROUPS = {
    "running": ("run_L", "run_R"),
    "guide": ("guide_L", "guide_R"),
    "stabilizing": ("stab_L", "stab_R"),
}
# ISO 8608 reference spatial frequency [cycles/m] (thesis eq. 2.21).
N0 = 0.1
# ISO 8608 geometric-mean G_d(n0) of class A [m^3/cycle] (thesis Table 2.2);
# each class up to H is 4 times the one before.
_CLASS_A_LEVEL = 16e-6
_CLASSES = "ABCDEFGH"
# ISO-equivalent G_d(n0) per group [m^3/cycle] (thesis Sec. 2.3.1, after eq. 2.24).
THESIS_LEVELS = {"running": 3.0e-6, "guide": 1.5e-6, "stabilizing": 2.0e-6}
# Lee 2005 coefficients (alpha [cm^2/(cycle/m)], beta [cycles/m], exponent)
# as quoted in thesis Sec. 2.3.1; the alpha unit is our reading (module docstring).
_LEE2005 = {
    "running": (0.0005, 0.35, 3.00),
    "guide": (0.0006, 0.50, 2.80),
    "stabilizing": (0.0006, 0.50, 2.6),
}
# cm^2 -> m^2.
_CM2 = 1e-4
# Spatial band [cycles/m]: 100 m to 0.1 m wavelength (brief default).
DEFAULT_BAND = (0.01, 10.0)
# Lines per band; see the module docstring (>= 10 lines per 2 % damped mode).
DEFAULT_COMPONENTS = 2000
# Elements of one temporary (points x components) array: 512 kB stays in cache.
_CHUNK = 1 << 16
# Blocks of 512 nodes tabulated by one matrix product: its operands take 8 kB (the
# cos/sin of a block) + 14 kB (256 block starts) per component (scenario.roughness).
_BLOCK_GROUP = 256
# The last table tabulated, by its roughness and grid (Roughness.tabulate).
_TABLES: dict = {}


def _real(value, name, low=None, strict=False):
    """Return value as a finite float, raising ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, Real):
        hint = " (YAML reads 3e-6 as text; write 3.0e-6)" if isinstance(value, str) else ""
        raise ValueError(f"{name}: must be a number, got {value!r}{hint}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value}")
    if low is not None and (value <= low if strict else value < low):
        raise ValueError(f"{name}: must be {'>' if strict else '>='} {low}, got {value}")
    return value


@dataclass(frozen=True)
class ISO8608:
    """ISO 8608 displacement PSD, thesis eq. 2.21.

    Parameters
    ----------
    level : float
        G_d(n0) at n0 = 0.1 cycles/m [m^3/cycle], >= 0.
    waviness : float
        Exponent w of G_d(n) = G_d(n0) (n/n0)^-w [-], > 0.
    """

    level: float
    waviness: float = 2.0

    def __post_init__(self):
        object.__setattr__(self, "level", _real(self.level, "ISO8608.level", 0.0))
        object.__setattr__(self, "waviness", _real(self.waviness, "ISO8608.waviness", 0.0, True))

    @classmethod
    def from_class(cls, letter: str, waviness: float = 2.0) -> ISO8608:
        """Build from an ISO 8608 class letter A-H (geometric mean).

        Parameters
        ----------
        letter : str
            Road class, "A" to "H" (case-insensitive).
        waviness : float
            Exponent w [-].
        """
        key = letter.strip().upper() if isinstance(letter, str) else None
        if key is None or len(key) != 1 or key not in _CLASSES:
            raise ValueError(f"class: must be one of {', '.join(_CLASSES)}, got {letter!r}")
        return cls(_CLASS_A_LEVEL * 4.0 ** _CLASSES.index(key), waviness)

    def psd(self, n) -> np.ndarray:
        """One-sided PSD G_d(n) [m^3/cycle].

        Parameters
        ----------
        n : array_like
            Spatial frequency [cycles/m], > 0.
        """
        return self.level * (np.asarray(n, dtype=float) / N0) ** -self.waviness


@dataclass(frozen=True)
class Lee2005:
    """Measured guideway PSD of Lee 2005, thesis eq. 2.24.

    G_d(n) = alpha / (n^exponent + beta^exponent), n in cycles/m.

    Parameters
    ----------
    alpha : float
        Roughness coefficient [m^2 (cycles/m)^(exponent-1)], so that G_d
        is in m^3/cycle; >= 0. Lee's tabulated 0.0005 is 5e-8 here.
    beta : float
        Shape parameter (corner frequency) [cycles/m], > 0.
    exponent : float
        Power distribution parameter [-], > 0.
    """

    alpha: float
    beta: float
    exponent: float

    def __post_init__(self):
        object.__setattr__(self, "alpha", _real(self.alpha, "Lee2005.alpha", 0.0))
        object.__setattr__(self, "beta", _real(self.beta, "Lee2005.beta", 0.0, True))
        object.__setattr__(self, "exponent", _real(self.exponent, "Lee2005.exponent", 0.0, True))

    @classmethod
    def for_surface(cls, group: str) -> Lee2005:
        """Lee 2005 coefficients of one surface group.

        Parameters
        ----------
        group : str
            "running", "guide" or "stabilizing".
        """
        if group not in _LEE2005:
            raise ValueError(f"surface: must be one of {', '.join(_LEE2005)}, got {group!r}")
        alpha, beta, exponent = _LEE2005[group]
        return cls(alpha * _CM2, beta, exponent)

    def psd(self, n) -> np.ndarray:
        """One-sided PSD G_d(n) [m^3/cycle].

        Parameters
        ----------
        n : array_like
            Spatial frequency [cycles/m], >= 0.
        """
        n = np.asarray(n, dtype=float)
        return self.alpha / (n**self.exponent + self.beta**self.exponent)


SurfacePSD = ISO8608 | Lee2005


@dataclass(frozen=True)
class RoughnessTable:
    """Uniform-grid table of all six profiles, cubic-Hermite evaluated.

    Node j of row k holds surface ``names[k]`` at s = s0 + j ds. ``z`` and
    ``dzds`` are C-contiguous, read-only float64 arrays of shape
    (6, n_nodes), as the guideway file gives them to the engine plugins.

    Parameters
    ----------
    names : tuple of str
        Surface of each row (``SURFACES``).
    s0 : float
        Station of node 0 [m].
    ds : float
        Node spacing [m].
    z : numpy.ndarray
        Heights at the nodes [m], outward positive.
    dzds : numpy.ndarray
        Exact slopes dz/ds at the nodes [-].
    """

    names: tuple[str, ...]
    s0: float
    ds: float
    z: np.ndarray = field(repr=False)
    dzds: np.ndarray = field(repr=False)

    def __post_init__(self):
        for name in ("z", "dzds"):
            array = np.ascontiguousarray(getattr(self, name), dtype=np.float64)
            array.flags.writeable = False
            object.__setattr__(self, name, array)
        if self.z.ndim != 2 or self.z.shape != self.dzds.shape or len(self.z) != len(self.names):
            raise ValueError(f"z, dzds: shapes {self.z.shape}, {self.dzds.shape} "
                             f"do not fit {len(self.names)} names")
        if self.z.shape[1] < 2:
            raise ValueError(f"z: needs at least 2 nodes, got {self.z.shape[1]}")

    @property
    def end(self) -> float:
        """Station of the last node [m]."""
        return self.s0 + (self.z.shape[1] - 1) * self.ds

    def _locate(self, s):
        s = np.asarray(s, dtype=float)
        x = ((s - self.s0) / self.ds).ravel()
        last = self.z.shape[1] - 1
        if x.size and not (np.all(np.isfinite(x)) and x.min() >= 0.0 and x.max() <= last):
            raise ValueError(f"s: must lie in [{self.s0}, {self.end}] m, "
                             f"got [{np.min(s)}, {np.max(s)}]")
        j = np.minimum(x.astype(np.intp), last - 1)
        return s.shape, j, x - j

    def evaluate(self, s) -> np.ndarray:
        """Heights of all surfaces at s, shape (6,) + shape(s) [m].

        Parameters
        ----------
        s : array_like
            Stations [m], inside [s0, end].
        """
        shape, j, t = self._locate(s)
        t2, t3 = t * t, t * t * t
        h00, h10, h01, h11 = 2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, 3 * t2 - 2 * t3, t3 - t2
        z, d = self.z, self.dzds * self.ds
        out = h00 * z[:, j] + h10 * d[:, j] + h01 * z[:, j + 1] + h11 * d[:, j + 1]
        return out.reshape((len(self.names),) + shape)

    def slope(self, s) -> np.ndarray:
        """Slopes dz/ds of all surfaces at s, shape (6,) + shape(s) [-].

        Parameters
        ----------
        s : array_like
            Stations [m], inside [s0, end].
        """
        shape, j, t = self._locate(s)
        t2 = t * t
        g00, g10, g01, g11 = 6 * (t2 - t), 3 * t2 - 4 * t + 1, 6 * (t - t2), 3 * t2 - 2 * t
        z, d = self.z / self.ds, self.dzds
        out = g00 * z[:, j] + g10 * d[:, j] + g01 * z[:, j + 1] + g11 * d[:, j + 1]
        return out.reshape((len(self.names),) + shape)


class Roughness:
    """Random-phase roughness profiles of the six guideway surfaces.

    Parameters
    ----------
    surfaces : mapping of str to SurfacePSD or None
        PSD per surface name (``SURFACES``); a missing name or None is a
        smooth (zero) surface.
    band : tuple of float
        Spatial band (n_min, n_max) [cycles/m], 0 < n_min < n_max.
    seed : int
        Scenario seed, >= 0.
    n_components : int
        Sinusoids per surface, >= 1.
    """

    def __init__(self, surfaces: Mapping[str, SurfacePSD | None], band=DEFAULT_BAND,
                 seed: int = 0, n_components: int = DEFAULT_COMPONENTS):
        unknown = sorted(set(surfaces) - set(SURFACES))
        if unknown:
            raise ValueError(f"surfaces: unknown {unknown}, expected names from {SURFACES}")
        for name, psd in surfaces.items():
            if psd is not None and not isinstance(psd, (ISO8608, Lee2005)):
                raise ValueError(f"surfaces.{name}: must be ISO8608, Lee2005 or None, got {psd!r}")
        self.band = _band(band, "band")
        if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
            raise ValueError(f"seed: must be an integer >= 0, got {seed!r}")
        if isinstance(n_components, bool) or not isinstance(n_components, Integral) \
                or n_components < 1:
            raise ValueError(f"n_components: must be an integer >= 1, got {n_components!r}")
        self.seed, self.n_components = int(seed), int(n_components)
        self._psd = {name: surfaces.get(name) for name in SURFACES}
        edges = np.geomspace(self.band[0], self.band[1], self.n_components + 1)
        # Rows: surfaces in SURFACES order; a smooth surface has zero amplitudes.
        self._n = np.empty((len(SURFACES), self.n_components))
        self._a = np.zeros_like(self._n)
        self._psi = np.empty_like(self._n)
        for k, name in enumerate(SURFACES):
            rng = np.random.default_rng(np.random.SeedSequence([self.seed, k]))
            u = rng.random(self.n_components)
            self._psi[k] = rng.uniform(0.0, 2.0 * np.pi, self.n_components)
            self._n[k] = edges[:-1] * (edges[1:] / edges[:-1]) ** u
            if self._psd[name] is not None:
                self._a[k] = np.sqrt(2.0 * self._psd[name].psd(self._n[k]) * np.diff(edges))

    @classmethod
    def from_config(cls, section: Mapping | None, seed: int) -> Roughness:
        """Build from a scenario ``roughness`` section (plain dict).

        Parameters
        ----------
        section : mapping or None
            Groups ``running``, ``guide``, ``stabilizing`` (each
            ``{psd: iso8608 | lee2005 | none, ...}``; missing = smooth), and
            optional ``band`` [cycles/m] and ``n_components``. iso8608 takes
            ``class`` (A-H) or ``level`` [m^3/cycle] (default: thesis level
            of the group), ``waviness`` and per-side ``left``/``right``
            levels; lee2005 takes ``alpha``, ``beta``, ``exponent`` overrides
            in the units of ``Lee2005``.
        seed : int
            Scenario seed, >= 0.
        """
        section = {} if section is None else section
        if not isinstance(section, Mapping):
            raise ValueError(f"roughness: must be a mapping, got {section!r}")
        allowed = (*GROUPS, "band", "n_components")
        for key in section:
            if key not in allowed:
                raise ValueError(f"roughness.{key}: unknown field, expected one of {allowed}")
        surfaces = {}
        for group, sides in GROUPS.items():
            psds = _group(section.get(group), group)
            surfaces.update(zip(sides, psds))
        band = _band(section.get("band", DEFAULT_BAND), "roughness.band")
        n = section.get("n_components", DEFAULT_COMPONENTS)
        if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
            raise ValueError(f"roughness.n_components: must be an integer >= 1, got {n!r}")
        return cls(surfaces, band=band, seed=seed, n_components=n)

    def psd(self, surface: str) -> SurfacePSD | None:
        """PSD of a surface, None when it is smooth.

        Parameters
        ----------
        surface : str
            Surface name from ``SURFACES``.
        """
        return self._psd[SURFACES[self._index(surface)]]

    def components(self, surface: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frequencies, amplitudes and phases of a surface's sinusoids.

        Parameters
        ----------
        surface : str
            Surface name from ``SURFACES``.

        Returns
        -------
        n, a, psi : numpy.ndarray
            Frequencies [cycles/m], amplitudes [m], phases [rad], (N,) each.
        """
        k = self._index(surface)
        return self._n[k].copy(), self._a[k].copy(), self._psi[k].copy()

    def evaluate(self, surface: str, s) -> np.ndarray:
        """Exact height of a surface at s, shape of s [m].

        Parameters
        ----------
        surface : str
            Surface name from ``SURFACES``.
        s : array_like
            Stations [m].
        """
        return self._sum(self._index(surface), s, derivative=False)

    def slope(self, surface: str, s) -> np.ndarray:
        """Exact slope dz/ds of a surface at s, shape of s [-].

        Parameters
        ----------
        surface : str
            Surface name from ``SURFACES``.
        s : array_like
            Stations [m].
        """
        return self._sum(self._index(surface), s, derivative=True)

    def evaluate_all(self, s) -> np.ndarray:
        """Exact heights of all surfaces, shape (6,) + shape(s) [m].

        Parameters
        ----------
        s : array_like
            Stations [m].
        """
        return np.stack([self._sum(k, s, False) for k in range(len(SURFACES))])

    def slope_all(self, s) -> np.ndarray:
        """Exact slopes of all surfaces, shape (6,) + shape(s) [-].

        Parameters
        ----------
        s : array_like
            Stations [m].
        """
        return np.stack([self._sum(k, s, True) for k in range(len(SURFACES))])

    def tabulate(self, length: float, ds: float = 0.01, start: float = 0.0) -> RoughnessTable:
        """Tabulate all surfaces on a uniform grid over [start, start + length].

        Node values and slopes are the exact sums, computed by factoring
        exp(i 2 pi n (s_b + j ds)) over blocks of nodes: per surface one real matrix
        product gives the heights and slopes of every block (instead of one cosine per
        node and component). A table is kept for the next call with the same roughness
        and grid (the runs of a sweep share it; it is read-only).

        Parameters
        ----------
        length : float
            Station range to cover [m], > 0; the last node is >= length.
        ds : float
            Node spacing [m], > 0.
        start : float
            First station [m] (negative for a run-in before the route's station 0).
        """
        length = _real(length, "length", 0.0, True)
        start = float(start)
        if not math.isfinite(start):
            raise ValueError(f"start: must be a finite station in m, got {start}")
        ds = _real(ds, "ds", 0.0, True)
        key = (self.seed, self.n_components, self.band, tuple(self._psd.items()), length,
               ds, start)
        table = _TABLES.get(key)
        if table is None:
            # one BLAS thread: on a core that another process (a sweep's other worker)
            # keeps busy, OpenBLAS's second thread spins and the table took 1.0 s where
            # one thread takes 0.31 s (2 000 components, 680 m, 21 December 2026)
            with threadpool_limits(limits=1, user_api="blas"):
                table = self._tabulate(length, ds, start)
            _TABLES.clear()  # one table kept: a sweep's runs share their roughness
            _TABLES[key] = table
        return table

    def _tabulate(self, length: float, ds: float, start: float) -> RoughnessTable:
        count = math.ceil(length / ds) + 1
        block = min(count, 512)
        blocks = -(-count // block)
        z = np.zeros((len(SURFACES), blocks * block))
        dz = np.zeros_like(z)
        n = self.n_components
        for k in range(len(SURFACES)):
            if not self._a[k].any():
                continue
            w = 2.0 * np.pi * self._n[k]
            # exp(i w j ds) of the nodes j of a block, as a real [cos; sin] (2N, block)
            inner = np.outer(w, ds * np.arange(block))
            inner = np.concatenate([np.cos(inner), np.sin(inner)])
            for b0 in range(0, blocks, _BLOCK_GROUP):
                starts = start + ds * block * np.arange(b0, min(b0 + _BLOCK_GROUP, blocks))
                phase = np.outer(starts, w) + self._psi[k]
                cr, ci = self._a[k] * np.cos(phase), self._a[k] * np.sin(phase)
                nb = starts.size
                # Re(c e) = cr cos - ci sin; the slope's c i w: Re = -w (ci cos + cr sin)
                lhs = np.empty((2 * nb, 2 * n))
                lhs[:nb, :n], lhs[:nb, n:] = cr, -ci
                lhs[nb:, :n], lhs[nb:, n:] = -w * ci, -w * cr
                out = lhs @ inner
                rows = slice(b0 * block, (b0 + nb) * block)
                z[k, rows] = out[:nb].ravel()
                dz[k, rows] = out[nb:].ravel()
        return RoughnessTable(SURFACES, start, ds, z[:, :count], dz[:, :count])

    def _index(self, surface):
        if surface not in SURFACES:
            raise ValueError(f"surface: must be one of {SURFACES}, got {surface!r}")
        return SURFACES.index(surface)

    def _sum(self, k, s, derivative):
        s = np.asarray(s, dtype=float)
        flat = s.ravel()
        out = np.zeros(flat.size)
        if not self._a[k].any():
            return out.reshape(s.shape)
        w = 2.0 * np.pi * self._n[k]
        coef = -self._a[k] * w if derivative else self._a[k]
        trig = np.sin if derivative else np.cos
        rows = max(1, _CHUNK // self.n_components)
        for i in range(0, flat.size, rows):
            phase = np.multiply.outer(flat[i:i + rows], w)
            phase += self._psi[k]
            out[i:i + rows] = trig(phase, out=phase) @ coef
        return out.reshape(s.shape)


def _band(band, name):
    """Validate a (n_min, n_max) band [cycles/m]."""
    if isinstance(band, (str, bytes)) or not hasattr(band, "__len__") or len(band) != 2:
        raise ValueError(f"{name}: must be [n_min, n_max] in cycles/m, got {band!r}")
    low = _real(band[0], f"{name}[0]", 0.0, True)
    high = _real(band[1], f"{name}[1]")
    if high <= low:
        raise ValueError(f"{name}: n_min must be < n_max, got [{low}, {high}]")
    return (low, high)


def _group(cfg, group):
    """(left, right) PSDs of one scenario group; (None, None) if smooth."""
    path = f"roughness.{group}"
    if cfg is None:
        return None, None
    if not isinstance(cfg, Mapping):
        raise ValueError(f"{path}: must be a mapping, got {cfg!r}")
    kind = cfg.get("psd")
    keys = {"none": {"psd"}, "iso8608": {"psd", "class", "level", "waviness", "left", "right"},
            "lee2005": {"psd", "alpha", "beta", "exponent"}}
    if not isinstance(kind, str) or kind.lower() not in keys:
        raise ValueError(f"{path}.psd: must be one of {tuple(keys)}, got {kind!r}")
    kind = kind.lower()
    for key in cfg:
        if key not in keys[kind]:
            raise ValueError(f"{path}.{key}: unknown field for psd {kind}, "
                             f"expected one of {sorted(keys[kind])}")
    if kind == "none":
        return None, None
    if kind == "lee2005":
        base = Lee2005.for_surface(group)
        over = {key: _real(cfg[key], f"{path}.{key}", 0.0, key != "alpha")
                for key in ("alpha", "beta", "exponent") if key in cfg}
        psd = replace(base, **over)
        return psd, psd
    if "class" in cfg and "level" in cfg:
        raise ValueError(f"{path}.level: give class or level, not both")
    waviness = _real(cfg.get("waviness", 2.0), f"{path}.waviness", 0.0, True)
    if "class" in cfg:
        try:
            level = ISO8608.from_class(cfg["class"]).level
        except ValueError as error:
            raise ValueError(f"{path}.{error}") from None
    else:
        level = _real(cfg.get("level", THESIS_LEVELS[group]), f"{path}.level", 0.0)
    left = _real(cfg.get("left", level), f"{path}.left", 0.0)
    right = _real(cfg.get("right", level), f"{path}.right", 0.0)
    return ISO8608(left, waviness), ISO8608(right, waviness)
