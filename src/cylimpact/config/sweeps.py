"""Sweeps: a figure's entry expanded into resolved runs, content-hash ids and job chunks.

A sweep entry of a figure (clearances, N, n, window, series, ...) is *resolved* by filling every
default from `numerics` and `load` (`resolved_sweep`); its id is a hash of the resolved form
(`sweep_id`), so identical entries in two figures, or two configurations, share one computation.
A figure is built with each solver of numerics.solvers (or its own `solvers`): the
entry resolves once per solver (`resolved_sweep(cfg, entry, solver)`; the wave solver reads its
resolution from the entry's `wave:` block).  Its runs (`sweep_runs`) are batched into jobs of one
resolution (N or h) and at most `runs_per_job` runs (`sweep_chunks`).  `sweep_size` counts runs and jobs without expanding anything, so a sweep of
10^7 clearances is rejected before it is built.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math

SOLVERS = ("modal", "wave")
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


def figure_solvers(cfg: dict, fig: str) -> list[str]:
    """The solvers figure `fig` is built with (its `solvers`, else numerics.solvers), in the order
    of numerics.solvers; the first is the default (results/figures/<fig>.png)."""
    listed = cfg["numerics"].get("solvers", [DEFAULT_SOLVER])
    wanted = cfg["figures"][fig].get("solvers", listed)
    return [s for s in listed if s in wanted]


def default_solver(cfg: dict) -> str:
    return cfg["numerics"].get("solvers", [DEFAULT_SOLVER])[0]


def modal_step_s(radii: dict, material: dict, n: int) -> float:
    """The modal solver's step dt = ((b2 - a1)/C)/n (s)."""
    return (radii["b2"] - radii["a1"]) / material["wave_speed"] / n


def _common(cfg: dict, sweep: dict) -> dict:
    load = cfg["load"]
    return {"geometry": sweep["geometry"], "radii": cfg["geometries"][sweep["geometry"]],
            "material": cfg["material"], "p0": load["p0"], "alpha": sweep.get("alpha", load["alpha"]),
            "delta_e": delta_e_values(sweep["delta_e"])}


def _resolved_modal(cfg: dict, sweep: dict) -> dict:
    num = cfg["numerics"]
    out = {"solver": "modal", **_common(cfg, sweep),
           "N": _as_list(sweep.get("N", num["N"])),
           "n": _as_list(sweep.get("n", num["n"])),
           "detection": sweep.get("detection", num["detection"]),
           "impact_requires_closing": sweep.get("impact_requires_closing", num["impact_requires_closing"]),
           "max_events_per_ms": sweep.get("max_events_per_ms", num["max_events_per_ms"]),
           "t_end_ms": sweep["t_end_ms"], "series": None}
    if sweep.get("series"):
        s = sweep["series"]
        out["series"] = {"quantities": list(s["quantities"]), "t0_ms": s.get("t0_ms", 0.0),
                         "t1_ms": s.get("t1_ms", sweep["t_end_ms"]), "every": s.get("every", 1)}
    return out


def wave_settings(cfg: dict, sweep: dict) -> dict:
    """The wave solver's settings of a sweep entry (no clearance expanded): h_um (list),
    max_events_per_ms and t_end_ms from the entry's `wave:` block or numerics.wave, and the series
    (or None), which keep the modal entry's sample interval (every `every` modal steps at the
    entry's first n), so that both methods are sampled alike."""
    num, w = cfg["numerics"], sweep.get("wave", {})
    t_end = w.get("t_end_ms", sweep["t_end_ms"])
    out = {"h_um": _as_list(w.get("h_um", num["wave"]["h_um"])),
           "max_events_per_ms": w.get("max_events_per_ms", num["wave"]["max_events_per_ms"]),
           "t_end_ms": t_end, "series": None}
    if sweep.get("series"):
        s = sweep["series"]
        n0 = _as_list(sweep.get("n", num["n"]))[0]
        dt = s.get("every", 1) * modal_step_s(cfg["geometries"][sweep["geometry"]], cfg["material"], n0)
        out["series"] = {"quantities": list(s["quantities"]), "t0_ms": s.get("t0_ms", 0.0),
                         "t1_ms": min(s.get("t1_ms", sweep["t_end_ms"]), t_end), "sample_dt_s": float(f"{dt:.12g}")}
    return out


def _resolved_wave(cfg: dict, sweep: dict) -> dict:
    """The wave solver's form of a sweep entry (wave_settings, and the common parts)."""
    w = wave_settings(cfg, sweep)
    return {"solver": "wave", **_common(cfg, sweep), "h_um": w["h_um"], "max_events_per_ms": w["max_events_per_ms"],
            "t_end_ms": w["t_end_ms"], "series": w["series"]}


def resolved_sweep(cfg: dict, sweep: dict, solver: str = DEFAULT_SOLVER) -> dict:
    """A sweep entry resolved for one solver, every default filled in (canonical form)."""
    if solver == "modal":
        return _resolved_modal(cfg, sweep)
    if solver == "wave":
        return _resolved_wave(cfg, sweep)
    raise ValueError(f"unknown solver {solver!r}; known: {SOLVERS}")


