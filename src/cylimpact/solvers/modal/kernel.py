"""Numba kernels of the modal solver: stepping between events and locating events.

A state is a set of M free oscillators stored as complex amplitudes w_j = q_j - i qdot_j/omega_j
(homogeneous part), so that w_j(t + s) = w_j(t) exp(i omega_j s) exactly.  Every interface
quantity is X(t) = X0 + X1 P(t) + Re sum_j W_j w_j(t) with P(t) = p1(t)/p0 = exp(alpha t), and its
rate is X1 alpha P(t) - sum_j W_j omega_j Im w_j(t).  Row 0 of the weights is the event function f
(the gap in the separated state, the contact pressure in contact): an event is f reaching 0.

Layout: arrays that hold one row per state or per workspace slot are passed whole (C-contiguous,
64-byte aligned, rows padded to whole cache lines: aligned.py) with the number of modes M, and
rows are taken as views.row(x, k, M) (the C-contiguous x[k, :M] without reference counting, so the
mode loops vectorise and no atomic operations run per search node; x[:, :M] would be typed 'A').
The loops with fastmath reductions (rotate_and_event, _eval_rotated, _sums) are functions of their
own on purpose: their vectorisation fixes the order of the sums, and the results are compared bit
for bit with the solver's history (tests/test_modal_bits.py); inlining one into a caller without
fastmath changes that order.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from cylimpact import numba_cache  # noqa: F401  (cache directory keyed by the kernels' source, before any @njit)
from cylimpact.solvers.modal.aligned import aligned_zeros, padded
from cylimpact.solvers.modal.views import plane, row, seg


RESYNC = 1024          # steps between exact re-evaluations of the rotation recurrence
CIS_MAX_ARG = 1.0e6    # |x| up to which cis() is accurate to 2 ulp (Cody-Waite reduction exact)
# advance() outcomes: no event up to the end of the stretch, an event, a non-finite state, or an
# event search whose curvature bound certifies nothing (it would bisect 2^levels pieces per step)
EVENT_NONE, EVENT_FOUND, STATE_NONFINITE, SEARCH_STALLED = 0, 1, 2, 3
SEARCH_NODE_BUDGET = 4096  # midpoints one search may evaluate before it gives up (SEARCH_STALLED)
GAVE_UP = -2.0             # first_root_dyadic's result when the budget ran out

# The per-state tables of a run, each with a leading axis of 2 states (0 separated, 1 contact) and
# padded to the larger mode count Mmax; row views x[s, :M] are C-contiguous (see module doc).
#   Ms (2,) modes per state; omega (2, Mmax) rad/s; omax (2,) the largest of each state's
#   omega (for the cis range check); cr, ci: cos/sin(omega dt); dyr, dyi
#   (2, levels, Mmax): exp(i omega dt / 2^(k+1)); kn (2,): first Newton level; a, b (2, Mmax): the
#   event function's weights on Re w and Im w; f0, f1 (2,): its constant and P(t) parts.
StateTables = namedtuple("StateTables", "Ms omega omax cr ci dyr dyi kn a b f0 f1")
# What advance() records: sample weights (2, Q, Mmax) on Re w and Im w, constant and P(t) parts
# (2, Q), the output array (n_samples, Q), and the grid indices i0 + k every of the samples.
Sampling = namedtuple("Sampling", "wre wim x0 x1 out i0 every")
# Scratch of the event search: amplitude slots, the stack of sub-intervals, the free-slot list,
# the amplitudes at the start of a stretch, and the operation tally (TALLY_* counters, int64).
Workspace = namedtuple("Workspace", "ws_r ws_i st_l st_f st_k st_s free ref_r ref_i tally")
# Counters of Workspace.tally, summed over every advance() that uses the workspace (the benchmark's
# operations per event; they change no arithmetic): grid steps, step searches, midpoints evaluated
# by the dyadic search, mode-evaluations of those midpoints (sum of M), Newton closings.
TALLY_STEPS, TALLY_SEARCHES, TALLY_NODES, TALLY_NODE_MODES, TALLY_NEWTON = range(5)

# pi/2 in three parts of <= 32 significant bits (fdlibm's pio2_1, pio2_2, pio2_3): q * part is
# exact for |q| < 2^21, and pi/2 - sum(parts) = 8.5e-32.
_PIO2_1 = 1.57079632673412561417e+00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
_TWO_OVER_PI = 0.63661977236758134308


@njit(cache=True, inline="always")
def cis(x):
    """(cos x, sin x) for |x| <= CIS_MAX_ARG, branch-free so that mode loops vectorise.

    Quadrant reduction r = x - q pi/2 (Cody-Waite, three parts; callers may allow FMA
    contraction but never reassociation, which would undo the reduction), then Taylor series to
    r^16 / r^15 on |r| <= pi/4 (truncation < 1e-17).  Within 2.3e-16 of 30-digit values for
    |x| <= 1e6 (tests/test_kernel.py).
    """
    q = np.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - q * _PIO2_1) - q * _PIO2_2) - q * _PIO2_3
    r2 = r * r
    s = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (
        1.0 / 362880.0 + r2 * (-1.0 / 39916800.0 + r2 * (1.0 / 6227020800.0 + r2 * (-1.0 / 1307674368000.0))))))))
    c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40320.0 + r2 * (
        -1.0 / 3628800.0 + r2 * (1.0 / 479001600.0 + r2 * (-1.0 / 87178291200.0 + r2 / 20922789888000.0)))))))
    iq = np.int64(q) & 3
    swap = (iq & 1) == 1
    sv = c if swap else s
    cv = s if swap else c
    return (1.0 - 2.0 * (((iq + 1) >> 1) & 1)) * cv, (1.0 - 2.0 * ((iq >> 1) & 1)) * sv


@njit(cache=True)
def top_frequency(omega):
    """max(0, omega_j) as the cis range check takes it (StateTables.omax holds it per state)."""
    top = 0.0
    for j in range(omega.shape[0]):
        top = max(top, omega[j])
    return top


@njit(cache=True)
def _cis_ok(omega, s):
    """True if |omega_j s| <= CIS_MAX_ARG for every mode (else the callers use libm's cos/sin)."""
    return top_frequency(omega) * abs(s) <= CIS_MAX_ARG


@njit(cache=True, inline="always")
def _cos_sin(x, fast):
    """cis(x) when `fast` (the caller checked |x| <= CIS_MAX_ARG for the whole loop), else libm."""
    if fast:
        return cis(x)
    return np.cos(x), np.sin(x)


@njit(cache=True, fastmath={"contract"})
def _set_from_reference(wr, wi, wr0, wi0, omega, s, fast):
    for j in range(wr.shape[0]):
        c, sn = _cos_sin(omega[j] * s, fast)
        wr[j] = wr0[j] * c - wi0[j] * sn
        wi[j] = wr0[j] * sn + wi0[j] * c


@njit(cache=True)
def set_from_reference(wr, wi, wr0, wi0, omega, s):
    """w = w0 exp(i omega s) (s in s): exact re-synchronisation of the recurrence."""
    _set_from_reference(wr, wi, wr0, wi0, omega, s, _cis_ok(omega, s))


@njit(cache=True, fastmath={"contract"})
def _rotate_in_place(wr, wi, omega, s, fast):
    for j in range(wr.shape[0]):
        c, sn = _cos_sin(omega[j] * s, fast)
        xr = wr[j] * c - wi[j] * sn
        wi[j] = wr[j] * sn + wi[j] * c
        wr[j] = xr


@njit(cache=True)
def rotate_in_place(wr, wi, omega, s):
    """w = w exp(i omega s) in place (s in s); a loop of its own because calling
    set_from_reference with dst = src would defeat vectorisation (see rotate_and_event)."""
    _rotate_in_place(wr, wi, omega, s, _cis_ok(omega, s))


@njit(cache=True)
def cis_fast(omax, s):
    """_cis_ok from the largest frequency omax of the loop (precomputed per state: StateTables.omax)."""
    return omax * abs(s) <= CIS_MAX_ARG


@njit(cache=True, fastmath=True)
def rotate_and_event(wr, wi, cr, ci, a, b):
    """Advance w by (cr + i ci) in place; return (Re sum a w, sum b Im w) after the step.

    The same arithmetic as _eval_rotated, kept separate on purpose: calling that with dst = src
    makes LLVM assume aliasing and drop SIMD (measured 0.45 -> 1.19 ns per mode-step)."""
    f = 0.0
    d = 0.0
    for j in range(wr.shape[0]):
        xr = wr[j] * cr[j] - wi[j] * ci[j]
        xi = wr[j] * ci[j] + wi[j] * cr[j]
        wr[j] = xr
        wi[j] = xi
        f += a[j] * xr
        d += b[j] * xi
    return f, d


@njit(cache=True)
def _excluded(fl, dl, fr, dr, h, k2):
    """True if f > 0 on [0, h] is certified from end values, slopes and |f''| <= k2."""
    if fl <= 0.0 or fr <= 0.0:
        return False
    q = k2 * h * h / 8.0
    return fl + 0.5 * dl * h - q > 0.0 and fr - 0.5 * dr * h - q > 0.0


@njit(cache=True)
def _monotone(dl, dr, h, k2):
    """True if f' < 0 on [0, h] is certified from the end slopes and |f''| <= k2."""
    return dl < 0.0 and dr < 0.0 and dl + 0.5 * k2 * h < 0.0 and dr + 0.5 * k2 * h < 0.0


@njit(cache=True, fastmath=True)
def _eval_rotated(src_r, src_i, dst_r, dst_i, fr_, fi_, sg, a, b):
    """dst = src * (fr_ + i sg fi_), sg = +-1 (sg = -1: the inverse rotation); return
    (Re sum a dst, sum b Im dst)."""
    f = 0.0
    d = 0.0
    for j in range(src_r.shape[0]):
        xr = src_r[j] * fr_[j] - sg * src_i[j] * fi_[j]
        xi = sg * src_r[j] * fi_[j] + src_i[j] * fr_[j]
        dst_r[j] = xr
        dst_i[j] = xi
        f += a[j] * xr
        d += b[j] * xi
    return f, d


@njit(cache=True, fastmath=True)
def _eval_taylor(src_r, src_i, omega, a, b, s):
    """(Re sum a w e^{i omega s}, sum b Im(...)) by the Taylor series of e^{ix}, |x| <= 0.01 (error < 1e-15)."""
    f = 0.0
    d = 0.0
    for j in range(src_r.shape[0]):
        x = omega[j] * s
        x2 = x * x
        c = 1.0 - x2 * (0.5 - x2 * (1.0 / 24.0 - x2 / 720.0))
        sn = x * (1.0 - x2 * (1.0 / 6.0 - x2 * (1.0 / 120.0 - x2 / 5040.0)))
        f += a[j] * (src_r[j] * c - src_i[j] * sn)
        d += b[j] * (src_r[j] * sn + src_i[j] * c)
    return f, d


@njit(cache=True)
def _newton(wr, wi, omega, a, b, f0, f1, alpha, sgn, l, h, fl, dl, tol):
    """Safeguarded Newton for the root of a certified monotone bracket [l, l + h], amplitudes at l."""
    lo, hi = 0.0, h
    s = -fl / dl if dl < 0.0 else 0.5 * h
    for _ in range(8):
        if not (lo < s < hi):
            s = 0.5 * (lo + hi)
        f, d = _eval_taylor(wr, wi, omega, a, b, s)
        p = 1.0 if alpha == 0.0 else np.exp(alpha * (l + s))
        f = sgn * (f0 + f1 * p + f)
        d = sgn * (f1 * alpha * p + d)
        if f > 0.0:
            lo = s
        else:
            hi = s
        step = -f / d if d < 0.0 else 0.5 * (lo + hi) - s
        s += step
        if abs(step) < tol or hi - lo < tol:
            break
    return l + min(max(s, lo), hi)


def make_workspace(levels, M):
    """Scratch arrays (Workspace) of the event search for dyadic depth `levels` and up to M modes.

    (ws_r, ws_i): amplitude slots, (levels + 3, M); stack of sub-intervals: left ends (s), end
    values and width (f_l, f'_l, f_r, f'_r, h), levels, slot indices; the free-slot list; (ref_r, ref_i): the
    amplitudes at the start of a stretch between events, (M,); tally: zeroed operation counters
    (TALLY_*).  Rows are padded to whole cache lines and aligned (aligned.py).
    """
    n = levels + 3
    Mp = padded(M)
    return Workspace(aligned_zeros((n, Mp)), aligned_zeros((n, Mp)), np.empty(n), np.empty((n, 5)),
                     np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n, np.int64), aligned_zeros(Mp),
                     aligned_zeros(Mp), np.zeros(8, np.int64))


