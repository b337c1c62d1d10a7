"""The claims table's verdict rules (cylimpact.report), on hand-made inputs."""

from __future__ import annotations

import numpy as np
import pandas as pd

from cylimpact.report import claims as report


def _claims():
    return pd.DataFrame([report._row("S1", "f1 at De = 0.6", 1981.0, 2041.0, "Hz", 0.02, "fig10", rel=True),
                         report._row("S3", "f2/f1 at De = 1.5", 1.6, np.nan, "1", 0.03, "fig10", rel=True,
                                     verdict="disagrees"),
                         report._row("F1", "first frequency", 2609.0, 2609.2, "Hz", 1.0, "modes")])


def test_single_run_verdicts_follow_the_tolerance():
    t = _claims()
    assert list(t.verdict) == ["disagrees", "disagrees", "agrees"]     # 3 % off; NaN; 0.2 Hz off


def test_realisations_that_split_make_the_verdict_mixed():
    """S1: 2 of 4 realisations within 2 % of 1981 Hz -> mixed; S3: none within 3 % of 1.6 -> the
    single-run verdict stays; a claim without realisations is untouched."""
    rob = pd.DataFrame({"delta_e": [0.6] * 4 + [1.5] * 3, "rel_perturbation": [0, 1e-9, -1e-9, 1e-8, 0, 1e-9, -1e-9],
                        "f1_hz": [2041.0, 2010.0, 1950.0, 2044.0, 1818.0, 1818.0, 1779.0],
                        "f2_hz": [np.nan] * 7,
                        "f2_over_f1": [np.nan] * 4 + [np.nan, 1.7, 1.45]})
    t = report.add_reasons(report.robustness(_claims(), rob))
    s1, s3, f1 = (t[t.id == c].iloc[0] for c in ("S1", "S3", "F1"))
    assert s1.verdict == "mixed" and "2 of 4 agree" in s1.note and "1950–2044" in s1.note
    assert "why: the motion is weakly chaotic" in s1.note
    assert s3.verdict == "disagrees" and "0 of 3 agree" in s3.note and "1 without the peak" in s3.note
    assert f1.verdict == "agrees" and f1.note == ""


def test_no_realisations_leaves_the_table_alone():
    t = _claims()
    pd.testing.assert_frame_equal(report.robustness(t, None), t)


def test_reasons_follow_the_method():
    """A disagreement's reason is the one of the method that computed it: the modal reason for S1
    blames the scheme's energy loss, which the energy-conserving wave solver does not have."""
    modal = report.add_reasons(_claims(), "modal")
    wave = report.add_reasons(_claims(), "wave")
    s1m, s1w = (t[t.id == "S1"].iloc[0].note for t in (modal, wave))
    assert "refined loses" in s1m and "refined loses" not in s1w
    assert "conserves energy" in s1w
    # a claim the wave solver has no reason of its own for keeps the common one
    s3m, s3w = (t[t.id == "S3"].iloc[0].note for t in (modal, wave))
    assert s3m == s3w
