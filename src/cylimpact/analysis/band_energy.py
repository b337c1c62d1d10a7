"""Band-limited RMS of a series over time: how much low-frequency oscillation is left.

Used to compare the methods' energy behaviour (the modal method discards energy at every
projection; a continuum solver moves it to fine-scale fronts): the RMS of Ue2 in a band such as
1-5 kHz, in consecutive windows, tracks the oscillation energy of the lowest modes over a run.
"""

from __future__ import annotations

import numpy as np


def band_rms_over_time(t, x, f_lo_hz: float, f_hi_hz: float, window_s: float, order: int = 4):
    """(window centres (s), RMS in each window) of x band-passed to f_lo..f_hi (Hz).

    Zero-phase Butterworth band-pass (sosfiltfilt, `order` per pass) on the uniformly sampled
    series, then the RMS over consecutive windows of `window_s` seconds (units of x).  The first
    and last half window are dropped (filter edge transients)."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    if t.ndim != 1 or t.shape != x.shape or t.size < 16:
        raise ValueError("t and x must be 1-D arrays of the same length (>= 16 samples)")
    dt = float(t[1] - t[0])
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=0.0):
        raise ValueError("the series must be uniformly sampled")
    nyq = 0.5 / dt
    if not 0.0 < f_lo_hz < f_hi_hz < nyq:
        raise ValueError(f"band {f_lo_hz}-{f_hi_hz} Hz must lie inside (0, {nyq:.6g}) Hz, the Nyquist band")
    n_win = int(round(window_s / dt))
    if n_win < 8 or n_win > t.size:
        raise ValueError(f"window_s = {window_s} s must span between 8 samples and the whole series")
    from scipy.signal import butter, sosfiltfilt     # here: scipy.signal costs ~1-2 s at import

    y = sosfiltfilt(butter(order, [f_lo_hz, f_hi_hz], btype="bandpass", fs=1.0 / dt, output="sos"), x)
    skip = n_win // 2
    n = (t.size - 2 * skip) // n_win
    if n < 1:
        raise ValueError("series too short for one window after dropping the filter edges")
    blocks = y[skip:skip + n * n_win].reshape(n, n_win)
    centres = t[skip:skip + n * n_win].reshape(n, n_win).mean(axis=1)
    return centres, np.sqrt(np.mean(blocks ** 2, axis=1))
