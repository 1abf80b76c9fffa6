"""Aeroelastic models (paper eqs 1-5, 21): aerodynamics, structure, wings, flutter, gusts.

* :mod:`~wingrom.aero.theodorsen`: Theodorsen's section terms, Wagner's function;
* :mod:`~wingrom.aero.beam` and :mod:`~wingrom.aero.assembly`: beam elements and the
  first-order assembly with lag states;
* :mod:`~wingrom.aero.section`: the typical section;
* :mod:`~wingrom.aero.specs`: the built-in wings as data (``WingSpec``, ``PRESETS``,
  ``Marker``); :mod:`~wingrom.aero.wing_file`: a wing's files;
  :mod:`~wingrom.aero.wing`: the clamped 3-D wing; :mod:`~wingrom.aero.presets`:
  ``build_wing`` of a preset name or a wing file;
* :mod:`~wingrom.aero.flutter`: flutter and divergence sweeps (dense, and ``sparse_flutter``
  by shift-invert eigenvalues for many sections), their ``FlutterResult``
  (:mod:`~wingrom.aero.flutter_result`) and the modes the air acts on
  (:mod:`~wingrom.aero.modes`);
* :mod:`~wingrom.aero.pk`: the p-k solver with Theodorsen's exact ``C(k)`` (``method="pk"``);
* :mod:`~wingrom.aero.hinge`: hinge moments, the flap as a degree of freedom of the section
  (``FlapDOF``); :mod:`~wingrom.aero.hinged`: flaps free on hinge springs on the wing
  (``HingedFlap``);
* :mod:`~wingrom.aero.rfa`: aerodynamic lags fitted to ``C(k)`` (Roger's approximation);
* :mod:`~wingrom.aero.gust`: Gaussian, Dryden and 1-cos gusts.

Examples
--------
>>> from wingrom import aero
>>> round(aero.TypicalSection(a=-0.2, x_alpha=0.1, mu=20, r2=0.24, sigma=0.4).flutter().speed, 3)
2.17
"""

from . import gust
from .flaps import Actuator, Flap
from .flutter import FlutterResult, flutter, sparse_flutter
from .hinge import FlapDOF
from .hinged import HingedFlap
from .pk import VgResult
from .presets import PRESETS, WingSpec, build_wing
from .rfa import RationalLags, fit_lags
from .section import TypicalSection
from .theodorsen import JONES, QUASI_STEADY, Wagner, section_terms, theodorsen_function
from .wing import DOF_NAMES, Marker, Wing

__all__ = [
    "DOF_NAMES",
    "JONES",
    "PRESETS",
    "QUASI_STEADY",
    "Actuator",
    "Flap",
    "FlapDOF",
    "FlutterResult",
    "HingedFlap",
    "Marker",
    "RationalLags",
    "TypicalSection",
    "VgResult",
    "Wagner",
    "Wing",
    "WingSpec",
    "build_wing",
    "fit_lags",
    "flutter",
    "gust",
    "section_terms",
    "sparse_flutter",
    "theodorsen_function",
]
