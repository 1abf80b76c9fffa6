"""Balanced, frequency-limited (GJ), MFLMR and modal reduction against SLICOT and theory."""

import warnings

import numpy as np
import pytest
import slycot
from benchdata import SMALL_BENCHMARKS, ab09_example_system, bench_data, read_slicot_res
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wingrom as wr

W_GRID = np.logspace(-3, 5, 3000)


def _markov(sys, k=6):
    out, Ak = [], np.eye(sys.n)
    for _ in range(k):
        out.append(sys.C @ Ak @ sys.B)
        Ak = Ak @ sys.A
    return np.array(out)


def _slycot_hsv(sys, equil="N"):
    n, m, p = sys.n, sys.ninputs, sys.noutputs
    *_, hsv = slycot.ab09ad(
        "C", "B", equil, n, m, p, sys.A.copy(), sys.B.copy(), sys.C.copy(), nr=1, tol=0.0
    )
    return hsv


@pytest.mark.parametrize("name", SMALL_BENCHMARKS)
def test_bt_hsv_agree_with_slicot_and_published(name, benchmarks):
    sys = benchmarks[name]
    bal = wr.Balancer(sys, "bt")
    ref = _slycot_hsv(sys)
    # sigma_k is computed to ~eps * sigma_1 absolute, so relative 1e-8 is meaningful for
    # sigma_k > 1e-7 sigma_1; every sigma_k must still agree to 1e-8 sigma_1 absolute
    sig = ref > 1e-7 * ref[0]
    np.testing.assert_allclose(bal.hsv[sig], ref[sig], rtol=1e-8)
    np.testing.assert_allclose(bal.hsv, ref, rtol=0, atol=1e-8 * ref[0])
    data = bench_data(name)
    if "hsv" in data:
        pub = data["hsv"].ravel()
        k = int(np.sum(pub > 1e-6 * pub[0]))
        np.testing.assert_allclose(bal.hsv[:k], pub[:k], rtol=2e-5)


@pytest.mark.parametrize("damping", ["modal", "asjes"])
def test_bt_hsv_agree_with_slicot_on_the_wing(damping):
    """The paper's wing (78 gust inputs, tip heave), against AB09AD with its own scaling.

    Its observability Gramian is numerically rank ~85 of 182 (the blocked Hammarling
    keeps its singular blocks, see test_lyapunov). AB09AD needs EQUIL='S' here: without
    scaling its HSVs of this badly scaled model are off by up to 0.3 % above 1e-7 sigma_1.
    """
    from wingrom import study
    from wingrom.study import StudyConfig

    sys = study.build_model(StudyConfig(), damping)
    ref = _slycot_hsv(sys, equil="S")
    bal = wr.Balancer(sys, "bt")
    sig = ref > 1e-7 * ref[0]
    assert sig.sum() > 60
    np.testing.assert_allclose(bal.hsv[sig], ref[sig], rtol=1e-8)
    np.testing.assert_allclose(bal.hsv, ref, rtol=0, atol=1e-8 * ref[0])


def test_ab09ad_example_reproduced():
    sys = ab09_example_system()
    res = read_slicot_res("AB09AD")
    bal = wr.Balancer(sys, "bt")
    np.testing.assert_allclose(
        bal.hsv, res["The Hankel singular values HSV are"].ravel(), atol=6e-5
    )
    rom = bal.reduce(5)
    ref = wr.StateSpace(
        res["The reduced state dynamics matrix Ar is"],
        res["The reduced input/state matrix Br is"],
        res["The reduced state/output matrix Cr is"],
    )
    np.testing.assert_allclose(
        _markov(rom, 4), _markov(ref, 4), atol=2e-3 * np.abs(_markov(ref, 4)).max()
    )
    np.testing.assert_allclose(
        np.sort_complex(rom.poles()), np.sort_complex(ref.poles()), atol=2e-4
    )


