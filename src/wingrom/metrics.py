"""Validation metrics of a reduced model against the full one (paper Section IV).

Time domain, on responses to the same excitation:

* :func:`r_squared` - eq 6: the squared Pearson correlation of true and reduced
  responses (the paper's definition). It is blind to gain and offset errors (a
  reduced model with twice the true gain scores 1), so ``kind="determination"``
  gives the coefficient of determination ``1 - sum(e^2) / sum((y - mean y)^2)``,
  which is not.
* :func:`error_autocorrelation` - eqs 22-24: the normalised autocorrelation of
  ``e = y_red - y_true`` at every lag, the 95 % bound ``1.96 / sqrt(N)`` and the share
  of lags ``1..N-1`` inside it (a whiteness test of the residual, Ljung 1999, Sec.
  16.6).
* :func:`ljung_box` - the Ljung-Box portmanteau test over the first lags (25 by
  default, as MATLAB's ``resid``), with its p-value: the whiteness measure a
  system-identification user reads, beside the paper's all-lags share.
* :func:`psd` - Welch power spectral density;
* :func:`rms` - root mean square of an error record (after its transient).

Frequency domain: :func:`band_errors` (exact in-band and out-of-band H-infinity
errors by :func:`wingrom.hinf_norm`, and the H2 error) and
:func:`max_relative_error` on a frequency grid.

References
----------
Ljung, L. (1999) System Identification: Theory for the User, 2nd ed., Prentice Hall.
Welch, P. D. (1967) IEEE Trans. Audio Electroacoust. 15(2), 70-73.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .checks import integer, positive_float, real_matrix
from .checks import ndim as _ndim
from .errors import ShapeError, UnstableSystemError, WingromError
from .lti.bands import parse_bands
from .lti.norms import h2_norm, hinf_norm
from .lti.system import StateSpace


def rms(e: Any, skip: int = 0, *, ignore_nan: bool = False) -> float:
    """Root mean square of ``e`` after the first ``skip`` samples.

    Parameters
    ----------
    e : array_like
        Errors (any shape; the first axis is time).
    skip : int
        Samples of transient left out.
    ignore_nan : bool
        Leave NaN entries (e.g. measurements of lost markers) out of the mean.

    Returns
    -------
    float
        ``sqrt(mean(e[skip:]**2))``.

    Examples
    --------
    >>> rms(np.array([10.0, 3.0, 4.0, 5.0]), 1)
    4.08248290463863
    >>> rms(np.array([3.0, np.nan, 4.0]), ignore_nan=True)
    3.5355339059327378
    """
    sq = np.asarray(e, dtype=float)[skip:] ** 2
    return float(np.sqrt(np.nanmean(sq) if ignore_nan else np.mean(sq)))


def _correlate(e: np.ndarray) -> np.ndarray:
    """Full autocorrelation sum of ``e`` by FFT (``scipy.signal.correlate``)."""
    from scipy.signal import correlate  # loads much of SciPy: here, not on `import wingrom`

    return correlate(e, e, mode="full", method="fft")


def _pair(y_true: Any, y_red: Any) -> tuple[np.ndarray, np.ndarray, bool]:
    vec = _ndim(y_true) == 1
    a = real_matrix(y_true, "y_true", ndim=(1, 2))
    b = real_matrix(y_red, "y_red", ndim=(1, 2))
    if a.shape != b.shape:
        raise ShapeError(f"y_red: shape {b.shape} differs from y_true's {a.shape}")
    if a.ndim == 1:
        a, b = a[:, None], b[:, None]
    if a.shape[0] < 3:
        raise ShapeError("y_true: needs at least 3 samples along axis 0")
    return a, b, vec


def r_squared(y_true: Any, y_red: Any, *, kind: str = "pearson") -> Any:
    """R-squared of each output column (a float for 1-D input).

    ``kind="pearson"``: paper eq 6, ``rho_P^2``. ``kind="determination"``:
    ``1 - ||y_red - y_true||^2 / ||y_true - mean||^2`` (can be negative).
    A constant signal has no defined correlation: the result is NaN.

    Parameters
    ----------
    y_true : array_like
        Full model's response, shape ``(N,)`` or ``(N, outputs)``, ``N >= 3``.
    y_red : array_like
        Reduced model's response to the same excitation, same shape.
    kind : {"pearson", "determination"}
        Which R-squared.

    Returns
    -------
    float or ndarray
        One value per output column (a float for 1-D input).

    Raises
    ------
    ShapeError
        If the shapes differ or there are fewer than 3 samples.
    NonFiniteError
        If a response holds NaN or Inf.
    WingromError
        For an unknown ``kind``.

    References
    ----------
    Paper eq 6.

    Examples
    --------
    Twice the true gain: perfect correlation, but not a perfect fit.

    >>> import numpy as np
    >>> y = np.sin(np.linspace(0.0, 10.0, 101))
    >>> r_squared(y, 2 * y), round(r_squared(y, 2 * y, kind="determination"), 4)
    (1.0, -0.0727)
    """
    a, b, vec = _pair(y_true, y_red)
    da = a - a.mean(axis=0)
    if kind == "pearson":
        db = b - b.mean(axis=0)
        den = np.sqrt(np.sum(da**2, axis=0) * np.sum(db**2, axis=0))
        with np.errstate(invalid="ignore", divide="ignore"):
            r = np.where(den > 0, np.sum(da * db, axis=0) / den, np.nan)
        out = r**2
    elif kind == "determination":
        sst = np.sum(da**2, axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            out = np.where(sst > 0, 1.0 - np.sum((b - a) ** 2, axis=0) / sst, np.nan)
    else:
        raise WingromError(f"kind: unknown {kind!r}; use 'pearson' (eq 6) or 'determination'")
    return float(out[0]) if vec else out


@dataclass(frozen=True)
class Autocorrelation:
    """Normalised error autocorrelation (eqs 22-24) of one output.

    Attributes
    ----------
    lags : ndarray
        ``0 .. N-1``.
    acf : ndarray
        ``R_ee(tau) / R_ee(0)`` at each lag.
    bound : float
        ``1.96 / sqrt(N)``, eq 24.
    within : float
        Share of lags ``1 .. max_lag`` with ``|acf| <= bound`` (0 to 1).

    References
    ----------
    Paper eqs 22-24.

    Examples
    --------
    >>> import numpy as np
    >>> a = error_autocorrelation(np.zeros(100), np.ones(100))
    >>> float(a.acf[0]), round(a.bound, 3)
    (1.0, 0.196)
    """

    lags: np.ndarray
    acf: np.ndarray
    bound: float
    within: float


def error_autocorrelation(
    y_true: Any,
    y_red: Any,
    *,
    max_lag: int | None = None,
    demean: bool = False,
) -> Autocorrelation | list[Autocorrelation]:
    """Whiteness test of ``e = y_red - y_true`` (eqs 22-24), per output column.

    ``R_ee(tau) = sum_t e(t) e(t - tau)`` (eq 23; its ``1/(N-1)`` cancels in the
    normalisation), computed for every lag by FFT. The paper counts all lags
    ``1..N-1`` (``max_lag=None``); at large lags fewer products enter the sum, so
    that share exceeds 95 % for white noise. Ljung's test uses the first lags only:
    pass e.g. ``max_lag=25``. ``demean`` removes the error's mean first (the paper
    does not). An identically zero error is white by convention (``within = 1``).

    Parameters
    ----------
    y_true : array_like
        Full model's response, shape ``(N,)`` or ``(N, outputs)``, ``N >= 3``.
    y_red : array_like
        Reduced model's response, same shape.
    max_lag : int, optional
        Last lag counted in ``within``, ``1 .. N-1`` (default ``N - 1``).
    demean : bool
        Remove the error's mean first.

    Returns
    -------
    Autocorrelation or list of Autocorrelation
        One per output column (a single one for 1-D input).

    Raises
    ------
    ShapeError
        If the shapes differ or there are fewer than 3 samples.
    WingromError
        If ``max_lag`` is not an integer in ``1 .. N-1``.

    References
    ----------
    Paper eqs 22-24; Ljung (1999), Sec. 16.6.

    Examples
    --------
    >>> import numpy as np
    >>> e = np.random.default_rng(0).standard_normal(500)
    >>> a = error_autocorrelation(np.zeros(500), e, max_lag=25)
    >>> round(a.bound, 4), bool(a.within >= 0.9)
    (0.0877, True)
    """
    a, b, vec = _pair(y_true, y_red)
    N = a.shape[0]
    if max_lag is None:
        max_lag = N - 1
    max_lag = integer(max_lag, "max_lag", low=1, high=N - 1)
    bound = 1.96 / np.sqrt(N)
    res = []
    for j in range(a.shape[1]):
        e = b[:, j] - a[:, j]
        if demean:
            e = e - e.mean()
        full = _correlate(e)[N - 1 :]
        r0 = full[0]
        acf = full / r0 if r0 > 0 else np.where(np.arange(N) == 0, 1.0, 0.0)
        within = float(np.mean(np.abs(acf[1 : max_lag + 1]) <= bound))
        res.append(Autocorrelation(np.arange(N), acf, float(bound), within))
    return res[0] if vec else res


@dataclass(frozen=True)
class LjungBox:
    """Ljung-Box portmanteau test of one error signal over its first ``lags`` lags.

    Examples
    --------
    >>> LjungBox(q=0.0, p=1.0, lags=25, within=1.0).p
    1.0
    """

    q: float  #: Q = N (N + 2) sum_k r_k^2 / (N - k)
    p: float  #: P(chi2_lags > Q): small p = the error is not white
    lags: int  #: lags tested
    within: float  #: share of lags 1..lags with ``|r_k| <= 1.96 / sqrt(N)`` (MATLAB resid)


def ljung_box(y_true: Any, y_red: Any, *, lags: int = 25) -> LjungBox | list[LjungBox]:
    """Whiteness of ``e = y_red - y_true`` by the Ljung-Box test, per output column.

    With the sample autocorrelation of the demeaned error
    ``r_k = sum_{t>=k} e_t e_{t-k} / sum_t e_t^2``, the statistic
    ``Q = N (N + 2) sum_{k=1}^{h} r_k^2 / (N - k)`` is chi-square with ``h = lags``
    degrees of freedom when ``e`` is white (the reduced model is not fitted to this
    record, so no degrees of freedom are subtracted). ``p`` is its upper tail; the
    usual reading is "white at the 5 % level" when ``p >= 0.05``. ``within`` is the
    share of the first ``lags`` autocorrelations inside ``±1.96/√N``, the measure
    MATLAB's ``resid`` plots by default (25 lags). An identically zero error is white
    by convention (``Q = 0``, ``p = 1``).

    Parameters
    ----------
    y_true, y_red : array_like
        Signals of shape ``(N,)`` or ``(N, p)``.
    lags : int
        Lags tested, ``1 <= lags <= N - 2``.

    Returns
    -------
    LjungBox or list of LjungBox
        One per output column (a single one for 1-D input).

    Raises
    ------
    ShapeError
        If the signals differ in shape or have fewer than 3 samples.
    WingromError
        If ``lags`` is out of range.

    References
    ----------
    Ljung, G. M. and Box, G. E. P. (1978) On a measure of lack of fit in time series
    models. Biometrika 65(2), 297-303. Ljung (1999), Sec. 16.6.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> y = rng.standard_normal(2000)
    >>> white = ljung_box(y, y + rng.standard_normal(2000))
    >>> bool(white.p > 0.05), white.lags
    (True, 25)
    >>> e = np.convolve(rng.standard_normal(2000), np.ones(5), mode="same")
    >>> bool(ljung_box(y, y + e).p < 1e-10)
    True
    """
    from scipy.stats import chi2

    a, b, vec = _pair(y_true, y_red)
    N = a.shape[0]
    h = integer(lags, "lags", low=1, high=N - 2)
    k = np.arange(1, h + 1)
    bound = 1.96 / np.sqrt(N)
    res = []
    for j in range(a.shape[1]):
        e = b[:, j] - a[:, j]
        e = e - e.mean()
        full = _correlate(e)[N - 1 : N + h]
        if full[0] <= 0:
            res.append(LjungBox(0.0, 1.0, h, 1.0))
            continue
        r = full[1:] / full[0]
        q = float(N * (N + 2) * np.sum(r**2 / (N - k)))
        res.append(LjungBox(q, float(chi2.sf(q, h)), h, float(np.mean(np.abs(r) <= bound))))
    return res[0] if vec else res


def psd(y: Any, rate: float, *, nperseg: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD of each column of ``y`` sampled at ``rate`` Hz.

    Hann window, 50 % overlap (:func:`scipy.signal.welch`).

    Parameters
    ----------
    y : array_like
        Signal, shape ``(N,)`` or ``(N, channels)``.
    rate : float
        Sampling rate in Hz.
    nperseg : int, optional
        Segment length, ``8 .. N`` (default ``min(N, 1024)``).

    Returns
    -------
    f : ndarray
        Frequencies in Hz, ``0 .. rate / 2``.
    P : ndarray
        PSD of shape ``(len(f), channels)`` in units^2/Hz.

    Raises
    ------
    ShapeError
        If ``y`` is not 1-D or 2-D.
    WingromError
        If ``rate`` is not positive or ``nperseg`` is out of range.

    References
    ----------
    Welch (1967).

    Examples
    --------
    Unit-variance white noise at 100 Hz has a one-sided PSD of ``2 / 100``:

    >>> import numpy as np
    >>> f, P = psd(np.random.default_rng(1).standard_normal(4096), 100.0)
    >>> float(f[-1]), P.shape, round(float(P.mean()), 2)
    (50.0, (513, 1), 0.02)
    """
    y = real_matrix(y, "y", ndim=(1, 2))
    rate = positive_float(rate, "rate")
    if y.ndim == 1:
        y = y[:, None]
    if nperseg is None:
        nperseg = min(y.shape[0], 1024)
    nperseg = integer(nperseg, "nperseg", low=8, high=y.shape[0])
    from scipy.signal import welch

    f, P = welch(y, fs=rate, nperseg=nperseg, axis=0)
    return f, P


