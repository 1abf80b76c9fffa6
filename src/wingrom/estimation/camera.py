"""Camera measurements of wing markers (paper Sec. II.A, Figs 1-2).

Markers sit on the leading and trailing edge of every section. A camera
(:class:`Camera`: intrinsics ``K``, lens distortion ``dist``, pose ``R, t``) projects their
3-D positions to pixels;
:func:`measure` adds pixel noise, quantisation, random per-marker dropouts, bursts of
dropouts (a two-state Gilbert-Elliott chain per marker) and total occlusions, at the
camera's frame rate. Missing measurements are NaN.

:func:`camera_model` linearises the projection exactly at the undeformed marker
positions (the projection Jacobian), so a filter works in pixels:
``z ≈ z0 + J d = z0 + J C_m x`` with ``d = C_m x`` the marker displacements of the model;
the result is a :class:`~wingrom.lti.system.StateSpace` whose outputs are the pixels, which
can be reduced like any other.
For millimetre motion seen from metres the neglected second-order term is below
1e-3 px.

The lens follows OpenCV's distortion model (Bradley and Kaehler 2008; Brown 1966):
normalised coordinates ``x' = X/Z, y' = Y/Z``, ``r^2 = x'^2 + y'^2`` and

``x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x' y' + p2 (r^2 + 2 x'^2)``,
``y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x' y'``,

then ``(u, v, 1) = K (x'', y'', 1)``, with ``dist = (k1, k2, p1, p2, k3)`` in OpenCV's
order. Zero distortion (the default) is the pinhole camera. The projection, its Jacobian
(hence the filter's measurement model) and :meth:`Camera.undistort` all use it; a camera
file (:meth:`Camera.from_toml`) holds what ``wingrom calibrate`` measured, and
:func:`pose_from_markers` places the camera from the markers' rest positions and pixels.

No image processing happens here: the marker detector is represented by its output
(pixel positions with noise and dropouts), which is what the estimator consumes.

References
----------
Brown, D. C. (1966) Decentering distortion of lenses. Photogrammetric Engineering 32(3),
444-462.
Bradley, G. and Kaehler, A. (2008) Learning OpenCV. O'Reilly, ch. 11.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..checks import integer, positive_float, real_matrix
from ..errors import BehindCameraError, ConfigError, EstimationError, ShapeError, WingromError
from ..lti.system import StateSpace

COMPONENTS = ("x", "y", "z")
#: Names of the distortion coefficients, in OpenCV's order.
DIST_NAMES = ("k1", "k2", "p1", "p2", "k3")


@dataclass(frozen=True, eq=False)
class Camera:
    """Camera: ``p ~ K distort(R P + t)``, pixels ``(u, v)``.

    Attributes
    ----------
    K : ndarray, shape (3, 3)
        Intrinsics (focal lengths and principal point in pixels).
    R : ndarray, shape (3, 3)
        World-to-camera rotation (orthogonal, det +1).
    t : ndarray, shape (3,)
        World-to-camera translation (m).
    width, height : int
        Image size (px); points outside it are not measured.
    rate : float
        Frame rate (frames/s).
    dist : ndarray, shape (5,)
        Lens distortion ``(k1, k2, p1, p2, k3)`` (OpenCV's order); zeros: a pinhole.

    Raises
    ------
    ShapeError
        For ``K``, ``R``, ``t`` or ``dist`` of the wrong shapes.
    WingromError
        For ``R`` not a rotation, a non-positive ``rate`` or non-finite ``dist``.

    References
    ----------
    The paper's Sec. II.A (the camera of the tracking framework, Figs 1-2); the module's
    references for the distortion model.

    Examples
    --------
    >>> cam = Camera.looking_at(eye=(0, 0, -2.0), target=(0, 0, 0), up=(0, 1, 0))
    >>> cam.project([[0.0, 0.0, 0.0]]).tolist()
    [[640.0, 512.0]]
    """

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    width: int = 1280
    height: int = 1024
    rate: float = 500.0
    dist: np.ndarray = field(default_factory=lambda: np.zeros(5))

    def __post_init__(self) -> None:
        K = real_matrix(self.K, "K")
        R = real_matrix(self.R, "R")
        t = real_matrix(self.t, "t", ndim=1)
        if K.shape != (3, 3) or R.shape != (3, 3) or t.shape != (3,):
            raise ShapeError("K, R, t: need K 3x3, R 3x3 and t of length 3")
        dist = real_matrix(self.dist, "dist", ndim=1)
        if dist.shape != (5,):
            raise ShapeError(
                f"dist: need the 5 coefficients (k1, k2, p1, p2, k3), got shape {dist.shape}"
            )
        lower = np.array([K[1, 0], K[2, 0], K[2, 1]])
        if np.any(lower != 0) or K[2, 2] != 1 or K[0, 0] <= 0 or K[1, 1] <= 0:
            raise WingromError(
                "K: must be a pinhole intrinsic matrix [[fx, s, cx], [0, fy, cy], [0, 0, 1]] "
                f"with focal lengths fx, fy > 0 px, got {K.tolist()}"
            )
        if not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
            raise WingromError("R: must be a rotation matrix (orthogonal, det +1)")
        positive_float(self.rate, "rate")
        integer(self.width, "width", low=1)
        integer(self.height, "height", low=1)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "dist", dist)

    @property
    def distorted(self) -> bool:
        """Whether the lens has any distortion (a non-zero coefficient).

        Returns
        -------
        bool
            ``False`` for a pinhole camera.

        Examples
        --------
        >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0))
        >>> cam.distorted, replace(cam, dist=[-0.1, 0, 0, 0, 0]).distorted
        (False, True)
        """
        return bool(np.any(self.dist != 0))

    @property
    def max_radius(self) -> float:
        """Normalised radius ``r = |(X/Z, Y/Z)|`` out to which the lens's radial map is one-to-one.

        The polynomial ``r (1 + k1 r^2 + k2 r^4 + k3 r^6)`` turns back where its derivative
        ``1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6`` first vanishes; a point beyond that radius
        would be imaged where a point inside it is, so it is not in view.

        Returns
        -------
        float
            The radius, or ``inf`` when the map never turns back.

        Examples
        --------
        >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0))
        >>> cam.max_radius, round(replace(cam, dist=[-0.15, 0, 0, 0, 0]).max_radius, 4)
        (inf, 1.4907)
        """
        k1, k2, _, _, k3 = self.dist
        roots = np.roots([7.0 * k3, 5.0 * k2, 3.0 * k1, 1.0])  # in r^2; leading zeros trimmed
        r2 = [z.real for z in roots if abs(z.imag) < 1e-12 * max(1.0, abs(z)) and z.real > 0]
        return float(np.sqrt(min(r2))) if r2 else float("inf")

    @classmethod
    def looking_at(
        cls,
        eye: Any,
        target: Any,
        up: Any = (0.0, 0.0, 1.0),
        *,
        focal_px: float = 1500.0,
        width: int = 1280,
        height: int = 1024,
        rate: float = 500.0,
        dist: Any = (0.0, 0.0, 0.0, 0.0, 0.0),
    ) -> Camera:
        """Camera at ``eye`` looking at ``target`` with image rows pointing along ``-up``.

        Parameters
        ----------
        eye : array_like, shape (3,)
            Camera centre (m, world frame).
        target : array_like, shape (3,)
            Point on the optical axis.
        up : array_like, shape (3,)
            World direction that appears upwards in the image.
        focal_px : float
            Focal length (px); the principal point is the image centre.
        width, height : int
            Image size (px).
        rate : float
            Frame rate (frames/s).
        dist : array_like, shape (5,)
            Lens distortion ``(k1, k2, p1, p2, k3)``.

        Returns
        -------
        Camera
            The camera.

        Raises
        ------
        WingromError
            For ``target == eye``, ``up`` parallel to the viewing direction, a
            non-positive ``focal_px`` or a bad ``dist``.

        Examples
        --------
        >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0), focal_px=1500.0)
        >>> cam.t.tolist(), float(cam.K[0, 0])
        ([0.0, 0.0, 2.0], 1500.0)
        """
        eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
        zc = target - eye
        if np.linalg.norm(zc) == 0:
            raise WingromError("target: must differ from eye")
        zc /= np.linalg.norm(zc)
        xc = np.cross(zc, up)
        if np.linalg.norm(xc) < 1e-12:
            raise WingromError("up: must not be parallel to the viewing direction")
        xc /= np.linalg.norm(xc)
        yc = np.cross(zc, xc)
        R = np.vstack([xc, yc, zc])
        f = positive_float(focal_px, "focal_px")
        K = np.array([[f, 0.0, width / 2], [0.0, f, height / 2], [0.0, 0.0, 1.0]])
        return cls(K, R, -R @ eye, width, height, rate, dist=dist)

    def project(self, P: Any) -> np.ndarray:
        """Pixels of world points.

        Parameters
        ----------
        P : array_like, shape (N, 3) or (3,)
            World points (m).

        Returns
        -------
        ndarray, shape (N, 2)
            ``(u, v)`` of each point.

        Raises
        ------
        ShapeError
            For ``P`` not of shape ``(N, 3)``.
        BehindCameraError
            When a point is at or behind the camera.

        Examples
        --------
        >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0))
        >>> cam.project([[0.1, 0.0, 0.0]]).tolist()
        [[565.0, 512.0]]
        """
        P = np.atleast_2d(real_matrix(P, "P"))
        if P.shape[1] != 3:
            raise ShapeError(f"P: expected shape (N, 3), got {P.shape}")
        Pc = P @ self.R.T + self.t
        if np.any(Pc[:, 2] <= 0):
            raise BehindCameraError("P: some points are behind the camera; move the camera")
        if not self.distorted:
            q = Pc @ self.K.T
            return q[:, :2] / q[:, 2:3]
        xd = _distort(Pc[:, :2] / Pc[:, 2:3], self.dist)
        return xd @ self.K[:2, :2].T + self.K[:2, 2]

    def jacobian(self, P: Any) -> np.ndarray:
        """Exact derivative of the pixels with respect to the world position of each point.

        Parameters
        ----------
        P : array_like, shape (N, 3) or (3,)
            World points (m), in front of the camera.

        Returns
        -------
        ndarray, shape (N, 2, 3)
            ``d (u, v) / d P`` at each point.

        Raises
        ------
        WingromError
            For ``P`` not real and finite.

        Examples
        --------
        >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0))
        >>> J = cam.jacobian([[0.0, 0.0, 0.0]])
        >>> float(J[0, 0, 0])  # -f / Z: 1500 px over 2 m, mirrored
        -750.0
        """
        P = np.atleast_2d(real_matrix(P, "P"))
        Pc = P @ self.R.T + self.t
        X, Y, Z = Pc[:, 0], Pc[:, 1], Pc[:, 2]
        if self.distorted:
            # chain rule: pixels <- K <- distortion <- normalised coordinates <- camera frame
            Jn = np.zeros((P.shape[0], 2, 3))
            Jn[:, 0, 0] = Jn[:, 1, 1] = 1.0 / Z
            Jn[:, 0, 2] = -X / Z**2
            Jn[:, 1, 2] = -Y / Z**2
            Dd = _distortion_jacobian(Pc[:, :2] / Pc[:, 2:3], self.dist)
            return self.K[:2, :2] @ Dd @ Jn @ self.R
        fx, fy, s = self.K[0, 0], self.K[1, 1], self.K[0, 1]
        # d(u, v)/d(Xc, Yc, Zc) of u = (fx X + s Y)/Z + cx, v = fy Y / Z + cy
        Jc = np.zeros((P.shape[0], 2, 3))
        Jc[:, 0, 0] = fx / Z
        Jc[:, 0, 1] = s / Z
        Jc[:, 0, 2] = -(fx * X + s * Y) / Z**2
        Jc[:, 1, 1] = fy / Z
        Jc[:, 1, 2] = -fy * Y / Z**2
        return Jc @ self.R

    def lens_jacobian(self, P: Any) -> np.ndarray:
        """The lens's local map from ideal to observed pixels at the image of each point.

        ``A = K_2 (d distort / d x') K_2^-1`` (``K_2`` the 2 x 2 part of ``K``): a small
        pattern around a point, imaged by the pinhole, appears deformed by ``A``.

        Parameters
        ----------
        P : array_like, shape (N, 3) or (3,)
            World points (m), in front of the camera.

        Returns
        -------
        ndarray, shape (N, 2, 2)
            ``A`` at each point; the identity for a camera without distortion.

        Raises
        ------
        WingromError
            For ``P`` not real and finite.

        Examples
        --------
        >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0))
        >>> cam.lens_jacobian([[0.0, 0.0, 0.0]])[0].tolist()
        [[1.0, 0.0], [0.0, 1.0]]
        """
        P = np.atleast_2d(real_matrix(P, "P"))
        if not self.distorted:
            return np.broadcast_to(np.eye(2), (P.shape[0], 2, 2)).copy()
        Pc = P @ self.R.T + self.t
        K2 = self.K[:2, :2]
        D = _distortion_jacobian(Pc[:, :2] / Pc[:, 2:3], self.dist)
        return K2 @ D @ np.linalg.inv(K2)

    def undistort(self, px: Any) -> np.ndarray:
        """Ideal pinhole pixels of observed (distorted) pixels: the inverse of the lens.

        ``K`` applied to the normalised coordinates ``(X/Z, Y/Z)`` whose distorted image is
        ``px`` (``cv2.undistortPoints``, iterated to convergence), so a pinhole model
        ``K [R | t]`` (e.g. triangulation) applies to the result. NaN rows stay NaN.

        Parameters
        ----------
        px : array_like, shape (N, 2) or (2,)
            Observed pixels ``(u, v)``.

        Returns
        -------
        ndarray, shape (N, 2)
            The pixels an undistorted camera with the same ``K`` would see; ``px`` itself
            for a camera without distortion.

        Raises
        ------
        ShapeError
            For ``px`` not of shape ``(N, 2)``.

        Examples
        --------
        >>> cam = replace(Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0)),
        ...               dist=[-0.2, 0.05, 0.001, -0.002, 0.0])
        >>> P = [[0.3, 0.2, 0.0]]
        >>> ideal = replace(cam, dist=np.zeros(5)).project(P)
        >>> bool(np.abs(cam.undistort(cam.project(P)) - ideal).max() < 1e-9)
        True
        """
        if not self.distorted:
            a = np.atleast_2d(np.array(px, dtype=float))
            if a.ndim != 2 or a.shape[1] != 2:
                raise ShapeError(f"px: expected shape (N, 2), got {a.shape}")
            return a
        return self.normalized(px) @ self.K[:2, :2].T + self.K[:2, 2]

    def normalized(self, px: Any) -> np.ndarray:
        """Normalised, undistorted coordinates ``(X/Z, Y/Z)`` of observed pixels.

        Parameters
        ----------
        px : array_like, shape (N, 2) or (2,)
            Observed pixels ``(u, v)``; NaN rows stay NaN.

        Returns
        -------
        ndarray, shape (N, 2)
            The direction of each pixel's ray in the camera frame, divided by its depth.

        Raises
        ------
        ShapeError
            For ``px`` not of shape ``(N, 2)``.

        Examples
        --------
        >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0))
        >>> cam.normalized([[565.0, 512.0]]).tolist()
        [[-0.05, 0.0]]
        """
        a = np.atleast_2d(np.asarray(px, dtype=float))
        if a.ndim != 2 or a.shape[1] != 2:
            raise ShapeError(f"px: expected shape (N, 2), got {a.shape}")
        # K^-1 by hand (skew included; OpenCV's undistortPoints ignores a skew term)
        fx, s, cx = self.K[0]
        fy, cy = self.K[1, 1], self.K[1, 2]
        yd = (a[:, 1] - cy) / fy
        xd = (a[:, 0] - cx - s * yd) / fx
        out = np.column_stack([xd, yd])
        ok = np.isfinite(out).all(axis=1)
        if not self.distorted or not ok.any():
            return out
        target = out[ok]
        # OpenCV's fixed-point iteration (its default 5 steps) starts Newton's method on
        # the exact model, which converges quadratically to rounding level
        x = cv2.undistortPoints(target.reshape(-1, 1, 2), np.eye(3), self.dist).reshape(-1, 2)
        for _ in range(8):
            res = _distort(x, self.dist) - target
            if np.abs(res).max() < 1e-15:
                break
            J = _distortion_jacobian(x, self.dist)
            det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
            x = x - np.column_stack(
                [
                    (J[:, 1, 1] * res[:, 0] - J[:, 0, 1] * res[:, 1]) / det,
                    (J[:, 0, 0] * res[:, 1] - J[:, 1, 0] * res[:, 0]) / det,
                ]
            )
        out[ok] = x
        return out

    @classmethod
    def from_toml(cls, path: str | Path, *, rate: float = 500.0) -> Camera:
        """Read a camera file (as written by ``wingrom calibrate``).

        The file::

            [camera]
            width = 640            # image size, px
            height = 480
            K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]
            dist = [k1, k2, p1, p2, k3]   # OpenCV's order
            rms_px = 0.08          # optional: calibration reprojection RMS
            images_used = 12       # optional: boards the calibration used
            rate = 200.0           # optional: frame rate of the videos, frames/s
            [pose]                 # optional: world-to-camera rotation and translation
            R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
            t = [0, 0, 1.5]        # m

        Without ``[pose]`` the camera sits at the world origin looking along ``+z`` (a
        calibration does not know where the camera will stand); place it with
        :func:`pose_from_markers`.

        Parameters
        ----------
        path : str or pathlib.Path
            The TOML file.
        rate : float
            Frame rate of the video the camera takes (frames/s), when the file gives
            none.

        Returns
        -------
        Camera
            The camera.

        Raises
        ------
        ConfigError
            For an unreadable file, invalid TOML, an unknown section or key, a missing key,
            a ``K`` that is not a 3 x 3 pinhole matrix, ``dist`` not five finite numbers or
            a bad image size, pose or ``rms_px``; the message names the file and the key.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> f = pathlib.Path(tempfile.mkdtemp()) / "camera.toml"
        >>> cam = Camera(np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]), np.eye(3),
        ...              [0, 0, 1.0], 640, 480, dist=[-0.15, 0.02, 0, 0, 0])
        >>> _ = f.write_text(cam.to_toml(pose=True))
        >>> back = Camera.from_toml(f)
        >>> back.dist.tolist(), back.width, back.t.tolist()
        ([-0.15, 0.02, 0.0, 0.0, 0.0], 640, [0.0, 0.0, 1.0])
        """
        data = _read_toml(path)
        src = str(path)
        for section in data:
            if section not in _CAMERA_KEYS:
                raise ConfigError(
                    f"{src}: [{section}]: unknown section; a camera file has "
                    + ", ".join(f"[{k}]" for k in _CAMERA_KEYS)
                )
            if not isinstance(data[section], dict):
                raise ConfigError(f"{src}: {section}: must be a [{section}] table")
            for key in data[section]:
                if key not in _CAMERA_KEYS[section]:
                    raise ConfigError(
                        f"{src}: [{section}] {key}: unknown key; keys of [{section}]: "
                        + ", ".join(_CAMERA_KEYS[section])
                    )
        if "camera" not in data:
            raise ConfigError(f"{src}: [camera]: missing section; run wingrom calibrate")
        c = data["camera"]
        for key in ("width", "height", "K", "dist"):
            if key not in c:
                raise ConfigError(f"{src}: [camera] {key}: missing; the camera file needs it")
        width = _toml_int(c["width"], src, "camera", "width")
        height = _toml_int(c["height"], src, "camera", "height")
        K = _toml_array(c["K"], (3, 3), src, "camera", "K", "a 3 x 3 list [[fx, 0, cx], ...]")
        dist = _toml_array(c["dist"], (5,), src, "camera", "dist", "5 numbers k1, k2, p1, p2, k3")
        for key in ("rms_px",):
            if key in c:
                v = _toml_array(c[key], (), src, "camera", key, "a number of pixels")
                if v < 0:
                    raise ConfigError(f"{src}: [camera] {key}: must be >= 0, got {float(v)}")
        if "images_used" in c:
            _toml_int(c["images_used"], src, "camera", "images_used")
        if "rate" in c:
            rate = _toml_array(c["rate"], (), src, "camera", "rate", "a frame rate (frames/s)")
        R, t = np.eye(3), np.zeros(3)
        if "pose" in data:
            p = data["pose"]
            for key in ("R", "t"):
                if key not in p:
                    raise ConfigError(f"{src}: [pose] {key}: missing; give both R and t")
            R = _toml_array(p["R"], (3, 3), src, "pose", "R", "a 3 x 3 rotation matrix")
            t = _toml_array(p["t"], (3,), src, "pose", "t", "3 numbers (m)")
        try:
            return cls(K, R, t, width, height, rate, dist=dist)
        except WingromError as exc:
            key = str(exc).split(":", 1)[0]
            section = "pose" if key in ("R", "t") else "camera"
            raise ConfigError(f"{src}: [{section}] {exc}") from exc

    def to_toml(self, *, pose: bool = False, extra: dict[str, float | int] | None = None) -> str:
        """The camera file's text (what :meth:`from_toml` reads back exactly).

        Parameters
        ----------
        pose : bool
            Also write the ``[pose]`` section (``R``, ``t``).
        extra : dict, optional
            Further ``[camera]`` entries: ``rms_px``, ``images_used`` and ``rate``.

        Returns
        -------
        str
            TOML text; floats are written with 17 significant digits (exact round trip).

        Raises
        ------
        ConfigError
            For an ``extra`` key other than ``rms_px``, ``images_used`` or ``rate``.

        Examples
        --------
        >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0), width=64, height=48)
        >>> print(cam.to_toml().splitlines()[1])
        width = 64
        """
        extra = dict(extra or {})
        bad = [k for k in extra if k not in ("rms_px", "images_used", "rate")]
        if bad:
            raise ConfigError(f"extra: {bad[0]}: not a [camera] key; use rms_px, images_used, rate")
        num, mat = _toml_float, _toml_matrix

        lines = [
            "[camera]",
            f"width = {int(self.width)}",
            f"height = {int(self.height)}",
            f"K = {mat(self.K)}",
            "dist = [" + ", ".join(num(x) for x in self.dist) + "]  # k1, k2, p1, p2, k3",
        ]
        if "rms_px" in extra:
            lines.append(f"rms_px = {num(extra['rms_px'])}")
        if "images_used" in extra:
            lines.append(f"images_used = {int(extra['images_used'])}")
        if "rate" in extra:
            lines.append(f"rate = {num(extra['rate'])}")
        if pose:
            lines += ["", "[pose]", f"R = {mat(self.R)}", f"t = [{', '.join(map(num, self.t))}]"]
        return "\n".join(lines) + "\n"


_CAMERA_KEYS = {
    "camera": ("width", "height", "K", "dist", "rms_px", "images_used", "rate"),
    "pose": ("R", "t"),
}


def _read_toml(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise ConfigError(f"{p}: no camera file there; run wingrom calibrate") from exc
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read the camera file ({exc.strerror})") from exc
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: is not a UTF-8 text file; a camera file is TOML") from exc
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from exc


def _toml_int(v: Any, src: str, section: str, key: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise ConfigError(f"{src}: [{section}] {key}: must be a positive integer, got {v!r}")
    return v


def _toml_array(v: Any, shape: tuple[int, ...], src: str, section: str, key: str, what: str) -> Any:
    where = f"{src}: [{section}] {key}"
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: must be {what}, got {v!r}") from exc
    if a.shape != shape or isinstance(v, bool) or a.dtype == object:
        raise ConfigError(f"{where}: must be {what}, got {v!r}")
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"{where}: must be finite, got {v!r}")
    return a if shape else float(a)


def _toml_float(x: float) -> str:
    return repr(float(x))  # shortest text that reads back to the same double


def _toml_matrix(M: np.ndarray) -> str:
    return "[" + ", ".join("[" + ", ".join(map(_toml_float, row)) + "]" for row in M) + "]"


def _distort(xn: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """OpenCV's distortion of normalised coordinates ``(N, 2)``."""
    k1, k2, p1, p2, k3 = dist
    x, y = xn[:, 0], xn[:, 1]
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xy = x * y
    return np.column_stack(
        [
            x * radial + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * xy,
        ]
    )


