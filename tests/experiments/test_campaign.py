"""``wingrom campaign`` through the command line on a short rendered campaign."""

from __future__ import annotations

import json

import numpy as np
import pytest

from wingrom.aero import flutter
from wingrom.cli import main
from wingrom.experiments import synthetic as syn
from wingrom.experiments.campaign import predict
from wingrom.experiments.inputs import load_wing
from wingrom.files import write_text

RATE = 200.0


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    """Three runs of 8 s at 0.45, 0.66 and 0.87 of the flutter speed, rendered through a
    distorting lens, and the camera file ``wingrom calibrate`` makes of six board images."""
    d = tmp_path_factory.mktemp("campaign")
    lens = syn.lens_camera(rate=RATE)
    wing = write_text(d / "wing.toml", syn.wing_toml())
    (d / "boards").mkdir()
    syn.write_board_images(d / "boards", lens, 6)
    cam = d / "camera.toml"
    args = ["calibrate", "--images", str(d / "boards"), "--square-mm", "25", "--out", str(cam)]
    assert main([*args, "--quiet"]) == 0
    wf = load_wing(wing)
    vf = flutter(wf.wing, speeds=np.linspace(2, 100, 300), zeta=wf.zeta).speed
    rows = ["run,airspeed,rho,video,init"]
    for i, fr in enumerate((0.45, 0.66, 0.87)):
        disp = syn.simulate_markers(wf, fr * vf, 1.225, 8.0, RATE, seed=i)
        video, init, _ = syn.render_run(d, f"r{i}", wf, disp, cam=lens, seed=10 + i)
        rows.append(f"r{i},{fr * vf:.4f},1.225,{video.name},{init.name}")
    runs = write_text(d / "runs.csv", "\n".join(rows) + "\n")
    return d, wing, cam, runs, vf, rows


def _cmd(c, out, runs=None):
    _, wing, cam, r, *_ = c
    return [
        "campaign",
        str(runs or r),
        "--wing",
        str(wing),
        "--camera",
        str(cam),
        "--out",
        str(out),
        "--scheduler",
        "none",
        "--quiet",
    ]


def test_campaign_writes_the_schema_and_resumes(campaign, tmp_path):
    out = tmp_path / "out"
    assert main(_cmd(campaign, out)) == 0
    doc = json.loads((out / "campaign.json").read_text())
    assert set(doc) == {"flutter", "model_flutter_speed", "camera", "points"}
    assert set(doc["flutter"]) == {"speed", "interval", "method", "by_method"}
    assert set(doc["flutter"]["by_method"]) == {"damping_fit", "flutter_margin", "model_updated"}
    assert len(doc["points"]) == 3
    p = doc["points"][0]
    assert set(p) == {"run", "airspeed", "rho", "frames", "tracking", "modes"}
    assert p["frames"] == 1600 and p["tracking"]["ok_fraction"] > 0.95
    # the model is the truth here: its flutter speed is the sweep's
    assert abs(doc["model_flutter_speed"] / campaign[4] - 1) < 1e-3
    assert (out / "report.html").is_file() and (out / "report.md").is_file()
    # the default: the wing model's prediction placed the search windows
    run0 = json.loads((out / "runs" / "r0" / "identify.json").read_text())
    assert run0["tracking_predictor"] == "model"
    assert not (out / ".wingrom-run").exists()
    # a finished run is not redone: the recorded numbers are reused on resume
    from wingrom.experiments.campaign import settings_text
    from wingrom.study.ledger import Ledger

    _, wing, cam, runs, *_ = campaign
    led = Ledger(out, settings_text(runs, wing, cam))
    led.record(
        "run.r0",
        {**json.loads((out / "runs" / "r0" / "identify.json").read_text()), "frames": 1234},
        {},
    )
    assert main([*_cmd(campaign, out), "--resume"]) == 0
    doc2 = json.loads((out / "campaign.json").read_text())
    assert doc2["points"][0]["frames"] == 1234


def test_missing_video(campaign, tmp_path, capsys):
    rows = list(campaign[5])
    rows[2] = rows[2].replace("r1.avi", "nothere.avi")
    runs = write_text(campaign[0] / "runs_missing.csv", "\n".join(rows) + "\n")
    assert main(_cmd(campaign, tmp_path / "o", runs)) == 2
    err = capsys.readouterr().err
    assert err.startswith("wingrom: error: runs.csv") and "nothere.avi" in err


