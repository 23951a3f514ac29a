"""task.lp: Algorithm 1 - done, or continue, or undetermined."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

REQUIRED = "required(truss1). required(truss2). required(truss3). "
ALL_THREE = "assoc(h1, d1, truss1). assoc(h1, d2, truss2). assoc(h1, d3, truss3). "

# (facts, the one answer set)
CASES = [
    pytest.param(
        REQUIRED + ALL_THREE + "hypothesis(h1, f1). possible(h1). concluded(h1).",
        "done done_with(h1)",
        id="concluded-hypothesis-associating-every-required-truss-is-done",
    ),
    pytest.param(
        REQUIRED + ALL_THREE + "skill_left.",
        "continue",
        id="complete-but-not-concluded-goes-on",
    ),
    pytest.param(
        REQUIRED + "assoc(h1, d1, truss1). assoc(h1, d2, truss2). concluded(h1). skill_left.",
        "continue",
        id="concluded-but-a-required-truss-unseen-goes-on",
    ),
    pytest.param(
        REQUIRED + "assoc(h1, d1, truss1). assoc(h1, d2, truss2). concluded(h1).",
        "undetermined undetermined(no_skill_left)",
        id="no-skill-left-before-done-is-undetermined",
    ),
    pytest.param(
        "required(truss1). required(truss2). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
        "concluded(h1). skill_left.",
        "done done_with(h1)",
        id="trusses-above-the-leaf-removal-level-are-not-required",
    ),
    pytest.param(REQUIRED, "undetermined undetermined(no_skill_left)",
                 id="nothing-at-all-is-undetermined"),
    pytest.param(
        REQUIRED + ALL_THREE + "concluded(h1). cut_short(time_bound). skill_left. associate.",
        "undetermined undetermined(cut_short(time_bound))",
        id="a-family-cut-short-is-undetermined-whatever-is-left",
    ),
    pytest.param(
        REQUIRED + "current(f1). no_consistent(f1).",
        "undetermined undetermined(no_consistent)",
        id="no-consistent-hypothesis-says-so",
    ),
    pytest.param(REQUIRED + "skill_left.", "continue", id="nothing-yet-but-a-skill-left-goes-on"),
    pytest.param(
        REQUIRED + ALL_THREE + "concluded(h1). associate.",
        "continue",
        id="not-done-while-detections-wait-to-be-matched",
    ),
    pytest.param(REQUIRED + "associate.", "continue", id="matching-again-is-something-left-to-do"),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_task_state(facts: str, expected: str) -> None:
    assert answers(run("task", None, facts)) == {answer(expected)}
