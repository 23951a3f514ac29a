"""neighbour.lp: which neighbouring plant a detection the worked plant left over belongs to.

Each case is a few facts: the hypotheses the task ended with (final/1) and their outliers, each
outlier's place in a neighbour's frame (seen_in/4: height above its stem base, distance from its
axis, mm) and tomatoes, and the neighbours' models; expected: the one answer set's atoms.
"""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

# Two neighbours with one truss each: p1's t1 hangs 300-450 mm up, p2's t2 600-800 mm; both
# 40-120 mm from their stem axis, 6-10 tomatoes.
MODELS = (
    "abs_range(p1, t1, 300, 450). radial_range(p1, t1, 40, 120). tomato_range(p1, t1, 6, 10). "
    "abs_range(p2, t2, 600, 800). radial_range(p2, t2, 40, 120). tomato_range(p2, t2, 6, 10). "
    "tolerance(20). tomato_tolerance(1). "
)
ONE = "final(h1). outlier_in(d, h1). tomatoes(d, 8). "


def _in_p1(z: int = 380, r: int = 80) -> str:
    return f"seen_in(d, p1, {z}, {r}). seen_in(d, p2, {z - 100}, {r + 300}). "


# (facts, the one answer set)
CASES = [
    pytest.param(MODELS + ONE + _in_p1(), "outlier(d) fits(d,p1,t1) belongs(d,p1)",
                 id="an-outlier-in-a-neighbours-window-belongs-to-it"),
    pytest.param(MODELS + ONE + _in_p1(z=285), "outlier(d) fits(d,p1,t1) belongs(d,p1)",
                 id="the-tolerance-widens-the-window-below"),
    pytest.param(MODELS + ONE + _in_p1(z=465), "outlier(d) fits(d,p1,t1) belongs(d,p1)",
                 id="and-above"),
    pytest.param(MODELS + ONE + _in_p1(r=25), "outlier(d) fits(d,p1,t1) belongs(d,p1)",
                 id="and-the-radial-range-inwards"),
    pytest.param(MODELS + ONE + _in_p1(r=135), "outlier(d) fits(d,p1,t1) belongs(d,p1)",
                 id="and-outwards"),
    pytest.param(MODELS + ONE + _in_p1(z=275), "outlier(d) unexplained(d)",
                 id="below-the-window-fits-no-truss"),
    pytest.param(MODELS + ONE + _in_p1(z=475), "outlier(d) unexplained(d)",
                 id="above-the-window-fits-no-truss"),
    pytest.param(MODELS + ONE + _in_p1(r=15), "outlier(d) unexplained(d)",
                 id="too-close-to-the-neighbours-axis"),
    pytest.param(MODELS + ONE + _in_p1(r=145), "outlier(d) unexplained(d)",
                 id="too-far-from-the-neighbours-axis"),
    pytest.param(MODELS + ONE.replace("tomatoes(d, 8)", "tomatoes(d, 3)") + _in_p1(),
                 "outlier(d) unexplained(d)", id="a-fragment-is-handed-to-nobody"),
    pytest.param(MODELS + ONE.replace("tomatoes(d, 8)", "tomatoes(d, 12)") + _in_p1(),
                 "outlier(d) unexplained(d)", id="two-merged-trusses-are-no-neighbours-truss"),
    pytest.param(MODELS + ONE.replace("tomatoes(d, 8)", "tomatoes(d, 11)") + _in_p1(),
                 "outlier(d) fits(d,p1,t1) belongs(d,p1)",
                 id="one-tomato-counted-twice-is-tolerated"),
    pytest.param(MODELS + ONE + "seen_in(d, p1, 380, 80). seen_in(d, p2, 700, 60).",
                 "outlier(d) fits(d,p1,t1) fits(d,p2,t2) ambiguous(d)",
                 id="fitting-two-neighbours-is-evidence-about-neither"),
    pytest.param(MODELS + "final(h1). final(h2). outlier_in(d, h1). tomatoes(d, 8). " + _in_p1(),
                 "", id="a-detection-another-final-hypothesis-matches-is-no-outlier"),
    pytest.param(MODELS + "final(h1). final(h2). outlier_in(d, h1). outlier_in(d, h2). "
                 "tomatoes(d, 8). " + _in_p1(),
                 "outlier(d) fits(d,p1,t1) belongs(d,p1)",
                 id="an-outlier-of-every-final-hypothesis-is-handed-over"),
    pytest.param(MODELS + ONE + "seen_in(d, p2, 700, 60).",
                 "outlier(d) fits(d,p2,t2) belongs(d,p2)",
                 id="only-the-neighbours-in-view-are-weighed"),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_neighbour(facts: str, expected: str) -> None:
    assert answers(run("neighbour", None, facts)) == {answer(expected)}


def test_a_fitting_detection_that_is_no_outlier_is_not_handed_over() -> None:
    # the worked plant matched d: it never becomes evidence, however well it fits p1
    facts = MODELS + "final(h1). tomatoes(d, 8). " + _in_p1()
    assert answers(run("neighbour", None, facts)) == {answer("")}
