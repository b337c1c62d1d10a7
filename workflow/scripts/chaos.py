"""Snakemake script of rule chaos: join a sweep's chaos chunk files into chaos.csv and chaos_curves.h5."""
from cylimpact.io.analysis import merge_chaos_files

sm = snakemake  # noqa: F821
with open(sm.log[0], "w") as log:
    table = merge_chaos_files(list(sm.input.parts), sm.output.table, sm.output.curves)
    print(table.drop(columns=["reason"]).to_string(), file=log)
