"""Hard cases of the modal solver: each with the check made on its result and its wall time.

Writes results/benchmarks/hard_cases_solver.csv (case, setting, check, result, passed, wall_s).
Main geometry 0.2/0.4/0.6 m, step load, refined events unless stated.
"""
from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from cylimpact.model.eigen_table import build_eigen_set
from cylimpact.model.material import Geometry
from cylimpact.solvers.modal.model import build_model
from cylimpact.solvers.modal.simulate import ChatterWarning, SeriesSpec, run, wave_arrival_time

GEO = Geometry(0.2, 0.4, 0.6)
_EIG = {}


def eig(N):
    if N not in _EIG:
        _EIG[N] = build_eigen_set(GEO, N)
    return _EIG[N]


def case(name, setting, fn):
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ChatterWarning)
        check, result, ok = fn()
    return {"case": name, "setting": setting, "check": check, "result": result, "passed": bool(ok),
            "wall_s": round(time.perf_counter() - t0, 3)}


def finite(res):
    return all(np.all(np.isfinite(v)) for k, v in res.events.items() if k != "P2e_peak") and \
        all(np.all(np.isfinite(v)) for v in res.series.values())


def delta_zero():
    m = build_model(eig(200), 0.0)
    r = run(m, 0.05, series=SeriesSpec(("Ue1", "P2e"), 0, 0.05, 10))
    t1 = r.events["time"][0]
    return ("finite; first event (a separation) after the wave arrival 40 us", f"{len(r.events['time'])} events, "
            f"first at {t1 * 1e6:.1f} us, status {r.status}", finite(r) and t1 > wave_arrival_time(m) and r.events["kind"][0] == 2)


def tiny_clearance():
    m = build_model(eig(200), 1e-9)
    r = run(m, 0.005)
    t1 = r.events["time"][0]
    return ("first impact within 10 us after the wave arrival", f"{t1 * 1e6:.2f} us", 40e-6 <= t1 <= 50e-6)


def grazing():
    # the no-contact peak of Ue1 over 25 ms is 2.742347 (docs/methods/solver-energy.md)
    below = run(build_model(eig(100), 2.7423), 0.025).events["time"].size
    above = run(build_model(eig(100), 2.7424), 0.025).events["time"].size
    return ("an impact at De = 2.7423 (just below the peak), none at 2.7424", f"{below} / {above} events",
            below > 0 and above == 0)


def one_mode():
    r = run(build_model(eig(1), 0.1), 0.05, series=SeriesSpec(("Ue1",), 0, 0.05, 10))
    return ("finite, completes", f"{len(r.events['time'])} events, {r.status}", finite(r) and r.status == "complete")


def many_modes():
    r = run(build_model(eig(1000), 0.5), 0.005, series=SeriesSpec(("P2e",), 0, 0.005, 10))
    gain = np.max(r.events["energy_after"] - r.events["energy_before"])
    return ("N = 1000 finite, no energy gain at any projection", f"{len(r.events['time'])} events in 5 ms, "
            f"max jump {gain:.2e} J/m, {r.status}", finite(r) and gain <= 1e-12)


def step_divisors():
    m = build_model(eig(100), 0.5)
    ev = {n: run(m, 0.01, n=n).events["time"] for n in (10, 100, 1000)}
    k = min(map(len, ev.values()))
    d = max(np.max(np.abs(ev[10][:k] - ev[100][:k])), np.max(np.abs(ev[1000][:k] - ev[100][:k])))
    return ("refined event times do not depend on n (10, 100, 1000), 10 ms", f"{k} common events, max diff {d:.1e} s",
            d < 1e-9)


def one_second():
    r0 = run(build_model(eig(100), 100.0), 1.0, series=SeriesSpec(("Ue1",), 0, 1.0, 10))
    r1 = run(build_model(eig(100), 0.5), 1.0)
    mean = float(r0.series["Ue1"].mean())
    gain = np.max(r1.events["energy_after"] - r1.events["energy_before"])
    return ("1 s: no contact mean Ue1 = 1.25 (Lamé) within 0.1 %; with contact no energy gain",
            f"mean {mean:.5f}; {len(r1.events['time'])} events, max jump {gain:.1e} J/m",
            abs(mean - 1.25) < 1.25e-3 and gain <= 1e-12 and finite(r0))


def chatter_cap():
    r = run(build_model(eig(100), 0.5), 0.05, max_events_per_ms=5)
    return ("a cap of 5 events/ms stops the run with status 'chatter'", f"{r.status} at {r.t_stop * 1e3:.3f} ms",
            r.status == "chatter")


CASES = [("Delta_e = 0", "N=200, 50 ms", delta_zero), ("Delta_e = 1e-9", "N=200, 5 ms", tiny_clearance),
         ("grazing contact", "N=100, 25 ms", grazing), ("N = 1", "De=0.1, 50 ms", one_mode),
         ("N = 1000", "De=0.5, 5 ms", many_modes), ("n = 10 / 1000", "N=100, De=0.5, 10 ms", step_divisors),
         ("1 s run", "N=100, De=100 and 0.5", one_second), ("Zeno guard", "N=100, De=0.5", chatter_cap)]


def main():
    run(build_model(eig(10), 0.5), 1e-3)  # compile
    rows = [case(*c) for c in CASES]
    out = Path("results/benchmarks/hard_cases_solver.csv")
    out.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(out, index=False)
    print(pd.DataFrame(rows).to_string(index=False))


if __name__ == "__main__":
    main()
