"""``wingrom`` command line: study, estimate, track, reduce, flutter, info.

Errors in the input (a bad file, a bad config key, an impossible order) print one line
``wingrom: error: ...`` and exit with status 2; no traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import signal
import sys as _sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from .errors import ConfigError, UnstableSystemError, WingromError
from .files import check_target
from .lti.bands import hz_to_rad
from .reduction import registry
from .reduction.registry import ELIMINATIONS, METHODS, SOLVERS
from .study import config as cfgmod
from .study import outdir


def _source(args: argparse.Namespace) -> str:
    return args.config or "the default config"


def _working(msg: str, quiet: bool = False) -> None:
    """Say what a long step does, on a terminal only (logs and pipes stay clean)."""
    if not quiet and _sys.stderr.isatty():
        print(f"wingrom: {msg} ...", file=_sys.stderr, flush=True)


WING_HELP = "wing file (.toml, see docs/wing.md) or preset name; replaces the config's wing"


def _add_wing_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument("--wing", metavar="FILE", help=WING_HELP)


def _with_wing(cfg: Any, args: argparse.Namespace) -> Any:
    """``cfg`` with ``--wing`` as its wing, the wing built once here so a bad file stops first."""
    if getattr(args, "wing", None) is None:
        return cfg
    from .aero.presets import build_wing, preset_name

    build_wing(preset_name(args.wing, arg="--wing"))
    cfg = dataclasses.replace(cfg, wing=dataclasses.replace(cfg.wing, wing=args.wing))
    return cfgmod.validate(cfg, "--wing") if isinstance(cfg, cfgmod.StudyConfig) else cfg


def _load_config(args: argparse.Namespace) -> cfgmod.StudyConfig:
    cfg = cfgmod.load(args.config) if args.config else cfgmod.StudyConfig()
    cfg = _with_wing(cfg, args)
    if not getattr(args, "quick", False):
        return cfg
    default = cfgmod.StudyConfig()
    overridden = [k for k in cfgmod.QUICK if getattr(cfg, k) != getattr(default, k)]
    if overridden:  # say so: the file's own choice is replaced
        print(
            f"wingrom: note: --quick replaces {', '.join(overridden)} of {args.config} "
            f"({', '.join(f'{k} = {cfgmod.QUICK[k]}' for k in overridden)}); "
            "drop --quick to use the file's values",
            file=_sys.stderr,
        )
    return cfgmod.validate(cfgmod.quick(cfg), _source(args))


def _check_envelope_orders(cfg: cfgmod.StudyConfig, source: str) -> None:
    """``envelope_order`` and ``envelope_max_order`` below the model's order, in order."""
    from .study import build_model

    n = build_model(cfg, cfg.models[0]).n  # the order does not depend on the airspeed
    for key in ("envelope_order", "envelope_max_order"):
        if getattr(cfg, key) >= n:
            raise ConfigError(
                f"{source}: [envelope] {key}: {getattr(cfg, key)} reaches the full order {n}; "
                f"choose 1..{n - 1}"
            )


def _check_stable(cfg: cfgmod.StudyConfig, source: str) -> int:
    """States of the study model; an unstable model is a config error (no simulation)."""
    from .study import build_model

    n = 0
    for damping in cfg.models:
        model = build_model(cfg, damping)
        n = model.n
        if not model.is_stable():
            re = float(model.poles().real.max())
            raise ConfigError(
                f"{source}: [wing] airspeed: the {cfg.wing.wing} wing ({damping} damping, "
                f"zeta = {cfg.zeta:g}) is unstable at {cfg.airspeed:g} m/s (max Re of the poles "
                f"{re:.3g} 1/s: past its flutter speed, see wingrom flutter); choose a lower "
                "airspeed"
            )
    return n


class _Terminated(KeyboardInterrupt):
    """SIGTERM, delivered to the main thread like Ctrl-C's KeyboardInterrupt."""


@contextlib.contextmanager
def _interruptible() -> Iterator[dict[str, int]]:
    """SIGINT and SIGTERM interrupt the work once; repeats are ignored while it cleans up."""
    hit: dict[str, int] = {}

    def handler(signum: int, frame: Any) -> None:
        if hit:
            return
        hit["signal"] = signum
        raise _Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield hit
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _study_config(args: argparse.Namespace) -> tuple[cfgmod.StudyConfig, str]:
    """The settings and output folder of ``wingrom study`` (a resumed run's own, by default)."""
    import tomllib

    from .study import ledger

    out = args.out
    if args.resume:
        if args.out not in ("out", args.resume):
            raise ConfigError(f"--resume {args.resume}: resumes into that folder; drop --out")
        out = args.resume
        stored = ledger.stored_settings(out)
        if stored is None:
            raise ConfigError(
                f"--resume {out}: no interrupted run there (no {ledger.RUN_DIR}/ folder); "
                "it finished or never started: run without --resume"
            )
        if args.config or args.quick or args.wing:
            cfg = _load_config(args)
        else:
            where = str(Path(out) / ledger.RUN_DIR / "config.toml")
            try:
                data = tomllib.loads(stored)
            except tomllib.TOMLDecodeError as exc:
                raise ConfigError(
                    f"--resume {out}: the run's stored settings {where} are not valid TOML "
                    f"({exc}); resume with the run's --config, or start it again"
                ) from None
            cfg = cfgmod.from_dict(data, where)
    else:
        cfg = _load_config(args)
    return _with_scheduler(cfg, args), out


