"""Cholesky-factor Lyapunov solves and the Gawronski-Juang S(omega) (paper eqs 7-9)."""

import numpy as np
import pytest
import scipy.linalg as sla
from conftest import SLICOT, read_slicot_dat, read_slicot_res
from scipy.integrate import quad_vec

import wingrom as wr
from wingrom.lyapunov import band_apply, band_integral, lyap_chol, parse_bands, split_rhs


def _random_stable(n, m, p, seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.3) * np.eye(n)
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n))


def test_sb03od_example_reproduced():
    header, nums = read_slicot_dat("SB03OD", 5)
    n, m = int(header[0]), int(header[1])
    A = nums[: n * n].reshape(n, n)
    B = nums[n * n : n * n + m * n].reshape(m, n)
    # SB03OD example: A^T X + X A = -B^T B (TRANS='N') is our observability form
    R = lyap_chol(wr.SchurForm.of(A), B, observability=True)
    expected = read_slicot_res("SB03OD")["The solution matrix X = op(U)'*op(U) is"]
    np.testing.assert_allclose(R @ R.T, expected, atol=5e-4)
    assert SLICOT.is_dir()


@pytest.mark.parametrize("seed", range(3))
def test_lyap_chol_solves_both_equations(seed):
    A, B, C = _random_stable(25, 3, 2, seed)
    sf = wr.SchurForm.of(A)
    R = lyap_chol(sf, B)
    P = R @ R.T
    L = lyap_chol(sf, C, observability=True)
    Q = L @ L.T
    np.testing.assert_allclose(P, sla.solve_continuous_lyapunov(A, -B @ B.T), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(
        Q, sla.solve_continuous_lyapunov(A.T, -C.T @ C), rtol=1e-9, atol=1e-12
    )


def test_lyap_chol_rejects_unstable():
    with pytest.raises(wr.UnstableSystemError, match="eigenvalue"):
        lyap_chol(wr.SchurForm.of(np.diag([-1.0, 0.5])), np.ones((2, 1)))


def _quad_S(A, w):
    n = A.shape[0]
    val, _ = quad_vec(
        lambda v: np.linalg.inv(1j * v * np.eye(n) - A).real, -w, w, epsabs=1e-14, epsrel=1e-13
    )
    return val / (2 * np.pi)


def test_band_integral_matches_quadrature_with_repeated_eigenvalues():
    # 13 copies of two lag eigenvalues, as in a wing's Wagner states, plus coupling
    rng = np.random.default_rng(1)
    A = np.kron(np.eye(13), np.diag([-0.3, -2.0])) + np.triu(0.2 * rng.standard_normal((26, 26)), 1)
    S = band_integral(wr.SchurForm.of(A), [(0.0, 1.5)])
    ref = _quad_S(A, 1.5)
    assert np.linalg.norm(S - ref) <= 1e-9 * np.linalg.norm(ref)


def test_band_integral_limits():
    A, _, _ = _random_stable(8, 1, 1, 5)
    sf = wr.SchurForm.of(A)
    np.testing.assert_allclose(band_integral(sf, [(0.0, np.inf)]), 0.5 * np.eye(8), atol=1e-14)
    # a scalar pole -a: S(w) = atan(w / a) / pi (closed form)
    s = band_integral(wr.SchurForm.of(np.array([[-3.0]])), [(0.0, 2.0)])
    assert s[0, 0] == pytest.approx(np.arctan(2.0 / 3.0) / np.pi, rel=1e-14)


def _quad_gramian(A, B, bands):
    n = A.shape[0]

    def f(w):
        X = np.linalg.solve(1j * w * np.eye(n) - A, B)
        return (X @ X.conj().T).real

    P = np.zeros((n, n))
    for lo, hi in bands:
        val, _ = quad_vec(f, lo, hi, epsabs=1e-15, epsrel=1e-12, limit=500)
        P += val
    return P / np.pi


@pytest.mark.parametrize(
    "bands", [[(0.0, 2.0)], [(0.5, 3.0)], [(0.0, 0.7), (2.0, 5.0)], [(1.0, 2.0), (4.0, np.inf)]]
)
def test_frequency_limited_gramian_matches_quadrature(bands):
    """Eqs 8-9 (through the factored split of their right-hand side) vs a direct integral."""
    A, B, C = _random_stable(12, 2, 2, 11)
    sf = wr.SchurForm.of(A)
    S = band_integral(sf, bands)
    Pp, Pn = split_rhs(S @ B, B)
    Rp, Rn = lyap_chol(sf, Pp), lyap_chol(sf, Pn)
    P_fl = Rp @ Rp.T - Rn @ Rn.T
    ref = _quad_gramian(A, B, bands)
    assert np.linalg.norm(P_fl - ref) <= 1e-7 * np.linalg.norm(ref)
    # observability Gramian through the transposed system
    So = band_integral(wr.SchurForm.of(A.T), bands)
    ref_o = _quad_gramian(A.T, C.T, bands)
    Qp, Qn = split_rhs(S.T @ C.T, C.T)
    Lp, Ln = lyap_chol(sf, Qp.T, observability=True), lyap_chol(sf, Qn.T, observability=True)
    assert np.linalg.norm(Lp @ Lp.T - Ln @ Ln.T - ref_o) <= 1e-7 * np.linalg.norm(ref_o)
    np.testing.assert_allclose(So, S.T, atol=1e-12)


def test_band_apply_equals_full_matrix_product():
    A, B, C = _random_stable(15, 2, 3, 7)
    A = np.diag(10.0 ** np.linspace(0, 4, 15)) @ A  # badly scaled rows exercise the gebal scaling
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(15)
    sf = wr.SchurForm.of(A)
    bands = [(0.0, 3.0), (10.0, np.inf)]
    S = band_integral(sf, bands)
    SB, SC = band_apply(sf, bands, B, C.T)
    np.testing.assert_allclose(SB, S @ B, rtol=1e-10, atol=1e-12 * np.abs(S @ B).max())
    ref = S.T @ C.T
    np.testing.assert_allclose(SC, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())


def test_split_rhs_reconstructs_indefinite_matrix():
    rng = np.random.default_rng(3)
    F, G = rng.standard_normal((9, 2)), rng.standard_normal((9, 2))
    P, N = split_rhs(F, G)
    np.testing.assert_allclose(P @ P.T - N @ N.T, F @ G.T + G @ F.T, atol=1e-12)
    assert P.shape[1] == 2 and N.shape[1] == 2  # F G^T + G F^T has inertia (m, m)


@pytest.mark.parametrize(
    "band, match",
    [
        ((3.0, 1.0), "inverted"),
        ((1.0, 1.0), "empty"),
        ((-1.0, 2.0), "negative"),
        ((np.nan, 2.0), "numbers"),
        ([(0.0, 2.0), (1.0, 3.0)], "overlap"),
        ((1.0,), "pair"),
        (None, "required"),
    ],
)
def test_parse_bands_errors(band, match):
    with pytest.raises(wr.BandError, match="band") as exc:
        parse_bands(band)
    assert match in str(exc.value)
