"""Gramians through Cholesky factors, on one Schur factorisation of ``A``.

Everything here works from a single real Schur form ``A = U T U^T``
(:class:`SchurForm`), computed once per system:

* :func:`lyap_chol` solves the stable Lyapunov equations for Cholesky factors with
  Hammarling's method (SLICOT ``SB03OD`` through slycot, ``FACT='F'`` so the Schur
  form is reused). Gramians are never formed and then square-rooted.
* :func:`band_integral` evaluates the Gawronski-Juang matrix
  ``S(omega) = (1/2pi) int_{-omega}^{omega} (j nu I - A)^{-1} d nu`` (paper eq 7)
  for one band or a union of bands, as ``S = (1/pi) Im log(j omega I - A)``.
  The logarithm is taken of the *triangular* complex Schur factor by the
  inverse scaling-and-squaring algorithm of Al-Mohy and Higham (2012), which,
  unlike a Parlett recurrence, is unaffected by the repeated eigenvalues of a
  wing's aerodynamic lag states.
* :func:`band_apply` applies it to ``B`` and ``C^T`` without forming it.
* :func:`split_rhs` splits the indefinite right-hand side
  ``S B B^T + B B^T S^T`` (paper eq 8 in Lyapunov form) into
  ``B+ B+^T - B- B-^T`` from a QR factorisation of ``[B, S B]`` and a
  ``2m x 2m`` symmetric eigenproblem (Gugercin and Antoulas 2004, Sec. 5).

References
----------
Hammarling, S. J. (1982) Numerical solution of the stable, non-negative definite
Lyapunov equation. IMA J. Numer. Anal. 2, 303-323.
Gawronski, W. and Juang, J.-N. (1990) Model reduction in limited time and
frequency intervals. Int. J. Systems Sci. 21(2), 349-376.
Gugercin, S. and Antoulas, A. C. (2004) A survey of model reduction by balanced
truncation and some new results. Int. J. Control 77(8), 748-766.
Al-Mohy, A. H. and Higham, N. J. (2012) Improved inverse scaling and squaring
algorithms for the matrix logarithm. SIAM J. Sci. Comput. 34(4), C153-C169.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla
import slycot

from .errors import BandError, NonFiniteError, UnstableSystemError

try:  # the algorithm behind scipy.linalg.logm, without its expm-based error estimate
    from scipy.linalg._matfuncs_inv_ssq import _logm as _logm_impl
except ImportError:  # pragma: no cover - future SciPy layouts

    def _logm_impl(a: np.ndarray) -> np.ndarray:
        return sla.logm(a)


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
        """Eigenvalues of ``A`` read off the quasi-triangular ``T``."""
        T = self.T
        n = T.shape[0]
        ev = np.empty(n, dtype=complex)
        i = 0
        while i < n:
            if i + 1 < n and T[i + 1, i] != 0.0:
                ev[i : i + 2] = np.linalg.eigvals(T[i : i + 2, i : i + 2])
                i += 2
            else:
                ev[i] = T[i, i]
                i += 1
        return ev

    @cached_property
    def complex_form(self) -> tuple[np.ndarray, np.ndarray]:
        """Upper-triangular complex Schur form ``(Tc, Z)`` with ``A = Z Tc Z^H``."""
        if self.n == 0:
            return np.zeros((0, 0), complex), np.zeros((0, 0), complex)
        return sla.rsf2csf(self.T, self.U, check_finite=False)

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


def lyap_chol(sf: SchurForm, B: np.ndarray, *, observability: bool = False) -> np.ndarray:
    """Cholesky factor ``R`` of a stable Lyapunov solution, using the Schur form.

    Controllability (default): ``A P + P A^T + B B^T = 0`` and ``P = R R^T``.
    Observability: ``A^T Q + Q A + C^T C = 0`` (pass ``C``, shape ``(p, n)``) and
    ``Q = R R^T``. ``R`` is ``n x n``; computed by Hammarling's method (SLICOT SB03OD,
    ``FACT='F'``) on the given Schur form, never from an explicitly formed Gramian.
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
    m = rhs.shape[1]
    if m == 0 or not np.any(rhs):
        return np.zeros((n, n))
    if m > n:  # B B^T = R^T R with R from a QR of B^T: same equation, n columns
        rhs = sla.qr(rhs.T, mode="r", check_finite=False)[0][:n].T
        m = n
    rhs = rhs / sf.d[:, None]
    work = np.zeros((n, n), order="F")
    work[:, :m] = rhs
    U, scale, _ = slycot.sb03od(
        n, m, np.array(sf.T, order="F"), np.array(sf.U, order="F"), work, "C", fact="F", trans="T"
    )
    R = (sf.d[:, None] * np.triu(U[:n, :n])) / scale  # trans='T': P = U U^T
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
    sf: SchurForm, bands: Sequence[Band], X: np.ndarray, Y: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(S_Omega X, S_Omega^T Y)`` for thin real ``X, Y``, without forming ``S_Omega``.

    Same definition as :func:`band_integral`; one triangular logarithm per band edge
    serves both products, each applied in ``O(n^2 m)``.
    """
    sf.require_stable()
    n = sf.n
    Tc, Z = sf.complex_form
    # S = D S~ D^{-1}, S^T = D^{-1} S~^T D, S~ = Im(Z L Z^H)/pi, S~^T = Im(conj(Z) L^T Z^T)/pi
    Xs = np.asarray(X, dtype=float).reshape(n, -1) / sf.d[:, None]
    Ys = np.asarray(Y, dtype=float).reshape(n, -1) * sf.d[:, None]
    ax, ay = np.zeros_like(Xs), np.zeros_like(Ys)
    eye = np.eye(n)
    for w1, w2 in bands:
        for w, sign in ((w2, 1.0), (w1, -1.0)):
            if w == 0.0:
                continue
            if np.isinf(w):
                ax += sign * 0.5 * Xs
                ay += sign * 0.5 * Ys
                continue
            Lt = _logm_impl(1j * w * eye - Tc)
            if not np.all(np.isfinite(Lt)):
                raise NonFiniteError(f"band: matrix logarithm failed at w={w:g} rad/s")
            ax += sign * (Z @ (Lt @ (Z.conj().T @ Xs))).imag / np.pi
            ay += sign * (Z.conj() @ (Lt.T @ (Z.T @ Ys))).imag / np.pi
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
