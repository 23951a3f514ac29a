"""quality.lp: which matched detections are too weak to count as localised."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

BASE = ("planner(infogain). reobserve_radius(60). required(t1). required(t2). "
        "tomato_min(t1, 6). tomato_min(t2, 6). possible(h1). "
        "assoc(h1, d1, t1). assoc(h1, d2, t2). detection_z(d1, 400). detection_z(d2, 650). "
        "found_in(d1, scan1). found_in(d2, look1). ")
SHOWN = ("weak", "checked", "unconfirmed", "disputed")
DISPUTE = ("tomatoes(d1, 8). tomatoes(d2, 6). tomatoes(d3, 7). detection_z(d3, 640). "
           "possible(h2). assoc(h2, d1, t1). assoc(h2, d3, t2). ")

CASES = [
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 6).", "", id="as-many-as-a-truss-carries"),
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 5).", "",
                 id="one-short-is-a-tomato-hidden-behind-the-others"),
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 4).", "weak(d2) unconfirmed(h1,t2)",
                 id="two-short-of-what-the-model-says-is-weak"),
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 4). looked(r1, 600, 700). "
                 "region_of(r1, look2).",
                 "weak(d2) checked(d2)", id="a-later-look-aimed-at-it-checked-it"),
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 4). looked(r1, 600, 700). "
                 "region_of(r1, look1).",
                 "weak(d2) unconfirmed(h1,t2)", id="the-look-that-found-it-does-not-check-it"),
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 4). looked(r1, 711, 800). "
                 "region_of(r1, look2).",
                 "weak(d2) unconfirmed(h1,t2)", id="a-look-beyond-the-radius-did-not"),
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 4). looked(r1, 480, 589). "
                 "region_of(r1, look2).",
                 "weak(d2) unconfirmed(h1,t2)", id="a-look-ending-beyond-the-radius-below-did-not"),
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 4). looked(r1, 500, 590). "
                 "region_of(r1, look2).",
                 "weak(d2) checked(d2)", id="a-look-within-the-radius-below-did"),
    pytest.param(BASE + "tomatoes(d1, 8). tomatoes(d2, 4). confirm_look(look1).",
                 "weak(d2) checked(d2)", id="what-a-confirming-look-found-stands-as-it-is"),
    pytest.param(BASE.replace("planner(infogain)", "planner(paper)")
                 + "tomatoes(d1, 8). tomatoes(d2, 2).", "", id="the-paper-planner-takes-it-as-it-is"),
    pytest.param(BASE.replace("possible(h1). ", "") + "tomatoes(d1, 8). tomatoes(d2, 2).", "",
                 id="only-under-a-possible-hypothesis"),
    pytest.param(BASE.replace("required(t2). ", "") + "tomatoes(d1, 8). tomatoes(d2, 2).",
                 "weak(d2)", id="a-truss-not-required-needs-no-confirmation"),
    # two complete matchings: h1 takes d2 as t2, h2 takes d3 (a neighbour's truss, say)
    pytest.param(BASE + DISPUTE, "disputed(d2) disputed(d3)",
                 id="a-detection-one-matching-takes-and-another-leaves-out-is-disputed"),
    pytest.param(BASE.replace("possible(h1). ", "") + DISPUTE, "",
                 id="only-possible-hypotheses-dispute"),
    pytest.param(BASE.replace("planner(infogain)", "planner(paper)") + DISPUTE, "",
                 id="the-paper-planner-disputes-nothing"),
    pytest.param(BASE + DISPUTE + "required(t3). missing(h2, t3).", "",
                 id="a-matching-that-leaves-a-required-truss-missing-disputes-nothing"),
    pytest.param(BASE + DISPUTE + "missing(h2, t3).", "disputed(d2) disputed(d3)",
                 id="a-truss-not-required-may-be-missing"),
    pytest.param(BASE + DISPUTE + "aimed_at(d2, look2).", "disputed(d2) disputed(d3) checked(d2)",
                 id="a-look-aimed-at-a-disputed-detection-checked-it"),
    pytest.param(BASE + DISPUTE + "looked(r1, 600, 700). region_of(r1, look2).",
                 "disputed(d2) disputed(d3)",
                 id="a-look-at-its-height-aimed-elsewhere-did-not-check-a-disputed-one"),
    pytest.param(BASE + DISPUTE + "found_in(d3, look3). confirm_look(look3).",
                 "disputed(d2) disputed(d3) checked(d3)",
                 id="what-a-look-aimed-at-a-disputed-one-found-stands"),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_quality(facts: str, expected: str) -> None:
    assert answers(run("quality", None, facts), *SHOWN) == {answer(expected)}


def test_a_conclusion_with_an_unconfirmed_weak_detection_is_not_done() -> None:
    plant = ("skill(look). capability(look, targeted_look). truss(t1, 1). truss(t2, 2). "
             "executed(scan). skill(scan). capability(scan, region_scan). detected(d1). "
             "detected(d2). current(f1). used(f1, d1). used(f1, d2). hypothesis(h1, f1). ")
    facts = BASE.replace("possible(h1). ", "") + plant + "tomatoes(d1, 8). tomatoes(d2, 4). "
    weak = answers(run("decide", None, facts + "confirm_option(d2, arc, 500)."),
                   "done", "confirm", "continue")
    assert weak == {answer("confirm(look,d2,t2,h1) continue")}
    checked = answers(run("decide", None, facts + "looked(r1, 600, 700). region_of(r1, look2)."),
                      "done", "continue")
    assert checked == {answer("done")}
