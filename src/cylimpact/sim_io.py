"""HDF5 files of simulation runs (schema: docs/schema.md, section 'Simulation').

One file holds a batch of runs: /runs/<k>/ with attributes (parameters, status, timings),
/runs/<k>/events/<column> and, only where a figure asked for them, /runs/<k>/series/<quantity>.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .atomic_io import atomic_h5
from .simulate import RunResult

EVENT_UNITS = {"time": "s", "kind": "1 = impact, 2 = separation", "Ue1": "m^3/N (u 1e12/p0)",
               "Ue2": "m^3/N (u 1e12/p0)", "P2e_peak": "1 (p2/p0), NaN for impacts",
               "energy_before": "J/m at p0", "energy_after": "J/m at p0",
               "arm_delay": "s", "forced": "1 if the event was forced after the arming guard"}
SERIES_UNITS = {"t": "s", "Ue1": "m^3/N", "Ue2": "m^3/N", "P2e": "1", "V1": "m^3/(N s)",
                "V2": "m^3/(N s)", "contact": "1 in contact, 0 separated"}


class SimulationFileError(ValueError):
    """A simulation file is missing, truncated or was written for other parameters."""


def _write_run(grp, res: RunResult):
    grp.attrs.update({k: (v if v is not None else "none") for k, v in res.params.items()})
    grp.attrs.update({"status": res.status, "t_stop_s": res.t_stop, "wall_s": res.wall_s,
                      "n_steps": res.n_steps, "n_events": len(res.events["time"])})
    ev = grp.create_group("events")
    for k, v in res.events.items():
        ev.create_dataset(k, data=v).attrs["unit"] = EVENT_UNITS[k]
    if res.series:
        se = grp.create_group("series")
        for k, v in res.series.items():
            dtype = np.int8 if k == "contact" else np.float64
            se.create_dataset(k, data=np.asarray(v).astype(dtype), compression="gzip",
                              compression_opts=4, shuffle=True).attrs["unit"] = SERIES_UNITS[k]


def write_runs(path, results: list[RunResult], spec: dict, chunk: dict) -> None:
    """Write a batch of runs with the sweep spec (JSON) and chunk description, atomically."""
    with atomic_h5(path) as f:
        f.attrs.update({"sweep_spec": json.dumps(spec, sort_keys=True), "chunk": json.dumps(chunk, sort_keys=True),
                        "cylimpact_version": __version__, "n_runs": len(results)})
        runs = f.create_group("runs")
        for k, res in enumerate(results):
            _write_run(runs.create_group(f"{k:04d}"), res)


def read_runs(path, expect_spec: dict | None = None, series: bool = True) -> list[dict]:
    """Read all runs of a file: list of {'params', 'events', 'series'} dicts."""
    path = Path(path)
    if not path.exists():
        raise SimulationFileError(f"simulation file {path} is missing: run its simulate job first")
    try:
        with h5py.File(path, "r") as f:
            if expect_spec is not None and json.loads(f.attrs["sweep_spec"]) != json.loads(json.dumps(expect_spec)):
                raise SimulationFileError(f"simulation file {path} was written for another sweep spec; "
                                          "delete it and rerun")
            out = []
            for key in sorted(f["runs"]):
                g = f["runs"][key]
                out.append({"params": dict(g.attrs),
                            "events": {k: g["events"][k][()] for k in g["events"]},
                            "series": ({k: g["series"][k][()] for k in g["series"]}
                                       if series and "series" in g else {})})
            return out
    except (OSError, KeyError) as exc:
        raise SimulationFileError(f"simulation file {path} is unreadable or truncated ({exc}); "
                                  "delete it and rerun") from exc
