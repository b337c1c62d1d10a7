"""The event kernel (cylimpact.kernel) against obviously correct numpy recomputations.

* the branch-free cos/sin used by the exact rotations, against numpy's complex exponential, for
  arguments up to the cut-over to libm and beyond it;
* the certified first-root search of one grid step, against dense sampling plus brentq
  (tests/naive.py) on random trigonometric sums shifted so that their minimum dips just below
  zero (a short excursion inside the step, invisible at the grid points) or stays just above it
  (a near miss that must not be reported).
"""

from __future__ import annotations

import numpy as np
import pytest

from cylimpact.solvers.modal import kernel

from naive import first_root_dense


def _modes(M, rng, top=7.8e6):
    omega = np.sort(rng.uniform(1e4, top, M))
    w = (rng.standard_normal(M) + 1j * rng.standard_normal(M)) / np.arange(1, M + 1) ** 2
    a = rng.standard_normal(M)
    return omega, w, a


def test_cis_matches_libm_up_to_its_cut_over():
    """cos/sin by Cody-Waite reduction + Taylor: within 2 ulp of numpy for |x| <= CIS_MAX_ARG.

    Compared with mpmath's 30-digit values where numpy itself might be off (it is not: both
    errors are measured)."""
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 30
    rng = np.random.default_rng(0)
    xs = np.concatenate([rng.uniform(-4, 4, 300), rng.uniform(-kernel.CIS_MAX_ARG, kernel.CIS_MAX_ARG, 300),
                         np.pi / 2 * np.arange(-8, 9), [kernel.CIS_MAX_ARG, -kernel.CIS_MAX_ARG]])
    for x in xs:
        c, s = kernel.cis(x)
        assert abs(c - float(mpmath.cos(x))) <= 2.3e-16
        assert abs(s - float(mpmath.sin(x))) <= 2.3e-16


@pytest.mark.parametrize("s_max", [1e-7, 1e-5, 1e-3, 1.0])
def test_rotations_match_complex_exponential(s_max):
    """|omega s| up to 7.8e6 rad: cis below CIS_MAX_ARG, libm above; error <= 4 ulp of |w|."""
    rng = np.random.default_rng(1)
    omega, w, _ = _modes(300, rng)
    for s in rng.uniform(-s_max, s_max, 20):
        ref = w * np.exp(1j * omega * s)
        wr, wi = np.empty(300), np.empty(300)
        kernel.set_from_reference(wr, wi, w.real.copy(), w.imag.copy(), omega, s)
        assert np.abs(wr + 1j * wi - ref).max() <= 4 * np.finfo(float).eps * np.abs(w).max()
        xr, xi = w.real.copy(), w.imag.copy()
        kernel.rotate_in_place(xr, xi, omega, s)
        assert np.abs(xr + 1j * xi - ref).max() <= 4 * np.finfo(float).eps * np.abs(w).max()


def _search(omega, w, a, f0, dt, tol=5e-13, keep=None):
    """Call first_root_dyadic on [0, dt] as kernel.advance does; returns (root or -1, f).  The
    workspace is appended to the list `keep` if given (its tally counts the search's work)."""
    M = omega.size
    b = -a * omega
    levels = int(np.ceil(np.log2(dt / tol)))
    ang = omega[None, :] * dt / 2.0 ** np.arange(1, levels + 1)[:, None]
    work = kernel.make_workspace(levels, M)
    work[0][0, :M], work[1][0, :M] = w.real, w.imag  # rows are padded to whole cache lines
    if keep is not None:
        keep.append(work)
    k2 = np.sum(np.abs(a) * omega**2 * np.abs(w))
    kn = min(levels, max(0, int(np.ceil(np.log2(dt * omega.max() / 0.01)))))

    def f(t):
        return f0 + np.real(np.exp(1j * np.outer(np.atleast_1d(t), omega)) @ (a * w))

    def fd(t):
        return np.real(np.exp(1j * np.outer(np.atleast_1d(t), omega)) @ (1j * omega * a * w))

    fl, dl, fr, dr = f(0.0)[0], fd(0.0)[0], f(dt)[0], fd(dt)[0]
    root = kernel.first_root_dyadic(work, M, np.cos(ang), np.sin(ang), a, b, f0, 0.0, 0.0, 1.0, k2,
                                    0.0, dt, 0.0, fl, dl, fr, dr, omega, kn, tol)
    return root, (lambda t: f(t) if np.ndim(t) else f(t)[0])


def _centred_minimum(omega, w, a, dt, frac):
    """w shifted in time so that the lowest value of g(t) = Re sum a w e^{i omega t} over
    [0, 10 dt] falls at frac * dt; returns (shifted w, that minimum), or None when the lowest
    point is not in [dt, 9 dt] (then the shifted step would leave the window that was searched)."""
    g = lambda t, w: np.real(np.exp(1j * np.outer(t, omega)) @ (a * w))  # noqa: E731
    t = np.linspace(0.0, 10 * dt, 20_001)                  # 0.4 ns apart
    t_min = t[np.argmin(g(t, w))]
    if not dt <= t_min <= 9 * dt:
        return None
    fine = np.linspace(t_min - 1e-9, t_min + 1e-9, 20_001)     # 0.1 ps apart
    vf = g(fine, w)
    t_min = fine[np.argmin(vf)]
    return w * np.exp(1j * omega * (t_min - frac * dt)), vf.min()