def _distortion_jacobian(xn: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """``d distort / d (x', y')`` at normalised coordinates ``(N, 2)``: ``(N, 2, 2)``."""
    k1, k2, p1, p2, k3 = dist
    x, y = xn[:, 0], xn[:, 1]
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2)  # d radial / d r2
    J = np.empty((xn.shape[0], 2, 2))
    J[:, 0, 0] = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x
    J[:, 0, 1] = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
    J[:, 1, 0] = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
    J[:, 1, 1] = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x
    return J


def check_image_size(
    camera: Camera, shape: tuple[int, int], source: str, *, camera_file: str = "the camera"
) -> None:
    """Refuse frames whose size is not the camera's (a calibration holds at one size only).

    Parameters
    ----------
    camera : Camera
        The camera (e.g. from :meth:`Camera.from_toml`).
    shape : tuple of int
        ``(height, width)`` of the frames, px (``frame.shape[:2]``).
    source : str
        Where the frames come from (a video file), for the message.
    camera_file : str
        Where the camera comes from, for the message.

    Raises
    ------
    ConfigError
        When the sizes differ; the message names both sources and both sizes.

    Examples
    --------
    >>> cam = Camera.looking_at((0, 0, -2.0), (0, 0, 0), (0, 1, 0), width=640, height=480)
    >>> check_image_size(cam, (480, 640), "run1.avi")
    >>> check_image_size(cam, (720, 1280), "run1.avi", camera_file="camera.toml")
    Traceback (most recent call last):
    ...
    wingrom.errors.ConfigError: run1.avi: frames are 1280 x 720 px but camera.toml [camera] ...
    """
    h, w = (int(x) for x in shape[:2])
    if (w, h) != (camera.width, camera.height):
        raise ConfigError(
            f"{source}: frames are {w} x {h} px but {camera_file} [camera] width, height "
            f"are {camera.width} x {camera.height}; calibrate the camera at the video's "
            "resolution (or give the camera file of this video)"
        )


