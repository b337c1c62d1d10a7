"""Inner products <f, g> = 2 pi int f g r dr without quadrature (Green's identity).

For L f = f'' + f'/r - f/r^2 and f' = (sigma(f) - lam f/r)/(lam + 2 mu):
  (k^2 - l^2) int_a^b f g r dr = [r (f sigma(g) - g sigma(f))]_a^b / (lam + 2 mu)
when L f = -k^2 f and L g = -l^2 g (l = 0 for a Lamé field).  All functions here take the
boundary values (U in 1/m or m, sigma in Pa/m or Pa) and return the inner product.
"""

from __future__ import annotations

import numpy as np

from cylimpact.model.lame import lame_displacement, lame_stress
from cylimpact.model.material import Material


def lame_onto_modes(A, B, r0, r1, k, U0, S0, U1, S1, mat: Material):
    """<Lamé field (A, B), modes> over r0..r1 (m^2 per mode if U in 1/m and u in m).

    k: mode wave numbers (1/m); U0, S0 / U1, S1: mode values and tractions at r0 / r1.
    """
    u0, u1 = lame_displacement(A, B, r0), lame_displacement(A, B, r1)
    s0, s1 = lame_stress(A, B, r0, mat), lame_stress(A, B, r1, mat)
    bracket = r1 * (U1 * s1 - u1 * S1) - r0 * (U0 * s0 - u0 * S0)
    return 2.0 * np.pi * bracket / (k * k * mat.modulus)


def modes_onto_modes(k, l, r0, r1, Uk0, Sk0, Uk1, Sk1, Vl0, Sl0, Vl1, Sl1, mat: Material):
    """Matrix P[j, i] = <U_i, V_j> over r0..r1 for modes U_i (wave numbers k) and V_j (l).

    Arguments ending 0/1 are values at r0/r1 (U, V in 1/m; S = sigma in Pa/m), shape (len(k),)
    for the U family and (len(l),) for the V family.  Rows follow V, columns follow U.
    Breaks down only for k_i == l_j exactly (then the two modes coincide on r0..r1).
    """
    def bracket(r, Uk, Sk, Vl, Sl):
        return r * (Uk[None, :] * Sl[:, None] - Vl[:, None] * Sk[None, :])

    num = bracket(r1, Uk1, Sk1, Vl1, Sl1) - bracket(r0, Uk0, Sk0, Vl0, Sl0)
    den = (k[None, :] - l[:, None]) * (k[None, :] + l[:, None]) * mat.modulus
    return 2.0 * np.pi * num / den
