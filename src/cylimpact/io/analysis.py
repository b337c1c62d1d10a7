"""Files of the analysis stages (schema: docs/schema.md, section 'Analysis')."""

from __future__ import annotations

import json

import h5py
import numpy as np

from cylimpact import __version__
from cylimpact.io.atomic import atomic_h5
from cylimpact.io.hdf5 import dataset
from cylimpact.solvers.base import SERIES_UNITS
from cylimpact.solvers.registry import run_identity


def write_spectra(path, spec_arrays: dict, runs: list, t_cut_s: float, window: str = "hann", starts=None):
    """/runs/<k>/<quantity>/{freq_hz, amplitude} with the run's parameters as attributes.

    t_cut_s: the earliest start (s); starts: {run: analysed start t_start_s (s)}, stored per run."""
    with atomic_h5(path) as f:
        f.attrs.update({"window": window, "transient_cut_s": t_cut_s, "cylimpact_version": __version__,
                        "amplitude_unit": "same as the series (Ue: m^3/N, P2e: 1), single-sided, window-corrected"})
        for (k, q), (freq, amp) in spec_arrays.items():
            g = f.require_group(f"runs/{k:04d}")
            g.attrs.update({key: v for key, v in run_identity(runs[k]).items() if v == v})   # NaN: not this solver's
            if starts is not None and k in starts:
                g.attrs["t_start_s"] = float(starts[k])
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


#: Datasets of each estimator's group in dimension_curves.h5: (name, DimensionResult field, unit).
_CURVE_DATASETS = {
    "D1": (("scale", "scale", "1 (box side eps / L)"), ("log_inv_scale", "x", "1 (ln(1/eps))"),
           ("info", "y", "nats (I(eps), mean over grid offsets)"),
           ("local_slope", "slope", "1 (dI/dln(1/eps) between neighbouring eps)"),
           ("admissible", "ok", "1 (mean occupancy >= min_occupancy and eps >= the noise bound eps_min_noise)"),
           ("n_boxes", "counts", "1 (occupied boxes, mean over offsets)")),
    "D2": (("scale", "scale", "1 (radius r / L)"), ("log_inv_scale", "x", "1 (ln(1/r))"),
           ("minus_log_C", "y", "1 (-ln C(r))"),
           ("local_slope", "slope", "1 (d ln C / d ln r between neighbouring r)"),
           ("admissible", "ok", "1 (n_pairs >= min_pairs and C <= c_max)"),
           ("n_pairs", "counts", "1 (pairs within r, Theiler window excluded)")),
}


def _plateau_attrs(r) -> dict:
    pl = r.plateau
    out = {"value": r.value, "err": r.err, "plateau_i0": pl.i0, "plateau_i1": pl.i1,
           "plateau_scale_hi": pl.scale_hi, "plateau_scale_lo": pl.scale_lo, "plateau_decades": pl.decades,
           "reason": pl.reason or "plateau"}
    if "eps_min_noise" in r.extra:                  # D1: the noise bound (fraction of L; NaN: not measured)
        out["eps_min_noise"] = float(r.extra["eps_min_noise"])
    return out


def write_dimension_curves(path, curves: dict, runs: list, table=None):
    """/runs/<k>/{D1,D2}/<dataset> (module constants) with the plateau as attributes.

    curves[k] = {"D1": DimensionResult, "D2": DimensionResult}; the run group carries
    delta_e, n_points, L (length_L, units of the embedded quantity) and t_start_s.
    """
    rows = {} if table is None else {int(r["run"]): r for _, r in table.iterrows()}
    with atomic_h5(path) as f:
        f.attrs["cylimpact_version"] = __version__
        for k, res in curves.items():
            g = f.create_group(f"runs/{k:04d}")
            g.attrs.update({"delta_e": runs[k].params["delta_e"], "n_points": res["D1"].n_points,
                            "length_L": res["D1"].length,
                            "t_start_s": float(rows[k]["t_start_s"]) if k in rows else np.nan})
            for name, specs in _CURVE_DATASETS.items():
                r, gg = res[name], g.create_group(name)
                gg.attrs.update(_plateau_attrs(r))
                for ds, field, unit in specs:
                    data = np.asarray(getattr(r, field))
                    dataset(gg, ds, data.astype(np.int8) if data.dtype == bool else data, unit)


