"""The sweeps of the dynamics stage's convergence study (`snakemake dynamics`), from the configuration.

The study runs the first sweep of the figures whose needs include 'fsle' (Fig 16: the paper's named
clearances) at the resolutions of `analysis.dynamics.convergence` (its keys replace the sweep's:
N, n, max_events_per_ms, a solver block such as `wave: {h_um: [...]}` merged into the sweep's own
block, optionally delta_e), once per solver of that figure, and once more per entry of its
`variants` (each merged into the study's entry the same way, under the solvers whose block it names,
e.g. `{wave: {switch: substep}}`: the wave solver's sub-step switch).  Its `settings` replace keys of
`analysis.dynamics` for the study's pair jobs alone (`study_analysis`).  A sweep of a piecewise
isometry with more than one resolution runs by clearance (`clearance_groups`: every resolution of a
clearance in one job, so that their pairs start on common levels).  Planning only: nothing here
imports numerics.
"""

from __future__ import annotations

from cylimpact.config.layout import convergence_paths
from cylimpact.config.schema import figure_needs
from cylimpact.config.sweeps import _digest, figure_solvers, resolved_sweep, sweep_chunks, sweep_id
from cylimpact.solvers import registry

FSLE_NEED = "fsle"
STUDY_ONLY = ("variants", "settings")      # keys of analysis.dynamics.convergence that are no sweep keys


def _merged(base: dict, over: dict) -> dict:
    """base with the keys of over (a dict merged into a dict of the same key)."""
    out = dict(base)
    for k, v in over.items():
        out[k] = {**out[k], **v} if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def fsle_figures(cfg: dict) -> list[str]:
    """The configured figures that read the dynamics stage's lambda(delta) (need 'fsle')."""
    needs = figure_needs()
    return [f for f in sorted(cfg["figures"]) if FSLE_NEED in needs.get(f, ())]


def convergence_entry(cfg: dict) -> dict | None:
    """The raw sweep entry of the convergence study (None: no figure needs 'fsle')."""
    figs = fsle_figures(cfg)
    if not figs:
        return None
    conv = {k: v for k, v in (cfg["analysis"]["dynamics"].get("convergence") or {}).items() if k not in STUDY_ONLY}
    base = _merged(dict(cfg["figures"][figs[0]]["sweeps"][0]), conv)
    base.pop("label", None)
    return base


def convergence_variants(cfg: dict) -> list:
    """analysis.dynamics.convergence.variants: extra entries merged into the study's (default none)."""
    return list((cfg["analysis"]["dynamics"].get("convergence") or {}).get("variants") or [])


def study_analysis(cfg: dict) -> dict:
    """analysis.dynamics for the study's pair jobs: its keys with convergence.settings replacing them."""
    dyn = cfg["analysis"]["dynamics"]
    return {**dyn, **((dyn.get("convergence") or {}).get("settings") or {})}


def convergence_sweeps(cfg: dict) -> dict:
    """{sweep id: resolved sweep} of the convergence study, one per solver of its figure (in
    numerics.solvers order)."""
    entry = convergence_entry(cfg)
    if entry is None:
        return {}
    out = {}
    solvers = figure_solvers(cfg, fsle_figures(cfg)[0])
    for solver in solvers:
        res = resolved_sweep(cfg, entry, solver)
        out[sweep_id(res)] = res
    for var in convergence_variants(cfg):
        named = [s for s in solvers if s in var] or solvers
        for solver in named:
            res = resolved_sweep(cfg, _merged(entry, var), solver)
            out.setdefault(sweep_id(res), res)
    return out


def grouped(resolved) -> bool:
    """Whether a convergence sweep runs by clearance: a piecewise isometry with several resolutions."""
    spec = registry.spec_of(resolved)
    return bool(spec.piecewise_isometry) and len(spec.resolutions(resolved)) > 1


def clearance_groups(resolved, batch) -> list[dict]:
    """The jobs of a grouped sweep: one per clearance, {'stem': 'g<k>', 'delta_e', 'runs': [{'run': its
    index in the sweep (chunks in run order, as the simulate stage numbers them), run dict ...}]}, the
    runs coarse to fine."""
    spec = registry.spec_of(resolved)
    groups, index = {}, 0
    for chunk in sweep_chunks(resolved, batch):
        for r in chunk["runs"]:
            groups.setdefault(round(float(r["delta_e"]), 9), []).append({"run": index, **r})
            index += 1
    out = []
    for k, (de, runs) in enumerate(sorted(groups.items())):
        runs = sorted(runs, key=lambda r: spec.fineness(spec.identity(spec.run_params(resolved, r))))
        out.append({"stem": f"g{k}", "delta_e": de, "runs": runs})
    return out


def convergence_files(cfg: dict) -> tuple[str, str] | None:
    """(convergence.csv, convergence_curves.h5) of this configuration's study (None: no study): under a
    key of its sweep ids and settings, so that a study made from another configuration is never read
    (nor rebuilt by a plain `snakemake`)."""
    sweeps = convergence_sweeps(cfg)
    if not sweeps:
        return None
    return convergence_paths(_digest({"sweeps": sorted(sweeps), "dynamics": cfg["analysis"]["dynamics"]}))
