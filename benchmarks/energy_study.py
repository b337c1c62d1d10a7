"""Energy jumps at the projections of the modal solver: scaling with N and n, and chatter.

The continuum contact model conserves K + S - W (kinetic + strain - work of p1); the modal
solver conserves it exactly between events, so every change is a jump at a projection
(energy_after - energy_before of the event table).  This script measures, over 50 ms runs
of the main geometry 0.2/0.4/0.6 m with a step load:

* total drift E(t_end) - E(0) and per-event jumps for N in (25..400) at n = 100 and n in
  (25..400) at N = 100, both detection modes, Delta_e in (0.5, 1.9);
* the jump of the FIRST impact (before any chaos: a clean convergence measure in N);
* contact durations: fraction shorter than 1 us, share of the loss in those contacts;
* the Fig. 6 comparison (Delta_e = 0.1, N = 1, 2, 200): contacts, clusters, timing of
  contact groups, correlation of smoothed P2e envelopes.

Writes results/benchmarks/energy_scaling.csv, energy_fig6.csv and energy_scaling.png.

    /work/venv/bin/python benchmarks/energy_study.py
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from cylimpact.solvers.modal import simulate
from cylimpact.analysis.clusters import find_clusters
from cylimpact.model.eigen_table import build_eigen_set
from cylimpact.model.material import Geometry
from cylimpact.solvers.modal.model import build_model
from cylimpact.solvers.modal.simulate import SeriesSpec

ROOT = Path(__file__).resolve().parents[1]
GEO = Geometry(0.2, 0.4, 0.6)
F_TOTAL = 2052.6   # Hz, reference period for the cluster rule
SHORT = 1e-6       # s, "short" contact


def contact_table(ev):
    """Per contact: impact time, duration (s), energy jump of impact + its separation (J/m)."""
    t, kind = ev["time"], ev["kind"]
    jump = ev["energy_after"] - ev["energy_before"]
    imp = np.flatnonzero(kind == 1)
    rows = []
    for i in imp:
        if i + 1 < t.size and kind[i + 1] == 2:
            rows.append((t[i], t[i + 1] - t[i], jump[i] + jump[i + 1], jump[i], jump[i + 1]))
    return np.array(rows).reshape(-1, 5)


def study_run(es, de, n, det, t_end):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = simulate.run(build_model(es, de), t_end, n=n, detection=det)
    ev = res.events
    jump = ev["energy_after"] - ev["energy_before"]
    ct = contact_table(ev)
    short = ct[:, 1] < SHORT if ct.size else np.zeros(0, bool)
    first_impact = jump[0] if jump.size and ev["kind"][0] == 1 else np.nan
    loss = -jump.sum()
    return dict(
        delta_e=de, N=es.total.n_modes, n=n, detection=det, status=res.status, t_stop_s=res.t_stop,
        events=int(jump.size), contacts=int(ct.shape[0]),
        drift_J_per_m=float(jump.sum()),
        E0_truncation_J_per_m=float(ev["energy_before"][0]) if jump.size else np.nan,
        first_impact_jump=float(first_impact),
        mean_abs_jump=float(np.abs(jump).mean()) if jump.size else np.nan,
        median_abs_jump=float(np.median(np.abs(jump))) if jump.size else np.nan,
        max_pos_jump=float(jump.max()) if jump.size else np.nan,
        n_pos_jumps=int(np.sum(jump > 1e-12)),
        impact_loss=float(-jump[ev["kind"] == 1].sum()),
        separation_loss=float(-jump[ev["kind"] == 2].sum()),
        frac_short_contacts=float(short.mean()) if ct.size else np.nan,
        frac_loss_in_short=float(-ct[short, 2].sum() / loss) if ct.size and loss != 0 else np.nan,
        mean_loss_short=float(-ct[short, 2].mean()) if short.any() else np.nan,
        mean_loss_long=float(-ct[~short, 2].mean()) if (~short).any() else np.nan,
        median_duration_us=float(np.median(ct[:, 1]) * 1e6) if ct.size else np.nan,
        wall_s=res.wall_s,
    ), ct


def fig6(t_end=0.02, n=100, det="refined"):
    """Delta_e = 0.1: N = 1, 2, 200.  Envelope = P2e smoothed by a 0.1 ms moving maximum."""
    out, env, groups = [], {}, {}
    for N in (1, 2, 200):
        es = build_eigen_set(GEO, N)
        res = simulate.run(build_model(es, 0.1), t_end, n=n, detection=det,
                           series=SeriesSpec(("P2e", "contact"), 0.0, t_end, 1))
        ev = res.events
        ti = ev["time"][ev["kind"] == 1]
        ts = ev["time"][ev["kind"] == 2]
        ts = np.concatenate([ts, np.full(ti.size - ts.size, np.nan)])
        pk = ev["P2e_peak"][ev["kind"] == 2]
        pk = np.concatenate([pk, np.zeros(ti.size - pk.size)])
        cr = find_clusters(ti, ts, np.nan_to_num(pk), (0.0, t_end), 1.0 / F_TOTAL) if ti.size else None
        tab = cr.table if cr is not None else None
        p = np.nan_to_num(res.series["P2e"]) * (res.series["contact"] > 0)
        w = int(round(1e-4 / res.params["dt_s"]))
        m = p[: p.size // w * w].reshape(-1, w).max(1)          # 0.1 ms bins
        env[N] = m
        frac_contact = float(np.mean(res.series["contact"] > 0))
        starts = tab.t_start_s.to_numpy() if tab is not None else np.array([])
        groups[N] = starts
        out.append(dict(N=N, detection=det, n=n, t_end_s=t_end, impacts=int(ti.size),
                        clusters=int(cr.n_clusters) if cr is not None else 0,
                        max_subimpacts=int(tab.n_subimpacts.max()) if tab is not None and len(tab) else 0,
                        contact_time_fraction=frac_contact,
                        max_P2e=float(p.max()), mean_P2e=float(p.mean()),
                        first_impact_us=float(ti[0] * 1e6) if ti.size else np.nan,
                        cluster_starts_ms=" ".join(f"{x * 1e3:.3f}" for x in starts[:12])))
    for row in out:
        N = row["N"]
        ok = env[N].std() > 0
        row["corr_envelope_vs_N200"] = float(np.corrcoef(env[N], env[200])[0, 1]) if ok else np.nan
        row["corr_envelope_vs_N200_first5ms"] = float(np.corrcoef(env[N][:50], env[200][:50])[0, 1]) if env[N][:50].std() > 0 else np.nan
    return pd.DataFrame(out), env


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--t-end", type=float, default=0.05)
    ap.add_argument("--N", type=int, nargs="+", default=[25, 50, 100, 200, 400])
    ap.add_argument("--n", type=int, nargs="+", default=[25, 50, 100, 200, 400])
    ap.add_argument("--delta-e", type=float, nargs="+", default=[0.5, 1.9])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "benchmarks")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rows, hist = [], {}
    eig = {N: build_eigen_set(GEO, N) for N in sorted(set(args.N) | {100})}
    combos = [(N, 100, "N-sweep") for N in args.N] + [(100, n, "n-sweep") for n in args.n if n != 100]
    for de in args.delta_e:
        for N, n, sweep in combos:
            for det in ("refined", "paper"):
                row, ct = study_run(eig[N], de, n, det, args.t_end)
                row["sweep"] = sweep if not (N == 100 and n == 100) else "both"
                rows.append(row)
                if n == 100:
                    hist[(de, N, det)] = ct
                print({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in row.items()}, flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(args.out / "energy_scaling.csv", index=False)
    f6, env = fig6()
    f6p, _ = fig6(det="paper")
    f6 = pd.concat([f6, f6p], ignore_index=True)
    print(f6.to_string(), flush=True)
    f6.to_csv(args.out / "energy_fig6.csv", index=False)
    plot(df, hist, env, args.out / "energy_scaling.png")


def _resolution_ticks(ax, values):
    """Ticks at the N or n values that were run, in plain numbers (log axes otherwise overprint)."""
    import matplotlib.ticker

    v = sorted(set(int(u) for u in values))
    ax.set_xticks(v, labels=[str(u) for u in v])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def _drift_panel(ax, df, x, xlabel):
    """Total energy drift (J/m) against resolution x ('N' or 'n'), one line per clearance and mode."""
    for (de, det), g in df.groupby(["delta_e", "detection"]):
        g = g.sort_values(x)
        ax.semilogx(g[x], g.drift_J_per_m, "-o" if det == "refined" else "--s", label=f"{det}, Δe = {de:g}")
    ax.axhline(0, color="k", lw=0.5)
    _resolution_ticks(ax, df[x])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("total energy drift over run (J/m)")
    ax.set_ylim(-2, 2)
    ax.legend(fontsize=7)


def plot(df, hist, env, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 3, figsize=(15, 8.5))
    _drift_panel(axs[0, 0], df[df.n == 100], "N", "modes per cylinder N (n = 100)")
    _drift_panel(axs[0, 1], df[df.N == 100], "n", "step divisor n (N = 100)")
    ax = axs[0, 2]
    for (de, det), g in df[df.n == 100].groupby(["delta_e", "detection"]):
        g = g.sort_values("N")
        ax.loglog(g.N, -g.first_impact_jump, "-o" if det == "refined" else "--s", label=f"{det}, Δe = {de:g}")
    Ns = np.array([25, 400])
    ax.loglog(Ns, 0.4 / Ns, "k:", label="∝ 1/N")
    _resolution_ticks(ax, df[df.n == 100].N)
    ax.set_xlabel("modes per cylinder N (n = 100)")
    ax.set_ylabel("energy lost at the first impact (J/m)")
    ax.legend(fontsize=7)
    ax = axs[1, 0]
    bins = np.logspace(-10, -3.5, 40)
    for N in (50, 100, 200, 400):
        ct = hist.get((0.5, N, "refined"))
        if ct is not None and ct.size:
            ax.hist(ct[:, 1], bins=bins, histtype="step", label=f"N = {N}")
    ax.axvline(SHORT, color="grey", ls=":")
    ax.set_xscale("log")
    ax.set_xlabel("contact duration (s), refined, Δe = 0.5, n = 100")
    ax.set_ylabel("contacts per bin (50 ms)")
    ax.legend(fontsize=7)
    ax = axs[1, 1]
    for N in (50, 100, 200, 400):
        ct = hist.get((0.5, N, "refined"))
        if ct is not None and ct.size:
            ax.loglog(ct[:, 1], np.maximum(-ct[:, 2], 1e-12), ".", ms=2, label=f"N = {N}")
    ax.set_xlabel("contact duration (s), refined, Δe = 0.5")
    ax.set_ylabel("energy lost by the contact (J/m)")
    ax.legend(fontsize=7, markerscale=4)
    ax = axs[1, 2]
    for N, m in env.items():
        ax.plot(np.arange(m.size) * 0.1, m + (0 if N == 200 else (0.25 if N == 2 else 0.5)), lw=0.8,
                label=f"N = {N}" + ("" if N == 200 else f" (+{0.25 if N == 2 else 0.5})"))
    ax.set_xlabel("t (ms), Δe = 0.1, refined, n = 100")
    ax.set_ylabel("max P2e per 0.1 ms bin (offset)")
    ax.legend(fontsize=7)
    fig.suptitle("Energy jumps at projections, 50 ms runs, geometry 0.2/0.4/0.6 m, step load")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
