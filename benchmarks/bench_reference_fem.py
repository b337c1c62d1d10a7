"""Wall time of the reference FE solver per 50 ms run vs elements per cylinder.

Writes ``results/benchmarks/reference_fem.csv`` and ``reference_fem.png`` (relative to the
repository root unless ``--out`` is given).  Main geometry 0.2/0.4/0.6 m, Δe = 1.0 (many
impacts), step load, CFL 0.9, samples stored every 1 µs (sample_dt = 1e-6 s).

    /work/venv/bin/python benchmarks/bench_reference_fem.py [--n 50 100 200 400] [--repeat 2]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np
import pandas as pd

from cylimpact.solvers.fem.reference import simulate_fem

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, nargs="+", default=[50, 100, 200, 400])
    ap.add_argument("--t-end", type=float, default=0.05, help="simulated time, s")
    ap.add_argument("--delta-e", type=float, default=1.0)
    ap.add_argument("--sample-dt", type=float, default=1e-6, help="s")
    ap.add_argument("--repeat", type=int, default=2, help="best of N timings")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "benchmarks")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    simulate_fem(0.2, 0.4, 0.6, args.delta_e, 1e-4, 10)  # JIT warm-up / cache load
    rows = []
    for n in args.n:
        best = np.inf
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            r = simulate_fem(0.2, 0.4, 0.6, args.delta_e, args.t_end, n,
                             sample_dt=args.sample_dt)
            best = min(best, time.perf_counter() - t0)
        n_out = r.params["n_elem_outer"]
        rows.append({
            "n_elem_per_cylinder": n,
            "n_elem_outer": n_out,
            "n_nodes_total": n + 1 + n_out + 1,
            "dt_s": r.dt,
            "cfl_effective": r.params["cfl_effective"],
            "n_steps": r.n_steps,
            "t_end_s": args.t_end,
            "wall_time_s": best,
            "ns_per_node_step": best / (r.n_steps * (n + n_out + 2)) * 1e9,
            "n_impacts": int(r.impact_times.size),
            "energy_loss_J_per_m": float(-r.energy_half[-1]),
        })
        print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    csv = args.out / "reference_fem.csv"
    with open(csv, "w") as fh:
        fh.write(f"# reference FE, 0.2/0.4/0.6 m, delta_e={args.delta_e}, cfl=0.9, "
                 f"sample_dt={args.sample_dt} s, best of {args.repeat}; "
                 f"host={platform.node()} cpus={os.cpu_count()}\n")
        df.to_csv(fh, index=False)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.loglog(df.n_elem_per_cylinder, df.wall_time_s, "o-", label="measured")
    n0, t0 = df.n_elem_per_cylinder.iloc[-1], df.wall_time_s.iloc[-1]
    nn = df.n_elem_per_cylinder.to_numpy(dtype=float)
    ax.loglog(nn, t0 * (nn / n0) ** 2, "k--", lw=0.8, label=r"$\propto n^2$ (n nodes × n/h steps)")
    ax.set_xlabel("elements per cylinder")
    ax.set_ylabel(f"wall time per {args.t_end * 1e3:g} ms run (s)")
    ax.set_title(f"reference FE, Δe = {args.delta_e:g}, requested CFL 0.9")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out / "reference_fem.png", dpi=120)
    print(f"wrote {csv} and {args.out / 'reference_fem.png'}")


if __name__ == "__main__":
    main()
