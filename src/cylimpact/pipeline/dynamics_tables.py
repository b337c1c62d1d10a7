"""The dynamics stage's tables: a sweep's fsle.csv and fsle_curves.h5 from its chunk files
(`merge_fsle`), and the convergence study's convergence.csv (`fsle_convergence`: the fsle_curves.h5
of each solver's convergence sweep, compared between its two finest resolutions; docs/schema.md).
Apart from pipeline.dynamics so that these jobs import no solver code.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from cylimpact.analysis.dynamics_stage import (BENETTIN_COLUMNS, FSLE_ARRAYS, FSLE_COLUMNS, GROUP_COLUMNS, convergence,
                                               dynamics_settings, result_from_arrays)
from cylimpact.io.atomic import write_csv
from cylimpact.io.dynamics import merge_run_arrays, read_fsle_curves, write_run_arrays
from cylimpact.solvers.registry import params_identity, spec_of


def merge_fsle(parts, table_path, curves_path) -> pd.DataFrame:
    """fsle.csv and fsle_curves.h5 of a sweep from its chunk files."""
    return merge_run_arrays(parts, table_path, curves_path, FSLE_ARRAYS)


#: convergence.csv: column -> unit (docs/schema.md lists the same).
CONVERGENCE_COLUMNS = {
    "solver": "modal | wave", "variant": "'' (the solver's default) or 'substep' (the wave solver's sub-step switch)",
    "delta_e": "m^3/N",
    "resolutions": "the resolutions run, coarse to fine ('N = 25, ..., N = 400')",
    "finest": "the two finest compared ('N = 200 / N = 400')",
    "class": "chaotic | regular | not converged",
    "scale_lo": "(J/m)^(1/2), lower edge of the converged range (chaotic: delta*)",
    "scale_hi": "(J/m)^(1/2), upper edge", "lambda_per_s": "1/s (chaotic only)", "lambda_err_per_s": "1/s",
    "levels_both": "levels admissible at both finest resolutions", "levels_agree": "of those, agreeing",
    "verdicts": "fsle.csv verdict of each resolution, coarse to fine",
    "delta_q": "(J/m)^(1/2), delta_q of each resolution (empty: not a piecewise isometry)",
    "t_first_s": "s, first pair's start (finest)", "t_end_s": "s, end of the last pair (finest)",
    "settled": "bool, every resolution's reference had settled by its first pair",
    "text": "the converged answer in words",
    "dq_starts": "(J/m)^(1/2), the delta_q every resolution's starts are multiples of (NaN: starts of its own)",
    "benettin": "Benettin (tangent) exponent of each resolution, coarse to fine ('h = 1 mm: 1656 +- 145'; 1/s; empty: not run)",
    "benettin_lambda_per_s": "1/s, the finest resolution's Benettin exponent", "benettin_err_per_s": "1/s, its batch error",
    "benettin_agree": "bool, the two finest Benettin exponents agree within conv_sigmas combined errors",
}


def _by_clearance(table: pd.DataFrame, curves: dict) -> dict:
    """{delta_e: [(fineness, label, row, arrays)]} of one convergence sweep."""
    out = {}
    for r in table.itertuples():
        spec = spec_of(r._asdict())
        ident = params_identity(r._asdict())
        out.setdefault(round(float(r.delta_e), 9), []).append((spec.fineness(ident), spec.short_label(ident), r,
                                                                curves[int(r.run)]))
    return {de: sorted(v, key=lambda x: x[0]) for de, v in out.items()}


def _num(r, col) -> float:
    v = getattr(r, col, np.nan)
    try:
        return float(v)
    except (TypeError, ValueError):
        return np.nan


def benettin_columns(items, settings: dict) -> dict:
    """The Benettin columns of one clearance's runs (coarse to fine): per resolution, the finest and
    whether the two finest agree within conv_sigmas combined errors (columns empty / NaN when the
    study ran none)."""
    vals = [(lab, _num(r, "benettin_per_s"), _num(r, "benettin_err_per_s")) for _, lab, r, _ in items]
    if not any(np.isfinite(v) for _, v, _ in vals):
        return {"benettin": "", "benettin_lambda_per_s": np.nan, "benettin_err_per_s": np.nan, "benettin_agree": False}
    (_, la, ea), (_, lb, eb) = (vals[-2], vals[-1]) if len(vals) > 1 else (vals[-1], (None, np.nan, np.nan))
    agree = bool(np.isfinite(la) and np.isfinite(lb) and abs(la - lb) <= float(settings["conv_sigmas"]) * np.hypot(ea, eb))
    return {"benettin": "; ".join(f"{lab}: {v:.4g} ± {e:.2g}" for lab, v, e in vals), "benettin_lambda_per_s": vals[-1][1],
            "benettin_err_per_s": vals[-1][2], "benettin_agree": agree}


def variant_of(table: pd.DataFrame) -> str:
    """'substep' for a sweep of the wave solver's sub-step switch (its detection column), else ''."""
    return "substep" if "detection" in table and bool((table["detection"].astype(str) == "substep").any()) else ""


