"""decide.lp: one decision of the query machine from hypotheses.lp, task.lp and skill_plan.lp."""

from __future__ import annotations

import pytest
from rule_cases import answer, in_all, in_any, run

PLANT = (
    "skill(scan). capability(scan, region_scan). skill(look). capability(look, targeted_look). "
    "required(truss1). required(truss2). required(truss3). "
)
AFTER_SCAN = PLANT + (
    "executed(scan). "
    "hypothesis(h1, f1). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
    "missing(h1, truss3). predicted(h1, truss3, 825, 965). "
    "hypothesis(h2, f1). assoc(h2, d1, truss2). assoc(h2, d2, truss3). "
    "missing(h2, truss1). predicted(h2, truss1, 280, 305). "
)

# (facts, atoms in every answer set, atoms in none)
CASES = [
    pytest.param(PLANT, "plan(scan) continue", "done undetermined", id="start-scans-the-region"),
    pytest.param(
        PLANT + "executed(scan).",
        "undetermined",
        "continue done skill_left",
        id="scan-that-found-nothing-leaves-nothing-to-do",
    ),
    pytest.param(
        AFTER_SCAN,
        "plan(look,h1,truss3) plan(look,h2,truss1) continue",
        "concluded(h1) concluded(h2) done plan(scan)",
        id="two-hypotheses-look-for-each-missing-truss",
    ),
    pytest.param(
        AFTER_SCAN + "executed(look). looked(look1, 260, 320). empty(look1, 260, 320).",
        "refuted(h2,look1,truss1) concluded(h1) plan(look,h1,truss3) continue",
        "plan(look,h2,truss1) done",
        id="empty-look-refutes-one-and-the-survivor-still-misses-a-truss",
    ),
    pytest.param(
        PLANT + "executed(scan). executed(look). "
        "hypothesis(h3, f2). assoc(h3, d1, truss1). assoc(h3, d2, truss2). assoc(h3, d3, truss3).",
        "concluded(h3) done_with(h3) done",
        "continue undetermined skill_left plan(scan)",
        id="one-complete-hypothesis-is-done-and-plans-nothing",
    ),
    pytest.param(
        AFTER_SCAN + "executed(look). looked(look1, 260, 320). empty(look1, 260, 320). "
        "looked(look2, 800, 1000). empty(look2, 800, 1000).",
        "no_consistent(f1) undetermined",
        "possible(h1) possible(h2) skill_left continue done",
        id="every-hypothesis-refuted-is-undetermined",
    ),
]


@pytest.mark.parametrize(("facts", "always", "never"), CASES)
def test_decision(facts: str, always: str, never: str) -> None:
    result = run("decide", None, facts)
    assert answer(always) <= in_all(result)
    assert not answer(never) & in_any(result)


@pytest.mark.parametrize("facts", [case.values[0] for case in CASES], ids=[c.id for c in CASES])
def test_decision_is_the_same_in_every_candidate_world(facts: str) -> None:
    result = run("decide", None, facts)
    decisions = {frozenset(a for a in model if a.name != "true") for model in result.models}
    assert len(decisions) == 1


def test_prediction_lp_loads_beside_decide_lp_so_predictions_need_not_be_stored() -> None:
    facts = (
        PLANT.replace("required(truss3). ", "required(truss3). executed(scan). ")
        + "detection(d1, 465, 80). detection(d2, 665, 85). "
        "hypothesis(h1, f1). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
        "hypothesis(h2, f1). assoc(h2, d1, truss2). assoc(h2, d2, truss3). "
    )
    result = run(["prediction", "decide"], "three_truss", facts, max_models=1)
    assert answer("target(h1,truss3,825,965) target(h2,truss1,280,305) continue") <= in_all(result)