def _cmd_study(args: argparse.Namespace) -> int:
    from .experiments.comparison import run_study
    from .report import write_report
    from .study import ledger

    if args.print_config:
        print(cfgmod.to_toml(cfgmod.StudyConfig()), end="")
        return 0
    cfg, out = _study_config(args)
    n = _check_stable(cfg, _source(args))  # orders beyond n - 1 fail before any work
    cfgmod.check_orders(cfg, n, source=_source(args))
    since = outdir.claim(out, force=args.force or bool(args.resume))
    with _interruptible() as hit:
        try:
            res = run_study(
                cfg, out, progress=not args.quiet, resume=bool(args.resume), keep_ledger=True
            )
            write_report(res)
            ledger.finish(out)
        except KeyboardInterrupt:
            name = signal.Signals(hit.get("signal", signal.SIGINT)).name
            print(
                f"wingrom: interrupted by {name}; {ledger.finished_count(out)} finished tasks "
                f"are kept in {Path(out) / ledger.RUN_DIR} ({Path(out) / ledger.MARKER} marks "
                f"the folder unfinished); finish with: wingrom study --resume {out}",
                file=_sys.stderr,
            )
            return 128 + int(hit.get("signal", signal.SIGINT))
        finally:
            outdir.record(out, since)
    if not args.quiet:
        outp = Path(out)
        resumed = f", {res.tasks_resumed} tasks resumed" if res.tasks_resumed else ""
        print(
            f"study: {len(res.rows)} reduced models in {res.seconds:.1f} s (study time; "
            f"{res.tasks_run} tasks run on scheduler {cfg.scheduler}{resumed})"
        )
        print(f"  {outp / 'study.csv'}\n  {outp / 'report.html'}\n  {outp / 'report.md'}")
    return 0


def _with_scheduler(cfg: cfgmod.StudyConfig, args: argparse.Namespace) -> cfgmod.StudyConfig:
    if args.scheduler is None:
        return cfg
    problem = cfgmod.scheduler_problem(args.scheduler)
    if problem:
        raise ConfigError(f"--scheduler: {problem}")
    return dataclasses.replace(cfg, scheduler=args.scheduler)


def _cmd_envelope(args: argparse.Namespace) -> int:
    from .experiments.envelope import run_envelope
    from .report.envelope import write_envelope_report

    cfg = _with_scheduler(_load_config(args), args)
    _check_envelope_orders(cfg, _source(args))
    since = outdir.claim(args.out, force=args.force)
    with _interruptible() as hit:
        try:
            res = run_envelope(cfg, args.out, progress=not args.quiet)
            files = write_envelope_report(res)
        except KeyboardInterrupt:
            name = signal.Signals(hit.get("signal", signal.SIGINT)).name
            print(f"wingrom: envelope interrupted by {name}", file=_sys.stderr)
            return 128 + int(hit.get("signal", signal.SIGINT))
        finally:
            outdir.record(args.out, since)
    if not args.quiet:
        print(f"envelope: {len(res.rows)} points in {res.seconds:.1f} s")
        for rho, b in res.flutter.items():
            vf = "none below 150 m/s" if b.speed is None else f"{b.speed:.2f} m/s"
            print(f"  rho {rho:g}: flutter {vf}")
        print(f"  {Path(args.out) / 'envelope.csv'}\n  {files['markdown']}\n  {files['figure']}")
    return 0


def _cmd_estimate(args: argparse.Namespace) -> int:
    from .experiments.estimation import run_estimation
    from .report import summary_lines, write_estimation_report

    cfg = _load_config(args)
    n = _check_stable(cfg, _source(args))
    cfgmod.check_estimation(cfg, n, _source(args))
    since = outdir.claim(args.out, force=args.force)
    try:
        res = run_estimation(cfg, args.out, progress=not args.quiet)
        write_estimation_report(res, args.out, cfg)
    finally:
        outdir.record(args.out, since)
    lines = summary_lines(res.numbers)
    if not args.quiet:
        print("\n".join(lines))
        print(f"  {Path(args.out) / 'estimation.json'}\n  {Path(args.out) / 'estimation.md'}")
    return 0


