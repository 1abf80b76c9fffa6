"""Balanced reduction: square-root balancing of a Gramian pair, truncation or SPA.

:class:`Balancer` takes the Cholesky-type factors of a Gramian pair (one builder per
method in :mod:`wingrom.reduction.gramians`) computed once on one Schur form of ``A``,
and returns reduced models of any order by truncation (eq 19) or singular
perturbation (eq 20), square-root or balancing-free square-root (Varga 1991).

References
----------
Moore, B. C. (1981) IEEE Trans. Automat. Control 26(1), 17-32.
Gugercin, S. and Antoulas, A. C. (2004) Int. J. Control 77(8), 748-766.
Liu, Y. and Anderson, B. D. O. (1989) Singular perturbation approximation of
balanced systems. Int. J. Control 50(4), 1379-1405.
Varga, A. (1991) Balancing-free square-root algorithm for computing singular
perturbation approximations. Proc. 30th IEEE CDC, 1062-1065.
"""

from __future__ import annotations

import inspect
import warnings
from typing import Any

import numpy as np
import scipy.linalg as sla

from .. import checks as _checks
from ..errors import (
    AccuracyWarning,
    ConvergenceError,
    HSVClusterWarning,
    MethodError,
    OrderError,
    RankError,
    ShapeError,
)
from ..lti.bands import parse_bands
from ..lti.schur import SchurForm
from ..lti.system import StateSpace, as_statespace
from . import registry
from .gramians import GramianFactors
from .lowrank import (
    LowRankInfo,
    as_dense_system,
    check_solver_options,
    choose_solver,
    lowrank_factors,
    reliable_count,
)
from .sparse_unstable import (
    MissedUnstableError,
    SparseSplit,
    probe_stability,
    search_shifts,
    sparse_split,
)
from .unstable import IMAG_TOL, add_unstable, split_unstable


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


