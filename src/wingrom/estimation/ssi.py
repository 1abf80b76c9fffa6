"""Covariance-driven stochastic subspace identification (output-only modal analysis).

* :func:`output_covariances` - output covariances ``R_i = E[y_{k+i} y_k^T]`` from the
  samples that are present (NaN marks a lost or rejected sample: every product is
  averaged over the pairs where both samples exist, with the counts kept), summed per
  time block so that block-deleted estimates cost nothing extra;
* :func:`block_rows` - the number of block rows of the Hankel matrix for a record: as
  few as represent the lowest mode of interest and the model orders;
* :func:`ssi_cov` - block Hankel matrix of the covariances, its SVD, the poles at a range
  of model orders, the stabilisation diagram, automatic selection of the stable poles by
  clustering, and modal frequencies and damping ratios with confidence intervals.

The intervals come from the delete-one-block jackknife over ``blocks`` contiguous time
blocks: each block's covariance sums are left out in turn, the whole estimate (the same
orders, the same pole matching) is repeated, and the spread of the replicates gives the
variance (Student's t with ``blocks - 1`` degrees of freedom). This is the same data
model as the first-order covariance of Reynders, Pintelon and De Roeck (2008), which
estimates the covariance of the Hankel matrix from independent blocks too, with the
sensitivity of the eigenvalues taken numerically instead of linearised; the estimate
averaged over the stable orders is a smooth function of the covariances, for which the
jackknife is consistent, and the order-to-order spread is part of each replicate.

References
----------
Peeters, B. and De Roeck, G. (1999) Reference-based stochastic subspace identification
for output-only modal analysis. Mech. Syst. Signal Process. 13(6), 855-878.
Reynders, E., Pintelon, R. and De Roeck, G. (2008) Uncertainty bounds on modal parameters
obtained from stochastic subspace identification. Mech. Syst. Signal Process. 22(4),
948-969. Efron, B. and Stein, C. (1981) The jackknife estimate of variance. Ann. Statist.
9(3), 586-596.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla

from ..checks import integer, positive_float
from ..errors import EstimationError, ShapeError

__all__ = [
    "Covariances",
    "Diagram",
    "SSIMode",
    "SSIResult",
    "StabilityCriteria",
    "block_rows",
    "output_covariances",
    "ssi_cov",
]


@dataclass(frozen=True)
class Covariances:
    """Output covariances of a record, summed per time block.

    Attributes
    ----------
    sums : ndarray, shape (blocks, lags, m, m)
        ``sum_k y_{k+i} y_k^T`` over the pairs of present samples whose earlier index
        ``k`` lies in the block.
    counts : ndarray, shape (blocks, lags, m, m)
        The number of those pairs.
    mean : ndarray, shape (m,)
        The channel means removed first.

    Examples
    --------
    >>> c = output_covariances(np.arange(12.0).reshape(6, 2), 2, blocks=2)
    >>> c.sums.shape, c.R().shape
    ((2, 2, 2, 2), (2, 2, 2))
    """

    sums: np.ndarray
    counts: np.ndarray
    mean: np.ndarray

    def R(self, leave_out: int | None = None) -> np.ndarray:
        """Covariances ``R_i`` (lags ``0 .. lags-1``), optionally without one block.

        Parameters
        ----------
        leave_out : int, optional
            A block to leave out (the jackknife replicate).

        Returns
        -------
        ndarray, shape (lags, m, m)
            The pair-averaged covariances.

        Raises
        ------
        EstimationError
            When some channel pair has no present pair of samples at some lag.

        Examples
        --------
        >>> y = np.array([[1.0], [-1.0], [1.0], [-1.0]])
        >>> output_covariances(y, 2, blocks=1).R()[:, 0, 0].tolist()
        [1.0, -1.0]
        """
        s, c = self.sums.sum(axis=0), self.counts.sum(axis=0)
        if leave_out is not None:
            s, c = s - self.sums[leave_out], c - self.counts[leave_out]
        if np.any(c < 1):
            raise EstimationError(
                "y: some pair of channels is never present together at some lag; "
                "drop the channel or supply a longer record"
            )
        return s / c


def output_covariances(y: Any, lags: int, *, blocks: int = 1) -> Covariances:
    """Output covariances from the samples that are present, summed per time block.

    Parameters
    ----------
    y : array_like, shape (N, m)
        Output samples; NaN marks a missing one (lost or rejected), which contributes to
        no product - nothing is interpolated.
    lags : int
        Number of lags ``0 .. lags - 1``.
    blocks : int
        Number of contiguous time blocks of the sums (for the jackknife).

    Returns
    -------
    Covariances
        The block sums and counts.

    Raises
    ------
    ShapeError
        For ``y`` not 2-D or shorter than ``lags * blocks`` samples.
    EstimationError
        For a channel with no sample present.

    Examples
    --------
    >>> y = np.array([[1.0, np.nan], [-1.0, 2.0], [1.0, -2.0], [-1.0, 2.0]])
    >>> c = output_covariances(y, 2)
    >>> c.counts[0, 0].tolist()  # pairs present at lag 0 and 1
    [[4.0, 3.0], [3.0, 3.0]]
    """
    y = np.asarray(y, dtype=float)
    if y.ndim != 2:
        raise ShapeError(f"y: must be 2-D (samples x channels), got {y.ndim}-D")
    lags = integer(lags, "lags", low=1)
    blocks = integer(blocks, "blocks", low=1)
    N, m = y.shape
    if N < lags * blocks + lags:
        raise ShapeError(
            f"y: {N} samples are too few for {lags} lags in {blocks} blocks; "
            f"need at least {lags * blocks + lags}"
        )
    if np.any(np.isinf(y)):
        raise EstimationError("y: must not contain infinities (mark missing samples with NaN)")
    present = np.isfinite(y)
    if not np.all(present.any(axis=0)):
        bad = np.where(~present.any(axis=0))[0].tolist()
        raise EstimationError(f"y: channels {bad} have no sample present; drop them")
    mean = np.array([y[present[:, j], j].mean() for j in range(m)])
    y0 = np.where(present, y - mean, 0.0)
    p = present.astype(float)
    edges = np.linspace(0, N, blocks + 1).astype(int)
    sums = np.zeros((blocks, lags, m, m))
    counts = np.zeros((blocks, lags, m, m))
    for b in range(blocks):
        k0, k1 = edges[b], edges[b + 1]
        for i in range(lags):
            stop = min(k1, N - i)
            sums[b, i] = y0[k0 + i : stop + i].T @ y0[k0:stop]
            counts[b, i] = p[k0 + i : stop + i].T @ p[k0:stop]
    return Covariances(sums, counts, mean)


@dataclass(frozen=True)
class StabilityCriteria:
    """When a pole is stable, admissible, and which stable poles make a mode.

    Attributes
    ----------
    frequency : float
        Largest relative frequency change to the nearest pole one order lower.
    damping : float
        Largest damping-ratio change (absolute) to that pole.
    mac : float
        Smallest modal assurance criterion of the two mode shapes.
    damping_max : float
        Largest damping ratio admitted (more heavily damped poles are not resolved by a
        record of finite length and are left out of the diagram).
    min_fraction : float
        Smallest share of the orders in which a cluster of stable poles must appear to be
        reported as a mode.

    Examples
    --------
    >>> StabilityCriteria().mac
    0.95
    """

    frequency: float = 0.02
    damping: float = 0.04
    mac: float = 0.95
    damping_max: float = 0.2
    min_fraction: float = 0.6


@dataclass(frozen=True)
class Diagram:
    """Stabilisation diagram: every admissible pole at every order.

    Attributes
    ----------
    order : ndarray of int
        Model order of each pole.
    frequency : ndarray
        Frequency (Hz).
    damping : ndarray
        Damping ratio.
    stable : ndarray of bool
        Whether the pole meets all the stability criteria.
    mode : ndarray of int
        The reported mode the pole belongs to (-1 for none).

    Examples
    --------
    >>> d = Diagram(np.array([2]), np.array([3.0]), np.array([0.02]), np.array([True]),
    ...             np.array([0]))
    >>> int(d.order.size)
    1
    """

    order: np.ndarray
    frequency: np.ndarray
    damping: np.ndarray
    stable: np.ndarray
    mode: np.ndarray


@dataclass(frozen=True)
class SSIMode:
    """One identified mode.

    Attributes
    ----------
    frequency : float
        Frequency (Hz), the mean over the stable orders.
    damping : float
        Damping ratio, likewise.
    frequency_interval, damping_interval : tuple of float
        Confidence intervals (``level`` of :func:`ssi_cov`).
    frequency_std, damping_std : float
        Jackknife standard deviations.
    shape : ndarray, complex
        Mode shape at the channels (unit norm, largest component real).
    orders : tuple of int
        The orders whose poles make the mode.

    Examples
    --------
    >>> m = SSIMode(3.0, 0.02, (2.9, 3.1), (0.01, 0.03), 0.05, 0.005, np.ones(1), (4,))
    >>> m.damping_interval[0] < m.damping < m.damping_interval[1]
    True
    """

    frequency: float
    damping: float
    frequency_interval: tuple[float, float]
    damping_interval: tuple[float, float]
    frequency_std: float
    damping_std: float
    shape: np.ndarray
    orders: tuple[int, ...]


@dataclass(frozen=True)
class SSIResult:
    """Output of :func:`ssi_cov`.

    Attributes
    ----------
    modes : tuple of SSIMode
        The identified modes, by ascending frequency.
    diagram : Diagram
        The stabilisation diagram.
    singular_values : ndarray
        Leading singular values of the block Hankel matrix (one more than the highest
        order).
    lags : int
        Block rows of the Hankel matrix.
    blocks : int
        Jackknife blocks.
    level : float
        Confidence level of the intervals.

    Examples
    --------
    >>> r = SSIResult((), Diagram(*(np.zeros(0),) * 5), np.ones(2), 10, 8, 0.95)
    >>> len(r.modes)
    0
    """

    modes: tuple[SSIMode, ...]
    diagram: Diagram
    singular_values: np.ndarray
    lags: int
    blocks: int
    level: float


def _hankel(R: np.ndarray, s: int, refs: np.ndarray) -> np.ndarray:
    m, r = R.shape[1], refs.size
    H = np.empty((s * m, s * r))
    Rr = R[:, :, refs]
    for p in range(s):
        for q in range(s):
            H[p * m : (p + 1) * m, q * r : (q + 1) * r] = Rr[p + q + 1]
    return H


def _leading_svd(H: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` leading singular values and left vectors of ``H``.

    From the symmetric eigenproblem of the smaller Gram matrix (only the ``k`` largest
    eigenpairs): several times cheaper than a full SVD, and the squared condition number
    touches only the trailing singular values, which the orders kept never use.
    """
    k = min(k, min(H.shape))
    if H.shape[1] <= H.shape[0]:
        G = H.T @ H
        w, V = sla.eigh(G, subset_by_index=[G.shape[0] - k, G.shape[0] - 1])
        w, V = w[::-1], V[:, ::-1]
        S = np.sqrt(np.maximum(w, 0.0))
        U = (H @ V) / np.where(S > 0, S, 1.0)
    else:
        G = H @ H.T
        w, U = sla.eigh(G, subset_by_index=[G.shape[0] - k, G.shape[0] - 1])
        w, U = w[::-1], U[:, ::-1]
        S = np.sqrt(np.maximum(w, 0.0))
    return U, S


