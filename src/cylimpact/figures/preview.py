"""Render one figure outside Snakemake from existing stage outputs (for editing a figure).

    python -m cylimpact.figures.preview fig04 --config config/ci.yaml --out /tmp/fig04.png

The stage outputs must exist (e.g. `snakemake --configfile config/ci.yaml figure_data`).
"""

from __future__ import annotations

import argparse
import glob
from pathlib import Path

from cylimpact.config import load_config, resolved_sweep, sweep_id
from cylimpact.figures.style import FigureContext, render


def context(cfg: dict, fig: str) -> FigureContext:
    if fig not in cfg["figures"]:
        raise SystemExit(f"figure {fig!r} is not defined in the config; defined: {sorted(cfg['figures'])}")
    entry = cfg["figures"][fig]
    sweeps = {}
    for sw in entry["sweeps"]:
        res = resolved_sweep(cfg, sw)
        sweeps.setdefault(sweep_id(res), res)
    order = [sweep_id(resolved_sweep(cfg, sw)) for sw in entry["sweeps"]]
    files = sorted(f for sid in sweeps for f in glob.glob(f"results/sim/{sid}/*.h5"))
    return FigureContext(fig, entry, sweeps, order, files, cfg["analysis"])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("fig", help="figure name, e.g. fig04")
    p.add_argument("--config", default="config/config.yaml", help="config file (default %(default)s)")
    p.add_argument("--out", type=Path, default=None, help="PNG path (a PDF is written beside it)")
    a = p.parse_args(argv)
    out = a.out or Path(f"/tmp/{a.fig}.png")
    render(context(load_config(a.config), a.fig), out, out.with_suffix(".pdf"))
    print(f"wrote {out} and {out.with_suffix('.pdf')}")


if __name__ == "__main__":
    main()
