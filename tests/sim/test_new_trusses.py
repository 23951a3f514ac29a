"""New trusses end to end on the simulated plant: one behind a leaf the visit it sets is looked
for and found, two set in a week are both found, and each is named as the simulator names it."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.revisit import load_revisit, run_revisit, visits
from tests.sim.test_revisit import _file

HIDDEN_THEN_TWO = ("[[visit]]\ndays = 4\nlowered = 0.08\nharvested = [\"truss1\"]\n"
                   "new = [{ above = \"truss3\", spacing = 0.22 }]\n"
                   "[[visit.leaf]]\noccludes = \"truss4\"\n"
                   "[[visit]]\ndays = 7\nlowered = 0.15\nharvested = [\"truss2\"]\n"
                   "new = [{ above = \"truss4\", spacing = 0.21 }, "
                   "{ above = \"truss5\", spacing = 0.22 }]\n")


def test_two_new_trusses_in_one_visit_are_named_in_height_order(tmp_path: Path) -> None:
    third = visits(load_revisit(_file(tmp_path, HIDDEN_THEN_TWO)))[2]
    assert third.new == ("truss5", "truss6")
    heights = {t.model: round(t.height, 3) for t in third.episode.trusses}
    assert heights == {"truss3": 0.56, "truss4": 0.78, "truss5": 0.99, "truss6": 1.21}


@pytest.mark.parametrize("planner", ["paper", "infogain"])
def test_a_hidden_new_truss_and_two_new_ones_are_found(tmp_path: Path, planner: str) -> None:
    report = run_revisit(_file(tmp_path, HIDDEN_THEN_TWO), width=160, planner=planner)
    _, hidden, two = report["visits"]
    assert [v["status"] for v in report["visits"]] == ["done"] * 3
    # the leaf hides truss4 from the scan: a look at the slot above truss3 finds it
    assert hidden["changes"]["new"] == ["truss4"] and hidden["correct"]["new"]
    assert [s for s, _ in hidden["skills"]] != ["A"]
    # a week later two slots above truss4, both filled, named as the simulator names them
    assert two["changes"]["new"] == ["truss5", "truss6"] and two["correct"]["new"]
    assert two["changes"]["harvested"] == ["truss2"]
    assert all(v["evaluation"]["outcome"] == "true" for v in report["visits"])
