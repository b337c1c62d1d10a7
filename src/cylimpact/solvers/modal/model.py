"""The modal model of the two-cylinder system: states, interface functionals and projections.

Separated state: inner modes (N) then outer modes (N); contact state: total modes (N).
Outputs are scaled as in the paper: Ue = u 1e12/p0, P2e = p2/p0, Delta_e = Delta 1e12/p0.
Every functional is X(t) = X0 + X1 P(t) + sum_j W_j q_j(t), P = p1/p0 = exp(alpha t); the
particular (forced) part of q is C_j P(t) and is folded into X1 (kernel.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cylimpact.model.case import SCALE
from cylimpact.model.eigen_table import EigenSet
from cylimpact.model.lame import contact_pressure_coefficients, lame_displacement, unit_fields



@dataclass
class State:
    """One state (separated or contact) of the system with M oscillators."""

    name: str
    omega: np.ndarray          # rad/s, (M,)
    particular: np.ndarray     # q_p = particular * P(t), m^2, (M,)
    W: np.ndarray              # (4, M): rows f (event), Ue1, Ue2, P2e per unit q (scaled)
    X0: np.ndarray             # (4,): constant parts
    X1: np.ndarray             # (4,): parts proportional to P(t) (without the particular part)
    a1_u: tuple                # (coefficient of p0*P, constant) of u(a1) in m (for the energy)

    @property
    def X1_eff(self) -> np.ndarray:
        return self.X1 + self.W @ self.particular


@dataclass
class ModalModel:
    """Everything the solver needs for one geometry, N, clearance and load."""

    eig: EigenSet
    p0: float
    alpha: float
    delta: float               # clearance (m)
    separated: State
    contact: State
    P_IT: np.ndarray
    P_OT: np.ndarray

    @property
    def n_modes(self) -> int:
        return self.eig.total.n_modes


def _particular(omega, proj, p0, alpha):
    """Forced response coefficient of q'' + w^2 q = -alpha^2 p0 P proj (m^2)."""
    return -alpha**2 * p0 * proj / (omega**2 + alpha**2)


def build_model(eig: EigenSet, delta_e: float, p0: float = 1e6, alpha: float = 0.0) -> ModalModel:
    """Assemble both states for clearance delta_e (m^3/N), load amplitude p0 (Pa), exponent alpha (1/s)."""
    if not np.isfinite(delta_e) or delta_e < 0:
        raise ValueError(f"delta_e = {delta_e!r} must be a finite number >= 0 (m^3/N)")
    if not np.isfinite(p0) or p0 <= 0:
        raise ValueError(f"p0 = {p0!r} must be a finite number > 0 (Pa)")
    geo, mat = eig.geometry, eig.material
    C = mat.wave_speed
    s = SCALE / p0
    delta = delta_e * p0 / SCALE
    f = unit_fields(geo, mat)
    kp, kd = contact_pressure_coefficients(geo, mat)
    u = lambda coef, o, r: lame_displacement(coef[o], coef[o + 1], r)
    I, O, T = eig.inner, eig.outer, eig.total

    om_s = np.concatenate([I.wavenumber, O.wavenumber]) * C
    part_s = np.concatenate([_particular(I.wavenumber * C, I.proj["phi"], p0, alpha), np.zeros(O.n_modes)])
    e1 = np.concatenate([I.U_b, np.zeros(O.n_modes)]) * s
    e2 = np.concatenate([np.zeros(I.n_modes), O.U_a]) * s
    Wsep = np.vstack([e2 - e1, e1, e2, np.zeros_like(e1)])
    ue1_p = u(f["phi"], 0, geo.b1) * p0 * s
    X0s = np.array([delta_e, 0.0, 0.0, 0.0])
    X1s = np.array([-ue1_p, ue1_p, 0.0, 0.0])
    sep = State("separated", om_s, part_s, Wsep, X0s, X1s, (u(f["phi"], 0, geo.a1), 0.0))

    om_c = T.wavenumber * C
    part_c = _particular(om_c, T.proj["psi_p"], p0, alpha)
    t1 = T.U_b1 * s
    p2w = -T.sigma_b1 / p0
    Wcon = np.vstack([p2w, t1, t1, p2w])
    ue1 = (u(f["psi_p"], 0, geo.b1) * p0 * s, u(f["psi_d"], 0, geo.b1) * delta * s)
    ue2 = (u(f["psi_p"], 2, geo.b1) * p0 * s, u(f["psi_d"], 2, geo.b1) * delta * s)
    X0c = np.array([kd * delta / p0, ue1[1], ue2[1], kd * delta / p0])
    X1c = np.array([kp, ue1[0], ue2[0], kp])
    con = State("contact", om_c, part_c, Wcon, X0c, X1c,
                (u(f["psi_p"], 0, geo.a1), u(f["psi_d"], 0, geo.a1) * delta))
    return ModalModel(eig, p0, alpha, delta, sep, con, eig.cross_inner_to_total, eig.cross_outer_to_total)
