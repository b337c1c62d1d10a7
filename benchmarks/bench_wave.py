"""Cost of the wave solver (cylimpact.solvers.wave).

Writes ``results/benchmarks/wave.csv`` and ``wave.png``.  Main geometry 0.2/0.4/0.6 m, step load,
no series, best of ``--repeat`` timings after a warm-up (numba compilation / cache load excluded).

* kind = 'stepping': no contact (Delta_e = 100), 10 ms, at several h; ``ns_per_cell_step`` =
  wall / (steps x cells): the transport + source kernel with the per-step boundary work.
* kind = 'run50': 50 ms at h = 0.2 mm for Delta_e = 0 (starts welded), 0.5 (chatter) and 3.0 (no
  contact), with the default event cap (400 per ms: the run may stop with status 'chatter') and
  with the cap lifted (the whole 50 ms); events, impacts, status, t_stop_s.

    /work/venv/bin/python benchmarks/bench_wave.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import platform
import warnings

import numpy as np
import pandas as pd

from _common import finish_figure, write_results
from cylimpact.model.case import Case
from cylimpact.model.material import Geometry, Material
from cylimpact.solvers.base import ChatterWarning
from cylimpact.solvers.wave import WaveNumerics, solve

GEO = Geometry(0.2, 0.4, 0.6)
LIFTED = 10**6


def best_run(case, numerics, repeat):
    """The run with the smallest wall time of `repeat` (after one warm-up call)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChatterWarning)
        solve(Case(case.geometry, case.material, case.delta_e, 1e-4), numerics)
        runs = [solve(case, numerics) for _ in range(repeat)]
    return min(runs, key=lambda r: r.wall_s)


def row(kind, run, cap):
    cells = run.params["cells_inner"] + run.params["cells_outer"]
    ev = run.events
    steps = min(run.n_steps, int(round(run.t_stop / run.params["dt_s"])))    # steps actually run
    return dict(kind=kind, h_mm=run.params["h_m"] * 1e3, cells=cells, delta_e=run.params["delta_e"],
                t_end_s=run.params["t_end_s"], cap_per_ms=cap, steps=steps, wall_s=run.wall_s,
                ns_per_cell_step=run.wall_s / (steps * cells) * 1e9, events=int(ev["time"].size),
                impacts=int(np.sum(ev["kind"] == 1)), status=run.status, t_stop_s=run.t_stop)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--h-mm", type=float, nargs="+", default=[0.8, 0.4, 0.2, 0.1, 0.05])
    ap.add_argument("--delta-e", type=float, nargs="+", default=[0.0, 0.5, 3.0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    rows = []
    for h in args.h_mm:
        r = best_run(Case(GEO, Material(), 100.0, 0.01), WaveNumerics(h_mm=h), args.repeat)
        rows.append(row("stepping", r, 400))
        print(rows[-1], flush=True)
    for de in args.delta_e:
        for cap in (400, LIFTED):
            r = best_run(Case(GEO, Material(), de, 0.05), WaveNumerics(max_events_per_ms=cap), args.repeat)
            rows.append(row("run50", r, cap))
            print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    df["host"] = platform.node()
    df["cpus"] = os.cpu_count()
    write_results(df, "wave", plot)


def plot(df, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    st = df[df.kind == "stepping"].sort_values("h_mm")
    axs[0].semilogx(st.cells, st.ns_per_cell_step, "o-")
    axs[0].axhline(1.0, color="grey", lw=0.8, ls=":")
    axs[0].text(st.cells.min(), 1.03, "target 1 ns", color="grey", fontsize=8)
    axs[0].set_xticks(st.cells, [str(c) for c in st.cells])
    axs[0].minorticks_off()
    axs[0].set_xlabel("cells (inner + outer)")
    axs[0].set_ylabel("wall / (steps × cells) (ns), no contact")
    axs[0].set_ylim(0, max(1.3, 1.1 * st.ns_per_cell_step.max()))
    for h, c, v in zip(st.h_mm, st.cells, st.ns_per_cell_step):
        axs[0].annotate(f"h={h:g} mm", (c, v), fontsize=7)
    r50 = df[df.kind == "run50"]
    x = np.arange(r50.delta_e.nunique())
    for k, (cap, g) in enumerate(r50.groupby("cap_per_ms")):
        g = g.sort_values("delta_e")
        lab = "cap 400 events/ms" if cap == 400 else "cap lifted"
        bars = axs[1].bar(x + 0.38 * k, g.wall_s, 0.36, label=lab)
        for b, (ev, st_, ts) in zip(bars, zip(g.events, g.status, g.t_stop_s)):
            axs[1].annotate(f"{ev} ev\n{st_}\n{ts * 1e3:.1f} ms", (b.get_x() + b.get_width() / 2, b.get_height()),
                            ha="center", va="bottom", fontsize=7)
    axs[1].axhline(2.0, color="grey", lw=0.8, ls=":")
    axs[1].set_xticks(x + 0.19, [f"Δe = {d:g}" for d in sorted(r50.delta_e.unique())])
    axs[1].set_ylabel("wall time of a 50 ms run at h = 0.2 mm (s)")
    axs[1].legend(fontsize=8, loc="upper right")
    axs[1].set_ylim(0, 1.35 * max(2.0, r50.wall_s.max()))
    fig.suptitle("Wave solver cost, geometry 0.2/0.4/0.6 m, step load (best of repeats, warm numba cache)")
    finish_figure(fig, path)


if __name__ == "__main__":
    main()
