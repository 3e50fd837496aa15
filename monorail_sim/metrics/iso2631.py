"""ISO 2631-1 frequency weightings W_k and W_d, and W_b of ISO 2631-4 / EN 12299.

ISO 2631-1:1997 Annex A defines each weighting as a product of analogue transfer functions
in p = j 2 pi f (the same parameters are tabulated in ISO 8041):

- band limiting, a second-order Butterworth high-pass at f1 and low-pass at f2
  (Q1 = Q2 = 1/sqrt(2)): H_h = 1 / (1 + sqrt(2) w1 / p + (w1 / p)^2),
  H_l = 1 / (1 + sqrt(2) p / w2 + (p / w2)^2);
- acceleration-velocity transition: H_t = (1 + p / w3) / (1 + p / (Q4 w4) + (p / w4)^2);
- upward step: H_s = (1 + p / (Q5 w5) + (p / w5)^2) / (1 + p / (Q6 w6) + (p / w6)^2)
  * (w5 / w6)^2 (W_d has none: f5 = f6 = infinity, H_s = 1).

W_k (vertical, seated/standing/recumbent z): f1 0.4, f2 100, f3 12.5, f4 12.5 Hz, Q4 0.63,
f5 2.37 Hz, Q5 0.91, f6 3.35 Hz, Q6 0.91. W_d (horizontal x, y): f1 0.4, f2 100, f3 2.0,
f4 2.0 Hz, Q4 0.63. W_b (vertical in railway vehicles, ISO 2631-4:2001 Table A.1, the
weighting EN 12299:2009 prescribes for z; parameters as ISO 8041's table, which gives Q4
exactly): f1 0.4, f2 100, f3 16, f4 16 Hz, Q4 0.55, f5 2.5 Hz, Q5 0.9, f6 4 Hz, Q6 0.95,
and the overall gain K = 1.024 (the other weightings have K = 1), so that
H = K H_h H_l H_t H_s.

Time domain: every factor is one second-order section, discretised by the bilinear
transform prewarped at that section's own characteristic frequency (w1 for the high-pass,
w2 for the low-pass, w4 for the transition, sqrt(w5 w6) for the step), so each corner sits
at its analogue frequency whatever the sample rate. The digital magnitude is within 0.3 % of
the analogue one up to 31.5 Hz at 1 kHz (the full model's rate); at 250 Hz (the quarter-car
rig) within 0.5 % up to 8 Hz and 5 % at 31.5 Hz, the bilinear map crowding toward Nyquist.
When f2 is at or above the Nyquist frequency (sampling below 200 Hz) the low-pass section
is left out: the sampled signal holds nothing above Nyquist to limit. The filter starts in
the steady state of the first sample, so a signal that starts at a constant level does not
ring at t = 0 (the weighting's DC gain is 0).
"""

from __future__ import annotations

import ctypes
import math
from typing import NamedTuple

import numpy as np

