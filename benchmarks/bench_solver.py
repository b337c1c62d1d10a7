"""Cost of the modal solver (solvers.modal.simulate.run and ModalTwin), issue #20 items 3 and 4.

Main geometry 0.2/0.4/0.6 m, step load, n = 100, refined detection unless stated.  Every timing is
the CPU time of the benchmarking thread (time.thread_time: the machine is shared, so wall time
also counts other processes' slices), min / median / max over --repeat runs after a warm-up
(numba compilation and the per-eigen-set caches excluded).  Writes to results/benchmarks/:

* solver_kernel.csv: ns per mode-step with no contact (Delta_e = 100, 50 ms), all-in and
  marginal (50 ms minus 5 ms run), beside the roofline of the stepping loop (operations and bytes
  per mode-step, this machine's assumed peak; ROOFLINE below);
* solver_events.csv: the 50 ms contact-heavy run (Delta_e = 0.5) at N = 50 ... 1600: wall, events,
  microseconds per event, split into projection (the state change's products timed alone on the
  run's matrices), stepping (marginal ns per mode-step x mode-steps) and the rest (event search,
  bookkeeping), the projection kind (dense panels: bit-identical to the old BLAS products;
  H-matrix above projection.STRUCTURED_ABOVE_N) and its relative error against the dense product;
  beside them the operations per event (grid steps, step searches, search midpoints and their
  mode-evaluations, Newton closings: kernel.Workspace.tally) and the floor they imply (EVENT_FLOOR);
* solver_twin.csv: a 100 ms ModalTwin at Delta_e = 0.5 (perturbed at 5 ms, renormalised every
  0.2 ms, the chaos stage's protocol) at N = 200 ... 1600, and the N-doubling ratios;
* solver_structured.csv: the H-matrix path against the dense path on one 50 ms run per N > 256
  (events, the first event time that differs by more than 1e-12 s, Ue at the end);
* solver.csv, solver_sweep.csv (the older tables: wall per run over N x n x detection x Delta_e,
  and the N = 200 clearance sweep), solver.png (all of it), solver_vectorisation.txt (vector
  instructions in the compiled loops).

    python benchmarks/bench_solver.py [--repeat 5] [--parts kernel events twin structured grid sweep vec]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from cylimpact.model.eigen_table import build_eigen_set
from cylimpact.model.material import Geometry
from cylimpact.solvers.modal import simulate
from cylimpact.solvers.modal.model import build_model

ROOT = Path(__file__).resolve().parents[1]
GEO = Geometry(0.2, 0.4, 0.6)
PARTS = ("kernel", "events", "twin", "structured", "grid", "sweep", "vec")
# The stepping loop (kernel.rotate_and_event) per mode and step: w *= (cr + i ci) is 2 multiplies +
# 2 fused multiply-adds, the event function's two sums 2 FMAs; it loads wr, wi, cr, ci, a, b and
# stores wr, wi (8-byte doubles).  Peak of this CPU (lscpu: AMD EPYC, family 26 = Zen 5, 2 cores of
# a KVM guest, 2.6 GHz nominal, AVX-512): 2 x 512-bit FMA pipes = 16 double ops per cycle, 2 x
# 512-bit loads and 1 x 512-bit store per cycle from L1 (assumed: no performance counters here).
ROOFLINE = dict(ops_per_mode_step=6, load_bytes=48, store_bytes=16, ghz=2.6, ops_per_cycle=16,
                load_bytes_per_cycle=128, store_bytes_per_cycle=64)
# The floor of one refined event from its operations (counted by the kernels' Workspace.tally), at the
# same assumed peak: the projection's 2 FMAs per stored double of the two matrices (dense: 4 N^2 FMAs
# over 2 N^2 doubles; H-matrix: hmatrix.storage) at 64 B per cycle from L2 or, when what both
# directions read exceeds the 1 MiB L2 (dense: 4 N^2 doubles, from N = 180 on), 32 B per cycle from
# L3 (assumed); every midpoint of the dyadic search, every search's step back and every grid step is one
# pass over the state's M modes at the stepping loop's 6 ops and 64 bytes per mode; per event two
# in-order sums (_event_sums before, _stretch_sums after: latency-bound chains, 3 cycles per mode,
# the FP add latency) and two cis() passes (~30 ops per mode).
EVENT_FLOOR = dict(l2_bytes=2**20, l2_bytes_per_cycle=64, l3_bytes_per_cycle=32, chain_cycles_per_mode=3.0,
                   cis_ops_per_mode=30)


def roofline_ns():
    """(compute floor, L1 floor) of one mode-step in ns at the assumed peak."""
    r = ROOFLINE
    compute = r["ops_per_mode_step"] / r["ops_per_cycle"] / r["ghz"]
    memory = max(r["load_bytes"] / r["load_bytes_per_cycle"], r["store_bytes"] / r["store_bytes_per_cycle"]) / r["ghz"]
    return compute, memory


def cpu_times(fn, repeat):
    """CPU seconds of `repeat` calls of fn (after one warm-up call) and the last result."""
    res = fn()
    out = []
    for _ in range(repeat):
        c0 = time.thread_time()
        res = fn()
        out.append(time.thread_time() - c0)
    return np.array(out), res


def _fmt(row):
    return ", ".join(f"{k}={v:.4g}" if isinstance(v, (float, np.floating)) else f"{k}={v}" for k, v in row.items())


def stats(prefix, x, scale=1.0):
    x = np.asarray(x) * scale
    return {f"{prefix}_min": float(x.min()), f"{prefix}_median": float(np.median(x)), f"{prefix}_max": float(x.max())}


_EIG = {}


def eigen(N):
    if N not in _EIG:
        _EIG[N] = build_eigen_set(GEO, N)
    return _EIG[N]


def run(model, t_end, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate.run(model, t_end, **kw)


def kernel_rows(Ns, repeat):
    """ns per mode-step, no contact, refined and paper detection."""
    comp, mem = roofline_ns()
    rows = []
    for N in Ns:
        model = build_model(eigen(N), 100.0)
        for det in ("refined", "paper"):
            w50, r50 = cpu_times(lambda: run(model, 0.05, detection=det), repeat)
            w5, r5 = cpu_times(lambda: run(model, 0.005, detection=det), repeat)
            modes = 2 * N
            marg = (w50 - w5) / ((r50.n_steps - r5.n_steps) * modes) * 1e9
            rows.append(dict(N=N, detection=det, steps=r50.n_steps, oscillators=modes,
                             **stats("ns_all_in", w50 / (r50.n_steps * modes) * 1e9), **stats("ns_marginal", marg),
                             roofline_compute_ns=comp, roofline_l1_ns=mem, target_ns=0.3,
                             **{k: v for k, v in ROOFLINE.items()}))
            print(_fmt({k: v for k, v in rows[-1].items() if "roofline" not in k and k not in ROOFLINE}), flush=True)
    return pd.DataFrame(rows)


def projection_us(model, repeat):
    """CPU microseconds of one state change's products (impact and separation alternately) on the
    run's own matrices, and the relative error of those products against the dense product."""
    try:
        from cylimpact.solvers.modal import event_loop, hmatrix
        from cylimpact.solvers.modal.projection import LANES, projections_for
    except ImportError:  # the solver before issue #20 (BLAS products): not timed alone
        return np.full(repeat, np.nan), np.nan, "blas"
    from numba import njit

    N = model.n_modes
    pan = projections_for(model.P_IT, model.P_OT, model.eig)
    width = max(pan.imp.nb * LANES, pan.sep.nb * LANES, hmatrix.work_rows(N))
    R, T = np.zeros((4, width)), np.zeros((2, hmatrix.ACC_LANES))
    rng = np.random.default_rng(0)
    q = rng.standard_normal(2 * N) / np.arange(1, 2 * N + 1) ** 2
    qd = rng.standard_normal(2 * N) / np.arange(1, 2 * N + 1)

    @njit
    def alternate(k, pan, q, qd, R, T):
        for _ in range(k):
            event_loop._products(0, N, q, qd, pan, R, T)
            event_loop._products(1, N, q, qd, pan, R, T)

    k = max(10, int(2e7 / N**2))
    w, _ = cpu_times(lambda: alternate(k, pan, q, qd, R, T), repeat)
    event_loop._products(0, N, q, qd, pan, R, T)
    ref = np.concatenate([model.P_IT @ q[:N], model.P_IT @ qd[:N], model.P_OT @ q[N:], model.P_OT @ qd[N:]])
    err = np.linalg.norm(R[:, :N].ravel() - ref) / np.linalg.norm(ref)
    return w / (2 * k) * 1e6, err, "H-matrix" if pan.structured else "dense panels"


