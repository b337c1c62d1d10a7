"""Files of the analysis stages (schema: docs/schema.md, section 'Analysis')."""

from __future__ import annotations

import json

import h5py
import numpy as np

from cylimpact import __version__
from cylimpact.io.atomic import atomic_h5


def write_spectra(path, spec_arrays: dict, runs: list, t_cut_s: float, window: str = "hann"):
    """/runs/<k>/<quantity>/{freq_hz, amplitude} with the run's parameters as attributes."""
    with atomic_h5(path) as f:
        f.attrs.update({"window": window, "transient_cut_s": t_cut_s, "cylimpact_version": __version__,
                        "amplitude_unit": "same as the series (Ue: m^3/N, P2e: 1), single-sided, window-corrected"})
        for (k, q), (freq, amp) in spec_arrays.items():
            g = f.require_group(f"runs/{k:04d}")
            g.attrs.update({key: runs[k].params[key] for key in ("delta_e", "N", "n", "detection")})
            gq = g.create_group(q)
            gq.create_dataset("freq_hz", data=freq.astype(np.float32), compression="gzip").attrs["unit"] = "Hz"
            gq.create_dataset("amplitude", data=amp.astype(np.float32), compression="gzip")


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
            g.create_dataset("log_inv_eps", data=r.log_inv_eps).attrs["unit"] = "ln(1/eps), eps relative to the box"
            g.create_dataset("info", data=r.info).attrs["unit"] = "nats"
            g.create_dataset("local_slope", data=r.local_slope)


def read_dimension_curves(path) -> dict:
    out = {}
    with h5py.File(path, "r") as f:
        for k in sorted(f["runs"]):
            g = f["runs"][k]
            out[int(k)] = {"attrs": dict(g.attrs), **{d: g[d][()] for d in g}}
    return out
