"""Cost model: memory and wall time of every job a configuration plans, known before it runs.

Validation rejects a configuration whose jobs would not fit (`limits.max_mem_mb` per job,
`limits.max_job_hours` per job, `limits.max_jobs` and `limits.max_runs` in all), with one message
naming the key and the estimate; the workflow sets each rule's `mem_mb` and `runtime` from the
same estimates; the simulate jobs arm a watchdog at a multiple of them.

Estimates are upper bounds, not predictions: the number of events of a run is bounded by its
chatter cap, max_events_per_ms x (ceil(t_end_ms) + 1) (the solver stops a run beyond it), and
every array a job holds is counted as if it were touched.  Constants were measured on this
project's machine (2-core Xeon, 2 MiB L2 per core; `snakemake benchmarks` and
docs/methods/speed-vs-error.md): eigen-tables ~1.5 us x N^2 (N = 2000 in 3.8-5.6 s) and ~6 N^2
doubles; the modal kernel 0.42 ns per mode-step with 2N oscillators separated (N in contact:
2N is the bound), ~33-72 us per event at N = 200 (two N x N projections and the event search),
rising steeply once the N x N matrices leave the L2 cache (~10 ms per event at N = 1000-2000).

Each solver's constants are its spec's `cost` (`solvers.base.SolverCost`), with its time step,
its per-step work (`units`) and its event-rate bound (`event_rate_per_ms`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cylimpact.config.errors import ConfigError, key
from cylimpact.config.layout import eigen_path, figure_path, figure_stem, sim_path
from cylimpact.config.schema import figure_needs
from cylimpact.config.sweeps import (batching, default_solver, figure_solvers, figure_sweeps, n_delta_e, sweep_chunks,
                                     sweep_size)
from cylimpact.solvers import registry
from cylimpact.solvers.base import DOUBLE, EVENT_COLUMNS, RunCost

MB = 1e6
# a job's processes (Snakemake's own inside a cluster job, and the script's Python with numpy, scipy,
# numba, h5py, pandas): 305-321 MiB measured for simulate jobs under SLURM's memory accounting
# (tests/slurm), so the floor is 500 MB; figure jobs load matplotlib as well
BASE_MB = 500.0
FIGURE_BASE_MB = 700.0

# Defaults of `limits` (this machine: 2 cores, 24 GiB): two jobs may run at once, so one job may
# use at most half the memory; no job should run for more than a day.
DEFAULT_LIMITS = {"max_mem_mb": 12288, "max_job_hours": 24.0, "max_jobs": 10000, "max_runs": 100000}


def limits_of(cfg: dict) -> dict:
    """The configuration's limits, defaults filled in."""
    return {**DEFAULT_LIMITS, **(cfg.get("limits") or {})}


@dataclass(frozen=True)
class Estimate:
    """Peak resident memory (MB) and wall time on one core (s) of one job, with what dominates."""

    mem_mb: float
    seconds: float
    mem_what: str = ""
    time_what: str = ""

    @property
    def mem_mb_int(self) -> int:
        """For Snakemake's mem_mb (whole MB, rounded up)."""
        return int(math.ceil(min(self.mem_mb, 1e15)))

    @property
    def runtime_min(self) -> int:
        """For Snakemake's runtime (minutes): 1.5x the estimate, at least 5 minutes."""
        return int(max(5, math.ceil(1.5 * min(self.seconds, 1e12) / 60.0)))


# ----------------------------------------------------------------------------- solvers

def solver_cost(resolved):
    """The spec of a resolved sweep's solver (its cost constants: `spec.cost`)."""
    return registry.spec_of(resolved)


def run_cost(resolved, run: dict) -> RunCost:
    """The cost-model bound of one run (its solver's `SolverSpec.estimate`)."""
    return solver_cost(resolved).estimate(resolved, run)


def event_seconds(sc, N: int) -> float:
    """Seconds per event of a solver with cost constants sc at N modes (its event_us table)."""
    return sc.event_s(N)


# ----------------------------------------------------------------------------- jobs

