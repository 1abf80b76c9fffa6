"""Gramian factors by quadrature of the resolvent, and the exact cut of decoupled states.

References are independent of the code under test: SciPy's Bartels-Stewart Lyapunov
solver, SLICOT's Hankel singular values (python-control ``hsvd``), Gawronski-Juang's closed form of the band Gramians (``S P + P S^H`` with ``S``
by ``logm``), LAPACK's eigenvalues of the pencil, and dense solves of the transfer
function.
"""

import control
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from wingrom.errors import ConvergenceWarning, WingromError
from wingrom.lti.quadrature import axis_gramians, band_gramians, spectrum_bounds
from wingrom.lti.sparse import SparseStateSpace, coupled_part


def _random_descriptor(n=60, m=2, p=3, seed=0):
    """Stable sparse descriptor system: E SPD tridiagonal, A banded with rotations."""
    rng = np.random.default_rng(seed)
    E = sp.diags([0.2 * np.ones(n - 1), 2.0 + rng.random(n), 0.2 * np.ones(n - 1)], [-1, 0, 1])
    d = -np.geomspace(0.1, 100.0, n)
    off = np.zeros(n - 1)
    off[::2] = 0.5 * np.abs(d[:-1:2])
    A = sp.diags([-off, d, off], [-1, 0, 1]) + sp.diags([0.01 * rng.random(n - 3)], [3])
    return SparseStateSpace(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), E=E)


def _lyapunov(g):
    """``P`` and ``Q~ = E^T Q_E E`` of ``(E^{-1} A, E^{-1} B, C)`` by Bartels-Stewart."""
    A, E = g.A.toarray(), g.E.toarray()
    At, Bt = np.linalg.solve(E, A), np.linalg.solve(E, g.B)
    P = sla.solve_continuous_lyapunov(At, -Bt @ Bt.T)
    Q = sla.solve_continuous_lyapunov(At.T, -g.C.T @ g.C)
    return At, P, Q, E


def test_axis_gramians_solve_the_lyapunov_equations():
    g = _random_descriptor()
    (rc, ro), info = axis_gramians(g, tol=1e-11)
    assert rc.converged and ro.converged and info["nodes"] < 6000
    _, P, Q, E = _lyapunov(g)
    np.testing.assert_allclose(rc.Z @ rc.Z.T, P, atol=1e-9 * np.abs(P).max())
    QE = ro.Z @ ro.Z.T  # the convention of lradi: Zo^T E Zc gives the HSVs
    np.testing.assert_allclose(E.T @ QE @ E, Q, atol=1e-9 * np.abs(Q).max())
    At = np.linalg.solve(E, g.A.toarray())
    hsv = control.hsvd(control.ss(At, np.linalg.solve(E, g.B), g.C, 0))  # SLICOT AB13AD
    s = np.linalg.svd(ro.Z.T @ (g.E @ rc.Z), compute_uv=False)
    k = int(np.sum(hsv > 1e-6 * hsv[0]))
    # perturbations of the Gramians move every HSV by about the same absolute amount
    # (relative to sigma_1): SLICOT's and sqrt(eig(P Q))'s differ by 2e-11 sigma_1 here
    np.testing.assert_allclose(s[:k], hsv[:k].real, rtol=0, atol=1e-8 * hsv[0].real)


def _row_scaled_descriptor():
    """``E x' = A x + B u`` with ``E, A`` diagonal and equation 0 multiplied by ``1e-16``.

    The pencil's raw pivots are 16 decades apart at every ``nu``, as in a fine wing's
    ``j nu E - A`` in the quadrature's tail; the scaling changes no Gramian.
    """
    s = np.array([1e-16, 1.0, 1.0])
    e, a, b = s, s * np.array([-1.0, -10.0, -1e3]), s
    g = SparseStateSpace(sp.diags(a), b[:, None], np.ones((1, 3)), E=sp.diags(e))
    # A X E^T + E X A^T + b b^T = 0 entrywise for diagonal E and A
    return g, -np.outer(b, b) / (np.outer(a, e) + np.outer(e, a))


def test_axis_gramians_of_a_badly_scaled_descriptor_system():
    g, X = _row_scaled_descriptor()
    (rc, _), _ = axis_gramians(g)
    assert np.allclose(rc.Z @ rc.Z.T, X, rtol=1e-9, atol=1e-12 * np.abs(X).max())


def test_axis_gramians_take_any_right_hand_side():
    """``A X E^T + E X A^T + F F^T = 0`` checked by its own residual."""
    g = _random_descriptor(n=40, seed=3)
    F = np.random.default_rng(1).standard_normal((g.n, 3))
    (r,), _ = axis_gramians(g, [F], [False], tol=1e-11)
    A, E = g.A.toarray(), g.E.toarray()
    X = r.Z @ r.Z.T
    R = A @ X @ E.T + E @ X @ A.T + F @ F.T
    assert np.linalg.norm(R, 2) <= 1e-8 * np.linalg.norm(F @ F.T, 2)


