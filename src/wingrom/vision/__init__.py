"""The visual tracking environment: camera frames, marker trackers, estimator-aided tracking.

The paper's framework (Fig. 1) as a chain that runs on images:

* :mod:`~wingrom.vision.render` - grey frames of the wing's markers through the pinhole
  :class:`~wingrom.estimation.camera.Camera` (anti-aliased discs, noise, quantisation,
  blur, illumination drift, occluders) with the true pixel positions;
* :mod:`~wingrom.vision.video` - frames from a video or an image folder; ``tracks.csv``,
  annotated video and report previews;
* :mod:`~wingrom.vision.trackers` - ``centroid``, ``kcf``, ``csrt``, ``mosse`` behind one
  interface and one registry (:data:`~wingrom.vision.trackers.TRACKERS`); blob
  detection with identity assignment;
* :mod:`~wingrom.vision.aided` - the filter's prediction places each search window, a
  Mahalanobis gate rejects outliers; status ``ok`` / ``gated`` / ``lost`` per marker;
* :mod:`~wingrom.vision.stereo` - two cameras, triangulation, a filter on both cameras.

Examples
--------
>>> from wingrom.vision import TRACKERS
>>> tuple(TRACKERS)
('centroid', 'kcf', 'csrt', 'mosse')
"""

from .aided import (
    STATUS,
    FilterPredictor,
    LostSearch,
    Predictor,
    RandomWalkPredictor,
    TrackResult,
    gate_threshold,
    track,
)
from .calibration import Calibration
from .render import Appearance, Occluder, Renderer, render_clip, scaled_camera
from .trackers import (
    MIN_WINDOW_PX,
    TRACKERS,
    CentroidTracker,
    OpenCVTracker,
    Tracker,
    TrackerSpec,
    detect_markers,
    make_tracker,
    register_tracker,
    unregister_tracker,
    window_centroids,
)
from .video import (
    FrameSource,
    decode_ahead,
    open_frames,
    read_ahead,
    read_init,
    tracks_csv,
    write_annotated,
    write_preview,
    write_tracks,
)

__all__ = [
    "MIN_WINDOW_PX",
    "STATUS",
    "TRACKERS",
    "Appearance",
    "Calibration",
    "CentroidTracker",
    "FilterPredictor",
    "FrameSource",
    "LostSearch",
    "Occluder",
    "OpenCVTracker",
    "Predictor",
    "RandomWalkPredictor",
    "Renderer",
    "TrackResult",
    "Tracker",
    "TrackerSpec",
    "decode_ahead",
    "detect_markers",
    "gate_threshold",
    "make_tracker",
    "open_frames",
    "read_ahead",
    "read_init",
    "register_tracker",
    "render_clip",
    "scaled_camera",
    "track",
    "tracks_csv",
    "unregister_tracker",
    "window_centroids",
    "write_annotated",
    "write_preview",
    "write_tracks",
]
