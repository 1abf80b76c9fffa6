"""Low-rank balancing of sparse descriptor systems against the dense path.

The dense path (Schur-form Hammarling factors, checked against SLICOT AB09AD/SB03OD in
test_balanced and test_lyapunov) is the reference. The H-infinity comparison is
rigorous without the full model's norm: by the triangle inequality
``| ||G - R1|| - ||G - R2|| | <= ||R1 - R2||``, so ``||R1 - R2||_inf`` (exact, two small
ROMs) at most 5 % of a *lower bound* of ``||G - R2||_inf`` (a frequency grid, sparse
solves of the full model) proves the two errors agree to 5 %.
"""

import tracemalloc
import warnings

import numpy as np
import pytest
import scipy.sparse as sp
from benchdata import bench_path

import wingrom as wr
from wingrom.errors import MethodError
from wingrom.lti.sparse import SparseStateSpace
from wingrom.reduction.lowrank import choose_solver, lowrank_factors

RAIL_BAND = (0.0, 1.0)  # rad/s; the rail's poles reach from 1.8e-5 to ~1e3 rad/s
WING_BAND = (0.0, 2 * np.pi * 30)


def _sigma_max(G):
    return np.linalg.svd(np.moveaxis(G, 2, 0), compute_uv=False)[:, 0]


@pytest.fixture(scope="module")
def rail():
    return wr.load(bench_path("rail_1357"), sparse=True)


@pytest.fixture(scope="module")
def rail_pairs(rail):
    """(low-rank, dense) Balancers of rail_1357 for bt and mflmr, built once."""
    out = {}
    dense = rail.to_dense()  # one Schur form for both dense Balancers
    for method, band in (("bt", None), ("mflmr", RAIL_BAND)):
        lr = wr.Balancer(rail, method, band, solver="lowrank")
        # mflmr's |.| is taken in the given coordinates on both paths (see reduction.lowrank)
        de = wr.Balancer(dense, method, band, equilibrate=False)
        out[method] = (lr, de)
    return out


def _assert_hsv_agree(lr, de):
    h = de.hsv
    k = int(np.sum(h > 1e-6 * h[0]))
    assert lr.hsv.size >= k and lr.lowrank.nreliable >= k
    np.testing.assert_allclose(lr.hsv[:k], h[:k], rtol=1e-6)


@pytest.mark.parametrize("method", ["bt", "mflmr"])
def test_rail_1357_hsv_and_hinf_error_agree_with_dense(rail, rail_pairs, method):
    lr, de = rail_pairs[method]
    _assert_hsv_agree(lr, de)
    assert lr.lowrank.controllability.converged and lr.lowrank.observability.converged
    w_full = np.concatenate([[0.0], np.logspace(-6, 3, 60)])
    w_band = np.linspace(*RAIL_BAND, 25)
    G_full, G_band = rail.freqresp(w_full), rail.freqresp(w_band)
    for elim in ("truncate", "spa"):
        r_lr, r_de = lr.reduce(30, elimination=elim), de.reduce(30, elimination=elim)
        assert r_lr.is_stable()
        for w, G, band in ((w_full, G_full, None), (w_band, G_band, RAIL_BAND)):
            err_lb = float(np.max(_sigma_max(G - r_de.freqresp(w))))
            assert wr.hinf_norm(r_lr - r_de, band) <= 0.05 * err_lb, (elim, band)


@pytest.fixture(scope="module")
def wing():
    from wingrom.aero import Wing

    return Wing.paper().state_space(20.0, outputs=["tip_heave"])


