"""Amplitude spectra, refined peaks, peak naming, linewidth and noise floor.

Conventions
-----------
* Single-sided amplitude spectrum, corrected for the window's coherent gain:
  ``A_k = 2 |X_k| / sum(w)`` (DC and Nyquist not doubled), so a sinusoid
  ``A cos(2 pi f t)`` on a bin reads ``A``.  Units: those of ``x``.
* Linewidth = FWHM of the *amplitude* peak |X(f)| (width where the amplitude
  falls to half its maximum).  For a damped sinusoid ``exp(-g t) cos(2 pi f0 t)``
  (t >= 0, rectangular window) this is ``sqrt(3) g / pi`` Hz; the FWHM of the
  power peak is ``g / pi`` Hz.  Always reported with the resolution 1/T.
* Noise floor = median amplitude above a cut-off frequency.  For white Gaussian
  noise of standard deviation sigma, |X_k| is Rayleigh distributed, so
  ``median(A) = 2 sigma sqrt(ln 2 * ENBW / N)`` with ENBW the window's
  equivalent noise bandwidth in bins (1 boxcar, 1.5 Hann) and N the number of
  samples analysed; i.e. sqrt(6 ln 2 / N) sigma for Hann.
"""
from __future__ import annotations

import itertools

import numpy as np
import pandas as pd


def _window(name, n):
    """Periodic (DFT-even) window of length n."""
    from scipy.signal import get_window     # here, not at import: scipy.signal costs ~1-2 s per job

    return get_window(name, n, fftbins=True)


def analysed_length(n_total, dt, t_cut=0.0):
    """Number of samples left after dropping the first ``t_cut`` seconds."""
    return n_total - int(round(t_cut / dt))


def amplitude_spectrum(x, dt, t_cut=0.0, window="hann"):
    """Single-sided amplitude spectrum of ``x`` sampled every ``dt`` s.

    The first ``t_cut`` s are dropped (transient), the mean is removed, the
    window applied.  Returns ``(freq_hz, amplitude)``; resolution 1/(N dt).
    """
    x = np.asarray(x, dtype=float)[int(round(t_cut / dt)):]
    n = x.size
    if n < 8:
        raise ValueError("fewer than 8 samples after the transient cut")
    w = _window(window, n)
    amp = np.abs(np.fft.rfft((x - x.mean()) * w)) * (2.0 / w.sum())
    amp[0] *= 0.5
    if n % 2 == 0:
        amp[-1] *= 0.5
    return np.fft.rfftfreq(n, dt), amp


def _hann_kernel(d):
    """|W(d)|/|W(0)| of the periodic Hann window, d in bins (|d| < 1)."""
    return np.sinc(d) / (1.0 - d * d)


def _refine(amp, k, window):
    """Offset (bins) and amplitude of the true peak near bin k."""
    a, b, c = amp[k - 1], amp[k], amp[k + 1]
    if window == "hann":
        # exact for an isolated sinusoid under a Hann window (bin ratio formula)
        d = 2.0 * (c - a) / (a + 2.0 * b + c) if c != a else 0.0
        return d, b / _hann_kernel(d)
    if window in ("boxcar", "rect", "rectangular", "ones"):
        # exact bin-ratio estimator for the rectangular (Dirichlet) kernel
        d = c / (b + c) if c > a else -a / (a + b)
        return d, b / abs(np.sinc(d))
    la, lb, lc = np.log(np.maximum([a, b, c], 1e-300))
    den = la - 2.0 * lb + lc
    d = 0.5 * (la - lc) / den if den != 0 else 0.0
    return d, np.exp(lb - 0.25 * (la - lc) * d)


def find_spectral_peaks(freq, amp, window="hann", rel_height=1e-3,
                        prominence_rel=None, distance_hz=None, max_peaks=None):
    """Local maxima of an amplitude spectrum with interpolated frequencies.

    Peaks must exceed ``rel_height * max(amp)`` (and optionally have a
    prominence above ``prominence_rel * max(amp)``).  Frequencies are refined
    by the exact bin-ratio estimators for ``'hann'`` and ``'boxcar'`` and by a
    parabola on log amplitude (Gaussian interpolation) otherwise; amplitudes
    are corrected for scalloping likewise.  Returns a DataFrame sorted by
    amplitude: ``freq_hz, amplitude, bin``.
    """
    freq, amp = np.asarray(freq), np.asarray(amp)
    df = freq[1] - freq[0]
    kw = {"height": rel_height * amp.max()}
    if prominence_rel is not None:
        kw["prominence"] = prominence_rel * amp.max()
    if distance_hz is not None:
        kw["distance"] = max(1, int(round(distance_hz / df)))
    from scipy.signal import find_peaks

    idx, _ = find_peaks(amp, **kw)
    idx = idx[(idx > 0) & (idx < amp.size - 1)]
    rows = [(freq[k] + d * df, a, k) for k in idx for d, a in [_refine(amp, k, window)]]
    out = pd.DataFrame(rows, columns=["freq_hz", "amplitude", "bin"])
    out = out.sort_values("amplitude", ascending=False, ignore_index=True)
    return out if max_peaks is None else out.head(max_peaks)


def _term(c, s):
    """'f1', '2f1', ... for a positive coefficient c."""
    return (str(c) if c != 1 else "") + s


def _combo_name(p, q):
    """Name of p*f1 + q*f2 (> 0), positive term first: 'f2-f1', '2f1', 'f1+2f2'."""
    pos = [_term(c, s) for c, s in ((p, "f1"), (q, "f2")) if c > 0]
    neg = [_term(-c, s) for c, s in ((p, "f1"), (q, "f2")) if c < 0]
    return "+".join(pos) + "".join("-" + t for t in neg)