def test_spectrum_bounds_are_the_extreme_moduli():
    g = _random_descriptor()
    lam = np.abs(sla.eigvals(g.A.toarray(), g.E.toarray()))
    lo, hi = spectrum_bounds(g)
    assert lo == pytest.approx(lam.min(), rel=1e-2) and hi == pytest.approx(lam.max(), rel=1e-2)
    singular = SparseStateSpace(sp.diags([0.0, -1.0, -2.0, -3.0]), np.ones((4, 1)), np.ones((1, 4)))
    with pytest.raises(WingromError, match=r"^sys.A: A \(a pole at the origin\) is"):
        spectrum_bounds(singular)


def test_axis_gramians_bad_input():
    g = _random_descriptor(n=20)
    zero = SparseStateSpace(g.A, np.zeros((g.n, 1)), g.C, E=g.E)
    with pytest.raises(WingromError, match=r"^sys.B: the Gramian is zero"):
        axis_gramians(zero)
    with pytest.raises(WingromError, match=r"^trans: give one flag per right-hand side"):
        axis_gramians(g, [g.B], [False, True])
    with pytest.raises(WingromError, match=r"^max_nodes: the \d+ start panels alone take"):
        axis_gramians(g, max_nodes=100)
    with pytest.warns(ConvergenceWarning, match=r"relative error estimate \S+ > tol=1e-17"):
        axis_gramians(g, tol=1e-17, max_nodes=700)


@pytest.mark.parametrize("bands", [[(0.0, 2.0)], [(0.5, 3.0), (10.0, 40.0)]])
def test_band_gramians_match_the_closed_form(bands):
    """Quadrature factors vs Gawronski-Juang's P_W = S P + P S^H, S = (j/2pi) log(...)."""
    g = _random_descriptor()
    rc, ro, info = band_gramians(g, bands, tol=1e-12)
    assert rc.converged and ro.converged and info["nodes"] < 2000
    At, P, Q, E = _lyapunov(g)
    I = np.eye(g.n)
    S = np.zeros_like(I, dtype=complex)
    for w1, w2 in bands:  # S(w2) - S(w1), S(w) = (j / 2 pi) logm((A + j w)(A - j w)^{-1})
        for w, sign in ((w2, 1.0), (w1, -1.0)):
            if w > 0:
                L = sla.logm((At + 1j * w * I) @ np.linalg.inv(At - 1j * w * I))
                S += sign * (1j / (2 * np.pi)) * L
    PW = (S @ P + P @ S.conj().T).real
    QW = (S.conj().T @ Q + Q @ S).real
    np.testing.assert_allclose(rc.Z @ rc.Z.T, PW, atol=1e-9 * np.abs(PW).max())
    QE = ro.Z @ ro.Z.T  # Q~ = E^T Q_E E, as for lradi
    np.testing.assert_allclose(E.T @ QE @ E, QW, atol=1e-9 * np.abs(QW).max())


def test_band_gramians_bad_input():
    g = _random_descriptor(n=20)
    with pytest.raises(WingromError, match=r"^band: the quadrature Gramians need finite"):
        band_gramians(g, [(1.0, np.inf)])
    zero = SparseStateSpace(g.A, np.zeros((g.n, 1)), g.C, E=g.E)
    with pytest.raises(WingromError, match=r"^sys.B: the Gramian is zero"):
        band_gramians(zero, [(0.0, 1.0)])
    with pytest.warns(ConvergenceWarning, match=r"relative error estimate \S+ > tol=1e-14"):
        band_gramians(g, [(0.0, 50.0)], tol=1e-14, max_nodes=200)


def test_coupled_part_is_exact():
    """Three blocks: driven and seen, driven only, seen only; only the first is kept."""
    blocks = [_random_descriptor(n=k, m=1, p=1, seed=k) for k in (12, 8, 6)]
    A = sp.block_diag([b.A for b in blocks], format="csc")
    E = sp.block_diag([b.E for b in blocks], format="csc")
    B = np.vstack([blocks[0].B, blocks[1].B, np.zeros((6, 1))])
    C = np.hstack([blocks[0].C, np.zeros((1, 8)), blocks[2].C])
    perm = np.random.default_rng(0).permutation(26)  # the components need not be contiguous
    g = SparseStateSpace(A[perm][:, perm], B[perm], C[:, perm], E=E[perm][:, perm])
    part, index = coupled_part(g)
    assert part.n == 12 and np.array_equal(np.sort(perm[index]), np.arange(12))
    w = np.array([0.0, 0.3, 7.0, 90.0])
    Ad, Ed = g.A.toarray(), g.E.toarray()
    ref = np.array([(g.C @ np.linalg.solve(1j * x * Ed - Ad, g.B))[0, 0] for x in w])
    np.testing.assert_allclose(part.freqresp(w)[0, 0], ref, rtol=1e-12)


def test_coupled_part_of_the_wing_drops_in_plane_bending_and_extension():
    from wingrom.aero import Wing

    g = Wing.paper(n_sections=10).sparse_state_space(40.0, gust="uniform")
    part, _ = coupled_part(g)
    assert (g.n, part.n) == (140, 80)  # 6 DOF x 2 + 2 lag -> 3 DOF x 2 + 2 lag per section
    w = np.linspace(0.0, 900.0, 7)
    np.testing.assert_allclose(part.freqresp(w), g.freqresp(w), rtol=1e-12, atol=0)