def event_ops(model, t_end=0.05, rate=5000):
    """Operations per event of the 50 ms refined run (one run, Workspace.tally): grid steps, step
    searches, search midpoints and their mode-evaluations, Newton closings, the mean modes per step
    (time-weighted over the two states), and the floor of one event (EVENT_FLOOR) in microseconds."""
    from cylimpact.solvers.modal import event_loop, kernel as K

    pr = simulate.prepare(model, t_end, 100, "refined", True, rate)
    smp = simulate._sampling(model, (), np.zeros((0, 1)), 0, 1, np.inf)
    ev = simulate.event_table(rate * (int(np.ceil(t_end * 1e3)) + 1) + 2)
    n_ev = event_loop.run_loop(pr.tab, pr.prj, pr.phy, pr.ctl, smp, pr.work, ev, pr.s0, pr.wr, pr.wi,
                               model.n_modes)[0]
    if n_ev == 0:
        return {}
    N, tal = model.n_modes, pr.work.tally
    t = np.concatenate([[0.0], ev.time[:n_ev], [t_end]])
    before = np.concatenate([ev.kind[:n_ev] == 1, [ev.kind[n_ev - 1] == 2]])  # separated before each event / the end
    m_mean = float(np.sum(np.diff(t) * np.where(before, 2 * N, N)) / t_end)
    per = lambda k: tal[k] / n_ev  # noqa: E731
    r, f = ROOFLINE, EVENT_FLOOR
    pass_cycles = max(r["ops_per_mode_step"] / r["ops_per_cycle"],
                      (r["load_bytes"] + r["store_bytes"]) / r["load_bytes_per_cycle"])  # per mode
    pan = pr.prj.pan
    if pan.structured:
        from cylimpact.solvers.modal import hmatrix
        read = hmatrix.storage(pan.h_it) + hmatrix.storage(pan.h_ot)  # doubles per product; one copy serves both
        resident = read
    else:
        read, resident = 2 * N * N, 4 * N * N
    rate = f["l2_bytes_per_cycle"] if 8 * resident <= f["l2_bytes"] else f["l3_bytes_per_cycle"]
    proj = max(2 * read / r["ops_per_cycle"], 8 * read / rate)
    search = (tal[K.TALLY_NODE_MODES] + tal[K.TALLY_SEARCHES] * m_mean) / n_ev * pass_cycles
    stepping = per(K.TALLY_STEPS) * m_mean * pass_cycles
    passes = 3 * N * (f["chain_cycles_per_mode"] + f["cis_ops_per_mode"] / r["ops_per_cycle"])  # 2N + N modes
    us = lambda c: c / (r["ghz"] * 1e3)  # noqa: E731
    return dict(steps_per_event=per(K.TALLY_STEPS), searches_per_event=per(K.TALLY_SEARCHES),
                midpoints_per_event=per(K.TALLY_NODES), midpoint_modes_per_event=per(K.TALLY_NODE_MODES),
                newton_per_event=per(K.TALLY_NEWTON), mean_modes_per_step=m_mean,
                floor_projection_us=us(proj), floor_search_us=us(search), floor_stepping_us=us(stepping),
                floor_event_passes_us=us(passes), floor_us_per_event=us(proj + search + stepping + passes))


