"""The slots new trusses may fill on a revisited plant (revisit.lp, hypotheses.lp, task.lp,
association.lp): as many as the model's setting rate allows in the days since, each required
unless seen empty, and filled bottom-up."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

# the top known truss t3 at 740 mm, three candidate slots above it; a tomato's radius 35 mm,
# lowering 0..30 mm a day, trusses 180..280 mm apart
TOP = ("known(t3, 740). slack(35). lowering(0, 30). model_spacing(180, 280). "
       "slot(t4, 1). slot(t5, 2). slot(t6, 3). ")


@pytest.mark.parametrize(("facts", "expected"), [
    pytest.param("days(3). setting(150).", "open_slot(t4)",
                 id="three-days-at-0.15-a-day-one-new-truss-at-most"),
    pytest.param("days(7). setting(150).", "open_slot(t4) open_slot(t5)",
                 id="seven-days-at-0.15-a-day-two-the-first-may-have-set-just-after-the-visit"),
    pytest.param("days(14). setting(150).", "open_slot(t4) open_slot(t5) open_slot(t6)",
                 id="fourteen-days-three"),
    pytest.param("days(7).", "open_slot(t4)", id="a-model-without-a-setting-rate-one-slot"),
])
def test_how_many_slots_the_setting_rate_allows(facts: str, expected: str) -> None:
    assert answers(run("revisit", None, TOP + facts), "open_slot") == {answer(expected)}


def test_no_slot_without_a_spacing_to_place_it() -> None:
    facts = "known(t3, 740). slack(35). lowering(0, 30). days(3). slot(t4, 1)."
    assert answers(run("revisit", None, facts), "open_slot", "instance_required") == {
        answer("instance_required(t3)")}


def test_each_slot_a_spacing_above_the_one_below_and_required() -> None:
    # 7 days: 0..210 mm lower; slot k lies k x 180..280 mm above the top, lowered alike
    result = run("revisit", None, TOP + "days(7). setting(150).")
    assert answers(result, "instance_truss", "instance_spacing", "instance_required") == {answer(
        "instance_truss(t3,1,495,775) instance_truss(t4,2,675,1055) "
        "instance_truss(t5,3,855,1335) "
        "instance_spacing(t3,t4,180,280) instance_spacing(t4,t5,180,280) "
        "instance_required(t3) instance_required(t4) instance_required(t5)")}


@pytest.mark.parametrize(("facts", "expected"), [
    pytest.param("measured(t3, 700). measured(t4, 905).", "appeared(t4) no_new_truss(t5)",
                 id="one-new-truss-the-slot-above-it-unfilled"),
    pytest.param("measured(t3, 700). measured(t4, 905). measured(t5, 1110).",
                 "appeared(t4) appeared(t5)", id="two-new-trusses"),
    pytest.param("measured(t3, 700).", "no_new_truss(t4) no_new_truss(t5)",
                 id="none-new-both-slots-unfilled"),
])
def test_what_a_concluded_visit_found_in_the_slots(facts: str, expected: str) -> None:
    facts = "known(t3, 740). slack(35). open_slot(t4). open_slot(t5). " + facts
    result = run("revisit", None, facts)
    assert answers(result, "appeared", "no_new_truss", "harvested") == {answer(expected)}


# one hypothesis: the top known truss t3 seen, slots t4 and t5 above it
SLOTS = "truss(t3, 1). truss(t4, 2). truss(t5, 3). open_slot(t4). open_slot(t5). "
SEEN_EMPTY = "looked(e1, 850, 1000). empty(e1, 850, 1000). "


def test_a_slot_seen_empty_is_unfilled_not_harvested_nor_refuting() -> None:
    facts = (SLOTS + SEEN_EMPTY + "hypothesis(h1, f1). current(f1). assoc(h1, d3, t3). "
             "assoc(h1, d5, t5). predicted(h1, t4, 860, 990). ")
    # h1 fills t5 above empty t4: a truss sets above the one below it, so h1 is refuted
    result = run("hypotheses", None, facts)
    assert answers(result, "unfilled", "harvested", "refuted") == {answer("refuted(h1,e1,t4)")}
    facts = (SLOTS + SEEN_EMPTY + "hypothesis(h1, f1). current(f1). assoc(h1, d3, t3). "
             "assoc(h1, d4, t4). predicted(h1, t5, 860, 990). ")
    # h1 fills t4, and the slot above it was seen empty: unfilled, h1 concluded
    result = run("hypotheses", None, facts)
    assert answers(result, "unfilled", "harvested", "refuted", "concluded") == {
        answer("unfilled(h1,t5) concluded(h1)")}


def test_an_unfilled_slot_is_no_longer_required() -> None:
    facts = "required(t3). required(t4). assoc(h1, d3, t3). concluded(h1). unfilled(h1, t4)."
    assert answers(run("task", None, facts)) == {answer("done done_with(h1)")}


ASSOCIATION = ("tolerance(0). truss(t3, 1). abs_range(t3, 650, 780). truss(t4, 2). "
               "abs_range(t4, 830, 1060). truss(t5, 3). abs_range(t5, 1010, 1340). "
               "spacing(t3, t4, 180, 280). spacing(t4, t5, 180, 280). "
               "open_slot(t4). open_slot(t5). detection(d3, 700, 80). ")


def test_the_association_may_leave_an_empty_slot_missing_below_no_filled_one() -> None:
    # nothing at t4 (seen empty) and t5 beyond what was seen: the matching leaves both missing
    kept = run("association", None, ASSOCIATION + "empty(e1, 830, 1000).", optimal_only=True)
    assert answers(kept, "assign", "outlier") == {answer("assign(d3,t3)")}
    # a new truss 220 mm above t3 and t5's heights seen empty: t4 filled, t5 left missing
    kept = run("association", None, ASSOCIATION + "detection(d4, 920, 80). "
               "empty(e1, 1090, 1340).", optimal_only=True)
    assert answers(kept, "assign", "outlier") == {answer("assign(d3,t3) assign(d4,t4)")}


def test_the_association_fills_no_slot_above_one_seen_empty() -> None:
    # a detection where only t5 can be (two spacings up), t4 seen empty: it is no new truss
    kept = run("association", None, ASSOCIATION + "detection(d5, 1150, 80). "
               "empty(e1, 830, 1000).", optimal_only=True)
    assert answers(kept, "assign", "outlier") == {answer("assign(d3,t3) outlier(d5)")}
