"""`wingrom suppress --vision --export` end to end (short gusts, no order study): files and their
contract, every saved controller/plant pair closed from the files alone, the exported C compiled."""

import dataclasses
import json

import numpy as np
import pytest
import scipy.linalg as sla
from ccompile import build, needs_cc

from wingrom.cli import main
from wingrom.study import config


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("suppress")
    cfg = tmp / "s.toml"
    cfg.write_text(
        "[suppression]\nduration = 1.0\norder_study = []\n"
        "[vision]\nvision_duration = 0.4\nocclusion_start = 0.1\nocclusion_duration = 0.05\n"
    )
    out, export = tmp / "out", tmp / "c"
    argv = ["suppress", "--vision", "--config", str(cfg), "--out", str(out)]
    assert main([*argv, "--export", str(export)]) == 0
    return out, export, json.loads((out / "suppression.json").read_text())


def _loop(plant, k):
    """The closed loop's discrete state matrix from the saved arrays alone.

    ZOH plant at the controller's ``dt``; the map ``u_k = s (C xc_k + D y_k)``,
    ``xc_{k+1} = A xc_k + B y_k`` (``D = 0`` and ``delay_frames = 1``: the command of
    frame k uses the frames before it).
    """
    assert int(k["delay_frames"]) == 1 and not np.any(k["D"])
    outs, ins = list(p_str(plant["output_names"])), list(p_str(plant["input_names"]))
    rows = [outs.index(name) for name in p_str(k["input_names"])]
    cols = [ins.index(name) for name in p_str(k["output_names"])]
    A, Bu, Cy = plant["A"], plant["B"][:, cols], plant["C"][rows]
    n, m = A.shape[0], len(cols)
    M = sla.expm(np.block([[A, Bu], [np.zeros((m, n + m))]]) * float(k["dt"]))
    Ad, Bd = M[:n, :n], M[:n, n:]
    s = int(k["feedback_sign"])
    return np.block([[Ad, s * Bd @ k["C"]], [k["B"] @ Cy, k["A"]]]), Ad


def p_str(a):
    return [str(v) for v in np.asarray(a).ravel()]


def test_suppress_writes_a_checkable_loop(run):
    out, _, s = run
    # the settings it ran with: the [suppression] section, key for key
    keys = {f.name for f in dataclasses.fields(config.SuppressionConfig)}
    assert set(s["config"]) == keys and s["config"]["duration"] == 1.0
    vf = s["open_loop_flutter_speed"]
    assert s["feedback_sign"] == 1 and s["delay_frames"] == 1
    assert max(s["speeds_analysed"]) >= 1.2 * vf
    assert s["closed_loop_flutter_speed"] >= 1.2 * vf
    # rebuild the loop from the files alone: controller.npz and plant_<V>.npz at 1.2 x
    V = min(s["speeds_analysed"], key=lambda v: abs(v - 1.2 * vf))
    Acl, _ = _loop(np.load(out / f"plant_{V:g}.npz"), np.load(out / "controller.npz"))
    assert np.max(np.abs(np.linalg.eigvals(Acl))) < 1
    assert (out / "suppression.html").is_file() and (out / "suppression_root_locus.png").is_file()
    # the interpolated schedule: stable over the whole sweep, its controllers written
    it = s["interpolated_schedule"]
    assert it["closed_loop_flutter_speed"] is None and max(it["sweep_spectral_radius"]) < 1
    # each design speed's predictor noise, as set
    assert it["noise_px"] == list(config.SuppressionConfig().schedule_noise_px)
    assert (out / f"controller_interpolated_{V:g}.npz").is_file()
    # --vision: the loop fed by tracked pixels, beside the ideal-pixel one
    v = s["vision"]
    assert set(v["cases"]) == {"0.8", "1.1", "1.1_occluded"}
    for e in v["cases"].values():
        assert e["bounded"] and e["within_limits"]
        assert e["tracking"]["rms_px"] < 0.1
    assert v["cases"]["1.1_occluded"]["occlusion"]["markers_hidden"] == 2
    assert (out / "suppression_vision.png").is_file()
    assert "tracked pixels" in (out / "suppression.html").read_text()


