"""The report's sections besides the claims: the energy audit, how N_c depends on the cluster
rule, the chaos tables, the converged lambda(delta) answers and D(m) with the surrogate test
(issue #19), and the benchmark tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from cylimpact.analysis.clusters import cluster_count_vs_parameter
from cylimpact.analysis.sweep import contacts, reference_period
from cylimpact.report.chaos import chaos_table
from cylimpact.report.claim import NOTES
from cylimpact.report.markdown import md_table
from cylimpact.solvers import registry


def energy_table(tables: list) -> pd.DataFrame:
    """One row per figure sweep: the energy audit of its runs (J/m at p0).

    tables: [(figure, sweep label, DataFrame with energy_* and detection columns)]. The continuum
    conserves E = kinetic + strain - work of p1 (E = 0 at t = 0); the oscillation energy available
    is ~1.1 J/m for the main geometry at p0 = 1 MPa (docs/methods/solver-energy.md).
    """
    rows = []
    for fig, label, df in tables:
        if "energy_last_J_per_m" not in df:
            continue
        d = df.drop_duplicates(subset=[c for c in ("delta_e", "N", "n", "detection", "h_um") if c in df])
        drift = d.energy_last_J_per_m - d.energy_first_J_per_m
        det = sorted({str(x) for x in d.detection.fillna("") if str(x)}) if "detection" in d else []
        rows.append({"figure": fig, "sweep": label, "runs": len(d), "detection": ",".join(det) or "–",
                     "E_first_mean_J_per_m": float(d.energy_first_J_per_m.mean()),
                     "drift_min_J_per_m": float(drift.min()), "drift_max_J_per_m": float(drift.max()),
                     "runaway": bool((drift > 1.0).any())})
    return pd.DataFrame(rows)


def cluster_rule_sensitivity(runs: list, t_ref: float, fractions=(0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0)):
    """N_c of each run against the cluster rule's gap_fraction (analysis.cluster_gap_fraction)."""
    cols = {}
    for run in runs:
        ti, ts, pk = contacts(run.events)
        t1 = float(run.t_stop) + 1e-12
        df = cluster_count_vs_parameter(ti, ts, np.nan_to_num(pk), (0.0, t1), t_ref, fractions)
        ident = registry.run_identity(run)
        cols[f"De={ident['delta_e']:g}, {registry.get(ident['solver']).tag(ident)}"] = df.n_clusters.to_numpy()
    return pd.DataFrame({"gap_fraction": list(fractions), **cols})


ENERGY_INTRO = ("E = kinetic + strain − work of p1 (J/m at p0 = 1 MPa) before the first and after the last "
                "event. The continuum conserves E. The wave solver does too, to round-off, through any number of "
                "contacts; `refined` modal runs lose energy at every impact (truncation of the velocity jump to N "
                "modes, ∝ 1/N per impact, docs/methods/solver-energy.md), `paper` runs gain it (overlap projected "
                "into the welded basis). A drift comparable to the ~1.1 J/m of oscillation energy means the late part "
                "of a long run is numerically damped (refined) or pumped (paper). `runaway` flags a gain above 1 J/m.")


def energy_section(srcs: dict) -> str:
    audit = [(f"{fig} ({s})", lab, df) for s, src in srcs.items() for fig in sorted(src.cfg["figures"])
             for name in ("counts", "peaks", "dimension") for lab, df, _, _ in src.tables(fig, name)]
    etab = energy_table(audit)
    return ENERGY_INTRO + "\n\n" + md_table(etab) if len(etab) else "no energy data"


def cluster_rule_section(cfg: dict, srcs: dict) -> tuple[str, str] | None:
    """N_c against the cluster rule's threshold for the runs of Figs 2 and 8, every method."""
    sens = None
    for s, src in srcs.items():
        for fig in ("fig02", "fig08"):
            for _, _, sid, spec in src.tables(fig, "counts"):
                t_ref = reference_period(spec["radii"], cfg["material"])  # each geometry its own 1/f_T
                part = cluster_rule_sensitivity(src.runs(sid, spec, series=False), t_ref)
                part.columns = ["gap_fraction"] + [f"{s}, {spec['geometry']}, {c}" for c in part.columns[1:]]
                sens = part if sens is None else sens.merge(part, on="gap_fraction")
    if sens is None:
        return None
    return ("How N_c depends on the cluster rule",
            "N_c against `analysis.cluster_gap_fraction` (threshold on the free flight between contacts, in units "
            "of each geometry's 1/f_T; the config uses "
            f"{cfg['analysis']['cluster_gap_fraction']}) for the runs of Figs 2 and 8 under each method "
            f"([reproduction notes A13]({NOTES})).\n\n" + md_table(sens, floatfmt="{:g}"))


def benchmark_sections(benchmark_tables: dict) -> list:
    out = []
    for title, path in benchmark_tables.items():
        if Path(path).exists():
            png = Path(path).with_suffix(".png")
            img = f"\n\n![{png.name}](../benchmarks/{png.name})" if png.exists() else ""
            out.append((title, md_table(pd.read_csv(path)) + img))
        else:
            out.append((title, f"`{path}` not generated in this run (`snakemake benchmarks`)."))
    return out


def chaos_sections(srcs: dict) -> list:
    """The per-clearance chaos tables of Figs 12-14 and, when short, of the bifurcation sweep."""
    out = []
    for s, src in srcs.items():
        for fig, what in (("fig14", "the clearances of Figs 12-14"), ("fig15", "the bifurcation sweep (Fig 15)")):
            t = src.first(fig, "chaos")
            if t is not None and len(t) and (fig == "fig14" or len(t) <= 40):
                out.append((f"Is it chaos? {what}, {s}", md_table(chaos_table(t))))
    return out


