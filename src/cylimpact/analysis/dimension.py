"""Information dimension D1 by box counting; correlation dimension via nolds.

Box counting.  Points are scaled isotropically into the unit cube (one length
L = largest coordinate range, so box sizes are fractions of L).  Box sizes are
eps = 1/m for integers m log-spaced (``steps_per_octave`` per factor 2, m >= 2),
so the cells tile the unit extent exactly, continuing until more than half
the points sit alone.  Per eps and grid offset the occupancies n_i are
obtained by packing integer cell coordinates into int64 keys, sorting and
run-length counting (numba).  The information
``I(eps) = -sum_i p_i ln p_i`` (nats) is estimated with Grassberger's (1988)
finite-sample correction by default
``I = ln N - (1/N) sum_i n_i [psi(n_i) + (-1)^n_i / (n_i (n_i + 1))]``
(``estimator='plugin'`` gives the raw -sum p ln p, biased low when boxes are
sparsely filled), averaged over ``n_offsets`` grid offsets (the first is the
aligned grid, the others seeded uniform random shifts).  D1 = slope of I
against ln(1/eps).

Scaling region (automatic).  Candidates are the eps with mean occupancy
N / n_boxes >= ``min_occupancy``.  Every window spanning at least
``min_decades`` decades of eps inside the candidates is scored by the
standard deviation of its local slopes dI/dln(1/eps); among the windows
within ``flat_factor`` (1.5) times the flattest score, the finest-scale one
is chosen (closest to eps -> 0 while still well sampled).  D1 is the
least-squares slope of I over it.

Uncertainty.  ``d1_err = max(slope_std, region_sensitivity)``: slope_std is
the standard deviation of the local slopes in the region; region_sensitivity
the largest change of D1 over the other near-flattest windows and the
windows shifted by up to ``shift`` points either way.  It measures the
non-straightness of the curve and the region choice, not the bias of
finite N (see the cube test).
"""
from __future__ import annotations

import inspect
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numba import njit

from cylimpact import numba_cache  # noqa: F401  (cache directory keyed by the kernels' source, before any @njit)
from scipy.special import digamma


@njit(cache=True, nogil=True)
def _box_occupancies(u, m, off):
    """Occupancy of every non-empty box: u in [0,1)^d, m cells per unit, offset off (cells)."""
    n, d = u.shape
    keys = np.empty(n, np.int64)
    mc = m + 1
    for i in range(n):
        k = 0
        for j in range(d):
            k = k * mc + int(u[i, j] * m + off[j])
        keys[i] = k
    keys.sort()
    occ = np.empty(n, np.int64)
    n_boxes, run = 0, 1
    for i in range(1, n + 1):
        if i < n and keys[i] == keys[i - 1]:
            run += 1
        else:
            occ[n_boxes] = run
            n_boxes += 1
            run = 1
    return occ[:n_boxes]


def _box_occupancies_rows(u, m, off):
    """Fallback when packed keys would overflow int64 (high d, tiny boxes)."""
    cells = np.floor(u * m + off).astype(np.int64)
    return np.unique(cells, axis=0, return_counts=True)[1]


def information_from_occupancies(occ, estimator="grassberger"):
    """I in nats from box occupancies: 'plugin' (-sum p ln p) or 'grassberger' (1988)."""
    occ = np.asarray(occ, dtype=float)
    n = occ.sum()
    if estimator == "plugin":
        p = occ / n
        return float(-np.sum(p * np.log(p)))
    if estimator == "grassberger":
        g = digamma(occ) + (-1.0) ** occ / (occ * (occ + 1.0))
        return float(np.log(n) - np.sum(occ * g) / n)
    raise ValueError(f"unknown estimator {estimator!r}")


def to_unit_cube(points):
    """Isotropically scale (N, d) points into [0, 1)^d; returns (u, L) with L the length unit."""
    x = np.asarray(points, dtype=float)
    if x.ndim != 2:
        raise ValueError("points must be (N, d)")
    lo = x.min(axis=0)
    length = float(np.max(x.max(axis=0) - lo))
    if length == 0:
        raise ValueError("all points coincide")
    return np.ascontiguousarray((x - lo) / (length * (1 + 1e-9))), length


def _cells_per_unit(steps_per_octave, m_max=2 ** 40):
    """Increasing unique integers m ~ 2^(1 + k/steps_per_octave)."""
    k, last = 0, 0
    while True:
        m = int(round(2.0 ** (1.0 + k / steps_per_octave)))
        k += 1
        if m != last:
            last = m
            yield m
        if m > m_max:
            return


def box_information_curve(points, steps_per_octave=4, n_offsets=1, estimator="grassberger",
                          stop_fraction=0.5, seed=0):
    """I(eps) for eps = 1/m (fraction of L) until n_boxes > stop_fraction * N.

    Returns (eps, info_nats, n_boxes, L); info and n_boxes are offset averages.
    """
    u, length = to_unit_cube(points)
    n, d = u.shape
    offs = [np.zeros(d)] + list(np.random.default_rng(seed).uniform(size=(n_offsets - 1, d)))
    eps_l, info_l, nb_l = [], [], []
    with ThreadPoolExecutor(max_workers=min(n_offsets, 2)) as pool:
        for m in _cells_per_unit(steps_per_octave):
            fast = d * np.log2(m + 2) < 62
            fn = _box_occupancies if fast else _box_occupancies_rows
            occs = list(pool.map(lambda o: fn(u, m, o), offs))
            eps_l.append(1.0 / m)
            info_l.append(np.mean([information_from_occupancies(o, estimator) for o in occs]))
            nb_l.append(np.mean([o.size for o in occs]))
            if nb_l[-1] > stop_fraction * n:
                break
    return np.array(eps_l), np.array(info_l), np.array(nb_l), length


