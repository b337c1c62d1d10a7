"""The reproduction report under every configured method: claims.csv and report.md.

Each claim of the paper is evaluated once per solver (`method_claims`: the same functions on the
tables of the figures built with that solver), then set side by side (`compare_methods`): the
value and verdict under each method, and whether the result belongs to the cylinders (`robust`:
the methods agree within the claim's tolerance) or to the method (`method-dependent`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from cylimpact.model.material import Geometry, Material
from cylimpact.report import claims as C
from cylimpact.report.sources import MethodSources

CSV_COLUMNS = ["id", "claim", "paper_value", "our_value", "unit", "tolerance", "verdict"]
SOLVER_TITLES = {"modal": "modal method (the paper's: N modes, projection at every event)",
                 "wave": "wave solver (exact transport at CFL 1, energy-conserving contact)"}


def wave_frequency_claims(radii: dict, material: dict, h_um: int) -> list:
    """F1-F4 from the eigenvalues of the wave solver's one-step map at cell width h_um (um)."""
    from cylimpact.solvers.wave.spectrum import natural_frequencies_hz

    g, mat = Geometry(**radii), Material(**material)
    h = h_um * 1e-6
    fi, fo = natural_frequencies_hz(g, mat, h, "free", [2609.0, 1523.0])
    ft = natural_frequencies_hz(g, mat, h, "welded", [2052.0, 6754.0, 12739.0])
    src = f"wave solver's one-step map, h = {h_um} um"
    return [C._row("F1", "first frequency of the interior cylinder", 2609.0, fi, "Hz", 1.0, src),
            C._row("F2", "first frequency of the outer cylinder", 1523.0, fo, "Hz", 1.0, src),
            C._row("F3", "first frequency of the assumed total cylinder", 2052.0, ft[0], "Hz", 1.0, src),
            C._row("F4", "'second' natural frequency of the total cylinder", 12739.0, ft[2], "Hz", 1.0, src,
                   f"the discrete system has a root at {ft[1]:.1f} Hz between them too")]


def method_claims(cfg: dict, src: MethodSources) -> pd.DataFrame:
    """Every claim of the paper from the tables of the figures built with src.solver."""
    main, mat = cfg["geometries"]["main"], cfg["material"]
    if src.solver == "wave":
        rows = wave_frequency_claims(main, mat, cfg["numerics"]["wave"]["h_um"])
    else:
        rows = C.frequency_claims(main, mat) + [C.peak_ratio_claim(main, mat)]
    f10 = src.tables("fig10", "peaks")
    rows += C.spectral_claims(f10[0][1] if f10 else None, src.spectra(f10[0][2]) if f10 else None)
    rows += C.cluster_claims(src.first("fig02", "counts", "c"), src.first("fig02", "clusters", "c"),
                             [(lab, df) for lab, df, _, _ in src.tables("fig04", "counts")])
    rows += C.sweep_claims(src.first("fig05", "counts", "coarse"), src.first("fig07", "peaks"),
                           [df for _, df, _, _ in src.tables("fig02", "counts")])
    rows += C.dimension_claims(src.first("fig14", "dimension"))
    rows.append(C.intermittency_claim(src.first("fig11", "counts")))
    rows += C.chaos_claims(src.first("fig15", "chaos"), src.solver)
    return pd.DataFrame(rows)


def _same_within_tolerance(a, b) -> bool:
    """Whether two methods' rows of one claim agree: numbers within the claim's tolerance (relative
    to the paper's value where the claim is relative), else the same verdict."""
    if np.isfinite(a.value_num) and np.isfinite(b.value_num) and np.isfinite(a.tol_num):
        scale = abs(a.paper_num) if a.tol_rel and np.isfinite(a.paper_num) else 1.0
        return abs(a.value_num - b.value_num) <= a.tol_num * scale
    return a.verdict == b.verdict


def methods_verdict(rows: list) -> str:
    """'robust', 'method-dependent' or 'one method only' for one claim's rows (one per method)."""
    done = [r for r in rows if r.verdict != "not computed"]
    if len(done) < 2:
        return "one method only" if done else "not computed"
    return "robust" if all(_same_within_tolerance(done[0], r) for r in done[1:]) else "method-dependent"


