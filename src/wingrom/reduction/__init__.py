"""Model reduction (paper Section III): balanced, frequency-limited, modal, baselines.

* :mod:`~wingrom.reduction.registry`: the one list of methods and eliminations;
* :mod:`~wingrom.reduction.catalog`: what each method does (one entry per method:
  options, set-up, reduction, Gramian builders, error bound, cost; :func:`register`);
* :mod:`~wingrom.reduction.gramians`: one Gramian-pair builder per balanced method;
* :mod:`~wingrom.reduction.balanced`: :class:`Balancer` (square-root balancing,
  truncation eq 19, singular perturbation eq 20);
* :mod:`~wingrom.reduction.modal`: :func:`modal_reduce`;
* :mod:`~wingrom.reduction.projection`: POD, balanced-POD factors, IRKA;
* :mod:`~wingrom.reduction.api`: :func:`reduce`, one call for all of them;
* :mod:`~wingrom.reduction.dependent`: :func:`reduce_dependent` (dependent outputs).

Examples
--------
>>> import numpy as np
>>> from wingrom.lti import StateSpace
>>> from wingrom.reduction import Balancer
>>> g = StateSpace(np.diag([-1.0, -10.0, -100.0]), np.ones((3, 1)), np.ones((1, 3)))
>>> bal = Balancer(g, "mflmr", band=(0.0, 5.0))
>>> bal.reduce(1).n, bool(bal.error_bound(1) > 0)
(1, True)
"""

from .api import reduce
from .balanced import Balancer
from .catalog import CATALOG, Entry, Option, Prepared, register, registered, unregister
from .dependent import reduce_dependent
from .gramians import GRAMIAN_PAIRS, GramianFactors
from .lowrank import LowRankInfo
from .modal import modal_reduce
from .projection import default_snapshot_times, empirical_factors, irka, pod_modes, pod_reduce
from .registry import ELIMINATIONS, METHODS, Method
from .sparse_unstable import MissedUnstableError, SparseSplit

__all__ = [
    "CATALOG",
    "ELIMINATIONS",
    "GRAMIAN_PAIRS",
    "METHODS",
    "Balancer",
    "Entry",
    "GramianFactors",
    "LowRankInfo",
    "Method",
    "MissedUnstableError",
    "Option",
    "Prepared",
    "SparseSplit",
    "default_snapshot_times",
    "empirical_factors",
    "irka",
    "modal_reduce",
    "pod_modes",
    "pod_reduce",
    "reduce",
    "reduce_dependent",
    "register",
    "registered",
    "unregister",
]
