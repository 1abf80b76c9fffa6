"""Inputs of the experiment commands: wing file, camera file, ``tracks.csv``, camera pose.

The wing and camera files are read by the library's public readers
(:meth:`wingrom.aero.Wing.from_toml`, :meth:`wingrom.estimation.Camera.from_toml`) and
the camera is posed by :func:`wingrom.estimation.camera.pose_from_markers`; this module
names the command-line flag in their messages (:func:`load_wing`, :func:`load_camera`,
:func:`camera_pose`) and reads ``tracks.csv`` (:func:`read_tracks`).
"""

from __future__ import annotations

import csv
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import estimation as est
from ..aero import Wing
from ..aero.specs import Marker
from ..errors import FileFormatError, WingromError
from ..lti.system import StateSpace


@dataclass(frozen=True)
class WingFile:
    """A wing with its markers and structural damping.

    Attributes
    ----------
    wing : Wing
        The structural and aerodynamic model.
    markers : dict
        Marker name -> ``(y, chord_fraction)``.
    damping : str
        ``"modal"`` or ``"asjes"``.
    zeta : float
        Structural damping ratio.
    source : str
        The file (for messages).

    Examples
    --------
    >>> wf = WingFile(Wing.paper(n_sections=2), {"m1": (0.5, 0.0)}, "modal", 0.02, "w")
    >>> wf.names
    ['m1']
    """

    wing: Wing
    markers: dict[str, tuple[float, float]]
    damping: str
    zeta: float
    source: str

    @property
    def names(self) -> list[str]:
        """Marker names in file order.

        Returns
        -------
        list of str
            The names.

        Examples
        --------
        >>> WingFile(Wing.paper(n_sections=2), {"a": (0.5, 0.0)}, "modal", 0.0, "w").names
        ['a']
        """
        return list(self.markers)

    @property
    def laid_out(self) -> Wing:
        """The wing carrying :attr:`markers` as its marker layout.

        Returns
        -------
        Wing
            :attr:`wing` itself when its layout already is the file's markers.

        Examples
        --------
        >>> wf = WingFile(Wing.paper(n_sections=2), {"a": (0.5, 0.0)}, "modal", 0.0, "w")
        >>> wf.laid_out.marker_names
        ['a']
        """
        layout = tuple(Marker(n, y, cf) for n, (y, cf) in self.markers.items())
        if self.wing.marker_layout == layout:
            return self.wing
        return replace(self.wing, marker_layout=layout)

    def base(self, names: list[str] | None = None) -> np.ndarray:
        """Rest positions (wing frame, m) of the markers ``names``.

        ``x = chord_fraction * chord - b (1 + a)`` (aft from the elastic axis), ``y`` the
        span station, ``z = 0`` (:meth:`Wing.markers <wingrom.aero.Wing.markers>`).

        Parameters
        ----------
        names : list of str, optional
            Markers (default all).

        Returns
        -------
        ndarray, shape (n, 3)
            The positions.

        Examples
        --------
        >>> w = Wing.paper(n_sections=2)
        >>> WingFile(w, {"a": (0.5, 0.0)}, "modal", 0.0, "w").base().tolist()
        [[-0.0625, 0.5, 0.0]]
        """
        names = self.names if names is None else names
        _, P = self.laid_out.markers()
        return P[[self.names.index(n) for n in names]]

    def marker_system(
        self, V: float, rho: float, names: list[str] | None = None, *, zeta: float | None = None
    ) -> StateSpace:
        """The aeroelastic model at ``V`` with the x, y, z displacements of the markers.

        The wing's marker outputs (:meth:`Wing.state_space
        <wingrom.aero.Wing.state_space>`): a marker between two nodes moves as the
        linear interpolation of their heave, pitch, surge, sway and yaw (the root is
        clamped).

        Parameters
        ----------
        V : float
            Airspeed (m/s).
        rho : float
            Air density (kg/m^3).
        names : list of str, optional
            Markers (default all).
        zeta : float, optional
            Structural damping ratio (default the file's).

        Returns
        -------
        StateSpace
            Inputs ``"forces"``; outputs ``<name>_x, <name>_y, <name>_z`` per marker.

        Examples
        --------
        >>> w = Wing.paper(n_sections=2)
        >>> wf = WingFile(w, {"a": (float(w.y[-1]), 0.0)}, "modal", 0.02, "w")
        >>> sys = wf.marker_system(20.0, 1.225)
        >>> ref = w.state_space(20.0, inputs="forces", outputs=["le_z_2"])
        >>> bool(np.allclose(sys.C[2], ref.C[0]))
        True
        """
        names = self.names if names is None else names
        return self.laid_out.state_space(
            V,
            rho,
            damping=self.damping,
            zeta=self.zeta if zeta is None else zeta,
            inputs="forces",
            outputs=[f"{n}_{c}" for n in names for c in "xyz"],
        )


