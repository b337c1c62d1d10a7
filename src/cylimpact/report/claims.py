"""The reproduction report: every quantitative claim of the paper beside our number.

`claims(loaders)` returns the table (columns id, claim, paper_value, our_value, unit, tolerance,
verdict, source, note); `markdown(table, ...)` renders report.md.  A loader gives the tables of
one figure's sweeps (figures.preview.context), so the report reads exactly what the figures read.
Verdicts: 'agrees' (within tolerance), 'disagrees', 'qualitative' (no number to compare),
'not computed' (the data for it was not produced by this config).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from cylimpact.model.material import Geometry, Material
from cylimpact.model.modes import wavenumbers

NOTES = "../../docs/reproduction-notes.md"


def _row(cid, claim, paper, ours, unit, tol, source, note="", rel=False, verdict=None):
    if verdict is None:
        if ours is None or (isinstance(ours, float) and not np.isfinite(ours)):
            verdict = "not computed"
        elif tol is None:
            verdict = "qualitative"
        else:
            diff = abs(ours - paper) / abs(paper) if rel else abs(ours - paper)
            verdict = "agrees" if diff <= tol else "disagrees"
    tol_s = "" if tol is None else (f"{tol:.0%} rel" if rel else f"± {tol:g}")
    fmt = lambda v: "" if v is None else (f"{v:.4g}" if isinstance(v, (float, np.floating)) else str(v))
    num = float(ours) if isinstance(ours, (int, float, np.integer, np.floating)) and not isinstance(ours, bool) else np.nan
    return {"id": cid, "claim": claim, "paper_value": fmt(paper), "our_value": fmt(ours), "unit": unit,
            "tolerance": tol_s, "verdict": verdict, "source": source, "note": note,
            # kept for comparing two methods (report.build.compare_methods); not written to claims.csv
            "value_num": num, "tol_num": np.nan if tol is None else float(tol), "tol_rel": bool(rel),
            "paper_num": float(paper) if isinstance(paper, (int, float, np.integer, np.floating)) else np.nan}


def frequency_claims(radii: dict, material: dict) -> list:
    mat = Material(**material)
    g = Geometry(**radii)
    f = lambda a, b, m: wavenumbers(a, b, m, mat) * mat.wave_speed / (2 * np.pi)
    fi, fo, ft = f(g.a1, g.b1, 1)[0], f(g.b1, g.b2, 1)[0], f(g.a1, g.b2, 3)
    return [
        _row("F1", "first frequency of the interior cylinder", 2609.0, fi, "Hz", 1.0, "§4, modes.py"),
        _row("F2", "first frequency of the outer cylinder", 1523.0, fo, "Hz", 1.0, "§4, modes.py",
             "paper truncates 1523.9 to 1523"),
        _row("F3", "first frequency of the assumed total cylinder", 2052.0, ft[0], "Hz", 1.0, "§4, modes.py"),
        _row("F4", "'second' natural frequency of the total cylinder", 12739.0, ft[2], "Hz", 1.0, "§4, modes.py",
             f"this is the THIRD root; the second is {ft[1]:.1f} Hz, a genuine root the paper does not mention"),
    ]


def f1_by_delta(peaks: pd.DataFrame, quantity: str) -> pd.Series:
    """f1 (Hz) of each clearance in a peaks table (analysis_pipeline.spectra)."""
    p = peaks[peaks.quantity == quantity]
    return p.groupby("delta_e").f1_hz.first()


def f2_peak(peaks, de, quantity, f1, independent=False):
    """f2: the largest peak in (1.25, 2.5) f1; with independent=True, the figures' rule (not within
    the naming tolerance of 2 f1: figures.analysis_helpers.f1_f2)."""
    from cylimpact.analysis.spectra import f1_f2, name_tolerance

    p = peaks[(peaks.quantity == quantity) & np.isclose(peaks.delta_e, de)]
    if independent:
        return f1_f2(p, name_tolerance(float(p.resolution_hz.iloc[0]), f1))[1] if len(p) else np.nan
    p = p[(p.freq_hz > 1.25 * f1) & (p.freq_hz < 2.5 * f1)].sort_values("amplitude", ascending=False)
    return float(p.freq_hz.iloc[0]) if len(p) else np.nan


def spectral_claims(peaks: pd.DataFrame | None, spectra: dict | None, quantity="Ue2") -> list:
    src = "Fig 10 sweep (peaks.csv)"
    if peaks is None or peaks.empty:
        return [_row(c, t, v, None, "Hz", None, src) for c, t, v in
                (("S1", "f1 at De = 0.6", 1981.0), ("S2", "f2 at De = 0.6", 3869.0))]
    f1 = f1_by_delta(peaks, quantity)
    get = lambda de: float(f1.loc[np.isclose(f1.index, de)].iloc[0]) if np.isclose(f1.index, de).any() else np.nan
    rows = []
    inside = f1.dropna()
    frac = float(np.mean((inside > 1523.9) & (inside < 2052.6))) if len(inside) else np.nan
    rows.append(_row("S0", "f1 lies between f_o = 1523 Hz and f_T = 2052 Hz", 1.0, frac, "fraction of De values",
                     0.0, src, f"f1 per De: {', '.join(f'{d:g}: {v:.0f}' for d, v in inside.items())}"))
    rows.append(_row("S1", "f1 at De = 0.6", 1981.0, get(0.6), "Hz", 0.02, src, rel=True))
    f2 = f2_peak(peaks, 0.6, quantity, get(0.6)) if np.isfinite(get(0.6)) else np.nan
    rows.append(_row("S2", "f2 at De = 0.6 ('just the double of f1')", 3869.0, f2, "Hz", 0.02, src, rel=True))
    f2_15 = f2_peak(peaks, 1.5, quantity, get(1.5), independent=True) if np.isfinite(get(1.5)) else np.nan
    ratio = f2_15 / get(1.5) if np.isfinite(get(1.5)) else np.nan
    rows.append(_row("S3", "f2/f1 locked at 8/5 by De = 1.5 (f2 = largest peak in (1.25, 2.5) f1 that is not 2 f1)",
                     1.6, ratio, "1", 0.03, src, "NaN: no peak other than 2 f1 in (1.25, 2.5) f1 reaches 5 % of f1 at De = 1.5",
                     rel=True, verdict=None if np.isfinite(ratio) or not np.isfinite(get(1.5)) else "disagrees"))
    lw = peaks[(peaks.quantity == quantity) & np.isclose(peaks.delta_e, 0.1)]
    lw_v = float(lw.f1_fwhm_hz.iloc[0]) if len(lw) else np.nan
    res = float(lw.resolution_hz.iloc[0]) if len(lw) else np.nan
    rows.append(_row("S4", "linewidth of f1 at De = 0.1 (FWHM of the amplitude peak)", 280.0, lw_v, "Hz", 0.25, src,
                     f"frequency resolution {res:.1f} Hz: a Hann-windowed line is 2 bins wide at half amplitude, "
                     f"so a width near {2 * res:.0f} Hz is resolution-limited; the paper's 280 Hz would be the "
                     "resolution limit of a ~7 ms window (its window is not stated)", rel=True))
    lo = float(inside.index.min()) if len(inside) else np.nan
    rows.append(_row("S7", f"f1 approaches f_T = 2052.6 Hz as De decreases but never equals it (f1 - f_T at De = {lo:g})",
                     None, get(lo) - 2052.6 if np.isfinite(lo) else None, "Hz", None, src,
                     "qualitative in the paper; compare with the frequency resolution of the same row in S4"))
    rows.append(_peak_12745(spectra, peaks, quantity))
    rows.append(_broadband(spectra, peaks, quantity))
    return rows


def _amp_at(freq, amp, lo, hi):
    m = (freq >= lo) & (freq <= hi)
    return (float(freq[m][np.argmax(amp[m])]), float(amp[m].max())) if m.any() else (np.nan, np.nan)


def _spectrum_for(spectra, peaks, de, quantity):
    for (k, q), (f, a, attrs) in (spectra or {}).items():
        if q == quantity and np.isclose(attrs["delta_e"], de):
            return f, a
    return None, None


def _peak_12745(spectra, peaks, quantity):
    f, a = _spectrum_for(spectra, peaks, 0.6, quantity)
    if f is None:
        return _row("S5", "small peak at 12 745 Hz, 5.6 % of the f1 peak at De = 0.6", 5.6, None, "%", None, "Fig 10")
    fp, ap = _amp_at(f, a, 12400, 13100)
    _, a1 = _amp_at(f, a, 1000, 3000)
    return _row("S5", "small peak near 12 745 Hz, 5.6 % of the f1 peak at De = 0.6", 5.6, 100 * ap / a1, "%",
                None, "Fig 10 sweep (spectra.h5)", f"our peak at {fp:.0f} Hz (paper 12 745 Hz)")


def _broadband(spectra, peaks, quantity):
    """Median amplitude over 1-10 kHz relative to the f1 peak: larger for a continuous spectrum."""
    vals = {}
    for de in (0.1, 0.3, 1.9):
        f, a = _spectrum_for(spectra, peaks, de, quantity)
        if f is not None:
            m = (f > 1000) & (f < 10000)
            vals[de] = float(np.median(a[m]) / a[m].max())
    if 1.9 not in vals or len(vals) < 2:
        return _row("S6", "continuous (broadband) spectrum at De = 1.9", None, None, "", None, "Fig 10")
    base = min(v for d, v in vals.items() if d != 1.9)
    return _row("S6", "continuous (broadband) spectrum at De = 1.9", None, vals[1.9] / base,
                "x the periodic case's median/peak ratio", None, "Fig 10 sweep (spectra.h5)",
                "qualitative: > 1 means a broader spectrum than at small De", verdict=(
                    "agrees" if vals[1.9] / base > 3 else "disagrees"))


def cluster_claims(fig2_counts, fig2_clusters, fig4_counts: list) -> list:
    rows = []
    if fig2_counts is not None:
        c = fig2_counts
        rows.append(_row("C1", "Fig 2(c): number of impact clusters", 24, int(c.N_c.iloc[0]), "clusters", 2,
                         "Fig 2(c) sweep (counts.csv)", "depends on the window (not stated) and the cluster rule"))
        cl = fig2_clusters
        n21 = int(cl.n_subimpacts.iloc[20]) if len(cl) >= 21 else None
        rows.append(_row("C2", "Fig 2(c): sub-impacts in the 21st cluster", 15, n21, "sub-impacts", 3,
                         "Fig 2(c) sweep (clusters.csv)"))
    for label, df in fig4_counts:
        by = varied_resolution(df)
        if by is None:
            continue
        lo = RESOLUTION_FLOOR[by]
        d = df[df[by] >= lo] if by != "h_um" else df
        if len(d) >= 2:
            cv = lambda s: float(s.std() / s.mean()) if s.mean() else np.nan
            over = f"{by} >= {lo}" if by != "h_um" else "all h"
            rows.append(_row(f"C3{label}" if by != "h_um" else "C3h",
                             f"N_c nearly independent of {RESOLUTION_NAME[by]} while N_i is not ({label}; CV over {over})",
                             None, f"CV(N_c) = {cv(d.N_c):.2f}, CV(N_i) = {cv(d.N_i):.2f}",
                             "1", None, "Fig 4 sweeps (counts.csv)",
                             verdict="agrees" if cv(d.N_c) < 0.5 * cv(d.N_i) else "disagrees"))
    return rows


#: the resolution columns of the analysis tables, what they mean, and the smallest value of the
#: modal N/n studies counted in C3 (the first few modes or steps are far from converged)
RESOLUTION_NAME = {"N": "N (modes per cylinder)", "n": "n (steps per transit)", "h_um": "h (cell width)"}
RESOLUTION_FLOOR = {"N": 50, "n": 10, "h_um": 0}


def varied_resolution(df: pd.DataFrame) -> str | None:
    """The resolution column a sweep's table varies ('N', 'n' or 'h_um'), or None."""
    for col in ("N", "n", "h_um"):
        if col in df and df[col].notna().any() and df[col].nunique() > 1:
            return col
    return None


