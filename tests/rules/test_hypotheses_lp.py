"""hypotheses.lp: exclusivity within a family, refutation by negative evidence, conclusion, and
which predictions a look has already covered."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

TRUSSES = "truss(truss1, 1). truss(truss2, 2). truss(truss3, 3). "
TWO_HYPOTHESES = TRUSSES + (
    "hypothesis(h1, f1). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
    "predicted(h1, truss3, 825, 965). "
    "hypothesis(h2, f1). assoc(h2, d1, truss2). assoc(h2, d2, truss3). "
    "predicted(h2, truss1, 280, 305). "
)
SHOWN = ("refuted", "possible", "concluded", "no_consistent", "looked_at", "cut_short")

# (facts, the one answer set: refuted/3, possible/1, concluded/1, no_consistent/1, looked_at/2)
CASES = [
    pytest.param(
        TWO_HYPOTHESES,
        "possible(h1) possible(h2)",
        id="two-unrefuted-alternatives-are-both-possible-and-nothing-is-concluded",
    ),
    pytest.param(
        TWO_HYPOTHESES + "looked(look1, 260, 320). empty(look1, 260, 320).",
        "refuted(h2,look1,truss1) possible(h1) concluded(h1) looked_at(h2,truss1)",
        id="empty-look-at-the-predicted-truss-refutes-with-reason-and-concludes-the-other",
    ),
    pytest.param(
        TWO_HYPOTHESES + "empty(look1, 290, 320).",
        "possible(h1) possible(h2)",
        id="empty-look-covering-part-of-the-prediction-refutes-nothing",
    ),
    pytest.param(
        TWO_HYPOTHESES + "empty(look1, 200, 304).",
        "possible(h1) possible(h2)",
        id="empty-look-ending-one-millimetre-short-refutes-nothing",
    ),
    pytest.param(
        TWO_HYPOTHESES + "looked(look1, 260, 320).",
        "possible(h1) possible(h2) looked_at(h2,truss1)",
        id="a-look-that-saw-something-refutes-nothing-but-counts-as-looked-at",
    ),
    pytest.param(   # as the query machine hands them over: a region seen empty was looked at
        TWO_HYPOTHESES + "looked(look1, 260, 320). empty(look1, 260, 320). "
        "looked(look2, 800, 1000). empty(look2, 800, 1000).",
        "refuted(h1,look2,truss3) refuted(h2,look1,truss1) no_consistent(f1) "
        "looked_at(h1,truss3) looked_at(h2,truss1)",
        id="every-hypothesis-refuted-means-no-consistent-hypothesis",
    ),
    pytest.param(
        TRUSSES.replace("truss(truss2, 2). truss(truss3, 3). ", "")
        + "hypothesis(h1, f1). assoc(h1, d1, truss1). empty(look1, 0, 2000).",
        "possible(h1) concluded(h1)",
        id="an-empty-region-refutes-no-hypothesis-that-leaves-nothing-missing-there",
    ),
    pytest.param(
        TRUSSES + "hypothesis(h1, f1). assoc(h1, d1, truss1). predicted(h1, truss1, 280, 305). "
        "empty(look1, 260, 320).",
        "possible(h1) concluded(h1)",
        id="a-prediction-for-a-truss-the-hypothesis-associates-is-no-claim-of-missing",
    ),
    pytest.param("hypothesis(h1, f1).", "possible(h1) concluded(h1)",
                 id="a-single-hypothesis-is-concluded"),
    pytest.param("current(f1).", "no_consistent(f1)",
                 id="a-family-without-hypotheses-has-no-consistent-one"),
    pytest.param("current(f1). hypothesis(h1, f1). incomplete(f1, hypothesis_bound).",
                 "possible(h1) cut_short(hypothesis_bound)",
                 id="the-only-hypothesis-of-an-incomplete-family-is-not-concluded"),
    pytest.param("current(f2). hypothesis(h1, f1). incomplete(f1, time_bound). "
                 "hypothesis(h2, f2).",
                 "possible(h1) possible(h2) concluded(h2)",
                 id="only-the-current-family-being-cut-short-stops-the-task"),
    pytest.param(
        TWO_HYPOTHESES + "hypothesis(g1, f2). hypothesis(g2, f2). empty(look1, 260, 320).",
        "refuted(h2,look1,truss1) possible(h1) concluded(h1) possible(g1) possible(g2)",
        id="families-are-exclusive-each-on-its-own",
    ),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_hypotheses(facts: str, expected: str) -> None:
    assert answers(run("hypotheses", None, facts), *SHOWN) == {answer(expected)}


def test_no_hypotheses_derive_nothing() -> None:
    assert answers(run("hypotheses", None, "")) == {answer("")}
