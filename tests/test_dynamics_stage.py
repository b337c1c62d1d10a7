"""The dynamics stage (analysis.dynamics_stage, pipeline.dynamics, io.dynamics) against independent answers.

Pairs through the stage's protocol: an exact exponential separation (lambda = 2 at every level: a
plateau), the torus flow solved exactly (separations bounded: regular, and 'undetermined' when the
bound asked for is below what the pairs can show), the step-quantised billiard (a piecewise
isometry: delta_q measured, nothing read below it, finite jumps above it are no regular motion).
The convergence rule on hand-made results whose level-by-level agreement is worked out here.  The
real solvers through `fsle_chunk` (a few pairs): the files hold exactly the documented columns.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cylimpact.analysis.dynamics_stage import (DYNAMICS_DEFAULTS, FSLE_ARRAYS, FSLE_COLUMNS, agreeing_levels,
                                               analyse_pairs, common_ladder, convergence, converged_range,
                                               pair_span_s, result_from_arrays, snapped_starts, stage_verdict)
from cylimpact.analysis.reference_systems import QuantisedBilliardTwin, TorusFlowTwin
from test_fsle import ExponentialTwin

ROOT = Path(__file__).resolve().parents[1]
LN2 = np.log(2.0)


def _settings(**kw):
    return {**DYNAMICS_DEFAULTS, **kw}


# ----------------------------------------------------------------------------- the protocol


def test_snapped_starts_are_ladder_levels_below_the_top():
    lv = common_ladder(_settings(delta_min=1e-8, delta_max=0.5))
    got = snapped_starts([1e-8, 1e-6, 1e-4, 1e-2, 0.9, -1.0, np.nan], lv)
    assert list(got) == pytest.approx([1e-8, 1.28e-6, 8.192e-5, 1.048576e-2])      # 2^0, 2^7, 2^13, 2^20


def test_pairs_cover_the_window_of_starts():
    t_first, spacing, latest = pair_span_s(_settings(t_first_ms=300.0, pairs_per_start=10, t_cap_ms=10.0, dq_dirs=5,
                                                     dq_spacing_ms=1.0, dq_window_ms=1.0), 0.4)      # 4 starts: 40 pairs
    assert (t_first, spacing) == pytest.approx((0.3, 2.5e-3))
    assert latest == pytest.approx(0.3 + 0.005 + 40 * 0.01 + 0.01)
    with pytest.raises(ValueError, match="t_first_ms"):
        pair_span_s(_settings(t_first_ms=300.0), 0.2)


def test_exact_exponential_reads_its_rate_as_a_plateau():
    """d0 e^{2 t}: every level is left after ln 2 / 2, so lambda = 2 on the whole ladder (plateau from
    delta_min); the twin's own time unit."""
    s = _settings(t_first_ms=1.0, t_cap_ms=50_000.0, pairs_per_start=10, starts=[1e-6], delta_min=1e-6, delta_max=1e-2,
                  min_visits=5)
    row, arr = analyse_pairs(ExponentialTwin(2.0), s, 2.0, 1e-4, quantised=False)
    assert row["verdict"] == "chaotic" and row["plateau_lo"] == pytest.approx(1e-6)
    assert row["plateau_lambda_per_s"] == pytest.approx(2.0, rel=3e-3)
    assert row["reached_top"] == 10 and row["n_pairs"] == 10 and np.isnan(row["delta_q"])
    assert row["t_first_s"] == pytest.approx(1e-3)
    # each pair lasts ln(1e4) / 2 = 4.6 > the spacing (2 - 0.001) / 10: they run back to back
    assert arr["t_start"][1:] == pytest.approx(arr["t_end"][:-1]) and row["t_end_s"] == pytest.approx(arr["t_end"][-1])
    assert set(arr) == set(FSLE_ARRAYS)


def test_torus_flow_is_regular_and_a_too_loose_bound_is_undetermined():
    """Separations on the torus stay within a factor 1.86 < r: no level is ever left; the bound is 3
    ln 2 / (time in the level).  With regular_bound_per_s above it: regular; below it: undetermined."""
    s = _settings(t_first_ms=10_000.0, t_cap_ms=100_000.0, pairs_per_start=10, starts=[1e-8, 1e-4], min_visits=10,
                  delta_min=1e-8, delta_max=0.2)
    row, arr = analyse_pairs(TorusFlowTwin(a=0.3), {**s, "regular_bound_per_s": 0.1}, 20.0, 0.1, quantised=False)
    assert row["verdict"] == "regular" and row["reached_top"] == 0
    bound = 3 * LN2 / (10 * 100.0)                                       # 10 pairs x 100 time units per level
    row2, _ = analyse_pairs(TorusFlowTwin(a=0.3), {**s, "regular_bound_per_s": bound / 2}, 20.0, 0.1, quantised=False)
    assert row2["verdict"] == "undetermined"


