"""Snakemake script of rule counts: N_i, N_c and the cluster table of every run of a sweep."""
from cylimpact.io.runs import read_sweep
from cylimpact.analysis.sweep import counts_and_clusters, reference_period
from cylimpact.io.atomic import write_csv

sm = snakemake  # noqa: F821
spec = dict(sm.params.spec)
with open(sm.log[0], "w") as log:
    runs = read_sweep(sm.input.sims, spec, series=False)
    t_ref = reference_period(spec["radii"], spec["material"])
    counts, clusters = counts_and_clusters(runs, float(sm.params.gap_fraction), t_ref)
    write_csv(counts, sm.output.counts)
    write_csv(clusters, sm.output.clusters)
    print(f"{len(runs)} runs, T_ref = {t_ref * 1e3:.4f} ms, {len(clusters)} clusters", file=log)