def compare_methods(per_method: dict) -> pd.DataFrame:
    """One row per claim: the claim, the paper's value, each method's value and verdict
    (`<solver>_value`, `<solver>_verdict`), `our_value`/`verdict` of the first (default) method,
    and `methods` (robust / method-dependent)."""
    solvers = list(per_method)
    base = per_method[solvers[0]]
    ids = list(dict.fromkeys(i for t in per_method.values() for i in t.id))
    out = []
    for cid in ids:
        rows = {s: t[t.id == cid].iloc[0] for s, t in per_method.items() if (t.id == cid).any()}
        ref = rows.get(solvers[0], next(iter(rows.values())))
        row = {"id": cid, "claim": ref.claim, "paper_value": ref.paper_value, "unit": ref.unit,
               "tolerance": ref.tolerance, "source": ref.source}
        row["our_value"] = rows[solvers[0]].our_value if solvers[0] in rows else ""
        row["verdict"] = rows[solvers[0]].verdict if solvers[0] in rows else "not computed"
        for s in solvers:
            r = rows.get(s)
            row[f"{s}_value"] = r.our_value if r is not None else ""
            row[f"{s}_verdict"] = r.verdict if r is not None else "not computed"
            row[f"{s}_note"] = r.note if r is not None else ""
        row["methods"] = methods_verdict([rows[s] for s in solvers if s in rows]) if len(solvers) > 1 else ""
        out.append(row)
    return pd.DataFrame(out)


def csv_columns(solvers: list) -> list:
    """Columns of claims.csv: the default method's as before, then every method's, then the
    robust / method-dependent verdict."""
    extra = [c for s in solvers for c in (f"{s}_value", f"{s}_verdict")]
    return CSV_COLUMNS + (extra + ["methods"] if len(solvers) > 1 else [])


