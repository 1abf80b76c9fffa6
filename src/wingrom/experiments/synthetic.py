"""A synthetic wind-tunnel campaign: a wing file, a camera, and runs under turbulence.

Used by ``scripts/synthetic_campaign.py`` and the tests: the wing's marker motion under
random forces (:func:`simulate_markers`), its pixels through a camera with lens distortion
(:func:`project`, :func:`lens_camera`), checkerboard images rendered through that lens
(:func:`write_board_images`), and the files the experiment commands read.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path

import numpy as np

from .. import estimation as est
from ..aero import gust
from ..files import write_text
from ..lti.simulate import simulate
from .inputs import WingFile

#: A uniform wing unlike the presets: 1.2 m semi-span, 0.2 m chord, c.g. aft.
WING_TOML = """[wing]
wing = "uniform"
semispan = 1.2
chord = 0.2
n_sections = 6
a = -0.2
x_alpha = 0.4
mass = 1.5
I_alpha = 0.01
EI_flap = 400.0
EI_chord = 30000.0
GJ = 100.0
EA = 2.0e7
damping = "modal"
zeta = 0.02
"""

#: Markers at three span stations, leading and trailing edge.
MARKERS = [
    (f"{e}{k}", y, cf)
    for k, y in enumerate((0.4, 0.8, 1.2), 1)
    for e, cf in (("le", 0.05), ("te", 0.95))
]


def wing_toml() -> str:
    """The wing file text of the synthetic campaign.

    Returns
    -------
    str
        TOML with ``[wing]`` and six ``[[marker]]`` tables.

    Examples
    --------
    >>> wing_toml().count("[[marker]]")
    6
    """
    text = WING_TOML
    for name, y, cf in MARKERS:
        text += f'\n[[marker]]\nname = "{name}"\ny = {y}\nchord_fraction = {cf}\n'
    return text


def camera(width: int = 640, height: int = 480, rate: float = 200.0) -> est.Camera:
    """The campaign's camera: ahead of and above mid-span, the whole wing in view.

    Parameters
    ----------
    width, height : int
        Image size (px).
    rate : float
        Frame rate (frames/s).

    Returns
    -------
    Camera
        Focal length ``0.75 width`` px.

    Examples
    --------
    >>> camera().width
    640
    """
    return est.Camera.looking_at(
        eye=(-1.3, 0.65, 0.9),
        target=(0.0, 0.65, 0.0),
        focal_px=0.75 * width,
        width=width,
        height=height,
        rate=rate,
    )


#: The lens of the synthetic campaign's camera (OpenCV ``k1, k2, p1, p2, k3``): barrel
#: distortion of a short lens, with a little decentring.
LENS_DIST = np.array([-0.15, 0.05, 5e-4, -3e-4, 0.0])


def lens_camera(width: int = 640, height: int = 480, rate: float = 200.0) -> est.Camera:
    """:func:`camera` with unequal focal lengths, an offset centre and :data:`LENS_DIST`.

    The camera the synthetic campaign is filmed with: ``fx = 0.75 width``,
    ``fy = 0.996 fx``, principal point 2 px right of and 4 px above the image centre.

    Parameters
    ----------
    width, height : int
        Image size (px).
    rate : float
        Frame rate (frames/s).

    Returns
    -------
    Camera
        Posed as :func:`camera`, with ``dist = LENS_DIST``.

    Examples
    --------
    >>> c = lens_camera()
    >>> float(c.dist[0]), float(c.K[0, 2])
    (-0.15, 322.0)
    """
    c = camera(width, height, rate)
    K = c.K.copy()
    K[1, 1] *= 0.996
    K[0, 2] += 2.0
    K[1, 2] -= 4.0
    return replace(c, K=K, dist=LENS_DIST.copy())


def write_board_images(
    folder: str | Path,
    cam: est.Camera,
    n: int,
    *,
    board: tuple[int, int] = (9, 6),
    square: float = 0.025,
    noise: float = 1.5,
    seed: int = 0,
) -> list[Path]:
    """Render ``n`` views of a checkerboard through ``cam``'s lens as PNG files.

    :func:`~wingrom.vision.calibration.board_poses` places the board,
    :func:`~wingrom.vision.calibration.render_board` draws it; the images are what
    ``wingrom calibrate`` reads.

    Parameters
    ----------
    folder : str or Path
        Existing folder.
    cam : Camera
        Intrinsics, lens and image size (its pose is ignored).
    n : int
        Number of images.
    board : tuple of int
        Inner corners ``(columns, rows)``.
    square : float
        Side of a square (m).
    noise : float
        Sensor noise (grey levels).
    seed : int
        Seed of the views and the noise.

    Returns
    -------
    list of Path
        ``board_00.png`` ...

    Raises
    ------
    FileFormatError
        If OpenCV cannot encode an image.

    Examples
    --------
    >>> import tempfile
    >>> c = replace(lens_camera(160, 120), dist=np.zeros(5))
    >>> [p.name for p in write_board_images(tempfile.mkdtemp(), c, 1, board=(4, 3))]
    ['board_00.png']
    """
    import cv2

    from ..errors import FileFormatError
    from ..files import write_with
    from ..vision.calibration import board_poses, render_board

    folder = Path(folder)
    out = []
    for k, view in enumerate(board_poses(cam, board, square, n, seed=seed)):
        img = render_board(view, board, square, noise=noise, seed=1000 * seed + k)
        ok, buf = cv2.imencode(".png", img)
        if not ok:
            raise FileFormatError(f"folder: OpenCV cannot encode board image {k} as PNG")
        data = buf.tobytes()
        out.append(write_with(folder / f"board_{k:02d}.png", lambda fh, b=data: fh.write(b)))
    return out


def camera_toml(cam: est.Camera, dist: np.ndarray, rms_px: float = 0.0) -> str:
    """A camera file for ``cam``'s intrinsics, ``dist`` and frame rate (:meth:`Camera.to_toml`).

    Parameters
    ----------
    cam : Camera
        The camera.
    dist : ndarray, shape (5,)
        OpenCV distortion coefficients.
    rms_px : float
        Calibration RMS to record.

    Returns
    -------
    str
        TOML ``[camera]``.

    Examples
    --------
    >>> "dist" in camera_toml(camera(), np.zeros(5))
    True
    """
    return replace(cam, dist=dist).to_toml(extra={"rms_px": rms_px, "rate": cam.rate})


def simulate_markers(
    wf: WingFile, V: float, rho: float, duration: float, rate: float, seed: int
) -> np.ndarray:
    """Marker displacements under random forces and moments (held white noise).

    Parameters
    ----------
    wf : WingFile
        The wing and markers.
    V, rho : float
        Airspeed (m/s) and density (kg/m^3).
    duration : float
        Record length (s).
    rate : float
        Sample rate (Hz).
    seed : int
        Seed of the excitation.

    Returns
    -------
    ndarray, shape (N, n_markers, 3)
        Displacements (m).

    Examples
    --------
    >>> from wingrom.aero import Wing
    >>> wf = WingFile(Wing.paper(n_sections=2), {"a": (1.0, 0.0)}, "modal", 0.02, "w")
    >>> simulate_markers(wf, 20.0, 1.225, 0.1, 100.0, 0).shape
    (10, 1, 3)
    """
    sys = wf.marker_system(V, rho)
    sig = gust.wing_force_sigmas(wf.wing.n_nodes, 10.0, 1.0)
    _, u = gust.gaussian(sys.ninputs, duration, rate, sig, seed=seed)
    y = simulate(sys, u, 1.0 / rate)
    return y.reshape(y.shape[0], -1, 3)


def project(cam: est.Camera, dist: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Pixels of world points through ``cam`` with OpenCV lens distortion ``dist``.

    :meth:`Camera.project <wingrom.estimation.Camera.project>` of ``cam`` with ``dist``.

    Parameters
    ----------
    cam : Camera
        Pinhole camera (intrinsics and pose).
    dist : ndarray, shape (5,)
        ``k1, k2, p1, p2, k3``.
    points : ndarray, shape (..., 3)
        World points (m).

    Returns
    -------
    ndarray, shape (..., 2)
        Distorted pixels.

    Examples
    --------
    >>> c = camera()
    >>> P = np.array([[0.0, 0.65, 0.0]])
    >>> bool(np.allclose(project(c, np.zeros(5), P), c.project(P)))
    True
    """
    px = replace(cam, dist=np.asarray(dist, float)).project(points.reshape(-1, 3))
    return px.reshape(*points.shape[:-1], 2)


