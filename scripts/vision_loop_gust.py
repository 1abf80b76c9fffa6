"""How hard a gust the camera-fed loop takes: rest-linearised camera vs perspective EKF.

The controllers of ``wingrom suppress`` are designed on the camera linearised at the
undeformed markers. For each Dryden intensity this runs, on the same gust record (seed
0; the first 10 s and the whole 60 s), at 0.8 x (gust-alleviation design) and 1.1 x
(flutter design) the open-loop flutter speed, the loop fed by the markers' exact
perspective projections (no image, no tracker, no noise; as
``wingrom.experiments.vision_loop.projected_response``) with the design's linear LQG and with
its perspective EKF (``wingrom.suppression.ekf.PerspectiveController``), and prints the
largest tip heave and pixel offset of the linear-pixel loop, the largest departure of the
exact from the linearised pixels along the linear controller's exact loop, whether each
loop stayed bounded (within 1.5 x the linear-pixel loop's largest root bending over the
same record), and the EKF loop's flap deflection and rate over 60 s; then 60-s records at
1.1 x fed by pixels tracked in rendered frames (linear LQG at 0.1 m/s, EKF at 1 m/s), and
what the [vision] occlusion does to the EKF loop's 10-s record of
``wingrom suppress --vision`` at 1.1 x -> docs/suppression.md.

    python scripts/vision_loop_gust.py
"""

from __future__ import annotations

import numpy as np
from threadpoolctl import threadpool_limits

from wingrom.aero import gust
from wingrom.aero.flutter import flutter
from wingrom.errors import WingromError
from wingrom.estimation.camera import default_camera
from wingrom.experiments import suppression as S
from wingrom.experiments.tracking import appearance
from wingrom.experiments.vision_loop import path_occluder, vision_response
from wingrom.reduction.api import reduce
from wingrom.study.config import StudyConfig, SuppressionConfig
from wingrom.suppression import lqg
from wingrom.suppression.analysis import gust_response
from wingrom.suppression.ekf import PerspectiveController
from wingrom.suppression.plant import camera_plant

SIGMAS = (0.1, 0.2, 0.3, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0)


def _controllers(cfg, wing, cam, vf):
    band = cfg.band_rad()
    dt = 1.0 / cfg.frame_rate
    g = camera_plant(wing, cfg.design_factor * vf, cam, cfg.marker_nodes, zeta=cfg.zeta)
    npx = g.meta["n_pixels"]
    rom = reduce(g.select(outputs=list(g.output_names[:npx])), cfg.order, "mflmr", band=band)
    flut = lqg(
        rom, dt, effort_weight=cfg.effort_weight, noise_px=cfg.noise_px, recovery=cfg.recovery
    )
    # the gust-alleviation design of `wingrom suppress` itself
    allev = S._alleviation(cfg, S._Plants(cfg), cfg.alleviation_factor * vf)
    return flut, allev


def main() -> None:
    cfg = SuppressionConfig()
    wing = cfg.flapped_wing()
    cam = default_camera(wing, rate=cfg.frame_rate)
    with threadpool_limits(1):
        vf = flutter(wing, speeds=np.linspace(20, 120, 21), zeta=cfg.zeta).speed
        flut, allev = _controllers(cfg, wing, cam, vf)
        print(
            "| x flutter | sigma (m/s) | max tip heave (m) | max pixel offset (px) | "
            "max exact - linear pixels (px) | linear, 10 s | linear, 60 s | "
            "perspective EKF, 10 s | perspective EKF, 60 s | EKF 60 s: max abs(beta) (rad), "
            "max abs(beta') (rad/s) |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|")
        for factor, ctrl in ((cfg.alleviation_factor, allev), (1.1, flut)):
            V = factor * vf
            plant = camera_plant(wing, V, cam, cfg.marker_nodes, zeta=cfg.zeta)
            ekf = PerspectiveController.from_plant(ctrl, plant, cam)
            npx = plant.meta["n_pixels"]
            alive = {"linear": True, "ekf": True}
            for sigma in SIGMAS:
                row = [f"{factor:g}", f"{sigma:g}"]
                _, w60 = gust.dryden(V, 60.0, cfg.frame_rate, sigma=sigma, L=cfg.gust_length)
                n10 = int(10.0 * cfg.frame_rate)
                names = ["root_bending", "tip_heave", *plant.output_names[:npx]]
                lin10 = gust_response(plant, ctrl, w60[:n10, 0], names, noise_px=0.0)
                lin60 = gust_response(plant, ctrl, w60[:, 0], ["root_bending"], noise_px=0.0)
                px = np.stack([lin10[n] for n in plant.output_names[:npx]], axis=1)
                row += [f"{np.max(np.abs(lin10['tip_heave'])):.3f}", f"{np.max(np.abs(px)):.1f}"]
                dep, lim = "-", "-"
                for key, c in (("linear", ctrl), ("ekf", ekf)):
                    if not alive[key]:
                        row += ["(not run)", "(not run)"]
                        continue
                    r10, d = _exact_loop(plant, c, w60[:n10, 0], cam)
                    if key == "linear" and r10 is not None:
                        dep = f"{d:.2f}"
                    ok10 = _bounded(r10, lin10["root_bending"])
                    r60 = _exact_loop(plant, c, w60[:, 0], cam)[0] if ok10 else None
                    ok60 = ok10 and _bounded(r60, lin60["root_bending"])
                    row += [_word(ok10), _word(ok60) if ok10 else "-"]
                    if key == "ekf" and ok60:
                        lim = f"{np.max(np.abs(r60['flap_deflection'])):.4f}, "
                        lim += f"{np.max(np.abs(r60['flap_rate'])):.2f}"
                    alive[key] = ok10
                row.insert(4, dep)
                row.append(lim)
                print("| " + " | ".join(row) + " |", flush=True)

        # long records at 1.1 x fed by pixels tracked in rendered frames (default
        # [vision] scene): the linear LQG at 0.1 m/s, the perspective EKF at 1 m/s
        V = 1.1 * vf
        plant = camera_plant(wing, V, cam, cfg.marker_nodes, zeta=cfg.zeta)
        ekf = PerspectiveController.from_plant(flut, plant, cam)
        look = appearance(StudyConfig())
        for name, ctrl, sigma in (("linear", flut, 0.1), ("perspective EKF", ekf, 1.0)):
            _, w = gust.dryden(V, 60.0, cfg.frame_rate, sigma=sigma, L=cfg.gust_length)
            try:
                r, pix = vision_response(plant, ctrl, w[:, 0], cam, look)
            except WingromError as exc:
                print(f"60 s, 1.1 x, sigma {sigma:g}: tracked-pixel loop, {name}: {exc}")
                continue
            err = np.linalg.norm(pix.positions - pix.renderer.truth, axis=2)
            print(
                f"60 s, 1.1 x, sigma {sigma:g}: tracked-pixel loop, {name}:",
                _windows(r),
                f"max |beta| {np.max(np.abs(r['flap_deflection'])):.4f} rad,",
                f"max |beta'| {np.max(np.abs(r['flap_rate'])):.3f} rad/s,",
                f"marker-frames not ok {int((pix.statuses != 0).sum())},",
                f"tracking error RMS {np.sqrt(np.nanmean(err**2)):.4f} px",
                flush=True,
            )

        _occlusion_effect(plant, ekf, cam, V, cfg)


