"""Stage 2: run one chunk of a sweep and write its HDF5 file (used by the workflow and the CLI).

A sweep (config.resolved_sweep) is split into chunks of runs with one N each
(config.sweep_chunks); `simulate_chunk` runs one chunk and writes one HDF5 file.

Watchdog: every run gets a wall-time budget of WATCHDOG_FACTOR x its cost-model estimate (an
upper bound already) plus WATCHDOG_SLACK_S.  A run that exceeds it (a solver spinning inside
compiled code, where no Python signal handler could run) is stopped by faulthandler's
watchdog thread: the job writes which run and which budget to its log and exits with status 1,
so the workflow never waits on it.
"""

from __future__ import annotations

import faulthandler
import sys
import time
import warnings

from cylimpact.io.eigen import read_eigen_set
from cylimpact.config.cost import run_cost
from cylimpact.io.runs import write_runs, write_timings
from cylimpact.model.case import Case, SeriesSpec
from cylimpact.pipeline.threads import set_threads  # noqa: F401  (re-exported)
from cylimpact.model.material import Geometry, Material
from cylimpact.solvers.base import ChatterWarning
from cylimpact.solvers.modal import ModalNumerics, solve


def series_spec(spec: dict) -> SeriesSpec | None:
    """The SeriesSpec of a resolved sweep (times converted from ms to s), or None."""
    s = spec.get("series")
    if not s:
        return None
    return SeriesSpec(tuple(s["quantities"]), s["t0_ms"] * 1e-3, s["t1_ms"] * 1e-3, int(s["every"]))


def case_of(spec: dict, delta_e: float) -> Case:
    """The Case of one clearance of a resolved sweep."""
    geo = Geometry(**{k: float(spec["radii"][k]) for k in ("a1", "b1", "b2")})
    mat = Material(**{k: float(spec["material"][k]) for k in ("lam", "mu", "wave_speed")})
    return Case(geo, mat, float(delta_e), spec["t_end_ms"] * 1e-3, p0=float(spec["p0"]),
                alpha=float(spec["alpha"]), series=series_spec(spec))


def modal_numerics(spec: dict, run: dict) -> ModalNumerics:
    """The modal solver's settings of one run of a resolved sweep."""
    return ModalNumerics(N=int(run["N"]), n=int(run["n"]), detection=spec["detection"],
                         impact_requires_closing=spec["impact_requires_closing"],
                         max_events_per_ms=int(spec["max_events_per_ms"]))


def _watchdog_stream(log):
    """Where the watchdog writes: the job's log if it is a real file, else stderr."""
    try:
        log.fileno()
        return log
    except (AttributeError, OSError, ValueError):
        return sys.stderr


WATCHDOG_FACTOR = 10.0
WATCHDOG_SLACK_S = 120.0


def watchdog_budget_s(spec: dict, run: dict) -> float:
    """Seconds a run may take before the watchdog stops its job."""
    return WATCHDOG_FACTOR * run_cost(spec, run).seconds + WATCHDOG_SLACK_S


def simulate_chunk(spec: dict, chunk: dict, eigen_paths: dict, out_path, log=None, timings_path=None,
                   watchdog_s: float | None = None) -> list:
    """Run every run of `chunk` (runs sharing one N) of sweep `spec`; write them to out_path
    (and their wall times to timings_path, if given).  watchdog_s overrides the per-run budget."""
    first = case_of(spec, 0.0)
    N = int(chunk["N"])
    eig = read_eigen_set(eigen_paths, first.geometry, N, first.material)
    stream = _watchdog_stream(log)
    results = []
    for k, r in enumerate(chunk["runs"]):
        budget = watchdog_s if watchdog_s is not None else watchdog_budget_s(spec, r)
        tag = f"[{k + 1}/{len(chunk['runs'])}] delta_e={r['delta_e']:g} N={N} n={r['n']}"
        stream.flush()
        # faulthandler's thread runs without the GIL, so it fires inside numba code too
        faulthandler.dump_traceback_later(budget, exit=True, file=stream)
        try:
            if log is not None:
                print(f"{tag}: started (the watchdog stops this job if the run takes more than {budget:.0f} s)",
                      file=log, flush=True)
            t0 = time.perf_counter()
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", ChatterWarning)
                res = solve(case_of(spec, r["delta_e"]), modal_numerics(spec, r), eigen=eig)
        finally:
            faulthandler.cancel_dump_traceback_later()
        results.append(res)
        if log is not None:
            msg = "; ".join(str(w.message) for w in caught)
            print(f"{tag}: {len(res.events['time'])} events, {res.status}, {time.perf_counter() - t0:.2f} s"
                  + (f" WARNING {msg}" if msg else ""), file=log, flush=True)
    write_runs(out_path, results, spec, chunk)
    if timings_path is not None:
        write_timings(timings_path, results, chunk)
    return results