def _cmd_track(args: argparse.Namespace) -> int:
    """``wingrom track``: a video with INIT.csv, or the rendered wing scenario.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed ``track`` arguments.

    Returns
    -------
    int
        Exit status 0.

    Raises
    ------
    WingromError
        For bad input (``main`` prints it as one line and exits with 2).

    Examples
    --------
    >>> main(["track", "--video", "/nonexistent.avi", "--init", "init.csv"])
    2
    """
    out = Path(args.out)
    if args.render:
        from .experiments.tracking import run_tracking
        from .report.tracking import summary_lines, write_tracking_report

        if args.video or args.init:
            raise WingromError("--render: renders its own frames; drop --video and --init")
        cfg = cfgmod.load(args.config) if args.config else cfgmod.StudyConfig()
        cfg = _with_wing(cfg, args)
        cfg = cfgmod.quick_vision(cfg) if args.quick else cfg
        since = outdir.claim(out, force=args.force)
        try:
            res = run_tracking(cfg, out, progress=not args.quiet)
            write_tracking_report(res, out)
        finally:
            outdir.record(out, since)
        if not args.quiet:
            print("\n".join(summary_lines(res.numbers)))
            print(f"  {out / 'tracks.csv'}\n  {out / 'tracking.html'}")
        return 0
    import cv2

    from .vision import RandomWalkPredictor, make_tracker, open_frames, read_init, track
    from .vision.video import write_annotated, write_tracks

    if not args.video or not args.init:
        raise WingromError("--video, --init: both are needed (or use --render)")
    cv2.setNumThreads(1)
    tracker = make_tracker(args.tracker)
    src = open_frames(args.video, bits=args.bits)
    names, init = read_init(args.init, src.shape)
    since = outdir.claim(out, force=args.force)
    try:
        res = track(src, tracker, RandomWalkPredictor(init), init)
        write_tracks(out / "tracks.csv", res, names)
        write_annotated(out / "tracked.avi", src, res, rate=src.rate or 25.0)
    finally:
        outdir.record(out, since)
    if not args.quiet:
        lost = int((res.status == 2).sum())
        print(
            f"track: {res.status.shape[0]} frames, {len(names)} markers, {lost} lost marker-frames"
        )
        print(f"  {out / 'tracks.csv'}\n  {out / 'tracked.avi'}")
    return 0


def _cmd_identify(args: argparse.Namespace) -> int:
    """``wingrom identify``: modes of one run from its ``tracks.csv``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed ``identify`` arguments.

    Returns
    -------
    int
        Exit status 0.

    Raises
    ------
    WingromError
        For bad input (``main`` prints it as one line and exits with 2).

    Examples
    --------
    >>> main(["identify", "--tracks", "no.csv", "--wing", "w.toml", "--camera", "c.toml",
    ...       "--airspeed", "20"])
    2
    """
    from .experiments.identify import identify_tracks
    from .experiments.inputs import load_camera, load_wing, read_tracks
    from .report.identify import write_identify

    tracks = read_tracks(args.tracks)
    wf = load_wing(args.wing)
    cam = load_camera(args.camera)
    rate = args.rate or cam.rate
    if rate is None or rate <= 0:
        raise WingromError(f"--rate: give the frame rate (the camera file {args.camera} has none)")
    if args.airspeed <= 0 or args.rho <= 0:
        raise WingromError("--airspeed, --rho: must be positive (m/s, kg/m^3)")
    res = identify_tracks(
        tracks, wf, cam, args.airspeed, args.rho, rate, source=f"--tracks {args.tracks}"
    )
    out = Path(args.out)
    since = outdir.claim(out, force=args.force)
    try:
        write_identify(res, out)
    finally:
        outdir.record(out, since)
    if not args.quiet:
        for r in res.modes:
            print(
                f"{r['method']:>8} {r['frequency_hz']:8.3f} Hz  damping {r['damping']:.4f} "
                f"[{r['damping_low']:.4f}, {r['damping_high']:.4f}]"
            )
        print(f"  {out / 'modes.csv'}\n  {out / 'identify.json'}")
    return 0


def _cmd_campaign(args: argparse.Namespace) -> int:
    """``wingrom campaign``: track and identify every run, then predict the flutter speed.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed ``campaign`` arguments.

    Returns
    -------
    int
        Exit status 0 (130 or 143 when interrupted).

    Raises
    ------
    WingromError
        For bad input (``main`` prints it as one line and exits with 2).

    Examples
    --------
    >>> main(["campaign", "no-runs.csv", "--wing", "w.toml", "--camera", "c.toml"])
    2
    """
    from .experiments.campaign import run_campaign
    from .report.campaign import write_campaign
    from .study import ledger

    out = Path(args.out)
    since = outdir.claim(out, force=args.force or args.resume)
    with _interruptible() as hit:
        try:
            res = run_campaign(
                args.runs,
                args.wing,
                args.camera,
                out,
                scheduler=args.scheduler,
                resume=args.resume,
                progress=not args.quiet,
                tracking=args.tracking,
            )
            write_campaign(res, out)
            ledger.finish(out)
        except KeyboardInterrupt:
            name = signal.Signals(hit.get("signal", signal.SIGINT)).name
            print(
                f"wingrom: interrupted by {name}; {ledger.finished_count(out)} finished runs "
                f"are kept in {out / ledger.RUN_DIR}; finish with the same command and --resume",
                file=_sys.stderr,
            )
            return 128 + int(hit.get("signal", signal.SIGINT))
        finally:
            outdir.record(out, since)
    if not args.quiet:
        fl = res["flutter"]

        def num(x: Any) -> str:
            return "none" if x is None else f"{x:.2f}"

        lo, hi = fl["interval"]
        print(
            f"campaign: {len(res['points'])} runs; flutter speed {num(fl['speed'])} m/s "
            f"({fl['method']}; 95 % {num(lo)} - {num(hi)}); "
            f"model before updating {num(res['model_flutter_speed'])} m/s"
        )
        print(f"  {out / 'campaign.json'}\n  {out / 'report.html'}")
    return 0


