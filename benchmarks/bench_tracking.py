"""Tracker frame rates on rendered frames of the wing's 26 markers, one thread.

Frames of the seed wing under Gaussian force excitation are rendered (noise 2 grey
levels) at 640 x 480 (the default camera's view scaled down) and at the camera's full
1280 x 1024, held in memory, and each tracker follows the 26 markers (24 px windows /
templates), each frame's search placed at the previous positions. Reported: frames/s per
tracker and resolution, ms per marker, and ``pipeline_fps`` - the centroid tracker plus
the Mahalanobis gate plus the reduced (14-state) steady-state Kalman filter update per
frame (:func:`wingrom.vision.aided.track`), which is what must keep up with the camera.
The reference measured in the same run is the centroid tracker; ratios are against it.
BLAS and OpenCV are pinned to one thread. Writes benchmarks/results/tracking.json.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import cv2
import numpy as np
from provenance import meta
from threadpoolctl import threadpool_limits

from wingrom import estimation as est
from wingrom.aero import build_wing, gust
from wingrom.experiments.tracking import KEEP, camera_filter_model
from wingrom.files import write_text
from wingrom.lti.simulate import simulate
from wingrom.study import config
from wingrom.vision import aided, trackers
from wingrom.vision.render import Appearance, Renderer, scaled_camera

OUT = Path(__file__).resolve().parent / "results" / "tracking.json"


FRAMES = {"centroid": 300, "kcf": 40, "mosse": 100, "csrt": 8}


def track_rate(name: str, frames: list[np.ndarray], truth: np.ndarray, repeats: int) -> dict:
    """Best-of-``repeats`` frames/s of ``name`` over ``frames`` (after frame 0)."""
    best, err = np.inf, None
    for _ in range(repeats):
        t = trackers.make_tracker(name, window=24)
        t.start(frames[0], truth[0])
        prev = truth[0].copy()
        e = []
        t0 = time.perf_counter()
        for k in range(1, len(frames)):
            pos, found = t.update(frames[k], prev)
            prev = np.where(found[:, None], pos, prev)
            e.append(np.linalg.norm(pos - truth[k], axis=1))
        best = min(best, time.perf_counter() - t0)
        err = np.array(e)
    fps = (len(frames) - 1) / best
    ok = np.isfinite(err)
    return {
        "fps": round(fps, 2),
        "ms_per_marker": round(1e3 / fps / truth.shape[1], 4),
        "rms_px": round(float(np.sqrt(np.mean(err[ok] ** 2))), 4),
        "lost_marker_frames": int((~ok).sum()),
        "frames": len(frames),
    }


def main() -> None:
    cv2.setNumThreads(1)
    cfg = config.StudyConfig()
    out: dict = {"opencv": cv2.__version__, "markers": 26, "window_px": 24}
    with threadpool_limits(limits=1):
        wing = build_wing(cfg.wing.wing, cfg.wing.n_sections)
        names, base = wing.markers()
        truth_sys = wing.state_space(
            cfg.airspeed, cfg.rho, zeta=cfg.zeta, inputs="forces", outputs=[*names, *KEEP]
        )
        sig = gust.wing_force_sigmas(wing.n_nodes, cfg.force_sigma, cfg.moment_sigma)
        N = max(FRAMES.values()) + 1
        _, u = gust.gaussian(
            truth_sys.ninputs, N / cfg.camera_rate_hz, cfg.camera_rate_hz, sig, seed=cfg.seed
        )
        y = simulate(truth_sys, u[:N], 1.0 / cfg.camera_rate_hz)
        disp = y[:N, :78].reshape(-1, 26, 3)
        cam_full = est.default_camera(wing, cfg.camera_rate_hz)
        for label, cam in (("640x480", scaled_camera(cam_full, 640, 480)), ("1280x1024", cam_full)):
            r = Renderer(cam, base, disp, Appearance(radius_m=cfg.marker_radius_mm / 1e3))
            t0 = time.perf_counter()
            frames = [r.frame(k) for k in range(N)]
            res = {
                "render_fps": round(N / (time.perf_counter() - t0), 1),
                "marker_radius_px": round(float(r.radius_px.mean()), 2),
            }
            for name, n in FRAMES.items():
                res[name] = track_rate(name, frames[:n], r.truth, 3 if name == "centroid" else 1)
                print(label, name, res[name], flush=True)
            ref = res["centroid"]["fps"]
            for name in FRAMES:
                res[name]["ratio_to_centroid"] = round(res[name]["fps"] / ref, 5)
            out[label] = res
            if label == "1280x1024":
                m = camera_filter_model(truth_sys, [cam], base, names, cfg, sig)
                best = np.inf
                for _ in range(3):
                    run = aided.track(
                        frames[: FRAMES["centroid"]],
                        trackers.make_tracker("centroid", 24),
                        aided.FilterPredictor(m.dmodel),
                        r.truth[0],
                    )
                    best = min(best, run.seconds)
                out["pipeline_fps"] = round((FRAMES["centroid"] - 1) / best, 1)
                out["pipeline_ratio_to_centroid"] = round(out["pipeline_fps"] / ref, 4)
                out["pipeline_filter_order"] = m.rom.n
    kcf = out["1280x1024"]["kcf"]["fps"]
    out["kcf_keeps_up_to_hz"] = kcf
    out["kcf_fraction_of_paper_130_hz"] = round(kcf / 130.0, 4)
    out["camera_fps"] = cfg.camera_rate_hz
    out.update(meta(__file__))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    write_text(OUT, json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
