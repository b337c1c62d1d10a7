# The dynamics stage (issue #19; docs/methods/dynamics.md): lambda(delta) of pairs of each run's twin
# (delta_q first for a piecewise isometry) for the sweeps some figure reads with need 'fsle' (Fig 16),
# one job per simulate chunk (fsle_chunk; `fsle` joins them), as the chaos stage; D2, D1 against m
# and the IAAFT surrogate test of the stored series for need 'dimension_scan' (Fig 14).
# `snakemake dynamics` (not in the default run) adds the convergence study: Fig 16's sweep at the
# resolutions of analysis.dynamics.convergence (and its variants), compared between the two finest
# (fsle_convergence); a piecewise isometry's study sweep runs by clearance (fsle_group: every
# resolution of a clearance in one job, their pairs on common levels); the study's jobs take
# analysis.dynamics with convergence.settings; Fig 16 and the report read it when it exists (or is
# being made) and say so.
from cylimpact.config.cost import dimension_scan_cost, fsle_chunk_cost, fsle_merge_cost
from cylimpact.config.dynamics import (clearance_groups, convergence_entry, convergence_files, convergence_sweeps, grouped,
                                       study_analysis)

CONVERGENCE_SWEEPS = convergence_sweeps(config)
for _sid, _res in CONVERGENCE_SWEEPS.items():
    for _msg in _res.spec.problems(config, convergence_entry(config), "analysis.dynamics.convergence"):
        print(_msg, file=sys.stderr)
        sys.exit(1)
CONVERGENCE_FILES = list(convergence_files(config) or ())     # [convergence.csv, convergence_curves.h5]


def _dynamics_requested():
    """Whether `dynamics` is a target of this invocation.  Asked when the DAG is built (input functions),
    not at parse time: Snakemake's API sets workflow.dag_settings (the targets) after parsing the Snakefile."""
    return "dynamics" in (getattr(getattr(workflow, "dag_settings", None), "targets", None) or ())


def _dyn_sweep(sid):
    return SWEEPS[sid] if sid in SWEEPS else CONVERGENCE_SWEEPS[sid]


def _dyn_chunks(sid):
    return sweep_chunks(_dyn_sweep(sid), RUNS_PER_JOB)


def _dyn_grouped(sid):
    """A study sweep of a piecewise isometry: its jobs are clearances (fsle_group), not chunks."""
    return sid in CONVERGENCE_SWEEPS and grouped(CONVERGENCE_SWEEPS[sid])


def _dyn_group(sid, group):
    return next(g for g in clearance_groups(CONVERGENCE_SWEEPS[sid], RUNS_PER_JOB) if g["stem"] == group)


def _dyn_analysis(sid):
    """The stage's settings of a sweep's jobs: the study's (convergence.settings applied) for its sweeps."""
    dyn = study_analysis(config) if sid in CONVERGENCE_SWEEPS else config["analysis"]["dynamics"]
    return {"dynamics": dyn, "settling": config["analysis"]["settling"]}


def _dyn_parts(sid):
    if _dyn_grouped(sid):
        return [layout.fsle_part_path(sid, g["stem"]) for g in clearance_groups(CONVERGENCE_SWEEPS[sid], RUNS_PER_JOB)]
    return [layout.fsle_part_path(sid, c["stem"]) for c in _dyn_chunks(sid)]


def _dyn_chunk(sid, stem):
    return next(c for c in _dyn_chunks(sid) if c["stem"] == stem)


def _dyn_offset(sid, stem):
    """Index in the sweep of the chunk's first run (chunks in run order)."""
    off = 0
    for c in _dyn_chunks(sid):
        if c["stem"] == stem:
            return off
        off += len(c["runs"])


def _dyn_eigen(sid, stem):
    res = _dyn_sweep(sid)
    return list(eigen_paths(res["geometry"], int(_dyn_chunk(sid, stem)["N"])).values()) if spec_of(res).needs_eigen else []


def _convergence_files():
    """Fig 16's and the report's convergence inputs: when the study exists or is being made."""
    done = bool(CONVERGENCE_FILES) and all(os.path.exists(p) for p in CONVERGENCE_FILES)
    return list(CONVERGENCE_FILES) if CONVERGENCE_FILES and (done or _dynamics_requested()) else []


for _fig in FIGURE_NEEDS:
    if "fsle" in FIGURE_NEEDS[_fig]:
        FIGURE_EXTRA_INPUTS[_fig] = _convergence_files


rule fsle_chunk:
    input:
        eigen=lambda wc: _dyn_eigen(wc.sweep, wc.stem),
        code=lambda wc: code_inputs("workflow/scripts/fsle_chunk.py", *spec_of(_dyn_sweep(wc.sweep)).code_modules("dynamics")),
    output:
        "results/analysis/{sweep}/fsle_parts/{stem}.h5",
    params:
        spec=lambda wc: _dyn_sweep(wc.sweep).as_dict(),
        chunk=lambda wc: _dyn_chunk(wc.sweep, wc.stem),
        offset=lambda wc: _dyn_offset(wc.sweep, wc.stem),
        analysis=lambda wc: _dyn_analysis(wc.sweep),
    wildcard_constraints:
        sweep=r"[0-9a-f]{12}",
        stem=STEM_PATTERN,
    log:
        log="results/logs/fsle_chunk/{sweep}_{stem}.log",
        timings="results/benchmarks/fsle_runs/{sweep}/{stem}.csv",
    benchmark:
        "results/benchmarks/rules/fsle_chunk/{sweep}_{stem}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: fsle_chunk_cost(_dyn_sweep(wc.sweep), _dyn_chunk(wc.sweep, wc.stem), _dyn_analysis(wc.sweep)["dynamics"]).mem_mb_int,
        runtime=lambda wc: fsle_chunk_cost(_dyn_sweep(wc.sweep), _dyn_chunk(wc.sweep, wc.stem), _dyn_analysis(wc.sweep)["dynamics"]).runtime_min,
    script:
        "../scripts/fsle_chunk.py"


