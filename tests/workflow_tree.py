"""Shared helpers of the workflow-level tests: copies of the workflow, a small configuration and
a built tree with its own package copy (imported by tests/conftest.py and the workflow tests; no
test module imports another test module).

`copy_tree` copies the workflow AND the package (src/cylimpact -> <tmp>/pkg/cylimpact, imported
through PYTHONPATH), with a small configuration (`tiny_config`).  The package copy lets tests edit
modules without touching the source tree (tests/test_rerun.py); every job of a build also
records which cylimpact modules it imported (a `sitecustomize` hook, enabled only here), the
ground truth for the rule code inputs.  `clone` copies a built tree for tests that change it.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"

TRACE_HOOK = '''
import atexit, os, sys
_out = os.environ.get("CYLIMPACT_TRACE_DIR")
if _out:
    def _dump():
        script = sys.argv[0] if sys.argv else ""
        if ".snakemake" not in script:
            return
        names = list(sys.modules)
        mods = sorted(m for m in names if m == "cylimpact" or m.startswith("cylimpact."))
        with open(os.path.join(_out, f"{os.getpid()}.txt"), "w") as fh:
            fh.write(os.path.basename(script) + "\\n" + "\\n".join(mods) + "\\n")
        # the other libraries it imported (top-level packages and scipy's subpackages)
        libs = sorted({m if m.startswith("scipy.") else m.split(".")[0] for m in names
                       if not m.startswith(("cylimpact", "_")) and m.count(".") <= (1 if m.startswith("scipy.") else 0)})
        sm = getattr(sys.modules.get("__main__"), "snakemake", None)
        first = str(sm.output[0]) if sm is not None and len(sm.output) else "-"
        with open(os.path.join(_out, f"{os.getpid()}.libs"), "w") as fh:
            fh.write(os.path.basename(script) + "\\n" + first + "\\n" + "\\n".join(libs) + "\\n")
    atexit.register(_dump)
'''


def copy_workflow(dest: Path) -> Path:
    """A copy of the workflow (Snakefile, rules, scripts, schemas, configs, profiles) in dest."""
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(ROOT / "Snakefile", dest / "Snakefile")
    ignore = shutil.ignore_patterns("__pycache__", ".snakemake")
    for d in ("workflow", "config", "profiles"):
        shutil.copytree(ROOT / d, dest / d, symlinks=False, ignore=ignore)  # resolves the schema symlink
    return dest


def run_snakemake(workdir: Path, *args, timeout=120):
    """Snakemake in workdir with the installed package (CI=true, no stdin)."""
    env = dict(os.environ, CI="true")
    return subprocess.run([str(SNAKEMAKE), *args], cwd=workdir, env=env, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=timeout)


def ci_config() -> dict:
    """config/ci.yaml, loaded and validated."""
    from cylimpact.config import load_config

    return load_config(ROOT / "config" / "ci.yaml")


def tiny_config() -> dict:
    """A few figures of the CI config, shortened: every rule runs (eigen_table, simulate, counts,
    spectra, dimension, figure, report, index), jobs take seconds."""
    cfg = yaml.safe_load((ROOT / "config" / "ci.yaml").read_text())
    cfg["figures"] = {
        "fig02": {"sweeps": [{"label": "a", "geometry": "small", "delta_e": [0.0], "N": 10, "t_end_ms": 5,
                              "series": {"quantities": ["P2e", "Ue1", "Ue2"], "every": 2}},
                             {"label": "c", "geometry": "main", "delta_e": [0.5], "N": 10, "t_end_ms": 5,
                              "series": {"quantities": ["P2e", "Ue1", "Ue2"], "every": 1}}]},
        "fig04": {"sweeps": [{"label": "N-paper", "geometry": "main", "delta_e": [0.5], "N": [1, 2, 5, 10],
                              "detection": "paper", "t_end_ms": 5}]},
        "fig07": {"sweeps": [{"geometry": "main", "delta_e": [1.9], "N": [10, 20], "t_end_ms": 10,
                              "series": {"quantities": ["Ue1", "Ue2", "P2e"], "every": 10}}]},
        "fig08": {"sweeps": [{"geometry": "main", "delta_e": [0.1, 0.6, 1.2], "N": 10, "t_end_ms": 5,
                              "series": {"quantities": ["Ue2", "P2e"], "every": 2}}]},
        "fig14": {"sweeps": [{"geometry": "main", "delta_e": [0.3], "N": 10, "t_end_ms": 40,
                              "series": {"quantities": ["Ue2"], "t0_ms": 5, "every": 12}}]},
    }
    cfg["analysis"]["dimension_points"] = 2000
    cfg["numerics"]["runs_per_job"] = 2
    return cfg


@dataclass
class Tree:
    """A built workflow copy with its own package copy."""

    wf: Path
    pkg: Path
    trace: Path
    env: dict = field(default_factory=dict)

    def snakemake(self, *args, timeout=300, check=False, config="tiny.yaml"):
        cmd = [str(SNAKEMAKE), *args] + (["--configfile", config] if config else [])
        proc = subprocess.run(cmd, cwd=self.wf, env=self.env, stdin=subprocess.DEVNULL, capture_output=True,
                              text=True, timeout=timeout)
        if check:
            assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        return proc

    def python(self, *args, timeout=120):
        return subprocess.run([sys.executable, *args], cwd=self.wf, env=self.env, stdin=subprocess.DEVNULL,
                              capture_output=True, text=True, timeout=timeout)

    def traced_modules(self) -> dict:
        """{workflow script name: set of cylimpact modules its job imported} from the build."""
        out = {}
        for f in self.trace.glob("*.txt"):
            lines = f.read_text().split()
            if not lines:
                continue
            name = lines[0].rsplit(".", 2)[-2] + ".py"   # .snakemake/scripts/tmpXXXX.counts.py -> counts.py
            out.setdefault(name, set()).update(lines[1:])
        return out

    def traced_libraries(self) -> list:
        """[(workflow script name, first output, set of the libraries the job imported: top-level
        packages and scipy's subpackages)], one entry per job of the build."""
        out = []
        for f in sorted(self.trace.glob("*.libs")):
            lines = f.read_text().split("\n")
            if len(lines) < 2:
                continue
            out.append((lines[0].rsplit(".", 2)[-2] + ".py", lines[1], {m for m in lines[2:] if m}))
        return out


def share_numba_cache(src: Path, dst: Path) -> int:
    """Give the package copy dst the compiled kernels numba has cached for src; returns how many
    cache directories were copied.

    Numba keys its on-disk cache by the absolute directory of each source file, and validates an
    entry by the file's modification time and size.  The copy has the same bytes and (copytree
    keeps them) the same times, so the entries are valid for it; without them every kernel is
    compiled again for the copy (~25 s for the modal event loop alone).  Purely a saving: a
    missing or stale entry is compiled as usual."""
    import numba

    try:
        from numba.core.caching import UserProvidedCacheLocator as Locator
    except ImportError:              # another numba layout: nothing shared, kernels compile as usual
        return 0

    import cylimpact.numba_cache  # noqa: F401  (sets numba.config.CACHE_DIR, keyed by the kernel sources)

    base, copied = Path(numba.config.CACHE_DIR), 0
    for d in [src, *sorted(p for p in src.rglob("*") if p.is_dir())]:
        have = base / Locator.get_suitable_cache_subpath(str(d / "module.py"))
        if have.is_dir():
            want = base / Locator.get_suitable_cache_subpath(str(dst / d.relative_to(src) / "module.py"))
            shutil.copytree(have, want, dirs_exist_ok=True)
            copied += 1
    return copied


def warm_kernels() -> None:
    """Compile (or load from numba's cache) every kernel a workflow job calls, in this process
    and for the source tree: the modal event loop, the wave kernel and the box counting.

    A package copy then gets them through share_numba_cache, whatever ran before (in a shuffled
    order, or alone): otherwise each job of the first build compiles them itself (~25 s CPU for
    the modal event loop), two at a time, inside the simulate jobs' watchdog budget."""
    import numpy as np

    from cylimpact.analysis.dimension import information_dimension
    from cylimpact.model.case import Case
    from cylimpact.model.eigen_table import build_eigen_set
    from cylimpact.model.material import Geometry, Material
    from cylimpact.solvers.modal import ModalNumerics
    from cylimpact.solvers.modal import solve as modal_solve
    from cylimpact.solvers.wave import WaveNumerics
    from cylimpact.solvers.wave import solve as wave_solve

    case = Case(Geometry(0.2, 0.4, 0.6), Material(), 0.5, 2e-4)
    modal_solve(case, ModalNumerics(N=2), eigen=build_eigen_set(case.geometry, 2))
    wave_solve(case, WaveNumerics(h_m=0.002))
    information_dimension(np.random.default_rng(0).uniform(size=(500, 3)))


def copy_tree(dest: Path) -> Tree:
    """Workflow, configs, profiles and a package copy in dest (not built), with the compiled
    kernels of the source tree (warm_kernels) shared with the copy."""
    warm_kernels()
    wf = copy_workflow(dest / "wf")
    pkg = dest / "pkg"
    shutil.copytree(ROOT / "src" / "cylimpact", pkg / "cylimpact", ignore=shutil.ignore_patterns("__pycache__"))
    share_numba_cache(ROOT / "src" / "cylimpact", pkg / "cylimpact")
    hook = dest / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(TRACE_HOOK)
    trace = dest / "trace"
    trace.mkdir()
    env = dict(os.environ, CI="true", PYTHONPATH=os.pathsep.join([str(pkg), str(hook)]),
               CYLIMPACT_TRACE_DIR=str(trace), PYTHONDONTWRITEBYTECODE="1")
    (wf / "tiny.yaml").write_text(yaml.safe_dump(tiny_config(), sort_keys=False))
    return Tree(wf, pkg, trace, env)


def clone(tree: Tree, dest: Path) -> Tree:
    """A copy of a built tree (results and Snakemake's metadata) sharing its package copy."""
    shutil.copytree(tree.wf, dest / "wf", symlinks=True)
    trace = dest / "trace"
    trace.mkdir()
    return Tree(dest / "wf", tree.pkg, trace, dict(tree.env, CYLIMPACT_TRACE_DIR=str(trace)))


def snapshot(root: Path) -> dict:
    """{relative path: (size, mtime_ns)} of every file under root/results."""
    res = root / "results"
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(res.rglob("*")) if p.is_file()} if res.exists() else {}
