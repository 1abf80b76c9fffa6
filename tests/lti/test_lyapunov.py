"""Cholesky-factor Lyapunov solves and the Gawronski-Juang S(omega) (paper eqs 7-9)."""

import numpy as np
import pytest
import scipy.linalg as sla
from benchdata import SLICOT, read_slicot_dat, read_slicot_res
from scipy.integrate import quad_vec

import wingrom as wr
from wingrom.lti import band_apply, band_integral, lyap_chol, parse_bands
from wingrom.reduction.gramians import split_rhs


def _random_stable(n, m, p, seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.3) * np.eye(n)
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n))


def _sb03od_reference(T, Q, B):
    """SLICOT SB03OD for ``A = Q T Q^T`` (Schur form given): upper-triangular ``U``, ``U U^T = P``."""
    import slycot

    n, m = B.shape
    work = np.zeros((n, max(n, m)), order="F")
    work[:, :m] = B
    U, scale, _ = slycot.sb03od(
        n, m, np.array(T, order="F"), np.array(Q, order="F"), work, "C", fact="F", trans="T"
    )
    return np.triu(U[:n, :n]) / scale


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


def _modal(n, seed, decades=4.0):
    rng = np.random.default_rng(seed)
    k = n // 2
    wn = 10.0 ** rng.uniform(0, decades, k)
    z = rng.uniform(0.005, 0.05, k)
    A = np.zeros((n, n))
    for i in range(k):
        s_, wd = -z[i] * wn[i], wn[i] * np.sqrt(1 - z[i] ** 2)
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[s_, wd], [-wd, s_]]
    if n % 2:  # one real pole shifts the 2x2 blocks so that some straddle a block seam
        A[-1, -1] = -5.0
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    return Q @ A @ Q.T, Q @ rng.standard_normal((n, 2))


