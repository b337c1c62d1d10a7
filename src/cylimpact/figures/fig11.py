"""Fig. 11: intermittency near Δe = 2.725 — U_e2 over a long window, bursts marked.

One row per run (Δe ascending).  Left: the whole record of U_e2 (min/max-decimated, so a 200 ms
record draws fast and keeps every extremum) with its local amplitude envelope (running max and
min over `envelope_ms`, grey); right: an enlargement of `zoom_ms` around the start of the burst
that follows the longest quiet interval, so the regular oscillation and its interruption can be
seen cycle by cycle (the enlarged span is boxed on the left).  All rows share their axes.

Bursts (the paper gives no rule; ours, stated on the figure): between impacts the outer cylinder
oscillates freely (regular motion); a burst is an episode of impacts — impacts of the event table
closer than `episode_gap_ms` are one episode — which disturbs that oscillation.  Each burst is
shaded from its first impact to its last separation (at least `min_burst_ms` wide so short ones
stay visible); ticks under the axes are the impacts.  For each burst the relative change of the
local amplitude across it, |A_after/A_before − 1| (A: median envelope width over `envelope_ms`
before the first impact and after the last separation), is computed, and bursts changing the
amplitude by more than `tolerance` are shaded darker ("the local amplitude departs from the
periodic envelope").  Counts per row: bursts, strong bursts, fraction of time in bursts after
the transient (the paper: "as the clearance decreases, the bursts occur more frequently").

options (config entry `options`, all optional):
  envelope_ms    : running window of the local amplitude (default 2.0, ~3 periods at 1524 Hz).
  episode_gap_ms : impacts closer than this form one burst (default 2.0).
  tolerance      : relative amplitude change that makes a burst "strong" (default 0.25).
  min_burst_ms   : minimum drawn width of a burst (default 0.3).
  zoom_ms        : width of the enlargement (default 10; 0 disables the right column).
  transient_ms   : start of the statistics (default analysis.transient_ms).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle
from scipy.ndimage import maximum_filter1d, minimum_filter1d

from cylimpact.figures.series_helpers import (UE2_COLOR, all_runs, caption_lines, contact_intervals, line, ms, run_params,
                                             run_resolution, status_note)
from cylimpact.figures.style import UNITS

WEAK, STRONG = "#fee0b6", "#f1a340"


def running_envelope(t_ms, y, width_ms):
    """Running max and min of y over a centred window of width_ms (NaN samples dropped)."""
    t_ms = np.asarray(t_ms, float)
    y = np.asarray(y, float)
    ok = np.isfinite(t_ms) & np.isfinite(y)
    t_ms, y = t_ms[ok], y[ok]
    if t_ms.size < 2:
        return t_ms, y, y
    dt = float(np.median(np.diff(t_ms)))
    size = max(1, int(round(width_ms / dt)))
    return t_ms, maximum_filter1d(y, size, mode="nearest"), minimum_filter1d(y, size, mode="nearest")


def bursts(ti_ms, ts_ms, gap_ms):
    """[(start, end)] of impact episodes: contacts whose free flight is shorter than gap_ms are joined."""
    out = []
    for a, b in zip(ti_ms, ts_ms):
        if out and a - out[-1][1] < gap_ms:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def amplitude_change(t_env, width, a, b, span_ms):
    """|A_after/A_before − 1| across the burst (a, b), or NaN when one side is missing."""
    before = width[(t_env >= a - span_ms) & (t_env < a)]
    after = width[(t_env > b) & (t_env <= b + span_ms)]
    if before.size == 0 or after.size == 0 or np.median(before) <= 0:
        return np.nan
    return abs(np.median(after) / np.median(before) - 1.0)


def draw(ctx):
    opts = dict(ctx.entry.get("options") or {})
    env_ms = float(opts.get("envelope_ms", 2.0))
    gap_ms = float(opts.get("episode_gap_ms", 2.0))
    tol = float(opts.get("tolerance", 0.25))
    min_w = float(opts.get("min_burst_ms", 0.3))
    zoom = float(opts.get("zoom_ms", 10.0))
    t_from = float(opts.get("transient_ms", (ctx.analysis or {}).get("transient_ms", 0.0)))
    items = sorted(all_runs(ctx), key=lambda it: float(it[2].params["delta_e"]))
    n = len(items)
    t_end = max((float(ms(r.series["t"][-1])) for _, _, r in items if r.series.get("t") is not None
                 and r.series["t"].size), default=0.0)
    use_zoom = zoom > 0 and t_end > 2 * zoom
    fig, axes = plt.subplots(n, 2 if use_zoom else 1, figsize=(12, 1.5 + 1.9 * n), squeeze=False,
                             sharey=True, gridspec_kw={"width_ratios": [3.2, 1]} if use_zoom else None)
    for ax in axes[1:, 0]:
        ax.sharex(axes[0, 0])
    for ax_row, (sid, k, run) in zip(axes, items):
        ax = ax_row[0]
        p = run_params(run)
        s = run.series
        ti, ts = contact_intervals(run)
        ti, ts = ms(ti), ms(ts)
        eps = bursts(ti, ts, gap_ms)
        txt = f"{ti.size} impacts"
        zoom_at = None
        if "Ue2" in s:
            t_env, hi, lo = running_envelope(ms(s["t"]), s["Ue2"], env_ms)
            width = hi - lo
            strong = []
            for a, b in eps:
                ch = amplitude_change(t_env, width, a, b, env_ms * 2)
                strong.append(bool(np.isfinite(ch) and ch > tol))
                b2 = max(b, a + min_w)
                for axx in ax_row:
                    axx.axvspan(a, b2, color=STRONG if strong[-1] else WEAK, lw=0, zorder=0)
            line(ax, s["t"], s["Ue2"], color=UE2_COLOR, lw=0.4, max_points=8000)
            te, he = (t_env, hi) if t_env.size <= 8000 else (t_env[:: t_env.size // 4000 + 1],
                                                              hi[:: t_env.size // 4000 + 1])
            le = lo if t_env.size <= 8000 else lo[:: t_env.size // 4000 + 1]
            ax.plot(te, he, color="0.3", lw=0.7)
            ax.plot(te, le, color="0.3", lw=0.7)
            after = [(a, b) for a, b in eps if b >= t_from]
            busy = sum(min(b, t_end) - max(a, t_from) for a, b in after)
            span = max(t_end - t_from, 1e-12)
            n_strong = sum(st for (a, b), st in zip(eps, strong) if b >= t_from)
            txt = (f"after {t_from:g} ms: {len(after)} burst{'s' * (len(after) != 1)} ({n_strong} with an amplitude "
                   f"change > {100 * tol:.0f}%), {100 * busy / span:.0f}% of the time; {ti.size} impacts in all")
            # zoom: the burst after the longest quiet interval (after the transient)
            quiet = [(eps[j][0] - eps[j - 1][1], eps[j][0]) for j in range(1, len(eps)) if eps[j][0] >= t_from]
            if quiet:
                zoom_at = max(quiet)[1]
            elif eps:
                zoom_at = eps[-1][0]
        ax.text(0.995, 0.95, txt, transform=ax.transAxes, ha="right", va="top", fontsize=7,
                bbox=dict(fc="white", ec="0.7", lw=0.4, alpha=0.85, pad=1.2))
        if ti.size:
            for axx in ax_row:
                axx.vlines(ti, -0.09, -0.02, transform=axx.get_xaxis_transform(), color="k", lw=0.6, clip_on=False)
        ax.set_ylabel(UNITS["Ue2"])
        ax.set_title(f"Δe = {p['delta_e']:g} m³/N ({run_resolution(run)}){status_note(run)}", loc="left",
                     fontsize=8.5)
        for axx in ax_row:
            axx.tick_params(axis="x", pad=8)
        if use_zoom:
            z = ax_row[1]
            if zoom_at is None:
                zoom_at = t_end / 2
            z0 = min(max(zoom_at - 0.4 * zoom, 0.0), t_end - zoom)
            if "Ue2" in s:
                tt = ms(s["t"])
                sel = (tt >= z0) & (tt <= z0 + zoom)
                z.plot(tt[sel], s["Ue2"][sel], color=UE2_COLOR, lw=0.6)
            z.set_xlim(z0, z0 + zoom)
            z.set_title(f"enlarged: {z0:.1f}–{z0 + zoom:.1f} ms", fontsize=8, loc="left")
            z.tick_params(labelleft=False)
            ax.add_patch(Rectangle((z0, 0.0), zoom, 1.0, transform=ax.get_xaxis_transform(), fill=False,
                                   ec="k", lw=0.8, ls="--", zorder=5))
    lo_, hi_ = axes[0, 0].get_ylim()
    axes[0, 0].set_ylim(lo_, hi_ + 0.35 * (hi_ - lo_))
    axes[-1, 0].set_xlim(0, t_end)
    for ax in axes[-1]:
        ax.set_xlabel(UNITS["t"])
    spec = ctx.sweeps[ctx.order[0]]
    fig.suptitle("Fig. 11 — intermittency near Δe = 2.725 m³/N: free (regular) oscillation of $U_{e2}$ "
                 "interrupted by bursts of impacts\n" + caption_lines(spec, width=150)
                 + f"\nshaded: bursts = impacts closer than {gap_ms:g} ms (darker: local amplitude changes by > "
                 f"{100 * tol:.0f}% across the burst); grey: running max/min over {env_ms:g} ms; ticks: impacts"
                 + ("; dashed box: enlarged span" if use_zoom else ""), fontsize=8.5)
    fig.tight_layout(h_pad=1.2)
    return fig
