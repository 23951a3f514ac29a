"""hypotheses.lp: exclusivity within a family, refutation by negative evidence, conclusion."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, in_all, in_any, run

TWO_HYPOTHESES = (
    "hypothesis(h1, f1). missing(h1, truss3). predicted(h1, truss3, 825, 965). "
    "hypothesis(h2, f1). missing(h2, truss1). predicted(h2, truss1, 280, 305). "
)

# (facts, atoms true in every answer set, atoms true in none)
CASES = [
    pytest.param(
        TWO_HYPOTHESES,
        "possible(h1) possible(h2) alternative(h1,h2) alternative(h2,h1)",
        "refuted(h1) refuted(h2) concluded(h1) concluded(h2) no_consistent(f1)",
        id="two-unrefuted-alternatives-are-both-possible-and-nothing-is-concluded",
    ),
    pytest.param(
        TWO_HYPOTHESES + "empty(look1, 260, 320).",
        "refuted(h2,look1,truss1) refuted(h2) possible(h1) concluded(h1)",
        "refuted(h1) possible(h2) concluded(h2)",
        id="empty-look-at-the-predicted-truss-refutes-with-reason-and-concludes-the-other",
    ),
    pytest.param(
        TWO_HYPOTHESES + "empty(look1, 290, 320).",
        "possible(h1) possible(h2)",
        "refuted(h2) concluded(h1)",
        id="empty-look-covering-part-of-the-prediction-refutes-nothing",
    ),
    pytest.param(
        TWO_HYPOTHESES + "empty(look1, 260, 320). empty(look2, 800, 1000).",
        "refuted(h1,look2,truss3) refuted(h2,look1,truss1) no_consistent(f1)",
        "possible(h1) possible(h2) concluded(h1) concluded(h2)",
        id="every-hypothesis-refuted-means-no-consistent-hypothesis",
    ),
    pytest.param(
        "hypothesis(h1, f1).",
        "possible(h1) concluded(h1) true(h1)",
        "no_consistent(f1)",
        id="a-single-hypothesis-is-concluded",
    ),
    pytest.param(
        TWO_HYPOTHESES + "hypothesis(g1, f2). hypothesis(g2, f2). alternative(g1, h1).",
        "alternative(g1,g2) possible(g1) possible(g2)",
        "alternative(h1,g1) alternative(g2,h2)",
        id="alternatives-are-within-one-family",
    ),
]


@pytest.mark.parametrize(("facts", "always", "never"), CASES)
def test_deterministic_outputs(facts: str, always: str, never: str) -> None:
    result = run("hypotheses", None, facts)
    assert answer(always) <= in_all(result)
    assert not answer(never) & in_any(result)


def test_each_answer_set_makes_exactly_one_possible_hypothesis_true() -> None:
    result = run("hypotheses", None, TWO_HYPOTHESES)
    assert answers(result, "true") == {answer("true(h1)"), answer("true(h2)")}


def test_families_are_exclusive_each_on_its_own() -> None:
    result = run(
        "hypotheses",
        None,
        "hypothesis(a1, f). hypothesis(a2, f). hypothesis(b1, g). hypothesis(b2, g).",
    )
    assert answers(result, "true") == {
        answer(f"true({a}) true({b})") for a in ("a1", "a2") for b in ("b1", "b2")
    }


def test_refuted_hypothesis_is_never_true() -> None:
    result = run("hypotheses", None, TWO_HYPOTHESES + "empty(look1, 260, 320).")
    assert answers(result, "true") == {answer("true(h1)")}


def test_without_hypotheses_there_is_one_empty_answer_set() -> None:
    assert answers(run("hypotheses", None, "")) == {answer("")}
