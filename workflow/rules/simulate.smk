# Stage 2: per-clearance simulation. A sweep's runs are batched into jobs of at most
# numerics.runs_per_job runs with one resolution each (modal: N; wave: the cell width h), so a sweep of hundreds of clearances costs a few
# jobs, not hundreds (local runs ignore `group:`). mem_mb and runtime come from the cost model
# (cylimpact.config.cost), which also sets each run's watchdog.


def _sim_eigen(wc):
    return list(eigen_paths(SWEEPS[wc.sweep]["geometry"], int(wc.N)).values())


rule simulate:
    input:
        eigen=_sim_eigen,
        code=code_inputs("workflow/scripts/simulate_chunk.py"),
    output:
        "results/sim/{sweep}/N{N}_c{chunk}.h5",
    params:
        spec=lambda wc: SWEEPS[wc.sweep],
        chunk=lambda wc: chunk_of(wc.sweep, f"N{wc.N}_c{wc.chunk}"),
    wildcard_constraints:
        sweep=r"[0-9a-f]{12}",
        N=r"[1-9][0-9]*",
        chunk=r"[0-9]+",
    log:
        log="results/logs/simulate/{sweep}_N{N}_c{chunk}.log",
        # per-run wall times: a log, not an output, so that two identical runs give identical outputs
        timings="results/benchmarks/runs/{sweep}/N{N}_c{chunk}.csv",
    benchmark:
        "results/benchmarks/rules/simulate/{sweep}_N{N}_c{chunk}.tsv"
    threads: 1
    resources:
        **simulate_resources("N"),
    script:
        "../scripts/simulate_chunk.py"


# The wave solver needs no eigen-tables; its files are named by the cell width in um.
rule simulate_wave:
    input:
        code=code_inputs("workflow/scripts/simulate_chunk.py"),
    output:
        "results/sim/{sweep}/h{h}um_c{chunk}.h5",
    params:
        spec=lambda wc: SWEEPS[wc.sweep],
        chunk=lambda wc: chunk_of(wc.sweep, f"h{wc.h}um_c{wc.chunk}"),
    wildcard_constraints:
        sweep=r"[0-9a-f]{12}",
        h=r"[1-9][0-9]*",
        chunk=r"[0-9]+",
    log:
        log="results/logs/simulate/{sweep}_h{h}um_c{chunk}.log",
        timings="results/benchmarks/runs/{sweep}/h{h}um_c{chunk}.csv",
    benchmark:
        "results/benchmarks/rules/simulate/{sweep}_h{h}um_c{chunk}.tsv"
    threads: 1
    resources:
        **simulate_resources("h"),
    script:
        "../scripts/simulate_chunk.py"