def eigen_cost(N: int, resolved=None) -> Estimate:
    """The eigen-table job of N modes (the constants of the resolved sweep's solver; default: the
    first registered solver that needs eigen-tables)."""
    sc = (solver_cost(resolved) if resolved else next(s for s in registry.SOLVERS.values() if s.needs_eigen)).cost
    mem = BASE_MB + sc.eigen_doubles_per_N2 * N * N * DOUBLE / MB
    return Estimate(mem, 0.5 + sc.eigen_s_per_N2 * N * N,
                    f"eigen-tables with N = {N} ({sc.eigen_doubles_per_N2:g} N^2 doubles)",
                    f"eigen-tables with N = {N}")


def chunk_cost(resolved: dict, chunk: dict) -> Estimate:
    """One simulate job: the model, every run's kept events and series (the file is written at the
    end), the largest run's working arrays and the copies made while writing."""
    sc = solver_cost(resolved).cost
    N = int(chunk.get("N", 0))
    costs = [run_cost(resolved, r) for r in chunk["runs"]]
    model = sc.model_doubles_per_N2 * N * N * DOUBLE
    kept = sum(c.events_bytes + c.series_bytes for c in costs)
    peak_run = max((c.events_bytes + c.series_bytes for c in costs), default=0.0)
    write = max((c.series_bytes for c in costs), default=0.0)
    mem = BASE_MB + (model + kept + peak_run + write) / MB
    parts = {"the N x N model": model, "stored series": sum(c.series_bytes for c in costs) * 2,
             "event tables (chatter cap)": sum(c.events_bytes for c in costs) * 2}
    mem_what = max(parts, key=parts.get)
    secs = sum(c.seconds for c in costs) + (eigen_cost(N, resolved).seconds * 0.05 if N else 0.0)
    ev, st = sum(c.event_seconds for c in costs), sum(c.step_seconds for c in costs)
    at = f"N = {N}" if N else f"h = {chunk.get('h_um')} um"
    time_what = (f"{len(costs)} runs, up to {costs[0].events:.3g} events each at {at}" if ev >= st
                 else f"{len(costs)} runs of {costs[0].steps:.3g} steps at {at}")
    return Estimate(mem, secs, f"{mem_what} of {len(costs)} runs", time_what)


def sweep_reader_cost(resolved: dict, runs_per_job, rule: str, analysis: dict | None = None) -> Estimate:
    """A job reading every run of a sweep: counts (events only), spectra, dimension or figure."""
    runs = [r for c in sweep_chunks(resolved, runs_per_job) for r in c["runs"]]
    costs = [run_cost(resolved, r) for r in runs]
    events = sum(c.events_bytes for c in costs)
    series = sum(c.series_bytes for c in costs)
    samples = sum(c.samples * c.quantities for c in costs)
    n_events = sum(c.events for c in costs)
    base = FIGURE_BASE_MB if rule == "figure" else BASE_MB
    if rule == "counts":
        mem, secs = base + 2 * events / MB, 2.0 + 2e-6 * n_events
    elif rule == "spectra":
        mem, secs = base + (events + 4 * series) / MB, 2.0 + 2e-7 * samples
    elif rule == "dimension":
        pts = int((analysis or {}).get("dimension_points", 300000))
        dim = int((analysis or {}).get("embedding_dim", 3))
        mem = base + (events + 2 * series + 40 * pts * dim * DOUBLE) / MB
        secs = 2.0 + len(runs) * (3.0 + 2e-5 * pts) + 1e-8 * samples
    else:  # figure
        mem, secs = base + (events + 3 * series) / MB, 10.0 + 5e-7 * samples + 2e-6 * n_events
    what = f"{len(runs)} runs" + (f" with {samples:.3g} series samples" if series else "")
    return Estimate(mem, secs, what, what)


REPORT_COST = Estimate(2000.0, 120.0, "the report", "the report")


# ----------------------------------------------------------------------------- the chaos stage

CHAOS_RENORM_US = 60.0       # per renormalisation (or postponement step): two segment restarts, the norm


