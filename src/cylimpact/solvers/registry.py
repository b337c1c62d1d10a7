"""The solver registry: one `SolverSpec` per solver (the contract: `solvers.base`), by name.

    SOLVERS["modal"].needs_eigen, spec_of(resolved).resolutions(resolved), spec_of_stem("h200um_c0")

Imports only the specs (no solver, no kernel): the configuration, the workflow's planning, the
figures and the report read it without loading any numerics.
"""

from __future__ import annotations

import re

from cylimpact.solvers.specs.fem import FEM
from cylimpact.solvers.specs.ivp import IVP
from cylimpact.solvers.specs.modal import MODAL
from cylimpact.solvers.specs.wave import WAVE

SOLVERS = {s.name: s for s in (MODAL, WAVE, FEM, IVP)}
DEFAULT_SOLVER = "modal"      # what a run, table or sweep without a `solver` entry was made with


def get(name: str):
    """The spec of solver `name`; ValueError naming the known ones otherwise."""
    try:
        return SOLVERS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown solver {name!r}; known: {sorted(SOLVERS)}") from None


def spec_of(x):
    """The spec of what made `x`: a resolved sweep, a run's params, an index or table row, a run's
    attributes (its `solver` entry).  A row without one was written before tables named their
    solver, by the default solver or, where it has their resolution columns (h_um), by the first
    solver resolved otherwise (the wave solver)."""
    try:
        name = x.get("solver")
    except AttributeError:
        name = None
    if isinstance(name, str) and name:
        return get(name)
    default = SOLVERS[DEFAULT_SOLVER]
    for spec in SOLVERS.values():
        if spec.resolution_columns != default.resolution_columns and all(_has(x, c) for c in spec.resolution_columns):
            return spec
    return default


def _has(x, key) -> bool:
    try:
        v = x.get(key)
    except AttributeError:
        return False
    return v is not None and v == v


#: a simulation or chaos-part file stem: '<resolution>_c<chunk>' of any registered solver
STEM_PATTERN = "(" + "|".join(s.stem_pattern for s in SOLVERS.values()) + r")_c[0-9]+"


def params_identity(params) -> dict:
    """The identity columns (IDENTITY_KEYS) of a run's params, a table row or a run's attributes:
    delta_e (m^3/N), the solver, and its resolution columns (the others NaN, detection '')."""
    return spec_of(params).identity(params)


def run_identity(run) -> dict:
    """The parameters that identify a `Run` in every analysis table (`params_identity` of its params)."""
    return params_identity(run.params)


def run_row(index: int, params, fields: dict) -> dict:
    """One row of a per-run analysis table: {'run': index in the sweep, identity columns of params
    (`params_identity`), fields} (a field of the same name as an identity column wins)."""
    return {"run": int(index), **params_identity(params), **fields}


def spec_of_stem(stem: str):
    """The spec whose file stems look like `stem` ('N200_c0', 'h200um_c1')."""
    for spec in SOLVERS.values():
        if re.fullmatch(spec.stem_pattern + r"_c[0-9]+", stem):
            return spec
    raise ValueError(f"{stem!r} is no registered solver's file stem ({STEM_PATTERN})")