def finest(df: pd.DataFrame) -> pd.DataFrame:
    """The rows at the finest resolution of a table: the largest N (modal) or smallest h (wave)."""
    if "h_um" in df and df.h_um.notna().any():
        return df[df.h_um == df.h_um.min()]
    return df[df.N == df.N.max()]


def _dimension_note(r) -> str:
    """One run's D1, D2 (plateau value, half-width, scale range) and the D1 >= D2 check."""
    def one(name):
        v = getattr(r, name)
        if not np.isfinite(v):
            return f"{name} no scaling region"
        sat = " = embedding dimension, only D ≥ it" if bool(getattr(r, name + "_saturated", False)) else ""
        return (f"{name} {v:.2f}±{getattr(r, name + '_err'):.2f} "
                f"({getattr(r, name + '_scale_hi'):.2g}–{getattr(r, name + '_scale_lo'):.2g} L{sat})")
    cmp = "" if str(r.D1_ge_D2) not in ("yes", "no") else (f"; on {r.common_hi:.2g}–{r.common_lo:.2g} L D1 {r.D1_common:.2f}, "
                                             f"D2 {r.D2_common:.2f}, D1 ≥ D2: {r.D1_ge_D2}")
    return f"{r.delta_e:g}: {one('D1')}, {one('D2')}{cmp}"