def tracks_text(names: list[str], pixels: np.ndarray) -> str:
    """``tracks.csv`` text of pixel tracks (NaN written as lost).

    Parameters
    ----------
    names : list of str
        Marker names.
    pixels : ndarray, shape (N, n, 2)
        Pixels.

    Returns
    -------
    str
        ``frame,marker,u,v,status`` rows.

    Examples
    --------
    >>> print(tracks_text(["a"], np.array([[[1.0, 2.0]], [[np.nan, np.nan]]])), end="")
    frame,marker,u,v,status
    0,a,1.0000,2.0000,ok
    1,a,,,lost
    """
    lines = ["frame,marker,u,v,status"]
    for k in range(pixels.shape[0]):
        for j, n in enumerate(names):
            u, v = pixels[k, j]
            if np.isfinite(u) and np.isfinite(v):
                lines.append(f"{k},{n},{u:.4f},{v:.4f},ok")
            else:
                lines.append(f"{k},{n},,,lost")
    return "\n".join(lines) + "\n"


def write_files(folder: str | Path, dist: np.ndarray, rate: float = 200.0) -> tuple[Path, Path]:
    """Write ``wing.toml`` and ``camera.toml`` of the synthetic campaign into ``folder``.

    Parameters
    ----------
    folder : str or Path
        Existing folder.
    dist : ndarray, shape (5,)
        Lens distortion of the camera file.
    rate : float
        Frame rate.

    Returns
    -------
    tuple of Path
        The wing and camera files.

    Examples
    --------
    >>> import tempfile
    >>> w, c = write_files(tempfile.mkdtemp(), np.zeros(5))
    >>> w.name, c.name
    ('wing.toml', 'camera.toml')
    """
    folder = Path(folder)
    w = write_text(folder / "wing.toml", wing_toml())
    c = write_text(folder / "camera.toml", camera_toml(camera(rate=rate), dist))
    return w, c


