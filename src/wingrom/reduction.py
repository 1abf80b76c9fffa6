"""Balanced, frequency-limited and modal model reduction (paper Section III).

:class:`Balancer` computes the Cholesky factors of a Gramian pair once and then
returns reduced models of any order by truncation (eq 19) or singular
perturbation (eq 20). Methods:

``"bt"``
    Moore (1981) balanced truncation with the infinite Gramians.
``"flbt"``
    Gawronski and Juang (1990) frequency-limited Gramians
    ``P_Omega = S P + P S^*``, ``Q_Omega = S^* Q + Q S`` (eqs 7-9). They may be
    indefinite; then their matrix absolute values are balanced, an
    :class:`~wingrom.errors.IndefiniteGramianWarning` is issued and
    :attr:`Balancer.inertia` reports the signs. Stability is not guaranteed.
``"mflmr"``
    Gugercin and Antoulas (2004, Sec. 5): the indefinite right-hand sides
    ``S B B^T + B B^T S^*`` and ``S^* C^T C + C^T C S`` of the frequency-limited
    Lyapunov equations are replaced by their absolute values ``B^ B^T`` and
    ``C^T C^``, so both modified Gramians are Lyapunov solutions with ``A``: definite,
    and every truncated or residualised order is stable. An a-priori bound
    ``||G - G_r||_inf <= 2 ||K|| ||L|| sum_{k>r} sigma_k`` (``B = B^ L``, ``C = K C^``)
    holds. This is what the paper's source defines.
``"mflmr-seed"``
    The paper's literal step 6 (eqs 10-11): eigen-decompose the frequency-limited
    *Gramians* ``W_c(Omega), W_o(Omega)`` themselves and use
    ``B^ = M |Lambda|^{1/2}``, ``C^ = |Delta|^{1/2} N^T`` as inputs of eq 12. Also
    guaranteed stable (the Gramians of eq 12 are Lyapunov solutions with ``A``), but
    with no error bound; kept to reproduce the paper.

All variants work from the Cholesky factors of the Gramians (square-root
balancing; optionally balancing-free square-root for truncation, Varga 1991) and
from one Schur factorisation of ``A``.

References
----------
Moore, B. C. (1981) IEEE Trans. Automat. Control 26(1), 17-32.
Gawronski, W. and Juang, J.-N. (1990) Int. J. Systems Sci. 21(2), 349-376.
Gugercin, S. and Antoulas, A. C. (2004) Int. J. Control 77(8), 748-766.
Liu, Y. and Anderson, B. D. O. (1989) Singular perturbation approximation of
balanced systems. Int. J. Control 50(4), 1379-1405.
Varga, A. (1991) Balancing-free square-root algorithm for computing singular
perturbation approximations. Proc. 30th IEEE CDC, 1062-1065.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla

from ._checks import integer, positive_float
from .errors import IndefiniteGramianWarning, MethodError, OrderError, RankError, WingromError
from .lyapunov import (
    SchurForm,
    band_apply,
    lyap_chol,
    parse_bands,
    signed_split,
    split_rhs,
)
from .projection import empirical_factors, irka
from .system import StateSpace

GRAMIAN_METHODS = ("bt", "flbt", "mflmr", "mflmr-seed", "bpod")
METHODS = (*GRAMIAN_METHODS, "modal", "irka")
ELIMINATIONS = ("truncate", "spa")


def _check_sys(sys: Any) -> StateSpace:
    if isinstance(sys, StateSpace):
        return sys
    if hasattr(sys, "A") and hasattr(sys, "B") and hasattr(sys, "C"):
        return StateSpace.from_control(sys)
    raise WingromError(f"sys: expected a wingrom.StateSpace, got {type(sys).__name__}")


def _check_method(method: str, allowed: tuple[str, ...]) -> str:
    if not isinstance(method, str) or method.lower() not in allowed:
        raise MethodError(f"method: unknown method {method!r}; choose one of {', '.join(allowed)}")
    return method.lower()


def _check_elimination(elimination: str) -> str:
    if not isinstance(elimination, str) or elimination.lower() not in ELIMINATIONS:
        raise MethodError(
            f"elimination: unknown value {elimination!r}; use 'truncate' (eq 19) or 'spa' (eq 20)"
        )
    return elimination.lower()


def _check_full_rank(M: np.ndarray, name: str) -> None:
    s = np.linalg.svd(M, compute_uv=False)
    if s.size and s[-1] <= max(M.shape) * np.finfo(float).eps * s[0]:
        raise RankError(
            f"{name}: is rank deficient (singular values {s[0]:.3g} ... {s[-1]:.3g}); "
            f"remove redundant {'inputs' if name == 'B' else 'outputs'} (dependent columns) first"
        )
    if s.size and s[0] == 0:
        raise RankError(
            f"{name}: is zero; the system has no {'inputs' if name == 'B' else 'outputs'}"
        )


def _svd(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Thin SVD by LAPACK GESDD (SciPy's build: faster here than NumPy's), GESVD if it fails."""
    try:
        return sla.svd(M, full_matrices=False, check_finite=False, lapack_driver="gesdd")
    except np.linalg.LinAlgError:  # pragma: no cover - GESDD's rare non-convergence
        return sla.svd(M, full_matrices=False, check_finite=False, lapack_driver="gesvd")


