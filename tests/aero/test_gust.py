"""Gust signals against their specifications' closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate as si
import scipy.signal as ss

import wingrom as wr
from wingrom import gust


def test_gaussian_is_seeded_and_has_the_stated_intensity():
    t, u = gust.gaussian(3, duration=200, rate=50, sigma=[1.0, 2.0, 0.5], seed=4)
    assert u.shape == (10000, 3) and t[1] == pytest.approx(0.02)
    # sample std within 4 standard errors of the stated sigma (std error sigma / sqrt(2N))
    assert np.all(np.abs(u.std(axis=0) / [1.0, 2.0, 0.5] - 1) < 4 / np.sqrt(2 * 10000))
    assert np.array_equal(u, gust.gaussian(3, 200, 50, [1.0, 2.0, 0.5], seed=4)[1])
    assert (
        gust.wing_force_sigmas(2, 3.0, 0.5).tolist()
        == [0.5] * 3 + [3.0] * 3 + [0.5] * 3 + [3.0] * 3
    )


def test_dryden_filter_variance_and_spectrum_closed_form():
    V, sigma, L = 30.0, 2.0, 150.0
    f = gust.dryden_filter(V, sigma, L)
    assert wr.h2_norm(f) == pytest.approx(sigma, rel=1e-10)  # variance sigma^2 by construction
    w = np.logspace(-3, 2, 50)
    G = np.abs(f.freqresp(w)[0, 0]) ** 2
    tau = L / V
    phi = sigma**2 * (L / (np.pi * V)) * (1 + 3 * (tau * w) ** 2) / (1 + (tau * w) ** 2) ** 2
    assert np.allclose(G / np.pi, phi, rtol=1e-10)  # one-sided spectrum = |H|^2 / pi
    # MIL-F-8785C normalisation: the one-sided spectrum integrates to sigma^2
    val = si.quad(
        lambda x: (
            sigma**2 * (L / (np.pi * V)) * (1 + 3 * (tau * x) ** 2) / (1 + (tau * x) ** 2) ** 2
        ),
        0,
        np.inf,
    )[0]
    assert val == pytest.approx(sigma**2, rel=1e-8)


def test_dryden_samples_have_the_dryden_statistics():
    V, sigma, L, rate = 40.0, 1.5, 200.0, 50.0
    _, u = gust.dryden(V, 4000, rate, sigma=sigma, L=L, channels=2, seed=3)
    assert np.array_equal(u[:, 0], u[:, 1])  # frozen field: every section sees the same gust
    w = u[:, 0]
    # correlation time L/V = 5 s -> about 800 independent blocks; 5 % is > 3 standard errors
    assert w.std() == pytest.approx(sigma, rel=0.05)
    fr, P = ss.welch(w, fs=rate, nperseg=4096)
    om, tau = 2 * np.pi * fr[1:200], L / V
    phi = (
        2
        * np.pi
        * sigma**2
        * (L / (np.pi * V))
        * (1 + 3 * (tau * om) ** 2)
        / (1 + (tau * om) ** 2) ** 2
    )
    assert np.median(P[1:200] / phi) == pytest.approx(1.0, abs=0.1)


def test_low_altitude_parameters():
    s, L = gust.dryden_parameters(100.0, "moderate")
    assert s == pytest.approx(0.1 * 30 * 0.514444) and L == 100.0
    with pytest.raises(wr.WingromError, match="altitude"):
        gust.dryden_parameters(1000.0)
    with pytest.raises(wr.WingromError, match="intensity"):
        gust.dryden_parameters(100.0, "extreme")


def test_one_minus_cosine_cs25():
    # CS-25.341: U_ref = 56 ft/s EAS at sea level, U_ds = U_ref (H/350 ft)^(1/6)
    assert gust.design_gust_velocity(350 * 0.3048) == pytest.approx(56 * 0.3048)
    assert gust.design_gust_velocity(30 * 0.3048, altitude=15000 * 0.3048) == pytest.approx(
        44 * 0.3048 * (30 / 350) ** (1 / 6)
    )
    V, H, rate = 50.0, 30.0, 1000.0
    t, u = gust.one_minus_cosine(V, H, duration=3.0, rate=rate, start=0.5, channels=3)
    w = u[:, 0]
    U = gust.design_gust_velocity(H)
    assert w.max() == pytest.approx(U, rel=1e-4)  # peak U_ds at s = H
    assert t[np.argmax(w)] == pytest.approx(0.5 + H / V, abs=1 / rate)
    # integral of (U/2)(1 - cos(pi s/H)) over s in [0, 2H], in time: U H / V
    assert np.sum(w) / rate == pytest.approx(U * H / V, rel=1e-3)
    assert np.all(w[t < 0.5] == 0) and np.all(w[t > 0.5 + 2 * H / V + 1e-9] == 0)
    with pytest.raises(wr.WingromError, match="H"):
        gust.one_minus_cosine(V, 200.0)


def test_design_speed_factor_halves_the_reference_gust_at_the_dive_speed():
    # CS-25.341(a)(5): U_ref at V_C, 0.5 U_ref at V_D; linear between, 1 below V_C
    assert gust.design_speed_factor(100.0, 130.0, 162.5) == 1.0
    assert gust.design_speed_factor(130.0, 130.0, 162.5) == 1.0
    assert gust.design_speed_factor(162.5, 130.0, 162.5) == pytest.approx(0.5, abs=1e-15)
    assert gust.design_speed_factor(146.25, 130.0, 162.5) == pytest.approx(0.75, abs=1e-15)
    # a speed rounded to a micro-m/s just above V_D is V_D; anything further is refused
    assert gust.design_speed_factor(162.500001, 130.0, 162.5) == 0.5
    with pytest.raises(wr.WingromError, match=r"^V:"):
        gust.design_speed_factor(162.5 * (1 + 2e-6), 130.0, 162.5)
    with pytest.raises(wr.WingromError, match=r"^V:"):
        gust.design_speed_factor(170.0, 130.0, 162.5)
    with pytest.raises(wr.WingromError, match=r"^V_C:"):
        gust.design_speed_factor(100.0, 162.5, 130.0)


def test_shaped_model_equals_the_series_connection():
    from wingrom import aero

    sys = aero.Wing.paper().state_space(30.0, inputs="gust", outputs=["tip_heave"])
    f = gust.dryden_filter(30.0, 1.5, 300.0)
    g = gust.shaped(sys, f)
    assert g.n == sys.n + 2 and g.ninputs == 1
    w = np.array([0.5, 3.0, 20.0, 150.0])
    # G_shaped(jw) = G(jw) [1 ... 1]^T H(jw): the frozen gust reaches every section
    expect = sys.freqresp(w)[0].sum(axis=0) * f.freqresp(w)[0, 0]
    assert np.allclose(g.freqresp(w)[0, 0], expect, rtol=1e-8)