def test_billiard_levels_below_delta_q_are_not_read_and_jumps_are_not_regular():
    """The quantised billiard: delta_q of the order 0.1 dt (tests/test_fsle.py); pairs started at
    delta_q/10 stay put (not read), pairs above it jump by ~2 |v| dt (not to the top, 0.5): no plateau."""
    dt = 1e-3
    s = _settings(t_first_ms=1_000.0, t_cap_ms=20_000.0, pairs_per_start=10, starts_delta_q=[0.1, 3.0], min_visits=5,
                  delta_min=1e-8, delta_max=0.5, dq_window_ms=10_000.0, dq_dirs=3, dq_spacing_ms=3_700.0)
    row, arr = analyse_pairs(QuantisedBilliardTwin(dt=dt), s, 10.0, 0.05, quantised=True)
    assert 0.01 * dt < row["delta_q"] < dt
    res = result_from_arrays(arr, row["delta_q"])
    below = res.levels[:-1] < row["delta_q"]
    assert np.all(res.exits[below & (res.visits > 0)] == 0)              # the isometry below delta_q
    assert row["verdict"] == "no plateau"                                # finite jumps, no growth rate


# ----------------------------------------------------------------------------- convergence on hand-made results

LEVELS = 1e-8 * 2.0 ** np.arange(13)            # 12 levels


def _result(lam, T=10.0, visits=20, dq=np.nan, jumps=()):
    """A result with lambda_n = lam_n read from exits = lam T / ln 2 over time T in each level, spread
    evenly over 5 batches (batch scatter 0: err = ln 2 / T, the resolution floor)."""
    lam = np.broadcast_to(np.asarray(lam, float), (LEVELS.size - 1,)).copy()
    exits = np.round(lam * T / LN2)
    time = np.full(lam.size, float(T))
    for j in jumps:                                                       # left only by jumps: time 0
        exits[j], time[j] = 10.0, 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        lam_r = np.where(time > 0, LN2 * exits / np.where(time > 0, time, 1), np.inf)
        err = np.where(time > 0, LN2 / np.where(time > 0, time, 1), np.nan)
    a = {"levels": LEVELS, "lam": lam_r, "err": err, "mean_T": np.full(lam.size, np.nan), "exits": exits,
         "visits": np.broadcast_to(np.asarray(visits), lam.shape).astype(float), "time_in": time,
         "censored": np.zeros(lam.size), "incomparable": np.zeros(lam.size),
         "exits_b": np.tile(exits / 5, (5, 1)), "time_b": np.tile(time / 5, (5, 1)),
         "starts": np.full(20, 1e-8), "t_start": np.zeros(20), "t_end": np.ones(20), "reached_top": np.zeros(20)}
    return result_from_arrays(a, dq)


S = _settings(min_visits=10)


def test_the_same_exponent_at_both_finest_resolutions_is_chaotic():
    """lambda = 50 1/s at every level of both (err 0.069): they agree, the plateau spans the ladder."""
    c = convergence([_result(20.0), _result(50.0), _result(50.0)], S, ["N = 50", "N = 100", "N = 200"])
    assert c["class"] == "chaotic" and c["lam"] == pytest.approx(50.0, rel=0.01) and c["lo"] == pytest.approx(1e-8)
    assert "N = 100 and N = 200 agree" in c["text"]


def test_exponents_that_differ_beyond_two_errors_are_not_converged():
    """50 against 52 1/s: |difference| 2 > 2 x hypot(0.069, 0.069) = 0.2 at every level."""
    c = convergence([_result(50.0), _result(52.0)], S, ["h = 0.25 mm", "h = 0.1 mm"])
    assert c["class"] == "not converged" and "differ beyond 2 errors" in c["text"]
    assert "resolutions tried: h = 0.25 mm, h = 0.1 mm" in c["text"]


def test_no_exits_at_either_is_regular_with_its_bound():
    """No exits in 10 s per level: lambda = 0 +- 0.069; bound 3 x 0.069 = 0.21 1/s < regular_bound."""
    c = convergence([_result(0.0), _result(0.0)], S, ["N = 200", "N = 400"])
    assert c["class"] == "regular" and c["lo"] == pytest.approx(1e-8) and c["hi"] == pytest.approx(LEVELS[-1])
    assert "λ < 0.208 1/s" in c["text"]


