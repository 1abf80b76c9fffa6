"""Exact ZOH simulation against scipy.signal (cont2discrete + dlsim) and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as ss
from benchdata import load_bench

import wingrom as wr
from wingrom import aero
from wingrom.lti.simulate import discretize, simulate


def _dlsim(sys, u, dt, x0=None):
    Ad, Bd, Cd, Dd, _ = ss.cont2discrete((sys.A, sys.B, sys.C, sys.D), dt, method="zoh")
    _, y, x = ss.dlsim((Ad, Bd, Cd, Dd, dt), u, x0=x0)
    return y, x


@pytest.mark.parametrize("name", ["CDplayer", "building"])
def test_matches_dlsim_on_benchmarks(name):
    sys = load_bench(name)
    rng = np.random.default_rng(1)
    u = rng.standard_normal((800, sys.ninputs))
    dt = 1e-3 if name == "CDplayer" else 0.05
    x0 = rng.standard_normal(sys.n)
    y, x = simulate(sys, u, dt, x0, return_states=True)
    yr, xr = _dlsim(sys, u, dt, x0)
    assert np.max(np.abs(y - yr)) <= 1e-8 * np.max(np.abs(yr))
    assert np.max(np.abs(x - xr)) <= 1e-8 * np.max(np.abs(xr))


def test_matches_dlsim_on_the_wing():
    sys = aero.Wing.paper().state_space(20.0, inputs="forces", outputs=["tip_heave", "tip_pitch"])
    u = np.random.default_rng(2).standard_normal((2000, sys.ninputs))
    y = simulate(sys, u, 0.01)
    yr, _ = _dlsim(sys, u, 0.01)
    assert np.max(np.abs(y - yr)) <= 1e-8 * np.max(np.abs(yr))
    Ad, Bd = discretize(sys, 0.01)
    Ad2, Bd2, *_ = ss.cont2discrete((sys.A, sys.B, sys.C, sys.D), 0.01, method="zoh")
    assert np.allclose(Ad, Ad2, rtol=0, atol=1e-9 * np.abs(Ad2).max())
    assert np.allclose(Bd, Bd2, rtol=0, atol=1e-9 * np.abs(Bd2).max())


def test_step_response_of_first_order_lag_is_exact():
    # G(s) = k / (tau s + 1): the sampled step response is k (1 - exp(-t/tau)) exactly under ZOH
    tau, k, dt = 0.3, 2.5, 0.01
    sys = wr.StateSpace([[-1 / tau]], [[k / tau]], [[1.0]])
    y = simulate(sys, np.ones(500), dt)[:, 0]
    t = np.arange(500) * dt
    assert np.max(np.abs(y - k * (1 - np.exp(-t / tau)))) < 1e-13


def test_feedthrough_and_static_system():
    sys = wr.StateSpace(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[1.0, -2.0]])
    u = np.array([[1.0, 1.0], [2.0, 0.5]])
    assert np.allclose(simulate(sys, u, 0.1)[:, 0], [-1.0, 1.0])


def test_bad_inputs():
    sys = wr.StateSpace([[-1.0, 0], [0, -2]], [[1.0, 0], [0, 1]], [[1.0, 1.0]])
    with pytest.raises(wr.ShapeError, match="u"):
        simulate(sys, np.ones((10, 3)), 0.1)
    with pytest.raises(wr.ShapeError, match="u"):
        simulate(sys, np.ones(10), 0.1)
    with pytest.raises(wr.NonFiniteError, match="u"):
        simulate(sys, np.full((10, 2), np.nan), 0.1)
    with pytest.raises(wr.WingromError, match="dt"):
        simulate(sys, np.ones((10, 2)), -0.1)
    with pytest.raises(wr.ShapeError, match="x0"):
        simulate(sys, np.ones((10, 2)), 0.1, x0=np.ones(3))


@pytest.mark.parametrize("wdt", [0.3, np.pi - 1e-3, np.pi + 1e-3])
def test_pairs_near_nyquist_and_non_normal_blocks_match_dlsim(wdt):
    # complex pairs whose sampled 2x2 blocks have (nearly) real eigenvalues at w dt ~ pi,
    # a strongly non-normal pair (off-diagonals 1e3 apart) and real poles, coupled
    dt, w = 0.01, wdt / 0.01
    rng = np.random.default_rng(3)
    A = np.zeros((7, 7))
    A[:2, :2] = [[-0.5, w], [-w, -0.5]]
    A[2:4, 2:4] = [[-1.0, 30.0 * w], [-w / 30.0, -1.0]]
    A[4:, 4:] = np.diag([-3.0, -40.0, -0.2])
    A += np.triu(rng.standard_normal((7, 7)), 1)
    Q = np.linalg.qr(rng.standard_normal((7, 7)))[0]
    sys = wr.StateSpace(Q @ A @ Q.T, rng.standard_normal((7, 3)), rng.standard_normal((2, 7)))
    u = rng.standard_normal((600, 3))
    x0 = rng.standard_normal(7)
    y, x = simulate(sys, u, dt, x0, return_states=True)
    yr, xr = _dlsim(sys, u, dt, x0)
    assert np.max(np.abs(y - yr)) <= 1e-10 * np.max(np.abs(yr))
    assert np.max(np.abs(x - xr)) <= 1e-10 * np.max(np.abs(xr))


def test_discretize_keeps_its_matrices_with_the_system_and_hands_out_copies():
    """The ZOH matrices equal the exponential of the augmented matrix (Van Loan) on every
    call, a caller changing its copy changes nothing for the next one, and another sample
    time or another system gets its own."""
    import scipy.linalg as sla

    rng = np.random.default_rng(3)
    A = rng.standard_normal((5, 5)) - 4 * np.eye(5)
    sys_ = wr.StateSpace(A, rng.standard_normal((5, 2)), rng.standard_normal((1, 5)))
    for dt in (0.01, 0.2, 0.01):
        M = sla.expm(np.block([[A, sys_.B], [np.zeros((2, 7))]]) * dt)
        Ad, Bd = discretize(sys_, dt)
        np.testing.assert_allclose(Ad, M[:5, :5], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(Bd, M[:5, 5:], rtol=1e-12, atol=1e-14)
        Ad[:] = 0.0
        Bd[:] = 0.0
    other = wr.StateSpace(2 * A, sys_.B, sys_.C)
    np.testing.assert_allclose(discretize(other, 0.01)[0], sla.expm(2 * A * 0.01), rtol=1e-12)