def _settled_text(d: pd.DataFrame) -> str:
    """' (k of n settled; the others start at the settling cap)' from the table's settled column."""
    if "settled" not in d or not len(d):
        return ""
    k = int(d.settled.astype(bool).sum())
    return f" ({k} of {len(d)} settled" + ("; the others start at the settling cap)" if k < len(d) else ")")


def dimension_claims(dim: pd.DataFrame | None) -> list:
    """D1 below De = 1.0 (plateau values only; 'no scaling region' is reported as such) and D1 >= D2."""
    if dim is None or dim.empty:
        return [_row("D1", "information dimension below De = 1.0", 2.0, None, "1", 0.2, "Fig 14"),
                _row("D1D2", "D1 >= D2 on common scales", None, None, "", None, "Fig 14")]
    d = dim[dim.delta_e < 1.0]
    sat = d.D1_saturated.astype(bool) if "D1_saturated" in d else np.zeros(len(d), bool)
    found = d[np.isfinite(d.D1) & ~sat]
    pts = int(d.n_points.min()) if len(d) else 0
    note = (f"{len(found)} of {len(d)} clearances have a D1 plateau below the embedding dimension (local slope within "
            f"±0.1 over >= 0.5 decade); "
            f">= {pts} points each, from the end of the transient{_settled_text(d)}; per run: "
            + "; ".join(_dimension_note(r) for r in d.itertuples()))
    if len(found):
        d1 = _row("D1", "information dimension D_I below De = 1.0 (mean of the plateaus)", 2.0, float(found.D1.mean()),
                  "1", 0.2, "Fig 14 sweep (dimension.csv)", note)
    else:
        d1 = _row("D1", "information dimension D_I below De = 1.0", 2.0, "no scaling region", "1", 0.2,
                  "Fig 14 sweep (dimension.csv)", note, verdict="disagrees")
    checked = dim[dim.D1_ge_D2.astype(str).isin(("yes", "no"))]
    bad = checked[checked.D1_ge_D2.astype(str) == "no"]
    d1d2 = _row("D1D2", "D1 >= D2 (the D_q of a measure do not increase with q) on the scales where both have a plateau",
                None, f"{len(checked) - len(bad)} of {len(checked)} hold" if len(checked) else None, "runs", None,
                "Fig 14 sweep (dimension.csv)", ", ".join(f"{r.delta_e:g}: {r.D1_ge_D2}" for r in checked.itertuples()),
                verdict=("not computed" if not len(checked) else "agrees" if not len(bad) else "disagrees"))
    return [d1, d1d2]