def chaos_window_ms(resolved: dict, settings: dict) -> float:
    """End (ms) of a run's Lyapunov twins: min(t_end_ms, analysis.chaos.t_max_ms)."""
    return min(float(resolved["t_end_ms"]), float(settings["t_max_ms"]))


def chaos_run_cost(resolved: dict, run: dict, settings: dict) -> RunCost:
    """One run of the chaos stage: two trajectories (reference and copy) to the window's end, no
    series, plus the restarts at every renormalisation (bounded by 11 per interval: the driver's
    postponement steps)."""
    short = {**resolved, "t_end_ms": chaos_window_ms(resolved, settings), "series": None}
    one = run_cost(short, run)
    renorms = short["t_end_ms"] / float(settings["t_renorm_ms"])
    extra = 2 * renorms * CHAOS_RENORM_US * 1e-6
    return RunCost(2 * one.steps, 2 * one.events, 0.0, 0, 2 * one.seconds + extra, 2 * one.step_seconds,
                   2 * one.event_seconds)


def chaos_chunk_cost(resolved: dict, chunk: dict, settings: dict) -> Estimate:
    """One chaos job (a chunk of runs): the model, the largest run's two trajectories and its
    reference events (the chatter cap), the stored series of the chunk when it is read (K of the
    series), the kept curves of every run."""
    sc = solver_cost(resolved).cost
    N = int(chunk.get("N", 0))
    costs = [chaos_run_cost(resolved, r, settings) for r in chunk["runs"]]
    model = sc.model_doubles_per_N2 * N * N * DOUBLE
    events = max((c.events / 2 for c in costs), default=0.0) * EVENT_COLUMNS * DOUBLE
    kept = sum(c.events / 2 for c in costs) * 2 * DOUBLE
    series = sum(run_cost(resolved, r).series_bytes for r in chunk["runs"]) if resolved.get("series") else 0.0
    mem = BASE_MB + (model + 2 * events + kept + 2 * series) / MB
    secs = sum(c.seconds for c in costs) + (eigen_cost(N, resolved).seconds * 0.05 if N else 0.0)
    at = f"N = {N}" if N else f"h = {chunk.get('h_um')} um"
    what = f"{len(costs)} twins to {chaos_window_ms(resolved, settings):g} ms at {at}"
    return Estimate(mem, secs, what, what)


def chaos_merge_cost(resolved: dict, runs_per_job, settings: dict) -> Estimate:
    """Joining a sweep's chaos chunks: every run's curves (5 arrays per renormalisation, 2 per
    impact; impacts bounded by the chatter cap), held about three times while the files are written."""
    runs = [r for c in sweep_chunks(resolved, runs_per_job) for r in c["runs"]]
    t_b = chaos_window_ms(resolved, settings)
    per = 5 * t_b / float(settings["t_renorm_ms"])
    events = sum(chaos_run_cost(resolved, r, settings).events / 2 for r in runs)
    mem = BASE_MB + 3 * (len(runs) * per + 2 * events) * DOUBLE / MB
    what = f"{len(runs)} runs' chaos curves"
    return Estimate(mem, 2.0 + 5e-3 * len(runs), what, what)


# ----------------------------------------------------------------------------- the whole plan

def _sweep_key(fig, i, sw, name):
    return key(("figures", fig, "sweeps", i, name)) if name in sw else None


def _n_key(cfg, fig, i, sw, solver):
    """The key and value of a sweep's resolution, for messages."""
    return registry.get(solver).resolution_key(cfg, sw, key(("figures", fig, "sweeps", i)))


def _reject(where, value, job, est_text, limit_name, limit, hint):
    raise ConfigError(f"config: '{where}' = {value!r}: {job} needs {est_text}, more than "
                      f"limits.{limit_name} = {limit:g}; {hint}")


def _fmt_mb(mb):
    gib = mb * MB / 2**30
    return f"~{gib:.3g} GiB" if gib >= 1 else f"~{mb:.0f} MB"


def _fmt_s(s):
    return f"~{s / 3600:.3g} h" if s >= 3600 else f"~{s:.3g} s"


