"""Statistics of the metrics: RMS, PTP, peaks, integrals.

Every statistic takes the whole signal and a boolean mask of the samples to use (the route
region, see :mod:`monorail_sim.metrics.regions`); a statistic of non-finite samples is
returned as None (JSON ``null``) by :func:`as_float`.
"""

from __future__ import annotations

import math

import numpy as np

# estimate: sample times within 1e-6 of the median step count as uniform (float noise of a
# time grid t = k dt is ~1e-16 relative; a logged grid with dropped samples is not uniform)
UNIFORM_TOL = 1e-6
# estimate: quintic Savitzky-Golay over 0.05 s: the second derivative is within 1 % of the
# exact one up to 10 Hz, -3.6 % at 15 Hz, -10 % at 20 Hz, and below 2 % of it above 50 Hz
DERIVATIVE_WINDOW = 0.05
DERIVATIVE_ORDER = 5
# ISO 2631-1:1997 Sec. 6.3.1: running RMS integration time tau = 1 s (Fig. 4.7's 1 s values)
RUNNING_TAU = 1.0


def as_float(value) -> float | None:
    """A plain float, or None when the value is not finite."""
    value = float(value)
    return value if math.isfinite(value) else None


def _masked(values, mask) -> np.ndarray:
    x = np.asarray(values, dtype=float)
    if mask is None:
        return x
    m = np.asarray(mask, dtype=bool)
    if m.shape != x.shape:
        raise ValueError(f"mask: shape {m.shape} does not match the signal's {x.shape}")
    return x[m]


def _nonempty(x: np.ndarray) -> np.ndarray:
    if x.size == 0:
        raise ValueError("no samples to evaluate (empty signal or region)")
    return x


def rms(values, mask=None) -> float:
    """RMS sqrt(mean(x^2)) of the masked samples (eq. 4.11)."""
    x = _nonempty(_masked(values, mask))
    return float(np.sqrt(np.mean(x * x)))


def ptp(values, mask=None) -> float:
    """Peak to peak: global max minus global min (Table 4.1)."""
    x = _nonempty(_masked(values, mask))
    return float(np.max(x) - np.min(x))


def peak(values, mask=None) -> float:
    """Largest magnitude max |x| of the masked samples."""
    x = _nonempty(_masked(values, mask))
    return float(np.max(np.abs(x)))


def minimum(values, mask=None) -> float:
    """Smallest masked sample."""
    return float(np.min(_nonempty(_masked(values, mask))))


def maximum(values, mask=None) -> float:
    """Largest masked sample."""
    return float(np.max(_nonempty(_masked(values, mask))))


def std(values, mask=None) -> float:
    """Population standard deviation of the masked samples."""
    return float(np.std(_nonempty(_masked(values, mask))))


def mean(values, mask=None) -> float:
    """Mean of the masked samples."""
    return float(np.mean(_nonempty(_masked(values, mask))))


def sample_period(time) -> float:
    """Median sample spacing [s] of a time vector [s]."""
    t = np.asarray(time, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"time: needs at least two samples, got shape {t.shape}")
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        raise ValueError(f"time: must increase, median step {dt} s")
    return dt


def uniform_rate(time) -> float:
    """Sample rate [Hz] of a uniform time vector [s]; else raise."""
    dt = sample_period(time)
    steps = np.diff(np.asarray(time, dtype=float))
    worst = float(np.max(np.abs(steps - dt)))
    if worst > UNIFORM_TOL * dt:
        raise ValueError(f"time: filters need uniform sampling; steps depart from the "
                         f"median {dt} s by up to {worst} s")
    return 1.0 / dt


def duration(time, mask) -> float:
    """Masked sample count times the sample period [s]."""
    return float(np.count_nonzero(mask)) * sample_period(time)