def markdown(table: pd.DataFrame, figures: list, extra_sections: list) -> str:
    """report.md: the claims table, the figures and the extra sections (title, markdown) given."""
    counts = table.verdict.value_counts().to_dict()
    lines = ["# Reproduction report", "",
             "Every quantitative claim of the paper beside our number. Ambiguities and our decisions: "
             f"[docs/reproduction-notes.md]({NOTES}).", "",
             "Verdicts: " + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())), "",
             "| id | claim | paper | ours | unit | tolerance | verdict | source | note |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.id} | {r.claim} | {r.paper_value} | {r.our_value} | {r.unit} | {r.tolerance} | "
                     f"**{r.verdict}** | {r.source} | {r.note} |")
    for title, body in extra_sections:
        lines += ["", f"## {title}", "", body]
    lines += ["", "## Figures", ""] + [f"![{p}](../figures/{p})" for p in figures]
    return "\n".join(lines) + "\n"


def sweep_claims(fig5_counts, fig7_peaks, fig2_all_counts) -> list:
    rows = []
    if fig2_all_counts:
        n_min = min(int(c.N_i.min()) for c in fig2_all_counts)
        rows.append(_row("C4", "more than 100 impacts in each case of Fig 2", 100, n_min, "impacts (min over panels)",
                         None, "Fig 2 sweeps (counts.csv)", verdict="agrees" if n_min > 100 else "disagrees"))
    if fig5_counts is not None and not fig5_counts.empty:
        c = finest(fig5_counts)
        hi = c[c.delta_e >= 1.8]
        ratio = float((hi.N_c / hi.N_i.clip(lower=1)).mean()) if len(hi) else np.nan
        rows.append(_row("C5", "N_c almost equal to N_i after De = 1.8 (mean N_c/N_i)", 1.0, ratio, "1", 0.2,
                         "Fig 5 coarse sweep (counts.csv)", rel=True))
        before = c[(c.delta_e >= 0.50) & (c.delta_e < 0.60)].N_c.mean()
        after = c[(c.delta_e >= 0.60) & (c.delta_e <= 0.70)].N_c.mean()
        rows.append(_row("C7", "a jump of N_c at De = 0.6 (mean N_c over 0.6-0.7 / over 0.5-0.6)", None,
                         float(after / before) if before else None, "1", None, "Fig 5 coarse sweep (counts.csv)",
                         "the paper attributes the jump to cluster splitting and its counting rule",
                         verdict="agrees" if before and after / before > 1.2 else "disagrees"))
    if fig7_peaks is not None and not fig7_peaks.empty:
        u = fig7_peaks[fig7_peaks.quantity == "Ue2"]
        by = varied_resolution(u) or "N"
        # from the coarsest to the finest resolution: N ascending, h descending
        p = u.groupby(by).noise_floor.first().sort_index(ascending=(by != "h_um"))
        unit = " um" if by == "h_um" else ""
        note = ", ".join(f"{by}={int(k)}{unit}: {v:.2e}" for k, v in p.items())
        ok = len(p) >= 2 and p.iloc[-1] < p.iloc[0]
        rows.append(_row("C6", "white-noise floor above 3 kHz falls as the resolution grows (none at N = 200)", None,
                         f"floor ratio finest/coarsest = {p.iloc[-1] / p.iloc[0]:.2f}" if len(p) >= 2 else None,
                         "m^3/N", None, "Fig 7 sweep (peaks.csv)", note,
                         verdict="agrees" if ok else "disagrees"))
    return rows