# ISO 2631-1:1997 Annex A (the same in ISO 8041's parameter table): f1, f2, f3, f4 [Hz], Q4,
# f5 [Hz], Q5, f6 [Hz], Q6; None where the standard gives infinity (no upward step); K the
# overall gain. W_b: ISO 8041 Table (ISO 2631-4:2001 Table A.1; EN 12299:2009 uses it for
# the vertical axis), as reproduced in the Larson Davis HVM200 manual, Table 3.1
WEIGHTINGS = {
    "Wk": {"f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63,
           "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91, "K": 1.0},
    "Wd": {"f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q4": 0.63,
           "f5": None, "Q5": None, "f6": None, "Q6": None, "K": 1.0},
    "Wb": {"f1": 0.4, "f2": 100.0, "f3": 16.0, "f4": 16.0, "Q4": 0.55,
           "f5": 2.5, "Q5": 0.9, "f6": 4.0, "Q6": 0.95, "K": 1.024},
}
# ISO 2631-1:1997 Annex A: band-limiting Butterworth sections, Q1 = Q2 = 1 / sqrt(2)
Q_BAND = 1.0 / math.sqrt(2.0)


class Section(NamedTuple):
    """One analogue second-order section of a weighting."""

    role: str  # "high_pass", "low_pass", "transition" or "step"
    b: np.ndarray  # numerator, descending powers of s [s in rad/s]
    a: np.ndarray  # denominator, descending powers of s
    w0: float  # prewarping frequency [rad/s]


def _params(name: str) -> dict:
    if name not in WEIGHTINGS:
        raise ValueError(f"weighting: must be one of {sorted(WEIGHTINGS)}, got {name!r}")
    return WEIGHTINGS[name]


def analogue_sections(name: str) -> list[Section]:
    """Second-order analogue sections of an ISO 2631-1 weighting.

    Parameters
    ----------
    name : str
        ``Wk``, ``Wd`` or ``Wb``.

    Returns
    -------
    list of Section
        High-pass, low-pass, a-v transition (carrying the gain K) and (W_k, W_b) upward step: numerator and
        denominator coefficients in descending powers of s [s in rad/s], and the
        section's prewarping frequency w0 [rad/s].
    """
    p = _params(name)
    w1, w2, w3, w4 = (2 * math.pi * p[k] for k in ("f1", "f2", "f3", "f4"))
    sections = [
        # high-pass: s^2 / (s^2 + w1/Q s + w1^2)
        Section("high_pass", np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / Q_BAND, w1 * w1]),
                w1),
        # low-pass: w2^2 / (s^2 + w2/Q s + w2^2)
        Section("low_pass", np.array([0.0, 0.0, w2 * w2]),
                np.array([1.0, w2 / Q_BAND, w2 * w2]), w2),
        # a-v transition: (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2), times w4^2 top and bottom;
        # the weighting's gain K rides on this section
        Section("transition", p["K"] * np.array([0.0, w4 * w4 / w3, w4 * w4]),
                np.array([1.0, w4 / p["Q4"], w4 * w4]), w4),
    ]
    if p["f5"] is not None:
        w5, w6 = 2 * math.pi * p["f5"], 2 * math.pi * p["f6"]
        # upward step: (s^2 + w5/Q5 s + w5^2) / (s^2 + w6/Q6 s + w6^2); the standard's
        # factor (w5/w6)^2 times the w6^2 / w5^2 of clearing the fractions is 1
        sections.append(Section("step", np.array([1.0, w5 / p["Q5"], w5 * w5]),
                                np.array([1.0, w6 / p["Q6"], w6 * w6]), math.sqrt(w5 * w6)))
    return sections


