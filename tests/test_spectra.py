"""Spectra against signals with known frequencies, amplitudes, linewidths, noise."""
import numpy as np
import pytest

from cylimpact.analysis.spectra import (amplitude_spectrum, analysed_length, enbw_bins,
                               find_spectral_peaks, linewidth_fwhm, name_peaks,
                               noise_floor, noise_sigma_from_floor)
from naive_analysis import naive_amplitude_spectrum
from scipy.signal import get_window

DT = 1.0 / 40000.0        # s


def tone_sum(freqs, amps, phases, n):
    t = np.arange(n) * DT
    return sum(a * np.cos(2 * np.pi * f * t + p) for f, a, p in zip(freqs, amps, phases))


@pytest.mark.parametrize("window,amp_rtol", [("hann", 0.002), ("boxcar", 0.01),
                                             ("blackman", 0.03)])
def test_sinusoid_sum_frequencies_and_amplitudes(window, amp_rtol):
    rng = np.random.default_rng(5)
    n = 8000                                   # df = 5 Hz
    df = 1.0 / (n * DT)
    freqs = np.array([1981.0, 3869.0, 12745.0]) + rng.uniform(-0.5, 0.5, 3) * df
    amps = np.array([1.0, 0.6, 0.056])
    x = tone_sum(freqs, amps, rng.uniform(0, 2 * np.pi, 3), n)
    f, a = amplitude_spectrum(x, DT, window=window)
    pk = find_spectral_peaks(f, a, window=window, rel_height=0.02, max_peaks=3)
    pk = pk.sort_values("freq_hz", ignore_index=True)
    assert np.all(np.abs(pk.freq_hz - freqs) < 0.1 * df)
    np.testing.assert_allclose(pk.amplitude, amps, rtol=amp_rtol)


@pytest.mark.parametrize("window", ["hann", "boxcar", "flattop", "blackmanharris"])
def test_coherent_gain_on_bin(window):
    n = 4000
    k = 237
    x = 2.5 * np.cos(2 * np.pi * k / (n * DT) * np.arange(n) * DT + 0.7) + 3.0  # + DC offset
    f, a = amplitude_spectrum(x, DT, window=window)
    assert a[k] == pytest.approx(2.5, rel=1e-9)
    assert f[k] == pytest.approx(k / (n * DT))
    assert a[0] < 1e-9                            # mean removed


def test_matches_direct_dft():
    rng = np.random.default_rng(2)
    for n in (64, 65):
        x = rng.normal(size=n)
        for window in ("hann", "boxcar"):
            f, a = amplitude_spectrum(x, DT, window=window)
            fr, ar = naive_amplitude_spectrum(x, DT, get_window(window, n, fftbins=True))
            np.testing.assert_allclose(f, fr)
            np.testing.assert_allclose(a, ar, atol=1e-12)


def test_transient_cut_drops_leading_samples():
    n, n_cut = 6000, 2000
    t = np.arange(n) * DT
    x = np.cos(2 * np.pi * 2000.0 * t) + np.where(t < n_cut * DT, 50 * np.exp(-t * 1e3), 0)
    f, a = amplitude_spectrum(x, DT, t_cut=n_cut * DT)
    f2, a2 = amplitude_spectrum(x[n_cut:], DT)
    assert analysed_length(n, DT, n_cut * DT) == n - n_cut == 2 * (f.size - 1)
    np.testing.assert_array_equal(a, a2)


@pytest.mark.parametrize("gamma", [50.0, 300.0, 880.0])
def test_damped_sinusoid_linewidth(gamma):
    """exp(-g t) cos(2 pi f0 t): |X| ~ 1/sqrt(g^2 + dw^2), FWHM_amp = sqrt(3) g / pi Hz."""
    dt = 1e-5
    n = int(round(40.0 / gamma / dt))          # record = 40 decay times, residual e^-40
    t = np.arange(n) * dt
    f0 = 1981.3
    x = np.exp(-gamma * t) * np.cos(2 * np.pi * f0 * t)
    f, a = amplitude_spectrum(x, dt, window="boxcar")
    fwhm, df = linewidth_fwhm(f, a, f0)
    assert df == pytest.approx(1.0 / (n * dt))
    assert df < 0.1 * fwhm
    assert fwhm == pytest.approx(np.sqrt(3.0) * gamma / np.pi, rel=0.02)
    # the same routine on the power spectrum gives the classic g / pi
    fwhm_p, _ = linewidth_fwhm(f, a ** 2, f0)
    assert fwhm_p == pytest.approx(gamma / np.pi, rel=0.02)


def test_linewidth_280_hz_paper_scale():
    """A peak of the paper's width (280 Hz at f1 ~ 2 kHz) is recovered."""
    gamma = 280.0 * np.pi / np.sqrt(3.0)
    dt = 8e-7 * 10
    n = int(0.2 / dt)
    t = np.arange(n) * dt
    x = np.exp(-gamma * t) * np.sin(2 * np.pi * 2000.0 * t + 0.3)
    f, a = amplitude_spectrum(x, dt, window="boxcar")
    fwhm, df = linewidth_fwhm(f, a, 2000.0)
    assert fwhm == pytest.approx(280.0, rel=0.03)


@pytest.mark.parametrize("window", ["hann", "boxcar"])
def test_white_noise_floor(window):
    sigma = 0.37
    n = 2 ** 16
    x = np.random.default_rng(17).normal(0.0, sigma, n)
    f, a = amplitude_spectrum(x, DT, window=window)
    floor = noise_floor(f, a, f_cut_hz=2000.0)
    expected = 2 * sigma * np.sqrt(np.log(2) * enbw_bins(window, n) / n)
    assert floor == pytest.approx(expected, rel=0.03)
    assert noise_sigma_from_floor(floor, n, window) == pytest.approx(sigma, rel=0.03)


def test_enbw_values():
    assert enbw_bins("boxcar", 1000) == pytest.approx(1.0)
    assert enbw_bins("hann", 1000) == pytest.approx(1.5)


def test_noise_floor_ignores_bins_below_cut():
    f = np.linspace(0, 10, 11)
    a = np.where(f <= 4, 100.0, 1.0)
    assert noise_floor(f, a, 4.0) == 1.0
    with pytest.raises(ValueError):
        noise_floor(f, a, 20.0)


def test_peak_naming_paper_combinations():
    f1, f2 = 1981.0, 3869.0
    named = {"f1": f1, "f2": f2, "f2-f1": f2 - f1, "f1+f2": f1 + f2, "2f2": 2 * f2,
             "3f2": 3 * f2, "f1+2f2": f1 + 2 * f2, "2f1": 2 * f1}
    freqs = np.array(list(named.values()) + [12745.0])
    n = 16000                                   # df = 2.5 Hz
    x = tone_sum(freqs, np.linspace(1.0, 0.3, freqs.size), np.zeros(freqs.size), n)
    f, a = amplitude_spectrum(x, DT)
    pk = find_spectral_peaks(f, a, rel_height=0.1)
    assert len(pk) == freqs.size
    got = name_peaks(pk.freq_hz, f1, f2, tol_hz=5.0)
    assert sorted(got.name) == sorted(list(named) + [""])
    assert got.error_hz.max() < 0.5


def test_peak_naming_prefers_lowest_order():
    out = name_peaks([2000.0, 3000.0, 1001.0], 1000.0, 2000.0, tol_hz=2.0)
    assert list(out.name) == ["f2", "f1+f2", "f1"]          # 2000 is f2, not 2f1
    assert list(out.p) == [0, 1, 1] and list(out.q) == [1, 1, 0]
