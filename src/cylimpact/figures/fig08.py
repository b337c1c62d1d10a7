"""Fig. 8: evolution of the impact clusters and the response as Δe grows (U_e2 and P2e).

Small multiples: one row per run (Δe ascending as in the entry's sweeps), U_e2 in the left
column and P2e in the right one; every axis shares the time axis, and each column shares its
y-range, so that the thinning, splitting and vanishing of clusters and the change of the
outer interface's oscillation can be read down the columns.  P2e is a filled area with the
contact intervals of the event table as a rug under its zero line; the clusters of
clusters.csv are shaded alternately and N_i, N_c are printed in each P2e axis.

The paper's caption of Fig. 8 gives α = 0.2 while its text (§4) says α = 0: the runs use the
α of the sweep (stated in the caption line on the figure).

options (config entry `options`, all optional):
  t_ms           : [t0, t1] time window in ms (default: the whole run).
  shade_clusters : bool (default true).
"""

from __future__ import annotations

import matplotlib.pyplot as plt

from cylimpact.figures.series_helpers import (UE2_COLOR, all_runs, caption_lines, cluster_rule_text, count_text, counts_row,
                             fill_p2e, headroom, line, ms, run_params, shade_clusters, status_note)
from cylimpact.figures.style import UNITS


def draw(ctx):
    opts = dict(ctx.entry.get("options") or {})
    items = sorted(all_runs(ctx), key=lambda it: float(it[2].params["delta_e"]))
    n = len(items)
    fig, axes = plt.subplots(n, 2, figsize=(11, 1.2 + 1.25 * n), sharex=True, squeeze=False,
                             gridspec_kw={"width_ratios": [1, 1.25]})
    for ax in axes[1:, 0]:
        ax.sharey(axes[0, 0])
    for ax in axes[1:, 1]:
        ax.sharey(axes[0, 1])
    t_end = 0.0
    for row, (sid, k, run) in zip(axes, items):
        p = run_params(run)
        s = run.series
        if s.get("t") is not None and s["t"].size:
            t_end = max(t_end, float(ms(s["t"][-1])))
        if "Ue2" in s:
            line(row[0], s["t"], s["Ue2"], color=UE2_COLOR, lw=0.5)
        if "P2e" in s:
            if opts.get("shade_clusters", True):
                shade_clusters(row[1], ctx, sid, run)
            fill_p2e(row[1], s["t"], s["P2e"], run=run)
        row[0].set_ylabel(UNITS["Ue2"], fontsize=7.5)
        row[1].set_ylabel(UNITS["P2e"], fontsize=7.5)
        row[0].text(0.01, 0.93, f"Δe = {p['delta_e']:g} m³/N{status_note(run)}", transform=row[0].transAxes,
                    ha="left", va="top", fontsize=8, fontweight="bold",
                    bbox=dict(fc="white", ec="none", alpha=0.8, pad=1.0))
        ct = count_text(counts_row(ctx, sid, run))
        if ct:
            row[1].text(0.995, 0.93, ct, transform=row[1].transAxes, ha="right", va="top", fontsize=7,
                        bbox=dict(fc="white", ec="0.7", lw=0.4, alpha=0.85, pad=1.0))
        for ax in row:
            ax.tick_params(labelsize=7.5)
            ax.tick_params(axis="x", pad=8)
    headroom(axes[0, 0], 0.35)
    headroom(axes[0, 1], 0.45)
    axes[0, 0].set_title("$U_{e2}(t)$: inner surface of the outer cylinder", fontsize=8.5)
    axes[0, 1].set_title("$P_{2e}(t)$: interface pressure (shaded: every other cluster; bars: contacts)",
                         fontsize=8.5)
    win = opts.get("t_ms") or [0.0, t_end]
    axes[-1, 0].set_xlim(*win)
    for ax in axes[-1]:
        ax.set_xlabel(UNITS["t"], labelpad=4)
    spec = ctx.sweeps[ctx.order[0]]
    fig.suptitle("Fig. 8 — evolution of the impact clusters and the response as the clearance Δe grows\n"
                 + caption_lines(spec, cluster_rule_text(ctx), width=160)
                 + f"\nα = {spec['alpha']} 1/s used here: the paper's caption of Fig. 8 says α = 0.2, "
                 "its text says α = 0", fontsize=8.5)
    fig.tight_layout(h_pad=1.0, w_pad=1.0)
    return fig
