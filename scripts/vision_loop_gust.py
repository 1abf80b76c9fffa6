"""How hard a gust the camera-fed loop takes before the perspective camera breaks it.

The controllers of ``wingrom suppress`` are designed on the camera linearised at the
undeformed markers. For each Dryden intensity this runs, on the same gust record (10 s,
seed 0), the loop fed by the linearised pixels (noise-free) and the loop fed by the
markers' exact perspective projections (no image, no tracker:
as ``wingrom.study.vision_loop.projected_response``), at 0.8 x (gust-alleviation design)
and 1.1 x (flutter design) the open-loop flutter speed, and prints the largest tip heave
of the linear loop, the largest departure of the exact from the linearised pixels along
the exact loop's path, and whether the exactly projected loop stayed bounded (within
1.5 x the linear loop's largest root bending); then 60-s records at 1.1 x: the
exact-projection loop at 0.1 and 0.2 m/s and the loop fed by pixels tracked in rendered
frames at 0.1 m/s; and what the [vision] occlusion does to the 10-s tracked-pixel
record of ``wingrom suppress --vision`` at 1.1 x -> docs/suppression.md.

    python scripts/vision_loop_gust.py
"""

from __future__ import annotations

import numpy as np
from threadpoolctl import threadpool_limits

from wingrom.aero import gust
from wingrom.aero.flutter import flutter
from wingrom.errors import WingromError
from wingrom.estimation.camera import default_camera
from wingrom.reduction.api import reduce
from wingrom.study.config import StudyConfig
from wingrom.study.tracking import appearance, occluder
from wingrom.study.vision_loop import vision_response
from wingrom.suppression import lqg
from wingrom.suppression.analysis import gust_response
from wingrom.suppression.plant import camera_plant
from wingrom.suppression.run import SuppressionConfig

SIGMAS = (0.1, 0.15, 0.2, 0.3, 0.5, 1.0)


def _controllers(cfg, wing, cam, vf):
    band = (0.0, 2 * np.pi * cfg.band_hz)
    dt = 1.0 / cfg.frame_rate
    g = camera_plant(wing, cfg.design_factor * vf, cam, cfg.marker_nodes, zeta=cfg.zeta)
    npx = g.meta["n_pixels"]
    rom = reduce(g.select(outputs=list(g.output_names[:npx])), cfg.order, "mflmr", band=band)
    flut = lqg(
        rom, dt, effort_weight=cfg.effort_weight, noise_px=cfg.noise_px, recovery=cfg.recovery
    )
    g = camera_plant(wing, cfg.alleviation_factor * vf, cam, cfg.marker_nodes, zeta=cfg.zeta)
    outs = [*g.output_names[:npx], "root_bending"]
    rom = reduce(g.select(outputs=outs), cfg.order, "mflmr", band=band)
    allev = lqg(
        rom,
        dt,
        state_weight=0.0,
        effort_weight=cfg.alleviation_effort_weight,
        performance_weight=cfg.alleviation_weight,
        n_measured=npx,
        noise_px=cfg.noise_px,
        recovery=cfg.alleviation_recovery,
    )
    return flut, allev


