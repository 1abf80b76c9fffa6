"""``wingrom suppress``: design, analyse and write what anyone needs to check the loop.

The settings are the ``[suppression]`` section of the config
(:class:`~wingrom.study.config.SuppressionConfig`).
"""

from __future__ import annotations

import dataclasses
import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import files as _files
from ..aero import gust
from ..aero.flutter import flutter
from ..errors import ConfigError, WingromError
from ..estimation.camera import default_camera
from ..metrics import rms
from ..reduction.api import reduce
from ..study.config import StudyConfig, SuppressionConfig
from ..suppression.analysis import (
    Margins,
    closed_loop,
    effort_floors,
    gust_response,
    instability_speed,
    margins,
    spectral_radius,
)
from ..suppression.design import (
    Controller,
    OutputWeight,
    frequency_weighted,
    lead,
    lqg,
    shaped_lqg,
)
from ..suppression.export import export, export_schedule, schedule_folder
from ..suppression.plant import camera_plant
from ..suppression.schedule import InterpolatedSchedule, interpolated_schedule

#: Airspeeds / open-loop flutter speed of the margins table (``envelope`` in the json).
ENVELOPE = (0.5, 0.8, 1.0, 1.1, 1.2)
#: Full-scale gradient distances (m) of the CS-25 1-cos gusts (the rule's 30-350 ft).
CS25_GRADIENTS = (9.144, 20.0, 40.0, 60.0, 80.0, 106.68)


@dataclass(frozen=True, eq=False)
class SuppressionResult:
    """What :func:`run` measured: the summary written to ``suppression.json`` and the data
    of the figures.

    Attributes
    ----------
    summary : dict
        JSON-ready numbers.
    controller : Controller
        The flutter-suppression controller (``controller.npz``).
    alleviation : Controller
        The gust-alleviation controller scheduled below the flutter speed.
    sweep : dict
        ``speeds``, open- and closed-loop discrete eigenvalues per speed.
    responses : dict
        Time histories (``t`` and the named signals) per case.
    margins : Margins
        At the design speed (with the loop frequency response).

    Examples
    --------
    >>> sorted(SuppressionResult.__dataclass_fields__)
    ['alleviation', 'controller', 'margins', 'responses', 'summary', 'sweep']
    """

    summary: dict[str, Any]
    controller: Controller
    alleviation: Controller
    sweep: dict[str, Any]
    responses: dict[str, dict[str, np.ndarray]]
    margins: Margins


def _scheduled(V: float, *, switch: float, below: Controller, above: Any) -> Controller:
    """Gust alleviation below ``switch``, flutter suppression at and above.

    ``switch`` is a stated margin below the open-loop flutter speed (``switch_factor``):
    the alleviation design is unstable on the plant close to flutter. ``above`` is the
    interpolated flutter schedule (a callable of the airspeed) or one controller.
    """
    if V < switch:
        return below
    return above(V) if callable(above) else above


def _export(folder: str, ctrl: Controller, schedule: dict[float, Controller]) -> dict[str, Any]:
    """C99 and ``.mat`` files of the flutter controller and of the schedule, with their npz."""
    root = Path(folder)
    export(ctrl, root, force=True, name="--export")
    written = export_schedule(schedule, root, force=True, name="--export")
    _files.write_with(root / "controller.npz", lambda fh: np.savez(fh, **ctrl.arrays()))
    for V, k in schedule.items():
        target = root / schedule_folder(V) / "controller.npz"
        arrays = k.arrays()
        _files.write_with(target, lambda fh, a=arrays: np.savez(fh, **a))
    return dict(
        folder=root.name,
        flutter=".",
        schedule={schedule_folder(V): V for V in written},
    )