def test_every_saved_controller_is_stable_on_its_plant(run):
    out, _, s = run
    vf = s["open_loop_flutter_speed"]
    speeds = s["speeds_analysed"]
    # the approach to flutter is saved, and the switch lies a stated margin below it
    assert any(0.95 * vf < V < vf for V in speeds)
    assert s["schedule"]["switch_speed"] <= 0.95 * vf
    # the scheduled design is stable over the whole sweep (up to 1.5 x the flutter speed)
    assert s["scheduled_closed_loop_flutter_speed"] is None
    assert max(s["scheduled_spectral_radius"]) < 1
    assert [r["factor"] for r in s["envelope"]] == [0.5, 0.8, 1.0, 1.1, 1.2]
    assert any(V < s["schedule"]["switch_speed"] for V in speeds)
    for V in speeds:
        Acl, Ad = _loop(np.load(out / f"plant_{V:g}.npz"), np.load(out / f"controller_{V:g}.npz"))
        radius = np.max(np.abs(np.linalg.eigvals(Acl)))
        assert radius < 1, (V, radius, np.max(np.abs(np.linalg.eigvals(Ad))))


def _control_margins(plant, k):
    """Gain (dB) and phase (deg) margins of the saved loop by python-control alone.

    The loop broken at the flap command, ``L = -s K P`` (``u = s K y``; python-control's
    margins are those of negative feedback), the frequency response by python-control's
    state-space evaluation, the margins by ``stability_margins`` on that response.
    """
    import control

    outs, ins = p_str(plant["output_names"]), p_str(plant["input_names"])
    rows = [outs.index(name) for name in p_str(k["input_names"])]
    cols = [ins.index(name) for name in p_str(k["output_names"])]
    dt = float(k["dt"])
    G = control.c2d(
        control.ss(plant["A"], plant["B"][:, cols], plant["C"][rows], 0), dt, method="zoh"
    )
    K = control.ss(k["A"], k["B"], k["C"], k["D"], dt)
    L = -int(k["feedback_sign"]) * control.series(G, K)
    w = np.logspace(-1, np.log10(0.999 * np.pi / dt), 4000)
    resp = control.frequency_response(L, w)
    gm, pm, *_ = control.stability_margins(control.frd(resp.complex.ravel(), w), returnall=True)
    gains = [abs(20 * np.log10(g)) for g in np.atleast_1d(gm) if np.isfinite(g) and g > 0]
    phases = [abs(p) for p in np.atleast_1d(pm) if np.isfinite(p)]
    return min(gains, default=np.inf), min(phases, default=np.inf)


def test_envelope_margins_hold_by_an_independent_computation(run):
    """>= 6 dB and >= 45 deg at 0.5, 0.8, 1.0, 1.1, 1.2 x, from the saved files alone."""
    out, _, s = run
    vf = s["open_loop_flutter_speed"]
    for row in s["envelope"]:
        V = min(s["speeds_analysed"], key=lambda v, f=row["factor"]: abs(v - f * vf))
        assert abs(V - row["factor"] * vf) < 1e-2
        gm, pm = _control_margins(
            np.load(out / f"plant_{V:g}.npz"), np.load(out / f"controller_{V:g}.npz")
        )
        print(
            f"{row['factor']}: {gm:.2f} dB {pm:.1f} deg ({row['gain_db']:.2f}, {row['phase_deg']:.1f})"
        )
        assert gm >= 6.0 and pm >= 45.0, (row["factor"], gm, pm)
        assert abs(gm - row["gain_db"]) < 0.1 and abs(pm - row["phase_deg"]) < 0.5


