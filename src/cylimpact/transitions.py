"""State changes at impacts and separations, and the energy of a state.

The whole field (u, v) over a1..b2 is projected onto the new state's basis after subtracting
the new quasi-static part (physics notes §5); all inner products are fixed matrices and vectors
from the eigen-table, so an event costs O(N^2).
"""

from __future__ import annotations

import numpy as np

from .lame import contact_pressure_coefficients
from .modal_model import ModalModel, State


def impact(model: ModalModel, q, qd, P):
    """(q, qdot) of the separated state (inner then outer modes) -> total-cylinder (q, qdot)."""
    N = model.eig.inner.n_modes
    T = model.eig.total
    p1, p1dot = model.p0 * P, model.p0 * model.alpha * P
    dq = T.proj["phi"] - T.proj["psi_p"]
    qT = model.P_IT @ q[:N] + model.P_OT @ q[N:] + p1 * dq - model.delta * T.proj["psi_d"]
    qdT = model.P_IT @ qd[:N] + model.P_OT @ qd[N:] + p1dot * dq
    return qT, qdT


def separation(model: ModalModel, qT, qdT, P):
    """Total-cylinder (q, qdot) -> separated (q, qdot), inner modes then outer modes."""
    I, O = model.eig.inner, model.eig.outer
    p1, p1dot = model.p0 * P, model.p0 * model.alpha * P
    dI = I.proj["psi_p"] - I.proj["phi"]
    qI = model.P_IT.T @ qT + p1 * dI + model.delta * I.proj["psi_d"]
    qdI = model.P_IT.T @ qdT + p1dot * dI
    qO = model.P_OT.T @ qT + p1 * O.proj["psi_p"] + model.delta * O.proj["psi_d"]
    qdO = model.P_OT.T @ qdT + p1dot * O.proj["psi_p"]
    return np.concatenate([qI, qO]), np.concatenate([qdI, qdO])


def energy(model: ModalModel, st: State, q, qd, P) -> float:
    """Kinetic + strain - work of p1 (J/m) for a step load (alpha = 0); NaN otherwise.

    T + V - W = Pi(u_s) + (rho/2) sum (qdot^2 + omega^2 q^2), with the static potential
    Pi = -pi a1 p1 u_s(a1) separated and -pi a1 p1 u_s(a1) - pi b1 p2s Delta in contact.
    """
    if model.alpha != 0.0:
        return float("nan")
    geo, mat = model.eig.geometry, model.eig.material
    p1 = model.p0 * P
    u_a1 = st.a1_u[0] * p1 + st.a1_u[1]
    pi_static = -np.pi * geo.a1 * p1 * u_a1
    if st.name == "contact":
        kp, kd = contact_pressure_coefficients(geo, mat)
        pi_static -= np.pi * geo.b1 * (kp * p1 + kd * model.delta) * model.delta
    return float(pi_static + 0.5 * mat.rho * np.sum(qd * qd + (st.omega * q) ** 2))