def _envelope(
    plants: _Plants, scheduled: Any, vf: float, switch: float, dt: float
) -> list[dict[str, Any]]:
    """Margins at the flap input and closed-loop poles of the schedule across the envelope."""
    rows = []
    for f in ENVELOPE:
        V = round(f * vf, 6)
        k = scheduled(V)
        mg = margins(plants(V), k)
        z = _loop_eigs(plants(V), k, dt)
        z_ol = _loop_eigs(plants(V), None, dt)
        top = z[np.argsort(-np.abs(z))][: 2 * 4]
        s = np.log(top.astype(complex)) / dt
        rows.append(
            dict(
                factor=f,
                V=V,
                controller="alleviation" if V < switch else "flutter",
                gain_db=mg.gain_db,
                phase_deg=mg.phase_deg,
                disk=mg.disk,
                spectral_radius=float(np.max(np.abs(z))),
                open_loop_spectral_radius=float(np.max(np.abs(z_ol))),
                largest_poles=[
                    dict(
                        abs_z=float(abs(zi)),
                        hz=float(abs(si.imag) / (2 * np.pi)),
                        damping=float(-si.real / abs(si)) if abs(si) > 0 else 1.0,
                    )
                    for zi, si in zip(top, s, strict=True)
                    if si.imag >= 0
                ],
            )
        )
    return rows


def _cs25_gusts(
    cfg: SuppressionConfig, plants: _Plants, scheduled: Any, vf: float
) -> dict[str, Any]:
    """Peak flap deflection, rate and hinge moment under scaled CS-25.341 1-cos gusts."""
    act = plants.wing.flaps[0].actuator
    names = ["flap_deflection", "flap_rate", "flap_hinge_moment", "root_bending"]
    cases = []
    noise_only = []
    for f in cfg.gust_factors:
        V = round(f * vf, 6)
        k = scheduled(V)
        runs = []
        for H_full in CS25_GRADIENTS:
            H, U = cfg.cs25_gust(H_full, V, vf)
            _, w = gust.one_minus_cosine(V, H, 2 * H / V + 1.0, cfg.frame_rate, U_ds=U, start=0.05)
            runs.append((H_full, H, U, w[:, 0]))
        # the pixel noise alone, same seed, as long as the longest gust run: its noise
        # sequence is the prefix of each gust run's, so (the loop being linear) each peak
        # with noise is at most the noiseless gust's peak plus this one
        n_frames = max(w.size for *_, w in runs)
        r0 = gust_response(plants(V), k, np.zeros(n_frames), names, noise_px=cfg.noise_px)
        noise_only.append(
            dict(
                factor=f,
                V=V,
                max_deflection=float(np.max(np.abs(r0["flap_deflection"]))),
                max_rate=float(np.max(np.abs(r0["flap_rate"]))),
            )
        )
        floors = effort_floors(plants(V), [w for *_, w in runs], 1.0 / cfg.frame_rate, names[:2])
        for (H_full, H, U, w), floor in zip(runs, floors, strict=True):
            r = gust_response(plants(V), k, w, names, noise_px=cfg.noise_px)
            q = gust_response(plants(V), k, w, names[:2], noise_px=0.0)
            cases.append(
                dict(
                    factor=f,
                    V=V,
                    H_full=H_full,
                    H=H,
                    U_ds=U,
                    max_deflection=float(np.max(np.abs(r["flap_deflection"]))),
                    max_rate=float(np.max(np.abs(r["flap_rate"]))),
                    max_hinge_moment=float(np.max(np.abs(r["flap_hinge_moment"]))),
                    max_deflection_without_noise=float(np.max(np.abs(q["flap_deflection"]))),
                    max_rate_without_noise=float(np.max(np.abs(q["flap_rate"]))),
                    # what any stabilising controller needs (0 for a stable plant)
                    floor_deflection=floor["flap_deflection"],
                    floor_rate=floor["flap_rate"],
                    # the fastest change of the angle of attack the gust itself imposes,
                    # pi U_ds / (2 H): a flap cancelling it at the flapped strips moves
                    # c_l_alpha / c_l_beta times faster
                    gust_angle_rate=float(np.pi * U / (2 * H)),
                )
            )
    peak_d = max(c["max_deflection"] for c in cases)
    floor_d = max(c["floor_deflection"] for c in cases)
    floor_r = max(c["floor_rate"] for c in cases)
    peak_r = max(c["max_rate"] for c in cases)
    # the fraction of these gusts whose peaks stay within both limits, the noise scaled
    # with them (the loop is linear in gust and noise together)
    held = min(act.max_deflection / peak_d, act.max_rate / peak_r)
    # without the noise the peaks are exactly linear in the gust amplitude
    held_gust = min(
        act.max_deflection / max(c["max_deflection_without_noise"] for c in cases),
        act.max_rate / max(c["max_rate_without_noise"] for c in cases),
    )
    return dict(
        rule="CS-25.341(a): U_ds = U_ref (H/106.68 m)^(1/6), U_ref 17.07 m/s EAS at sea level",
        scaling=(
            f"H = {cfg.gust_scale:g} H_full (length scale); U_ds = U_ds,full f(V) V_C / "
            f"{cfg.gust_reference_speed:g} m/s (one velocity scale, the model's "
            f"V_C = {cfg.gust_cruise_factor:g} V_f standing for {cfg.gust_reference_speed:g} "
            f"m/s EAS); f = 1 up to V_C, 0.5 at V_D = {cfg.gust_dive_factor:g} V_f"
        ),
        V_C=cfg.gust_cruise_factor * vf,
        V_D=cfg.gust_dive_factor * vf,
        noise_px=cfg.noise_px,
        cases=cases,
        peak_deflection=peak_d,
        peak_rate=peak_r,
        peak_hinge_moment=max(c["max_hinge_moment"] for c in cases),
        peak_gust_angle_rate=max(c["gust_angle_rate"] for c in cases),
        limits=dict(max_deflection=act.max_deflection, max_rate=act.max_rate),
        within_limits=bool(peak_d <= act.max_deflection and peak_r <= act.max_rate),
        fraction_held=float(held),
        floor_peak_deflection=floor_d,
        floor_peak_rate=floor_r,
        # the largest fraction of these gusts ANY controller could keep within the limits
        # (null when the plant is stable at every gust speed: no floor)
        fraction_held_at_floor=min(
            (
                lim / fl
                for lim, fl in ((act.max_deflection, floor_d), (act.max_rate, floor_r))
                if fl > 0
            ),
            default=None,
        ),
        fraction_held_without_noise=float(held_gust),
        noise_only=noise_only,
    )


