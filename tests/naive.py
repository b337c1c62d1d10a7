"""Slow, obviously correct reference implementations used by the tests."""

from __future__ import annotations

import numpy as np
from scipy import special


def gauss_legendre_nodes(r0, r1, n_panels, order):
    """Composite Gauss-Legendre nodes and weights on [r0, r1]."""
    x, w = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(r0, r1, n_panels + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    nodes = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    weights = (half[:, None] * w[None, :]).ravel()
    return nodes, weights


def determinant(k, a, b, beta):
    """Frequency determinant M_J(a) M_Y(b) - M_J(b) M_Y(a), scaled to ~sin(k(b-a)), via jv/yv."""
    def M(z, r):
        f0, f1 = (special.jv, special.jv) if z == "J" else (special.yv, special.yv)
        return k * f0(0, k * r) - beta * f1(1, k * r) / r
    D = M("J", a) * M("Y", b) - M("J", b) * M("Y", a)
    return D * np.pi * np.sqrt(a * b) / (2 * k)


def mode_shape_unnormalised(k, a, r, beta):
    """eps1(k r) = M_Y(k,a) J1(kr) - M_J(k,a) Y1(kr), shape (len(k), len(r)), via jv/yv."""
    k = np.asarray(k)[:, None]
    MJ = k * special.jv(0, k * a) - beta * special.jv(1, k * a) / a
    MY = k * special.yv(0, k * a) - beta * special.yv(1, k * a) / a
    return MY * special.jv(1, k * r[None, :]) - MJ * special.yv(1, k * r[None, :])


def quad_inner_product(f, g, r, w):
    """2 pi int f g r dr with rows of f and g sampled at nodes r (weights w)."""
    return 2 * np.pi * (f * (w * r)[None, :]) @ g.T


def lame_u(A, B, r):
    return A * r + B / r


def lame_sigma(A, B, r, lam, mu):
    """sigma_r from the definition (lam + 2 mu) u' + lam u / r."""
    du = A - B / r**2
    return (lam + 2 * mu) * du + lam * lame_u(A, B, r) / r


def first_root_dense(f, t0, t1, samples=200_001):
    """First t in (t0, t1] with f(t) <= 0 by dense sampling plus brentq, or None.

    f is a vectorised function of time; a zero narrower than (t1 - t0) / samples can be missed,
    so callers build cases whose dips are wider than that."""
    from scipy.optimize import brentq

    t = np.linspace(t0, t1, samples)
    v = f(t)
    hit = np.nonzero(v[1:] <= 0.0)[0]
    if hit.size == 0:
        return None
    k = hit[0] + 1
    if v[k] == 0.0:
        return t[k]
    return brentq(f, t[k - 1], t[k], xtol=1e-16, rtol=4 * np.finfo(float).eps)
