"""Snakemake script of rule figure: render one figure from the stage outputs it reads."""
import json
import os

from cylimpact.figures.style import FigureContext, render

sm = snakemake  # noqa: F821
with open(sm.log[0], "w") as log:
    ctx = FigureContext(sm.params.fig, dict(sm.params.entry), dict(sm.params.sweeps), list(sm.params.order),
                        list(sm.input.data), dict(sm.params.analysis),
                        {**json.loads(os.environ.get("CYLIMPACT_PROVENANCE", "{}")), **dict(sm.params.provenance)},
                        solver=sm.params.solver)
    render(ctx, sm.output.png, sm.output.pdf)
    print(f"rendered {sm.output.png} and {sm.output.pdf}", file=log)
