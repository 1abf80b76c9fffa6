"""Every entry of the reduction catalog keeps the promises it declares, and one more entry
is all a new method needs.

Conformance (parametrised over the catalog): the order limits, what each method does with
a band (required, optional, refused), stability where the entry promises it, unknown
keywords refused, declared defaults equal to the defaults used, and balanced truncation's
Hankel singular values and error bound against SLICOT (python-control ``hsvd``) and the
exact H-infinity error. Extension: a toy method ("keep the leading Schur states", one
entry) registered for a test runs in ``wr.reduce``, in the study and in the report, and
``import wingrom`` with it registered first works.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
import scipy.linalg as sla

import wingrom as wr
from wingrom.errors import MethodError, OrderError, WingromError
from wingrom.lti import StateSpace, hinf_norm
from wingrom.reduction import catalog, registry
from wingrom.reduction.catalog import REQUIRED, Entry
from wingrom.reduction.registry import Method

BAND = (0.0, 5.0)
_U = np.random.default_rng(3).standard_normal((400, 2))


def _system() -> StateSpace:
    """A stable 6-state MIMO system with distinct real poles and distinct HSVs."""
    rng = np.random.default_rng(11)
    Q = np.eye(6) + 0.3 * rng.standard_normal((6, 6))
    A = Q @ np.diag([-0.5, -1.0, -2.0, -4.0, -8.0, -16.0]) @ np.linalg.inv(Q)
    return StateSpace(A, rng.standard_normal((6, 2)), rng.standard_normal((2, 6)))


def _given(e: Entry, band: bool = True) -> dict:
    """The arguments a method needs besides the order: its band and training input."""
    kw = {"band": BAND} if band and e.info.band == "required" else {}
    if e.trains:
        kw.update(u=_U, dt=0.01)
    return kw


ENTRIES = list(catalog.CATALOG.values())
IDS = [e.name for e in ENTRIES]


@pytest.mark.parametrize("e", ENTRIES, ids=IDS)
def test_the_catalog_and_the_registry_list_the_same_methods(e):
    assert registry.METHODS[e.name] is e.info
    assert registry.entry(e.name) is e
    assert (e.dense_gramians is not None) == (e.info.kind == "balanced")
    assert (e.lowrank_gramians is not None) == (e.info.lowrank is not None)


@pytest.mark.parametrize("e", ENTRIES, ids=IDS)
@pytest.mark.parametrize("order", [0, 6, 7, -1])
def test_orders_outside_1_to_n_minus_1_are_refused(e, order):
    with pytest.raises(OrderError, match=r"^order"):
        wr.reduce(_system(), order, e.name, **_given(e))


@pytest.mark.parametrize("e", ENTRIES, ids=IDS)
def test_every_order_in_range_gives_that_order(e):
    g = _system()
    for r in range(1, g.n):
        assert wr.reduce(g, r, e.name, **_given(e)).n == r


@pytest.mark.parametrize("e", ENTRIES, ids=IDS)
def test_band_is_required_used_or_refused_as_declared(e):
    g = _system()
    if e.info.band == "refused":
        with pytest.raises(MethodError, match=r"^band"):
            wr.reduce(g, 2, e.name, band=BAND, **_given(e))
        return
    if e.info.band == "required":
        with pytest.raises(WingromError, match=r"^band"):
            wr.reduce(g, 2, e.name, **_given(e, band=False))
    # the band is used: a band around the fast poles keeps other dynamics than one
    # around the slow ones
    w = [0.0, 0.7, 3.0, 12.0]
    slow = wr.reduce(g, 2, e.name, band=(0.0, 0.6), **_given(e, band=False))
    fast = wr.reduce(g, 2, e.name, band=(10.0, 40.0), **_given(e, band=False))
    assert not np.allclose(slow.freqresp(w), fast.freqresp(w), rtol=1e-6)


@pytest.mark.parametrize("e", [e for e in ENTRIES if e.info.stable], ids=lambda e: e.name)
def test_promised_stability_holds_at_every_order(e):
    g = _system()
    for r in range(1, g.n):
        assert wr.reduce(g, r, e.name, **_given(e)).is_stable(), r


@pytest.mark.parametrize("e", ENTRIES, ids=IDS)
def test_unknown_keywords_are_refused_by_name(e):
    with pytest.raises(MethodError, match=r"^frobnicate"):
        wr.reduce(_system(), 2, e.name, frobnicate=1, **_given(e))
    with pytest.raises(MethodError, match=r"^frobnicate"):
        e.prepare(_system(), **_given(e), frobnicate=1)


@pytest.mark.parametrize("e", ENTRIES, ids=IDS)
def test_declared_defaults_are_the_defaults_used(e):
    g = _system()
    plain = wr.reduce(g, 3, e.name, **_given(e))
    defaults = {
        o.name: o.default
        for o in e.options
        if o.default is not REQUIRED and o.name not in ("tol", "energy")
    }
    explicit = wr.reduce(g, 3, e.name, **_given(e), **defaults)
    w = [0.0, 0.5, 3.0, 40.0]
    assert np.allclose(plain.freqresp(w), explicit.freqresp(w), rtol=1e-12, atol=0)


@pytest.mark.parametrize("e", ENTRIES, ids=IDS)
def test_a_training_input_is_required_exactly_when_declared(e):
    g = _system()
    if e.trains:
        with pytest.raises(MethodError, match=r"^u, dt"):
            wr.reduce(g, 2, e.name, **_given(e, band=True) | {"u": None, "dt": None})
    else:
        with pytest.raises(MethodError, match=r"^u"):
            wr.reduce(g, 2, e.name, u=_U, **_given(e))


def test_bt_hsvs_and_bound_against_slicot_and_the_exact_error():
    control = pytest.importorskip("control")
    g = _system()
    ref = control.hsvd(control.ss(g.A, g.B, g.C, g.D))  # SLICOT AB13AD
    prepared = catalog.entry("bt").prepare(g)
    np.testing.assert_allclose(prepared.hsv, ref, rtol=1e-9)
    for r in range(1, g.n):
        err = hinf_norm(g - prepared.reduce(r), rtol=1e-8)
        assert err <= prepared.error_bound(r) * (1 + 1e-6)  # Enns-Glover


def test_mflmr_bound_holds_on_the_exact_error():
    g = _system()
    prepared = catalog.entry("mflmr").prepare(g, BAND)
    for r in range(1, g.n):
        bound = prepared.error_bound(r)
        if bound is not None:
            assert hinf_norm(g - prepared.reduce(r), rtol=1e-8) <= bound * (1 + 1e-6)


def test_modal_keeps_a_subset_of_the_poles():
    g = _system()
    for r in range(1, g.n):
        kept = np.sort(wr.reduce(g, r, "modal").poles().real)
        assert all(np.min(np.abs(g.poles().real - p)) < 1e-8 for p in kept)


# ------------------------------------------------------------------ a ninth method
def _leading_schur(prepared, order, *, elimination=None):
    """Galerkin projection onto the leading invariant subspace of the real Schur form."""
    from wingrom.checks import order as check_order

    s = prepared.sys
    r = check_order(order, s.n)
    T, Z = sla.schur(s.A, output="real")
    if r < s.n and abs(T[r, r - 1]) > 0:
        raise OrderError(f"order: {r} splits a complex pair; choose {r - 1} or {r + 1}")
    V = Z[:, :r]
    rom = StateSpace(V.T @ s.A @ V, V.T @ s.B, s.C @ V, s.D)
    rom.meta.update(method="schur", order=r, elimination="galerkin")
    return rom


TOY = Entry(
    Method(
        "schur",
        "projection",
        False,
        False,
        ("galerkin",),
        "the leading states of the real Schur form",
        stable=True,
    ),
    reduce=_leading_schur,
)


def test_a_ninth_method_is_one_entry_and_works_in_reduce():
    g = _system()
    with catalog.registered(TOY):
        assert len(catalog.CATALOG) == 9 and "schur" in registry.names()
        rom = wr.reduce(g, 2, "schur")
        assert rom.n == 2 and rom.is_stable()
        # its poles are poles of g (an invariant subspace)
        assert all(np.min(np.abs(g.poles() - p)) < 1e-8 for p in rom.poles())
        with pytest.raises(MethodError, match=r"^band"):
            wr.reduce(g, 2, "schur", band=BAND)
        with pytest.raises(MethodError, match=r"^rank_tol"):
            wr.reduce(g, 2, "schur", rank_tol=1e-9)
    assert "schur" not in registry.METHODS and "schur" not in catalog.CATALOG
    with pytest.raises(MethodError, match=r"^method"):
        wr.reduce(g, 2, "schur")


def test_a_ninth_method_runs_in_the_study_and_the_report(tmp_path):
    from wingrom.experiments.comparison import run_study
    from wingrom.report import write_report
    from wingrom.report.figures import PALETTE, method_color
    from wingrom.study import StudyConfig

    with catalog.registered(TOY):
        cfg = StudyConfig(
            n_sections=2,
            models=("modal",),
            methods=("schur", "bt"),
            orders=(2, 4),
            paper_orders=(2, 4),
            duration=1.0,
            extra_rates_hz=(),
            scheduler="none",
        )
        res = run_study(cfg, tmp_path, progress=False)
        rows = [r for r in res.rows if r["method"] == "schur"]
        assert [(r["elimination"], r["order"]) for r in rows] == [("galerkin", 2), ("galerkin", 4)]
        assert all(r["stable"] is True and np.isfinite(r["r2"]) for r in rows)
        files = write_report(res)
        assert "schur" in files["md"].read_text()
        # the ninth method takes the first colour again
        assert method_color("schur") == method_color("bt") == PALETTE[0]


def test_import_wingrom_never_fails_for_a_registered_method():
    code = textwrap.dedent(
        """
        from wingrom.reduction import catalog
        from wingrom.reduction.registry import Method
        for k in range(12):
            catalog.register(catalog.Entry(
                Method(f"toy{k}", "projection", False, False, ("galerkin",), "toy"),
                reduce=lambda prepared, order, **kw: None))
        import wingrom, wingrom.report, wingrom.cli, wingrom.study
        from wingrom.report.figures import method_color
        print(len({method_color(f"toy{k}") for k in range(12)}))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "8"  # the palette cycles
