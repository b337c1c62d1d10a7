"""Numba kernel: explicit central differences with forward-increment Lagrange contact.

Scheme (Carpenter, Taylor & Katona 1991, forward-increment Lagrange multiplier):

    a_n       = M⁻¹ (F_n − K u_n)                      (no contact force)
    v*        = v_{n−½} + dt a_n,   u*_{n+1} = u_n + dt v*
    g*        = Δ + u*_o − u*_i                         (predicted gap, o = outer's inner
                                                        node, i = inner's outer node)
    λ_n       = −g* / (dt² (1/m_i + 1/m_o))            closes the gap exactly: g_{n+1} = 0
    v_{n+½}   = v* + dt λ_n (e_o/m_o − e_i/m_i),  u_{n+1} = u_n + dt v_{n+½}

State machine: *open*: if g* < 0 → impact (λ_n > 0, compressive). *closed*: λ_n is the
bilateral multiplier; if it would be tensile (λ_n < 0) → separation, λ_n = 0 and the
step is taken unconstrained (so g_{n+1} = g* > 0).

Energy at integer steps (exactly conserved by central differences without contact):
    E_n = ½ v_{n−½}ᵀ M v_{n+½} + ½ u_nᵀ K u_n − W_n,
    W_n = W_{n−1} + ½ (F_{n−1} + F_n)(u_n − u_{n−1})·e_0      (trapezoidal load work).
With contact, E_n changes by the trapezoidal contact work ½(λ_{n−1}+λ_n)(g_n − g_{n−1}),
which over a contact episode sums to −½ Σ λ_n g_{n−1} ≤ 0.  Per step it is monotone for
the half-step energy  H_{n+½} = ½ v_{n+½}ᵀ M v_{n+½} + ½ u_nᵀ K u_{n+1} − W_{n+½}
= E_n − ½ λ_n g_n, whose contact increment is ½ λ_n (g_{n+1} − g_{n−1}) = −½ λ_n g_{n−1} ≤ 0
(because λ_n > 0 only when g_{n+1} = 0): impacts dissipate, never create, energy.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from cylimpact import numba_cache  # noqa: F401  (cache directory keyed by the kernels' source, before any @njit)


@njit(cache=True)
def _kin_half(mass, v_old, v_new):
    s = 0.0
    for j in range(mass.size):
        s += mass[j] * v_old[j] * v_new[j]
    return 0.5 * s


@njit(cache=True)
def _strain(diag, off, u):
    """½ uᵀKu written without cancellation:
    ½ Σ_j (row sum of K)_j u_j² − ½ Σ_j K[j,j+1] (u_{j+1} − u_j)²
    (exact identity for a symmetric tridiagonal K; both sums are O(1) terms of one sign
    for this K, whereas ½ Σ diag u² and Σ off u u cancel to O(h²))."""
    n = u.size
    s = 0.0
    for j in range(n):
        rs = diag[j]
        if j > 0:
            rs += off[j - 1]
        if j < n - 1:
            rs += off[j]
        s += 0.5 * rs * u[j] * u[j]
    for j in range(n - 1):
        d = u[j + 1] - u[j]
        s -= 0.5 * off[j] * d * d
    return s


@njit(cache=True)
def _grow(a, n_used):
    b = np.empty(2 * a.size + 16)
    b[:n_used] = a[:n_used]
    return b


@njit(cache=True)
def run_kernel(diag, off, mass, load_area, p0, alpha, delta, dt, n_steps, stride,
               i_node, o_node, contact_on, in_contact0):
    """Time loop.  ``contact_on=False``: a single free (or welded) body, no constraint;
    ``i_node``/``o_node`` are then only the probed nodes.

    Returns (t, u_i, u_o, lam, contact, energy, energy_half, gap, impacts, separations) sampled every
    ``stride`` steps for n = 0 .. n_steps; displacements in m, lam in N/m, energy J/m.
    """
    n = diag.size
    n_samp = n_steps // stride + 1
    t_s = np.empty(n_samp)
    ui_s = np.empty(n_samp)
    uo_s = np.empty(n_samp)
    lam_s = np.empty(n_samp)
    con_s = np.empty(n_samp, dtype=np.bool_)
    en_s = np.empty(n_samp)
    eh_s = np.empty(n_samp)
    gap_s = np.empty(n_samp)
    imp = np.empty(64)
    sep = np.empty(64)
    n_imp = 0
    n_sep = 0

    u = np.zeros(n)
    v = np.zeros(n)  # v_{n-1/2}
    vs = np.zeros(n)
    in_contact = in_contact0 and contact_on
    if contact_on:
        cfac = dt * dt * (1.0 / mass[i_node] + 1.0 / mass[o_node])
    else:
        cfac = 1.0
    work = 0.0
    f_prev = 0.0
    u0_prev = 0.0
    lam_prev = 0.0
    last_imp = 0.0
    k_s = 0
    for step in range(n_steps + 1):
        t = step * dt
        f_load = load_area * p0 * np.exp(alpha * t)
        work += 0.5 * (f_prev + f_load) * (u[0] - u0_prev)
        # predictor: v* = v + dt M^-1 (F - K u)
        for j in range(n):
            ku = diag[j] * u[j]
            if j > 0:
                ku += off[j - 1] * u[j - 1]
            if j < n - 1:
                ku += off[j] * u[j + 1]
            fj = -ku
            if j == 0:
                fj += f_load
            vs[j] = v[j] + dt * fj / mass[j]
        lam = 0.0
        gap_now = 0.0
        if contact_on:
            gap_now = delta + u[o_node] - u[i_node]
            g_star = delta + (u[o_node] + dt * vs[o_node]) - (u[i_node] + dt * vs[i_node])
            lam_try = -g_star / cfac
            if in_contact:
                if lam_try < 0.0:
                    # separation: the constraint force would turn tensile. Interpolate
                    # λ linearly between t_{n-1} (λ_prev ≥ 0) and t_n (λ_try < 0).
                    ts = t - dt + dt * lam_prev / (lam_prev - lam_try)
                    if ts < last_imp:  # one-step episode: keep events ordered
                        ts = last_imp
                    if n_sep >= sep.size:
                        sep = _grow(sep, n_sep)
                    sep[n_sep] = ts
                    n_sep += 1
                    in_contact = False
                else:
                    lam = lam_try
            else:
                if g_star < 0.0:
                    # impact: the free prediction overlaps. Interpolate the free gap
                    # linearly between g_n (≥ 0) and g*_{n+1} (< 0).
                    ti = t + dt * gap_now / (gap_now - g_star)
                    if n_imp >= imp.size:
                        imp = _grow(imp, n_imp)
                    imp[n_imp] = ti
                    last_imp = ti
                    n_imp += 1
                    in_contact = True
                    lam = lam_try
            if lam != 0.0:
                vs[o_node] += dt * lam / mass[o_node]
                vs[i_node] -= dt * lam / mass[i_node]
        if step % stride == 0:
            t_s[k_s] = t
            ui_s[k_s] = u[i_node]
            uo_s[k_s] = u[o_node]
            lam_s[k_s] = lam
            con_s[k_s] = in_contact
            en_s[k_s] = _kin_half(mass, v, vs) + _strain(diag, off, u) - work
            # half-step energy H_{n+1/2} = E_n - ½ λ_n g_n (differs only at impact steps)
            eh_s[k_s] = en_s[k_s] - 0.5 * lam * gap_now
            gap_s[k_s] = gap_now
            k_s += 1
        u0_prev = u[0]
        f_prev = f_load
        lam_prev = lam
        for j in range(n):
            v[j] = vs[j]
            u[j] += dt * v[j]
    return (t_s[:k_s], ui_s[:k_s], uo_s[:k_s], lam_s[:k_s], con_s[:k_s], en_s[:k_s],
            eh_s[:k_s], gap_s[:k_s], imp[:n_imp].copy(), sep[:n_sep].copy())
