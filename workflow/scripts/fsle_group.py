"""Snakemake script of rule fsle_group: lambda(delta) of one clearance's runs at every resolution of a
convergence sweep of a piecewise isometry, their pairs started on common levels."""
from cylimpact.pipeline.dynamics import fsle_group
from cylimpact.pipeline.threads import set_threads

sm = snakemake  # noqa: F821
set_threads(sm.threads)
with open(sm.log.log, "w") as log:
    fsle_group(dict(sm.params.spec), dict(sm.params.group), dict(sm.params.analysis), sm.output[0], log=log,
               timings_path=sm.log.timings)
