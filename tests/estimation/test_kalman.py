"""Kalman filters, RTS smoother, RLS identification and flutter margin vs independent references."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import wingrom as wr
from wingrom import aero, gust
from wingrom import estimation as estimate
from wingrom.study import config
from wingrom.study import scenario as monitor


def _two_mode(f1=10.0, z1=0.04, f2=24.0, z2=0.02):
    blocks = []
    for f, z in ((f1, z1), (f2, z2)):
        w = 2 * np.pi * f
        blocks.append(np.array([[0.0, 1.0], [-w * w, -2 * z * w]]))
    A = sla.block_diag(*blocks)
    B = np.array([[0, 0], [1, 0.3], [0, 0], [0.5, 1]])
    C = np.array([[1.0, 0, 0.6, 0], [0.4, 0, -1.0, 0]])
    return wr.StateSpace(A, B, C)


def _data(sys, T=30.0, rate=500.0, seed=0, rel_noise=0.02):
    _, u = gust.gaussian(sys.ninputs, T, rate, 20.0, seed=seed)
    y, x = wr.simulate(sys, u, 1 / rate, return_states=True)
    noise = rel_noise * np.std(y)
    z = y + noise * np.random.default_rng(1000 + seed).standard_normal(y.shape)
    m = estimate.discrete_model(
        sys, 1 / rate, sys.C, np.full(sys.noutputs, noise**2), input_cov=np.full(sys.ninputs, 400.0)
    )
    return m, z, x


def test_time_varying_filter_converges_to_the_riccati_solution():
    sys = _two_mode()
    m, z, _ = _data(sys, T=4.0)
    res = estimate.kalman_filter(m, z, store_covariance=True)
    P_dare = sla.solve_discrete_are(m.Ad.T, m.H.T, m.Q, m.R)  # scipy, independent of the loop
    assert np.allclose(res.P_pred[-1], P_dare, rtol=1e-6, atol=1e-12 * np.abs(P_dare).max())
    ss = estimate.SteadyStateFilter(m)
    xs = ss.run(z)
    assert np.allclose(xs[-500:], res.x[-500:], rtol=0, atol=1e-6 * np.abs(res.x).max())


def test_cross_covariance_filter_matches_dare_with_s():
    rng = np.random.default_rng(0)
    sys = wr.StateSpace(
        _two_mode().A, _two_mode().B, _two_mode().C, 0.05 * rng.standard_normal((2, 2))
    )
    m = estimate.discrete_model(sys, 0.002, sys.C, [1e-4, 1e-4], input_cov=[400.0, 400.0], G=sys.D)
    assert np.linalg.norm(m.S) > 0
    z = np.zeros((3000, 2))
    res = estimate.kalman_filter(m, z, store_covariance=True)
    P = sla.solve_discrete_are(m.Ad.T, m.H.T, m.Q, m.R, s=m.S)
    assert np.allclose(res.P_pred[-1], P, rtol=1e-6, atol=1e-12 * np.abs(P).max())


def test_rts_smoother_equals_the_batch_conditional_mean():
    """E[x | all z] of the joint Gaussian, built explicitly for a short record."""
    sys = wr.StateSpace([[-0.5, 3.0], [-3.0, -0.5]], [[1.0], [0.2]], [[1.0, 0.0]])
    m = estimate.discrete_model(sys, 0.1, sys.C, [0.05], input_cov=[1.0])
    N, n = 25, 2
    P0 = sla.solve_discrete_lyapunov(m.Ad, m.Q)
    # covariance of the stacked states X = [x_0..x_{N-1}]: x_k = Ad^k x_0 + sum Ad^{k-1-j} w_j
    Phi = [np.linalg.matrix_power(m.Ad, k) for k in range(N)]
    Sxx = np.zeros((N * n, N * n))
    for i in range(N):
        for j in range(N):
            # stationary: Cov(x_i, x_j) = Ad^(i-j) P0 for i >= j
            Sxx[i * n : (i + 1) * n, j * n : (j + 1) * n] = (
                Phi[i - j] @ P0 if i >= j else P0 @ Phi[j - i].T
            )
    Hb = np.kron(np.eye(N), m.H)
    Szz = Hb @ Sxx @ Hb.T + np.kron(np.eye(N), m.R)
    z = np.random.default_rng(2).standard_normal((N, 1))
    xb = (Sxx @ Hb.T @ np.linalg.solve(Szz, z.reshape(-1))).reshape(N, n)
    res = estimate.kalman_filter(m, z, store_covariance=True)
    xs = estimate.rts_smoother(m, res)
    assert np.allclose(xs, xb, atol=1e-10)
    # the filter at the last frame is the conditional mean too
    assert np.allclose(res.x[-1], xb[-1], atol=1e-10)


def test_missing_rows_and_empty_frames():
    sys = _two_mode()
    m, z, _x = _data(sys, T=2.0)
    z = z.copy()
    z[100:150] = np.nan  # every marker hidden
    z[200:400:2, 0] = np.nan  # one row missing
    res = estimate.kalman_filter(m, z)
    assert np.all(np.isfinite(res.x)) and np.all(res.seen[100:150] == 0)
    assert np.all(np.isnan(res.nis[100:150]))
    assert np.allclose(res.x_pred[101], m.Ad @ res.x[100])  # a blind frame is a prediction
    ss = estimate.SteadyStateFilter(m).run(z)
    assert np.all(np.isfinite(ss))


def test_nis_is_consistent_when_the_model_is_the_truth():
    """NIS inside the 95 % chi-square band on >= 90 % of frames."""
    s = monitor.setup(config.StudyConfig(), 20.0)
    rom = wr.Balancer(s.cam_sys, "mflmr", (0, 2 * np.pi * 250)).reduce(10)
    cfg = config.StudyConfig()
    m = monitor.filter_model(s, rom, cfg)
    rng = np.random.default_rng(7)
    N = 5000
    u = rng.standard_normal((N, rom.ninputs)) * s.sigma_u
    y = wr.simulate(rom, u, 1 / cfg.camera_rate_hz)
    z = s.z0 + y[:, :52] + cfg.noise_px * rng.standard_normal((N, 52))
    res = estimate.kalman_filter(m, z)
    lo, hi = estimate.nis_band(52)
    inside = np.mean((res.nis >= lo) & (res.nis <= hi))
    assert inside >= 0.9
    assert np.mean(res.nis) == pytest.approx(52, rel=0.05)  # E[NIS] = number of rows


def test_rls_without_forgetting_is_batch_least_squares():
    rng = np.random.default_rng(3)
    phi = rng.standard_normal((400, 3))
    theta = np.array([[1.0, -2.0, 0.5], [0.3, 0.0, 1.5]])
    y = phi @ theta.T + 0.01 * rng.standard_normal((400, 2))
    res = estimate.rls(phi, y, delta=1e8)
    ls = np.linalg.lstsq(phi, y, rcond=None)[0].T
    assert np.allclose(res.theta, ls, atol=1e-8)
    assert np.allclose(res.P, np.linalg.inv(phi.T @ phi), rtol=1e-5)


def test_modal_parameters_of_an_exact_discretisation():
    sys = _two_mode()
    Ad, _ = wr.discretize(sys, 0.002)
    md = estimate.modal_parameters(Ad, 0.002)
    assert np.allclose(md.frequency, [10.0, 24.0], rtol=1e-10)
    assert np.allclose(md.damping, [0.04, 0.02], rtol=1e-8)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_step_identification_recovers_modes(seed):
    """Frequency within 5 %, damping within 20 % from 30 s (500 Hz, 2 % noise).

    Ambient damping estimates have a relative spread of about 1/sqrt(zeta omega T); this
    system (40 Hz / zeta 0.05 and 65 Hz / zeta 0.03) has zeta omega T > 360, so 20 % is
    more than three of the estimator's own standard deviations.
    """
    sys = _two_mode(40.0, 0.05, 65.0, 0.03)
    m, z, _ = _data(sys, seed=seed)
    xf = estimate.kalman_filter(m, z).x
    r, _ = estimate.identify(xf, m.dt, forgetting=1.0, every=xf.shape[0] - 1)
    md = estimate.modal_parameters(r.theta, m.dt, P=r.P, sigma2=r.sigma2)
    assert np.all(np.abs(md.frequency / [40.0, 65.0] - 1) < 0.05)
    assert np.all(np.abs(md.damping / [0.05, 0.03] - 1) < 0.20)
    assert np.all(md.damping_std < 0.08 * md.damping)


def test_identification_error_matches_its_standard_deviation():
    """On a slower system (10 / 24 Hz) the spread over seeds matches the delta-method sigma.

    The states come from the steady-state filter, the limit the time-varying one reaches
    within the first seconds (test_time_varying_filter_converges_to_the_riccati_solution):
    the identification and its sigma are under test here, not the filter's transient.
    """
    errs = []
    for seed in range(8):
        m, z, _ = _data(_two_mode(), seed=seed)
        xf = estimate.SteadyStateFilter(m).run(z)
        r, _ = estimate.identify(xf, m.dt, forgetting=1.0, every=xf.shape[0] - 1)
        md = estimate.modal_parameters(r.theta, m.dt, P=r.P, sigma2=r.sigma2)
        assert np.all(np.abs(md.frequency / [10.0, 24.0] - 1) < 0.05)
        errs.append((md.damping - [0.04, 0.02]) / md.damping_std)
    errs = np.array(errs)
    assert np.all(np.abs(errs) < 4.0)
    assert 0.4 < np.sqrt(np.mean(errs**2)) < 2.0


def test_rls_with_forgetting_tracks_a_damping_drop_within_2s():
    rate, dt = 500.0, 1 / 500.0
    before, after = _two_mode(f1=8.0, z1=0.08), _two_mode(f1=8.0, z1=0.02)
    _, u = gust.gaussian(2, 20.0, rate, 20.0, seed=3)
    h = u.shape[0] // 2
    y1, x1 = wr.simulate(before, u[:h], dt, return_states=True)
    Ad, Bd = wr.discretize(before, dt)
    y2 = wr.simulate(after, u[h:], dt, Ad @ x1[-1] + Bd @ u[h - 1])
    y = np.vstack([y1, y2])
    noise = 0.02 * np.std(y)
    z = y + noise * np.random.default_rng(5).standard_normal(y.shape)
    m = estimate.discrete_model(before, dt, before.C, [noise**2] * 2, input_cov=[400.0, 400.0])
    xf = estimate.kalman_filter(m, z).x  # the filter keeps the pre-drop model
    r, modes = estimate.identify(xf, dt, forgetting=0.998, every=25)
    t = (r.times + 1) * dt
    # the slower mode; the first updates may not be oscillatory yet
    zeta = np.array([md.damping[0] if md.frequency.size == 2 else np.nan for md in modes])
    assert np.nanmedian(zeta[(t > 5) & (t < 10)]) > 0.06
    assert np.nanmedian(zeta[(t > 12) & (t < 14)]) < 0.035  # within 2 s of the drop at 10 s


def test_flutter_margin_closed_form_and_typical_section_prediction():
    # one undamped mode: F = 0 exactly (Routh determinant vanishes)
    assert estimate.flutter_margin(2j * np.pi * 3, -1.0 + 2j * np.pi * 5) == pytest.approx(
        0.0, abs=1e-6
    )
    assert estimate.flutter_margin(-0.5 + 2j * np.pi * 3, -1.0 + 2j * np.pi * 5) > 0
    # Hodges-Pierce section: margins from the exact eigenvalues below flutter extrapolate
    # to the eigenvalue flutter speed 2.1704 (published in Hodges and Pierce, 2011)
    sec = aero.TypicalSection(a=-0.2, x_alpha=0.1, mu=20, r2=0.24, sigma=0.4)
    speeds = np.array([1.4, 1.6, 1.8, 1.9, 2.0])
    F = []
    for V in speeds:
        lam = np.linalg.eigvals(sec.state_space(V).A)
        lam = lam[lam.imag > 0]
        lam = lam[np.argsort(lam.imag)][:2]
        F.append(estimate.flutter_margin(lam[0], lam[1]))
    assert estimate.flutter_speed_from_margin(speeds, F, rho=1.0) == pytest.approx(2.1704, rel=0.02)


def test_bad_filter_input():
    sys = _two_mode()
    m, z, _ = _data(sys, T=0.5)
    with pytest.raises(wr.ShapeError, match="z"):
        estimate.kalman_filter(m, z[:, :1])
    with pytest.raises(wr.EstimationError, match="z"):
        estimate.kalman_filter(m, np.where(z == z[3, 0], np.inf, z))
    with pytest.raises(wr.EstimationError, match="R"):
        estimate.discrete_model(
            sys, 0.01, sys.C, np.array([[1.0, 2.0], [2.0, 1.0]]), input_cov=[1.0, 1.0]
        )
    with pytest.raises(wr.EstimationError, match="input_cov"):
        estimate.discrete_model(sys, 0.01, sys.C, [1.0, 1.0], input_cov=[1.0, -1.0])
    with pytest.raises(wr.ShapeError, match="H"):
        estimate.discrete_model(sys, 0.01, np.ones((2, 3)), [1.0, 1.0], input_cov=[1.0, 1.0])
    with pytest.raises(wr.EstimationError, match="forgetting"):
        estimate.rls(np.ones((5, 1)), np.ones((5, 1)), forgetting=1.5)
    res = estimate.kalman_filter(m, z)
    with pytest.raises(wr.EstimationError, match="store_covariance"):
        estimate.rts_smoother(m, res)