def _fit_slope(x, y):
    """Least-squares slope of y against x."""
    return float(np.polyfit(x, y, 1)[0])


def _windows(x, ok, span):
    """All (i0, i1) inclusive windows spanning >= ``span`` in x with every point ``ok``."""
    out = []
    for i0 in range(len(x)):
        i1 = int(np.searchsorted(x, x[i0] + span - 1e-12))
        if i1 < len(x) and ok[i0:i1 + 1].all():
            out.append((i0, i1))
    return out


def _choose_region(x, y, ok, span, flat_factor):
    """Finest window among those whose local-slope std is <= flat_factor x the flattest.

    Returns (chosen (i0, i1), list of all near-flattest windows) or (None, []).
    """
    slopes = np.diff(y) / np.diff(x)
    wins = _windows(x, ok, span)
    if not wins:
        return None, []
    stds = np.array([np.std(slopes[i0:i1]) for i0, i1 in wins])
    near = [w for w, s in zip(wins, stds) if s <= flat_factor * stds.min()]
    return max(near), near


@dataclass(frozen=True)
class BoxCountResult:
    """D1 estimate, its uncertainty, and the full log-log curve for plotting.

    eps: box sizes as fractions of ``length`` (L, units of the input);
    log_inv_eps = ln(1/eps); info: I(eps) in nats; local_slope[k] is the slope
    between points k and k+1; region = (i0, i1) inclusive indices of the fit.
    """

    d1: float
    d1_err: float
    slope_std: float
    region_sensitivity: float
    region: tuple
    eps: np.ndarray
    log_inv_eps: np.ndarray
    info: np.ndarray
    n_boxes: np.ndarray
    local_slope: np.ndarray
    length: float
    n_points: int


def information_dimension(points, min_decades=1.0, min_occupancy=3.0, steps_per_octave=4,
                          n_offsets=1, estimator="grassberger", flat_factor=1.5, shift=2,
                          seed=0):
    """Information dimension D1 of an (N, d) point set (see module docstring)."""
    n = np.asarray(points).shape[0]
    eps, info, nb, length = box_information_curve(points, steps_per_octave, n_offsets,
                                                  estimator, seed=seed)
    x = np.log(1.0 / eps)
    ok = n / nb >= min_occupancy
    region, near = _choose_region(x, info, ok, min_decades * np.log(10.0), flat_factor)
    if region is None:
        raise ValueError(f"no scaling window of {min_decades} decades with mean occupancy "
                         f">= {min_occupancy}: use more points or relax the limits")
    i0, i1 = region
    d1 = _fit_slope(x[i0:i1 + 1], info[i0:i1 + 1])
    shifted = [(i0 + s, i1 + s) for s in range(-shift, shift + 1)
               if s and i0 + s >= 0 and i1 + s < len(x) and ok[i0 + s:i1 + 1 + s].all()]
    alt = [_fit_slope(x[a:b + 1], info[a:b + 1]) for a, b in shifted + near]
    sens = max((abs(a - d1) for a in alt), default=0.0)
    slopes = np.diff(info) / np.diff(x)
    s_std = float(np.std(slopes[i0:i1]))
    return BoxCountResult(d1, max(s_std, sens), s_std, sens, (i0, i1), eps, x, info, nb,
                          slopes, length, n)


def correlation_dimension_nolds(series, emb_dim, lag, max_points=3000, rvals=None,
                                fit="poly"):
    """Grassberger-Procaccia D2 of a delay-embedded scalar series, via nolds.corr_dim.

    nolds builds the full N x N float64 distance matrix (8 N^2 bytes: 72 MB
    for N = 3000) plus an N^2 bool temporary per radius, so the vectors are
    capped at ``max_points``: the series is decimated by ``lag`` (so nolds
    embeds with lag 1, exactly the vectors x[i], x[i+lag], ... for i a
    multiple of lag) and the central block of ``max_points`` vectors is kept.
    ``rvals`` default: 30 log-spaced radii from 0.02 to 0.3 standard deviations
    of the series.  Returns (D2, debug) with debug = (log r, log C(r), poly).
    """
    import nolds

    x = np.asarray(series, dtype=float)[::int(lag)]
    n_keep = int(max_points) + emb_dim - 1
    if x.size > n_keep:
        start = (x.size - n_keep) // 2
        x = x[start:start + n_keep]
    if rvals is None:
        rvals = np.geomspace(0.02, 0.3, 30) * np.std(x, ddof=1)
    kw = {"lag": 1} if "lag" in inspect.signature(nolds.corr_dim).parameters else {}
    d2, dbg = nolds.corr_dim(x, emb_dim, rvals=list(rvals), fit=fit, debug_data=True, **kw)
    return float(d2), dbg


def check_d1_ge_d2(d1, d2, d1_err=0.0, d2_err=0.0):
    """Report whether D1 >= D2 holds within the combined uncertainty (D_q is non-increasing in q)."""
    margin = float(np.hypot(d1_err, d2_err))
    return {"d1": d1, "d2": d2, "difference": d1 - d2, "margin": margin,
            "consistent": bool(d1 - d2 >= -margin)}