def _cmd_reduce(args: argparse.Namespace) -> int:
    from .lti.io import load
    from .reduction import reduce

    allowed = tuple(m for m, i in METHODS.items() if i.kind != "snapshot")
    args.method = registry.method(args.method, allowed, arg="--method")
    check_target(args.out, "--out")  # before the work, not after it
    balanced = METHODS[args.method].kind == "balanced"
    if args.solver != "auto" and not balanced:
        raise WingromError(
            f"--solver: method {args.method!r} has no Gramians to solve for; drop --solver "
            "or use a balanced method (bt, flbt, mflmr, ...)"
        )
    sys = load(args.model, sparse=True) if args.sparse else load(args.model)
    band = None
    if METHODS[args.method].banded:
        lo, hi = args.band_hz
        if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo < hi):
            raise WingromError(f"--band-hz: need 0 <= LO < HI in Hz, got {lo:g} {hi:g}")
        band = hz_to_rad((lo, hi))
    if Path(args.out).exists() and not args.force:  # never replace a file unasked
        raise WingromError(
            f"--out: {args.out} already exists; give another name or --force to replace it"
        )
    t0 = time.perf_counter()
    elim = args.elimination if args.elimination in METHODS[args.method].eliminations else None
    extra = {"solver": args.solver} if balanced else {}
    rom = reduce(sys, args.order, args.method, band, elimination=elim, **extra)
    dt = time.perf_counter() - t0
    written = rom.save(args.out)
    if not args.quiet:
        print(
            f"reduced {sys.n} -> {rom.n} states with {args.method}"
            f"{'' if elim is None else '/' + elim} in {dt:.3f} s; "
            f"stable={rom.is_stable()}{_unstable_note(rom)}; wrote {written}"
        )
    return 0


def _cmd_flutter(args: argparse.Namespace) -> int:
    from .aero import build_wing, flutter
    from .aero.rfa import with_lags

    cfg = _load_config(args)
    if not (np.isfinite(args.vmin) and args.vmin > 0):
        raise WingromError(f"--vmin: must be a speed > 0 m/s, got {args.vmin:g}")
    if not (np.isfinite(args.vmax) and args.vmax > args.vmin):
        raise WingromError(
            f"--vmax: must exceed --vmin ({args.vmin:g} m/s), got {args.vmax:g}; "
            "the sweep runs from --vmin up to --vmax"
        )
    if args.points is None:  # each p-k point iterates every mode: fewer, Brent does the rest
        args.points = 300 if args.method == "eig" else 60
    if args.points < 2:
        raise WingromError(f"--points: need at least 2 speeds, got {args.points}")
    zeta = cfg.zeta if args.zeta is None else args.zeta
    if not (np.isfinite(zeta) and 0 <= zeta < 1):
        raise WingromError(f"--zeta: must lie in [0, 1), got {zeta:g}")
    since = outdir.claim(args.out, force=args.force) if args.out else None
    wing = with_lags(build_wing(cfg.wing.wing, cfg.wing.n_sections), cfg.wing.lags)
    speeds = np.linspace(args.vmin, args.vmax, args.points)
    if not args.quiet:
        what = "eigenvalues" if args.method == "eig" else "p-k roots (exact Theodorsen)"
        _working(f"flutter: {what} at {args.points} airspeeds")
    try:
        res = flutter(
            wing,
            rho=cfg.rho,
            speeds=speeds,
            damping=cfg.models[0],
            zeta=zeta,
            method=args.method,
        )
    except UnstableSystemError as exc:
        raise UnstableSystemError(
            f"--vmin: the {wing.name} wing is already unstable at --vmin {args.vmin:g} m/s "
            f"(zeta = {zeta:g}), so the sweep cannot find where flutter starts; "
            "give a lower --vmin"
        ) from exc
    if res.speed is None:
        print(f"flutter: none between {args.vmin:g} and {args.vmax:g} m/s")
    else:
        print(f"{res.kind}: {res.speed:.2f} m/s at {res.frequency / (2 * np.pi):.2f} Hz")
    if res.divergence_speed is not None:
        print(f"divergence: {res.divergence_speed:.2f} m/s")
    if args.out:
        from .report.flutter import write_vg

        try:
            write_vg(
                res,
                Path(args.out),
                fmax=hz_to_rad(200.0),
                title=f"V-g and V-f diagram, {wing.name} wing, ζ = {zeta:g}, ρ = {cfg.rho:g} kg/m³",
            )
        finally:
            outdir.record(args.out, since)
        if not args.quiet:
            print(f"wrote {Path(args.out) / 'vg.png'}")
    return 0


def _unstable_note(rom: Any) -> str:
    """`` (N unstable poles kept exactly: ...)`` when the reduced model has any."""
    p = rom.poles()
    up = p[p.real >= 0]
    if not up.size:
        return ""
    shown = ", ".join(f"{z:.6g}" for z in sorted(up, key=lambda z: (z.real, z.imag))[:4])
    return f" ({up.size} unstable poles kept exactly: {shown}{', ...' if up.size > 4 else ''})"


