"""HDF5 files of simulation runs (schema: docs/schema.md, section 'Simulation').

One file holds a batch of runs: /runs/<k>/ with attributes (parameters, status, timings),
/runs/<k>/events/<column> and, only where a figure asked for them, /runs/<k>/series/<quantity>.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from cylimpact import __version__
from cylimpact.io.atomic import atomic_h5
from cylimpact.solvers.base import EVENT_UNITS, OUTCOME_KEYS, SERIES_UNITS, Run


class SimulationFileError(ValueError):
    """A simulation file is missing, truncated or was written for other parameters."""


def _write_run(grp, res: Run):
    grp.attrs.update({k: (v if v is not None else "none") for k, v in res.params.items()})
    grp.attrs.update(res.outcome())
    ev = grp.create_group("events")
    for k, v in res.events.items():
        ev.create_dataset(k, data=v).attrs["unit"] = EVENT_UNITS[k]
    if res.series:
        se = grp.create_group("series")
        for k, v in res.series.items():
            dtype = np.int8 if k == "contact" else np.float64
            se.create_dataset(k, data=np.asarray(v).astype(dtype), compression="gzip",
                              compression_opts=4, shuffle=True).attrs["unit"] = SERIES_UNITS[k]


def write_runs(path, results: list[Run], spec: dict, chunk: dict) -> None:
    """Write a batch of runs with the sweep spec (JSON) and chunk description, atomically."""
    with atomic_h5(path) as f:
        f.attrs.update({"sweep_spec": json.dumps(spec, sort_keys=True), "chunk": json.dumps(chunk, sort_keys=True),
                        "cylimpact_version": __version__, "n_runs": len(results)})
        runs = f.create_group("runs")
        for k, res in enumerate(results):
            _write_run(runs.create_group(f"{k:04d}"), res)


def _read_run(g, series: bool) -> Run:
    attrs = dict(g.attrs)
    params = {k: v for k, v in attrs.items() if k not in OUTCOME_KEYS}
    return Run(params, {k: g["events"][k][()] for k in g["events"]},
               ({k: g["series"][k][()] for k in g["series"]} if series and "series" in g else {}),
               status=str(attrs["status"]), t_stop=float(attrs["t_stop_s"]), wall_s=float(attrs["wall_s"]),
               n_steps=int(attrs["n_steps"]))


def read_runs(path, expect_spec: dict | None = None, series: bool = True) -> list[Run]:
    """Read all runs of a file, in order."""
    path = Path(path)
    if not path.exists():
        raise SimulationFileError(f"simulation file {path} is missing: run its simulate job first")
    try:
        with h5py.File(path, "r") as f:
            if expect_spec is not None and json.loads(f.attrs["sweep_spec"]) != json.loads(json.dumps(expect_spec)):
                raise SimulationFileError(f"simulation file {path} was written for another sweep spec; "
                                          "delete it and rerun")
            return [_read_run(f["runs"][key], series) for key in sorted(f["runs"])]
    except (OSError, KeyError) as exc:
        raise SimulationFileError(f"simulation file {path} is unreadable or truncated ({exc}); "
                                  "delete it and rerun") from exc


def read_sweep(paths, spec: dict, series: bool = True) -> list[Run]:
    """All runs of a sweep, in file order (each file checked against the sweep spec)."""
    runs = []
    for p in paths:
        runs += read_runs(p, expect_spec=spec, series=series)
    return runs
