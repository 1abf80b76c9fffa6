"""Exact zero-order-hold simulation of a :class:`~wingrom.system.StateSpace`.

The input is held constant over each sample interval ``dt``; the discrete system is
``x[k+1] = Ad x[k] + Bd u[k]``, ``y[k] = C x[k] + D u[k]`` with
``Ad = exp(A dt)`` and ``Bd = int_0^dt exp(A s) ds B`` (the same convention as
:func:`scipy.signal.cont2discrete` with ``method='zoh'`` and :func:`scipy.signal.dlsim`).

:func:`simulate` runs the discretisation and the recursion in the real Schur basis of
``A`` that the system already holds (:attr:`StateSpace.schur`): ``exp`` of the
quasi-triangular factor is quasi-triangular with the same 1x1 and 2x2 diagonal blocks,
so the recursion is solved block by block from the last one upwards, the coupling to
the states below applied as real matrix products over the whole record. A 1x1 block
is a real first-order filter, a 2x2 block (a complex pair) two complex ones after a
unitary 2x2 rotation that triangularises it; :func:`scipy.signal.lfilter` runs each over
the whole record at once. There is no per-time-step Python loop, every basis change is
orthogonal or unitary, so the result equals ``dlsim`` to round-off; and the record, the
states and the products stay real (a complex Schur basis would need four times the
arithmetic for the input projection and the coupling).
:func:`discretize` uses the triangular complex Schur form.
"""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np
import scipy.linalg as sla

from ..checks import positive_float, real_matrix
from ..errors import NonFiniteError, ShapeError, UnstableSystemError
from .system import StateSpace, as_statespace

_BLOCK = 24  # Schur states per group: the coupling inside a group is applied block by block


