"""Sparse descriptor systems, MatrixMarket loading, low-rank ADI and S(omega)B.

References are independent of the code under test: dense NumPy solves of
``C (s E - A)^{-1} B``, SciPy's Bartels-Stewart Lyapunov solver, the exact Lyapunov
residual, and the dense Schur-form ``S(omega)`` of :mod:`wingrom.lti.bands` (itself
checked against quadrature in test_lyapunov).
"""

import gzip

import numpy as np
import pytest
import scipy.io
import scipy.linalg as sla
import scipy.sparse as sp
from benchdata import bench_path, optional_bench_path

import wingrom as wr
from wingrom.errors import ConvergenceError, ConvergenceWarning, FileFormatError, WingromError
from wingrom.lti.bands import band_apply
from wingrom.lti.lowrank import band_factors, lradi
from wingrom.lti.sparse import SparseStateSpace, second_order


def _random_descriptor(n=80, m=2, p=3, seed=0, complex_poles=True):
    """Stable sparse descriptor system: E SPD tridiagonal, A banded with a rotation part."""
    rng = np.random.default_rng(seed)
    E = sp.diags([0.2 * np.ones(n - 1), 2.0 + rng.random(n), 0.2 * np.ones(n - 1)], [-1, 0, 1])
    d = -np.geomspace(0.1, 100.0, n)
    off = np.zeros(n - 1)
    if complex_poles:
        off[::2] = 0.5 * np.abs(d[:-1:2])
    A = sp.diags([-off, d, off], [-1, 0, 1]) + sp.diags([0.01 * rng.random(n - 3)], [3])
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((p, n))
    return SparseStateSpace(A, B, C, E=E)


def test_freqresp_matches_dense_solve():
    g = _random_descriptor(n=200)
    w = np.array([0.0, 1e-2, 1.0, 100.0])
    A, E = g.A.toarray(), g.E.toarray()
    ref = np.stack([g.C @ np.linalg.solve(1j * wk * E - A, g.B) for wk in w], axis=2)
    np.testing.assert_allclose(g.freqresp(w), ref, rtol=1e-10, atol=1e-13 * np.abs(ref).max())


@pytest.mark.parametrize("descriptor", [True, False])
def test_shifted_is_s_e_minus_a_on_the_union_pattern(descriptor):
    """A with a band E lacks (offset 3), E with entries A lacks: ``s E - A`` exactly, as
    SciPy's sparse arithmetic gives it, at complex, real and zero points."""
    g = _random_descriptor(n=60)
    if not descriptor:
        g = SparseStateSpace(g.A, g.B, g.C)
    for s in (2.5j, -0.3 + 7j, 4.0, 0.0):
        ref = (s * g.E_or_identity - g.A).toarray()
        got = g.shifted(s)
        assert sp.isspmatrix_csc(got) and got.has_sorted_indices
        np.testing.assert_array_equal(got.toarray(), ref)
        assert np.iscomplexobj(got.data) == isinstance(s, complex)


def test_poles_near_zero_are_the_rails_slowest():
    g = _random_descriptor(complex_poles=False)
    lam = sla.eigvals(g.A.toarray(), g.E.toarray())
    ref = lam[np.argsort(np.abs(lam))][:3]
    np.testing.assert_allclose(np.sort(g.poles_near(0.0, 3).real), np.sort(ref.real), rtol=1e-8)