def read_dimension_curves(path) -> dict:
    """{run: {"attrs": run attributes, "D1": {"attrs", datasets...}, "D2": {...}}}."""
    out = {}
    with h5py.File(path, "r") as f:
        for k in sorted(f["runs"]):
            g = f["runs"][k]
            out[int(k)] = {"attrs": dict(g.attrs),
                           **{name: {"attrs": dict(g[name].attrs), **{d: g[name][d][()] for d in g[name]}}
                              for name in g}}
    return out


#: Datasets of each run group of chaos_curves.h5 (and of the chaos stage's chunk files): name -> unit.
CHAOS_CURVE_UNITS = {
    "t": "s (end of each renormalisation interval)",
    "dt": "s (length of each interval, postponements included)",
    "log_growth": "1 (ln d/d0 over each interval)",
    "running": "1/s (running estimate after the alignment intervals; NaN before)",
    "window_running": "1/s (running estimate from the analysed window's start; NaN before)",
    "impact_t": "s (every impact of the reference trajectory)",
    "impact_Ue2": "m^3/N (Ue2 at each of those impacts)",
}


def _attr(v):
    if v is None:
        return "none"
    if isinstance(v, (np.floating, float)):
        return float(v)
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.integer, int)):
        return int(v)
    return str(v)


def write_chaos_file(path, rows: list, curves: list, columns: list) -> None:
    """/runs/<k>/ per run (k = the row's 'run'): the row as attributes, the curves (CHAOS_CURVE_UNITS)
    as datasets; the file attribute 'columns' (JSON) keeps the table's column order."""
    with atomic_h5(path) as f:
        f.attrs.update({"cylimpact_version": __version__, "columns": json.dumps(list(columns))})
        runs = f.create_group("runs")
        for row, cur in zip(rows, curves):
            g = runs.create_group(f"{int(row['run']):04d}")
            g.attrs.update({k: _attr(row[k]) for k in columns})
            g.attrs["window_start_index"] = int(cur["window_start_index"])
            for name, unit in CHAOS_CURVE_UNITS.items():
                dataset(g, name, np.asarray(cur[name], float), unit, compression="gzip")


def read_chaos_file(path) -> tuple[list, dict, list]:
    """(rows in run order, {run: {"attrs": ..., dataset: array}}, columns) of a chaos file."""
    rows, curves = [], {}
    with h5py.File(path, "r") as f:
        columns = json.loads(f.attrs["columns"])
        for k in sorted(f["runs"]):
            g = f["runs"][k]
            attrs = dict(g.attrs)
            rows.append({c: attrs[c] for c in columns})
            curves[int(k)] = {"attrs": attrs, "window_start_index": int(attrs["window_start_index"]),
                              **{name: g[name][()] for name in g}}
    return rows, curves, columns


def merge_part_files(parts, read, write, table_path, arrays_path) -> "pd.DataFrame":
    """A sweep's table (CSV, run order) and per-run file from its chunk files: read(path) -> (rows,
    {run: arrays}, columns) and write(path, rows, arrays, columns) are the file format's own (the chaos
    stage's, the dynamics stage's).  Returns the table."""
    import pandas as pd

    from cylimpact.io.atomic import write_csv

    rows, arrays, columns = [], {}, None
    for p in parts:
        r, a, columns = read(p)
        rows += r
        arrays.update(a)
    table = pd.DataFrame(rows, columns=columns).sort_values("run", kind="stable").reset_index(drop=True)
    write_csv(table, table_path)
    write(arrays_path, table.to_dict("records"), [arrays[int(k)] for k in table["run"]], columns)
    return table


def merge_chaos_files(parts, table_path, curves_path) -> "pd.DataFrame":
    """chaos.csv and chaos_curves.h5 of a sweep from its chunk files (in run order)."""
    return merge_part_files(parts, read_chaos_file, write_chaos_file, table_path, curves_path)


def read_chaos_curves(path) -> dict:
    """{run: {"attrs": the run's chaos.csv row and window_start_index, dataset: array}} of chaos_curves.h5."""
    return read_chaos_file(path)[1]