def check_costs(cfg: dict) -> None:
    """Raise ConfigError for the first job of the plan beyond the configured limits."""
    lim = limits_of(cfg)
    max_mb, max_s = float(lim["max_mem_mb"]), float(lim["max_job_hours"]) * 3600.0
    rpj = batching(cfg)
    needs = figure_needs()

    # 1) counts first, from the raw entries: nothing is expanded before it is known to be small
    total_runs, total_jobs = 0, 0
    for fig in sorted(cfg["figures"]):
        for i, sw in enumerate(cfg["figures"][fig]["sweeps"]):
            sizes = [sweep_size(cfg, sw, solver) for solver in figure_solvers(cfg, fig)]
            runs, jobs = sum(r for r, _ in sizes), sum(j for _, j in sizes)
            where = key(("figures", fig, "sweeps", i, "delta_e"))
            if runs > lim["max_runs"]:
                raise ConfigError(f"config: '{where}' = {n_delta_e(sw['delta_e'])} clearances: this sweep has "
                                  f"{runs} runs, more than limits.max_runs = {lim['max_runs']}")
            total_runs, total_jobs = total_runs + runs, total_jobs + jobs
    if total_runs > lim["max_runs"]:
        raise ConfigError(f"config: 'figures' = {len(cfg['figures'])} figures: {total_runs} runs in all, more than "
                          f"limits.max_runs = {lim['max_runs']}")
    if total_jobs > lim["max_jobs"]:
        raise ConfigError(f"config: 'numerics.runs_per_job' = {rpj.max_runs}: the figures need {total_jobs} simulate jobs, "
                          f"more than limits.max_jobs = {lim['max_jobs']}; raise runs_per_job or use fewer runs")

    # 2) every job
    seen_eigen, seen_sweeps = set(), set()
    for fig, solver in ((f, s) for f in sorted(cfg["figures"]) for s in figure_solvers(cfg, f)):
        entry_sweeps = cfg["figures"][fig]["sweeps"]
        fig_mem, fig_s, fig_what = FIGURE_BASE_MB, 10.0, []
        for i, res, sid in figure_sweeps(cfg, fig, solver):
            sw = entry_sweeps[i]
            nkey, nval = _n_key(cfg, fig, i, sw, solver)
            for N in res.get("N", []):
                if (res["geometry"], N) in seen_eigen:
                    continue
                seen_eigen.add((res["geometry"], N))
                est = eigen_cost(N, res)
                job = f"the eigen-table job {eigen_path(res['geometry'], 'total', N)}"
                if est.mem_mb > max_mb:
                    _reject(nkey, nval, job, f"{_fmt_mb(est.mem_mb)} ({est.mem_what})", "max_mem_mb",
                            lim["max_mem_mb"], "use fewer modes")
                if est.seconds > max_s:
                    _reject(nkey, nval, job, f"{_fmt_s(est.seconds)}", "max_job_hours", lim["max_job_hours"],
                            "use fewer modes")
            for ch in sweep_chunks(res, rpj) if sid not in seen_sweeps else []:
                est = chunk_cost(res, ch)
                job = f"the simulate job {sim_path(sid, ch['stem'])} ({len(ch['runs'])} runs)"
                if est.mem_mb > max_mb:
                    where, value = _mem_key(cfg, fig, i, sw, est, nkey, nval)
                    _reject(where, value, job, f"{_fmt_mb(est.mem_mb)} ({est.mem_what})", "max_mem_mb",
                            lim["max_mem_mb"], _MEM_HINT)
                if est.seconds > max_s:
                    where = _sweep_key(fig, i, sw, "t_end_ms")
                    _reject(where, sw["t_end_ms"], job, f"{_fmt_s(est.seconds)} ({est.time_what})",
                            "max_job_hours", lim["max_job_hours"], _TIME_HINT)
            if sid not in seen_sweeps:
                seen_sweeps.add(sid)
                for rule in {"counts", "spectra", "dimension"} & set(needs[fig]):
                    est = sweep_reader_cost(res, rpj, rule, cfg["analysis"])
                    _check_reader(est, max_mb, max_s, lim, fig, i, sw, f"the {rule} job of sweep {sid}")
                if "chaos" in needs[fig]:
                    for ch in sweep_chunks(res, rpj):
                        est = chaos_chunk_cost(res, ch, cfg["analysis"]["chaos"])
                        job = f"the chaos job of {sim_path(sid, ch['stem'])} ({len(ch['runs'])} runs)"
                        if est.mem_mb > max_mb:
                            _reject("analysis.chaos.t_max_ms", cfg["analysis"]["chaos"]["t_max_ms"], job,
                                    f"{_fmt_mb(est.mem_mb)} ({est.mem_what})", "max_mem_mb", lim["max_mem_mb"],
                                    _MEM_HINT)
                        if est.seconds > max_s:
                            _reject("analysis.chaos.t_max_ms", cfg["analysis"]["chaos"]["t_max_ms"], job,
                                    f"{_fmt_s(est.seconds)} ({est.time_what})", "max_job_hours",
                                    lim["max_job_hours"], "lower analysis.chaos.t_max_ms, N or runs_per_job")
            if "series" in needs[fig]:
                est = sweep_reader_cost(res, rpj, "figure", cfg["analysis"])
                fig_mem += est.mem_mb - FIGURE_BASE_MB
                fig_s += est.seconds - 10.0
                fig_what.append((fig, i, sw))
        if fig_what and (fig_mem > max_mb or fig_s > max_s):
            f, i, sw = fig_what[0]
            _check_reader(Estimate(fig_mem, fig_s, "its sweeps' series"), max_mb, max_s, lim, f, i, sw,
                          f"the figure job {figure_path(figure_stem(fig, solver, default_solver(cfg)))}")


