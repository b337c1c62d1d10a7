# Shared helpers for the rule files (no rules here).
#
# TARGETS: what `rule all` builds. Each rule file appends paths, or zero-argument functions
# returning lists of paths (evaluated when the DAG is built), e.g.
#     TARGETS.append(lambda: expand("results/figures/{fig}.pdf", fig=FIGURES))
import os
from pathlib import Path

import cylimpact
from cylimpact.config import all_sweeps

TARGETS = []


def all_targets():
    """Flat, order-preserving, duplicate-free list of every target in TARGETS."""
    out = []
    for t in TARGETS:
        items = t() if callable(t) else t
        for p in [items] if isinstance(items, (str, os.PathLike)) else items:
            if str(p) not in out:
                out.append(str(p))
    return out


# ------------------------------------------------------------------ sweeps and eigen-tables

SWEEPS = all_sweeps(config)  # {sweep_id: resolved sweep}, every figure
CYLINDERS = ("inner", "outer", "total")
EIGEN_DIR = "results/eigen"


def needed_eigen_tables(sweeps=None):
    """Sorted [(geometry, N)] of every eigen-table set the sweeps use."""
    sweeps = SWEEPS if sweeps is None else sweeps
    return sorted({(s["geometry"], int(N)) for s in sweeps.values() for N in s["N"]})


def eigen_paths(geometry, N):
    """{'inner'|'outer'|'total': path} of one (geometry, N) set."""
    return {c: f"{EIGEN_DIR}/{geometry}/{c}_N{N}.h5" for c in CYLINDERS}


def eigen_targets(sweeps=None):
    """Every eigen-table file the sweeps need (three per (geometry, N))."""
    return [p for g, N in needed_eigen_tables(sweeps) for p in eigen_paths(g, N).values()]


# ------------------------------------------------------------------ package code as input

# Snakemake does not see changes to installed Python code. Every package module a rule's script
# imports, directly or not (read from the source by cylimpact.import_graph), is listed as an
# input of that rule, so an edit to one of them reruns exactly the rules that use it
# (modification-time trigger). The files are those of the cylimpact actually imported here
# (with the editable install: src/cylimpact/).
from cylimpact.import_graph import dependencies


def _display_path(p: Path) -> str:
    """Path relative to the working directory when inside it, absolute otherwise."""
    try:
        return str(p.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def code_inputs(*roots):
    """Package files imported by the given workflow scripts (paths) or package modules (dotted)."""
    return [_display_path(p) for p in dependencies(*roots)]


def benchmark_path(rule_name, stem):
    return f"results/benchmarks/rules/{rule_name}/{stem}.tsv"


def log_path(rule_name, stem):
    return f"results/logs/{rule_name}/{stem}.log"


# ------------------------------------------------------------------ sweeps, chunks and figures

from cylimpact.config import sweep_chunks, resolved_sweep, sweep_id
from cylimpact.figures import NEEDS as FIGURE_NEEDS

RUNS_PER_JOB = config["numerics"]["runs_per_job"]
FIGURES = sorted(config["figures"])


def chunks(sid):
    """The chunks (one N each, at most runs_per_job runs) of sweep sid."""
    return sweep_chunks(SWEEPS[sid], RUNS_PER_JOB)


def chunk_of(sid, N, index):
    for c in chunks(sid):
        if c["N"] == int(N) and c["index"] == int(index):
            return c
    raise WorkflowError(f"sweep {sid} has no chunk N={N} index={index}")


def sim_files(sid):
    return [f"results/sim/{sid}/N{c['N']}_c{c['index']}.h5" for c in chunks(sid)]


def figure_sweeps(fig):
    """Sweep ids of one figure, in the order of its config entry."""
    if fig not in config["figures"]:
        raise WorkflowError(f"figure {fig!r} is not defined in the config; defined: {FIGURES}")
    return [sweep_id(resolved_sweep(config, sw)) for sw in config["figures"][fig]["sweeps"]]


ANALYSIS_FILES = {
    "counts": ("counts.csv", "clusters.csv"),
    "spectra": ("spectra.h5", "peaks.csv"),
    "dimension": ("dimension.csv", "dimension_curves.h5"),
}


def figure_inputs(fig):
    """Every file figure `fig` reads: its sweeps' simulation files and analysis outputs."""
    out = []
    for sid in figure_sweeps(fig):
        for need in FIGURE_NEEDS[fig]:
            if need == "series":
                out += sim_files(sid)
            else:
                out += [f"results/analysis/{sid}/{name}" for name in ANALYSIS_FILES[need]]
    return out
