"""The physical case every solver is asked to compute, and what it should record.

A `Case` is solver independent: geometry, material, load, clearance and the simulated window,
plus the time series to store (`SeriesSpec`).  Scaled units follow the paper:
Delta_e = Delta 1e12/p0 (m^3/N), Ue = u 1e12/p0 (m^3/N), P2e = p2/p0 (-).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cylimpact.model.material import Geometry, Material

SCALE = 1e12  # Ue = u * SCALE / p0, Delta_e = Delta * SCALE / p0
QUANTITIES = ("Ue1", "Ue2", "P2e", "V1", "V2", "contact")
# Stored series are band-limited to 0 .. PASSBAND_FRACTION x the Nyquist frequency of their
# sampling, so that storing every k-th step cannot alias (reproduction notes A22).
PASSBAND_FRACTION = 0.8


def passband_hz(sample_dt: float) -> float:
    """Upper edge (Hz) of the pass band of a series sampled every sample_dt (s)."""
    return PASSBAND_FRACTION / (2.0 * sample_dt)


@dataclass
class SeriesSpec:
    """Time series to record: quantities (QUANTITIES), window t0..t1 (s), every k solver steps.

    anti_alias (default): the stored values are band-limited to passband_hz(sample interval);
    False stores the raw values at the sample times (aliased whenever the solution holds
    frequencies above the Nyquist frequency of the sampling; for tests and comparisons)."""

    quantities: tuple = ()
    t0: float = 0.0
    t1: float = np.inf
    every: int = 1
    anti_alias: bool = True


@dataclass(frozen=True)
class Case:
    """One run's physics: radii (m), material, clearance delta_e (m^3/N), load p0 (Pa) and
    alpha (1/s, p1 = p0 exp(alpha t) H(t)), simulated time t_end_s (s), series to store."""

    geometry: Geometry
    material: Material
    delta_e: float
    t_end_s: float
    p0: float = 1e6
    alpha: float = 0.0
    series: SeriesSpec | None = None

    @property
    def delta(self) -> float:
        """The clearance Delta (m)."""
        return self.delta_e * self.p0 / SCALE
