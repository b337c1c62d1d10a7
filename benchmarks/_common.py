"""Shared tail of the benchmark scripts: where results go and how a table and its plot are written."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "benchmarks"


def median_wall(fn, repeats=3):
    """Median wall time (s) of `repeats` calls after one warm-up call (compilation excluded)."""
    fn()
    walls = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t)
    return statistics.median(walls)


def best_wall(fn, repeats=3):
    """Best wall time (s) of `repeats` calls after one warm-up call (shared CPUs: the least disturbed)."""
    fn()
    walls = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t)
    return min(walls)


def finish_figure(fig, path):
    """Lay out, save (130 dpi) and close a matplotlib figure."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def write_results(df, stem, plot):
    """results/benchmarks/<stem>.csv and <stem>.png (via plot(df, path)); echo the table."""
    OUT.mkdir(parents=True, exist_ok=True)
    df.to_csv(OUT / f"{stem}.csv", index=False, float_format="%.6g")
    plot(df, OUT / f"{stem}.png")
    print(df.to_string(index=False))
