"""Numba kernels of the modal solver: stepping between events and locating events.

A state is a set of M free oscillators stored as complex amplitudes w_j = q_j - i qdot_j/omega_j
(homogeneous part), so that w_j(t + s) = w_j(t) exp(i omega_j s) exactly.  Every interface
quantity is X(t) = X0 + X1 P(t) + Re sum_j W_j w_j(t) with P(t) = p1(t)/p0 = exp(alpha t), and its
rate is X1 alpha P(t) - sum_j W_j omega_j Im w_j(t).  Row 0 of the weights is the event function f
(the gap in the separated state, the contact pressure in contact): an event is f reaching 0.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import numba_cache  # noqa: F401  (cache directory keyed by the kernels' source, before any @njit)


RESYNC = 1024          # steps between exact re-evaluations of the rotation recurrence
EVENT_NONE, EVENT_FOUND, EVENT_ARMED = 0, 1, 2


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
def eval_at(wr, wi, omega, a, b, s):
    """(Re sum a w(t+s), sum b Im w(t+s)) for amplitudes w given at t; s in s (may be < 0)."""
    f = 0.0
    d = 0.0
    for j in range(wr.shape[0]):
        c = np.cos(omega[j] * s)
        sn = np.sin(omega[j] * s)
        f += a[j] * (wr[j] * c - wi[j] * sn)
        d += b[j] * (wr[j] * sn + wi[j] * c)
    return f, d


@njit(cache=True)
def set_from_reference(wr, wi, wr0, wi0, omega, s):
    """w = w0 exp(i omega s): exact re-synchronisation of the recurrence."""
    for j in range(wr.shape[0]):
        c = np.cos(omega[j] * s)
        sn = np.sin(omega[j] * s)
        wr[j] = wr0[j] * c - wi0[j] * sn
        wi[j] = wr0[j] * sn + wi0[j] * c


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


@njit(cache=True)
def event_value(wr, wi, omega, a, b, t_ref, t, f0, f1, alpha, sgn):
    """Signed event function and its rate at time t (s), amplitudes given at t_ref."""
    p = np.exp(alpha * t)
    f, d = eval_at(wr, wi, omega, a, b, t - t_ref)
    return sgn * (f0 + f1 * p + f), sgn * (f1 * alpha * p + d)


@njit(cache=True)
def _eval_rotated(src_r, src_i, dst_r, dst_i, fr_, fi_, a, b):
    """dst = src * (fr_ + i fi_); return (Re sum a dst, sum b Im dst)."""
    f = 0.0
    d = 0.0
    for j in range(src_r.shape[0]):
        xr = src_r[j] * fr_[j] - src_i[j] * fi_[j]
        xi = src_r[j] * fi_[j] + src_i[j] * fr_[j]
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
        p = np.exp(alpha * (l + s))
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


@njit(cache=True)
def first_root_dyadic(wl_r, wl_i, dyr, dyi, a, b, f0, f1, alpha, sgn, k2, l, dt, tmin,
                      fl, dl, fr, dr, ws_r, ws_i, omega, kn, tol):
    """First time in (tmin, l + dt] where the signed event function reaches <= 0, or -1.0 if none.

    The grid step [l, l + dt] is bisected depth first, left half first; a sub-interval is dropped
    when the curvature bound |f''| <= k2 certifies f > 0 on it.  Midpoints are reached by one
    complex multiply per mode with the precomputed factors dyr/dyi[k] = exp(i omega dt / 2^(k+1));
    the last bracket (width dt / 2^K <= the event tolerance) is closed by a secant.  tmin must lie
    on the dt / 2^K grid; sub-intervals before it are skipped (amplitudes at l may then be the
    analytic continuation of the state before its start).  ws_r/ws_i: workspace (K + 2, M).
    From level kn on (width small enough for a Taylor rotation), a bracket on which f is certified
    monotone is closed by Newton instead of further bisection.
    """
    K = dyr.shape[0]
    st_l = np.empty(K + 2)
    st_f = np.empty((K + 2, 4))
    st_k = np.empty(K + 2, np.int64)
    ws_r[0, :] = wl_r
    ws_i[0, :] = wl_i
    st_l[0] = l
    st_f[0, 0], st_f[0, 1], st_f[0, 2], st_f[0, 3] = fl, dl, fr, dr
    st_k[0] = 0
    top = 1
    while top > 0:
        top -= 1
        l = st_l[top]
        fl, dl, fr, dr = st_f[top, 0], st_f[top, 1], st_f[top, 2], st_f[top, 3]
        k = st_k[top]
        h = dt / 2.0**k
        if l + h <= tmin:
            continue
        straddle = l < tmin
        if not straddle:
            if fl <= 0.0:
                return l
            if _excluded(fl, dl, fr, dr, h, k2):
                continue
        if k >= kn and fr <= 0.0 and not straddle and _monotone(dl, dr, h, k2):
            return _newton(ws_r[top], ws_i[top], omega, a, b, f0, f1, alpha, sgn, l, h, fl, dl, tol)
        if k >= K:
            if fr <= 0.0 and not straddle:
                return l + h * fl / (fl - fr)
            continue  # a dip shallower than k2 h^2 / 8: below resolution
        m = l + 0.5 * h
        fm, dm = _eval_rotated(ws_r[top], ws_i[top], ws_r[top + 1], ws_i[top + 1], dyr[k], dyi[k], a, b)
        p = np.exp(alpha * m)
        fm = sgn * (f0 + f1 * p + fm)
        dm = sgn * (f1 * alpha * p + dm)
        # right half goes to slot top (amplitudes at m), left half to slot top + 1 (at l)
        for j in range(ws_r.shape[1]):
            xr, xi = ws_r[top + 1, j], ws_i[top + 1, j]
            ws_r[top + 1, j], ws_i[top + 1, j] = ws_r[top, j], ws_i[top, j]
            ws_r[top, j], ws_i[top, j] = xr, xi
        st_l[top] = m
        st_f[top, 0], st_f[top, 1], st_f[top, 2], st_f[top, 3] = fm, dm, fr, dr
        st_k[top] = k + 1
        st_l[top + 1] = l
        st_f[top + 1, 0], st_f[top + 1, 1], st_f[top + 1, 2], st_f[top + 1, 3] = fl, dl, fm, dm
        st_k[top + 1] = k + 1
        top += 2
    return -1.0


@njit(cache=True)
def _align(t, tl, dt, K):
    """Smallest point of the grid tl + m dt / 2^K that is >= t."""
    h = dt / 2.0**K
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
    for k in range(K + 1):
        h = dt / 2.0**k
        p = tl + np.ceil((ts - tl) / h) * h
        if p <= ts + 0.999 * reach:
            return p
    return _align(ts, tl, dt, K)


@njit(cache=True)
def _sums(wr, wi, a, b):
    f = 0.0
    d = 0.0
    for j in range(wr.shape[0]):
        f += a[j] * wr[j]
        d += b[j] * wi[j]
    return f, d


@njit(cache=True)
def _sample(wr, wi, wre, wim, x0, x1, p, out, k):
    for q in range(wre.shape[0]):
        v = x0[q] + x1[q] * p
        for j in range(wr.shape[0]):
            v += wre[q, j] * wr[j] + wim[q, j] * wi[j]
        out[k, q] = v


@njit(cache=True)
def advance(wr, wi, omega, cr, ci, dyr, dyi, ws_r, ws_i, kn, a, b, f0, f1, alpha, dt, t_s, i0, i_end,
            paper, closing, sgn, k2, can_event, tol, hmin,
            wre, wim, x0, x1, out, s_i0, s_every):
    """Step the state from time t_s (s) along the grid t_i = i dt, i = i0..i_end, to the first event.

    i0 is the first grid index after t_s (passed explicitly: floor(t_s/dt) is not exact).

    On return wr, wi hold the amplitudes at grid time i_last * dt.  Returns
    (status, t_event, i_last, peak, sgn, t_armed): status EVENT_FOUND with the event time, or
    EVENT_NONE at i_end; peak is the largest unsigned event function at the grid points visited;
    sgn/t_armed report a disarmed search (sgn = -1) that became armed at t_armed (-1.0 if not).
    Samples of the quantities (wre, wim, x0, x1) go to out[k] at grid points s_i0 + k s_every.
    """
    wr0 = wr.copy()
    wi0 = wi.copy()
    tp = t_s
    f, d = _sums(wr, wi, a, b)          # exact values at t_s (amplitudes given there)
    p = np.exp(alpha * t_s)
    fp, dp = sgn * (f0 + f1 * p + f), sgn * (f1 * alpha * p + d)
    peak = -np.inf
    t_armed = -1.0
    n_out = out.shape[0]
    for i in range(i0, i_end + 1):
        t = i * dt
        if i == i0 or (i - i0) % RESYNC == 0:
            set_from_reference(wr, wi, wr0, wi0, omega, t - t_s)
            f, d = _sums(wr, wi, a, b)
        else:
            f, d = rotate_and_event(wr, wi, cr, ci, a, b)
        p = np.exp(alpha * t)
        fi = sgn * (f0 + f1 * p + f)
        di = sgn * (f1 * alpha * p + d)
        if paper:
            if fi <= 0.0 and (not closing or di < 0.0):
                if i >= s_i0 and (i - s_i0) % s_every == 0 and (i - s_i0) // s_every < n_out:
                    _sample(wr, wi, wre, wim, x0, x1, p, out, (i - s_i0) // s_every)  # pre-event state
                return EVENT_FOUND, t, i, peak, sgn, t_armed
        elif can_event and (fi <= 0.0 or not _excluded(fp, dp, fi, di, t - tp, k2)):
            bl_r = wr * cr + wi * ci      # amplitudes one step back (analytic continuation)
            bl_i = wi * cr - wr * ci
            tl = t - dt
            pl = np.exp(alpha * tl)
            fl, dl = _sums(bl_r, bl_i, a, b)
            fl, dl = sgn * (f0 + f1 * pl + fl), sgn * (f1 * alpha * pl + dl)
            tmin = _start_point(tp, fp, dp, k2, tl, dt, dyr.shape[0]) if i == i0 else tl
            tr = first_root_dyadic(bl_r, bl_i, dyr, dyi, a, b, f0, f1, alpha, sgn, k2, tl, dt, tmin,
                                   fl, dl, fi, di, ws_r, ws_i, omega, kn, tol)
            if tr >= 0.0 and sgn > 0:
                return EVENT_FOUND, tr, i, peak, sgn, t_armed
            if tr >= 0.0:  # disarmed search: f has become positive at tr; look on for f <= 0
                sgn = 1.0
                t_armed = tr
                fi, di, fl, dl = -fi, -di, -fl, -dl
                tmin = _align(tr + hmin, tl, dt, dyr.shape[0])
                if tmin < t:
                    tr2 = first_root_dyadic(bl_r, bl_i, dyr, dyi, a, b, f0, f1, alpha, sgn, k2, tl, dt, tmin,
                                            fl, dl, fi, di, ws_r, ws_i, omega, kn, tol)
                    if tr2 >= 0.0:
                        return EVENT_FOUND, tr2, i, peak, sgn, t_armed
        if i >= s_i0 and (i - s_i0) % s_every == 0:
            k = (i - s_i0) // s_every
            if k < n_out:
                _sample(wr, wi, wre, wim, x0, x1, p, out, k)
        val = sgn * fi
        if val > peak:
            peak = val
        fp, dp, tp = fi, di, t
    return EVENT_NONE, -1.0, i_end, peak, sgn, t_armed