_MEM_HINT = ("shorten the run, store the series less often (series.every) or over a shorter window, "
             "lower max_events_per_ms or runs_per_job, or raise limits.max_mem_mb")
_TIME_HINT = "shorten the run, lower max_events_per_ms, N or runs_per_job, or raise limits.max_job_hours"


def _mem_key(cfg, fig, i, sw, est, nkey, nval):
    if est.mem_what.startswith("stored series") and "series" in sw:
        return key(("figures", fig, "sweeps", i, "series")), sw["series"]
    if est.mem_what.startswith("the N x N"):
        return nkey, nval
    return key(("figures", fig, "sweeps", i, "t_end_ms")), sw["t_end_ms"]


def _check_reader(est, max_mb, max_s, lim, fig, i, sw, job):
    where = key(("figures", fig, "sweeps", i, "series" if "series" in sw else "t_end_ms"))
    value = sw.get("series", sw["t_end_ms"])
    if est.mem_mb > max_mb:
        _reject(where, value, job, f"{_fmt_mb(est.mem_mb)} ({est.mem_what})", "max_mem_mb", lim["max_mem_mb"],
                "store the series less often (series.every), shorten the runs or split the sweep")
    if est.seconds > max_s:
        _reject(where, value, job, f"{_fmt_s(est.seconds)} ({est.time_what})", "max_job_hours",
                lim["max_job_hours"], "store the series less often, shorten the runs or split the sweep")