def _stable(sys: StateSpace, name: str) -> None:
    if not sys.is_stable():
        raise UnstableSystemError(f"{name}: is unstable; its H-infinity error is infinite")


def complement(band: Any) -> list[tuple[float, float]]:
    """The frequencies ``w >= 0`` outside ``band`` (rad/s), as a list of bands.

    Parameters
    ----------
    band : (w1, w2) or list of (w1, w2)
        Band(s) in rad/s.

    Returns
    -------
    list of (float, float)
        The complement in ``[0, inf]``, sorted (empty if ``band`` covers it all).

    Raises
    ------
    BandError
        For a malformed ``band``.

    Examples
    --------
    >>> complement((1.0, 2.0))
    [(0.0, 1.0), (2.0, inf)]
    """
    out, lo = [], 0.0
    for b0, b1 in parse_bands(band):
        if b0 > lo:
            out.append((lo, b0))
        lo = b1
    if np.isfinite(lo):
        out.append((lo, np.inf))
    return out


def band_errors(
    full: StateSpace,
    rom: StateSpace,
    band: Any,
    *,
    rtol: float = 1e-6,
    reference: tuple[float, float] | None = None,
    h2: bool = True,
) -> dict:
    """Exact error norms of ``rom`` against ``full`` in and outside ``band`` (rad/s).

    Returns ``hinf_band`` and ``hinf_out`` (H-infinity norms of ``full - rom`` over
    the band(s) and over their complement), the same relative to ``full``'s norm over
    the same ranges (``*_rel``; pass ``reference = (in-band, out-of-band)`` norms of
    ``full`` to reuse them across many reduced models), and ``h2``, ``h2_band``,
    ``h2_out``, the H2 norms of the error over all frequencies, the band and its
    complement (:func:`wingrom.h2_norm`; ``inf`` where a feed-through difference meets an
    unbounded range; skipped when ``h2`` is false).

    Parameters
    ----------
    full : StateSpace
        The full model, asymptotically stable.
    rom : StateSpace
        The reduced model, same inputs and outputs, asymptotically stable.
    band : (w1, w2) or list of (w1, w2)
        Band(s) in rad/s.
    rtol : float
        Relative accuracy of each H-infinity norm (:func:`wingrom.hinf_norm`).
    reference : (float, float), optional
        In-band and out-of-band H-infinity norms of ``full``, if already known.
    h2 : bool
        Also compute the H2 errors.

    Returns
    -------
    dict
        ``hinf_band``, ``hinf_out``, ``hinf_band_rel``, ``hinf_out_rel`` and (with
        ``h2``) ``h2``, ``h2_band``, ``h2_out``, as floats.

    Raises
    ------
    UnstableSystemError
        If ``full`` or ``rom`` is unstable (the error norm would be infinite).
    ShapeError
        If their inputs and outputs differ.
    BandError
        For a malformed ``band``.

    References
    ----------
    Paper Sec. IV (in-band and out-of-band errors).

    Examples
    --------
    >>> import numpy as np
    >>> from wingrom.lti import StateSpace
    >>> from wingrom.reduction import reduce
    >>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
    >>> rom = reduce(g, 1, "bt")
    >>> e = band_errors(g, rom, (0.0, 5.0))
    >>> round(e["hinf_band"], 6), round(e["hinf_out"], 6)
    (0.074145, 0.064165)
    """
    _stable(full, "full")
    _stable(rom, "rom")
    bands, out_bands = parse_bands(band), complement(band)
    if reference is None:
        reference = (
            hinf_norm(full, band=bands, rtol=rtol),
            hinf_norm(full, band=out_bands, rtol=rtol) if out_bands else 0.0,
        )
    err = full - rom
    res = {"hinf_band": hinf_norm(err, band=bands, rtol=rtol)}
    res["hinf_out"] = hinf_norm(err, band=out_bands, rtol=rtol) if out_bands else 0.0
    res["hinf_band_rel"] = res["hinf_band"] / max(reference[0], 1e-300)
    res["hinf_out_rel"] = res["hinf_out"] / max(reference[1], 1e-300) if out_bands else 0.0
    if h2:
        res["h2"] = h2_norm(err)
        res["h2_band"] = h2_norm(err, band=bands)
        res["h2_out"] = h2_norm(err, band=out_bands) if out_bands else 0.0
    return res