def _cmd_info(args: argparse.Namespace) -> int:
    from .lti.io import load
    from .reduction import Balancer

    if args.hsv < 1:
        raise WingromError(f"--hsv: how many Hankel singular values to print, >= 1; got {args.hsv}")
    sys = load(args.model)
    print(f"{args.model}: {sys.n} states, {sys.ninputs} inputs, {sys.noutputs} outputs")
    from .lti.sparse import SparseStateSpace

    if isinstance(sys, SparseStateSpace):
        return _info_sparse(sys, args.hsv, args.quiet)
    if sys.n == 0:
        print("no states: a static gain D; nothing to balance")
        return 0
    p = sys.poles()
    print(f"stable: {sys.is_stable()} (max Re λ = {p.real.max():.4g})")
    f = np.abs(p) / (2 * np.pi)
    print(f"pole magnitudes: {f.min():.4g} Hz ... {f.max():.4g} Hz")
    if sys.is_stable() and sys.ninputs and sys.noutputs:
        _working(f"info: Gramian factors and Hankel singular values of {sys.n} states", args.quiet)
        bal = Balancer(sys, "bt")
        k = min(args.hsv, bal.hsv.size)
        print(f"numerically minimal order: {bal.nmin}")
        print(f"Hankel singular values (first {k}):")
        print("  " + " ".join(f"{s:.4e}" for s in bal.hsv[:k]))
    return 0


def _check_suppression_wing(cfg: Any, source: str) -> None:
    """The flap and the camera's marker nodes fit the configured wing, before any work."""
    scfg, wing = cfg.suppression, cfg.wing.wing
    try:
        n = scfg.flapped_wing(wing).n_nodes
    except WingromError as exc:
        raise ConfigError(
            f"{source}: [suppression] flap_sections ({wing} wing): {exc}",
            argument="[suppression] flap_sections",
        ) from None
    beyond = [k for k in scfg.marker_nodes if not 1 <= k <= n]
    if beyond:
        raise ConfigError(
            f"{source}: [suppression] marker_nodes: {beyond} lie outside the {wing} wing's "
            f"nodes 1..{n}",
            argument="[suppression] marker_nodes",
        )


def _info_sparse(sys: Any, hsv: int, quiet: bool = False) -> int:
    """``info`` of a large sparse model: the unstable search, then low-rank HSVs."""
    from .reduction import Balancer
    from .reduction.sparse_unstable import unstable_eigenvalues

    lam, _, _ = unstable_eigenvalues(sys)
    near = sys.poles_near(0.0, min(6, sys.n - 2)) if sys.n > 3 else np.zeros(0)
    if lam.size:
        print(f"stable: False (unstable eigenvalues found: {', '.join(f'{z:.6g}' for z in lam)})")
    else:
        print(
            "stable: no unstable eigenvalue found by the shift-invert search (sparse model; "
            "reduction certifies it)"
        )
    if near.size:
        print(f"eigenvalues nearest 0: {' '.join(f'{z:.4g}' for z in near)}")
    if not lam.size and sys.ninputs and sys.noutputs:
        _working(f"info: low-rank Gramian factors of {sys.n} states", quiet)
        bal = Balancer(sys, "bt")
        k = min(hsv, bal.hsv.size)
        print(f"numerically minimal order (low-rank): {bal.nmin}")
        print(f"Hankel singular values (first {k}):")
        print("  " + " ".join(f"{s:.4e}" for s in bal.hsv[:k]))
    return 0


def _cmd_suppress(args: argparse.Namespace) -> int:
    """Design the camera-fed flutter-suppression loop and write what checks it."""
    from .experiments import suppression, vision_loop
    from .report.suppression import write_suppression_report

    cfg = _load_config(args)
    _check_suppression_wing(cfg, _source(args))
    if args.vision:
        cfg = dataclasses.replace(
            cfg, suppression=dataclasses.replace(cfg.suppression, vision=True)
        )
    if args.export is not None:
        cfg = dataclasses.replace(
            cfg, suppression=dataclasses.replace(cfg.suppression, export=args.export)
        )
    export_dir = cfg.suppression.export
    flag = "--export" if args.export is not None else "[suppression] export"
    since = outdir.claim(args.out, force=args.force)
    since_export = outdir.claim(export_dir, force=args.force, flag=flag) if export_dir else None
    try:
        res = suppression.run(cfg, args.out)
        if cfg.suppression.vision:
            _working(
                f"suppress: the loop fed by tracked pixels, {cfg.vision.vision_duration:g} s x 3",
                args.quiet,
            )
            res = vision_loop.run_vision(cfg, res, args.out)
        write_suppression_report(res, args.out)
    finally:
        outdir.record(args.out, since)
        if since_export is not None:
            outdir.record(export_dir, since_export)
    s = res.summary
    if args.quiet:
        return 0
    print(
        f"open-loop flutter {s['open_loop_flutter_speed']:.2f} m/s, closed-loop "
        f"{s['closed_loop_flutter_speed'] or float('inf'):.2f} m/s; wrote {args.out}"
    )
    return 0


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wingrom")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown (not installed)"


