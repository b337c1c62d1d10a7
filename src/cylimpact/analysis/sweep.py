"""Stages 3-5 on the runs of one sweep: counts and clusters, spectra, delay embedding, D1 and D2.

Functions take the list of runs returned by io.runs.read_sweep and return pandas tables or
dicts of arrays; the workflow scripts only read and write files.  Spectra and dimensions
analyse each run from `analysis_start` on (the measured end of its transient).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from cylimpact.analysis.clusters import find_clusters
from cylimpact.analysis.dimension import (compare_on_common_scales, correlation_dimension, information_dimension,
                                          nolds_cross_check)
from cylimpact.analysis.embedding import delay_embed, tau_to_samples
from cylimpact.analysis.noise_scales import MIN_NOISE_BINS, NOISE_SCALE_FACTOR, broadband_sigma, noise_band, noise_bound
from cylimpact.analysis.transient import Settling, settling_time
from cylimpact.model.material import Material
from cylimpact.model.modes import wavenumbers
from cylimpact.analysis.spectra import amplitude_spectrum, find_spectral_peaks, linewidth_fwhm, noise_floor

RUN_KEYS = ("delta_e", "N", "n", "detection", "solver", "h_um")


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


def run_id(run) -> dict:
    """The columns that identify a run in every analysis table (solvers.base.Run.identity)."""
    return run.identity()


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
        rows.append({"run": k, **run_id(run), "N_i": res.n_impacts, "N_c": res.n_clusters,
                     "n_events": int(ev["time"].size), "status": run.status,
                     "t_stop_s": t_stop, **energy_audit(run),
                     "short_contacts_below_1us": int(np.sum(dur < 1e-6)),
                     "forced_events": int(np.sum(ev["forced"]))})
        tab = res.table.copy()
        tab.insert(0, "run", k)
        for key, val in run_id(run).items():
            tab.insert(1, key, val)
        tables.append(tab)
    clusters = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    return pd.DataFrame(rows), clusters


#: Defaults of config `analysis.settling` and `analysis.dimension` (config/config.yaml holds the same).
SETTLING_DEFAULTS = {"window_ms": 50.0, "rate_tol": 0.3, "energy_tol": 3.0, "energy_floor": 0.01,
                     "max_fraction": 0.5}
DIMENSION_DEFAULTS = {"n_offsets": 8, "min_occupancy": 5.0, "plateau_tol": 0.1, "plateau_decades": 0.5,
                      "n_ref": 4000, "theiler_ms": 1.0, "min_pairs": 2000, "nolds_points": 4000,
                      "noise_factor": NOISE_SCALE_FACTOR, "noise_f_lo_hz": 3000.0}


def analysis_start(run, min_start_s: float = 0.0, settling: dict | None = None) -> Settling:
    """End of the run's transient (`transient.settling_time`), never before min_start_s (s)."""
    cfg = {**SETTLING_DEFAULTS, **(settling or {})}
    return settling_time(run.events, float(run.t_stop), window_s=cfg["window_ms"] * 1e-3,
                         rate_tol=cfg["rate_tol"], energy_tol=cfg["energy_tol"],
                         energy_floor=cfg["energy_floor"], min_start_s=min_start_s,
                         max_fraction=cfg["max_fraction"])


def _settling_columns(st: Settling) -> dict:
    return {"t_start_s": st.t_start_s, "settled": st.settled, "t_rate_settled_s": st.t_rate_s,
            "t_energy_settled_s": st.t_energy_s, "settling_window_s": st.window_s}


def spectra(runs: list, t_cut_s: float, f_noise_hz: float = 3000.0, window: str = "hann",
            settling: dict | None = None):
    """Amplitude spectra of every stored series quantity, and a table of peaks and noise floors.

    Each run is analysed from ``analysis_start(run, t_cut_s)`` (absolute time, s).
    Returns (spec, peaks): spec[(run, quantity)] = (freq_hz, amplitude); peaks has one row per
    detected peak with the run's f1 (largest peak between 1 and 3 kHz), its FWHM linewidth,
    the median amplitude above f_noise_hz (white-noise floor) and the analysed start.
    """
    spec, rows = {}, []
    for k, run in enumerate(runs):
        s = run.series
        dt = float(s["t"][1] - s["t"][0])
        st = analysis_start(run, t_cut_s, settling)
        cut = max(0.0, st.t_start_s - float(s["t"][0]))             # relative to the series start
        for q in (q for q in ("Ue1", "Ue2", "P2e") if q in s):
            f, a = amplitude_spectrum(s[q], dt, cut, window)
            spec[(k, q)] = (f, a)
            pk = find_spectral_peaks(f, a, window, rel_height=1e-3, max_peaks=12)
            band = pk[(pk.freq_hz > 1000) & (pk.freq_hz < 3000)]
            f1 = float(band.freq_hz.iloc[0]) if len(band) else np.nan
            lw = linewidth_fwhm(f, a, f1) if np.isfinite(f1) else (np.nan, np.nan)
            floor = noise_floor(f, a, f_noise_hz)
            for _, p in pk.iterrows():
                rows.append({"run": k, **run_id(run), "quantity": q, "freq_hz": p.freq_hz,
                             "amplitude": p.amplitude, "f1_hz": f1,
                             "f1_fwhm_hz": float(np.atleast_1d(lw)[0]),
                             "resolution_hz": float(f[1] - f[0]), "noise_floor": floor,
                             **_settling_columns(st), **energy_audit(run)})
    return spec, pd.DataFrame(rows)


