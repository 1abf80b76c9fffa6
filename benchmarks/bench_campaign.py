"""End-to-end frames/s of ``wingrom campaign`` against decoding the same videos, one core.

A synthetic campaign (:mod:`wingrom.experiments.synthetic`: five runs at 0.45-0.87 of the
flutter speed, 640 x 480 Motion-JPEG at 200 frames/s, sensor noise 1.5 grey levels, filmed
through a lens with k1 = -0.15, the camera file from ``wingrom calibrate`` on 12 rendered
board images) is rendered once; then, in the same process and one thread (BLAS and OpenCV):

* ``decode`` - every frame of every video read and converted to grey, nothing else (the
  floor for a compressed file);
* ``campaign`` - ``wingrom campaign`` on the runs (scheduler ``none``): decode, track,
  identify (SSI and two-step), then the three flutter predictions; each video is decoded
  by a child process into shared memory beside the tracking
  (:func:`wingrom.vision.video.decode_ahead`), so the campaign may use a second core while
  it decodes (``decode_process`` in the JSON); ``*_cpu_seconds`` are this process's CPU
  time (the decoding child's is not counted);
* ``track_identify`` - the tracking (no decoding) plus identification time per run, from
  the campaign's own timings: ``track_identify_fps`` from the CPU time of the thread that
  tracks and identifies (one core's work, unaffected by the decoding child and other
  processes), ``track_identify_fps_wall`` from the elapsed time.

Writes benchmarks/results/campaign.json.

    python benchmarks/bench_campaign.py [--duration 30]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from provenance import meta
from synthetic_campaign import build, compare

from wingrom.cli import main as wingrom
from wingrom.files import write_text
from wingrom.vision import open_frames

OUT = Path(__file__).resolve().parent / "results" / "campaign.json"


def _main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=30.0)
    a = ap.parse_args()
    cv2.setNumThreads(1)
    with threadpool_limits(1), tempfile.TemporaryDirectory() as d:
        d = Path(d)
        fr = [0.45, 0.555, 0.66, 0.765, 0.87]
        wing, cam, runs, truth = build(d / "data", a.duration, 200.0, fr, 1.06, 0.97)
        videos = sorted((d / "data").glob("*.avi"))
        t0, c0 = time.perf_counter(), time.process_time()
        frames = 0
        for v in videos:
            for _ in open_frames(v):
                frames += 1
        t_decode, c_decode = time.perf_counter() - t0, time.process_time() - c0
        t0, c0 = time.perf_counter(), time.process_time()
        code = wingrom(
            [
                "campaign",
                str(runs),
                "--wing",
                str(wing),
                "--camera",
                str(cam),
                "--out",
                str(d / "out"),
                "--scheduler",
                "none",
                "--quiet",
            ]
        )
        t_campaign, c_campaign = time.perf_counter() - t0, time.process_time() - c0
        assert code == 0
        per = []
        for r in sorted((d / "out" / "runs").iterdir()):
            n = json.loads((r / "identify.json").read_text())
            per.append(n)
        doc = json.loads((d / "out" / "campaign.json").read_text())
    out = {
        "frames": frames,
        "runs": len(videos),
        "decode_seconds": t_decode,
        "decode_fps": frames / t_decode,
        "campaign_seconds": t_campaign,
        "campaign_fps": frames / t_campaign,
        "campaign_over_decode": t_campaign / t_decode,
        "decode_process": True,
        "decode_cpu_seconds": c_decode,
        "campaign_cpu_seconds": c_campaign,
        "load_average": os.getloadavg()[0],
        "flutter_speed": doc["flutter"]["speed"],
        "true_flutter_speed": truth["flutter_speed"],
        "calibration": truth["calibration"],
        "comparison": compare(doc, truth),
        **meta(__file__, " ".join(["python", *sys.argv])),
        "threads": 1,
    }
    ident = float(np.sum([n["seconds"] for n in per]))
    track = float(np.sum([n["track_seconds"] for n in per]))
    ident_cpu = float(np.sum([n["identify_cpu_seconds"] for n in per]))
    track_cpu = float(np.sum([n["track_cpu_seconds"] for n in per]))
    out.update(
        identify_seconds=ident,
        track_seconds=track,
        identify_cpu_seconds=ident_cpu,
        track_cpu_seconds=track_cpu,
        track_identify_fps=frames / (track_cpu + ident_cpu),
        track_identify_fps_wall=frames / (track + ident),
    )
    print(json.dumps(out, indent=2))
    write_text(OUT, json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    _main()