def test_cs25_gusts_follow_the_rule_and_report_the_hinge_moment(run):
    """Amplitudes by CS-25.341(a) (closed form, F_g = 1), scaled as stated; peaks and the
    fraction of the gust held are consistent with the limits."""
    _, _, s = run
    c = s["cs25_gusts"]
    cfg = s["config"]
    assert {x["H_full"] for x in c["cases"]} == {9.144, 20.0, 40.0, 60.0, 80.0, 106.68}
    vf = s["open_loop_flutter_speed"]
    v_c, v_d = cfg["gust_cruise_factor"] * vf, cfg["gust_dive_factor"] * vf
    assert {x["factor"] for x in c["cases"]} == set(cfg["gust_factors"])
    for x in c["cases"]:
        u_full = 56 * 0.3048 * (x["H_full"] / (350 * 0.3048)) ** (1 / 6)  # 56 ft/s EAS
        # U_ref full up to V_C, half at V_D (CS-25.341(a)(5)), one velocity scale
        f = 1.0 if x["V"] <= v_c else 1.0 - 0.5 * (x["V"] - v_c) / (v_d - v_c)
        assert abs(x["U_ds"] - u_full * f * v_c / cfg["gust_reference_speed"]) < 1e-9
        assert abs(x["H"] - cfg["gust_scale"] * x["H_full"]) < 1e-12
        assert abs(x["gust_angle_rate"] - np.pi * x["U_ds"] / (2 * x["H"])) < 1e-9
        assert np.isfinite(x["max_hinge_moment"]) and x["max_hinge_moment"] > 0
        # no controller beats the floor (the plant is unstable above V_f, none below)
        assert x["max_deflection_without_noise"] >= x["floor_deflection"]
        assert x["max_rate_without_noise"] >= x["floor_rate"]
        if x["V"] > 1.001 * vf:
            assert x["floor_rate"] > 0 and x["floor_deflection"] > 0
        elif x["V"] < 0.999 * vf:
            assert x["floor_rate"] == 0 and x["floor_deflection"] == 0
    lim = c["limits"]
    held = min(lim["max_deflection"] / c["peak_deflection"], lim["max_rate"] / c["peak_rate"])
    assert abs(c["fraction_held"] - held) < 1e-12
    assert c["within_limits"] == (held >= 1)
    assert c["peak_hinge_moment"] == max(x["max_hinge_moment"] for x in c["cases"])
    # superposition: the same noise sequence alone plus the noiseless gust bound each peak
    noise = {n["factor"]: n for n in c["noise_only"]}
    assert set(noise) == {x["factor"] for x in c["cases"]}
    for x in c["cases"]:
        n = noise[x["factor"]]
        for peak in ("deflection", "rate"):
            alone = x[f"max_{peak}_without_noise"]
            assert 0 < alone and x[f"max_{peak}"] <= alone + n[f"max_{peak}"] + 1e-9
            assert x[f"max_{peak}"] >= alone - n[f"max_{peak}"] - 1e-9
    held = min(
        lim["max_deflection"] / max(x["max_deflection_without_noise"] for x in c["cases"]),
        lim["max_rate"] / max(x["max_rate_without_noise"] for x in c["cases"]),
    )
    assert abs(c["fraction_held_without_noise"] - held) < 1e-12


def test_bad_vision_keys_are_named(tmp_path):
    from wingrom.errors import ConfigError

    for text, key in (
        ("vision = 1", "vision"),
        ("vision_gate_px = 0", "vision_gate_px"),
        ('vision_measurement = "ekf"', "vision_measurement"),
    ):
        f = tmp_path / "s.toml"
        f.write_text(f"[suppression]\n{text}\n")
        with pytest.raises(ConfigError, match=rf"\[suppression\] {key}:") as info:
            config.load(f)
        assert str(info.value).startswith(f"{f}: ") and info.value.argument.endswith(key)


def test_the_open_loop_sweep_is_discretised_at_the_frame_rate():
    """Zero-order hold at the camera's frame period: discrete poles exp(lambda dt)."""
    from wingrom.estimation.camera import default_camera
    from wingrom.experiments.suppression import _loop_eigs
    from wingrom.study.config import SuppressionConfig
    from wingrom.suppression.plant import camera_plant

    for rate in (250.0, 500.0):
        cfg = SuppressionConfig(frame_rate=rate)
        wing = cfg.flapped_wing()
        g = camera_plant(wing, 40.0, default_camera(wing, rate=rate), cfg.marker_nodes)
        got = np.sort_complex(_loop_eigs(g, None, 1.0 / rate))
        expected = np.sort_complex(np.exp(np.linalg.eigvals(g.A) / rate))
        assert np.allclose(got, expected, rtol=0, atol=1e-9)


