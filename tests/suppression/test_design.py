"""LQG design and closed-loop analysis, checked with python-control's discrete feedback."""

import control
import numpy as np
import pytest

from wingrom.aero.flaps import Flap
from wingrom.aero.section import TypicalSection
from wingrom.errors import EstimationError, OrderError
from wingrom.lti import StateSpace
from wingrom.suppression import lqg
from wingrom.suppression.analysis import closed_loop, spectral_radius


def _section_plant(V):
    ts = TypicalSection(flap=Flap(hinge=0.8))
    g = ts.state_space(V, "flaps+gust")
    return g.select(outputs=["h", "alpha"])


def test_section_above_flutter_stabilised_and_matches_python_control():
    vf = TypicalSection().flutter().speed
    plant = _section_plant(1.2 * vf)
    assert np.max(plant.poles().real) > 0
    dt = 0.05
    k = lqg(plant, dt, effort_weight=1.0, noise_px=1e-3)
    assert k.delay_frames == 1 and k.feedback_sign == 1 and np.all(k.D == 0)
    rho = spectral_radius(plant, k)
    assert rho < 1
    # independent: python-control's ZOH sampling and positive feedback of the two systems
    Pd = control.c2d(control.ss(plant.A, plant.B[:, :1], plant.C, 0), dt, "zoh")
    Kd = control.ss(k.A, k.B, k.C, k.D, dt)
    cl = control.feedback(Pd, Kd, sign=+1)
    ref = np.max(np.abs(np.linalg.eigvals(cl.A)))
    assert abs(rho - ref) < 1e-9
    assert closed_loop(plant, k)[0].shape == (plant.n + k.n,) * 2


def test_bad_input_named():
    plant = _section_plant(1.0)
    with pytest.raises(OrderError, match=r"^plant"):
        lqg(plant, 0.05, max_order=4)
    # a mode of |z| > 1 the flap cannot reach: not stabilisable at this airspeed
    g = StateSpace(np.diag([0.5, -1.0]), [[0.0, 1.0], [1.0, 0.0]], [[1.0, 1.0]])
    with pytest.raises(EstimationError, match=r"^V"):
        lqg(g, 0.1)


def test_margins_and_simulation_against_python_control():
    from wingrom.suppression.analysis import gust_response, margins

    vf = TypicalSection().flutter().speed
    plant = _section_plant(1.1 * vf)
    dt = 0.05
    k = lqg(plant, dt, effort_weight=1.0, noise_px=1e-3, recovery=0.1)
    m = margins(plant, k, n_freq=200)
    Pd = control.c2d(control.ss(plant.A, plant.B[:, :1], plant.C, 0), dt, "zoh")
    Kd = control.ss(k.A, k.B, k.C, k.D, dt)
    L_ref = -control.frequency_response(Kd * Pd, m.w).complex.ravel()
    np.testing.assert_allclose(m.L, L_ref, rtol=1e-8, atol=1e-12)
    assert abs(m.disk - np.min(np.abs(1 + L_ref))) < 1e-10
    # closed-loop gust response (no pixel noise) against python-control's simulation
    gust = np.sin(np.arange(60) * 0.3)
    ours = gust_response(plant, k, gust, ["h"], noise_px=0.0)["h"]
    Pfull = control.c2d(control.ss(plant.A, plant.B, plant.C, 0), dt, "zoh")
    K2 = control.ss(k.A, k.B, np.vstack([k.C, 0 * k.C]), np.zeros((2, 2)), dt)  # no gust row
    cl = control.feedback(Pfull, K2, sign=+1)
    ref = control.forced_response(cl, U=np.vstack([np.zeros_like(gust), gust])).y[0]
    np.testing.assert_allclose(ours, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_config_errors(tmp_path):
    from wingrom.errors import ConfigError
    from wingrom.study import config

    bad = tmp_path / "s.toml"
    bad.write_text("[suppression]\nordr = 3\n")
    with pytest.raises(ConfigError, match=r"\[suppression\] ordr: unknown key"):
        config.load(bad)
    good = tmp_path / "g.toml"
    good.write_text("[suppression]\norder = 16\nflap_sections = [12, 13]\n")
    cfg = config.load(good).suppression
    assert cfg.order == 16 and cfg.flapped_wing().flaps[0].sections == (12, 13)


def test_lead_is_the_filter_in_series_with_the_controller():
    """``lead(k, g, z0, p0)`` equals ``g (z - z0) / (z - p0)`` after ``k`` (python-control)."""
    from wingrom.errors import WingromError
    from wingrom.suppression import lead

    vf = TypicalSection().flutter().speed
    plant = _section_plant(1.1 * vf)
    dt = 0.05
    k = lqg(plant, dt, effort_weight=1.0, noise_px=1e-3, recovery=0.1)
    kf = lead(k, 1.7, -0.1, -0.55)
    assert kf.n == k.n + 1 and not np.any(kf.D) and kf.meta["lead"] == (1.7, -0.1, -0.55)
    F = control.tf([1.7, 1.7 * 0.1], [1.0, 0.55], dt)
    ref = control.series(control.ss(k.A, k.B, k.C, k.D, dt), F)
    w = np.logspace(-1, np.log10(np.pi / dt * 0.99), 50)
    got = control.frequency_response(control.ss(kf.A, kf.B, kf.C, kf.D, dt), w).complex
    np.testing.assert_allclose(got, control.frequency_response(ref, w).complex, rtol=1e-8)
    # gain 1, zero = pole = 0: the same map
    same = lead(k, 1.0, 0.0, 0.0)
    y = np.random.default_rng(1).standard_normal((30, k.B.shape[1]))
    xa, xb, ua, ub = np.zeros(k.n), np.zeros(same.n), [], []
    for yk in y:
        ua.append(k.C @ xa)
        ub.append(same.C @ xb)
        xa, xb = k.A @ xa + k.B @ yk, same.A @ xb + same.B @ yk
    np.testing.assert_allclose(ub, ua, rtol=0, atol=1e-14)
    for args, name in (
        ((0.0, 0.0, 0.0), "gain"),
        ((1.0, 1.0, 0.0), "zero"),
        ((1.0, 0.0, -1.5), "pole"),
    ):
        with pytest.raises(WingromError, match=rf"^{name}:"):
            lead(k, *args)


def test_lead_settings_are_checked(tmp_path):
    from wingrom.errors import ConfigError
    from wingrom.study import config

    f = tmp_path / "s.toml"
    for text, key in (
        ("schedule_lead_zero = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.2, 0.0, 0.0, 0.0]",
         "schedule_lead_zero"),
        ("schedule_lead_pole = [0.0]", "schedule_lead_pole"),
        ("schedule_lead_gain = []", "schedule_lead_gain"),
        ("schedule_noise_px = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.3, -0.33, 0.1, 0.1, 0.1]",
         "schedule_noise_px"),
        ("schedule_noise_px = [0.1, 0.3]", "schedule_noise_px"),
    ):  # fmt: skip
        f.write_text(f"[suppression]\n{text}\n")
        with pytest.raises(ConfigError, match=rf"\[suppression\] {key}:"):
            config.load(f)
