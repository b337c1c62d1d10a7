"""Workflow reliability: the CI configuration built with interruptions against its recorded manifest
(determinism, nothing lost), rerun scope and bad inputs (small config)."""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import time

import h5py
import pytest
import yaml

from cylimpact.io.runs import SimulationFileError, read_runs
from ci_outputs import MANIFEST, checksums, differences
from workflow_tree import SNAKEMAKE, copy_workflow, run_snakemake
from workflow_tree import tiny_config as _tiny_config


@pytest.fixture(scope="module")
def reference(tiny_tree):
    """The session's built tree (conftest): tiny_config, its own package copy."""
    return tiny_tree


def _start(wf, configfile):
    return subprocess.Popen([str(SNAKEMAKE), "--cores", "2", "--configfile", configfile], cwd=wf,
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=dict(os.environ, CI="true"), start_new_session=True)


def _wait_for(wf, pattern, proc, timeout=900):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if list((wf / "results").glob(pattern)):
            return
        assert proc.poll() is None, f"the build ended (rc {proc.returncode}) before {pattern} appeared"
        time.sleep(0.05)
    raise AssertionError(f"no {pattern} within {timeout} s")


def _stop(proc, sig, grace_s=600):
    """Send sig to the build's process group and wait; SIGINT lets Snakemake finish or cancel its
    running jobs, which on a loaded machine can take minutes: past grace_s, SIGKILL (still an
    interruption, and the test's point)."""
    os.killpg(proc.pid, sig)
    try:
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)


@pytest.mark.slow
def test_the_ci_build_interrupted_three_times_equals_the_manifest(tmp_path):
    """config/ci.yaml built from an empty tree, killed (SIGKILL, SIGINT, SIGKILL) at three stages and
    finished by a plain rerun, gives every result file of tests/data/ci_outputs.json bit for bit (the
    manifest of an uninterrupted build, recorded before the solver registry): interruption loses
    nothing, two builds are identical, and a refactor that changes one bit of a result fails here.
    Every rule runs: eigen-tables, both solvers' simulations, counts, spectra, dimensions, the chaos
    stage, figures, report, index.  Whatever is under a final name after a kill must be complete."""
    wf = copy_workflow(tmp_path / "ci")
    for sig, pattern in ((signal.SIGKILL, "eigen/main/*.h5"), (signal.SIGINT, "sim/*/*.h5"),
                         (signal.SIGKILL, "analysis/*/*.csv")):
        proc = _start(wf, "config/ci.yaml")
        try:
            _wait_for(wf, pattern, proc)
        finally:
            _stop(proc, sig)
        for p in (wf / "results").rglob("*.h5"):
            with h5py.File(p, "r"):
                pass
    proc = run_snakemake(wf, "--cores", "2", "--configfile", "config/ci.yaml", timeout=1800)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    have, want = checksums(wf / "results"), json.loads(MANIFEST.read_text())
    assert sum(k.endswith(".h5") for k in want) > 50 and any("/h1000um_c" in k for k in want)
    assert differences(want, have) == []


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
    (reference.wf / "tiny.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    try:
        jobs = _planned(reference.snakemake("-n", check=True))
    finally:
        (reference.wf / "tiny.yaml").write_text(yaml.safe_dump(_tiny_config(), sort_keys=False))
    # fig07 under both solvers: two modal runs (N = 10, 20) and one wave run (three simulate jobs),
    # a spectrum and a figure per solver; nothing of the other figures
    assert jobs.get("simulate") == 3 and jobs.get("spectra") == 2, jobs
    assert jobs.get("figure") == 2 and "counts" not in jobs and "eigen_table" not in jobs, jobs


def test_undefined_figure_is_a_clear_error(reference):
    # the target goes before --configfile, which takes several values
    proc = reference.snakemake("-n", "results/figures/fig09.png")
    assert proc.returncode != 0
    out = proc.stdout + proc.stderr
    assert "'fig09' is not made by this configuration" in out and "'fig07_wave'" in out, out[-2000:]


def test_truncated_or_foreign_simulation_file_is_a_clear_error(reference, tmp_path):
    sim = sorted((reference.wf / "results" / "sim").rglob("*.h5"))[0]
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