def total_cylinder_peak_ratio(radii: dict, material: dict) -> dict:
    """Amplitude ratio of the first to the second spectral peak of the total cylinder alone under a
    pressure step, in closed form: mode m contributes U_m(r) p0 <phi_T, U_m> cos(omega_m t)."""
    from cylimpact.model.eigen_table import build_eigen_set
    from cylimpact.model.lame import lame_coefficients
    from cylimpact.model.projections import lame_onto_modes
    from cylimpact.model.modes import mode_values

    mat, g = Material(**material), Geometry(**radii)
    es = build_eigen_set(g, 3, mat)
    T = es.total
    A, B = lame_coefficients(g.a1, g.b2, 1.0, 0.0, mat)
    z = np.zeros(3)
    proj = lame_onto_modes(A, B, g.a1, g.b2, T.wavenumber, T.U_a, z, T.U_b, z, mat)
    out = {}
    for name, r in (("a1", g.a1), ("b1", g.b1), ("b2", g.b2)):
        U, _ = mode_values(T.wavenumber, T.norm_constant, g.a1, r, mat)
        amp = np.abs(U * proj)
        out[name] = amp[0] / amp[1]
    return out


def peak_ratio_claim(radii, material) -> dict:
    r = total_cylinder_peak_ratio(radii, material)
    return _row("F5", "total cylinder alone: first peak / second peak", 1 / 3, r["b1"], "1", 1.0,
                "closed form (report.total_cylinder_peak_ratio)",
                "closed-form mode amplitudes of u at r = b1 (at a1: {:.2f}, at b2: {:.2f}); the second peak is the "
                "6753.9 Hz mode; the paper does not say where it measured, nor which ratio (1/3 or 3)".format(r["a1"], r["b2"]),
                rel=True)


def md_table(df: pd.DataFrame, floatfmt="{:.4g}") -> str:
    """A pandas table as a GitHub markdown table (no optional dependency)."""
    cell = lambda v: floatfmt.format(v) if isinstance(v, (float, np.floating)) else str(v)
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    rule = "|" + "---|" * len(df.columns)
    return "\n".join([head, rule] + ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)])


