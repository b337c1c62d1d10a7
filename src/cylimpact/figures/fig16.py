"""Fig. 16 (beyond the paper): the finite-size Lyapunov exponent lambda(delta) at the paper's named
clearances, per resolution of this method, with delta_q and the converged verdicts.

One panel per clearance of the figure's sweep: lambda(delta_n) (1/s, symmetric-log axis, linear
below 1 1/s) against delta_n ((J/m)^(1/2), the twins' energy norm) with its batch error, one curve per
resolution: the default run's own resolution (fsle.csv, fsle_curves.h5 of the sweep), and, when the
convergence study exists (`snakemake dynamics`: results/analysis/dynamics/<key>/), every resolution it ran
(coarse light, fine dark).  Filled markers: levels read (visited by >= min_visits pairs, at or above
delta_q); hollow: not read.  Triangles along the top: levels the pairs left only by jumps (lambda =
inf).  Dashed verticals: delta_q of each resolution (piecewise isometries: the wave solver; below it a
pair's distance cannot change).  Shaded: the range where the two finest resolutions agree (the
converged range).  Each panel's title: the converged answer (chaotic at scales >= delta* with lambda,
regular, or not converged with the resolutions tried), else the default run's verdict.  When the study
ran the wave solver's sub-step switch (a variant): its curves dotted with squares (warm colours), its
converged class and whether its Benettin exponent converged in h in the title; each study curve's label
carries its run's Benettin exponent (1/s) when the study measured it.

Options (``figures.fig16.options``): none.
"""

from __future__ import annotations

import textwrap

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from cylimpact.analysis.dynamics_stage import admissible, dynamics_settings, jump_levels, result_from_arrays
from cylimpact.config.layout import CONVERGENCE_FILES
from cylimpact.figures.resolution import coarse_to_fine, short_label, spec_of_run
from cylimpact.figures.style import caption_lines
from cylimpact.io.dynamics import read_fsle_curves

CLASS_COLOURS = {"chaotic": "tab:red", "regular": "tab:blue", "not converged": "0.35"}


def _runs(ctx, sid):
    """[(row, arrays)] of the figure's own sweep under this solver."""
    table = ctx.table(sid, "fsle")
    curves = read_fsle_curves(f"results/analysis/{sid}/fsle_curves.h5")
    return [(r, curves[int(r.run)]) for r in table.itertuples()]


def _study(ctx):
    """(convergence rows of this solver, [(row, arrays)] of its runs) or (None, []) without the study."""
    found = {name: f for f in ctx.files for name in CONVERGENCE_FILES if f.endswith("/" + name)}
    if len(found) < len(CONVERGENCE_FILES):
        return None, []
    conv = pd.read_csv(found[CONVERGENCE_FILES[0]])
    conv = conv[conv["solver"].astype(str) == ctx.solver]
    if "variant" not in conv:
        conv = conv.assign(variant="")
    conv = conv.assign(variant=conv["variant"].fillna("").astype(str))
    curves = read_fsle_curves(found[CONVERGENCE_FILES[1]])
    runs = [(pd.Series(c["attrs"]), c) for c in curves.values() if str(c["attrs"]["solver"]) == ctx.solver]
    return conv, runs


def _is_substep(row) -> bool:
    return str(row.get("detection", "")) == "substep"


def _draw_curve(ax, row, arr, settings, colour, label, substep=False):
    res = result_from_arrays(arr, float(row["delta_q"]))
    x = res.levels[:-1] * np.sqrt(res.ratio)                 # the level's geometric middle
    ok, jumps = admissible(res, settings), jump_levels(res, settings)
    lam, err = np.where(np.isfinite(res.lam), res.lam, np.nan), np.where(np.isfinite(res.err), res.err, np.nan)
    ax.plot(x, np.where(ok, lam, np.nan), ":" if substep else "-", lw=0.9, color=colour)   # joined across consecutive levels read
    ax.errorbar(x[ok], lam[ok], yerr=err[ok], fmt="s" if substep else "o", ms=3.2, capsize=2, color=colour, label=label)
    vis = (res.visits > 0) & ~ok & np.isfinite(lam)
    ax.plot(x[vis], lam[vis], "o", ms=3.2, mfc="none", color=colour, alpha=0.6)
    if jumps.any():
        ax.plot(x[jumps], np.full(jumps.sum(), 0.97), "^", ms=5, color=colour, transform=ax.get_xaxis_transform(),
                clip_on=False)
    dq = float(row["delta_q"])
    if np.isfinite(dq) and not substep:
        ax.axvline(dq, color=colour, ls="--", lw=0.8)


def _benettin_label(r) -> str:
    lam, err = float(r.get("benettin_per_s", np.nan)), float(r.get("benettin_err_per_s", np.nan))
    return f", Benettin {lam:.3g} ± {err:.2g}" if np.isfinite(lam) else ""


