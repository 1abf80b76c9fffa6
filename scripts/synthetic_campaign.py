"""Build a synthetic flutter-test campaign with the renderer, run it, compare with the truth.

The wing file (``wing.toml``) is a uniform wing unlike the presets
(:mod:`wingrom.experiments.synthetic`); the "as built" wing that is filmed has its
stiffness and inertia off the file's by ``--stiffness`` and ``--inertia`` (the model
updating route is meant to find them). Runs at ``--fractions`` of the built wing's flutter
speed under random forces and moments, rendered at 640 x 480 with sensor noise 1.5 grey
levels, written as Motion-JPEG AVI with their INIT.csv, then ``wingrom campaign`` runs on them and
``truth.json`` records the true eigenvalues and flutter speed with the errors.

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


def build(out: Path, duration: float, rate: float, fractions, stiffness, inertia, seed=0):
    """Write the wing and camera files, the rendered runs and ``runs.csv`` into ``out``.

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
    wing, cam = syn.write_files(out, np.zeros(5), rate)
    wf = load_wing(wing)
    built = dataclasses.replace(
        wf, wing=dataclasses.replace(wf.wing, K=stiffness * wf.wing.K, M=inertia * wf.wing.M)
    )
    vf = flutter(built.wing, speeds=np.linspace(2, 150, 400), zeta=built.zeta).speed
    rows = ["run,airspeed,rho,video,init"]
    truth = {"flutter_speed": vf, "stiffness": stiffness, "inertia": inertia, "runs": {}}
    t0 = time.perf_counter()
    for i, fr in enumerate(fractions):
        V = fr * vf
        name = f"run{i + 1}"
        disp = syn.simulate_markers(built, V, 1.225, duration, rate, seed=seed + i)
        video, init, _ = syn.render_run(
            out, name, built, disp, cam=syn.camera(rate=rate), seed=seed + 100 + i
        )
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
