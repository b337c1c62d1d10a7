"""The dynamics stage: lambda(delta) of every run of one chunk of a sweep (the sweep's merged tables
and the convergence study's: pipeline.dynamics_tables).

`fsle_chunk` runs, for each run of a chunk (one resolution, as the simulate stage's chunks), a twin
of the run's solver (its spec's `twin`, as the chaos stage) and its pairs
(`analysis.dynamics_stage.analyse_pairs`: delta_q first for a piecewise isometry); no simulation file
is read.  `fsle_group` runs the runs of one clearance at every resolution of a convergence sweep of
a piecewise isometry together (`analysis.dynamics_stage.analyse_group`: every resolution's pairs
start on the same levels, multiples of the largest delta_q).  A watchdog stops a job beyond
WATCHDOG_FACTOR x its cost estimate.
"""

from __future__ import annotations

import faulthandler
import time

from cylimpact.analysis.dynamics_stage import (BENETTIN_COLUMNS, FSLE_ARRAYS, FSLE_COLUMNS, GROUP_COLUMNS,
                                               analyse_group, analyse_pairs, dynamics_settings, pair_span_s)
from cylimpact.config.cost import fsle_run_cost
from cylimpact.config.sweeps import as_resolved
from cylimpact.io.atomic import write_text
from cylimpact.io.dynamics import write_run_arrays
from cylimpact.pipeline.simulate import (COMPILE_SLACK_S, WATCHDOG_FACTOR, WATCHDOG_SLACK_S, _watchdog_stream, case_of,
                                         chunk_eigen, run_label)
from cylimpact.solvers.registry import run_row


def table_columns(settings: dict, grouped: bool = False) -> list:
    """fsle.csv's columns: FSLE_COLUMNS, then the Benettin columns (benettin_ms > 0) and dq_starts
    (a grouped convergence sweep): the default run's tables keep FSLE_COLUMNS exactly."""
    extra = (list(BENETTIN_COLUMNS) if float(settings["benettin_ms"]) > 0 else []) + (list(GROUP_COLUMNS) if grouped else [])
    return list(FSLE_COLUMNS) + extra


def _twin(spec, r, eig, t_twin):
    solver = spec.spec
    return solver.twin(case_of(spec, r, t_end_ms=t_twin * 1e3, series=False), solver.run_settings(spec, r), eig, t_twin)


def _log_line(spec, r, k, n, wall, cpu, row):
    return (f"[{k + 1}/{n}] {run_label(spec, r)}: {wall:.2f} s ({cpu:.2f} s CPU), delta_q = {row['delta_q']:.3g}, "
            f"{row['text']}")


def fsle_chunk(spec, chunk: dict, offset: int, analysis: dict, eigen_paths: dict | None, out_path, log=None,
               timings_path=None) -> list:
    """lambda(delta) of every run of `chunk` (runs offset, offset + 1, ... of the sweep); writes the
    chunk file out_path.  analysis: config `analysis` (dynamics, settling).  Returns the rows."""
    spec = as_resolved(spec)
    settings = dynamics_settings(analysis)
    t_end = spec.t_end_ms * 1e-3
    t_twin = pair_span_s(settings, t_end)[2]
    eig = chunk_eigen(spec, chunk, eigen_paths)
    solver = spec.spec
    stream = _watchdog_stream(log)
    rows, arrays, times = [], [], ["run,delta_e,wall_s,cpu_s,verdict"]
    for k, r in enumerate(chunk["runs"]):
        budget = WATCHDOG_FACTOR * fsle_run_cost(spec, r, settings).seconds + WATCHDOG_SLACK_S
        budget += COMPILE_SLACK_S if k == 0 else 0
        stream.flush()
        faulthandler.dump_traceback_later(budget, exit=True, file=stream)
        try:
            t0, c0 = time.perf_counter(), time.process_time()
            row, arr = analyse_pairs(_twin(spec, r, eig, t_twin), settings, t_end, solver.fsle_step_s,
                                     solver.piecewise_isometry, analysis.get("settling"))
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        finally:
            faulthandler.cancel_dump_traceback_later()
        row = run_row(offset + k, solver.run_params(spec, r), row)   # times: the timings CSV (a log), not the table
        rows.append(row)
        arrays.append(arr)
        times.append(f"{offset + k},{r['delta_e']!r},{wall:.6f},{cpu:.6f},{row['verdict']}")
        if log is not None:
            print(_log_line(spec, r, k, len(chunk["runs"]), wall, cpu, row), file=log, flush=True)
    write_run_arrays(out_path, rows, arrays, table_columns(settings), FSLE_ARRAYS)
    if timings_path is not None:
        write_text("\n".join(times) + "\n", timings_path)
    return rows


def fsle_group(spec, group: dict, analysis: dict, out_path, log=None, timings_path=None) -> list:
    """lambda(delta) of the runs of one clearance at every resolution (group: {'runs': [{'run': index
    in the sweep, delta_e, resolution ...}]}, coarse to fine) started on common levels
    (`analyse_group`); writes the part file out_path.  Solvers without eigen-tables only (the
    piecewise isometries).  The timings CSV holds the group's wall and CPU time on each row."""
    spec = as_resolved(spec)
    solver = spec.spec
    if solver.needs_eigen:
        raise ValueError(f"fsle_group: the {solver.name} solver reads eigen-tables; run it by chunks (fsle_chunk)")
    settings = dynamics_settings(analysis)
    t_end = spec.t_end_ms * 1e-3
    t_twin = pair_span_s(settings, t_end)[2]
    runs = group["runs"]
    budget = sum(WATCHDOG_FACTOR * fsle_run_cost(spec, r, settings).seconds for r in runs) + WATCHDOG_SLACK_S
    stream = _watchdog_stream(log)
    stream.flush()
    faulthandler.dump_traceback_later(budget + COMPILE_SLACK_S, exit=True, file=stream)
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        got = analyse_group([_twin(spec, r, None, t_twin) for r in runs], settings, t_end, solver.fsle_step_s,
                            solver.piecewise_isometry, analysis.get("settling"))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    finally:
        faulthandler.cancel_dump_traceback_later()
    rows = [run_row(int(r["run"]), solver.run_params(spec, r), row) for r, (row, _) in zip(runs, got)]
    times = ["run,delta_e,wall_s,cpu_s,verdict"] + [f"{int(r['run'])},{r['delta_e']!r},{wall:.6f},{cpu:.6f},{row['verdict']}"
                                                     for r, row in zip(runs, rows)]
    if log is not None:
        for k, (r, row) in enumerate(zip(runs, rows)):
            print(_log_line(spec, r, k, len(runs), wall, cpu, row) + f" (group; starts x {row['dq_starts']:.3g})",
                  file=log, flush=True)
    write_run_arrays(out_path, rows, [a for _, a in got], table_columns(settings, grouped=True), FSLE_ARRAYS)
    if timings_path is not None:
        write_text("\n".join(times) + "\n", timings_path)
    return rows