def _measurements(plant, k, n_steps, seed=5):
    """Measurements of the loop closed in numpy, driven by a random gust."""
    Acl, _ = _loop(plant, k)
    outs, ins = p_str(plant["output_names"]), p_str(plant["input_names"])
    rows = [outs.index(name) for name in p_str(k["input_names"])]
    gust = [i for i, name in enumerate(ins) if name not in p_str(k["output_names"])]
    n, m = plant["A"].shape[0], len(gust)
    M = sla.expm(
        np.block([[plant["A"], plant["B"][:, gust]], [np.zeros((m, n + m))]]) * float(k["dt"])
    )
    Bw = np.vstack([M[:n, n:], np.zeros((k["A"].shape[0], m))])
    w = np.random.default_rng(seed).standard_normal((n_steps, m))
    Cy = plant["C"][rows]  # read once: each item of an npz file is read from the archive
    z, ys = np.zeros(Acl.shape[0]), []
    for wk in w:
        ys.append(Cy @ z[:n])
        z = Acl @ z + Bw @ wk
    return np.array(ys)


def _run_map(A, B, C, D, sign, ys):
    """``u_k = sign (C xc_k + D y_k)``, ``xc_{k+1} = A xc_k + B y_k`` from rest."""
    xc, us = np.zeros(A.shape[0], A.dtype), []
    for y in ys:
        us.append(sign * (C @ xc + D @ y))
        xc = A @ xc + B @ y
    return np.array(us, dtype=float)


@needs_cc
def test_exported_schedule_compiles_and_reproduces_each_controller(run):
    out, export, s = run
    folders = s["export"]["schedule"]
    assert len(folders) == len(s["speeds_analysed"]) >= 2
    vf = s["open_loop_flutter_speed"]
    v11 = min(s["speeds_analysed"], key=lambda v: abs(v - 1.1 * vf))
    for sub, V in [(".", v11), *folders.items()]:  # the flutter controller, then the schedule
        folder = export / sub
        k = np.load(folder / "controller.npz")
        plant = np.load(out / f"plant_{V:g}.npz")
        ys = _measurements(plant, k, 10_000)
        # the reference: the saved map on the loop's measurements in extended precision
        # (numpy's long double); beside it, what double arithmetic on the saved realisation
        # achieves, and what rounding the measurements to single precision alone costs
        sign = int(k["feedback_sign"])
        mats = [k[key] for key in "ABCD"]
        ld = np.longdouble
        ref = _run_map(*(M.astype(ld) for M in mats), sign, ys.astype(ld))
        ref_f = _run_map(*(M.astype(ld) for M in mats), sign, ys.astype(np.float32).astype(ld))
        scale = np.max(np.abs(ref))
        assert scale > 0
        numpy_err = np.max(np.abs(_run_map(*mats, sign, ys) - ref)) / scale
        rounding_err = np.max(np.abs(ref_f - ref)) / scale
        ny, nu = ys.shape[1], ref.shape[1]
        # double: 1e-12 of the reference (numpy's double run of the saved map itself
        # deviates by up to 7e-12 on these maps). float: its inputs are single precision,
        # so its reference is the exact map on the rounded measurements (its double-float
        # state and coefficients keep its own arithmetic far below the float rounding of u)
        for prefix, rtol, target in (
            ("wingrom_controller", 1e-12, ref),
            ("wingrom_controller_f", 1e-5, ref_f),
        ):
            so, ctype = build(folder, prefix)
            getattr(so, f"{prefix}_reset")()
            y_buf, u_buf = (ctype * ny)(), (ctype * nu)()
            got = np.empty_like(ref)
            step = getattr(so, f"{prefix}_step")
            for i, y in enumerate(ys):
                y_buf[:] = y.tolist()  # the doubles, as Python floats
                step(y_buf, u_buf)
                got[i] = u_buf[:]
            err = np.max(np.abs(got - target)) / scale
            assert err < rtol, (sub, prefix, err)
            print(
                f"{sub} {prefix}: {err:.2e} (numpy double on the saved realisation "
                f"{numpy_err:.2e}; measurements rounded to float alone {rounding_err:.2e})"
            )