def test_jumps_never_converge_and_a_saturated_top_is_not_regular():
    """Levels left only by jumps (lambda = inf) at both are not finite, so they do not agree; the top
    level, where the jumps end, reads 0 at both (the separation saturates) and agrees, but regular
    needs lambda ~ 0 from the smallest scale read: not converged."""
    c = convergence([_result(0.0, jumps=range(11)), _result(0.0, jumps=range(11))], S, ["h = 0.25 mm", "h = 0.1 mm"])
    assert c["class"] == "not converged" and int(np.sum(c["both"])) == 12
    assert list(np.flatnonzero(c["agree"])) == [11] and "not at every scale read" in c["text"]


def test_the_converged_range_is_the_longest_agreeing_run_and_needs_a_decade_for_a_plateau():
    """Agreement on levels 0-4 (lower edges 1e-8 .. 1.6e-7, a factor 16 >= a decade: the plateau rule of
    fsle) gives a plateau; on levels 0-3 (a factor 8) none."""
    fine = _result(50.0)
    five = convergence([_result(np.r_[np.full(5, 50.0), np.full(7, 90.0)]), fine], S, ["a", "b"])
    assert five["class"] == "chaotic" and five["hi"] == pytest.approx(LEVELS[5])
    four = convergence([_result(np.r_[np.full(4, 50.0), np.full(8, 90.0)]), fine], S, ["a", "b"])
    assert four["class"] == "not converged" and "'no plateau'" in four["text"]


def test_levels_below_either_delta_q_or_rarely_visited_carry_no_evidence():
    both, agree = agreeing_levels(_result(50.0, dq=LEVELS[5]), _result(50.0, visits=np.r_[np.full(9, 20), 3, 3, 3]), S)
    assert list(np.flatnonzero(both)) == [5, 6, 7, 8] and np.array_equal(both, agree)


def test_converged_range_masks():
    both = np.array([1, 1, 0, 1, 1, 1, 0, 1], bool)
    agree = np.array([1, 0, 0, 1, 1, 1, 0, 1], bool)
    assert converged_range(both, agree) == (3, 7)           # 3, 4, 5 and 7: level 6 unread, no break
    assert converged_range(both, np.zeros(8, bool)) is None


def test_one_resolution_is_not_converged():
    c = convergence([_result(50.0)], S, ["N = 200"])
    assert c["class"] == "not converged" and "fewer than two resolutions" in c["text"]


def test_stage_verdict_flags_jumps_that_fsle_verdict_does_not_read():
    v = stage_verdict(_result(0.0, jumps=[4, 5]), S)
    assert v["verdict"] == "no plateau" and "jumps" in v["text"]


# ----------------------------------------------------------------------------- the real solvers, through the files

def _undocumented(heading: str, names) -> list:
    """The names that docs/schema.md's section `heading` does not mention in backticks."""
    section = (ROOT / "docs" / "schema.md").read_text().split(f"### `{heading}`")[1].split("\n### ")[0]
    return [n for n in names if f"`{n}`" not in section]


def test_fsle_columns_are_documented():
    assert _undocumented("fsle.csv", FSLE_COLUMNS) == []
    assert _undocumented("fsle_curves.h5", FSLE_ARRAYS) == []


