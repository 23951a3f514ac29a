"""update.lp: when the detections are matched to the model again."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, run

SCANNED = "executed(scan). detected(d1). detected(d2). "
FAMILY = "current(f1). used(f1, d1). used(f1, d2). "

# (facts, the one answer set)
CASES = [
    pytest.param("", "", id="nothing-ran-nothing-to-match"),
    pytest.param(SCANNED, "associate associate(first)", id="first-skill-ran-match-first"),
    pytest.param("executed(scan).", "associate associate(first)",
                 id="a-scan-that-saw-nothing-is-matched-too"),
    pytest.param(SCANNED + FAMILY, "", id="family-used-every-detection-nothing-to-do"),
    pytest.param(SCANNED + FAMILY + "detected(d3).", "associate associate(new_detection)",
                 id="a-detection-the-family-did-not-use"),
    pytest.param(SCANNED + FAMILY + "empty(e1, 280, 305).", "",
                 id="new-evidence-alone-refutes-but-does-not-rematch"),
    pytest.param(SCANNED + FAMILY + "empty(e1, 280, 305). no_consistent(f1).",
                 "associate associate(new_evidence)",
                 id="every-hypothesis-refuted-match-again-with-the-new-evidence"),
    pytest.param(SCANNED + FAMILY + "empty(e1, 280, 305). used(f1, e1). no_consistent(f1).", "",
                 id="no-consistent-hypothesis-with-all-evidence-used-ends-it"),
    pytest.param(SCANNED + FAMILY + "no_consistent(f0). empty(e1, 280, 305).", "",
                 id="only-the-current-family-counts"),
    pytest.param(SCANNED + FAMILY + "detected(d3). cut_short(time_bound).",
                 "associate(new_detection)", id="a-family-cut-short-is-not-matched-again"),
]


@pytest.mark.parametrize(("facts", "expected"), CASES)
def test_update(facts: str, expected: str) -> None:
    assert answers(run("update", None, facts)) == {answer(expected)}
