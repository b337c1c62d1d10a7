"""Elastic material and cylinder geometry (SI units throughout)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Material:
    """Isotropic linear elastic material.

    lam, mu : Lamé constants (Pa); wave_speed : longitudinal speed C (m/s).
    The density follows as rho = (lam + 2 mu) / C**2 (kg/m^3).
    """

    lam: float = 80e9
    mu: float = 80e9
    wave_speed: float = 5000.0

    @property
    def modulus(self) -> float:
        """P-wave modulus lam + 2 mu (Pa)."""
        return self.lam + 2.0 * self.mu

    @property
    def rho(self) -> float:
        """Density (kg/m^3)."""
        return self.modulus / self.wave_speed**2

    @property
    def beta(self) -> float:
        """2 mu / (lam + 2 mu): the traction factor of the Bessel modes (dimensionless)."""
        return 2.0 * self.mu / self.modulus


@dataclass(frozen=True)
class Geometry:
    """Radii of the two cylinders (m): inner a1..b1, outer b1..b2 (a2 = b1 for geometry)."""

    a1: float
    b1: float
    b2: float

    def __post_init__(self):
        for name in ("a1", "b1", "b2"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v == v and abs(v) != float("inf")):
                raise ValueError(f"geometry: {name}={v!r} must be a finite number (m)")
            if v <= 0:
                raise ValueError(f"geometry: {name}={v!r} must be > 0 (m)")
        if not self.a1 < self.b1 < self.b2:
            raise ValueError(
                f"geometry: need a1 < b1 < b2, got a1={self.a1}, b1={self.b1}, b2={self.b2} (m)"
            )

    def cylinder(self, name: str) -> tuple[float, float]:
        """Radii (a, b) of 'inner', 'outer' or 'total' (m)."""
        spans = {"inner": (self.a1, self.b1), "outer": (self.b1, self.b2), "total": (self.a1, self.b2)}
        if name not in spans:
            raise ValueError(f"cylinder must be one of {sorted(spans)}, got {name!r}")
        return spans[name]


CYLINDERS = ("inner", "outer", "total")