def load_wing(path: str | Path) -> WingFile:
    """Read a wing file (:meth:`Wing.from_toml <wingrom.aero.Wing.from_toml>`) with its markers.

    Parameters
    ----------
    path : str or Path
        The file (TOML: ``[wing]`` and one ``[[marker]]`` table per marker; docs/wing.md).

    Returns
    -------
    WingFile
        The wing, its markers and damping.

    Raises
    ------
    FileFormatError
        For a missing or malformed file, an unknown or missing key, a marker outside the
        span or chord (the reader's message after ``--wing``), or fewer than three markers.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "wing.toml"
    >>> m = "".join(f'[[marker]]\\nname = "m{i}"\\ny = {i / 2}\\nchord_fraction = 0.0\\n'
    ...             for i in (1, 2, 3))
    >>> _ = p.write_text('[wing]\\nwing = "paper"\\nn_sections = 2\\n' + m)
    >>> load_wing(p).names
    ['m1', 'm2', 'm3']
    """
    p = Path(path)
    if not p.is_file():
        raise FileFormatError(f"--wing {p}: no such file; give a wing file (TOML)")
    try:
        wing = Wing.from_toml(p)
    except WingromError as exc:
        raise FileFormatError(f"--wing {exc}") from None
    if len(wing.marker_layout) < 3:
        raise FileFormatError(
            f"--wing {p}: needs at least 3 [[marker]] tables, got {len(wing.marker_layout)}"
        )
    markers = {m.name: (m.y, m.chord_fraction) for m in wing.marker_layout}
    return WingFile(wing, markers, wing.damping, wing.zeta, str(p))


@dataclass(frozen=True)
class CameraFile:
    """A calibrated camera as its file gives it: intrinsics, lens, size, maybe frame rate.

    Attributes
    ----------
    camera : Camera
        The camera (:meth:`Camera.from_toml <wingrom.estimation.Camera.from_toml>`);
        its pose is the file's (none: placed by :func:`camera_pose`).
    rms_px : float
        Calibration reprojection RMS (px); NaN when unknown.
    rate : float or None
        Frame rate (frames/s), when the file gives one.

    Examples
    --------
    >>> c = est.Camera(np.diag([500.0, 500.0, 1.0]), np.eye(3), np.zeros(3), 640, 480)
    >>> CameraFile(c, 0.1, None).width
    640
    """

    camera: est.Camera
    rms_px: float
    rate: float | None

    @property
    def K(self) -> np.ndarray:
        """Camera matrix.

        Returns
        -------
        ndarray, shape (3, 3)
            ``K``.

        Examples
        --------
        >>> c = est.Camera(np.diag([500.0, 500.0, 1.0]), np.eye(3), np.zeros(3))
        >>> CameraFile(c, 0.1, None).K[0, 0]
        np.float64(500.0)
        """
        return self.camera.K

    @property
    def dist(self) -> np.ndarray:
        """OpenCV distortion ``k1, k2, p1, p2, k3``.

        Returns
        -------
        ndarray, shape (5,)
            The coefficients.

        Examples
        --------
        >>> c = est.Camera(np.diag([500.0, 500.0, 1.0]), np.eye(3), np.zeros(3))
        >>> CameraFile(c, 0.1, None).dist.tolist()
        [0.0, 0.0, 0.0, 0.0, 0.0]
        """
        return self.camera.dist

    @property
    def width(self) -> int:
        """Image width (px).

        Returns
        -------
        int
            The width.

        Examples
        --------
        >>> c = est.Camera(np.diag([500.0, 500.0, 1.0]), np.eye(3), np.zeros(3), 640, 480)
        >>> CameraFile(c, 0.1, None).width
        640
        """
        return int(self.camera.width)

    @property
    def height(self) -> int:
        """Image height (px).

        Returns
        -------
        int
            The height.

        Examples
        --------
        >>> c = est.Camera(np.diag([500.0, 500.0, 1.0]), np.eye(3), np.zeros(3), 640, 480)
        >>> CameraFile(c, 0.1, None).height
        480
        """
        return int(self.camera.height)


