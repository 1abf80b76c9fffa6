"""Large sparse descriptor systems ``E x' = A x + B u, y = C x + D u``.

:class:`SparseStateSpace` keeps ``A`` and ``E`` as :mod:`scipy.sparse` CSC matrices and
``B, C, D`` as thin dense arrays; nothing of size ``n x n`` is ever densified. Every
evaluation is a sparse LU solve (``scipy.sparse.linalg.splu``): a frequency response
costs one complex factorisation of ``s E - A`` per point, a few poles one shift-invert
Arnoldi run. The low-rank Gramian solvers of :mod:`wingrom.lti.lowrank` and the
low-rank balancing of :mod:`wingrom.reduction.lowrank` take it.

It is a separate container rather than a sparse mode of
:class:`~wingrom.lti.system.StateSpace`: that class is built around one dense real
Schur form of ``A`` (every dense solver reuses it), which a large sparse model must
never form. :meth:`SparseStateSpace.to_dense` and :func:`as_sparse` convert between them.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..checks import real_matrix
from ..errors import NonFiniteError, ShapeError, WingromError
from .system import StateSpace, _indices, _names


def _sparse_square(x: Any, name: str, n: int | None = None) -> sp.csc_matrix:
    """``x`` as a real finite square CSC matrix (of order ``n`` if given), or raise."""
    M = sp.csc_matrix(x) if sp.issparse(x) else sp.csc_matrix(real_matrix(x, name))
    if np.iscomplexobj(M.data):
        if np.any(M.data.imag != 0):
            raise NonFiniteError(f"{name}: has complex entries; pass a real matrix")
        M = sp.csc_matrix(M.real)
    M = M.astype(float)
    if M.shape[0] != M.shape[1]:
        raise ShapeError(f"{name}: must be square, got shape {M.shape}")
    if n is not None and M.shape != (n, n):
        raise ShapeError(f"{name}: must be {n}x{n} like A, got shape {M.shape}")
    if not np.all(np.isfinite(M.data)):
        raise NonFiniteError(f"{name}: contains NaN or Inf; remove or replace them")
    M.sum_duplicates()
    M.eliminate_zeros()
    return M


@functools.lru_cache(maxsize=8)
def _probe_vector(n: int) -> np.ndarray:
    """The fixed random right-hand side of :func:`_solve_probe_is_benign` (read-only)."""
    b = np.random.default_rng(0).standard_normal(n)
    b.flags.writeable = False
    return b


def _solve_probe_is_benign(lu: spla.SuperLU, M: sp.spmatrix) -> bool:
    """Whether one solve proves the pivots of ``lu`` are far from the ``eps`` threshold.

    ``lu.U`` is a copy of the whole factor (10 ms of a 100 ms LU at 20209 states), built
    only to read its diagonal; SuperLU exposes no diagonal alone. A pivot ratio below
    ``eps`` makes ``||M^{-1}||`` at least about ``1 / (n eps g max|M_ij|)`` (``g`` the
    pivot growth), which a random right-hand side sees: ``||x|| max|M_ij| / ||b||`` below
    ``1e-3 / (n eps)`` rules it out with a wide margin (the rails: about 10). Anything
    larger, or a non-finite ``x``, goes to the exact pivot test.
    """
    n = M.shape[0]
    if n == 0:
        return True
    b = _probe_vector(n)
    x = lu.solve(b)
    data = M.data
    scale = float(np.max(np.abs(data))) if data.size else 0.0
    growth = float(np.max(np.abs(x))) * scale / float(np.max(np.abs(b)))
    return bool(np.isfinite(growth)) and growth <= 1e-3 / (n * np.finfo(float).eps)


def _equilibrated(M: sp.csc_matrix) -> sp.csc_matrix:
    """``R M C``: rows of ``M`` scaled to largest entry 1, then columns (LAPACK ``geequ``)."""
    tiny = np.finfo(float).tiny
    absM = abs(M)
    r = 1.0 / np.maximum(absM.max(axis=1).toarray().ravel(), tiny)
    c = 1.0 / np.maximum((sp.diags(r) @ absM).max(axis=0).toarray().ravel(), tiny)
    return sp.csc_matrix(sp.diags(r) @ M @ sp.diags(c))


def sparse_lu(M: sp.spmatrix, name: str, what: str) -> spla.SuperLU:
    """``splu(M)`` with a small-pivot check; raises naming ``name`` and ``what`` if singular.

    A pivot below ``eps`` times the largest (in modulus) counts as zero: SuperLU itself
    only stops at exactly zero pivots. When the raw pivots fail that, the row- and
    column-equilibrated matrix (:func:`_equilibrated`) is factored and its pivots decide,
    so the test does not depend on the units of the states or equations: a badly
    scaled but regular descriptor matrix
    (a 500-section wing's ``j nu E - A`` in the quadrature's tail, ``nu ~ 1e7``, with
    stiffness beside lag states of order one) has raw pivots over 15.6 decades apart,
    and a diagonal matrix is regular whatever its entries. The pivots are read
    (``lu.U``) only when one probe solve does not already rule a tiny pivot out
    (:func:`_solve_probe_is_benign`).

    Parameters
    ----------
    M : sparse matrix
        Square matrix to factor (real or complex).
    name : str
        Argument name for the error message.
    what : str
        What ``M`` is (for the message), e.g. ``"A + p E at shift p=-1"``.

    Returns
    -------
    scipy.sparse.linalg.SuperLU
        The factorisation.

    Raises
    ------
    WingromError
        If ``M`` is numerically singular.

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> lu = sparse_lu(sp.identity(3, format="csc"), "E", "E")
    >>> lu.shape
    (3, 3)
    """
    try:
        M = sp.csc_matrix(M)
        lu = spla.splu(M, permc_spec="COLAMD")
    except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
        raise WingromError(
            f"{name}: {what} is singular ({exc}); check the matrices (a stable system "
            "with nonsingular E gives nonsingular shifted matrices)"
        ) from exc
    if _solve_probe_is_benign(lu, M):
        return lu
    d = np.abs(lu.U.diagonal())
    eps = np.finfo(float).eps
    if d.size and d.min() <= eps * d.max():
        # tiny raw pivots: singular, or only badly scaled; the equilibrated matrix's own
        # factorisation (pivots chosen for it) tells which
        try:
            d = np.abs(spla.splu(_equilibrated(M), permc_spec="COLAMD").U.diagonal())
        except RuntimeError:  # an exactly zero pivot
            d = np.r_[d.max(), 0.0]
        if d.min() <= eps * d.max():
            raise WingromError(
                f"{name}: {what} is numerically singular (pivots {d.max():.3g} ... "
                f"{d.min():.3g} after row and column scaling); check the matrices (a stable "
                "system with nonsingular E gives nonsingular shifted matrices)"
            )
    return lu


@dataclass(frozen=True, eq=False)
class SparseStateSpace:
    """A sparse descriptor system ``E x' = A x + B u, y = C x + D u``.

    Attributes
    ----------
    A : sparse matrix or array_like
        ``(n, n)``, stored as CSC.
    B, C : array_like
        ``(n, m)`` and ``(p, n)``; densified (they are thin).
    D : array_like, optional
        Feed-through ``(p, m)``; zero when omitted.
    E : sparse matrix or array_like, optional
        Nonsingular ``(n, n)`` descriptor matrix; the identity when omitted. It is
        factored once on construction (``splu``), which also proves it nonsingular.
    input_names, output_names : sequence of str, optional
        Signal names; default ``u0..`` and ``y0..``.

    Raises
    ------
    ShapeError
        For non-square ``A`` or ``E`` or inconsistent sizes.
    NonFiniteError
        For NaN, Inf or complex entries.
    WingromError
        If ``E`` is singular (a DAE; reduce it to an ODE first).

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> g = SparseStateSpace(sp.diags([-1.0, -2.0]), [[1.0], [1.0]], [[1.0, 1.0]])
    >>> g.n, round(float(g.freqresp([0.0])[0, 0, 0].real), 12)
    (2, 1.5)
    """

    A: sp.csc_matrix
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray | None = None
    E: sp.csc_matrix | None = None
    input_names: tuple[str, ...] | None = None
    output_names: tuple[str, ...] | None = None
    meta: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        A = _sparse_square(self.A, "A")
        n = A.shape[0]
        B = real_matrix(self.B, "B")
        if B.shape[0] != n:
            raise ShapeError(f"B: must have n={n} rows (A is {n}x{n}), got shape {B.shape}")
        C = real_matrix(self.C, "C")
        if C.shape[1] != n:
            raise ShapeError(f"C: must have n={n} columns (A is {n}x{n}), got shape {C.shape}")
        m, p = B.shape[1], C.shape[0]
        D = np.zeros((p, m)) if self.D is None else real_matrix(self.D, "D")
        if D.shape != (p, m):
            raise ShapeError(f"D: must have shape (p, m) = ({p}, {m}), got {D.shape}")
        E = None if self.E is None else _sparse_square(self.E, "E", n)
        for arr in (B, C, D):
            arr.flags.writeable = False
        for name, val in (("A", A), ("B", B), ("C", C), ("D", D), ("E", E)):
            object.__setattr__(self, name, val)
        object.__setattr__(self, "input_names", _names(self.input_names, m, "input_names", "u"))
        object.__setattr__(self, "output_names", _names(self.output_names, p, "output_names", "y"))
        if E is not None:
            object.__setattr__(
                self, "_e_lu", sparse_lu(E, "E", "the descriptor matrix E (a DAE model)")
            )

    # ------------------------------------------------------------------ sizes
    @property
    def n(self) -> int:
        """Number of states.

        Returns
        -------
        int
            ``A.shape[0]``.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0, -2.0]), [[1.0], [0.0]], [[1.0, 1.0]])
        >>> g.n
        2
        """
        return self.A.shape[0]

    @property
    def order(self) -> int:
        """Number of states (alias of :attr:`n`).

        Returns
        -------
        int
            ``A.shape[0]``.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0, -2.0]), [[1.0], [0.0]], [[1.0, 1.0]])
        >>> g.order
        2
        """
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        """Number of inputs.

        Returns
        -------
        int
            ``B.shape[1]``.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0, -2.0]), [[1.0], [0.0]], [[1.0, 1.0]])
        >>> g.ninputs
        1
        """
        return self.B.shape[1]

    @property
    def noutputs(self) -> int:
        """Number of outputs.

        Returns
        -------
        int
            ``C.shape[0]``.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0, -2.0]), [[1.0], [0.0]], [[1.0, 1.0]])
        >>> g.noutputs
        1
        """
        return self.C.shape[0]

    @property
    def nnz(self) -> int:
        """Stored nonzeros of ``A`` and ``E`` together.

        Returns
        -------
        int
            The count.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0, -2.0]), [[1.0], [0.0]], [[1.0, 1.0]])
        >>> g.nnz
        2
        """
        return int(self.A.nnz + (self.E.nnz if self.E is not None else 0))

    def __repr__(self) -> str:
        kind = "E" if self.E is not None else "I"
        return (
            f"SparseStateSpace(n={self.n}, inputs={self.ninputs}, outputs={self.noutputs}, "
            f"nnz={self.nnz}, E={kind})"
        )

    @cached_property
    def E_or_identity(self) -> sp.csc_matrix:
        """``E``, or the sparse identity when the system has none.

        Returns
        -------
        scipy.sparse.csc_matrix
            The descriptor matrix.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0, -2.0]), [[1.0], [0.0]], [[1.0, 1.0]])
        >>> g.E_or_identity.diagonal().tolist()
        [1.0, 1.0]
        """
        return self.E if self.E is not None else sp.identity(self.n, format="csc")

    @cached_property
    def _pencil(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Pattern of ``s E - A`` and the values of ``E`` and ``A`` on it (see :meth:`shifted`)."""
        # j E - A holds E's entries in its imaginary part and -A's in its real part: its
        # pattern is exactly the union of both, as nothing can cancel
        T = sp.csc_matrix(1j * self.E_or_identity - self.A)
        T.sort_indices()
        return T.indices, T.indptr, np.ascontiguousarray(T.data.imag), -T.data.real

    def shifted(self, s: complex) -> sp.csc_matrix:
        """``s E - A`` as a CSC matrix, on the one sparsity pattern of ``A`` and ``E``.

        The solvers factor this matrix at hundreds to thousands of points (frequency
        responses, quadrature nodes); the pattern is found once, so each point costs one
        array operation instead of a sparse sum. The entries are those of ``s * E - A``.

        Parameters
        ----------
        s : complex
            The point.

        Returns
        -------
        scipy.sparse.csc_matrix
            Complex ``n x n`` (real when ``s`` is real).

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0, -2.0]), np.ones((2, 1)), np.ones((1, 2)))
        >>> g.shifted(1j).diagonal().tolist()
        [(1+1j), (2+1j)]
        """
        indices, indptr, e, a = self._pencil
        data = complex(s) * e - a if np.iscomplexobj(s) else float(s) * e - a
        return sp.csc_matrix((data, indices, indptr), shape=(self.n, self.n))

    def e_solve(self, X: np.ndarray, trans: bool = False) -> np.ndarray:
        """``E^{-1} X`` (or ``E^{-T} X``) by the factorisation made on construction.

        Parameters
        ----------
        X : ndarray
            ``(n, k)`` right-hand sides.
        trans : bool
            Solve with ``E^T`` instead.

        Returns
        -------
        ndarray
            The solution, ``X`` itself when ``E`` is the identity.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> E = 2 * sp.identity(2)
        >>> g = SparseStateSpace(-sp.identity(2), [[1.0], [0.0]], [[1.0, 0.0]], E=E)
        >>> g.e_solve(g.B).ravel().tolist()
        [0.5, 0.0]
        """
        X = np.asarray(X, dtype=float)
        if self.E is None:
            return X.copy()
        return self._e_lu.solve(X, trans="T" if trans else "N")

    # ----------------------------------------------------------- evaluations
    def evaluate(self, s: Any) -> np.ndarray:
        """Transfer matrix ``C (s E - A)^{-1} B + D`` at complex points ``s``.

        One sparse complex LU of ``s E - A`` per point.

        Parameters
        ----------
        s : complex or array_like
            Evaluation points.

        Returns
        -------
        ndarray
            Complex array of shape ``(p, m, len(s))``.

        Raises
        ------
        NonFiniteError
            For non-finite points.
        WingromError
            If ``s E - A`` is singular at a point (a pole on it).

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0]), [[1.0]], [[1.0]])
        >>> complex(g.evaluate([1.0])[0, 0, 0])
        (0.5+0j)
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        if not np.all(np.isfinite(s)):
            raise NonFiniteError("s: frequencies must be finite")
        out = np.empty((self.noutputs, self.ninputs, s.size), dtype=complex)
        left = self.noutputs < self.ninputs
        for k, sk in enumerate(s):
            lu = sparse_lu(self.shifted(complex(sk)), "s", f"s E - A at s={sk:.6g}")
            if left:
                X = lu.solve(np.ascontiguousarray(self.C.T, dtype=complex), trans="T")
                out[:, :, k] = X.T @ self.B + self.D
            else:
                X = lu.solve(np.asarray(self.B, dtype=complex))
                out[:, :, k] = self.C @ X + self.D
        return out

    def freqresp(self, w: Any) -> np.ndarray:
        """Frequency response ``G(j w)`` at angular frequencies ``w`` (rad/s).

        Parameters
        ----------
        w : float or array_like
            Frequencies in rad/s.

        Returns
        -------
        ndarray
            Complex array of shape ``(p, m, len(w))``.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0]), [[1.0]], [[1.0]])
        >>> round(abs(complex(g.freqresp([1.0])[0, 0, 0])) ** 2, 12)
        0.5
        """
        w = np.atleast_1d(np.asarray(w, dtype=float))
        return self.evaluate(1j * w)

    def poles_near(self, sigma: complex = 0.0, k: int = 6) -> np.ndarray:
        """The ``k`` eigenvalues of ``(A, E)`` nearest ``sigma`` (shift-invert Arnoldi).

        For a model whose slow poles are the rightmost (a structure, a rail), ``sigma=0``
        gives the rightmost ones; for a flutter search put ``sigma`` near the mode. The
        Arnoldi start vector is fixed (all ones), so a repeated call returns the same values.

        Parameters
        ----------
        sigma : complex
            Shift.
        k : int
            Number of eigenvalues (``< n - 1``).

        Returns
        -------
        ndarray
            Complex eigenvalues sorted by distance from ``sigma``.

        Raises
        ------
        WingromError
            If ``A - sigma E`` is singular or ``k`` is out of range.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> A = sp.diags(-np.arange(1.0, 11.0))
        >>> g = SparseStateSpace(A, np.ones((10, 1)), np.ones((1, 10)))
        >>> np.round(g.poles_near(0.0, 2).real, 10).tolist()
        [-1.0, -2.0]
        """
        n = self.n
        if not 1 <= int(k) < n - 1:
            raise WingromError(f"k: must lie in 1..{n - 2}, got {k}")
        sigma = complex(sigma)
        cplx = sigma.imag != 0
        M = (
            self.A - sigma * self.E_or_identity
            if cplx
            else self.A - sigma.real * self.E_or_identity
        )
        lu = sparse_lu(M, "sigma", f"A - sigma E at sigma={sigma:.6g}")
        E = self.E_or_identity
        dtype = complex if cplx else float
        op = spla.LinearOperator((n, n), matvec=lambda x: lu.solve(E @ x), dtype=dtype)
        # a fixed start vector: the same call gives the same eigenvalues (a sweep's
        # bisection re-evaluates speeds and must see the same growth rates)
        v0 = np.ones(n, dtype=dtype)
        mu = spla.eigs(op, k=int(k), which="LM", return_eigenvectors=False, v0=v0)
        lam = sigma + 1.0 / mu
        return lam[np.argsort(np.abs(lam - sigma))]

    # ----------------------------------------------------------- conversion
    def to_dense(self) -> StateSpace:
        """The same system as a dense :class:`StateSpace` (``E^{-1} A, E^{-1} B``).

        Forms ``n x n`` arrays: for models small enough for the dense solvers.

        Returns
        -------
        StateSpace
            Dense first-order model with the same transfer function.

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0]), [[1.0]], [[1.0]], E=sp.diags([2.0]))
        >>> g.to_dense().A.tolist()
        [[-0.5]]
        """
        A = self.A.toarray()
        B = np.array(self.B)
        if self.E is not None:
            A = self._e_lu.solve(A)
            B = self._e_lu.solve(B)
        return StateSpace(
            A, B, self.C, self.D, input_names=self.input_names, output_names=self.output_names
        )

    def select(
        self, outputs: Sequence[int] | None = None, inputs: Sequence[int] | None = None
    ) -> SparseStateSpace:
        """Sub-system with the given output and input indices.

        Parameters
        ----------
        outputs, inputs : str, int or sequence of them, optional
            Names or indices to keep; all when omitted.

        Returns
        -------
        SparseStateSpace
            The sub-system (sharing ``A`` and ``E``).

        Raises
        ------
        WingromError
            For an unknown name or an index out of range (the message names the
            argument).

        Examples
        --------
        >>> import scipy.sparse as sp
        >>> g = SparseStateSpace(sp.diags([-1.0]), [[1.0, 2.0]], [[1.0]])
        >>> g.select(inputs=[1]).B.tolist()
        [[2.0]]
        """
        oi = _indices(outputs, self.output_names, "outputs")
        ii = _indices(inputs, self.input_names, "inputs")
        return SparseStateSpace(
            self.A,
            self.B[:, ii],
            self.C[oi, :],
            self.D[np.ix_(oi, ii)],
            self.E,
            input_names=[self.input_names[i] for i in ii],
            output_names=[self.output_names[i] for i in oi],
        )


def as_sparse(sys: Any, name: str = "sys") -> SparseStateSpace:
    """Return ``sys`` as a :class:`SparseStateSpace` (a dense one is converted, ``E = I``).

    Parameters
    ----------
    sys : SparseStateSpace, StateSpace or control.StateSpace
        The system.
    name : str
        Argument name used in error messages.

    Returns
    -------
    SparseStateSpace
        ``sys`` itself, or its sparse copy (zeros of ``A`` dropped).

    Raises
    ------
    ShapeError
        If ``sys`` is not a state-space system.

    Examples
    --------
    >>> from wingrom.lti import StateSpace
    >>> as_sparse(StateSpace([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [1.0]], [[1.0, 1.0]])).nnz
    2
    """
    if isinstance(sys, SparseStateSpace):
        return sys
    from .system import as_statespace

    dense = as_statespace(sys, name)
    return SparseStateSpace(
        sp.csc_matrix(dense.A),
        dense.B,
        dense.C,
        dense.D,
        input_names=dense.input_names,
        output_names=dense.output_names,
    )


def second_order(M: Any, D: Any, K: Any, B: Any, C: Any) -> SparseStateSpace:
    """The first-order descriptor form of ``M q'' + D q' + K q = B u, y = C q``, sparse.

    State ``[q; q']``: ``E = diag(I, M)``, ``A = [[0, I], [-K, -D]]``,
    ``B = [0; B]``, ``C = [C, 0]``; nothing is inverted or densified.

    Parameters
    ----------
    M, K : sparse matrix or array_like
        Mass and stiffness, ``(nq, nq)``; ``M`` nonsingular.
    D : sparse matrix or array_like or None
        Damping, ``(nq, nq)``; zero when ``None``.
    B : array_like
        ``(nq, m)`` force input.
    C : array_like
        ``(p, nq)`` displacement output.

    Returns
    -------
    SparseStateSpace
        Of order ``2 nq``.

    Raises
    ------
    ShapeError
        For inconsistent sizes.
    WingromError
        If ``M`` is singular.

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> one = sp.identity(1)
    >>> g = second_order(one, 0.2 * one, 4 * one, [[1.0]], [[1.0]])
    >>> g.n, round(float(g.freqresp([0.0])[0, 0, 0].real), 12)
    (2, 0.25)
    """
    M = _sparse_square(M, "M")
    nq = M.shape[0]
    K = _sparse_square(K, "K", nq)
    Dm = sp.csc_matrix((nq, nq)) if D is None else _sparse_square(D, "D", nq)
    Bq = real_matrix(B, "B")
    Cq = real_matrix(C, "C")
    if Bq.shape[0] != nq:
        raise ShapeError(f"B: must have nq={nq} rows (M is {nq}x{nq}), got shape {Bq.shape}")
    if Cq.shape[1] != nq:
        raise ShapeError(f"C: must have nq={nq} columns (M is {nq}x{nq}), got shape {Cq.shape}")
    eye = sp.identity(nq, format="csc")
    A = sp.bmat([[None, eye], [-K, -Dm]], format="csc")
    E = sp.block_diag([eye, M], format="csc")
    return SparseStateSpace(
        A, np.vstack([np.zeros_like(Bq), Bq]), np.hstack([Cq, np.zeros_like(Cq)]), E=E
    )


def coupled_part(sys: SparseStateSpace) -> tuple[SparseStateSpace, np.ndarray]:
    """The states that connect an input to an output, and their indices: an exact cut.

    The undirected graph of the pattern of ``|A| + |E|`` (and transposes) splits the
    states into connected components that share no equation; a component that no input
    reaches (zero rows of ``B``) or no output sees (zero columns of ``C``) is decoupled
    from the transfer function for every value of the entries, so keeping the components
    touched by both gives the same ``C (s E - A)^{-1} B + D`` without a rounding error.
    The many-section wing's in-plane bending and extension are such components: 3000 of
    its 7000 states, and the stiffest (its largest poles, about ``1e7`` rad/s).

    Parameters
    ----------
    sys : SparseStateSpace
        The system.

    Returns
    -------
    part : SparseStateSpace
        The kept states' subsystem (``sys`` itself when nothing is cut).
    index : ndarray
        The kept states, ascending (``part.A = sys.A[index][:, index]``).

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> g = SparseStateSpace(sp.diags([-1.0, -2.0, -3.0]), [[1.0], [1.0], [0.0]], [[1.0, 0.0, 1.0]])
    >>> part, index = coupled_part(g)
    >>> index.tolist(), part.n
    ([0], 1)
    """
    from scipy.sparse.csgraph import connected_components

    A, E = sys.A, sys.E_or_identity
    pattern = (abs(A) + abs(A.T) + abs(E) + abs(E.T)).tocsr()
    _, label = connected_components(pattern, directed=False)
    driven = np.unique(label[np.any(sys.B != 0, axis=1)])
    seen = np.unique(label[np.any(sys.C != 0, axis=0)])
    index = np.flatnonzero(np.isin(label, np.intersect1d(driven, seen)))
    if index.size == sys.n:
        return sys, index
    return (
        SparseStateSpace(
            A[index][:, index],
            sys.B[index],
            sys.C[:, index],
            sys.D,
            None if sys.E is None else sys.E[index][:, index],
            input_names=sys.input_names,
            output_names=sys.output_names,
        ),
        index,
    )
