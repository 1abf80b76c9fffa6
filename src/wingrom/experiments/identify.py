"""``wingrom identify``: modal frequencies and damping ratios from tracked marker pixels.

Two routes on the same ``tracks.csv``:

* ``ssi`` - covariance-driven stochastic subspace identification of the pixels
  (:func:`wingrom.estimation.ssi.ssi_cov`, output-only; missing samples excluded from the
  covariances; block-jackknife 95 % intervals);
* ``two_step`` - the paper's two-step method: the Kalman filter of the reduced camera
  model of the wing file's wing (undistorted pixels, camera pose by ``solvePnP``), then
  ``x[k+1] = Theta x[k]`` on the filtered states by instrumental variables
  (:func:`wingrom.estimation.identification.instrumental_modes`; least squares there is
  biased towards low damping), with block-jackknife 95 % intervals.

The model's own eigenvalues at the run's airspeed are reported beside them; a model mode
that the SSI does not resolve is listed as not identified.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.linalg as sla

from .. import estimation as est
from ..aero import gust
from ..errors import EstimationError, FileFormatError
from ..estimation.identification import instrumental_modes
from ..estimation.ssi import SSIResult, block_rows, ssi_cov
from ..files import write_text
from ..reduction.dependent import reduce_dependent
from .inputs import CameraFile, Tracks, WingFile, camera_pose, check_markers, undistort

#: Damping ratios above this are beyond what a record of tens of seconds resolves.
DAMPING_MAX = 0.2
#: Jackknife blocks of the two-step intervals.
BLOCKS = 12
#: Model orders of the SSI stabilisation diagram.
ORDERS = range(2, 31, 2)


@dataclass
class IdentifyResult:
    """Everything ``wingrom identify`` writes.

    Attributes
    ----------
    numbers : dict
        The content of ``identify.json``.
    modes : list of dict
        Rows of ``modes.csv``.
    ssi : SSIResult
        The SSI result (stabilisation diagram).
    psd : tuple of ndarray
        Frequencies (Hz) and the mean PSD of the pixel channels (px^2/Hz).

    Examples
    --------
    >>> IdentifyResult().modes
    []
    """

    numbers: dict[str, Any] = field(default_factory=dict)
    modes: list[dict[str, Any]] = field(default_factory=list)
    ssi: SSIResult | None = None
    psd: tuple[np.ndarray, np.ndarray] = (np.zeros(0), np.zeros(0))


def model_modes(wf: WingFile, V: float, rho: float, f_max: float) -> list[dict[str, float]]:
    """Oscillatory eigenvalues of the wing file's model at ``V`` below ``f_max``.

    Parameters
    ----------
    wf : WingFile
        The wing.
    V : float
        Airspeed (m/s).
    rho : float
        Air density (kg/m^3).
    f_max : float
        Highest frequency (Hz).

    Returns
    -------
    list of dict
        ``frequency_hz`` and ``damping`` by ascending frequency.

    Examples
    --------
    >>> from wingrom.aero import Wing
    >>> wf = WingFile(Wing.paper(n_sections=2), {"a": (1.0, 0.0)}, "modal", 0.02, "w")
    >>> len(model_modes(wf, 20.0, 1.225, 50.0)) >= 1
    True
    """
    sys = wf.wing.state_space(V, rho, damping=wf.damping, zeta=wf.zeta, outputs=["tip_heave"])
    lam = np.linalg.eigvals(sys.A)
    lam = lam[lam.imag > 1e-9]
    f, z = np.abs(lam) / (2 * np.pi), -lam.real / np.abs(lam)
    o = np.argsort(f)
    return [
        {"frequency_hz": float(a), "damping": float(b)}
        for a, b in zip(f[o], z[o], strict=True)
        if a < f_max
    ]


def psd(y: np.ndarray, rate: float, nperseg: int = 512) -> tuple[np.ndarray, np.ndarray]:
    """Mean Welch PSD of the channels over the segments that have no missing sample.

    Parameters
    ----------
    y : ndarray, shape (N, m)
        Samples, NaN missing.
    rate : float
        Sample rate (Hz).
    nperseg : int
        Segment length.

    Returns
    -------
    f : ndarray
        Frequencies (Hz).
    P : ndarray
        Mean PSD over the channels (unit^2/Hz); NaN when no segment is complete.

    Examples
    --------
    >>> f, P = psd(np.random.default_rng(0).standard_normal((2048, 2)), 100.0, 256)
    >>> f.size == P.size, bool(abs(np.mean(P) - 0.02) < 0.005)
    (True, True)
    """
    from scipy.signal import get_window

    nperseg = min(nperseg, y.shape[0])
    w = get_window("hann", nperseg)
    y = y - np.nanmean(y, axis=0)
    acc, n = 0.0, 0
    for k0 in range(0, y.shape[0] - nperseg + 1, nperseg // 2):
        seg = y[k0 : k0 + nperseg]
        if not np.all(np.isfinite(seg)):
            continue  # a segment with a gap is skipped, never filled
        X = np.fft.rfft(seg * w[:, None], axis=0)
        acc = acc + np.mean(np.abs(X) ** 2, axis=1)
        n += 1
    f = np.fft.rfftfreq(nperseg, 1 / rate)
    if n == 0:
        return f, np.full(f.size, np.nan)
    P = acc / n / (rate * np.sum(w**2))
    P[1:-1] *= 2
    return f, P


def two_step(
    wf: WingFile,
    camera: est.Camera,
    names: list[str],
    z: np.ndarray,
    V: float,
    rho: float,
    f_max: float,
    *,
    order: int = 12,
    noise_px: float = 0.1,
) -> list[dict[str, Any]]:
    """The paper's two-step method on undistorted pixels: Kalman filter, then the modes.

    Step 2 fits ``x[k+1] = Theta x[k]`` to the filtered states with the earlier state as
    instrument (:func:`~wingrom.estimation.identification.instrumental_modes`): the
    filter's state error and its innovations, coloured where the wing file's model
    differs from the wing, make plain least squares report too little damping. Modes
    the filter's model places wrongly keep a bias the intervals do not cover: the
    filtered states follow the model between measurements.

    The force intensity of the filter's process noise is scaled so that the model's
    stationary pixel variance equals the measured one (less the pixel noise): the
    excitation of a wind-tunnel run is not known beforehand.

    Parameters
    ----------
    wf : WingFile
        The wing.
    camera : Camera
        The posed pinhole camera (for undistorted pixels).
    names : list of str
        Markers, in the column order of ``z``.
    z : ndarray, shape (N, 2 n)
        Undistorted pixels ``u_1, v_1, ...``; NaN missing.
    V, rho : float
        Airspeed (m/s) and density (kg/m^3).
    f_max : float
        Highest frequency reported (Hz).
    order : int
        Reduced order of the filter model (MFLMR in ``0 .. f_max``).
    noise_px : float
        Pixel noise standard deviation of the filter (px).

    Returns
    -------
    list of dict
        ``frequency_hz, damping, damping_low, damping_high`` per oscillatory mode (the
        interval from the block jackknife, Student's t).

    References
    ----------
    The paper's Sec. II (camera, reduced Kalman filter, then recursive least squares).

    Examples
    --------
    >>> callable(two_step)
    True
    """
    dt = 1.0 / camera.rate
    sys = wf.marker_system(V, rho, names)
    outs = list(sys.output_names)
    cam_sys, z0 = est.camera_model(sys, camera, wf.base(names), outs)
    rom = reduce_dependent(cam_sys, order, (0.0, 2 * np.pi * f_max))
    sig = gust.wing_force_sigmas(wf.wing.n_nodes, 1.0, 0.1)
    npx = z.shape[1]
    z0 = np.nanmean(z, axis=0)  # the measured rest pixels (pose errors stay out of the fit)
    model = est.discrete_model(
        rom, dt, rom.C, np.full(npx, noise_px**2), input_cov=sig**2, G=rom.D, z0=z0
    )
    P = sla.solve_discrete_lyapunov(model.Ad, model.Q)
    var_model = np.trace(model.H @ P @ model.H.T)
    var_meas = max(float(np.nansum(np.nanvar(z, axis=0))) - npx * noise_px**2, 1e-12)
    scale = var_meas / var_model
    model = est.discrete_model(
        rom, dt, rom.C, np.full(npx, noise_px**2), input_cov=scale * sig**2, G=rom.D, z0=z0
    )
    if np.mean(np.isnan(z)) < 0.02:  # nearly complete: the constant gain is as good, cheaper
        xf = est.SteadyStateFilter(model).run(z)
    else:
        xf = est.kalman_filter(model, z).x
    skip = min(int(camera.rate), xf.shape[0] // 4)
    md = instrumental_modes(xf[skip:], dt, blocks=BLOCKS)
    from scipy import stats  # loads much of SciPy: here, not on `import wingrom`

    t = stats.t.ppf(0.975, BLOCKS - 1)
    out = []
    for f, d, sd in zip(md.frequency, md.damping, md.damping_std, strict=True):
        if f < f_max and 0 < d < DAMPING_MAX:
            out.append(
                {
                    "frequency_hz": float(f),
                    "damping": float(d),
                    "damping_low": float(d - t * sd),
                    "damping_high": float(d + t * sd),
                }
            )
    return out


def identify_tracks(
    tracks: Tracks,
    wf: WingFile,
    cam: CameraFile,
    airspeed: float,
    rho: float,
    rate: float,
    *,
    f_max: float | None = None,
    source: str = "--tracks",
    methods: tuple[str, ...] = ("ssi", "two_step"),
) -> IdentifyResult:
    """Modes of one run from its tracks: SSI and the two-step method.

    Parameters
    ----------
    tracks : Tracks
        Tracked pixels.
    wf : WingFile
        The wing file (markers, model).
    cam : CameraFile
        The calibrated camera.
    airspeed, rho : float
        Airspeed (m/s) and density (kg/m^3) of the run.
    rate : float
        Frame rate (frames/s).
    f_max : float, optional
        Highest frequency of interest (Hz), default 0.4 of the frame rate.
    source : str
        The flag and file of the tracks, for messages.
    methods : tuple of str
        Which routes to run (``"ssi"``, ``"two_step"``).

    Returns
    -------
    IdentifyResult
        Numbers, modes, the SSI result and the PSD.

    Raises
    ------
    FileFormatError
        For tracks with markers the wing file lacks, or mostly lost.

    Examples
    --------
    >>> callable(identify_tracks)
    True
    """
    check_markers(tracks.names, wf, source)
    okf = tracks.ok_fraction
    if okf < 0.5:
        raise FileFormatError(
            f"{source}: only {100 * okf:.0f} % of the marker-frames are tracked ok (lost or "
            "gated otherwise); re-track the video (better INIT, lighting, tracker) first"
        )
    f_max = 0.4 * rate if f_max is None else float(f_max)
    t0 = time.perf_counter()
    per_marker = np.mean(tracks.status == "ok", axis=0)
    keep = [i for i, p in enumerate(per_marker) if p >= 0.2]
    names = [tracks.names[i] for i in keep]
    px = tracks.pixels[:, keep]
    N = px.shape[0]
    base = wf.base(names)
    rest = np.nanmedian(px, axis=0)
    camera, reproj = camera_pose(cam, base, rest, rate)
    z = undistort(px, cam).reshape(N, -1)
    mm = model_modes(wf, airspeed, rho, f_max)
    refs = np.argsort(np.nanvar(z, axis=0))[::-1][: min(z.shape[1], 6)]
    # the lowest model mode the SSI can resolve sets the Hankel's span
    f1 = min([m["frequency_hz"] for m in mm if m["damping"] < DAMPING_MAX] or [rate / 40])
    lags = block_rows(rate, f1, refs.size, ORDERS[-1])
    lags = max(min(lags, N // 26), 4)  # 12 jackknife blocks of at least two Hankel spans
    res = IdentifyResult()
    rows: list[dict[str, Any]] = []
    numbers: dict[str, Any] = {
        "airspeed": airspeed,
        "rho": rho,
        "rate": rate,
        "frames": N,
        "f_max_hz": f_max,
        "tracking": {
            "ok_fraction": okf,
            "markers": dict(zip(tracks.names, map(float, per_marker), strict=True)),
            "dropped_markers": [n for n in tracks.names if n not in names],
        },
        "camera": {"reprojection_rms_px": reproj},
        "model_modes": mm,
    }
    if "ssi" in methods:
        t1 = time.perf_counter()
        s = ssi_cov(z, 1.0 / rate, lags=lags, orders=ORDERS, f_max=f_max, refs=refs)
        numbers["ssi_seconds"] = time.perf_counter() - t1
        res.ssi = s
        for m in s.modes:
            rows.append(
                {
                    "frequency_hz": m.frequency,
                    "damping": m.damping,
                    "damping_low": m.damping_interval[0],
                    "damping_high": m.damping_interval[1],
                    "method": "ssi",
                }
            )
        numbers["ssi"] = {
            "lags": lags,
            "orders": [ORDERS[0], ORDERS[-1]],
            "blocks": s.blocks,
            "references": [int(i) for i in refs],
        }
        numbers["not_identified"] = [
            m
            for m in mm
            if not any(abs(r["frequency_hz"] / m["frequency_hz"] - 1) < 0.1 for r in rows)
        ]
    if "two_step" in methods:
        t1 = time.perf_counter()
        try:
            for m in two_step(wf, camera, names, z, airspeed, rho, f_max):
                rows.append({**m, "method": "two_step"})
        except EstimationError as exc:  # reported, not hidden
            numbers["two_step_error"] = str(exc)
        numbers["two_step_seconds"] = time.perf_counter() - t1
    for i, r in enumerate(rows):
        r["mode"] = i + 1
    res.modes = rows
    numbers["modes"] = rows
    numbers["seconds"] = time.perf_counter() - t0
    res.psd = psd(z, rate)
    res.numbers = numbers
    return res


COLUMNS = ("mode", "frequency_hz", "damping", "damping_low", "damping_high", "method")


def modes_csv(rows: list[dict]) -> str:
    """``modes.csv`` text.

    Parameters
    ----------
    rows : list of dict
        Modes with the keys of :data:`COLUMNS`.

    Returns
    -------
    str
        The CSV text.

    Examples
    --------
    >>> print(modes_csv([{"mode": 1, "frequency_hz": 3.0, "damping": 0.02,
    ...                   "damping_low": 0.01, "damping_high": 0.03, "method": "ssi"}]), end="")
    mode,frequency_hz,damping,damping_low,damping_high,method
    1,3.000000,0.020000,0.010000,0.030000,ssi
    """
    lines = [",".join(COLUMNS)]
    for r in rows:
        lines.append(
            f"{r['mode']},{r['frequency_hz']:.6f},{r['damping']:.6f},"
            f"{r['damping_low']:.6f},{r['damping_high']:.6f},{r['method']}"
        )
    return "\n".join(lines) + "\n"


def write_data(res: IdentifyResult, out: str | Path) -> list[Path]:
    """Write ``modes.csv`` and ``identify.json`` of a result into the folder ``out``.

    Parameters
    ----------
    res : IdentifyResult
        The result.
    out : str or Path
        Existing folder.

    Returns
    -------
    list of Path
        The two files.

    Examples
    --------
    >>> import tempfile
    >>> [p.name for p in write_data(IdentifyResult(), tempfile.mkdtemp())]
    ['modes.csv', 'identify.json']
    """
    out = Path(out)
    return [
        write_text(out / "modes.csv", modes_csv(res.modes)),
        write_text(out / "identify.json", json.dumps(res.numbers, indent=2, default=float)),
    ]