class _Plants:
    """FULL-order plants by airspeed, built once each."""

    def __init__(self, cfg: SuppressionConfig, wing: str = "paper") -> None:
        self.cfg = cfg
        self.wing = cfg.flapped_wing(wing)
        self.camera = default_camera(self.wing, rate=cfg.frame_rate)
        self._cache: dict[float, Any] = {}

    def __call__(self, V: float) -> Any:
        key = round(float(V), 9)
        if key not in self._cache:
            self._cache[key] = camera_plant(
                self.wing, V, self.camera, self.cfg.marker_nodes, zeta=self.cfg.zeta
            )
        return self._cache[key]


def _design(cfg: SuppressionConfig, plants: _Plants, V: float, order: int | None) -> Controller:
    """Flutter-suppression LQG at ``V`` from an MFLMR model (``order=None``: full order)."""
    g = plants(V)
    gp = _pixels(g)
    rom = gp if order is None else reduce(gp, order, "mflmr", band=cfg.band_rad())
    return lqg(
        rom,
        1.0 / cfg.frame_rate,
        effort_weight=cfg.effort_weight,
        noise_px=cfg.noise_px,
        recovery=cfg.recovery,
        max_order=gp.n,
    )


def _alleviation(cfg: SuppressionConfig, plants: _Plants, V: float) -> Controller:
    """Gust-alleviation LQG at ``V``: pixels measured, root bending regulated.

    Frequency-shaped: the root bending weighted through a low-pass (the slow response
    that dominates under turbulence), the flap command through a high-pass on top of
    its plain weight (a fast flap, which the short certification gusts would call for,
    is expensive).
    """
    g = plants(V)
    npx = g.meta["n_pixels"]
    gp = g.select(outputs=[*g.output_names[:npx], "root_bending"])
    rom = reduce(gp, cfg.order, "mflmr", band=cfg.band_rad())
    bending = OutputWeight(
        "root_bending",
        cfg.alleviation_weight,
        corner_hz=cfg.alleviation_corner_hz,
        order=cfg.alleviation_corner_order,
    )
    return shaped_lqg(
        frequency_weighted(rom, npx, [bending]),
        1.0 / cfg.frame_rate,
        highpass_weight=cfg.alleviation_highpass_weight,
        highpass_hz=cfg.alleviation_highpass_hz,
        highpass_order=cfg.alleviation_highpass_order,
        state_weight=0.0,
        effort_weight=cfg.alleviation_effort_weight,
        performance_weight=1.0,
        n_measured=npx,
        noise_px=cfg.noise_px,
        recovery=cfg.alleviation_recovery,
        max_order=gp.n,
    )