def response(name: str, frequency) -> np.ndarray:
    """Complex analogue response H(j 2 pi f) of a weighting.

    Parameters
    ----------
    name : str
        ``Wk``, ``Wd`` or ``Wb``.
    frequency : array_like
        Frequencies [Hz], > 0.

    Returns
    -------
    numpy.ndarray
        H at each frequency [-] (complex).
    """
    f = np.asarray(frequency, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequency: must be finite and > 0 Hz")
    s = 2j * math.pi * f
    h = np.ones_like(s)
    for sec in analogue_sections(name):
        h = h * np.polyval(sec.b, s) / np.polyval(sec.a, s)
    return h


def digital_sos(name: str, fs: float) -> np.ndarray:
    """Digital second-order sections of a weighting at a sample rate.

    Parameters
    ----------
    name : str
        ``Wk``, ``Wd`` or ``Wb``.
    fs : float
        Sample rate [Hz]; every section but the low-pass must lie below Nyquist.

    Returns
    -------
    numpy.ndarray
        (n, 6) sections (b0, b1, b2, 1, a1, a2): bilinear transform of each
        analogue section prewarped at its own frequency; the low-pass is left out when
        f2 >= fs / 2.
    """
    fs = float(fs)
    if not math.isfinite(fs) or fs <= 0:
        raise ValueError(f"fs: must be a finite sample rate > 0 Hz, got {fs}")
    rows = []
    for sec in analogue_sections(name):
        half_angle = sec.w0 / (2.0 * fs)
        if half_angle >= math.pi / 2:
            if sec.role == "low_pass":  # nothing to limit above Nyquist
                continue
            raise ValueError(f"fs: {fs} Hz is too low for weighting {name} (its {sec.role} "
                             f"at {sec.w0 / (2 * math.pi):.3g} Hz is above Nyquist)")
        # bilinear s = K (z - 1)/(z + 1) with K = w0 / tan(w0 T / 2); scipy uses K = 2 fs'
        k = sec.w0 / math.tan(half_angle)
        bz, az = _bilinear(sec.b, sec.a, k)
        rows.append(np.concatenate([bz, az]) / az[0])
    return np.array(rows)


def _bilinear(b: np.ndarray, a: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """The digital filter of an analogue one (coefficients in descending powers of s)
    by s = k (z - 1) / (z + 1): numerator and denominator in descending powers of z, the
    denominator's first coefficient 1 (:func:`scipy.signal.bilinear` with fs = k / 2)."""
    order = max(len(a), len(b)) - 1

    def substitute(c: np.ndarray) -> np.ndarray:
        out = np.zeros(order + 1)
        for power, coef in enumerate(np.asarray(c, dtype=float)[::-1]):  # coef s^power
            out += coef * k**power * np.polymul(_power([1.0, -1.0], power),
                                                _power([1.0, 1.0], order - power))
        return out

    bz, az = substitute(b), substitute(a)
    return bz / az[0], az / az[0]


def _power(poly, n: int) -> np.ndarray:
    out = np.array([1.0])
    for _ in range(n):
        out = np.polymul(out, poly)
    return out


def _steady_states(sos: np.ndarray) -> np.ndarray:
    """(n, 2) initial states of the sections for a unit step held since ever
    (:func:`scipy.signal.sosfilt_zi`)."""
    zi = np.empty((sos.shape[0], 2))
    scale = 1.0
    for s, (b0, b1, b2, _, a1, a2) in enumerate(sos):
        # transposed direct form II at rest: z0 = b1 - a1 y + z1, z1 = b2 - a2 y, y = sum b /
        # sum a for a unit input
        y = (b0 + b1 + b2) / (1.0 + a1 + a2)
        z1 = b2 - a2 * y
        zi[s] = (b1 - a1 * y + z1, z1)
        zi[s] *= scale
        scale *= y
    return zi


def _sosfilt(sos: np.ndarray, x: np.ndarray, zi: np.ndarray) -> np.ndarray:
    """x through the sections from the states zi (the compiled loop of the plugins'
    library, ``plugins/src/filters.cc``)."""
    from monorail_plugins import load

    f = load().monorail_sosfilt
    p = ctypes.c_void_p
    f.argtypes, f.restype = [ctypes.c_int, p, ctypes.c_int, p, p], None
    sos = np.ascontiguousarray(sos, dtype=float)
    y = np.array(x, dtype=float, order="C")
    z = np.array(zi, dtype=float, order="C")
    f(sos.shape[0], sos.ctypes.data, y.size, y.ctypes.data, z.ctypes.data)
    return y


def weight(values, fs: float, name: str) -> np.ndarray:
    """Frequency-weighted acceleration a_w(t).

    Parameters
    ----------
    values : array_like
        (N,) acceleration samples, uniform in time [m/s^2].
    fs : float
        Sample rate [Hz].
    name : str
        ``Wk``, ``Wd`` or ``Wb``.

    Returns
    -------
    numpy.ndarray
        (N,) weighted acceleration [m/s^2]; the filter starts in the steady state of the
        first sample.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"values: must be a non-empty 1-D array, got shape {x.shape}")
    sos = digital_sos(name, fs)
    return _sosfilt(sos, x, _steady_states(sos) * x[0])
