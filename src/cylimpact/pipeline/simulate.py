"""Stage 2: run one chunk of a sweep and write its HDF5 file (used by the workflow and the CLI).

A sweep (config.resolved_sweep, one solver) is split into chunks of runs with one resolution
each (N for the modal solver, the cell width h for the wave solver; config.sweep_chunks);
`simulate_chunk` runs one chunk and writes one HDF5 file.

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
from cylimpact.solvers import modal, wave
from cylimpact.solvers.base import ChatterWarning, SolverStopWarning


def series_spec(spec: dict, run: dict | None = None) -> SeriesSpec | None:
    """The SeriesSpec of a resolved sweep (times converted from ms to s), or None.  For the wave
    solver the sweep gives the sample interval; `every` is then in the run's own steps h/C."""
    s = spec.get("series")
    if not s:
        return None
    every = s.get("every")
    if every is None:
        dt = run["h_um"] * 1e-6 / spec["material"]["wave_speed"]
        every = int(round(s["sample_dt_s"] / dt))
    return SeriesSpec(tuple(s["quantities"]), s["t0_ms"] * 1e-3, s["t1_ms"] * 1e-3, int(every))


def case_of(spec: dict, delta_e: float, run: dict | None = None) -> Case:
    """The Case of one clearance (of one run, for the wave solver's sampling) of a resolved sweep."""
    geo = Geometry(**{k: float(spec["radii"][k]) for k in ("a1", "b1", "b2")})
    mat = Material(**{k: float(spec["material"][k]) for k in ("lam", "mu", "wave_speed")})
    return Case(geo, mat, float(delta_e), spec["t_end_ms"] * 1e-3, p0=float(spec["p0"]),
                alpha=float(spec["alpha"]), series=series_spec(spec, run))


def modal_numerics(spec: dict, run: dict) -> modal.ModalNumerics:
    """The modal solver's settings of one run of a resolved sweep."""
    return modal.ModalNumerics(N=int(run["N"]), n=int(run["n"]), detection=spec["detection"],
                               impact_requires_closing=spec["impact_requires_closing"],
                               max_events_per_ms=int(spec["max_events_per_ms"]))


def wave_numerics(spec: dict, run: dict) -> wave.WaveNumerics:
    """The wave solver's settings of one run of a resolved sweep."""
    return wave.WaveNumerics(h_mm=int(run["h_um"]) / 1000.0, max_events_per_ms=int(spec["max_events_per_ms"]))


def run_label(spec: dict, run: dict) -> str:
    """'delta_e=0.5 N=200 n=100' or 'delta_e=0.5 h=200um' (for logs)."""
    res = f"h={run['h_um']}um" if spec.get("solver") == "wave" else f"N={run['N']} n={run['n']}"
    return f"delta_e={run['delta_e']:g} {res}"


def _solver_for(spec: dict, chunk: dict, eigen_paths: dict | None):
    """A function run -> Run for the chunk's solver (reading the eigen-tables once)."""
    if spec.get("solver") == "wave":
        return lambda r: wave.solve(case_of(spec, r["delta_e"], r), wave_numerics(spec, r))
    first = case_of(spec, 0.0)
    eig = read_eigen_set(eigen_paths, first.geometry, int(chunk["N"]), first.material)
    return lambda r: modal.solve(case_of(spec, r["delta_e"]), modal_numerics(spec, r), eigen=eig)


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


def simulate_chunk(spec: dict, chunk: dict, eigen_paths: dict | None, out_path, log=None, timings_path=None,
                   watchdog_s: float | None = None) -> list:
    """Run every run of `chunk` (runs sharing one resolution) of sweep `spec`; write them to
    out_path (and their wall times to timings_path, if given).  eigen_paths: the modal solver's
    tables (None for the wave solver).  watchdog_s overrides the per-run budget."""
    run_one = _solver_for(spec, chunk, eigen_paths)
    stream = _watchdog_stream(log)
    results = []
    for k, r in enumerate(chunk["runs"]):
        budget = watchdog_s if watchdog_s is not None else watchdog_budget_s(spec, r)
        tag = f"[{k + 1}/{len(chunk['runs'])}] {run_label(spec, r)}"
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
                warnings.simplefilter("always", SolverStopWarning)
                res = run_one(r)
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