#: ZOH matrices of each live system by sample time (dropped with the system).
_ZOH: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _triangular_zoh(sys: StateSpace, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``(E, G)`` with ``E = exp(Tc dt)`` (upper triangular) and ``G`` the held-input map."""
    sf = sys.schur
    T, Z = sf.complex_form
    n, m = sys.n, sys.ninputs
    Bt = Z.conj().T @ (sys.B / sf.d[:, None])
    M = np.zeros((n + m, n + m), dtype=complex)
    M[:n, :n] = T * dt
    M[:n, n:] = Bt * dt
    F = sla.expm(M)
    return np.triu(F[:n, :n]), F[:n, n:]


def _quasi_triangular_zoh(sys: StateSpace, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``(E, G)`` with ``E = exp(T dt)`` for the real Schur factor ``T``, and ``G`` likewise.

    ``E`` keeps the diagonal blocks of ``T``: entries below them are set to zero (they
    are round-off of the exponential of a quasi-triangular matrix).
    """
    sf = sys.schur
    n, m = sys.n, sys.ninputs
    M = np.zeros((n + m, n + m))
    M[:n, :n] = sf.T * dt
    M[:n, n:] = (sf.U.T @ (sys.B / sf.d[:, None])) * dt
    F = sla.expm(M)
    E = np.triu(F[:n, :n])
    sub = np.flatnonzero(np.diag(sf.T, -1) != 0.0)
    E[sub + 1, sub] = F[sub + 1, sub]
    return E, F[:n, n:]


def _zoh_checked(
    sys: StateSpace, dt: float, zoh: Any = _triangular_zoh
) -> tuple[np.ndarray, np.ndarray]:
    """``zoh(sys, dt)``, with an overflow of ``exp(A dt)`` reported as an error."""
    with np.errstate(over="ignore", invalid="ignore"):
        E, G = zoh(sys, dt)
    if not (np.all(np.isfinite(E)) and np.all(np.isfinite(G))):
        raise UnstableSystemError(
            f"dt: exp(A dt) overflows at dt = {dt:g} (max Re of the poles "
            f"{sys.schur.eigenvalues.real.max():.4g} 1/s); use a shorter sample time"
        )
    return E, G


def discretize(sys: StateSpace, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold matrices ``(Ad, Bd)`` of ``sys`` for sample time ``dt`` (s).

    ``Ad = exp(A dt)``, ``Bd = int_0^dt exp(A s) ds B``, from one exponential of the
    augmented triangular matrix in the complex Schur basis (Van Loan 1978).

    Parameters
    ----------
    sys : StateSpace
        The continuous-time system.
    dt : float
        Sample time in seconds, > 0.

    Returns
    -------
    Ad : ndarray
        ``n x n`` state transition matrix.
    Bd : ndarray
        ``n x m`` held-input matrix.

    Raises
    ------
    WingromError
        If ``dt`` is not a positive number.

    References
    ----------
    Van Loan, C. F. (1978) Computing integrals involving the matrix exponential.
    IEEE Trans. Automat. Control 23(3), 395-404.

    Examples
    --------
    For ``x' = -x + u``: ``Ad = e^{-dt}`` and ``Bd = 1 - e^{-dt}``.

    >>> import numpy as np
    >>> from wingrom.lti import StateSpace
    >>> Ad, Bd = discretize(StateSpace([[-1.0]], [[1.0]], [[1.0]]), 0.1)
    >>> bool(np.isclose(Ad[0, 0], np.exp(-0.1))), bool(np.isclose(Bd[0, 0], 1 - np.exp(-0.1)))
    (True, True)
    """
    dt = positive_float(dt, "dt")
    if sys.n == 0:
        return np.zeros((0, 0)), np.zeros((0, sys.ninputs))
    # a system is immutable, and an analysis samples the same plant at the same frame
    # period many times (loops, margins, gust runs): keep its matrices with the system
    # (copies are returned, so a caller may change its own)
    per_dt = _ZOH.setdefault(sys, {})
    if dt not in per_dt:
        E, G = _zoh_checked(sys, dt)
        sf = sys.schur
        _, Z = sf.complex_form
        DZ = Z * sf.d[:, None]
        ZiD = Z.conj().T / sf.d[None, :]
        per_dt[dt] = (np.real(DZ @ E @ ZiD), np.real(DZ @ G))
    Ad, Bd = per_dt[dt]
    return Ad.copy(), Bd.copy()


def _check_input(sys: StateSpace, u: Any) -> np.ndarray:
    if isinstance(u, np.ndarray) and u.dtype == np.float64 and u.ndim == 2:
        # Already a real record (the study simulates hundreds of models on one record
        # of tens of MB): checked in place, not copied. A finite sum means finite
        # entries; only an overflowing sum needs the entry-wise test.
        with np.errstate(over="ignore", invalid="ignore"):
            total = np.sum(u)
        if not (np.isfinite(total) or np.all(np.isfinite(u))):
            raise NonFiniteError("u: contains NaN or Inf; remove or replace them")
    else:
        u = real_matrix(u, "u", ndim=(1, 2))
    if u.ndim == 1:
        if sys.ninputs != 1:
            raise ShapeError(
                f"u: 1-D input given but the system has {sys.ninputs} inputs; "
                "pass an array of shape (N, ninputs)"
            )
        u = u[:, None]
    if u.shape[1] != sys.ninputs:
        raise ShapeError(
            f"u: has {u.shape[1]} columns but the system has {sys.ninputs} inputs; "
            "pass an array of shape (N, ninputs)"
        )
    if u.shape[0] < 1:
        raise ShapeError("u: needs at least one sample")
    return u


def simulate(
    sys: StateSpace,
    u: Any,
    dt: float,
    x0: Any = None,
    *,
    return_states: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Response of ``sys`` to the sampled input ``u`` (shape ``(N, m)``) held over ``dt``.

    Returns ``y`` of shape ``(N, p)`` with ``y[k] = C x[k] + D u[k]`` (the first sample
    is the initial condition ``x0``, zero by default), and also ``x`` of shape
    ``(N, n)`` when ``return_states`` is true. Equal to ``scipy.signal.dlsim`` applied
    to the zero-order-hold discretisation, to round-off.

    Parameters
    ----------
    sys : StateSpace
        The continuous-time system (a python-control ``StateSpace`` is converted).
    u : array_like
        Input samples, shape ``(N, m)``; 1-D for a single-input system.
    dt : float
        Sample time in seconds, > 0.
    x0 : array_like, optional
        Initial state, shape ``(n,)``; zero by default.
    return_states : bool
        Also return the state trajectory.

    Returns
    -------
    y : ndarray
        Outputs, shape ``(N, p)``.
    x : ndarray
        States, shape ``(N, n)``; only with ``return_states``.

    Raises
    ------
    ShapeError
        If ``u`` or ``x0`` has the wrong shape.
    NonFiniteError
        If ``u`` or ``x0`` holds NaN or Inf.
    WingromError
        If ``dt`` is not a positive number.

    Examples
    --------
    The step response of ``1 / (s + 1)`` at the samples is ``1 - e^{-t}`` exactly:

    >>> import numpy as np
    >>> from wingrom.lti import StateSpace
    >>> y = simulate(StateSpace([[-1.0]], [[1.0]], [[1.0]]), np.ones(4), 0.1)
    >>> bool(np.allclose(y[:, 0], 1 - np.exp(-0.1 * np.arange(4))))
    True
    """
    sys = as_statespace(sys)
    dt = positive_float(dt, "dt")
    u = _check_input(sys, u)
    N, n = u.shape[0], sys.n
    if x0 is None:
        x0 = np.zeros(n)
    x0 = real_matrix(x0, "x0", ndim=1)
    if x0.shape != (n,):
        raise ShapeError(f"x0: has shape {x0.shape}, expected ({n},)")
    y = u @ sys.D.T
    if n == 0:
        return (y, np.zeros((N, 0))) if return_states else y
    sf = sys.schur
    E, G = _zoh_checked(sys, dt, _quasi_triangular_zoh)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below
        V = _real_schur_states(E, G @ u.T, sf.U.T @ (x0 / sf.d), N)
        DU = sf.U * sf.d[:, None]
        y += ((sys.C @ DU) @ V).T
        x = (DU @ V).T if return_states else None
    if not np.all(np.isfinite(y)) or (x is not None and not np.all(np.isfinite(x))):
        re = float(sf.eigenvalues.real.max())
        if re < 0:
            raise NonFiniteError("u: the response overflows double precision; scale the input down")
        raise UnstableSystemError(
            f"sys: the response overflows double precision within {N} samples (max Re of the "
            f"poles {re:.4g} 1/s, growth over the record exp({re * N * dt:.3g})); shorten u, "
            "or stabilise the model first"
        )
    return (y, x) if return_states else y


def _first_order(e: complex, r: np.ndarray, w0: complex) -> np.ndarray:
    """``w[k+1] = e w[k] + r[k]`` from ``w[0] = w0``, over the whole record."""
    import scipy.signal as ss  # loads much of SciPy: here, not on `import wingrom`

    w = np.empty(r.shape[0], dtype=np.result_type(e, r, w0))
    w[0] = w0
    if r.shape[0] > 1:
        w[1:] = ss.lfilter([1.0], [1.0, -e], r[:-1], zi=[e * w0])[0]
    return w


def _pair_rotation(Eb: np.ndarray) -> np.ndarray:
    """Unitary ``Q`` with ``Q Eb Q^H`` upper triangular, for a real 2x2 ``Eb``.

    Its first row is the conjugate of a unit eigenvector ``(lambda - d, c)`` of
    ``Eb = [[a, b], [c, d]]`` (the rotation of :func:`scipy.linalg.rsf2csf`).
    """
    (a, b), (c, d) = Eb
    mu = 0.5 * (a + d) + np.sqrt(complex(0.25 * (a - d) ** 2 + b * c)) - d
    rr = float(np.hypot(abs(mu), abs(c)))
    if rr == 0.0:  # already triangular
        return np.eye(2, dtype=complex)
    cs, sn = mu / rr, c / rr
    return np.array([[np.conj(cs), sn], [-sn, cs]])


def _diagonal_blocks(E: np.ndarray) -> list[tuple[int, int]]:
    """``(start, stop)`` of the 1x1 and 2x2 diagonal blocks of quasi-triangular ``E``."""
    n = E.shape[0]
    out, i = [], 0
    while i < n:
        k = 2 if i + 1 < n and E[i + 1, i] != 0.0 else 1
        out.append((i, i + k))
        i += k
    return out


def _real_schur_states(E: np.ndarray, F: np.ndarray, v0: np.ndarray, N: int) -> np.ndarray:
    """States ``(n, N)`` of ``v[k+1] = E v[k] + F[:, k]`` from ``v0``, quasi-triangular ``E``.

    Diagonal blocks are solved from the last one upwards; the coupling to the states
    below a group of about ``_BLOCK`` states is one matrix product over the record, that
    inside the group one product per block. ``F`` is overwritten.
    """
    n = E.shape[0]
    V = np.empty((n, N))
    blocks = _diagonal_blocks(E)
    groups: list[list[tuple[int, int]]] = [[]]
    for blk in reversed(blocks):  # groups of whole blocks, from the bottom
        if sum(b1 - b0 for b0, b1 in groups[-1]) + blk[1] - blk[0] > _BLOCK:
            groups.append([])
        groups[-1].append(blk)
    for group in groups:
        lo, hi = group[-1][0], group[0][1]
        if hi < n:  # coupling to every state below the group, as one matrix product
            F[lo:hi] += E[lo:hi, hi:] @ V[hi:]
        for b0, b1 in group:
            r = F[b0:b1] if b1 == hi else F[b0:b1] + E[b0:b1, b1:hi] @ V[b1:hi]
            if b1 - b0 == 1:
                V[b0] = _first_order(E[b0, b0], r[0], v0[b0])
                continue
            # a complex pair: rotate the 2x2 block to triangular, two complex filters
            Q = _pair_rotation(E[b0:b1, b0:b1])
            Et = Q @ E[b0:b1, b0:b1] @ Q.conj().T
            rho, g0 = Q @ r, Q @ v0[b0:b1]
            w2 = _first_order(Et[1, 1], rho[1], g0[1])
            w1 = _first_order(Et[0, 0], rho[0] + Et[0, 1] * w2, g0[0])
            V[b0:b1] = (Q.conj().T @ np.vstack([w1, w2])).real
    return V