def test_ab09bd_example_reproduced():
    sys = ab09_example_system()
    res = read_slicot_res("AB09BD")
    rom = wr.Balancer(sys, "bt").reduce(5, elimination="spa")
    np.testing.assert_allclose(rom.D, res["The reduced input/output matrix Dr is"], atol=6e-5)
    ref = wr.StateSpace(
        res["The reduced state dynamics matrix Ar is"],
        res["The reduced input/state matrix Br is"],
        res["The reduced state/output matrix Cr is"],
        res["The reduced input/output matrix Dr is"],
    )
    w = np.logspace(-2, 2, 50)
    np.testing.assert_allclose(rom.freqresp(w), ref.freqresp(w), atol=2e-3)


BANDS = {
    "building": (0.0, 10.0),
    "CDplayer": (10.0, 1000.0),
    "iss": (0.0, 1.0),
    "heat-cont": (0.0, 1.0),
    "beam": (0.0, 1.0),
    "random": (0.0, 100.0),
    "heatmodel": (0.0, 1.0),
}


@pytest.mark.parametrize("method", ["bt", "mflmr", "mflmr-paper"])
@pytest.mark.parametrize("name", SMALL_BENCHMARKS)
def test_every_order_is_stable(name, method, benchmarks):
    sys = benchmarks[name]
    bal = wr.Balancer(sys, method, None if method == "bt" else BANDS[name])
    top = min(bal.nmin, sys.n - 1)
    for r in range(1, top + 1):
        for elim in ("truncate", "spa"):
            rom = bal.reduce(r, elimination=elim)
            assert rom.n == r
            assert rom.is_stable(), (name, method, r, elim, rom.poles().real.max())
    for r in range(top + 1, sys.n):
        with pytest.raises(wr.OrderError, match="numerically minimal"):
            bal.reduce(r)


def test_flbt_reports_instability_where_mflmr_does_not(benchmarks):
    """README of the benchmarks: GJ gives unstable ROMs on ISS [0,1] r=20 etc."""
    unstable = 0
    for name, band, r in [("building", (0, 10), 20), ("iss", (0, 1), 20), ("beam", (0, 1), 20)]:
        sys = benchmarks[name]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", wr.IndefiniteGramianWarning)
            flbt = wr.Balancer(sys, "flbt", band)
        assert flbt.inertia is not None
        if r <= flbt.nmin:
            unstable += not flbt.reduce(r).is_stable()
        assert wr.Balancer(sys, "mflmr", band).reduce(r).is_stable()
    assert unstable >= 1


def test_flbt_warns_on_indefinite_gramians(benchmarks):
    with pytest.warns(wr.IndefiniteGramianWarning, match="indefinite"):
        bal = wr.Balancer(benchmarks["random"], "flbt", (0.0, 100.0))
    assert bal.inertia["controllability"][1] > 0


@pytest.mark.parametrize("name", ["building", "CDplayer", "iss", "heatmodel"])
def test_bt_error_bound_and_spa_dc_gain(name, benchmarks):
    sys = benchmarks[name]
    bal = wr.Balancer(sys, "bt")
    G = sys.freqresp(W_GRID)
    dc = sys.dcgain()
    scale = wr.hinf_norm(sys)  # building and ISS have zero DC gain: compare against the peak
    for r in (2, 6, 10, 20):
        bound = bal.error_bound(r)
        for elim in ("truncate", "spa"):
            rom = bal.reduce(r, elimination=elim)
            err = np.max(np.linalg.norm(G - rom.freqresp(W_GRID), ord=2, axis=(0, 1)))
            assert err <= bound * (1 + 1e-9)
            assert wr.hinf_norm(sys - rom) <= bound * (1 + 1e-8)
        spa = bal.reduce(r, elimination="spa")
        np.testing.assert_allclose(spa.dcgain(), dc, rtol=1e-7, atol=1e-10 * scale)


