"""The dynamics stage on one run: lambda(delta) of a twin's pairs, and its convergence in resolution.

`analyse_pairs(twin, settings, t_end_s, step_s, quantised)` drives a twin of the run's solver
(`SolverSpec.twin`: its reference is the run, from rest; protocol of `analysis.fsle`) and returns one
row of ``fsle.csv`` (`FSLE_COLUMNS`) and the run's arrays for ``fsle_curves.h5``
(`FSLE_ARRAYS`).  `convergence(results)` compares the two finest resolutions of one clearance.
Decisions and measured costs: docs/methods/dynamics.md §7-8.

Protocol (times in s, settings in ms as in config `analysis.dynamics`):

1. The reference alone runs to ``t_first_ms`` (the copy is reset onto it).
2. For a piecewise isometry (`SolverSpec.piecewise_isometry`: the wave solver) the quantisation
   scale delta_q there (`fsle.quantisation_scale`: ``dq_dirs`` directions ``dq_spacing_ms`` apart,
   window ``dq_window_ms`` (= t_cap_ms in the configs: below delta_q no pair can change at all),
   scanned from delta_min (delta_q = delta_min: a switch moves at the bottom of the ladder already));
   levels below it are not read.
3. ``pairs_per_start`` pairs per initial separation (`fsle.finite_size_lyapunov`) on the ladder ``delta_min`` r^n up to
   ``delta_max`` (r = ``ratio``), the same ladder for every solver and resolution, so that
   lambda(delta_n) of two resolutions compare level by level.  Pair k starts at
   t_first + k (t_end - t_first) / n_pairs (or when pair k - 1 ends, if later), so the starts
   cover [t_first, t_end] (t_end: the sweep's t_end_ms); each runs until its separation reaches
   the top of the ladder or for ``t_cap_ms``.  Initial separations cycle over ``starts``
   ((J/m)^(1/2)), or for a piecewise isometry over ``starts_delta_q`` x delta_q, each moved to the
   nearest level of the ladder (those at or above its top dropped).
4. Verdict `fsle.fsle_verdict` with ``min_visits``, ``n_sigma``, ``rtol``, ``min_decades``, except
   that levels the pairs left only by jumps (lambda = inf) make a 'regular' reading 'no plateau'
   (`stage_verdict`: fsle_verdict does not read them, their batch error being undefined), and a
   'regular' reading whose bound (max of lambda + n_sigma err over the levels read) exceeds
   ``regular_bound_per_s`` is 'undetermined' (the pairs were too few or too short to bound lambda).
5. Settling (`transient.settling_time`, config analysis.settling) of the reference's events up
   to the end of the last pair: ``settled_by_first`` says whether the motion had settled by
   t_first (the criterion's cap is half that record).

Convergence (`convergence`): a method's answer at one clearance is read where lambda(delta) no
longer changes between its two finest resolutions.  Levels admissible at both (visited by
>= min_visits pairs, at or above both delta_q; jump levels included) *agree* when both values are finite and
|lambda_a - lambda_b| <= ``conv_sigmas`` (2) x sqrt(err_a^2 + err_b^2).  The converged range is
the longest run of agreeing levels among the levels admissible at both (levels admissible at
neither or one carry no evidence and do not break it), from the lower edge of its first to the
upper edge of its last level.  On that range each of the two resolutions gets its verdict
(`stage_verdict`, the other levels not read); the answer is 'chaotic at scales >= delta*
(lambda = ...)' when both find a plateau there; 'regular' when both read regular there, the range
starts at the smallest scale read at both, and each resolution reads regular on all its levels
(no growth and no jump at any scale: lambda -> 0 at the largest scales alone is the saturation of
any separation, chaotic or not); else 'not converged' (also when no level agrees, or fewer than
two resolutions ran).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from cylimpact.analysis.chaos import largest_lyapunov
from cylimpact.analysis.fsle import (FSLEResult, VERDICT_RULE, _admissible, finite_size_lyapunov, fsle_verdict,
                                     ladder, quantisation_scale)
from cylimpact.analysis.transient import settling_time

#: Defaults of config `analysis.dynamics` (config/config.yaml holds the same; times in ms).
DYNAMICS_DEFAULTS = {"t_first_ms": 300.0, "pairs_per_start": 10, "t_cap_ms": 10.0, "delta_min": 1e-8, "delta_max": 0.5,
                     "ratio": 2.0, "starts": [1e-8, 1e-6, 1e-4, 1e-2], "starts_delta_q": [3.0, 30.0, 300.0],
                     "n_batches": 5, "min_visits": 10, "n_sigma": 3.0, "rtol": 0.25, "min_decades": 1.0,
                     "regular_bound_per_s": 100.0, "dq_window_ms": 10.0, "dq_dirs": 2, "dq_spacing_ms": 5.0, "conv_sigmas": 2.0, "seed": 0,
                     "benettin_ms": 0.0, "benettin_renorm_ms": 0.2, "benettin_d0": 1e-9}

#: fsle.csv: column -> unit (docs/schema.md lists the same).
FSLE_COLUMNS = {
    "run": "index of the run in the sweep (simulation order)",
    "delta_e": "m^3/N", "N": "modes per cylinder (modal; NaN for wave)", "n": "step divisor (modal)",
    "detection": "modal event detection ('' for wave)", "solver": "modal | wave",
    "h_um": "um, cell width (wave; NaN for modal)",
    "status": "twin status: complete, or why the reference stopped",
    "t_first_s": "s, first pair's start", "t_last_start_s": "s, last pair's start",
    "t_end_s": "s, end of the last pair", "n_pairs": "pairs run", "reached_top": "pairs whose separation reached the top",
    "step_s": "s, the distance is read every step", "t_cap_s": "s, longest pair",
    "delta_q": "(J/m)^(1/2), quantisation scale (NaN: not a piecewise isometry; inf: nothing moved)",
    "delta_q_lo": "(J/m)^(1/2), smallest direction's delta_q", "delta_q_hi": "(J/m)^(1/2), largest",
    "n_admissible": "levels visited by >= min_visits pairs at or above delta_q",
    "positive_levels": "admissible levels with lambda > n_sigma errors",
    "verdict": "chaotic | regular | no plateau | undetermined | not measured",
    "plateau_lo": "(J/m)^(1/2), delta* (lower edge of the plateau; NaN: none)",
    "plateau_hi": "(J/m)^(1/2), upper edge of the plateau",
    "plateau_lambda_per_s": "1/s, pooled lambda on the plateau", "plateau_err_per_s": "1/s, its batch error",
    "lambda_first_per_s": "1/s, lambda of the lowest admissible level", "lambda_first_err_per_s": "1/s",
    "text": "the verdict in words",
    "t_settled_s": "s, settled start of the reference's events up to t_end_s", "settled_by_first": "bool",
}

#: fsle_curves.h5: per-run array -> unit (levels: L; per level: L-1; per batch (B, L-1); per pair P).
FSLE_ARRAYS = {
    "levels": "(J/m)^(1/2), delta_n (level n is [delta_n, delta_n+1))",
    "lam": "1/s, lambda(delta_n) = ln r exits / time_in", "err": "1/s, batch error (floored at ln r / time_in)",
    "mean_T": "s, mean exit time <T_r>", "exits": "1, pairs that left the level upwards",
    "visits": "1, pairs counted in the level", "time_in": "s, time spent in the level (censored included)",
    "censored": "1, visits that never left", "incomparable": "1, fraction of time_in not comparable",
    "exits_b": "1, exits per batch (B, L-1)", "time_b": "s, time_in per batch (B, L-1)",
    "starts": "(J/m)^(1/2), initial separation of each pair", "t_start": "s, start of each pair",
    "t_end": "s, end of each pair", "reached_top": "1, the pair reached the top of the ladder",
    "dq_per_direction": "(J/m)^(1/2), delta_q of each direction (empty: not measured)",
}


def dynamics_settings(analysis: dict | None) -> dict:
    """config analysis.dynamics with the defaults filled in."""
    return {**DYNAMICS_DEFAULTS, **((analysis or {}).get("dynamics") or {})}


def verdict_rule(settings: dict) -> dict:
    return {k: settings[k] for k in VERDICT_RULE}


def common_ladder(settings: dict) -> np.ndarray:
    """delta_min r^n up to delta_max: every run's levels ((J/m)^(1/2))."""
    return ladder(float(settings["delta_min"]), float(settings["delta_max"]), float(settings["ratio"]))


