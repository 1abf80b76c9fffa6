"""Gramians through Cholesky factors, on one Schur factorisation of ``A``.

Everything here works from a single real Schur form ``A = U T U^T``
(:class:`SchurForm`), computed once per system:

* :func:`lyap_chol` solves the stable Lyapunov equations for Cholesky factors with
  Hammarling's method in block form on the shared Schur form (SLICOT ``SB03OD`` on the
  diagonal blocks, LAPACK ``TRSYL`` and matrix products between them). Gramians are
  never formed and then square-rooted.
* :func:`band_integral` evaluates the Gawronski-Juang matrix
  ``S(omega) = (1/2pi) int_{-omega}^{omega} (j nu I - A)^{-1} d nu`` (paper eq 7)
  for one band or a union of bands, as ``S = (1/pi) Im log(j omega I - A)``.
  The logarithm is taken of the *triangular* complex Schur factor by the
  inverse scaling-and-squaring algorithm of Al-Mohy and Higham (2012), which,
  unlike a Parlett recurrence, is unaffected by the repeated eigenvalues of a
  wing's aerodynamic lag states.
* :func:`band_apply` applies it to ``B`` and ``C^T`` without forming it. When the
  eigenvectors of the triangular factor are well conditioned (LAPACK TRCON estimate
  of the column-normalised basis at most ``_EIG_COND_MAX``) it uses
  ``log(j w I - T) = V diag(log(j w - lambda)) V^{-1}``, one basis for every band edge
  (10-14x faster than the logarithm on the wing and the shared benchmarks, same result
  to 5e-14); otherwise square roots of the triangular factor as in Al-Mohy and Higham,
  then the Pade step by partial fractions on the thin blocks only. Near-defective
  matrices (a Jordan-like cluster, where eigenvectors say nothing) always take the
  logarithm.
* :func:`split_rhs` splits the indefinite right-hand side
  ``S B B^T + B B^T S^T`` (paper eq 8 in Lyapunov form) into
  ``B+ B+^T - B- B-^T`` from a QR factorisation of ``[B, S B]`` and a
  ``2m x 2m`` symmetric eigenproblem (Gugercin and Antoulas 2004, Sec. 5).

References
----------
Higham, N. J. (2002) Accuracy and Stability of Numerical Algorithms, 2nd ed. SIAM.
Hammarling, S. J. (1982) Numerical solution of the stable, non-negative definite
Lyapunov equation. IMA J. Numer. Anal. 2, 303-323.
Kressner, D. (2008) Block variants of Hammarling's method for solving Lyapunov
equations. ACM Trans. Math. Softw. 34(1), 1-15.
Gawronski, W. and Juang, J.-N. (1990) Model reduction in limited time and
frequency intervals. Int. J. Systems Sci. 21(2), 349-376.
Gugercin, S. and Antoulas, A. C. (2004) A survey of model reduction by balanced
truncation and some new results. Int. J. Control 77(8), 748-766.
Al-Mohy, A. H. and Higham, N. J. (2012) Improved inverse scaling and squaring
algorithms for the matrix logarithm. SIAM J. Sci. Comput. 34(4), C153-C169.
Higham, N. J. (2008) Functions of Matrices: Theory and Computation. SIAM (Sec. 4.5,
diagonalisation and its conditioning; Ch. 11, the logarithm).
Kenney, C. and Laub, A. J. (1989) Pade error estimates for the logarithm of a matrix.
Int. J. Control 50(3), 707-730.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla
import slycot

from .errors import BandError, MethodError, NonFiniteError, UnstableSystemError

try:  # the algorithm behind scipy.linalg.logm, without its expm-based error estimate
    from scipy.linalg._matfuncs_inv_ssq import _logm as _logm_impl
except ImportError:  # pragma: no cover - future SciPy layouts

    def _logm_impl(a: np.ndarray) -> np.ndarray:
        return sla.logm(a)


try:  # SciPy's blocked square root of an upper-triangular matrix
    from scipy.linalg._matfuncs_sqrtm import _sqrtm_triu
except ImportError:  # pragma: no cover - future SciPy layouts

    def _sqrtm_triu(a: np.ndarray) -> np.ndarray:
        return sla.sqrtm(a)


# log(I + E) = int_0^1 E (I + t E)^{-1} dt by 14-point Gauss-Legendre = the [14/14] Pade
# approximant; for ||E||_1 <= 1/2 its error is below 1e-21 (Kenney and Laub 1989 bound)
_LOG_THETA = 0.5
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(14)
_GL_NODES = 0.5 * (_GL_NODES + 1.0)
_GL_WEIGHTS = 0.5 * _GL_WEIGHTS
# Largest 1-norm condition number of the (column-normalised) eigenvector basis of the
# complex Schur factor for which band_apply uses it; the error of f(T) X through the
# basis is of order cond * eps (Higham 2008, Sec. 4.5), so at most ~2e-9 relative here.
_EIG_COND_MAX = 1e7


def _log_apply(M: np.ndarray, X: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``(log(M) X, log(M)^T Y)`` for upper-triangular ``M`` with thin ``X, Y``.

    Inverse scaling and squaring as in Al-Mohy and Higham (2012), but the Pade step is
    applied to the thin blocks only (partial fractions, triangular solves), never to the
    full matrix: scale by the geometric mean of the diagonal's moduli, take square
    roots until ``||R - I||_1 <= 1/2``, then ``log(M) = 2^s log(R) + log(c) I``.
    Returns ``None`` if 64 square roots do not suffice (the caller falls back).
    """
    dmod = np.abs(np.diag(M))
    c = float(np.sqrt(dmod.min() * dmod.max()))
    R = M / c
    eye = np.eye(M.shape[0])
    roots = 0
    while np.linalg.norm(R - eye, 1) > _LOG_THETA:
        if roots == 64:
            return None
        R = _sqrtm_triu(R)
        roots += 1
    E = R - eye
    ax = np.zeros(X.shape, dtype=complex)
    ay = np.zeros(Y.shape, dtype=complex)
    EtY = E.T @ Y
    for t, w in zip(_GL_NODES, _GL_WEIGHTS, strict=True):
        K = eye + t * E
        if X.shape[1]:
            ax += w * (E @ sla.solve_triangular(K, X, check_finite=False))
        if Y.shape[1]:
            ay += w * sla.solve_triangular(K, EtY, trans="T", check_finite=False)
    lc = np.log(c)
    return 2.0**roots * ax + lc * X, 2.0**roots * ay + lc * Y