@pytest.mark.parametrize("name", ["building", "CDplayer", "iss"])
def test_mflmr_error_bound_holds(name, benchmarks):
    sys = benchmarks[name]
    bal = wr.Balancer(sys, "mflmr", BANDS[name])
    for r in (4, 10, 20):
        bound = bal.error_bound(r)
        assert bound is not None
        for elim in ("truncate", "spa"):
            assert wr.hinf_norm(sys - bal.reduce(r, elimination=elim)) <= bound * (1 + 1e-8)


def test_bfsr_and_sr_give_the_same_transfer_function(benchmarks):
    sys = benchmarks["CDplayer"]
    bal = wr.Balancer(sys, "mflmr", (10.0, 1000.0))
    w = np.logspace(0, 4, 200)
    a = bal.reduce(12).freqresp(w)
    b = bal.reduce(12, balancing="bfsr").freqresp(w)
    assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(a))


def test_mflmr_beats_bt_in_band(benchmarks):
    sys = benchmarks["iss"]
    band = (0.0, 1.0)
    bt = wr.Balancer(sys, "bt").reduce(10)
    fl = wr.Balancer(sys, "mflmr", band).reduce(10)
    assert wr.hinf_norm(sys - fl, band=band) < wr.hinf_norm(sys - bt, band=band)


def test_tol_and_energy_order_selection(benchmarks):
    sys = benchmarks["building"]
    bal = wr.Balancer(sys, "bt")
    rom = bal.reduce(tol=1e-4)
    assert bal.error_bound(rom.n) <= 1e-4 < bal.error_bound(rom.n - 1)
    assert wr.hinf_norm(sys - rom) <= 1e-4
    rom = bal.reduce(energy=0.9)
    kept = np.cumsum(bal.hsv) / bal.hsv.sum()
    assert kept[rom.n - 1] >= 0.9 > (kept[rom.n - 2] if rom.n > 1 else 0)


def test_reduce_shortcut_and_python_control_interop(benchmarks):
    control = pytest.importorskip("control")
    sys = benchmarks["CDplayer"]
    rom = wr.reduce(sys, 10, method="bt")
    ref = wr.StateSpace.from_control(control.balred(sys.to_control(), 10))
    w = np.logspace(-1, 5, 300)
    np.testing.assert_allclose(rom.freqresp(w), ref.freqresp(w), rtol=1e-6, atol=1e-8 * 2.3e6)


def test_modal_keeps_dominant_in_band_modes(benchmarks):
    sys = benchmarks["building"]
    band = (0.0, 10.0)
    prev = np.inf
    for r in (4, 8, 12):
        rom = wr.modal_reduce(sys, r, band)
        assert rom.is_stable()
        # kept eigenvalues are eigenvalues of A
        ev = sys.poles()
        assert all(np.min(np.abs(ev - e)) < 1e-8 * abs(e) for e in rom.poles())
        err = wr.hinf_norm(sys - rom, band=band)
        assert err <= prev * (1 + 1e-9)
        prev = err
    spa = wr.modal_reduce(sys, 8, band, elimination="spa")
    np.testing.assert_allclose(spa.dcgain(), sys.dcgain(), rtol=1e-8, atol=1e-12)
    with pytest.raises(wr.OrderError, match="pair"):
        for r in range(1, 10):
            wr.modal_reduce(sys, r, band)


# ---------------------------------------------------------------- hypothesis
@st.composite
def stiff_mimo(draw):
    k = draw(st.integers(3, 9))
    m = draw(st.integers(1, 3))
    p = draw(st.integers(1, 3))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    wn = 10.0 ** rng.uniform(0, 5, k)  # natural frequencies over five decades
    zeta = rng.uniform(0.001, 0.05, k)  # 0.1 % to 5 % damping
    blocks = [np.array([[0.0, 1.0], [-(w**2), -2 * z * w]]) for w, z in zip(wn, zeta, strict=True)]
    A = np.zeros((2 * k, 2 * k))
    for i, b in enumerate(blocks):
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = b
    Q = np.linalg.qr(rng.standard_normal((2 * k, 2 * k)))[0]
    T = Q @ np.diag(10.0 ** rng.uniform(-1, 1, 2 * k))
    A = np.linalg.solve(T, A @ T)
    B = np.linalg.solve(T, rng.standard_normal((2 * k, m)))
    C = rng.standard_normal((p, 2 * k)) @ T
    return wr.StateSpace(A, B, C)


