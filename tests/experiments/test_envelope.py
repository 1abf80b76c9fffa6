"""The envelope sweep: the order it reports is the smallest that meets the tolerance,
checked on a dense frequency grid, and the flutter boundary is where the damping of the
full model's least-damped mode changes sign."""

from __future__ import annotations

import math

import numpy as np

from wingrom import cli, reduction
from wingrom.aero import build_wing
from wingrom.experiments import envelope
from wingrom.study import StudyConfig

CFG = StudyConfig(
    n_sections=3,
    envelope_points=3,
    envelope_rhos=(1.225,),
    envelope_max_order=24,
    envelope_order=6,
    scheduler="none",
)


def _grid(band) -> np.ndarray:
    return np.linspace(band[0], band[1], 20001)


def _grid_error(G, rom, band) -> float:
    """Band error of ``rom`` relative to the full response ``G`` on :func:`_grid`."""
    w = _grid(band)
    num = np.linalg.norm(G - rom.freqresp(w), axis=(0, 1)).max()  # one output: 2-norm
    return num / np.linalg.norm(G, axis=(0, 1)).max()


def test_order_needed_is_the_smallest_meeting_the_tolerance(tmp_path):
    res = envelope.run_envelope(CFG, tmp_path, progress=False)
    b = res.flutter[1.225]
    wing = build_wing(CFG.wing.wing, CFG.wing.n_sections)
    # the flutter speed: the least damping ratio of the full model changes sign there
    for V, sign in ((0.99 * b.speed, 1), (1.01 * b.speed, -1)):
        lam = wing.state_space(V, 1.225, zeta=CFG.zeta).poles()
        osc = lam[np.abs(lam.imag) > 1e-9]
        assert sign * np.min(-osc.real / np.abs(osc)) > 0
    speeds = [r["airspeed"] for r in res.rows]
    assert math.isclose(speeds[-1], 0.95 * b.speed) and speeds == sorted(speeds)
    band = CFG.band_rad()
    for row in res.rows:
        r = int(row["order_needed"])
        sys = wing.state_space(row["airspeed"], 1.225, zeta=CFG.zeta, inputs=CFG.inputs)
        bal = reduction.Balancer(sys, "mflmr", band)
        G = sys.freqresp(_grid(band))  # the full model's response, once per airspeed
        got = _grid_error(G, bal.reduce(r, elimination="spa"), band)
        # a dense grid agrees with the level-set norms (rtol 1e-6 each, numerator and
        # denominator) and the grid misses no peak by more than a few per cent
        assert got <= row["error_at_order_needed"] * (1 + 1e-5)
        assert row["error_at_order_needed"] <= min(got * 1.05, CFG.envelope_tolerance)
        if r > 1:
            below = _grid_error(G, bal.reduce(r - 1, elimination="spa"), band)
            assert below > CFG.envelope_tolerance * 0.95
    assert (tmp_path / "envelope.csv").read_text().count("\n") == 1 + len(res.rows)


def test_cli_envelope_writes_its_section(tmp_path, capsys):
    toml = tmp_path / "e.toml"
    toml.write_text(
        "[wing]\nn_sections = 3\n[envelope]\nenvelope_points = 2\nenvelope_rhos = [0.9]\n"
        'envelope_max_order = 16\n[run]\nscheduler = "none"\n'
    )
    dest = tmp_path / "out"  # tmp_path holds the user's e.toml, so --out must be another folder
    assert cli.main(["envelope", "--config", str(toml), "--out", str(dest)]) == 0
    out = capsys.readouterr().out
    assert "rho 0.9: flutter" in out
    md = (dest / "envelope.md").read_text()
    assert "## Flight envelope" in md and (dest / "envelope.png").stat().st_size > 10_000