def test_airspeeds_not_increasing(campaign, tmp_path, capsys):
    rows = list(campaign[5])
    rows[1], rows[2] = rows[2], rows[1]
    runs = write_text(campaign[0] / "runs_order.csv", "\n".join(rows) + "\n")
    assert main(_cmd(campaign, tmp_path / "o", runs)) == 2
    assert "do not increase" in capsys.readouterr().err


def test_fewer_than_three_runs(campaign, tmp_path, capsys):
    runs = write_text(campaign[0] / "runs_two.csv", "\n".join(campaign[5][:3]) + "\n")
    assert main(_cmd(campaign, tmp_path / "o", runs)) == 2
    assert "at least three" in capsys.readouterr().err


def test_init_markers_not_in_the_wing(campaign, tmp_path, capsys):
    d = campaign[0]
    (d / "bad_init.csv").write_text("marker,u,v\nzz,10,10\n")
    rows = list(campaign[5])
    rows[1] = rows[1].replace("r0_init.csv", "bad_init.csv")
    runs = write_text(d / "runs_init.csv", "\n".join(rows) + "\n")
    assert main(_cmd(campaign, tmp_path / "o", runs)) == 2
    err = capsys.readouterr().err
    assert "init" in err and "'zz'" in err


def test_init_with_too_few_markers_for_the_pose(campaign, tmp_path, capsys):
    d = campaign[0]
    lines = (d / "r0_init.csv").read_text().splitlines()
    (d / "three_init.csv").write_text("\n".join(lines[:4]) + "\n")
    rows = list(campaign[5])
    rows[1] = rows[1].replace("r0_init.csv", "three_init.csv")
    runs = write_text(d / "runs_three.csv", "\n".join(rows) + "\n")
    assert main(_cmd(campaign, tmp_path / "o", runs)) == 2
    err = capsys.readouterr().err
    assert err.startswith("wingrom: error: runs.csv init three_init.csv (run r0)")
    assert "at least 4 markers" in err


def test_prediction_needs_three_points():
    wf = load_wing(syn.write_files(__import__("tempfile").mkdtemp(), np.zeros(5))[0])
    with pytest.raises(Exception, match="at least three"):
        predict(wf, [{"airspeed": 10.0, "rho": 1.2, "modes": []}] * 2)


def test_model_updating_recovers_known_factors_and_flutter_speed(tmp_path):
    """Exact eigenvalues of a wing 6 % stiffer and 3 % lighter: the fit finds it."""
    import dataclasses

    from wingrom.experiments.campaign import _model_modes, update_model

    wf = load_wing(syn.write_files(tmp_path, np.zeros(5))[0])
    built = dataclasses.replace(wf.wing, K=1.06 * wf.wing.K, M=0.97 * wf.wing.M)
    v_true = flutter(built, speeds=np.linspace(2, 100, 300), zeta=wf.zeta).speed
    v_file = flutter(wf.wing, speeds=np.linspace(2, 100, 300), zeta=wf.zeta).speed
    data = []
    for fr in (0.45, 0.66, 0.87):
        f, z = _model_modes(wf, fr * v_true, 1.225, 1.06, 0.97, wf.zeta)
        keep = (f < 80) & (z < 0.2)
        modes = [
            {"frequency_hz": a, "damping": b, "damping_low": b - 0.002, "damping_high": b + 0.002}
            for a, b in zip(f[keep], z[keep], strict=True)
        ]
        data.append((fr * v_true, 1.225, modes))
    res = update_model(wf, data, v_file)
    fac = res["factors"]
    assert abs(fac["stiffness"] / fac["inertia"] / (1.06 / 0.97) - 1) < 1e-3
    assert abs(res["speed"] / v_true - 1) < 0.01
    assert res["interval"][0] <= v_true <= res["interval"][1]
    assert abs(v_file / v_true - 1) > 0.02  # the file's model alone is off


def _occluded_run(tmp_path, dist):
    """A 1.5 s run through a lens with distortion; the tip's leading-edge marker hidden 0.1 s."""
    import dataclasses

    from wingrom.vision.render import Appearance, Occluder, Renderer

    wf = load_wing(syn.write_files(tmp_path, np.zeros(5), RATE)[0])
    vf = flutter(wf.wing, speeds=np.linspace(2, 100, 300), zeta=wf.zeta).speed
    V = 0.8 * vf
    disp = syn.simulate_markers(wf, V, 1.225, 1.5, RATE, seed=3)
    cam = dataclasses.replace(syn.camera(rate=RATE), dist=np.asarray(dist, float))
    tip = wf.names.index("le3")
    first = Renderer(cam, wf.base(), disp[:1], Appearance(radius_m=0.008), seed=1).truth[0]
    u, v = first[tip]
    occ = Occluder(0.5, 20 / RATE, (u - 10, v - 18, u + 10, v + 22), level=40.0)
    look = Appearance(radius_m=0.008, noise=1.5, occluders=(occ,))
    r = Renderer(cam, wf.base(), disp, look, seed=2)
    return wf, cam, V, r, tip


