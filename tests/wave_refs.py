"""Independent references and small drivers for the wave-solver tests.

Closed forms are written out here (Lamé fields, static contact pressure, frequency equation via
tests/naive.py); nothing is taken from cylimpact.model.  The drivers only step the solver under
test (cylimpact.solvers.wave.sim.WaveSim) and read its raw state.
"""

from __future__ import annotations

import numpy as np

from cylimpact.solvers.wave.spectrum import eigenvalue_near, one_step_operator  # noqa: F401  (used by the tests)
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.optimize import brentq

from naive import determinant

LAM = MU = 80e9
C = 5000.0
M = LAM + 2 * MU
RHO = M / C**2
Z = RHO * C
BETA_MODES = 2 * MU / M          # traction factor of the Bessel modes
P0 = 1e6
SCALE = 1e12
MAIN = (0.2, 0.4, 0.6)


def lame_AB(a, b, p_in, p_out):
    """u = A r + B/r of a cylinder (a, b) under pressures p_in, p_out (Pa)."""
    d = b * b - a * a
    return (a * a * p_in - b * b * p_out) / (2 * (LAM + MU) * d), a * a * b * b * (p_in - p_out) / (2 * MU * d)


def lame_u(a, b, p_in, p_out, r):
    A, B = lame_AB(a, b, p_in, p_out)
    return A * r + B / r


def static_contact(a1, b1, b2, delta, p1=P0):
    """(p2s, static energy K + S - W in J/m) of the welded pair with clearance delta (m).

    p2s from u_in(b1) - u_out(b1) = delta with both Lamé fields; the strain energy of the static
    state is half the work of its boundary tractions (Clapeyron), the load work is p1 2 pi a1 u(a1)."""
    def gap(p2):
        return lame_u(a1, b1, p1, p2, b1) - lame_u(b1, b2, p2, 0.0, b1) - delta
    p2 = brentq(gap, -10 * p1, 10 * p1, xtol=1e-9)
    ua1 = lame_u(a1, b1, p1, p2, a1)
    work = p1 * 2 * np.pi * a1 * ua1
    strain = 0.5 * (work - p2 * 2 * np.pi * b1 * delta)
    return p2, strain - work


def first_frequency(a, b):
    """First root of the traction-free frequency equation of cylinder (a, b), in Hz."""
    k = np.linspace(1e-3, 1.5 * np.pi / (b - a), 4000)
    d = determinant(k, a, b, BETA_MODES)
    i = np.flatnonzero(np.sign(d[1:]) != np.sign(d[:-1]))[0]
    return brentq(lambda x: determinant(x, a, b, BETA_MODES), k[i], k[i + 1], xtol=1e-14) * C / (2 * np.pi)


def face_trace(sim, t_end, sample_dt):
    """Raw (unfiltered) u_in(b1), u_out(b1) in scaled units every sample_dt (a multiple of dt)."""
    k = int(round(sample_dt / sim.dt))
    assert abs(k * sim.dt - sample_dt) < 1e-9 * sample_dt
    n = int(round(t_end / sample_dt))
    out = np.zeros((n + 1, 2))
    for i in range(n + 1):
        sim.advance(i * k)
        out[i] = sim.interface_displacements()
    return out * SCALE / sim.case.p0