def energy_table(tables: list) -> pd.DataFrame:
    """One row per figure sweep: the energy audit of its runs (J/m at p0).

    tables: [(figure, sweep label, DataFrame with energy_* and detection columns)]. The continuum
    conserves E = kinetic + strain - work of p1 (E = 0 at t = 0); the oscillation energy available
    is ~1.1 J/m for the main geometry at p0 = 1 MPa (docs/methods/solver-energy.md).
    """
    rows = []
    for fig, label, df in tables:
        if "energy_last_J_per_m" not in df:
            continue
        d = df.drop_duplicates(subset=[c for c in ("delta_e", "N", "n", "detection", "h_um") if c in df])
        drift = d.energy_last_J_per_m - d.energy_first_J_per_m
        det = sorted({str(x) for x in d.detection.fillna("") if str(x)}) if "detection" in d else []
        rows.append({"figure": fig, "sweep": label, "runs": len(d), "detection": ",".join(det) or "–",
                     "E_first_mean_J_per_m": float(d.energy_first_J_per_m.mean()),
                     "drift_min_J_per_m": float(drift.min()), "drift_max_J_per_m": float(drift.max()),
                     "runaway": bool((drift > 1.0).any())})
    return pd.DataFrame(rows)


def cluster_rule_sensitivity(runs: list, t_ref: float, fractions=(0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0)):
    """N_c of each run against the cluster rule's gap_fraction (analysis.cluster_gap_fraction)."""
    from cylimpact.analysis.sweep import contacts
    from cylimpact.analysis.clusters import cluster_count_vs_parameter

    cols = {}
    for run in runs:
        ti, ts, pk = contacts(run.events)
        t1 = float(run.t_stop) + 1e-12
        df = cluster_count_vs_parameter(ti, ts, np.nan_to_num(pk), (0.0, t1), t_ref, fractions)
        ident = run.identity()
        res = f"h={ident['h_um']}um" if ident["solver"] == "wave" else f"N={ident['N']}"
        cols[f"De={ident['delta_e']:g}, {res}"] = df.n_clusters.to_numpy()
    return pd.DataFrame({"gap_fraction": list(fractions), **cols})


def intermittency_claim(counts: pd.DataFrame | None) -> dict:
    """Bursts of impacts interrupting the free oscillation near De = 2.725 become rarer as De grows:
    N_i (impacts in the run) should fall with De across the Fig 11 clearances."""
    if counts is None or counts.empty:
        return _row("I1", "intermittency near De = 2.725: bursts more frequent as De decreases", None, None, "", None, "Fig 11")
    c = counts.sort_values("delta_e")
    trend = float(np.corrcoef(c.delta_e, c.N_i)[0, 1]) if len(c) > 2 else np.nan
    note = ", ".join(f"De={r.delta_e:g}: {r.N_i}" for r in c.itertuples())
    return _row("I1", "intermittency near De = 2.725: bursts of impacts more frequent as De decreases "
                "(correlation of N_i with De)", None, trend, "1", None, "Fig 11 sweep (counts.csv)",
                f"impacts per run: {note}; the bursts themselves: Fig 11", verdict="agrees" if trend < -0.5 else "disagrees")


WHY = {
    "S1": "f1 is set by the share of time in contact, which depends on how much energy the scheme keeps "
          "(refined loses ~0.5 J/m per 50 ms, the paper's grid gains); the paper's window is not stated",
    "S4": "resolution-limited in both: the paper's value matches a ~7 ms window",
    "C2": "the exact event search resolves contacts shorter than the paper's 0.8 us step (4 of the 25 here)",
    "C4": "panel (d) (De = 1.9, our choice: the caption omits it) has fewer contacts in our 12 ms window",
    "C5": "our clusters at De >= 1.8 still hold ~3 contacts each; the paper's grid merges or misses short ones",
    "C6": "the median level above 3 kHz grows with N here: more modes carry more ringing after each impact",
    "D1": "long runs are numerically damped in refined mode (energy audit): after the transient the motion settles "
          "towards nearly linear vibration (few or no impacts), and its local slopes have no plateau at 2; the paper's "
          "sampling and scaling region are not stated",
    "F5": "the second root (6753.9 Hz) has a small amplitude at b1; the paper may have meant 3 or another radius",
}


# the wave solver keeps all the energy and has sharp fronts: where the modal reason does not apply
WHY_WAVE = {
    "S1": "the wave solver conserves energy and gives this f1 too, so the difference is not the modal method's "
          "energy loss; the paper's window (not stated) and its grid events (which gain energy) remain",
    "C2": "the wave solver resolves every contact of its sharp fronts (N_i grows as 1/h: Fig 4 under the wave "
          "solver), so a sub-impact count belongs to the resolution, not to the cylinders",
    "D1": "the wave solver keeps the energy and the motion never settles (the analysed part starts at the settling "
          "cap); the local slopes climb towards the embedding dimension without a plateau, and D2 saturates near 3: "
          "no low-dimensional attractor at this embedding",
}


