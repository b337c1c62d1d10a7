"""HDF5 reading and writing of eigen-tables (schema: docs/schema.md)."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from cylimpact import __version__
from cylimpact.io.atomic import atomic_h5
from cylimpact.io.hdf5 import dataset
from cylimpact.model.eigen_table import UNITS, CylinderTable, EigenSet
from cylimpact.model.material import Geometry, Material

ARRAYS = ("wavenumber", "frequency_hz", "norm_constant", "U_a", "U_b", "U_b1", "sigma_b1")


class EigenTableError(ValueError):
    """An eigen-table file is missing, truncated or belongs to other parameters."""


def _attrs(es: EigenSet, tab: CylinderTable, n_modes: int) -> dict:
    g, m = es.geometry, es.material
    return {"cylinder": tab.name, "a_m": tab.a, "b_m": tab.b, "a1_m": g.a1, "b1_m": g.b1, "b2_m": g.b2,
            "lam_Pa": m.lam, "mu_Pa": m.mu, "C_m_per_s": m.wave_speed, "rho_kg_per_m3": m.rho,
            "N": n_modes, "cylimpact_version": __version__,
            "normalisation": "2 pi int U^2 r dr = 1; sign: U(a) > 0"}


def write_table(es: EigenSet, name: str, path) -> None:
    """Write one cylinder's table (and, for 'total', the cross projections) atomically."""
    tab = es.table(name)
    with atomic_h5(path) as f:
        f.attrs.update(_attrs(es, tab, tab.n_modes))
        items = [(k, getattr(tab, k)) for k in ARRAYS] + [(f"proj_{k}", v) for k, v in tab.proj.items()]
        if name == "total":
            items += [("cross_inner_to_total", es.cross_inner_to_total),
                      ("cross_outer_to_total", es.cross_outer_to_total)]
        for key, val in items:
            dataset(f, key, np.asarray(val, dtype=np.float64), UNITS[key])


def _read_table(path, geo: Geometry, n_modes: int, mat: Material, name: str):
    path = Path(path)
    if not path.exists():
        raise EigenTableError(f"eigen-table {path} is missing: run the eigen_table rule first")
    try:
        with h5py.File(path, "r") as f:
            a = dict(f.attrs)
            data = {k: f[k][()] for k in f.keys()}
    except (OSError, KeyError, ValueError) as exc:
        raise EigenTableError(f"eigen-table {path} is unreadable or truncated ({exc}); delete it and rerun") from exc
    a_want, b_want = geo.cylinder(name)
    want = {"cylinder": name, "a1_m": geo.a1, "b1_m": geo.b1, "b2_m": geo.b2, "a_m": a_want, "b_m": b_want, "N": n_modes,
            "lam_Pa": mat.lam, "mu_Pa": mat.mu, "C_m_per_s": mat.wave_speed}
    for key, val in want.items():
        if key not in a or (a[key] != val if isinstance(val, str) else not np.isclose(a[key], val, rtol=1e-12)):
            raise EigenTableError(f"eigen-table {path} has {key}={a.get(key)!r}, expected {val!r}: "
                                  "it was written for other parameters; delete it and rerun")
    missing = [k for k in ARRAYS if k not in data]
    if missing or len(data["wavenumber"]) != n_modes:
        raise EigenTableError(f"eigen-table {path} is incomplete (missing {missing}); delete it and rerun")
    check_table(path, data, a["a_m"], a["b_m"], n_modes, mat, name)
    tab = CylinderTable(name, a["a_m"], a["b_m"], *(data[k] for k in ARRAYS),
                        proj={k[5:]: v for k, v in data.items() if k.startswith("proj_")})
    return tab, data


FREQUENCY_RTOL = 1e-12   # frequency_hz is written as wavenumber C / 2 pi: it must agree to rounding


def check_table(path, data: dict, a: float, b: float, n_modes: int, mat: Material, name: str) -> None:
    """Reject a table whose contents cannot be a set of radial modes of a <= r <= b (a bit
    flipped on disk, an edited or foreign file): every array finite and of the right shape;
    wave numbers strictly increasing, root m inside ((m - 2) pi, m pi) / (b - a) (the bracket
    modes.wavenumbers proves); frequency_hz = wavenumber C / 2 pi; U(a) > 0 (the sign convention)."""
    def bad(what):
        raise EigenTableError(f"eigen-table {path} is damaged: {what}; delete it and rerun")

    square = ("cross_inner_to_total", "cross_outer_to_total")
    for k, v in data.items():
        v = np.asarray(v)
        want = (n_modes, n_modes) if k in square else (n_modes,)
        if v.shape != want:
            bad(f"{k} has shape {v.shape}, expected {want}")
        if not np.all(np.isfinite(v)):
            i = np.unravel_index(int(np.flatnonzero(~np.isfinite(v.ravel()))[0]), v.shape)
            bad(f"{k}{list(i)} = {v[i]!r} is not finite")
    k = np.asarray(data["wavenumber"], dtype=float)
    if n_modes > 1 and not np.all(np.diff(k) > 0):
        i = int(np.flatnonzero(np.diff(k) <= 0)[0])
        bad(f"wavenumber is not strictly increasing at modes {i + 1}, {i + 2} ({k[i]!r}, {k[i + 1]!r} 1/m)")
    m = np.arange(1, n_modes + 1)
    x = k * (b - a) / np.pi
    out = np.flatnonzero((x <= m - 2) | (x >= m))
    if out.size:
        i = int(out[0])
        bad(f"wavenumber[{i}] = {k[i]!r} 1/m is outside mode {i + 1}'s interval ({max(i - 1, 0)}, {i + 1}) "
            f"pi/(b - a) = ({max(i - 1, 0) * np.pi / (b - a):.6g}, {(i + 1) * np.pi / (b - a):.6g}) 1/m")
    f = np.asarray(data["frequency_hz"], dtype=float)
    f_want = k * mat.wave_speed / (2 * np.pi)
    off = np.flatnonzero(np.abs(f - f_want) > FREQUENCY_RTOL * np.abs(f_want))
    if off.size:
        i = int(off[0])
        bad(f"frequency_hz[{i}] = {f[i]!r} Hz differs from wavenumber C / 2 pi = {f_want[i]!r} Hz")
    ua = np.asarray(data["U_a"], dtype=float)
    if np.any(ua <= 0):
        i = int(np.flatnonzero(ua <= 0)[0])
        bad(f"U_a[{i}] = {ua[i]!r} violates the sign convention U(a) > 0")


def read_eigen_set(paths: dict, geo: Geometry, n_modes: int, mat: Material | None = None) -> EigenSet:
    """Read and check the three tables; paths maps 'inner'/'outer'/'total' to files."""
    mat = mat or Material()
    tabs, total_data = {}, None
    for name in ("inner", "outer", "total"):
        tabs[name], data = _read_table(paths[name], geo, n_modes, mat, name)
        if name == "total":
            total_data = data
    for key in ("cross_inner_to_total", "cross_outer_to_total"):
        if key not in total_data:
            raise EigenTableError(f"eigen-table {paths['total']} lacks {key}; delete it and rerun")
    return EigenSet(geo, mat, tabs["inner"], tabs["outer"], tabs["total"],
                    total_data["cross_inner_to_total"], total_data["cross_outer_to_total"])
