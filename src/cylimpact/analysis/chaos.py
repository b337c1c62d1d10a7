"""Chaos diagnostics: largest Lyapunov exponent (Benettin twins), 0-1 test, impact-map periodicity, verdict.

Benettin driver.  ``largest_lyapunov`` drives any *twin* object holding a reference
trajectory and a perturbed copy:

* ``advance(t_s)``: both trajectories to time t (units chosen by the twin, e.g. s);
* ``perturb(d0, rng)``: put the copy at distance d0 from the reference;
* ``comparable() -> bool``: both are in the same (contact) state, so a distance is
  meaningful; renormalisation is postponed (by ``postpone_step``) until it is;
* ``distance() -> float``: current separation (the twin's norm);
* ``renormalise(d)``: rescale the separation to d along its current direction.

Every ``t_renorm`` (plus any postponement) the log growth g_k = ln(d_k / d0) over the
interval dt_k is recorded and the copy renormalised to d0.  After ``n_discard``
intervals (alignment with the most unstable direction) lambda = sum g_k / sum dt_k.
Error: batch means, std of the per-batch exponents / sqrt(n_batches).

0-1 test (Gottwald & Melbourne 2004; correlation method and modified mean square
displacement of their 2009 "implementation" paper).  For phi_j, j = 1..N and c in
(pi/5, 4 pi/5): p_c(n) = sum_{j<=n} phi_j cos(j c), q_c(n) = sum phi_j sin(j c);
M_c(n) = mean_j |z(j+n) - z(j)|^2 (z = p + i q) for n <= n_cut = N/10;
D_c(n) = M_c(n) - (E phi)^2 (1 - cos n c)/(1 - cos c); K_c = corr(n, D_c(n));
K = median over ``n_c`` random c.  K -> 0 regular, K -> 1 chaotic.  Oversampled
flows push K of chaotic data towards 0 (the walk looks smooth over n_cut samples), so
the series is first subsampled (``zero_one_stride``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cylimpact.analysis.embedding import first_ami_minimum


@dataclass(frozen=True)
class LyapunovResult:
    """Largest Lyapunov exponent (1/time unit of the twin) with its convergence record.

    t: times of the renormalisations; running: running estimate after each (NaN during
    the discarded alignment); log_growth, dt: per interval; n_postponed: renormalisations
    postponed because the twins were not comparable; max_ratio: largest d/d0;
    reason: '' or why the estimate stopped early.
    """

    lam: float
    err: float
    t: np.ndarray
    running: np.ndarray
    log_growth: np.ndarray
    dt: np.ndarray
    n_discard: int
    n_postponed: int
    max_ratio: float
    reason: str = ""


def _batch_error(g, dt, n_batches):
    """Standard error of sum g / sum dt from contiguous batch means."""
    if g.size < 2 * n_batches:
        return np.nan
    parts = np.array_split(np.arange(g.size), n_batches)
    lam_b = np.array([g[p].sum() / dt[p].sum() for p in parts])
    return float(np.std(lam_b, ddof=1) / np.sqrt(n_batches))


def _wait_comparable(twin, t, step, max_wait):
    """Advance in ``step`` until the twins are comparable; returns (t, n_steps, ok)."""
    waited, n = 0.0, 0
    while not twin.comparable():
        if waited >= max_wait:
            return t, n, False
        t += step
        twin.advance(t)
        waited += step
        n += 1
    return t, n, True


def largest_lyapunov(twin, t_total, t_renorm, d0=1e-8, t_start=0.0, n_discard=10, n_batches=10,
                     postpone_step=None, max_postpone=None, seed=0) -> LyapunovResult:
    """Benettin estimate of the largest Lyapunov exponent of ``twin`` (module docstring).

    t_total, t_renorm, postpone_step (default t_renorm/10), max_postpone (default
    10 t_renorm): in the twin's time unit.  d0: initial separation (twin's norm).
    """
    if not (t_total > 0 and t_renorm > 0 and d0 > 0):
        raise ValueError("t_total, t_renorm and d0 must be > 0")
    if t_renorm * (n_discard + 2 * n_batches) > t_total:
        raise ValueError("t_total too short for n_discard + 2 n_batches renormalisation intervals")
    step = t_renorm / 10 if postpone_step is None else postpone_step
    max_wait = 10 * t_renorm if max_postpone is None else max_postpone
    rng = np.random.default_rng(seed)
    twin.perturb(d0, rng)
    t, t_last, t_end = t_start, t_start, t_start + t_total
    times, g, dts, n_post, reason = [], [], [], 0, ""
    while t + t_renorm <= t_end + 1e-12 * t_renorm:
        t += t_renorm
        twin.advance(t)
        t, n, ok = _wait_comparable(twin, t, step, max_wait)
        n_post += n > 0
        if not ok:
            reason = f"twins not comparable for {max_wait:g} after t = {t - max_wait:g}; stopped"
            break
        d = twin.distance()
        if not d > 0:
            raise ValueError("twins coincide (d = 0): d0 is below the resolution of the twin")
        times.append(t)
        g.append(np.log(d / d0))
        dts.append(t - t_last)
        t_last = t
        twin.renormalise(d0)
    return _lyapunov_result(np.array(times), np.array(g), np.array(dts), n_discard, n_batches, n_post, d0, reason)


def _lyapunov_result(times, g, dts, n_discard, n_batches, n_post, d0, reason):
    keep = slice(n_discard, None)
    gk, dk = g[keep], dts[keep]
    running = np.full(g.size, np.nan)
    if gk.size:
        running[n_discard:] = np.cumsum(gk) / np.cumsum(dk)
    lam = float(gk.sum() / dk.sum()) if gk.size else np.nan
    ratio = float(np.exp(g.max())) if g.size else np.nan
    return LyapunovResult(lam, _batch_error(gk, dk, n_batches), times, running, g, dts, n_discard,
                          n_post, ratio, reason)


@dataclass(frozen=True)
class ZeroOneResult:
    """0-1 test: K (median of K_c), the K_c and c values, the stride and length used."""

    K: float
    K_c: np.ndarray
    c: np.ndarray
    stride: int
    n_used: int
    extra: dict = field(default_factory=dict)


def _mean_square_displacement(phi, c, n_cut):
    """M_c(n), n = 1..n_cut, for every c (rows), via FFT autocorrelation."""
    n = phi.size
    j = np.arange(1, n + 1)
    z = np.cumsum(phi[None, :] * np.exp(1j * np.outer(c, j)), axis=1)
    a2 = np.abs(z) ** 2
    cs = np.concatenate((np.zeros((c.size, 1)), np.cumsum(a2, axis=1)), axis=1)
    f = np.fft.fft(z, 2 * n, axis=1)
    acf = np.fft.ifft(np.abs(f) ** 2, axis=1)[:, 1:n_cut + 1].real     # sum_j z_{j+lag} conj(z_j)
    lags = np.arange(1, n_cut + 1)
    upper = cs[:, n][:, None] - cs[:, lags]                             # sum_{j >= lag} |z_j|^2
    lower = cs[:, n - lags]                                             # sum_{j < n - lag} |z_j|^2
    return (upper + lower - 2 * acf) / (n - lags)[None, :]


def zero_one_test(x, stride=1, n_c=100, c_bounds=(np.pi / 5, 4 * np.pi / 5), cut_fraction=0.1,
                  max_points=20000, seed=0) -> ZeroOneResult:
    """Gottwald-Melbourne K of the series x subsampled by ``stride`` (module docstring).

    At most ``max_points`` subsampled values (the last ones) are used; K_c per c.
    """
    if int(stride) < 1:
        raise ValueError(f"stride = {stride} must be >= 1")
    phi = np.asarray(x, dtype=float)[::int(stride)]
    if phi.size < 100:
        raise ValueError(f"x gives {phi.size} points at stride {stride}; the 0-1 test needs >= 100")
    if not np.all(np.isfinite(phi)):
        raise ValueError("x contains NaN or inf")
    phi = phi[-int(max_points):]
    n_cut = max(10, int(cut_fraction * phi.size))
    c = np.random.default_rng(seed).uniform(*c_bounds, size=n_c)
    m = _mean_square_displacement(phi, c, n_cut)
    lags = np.arange(1, n_cut + 1)
    v_osc = phi.mean() ** 2 * (1 - np.cos(np.outer(c, lags))) / (1 - np.cos(c))[:, None]
    d = m - v_osc
    k_c = np.array([np.corrcoef(lags, row)[0, 1] for row in d])
    return ZeroOneResult(float(np.median(k_c)), k_c, c, int(stride), int(phi.size), {"n_cut": n_cut})


def zero_one_stride(x, max_lag=200, smooth_lags=3, max_samples=50_000):
    """Subsampling stride for the 0-1 test: the first minimum of the AMI (samples).

    That is about a quarter of the dominant period; one sample of the subsampled series
    then decorrelates most of the oscillation (docs/methods/analysis-decisions.md: K
    against the stride).  AMI of the first ``max_samples`` samples, smoothed over
    +-smooth_lags lags.  Falls back to 1 if the AMI has no minimum up to max_lag.
    """
    k = first_ami_minimum(np.asarray(x, float)[:max_samples], max_lag, smooth_lags=smooth_lags)
    return int(k) if k else 1


def impact_map_period(values, max_period=64, rtol=1e-3, quantile=0.95):
    """Smallest period p <= max_period of the impact map (e.g. Ue2 at impacts) and its spread.

    spread(p) = ``quantile`` of |v[k+p] - v[k]| / (max v - min v).  Returns (p, spread(p))
    for the smallest p with spread <= rtol, else (None, min_p spread(p)).
    """
    v = np.asarray(values, float)
    if v.size < 2 * max_period + 2:
        raise ValueError(f"need at least {2 * max_period + 2} impact-map points, got {v.size}")
    span = float(v.max() - v.min())
    if span == 0:
        return 1, 0.0
    spreads = np.array([np.quantile(np.abs(v[p:] - v[:-p]), quantile) / span for p in range(1, max_period + 1)])
    hit = np.flatnonzero(spreads <= rtol)
    return (int(hit[0]) + 1, float(spreads[hit[0]])) if hit.size else (None, float(spreads.min()))


#: Thresholds of `chaos_verdict` (docs/methods/analysis-decisions.md).
VERDICT_THRESHOLDS = {"lam_sigmas": 3.0, "lam_min": 0.0, "K_chaotic": 0.8, "K_regular": 0.2}


def _lyapunov_says(lam, lam_err, th):
    if lam is None or not np.isfinite(lam):
        return None
    err = lam_err if lam_err is not None and np.isfinite(lam_err) else 0.0
    if lam > th["lam_sigmas"] * err and lam > th["lam_min"]:
        return "chaotic"
    return "regular" if lam <= th["lam_min"] + 2 * err else "unclear"


def _k_says(k, th):
    if k is None or not np.isfinite(k):
        return None
    return "chaotic" if k > th["K_chaotic"] else "regular" if k < th["K_regular"] else "unclear"


def chaos_verdict(lam=None, lam_err=None, K=None, map_period=None, thresholds=None) -> dict:
    """Verdict 'periodic', 'quasi-periodic', 'chaotic', 'regular' or 'inconclusive' with the evidence.

    lam, lam_err: largest Lyapunov exponent and its error (lam_min in the same units);
    K: 0-1 test; map_period: `impact_map_period`'s p (int >= 1), 0 if it found none, None
    if not computed.  Each indicator says chaotic / regular / unclear (thresholds:
    VERDICT_THRESHOLDS).  Chaotic: the given indicators agree on chaotic and the impact
    map has no period.  Regular: they agree on regular; then periodic if the map has a
    period, quasi-periodic if it has none, 'regular' if it was not computed.  With no
    lambda and no K, a periodic map alone gives 'periodic'.  Anything else
    (disagreement, an unclear value, nothing given): inconclusive.
    """
    th = {**VERDICT_THRESHOLDS, **(thresholds or {})}
    says = {"lambda": _lyapunov_says(lam, lam_err, th), "K": _k_says(K, th)}
    votes = {v for v in says.values() if v is not None}
    periodic_map = map_period is not None and map_period >= 1
    out = {"lambda": lam, "lambda_err": lam_err, "K": K, "map_period": map_period,
           **{f"{k}_says": v for k, v in says.items()}}
    if not votes:
        verdict = "periodic" if periodic_map else "inconclusive"
    elif len(votes) > 1 or votes == {"unclear"}:
        verdict = "inconclusive"
    elif votes == {"chaotic"}:
        verdict = "inconclusive" if periodic_map else "chaotic"
    else:
        verdict = "periodic" if periodic_map else "regular" if map_period is None else "quasi-periodic"
    return {"verdict": verdict, **out}