# derandomized, as the fuzz tests: the same 25 systems on every run, so CI is reproducible;
# the one violation a random draw found is kept below as a known failure
@settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=True,
)
@given(stiff_mimo())
def test_every_order_stable_on_stiff_lightly_damped_mimo(sys):
    for method, band in (("bt", None), ("mflmr", (0.0, 100.0))):
        bal = wr.Balancer(sys, method, band)
        for r in range(1, min(bal.nmin, sys.n - 1) + 1):
            for elim in ("truncate", "spa"):
                rom = bal.reduce(r, elimination=elim)
                assert rom.is_stable(), (method, r, elim)
                if method == "bt" and elim == "truncate" and r % 2 == 0:
                    assert wr.hinf_norm(sys - rom) <= bal.error_bound(r) * (1 + 1e-7)


def _stiff_mimo_from_seed(k, m, p, seed):
    """The system ``stiff_mimo`` draws for these integers (the same construction)."""
    rng = np.random.default_rng(seed)
    wn = 10.0 ** rng.uniform(0, 5, k)
    zeta = rng.uniform(0.001, 0.05, k)
    A = np.zeros((2 * k, 2 * k))
    for i, (w, z) in enumerate(zip(wn, zeta, strict=True)):
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[0.0, 1.0], [-(w**2), -2 * z * w]]
    Q = np.linalg.qr(rng.standard_normal((2 * k, 2 * k)))[0]
    T = Q @ np.diag(10.0 ** rng.uniform(-1, 1, 2 * k))
    A = np.linalg.solve(T, A @ T)
    B = np.linalg.solve(T, rng.standard_normal((2 * k, m)))
    return wr.StateSpace(A, B, rng.standard_normal((p, 2 * k)) @ T)


def test_bt_bound_on_the_stiff_system_holds_up_to_the_warned_floor():
    """|A| up to 3.7e10, poles to 9.1e4 rad/s, 0.1-5 % damping: the model's own rounding.

    The order-16 error on a grid (0.0400) exceeds the bound 2 (s17 + s18) = 0.0264; so do
    SLICOT AB09AD's (0.055 with its scaling, 0.100 without; 0.065 and 0.097 against the
    exact modal response), and the given realisation's
    transfer function differs from its exact modal one by 0.0102. The floor measures
    that and ``reduce`` says so before returning. (AB09AD is not called here: slycot's
    wrapper corrupts the heap on this system, measured: "free(): invalid size".)
    """
    sys = _stiff_mimo_from_seed(9, 2, 1, 60)
    bal = wr.Balancer(sys, "bt")
    w = np.logspace(-1, 6, 20000)
    with pytest.warns(wr.errors.AccuracyWarning, match=r"^order: the a-priori bound .* floor"):
        rom = bal.reduce(16)
    err = float(np.max(np.abs(sys.freqresp(w) - rom.freqresp(w))))
    bound, floor = bal.error_bound(16), bal.error_floor(16)
    assert err > bound  # the bound alone does not hold here ...
    assert err <= bound + floor  # ... up to the floor it does


# ------------------------------------------------------------------- errors
def _sys():
    return ab09_example_system()