def _fsle_table(src):
    """fsle.csv of the first figure that reads the dynamics stage (Fig 16), for this method."""
    from cylimpact.config.dynamics import fsle_figures

    figs = fsle_figures(src.cfg)
    return (src.first(figs[0], "fsle"), figs[0]) if figs else (None, None)


def converged_section(cfg: dict, srcs: dict) -> tuple[str, str] | None:
    """Per clearance of Fig 16's sweep, each method's Benettin exponent (chaos stage, Fig 15), its
    lambda(delta) at the default run's resolution (Fig 16) and its converged answer (the convergence
    study, when it exists), and whether the converged answers agree (report.compare.converged_label)."""
    from cylimpact.report.compare import combined_label, converged_label
    from cylimpact.report.dynamics import (BENETTIN_LIMITS, answers, benettin_text, convergence_table, own_text,
                                           regime_of, substep_answers)

    conv = convergence_table(cfg)
    sub = {s: a for s in srcs if (a := substep_answers(conv, s))}      # sub-step switch variants, if run
    per = {}
    for s, src in srcs.items():
        fsle, fig = _fsle_table(src)
        per[s] = (fsle, src.first("fig15", "chaos"), answers(conv, s))
    des = sorted({round(float(x), 9) for fsle, _, ans in per.values() for x in
                  (list(fsle.delta_e) if fsle is not None else []) + list(ans)})
    if not des:
        return None
    rows, by_range = [], {}
    for de in des:
        row = {"paper's range": regime_of(de) or "–", "De (m^3/N)": de}
        for s, (fsle, chaos, ans) in per.items():
            row[f"{s}: Benettin (1/s)"] = benettin_text(chaos, de)
            row[f"{s}: λ(δ), default run"] = own_text(fsle, de)
            row[f"{s}: converged λ(δ)"] = ans[de]["text"] if de in ans else "not computed (snakemake dynamics)"
        for s, by_de in sub.items():             # a solver's sub-step switch (a study variant): no claim reads it
            a = by_de.get(de)
            row[f"{s} sub-step: converged λ(δ)"] = a["text"] if a else "–"
            row[f"{s} sub-step: Benettin against h (1/s)"] = (
                (a["benettin"] + ("; two finest agree" if a["benettin_agree"] else "; not converged in h")) if a and a["benettin"] else "–")
        pair = [per[s][2].get(de) for s in per]
        label = converged_label(*pair[:2]) if len(pair) >= 2 else "one method only"
        row["methods"] = label
        by_range.setdefault(row["paper's range"], []).append(label)
        rows.append(row)
    if conv is None:
        status = ("The convergence study was **not run** for this configuration (`snakemake dynamics`, not part of the "
                  "default run): every converged answer is 'not computed'; the default run's λ(δ) is one resolution "
                  "per method and is no converged answer.")
    else:
        res = "; ".join(f"{s}: {', '.join(sorted({a['resolutions'] for a in ans.values()}))}"
                        for s, (_, _, ans) in per.items() if ans)
        status = (f"The convergence study is **present** (`snakemake dynamics`; resolutions {res}): a method's answer "
                  "is read where λ(δ) no longer changes between its two finest resolutions (within 2 combined errors; "
                  "docs/methods/dynamics.md §7).")
    ranges = "; ".join(f"{k}: {combined_label(v)}" for k, v in by_range.items() if k != "–")
    body = (status + " `methods`: `robust` where both methods' converged λ(δ) agree on a common scale range, "
            "`method-dependent` where they disagree there, `undecided` where their ranges do not overlap, "
            "`not converged` where a method has no converged answer. Per paper range: " + (ranges or "none") + ". "
            + BENETTIN_LIMITS + ".\n\n" + md_table(pd.DataFrame(rows), floatfmt="{:g}"))
    return "Is it chaos? λ(δ) at the paper's named clearances, converged in resolution", body


def scan_section(srcs: dict) -> tuple[str, str] | None:
    """D2 and D1 against m and the surrogate test of the Fig 14 runs, every method."""
    rows = []
    for s, src in srcs.items():
        v = src.first("fig14", "dimension_scan_verdicts")
        if v is None:
            continue
        for r in v.sort_values("delta_e").itertuples():
            rows.append({"method": s, "De (m^3/N)": r.delta_e, "D2 against m": r.D2_verdict,
                         "D1 against m": r.D1_verdict or "–",
                         "surrogates": f"{r.surrogate_verdict} (p = {r.surrogate_p:.2f}, gain {r.surrogate_gain:.3f})",
                         "samples (scan / surrogates)": f"{int(r.n_points)} / {int(r.surrogate_points)}"})
    if not rows:
        return None
    return ("Dimension against the embedding dimension and the surrogate test (Fig 14 runs)",
            "D2 (correlation sum, Theiler window) and D1 (box counting) for m = 2 … 8; a plateau counts only if it "
            "is also independent of m (saturation, docs/methods/dynamics.md §3). Surrogates: IAAFT, zeroth-order "
            "prediction error, one-sided rank test; a rejection says 'not a linear Gaussian process' (a line spectrum "
            "with noise is rejected too, §4), not 'chaotic'.\n\n" + md_table(pd.DataFrame(rows), floatfmt="{:g}"))