def _shift(U: np.ndarray, S: np.ndarray, m: int, n_max: int) -> tuple:
    """The observability matrix of the highest order and the QR of its upper part.

    The first ``n`` columns of ``O[:-m] = Q R`` are ``Q[:, :n] R[:n, :n]``, so the
    shift-invariance least squares of every lower order is a triangular solve.
    """
    O = U[:, :n_max] * np.sqrt(S[:n_max])
    if O.shape[0] - m < n_max:
        return O, None, None
    Q, R = np.linalg.qr(O[:-m])
    return O, R, Q.T @ O[m:]


def _poles(sh: tuple, m: int, n: int, dt: float):
    """Continuous eigenvalues and channel mode shapes of the order-``n`` realisation."""
    O, R, QtD = sh
    d = None if R is None else np.abs(np.diag(R)[:n])
    if d is not None and d.min() > 1e-12 * d.max():
        A = sla.solve_triangular(R[:n, :n], QtD[:n, :n])
    else:  # too few rows or rank-deficient: the minimum-norm solution
        A = np.linalg.lstsq(O[:-m, :n], O[m:, :n], rcond=None)[0]
    O = O[:, :n]
    mu, X = np.linalg.eig(A)
    keep = (mu.imag > 0) & (np.abs(mu) > 0)
    mu, X = mu[keep], X[:, keep]
    lam = np.log(mu) / dt
    phi = O[:m] @ X
    nrm = np.linalg.norm(phi, axis=0)
    phi = phi / np.where(nrm > 0, nrm, 1.0)
    big = np.argmax(np.abs(phi), axis=0)
    phi = phi * np.exp(-1j * np.angle(phi[big, np.arange(phi.shape[1])]))
    f = np.abs(lam) / (2 * np.pi)
    z = -lam.real / np.abs(lam)
    return f, z, phi