@pytest.mark.parametrize("n, seed", [(300, 0), (257, 1)])
def test_blocked_hammarling_matches_sb03od(n, seed):
    """The block recursion (several blocks, 2x2 blocks at the seams) against SLICOT SB03OD."""

    from wingrom.lti.lyapunov import _BLOCK

    A, B = _modal(n, seed)
    sf = wr.SchurForm.of(A)
    assert n > 2 * _BLOCK
    seams = [n - k * _BLOCK for k in range(1, n // _BLOCK + 1)]
    if n % 2:
        assert any(sf.T[lo, lo - 1] != 0 for lo in seams if lo > 0)  # the seam moves
    R = lyap_chol(sf, B)
    # SLICOT on the same (scaled) Schur form, the reference the blocking must reproduce
    Rref = sf.d[:, None] * _sb03od_reference(sf.T, sf.U, B / sf.d[:, None])
    s, sref = np.linalg.svd(R, compute_uv=False), np.linalg.svd(Rref, compute_uv=False)
    keep = sref > 1e-7 * sref[0]
    assert np.allclose(s[keep], sref[keep], rtol=1e-9)
    P = R @ R.T  # backward error of the computed solution
    res = np.linalg.norm(A @ P + P @ A.T + B @ B.T)
    assert res <= 1e-12 * (2 * np.linalg.norm(A) * np.linalg.norm(P) + np.linalg.norm(B) ** 2)


def test_blocked_hammarling_falls_back_on_rank_deficient_gramians(monkeypatch):
    """A one-input chain has a numerically low-rank Gramian: the blocks stop, SB03OD finishes."""
    import wingrom.lti.lyapunov as lyap

    sizes = []
    inner = lyap._sb03od_schur
    monkeypatch.setattr(lyap, "_sb03od_schur", lambda T, B: sizes.append(T.shape[0]) or inner(T, B))
    n = 200
    A = -np.eye(n) + np.diag(np.full(n - 1, 0.5), 1)
    B = np.zeros((n, 1))
    B[-1] = 1.0
    sf = wr.SchurForm.of(A)
    R = lyap_chol(sf, B)
    P = R @ R.T
    assert np.linalg.norm(A @ P + P @ A.T + B @ B.T) <= 1e-12 * np.linalg.norm(B) ** 2
    assert np.all(np.isfinite(R))
    assert sizes == [lyap._BLOCK, n]  # first block ill-conditioned -> whole problem to SB03OD


@pytest.mark.parametrize("damping", ["modal", "asjes"])
def test_blocked_hammarling_keeps_graded_singular_blocks_of_the_wing(damping, monkeypatch):
    """The wing's tip-heave observability factor: blocks singular to working precision.

    Their TRCON estimate is ~4e-18, but W and N pass the identity check, so the blocks
    stay (no full-size SB03OD call) and the factor equals SLICOT SB03OD's on the whole
    equation: same Gramian to 1e-12, same significant singular values to 1e-9.
    """

    import wingrom.lti.lyapunov as lyap
    from wingrom import aero

    sys = aero.Wing.paper().state_space(30.0, damping=damping, outputs=["tip_heave"])
    sys = sys.equilibrated
    st = sys.schur.transposed
    Cs = st.U.T @ (sys.C.T / st.d[:, None])
    n = st.n
    lo = n - lyap._BLOCK
    first = lyap._sb03od_schur(st.T[lo:, lo:], Cs[lo:])
    rcond = sla.lapack.dtrcon(first, norm="1", uplo="U", diag="N")[0]
    assert rcond < 1.0 / lyap._COND_MAX  # the old gate sent all of it to SB03OD
    sizes = []
    inner = lyap._sb03od_schur
    monkeypatch.setattr(lyap, "_sb03od_schur", lambda T, B: sizes.append(T.shape[0]) or inner(T, B))
    R = lyap._hammarling_blocked(st.T, Cs)
    assert max(sizes) <= lyap._BLOCK + 1
    Rref = _sb03od_reference(st.T, np.eye(n), Cs)
    Q, Qref = R @ R.T, Rref @ Rref.T
    assert np.linalg.norm(Q - Qref) <= 1e-12 * np.linalg.norm(Qref)
    s, sref = np.linalg.svd(R, compute_uv=False), np.linalg.svd(Rref, compute_uv=False)
    keep = sref > 1e-7 * sref[0]
    assert keep.sum() > 40
    assert np.allclose(s[keep], sref[keep], rtol=1e-9)
    res = np.linalg.norm(st.T @ Q + Q @ st.T.T + Cs @ Cs.T)
    assert res <= 1e-12 * (2 * np.linalg.norm(st.T) * np.linalg.norm(Q) + np.linalg.norm(Cs) ** 2)


@pytest.mark.parametrize(
    "speed, damping, outputs",
    [
        (5.0, "asjes", ["tip_pitch"]),
        (30.0, "modal", ["tip_heave", "tip_pitch"]),
        (60.0, "asjes", ["tip_pitch"]),
    ],
)
def test_identity_checked_blocks_give_the_sb03od_hsvs_across_wing_configurations(
    speed, damping, outputs, monkeypatch
):
    """Other speeds and outputs of the wing: the kept blocks change nothing that matters.

    Reference: the same Balancer with the identity check off, i.e. SLICOT SB03OD on the
    whole observability equation. At these configurations the HSVs near 1e-7 sigma_1
    are only defined to ~1e-6 relative (AB09AD with and without scaling and wingrom with
    and without equilibration spread that much), so the routes must agree far inside it.
    """
    import wingrom.lti.lyapunov as lyap
    from wingrom import aero

    sys = aero.Wing.paper().state_space(speed, damping=damping, outputs=outputs)
    fresh = lambda: wr.StateSpace(sys.A, sys.B, sys.C, sys.D)  # noqa: E731 - no shared cache
    h = wr.Balancer(fresh(), "bt").hsv
    monkeypatch.setattr(lyap, "_IDENTITY_MAX", 0.0)
    ref = wr.Balancer(fresh(), "bt").hsv
    sig = ref > 1e-7 * ref[0]
    assert not np.array_equal(h, ref)  # the blocks did take the other route
    np.testing.assert_allclose(h[sig], ref[sig], rtol=5e-8)
    np.testing.assert_allclose(h, ref, rtol=0, atol=1e-9 * ref[0])


def test_complex_schur_form_matches_scipy_rsf2csf():
    rng = np.random.default_rng(4)
    A = rng.standard_normal((60, 60))
    sf = wr.SchurForm.of(A)
    Tc, Z = sf.complex_form
    Tr, _ = sla.rsf2csf(sf.T, sf.U)
    assert np.all(np.tril(Tc, -1) == 0)
    assert np.linalg.norm(Z.conj().T @ Z - np.eye(60)) < 1e-13
    Ab = sf.U @ sf.T @ sf.U.T  # the balanced matrix the form describes
    assert np.linalg.norm(Z @ Tc @ Z.conj().T - Ab) < 1e-13 * np.linalg.norm(Ab)
    # same eigenvalues on the diagonal, in the same positions as SciPy's
    assert np.allclose(np.diag(Tc), np.diag(Tr), atol=1e-12)


def test_thin_logarithm_matches_scipy_logm_on_the_wing():
    """The thin-block Pade step reproduces log(j w I - T) B of SciPy's logm (13-fold lags)."""
    from wingrom import aero
    from wingrom.lti.bands import _log_apply

    sys = aero.Wing.paper().state_space(20.0, outputs=["tip_heave"]).equilibrated
    sf = sys.schur
    Tc, Z = sf.complex_form
    M = 1j * 2 * np.pi * 150 * np.eye(sf.n) - Tc
    X = Z.conj().T @ (sys.B / sf.d[:, None])
    Y = Z.T @ (sys.C.T * sf.d[:, None])
    L = sla.logm(M)
    ax, ay = _log_apply(M, X, Y)
    assert np.linalg.norm(ax - L @ X) <= 1e-12 * np.linalg.norm(L @ X)
    assert np.linalg.norm(ay - L.T @ Y) <= 1e-12 * np.linalg.norm(L.T @ Y)


@pytest.mark.parametrize("damping", ["modal", "asjes"])
def test_eigenbasis_route_matches_scipy_logm_on_the_wing(damping):
    """S(w) B and S(w)^T C^T through the eigenvectors agree with SciPy's logm (eq 7)."""
    from wingrom import aero

    sys = aero.Wing.paper().state_space(20.0, damping=damping, outputs=["tip_heave"])
    sf = sys.equilibrated.schur
    assert sf.eigenbasis[2] <= wr.lti.bands._EIG_COND_MAX  # the wing takes this route
    Tc, Z = sf.complex_form
    B, C = sys.equilibrated.B, sys.equilibrated.C
    bands = [(2 * np.pi * 5, 2 * np.pi * 150)]
    SB, SC = band_apply(sf, bands, B, C.T, method="eig")
    # reference: SciPy's logm of the triangular factor j w I - Tc per edge (accurate there;
    # on the full, unscaled j w I - A it warns and is only good to ~1e-9 for this wing)
    L = sum(
        sign * sla.logm(1j * w * np.eye(sf.n) - Tc)
        for w, sign in ((bands[0][1], 1.0), (bands[0][0], -1.0))
    )
    S = sf.d[:, None] * (Z @ L @ Z.conj().T).imag / np.pi / sf.d[None, :]
    assert np.linalg.norm(SB - S @ B) <= 1e-12 * np.linalg.norm(S @ B)
    assert np.linalg.norm(SC - S.T @ C.T) <= 1e-12 * np.linalg.norm(S.T @ C.T)


def test_defective_cluster_takes_the_logarithm_route():
    """Coupled repeated eigenvalues (Jordan-like): the eigenvector basis is refused."""
    rng = np.random.default_rng(1)
    A = np.kron(np.eye(13), np.diag([-0.3, -2.0])) + np.triu(0.2 * rng.standard_normal((26, 26)), 1)
    sf = wr.SchurForm.of(A)
    assert not sf.eigenbasis[2] <= wr.lti.bands._EIG_COND_MAX
    B = rng.standard_normal((26, 2))
    auto = band_apply(sf, [(0.0, 1.5)], B, B)
    logm = band_apply(sf, [(0.0, 1.5)], B, B, method="logm")
    np.testing.assert_array_equal(auto[0], logm[0])
    ref = _quad_S(A, 1.5) @ B
    assert np.linalg.norm(auto[0] - ref) <= 1e-9 * np.linalg.norm(ref)


def test_band_apply_rejects_unknown_route():
    sf = wr.SchurForm.of(np.array([[-1.0]]))
    with pytest.raises(wr.errors.MethodError, match="method"):
        band_apply(sf, [(0.0, 1.0)], np.ones((1, 1)), np.ones((1, 1)), method="pade")


def test_lyap_chol_redoes_a_blocked_factor_that_fails_its_residual(monkeypatch):
    """A wrong blocked factor (forced: 1e200 I) is replaced by SB03OD's; checked by SciPy."""
    from wingrom.lti import lyapunov

    monkeypatch.setattr(lyapunov, "_hammarling_blocked", lambda T, B: 1e200 * np.eye(len(T)))
    A = np.array([[-1.0, 3.0, 0.0], [0.0, -2.0, 1.0], [0.5, 0.0, -4.0]])
    B = np.array([[1.0], [0.0], [2.0]])
    R = lyap_chol(wr.StateSpace(A, B, np.ones((1, 3))).schur, B)
    X = sla.solve_continuous_lyapunov(A, -B @ B.T)
    np.testing.assert_allclose(R @ R.T, X, rtol=1e-10, atol=1e-12 * np.abs(X).max())


def test_probe_residual_is_small_for_a_correct_factor():
    from wingrom.lti.lyapunov import _probe_residual

    T = np.triu(np.random.default_rng(3).standard_normal((30, 30))) - 5 * np.eye(30)
    B = np.random.default_rng(4).standard_normal((30, 30))  # X definite
    X = sla.solve_continuous_lyapunov(T, -B @ B.T)  # SciPy's Bartels-Stewart
    U = sla.cholesky(0.5 * (X + X.T), lower=True)
    assert _probe_residual(T, U, B) < 1e-10
    assert _probe_residual(T, 1e3 * U, B) > 1.0
