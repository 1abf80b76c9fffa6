"""Build a synthetic flutter-test campaign with the renderer, run it, compare with the truth.

The wing file (``wing.toml``) is a uniform wing unlike the presets
(:mod:`wingrom.experiments.synthetic`); the "as built" wing that is filmed has its
stiffness and inertia off the file's by ``--stiffness`` and ``--inertia`` (the model
updating route is meant to find them). Runs at ``--fractions`` of the built wing's flutter
speed under random forces and moments, filmed through a camera with lens distortion
(:func:`wingrom.experiments.synthetic.lens_camera`, k1 = -0.15) at 640 x 480 with sensor
noise 1.5 grey levels, written as Motion-JPEG AVI with their INIT.csv. Checkerboard images
rendered through the same lens go to ``wingrom calibrate``; ``wingrom campaign`` runs on the
videos with that calibrated camera file (its pose found from the markers of the first frame),
and ``truth.json`` records the true camera, eigenvalues and flutter speed with the errors.

    python scripts/synthetic_campaign.py OUT [--duration 30] [--rate 200] [--seed 0]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from wingrom.aero import flutter
from wingrom.cli import main as wingrom
from wingrom.experiments import synthetic as syn
from wingrom.experiments.identify import model_modes
from wingrom.experiments.inputs import load_wing
from wingrom.files import write_text


def calibrate_lens(out: Path, cam, boards: int = 12, seed: int = 0) -> tuple[Path, dict]:
    """Render ``boards`` checkerboard images through ``cam``, run ``wingrom calibrate`` on them.

    Parameters
    ----------
    out : Path
        Folder; the images go to ``out/boards``, the camera file to ``out/camera.toml``.
    cam : Camera
        The true camera (intrinsics and lens).
    boards : int
        Number of images.
    seed : int
        Seed of the views and noise.

    Returns
    -------
    camera : Path
        The calibrated camera file.
    errors : dict
        fx, fy, cx, cy (%) and k1 (%) against ``cam``, and the reprojection RMS (px).

    Examples
    --------
    >>> callable(calibrate_lens)
    True
    """
    import tomllib

    (out / "boards").mkdir(parents=True, exist_ok=True)
    syn.write_board_images(out / "boards", cam, boards, seed=seed)
    path = out / "camera.toml"
    args = ["calibrate", "--images", str(out / "boards"), "--square-mm", "25"]
    if wingrom([*args, "--out", str(path), "--quiet", "--force"]):
        raise SystemExit("calibrate failed")
    c = tomllib.loads(path.read_text())["camera"]
    K, d = np.array(c["K"]), np.array(c["dist"])
    got = [K[0, 0], K[1, 1], K[0, 2], K[1, 2], d[0]]
    true = [cam.K[0, 0], cam.K[1, 1], cam.K[0, 2], cam.K[1, 2], cam.dist[0]]
    err = {
        f"{k}_error_pct": 100 * (g / t - 1)
        for k, g, t in zip(("fx", "fy", "cx", "cy", "k1"), got, true, strict=True)
    }
    return path, {**err, "rms_px": float(c["rms_px"]), "true_dist": cam.dist.tolist()}


def build(out: Path, duration: float, rate: float, fractions, stiffness, inertia, seed=0):
    """Write the wing file, the calibrated camera file, the rendered runs and ``runs.csv``.

    Parameters
    ----------
    out : Path
        Folder.
    duration, rate : float
        Record length (s) and frame rate.
    fractions : sequence of float
        Airspeeds as fractions of the built wing's flutter speed.
    stiffness, inertia : float
        Factors of the built wing against the wing file.
    seed : int
        First seed.

    Returns
    -------
    tuple
        Wing file, camera file, runs.csv and the truth (dict).

    Examples
    --------
    >>> callable(build)
    True
    """
    out.mkdir(parents=True, exist_ok=True)
    lens = syn.lens_camera(rate=rate)
    wing = write_text(out / "wing.toml", syn.wing_toml())
    cam, calibration = calibrate_lens(out, lens, seed=seed)
    wf = load_wing(wing)
    built = dataclasses.replace(
        wf, wing=dataclasses.replace(wf.wing, K=stiffness * wf.wing.K, M=inertia * wf.wing.M)
    )
    vf = flutter(built.wing, speeds=np.linspace(2, 150, 400), zeta=built.zeta).speed
    rows = ["run,airspeed,rho,video,init"]
    truth = {
        "flutter_speed": vf,
        "stiffness": stiffness,
        "inertia": inertia,
        "calibration": calibration,
        "runs": {},
    }
    t0 = time.perf_counter()
    for i, fr in enumerate(fractions):
        V = fr * vf
        name = f"run{i + 1}"
        disp = syn.simulate_markers(built, V, 1.225, duration, rate, seed=seed + i)
        video, init, _ = syn.render_run(out, name, built, disp, cam=lens, seed=seed + 100 + i)
        rows.append(f"{name},{V:.4f},1.225,{video.name},{init.name}")
        truth["runs"][name] = {
            "airspeed": V,
            "fraction": fr,
            "modes": model_modes(built, V, 1.225, 0.45 * rate),
        }
    truth["render_seconds"] = time.perf_counter() - t0
    runs = write_text(out / "runs.csv", "\n".join(rows) + "\n")
    return wing, cam, runs, truth


def compare(doc: dict, truth: dict) -> dict:
    """Per run: each true mode below 30 Hz against the nearest identified mode.

    The modes damped under 0.1 against SSI (``modes``) and the two-step method
    (``two_step``); the more damped ones against SSI (``heavily_damped``: absent, or
    whether the interval holds the truth).

    Parameters
    ----------
    doc : dict
        ``campaign.json``.
    truth : dict
        From :func:`build`.

    Returns
    -------
    dict
        Mode errors and the flutter routes' errors.

    Examples
    --------
    >>> callable(compare)
    True
    """
    rep = {"modes": [], "two_step": [], "heavily_damped": [], "flutter": {}}

    def _row(p: dict, m: dict, method: str) -> dict:
        ms = [x for x in p["modes"] if x["method"] == method]
        near = [x for x in ms if abs(x["frequency_hz"] / m["frequency_hz"] - 1) < 0.05]
        row = {"run": p["run"], "true_f": m["frequency_hz"], "true_z": m["damping"]}
        if near:
            x = min(near, key=lambda x: abs(x["frequency_hz"] - m["frequency_hz"]))
            lo, hi = x["damping_interval"]
            row.update(
                f=x["frequency_hz"],
                z=x["damping"],
                f_err_pct=100 * (x["frequency_hz"] / m["frequency_hz"] - 1),
                z_err=x["damping"] - m["damping"],
                inside=bool(lo <= m["damping"] <= hi),
            )
        return row

    for p in doc["points"]:
        for m in truth["runs"][p["run"]]["modes"]:
            if m["frequency_hz"] >= 30:
                continue
            if m["damping"] < 0.1:
                rep["modes"].append(_row(p, m, "ssi"))
                rep["two_step"].append(_row(p, m, "two_step"))
            else:  # to be reported as not identified, or with an interval that holds it
                rep["heavily_damped"].append(_row(p, m, "ssi"))
    vf = truth["flutter_speed"]
    for k, v in doc["flutter"]["by_method"].items():
        s = v.get("speed")
        rep["flutter"][k] = {
            "speed": s,
            "error_pct": None if s is None else 100 * (s / vf - 1),
            "interval": v.get("interval"),
            "note": v.get("note"),
            "contains_truth": None
            if s is None or None in v.get("interval", [None])
            else bool(v["interval"][0] <= vf <= v["interval"][1]),
        }
    mf = doc["model_flutter_speed"]
    rep["model_before_updating_error_pct"] = 100 * (mf / vf - 1)
    return rep


def cli() -> None:
    """Build, run and compare (command line).

    Examples
    --------
    >>> callable(cli)
    True
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--fractions", type=float, nargs="+", default=[0.45, 0.555, 0.66, 0.765, 0.87])
    ap.add_argument("--stiffness", type=float, default=1.06)
    ap.add_argument("--inertia", type=float, default=0.97)
    ap.add_argument("--scheduler", default="none")
    ap.add_argument("--seed", type=int, default=0, help="first seed of forces and noise")
    a = ap.parse_args()
    wing, cam, runs, truth = build(
        a.out / "data", a.duration, a.rate, a.fractions, a.stiffness, a.inertia, seed=a.seed
    )
    t0 = time.perf_counter()
    code = wingrom(
        [
            "campaign",
            str(runs),
            "--wing",
            str(wing),
            "--camera",
            str(cam),
            "--out",
            str(a.out / "campaign"),
            "--scheduler",
            a.scheduler,
            "--quiet",
            "--force",
        ]
    )
    truth["campaign_seconds"] = time.perf_counter() - t0
    if code:
        raise SystemExit(code)
    doc = json.loads((a.out / "campaign" / "campaign.json").read_text())
    truth["comparison"] = compare(doc, truth)
    write_text(a.out / "truth.json", json.dumps(truth, indent=2, default=float))
    print(json.dumps(truth["comparison"], indent=1, default=float))
    print(f"render {truth['render_seconds']:.1f} s, campaign {truth['campaign_seconds']:.1f} s")


if __name__ == "__main__":
    cli()
