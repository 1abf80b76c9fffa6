"""Linear time-invariant systems: the bottom layer of wingrom.

Everything above (reduction, aerodynamics, estimation, metrics, the study) builds on
these pieces and nothing here imports from them:

* :mod:`~wingrom.lti.system`: :class:`StateSpace` and :func:`as_statespace`, the one
  rule for python-control objects;
* :mod:`~wingrom.lti.io`: :func:`load` and :func:`save` (``.npz``, ``.mat``; MatrixMarket in);
* :mod:`~wingrom.lti.sparse`: :class:`SparseStateSpace`, large sparse descriptor systems;
* :mod:`~wingrom.lti.lowrank`: low-rank ADI Gramian factors and ``S(omega) B`` of those;
* :mod:`~wingrom.lti.quadrature`: Gramian factors by quadrature of the resolvent;
* :mod:`~wingrom.lti.schur`: the one real Schur form of ``A`` every solver reuses;
* :mod:`~wingrom.lti.lyapunov`: Cholesky factors of Gramians (blocked Hammarling);
* :mod:`~wingrom.lti.bands`: frequency bands and ``S(omega)`` of paper eq 7;
* :mod:`~wingrom.lti.norms`: exact H-infinity and H2 norms, band-limited if asked;
* :mod:`~wingrom.lti.simulate`: exact zero-order-hold simulation.

Examples
--------
>>> from wingrom.lti import StateSpace, hinf_norm
>>> g = StateSpace([[-1.0]], [[1.0]], [[1.0]])
>>> round(hinf_norm(g), 12)
1.0
"""

from .bands import band_apply, band_integral, hz_to_rad, parse_bands
from .decompose import AdditiveSplit
from .io import load, save
from .lowrank import ADIResult
from .lyapunov import lyap_chol
from .norms import h2_norm, hinf_norm
from .schur import SchurForm
from .simulate import discretize, simulate
from .sparse import SparseStateSpace, as_sparse, second_order
from .system import StateSpace, as_statespace

__all__ = [
    "ADIResult",
    "AdditiveSplit",
    "SchurForm",
    "SparseStateSpace",
    "StateSpace",
    "as_sparse",
    "as_statespace",
    "band_apply",
    "band_integral",
    "discretize",
    "h2_norm",
    "hinf_norm",
    "hz_to_rad",
    "load",
    "lyap_chol",
    "parse_bands",
    "save",
    "second_order",
    "simulate",
]