@njit(cache=True, inline="always")
def first_root_dyadic(work, M, dyr, dyi, a, b, f0, f1, alpha, sgn, k2, l, dt, tmin,
                      fl, dl, fr, dr, omega, kn, tol):
    """First time in (tmin, l + dt] where the signed event function reaches <= 0; -1.0 if none,
    GAVE_UP if more than SEARCH_NODE_BUDGET midpoints were needed (the bound certifies nothing).

    The amplitudes at l must be in slot 0 of the workspace (work[0][0, :M], work[1][0, :M]); slot 0
    is only read.  The grid step [l, l + dt] is bisected depth first, left half first; a
    sub-interval is dropped when the curvature bound |f''| <= k2 certifies f > 0 on it.  Midpoints
    are reached by one complex multiply per mode with the precomputed factors
    dyr/dyi[k, :M] = exp(i omega dt / 2^(k+1)); the last bracket (width dt / 2^K <= the event
    tolerance) is closed by a secant.  tmin must lie on the dt / 2^K grid; sub-intervals before it
    are skipped (amplitudes at l may then be the analytic continuation of the state before its
    start).  From level kn on (width small enough for a Taylor rotation), a bracket on which f is
    certified monotone is closed by Newton instead of further bisection.
    """
    ws_r, ws_i, st_l, st_f, st_k, st_s, free = work.ws_r, work.ws_i, work.st_l, work.st_f, work.st_k, work.st_s, work.free
    K = dyr.shape[0]
    nfree = 0
    for k in range(ws_r.shape[0] - 1, 0, -1):
        free[nfree] = k
        nfree += 1
    st_l[0] = l
    st_f[0, 0], st_f[0, 1], st_f[0, 2], st_f[0, 3], st_f[0, 4] = fl, dl, fr, dr, dt
    st_k[0] = 0
    st_s[0] = 0
    top = 1
    nodes = 0
    while top > 0:
        top -= 1
        l = st_l[top]
        fl, dl, fr, dr, h = st_f[top, 0], st_f[top, 1], st_f[top, 2], st_f[top, 3], st_f[top, 4]
        k, sl = st_k[top], st_s[top]
        straddle = l < tmin
        drop = l + h <= tmin
        if not drop and not straddle:
            if fl <= 0.0:
                return l
            drop = _excluded(fl, dl, fr, dr, h, k2)
        if not drop and k >= kn and fr <= 0.0 and not straddle and _monotone(dl, dr, h, k2):
            work.tally[TALLY_NEWTON] += 1
            return _newton(row(ws_r, sl, M), row(ws_i, sl, M), omega, a, b, f0, f1, alpha, sgn, l, h, fl, dl, tol)
        if not drop and k >= K:
            if fr <= 0.0 and not straddle:
                return l + h * fl / (fl - fr)
            drop = True  # a dip shallower than k2 h^2 / 8: below resolution
        if drop:
            if sl != 0:
                free[nfree] = sl
                nfree += 1
            continue
        nfree -= 1
        nw = free[nfree]
        nodes += 1
        work.tally[TALLY_NODES] += 1
        work.tally[TALLY_NODE_MODES] += M
        if nodes > SEARCH_NODE_BUDGET:
            return GAVE_UP
        m = l + 0.5 * h
        fm, dm = _eval_rotated(row(ws_r, sl, M), row(ws_i, sl, M), row(ws_r, nw, M), row(ws_i, nw, M), row(dyr, k, M),
                               row(dyi, k, M), 1.0, a, b)
        p = 1.0 if alpha == 0.0 else np.exp(alpha * m)
        fm = sgn * (f0 + f1 * p + fm)
        dm = sgn * (f1 * alpha * p + dm)
        # right half (amplitudes at m, new slot) below the left half (amplitudes at l, parent's slot)
        st_l[top], st_k[top], st_s[top] = m, k + 1, nw
        st_f[top, 0], st_f[top, 1], st_f[top, 2], st_f[top, 3], st_f[top, 4] = fm, dm, fr, dr, 0.5 * h
        st_l[top + 1], st_k[top + 1], st_s[top + 1] = l, k + 1, sl
        st_f[top + 1, 0], st_f[top + 1, 1], st_f[top + 1, 2], st_f[top + 1, 3], st_f[top + 1, 4] = fl, dl, fm, dm, 0.5 * h
        top += 2
    return -1.0