def _analysed_series(run, quantity, t_start_s):
    """Samples of `quantity` from t_start_s (s) up to the first non-finite one (chatter stop)."""
    t, x = run.series["t"], np.asarray(run.series[quantity], float)
    x = x[np.searchsorted(t, t_start_s):]
    bad = np.flatnonzero(~np.isfinite(x))
    return x[:bad[0]] if bad.size else x


def _plateau_columns(r, name, dim, tol) -> dict:
    """Plateau value, half-width, range and reason; saturated: the value is the embedding
    dimension within tol, so it only says D >= dim."""
    pl = r.plateau
    return {name: r.value, f"{name}_err": r.err, f"{name}_scale_hi": pl.scale_hi, f"{name}_scale_lo": pl.scale_lo,
            f"{name}_decades": pl.decades, f"{name}_reason": pl.reason or "plateau",
            f"{name}_saturated": bool(pl.found and r.value >= dim - tol)}


def dimension_of_points(pts, dt_s: float, settings: dict | None = None,
                        noise_sigma: float = float("nan")) -> tuple[dict, dict]:
    """D1, D2, the nolds cross-check and their comparison on common scales for (N, d) points.

    dt_s: sample spacing (s), for the Theiler window; noise_sigma: broadband level of the
    embedded series (its units; NaN: not measured), which bounds D1's box sides from below
    (`noise_scales.noise_bound`).  Returns (table columns, curves).
    """
    cfg = {**DIMENSION_DEFAULTS, **(settings or {})}
    tol, dec = cfg["plateau_tol"], cfg["plateau_decades"]
    d1 = information_dimension(pts, n_offsets=int(cfg["n_offsets"]), min_occupancy=cfg["min_occupancy"],
                               tol=tol, min_decades=dec)
    d1, eps_min = noise_bound(d1, noise_sigma, float(cfg["noise_factor"]), tol, dec)
    theiler = int(round(cfg["theiler_ms"] * 1e-3 / dt_s))
    d2 = correlation_dimension(pts, n_ref=int(cfg["n_ref"]), theiler=theiler, min_pairs=int(cfg["min_pairs"]),
                               tol=tol, min_decades=dec)
    dim = np.asarray(pts).shape[1]
    cols = {"length_L": d1.length, "noise_sigma_L": noise_sigma / d1.length, "D1_eps_min": eps_min,
            **_plateau_columns(d1, "D1", dim, tol), **_plateau_columns(d2, "D2", dim, tol),
            "theiler_samples": theiler, **nolds_cross_check(pts, d2, max_points=int(cfg["nolds_points"])),
            **compare_on_common_scales(d1, d2)}
    return cols, {"D1": d1, "D2": d2}


def _broadband_sigma(x, dt: float, run, f_lo_hz: float) -> float:
    """Broadband level of the embedded samples, between f_lo_hz and the series' pass-band edge
    (Nyquist for raw samples, whose edge is stored as 'none'); NaN when that band is too narrow."""
    edge = run.params.get("series_passband_hz")
    edge = None if edge is None or isinstance(edge, str) else float(edge)
    if noise_band(x.size, dt, f_lo_hz, edge).sum() < MIN_NOISE_BINS:
        return float("nan")
    return broadband_sigma(x, dt, f_lo_hz, edge)


def dimensions(runs: list, tau_s: float, dim: int, n_points: int, quantity: str = "Ue2",
               min_start_s: float = 0.0, settling: dict | None = None, settings: dict | None = None):
    """D1 (box counting) and D2 (correlation sum, nolds cross-check) of the delay embedding of
    `quantity`, from the end of each run's transient: the last ``n_points`` vectors after it."""
    rows, curves = [], {}
    f_lo = float({**DIMENSION_DEFAULTS, **(settings or {})}["noise_f_lo_hz"])
    for k, run in enumerate(runs):
        dt = float(run.series["t"][1] - run.series["t"][0])
        lag = tau_to_samples(tau_s, dt)
        st = analysis_start(run, min_start_s, settling)
        x = _analysed_series(run, quantity, st.t_start_s)
        pts = np.ascontiguousarray(delay_embed(x, lag, dim)[-n_points:])
        sigma = _broadband_sigma(x[-(pts.shape[0] + (dim - 1) * lag):], dt, run, f_lo)
        cols, curves[k] = dimension_of_points(pts, dt, settings, sigma)
        rows.append({"run": k, **run_id(run), "n_points": int(pts.shape[0]), "lag_samples": lag,
                     "tau_s": lag * dt, **_settling_columns(st), **cols, "status": run.status,
                     **energy_audit(run)})
    return pd.DataFrame(rows), curves