def event_rows(Ns, repeat, kernel):
    """The 50 ms run at Delta_e = 0.5 per N (event cap 5000/ms so that large N completes)."""
    rows = []
    for N in Ns:
        model = build_model(eigen(N), 0.5)
        rep = repeat if N <= 400 else max(1, repeat // 2)
        w, res = cpu_times(lambda: run(model, 0.05, max_events_per_ms=5000), rep)
        n_ev = int(res.events["time"].size)
        p_us, err, kind = projection_us(model, rep)
        kr = kernel[(kernel.N == N) & (kernel.detection == "refined")]
        ns = float(kr.ns_marginal_median.iloc[0]) if len(kr) else np.nan
        kind_modes = np.where(res.events["kind"] == 1, 2 * N, N)  # modes of the state before each event
        stepping = ns * 1e-9 * res.n_steps * float(np.mean(kind_modes)) if n_ev else np.nan
        per = w / n_ev * 1e6
        rows.append(dict(N=N, delta_e=0.5, t_end_s=0.05, events=n_ev, status=res.status, **stats("wall_s", w),
                         **stats("us_per_event_all_in", per), **stats("projection_us", p_us),
                         stepping_us_per_event=stepping / n_ev * 1e6,
                         rest_us_per_event=float(np.median(per)) - float(np.median(p_us)) - stepping / n_ev * 1e6,
                         projection=kind, projection_rel_error_vs_dense=err, **event_ops(model)))
        print(_fmt(rows[-1]), flush=True)
    return pd.DataFrame(rows)


def contact_heavy_row(repeat):
    """The 50 ms run at N = 200, Delta_e = 0.5 with the default event cap (the target: <= 0.05 s)."""
    model = build_model(eigen(200), 0.5)
    w, res = cpu_times(lambda: run(model, 0.05), repeat)
    return dict(N=200, delta_e=0.5, events=int(res.events["time"].size), target_s=0.05, **stats("wall_s", w))


def twin_once(model, t_end=0.1, t_perturb=5e-3, t_renorm=2e-4, d0=1e-9):
    """The chaos stage's protocol on a ModalTwin: (n distances, status)."""
    from cylimpact.solvers.modal.twin import ModalTwin

    tw = ModalTwin(model, t_max=t_end, record_events=True)
    tw.advance(t_perturb)
    tw.perturb(d0, np.random.default_rng(0))
    n = 0
    for t in np.arange(t_perturb + t_renorm, t_end + 1e-12, t_renorm):
        tw.advance(t)
        if tw.comparable():
            tw.renormalise(d0)
            n += 1
    return n, tw.status, int(tw.events()["time"].size)


def twin_rows(Ns, repeat):
    rows = []
    for N in Ns:
        model = build_model(eigen(N), 0.5)
        rep = repeat if N <= 400 else max(1, repeat // 3)
        w, (n, status, n_ev) = cpu_times(lambda: twin_once(model), rep)
        rows.append(dict(N=N, delta_e=0.5, t_end_s=0.1, renormalisations=n, reference_events=n_ev, status=status,
                         **stats("wall_s", w)))
        print(_fmt(rows[-1]), flush=True)
    df = pd.DataFrame(rows)
    df["ratio_to_half_N"] = [np.nan] + [df.wall_s_median.iloc[i] / df.wall_s_median.iloc[i - 1]
                                       if df.N.iloc[i] == 2 * df.N.iloc[i - 1] else np.nan for i in range(1, len(df))]
    return df


def structured_rows(Ns):
    """H-matrix path against the dense path: one 50 ms run each (refined, Delta_e = 0.5)."""
    from cylimpact.solvers.modal import projection

    rows = []
    for N in Ns:
        model = build_model(eigen(N), 0.5)
        res = {}
        switch = projection.STRUCTURED_ABOVE_N
        for kind, above in (("H-matrix", switch), ("dense", 10**9)):
            projection.STRUCTURED_ABOVE_N = above
            try:
                res[kind] = run(model, 0.05, max_events_per_ms=5000, series=simulate.SeriesSpec(("Ue2",), every=1))
            finally:
                projection.STRUCTURED_ABOVE_N = switch
        th, td = res["H-matrix"].events["time"], res["dense"].events["time"]
        k = min(th.size, td.size)
        far = np.flatnonzero(np.abs(th[:k] - td[:k]) > 1e-12)
        first = int(far[0]) if far.size else k
        rows.append(dict(N=N, events_H=th.size, events_dense=td.size, events_equal_to_1e_12_s=first,
                         time_of_first_difference_s=float(td[first]) if first < k else np.nan,
                         max_dt_before_s=float(np.abs(th[:first] - td[:first]).max()) if first else np.nan,
                         Ue2_end_H=float(res["H-matrix"].series["Ue2"][-1]),
                         Ue2_end_dense=float(res["dense"].series["Ue2"][-1])))
        print(_fmt(rows[-1]), flush=True)
    return pd.DataFrame(rows)


def grid_rows(Ns, ns, clearances, repeat, t_end=0.05):
    """The older table: wall per run over N x n x detection x Delta_e."""
    rows = []
    for N in Ns:
        for de in clearances:
            model = build_model(eigen(N), de)
            for n in ns:
                for det in ("refined", "paper"):
                    w, res = cpu_times(lambda: run(model, t_end, n=n, detection=det), repeat)
                    k = int(res.events["time"].size)
                    rows.append(dict(N=N, n=n, detection=det, delta_e=de, t_end_s=t_end, steps=res.n_steps,
                                     oscillators=2 * N, wall_s=w.min(), wall_s_median=float(np.median(w)),
                                     ns_per_mode_step=w.min() / (res.n_steps * 2 * N) * 1e9, events=k,
                                     impacts=int(np.sum(res.events["kind"] == 1)),
                                     forced=int(np.sum(res.events["forced"])), status=res.status,
                                     us_per_event=w.min() / k * 1e6 if k else np.nan))
    return pd.DataFrame(rows)


def sweep_rows(clearances, repeat, N=200, n=100, t_end=0.05):
    """Wall time of one run per clearance and detection mode at N = 200."""
    rows = []
    for de in clearances:
        model = build_model(eigen(N), de)
        for det in ("refined", "paper"):
            w, res = cpu_times(lambda: run(model, t_end, n=n, detection=det), repeat)
            k = int(res.events["time"].size)
            rows.append(dict(delta_e=de, detection=det, N=N, n=n, t_end_s=t_end, wall_s=w.min(),
                             wall_s_median=float(np.median(w)), events=k,
                             us_per_event=w.min() / k * 1e6 if k else np.nan, meets_0_1_s=w.min() <= 0.1,
                             status=res.status))
    return pd.DataFrame(rows)


VEC_SCRIPT = r"""
import re, numpy as np
from cylimpact.solvers.modal import kernel, event_loop, simulate
from cylimpact.solvers.modal.model import build_model
from cylimpact.model.eigen_table import build_eigen_set
from cylimpact.model.material import Geometry
simulate.run(build_model(build_eigen_set(Geometry(0.2, 0.4, 0.6), 20), 0.5), 2e-3)
names = ["rotate_and_event", "_eval_rotated", "_set_from_reference", "set_from_reference", "_rotate_in_place",
         "rotate_in_place", "_eval_taylor"]
fns = [getattr(kernel, n) for n in names if hasattr(kernel, n)] + [event_loop._project]
for f in fns:
    for sig in f.signatures:
        asm = f.inspect_asm(sig)
        ops = re.findall(r"\n\s+(v\w+)\s+[^\n]*%(zmm|ymm|xmm)", asm)
        if not ops:
            continue
        vec = sorted({op for op, reg in ops if reg == "zmm" and re.match(r"v(fmadd|fmsub|fnmadd|mul|add|sub)\w*pd", op)})
        print(f"{f.__name__}: {sum(r == 'zmm' for _, r in ops)} zmm, {sum(r == 'ymm' for _, r in ops)} ymm "
              f"instructions; packed zmm arithmetic: {', '.join(vec) or 'none'}")
"""


def vectorisation_report(path):
    """Compile the kernels afresh (inspection needs uncached code) and count vector instructions."""
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        out = subprocess.run([sys.executable, "-c", VEC_SCRIPT], capture_output=True, text=True,
                             env={**os.environ, "NUMBA_CACHE_DIR": d})
    text = out.stdout + (out.stderr[-2000:] if out.returncode else "")
    path.write_text(text)
    print(text)


def _before(path, stem):
    """The same table from an older checkout (--label before), if it was written beside."""
    f = path.parent / f"{stem}_before.csv"
    return pd.read_csv(f) if f.exists() and "_before" not in path.stem else pd.DataFrame()


def plot(kernel, events, twin, grid, sweep, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 3, figsize=(17, 9))
    ax = axs[0, 0]
    if len(events):
        e = events.sort_values("N")
        ax.fill_between(e.N, 0, e.projection_us_median, alpha=0.5, label="projection (timed alone)")
        ax.fill_between(e.N, e.projection_us_median, e.projection_us_median + e.stepping_us_per_event, alpha=0.5,
                        label="stepping (marginal ns/mode-step)")
        ax.errorbar(e.N, e.us_per_event_all_in_median, yerr=[e.us_per_event_all_in_median - e.us_per_event_all_in_min,
                    e.us_per_event_all_in_max - e.us_per_event_all_in_median], fmt="ko-", ms=4, label="all in (min/med/max)")
        if "floor_us_per_event" in e:
            ax.plot(e.N, e.floor_us_per_event, "k:", label="floor: operations x assumed peak")
        old = _before(path, "solver_events")
        if len(old):
            ax.plot(old.N, old.us_per_event_all_in_median, "s--", color="grey", ms=4, label="before (BLAS products)")
        ax.axhline(10, color="grey", ls=":", lw=0.8)
        ax.text(e.N.min(), 11, "target 10 µs (N = 200)", color="grey", fontsize=8)
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel("modes per cylinder N")
    ax.set_ylabel("µs per event, 50 ms run, Δe = 0.5")
    ax.legend(fontsize=8)
    ax = axs[0, 1]
    for det, g in kernel.groupby("detection") if len(kernel) else []:
        g = g.sort_values("N")
        ax.errorbar(g.N, g.ns_marginal_median, yerr=[g.ns_marginal_median - g.ns_marginal_min,
                    g.ns_marginal_max - g.ns_marginal_median], fmt="o-" if det == "refined" else "s--", ms=4,
                    label=f"{det}, marginal")
        ax.plot(g.N, g.ns_all_in_median, ":", marker=".", label=f"{det}, all in")
    old = _before(path, "solver_kernel")
    if len(old):
        g = old[old.detection == "refined"].sort_values("N")
        ax.plot(g.N, g.ns_marginal_median, "s--", color="grey", ms=4, label="before, refined, marginal")
    if len(kernel):
        ax.axhline(kernel.roofline_l1_ns.iloc[0], color="r", lw=0.8, label="roofline (L1 loads, assumed peak)")
        ax.axhline(0.3, color="grey", ls=":", lw=0.8, label="target 0.3 ns")
    ax.set_xscale("log")
    ax.set_xlabel("modes per cylinder N")
    ax.set_ylabel("ns per mode-step, no contact")
    ax.legend(fontsize=8)
    ax = axs[0, 2]
    if len(twin):
        ax.errorbar(twin.N, twin.wall_s_median, yerr=[twin.wall_s_median - twin.wall_s_min,
                    twin.wall_s_max - twin.wall_s_median], fmt="o-", ms=4)
        old = _before(path, "solver_twin")
        if len(old):
            ax.plot(old.N, old.wall_s_median, "s--", color="grey", ms=4, label="before")
            ax.legend(fontsize=8)
        for _, r in twin.iterrows():
            if np.isfinite(r.ratio_to_half_N):
                ax.text(r.N, r.wall_s_median * 1.15, f"×{r.ratio_to_half_N:.1f}", fontsize=8, ha="center")
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel("modes per cylinder N")
    ax.set_ylabel("CPU s per 100 ms ModalTwin, Δe = 0.5")
    ax.set_title("×: ratio to N/2 (target ≤ 6 at N = 800)", fontsize=9)
    ax = axs[1, 0]
    for (de, det), g in grid[grid.n == 100].groupby(["delta_e", "detection"]) if len(grid) else []:
        g = g.sort_values("N")
        ax.loglog(g.N, g.wall_s, "-" if det == "refined" else "--", marker="o" if de > 10 else "s",
                  label=f"{det}, " + ("no contact" if de > 10 else f"Δe = {de:g}"))
    ax.axhline(0.05, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("modes per cylinder N")
    ax.set_ylabel("CPU s per 50 ms run, n = 100")
    ax.legend(fontsize=8)
    ax = axs[1, 1]
    for det, g in sweep.groupby("detection") if len(sweep) else []:
        ax.plot(g.delta_e, g.wall_s, "-o" if det == "refined" else "--s", ms=3, label=det)
    ax.axhline(0.05, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("clearance Δe")
    ax.set_ylabel("CPU s per 50 ms run, N = 200, n = 100")
    ax.legend(fontsize=8)
    axs[1, 2].axis("off")
    fig.suptitle(f"Modal solver cost ({platform.node()}, {os.cpu_count()} CPUs, shared; CPU time of the thread)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--parts", nargs="+", default=list(PARTS), choices=PARTS)
    ap.add_argument("--N-events", type=int, nargs="+", default=[50, 100, 200, 400, 800, 1600])
    ap.add_argument("--N-twin", type=int, nargs="+", default=[200, 400, 800, 1600])
    ap.add_argument("--N-grid", type=int, nargs="+", default=[50, 100, 200, 400])
    ap.add_argument("--n", type=int, nargs="+", default=[50, 100, 200])
    ap.add_argument("--sweep", type=float, nargs="+", default=list(np.round(np.arange(0.0, 3.01, 0.1), 10)))
    ap.add_argument("--label", default="", help="tag of the rows (e.g. 'before' for an older checkout)")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "benchmarks")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    run(build_model(eigen(10), 0.5), 1e-3)   # compile / load the numba cache
    tag = lambda df: df.assign(label=args.label, host=platform.node(), cpus=os.cpu_count())  # noqa: E731
    sfx = f"_{args.label}" if args.label else ""
    empty = pd.DataFrame()
    kern = events = twin = grid = sweep = empty
    if "kernel" in args.parts or "events" in args.parts:
        kern = kernel_rows(sorted(set(args.N_events) | set(args.N_grid)), args.repeat)
        tag(kern).to_csv(args.out / f"solver_kernel{sfx}.csv", index=False, float_format="%.6g")
    if "events" in args.parts:
        events = event_rows(args.N_events, args.repeat, kern)
        heavy = pd.DataFrame([contact_heavy_row(args.repeat)])
        print(heavy.to_string(index=False))
        tag(events).to_csv(args.out / f"solver_events{sfx}.csv", index=False, float_format="%.6g")
        tag(heavy).to_csv(args.out / f"solver_contact_heavy{sfx}.csv", index=False, float_format="%.6g")
    if "twin" in args.parts:
        twin = twin_rows(args.N_twin, args.repeat)
        tag(twin).to_csv(args.out / f"solver_twin{sfx}.csv", index=False, float_format="%.6g")
    if "structured" in args.parts:
        tag(structured_rows([N for N in args.N_events if N > 256])).to_csv(
            args.out / f"solver_structured{sfx}.csv", index=False, float_format="%.6g")
    if "grid" in args.parts:
        grid = grid_rows(args.N_grid, args.n, [0.5, 100.0], max(1, args.repeat // 2))
        tag(grid).to_csv(args.out / f"solver{sfx}.csv", index=False, float_format="%.6g")
    if "sweep" in args.parts:
        sweep = sweep_rows(args.sweep, max(1, args.repeat // 2))
        tag(sweep).to_csv(args.out / f"solver_sweep{sfx}.csv", index=False, float_format="%.6g")
    if "vec" in args.parts:
        vectorisation_report(args.out / f"solver_vectorisation{sfx}.txt")
    plot(kern, events, twin, grid, sweep, args.out / f"solver{sfx}.png")


if __name__ == "__main__":
    main()