@njit(cache=True)
def _align(t, tl, dt, K):
    """Smallest point of the grid tl + m dt / 2^K that is >= t."""
    h = math.ldexp(dt, -K)
    return tl + np.ceil((t - tl) / h) * h


@njit(cache=True)
def _start_point(ts, fs, ds, k2, tl, dt, K):
    """Where the dyadic search of the step [tl, tl + dt] may start when the state began at ts.

    f >= fs + ds s - k2 s^2/2 > 0 is certified for 0 <= s < s*; the search starts at the coarsest
    dyadic point (spacing dt/2^k) inside [ts, ts + s*], so reaching it costs k levels, not K.
    """
    reach = 0.0
    if fs > 0.0:
        reach = (ds + np.sqrt(ds * ds + 2.0 * k2 * fs)) / k2 if k2 > 0.0 else dt
    h = dt
    for k in range(K + 1):
        p = tl + np.ceil((ts - tl) / h) * h
        if p <= ts + 0.999 * reach:
            return p
        h *= 0.5
    return _align(ts, tl, dt, K)


@njit(cache=True, fastmath=True)
def _sums(wr, wi, a, b):
    f = 0.0
    d = 0.0
    for j in range(wr.shape[0]):
        f += a[j] * wr[j]
        d += b[j] * wi[j]
    return f, d


