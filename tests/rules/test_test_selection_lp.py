"""test_selection.lp: the information-gain planner's choice of the next test.

Each case is the state after a region scan (hypotheses, what each leaves missing and where it
predicts it) and the looks on offer with their regions and costs; the expected atoms are the
test chosen and what the query machine reads of it.
"""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

RULES = ["skill_plan", "test_selection"]
PLANT = (
    "planner(infogain). skill(scan). capability(scan, region_scan). executed(scan). "
    "skill(look). capability(look, targeted_look). "
    "truss(t1, 1). truss(t2, 2). truss(t3, 3). required(t1). required(t2). required(t3). "
)
# two hypotheses of one family: under h1 the lowest truss is missing (detections are t2, t3);
# under h2 the highest (the same detections are t1, t2)
TWO = PLANT + (
    "assoc(h1, d1, t2). assoc(h1, d2, t3). missing(h1, t1). predicted(h1, t1, 300, 450). "
    "assoc(h2, d1, t1). assoc(h2, d2, t2). missing(h2, t3). predicted(h2, t3, 800, 980). "
    "possible(h1). possible(h2). "
)
# one hypothesis, its middle truss hidden
ONE = PLANT + (
    "assoc(h1, d1, t1). assoc(h1, d3, t3). missing(h1, t2). predicted(h1, t2, 500, 700). "
    "possible(h1). "
)
SHOWN = ("chosen", "next", "views", "skill_left", "score", "confirm")