def snapped_starts(values, levels) -> np.ndarray:
    """Each value moved to the nearest level (log scale) below the top; duplicates kept in order."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v) & (v > 0)]
    idx = np.clip(np.rint(np.log(v / levels[0]) / np.log(levels[1] / levels[0])).astype(int), 0, levels.size - 1)
    idx = idx[idx < levels.size - 1]
    return levels[idx]


def max_pairs(settings: dict, quantised: bool | None = None) -> int:
    """Pairs of a run: pairs_per_start x the initial separations (None: the larger of both lists)."""
    lists = {False: settings["starts"], True: settings["starts_delta_q"]}
    n = max(len(v) for v in lists.values()) if quantised is None else len(lists[bool(quantised)])
    return int(settings["pairs_per_start"]) * n


def pair_span_s(settings: dict, t_end_s: float, n_pairs: int | None = None) -> tuple[float, float, float]:
    """(t_first, spacing, latest end) of n_pairs pairs (default `max_pairs`) (s): starts spread over
    [t_first, t_end]; the twin must run to the latest end (every pair back to back at t_cap, after
    the delta_q directions)."""
    t_first = float(settings["t_first_ms"]) * 1e-3
    if not t_end_s > t_first:
        raise ValueError(f"the run ends at {t_end_s * 1e3:g} ms, not after analysis.dynamics.t_first_ms = "
                         f"{t_first * 1e3:g}: the pairs need a window of starts")
    n = int(n_pairs or max_pairs(settings))
    spacing = (t_end_s - t_first) / n
    dq = (int(settings["dq_dirs"]) - 1) * float(settings["dq_spacing_ms"]) * 1e-3 + float(settings["dq_window_ms"]) * 1e-3
    t_cap = float(settings["t_cap_ms"]) * 1e-3
    extra = float(settings.get("benettin_ms", 0.0)) * 1e-3
    return t_first, spacing, t_first + dq + n * max(spacing, t_cap) + t_cap + extra


def _dq(twin, settings, levels, quantised):
    if not quantised:
        return np.nan, np.zeros(0)
    q = quantisation_scale(twin, float(settings["dq_window_ms"]) * 1e-3, n_dirs=int(settings["dq_dirs"]),
                           spacing=float(settings["dq_spacing_ms"]) * 1e-3, d_lo=float(levels[0]),
                           d_hi=float(levels[-1]), seed=int(settings["seed"]))
    return float(q.delta_q), q.per_direction


def start_twin(twin, settings: dict, t_end_s: float, quantised: bool) -> tuple[float, np.ndarray]:
    """Steps 1-2 of the protocol: the reference alone to t_first, then delta_q there for a piecewise
    isometry.  Returns (delta_q, per-direction values) ((J/m)^(1/2); NaN, () otherwise)."""
    s = {**DYNAMICS_DEFAULTS, **settings}
    levels = common_ladder(s)
    getattr(twin, "advance_reference", twin.advance)(pair_span_s(s, t_end_s)[0])
    return _dq(twin, s, levels, quantised)


def pair_starts(settings: dict, quantised: bool, dq_starts: float) -> np.ndarray:
    """The initial separations ((J/m)^(1/2), ladder levels): ``starts``, or for a piecewise isometry
    ``starts_delta_q`` x dq_starts (delta_q = inf: none below the top); the top level alone if none."""
    s = {**DYNAMICS_DEFAULTS, **settings}
    levels = common_ladder(s)
    if quantised:
        starts = (snapped_starts(np.asarray(s["starts_delta_q"], float) * dq_starts, levels)
                  if np.isfinite(dq_starts) else levels[:0])
    else:
        starts = snapped_starts(s["starts"], levels)
    return starts if starts.size else levels[-2:-1]


def run_pairs(twin, settings: dict, t_end_s: float, step_s: float, quantised: bool, dq: float, per_dir,
              settling: dict | None = None, dq_starts: float | None = None) -> tuple[dict, dict]:
    """Steps 3-5 of the protocol on a twin after `start_twin`: the pairs, the verdict, settling, and
    (``benettin_ms`` > 0) the Benettin exponent after the last pair.  dq_starts: the delta_q the
    initial separations are multiples of (default: this run's dq; the convergence study passes the
    largest of a clearance's resolutions).  Returns the row and arrays as `analyse_pairs`."""
    s = {**DYNAMICS_DEFAULTS, **settings}
    levels = common_ladder(s)
    starts = pair_starts(s, quantised, dq if dq_starts is None else dq_starts)
    n_pairs = max(int(s["pairs_per_start"]) * starts.size, int(s["n_batches"]))
    spacing = pair_span_s(s, t_end_s, n_pairs)[1]
    t_now = float(getattr(twin, "t", getattr(twin, "time", 0.0)))
    res = finite_size_lyapunov(twin, levels, n_pairs, float(step_s), float(s["t_cap_ms"]) * 1e-3,
                               starts=starts, t_first=t_now, spacing=spacing, n_batches=int(s["n_batches"]),
                               delta_q=dq, seed=int(s["seed"]))
    v = stop_text(stage_verdict(res, s), twin)
    row = _row(res, v, twin, s, dq, per_dir, step_s, settling)
    if float(s["benettin_ms"]) > 0:
        row.update(benettin(twin, s, float(res.t_end.max()) if res.t_end.size else t_now))
    return row, result_arrays(res, per_dir)


def analyse_pairs(twin, settings: dict, t_end_s: float, step_s: float, quantised: bool,
                  settling: dict | None = None) -> tuple[dict, dict]:
    """One run's fsle row (FSLE_COLUMNS without run and identity) and arrays (module docstring).

    twin: fresh twin at t = 0 recording its reference's events (``events()``, ``status``);
    t_end_s: end of the window of starts (the sweep's t_end_ms, s); step_s: the solver's
    `fsle_step_s`; quantised: its `piecewise_isometry`; settling: config analysis.settling."""
    dq, per_dir = start_twin(twin, settings, t_end_s, quantised)
    return run_pairs(twin, settings, t_end_s, step_s, quantised, dq, per_dir, settling)


def largest_finite(values) -> float:
    """The largest finite value (inf if any is inf: nothing moved below the top; NaN if none)."""
    v = np.asarray(values, float)
    if np.any(np.isposinf(v)):
        return np.inf
    v = v[np.isfinite(v)]
    return float(v.max()) if v.size else np.nan


def analyse_group(twins: list, settings: dict, t_end_s: float, step_s: float, quantised: bool,
                  settling: dict | None = None) -> list:
    """The runs of one clearance at several resolutions (the convergence study), started on common
    levels: every twin's delta_q first, then each twin's pairs at ``starts_delta_q`` x the largest
    of them (`largest_finite`), so that the resolutions' lambda(delta) share their levels (their own
    delta_q still bounds the levels each reads).  Returns [(row, arrays)] in the twins' order."""
    started = [start_twin(tw, settings, t_end_s, quantised) for tw in twins]
    dq_starts = largest_finite([dq for dq, _ in started]) if quantised else np.nan
    out = []
    for tw, (dq, per_dir) in zip(twins, started):
        row, arr = run_pairs(tw, settings, t_end_s, step_s, quantised, dq, per_dir, settling, dq_starts=dq_starts)
        out.append(({**row, "dq_starts": dq_starts}, arr))
    return out


def stop_text(v: dict, twin) -> dict:
    """The verdict with the twin's stop named when its reference stopped (status not complete:
    the chatter guard), with the time it stopped at (the twin's clock runs on to the pair's
    start, so t_end_s does not say it)."""
    status = str(getattr(twin, "status", "complete"))
    if status == "complete":
        return v
    t_stop = getattr(twin, "t_stop", None)
    at = f" at {float(t_stop) * 1e3:.4g} ms" if t_stop is not None else ""
    return {**v, "text": f"the twin stopped ({status}{at}); {v['text']}"}


#: Extra fsle.csv columns of the convergence study's runs (benettin_ms > 0; docs/schema.md).
BENETTIN_COLUMNS = {
    "benettin_per_s": "1/s, Benettin (tangent) exponent of the twin after the last pair (chaos.largest_lyapunov)",
    "benettin_err_per_s": "1/s, its batch error", "benettin_t0_s": "s, start of its window",
    "benettin_t1_s": "s, end of its window",
}
#: Extra column of a clearance's runs started on common levels (analyse_group).
GROUP_COLUMNS = {"dq_starts": "(J/m)^(1/2), the delta_q the starts are multiples of (the largest of the clearance's resolutions)"}


def benettin(twin, settings: dict, t0: float) -> dict:
    """The Benettin exponent of the twin over [t0, t0 + benettin_ms] (renormalised every
    benettin_renorm_ms at d = benettin_d0, the first 10 intervals discarded, 10 batches); NaN when
    the twin has stopped."""
    s = {**DYNAMICS_DEFAULTS, **settings}
    T, tau = float(s["benettin_ms"]) * 1e-3, float(s["benettin_renorm_ms"]) * 1e-3
    out = {"benettin_per_s": np.nan, "benettin_err_per_s": np.nan, "benettin_t0_s": t0, "benettin_t1_s": t0 + T}
    if str(getattr(twin, "status", "complete")) != "complete":
        return out
    getattr(twin, "advance_reference", twin.advance)(t0)
    r = largest_lyapunov(twin, T, tau, d0=float(s["benettin_d0"]), t_start=t0, n_discard=10, n_batches=10,
                         seed=int(s["seed"]))
    if str(getattr(twin, "status", "complete")) == "complete":
        out.update(benettin_per_s=float(r.lam), benettin_err_per_s=float(r.err))
    return out


def jump_levels(res: FSLEResult, settings: dict) -> np.ndarray:
    """Levels visited by >= min_visits pairs at or above delta_q that pairs only left by jumps
    (lambda = inf: exits in zero time, a moved switch of a piecewise isometry)."""
    with np.errstate(invalid="ignore"):
        return (res.visits >= int(settings["min_visits"])) & (res.levels[:-1] >= np.nan_to_num(res.delta_q)) \
            & np.isposinf(res.lam)


def stage_verdict(res: FSLEResult, settings: dict) -> dict:
    """`fsle.fsle_verdict`, except that a 'regular' reading is 'no plateau' where pairs jumped over
    levels (`jump_levels`: fsle_verdict does not read those levels, their batch error being
    undefined; a separation that jumps is not lambda = 0)."""
    s = {**DYNAMICS_DEFAULTS, **settings}
    v = fsle_verdict(res, verdict_rule(s), unit="1/s")
    jumps = jump_levels(res, s)
    if v["verdict"] == "regular" and jumps.any():
        i = np.flatnonzero(jumps)
        v = {**v, "verdict": "no plateau",
             "text": f"no plateau: the separation jumps (lambda = inf) at {i.size} levels ({res.levels[i[0]]:.3g} .. "
                     f"{res.levels[i[-1] + 1]:.3g}); the other levels read {v['text']}"}
    elif v["verdict"] == "regular":
        ok = admissible(res, s)
        bound = float(np.nanmax(res.lam[ok] + float(s["n_sigma"]) * res.err[ok]))
        if bound > float(s["regular_bound_per_s"]):
            v = {**v, "verdict": "undetermined",
                 "text": f"undetermined: no level positive, but only lambda < {bound:.3g} 1/s (more than "
                         f"regular_bound_per_s = {float(s['regular_bound_per_s']):g}: too few or too short pairs)"}
    return v


def _first_admissible(res, s):
    ok = admissible(res, s)
    if not ok.any():
        return np.nan, np.nan
    i = int(np.flatnonzero(ok)[0])
    return float(res.lam[i]), float(res.err[i])


def _row(res, v, twin, s, dq, per_dir, step_s, settling) -> dict:
    t_end = float(res.t_end.max()) if res.t_end.size else float(s["t_first_ms"]) * 1e-3
    st = _settling(twin, t_end, settling)
    pl = v["plateau"] or {}
    fin = per_dir[np.isfinite(per_dir)] if per_dir.size else per_dir
    lam0, err0 = _first_admissible(res, s)
    return {"status": str(getattr(twin, "status", "complete")), "t_first_s": float(res.t_start.min()),
            "t_last_start_s": float(res.t_start.max()), "t_end_s": t_end, "n_pairs": res.n_pairs,
            "reached_top": int(res.reached_top.sum()), "step_s": float(step_s),
            "t_cap_s": float(s["t_cap_ms"]) * 1e-3, "delta_q": dq,
            "delta_q_lo": float(fin.min()) if fin.size else np.nan,
            "delta_q_hi": float(fin.max()) if fin.size else np.nan,
            "n_admissible": v["n_admissible"], "positive_levels": v["positive_levels"], "verdict": v["verdict"],
            "plateau_lo": pl.get("delta_lo", np.nan), "plateau_hi": pl.get("delta_hi", np.nan),
            "plateau_lambda_per_s": pl.get("lam", np.nan), "plateau_err_per_s": pl.get("err", np.nan),
            "lambda_first_per_s": lam0, "lambda_first_err_per_s": err0, "text": v["text"],
            "t_settled_s": st[0], "settled_by_first": bool(st[1] and st[0] <= float(res.t_start.min()) + 1e-12)}


def _settling(twin, t_end, settling):
    """(settled start, settled) of the reference's events over [0, t_end]."""
    ev = twin.events() if hasattr(twin, "events") else {"time": []}
    if not len(ev["time"]) or t_end <= 0:
        return np.nan, False
    kw = {}
    if settling:
        kw = {"window_s": float(settling["window_ms"]) * 1e-3, "rate_tol": settling["rate_tol"],
              "energy_tol": settling["energy_tol"], "energy_floor": settling["energy_floor"],
              "max_fraction": settling["max_fraction"]}
    st = settling_time(ev, t_end, **kw)
    return float(st.t_start_s), bool(st.settled)


# --------------------------------------------------------------------------- stored results

def result_arrays(res: FSLEResult, dq_per_direction=()) -> dict:
    """The arrays of fsle_curves.h5 (FSLE_ARRAYS) of one result."""
    out = {k: np.asarray(getattr(res, k), float) for k in FSLE_ARRAYS if hasattr(res, k)}
    out["reached_top"] = np.asarray(res.reached_top, float)
    out["dq_per_direction"] = np.asarray(dq_per_direction, float)
    return out


def result_from_arrays(a: dict, delta_q: float, step_s: float = np.nan) -> FSLEResult:
    """An FSLEResult (without crossings) from the stored arrays: what `fsle_verdict` and `pooled` read."""
    lv = np.asarray(a["levels"], float)
    return FSLEResult(lv, float(lv[1] / lv[0]), np.asarray(a["lam"], float), np.asarray(a["err"], float),
                      np.asarray(a["mean_T"], float), np.asarray(a["exits"]).astype(int),
                      np.asarray(a["visits"]).astype(int), np.asarray(a["time_in"], float),
                      np.asarray(a["censored"]).astype(int), np.asarray(a["incomparable"], float),
                      np.asarray(a["exits_b"], float), np.asarray(a["time_b"], float),
                      np.zeros((0, lv.size)), np.asarray(a["starts"], float), np.asarray(a["t_start"], float),
                      np.asarray(a["t_end"], float), np.asarray(a["reached_top"]).astype(bool), float(step_s), "state",
                      float(delta_q))


def admissible(res: FSLEResult, settings: dict) -> np.ndarray:
    """Levels visited by >= min_visits pairs, at or above delta_q, with a finite error (what
    `fsle.fsle_verdict` reads)."""
    return _admissible(res, verdict_rule({**DYNAMICS_DEFAULTS, **settings}), None)


def restricted(res: FSLEResult, keep) -> FSLEResult:
    """The result with the levels outside `keep` unvisited (so that no verdict reads them)."""
    return dataclasses.replace(res, visits=np.where(keep, res.visits, 0))


# --------------------------------------------------------------------------- convergence

#: Classes of a converged answer (the report's vocabulary).
CONVERGED_CLASSES = ("chaotic", "regular", "not converged")


def agreeing_levels(a: FSLEResult, b: FSLEResult, settings: dict):
    """(admissible at both, agreeing) masks over the levels of two results on the same ladder."""
    if a.levels.size != b.levels.size or not np.allclose(a.levels, b.levels, rtol=1e-9):
        raise ValueError("the two resolutions were measured on different ladders")
    both = (admissible(a, settings) | jump_levels(a, settings)) & (admissible(b, settings) | jump_levels(b, settings))
    with np.errstate(invalid="ignore"):
        close = np.abs(a.lam - b.lam) <= float(settings["conv_sigmas"]) * np.hypot(a.err, b.err)
    return both, both & np.isfinite(a.lam) & np.isfinite(b.lam) & close


def converged_range(both, agree):
    """(first, last) level index of the longest run of agreeing levels among those admissible at
    both (ties: the smallest scales), or None."""
    idx = np.flatnonzero(both)
    best, cur = None, []
    for i in idx:
        if agree[i]:
            cur.append(int(i))
            if best is None or len(cur) > best[1] - best[0] + 1:
                best = (cur[0], cur[-1])
        else:
            cur = []
    return best


def _not_converged(reason, tried):
    return {"class": "not converged", "lo": np.nan, "hi": np.nan, "lam": np.nan, "err": np.nan,
            "text": f"not converged ({reason}; resolutions tried: {tried})"}


def convergence(results: list, settings: dict, labels: list) -> dict:
    """The converged answer of one method at one clearance from its results, coarse to fine
    (module docstring).  labels: the resolutions' names ('N = 200', 'h = 0.1 mm'), same order.
    Returns dict(class, lo, hi ((J/m)^(1/2)), lam, err (1/s; NaN unless chaotic), text, and per
    level the masks 'both' and 'agree' of the two finest)."""
    s = {**DYNAMICS_DEFAULTS, **settings}
    tried = ", ".join(labels) if labels else "none"
    if len(results) < 2:
        return {**_not_converged("fewer than two resolutions", tried), "both": None, "agree": None}
    a, b = results[-2], results[-1]
    both, agree = agreeing_levels(a, b, s)
    rng = converged_range(both, agree)
    extra = {"both": both, "agree": agree}
    if rng is None:
        why = ("no level admissible at both finest" if not both.any()
               else f"lambda(delta) of {labels[-2]} and {labels[-1]} differ beyond {s['conv_sigmas']:g} errors "
                    f"at every level admissible at both")
        return {**_not_converged(why, tried), **extra}
    i0, i1 = rng
    keep = np.zeros(both.size, bool)
    keep[i0:i1 + 1] = True
    lo, hi = float(a.levels[i0]), float(a.levels[i1 + 1])
    va, vb = stage_verdict(restricted(a, keep), s), stage_verdict(restricted(b, keep), s)
    span = f"{lo:.3g}–{hi:.3g} (J/m)^½"
    if va["verdict"] == vb["verdict"] == "chaotic":
        pl = vb["plateau"]
        return {"class": "chaotic", "lo": pl["delta_lo"], "hi": pl["delta_hi"], "lam": pl["lam"], "err": pl["err"],
                "text": f"chaotic at scales ≥ {pl['delta_lo']:.3g} (J/m)^½ (λ = {pl['lam']:.4g} ± {pl['err']:.2g} 1/s "
                        f"on {pl['delta_lo']:.3g}–{pl['delta_hi']:.3g}; {labels[-2]} and {labels[-1]} agree on "
                        f"{span})", **extra}
    fa, fb = stage_verdict(a, s), stage_verdict(b, s)
    if va["verdict"] == vb["verdict"] == "regular" and not (fa["verdict"] == fb["verdict"] == "regular"
                                                           and i0 == int(np.flatnonzero(both)[0])):
        return {**_not_converged(f"λ ≈ 0 on {span}, where {labels[-2]} and {labels[-1]} agree, but not at every "
                                 f"scale read ({labels[-2]}: '{fa['verdict']}', {labels[-1]}: '{fb['verdict']}')",
                                 tried), **extra}
    if va["verdict"] == vb["verdict"] == "regular":
        used = keep & both
        bound = float(np.nanmax(np.r_[a.lam[used] + s["n_sigma"] * a.err[used], b.lam[used] + s["n_sigma"] * b.err[used]]))
        return {"class": "regular", "lo": lo, "hi": hi, "lam": np.nan, "err": np.nan,
                "text": f"regular on {span} (λ ≈ 0 within errors at {int(used.sum())} levels, λ < {bound:.3g} 1/s; "
                        f"{labels[-2]} and {labels[-1]} agree there)", **extra}
    return {**_not_converged(f"on {span}, where {labels[-2]} and {labels[-1]} agree, they read "
                             f"'{va['verdict']}' and '{vb['verdict']}'", tried), **extra}