def combination_table(f1, f2, max_order=4):
    """All p f1 + q f2 > 0 with 1 <= |p|+|q| <= max_order (DataFrame p,q,order,freq_hz,name)."""
    rows = []
    for p, q in itertools.product(range(-max_order, max_order + 1), repeat=2):
        order = abs(p) + abs(q)
        f = p * f1 + q * f2
        if 1 <= order <= max_order and f > 0:
            rows.append((p, q, order, f, _combo_name(p, q)))
    return pd.DataFrame(rows, columns=["p", "q", "order", "freq_hz", "name"])


def name_peaks(peak_freqs, f1, f2, tol_hz, max_order=4):
    """Name each frequency as the lowest-order combination p f1 + q f2 within ``tol_hz``.

    Ties in order go to the smallest error; unmatched peaks get ''.  Returns a
    DataFrame ``freq_hz, name, p, q, error_hz``.
    """
    combos = combination_table(f1, f2, max_order)
    rows = []
    for f in np.atleast_1d(np.asarray(peak_freqs, dtype=float)):
        err = np.abs(combos.freq_hz.to_numpy() - f)
        ok = combos[err <= tol_hz].assign(err=err[err <= tol_hz])
        if ok.empty:
            rows.append((f, "", 0, 0, np.nan))
            continue
        best = ok.sort_values(["order", "err"]).iloc[0]
        rows.append((f, best["name"], int(best.p), int(best.q), best.err))
    return pd.DataFrame(rows, columns=["freq_hz", "name", "p", "q", "error_hz"])


def _half_crossing(freq, amp, k, half, step):
    """Linearly interpolated frequency where amp falls below ``half`` from bin k."""
    j = k
    while 0 < j < amp.size - 1 and amp[j + step] > half:
        j += step
    j2 = j + step
    if not 0 <= j2 < amp.size:
        return np.nan
    return freq[j] + (half - amp[j]) / (amp[j2] - amp[j]) * (freq[j2] - freq[j])


def linewidth_fwhm(freq, amp, f_peak, smooth_bins=1):
    """FWHM (Hz) of the amplitude peak nearest ``f_peak``; returns ``(fwhm_hz, df_hz)``.

    Half maximum is taken of the *amplitude* (not power).  The peak bin is the
    local maximum nearest ``f_peak``; crossings are linearly interpolated.
    ``smooth_bins`` > 1 applies a centred moving average first (for noisy,
    single-record periodograms).  ``df_hz`` = 1/T is the resolution.
    """
    freq, amp = np.asarray(freq), np.asarray(amp, dtype=float)
    if smooth_bins > 1:
        amp = np.convolve(amp, np.ones(smooth_bins) / smooth_bins, mode="same")
    k = int(np.argmin(np.abs(freq - f_peak)))
    while 0 < k < amp.size - 1 and max(amp[k - 1], amp[k + 1]) > amp[k]:
        k += 1 if amp[k + 1] > amp[k - 1] else -1          # climb to the local maximum
    half = 0.5 * amp[k]
    fwhm = _half_crossing(freq, amp, k, half, +1) - _half_crossing(freq, amp, k, half, -1)
    return fwhm, freq[1] - freq[0]


def noise_floor(freq, amp, f_cut_hz):
    """Median amplitude above ``f_cut_hz`` (same units as the amplitude)."""
    sel = np.asarray(freq) > f_cut_hz
    if not np.any(sel):
        raise ValueError("no bins above the cut-off frequency")
    return float(np.median(np.asarray(amp)[sel]))


def enbw_bins(window, n):
    """Equivalent noise bandwidth of the window in bins: N sum(w^2)/sum(w)^2."""
    w = _window(window, n)
    return n * np.sum(w * w) / np.sum(w) ** 2


def noise_sigma_from_floor(floor, n_samples, window="hann"):
    """White-noise standard deviation implied by a median floor (see module doc)."""
    return floor / (2.0 * np.sqrt(np.log(2.0) * enbw_bins(window, n_samples) / n_samples))


def name_tolerance(resolution_hz, f1):
    """Tolerance of the peak naming: 2 frequency bins, at least 1.5 % of f1."""
    return max(2.0 * float(resolution_hz), 0.015 * float(f1))


def f1_f2(peaks: pd.DataFrame, tol_hz: float, f2_window=(1.25, 2.5), f2_min_rel=0.05):
    """(f1, f2) of one spectrum's peak table (columns freq_hz, amplitude, f1_hz).

    f1 = the largest peak between 1 and 3 kHz (the analysis stage's ``f1_hz``).
    f2 = the largest peak with 1.25 f1 < f < 2.5 f1 that is not a harmonic of f1
    (|f - 2 f1| > tol_hz) and reaches ``f2_min_rel`` of the f1 peak's amplitude:
    the "second basic frequency" of the paper, which grows out of 2 f1 and whose
    ratio f2/f1 falls from 2 towards 8/5.  NaN if none (periodic state).
    """
    f1 = float(peaks["f1_hz"].iloc[0]) if len(peaks) else float("nan")
    if not np.isfinite(f1):
        return f1, float("nan")
    lo, hi = f2_window
    a1 = float(peaks.loc[(peaks.freq_hz - f1).abs().idxmin(), "amplitude"])
    cand = peaks[(peaks.freq_hz > lo * f1) & (peaks.freq_hz < hi * f1)
                 & ((peaks.freq_hz - 2 * f1).abs() > tol_hz) & (peaks.amplitude >= f2_min_rel * a1)]
    cand = cand.sort_values("amplitude", ascending=False)
    return f1, (float(cand.freq_hz.iloc[0]) if len(cand) else float("nan"))