CASES = [
    pytest.param(
        ONE + "look_option(h1, t2, arc, 480, 720, 900). look_option(h1, t2, side(-50), 480, 720, 400).",
        "chosen((look,h1,t2,side(-50))) next(look,h1,t2) views(side(-50)) skill_left score(100,400)",
        id="an-equally-informative-cheaper-viewpoint-set-wins",
    ),
    pytest.param(
        ONE + "look_option(h1, t2, side(50), 480, 720, 400). look_option(h1, t2, side(-50), 480, 720, 400).",
        "chosen((look,h1,t2,side(-50))) next(look,h1,t2) views(side(-50)) skill_left score(100,400)",
        id="equal-score-and-cost-goes-to-the-first-by-name",
    ),
    pytest.param(
        # each look separates h1 from h2 and localises one truss: the cheaper one runs first,
        # although the paper's planner would look at the lowest
        TWO + "look_option(h1, t1, side(-50), 280, 470, 900). "
              "look_option(h2, t3, side(-50), 780, 1000, 300).",
        "chosen((look,h2,t3,side(-50))) next(look,h2,t3) views(side(-50)) skill_left score(300,300)",
        id="of-two-separating-tests-the-cheaper-runs",
    ),
    pytest.param(
        # the look at t1's range also covers t3's prediction under h2 (a region that every
        # hypothesis predicts a new truss in tells them nothing apart): gain 2*100 - 2*100 + 2*100
        TWO + "look_option(h1, t1, arc, 280, 1000, 500). "
              "look_option(h2, t3, side(-50), 780, 1000, 500).",
        "chosen((look,h2,t3,side(-50))) next(look,h2,t3) views(side(-50)) skill_left score(300,500)",
        id="a-test-that-separates-hypotheses-beats-one-that-does-not",
    ),
    pytest.param(
        TWO + "look_option(h1, t1, arc, 280, 470, 2000). look_option(h2, t3, arc, 780, 1000, 500). "
              "possible(h3). assoc(h3, d1, t1). assoc(h3, d2, t3). missing(h3, t2). "
              "predicted(h3, t2, 520, 700). look_option(h3, t2, arc, 500, 720, 500).",
        # three hypotheses: each look splits one from two: gain 3*158 - 0 - 2*100 + 100 = 374
        "chosen((look,h2,t3,arc)) next(look,h2,t3) views(arc) skill_left score(374,500)",
        id="three-hypotheses-cost-breaks-the-tie-then-the-name",
    ),
    pytest.param(
        ONE + "looked_at(h1, t2). look_option(h1, t2, arc, 480, 720, 900).",
        "",
        id="nothing-informative-left-nothing-is-chosen",
    ),
    pytest.param(
        # a look whose region holds no hypothesis' prediction tells nothing: never run
        ONE + "look_option(h1, t2, side(-50), 900, 1000, 100).",
        "",
        id="a-test-that-sees-nothing-new-under-any-hypothesis-gains-nothing",
    ),
    pytest.param(
        ONE.replace("planner(infogain). ", "planner(paper). ")
        + "look_option(h1, t2, side(-50), 480, 720, 400).",
        "next(look,h1,t2) skill_left",
        id="the-paper-planner-ignores-the-options",
    ),
    pytest.param(
        # confirming the weak detection of t1 tells as much as finding t2, for less travel
        ONE + "weak(d1). confirmable(d1). look_option(h1, t2, side(-50), 480, 720, 400). "
              "confirm_option(d1, side(-50), 300). confirm_option(d1, arc, 700).",
        "chosen((look,confirm(d1),side(-50))) confirm(look,d1,t1,h1) views(side(-50)) "
        "skill_left score(100,300)",
        id="a-weak-detection-is-confirmed-like-any-other-test",
    ),
    pytest.param(
        ONE + "weak(d1). confirmable(d1). checked(d1). look_option(h1, t2, side(-50), 480, 720, 400). "
              "confirm_option(d1, side(-50), 300).",
        "chosen((look,h1,t2,side(-50))) next(look,h1,t2) views(side(-50)) skill_left "
        "score(100,400)",
        id="a-checked-weak-detection-is-not-looked-at-again",
    ),
    pytest.param(
        # d1 was seen weak from side(-50): that side would see it so again
        ONE + "weak(d1). confirmable(d1). found_in(d1, look1). region_of(r1, look1). view_set(r1, side(-50)). "
              "confirm_option(d1, side(-50), 300). confirm_option(d1, side(50), 600).",
        "chosen((look,confirm(d1),side(50))) confirm(look,d1,t1,h1) views(side(50)) "
        "skill_left score(100,600)",
        id="a-weak-detection-is-confirmed-from-other-viewpoints-than-found-it",
    ),
    pytest.param(
        # two complete matchings that disagree on d3 and d4: measuring either again may tell
        # them apart (gain 2 lg 2 - lg 1 - lg 1 = 200); d3's look is the cheaper
        PLANT + "possible(h1). possible(h2). assoc(h1, d1, t1). assoc(h1, d2, t2). "
                "assoc(h1, d3, t3). assoc(h2, d1, t1). assoc(h2, d2, t2). assoc(h2, d4, t3). "
                "confirmable(d3). confirmable(d4). confirm_option(d3, side(-50), 200). "
                "confirm_option(d4, side(-50), 300).",
        "chosen((look,confirm(d3),side(-50))) confirm(look,d3,t3,h1) views(side(-50)) "
        "skill_left score(200,200)",
        id="a-disputed-detection-measured-again-splits-the-matchings",
    ),
    pytest.param(
        # the look from above costs less than the other side, but is not run while a side is left
        ONE + "looked_from(h1, t2, side(-50)). look_option(h1, t2, side(50), 480, 720, 400). "
              "look_option(h1, t2, above(-50), 480, 720, 300).",
        "chosen((look,h1,t2,side(50))) next(look,h1,t2) views(side(50)) skill_left score(100,400)",
        id="a-look-from-above-waits-until-both-sides-were-looked-from",
    ),
    pytest.param(
        # both sides looked from, and t2 neither found nor seen empty there: h1 stands, and a
        # look from above, over what was in the way, is the test left
        ONE + "looked_at(h1, t2). looked_from(h1, t2, side(-50)). looked_from(h1, t2, side(50)). "
              "look_option(h1, t2, side(50), 480, 720, 400). "
              "look_option(h1, t2, above(-50), 480, 720, 700). "
              "look_option(h1, t2, above(50), 480, 720, 500).",
        "chosen((look,h1,t2,above(50))) next(look,h1,t2) views(above(50)) skill_left score(100,500)",
        id="both-sides-in-vain-then-a-look-from-above",
    ),
    pytest.param(
        # a weak detection is confirmed from the other side, not from above (where nothing hid it)
        ONE + "weak(d1). confirmable(d1). confirm_option(d1, side(50), 600). "
              "confirm_option(d1, above(-50), 300).",
        "chosen((look,confirm(d1),side(50))) confirm(look,d1,t1,h1) views(side(50)) "
        "skill_left score(100,600)",
        id="a-weak-detection-is-not-confirmed-from-above",
    ),
    pytest.param(
        ONE + "looked_at(h1, t2). looked_from(h1, t2, above(50)). "
              "look_option(h1, t2, above(50), 480, 720, 500).",
        "",
        id="a-look-from-above-is-not-repeated",
    ),
    pytest.param(
        # a known truss seen harvested, or a slot for a new truss seen empty, is not needed
        ONE + "looked_at(h1, t2). covers(h1, t2). look_option(h1, t2, above(50), 480, 720, 500).",
        "",
        id="no-look-from-above-at-a-truss-the-task-no-longer-needs",
    ),
    pytest.param(
        # a truss that is not required is not looked for from above either
        ONE.replace("required(t2). ", "") + "looked_at(h1, t2). "
        "look_option(h1, t2, above(50), 480, 720, 500).",
        "",
        id="no-look-from-above-for-a-truss-not-required",
    ),
    pytest.param(
        ONE + "done. look_option(h1, t2, side(-50), 480, 720, 400).",
        "",
        id="nothing-is-chosen-once-the-task-is-done",
    ),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_choice(facts: str, expected: str) -> None:
    result = run(RULES, None, facts)
    assert answers(result, *SHOWN) == {answer(expected)}


def test_a_look_from_above_is_aimed_at_the_range_the_hypothesis_predicts() -> None:
    # the paper's plan/3 gives no target once both sides were looked from: the look from above
    # brings its own, for the query machine to aim the look
    facts = ONE + ("looked_at(h1, t2). looked_from(h1, t2, side(-50)). looked_from(h1, t2, side(50)). "
                   "look_option(h1, t2, above(50), 480, 720, 500).")
    assert answers(run(RULES, None, facts), "target") == {answer("target(h1,t2,500,700)")}


def test_beyond_the_log_table_the_paper_choice_stands() -> None:
    many = "".join(f"possible(h{i}). missing(h{i}, t1). predicted(h{i}, t1, 300, 450). "
                   f"look_option(h{i}, t1, arc, 280, 470, 500). " for i in range(130))
    result = run(RULES, None, PLANT + many)
    assert answers(result, "chosen") == {answer("")}
    assert answers(result, "next", "skill_left") == {answer("next(look,h0,t1) skill_left")}
