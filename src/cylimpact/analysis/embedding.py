"""Takens delay embedding, delay from mutual information, dimension from FNN.

``delay_embed(x, lag, m)[i] = (x[i], x[i+lag], ..., x[i+(m-1) lag])`` is a
read-only strided view of ``x`` (no copy).  The paper uses m = 3 and
tau = 0.0864 ms on U_e2(t).
"""
from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view


def tau_to_samples(tau_s, dt_s, rtol=0.05):
    """Delay in samples nearest ``tau_s`` (s) at spacing ``dt_s`` (s).

    Raises if the lag would be < 1 or if rounding changes tau by more than
    ``rtol`` (relative), so a mismatched sampling interval is noticed.
    """
    lag = int(round(tau_s / dt_s))
    if lag < 1:
        raise ValueError(f"tau = {tau_s} s is below one sample ({dt_s} s)")
    if abs(lag * dt_s - tau_s) > rtol * tau_s:
        raise ValueError(f"tau = {tau_s} s is not close to a multiple of dt = {dt_s} s")
    return lag


def samples_to_tau(lag_samples, dt_s):
    """Delay in seconds for ``lag_samples`` at spacing ``dt_s`` (s)."""
    return lag_samples * dt_s


def delay_embed(x, lag_samples, dim):
    """Read-only (N - (dim-1) lag, dim) view of the 1-D series ``x``."""
    x = np.asarray(x)
    if x.ndim != 1:
        raise ValueError("x must be 1-D")
    lag, dim = int(lag_samples), int(dim)
    if lag < 1 or dim < 1:
        raise ValueError("lag_samples and dim must be >= 1")
    span = (dim - 1) * lag + 1
    if x.size < span:
        raise ValueError(f"series of {x.size} samples too short for span {span}")
    return sliding_window_view(x, span)[:, ::lag]


def _digitize(x, n_bins):
    """Equal-width bin index (0..n_bins-1) of every sample."""
    lo, hi = np.min(x), np.max(x)
    idx = ((x - lo) / ((hi - lo) or 1.0) * n_bins).astype(np.int64)
    return np.minimum(idx, n_bins - 1)


def average_mutual_information(x, max_lag, n_bins=32):
    """AMI I(lag) in nats for lag = 0..max_lag (histogram with ``n_bins`` equal bins)."""
    b = _digitize(np.asarray(x, dtype=float), n_bins)
    ami = np.empty(max_lag + 1)
    for lag in range(max_lag + 1):
        u, v = b[: b.size - lag], b[lag:]
        pxy = np.bincount(u * n_bins + v, minlength=n_bins * n_bins) / u.size
        px = np.bincount(u, minlength=n_bins) / u.size
        py = np.bincount(v, minlength=n_bins) / u.size
        nz = pxy > 0
        pxpy = np.outer(px, py).ravel()
        ami[lag] = np.sum(pxy[nz] * np.log(pxy[nz] / pxpy[nz]))
    return ami


def first_ami_minimum(x, max_lag, n_bins=32, smooth_lags=0):
    """Lag (samples) of the first local minimum of the AMI; None if none up to max_lag.

    ``smooth_lags`` > 0 first applies a centred moving average of half-width
    ``smooth_lags`` to I(lag).  Needed for (near-)periodic signals: for a pure
    sinusoid the binned AMI is flat and jagged between T/8 and 3T/8, so the
    raw first minimum is ill-conditioned (T/10 .. 3T/10 of the true T/4).
    """
    ami = average_mutual_information(x, max_lag, n_bins)
    if smooth_lags > 0:
        w = int(smooth_lags)
        ami = np.convolve(np.pad(ami, w, mode="edge"), np.ones(2 * w + 1) / (2 * w + 1),
                          mode="valid")
    for k in range(1, max_lag):
        if ami[k] < ami[k - 1] and ami[k] <= ami[k + 1]:
            return k
    return None


def _nn_excluding(tree, pts, theiler, k_max=64):
    """Index and distance of each point's nearest neighbour with |i - j| > theiler."""
    n = pts.shape[0]
    k = min(n, 2 * theiler + 2 if theiler else 2)
    while True:
        dist, idx = tree.query(pts, k=k)
        ok = np.abs(idx - np.arange(n)[:, None]) > theiler
        found = ok.any(axis=1)
        if found.all() or k >= min(n, k_max):
            break
        k = min(n, 2 * k)
    first = np.argmax(ok, axis=1)
    rows = np.arange(n)
    return idx[rows, first], np.where(found, dist[rows, first], np.nan)


def false_nearest_fraction(x, lag_samples, max_dim=6, rtol=15.0, atol=2.0, theiler=0):
    """Kennel et al. (1992) fraction of false nearest neighbours for m = 1..max_dim.

    A neighbour (nearest in m-D, Euclidean, excluding |i-j| <= ``theiler``)
    is false when the added coordinate separates it by more than ``rtol``
    times the m-D distance, or the (m+1)-D distance exceeds ``atol`` times
    the standard deviation R_A of x.  Distances below 1e-10 R_A count as
    round-off: such a repeat is false only if the added coordinate differs by
    more than rtol * 1e-10 R_A.  Returns an array indexed by m - 1.
    """
    from scipy.spatial import cKDTree     # here: scipy.spatial costs ~0.6 s at import

    x = np.asarray(x, dtype=float)
    r_a = np.std(x)
    frac = np.empty(max_dim)
    for m in range(1, max_dim + 1):
        emb = delay_embed(x, lag_samples, m + 1)       # last column = added coordinate
        pts = np.ascontiguousarray(emb[:, :m])
        j, d = _nn_excluding(cKDTree(pts), pts, theiler)
        good = np.isfinite(d)
        dz = np.abs(emb[:, m] - emb[j, m])[good]
        dm = d[good]
        floor = 1e-10 * r_a                      # below: round-off, an exact repeat
        false = (dz > rtol * np.maximum(dm, floor)) | (np.hypot(dm, dz) > atol * r_a)
        frac[m - 1] = false.mean() if false.size else np.nan
    return frac


def fnn_embedding_dim(x, lag_samples, max_dim=6, threshold=0.01, **kw):
    """Smallest m whose FNN fraction is below ``threshold`` (None if none)."""
    frac = false_nearest_fraction(x, lag_samples, max_dim, **kw)
    below = np.flatnonzero(frac < threshold)
    return (int(below[0]) + 1 if below.size else None), frac