@pytest.mark.parametrize("solver,res", [("modal", {"N": 10}), ("wave", {"h_um": 4000})])
def test_fsle_chunk_writes_the_documented_tables(tmp_path, solver, res):
    """A few short pairs of each real solver: one row per run with exactly FSLE_COLUMNS, arrays with
    units; the wave solver's delta_q is measured (finite, below the ladder's top), the modal one's not."""
    import h5py

    from cylimpact.config import load_config
    from cylimpact.config.sweeps import resolved_sweep, sweep_chunks
    from cylimpact.pipeline.dynamics import fsle_chunk
    from cylimpact.pipeline.dynamics_tables import merge_fsle

    cfg = load_config(str(ROOT / "config" / "ci.yaml"))
    entry = {"geometry": "main", "delta_e": [0.5], "t_end_ms": 12, "wave": {"h_um": res.get("h_um", 4000)},
             "N": res.get("N", 10)}
    spec = resolved_sweep(cfg, entry, solver)
    an = {"dynamics": {**cfg["analysis"]["dynamics"], "t_first_ms": 10.0, "pairs_per_start": 5, "starts": [1e-8],
                       "starts_delta_q": [3.0], "t_cap_ms": 0.5,
                       "dq_window_ms": 0.2, "dq_dirs": 1}, "settling": cfg["analysis"]["settling"]}
    part = tmp_path / "part.h5"
    (chunk,) = sweep_chunks(spec, 10)
    eigen = None
    if spec.spec.needs_eigen:
        from cylimpact.io.eigen import write_table
        from cylimpact.model.eigen_table import build_eigen_set
        from cylimpact.model.material import CYLINDERS, Geometry, Material

        es = build_eigen_set(Geometry(**spec.radii), int(chunk["N"]), Material(**spec.material))
        eigen = {c: tmp_path / f"{c}.h5" for c in CYLINDERS}
        for c, path in eigen.items():
            write_table(es, c, path)
    rows = fsle_chunk(spec.as_dict(), chunk, 0, an, eigen, part)
    table = merge_fsle([part], tmp_path / "fsle.csv", tmp_path / "fsle_curves.h5")
    assert list(table.columns) == list(FSLE_COLUMNS) and len(rows) == 1
    assert np.isfinite(table.delta_q[0]) == spec.spec.piecewise_isometry
    with h5py.File(tmp_path / "fsle_curves.h5") as f:
        g = f["runs/0000"]
        assert set(g) == set(FSLE_ARRAYS) and all("unit" in g[k].attrs for k in g)
    assert pd.read_csv(tmp_path / "fsle.csv").n_pairs[0] == 5


# ----------------------------------------------------------------------------- the convergence study's protocol

def _nearest_level(x, s):
    """The ladder level nearest x in log (worked out here, not by snapped_starts)."""
    k = int(np.rint(np.log2(x / s["delta_min"])))
    return s["delta_min"] * 2.0 ** k


def test_a_clearance_s_resolutions_start_on_common_levels_above_the_largest_delta_q():
    """Two step-quantised billiards, dt = 1e-3 and 4e-3 (delta_q ~ 0.1 dt, so the coarse one's is
    ~4x larger): analyse_group starts both at starts_delta_q x the larger delta_q, so both have the
    same start levels, all at or above both delta_q, each visited by pairs_per_start pairs: the four
    start levels are admissible at both (agreeing_levels), where per-run starts share fewer."""
    s = _settings(t_first_ms=1_000.0, t_cap_ms=20_000.0, pairs_per_start=10, starts_delta_q=[2.0, 4.0, 8.0, 16.0],
                  min_visits=10, delta_min=1e-8, delta_max=0.5, dq_window_ms=10_000.0, dq_dirs=3, dq_spacing_ms=3_700.0)
    from cylimpact.analysis.dynamics_stage import analyse_group

    (ra, aa), (rb, ab) = analyse_group([QuantisedBilliardTwin(dt=4e-3), QuantisedBilliardTwin(dt=1e-3)], s, 10.0, 0.05,
                                       quantised=True)
    dq_max = max(ra["delta_q"], rb["delta_q"])
    assert ra["delta_q"] > rb["delta_q"] and ra["dq_starts"] == rb["dq_starts"] == dq_max
    want = sorted({_nearest_level(c * dq_max, s) for c in s["starts_delta_q"]})
    assert sorted(set(aa["starts"])) == pytest.approx(want) and sorted(set(ab["starts"])) == pytest.approx(want)
    assert min(want) >= dq_max
    both, _ = agreeing_levels(result_from_arrays(aa, ra["delta_q"]), result_from_arrays(ab, rb["delta_q"]), s)
    lv = common_ladder(s)[:-1]
    assert set(np.round(np.log2(lv[both] / 1e-8)).astype(int)) >= set(np.round(np.log2(np.array(want) / 1e-8)).astype(int))


def test_benettin_after_the_pairs_reads_the_exact_rate():
    """An exact exponential separation d0 e^{2 t}: the Benettin exponent over benettin_ms after the last
    pair is 2 (every interval's log growth is 2 tau), in the row's extra columns."""
    s = _settings(t_first_ms=1.0, t_cap_ms=50_000.0, pairs_per_start=5, starts=[1e-6], delta_min=1e-6, delta_max=1e-2,
                  min_visits=5, n_batches=5, benettin_ms=100.0, benettin_renorm_ms=1.0)
    row, _ = analyse_pairs(ExponentialTwin(2.0), s, 2.0, 1e-4, quantised=False)
    assert row["benettin_per_s"] == pytest.approx(2.0, rel=1e-9)
    assert row["benettin_t1_s"] - row["benettin_t0_s"] == pytest.approx(0.1)
    assert row["benettin_t0_s"] == pytest.approx(row["t_end_s"])


