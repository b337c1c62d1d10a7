"""The whole event loop of one run in numba: stepping, event location, projections, energy audit.

Both states are packed into arrays of shape (2, Mmax, ...): state 0 = separated (2N oscillators:
inner then outer modes), state 1 = contact (N total-cylinder modes); row views [:M[s]] are used.
simulate.py prepares the arrays and unpacks the results.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from cylimpact import numba_cache  # noqa: F401  (cache directory keyed by the kernels' source, before any @njit)

from cylimpact.solvers.modal.kernel import EVENT_NONE, advance, rotate_in_place

SEP, CON = 0, 1


@njit(cache=True)
def _energy(s, M, omega, part, wr, wi, P, alpha, a1u, p0, a1, b1, delta, kp, kd, rho):
    """Kinetic + strain - work of p1 (J/m), step load only (NaN for alpha != 0)."""
    if alpha != 0.0:
        return np.nan
    p1 = p0 * P
    e = -np.pi * a1 * p1 * (a1u[s, 0] * p1 + a1u[s, 1])
    if s == CON:
        e -= np.pi * b1 * (kp * p1 + kd * delta) * delta
    acc = 0.0
    for j in range(M):
        om = omega[s, j]
        acc += om * om * (wr[j] * wr[j] + wi[j] * wi[j])  # |w|^2 omega^2 = qdot^2 + omega^2 q^2
    return e + 0.5 * rho * acc


@njit(cache=True)
def _value(s, M, W, X0, X1, wr, P, row):
    v = X0[s, row] + X1[s, row] * P
    for j in range(M):
        v += W[s, row, j] * wr[j]
    return v


@njit(cache=True)
def _to_q(s, M, omega, part, wr, wi, P, alpha, q, qd):
    for j in range(M):
        q[j] = wr[j] + part[s, j] * P
        qd[j] = -omega[s, j] * wi[j] + part[s, j] * alpha * P


@njit(cache=True)
def _to_w(s, M, omega, part, q, qd, P, alpha, wr, wi):
    for j in range(M):
        wr[j] = q[j] - part[s, j] * P
        wi[j] = -(qd[j] - part[s, j] * alpha * P) / omega[s, j]


@njit(cache=True)
def _project(s, N, q, qd, qn, qdn, PIT, POT, vecs, p1, p1dot, delta, QA, QB, RA, RB):
    """Impact (s = SEP -> CON) or separation (s = CON -> SEP) projection of (q, qdot).

    Displacements and velocities are projected together (one matrix-matrix product per matrix);
    a separation applies the transposes (BLAS reads the same matrices, so two N x N matrices stay
    in cache instead of four).  QA, QB, RA, RB: (N, 2) scratch."""
    if s == SEP:
        QA[:, 0], QA[:, 1] = q[:N], qd[:N]
        QB[:, 0], QB[:, 1] = q[N:2 * N], qd[N:2 * N]
        np.dot(PIT, QA, RA)
        np.dot(POT, QB, RB)
        qn[:N] = RA[:, 0] + RB[:, 0] + p1 * vecs[0] - delta * vecs[1]
        qdn[:N] = RA[:, 1] + RB[:, 1] + p1dot * vecs[0]
    else:
        QA[:, 0], QA[:, 1] = q[:N], qd[:N]
        np.dot(PIT.T, QA, RA)
        np.dot(POT.T, QA, RB)
        qn[:N] = RA[:, 0] + p1 * vecs[2] + delta * vecs[3]
        qdn[:N] = RA[:, 1] + p1dot * vecs[2]
        qn[N:2 * N] = RB[:, 0] + p1 * vecs[4] + delta * vecs[5]
        qdn[N:2 * N] = RB[:, 1] + p1dot * vecs[4]


@njit(cache=True)
def run_loop(Ms, N, omega, part, W, X0, X1, a1u, cr, ci, dyr, dyi, work, kn, a, b, guard_s,
             wre, wim, x0s, x1s, out, s_i0, s_every,
             PIT, POT, vecs,
             p0, alpha, delta, kp, kd, a1, b1, rho, dt, i_end, paper, closing, tol, hmin,
             p_hi, p_lo, max_rate, i_quiet, s, wr, wi,
             ev_t, ev_kind, ev_u1, ev_u2, ev_peak, ev_eb, ev_ea, ev_arm, ev_forced):
    """Run from t = 0 (state s, amplitudes wr + i wi) to i_end dt; fill the event arrays.

    work: kernel.make_workspace(levels, Mmax), shared by every search of the run.

    No event is searched before grid index i_quiet (the arrival of the load's wave front at the
    interface: the continuum interface is at rest until then, only truncation ringing moves it).
    Returns (n_events, status, t_stop): status 0 complete, 1 chatter (more than max_rate events
    within 1 ms), 2 event capacity exhausted.
    """
    Mmax = omega.shape[1]
    q, qd = np.zeros(Mmax), np.zeros(Mmax)
    qn, qdn = np.zeros(Mmax), np.zeros(Mmax)
    QA, QB, RA, RB = np.zeros((N, 2)), np.zeros((N, 2)), np.zeros((N, 2)), np.zeros((N, 2))
    t, i_next, n_ev, peak = 0.0, 1, 0, -np.inf
    cap = ev_t.shape[0]
    while True:
        M = Ms[s]
        om = omega[s, :M]
        P = np.exp(alpha * t)
        f_now = _value(s, M, W, X0, X1, wr, P, 0)
        sgn = 1.0 if (paper or f_now > 0.0) else -1.0
        k2, reach = 0.0, 0.0
        for j in range(M):
            amp = np.sqrt(wr[j] * wr[j] + wi[j] * wi[j])
            k2 += abs(a[s, j]) * om[j] * om[j] * amp
            reach += abs(a[s, j]) * amp
        f1 = X1[s, 0]
        k2 += abs(f1) * alpha * alpha * p_hi
        can = sgn < 0 or X0[s, 0] + min(f1 * p_hi, f1 * p_lo) - reach <= 0.0
        t_guard = t + guard_s[s]  # a disarmed search ends here, whatever the grid (n-independent)
        i_lim = i_end if sgn > 0 else min(i_end, int(np.ceil(t_guard / dt)))
        pap = paper
        if i_next <= i_quiet:
            sgn, can, pap, i_lim = 1.0, False, False, min(i_end, i_quiet)
        wrv, wiv = wr[:M], wi[:M]
        code, te, ilast, pk, sgn_out, t_arm = advance(
            wrv, wiv, om, cr[s, :M], ci[s, :M], dyr[s], dyi[s], work, kn[s],
            a[s, :M], b[s, :M], X0[s, 0], f1, alpha, dt, t, i_next, i_lim, pap, closing, sgn, k2, can,
            tol, hmin, wre[s], wim[s], x0s[s], x1s[s], out, s_i0, s_every)
        peak = max(peak, pk)
        forced = 0
        if code == EVENT_NONE:
            if ilast >= i_end:
                return n_ev, 0, i_end * dt
            if sgn_out > 0:
                t, i_next = ilast * dt, ilast + 1
                continue
            te, forced = min(t_guard, ilast * dt), 1
        # amplitudes at the event time
        rotate_in_place(wrv, wiv, om, te - ilast * dt)
        P = np.exp(alpha * te)
        ns = CON if s == SEP else SEP
        ev_t[n_ev] = te
        ev_kind[n_ev] = 1 if s == SEP else 2
        ev_u1[n_ev] = _value(s, M, W, X0, X1, wr, P, 1)
        ev_u2[n_ev] = _value(s, M, W, X0, X1, wr, P, 2)
        ev_peak[n_ev] = max(peak, 0.0) if s == CON else np.nan
        ev_eb[n_ev] = _energy(s, M, omega, part, wr, wi, P, alpha, a1u, p0, a1, b1, delta, kp, kd, rho)
        _to_q(s, M, omega, part, wr, wi, P, alpha, q, qd)
        _project(s, N, q, qd, qn, qdn, PIT, POT, vecs, p0 * P, p0 * alpha * P, delta, QA, QB, RA, RB)
        Mn = Ms[ns]
        wr[:] = 0.0
        wi[:] = 0.0
        _to_w(ns, Mn, omega, part, qn, qdn, P, alpha, wr, wi)
        ev_ea[n_ev] = _energy(ns, Mn, omega, part, wr, wi, P, alpha, a1u, p0, a1, b1, delta, kp, kd, rho)
        ev_arm[n_ev] = (t_arm - t) if t_arm >= 0.0 else 0.0
        ev_forced[n_ev] = forced
        n_ev += 1
        peak = -np.inf
        s, t = ns, te
        i_next = ilast + 1 if te >= ilast * dt else ilast
        if n_ev > max_rate and te - ev_t[n_ev - 1 - max_rate] < 1e-3:
            return n_ev, 1, te
        if n_ev >= cap:
            return n_ev, 2, te