def _svd_low_rank(M: np.ndarray, rank_tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Thin SVD of ``M`` down to ``rank_tol * sigma_1``, through a certified range sketch.

    ``Q = orth(M G)`` for a Gaussian ``G`` (fixed seed) with ``l`` columns; the SVD of ``Q^T
    M`` is taken when the exact remainder ``||M - Q Q^T M||_F`` is at most ``rank_tol
    sigma_1``, so no singular value moves by more than the rank cut itself (Weyl), the level
    below which they are rounding of the factors' product anyway; else ``l`` doubles, and
    at half the size of ``M`` its full SVD is taken. On the
    low-rank path ``M = Zo^T E Zc`` is about ``1000 x 1000`` of numerical rank ~150 (the
    rails), and the full SVD was a fifth of ``mflmr``'s time on rail_1357.
    """
    k = min(M.shape)
    rng = np.random.default_rng(0)
    width = 256
    while width < 0.5 * k:
        Q, _ = sla.qr(M @ rng.standard_normal((M.shape[1], width)), mode="economic")
        B = Q.T @ M
        U, s, Vt = _svd(B)
        if s.size and np.linalg.norm(M - Q @ B) <= rank_tol * s[0]:
            return Q @ U, s, Vt
        width *= 2
    return _svd(M)


#: ``reduce`` warns when the error floor exceeds this share of the a-priori bound.
FLOOR_SHARE = 0.1

#: Resonances picked by each of two criteria (smallest ``|Re l|``, smallest damping ratio)
#: at which the model's own rounding is measured (``Balancer.error_floor``).
SPREAD_RESONANCES = 24


def _spread_frequencies(ev: np.ndarray, k: int) -> np.ndarray:
    """``0`` and ``|Im l|`` of the ``k`` eigenvalues nearest the axis and the ``k`` least damped.

    Near ``j |Im l|`` the resolvent grows like ``1 / |Re l|``, and with it the rounding of
    ``G``: the largest spread sits at the lightly damped resonances (a stiff wing-like
    system: at its smallest ``|Re l|``; a clustered one: 15th of 35 by ``|Re l|``), so a
    bounded set of them replaces all ``n / 2``.
    """
    up = ev[ev.imag >= 0]
    if up.size == 0:
        return np.zeros(1)
    zeta = np.abs(up.real) / np.maximum(np.abs(up), np.finfo(float).tiny)
    pick = np.concatenate([np.argsort(np.abs(up.real))[:k], np.argsort(zeta)[:k]])
    return np.unique(np.concatenate([[0.0], np.abs(up[pick].imag)]))


def _hessenberg_response(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, w: np.ndarray
) -> np.ndarray:
    """``G(j w)`` through one Hessenberg form of ``A``: ``O(n^2 m)`` per frequency.

    ``A = Q H Q^T`` costs a fifth of a Schur form; ``j w I - H`` is banded with one
    subdiagonal, so LAPACK's banded LU (partial pivoting) solves it in ``O(n^2)``.
    Returns the ``(p, m, len(w))`` layout of :meth:`StateSpace.freqresp`; a frequency
    at a pole (an exactly singular ``j w I - H``) gives ``inf`` (never hit at ``|Im l|``
    of a stable ``A``).
    """
    n = A.shape[0]
    H, Q = sla.hessenberg(A, calc_q=True, check_finite=False)
    Bh, Ch = (Q.T @ B).astype(complex), C @ Q
    # LAPACK band storage with kl = 1, ku = n - 1 and kl extra rows for the fill-in:
    # entry (i, j) at row kl + ku + i - j, the diagonal at row n
    i, j = np.triu_indices(n, -1)
    band = np.zeros((n + 2, n), dtype=complex)
    band[n + i - j, j] = -H[i, j]
    (gbsv,) = sla.get_lapack_funcs(("gbsv",), (band,))
    out = np.empty((C.shape[0], B.shape[1], w.size), dtype=complex)
    for k, wk in enumerate(w):
        ab = band.copy()
        ab[n] += 1j * wk
        _, _, X, info = gbsv(1, n - 1, ab, Bh, overwrite_ab=1)
        out[:, :, k] = np.inf if info > 0 else Ch @ X + D
    return out


#: Inputs or outputs beyond which the low-rank path is warned about before it starts.
WIDE_LOWRANK = 16


def _warn_wide(sys: Any, solver: str) -> None:
    """Say before the work that many inputs (or outputs) make the low-rank path slow."""
    k = max(sys.ninputs, sys.noutputs)
    if k <= WIDE_LOWRANK:
        return
    side = "inputs" if sys.ninputs >= sys.noutputs else "outputs"
    warnings.warn(
        f"sys: {k} {side} on the {solver} path: each ADI step or quadrature node adds {k} "
        f"columns to the n = {sys.n} Gramian factors, so the work grows with {k}^2 and can "
        "take far longer than the model's size suggests (a 200-section wing with one gust "
        "input per section ran over 600 s). Reduce for fewer inputs (e.g. "
        "Wing.sparse_state_space(gust='uniform'), or sys.select(inputs=...)), or use "
        "solver='dense' if n allows",
        UserWarning,
        stacklevel=4,
    )


#: Rounds of search, solve and certificate before the low-rank path refuses.
SPLIT_ROUNDS = 3


def _split_and_factor(
    sys: Any, method: str, bands: Any, lyapunov: str, imag_tol: float, options: dict[str, Any]
) -> tuple[SparseSplit, GramianFactors, Any]:
    """Split the unstable part off a sparse system and factor the Gramians of the rest.

    The search (:func:`~wingrom.reduction.sparse_unstable.sparse_split`) is followed by
    the solve and a certificate: ADI's own residual, the Lyapunov residual of quadrature
    factors, or for ``flbt`` (band integrals, no Lyapunov equation) a controllability
    quadrature of the stable part
    (:func:`~wingrom.reduction.sparse_unstable.probe_stability`). A failed certificate
    points at the missed eigenvalues; the search is repeated there, up to
    :data:`SPLIT_ROUNDS` times, then the error (naming ``solver``) is raised.
    """
    shifts = list(search_shifts(bands))
    missed: MissedUnstableError | None = None
    for _ in range(SPLIT_ROUNDS):
        split = sparse_split(sys, shifts, imag_tol=imag_tol)
        try:
            if method == "flbt":
                probe_stability(split.stable, options.get("max_nodes"))
            try:
                factors, info = lowrank_factors(
                    split.stable, method, bands, lyapunov=lyapunov, **options
                )
            except ConvergenceError:
                probe_stability(split.stable, options.get("max_nodes"))  # unstable?
                raise  # no: the shifts gave out
            return split, factors, info
        except MissedUnstableError as exc:
            missed = exc
            if not exc.guesses:
                break
            shifts += exc.guesses
    assert missed is not None
    raise missed


class Balancer:
    """Balanced reduction of an LTI system with a chosen Gramian pair.

    A system with eigenvalues in the open right half-plane is first split additively,
    ``G = G_s + G_u`` (:func:`wingrom.reduction.unstable.split_unstable`): the
    antistable part ``G_u`` is kept exactly and only the stable part ``G_s`` is
    balanced and reduced (as SLICOT AB09MD with ``ALPHA = 0`` and MATLAB ``balred``).

    Parameters
    ----------
    sys : StateSpace
        System with no eigenvalue within ``imag_tol`` of the imaginary axis; an
        unstable part is kept exactly and the stable part reduced (as SLICOT AB09MD).
    method : {"bt", "flbt", "mflmr", "mflmr-paper", "bpod"}
        Gramian pair (see :mod:`wingrom.reduction.gramians` for the definitions and
        the sources).
        ``"bpod"`` balances the empirical Gramians of impulse-response snapshots
        (balanced POD, Rowley 2005;
        :func:`wingrom.reduction.projection.empirical_factors`).
    band : (w1, w2) or list of (w1, w2), optional
        Frequency band(s) in rad/s for the frequency-limited methods; ``w2`` may be
        ``inf``. Required for every method but ``"bt"``.
    rank_tol : float, optional
        Relative tolerance on the Hankel singular values: states with
        ``sigma_k <= rank_tol * sigma_1`` are numerically uncontrollable or
        unobservable and are never kept. Default ``n * eps``.
    equilibrate : bool, optional
        First scale the states by a diagonal similarity that balances the norms of the
        rows and columns of ``[[A, B], [C, 0]]`` (SLICOT TB01ID, as ``EQUIL='S'`` in
        AB09AD); second-order structural models (entries ``omega^2`` up to 1e10 beside
        ones) need it. The transfer function is unchanged, and so are the HSVs of
        ``"bt"`` and ``"flbt"`` (their Gramians transform by congruence). The
        ``"mflmr"`` and ``"mflmr-paper"`` Gramians are **not** invariant: they take the
        absolute value of an indefinite matrix, which depends on the state
        coordinates, so their HSVs, error bound and reduced model depend on this flag.
        Measured on the paper's wing (``Wing.paper().state_space(20.0)``, 182 states,
        13 gust inputs, tip heave, band 0-150 Hz): leading ``"mflmr"`` HSV 0.145 with
        equilibration, 0.0316 without (4.6x), while ``"bt"``'s is 0.0131 both ways;
        the order-10 model's in-band relative H-infinity error 3.7e-3 vs 6.5e-3. With
        ``equilibrate=False`` the Gramians are those of the given coordinates.
        Default: on for the dense path; the low-rank path never scales (``True`` there
        is an error).
    snapshot_times : array, optional
        ``"bpod"`` only: uniform snapshot times from 0 (default
        :func:`wingrom.reduction.projection.default_snapshot_times`).
    imag_tol : float
        Eigenvalues with ``|Re l| <= imag_tol * max(|l|, 1)`` are taken to lie on the
        imaginary axis, where no stable/unstable split exists: an error.

    solver : {"auto", "dense", "lowrank", "quadrature"}
        ``"dense"``: Schur-form solvers on ``n x n`` arrays (a
        :class:`~wingrom.lti.sparse.SparseStateSpace` is densified, ``E`` inverted);
        ``"lowrank"``: low-rank factors of the sparse descriptor system (ADI for ``"bt"``
        and ``"mflmr"``, quadrature for ``"flbt"``; those three only,
        :mod:`wingrom.reduction.lowrank`); ``"quadrature"``: the same with the two
        Lyapunov equations integrated over the whole axis instead of iterated (lightly
        damped structures, where ADI stalls); ``"auto"``: low-rank for a sparse system
        with more than 2000 states, ADI first and quadrature if ADI stalls (with a
        warning), dense otherwise.
    solver_options : dict, optional
        Tolerances of the low-rank path (:data:`~wingrom.reduction.lowrank.SOLVER_OPTIONS`,
        passed to :func:`~wingrom.reduction.lowrank.lowrank_factors`): ``tol`` (ADI
        relative residual, default ``1e-12``; pyMOR's is ``1e-10``), ``max_iter``,
        ``band_tol``, ``quad_tol``, ``axis_tol``, ``max_nodes``. An option that does not
        apply to the solver and method, or any with the dense path, is an error.

    Raises
    ------
    MethodError
        For an unknown method, a band given to ``"bt"`` or ``"bpod"``, or
        ``snapshot_times`` given to another method.
    BandError
        For a missing or malformed band of a frequency-limited method.
    OrderError
        If ``sys`` has no states.
    RankError
        If ``B`` or ``C`` is rank deficient (remove dependent inputs or outputs).
    UnstableSystemError
        If an eigenvalue lies within ``imag_tol`` of the imaginary axis.

    Attributes
    ----------
    hsv : ndarray
        Hankel singular values of the chosen Gramian pair **of the stable part**,
        descending (of the whole system when it is stable).
    nmin : int
        Numerically minimal order of the stable part plus ``nu``.
    unstable : StateSpace
        The antistable part kept exactly (``nu`` states; ``n = 0`` for a stable system).
    nu : int
        Number of unstable states. Orders given to :meth:`reduce` and
        :meth:`error_bound` count them: order ``r`` keeps ``r - nu`` stable states.
    inertia : dict or None
        For ``"flbt"``: ``{"controllability": (n+, n-), "observability": (n+, n-)}``.
    lowrank : LowRankInfo or None
        Low-rank path: ADI residuals, iterations and shifts, and ``nreliable``, the
        number of leading ``hsv`` the residuals vouch for; ``hsv`` then holds only the
        leading HSVs the factors resolve.

    References
    ----------
    Paper Sec. III: eqs 7-9 (``"flbt"``), 10-12 (``"mflmr-paper"``), 12-16 (the
    factors, ``H = Q P`` and the balancing transformation), 19 (truncation) and 20
    (singular perturbation); Gugercin and Antoulas (2004), Sec. 5 (``"mflmr"``).

    Examples
    --------
    >>> import numpy as np
    >>> from wingrom.lti import StateSpace
    >>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
    >>> bal = Balancer(g, "bt")
    >>> bal.hsv.round(4)
    array([0.5179, 0.034 , 0.0031])
    >>> rom = bal.reduce(1, elimination="spa")
    >>> bool(np.allclose(rom.dcgain(), g.dcgain()))
    True
    >>> fl = Balancer(g, "mflmr", band=(0.0, 5.0))
    >>> fl.reduce(1).meta["method"], bool(fl.error_bound(1) > 0)
    ('mflmr', True)
    """

    def __init__(
        self,
        sys: Any,
        method: str = "bt",
        band: Any = None,
        *,
        rank_tol: float | None = None,
        equilibrate: bool | None = None,
        snapshot_times: Any = None,
        imag_tol: float = IMAG_TOL,
        solver: str = "auto",
        solver_options: dict[str, Any] | None = None,
    ) -> None:
        self.method = registry.method(method, registry.names("balanced"))
        self._entry = registry.entry(self.method)
        self.solver = choose_solver(sys, solver, self.method)
        self._solver_options = check_solver_options(
            solver_options, self.solver, self.method, solver
        )
        self.lowrank: LowRankInfo | None = None
        if self.solver in ("lowrank", "quadrature"):
            lyapunov = {"auto": "auto", "lowrank": "adi"}.get(solver, "quadrature")
            self._init_lowrank(sys, band, rank_tol, equilibrate, snapshot_times, lyapunov, imag_tol)
            return
        self.sys = as_statespace(as_dense_system(sys))
        n = self.sys.n
        if n == 0:
            raise OrderError("sys: has no states; nothing to reduce")
        if self.sys.ninputs == 0 or self.sys.noutputs == 0:
            raise ShapeError(
                f"sys: has {self.sys.ninputs} inputs and {self.sys.noutputs} outputs; balancing "
                "needs at least one of each (B and C must not be empty)"
            )
        self.rank_tol = (
            n * np.finfo(float).eps
            if rank_tol is None
            else _checks.positive_float(rank_tol, "rank_tol")
        )
        if not self._entry.info.banded:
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
        builder = self._entry.dense_gramians
        # each builder declares only the options it uses, so none is passed and ignored
        takes = inspect.signature(builder).parameters
        if snapshot_times is not None and "snapshot_times" not in takes:
            raise MethodError(
                f"snapshot_times: method {self.method!r} uses no snapshots; drop snapshot_times"
            )
        self.snapshot_times = snapshot_times
        self._work = self.sys.equilibrated if equilibrate in (None, True) else self.sys
        self.schur: SchurForm = self._work.schur  # the one factorisation every solve reuses
        self._work, self.schur, self.unstable = split_unstable(self._work, self.schur, imag_tol)
        self.nu = self.unstable.n
        options = {
            "bands": self.bands,
            "rank_tol": self.rank_tol,
            "snapshot_times": self.snapshot_times,
        }
        self.factors: GramianFactors = builder(
            self._work, self.schur, **{k: v for k, v in options.items() if k in takes}
        )
        self.inertia: dict[str, tuple[int, int]] | None = self.factors.inertia
        U, s, Vt = _svd(self.factors.cross())
        self._U, self._V = U, Vt.T
        self.hsv: np.ndarray = s
        self.nmin = self.nu + (int(np.sum(s > self.rank_tol * s[0])) if s.size and s[0] > 0 else 0)
        self._balanced: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._spread: float | None = None

    def _init_lowrank(
        self,
        sys: Any,
        band: Any,
        rank_tol: Any,
        equilibrate: Any,
        snapshot_times: Any,
        lyapunov: str,
        imag_tol: float,
    ) -> None:
        """The low-rank path (:mod:`wingrom.reduction.lowrank`): ``n x k`` factors only."""
        from ..lti.sparse import as_sparse

        if equilibrate:
            raise MethodError(
                "equilibrate: the low-rank path works in the given coordinates (TB01ID "
                "scaling is dense); drop equilibrate or use solver='dense'"
            )
        if snapshot_times is not None:
            raise MethodError(
                f"snapshot_times: method {self.method!r} uses no snapshots on the low-rank "
                "path; drop snapshot_times"
            )
        self.sys = as_sparse(sys)
        n = self.sys.n
        self.rank_tol = (
            n * np.finfo(float).eps
            if rank_tol is None
            else _checks.positive_float(rank_tol, "rank_tol")
        )
        if not self._entry.info.banded:
            if band is not None:
                raise MethodError(
                    f"band: method {self.method!r} uses infinite-horizon Gramians; drop band"
                )
            self.bands = None
        else:
            self.bands = parse_bands(band)
        _check_full_rank(self.sys.B, "B")
        _check_full_rank(self.sys.C, "C")
        _warn_wide(self.sys, self.solver)
        self.snapshot_times = None
        self.schur = None
        # the unstable part is kept exactly (found by a search, certified after the solve)
        split, self.factors, info = _split_and_factor(
            self.sys, self.method, self.bands, lyapunov, imag_tol, self._solver_options
        )
        self._work = split.stable
        self.unstable = split.unstable
        self.nu = self.unstable.n
        self.inertia = None
        U, s, Vt = _svd_low_rank(self.factors.cross(), self.rank_tol)
        # values below rank_tol * sigma_1 are rounding of the factors' product: dropped
        self.nmin = int(np.sum(s > self.rank_tol * s[0])) if s.size and s[0] > 0 else 0
        s, U, Vt = s[: self.nmin], U[:, : self.nmin], Vt[: self.nmin]
        self._U, self._V = U, Vt.T
        self.hsv = s
        self.lowrank = LowRankInfo(
            info.controllability,
            info.observability,
            info.band,
            reliable_count(s, info),
            info.lyapunov,
            info.nstates,
        )
        self._balanced = None
        self._spread = None

    # ------------------------------------------------------------- reduction
    def _resolve_order(self, order: Any, tol: Any, energy: Any) -> int:
        given = sum(x is not None for x in (order, tol, energy))
        if given != 1:
            raise OrderError("order: give exactly one of order=, tol= or energy=")
        n, nu = self.sys.n, self.nu
        if order is not None:
            r = _checks.order(order, n)
            if r <= nu:
                raise OrderError(
                    f"order: {r} keeps no stable state; the {nu} unstable states are kept "
                    f"exactly, so choose order > {nu}"
                )
        elif tol is not None:
            tol = _checks.positive_float(tol, "tol")
            if not registry.METHODS[self.method].bound or self.error_bound(nu + 1) is None:
                raise OrderError(
                    f"tol: method {self.method!r} has no a-priori error bound; use energy= instead"
                )
            cands = [
                r for r in range(nu + 1, min(self.nmin, n - 1) + 1) if self.error_bound(r) <= tol
            ]
            if not cands:
                raise OrderError(f"tol: no order below n reaches the bound {tol:g}")
            r = cands[0]
        else:
            energy = _checks.positive_float(energy, "energy")
            if energy >= 1:
                raise OrderError("energy: must lie in (0, 1), the share of the HSV sum to keep")
            cum = np.cumsum(self.hsv) / np.sum(self.hsv)
            r = nu + int(np.searchsorted(cum, energy) + 1)
            if r >= n:
                raise OrderError(f"energy: keeping {energy:g} of the HSV sum needs all {n} states")
        if r > self.nmin:
            raise OrderError(
                f"order: {r} exceeds the numerically minimal order {self.nmin} of this system "
                f"(Hankel singular values below rank_tol={self.rank_tol:.2g} x sigma_1 carry no "
                f"information); choose order <= {self.nmin}"
            )
        return r - nu

    def projection(self, order: int) -> tuple[np.ndarray, np.ndarray]:
        """Square-root balancing matrices ``(W, T)`` of the leading ``order`` states.

        ``T = Zc V_r S_r^{-1/2}``, ``W = Zo U_r S_r^{-1/2}`` with ``W^T T = I`` (eq 15).

        Parameters
        ----------
        order : int
            Number of leading balanced states, at most :attr:`nmin` (not checked here;
            :meth:`reduce` validates it).

        Returns
        -------
        W : ndarray
            ``n x order`` left projection, in the (equilibrated) working coordinates.
        T : ndarray
            ``n x order`` right projection.

        References
        ----------
        Paper eqs 14-15.

        Examples
        --------
        >>> import numpy as np
        >>> from wingrom.lti import StateSpace
        >>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
        >>> W, T = Balancer(g, "bt").projection(2)
        >>> bool(np.allclose(W.T @ T, np.eye(2)))
        True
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

        Returns
        -------
        Ab : ndarray
            ``nmin x nmin`` balanced state matrix.
        Bb : ndarray
            ``nmin x m`` input matrix.
        Cb : ndarray
            ``p x nmin`` output matrix (``D`` is unchanged).

        References
        ----------
        Paper eq 16.

        Examples
        --------
        >>> import numpy as np
        >>> from wingrom.lti import StateSpace
        >>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
        >>> Ab, Bb, Cb = Balancer(g, "bt").balanced_realization()
        >>> Ab.shape, bool(np.allclose(np.abs(Bb[:, 0]), np.abs(Cb[0])))
        ((3, 3), True)
        """
        if self._balanced is None:
            W, T = self.projection(self.nmin)
            w = self._work
            self._balanced = (W.T @ (w.A @ T), W.T @ w.B, w.C @ T)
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
            Reduced order, ``nu + 1 <= order <= nmin`` (at most ``n - 1``), counting
            the ``nu`` unstable states kept exactly.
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

        Returns
        -------
        StateSpace
            The reduced model, with the input and output names of ``sys``; ``meta``
            holds ``method``, ``order``, ``elimination``, ``bands`` and the kept
            ``hsv``. It is stable for ``"bt"``, ``"mflmr"`` and ``"mflmr-paper"``
            (Lyapunov Gramians with positive semi-definite right-hand sides), not
            necessarily for ``"flbt"`` and ``"bpod"``.

        Raises
        ------
        OrderError
            Unless exactly one of ``order``, ``tol``, ``energy`` is given; for an order
            out of range or above :attr:`nmin`; for ``tol`` with a method without a
            bound, or one no order reaches; for ``energy`` outside ``(0, 1)``.
        MethodError
            For an unknown ``elimination`` or ``balancing``, or ``"bfsr"`` with
            ``elimination="spa"``.

        References
        ----------
        Paper eqs 17-19 (truncation) and 20 (singular perturbation).

        Examples
        --------
        >>> import numpy as np
        >>> from wingrom.lti import StateSpace
        >>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
        >>> bal = Balancer(g, "bt")
        >>> bal.reduce(energy=0.9).n, bal.reduce(tol=0.01).n
        (1, 2)
        >>> rom = bal.reduce(1, balancing="bfsr")
        >>> bool(np.allclose(rom.freqresp([1.0]), bal.reduce(1).freqresp([1.0])))
        True
        """
        r = self._resolve_order(order, tol, energy)  # stable states kept
        elim = registry.elimination(elimination)
        if balancing not in ("sr", "bfsr"):
            raise MethodError(f"balancing: unknown value {balancing!r}; use 'sr' or 'bfsr'")
        if balancing == "bfsr" and elim != "truncate":
            # singular perturbation residualises the balanced realisation itself, so a
            # balancing-free basis would be silently ignored
            raise MethodError(
                "balancing: 'bfsr' is implemented for truncation only; drop balancing or "
                "use elimination='truncate'"
            )
        self._warn_cluster(r)
        bound = self.error_bound(r + self.nu)
        if bound is not None:
            floor = self.error_floor(r + self.nu)
            if bound < floor:
                warnings.warn(
                    f"order: the a-priori bound {bound:.3g} at order {r} is below the error "
                    f"floor {floor:.3g} this system allows in double precision "
                    "(Balancer.error_floor); expect an error near the floor, not the bound",
                    AccuracyWarning,
                    stacklevel=2,
                )
            elif floor > FLOOR_SHARE * bound:
                warnings.warn(
                    f"order: the a-priori bound {bound:.3g} at order {r} holds only up to the "
                    f"error floor {floor:.3g} of this system in double precision "
                    "(Balancer.error_floor: its transfer function is itself uncertain by half "
                    "that); expect errors up to bound + floor",
                    AccuracyWarning,
                    stacklevel=2,
                )
        A, B, C, D = self._work.A, self._work.B, self._work.C, self._work.D
        if elim == "truncate" and balancing == "bfsr":
            W, T = self.projection(r)
            T = sla.qr(T, mode="economic")[0]
            W = sla.qr(W, mode="economic")[0]
            E = W.T @ (T if getattr(self._work, "E", None) is None else self._work.E @ T)
            Ar, Br = np.linalg.solve(E, W.T @ (A @ T)), np.linalg.solve(E, W.T @ B)
            Cr, Dr = C @ T, D.copy()
        elif elim == "truncate":  # eq 19: the leading block of the balanced realisation
            W, T = self.projection(r)
            Ar, Br, Cr, Dr = W.T @ (A @ T), W.T @ B, C @ T, D.copy()
        elif r == self.nmin - self.nu:  # nothing to residualise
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
        rom = add_unstable(
            StateSpace(
                Ar,
                Br,
                Cr,
                Dr,
                input_names=self.sys.input_names,
                output_names=self.sys.output_names,
            ),
            self.unstable,
        )
        rom.meta.update(
            method=self.method,
            order=r + self.nu,
            unstable_states=self.nu,
            elimination=elim,
            bands=self.bands,
            hsv=self.hsv[:r].copy(),
        )
        return rom

    #: Relative gap ``1 - sigma_{r+1} / sigma_r`` below which order ``r`` cuts a cluster.
    CLUSTER_RTOL = 1e-3

    def _gap(self, r: int) -> float:
        s = self.hsv
        return 1.0 if r >= s.size or s[r - 1] <= 0 else float(1.0 - s[r] / s[r - 1])

    def _warn_cluster(self, r: int) -> None:
        """Warn when order ``r`` separates two nearly equal HSVs, naming the nearest safe orders."""
        if self._gap(r) >= self.CLUSTER_RTOL:
            return
        top = min(self.nmin, self.sys.n - 1)
        safe = [k for k in range(1, top + 1) if self._gap(k) >= self.CLUSTER_RTOL]
        below = [k for k in safe if k < r]
        above = [k for k in safe if k > r]
        near = [
            x + self.nu for x in (below[-1] if below else None, above[0] if above else None) if x
        ]
        warnings.warn(
            f"order: {r + self.nu} cuts inside a cluster of nearly equal Hankel singular values "
            f"(sigma_{r + 1}/sigma_{r} = 1 - {self._gap(r):.2g}); truncation has no stability "
            f"guarantee there; nearest orders outside the cluster: "
            f"{', '.join(map(str, near)) or 'none'}",
            HSVClusterWarning,
            stacklevel=3,
        )

    def error_floor(self, order: int) -> float:
        """The smallest H-infinity error the computed balancing of ``order`` states can certify.

        The a-priori bound assumes exact HSVs and an exactly biorthogonal projection
        ``W^T T = I``. In double precision the HSVs carry an absolute error of about
        ``n eps sigma_1`` and the computed projection loses biorthogonality by
        ``||W^T T - I||_2`` (large when the eigenvectors of ``A`` are ill conditioned);
        either perturbs the reduced transfer function by about that share of its Hankel
        norm ``sigma_1``. The floor is ``2 sigma_1 max(n eps, ||W^T T - I||_2)`` (times
        ``||K|| ||L||`` for ``"mflmr"``), and at least twice the spread of the full
        transfer function between the working and the balanced coordinates (dense path,
        at most ``2 SPREAD_RESONANCES + 1`` frequencies: 0 and the most lightly damped
        resonances): what the realisation itself carries in rounding, measured rather
        than bounded (a first-order bound, ``eps ||A|| ||C R|| ||R B||``, is 1.3 on the
        stiff system where the measured spread is 0.01). An estimate of the
        level below which neither the bound nor the model's actual error can be trusted.
        On a stiff system (``|A|`` to 3.7e10, 0.1-5 % damping) SLICOT AB09AD's order-16
        models miss the bound too (grid errors 0.055 and 0.100 with and without its scaling,
        against the bound 0.026); this floor (0.025 there) covers the excess.

        Parameters
        ----------
        order : int
            Reduced order, counting the ``nu`` unstable states (at least ``nu + 1``).

        Returns
        -------
        float
            The floor, in the units of the transfer function.

        Raises
        ------
        OrderError
            If ``order`` is out of range.

        References
        ----------
        Higham, N. J. (2002) Accuracy and Stability of Numerical Algorithms, 2nd ed.,
        SIAM, Ch. 20 (perturbation of the SVD); Antoulas, A. C. (2005) Approximation of
        Large-Scale Dynamical Systems, SIAM, Sec. 7.3 (the square-root projection).

        Examples
        --------
        >>> import numpy as np
        >>> from wingrom.lti import StateSpace
        >>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
        >>> bal = Balancer(g, "bt")
        >>> bool(bal.error_floor(1) < 1e-12 < bal.error_bound(1))
        True
        """
        r = _checks.order(order, self.sys.n) - self.nu  # stable states kept
        if r < 1:
            raise OrderError(
                f"order: must keep at least one stable state beyond the {self.nu} unstable "
                f"ones, got {order}"
            )
        r = min(r, max(self.nmin, 1))
        W, T = self.projection(r)
        E = getattr(self._work, "E", None)  # descriptor systems: W^T E T = I
        ET = T if E is None else E @ T
        loss = float(np.linalg.norm(W.T @ ET - np.eye(r), 2))
        floor = 2.0 * float(self.hsv[0]) * max(self.sys.n * np.finfo(float).eps, loss)
        scale = self._entry.error_floor
        floor = floor if scale is None else scale(floor, self.factors)
        return max(floor, 2.0 * self._model_spread())

    def _model_spread(self) -> float:
        """How far double precision fixes the transfer function itself (dense path).

        The largest difference, at the frequencies of :func:`_spread_frequencies` (the
        most lightly damped resonances), between ``G(j w)`` evaluated in the working
        coordinates and in the balanced ones (the full balanced realisation of
        :meth:`balanced_realization`): two evaluations of one transfer function, so their
        difference is rounding the realisation carries. A stiff, lightly damped model
        (``|A|`` to ``1e10``) measured 0.0102 between its given and its exact modal
        realisation, at ``|G| = 736``; no reduced model can be verified closer than that.
        The working side reuses the Schur form every solve shares; the balanced side is
        factored on its own (a Hessenberg form, backward stable, a fifth of a Schur
        form's cost), so the rounding of forming ``A_b`` is part of what is measured.
        """
        if self._spread is None:
            self._spread = 0.0
            if self.schur is not None and self.nmin > self.nu:
                w = _spread_frequencies(self.schur.eigenvalues, SPREAD_RESONANCES)
                Ab, Bb, Cb = self.balanced_realization()
                work = self._work
                # self.schur factors work.A exactly (the split keeps its form), so the
                # working response needs no second Schur decomposition
                vars(work).setdefault("schur", self.schur)
                diff = np.abs(work.freqresp(w) - _hessenberg_response(Ab, Bb, Cb, work.D, w))
                self._spread = float(np.max(diff)) if diff.size else 0.0
        return self._spread

    def error_bound(self, order: int) -> float | None:
        """A-priori H-infinity error bound of the order-``order`` model, or ``None``.

        The bound is on the stable part's error, which is the whole error: the
        unstable part is kept exactly. ``order`` counts the ``nu`` unstable states.

        ``"bt"``: ``2 sum_{k>r} sigma_k`` (Enns 1984, Glover 1984; also for SPA).
        ``"mflmr"``: ``2 ||K|| ||L|| sum_{k>r} sigma_k`` (Gugercin and Antoulas 2004,
        Theorem 5.1), valid when ``B = B^ L`` and ``C = K C^``. The frequency-limited
        ``"flbt"``, the paper-literal ``"mflmr-paper"`` and ``"bpod"`` have no such bound.
        The bound rests on exact HSVs: below :meth:`error_floor` it is not attainable in
        double precision, and :meth:`reduce` warns (``AccuracyWarning``) when asked for less.

        Parameters
        ----------
        order : int
            Reduced order ``0 <= order <= n``.

        Returns
        -------
        float or None
            The bound, or ``None`` where none exists (including ``"mflmr"`` when
            ``range(B)`` is not inside ``range(B^)``). The ``"mflmr"`` bound holds in
            the coordinates the Gramians were computed in (see ``equilibrate``).

        Raises
        ------
        WingromError
            If ``order`` is not an integer in ``0 .. n``.

        References
        ----------
        Enns, D. F. (1984) Proc. 23rd IEEE CDC, 127-132; Glover, K. (1984) Int. J.
        Control 39(6), 1115-1193; Gugercin and Antoulas (2004), Theorem 5.1.

        Examples
        --------
        >>> import numpy as np
        >>> from wingrom.lti import StateSpace, hinf_norm
        >>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
        >>> bal = Balancer(g, "bt")
        >>> bound = bal.error_bound(1)  # attained at w = 0 by this relaxation system
        >>> round(bound, 9), round(hinf_norm(g - bal.reduce(1)), 9)
        (0.074145346, 0.074145346)
        """
        r = _checks.integer(order, "order", low=self.nu, high=self.sys.n) - self.nu
        tail = 2.0 * float(np.sum(self.hsv[r:]))
        bound = self._entry.error_bound
        return None if bound is None else bound(tail, self.factors)
