"""``wingrom campaign``: runs at rising airspeed -> identified modes -> predicted flutter speed.

Each run of ``runs.csv`` (``run,airspeed,rho,video,init``; paths relative to the file) is
one task on the executor (:mod:`wingrom.study.executor`): decode its video in a child
process (:func:`wingrom.vision.video.decode_ahead`) while the frames are tracked
(:func:`wingrom.vision.track`), then identify its modes
(:func:`wingrom.experiments.identify.identify_tracks`). Finished runs are kept in the
ledger of the output folder, so an interrupted campaign resumed with ``--resume`` does
not redo them.

The flutter speed is then predicted by three routes:

* ``damping_fit`` - the critical mode's damping fitted linear and quadratic in airspeed
  and in dynamic pressure, the median of the zeros above the data (Dimitriadis and Cooper
  2001; :func:`damping_route`);
* ``flutter_margin`` - the Zimmerman-Weissenburger margin of the critical mode and its
  partner, fitted linear and quadratic in dynamic pressure (:func:`margin_route`).

Both extrapolations carry the spread over their fit forms and leave-one-out fits in
their interval, and refuse (speed null, the reason in ``note``) by the rules
:data:`DAMPING_RULE` and :data:`MARGIN_RULE` - among them, an interval reaching beyond
:data:`EXTRAPOLATION_LIMIT` times the highest airspeed used. The third route:

* ``model_updated`` - the wing file's model with stiffness, inertia and damping factors
  fitted to every identified frequency and damping ratio of all runs (weighted least
  squares; factor covariance from the Jacobian), and its flutter speed
  (:func:`wingrom.aero.flutter`), the interval from samples of the factors.

The headline is ``model_updated``: extrapolating a damping curve or a margin from points
at most 0.87 of the flutter speed is only as good as the curve's shape (the damping of
the critical mode flattens or turns near flutter), while the model carries the physics
between the points and the flutter speed; the fitted factors use every identified mode
of every run.

References
----------
Dimitriadis, G. and Cooper, J. E. (2001) Flutter prediction from flight flutter test data.
J. Aircraft 38(2), 355-367. Zimmerman and Weissenburger (1964), see
:func:`wingrom.estimation.flutter_margin`.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import estimation as est
from ..aero import flutter
from ..errors import EstimationError, FileFormatError, WingromError
from ..study.executor import Progress, open_executor
from ..study.ledger import Ledger
from .identify import identify_tracks, write_data
from .inputs import CameraFile, Tracks, WingFile, check_markers, load_camera, load_wing

HEADLINE = "model_updated"
#: Where the tracker searches each marker in a campaign's frames: ``"model"`` - at the
#: one-step prediction of the wing file's reduced model seen through the calibrated
#: camera (:func:`model_predictor`; it follows a hidden marker from the ones in view),
#: ``"free"`` - at the model-free random walk's (searching lost markers by detection).
TRACKING = ("model", "free")


@dataclass(frozen=True)
class Run:
    """One row of ``runs.csv``.

    Attributes
    ----------
    run : str
        Name.
    airspeed, rho : float
        Airspeed (m/s) and density (kg/m^3).
    video, init : Path
        The video (or image folder) and its INIT.csv (absolute).

    Examples
    --------
    >>> Run("r1", 20.0, 1.2, Path("a.avi"), Path("i.csv")).run
    'r1'
    """

    run: str
    airspeed: float
    rho: float
    video: Path
    init: Path


def read_runs(path: str | Path, *, need_files: bool = True) -> list[Run]:
    """Read ``runs.csv``; paths are relative to the file.

    Parameters
    ----------
    path : str or Path
        The file.
    need_files : bool
        Check that every video and INIT file exists.

    Returns
    -------
    list of Run
        In file order.

    Raises
    ------
    FileFormatError
        For a missing file or column, a bad number, a duplicate run, a missing video or
        INIT file, or airspeeds that do not increase.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "runs.csv").write_text("run,airspeed,rho,video,init\\nr1,20,1.2,v.avi,i.csv\\n")
    >>> read_runs(d / "runs.csv", need_files=False)[0].video.name
    'v.avi'
    """
    p = Path(path)
    if not p.is_file():
        raise FileFormatError(f"runs.csv {p}: no such file; give the campaign's runs.csv")
    with open(p, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    need = ["run", "airspeed", "rho", "video", "init"]
    if not rows or not set(need) <= set(rows[0]):
        raise FileFormatError(f"runs.csv {p}: needs columns {','.join(need)} and rows")
    runs: list[Run] = []
    for i, r in enumerate(rows, 2):
        try:
            V, rho = float(r["airspeed"]), float(r["rho"])
        except ValueError:
            raise FileFormatError(
                f"runs.csv {p}: line {i}: airspeed and rho must be numbers"
            ) from None
        if not (V > 0 and rho > 0):
            raise FileFormatError(f"runs.csv {p}: line {i}: airspeed and rho must be positive")
        video, init = p.parent / r["video"], p.parent / r["init"]
        if need_files:
            for col, f in (("video", video), ("init", init)):
                if not f.exists():
                    raise FileFormatError(
                        f"runs.csv {p}: line {i} (run {r['run']}): {col} {r[col]!r} not found "
                        f"(looked for {f}); paths are relative to runs.csv"
                    )
        if any(x.run == r["run"] for x in runs):
            raise FileFormatError(f"runs.csv {p}: line {i}: duplicate run {r['run']!r}")
        runs.append(Run(r["run"], V, rho, video, init))
    speeds = [r.airspeed for r in runs]
    if any(b <= a for a, b in itertools.pairwise(speeds)):
        raise FileFormatError(
            f"runs.csv {p}: airspeeds {speeds} do not increase; list the runs by rising airspeed"
        )
    return runs


def model_predictor(
    wf: WingFile,
    camera: est.Camera,
    names: list[str],
    V: float,
    rho: float,
    *,
    order: int = 12,
    motion_px: float = 5.0,
    noise_px: float = 0.2,
    gate_px: float = 2.0,
) -> Any:
    """The tracker's predictor of a run: the wing file's reduced model through the camera.

    The model of the markers ``names`` at the run's airspeed
    (:meth:`WingFile.marker_system`) is seen by the posed, calibrated camera (lens
    distortion included: :func:`~wingrom.estimation.camera.camera_model` linearises the
    distorted projection at rest, so its pixels are the video's), reduced to ``order``
    states in ``0 .. 0.4 rate`` and filtered by the steady-state Kalman filter of
    :class:`~wingrom.vision.aided.FilterPredictor`. A run's excitation is not known
    before it is tracked: the force intensity is scaled so that the pixel motion it builds
    up over 256 frames is ``motion_px`` RMS, large against ``noise_px``, so the filter
    follows the measurements and its one-step prediction is the model's (a run above the
    model's own flutter speed included).

    Parameters
    ----------
    wf : WingFile
        The wing and its markers.
    camera : Camera
        The camera, posed (:func:`~wingrom.estimation.camera.pose_from_markers`), with
        its lens distortion and frame rate.
    names : list of str
        The tracked markers, in the tracker's order.
    V, rho : float
        Airspeed (m/s) and density (kg/m^3).
    order : int
        Reduced order.
    motion_px : float
        RMS marker motion the filter's process noise is scaled to (px).
    noise_px : float
        Pixel noise of the tracker (px).
    gate_px : float
        Model error added to the gate (px, see
        :class:`~wingrom.vision.aided.FilterPredictor`).

    Returns
    -------
    FilterPredictor
        The predictor (its rest pixels are the camera's projection of the markers).

    Examples
    --------
    >>> callable(model_predictor)
    True
    """
    from ..aero import gust
    from ..reduction.dependent import reduce_dependent
    from ..vision import FilterPredictor

    sys = wf.marker_system(V, rho, names)
    cam_sys, z0 = est.camera_model(sys, camera, wf.base(names), list(sys.output_names))
    rom = reduce_dependent(cam_sys, order, (0.0, 2 * np.pi * 0.4 * camera.rate))
    sig2 = gust.wing_force_sigmas(wf.wing.n_nodes, 1.0, 0.1) ** 2
    npx = z0.size
    r2 = np.full(npx, noise_px**2)
    dt = 1.0 / camera.rate
    m = est.discrete_model(rom, dt, rom.C, r2, input_cov=sig2, G=rom.D, z0=z0)
    # the pixel variance the noise builds up over 256 frames (doubling: P_2k = P_k + A^k P_k
    # A^k'): about the decay time of a lightly damped mode, and finite for a run above the
    # model's own flutter speed, where no stationary variance exists
    P, An = m.Q, m.Ad
    for _ in range(8):
        P, An = P + An @ P @ An.T, An @ An
    scale = motion_px**2 / (np.trace(m.H @ P @ m.H.T) / npx)
    m = est.discrete_model(rom, dt, rom.C, r2, input_cov=scale * sig2, G=rom.D, z0=z0)
    return FilterPredictor(m, gate_px=gate_px)


def run_point(
    run: Run, wing_path: str, camera_path: str, out: str, tracking: str = "model"
) -> dict[str, Any]:
    """One campaign task: decode, track and identify one run; writes its files.

    Parameters
    ----------
    run : Run
        The run.
    wing_path, camera_path : str
        The wing and camera files.
    out : str
        The campaign folder (the run's files go to ``out/runs/<run>/``).
    tracking : str
        Where the search windows sit, one of :data:`TRACKING`.

    Returns
    -------
    dict
        The run's ``identify.json`` numbers plus ``run``, ``frames`` and timings.

    Raises
    ------
    FileFormatError
        For an INIT file with markers the wing file lacks, a camera whose image size
        differs from the video's, or a run whose markers are mostly lost.

    Examples
    --------
    >>> callable(run_point)
    True
    """
    import cv2

    from ..vision import (
        RandomWalkPredictor,
        decode_ahead,
        make_tracker,
        open_frames,
        read_init,
        track,
    )
    from ..vision.video import write_tracks

    cv2.setNumThreads(1)
    wf, cam = load_wing(wing_path), load_camera(camera_path)
    src = open_frames(run.video)
    if src.shape != (cam.height, cam.width):
        raise FileFormatError(
            f"--camera {camera_path}: image size {cam.width} x {cam.height} differs from "
            f"run {run.run}'s video {run.video.name} ({src.shape[1]} x {src.shape[0]}); "
            "calibrate the camera at the video's resolution"
        )
    names, init = read_init(run.init, src.shape)
    check_markers(names, wf, f"runs.csv init {run.init.name} (run {run.run})")
    rate = src.rate or cam.rate
    if not rate:
        raise FileFormatError(
            f"run {run.run}: the video has no frame rate and the camera file none"
        )
    if tracking == "model":
        try:
            posed, _ = est.pose_from_markers(
                dataclasses.replace(cam.camera, rate=rate), wf.base(names), init
            )
        except WingromError as exc:
            raise FileFormatError(
                f"runs.csv init {run.init.name} (run {run.run}): the camera pose from its "
                f"markers failed ({exc}); give at least 4 markers spread over the wing"
            ) from None
        pred = model_predictor(wf, posed, names, run.airspeed, run.rho)
    else:
        pred = RandomWalkPredictor(init)
    t0 = time.perf_counter()
    res = track(decode_ahead(src), make_tracker("centroid"), pred, init)
    t_track = time.perf_counter() - t0
    status = np.array(["ok", "gated", "lost"])[res.status]
    tracks = Tracks(names, res.ok_positions(), status)
    rd = Path(out) / "runs" / run.run
    rd.mkdir(parents=True, exist_ok=True)
    write_tracks(rd / "tracks.csv", res, names)
    c0 = time.thread_time()
    ir = identify_tracks(
        tracks, wf, cam, run.airspeed, run.rho, rate, source=f"run {run.run} ({run.video.name})"
    )
    c_identify = time.thread_time() - c0
    n = dict(ir.numbers)
    n.update(
        run=run.run,
        track_seconds=float(res.seconds),  # tracking, gating and prediction; no decoding
        track_cpu_seconds=float(res.cpu_seconds),
        identify_cpu_seconds=c_identify,
        tracking_predictor=tracking,
        decode_track_seconds=t_track,
        rate=rate,
    )
    ir.numbers = n
    write_data(ir, rd)
    return n


#: An extrapolated route (damping fit, flutter margin) refuses - speed null, with the
#: reason - when its prediction or its interval reaches beyond this factor times the
#: highest airspeed it used.
EXTRAPOLATION_LIMIT = 1.5

#: Damping-fit forms: damping linear or quadratic in airspeed or in dynamic pressure.
DAMPING_FORMS = (("V", 1), ("V", 2), ("q", 1), ("q", 2))

#: Flutter-margin forms: the margin linear or quadratic in dynamic pressure.
MARGIN_FORMS = (("q", 1), ("q", 2))


def _zero_above(V: np.ndarray, y: np.ndarray, var: str, deg: int) -> float:
    """Lowest airspeed above ``V.max()`` where the polynomial fit of ``y`` is zero (NaN: none)."""
    x = V if var == "V" else V**2
    r = np.roots(np.polyfit(x, y, deg))
    r = r[np.isreal(r)].real
    r = r[r > x.max() * (1 - 1e-9)]
    if r.size == 0:
        return float("nan")
    return float(r.min() if var == "V" else np.sqrt(r.min()))


def _form_spread(
    V: np.ndarray, y: np.ndarray, sy: np.ndarray, forms: tuple, rng: Any, draws: int
) -> dict[str, Any]:
    """Zero of every fit form on all points and leave-one-out, with its Monte-Carlo interval.

    Returns the forms' speeds (``"V^1"`` ...: on all points), the leave-one-out speeds,
    the union ``[lo, hi]`` of the forms' 2.5-97.5 % intervals over the scatter ``sy``
    and of the leave-one-out speeds (NaN when any of them has no zero), and the median
    of the forms' speeds.
    """
    speeds, loo, lo, hi = {}, [], [], []
    for var, deg in forms:
        if V.size < deg + 1:
            continue
        key = f"{var}^{deg}"
        speeds[key] = _zero_above(V, y, var, deg)
        mc = np.array(
            [_zero_above(V, y + sy * rng.standard_normal(y.size), var, deg) for _ in range(draws)]
        )
        # a draw without a zero counts as infinitely far: the interval's upper end is
        # infinite when more than 2.5 % of the draws have none
        mc = np.where(np.isfinite(mc), mc, np.inf)
        lo.append(np.percentile(mc, 2.5, method="nearest"))
        hi.append(np.percentile(mc, 97.5, method="nearest"))
        if V.size >= deg + 2:  # leave-one-out: still one point more than the form needs
            for k in range(V.size):
                keep = np.arange(V.size) != k
                loo.append(_zero_above(V[keep], y[keep], var, deg))
    every = np.array([*speeds.values(), *loo, *lo, *hi], float)
    ok = every.size > 0 and bool(np.all(np.isfinite(every)))

    def _json(x: float) -> float | None:  # JSON has no NaN
        return float(x) if np.isfinite(x) else None

    return {
        "forms": {k: _json(v) for k, v in speeds.items()},
        "leave_one_out": [_json(x) for x in loo],
        "speed": float(np.median(list(speeds.values()))) if ok else float("nan"),
        "interval": [float(min(*lo, *loo)), float(max(*hi, *loo))] if ok else [np.nan] * 2,
    }


def _refusal(V_used: float, spread: dict[str, Any], what: str) -> str | None:
    """Why an extrapolated route gives no speed, or None when it gives one."""
    if not np.isfinite(spread["speed"]):
        return (
            f"a plausible {what} fit (or 2.5 % of its draws over the scatter) has no zero "
            "above the highest airspeed used"
        )
    hi = spread["interval"][1]
    if hi > EXTRAPOLATION_LIMIT * V_used:
        lo = spread["interval"][0]
        return (
            f"the {what} fits reach {lo:.3g}-{hi:.3g} m/s, beyond {EXTRAPOLATION_LIMIT:g} x "
            f"the highest airspeed used ({V_used:.3g} m/s)"
        )
    return None


def _sd(m: dict) -> float:
    s = (m["damping_high"] - m["damping_low"]) / 3.92
    return float(s) if np.isfinite(s) else float("nan")


#: The rule of the damping-fit route, as ``campaign.json`` states it.
DAMPING_RULE = (
    "median zero of the critical mode's damping fitted linear and quadratic in airspeed and "
    "in dynamic pressure; interval: union of the forms' 95 % intervals over the damping "
    "scatter and their leave-one-out zeros; refused when the critical mode is identified in "
    f"fewer than 3 runs, when a form has no zero, or beyond {EXTRAPOLATION_LIMIT:g} x the "
    "highest airspeed used"
)

#: The rule of the flutter-margin route, as ``campaign.json`` states it.
MARGIN_RULE = (
    "median zero of the Zimmerman-Weissenburger margin fitted linear and quadratic in dynamic "
    "pressure; interval: union of the forms' 95 % intervals over the damping scatter and their "
    "leave-one-out zeros; refused when the critical and partner modes are identified together "
    "in fewer than 3 runs or not in the highest-airspeed run, when a form has no zero, or "
    f"beyond {EXTRAPOLATION_LIMIT:g} x the highest airspeed used"
)


def damping_route(
    V: np.ndarray, crit: list[dict | None], rng: Any, draws: int = 400
) -> dict[str, Any]:
    """Flutter speed where the critical mode's damping, extrapolated, reaches zero.

    Every form of :data:`DAMPING_FORMS` is fitted to the identified dampings (on all runs,
    and leaving each out); the speed is the median of the forms' zeros, the interval the
    union of their 95 % Monte-Carlo intervals over the damping scatter (from each mode's
    interval) and of the leave-one-out zeros - the model-form error of an assumed curve,
    not only the scatter. The route refuses (speed None, ``note`` says why) as
    :data:`DAMPING_RULE` states.

    Parameters
    ----------
    V : ndarray, shape (n,)
        Airspeeds of the runs (m/s).
    crit : list of dict or None
        Per run, the identified critical mode (``damping``, ``damping_low``,
        ``damping_high``) or None.
    rng : numpy.random.Generator
        Random numbers of the Monte Carlo.
    draws : int
        Monte-Carlo draws per form.

    Returns
    -------
    dict
        ``speed`` (None when refused), ``interval``, ``forms``, ``leave_one_out``,
        ``runs_used``, ``rule`` and, when refused, ``note``.

    Examples
    --------
    >>> V = np.array([20.0, 25.0, 30.0, 35.0])
    >>> ms = [{"damping": z, "damping_low": z - 1e-3, "damping_high": z + 1e-3}
    ...       for z in 0.04 * (1 - (V / 40.0) ** 2)]
    >>> r = damping_route(V, ms, np.random.default_rng(0))
    >>> r["interval"][0] < 40.0 < r["interval"][1]
    True
    """
    ok = [i for i, m in enumerate(crit) if m is not None]
    out: dict[str, Any] = {"speed": None, "interval": [None, None], "rule": DAMPING_RULE}
    out["runs_used"] = len(ok)
    if len(ok) < 3:
        return {**out, "note": "the critical mode was identified in fewer than 3 runs"}
    z = np.array([crit[i]["damping"] for i in ok])
    sz = np.array([_sd(crit[i]) for i in ok])
    sz = np.where(np.isfinite(sz), sz, np.nanmax(np.where(np.isfinite(sz), sz, 0.05)))
    Vo = np.asarray(V, float)[ok]
    spread = _form_spread(Vo, z, sz, DAMPING_FORMS, rng, draws)
    out.update(forms=spread["forms"], leave_one_out=spread["leave_one_out"])
    why = _refusal(float(Vo.max()), spread, "damping")
    if why:
        return {**out, "note": why}
    return {**out, "speed": spread["speed"], "interval": spread["interval"]}


def _lam(m: dict, z: float | None = None) -> complex:
    z = m["damping"] if z is None else z
    w = 2 * np.pi * m["frequency_hz"]
    return complex(-z * w, w * np.sqrt(max(1 - z**2, 1e-12)))


def margin_route(
    V: np.ndarray,
    crit: list[dict | None],
    part: list[dict | None],
    rho: float,
    rng: Any,
    draws: int = 400,
) -> dict[str, Any]:
    """Flutter speed where the Zimmerman-Weissenburger margin, extrapolated, reaches zero.

    The margin (:func:`~wingrom.estimation.flutter_margin`) of the critical mode and its
    partner at every run where both are identified; every form of :data:`MARGIN_FORMS`
    (the classical one is quadratic in dynamic pressure, exact for a binary system with
    quasi-steady aerodynamics) is fitted on all those runs and leaving each out. Speed,
    interval and refusal as :func:`damping_route`, by :data:`MARGIN_RULE`.

    Parameters
    ----------
    V : ndarray, shape (n,)
        Airspeeds of the runs (m/s).
    crit, part : list of dict or None
        Per run, the identified critical and partner modes (``frequency_hz``,
        ``damping``, ``damping_low``, ``damping_high``) or None.
    rho : float
        Air density (kg/m^3), for the dynamic pressure (the zero does not depend on it).
    rng : numpy.random.Generator
        Random numbers of the Monte Carlo.
    draws : int
        Monte-Carlo draws per form.

    Returns
    -------
    dict
        As :func:`damping_route`.

    References
    ----------
    Zimmerman and Weissenburger (1964).

    Examples
    --------
    >>> V = np.array([20.0, 25.0, 30.0])
    >>> one = {"frequency_hz": 5.0, "damping": 0.02, "damping_low": 0.01, "damping_high": 0.03}
    >>> margin_route(V, [one, None, one], [one] * 3, 1.225, np.random.default_rng(0))["note"]
    'the critical and partner modes were identified together in fewer than 3 runs'
    """
    V = np.asarray(V, float)
    ok = [i for i in range(V.size) if crit[i] is not None and part[i] is not None]
    ok = [i for i in ok if crit[i] is not part[i]]
    out: dict[str, Any] = {"speed": None, "interval": [None, None], "rule": MARGIN_RULE}
    out["runs_used"] = len(ok)
    if len(ok) < 3:
        note = "the critical and partner modes were identified together in fewer than 3 runs"
        return {**out, "note": note}
    if ok[-1] != int(np.argmax(V)):
        return {
            **out,
            "note": "the critical and partner modes were not both identified in the "
            "highest-airspeed run",
        }
    Vo = V[ok]

    def _margins(noise: bool) -> np.ndarray:
        F = []
        for i in ok:
            lams = []
            for m in (crit[i], part[i]):
                s = _sd(m)
                dz = s * rng.standard_normal() if noise and np.isfinite(s) else 0.0
                lams.append(_lam(m, m["damping"] + dz))
            try:
                F.append(est.flutter_margin(*lams))
            except WingromError:
                F.append(np.nan)
        return np.array(F)

    F = _margins(False)
    if not np.all(np.isfinite(F)):
        return {**out, "note": "a run's two modes are not damped on the whole: no margin"}
    # the margin's scatter from the dampings', by Monte Carlo at each run
    sF = np.nanstd(np.array([_margins(True) for _ in range(draws)]), axis=0)
    scale = float(np.max(np.abs(F)))
    spread = _form_spread(Vo, F / scale, sF / scale, MARGIN_FORMS, rng, draws)
    out.update(forms=spread["forms"], leave_one_out=spread["leave_one_out"])
    why = _refusal(float(Vo.max()), spread, "margin")
    if why:
        return {**out, "note": why}
    return {**out, "speed": spread["speed"], "interval": spread["interval"]}


def critical_branches(wf: WingFile, speeds: np.ndarray) -> tuple[Any, int, int]:
    """The model's flutter sweep, its critical branch and that branch's partner.

    Parameters
    ----------
    wf : WingFile
        The wing.
    speeds : ndarray
        Run airspeeds (the sweep reaches 2.5 times the highest).

    Returns
    -------
    ref : FlutterResult
        The sweep.
    crit, partner : int
        Branch indices of the mode that goes unstable and of the one nearest in frequency
        at flutter.

    Raises
    ------
    EstimationError
        When the model does not flutter within the sweep.

    Examples
    --------
    >>> callable(critical_branches)
    True
    """
    ref = flutter(
        wf.wing,
        speeds=np.linspace(1.0, 2.5 * speeds.max(), 160),
        damping=wf.damping,
        zeta=wf.zeta,
    )
    if ref.speed is None:
        raise EstimationError(
            "--wing: the wing file's model does not flutter below 2.5 x the runs' speed"
        )
    k = int(np.searchsorted(ref.speeds, ref.speed))
    crit = int(np.nanargmin(ref.damping[min(k, ref.speeds.size - 1)]))
    f = ref.freq[min(k, ref.speeds.size - 1)]
    d = np.abs(f - f[crit])
    d[crit] = np.inf
    return ref, crit, int(np.nanargmin(d))


def _pick(modes: list[dict], f0: float, tol: float = 0.1) -> dict | None:
    near = [m for m in modes if abs(m["frequency_hz"] / f0 - 1) < tol]
    return min(near, key=lambda m: abs(m["frequency_hz"] - f0)) if near else None


def _model_modes(wf: WingFile, V: float, rho: float, ks: float, km: float, zeta: float):
    w = dataclasses.replace(wf.wing, K=ks * wf.wing.K, M=km * wf.wing.M)
    lam = np.linalg.eigvals(
        w.state_space(V, rho, damping=wf.damping, zeta=zeta, outputs=["tip_heave"]).A
    )
    lam = lam[lam.imag > 1e-9]
    return np.abs(lam) / (2 * np.pi), -lam.real / np.abs(lam)


#: Prior standard deviations of the updated parameters (log stiffness factor, log inertia
#: factor, structural damping ratio): a wing's mass is weighed to a few per cent, its
#: stiffness is known to tens of per cent, its damping ratio to about 0.02.
PRIOR_SD = (0.2, 0.05, 0.02)


def model_flutter_speed(wf: WingFile, p: Any, rho: float, near: float) -> float:
    """Flutter speed of the wing file's model with factors ``p`` (log K, log M, zeta).

    Parameters
    ----------
    wf : WingFile
        The wing.
    p : array_like
        ``log`` stiffness factor, ``log`` inertia factor, damping ratio.
    rho : float
        Air density (kg/m^3).
    near : float
        A speed near the expected flutter speed; the sweep covers ``0.5 .. 2`` times it.

    Returns
    -------
    float
        The flutter speed (m/s), NaN if none in the sweep.

    Examples
    --------
    >>> callable(model_flutter_speed)
    True
    """
    w = dataclasses.replace(wf.wing, K=np.exp(p[0]) * wf.wing.K, M=np.exp(p[1]) * wf.wing.M)
    r = flutter(
        w,
        rho,
        np.linspace(0.5 * near, 2.0 * near, 48),
        damping=wf.damping,
        zeta=max(float(p[2]), 0.0),
    )
    return float("nan") if r.speed is None else float(r.speed)


def update_model(
    wf: WingFile, data: list[tuple[float, float, list[dict]]], near: float
) -> dict[str, Any]:
    """Fit stiffness, inertia and damping factors to identified modes; its flutter speed.

    Weighted least squares of the model's eigenvalues at every run's airspeed against the
    identified frequencies and damping ratios (weights from their intervals), with the
    priors :data:`PRIOR_SD` on the factors. The factor covariance is the Gauss-Newton one
    (scaled up by the residual's chi-square per degree of freedom when above 1); the
    flutter speed's interval is its first-order propagation (finite differences).

    Parameters
    ----------
    wf : WingFile
        The wing file's model.
    data : list of (airspeed, rho, modes)
        Identified modes (``frequency_hz``, ``damping``, ``damping_low``,
        ``damping_high``) per run.
    near : float
        The model's own flutter speed (where the sweeps look).

    Returns
    -------
    dict
        ``speed``, ``interval``, ``factors`` (stiffness, inertia, zeta) with their
        standard deviations, and the number of modes used.

    Raises
    ------
    EstimationError
        For fewer than two identified modes matching the model.

    Examples
    --------
    >>> callable(update_model)
    True
    """
    from scipy.optimize import least_squares

    obs = []
    for V, rho, modes in data:
        f0, _ = _model_modes(wf, V, rho, 1.0, 1.0, wf.zeta)
        for m in modes:
            j = int(np.argmin(np.abs(f0 - m["frequency_hz"])))
            if abs(f0[j] / m["frequency_hz"] - 1) > 0.1:
                continue
            sz = (m["damping_high"] - m["damping_low"]) / (2 * 1.96)
            if not np.isfinite(sz):
                continue
            sz = max(sz, 1e-4)
            sf = max(m["frequency_hz"] * sz, 1e-3)  # frequency spread ~ f * damping spread
            obs.append((V, rho, f0[j], m["frequency_hz"], m["damping"], sf, sz))
    if len(obs) < 2:
        raise EstimationError("modes: fewer than 2 identified modes match the model")
    p0 = np.array([0.0, 0.0, wf.zeta])
    prior = np.array(PRIOR_SD)

    def _resid(p: np.ndarray) -> np.ndarray:
        ks, km, zeta = np.exp(p[0]), np.exp(p[1]), p[2]
        r = []
        cache: dict[tuple[float, float], Any] = {}
        for V, rho, fm, f, z, sf, sz in obs:
            if (V, rho) not in cache:
                cache[(V, rho)] = _model_modes(wf, V, rho, ks, km, zeta)
            fq, zq = cache[(V, rho)]
            j = int(np.argmin(np.abs(fq - fm * np.sqrt(ks / km))))
            r += [(fq[j] - f) / sf, (zq[j] - z) / sz]
        return np.concatenate([r, (p - p0) / prior])

    sol = least_squares(_resid, p0, diff_step=1e-4)
    J = sol.jac
    n_data = 2 * len(obs)
    chi2 = float(np.sum(sol.fun[:n_data] ** 2)) / max(n_data - 3, 1)
    cov = max(chi2, 1.0) * np.linalg.pinv(J.T @ J)
    ks, km, zeta = float(np.exp(sol.x[0])), float(np.exp(sol.x[1])), float(sol.x[2])
    rho = float(np.mean([d[1] for d in data]))
    speed = model_flutter_speed(wf, sol.x, rho, near)
    sd = np.sqrt(np.diag(cov))
    g = np.zeros(3)
    for i in range(3):
        h = np.zeros(3)
        h[i] = max(0.5 * sd[i], 1e-4)
        g[i] = (model_flutter_speed(wf, sol.x + h, rho, near) - speed) / h[i]
    s_v = float(np.sqrt(g @ cov @ g))
    return {
        "speed": speed,
        "interval": [speed - 1.96 * s_v, speed + 1.96 * s_v],
        "factors": {
            "stiffness": ks,
            "stiffness_std": ks * float(sd[0]),
            "inertia": km,
            "inertia_std": km * float(sd[1]),
            "zeta": zeta,
            "zeta_std": float(sd[2]),
        },
        "modes_used": len(obs),
        "chi2_per_dof": chi2,
        "prior_sd": list(PRIOR_SD),
    }


def predict(wf: WingFile, points: list[dict], seed: int = 0) -> dict[str, Any]:
    """The three flutter predictions from the identified points of a campaign.

    Parameters
    ----------
    wf : WingFile
        The wing file.
    points : list of dict
        Per run: ``airspeed``, ``rho`` and ``modes`` (as in ``identify.json``).
    seed : int
        Seed of the Monte-Carlo intervals.

    Returns
    -------
    dict
        ``flutter`` (headline and ``by_method``), ``model_flutter_speed``, and details.

    Raises
    ------
    EstimationError
        For fewer than three runs.

    Examples
    --------
    >>> callable(predict)
    True
    """
    if len(points) < 3:
        raise EstimationError(
            f"runs.csv: {len(points)} runs; a flutter prediction needs at least three airspeeds"
        )
    V = np.array([p["airspeed"] for p in points])
    rho = float(np.mean([p["rho"] for p in points]))
    ref, crit, partner = critical_branches(wf, V)
    rng = np.random.default_rng(seed)
    by: dict[str, Any] = {}
    crit_f = np.interp(V, ref.speeds, ref.freq[:, crit]) / (2 * np.pi)
    part_f = np.interp(V, ref.speeds, ref.freq[:, partner]) / (2 * np.pi)

    def _series(which: np.ndarray, method: str):
        rows = []
        for p, f0 in zip(points, which, strict=True):
            ms = [m for m in p["modes"] if m["method"] == method]
            rows.append(_pick(ms, f0))
        return rows

    # (a) damping extrapolation of the critical mode (SSI, else the two-step modes)
    by["damping_fit"] = damping_route(V, _series(crit_f, "ssi"), rng)
    if by["damping_fit"]["speed"] is None:
        two = damping_route(V, _series(crit_f, "two_step"), rng)
        if two["speed"] is not None or two.get("runs_used", 0) > by["damping_fit"].get(
            "runs_used", 0
        ):
            by["damping_fit"] = two
    # (b) Zimmerman-Weissenburger margin of the critical mode and its partner
    for method in ("ssi", "two_step"):
        r = margin_route(V, _series(crit_f, method), _series(part_f, method), rho, rng)
        if method == "ssi" or r["speed"] is not None:
            by["flutter_margin"] = r
        if r["speed"] is not None:
            break
    # (c) the model updated to every identified SSI mode
    try:
        data = [
            (p["airspeed"], p["rho"], [m for m in p["modes"] if m["method"] == "ssi"])
            for p in points
        ]
        by["model_updated"] = update_model(wf, data, float(ref.speed))
    except WingromError as exc:
        by["model_updated"] = {"speed": None, "interval": [None, None], "note": str(exc)}
    for v in by.values():  # JSON has no NaN: an absent prediction is null, with a reason
        if v.get("speed") is not None and not np.isfinite(v["speed"]):
            v["speed"] = None
            v.setdefault("note", "the fit has no zero above the highest airspeed")
        if v.get("speed") is None:
            v["interval"] = [None, None]
        v["interval"] = [
            None if x is None or not np.isfinite(x) else float(x) for x in v["interval"]
        ]
    head = by[HEADLINE]
    return {
        "flutter": {
            "speed": head["speed"],
            "interval": head["interval"],
            "method": HEADLINE,
            "by_method": by,
        },
        "model_flutter_speed": float(ref.speed),
        "critical_branch_hz": crit_f.tolist(),
        "partner_branch_hz": part_f.tolist(),
    }


def settings_text(runs_csv: Path, wing: Path, camera: Path, tracking: str = "model") -> str:
    """The text a resumed campaign must match: the three input files and the tracking.

    Parameters
    ----------
    runs_csv, wing, camera : Path
        The input files.
    tracking : str
        One of :data:`TRACKING`.

    Returns
    -------
    str
        Their contents, labelled.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a"
    >>> _ = p.write_text("x")
    >>> settings_text(p, p, p).count("x")
    3
    """
    files = "".join(
        f"# {k}\n{Path(p).read_text(encoding='utf-8')}\n"
        for k, p in (("runs", runs_csv), ("wing", wing), ("camera", camera))
    )
    return files if tracking == "model" else f"{files}# tracking\n{tracking}\n"


def run_campaign(
    runs_csv: str | Path,
    wing: str | Path,
    camera: str | Path,
    out: str | Path,
    *,
    scheduler: str = "local",
    workers: int = 0,
    resume: bool = False,
    progress: bool = True,
    tracking: str = "model",
) -> dict[str, Any]:
    """Track and identify every run (resumable tasks), then predict the flutter speed.

    Parameters
    ----------
    runs_csv : str or Path
        ``runs.csv``.
    wing, camera : str or Path
        Wing and camera files.
    out : str or Path
        Output folder.
    scheduler : str
        ``"none"``, ``"local"`` or a Dask scheduler address.
    workers : int
        Local workers (0: one per core).
    resume : bool
        Keep the finished runs of an interrupted campaign in ``out``.
    progress : bool
        Show a progress bar over the runs.
    tracking : str
        Where the tracker's search windows sit, one of :data:`TRACKING` (default
        ``"model"``: the wing file's model predicts every marker).

    Returns
    -------
    dict
        The ``campaign.json`` document, plus ``"_details"`` (per-run numbers) for the
        report.

    Raises
    ------
    FileFormatError
        For bad input files (see :func:`read_runs`, :func:`run_point`).
    EstimationError
        For fewer than three runs.

    Examples
    --------
    >>> callable(run_campaign)
    True
    """
    if tracking not in TRACKING:
        raise WingromError(f"--tracking: {tracking!r}; use {' or '.join(TRACKING)}")
    runs_csv, wing, camera = Path(runs_csv), Path(wing), Path(camera)
    runs = read_runs(runs_csv)
    wf = load_wing(wing)
    cam: CameraFile = load_camera(camera)
    if len(runs) < 3:
        raise EstimationError(
            f"runs.csv {runs_csv}: {len(runs)} runs; a flutter prediction needs at least three"
        )
    for r in runs:
        from ..vision import read_init

        names, _ = read_init(r.init)
        check_markers(names, wf, f"runs.csv init {r.init.name} (run {r.run})")
    led = Ledger(out, settings_text(runs_csv, wing, camera, tracking), resume=resume)
    done = set(led.finished())
    results: dict[str, dict] = {}
    for r in runs:
        if f"run.{r.run}" in done:
            results[r.run] = led.load(f"run.{r.run}")[0]
    bar = Progress(len(runs), "campaign", "run", enabled=progress)
    bar.update(len(results), "resumed" if results else "")
    t0 = time.perf_counter()
    todo = [r for r in runs if r.run not in results]
    if todo:
        with open_executor(scheduler, workers) as ex:
            hs = [
                ex.submit(
                    run_point, r, str(wing), str(camera), str(out), tracking, key=f"run.{r.run}"
                )
                for r in todo
            ]
            for o in ex.as_completed(hs):
                if not o.ok:
                    raise o.error  # type: ignore[misc]
                led.record(o.key, o.value, {})
                results[o.key[4:]] = o.value
                bar.update(1, o.key[4:])
    bar.close()
    seconds = time.perf_counter() - t0
    points = []
    for r in runs:
        n = results[r.run]
        points.append(
            {
                "run": r.run,
                "airspeed": r.airspeed,
                "rho": r.rho,
                "frames": int(n["frames"]),
                "tracking": {"ok_fraction": float(n["tracking"]["ok_fraction"])},
                "modes": [
                    {
                        "frequency_hz": m["frequency_hz"],
                        "damping": m["damping"],
                        "damping_interval": [m["damping_low"], m["damping_high"]],
                        "method": m["method"],
                    }
                    for m in n["modes"]
                ],
            }
        )
    pred = predict(
        wf,
        [
            dict(p, airspeed=r.airspeed, modes=results[r.run]["modes"])
            for p, r in zip(points, runs, strict=True)
        ],
    )
    doc = {
        "flutter": pred["flutter"],
        "model_flutter_speed": pred["model_flutter_speed"],
        "camera": {
            "reprojection_rms_px": float(
                np.mean([results[r.run]["camera"]["reprojection_rms_px"] for r in runs])
            )
        },
        "points": points,
    }
    details = {
        "runs": {r.run: results[r.run] for r in runs},
        "seconds": seconds,
        "critical_branch_hz": pred["critical_branch_hz"],
        "partner_branch_hz": pred["partner_branch_hz"],
        "camera_calibration_rms_px": cam.rms_px,
        "first_frame": str(runs[0].video),
    }
    return {**doc, "_details": details}
