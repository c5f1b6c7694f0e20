"""Weighted scoring (solver.trade_study) against hand computation and a bisection on each weight."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from solver import trade_study as ts

ROOT = Path(__file__).resolve().parents[2]
SCALE = ts.Scale(0, 10)
REQUIREMENTS = [ts.Requirement("speed", 3), ts.Requirement("mass", 2), ts.Requirement("setup", 1)]
CONCEPTS = [ts.Concept("A", {"speed": 8, "mass": 5, "setup": 2}),
            ts.Concept("B", {"speed": 6, "mass": 7, "setup": 9}),
            ts.Concept("C", {"speed": 4, "mass": 4, "setup": 4})]


def totals_with(weights: dict[str, float]) -> dict[str, float]:
    """Σ w·s written out again for the test, from the CONCEPTS table."""
    return {c.name: sum(weights[r] * c.scores[r] for r in weights) for c in CONCEPTS}


def weights_of(requirements) -> dict[str, float]:
    return {r.name: r.weight for r in requirements}


def test_hand_computed_totals_ranking_and_shares():
    # A: 3·8 + 2·5 + 1·2 = 36;  B: 3·6 + 2·7 + 1·9 = 41;  C: 3·4 + 2·4 + 1·4 = 24;  max = (3+2+1)·10 = 60
    result = ts.evaluate(SCALE, REQUIREMENTS, CONCEPTS)
    assert result.ranking == ("B", "A", "C")
    assert [t.score for t in result.totals] == [41, 36, 24]
    assert result.max_score == 60
    assert [t.share for t in result.totals] == pytest.approx([41 / 60, 36 / 60, 24 / 60], rel=1e-15)
    assert result.status == ts.RANKED
    # Lead 5. speed: B−A = −2 per unit of weight, raising it by 5/2 = 2.5 ties; mass: +2, lowering by 2.5 would
    # need a negative weight (2); setup: +7, lowering by 5/7 ties at 2/7 ≥ 0. Smallest: setup, −5/7.
    swap = result.swap
    assert (swap.first, swap.second, swap.lead) == ("B", "A", 5)
    assert swap.requirement == "setup"
    assert swap.weight_change == pytest.approx(-5 / 7, rel=1e-14)
    assert swap.new_weight == pytest.approx(2 / 7, rel=1e-14)


def test_drop_one_by_hand():
    # without speed: A 12, B 23, C 12 (A before C: request order); without mass: A 26, B 27, C 16;
    # without setup: A 34, B 32, C 20 → A leads.
    drops = {d.requirement: d for d in ts.evaluate(SCALE, REQUIREMENTS, CONCEPTS).drop_one}
    assert drops["speed"].ranking == ("B", "A", "C") and drops["speed"].totals == (23, 12, 12)
    assert drops["mass"].ranking == ("B", "A", "C") and drops["mass"].totals == (27, 26, 16)
    assert drops["setup"].ranking == ("A", "B", "C") and drops["setup"].totals == (34, 32, 20)
    assert [d.leader_changed for d in drops.values()] == [False, False, True]


@pytest.mark.parametrize("factor, swapped", [(1 + 1e-6, True), (1 - 1e-6, False)])
def test_a_change_just_past_the_margin_swaps_the_leaders_and_one_just_short_does_not(factor, swapped):
    swap = ts.evaluate(SCALE, REQUIREMENTS, CONCEPTS).swap
    weights = weights_of(REQUIREMENTS)
    weights[swap.requirement] += factor * swap.weight_change
    totals = totals_with(weights)
    assert (totals[swap.second] > totals[swap.first]) is swapped
    # the module's own ranking agrees
    changed = ts.evaluate(SCALE, [ts.Requirement(n, w) for n, w in weights.items()], CONCEPTS)
    order = changed.ranking
    assert (order.index(swap.second) < order.index(swap.first)) is swapped


def _tie_by_bisection(weights, requirement, first, second, direction):
    """Where, moving one weight in ``direction`` (±1), second first overtakes first; None if it never does
    within weights 0 … 100."""
    def second_leads(change):
        w = dict(weights)
        w[requirement] += direction * change
        totals = totals_with(w)
        return totals[second] > totals[first]
    limit = weights[requirement] if direction < 0 else 100.0
    if not second_leads(limit):
        return None
    lo, hi = 0.0, limit
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if second_leads(mid) else (mid, hi)
    return direction * hi


@pytest.mark.parametrize("weights", [
    {"speed": 3, "mass": 2, "setup": 1},
    {"speed": 1, "mass": 1, "setup": 1},
    {"speed": 10, "mass": 0.5, "setup": 4},
    {"speed": 0, "mass": 2, "setup": 7},
])
def test_margin_is_the_smallest_bisected_single_weight_change(weights):
    result = ts.evaluate(SCALE, [ts.Requirement(n, w) for n, w in weights.items()], CONCEPTS)
    first, second = result.ranking[:2]
    found = [(abs(change), change, name) for name in weights for direction in (-1, 1)
             if (change := _tie_by_bisection(weights, name, first, second, direction)) is not None]
    if not found:
        assert result.swap.weight_change is None
        return
    _, change, name = min(found)
    assert result.swap.requirement == name
    assert result.swap.weight_change == pytest.approx(change, rel=1e-9, abs=1e-12)


def test_a_leader_better_everywhere_cannot_be_swapped_by_one_weight():
    concepts = [ts.Concept("X", {"a": 9, "b": 9}), ts.Concept("Y", {"a": 1, "b": 2})]
    result = ts.evaluate(SCALE, [ts.Requirement("a", 1), ts.Requirement("b", 1)], concepts)
    assert result.swap.weight_change is None and result.swap.requirement is None
    assert "no change of a single weight" in result.message


def test_lowering_a_weight_to_zero_is_not_enough():
    # X − Y = 1·(5−4) + 1·(6−0) = 7; lowering b to 0 leaves X ahead by 1; raising a cannot help Y (X better).
    # Only c, where Y is better by 1, can: raise it by 7.
    concepts = [ts.Concept("X", {"a": 5, "b": 6, "c": 0}), ts.Concept("Y", {"a": 4, "b": 0, "c": 1})]
    result = ts.evaluate(SCALE, [ts.Requirement("a", 1), ts.Requirement("b", 1), ts.Requirement("c", 0)],
                         concepts)
    assert result.swap.requirement == "c" and result.swap.weight_change == 7


def test_tie_keeps_request_order_and_says_so():
    concepts = [ts.Concept("P", {"a": 4, "b": 6}), ts.Concept("Q", {"a": 6, "b": 4})]
    result = ts.evaluate(SCALE, [ts.Requirement("a", 1), ts.Requirement("b", 1)], concepts)
    assert result.ranking == ("P", "Q") and result.status == ts.TIED
    assert result.swap.weight_change == 0


def test_single_concept():
    result = ts.evaluate(SCALE, REQUIREMENTS, CONCEPTS[:1])
    assert result.swap is None and result.totals[0].score == 36 and "only concept" in result.message


@pytest.mark.parametrize("figure, expected, index", [(25.0, 10, 0), (24.0, 10, 0), (22.9, 7, 1), (21.5, 7, 1),
                                                     (19.0, 3, 2), (10.0, 0, None)])
def test_higher_is_better_thresholds(figure, expected, index):
    steps = [ts.Threshold(10, at_least=24), ts.Threshold(7, at_least=21.5), ts.Threshold(3, at_least=18.7)]
    match = ts.threshold_score(figure, steps, SCALE)
    assert (match.score, match.index) == (expected, index)


@pytest.mark.parametrize("figure, expected", [(5.9, 10), (6.0, 10), (8.0, 6), (10.0, 2), (10.01, 0)])
def test_lower_is_better_thresholds(figure, expected):
    steps = [ts.Threshold(10, at_most=6), ts.Threshold(6, at_most=8), ts.Threshold(2, at_most=10)]
    assert ts.threshold_score(figure, steps, SCALE).score == expected


@pytest.mark.parametrize("requirements, concepts, location", [
    (REQUIREMENTS, [ts.Concept("A", {"speed": 11, "mass": 5, "setup": 2})], ("concepts", 0, "scores", "speed")),
    (REQUIREMENTS, [ts.Concept("A", {"speed": 8, "setup": 2})], ("concepts", 0, "scores", "mass")),
    (REQUIREMENTS, [ts.Concept("A", {"speed": 8, "mass": None, "setup": 2})], ("concepts", 0, "scores", "mass")),
    (REQUIREMENTS, [ts.Concept("A", {"speed": 8, "mass": 5, "setup": 2, "cost": 1})],
     ("concepts", 0, "scores", "cost")),
    ([ts.Requirement("speed", -1)], [ts.Concept("A", {"speed": 1})], ("requirements", 0, "weight")),
    ([ts.Requirement("speed", 1), ts.Requirement(" Speed", 1)], [ts.Concept("A", {"speed": 1, " Speed": 1})],
     ("requirements", 1, "name")),
    ([ts.Requirement("speed", 1)], [ts.Concept("A", {"speed": 1}), ts.Concept("a", {"speed": 2})],
     ("concepts", 1, "name")),
    ([ts.Requirement("speed", 0)], [ts.Concept("A", {"speed": 1})], ("requirements",)),
])
def test_bad_input_names_the_field(requirements, concepts, location):
    with pytest.raises(ts.TradeStudyError) as raised:
        ts.evaluate(SCALE, requirements, concepts)
    assert raised.value.location == location


@pytest.mark.parametrize("scale, location", [(ts.Scale(-1, 5), ("scale", "min")), (ts.Scale(5, 5), ("scale", "max")),
                                             (ts.Scale(0, float("inf")), ("scale", "max"))])
def test_bad_scale(scale, location):
    with pytest.raises(ts.TradeStudyError) as raised:
        ts.evaluate(scale, REQUIREMENTS, CONCEPTS)
    assert raised.value.location == location


@pytest.mark.parametrize("steps, location", [
    ([ts.Threshold(7, at_least=20), ts.Threshold(9, at_least=24)], ("thresholds", 1, "at_least")),
    ([ts.Threshold(7, at_least=20), ts.Threshold(9, at_most=24)], ("thresholds", 1)),
    ([ts.Threshold(7)], ("thresholds", 0)),
    ([ts.Threshold(12, at_most=3)], ("thresholds", 0, "score")),
])
def test_bad_thresholds_name_the_step(steps, location):
    with pytest.raises(ts.TradeStudyError) as raised:
        ts.threshold_score(1.0, steps, SCALE)
    assert raised.value.location == location


def test_runs_from_a_plain_script_without_web_or_database_code():
    probe = ("import sys\n"
             "from solver.trade_study import Concept, Requirement, Scale, evaluate\n"
             "r = evaluate(Scale(0, 5), [Requirement('a', 2), Requirement('b', 1)],\n"
             "             [Concept('X', {'a': 5, 'b': 1}), Concept('Y', {'a': 3, 'b': 4})])\n"
             "print(r.ranking, r.totals[0].score)\n"
             "print(sorted(m for m in sys.modules if m.split('.')[0] in "
             "('fastapi', 'starlette', 'sqlalchemy', 'alembic', 'app')))\n")
    done = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["('X', 'Y') 11.0", "[]"]      # X: 2·5 + 1 = 11, Y: 2·3 + 4 = 10


def test_the_template_holds_table_1_and_the_five_categories():
    assert len(ts.PAPER_REQUIREMENTS) == 12 and len(set(ts.PAPER_REQUIREMENTS)) == 12
    assert [name for name, _ in ts.LAUNCHER_TYPES] == ["Pneumatic", "Hydraulic", "Bungee cord", "Kinetic energy",
                                                       "RATO"]
