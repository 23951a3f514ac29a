"""revisit.lp and the rules a revisit changes: a plant seen again is looked for in narrow
windows; a known truss seen empty where it should be is harvested; a detection above the top
known truss is a new truss; a lowering moves every truss by one shared offset."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

# a plant known with three trusses (mm above the stem base), seen 3 days ago; the model lowers
# it by 0..30 mm a day, a tomato's radius is 35 mm, neighbouring trusses are 180..280 mm apart
KNOWN = "known(t1, 300). known(t2, 520). known(t3, 740). slack(35). "
WINDOWS = KNOWN + "days(3). lowering(0, 30). model_spacing(180, 280). slot(t4, 1). slot(t5, 2). "

WINDOW_CASES = [
    pytest.param(
        WINDOWS,
        "instance_truss(t1,1,175,335) instance_truss(t2,2,395,555) instance_truss(t3,3,615,775) "
        "instance_truss(t4,4,795,1055)",
        id="each-known-truss-its-last-height-lowered-by-the-days-since-plus-a-slot-above-the-top",
    ),
    pytest.param(
        "known(t2, 520). known(t1, 300). slack(0). days(0). lowering(0, 30). slot(t9, 1).",
        "instance_truss(t1,1,300,300) instance_truss(t2,2,520,520)",
        id="ranks-follow-the-heights-not-the-order-of-the-facts-and-no-slot-without-a-spacing",
    ),
    pytest.param(
        "known(t1, 300). slack(10). days(2). lowering(5, 20). model_spacing(200, 250). "
        "model_spacing(180, 260). slot(t2, 1).",
        "instance_truss(t1,1,250,300) instance_truss(t2,2,430,560)",
        id="the-slot-spans-the-model-s-widest-spacing-above-the-one-known-truss",
    ),
]


@pytest.mark.parametrize(("facts", "expected"), WINDOW_CASES)
def test_windows_of_a_revisited_plant(facts: str, expected: str) -> None:
    assert answers(run("revisit", None, facts), "instance_truss") == {answer(expected)}


def test_known_neighbours_keep_their_measured_gap() -> None:
    # one shared offset: t2 is 220 mm above t1 whatever the lowering, +- the slack (a truss
    # seen in part 40 mm low is not taken for t1 when t2 is seen whole)
    result = run("revisit", None, WINDOWS)
    assert answers(result, "instance_spacing") == {answer(
        "instance_spacing(t1,t2,185,255) instance_spacing(t2,t3,185,255) "
        "instance_spacing(t3,t4,180,280)")}


@pytest.mark.parametrize(("facts", "expected"), [
    pytest.param("known_radial(t1, 80). known_radial(t2, 60). slack(35). tolerance(20).",
                 "instance_radial(t1,65,95) instance_radial(t2,45,75)",
                 id="where-each-was-measured-from-the-stem-the-slack-less-the-tolerance"),
    pytest.param("known_radial(t1, 80). slack(35).", "instance_radial(t1,45,115)",
                 id="no-tolerance-the-slack-alone"),
    pytest.param("known_radial(t1, 80). known_radial(t2, 60). known_tomatoes(t1, 5). "
                 "known_tomatoes(t2, 6). fewest(6). slack(35). tolerance(20).",
                 "instance_radial(t1,30,130) instance_radial(t2,45,75)",
                 id="measured-in-part-fewer-tomatoes-than-a-truss-carries-twice-the-slack"),
])
def test_a_known_truss_stays_as_far_from_the_stem_as_it_was(facts: str, expected: str) -> None:
    # a lowering moves a truss down, not away from the stem: a detection farther off (seen in
    # part beside a leaf, 5 cm nearer the camera) is not that truss
    result = run("revisit", None, KNOWN + facts)
    assert answers(result, "instance_radial") == {answer(expected)}


def test_known_trusses_are_required_and_may_be_harvested() -> None:
    result = run("revisit", None, WINDOWS)
    assert answers(result, "harvestable", "instance_required") == {answer(
        "harvestable(t1) harvestable(t2) harvestable(t3) "
        "instance_required(t1) instance_required(t2) instance_required(t3) instance_required(t4)")}


CHANGE_CASES = [
    pytest.param(
        KNOWN + "measured(t1, 250). measured(t2, 470). measured(t3, 690).",
        "lowered(50)",
        id="every-truss-50-mm-lower-is-one-lowering-of-50-mm",
    ),
    pytest.param(
        KNOWN + "measured(t2, 462). measured(t3, 690). measured(t4, 905).",
        "harvested(t1) appeared(t4) lowered(54)",
        id="the-lowest-gone-and-one-above-the-top-is-a-harvest-and-a-new-truss",
    ),
    pytest.param(
        KNOWN + "measured(t1, 300). measured(t2, 520). measured(t3, 600).",
        "lowered(46) strays(t3)",
        id="one-truss-moving-on-its-own-strays-from-the-shared-offset",
    ),
    pytest.param(
        KNOWN + "measured(t1, 210). measured(t2, 430). measured(t3, 800).",
        "lowered(40) strays(t3)",
        id="one-truss-moving-up-strays-too",
    ),
    pytest.param(
        KNOWN + "measured(t1, 230). measured(t2, 450). measured(t3, 740).",
        "lowered(46)",
        id="moves-within-twice-the-slack-of-the-shared-offset-do-not-stray",
    ),
    pytest.param(
        KNOWN,
        "harvested(t1) harvested(t2) harvested(t3)",
        id="nothing-seen-again-is-all-harvested-and-no-lowering",
    ),
]


@pytest.mark.parametrize(("facts", "expected"), CHANGE_CASES)
def test_changes_of_a_concluded_visit(facts: str, expected: str) -> None:
    shown = ("harvested", "appeared", "lowered", "strays")
    assert answers(run("revisit", None, facts), *shown) == {answer(expected)}


# --- the rules a revisit changes -------------------------------------------------------------

ONE_HYPOTHESIS = ("truss(t1, 1). truss(t2, 2). hypothesis(h1, f1). current(f1). "
                  "assoc(h1, d2, t2). predicted(h1, t1, 250, 330). ")
LOOK_ALL_AROUND = "looked(e1, 240, 340). empty(e1, 240, 340). "


def test_a_known_truss_seen_empty_where_it_should_be_is_harvested_not_a_refutation() -> None:
    result = run("hypotheses", None, ONE_HYPOTHESIS + LOOK_ALL_AROUND + "harvestable(t1).")
    assert answers(result, "harvested", "refuted", "concluded") == {
        answer("harvested(h1,t1) concluded(h1)")}


def test_a_model_truss_seen_empty_refutes_as_before() -> None:
    result = run("hypotheses", None, ONE_HYPOTHESIS + LOOK_ALL_AROUND)
    assert answers(result, "harvested", "refuted", "concluded") == {answer("refuted(h1,e1,t1)")}


def test_two_one_sided_looks_also_say_harvested() -> None:
    looks = ("empty(e1, 240, 340). view_set(e1, side(-60)). "
             "empty(e2, 240, 340). view_set(e2, side(60)). ")
    result = run("hypotheses", None, ONE_HYPOTHESIS + looks + "harvestable(t1).")
    assert answers(result, "harvested", "refuted") == {answer("harvested(h1,t1)")}
    result = run("hypotheses", None, ONE_HYPOTHESIS + looks)
    assert answers(result, "harvested", "refuted") == {answer("refuted(h1,e2,t1)")}


def test_a_harvested_truss_is_no_longer_required() -> None:
    facts = ("required(t1). required(t2). assoc(h1, d2, t2). concluded(h1). "
             "harvested(h1, t1).")
    assert answers(run("task", None, facts)) == {answer("done done_with(h1)")}


def test_the_association_may_leave_a_harvestable_truss_missing_where_a_look_saw_nothing() -> None:
    plant = ("tolerance(0). truss(t1, 1). abs_range(t1, 250, 330). truss(t2, 2). "
             "abs_range(t2, 450, 550). spacing(t1, t2, 180, 260). detection(d2, 500, 80). ")
    look = "empty(e1, 240, 340). "
    kept = run("association", None, plant + look + "harvestable(t1).", optimal_only=True)
    assert answers(kept, "assign", "outlier") == {answer("assign(d2,t2)")}
    # a model truss seen empty where every matching leaves it: no matching at all
    assert run("association", None, plant + look, optimal_only=True).models == []


@pytest.mark.parametrize(("facts", "expected"), [
    pytest.param("harvestable(t1).", "scan_windows", id="a-revisited-plant-scans-its-windows"),
    pytest.param("planner(infogain).", "scan_windows", id="the-infogain-planner-scans-windows"),
    pytest.param("planner(paper).", "", id="the-paper-planner-scans-the-whole-region"),
])
def test_which_scan_covers_only_the_windows(facts: str, expected: str) -> None:
    base = "skill(a). capability(a, region_scan). truss(t1, 1). required(t1). "
    assert answers(run("skill_plan", None, base + facts), "scan_windows") == {answer(expected)}


LOOK_FOR_T1 = ("skill(b). capability(b, targeted_look). truss(t1, 1). truss(t2, 2). required(t1). "
               "required(t2). executed(a). possible(h1). assoc(h1, d2, t2). missing(h1, t1). "
               "predicted(h1, t1, 250, 330). ")


@pytest.mark.parametrize(("facts", "expected"), [
    pytest.param("harvestable(t1). harvestable(t2). planner(paper).", "one_side(h1,t1)",
                 id="a-known-truss-is-looked-for-from-one-side-at-a-time"),
    pytest.param("planner(paper).", "", id="a-model-truss-from-all-around-as-algorithm-2"),
    pytest.param("harvestable(t1). harvestable(t2). planner(infogain). in_table.", "",
                 id="the-information-gain-planner-chooses-its-own-viewpoints"),
])
def test_a_look_at_a_known_truss_is_one_sided(facts: str, expected: str) -> None:
    assert answers(run("skill_plan", None, LOOK_FOR_T1 + facts), "one_side") == {answer(expected)}