def write_video(path: str | Path, frames: Iterable[np.ndarray], rate: float, size: tuple) -> Path:
    """Write grey frames as a Motion-JPEG AVI (atomically).

    Motion JPEG rather than a lossless codec: a lossless file of frames with sensor noise
    is nearly raw size (110 kB a frame at 640 x 480) and decodes at tens of frames/s,
    Motion JPEG at hundreds.

    Parameters
    ----------
    path : str or Path
        Target ``.avi``.
    frames : iterable of ndarray of uint8
        Grey frames of ``size``.
    rate : float
        Frame rate.
    size : tuple of int
        ``(width, height)``.

    Returns
    -------
    Path
        The file.

    Raises
    ------
    FileFormatError
        If OpenCV cannot open a writer for Motion JPEG.

    Examples
    --------
    >>> import tempfile
    >>> p = write_video(Path(tempfile.mkdtemp()) / "v.avi", [np.zeros((4, 6), np.uint8)],
    ...                 10.0, (6, 4))
    >>> p.name
    'v.avi'
    """
    import cv2

    from ..errors import FileFormatError
    from ..files import atomic_path

    with atomic_path(path) as tmp:
        tmp_avi = tmp.with_suffix(".avi")
        w = cv2.VideoWriter(str(tmp_avi), cv2.VideoWriter_fourcc(*"MJPG"), rate, size, False)
        if not w.isOpened():
            raise FileFormatError(f"path: OpenCV cannot write Motion-JPEG video to {path}")
        for f in frames:
            w.write(f)
        w.release()
        tmp_avi.replace(tmp)
    return Path(path)


def render_run(
    folder: str | Path,
    name: str,
    wf: WingFile,
    displacement: np.ndarray,
    *,
    cam: est.Camera | None = None,
    noise: float = 1.5,
    seed: int = 0,
) -> tuple[Path, Path, np.ndarray]:
    """Render a run's video of the markers and write it with its INIT.csv.

    Parameters
    ----------
    folder : str or Path
        Existing folder.
    name : str
        Run name (``<name>.avi``, ``<name>_init.csv``).
    wf : WingFile
        Wing and markers.
    displacement : ndarray, shape (N, n, 3)
        Marker displacements (m).
    cam : Camera, optional
        The camera (default :func:`camera`).
    noise : float
        Sensor noise (grey levels).
    seed : int
        Noise seed.

    Returns
    -------
    video, init : Path
        The files.
    truth : ndarray, shape (N, n, 2)
        True pixel centres.

    Examples
    --------
    >>> callable(render_run)
    True
    """
    from ..vision.render import Appearance, Renderer

    folder = Path(folder)
    cam = cam or camera()
    r = Renderer(cam, wf.base(), displacement, Appearance(radius_m=0.008, noise=noise), seed=seed)
    video = write_video(folder / f"{name}.avi", r.frames(), cam.rate, (cam.width, cam.height))
    lines = ["marker,u,v"] + [
        f"{n},{u:.3f},{v:.3f}" for n, (u, v) in zip(wf.names, r.truth[0], strict=True)
    ]
    init = write_text(folder / f"{name}_init.csv", "\n".join(lines) + "\n")
    return video, init, r.truth
