"""analysis.band_energy against closed forms: the RMS of a sinusoid is A/sqrt(2)."""
from __future__ import annotations

import numpy as np
import pytest

from cylimpact.analysis.band_energy import band_rms_over_time


def test_in_band_tone_and_out_of_band_lines():
    """A 2 kHz tone decaying from A = 1 to 0.5 over the run, plus lines at 300 Hz and 12.7 kHz
    and a slow drift (outside 1-5 kHz): each window's RMS is the tone's local A/sqrt(2)."""
    dt = 9.6e-6
    t = np.arange(200_000) * dt
    amp = 1.0 - 0.5 * t / t[-1]
    x = amp * np.cos(2 * np.pi * 2000 * t) + 0.7 * np.cos(2 * np.pi * 300 * t) \
        + 0.3 * np.cos(2 * np.pi * 12700 * t) + 2.0 * t / t[-1]
    tc, rms = band_rms_over_time(t, x, 1000.0, 5000.0, 0.05)
    expect = (1.0 - 0.5 * tc / t[-1]) / np.sqrt(2)
    assert np.abs(rms - expect).max() < 5e-3


def test_white_noise_rms_follows_the_bandwidth():
    """Unit white noise through a zero-phase filter of response |H|^2 has RMS
    sqrt(int |H|^4 df / f_N) (Parseval); for the 1-5 kHz band this equivalent bandwidth is
    within 15 % of the nominal 4 kHz (3.59 kHz)."""
    from scipy.signal import butter, sosfreqz

    rng = np.random.default_rng(3)
    dt = 1e-5
    t = np.arange(400_000) * dt
    _, rms = band_rms_over_time(t, rng.standard_normal(t.size), 1000.0, 5000.0, 0.5)
    f, h = sosfreqz(butter(4, [1000.0, 5000.0], btype="bandpass", fs=1 / dt, output="sos"), 20000, fs=1 / dt)
    enbw = np.trapezoid(np.abs(h) ** 4, f)
    assert enbw == pytest.approx(4000.0, rel=0.15)
    assert np.mean(rms) == pytest.approx(np.sqrt(enbw / 50_000.0), rel=0.02)


@pytest.mark.parametrize("kw,msg", [({"f_lo_hz": 0.0}, "band"), ({"f_hi_hz": 1e6}, "band"),
                                    ({"window_s": 1e-6}, "window_s")])
def test_bad_arguments(kw, msg):
    t = np.arange(1000) * 1e-5
    args = dict(f_lo_hz=1000.0, f_hi_hz=5000.0, window_s=1e-3) | kw
    with pytest.raises(ValueError, match=msg):
        band_rms_over_time(t, np.sin(t), **args)