def load_camera(path: str | Path) -> CameraFile:
    """Read a camera file (:meth:`Camera.from_toml <wingrom.estimation.Camera.from_toml>`).

    Parameters
    ----------
    path : str or Path
        The file (TOML ``[camera]``: width, height, K, dist, and optionally rms_px,
        images_used, rate; ``wingrom calibrate`` writes it).

    Returns
    -------
    CameraFile
        The camera with its calibration RMS and frame rate.

    Raises
    ------
    FileFormatError
        For a missing or malformed file or key (the reader's message after ``--camera``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "camera.toml"
    >>> _ = p.write_text("[camera]\\nwidth = 640\\nheight = 480\\n"
    ...                  "K = [[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]]\\n"
    ...                  "dist = [-0.1, 0, 0, 0, 0]\\n")
    >>> load_camera(p).dist[0]
    np.float64(-0.1)
    """
    p = Path(path)
    if not p.is_file():
        raise FileFormatError(f"--camera {p}: no such file; give a camera file (wingrom calibrate)")
    try:
        cam = est.Camera.from_toml(p)
    except WingromError as exc:
        raise FileFormatError(f"--camera {exc}") from None
    # the reader has checked these two optional numbers; the Camera keeps neither
    c = tomllib.loads(p.read_text(encoding="utf-8"))["camera"]
    rate = c.get("rate")
    return CameraFile(
        cam, float(c.get("rms_px", np.nan)), None if rate is None else float(cam.rate)
    )


@dataclass(frozen=True)
class Tracks:
    """Tracked marker pixels.

    Attributes
    ----------
    names : list of str
        Marker names.
    pixels : ndarray, shape (N, n, 2)
        ``(u, v)``; NaN where the marker was not tracked (``lost`` or ``gated``).
    status : ndarray of str, shape (N, n)
        ``ok``, ``gated`` or ``lost``.

    Examples
    --------
    >>> t = Tracks(["a"], np.zeros((2, 1, 2)), np.array([["ok"], ["lost"]]))
    >>> t.ok_fraction
    0.5
    """

    names: list[str]
    pixels: np.ndarray
    status: np.ndarray

    @property
    def ok_fraction(self) -> float:
        """Share of marker-frames tracked ``ok``.

        Returns
        -------
        float
            In [0, 1].

        Examples
        --------
        >>> Tracks(["a"], np.zeros((1, 1, 2)), np.array([["ok"]])).ok_fraction
        1.0
        """
        return float(np.mean(self.status == "ok"))


