"""Estimator-aided tracking: gate, statuses, re-acquisition, predictors vs closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from wingrom.errors import WingromError
from wingrom.estimation import DiscreteModel
from wingrom.vision.aided import (
    GATED,
    LOST,
    OK,
    FilterPredictor,
    LostSearch,
    RandomWalkPredictor,
    gate_threshold,
    track,
)
from wingrom.vision.render import Appearance, Occluder, Renderer
from wingrom.vision.trackers import TRACKERS, CentroidTracker, make_tracker


def test_gate_threshold_is_the_chi_square_two_dof_quantile():
    # closed form for 2 degrees of freedom: P(d2 <= g) = 1 - exp(-g / 2)
    for p in (0.9, 0.99, 0.9999):
        assert gate_threshold(p) == pytest.approx(-2 * np.log(1 - p))
    with pytest.raises(WingromError, match="gate_probability"):
        gate_threshold(1.0)


def test_random_walk_predictor_is_the_scalar_kalman_filter():
    p = RandomWalkPredictor([[0.0, 0.0]], step_px=0.5, noise_px=0.2)
    var, x = 0.2**2, 0.0
    for z in (1.0, 0.4, np.nan, 0.7):
        prior = var + 0.25
        _, S_inv = p.predict()
        assert S_inv[0, 0, 0] == pytest.approx(1 / (prior + 0.04))
        out = p.update(np.array([[z, 0.0 if np.isfinite(z) else np.nan]]))
        if np.isfinite(z):
            k = prior / (prior + 0.04)
            x, var = x + k * (z - x), (1 - k) * prior
        else:
            var = prior
        assert out[0, 0] == pytest.approx(x)


def test_filter_predictor_innovation_blocks_from_the_riccati_solution():
    rng = np.random.default_rng(0)
    n = 3
    Ad = np.diag([0.9, 0.8, 0.95])
    H = rng.standard_normal((4, n))
    Q, R = 0.01 * np.eye(n), 0.04 * np.eye(4)
    m = DiscreteModel(Ad, np.eye(n), H, np.arange(4.0), Q, R, np.zeros((n, 4)), 0.01)
    P = sla.solve_discrete_are(Ad.T, H.T, Q, R)
    S = H @ P @ H.T + R
    fp = FilterPredictor(m)
    assert np.allclose(fp.S[0], S[:2, :2]) and np.allclose(fp.S[1], S[2:, 2:])
    zp, _ = fp.predict()
    assert np.allclose(zp, [[0.0, 1.0], [2.0, 3.0]])  # z0 at a zero state


def _scene(occluders=(), N=30, amplitude=0.002):
    from wingrom.estimation import Camera

    cam = Camera.looking_at(
        (0.0, -1.0, 0.0), (0.0, 0.0, 0.0), focal_px=400.0, width=160, height=120, rate=100.0
    )
    base = np.array([[-0.1, 0.0, 0.0], [0.1, 0.0, 0.0]])
    d = np.zeros((N, 2, 3))
    d[:, :, 2] = amplitude * np.sin(0.3 * np.arange(N))[:, None]
    return Renderer(cam, base, d, Appearance(radius_m=0.008, occluders=occluders), seed=3)


def test_occluded_marker_is_lost_then_reacquired_and_never_ok_while_hidden():
    occ = Occluder(0.075, 0.1, (0, 0, 80, 120), level=20.0)  # hides marker 0, frames 8-17
    r = _scene((occ,))
    frames = list(r.frames())
    res = track(frames, CentroidTracker(16), RandomWalkPredictor(r.truth[0], 1.0, 0.1), r.truth[0])
    hidden = ~r.visible[:, 0]
    assert hidden.sum() == 10
    assert (res.status[hidden, 0] == LOST).all()
    assert (res.status[~hidden, 0] == OK).all() and (res.status[:, 1] == OK).all()
    ok = res.status == OK
    err = np.linalg.norm(res.positions - r.truth, axis=2)
    assert err[ok].max() < 0.1
    assert np.isnan(res.ok_positions()[hidden, 0]).all()


def test_a_jump_beyond_the_gate_is_gated_not_used():
    r = _scene(N=6, amplitude=0.0)
    frames = [r.frame(k) for k in range(6)]
    # marker 1 is "predicted" 3 px from where it is: a tight random walk gates it
    init = r.truth[0].copy()
    res = track(
        frames,
        CentroidTracker(16),
        RandomWalkPredictor(init, 0.05, 0.05),
        init + np.array([[0.0, 0.0], [3.0, 0.0]]),
        gate_probability=0.999,
    )
    assert (res.status[1:, 1] == GATED).all() and (res.status[1:, 0] == OK).all()
    assert np.allclose(res.positions[1:, 1], r.truth[1:6, 1], atol=0.1)  # measured, flagged


def test_track_reports_bad_input():
    r = _scene(N=2)
    frames = [r.frame(0), r.frame(1)]
    with pytest.raises(WingromError, match="no frames"):
        track([], CentroidTracker(), RandomWalkPredictor([[1.0, 1.0]]), [[1.0, 1.0]])
    with pytest.raises(WingromError, match="initial: 2 markers"):
        track(frames, CentroidTracker(), RandomWalkPredictor([[1.0, 1.0]]), r.truth[0])
    res = track(frames, make_tracker("kcf", 16), RandomWalkPredictor(r.truth[0]), r.truth[0])
    assert res.status.shape == (2, 2) and res.seconds > 0 and res.cpu_seconds > 0


def _delay(res, r, m):
    """Frames from a hidden marker's reappearance to its first ok measurement."""
    k0 = int(np.flatnonzero(~r.visible[:, m]).max()) + 1
    ok = np.flatnonzero(res.status[k0:, m] == OK)
    return int(ok[0]) if ok.size else None


