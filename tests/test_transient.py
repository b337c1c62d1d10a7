"""The settling criterion (end of the transient) on synthetic event tables with known answers."""
import numpy as np
import pytest

from cylimpact.analysis.transient import energy_at, settling_time
from cylimpact.solvers.base import IMPACT, SEPARATION
from naive_analysis import naive_energy_at


def events(rate_of_t, t_end, energy_of_t=None, cluster=3, seed=0):
    """Clustered impacts (``cluster`` sub-impacts 20 us apart) at a time-varying cluster rate
    (1/s), each followed by a separation; energy (J/m) sampled at the events."""
    rng = np.random.default_rng(seed)
    t, out = 0.0, []
    while True:
        t += rng.exponential(1.0 / max(rate_of_t(t), 1e-9))
        if t >= t_end:
            break
        out += [t + 20e-6 * k for k in range(cluster)]
    ti = np.array(out)
    times = np.sort(np.r_[ti, ti + 5e-6])
    kind = np.where(np.isin(times, ti), IMPACT, SEPARATION)
    e = energy_of_t(times) if energy_of_t else np.full(times.size, np.nan)
    return {"time": times, "kind": kind, "energy_before": e + 1e-4, "energy_after": e}


def decaying(t):
    """Energy (J/m): loses 1 J/m until 0.3 s, then constant."""
    t = np.asarray(t)
    return -np.minimum(t, 0.3) / 0.3


def test_energy_at_matches_naive():
    ev = events(lambda t: 2000.0, 0.05, decaying)
    ts = np.random.default_rng(1).uniform(-0.01, 0.06, 50)
    got = energy_at(ev, ts)
    ref = [naive_energy_at(ev["time"], ev["energy_before"], ev["energy_after"], t) for t in ts]
    assert got == pytest.approx(ref)


def test_transient_then_steady_ends_where_both_settle():
    """Cluster rate 20/ms until 0.5 s, 4/ms after; energy settles at 0.3 s: start at 0.5 s."""
    ev = events(lambda t: 20000.0 if t < 0.5 else 4000.0, 2.0, decaying)
    st = settling_time(ev, 2.0, window_s=0.05)
    assert st.settled and st.t_start_s == pytest.approx(0.5, abs=0.05)
    assert st.t_energy_s == pytest.approx(0.3, abs=0.05) and st.t_rate_s == pytest.approx(0.5, abs=0.05)


def test_steady_record_starts_at_the_minimum():
    ev = events(lambda t: 4000.0, 1.0, lambda t: -1e-3 * np.asarray(t))      # slow uniform drift
    st = settling_time(ev, 1.0, window_s=0.05, min_start_s=0.005)
    assert st.settled and st.t_start_s == pytest.approx(0.005)


def test_late_burst_moves_the_start_after_it():
    ev = events(lambda t: 30000.0 if 1.0 < t < 1.2 else 2000.0, 3.0)
    st = settling_time(ev, 3.0, window_s=0.05)
    assert st.t_start_s == pytest.approx(1.2, abs=0.05) and np.isnan(energy_at(ev, 1.0)[0])


def test_unsettled_record_is_capped_and_flagged():
    ev = events(lambda t: 1000.0 + 40000.0 * t, 1.0)                       # rate grows to the end
    st = settling_time(ev, 1.0, window_s=0.05)
    assert not st.settled and st.t_start_s == pytest.approx(0.5) and "trends" in st.reason
    floor = settling_time(ev, 1.0, window_s=0.05, max_fraction=0.1, min_start_s=0.2)
    assert not floor.settled and floor.t_start_s == pytest.approx(0.2)      # the minimum start still holds
    late = events(lambda t: 20000.0 if t < 0.7 else 4000.0, 1.0)            # settles after the cap
    st = settling_time(late, 1.0, window_s=0.05)
    assert not st.settled and st.t_start_s == pytest.approx(0.5) and "analysed from the cap" in st.reason


def test_short_record_shrinks_the_window_and_no_events():
    st = settling_time({"time": np.zeros(0), "kind": np.zeros(0, int), "energy_before": np.zeros(0),
                        "energy_after": np.zeros(0)}, 0.01, window_s=0.05, min_start_s=0.002)
    assert st.window_s == pytest.approx(0.01 / 8) and st.t_start_s == pytest.approx(0.002) and st.settled


@pytest.mark.parametrize("kw, word", [({"t_end_s": 0.0}, "t_end_s"), ({"window_s": -1.0}, "window_s"),
                                      ({"max_fraction": 1.5}, "max_fraction")])
def test_bad_arguments_name_the_parameter(kw, word):
    args = {"events": events(lambda t: 1000.0, 0.1), "t_end_s": 0.1, **kw}
    with pytest.raises(ValueError, match=word):
        settling_time(**args)
