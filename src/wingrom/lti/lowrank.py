"""Low-rank Gramian factors of large sparse descriptor systems.

* :func:`lradi` solves ``A X E^T + E X A^T + F F^T = 0`` (and, with ``trans=True``,
  ``A^T X E + E^T X A + F F^T = 0``) for a thin factor ``Z``, ``X ~ Z Z^T``, by the
  low-rank ADI iteration in residual form (Benner, Kuerschner and Saak 2013): the
  Lyapunov residual is ``W W^T`` with ``W`` of the width of ``F``, so its norm
  ``||W||_2^2`` is exact and costs ``O(n m^2)``. A complex shift and its conjugate are
  taken in one real step (their Algorithm 3), so ``Z`` stays real. Shifts are
  self-generating projection shifts (Benner, Kuerschner and Saak 2014): Ritz values of
  ``(A, E)`` on the span of the newest block of ``Z``. Several equations with the same
  pencil (the two Gramians of a system) run in lock-step with one shift sequence, so
  each shift costs **one** sparse LU (``splu``) of ``A + p E``, used with ``trans="N"``
  for the controllability and ``"T"`` for the observability equation.
* :func:`band_factors` forms ``S(Omega) E^{-1} B`` and ``S(Omega)^T C^T`` of paper eq 7
  for the system ``(E^{-1} A, E^{-1} B, C)`` without any ``n x n`` matrix: the
  resolvent ``(j nu E - A)^{-1} B`` is projected onto a rational Krylov space whose
  poles are picked greedily on the integration path ``j nu``, ``nu in [0, w]``, where
  the projected resolvent's residual is largest (Benner, Kuerschner and Saak 2016),
  and ``S`` of the small projected pencil is applied by :func:`wingrom.lti.bands.band_apply`.

Nothing here forms an ``n x n`` dense array: the largest objects are the ``n x k``
factors and bases and the sparse LU factors.

References
----------
Benner, P., Kuerschner, P. and Saak, J. (2013) Efficient handling of complex shift
parameters in the low-rank ADI method. Numer. Algorithms 62(2), 225-251.
Benner, P., Kuerschner, P. and Saak, J. (2014) Self-generating and efficient shift
parameters in ADI methods for large Lyapunov and Sylvester equations. Electron. Trans.
Numer. Anal. 43, 142-162.
Benner, P., Kuerschner, P. and Saak, J. (2016) Frequency-limited balanced truncation with
low-rank approximations. SIAM J. Sci. Comput. 38(1), A471-A499.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..checks import integer, positive_float
from ..errors import ConvergenceError, ConvergenceWarning, UnstableSystemError, WingromError
from .bands import band_apply
from .progress import solver_bar
from .schur import SchurForm
from .sparse import SparseStateSpace, sparse_lu

Band = tuple[float, float]


@dataclass(frozen=True, eq=False)
class ADIResult:
    """A low-rank factor ``Z`` with ``X ~ Z Z^T`` and how it was obtained.

    Attributes
    ----------
    Z : ndarray
        ``(n, k)`` real factor (column-compressed unless ``lradi(compression=False)``).
    residual : float
        Final relative residual ``||R||_2 / ||F F^T||_2`` (exact, from the residual factor).
    iterations : int
        ADI steps taken (a complex pair counts as two).
    converged : bool
        Whether ``residual <= tol``.
    shifts : ndarray
        The shifts used (for a complex pair, the one with positive imaginary part).

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> g = SparseStateSpace(sp.diags([-2.0]), [[1.0]], [[1.0]])
    >>> res = lradi(g, [g.B], [False])[0]
    >>> round(float(res.Z[0, 0] ** 2), 12), res.iterations
    (0.25, 1)
    """

    Z: np.ndarray
    residual: float
    iterations: int
    converged: bool
    shifts: np.ndarray


#: A new shift within this fraction of its real part of a shift used before takes that
#: shift and its stored LU: about the same ADI step without a new factorisation (the
#: rails: rail_5177 ``mflmr`` 69 -> 25 LUs for 69 -> 77 steps, same HSVs to 1e-10).
#: Relative to the real part, so a lightly damped pair keeps its own frequency.
_REUSE = 0.5
#: LUs kept for reuse (the least recently used is dropped when full).
_CACHE = 16


def _orth(X: np.ndarray, rtol: float = 1e-12) -> np.ndarray:
    """Orthonormal basis of range(X) (rank-revealing by the SVD of the R factor)."""
    if X.shape[1] == 0:
        return X
    Q, R = sla.qr(X, mode="economic", check_finite=False)
    U, s, _ = np.linalg.svd(R)
    keep = s > rtol * s[0] if s.size and s[0] > 0 else np.zeros(s.size, bool)
    return Q @ U[:, keep]


def compress(Z: np.ndarray, rtol: float = 1e-24, scale: float | None = None) -> np.ndarray:
    """Column compression: ``Z' (n x r)`` with ``Z' Z'^T = Z Z^T`` up to ``rtol ||Z||^2``.

    By a QR factorisation and the SVD of its small triangular factor.

    Parameters
    ----------
    Z : ndarray
        ``(n, k)`` factor.
    rtol : float
        Singular values of ``Z`` below ``sqrt(rtol)`` times the largest are dropped
        (default: below ``1e-12``; the HSVs of a badly scaled model, the wing, need the
        Gramians' eigenvalues down to ``1e-24`` relative, far below what a Gramian
        itself resolves, because ``Zo^T Zc`` pairs small with large directions).
    scale : float, optional
        ``||X||_2`` of a whole Gramian this factor is a part of: the cut is then
        ``sqrt(rtol scale)`` instead of relative to ``Z``'s own largest singular value
        (the quadrature's panels, each compressed against the whole Gramian).

    Returns
    -------
    ndarray
        The compressed factor (at most ``k`` columns).

    Examples
    --------
    >>> import numpy as np
    >>> Z = np.outer(np.ones(4), [1.0, 2.0])
    >>> compress(Z).shape
    (4, 1)
    """
    if Z.shape[1] == 0:
        return Z
    Q, R = sla.qr(Z, mode="economic", check_finite=False)
    U, s, _ = np.linalg.svd(R)
    top = s[0] if scale is None else np.sqrt(scale)
    keep = s > np.sqrt(rtol) * top if top > 0 else np.zeros(s.size, bool)
    return Q @ (U[:, keep] * s[keep])


def _norm2_sq(W: np.ndarray) -> float:
    """``||W||_2^2 = ||W W^T||_2`` by the small Gram matrix."""
    if W.size == 0:
        return 0.0
    return (
        float(np.linalg.eigvalsh(W.T @ W)[-1])
        if W.shape[1] < W.shape[0]
        else float(np.linalg.norm(W, 2) ** 2)
    )


def _ritz_shifts(sys: SparseStateSpace, U: np.ndarray) -> list[complex]:
    """Projection shifts: eigenvalues of ``(U^T A U, U^T E U)``, reflected into Re < 0.

    One of each complex-conjugate pair (Im > 0) is returned; the real step treats both.
    """
    if U.shape[1] == 0:
        return []
    Ar = U.T @ (sys.A @ U)
    Er = U.T @ (sys.E_or_identity @ U)
    try:
        lam = sla.eigvals(Ar, Er, check_finite=False)
    except (np.linalg.LinAlgError, ValueError):
        return []
    lam = lam[np.isfinite(lam)]
    lam = -np.abs(lam.real) + 1j * lam.imag
    lam = lam[lam.real < 0]
    out: list[complex] = []
    scale = np.max(np.abs(lam)) if lam.size else 1.0
    for p in lam:
        if p.imag < -1e-12 * abs(p):
            continue  # the conjugate of one kept below
        p = complex(p.real, 0.0) if abs(p.imag) <= 1e-12 * abs(p) else complex(p)
        if all(abs(p - q) > 1e-10 * scale for q in out):
            out.append(p)
    out.sort(key=lambda z: -abs(z))
    return out


def _check_shifts(shifts: Sequence[complex]) -> list[complex]:
    out = []
    for p in np.atleast_1d(np.asarray(shifts, dtype=complex)):
        if not np.isfinite(p) or p.real >= 0:
            raise WingromError(
                f"shifts: {p} is not in the open left half-plane; ADI shifts must have "
                "negative real parts (give approximate eigenvalues of (A, E))"
            )
        if p.imag < 0:
            p = np.conj(p)
        out.append(complex(p))
    if not out:
        raise WingromError("shifts: is empty; give at least one shift or None for automatic ones")
    return out


def lradi(
    sys: SparseStateSpace,
    rhs: Sequence[np.ndarray],
    trans: Sequence[bool],
    *,
    tol: float = 1e-12,
    max_iter: int = 300,
    shifts: Sequence[complex] | None = None,
    compression: bool = True,
) -> list[ADIResult]:
    """Low-rank ADI for one or more Lyapunov equations of the pencil ``(A, E)``.

    Equation ``i`` is ``A X E^T + E X A^T + F F^T = 0`` for ``trans[i] = False`` and
    ``A^T X E + E^T X A + F F^T = 0`` for ``True``, with ``F = rhs[i]``. All run with
    one shift sequence, so each shift costs one sparse LU of ``A + p E`` (and a
    projection shift within half its real part of a recent one reuses that one's LU);
    an equation
    stops when its relative residual ``||R||_2 / ||F F^T||_2`` is at most ``tol``.

    Parameters
    ----------
    sys : SparseStateSpace
        Stable system; only ``A`` and ``E`` are used.
    rhs : sequence of ndarray
        Right-hand-side factors ``F``, each ``(n, m_i)``.
    trans : sequence of bool
        For each, whether it is the transposed (observability) equation.
    tol : float
        Relative residual tolerance.
    max_iter : int
        Most ADI steps (a complex pair counts as two).
    shifts : sequence of complex, optional
        Fixed shifts (open left half-plane; used cyclically); projection shifts when
        omitted.
    compression : bool
        Column-compress each factor (:func:`compress`, ``O(n k^2)``). The balancing
        path skips it: the SVD of ``Zo^T E Zc`` does the same rank reduction, and
        costs less than the two QR factorisations.

    Returns
    -------
    list of ADIResult
        One per equation.

    Raises
    ------
    WingromError
        For a shift outside the open left half-plane or at which ``A + p E`` is singular.
    ConvergenceError
        If an equation's residual has not fallen below its starting value after
        ``max_iter`` steps, or turns non-finite (unstable system, useless shifts).

    Warns
    -----
    ConvergenceWarning
        When an equation stops above ``tol`` but below its starting residual (stalled);
        the message states the residual and the number of iterations.

    References
    ----------
    Benner, Kuerschner and Saak (2013), Algorithm 3; (2014), projection shifts.

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> g = SparseStateSpace(sp.diags([-1.0, -3.0]), [[1.0], [1.0]], [[1.0, 0.0]])
    >>> res = lradi(g, [g.B], [False])[0]
    >>> P = res.Z @ res.Z.T
    >>> bool(np.allclose(P, [[0.5, 0.25], [0.25, 1 / 6]])), res.converged
    (True, True)
    """
    tol = positive_float(tol, "tol")
    max_iter = integer(max_iter, "max_iter", low=1)
    n = sys.n
    E = sys.E_or_identity
    ET = E.T.tocsc()
    W = [np.array(F, dtype=float).reshape(n, -1) for F in rhs]
    if len(W) != len(trans):
        raise WingromError("trans: give one flag per right-hand side")
    norm0 = [_norm2_sq(w) for w in W]
    for i, nrm in enumerate(norm0):
        if nrm == 0:
            raise WingromError(f"rhs: right-hand side {i} is zero; the Gramian is zero")
    Zs: list[list[np.ndarray]] = [[] for _ in W]
    res = [1.0 for _ in W]
    done = [False for _ in W]
    iters = [0 for _ in W]
    best = [1.0 for _ in W]
    since_best = [0 for _ in W]
    used: list[complex] = []
    fixed = None if shifts is None else _check_shifts(shifts)
    queue: list[complex] = [] if fixed is None else list(fixed)
    newest: list[np.ndarray] = [w for w in W]
    steps = 0
    cache: dict[complex, object] = {}
    stalled = False
    batch_start = np.inf
    bar = solver_bar("ADI", max_iter, n)
    while steps < max_iter and not all(done):
        bar.update()
        bar.set_postfix_str(f"residual {max(res):.2e} (tol {tol:.0e})")
        if not queue:
            if fixed is not None:
                queue = list(fixed)
            else:
                # Ritz values on the newest block while each batch of shifts reduces the
                # residual by half; on the whole factor when one does not (strongly
                # non-normal A, e.g. a wing, where the newest block sees too little)
                worst = max(r for r, d in zip(res, done, strict=True) if not d)
                wide = worst > 0.5 * batch_start
                batch_start = worst
                live = [i for i, d in enumerate(done) if not d]
                if wide:
                    basis = np.hstack([np.hstack(Zs[i]) if Zs[i] else W[i] for i in live])
                else:
                    basis = np.hstack([newest[i] for i in live])
                queue = _ritz_shifts(sys, _orth(basis))
                if not queue:
                    raise ConvergenceError(
                        "shifts: no stable projection shift could be generated (the projected "
                        "pencil has no eigenvalue off the imaginary axis); pass shifts="
                    )
        p = queue.pop(0)
        # projection shifts only: fixed shifts are used exactly as given
        near = [] if fixed is not None else [q for q in cache if abs(q - p) <= _REUSE * abs(p.real)]
        if near:  # a shift this close does about as much: its LU is reused
            p = min(near, key=lambda q: abs(q - p))
            lu = cache.pop(p)
        else:
            real = p.imag == 0
            M = sys.A + (p.real if real else p) * E
            lu = sparse_lu(M, "shifts", f"A + p E at the shift p={p:.6g}")
        cache[p] = lu
        if len(cache) > _CACHE:
            cache.pop(next(iter(cache)))
        real = p.imag == 0
        used.append(p)
        steps += 1 if real else 2
        for i, w in enumerate(W):
            if done[i]:
                continue
            T = ET if trans[i] else E
            rhs_i = w if real else w.astype(complex)
            V = lu.solve(rhs_i, trans="T" if trans[i] else "N")
            if real:
                Zs[i].append(np.sqrt(-2.0 * p.real) * V)
                W[i] = w - 2.0 * p.real * (T @ V)
                newest[i] = V
                iters[i] += 1
            else:
                g = 2.0 * np.sqrt(-p.real)
                d = p.real / p.imag
                Vr = V.real + d * V.imag
                Zs[i].append(np.hstack([g * Vr, (g * np.sqrt(d * d + 1.0)) * V.imag]))
                W[i] = w + g * g * (T @ Vr)
                newest[i] = np.hstack([V.real, V.imag])
                iters[i] += 2
            r = _norm2_sq(W[i]) / norm0[i]
            if not np.isfinite(r):
                raise ConvergenceError(
                    f"shifts: the ADI residual became non-finite at shift {p:.6g} after "
                    f"{iters[i]} iterations; is the system stable?"
                )
            res[i] = r
            if r <= tol:
                done[i] = True
            if r < 0.999 * best[i]:
                best[i], since_best[i] = r, 0
            else:
                since_best[i] += 1
            if since_best[i] >= 40:  # no progress over 40 shifts: a stall, stop here
                done[i] = True
                stalled = True
    bar.close()
    out = []
    for i in range(len(W)):
        conv = res[i] <= tol
        if not conv and res[i] >= 1.0:
            raise ConvergenceError(
                f"shifts: low-rank ADI made no progress (relative residual {res[i]:.3g} after "
                f"{iters[i]} iterations); the system may be unstable, or pass better shifts"
            )
        if not conv:
            why = "stalled" if stalled else f"reached max_iter={max_iter}"
            warnings.warn(
                f"low-rank ADI {why}: relative residual {res[i]:.3g} > tol={tol:g} after "
                f"{iters[i]} iterations; the Gramian factor is accurate only to about that "
                "(raise max_iter, or pass shifts=)",
                ConvergenceWarning,
                stacklevel=2,
            )
        Z = np.hstack(Zs[i]) if Zs[i] else np.zeros((n, 0))
        Z = compress(Z) if compression else Z
        out.append(ADIResult(Z, float(res[i]), iters[i], conv, np.array(used)))
    return out


# --------------------------------------------------------------- frequency-limited
def _is_symmetric(M) -> bool:
    """Whether the sparse matrix ``M`` equals its transpose exactly."""
    D = (M - M.T).tocsr()
    D.eliminate_zeros()
    return D.nnz == 0


def _finite_edges(bands: Sequence[Band]) -> tuple[list[tuple[float, float]], float]:
    """Finite nonzero band edges with their signs, and the coefficient of ``S(inf) = I/2``."""
    edges, half = [], 0.0
    for w1, w2 in bands:
        for w, sign in ((w2, 1.0), (w1, -1.0)):
            if w == 0.0:
                continue
            if np.isinf(w):
                half += 0.5 * sign
            else:
                edges.append((w, sign))
    return edges, half


class _Columns:
    """An ``n x k`` array grown by appending columns (capacity doubling, no copies)."""

    def __init__(self, n: int, cap: int = 64) -> None:
        self._buf = np.empty((n, cap), order="F")
        self.k = 0

    @property
    def a(self) -> np.ndarray:
        return self._buf[:, : self.k]

    def append(self, X: np.ndarray) -> None:
        need = self.k + X.shape[1]
        if need > self._buf.shape[1]:
            buf = np.empty((self._buf.shape[0], max(need, 2 * self._buf.shape[1])), order="F")
            buf[:, : self.k] = self.a
            self._buf = buf
        self._buf[:, self.k : need] = X
        self.k = need


class _RationalBasis:
    """Orthonormal basis ``V`` of a real rational Krylov space and the QR of ``[F, E V, A V]``.

    A QR factorisation of ``M = [F, E V, A V]``, extended column block by column block
    (``O(n k)`` per new column), gives the residual of the projected resolvent at any
    ``j nu`` as ``||R x||`` of a small ``R``, at full precision. (In exact arithmetic
    ``A V`` lies in span{F, E V}, since ``A X = s E X - F`` for each node's block; using
    that instead of a second projection floors the residual at ~1e-10 on the rail.)
    """

    def __init__(self, A, E, F: np.ndarray, symmetric: bool = False) -> None:
        self.A, self.E, self.F = A, E, F
        self.symmetric = symmetric
        n, m = F.shape
        self._V, self._Qm = _Columns(n), _Columns(n)
        self.Ar = np.zeros((0, 0))
        self.Er = np.zeros((0, 0))
        self.Fr = np.zeros((0, m))
        self.fnorm = float(np.linalg.norm(F))
        Q0, self.Rm = sla.qr(F, mode="economic", check_finite=False)
        self._Qm.append(Q0)
        self.idx_e: list[int] = []
        self.idx_a: list[int] = []

    @property
    def V(self) -> np.ndarray:
        return self._V.a

    def _extend_qr(self, Y: np.ndarray) -> list[int]:
        """Extend ``M = Qm Rm`` by the columns ``Y``; return their column indices in ``M``.

        ``Rm`` is kept rectangular: directions of ``Y`` already in range(Qm) to rounding
        add no column to ``Qm``, so ``Qm`` stays orthonormal.
        """
        Q = self._Qm.a
        H = Q.T @ Y
        Yp = Y - Q @ H
        H2 = Q.T @ Yp
        Yp = Yp - Q @ H2
        scale = float(np.max(np.linalg.norm(Y, axis=0))) if Y.size else 0.0
        Qy, Ry = sla.qr(Yp, mode="economic", check_finite=False)
        U, sv, Vt = np.linalg.svd(Ry)
        keep = sv > 1e-14 * scale
        Qn = Qy @ U[:, keep]
        Rn = sv[keep, None] * Vt[keep]
        q, c = self.Rm.shape
        R = np.zeros((q + Qn.shape[1], c + Y.shape[1]))
        R[:q, :c] = self.Rm
        R[:q, c:] = H + H2
        R[q:, c:] = Rn
        self._Qm.append(Qn)
        self.Rm = R
        return list(range(c, c + Y.shape[1]))

    def add(self, X: np.ndarray) -> int:
        """Append the part of range(X) not yet in ``V``; return the number of new columns."""
        scale = float(np.max(np.linalg.norm(X, axis=0))) if X.size else 0.0
        if scale == 0:
            return 0
        for _ in range(2):  # classical Gram-Schmidt, twice (Kahan: twice is enough)
            X = X - self.V @ (self.V.T @ X)
        Q, R = sla.qr(X, mode="economic", check_finite=False)
        U, s, _ = np.linalg.svd(R)
        keep = s > 1e-14 * scale
        Q = Q @ U[:, keep]
        # Q's component in range(V) is about eps ||X|| / s_min (the CGS2 remainder scaled up
        # by R^{-1}); below 1e-3 of the block's scale that is at most ~2e-13: no third pass
        if Q.shape[1] and s[keep].min() < 1e-3 * scale:
            Q = _orth(Q - self.V @ (self.V.T @ Q))
        if Q.shape[1]:
            EQ, AQ = self.E @ Q, self.A @ Q
            # the projected pencil grows by a border: O(n k) per new column
            # the lower border Q^T A V as (A^T Q)^T V: a sparse product instead of keeping
            # A V and E V (n x k each) for it (for symmetric A, E that is A Q, E Q again)
            ATQ, ETQ = (AQ, EQ) if self.symmetric else (self.A.T @ Q, self.E.T @ Q)
            self.Ar = np.block([[self.Ar, self.V.T @ AQ], [ATQ.T @ self.V, Q.T @ AQ]])
            self.Er = np.block([[self.Er, self.V.T @ EQ], [ETQ.T @ self.V, Q.T @ EQ]])
            self.Fr = np.vstack([self.Fr, Q.T @ self.F])
            self._V.append(Q)
            self.idx_e += self._extend_qr(EQ)
            self.idx_a += self._extend_qr(AQ)
        return Q.shape[1]

    def _symmetric_solves(self, nus: np.ndarray) -> np.ndarray | None:
        return _symmetric_solves_impl(self.Ar, self.Er, self.Fr, nus)

    def projected(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.Ar, self.Er, self.Fr

    def residuals(self, nus: np.ndarray) -> np.ndarray:
        """``||(j nu E - A) V y - F|| / ||F||`` with ``y`` the Galerkin solution, per ``nu``.

        One complex Schur form of ``E_r^{-1} A_r`` serves every ``nu`` (a triangular
        solve each).
        """
        m = self.F.shape[1]
        k, N = self.Ar.shape[0], nus.size
        Y = self._symmetric_solves(nus) if self.symmetric else None
        if Y is None:
            try:
                At = np.linalg.solve(self.Er, self.Ar)
                T, Z = sla.schur(At, output="complex", check_finite=False)
            except (np.linalg.LinAlgError, ValueError):
                return np.full(nus.size, np.inf)
            G = Z.conj().T @ np.linalg.solve(self.Er, self.Fr)
            Wt = np.empty((k, m, N), dtype=complex)
            K = -T
            d = np.diag(T).copy()
            idx = np.arange(k)
            for i, nu in enumerate(nus):
                K[idx, idx] = 1j * nu - d
                Wt[:, :, i] = sla.solve_triangular(K, G, check_finite=False)
            # all points at once: r = (j nu R_E - R_A) y - R_F with y = Z w, as two GEMMs
            Y = Z @ Wt.reshape(k, m * N)
        PE = (self.Rm[:, self.idx_e] @ Y).reshape(-1, m, N)
        PA = (self.Rm[:, self.idx_a] @ Y).reshape(-1, m, N)
        R = PE * (1j * nus)[None, None, :] - PA - self.Rm[:, :m, None]
        return np.sqrt(np.sum(np.abs(R) ** 2, axis=(0, 1))) / self.fnorm


def _symmetric_solves_impl(
    Ar: np.ndarray, Er: np.ndarray, Fr: np.ndarray, nus: np.ndarray
) -> np.ndarray | None:
    """``y(nu) = (j nu E_r - A_r)^{-1} F_r`` for all ``nu`` from ``A_r X = E_r X Lambda``.

    For symmetric ``A`` and symmetric positive definite ``E`` (a rail, a heat model) the
    projected pencil is too; with ``X^T E_r X = I``, ``y = X (j nu - Lambda)^{-1} X^T F_r``:
    one symmetric eigenproblem instead of a complex Schur form and a triangular solve per
    point. ``None`` if ``E_r`` is not positive definite (then the Schur path is taken).
    """
    try:
        lam, X = sla.eigh(Ar, Er, check_finite=False)
    except (np.linalg.LinAlgError, ValueError):
        return None
    k, m = Fr.shape
    G = X.T @ Fr
    W = G[:, :, None] / (1j * nus[None, None, :] - lam[:, None, None])
    return X @ W.reshape(k, m * nus.size)


def _peaks(r: np.ndarray, k: int) -> list[int]:
    """Indices of the ``k`` largest entries of ``r`` at least three grid steps apart."""
    out: list[int] = []
    for i in np.argsort(r)[::-1]:
        if all(abs(int(i) - j) > 2 for j in out):
            out.append(int(i))
        if len(out) == k:
            break
    return out


def _projected_band(
    Ar: np.ndarray, Er: np.ndarray, Fr: np.ndarray, edges: list[tuple[float, float]]
) -> np.ndarray:
    """``sum sign S(w) E_r^{-1} F_r`` of the small projected pencil (eq 7)."""
    At = np.linalg.solve(Er, Ar)
    Ft = np.linalg.solve(Er, Fr)
    sf = SchurForm.of(At)
    out = np.zeros_like(Ft)
    for w, sign in edges:
        out += sign * band_apply(sf, [(0.0, w)], Ft, np.zeros((Ft.shape[0], 0)))[0]
    return out


def _quadrature_band(
    sys: SparseStateSpace,
    edges: list[tuple[float, float]],
    B: np.ndarray,
    CT: np.ndarray,
    *,
    tol: float,
) -> tuple[np.ndarray, np.ndarray, int]:
    """``sum sign (1/pi) int_0^w Re (j nu E - A)^{-1} [B, C^T] d nu`` by adaptive quadrature.

    ``scipy.integrate.quad_vec`` (Gauss-Kronrod 21, relative tolerance ``tol`` in the
    max norm) between consecutive sorted edges; one sparse complex LU per node serves
    both sides (the ``C`` side solves with the transpose).
    """
    from scipy.integrate import quad_vec

    n, m = B.shape
    count = [0]
    Bc, Cc = B.astype(complex), CT.astype(complex)

    def f(nu: float) -> np.ndarray:
        count[0] += 1
        lu = sparse_lu(sys.shifted(1j * nu), "sys.A", f"j nu E - A at nu={nu:.6g}")
        return np.concatenate([lu.solve(Bc).real.ravel(), lu.solve(Cc, trans="T").real.ravel()])

    total = np.zeros(n * (m + CT.shape[1]))
    at: dict[float, np.ndarray] = {}
    lo = 0.0
    for w in sorted({w for w, _ in edges}):
        val, _ = quad_vec(f, lo, w, epsrel=tol, norm="max", limit=4000)
        total = total + val / np.pi
        at[w] = total.copy()
        lo = w
    out = sum(sign * at[w] for w, sign in edges)
    return out[: n * m].reshape(n, m), out[n * m :].reshape(n, -1), count[0]


def band_factors(
    sys: SparseStateSpace,
    bands: Sequence[Band],
    *,
    tol: float = 1e-10,
    max_nodes: int = 60,
    candidates: int = 80,
) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    """``S E^{-1} B`` and ``S^T C^T`` with ``S = S_Omega(E^{-1} A)`` (paper eq 7), low rank.

    ``S(w) E^{-1} B = (1/2pi) int_{-w}^{w} (j nu E - A)^{-1} B d nu`` is approximated by
    Galerkin projection onto ``V = span{(j nu_k E - A)^{-1} B}`` (real and imaginary
    parts, so ``V`` is real); the nodes ``nu_k`` are taken greedily from a grid on
    ``[0, w_max]`` (``w_max`` the largest finite band edge), each where the projected
    resolvent's residual is largest, until it is at most ``tol`` relative everywhere on
    the grid. ``S^T C^T = E^T (1/2pi) int (j nu E - A)^{-T} C^T d nu`` likewise with the
    transposed pencil; both sides share each node's sparse LU. ``S(inf) = I/2`` is exact.

    Parameters
    ----------
    sys : SparseStateSpace
        Stable system.
    bands : list of (w1, w2)
        Validated bands (:func:`wingrom.lti.bands.parse_bands`), rad/s.
    tol : float
        Relative residual of the projected resolvent on the node grid.
    max_nodes : int
        Most rational Krylov nodes (each one sparse LU).
    candidates : int
        Grid points (half logarithmic on ``[1e-6 w_max, w_max]``, half uniform on
        ``[0, w_max]``, plus the band edges).

    Returns
    -------
    SB : ndarray
        ``(n, m)`` ``S E^{-1} B``.
    SC : ndarray
        ``(n, p)`` ``S^T C^T``.
    info : dict
        ``nodes`` (count), ``dim_b``, ``dim_c`` (basis sizes), ``residual`` (largest on
        the grid).

    Raises
    ------
    UnstableSystemError
        If the projected pencil stays unstable (the Galerkin projection of a
        non-normal ``A`` can be) up to ``max_nodes``.

    References
    ----------
    Benner, Kuerschner and Saak (2016), Sec. 3-4; paper eq 7.

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> g = SparseStateSpace(sp.diags([-1.0, -4.0]), [[1.0], [1.0]], [[1.0, 1.0]])
    >>> SB, SC, info = band_factors(g, [(0.0, 2.0)])
    >>> ref = np.arctan(2.0 / np.array([1.0, 4.0])) / np.pi  # S(w) of a scalar -a
    >>> bool(np.allclose(SB.ravel(), ref)), bool(np.allclose(SC.ravel(), ref))
    (True, True)
    """
    edges, half = _finite_edges(bands)
    n = sys.n
    B, CT = np.asarray(sys.B), np.ascontiguousarray(sys.C.T)
    SB = half * sys.e_solve(B)
    SC = half * CT
    info = {"nodes": 0, "dim_b": 0, "dim_c": 0, "residual": 0.0}
    if not edges:
        return SB, SC, info
    E = sys.E_or_identity
    A = sys.A
    wmax = max(w for w, _ in edges)
    # half the grid logarithmic (slow poles), half uniform (resonances near the edges)
    grid = np.unique(
        np.concatenate(
            [
                [0.0],
                [w for w, _ in edges],
                np.geomspace(1e-6 * wmax, wmax, candidates // 2),
                np.linspace(0.0, wmax, candidates - candidates // 2),
            ]
        )
    )
    # symmetric A and E (rails, heat models): the projected residuals by eigh
    sym = _is_symmetric(A) and _is_symmetric(E)
    bb = _RationalBasis(A, E, B, sym)
    bc = _RationalBasis(A.T.tocsc(), E.T.tocsc(), CT, sym)
    nodes = [0.0, 0.1 * wmax, wmax]  # a first batch without residuals: fewer rounds
    worst = np.inf
    stuck = 0
    while True:
        before = (bb.V.shape[1], bc.V.shape[1])
        for nu in nodes:
            cplx = nu != 0.0
            M = sys.shifted(1j * nu) if cplx else -A
            lu = sparse_lu(M, "sys.A", f"j nu E - A at nu={nu:.6g}")
            for basis, tr in ((bb, "N"), (bc, "T")):
                X = lu.solve(basis.F.astype(complex) if cplx else basis.F, trans=tr)
                basis.add(np.hstack([X.real, X.imag]) if cplx else X)
            info["nodes"] += 1
        full = bb.V.shape[1] >= n and bc.V.shape[1] >= n
        # every other grid point while far from converged (the residual costs
        # O(k^2 m) per point, independent of n), the whole grid for the final word
        for pts in (grid[::2], grid):
            rb = bb.residuals(pts) if bb.V.shape[1] < n else np.zeros(pts.size)
            rc = bc.residuals(pts) if bc.V.shape[1] < n else np.zeros(pts.size)
            worst = float(max(np.max(rb), np.max(rc)))
            if worst > tol:
                break
        # a side whose residual is above tol and whose basis stopped growing, twice:
        # its space is numerically exhausted (the quadrature below takes over)
        grew = (bb.V.shape[1] > before[0], bc.V.shape[1] > before[1])
        lagging = [g for g, r in zip(grew, (rb, rc), strict=True) if np.max(r) > tol]
        stuck = stuck + 1 if lagging and not any(lagging) else 0
        if worst <= tol or full or info["nodes"] >= max_nodes or stuck >= 2:
            break
        # next nodes: the two largest separated residual peaks of each side (several per
        # round: fewer projected Schur forms; each node's LU serves both sides)
        nodes = sorted({float(pts[i]) for r in (rb, rc) for i in _peaks(r, 2)})
    info.update(dim_b=bb.V.shape[1], dim_c=bc.V.shape[1], residual=worst, method="krylov")
    if worst <= tol or full:
        try:
            FB = bb.V @ _projected_band(*bb.projected(), edges)
            FC = E.T @ (bc.V @ _projected_band(*bc.projected(), edges))
            return SB + FB, SC + FC, info
        except UnstableSystemError:
            pass  # Galerkin projection of a non-normal pencil: spurious unstable Ritz values
    # The projection did not settle (e.g. a badly scaled, strongly non-normal wing whose
    # resolvent directions drop below rounding): adaptive quadrature of the resolvent.
    FB, FC, nev = _quadrature_band(sys, edges, B, CT, tol=max(tol, 1e-12))
    info.update(method="quadrature", evaluations=nev)
    return SB + FB, SC + E.T @ FC, info