def _nearest_truth(res, r):
    """Index of the true marker nearest each measurement (-1 where none)."""
    d = np.linalg.norm(res.positions[:, :, None] - r.truth[:, None], axis=3)
    return np.where(np.isnan(d).all(axis=2), -1, np.argmin(np.nan_to_num(d, nan=np.inf), axis=2))


@pytest.mark.parametrize(
    ("name", "hidden"), [(name, (2,)) for name in TRACKERS] + [("centroid", (1, 2))]
)
def test_model_free_track_reacquires_a_hidden_marker_within_two_frames_unswapped(
    bending_wing, name, hidden
):
    r = bending_wing(hidden)
    hid = list(hidden)
    assert ((~r.visible).sum(axis=0) == np.isin(np.arange(6), hid) * 20).all()
    k0 = int(np.flatnonzero(~r.visible[:, 2]).max()) + 1
    assert np.linalg.norm(r.truth[k0, 2] - r.truth[7, 2]) > 25  # far from where it was lost
    frames = list(r.frames())
    res = track(frames, make_tracker(name), RandomWalkPredictor(r.truth[0]), r.truth[0])
    for m in hid:
        assert _delay(res, r, m) <= 2
    ok = res.status == OK
    assert not (ok & ~r.visible).any()  # never ok while hidden
    if TRACKERS[name].keeps_lock:
        assert ok[r.visible].all()
    # no swap: every ok measurement is nearest its own marker's true position
    assert (_nearest_truth(res, r)[ok] == np.nonzero(ok)[1]).all()
    if name == "centroid":  # the same track searching only where the marker was lost
        late = track(
            frames,
            make_tracker(name),
            RandomWalkPredictor(r.truth[0]),
            r.truth[0],
            lost_search=False,
        )
        assert all(_delay(late, r, m) > 2 for m in hid)


