"""Wall-clock benchmark of the analysis stages (not a test).

Times, after one warm-up call (numba compilation), the median of ``REPEATS``
runs of: D1 box counting of 300 000 points in 3-D (the paper's size), the
delay embedding (view creation and a copy to a contiguous array), the Hann
amplitude spectrum of a 2**20-sample record, and the FNN fraction (m = 1..4)
of 20 000 samples.  Writes results/benchmarks/analysis.csv and .png.

Run:  /work/venv/bin/python benchmarks/bench_analysis.py
"""
from __future__ import annotations

import os

import numpy as np
import pandas as pd

from cylimpact.analysis.dimension import information_dimension
from cylimpact.analysis.embedding import delay_embed, false_nearest_fraction
from cylimpact.analysis.spectra import amplitude_spectrum, find_spectral_peaks

from _common import finish_figure, median_wall, write_results

REPEATS = 5


def _signal(n, dt=0.8e-6, seed=0):
    """Two incommensurate tones plus noise, sampled at the paper's step (s)."""
    t = np.arange(n) * dt
    rng = np.random.default_rng(seed)
    return (np.sin(2 * np.pi * 1981.0 * t) + 0.5 * np.sin(2 * np.pi * 3869.0 * t)
            + 0.05 * np.sin(2 * np.pi * 12745.0 * t) + 0.01 * rng.normal(size=n))


def run():
    """Return the benchmark table (task, n_points, wall_s)."""
    rows = []
    dt = 0.8e-6
    x = _signal(300_000 + 2 * 108, dt)
    pts = np.ascontiguousarray(delay_embed(x, 108, 3))          # paper: tau = 0.0864 ms
    rng = np.random.default_rng(1)
    a, b = rng.uniform(0, 2 * np.pi, (2, 300_000))
    torus = np.column_stack(((1 + 0.6 * np.cos(b)) * np.cos(a),
                             (1 + 0.6 * np.cos(b)) * np.sin(a), 0.6 * np.sin(b)))
    rows.append(("D1 box counting, 3-D embedded signal", 300_000,
                 median_wall(lambda: information_dimension(pts), REPEATS)))
    rows.append(("D1 box counting, 3-D torus", 300_000,
                 median_wall(lambda: information_dimension(torus), REPEATS)))
    rows.append(("D1 box counting, torus, 2 grid offsets", 300_000,
                 median_wall(lambda: information_dimension(torus, n_offsets=2), REPEATS)))
    rows.append(("delay_embed view (lag 108, m 3)", 300_000,
                 median_wall(lambda: delay_embed(x, 108, 3), REPEATS)))
    rows.append(("delay_embed + contiguous copy", 300_000,
                 median_wall(lambda: np.ascontiguousarray(delay_embed(x, 108, 3)), REPEATS)))
    big = _signal(2 ** 20, dt)
    rows.append(("amplitude spectrum (Hann)", 2 ** 20,
                 median_wall(lambda: amplitude_spectrum(big, dt), REPEATS)))
    f, amp = amplitude_spectrum(big, dt)
    rows.append(("peak finding + interpolation", 2 ** 19 + 1,
                 median_wall(lambda: find_spectral_peaks(f, amp, rel_height=1e-2), REPEATS)))
    rows.append(("FNN fraction m=1..4", 20_000,
                 median_wall(lambda: false_nearest_fraction(x[::10][:20_000], 11, 4), 3)))
    return pd.DataFrame(rows, columns=["task", "n_points", "wall_s"])


def plot(df, path):
    """Horizontal bar chart of wall times (log scale)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.2))
    labels = [f"{t}\n(N = {n:,})" for t, n in zip(df.task, df.n_points)]
    ax.barh(labels, df.wall_s, color="tab:blue")
    ax.axvline(2.0, color="tab:red", ls="--", lw=1, label="D1 target: 2 s")
    ax.set_xscale("log")
    ax.set_xlabel("wall time per call [s] (median of repeats, after compilation)")
    ax.invert_yaxis()
    ax.tick_params(axis="y", labelsize=7)
    ax.set_title(f"cylimpact analysis stages ({os.cpu_count()} CPUs)")
    ax.legend(loc="lower right", fontsize=8)
    finish_figure(fig, path)


def main():
    df = run()
    write_results(df, "analysis", plot)


if __name__ == "__main__":
    main()