def _absolute_factor(
    Zp: np.ndarray, Zn: np.ndarray, rtol: float
) -> tuple[np.ndarray, tuple[int, int]]:
    """Factor ``F`` with ``F F^T = |Zp Zp^T - Zn Zn^T|`` and the inertia (n+, n-).

    From the factors (:func:`~wingrom.lyapunov.signed_split`): the difference is never formed.
    """
    sig = np.concatenate([np.ones(Zp.shape[1]), -np.ones(Zn.shape[1])])
    P, N = signed_split(np.hstack([Zp, Zn]), np.diag(sig), rtol=rtol)
    return np.hstack([P, N]), (P.shape[1], N.shape[1])


@dataclass(frozen=True, eq=False)
class GramianFactors:
    """Cholesky-type factors with ``P = Zc Zc^T`` and ``Q = Zo Zo^T``.

    Given as dense ``n x n`` arrays, or (``bt``, ``mflmr``) as the triangular factors
    ``Sc, So`` in the Schur basis ``sf`` of :func:`~wingrom.lyapunov.lyap_chol`, from which
    ``Zo^T Zc = So^T J Sc`` and the few projection columns are formed without ever
    building the dense factors.
    """

    Zc_dense: np.ndarray | None = None
    Zo_dense: np.ndarray | None = None
    L: np.ndarray | None = None  # B = Bhat @ L (modified methods)
    K: np.ndarray | None = None  # C = K @ Chat
    Sc: np.ndarray | None = None
    So: np.ndarray | None = None
    sf: SchurForm | None = None

    def zc_times(self, V: np.ndarray) -> np.ndarray:
        if self.Sc is None:
            return self.Zc_dense @ V
        return self.sf.d[:, None] * (self.sf.U @ (self.Sc @ V))

    def zo_times(self, V: np.ndarray) -> np.ndarray:
        if self.So is None:
            return self.Zo_dense @ V
        return (self.sf.U @ (self.So @ V)[::-1]) / self.sf.d[:, None]

    def cross(self) -> np.ndarray:
        """``Zo^T Zc`` (its singular values are the Hankel singular values)."""
        if self.Sc is None:
            return self.Zo_dense.T @ self.Zc_dense
        return self.So.T @ self.Sc[::-1]

    @property
    def Zc(self) -> np.ndarray:
        return self.zc_times(np.eye(self.sf.n)) if self.Zc_dense is None else self.Zc_dense

    @property
    def Zo(self) -> np.ndarray:
        return self.zo_times(np.eye(self.sf.n)) if self.Zo_dense is None else self.Zo_dense


