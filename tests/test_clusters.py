"""Clusters from synthetic event trains with a known structure."""
import numpy as np
import pytest

from cylimpact.analysis.clusters import (DEFAULT_GAP_FRACTION, cluster_count_vs_parameter,
                                cluster_labels, find_clusters)
from naive_analysis import naive_clusters

T_REF = 1.0 / 2052.6            # s, period of the welded total cylinder
DUR = 0.01 * T_REF              # contact duration
GAP_IN = 0.03 * T_REF           # free flight inside a cluster
GAP_OUT = 0.7 * T_REF           # free flight between clusters


def train(sizes, t_first=1e-3):
    """Contacts of clusters with the given sizes; peaks encode (cluster, sub-impact)."""
    ti, ts, pk = [], [], []
    t = t_first
    for c, n in enumerate(sizes):
        for k in range(n):
            ti.append(t)
            ts.append(t + DUR)
            pk.append(100 * (c + 1) + k)          # max of cluster c is 100(c+1) + n - 1
            t += DUR + GAP_IN
        t += GAP_OUT - GAP_IN
    return np.array(ti), np.array(ts), np.array(pk, dtype=float)


SIZES = [3, 1, 15, 2, 4]


def test_known_structure_inside_window():
    ti, ts, pk = train(SIZES)
    r = find_clusters(ti, ts, pk, (0.0, ts[-1] + 2 * T_REF), T_REF)
    assert r.n_impacts == 25 and r.n_clusters == 5
    tab = r.table
    assert list(tab.cluster) == [1, 2, 3, 4, 5]
    assert list(tab.n_subimpacts) == SIZES
    assert list(tab.peak_P2e) == [100 * (c + 1) + n - 1 for c, n in enumerate(SIZES)]
    starts = np.cumsum([0] + SIZES[:-1])
    ends = np.cumsum(SIZES) - 1
    np.testing.assert_allclose(tab.t_start_s, ti[starts])
    np.testing.assert_allclose(tab.t_end_s, ts[ends])
    assert not tab.touches_window_edge.any()


def test_window_starting_inside_a_cluster():
    ti, ts, pk = train(SIZES)
    t0 = 0.5 * (ti[1] + ti[2])                   # cuts cluster 1 after two sub-impacts
    r = find_clusters(ti, ts, pk, (t0, ts[-1] + 2 * T_REF), T_REF)
    assert r.n_impacts == 23 and r.n_clusters == 5
    assert list(r.table.n_subimpacts) == [1, 1, 15, 2, 4]
    assert list(r.table.touches_window_edge) == [True, False, False, False, False]
    r2 = find_clusters(ti, ts, pk, (t0, ts[-1] + 2 * T_REF), T_REF, count_edge_clusters=False)
    assert r2.n_clusters == 4 and len(r2.table) == 5


def test_contact_in_progress_at_window_start():
    ti, ts, pk = train(SIZES)
    t0 = ti[3] + 0.5 * DUR                       # inside the single contact of cluster 2
    r = find_clusters(ti, ts, pk, (t0, ts[-1] + 2 * T_REF), T_REF)
    assert r.n_impacts == 21 and r.n_clusters == 3   # cluster 2 has no in-window impact
    assert list(r.table.n_subimpacts) == [15, 2, 4]
    assert not r.table.touches_window_edge.any()


def test_window_ending_inside_a_cluster():
    ti, ts, pk = train(SIZES)
    t1 = 0.5 * (ti[5] + ti[6])                   # cluster 3 cut after two sub-impacts
    r = find_clusters(ti, ts, pk, (0.0, t1), T_REF)
    assert r.n_impacts == 6 and r.n_clusters == 3
    assert list(r.table.n_subimpacts) == [3, 1, 2]
    assert list(r.table.touches_window_edge) == [False, False, True]


def test_unfinished_last_contact():
    ti, ts, pk = train([2, 3])
    ts[-1] = np.nan
    t1 = ti[-1] + 0.5 * DUR
    r = find_clusters(ti, ts, pk, (0.0, t1), T_REF)
    assert r.n_impacts == 5 and r.n_clusters == 2
    assert list(r.table.touches_window_edge) == [False, True]
    assert r.table.t_end_s.iloc[-1] == t1


def test_record_ending_shortly_after_last_separation_is_flagged():
    ti, ts, pk = train([2, 3])
    near = find_clusters(ti, ts, pk, (0.0, ts[-1] + 0.1 * T_REF), T_REF)
    far = find_clusters(ti, ts, pk, (0.0, ts[-1] + 0.4 * T_REF), T_REF)
    assert list(near.table.touches_window_edge) == [False, True]
    assert list(far.table.touches_window_edge) == [False, False]


def test_threshold_is_strict():
    ti = np.array([0.0, 2.0, 3.0])
    ts = np.array([1.0, 2.5, 3.5])               # gaps 1.0 and 0.5
    assert list(cluster_labels(ti, ts, 1.0)) == [0, 1, 1]
    assert list(cluster_labels(ti, ts, 1.0 + 1e-12)) == [0, 0, 0]
    assert list(cluster_labels(ti, ts, 0.5)) == [0, 1, 2]


def test_count_vs_parameter_plateau():
    ti, ts, pk = train(SIZES)
    fr = [0.01, 0.02, 0.05, DEFAULT_GAP_FRACTION, 0.5, 0.69, 0.71, 2.0]
    tab = cluster_count_vs_parameter(ti, ts, pk, (0.0, 1.0), T_REF, fr)
    # below the intra-cluster gap: every contact its own cluster; above the
    # inter-cluster gap: one cluster; in between: the 5 true clusters
    assert list(tab.n_clusters) == [25, 25, 5, 5, 5, 5, 1, 1]
    assert (tab.n_impacts == 25).all()


def test_matches_naive_on_random_trains():
    rng = np.random.default_rng(11)
    for _ in range(20):
        n = rng.integers(1, 60)
        gaps = rng.exponential(0.3 * T_REF, n)
        durs = rng.exponential(0.02 * T_REF, n)
        ti = np.cumsum(gaps + np.concatenate(([0.0], durs[:-1])))
        ts = ti + durs
        gap = rng.uniform(0.05, 0.5) * T_REF
        ref = naive_clusters(ti, ts, gap)
        lab = cluster_labels(ti, ts, gap)
        assert [list(np.flatnonzero(lab == k)) for k in range(lab.max() + 1)] == ref
        r = find_clusters(ti, ts, rng.uniform(0, 1, n), (ti[0] - 1.0, ts[-1] + 1.0),
                          T_REF, gap / T_REF)
        assert r.n_clusters == len(ref)
        assert list(r.table.n_subimpacts) == [len(c) for c in ref]


def test_empty_window_and_validation():
    ti, ts, pk = train([2])
    r = find_clusters(ti, ts, pk, (1.0, 2.0), T_REF)
    assert (r.n_impacts, r.n_clusters, len(r.table)) == (0, 0, 0)
    with pytest.raises(ValueError):
        find_clusters(ti[::-1], ts[::-1], pk, (0, 1), T_REF)
    bad = ts.copy()
    bad[0] = np.nan
    with pytest.raises(ValueError):
        find_clusters(ti, bad, pk, (0, 1), T_REF)
    with pytest.raises(ValueError):
        find_clusters(ti, ts + 1.0, pk, (0, 1), T_REF)   # overlapping contacts
