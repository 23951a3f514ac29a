"""claims.lp: which claim wins a plant, which robot has stopped, which plant comes next.

Each case is a small row (plants p1, p2, p3 in that order), the claims read back (ranked by time,
then IRI), the robots' ages (ms since their latest sign of life) and the reader; the expected
atoms are those of the one answer set.
"""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

ROW = "plant(p1, 0). plant(p2, 1). plant(p3, 2). stale_after(1000). "
LIVE = "age(r1, 200). age(r2, 200). age(r3, 200). "

CASES = [
    pytest.param(ROW + "me(r1).", "next(p1)", id="nothing-claimed-the-first-plant-is-next"),
    pytest.param(ROW + "me(r2). start(1).", "next(p2)", id="a-robot-starts-where-it-is-told"),
    pytest.param(ROW + "me(r2). start(2). finished(p3).", "next(p1)",
                 id="from-its-start-a-robot-goes-round-the-row"),
    pytest.param(ROW + LIVE + "claim(c1, p1, r1, 0). claim(c2, p1, r2, 1). me(r2).",
                 "holder(p1,c1) next(p2)", id="the-earlier-claim-wins-and-the-loser-moves-on"),
    pytest.param(ROW + LIVE + "claim(c1, p1, r1, 0). claim(c2, p1, r2, 1). me(r1).",
                 "holder(p1,c1) won(p1) next(p2)", id="the-winner-works-its-plant"),
    pytest.param(ROW + LIVE + "claim(b, p1, r1, 1). claim(a, p1, r2, 0). me(r2).",
                 "holder(p1,a) won(p1) next(p2)", id="the-rank-decides-not-the-name"),
    pytest.param(ROW + LIVE + "claim(c1, p1, r1, 0). released(c1). claim(c2, p1, r2, 1). me(r1).",
                 "holder(p1,c2) next(p2)", id="a-released-claim-counts-for-nothing"),
    pytest.param(ROW + "age(r1, 5000). age(r2, 200). claim(c1, p1, r1, 0). me(r2).",
                 "holder(p1,c1) stale(c1) next(p1) reclaim(p1,c1)",
                 id="a-silent-robots-plant-is-reclaimed"),
    pytest.param(ROW + "age(r1, 1000). age(r2, 200). claim(c1, p1, r1, 0). me(r2).",
                 "holder(p1,c1) next(p2)", id="silent-for-just-the-timeout-is-not-stopped"),
    pytest.param(ROW + "age(r1, 5000). age(r2, 200). claim(c1, p1, r1, 0). finished(p1). me(r2).",
                 "holder(p1,c1) next(p2)", id="a-finished-plant-is-not-reclaimed"),
    pytest.param(ROW + "age(r1, 5000). age(r2, 200). age(r3, 200). claim(c1, p1, r1, 0). "
                 "claim(c2, p1, r2, 1). claim(c3, p1, r2, 2). reclaims(c3, c1). "
                 "claim(c4, p1, r3, 3). reclaims(c4, c1). me(r3).",
                 "holder(p1,c3) next(p2)",
                 id="of-two-reclaims-the-earlier-wins-and-a-late-first-claim-does-not"),
    pytest.param(ROW + LIVE + "claim(c1, p1, r1, 0). claim(c2, p1, r2, 1). "
                 "claim(c3, p1, r3, 2). reclaims(c3, c2). me(r3).",
                 "holder(p1,c1) next(p2)", id="a-reclaim-of-a-claim-that-never-won-counts-for-nothing"),
    pytest.param(ROW + "age(r1, 5000). age(r2, 9000). age(r3, 200). claim(c1, p1, r1, 0). "
                 "claim(c2, p1, r2, 1). reclaims(c2, c1). me(r3).",
                 "holder(p1,c2) stale(c2) next(p1) reclaim(p1,c2)",
                 id="a-stopped-reclaimer-is-reclaimed-in-turn"),
    pytest.param(ROW + LIVE + "claim(c1, p1, r1, 0). finished(p1). me(r1).",
                 "holder(p1,c1) next(p2)", id="a-finished-plant-is-not-worked-again"),
    pytest.param(ROW + LIVE + "claim(c1, p1, r1, 0). claim(c2, p2, r1, 1). claim(c3, p3, r2, 2). "
                 "me(r3).", "holder(p1,c1) holder(p2,c2) holder(p3,c3) wait",
                 id="everything-held-by-live-robots-is-a-wait"),
    pytest.param(ROW + LIVE + "claim(c1, p1, r1, 0). me(r1).", "holder(p1,c1) won(p1) next(p2)",
                 id="a-robot-that-holds-a-plant-is-offered-the-next-one"),
    pytest.param(ROW + "finished(p1). finished(p2). finished(p3). me(r1).", "row_done",
                 id="every-plant-finished-is-the-end"),
    pytest.param(ROW + LIVE + "claim(c1, p1, r1, 0).", "holder(p1,c1)",
                 id="a-reader-without-a-robot-only-sees-the-holders"),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_claims(facts: str, expected: str) -> None:
    assert answers(run("claims", None, facts)) == {answer(expected)}