def pose_from_markers(
    camera: Camera, object_points: Any, image_points: Any
) -> tuple[Camera, float]:
    """The camera's pose from known 3-D points (markers at rest) and their pixels.

    ``cv2.solvePnP`` with the SQPnP solver (a global solution, planar point sets
    included; Terzakis and Lourakis 2020), refined by Levenberg-Marquardt on the pixel
    reprojection error (``cv2.solvePnPRefineLM``), with the camera's ``K`` and ``dist``.
    Markers with a NaN pixel (not found in the frame) are left out.

    Parameters
    ----------
    camera : Camera
        Intrinsics ``K``, ``dist``, size and rate; its pose is ignored.
    object_points : array_like, shape (n, 3)
        World positions of the markers at rest (m), e.g. from ``Wing.markers``.
    image_points : array_like, shape (n, 2)
        Their pixels in the first frame; NaN for a marker not found.

    Returns
    -------
    camera : Camera
        ``camera`` with the estimated ``R`` and ``t``.
    rms_px : float
        Root-mean-square reprojection error over the markers used, px.

    Raises
    ------
    ShapeError
        For arrays of the wrong shapes or different lengths.
    EstimationError
        For fewer than four markers with pixels, a ``K`` with skew (outside OpenCV's model),
        or a pose that puts a marker behind the camera.

    References
    ----------
    Terzakis, G. and Lourakis, M. (2020) A consistently fast and globally optimal solution
    to the perspective-n-point problem. ECCV 2020, 478-494.

    Examples
    --------
    >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
    >>> true = Camera.looking_at((0.2, -1.5, 0.6), (0, 0, 0), width=640, height=480)
    >>> true = replace(true, K=K, dist=np.array([-0.15, 0.0, 0.0, 0.0, 0.0]))
    >>> P = np.array([[x, y, 0.0] for x in (-0.2, 0.0, 0.2) for y in (-0.1, 0.1)])
    >>> cam, rms = pose_from_markers(true, P, true.project(P))
    >>> bool(rms < 1e-6), bool(np.allclose(cam.t, true.t, atol=1e-6))
    (True, True)
    """
    P = real_matrix(object_points, "object_points")
    px = np.asarray(image_points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3:
        raise ShapeError(f"object_points: expected shape (n, 3), got {P.shape}")
    if px.shape != (P.shape[0], 2):
        raise ShapeError(
            f"image_points: expected shape ({P.shape[0]}, 2) like object_points, got {px.shape}"
        )
    if camera.K[0, 1] != 0:
        raise EstimationError("camera.K: has a skew term, which OpenCV's model lacks; set it to 0")
    ok = np.isfinite(px).all(axis=1)
    if ok.sum() < 4:
        raise EstimationError(
            f"image_points: {int(ok.sum())} markers have pixels; the pose needs at least 4 "
            "found in the frame"
        )
    obj, img = P[ok].reshape(-1, 1, 3), px[ok].reshape(-1, 1, 2)
    found, rvec, tvec = cv2.solvePnP(obj, img, camera.K, camera.dist, flags=cv2.SOLVEPNP_SQPNP)
    if not found:
        raise EstimationError("image_points: no camera pose fits these markers and pixels")
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
    rvec, tvec = cv2.solvePnPRefineLM(obj, img, camera.K, camera.dist, rvec, tvec, criteria=crit)
    R = cv2.Rodrigues(rvec)[0]
    # re-orthonormalise: Rodrigues' float rounding must pass the rotation check
    U, _, Vt = np.linalg.svd(R)
    out = replace(camera, R=U @ Vt, t=tvec.reshape(3))
    try:
        res = out.project(P[ok]) - px[ok]
    except BehindCameraError as exc:
        raise EstimationError(
            "image_points: the fitted pose puts markers behind the camera; check that the "
            "pixels belong to these markers"
        ) from exc
    return out, float(math.sqrt(np.mean(np.sum(res**2, axis=1))))


def default_camera(wing: Any, rate: float = 500.0) -> Camera:
    """A camera ahead of and above the wing, seeing the whole span at 1280 x 1024.

    Parameters
    ----------
    wing : Wing
        The wing (only its span stations ``y`` are used).
    rate : float
        Frame rate (frames/s).

    Returns
    -------
    Camera
        Focal length 1100 px, 1.6 m ahead of and 0.9 m above mid-span.

    Raises
    ------
    WingromError
        For a non-positive ``rate``.

    Examples
    --------
    >>> from wingrom.aero import Wing
    >>> cam = default_camera(Wing.paper(n_sections=2), rate=250.0)
    >>> cam.rate, cam.width
    (250.0, 1280)
    """
    span = float(np.max(wing.y))
    return Camera.looking_at(
        eye=(-1.6, span / 2, 0.9), target=(0.0, span / 2, 0.0), focal_px=1100.0, rate=rate
    )


def pixel_names(n_markers: int) -> list[str]:
    """Output names of the pixel coordinates in marker order.

    Parameters
    ----------
    n_markers : int
        Number of markers.

    Returns
    -------
    list of str
        ``u_1, v_1, u_2, v_2, ...``.

    Examples
    --------
    >>> pixel_names(2)
    ['u_1', 'v_1', 'u_2', 'v_2']
    """
    return [f"{c}_{k + 1}" for k in range(n_markers) for c in ("u", "v")]


def camera_model(
    sys: StateSpace,
    camera: Camera,
    base: Any,
    marker_outputs: list[str],
    keep: tuple[str, ...] = (),
) -> tuple[StateSpace, np.ndarray]:
    """The model as the camera sees it: outputs are pixels, plus ``keep`` outputs.

    ``pixels ≈ z0 + C_px x + D_px u`` exactly linearised at the undeformed marker
    positions ``base``: ``C_px = J C_m``, ``D_px = J D_m`` with ``J`` the block-diagonal
    projection Jacobian and ``C_m`` the rows of ``sys`` named by ``marker_outputs``.
    Reducing ``cam_sys`` targets exactly what the camera measures.

    Parameters
    ----------
    sys : StateSpace
        The structural model with marker displacement outputs.
    camera : Camera
        The camera.
    base : array_like, shape (n_markers, 3)
        Undeformed marker positions (m), e.g. from :meth:`wingrom.aero.Wing.markers`.
    marker_outputs : list of str
        The x, y, z displacement output of each marker, in ``base`` order.
    keep : tuple of str
        Further outputs of ``sys`` appended unchanged (e.g. ``"tip_heave"``).

    Returns
    -------
    cam_sys : StateSpace
        Same states and inputs as ``sys``; outputs :func:`pixel_names` then ``keep``.
    z0 : ndarray, shape (2 n_markers,)
        Pixels of the undeformed markers.

    Raises
    ------
    ShapeError
        For ``marker_outputs`` not three per marker or names that are not outputs of ``sys``.

    References
    ----------
    The paper's Sec. II.A (camera measurements as the filter's observation model).

    Examples
    --------
    >>> from wingrom.aero import Wing
    >>> wing = Wing.paper(n_sections=2)
    >>> names, P = wing.markers()
    >>> sys = wing.state_space(20.0, outputs=[*names, "tip_heave"])
    >>> cam_sys, z0 = camera_model(sys, default_camera(wing), P, names, keep=("tip_heave",))
    >>> cam_sys.noutputs, z0.shape
    (9, (8,))
    """
    base = real_matrix(base, "base")
    nm = base.shape[0]
    if len(marker_outputs) != 3 * nm:
        raise ShapeError(f"marker_outputs: need 3 per marker ({3 * nm}), got {len(marker_outputs)}")
    missing = [o for o in (*marker_outputs, *keep) if o not in sys.output_names]
    if missing:
        raise ShapeError(f"marker_outputs: {missing[:3]} are not outputs of sys")
    idx = [sys.output_names.index(o) for o in marker_outputs]
    J = camera.jacobian(base)  # (nm, 2, 3)
    Cm = sys.C[idx].reshape(nm, 3, sys.n)
    Dm = sys.D[idx].reshape(nm, 3, sys.ninputs)
    C = np.einsum("kij,kjn->kin", J, Cm).reshape(2 * nm, sys.n)
    D = np.einsum("kij,kjn->kin", J, Dm).reshape(2 * nm, sys.ninputs)
    kidx = [sys.output_names.index(o) for o in keep]
    cam = StateSpace(
        sys.A,
        sys.B,
        np.vstack([C, sys.C[kidx]]),
        np.vstack([D, sys.D[kidx]]),
        state_names=sys.state_names,
        input_names=sys.input_names,
        output_names=[*pixel_names(nm), *keep],
    )
    cam.meta.update(sys.meta)
    return cam, camera.project(base).reshape(-1)


def measure(
    camera: Camera,
    base: Any,
    displacement: Any,
    *,
    noise_px: float = 0.1,
    quantum_px: float | None = None,
    dropout: float = 0.0,
    burst_rate: float = 0.0,
    burst_length: float = 0.05,
    occlusions: Any = (),
    seed: int | None = 0,
) -> np.ndarray:
    """Simulated pixel measurements of moving markers, NaN where missing.

    Parameters
    ----------
    camera : Camera
        The camera (its ``rate`` is the sample rate of ``displacement``).
    base : array_like, shape (n_markers, 3)
        Undeformed marker positions (m).
    displacement : array_like, shape (N, n_markers, 3)
        Marker displacements (m) at the frame rate.
    noise_px : float
        Standard deviation of isotropic Gaussian pixel noise.
    quantum_px : float, optional
        Round the pixels to this grid (e.g. 1/8 px for a sub-pixel detector).
    dropout : float
        Probability in ``[0, 1)`` that a marker is missed in a frame, independently.
    burst_rate : float
        Rate (1/s per marker) of Gilbert-Elliott bursts of consecutive misses.
    burst_length : float
        Mean length of a burst (s).
    occlusions : sequence of (float, float)
        ``(start_s, duration_s)`` intervals in which every marker is hidden.
    seed : int or None
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    ndarray, shape (N, 2 n_markers)
        ``u, v`` per marker; NaN for a missed marker, one outside the image or one beyond
        the lens's :attr:`Camera.max_radius`.

    Raises
    ------
    ShapeError
        For ``displacement`` of the wrong shape.
    WingromError
        For non-finite displacements or a bad ``noise_px``, ``quantum_px``, ``dropout``,
        ``burst_rate`` or ``burst_length``.

    Examples
    --------
    >>> from wingrom.aero import Wing
    >>> wing = Wing.paper(n_sections=2)
    >>> _, P = wing.markers()
    >>> z = measure(default_camera(wing), P, np.zeros((5, 4, 3)), dropout=0.5, seed=1)
    >>> z.shape, bool(np.isnan(z).any())
    ((5, 8), True)
    """
    base = real_matrix(base, "base")
    d = np.asarray(displacement, dtype=float)
    if d.ndim != 3 or d.shape[1:] != base.shape:
        raise ShapeError(f"displacement: expected shape (N, {base.shape[0]}, 3), got {d.shape}")
    if not np.all(np.isfinite(d)):
        raise WingromError("displacement: contains NaN or Inf")
    noise_px = positive_float(noise_px, "noise_px", allow_zero=True)
    if not 0 <= dropout < 1:
        raise WingromError(f"dropout: must lie in [0, 1), got {dropout}")
    N, nm = d.shape[0], base.shape[0]
    if seed is not None:
        seed = integer(seed, "seed", low=0)
    rng = np.random.default_rng(seed)
    pts = (base[None] + d).reshape(-1, 3)
    px = camera.project(pts).reshape(N, nm, 2)
    folded = np.zeros((N, nm), dtype=bool)
    if camera.distorted:  # beyond the lens's fold a point has no image of its own
        Pc = pts @ camera.R.T + camera.t
        r = np.hypot(Pc[:, 0], Pc[:, 1]) / Pc[:, 2]
        folded = (r > camera.max_radius).reshape(N, nm)
    px = px + noise_px * rng.standard_normal(px.shape)
    if quantum_px is not None:
        q = positive_float(quantum_px, "quantum_px")
        px = np.round(px / q) * q
    missing = rng.random((N, nm)) < dropout
    if burst_rate > 0:
        dt = 1.0 / camera.rate
        p_enter = positive_float(burst_rate, "burst_rate") * dt
        p_leave = min(1.0, dt / positive_float(burst_length, "burst_length"))
        state = np.zeros(nm, dtype=bool)
        for k in range(N):  # a two-state chain per marker; vectorised over markers
            r = rng.random(nm)
            state = np.where(state, r >= p_leave, r < p_enter)
            missing[k] |= state
    t = np.arange(N) / camera.rate
    for start, dur in occlusions:
        missing[(t >= start) & (t < start + dur)] = True
    outside = (px[..., 0] < 0) | (px[..., 0] >= camera.width)
    outside |= (px[..., 1] < 0) | (px[..., 1] >= camera.height)
    px[missing | outside | folded] = np.nan
    return px.reshape(N, 2 * nm)