WHY_MIXED = ("the motion is weakly chaotic: a relative change of De by 1e-12 gives another realisation "
             "of the same attractor, and the peak moves (or vanishes) with it; a single run cannot decide")

# claim id -> (De, column of spectral_robustness.csv, paper value, relative tolerance)
ROBUST_CLAIMS = {"S1": (0.6, "f1_hz", 1981.0, 0.02), "S2": (0.6, "f2_hz", 3869.0, 0.02),
                 "S3": (1.5, "f2_over_f1", 1.6, 0.03)}


def robustness(table: pd.DataFrame, realisations: pd.DataFrame | None) -> pd.DataFrame:
    """Set the single-run verdicts of S1-S3 beside their realisations (benchmarks/spectral_robustness.py).

    Each note gets the realisations' range and how many of them agree; a claim on which the
    realisations split gets the verdict 'mixed'."""
    if realisations is None or realisations.empty:
        return table
    t = table.copy()
    for cid, (de, col, paper, tol) in ROBUST_CLAIMS.items():
        r = realisations[np.isclose(realisations.delta_e, de)]
        rows = t.index[t.id == cid]
        if not len(r) or not len(rows):
            continue
        v = r[col].to_numpy(float)
        found = v[np.isfinite(v)]
        k, m = int(np.sum(np.abs(found - paper) <= tol * abs(paper))), v.size
        span = f"{found.min():.4g}–{found.max():.4g}" if found.size else "none found"
        note = (f"{m} realisations (De (1 + eps), |eps| <= {np.abs(r.rel_perturbation).max():.0e}): {span}"
                + (f", {m - found.size} without the peak" if found.size < m else "") + f"; {k} of {m} agree")
        i = rows[0]
        t.at[i, "note"] = (t.at[i, "note"] + "; " if t.at[i, "note"] else "") + note
        if 0 < k < m:
            t.at[i, "verdict"] = "mixed"
    return t


def add_reasons(table: pd.DataFrame, solver: str = "modal") -> pd.DataFrame:
    """Append the known reason to the note of each disagreement (and of each mixed verdict) of the
    claims computed with `solver` (the wave solver's reasons replace the modal ones where they differ)."""
    t = table.copy()
    reasons = {**WHY, **WHY_WAVE} if solver == "wave" else WHY
    for i, r in t.iterrows():
        why = reasons.get(r.id) if r.verdict == "disagrees" else WHY_MIXED if r.verdict == "mixed" else None
        if why:
            t.at[i, "note"] = (r.note + "; " if r.note else "") + "why: " + why
    return t


# ------------------------------------------------------------------ beyond the paper: is it chaos?

def _solver_text(table: pd.DataFrame, solver: str) -> str:
    """'modal, N = 200' or 'wave, h = 1000 um' from a chaos table's identity columns."""
    if solver == "wave":
        hs = sorted({int(h) for h in table["h_um"].dropna()}) if "h_um" in table else []
        return "wave, h = " + "/".join(map(str, hs)) + " um" if hs else "wave"
    Ns = sorted({int(n) for n in table["N"].dropna()}) if "N" in table else []
    return "modal, N = " + "/".join(map(str, Ns)) if Ns else "modal"


def chaos_table(table: pd.DataFrame) -> pd.DataFrame:
    """The per-clearance chaos verdicts of one sweep under one solver (chaos.csv), for the report:
    Delta_e, lambda +- error (1/s), converged, K and its input, impacts in the window, impact-map
    period, verdict."""
    from cylimpact.analysis.chaos_stage import class_of

    t = table.sort_values("delta_e")
    per = t["map_period"].to_numpy(float)
    return pd.DataFrame({
        "De (m^3/N)": t["delta_e"].to_numpy(float),
        "lambda (1/s)": [f"{a:.4g} ± {b:.2g}" if np.isfinite(a) else "not computed"
                         for a, b in zip(t["lambda_per_s"], t["lambda_err_per_s"])],
        "converged": ["yes" if bool(c) else "no" for c in t["lambda_converged"]],
        "K": [f"{k:.3f} ({s})" if np.isfinite(k) else "–" for k, s in zip(t["K"], t["K_source"].fillna(""))],
        "impacts": t["n_impacts"].astype(int).to_numpy(),
        "map period": ["–" if not np.isfinite(p) else "none" if p == 0 else str(int(p)) for p in per],
        "verdict": t["verdict"].astype(str).to_numpy(),
        "class": [class_of(str(v)) for v in t["verdict"]],
    })


