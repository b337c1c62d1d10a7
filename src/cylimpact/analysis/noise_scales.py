"""The broadband level of a series and the box sizes it spoils for box counting.

Box counting is biased by small broadband components (measurement noise, or any
high-dimensional part of small amplitude) at first order in sigma/eps: points
within ~sigma of a box face are shared between boxes, which adds information.
Measured on the test torus (docs/methods/analysis-decisions.md, "Noise bound"):
the local slope rises by ~0.02 at sigma/eps = 1/22 and by 0.06-0.12 at 1/10, at
noise levels 0.25-4 %.  So box sides below ``factor`` x sigma are not admissible
for D1 (default factor 22: bias <= 0.025, a quarter of the plateau band).

sigma is the white-equivalent standard deviation of the series: the median
amplitude of its spectrum between ``f_lo_hz`` and the pass-band edge, inverted
with the Rayleigh median (`spectra.noise_sigma_from_floor`).  The median ignores
the few spectral lines in the band; a continuous (broadband) spectrum counts as
noise here, which is what box counting sees at scales below its amplitude.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from cylimpact.analysis.dimension import DimensionResult, with_admissible
from cylimpact.analysis.spectra import amplitude_spectrum, noise_sigma_from_floor

NOISE_SCALE_FACTOR = 22.0
MIN_NOISE_BINS = 16        # least spectral bins in the noise band


def noise_band(n: int, dt_s: float, f_lo_hz: float, f_hi_hz: float | None = None):
    """Mask of the rfft bins of n samples (every dt_s s) in (f_lo_hz, f_hi_hz] (default: Nyquist)."""
    freq = np.fft.rfftfreq(n, dt_s)
    hi = freq[-1] if f_hi_hz is None else min(float(f_hi_hz), freq[-1])
    return (freq > f_lo_hz) & (freq <= hi)


def broadband_sigma(x, dt_s: float, f_lo_hz: float, f_hi_hz: float | None = None, window: str = "hann") -> float:
    """White-equivalent noise standard deviation of series ``x`` (its units) sampled every dt_s (s):
    from the median amplitude between f_lo_hz and f_hi_hz (default: Nyquist)."""
    n = np.asarray(x).size
    sel = noise_band(n, dt_s, f_lo_hz, f_hi_hz)
    if sel.sum() < MIN_NOISE_BINS:
        raise ValueError(f"noise band from {f_lo_hz:g} Hz holds {int(sel.sum())} spectral bins; "
                         f"need >= {MIN_NOISE_BINS}")
    _, amp = amplitude_spectrum(x, dt_s, window=window)
    return float(noise_sigma_from_floor(np.median(amp[sel]), n, window))


def noise_bound(d1: DimensionResult, sigma: float, factor: float = NOISE_SCALE_FACTOR, tol: float = 0.1,
                min_decades: float = 0.5) -> tuple[DimensionResult, float]:
    """D1 with box sides below factor x sigma (sigma in the points' units) made inadmissible.

    Returns (result, eps_min) with eps_min = factor sigma / L (fraction of L).  The plateau is
    found again on the remaining scales; with none, the reason names the bound.  sigma NaN
    (not measured) applies no bound and gives eps_min NaN.
    """
    if not (factor >= 0 and (np.isnan(sigma) or sigma >= 0)):
        raise ValueError(f"sigma and factor must be >= 0 (sigma may be NaN), got {sigma!r}, {factor!r}")
    eps_min = float("nan") if np.isnan(sigma) else factor * sigma / d1.length
    ok = d1.ok if np.isnan(eps_min) else d1.ok & (d1.scale >= eps_min)
    out = d1
    if not np.array_equal(ok, d1.ok):
        out = with_admissible(d1, ok, tol, min_decades)
        if not out.plateau.found:
            why = f"{out.plateau.reason} above the noise bound eps >= {eps_min:.3g} L ({factor:g} x the broadband sigma)"
            out = replace(out, plateau=replace(out.plateau, reason=why))
    return replace(out, extra={**out.extra, "eps_min_noise": eps_min}), eps_min
