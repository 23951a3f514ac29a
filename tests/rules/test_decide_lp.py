"""decide.lp: one decision of the query machine from hypotheses, update, task and skill plan."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, in_all, run

PLANT = (
    "skill(scan). capability(scan, region_scan). skill(look). capability(look, targeted_look). "
    "truss(truss1, 1). truss(truss2, 2). truss(truss3, 3). "
    "required(truss1). required(truss2). required(truss3). "
)
AFTER_SCAN = PLANT + (
    "executed(scan). detected(d1). detected(d2). current(f1). used(f1, d1). used(f1, d2). "
    "hypothesis(h1, f1). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
    "predicted(h1, truss3, 825, 965). "
    "hypothesis(h2, f1). assoc(h2, d1, truss2). assoc(h2, d2, truss3). "
    "predicted(h2, truss1, 280, 305). "
)
EMPTY_LOOK = "executed(look). looked(look1, 260, 320). empty(look1, 260, 320). "
DECISION = ("refuted", "concluded", "associate", "done", "done_with", "undetermined",
            "continue", "next", "no_consistent")

# (facts, the decision: the atoms the query machine acts on and records)
CASES = [
    pytest.param(PLANT, "next(scan) continue", id="start-scans-the-region"),
    pytest.param(PLANT + "executed(scan).", "associate associate(first) continue",
                 id="after-the-first-skill-match-before-anything-else"),
    pytest.param(
        PLANT + "executed(scan). current(f1). hypothesis(h0, f1). predicted(h0, truss1, 280, 470). "
        "predicted(h0, truss2, 460, 750). predicted(h0, truss3, 640, 1030).",
        "concluded(h0) next(look,h0,truss1) continue",
        id="a-scan-that-saw-nothing-looks-at-each-window-lowest-first",
    ),
    pytest.param(AFTER_SCAN, "next(look,h2,truss1) continue",
                 id="two-hypotheses-look-for-the-lowest-missing-truss-first"),
    pytest.param(
        AFTER_SCAN + EMPTY_LOOK,
        "refuted(h2,look1,truss1) concluded(h1) next(look,h1,truss3) continue",
        id="empty-look-refutes-one-and-the-survivor-still-misses-a-truss",
    ),
    pytest.param(
        AFTER_SCAN + "executed(look). looked(look1, 260, 320). detected(d3).",
        "associate associate(new_detection) continue",
        id="a-look-that-found-the-truss-is-matched-before-anything-is-concluded",
    ),
    pytest.param(
        PLANT + "executed(scan). executed(look). detected(d1). detected(d2). detected(d3). "
        "current(f2). used(f2, d1). used(f2, d2). used(f2, d3). "
        "hypothesis(h3, f2). assoc(h3, d1, truss1). assoc(h3, d2, truss2). assoc(h3, d3, truss3).",
        "concluded(h3) done_with(h3) done",
        id="one-complete-hypothesis-is-done-and-plans-nothing",
    ),
    pytest.param(
        AFTER_SCAN + EMPTY_LOOK + "looked(look2, 800, 1000). empty(look2, 800, 1000).",
        "refuted(h1,look2,truss3) refuted(h2,look1,truss1) no_consistent(f1) "
        "associate associate(new_evidence) continue",
        id="every-hypothesis-refuted-match-again-with-the-evidence",
    ),
    pytest.param(
        PLANT + "executed(scan). executed(look). detected(d1). looked(look1, 260, 320). "
        "empty(look1, 260, 320). current(f2). used(f2, d1). used(f2, look1).",
        "no_consistent(f2) undetermined undetermined(no_consistent)",
        id="no-consistent-matching-with-all-evidence-is-undetermined",
    ),
    pytest.param(
        AFTER_SCAN + "executed(look). looked(look1, 260, 320). looked(look2, 820, 970).",
        "undetermined undetermined(no_skill_left)",
        id="hypotheses-remain-and-every-look-was-made-is-undetermined",
    ),
    pytest.param(
        AFTER_SCAN + "incomplete(f1, time_bound).",
        "undetermined undetermined(cut_short(time_bound))",
        id="a-family-cut-short-by-the-time-bound-ends-the-task-undetermined",
    ),
    pytest.param(
        PLANT + "executed(scan). detected(d1). detected(d2). detected(d3). current(f2). "
        "used(f2, d1). used(f2, d2). used(f2, d3). incomplete(f2, hypothesis_bound). "
        "hypothesis(h3, f2). assoc(h3, d1, truss1). assoc(h3, d2, truss2). assoc(h3, d3, truss3).",
        "undetermined undetermined(cut_short(hypothesis_bound))",
        id="the-one-hypothesis-written-of-a-family-cut-short-is-no-conclusion",
    ),
    pytest.param(
        AFTER_SCAN + "incomplete(f1, time_bound). detected(d3).",
        "associate(new_detection) undetermined undetermined(cut_short(time_bound))",
        id="a-family-cut-short-is-not-matched-again",
    ),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_decision(facts: str, expected: str) -> None:
    assert answers(run("decide", None, facts), *DECISION) == {answer(expected)}


def test_prediction_lp_loads_beside_decide_lp_so_predictions_need_not_be_stored() -> None:
    facts = (
        PLANT + "executed(scan). detection(d1, 465, 80). detection(d2, 665, 85). "
        "detected(d1). detected(d2). current(f1). used(f1, d1). used(f1, d2). "
        "hypothesis(h1, f1). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
        "hypothesis(h2, f1). assoc(h2, d1, truss2). assoc(h2, d2, truss3). "
    )
    result = run(["prediction", "decide"], "three_truss", facts.replace(
        "truss(truss1, 1). truss(truss2, 2). truss(truss3, 3). ", ""))
    assert answer("target(h1,truss3,825,965) target(h2,truss1,280,305) continue") <= in_all(result)
