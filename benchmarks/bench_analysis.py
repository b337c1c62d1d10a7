"""Wall-clock benchmark of the analysis stages (not a test).

Times, after one warm-up call (numba compilation), the best of ``REPEATS`` runs (shared
CPUs: the least disturbed run) of: D1 box counting with 8 random grid offsets and D2
(4000 references x all points, Theiler window 1 ms) of 300 000 delay vectors (the
paper's size; the 2-torus signal of analysis.reference_systems), nolds' cross-check
(4000 vectors), the 0-1 test (20 000 points, 100 c), the Benettin driver on the Lorenz
twin (1000 time units, 1000 renormalisations) and the logistic twin (10^5 steps), the
settling criterion on a 2.9 s event table, the delay embedding, the Hann amplitude
spectrum of 2**20 samples and the FNN fraction (m = 1..4) of 20 000 samples.
Writes results/benchmarks/analysis.csv and .png.

Run:  /work/venv/bin/python benchmarks/bench_analysis.py
"""
from __future__ import annotations

import os

import numpy as np
import pandas as pd

from cylimpact.analysis.chaos import largest_lyapunov, zero_one_test
from cylimpact.analysis.dimension import correlation_dimension, information_dimension, nolds_cross_check
from cylimpact.analysis.embedding import delay_embed, false_nearest_fraction
from cylimpact.analysis.reference_systems import LogisticTwin, LorenzTwin, torus_signal
from cylimpact.analysis.spectra import amplitude_spectrum, find_spectral_peaks
from cylimpact.analysis.transient import settling_time
from cylimpact.solvers.base import IMPACT, SEPARATION

from _common import best_wall, finish_figure, write_results

REPEATS = 3
TARGETS = {"D1 box counting, 8 grid offsets": 2.0, "D2 correlation sum, 4000 references": 30.0}


def _events(t_end=2.885, rate=8000.0, seed=0):
    """Impact/separation pairs at a Poisson rate (1/s), energy decaying over the first 0.2 s."""
    rng = np.random.default_rng(seed)
    ti = np.sort(rng.uniform(0, t_end, int(rate * t_end)))
    t = np.sort(np.r_[ti, ti + 5e-6])
    e = -np.minimum(t, 0.2) / 0.2
    return {"time": t, "kind": np.where(np.isin(t, ti), IMPACT, SEPARATION), "energy_before": e, "energy_after": e}


def run():
    """Return the benchmark table (task, n_points, wall_s)."""
    rows = []
    dt = 9.6e-6
    x = torus_signal(300_000 + 2 * 9, dt)
    pts = np.ascontiguousarray(delay_embed(x, 9, 3))
    d2 = correlation_dimension(pts, theiler=104)
    rows.append(("D1 box counting, 8 grid offsets", 300_000, best_wall(lambda: information_dimension(pts), REPEATS)))
    rows.append(("D2 correlation sum, 4000 references", 300_000,
                 best_wall(lambda: correlation_dimension(pts, theiler=104), REPEATS)))
    rows.append(("nolds cross-check, 4000 vectors", 4000, best_wall(lambda: nolds_cross_check(pts, d2, 4000), REPEATS)))
    rows.append(("0-1 test, 100 c", 20_000, best_wall(lambda: zero_one_test(x[::13], max_points=20_000), REPEATS)))
    rows.append(("Benettin, Lorenz twin (1000 t.u.)", 1000,
                 best_wall(lambda: largest_lyapunov(LorenzTwin(), 1000, 1.0), REPEATS)))
    rows.append(("Benettin, logistic twin (1e5 steps)", 100_000,
                 best_wall(lambda: largest_lyapunov(LogisticTwin(4.0), 100_000, 1, d0=1e-10), REPEATS)))
    ev = _events()
    rows.append(("settling criterion, 2.9 s of events", ev["time"].size,
                 best_wall(lambda: settling_time(ev, 2.885), REPEATS)))
    rows.append(("delay_embed + contiguous copy", 300_000,
                 best_wall(lambda: np.ascontiguousarray(delay_embed(x, 9, 3)), REPEATS)))
    big = torus_signal(2 ** 20, 0.8e-6, noise=0.01)
    rows.append(("amplitude spectrum (Hann)", 2 ** 20, best_wall(lambda: amplitude_spectrum(big, 0.8e-6), REPEATS)))
    f, amp = amplitude_spectrum(big, 0.8e-6)
    rows.append(("peak finding + interpolation", 2 ** 19 + 1,
                 best_wall(lambda: find_spectral_peaks(f, amp, rel_height=1e-2), REPEATS)))
    rows.append(("FNN fraction m=1..4", 20_000, best_wall(lambda: false_nearest_fraction(x[:20_000], 9, 4), REPEATS)))
    return pd.DataFrame(rows, columns=["task", "n_points", "wall_s"])


def plot(df, path):
    """Horizontal bar chart of wall times (log scale) with the D1 and D2 targets."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.8))
    labels = [f"{t}\n(N = {n:,})" for t, n in zip(df.task, df.n_points)]
    ax.barh(labels, df.wall_s, color="tab:blue")
    for (task, target), color in zip(TARGETS.items(), ("tab:red", "tab:orange")):
        ax.axvline(target, color=color, ls="--", lw=1, label=f"target {task.split(',')[0]}: {target:g} s")
    ax.set_xscale("log")
    ax.set_xlabel(f"wall time per call [s] (best of {REPEATS}, after compilation)")
    ax.invert_yaxis()
    ax.tick_params(axis="y", labelsize=7)
    ax.set_title(f"cylimpact analysis stages ({os.cpu_count()} CPUs, shared)")
    ax.legend(loc="lower right", fontsize=8)
    finish_figure(fig, path)


def main():
    df = run()
    write_results(df, "analysis", plot)


if __name__ == "__main__":
    main()
