"""Workflow reliability: interrupted runs, determinism, rerun scope and bad inputs (small config)."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import time
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml

from cylimpact.io.runs import SimulationFileError, read_runs
from test_config import ROOT, SNAKEMAKE, copy_workflow, run_snakemake

VOLATILE_ATTRS = {"wall_s", "cylimpact_version"}
VOLATILE_COLUMNS = {"wall_s"}


def _tiny_config() -> dict:
    """Two figures of the CI config, shortened: enough jobs to interrupt, seconds to run."""
    cfg = yaml.safe_load((ROOT / "config" / "ci.yaml").read_text())
    cfg["figures"] = {
        "fig04": {"sweeps": [{"label": "N-paper", "geometry": "main", "delta_e": [0.5], "N": [1, 2, 5, 10],
                              "detection": "paper", "t_end_ms": 5}]},
        "fig07": {"sweeps": [{"geometry": "main", "delta_e": [1.9], "N": [10, 20], "t_end_ms": 10,
                              "series": {"quantities": ["Ue1", "Ue2", "P2e"], "every": 10}}]},
    }
    cfg["numerics"]["runs_per_job"] = 1
    return cfg


def _workflow(tmp: Path, cfg: dict) -> Path:
    wf = copy_workflow(tmp)
    (wf / "tiny.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return wf


def _run(wf, *args, timeout=300):
    proc = run_snakemake(wf, "--cores", "2", "--configfile", "tiny.yaml", *args, timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def _h5_content(path: Path) -> dict:
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            attrs = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in obj.attrs.items()
                     if k not in VOLATILE_ATTRS}
            out[name + "@attrs"] = repr(sorted(attrs.items()))
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()].tobytes()
        f.visititems(visit)
        out["/@attrs"] = repr(sorted((k, v) for k, v in f.attrs.items() if k not in VOLATILE_ATTRS))
    return out


def _outputs(wf: Path) -> dict:
    """{relative path: comparable content} of every HDF5 and CSV result."""
    out = {}
    for p in sorted((wf / "results").rglob("*")):
        rel = str(p.relative_to(wf))
        if "/benchmarks/" in rel or "/logs/" in rel:
            continue
        if p.suffix == ".h5":
            out[rel] = _h5_content(p)
        elif p.suffix == ".csv":
            df = pd.read_csv(p)
            out[rel] = df.drop(columns=[c for c in df.columns if c in VOLATILE_COLUMNS]).to_csv(index=False)
    return out


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    wf = _workflow(tmp_path_factory.mktemp("ref"), _tiny_config())
    _run(wf)
    return wf


def test_two_ci_config_runs_are_bit_identical(tmp_path):
    """Two complete runs of config/ci.yaml (every figure and the report) give the same datasets
    (every HDF5 dataset and attribute, every CSV), wall times and version attributes aside."""
    outs = []
    for name in ("first", "second"):
        wf = copy_workflow(tmp_path / name)
        proc = run_snakemake(wf, "--cores", "2", "--configfile", "config/ci.yaml", timeout=600)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        outs.append(_outputs(wf))
    a, b = outs
    assert sorted(a) == sorted(b)
    assert sum(k.endswith(".h5") for k in a) > 20 and any(k.endswith("claims.csv") for k in a)
    for key in a:
        assert a[key] == b[key], key


def _start(wf):
    return subprocess.Popen([str(SNAKEMAKE), "--cores", "2", "--configfile", "tiny.yaml"], cwd=wf,
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=dict(os.environ, CI="true"), start_new_session=True)


def _wait_for(wf, pattern, timeout=120):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if list((wf / "results").glob(pattern)):
            return
        time.sleep(0.05)
    raise AssertionError(f"no {pattern} within {timeout} s")


def test_interrupted_runs_finish_identically(reference, tmp_path):
    wf = _workflow(tmp_path / "killed", _tiny_config())
    # kill hard while the first simulations are being written, then interrupt politely later on
    for sig, pattern in ((signal.SIGKILL, "eigen/main/*.h5"), (signal.SIGINT, "sim/*/*.h5"),
                         (signal.SIGKILL, "analysis/*/*.csv")):
        proc = _start(wf)
        try:
            _wait_for(wf, pattern)
        finally:
            os.killpg(proc.pid, sig)
            proc.wait(timeout=60)
        # whatever is under a final name must be complete: every HDF5 file opens
        for p in (wf / "results").rglob("*.h5"):
            with h5py.File(p, "r"):
                pass
    _run(wf)
    a, b = _outputs(reference), _outputs(wf)
    assert sorted(a) == sorted(b)
    for key in a:
        assert a[key] == b[key], key


def _planned(proc) -> dict:
    out = proc.stdout + proc.stderr
    if "Nothing to be done" in out:
        return {}
    stats = out.split("Job stats:", 1)[1].split("\n\n")[0]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", stats, re.M)
            if m.group(1) != "total"}


def test_changing_one_figure_reruns_only_its_jobs(reference):
    cfg = _tiny_config()
    cfg["figures"]["fig07"]["sweeps"][0]["t_end_ms"] = 12
    (reference / "tiny.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    try:
        jobs = _planned(_run(reference, "-n"))
    finally:
        (reference / "tiny.yaml").write_text(yaml.safe_dump(_tiny_config(), sort_keys=False))
    assert jobs.get("simulate") == 2 and jobs.get("spectra") == 1, jobs
    assert jobs.get("figure") == 1 and "counts" not in jobs and "eigen_table" not in jobs, jobs


def test_editing_a_module_reruns_the_rules_that_use_it(reference):
    """Snakemake (>= 9.18) compares checksums of inputs, so the edit must change the content;
    the module is restored byte for byte (and its mtime) afterwards."""
    import cylimpact.analysis.spectra as mod

    path = Path(mod.__file__)
    original, st = path.read_bytes(), path.stat()
    try:
        path.write_bytes(original + b"\n# an edit made by test_reliability (reverted)\n")
        proc = _run(reference, "-n")
        jobs = _planned(proc)
    finally:
        path.write_bytes(original)
        os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert jobs, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "simulate" not in jobs and "eigen_table" not in jobs, jobs
    assert jobs.get("spectra") == 1 and jobs.get("counts") == 1, jobs  # both list the analysis modules


def test_undefined_figure_is_a_clear_error(reference):
    # the target goes before --configfile, which takes several values
    proc = run_snakemake(reference, "-n", "results/figures/fig09.png", "--configfile", "tiny.yaml")
    assert proc.returncode != 0
    assert "fig09" in proc.stdout + proc.stderr and "not defined" in proc.stdout + proc.stderr


def test_truncated_or_foreign_simulation_file_is_a_clear_error(reference, tmp_path):
    sim = sorted((reference / "results" / "sim").rglob("*.h5"))[0]
    runs = read_runs(sim)
    assert runs and "time" in runs[0].events
    cut = tmp_path / "cut.h5"
    cut.write_bytes(sim.read_bytes()[: sim.stat().st_size // 2])
    with pytest.raises(SimulationFileError, match="truncated"):
        read_runs(cut)
    with pytest.raises(SimulationFileError, match="another sweep"):
        read_runs(sim, expect_spec={"geometry": "other"})
    with pytest.raises(SimulationFileError, match="missing"):
        read_runs(tmp_path / "nope.h5")
