"""Snakemake script of rule dimension: D1 by box counting (and nolds' D2) of each run's embedding."""
from cylimpact.io.analysis import write_dimension_curves
from cylimpact.io.runs import read_sweep
from cylimpact.analysis.sweep import dimensions
from cylimpact.io.atomic import write_csv
from cylimpact.pipeline.threads import set_threads

sm = snakemake  # noqa: F821
set_threads(sm.threads)
with open(sm.log[0], "w") as log:
    runs = read_sweep(sm.input.sims, dict(sm.params.spec))
    table, curves = dimensions(runs, float(sm.params.tau_ms) * 1e-3, int(sm.params.dim), int(sm.params.n_points))
    write_csv(table, sm.output.table)
    write_dimension_curves(sm.output.curves, curves, runs)
    print(table.to_string(), file=log)
