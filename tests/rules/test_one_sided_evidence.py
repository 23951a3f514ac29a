"""A look from one side that saw nothing is no negative evidence on its own (evidence.lp): a
leaf may hide the truss from that side. Seen empty from two sides, or all around, it is."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

TRUSSES = "truss(truss1, 1). truss(truss2, 2). truss(truss3, 3). "
TWO = TRUSSES + (
    "hypothesis(h1, f1). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
    "predicted(h1, truss3, 825, 965). "
    "hypothesis(h2, f1). assoc(h2, d1, truss2). assoc(h2, d2, truss3). "
    "predicted(h2, truss1, 280, 305). "
)
LEFT = "looked(l0, 260, 320). empty(l1, 262, 318). view_set(l0, side(-50)). view_set(l1, side(-50)). "
RIGHT = "looked(r0, 260, 320). empty(r1, 250, 330). view_set(r0, side(50)). view_set(r1, side(50)). "
SHOWN = ("refuted", "possible", "concluded", "looked_at", "looked_from")

CASES = [
    pytest.param(
        TWO + LEFT,
        "possible(h1) possible(h2) looked_from(h2,truss1,side(-50))",
        id="one-side-saw-nothing-refutes-nothing-and-leaves-the-other-side",
    ),
    pytest.param(
        TWO + LEFT + RIGHT,
        "refuted(h2,r1,truss1) possible(h1) concluded(h1) looked_at(h2,truss1) "
        "looked_from(h2,truss1,side(-50)) looked_from(h2,truss1,side(50))",
        id="both-sides-saw-nothing-refutes-named-by-the-second-side",
    ),
    pytest.param(
        TWO + LEFT + RIGHT.replace("empty(r1, 250, 330)", "empty(r1, 290, 330)"),
        "possible(h1) possible(h2) looked_at(h2,truss1) "
        "looked_from(h2,truss1,side(-50)) looked_from(h2,truss1,side(50))",
        id="only-where-both-sides-saw-nothing-counts",
    ),
    pytest.param(
        # the second side (by azimuth) bounds the evidence from below and from above
        TWO + LEFT.replace("262, 318", "250, 330") + RIGHT.replace("250, 330", "270, 310"),
        "refuted(h2,r1,truss1) possible(h1) concluded(h1) looked_at(h2,truss1) "
        "looked_from(h2,truss1,side(-50)) looked_from(h2,truss1,side(50))",
        id="the-second-side-bounds-the-evidence",
    ),
    pytest.param(
        # seen empty from both sides only from 262 on: a prediction from 255 is not refuted,
        # whichever side saw less
        TWO.replace("280, 305", "255, 305") + LEFT + RIGHT,
        "possible(h1) possible(h2)",
        id="the-evidence-starts-where-the-narrower-side-starts",
    ),
    pytest.param(
        TWO.replace("280, 305", "280, 325") + LEFT.replace("262, 318", "250, 330")
        + RIGHT.replace("250, 330", "262, 318"),
        "possible(h1) possible(h2)",
        id="and-ends-where-the-narrower-side-ends",
    ),
    pytest.param(
        # the same, the narrower side being the first by azimuth
        TWO.replace("280, 305", "280, 325") + LEFT + RIGHT,
        "possible(h1) possible(h2)",
        id="whichever-side-it-is",
    ),
    pytest.param(
        TWO + LEFT + LEFT.replace("l0", "m0").replace("l1", "m1"),
        "possible(h1) possible(h2) looked_from(h2,truss1,side(-50))",
        id="the-same-side-twice-is-still-one-side",
    ),
    pytest.param(
        TWO + "looked(a0, 260, 320). empty(a1, 262, 318). view_set(a0, arc). view_set(a1, arc).",
        "refuted(h2,a1,truss1) possible(h1) concluded(h1) looked_at(h2,truss1) "
        "looked_from(h2,truss1,arc)",
        id="a-look-all-around-is-evidence-alone",
    ),
    pytest.param(
        # from above one side is still one side: a leaf may hide the truss from there too
        TWO + "looked(u0, 260, 320). empty(u1, 262, 318). view_set(u0, above(50)). "
              "view_set(u1, above(50)).",
        "possible(h1) possible(h2) looked_from(h2,truss1,above(50))",
        id="a-look-from-above-one-side-is-no-evidence-alone",
    ),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_one_sided_evidence(facts: str, expected: str) -> None:
    assert answers(run("hypotheses", None, facts), *SHOWN) == {answer(expected)}


def test_the_association_may_leave_a_truss_missing_where_only_one_side_saw_nothing() -> None:
    # three trusses, two detections: truss1 missing under one matching, predicted low; a
    # one-sided empty look there does not forbid it, a two-sided one does
    facts = ("detection(d1, 600, 80). detection(d2, 850, 80). "
             "looked(l0, 250, 460). empty(l1, 250, 460). view_set(l1, side(-50)). ")
    one = answers(run("association", "three_truss", facts, optimal_only=True), "assign")
    both = answers(run("association", "three_truss", facts + "empty(r1, 250, 460). "
                       "view_set(r1, side(50)).", optimal_only=True), "assign")
    assert answer("assign(d1,truss2) assign(d2,truss3)") in one
    assert answer("assign(d1,truss2) assign(d2,truss3)") not in both
