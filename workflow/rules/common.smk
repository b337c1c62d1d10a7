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

# Snakemake does not see changes to installed Python code. Listing the modules a rule uses as
# inputs makes an edit to one of them rerun that rule (modification-time trigger). The files are
# those of the cylimpact actually imported here (with the editable install: src/cylimpact/).
PACKAGE_DIR = Path(cylimpact.__file__).resolve().parent


def _display_path(p: Path) -> str:
    """Path relative to the working directory when inside it, absolute otherwise."""
    try:
        return str(p.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def package_sources(*modules):
    """Paths of src/cylimpact/<module>.py for the given module names (always incl. __init__)."""
    out = []
    for m in ("__init__", *modules):
        p = PACKAGE_DIR / f"{m.replace('.', '/')}.py"
        if not p.is_file():
            raise WorkflowError(f"package_sources: module cylimpact.{m} not found at {p}")
        out.append(_display_path(p))
    return out


def benchmark_path(rule_name, stem):
    return f"results/benchmarks/rules/{rule_name}/{stem}.tsv"


def log_path(rule_name, stem):
    return f"results/logs/{rule_name}/{stem}.log"
