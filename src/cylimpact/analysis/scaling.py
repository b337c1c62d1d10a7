"""Scaling regions of log-log curves: the plateau test shared by D1 and D2.

A curve is given on scales s_k (fractions of the length unit L, decreasing) as
x_k = ln(1/s_k) (increasing) and y_k (I(eps) in nats for D1, -ln C(r) for D2, so
that the slope is the dimension in both cases).  Local slopes are taken between
neighbouring scales, ``slope_k = (y_{k+1} - y_k) / (x_{k+1} - x_k)``.

Plateau rule.  A window of scales [k0, k1] (all admissible: well sampled) is a
plateau when it spans at least ``min_decades`` decades of scale, every local
slope inside it lies within ``tol`` of the window's chord slope
``D = (y_k1 - y_k0) / (x_k1 - x_k0)``, and the least-squares trend of the local
slopes changes by at most ``max_drift`` (default ``tol``) across it (a ramp rising
by 2 tol fits the band but is no plateau).  The plateau taken is the widest one
starting at the coarsest scale that starts any (``select='coarsest'``):
contamination (noise, weak extra spectral lines, finite N) acts below some scale
and makes spurious shoulders at fine scales, never at coarse ones.  If none exists
the result is "no scaling region": D = NaN with the reason, never a number fitted
on a ramp.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LN10 = np.log(10.0)


@dataclass(frozen=True)
class Plateau:
    """Result of the plateau test.

    value: chord slope D over the plateau (NaN if none); err: largest deviation of a
    local slope from D inside it (<= tol, the plateau's half-width); i0, i1: inclusive
    indices of its end scales (-1 if none); scale_hi, scale_lo: its coarsest and finest
    scale (fractions of L); decades: log10(scale_hi / scale_lo); reason: '' or why none.
    """

    value: float
    err: float
    i0: int
    i1: int
    scale_hi: float
    scale_lo: float
    decades: float
    reason: str

    @property
    def found(self) -> bool:
        return bool(np.isfinite(self.value))


def local_slopes(x, y):
    """Slopes between neighbouring points (length len(x) - 1)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    return np.diff(y) / np.diff(x)


def _none(reason: str) -> Plateau:
    return Plateau(float("nan"), float("nan"), -1, -1, float("nan"), float("nan"), 0.0, reason)


def _check_curve(x, y, ok):
    x, y, ok = np.asarray(x, float), np.asarray(y, float), np.asarray(ok, bool)
    if not (x.ndim == y.ndim == ok.ndim == 1 and x.size == y.size == ok.size):
        raise ValueError("x, y and ok must be 1-D arrays of one length")
    if x.size > 1 and not np.all(np.diff(x) > 0):
        raise ValueError("x = ln(1/scale) must increase strictly")
    return x, y, ok & np.isfinite(y)


def _drift(xm, s):
    """Change of the local slope across the window from a least-squares line through (xm, s)."""
    if s.size < 3:
        return float(abs(s[-1] - s[0]))
    return float(abs(np.polyfit(xm, s, 1)[0]) * (xm[-1] - xm[0]))


def find_plateau(x, y, ok, tol=0.1, min_decades=0.5, select="coarsest", max_drift=None) -> Plateau:
    """Window of admissible points whose local slopes stay within ``tol`` of its chord slope.

    x = ln(1/scale) increasing; y the curve; ok marks admissible (well-sampled) points.
    A window must also not drift: the least-squares trend of its local slopes changes by at
    most ``max_drift`` (default tol) across it.  select: 'coarsest' (the widest window
    starting at the coarsest scale that has one) or 'widest'.
    """
    max_drift = tol if max_drift is None else max_drift
    if select not in ("coarsest", "widest"):
        raise ValueError(f"select must be 'coarsest' or 'widest', not {select!r}")
    if tol <= 0 or min_decades <= 0:
        raise ValueError("tol and min_decades must be > 0")
    x, y, ok = _check_curve(x, y, ok)
    if ok.sum() < 2:
        return _none("fewer than two well-sampled scales")
    with np.errstate(invalid="ignore"):
        slopes = local_slopes(x, y)
    xm = 0.5 * (x[1:] + x[:-1])
    span = min_decades * LN10 - 1e-9
    best = None
    for i0 in range(x.size):
        if not ok[i0]:
            continue
        for i1 in range(i0 + 1, x.size):
            if not ok[i1]:
                break
            if x[i1] - x[i0] < span:
                continue
            d = (y[i1] - y[i0]) / (x[i1] - x[i0])
            dev = float(np.max(np.abs(slopes[i0:i1] - d)))
            if dev > tol or _drift(xm[i0:i1], slopes[i0:i1]) > max_drift:
                continue
            if best is None or x[i1] - x[i0] >= best[2] - 1e-12 and (select == "widest" or i0 == best[0]):
                best = (i0, i1, x[i1] - x[i0], d, dev)
    if best is None:
        widest = _widest_admissible(x, ok) / LN10
        why = (f"well-sampled scales span only {widest:.2f} decades" if widest < min_decades
               else f"no {min_decades:g}-decade window with local slopes within ±{tol:g} of its value "
                    f"and a drift <= {max_drift:g}")
        return _none(why)
    i0, i1, width, d, dev = best
    return Plateau(float(d), dev, int(i0), int(i1), float(np.exp(-x[i0])), float(np.exp(-x[i1])),
                   float(width / LN10), "")


def _widest_admissible(x, ok):
    """Widest x-span of a run of consecutive admissible points."""
    best, start = 0.0, None
    for k in range(x.size):
        if ok[k]:
            start = k if start is None else start
            best = max(best, x[k] - x[start])
        else:
            start = None
    return best


def chord_slope(x, y, x_lo, x_hi):
    """Slope of the curve between x_lo and x_hi (linear interpolation of y at both ends)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if not x[0] <= x_lo < x_hi <= x[-1]:
        raise ValueError("x_lo, x_hi must lie inside the curve's range, x_lo < x_hi")
    return float((np.interp(x_hi, x, y) - np.interp(x_lo, x, y)) / (x_hi - x_lo))