@njit(cache=True)
def _sample_slot(i, s_i0, s_every, n_out):
    """Row of `out` that grid index i fills (samples at s_i0 + k s_every, k < n_out), or -1."""
    if n_out == 0 or i < s_i0 or (i - s_i0) % s_every != 0:
        return -1
    k = (i - s_i0) // s_every
    return k if k < n_out else -1


@njit(cache=True)
def _sample(wr, wi, wre, wim, x0, x1, p, out, k):
    for q in range(wre.shape[0]):
        v = x0[q] + x1[q] * p
        for j in range(wr.shape[0]):
            v += wre[q, j] * wr[j] + wim[q, j] * wi[j]
        out[k, q] = v


@njit(cache=True, inline="always")
def _search_step(wr, wi, M, s, tab, work, alpha, sgn, k2, fp, dp, tp, fi, di, t, dt, first, hmin, tol):
    """Certified search of the grid step [t - dt, t] (amplitudes at t in wr, wi) for the first
    time the signed event function reaches 0.  Returns (t_root or -1.0, sgn, t_armed or -1.0): a
    disarmed search (sgn < 0) that finds f turning positive re-arms and searches on."""
    omega, dyr, dyi, a, b = row(tab.omega, s, M), plane(tab.dyr, s), plane(tab.dyi, s), row(tab.a, s, M), row(tab.b, s, M)
    f0, f1, kn = tab.f0[s], tab.f1[s], tab.kn[s]
    K = dyr.shape[0]
    # amplitudes one step back (analytic continuation) into slot 0 of the search
    fl, dl = _eval_rotated(wr, wi, row(work.ws_r, 0, M), row(work.ws_i, 0, M), row(tab.cr, s, M), row(tab.ci, s, M),
                           -1.0, a, b)
    tl = t - dt
    pl = 1.0 if alpha == 0.0 else np.exp(alpha * tl)
    fl, dl = sgn * (f0 + f1 * pl + fl), sgn * (f1 * alpha * pl + dl)
    tmin = _start_point(tp, fp, dp, k2, tl, dt, K) if first else tl
    tr = first_root_dyadic(work, M, dyr, dyi, a, b, f0, f1, alpha, sgn, k2, tl, dt, tmin,
                           fl, dl, fi, di, omega, kn, tol)
    if tr < 0.0 or sgn > 0:
        return tr, sgn, -1.0
    # disarmed search: f has become positive at tr; look on for f <= 0
    tmin = _align(tr + hmin, tl, dt, K)
    tr2 = -1.0
    if tmin < t:
        tr2 = first_root_dyadic(work, M, dyr, dyi, a, b, f0, f1, alpha, 1.0, k2, tl, dt, tmin,
                                -fl, -dl, -fi, -di, omega, kn, tol)
    return tr2, 1.0, tr


