"""Calibration accuracy against the camera the boards were rendered through.

For 5, 12 and 20 boards and five draws each: boards rendered through a 640 x 480 camera
(fx 560, fy 558, cx 322, cy 236 px; dist -0.15, 0.05, 5e-4, -3e-4, 0) with 1.5 grey
levels of noise, then :func:`wingrom.vision.calibration.calibrate`. Prints the errors of
fx, fy, cx, cy (%), k1 (%) and the RMS reprojection error of every draw, and the worst
per board count, and writes them to benchmarks/results/calibration.json (with the commit,
date and command of the run).

Run: ``python scripts/calibration_accuracy.py``
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from wingrom.estimation import Camera
from wingrom.files import write_text
from wingrom.vision.calibration import board_poses, calibrate, render_board

BOARD, SQUARE = (9, 6), 0.025
K = np.array([[560.0, 0.0, 322.0], [0.0, 558.0, 236.0], [0.0, 0.0, 1.0]])
DIST = np.array([-0.15, 0.05, 5e-4, -3e-4, 0.0])
ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "calibration.json"
COLUMNS = ("fx_pct", "fy_pct", "cx_pct", "cy_pct", "k1_pct")


def _errors(n: int, seed: int) -> tuple[np.ndarray, float]:
    """Relative errors (%) of fx, fy, cx, cy, k1 and the RMS (px) of one draw."""
    lens = Camera(K, np.eye(3), np.zeros(3), 640, 480, dist=DIST)
    views = board_poses(lens, BOARD, SQUARE, n, seed=seed)
    images = [
        (f"b{k}", render_board(v, BOARD, SQUARE, seed=1000 * seed + k)) for k, v in enumerate(views)
    ]
    cal = calibrate(images, BOARD, SQUARE)
    c = cal.camera
    got = np.array([c.K[0, 0], c.K[1, 1], c.K[0, 2], c.K[1, 2], c.dist[0]])
    true = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2], DIST[0]])
    return 100 * (got / true - 1), cal.rms_px


def _main() -> None:
    print("| boards | seed | fx % | fy % | cx % | cy % | k1 % | RMS px |")
    print("|---|---|---|---|---|---|---|---|")
    worst = {}
    record: dict = {}
    for n in (5, 12, 20):
        rows = []
        draws = []
        for seed in range(5):
            e, rms = _errors(n, seed)
            rows.append(np.abs(e))
            draws.append({**dict(zip(COLUMNS, map(float, e), strict=True)), "rms_px": rms})
            cells = " | ".join(f"{x:+.3f}" for x in e[:4]) + f" | {e[4]:+.2f}"
            print(f"| {n} | {seed} | {cells} | {rms:.4f} |")
        worst[n] = np.max(rows, axis=0)
        rms_all = [d["rms_px"] for d in draws]
        record[str(n)] = {
            "draws": draws,
            "worst_abs": dict(zip(COLUMNS, map(float, worst[n]), strict=True)),
            "rms_px_min": min(rms_all),
            "rms_px_max": max(rms_all),
        }
    print()
    print("| boards | worst fx % | fy % | cx % | cy % | k1 % |")
    print("|---|---|---|---|---|---|")
    for n, w in worst.items():
        print(f"| {n} | " + " | ".join(f"{x:.3f}" for x in w[:4]) + f" | {w[4]:.2f} |")
    git = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=False
    )
    meta = {
        "commit": git.stdout.strip() or "unknown",
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", "scripts/calibration_accuracy.py", *sys.argv[1:]]),
        "cores": os.cpu_count(),
    }
    write_text(OUT, json.dumps({**meta, "boards": record}, indent=2) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    _main()
