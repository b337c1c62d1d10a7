"""Fig. 4: N_c and N_i against N (a) and against n (b) at Delta_e = 0.5."""

from __future__ import annotations

import matplotlib.pyplot as plt

from cylimpact.figures.style import caption


def draw(ctx):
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
    fig.suptitle("Fig. 4 — impact clusters $N_c$ and single impacts $N_i$\n" + caption(ctx.sweeps[ctx.order[0]]),
                 fontsize=8)
    fig.tight_layout()
    return fig
