"""Gramian factors of sparse descriptor systems by quadrature of the resolvent.

For ``E x' = A x + F u`` (stable), the Gramian solving ``A X E^T + E X A^T + F F^T = 0``
is ``X = (1/2 pi) int x x^H d nu`` over the whole imaginary axis, ``x = (j nu E - A)^{-1}
F``, and the band-limited Gramian of Gawronski and Juang is the same integral over the
bands and their mirror images. Since ``x(-nu) = conj(x(nu))`` both are ``(1/pi) int_0
Re(x x^H) d nu``, and a Gauss rule with nodes ``nu_k`` and weights ``w_k`` gives a real
factor ``Z = [sqrt(w_k / pi) Re x_k, sqrt(w_k / pi) Im x_k]``, ``X ~ Z Z^T``, positive
semidefinite by construction. The transposed equation ``A^T X E + E^T X A + F F^T = 0``
takes ``(j nu E - A)^{-T} F``, and one sparse LU of ``j nu E - A`` per node serves both.

No Lyapunov equation is iterated and no pencil is projected, so nothing depends on the
convergence of ADI shifts or on the stability of Ritz values: this is what works on a
lightly damped, strongly non-normal structural model (the many-section wing), where
low-rank ADI stalls and Galerkin projections have unstable Ritz values. The price is
one complex sparse LU per node, some hundreds to a few thousand nodes.

* :func:`band_gramians`: finite bands, panels in ``nu`` itself.
* :func:`axis_gramians`: the whole axis, ``nu = c tan t`` with ``t in [0, pi/2)``; the
  integrand in ``t`` stays bounded as ``t -> pi/2`` (``|x|^2 ~ |E^{-1} F|^2 / nu^2``
  against ``d nu / d t = c / cos^2 t``). The first panels are logarithmic in ``nu``
  from a decade below the slowest pole to the fastest (:func:`spectrum_bounds`), so
  every decade where a pole sits starts with its own panels.

Panels are halved where ``||Z_p Z_p^T - Z_l Z_l^T - Z_r Z_r^T||_2`` (a panel's rule
against its two halves', exact by a QR factorisation of the thin stacked factors) is
largest, until the sum over panels is at most ``tol`` of ``||X||_2``. A panel whose
halving does not halve an estimate already below ``1e-6`` of the Gramian is taken to be
at the rounding floor of the solves and left alone. The estimate is that of an adaptive
rule, not a bound: a resonance narrower than a panel's node spacing that neither rule
sees would be missed (the logarithmic start panels, 24 nodes per panel and decade
quarter, are what makes that unlikely for damping ratios above about 1e-3).

References
----------
Gawronski, W. and Juang, J.-N. (1990) Model reduction in limited time and frequency
intervals. Int. J. Syst. Sci. 21(2), 349-376 (the band-limited Gramians).
Antoulas, A. C. (2005) Approximation of Large-Scale Dynamical Systems, SIAM, Section 4.3
(the Gramians as integrals of the resolvent).
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Sequence

import numpy as np
import scipy.sparse.linalg as spla

from ..checks import integer, positive_float
from ..errors import ConvergenceWarning, WingromError
from .lowrank import ADIResult, compress
from .progress import solver_bar
from .sparse import SparseStateSpace, sparse_lu

Band = tuple[float, float]

#: Gauss-Legendre rule of each quadrature panel.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
#: Logarithmic start panels per decade of the spectrum (:func:`axis_gramians`).
PANELS_PER_DECADE = 4
#: Singular values of a panel's factor below this times ``sqrt(||X||_2)`` are dropped.
_CUT = 1e-12


def _nodes(lo: float, hi: float, c: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Nodes ``nu`` and weights of the Gauss rule on ``[lo, hi]`` (``t`` when ``c``)."""
    t = 0.5 * (hi + lo) + 0.5 * (hi - lo) * _GL_X
    w = 0.5 * (hi - lo) * _GL_W
    if c is None:
        return t, w
    return c * np.tan(t), w * c / np.cos(t) ** 2


def _panel_factors(
    sys: SparseStateSpace,
    lo: float,
    hi: float,
    rhs: Sequence[np.ndarray],
    trans: Sequence[bool],
    c: float | None,
) -> list[np.ndarray]:
    """``Z`` with ``Z Z^T`` the Gauss rule of ``(1/pi) int Re x x^H d nu`` per side."""
    out: list[list[np.ndarray]] = [[] for _ in rhs]
    for x, w in zip(*_nodes(lo, hi, c), strict=True):
        lu = sparse_lu(sys.shifted(1j * x), "sys.A", f"j nu E - A at nu={x:.6g}")
        s = np.sqrt(w / np.pi)
        for i, (F, tr) in enumerate(zip(rhs, trans, strict=True)):
            X = lu.solve(F.astype(complex), trans="T" if tr else "N")
            out[i] += [s * X.real, s * X.imag]
    return [np.hstack(o) for o in out]


