"""The perspective EKF against the exact pinhole projection it claims to linearise about.

A full-order LQG of a small wing knows the true state's marker displacements, so with
the prediction equal to the true state the extended predictor's innovation about the
exact projection must vanish (to rounding) at any displacement, while the rest-linearised
camera's does not at a tip heave of a tenth of the camera distance; at rest the
extended predictor's first step must be the linear LQG's.
"""

import numpy as np
import pytest

from wingrom.aero import Wing
from wingrom.aero.flaps import Flap
from wingrom.errors import WingromError
from wingrom.estimation.camera import Camera, default_camera
from wingrom.suppression import lqg
from wingrom.suppression.ekf import PerspectiveController, PerspectivePixels
from wingrom.suppression.plant import camera_plant


@pytest.fixture(scope="module")
def small():
    wing = Wing.paper(n_sections=4).with_flaps(Flap(sections=(3, 4)))
    cam = default_camera(wing)
    g = camera_plant(wing, 30.0, cam, [2, 4])
    npx = g.meta["n_pixels"]
    ctrl = lqg(g.select(outputs=list(g.output_names[:npx])), 1.0 / cam.rate)
    return g, cam, ctrl, PerspectiveController.from_plant(ctrl, g, cam)


def _static(g, heave):
    """A state of the wing bent by a steady gust, scaled to the given tip heave (m)."""
    x = np.linalg.solve(g.A, -g.B[:, 1])
    return x * heave / (g.C[g.output_names.index("tip_heave")] @ x)


def _exact(g, cam, x):
    d = (g.meta["marker_C"] @ x).reshape(-1, 3)
    return cam.project(g.meta["marker_base"] + d).reshape(-1) - g.meta["z0"]


def test_innovation_vanishes_at_the_true_state_where_the_linear_one_does_not(small):
    g, cam, _, ekf = small
    npx = g.meta["n_pixels"]
    H = g.C[:npx]
    depth = float(np.linalg.norm(cam.R @ g.meta["marker_base"][-1] + cam.t))
    for heave in (0.01, 0.1 * depth):
        x = _static(g, heave)
        z = _exact(g, cam, x)
        e = ekf.innovation((x, ekf.meta["P0"]), z)
        assert np.max(np.abs(e)) < 1e-9 * np.max(np.abs(z))
    assert np.max(np.abs(z - H @ x)) > 1.0  # px: the linearised camera's error there


def test_at_rest_the_extended_predictor_is_the_linear_lqg(small):
    _, _, ctrl, ekf = small
    z = 1e-6 * np.arange(1, ctrl.n_measurements + 1)
    x0 = np.zeros(ctrl.n)
    x1, P1 = ekf.step(ekf.initial_state(), z)
    ref = ctrl.step(x0, z)
    # not to rounding: the full-order model's in-plane states, which no input excites,
    # reach the linearised pixels but not the markers' directions of motion
    assert np.linalg.norm(x1 - ref) < 1e-5 * np.linalg.norm(ref)
    assert np.linalg.norm(P1 - ekf.meta["P0"]) < 1e-5 * np.linalg.norm(P1)
    # a lost marker: its rows dropped, the pure prediction when none is seen
    x2, _ = ekf.step(ekf.initial_state(), np.full(z.size, np.nan))
    assert np.allclose(x2, 0.0)


def test_motion_along_the_line_of_sight_is_refused():
    cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0))
    with pytest.raises(WingromError, match=r"^directions: marker 1"):
        PerspectivePixels.at_rest(cam, np.zeros((1, 3)), [np.eye(3)[:, 2:]])