def _cmd_calibrate(args: argparse.Namespace) -> int:
    """``wingrom calibrate``: camera intrinsics and lens distortion from checkerboard images.

    Writes the camera file ``--out`` (``[camera] width, height, K, dist, rms_px,
    images_used``) and, beside it, ``STEM_errors.png`` (and ``.svg``): the reprojection
    error of every board.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed ``calibrate`` arguments.

    Returns
    -------
    int
        Exit status 0.

    Raises
    ------
    WingromError
        For bad input (``main`` prints it as one line and exits with 2).

    Examples
    --------
    >>> main(["calibrate", "--images", "/no/such/dir", "--square-mm", "25", "--out", "c.toml"])
    2
    """
    from .files import write_text
    from .report.calibration import calibration_figure
    from .vision.calibration import calibrate, parse_board, read_images

    out = Path(args.out)
    fig_stem = f"{out.stem}_errors"
    targets = [out, out.with_name(f"{fig_stem}.png"), out.with_name(f"{fig_stem}.svg")]
    check_target(out, "--out")
    existing = [str(p) for p in targets if p.exists()]
    if existing and not args.force:
        raise WingromError(
            f"--out: {', '.join(existing)} already exist(s); give another name or --force to "
            "replace"
        )
    board = parse_board(args.board, "--board")
    if not np.isfinite(args.square_mm) or args.square_mm <= 0:
        raise WingromError(f"--square-mm: must be a positive length in mm, got {args.square_mm}")
    images = read_images(args.images, "--images")
    _working(f"finding the {args.board} board in {len(images)} images", args.quiet)
    cal = calibrate(images, board, args.square_mm / 1000.0, source=f"--images {args.images}")
    cam = cal.camera
    text = cam.to_toml(extra={"rms_px": cal.rms_px, "images_used": len(cal.used)})
    write_text(out, text, "--out")
    calibration_figure(cal, out.parent, fig_stem)
    if not args.quiet:
        K, d = cam.K, cam.dist
        print(
            f"calibrate: {len(cal.used)} of {len(images)} boards, RMS {cal.rms_px:.3f} px; "
            f"fx {K[0, 0]:.2f}, fy {K[1, 1]:.2f}, cx {K[0, 2]:.2f}, cy {K[1, 2]:.2f} px; "
            f"k1 {d[0]:.4f}, k2 {d[1]:.4f}, p1 {d[2]:.5f}, p2 {d[3]:.5f}, k3 {d[4]:.4f}"
        )
        if cal.failed:
            print(f"  board not found in: {', '.join(cal.failed)}")
        print(f"  {out}\n  {targets[1]}")
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line naming the option, exit status 2 (as every input error)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


QUIET_HELP = "no progress messages and no summary (errors still go to stderr)"
FORCE_HELP = "write into an --out folder that holds files wingrom did not write (kept)"
_TRACKER_NAMES = "{tracker names}"


class _TrackerHelp(argparse.HelpFormatter):
    """Writes the registered tracker names into the help when it is shown.

    The registry lives beside the trackers (it imports OpenCV): reading it only when
    help is printed keeps every other command's start-up free of it.
    """

    def _expand_help(self, action: argparse.Action) -> str:
        text = super()._expand_help(action)
        if _TRACKER_NAMES in text:
            from .vision.trackers import TRACKERS

            text = text.replace(_TRACKER_NAMES, " | ".join(TRACKERS))
        return text