def _gram_norm(Z: np.ndarray, signs: np.ndarray | None = None) -> float:
    """``||Z diag(signs) Z^T||_2`` from a QR factorisation of ``Z`` (``O(n k^2)``)."""
    if Z.shape[1] == 0:
        return 0.0
    R = np.linalg.qr(Z, mode="r")
    S = R * signs[None, :] @ R.T if signs is not None else R @ R.T
    return float(np.max(np.abs(np.linalg.eigvalsh(S))))


def _top_eig(Z: np.ndarray) -> float:
    """``||Z Z^T||_2`` by power iteration on ``Z^T Z`` (to 1e-3: it scales a tolerance)."""
    v = np.ones(Z.shape[1])
    lam = new = 0.0
    for _ in range(100):
        w = Z.T @ (Z @ v)
        new = float(np.linalg.norm(w))
        if new == 0.0:
            return 0.0
        v = w / new
        if abs(new - lam) <= 1e-3 * new:
            break
        lam = new
    return new


def _split_error(whole: np.ndarray, left: np.ndarray, right: np.ndarray) -> float:
    """``||W W^T - L L^T - R R^T||_2``: a panel's Gauss rule against its two halves'."""
    Z = np.hstack([whole, left, right])
    signs = np.r_[np.ones(whole.shape[1]), -np.ones(left.shape[1] + right.shape[1])]
    return _gram_norm(Z, signs)


def _compressed(parts: Sequence[np.ndarray], scale: float) -> np.ndarray:
    """``Z`` with ``Z Z^T = sum P P^T`` up to ``1e-24 scale`` (``scale = ||sum P P^T||_2``).

    Each panel's factor is compressed on its own (its nodes' resolvents are nearly
    parallel) by :func:`~wingrom.lti.lowrank.compress` against the whole Gramian:
    singular values of ``P`` below ``1e-12 sqrt(scale)`` are dropped, which keeps what the
    HSVs of a badly scaled model need. The stack is not compressed again (a QR of ``n x
    k`` with ``k`` in the thousands; the balancing's sketched SVD of ``Zo^T E Zc`` does
    that rank reduction for less), and nothing ``n x n`` is formed.
    """
    return np.hstack([compress(P, _CUT**2, scale=scale) for P in parts])


