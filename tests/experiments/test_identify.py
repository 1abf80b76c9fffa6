"""``wingrom identify`` through the command line, on pixel tracks of a simulated wing."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from wingrom.aero import flutter
from wingrom.cli import main
from wingrom.experiments import synthetic as syn
from wingrom.experiments.identify import model_modes
from wingrom.experiments.inputs import load_wing
from wingrom.files import write_text

DIST = np.array([-0.15, 0.02, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    wing, cam = syn.write_files(d, DIST)
    wf = load_wing(wing)
    vf = flutter(wf.wing, speeds=np.linspace(2, 100, 200), zeta=wf.zeta).speed
    V = 0.45 * vf
    disp = syn.simulate_markers(wf, V, 1.225, 30.0, 200.0, seed=3)
    px = syn.project(syn.camera(), DIST, wf.base()[None] + disp)
    px += 0.05 * np.random.default_rng(4).standard_normal(px.shape)
    tracks = write_text(d / "tracks.csv", syn.tracks_text(wf.names, px))
    return d, wing, cam, tracks, V, wf, px


def _args(run, out, **kw):
    _, wing, cam, tracks, V, *_ = run
    a = {"--tracks": tracks, "--wing": wing, "--camera": cam, "--airspeed": V, "--out": out}
    a.update(kw)
    return ["identify", *[str(x) for kv in a.items() for x in kv], "--quiet"]


def test_identify_finds_the_light_modes_within_two_percent(run, tmp_path):
    assert main(_args(run, tmp_path / "out")) == 0
    rows = list(csv.DictReader(open(tmp_path / "out" / "modes.csv")))
    assert {"stabilisation.png", "psd.png", "identify.json"} <= {
        p.name for p in (tmp_path / "out").iterdir()
    }
    ssi = [r for r in rows if r["method"] == "ssi"]
    truth = model_modes(run[5], run[4], 1.225, 30.0)
    light = [m for m in truth if m["damping"] < 0.1]
    assert light
    for m in light:
        near = [r for r in ssi if abs(float(r["frequency_hz"]) / m["frequency_hz"] - 1) < 0.02]
        assert near, (m, ssi)
        assert abs(float(near[0]["damping"]) - m["damping"]) < 0.015
    two = [r for r in rows if r["method"] == "two_step"]
    for m in light:  # the two-step method on the same tracks, its interval holding the truth
        near = [r for r in two if abs(float(r["frequency_hz"]) / m["frequency_hz"] - 1) < 0.02]
        assert near, (m, two)
        assert abs(float(near[0]["damping"]) - m["damping"]) < 0.015
        assert float(near[0]["damping_low"]) <= m["damping"] <= float(near[0]["damping_high"])


def test_tracks_with_markers_not_in_the_wing_file(run, tmp_path, capsys):
    px = run[6]
    bad = write_text(tmp_path / "t.csv", syn.tracks_text(["zz", *run[5].names[1:]], px[:400]))
    assert main(_args(run, tmp_path / "o", **{"--tracks": bad})) == 2
    err = capsys.readouterr().err
    assert err.startswith("wingrom: error: --tracks") and "'zz'" in err


def test_mostly_lost_markers(run, tmp_path, capsys):
    px = run[6][:800].copy()
    px[np.random.default_rng(0).random(px.shape[:2]) < 0.7] = np.nan
    bad = write_text(tmp_path / "t.csv", syn.tracks_text(run[5].names, px))
    assert main(_args(run, tmp_path / "o", **{"--tracks": bad})) == 2
    assert "tracked ok" in capsys.readouterr().err


@pytest.mark.parametrize("flag", ["--tracks", "--wing", "--camera"])
def test_missing_files(run, tmp_path, capsys, flag):
    assert main(_args(run, tmp_path / "o", **{flag: tmp_path / "none"})) == 2
    assert capsys.readouterr().err.startswith(f"wingrom: error: {flag}")
