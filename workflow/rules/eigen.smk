# Stage 1: eigen-tables. One job writes the three tables of a (geometry, N) set because the
# total table's cross projections need the inner and outer modes as well. mem_mb and runtime
# come from the cost model (~6 N^2 doubles, ~1.5 us x N^2).
import re

GEOMETRY_NAMES = sorted(config["geometries"])

TARGETS.append(eigen_targets)


rule eigen_table:
    input:
        code_inputs("workflow/scripts/eigen_table.py"),
    output:
        inner="results/eigen/{geometry}/inner_N{N}.h5",
        outer="results/eigen/{geometry}/outer_N{N}.h5",
        total="results/eigen/{geometry}/total_N{N}.h5",
    params:
        # params are a rerun trigger: a changed radius or material rebuilds the tables
        radii=lambda wc: dict(config["geometries"][wc.geometry]),
        material=dict(config["material"]),
    wildcard_constraints:
        geometry="|".join(re.escape(g) for g in GEOMETRY_NAMES),
        N=r"[1-9][0-9]*",
    log:
        "results/logs/eigen_table/{geometry}_N{N}.log",
    benchmark:
        "results/benchmarks/rules/eigen_table/{geometry}_N{N}.tsv"
    threads: 1
    resources:
        **eigen_resources(),
    script:
        "../scripts/eigen_table.py"
