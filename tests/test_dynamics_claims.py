"""The converged lambda(delta) answers in the report (report.compare.converged_label, combined_label,
methods_verdict; report.chaos.converged_claims; report.dimension.saturated_d1_claim) on hand-made
tables whose expected labels are worked out here by hand, every combination of two methods."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cylimpact.report.chaos import converged_claims
from cylimpact.report.claim import VERDICTS
from cylimpact.report.compare import LABELS, combined_label, compare_methods, converged_label, methods_verdict
from cylimpact.report.dimension import saturated_d1_claim
from cylimpact.report.dynamics import answers_json


def _a(cls, lo=1e-8, hi=0.1, lam=np.nan, err=np.nan):
    return {"class": cls, "lo": lo, "hi": hi, "lam": lam, "err": err, "text": f"{cls} (hand-made)",
            "resolutions": "N = 200, N = 400"}


@pytest.mark.parametrize("a,b,label", [
    # the same class on overlapping ranges
    (_a("regular"), _a("regular", lo=1e-3, hi=0.5), "robust"),
    # two exponents: 40 +- 3 and 45 +- 3 (|5| <= 2 hypot(3, 3) = 8.5): robust; 40 against 60: not
    (_a("chaotic", lam=40.0, err=3.0), _a("chaotic", lo=1e-6, lam=45.0, err=3.0), "robust"),
    (_a("chaotic", lam=40.0, err=3.0), _a("chaotic", lam=60.0, err=3.0), "method-dependent"),
    # different classes on a common range
    (_a("chaotic", lam=40.0, err=3.0), _a("regular"), "method-dependent"),
    # the ranges do not overlap: nothing to compare
    (_a("regular", hi=1e-4), _a("regular", lo=1e-2, hi=0.5), "undecided"),
    (_a("chaotic", lo=1e-8, hi=1e-5, lam=40.0, err=3.0), _a("regular", lo=1e-2), "undecided"),
    # a method without a converged answer
    (_a("not converged", lo=np.nan, hi=np.nan), _a("regular"), "not converged"),
    (_a("not converged", lo=np.nan, hi=np.nan), _a("not converged", lo=np.nan, hi=np.nan), "not converged"),
    # fewer than two answers
    (_a("regular"), None, "one method only"),
    (None, None, "not computed"),
])
def test_every_combination_of_two_converged_answers_gets_its_label(a, b, label):
    assert label in LABELS
    assert converged_label(a, b) == label


@pytest.mark.parametrize("labels,want", [
    (["robust", "robust"], "robust"),
    (["robust", "method-dependent", "not converged"], "method-dependent"),
    (["robust", "not converged"], "not converged"),
    (["robust", "undecided"], "undecided"),
    (["robust", "one method only"], "undecided"),
    ([], "not computed"),
    # the study not run: nothing converged anywhere, so nothing undecided either
    (["not computed", "not computed"], "not computed"),
    (["one method only", "not computed"], "one method only"),
])
def test_a_range_of_clearances_is_robust_only_when_every_clearance_is(labels, want):
    assert combined_label(labels) == want


def _ans(**by_de):
    return {float(k.replace("_", ".")[1:]): v for k, v in by_de.items()}


MODAL = _ans(d0_3=_a("regular"), d0_5=_a("regular"), d1_9=_a("chaotic", lam=30.0, err=4.0),
             d2_725=_a("not converged", lo=np.nan, hi=np.nan))
WAVE = _ans(d0_3=_a("regular", lo=0.02), d0_5=_a("chaotic", lo=0.02, lam=900.0, err=100.0),
            d1_9=_a("chaotic", lo=0.02, lam=31.0, err=4.0), d2_725=_a("regular", lo=0.02))


def _rows(ans, solver):
    return {r["id"]: r for r in converged_claims(ans, solver)}


def test_regime_claims_from_converged_answers():
    """X1 (0-0.5: clearances 0.3, 0.5): modal regular at both -> agrees; wave 0.5 chaotic -> disagrees.
    X3 (1.8-2: 1.9) chaotic at both -> agrees.  X4 (2.7-2.75: 2.725): modal not converged -> the row's
    verdict is 'not converged'.  X5 (2.8-3): no clearance of the study -> not computed."""
    m, w = _rows(MODAL, "modal"), _rows(WAVE, "wave")
    assert m["X1"]["verdict"] == "agrees" and m["X1"]["our_value"] == "regular 2 of 2"
    assert w["X1"]["verdict"] == "disagrees" and w["X1"]["our_value"] == "regular 1 of 2"
    assert m["X3"]["verdict"] == w["X3"]["verdict"] == "agrees"
    assert m["X4"]["verdict"] == "not converged" and "not converged" in VERDICTS
    assert m["X5"]["verdict"] == w["X5"]["verdict"] == "not computed"
    assert m["X6"]["verdict"] == "qualitative" and m["X6"]["our_value"].startswith("0.3 regular; 0.5 regular")


def test_methods_label_of_regime_claims_is_read_clearance_by_clearance():
    """X1: 0.3 regular/regular on 0.02-0.1 (robust), 0.5 regular/chaotic (method-dependent): method-dependent.
    X3: 30 +- 4 and 31 +- 4 on a common range: robust.  X4: modal not converged: not converged.
    X6 over every clearance: method-dependent (0.5)."""
    t = compare_methods({"modal": pd.DataFrame(converged_claims(MODAL, "modal")),
                         "wave": pd.DataFrame(converged_claims(WAVE, "wave"))}).set_index("id")
    assert t.loc["X1", "methods"] == "method-dependent"
    assert t.loc["X3", "methods"] == "robust"
    assert t.loc["X4", "methods"] == "not converged"
    assert t.loc["X5", "methods"] == "not computed"
    assert t.loc["X6", "methods"] == "method-dependent"


def test_same_verdicts_on_disjoint_scale_ranges_are_not_robust():
    """Both read 'regular 1 of 1' (the same claim verdict) but on 1e-8..1e-4 and 0.02..0.5: undecided."""
    a = converged_claims({0.3: _a("regular", hi=1e-4)}, "modal")
    b = converged_claims({0.3: _a("regular", lo=0.02, hi=0.5)}, "wave")
    assert a[0]["verdict"] == b[0]["verdict"] == "agrees"
    assert methods_verdict([pd.Series(a[0]), pd.Series(b[0])]) == "undecided"


def test_answers_json_round_trips_nan_as_null():
    txt = answers_json({0.5: _a("not converged", lo=np.nan, hi=np.nan)})
    assert '"lo": null' in txt and '"class": "not converged"' in txt


def _verdicts(rows):
    cols = ["delta_e", "D1_saturation", "D1_saturation_err", "D1_m_star", "D1_verdict", "D2_verdict", "n_points"]
    return pd.DataFrame([dict(zip(cols, r)) for r in rows])


def test_d1_is_the_mean_saturated_value_below_one():
    """0.3 and 0.6 saturate at 2.1 and 1.9 (mean 2.0, within 0.2 of the paper's 2.0: agrees); 0.8 does
    not saturate (counted, not averaged); 1.2 is above the range."""
    v = _verdicts([(0.3, 2.1, 0.05, 3, "saturates at D1 = 2.10 for m >= 3", "x", 20000),
                   (0.6, 1.9, 0.05, 4, "saturates at D1 = 1.90 for m >= 4", "x", 20000),
                   (0.8, np.nan, np.nan, 0, "no saturation up to m = 8 (high-dimensional or noise-like)", "x", 20000),
                   (1.2, 3.0, 0.05, 3, "saturates at D1 = 3.00 for m >= 3", "x", 20000)])
    row = saturated_d1_claim(v)
    assert row["value_num"] == pytest.approx(2.0) and row["verdict"] == "agrees"
    assert row["note"].startswith("2 of 3 clearances below 1.0 saturate")


def test_d1_without_saturation_disagrees_with_its_reason():
    v = _verdicts([(0.3, np.nan, np.nan, 0, "no saturation up to m = 8 (high-dimensional or noise-like)", "x", 5000)])
    row = saturated_d1_claim(v, m_max=8)
    assert row["our_value"] == "no saturation up to m = 8" and row["verdict"] == "disagrees"


def test_inconclusive_benettin_ranges_are_never_mixed_and_leave_the_methods_undecided():
    """Without the convergence study X1-X5 come from the chaos stage.  A range where 5 of 6 clearances
    are 'inconclusive' (1 regular) reads 'inconclusive' (not 'mixed': no class split, the indicators
    say nothing); 3 chaotic against 3 regular reads 'mixed'; either one against 'agrees' under the
    other method is 'undecided'."""
    from cylimpact.report.chaos import chaos_claims

    de = np.round(np.linspace(0.0, 0.5, 6), 6)
    base = pd.DataFrame({"delta_e": de, "lambda_per_s": 0.0, "lambda_err_per_s": 20.0, "lambda_converged": True,
                         "K": 0.5, "K_source": "impacts", "K_says": "unclear", "n_impacts": 500, "map_period": 0.0,
                         "t_end_s": 0.05, "N": 200, "h_um": np.nan})
    wave = chaos_claims(base.assign(verdict=["inconclusive"] * 5 + ["periodic"]), "wave")
    assert wave[0]["id"] == "X1" and wave[0]["verdict"] == "inconclusive" and "5 of 6" in wave[0]["note"]
    split = chaos_claims(base.assign(verdict=["chaotic", "periodic"] * 3), "wave")
    assert split[0]["verdict"] == "mixed"
    modal = chaos_claims(base.assign(verdict="periodic"), "modal")
    assert modal[0]["verdict"] == "agrees"
    for other in (wave, split):
        t = compare_methods({"modal": pd.DataFrame(modal), "wave": pd.DataFrame(other)}).set_index("id")
        assert t.loc["X1", "methods"] == "undecided"


def _conv_row(solver, variant, de, cls, benettin="", agree=False):
    return {"solver": solver, "variant": variant, "delta_e": de, "class": cls, "scale_lo": 1e-8, "scale_hi": 1e-6,
            "lambda_per_s": 90.0 if cls == "chaotic" else np.nan, "lambda_err_per_s": 9.0 if cls == "chaotic" else np.nan,
            "text": f"{cls} ({solver} {variant or 'step'})", "resolutions": "h = 0.5 mm, h = 0.25 mm",
            "benettin": benettin, "benettin_agree": agree}


def test_the_sub_step_variant_is_printed_beside_the_claims_but_never_decides_them():
    """convergence.csv with the wave solver's step rows (regular) and its sub-step rows (chaotic at 1.0):
    the wave answers (and so X2) are the step switch's; the note of X2 carries the sub-step switch's
    answer and its Benettin exponent against h with whether the two finest agree."""
    from cylimpact.report.dynamics import answers, substep_answers

    conv = pd.DataFrame([_conv_row("wave", "", 0.6, "regular"), _conv_row("wave", "", 1.0, "regular"),
                         _conv_row("wave", "substep", 1.0, "chaotic", "h = 0.5 mm: 128 ± 25; h = 0.25 mm: 48 ± 5.5"),
                         _conv_row("modal", "", 1.0, "regular")])
    ans, sub = answers(conv, "wave"), substep_answers(conv, "wave")
    assert substep_answers(conv, "modal") == {}          # the sub-step rows are the wave solver's
    assert {de: a["class"] for de, a in ans.items()} == {0.6: "regular", 1.0: "regular"}
    assert list(sub) == [1.0] and sub[1.0]["class"] == "chaotic"
    x2 = next(r for r in converged_claims(ans, "wave", None, sub) if r["id"] == "X2")
    assert x2["verdict"] == "agrees"
    assert "[sub-step switch: chaotic (wave substep); Benettin against h h = 0.5 mm: 128 ± 25; h = 0.25 mm: 48 ± 5.5 1/s " \
           "(the two finest differ beyond 2 errors: not converged in h)]" in x2["note"]
    # a table without the variant column (before the study ran variants) reads as before
    assert answers(conv.drop(columns=["variant"]).iloc[:2], "wave").keys() == {0.6, 1.0} and substep_answers(conv.drop(columns=["variant"]), "wave") == {}
