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
        ("gust_cruise_factor = 1.3", "gust_cruise_factor"),
        ("gust_factors = [0.8, 1.3]", "gust_factors"),
        ("gust_factors = []", "gust_factors"),
        ("schedule_noise_px = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.3, -0.33, 0.1, 0.1, 0.1]",
         "schedule_noise_px"),
        ("schedule_noise_px = [0.1, 0.3]", "schedule_noise_px"),
    ):  # fmt: skip
        f.write_text(f"[suppression]\n{text}\n")
        with pytest.raises(ConfigError, match=rf"\[suppression\] {key}:"):
            config.load(f)


def test_frequency_weighted_outputs_are_the_filters_in_series_with_the_plant():
    """Each weighted output is sqrt(weight) F(s) y with F python-control's transfer function."""
    from wingrom.errors import WingromError
    from wingrom.suppression.design import OutputWeight, frequency_weighted

    plant = _section_plant(1.0)
    weights = [
        OutputWeight("alpha", 4.0, corner_hz=0.5, order=2),
        OutputWeight("h", 9.0, corner_hz=2.0, highpass=True, order=2),
        OutputWeight("h", 0.25),
    ]
    s = frequency_weighted(plant, 1, weights)
    assert s.output_names == ("h", "alpha:weighted", "h:weighted", "h:weighted2")
    assert s.n == plant.n + 4 and s.input_names == plant.input_names
    P = control.ss(plant.A, plant.B, plant.C, plant.D)
    a, b = 2 * np.pi * 0.5, 2 * np.pi * 2.0
    refs = [
        control.ss(P[0, :]),
        2.0 * control.tf([a * a], [1.0, 2 * a, a * a]) * P[1, :],
        3.0 * control.tf([1.0, 0.0, 0.0], [1.0, 2 * b, b * b]) * P[0, :],
        0.5 * control.ss(P[0, :]),
    ]
    w = np.logspace(-2, 2, 60)
    got = s.freqresp(w)
    for i, ref in enumerate(refs):
        np.testing.assert_allclose(
            got[i], control.frequency_response(ref, w).complex.reshape(2, -1), rtol=1e-9, atol=1e-12
        )
    for bad, name in (
        (OutputWeight("beta", 1.0), "weights"),
        (OutputWeight("h", -1.0), "weight"),
        (OutputWeight("h", 1.0, corner_hz=-1.0), "corner_hz"),
        (OutputWeight("h", 1.0, highpass=True), "corner_hz"),
        (OutputWeight("h", 1.0, corner_hz=1.0, order=0), "order"),
    ):
        with pytest.raises(WingromError, match=rf"^{name}:"):
            frequency_weighted(plant, 1, [bad])
    with pytest.raises(WingromError, match=r"^n_measured:"):
        frequency_weighted(plant, 3, weights)


def test_shaped_lqg_is_python_controls_dlqr_on_the_high_passed_command():
    """The LQR poles are python-control's ``dlqr`` (cross term ``N``) on the plant and
    ``F = (s / (s + w))^2`` sampled by ``c2d``; the loop on the design model has the LQR
    and the predictor poles (separation); weight 0 gives ``lqg``'s command."""
    from wingrom.errors import WingromError
    from wingrom.lti.simulate import discretize
    from wingrom.suppression.design import shaped_lqg

    vf = TypicalSection().flutter().speed
    plant = _section_plant(0.8 * vf)
    dt, q, r, hz = 0.05, 5.0, 0.1, 0.5
    k = shaped_lqg(
        plant, dt, highpass_weight=q, highpass_hz=hz, highpass_order=2, effort_weight=r,
        noise_px=1e-3, recovery=0.1,
    )  # fmt: skip
    assert k.n == plant.n + 2 and k.meta["highpass"] == (q, hz, 2) and not np.any(k.D)
    wc = 2 * np.pi * hz
    Pd = control.c2d(control.ss(plant.A, plant.B[:, :1], plant.C, 0), dt, "zoh")
    Fd = control.c2d(control.ss(control.tf([1.0, 0.0, 0.0], [1.0, 2 * wc, wc * wc])), dt, "zoh")
    G = control.append(Pd, Fd)
    A, B = G.A, G.B @ np.ones((2, 1))
    C, D = G.C, G.D @ np.ones((2, 1))
    W = np.diag([1.0, 1.0, q])  # state_weight 1 on h and alpha, q on F u
    Q = C.T @ W @ C
    _, _, ref = control.dlqr(A, B, 0.5 * (Q + Q.T), r + D.T @ W @ D, C.T @ W @ D)
    Ad, Bd = discretize(k.plant, dt)
    lqr = np.linalg.eigvals(Ad - Bd[:, :1] @ -k.C)
    np.testing.assert_allclose(np.sort_complex(lqr), np.sort_complex(ref), rtol=0, atol=1e-9)
    H = k.plant.C[: k.B.shape[1]]
    est = np.linalg.eigvals(Ad - k.B @ H)
    loop = np.linalg.eigvals(np.block([[Ad, Bd[:, :1] @ k.C], [k.B @ H, k.A]]))
    np.testing.assert_allclose(
        np.sort_complex(loop), np.sort_complex(np.concatenate([lqr, est])), rtol=0, atol=1e-7
    )
    plain = lqg(plant, dt, effort_weight=r, noise_px=1e-3, recovery=0.1)
    k0 = shaped_lqg(plant, dt, effort_weight=r, noise_px=1e-3, recovery=0.1)
    np.testing.assert_allclose(k0.C[:, : plant.n], plain.C, rtol=1e-8, atol=1e-12)
    assert np.all(np.abs(k0.C[:, plant.n :]) < 1e-12)
    for kw, name in (
        (dict(highpass_weight=-1.0), "highpass_weight"),
        (dict(highpass_hz=0.0), "highpass_hz"),
        (dict(highpass_order=0), "highpass_order"),
    ):
        with pytest.raises(WingromError, match=rf"^{name}:"):
            shaped_lqg(plant, dt, **kw)