def test_with_a_model_the_prediction_places_the_windows(bending_wing):
    """A filter's prediction follows a hidden marker: no detection unless asked for."""
    seen = []

    class Spy(CentroidTracker):
        def _update(self, frame, centres, reacquire):
            seen.append(centres.copy())
            return super()._update(frame, centres, reacquire)

    r = bending_wing((2,))
    frames = list(r.frames())
    I2 = np.eye(12)
    model = DiscreteModel(I2, I2, I2, r.truth[0].ravel(), I2, I2, np.zeros((12, 12)), 0.005)
    res = track(frames, Spy(24), FilterPredictor(model), r.truth[0])
    assert np.allclose(np.array(seen), res.predicted[1:])  # every window at the prediction
    seen.clear()
    track(frames, Spy(24), FilterPredictor(model), r.truth[0], lost_search=LostSearch())
    assert not np.allclose(np.array(seen), res.predicted[1:])  # detection moved some


def _static(pixels):
    """A filter model of markers resting at ``pixels`` (a random walk in the state)."""
    n = 2 * len(pixels)
    I = np.eye(n)
    return DiscreteModel(I, I, I, np.asarray(pixels, float).ravel(), I, I, np.zeros((n, n)), 0.01)


def test_lost_search_and_track_refuse_malformed_arguments():
    r = _scene(N=3)
    frames = [r.frame(k) for k in range(3)]
    init = r.truth[0]
    for kwargs, msg in (
        ({"gate_probability": "x"}, "gate_probability: expected a real number"),
        ({"gate_probability": float("nan")}, "gate_probability: must be finite"),
        ({"n_frames": 0}, "n_frames: must be >= 1"),
        ({"n_frames": -3}, "n_frames: must be >= 1"),
        ({"n_frames": 1.5}, "n_frames: expected an integer"),
        ({"lost_search": "yes"}, "lost_search: a LostSearch"),
    ):
        with pytest.raises(WingromError, match=msg):
            track(frames, CentroidTracker(), RandomWalkPredictor(init), init, **kwargs)
    with pytest.raises(WingromError, match="frames: expected an iterable"):
        track(None, CentroidTracker(), RandomWalkPredictor(init), init)
    with pytest.raises(WingromError, match="tracker: expected a Tracker"):
        track(frames, "centroid", RandomWalkPredictor(init), init)
    with pytest.raises(WingromError, match="predictor: expected a Predictor"):
        track(frames, CentroidTracker(), init, init)
    for bad, msg in (
        ([[np.nan, 1.0]], "positions: marker 0 starts at"),
        ([["a", "b"]], "positions: expected pixel coordinates"),
        ([1.0, 2.0, 3.0], "positions: expected shape"),
    ):
        with pytest.raises(WingromError, match=msg):
            RandomWalkPredictor(bad)
    for pred in (RandomWalkPredictor(init), FilterPredictor(_static(init))):
        with pytest.raises(WingromError, match=r"z: expected shape \(2, 2\)"):
            pred.update(np.zeros((3, 2)))
        with pytest.raises(WingromError, match="z: expected pixel coordinates"):
            pred.update([["a", "b"], ["c", "d"]])
    I2 = np.eye(2)
    nan_rest = DiscreteModel(I2, I2, I2, np.array([np.nan, 1.0]), I2, I2, 0 * I2, 0.01)
    with pytest.raises(WingromError, match="model: its rest pixels z0 hold NaN"):
        FilterPredictor(nan_rest)
    with pytest.raises(WingromError, match="model: expected a DiscreteModel"):
        FilterPredictor("model")
    for kwargs, msg in (
        ({"speed_px": float("nan")}, "speed_px"),
        ({"max_radius_px": -1.0}, "max_radius_px"),
        ({"downsample": 0}, "downsample"),
    ):
        with pytest.raises(WingromError, match=msg):
            LostSearch(**kwargs)
    assert track(
        frames, CentroidTracker(), RandomWalkPredictor(init), init, n_frames=1
    ).status.shape == (1, 2)
