"""Validation metrics against their definitions, computed independently."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as ss
from scipy.stats import binom, norm, pearsonr

import wingrom as wr
from wingrom import metrics


def test_r_squared_is_squared_pearson_and_determination():
    rng = np.random.default_rng(0)
    a = rng.standard_normal((500, 3))
    b = a + 0.3 * rng.standard_normal((500, 3))
    r2 = metrics.r_squared(a, b)
    for j in range(3):
        assert r2[j] == pytest.approx(pearsonr(a[:, j], b[:, j])[0] ** 2, rel=1e-12)
        e = b[:, j] - a[:, j]
        det = 1 - np.sum(e**2) / np.sum((a[:, j] - a[:, j].mean()) ** 2)
        assert metrics.r_squared(a[:, j], b[:, j], kind="determination") == pytest.approx(det)
    assert metrics.r_squared(a[:, 0], a[:, 0]) == pytest.approx(1.0)
    # Pearson R^2 ignores gain errors; the coefficient of determination does not
    assert metrics.r_squared(a[:, 0], 2 * a[:, 0]) == pytest.approx(1.0)
    assert metrics.r_squared(a[:, 0], 2 * a[:, 0], kind="determination") < 0.1


def test_error_autocorrelation_matches_direct_sum():
    rng = np.random.default_rng(1)
    yt = rng.standard_normal(300)
    yr = yt + ss.lfilter([1.0], [1.0, -0.7], rng.standard_normal(300)) * 0.1
    ac = metrics.error_autocorrelation(yt, yr)
    e = yr - yt
    direct = np.array([np.sum(e[tau:] * e[: e.size - tau]) for tau in range(e.size)])
    assert np.allclose(ac.acf, direct / direct[0], atol=1e-12)
    assert ac.bound == pytest.approx(1.96 / np.sqrt(300))
    assert ac.within == pytest.approx(np.mean(np.abs(direct[1:] / direct[0]) <= ac.bound))


def test_white_noise_error_is_white_within_binomial_bounds():
    # first 20 lags of 200 independent white records: 4000 nearly independent draws, p = 0.95
    rng = np.random.default_rng(2)
    N, lags, reps = 2000, 20, 200
    inside = 0
    for _ in range(reps):
        e = rng.standard_normal(N)
        inside += metrics.error_autocorrelation(np.zeros(N), e, max_lag=lags).within * lags
    lo, hi = binom.ppf([0.0005, 0.9995], reps * lags, 0.95)
    assert lo <= inside <= hi


def test_all_lag_share_follows_its_expectation_for_white_noise():
    # over every lag the biased estimate at lag tau has variance (N - tau) / N^2, so the
    # expected share inside 1.96/sqrt(N) is mean(2 Phi(1.96 sqrt(N/(N-tau))) - 1) > 0.95
    rng = np.random.default_rng(3)
    N = 4000
    tau = np.arange(1, N)
    expected = np.mean(2 * norm.cdf(1.96 * np.sqrt(N / (N - tau))) - 1)
    got = np.mean(
        [
            metrics.error_autocorrelation(np.zeros(N), rng.standard_normal(N)).within
            for _ in range(20)
        ]
    )
    assert expected > 0.97
    assert got == pytest.approx(expected, abs=0.01)


def test_coloured_error_fails_the_whiteness_test():
    rng = np.random.default_rng(4)
    e = ss.lfilter([1.0], [1.0, -0.95], rng.standard_normal(5000))
    assert metrics.error_autocorrelation(np.zeros(5000), e, max_lag=25).within < 0.2


def test_psd_integrates_to_the_variance():
    rng = np.random.default_rng(5)
    x = 3.0 * rng.standard_normal(2**16)
    f, P = metrics.psd(x, rate=200.0)
    assert np.trapezoid(P[:, 0], f) == pytest.approx(9.0, rel=0.03)


def test_band_errors_are_exact_norms_of_the_error():
    sys = wr.StateSpace(
        [[-0.2, 10.0, 0, 0], [-10.0, -0.2, 0, 0], [0, 0, -1.0, 100.0], [0, 0, -100.0, -1.0]],
        [[1.0], [0.0], [1.0], [0.0]],
        [[0.0, 1.0, 0.0, 1.0]],
    )
    rom = wr.StateSpace(sys.A[:2, :2], sys.B[:2], sys.C[:, :2])  # keep the 10 rad/s mode
    res = metrics.band_errors(sys, rom, (0.0, 30.0))
    # the error is exactly the 100 rad/s mode: its peak magnitude on each range by dense grid
    # (C (jw I - A)^-1 B at every grid point by numpy's batched solves)
    err = wr.StateSpace(sys.A[2:, 2:], sys.B[2:], sys.C[:, 2:])

    def grid_peak(w):
        X = np.linalg.solve(1j * w[:, None, None] * np.eye(err.n) - err.A, err.B)
        return np.abs(err.C @ X).max()

    w_in, w_out = np.linspace(0, 30, 30001), np.linspace(30, 200, 170001)
    assert res["hinf_band"] == pytest.approx(grid_peak(w_in), rel=1e-6)
    assert res["hinf_out"] == pytest.approx(grid_peak(w_out), rel=1e-6)
    assert res["h2"] == pytest.approx(wr.h2_norm(err), rel=1e-10)
    assert metrics.complement([(1.0, 2.0), (5.0, 6.0)]) == [(0.0, 1.0), (2.0, 5.0), (6.0, np.inf)]
    with pytest.raises(wr.UnstableSystemError, match="rom"):
        metrics.band_errors(sys, wr.StateSpace([[1.0]], [[1.0]], [[1.0]]), (0.0, 30.0))


def test_max_relative_error_and_bad_input():
    sys = wr.StateSpace([[-1.0]], [[1.0]], [[1.0]])
    rom = wr.StateSpace([[-1.0]], [[1.1]], [[1.0]])
    assert metrics.max_relative_error(sys, rom, np.linspace(0, 10, 11)) == pytest.approx(0.1)
    with pytest.raises(wr.ShapeError, match="y_red"):
        metrics.r_squared(np.ones(10), np.ones(11))
    with pytest.raises(wr.WingromError, match="kind"):
        metrics.r_squared(np.arange(10.0), np.arange(10.0), kind="adjusted")
    with pytest.raises(wr.WingromError, match="max_lag"):
        metrics.error_autocorrelation(np.zeros(10), np.ones(10), max_lag=10)


def test_ljung_box_closed_form_of_an_alternating_error():
    """e_t = (-1)^t: r_k = (-1)^k (N - k) / N, so Q = (N + 2)/N (h N - h (h + 1) / 2)."""
    N, h = 400, 25
    e = (-1.0) ** np.arange(N)
    res = metrics.ljung_box(np.zeros(N), e, lags=h)
    assert res.q == pytest.approx((N + 2) / N * (h * N - h * (h + 1) / 2), rel=1e-12)
    assert res.p < 1e-300 or res.p == 0.0
    assert res.within == 0.0  # every |r_k| = (N - k)/N is far outside 1.96/sqrt(N)


def test_ljung_box_against_a_direct_sum_and_the_incomplete_gamma():
    """Q by an explicit lag loop, p by the regularised upper incomplete gamma Q(h/2, Q/2)."""
    from scipy.special import gammaincc

    rng = np.random.default_rng(3)
    y = rng.standard_normal((700, 2))
    yr = y + np.column_stack([rng.standard_normal(700), np.cumsum(rng.standard_normal(700))])
    got = metrics.ljung_box(y, yr, lags=12)
    for j, res in enumerate(got):
        e = yr[:, j] - y[:, j]
        e = e - e.mean()
        N = e.size
        c0 = float(np.dot(e, e))
        q = N * (N + 2) * sum((np.dot(e[k:], e[:-k]) / c0) ** 2 / (N - k) for k in range(1, 13))
        assert res.q == pytest.approx(q, rel=1e-10)
        assert res.p == pytest.approx(gammaincc(6.0, q / 2), rel=1e-9, abs=1e-300)
    assert got[0].p > 1e-3 and got[1].p < 1e-100  # white noise vs a random walk


def test_ljung_box_rejects_white_noise_at_its_nominal_rate():
    """Under H0 (white error) p is uniform: 5 % rejections, within a 4-sigma binomial band."""
    rng = np.random.default_rng(11)
    trials = 400
    p = np.array(
        [metrics.ljung_box(np.zeros(1000), rng.standard_normal(1000)).p for _ in range(trials)]
    )
    rate = np.mean(p < 0.05)
    assert abs(rate - 0.05) < 4 * np.sqrt(0.05 * 0.95 / trials)