def _triu_eigenvectors(Tc: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Eigenvalues, column-normalised eigenvectors and their 1-norm condition estimate.

    For upper-triangular ``Tc`` the eigenvector of ``lambda_k = Tc[k, k]`` is upper
    triangular, found by back substitution (what LAPACK ZTREVC does, one row of all
    vectors at a time). Denominators ``Tc[i, i] - lambda_k`` below ``eps ||Tc||`` are
    raised to that size, as in ZTREVC, so repeated eigenvalues give finite vectors; a
    defective cluster then shows up as a huge condition number (``inf`` if it overflows).
    """
    n = Tc.shape[0]
    lam = np.diag(Tc).copy()
    V = np.eye(n, dtype=complex)
    smin = max(np.finfo(float).eps * float(np.abs(Tc).max()), np.finfo(float).tiny)
    with np.errstate(over="ignore", invalid="ignore"):
        for i in range(n - 2, -1, -1):
            den = Tc[i, i] - lam[i + 1 :]
            small = np.abs(den) < smin
            den[small] = smin
            V[i, i + 1 :] = -(Tc[i, i + 1 :] @ V[i + 1 :, i + 1 :]) / den
        if not np.all(np.isfinite(V)):
            return lam, V, np.inf
        V /= np.linalg.norm(V, axis=0)
    rcond = sla.lapack.ztrcon(V, norm="1", uplo="U", diag="N")[0]
    return lam, V, (1.0 / rcond if rcond > 0 else np.inf)


Band = tuple[float, float]


@dataclass(frozen=True, eq=False)
class SchurForm:
    """Real Schur factorisation of a diagonally balanced ``A``.

    ``A = D U T U^T D^{-1}`` with ``D = diag(d)`` from LAPACK ``gebal`` (scaling only, no
    permutation). The scaling keeps badly scaled first-order structural models (unit
    blocks beside ``omega^2 ~ 1e10``) accurate: an orthogonal Schur basis of the
    unscaled matrix would mix those scales. Users of the form map ``B -> D^{-1} B``,
    ``C -> C D`` and results back.
    """

    T: np.ndarray
    U: np.ndarray
    d: np.ndarray

    @classmethod
    def of(cls, A: np.ndarray) -> SchurForm:
        A = np.asarray(A, dtype=float)
        if A.size == 0:
            return cls(np.zeros((0, 0)), np.zeros((0, 0)), np.ones(0))
        Ab, (d, _) = sla.matrix_balance(A, permute=False, separate=True)
        T, U = sla.schur(Ab, output="real", check_finite=False)
        return cls(T, U, np.asarray(d, dtype=float))

    @property
    def n(self) -> int:
        return self.T.shape[0]

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``A`` read off the quasi-triangular ``T`` (2x2 blocks in closed form)."""
        T = self.T
        ev = np.diag(T).astype(complex)
        i = np.flatnonzero(np.diag(T, -1) != 0.0)
        if i.size:
            a, b, c, d = T[i, i], T[i, i + 1], T[i + 1, i], T[i + 1, i + 1]
            root = np.sqrt((0.25 * (a - d) ** 2 + b * c).astype(complex))
            ev[i] = 0.5 * (a + d) + root
            ev[i + 1] = 0.5 * (a + d) - root
        return ev

    @cached_property
    def complex_form(self) -> tuple[np.ndarray, np.ndarray]:
        """Upper-triangular complex Schur form ``(Tc, Z)`` with ``A = Z Tc Z^H``."""
        if self.n == 0:
            return np.zeros((0, 0), complex), np.zeros((0, 0), complex)
        return _rsf2csf(self.T, self.U)

    @cached_property
    def eigenbasis(self) -> tuple[np.ndarray, np.ndarray, float]:
        """``(lambda, V, cond)``: eigenvalues and column-normalised eigenvectors of the
        complex Schur factor (``Tc V = V diag(lambda)``, ``V`` upper triangular) and the
        LAPACK TRCON estimate of ``V``'s 1-norm condition number (``inf`` if defective)."""
        return _triu_eigenvectors(self.complex_form[0])

    @cached_property
    def transposed(self) -> SchurForm:
        """Real Schur form of ``A^T``: ``A^T = (U J)(J T^T J)(U J)^T`` with ``J`` the reversal.

        Lets observability equations run through the same (faster) SB03OD path as
        controllability ones, with no second factorisation.
        """
        return SchurForm(
            np.ascontiguousarray(self.T.T[::-1, ::-1]),
            np.ascontiguousarray(self.U[:, ::-1]),
            1.0 / self.d,
        )

    def require_stable(self, what: str = "A") -> None:
        """Raise :class:`UnstableSystemError` unless every eigenvalue has Re < 0."""
        if self.n == 0:
            return
        re = self.eigenvalues.real
        bad = int(np.sum(re >= 0))
        if bad:
            raise UnstableSystemError(
                f"{what}: has {bad} eigenvalue(s) with non-negative real part "
                f"(max Re = {re.max():.4g}); this needs an asymptotically stable system. "
                "Separate the unstable modes first (e.g. reduce below the flutter speed)."
            )


_BLOCK = 64  # rows of T per block of the blocked Hammarling recursion
# A block is accepted when its factor is well conditioned (LAPACK TRCON estimate at most
# _COND_MAX; 1e10 keeps the HSVs of every shared benchmark within 1.4e-9, relative for
# sigma_k > 1e-7 sigma_1, of SLICOT AB09AD's) or, failing that, when the computed W and N
# satisfy their defining identity N + N^T + W W^T = 0 to _IDENTITY_MAX (relative).
# tests/test_reduction.py and tests/test_lyapunov.py check both routes against SLICOT.
_COND_MAX = 1e10
_IDENTITY_MAX = 1e-12


def _sb03od_schur(T: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Upper-triangular ``U`` with ``U U^T = P``, ``T P + P T^T + B B^T = 0`` (SLICOT SB03OD).

    ``T`` is quasi-triangular (the Schur basis is the identity).
    """
    k, m = B.shape
    if m > k:  # B B^T = R^T R with R from a QR of B^T: same equation, k columns
        B = sla.qr(B.T, mode="r", check_finite=False)[0][:k].T
        m = k
    work = np.zeros((k, max(k, m)), order="F")
    work[:, :m] = B
    U, scale, _ = slycot.sb03od(
        k, m, np.array(T, order="F"), np.eye(k, order="F"), work, "C", fact="F", trans="T"
    )
    return np.triu(U[:k, :k]) / scale


def _block_step(
    T22: np.ndarray, B2: np.ndarray, U22: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """``W = U22^{-1} B2`` and ``N = U22^{-1} T22 U22``, or ``None`` if not trustworthy.

    Multiplying the block's equation ``T22 U22 U22^T + U22 U22^T T22^T + B2 B2^T = 0`` by
    ``U22^{-1}`` on the left and ``U22^{-T}`` on the right gives ``N + N^T + W W^T = 0``:
    however badly conditioned ``U22`` is, the exact ``W`` and ``N`` are bounded
    (``||W||_2^2 <= 2 ||N||_2``; ``N`` is quasi-triangular with the eigenvalues of
    ``T22`` on its diagonal blocks and ``-W W^T`` above them), which is why
    Hammarling's column sweep is stable. The triangular solves of a graded Hammarling
    factor are usually far more accurate than its condition number suggests (Higham
    2002, Ch. 8); the identity tells, after the fact, whether they were: on the wing's
    one-output observability factor (TRCON 4e-18) it holds to 1.5e-14 and the HSVs equal
    the unblocked SB03OD route's, while the blocks of truly degenerate problems (the
    one-input chain, heat models) miss it by O(1).
    """
    if not np.all(np.diag(U22) != 0.0):
        return None
    rcond = sla.lapack.dtrcon(U22, norm="1", uplo="U", diag="N")[0]
    with np.errstate(all="ignore"):
        W = sla.solve_triangular(U22, B2, check_finite=False)
        N = sla.solve_triangular(U22, T22 @ U22, check_finite=False)
        if rcond > 1.0 / _COND_MAX:
            return W, N
        gap = np.linalg.norm(N + N.T + W @ W.T)
        size = np.linalg.norm(N) + np.linalg.norm(W) ** 2
    if not gap <= _IDENTITY_MAX * size:  # also catches inf / NaN from the solves
        return None
    return W, N


def _hammarling_blocked(T: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Blocked Hammarling: upper-triangular ``U``, ``U U^T = P``, ``T P + P T^T + B B^T = 0``.

    With ``T = [[T11, T12], [0, T22]]``, ``B = [B1; B2]`` and ``U = [[U11, U12], [0, U22]]``
    (Hammarling 1982, in block form as in Kressner 2008): ``U22`` solves the small
    equation of ``(T22, B2)``; with ``W = U22^{-1} B2`` and ``N = U22^{-1} T22 U22``,
    ``U12`` solves the Sylvester equation ``T11 U12 + U12 N^T = -(T12 U22 + B1 W^T)``
    (LAPACK TRSYL) and the leading block is the same problem with
    ``B1 <- B1 - U12 W`` (still ``m`` columns). Blocks run bottom-up; the work is in
    matrix products and TRSYL instead of SB03OD's column sweep, about 9x faster at
    ``n = 500`` and 15x at ``n = 1000``. Both ``W`` and ``N`` need ``U22^{-1}``: a
    block is used when its factor is well conditioned or when the computed ``W`` and
    ``N`` pass the identity check of :func:`_block_step`; otherwise the whole
    remaining leading problem goes to SB03OD, so accuracy never rests on an inverse
    that has visibly failed.
    """
    n = T.shape[0]
    B = B.copy()
    U = np.zeros((n, n))
    hi = n
    while hi > 0:
        lo = max(hi - _BLOCK, 0)
        if lo > 0 and T[lo, lo - 1] != 0.0:
            lo -= 1  # never split a 2x2 block of the real Schur form
        if lo == 0:
            U[:hi, :hi] = _sb03od_schur(T[:hi, :hi], B[:hi])
            break
        T22, B2 = T[lo:hi, lo:hi], B[lo:hi]
        U22 = _sb03od_schur(T22, B2)
        step = _block_step(T22, B2, U22)
        if step is None:
            U[:hi, :hi] = _sb03od_schur(T[:hi, :hi], B[:hi])
            break
        W, N = step
        rhs = -(T[:lo, lo:hi] @ U22 + B[:lo] @ W.T)
        Y, scale, info = sla.lapack.dtrsyl(T[:lo, :lo], N, rhs, trana="N", tranb="T", isgn=1)
        if info < 0 or scale == 0:  # pragma: no cover - stable T11 and -N never meet
            U[:hi, :hi] = _sb03od_schur(T[:hi, :hi], B[:hi])
            break
        U12 = Y / scale
        U[:lo, lo:hi] = U12
        U[lo:hi, lo:hi] = U22
        B[:lo] -= U12 @ W
        hi = lo
    return U


def _rsf2csf(T: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Complex Schur form from the real one: what ``scipy.linalg.rsf2csf`` computes.

    Each 2x2 block is triangularised by a complex Givens rotation acting on its own
    pair of rows and columns. Rotations of different blocks touch disjoint index
    pairs, so they commute and are applied all at once (vectorised, O(n^2)) instead
    of block by block in a Python loop.
    """
    i = np.flatnonzero(np.diag(T, -1) != 0.0)  # block (i, i+1) for each i
    Tc = np.array(T, dtype=complex)
    Z = np.array(U, dtype=complex)
    if i.size == 0:
        return Tc, Z
    a, b, c, d = T[i, i], T[i, i + 1], T[i + 1, i], T[i + 1, i + 1]
    mu = 0.5 * (a + d) + np.sqrt(complex(1) * (0.25 * (a - d) ** 2 + b * c)) - d
    r = np.hypot(np.abs(mu), np.abs(c))
    cs, sn = mu / r, c / r  # G = [[conj(cs), sn], [-sn, cs]]
    r1, r2 = Tc[i].copy(), Tc[i + 1].copy()  # rows: T <- G T
    Tc[i] = np.conj(cs)[:, None] * r1 + sn[:, None] * r2
    Tc[i + 1] = -sn[:, None] * r1 + cs[:, None] * r2
    for M in (Tc, Z):  # columns: M <- M G^H
        c1, c2 = M[:, i].copy(), M[:, i + 1].copy()
        M[:, i] = c1 * cs[None, :] + c2 * sn[None, :]
        M[:, i + 1] = -c1 * sn[None, :] + c2 * np.conj(cs)[None, :]
    Tc[i + 1, i] = 0.0
    return np.triu(Tc), Z


def lyap_chol(
    sf: SchurForm, B: np.ndarray, *, observability: bool = False, schur_coordinates: bool = False
) -> np.ndarray:
    """Cholesky-type factor ``R`` of a stable Lyapunov solution, using the Schur form.

    Controllability (default): ``A P + P A^T + B B^T = 0`` and ``P = R R^T``.
    Observability: ``A^T Q + Q A + C^T C = 0`` (pass ``C``, shape ``(p, n)``) and
    ``Q = R R^T``. ``R`` is ``n x n``, ``D U_s`` times the triangular factor of the
    Schur-coordinate solution, computed by Hammarling's method in block form
    (:func:`_hammarling_blocked`, SLICOT SB03OD on the diagonal blocks) on the given
    Schur form, never from an explicitly formed Gramian. With ``schur_coordinates`` the
    upper-triangular factor in the Schur basis is returned instead: ``R = D U_s R_s``
    (``D^{-1} U_s J R_s`` for observability, ``J`` the reversal of :attr:`SchurForm.transposed`).
    """
    sf.require_stable()
    if observability:
        sf = sf.transposed
        B = np.atleast_2d(np.asarray(B, dtype=float)).T
    n = sf.n
    B = np.asarray(B, dtype=float)
    if n == 0:
        return np.zeros((0, 0))
    rhs = B.reshape(n, -1)  # (n, m)
    if rhs.shape[1] == 0 or not np.any(rhs):
        return np.zeros((n, n))
    if rhs.shape[1] > n:
        rhs = sla.qr(rhs.T, mode="r", check_finite=False)[0][:n].T
    Bs = sf.U.T @ (rhs / sf.d[:, None])  # Schur coordinates of the scaled system
    Rs = _hammarling_blocked(sf.T, Bs)
    if schur_coordinates:
        if not np.all(np.isfinite(Rs)):
            raise NonFiniteError("A: Lyapunov solution overflowed; the system is badly scaled")
        return Rs
    # U_s @ (upper-triangular factor) by TRMM: half the flops of a general product
    R = sla.blas.dtrmm(1.0, Rs, sf.U, side=1, lower=0)
    R *= sf.d[:, None]
    if not np.all(np.isfinite(R)):
        raise NonFiniteError("A: Lyapunov solution overflowed; the system is badly scaled")
    return R


def parse_bands(band: object, *, name: str = "band") -> list[Band]:
    """Validate a band ``(w1, w2)`` or a list of bands (rad/s) and return them sorted.

    ``w2`` may be ``inf``. Bands must be non-empty, non-negative and disjoint.
    """
    if band is None:
        raise BandError(f"{name}: a frequency band (w1, w2) in rad/s is required")
    arr = np.asarray(band, dtype=object)
    if arr.ndim == 1:
        items: Sequence = [band]
    elif arr.ndim == 2:
        items = list(band)  # type: ignore[arg-type]
    else:
        raise BandError(f"{name}: expected (w1, w2) or a list of such pairs, got {band!r}")
    out: list[Band] = []
    for item in items:
        try:
            w1, w2 = (float(v) for v in item)
        except (TypeError, ValueError) as exc:
            raise BandError(f"{name}: each band must be a pair (w1, w2); got {item!r}") from exc
        if np.isnan(w1) or np.isnan(w2) or np.isinf(w1):
            raise BandError(f"{name}: band edges must be numbers (w2 may be inf); got {item!r}")
        if w1 < 0 or w2 < 0:
            raise BandError(
                f"{name}: negative frequency in {item!r}; bands are given on w >= 0 in rad/s "
                "(the mirrored negative band is included automatically)"
            )
        if not w2 > w1:
            raise BandError(f"{name}: band {item!r} is empty or inverted; need w1 < w2 (rad/s)")
        out.append((w1, w2))
    out.sort()
    for (_, hi), (lo, _) in itertools.pairwise(out):
        if lo < hi:
            raise BandError(f"{name}: bands overlap ({out}); merge them into one")
    return out


def band_integral(sf: SchurForm, bands: Sequence[Band]) -> np.ndarray:
    """``S_Omega = sum_k S(w2_k) - S(w1_k)`` with ``S`` of paper eq 7 (real, ``n x n``).

    ``S(w) = (1/2pi) int_{-w}^{w} (j nu I - A)^{-1} d nu = (1/pi) Im log(j w I - A)``
    for stable ``A`` (the principal logarithm; every eigenvalue of ``j w I - A`` lies in
    the open right half-plane). ``S(0) = 0`` and ``S(inf) = I/2``. The reductions need
    only ``S B`` and ``S^T C^T`` (:func:`band_apply`); the full matrix is for inspection.
    """
    n = sf.n
    return band_apply(sf, bands, np.eye(n), np.zeros((n, 0)))[0]


def band_apply(
    sf: SchurForm, bands: Sequence[Band], X: np.ndarray, Y: np.ndarray, *, method: str = "auto"
) -> tuple[np.ndarray, np.ndarray]:
    """``(S_Omega X, S_Omega^T Y)`` for thin real ``X, Y``, without forming ``S_Omega``.

    Same definition as :func:`band_integral`. ``method="eig"`` applies
    ``log(j w I - Tc) = V diag(log(j w - lambda)) V^{-1}`` through the eigenvectors of
    the complex Schur factor (:attr:`SchurForm.eigenbasis`; every band edge shares them,
    so all edges cost one pair of triangular solves); ``"logm"`` takes one triangular
    logarithm per band edge (inverse scaling and squaring). ``"auto"`` uses ``"eig"``
    when the eigenvector basis has condition number at most ``_EIG_COND_MAX``, the
    logarithm otherwise (near-defective ``A``, e.g. coupled repeated eigenvalues).
    """
    if method not in ("auto", "eig", "logm"):
        raise MethodError(f"method: unknown value {method!r}; use 'auto', 'eig' or 'logm'")
    sf.require_stable()
    n = sf.n
    Tc, Z = sf.complex_form
    # S = D S~ D^{-1}, S^T = D^{-1} S~^T D, S~ = Im(Z L Z^H)/pi, S~^T = Im(conj(Z) L^T Z^T)/pi
    Xs = np.asarray(X, dtype=float).reshape(n, -1) / sf.d[:, None]
    Ys = np.asarray(Y, dtype=float).reshape(n, -1) * sf.d[:, None]
    ax, ay = np.zeros_like(Xs), np.zeros_like(Ys)
    edges = [(w, sign) for w1, w2 in bands for w, sign in ((w2, 1.0), (w1, -1.0)) if w != 0.0]
    for w, sign in edges:
        if np.isinf(w):  # S(inf) = I / 2
            ax += sign * 0.5 * Xs
            ay += sign * 0.5 * Ys
    finite = [(w, sign) for w, sign in edges if not np.isinf(w)]
    if not finite:
        return ax * sf.d[:, None], ay / sf.d[:, None]
    Xz, Yz = Z.conj().T @ Xs, Z.T @ Ys
    use_eig = method == "eig" or (method == "auto" and sf.eigenbasis[2] <= _EIG_COND_MAX)
    if use_eig:  # (sum of the edges' log(j w I - Tc)) X and its transpose applied to Y
        lam, V, _ = sf.eigenbasis
        g = sum(sign * np.log(1j * w - lam) for w, sign in finite)  # principal: Re > 0
        gx = V @ (g[:, None] * sla.solve_triangular(V, Xz, check_finite=False))
        gy = sla.solve_triangular(V, g[:, None] * (V.T @ Yz), trans="T", check_finite=False)
    else:
        gx, gy = np.zeros_like(Xz), np.zeros_like(Yz)
        eye = np.eye(n)
        for w, sign in finite:
            M = 1j * w * eye - Tc
            thin = Xz.shape[1] + Yz.shape[1] <= max(8, n // 8)
            got = _log_apply(M, Xz, Yz) if thin else None
            if got is None:  # many columns (e.g. the full S): form the logarithm once
                Lt = _logm_impl(M)
                got = (Lt @ Xz, Lt.T @ Yz)
            gx += sign * got[0]
            gy += sign * got[1]
    if not (np.all(np.isfinite(gx)) and np.all(np.isfinite(gy))):
        raise NonFiniteError("band: matrix logarithm failed (non-finite result)")
    ax += (Z @ gx).imag / np.pi
    ay += (Z.conj() @ gy).imag / np.pi
    return ax * sf.d[:, None], ay / sf.d[:, None]


def signed_split(
    F: np.ndarray, J: np.ndarray, *, rtol: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Split ``X = F J F^T`` (``J`` symmetric, small) into ``X = P P^T - N N^T``.

    A QR factorisation ``F = Q R`` reduces the eigenproblem of ``X`` to that of
    ``R J R^T`` (at most ``k x k`` for ``k`` columns), so ``X`` is never formed.
    Eigenvalues below ``rtol * max|eig|`` (default ``max(n, k) * eps``) are rounding
    and are dropped. ``P = U sqrt(lambda)`` over the positive eigenpairs, ``N`` over the
    negative ones.
    """
    n, k = F.shape
    Q, R = sla.qr(F, mode="economic", check_finite=False)
    small = R @ J @ R.T
    lam, V = np.linalg.eigh(0.5 * (small + small.T))
    if rtol is None:
        rtol = max(n, k) * np.finfo(float).eps
    scale = np.max(np.abs(lam)) if lam.size else 0.0
    keep_pos = lam > rtol * scale
    keep_neg = lam < -rtol * scale
    QV = Q @ V
    return QV[:, keep_pos] * np.sqrt(lam[keep_pos]), QV[:, keep_neg] * np.sqrt(-lam[keep_neg])


def split_rhs(
    F: np.ndarray, G: np.ndarray, *, rtol: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Split ``X = F G^T + G F^T`` (``F, G`` thin, ``n x m``) into ``P P^T - N N^T``.

    The right-hand sides of the frequency-limited Lyapunov equations (eq 8) have this
    form with inertia ``(m, m)``; see :func:`signed_split`.
    """
    m = F.shape[1]
    J = np.block([[np.zeros((m, m)), np.eye(m)], [np.eye(m), np.zeros((m, m))]])
    return signed_split(np.hstack([F, G]), J, rtol=rtol)