def main() -> None:
    cfg = SuppressionConfig()
    wing = cfg.wing()
    cam = default_camera(wing, rate=cfg.frame_rate)
    with threadpool_limits(1):
        vf = flutter(wing, speeds=np.linspace(20, 120, 21), zeta=cfg.zeta).speed
        flut, allev = _controllers(cfg, wing, cam, vf)
        print(
            "| x flutter | sigma (m/s) | max tip heave (m) | max pixel offset (px) | "
            "max exact - linear pixels (px) | exact-projection loop |"
        )
        print("|---|---|---|---|---|---|")
        for factor, ctrl in ((cfg.alleviation_factor, allev), (1.1, flut)):
            V = factor * vf
            plant = camera_plant(wing, V, cam, cfg.marker_nodes, zeta=cfg.zeta)
            npx = plant.meta["n_pixels"]
            for sigma in SIGMAS:
                _, w = gust.dryden(V, 10.0, cfg.frame_rate, sigma=sigma, L=cfg.gust_length)
                names = ["root_bending", "tip_heave", *plant.output_names[:npx]]
                lin = gust_response(plant, ctrl, w[:, 0], names, noise_px=0.0)
                px = np.stack([lin[n] for n in plant.output_names[:npx]], axis=1)
                rb, dep = _exact_loop(plant, ctrl, w[:, 0], cam)
                ok = rb is not None and np.max(np.abs(rb)) < 1.5 * np.max(
                    np.abs(lin["root_bending"])
                )
                print(
                    f"| {factor:g} | {sigma:g} | {np.max(np.abs(lin['tip_heave'])):.3f} | "
                    f"{np.max(np.abs(px)):.1f} | "
                    + (f"{dep:.2f} | bounded |" if ok else "- | diverges |")
                )

        # long records at 1.1 x: the exact-projection loop at 0.1 and 0.2 m/s, and the
        # loop fed by pixels tracked in rendered frames (default [vision] scene) at 0.1
        V = 1.1 * vf
        plant = camera_plant(wing, V, cam, cfg.marker_nodes, zeta=cfg.zeta)
        for sigma in (0.1, 0.2):
            _, w = gust.dryden(V, 60.0, cfg.frame_rate, sigma=sigma, L=cfg.gust_length)
            rb, _ = _exact_loop(plant, flut, w[:, 0], cam)
            print(f"60 s, 1.1 x, sigma {sigma:g}: exact-projection loop", _windows(rb))
            if sigma == 0.1:
                look = appearance(StudyConfig())
                r, pix = vision_response(plant, flut, w[:, 0], cam, look)
                print(
                    f"60 s, 1.1 x, sigma {sigma:g}: tracked-pixel loop",
                    _windows(r["root_bending"]),
                    f"max |beta| {np.max(np.abs(r['flap_deflection'])):.4f} rad,",
                    f"max |beta'| {np.max(np.abs(r['flap_rate'])):.3f} rad/s,",
                    f"marker-frames not ok {int((pix.statuses != 0).sum())}",
                )

        _occlusion_effect(plant, flut, cam, V, cfg)


def _occlusion_effect(plant, ctrl, cam, V, cfg) -> None:
    """The 10-s record of ``wingrom suppress --vision`` at 1.1 x with and without the
    [vision] occluder: how far the loop departs during and after the occlusion."""
    vc = StudyConfig()
    t, w = gust.dryden(
        V, vc.vision_duration, cfg.frame_rate, sigma=cfg.vision_gust_sigma, L=cfg.gust_length
    )
    kw = dict(gate_px=cfg.vision_gate_px)
    a, _ = vision_response(plant, ctrl, w[:, 0], cam, appearance(vc), **kw)
    occ = occluder(vc, cam, plant.meta["marker_base"])
    b, _ = vision_response(plant, ctrl, w[:, 0], cam, appearance(vc, occ), **kw)
    t0, t1 = vc.occlusion_start, vc.occlusion_start + vc.occlusion_duration
    during, later = (t >= t0) & (t < t1), t >= t1 + 2.0
    for n in ("command", "root_bending", "flap_rate"):
        d = np.abs(a[n] - b[n])
        print(
            f"occlusion at 1.1 x, {n}: max abs without {np.max(np.abs(a[n][during])):.4g}, "
            f"with {np.max(np.abs(b[n][during])):.4g} during it; largest difference "
            f"{d[during | (t >= t1)].max():.4g}, from 2 s after it {d[later].max():.4g}"
        )


def _windows(rb) -> str:
    """RMS root bending per 5-s window (N m), or 'diverged'."""
    if rb is None:
        return "diverged"
    rms = np.sqrt(np.mean(rb.reshape(12, -1) ** 2, axis=1))
    return f"RMS root bending per 5-s window {rms.min():.1f}-{rms.max():.1f} N m"


def _exact_loop(plant, ctrl, w, cam):
    """Root bending of the exactly projected loop (None if it diverged) and the largest
    exact-minus-linearised pixel difference along its path (up to divergence)."""
    m, npx = plant.meta, plant.meta["n_pixels"]
    H, Dw = plant.C[:npx], plant.D[:npx, 1:]
    worst = [0.0]

    def exact(k, x, v, y_pred):
        d = (m["marker_C"] @ x + m["marker_D"] @ v).reshape(-1, 3)
        y = cam.project(m["marker_base"] + d).reshape(-1) - m["z0"]
        worst[0] = max(worst[0], float(np.max(np.abs(y - H @ x - Dw @ v[1:]))))
        return y

    try:
        rb = gust_response(plant, ctrl, w, ["root_bending"], measure=exact)["root_bending"]
    except WingromError:  # a marker reached the camera's plane
        rb = None
    return rb, worst[0]


if __name__ == "__main__":
    main()
