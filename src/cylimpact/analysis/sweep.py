"""Stages 3-5 on the runs of one sweep: counts and clusters, spectra, delay embedding and D1.

Functions take the list of runs returned by sim_io.read_runs and return pandas tables or
dicts of arrays; the workflow scripts only read and write files.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from cylimpact.analysis.clusters import find_clusters
from cylimpact.analysis.dimension import correlation_dimension_nolds, information_dimension
from cylimpact.analysis.embedding import delay_embed, tau_to_samples
from cylimpact.model.material import Material
from cylimpact.model.modes import wavenumbers
from cylimpact.analysis.spectra import amplitude_spectrum, find_spectral_peaks, linewidth_fwhm, noise_floor

RUN_KEYS = ("delta_e", "N", "n", "detection")


def reference_period(radii: dict, material: dict) -> float:
    """1/f_T (s): period of the first mode of the welded total cylinder a1..b2."""
    mat = Material(**{k: float(material[k]) for k in ("lam", "mu", "wave_speed")})
    k1 = wavenumbers(float(radii["a1"]), float(radii["b2"]), 1, mat)[0]
    return 2 * np.pi / (k1 * mat.wave_speed)


def contacts(events: dict):
    """(impact times, matching separation times or NaN, peak P2e of each contact)."""
    kind, t = events["kind"], events["time"]
    imp = np.flatnonzero(kind == 1)
    sep_t = np.full(imp.size, np.nan)
    peak = np.full(imp.size, np.nan)
    for k, i in enumerate(imp):
        if i + 1 < kind.size and kind[i + 1] == 2:
            sep_t[k], peak[k] = t[i + 1], events["P2e_peak"][i + 1]
    return t[imp], sep_t, peak


def _run_id(run: dict) -> dict:
    p = run.params
    return {"delta_e": float(p["delta_e"]), "N": int(p["N"]), "n": int(p["n"]), "detection": str(p["detection"])}


def energy_audit(run: dict) -> dict:
    """Energy (J/m at p0) before the first and after the last event, and the sum of all jumps."""
    ev = run.events
    if not ev["time"].size:
        return {"energy_first_J_per_m": np.nan, "energy_last_J_per_m": np.nan, "energy_jump_sum_J_per_m": 0.0}
    return {"energy_first_J_per_m": float(ev["energy_before"][0]), "energy_last_J_per_m": float(ev["energy_after"][-1]),
            "energy_jump_sum_J_per_m": float(np.sum(ev["energy_after"] - ev["energy_before"]))}


def counts_and_clusters(runs: list, gap_fraction: float, t_ref: float):
    """Per-run counts (N_i, N_c, energy audit) and the per-cluster table of every run."""
    rows, tables = [], []
    for k, run in enumerate(runs):
        ti, ts, pk = contacts(run.events)
        t_stop = float(run.t_stop)
        res = find_clusters(ti, ts, np.nan_to_num(pk, nan=0.0), (0.0, t_stop + 1e-12), t_ref, gap_fraction)
        ev = run.events
        dur = ts - ti
        rows.append({"run": k, **_run_id(run), "N_i": res.n_impacts, "N_c": res.n_clusters,
                     "n_events": int(ev["time"].size), "status": run.status,
                     "t_stop_s": t_stop, **energy_audit(run),
                     "short_contacts_below_1us": int(np.sum(dur < 1e-6)),
                     "forced_events": int(np.sum(ev["forced"]))})
        tab = res.table.copy()
        tab.insert(0, "run", k)
        for key, val in _run_id(run).items():
            tab.insert(1, key, val)
        tables.append(tab)
    clusters = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    return pd.DataFrame(rows), clusters


def spectra(runs: list, t_cut_s: float, f_noise_hz: float = 3000.0, window: str = "hann"):
    """Amplitude spectra of every stored series quantity, and a table of peaks and noise floors.

    Returns (spec, peaks): spec[(run, quantity)] = (freq_hz, amplitude); peaks has one row per
    detected peak with the run's f1 (largest peak between 1 and 3 kHz), its FWHM linewidth
    and the median amplitude above f_noise_hz (white-noise floor).
    """
    spec, rows = {}, []
    for k, run in enumerate(runs):
        s = run.series
        dt = float(s["t"][1] - s["t"][0])
        for q in (q for q in ("Ue1", "Ue2", "P2e") if q in s):
            f, a = amplitude_spectrum(s[q], dt, t_cut_s, window)
            spec[(k, q)] = (f, a)
            pk = find_spectral_peaks(f, a, window, rel_height=1e-3, max_peaks=12)
            band = pk[(pk.freq_hz > 1000) & (pk.freq_hz < 3000)]
            f1 = float(band.freq_hz.iloc[0]) if len(band) else np.nan
            lw = linewidth_fwhm(f, a, f1) if np.isfinite(f1) else (np.nan, np.nan)
            floor = noise_floor(f, a, f_noise_hz)
            for _, p in pk.iterrows():
                rows.append({"run": k, **_run_id(run), "quantity": q, "freq_hz": p.freq_hz,
                             "amplitude": p.amplitude, "f1_hz": f1,
                             "f1_fwhm_hz": float(np.atleast_1d(lw)[0]),
                             "resolution_hz": float(f[1] - f[0]), "noise_floor": floor, **energy_audit(run)})
    return spec, pd.DataFrame(rows)


def dimensions(runs: list, tau_s: float, dim: int, n_points: int, quantity: str = "Ue2",
               nolds_points: int = 2000):
    """D1 by box counting of the delay embedding of `quantity`, with nolds' D2 as a cross-check."""
    rows, curves = [], {}
    for k, run in enumerate(runs):
        s = run.series
        dt = float(s["t"][1] - s["t"][0])
        lag = tau_to_samples(tau_s, dt)
        x = s[quantity]
        pts = delay_embed(x, lag, dim)[-n_points:]
        r = information_dimension(pts)
        d2, _ = correlation_dimension_nolds(x, dim, lag, max_points=nolds_points)
        curves[k] = r
        rows.append({"run": k, **_run_id(run), "n_points": int(pts.shape[0]), "lag_samples": lag,
                     "tau_s": lag * dt, "D1": r.d1, "D1_err": r.d1_err, "D2_nolds": d2,
                     "D1_ge_D2": bool(r.d1 + r.d1_err >= d2), "status": run.status,
                     **energy_audit(run)})
    return pd.DataFrame(rows), curves