def _majority_row(*args, **kw) -> dict:
    """A claim row whose tolerance is 'majority' (of the clearances of the paper's range)."""
    r = _row(*args, **kw)
    r["tolerance"] = "majority of the range's clearances"
    return r


def _range_claim(cid, t, lo, hi, want, claim, src, solver_txt):
    from cylimpact.analysis.chaos_stage import class_of, lambda_sign

    d = t[(t.delta_e >= lo - 1e-9) & (t.delta_e <= hi + 1e-9)]
    if not len(d):
        return _majority_row(cid, claim, want, None, "clearances", None, src,
                             f"no clearance of this sweep in {lo:g}–{hi:g} ({solver_txt})")
    cls = d.verdict.astype(str).map(class_of)
    counts = d.verdict.astype(str).value_counts().to_dict()
    hit, other = int((cls == want).sum()), int((cls == ("regular" if want == "chaotic" else "chaotic")).sum())
    lam = d.lambda_per_s.to_numpy(float)
    signs = pd.Series([lambda_sign(a, b) for a, b in zip(lam, d.lambda_err_per_s)]).value_counts().to_dict()
    ks = d.K_says.fillna("").astype(str).replace("", "not computed").value_counts().to_dict()
    note = (f"{solver_txt}; De {lo:g}–{hi:g}: " + ", ".join(f"{v} {n}" for v, n in sorted(counts.items()))
            + f"; lambda {np.nanmin(lam):.3g}–{np.nanmax(lam):.3g} 1/s, its sign alone: "
            + ", ".join(f"{k} {n}" for k, n in sorted(signs.items()))
            + "; K alone: " + ", ".join(f"{k} {n}" for k, n in sorted(ks.items())))
    verdict = "agrees" if hit > len(d) / 2 else "disagrees" if other > len(d) / 2 else "mixed"
    if verdict == "mixed":
        note += "; mixed: no majority either way (the indicators disagree, or the runs split)"
    return _majority_row(cid, claim, want, f"{want} {hit} of {len(d)}", "clearances", None, src, note,
                         verdict=verdict)


def chaos_claims(table: pd.DataFrame | None, solver: str, source: str = "Fig 15 sweep (chaos.csv)") -> list:
    """The paper's regimes (analysis.chaos_stage.PAPER_REGIMES) beside the chaos verdicts of one
    sweep under one solver (its chaos.csv): one row per regime (our verdict class in the paper's
    range: agrees when the majority of its clearances read as the paper says) and a qualitative
    row with this method's read-off (the ranges of De it reads chaotic / regular).  Rows have the
    columns of every claim row; ids X1-X6 (the solver is named in the source)."""
    from cylimpact.analysis.chaos_stage import PAPER_REGIMES, readoff_text

    ids = ("X1", "X2", "X3", "X4", "X5")
    src = f"{source}, {solver}"
    if table is None or table.empty:
        rows = [_majority_row(cid, text, kind, None, "clearances", None, src)
                for cid, (_, lo, hi, kind, text) in zip(ids, PAPER_REGIMES)]
        return rows + [_row("X6", "regimes read off the chaos verdicts", None, None, "", None, src)]
    txt = _solver_text(table, solver)
    rows = [_range_claim(cid, table, lo, hi, kind, f"{text}: {'regular (periodic or quasi-periodic)' if kind == 'regular' else 'chaotic'} "
                         f"for De in {lo:g}–{hi:g}", src, txt)
            for cid, (_, lo, hi, kind, text) in zip(ids, PAPER_REGIMES)]
    read = readoff_text(table.delta_e.to_numpy(float), table.verdict.astype(str).to_numpy())
    conv = int(table.lambda_converged.astype(bool).sum())
    rows.append(_row("X6", "regimes read off the chaos verdicts (lambda, K, impact map) along De",
                     "periodic < 0.5; quasi-periodic 0.5/0.6–1.5; chaotic 1.9; intermittent 2.725; periodic large De",
                     read, "De ranges (m^3/N)", None, src,
                     f"{txt}; {len(table)} clearances, lambda converged in {conv}; twins to "
                     f"{float(table.t_end_s.max()) * 1e3:g} ms; runs of fewer than 3 clearances are counted as "
                     "exceptions of the range they interrupt"))
    return rows