def _adaptive(
    sys: SparseStateSpace,
    rhs: Sequence[np.ndarray],
    trans: Sequence[bool],
    edges: Sequence[float],
    c: float | None,
    names: Sequence[str],
    tol: float,
    max_nodes: int,
) -> tuple[list[ADIResult], dict[str, int]]:
    """The adaptive panel rule shared by :func:`band_gramians` and :func:`axis_gramians`."""
    k = len(rhs)
    if 24 * len(edges) > max_nodes:
        raise WingromError(
            f"max_nodes: the {len(edges)} start panels alone take {24 * len(edges)} nodes "
            f"(24 each), more than max_nodes={max_nodes}; raise max_nodes"
        )

    def _halves(lo: float, hi: float) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """The Gauss factors of the two halves of ``[lo, hi]``."""
        mid = 0.5 * (lo + hi)
        return (
            _panel_factors(sys, lo, mid, rhs, trans, c),
            _panel_factors(sys, mid, hi, rhs, trans, c),
        )

    # leaf panels: (lo, hi) -> (factors of the two halves, error estimate per side)
    leaves: dict[tuple[float, float], tuple[list[np.ndarray], list[float]]] = {}
    nodes = 0
    for lo, hi in edges:
        whole = _panel_factors(sys, lo, hi, rhs, trans, c)
        left, right = _halves(lo, hi)
        nodes += 24
        leaves[(lo, hi)] = (
            [np.hstack([a, b]) for a, b in zip(left, right, strict=True)],
            [_split_error(whole[i], left[i], right[i]) for i in range(k)],
        )

    def _factors() -> list[np.ndarray]:
        """The accepted (finer) factors of all leaf panels, per Gramian."""
        return [np.hstack([f[i] for f, _ in leaves.values()]) for i in range(k)]

    norms = [_top_eig(Z) for Z in _factors()]
    for nm, nrm in zip(names, norms, strict=True):
        if not nrm > 0:
            raise WingromError(f"{nm}: the Gramian is zero (a zero right-hand side, or no band)")
    err = [sum(e[i] for _, e in leaves.values()) / norms[i] for i in range(k)]
    # a panel whose halving no longer halves its error estimate while that is already at
    # 1e-6 of the Gramian sees rounding (the badly scaled 500-section wing: solves good to
    # ~1e-8), not an unresolved peak: it is not refined further
    floor: set[tuple[tuple[float, float], int]] = set()

    def _open_sides() -> list[int]:
        """Gramians above ``tol`` with a panel left to refine."""
        return [i for i in range(k) if err[i] > tol and any((p, i) not in floor for p in leaves)]

    bar = solver_bar("quadrature nodes", max_nodes, sys.n)
    bar.update(nodes)
    while _open_sides() and nodes + 32 <= max_nodes:
        bar.update(32)
        bar.set_postfix_str(f"error {max(err):.2e} (tol {tol:.0e})")
        side = max(_open_sides(), key=lambda i: err[i])
        key = max((p for p in leaves if (p, side) not in floor), key=lambda p: leaves[p][1][side])
        (lo, hi), (fine, parent) = key, leaves.pop(key)
        mid = 0.5 * (lo + hi)
        children = []
        for a, b in ((lo, mid), (mid, hi)):
            # the accepted half of the parent is the coarse rule of the new panel
            coarse = [f[:, : f.shape[1] // 2] if a == lo else f[:, f.shape[1] // 2 :] for f in fine]
            left, right = _halves(a, b)
            nodes += 16
            leaves[(a, b)] = (
                [np.hstack([u, v]) for u, v in zip(left, right, strict=True)],
                [_split_error(coarse[i], left[i], right[i]) for i in range(k)],
            )
            children.append((a, b))
        for i in range(k):
            now = sum(leaves[ch][1][i] for ch in children)
            if ((key, i) in floor or parent[i] <= 1e-6 * norms[i]) and now > 0.5 * parent[i]:
                floor.update((ch, i) for ch in children)
        if len(leaves) % 16 == 0:
            norms = [_top_eig(Z) for Z in _factors()]
        err = [sum(e[i] for _, e in leaves.values()) / norms[i] for i in range(k)]
    Zs = [_compressed([f[i] for f, _ in leaves.values()], norms[i]) for i in range(k)]
    if max(err) > tol:
        warnings.warn(
            f"quadrature Gramians: relative error estimate {max(err):.3g} > tol={tol:g} after "
            f"{nodes} quadrature nodes ({'rounding floor of the solves' if floor else 'max_nodes'}"
            "); the factors are accurate only to about that (raise max_nodes, solver_options"
            "['max_nodes'] of a Balancer, or scale the model)",
            ConvergenceWarning,
            stacklevel=3,
        )
    cuts = np.array(sorted({e for p in leaves for e in p}))
    if c is not None:
        cuts = c * np.tan(cuts)
    out = [ADIResult(Zs[i], float(err[i]), nodes, err[i] <= tol, cuts) for i in range(k)]
    bar.close()
    return out, {"nodes": nodes, "panels": len(leaves)}


def _as_rhs(
    sys: SparseStateSpace, rhs: Sequence[np.ndarray] | None, trans: Sequence[bool] | None
) -> tuple[list[np.ndarray], list[bool], list[str]]:
    """Right-hand sides (``B``, ``C^T`` by default), their flags and their names."""
    if rhs is None:
        B = np.asarray(sys.B, dtype=float)
        return [B, np.ascontiguousarray(sys.C.T, dtype=float)], [False, True], ["sys.B", "sys.C"]
    F = [np.asarray(f, dtype=float).reshape(sys.n, -1) for f in rhs]
    tr = [bool(t) for t in (trans if trans is not None else [False] * len(F))]
    if len(tr) != len(F):
        raise WingromError("trans: give one flag per right-hand side")
    return F, tr, [f"rhs[{i}]" for i in range(len(F))]


def band_gramians(
    sys: SparseStateSpace,
    bands: Sequence[Band],
    *,
    tol: float = 1e-8,
    max_nodes: int = 2000,
) -> tuple[ADIResult, ADIResult, dict[str, int]]:
    """Low-rank factors of the frequency-limited Gramians by adaptive quadrature.

    ``P_Omega = (1/2 pi) int_Omega x x^H d nu`` with ``x = (j nu E - A)^{-1} B`` over the
    bands and their mirror images, and ``Q_Omega`` (in the convention of
    :func:`~wingrom.lti.lowrank.lradi`, ``Zo^T E Zc`` giving the HSVs) with ``(j nu E -
    A)^{-H} C^T``; 8 panels per band to start (see the module docstring).

    Parameters
    ----------
    sys : SparseStateSpace
        Stable system.
    bands : list of (w1, w2)
        Validated finite bands (rad/s).
    tol : float
        Relative error estimate (2-norm) of each Gramian.
    max_nodes : int
        Most quadrature nodes (one sparse complex LU each).

    Returns
    -------
    controllability, observability : ADIResult
        ``Z`` factors; ``residual`` holds the relative error estimate, ``iterations``
        the number of nodes, ``shifts`` the panel edges.
    info : dict
        ``nodes``, ``panels``.

    Raises
    ------
    WingromError
        For an infinite band edge (use :func:`axis_gramians`, the Gramians of ``bt``),
        a zero ``B`` or ``C``, or a ``max_nodes`` below the start panels' 24 per panel.

    Warns
    -----
    ConvergenceWarning
        When ``max_nodes`` is reached above ``tol``.

    References
    ----------
    Gawronski, W. and Juang, J.-N. (1990) Model reduction in limited time and frequency
    intervals. Int. J. Syst. Sci. 21(2), 349-376 (the band-limited Gramians; paper eq 7).

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> g = SparseStateSpace(sp.diags([-1.0]), [[1.0]], [[1.0]])
    >>> rc, ro, info = band_gramians(g, [(0.0, 2.0)])
    >>> round(float((rc.Z @ rc.Z.T)[0, 0]), 10), round(float(np.arctan(2.0) / np.pi), 10)
    (0.3524163823, 0.3524163823)
    """
    tol = positive_float(tol, "tol")
    max_nodes = integer(max_nodes, "max_nodes", low=8)
    if any(np.isinf(w2) for _, w2 in bands):
        raise WingromError(
            "band: the quadrature Gramians need finite bands; for the whole axis use 'bt'"
        )
    rhs, trans, names = _as_rhs(sys, None, None)
    edges = [p for w1, w2 in bands for p in itertools.pairwise(np.linspace(w1, w2, 9))]
    (rc, ro), info = _adaptive(sys, rhs, trans, edges, None, names, tol, max_nodes)
    return rc, ro, info


def spectrum_bounds(sys: SparseStateSpace) -> tuple[float, float]:
    """The smallest and largest moduli of the finite eigenvalues of ``(A, E)``.

    The largest by ARPACK on ``E^{-1} A`` and the smallest on ``A^{-1} E`` (``which="LM"``,
    a fixed start vector, 1e-3 relative: they place quadrature panels, nothing more),
    with solves by the stored LU of ``E`` and one sparse LU of ``A``. Where ARPACK does
    not converge the induced 1-norms take their place, ``1 / ||A^{-1} E||_1 <= |lambda|
    <= ||E^{-1} A||_1`` (SciPy's block estimator): still bounds, but loose on a badly
    scaled model (the 40-section wing: ``||E^{-1} A||_1 = 1.8e13``, spectral radius
    about ``1e6``).

    Parameters
    ----------
    sys : SparseStateSpace
        The system (``A`` nonsingular).

    Returns
    -------
    lo, hi : float
        The moduli (rad/s).

    Raises
    ------
    WingromError
        If ``A`` is singular (a pole at the origin).

    References
    ----------
    Higham, N. J. and Tisseur, F. (2000) A block algorithm for matrix 1-norm estimation.
    SIAM J. Matrix Anal. Appl. 21(4), 1185-1201.

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> g = SparseStateSpace(sp.diags([-0.5, -2.0, -40.0, -7.0]), [[1.0]] * 4, [[1.0] * 4])
    >>> [round(v, 6) for v in spectrum_bounds(g)]
    [0.5, 40.0]
    """
    n = sys.n
    E, A = sys.E_or_identity, sys.A
    lu = sparse_lu(A, "sys.A", "A (a pole at the origin)")
    ea = spla.LinearOperator(
        (n, n),
        matvec=lambda x: sys.e_solve((A @ x).reshape(n, -1)).ravel(),
        rmatvec=lambda x: (A.T @ sys.e_solve(x.reshape(n, -1), trans=True)).ravel(),
        dtype=float,
    )
    ae = spla.LinearOperator(
        (n, n),
        matvec=lambda x: lu.solve(E @ x),
        rmatvec=lambda x: E.T @ lu.solve(np.ascontiguousarray(x), trans="T"),
        dtype=float,
    )
    radius = []
    for op in (ea, ae):
        if n <= 3:  # ARPACK wants k < n - 1: the few eigenvalues directly
            M = np.column_stack([op.matvec(e) for e in np.eye(n)])
            radius.append(float(np.max(np.abs(np.linalg.eigvals(M)))))
            continue
        try:
            v0 = np.ones(n) / np.sqrt(n)
            lam = spla.eigs(
                op, k=1, which="LM", tol=1e-3, v0=v0, maxiter=50 * n, return_eigenvectors=False
            )
            radius.append(float(np.max(np.abs(lam))))
        except spla.ArpackNoConvergence:
            radius.append(float(spla.onenormest(op)))
    return 1.0 / radius[1], radius[0]


def axis_gramians(
    sys: SparseStateSpace,
    rhs: Sequence[np.ndarray] | None = None,
    trans: Sequence[bool] | None = None,
    *,
    tol: float = 1e-10,
    max_nodes: int = 6000,
) -> tuple[list[ADIResult], dict[str, float]]:
    """Low-rank Gramian factors over the whole imaginary axis by adaptive quadrature.

    Equation ``i`` is ``A X E^T + E X A^T + F F^T = 0`` (``trans[i] = False``) or ``A^T
    X E + E^T X A + F F^T = 0`` (``True``), ``F = rhs[i]``, as for
    :func:`~wingrom.lti.lowrank.lradi`; ``X = (1/2 pi) int (j nu E - A)^{-1} F F^T (j nu
    E - A)^{-H} d nu`` is integrated with ``nu = c tan t`` (see the module docstring).
    Use it where low-rank ADI stalls (lightly damped structural models). The system must
    be stable, and that is not checked: an unstable system's integral is finite but is
    not its Gramian.

    Parameters
    ----------
    sys : SparseStateSpace
        Stable system.
    rhs : sequence of ndarray, optional
        Right-hand-side factors; ``[B, C^T]`` when omitted.
    trans : sequence of bool, optional
        Per right-hand side, whether it is the transposed equation; ``[False, True]``
        with the default ``rhs``, all ``False`` otherwise.
    tol : float
        Relative error estimate (2-norm) of each Gramian.
    max_nodes : int
        Most quadrature nodes (one sparse complex LU each).

    Returns
    -------
    list of ADIResult
        One per equation; ``residual`` is the relative error estimate, ``iterations`` the
        number of nodes, ``shifts`` the panel edges in ``nu``.
    info : dict
        ``nodes``, ``panels``, and the spectrum bounds ``lo``, ``hi`` that placed the
        first panels.

    Raises
    ------
    WingromError
        For a zero right-hand side, a singular ``A``, mismatched ``trans``, or a
        ``max_nodes`` below what the start panels take.

    Warns
    -----
    ConvergenceWarning
        When ``max_nodes`` is reached, or the rounding floor of the solves, above ``tol``.

    References
    ----------
    Antoulas, A. C. (2005) Approximation of Large-Scale Dynamical Systems, SIAM, Section
    4.3 (the Gramians as integrals of the resolvent; paper eqs 7-9 with the whole axis).

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> g = SparseStateSpace(sp.diags([-1.0, -3.0]), [[1.0], [1.0]], [[1.0, 0.0]])
    >>> (rc, ro), info = axis_gramians(g)
    >>> bool(np.allclose(rc.Z @ rc.Z.T, [[0.5, 0.25], [0.25, 1 / 6]], atol=1e-9))
    True
    """
    tol = positive_float(tol, "tol")
    max_nodes = integer(max_nodes, "max_nodes", low=8)
    F, tr, names = _as_rhs(sys, rhs, trans)
    lo, hi = spectrum_bounds(sys)
    # log panels from a decade below the slowest pole to the bound of the fastest; one
    # panel [0, lo/10] below, and the tail [hi, inf) is t in [pi/4, pi/2) with c = hi
    ndec = max(np.log10(hi / lo) + 1.0, 1.0)
    nus = np.geomspace(lo / 10.0, hi, int(np.ceil(PANELS_PER_DECADE * ndec)) + 1)
    t = np.r_[0.0, np.arctan(nus / hi), 0.5 * np.pi]
    out, info = _adaptive(sys, F, tr, list(itertools.pairwise(t)), hi, names, tol, max_nodes)
    return out, {**info, "lo": lo, "hi": hi}
