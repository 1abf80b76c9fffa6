"""Real Schur form of ``A``, computed once per system and reused by every solver.

:class:`SchurForm` holds ``A = D U T U^T D^{-1}`` (diagonal balancing ``D`` from LAPACK
``gebal``, real Schur factor ``T``), its eigenvalues read off ``T``, the complex Schur
form and the eigenvector basis of the complex factor. Lyapunov solves
(:mod:`wingrom.lti.lyapunov`), band functions ``S(omega)`` (:mod:`wingrom.lti.bands`)
and frequency responses all start from this one factorisation.

References
----------
Higham, N. J. (2008) Functions of Matrices: Theory and Computation. SIAM (Sec. 4.5,
diagonalisation and its conditioning).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla

from ..errors import UnstableSystemError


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


@dataclass(frozen=True, eq=False)
class SchurForm:
    """Real Schur factorisation of a diagonally balanced ``A``.

    ``A = D U T U^T D^{-1}`` with ``D = diag(d)`` from LAPACK ``gebal`` (scaling only, no
    permutation). The scaling keeps badly scaled first-order structural models (unit
    blocks beside ``omega^2 ~ 1e10``) accurate: an orthogonal Schur basis of the
    unscaled matrix would mix those scales. Users of the form map ``B -> D^{-1} B``,
    ``C -> C D`` and results back.

    Attributes
    ----------
    T : ndarray
        Quasi-upper-triangular real Schur factor (1x1 and 2x2 diagonal blocks).
    U : ndarray
        Orthogonal Schur basis of the balanced matrix ``D^{-1} A D``.
    d : ndarray
        Diagonal of the balancing ``D`` (powers of 2, so the scaling is exact).

    References
    ----------
    Golub, G. H. and Van Loan, C. F. (2013) Matrix Computations, 4th ed., Ch. 7 (the
    real Schur form and balancing).

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[-1.0, 400.0], [-0.01, -1.0]])
    >>> sf = SchurForm.of(A)
    >>> D = np.diag(sf.d)
    >>> bool(np.allclose(D @ sf.U @ sf.T @ sf.U.T @ np.linalg.inv(D), A))
    True
    """

    T: np.ndarray
    U: np.ndarray
    d: np.ndarray

    @classmethod
    def of(cls, A: np.ndarray) -> SchurForm:
        """Factorise ``A``: diagonal balancing (LAPACK gebal, no permutation), then Schur.

        Parameters
        ----------
        A : ndarray
            Real square matrix (not checked here; :class:`StateSpace` validates it).

        Returns
        -------
        SchurForm
            The factorisation (empty for a ``0 x 0`` matrix).

        Examples
        --------
        >>> import numpy as np
        >>> SchurForm.of(np.diag([-1.0, -2.0])).n
        2
        """
        A = np.asarray(A, dtype=float)
        if A.size == 0:
            return cls(np.zeros((0, 0)), np.zeros((0, 0)), np.ones(0))
        Ab, (d, _) = sla.matrix_balance(A, permute=False, separate=True)
        T, U = sla.schur(Ab, output="real", check_finite=False)
        return cls(T, U, np.asarray(d, dtype=float))

    @property
    def n(self) -> int:
        """Order of ``A``.

        Returns
        -------
        int
            Number of rows of ``T``.

        Examples
        --------
        >>> import numpy as np
        >>> SchurForm.of(-np.eye(3)).n
        3
        """
        return self.T.shape[0]

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``A`` read off the quasi-triangular ``T`` (2x2 blocks in closed form).

        Returns
        -------
        ndarray
            Complex eigenvalues in the order of the diagonal of ``T``; a complex pair
            as ``(a + j b, a - j b)``.

        Examples
        --------
        >>> import numpy as np
        >>> SchurForm.of(np.array([[-1.0, 4.0], [-1.0, -1.0]])).eigenvalues
        array([-1.+2.j, -1.-2.j])
        """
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
        """Upper-triangular complex Schur form ``(Tc, Z)`` of the balanced matrix.

        ``D^{-1} A D = Z Tc Z^H`` (``D = diag(d)``); each 2x2 block of ``T`` is
        triangularised by one complex Givens rotation (as :func:`scipy.linalg.rsf2csf`).

        Returns
        -------
        Tc : ndarray
            Complex upper-triangular factor, eigenvalues on its diagonal.
        Z : ndarray
            Unitary basis.

        Examples
        --------
        >>> import numpy as np
        >>> A = np.array([[-1.0, 400.0], [-0.01, -1.0]])
        >>> sf = SchurForm.of(A)
        >>> Tc, Z = sf.complex_form
        >>> D = np.diag(sf.d)
        >>> bool(np.allclose(D @ Z @ Tc @ Z.conj().T @ np.linalg.inv(D), A))
        True
        """
        if self.n == 0:
            return np.zeros((0, 0), complex), np.zeros((0, 0), complex)
        return _rsf2csf(self.T, self.U)

    @cached_property
    def eigenbasis(self) -> tuple[np.ndarray, np.ndarray, float]:
        """Eigenvectors of the complex Schur factor, by back substitution (as LAPACK ZTREVC).

        Returns
        -------
        lam : ndarray
            Eigenvalues, the diagonal of ``Tc``.
        V : ndarray
            Column-normalised upper-triangular eigenvectors, ``Tc V = V diag(lam)``.
        cond : float
            LAPACK TRCON estimate of the 1-norm condition number of ``V`` (``inf`` if
            defective); :func:`~wingrom.lti.bands.band_apply` uses ``V`` only when it
            is at most 1e7.

        References
        ----------
        Higham, N. J. (2008) Functions of Matrices, Sec. 4.5.

        Examples
        --------
        >>> import numpy as np
        >>> sf = SchurForm.of(np.array([[-1.0, 4.0], [-1.0, -1.0]]))
        >>> lam, V, cond = sf.eigenbasis
        >>> Tc = sf.complex_form[0]
        >>> bool(np.allclose(Tc @ V, V * lam)), bool(1.0 <= cond < 10.0)
        (True, True)
        """
        return _triu_eigenvectors(self.complex_form[0])

    @cached_property
    def transposed(self) -> SchurForm:
        """Real Schur form of ``A^T``: ``A^T = (U J)(J T^T J)(U J)^T`` with ``J`` the reversal.

        Lets observability equations run through the same (faster) SB03OD path as
        controllability ones, with no second factorisation.

        Returns
        -------
        SchurForm
            The form of ``A^T`` (balancing ``1 / d``).

        Examples
        --------
        >>> import numpy as np
        >>> A = np.array([[-1.0, 400.0], [-0.01, -2.0]])
        >>> t = SchurForm.of(A).transposed
        >>> D = np.diag(t.d)
        >>> bool(np.allclose(D @ t.U @ t.T @ t.U.T @ np.linalg.inv(D), A.T))
        True
        """
        return SchurForm(
            np.ascontiguousarray(self.T.T[::-1, ::-1]),
            np.ascontiguousarray(self.U[:, ::-1]),
            1.0 / self.d,
        )

    def require_stable(self, what: str = "A") -> None:
        """Raise :class:`UnstableSystemError` unless every eigenvalue has Re < 0.

        Parameters
        ----------
        what : str
            Name of the matrix in the error message (e.g. ``"sys.A"``).

        Raises
        ------
        UnstableSystemError
            If an eigenvalue has a non-negative real part; the message counts them.

        Examples
        --------
        >>> import numpy as np
        >>> SchurForm.of(np.diag([-1.0, 0.5])).require_stable("sys.A")
        Traceback (most recent call last):
        ...
        wingrom.errors.UnstableSystemError: sys.A: has 1 eigenvalue(s) with ...
        """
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