def integrate(time, values, mask=None) -> float:
    """Trapezoidal integral over intervals with both ends masked.

    Parameters
    ----------
    time : array_like
        (N,) sample times [s].
    values : array_like
        (N,) integrand, e.g. power [W].
    mask : array_like of bool, optional
        (N,) samples to use; an interval counts when both its ends are in the mask.

    Returns
    -------
    float
        The integral, e.g. energy [J].
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(values, dtype=float)
    m = np.ones(t.shape, bool) if mask is None else np.asarray(mask, bool)
    _nonempty(t[m])
    both = m[1:] & m[:-1]
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t) * both))


def second_derivative(values, fs: float) -> np.ndarray:
    """Smoothed second time derivative of a uniformly sampled signal.

    Parameters
    ----------
    values : array_like
        (N,) samples, e.g. an angle [rad].
    fs : float
        Sample rate [Hz].

    Returns
    -------
    numpy.ndarray
        (N,) second derivative, e.g. [rad/s^2]: quintic Savitzky-Golay over
        ``DERIVATIVE_WINDOW`` (ends by a polynomial fit to the first and last window).
    """
    x = np.asarray(values, dtype=float)
    window = int(round(DERIVATIVE_WINDOW * fs)) | 1
    window = max(window, (DERIVATIVE_ORDER + 2) | 1)  # odd, above the order
    if x.size < window:
        raise ValueError(f"signal: {x.size} samples are fewer than the {window}-sample "
                         f"({DERIVATIVE_WINDOW} s) differentiation window")
    return _savgol_second_derivative(x, window, DERIVATIVE_ORDER, 1.0 / fs)


def _savgol_second_derivative(x: np.ndarray, window: int, order: int,
                              delta: float) -> np.ndarray:
    """Savitzky-Golay second derivative, odd ``window``, polynomial ``order``, sample
    spacing ``delta``: the least-squares convolution inside, the ends from a polynomial fit
    to the first and last window (:func:`scipy.signal.savgol_filter`, ``mode="interp"``)."""
    half = window // 2
    t = np.arange(half, -half - 1, -1, dtype=float)  # the kernel's offsets, reversed
    rhs = np.zeros(order + 1)
    rhs[2] = 2.0 / delta**2  # 2! / delta^2: the second derivative of the fit at its centre
    coeffs = np.linalg.lstsq(t ** np.arange(order + 1)[:, None], rhs, rcond=None)[0]
    y = np.convolve(x, coeffs, mode="same")
    at = np.arange(window, dtype=float)
    for start, ends in ((0, range(0, half)), (x.size - window, range(x.size - half, x.size))):
        fit = np.polyder(np.polyfit(at, x[start:start + window], order), 2)
        y[ends.start:ends.stop] = np.polyval(fit, np.arange(ends.start, ends.stop) - start) \
            / delta**2
    return y


def running_rms(values, fs: float, tau: float = RUNNING_TAU) -> np.ndarray:
    """Running RMS over the last tau (ISO 2631-1 eq. 2).

    Linear integration, as the standard's running RMS.

    Parameters
    ----------
    values : array_like
        (N,) weighted acceleration [m/s^2], uniform in time.
    fs : float
        Sample rate [Hz].
    tau : float
        Integration time [s], > 0.

    Returns
    -------
    numpy.ndarray
        (N,) a_w(t0) = sqrt(mean of a_w^2 over the samples of (t0 - tau, t0]); before
        tau has elapsed, over the samples so far.
    """
    if not (math.isfinite(tau) and tau > 0):
        raise ValueError(f"tau: must be > 0 s, got {tau}")
    x = np.asarray(values, dtype=float)
    n = max(1, int(round(tau * fs)))
    c = np.concatenate(([0.0], np.cumsum(x * x)))
    k = np.arange(1, x.size + 1)
    lo = np.maximum(k - n, 0)
    return np.sqrt(np.maximum(c[k] - c[lo], 0.0) / (k - lo))


def block_rms(time, values, block: float = RUNNING_TAU) -> tuple[np.ndarray, np.ndarray]:
    """RMS over consecutive blocks from the first sample.

    Parameters
    ----------
    time : array_like
        (N,) sample times [s].
    values : array_like
        (N,) weighted acceleration [m/s^2].
    block : float
        Block length [s], > 0.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Start time of each block [s] and its RMS [m/s^2]; a last, shorter block is kept.
    """
    if not (math.isfinite(block) and block > 0):
        raise ValueError(f"block: must be > 0 s, got {block}")
    t = np.asarray(time, dtype=float)
    x = np.asarray(values, dtype=float)
    if t.size == 0:
        return np.zeros(0), np.zeros(0)
    # estimate: 1e-9 s absorbs float noise in t - t0 at block boundaries
    index = np.floor((t - t[0]) / block + 1e-9).astype(int)
    count = np.bincount(index)
    total = np.bincount(index, weights=x * x)
    keep = count > 0
    starts = t[0] + block * np.arange(count.size)
    return starts[keep], np.sqrt(total[keep] / count[keep])
