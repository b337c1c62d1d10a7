"""Claims X1-X6 beyond the paper's numbers: its regimes along the clearance against the converged
lambda(delta) answers of the convergence study (`snakemake dynamics`, report.dynamics) when it exists,
else against our chaos verdicts (chaos.csv of Fig 15: Lyapunov exponent from twins, 0-1 test, impact
map; analysis.chaos_stage); and the per-clearance chaos table of the report."""

from __future__ import annotations

import numpy as np
import pandas as pd

from cylimpact.analysis.chaos_stage import PAPER_REGIMES, class_of, lambda_sign, readoff_text
from cylimpact.report.claim import Claim
from cylimpact.solvers import registry

SOURCE = "Fig 15 sweep (chaos.csv)"
MAJORITY = "majority of the range's clearances"
X6 = Claim("X6", "regimes read off the chaos verdicts (lambda, K, impact map) along De",
           "periodic < 0.5; quasi-periodic 0.5/0.6–1.5; chaotic 1.9; intermittent 2.725; periodic large De",
           "De ranges (m^3/N)")


def regime_claims() -> tuple[Claim, ...]:
    """X1-X5: one claim per regime the paper names (analysis.chaos_stage.PAPER_REGIMES)."""
    return tuple(Claim(cid, f"{text}: {'regular (periodic or quasi-periodic)' if kind == 'regular' else 'chaotic'} "
                            f"for De in {lo:g}–{hi:g}", kind, "clearances", tolerance=MAJORITY)
                 for cid, (_, lo, hi, kind, text) in zip(("X1", "X2", "X3", "X4", "X5"), PAPER_REGIMES))


def chaos_table(table: pd.DataFrame) -> pd.DataFrame:
    """The per-clearance chaos verdicts of one sweep under one solver (chaos.csv), for the report:
    Delta_e, lambda +- error (1/s), converged, K and its input, impacts in the window, impact-map
    period, verdict."""
    t = table.sort_values("delta_e")
    per = t["map_period"].to_numpy(float)
    return pd.DataFrame({
        "De (m^3/N)": t["delta_e"].to_numpy(float),
        "lambda (1/s)": [f"{a:.4g} ± {b:.2g}" if np.isfinite(a) else "not computed"
                         for a, b in zip(t["lambda_per_s"], t["lambda_err_per_s"])],
        "converged": ["yes" if bool(c) else "no" for c in t["lambda_converged"]],
        "K": [f"{k:.3f} ({s})" if np.isfinite(k) else "–" for k, s in zip(t["K"], t["K_source"].fillna(""))],
        "impacts": t["n_impacts"].astype(int).to_numpy(),
        "map period": ["–" if not np.isfinite(p) else "none" if p == 0 else str(int(p)) for p in per],
        "verdict": t["verdict"].astype(str).to_numpy(),
        "class": [class_of(str(v)) for v in t["verdict"]],
    })


def _range_claim(claim: Claim, t, lo, hi, src, solver_txt):

    want = claim.paper
    d = t[(t.delta_e >= lo - 1e-9) & (t.delta_e <= hi + 1e-9)]
    if not len(d):
        return claim.row(None, src, f"no clearance of this sweep in {lo:g}–{hi:g} ({solver_txt})")
    cls = d.verdict.astype(str).map(class_of)
    counts = d.verdict.astype(str).value_counts().to_dict()
    hit, other = int((cls == want).sum()), int((cls == ("regular" if want == "chaotic" else "chaotic")).sum())
    lam = d.lambda_per_s.to_numpy(float)
    signs = pd.Series([lambda_sign(a, b) for a, b in zip(lam, d.lambda_err_per_s)]).value_counts().to_dict()
    ks = d.K_says.fillna("").astype(str).replace("", "not computed").value_counts().to_dict()
    note = (f"{solver_txt}; De {lo:g}–{hi:g}: " + ", ".join(f"{v} {n}" for v, n in sorted(counts.items()))
            + f"; lambda {np.nanmin(lam):.3g}–{np.nanmax(lam):.3g} 1/s, its sign alone: "
            + ", ".join(f"{k} {n}" for k, n in sorted(signs.items()))
            + "; K alone: " + ", ".join(f"{k} {n}" for k, n in sorted(ks.items())))
    unclassed = len(d) - hit - other            # verdict 'inconclusive': neither chaotic nor regular
    verdict = ("agrees" if hit > len(d) / 2 else "disagrees" if other > len(d) / 2
               else "inconclusive" if unclassed > len(d) / 2 else "mixed")
    if verdict == "inconclusive":
        note += f"; inconclusive: {unclassed} of {len(d)} clearances have no class (the indicators say neither)"
    elif verdict == "mixed":
        note += "; mixed: no majority either way (the indicators disagree, or the runs split)"
    return claim.row(f"{want} {hit} of {len(d)}", src, note, verdict=verdict)


