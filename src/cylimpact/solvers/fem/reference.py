"""Independent reference solver: radial finite elements + explicit central differences.

Shares no numerics with the modal (eigenfunction) solver: no Bessel functions, no
projections.  Each cylinder is meshed with two-node linear elements in ``r``
(:mod:`cylimpact.fem_mesh`), masses are row-sum lumped, time stepping is explicit central
differences at ``dt = cfl · 2/ω_max``, and the unilateral contact between the inner
cylinder's outer node (r = b1) and the outer cylinder's inner node (r = a2 = b1) is
enforced with forward-increment Lagrange multipliers (:mod:`cylimpact.fem_contact`).

Geometry uses ``a2 = b1``; the clearance enters only the gap
``g = Δ + u_out(b1) − u_in(b1)``.  Outputs are scaled as in the paper:
``Ue = u·1e12/p0``, ``P2e = p2/p0``, ``Δe = Δ·1e12/p0`` so results do not depend on p0.

Public API::

    simulate_fem(a1, b1, b2, delta_e, t_end, n_elem_inner, n_elem_outer=None, cfl=0.9,
                 alpha=0.0, sample_dt=None, start_in_contact=None, *, p0=1e6)
    simulate_fem_welded(a1, b1, b2, t_end, n_elem_inner, n_elem_outer=None, ...)
    simulate_fem_single(a, b, t_end, n_elem, ...)
    fem_natural_frequencies(a, b, n_elem, n_modes=3)
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from cylimpact.solvers.fem.contact import run_kernel
from cylimpact.solvers.fem.mesh import (
    Body,
    assemble,
    fem_natural_frequencies,
    omega_max,
    stack,
    uniform_nodes,
)

__all__ = [
    "FEMResult",
    "simulate_fem",
    "simulate_fem_welded",
    "simulate_fem_single",
    "fem_natural_frequencies",
    "default_n_elem_outer",
]

SCALE = 1e12  # Ue = u·1e12/p0, Δe = Δ·1e12/p0


@dataclass
class FEMResult:
    """Sampled output of a reference FE run (scaled unless stated)."""

    t: np.ndarray  # s
    Ue1: np.ndarray  # scaled u of the inner cylinder at r = b1
    Ue2: np.ndarray  # scaled u of the outer cylinder at r = a2 (= b1)
    P2e: np.ndarray  # scaled contact pressure p2/p0 (>= 0)
    contact: np.ndarray  # bool, constraint active after the step taken at t
    impact_times: np.ndarray  # s, linearly interpolated free gap crossing inside the step
    separation_times: np.ndarray  # s, linearly interpolated zero of the contact force
    energy: np.ndarray  # J/m at p0: E_n = ½v_{n−½}ᵀMv_{n+½} + ½u_nᵀKu_n − W_n (trapezoidal work of p1)
    energy_half: np.ndarray  # J/m: H_{n+½} = E_n − ½λ_n g_n, non-increasing at contact steps
    dt: float  # s, time step used
    gap_e: np.ndarray  # scaled gap (Δ + u_out − u_in)·1e12/p0
    p0: float  # Pa, load amplitude used internally (energy ∝ p0²)
    n_steps: int
    stride: int  # samples are every `stride` steps
    params: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return asdict(self)

    def __getitem__(self, key):  # dict-like access for callers that expect a mapping
        return getattr(self, key)


def default_n_elem_outer(a1: float, b1: float, b2: float, n_elem_inner: int) -> int:
    """Outer element count giving (nearly) the same element size as the inner mesh."""
    return max(1, int(round(n_elem_inner * (b2 - b1) / (b1 - a1))))


def _bodies(a1, b1, b2, n_in, n_out):
    inner = assemble(uniform_nodes(a1, b1, n_in))
    outer = assemble(uniform_nodes(b1, b2, n_out))
    nodes_w = np.concatenate([inner.nodes, outer.nodes[1:]])
    welded = assemble(nodes_w)
    return inner, outer, welded


def _choose_dt(bodies: list[Body], cfl: float, t_end: float, sample_dt: float | None):
    """dt = cfl · 2/ω_max (min over the given systems), then shrunk so that t_end (or
    sample_dt, if given) is an integer number of steps."""
    if not 0.0 < cfl <= 1.0:
        raise ValueError("cfl must be in (0, 1]")
    if not t_end > 0:
        raise ValueError("t_end must be > 0")
    w = max(omega_max(b) for b in bodies)
    dt0 = cfl * 2.0 / w
    if sample_dt is not None:
        if not sample_dt > 0:
            raise ValueError("sample_dt must be > 0")
        stride = max(1, math.ceil(sample_dt / dt0 - 1e-9))
        dt = sample_dt / stride
        n_steps = math.ceil(t_end / dt - 1e-9)
    else:
        stride = 1
        n_steps = max(1, math.ceil(t_end / dt0 - 1e-9))
        dt = t_end / n_steps
    return dt, n_steps, stride, w


def simulate_fem(a1, b1, b2, delta_e, t_end, n_elem_inner, n_elem_outer=None, cfl=0.9,
                 alpha=0.0, sample_dt=None, start_in_contact=None, *, p0=1e6) -> FEMResult:
    """Two cylinders with clearance ``Δ = delta_e·p0/1e12`` and unilateral contact.

    ``alpha`` [1/s]: load ``p1 = p0·exp(alpha·t)·H(t)`` on r = a1 (negative = decaying).
    ``start_in_contact`` (default: ``delta_e == 0``): start with the constraint active
    (welded) until the constraint force would turn tensile.
    """
    if delta_e < 0:
        raise ValueError("delta_e must be >= 0 (interference fits are not modelled)")
    if not (0 < a1 < b1 < b2):
        raise ValueError("need 0 < a1 < b1 < b2")
    if n_elem_outer is None:
        n_elem_outer = default_n_elem_outer(a1, b1, b2, n_elem_inner)
    if start_in_contact is None:
        start_in_contact = delta_e == 0
    if start_in_contact and delta_e != 0:
        raise ValueError("start_in_contact=True requires delta_e == 0")
    inner, outer, welded = _bodies(a1, b1, b2, n_elem_inner, n_elem_outer)
    sysb = stack(inner, outer)
    dt, n_steps, stride, w = _choose_dt([inner, outer, welded], cfl, t_end, sample_dt)
    delta = delta_e * p0 / SCALE
    i_node = inner.nodes.size - 1
    o_node = i_node + 1
    t, ui, uo, lam, con, en, eh, gap, imp, sep = run_kernel(
        sysb.diag, sysb.off, sysb.mass, 2.0 * np.pi * a1, float(p0), float(alpha),
        float(delta), float(dt), int(n_steps), int(stride), int(i_node), int(o_node),
        True, bool(start_in_contact))
    s = SCALE / p0
    return FEMResult(
        t=t, Ue1=ui * s, Ue2=uo * s, P2e=lam / (2.0 * np.pi * b1) / p0, contact=con,
        impact_times=imp, separation_times=sep, energy=en, energy_half=eh, dt=dt, gap_e=gap * s, p0=p0,
        n_steps=n_steps, stride=stride,
        params=dict(a1=a1, b1=b1, b2=b2, delta_e=delta_e, t_end=t_end,
                    n_elem_inner=n_elem_inner, n_elem_outer=n_elem_outer, cfl=cfl,
                    alpha=alpha, sample_dt=sample_dt,
                    start_in_contact=bool(start_in_contact), omega_max=w,
                    cfl_effective=dt * w / 2.0,
                    element="linear", mass="row-sum lumped"),
    )


def simulate_fem_welded(a1, b1, b2, t_end, n_elem_inner, n_elem_outer=None, cfl=0.9,
                        alpha=0.0, sample_dt=None, *, p0=1e6) -> FEMResult:
    """One welded cylinder a1..b2 on exactly the merged mesh (and the same dt) that
    :func:`simulate_fem` uses; ``Ue1 = Ue2`` is the displacement at r = b1, no contact."""
    if n_elem_outer is None:
        n_elem_outer = default_n_elem_outer(a1, b1, b2, n_elem_inner)
    inner, outer, welded = _bodies(a1, b1, b2, n_elem_inner, n_elem_outer)
    dt, n_steps, stride, w = _choose_dt([inner, outer, welded], cfl, t_end, sample_dt)
    k = inner.nodes.size - 1
    return _run_single(welded, a1, dt, n_steps, stride, alpha, p0, k, k,
                       dict(a1=a1, b1=b1, b2=b2, welded=True, n_elem_inner=n_elem_inner,
                            n_elem_outer=n_elem_outer, cfl=cfl, alpha=alpha))


def simulate_fem_single(a, b, t_end, n_elem, cfl=0.9, alpha=0.0, sample_dt=None, *,
                        p0=1e6) -> FEMResult:
    """One free hollow cylinder a..b loaded on r = a; ``Ue1 = Ue2`` is u(b) scaled."""
    body = assemble(uniform_nodes(a, b, n_elem))
    dt, n_steps, stride, w = _choose_dt([body], cfl, t_end, sample_dt)
    k = body.nodes.size - 1
    return _run_single(body, a, dt, n_steps, stride, alpha, p0, k, k,
                       dict(a=a, b=b, n_elem=n_elem, cfl=cfl, alpha=alpha))


def _run_single(body, a_load, dt, n_steps, stride, alpha, p0, probe_i, probe_o, params):
    t, ui, uo, lam, con, en, eh, gap, imp, sep = run_kernel(
        body.diag, body.off, body.mass, 2.0 * np.pi * a_load, float(p0), float(alpha),
        0.0, float(dt), int(n_steps), int(stride), int(probe_i), int(probe_o), False, False)
    s = SCALE / p0
    return FEMResult(t=t, Ue1=ui * s, Ue2=uo * s, P2e=np.zeros_like(t), contact=con,
                     impact_times=imp, separation_times=sep, energy=en, energy_half=eh, dt=dt,
                     gap_e=np.zeros_like(t), p0=p0, n_steps=n_steps, stride=stride,
                     params=params)
