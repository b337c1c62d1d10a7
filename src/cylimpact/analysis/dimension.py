"""Information dimension D1 (box counting) and correlation dimension D2 (correlation sum).

Length unit.  L = largest coordinate range of the points analysed (the settled
part of a run, never its transient); every scale is a fraction of L.

D1.  Box sides eps_k = eps_max 2^(-k/steps_per_octave) (fractions of L).  For
each eps and each of ``n_offsets`` seeded uniform random grid offsets, the
occupancies n_i are counted (numba hash table on packed integer cell
coordinates) and the information
``I = ln N - (1/N) sum_i n_i G(n_i)``, ``G(n) = psi(n) + (-1)^n / (n (n + 1))``
(Grassberger 1988; ``estimator='plugin'`` gives -sum p ln p) is averaged over the
offsets.  A scale is admissible when the mean occupancy N / n_boxes >=
``min_occupancy``.  D1 is the plateau of dI/dln(1/eps) (`scaling.find_plateau`).

D2.  ``C(r)`` = fraction of pairs (i, j), i a reference point, j any point with
|i - j| > ``theiler`` samples (no self-pairs, no temporal neighbours), with
distance <= r (Euclidean).  References: ``n_ref`` evenly spaced indices.
Computed with scipy's dual-tree ``cKDTree.count_neighbors`` on all pairs of
(references, all points), minus the excluded pairs counted directly.  A radius is
admissible when it has at least ``min_pairs`` pairs and C(r) <= ``c_max``.  D2 is
the plateau of d ln C / d ln r.

nolds cross-check.  nolds.corr_dim (0.6.2 and upstream HEAD) counts
``dists <= r`` over the full N x N matrix including its N zero diagonal entries
and divides by N (N - 1), so ``C_nolds(r) = C(r) + 1/(N - 1)``: a floor that
dominates at small r (C(r) -> 1/(N-1), local slope -> 0).  ``nolds_correlation_sum``
subtracts it in the open and fits over the primary plateau.  nolds gets M random
vectors of the analysed set: not a contiguous block, nor evenly spaced ones (both
are, on a quasi-periodic orbit, low-discrepancy Kronecker sequences with too few
close pairs below their spacing ~ M^(-1/2)).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numba import njit
from scipy.spatial import cKDTree
from scipy.special import digamma

from cylimpact import numba_cache  # noqa: F401  (cache directory keyed by the kernels' source, before any @njit)
from cylimpact.analysis.scaling import Plateau, chord_slope, find_plateau, local_slopes

_MIX = np.uint64(0x9E3779B97F4A7C15)


def to_unit_cube(points):
    """(u, lo, L): points shifted by their minimum and divided by L, the largest coordinate range."""
    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[0] < 2:
        raise ValueError("points must be an (N >= 2, d) array")
    if not np.all(np.isfinite(x)):
        raise ValueError("points contain NaN or inf")
    lo = x.min(axis=0)
    length = float(np.max(x.max(axis=0) - lo))
    if length == 0:
        raise ValueError("all points coincide")
    return np.ascontiguousarray((x - lo) / length), lo, length


def grassberger_terms(n_max):
    """G(n) = psi(n) + (-1)^n / (n (n+1)) for n = 0..n_max (G(0) unused, set 0)."""
    n = np.arange(1, n_max + 1, dtype=float)
    g = np.zeros(n_max + 1)
    g[1:] = digamma(n) + (-1.0) ** n / (n * (n + 1.0))
    return g


def information_from_occupancies(occ, estimator="grassberger"):
    """I in nats from box occupancies: 'plugin' (-sum p ln p) or 'grassberger' (1988)."""
    occ = np.asarray(occ, dtype=np.int64)
    n = occ.sum()
    if estimator == "plugin":
        p = occ / n
        return float(-np.sum(p * np.log(p)))
    if estimator == "grassberger":
        return float(np.log(n) - np.sum(occ * grassberger_terms(int(occ.max()))[occ]) / n)
    raise ValueError(f"estimator must be 'grassberger' or 'plugin', not {estimator!r}")


@njit(cache=True, nogil=True)
def _count_boxes(u, inv_eps, off, n_cells, keys, cnt, cap, used):
    """Fill a linear-probing hash table (first ``cap`` slots of keys/cnt, all keys -1 on entry)
    with the packed cell keys of u; returns the number of occupied slots (listed in ``used``),
    or -1 (table reset) if they would exceed cap / 2."""
    n, d = u.shape
    mask = np.uint64(cap - 1)
    shift = np.uint64(64 - int(np.log2(cap)))
    n_used = 0
    for i in range(n):
        k = 0
        for j in range(d):
            k = k * n_cells + int(u[i, j] * inv_eps + off[j])
        h = (np.uint64(k) * _MIX) >> shift
        while True:
            if keys[h] == k:
                cnt[h] += 1
                break
            if keys[h] == -1:
                keys[h] = k
                cnt[h] = 1
                used[n_used] = h
                n_used += 1
                break
            h = (h + np.uint64(1)) & mask
        if 2 * n_used > cap:
            for m in range(n_used):
                keys[used[m]] = -1
            return -1
    return n_used


@njit(cache=True, nogil=True)
def _collect(keys, cnt, used, n_used):
    """Occupancies of the used slots; resets them for the next count."""
    occ = np.empty(n_used, np.int64)
    for m in range(n_used):
        occ[m] = cnt[used[m]]
        keys[used[m]] = -1
    return occ


class BoxCounter:
    """Box occupancies of one point set u in [0,1]^d for any box side and grid offset.

    One hash table (2N slots, allocated once) is reused; each count uses only as many
    slots as it needs (grown by 4x when half full), so coarse boxes stay in cache."""

    def __init__(self, u):
        self.u = np.ascontiguousarray(u, dtype=float)
        n = self.u.shape[0]
        self.cap_max = 1 << max(4, int(np.ceil(np.log2(2 * n + 1))))
        self.keys = np.full(self.cap_max, -1, np.int64)
        self.cnt = np.zeros(self.cap_max, np.int64)
        self.used = np.empty(n + 1, np.int64)
        self.hint = 16

    def occupancies(self, eps, off):
        """Occupancies of the grid of side ``eps`` (fraction of the unit) shifted by ``off`` (cells)."""
        d = self.u.shape[1]
        n_cells = int(np.floor(1.0 / eps)) + 2
        if d * np.log2(n_cells) > 62:
            raise ValueError(f"eps = {eps:g} too small for packed keys in {d} dimensions")
        cap = min(self.cap_max, max(16, self.hint))
        while True:
            n_used = _count_boxes(self.u, 1.0 / eps, np.asarray(off, float), n_cells, self.keys, self.cnt, cap,
                                  self.used)
            if n_used >= 0:
                break
            cap = min(self.cap_max, 4 * cap)
        self.hint = 1 << int(np.ceil(np.log2(4 * n_used + 1)))
        return _collect(self.keys, self.cnt, self.used, n_used)


def box_occupancies(u, eps, off):
    """Occupancies of the grid of side ``eps`` shifted by ``off`` (cells) over u in [0,1]^d."""
    return BoxCounter(u).occupancies(eps, off)


@dataclass(frozen=True)
class DimensionResult:
    """A dimension estimate with its curve.

    kind: 'D1' or 'D2'; value, err: plateau value and half-width (NaN if none);
    plateau: the `Plateau`; scale: box sides eps or radii r (fractions of L, decreasing);
    x = ln(1/scale); y: I (nats) or -ln C; slope: local slopes (len - 1); ok: admissible
    scales; counts: mean boxes per scale (D1) or pair counts (D2); length: L (units of
    the points); n_points: N; extra: estimator details (offset spread, references, ...).
    """

    kind: str
    value: float
    err: float
    plateau: Plateau
    scale: np.ndarray
    x: np.ndarray
    y: np.ndarray
    slope: np.ndarray
    ok: np.ndarray
    counts: np.ndarray
    length: float
    n_points: int
    extra: dict

    @property
    def reason(self) -> str:
        return self.plateau.reason


def box_scales(eps_max=0.5, eps_min=1e-4, steps_per_octave=4):
    """Box sides eps_max 2^(-k/steps_per_octave) down to eps_min (fractions of L)."""
    if not 0 < eps_min < eps_max:
        raise ValueError("need 0 < eps_min < eps_max")
    k = np.arange(int(np.floor(np.log2(eps_max / eps_min) * steps_per_octave)) + 1)
    return eps_max * 2.0 ** (-k / steps_per_octave)


def box_information_curve(points, scales=None, n_offsets=8, estimator="grassberger", seed=0,
                          stop_fraction=0.5):
    """I(eps) (nats) per offset and mean box count, until boxes > stop_fraction * N.

    Returns (eps, info (n_eps, n_offsets), n_boxes (mean), L).
    """
    if n_offsets < 1:
        raise ValueError("n_offsets must be >= 1")
    u, _, length = to_unit_cube(points)
    n, d = u.shape
    scales = box_scales() if scales is None else np.asarray(scales, float)
    offs = np.random.default_rng(seed).uniform(size=(n_offsets, d))
    g = grassberger_terms(n) if estimator == "grassberger" else None
    if estimator not in ("grassberger", "plugin"):
        raise ValueError(f"estimator must be 'grassberger' or 'plugin', not {estimator!r}")
    counter = BoxCounter(u)
    info, nb = [], []
    for eps in scales:
        row, boxes = [], []
        for off in offs:
            occ = counter.occupancies(eps, off)
            row.append(np.log(n) - np.sum(occ * g[occ]) / n if g is not None
                       else information_from_occupancies(occ, "plugin"))
            boxes.append(occ.size)
        info.append(row)
        nb.append(np.mean(boxes))
        if nb[-1] > stop_fraction * n:
            break
    k = len(info)
    return scales[:k], np.array(info), np.array(nb), length


def information_dimension(points, n_offsets=8, min_occupancy=5.0, tol=0.1, min_decades=0.5,
                          scales=None, estimator="grassberger", seed=0) -> DimensionResult:
    """D1 of an (N, d) point set: plateau of dI/dln(1/eps) (module docstring)."""
    n = np.asarray(points).shape[0]
    eps, info, nb, length = box_information_curve(points, scales, n_offsets, estimator, seed)
    x, y = np.log(1.0 / eps), info.mean(axis=1)
    ok = n / nb >= min_occupancy
    pl, spread = _plateau_and_spread(x, y, info, ok, tol, min_decades)
    return DimensionResult("D1", pl.value, pl.err, pl, eps, x, y, local_slopes(x, y), ok, nb, length, n,
                           {"n_offsets": n_offsets, "offset_sem": spread, "min_occupancy": min_occupancy,
                            "estimator": estimator, "info_per_offset": info})


def _plateau_and_spread(x, y, info, ok, tol, min_decades):
    """The plateau of I(eps) on the admissible scales, and the standard error of its chord slope
    over the grid offsets (info: (n_eps, n_offsets); NaN with one offset or no plateau)."""
    pl = find_plateau(x, y, ok, tol, min_decades)
    spread = np.nan
    if pl.found and info.shape[1] > 1:
        per = (info[pl.i1] - info[pl.i0]) / (x[pl.i1] - x[pl.i0])
        spread = float(np.std(per, ddof=1) / np.sqrt(info.shape[1]))
    return pl, spread


def with_admissible(d1: DimensionResult, ok, tol=0.1, min_decades=0.5) -> DimensionResult:
    """D1 with its plateau found again on the scales marked ``ok`` (fewer than `information_dimension`
    admitted, e.g. after a noise bound)."""
    ok = np.asarray(ok, bool)
    pl, spread = _plateau_and_spread(d1.x, d1.y, d1.extra["info_per_offset"], ok, tol, min_decades)
    return replace(d1, value=pl.value, err=pl.err, plateau=pl, ok=ok, extra={**d1.extra, "offset_sem": spread})


def radius_scales(r_max=0.25, r_min=1e-4, steps_per_octave=4):
    """Radii r_max 2^(-k/steps_per_octave) down to r_min (fractions of L)."""
    return box_scales(r_max, r_min, steps_per_octave)


def reference_indices(n, n_ref):
    """``n_ref`` evenly spaced indices of 0..n-1 (all of them if n_ref >= n)."""
    if n_ref < 1:
        raise ValueError("n_ref must be >= 1")
    return np.unique(np.linspace(0, n - 1, min(n, int(n_ref))).round().astype(np.int64))


def _excluded_counts(x, refs, theiler, radii):
    """Pairs (ref i, j) with |i - j| <= theiler (self included) and distance <= r, per r."""
    n = x.shape[0]
    lags = np.arange(-theiler, theiler + 1)
    j = refs[:, None] + lags[None, :]
    valid = (j >= 0) & (j < n)
    jj = np.clip(j, 0, n - 1)
    dist = np.sqrt(((x[jj] - x[refs][:, None, :]) ** 2).sum(axis=2))
    dist = np.where(valid, dist, np.inf).ravel()
    dist.sort()
    return np.searchsorted(dist, radii, side="right"), int(valid.sum())


def correlation_sum(points, radii, n_ref=4000, theiler=0, leafsize=32):
    """C(r) without self-pairs and temporal neighbours (module docstring).

    points: (N, d) in time order; radii: absolute (units of the points).
    Returns (C, n_pairs) per radius; n_pairs = admissible pairs within r.
    """
    x = np.ascontiguousarray(points, dtype=float)
    if theiler < 0:
        raise ValueError("theiler must be >= 0 samples")
    radii = np.asarray(radii, float)
    refs = reference_indices(x.shape[0], n_ref)
    total = cKDTree(x[refs], leafsize=leafsize).count_neighbors(cKDTree(x, leafsize=leafsize), radii)
    excl, n_excl = _excluded_counts(x, refs, int(theiler), radii)
    pairs = np.asarray(total, np.int64) - excl
    return pairs / float(refs.size * x.shape[0] - n_excl), pairs


def correlation_dimension(points, n_ref=4000, theiler=0, min_pairs=2000, c_max=0.05, tol=0.1,
                          min_decades=0.5, scales=None) -> DimensionResult:
    """D2 of (N, d) points in time order: plateau of d ln C / d ln r (module docstring)."""
    _, _, length = to_unit_cube(points)
    n = np.asarray(points).shape[0]
    r = radius_scales() if scales is None else np.asarray(scales, float)
    c, pairs = correlation_sum(points, r * length, n_ref, theiler)
    with np.errstate(divide="ignore", invalid="ignore"):
        y = -np.log(c)
        slope = local_slopes(np.log(1.0 / r), y)
    ok = (pairs >= min_pairs) & (c <= c_max)
    x = np.log(1.0 / r)
    pl = find_plateau(x, y, ok, tol, min_decades)
    return DimensionResult("D2", pl.value, pl.err, pl, r, x, y, slope, ok,
                           pairs.astype(float), length, n,
                           {"n_ref": int(min(n, n_ref)), "theiler": int(theiler), "min_pairs": min_pairs,
                            "c_max": c_max})


def random_subset(n, m, seed=0):
    """``m`` distinct indices of 0..n-1 drawn uniformly (seeded), in increasing order."""
    return np.sort(np.random.default_rng(seed).choice(n, size=min(n, int(m)), replace=False))


def nolds_correlation_sum(points, radii, max_points=3000, seed=0):
    """nolds.corr_dim's C(r) (debug_data) on ``max_points`` random rows of ``points``.

    The chosen vectors are handed to nolds exactly: the series is their coordinates
    stacked column by column and the lag is their number M, so nolds' delay embedding
    returns precisely those M rows.  radii absolute.  nolds builds an M x M float64
    matrix (72 MB at M = 3000).  Returns (C_raw, C_corrected, M) with
    C_corrected = C_raw - 1/(M - 1), the self-match floor removed (NaN where <= 0).
    """
    import nolds

    x = np.asarray(points, dtype=float)
    sub = x[random_subset(x.shape[0], max_points, seed)]
    m, d = sub.shape
    _, (_, log_c, _) = nolds.corr_dim(sub.T.ravel(), d, lag=m, rvals=list(np.asarray(radii, float)),
                                      fit="poly", debug_data=True)
    if len(log_c) != len(radii):                     # nolds drops C = 0, impossible with its floor
        raise RuntimeError("nolds returned fewer radii than given")
    raw = np.exp(np.asarray(log_c, float))
    corr = raw - 1.0 / (m - 1)
    return raw, np.where(corr > 0, corr, np.nan), m


def nolds_cross_check(points, primary: DimensionResult, max_points=3000, min_pairs=200, seed=0):
    """nolds' D2 over the primary plateau, raw and corrected for its self-match floor.

    Fits ln C against ln r (least squares) at the primary's plateau radii where the
    corrected nolds count has >= ``min_pairs`` pairs.  nolds has no Theiler window: its
    M random vectors are typically N/M samples apart.  Returns a dict (NaN if no primary plateau).
    """
    out = {"D2_nolds_raw": np.nan, "D2_nolds": np.nan, "nolds_points": 0, "nolds_r_lo": np.nan,
           "nolds_r_hi": np.nan}
    if not primary.plateau.found:
        return out
    pl = primary.plateau
    r = primary.scale[pl.i0:pl.i1 + 1]
    raw, corr, m = nolds_correlation_sum(points, r * primary.length, max_points, seed)
    use = np.isfinite(corr) & (corr * m * (m - 1) / 2 >= min_pairs)
    out["nolds_points"] = int(m)
    if use.sum() >= 3:
        lr = np.log(r[use])
        out["D2_nolds"] = float(np.polyfit(lr, np.log(corr[use]), 1)[0])
        out["D2_nolds_raw"] = float(np.polyfit(lr, np.log(raw[use]), 1)[0])
        out["nolds_r_lo"], out["nolds_r_hi"] = float(r[use].min()), float(r[use].max())
    return out


def compare_on_common_scales(d1: DimensionResult, d2: DimensionResult) -> dict:
    """D1 and D2 as chord slopes over the overlap of their plateaus, and whether D1 >= D2 there.

    Scales: box side eps (D1) and radius r (D2), both fractions of the same L.  The check
    allows the combined plateau half-widths: D1 >= D2 - hypot(err1, err2).
    """
    out = {"common_lo": np.nan, "common_hi": np.nan, "D1_common": np.nan, "D2_common": np.nan,
           "D1_ge_D2": "not compared", "compare_reason": ""}
    if not (d1.plateau.found and d2.plateau.found):
        out["compare_reason"] = "no plateau in " + " and ".join(
            k for k, r in (("D1", d1), ("D2", d2)) if not r.plateau.found)
        return out
    hi = min(d1.plateau.scale_hi, d2.plateau.scale_hi)
    lo = max(d1.plateau.scale_lo, d2.plateau.scale_lo)
    if not lo < hi:
        out["compare_reason"] = "plateaus do not overlap"
        return out
    xl, xh = np.log(1 / hi), np.log(1 / lo)
    a, b = chord_slope(d1.x, d1.y, xl, xh), chord_slope(d2.x, d2.y, xl, xh)
    margin = float(np.hypot(d1.err, d2.err))
    out.update(common_lo=lo, common_hi=hi, D1_common=a, D2_common=b,
               D1_ge_D2="yes" if a >= b - margin else "no",
               compare_reason=f"over {np.log10(hi / lo):.2f} decades, margin {margin:.2f}")
    return out