def convergence_rows(table: pd.DataFrame, curves: dict, settings: dict) -> list:
    """One convergence.csv row per clearance of one solver's convergence sweep (fsle.csv, fsle_curves)."""
    rows, variant = [], variant_of(table)
    for de, items in sorted(_by_clearance(table, curves).items()):
        res = [result_from_arrays(a, float(r.delta_q), float(r.step_s)) for _, _, r, a in items]
        labels = [lab for _, lab, _, _ in items]
        c = convergence(res, settings, labels)
        fine = items[-1][2]
        rows.append({"solver": str(fine.solver), "variant": variant, "delta_e": de, "resolutions": ", ".join(labels),
                     "finest": " / ".join(labels[-2:]), "class": c["class"], "scale_lo": c["lo"], "scale_hi": c["hi"],
                     "lambda_per_s": c["lam"], "lambda_err_per_s": c["err"],
                     "levels_both": int(np.sum(c["both"])) if c["both"] is not None else 0,
                     "levels_agree": int(np.sum(c["agree"])) if c["agree"] is not None else 0,
                     "verdicts": "; ".join(f"{lab}: {r.verdict}" for _, lab, r, _ in items),
                     "delta_q": "; ".join(f"{float(r.delta_q):.3g}" for _, _, r, _ in items
                                          if np.isfinite(float(r.delta_q)) or float(r.delta_q) == np.inf),
                     "t_first_s": float(fine.t_first_s), "t_end_s": float(fine.t_end_s),
                     "settled": bool(all(bool(r.settled_by_first) for _, _, r, _ in items)),
                     "text": c["text"], "dq_starts": _num(fine, "dq_starts"), **benettin_columns(items, settings)})
    return rows


def fsle_convergence(tables: list, curve_paths: list, analysis: dict, out_path, curves_out=None) -> pd.DataFrame:
    """convergence.csv from each solver's convergence sweep (fsle.csv paths, fsle_curves.h5 paths), and
    (curves_out) every run of them in one file: fsle.csv's columns plus `sweep_run` (the run in its
    sweep); `run` numbers the runs of all sweeps in order."""
    settings = dynamics_settings(analysis)
    rows, all_rows, all_arrays = [], [], []
    extra = {c: np.nan for c in (*BENETTIN_COLUMNS, *GROUP_COLUMNS)}
    for tp, cp in zip(tables, curve_paths):
        table, curves = pd.read_csv(tp), read_fsle_curves(cp)
        rows += convergence_rows(table, curves, settings)
        for r in table.to_dict("records"):
            all_rows.append({**extra, **r, "run": len(all_rows), "sweep_run": int(r["run"])})
            all_arrays.append(curves[int(r["run"])])
    out = pd.DataFrame(rows, columns=list(CONVERGENCE_COLUMNS))
    write_csv(out, out_path)
    if curves_out is not None:
        write_run_arrays(curves_out, all_rows, all_arrays, list(FSLE_COLUMNS) + ["sweep_run", *extra], FSLE_ARRAYS)
    return out