def _loop_eigs(plant: Any, ctrl: Controller | None, dt: float) -> np.ndarray:
    """Discrete eigenvalues of the open loop at the frame period ``dt``, or the closed loop."""
    if ctrl is None:
        from ..lti.simulate import discretize

        return np.linalg.eigvals(discretize(plant, dt)[0])
    return np.linalg.eigvals(closed_loop(plant, ctrl)[0])


def _pixels(g: Any) -> Any:
    return g.select(outputs=list(g.output_names[: g.meta["n_pixels"]]))


def _schedule_settings(cfg: SuppressionConfig) -> dict[str, list[Any]]:
    """The per-speed settings of the flutter schedule (a single setting repeated)."""
    nf = len(cfg.schedule_factors)
    leads = list(
        zip(cfg.schedule_lead_gain, cfg.schedule_lead_zero, cfg.schedule_lead_pole, strict=True)
    )
    return dict(
        recovery=list(cfg.schedule_recovery or (cfg.recovery,) * nf),
        effort=list(cfg.schedule_effort_weight or (cfg.effort_weight,) * nf),
        noise=list(cfg.schedule_noise_px or (cfg.noise_px,) * nf),
        lead=leads or [None] * nf,
    )


def _flutter_schedule(cfg: SuppressionConfig, plants: _Plants, vf: float) -> InterpolatedSchedule:
    """The flutter LQG/LTR at every ``schedule_factors`` speed in one basis, interpolated.

    Per speed: loop-transfer recovery, LQR flap weight, the Kalman predictor's design
    pixel noise and the lead on the command (all designs share one state layout, so
    their realisations interpolate).
    """
    n = plants(vf).n
    per = _schedule_settings(cfg)

    def design(rom: Any, recovery: float, effort: float, noise: float, filt: Any) -> Controller:
        k = lqg(
            rom,
            1.0 / cfg.frame_rate,
            effort_weight=effort,
            noise_px=noise,
            recovery=recovery,
            max_order=n,
        )
        return k if filt is None else lead(k, *filt)

    designs = [
        functools.partial(design, recovery=r, effort=e, noise=v, filt=f)
        for r, e, v, f in zip(
            per["recovery"], per["effort"], per["noise"], per["lead"], strict=True
        )
    ]
    speeds = np.round(np.asarray(cfg.schedule_factors, float) * vf, 6)
    return interpolated_schedule(
        lambda V: _pixels(plants(V)),
        speeds,
        cfg.schedule_reference * vf,
        cfg.schedule_order,
        cfg.band_rad(),
        designs,
    )


