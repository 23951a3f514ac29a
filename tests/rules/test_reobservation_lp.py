"""reobservation.lp: which new detections are a truss seen again."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

RADIUS = "reobserve_radius(60). "

# (facts, the reobserves/2 atoms of the one answer set)
CASES = [
    pytest.param(RADIUS + "known(k1, 870, 0, 360, 8). new(d1, 872, 5, 362, 7).",
                 "reobserves(d1,k1)", id="same-place-same-size-is-seen-again"),
    pytest.param(RADIUS + "known(k1, 870, 0, 360, 8). new(d1, 870, 0, 420, 8).",
                 "", id="sixty-millimetres-away-is-another-truss"),
    pytest.param(RADIUS + "known(k1, 870, 0, 360, 8). new(d1, 870, 0, 419, 8).",
                 "reobserves(d1,k1)", id="just-inside-the-radius"),
    pytest.param(RADIUS + "known(k1, 870, 0, 360, 8). new(d1, 870, 40, 360, 8). "
                 "known(k2, 870, 30, 360, 8).",
                 "reobserves(d1,k2)", id="the-closest-earlier-detection"),
    pytest.param(RADIUS + "known(k2, 870, 0, 360, 8). known(k1, 870, 0, 380, 8). "
                 "new(d1, 870, 0, 370, 8).",
                 "reobserves(d1,k1)", id="equally-close-the-first-by-name"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 16). new(d1, 870, 0, 590, 8).",
                 "", id="half-the-tomatoes-is-one-of-two-merged-trusses-not-the-same"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 4). new(d1, 870, 0, 590, 7).",
                 "reobserves(d1,k1)", id="three-tomatoes-apart-is-the-same-size"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 4). new(d1, 870, 0, 590, 8).",
                 "", id="four-tomatoes-apart-in-small-clusters-is-not"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 20). new(d1, 870, 0, 590, 13).",
                 "reobserves(d1,k1)", id="thirty-five-percent-of-the-larger-is-the-same-size"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 20). new(d1, 870, 0, 590, 12).",
                 "", id="forty-percent-of-the-larger-is-not"),
    pytest.param(RADIUS + "new(d1, 870, 0, 590, 8).", "", id="nothing-known-nothing-seen-again"),
    # only a detection that a hypothesis matches to a truss can be seen again
    pytest.param(RADIUS + "known(k1, 870, 0, 360, 8). known(k2, 870, 0, 600, 8). matched(k2). "
                 "new(d1, 872, 5, 362, 7).",
                 "", id="near-a-detection-every-matching-leaves-out-is-one-of-its-own"),
    pytest.param(RADIUS + "known(k1, 870, 0, 360, 8). matched(k1). new(d1, 872, 5, 362, 7).",
                 "reobserves(d1,k1)", id="near-a-matched-detection-is-seen-again"),
    # a confirming look that sees a bigger cluster near the weak detection supersedes it
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 4). confirming(k1). new(d1, 870, 0, 690, 9).",
                 "supersedes(d1,k1)", id="a-better-view-of-a-weak-detection-supersedes-it"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 4). confirming(k1). new(d1, 870, 0, 590, 6).",
                 "supersedes(d1,k1)", id="superseding-wins-over-seeing-again"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 4). confirming(k1). new(d1, 870, 0, 721, 9).",
                 "", id="beyond-twice-the-radius-it-is-another-truss"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 4). new(d1, 870, 0, 690, 9).",
                 "", id="only-a-look-aimed-at-confirming-it-supersedes"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 6). confirming(k1). new(d1, 870, 0, 590, 5).",
                 "reobserves(d1,k1)", id="a-smaller-cluster-does-not-supersede"),
    # the confirming look came from elsewhere, centred on it: as many tomatoes, a better centre
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 4). confirming(k1). new(d1, 870, 0, 630, 4).",
                 "supersedes(d1,k1)", id="as-many-tomatoes-seen-by-the-confirming-look-supersede"),
    # a disputed detection measured again from another side: the new measurement stands
    pytest.param(RADIUS + "known(k1, 970, -130, 680, 10). confirming(k1). remeasuring(k1). "
                 "new(d1, 966, -140, 670, 8).",
                 "supersedes(d1,k1)", id="a-disputed-detection-measured-again-is-superseded"),
    pytest.param(RADIUS + "known(k1, 970, -130, 680, 10). confirming(k1). remeasuring(k1). "
                 "new(d1, 966, -140, 610, 8).",
                 "", id="a-remeasurement-beyond-the-radius-is-another-cluster"),
    pytest.param(RADIUS + "known(k1, 970, -130, 680, 10). confirming(k1). remeasuring(k1). "
                 "new(d1, 966, -140, 670, 3).",
                 "", id="a-remeasurement-of-another-size-is-not-the-same-truss"),
    pytest.param(RADIUS + "known(k1, 870, 0, 600, 4). confirming(k1). new(d1, 870, 0, 650, 9). "
                 "new(d2, 870, 0, 610, 8).",
                 "supersedes(d2,k1)", id="the-closest-better-cluster-supersedes"),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_reobservation(facts: str, expected: str) -> None:
    assert answers(run("reobservation", None, facts)) == {answer(expected)}