def _mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC of every column of ``a`` with every column of ``b`` (unit-norm columns)."""
    return np.abs(a.conj().T @ b) ** 2


def _all_poles(sh, m, orders, dt, f_max):
    out = []
    for n in orders:
        f, z, phi = _poles(sh, m, n, dt)
        ok = (f < f_max) & (f > 0)
        out.append((f[ok], z[ok], phi[:, ok]))
    return out


def _match(f0, z0, phi0, f, z, phi, crit_mac):
    """Index of the pole in (f, z, phi) nearest to (f0, phi0), or -1."""
    if f.size == 0:
        return -1
    mac = _mac(phi0[:, None], phi)[0]
    d = np.abs(f - f0) / f0 + (1 - mac)
    j = int(np.argmin(d))
    if abs(f[j] - f0) / f0 > 0.05 or mac[j] < crit_mac:
        return -1
    return j


def block_rows(rate: float, f_low: float, refs: int, max_order: int) -> int:
    """Block rows ``s`` of the covariance Hankel matrix: the fewest that serve the modes.

    The Hankel matrix holds the lags ``1 .. 2 s - 1``. A lag at which the correlations
    of the modes have decayed carries only the estimation noise of the covariance, which
    is about the same at every lag and enters the SVD with the same weight as the
    signal; so ``s`` is as small as two needs allow: the lags span at least half a
    period of the lowest mode of interest, ``s >= rate / (2 f_low)``, and the Hankel's
    rank ``s * refs`` is at least twice the highest model order of the diagram.
    Longer spans add variance to the damping of well-damped modes (a 19 Hz mode at
    8 % damping from 30 s at 200 samples/s: standard deviation 0.015 with 44 block
    rows, 0.006 with 10), with no gain for the lightly damped ones.

    Parameters
    ----------
    rate : float
        Sample rate (Hz).
    f_low : float
        Lowest frequency of the modes of interest (Hz).
    refs : int
        Number of reference channels (the Hankel's block columns).
    max_order : int
        Highest model order of the stabilisation diagram.

    Returns
    -------
    int
        The block rows, at least 2.

    Raises
    ------
    WingromError
        For a non-positive ``rate`` or ``f_low``, or ``refs`` or ``max_order`` below 1.

    Examples
    --------
    >>> block_rows(200.0, 18.6, 6, 30)  # the rank bound: 6 x 10 = 2 x 30
    10
    >>> block_rows(200.0, 2.0, 6, 30)  # half a period of a 2 Hz mode
    50
    """
    rate = positive_float(rate, "rate")
    f_low = positive_float(f_low, "f_low")
    refs = integer(refs, "refs", low=1)
    max_order = integer(max_order, "max_order", low=1)
    return max(2, int(np.ceil(rate / (2 * f_low))), int(np.ceil(2 * max_order / refs)))


def ssi_cov(
    y: Any,
    dt: float,
    *,
    orders: Any = None,
    lags: int | None = None,
    blocks: int = 12,
    f_max: float | None = None,
    criteria: StabilityCriteria | None = None,
    level: float = 0.95,
    refs: Any = None,
) -> SSIResult:
    """Modes of an output-only record by covariance-driven SSI, with confidence intervals.

    Parameters
    ----------
    y : array_like, shape (N, m)
        Output samples (e.g. marker pixels); NaN for a missing sample.
    dt : float
        Sample time (s).
    orders : sequence of int, optional
        Model orders of the stabilisation diagram (even, ascending); default
        ``2, 4, ..., min(60, lags * m)``.
    lags : int, optional
        Block rows ``s`` of the Hankel matrix ``H[p, q] = R_{p+q+1}``; default 40.
    blocks : int
        Time blocks for the jackknife intervals (at least 4).
    f_max : float, optional
        Highest frequency of interest (Hz); default 0.9 of the Nyquist frequency.
    criteria : StabilityCriteria, optional
        Stability criteria and cluster selection.
    level : float
        Confidence level of the intervals, in (0, 1).
    refs : sequence of int, optional
        Reference channels: the Hankel matrix's columns hold only their past
        (reference-based SSI, Peeters and De Roeck 1999); default all channels. A few
        strong references make the SVDs cheaper at no loss when they see every mode.

    Returns
    -------
    SSIResult
        The modes, the stabilisation diagram and the Hankel singular values.

    Raises
    ------
    ShapeError
        For a record too short for ``lags`` in ``blocks`` blocks.
    EstimationError
        For orders beyond the Hankel rank, a channel with no sample, or ``level``
        outside (0, 1).

    References
    ----------
    Peeters and De Roeck (1999), Secs. 3-4 (covariance-driven SSI); Reynders et al.
    (2008) (block covariance of the Hankel matrix).

    Examples
    --------
    >>> import scipy.linalg as sla
    >>> rng = np.random.default_rng(1)
    >>> w, zeta, dt = 2 * np.pi * 5.0, 0.02, 0.01  # one 5 Hz mode, 2 % damping
    >>> Ad = sla.expm(np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]]) * dt)
    >>> x, y = np.zeros(2), np.zeros((4000, 2))
    >>> for k in range(4000):
    ...     x = Ad @ x + rng.standard_normal(2)
    ...     y[k] = x
    >>> res = ssi_cov(y, dt, orders=range(2, 9, 2), lags=10, blocks=8)
    >>> m = res.modes[0]
    >>> round(m.frequency, 1), m.damping_interval[0] < 0.02 < m.damping_interval[1]
    (5.0, True)
    """
    dt = positive_float(dt, "dt")
    crit = criteria or StabilityCriteria()
    if not 0 < level < 1:
        raise EstimationError(f"level: must be in (0, 1), got {level}")
    s = 40 if lags is None else integer(lags, "lags", low=2)
    blocks = integer(blocks, "blocks", low=4)
    y = np.asarray(y, dtype=float)
    if y.ndim != 2:
        raise ShapeError(f"y: must be 2-D (samples x channels), got {y.ndim}-D")
    m = y.shape[1]
    if orders is None:
        orders = range(2, min(60, s * m) + 1, 2)
    orders = sorted({integer(n, "orders", low=2) for n in orders})
    refs = np.arange(m) if refs is None else np.unique(np.asarray(refs, dtype=int))
    if refs.size == 0 or refs.min() < 0 or refs.max() >= m:
        raise EstimationError(f"refs: must be channel indices in 0 .. {m - 1}, got {refs}")
    if orders[-1] > s * refs.size:
        raise EstimationError(
            f"orders: {orders[-1]} exceeds the Hankel rank {s * refs.size} (lags x "
            "reference channels); lower the orders or raise lags"
        )
    f_max = 0.45 / dt if f_max is None else positive_float(f_max, "f_max")
    cov = output_covariances(y, 2 * s, blocks=blocks)
    U, S = _leading_svd(_hankel(cov.R(), s, refs), orders[-1] + 1)
    poles = _all_poles(_shift(U, S, m, orders[-1]), m, orders, dt, f_max)

    # stabilisation: each pole against the nearest pole one order lower
    rows = []  # (order index, pole index, stable)
    for io, (f, z, phi) in enumerate(poles):
        adm = (z > 0) & (z < crit.damping_max)
        for j in np.where(adm)[0]:
            stable = False
            if io > 0 and poles[io - 1][0].size:
                fp, zp, pp = poles[io - 1]
                k = int(np.argmin(np.abs(fp - f[j])))
                stable = bool(
                    abs(fp[k] - f[j]) / f[j] <= crit.frequency
                    and abs(zp[k] - z[j]) <= crit.damping
                    and _mac(phi[:, [j]], pp[:, [k]])[0, 0] >= crit.mac
                )
            rows.append((io, int(j), stable))

    clusters = _cluster(poles, rows, crit, len(orders))
    labels = {}
    modes = []
    from scipy import stats  # loads much of SciPy: here, not on `import wingrom`

    t = stats.t.ppf(0.5 + level / 2, blocks - 1)
    for c, members in enumerate(clusters):
        for io, j in members.items():
            labels[(io, j)] = c
    # jackknife replicates of every cluster's order-averaged estimate
    reps = np.full((len(clusters), blocks, 2), np.nan)
    for b in range(blocks):
        Ub, Sb = _leading_svd(_hankel(cov.R(leave_out=b), s, refs), orders[-1] + 1)
        shb = _shift(Ub, Sb, m, orders[-1])
        pb = {}
        for c, members in enumerate(clusters):
            vals = []
            for io, j in members.items():
                if io not in pb:
                    pb[io] = _poles(shb, m, orders[io], dt)
                f0, z0, phi0 = (a[..., j] for a in poles[io])
                k = _match(f0, z0, phi0, *pb[io], 0.5)
                if k >= 0:
                    vals.append((pb[io][0][k], pb[io][1][k]))
            if len(vals) >= max(1, len(members) // 2):
                reps[c, b] = np.mean(vals, axis=0)
    for c, members in enumerate(clusters):
        fz = np.array([[poles[io][0][j], poles[io][1][j]] for io, j in members.items()])
        est = fz.mean(axis=0)
        r = reps[c][np.all(np.isfinite(reps[c]), axis=1)]
        if r.shape[0] >= 3:
            B = r.shape[0]
            sd = np.sqrt((B - 1) / B * np.sum((r - r.mean(axis=0)) ** 2, axis=0))
        else:  # the mode does not survive deleting blocks: no honest interval exists
            sd = np.array([np.inf, np.inf])
        io, j = max(members.items(), key=lambda kv: kv[0])
        modes.append(
            SSIMode(
                float(est[0]),
                float(est[1]),
                (float(est[0] - t * sd[0]), float(est[0] + t * sd[0])),
                (float(est[1] - t * sd[1]), float(est[1] + t * sd[1])),
                float(sd[0]),
                float(sd[1]),
                poles[io][2][:, j],
                tuple(orders[i] for i in sorted(members)),
            )
        )
    order_ = np.argsort([md.frequency for md in modes])
    remap = {int(old): new for new, old in enumerate(order_)}
    modes = [modes[i] for i in order_]
    diag = Diagram(
        np.array([orders[io] for io, _, _ in rows], dtype=int),
        np.array([poles[io][0][j] for io, j, _ in rows]),
        np.array([poles[io][1][j] for io, j, _ in rows]),
        np.array([st for _, _, st in rows], dtype=bool),
        np.array([remap.get(labels.get((io, j), -1), -1) for io, j, _ in rows], dtype=int),
    )
    return SSIResult(tuple(modes), diag, S, s, blocks, level)


def _cluster(poles, rows, crit: StabilityCriteria, n_orders: int) -> list[dict[int, int]]:
    """Groups of stable poles (order index -> pole index), one pole per order."""
    stable = [(io, j) for io, j, st in rows if st]
    if not stable:
        return []
    f = np.array([poles[io][0][j] for io, j in stable])
    order = np.argsort(f)
    groups: list[list[tuple[int, int]]] = []
    for i in order:
        io, j = stable[i]
        placed = False
        for g in groups:
            fg = np.median([poles[a][0][b] for a, b in g])
            ref = g[-1]
            mac = _mac(poles[io][2][:, [j]], poles[ref[0]][2][:, [ref[1]]])[0, 0]
            if abs(poles[io][0][j] - fg) / fg <= 2 * crit.frequency and mac >= crit.mac:
                g.append((io, j))
                placed = True
                break
        if not placed:
            groups.append([(io, j)])
    out = []
    for g in groups:
        fg = np.median([poles[a][0][b] for a, b in g])
        per_order: dict[int, int] = {}
        for io, j in g:
            if io not in per_order or abs(poles[io][0][j] - fg) < abs(
                poles[io][0][per_order[io]] - fg
            ):
                per_order[io] = j
        if len(per_order) >= crit.min_fraction * n_orders:
            out.append(per_order)
    return out
