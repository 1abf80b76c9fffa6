"""The sparse flutter sweep against the dense one (LAPACK eigenvalues of the full model)."""

import numpy as np
import pytest

from wingrom import aero
from wingrom.aero.flutter import sparse_flutter, structural_targets
from wingrom.errors import WingromError


def test_sparse_flutter_equals_dense_on_40_sections():
    """40 sections (560 states): shift-invert Arnoldi near the lowest modes vs all eigenvalues."""
    wing = aero.Wing.paper(n_sections=40)
    speeds = np.array([60.0, 70.0, 80.0])
    dense = aero.flutter(wing, speeds=speeds, damping="asjes", zeta=0.0)
    sparse = sparse_flutter(wing, speeds=speeds, zeta=0.0)
    assert dense.kind == sparse.kind == "flutter"
    assert sparse.speed == pytest.approx(dense.speed, rel=1e-8)
    assert sparse.frequency == pytest.approx(dense.frequency, rel=1e-7)


def test_sparse_divergence_equals_dense():
    """Static divergence of a stiff-in-bending strip wing: the real root nearest zero."""
    wing = aero.Wing.uniform(
        semispan=1.75,
        chord=0.25,
        n_sections=12,
        a=0.0,
        mass=1.2,
        I_alpha=6e-3,
        EI_flap=580.0,
        EI_chord=1.5e4,
        GJ=180.0,
        EA=7e6,
    )
    speeds = np.linspace(5.0, 80.0, 16)
    dense = aero.flutter(wing, speeds=speeds, damping="asjes")
    sparse = sparse_flutter(wing, speeds=speeds, modes=4)
    assert dense.divergence_speed is not None
    assert sparse.divergence_speed == pytest.approx(dense.divergence_speed, rel=1e-8)


def test_structural_targets_and_bad_input():
    wing = aero.Wing.paper(n_sections=6)
    assert np.allclose(structural_targets(wing, 5), wing.natural_frequencies()[:5], rtol=1e-10)
    with pytest.raises(WingromError, match=r"^modes"):
        structural_targets(wing, 36)
    with pytest.raises(WingromError, match=r"^per_mode"):
        sparse_flutter(wing, speeds=[10.0, 20.0], per_mode=0)
    with pytest.raises(WingromError, match=r"^speeds"):
        sparse_flutter(wing, speeds=[20.0, 10.0])
