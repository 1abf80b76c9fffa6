"""Flutter suppression from camera measurements: LQG design and full-order analysis.

* :mod:`~wingrom.suppression.plant`: the wing with flaps as the camera sees it;
* :mod:`~wingrom.suppression.design`: discrete LQG from a reduced model;
* :mod:`~wingrom.suppression.ekf`: the same LQG with the extended Kalman predictor on
  the exact perspective camera (the camera-fed loop's default);
* :mod:`~wingrom.suppression.analysis`: closed loop on the FULL-order plant
  (eigenvalues over airspeed, margins at the flap input, gust simulations).

Examples
--------
>>> from wingrom.lti import StateSpace
>>> from wingrom.suppression import lqg
>>> g = StateSpace([[0.5, 1.0], [0.0, -1.0]], [[0.0, 0.1], [1.0, 0.0]], [[1.0, 0.0]])
>>> k = lqg(g, 0.01)  # an unstable plant, sampled at 100 Hz
>>> k.n, k.feedback_sign, k.delay_frames
(2, 1, 1)
"""

from .analysis import Margins
from .design import Controller, OutputWeight, frequency_weighted, lead, lqg, shaped_lqg
from .ekf import PerspectiveController, PerspectivePixels
from .export import DiscreteMap
from .schedule import InterpolatedSchedule

__all__ = [
    "Controller",
    "DiscreteMap",
    "InterpolatedSchedule",
    "Margins",
    "OutputWeight",
    "PerspectiveController",
    "PerspectivePixels",
    "frequency_weighted",
    "lead",
    "lqg",
    "shaped_lqg",
]
