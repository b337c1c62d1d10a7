"""The dynamics stage in the workflow: `snakemake dynamics` (the convergence study) is not part of the
default run, builds exactly its own jobs, and the report then reads it; every job of the stage's
rules imports exactly its rule's code inputs (traced at run time, as tests/test_rerun.py does for
the other rules: the twins are named by strings in the specs, `SolverSpec.code_modules('dynamics')`).

A tree of its own (Fig 16 alone, two clearances, both solvers, tiny pairs), so the shared tiny tree
is left as it is.
"""
from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest
import yaml

from workflow_tree import ROOT, copy_tree, tiny_config
from cylimpact.import_graph import dependencies, module_name
from cylimpact.report.compare import CONVERGED
from cylimpact.solvers.registry import get

pytestmark = pytest.mark.slow

SCRIPTS = {"fsle_chunk": "fsle_chunk.py", "fsle_group": "fsle_group.py", "fsle": "fsle.py",
           "fsle_convergence": "fsle_convergence.py"}


def _config():
    cfg = tiny_config()
    cfg["figures"] = {"fig16": {"sweeps": [{"geometry": "main", "delta_e": [0.5, 1.9], "N": 10, "t_end_ms": 12,
                                            "wave": {"h_um": 4000}}]}}
    cfg["analysis"]["dynamics"].update({"t_first_ms": 10.0, "pairs_per_start": 5, "t_cap_ms": 0.5,
                                        "starts": [1e-8], "starts_delta_q": [3.0], "dq_window_ms": 0.3,
                                        "dq_dirs": 1, "convergence": {"N": [5, 10], "max_events_per_ms": 1000,
                                                                      "wave": {"h_um": [4000, 2000]},
                                                                      "variants": [{"wave": {"switch": "substep"}}],
                                                                      "settings": {"starts_delta_q": [2.0, 4.0],
                                                                                   "benettin_ms": 8.0}}})
    return cfg


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    t = copy_tree(tmp_path_factory.mktemp("dyn"))
    (t.wf / "tiny.yaml").write_text(yaml.safe_dump(_config(), sort_keys=False))
    t.snakemake("--cores", "2", timeout=900, check=True)
    # what the default run left, recorded before any test runs the study on this tree (any order)
    AFTER_BUILD["fig16_wave"] = (t.wf / "results" / "figures" / "fig16_wave.png").exists()
    AFTER_BUILD["studies"] = list((t.wf / "results" / "analysis").glob("dynamics/*/convergence.csv"))
    AFTER_BUILD["plan"] = _stats(t.snakemake("-n"))
    return t


AFTER_BUILD: dict = {}


def _stats(proc):
    out = proc.stdout + proc.stderr
    if "Nothing to be done" in out:
        return {}
    stats = out.split("Job stats:", 1)[1].split("\n\n")[0]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", stats, re.M)
            if m.group(1) not in ("total", "all")}


def test_the_default_run_makes_lambda_delta_but_not_the_study(tree):
    assert AFTER_BUILD["fig16_wave"]
    assert AFTER_BUILD["studies"] == []
    assert AFTER_BUILD["plan"] == {}


@pytest.fixture(scope="module")
def study(tree):
    """`snakemake dynamics` on the built tree, then the default run again (once, whichever test
    asks first): the plans before and after, the study's table, the report."""
    out = {"plan": _stats(tree.snakemake("-n", "dynamics"))}
    tree.snakemake("dynamics", "--cores", "2", timeout=900, check=True)
    out["tables"] = list((tree.wf / "results" / "analysis").glob("dynamics/*/convergence.csv"))
    out["plan_after"] = _stats(tree.snakemake("-n"))
    tree.snakemake("--cores", "2", timeout=600, check=True)
    out["report"] = (tree.wf / "results" / "report" / "report.md").read_text()
    return out


def test_snakemake_dynamics_runs_the_study_then_the_report_reads_it(study):
    # three convergence sweeps (modal N = 5, 10 by chunks, one per resolution; wave h = 4, 2 mm under
    # the step and the sub-step switch, one job per clearance), the eigen-tables of N = 5 (the default
    # run's N = 10 exist); the two Fig 16 files redrawn with the study
    assert study["plan"] == {"eigen_table": 1, "fsle_chunk": 2, "fsle_group": 4, "fsle": 3, "fsle_convergence": 1,
                             "figure": 2, "dynamics": 1}, study["plan"]
    (conv,) = study["tables"]
    table = pd.read_csv(conv).fillna({"variant": ""})
    assert sorted(zip(table.solver, table.variant, table.delta_e)) == [
        ("modal", "", 0.5), ("modal", "", 1.9), ("wave", "", 0.5), ("wave", "", 1.9), ("wave", "substep", 0.5),
        ("wave", "substep", 1.9)]
    assert set(table["class"]) <= set(CONVERGED)
    assert set(table.resolutions) == {"N = 5, N = 10", "h = 4 mm, h = 2 mm",
                                      "h = 4 mm (sub-step switch), h = 2 mm (sub-step switch)"}
    # the wave rows started every resolution on the levels of the larger delta_q, and every row has
    # the Benettin exponent of each resolution
    wave = table[table.solver == "wave"]
    assert all(np.isfinite(wave.dq_starts)) and all(table.benettin.str.count(":") == 2)
    assert all("resolutions tried" in t for t, c in zip(table.text, table["class"]) if c == "not converged")
    # the next default run redraws the report (its inputs now include the study), nothing else
    assert study["plan_after"] == {"report": 1}
    md = study["report"]
    assert "The convergence study is **present**" in md
    assert "convergence study (snakemake dynamics: convergence.csv)" in md


def test_stage_jobs_import_exactly_their_code_inputs(tree, study):
    """Union over each rule's jobs: the script's imports and, for fsle_chunk, every solver's twin entry
    (fsle_group: those of the piecewise isometries, whose study sweeps it runs; its code inputs may also
    hold the eigen-table readers, which pipeline.simulate imports lazily for modal chunks only)."""

    traced = tree.traced_modules()
    for rule, script in SCRIPTS.items():
        solvers = _config()["numerics"]["solvers"]
        runs = {"fsle_chunk": solvers, "fsle_group": [n for n in solvers if get(n).piecewise_isometry]}.get(rule, [])
        extra = [m for name in runs for m in get(name).code_modules("dynamics")]
        graph = {module_name(p) for p in dependencies(ROOT / "workflow" / "scripts" / script, *extra)}
        if rule == "fsle_group":
            # its jobs never read eigen-tables (pipeline.simulate.chunk_eigen imports them lazily, for
            # the modal chunks): the code inputs may hold those modules beyond what its jobs import
            lazy = {module_name(p) for p in dependencies("cylimpact.io.eigen")}
            assert traced[script] <= graph and graph - traced[script] <= lazy, (rule, sorted(traced[script] ^ graph))
            continue
        assert traced[script] == graph, (rule, sorted(traced[script] ^ graph))
