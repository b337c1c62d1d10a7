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


def naive_correlation_sum(points, radii, refs, theiler):
    """C(r): pairs (ref i, any j) with |i - j| > theiler and distance <= r, by double loop."""
    n = len(points)
    counts = [0] * len(radii)
    total = 0
    for i in refs:
        for j in range(n):
            if abs(i - j) <= theiler:
                continue
            total += 1
            d = math.sqrt(sum((a - b) ** 2 for a, b in zip(points[i], points[j])))
            for k, r in enumerate(radii):
                if d <= r:
                    counts[k] += 1
    return [c / total for c in counts], counts


def naive_plateau(x, y, ok, tol, min_decades, max_drift):
    """The plateau rule by brute force over windows: (i0, i1, chord slope) or None.

    Coarsest start that has any window; the widest window from it.
    """
    def trend(xs, ss):
        if len(ss) < 3:
            return abs(ss[-1] - ss[0])
        return abs(np.polyfit(xs, ss, 1)[0]) * (xs[-1] - xs[0])

    slopes = [(y[k + 1] - y[k]) / (x[k + 1] - x[k]) for k in range(len(x) - 1)]
    mids = [(x[k + 1] + x[k]) / 2 for k in range(len(x) - 1)]
    for i0 in range(len(x)):
        found = None
        for i1 in range(i0 + 1, len(x)):
            if not all(ok[i0:i1 + 1]):
                break
            if x[i1] - x[i0] < min_decades * math.log(10) - 1e-9:
                continue
            d = (y[i1] - y[i0]) / (x[i1] - x[i0])
            if all(abs(s - d) <= tol for s in slopes[i0:i1]) and trend(mids[i0:i1], slopes[i0:i1]) <= max_drift:
                found = (i0, i1, d)
        if found:
            return found
    return None


def naive_msd(phi, c, n):
    """Gottwald-Melbourne mean square displacement M_c(n) from the definition."""
    p = q = 0.0
    ps, qs = [], []
    for j, v in enumerate(phi, start=1):
        p += v * math.cos(j * c)
        q += v * math.sin(j * c)
        ps.append(p)
        qs.append(q)
    m = len(phi) - n
    return sum((ps[j + n] - ps[j]) ** 2 + (qs[j + n] - qs[j]) ** 2 for j in range(m)) / m


def naive_energy_at(times, energy_before, energy_after, t):
    """Energy at time t: energy_after of the last event at or before t."""
    e = energy_before[0]
    for k, tk in enumerate(times):
        if tk <= t:
            e = energy_after[k]
    return e


def fixed_mass_slopes(points, ks, n_ref=4000):
    """Nearest-neighbour (fixed-mass) information dimension, an estimator independent of box counting.

    For k-th neighbour distances r_k (no self, Euclidean), E ln r_k = (psi(k) - ln N) / D1 + const
    for Poisson-sampled points (Grassberger 1985; Badii & Politi 1985); valid only for points drawn
    independently (a trajectory's lattice-like spacing biases small k).  Returns (r, slope):
    exp(mean ln r_k) per k (units of the points) and the local slopes between neighbouring k,
    with r at their geometric midpoints (decreasing in r).
    """
    from scipy.spatial import cKDTree
    from scipy.special import digamma

    x = np.asarray(points, float)
    ks = np.asarray(sorted(ks), int)
    refs = np.linspace(0, x.shape[0] - 1, n_ref).round().astype(int)
    dist, _ = cKDTree(x).query(x[refs], k=int(ks.max()) + 1)     # column 0 is the point itself
    mean_log_r = np.log(dist[:, ks]).mean(axis=0)
    slope = np.diff(digamma(ks)) / np.diff(mean_log_r)
    mid_r = np.exp(0.5 * (mean_log_r[1:] + mean_log_r[:-1]))
    return mid_r[::-1], slope[::-1]