def test_model_aided_tracking_follows_a_hidden_marker_through_the_distorted_lens(tmp_path):
    """The wing model's prediction places the windows: the renderer's truth is the reference."""
    from wingrom import estimation as est
    from wingrom.experiments.campaign import model_predictor
    from wingrom.vision import RandomWalkPredictor, make_tracker, track

    wf, cam, V, r, tip = _occluded_run(tmp_path, [-0.15, 0.02, 0.0, 0.0, 0.0])
    truth, visible = r.truth, r.visible
    hidden = np.flatnonzero(~visible[:, tip])
    assert hidden.size >= 18 and visible[:, [i for i in range(truth.shape[1]) if i != tip]].all()
    k_back = hidden[-1] + 1
    # what the campaign does: the pose from the INIT pixels, the model through that camera
    unposed = est.Camera(cam.K, np.eye(3), np.zeros(3), cam.width, cam.height, RATE, cam.dist)
    posed, _ = est.pose_from_markers(unposed, wf.base(), truth[0])
    pred = model_predictor(wf, posed, wf.names, V, 1.225)
    res = track(r.frames(), make_tracker("centroid"), pred, truth[0])
    st = res.status
    assert (st[hidden, tip] == 2).all()  # hidden: lost, never guessed
    assert (st[k_back + 2 :, tip] == 0).all()  # back within 2 frames of reappearing
    ok = st == 0
    err = np.linalg.norm(res.positions - truth[: st.shape[0]], axis=2)
    assert err[ok].max() < 0.5  # every ok sample on its own marker (no swap)
    # the model carried the hidden marker: its windows stayed on it
    model_miss = np.linalg.norm(res.predicted[hidden, tip] - truth[hidden, tip], axis=1)
    motion = np.linalg.norm(truth[hidden, tip] - truth[hidden[0] - 1, tip], axis=1)
    assert model_miss.max() < 3.0 and model_miss.max() < 0.5 * motion.max()
    # the model-free random walk stays where the marker was lost
    free = track(r.frames(), make_tracker("centroid"), RandomWalkPredictor(truth[0]), truth[0])
    free_miss = np.linalg.norm(free.predicted[hidden, tip] - truth[hidden, tip], axis=1)
    assert free_miss.max() > 2 * model_miss.max()


def test_a_campaign_resumes_only_with_the_same_tracking(campaign):
    from wingrom.experiments.campaign import settings_text

    _, wing, cam, runs, *_ = campaign
    model = settings_text(runs, wing, cam)
    assert settings_text(runs, wing, cam, "model") == model
    assert settings_text(runs, wing, cam, "free") != model


@pytest.mark.parametrize(
    ("flag", "edit", "says"),
    [
        ("--wing", ("y = 1.2", "y = 1.5"), "outside the span"),
        ("--wing", ("chord_fraction = 0.95", "chord_fraction = 1.2"), "outside the chord"),
        ("--wing", ("GJ = 100.0\n", ""), "GJ: missing"),
        ("--camera", ("width = 640", "width = 800"), "image size 800 x 480 differs"),
        ("--camera", ("images_used = ", "images = "), "images: unknown key"),
    ],
)
def test_bad_wing_and_camera_files_are_one_line_errors(
    campaign, tmp_path, capsys, flag, edit, says
):
    _, wing, cam, *_ = campaign
    src = wing if flag == "--wing" else cam
    text = src.read_text()
    assert edit[0] in text
    bad = write_text(tmp_path / src.name, text.replace(edit[0], edit[1]))
    args = _cmd(campaign, tmp_path / "o")
    args[args.index(flag) + 1] = str(bad)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"wingrom: error: {flag} ") and says in err and str(bad) in err
    assert err.count("\n") == 1


RHO, VF = 1.225, 40.0