def markdown(table: pd.DataFrame, solvers: list, figures: list, extra_sections: list, header: str = "") -> str:
    """report.md: the claims under each method, the comparison, the extra sections and the figures."""
    lines = [header + "# Reproduction report", "",
             "Every quantitative claim of the paper beside our value under each method: "
             + "; ".join(f"**{s}**: {SOLVER_TITLES.get(s, s)}" for s in solvers) + ". "
             "`robust`: the methods agree within the claim's tolerance (the result belongs to the cylinders); "
             "`method-dependent`: they do not (it belongs to the method). Ambiguities and our decisions: "
             f"[docs/reproduction-notes.md]({C.NOTES}).", ""]
    for s in solvers:
        counts = table[f"{s}_verdict"].value_counts().to_dict() if f"{s}_verdict" in table else {}
        lines.append(f"- verdicts under {s}: " + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())))
    if len(solvers) > 1:
        m = table.methods.value_counts().to_dict()
        lines.append("- across methods: " + ", ".join(f"{k}: {v}" for k, v in sorted(m.items())))
    head = ["id", "claim", "paper"] + [f"{s}" for s in solvers] + (["methods"] if len(solvers) > 1 else []) + ["unit", "tolerance"]
    lines += ["", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in table.itertuples():
        cells = [r.id, r.claim, r.paper_value]
        cells += [f"{getattr(r, f'{s}_value')} (**{getattr(r, f'{s}_verdict')}**)" for s in solvers]
        cells += ([f"**{r.methods}**"] if len(solvers) > 1 else []) + [r.unit, r.tolerance]
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    lines += ["", "## Notes per claim", ""]
    for r in table.itertuples():
        notes = [f"{s}: {getattr(r, f'{s}_note')}" for s in solvers if getattr(r, f"{s}_note")]
        if notes:
            lines.append(f"- **{r.id}** ({r.source}): " + " — ".join(notes))
    for title, body in extra_sections:
        lines += ["", f"## {title}", "", body]
    lines += ["", "## Figures", ""] + [f"![{p}](../figures/{p})" for p in figures]
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- extra sections

ENERGY_INTRO = ("E = kinetic + strain − work of p1 (J/m at p0 = 1 MPa) before the first and after the last "
                "event. The continuum conserves E. The wave solver does too, to round-off, through any number of "
                "contacts; `refined` modal runs lose energy at every impact (truncation of the velocity jump to N "
                "modes, ∝ 1/N per impact, docs/methods/solver-energy.md), `paper` runs gain it (overlap projected "
                "into the welded basis). A drift comparable to the ~1.1 J/m of oscillation energy means the late part "
                "of a long run is numerically damped (refined) or pumped (paper). `runaway` flags a gain above 1 J/m.")


def energy_section(srcs: dict) -> str:
    audit = [(f"{fig} ({s})", lab, df) for s, src in srcs.items() for fig in sorted(src.cfg["figures"])
             for name in ("counts", "peaks", "dimension") for lab, df, _, _ in src.tables(fig, name)]
    etab = C.energy_table(audit)
    return ENERGY_INTRO + "\n\n" + C.md_table(etab) if len(etab) else "no energy data"


def cluster_rule_section(cfg: dict, srcs: dict) -> tuple[str, str] | None:
    """N_c against the cluster rule's threshold for the runs of Figs 2 and 8, every method."""
    from cylimpact.analysis.sweep import reference_period

    sens = None
    for s, src in srcs.items():
        for fig in ("fig02", "fig08"):
            for _, _, sid, spec in src.tables(fig, "counts"):
                t_ref = reference_period(spec["radii"], cfg["material"])  # each geometry its own 1/f_T
                part = C.cluster_rule_sensitivity(src.runs(sid, spec, series=False), t_ref)
                part.columns = ["gap_fraction"] + [f"{s}, {spec['geometry']}, {c}" for c in part.columns[1:]]
                sens = part if sens is None else sens.merge(part, on="gap_fraction")
    if sens is None:
        return None
    return ("How N_c depends on the cluster rule",
            "N_c against `analysis.cluster_gap_fraction` (threshold on the free flight between contacts, in units "
            "of each geometry's 1/f_T; the config uses "
            f"{cfg['analysis']['cluster_gap_fraction']}) for the runs of Figs 2 and 8 under each method "
            f"([reproduction notes A13]({C.NOTES})).\n\n" + C.md_table(sens, floatfmt="{:g}"))


def benchmark_sections(benchmark_tables: dict) -> list:
    from pathlib import Path

    out = []
    for title, path in benchmark_tables.items():
        if Path(path).exists():
            png = Path(path).with_suffix(".png")
            img = f"\n\n![{png.name}](../benchmarks/{png.name})" if png.exists() else ""
            out.append((title, C.md_table(pd.read_csv(path)) + img))
        else:
            out.append((title, f"`{path}` not generated in this run (`snakemake benchmarks`)."))
    return out


def write_report(cfg: dict, solvers: list, figures: list, benchmark_tables: dict, header: str, made: str,
                 out_md, out_csv, out_energy_png, log=None) -> pd.DataFrame:
    """Build claims.csv, report.md and the low-frequency energy plot; return the claims table."""
    from pathlib import Path

    from cylimpact.io.atomic import write_csv, write_text
    from cylimpact.report import energy

    srcs = {s: MethodSources(cfg, s) for s in solvers}
    per_method = {}
    rob = Path("results/benchmarks/spectral_robustness.csv")
    for s, src in srcs.items():
        t = method_claims(cfg, src)
        if s == "modal" and rob.exists():       # the realisations are modal runs (A21)
            t = C.robustness(t, pd.read_csv(rob))
        per_method[s] = C.add_reasons(t, s)
    table = compare_methods(per_method)
    write_csv(table[csv_columns(solvers)], out_csv)
    lf = energy.low_frequency_rms(srcs)
    extra = [("Energy audit of every run behind a figure", energy_section(srcs))]
    if len(lf):
        energy.plot(lf, out_energy_png)
        extra.append(("Low-frequency oscillation energy over time, both methods",
                      "RMS of Ue2 band-passed to 1–5 kHz in consecutive 50 ms windows, for the long runs of Figs 12–14 "
                      "(first and last window per clearance; `last_over_first` < 1: energy left the lowest modes — "
                      "discarded by the modal projections, or moved to fine-scale fronts by the energy-conserving "
                      "wave solver).\n\n" + C.md_table(energy.summary(lf))
                      + f"\n\n![{Path(out_energy_png).name}]({Path(out_energy_png).name})"))
    else:
        write_text("", out_energy_png)
    for s, src in srcs.items():
        for fig, what in (("fig14", "the clearances of Figs 12-14"), ("fig15", "the bifurcation sweep (Fig 15)")):
            t = src.first(fig, "chaos")
            if t is not None and len(t) and (fig == "fig14" or len(t) <= 40):
                extra.append((f"Is it chaos? {what}, {s}", C.md_table(C.chaos_table(t))))
    sens = cluster_rule_section(cfg, srcs)
    if sens:
        extra.append(sens)
    extra += benchmark_sections(benchmark_tables)
    write_text(markdown(table, solvers, figures, extra, header=header + made), out_md)
    if log is not None:
        print(table[csv_columns(solvers)].to_string(), file=log)
    return table