class Balancer:
    """Balanced reduction of a stable LTI system with a chosen Gramian pair.

    Parameters
    ----------
    sys : StateSpace
        Asymptotically stable system.
    method : {"bt", "flbt", "mflmr", "mflmr-seed", "bpod"}
        Gramian pair (see the module docstring for the definitions and the sources);
        ``"bpod"`` balances the empirical Gramians of impulse-response snapshots
        (balanced POD, Rowley 2005; :func:`wingrom.projection.empirical_factors`).
    band : (w1, w2) or list of (w1, w2), optional
        Frequency band(s) in rad/s for the frequency-limited methods; ``w2`` may be
        ``inf``. Required for every method but ``"bt"``.
    rank_tol : float, optional
        Relative tolerance on the Hankel singular values: states with
        ``sigma_k <= rank_tol * sigma_1`` are numerically uncontrollable or
        unobservable and are never kept. Default ``n * eps``.
    equilibrate : bool
        First scale the states by a diagonal similarity that balances the norms of the
        rows and columns of ``[[A, B], [C, 0]]`` (SLICOT TB01ID, as ``EQUIL='S'`` in
        AB09AD). The transfer function and the HSVs are unchanged; second-order
        structural models (entries ``omega^2`` up to 1e10 beside ones) need it.
    snapshot_times : array, optional
        ``"bpod"`` only: uniform snapshot times from 0 (default
        :func:`wingrom.projection.default_snapshot_times`).

    Attributes
    ----------
    hsv : ndarray
        Hankel singular values of the chosen Gramian pair, descending.
    nmin : int
        Numerically minimal order: the number of ``hsv`` above the tolerance.
    inertia : dict or None
        For ``"flbt"``: ``{"controllability": (n+, n-), "observability": (n+, n-)}``.

    Examples
    --------
    >>> bal = Balancer(sys, method="mflmr", band=(0.0, 2 * np.pi * 150))  # doctest: +SKIP
    >>> rom = bal.reduce(10, elimination="spa")                             # doctest: +SKIP
    """

    def __init__(
        self,
        sys: Any,
        method: str = "bt",
        band: Any = None,
        *,
        rank_tol: float | None = None,
        equilibrate: bool = True,
        snapshot_times: Any = None,
    ) -> None:
        self.sys = _check_sys(sys)
        self.method = _check_method(method, GRAMIAN_METHODS)
        n = self.sys.n
        if n == 0:
            raise OrderError("sys: has no states; nothing to reduce")
        self.rank_tol = (
            n * np.finfo(float).eps if rank_tol is None else positive_float(rank_tol, "rank_tol")
        )
        if self.method in ("bt", "bpod"):
            if band is not None:
                raise MethodError(
                    f"band: method {self.method!r} uses infinite-horizon Gramians; drop band "
                    "or use 'mflmr'"
                )
            self.bands = None
        else:
            self.bands = parse_bands(band)
        _check_full_rank(self.sys.B, "B")
        _check_full_rank(self.sys.C, "C")
        if snapshot_times is not None and self.method != "bpod":
            raise MethodError("snapshot_times: only method 'bpod' uses snapshots")
        self.snapshot_times = snapshot_times
        self._work = self.sys.equilibrated if equilibrate else self.sys
        self.schur: SchurForm = self._work.schur  # the one factorisation every solve reuses
        self.schur.require_stable("sys.A")
        self.inertia: dict[str, tuple[int, int]] | None = None
        self.factors = self._factors()
        U, s, Vt = _svd(self.factors.cross())
        self._U, self._V = U, Vt.T
        self.hsv: np.ndarray = s
        self.nmin = int(np.sum(s > self.rank_tol * s[0])) if s.size and s[0] > 0 else 0
        self._balanced: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    # ---------------------------------------------------------------- factors
    def _factors(self) -> GramianFactors:
        sf, B, C = self.schur, self._work.B, self._work.C
        if self.method == "bt":
            return GramianFactors(
                Sc=lyap_chol(sf, B, schur_coordinates=True),
                So=lyap_chol(sf, C, observability=True, schur_coordinates=True),
                sf=sf,
            )
        if self.method == "bpod":
            return GramianFactors(*empirical_factors(self._work, self.snapshot_times))
        # Indefinite right-hand sides of the frequency-limited Lyapunov equations:
        #   A P + P A^T + (S B B^T + B B^T S^T) = 0,  A^T Q + Q A + (S^T C^T C + C^T C S) = 0
        SB, SC = band_apply(sf, self.bands, B, C.T)
        Pc, Nc = split_rhs(SB, B)
        Po, No = split_rhs(SC, C.T)
        if self.method == "mflmr":
            Bh = np.hstack([Pc, Nc])
            Ch = np.hstack([Po, No]).T
            # The columns of B^ (and the rows of C^) are mutually orthogonal (scaled
            # eigenvectors from split_rhs), so the least-squares L and K are projections.
            L = (Bh.T @ B) / np.sum(Bh * Bh, axis=0)[:, None]
            K = (C @ Ch.T) / np.sum(Ch * Ch, axis=1)[None, :]
            if np.linalg.norm(Bh @ L - B) > 1e-8 * np.linalg.norm(B):
                L = None  # range(B) not inside range(B^): no a-priori bound
            if np.linalg.norm(K @ Ch - C) > 1e-8 * np.linalg.norm(C):
                K = None
            return GramianFactors(
                L=L,
                K=K,
                Sc=lyap_chol(sf, Bh, schur_coordinates=True),
                So=lyap_chol(sf, Ch, observability=True, schur_coordinates=True),
                sf=sf,
            )
        # flbt and mflmr-seed need the frequency-limited Gramians themselves
        rt = self.rank_tol
        Fc, ic = _absolute_factor(lyap_chol(sf, Pc), lyap_chol(sf, Nc), rt)
        Fo, io = _absolute_factor(
            lyap_chol(sf, Po.T, observability=True), lyap_chol(sf, No.T, observability=True), rt
        )
        if self.method == "flbt":
            self.inertia = {"controllability": ic, "observability": io}
            if ic[1] or io[1]:
                warnings.warn(
                    f"Gawronski-Juang frequency-limited Gramians are indefinite (controllability "
                    f"n+/n- = {ic}, observability {io}); balancing their absolute values, the "
                    "reduced model may be unstable. Use method='mflmr' for guaranteed stability.",
                    IndefiniteGramianWarning,
                    stacklevel=3,
                )
            return GramianFactors(Fc, Fo)
        # mflmr-seed: eq 11 inputs from the eigen-decomposed Gramians, then eq 12
        return GramianFactors(lyap_chol(sf, Fc), lyap_chol(sf, Fo.T, observability=True))

    # ------------------------------------------------------------- reduction
    def _resolve_order(self, order: Any, tol: Any, energy: Any) -> int:
        given = sum(x is not None for x in (order, tol, energy))
        if given != 1:
            raise OrderError("order: give exactly one of order=, tol= or energy=")
        n = self.sys.n
        if order is not None:
            r = integer(order, "order")
            if not 1 <= r <= n - 1:
                raise OrderError(f"order: must satisfy 1 <= order <= n-1 = {n - 1}, got {r}")
        elif tol is not None:
            tol = positive_float(tol, "tol")
            if self.method not in ("bt", "mflmr") or self.error_bound(1) is None:
                raise OrderError(
                    f"tol: method {self.method!r} has no a-priori error bound; use energy= instead"
                )
            cands = [r for r in range(1, min(self.nmin, n - 1) + 1) if self.error_bound(r) <= tol]
            if not cands:
                raise OrderError(f"tol: no order below n reaches the bound {tol:g}")
            r = cands[0]
        else:
            energy = positive_float(energy, "energy")
            if energy >= 1:
                raise OrderError("energy: must lie in (0, 1), the share of the HSV sum to keep")
            cum = np.cumsum(self.hsv) / np.sum(self.hsv)
            r = int(np.searchsorted(cum, energy) + 1)
            if r >= n:
                raise OrderError(f"energy: keeping {energy:g} of the HSV sum needs all {n} states")
        if r > self.nmin:
            raise OrderError(
                f"order: {r} exceeds the numerically minimal order {self.nmin} of this system "
                f"(Hankel singular values below rank_tol={self.rank_tol:.2g} x sigma_1 carry no "
                f"information); choose order <= {self.nmin}"
            )
        return r

    def projection(self, order: int) -> tuple[np.ndarray, np.ndarray]:
        """Square-root balancing matrices ``(W, T)`` of the leading ``order`` states.

        ``T = Zc V_r S_r^{-1/2}``, ``W = Zo U_r S_r^{-1/2}`` with ``W^T T = I`` (eq 15).
        """
        r = order
        d = 1.0 / np.sqrt(self.hsv[:r])
        T = self.factors.zc_times(self._V[:, :r]) * d
        W = self.factors.zo_times(self._U[:, :r]) * d
        return W, T

    def balanced_realization(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Square-root balanced realisation ``(A_b, B_b, C_b)`` of the minimal part (eq 16).

        Of order :attr:`nmin`; computed once. Truncation keeps its leading block and
        singular perturbation (eq 20) residualises its trailing states.
        """
        if self._balanced is None:
            W, T = self.projection(self.nmin)
            w = self._work
            self._balanced = (W.T @ w.A @ T, W.T @ w.B, w.C @ T)
        return self._balanced

    def reduce(
        self,
        order: int | None = None,
        *,
        tol: float | None = None,
        energy: float | None = None,
        elimination: str = "truncate",
        balancing: str = "sr",
    ) -> StateSpace:
        """Reduced model of the given order.

        Parameters
        ----------
        order : int
            Reduced order, ``1 <= order <= nmin`` (at most ``n - 1``).
        tol : float
            Instead of ``order``: the smallest order whose a-priori H-infinity error bound
            (:meth:`error_bound`) is at most ``tol`` (``"bt"`` and ``"mflmr"``).
        energy : float
            Instead of ``order``: the smallest order keeping this share of the HSV sum.
        elimination : {"truncate", "spa"}
            Truncation (eq 19; ``D`` unchanged) or singular perturbation (eq 20, from the
            balanced realisation of the numerically minimal part; matches the DC gain).
        balancing : {"sr", "bfsr"}
            Square-root (balanced result) or balancing-free square-root (Varga 1991;
            same transfer function, better conditioned basis). Truncation only.
        """
        r = self._resolve_order(order, tol, energy)
        elim = _check_elimination(elimination)
        if balancing not in ("sr", "bfsr"):
            raise MethodError(f"balancing: unknown value {balancing!r}; use 'sr' or 'bfsr'")
        A, B, C, D = self._work.A, self._work.B, self._work.C, self._work.D
        if elim == "truncate" and balancing == "bfsr":
            W, T = self.projection(r)
            T = sla.qr(T, mode="economic")[0]
            W = sla.qr(W, mode="economic")[0]
            E = W.T @ T
            Ar, Br = np.linalg.solve(E, W.T @ A @ T), np.linalg.solve(E, W.T @ B)
            Cr, Dr = C @ T, D.copy()
        elif elim == "truncate":  # eq 19: the leading block of the balanced realisation
            W, T = self.projection(r)
            Ar, Br, Cr, Dr = W.T @ A @ T, W.T @ B, C @ T, D.copy()
        elif r == self.nmin:  # nothing to residualise
            Ab, Bb, Cb = self.balanced_realization()
            Ar, Br, Cr, Dr = Ab, Bb, Cb, D.copy()
        else:
            Ab, Bb, Cb = self.balanced_realization()
            A11, A12 = Ab[:r, :r], Ab[:r, r:]
            A21, A22 = Ab[r:, :r], Ab[r:, r:]
            lu = sla.lu_factor(A22, check_finite=False)
            X = sla.lu_solve(lu, np.hstack([A21, Bb[r:]]), check_finite=False)
            XA, XB = X[:, :r], X[:, r:]
            Ar = A11 - A12 @ XA
            Br = Bb[:r] - A12 @ XB
            Cr = Cb[:, :r] - Cb[:, r:] @ XA
            Dr = D - Cb[:, r:] @ XB
        rom = StateSpace(
            Ar,
            Br,
            Cr,
            Dr,
            input_names=self.sys.input_names,
            output_names=self.sys.output_names,
        )
        rom.meta.update(
            method=self.method, order=r, elimination=elim, bands=self.bands, hsv=self.hsv[:r].copy()
        )
        return rom

    def error_bound(self, order: int) -> float | None:
        """A-priori H-infinity error bound of the order-``order`` model, or ``None``.

        ``"bt"``: ``2 sum_{k>r} sigma_k`` (Enns 1984, Glover 1984; also for SPA).
        ``"mflmr"``: ``2 ||K|| ||L|| sum_{k>r} sigma_k`` (Gugercin and Antoulas 2004,
        Theorem 5.1), valid when ``B = B^ L`` and ``C = K C^``. The frequency-limited
        ``"flbt"`` and the paper-literal ``"mflmr-seed"`` have no such bound.
        """
        r = integer(order, "order", low=0, high=self.sys.n)
        tail = 2.0 * float(np.sum(self.hsv[r:]))
        if self.method == "bt":
            return tail
        if self.method == "mflmr" and self.factors.L is not None and self.factors.K is not None:
            return tail * np.linalg.norm(self.factors.L, 2) * np.linalg.norm(self.factors.K, 2)
        return None


def modal_reduce(
    sys: Any, order: int, band: Any = None, *, elimination: str = "truncate"
) -> StateSpace:
    """Modal truncation keeping the ``order`` most dominant modes in ``band``.

    Dominance of mode ``lambda_i`` with residue ``R_i = (C v_i)(w_i^H B)`` is
    ``||R_i||_2 / min_{w in band} |j w - lambda_i|`` (the peak of its contribution in
    the band; Davison 1966, Varga 1995). Complex pairs are kept together, so ``order``
    must not split one. The kept modes are separated from the rest by a reordered real
    Schur form and a Sylvester equation (no eigenvector basis is used for the model);
    ``elimination="spa"`` adds the static gain of the discarded modes to ``D``.
    """
    sys = _check_sys(sys)
    n = sys.n
    r = integer(order, "order")
    if not 1 <= r <= n - 1:
        raise OrderError(f"order: must satisfy 1 <= order <= n-1 = {n - 1}, got {r}")
    elim = _check_elimination(elimination)
    bands = parse_bands(band) if band is not None else [(0.0, np.inf)]
    sys.schur.require_stable("sys.A")
    lam, W, V = sla.eig(sys.A, left=True, right=True)
    CV = sys.C @ V
    WB = W.conj().T @ sys.B
    scale = np.einsum("ij,ij->j", W.conj(), V)  # w_i^H v_i
    dom = np.empty(n)
    for i in range(n):
        R = np.outer(CV[:, i], WB[i]) / scale[i]
        wi = abs(lam[i].imag)
        dist = min(abs(1j * float(np.clip(wi, lo, hi)) - lam[i]) for lo, hi in bands)
        dom[i] = np.linalg.norm(R, 2) / max(dist, np.finfo(float).tiny)
    # rank pairs together (a pair shares one score: the larger of the two)
    sf = sys.schur
    ev = sf.eigenvalues
    # map Schur-order eigenvalues to their dominance by nearest eigenvalue
    score = np.array([dom[np.argmin(np.abs(lam - e))] for e in ev])
    blocks: list[list[int]] = []
    i = 0
    while i < n:
        if i + 1 < n and sf.T[i + 1, i] != 0.0:
            blocks.append([i, i + 1])
            i += 2
        else:
            blocks.append([i])
            i += 1
    blocks.sort(key=lambda b: -max(score[b]))
    chosen: list[int] = []
    for b in blocks:
        if len(chosen) >= r:
            break
        chosen.extend(b)
    if len(chosen) != r:
        raise OrderError(
            f"order: {r} would split a complex-conjugate pair of modes; use {r - 1} or {r + 1}"
        )
    select = np.zeros(n, dtype=np.int32)
    select[chosen] = 1
    from scipy.linalg.lapack import dtrsen

    res = dtrsen(select, sf.T, sf.U, job="N", wantq=1)
    Ts, Us, info = res[0], res[1], res[-1]
    if info != 0:
        raise WingromError(f"sys: reordering the Schur form failed (LAPACK info={info})")
    T11, T12, T22 = Ts[:r, :r], Ts[:r, r:], Ts[r:, r:]
    # T11 X - X T22 = -T12 decouples the kept block
    X = sla.solve_sylvester(T11, -T22, -T12)
    Bt, Ct = Us.T @ (sys.B / sf.d[:, None]), (sys.C * sf.d) @ Us
    Br = Bt[:r] - X @ Bt[r:]
    Cr = Ct[:, :r]
    Dr = sys.D.copy()
    if elim == "spa":
        C2 = Ct[:, :r] @ X + Ct[:, r:]
        Dr = Dr - C2 @ np.linalg.solve(T22, Bt[r:])
    rom = StateSpace(T11, Br, Cr, Dr, input_names=sys.input_names, output_names=sys.output_names)
    rom.meta.update(method="modal", order=r, elimination=elim, bands=bands)
    return rom


def reduce(
    sys: Any,
    order: int | None = None,
    method: str = "mflmr",
    band: Any = None,
    *,
    elimination: str = "truncate",
    tol: float | None = None,
    energy: float | None = None,
    **kwargs: Any,
) -> StateSpace:
    """One-call reduction: ``Balancer(sys, method, band).reduce(order, ...)``.

    ``method="modal"`` calls :func:`modal_reduce` and ``method="irka"``
    :func:`wingrom.projection.irka` instead.
    """
    method = _check_method(method, METHODS)
    if method == "irka":
        if order is None or elimination != "truncate" or band is not None:
            raise MethodError("method: 'irka' needs order= and takes no band or elimination")
        return irka(_check_sys(sys), order, **kwargs)
    if method == "modal":
        if order is None:
            raise OrderError("order: modal truncation needs an explicit order")
        return modal_reduce(sys, order, band, elimination=elimination)
    return Balancer(sys, method, band, **kwargs).reduce(
        order, tol=tol, energy=energy, elimination=elimination
    )
