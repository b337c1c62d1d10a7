"""Fig. 10: spectra along the route periodic -> quasi-periodic -> chaotic, one panel per Delta_e.

Hann-windowed single-sided amplitude spectra of Ue2 (the outer cylinder's interface,
as in the paper; Ue1 by option) after the transient cut, log amplitude, 0 < f <= f_max
(or the Nyquist frequency if lower); f_T, f_o, f_i dotted.

Peak labels (analysis_helpers.f1_f2, peak_names):
  f1 = the largest peak between 1 and 3 kHz (peaks.csv ``f1_hz``);
  f2 = the largest peak with 1.25 f1 < f < 2.5 f1 that is not the harmonic 2 f1
       (|f - 2 f1| > tol); the paper's second basic frequency, growing out of 2 f1,
       with f2/f1 falling from 2 to 8/5 by Delta_e = 1.5;
  every other peak of peaks.csv (the 12 largest local maxima of the spectrum, above
  1e-3 of the maximum) is named as the lowest-order combination p f1 + q f2
  (|p| + |q| <= 4) within tol = max(2 bins, 1.5 % of f1) by spectra.name_peaks; a
  peak within tol of the total cylinder's third root (12 738.6 Hz) is named as
  that mode.  Without an f2 only the harmonics k f1 are named.  Unnamed peaks get a
  small grey mark.  Labels that would overlap are stacked, and dropped if three
  levels are full.

Options (``figures.fig10.options``):
  quantity: Ue2 | Ue1   (default Ue2)
  f_max_hz: 20000
  f2_min_rel: 0.05      (smallest f2 peak, relative to the f1 peak)
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from cylimpact.figures.analysis_helpers import (analysed_from_ms, display_band, f1_f2, label_peaks, log_limits,
                                                mark_base_freqs, name_tolerance, peak_names)
from cylimpact.figures.analysis_helpers import spectrum_inputs
from cylimpact.figures.style import UNITS, caption_lines

QNAME = {"Ue1": "$U_{e1}$", "Ue2": "$U_{e2}$"}


def draw(ctx):
    opt, q, f_max, sid, spec, sp, pk, runs = spectrum_inputs(ctx, "delta_e")
    n = len(runs)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.3 + 2.1 * n), sharex=True, squeeze=False)
    axes = axes[:, 0]
    bands = [display_band(sp[(k, q)][0], sp[(k, q)][1], f_max) for k in runs]
    ylim = log_limits([b[1] for b in bands], top_factor=60.0)
    ratios, todo = [], []
    for i, (k, ax, (fd, ad, f_top)) in enumerate(zip(runs, axes, bands)):
        attrs = sp[(k, q)][2]
        de = float(attrs["delta_e"])
        ax.semilogy(fd, ad, lw=0.6, color="tab:blue")
        rows = pk[(pk.run == k) & (pk.quantity == q)].sort_values("amplitude", ascending=False)
        res = float(rows.resolution_hz.iloc[0]) if len(rows) else float(fd[1] - fd[0])
        f1 = float(rows.f1_hz.iloc[0]) if len(rows) else float("nan")
        tol = name_tolerance(res, f1) if np.isfinite(f1) else 0.0
        f1, f2 = f1_f2(rows, tol, f2_min_rel=float(opt.get("f2_min_rel", 0.05))) if len(rows) else (f1, np.nan)
        shown = rows[(rows.freq_hz > 0) & (rows.freq_hz <= f_top)]
        names = peak_names(shown.freq_hz.to_numpy(), f1, f2, tol) if np.isfinite(f1) else [""] * len(shown)
        txt = f"$f_1$ = {f1:.0f} Hz" if np.isfinite(f1) else "no peak in 1–3 kHz"
        if np.isfinite(f2):
            txt += f", $f_2$ = {f2:.0f} Hz, $f_2/f_1$ = {f2 / f1:.3f}"
        else:
            txt += ", no independent $f_2$"
        ratios.append(f2 / f1 if np.isfinite(f1) and np.isfinite(f2) else np.nan)
        box = ax.text(0.995, 0.96, f"({'abcdefghij'[i]}) $\\Delta_e$ = {de:g} m$^3$/N: {txt}",
                transform=ax.transAxes, ha="right", va="top", fontsize=7.5,
                bbox=dict(fc="white", ec="0.7", alpha=0.9, pad=2))
        mark_base_freqs(ax, text=False, legend=True)
        ax.plot([], [], "v", ms=3, color="k", label="named peak")
        ax.plot([], [], "v", ms=2.5, color="0.6", label="unnamed peak")
        ax.set_ylim(*ylim)
        ax.set_xlim(0, f_top)
        ax.set_ylabel(f"|{QNAME[q]}| (m$^3$/N)")
        leg = ax.legend(loc="lower right", fontsize=6.5, ncol=5, handlelength=1.5, columnspacing=1.0)
        todo.append((ax, shown, names, [box, leg]))
    axes[-1].set_xlabel(UNITS["f"])
    t_cut = analysed_from_ms(pk, ctx.analysis.get("transient_ms", "?"))
    fig.suptitle(f"Fig. 10 — spectra of {QNAME[q]} along the route periodic → quasi-periodic → chaotic; "
                 "$f_1$ = largest peak in 1–3 kHz, $f_2$ = largest non-harmonic peak in (1.25, 2.5) $f_1$\n"
                 + caption_lines(spec, f"Hann window, analysed from t = {t_cut} ms to {spec['t_end_ms']} ms, "
                                       f"resolution {res:.3g} Hz", width=150), fontsize=8)
    fig.tight_layout(h_pad=0.4)
    for ax, shown, names, obstacles in todo:      # labels last: they need the final layout
        fr, am = shown.freq_hz.to_numpy(), shown.amplitude.to_numpy()
        done = label_peaks(ax, fr, am, names, obstacles)
        rest = [j for j in range(len(fr)) if j not in done]
        ax.plot(fr[rest], am[rest], "v", ms=2.5, color="0.6", zorder=3)
    return fig
