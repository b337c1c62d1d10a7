"""Shared fixtures and two opt-in measurement hooks.

`tiny_tree`: one small workflow tree (tests/workflow_tree.py), built once per test session and
reused; tests that change it restore it or work on a clone.  Every test that uses it is marked
`slow` here (the build alone takes ~1.5 min of CPU), so `pytest -m "not slow"` needs no build;
so are the tests listed in SLOW_ELSEWHERE, in files other sessions edit in parallel (to become
@pytest.mark.slow there once merged).

Opt-in hooks (environment variables; nothing changes without them):
  CYLIMPACT_TEST_SHUFFLE=<seed>   run the test files in a random order and the tests of each file
                                  in a random order (seeded), to check that no test depends on
                                  another having run first (e.g. warm kernels);
  CYLIMPACT_TEST_TIMES=<file.csv> write per test: wall time, CPU time of the pytest process and CPU
                                  time of its finished subprocesses (s), robust on a loaded machine
                                  (under pytest-xdist one file per worker: <file>.gw0.csv, ...).

Parallel runs: pyproject.toml's addopts run the suite on pytest-xdist workers (`-n auto --dist
loadgroup`); `xdist_group_of` keeps the tiny tree's users together (one build) and every other file
whole, and `HEAVY_FIRST` starts the longest groups first.  `pytest -n 0` runs in one process.
"""
from __future__ import annotations

import os
import random
import resource
import time

import pytest

from workflow_tree import ROOT, SNAKEMAKE, Tree, copy_tree, tiny_config  # noqa: F401
# (ROOT, SNAKEMAKE, tiny_config re-exported for tests written before workflow_tree.py: import them
# from workflow_tree instead)


@pytest.fixture(scope="session")
def tiny_tree(tmp_path_factory) -> Tree:
    tree = copy_tree(tmp_path_factory.mktemp("tiny"))
    tree.snakemake("--cores", "2", timeout=900, check=True)
    return tree


def pytest_report_header(config):
    seed = os.environ.get("CYLIMPACT_TEST_SHUFFLE")
    return f"CYLIMPACT_TEST_SHUFFLE={seed}: tests in a shuffled order" if seed else None


# node ids (without parameters) of slow tests in files this module does not own
SLOW_ELSEWHERE: tuple[str, ...] = ()


#: test files by measured CPU (s, CYLIMPACT_TEST_TIMES, a4e267e), heaviest first: under pytest-xdist
#: (`-n auto` in pyproject.toml) whole groups go to the workers in this order, so that the long ones
#: start first and the workers end together.  A file not named here runs after these (in collection
#: order); a stale entry only costs balance, never correctness.
HEAVY_FIRST: tuple[str, ...] = (
    "tiny_tree",                                     # the session's tree (~150 s) and its tests
    "tests/test_reliability.py",                     # config/ci.yaml built with interruptions (~150 s)
    "tests/test_readme_commands.py", "tests/test_embedding_scan.py", "tests/test_dynamics_workflow.py",
    "tests/test_dimension.py", "tests/test_rerun.py", "tests/test_eigen.py", "tests/test_workflow.py",
    "tests/test_surrogates.py", "tests/test_solver_registry.py", "tests/test_baseline_ivp.py",
    "tests/test_workflow_errors.py", "tests/test_workflow_inputs.py", "tests/test_wave_contact.py",
    "tests/test_fsle.py", "tests/test_cli_checks.py", "tests/test_wave_bits.py",
)


def xdist_group_of(item) -> str:
    """The pytest-xdist group of a test (`--dist loadgroup`): every user of the session's tiny tree in
    one group (one build per run, not per worker), every other test with its file (module-scoped
    fixtures computed once)."""
    return "tiny_tree" if "tiny_tree" in getattr(item, "fixturenames", ()) else item.nodeid.split("::")[0]


def _grouped(items, order):
    groups = {}
    for item in items:
        groups.setdefault(xdist_group_of(item), []).append(item)
    rank = {name: k for k, name in enumerate(order)}
    names = sorted(groups, key=lambda g: rank.get(g, len(rank)))      # stable: the rest keep their order
    return [groups[g] for g in names]


def pytest_collection_modifyitems(session, config, items):
    for item in items:
        if "tiny_tree" in getattr(item, "fixturenames", ()) or item.nodeid.split("[")[0] in SLOW_ELSEWHERE:
            item.add_marker(pytest.mark.slow)
        item.add_marker(pytest.mark.xdist_group(xdist_group_of(item)))
    seed = os.environ.get("CYLIMPACT_TEST_SHUFFLE")
    if seed:        # as pytest-randomly does: groups in a random order, tests shuffled within each
        rng = random.Random(int(seed))
        groups = _grouped(items, ())
        rng.shuffle(groups)
        for g in groups:
            rng.shuffle(g)
    else:
        groups = _grouped(items, HEAVY_FIRST)
    items[:] = [item for g in groups for item in g]


def _cpu():
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime, kids.ru_utime + kids.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    path = os.environ.get("CYLIMPACT_TEST_TIMES")
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if path and worker:                              # one file per xdist worker: times.gw0.csv, ...
        stem, dot, ext = path.rpartition(".")
        path = f"{stem}.{worker}.{ext}" if dot else f"{path}.{worker}"
    if not path:
        yield
        return
    w0, (c0, k0) = time.perf_counter(), _cpu()
    yield
    w1, (c1, k1) = time.perf_counter(), _cpu()
    new = not os.path.exists(path)
    with open(path, "a") as fh:
        if new:
            fh.write("test,wall_s,cpu_self_s,cpu_children_s\n")
        fh.write(f"\"{item.nodeid}\",{w1 - w0:.3f},{c1 - c0:.3f},{k1 - k0:.3f}\n")
