"""Snakemake script of rule index: results/index.csv from the configuration's run list."""
from cylimpact.io.index import write_index

sm = snakemake  # noqa: F821
with open(sm.log[0], "w") as log:
    rows = list(sm.params.rows)
    write_index(rows, sm.output[0])
    print(f"{len(rows)} runs indexed in {sm.output[0]}", file=log)
