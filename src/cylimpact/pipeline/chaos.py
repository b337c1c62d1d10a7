"""The chaos stage: twins of every run of one chunk of a sweep, and the sweep's merged tables.

`chaos_chunk` runs, for each run of a chunk (the simulate stage's chunks: one resolution, at most
runs_per_job runs), a Lyapunov twin of the run's solver (`solvers.modal.twin.ModalTwin` with the
sweep's N, n and detection; `solvers.wave.twin.WaveTwin` at its h) to the end of the analysed
window, min(t_end, analysis.chaos.t_max_ms), and analyses it (`analysis.chaos_stage.analyse_twin`).
The twin's reference trajectory *is* the run (same model, from rest), so the stage needs no
simulation file; it reads one only when the sweep stores Ue2, for the 0-1 test of the series.
It writes one chunk file; `merge_chaos` joins the chunk files into chaos.csv and chaos_curves.h5
(docs/schema.md).  A watchdog stops a run beyond WATCHDOG_FACTOR x its cost estimate (as the
simulate stage does).
"""

from __future__ import annotations

import faulthandler
import time

from cylimpact.analysis.chaos_stage import CHAOS_COLUMNS, analyse_twin, chaos_end_s, chaos_settings
from cylimpact.config.cost import chaos_run_cost
from cylimpact.io.analysis import merge_chaos_files, write_chaos_file
from cylimpact.io.atomic import write_text
from cylimpact.io.eigen import read_eigen_set
from cylimpact.io.runs import read_runs
from cylimpact.pipeline.simulate import _watchdog_stream, case_of, modal_numerics, run_label, wave_numerics

WATCHDOG_FACTOR = 10.0
WATCHDOG_SLACK_S = 120.0


def _params(spec: dict, run: dict) -> dict:
    """The identifying parameters of a run (as a solver's Run.params would hold them)."""
    if spec.get("solver") == "wave":
        return {"solver": "wave", "delta_e": float(run["delta_e"]), "h_m": int(run["h_um"]) * 1e-6}
    return {"solver": "modal", "delta_e": float(run["delta_e"]), "N": int(run["N"]), "n": int(run["n"]),
            "detection": spec["detection"]}


def twin_factory(spec: dict, chunk: dict, eigen_paths: dict | None, t_end_s: float):
    """A function run -> fresh twin (recording the reference's events) for the chunk's solver."""
    if spec.get("solver") == "wave":
        from cylimpact.solvers.wave.twin import WaveTwin

        def wave_twin(r):
            case = case_of({**spec, "series": None, "t_end_ms": t_end_s * 1e3}, r["delta_e"], r)
            return WaveTwin(case, wave_numerics(spec, r), record_events=True)
        return wave_twin
    from cylimpact.solvers.modal.model import build_model
    from cylimpact.solvers.modal.twin import ModalTwin

    first = case_of(spec, 0.0)
    eig = read_eigen_set(eigen_paths, first.geometry, int(chunk["N"]), first.material)

    def modal_twin(r):
        case = case_of(spec, r["delta_e"])
        num = modal_numerics(spec, r)
        model = build_model(eig, case.delta_e, p0=case.p0, alpha=case.alpha)
        return ModalTwin(model, n=num.n, detection=num.detection, max_events_per_ms=num.max_events_per_ms,
                         t_max=t_end_s, impact_requires_closing=num.impact_requires_closing, record_events=True)
    return modal_twin


def watchdog_budget_s(spec: dict, run: dict, settings: dict) -> float:
    return WATCHDOG_FACTOR * chaos_run_cost(spec, run, settings).seconds + WATCHDOG_SLACK_S


def chaos_chunk(spec: dict, chunk: dict, offset: int, analysis: dict, eigen_paths: dict | None, out_path,
                sim_path=None, log=None, timings_path=None) -> list:
    """Analyse every run of `chunk` (runs offset, offset + 1, ... of the sweep) and write the chunk
    file out_path; sim_path: the chunk's simulation file when the sweep stores Ue2 (K_series).
    analysis: config `analysis` (chaos, settling, transient_ms).  Returns the rows."""
    settings = chaos_settings(analysis)
    t_end = chaos_end_s(spec["t_end_ms"] * 1e-3, settings)
    make = twin_factory(spec, chunk, eigen_paths, t_end)
    stored = read_runs(sim_path, expect_spec=spec, expect_chunk=chunk) if sim_path else None
    stream = _watchdog_stream(log)
    rows, curves, times = [], [], ["run,delta_e,wall_s,verdict"]
    for k, r in enumerate(chunk["runs"]):
        budget = watchdog_budget_s(spec, r, settings)
        tag = f"[{k + 1}/{len(chunk['runs'])}] {run_label(spec, r)}"
        stream.flush()
        faulthandler.dump_traceback_later(budget, exit=True, file=stream)
        try:
            t0 = time.perf_counter()
            row, cur = analyse_twin(make(r), t_end, settings, _params(spec, r), analysis.get("settling"),
                                    float(analysis.get("transient_ms", 0.0)) * 1e-3,
                                    stored[k].series if stored else None)
            wall = time.perf_counter() - t0
        finally:
            faulthandler.cancel_dump_traceback_later()
        row = {"run": offset + k, **row}
        rows.append(row)
        curves.append(cur)
        times.append(f"{offset + k},{r['delta_e']!r},{wall:.6f},{row['verdict']}")
        if log is not None:
            print(f"{tag}: {wall:.2f} s, {row['verdict']}: {row['reason']}", file=log, flush=True)
    write_chaos_file(out_path, rows, curves, list(CHAOS_COLUMNS))
    if timings_path is not None:
        write_text("\n".join(times) + "\n", timings_path)
    return rows


def merge_chaos(parts, table_path, curves_path):
    """chaos.csv and chaos_curves.h5 of a sweep from its chunk files."""
    return merge_chaos_files(parts, table_path, curves_path)