def check_sweep(resolved: dict, limits: dict, label=lambda name: name) -> None:
    """Check one resolved sweep run as one job (the command line); `label(param)` names a
    parameter in the message (e.g. 'N' -> '--N')."""
    lim = {**DEFAULT_LIMITS, **limits}
    max_mb, max_s = float(lim["max_mem_mb"]), float(lim["max_job_hours"]) * 3600.0
    spec = registry.spec_of(resolved)
    if spec.needs_eigen:
        N = max(resolved["N"])
        est = eigen_cost(N, resolved)
        if est.mem_mb > max_mb or est.seconds > max_s:
            raise ConfigError(f"{label('N')} = {N}: the eigen-tables need {_fmt_mb(est.mem_mb)} and {_fmt_s(est.seconds)}, "
                              f"more than the limits ({label('max_mem_mb')} = {lim['max_mem_mb']:g}, "
                              f"{label('max_job_hours')} = {lim['max_job_hours']:g}); use fewer modes")
    for ch in sweep_chunks(resolved, 10**9):
        est = chunk_cost(resolved, ch)
        if est.mem_mb > max_mb:
            raise ConfigError(f"{label('t_end_ms')} = {resolved['t_end_ms']:g}: the run needs {_fmt_mb(est.mem_mb)} "
                              f"({est.mem_what}), more than {label('max_mem_mb')} = {lim['max_mem_mb']:g}; shorten it, "
                              f"store fewer samples ({label('every')}) or lower {label('max_events_per_ms')}")
        if est.seconds > max_s:
            resolution = spec.coarser_hint(label)
            raise ConfigError(f"{label('t_end_ms')} = {resolved['t_end_ms']:g}: the run may take {_fmt_s(est.seconds)} "
                              f"({est.time_what}), more than {label('max_job_hours')} = {lim['max_job_hours']:g}; "
                              f"shorten it, {resolution} or lower {label('max_events_per_ms')}")


# ----------------------------------------------------------------------------- for the workflow's rules

def job_costs(cfg: dict) -> "JobCosts":
    return JobCosts(cfg)


class JobCosts:
    """Estimates of every job of a validated configuration, cached, for the rules' resources."""

    def __init__(self, cfg: dict):
        self.cfg = cfg
        self.rpj = batching(cfg)
        self._cache = {}

    def _memo(self, k, f):
        if k not in self._cache:
            self._cache[k] = f()
        return self._cache[k]

    def eigen(self, N: int) -> Estimate:
        return self._memo(("eigen", int(N)), lambda: eigen_cost(int(N)))

    def chunk(self, resolved: dict, chunk: dict, sid: str) -> Estimate:
        return self._memo(("chunk", sid, chunk["stem"]), lambda: chunk_cost(resolved, chunk))

    def reader(self, resolved: dict, sid: str, rule: str) -> Estimate:
        return self._memo((rule, sid), lambda: sweep_reader_cost(resolved, self.rpj, rule, self.cfg["analysis"]))

    def chaos_chunk(self, resolved: dict, chunk: dict, sid: str) -> Estimate:
        return self._memo(("chaos", sid, chunk["stem"]),
                          lambda: chaos_chunk_cost(resolved, chunk, self.cfg["analysis"]["chaos"]))

    def chaos_merge(self, resolved: dict, sid: str) -> Estimate:
        return self._memo(("chaos_merge", sid),
                          lambda: chaos_merge_cost(resolved, self.rpj, self.cfg["analysis"]["chaos"]))

    def figure(self, fig: str, solver: str | None = None) -> Estimate:
        def f():
            mem, secs = FIGURE_BASE_MB, 10.0
            if "series" in figure_needs().get(fig, ()):
                for _, res, sid in figure_sweeps(self.cfg, fig, solver):
                    e = self.reader(res, sid, "figure")
                    mem, secs = mem + e.mem_mb - FIGURE_BASE_MB, secs + e.seconds - 10.0
            return Estimate(mem, secs, "figure", "figure")
        return self._memo(("figure", fig, solver), f)


# ============================================================================= the dynamics stage
# (issue #19: lambda(delta) of pairs, D(m) and surrogates; docs/methods/dynamics.md §6-8). Its own
# estimates, kept apart from the rest of the cost model.

FSLE_READ_US = 60.0          # per distance read of a pair: one twin advance call and the norm (Python)
DQ_EVALUATIONS = 30          # delta_q per direction: a scan at 2 per decade (1e-10 .. 0.5) and 10 bisections
DQ_SAMPLES = 100             # distance reads per evaluation window