@pytest.mark.parametrize(
    "call, err, name",
    [
        (lambda: wr.Balancer(_sys(), "nope"), wr.MethodError, "method"),
        (lambda: wr.Balancer(_sys(), "mflmr"), wr.BandError, "band"),
        (lambda: wr.Balancer(_sys(), "mflmr", (5.0, 1.0)), wr.BandError, "band"),
        (lambda: wr.Balancer(_sys(), "mflmr", (-1.0, 1.0)), wr.BandError, "band"),
        (lambda: wr.Balancer(_sys(), "flbt", (1.0, 1.0)), wr.BandError, "band"),
        (lambda: wr.Balancer(_sys(), "bt", (0.0, 1.0)), wr.MethodError, "band"),
        (lambda: wr.Balancer(_sys()).reduce(0), wr.OrderError, "order"),
        (lambda: wr.Balancer(_sys()).reduce(7), wr.OrderError, "order"),
        (lambda: wr.Balancer(_sys()).reduce(2.5), wr.WingromError, "order"),
        (lambda: wr.Balancer(_sys()).reduce(), wr.OrderError, "order"),
        (lambda: wr.Balancer(_sys()).reduce(3, elimination="x"), wr.MethodError, "elimination"),
        (lambda: wr.Balancer(_sys()).reduce(3, balancing="x"), wr.MethodError, "balancing"),
        (lambda: wr.Balancer(_sys(), "flbt", (0, 1)).reduce(tol=1e-3), wr.OrderError, "tol"),
        (lambda: wr.Balancer(_sys()).reduce(energy=1.5), wr.OrderError, "energy"),
        (lambda: wr.Balancer(_sys()).reduce(energy=1 - 1e-15), wr.OrderError, "energy"),
        (
            lambda: wr.Balancer(
                wr.StateSpace(np.diag([-1.0, 0.0]), np.ones((2, 1)), np.ones((1, 2)))
            ),
            wr.UnstableSystemError,
            "sys.A",
        ),
        (
            lambda: wr.Balancer(wr.StateSpace(-np.eye(3), np.ones((3, 2)), np.eye(3))),
            wr.RankError,
            "B",
        ),
        (lambda: wr.Balancer("not a system"), wr.WingromError, "sys"),
        (
            lambda: (
                wr.reduce(_sys(), 3, method="modal", band=(0, 1)).n and wr.modal_reduce(_sys(), 0)
            ),
            wr.OrderError,
            "order",
        ),
        (lambda: wr.Balancer(_sys(), rank_tol=-1.0), wr.WingromError, "rank_tol"),
    ],
)
def test_bad_input_raises_named_error(call, err, name):
    with pytest.raises(err) as exc:
        call()
    assert isinstance(exc.value, wr.WingromError)
    assert str(exc.value).startswith(name)


def test_spread_response_matches_python_control_at_the_lightest_damped_resonances():
    """The error floor's evaluation of the balanced side (one Hessenberg form, banded LU)
    against python-control's frequency response, at the frequencies it picks."""
    import control

    from wingrom.reduction.balanced import _hessenberg_response, _spread_frequencies

    rng = np.random.default_rng(3)
    k = 40
    wn, zeta = 10.0 ** rng.uniform(0, 3, k), rng.uniform(0.001, 0.05, k)
    ev = np.concatenate([-zeta * wn + 1j * wn * np.sqrt(1 - zeta**2), [-5.0]])
    w = _spread_frequencies(np.concatenate([ev, ev.conj()]), 8)
    assert w.size <= 2 * 8 + 1 and w[0] == 0.0
    assert np.abs(ev[np.argmin(np.abs(ev.real))].imag) in w  # the lightest-damped resonance
    assert np.abs(ev[np.argmin(-ev.real / np.abs(ev))].imag) in w
    n = 12
    A = rng.standard_normal((n, n)) - 4.0 * np.eye(n)
    B, C, D = rng.standard_normal((n, 2)), rng.standard_normal((3, n)), rng.standard_normal((3, 2))
    G = _hessenberg_response(A, B, C, D, w)
    ref = control.StateSpace(A, B, C, D).frequency_response(w).fresp
    assert np.allclose(G, ref, rtol=1e-10, atol=1e-12)
