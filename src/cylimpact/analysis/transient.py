"""Where the transient of a run ends: a measured settling criterion on its event table.

The record 0..t_end is cut into windows of ``window_s`` (shrunk to t_end /
``min_windows`` for short records).  Per window k: the number of impacts n_k and
the energy change |dE_k| (E piecewise constant between events: ``energy_after`` of
the last event before t).  References from the last half of the record: the mean
n_ref of the counts, their window-to-window scatter s_ref = 1.4826 MAD(n_{k+1} - n_k)
/ sqrt 2 (a robust standard deviation, insensitive to a slow trend or a step), the
mean dE_ref.  A window is *settled* when

* impact rate: |n_k - n_ref| <= band = max(rate_tol n_ref, 4 s_ref, min_count)
  (relative band; 4 robust standard deviations of the settled counts, which are
  over-dispersed because impacts come in clusters; or ``min_count`` = 10 impacts, a
  few clusters, for nearly impact-free motion);
* energy: |dE_k| <= max(energy_tol dE_ref, energy_floor |E(t_end) - E(0)|)
  (skipped if the energy is not recorded, NaN for alpha != 0).

The transient ends at the start of the first window from which every later window
is settled (each criterion's time is kept); the analysed part starts at
t_start = max(that time, min_start_s).  If t_start > max_fraction t_end, or the
reference itself trends (mean counts of the last two quarters differ by more than
the band), the record has not settled: t_start is capped at max(max_fraction t_end,
min_start_s) and ``settled`` is False.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cylimpact.solvers.base import IMPACT


@dataclass(frozen=True)
class Settling:
    """Start of the analysed part (s) and how it was found (module docstring)."""

    t_start_s: float
    settled: bool
    t_rate_s: float
    t_energy_s: float
    window_s: float
    reason: str


def energy_at(events: dict, t):
    """Energy (J/m at p0) at times t: energy_after of the last event <= t (energy_before[0] before)."""
    ev_t = np.asarray(events["time"], float)
    t = np.atleast_1d(np.asarray(t, float))
    if ev_t.size == 0:
        return np.full(t.shape, np.nan)
    k = np.searchsorted(ev_t, t, side="right") - 1
    after = np.asarray(events["energy_after"], float)
    return np.where(k >= 0, after[np.maximum(k, 0)], float(events["energy_before"][0]))


def _first_settled_from(ok):
    """Index of the first window from which every window is settled (len(ok) if the last is not)."""
    bad = np.flatnonzero(~ok)
    return 0 if bad.size == 0 else int(bad[-1]) + 1


def _check(t_end_s, window_s, min_windows, max_fraction):
    if not t_end_s > 0:
        raise ValueError(f"t_end_s = {t_end_s} must be > 0 s")
    if not window_s > 0 or min_windows < 2:
        raise ValueError("window_s must be > 0 s and min_windows >= 2")
    if not 0 < max_fraction < 1:
        raise ValueError("max_fraction must lie in (0, 1)")


def settling_time(events: dict, t_end_s: float, window_s=0.05, rate_tol=0.3, energy_tol=3.0,
                  energy_floor=0.01, min_start_s=0.0, max_fraction=0.5, min_windows=8, min_count=10) -> Settling:
    """Start (s) of the settled part of a run from its event table (module docstring)."""
    _check(t_end_s, window_s, min_windows, max_fraction)
    w = min(float(window_s), t_end_s / min_windows)
    n_win = int(np.floor(t_end_s / w + 1e-9))
    edges = np.arange(n_win + 1) * w
    t_imp = np.asarray(events["time"], float)[np.asarray(events["kind"]) == IMPACT]
    counts = np.histogram(t_imp, bins=edges)[0].astype(float)
    late = slice(n_win // 2, n_win)
    n_ref = counts[late].mean()
    dn = np.diff(counts[late])
    band = max(rate_tol * n_ref, 4 * 1.4826 * np.median(np.abs(dn - np.median(dn))) / np.sqrt(2), min_count)
    rate_ok = np.abs(counts - n_ref) <= band
    q = counts[late]
    trending = abs(q[q.size // 2:].mean() - q[:q.size // 2].mean()) > band
    e = energy_at(events, edges)
    if np.all(np.isfinite(e)):
        de = np.abs(np.diff(e))
        limit = max(energy_tol * de[late].mean(), energy_floor * abs(e[-1] - e[0]))
        energy_ok = de <= limit
    else:
        energy_ok = np.ones(n_win, bool)
    t_rate, t_energy = edges[_first_settled_from(rate_ok)], edges[_first_settled_from(energy_ok)]
    t_start = max(t_rate, t_energy, float(min_start_s))
    cap = max(max_fraction * t_end_s, float(min_start_s))
    if t_start > cap or trending:
        why = "the impact rate still trends at the end" if trending else f"not settled by {cap * 1e3:.4g} ms"
        return Settling(cap, False, t_rate, t_energy, w,
                        f"{why} (rate from {t_rate * 1e3:.4g} ms, energy from {t_energy * 1e3:.4g} ms); "
                        "analysed from the cap")
    which = "minimum start" if t_start == min_start_s and t_start > max(t_rate, t_energy) else (
        "impact rate" if t_rate >= t_energy else "energy")
    return Settling(t_start, True, t_rate, t_energy, w, f"settled ({which} last)")
