"""Files of the dynamics stage (schema: docs/schema.md, 'fsle.csv' and 'fsle_curves.h5').

A chunk file ``fsle_parts/<stem>.h5`` and the sweep's ``fsle_curves.h5`` share one layout:
/runs/<k>/ per run (k = the row's 'run'), the row as attributes, the run's arrays as datasets
(each with a `unit` attribute); the file attribute 'columns' (JSON) keeps the table's column order.
"""

from __future__ import annotations

import json

import h5py
import numpy as np

from cylimpact import __version__
from cylimpact.io.analysis import _attr, merge_part_files
from cylimpact.io.atomic import atomic_h5
from cylimpact.io.hdf5 import dataset


def write_run_arrays(path, rows: list, arrays: list, columns: list, units: dict) -> None:
    """One file of rows (attributes) and per-run arrays (datasets named by `units`, in their units)."""
    with atomic_h5(path) as f:
        f.attrs.update({"cylimpact_version": __version__, "columns": json.dumps(list(columns))})
        runs = f.create_group("runs")
        for row, arr in zip(rows, arrays):
            g = runs.create_group(f"{int(row['run']):04d}")
            g.attrs.update({k: _attr(row[k]) for k in columns})
            for name, unit in units.items():
                dataset(g, name, np.asarray(arr[name], float), unit, compression="gzip")


def read_run_arrays(path) -> tuple[list, dict, list]:
    """(rows in run order, {run: {"attrs": ..., array name: array}}, columns) of such a file."""
    rows, arrays = [], {}
    with h5py.File(path, "r") as f:
        columns = json.loads(f.attrs["columns"])
        for k in sorted(f["runs"]):
            g = f["runs"][k]
            attrs = dict(g.attrs)
            rows.append({c: attrs[c] for c in columns})
            arrays[int(k)] = {"attrs": attrs, **{name: g[name][()] for name in g}}
    return rows, arrays, columns


def merge_run_arrays(parts, table_path, arrays_path, units: dict):
    """The sweep's table (CSV) and array file from its chunk files, in run order; returns the table."""
    def write(path, rows, arrays, columns):
        write_run_arrays(path, rows, arrays, columns, units)

    return merge_part_files(parts, read_run_arrays, write, table_path, arrays_path)


def read_fsle_curves(path) -> dict:
    """{run: {"attrs": its fsle.csv row, array name: array}} of a sweep's fsle_curves.h5."""
    return read_run_arrays(path)[1]