@pytest.mark.parametrize("method", ["bt", "mflmr"])
def test_wing_hsv_and_hinf_error_agree_with_dense(wing, method):
    """The 182-state wing (not sparse, badly scaled, strongly non-normal) as a sparse model."""
    band = WING_BAND if method == "mflmr" else None
    lr = wr.Balancer(wr.as_sparse(wing), method, band, solver="lowrank")
    if method == "mflmr":  # entries up to 1e12: S(omega)B by the quadrature fallback
        assert lr.lowrank.band["method"] == "quadrature"
    de = wr.Balancer(wing, method, band, equilibrate=method == "bt")  # bt HSVs: invariant
    _assert_hsv_agree(lr, de)
    for elim in ("truncate", "spa"):
        r_lr, r_de = lr.reduce(10, elimination=elim), de.reduce(10, elimination=elim)
        assert r_lr.is_stable()
        for b in (None, WING_BAND):
            assert wr.hinf_norm(r_lr - r_de, b) <= 0.05 * wr.hinf_norm(wing - r_de, b)


def test_flbt_on_the_sparse_descriptor_wing_agrees_with_dense():
    """13 sections, M not inverted (E = diag(I, M, I)), where LR-ADI stalls: quadrature."""
    from wingrom.aero import Wing

    g = Wing.paper().sparse_state_space(40.0, gust="uniform")  # one gust profile
    band = (0.0, 2 * np.pi * 150.0)
    lr = wr.Balancer(g, "flbt", band, solver="lowrank")
    assert lr.lowrank.controllability.converged and lr.lowrank.observability.converged
    de = wr.Balancer(g.to_dense(), "flbt", band)  # TB01ID-equilibrated dense path
    k = lr.lowrank.nreliable
    assert k >= 8
    np.testing.assert_allclose(lr.hsv[:k], de.hsv[:k], rtol=1e-5)
    w = np.linspace(*band, 40)
    G = g.freqresp(w)  # sparse solves of the full model
    for r in (4, 8):
        r_lr, r_de = lr.reduce(r), de.reduce(r)
        assert r_lr.is_stable()
        err_de = float(np.max(_sigma_max(G - r_de.freqresp(w))))
        assert float(np.max(_sigma_max(r_lr.freqresp(w) - r_de.freqresp(w)))) <= 0.05 * err_de


@pytest.fixture(scope="module")
def wing20():
    """20 sections, Asjes 2 %, one gust profile, tip heave: lightly damped, badly scaled."""
    from wingrom.aero import Wing

    return Wing.paper(n_sections=20).sparse_state_space(
        40.0, damping="asjes", zeta=0.02, gust="uniform"
    )


def _assert_roms_agree(g, lr, de, band, orders=(4, 8)):
    """Low-rank ROMs within 1 % of the dense ROM's error on a grid (sparse solves)."""
    w = np.linspace(0.0, band[1], 40) if band else np.r_[0.0, np.geomspace(1e-1, 1e4, 40)]
    G = g.freqresp(w)
    for r in orders:
        for elim in ("truncate", "spa"):
            r_lr, r_de = lr.reduce(r, elimination=elim), de.reduce(r, elimination=elim)
            assert r_lr.is_stable(), (r, elim)
            err_de = float(np.max(_sigma_max(G - r_de.freqresp(w))))
            diff = float(np.max(_sigma_max(r_lr.freqresp(w) - r_de.freqresp(w))))
            assert diff <= 0.01 * err_de, (r, elim, diff, err_de)


def test_adi_stalls_on_the_wing_and_auto_integrates_the_gramians(wing20):
    """bt by ``lyapunov="auto"``: ADI stalls, the whole-axis quadrature takes over."""
    from wingrom.lti.sparse import coupled_part

    with pytest.warns(wr.errors.ConvergenceWarning, match=r"integrated by quadrature instead"):
        factors, info = lowrank_factors(wing20, "bt", lyapunov="auto")
    assert info.lyapunov == "quadrature" and (wing20.n, info.nstates) == (280, 160)
    hsv = np.linalg.svd(factors.cross(), compute_uv=False)
    part = coupled_part(wing20)[0].to_dense()  # the exact cut (test_quadrature)
    de = wr.Balancer(part, "bt", equilibrate=False)  # same coordinates
    k = int(np.sum(de.hsv > 1e-6 * de.hsv[0]))
    assert k >= 20
    np.testing.assert_allclose(hsv[:k], de.hsv[:k], rtol=1e-6)


