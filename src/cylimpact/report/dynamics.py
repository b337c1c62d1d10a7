"""The dynamics stage in the report (issue #19; docs/methods/dynamics.md): the converged lambda(delta)
answer of each method at the paper's named clearances (convergence.csv of `snakemake dynamics`),
beside the default run's lambda(delta) at its own resolution (fsle.csv of Fig 16's sweep) and the
Benettin exponent of the chaos stage (chaos.csv of Fig 15's sweep); D(m) and the surrogate test of
the Fig 14 runs.  Read by the claims X1-X6 (report.chaos) and D1 (report.dimension) and by the
report's dynamics sections."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

BENETTIN_LIMITS = ("Benettin (chaos stage): one resolution, the twins' first t_max_ms from rest (the impacting "
                   "transient, before the settled motion), one number whatever the scale; the modal method loses "
                   "energy at impacts, so its exponent falls with time; the wave solver's is 0 by construction "
                   "below its quantisation scale (docs/methods/dynamics.md §5)")


def convergence_table(cfg: dict) -> pd.DataFrame | None:
    """This configuration's convergence.csv (config.dynamics.convergence_files), or None when the
    study was not run."""
    from cylimpact.config.dynamics import convergence_files

    files = convergence_files(cfg)
    if not files or not all(Path(p).exists() for p in files):
        return None
    return pd.read_csv(files[0])


def answers(conv: pd.DataFrame | None, solver: str) -> dict:
    """{delta_e: {class, lo, hi, lam, err, text, resolutions}} of one solver in convergence.csv."""
    if conv is None:
        return {}
    out = {}
    mine = conv["solver"].astype(str) == solver
    if "variant" in conv:                       # the solver's default variant (the sub-step switch: substep_answers)
        mine &= conv["variant"].fillna("").astype(str) == ""
    for r in conv[mine].to_dict("records"):
        out[round(float(r["delta_e"]), 9)] = {"class": str(r["class"]), "lo": float(r["scale_lo"]),
                                              "hi": float(r["scale_hi"]), "lam": float(r["lambda_per_s"]),
                                              "err": float(r["lambda_err_per_s"]), "text": str(r["text"]),
                                              "resolutions": str(r["resolutions"])}
    return out


def answers_json(ans: dict) -> str:
    """The `converged` column of a claim row (report.compare reads it): {delta_e: answer}."""
    keep = ("class", "lo", "hi", "lam", "err")
    return json.dumps({f"{de:g}": {k: (None if isinstance(v[k], float) and not np.isfinite(v[k]) else v[k])
                                   for k in keep} for de, v in sorted(ans.items())})


def nearest_row(table: pd.DataFrame | None, de: float, tol: float = 1e-9):
    """The row of `table` at clearance de (None if there is none)."""
    if table is None or not len(table):
        return None
    d = np.abs(table["delta_e"].to_numpy(float) - de)
    i = int(np.argmin(d))
    return table.iloc[i] if d[i] <= tol else None


def benettin_text(chaos: pd.DataFrame | None, de: float) -> str:
    r = nearest_row(chaos, de)
    if r is None:
        return "–"
    lam, err = float(r["lambda_per_s"]), float(r["lambda_err_per_s"])
    return f"{lam:.3g} ± {err:.2g} ({r['verdict']})" if np.isfinite(lam) else "not computed"


def own_text(fsle: pd.DataFrame | None, de: float) -> str:
    r = nearest_row(fsle, de)
    if r is None:
        return "–"
    v, t = str(r["verdict"]), str(r["text"])
    return t if t.startswith(v) else f"{v}: {t}"          # most texts open with their verdict


def regime_of(de: float) -> str:
    """The paper's regime (analysis.chaos_stage.PAPER_REGIMES) containing de, or ''."""
    from cylimpact.analysis.chaos_stage import PAPER_REGIMES

    for name, lo, hi, _, _ in PAPER_REGIMES:
        if lo - 1e-9 <= de <= hi + 1e-9:
            return name
    return ""


def substep_answers(conv: pd.DataFrame | None, solver: str) -> dict:
    """{delta_e: {class, text, resolutions, benettin, benettin_agree}} of the solver's sub-step switch
    variant in convergence.csv (rows of `solver` with variant 'substep'), or {} when the study did not
    run one (a solver without that switch has none)."""
    if conv is None or "variant" not in conv:
        return {}
    sub = conv[(conv["variant"].fillna("").astype(str) == "substep") & (conv["solver"].astype(str) == str(solver))]
    return {round(float(r["delta_e"]), 9): {"class": str(r["class"]), "text": str(r["text"]),
                                            "resolutions": str(r["resolutions"]), "benettin": str(r["benettin"] or ""),
                                            "benettin_agree": bool(r["benettin_agree"])}
            for r in sub.fillna({"benettin": ""}).to_dict("records")}


def substep_text(sub: dict, de: float) -> str:
    """The sub-step switch's evidence at one clearance, for a claim's note ('' without it): its
    lambda(delta) answer and its Benettin exponent against h, and whether the latter converged."""
    a = sub.get(round(float(de), 9))
    if a is None:
        return ""
    ben = (f"; Benettin against h {a['benettin']} 1/s ({'the two finest agree within 2 errors' if a['benettin_agree'] else 'the two finest differ beyond 2 errors: not converged in h'})"
           if a["benettin"] else "")
    return f" [sub-step switch: {a['text']}{ben}]"