@njit(cache=True)
def advance(wr, wi, s, tab, smp, work, alpha, dt, t_s, i0, i_end, paper, closing, sgn, k2, can_event,
            tol, hmin):
    """Step state s from time t_s (s) along the grid t_i = i dt, i = i0..i_end, to the first event.

    i0 is the first grid index after t_s (passed explicitly: floor(t_s/dt) is not exact).
    tab: StateTables, smp: Sampling, work: Workspace (make_workspace(levels, >= M)).  The
    recurrence is re-synchronised exactly every RESYNC steps.  sgn = -1 is a disarmed search (the
    event function starts on the wrong side after a projection); can_event False: no search.

    On return wr, wi hold the amplitudes at grid time i_last * dt.  Returns
    (status, t_event, i_last, peak, sgn, t_armed): status EVENT_FOUND with the event time,
    EVENT_NONE at i_end, STATE_NONFINITE or SEARCH_STALLED (watchdogs) at i_last; peak is the
    largest unsigned event function at the grid points visited; sgn/t_armed report a disarmed
    search that became armed at t_armed (-1.0 if not).  Samples go to smp.out[k] at grid points
    smp.i0 + k smp.every.
    """
    M = tab.Ms[s]
    omega, cr, ci, a, b = row(tab.omega, s, M), row(tab.cr, s, M), row(tab.ci, s, M), row(tab.a, s, M), row(tab.b, s, M)
    f0, f1 = tab.f0[s], tab.f1[s]
    Q = smp.x0.shape[1]
    wre, wim, x0, x1, out = plane(smp.wre, s), plane(smp.wim, s), row(smp.x0, s, Q), row(smp.x1, s, Q), smp.out
    wr0, wi0 = seg(work.ref_r, 0, M), seg(work.ref_i, 0, M)
    wr0[:] = wr
    wi0[:] = wi
    tp = t_s
    f, d = _sums(wr, wi, a, b)          # exact values at t_s (amplitudes given there)
    p = np.exp(alpha * t_s)
    fp, dp = sgn * (f0 + f1 * p + f), sgn * (f1 * alpha * p + d)
    peak = -np.inf
    t_armed = -1.0
    n_out = out.shape[0]
    for i in range(i0, i_end + 1):
        t = i * dt
        work.tally[TALLY_STEPS] += 1
        if i == i0 or (i - i0) % RESYNC == 0:
            _set_from_reference(wr, wi, wr0, wi0, omega, t - t_s, cis_fast(tab.omax[s], t - t_s))
            f, d = _sums(wr, wi, a, b)
        else:
            f, d = rotate_and_event(wr, wi, cr, ci, a, b)
        p = 1.0 if alpha == 0.0 else np.exp(alpha * t)
        fi = sgn * (f0 + f1 * p + f)
        di = sgn * (f1 * alpha * p + d)
        if not (np.isfinite(fi) and np.isfinite(di)):
            return STATE_NONFINITE, -1.0, i, peak, sgn, t_armed
        if paper:
            if fi <= 0.0 and (not closing or di < 0.0):
                k = _sample_slot(i, smp.i0, smp.every, n_out)
                if k >= 0:
                    _sample(wr, wi, wre, wim, x0, x1, p, out, k)  # pre-event state
                return EVENT_FOUND, t, i, peak, sgn, t_armed
        elif can_event and (fi <= 0.0 or not _excluded(fp, dp, fi, di, t - tp, k2)):
            work.tally[TALLY_SEARCHES] += 1
            tr, sgn_new, ta = _search_step(wr, wi, M, s, tab, work, alpha, sgn, k2, fp, dp, tp, fi, di,
                                           t, dt, i == i0, hmin, tol)
            if tr == GAVE_UP:
                return SEARCH_STALLED, -1.0, i, peak, sgn, t_armed
            if ta >= 0.0:
                t_armed = ta
            if sgn_new != sgn:
                sgn, fi, di = sgn_new, -fi, -di
            if tr >= 0.0:
                return EVENT_FOUND, tr, i, peak, sgn, t_armed
        k = _sample_slot(i, smp.i0, smp.every, n_out)
        if k >= 0:
            _sample(wr, wi, wre, wim, x0, x1, p, out, k)
        val = sgn * fi
        if val > peak:
            peak = val
        fp, dp, tp = fi, di, t
    return EVENT_NONE, -1.0, i_end, peak, sgn, t_armed
