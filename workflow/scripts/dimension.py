"""Snakemake script of rule dimension: D1 by box counting (and nolds' D2) of each run's embedding."""
from cylimpact.analysis_io import read_sweep, write_dimension_curves
from cylimpact.analysis_pipeline import dimensions
from cylimpact.atomic_io import write_csv
from cylimpact.pipeline import set_threads

sm = snakemake  # noqa: F821
set_threads(sm.threads)
with open(sm.log[0], "w") as log:
    runs = read_sweep(sm.input.sims, dict(sm.params.spec))
    table, curves = dimensions(runs, float(sm.params.tau_ms) * 1e-3, int(sm.params.dim), int(sm.params.n_points))
    write_csv(table, sm.output.table)
    write_dimension_curves(sm.output.curves, curves, runs)
    print(table.to_string(), file=log)
