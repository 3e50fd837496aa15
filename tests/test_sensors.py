"""Sensor noise: the shape of thesis eq. 3.6, reproducible from the seed."""

from __future__ import annotations

import numpy as np
from scipy import signal

from monorail_sim.control.sensors import STROKE_SCALE, Sensors


def _noise(seed, n=2**16, dt=1e-3, kind="thesis_eq3_6"):
    s = Sensors(1, 1, dt, kind, seed)
    zero3, zero1 = np.zeros((1, 3)), np.zeros(1)
    rows = [s.sample(0.0, zero3, zero1, zero1) for _ in range(n)]
    return np.array([r.accel[0, 0] for r in rows]), np.array([r.stroke[0] for r in rows])


def test_noise_spectrum_follows_eq_3_6():
    dt = 1e-3
    acc, stroke = _noise(3, dt=dt)
    f, pxx = signal.welch(acc, fs=1 / dt, nperseg=4096)
    # unit white noise of variance 1 per sample has one-sided PSD 2 dt; shaped by |w_n|^2
    w, h = signal.freqs([1e-2, 1e-3], [0.1, 1.0], worN=2 * np.pi * f)
    expected = 2 * dt * np.abs(h) ** 2
    for lo, hi in ((1.0, 5.0), (50.0, 200.0)):  # across the 1.6 Hz corner and above it
        band = (f >= lo) & (f <= hi)
        ratio = np.mean(pxx[band]) / np.mean(expected[band])
        assert 0.7 < ratio < 1.4, (lo, hi, ratio)
    # high-frequency level 0.1, low-frequency 1e-3 (eq. 3.6's two asymptotes)
    assert 0.08 < np.std(acc) < 0.12
    np.testing.assert_allclose(np.std(stroke) / np.std(acc), STROKE_SCALE, rtol=0.1)


def test_noise_is_reproducible_and_off_means_exact():
    a1, _ = _noise(5, n=1000)
    a2, _ = _noise(5, n=1000)
    a3, _ = _noise(6, n=1000)
    assert np.array_equal(a1, a2) and not np.array_equal(a1, a3)
    a0, s0 = _noise(5, n=100, kind="none")
    assert not a0.any() and not s0.any()