def max_relative_error(full: StateSpace, rom: StateSpace, w: Any) -> float:
    """``max_w sigma_max(G(jw) - Gr(jw)) / sigma_max(G(jw))`` on the grid ``w`` (rad/s).

    Parameters
    ----------
    full : StateSpace
        The full model.
    rom : StateSpace
        The reduced model, same inputs and outputs.
    w : array_like
        Non-empty 1-D grid of frequencies ``>= 0`` in rad/s.

    Returns
    -------
    float
        The largest relative error on the grid (``inf`` where ``G`` vanishes and the
        error does not). A grid can miss a peak; :func:`band_errors` is exact.

    Raises
    ------
    ShapeError
        If ``w`` is empty or not 1-D.
    WingromError
        If a frequency is negative.

    Examples
    --------
    >>> import numpy as np
    >>> from wingrom.lti import StateSpace
    >>> from wingrom.reduction import reduce
    >>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
    >>> rom = reduce(g, 1, "bt")
    >>> round(max_relative_error(g, rom, [0.0, 1.0, 10.0]), 4)
    0.3111
    """
    w = real_matrix(w, "w", ndim=1, allow_empty=False)
    if np.any(w < 0):
        raise WingromError("w: frequencies must be >= 0 rad/s")
    G, Gr = full.freqresp(w), rom.freqresp(w)
    num = np.array([np.linalg.norm(G[:, :, k] - Gr[:, :, k], 2) for k in range(w.size)])
    den = np.array([np.linalg.norm(G[:, :, k], 2) for k in range(w.size)])
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(np.max(np.where(den > 0, num / den, np.where(num > 0, np.inf, 0.0))))