def test_bad_matrices_are_named():
    A = sp.diags([-1.0, -2.0, -3.0])
    with pytest.raises(wr.ShapeError, match=r"^A: must be square"):
        SparseStateSpace(sp.random(3, 4, density=0.5), np.ones((3, 1)), np.ones((1, 3)))
    with pytest.raises(wr.ShapeError, match=r"^E: must be 3x3"):
        SparseStateSpace(A, np.ones((3, 1)), np.ones((1, 3)), E=sp.identity(4))
    with pytest.raises(wr.ShapeError, match=r"^E: must be square"):
        SparseStateSpace(A, np.ones((3, 1)), np.ones((1, 3)), E=sp.random(3, 4, density=0.9))
    with pytest.raises(WingromError, match=r"^E: .*singular"):
        SparseStateSpace(A, np.ones((3, 1)), np.ones((1, 3)), E=sp.diags([1.0, 0.0, 1.0]))
    with pytest.raises(WingromError, match=r"^E: .*singular"):  # rank 1, no zero entry
        SparseStateSpace(A, np.ones((3, 1)), np.ones((1, 3)), E=sp.csc_matrix(np.ones((3, 3))))
    with pytest.raises(wr.ShapeError, match=r"^B: must have n=3 rows"):
        SparseStateSpace(A, np.ones((2, 1)), np.ones((1, 3)))
    with pytest.raises(wr.NonFiniteError, match=r"^A: contains NaN"):
        SparseStateSpace(sp.diags([np.nan, -1.0]), np.ones((2, 1)), np.ones((1, 2)))


# ------------------------------------------------------------------ loading
def _write_mtx(folder, stem, mats, gz):
    for k, M in mats.items():
        path = folder / f"{stem}{k}.mtx"
        scipy.io.mmwrite(path, sp.coo_matrix(M))
        if gz:
            with open(path, "rb") as src, gzip.open(f"{path}.gz", "wb") as dst:
                dst.write(src.read())
            path.unlink()


@pytest.mark.parametrize("gz", [False, True])
def test_matrixmarket_folder_and_mapping(tmp_path, gz):
    g = _random_descriptor(n=30)
    mats = {"A": g.A, "B": g.B, "C": g.C, "E": g.E}
    _write_mtx(tmp_path, "toy_", mats, gz)
    ext = ".mtx.gz" if gz else ".mtx"
    for src in (tmp_path, {k: tmp_path / f"toy_{k}{ext}" for k in mats}):
        h = wr.load(src)
        assert isinstance(h, SparseStateSpace) and h.n == 30
        np.testing.assert_allclose(h.freqresp([0.3]), g.freqresp([0.3]), rtol=1e-12)
    with pytest.raises(FileFormatError, match=r"^path: toy_A.* holds a single matrix"):
        wr.load(tmp_path / f"toy_A{ext}")
    with pytest.raises(FileFormatError, match=r"^path: unknown matrix name"):
        wr.load({"A": tmp_path / f"toy_A{ext}", "X": tmp_path / f"toy_B{ext}"})
    _write_mtx(tmp_path, "other_", {"A": g.A}, gz)
    with pytest.raises(FileFormatError, match=r"two files for matrix A"):
        wr.load(tmp_path)


def test_matrixmarket_missing_matrix(tmp_path):
    g = _random_descriptor(n=10)
    _write_mtx(tmp_path, "m", {"A": g.A, "B": g.B}, False)
    with pytest.raises(FileFormatError, match=r"lacks matrix .*C"):
        wr.load(tmp_path)


def test_rail_20209_folder_loads_sparse():
    folder = optional_bench_path("oberwolfach_rail_20209")
    g = wr.load(folder)
    assert (g.n, g.ninputs, g.noutputs) == (20209, 7, 6)
    assert abs(g.A - g.A.T).max() == 0  # symmetric storage expanded
    assert g.nnz < 300_000


def test_second_order_sparse_equals_dense_load():
    sparse = wr.load(bench_path("LF10"), sparse=True)
    dense = wr.load(bench_path("LF10"))
    d = scipy.io.loadmat(bench_path("LF10"))
    direct = second_order(d["M"], d["D"], d["K"], d["B"], d["C"])
    w = np.array([1.0, 30.0, 300.0])
    np.testing.assert_allclose(sparse.freqresp(w), dense.freqresp(w), rtol=1e-8)
    np.testing.assert_allclose(direct.freqresp(w), sparse.freqresp(w), rtol=1e-12)