def read_tracks(path: str | Path, flag: str = "--tracks") -> Tracks:
    """Read ``tracks.csv`` (``frame,marker,u,v,status``, as ``wingrom track`` writes it).

    Only ``ok`` samples are kept; ``gated`` and ``lost`` ones become NaN (missing, not
    interpolated).

    Parameters
    ----------
    path : str or Path
        The file.
    flag : str
        The flag or key naming the file in messages.

    Returns
    -------
    Tracks
        Pixels and statuses per frame and marker.

    Raises
    ------
    FileFormatError
        For a missing file, missing columns, an unknown status or an incomplete grid.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "tracks.csv"
    >>> _ = p.write_text("frame,marker,u,v,status\\n0,a,1,2,ok\\n1,a,,,lost\\n")
    >>> read_tracks(p).pixels[:, 0, 0].tolist()
    [1.0, nan]
    """
    p = Path(path)
    src = f"{flag} {p}"
    if not p.is_file():
        raise FileFormatError(f"{src}: no such file; give the tracks.csv of wingrom track")
    with open(p, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    need = {"frame", "marker", "u", "v", "status"}
    if not rows or not need <= set(rows[0]):
        raise FileFormatError(f"{src}: needs columns frame,marker,u,v,status and rows")
    names = list(dict.fromkeys(r["marker"] for r in rows))
    col = {n: i for i, n in enumerate(names)}
    try:
        frames = np.array([int(r["frame"]) for r in rows])
    except ValueError:
        raise FileFormatError(f"{src}: column frame must hold integers") from None
    N = int(frames.max()) + 1
    if frames.min() < 0 or len(rows) != N * len(names):
        raise FileFormatError(f"{src}: needs one row per frame and marker ({N} x {len(names)})")
    px = np.full((N, len(names), 2), np.nan)
    st = np.full((N, len(names)), "lost", dtype=object)
    for k, r in zip(frames, rows, strict=True):
        s = r["status"]
        if s not in ("ok", "gated", "lost"):
            raise FileFormatError(f"{src}: frame {k}: status {s!r}; use ok, gated or lost")
        j = col[r["marker"]]
        st[k, j] = s
        if s == "ok":
            try:
                px[k, j] = float(r["u"]), float(r["v"])
            except ValueError:
                raise FileFormatError(f"{src}: frame {k}: u, v must be numbers") from None
    return Tracks(names, px, st.astype(str))


def undistort(pixels: np.ndarray, cam: CameraFile) -> np.ndarray:
    """Ideal pinhole pixels of distorted ones (NaN kept; :meth:`Camera.undistort`).

    Parameters
    ----------
    pixels : ndarray, shape (..., 2)
        Measured pixels.
    cam : CameraFile
        Intrinsics and distortion.

    Returns
    -------
    ndarray
        Same shape: the pixels an ideal camera with ``K`` would see.

    Examples
    --------
    >>> c = est.Camera(np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]), np.eye(3),
    ...                np.zeros(3), 640, 480)
    >>> undistort(np.array([[100.0, 50.0]]), CameraFile(c, 0.0, None)).round(6).tolist()
    [[100.0, 50.0]]
    """
    shape = pixels.shape
    return cam.camera.undistort(pixels.reshape(-1, 2)).reshape(shape)


def camera_pose(
    cam: CameraFile, base: np.ndarray, pixels: np.ndarray, rate: float
) -> tuple[est.Camera, float]:
    """The camera's pose from the markers' rest positions and their (distorted) pixels.

    :func:`~wingrom.estimation.camera.pose_from_markers` with the calibrated intrinsics
    and distortion; the camera returned is the posed pinhole, for undistorted pixels
    (:func:`undistort`).

    Parameters
    ----------
    cam : CameraFile
        Intrinsics.
    base : ndarray, shape (n, 3)
        Rest positions in the wing frame (m).
    pixels : ndarray, shape (n, 2)
        Their pixels at rest (e.g. the mean over a run).
    rate : float
        Frame rate (frames/s).

    Returns
    -------
    camera : Camera
        The pinhole camera (``K``, pose, no distortion) for undistorted pixels.
    rms_px : float
        Reprojection RMS of the markers through the lens (px).

    Raises
    ------
    EstimationError
        For fewer than 4 markers with pixels or a failed solve.

    Examples
    --------
    >>> c = est.Camera.looking_at((-1.0, 0.5, 0.8), (0.0, 0.5, 0.0), focal_px=500.0,
    ...                           width=640, height=480)
    >>> P = np.array([[0.0, 0.2, 0], [0.1, 0.4, 0], [-0.05, 0.8, 0], [0.1, 1.0, 0]])
    >>> cam, rms = camera_pose(CameraFile(c, 0.0, None), P, c.project(P), 100.0)
    >>> bool(rms < 1e-6)
    True
    """
    posed, rms = est.pose_from_markers(replace(cam.camera, rate=rate), base, pixels)
    return replace(posed, dist=np.zeros(5)), rms


def check_markers(names: list[str], wf: WingFile, flag: str) -> None:
    """Refuse markers that the wing file does not define.

    Parameters
    ----------
    names : list of str
        Markers of a tracks or INIT file.
    wf : WingFile
        The wing file.
    flag : str
        The flag and file named in the message.

    Raises
    ------
    FileFormatError
        Naming the unknown markers.

    Examples
    --------
    >>> wf = WingFile(Wing.paper(n_sections=2), {"a": (0.5, 0.0)}, "modal", 0.0, "w.toml")
    >>> check_markers(["b"], wf, "--tracks t.csv")
    Traceback (most recent call last):
    ...
    wingrom.errors.FileFormatError: --tracks t.csv: markers ['b'] are not in the wing ...
    """
    unknown = [n for n in names if n not in wf.markers]
    if unknown:
        raise FileFormatError(
            f"{flag}: markers {unknown} are not in the wing file {wf.source}; "
            f"its markers are {wf.names}"
        )