def solver_of(resolved: dict) -> str:
    """The solver a resolved sweep runs with ('modal' unless the sweep names another)."""
    return resolved.get("solver", DEFAULT_SOLVER)


def _digest(obj) -> str:
    blob = json.dumps(obj, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def sweep_id(resolved: dict) -> str:
    """Content hash of a resolved sweep: equal specs share one id (and one computation)."""
    return _digest(resolved)


def resolutions(resolved: dict) -> list[dict]:
    """The resolutions of a sweep in order, each {'key': file stem prefix, and its parameters}:
    modal {'N': N} ('N200'), wave {'h_um': h} ('h200um')."""
    if solver_of(resolved) == "wave":
        return [{"key": f"h{int(h)}um", "h_um": int(h)} for h in resolved["h_um"]]
    return [{"key": f"N{int(N)}", "N": int(N)} for N in resolved["N"]]


def _runs_at(resolved: dict, res: dict) -> list[dict]:
    if solver_of(resolved) == "wave":
        return [{"h_um": res["h_um"], "delta_e": de} for de in resolved["delta_e"]]
    return [{"N": res["N"], "n": n, "delta_e": de} for n in resolved["n"] for de in resolved["delta_e"]]


def sweep_runs(resolved: dict) -> list[dict]:
    """All runs of a sweep in a fixed order: for each resolution (N, then each n), each delta_e."""
    return [r for res in resolutions(resolved) for r in _runs_at(resolved, res)]


def sweep_chunks(resolved: dict, runs_per_job: int) -> list[dict]:
    """Split a sweep's runs into jobs: one resolution per job, at most runs_per_job runs each.
    A chunk is {'stem' (its file name, e.g. 'N200_c0'), the resolution's parameters, 'index', 'runs'}."""
    chunks = []
    for res in resolutions(resolved):
        runs = _runs_at(resolved, res)
        params = {k: v for k, v in res.items() if k != "key"}
        for c in range(0, len(runs), runs_per_job):
            k = c // runs_per_job
            chunks.append({"stem": f"{res['key']}_c{k}", **params, "index": k, "runs": runs[c:c + runs_per_job]})
    return chunks


def n_delta_e(spec) -> int:
    """Number of clearances of a (raw) delta_e spec, without expanding it."""
    return len(spec) if isinstance(spec, list) else int(spec["num"])


def sweep_size(cfg: dict, sweep: dict, solver: str = DEFAULT_SOLVER) -> tuple[int, int]:
    """(runs, simulate jobs) of a raw sweep entry for one solver, counted without expanding it."""
    num = cfg["numerics"]
    if solver == "wave":
        res = _as_list(sweep.get("wave", {}).get("h_um", num["wave"]["h_um"]))
        per = n_delta_e(sweep["delta_e"])
    else:
        res = _as_list(sweep.get("N", num["N"]))
        per = len(_as_list(sweep.get("n", num["n"]))) * n_delta_e(sweep["delta_e"])
    return len(res) * per, len(res) * math.ceil(per / num["runs_per_job"])


def figure_sweeps(cfg: dict, fig: str, solver: str | None = None) -> list[tuple[int, dict, str]]:
    """[(entry index, resolved sweep, sweep id)] of one figure for one solver (default: the
    figure's first), in the order of its config entry."""
    solver = solver or figure_solvers(cfg, fig)[0]
    out = []
    for i, sw in enumerate(cfg["figures"][fig]["sweeps"]):
        res = resolved_sweep(cfg, sw, solver)
        out.append((i, res, sweep_id(res)))
    return out


def all_sweeps(cfg: dict, figures=None) -> dict:
    """{sweep_id: resolved sweep} for the given figures (default: all) under each of their
    solvers, order-stable."""
    out = {}
    for fig in figures or sorted(cfg["figures"]):
        for solver in figure_solvers(cfg, fig):
            for _, res, sid in figure_sweeps(cfg, fig, solver):
                out.setdefault(sid, res)
    return out


def config_hash(cfg: dict) -> str:
    """Content hash of a validated configuration, the `limits` (which change no result) aside."""
    return _digest({k: v for k, v in cfg.items() if k != "limits"})


def figure_hash(cfg: dict, fig: str, solver: str | None = None) -> str:
    """Content hash of everything figure `fig` (under `solver`) is drawn from: its entry, its
    resolved sweeps and the analysis settings.  Recorded in the figure's files; `snakemake
    --report` compares it."""
    return _digest({"figure": fig, "entry": cfg["figures"][fig], "solver": solver or figure_solvers(cfg, fig)[0],
                    "sweeps": [res for _, res, _ in figure_sweeps(cfg, fig, solver)], "analysis": cfg["analysis"]})


def with_overrides(cfg: dict, **changes) -> dict:
    """Deep copy of cfg with top-level sections updated (for tests and the CLI), validated."""
    from cylimpact.config.validation import validate_config

    new = copy.deepcopy(cfg)
    for section, values in changes.items():
        new.setdefault(section, {}).update(values)
    return validate_config(new)