def _panel(ax, de, own, study_runs, conv_row, settings, sub_row=None):
    items = [(r, a) for r, a in study_runs if abs(float(r["delta_e"]) - de) < 1e-9]
    items = sorted(items, key=lambda ra: coarse_to_fine(ra[0]))
    cmap, cmap_sub = plt.get_cmap("viridis"), plt.get_cmap("autumn")
    mine = {short_label(r._asdict()) for r, _ in own}
    for sub in (False, True):                                # the study (it repeats the default run's resolution)
        these = [(r, a) for r, a in items if _is_substep(r) == sub]
        for j, (r, a) in enumerate(these):
            lab = short_label(r)
            shade = 0.85 * (1 - j / max(len(these) - 1, 1))
            tag = (" (sub-step switch)" if "sub-step" not in lab else "") if sub else " (= default run)" if lab in mine else ""
            label = lab + tag + _benettin_label(r)
            _draw_curve(ax, r, a, settings, (cmap_sub(0.75 * shade) if sub else cmap(shade)), label, substep=sub)
    if not items:
        for r, a in own:
            _draw_curve(ax, pd.Series(r._asdict()), a, settings, "tab:orange", f"{short_label(r._asdict())} (default run)")
    if conv_row is not None and np.isfinite(conv_row["scale_lo"]):
        ax.axvspan(float(conv_row["scale_lo"]), float(conv_row["scale_hi"]),
                   color=CLASS_COLOURS.get(str(conv_row["class"]), "0.8"), alpha=0.12, lw=0)
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylim(0.0, None)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel(r"$\delta$ ((J/m)$^{1/2}$)")
    ax.set_ylabel(r"$\lambda(\delta)$ (1/s)")
    if conv_row is not None:
        head = f"Δe = {de:g}: {conv_row['class']}"
        body = str(conv_row["text"])
        if sub_row is not None:
            ben = str(sub_row.get("benettin", "") or "")
            agree = "two finest h agree" if bool(sub_row["benettin_agree"]) else "two finest h differ"
            body += f" | sub-step switch: {sub_row['class']}" + (f"; its Benettin exponent: {agree}" if ben and ben != "nan" else "")
        colour = CLASS_COLOURS.get(str(conv_row["class"]), "k")
    else:
        verdicts = "; ".join(f"{r.verdict}" for r, _ in own)
        head, body, colour = f"Δe = {de:g}: {verdicts} (one resolution)", "; ".join(str(r.text) for r, _ in own), "k"
    ax.set_title(head + "\n" + textwrap.fill(body, 62), fontsize=6.5, color=colour)
    ax.legend(fontsize=5.5, loc="lower left", frameon=False)


KEY = [Line2D([], [], ls="-", marker="o", ms=3.2, color="0.3", label="λ(δ) ± batch error, level read (≥ min_visits pairs, ≥ δ_q)"),
       Line2D([], [], ls=":", marker="s", ms=3.2, color="tab:orange", label="sub-step switch (study variant)"),
       Line2D([], [], ls="", marker="o", ms=3.2, mfc="none", color="0.3", label="visited, not read"),
       Line2D([], [], ls="", marker="^", ms=5, color="0.3", label="left only by jumps (λ = ∞), at the top"),
       Line2D([], [], ls="--", color="0.3", label="δ_q (quantisation scale)"),
       Patch(color="0.6", alpha=0.25, label="converged range (two finest resolutions agree)")]


def _common_axes(axes, runs, settings):
    """One δ range (the visited levels of every curve) and one λ range for every panel."""
    lo, top = float(settings["delta_max"]), 10.0
    for r, a in runs:
        v = np.asarray(a["visits"]) > 0
        lv = np.asarray(a["levels"], float)[:-1]
        if v.any():
            lo = min(lo, float(lv[v].min()))
        lam, err = np.asarray(a["lam"], float), np.asarray(a["err"], float)
        fin = v & np.isfinite(lam)
        if fin.any():
            top = max(top, float(np.nanmax(lam[fin] + np.nan_to_num(err[fin]))))
    for ax in axes:
        ax.set_xlim(lo / 1.5, float(settings["delta_max"]) * 1.5)
        ax.set_ylim(0.0, top * 3)


def draw(ctx):
    sid = ctx.order[0]
    spec = ctx.sweeps[sid]
    settings = dynamics_settings(ctx.analysis)
    own = _runs(ctx, sid)
    conv, study_runs = _study(ctx)
    des = sorted({float(r.delta_e) for r, _ in own})
    n = len(des)
    ncol = min(3, n)
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.0 * ncol, 3.9 * nrow), squeeze=False, layout="constrained")
    for k, de in enumerate(des):
        cr, sr = None, None
        if conv is not None:
            m = conv[np.abs(conv["delta_e"].to_numpy(float) - de) < 1e-9]
            main, sub = m[m["variant"] == ""], m[m["variant"] == "substep"]
            cr = main.iloc[0] if len(main) else None
            sr = sub.iloc[0] if len(sub) else None
        _panel(axes.flat[k], de, [(r, a) for r, a in own if abs(float(r.delta_e) - de) < 1e-9], study_runs, cr, settings,
               sr)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    _common_axes(list(axes.flat)[:n], own + study_runs, settings)
    fig.legend(handles=KEY, loc="outside lower center", ncol=len(KEY), fontsize=7, frameon=False)
    solver = spec_of_run(spec)
    first = own[0][0] if own else None
    window = (f"{settings['pairs_per_start']} pairs per initial separation started over {float(first.t_first_s) * 1e3:.0f}–"
              f"{spec['t_end_ms']:g} ms, each up to {float(first.t_cap_s) * 1e3:g} ms or the top of the ladder "
              f"({settings['delta_min']:g}–{settings['delta_max']:g} (J/m)$^{{1/2}}$, r = {settings['ratio']:g}); "
              f"a level is read with ≥ {settings['min_visits']} pairs") if first is not None else ""
    labels = {short_label(r): coarse_to_fine(r) for r, _ in study_runs}
    study = ("convergence study (snakemake dynamics): " + (", ".join(sorted(labels, key=labels.get)) or "none")
             + "; titles: the converged answer (two finest resolutions)"
             if conv is not None else "convergence study not run (snakemake dynamics): one resolution, no converged verdict")
    fig.suptitle("Fig. 16 (beyond the paper) — finite-size Lyapunov exponent λ(δ) of pairs of the "
                 f"{solver.noun} at the paper's named clearances\n"
                 + caption_lines(spec, f"{window}; {study}", width=160), fontsize=8)
    return fig