def chaos_claims(table: pd.DataFrame | None, solver: str, source: str = SOURCE) -> list:
    """The paper's regimes (analysis.chaos_stage.PAPER_REGIMES) beside the chaos verdicts of one
    sweep under one solver (its chaos.csv): one row per regime (our verdict class in the paper's
    range: agrees when the majority of its clearances read as the paper says) and a qualitative
    row with this method's read-off (the ranges of De it reads chaotic / regular).  Ids X1-X6
    (the solver is named in the source)."""
    src = f"{source}, {solver}"
    claims = regime_claims()
    if table is None or table.empty:
        return [c.row(None, src) for c in claims] + [X6.row(None, src, text="regimes read off the chaos verdicts")]
    txt = registry.get(solver).table_text(table)
    rows = [_range_claim(c, table, lo, hi, src, txt) for c, (_, lo, hi, _, _) in zip(claims, PAPER_REGIMES)]
    read = readoff_text(table.delta_e.to_numpy(float), table.verdict.astype(str).to_numpy())
    conv = int(table.lambda_converged.astype(bool).sum())
    rows.append(X6.row(read, src, f"{txt}; {len(table)} clearances, lambda converged in {conv}; twins to "
                       f"{float(table.t_end_s.max()) * 1e3:g} ms; runs of fewer than 3 clearances are counted as "
                       "exceptions of the range they interrupt"))
    return rows


CONVERGED_SOURCE = "convergence study (snakemake dynamics: convergence.csv)"


def converged_claims(ans: dict, solver: str, chaos: pd.DataFrame | None = None, substep: dict | None = None) -> list:
    """X1-X6 from the converged lambda(delta) answers of one solver ({delta_e: answer},
    report.dynamics.answers): per regime of the paper, its clearances of the convergence study;
    'not converged' when any of them is (the note names the resolutions tried), else 'agrees' when
    every one reads the paper's class, 'disagrees' otherwise; no clearance of the study in the range:
    'not computed'.  X6: the answers along De (qualitative).  Each row carries its answers (the
    `converged` column) so that report.compare labels it clearance by clearance; the Benettin exponent
    of the chaos stage (Fig 15's chaos.csv) stands beside each answer in the note, with its limits, and
    (substep: report.dynamics.substep_answers, the wave solver) the sub-step switch's lambda(delta)
    answer and Benettin exponent against h: a third number where that exponent converged in h."""
    from cylimpact.analysis.chaos_stage import PAPER_REGIMES
    from cylimpact.report.dynamics import BENETTIN_LIMITS, answers_json, benettin_text, substep_text

    src = f"{CONVERGED_SOURCE}, {solver}"
    rows = []
    for c, (_, lo, hi, _, _) in zip(regime_claims(), PAPER_REGIMES):
        des = [de for de in sorted(ans) if lo - 1e-9 <= de <= hi + 1e-9]
        if not des:
            rows.append(c.row(None, src, f"no clearance of the convergence study in {lo:g}–{hi:g}"))
            continue
        classes = [ans[de]["class"] for de in des]
        stuck = [de for de, k in zip(des, classes) if k == "not converged"]
        hit = sum(k == c.paper for k in classes)
        verdict = "not converged" if stuck else "agrees" if hit == len(des) else "disagrees"
        value = (f"not converged at {len(stuck)} of {len(des)}" if stuck else f"{c.paper} {hit} of {len(des)}")
        note = "; ".join(f"De = {de:g}: {ans[de]['text']} [Benettin {benettin_text(chaos, de)} 1/s]"
                         f"{substep_text(substep or {}, de)}" for de in des)
        row = c.row(value, src, note + f"; {BENETTIN_LIMITS}", verdict=verdict)
        rows.append({**row, "converged": answers_json({de: ans[de] for de in des})})
    read = "; ".join(f"{de:g} {ans[de]['class']}" for de in sorted(ans))
    res = sorted({ans[de]["resolutions"] for de in ans})
    rows.append({**X6.row(read, src, f"converged lambda(delta) at the study's clearances (resolutions: "
                          f"{'; '.join(res)}); two finest compared", text="regimes read off the converged lambda(delta)"),
                 "converged": answers_json(ans)})
    return rows


def evaluate(cfg: dict, src) -> list:
    """X1-X6 under the method of `src` (report.sources.MethodSources): from the converged lambda(delta)
    answers when the convergence study exists, else from the chaos stage's verdicts of Fig 15."""
    from cylimpact.report.dynamics import answers, convergence_table, substep_answers

    chaos = src.first("fig15", "chaos")
    conv = convergence_table(cfg)
    ans = answers(conv, src.solver)
    if ans:
        return converged_claims(ans, src.solver, chaos, substep_answers(conv, src.solver) or None)
    rows = chaos_claims(chaos, src.solver)
    return [{**r, "note": (r["note"] + "; " if r["note"] else "") + "converged lambda(delta): the convergence study "
             "was not run (snakemake dynamics)"} if r["id"] == "X6" else r for r in rows]
