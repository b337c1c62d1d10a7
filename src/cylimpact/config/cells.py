"""The wave solver's grid rule, one copy for the configuration check and the solver.

A cell width h (m) fits a geometry when it divides each wall thickness (b1 - a1, b2 - b1, m)
into a whole number of at least MIN_CELLS cells, to the relative tolerance CELL_TOL.
"""
from __future__ import annotations

CELL_TOL = 1e-9   # (b1 - a1)/h and (b2 - b1)/h must be integers to this (relative) tolerance
MIN_CELLS = 2     # cells per cylinder at least


def whole_cells(length_m: float, h_m: float) -> int | None:
    """Number of cells of width h_m in length_m, or None if not whole (CELL_TOL) or below MIN_CELLS."""
    x = length_m / h_m
    n = int(round(x))
    return n if abs(x - n) <= CELL_TOL * max(1.0, x) and n >= MIN_CELLS else None