# ---------------------------------------------------------------- low-rank ADI
def test_lradi_matches_bartels_stewart_with_complex_shifts():
    g = _random_descriptor()
    rc, ro = lradi(g, [g.B, g.C.T], [False, True], tol=1e-13)
    assert rc.converged and ro.converged
    assert np.any(rc.shifts.imag != 0)  # complex pairs taken in real arithmetic
    assert np.isrealobj(rc.Z) and np.isrealobj(ro.Z)
    A, E = g.A.toarray(), g.E.toarray()
    At, Bt = np.linalg.solve(E, A), np.linalg.solve(E, g.B)
    P = sla.solve_continuous_lyapunov(At, -Bt @ Bt.T)  # E^{-1}-form: same P
    Qt = sla.solve_continuous_lyapunov(At.T, -g.C.T @ g.C)  # Q~ = E^T Q_E E
    np.testing.assert_allclose(rc.Z @ rc.Z.T, P, atol=1e-10 * np.abs(P).max())
    QE = ro.Z @ ro.Z.T
    np.testing.assert_allclose(E.T @ QE @ E, Qt, atol=1e-10 * np.abs(Qt).max())
    # the residual the iteration reports is the true one
    R = A @ P @ E.T + E @ P @ A.T + g.B @ g.B.T
    Rz = A @ rc.Z @ rc.Z.T @ E.T + E @ rc.Z @ rc.Z.T @ A.T + g.B @ g.B.T
    assert np.linalg.norm(Rz, 2) / np.linalg.norm(g.B @ g.B.T, 2) <= 1e-12
    assert np.linalg.norm(R, 2) <= 1e-10 * np.linalg.norm(g.B @ g.B.T, 2)


def test_lradi_bad_shifts_and_divergence():
    g = SparseStateSpace(sp.diags([-1.0, -2.0]), np.ones((2, 1)), np.ones((1, 2)))
    with pytest.raises(WingromError, match=r"^shifts: .* open left half-plane"):
        lradi(g, [g.B], [False], shifts=[1.0])
    unstable = SparseStateSpace(sp.diags([1.0, -2.0]), np.ones((2, 1)), np.ones((1, 2)))
    with pytest.raises(WingromError, match=r"^shifts: A \+ p E at the shift p=-1.* singular"):
        lradi(unstable, [unstable.B], [False], shifts=[-1.0])
    growing = SparseStateSpace(sp.diags([0.5, -2.0]), np.ones((2, 1)), np.ones((1, 2)))
    with pytest.raises(ConvergenceError, match=r"^shifts: low-rank ADI made no progress"):
        lradi(growing, [growing.B], [False], shifts=[-1.0], max_iter=30)


def test_lradi_stall_warns_with_residual_and_iterations():
    g = SparseStateSpace(
        sp.diags(-np.geomspace(1.0, 1e4, 200)), np.ones((200, 1)), np.ones((1, 200))
    )
    with pytest.warns(
        ConvergenceWarning, match=r"relative residual \S+ > tol=1e-12 after 4 iterations"
    ):
        (res,) = lradi(g, [g.B], [False], shifts=[-1.0, -100.0], max_iter=4)
    assert not res.converged and 0 < res.residual < 1


# --------------------------------------------------------------- S(omega) B
@pytest.mark.parametrize("bands", [[(0.0, 2.0)], [(0.5, 3.0), (10.0, np.inf)]])
def test_band_factors_match_the_dense_band_matrix(bands):
    g = _random_descriptor(n=120)
    dense = g.to_dense()
    refB, refC = band_apply(dense.schur, bands, dense.B, dense.C.T)
    SB, SC, info = band_factors(g, bands)
    assert info["method"] == "krylov" and info["dim_b"] < g.n
    np.testing.assert_allclose(SB, refB, atol=1e-8 * np.abs(refB).max())
    np.testing.assert_allclose(SC, refC, atol=1e-8 * np.abs(refC).max())


