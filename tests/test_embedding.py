"""Delay embedding, AMI delay and FNN dimension on known cases."""
import numpy as np
import pytest

from cylimpact.analysis.embedding import (average_mutual_information, delay_embed,
                                 false_nearest_fraction, first_ami_minimum,
                                 fnn_embedding_dim, samples_to_tau, tau_to_samples)
from naive_analysis import henon_map, naive_ami, naive_delay_embed, naive_fnn_fraction


def henon_x(n):
    return henon_map(n)[:, 0]


@pytest.mark.parametrize("lag,dim", [(1, 1), (1, 3), (7, 3), (108, 3), (5, 6)])
def test_view_equals_loop_version_and_is_not_a_copy(lag, dim):
    x = np.random.default_rng(0).normal(size=1000)
    v = delay_embed(x, lag, dim)
    np.testing.assert_array_equal(v, naive_delay_embed(x, lag, dim))
    assert v.shape == (1000 - (dim - 1) * lag, dim)
    assert np.shares_memory(v, x)
    assert not v.flags.writeable
    with pytest.raises(ValueError):
        v[0, 0] = 1.0


def test_embed_rejects_bad_input():
    with pytest.raises(ValueError):
        delay_embed(np.zeros(5), 3, 3)          # needs 7 samples
    with pytest.raises(ValueError):
        delay_embed(np.zeros((5, 2)), 1, 2)
    with pytest.raises(ValueError):
        delay_embed(np.zeros(5), 0, 2)


def test_tau_conversion_paper_values():
    dt = 0.8e-6                                  # paper step, n = 100
    assert tau_to_samples(0.0864e-3, dt) == 108
    assert samples_to_tau(108, dt) == pytest.approx(0.0864e-3)
    with pytest.raises(ValueError):
        tau_to_samples(0.3e-6, dt)               # below one sample
    with pytest.raises(ValueError):
        tau_to_samples(1.5 * dt, dt)             # not close to a multiple


def test_ami_matches_naive_and_lag0_is_entropy():
    rng = np.random.default_rng(1)
    x = rng.uniform(size=4096)
    ami = average_mutual_information(x, 5, n_bins=8)
    for lag in range(6):
        assert ami[lag] == pytest.approx(naive_ami(x, lag, 8), abs=1e-12)
    # lag 0: I(X;X) = H(X) = ln 8 for 8 equiprobable bins (up to sampling noise)
    assert ami[0] == pytest.approx(np.log(8), abs=0.01)
    # independent samples: I ~ (bins-1)^2 / (2N) ~ 0.006 nats
    assert np.all(ami[1:] < 0.02)


@pytest.mark.parametrize("period_samples", [73.0, 137.0, 322.6])
def test_ami_first_minimum_sine_quarter_period(period_samples):
    t = np.arange(20000)
    x = np.sin(2 * np.pi * t / period_samples + 0.2)
    max_lag = int(period_samples)
    lag = first_ami_minimum(x, max_lag, n_bins=32, smooth_lags=max_lag // 10)
    assert lag == pytest.approx(period_samples / 4, rel=0.1)


def test_fnn_matches_brute_force():
    x = henon_x(400) + 0.01 * np.random.default_rng(3).normal(size=400)
    frac = false_nearest_fraction(x, 1, max_dim=3)
    for m in (1, 2, 3):
        assert frac[m - 1] == pytest.approx(naive_fnn_fraction(x, 1, m), abs=1e-12)


def test_fnn_sine_needs_two_dimensions():
    t = np.arange(20000)
    x = np.sin(t / 20.0)          # period 40 pi samples: incommensurate, no exact repeats
    m, frac = fnn_embedding_dim(x, 31, max_dim=4, theiler=10)
    assert m == 2
    assert frac[0] > 0.3 and frac[1] < 0.01


def test_fnn_henon_needs_two_dimensions():
    m, frac = fnn_embedding_dim(henon_x(20000), 1, max_dim=4)
    assert m == 2
    assert frac[0] > 0.3 and frac[1] < 0.01


def test_fnn_lorenz_needs_three_dimensions():
    from scipy.integrate import solve_ivp

    def f(t, u):
        return [10 * (u[1] - u[0]), u[0] * (28 - u[2]) - u[1], u[0] * u[1] - 8 / 3 * u[2]]
    te = 20.0 + np.arange(20000) * 0.01
    s = solve_ivp(f, (0, te[-1]), [1.0, 1.0, 20.0], t_eval=te, method="LSODA",
                  rtol=1e-9, atol=1e-9)
    m, frac = fnn_embedding_dim(s.y[0], 16, max_dim=5, theiler=20)
    assert m == 3
    assert frac[1] > 0.02 and frac[2] < 0.01