def _word(ok: bool) -> str:
    return "bounded" if ok else "**diverges**"


def _bounded(r, ref) -> bool:
    """Bounded: finite and within 1.5 x the linear-pixel loop's largest root bending."""
    if r is None:
        return False
    rb = r["root_bending"]
    return bool(np.all(np.isfinite(rb)) and np.max(np.abs(rb)) < 1.5 * np.max(np.abs(ref)))


def _occlusion_effect(plant, ctrl, cam, V, cfg) -> None:
    """The 10-s record of ``wingrom suppress --vision`` at 1.1 x with and without the
    [vision] occlusion (boxed over the markers' path, as ``run_vision`` does): how far
    the loop departs during and after the occlusion."""
    vc = StudyConfig()
    t, w = gust.dryden(
        V, vc.vision_duration, cfg.frame_rate, sigma=cfg.vision_gust_sigma, L=cfg.gust_length
    )
    kw = dict(gate_px=cfg.vision_gate_px)
    a, pa = vision_response(plant, ctrl, w[:, 0], cam, appearance(vc), **kw)
    occ = path_occluder(vc, pa.renderer.truth, plant.meta["marker_base"], 1.0 / cfg.frame_rate)
    b, pb = vision_response(plant, ctrl, w[:, 0], cam, appearance(vc, occ), **kw)
    hidden = ~pb.renderer.visible
    print(
        f"occlusion box {np.round(occ[0].box, 1).tolist()} px: marker-frames hidden "
        f"{int(hidden.sum())}, not ok {int((pb.statuses != 0).sum())}, ok while hidden "
        f"{int(((pb.statuses == 0) & hidden).sum())}"
    )
    t0, t1 = vc.occlusion_start, vc.occlusion_start + vc.occlusion_duration
    during, later = (t >= t0) & (t < t1), t >= t1 + 2.0
    for n in ("command", "root_bending", "flap_rate"):
        d = np.abs(a[n] - b[n])
        print(
            f"occlusion at 1.1 x, sigma {cfg.vision_gust_sigma:g}, {n}: max abs without "
            f"{np.max(np.abs(a[n][during])):.4g}, "
            f"with {np.max(np.abs(b[n][during])):.4g} during it; largest difference "
            f"{d[during | (t >= t1)].max():.4g}, from 2 s after it {d[later].max():.4g}"
        )


def _windows(r) -> str:
    """RMS root bending per 5-s window (N m), or 'diverged'."""
    if r is None:
        return "diverged"
    rms = np.sqrt(np.mean(r["root_bending"].reshape(12, -1) ** 2, axis=1))
    return f"RMS root bending per 5-s window {rms.min():.1f}-{rms.max():.1f} N m"


def _exact_loop(plant, ctrl, w, cam):
    """Responses of the exactly projected loop (None if it diverged) and the largest
    exact-minus-linearised pixel difference along its path (up to divergence)."""
    m, npx = plant.meta, plant.meta["n_pixels"]
    H, Dw = plant.C[:npx], plant.D[:npx, 1:]
    worst = [0.0]

    def exact(k, x, v, y_pred):
        d = (m["marker_C"] @ x + m["marker_D"] @ v).reshape(-1, 3)
        y = cam.project(m["marker_base"] + d).reshape(-1) - m["z0"]
        worst[0] = max(worst[0], float(np.max(np.abs(y - H @ x - Dw @ v[1:]))))
        return y

    names = ["root_bending", "flap_deflection", "flap_rate"]
    try:
        r = gust_response(plant, ctrl, w, names, measure=exact)
    except WingromError:  # a marker reached the camera's plane
        r = None
    return r, worst[0]


if __name__ == "__main__":
    main()