def test_band_factors_symmetric_pencil_matches_the_dense_band_matrix():
    """Symmetric A, SPD E (a heat model): the projected residuals by eigh, not Schur."""
    rng = np.random.default_rng(3)
    n = 100
    E = sp.diags([0.2 * np.ones(n - 1), 2.0 + rng.random(n), 0.2 * np.ones(n - 1)], [-1, 0, 1])
    A = sp.diags([np.ones(n - 1), -np.geomspace(2.1, 300.0, n), np.ones(n - 1)], [-1, 0, 1])
    g = SparseStateSpace(A, rng.standard_normal((n, 2)), rng.standard_normal((2, n)), E=E)
    dense = g.to_dense()
    refB, refC = band_apply(dense.schur, [(0.0, 5.0)], dense.B, dense.C.T)
    SB, SC, info = band_factors(g, [(0.0, 5.0)])
    assert info["method"] == "krylov" and info["dim_b"] < g.n
    np.testing.assert_allclose(SB, refB, atol=1e-8 * np.abs(refB).max())
    np.testing.assert_allclose(SC, refC, atol=1e-8 * np.abs(refC).max())


def test_fixed_shifts_are_used_as_given():
    """The exact poles as shifts: ADI is exact in n steps (no LU reuse of near shifts)."""
    poles = [-1.0, -1.4, -1.96, -2.74]
    g = SparseStateSpace(sp.diags(poles), np.ones((4, 1)), np.ones((1, 4)))
    res = lradi(g, [g.B], [False], shifts=poles)[0]
    assert res.iterations == 4 and res.residual <= 1e-28
    np.testing.assert_array_equal(res.shifts.real, poles)


def test_sparse_wing_equals_the_dense_model():
    """The 40-section wing assembled as a sparse descriptor (M not inverted)."""
    from wingrom.aero import Wing

    w = Wing.paper(n_sections=40)
    g = w.sparse_state_space(25.0, zeta=0.01)
    d = w.state_space(25.0, damping="asjes", zeta=0.01)
    assert g.n == d.n and g.A.nnz < 0.02 * g.n**2
    f = np.array([0.0, 5.0, 30.0, 200.0])
    np.testing.assert_allclose(g.freqresp(f), d.freqresp(f), rtol=1e-7, atol=1e-12)
    # its slowest poles by shift-invert Arnoldi are among the dense model's eigenvalues
    lam = d.poles()
    for p in g.poles_near(1j * 25.0, 4):
        assert np.min(np.abs(lam - p)) <= 1e-8 * abs(p)
    with pytest.raises(WingromError, match=r"^gust: unknown value"):
        w.sparse_state_space(25.0, gust="section")


def test_sparse_lu_pivot_probe_reads_the_pivots_only_when_needed():
    """The probe passes a well-conditioned matrix; a badly scaled diagonal (pivot 1e-17 of
    the largest) fails it, and the pivot test, on the equilibrated matrix, accepts it."""
    import scipy.sparse.linalg as spla

    from wingrom.lti.sparse import _solve_probe_is_benign, sparse_lu

    good = sp.csc_matrix(sp.diags([4.0, 5.0, 6.0]) + sp.eye(3, k=1))
    assert _solve_probe_is_benign(spla.splu(good), good)
    scaled = sp.csc_matrix(sp.diags([1.0, 1e-17, 2.0]))
    assert not _solve_probe_is_benign(spla.splu(scaled), scaled)
    x = sparse_lu(scaled, "x", "M").solve(np.ones(3))
    assert np.array_equal(x, [1.0, 1e17, 0.5])  # a diagonal solve is exact


def test_sparse_lu_refuses_a_matrix_singular_whatever_its_scaling():
    """Rows ``[1, 1]`` and ``[1, 1 + eps]``: a pivot of ``eps`` that no scaling removes."""
    from wingrom.lti.sparse import sparse_lu

    eps = np.finfo(float).eps
    bad = sp.csc_matrix(np.array([[1.0, 1.0, 0.0], [1.0, 1.0 + eps, 0.0], [0.0, 0.0, 1e-30]]))
    with pytest.raises(WingromError, match=r"^x: M is numerically singular \(pivots .* after row"):
        sparse_lu(bad, "x", "M")
