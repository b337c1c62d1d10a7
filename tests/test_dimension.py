"""Information dimension on sets of known dimension; nolds D2 cross-check.

Point counts are the smallest that reach the stated tolerance with the
default settings (min 1 decade, mean occupancy >= 3, Grassberger estimator).
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cylimpact.analysis.dimension import (_box_occupancies, box_information_curve, check_d1_ge_d2,
                                 correlation_dimension_nolds, information_dimension,
                                 information_from_occupancies, to_unit_cube)
from naive_analysis import henon_map, naive_box_occupancies, naive_information


def torus(n, seed=0, big_r=1.0, small_r=0.6):
    """Torus surface in 3-D, angles uniform (density non-uniform, D1 = 2)."""
    a, b = np.random.default_rng(seed).uniform(0, 2 * np.pi, (2, n))
    ring = big_r + small_r * np.cos(b)
    return np.column_stack((ring * np.cos(a), ring * np.sin(a), small_r * np.sin(b)))


def limit_cycle(n, seed=0):
    """Closed curve in 3-D (D1 = 1)."""
    a = np.random.default_rng(seed).uniform(0, 2 * np.pi, n)
    return np.column_stack((np.cos(a), 0.7 * np.sin(a), 0.3 * np.sin(2 * a)))


def _lorenz_rhs(t, u):
    x, y, z = u.reshape(3, -1)
    return np.concatenate((10.0 * (y - x), x * (28.0 - z) - y, x * y - 8.0 / 3.0 * z))


def lorenz(n_traj=40, n_per=5000, dt=0.05, t_transient=30.0, seed=0):
    """Lorenz (10, 28, 8/3) samples from ``n_traj`` trajectories integrated together.

    One stacked solve_ivp call (DOP853, rtol = atol = 1e-10) keeps the
    per-step Python overhead shared; the first ``t_transient`` time units of
    each trajectory are discarded.  Returns (n_traj * n_per, 3).
    """
    rng = np.random.default_rng(seed)
    u0 = np.concatenate((rng.uniform(-15, 15, n_traj), rng.uniform(-20, 20, n_traj),
                         rng.uniform(5, 40, n_traj)))
    te = t_transient + np.arange(n_per) * dt
    s = solve_ivp(_lorenz_rhs, (0.0, te[-1]), u0, t_eval=te, method="DOP853",
                  rtol=1e-10, atol=1e-10)
    assert s.success
    return s.y.reshape(3, -1).T


def test_occupancies_match_naive_dict_count():
    rng = np.random.default_rng(4)
    u, _ = to_unit_cube(rng.normal(size=(3000, 3)))
    for m in (2, 7, 50):
        for off in (np.zeros(3), rng.uniform(size=3)):
            fast = np.sort(_box_occupancies(u, m, off))
            assert list(fast) == naive_box_occupancies(u, m, off)


def test_information_estimators_match_formulas():
    occ = [1, 1, 2, 5, 9, 1, 30]
    for est in ("plugin", "grassberger"):
        assert information_from_occupancies(occ, est) == pytest.approx(
            naive_information(occ, est), rel=1e-12)
    # many samples per box: the correction vanishes
    big = [10 ** 6] * 8
    assert information_from_occupancies(big) == pytest.approx(np.log(8), abs=1e-6)


def test_curve_shape_and_region():
    r = information_dimension(limit_cycle(20000))
    i0, i1 = r.region
    assert r.eps.size == r.info.size == r.n_boxes.size == r.local_slope.size + 1
    assert np.all(np.diff(r.eps) < 0)
    assert r.log_inv_eps[i1] - r.log_inv_eps[i0] >= np.log(10.0) - 1e-9
    assert np.all(r.n_points / r.n_boxes[i0:i1 + 1] >= 3.0)
    assert r.n_boxes[-1] > 0.5 * r.n_points          # curve runs to saturation
    assert r.d1_err == max(r.slope_std, r.region_sensitivity)


def test_too_few_points_raises():
    with pytest.raises(ValueError):
        information_dimension(np.random.default_rng(0).uniform(size=(300, 3)))


def test_torus_d1_is_two():
    r = information_dimension(torus(200_000))
    assert r.d1 == pytest.approx(2.0, abs=0.05)


def test_limit_cycle_d1_is_one():
    r = information_dimension(limit_cycle(50_000))
    assert r.d1 == pytest.approx(1.0, abs=0.05)
    assert r.d1_err < 0.05


def test_henon_d1():
    pts = henon_map(200_000)
    r = information_dimension(pts)
    assert r.d1 == pytest.approx(1.26, abs=0.04)
    assert r.d1_err < 0.06
    # the region rule must not hinge on the grid placement
    assert information_dimension(pts, n_offsets=2).d1 == pytest.approx(1.26, abs=0.04)


def test_lorenz_d1():
    r = information_dimension(lorenz())
    assert r.d1 == pytest.approx(2.06, abs=0.1)
    assert r.d1_err < 0.1


def test_unit_cube_d1_and_grid_bias():
    pts = np.random.default_rng(9).uniform(size=(200_000, 3))
    aligned = information_dimension(pts, min_decades=0.5)
    assert aligned.d1 == pytest.approx(3.0, abs=0.02)
    # shifted grids cut boxes at the faces: biased low, by a few per cent
    shifted = information_dimension(pts, min_decades=0.5, n_offsets=3)
    assert 2.85 < shifted.d1 < 2.99


def test_plugin_estimator_biased_low_on_sparse_boxes():
    pts = henon_map(50_000)
    eps, info_g, nb, _ = box_information_curve(pts)
    _, info_p, _, _ = box_information_curve(pts, estimator="plugin")
    sparse = pts.shape[0] / nb < 3
    assert np.all(info_p[sparse] < info_g[sparse])
    assert np.all(info_p <= info_g + 1e-9)


def test_nolds_d2_henon_and_d1_ge_d2():
    x = henon_map(20_000)[:, 0]
    d2, (log_r, log_c, poly) = correlation_dimension_nolds(x, emb_dim=2, lag=1,
                                                           max_points=3000)
    assert d2 == pytest.approx(1.22, abs=0.08)          # Grassberger-Procaccia: 1.21-1.22
    assert np.all(np.diff(log_c) >= 0)
    r = information_dimension(henon_map(200_000))
    rep = check_d1_ge_d2(r.d1, d2, r.d1_err)
    assert rep["consistent"] and rep["difference"] > 0


def test_check_d1_ge_d2_logic():
    assert check_d1_ge_d2(2.0, 1.9)["consistent"]
    assert not check_d1_ge_d2(1.8, 2.0, 0.05, 0.05)["consistent"]
    assert check_d1_ge_d2(1.95, 2.0, 0.05, 0.05)["consistent"]