def _interpolated(
    cfg: SuppressionConfig, plants: _Plants, vf: float, sweep: np.ndarray
) -> tuple[InterpolatedSchedule, dict[str, Any]]:
    """The flutter design at every ``schedule_factors`` speed in one basis, interpolated."""
    per = _schedule_settings(cfg)
    sched = _flutter_schedule(cfg, plants, vf)
    speeds = sched.speeds
    inside = sweep[(sweep >= speeds[0]) & (sweep <= speeds[-1])]
    radius = [spectral_radius(plants(V), sched(V)) for V in inside]
    v_cl = instability_speed(lambda V: spectral_radius(plants(V), sched(V)), inside)
    mg = margins(plants(cfg.design_factor * vf), sched(cfg.design_factor * vf))
    mg12 = margins(plants(1.2 * vf), sched(1.2 * vf))
    V = 1.1 * vf
    _, w = gust.dryden(V, cfg.duration, cfg.frame_rate, sigma=cfg.gust_sigma, L=cfg.gust_length)
    names = ["root_bending", "flap_deflection", "flap_rate"]
    r = gust_response(plants(V), sched(V), w[:, 0], names, noise_px=cfg.noise_px)
    return sched, dict(
        order=cfg.schedule_order,
        recovery=per["recovery"],
        effort_weight=per["effort"],
        noise_px=per["noise"],
        lead=[None if f is None else list(f) for f in per["lead"]],
        basis_speed=cfg.schedule_reference * vf,
        design_speeds=[float(v) for v in speeds],
        sweep_speeds=[float(v) for v in inside],
        sweep_spectral_radius=radius,
        closed_loop_flutter_speed=v_cl,
        margins_at_design=dict(gain_db=mg.gain_db, phase_deg=mg.phase_deg, disk=mg.disk),
        margins_at_1p2=dict(gain_db=mg12.gain_db, phase_deg=mg12.phase_deg, disk=mg12.disk),
        dryden_1p1=dict(
            closed_rms_root_bending=rms(r["root_bending"]),
            max_deflection=float(np.max(np.abs(r["flap_deflection"]))),
            max_rate=float(np.max(np.abs(r["flap_rate"]))),
        ),
        files="controller_interpolated_<V>.npz",
    )


def _order_study(
    cfg: SuppressionConfig, plants: _Plants, vf: float, sweep: np.ndarray, w: np.ndarray
) -> list[dict[str, Any]]:
    rows = []
    for order in (*cfg.order_study, None):
        try:
            k = _design(cfg, plants, cfg.design_factor * vf, order)
        except WingromError as exc:
            rows.append(dict(order=order or "full", error=str(exc)))
            continue
        v_cl = instability_speed(lambda V, k=k: spectral_radius(plants(V), k), sweep)
        V = 1.1 * vf
        stable = spectral_radius(plants(V), k) < 1
        r = gust_response(plants(V), k, w, ["root_bending"], noise_px=cfg.noise_px)
        rows.append(
            dict(
                order=order or plants(V).n,
                closed_loop_flutter_speed=v_cl,
                rms_root_bending_1p1=rms(r["root_bending"]) if stable else None,
            )
        )
    return rows


