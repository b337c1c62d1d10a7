# results/index.csv: which file, and which group inside it, holds each run of each figure
# (figure, label, sweep id, geometry, solver, Delta_e, N, n, t_end, file, run). Rebuilt whenever
# the configuration changes what it lists (the rows are the rule's params). Search it with
# `python -m cylimpact find --figure fig02 --label c`.
from cylimpact.config.index import run_index

TARGETS.append(layout.INDEX)


rule index:
    input:
        code=code_inputs("workflow/scripts/index.py"),
    output:
        layout.INDEX,
    params:
        rows=lambda wc: run_index(config),
    log:
        "results/logs/index/index.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/index.py"


localrules:
    index,
