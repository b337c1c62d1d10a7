"""Fig. 14: information dimension D_I (= D1) of the delay-embedded Ue2 against Delta_e.

(a) D1 from box counting of the last ``analysis.dimension_points`` 3-D delay vectors
(tau = analysis.embedding_tau_ms) with its error bar (dimension.csv ``D1_err``: the
larger of the local-slope scatter in the fit region and the region sensitivity; it
does not include the finite-N bias), nolds' correlation dimension D2 of the same
series as a second series (D1 >= D2 must hold for any measure), and the paper's
D_I ~ 2.0 for Delta_e < 1.0 as a grey reference segment.  Runs whose status is not
'complete' (chatter guard) are circled in red.
(b) The local slopes dI/dln(1/eps) of every run's box-counting curve
(dimension_curves.h5), the fit region drawn thick: a D1 is only meaningful where the
slope has a plateau.

Options (``figures.fig14.options``): none.
"""

from __future__ import annotations

import json

import matplotlib.pyplot as plt
import numpy as np

from cylimpact.figures.analysis_helpers import NOT_COMPLETE_STYLE
from cylimpact.figures.style import caption

DE = r"$\Delta_e$ (m$^3$/N)"


def draw(ctx):
    sid = ctx.order[0]
    spec = ctx.sweeps[sid]
    d = ctx.table(sid, "dimension").sort_values("delta_e")
    curves = ctx.curves(sid)
    fig, (ax, axs) = plt.subplots(1, 2, figsize=(10.5, 4.8), gridspec_kw={"width_ratios": [1.1, 1]})
    ax.errorbar(d["delta_e"], d["D1"], yerr=d["D1_err"], fmt="o-", ms=4, capsize=3, lw=0.9,
                label=r"$D_1$ (box counting) ± error")
    ax.plot(d["delta_e"], d["D2_nolds"], "s--", ms=4, lw=0.8, color="tab:orange",
            label=r"$D_2$ (nolds corr_dim, Grassberger–Procaccia)")
    x0 = min(float(d["delta_e"].min()), 0.0)
    ax.hlines(2.0, x0, 1.0, colors="0.4", lw=2.5, alpha=0.45, label=r"paper: $D_I \approx 2.0$ for $\Delta_e < 1.0$")
    bad = d[d["status"] != "complete"]
    if len(bad):
        ax.plot(bad["delta_e"], bad["D1"], **NOT_COMPLETE_STYLE, label=f"status ≠ complete ({len(bad)})")
    viol = d[~d["D1_ge_D2"].astype(bool)]
    if len(viol):
        ax.plot(viol["delta_e"], viol["D2_nolds"], "x", color="red", ms=7, label=r"$D_1+\sigma < D_2$ (inconsistent)")
    ax.set_xlabel(DE)
    ax.set_ylabel("dimension (–)")
    lo = min(1.0, np.nanmin(np.r_[d["D1"] - d["D1_err"], d["D2_nolds"]]) - 0.2)
    hi = max(3.0, np.nanmax(np.r_[d["D1"] + d["D1_err"], d["D2_nolds"]]) + 0.5)
    ax.set_ylim(lo, hi)
    ax.axhline(3.0, color="0.6", lw=0.6, ls=":")
    ax.text(0.99, 3.0, "embedding dimension 3", transform=ax.get_yaxis_transform(), ha="right", va="bottom",
            fontsize=6.5, color="0.4")
    ax.set_title(r"(a) $D_I$ against $\Delta_e$")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=7, frameon=False)
    cmap = plt.get_cmap("viridis")
    des = sorted(float(c["attrs"]["delta_e"]) for c in curves.values())
    for k, c in sorted(curves.items(), key=lambda kv: float(kv[1]["attrs"]["delta_e"])):
        x, s = np.asarray(c["log_inv_eps"]), np.asarray(c["local_slope"])
        xm = 0.5 * (x[1:] + x[:-1])
        de = float(c["attrs"]["delta_e"])
        col = cmap(des.index(de) / max(len(des) - 1, 1) * 0.9)
        axs.plot(xm, s, "-", lw=0.8, color=col, alpha=0.8)
        i0, i1 = json.loads(c["attrs"]["region"]) if isinstance(c["attrs"]["region"], str) else c["attrs"]["region"]
        axs.plot(xm[i0:i1], s[i0:i1], "-", lw=2.2, color=col,
                 label=f"Δe = {de:g}: $D_1$ = {float(c['attrs']['D1']):.2f}")
    axs.axhline(2.0, color="0.4", lw=1.5, alpha=0.4)
    axs.set_xlabel(r"ln(1/ε), ε = box size / largest coordinate range (–)")
    axs.set_ylabel(r"local slope dI/dln(1/ε) (–)")
    axs.set_ylim(0, 3.5)
    axs.set_title("(b) local slopes of the information curve (thick: fit region)")
    axs.legend(loc="upper left", fontsize=6.5, ncol=2 if len(curves) > 5 else 1)
    npts = ",".join(sorted({f"{int(v):,}" for v in d["n_points"]}))
    tau = float(d["tau_s"].iloc[0]) * 1e3 if len(d) else float("nan")
    fig.suptitle("Fig. 14 — information dimension $D_I$ of the reconstructed attractor against the clearance\n"
                 + caption(spec, f"3-D delay embedding of $U_{{e2}}$, τ = {tau:.4g} ms, {npts} points, "
                                 f"t = {spec['series'].get('t0_ms', 0)}–{spec['t_end_ms']} ms"), fontsize=8)
    fig.tight_layout()
    return fig