@pytest.mark.parametrize("edge", [0, -1])
def test_a_twin_stopped_by_the_chatter_guard_says_when_at_the_guard_s_edge(edge):
    """Modal N = 50, Delta_e = 0.5 (tests/test_chatter_guard.py's case): k* = the smallest cap at which
    every cap + 1 consecutive events of the uncapped run span >= 1 ms.  The stage's twin with cap = k*
    completes; with k* - 1 it stops at the uncapped event t[j], the first with t[j] - t[j - cap] < 1 ms,
    and the row names that time (the twin's clock runs on to the pair's start, so t_end_s does not)."""
    from cylimpact.model.case import Case
    from cylimpact.model.eigen_table import build_eigen_set
    from cylimpact.model.material import Geometry, Material
    from cylimpact.solvers.modal import ModalNumerics
    from cylimpact.solvers.modal import solve as modal_solve
    from cylimpact.solvers.modal.twin import from_case
    from test_chatter_guard import first_chatter, tightest_spans

    case = Case(Geometry(0.2, 0.4, 0.6), Material(), 0.5, 0.02)
    eig = build_eigen_set(case.geometry, 50, case.material)
    t = np.asarray(modal_solve(case, ModalNumerics(N=50, max_events_per_ms=10**6), eig).events["time"])
    m = tightest_spans(t, 80)
    k_star = int(np.flatnonzero(m >= 1e-3)[0])
    cap = k_star + edge
    s = _settings(t_first_ms=15.0, t_cap_ms=1.0, pairs_per_start=5, starts=[1e-8], n_batches=5)
    twin = from_case(case, {"N": 50, "n": 100, "detection": "refined", "max_events_per_ms": cap}, eig,
                     pair_span_s(s, 0.02)[2])
    row, _ = analyse_pairs(twin, s, 0.02, 20e-6, quantised=False)
    if edge == 0:
        assert row["status"] == "complete" and "stopped" not in row["text"]
    else:
        j = first_chatter(t, cap)
        assert row["status"] == "chatter" and twin.t_stop == pytest.approx(t[j], abs=1e-12)
        assert f"the twin stopped (chatter at {t[j] * 1e3:.4g} ms)" in row["text"]


def test_the_study_s_sweeps_variants_settings_and_groups():
    """config/config.yaml: the study's modal sweep carries its own chatter guard, the wave solver runs
    under both switches, the study's pair settings replace the stage's, and a wave study sweep's
    jobs are its clearances (every resolution of one, coarse to fine, numbered as the simulate stage)."""
    from cylimpact.config import load_config
    from cylimpact.config.dynamics import clearance_groups, convergence_sweeps, grouped, study_analysis
    from cylimpact.config.sweeps import sweep_chunks

    cfg = load_config(str(ROOT / "config" / "config.yaml"))
    conv = cfg["analysis"]["dynamics"]["convergence"]
    sweeps = list(convergence_sweeps(cfg).values())
    assert [(r["solver"], r.get("switch")) for r in sweeps] == [("modal", None), ("wave", None), ("wave", "substep")]
    assert sweeps[0]["max_events_per_ms"] == conv["max_events_per_ms"] and not grouped(sweeps[0])
    assert study_analysis(cfg)["starts_delta_q"] == conv["settings"]["starts_delta_q"]
    assert study_analysis(cfg)["t_first_ms"] == cfg["analysis"]["dynamics"]["t_first_ms"]
    wave = sweeps[1]
    groups = clearance_groups(wave, 50)
    index = {(round(r["delta_e"], 9), r["h_um"]): k for k, r in enumerate(r for c in sweep_chunks(wave, 50) for r in c["runs"])}
    assert grouped(wave) and len(groups) == len(wave["delta_e"])
    for g in groups:
        assert [r["h_um"] for r in g["runs"]] == sorted(wave["h_um"], reverse=True)
        assert all(index[(round(r["delta_e"], 9), r["h_um"])] == r["run"] and r["delta_e"] == g["delta_e"] for r in g["runs"])


def test_convergence_and_study_columns_are_documented():
    from cylimpact.analysis.dynamics_stage import BENETTIN_COLUMNS, GROUP_COLUMNS
    from cylimpact.pipeline.dynamics_tables import CONVERGENCE_COLUMNS

    assert _undocumented("convergence.csv", CONVERGENCE_COLUMNS) == []
    assert _undocumented("fsle.csv", (*BENETTIN_COLUMNS, *GROUP_COLUMNS)) == []
