"""The run index: which file, and which group inside it, holds each run of each figure.

Simulation files are named by the content hash of their sweep (results/sim/<sweep>/N<N>_c<k>.h5),
which lets two figures share identical runs but says nothing to a reader looking for "the
Delta_e = 0.5 run of Fig 2(c)".  `run_index(cfg)` lists one row per (figure, sweep entry, run):
figure, entry index and label, sweep id, geometry, solver, detection, Delta_e, N, n, t_end, the
file and the run's group in it.  The workflow writes it as results/index.csv; `python -m cylimpact
find` searches it.
"""

from __future__ import annotations

from cylimpact.config.layout import run_key, sim_path
from cylimpact.config.sweeps import figure_sweeps, solver_of, sweep_chunks

COLUMNS = ("figure", "entry", "label", "sweep", "geometry", "solver", "detection", "delta_e", "N", "n",
           "t_end_ms", "series", "file", "run")


def run_index(cfg: dict) -> list[dict]:
    """One row per run of every figure, in figure and config order (see the module docstring)."""
    rows = []
    rpj = cfg["numerics"]["runs_per_job"]
    for fig in sorted(cfg["figures"]):
        entries = cfg["figures"][fig]["sweeps"]
        for i, res, sid in figure_sweeps(cfg, fig):
            series = "+".join(res["series"]["quantities"]) if res["series"] else ""
            for ch in sweep_chunks(res, rpj):
                path = sim_path(sid, ch["N"], ch["index"])
                for k, r in enumerate(ch["runs"]):
                    rows.append({"figure": fig, "entry": i, "label": str(entries[i].get("label", "")),
                                 "sweep": sid, "geometry": res["geometry"], "solver": solver_of(res),
                                 "detection": res["detection"], "delta_e": r["delta_e"], "N": r["N"],
                                 "n": r["n"], "t_end_ms": res["t_end_ms"], "series": series,
                                 "file": path, "run": run_key(k)})
    return rows


def matches(row: dict, figure=None, label=None, delta_e=None, N=None, n=None, sweep=None, rtol=1e-9) -> bool:
    """Whether an index row matches every given criterion (Delta_e to a relative tolerance)."""
    if figure is not None and row["figure"] != figure:
        return False
    if label is not None and str(row["label"]) != str(label):
        return False
    if sweep is not None and not str(row["sweep"]).startswith(str(sweep)):
        return False
    if N is not None and int(row["N"]) != int(N):
        return False
    if n is not None and int(row["n"]) != int(n):
        return False
    if delta_e is not None and abs(float(row["delta_e"]) - float(delta_e)) > rtol * max(1.0, abs(float(delta_e))):
        return False
    return True
