"""Camera, lens and marker measurements against closed forms, finite differences and OpenCV."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest

import wingrom as wr
from wingrom import aero
from wingrom.estimation import camera as tracking


def test_projection_closed_form_and_jacobian_by_finite_differences():
    cam = tracking.Camera.looking_at(
        (0.0, -3.0, 0.0), (0.0, 0.0, 0.0), focal_px=1000.0, width=800, height=600
    )
    # the target projects to the principal point; a point 0.3 m to the right at 3 m depth
    # moves f * 0.3 / 3 = 100 px along u; a point 0.3 m up moves 100 px up (v decreases)
    px = cam.project([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.0, 0.3]])
    assert np.allclose(px[0], [400.0, 300.0])
    assert np.allclose(px[1] - px[0], [100.0, 0.0])  # x world -> u to the right (up = +z)
    assert np.allclose(px[2] - px[0], [0.0, -100.0])
    rng = np.random.default_rng(0)
    P = rng.uniform(-0.5, 0.5, (5, 3))
    J = cam.jacobian(P)
    h = 1e-6
    for k in range(3):
        d = np.zeros(3)
        d[k] = h
        fd = (cam.project(P + d) - cam.project(P - d)) / (2 * h)
        assert np.allclose(J[:, :, k], fd, rtol=1e-6, atol=1e-6)


def test_camera_model_matches_projection_of_displaced_markers():
    wing = aero.Wing.paper()
    names, base = wing.markers()
    assert base.shape == (26, 3) and len(names) == 78
    sys = wing.state_space(20.0, inputs="forces", outputs=[*names, "tip_heave"])
    cam = tracking.default_camera(wing)
    cs, z0 = tracking.camera_model(sys, cam, base, names, keep=("tip_heave",))
    assert cs.noutputs == 53 and np.linalg.matrix_rank(cs.C) == 53
    x = np.random.default_rng(1).standard_normal(sys.n) * 1e-4  # sub-millimetre motion
    d = (sys.C[:78] @ x).reshape(26, 3)
    exact = cam.project(base + d).reshape(-1)
    lin = z0 + cs.C[:52] @ x
    assert np.max(np.abs(exact - lin)) < 1e-3 * np.max(np.abs(lin - z0)) + 1e-9
    assert np.all(
        (z0[0::2] > 0) & (z0[0::2] < cam.width) & (z0[1::2] > 0) & (z0[1::2] < cam.height)
    )


def test_measure_noise_dropout_bursts_occlusion():
    wing = aero.Wing.paper()
    _, base = wing.markers()
    cam = tracking.default_camera(wing, rate=500.0)
    N = 5000
    disp = np.zeros((N, 26, 3))
    z = tracking.measure(cam, base, disp, noise_px=0.2, seed=3)
    z0 = cam.project(base).reshape(-1)
    assert np.std(z - z0) == pytest.approx(0.2, rel=0.02)
    zq = tracking.measure(cam, base, disp, noise_px=0.2, quantum_px=0.125, seed=3)
    assert np.allclose(zq / 0.125, np.round(zq / 0.125))
    zd = tracking.measure(cam, base, disp, dropout=0.5, seed=4)
    miss = np.isnan(zd[:, 0::2])
    assert np.array_equal(miss, np.isnan(zd[:, 1::2]))  # a marker loses both coordinates
    assert miss.mean() == pytest.approx(0.5, abs=0.01)
    zo = tracking.measure(cam, base, disp, occlusions=[(2.0, 0.2)], seed=5)
    t = np.arange(N) / 500.0
    assert np.all(np.isnan(zo[(t >= 2.0) & (t < 2.2)])) and not np.any(np.isnan(zo[t < 2.0]))
    # bursts: stationary miss share p_enter / (p_enter + p_leave), runs ~ burst_length long
    zb = tracking.measure(
        cam, base, np.zeros((20000, 26, 3)), burst_rate=2.0, burst_length=0.05, seed=6
    )
    mb = np.isnan(zb[:, 0::2])
    pe, pl = 2.0 / 500, (1 / 500) / 0.05
    assert mb.mean() == pytest.approx(pe / (pe + pl), rel=0.15)
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, mb[:, 0].astype(int), 0])))[::2]
    assert np.mean(runs) / 500 == pytest.approx(0.05, rel=0.3)


def test_bad_camera_and_measurement_input():
    with pytest.raises(wr.WingromError, match="R"):
        tracking.Camera(np.eye(3), 2 * np.eye(3), np.zeros(3))
    with pytest.raises(wr.ShapeError, match="dist: need the 5 coefficients"):
        tracking.Camera(np.eye(3), np.eye(3), np.zeros(3), dist=[0.1, 0.0, 0.0])
    with pytest.raises(wr.NonFiniteError, match="dist"):
        tracking.Camera(np.eye(3), np.eye(3), np.zeros(3), dist=[np.nan, 0, 0, 0, 0])
    cam = tracking.Camera.looking_at((0, -2, 0), (0, 0, 0))
    with pytest.raises(wr.WingromError, match="behind"):
        cam.project([[0.0, -5.0, 0.0]])
    with pytest.raises(wr.ShapeError, match="displacement"):
        tracking.measure(cam, np.zeros((2, 3)), np.zeros((10, 3, 3)))
    with pytest.raises(wr.WingromError, match="dropout"):
        tracking.measure(cam, np.zeros((2, 3)), np.zeros((10, 2, 3)), dropout=1.0)


# --- lens distortion, camera files and the pose from markers ----------------------------

DIST = np.array([-0.15, 0.04, 1.2e-3, -0.8e-3, -0.01])


def _lens_camera(dist=DIST) -> tracking.Camera:
    cam = tracking.Camera.looking_at((0.3, -1.2, 0.4), (0.0, 0.0, 0.0), width=640, height=480)
    K = np.array([[560.0, 0.0, 318.5], [0.0, 555.0, 243.2], [0.0, 0.0, 1.0]])
    return replace(cam, K=K, dist=dist)


def _opencv(cam, P):
    """Pixels and d pixels / d world point by cv2.projectPoints (its Jacobian in t, times R)."""
    px, jac = cv2.projectPoints(np.asarray(P), cv2.Rodrigues(cam.R)[0], cam.t, cam.K, cam.dist)
    return px.reshape(-1, 2), jac[:, 3:6].reshape(-1, 2, 3) @ cam.R


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_distorted_projection_and_jacobian_agree_with_opencv(seed):
    rng = np.random.default_rng(seed)
    dist = DIST * rng.uniform(0.5, 1.5, 5)
    cam = _lens_camera(dist)
    P = rng.uniform(-0.4, 0.4, (40, 3))
    ref_px, ref_J = _opencv(cam, P)
    assert np.abs(cam.project(P) - ref_px).max() < 1e-9
    J = cam.jacobian(P)
    assert np.abs(J - ref_J).max() < 1e-9 * np.abs(ref_J).max()
    h = 1e-6  # central differences: O(h^2) truncation, O(eps / h) rounding
    fd = np.stack([(cam.project(P + h * e) - cam.project(P - h * e)) / (2 * h) for e in np.eye(3)])
    assert np.allclose(np.moveaxis(fd, 0, -1), J, rtol=1e-6, atol=1e-5)


def test_zero_distortion_is_the_pinhole_and_opencvs_projection():
    cam = _lens_camera(np.zeros(5))
    pin = tracking.Camera(cam.K, cam.R, cam.t, cam.width, cam.height)
    P = np.random.default_rng(3).uniform(-0.4, 0.4, (20, 3))
    assert not cam.distorted
    assert np.array_equal(cam.project(P), pin.project(P))
    ref_px, ref_J = _opencv(cam, P)
    assert np.abs(cam.project(P) - ref_px).max() < 1e-9
    assert np.abs(cam.jacobian(P) - ref_J).max() < 1e-9 * np.abs(ref_J).max()
    assert np.array_equal(cam.undistort(cam.project(P)), cam.project(P))


def test_undistort_inverts_the_lens_and_keeps_nan():
    cam = _lens_camera()
    # observed pixels over the whole image, corners included, where the lens bends most
    u, v = np.meshgrid(np.linspace(0, 639, 9), np.linspace(0, 479, 7))
    px = np.column_stack([u.ravel(), v.ravel()])
    n = cam.normalized(px)
    P = (np.column_stack([n, np.ones(len(n))]) - cam.t) @ cam.R  # points on those rays, Z = 1
    assert np.abs(cam.project(P) - px).max() < 1e-9
    ideal = replace(cam, dist=np.zeros(5))
    assert np.abs(cam.undistort(px) - ideal.project(P)).max() < 1e-9
    # OpenCV's undistortPoints with its default 5 iterations is off by up to a pixel there
    cv = cv2.undistortPoints(px.reshape(-1, 1, 2), cam.K, cam.dist, P=cam.K).reshape(-1, 2)
    assert 1e-3 < np.abs(cv - ideal.project(P)).max() < 2.0
    px[2] = np.nan
    assert np.isnan(cam.undistort(px)[2]).all() and np.isfinite(cam.undistort(px)[3]).all()


def test_camera_model_linearises_the_distorted_projection():
    wing = aero.Wing.paper(n_sections=4)
    names, base = wing.markers()
    sys = wing.state_space(20.0, inputs="forces", outputs=names)
    cam = replace(tracking.default_camera(wing), dist=np.array([-0.2, 0.05, 1e-3, 0.0, 0.0]))
    cs, z0 = tracking.camera_model(sys, cam, base, names)
    x = np.random.default_rng(1).standard_normal(sys.n) * 1e-4
    d = (sys.C @ x).reshape(-1, 3)
    exact = cam.project(base + d).reshape(-1)
    assert np.allclose(z0, cam.project(base).reshape(-1))
    lin = z0 + cs.C @ x
    assert np.max(np.abs(exact - lin)) < 1e-3 * np.max(np.abs(lin - z0))
    # the pinhole's model differs by the lens: the linearisation sees it
    pin, _ = tracking.camera_model(sys, replace(cam, dist=np.zeros(5)), base, names)
    assert np.abs(pin.C - cs.C).max() > 0.01 * np.abs(cs.C).max()


def test_camera_file_round_trip_is_exact(tmp_path):
    cam = _lens_camera()
    f = tmp_path / "camera.toml"
    f.write_text(cam.to_toml(pose=True, extra={"rms_px": 0.0712, "images_used": 12}))
    back = tracking.Camera.from_toml(f, rate=200.0)
    for k in ("K", "R", "t", "dist"):
        assert np.array_equal(getattr(back, k), getattr(cam, k)), k
    assert (back.width, back.height, back.rate) == (640, 480, 200.0)
    f.write_text(cam.to_toml())  # no pose: at the origin, looking along +z
    back = tracking.Camera.from_toml(f)
    assert np.array_equal(back.R, np.eye(3)) and np.array_equal(back.t, np.zeros(3))
    f.write_text(cam.to_toml(extra={"rate": 1000.0}))  # the file's frame rate wins
    assert tracking.Camera.from_toml(f, rate=200.0).rate == 1000.0


_GOOD = """[camera]
width = 640
height = 480
K = [[560.0, 0.0, 320.0], [0.0, 560.0, 240.0], [0.0, 0.0, 1.0]]
dist = [-0.15, 0.0, 0.0, 0.0, 0.0]
"""


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda s: s.replace("width = 640\n", ""), r"\[camera\] width: missing"),
        (
            lambda s: s.replace("K = [[560.0, 0.0, 320.0], ", "K = ["),
            r"\[camera\] K: must be a 3 x 3",
        ),
        (lambda s: s.replace("[-0.15, 0.0,", "[nan, 0.0,"), r"\[camera\] dist: must be finite"),
        (lambda s: s.replace(", 0.0]\n", "]\n", 1), r"\[camera\] dist: must be 5 numbers"),
        (lambda s: s + "focal = 3\n", r"\[camera\] focal: unknown key"),
        (lambda s: s + "[lens]\n", r"\[lens\]: unknown section"),
        (
            lambda s: s.replace("height = 480", "height = 0"),
            r"\[camera\] height: must be a positive",
        ),
        (
            lambda s: s.replace("[0.0, 0.0, 1.0]]", "[0.0, 1.0, 1.0]]"),
            r"\[camera\] K: must be a pin",
        ),
        (
            lambda s: s + "[pose]\nR = [[2.0, 0, 0], [0, 1, 0], [0, 0, 1]]\nt = [0, 0, 1]\n",
            r"\[pose\] R",
        ),
        (lambda s: s.replace("[camera]", "[camera"), "not valid TOML"),
        (lambda s: s + "rate = -200.0\n", r"\[camera\] rate: "),
        (lambda s: s + 'rate = "fast"\n', r"\[camera\] rate: must be a frame rate"),
    ],
)
def test_bad_camera_file_names_key_and_file(tmp_path, edit, match):
    f = tmp_path / "cam.toml"
    f.write_text(edit(_GOOD))
    with pytest.raises(wr.ConfigError, match=match) as exc:
        tracking.Camera.from_toml(f)
    msg = str(exc.value)
    assert msg.startswith(str(f)) and "\n" not in msg
    with pytest.raises(wr.ConfigError, match="no camera file"):
        tracking.Camera.from_toml(tmp_path / "missing.toml")


def test_image_size_check_names_both_files():
    cam = _lens_camera()
    tracking.check_image_size(cam, (480, 640, 3), "run1.avi")
    with pytest.raises(wr.ConfigError, match=r"^run1.avi: frames are 1280 x 720 px but cam.toml"):
        tracking.check_image_size(cam, (720, 1280), "run1.avi", camera_file="cam.toml")


def test_pose_from_markers_recovers_a_known_pose_through_the_lens():
    true = _lens_camera()
    wing = aero.Wing.paper(n_sections=6)
    _, base = wing.markers()  # markers at rest: all in the plane z = 0
    P = base - base.mean(axis=0)
    start = tracking.Camera(true.K, np.eye(3), np.zeros(3), 640, 480, dist=true.dist)
    exact, rms0 = tracking.pose_from_markers(start, P, true.project(P))
    assert rms0 < 1e-7 and np.abs(exact.R - true.R).max() < 1e-9
    assert np.abs(exact.t - true.t).max() < 1e-9
    rng = np.random.default_rng(7)
    noise = 0.1
    px = true.project(P) + noise * rng.standard_normal((P.shape[0], 2))
    px[[1, 5]] = np.nan  # two markers not found in the first frame
    cam, rms = tracking.pose_from_markers(start, P, px)
    n = P.shape[0] - 2
    # least squares leaves the noise on 2 n - 6 degrees of freedom
    assert rms == pytest.approx(noise * np.sqrt((2 * n - 6) / (2 * n)), rel=0.3)
    # the pose error against its covariance noise^2 (J^T J)^-1 (J: OpenCV's Jacobian in
    # rvec, tvec): chi-square with 6 degrees of freedom, below 22.5 with probability 0.999
    ok = np.isfinite(px).all(axis=1)
    r_true = cv2.Rodrigues(true.R)[0]
    _, jac = cv2.projectPoints(P[ok], r_true, true.t, true.K, true.dist)
    J = jac[:, :6]
    err = np.concatenate([(cv2.Rodrigues(cam.R)[0] - r_true).ravel(), cam.t - true.t])
    chi2 = err @ (J.T @ J) @ err / noise**2
    assert chi2 < 22.5
    # the same pixels seen as a pinhole's give a worse fit: the lens matters here
    _, rms_pin = tracking.pose_from_markers(replace(start, dist=np.zeros(5)), P, px)
    assert rms_pin > 5 * rms
    with pytest.raises(wr.EstimationError, match="image_points: 3 markers"):
        tracking.pose_from_markers(start, P[:3], px[[0, 2, 3]])
    with pytest.raises(wr.ShapeError, match="image_points"):
        tracking.pose_from_markers(start, P, px[:-1])


def test_points_beyond_the_lens_fold_are_not_measured():
    K = np.array([[300.0, 0.0, 320.0], [0.0, 300.0, 240.0], [0.0, 0.0, 1.0]])
    cam = tracking.Camera(K, np.eye(3), np.zeros(3), 640, 480, dist=[-0.3, 0.0, 0.0, 0.0, 0.0])
    # d/dr [r (1 - 0.3 r^2)] = 1 - 0.9 r^2 vanishes at r = 1/sqrt(0.9)
    assert cam.max_radius == pytest.approx(1 / np.sqrt(0.9), rel=1e-12)
    r = np.linspace(0.0, 2.0, 2001)
    g = r * (1 - 0.3 * r**2)
    assert r[np.argmax(g)] == pytest.approx(cam.max_radius, abs=1e-3)
    # r = 1.5 folds back to 0.49 (146 px from the centre, inside the image): not in view
    P = np.array([[0.8, 0.0, 1.0], [1.5, 0.0, 1.0]])
    assert 0 < cam.project(P)[1, 0] < 640
    z = tracking.measure(cam, P, np.zeros((3, 2, 3)), noise_px=0.0)
    assert np.isfinite(z[:, :2]).all() and np.isnan(z[:, 2:]).all()
    assert replace(cam, dist=np.zeros(5)).max_radius == np.inf
