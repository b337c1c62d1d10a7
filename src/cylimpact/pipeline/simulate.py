"""Stage 2: run one chunk of a sweep and write its HDF5 file (used by the workflow and the CLI).

A sweep (config.resolved_sweep) is split into chunks of runs with one N each
(config.sweep_chunks); `simulate_chunk` runs one chunk and writes one HDF5 file.
"""

from __future__ import annotations

import time
import warnings

from cylimpact.io.eigen import read_eigen_set
from cylimpact.io.runs import write_runs
from cylimpact.model.case import Case, SeriesSpec
from cylimpact.model.material import Geometry, Material
from cylimpact.solvers.base import ChatterWarning
from cylimpact.solvers.modal import ModalNumerics, solve


def set_threads(threads: int) -> None:
    """Tie numba's thread count to the job's threads.

    BLAS reads its thread count when numpy/scipy load, before this can run; the Snakefile sets
    OPENBLAS_NUM_THREADS=1 for every job instead."""
    import numba

    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))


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


def simulate_chunk(spec: dict, chunk: dict, eigen_paths: dict, out_path, log=None) -> list:
    """Run every run of `chunk` (runs sharing one N) of sweep `spec`; write them to out_path."""
    first = case_of(spec, 0.0)
    N = int(chunk["N"])
    eig = read_eigen_set(eigen_paths, first.geometry, N, first.material)
    results = []
    for k, r in enumerate(chunk["runs"]):
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ChatterWarning)
            res = solve(case_of(spec, r["delta_e"]), modal_numerics(spec, r), eigen=eig)
        results.append(res)
        if log is not None:
            msg = "; ".join(str(w.message) for w in caught)
            print(f"[{k + 1}/{len(chunk['runs'])}] delta_e={r['delta_e']:g} N={N} n={r['n']}: "
                  f"{len(res.events['time'])} events, {res.status}, {time.perf_counter() - t0:.2f} s"
                  + (f" WARNING {msg}" if msg else ""), file=log, flush=True)
    write_runs(out_path, results, spec, chunk)
    return results
