"""Estimator-aided tracking: a filter places each search window and gates each measurement.

The paper's coupling (Fig. 1): the reduced Kalman filter's one-step prediction of every
marker's pixels, ``z_pred = z0 + H x[k|k-1]``, is where the tracker searches in frame
``k``; its innovation covariance ``S = H P H^T + R`` gives each marker a Mahalanobis
distance ``d^2 = e^T S_i^{-1} e`` of the measured position from the prediction (``S_i``
the marker's 2 x 2 block). Per marker and frame the status is

* ``ok`` - found and ``d^2`` within the gate (chi-square with 2 degrees of freedom at
  ``gate_probability``): the measurement updates the filter;
* ``gated`` - found but outside the gate (an occluder's edge, a reflection, another
  blob): rejected, the filter goes on predicting that marker;
* ``lost`` - nothing found (hidden, out of the frame): flagged, never guessed.

A gated or lost marker is searched for again in every following frame and is
re-acquired as soon as it reappears (:meth:`Tracker.update` with ``reacquire``):

* with a model (:class:`FilterPredictor`, a :class:`~wingrom.estimation.kalman.SteadyStateFilter`
  on any pixel model, e.g. the reduced camera model of the wing) the model's prediction
  follows the hidden marker and places its window;
* without one (:class:`RandomWalkPredictor`, a per-marker random-walk Kalman filter, for
  a video of an unknown structure: ``wingrom track --video``) the prediction stays where
  the marker was lost, so the marker is searched for by detection over the frame
  (:class:`LostSearch`): bright blobs (:func:`~wingrom.vision.trackers.find_blobs`) not
  claimed by a tracked marker are assigned to the lost markers (Hungarian algorithm),
  each within a search radius that grows with the time it has been lost; a blob found
  so is accepted without the random walk's gate (the radius is the gate). A gated
  marker (found, but too far) is searched for at its prediction and gated as before.

References
----------
Bar-Shalom, Y., Li, X. R. and Kirubarajan, T. (2001) Estimation with Applications to
Tracking and Navigation, Wiley, Sec. 5.4 (validation gates).
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..checks import finite_float, integer, positive_float
from ..errors import WingromError
from ..estimation.kalman import DiscreteModel, SteadyStateFilter
from .trackers import Tracker, as_pixels, check_frame, check_positions, find_blobs

OK, GATED, LOST = 0, 1, 2
STATUS = ("ok", "gated", "lost")


class Predictor(ABC):
    """Where each marker should be next, how sure that is, and the update with what was seen.

    Examples
    --------
    >>> issubclass(RandomWalkPredictor, Predictor)
    True
    """

    n_markers: int = 0
    #: True when the prediction does not follow a hidden marker (no model of the motion):
    #: :func:`track` then searches lost markers by detection (:class:`LostSearch`).
    model_free: bool = False

    @abstractmethod
    def predict(self) -> tuple[np.ndarray, np.ndarray]:
        """Predicted positions and inverse innovation covariances.

        Returns
        -------
        positions : ndarray, shape (n, 2)
            Where to search, px.
        S_inv : ndarray, shape (n, 2, 2)
            Inverse innovation covariance per marker, 1/px^2.

        Examples
        --------
        >>> RandomWalkPredictor([[0.0, 0.0]]).predict()[1].shape
        (1, 2, 2)
        """

    @abstractmethod
    def update(self, z: np.ndarray) -> np.ndarray:
        """Update with the measured positions.

        Parameters
        ----------
        z : ndarray, shape (n, 2)
            Measured positions, NaN where not used.

        Returns
        -------
        ndarray
            The predictor's state after the update.

        Examples
        --------
        >>> import numpy as np
        >>> RandomWalkPredictor([[0.0, 0.0]]).update(np.array([[0.0, 0.0]])).shape
        (1, 2)
        """


def _measured(z: Any, n: int) -> np.ndarray:
    """Measured positions ``(n, 2)`` for a predictor's update, or raise naming ``z``."""
    z = as_pixels(z, "z")
    if z.shape != (n, 2):
        raise WingromError(f"z: expected shape ({n}, 2), one (u, v) per marker, got {z.shape}")
    return z


