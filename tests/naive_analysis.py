"""Slow, obviously correct reference implementations for the analysis tests.

Pure Python loops and dicts on purpose: each mirrors a definition, not the
fast implementation.
"""
import math

import numpy as np


def naive_clusters(impact_times, separation_times, gap_s):
    """List of clusters, each a list of contact indices (gap < gap_s joins)."""
    clusters = []
    for k, t in enumerate(impact_times):
        if k > 0 and t - separation_times[k - 1] < gap_s:
            clusters[-1].append(k)
        else:
            clusters.append([k])
    return clusters


def naive_delay_embed(x, lag, dim):
    """Rows (x[i], x[i+lag], ..., x[i+(dim-1)lag]) built with loops."""
    rows = []
    i = 0
    while i + (dim - 1) * lag < len(x):
        rows.append([x[i + j * lag] for j in range(dim)])
        i += 1
    return np.array(rows)


def naive_box_occupancies(u, m, off):
    """Dict count of points per box: cell = floor(u*m + off) per coordinate."""
    counts = {}
    for row in u:
        key = tuple(int(math.floor(v * m + o)) for v, o in zip(row, off))
        counts[key] = counts.get(key, 0) + 1
    return sorted(counts.values())


def _digamma_int(n):
    """psi(n) for a positive integer n: -gamma + sum_{k<n} 1/k."""
    return -0.5772156649015329 + sum(1.0 / k for k in range(1, n))


def naive_information(occupancies, estimator="plugin"):
    """I in nats from occupancies, written from the formulas."""
    n = sum(occupancies)
    if estimator == "plugin":
        return -sum(c / n * math.log(c / n) for c in occupancies)
    return math.log(n) - sum(
        c * (_digamma_int(c) + (-1) ** c / (c * (c + 1))) for c in occupancies) / n


def naive_amplitude_spectrum(x, dt, window):
    """Direct O(N^2) DFT amplitude spectrum of the mean-removed, windowed x."""
    n = len(x)
    x = np.asarray(x, dtype=float) - np.mean(x)
    out = []
    for k in range(n // 2 + 1):
        s = sum(window[j] * x[j] * complex(math.cos(2 * math.pi * k * j / n),
                                           -math.sin(2 * math.pi * k * j / n))
                for j in range(n))
        a = 2 * abs(s) / sum(window)
        if k == 0 or (n % 2 == 0 and k == n // 2):
            a /= 2
        out.append(a)
    return np.arange(n // 2 + 1) / (n * dt), np.array(out)


def naive_ami(x, lag, n_bins):
    """Histogram mutual information (nats) of (x[t], x[t+lag]) with dict counts."""
    lo, hi = min(x), max(x)
    b = [min(int((v - lo) / (hi - lo) * n_bins), n_bins - 1) for v in x]
    pairs = list(zip(b[: len(b) - lag], b[lag:]))
    n = len(pairs)
    pxy, px, py = {}, {}, {}
    for u, v in pairs:
        pxy[(u, v)] = pxy.get((u, v), 0) + 1
        px[u] = px.get(u, 0) + 1
        py[v] = py.get(v, 0) + 1
    return sum(c / n * math.log((c / n) / (px[u] / n * py[v] / n)) for (u, v), c in pxy.items())


def naive_fnn_fraction(x, lag, m, rtol=15.0, atol=2.0):
    """Kennel FNN fraction at dimension m by brute-force nearest neighbours."""
    emb = naive_delay_embed(x, lag, m + 1)
    r_a = np.std(x)
    n_false = n_used = 0
    for i in range(len(emb)):
        best, best_d = None, math.inf
        for j in range(len(emb)):
            if j != i:
                d = math.sqrt(sum((emb[i, c] - emb[j, c]) ** 2 for c in range(m)))
                if d < best_d:
                    best, best_d = j, d
        dz = abs(emb[i, m] - emb[best, m])
        n_used += 1
        if dz > rtol * max(best_d, 1e-10 * r_a) or math.sqrt(best_d ** 2 + dz ** 2) > atol * r_a:
            n_false += 1
    return n_false / n_used


def henon_map(n, a=1.4, b=0.3, skip=1000):
    """(n, 2) Henon orbit x' = 1 - a x^2 + y, y' = b x after ``skip`` iterations."""
    x, y = 0.1, 0.0
    out = np.empty((n, 2))
    for i in range(n + skip):
        x, y = 1.0 - a * x * x + y, b * x
        if i >= skip:
            out[i - skip] = x, y
    return out