def fsle_run_cost(resolved, run: dict, settings: dict) -> RunCost:
    """One run of the dynamics stage, an upper bound: the reference to the latest end of the pairs,
    every pair's copy for t_cap, delta_q's evaluations (piecewise isometries) and the reads."""
    spec = solver_cost(resolved)
    t_first = float(settings["t_first_ms"])
    starts = settings["starts_delta_q"] if spec.piecewise_isometry else settings["starts"]
    n, t_cap = int(settings["pairs_per_start"]) * len(starts), float(settings["t_cap_ms"])
    spacing = max(float(resolved["t_end_ms"]) - t_first, 0.0) / n
    dq_ms = (int(settings["dq_dirs"]) - 1) * float(settings["dq_spacing_ms"]) + float(settings["dq_window_ms"])
    benettin_ms = float(settings.get("benettin_ms", 0.0))             # the study's tangent exponent after the pairs
    t_ref = t_first + dq_ms + n * max(spacing, t_cap) + t_cap + benettin_ms
    ref = run_cost({**resolved, "t_end_ms": t_ref, "series": None}, run)
    per_ms = ref.seconds / t_ref
    copies_ms = n * t_cap + benettin_ms
    reads = copies_ms * 1e-3 / spec.fsle_step_s
    if spec.piecewise_isometry:
        evals = int(settings["dq_dirs"]) * DQ_EVALUATIONS
        copies_ms += evals * float(settings["dq_window_ms"])
        reads += evals * DQ_SAMPLES
    secs = ref.seconds + per_ms * copies_ms + reads * FSLE_READ_US * 1e-6
    return RunCost(ref.steps, ref.events, 0.0, 0, secs, ref.step_seconds, ref.event_seconds)


def fsle_chunk_cost(resolved, chunk: dict, settings: dict) -> Estimate:
    """One dynamics job (a chunk of runs): the model, two trajectories and the reference's events."""
    sc = solver_cost(resolved).cost
    N = int(chunk.get("N", 0))
    costs = [fsle_run_cost(resolved, r, settings) for r in chunk["runs"]]
    model = sc.model_doubles_per_N2 * N * N * DOUBLE
    events = max((c.events for c in costs), default=0.0) * EVENT_COLUMNS * DOUBLE
    mem = BASE_MB + (2 * model + 3 * events) / MB
    secs = sum(c.seconds for c in costs) + (eigen_cost(N, resolved).seconds * 0.05 if N else 0.0)
    at = f"N = {N}" if N else f"h = {chunk.get('h_um')} um"
    what = f"{len(costs)} runs' pairs to {resolved['t_end_ms']:g} ms at {at}"
    return Estimate(mem, secs, what, what)


def fsle_merge_cost(resolved, runs_per_job) -> Estimate:
    runs = [r for c in sweep_chunks(resolved, runs_per_job) for r in c["runs"]]
    return Estimate(BASE_MB, 2.0 + 5e-3 * len(runs), f"{len(runs)} runs' lambda(delta)", "merge")


DIM_SCAN_S_PER_POINT = 2.5e-4    # D2 and D1 for m = 2..8 (measured: docs/methods/dynamics.md §8)
SURROGATE_S_PER_POINT = 1e-3     # IAAFT surrogates and the prediction error, per surrogate-point / 19


def dimension_scan_cost(resolved, runs_per_job, settings: dict) -> Estimate:
    """The D(m) and surrogate job of a sweep (config analysis.embedding_scan): every run's series
    (read once), the scan of `points` samples and the surrogates of `surrogate_points` per run."""
    runs = [r for c in sweep_chunks(resolved, runs_per_job) for r in c["runs"]]
    costs = [run_cost(resolved, r) for r in runs]
    series = sum(c.series_bytes for c in costs)
    pts, sur = int(settings["points"]), int(settings["surrogate_points"])
    n_sur = int(settings["n_surrogates"])
    mem = BASE_MB + (2 * series + 60 * pts * 8 * DOUBLE + 4 * (n_sur + 1) * sur * DOUBLE) / MB
    secs = 2.0 + len(runs) * (DIM_SCAN_S_PER_POINT * pts + SURROGATE_S_PER_POINT * sur * n_sur / 19.0)
    what = f"{len(runs)} runs: D(m) of {pts} points, {n_sur} surrogates of {sur}"
    return Estimate(mem, secs, what, what)
