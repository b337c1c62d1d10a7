"""Sub-impacts and impact clusters from a run's contact-event table.

A *contact* k starts at ``impact_times[k]`` and ends at ``separation_times[k]``
(NaN: still in contact when the record ends).  The paper never states how it
groups sub-impacts into clusters; the rule used here (see
docs/methods/analysis-decisions.md) is the *free-flight-gap rule*:

    contacts k and k+1 belong to the same cluster  <=>
    impact_times[k+1] - separation_times[k] < gap_fraction * t_ref

with ``t_ref`` a reference period in s (the caller passes 1/f_T,
f_T = 2052.6 Hz, the first frequency of the welded total cylinder).

Window edges (t0, t1): clusters are built from the *whole* event table, then
the analysis window is applied.  A contact is inside the window when its
impact time lies in [t0, t1); N_i counts those contacts.  A cluster is listed
when it owns at least one contact inside the window, and its statistics use
only its in-window contacts (so ``table.n_subimpacts.sum() == N_i``).  It is
flagged ``touches_window_edge`` when it may be cut by an edge:

* leading edge: it owns a contact whose impact is before t0;
* trailing edge: it owns a contact whose impact is at/after t1, or a contact
  still open at t1 (separation NaN or > t1), or its last contact separates
  less than the gap threshold before t1 with no later contact in the table
  (so a further sub-impact just after t1 cannot be excluded).

Edge clusters count in N_c by default (``count_edge_clusters=True``): every
in-window sub-impact then belongs to exactly one counted cluster, and the
count changes by at most 1 per edge against any other convention.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

#: Default free-flight gap threshold as a fraction of the reference period.
DEFAULT_GAP_FRACTION = 0.25

_COLUMNS = ["cluster", "t_start_s", "t_end_s", "n_subimpacts", "peak_P2e",
            "touches_window_edge"]


@dataclass(frozen=True)
class ClusterResult:
    """N_i, N_c and the per-cluster table (columns: see module docstring)."""

    n_impacts: int
    n_clusters: int
    table: pd.DataFrame


def _validate(impact_times, separation_times, peak_p2e):
    """Return float arrays after checking shapes and event ordering."""
    ti = np.asarray(impact_times, dtype=float)
    ts = np.asarray(separation_times, dtype=float)
    pk = np.asarray(peak_p2e, dtype=float)
    if not (ti.ndim == ts.ndim == pk.ndim == 1 and ti.size == ts.size == pk.size):
        raise ValueError("impact, separation and peak arrays must be 1-D, same length")
    if np.any(np.isnan(ti)) or np.any(np.diff(ti) < 0):
        raise ValueError("impact_times must be finite and ascending")
    if ti.size and np.any(np.isnan(ts[:-1])):
        raise ValueError("only the last contact may be unfinished (NaN separation)")
    fin = ~np.isnan(ts)
    if np.any(ts[fin] < ti[fin]):
        raise ValueError("a separation precedes its impact")
    if np.any(ts[:-1] > ti[1:]):
        raise ValueError("contact k must separate before impact k+1")
    return ti, ts, pk


def cluster_labels(impact_times, separation_times, gap_s):
    """0-based cluster label of every contact; a gap < ``gap_s`` (s) joins."""
    ti = np.asarray(impact_times, dtype=float)
    ts = np.asarray(separation_times, dtype=float)
    if ti.size == 0:
        return np.zeros(0, dtype=np.int64)
    gaps = ti[1:] - ts[:-1]                 # free-flight time between contacts
    breaks = ~(gaps < gap_s)
    return np.concatenate(([0], np.cumsum(breaks))).astype(np.int64)


def _edge_flags(labels, ti, ts, window, gap_s):
    """Per-label bool: the cluster may be cut by t0 or t1 (rules above)."""
    t0, t1 = window
    n_lab = int(labels[-1]) + 1
    open_at_t1 = np.isnan(ts) | (ts > t1)
    outside = (ti < t0) | (ti >= t1) | ((ti < t1) & open_at_t1)
    flags = np.bincount(labels, weights=outside.astype(float), minlength=n_lab) > 0
    last = ti < t1
    if np.any(last):
        k = np.flatnonzero(last)[-1]        # last contact starting in the record before t1
        if k == ti.size - 1 and not open_at_t1[k] and t1 - ts[k] < gap_s:
            flags[labels[k]] = True
    return flags


def find_clusters(impact_times, separation_times, peak_p2e, window, t_ref,
                  gap_fraction=DEFAULT_GAP_FRACTION, count_edge_clusters=True):
    """Group contacts into clusters; return :class:`ClusterResult`.

    impact_times, separation_times : s; peak_p2e : dimensionless P2e peak per contact;
    window : (t0, t1) in s; t_ref : reference period in s; gap_fraction : threshold
    on the free-flight gap in units of t_ref.
    """
    ti, ts, pk = _validate(impact_times, separation_times, peak_p2e)
    t0, t1 = float(window[0]), float(window[1])
    if not t1 > t0:
        raise ValueError("window must satisfy t1 > t0")
    inside = (ti >= t0) & (ti < t1)
    if not np.any(inside):
        return ClusterResult(0, 0, pd.DataFrame(columns=_COLUMNS))
    gap_s = gap_fraction * t_ref
    labels = cluster_labels(ti, ts, gap_s)
    flags = _edge_flags(labels, ti, ts, (t0, t1), gap_s)
    df = pd.DataFrame({"lab": labels[inside], "ti": ti[inside],
                       "ts": np.fmin(np.where(np.isnan(ts[inside]), t1, ts[inside]), t1),
                       "pk": pk[inside]})
    g = df.groupby("lab", sort=True)
    table = pd.DataFrame({"t_start_s": g.ti.min(), "t_end_s": g.ts.max(),
                          "n_subimpacts": g.size(), "peak_P2e": g.pk.max()})
    table["touches_window_edge"] = flags[table.index.to_numpy()]
    table.insert(0, "cluster", np.arange(1, len(table) + 1))
    table = table.reset_index(drop=True)
    n_c = len(table) if count_edge_clusters else int((~table.touches_window_edge).sum())
    return ClusterResult(int(inside.sum()), n_c, table)


def cluster_count_vs_parameter(impact_times, separation_times, peak_p2e, window,
                               t_ref, gap_fractions, count_edge_clusters=True):
    """N_c for each gap_fraction (DataFrame: gap_fraction, n_clusters, n_impacts)."""
    rows = []
    for gf in np.asarray(gap_fractions, dtype=float):
        r = find_clusters(impact_times, separation_times, peak_p2e, window, t_ref,
                          gf, count_edge_clusters)
        rows.append((gf, r.n_clusters, r.n_impacts))
    return pd.DataFrame(rows, columns=["gap_fraction", "n_clusters", "n_impacts"])
