"""Fig. 3: the 21st impact cluster of Fig. 2(c) enlarged, its sub-impacts counted and marked.

Three stacked axes as in Fig. 2 (U_e2, U_e1 − Δe, P2e) over the cluster's time span with a
margin on both sides; every contact of the event table in that span is shaded in all three
axes, and each sub-impact of the cluster is numbered at its impact time in the P2e axis.
The cluster is row `cluster` of counts/clusters.csv (free-flight-gap rule, see
cylimpact.clusters).  If the run has fewer clusters than requested, the last cluster that
does not touch the window edge is shown instead, and the title says so.

Only the first run of the first sweep of the entry is drawn (Fig. 2(c)'s run).

options (config entry `options`, all optional):
  cluster   : 1-based cluster number to enlarge (default 21, the paper's).
  margin    : margin on each side, as a fraction of the cluster duration (default 0.25;
              at least 0.02 ms).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from cylimpact.figures.series_helpers import (P2E_COLOR, UE1_COLOR, UE2_COLOR, all_runs, caption_lines, cluster_rows,
                             cluster_rule_text, contact_intervals, ms, run_params)
from cylimpact.figures.style import UNITS

PAPER_SUBIMPACTS = 15
PAPER_CLUSTERS = 24


def pick_cluster(cl, wanted: int):
    """(row, note): the wanted 1-based cluster, else the last complete one, with a title note."""
    n = len(cl)
    if n == 0:
        return None, "the run has no clusters"
    if wanted <= n:
        row = cl[cl["cluster"] == wanted]
        if not row.empty:
            row = row.iloc[0]
            edge = " (touches the window edge)" if bool(row["touches_window_edge"]) else ""
            return row, f"cluster {wanted} of {n}{edge}"
    complete = cl[~cl["touches_window_edge"].astype(bool)]
    row = (complete if not complete.empty else cl).iloc[-1]
    return row, (f"the run has only {n} clusters (< {wanted}): showing cluster {int(row['cluster'])}, "
                 f"the last {'complete ' if not complete.empty else ''}one")


def label_levels(x, min_sep=0.022, max_levels=4):
    """Height level (0..max_levels-1) of each label at axis fraction x so that labels on one level
    are at least min_sep apart (greedy; falls back to cycling when too crowded)."""
    return _levels(x, min_sep, max_levels)[0]


def _levels(x, min_sep, max_levels):
    """(levels, crowded): the greedy levels of label_levels, and whether some label had to cycle."""
    last = [-np.inf] * max_levels
    out, crowded = [], False
    for j, xi in enumerate(x):
        for lev in range(max_levels):
            if xi - last[lev] >= min_sep:
                break
        else:
            lev, crowded = j % max_levels, True
        last[lev] = xi
        out.append(lev)
    return out, crowded


def numbered_labels(x, min_sep=0.022, max_levels=4, strides=(1, 2, 5, 10, 20, 50, 100)):
    """(indices, levels, stride): which sub-impacts get a number so that no two numbers overprint.

    Every sub-impact is numbered when the greedy levels fit; otherwise only the first and every
    stride-th one (the smallest stride of `strides` that fits), the others keep their marker line."""
    x = np.asarray(x, float)
    for stride in strides:
        idx = [j for j in range(x.size) if j == 0 or (j + 1) % stride == 0]
        lev, crowded = _levels(x[idx], min_sep, max_levels)
        if not crowded:
            return idx, lev, stride
    return idx, lev, stride


def draw(ctx):
    opts = dict(ctx.entry.get("options") or {})
    wanted = int(opts.get("cluster", 21))
    sid = ctx.order[0]
    spec = ctx.sweeps[sid]
    sid, _, run = all_runs(ctx)[0]
    p = run_params(run)
    s = run.series
    cl = cluster_rows(ctx, sid, run)
    if cl is None:
        raise FileNotFoundError(f"fig03 needs results/analysis/{sid}/clusters.csv (rule counts)")
    row, note = pick_cluster(cl, wanted)

    fig, axes = plt.subplots(3, 1, figsize=(8.5, 7.2), sharex=True, layout="constrained")
    if row is None:
        t0, t1 = 0.0, float(ms(s["t"][-1]))
    else:
        c0, c1 = float(row["t_start_s"]) * 1e3, float(row["t_end_s"]) * 1e3
        pad = max(float(opts.get("margin", 0.25)) * (c1 - c0), 0.02)
        t0, t1 = c0 - pad, c1 + pad
    t = ms(s["t"])
    sel = (t >= t0) & (t <= t1)
    tt = t[sel]
    if "Ue2" in s:
        axes[0].plot(tt, s["Ue2"][sel], color=UE2_COLOR, lw=1.0, marker=".", ms=1.5)
    if "Ue1" in s:
        axes[1].plot(tt, s["Ue1"][sel] - p["delta_e"], color=UE1_COLOR, lw=1.0, marker=".", ms=1.5)
    if "P2e" in s:
        axes[2].fill_between(tt, 0, s["P2e"][sel], color=P2E_COLOR, alpha=0.35, lw=0)
        axes[2].plot(tt, s["P2e"][sel], color=P2E_COLOR, lw=0.9, marker=".", ms=1.5)
    axes[2].axhline(0, color="0.3", lw=0.5)

    ti, ts = contact_intervals(run)
    ti, ts = ms(ti), ms(ts)
    vis = (ts >= t0) & (ti <= t1)
    for a, b in zip(ti[vis], ts[vis]):
        for ax in axes:
            ax.axvspan(a, max(b, a + 1e-4), color="0.82", lw=0, zorder=0)
    n_sub = 0
    n_levels = 1
    stride = 1
    if row is not None:
        c0, c1 = float(row["t_start_s"]) * 1e3, float(row["t_end_s"]) * 1e3
        mine = (ti >= c0 - 1e-9) & (ti <= c1 + 1e-9)
        n_sub = int(mine.sum())
        ymax = np.nanmax(s["P2e"][sel]) if "P2e" in s and sel.any() else 1.0
        trans = axes[2].get_xaxis_transform()
        idx, levels, stride = numbered_labels((ti[mine] - t0) / (t1 - t0), min_sep=0.022)
        for a in ti[mine]:
            axes[2].axvline(a, color="k", lw=0.5, ls=":", zorder=1)
        for j, lev in zip(idx, levels):
            axes[2].text(ti[mine][j], 1.02 + 0.075 * lev, str(j + 1), transform=trans, ha="center", va="bottom",
                         fontsize=7, clip_on=False)
        n_levels = int(max(levels, default=0)) + 1
        for ax in axes:
            ax.axvline(c0, color="k", lw=0.8, ls="--")
            ax.axvline(c1, color="k", lw=0.8, ls="--")
        axes[2].set_ylim(min(-0.05 * ymax, axes[2].get_ylim()[0]), ymax * 1.12)
        if int(row["n_subimpacts"]) != n_sub:
            note += f"; clusters.csv lists {int(row['n_subimpacts'])} sub-impacts"
    axes[0].set_ylabel(UNITS["Ue2"])
    axes[1].set_ylabel(r"$U_{e1}-\Delta_e$ (m$^3$/N)")
    axes[2].set_ylabel(UNITS["P2e"])
    axes[2].set_xlabel(UNITS["t"])
    axes[2].set_xlim(t0, t1)
    dt_us = float(np.median(np.diff(s["t"]))) * 1e6 if s["t"].size > 1 else float("nan")
    short = int(np.sum((ts[vis] - ti[vis]) * 1e3 < dt_us))
    axes[0].set_title(f"{note}: {n_sub} sub-impact{'s' * (n_sub != 1)}\n"
                      f"(paper: cluster 21 of {PAPER_CLUSTERS} in Fig. 2(c), {PAPER_SUBIMPACTS} sub-impacts); "
                      f"this run: N_c = {len(cl)} clusters in 0–{p['t_stop_s'] * 1e3:g} ms",
                      fontsize=8.5, loc="left")
    nth = {2: "2nd", 3: "3rd"}.get(stride, f"{stride}th")
    numbers = ("numbers: sub-impacts of the cluster (impact times from the event table)" if stride == 1 else
               f"numbers: the first and every {nth} sub-impact of the cluster (dotted: all; times from the event table)")
    axes[2].set_title(f"{numbers}; grey: contact "
                      f"intervals; dashed: cluster start/end\ndots: samples every {dt_us:.2g} µs"
                      + (f"; {short} contact(s) shorter than one sample (visible only as grey lines)"
                         if short else ""),
                      fontsize=7, loc="left", pad=8 + 8 * n_levels)
    fig.suptitle("Fig. 3 — enlargement of the 21st impact cluster of Fig. 2(c)\n"
                 + caption_lines(spec, f"Δe={p['delta_e']:g} m³/N; " + cluster_rule_text(ctx), width=130),
                 fontsize=8.5)
    return fig