def _binary(V):
    """Two modes whose characteristic polynomial makes the margin exactly quadratic in q.

    ``s^4 + A3 s^3 + A2(q) s^2 + A1 s + A0(q)`` with ``A3, A1`` fixed, ``A2`` falling
    linearly with the dynamic pressure ``q`` (the frequencies coalesce) and ``A0``
    quadratic in ``q``: the Zimmerman-Weissenburger margin ``A2 A1/A3 - (A1/A3)^2 - A0``
    is a quadratic in ``q``, zero at ``q_f = rho VF^2 / 2`` (Routh: a pair on the axis).
    """
    w1, w2, z1, z2 = 2 * np.pi * 4.0, 2 * np.pi * 10.0, 0.02, 0.03
    A3 = 2 * (z1 * w1 + z2 * w2)
    A1 = 2 * w1 * w2 * (z1 * w2 + z2 * w1)
    r = A1 / A3
    A2_0 = w1**2 + w2**2 + 4 * z1 * z2 * w1 * w2
    A0_0 = w1**2 * w2**2
    qf = 0.5 * RHO * VF**2
    F0 = A2_0 * r - r**2 - A0_0
    b = 0.3 * (w2**2 - w1**2) / qf
    e = (F0 - b * r * qf) / qf**2  # F(q) = F0 - b r q - e q^2, F(qf) = 0
    modes = []
    for v in np.atleast_1d(V):
        q = 0.5 * RHO * v**2
        lam = np.roots([1.0, A3, A2_0 - b * q, A1, A0_0 + e * q**2])
        lam = np.sort_complex(lam[lam.imag > 0])
        assert lam.size == 2  # two oscillating modes
        ms = []
        for x in lam:
            w, z = abs(x), -x.real / abs(x)
            ms.append(
                {
                    "frequency_hz": w / (2 * np.pi),
                    "damping": z,
                    "damping_low": z - 2e-4,
                    "damping_high": z + 2e-4,
                }
            )
        modes.append(min(ms, key=lambda m: m["damping"]))  # critical first
        modes.append(max(ms, key=lambda m: m["damping"]))
    return modes[0::2], modes[1::2]


def test_the_binary_systems_margin_is_zero_at_its_flutter_speed():
    from wingrom.estimation import flutter_margin

    crit, part = _binary([VF * 0.999, VF * 1.001])
    lam = [
        [
            complex(-m["damping"], np.sqrt(1 - m["damping"] ** 2)) * 2 * np.pi * m["frequency_hz"]
            for m in (c, p)
        ]
        for c, p in zip(crit, part, strict=True)
    ]
    assert flutter_margin(*lam[0]) > 0 and crit[0]["damping"] > 0
    assert crit[1]["damping"] < 0


def test_margin_route_holds_the_closed_form_flutter_speed():
    from wingrom.experiments.campaign import margin_route

    V = VF * np.array([0.45, 0.555, 0.66, 0.765, 0.87])
    crit, part = _binary(V)
    r = margin_route(V, crit, part, RHO, np.random.default_rng(0))
    assert abs(r["forms"]["q^2"] / VF - 1) < 1e-6  # the exact form
    lo, hi = r["interval"]
    assert lo <= VF <= hi and lo <= r["speed"] <= hi
    assert "rule" in r and r["runs_used"] == 5


def test_damping_route_holds_the_truth_or_refuses():
    from wingrom.experiments.campaign import damping_route

    V = VF * np.array([0.45, 0.555, 0.66, 0.765, 0.87])
    crit, _ = _binary(V)
    r = damping_route(V, crit, np.random.default_rng(0))
    if r["speed"] is None:
        assert r["note"]
    else:
        assert r["interval"][0] <= VF <= r["interval"][1]


def test_routes_refuse_far_extrapolation_and_a_missing_partner():
    from wingrom.experiments.campaign import EXTRAPOLATION_LIMIT, damping_route, margin_route

    low = VF * np.array([0.2, 0.25, 0.3, 0.35])  # the truth beyond the limit
    crit, part = _binary(low)
    for r in (
        damping_route(low, crit, np.random.default_rng(0)),
        margin_route(low, crit, part, RHO, np.random.default_rng(0)),
    ):
        assert VF > EXTRAPOLATION_LIMIT * low.max()
        assert r["speed"] is None and r["interval"] == [None, None] and r["note"]
    V = VF * np.array([0.45, 0.555, 0.66, 0.765, 0.87])
    crit, part = _binary(V)
    gone = [*part[:-1], None]  # the partner not seen in the highest-airspeed run
    r = margin_route(V, crit, gone, RHO, np.random.default_rng(0))
    assert r["speed"] is None and "highest-airspeed run" in r["note"]
    r = margin_route(V, crit, [None, None, None, part[3], part[4]], RHO, np.random.default_rng(0))
    assert r["speed"] is None and "fewer than 3 runs" in r["note"]
