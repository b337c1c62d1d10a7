"""Snakemake script of rule report: claims.csv and report.md from the figures' stage outputs."""
import json
import os
from pathlib import Path

import pandas as pd

from cylimpact.report import claims as report
from cylimpact.io.atomic import write_csv, write_text
from cylimpact.io.provenance import report_header
from cylimpact.config import validate_config
from cylimpact.figures.preview import context

sm = snakemake  # noqa: F821
cfg = validate_config(dict(sm.params.config))


def tables(fig, name):
    if fig not in cfg["figures"]:
        return []
    ctx = context(cfg, fig)
    out = []
    for sid in ctx.order:
        p = Path(f"results/analysis/{sid}/{name}.csv")
        if p.exists():
            out.append((ctx.label(sid) or sid, pd.read_csv(p), ctx, sid))
    return out


def first(fig, name, label=None):
    for lab, df, _, _ in tables(fig, name):
        if label is None or lab == label:
            return df
    return None


with open(sm.log[0], "w") as log:
    main = cfg["geometries"]["main"]
    rows = report.frequency_claims(main, cfg["material"]) + [report.peak_ratio_claim(main, cfg["material"])]
    f10 = tables("fig10", "peaks")
    spectra = f10[0][2].spectra(f10[0][3]) if f10 else None
    rows += report.spectral_claims(f10[0][1] if f10 else None, spectra)
    rows += report.cluster_claims(first("fig02", "counts", "c"), first("fig02", "clusters", "c"),
                                  [(lab, df) for lab, df, _, _ in tables("fig04", "counts")])
    rows += report.sweep_claims(first("fig05", "counts", "coarse"), first("fig07", "peaks"),
                                [df for _, df, _, _ in tables("fig02", "counts")])
    rows += report.dimension_claims(first("fig14", "dimension"))
    rows.append(report.intermittency_claim(first("fig11", "counts")))
    rob = Path("results/benchmarks/spectral_robustness.csv")
    table = report.add_reasons(report.robustness(pd.DataFrame(rows), pd.read_csv(rob) if rob.exists() else None))
    write_csv(table[["id", "claim", "paper_value", "our_value", "unit", "tolerance", "verdict"]], sm.output.csv)
    extra = []
    for title, path in dict(sm.params.benchmark_tables).items():
        if Path(path).exists():
            png = Path(path).with_suffix(".png")
            img = f"\n\n![{png.name}](../benchmarks/{png.name})" if png.exists() else ""
            extra.append((title, report.md_table(pd.read_csv(path)) + img))
        else:
            extra.append((title, f"`{path}` not generated in this run (`snakemake benchmarks`)."))
    audit = []
    for fig in sorted(cfg["figures"]):
        for name in ("counts", "peaks", "dimension"):
            audit += [(fig, lab, df) for lab, df, _, _ in tables(fig, name)]
    etab = report.energy_table(audit)
    extra.insert(0, ("Energy audit of every run behind a figure",
                     "E = kinetic + strain − work of p1 (J/m at p0 = 1 MPa) before the first and after the last "
                     "event. The continuum conserves E; `refined` runs lose energy at every impact (truncation of "
                     "the velocity jump to N modes, ∝ 1/N per impact, see docs/methods/solver-energy.md), `paper` "
                     "runs gain it (overlap projected into the welded basis). A drift comparable to the ~1.1 J/m of "
                     "oscillation energy means the late part of a long run is numerically damped (refined) or "
                     "pumped (paper). `runaway` flags a gain above 1 J/m.\n\n" + report.md_table(etab)
                     if len(etab) else "no energy data"))
    from cylimpact.analysis.sweep import reference_period

    sens = None
    for fig in ("fig02", "fig08"):
        for lab, _, ctx, sid in tables(fig, "counts"):
            spec = ctx.sweeps[sid]
            t_ref = reference_period(spec["radii"], cfg["material"])  # each geometry its own 1/f_T
            part = report.cluster_rule_sensitivity(ctx.runs(sid, series=False), t_ref)
            part.columns = ["gap_fraction"] + [f"{spec['geometry']}, {c}" for c in part.columns[1:]]
            sens = part if sens is None else sens.merge(part, on="gap_fraction")
    if sens is not None:
        extra.insert(1, ("How N_c depends on the cluster rule",
                         "N_c against `analysis.cluster_gap_fraction` (threshold on the free flight between "
                         "contacts, in units of each geometry's 1/f_T; the config uses "
                         f"{cfg['analysis']['cluster_gap_fraction']}) for the runs of Figs 2 and 8 "
                         "([reproduction notes A13](../../docs/reproduction-notes.md)).\n\n"
                         + report.md_table(sens, floatfmt="{:g}")))
    figs = [Path(p).name for p in sm.input.figures if p.endswith(".png")]
    prov = {**json.loads(os.environ.get("CYLIMPACT_PROVENANCE", "{}")), "config_hash": sm.params.config_hash}
    made = (f"Made from the configuration {', '.join(f'`{p}`' for p in prov.get('config_files', [])) or '(unrecorded)'}"
            f"{' with --config overrides' if prov.get('overrides') else ''} (config hash `{prov['config_hash']}`); "
            f"benchmark tables present: {len(sm.input.benchmarks)}.\n\n")
    write_text(report_header(prov) + made + report.markdown(table, figs, extra), sm.output.md)
    print(table.to_string(), file=log)
