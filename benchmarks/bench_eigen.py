"""Wall-clock benchmark of stage 1: the three eigen-tables of one geometry (not a test).

For N = 200, 500, 1000, 2000 modes per cylinder, times ``build_eigen_set`` (roots, modes,
projections and the two N x N cross-projection matrices) for the main geometry
(a1, b1, b2) = (0.2, 0.4, 0.6) m; median of ``REPEATS`` runs after one warm-up call.
Targets: N = 200 <= 1 s, N = 2000 <= 30 s.
Writes results/benchmarks/eigen.csv (N, wall_s) and results/benchmarks/eigen.png.

Run:  /work/venv/bin/python benchmarks/bench_eigen.py
"""
from __future__ import annotations

import os

import pandas as pd

from cylimpact.model.eigen_table import build_eigen_set
from cylimpact.model.material import Geometry, Material

from _common import finish_figure, median_wall, write_results

NS = (200, 500, 1000, 2000)
REPEATS = 3
TARGETS_S = {200: 1.0, 2000: 30.0}
GEO = Geometry(0.2, 0.4, 0.6)


def run():
    mat = Material()
    rows = [(N, median_wall(lambda: build_eigen_set(GEO, N, mat), REPEATS)) for N in NS]
    return pd.DataFrame(rows, columns=["N", "wall_s"])


def plot(df, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.loglog(df.N, df.wall_s, "o-", label="build_eigen_set (3 tables + cross projections)")
    for N, t in TARGETS_S.items():
        ax.plot([N], [t], "rv", ms=8, label=f"target N = {N}: {t:g} s")
    ax.set_xticks(list(NS), labels=[str(n) for n in NS])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("modes per cylinder N")
    ax.set_ylabel("wall time [s] (median of repeats)")
    ax.set_title(f"Eigen-tables, geometry 0.2/0.4/0.6 m ({os.cpu_count()} CPUs)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    finish_figure(fig, path)


def main():
    df = run()
    write_results(df, "eigen", plot)
    for N, t in TARGETS_S.items():
        got = float(df.loc[df.N == N, "wall_s"].iloc[0])
        print(f"N = {N}: {got:.3f} s (target <= {t:g} s): {'ok' if got <= t else 'MISSED'}")


if __name__ == "__main__":
    main()
