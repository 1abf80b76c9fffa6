"""The effort floor: a closed form on a scalar plant, and below every stabilising design."""

import numpy as np
import pytest

from wingrom.aero import gust
from wingrom.aero.flaps import Flap
from wingrom.aero.section import TypicalSection
from wingrom.errors import EstimationError
from wingrom.lti import StateSpace
from wingrom.suppression import lqg
from wingrom.suppression.analysis import (
    effort_floor,
    effort_floors,
    gust_response,
    spectral_radius,
)


@pytest.mark.parametrize("a", [0.5, 3.0])
def test_floor_is_the_least_peak_on_a_scalar_plant(a):
    """x' = a x + u + w, z = u: sampled, lam = exp(a dt) and b_u = b_w, so with u = 0 until
    the gust arrives in frame k0 the mode returns to rest iff sum_{k>=k0} lam^-(k-k0) u[k] =
    -W(lam); by Hoelder the least max |u[k]| over N frames is |W| / sum_{j<N} lam^-j, which
    tends to the floor as N grows (closed form)."""
    dt = 0.01
    g = StateSpace([[a]], [[1.0, 1.0]], [[0.0]], D=[[1.0, 0.0]], output_names=["u"])
    _, w = gust.one_minus_cosine(10.0, 2.0, 1.0, 1 / dt, U_ds=3.0, start=0.1)
    lam = np.exp(a * dt)
    k0 = np.flatnonzero(w[:, 0])[0]
    assert k0 > 5  # the gust arrives late: acting before it would be non-causal
    W = np.sum(w[k0:, 0] * lam ** -np.arange(w.shape[0] - k0, dtype=float))
    floor = effort_floor(g, w[:, 0], dt, ["u"])["u"]
    for N in (50, 500, 50_000):
        least = abs(W) / np.sum(lam ** -np.arange(N, dtype=float))
        assert floor <= least * (1 + 1e-12)
    assert abs(floor - least) <= 1e-9 * least
    assert abs(floor - (lam - 1) / lam * abs(W)) <= 1e-9 * floor


def test_every_stabilising_design_needs_more_than_the_floor():
    """The typical section above flutter: LQG designs of several weights, each stable, peak
    above the floor in deflection and rate under 1-cos gusts; the floor is not vacuous."""
    ts = TypicalSection(flap=Flap(hinge=0.8))
    V = 1.2 * ts.flutter().speed
    g = ts.state_space(V, "flaps+gust")
    plant = g.select(outputs=["h", "alpha", "flap_deflection", "flap_rate"])
    dt = 0.01
    names = ["flap_deflection", "flap_rate"]
    records = [
        gust.one_minus_cosine(V, H, 2 * H / V + 3.0, 1 / dt, U_ds=1.0, start=0.05)[1][:, 0]
        for H in (2.0, 10.0)
    ]
    together = effort_floors(plant, records, dt, names)
    for w, floor in zip(records, together, strict=True):
        assert floor == effort_floor(plant, w, dt, names)  # one plant, gusts one by one
        assert floor["flap_deflection"] > 0 and floor["flap_rate"] > 0
        for effort, recovery in ((1e-2, 0.0), (1.0, 0.0), (1.0, 0.1), (1e2, 0.0)):
            k = lqg(plant.select(outputs=["h", "alpha"]), dt, effort_weight=effort,
                    noise_px=1e-3, recovery=recovery)  # fmt: skip
            full = plant.select(outputs=["h", "alpha", *names])
            assert spectral_radius(full.select(outputs=["h", "alpha"]), k) < 1
            r = gust_response(full, k, w, names, noise_px=0.0)
            for n in names:
                assert np.max(np.abs(r[n])) >= floor[n]


def test_floor_refuses_outputs_off_the_command_path_and_stable_plants_give_zero():
    dt = 0.01
    g = StateSpace([[1.0, 0.0], [0.0, -50.0]], [[1.0, 1.0], [50.0, 0.0]],
                   [[1.0, 0.0], [0.0, 1.0]], output_names=["x", "u_lag"])  # fmt: skip
    with pytest.raises(EstimationError, match=r"^outputs"):
        effort_floor(g, np.ones(50), dt, ["x"])
    with pytest.raises(EstimationError, match=r"^outputs"):
        effort_floor(g, np.ones(50), dt, ["nope"])
    with pytest.raises(EstimationError, match=r"^plant"):
        effort_floor(g.select(inputs=[0]), np.ones(50), dt, ["u_lag"])
    stable = StateSpace([[-1.0, 0.0], [0.0, -50.0]], g.B, g.C, output_names=["x", "u_lag"])
    assert effort_floor(stable, np.ones(50), dt, ["u_lag"]) == {"u_lag": 0.0}
