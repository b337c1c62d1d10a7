"""Snakemake script of rule report: claims.csv, report.md and the energy plot (cylimpact.report.build)."""
import json
import os
from pathlib import Path

from cylimpact.config import validate_config
from cylimpact.io.provenance import report_header
from cylimpact.report.build import write_report

sm = snakemake  # noqa: F821
cfg = validate_config(dict(sm.params.config))
prov = {**json.loads(os.environ.get("CYLIMPACT_PROVENANCE", "{}")), "config_hash": sm.params.config_hash}
made = (f"Made from the configuration {', '.join(f'`{p}`' for p in prov.get('config_files', [])) or '(unrecorded)'}"
        f"{' with --config overrides' if prov.get('overrides') else ''} (config hash `{prov['config_hash']}`); "
        f"benchmark tables present: {len(sm.input.benchmarks)}.\n\n")
with open(sm.log[0], "w") as log:
    write_report(cfg, list(sm.params.solvers), [Path(p).name for p in sm.input.figures if p.endswith(".png")],
                 dict(sm.params.benchmark_tables), report_header(prov), made,
                 sm.output.md, sm.output.csv, sm.output.energy, log)
