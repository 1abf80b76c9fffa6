"""Step 2 of the two-step method against systems whose eigenvalues are known exactly."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from wingrom.errors import EstimationError, ShapeError
from wingrom.estimation.identification import instrumental_modes, modal_parameters

DT = 1 / 200
FREQ, ZETA = (19.0, 40.0), (0.08, 0.03)


def _Ad() -> np.ndarray:
    A = np.zeros((4, 4))
    for i, (f, z) in enumerate(zip(FREQ, ZETA, strict=True)):
        w = 2 * np.pi * f
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[0.0, 1.0], [-w * w, -2 * z * w]]
    return sla.expm(A * DT)


def _states(seed: int, N: int = 6000, error: float = 0.3) -> np.ndarray:
    """States of the exact discrete system, each seen with an independent error."""
    rng = np.random.default_rng(seed)
    Ad = _Ad()
    x = np.zeros((N, 4))
    for k in range(N - 1):
        x[k + 1] = Ad @ x[k] + rng.standard_normal(4) * [0.0, 1.0, 0.0, 1.0]
    return x + error * x.std(axis=0) * rng.standard_normal(x.shape)


def _near(m, f):
    i = int(np.argmin(np.abs(m.frequency - f)))
    return m.frequency[i], m.damping[i], m.damping_std[i]


def test_exact_states_give_the_exact_modes():
    x = np.zeros((400, 4))
    x[0] = [1.0, 0.0, 1.0, 0.0]
    for k in range(399):
        x[k + 1] = _Ad() @ x[k]
    m = instrumental_modes(x, DT, blocks=4)
    assert np.allclose(m.frequency, FREQ) and np.allclose(m.damping, ZETA)
    assert np.allclose(modal_parameters(_Ad(), DT).damping, ZETA)


def test_states_with_errors_least_squares_biased_instrument_not():
    """With an error in the regressor, least squares is off, the instrument is not."""
    ls_err, iv_err, covered = [], [], 0
    for seed in range(10):
        x = _states(seed)
        theta = np.linalg.lstsq(x[:-1], x[1:], rcond=None)[0].T  # batch least squares
        ls_err.append(_near(modal_parameters(theta, DT), 19.0)[1] - 0.08)
        f, z, sd = _near(instrumental_modes(x, DT), 19.0)
        assert abs(f / 19.0 - 1) < 0.02
        iv_err.append(z - 0.08)
        covered += abs(z - 0.08) <= 2.2 * sd  # t(11) 97.5 % quantile
    assert abs(np.mean(ls_err)) > 0.02  # least squares: the errors-in-variables bias
    assert abs(np.mean(iv_err)) < 0.005, iv_err
    assert np.sum(np.abs(iv_err) <= 0.015) >= 8, iv_err
    assert covered >= 8, covered


def test_bad_records_raise():
    with pytest.raises(ShapeError, match=r"^x:"):
        instrumental_modes(np.ones((20, 4)), DT)
    with pytest.raises(EstimationError, match=r"^x:"):
        instrumental_modes(np.zeros((400, 2)), DT)