@pytest.mark.parametrize("seed", range(8))
def test_dip_inside_a_step_is_found_and_near_miss_is_not(seed):
    """Both ends positive; the lowest point inside the step is shifted to -eps (must be found, at
    the first of its two zeros, to 1e-12 s) or to +eps (must not be reported).  eps = 1e-4 of
    sum |a w|, so the dips are a few ns wide, far wider than the reference's sampling."""
    rng = np.random.default_rng(seed)
    dt = 0.8e-6
    centred = None
    while centred is None:
        omega, w, a = _modes(50 if seed % 2 else 200, rng, top=2e7)
        centred = _centred_minimum(omega, w, a, dt, rng.uniform(0.1, 0.9))
    w, vmin = centred
    eps = 1e-4 * np.sum(np.abs(a * w))
    for sign in (-1.0, 1.0):
        root, f = _search(omega, w, a, -vmin + sign * eps, dt)
        assert f(0.0) > 0.0 and f(dt) > 0.0
        ref = first_root_dense(f, 0.0, dt, samples=20_001)    # 40 ps apart
        if sign > 0:
            assert ref is None and root == -1.0
        else:
            assert ref is not None and abs(root - ref) < 1e-12
            assert abs(f(root)) < 1e-9 * eps


def test_sign_change_at_step_end_finds_first_of_several_roots():
    """f positive at 0, negative at dt, with three zeros inside: the search returns the first."""
    dt = 1e-6
    omega = np.array([2 * np.pi * 2.6e6])   # about 2.6 periods in the step: 5 zeros of cos
    w = np.array([1.0 + 0j])
    a = np.array([1.0])
    f0 = -0.2                               # f = -0.2 + cos(omega t)
    root, f = _search(omega, w, a, f0, dt)
    ref = np.arccos(0.2) / omega[0]
    assert abs(root - ref) < 1e-12
    assert first_root_dense(f, 0.0, dt) == pytest.approx(ref, abs=1e-13)


def test_borrowed_views_are_the_numpy_slices():
    """row/plane/seg read and write the same memory as x[i, :n], x[s], x[i0:i0 + n]."""
    from numba import njit

    from cylimpact.solvers.modal.views import plane, row, rows, seg

    @njit
    def views(a2, a3, a1, i, n, s, i0):
        r, p, g, rr = row(a2, i, n), plane(a3, s), seg(a1, i0, n), rows(a2, i0, 2)
        r[0] += 1000.0
        return r.copy(), p.copy(), g.copy(), rr.copy()

    a2, a3, a1 = np.arange(35.0).reshape(5, 7), np.arange(60.0).reshape(3, 4, 5), np.arange(9.0)
    r, p, g, rr = views(a2, a3, a1, 2, 4, 1, 3)
    assert np.array_equal(r, a2[2, :4]) and a2[2, 0] == 14.0 + 1000.0
    assert np.array_equal(p, a3[1]) and np.array_equal(g, a1[3:7]) and np.array_equal(rr, a2[3:5])


def test_tally_counts_the_midpoints_of_a_search():
    """Workspace.tally (the benchmark's operations per event): a step certified from its ends
    (f >= f0 - sum |a w| > k2 dt^2 / 8 above zero) costs no midpoint; the near-miss dip of
    test_dip_inside_a_step... cannot be certified without bisecting, and every midpoint is one
    evaluation of all M modes; at most one Newton closing per search."""
    T = kernel
    rng = np.random.default_rng(3)
    dt = 0.8e-6
    omega, w, a = _modes(40, rng, top=1e5)                  # omega dt <= 0.08: small curvature term
    big = 10.0 * np.sum(np.abs(a * w))
    keep = []
    root, _ = _search(omega, w, a, big, dt, keep=keep)
    tally = keep[0].tally
    assert root == -1.0 and tally[T.TALLY_NODES] == 0 and tally[T.TALLY_NODE_MODES] == 0
    centred = None
    while centred is None:
        omega, w, a = _modes(50, rng, top=2e7)
        centred = _centred_minimum(omega, w, a, dt, 0.4)
    w, vmin = centred
    for sign in (-1.0, 1.0):
        keep = []
        root, _ = _search(omega, w, a, -vmin + sign * 1e-4 * np.sum(np.abs(a * w)), dt, keep=keep)
        tally = keep[0].tally
        assert (root == -1.0) == (sign > 0)
        assert tally[T.TALLY_NODES] >= 2                    # at least the step's midpoint and one below
        assert tally[T.TALLY_NODE_MODES] == omega.size * tally[T.TALLY_NODES]
        assert tally[T.TALLY_NEWTON] <= 1 and tally[T.TALLY_STEPS] == tally[T.TALLY_SEARCHES] == 0



def test_tally_counts_every_grid_step_of_a_run():
    """A run with no contact (Delta_e = 100: the gap cannot close) steps every grid point once and
    searches none: steps = t_end / dt with the paper's dt = ((b2 - a1)/C)/n."""
    from cylimpact.model.eigen_table import build_eigen_set
    from cylimpact.model.material import Geometry
    from cylimpact.solvers.modal import event_loop, simulate
    from cylimpact.solvers.modal.model import build_model

    geo, n, t_end = Geometry(0.2, 0.4, 0.6), 50, 2e-3
    eig = build_eigen_set(geo, 10)
    model = build_model(eig, 100.0)
    pr = simulate.prepare(model, t_end, n, "refined", True, 400)
    dt = (geo.b2 - geo.a1) / eig.material.wave_speed / n
    smp = simulate._sampling(model, (), np.zeros((0, 1)), 0, 1, np.inf)
    n_ev, code, _, _ = event_loop.run_loop(pr.tab, pr.prj, pr.phy, pr.ctl, smp, pr.work, simulate.event_table(8),
                                           pr.s0, pr.wr, pr.wi, model.n_modes)
    tally = pr.work.tally
    assert n_ev == 0 and code == event_loop.DONE
    assert tally[kernel.TALLY_STEPS] == round(t_end / dt)
    assert tally[kernel.TALLY_SEARCHES] == tally[kernel.TALLY_NODES] == 0
