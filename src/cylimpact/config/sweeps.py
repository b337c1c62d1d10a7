"""Sweeps: a figure's entry expanded into resolved runs, content-hash ids and job chunks.

A sweep entry of a figure (clearances, N, n, window, series, ...) is *resolved* by filling every
default from `numerics` and `load` (`resolved_sweep`); its id is a hash of the resolved form
(`sweep_id`), so identical entries in two figures, or two configurations, share one computation.
Its runs (`sweep_runs`) are batched into jobs of one N and at most `runs_per_job` runs
(`sweep_chunks`).  `sweep_size` counts runs and jobs without expanding anything, so a sweep of
10^7 clearances is rejected before it is built.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math

DEFAULT_SOLVER = "modal"


def delta_e_values(spec) -> list[float]:
    """Expand a delta_e spec (list, or {start, stop, num}) into a list of floats (m^3/N)."""
    if isinstance(spec, list):
        return [float(v) for v in spec]
    n = spec["num"]
    if n == 1:
        return [float(spec["start"])]
    step = (spec["stop"] - spec["start"]) / (n - 1)
    return [round(spec["start"] + i * step, 12) for i in range(n)]


def _as_list(v):
    return list(v) if isinstance(v, list) else [v]


def resolved_sweep(cfg: dict, sweep: dict) -> dict:
    """A sweep with every default filled in from `numerics` and `load` (canonical form)."""
    num, load = cfg["numerics"], cfg["load"]
    out = {
        "geometry": sweep["geometry"],
        "radii": cfg["geometries"][sweep["geometry"]],
        "material": cfg["material"],
        "p0": load["p0"],
        "alpha": sweep.get("alpha", load["alpha"]),
        "delta_e": delta_e_values(sweep["delta_e"]),
        "N": _as_list(sweep.get("N", num["N"])),
        "n": _as_list(sweep.get("n", num["n"])),
        "detection": sweep.get("detection", num["detection"]),
        "impact_requires_closing": sweep.get("impact_requires_closing", num["impact_requires_closing"]),
        "max_events_per_ms": sweep.get("max_events_per_ms", num["max_events_per_ms"]),
        "t_end_ms": sweep["t_end_ms"],
        "series": None,
    }
    if sweep.get("series"):
        s = sweep["series"]
        out["series"] = {"quantities": list(s["quantities"]), "t0_ms": s.get("t0_ms", 0.0),
                         "t1_ms": s.get("t1_ms", sweep["t_end_ms"]), "every": s.get("every", 1)}
    return out


def solver_of(resolved: dict) -> str:
    """The solver a resolved sweep runs with ('modal' unless the sweep names another)."""
    return resolved.get("solver", DEFAULT_SOLVER)


def _digest(obj) -> str:
    blob = json.dumps(obj, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def sweep_id(resolved: dict) -> str:
    """Content hash of a resolved sweep: equal specs share one id (and one computation)."""
    return _digest(resolved)


def sweep_runs(resolved: dict) -> list[dict]:
    """All runs of a sweep in a fixed order: for each N, each n, each delta_e."""
    return [{"N": N, "n": n, "delta_e": de}
            for N in resolved["N"] for n in resolved["n"] for de in resolved["delta_e"]]


def sweep_chunks(resolved: dict, runs_per_job: int) -> list[dict]:
    """Split a sweep's runs into jobs: one N per job, at most runs_per_job runs each."""
    chunks = []
    for N in resolved["N"]:
        runs = [{"N": N, "n": n, "delta_e": de} for n in resolved["n"] for de in resolved["delta_e"]]
        for c in range(0, len(runs), runs_per_job):
            chunks.append({"N": N, "index": c // runs_per_job, "runs": runs[c:c + runs_per_job]})
    return chunks


def n_delta_e(spec) -> int:
    """Number of clearances of a (raw) delta_e spec, without expanding it."""
    return len(spec) if isinstance(spec, list) else int(spec["num"])


def sweep_size(cfg: dict, sweep: dict) -> tuple[int, int]:
    """(runs, simulate jobs) of a raw sweep entry, counted without expanding it."""
    num = cfg["numerics"]
    Ns = _as_list(sweep.get("N", num["N"]))
    per_N = len(_as_list(sweep.get("n", num["n"]))) * n_delta_e(sweep["delta_e"])
    return len(Ns) * per_N, len(Ns) * math.ceil(per_N / num["runs_per_job"])


def figure_sweeps(cfg: dict, fig: str) -> list[tuple[int, dict, str]]:
    """[(entry index, resolved sweep, sweep id)] of one figure, in the order of its config entry."""
    out = []
    for i, sw in enumerate(cfg["figures"][fig]["sweeps"]):
        res = resolved_sweep(cfg, sw)
        out.append((i, res, sweep_id(res)))
    return out


def all_sweeps(cfg: dict, figures=None) -> dict:
    """{sweep_id: resolved sweep} for the given figures (default: all), order-stable."""
    out = {}
    for fig in figures or sorted(cfg["figures"]):
        for _, res, sid in figure_sweeps(cfg, fig):
            out.setdefault(sid, res)
    return out


def config_hash(cfg: dict) -> str:
    """Content hash of a validated configuration, the `limits` (which change no result) aside."""
    return _digest({k: v for k, v in cfg.items() if k != "limits"})


def figure_hash(cfg: dict, fig: str) -> str:
    """Content hash of everything figure `fig` is drawn from: its entry, its resolved sweeps and
    the analysis settings.  Recorded in the figure's files; `snakemake --report` compares it."""
    return _digest({"figure": fig, "entry": cfg["figures"][fig],
                    "sweeps": [res for _, res, _ in figure_sweeps(cfg, fig)], "analysis": cfg["analysis"]})


def with_overrides(cfg: dict, **changes) -> dict:
    """Deep copy of cfg with top-level sections updated (for tests and the CLI), validated."""
    from cylimpact.config.validation import validate_config

    new = copy.deepcopy(cfg)
    for section, values in changes.items():
        new.setdefault(section, {}).update(values)
    return validate_config(new)
