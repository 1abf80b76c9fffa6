"""Cholesky factors of stable Lyapunov solutions, on the shared Schur form of ``A``.

:func:`lyap_chol` solves ``A P + P A^T + B B^T = 0`` (or the observability equation)
for a factor ``R`` with ``P = R R^T`` by Hammarling's method in block form on the
system's one :class:`~wingrom.lti.schur.SchurForm` (SLICOT ``SB03OD`` on the diagonal
blocks, LAPACK ``TRSYL`` and matrix products between them). Gramians are never formed
and then square-rooted.

References
----------
Hammarling, S. J. (1982) Numerical solution of the stable, non-negative definite
Lyapunov equation. IMA J. Numer. Anal. 2, 303-323.
Kressner, D. (2008) Block variants of Hammarling's method for solving Lyapunov
equations. ACM Trans. Math. Softw. 34(1), 1-15.
Higham, N. J. (2002) Accuracy and Stability of Numerical Algorithms, 2nd ed. SIAM.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import slycot

from ..errors import NonFiniteError
from .schur import SchurForm

_BLOCK = 64  # rows of T per block of the blocked Hammarling recursion
# Probe residual of T X + X T^T + B B^T = 0, relative to ||B B^T v||, above which the
# blocked factor is redone by SB03OD in one sweep. On the badly scaled 40-section wing
# (E^{-1} A entries ~4e14) the blocked recursion's identity checks passed while its factor
# was 1e174-1e238 (SB03OD's: 6e5; ratio > 1e300 against ~3e-7). The ratio is no accuracy
# statement by itself: ill-conditioned equations leave large ratios with good factors.
_PROBE_REDO = 1e-6
# A block is accepted when its factor is well conditioned (LAPACK TRCON estimate at most
# _COND_MAX; 1e10 keeps the HSVs of every shared benchmark within 1.4e-9, relative for
# sigma_k > 1e-7 sigma_1, of SLICOT AB09AD's) or, failing that, when the computed W and N
# satisfy their defining identity N + N^T + W W^T = 0 to _IDENTITY_MAX (relative).
# tests/reduction/test_balanced.py and tests/lti/test_lyapunov.py check both routes against SLICOT.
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


def _probe_residual(T: np.ndarray, U: np.ndarray, B: np.ndarray) -> float:
    """``||T U U^T v + U U^T T^T v + B B^T v|| / ||B B^T v||`` for two fixed probes ``v``.

    Everything is scaled by ``1/max|U|^2`` first, so a huge (wrong) factor gives a huge
    ratio (or ``inf``) instead of an overflow. ``O(n^2)``: two probes, no ``n x n`` product.
    """
    s = float(np.max(np.abs(U))) if U.size else 0.0
    if not np.isfinite(s):
        return np.inf
    if s == 0.0:
        return 0.0 if not np.any(B) else np.inf
    v = np.random.default_rng(12345).standard_normal((T.shape[0], 2))
    Us, Bs = U / s, B / s
    res = T @ (Us @ (Us.T @ v)) + Us @ (Us.T @ (T.T @ v)) + Bs @ (Bs.T @ v)
    ref = float(np.linalg.norm(Bs @ (Bs.T @ v)))
    num = float(np.linalg.norm(res))
    return num / ref if ref > 0.0 else (0.0 if num == 0.0 else np.inf)


def _hammarling_checked(T: np.ndarray, B: np.ndarray) -> np.ndarray:
    """:func:`_hammarling_blocked`, redone by one SB03OD sweep if its probe residual is large.

    On strongly non-normal, badly scaled ``T`` the blocked recursion's identity checks can
    pass while the factor is wrong by hundreds of orders of magnitude; the probe residual
    (:func:`_probe_residual`) catches that at ``O(n^2)`` cost. Of the two factors the one
    with the smaller probe residual is returned.
    """
    U = _hammarling_blocked(T, B)
    r = _probe_residual(T, U, B)
    if r <= _PROBE_REDO:
        return U
    U1 = _sb03od_schur(T, B)
    return U1 if _probe_residual(T, U1, B) <= r else U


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

    Parameters
    ----------
    sf : SchurForm
        Real Schur form of a stable ``A`` (``StateSpace.schur``).
    B : ndarray
        Right-hand side factor: ``B``, shape ``(n, m)``, or with ``observability``
        ``C``, shape ``(p, n)``. Any number of columns (rows); more than ``n`` are
        compressed by a QR factorisation first.
    observability : bool
        Solve the observability equation ``A^T Q + Q A + C^T C = 0`` instead.
    schur_coordinates : bool
        Return the upper-triangular factor in the Schur basis instead of ``R``.

    Returns
    -------
    ndarray
        ``R``, ``n x n``, with ``P = R R^T`` (or ``Q = R R^T``); zero for a zero
        right-hand side. Accuracy: that of SLICOT SB03OD's Hammarling method (a block is
        accepted only when its factor is well conditioned or passes the identity check
        to 1e-12); the HSVs built from these factors match SLICOT AB09AD's to 1.4e-9 on
        the shared benchmarks.

    Raises
    ------
    UnstableSystemError
        If ``A`` has an eigenvalue with non-negative real part.
    NonFiniteError
        If the solution overflows (a badly scaled system).

    References
    ----------
    Paper eqs 12-13 (Lyapunov equations and their Cholesky factors); Hammarling (1982);
    Kressner (2008).

    Examples
    --------
    >>> import numpy as np, scipy.linalg as sla
    >>> A = np.array([[-1.0, 2.0], [0.0, -3.0]])
    >>> B, C = np.array([[1.0], [1.0]]), np.array([[1.0, 0.0]])
    >>> sf = SchurForm.of(A)
    >>> R = lyap_chol(sf, B)
    >>> bool(np.allclose(R @ R.T, sla.solve_continuous_lyapunov(A, -B @ B.T)))
    True
    >>> R = lyap_chol(sf, C, observability=True)
    >>> bool(np.allclose(R @ R.T, sla.solve_continuous_lyapunov(A.T, -C.T @ C)))
    True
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
    Rs = _hammarling_checked(sf.T, Bs)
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
