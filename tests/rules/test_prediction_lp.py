"""prediction.lp: where each truss a hypothesis leaves missing must be."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

# (plant, facts, expected predicted/4 atoms of the one answer set)
CASES = [
    pytest.param(
        "three_truss",
        "detection(d1, 465, 80). detection(d2, 665, 85). "
        "hypothesis(h1, f1). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
        "hypothesis(h2, f1). assoc(h2, d1, truss2). assoc(h2, d2, truss3).",
        answer(
            "predicted(h1,truss3,825,965) "
            "predicted(h2,truss1,280,305)"
        ),
        id="each-hypothesis-predicts-its-own-missing-truss",
    ),
    pytest.param(
        "three_truss",
        "hypothesis(h0, f0).",
        answer(
            "predicted(h0,truss1,280,470) "
            "predicted(h0,truss2,460,740) "
            "predicted(h0,truss3,640,1000)"
        ),
        id="without-associations-the-absolute-range-widened-by-the-tolerance",
    ),
    pytest.param(
        "three_truss",
        "detection(d1, 375, 80). detection(d3, 835, 80). "
        "hypothesis(h, f). assoc(h, d1, truss1). assoc(h, d3, truss3).",
        answer("predicted(h,truss2,535,675)"),
        # max(480, 375 + 180, 835 - 280) - 20 and min(720, 375 + 280, 835 - 180) + 20
        id="neighbours-below-and-above-narrow-the-range",
    ),
    pytest.param(
        "four_truss",
        "detection(d1, 370, 80). detection(d2, 520, 80). detection(d3, 670, 80). "
        "hypothesis(h, f). assoc(h, d1, truss1). assoc(h, d2, truss2). assoc(h, d3, truss3).",
        answer("predicted(h,truss4,830,930)"),
        # Gaps of 150 (within the tolerance of the 160-240 spacing): the lowest truss bounds
        # truss4 from below most, 370 + 3 * 160 > 670 + 160; the highest from above most,
        # 670 + 240 < 370 + 3 * 240.
        id="every-associated-truss-counts-not-only-the-nearest",
    ),
    pytest.param(
        None,
        "truss(t1, 1). abs_range(t1, 300, 450). hypothesis(h, f).",
        answer("predicted(h,t1,300,450)"),
        id="tolerance-defaults-to-zero",
    ),
    pytest.param(
        "three_truss",
        "detection(d1, 375, 80). detection(d2, 605, 80). detection(d3, 835, 80). "
        "hypothesis(h, f). assoc(h, d1, truss1). assoc(h, d2, truss2). assoc(h, d3, truss3).",
        answer(""),
        id="complete-hypothesis-predicts-nothing",
    ),
]


@pytest.mark.parametrize(("plant", "facts", "expected"), CASES)
def test_predictions(plant: str | None, facts: str, expected: frozenset[str]) -> None:
    assert answers(run("prediction", plant, facts)) == {expected}
