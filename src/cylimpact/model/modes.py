"""Radial eigenmodes of a traction-free hollow cylinder a <= r <= b (plane strain).

U(r) = A [M_Y(k,a) J1(kr) - M_J(k,a) Y1(kr)],  M_Z(k,r) = k Z0(kr) - beta Z1(kr)/r,
so that sigma_r(Z1(k .))(r) = (lam + 2 mu) M_Z(k, r).  The frequency equation
M_J(k,a) M_Y(k,b) - M_J(k,b) M_Y(k,a) = 0 is solved through its phase form:
with M_J + i M_Y = R e^{i theta}, the determinant equals R_a R_b sin(theta_b - theta_a),
and theta(k,r) = k r + arg(k h0e(kr) - beta h1e(kr)/r) (scaled Hankel functions), which is
continuous in k.  Phi(k) = theta_b - theta_a starts at Phi(0+) = 0, dips below zero
(the determinant is negative at small k for every a < b) and then increases: root m solves
Phi = (m - 1) pi.  Because Phi - k (b - a) stays within (-pi, pi), root m is bracketed in
((m-2) pi/(b-a), (m+1) pi/(b-a)) and none can be missed or duplicated.  Normalisation: 2 pi int_a^b U^2 r dr = 1 (U in 1/m).
"""

from __future__ import annotations

import numpy as np
from scipy import special

from cylimpact.model.material import Material


def m_function(kind: str, k, r, beta):
    """M_J (kind='J') or M_Y (kind='Y') at wave number k (1/m), radius r (m); units 1/m."""
    x = k * r
    if kind == "J":
        return k * special.j0(x) - beta * special.j1(x) / r
    return k * special.y0(x) - beta * special.y1(x) / r


def phase(k, r, beta):
    """Continuous phase theta(k, r) of M_J + i M_Y (rad)."""
    x = k * r
    h = k * special.hankel1e(0, x) - beta * special.hankel1e(1, x) / r
    return x + np.angle(h)


def phase_difference(k, a, b, beta):
    """Phi(k) = theta(k,b) - theta(k,a) (rad); its roots of sin are the eigenvalues."""
    return phase(k, b, beta) - phase(k, a, beta)


def wavenumbers(a: float, b: float, n_modes: int, mat: Material, iterations: int = 64) -> np.ndarray:
    """First n_modes wave numbers k_m (1/m, ascending) by vectorised bisection on Phi = m pi."""
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1, got {n_modes}")
    m = np.arange(1, n_modes + 1, dtype=float)
    step = np.pi / (b - a)
    lo = np.maximum((m - 2.0) * step, _phase_minimum(a, b, mat))
    hi = (m + 1.0) * step
    target = (m - 1.0) * np.pi
    f_lo = phase_difference(lo, a, b, mat.beta) - target
    f_hi = phase_difference(hi, a, b, mat.beta) - target
    if np.any(f_lo >= 0) or np.any(f_hi <= 0):
        bad = int(np.flatnonzero((f_lo >= 0) | (f_hi <= 0))[0]) + 1
        raise ArithmeticError(f"root {bad} of cylinder ({a}, {b}) not bracketed: phase not monotone?")
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        below = phase_difference(mid, a, b, mat.beta) < target
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
        if np.all(hi - lo <= 2e-16 * hi):
            break
    return 0.5 * (lo + hi)


def _phase_minimum(a, b, mat: Material) -> float:
    """Wave number (1/m) of the minimum of the initial dip of Phi, below the first root.

    A linear scan over (0, 1.5 pi/(b - a)] finds the dip of a thick cylinder.  A thin ring
    (b - a << a) has its first (breathing) root at k ~ 1/a, far below pi/(b - a): when the scan
    misses the dip (Phi >= 0 at its minimum), a log-spaced scan down to 1e-6 pi/(b - a) finds it."""
    k = np.linspace(1e-3, 1.5, 1501) * np.pi / (b - a)
    phi = phase_difference(k, a, b, mat.beta)
    if phi.min() < 0.0:
        return float(k[np.argmin(phi)])
    k = np.geomspace(1e-6, 1.5, 6001) * np.pi / (b - a)
    phi = phase_difference(k, a, b, mat.beta)
    if phi.min() >= 0.0:
        raise ArithmeticError(f"cylinder ({a}, {b}): no dip of the frequency equation's phase found")
    return float(k[np.argmin(phi)])


def _eps1(k, r, ca, cb):
    """eps1(k r) = ca J1(kr) - cb Y1(kr) and its derivative w.r.t. its argument x = k r."""
    x = k * r
    j0, j1, y0, y1 = special.j0(x), special.j1(x), special.y0(x), special.y1(x)
    z = ca * j1 - cb * y1
    dz = ca * (j0 - j1 / x) - cb * (y0 - y1 / x)
    return z, dz


def normalisation(k, a, b, mat: Material):
    """A_m such that 2 pi int_a^b U_m^2 r dr = 1, by Lommel's integral (closed form)."""
    ca, cb = m_function("Y", k, a, mat.beta), m_function("J", k, a, mat.beta)

    def lommel(r):
        z, dz = _eps1(k, r, ca, cb)
        return 0.5 * r * r * (dz * dz + (1.0 - 1.0 / (k * r) ** 2) * z * z)

    integral = lommel(b) - lommel(a)
    A = 1.0 / np.sqrt(2.0 * np.pi * integral)
    # sign convention: U_m(a) > 0
    ua, _ = _eps1(k, a, ca, cb)
    return A * np.sign(ua)


def mode_values(k, A, a, r, mat: Material):
    """(U_m(r) in 1/m, sigma_r(U_m)(r) in Pa/m) for modes (k, A) of a cylinder with inner radius a.

    k, A: arrays of shape (M,); r: scalar or array of shape (R,) -> results of shape (M,) or (M, R).
    """
    k = np.asarray(k, float)[:, None]
    A = np.asarray(A, float)[:, None]
    r = np.atleast_1d(np.asarray(r, float))[None, :]
    ca, cb = m_function("Y", k, a, mat.beta), m_function("J", k, a, mat.beta)
    U = A * (ca * special.j1(k * r) - cb * special.y1(k * r))
    S = A * mat.modulus * (ca * m_function("J", k, r, mat.beta) - cb * m_function("Y", k, r, mat.beta))
    return (U[:, 0], S[:, 0]) if U.shape[1] == 1 else (U, S)



def mode_shapes(k, A, a, r, mat: Material):
    """U_m(r) (1/m) of modes (k, A) at radii r, shape (len(k), len(r)); displacement only."""
    k = np.asarray(k, float)[:, None]
    ca, cb = m_function("Y", k, a, mat.beta), m_function("J", k, a, mat.beta)
    x = k * np.asarray(r, float)[None, :]
    return np.asarray(A, float)[:, None] * (ca * special.j1(x) - cb * special.y1(x))