rule fsle_group:
    input:
        code=lambda wc: code_inputs("workflow/scripts/fsle_group.py", *spec_of(_dyn_sweep(wc.sweep)).code_modules("dynamics")),
    output:
        "results/analysis/{sweep}/fsle_parts/{group}.h5",
    params:
        spec=lambda wc: _dyn_sweep(wc.sweep).as_dict(),
        group=lambda wc: _dyn_group(wc.sweep, wc.group),
        analysis=lambda wc: _dyn_analysis(wc.sweep),
    wildcard_constraints:
        sweep=r"[0-9a-f]{12}",
        group=r"g[0-9]+",
    log:
        log="results/logs/fsle_group/{sweep}_{group}.log",
        timings="results/benchmarks/fsle_runs/{sweep}/{group}.csv",
    benchmark:
        "results/benchmarks/rules/fsle_group/{sweep}_{group}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: fsle_chunk_cost(_dyn_sweep(wc.sweep), _dyn_group(wc.sweep, wc.group), _dyn_analysis(wc.sweep)["dynamics"]).mem_mb_int,
        runtime=lambda wc: fsle_chunk_cost(_dyn_sweep(wc.sweep), _dyn_group(wc.sweep, wc.group), _dyn_analysis(wc.sweep)["dynamics"]).runtime_min,
    script:
        "../scripts/fsle_group.py"


rule fsle:
    input:
        parts=lambda wc: _dyn_parts(wc.sweep),
        code=code_inputs("workflow/scripts/fsle.py"),
    output:
        table="results/analysis/{sweep}/fsle.csv",
        curves="results/analysis/{sweep}/fsle_curves.h5",
    wildcard_constraints:
        sweep=r"[0-9a-f]{12}",
    log:
        "results/logs/fsle/{sweep}.log",
    benchmark:
        "results/benchmarks/rules/fsle/{sweep}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: fsle_merge_cost(_dyn_sweep(wc.sweep), RUNS_PER_JOB).mem_mb_int,
        runtime=lambda wc: fsle_merge_cost(_dyn_sweep(wc.sweep), RUNS_PER_JOB).runtime_min,
    script:
        "../scripts/fsle.py"


rule dimension_scan:
    input:
        sims=lambda wc: sim_files(wc.sweep),
        code=code_inputs("workflow/scripts/dimension_scan.py"),
    output:
        table="results/analysis/{sweep}/dimension_scan.csv",
        verdicts="results/analysis/{sweep}/dimension_scan_verdicts.csv",
    params:
        spec=lambda wc: SWEEPS[wc.sweep].as_dict(),
        analysis={k: config["analysis"][k] for k in ("embedding_tau_ms", "embedding_dim", "transient_ms", "settling",
                                                     "dimension", "embedding_scan")},
    wildcard_constraints:
        sweep=r"[0-9a-f]{12}",
    log:
        "results/logs/dimension_scan/{sweep}.log",
    benchmark:
        "results/benchmarks/rules/dimension_scan/{sweep}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: dimension_scan_cost(SWEEPS[wc.sweep], RUNS_PER_JOB, config["analysis"]["embedding_scan"]).mem_mb_int,
        runtime=lambda wc: dimension_scan_cost(SWEEPS[wc.sweep], RUNS_PER_JOB, config["analysis"]["embedding_scan"]).runtime_min,
    script:
        "../scripts/dimension_scan.py"


rule fsle_convergence:
    input:
        tables=[layout.analysis_path(sid, "fsle.csv") for sid in CONVERGENCE_SWEEPS],
        curves=[layout.analysis_path(sid, "fsle_curves.h5") for sid in CONVERGENCE_SWEEPS],
        code=code_inputs("workflow/scripts/fsle_convergence.py"),
    output:
        table="results/analysis/dynamics/{key}/convergence.csv",
        curves="results/analysis/dynamics/{key}/convergence_curves.h5",
    params:
        analysis={k: config["analysis"][k] for k in ("dynamics",)},
    wildcard_constraints:
        key=r"[0-9a-f]{12}",
    log:
        "results/logs/fsle_convergence/{key}.log",
    benchmark:
        "results/benchmarks/rules/fsle_convergence/{key}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/fsle_convergence.py"


# The convergence study (not in `all`): its table and Fig 16 under every solver. The next `snakemake`
# redraws the report with it (its inputs then include the study).
rule dynamics:
    input:
        CONVERGENCE_FILES,
        lambda wc: [layout.figure_path(stem, ext) for stem, (fig, _) in FIGURE_STEMS.items()
                    if "fsle" in FIGURE_NEEDS[fig] for ext in ("png", "pdf")],


localrules:
    dynamics,
