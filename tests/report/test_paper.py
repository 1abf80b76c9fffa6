"""The verdict rules of the paper table, on hand-made cases with known answers."""

import math

import pytest

from wingrom.report.paper import (
    CLAIMS,
    MAIN,
    Claim,
    Side,
    comparison_verdict,
    effect,
    number_verdict,
    order_verdict,
    paper_table,
    range_verdict,
    whiteness,
)
from wingrom.study import ModelResult, StudyConfig, StudyResult


@pytest.mark.parametrize(
    ("ours", "paper", "verdict"),
    [
        (11, 11, "reproduced"),
        (10, 11, "reproduced"),
        (12, 11, "reproduced"),
        (9, 11, "easier here (1.2× fewer)"),
        (5, 11, "easier here (2.2× fewer)"),
        (13, 11, "harder here (1.2× more)"),
        (44, 11, "harder here (4× more)"),
        (4, 2, "harder here (2× more)"),
        (7, 157, "easier here (22× fewer)"),
        (None, 11, "not reached"),
    ],
)
def test_order_rule_is_plus_minus_one_else_the_factor(ours, paper, verdict):
    assert order_verdict(ours, paper) == verdict


def test_order_rule_no_longer_credits_fewer_states_as_reproduced():
    """An order far below the paper's is "easier here", not a reproduction."""
    assert order_verdict(5, 11) != "reproduced" and order_verdict(1, 11).startswith("easier")


@pytest.mark.parametrize(
    ("ours", "paper", "tol", "verdict"),
    [
        (97.09, 98.28, 3.0, "number matches"),
        (95.28, 98.28, 3.0, "number matches"),  # exactly at the tolerance
        (95.27, 98.28, 3.0, "number differs (-3.0 points)"),
        (96.15, 58.16, 3.0, "number differs (+38.0 points)"),
        (99.99, 96.5, 0.5, "number differs (+3.5 points)"),
        (math.nan, 96.5, 0.5, "not computed"),
    ],
)
def test_number_rule_is_a_tolerance_in_points(ours, paper, tol, verdict):
    assert number_verdict(ours, paper, tol) == verdict


def test_whiteness_is_separate_from_the_number_and_rests_on_ljung_box():
    assert whiteness(0.0) == "not white (Ljung-Box p = 0)"
    assert whiteness(0.049).startswith("not white")
    assert whiteness(0.05).startswith("white") and whiteness(0.9).startswith("white")
    assert whiteness(math.nan) == ""
    # a matching share says nothing about whiteness: the two verdicts are independent
    assert number_verdict(97.0, 98.28, 3.0) == "number matches" and "not" in whiteness(0.0)


def test_effects_are_points_for_shares_and_log_factors_for_orders_and_errors():
    assert effect("acf_within", 98.28, 58.16) == pytest.approx(40.12)
    assert effect("r2", 99.99, 99.99) == 0.0
    assert effect("r2", 99.994, 99.990) == 0.0  # below the 0.01 points shown
    assert effect("r2", 2, 11, lowest=True) == pytest.approx(math.log(5.5))
    assert effect("r2", 9, 5, lowest=True) == pytest.approx(-math.log(9 / 5))
    assert effect("hinf_band_rel", 0.01, 0.04) == pytest.approx(math.log(4))
    assert effect("missing", 0, 37) == 37
    assert math.isnan(effect("acf_within", math.nan, 50.0))


@pytest.mark.parametrize(
    ("ours", "paper", "verdict"),
    [
        (20.0, 40.0, "same direction, size 0.5 of the paper's"),
        (40.0, 40.0, "same direction, size 1 of the paper's"),
        (math.log(2), math.log(4), "same direction, size 0.5 of the paper's"),
        (-0.7, 40.0, "reversed"),
        (-0.7, None, "reversed"),
        (0.3, None, "same direction (the paper gives no size)"),
        (0.0, 40.0, "no difference here"),
        (math.nan, 40.0, "not computed"),
    ],
)
def test_comparison_rule_is_direction_and_size(ours, paper, verdict):
    assert comparison_verdict(ours, paper) == verdict


def test_model_dependence_reversed_when_model_1_needs_more_states():
    """The paper: Model 1 to 2 states, Model 2 to 11. Ours 9 against 5 is reversed."""
    paper = effect("r2", 2, 11, lowest=True)
    assert comparison_verdict(effect("r2", 9, 5, lowest=True), paper) == "reversed"
    same = comparison_verdict(effect("r2", 2, 11, lowest=True), paper)
    assert same == "same direction, size 1 of the paper's"


def test_range_rule_counts_the_orders_each_way():
    assert range_verdict([1.0, 0.5, 2.0], (4, 5, 6)) == "same direction at all 3 orders"
    assert range_verdict([-1.0, -0.5], (4, 5)) == "reversed at all 2 orders"
    mixed = range_verdict([1.0, -1.0, 0.0, math.nan], (4, 5, 6, 7))
    assert mixed == "same direction at 1 of 3 orders (reversed at 5, 6)"
    assert range_verdict([math.nan], (4,)) == "not computed"


def _rows(model, method, elim, r2_by_order, **extra):
    return [
        {
            "model": model,
            "method": method,
            "elimination": elim,
            "order": k,
            "stable": True,
            "r2": v,
            **{key: f(k) for key, f in extra.items()},
        }
        for k, v in r2_by_order.items()
    ]


def test_table_judges_every_column_by_the_rule():
    """Hand-made rows: R² ≥ 0.995 from order 5 (mflmr) and 20 (mflmr-paper) on Model 2."""
    cfg = StudyConfig(
        models=("asjes",),
        methods=("mflmr", "mflmr-paper"),
        orders=tuple(range(1, 25)),
        extra_rates_hz=(),
    )
    orders = range(1, 25)
    rows = _rows("asjes", "mflmr", "spa", {k: 0.999 if k >= 5 else 0.9 for k in orders})
    rows += _rows("asjes", "mflmr-paper", "spa", {k: 0.999 if k >= 20 else 0.9 for k in orders})
    # a lucky order below the run does not count
    rows[1]["r2"] = 0.999
    res = StudyResult(cfg, [ModelResult("asjes", 182, rows=rows)], None, 0.0)
    table = paper_table(res)
    got = {r[4]: r[6] for r in table[1:] if r[2] == "R² ≥ 0.995 down to 11 states, SPA"}
    assert got == {
        "mflmr": "5: easier here (2.2× fewer)",
        "mflmr-paper": "20: harder here (1.8× more)",
    }


def test_every_claim_has_one_of_the_three_kinds_and_its_paper_value():
    assert {c.kind for c in CLAIMS} == {"order", "percentage", "comparison"}
    for c in CLAIMS:
        assert isinstance(c, Claim) and isinstance(c.side, Side)
        assert (c.other is not None) == (c.kind == "comparison")
        if c.kind != "comparison":
            assert len(c.paper) == 1
    texts = [c.text for c in CLAIMS]
    # the claims the paper states in Sec. IV.B and Fig. 3, each present once
    for needle in (
        "R² ≥ 0.995 down to 11 states, SPA",
        "Model 1 reduces further than Model 2",
        "only from 157 states",
        "only at 35 states",
        "11 states with R² 0.965",
        "down to 4 states",
    ):
        assert sum(needle in t for t in texts) >= 1, needle
    # Model 2 has no 10-state autocorrelation comparison in the paper
    assert not [
        c for c in CLAIMS if c.model == "asjes" and c.kind == "comparison" and c.side.order == 10
    ]
    assert any(c.side.method == MAIN for c in CLAIMS)