@pytest.mark.parametrize("method", ["bt", "mflmr"])
def test_quadrature_solver_on_the_wing_agrees_with_dense(wing20, method):
    from wingrom.lti.sparse import coupled_part

    band = (0.0, 2 * np.pi * 150.0) if method == "mflmr" else None
    lr = wr.Balancer(wing20, method, band, solver="quadrature")
    assert lr.lowrank.lyapunov == "quadrature"
    de = wr.Balancer(coupled_part(wing20)[0].to_dense(), method, band, equilibrate=False)
    k = int(np.sum(de.hsv > 1e-6 * de.hsv[0]))
    assert k >= 10
    np.testing.assert_allclose(lr.hsv[:k], de.hsv[:k], rtol=1e-6)
    _assert_roms_agree(wing20, lr, de, band)


def test_dense_flbt_on_the_badly_scaled_40_section_wing_agrees_with_lowrank():
    """to_dense() of 40 sections (E^{-1} A entries up to 4e14): the blocked Hammarling
    factor was wrong by ~1e230 there (overflow, zero HSVs); the probe residual redoes it."""
    from wingrom.aero import Wing

    g = Wing.paper(n_sections=40).sparse_state_space(
        40.0, damping="asjes", zeta=0.02, gust="uniform"
    )
    band = (0.0, 2 * np.pi * 150.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", wr.errors.IndefiniteGramianWarning)
        de = wr.Balancer(g.to_dense(), "flbt", band, equilibrate=False)  # same coordinates
    lr = wr.Balancer(g, "flbt", band, solver="lowrank")  # quadrature: no Lyapunov solve
    k = lr.lowrank.nreliable
    assert k >= 5 and np.all(np.isfinite(de.hsv))
    np.testing.assert_allclose(de.hsv[:k], lr.hsv[:k], rtol=1e-4)


def test_reduce_api_and_auto_solver(rail, rail_pairs):
    rom = wr.reduce(rail, 5, "bt", solver="lowrank", elimination="spa")
    assert rom.n == 5 and rom.meta["elimination"] == "spa"
    bal = rail_pairs["bt"][0]
    bf = bal.reduce(8, balancing="bfsr")  # W^T E T on the descriptor path
    np.testing.assert_allclose(
        bf.freqresp([1e-3, 1.0]), bal.reduce(8).freqresp([1e-3, 1.0]), rtol=1e-8
    )
    assert choose_solver(rail, "auto", "bt") == "dense"  # 1357 states: small enough
    assert choose_solver(_chain(3000), "auto", "bt") == "lowrank"
    assert choose_solver(_chain(3000), "auto", "flbt") == "lowrank"
    assert choose_solver(_chain(3000), "auto", "bpod") == "dense"
    assert choose_solver(rail.to_dense(), "auto", "bt") == "dense"


def test_lowrank_bad_options(rail):
    with pytest.raises(MethodError, match=r"^solver: the low-rank path implements"):
        wr.Balancer(rail, "mflmr-paper", band=(0.0, 1.0), solver="lowrank")
    with pytest.raises(wr.WingromError, match=r"^band: the quadrature Gramians need finite"):
        wr.Balancer(rail, "flbt", band=(1.0, np.inf), solver="lowrank")
    with pytest.raises(MethodError, match=r"^solver: unknown value"):
        wr.Balancer(rail, "bt", solver="sparse")
    with pytest.raises(MethodError, match=r"^equilibrate: the low-rank path"):
        wr.Balancer(rail, "bt", solver="lowrank", equilibrate=True)
    with pytest.raises(MethodError, match=r"^band: method 'bt'"):
        wr.Balancer(rail, "bt", band=(0.0, 1.0), solver="lowrank")
    with pytest.raises(wr.BandError, match=r"^band:"):
        wr.Balancer(rail, "mflmr", solver="lowrank")
    with pytest.raises(MethodError, match=r"^solver_options: unknown key\(s\) \['adi_tol'\]"):
        wr.Balancer(rail, "bt", solver="lowrank", solver_options={"adi_tol": 1e-10})
    with pytest.raises(MethodError, match=r"^solver_options: the dense path takes none"):
        wr.Balancer(rail, "bt", solver="dense", solver_options={"tol": 1e-10})
    with pytest.raises(wr.WingromError, match=r"^solver_options\['tol'\]"):
        wr.Balancer(rail, "bt", solver="lowrank", solver_options={"tol": -1.0})
    with pytest.raises(MethodError, match=r"^lyapunov: unknown value 'lu'"):
        lowrank_factors(rail, "bt", lyapunov="lu")


def test_auto_raises_on_an_unstable_system_rather_than_integrate():
    """ADI's instability signal (no progress) is raised; quadrature would build a ROM."""
    d = -np.linspace(1.0, 50.0, 200)
    d[0] = 0.5
    g = SparseStateSpace(sp.diags(d).tocsc(), np.ones((200, 1)), np.ones((1, 200)))
    with pytest.raises(wr.errors.ConvergenceError, match=r"^shifts: .*unstable"):
        lowrank_factors(g, "bt", lyapunov="auto")


def test_solver_options_that_would_be_ignored_are_errors(rail):
    with pytest.raises(MethodError, match=r"^solver_options: \['tol'\] do not apply"):
        wr.Balancer(rail, "bt", solver="quadrature", solver_options={"tol": 1e-10})
    with pytest.raises(MethodError, match=r"^solver_options: \['band_tol'\] do not apply"):
        wr.Balancer(rail, "bt", solver="lowrank", solver_options={"band_tol": 1e-6})
    with pytest.raises(MethodError, match=r"^solver_options: \['axis_tol'\] do not apply"):
        wr.Balancer(rail, "bt", solver="lowrank", solver_options={"axis_tol": 1e-6})


def test_solver_options_reach_the_adi(rail):
    """A looser ADI tolerance stops earlier, at a residual between the two tolerances."""
    loose = wr.Balancer(rail, "bt", solver="lowrank", solver_options={"tol": 1e-6})
    res = loose.lowrank.controllability.residual
    assert 1e-12 < res <= 1e-6 and loose.lowrank.controllability.converged


def _chain(n, seed=1):
    """A sparse, stable, non-symmetric chain (poles spread over [-1e3, -1], complex
    ones from the skew coupling) with 2 inputs and 2 outputs."""
    rng = np.random.default_rng(seed)
    d = np.geomspace(1.0, 1e3, n)
    c = 0.25 * np.sqrt(d[:-1] * d[1:])
    A = sp.diags([c, -d, -c], [-1, 0, 1], format="csc")
    return SparseStateSpace(A, rng.standard_normal((n, 2)), rng.standard_normal((2, n)))


def test_no_dense_n_by_n_on_the_lowrank_path():
    """n = 40000: one dense n x n array is 12.8 GB; the whole reduction stays under 3 % of it."""
    g = _chain(40_000)
    tracemalloc.start()
    try:
        bal = wr.Balancer(g, "bt", solver="lowrank")
        rom = bal.reduce(10)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert rom.n == 10 and rom.is_stable()
    assert peak < 0.03 * 8 * g.n**2, f"peak traced allocation {peak / 1e6:.0f} MB"
    # the ROM is accurate where it is checked by sparse solves of the full model
    w = np.logspace(-2, 2, 7)
    err = np.max(_sigma_max(g.freqresp(w) - rom.freqresp(w)))
    assert err <= bal.error_bound(10)


def test_no_dense_n_by_n_on_the_flbt_quadrature_path():
    """Band Gramians by quadrature, n = 20000 (an n x n array: 3.2 GB): n x k arrays only.

    The peak is the two raw factors (n x 2m and n x 2p per node, compressed panel by
    panel at the end), their per-panel pieces and the balancing products: a few times
    the raw factors, not an n x n array.
    """
    g = _chain(20_000)
    band = (0.0, 2.0)
    tracemalloc.start()
    try:
        bal = wr.Balancer(g, "flbt", band, solver="lowrank")
        rom = bal.reduce(12)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    lr = bal.lowrank
    assert lr.controllability.converged and lr.observability.converged
    nodes = lr.controllability.iterations
    factors = 8 * g.n * 2 * nodes * (g.ninputs + g.noutputs)
    assert peak < 3 * factors, f"peak {peak / 1e6:.0f} MB, raw factors {factors / 1e6:.0f} MB"
    assert peak < 0.2 * 8 * g.n**2, f"peak traced allocation {peak / 1e6:.0f} MB"
    w = np.linspace(*band, 5)
    err = np.max(_sigma_max(g.freqresp(w) - rom.freqresp(w)))
    assert err <= 1e-3 * np.max(_sigma_max(g.freqresp(w)))


def test_svd_of_the_cross_product_by_a_certified_sketch(monkeypatch):
    """Numerically low rank: the sketch's SVD; full rank: the full SVD; both vs LAPACK's."""
    from wingrom.reduction import balanced

    rng = np.random.default_rng(3)
    shapes = []
    svd = balanced._svd
    monkeypatch.setattr(balanced, "_svd", lambda M: shapes.append(M.shape) or svd(M))
    L, R = rng.standard_normal((700, 150)), rng.standard_normal((150, 900))
    M = (L * np.geomspace(1.0, 1e-14, 150)) @ R
    tol = 700 * np.finfo(float).eps
    U, s, Vt = balanced._svd_low_rank(M, tol)
    ref = np.linalg.svd(M, compute_uv=False)
    k = int(np.sum(ref > tol * ref[0]))
    assert shapes == [(256, 900)] and k > 100
    np.testing.assert_allclose(s[:k], ref[:k], rtol=0, atol=1e-12 * ref[0])
    np.testing.assert_allclose((U[:, :k] * s[:k]) @ Vt[:k], M, atol=1e-11 * ref[0])
    shapes.clear()
    F = rng.standard_normal((600, 700))
    s_full = balanced._svd_low_rank(F, tol)[1]
    assert shapes[-1] == (600, 700)  # the sketch could not certify: the full SVD
    np.testing.assert_allclose(s_full, np.linalg.svd(F, compute_uv=False), rtol=1e-12)


def test_no_dense_n_by_n_on_the_axis_quadrature_path():
    """``bt`` by whole-axis quadrature, n = 12000 (an n x n array: 1.15 GB): n x k arrays only.

    The peak is the raw factors (n x 2(m + p) per node) and their panel pieces, not n x n.
    """
    g = _chain(12_000)
    tracemalloc.start()
    try:
        bal = wr.Balancer(g, "bt", solver="quadrature")
        rom = bal.reduce(10)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    lr = bal.lowrank
    assert lr.lyapunov == "quadrature" and lr.controllability.converged
    raw = 8 * g.n * 2 * lr.controllability.iterations * (g.ninputs + g.noutputs)
    assert peak < 2 * raw, f"peak {peak / 1e6:.0f} MB, raw factors {raw / 1e6:.0f} MB"
    assert peak < 0.6 * 8 * g.n**2, f"peak traced allocation {peak / 1e6:.0f} MB"
    w = np.logspace(-2, 2, 7)
    assert rom.is_stable()
    assert np.max(_sigma_max(g.freqresp(w) - rom.freqresp(w))) <= bal.error_bound(10)
