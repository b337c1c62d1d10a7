"""Fig. 12: the phase portrait in a 3-D delay embedding, W1 = Ue2(t), W2 = Ue2(t+tau), W3 = Ue2(t+2 tau).

tau = analysis.embedding_tau_ms (0.0864 ms, the paper's), rounded to a whole number of
series samples (embedding.tau_to_samples; it refuses a rounding error above 5 %).  One
3-D panel per Delta_e of ``options.show_delta_e`` (the sweep is shared with Figs 13 and
14); the last ``max_points`` delay vectors (a contiguous stretch ending at t_end, the
same end as the D1 points of Fig 14) are drawn as one thin line.  Runs stopped early
by the chatter guard are embedded up to their stop and flagged in red.

Options (``figures.fig12.options``):
  show_delta_e: [..]       Delta_e of the panels (default: the first four of the sweep)
  max_points: 50000        delay vectors drawn per panel
  view: [elev, azim]       degrees (default [25, -60])
"""

from __future__ import annotations

from cylimpact.figures.analysis_helpers import draw_embeddings


def draw(ctx):
    return draw_embeddings(ctx, 12, rotated=False)
