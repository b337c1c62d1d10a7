"""Fig. 13: the delay embeddings of Fig 12 after a rotation, seen edge-on to show the band's width.

Same points as Fig 12 (options.show_delta_e, max_points).  The default view is
data-driven: the principal axes of the latest quarter of each panel's points (the
least transient part) are computed and the line of sight is put along the second one, so the loop (spanned by the first two axes) is
seen edge-on and the apparent width of the band is its spread along the third axis;
that rms spread (of the latest quarter) is printed in each panel title (a torus/band that "widens with the
clearance", as the paper says, shows as a growing number).  The W axes keep equal
limits so the view direction is geometric.

Options (``figures.fig13.options``):
  show_delta_e: [..]       Delta_e of the panels (default: the first four of the sweep)
  max_points: 50000        delay vectors drawn per panel
  view: pca | [elev, azim] (default pca)
"""

from __future__ import annotations

from cylimpact.figures.analysis_helpers import draw_embeddings


def draw(ctx):
    return draw_embeddings(ctx, 13, rotated=True)
