"""skill_plan.lp: Algorithm 2 - scan the region first, then look where each hypothesis says,
the lowest missing truss first."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

SKILLS = (
    "skill(scan). capability(scan, region_scan). "
    "skill(look). capability(look, targeted_look). "
    "truss(truss1, 1). truss(truss2, 2). truss(truss3, 3). "
    "required(truss1). required(truss2). required(truss3). "
)
HYPOTHESES = (
    "possible(h1). assoc(h1, d1, truss1). assoc(h1, d2, truss2). "
    "missing(h1, truss3). predicted(h1, truss3, 825, 965). "
    "possible(h2). assoc(h2, d1, truss2). assoc(h2, d2, truss3). "
    "missing(h2, truss1). predicted(h2, truss1, 280, 305). "
)
BOTH_LOOKS = (
    "plan(look,h1,truss3) target(h1,truss3,825,965) "
    "plan(look,h2,truss1) target(h2,truss1,280,305) skill_left next(look,h2,truss1)"
)

# (facts, the one answer set)
CASES = [
    pytest.param(SKILLS, "plan(scan) skill_left next(scan)", id="region-scan-first"),
    pytest.param(SKILLS + "executed(scan).", "", id="region-scan-only-once"),
    pytest.param(
        SKILLS + "executed(scan). " + HYPOTHESES,
        BOTH_LOOKS,
        id="targeted-look-per-hypothesis-and-missing-truss-lowest-first",
    ),
    pytest.param(
        SKILLS + HYPOTHESES,
        BOTH_LOOKS,
        id="no-region-scan-once-something-is-associated",
    ),
    pytest.param(
        SKILLS + "executed(scan). looked_at(h2, truss1). " + HYPOTHESES,
        "plan(look,h1,truss3) target(h1,truss3,825,965) skill_left next(look,h1,truss3)",
        id="look-not-repeated-once-aimed-at-the-prediction",
    ),
    pytest.param(
        SKILLS + "executed(scan). " + HYPOTHESES.replace("possible(h2). ", ""),
        "plan(look,h1,truss3) target(h1,truss3,825,965) skill_left next(look,h1,truss3)",
        id="no-look-for-a-refuted-hypothesis",
    ),
    pytest.param(
        SKILLS.replace("required(truss1). ", "") + "executed(scan). " + HYPOTHESES,
        "plan(look,h1,truss3) target(h1,truss3,825,965) skill_left next(look,h1,truss3)",
        id="no-look-for-a-truss-above-the-leaf-removal-level",
    ),
    pytest.param(
        SKILLS + "executed(scan). possible(g1). missing(g1, truss1). "
        "predicted(g1, truss1, 300, 360). possible(g2). missing(g2, truss1). "
        "predicted(g2, truss1, 380, 440).",
        "plan(look,g1,truss1) target(g1,truss1,300,360) plan(look,g2,truss1) "
        "target(g2,truss1,380,440) skill_left next(look,g1,truss1)",
        id="same-truss-under-two-hypotheses-the-first-hypothesis-by-name",
    ),
    pytest.param(
        "skill(scan). capability(scan, region_scan). truss(truss1, 1). required(truss1). "
        "executed(scan). " + HYPOTHESES,
        "",
        id="no-look-without-a-targeted-look-skill",
    ),
    pytest.param(SKILLS + HYPOTHESES + "done.", "", id="nothing-when-done"),
    pytest.param(SKILLS + "done.", "", id="not-even-a-scan-when-done"),
    pytest.param(SKILLS + "associate.", "", id="nothing-while-the-detections-wait-to-be-matched"),
    pytest.param(SKILLS + "executed(scan). cut_short(time_bound). " + HYPOTHESES, "",
                 id="no-look-at-a-family-cut-short"),
    pytest.param(
        SKILLS + "skill(scan2). capability(scan2, region_scan).",
        "plan(scan) plan(scan2) skill_left next(scan)",
        id="of-two-region-scans-the-first-by-name",
    ),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_plan(facts: str, expected: str) -> None:
    assert answers(run("skill_plan", None, facts)) == {answer(expected)}
