"""Flutter suppression from camera measurements: LQG design and full-order analysis.

* :mod:`~wingrom.suppression.plant`: the wing with flaps as the camera sees it;
* :mod:`~wingrom.suppression.design`: discrete LQG from a reduced model;
* :mod:`~wingrom.suppression.ekf`: the same LQG with the extended Kalman predictor on
  the exact perspective camera (the camera-fed loop's default);
* :mod:`~wingrom.suppression.analysis`: closed loop on the FULL-order plant
  (eigenvalues over airspeed, margins at the flap input, gust simulations).

Examples
--------
>>> from wingrom.suppression import Controller, lqg
>>> callable(lqg)
True
"""

from .design import Controller, lqg

__all__ = ["Controller", "lqg"]
