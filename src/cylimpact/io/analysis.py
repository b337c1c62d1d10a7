"""Files of the analysis stages (schema: docs/schema.md, section 'Analysis')."""

from __future__ import annotations

import json

import h5py
import numpy as np

from cylimpact import __version__
from cylimpact.io.atomic import atomic_h5
from cylimpact.io.hdf5 import dataset
from cylimpact.solvers.base import SERIES_UNITS


def write_spectra(path, spec_arrays: dict, runs: list, t_cut_s: float, window: str = "hann"):
    """/runs/<k>/<quantity>/{freq_hz, amplitude} with the run's parameters as attributes."""
    with atomic_h5(path) as f:
        f.attrs.update({"window": window, "transient_cut_s": t_cut_s, "cylimpact_version": __version__,
                        "amplitude_unit": "same as the series (Ue: m^3/N, P2e: 1), single-sided, window-corrected"})
        for (k, q), (freq, amp) in spec_arrays.items():
            g = f.require_group(f"runs/{k:04d}")
            g.attrs.update({key: runs[k].params[key] for key in ("delta_e", "N", "n", "detection")})
            gq = g.create_group(q)
            dataset(gq, "freq_hz", freq.astype(np.float32), "Hz", compression="gzip")
            dataset(gq, "amplitude", amp.astype(np.float32),
                    f"{SERIES_UNITS[q]} (single-sided amplitude, window-corrected)", compression="gzip")


def read_spectra(path) -> dict:
    """{(run, quantity): (freq_hz, amplitude, attrs)}."""
    out = {}
    with h5py.File(path, "r") as f:
        for k in sorted(f["runs"]):
            g = f["runs"][k]
            for q in g:
                out[(int(k), q)] = (g[q]["freq_hz"][()], g[q]["amplitude"][()], dict(g.attrs))
    return out


def write_dimension_curves(path, curves: dict, runs: list):
    """/runs/<k>/{log_inv_eps, info, local_slope} with D1, its error and the fit region."""
    with atomic_h5(path) as f:
        f.attrs["cylimpact_version"] = __version__
        for k, r in curves.items():
            g = f.create_group(f"runs/{k:04d}")
            g.attrs.update({"delta_e": runs[k].params["delta_e"], "D1": r.d1, "D1_err": r.d1_err,
                            "region": json.dumps([int(r.region[0]), int(r.region[1])]), "n_points": r.n_points})
            dataset(g, "log_inv_eps", r.log_inv_eps, "ln(1/eps), eps relative to the box")
            dataset(g, "info", r.info, "nats")
            dataset(g, "local_slope", r.local_slope, "1 (d info / d ln(1/eps), nats per nat)")


def read_dimension_curves(path) -> dict:
    out = {}
    with h5py.File(path, "r") as f:
        for k in sorted(f["runs"]):
            g = f["runs"][k]
            out[int(k)] = {"attrs": dict(g.attrs), **{d: g[d][()] for d in g}}
    return out