def parser() -> argparse.ArgumentParser:
    """The argument parser of ``wingrom`` and its sub-commands.

    Returns
    -------
    argparse.ArgumentParser
        ``study``, ``envelope``, ``estimate``, ``track``, ``identify``, ``campaign``,
        ``reduce``, ``flutter``, ``suppress``, ``calibrate`` and ``info``; each sets ``func``.

    Examples
    --------
    >>> args = parser().parse_args(["reduce", "model.mat", "--order", "10", "--out", "rom.npz"])
    >>> args.method, args.band_hz, args.elimination
    ('mflmr', (0.0, 150.0), 'spa')
    """
    p = _Parser(
        prog="wingrom",
        description="Aeroelastic wing models, frequency-limited reduction and its validation.",
    )
    p.add_argument(
        "--version", action="version", version=f"wingrom {_version()}", help="print the version"
    )
    sub = p.add_subparsers(
        dest="command", required=True, help="the command (wingrom COMMAND --help: its flags)"
    )

    s = sub.add_parser("study", help="run the paper's comparison study and write the report")
    s.add_argument("--config", help="TOML file (see --print-config)")
    _add_wing_flag(s)
    s.add_argument("--out", default="out", help="output directory (default out/)")
    s.add_argument("--quick", action="store_true", help="fewer methods and orders, 30 s record")
    s.add_argument(
        "--print-config", action="store_true", help="print the default config (every section)"
    )
    s.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    s.add_argument("--force", action="store_true", help=FORCE_HELP)
    s.add_argument(
        "--scheduler",
        metavar="none|local|tcp://HOST:PORT",
        help="where the tasks run: in this process, a local Dask cluster (default: the "
        "config's [run] scheduler, local) or an existing Dask scheduler",
    )
    s.add_argument(
        "--resume",
        metavar="DIR",
        help="finish the interrupted run in DIR (its finished tasks are not recomputed)",
    )
    s.set_defaults(func=_cmd_study)

    v = sub.add_parser(
        "envelope", help="reduced-model order and error over airspeeds up to flutter"
    )
    v.add_argument("--config", help="TOML file (see wingrom study --print-config)")
    _add_wing_flag(v)
    v.add_argument("--out", default="out", help="output directory (default out/)")
    v.add_argument("--scheduler", metavar="none|local|tcp://HOST:PORT", help="as for study")
    v.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    v.add_argument("--force", action="store_true", help=FORCE_HELP)
    v.set_defaults(func=_cmd_envelope)

    e = sub.add_parser("estimate", help="camera tracking, reduced Kalman filter, flutter margin")
    e.add_argument("--config", help="TOML file (see wingrom study --print-config)")
    _add_wing_flag(e)
    e.add_argument("--out", default="out", help="output directory (default out/)")
    e.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    e.add_argument("--force", action="store_true", help=FORCE_HELP)
    e.set_defaults(func=_cmd_estimate)

    k = sub.add_parser(
        "track",
        help="track bright markers in a video, or the rendered wing",
        formatter_class=_TrackerHelp,
    )
    k.add_argument(
        "--video",
        help="video file (any OpenCV reads, FFV1 included), folder of numbered PNG/TIFF "
        "images (8 or 16 bits) or Photron .cih/.cihx (pip install 'wingrom[photron]')",
    )
    k.add_argument("--init", help="CSV marker,u,v: marker pixels in the first frame")
    k.add_argument("--tracker", default="centroid", help=_TRACKER_NAMES)
    k.add_argument(
        "--bits",
        type=int,
        help="depth of 16-bit samples, 9-16 (default: the recording's header, or the "
        "smallest of 10/12/14/16 bits holding the first frame)",
    )
    k.add_argument("--render", action="store_true", help="render and track the wing scenario")
    k.add_argument("--config", help="TOML file ([vision] section; see study --print-config)")
    _add_wing_flag(k)
    k.add_argument("--quick", action="store_true", help="with --render: a 1.5 s record")
    k.add_argument("--out", default="out", help="output directory (default out/)")
    k.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    k.add_argument("--force", action="store_true", help=FORCE_HELP)
    k.set_defaults(func=_cmd_track)

    d = sub.add_parser("identify", help="modal frequencies and damping from tracks.csv")
    d.add_argument("--tracks", required=True, help="tracks.csv of wingrom track")
    d.add_argument("--wing", required=True, help="wing file (TOML with [[marker]] tables)")
    d.add_argument("--camera", required=True, help="camera file (wingrom calibrate)")
    d.add_argument("--airspeed", type=float, required=True, help="airspeed of the run (m/s)")
    d.add_argument("--rho", type=float, default=1.225, help="air density (kg/m^3)")
    d.add_argument("--rate", type=float, default=None, help="frame rate (default the camera's)")
    d.add_argument("--out", default="out", help="output directory (default out/)")
    d.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    d.add_argument("--force", action="store_true", help=FORCE_HELP)
    d.set_defaults(func=_cmd_identify)

    c = sub.add_parser("campaign", help="runs at rising airspeed -> predicted flutter speed")
    c.add_argument("runs", help="runs.csv: run,airspeed,rho,video,init (paths relative to it)")
    c.add_argument("--wing", required=True, help="wing file (TOML with [[marker]] tables)")
    c.add_argument("--camera", required=True, help="camera file (wingrom calibrate)")
    c.add_argument("--out", default="out", help="output directory (default out/)")
    c.add_argument(
        "--scheduler", default="local", metavar="none|local|tcp://HOST:PORT", help="as for study"
    )
    c.add_argument("--resume", action="store_true", help="keep the finished runs in --out")
    c.add_argument(
        "--tracking",
        choices=("model", "free"),
        default="model",
        help="search windows at the wing model's prediction (default) or model-free",
    )
    c.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    c.add_argument("--force", action="store_true", help=FORCE_HELP)
    c.set_defaults(func=_cmd_campaign)

    r = sub.add_parser("reduce", help="reduce a model file (.npz / .mat / MatrixMarket folder)")
    r.add_argument("model", help="model file: .npz, .mat or a folder of MatrixMarket files")
    r.add_argument("--order", type=int, required=True, help="order of the reduced model")
    r.add_argument(
        "--method",
        default="mflmr",
        metavar="METHOD",
        help="one of " + ", ".join(m for m, i in METHODS.items() if i.kind != "snapshot"),
    )
    r.add_argument(
        "--band-hz",
        type=float,
        nargs=2,
        default=(0.0, 150.0),
        metavar=("LO", "HI"),
        help="frequency band of a band-limited method, in Hz (default 0 150)",
    )
    r.add_argument(
        "--elimination",
        default="spa",
        choices=list(ELIMINATIONS),
        help="how the discarded states go: truncate, or spa (singular perturbation: the "
        "steady-state gain kept); default spa",
    )
    r.add_argument(
        "--solver",
        default="auto",
        choices=list(SOLVERS),
        help="Gramians of a balanced method: auto (low-rank for a sparse model above 2000 "
        "states), dense, lowrank (ADI) or quadrature (docs/large.md)",
    )
    r.add_argument(
        "--sparse",
        action="store_true",
        help="read a .mat/.npz model as a sparse descriptor system (E not inverted); a "
        "folder of MatrixMarket files is always sparse",
    )
    r.add_argument("--out", required=True, help="output .npz or .mat")
    r.add_argument("--force", action="store_true", help="replace an existing --out file")
    r.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    r.set_defaults(func=_cmd_reduce)

    f = sub.add_parser("flutter", help="flutter and divergence speed of the configured wing")
    f.add_argument("--config", help="TOML file (see wingrom study --print-config)")
    _add_wing_flag(f)
    f.add_argument(
        "--vmin", type=float, default=2.0, help="lowest airspeed of the sweep, m/s (default 2)"
    )
    f.add_argument(
        "--vmax", type=float, default=150.0, help="highest airspeed of the sweep, m/s (default 150)"
    )
    f.add_argument(
        "--points", type=int, default=None, help="airspeeds swept (default 300; 60 with pk)"
    )
    f.add_argument(
        "--zeta", type=float, default=None, help="structural damping (default: the config's)"
    )
    f.add_argument(
        "--method",
        choices=("eig", "pk"),
        default="eig",
        help="eig: eigenvalues of the state-space model (its lag model); pk: p-k with "
        "Theodorsen's exact C(k) on every strip",
    )
    f.add_argument("--out", help="directory for the V-g figure")
    f.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    f.add_argument("--force", action="store_true", help=FORCE_HELP)
    f.set_defaults(func=_cmd_flutter)

    sp = sub.add_parser("suppress", help="camera-fed LQG flutter suppression with flaps")
    sp.add_argument(
        "--config",
        default=None,
        help="TOML file ([suppression], [vision]; see wingrom study --print-config)",
    )
    _add_wing_flag(sp)
    sp.add_argument("--out", default="suppression", help="output folder")
    sp.add_argument(
        "--vision",
        action="store_true",
        help="also run the loop fed by pixels tracked in rendered frames ([suppression] "
        "vision = true; renderer and tracker from the config's [vision] section)",
    )
    sp.add_argument(
        "--export",
        default=None,
        metavar="DIR",
        help="also write the controllers as C99 and .mat: the flutter controller in DIR, "
        "the scheduled one of each analysed airspeed in DIR/V_<m/s> ([suppression] export)",
    )
    sp.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    sp.add_argument("--force", action="store_true", help=FORCE_HELP)
    sp.set_defaults(func=_cmd_suppress)

    c = sub.add_parser(
        "calibrate", help="camera intrinsics and lens distortion from checkerboard images"
    )
    c.add_argument("--images", required=True, metavar="DIR", help="folder of board images")
    c.add_argument(
        "--board", default="9x6", metavar="COLSxROWS", help="inner corners (default 9x6)"
    )
    c.add_argument(
        "--square-mm", type=float, required=True, metavar="MM", help="side of a square (mm)"
    )
    c.add_argument("--out", required=True, metavar="FILE", help="camera file to write (TOML)")
    c.add_argument("--force", action="store_true", help="replace an existing --out file")
    c.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    c.set_defaults(func=_cmd_calibrate)

    i = sub.add_parser("info", help="sizes, stability and Hankel singular values of a model")
    i.add_argument("model", help="model file: .npz, .mat or a folder of MatrixMarket files")
    i.add_argument("--hsv", type=int, default=10, help="how many HSVs to print")
    i.add_argument(
        "--quiet", action="store_true", help="no progress messages (the description is printed)"
    )
    i.set_defaults(func=_cmd_info)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    ``wingrom study`` runs :func:`wingrom.experiments.comparison.run_study` and then
    :func:`wingrom.report.write_report`; ``wingrom estimate`` runs
    :func:`wingrom.experiments.estimation.run_estimation` and then
    :func:`wingrom.report.write_estimation_report`.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 after an input error (one line ``wingrom: error: ...`` on stderr),
        130 on Ctrl-C.

    Raises
    ------
    SystemExit
        From argparse, for unknown flags or ``--help``.

    Examples
    --------
    >>> main(["study", "--print-config"])
    # wingrom configuration; every key is optional (defaults shown).
    ...
    0
    >>> import tempfile, os
    >>> from wingrom.aero import Wing
    >>> with tempfile.TemporaryDirectory() as d:
    ...     model = os.path.join(d, "wing.npz")
    ...     _ = Wing.paper(n_sections=2).state_space(20.0).save(model)
    ...     main(["reduce", model, "--order", "4", "--out", os.path.join(d, "rom.npz")])
    reduced 28 -> 4 states with mflmr/spa in ... s; stable=True; wrote .../rom.npz
    0
    >>> main(["info", "no_such_file.mat"])  # the message goes to stderr
    2
    """
    args = parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except WingromError as exc:
        print(f"wingrom: error: {exc}", file=_sys.stderr)
        return 2
    except KeyboardInterrupt:  # pragma: no cover
        return 130


if __name__ == "__main__":  # pragma: no cover
    _sys.exit(main())