class FilterPredictor(Predictor):
    """Steady-state Kalman filter on a pixel model (outputs ``u_1, v_1, u_2, ...``).

    Parameters
    ----------
    model : DiscreteModel
        Filter model whose measurement rows are the markers' pixels in
        :func:`~wingrom.estimation.camera.pixel_names` order.
    gate_px : float
        Pixel error of the model itself (per axis, px; >= 0) added to each marker's
        innovation covariance: a camera model linearised at rest departs from the true
        projection by about a pixel at tens of pixels of motion, which a gate on the
        filter's own covariance alone would reject.

    Raises
    ------
    WingromError
        If ``model`` is not a :class:`DiscreteModel`, has an odd number of measurement
        rows or rest pixels that are not finite, or for a negative ``gate_px``.

    Examples
    --------
    >>> import numpy as np
    >>> from wingrom.estimation import DiscreteModel
    >>> I2 = np.eye(2)
    >>> m = DiscreteModel(0.9 * I2, I2, I2, np.array([10.0, 20.0]), 0.01 * I2,
    ...                   0.01 * I2, np.zeros((2, 2)), 0.01)
    >>> zp, Sinv = FilterPredictor(m).predict()
    >>> zp.tolist(), Sinv.shape
    ([[10.0, 20.0]], (1, 2, 2))
    """

    def __init__(self, model: DiscreteModel, gate_px: float = 0.0) -> None:
        if not isinstance(model, DiscreteModel):
            raise WingromError(f"model: expected a DiscreteModel, got {type(model).__name__}")
        p = model.H.shape[0]
        if p % 2:
            raise WingromError(f"model: needs (u, v) rows per marker, got {p} measurement rows")
        if not np.isfinite(model.z0).all():
            raise WingromError(
                "model: its rest pixels z0 hold NaN or Inf; the predictor would start "
                "nowhere (give every marker's rest pixel)"
            )
        self.filter = SteadyStateFilter(model)
        self.model = model
        self.n_markers = p // 2
        S = model.H @ self.filter.P @ model.H.T + model.R
        blocks = np.stack([S[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] for i in range(p // 2)])
        blocks = blocks + positive_float(gate_px, "gate_px", allow_zero=True) ** 2 * np.eye(2)
        self.S = blocks
        self.S_inv = np.linalg.inv(blocks)

    def predict(self) -> tuple[np.ndarray, np.ndarray]:
        """Predicted pixels and the inverse 2 x 2 innovation covariances.

        Returns
        -------
        positions : ndarray, shape (n, 2)
            ``z0 + H x[k|k-1]`` per marker.
        S_inv : ndarray, shape (n, 2, 2)
            Inverse innovation covariance of each marker.

        Examples
        --------
        >>> import numpy as np
        >>> from wingrom.estimation import DiscreteModel
        >>> I2 = np.eye(2)
        >>> m = DiscreteModel(0.9 * I2, I2, I2, np.zeros(2), I2, I2, 0 * I2, 0.01)
        >>> FilterPredictor(m).predict()[0].tolist()
        [[0.0, 0.0]]
        """
        m = self.model
        return (m.z0 + m.H @ self.filter.x).reshape(-1, 2), self.S_inv

    def update(self, z: np.ndarray) -> np.ndarray:
        """One filter step with the positions seen (NaN rows skipped).

        Parameters
        ----------
        z : ndarray, shape (n, 2)
            Measured pixels, NaN where not used.

        Returns
        -------
        ndarray
            Filtered state ``x[k|k]``.

        Examples
        --------
        >>> import numpy as np
        >>> from wingrom.estimation import DiscreteModel
        >>> I2 = np.eye(2)
        >>> m = DiscreteModel(0.9 * I2, I2, I2, np.zeros(2), I2, I2, 0 * I2, 0.01)
        >>> FilterPredictor(m).update(np.array([[np.nan, np.nan]])).tolist()
        [0.0, 0.0]
        """
        return self.filter.step(_measured(z, self.n_markers).reshape(-1))


class RandomWalkPredictor(Predictor):
    """Per-marker random-walk Kalman filter in pixels (model-free).

    ``p[k+1] = p[k] + w``, ``w ~ N(0, q^2 I)``; measurement noise ``r^2 I``. Suits a
    video of an unknown structure moving a few pixels per frame.

    Parameters
    ----------
    positions : array_like, shape (n, 2)
        Initial positions, px.
    step_px : float
        ``q``: typical motion per frame, px.
    noise_px : float
        ``r``: tracker noise, px.

    Raises
    ------
    WingromError
        For positions that are not finite numbers of shape ``(n, 2)``, or a
        ``step_px`` or ``noise_px`` that is not a positive number.

    Examples
    --------
    >>> p = RandomWalkPredictor([[5.0, 5.0]], step_px=2.0, noise_px=0.1)
    >>> _ = p.update(np.array([[6.0, 5.0]]))
    >>> p.predict()[0].round(2).tolist()
    [[6.0, 5.0]]
    """

    model_free = True

    def __init__(self, positions: Any, step_px: float = 2.0, noise_px: float = 0.2) -> None:
        p = as_pixels(positions, "positions").copy()
        if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] == 0:
            raise WingromError(f"positions: expected shape (n_markers, 2) of (u, v), got {p.shape}")
        if not np.isfinite(p).all():
            i = int(np.flatnonzero(~np.isfinite(p).all(axis=1))[0])
            raise WingromError(
                f"positions: marker {i} starts at {p[i].tolist()}; give finite pixel positions"
            )
        self.p = p
        self.n_markers = self.p.shape[0]
        self.q2 = positive_float(step_px, "step_px") ** 2
        self.r2 = positive_float(noise_px, "noise_px") ** 2
        self.var = np.full(self.n_markers, self.r2)  # filtered variance per marker

    def predict(self) -> tuple[np.ndarray, np.ndarray]:
        """Last filtered positions and inverse innovation covariances.

        Returns
        -------
        positions : ndarray, shape (n, 2)
            Predicted positions.
        S_inv : ndarray, shape (n, 2, 2)
            ``I / (var + q^2 + r^2)``.

        Examples
        --------
        >>> RandomWalkPredictor([[1.0, 2.0]]).predict()[0].tolist()
        [[1.0, 2.0]]
        """
        s = self.var + self.q2 + self.r2
        return self.p.copy(), np.eye(2)[None] / s[:, None, None]

    def update(self, z: np.ndarray) -> np.ndarray:
        """Kalman update of the markers seen; the others' variance grows.

        Parameters
        ----------
        z : ndarray, shape (n, 2)
            Measured positions, NaN where not used.

        Returns
        -------
        ndarray, shape (n, 2)
            Filtered positions.

        Examples
        --------
        >>> import numpy as np
        >>> p = RandomWalkPredictor([[0.0, 0.0]], step_px=1.0, noise_px=1.0)
        >>> p.update(np.array([[2.0, 0.0]])).round(3).tolist()
        [[1.333, 0.0]]
        """
        z = _measured(z, self.n_markers)
        prior = self.var + self.q2
        seen = np.isfinite(z).all(axis=1)
        k = prior / (prior + self.r2)
        self.p[seen] += k[seen, None] * (z[seen] - self.p[seen])
        self.var = np.where(seen, (1 - k) * prior, prior)
        return self.p.copy()


@dataclass(frozen=True)
class TrackResult:
    """Per-frame output of :func:`track` (``N`` frames, ``n`` markers).

    Attributes
    ----------
    positions : ndarray, shape (N, n, 2)
        Measured positions (NaN where lost).
    status : ndarray of int8, shape (N, n)
        0 ``ok``, 1 ``gated``, 2 ``lost`` (see :data:`STATUS`).
    predicted : ndarray, shape (N, n, 2)
        The predictor's positions for the frame (the search centres).
    states : ndarray, shape (N, ...)
        The predictor's state after each frame's update.
    d2 : ndarray, shape (N, n)
        Mahalanobis distance squared of each measurement (NaN where lost).
    seconds : float
        Time spent tracking, gating and updating after frame 0 (not reading frames), s.
    cpu_seconds : float
        The same spans as CPU time of the tracking thread, s: what they take on one
        core of their own, whatever else the machine (or a reader thread) runs.

    Examples
    --------
    >>> import numpy as np
    >>> r = TrackResult(np.zeros((1, 1, 2)), np.zeros((1, 1), np.int8), np.zeros((1, 1, 2)),
    ...                 np.zeros((1, 1)), np.zeros((1, 1)))
    >>> STATUS[int(r.status[0, 0])]
    'ok'
    """

    positions: np.ndarray
    status: np.ndarray
    predicted: np.ndarray
    states: np.ndarray
    d2: np.ndarray
    seconds: float = 0.0
    cpu_seconds: float = 0.0

    def ok_positions(self) -> np.ndarray:
        """Positions of ``ok`` markers, NaN elsewhere.

        Returns
        -------
        ndarray, shape (N, n, 2)
            What the filter used.

        Examples
        --------
        >>> import numpy as np
        >>> r = TrackResult(np.ones((1, 2, 2)), np.array([[0, 1]], np.int8),
        ...                 np.ones((1, 2, 2)), np.zeros((1, 1)), np.zeros((1, 2)))
        >>> np.isnan(r.ok_positions()[0, :, 0]).tolist()
        [False, True]
        """
        out = self.positions.copy()
        out[self.status != OK] = np.nan
        return out


@dataclass(frozen=True)
class LostSearch:
    """How a track without a model finds a lost marker again (see the module docstring).

    A marker lost (not found) for ``k`` frames is searched for among the frame's bright
    blobs within ``radius = window / 2 + speed_px k`` px of its prediction (at most
    ``max_radius_px``); blobs larger than the tracker's window are no markers, and
    blobs within half a window of a found marker's prediction are that marker's: both
    are left out; the lost markers share the rest by the optimal
    assignment of their distances (:func:`scipy.optimize.linear_sum_assignment`), so two
    lost markers never take the same blob.

    Attributes
    ----------
    speed_px : float
        Largest marker motion per frame, px: how fast the search radius grows.
    max_radius_px : float
        Largest search radius, px (``inf``: the whole frame).
    downsample : int
        Pooling factor of the frame the blobs are detected in
        (:func:`~wingrom.vision.trackers.find_blobs`).

    Raises
    ------
    WingromError
        For a ``speed_px`` or ``max_radius_px`` that is not a positive number, or a
        ``downsample`` below 1.

    Examples
    --------
    >>> LostSearch().radius(np.array([0, 1, 20]), 12).tolist()
    [12.0, 15.0, 72.0]
    """

    speed_px: float = 3.0
    max_radius_px: float = math.inf
    downsample: int = 2

    def __post_init__(self) -> None:
        positive_float(self.speed_px, "speed_px")
        if not (isinstance(self.max_radius_px, (int, float)) and self.max_radius_px > 0):
            raise WingromError(f"max_radius_px: a radius > 0 in px, got {self.max_radius_px!r}")
        integer(self.downsample, "downsample", low=1)

    def radius(self, lost_for: np.ndarray, half: int) -> np.ndarray:
        """Search radius of markers lost for ``lost_for`` frames.

        Parameters
        ----------
        lost_for : ndarray of int, shape (n,)
            Frames each marker has been lost.
        half : int
            Half the tracker's window, px.

        Returns
        -------
        ndarray, shape (n,)
            ``min(half + speed_px lost_for, max_radius_px)``, px.

        Examples
        --------
        >>> LostSearch(speed_px=1.0, max_radius_px=20.0).radius(np.array([3, 30]), 8).tolist()
        [11.0, 20.0]
        """
        return np.minimum(half + self.speed_px * np.asarray(lost_for, float), self.max_radius_px)

    def place(
        self,
        frame: np.ndarray,
        predicted: np.ndarray,
        lost_for: np.ndarray,
        half: int,
        min_contrast: float,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Search centres of the lost markers: the blob each is assigned, if any.

        Parameters
        ----------
        frame : ndarray of uint8, shape (height, width)
            The frame.
        predicted : ndarray, shape (n, 2)
            Predicted positions, px.
        lost_for : ndarray of int, shape (n,)
            Frames each marker has been lost (0: found in the last frame, ok or gated).
        half : int
            Half the tracker's window, px: a marker found in the last frame claims the
            blobs this near its prediction.
        min_contrast : float
            Smallest marker contrast, grey levels.

        Returns
        -------
        centres : ndarray, shape (n, 2)
            The assigned blob of a lost marker, the prediction elsewhere.
        radius : ndarray, shape (n,)
            The search radius of a marker given a blob (NaN elsewhere): a measurement
            within it of the prediction is accepted.

        Examples
        --------
        >>> f = np.full((40, 60), 30, np.uint8)
        >>> f[9:12, 9:12] = 220; f[29:32, 44:47] = 220    # blobs at (10, 10) and (45, 30)
        >>> c, r = LostSearch().place(f, np.array([[10.0, 10.0], [30.0, 30.0]]),
        ...                           np.array([0, 4]), 6, 20.0)
        >>> c.tolist(), r.tolist()
        ([[10.0, 10.0], [45.5, 29.5]], [nan, 18.0])
        """
        centres = predicted.copy()
        radius = np.full(predicted.shape[0], np.nan)
        lost = np.flatnonzero(lost_for > 0)
        if lost.size == 0:
            return centres, radius
        rad = self.radius(lost_for[lost], half)
        pl = predicted[lost]
        reach = np.isfinite(pl).all(axis=1)
        if not reach.any():
            return centres, radius
        lo = (pl[reach] - rad[reach, None]).min(axis=0)
        hi = (pl[reach] + rad[reach, None]).max(axis=0)
        d = self.downsample
        # a marker fits in the tracker's window: a larger bright region is something else
        big = (2 * half + 1) ** 2 // d**2
        blobs = find_blobs(
            frame,
            min_contrast=min_contrast,
            downsample=d,
            max_area=big,
            region=(lo[0] - half, lo[1] - half, hi[0] + half, hi[1] + half),
        )
        tracked = predicted[lost_for == 0]
        tracked = tracked[np.isfinite(tracked).all(axis=1)]
        if tracked.size and blobs.size:
            near = np.linalg.norm(blobs[:, None] - tracked[None], axis=2).min(axis=1)
            blobs = blobs[near > half]
        if blobs.size == 0:
            return centres, radius
        dist = np.linalg.norm(pl[:, None] - blobs[None], axis=2)
        far = ~(dist <= rad[:, None])  # NaN predictions reach nothing
        rows, cols = linear_sum_assignment(np.where(far, 1e12, dist))
        keep = ~far[rows, cols]
        m = lost[rows[keep]]
        centres[m] = blobs[cols[keep]]
        radius[m] = rad[rows[keep]]
        return centres, radius


def gate_threshold(probability: float) -> float:
    """Chi-square (2 degrees of freedom) gate on ``d^2`` that passes ``probability``.

    Parameters
    ----------
    probability : float
        Probability that a measurement consistent with the filter passes, in (0, 1).

    Returns
    -------
    float
        The threshold ``-2 log(1 - probability)``.

    Raises
    ------
    WingromError
        If ``probability`` is not a number in (0, 1).

    Examples
    --------
    >>> round(gate_threshold(0.9999), 2)
    18.42
    """
    probability = finite_float(probability, "gate_probability")
    if not 0 < probability < 1:
        raise WingromError(f"gate_probability: must lie in (0, 1), got {probability}")
    from scipy.stats import chi2  # loads much of SciPy: here, not on `import wingrom`

    return float(chi2.ppf(probability, 2))


def gated_update(
    tracker: Tracker,
    frame: np.ndarray,
    predicted: np.ndarray,
    S_inv: np.ndarray,
    status: np.ndarray,
    threshold: float,
    *,
    centres: np.ndarray | None = None,
    radius: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One frame of aided tracking: search at the predictions, gate what is found.

    Markers whose previous ``status`` is not ``ok`` are re-acquired at their search
    centre (module docstring).

    Parameters
    ----------
    tracker : Tracker
        A started tracker.
    frame : ndarray of uint8
        The frame.
    predicted : ndarray, shape (n, 2)
        Predicted positions (the search centres), px.
    S_inv : ndarray, shape (n, 2, 2)
        Inverse innovation covariance per marker, 1/px^2.
    status : ndarray of int8, shape (n,)
        Status of the previous frame.
    threshold : float
        Gate on ``d^2`` (:func:`gate_threshold`).
    centres : ndarray, shape (n, 2), optional
        Where to search, if not at ``predicted`` (:meth:`LostSearch.place`).
    radius : ndarray, shape (n,), optional
        A marker found within ``radius`` px of its prediction is ``ok`` whatever its
        ``d^2`` (NaN: the gate alone decides).

    Returns
    -------
    positions : ndarray, shape (n, 2)
        Measured positions (NaN where lost).
    status : ndarray of int8, shape (n,)
        This frame's status per marker.
    d2 : ndarray, shape (n,)
        Mahalanobis distance squared (NaN where lost).

    Examples
    --------
    >>> import numpy as np
    >>> from wingrom.vision.trackers import CentroidTracker
    >>> f = np.full((40, 40), 30, np.uint8)
    >>> f[18:23, 18:23] = 200
    >>> t = CentroidTracker(12)
    >>> t.start(f, [[20.0, 20.0]])
    >>> p, st, d2 = gated_update(t, f, np.array([[21.0, 20.0]]), np.eye(2)[None], np.zeros(1),
    ...                          gate_threshold(0.99))
    >>> p.tolist(), STATUS[int(st[0])], round(float(d2[0]), 3)
    ([[20.0, 20.0]], 'ok', 1.0)
    """
    n = predicted.shape[0]
    p, found = tracker.update(frame, predicted if centres is None else centres, status != OK)
    e = p - predicted
    d2 = np.einsum("ni,nij,nj->n", e, S_inv, e)
    passed = d2 <= threshold
    if radius is not None:
        with np.errstate(invalid="ignore"):
            passed |= np.linalg.norm(e, axis=1) <= radius
    new = np.full(n, LOST, np.int8)
    new[found] = GATED
    new[found & passed] = OK
    return p, new, np.where(found, d2, np.nan)


def track(
    frames: Iterable[Any],
    tracker: Tracker,
    predictor: Predictor,
    initial: Any,
    *,
    gate_probability: float = 0.9999,
    n_frames: int | None = None,
    lost_search: LostSearch | bool | None = None,
) -> TrackResult:
    """Track markers through ``frames``, each search placed and gated by ``predictor``.

    Frame 0 starts the tracker at ``initial``; from then on each frame's windows sit at
    the predictor's positions, measurements are gated (module docstring), and the ``ok``
    ones update the predictor. Frame 0's measurements are ``initial`` themselves. Lost
    markers are searched for by detection (:class:`LostSearch`) when the predictor is
    model-free, at the prediction otherwise.

    Parameters
    ----------
    frames : iterable of ndarray of uint8
        Grey frames in order.
    tracker : Tracker
        A tracker from :func:`~wingrom.vision.trackers.make_tracker`.
    predictor : Predictor
        :class:`FilterPredictor` or :class:`RandomWalkPredictor`.
    initial : array_like, shape (n, 2)
        Marker positions in the first frame, px.
    gate_probability : float
        Gate (see :func:`gate_threshold`).
    n_frames : int or None
        Stop after this many frames (at least 1).
    lost_search : LostSearch, bool or None
        How lost markers are searched for: ``None`` by detection with the
        :class:`LostSearch` defaults if ``predictor.model_free``, else at the prediction;
        ``True`` / ``False`` detection or not; a :class:`LostSearch` detection with its
        settings.

    Returns
    -------
    TrackResult
        Positions, statuses, predictions, states and gate distances per frame.

    Raises
    ------
    WingromError
        If ``frames`` is not iterable or empty, ``initial`` and the predictor disagree on the number
        of markers or ``initial`` lies outside the frame, or for a ``tracker``,
        ``predictor``, ``gate_probability``, ``n_frames`` or ``lost_search`` of the
        wrong kind.
    ShapeError
        For a colour frame or one whose size changes.

    Examples
    --------
    >>> import numpy as np
    >>> from wingrom.vision.trackers import CentroidTracker
    >>> f = np.full((40, 40), 30, np.uint8)
    >>> f[18:23, 18:23] = 200
    >>> res = track([f, f, f], CentroidTracker(12), RandomWalkPredictor([[20.0, 20.0]]),
    ...             [[20.0, 20.0]])
    >>> res.status[:, 0].tolist(), res.positions[-1, 0].tolist()
    ([0, 0, 0], [20.0, 20.0])
    """
    if not isinstance(tracker, Tracker):
        raise WingromError(
            f"tracker: expected a Tracker (make_tracker), got {type(tracker).__name__}"
        )
    if not isinstance(predictor, Predictor):
        raise WingromError(
            f"predictor: expected a Predictor (FilterPredictor, RandomWalkPredictor), got "
            f"{type(predictor).__name__}"
        )
    thr = gate_threshold(gate_probability)
    if n_frames is not None:
        n_frames = integer(n_frames, "n_frames", low=1)
    search = _lost_search(lost_search, predictor)
    try:
        it = iter(frames)
    except TypeError:
        raise WingromError(
            f"frames: expected an iterable of grey frames, got {type(frames).__name__}"
        ) from None
    try:
        first = check_frame(next(it), name="frame 0")
    except StopIteration:
        raise WingromError("frames: the video has no frames") from None
    init = check_positions(initial, first.shape, "initial")
    n = init.shape[0]
    if predictor.n_markers != n:
        raise WingromError(
            f"initial: {n} markers, the predictor tracks {predictor.n_markers}; give one "
            "position per marker of the model"
        )
    tracker.start(first, init)
    pos, stat, pred, states, d2s = [init.copy()], [np.zeros(n, np.int8)], [], [], []
    zp, _ = predictor.predict()
    pred.append(zp)
    states.append(np.asarray(predictor.update(init), float).copy())
    d2s.append(np.zeros(n))
    status = np.zeros(n, np.int8)
    lost_for = np.zeros(n, np.int64)
    busy = cpu = 0.0
    for k, frame in enumerate(it, start=1):
        if n_frames is not None and k >= n_frames:
            break
        t0, c0 = time.perf_counter(), time.thread_time()
        zp, S_inv = predictor.predict()
        f = check_frame(frame, first.shape, f"frame {k}")
        centres = radius = None
        if search is not None and lost_for.any():
            centres, radius = search.place(f, zp, lost_for, tracker.half, tracker.min_contrast)
        p, status, d2 = gated_update(
            tracker, f, zp, S_inv, status, thr, centres=centres, radius=radius
        )
        lost_for = np.where(status == LOST, lost_for + 1, 0)
        z = p.copy()
        z[status != OK] = np.nan
        states.append(np.asarray(predictor.update(z), float).copy())
        busy += time.perf_counter() - t0
        cpu += time.thread_time() - c0
        pos.append(p)
        stat.append(status)
        pred.append(zp)
        d2s.append(d2)
    return TrackResult(
        np.array(pos), np.array(stat), np.array(pred), np.array(states), np.array(d2s), busy, cpu
    )


def _lost_search(value: Any, predictor: Predictor) -> LostSearch | None:
    if value is None:
        value = predictor.model_free
    if isinstance(value, LostSearch):
        return value
    if value is True:
        return LostSearch()
    if value is False:
        return None
    raise WingromError(f"lost_search: a LostSearch, True, False or None, got {value!r}")
