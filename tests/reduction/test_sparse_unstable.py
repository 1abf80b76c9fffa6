"""Unstable sparse systems on every solver path: the unstable poles kept exactly, or refused."""

import warnings

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

import wingrom as wr
from wingrom.errors import UnstableSystemError
from wingrom.lti.sparse import SparseStateSpace
from wingrom.reduction.sparse_unstable import (
    MissedUnstableError,
    certify_factors,
    probe_stability,
    sparse_split,
    unstable_eigenvalues,
)


def _unstable(n=600, poles=(10.0,), seed=0):
    """A banded system whose unstable poles are not among those nearest 0."""
    d = -np.linspace(1.0, 500.0, n)
    for i, p in enumerate(poles):
        d[100 + 50 * i] = p
    off = 0.3 * np.ones(n - 1)
    A = sp.diags([d, off, -off], [0, 1, -1]).tocsc()
    rng = np.random.default_rng(seed)
    return SparseStateSpace(A, rng.standard_normal((n, 2)), rng.standard_normal((1, n)))


@pytest.fixture(scope="module")
def unstable():
    g = _unstable()
    ev = sla.eigvals(g.A.toarray())  # independent: LAPACK on the dense matrix
    return g, np.sort_complex(ev[ev.real > 0])


@pytest.mark.parametrize("solver", ["dense", "lowrank", "quadrature", "auto"])
@pytest.mark.parametrize(
    "method,band", [("bt", None), ("mflmr", (0.0, 100.0)), ("flbt", (0.0, 100.0))]
)
def test_every_solver_keeps_the_unstable_pole(unstable, solver, method, band):
    g, exact = unstable
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bal = wr.Balancer(g, method, band, solver=solver)
        rom = bal.reduce(bal.nu + 4)
    assert bal.nu == exact.size == 1
    up = np.sort_complex(rom.poles()[rom.poles().real > 0])
    np.testing.assert_allclose(up, exact, rtol=1e-8)
    assert not rom.is_stable()
    assert rom.meta["unstable_states"] == 1


def test_sparse_split_is_exact_and_finds_a_complex_pair():
    g = _unstable(n=800, poles=(3.0,))
    A = g.A.tolil()
    A[400, 400], A[400, 401], A[401, 400], A[401, 401] = 0.5, 40.0, -40.0, 0.5
    g = SparseStateSpace(A.tocsc(), g.B, g.C)
    ev = sla.eigvals(A.toarray())
    exact = np.sort_complex(ev[ev.real > 0])
    s = sparse_split(g, (0.0, 40j))
    np.testing.assert_allclose(np.sort_complex(s.unstable.poles()), exact, rtol=1e-8)
    for w in (0.0, 7.0, 40.0):  # G = G_s + G_u at any frequency
        lhs = s.stable.evaluate(1j * w) + s.unstable.evaluate(1j * w)
        np.testing.assert_allclose(lhs, g.evaluate(1j * w), rtol=1e-9)


def test_an_eigenvalue_on_the_axis_is_refused_as_on_the_dense_path():
    d = -np.linspace(1.0, 50.0, 10)
    A = sp.block_diag([sp.diags(d), sp.csr_matrix([[0.0, 2.0], [-2.0, 0.0]])]).tocsc()
    g = SparseStateSpace(A, np.ones((12, 1)), np.ones((1, 12)))
    with pytest.raises(UnstableSystemError, match=r"^sys: has an eigenvalue .* imaginary axis"):
        unstable_eigenvalues(g)


def test_the_certificate_refuses_integrals_of_an_unstable_system_naming_solver():
    g = _unstable(n=600)
    from wingrom.lti.quadrature import axis_gramians

    (rc,), _ = axis_gramians(g, [np.asarray(g.B)], [False], tol=1e-6)
    with pytest.raises(MissedUnstableError, match=r"^solver: the controllability") as exc:
        certify_factors(g, [np.asarray(g.B)], [rc.Z])
    assert any(abs(z - 10.0) < 1.0 for z in exc.value.guesses)


def test_cli_reduce_reports_the_unstable_pole(tmp_path, unstable, capsys):
    from wingrom.cli import main

    g, exact = unstable
    path = tmp_path / "unstable.npz"
    g.to_dense().save(path)
    code = main(
        [
            "reduce",
            str(path),
            "--sparse",
            "--order",
            "2",
            "--method",
            "bt",
            "--solver",
            "quadrature",
            "--out",
            str(tmp_path / "rom.npz"),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    assert "stable=False" in out and "1 unstable poles kept exactly" in out
    assert f"{exact[0].real:.4f}"[:5] in out


def test_projection_methods_split_or_refuse_an_unstable_system():
    from wingrom.lti import StateSpace

    g = StateSpace(np.diag([-1.0, -2.0, -3.0, 4.0, -5.0, -6.0]), np.ones((6, 1)), np.ones((1, 6)))
    u = np.random.default_rng(0).standard_normal((300, 1))
    rom = wr.reduce(g, 3, "pod", u=u, dt=0.01)
    assert rom.meta["unstable_states"] == 1
    assert np.any(np.abs(rom.poles() - 4.0) < 1e-12)
    for method in ("bpod", "bt"):
        assert np.any(np.abs(wr.reduce(g, 3, method).poles() - 4.0) < 1e-10)
    for method in ("irka", "modal"):
        with pytest.raises(UnstableSystemError, match=r"^sys.A: .*non-negative real part"):
            wr.reduce(g, 3, method)


def test_wing_above_flutter_keeps_the_flutter_pair_or_refuses_naming_solver():
    """40 sections, zeta = 0.001, 90 m/s: one pair 6.035 +- 120.5j (dense QZ of 560 states)."""
    from wingrom.aero import Wing

    g = Wing.paper(n_sections=40).sparse_state_space(90.0, zeta=0.001, gust="uniform")
    ev = sla.eigvals(g.A.toarray(), g.E_or_identity.toarray())
    exact = np.sort_complex(ev[np.isfinite(ev) & (ev.real > 0)])
    assert exact.size == 2
    for method, band, solver in (
        ("flbt", (0.0, 2 * np.pi * 150), "lowrank"),
        ("bt", None, "quadrature"),
    ):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                bal = wr.Balancer(g, method, band, solver=solver)
            except UnstableSystemError as exc:
                assert str(exc).startswith("solver: "), str(exc)
                continue
        np.testing.assert_allclose(np.sort_complex(bal.unstable.poles()), exact, rtol=1e-8)


def test_the_certificate_holds_for_a_stable_descriptor_system_with_a_badly_scaled_equation():
    """Equation 0 multiplied by 1e-16: the raw pivots of ``j nu E - A`` (and of ``E``) are
    16 decades apart at every probe frequency, yet the system is the stable diagonal one
    ``x' = diag(-1, -10, -1e3) x + u``; its certificate must not call it singular."""
    s = np.array([1e-16, 1.0, 1.0])
    a = np.array([-1.0, -10.0, -1e3])
    g = SparseStateSpace(sp.diags(s * a), s[:, None], np.ones((1, 3)), E=sp.diags(s))
    assert probe_stability(g) < 1e-8