def run(config: StudyConfig, out: str | Path) -> SuppressionResult:
    """Design, analyse the FULL loop over airspeed and write the files that check it.

    Writes ``controller.npz`` (the flutter-suppression controller), ``plant_<V>.npz``
    and ``controller_<V>.npz`` (the one scheduled at that airspeed) for each
    ``analysed_factors`` airspeed, and ``suppression.json``. The schedule applies the
    gust-alleviation design below ``switch_factor`` times the open-loop flutter speed and
    the flutter design from there on. With ``export`` set, the flutter controller and the
    scheduled one of each analysed airspeed are also written as C99 and ``.mat`` files
    (:func:`~wingrom.suppression.export.export_schedule`).

    Parameters
    ----------
    config : StudyConfig
        The settings; this experiment reads its ``[suppression]`` section.
    out : str or Path
        Output directory (created).

    Returns
    -------
    SuppressionResult
        The summary and the data of the figures.

    Raises
    ------
    ConfigError
        When the configured wing does not flutter below 120 m/s.

    Examples
    --------
    >>> import tempfile
    >>> from wingrom.study import StudyConfig
    >>> from wingrom.study.config import SuppressionConfig
    >>> quick = SuppressionConfig(order_study=(), schedule_order=0, duration=1.0)
    >>> with tempfile.TemporaryDirectory() as d:  # doctest: +SKIP
    ...     res = run(StudyConfig(suppression=quick), d)
    >>> res.summary["controller_order"]  # doctest: +SKIP
    12
    """
    cfg = config.suppression
    out = Path(out)
    plants = _Plants(cfg, config.wing.wing)
    wing = plants.wing
    dt = 1.0 / cfg.frame_rate
    vf = flutter(wing, speeds=np.linspace(20, 120, 21), zeta=cfg.zeta).speed
    if vf is None:
        raise ConfigError("--config: the wing does not flutter below 120 m/s; nothing to suppress")
    ctrl = _design(cfg, plants, cfg.design_factor * vf, cfg.order)
    allev = _alleviation(cfg, plants, cfg.alleviation_factor * vf)

    switch = cfg.switch_factor * vf
    # 0.975 and 0.99: the approach to flutter, where a schedule switched too late fails
    sweep = np.round(np.union1d(np.linspace(0.5, 1.5, 21), [0.975, 0.99]) * vf, 6)
    sched_i, interp = _interpolated(cfg, plants, vf, sweep) if cfg.schedule_order else (None, None)
    above: Any = ctrl
    if sched_i is not None and sched_i.speeds[0] <= switch:
        top = sched_i.speeds[-1]
        above = lambda V: sched_i(V) if V <= top else ctrl  # noqa: E731
    scheduled = functools.partial(_scheduled, switch=switch, below=allev, above=above)
    eig_ol = [_loop_eigs(plants(V), None, dt) for V in sweep]
    eig_cl = [_loop_eigs(plants(V), ctrl, dt) for V in sweep]
    radius = [float(np.max(np.abs(e))) for e in eig_cl]
    v_cl = instability_speed(lambda V: spectral_radius(plants(V), ctrl), sweep)
    sched_radius = [spectral_radius(plants(V), scheduled(V)) for V in sweep]
    mg = margins(plants(cfg.design_factor * vf), ctrl)
    mg_a = margins(plants(cfg.alleviation_factor * vf), allev)
    mg_12 = margins(plants(1.2 * vf), ctrl)
    act = wing.flaps[0].actuator
    names = ["root_bending", "tip_heave", "flap_deflection", "flap_rate"]
    responses: dict[str, dict[str, np.ndarray]] = {}
    dryden = {}
    for factor, k in ((cfg.alleviation_factor, allev), (1.1, ctrl)):
        V = factor * vf
        t, w = gust.dryden(V, cfg.duration, cfg.frame_rate, sigma=cfg.gust_sigma, L=cfg.gust_length)
        cl = gust_response(plants(V), k, w[:, 0], names, noise_px=cfg.noise_px)
        responses[f"dryden_{factor:g}_closed"] = dict(t=t, gust=w[:, 0], **cl)
        entry = dict(
            V=V,
            controller="alleviation" if k is allev else "flutter",
            closed_rms_root_bending=rms(cl["root_bending"]),
            max_deflection=float(np.max(np.abs(cl["flap_deflection"]))),
            max_rate=float(np.max(np.abs(cl["flap_rate"]))),
        )
        if factor < 1:
            ol = gust_response(plants(V), None, w[:, 0], names)
            responses[f"dryden_{factor:g}_open"] = dict(t=t, gust=w[:, 0], **ol)
            entry["open_rms_root_bending"] = rms(ol["root_bending"])
            entry["reduction"] = (
                1 - entry["closed_rms_root_bending"] / entry["open_rms_root_bending"]
            )
        dryden[f"{factor:g}"] = entry
    V11 = 1.1 * vf
    t1, w1 = gust.one_minus_cosine(V11, 5.0, 2.0, cfg.frame_rate, U_ds=1.0, start=0.2)
    one = gust_response(plants(V11), ctrl, w1[:, 0], names, noise_px=cfg.noise_px)
    responses["one_minus_cosine_1.1"] = dict(t=t1, gust=w1[:, 0], **one)
    _, wst = gust.dryden(V11, 5.0, cfg.frame_rate, sigma=cfg.gust_sigma, L=cfg.gust_length)
    study = _order_study(cfg, plants, vf, sweep, wst[:, 0])
    envelope = _envelope(plants, scheduled, vf, switch, dt)
    cs25 = _cs25_gusts(cfg, plants, scheduled, vf)
    analysed = sorted({round(float(f * vf), 3) for f in cfg.analysed_factors})
    out.mkdir(parents=True, exist_ok=True)
    _files.write_with(out / "controller.npz", lambda fh: np.savez(fh, **ctrl.arrays()))
    for V in analysed:
        G = plants(V)
        arrays = dict(
            A=G.A,
            B=G.B,
            C=G.C,
            D=G.D,
            V=np.array(V),
            input_names=np.array(G.input_names),
            output_names=np.array(G.output_names),
        )
        _files.write_with(out / f"plant_{V:g}.npz", lambda fh, a=arrays: np.savez(fh, **a))
        ka = scheduled(V).arrays()
        _files.write_with(out / f"controller_{V:g}.npz", lambda fh, a=ka: np.savez(fh, **a))
        if sched_i is not None and sched_i.speeds[0] <= V <= sched_i.speeds[-1]:
            ki = sched_i(V).arrays()
            name = f"controller_interpolated_{V:g}.npz"
            _files.write_with(out / name, lambda fh, a=ki: np.savez(fh, **a))
    summary = dict(
        feedback_sign=ctrl.feedback_sign,
        delay_frames=ctrl.delay_frames,
        dt=dt,
        controller_order=ctrl.n,
        controller_inputs=list(ctrl.input_names),
        controller_outputs=list(ctrl.output_names),
        design_speed=cfg.design_factor * vf,
        open_loop_flutter_speed=vf,
        closed_loop_flutter_speed=v_cl,
        speeds_analysed=analysed,
        sweep_speeds=[float(v) for v in sweep],
        sweep_spectral_radius=radius,
        scheduled_spectral_radius=sched_radius,
        scheduled_closed_loop_flutter_speed=instability_speed(
            lambda V: spectral_radius(plants(V), scheduled(V)), sweep
        ),
        envelope=envelope,
        cs25_gusts=cs25,
        hinge_moment=(
            "flap_hinge_moment output of the plant (aerodynamic, N m); peaks under the "
            "CS-25 gusts in cs25_gusts (the actuator model has no torque limit)"
        ),
        schedule=dict(
            switch_speed=switch,
            switch_factor=cfg.switch_factor,
            below_switch="alleviation (controller_<V>.npz)",
            at_and_above_switch=(
                "interpolated flutter schedule (controller_<V>.npz)"
                if above is not ctrl
                else "flutter (controller.npz)"
            ),
            alleviation_design_speed=cfg.alleviation_factor * vf,
            saved_spectral_radius={
                f"{V:g}": spectral_radius(plants(V), scheduled(V)) for V in analysed
            },
        ),
        margins_at_design=dict(gain_db=mg.gain_db, phase_deg=mg.phase_deg, disk=mg.disk),
        margins_at_1p2=dict(gain_db=mg_12.gain_db, phase_deg=mg_12.phase_deg, disk=mg_12.disk),
        margins_alleviation=dict(gain_db=mg_a.gain_db, phase_deg=mg_a.phase_deg, disk=mg_a.disk),
        dryden=dryden,
        one_minus_cosine_1p1=dict(
            max_deflection=float(np.max(np.abs(one["flap_deflection"]))),
            max_rate=float(np.max(np.abs(one["flap_rate"]))),
        ),
        limits=dict(max_deflection=act.max_deflection, max_rate=act.max_rate),
        order_study=study,
        interpolated_schedule=interp,
        config={f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg)},
    )
    if cfg.export:
        summary["export"] = _export(cfg.export, ctrl, {V: scheduled(V) for V in analysed})
    _files.write_text(out / "suppression.json", json.dumps(summary, indent=2, default=float))
    return SuppressionResult(
        summary,
        ctrl,
        allev,
        dict(speeds=sweep, open=eig_ol, closed=eig_cl, dt=dt),
        responses,
        mg,
    )
