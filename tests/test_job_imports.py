"""Issue #20 point 1: a job imports only the libraries its work needs (each costs a job's start:
pandas ~0.4 s, scipy.special ~0.4 s, numba ~0.5 s, matplotlib ~1 s of CPU at import on this
machine; benchmarks/bench_startup.py measures them).

Two views, both read from fresh interpreters (`sys.modules`, the ground truth of what was
imported, independent of the import graph the workflow lists as rule inputs):
* the start of every workflow script: its top-level imports (and, for the rules that call a
  solver, the registry entries of the workflow's solvers), in a subprocess each;
* the real jobs of the session's tiny tree (conftest.tiny_tree): every job records the libraries it
  had imported when it ended (tests/workflow_tree.py's trace hook), lazy imports included.
"""
from __future__ import annotations

import ast
import subprocess
import sys

import pytest

from workflow_tree import ROOT

SCRIPTS = sorted((ROOT / "workflow" / "scripts").glob("*.py"))
WORKFLOW_SOLVERS = ("modal", "wave")
# the stage whose solver entries a rule's jobs import (tests/test_rerun.py's STAGES)
STAGES = {"simulate_chunk": "simulate", "chaos_chunk": "chaos", "fsle_chunk": "dynamics", "report": "report"}
# libraries a job must not import at its start, by script (every script: jsonschema, which only
# the Snakefile's validation needs, and matplotlib unless it draws)
NOT_AT_START = {
    "simulate_chunk": {"pandas", "scipy.signal", "scipy.spatial", "scipy.integrate", "scipy.sparse", "scipy.ndimage"},
    "chaos_chunk": {"pandas", "scipy.signal", "scipy.spatial", "scipy.integrate", "scipy.ndimage"},
    "fsle_chunk": {"pandas", "scipy.signal", "scipy.spatial", "scipy.integrate", "scipy.ndimage"},
    "counts": {"numba", "scipy.signal", "scipy.spatial", "scipy.sparse", "scipy.linalg"},
    "spectra": {"numba", "scipy.spatial", "scipy.sparse"},
    "chaos": {"numba", "pandas", "scipy"},
    "index": {"numba", "pandas", "scipy"},
    "eigen_table": {"numba", "pandas"},
    "fsle": {"numba", "scipy"},
    "fsle_convergence": {"numba", "scipy"},
    "figure": {"numba", "scipy"},
}
EVERY_SCRIPT = {"jsonschema"}


def _start_imports(script) -> str:
    tree = ast.parse(script.read_text())
    return "\n".join(ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom)))


def _libraries(code: str) -> set:
    """Top-level packages and scipy subpackages in sys.modules after running `code` in a fresh interpreter."""
    probe = (code + "\nimport sys\nprint(' '.join(sorted({m if m.startswith('scipy.') else m.split('.')[0]"
             " for m in list(sys.modules) if not m.startswith(('cylimpact', '_'))"
             " and m.count('.') <= (1 if m.startswith('scipy.') else 0)})))")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return set(proc.stdout.split())


def _entries(script, solver) -> str:
    from cylimpact.solvers.registry import get

    if script.stem not in STAGES:
        return ""
    mods = get(solver).code_modules(STAGES[script.stem])
    return "\nimport importlib\n" + "".join(f"importlib.import_module({m!r})\n" for m in mods)


def test_probe_sees_what_is_imported():
    """The probe itself: a library imported is reported, one not imported is not."""
    libs = _libraries("import json, numpy")
    assert {"json", "numpy"} <= libs and "pandas" not in libs and "matplotlib" not in libs


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_a_script_starts_without_libraries_it_does_not_use(script):
    solvers = WORKFLOW_SOLVERS if script.stem in STAGES else ("",)
    for solver in solvers:
        libs = _libraries(_start_imports(script) + (_entries(script, solver) if solver else ""))
        banned = EVERY_SCRIPT | NOT_AT_START.get(script.stem, set()) | ({"matplotlib"} if script.stem != "figure" else set())
        assert not libs & banned, (script.stem, solver, sorted(libs & banned))


# what real jobs of the tiny tree may not import, by rule script (lazy imports included)
NOT_IN_JOB = {
    "simulate_chunk.py": {"matplotlib", "pandas", "scipy.spatial", "scipy.integrate", "scipy.ndimage", "jsonschema"},
    "counts.py": {"matplotlib", "numba", "scipy.signal", "scipy.spatial", "jsonschema"},
    "chaos.py": {"matplotlib", "numba", "jsonschema"},      # its merge builds the table with pandas (io.analysis)
    "index.py": {"matplotlib", "numba", "pandas", "scipy", "jsonschema"},
    "eigen_table.py": {"matplotlib", "numba", "pandas", "jsonschema"},
}
# a wave run that stores a decimated series designs its FIR filter with scipy.signal
# (solvers/wave/series.py), which imports most of scipy (integrate, ndimage, spatial, stats, ...)
SCIPY_SIGNAL = {"scipy.signal", "scipy.integrate", "scipy.ndimage", "scipy.spatial", "scipy.stats", "scipy.optimize",
                "scipy.interpolate", "scipy.sparse"}


def _wave_simulate(script, output) -> bool:
    return script == "simulate_chunk.py" and "um_c" in output


def test_real_jobs_import_only_what_their_work_needs(tiny_tree):
    jobs = tiny_tree.traced_libraries()
    seen = {script for script, _, _ in jobs}
    assert set(NOT_IN_JOB) <= seen, sorted(seen)
    for script, output, libs in jobs:
        # the report job validates the configuration it reports on (workflow/scripts/report.py)
        default = set() if script == "report.py" else {"jsonschema"}
        banned = NOT_IN_JOB.get(script, default) | ({"matplotlib"} if script != "figure.py" else set())
        if _wave_simulate(script, output):
            banned = banned - SCIPY_SIGNAL       # test_a_wave_job_designs_its_filter_without_scipy_signal
        assert not libs & banned, (script, output, sorted(libs & banned))
    modal = [libs for script, out, libs in jobs if script == "simulate_chunk.py" and "/N" in out]
    assert modal and all(not libs & SCIPY_SIGNAL for libs in modal)


@pytest.mark.xfail(strict=True, reason="solvers/wave/series.design uses scipy.signal (kaiserord, firwin, freqz): "
                   "a wave job with a decimated series imports most of scipy (~1 s of CPU); a numpy design must "
                   "keep the taps bit-identical (tests/data/ci_outputs.json)")
def test_a_wave_job_designs_its_filter_without_scipy_signal(tiny_tree):
    wave = [(out, libs) for script, out, libs in tiny_tree.traced_libraries() if _wave_simulate(script, out)]
    assert wave
    assert all("scipy.signal" not in libs for _, libs in wave), [out for out, libs in wave if "scipy.signal" in libs]
