"""Covariance-driven SSI against systems whose eigenvalues are known exactly."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from wingrom.errors import EstimationError, ShapeError, WingromError
from wingrom.estimation.ssi import block_rows, output_covariances, ssi_cov

FREQ = (3.0, 7.5, 13.0, 22.0)
ZETA = (0.01, 0.02, 0.03, 0.5)  # the last one far too damped to resolve from 30 s
DT = 1 / 200


def _system(m: int = 6, freq=FREQ, zeta=ZETA) -> tuple[np.ndarray, np.ndarray]:
    n = len(freq)
    A = np.zeros((2 * n, 2 * n))
    for i, (f, z) in enumerate(zip(freq, zeta, strict=True)):
        w = 2 * np.pi * f
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i] = -w * w
        A[2 * i + 1, 2 * i + 1] = -2 * z * w
    C = np.zeros((m, 2 * n))
    C[:, 0::2] = np.random.default_rng(100).standard_normal((m, n))
    return A, C


def _record(
    seed: int, N: int = 6000, noise: float = 0.1, lost: float = 0.0, system=None
) -> np.ndarray:
    """Exact discrete-time response (x[k+1] = e^{A dt} x[k] + w[k]) plus sensor noise."""
    A, C = system or _system()
    rng = np.random.default_rng(seed)
    Ad = sla.expm(A * DT)
    w = rng.standard_normal((N, A.shape[0])) * (np.arange(A.shape[0]) % 2)
    x, y = np.zeros(A.shape[0]), np.empty((N, C.shape[0]))
    for k in range(N):
        x = Ad @ x + w[k]
        y[k] = C @ x
    y += noise * y.std(axis=0) * rng.standard_normal(y.shape)
    if lost:
        y[rng.random(y.shape) < lost] = np.nan
    return y


def test_covariances_match_direct_sums_over_present_pairs():
    rng = np.random.default_rng(0)
    y = rng.standard_normal((50, 3))
    y[rng.random(y.shape) < 0.2] = np.nan
    c = output_covariances(y, 4, blocks=3)
    R = c.R()
    y0 = y - np.nanmean(y, axis=0)
    for i in range(4):
        for a in range(3):
            for b in range(3):
                prod = [y0[k + i, a] * y0[k, b] for k in range(50 - i)]
                prod = [p for p in prod if np.isfinite(p)]
                assert np.isclose(R[i, a, b], np.mean(prod))
    # leaving a block out equals the sums of the others
    assert np.allclose(c.R(leave_out=1), (c.sums[[0, 2]].sum(0)) / c.counts[[0, 2]].sum(0))


def test_lag_zero_without_gaps_is_the_biased_sample_covariance():
    y = np.random.default_rng(1).standard_normal((200, 2))
    c = output_covariances(y, 1)
    assert np.allclose(c.R()[0], np.cov(y.T, bias=True))


def test_light_modes_within_tolerance_and_interval_coverage():
    """Frequency within 2 %, damping within 0.015 and inside the 95 % interval: >= 80 %."""
    lam = np.linalg.eigvals(_system()[0])
    lam = lam[lam.imag > 0]
    truth = sorted(zip(np.abs(lam) / (2 * np.pi), -lam.real / np.abs(lam), strict=True))
    light = [(f, z) for f, z in truth if z < 0.1]
    good, total, covered = 0, 0, 0
    for seed in range(12):
        res = ssi_cov(_record(seed, lost=0.1), DT, f_max=40.0, orders=range(2, 41, 2))
        for f, z in light:
            total += 1
            near = [m for m in res.modes if abs(m.frequency / f - 1) < 0.02]
            if not near:
                continue
            m = near[0]
            inside = m.damping_interval[0] <= z <= m.damping_interval[1]
            covered += inside
            good += inside and abs(m.damping - z) <= 0.015
        # the heavily damped mode: absent, or with an interval that holds the truth
        for m in res.modes:
            if abs(m.frequency / 22.0 - 1) < 0.2:
                assert m.damping_interval[0] <= 0.5 <= m.damping_interval[1]
    assert good >= 0.8 * total, (good, total)
    assert covered >= 0.8 * total, (covered, total)


def _damping_errors(lags_of, seeds=range(12)):
    """Damping errors and interval coverage of a well-damped mode (19 Hz, 8 %) beside
    a heavily damped one (8 Hz, 30 %) and a lighter one (40 Hz, 5 %), 30 s records."""
    freq, zeta = (8.0, 19.0, 40.0), (0.3, 0.08, 0.05)
    sys_ = _system(6, freq, zeta)
    err, inside = [], []
    for seed in seeds:
        y = _record(seed, noise=0.02, system=sys_)
        res = ssi_cov(y, DT, lags=lags_of(freq, zeta), orders=range(2, 31, 2), f_max=80.0)
        near = [m for m in res.modes if abs(m.frequency / 19.0 - 1) < 0.02]
        if near:
            err.append(near[0].damping - 0.08)
            inside.append(near[0].damping_interval[0] <= 0.08 <= near[0].damping_interval[1])
    return np.array(err), np.array(inside)


def test_block_rows_keep_a_well_damped_mode_within_tolerance():
    """The short Hankel of block_rows: damping within 0.015 and covered in >= 80 %."""

    def rule(freq, zeta):  # the lowest mode the diagram admits (damping < 0.2)
        return block_rows(1 / DT, min(f for f, z in zip(freq, zeta, strict=True) if z < 0.2), 6, 30)

    err, inside = _damping_errors(rule)
    assert np.sum((np.abs(err) <= 0.015) & inside) >= 0.8 * 12, err  # a miss counts as a failure
    # spread of the estimate: about the bound sqrt(zeta / (omega T)) of a single mode
    # (0.0047 here), where a Hankel spanning far past the mode's decay is not
    assert np.sqrt(np.mean(err**2)) < 2.5 * np.sqrt(0.08 / (2 * np.pi * 19.0 * 30.0))


def test_block_rows_bounds():
    for rate, f, r, n in [(200.0, 18.6, 6, 30), (200.0, 2.0, 6, 30), (1000.0, 5.0, 2, 40)]:
        s = block_rows(rate, f, r, n)
        assert s * r >= 2 * n and (2 * s) / rate >= 1 / f - 1e-12 - 2 / rate
        assert s - 1 < max(rate / (2 * f), 2 * n / r)  # and no more
    with pytest.raises(WingromError, match=r"^f_low:"):
        block_rows(200.0, 0.0, 6, 30)


def test_diagram_marks_the_poles_of_each_mode():
    res = ssi_cov(_record(3), DT, f_max=40.0, orders=range(2, 31, 2), lags=30)
    d = res.diagram
    assert d.order.size == d.frequency.size == d.stable.size == d.mode.size
    for i, m in enumerate(res.modes):
        sel = d.mode == i
        assert np.all(d.stable[sel])
        assert np.allclose(np.mean(d.frequency[sel]), m.frequency)


def test_missing_channel_and_bad_arguments_raise():
    y = _record(0, N=2000)
    y[:, 2] = np.nan
    with pytest.raises(EstimationError, match=r"^y: channels"):
        ssi_cov(y, DT)
    with pytest.raises(ShapeError, match=r"^y:"):
        ssi_cov(np.zeros(10), DT)
    with pytest.raises(ShapeError, match=r"^y:"):
        ssi_cov(np.zeros((50, 2)), DT, lags=10)
    with pytest.raises(EstimationError, match=r"^orders:"):
        ssi_cov(_record(0, N=2000), DT, lags=5, orders=[40])
    with pytest.raises(WingromError, match=r"^dt:"):
        ssi_cov(_record(0, N=2000), -1.0)
