"""Cost of the modal solver (cylimpact.simulate.run).

Writes ``results/benchmarks/solver.csv`` and ``solver.png``.  Main geometry 0.2/0.4/0.6 m,
step load, 50 ms runs, no series recorded, best of ``--repeat`` timings after a warm-up
(numba compilation / cache load excluded).

* ``ns_per_mode_step`` = wall / (steps x oscillators), oscillators = 2N in the separated
  state; meaningful for the no-contact runs (Delta_e = 100) where the stepping kernel
  dominates; for contact runs it also contains the O(N^2) projections and event searches.
* ``wall_s`` per 50 ms run for N in (50, 100, 200, 400), n in (50, 100, 200), both detection
  modes, Delta_e in (0.5, 100), and the event counts.
* ``solver_sweep.csv``: the 50 ms run at N = 200, n = 100 for every clearance Delta_e = 0, 0.1,
  ..., 3 (the range of the paper's sweeps), both modes: how the wall time follows the number of
  events, and for which clearances the 0.1 s target holds.

    /work/venv/bin/python benchmarks/bench_solver.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import platform
from pathlib import Path

import numpy as np
import pandas as pd

from cylimpact.solvers.modal import simulate
from cylimpact.model.eigen_table import build_eigen_set
from cylimpact.model.material import Geometry
from cylimpact.solvers.modal.model import build_model

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--N", type=int, nargs="+", default=[50, 100, 200, 400])
    ap.add_argument("--n", type=int, nargs="+", default=[50, 100, 200])
    ap.add_argument("--delta-e", type=float, nargs="+", default=[0.5, 100.0])
    ap.add_argument("--t-end", type=float, default=0.05)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--sweep", type=float, nargs="+", default=list(np.round(np.arange(0.0, 3.01, 0.1), 10)),
                    help="clearances of the N = 200, n = 100 sweep")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "benchmarks")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    geo = Geometry(0.2, 0.4, 0.6)
    simulate.run(build_model(build_eigen_set(geo, 10), 0.5), 1e-3)   # compile / load cache
    rows = []
    for N in args.N:
        es = build_eigen_set(geo, N)
        for de in args.delta_e:
            model = build_model(es, de)
            for n in args.n:
                for det in ("refined", "paper"):
                    best, res = np.inf, None
                    for _ in range(args.repeat):
                        res = simulate.run(model, args.t_end, n=n, detection=det)
                        best = min(best, res.wall_s)
                    ev = res.events
                    steps = res.n_steps
                    rows.append(dict(
                        N=N, n=n, detection=det, delta_e=de, t_end_s=args.t_end, steps=steps,
                        oscillators=2 * N, wall_s=best,
                        ns_per_mode_step=best / (steps * 2 * N) * 1e9,
                        events=int(ev["time"].size), impacts=int(np.sum(ev["kind"] == 1)),
                        forced=int(np.sum(ev["forced"])), status=res.status,
                        us_per_event=(best / ev["time"].size * 1e6) if ev["time"].size else np.nan))
                    print({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in rows[-1].items()}, flush=True)
    df = pd.DataFrame(rows)
    df["host"] = platform.node()
    df["cpus"] = os.cpu_count()
    df.to_csv(args.out / "solver.csv", index=False)
    sweep = clearance_sweep(geo, args.sweep, args.t_end, args.repeat)
    sweep.to_csv(args.out / "solver_sweep.csv", index=False)
    plot(df, sweep, args.out / "solver.png")


def clearance_sweep(geo, clearances, t_end, repeat, N=200, n=100):
    """Best-of-`repeat` wall time (s) of one run per clearance and detection mode."""
    es = build_eigen_set(geo, N)
    rows = []
    for de in clearances:
        model = build_model(es, de)
        for det in ("refined", "paper"):
            walls = []
            for _ in range(repeat):
                res = simulate.run(model, t_end, n=n, detection=det)
                walls.append(res.wall_s)
            k = int(res.events["time"].size)
            rows.append(dict(delta_e=de, detection=det, N=N, n=n, t_end_s=t_end, wall_s=min(walls),
                             events=k, us_per_event=min(walls) / k * 1e6 if k else np.nan,
                             meets_0_1_s=min(walls) <= 0.1, status=res.status))
            print(rows[-1], flush=True)
    return pd.DataFrame(rows)


def plot(df, sweep, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(16, 4.4))
    for (de, det), g in df[df.n == 100].groupby(["delta_e", "detection"]):
        g = g.sort_values("N")
        ls = "-" if det == "refined" else "--"
        mk = "o" if de > 10 else "s"
        label = f"{det}, " + ("no contact" if de > 10 else f"Δe = {de:g}")
        axs[0].loglog(g.N, g.wall_s, ls, marker=mk, label=label)
        axs[1].semilogx(g.N, g.ns_per_mode_step, ls, marker=mk, label=label)
    axs[0].axhline(0.1, color="grey", lw=0.8, ls=":")
    axs[0].text(50, 0.11, "target 0.1 s (N = 200)", color="grey", fontsize=8)
    axs[1].axhline(2.0, color="grey", lw=0.8, ls=":")
    axs[1].text(50, 2.1, "target 2 ns (N = 200)", color="grey", fontsize=8)
    axs[0].set_xlabel("modes per cylinder N")
    axs[0].set_ylabel("wall time per 50 ms run (s), n = 100")
    axs[1].set_xlabel("modes per cylinder N")
    axs[1].set_ylabel("wall / (steps × 2N oscillators) (ns)")
    for det, g in sweep.groupby("detection"):
        axs[2].plot(g.delta_e, g.wall_s, "-o" if det == "refined" else "--s", ms=3, label=det)
    axs[2].axhline(0.1, color="grey", lw=0.8, ls=":")
    axs[2].set_xlabel("clearance Δe (scaled, Δ·10¹²/p0)")
    axs[2].set_ylabel("wall time per 50 ms run (s), N = 200, n = 100")
    ax2 = axs[2].twinx()
    ref = sweep[sweep.detection == "refined"]
    ax2.plot(ref.delta_e, ref.events, color="grey", lw=0.8)
    ax2.set_ylabel("events in 50 ms, refined (grey line)")
    for ax in axs:
        ax.legend(fontsize=8, loc="upper right")
    fig.suptitle("Modal solver cost, geometry 0.2/0.4/0.6 m, step load (warm numba cache)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
