"""Fig. 4: N_c and N_i against N (a) and against n (b) at Delta_e = 0.5.

Modal method: (a) against the number of modes N, (b) against the step divisor n, for the paper's
and the refined event detection (one sweep each).

Wave solver: the four modal entries resolve to one sweep varying the cell width h (its only
resolution), so the figure is one panel, N_i and N_c against h (log axis, finer grids to the
right), every count printed.  The modal panels have no wave analogue: the solver has no modes
(N), its step is fixed by CFL 1 (dt = h/C, no divisor n), and it has one event rule (times located
inside the step, switching on step boundaries) instead of the paper/refined detections.  The
continuum's N_i grows as the grid refines (every impact leaves fronts that never decay, so the
solution gains structure down to the cell size; docs/methods/wave-solver.md, Known limits), while
N_c is stable: the panel's note says so, with the measured ratio.
"""

from __future__ import annotations

import textwrap

import matplotlib.pyplot as plt
from matplotlib.ticker import FixedLocator, NullLocator

from cylimpact.figures.resolution import h_mm, merged_spec, solver_of
from cylimpact.figures.style import caption


def draw(ctx):
    if solver_of(ctx.sweeps[ctx.order[0]]) == "wave":
        return draw_wave(ctx)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    for sid in ctx.order:
        spec = ctx.sweeps[sid]
        c = ctx.table(sid, "counts")
        by = "N" if len(spec["N"]) > 1 else "n"
        ax = axes[0] if by == "N" else axes[1]
        c = c.sort_values(by)
        style = "-" if spec["detection"] == "paper" else "--"
        ax.plot(c[by], c["N_i"], "o" + style, ms=3, label=f"$N_i$ ({spec['detection']})")
        ax.plot(c[by], c["N_c"], "s" + style, ms=3, label=f"$N_c$ ({spec['detection']})")
        ax.set_xscale("log")
        ax.set_xlabel("number of modes N per cylinder" if by == "N" else "step divisor n, dt = ((b2−a1)/C)/n")
        ax.set_ylabel("count in the window")
        ax.set_title(f"({'a' if by == 'N' else 'b'}) against {by}; Δe = {spec['delta_e'][0]} m³/N, "
                     f"t = 0–{spec['t_end_ms']} ms")
        ax.legend()
    fig.suptitle("Fig. 4 — impact clusters $N_c$ and single impacts $N_i$\n"
                 + caption(merged_spec([ctx.sweeps[s] for s in ctx.order])), fontsize=8)
    fig.tight_layout()
    return fig


WAVE_NOTE = ("The modal panels have no wave analogue: (a) against N — the wave solver has no modes; "
             "(b) against n — its step is fixed by CFL 1, dt = h/C; paper/refined detection — it has one "
             "event rule (impact and separation times located inside the step). The four modal entries "
             "of this figure are therefore one wave sweep.")


def _nc_trend(nc) -> str:
    """How N_c moves over the grids (coarse to fine): constant, within 5 %, or from/to."""
    lo, hi = int(nc.min()), int(nc.max())
    if lo == hi:
        return f"stays at {lo}."
    if hi - lo <= 0.05 * hi:
        return f"stays within {lo}–{hi}."
    return f"goes from {int(nc.iloc[0])} to {int(nc.iloc[-1])}."


def draw_wave(ctx):
    """One panel: N_i and N_c against the cell width h (mm), finer grids to the right."""
    sids = list(dict.fromkeys(ctx.order))
    spec = ctx.sweeps[sids[0]]
    c = ctx.table(sids[0], "counts")
    for sid in sids[1:]:                          # distinct wave sweeps (not in any config so far)
        c = c.merge(ctx.table(sid, "counts"), how="outer")
    c = c.assign(h_mm=c["h_um"].astype(float) / 1000).sort_values("h_mm", ascending=False)
    r = spec["radii"]
    fig, (ax, tx) = plt.subplots(1, 2, figsize=(9, 3.6), gridspec_kw={"width_ratios": [1.5, 1]})
    ax.plot(c["h_mm"], c["N_i"], "o-", ms=4, color="tab:blue", label="$N_i$, single impacts (contacts)")
    ax.plot(c["h_mm"], c["N_c"], "s--", ms=4, color="tab:red", label="$N_c$, impact clusters")
    for col, color, dy in (("N_i", "tab:blue", 5), ("N_c", "tab:red", 5)):
        for h, v in zip(c["h_mm"], c[col]):
            ax.annotate(f"{int(v)}", (h, v), xytext=(0, dy), textcoords="offset points", ha="center",
                        fontsize=7, color=color)
    bad = c[c["status"] != "complete"]
    if len(bad):
        ax.plot(bad["h_mm"], bad["N_i"], "o", ms=9, mfc="none", mec="red", mew=1.2, ls="none",
                label="status ≠ complete (counted to its stop)")
    ax.set_xscale("log")
    hs = c["h_mm"].to_numpy(float)
    ax.xaxis.set_major_locator(FixedLocator(hs))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xticklabels([f"{h:g}" for h in hs], fontsize=7)
    if hs.size > 1:
        ax.set_xlim(hs.max() * 1.35, hs.min() / 1.35)   # inverted: the grid refines to the right
    wi, wo = (r["b1"] - r["a1"]) * 1e3, (r["b2"] - r["b1"]) * 1e3      # wall thicknesses (mm)
    ax.set_xlabel(f"cell width h (mm); walls of {wi:g} + {wo:g} mm: {wi:g}/h + {wo:g}/h cells; finer grid →")
    ax.set_ylabel(f"count in 0–{spec['t_end_ms']} ms (log scale)")
    ax.set_yscale("log")                           # N_c ~ 40 and N_i ~ 1e3-1e4 on one axis
    ax.set_ylim(max(float(c["N_c"].min()), 1.0) / 2, max(float(c["N_i"].max()), 1.0) * 2.5)
    ax.set_title(f"$N_i$ and $N_c$ against the cell width h; Δe = {', '.join(f'{d:g}' for d in spec['delta_e'])} "
                 f"m³/N, t = 0–{spec['t_end_ms']} ms", fontsize=8.5)
    ax.legend(loc="center left", fontsize=7)
    tx.axis("off")
    coarse, fine = c.iloc[0], c.iloc[-1]
    if len(c) > 1:
        trend = (f"From h = {h_mm(coarse['h_um'])} to {h_mm(fine['h_um'])} mm, $N_i$ goes from {int(coarse['N_i'])} "
                 f"to {int(fine['N_i'])} (×{fine['N_i'] / max(coarse['N_i'], 1):.2f}) while $N_c$ "
                 + _nc_trend(c["N_c"]))
    else:
        trend = f"One grid only: $N_i$ = {int(fine['N_i'])}, $N_c$ = {int(fine['N_c'])}."
    why = ("$N_i$ is not converged in h: every impact leaves two sharp fronts that never decay (no damping, "
           "equal impedances), so the continuum solution gains structure down to the cell size and a finer "
           "grid resolves more short contacts. $N_c$, the count of clusters, is the grid-independent quantity "
           "(docs/methods/wave-solver.md, Known limits).")
    body = "\n\n".join("\n".join(textwrap.wrap(p, 58)) for p in (trend, why, WAVE_NOTE))
    tx.text(0.0, 1.0, body, transform=tx.transAxes, ha="left", va="top", fontsize=7.2, linespacing=1.25)
    fig.suptitle("Fig. 4 — impact clusters $N_c$ and single impacts $N_i$ against the grid of the wave solver\n"
                 + caption(merged_spec([ctx.sweeps[s] for s in sids])), fontsize=8)
    fig.tight_layout()
    return fig
