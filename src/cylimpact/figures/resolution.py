"""Solver-generic identity, resolution labels and grouping keys of runs, table rows and sweeps.

A run is identified by delta_e and its solver's resolution (solvers.base.Run.identity): the
modal method by N, n and detection, the wave solver by its cell width h_um (um).  The figures
print, group and sort runs through these helpers instead of reading N, n or detection, so the
same figure module draws either solver.  Everything here is pure (no matplotlib).

Accepted inputs: a `Run`, a mapping (run params, an analysis-table row as dict or pandas
Series, the attributes of a spectra group) or, for the sweep functions, a resolved sweep.
Tables written before the solver columns existed (no `solver`, no `h_um`) read as modal.
"""

from __future__ import annotations

import math

MODAL, WAVE = "modal", "wave"


def _nan(v) -> bool:
    try:
        return v is None or (isinstance(v, float) and math.isnan(v)) or bool(v != v)
    except (TypeError, ValueError):
        return False


def _get(x, key, default=None):
    try:
        v = x.get(key, default)
    except AttributeError:
        return default
    return default if _nan(v) else v


def identity_of(x) -> dict:
    """{delta_e, solver, N, n, detection, h_um} of a Run, run params, table row or spectra attrs.

    Modal: N, n int (NaN when absent), detection str, h_um NaN.  Wave: N, n NaN, detection '',
    h_um int (from h_um, or from the params' h_m in m)."""
    if hasattr(x, "identity") and hasattr(x, "params"):
        return x.identity()
    nan = float("nan")
    solver = _get(x, "solver")
    h_um = _get(x, "h_um")
    if h_um is None and _get(x, "h_m") is not None:
        h_um = round(float(_get(x, "h_m")) * 1e6)
    if not isinstance(solver, str) or not solver:
        solver = WAVE if h_um is not None else MODAL
    de = _get(x, "delta_e")
    out = {"delta_e": float(de) if de is not None else nan, "solver": solver}
    if solver == WAVE:
        out.update(N=nan, n=nan, detection="", h_um=int(round(float(h_um))) if h_um is not None else nan)
    else:
        N, n = _get(x, "N"), _get(x, "n")
        out.update(N=int(N) if N is not None else nan, n=int(n) if n is not None else nan,
                   detection=str(_get(x, "detection", "")), h_um=nan)
    return out


def solver_of(x) -> str:
    """'modal' or 'wave' of a run, row, attrs or resolved sweep."""
    if isinstance(x, dict) and "radii" in x:                   # a resolved sweep
        return x.get("solver", MODAL)
    return identity_of(x)["solver"]


def h_mm(h_um) -> str:
    """'0.2' for 200 um (the cell width in mm, shortest exact form)."""
    return f"{float(h_um) / 1000:g}"


def resolution_label(x, detection: bool = True) -> str:
    """'N = 200, n = 100 (refined)' (modal) or 'h = 0.2 mm' (wave) of a run, row or attrs."""
    i = identity_of(x)
    if i["solver"] == WAVE:
        return f"h = {h_mm(i['h_um'])} mm"
    txt = f"N = {i['N']}, n = {i['n']}"
    return txt + (f" ({i['detection']})" if detection and i["detection"] else "")


def resolution_key(x) -> tuple:
    """A hashable key grouping the runs of one resolution: ('modal', N, n, detection) / ('wave', h_um)."""
    i = identity_of(x)
    if i["solver"] == WAVE:
        return (WAVE, i["h_um"])
    return (MODAL, i["N"], i["n"], i["detection"])


def coarse_to_fine(x) -> float:
    """A sort key ordering resolutions from coarse to fine: N ascending, h descending."""
    i = identity_of(x)
    return -float(i["h_um"]) if i["solver"] == WAVE else float(i["N"])


def _join(values) -> str:
    return ", ".join(map(str, values))


def sweep_resolution_text(spec: dict) -> str:
    """'N = 1, 2, 40, n = 100, refined events' (modal) or 'h = 4, 2, 1 mm' (wave) of a resolved sweep."""
    if spec.get("solver", MODAL) == WAVE:
        return f"h = {', '.join(h_mm(h) for h in spec['h_um'])} mm"
    return f"N = {_join(spec['N'])}, n = {_join(spec['n'])}, {spec['detection']} events"


def solver_text(spec: dict) -> str:
    """Which solver made a sweep and at which resolution, for a figure title:
    'modal method (N = 200, n = 100, refined events)' or
    'wave solver (exact transport, h = 0.2 mm, energy-conserving contact)'."""
    if spec.get("solver", MODAL) == WAVE:
        return f"wave solver (exact transport, {sweep_resolution_text(spec)}, energy-conserving contact)"
    return f"modal method ({sweep_resolution_text(spec)})"


def merged_spec(specs: list[dict]) -> dict:
    """The first spec with the resolution lists of all (same solver) specs merged, for a caption
    covering several sweeps: wave h in first-seen order; modal N and n sorted, detections joined
    with '/'."""
    out = dict(specs[0])
    if out.get("solver", MODAL) == WAVE:
        out["h_um"] = list(dict.fromkeys(h for s in specs for h in s["h_um"]))
    else:
        out["N"] = sorted(set().union(*[s["N"] for s in specs]))
        out["n"] = sorted(set().union(*[s["n"] for s in specs]))
        out["detection"] = "/".join(dict.fromkeys(s["detection"] for s in specs))
    return out
