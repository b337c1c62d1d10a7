"""Eigen-tables: wave numbers, modes, interface values and projection matrices (stage 1).

One table per cylinder ('inner' a1..b1, 'outer' b1..b2, 'total' a1..b2) with N modes each;
the total table also holds the cross-projection matrices used at every impact and separation.
Projections of the unit quasi-static fields (lame.unit_fields) are over the table's own domain,
using the pieces of the field that lie on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cylimpact.model.lame import unit_fields
from cylimpact.model.material import CYLINDERS, Geometry, Material
from cylimpact.model.modes import mode_shapes, mode_values, normalisation, wavenumbers
from cylimpact.model.projections import lame_onto_modes, modes_onto_modes

UNITS = {
    "wavenumber": "1/m", "frequency_hz": "Hz", "norm_constant": "1",
    "U_a": "1/m", "U_b": "1/m", "U_b1": "1/m", "sigma_b1": "Pa/m",
    "proj_phi": "m^2/Pa", "proj_psi_p": "m^2/Pa", "proj_psi_d": "m",
    "cross_inner_to_total": "1", "cross_outer_to_total": "1",
}


@dataclass
class CylinderTable:
    """Modes of one cylinder; arrays of length N unless stated."""

    name: str
    a: float
    b: float
    wavenumber: np.ndarray
    frequency_hz: np.ndarray
    norm_constant: np.ndarray
    U_a: np.ndarray
    U_b: np.ndarray
    U_b1: np.ndarray
    sigma_b1: np.ndarray
    proj: dict = field(default_factory=dict)  # 'phi', 'psi_p', 'psi_d' -> (N,)

    @property
    def n_modes(self) -> int:
        return len(self.wavenumber)


@dataclass
class EigenSet:
    """The three tables of one geometry and the cross projections P[total j, inner/outer i]."""

    geometry: Geometry
    material: Material
    inner: CylinderTable
    outer: CylinderTable
    total: CylinderTable
    cross_inner_to_total: np.ndarray
    cross_outer_to_total: np.ndarray

    def table(self, name: str) -> CylinderTable:
        return getattr(self, name)


def _cylinder_table(name, geo: Geometry, mat: Material, n_modes: int) -> CylinderTable:
    a, b = geo.cylinder(name)
    k = wavenumbers(a, b, n_modes, mat)
    A = normalisation(k, a, b, mat)
    (Ua, _), (Ub, _), (U1, S1) = (mode_values(k, A, a, r, mat) for r in (a, b, geo.b1))
    if name != "total":  # b1 is a free face: the traction vanishes by the frequency equation
        S1 = np.zeros_like(S1)
    return CylinderTable(name, a, b, k, k * mat.wave_speed / (2 * np.pi), A, Ua, Ub, U1, S1)


def _field_projection(coef, tab: CylinderTable, geo: Geometry, mat: Material) -> np.ndarray:
    """<unit field with coefficients [Ai, Bi, Ao, Bo], modes of tab> over tab's domain."""
    zero = np.zeros_like(tab.wavenumber)
    k = tab.wavenumber
    inner_piece = lambda: lame_onto_modes(coef[0], coef[1], geo.a1, geo.b1, k, tab.U_a, zero, tab.U_b1, tab.sigma_b1, mat)
    outer_piece = lambda: lame_onto_modes(coef[2], coef[3], geo.b1, geo.b2, k, tab.U_b1, tab.sigma_b1, tab.U_b, zero, mat)
    if tab.name == "inner":
        return inner_piece()
    if tab.name == "outer":
        return outer_piece()
    return inner_piece() + outer_piece()


NEAR_DEGENERATE = 0.1  # 1/m: pairs closer than this are integrated instead of using Green's identity


def _cross(sub: CylinderTable, tot: CylinderTable, geo: Geometry, mat: Material) -> np.ndarray:
    """P[j, i] = <U_i of sub, V_j of total> over sub's domain.

    Green's identity (projections.modes_onto_modes) except for near-degenerate pairs: there it is a
    ratio of two small numbers whose relative error is ~1e-12 / |k - l| even with exact arithmetic
    at the double-precision roots, so those entries are integrated by Gauss-Legendre quadrature
    (well conditioned: error ~1e-15 against a 40-digit recomputation)."""
    zs, zt = np.zeros_like(sub.wavenumber), np.zeros_like(tot.wavenumber)
    if sub.name == "inner":  # r0 = a1 (both free), r1 = b1
        args = (sub.U_a, zs, sub.U_b, zs, tot.U_a, zt, tot.U_b1, tot.sigma_b1)
    else:  # r0 = b1, r1 = b2 (both free)
        args = (sub.U_a, zs, sub.U_b, zs, tot.U_b1, tot.sigma_b1, tot.U_b, zt)
    P = modes_onto_modes(sub.wavenumber, tot.wavenumber, sub.a, sub.b, *args, mat)
    jj, ii = np.nonzero(np.abs(sub.wavenumber[None, :] - tot.wavenumber[:, None]) < NEAR_DEGENERATE)
    if ii.size:
        P[jj, ii] = _quadrature_pairs(sub, tot, ii, jj, mat)
    return P


def _quadrature_pairs(sub: CylinderTable, tot: CylinderTable, ii, jj, mat: Material, chunk=64) -> np.ndarray:
    """<U_i, V_j> over sub's domain for the listed pairs, by composite Gauss-Legendre quadrature
    (16 nodes per half wave of the fastest mode involved), in chunks of pairs to bound memory."""
    k_max = max(sub.wavenumber[ii].max(), tot.wavenumber[jj].max())
    n_panels = int(np.ceil(k_max * (sub.b - sub.a) / np.pi)) + 8
    x, w = np.polynomial.legendre.leggauss(16)
    edges = np.linspace(sub.a, sub.b, n_panels + 1)
    half, mid = 0.5 * np.diff(edges), 0.5 * (edges[1:] + edges[:-1])
    r = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    wr = (half[:, None] * w[None, :]).ravel() * r * 2.0 * np.pi
    out = np.empty(ii.size)
    for c in range(0, ii.size, chunk):
        i, j = ii[c:c + chunk], jj[c:c + chunk]
        U = mode_shapes(sub.wavenumber[i], sub.norm_constant[i], sub.a, r, mat)
        V = mode_shapes(tot.wavenumber[j], tot.norm_constant[j], tot.a, r, mat)
        out[c:c + chunk] = (U * V) @ wr
    return out


def build_eigen_set(geo: Geometry, n_modes: int, mat: Material | None = None) -> EigenSet:
    """Compute the three tables and the cross projections for one geometry and N."""
    mat = mat or Material()
    tabs = {name: _cylinder_table(name, geo, mat, n_modes) for name in CYLINDERS}
    fields = unit_fields(geo, mat)
    for tab in tabs.values():
        tab.proj = {fname: _field_projection(coef, tab, geo, mat) for fname, coef in fields.items()}
    return EigenSet(geo, mat, tabs["inner"], tabs["outer"], tabs["total"],
                    _cross(tabs["inner"], tabs["total"], geo, mat),
                    _cross(tabs["outer"], tabs["total"], geo, mat))
