"""Every example facts file in rules/examples/ gives what its header comment promises."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from rule_cases import answer

from reasoner.resources import rule_file, rules_dir
from reasoner.rule_engine import solve

EXAMPLES = rules_dir() / "examples"

# (rule file, example, options, expected answer sets as atom texts)
CASES = [
    pytest.param(
        "association",
        "three_truss_two_detections",
        True,
        {
            answer("assign(d1,truss1) assign(d2,truss2) outlier(d3)"),
            answer("assign(d1,truss2) assign(d2,truss3) outlier(d3)"),
        },
        id="association-two-hypotheses",
    ),
    pytest.param(
        "prediction",
        "three_truss_two_hypotheses",
        False,
        {
            answer("predicted(h1,truss3,825,965) predicted(h2,truss1,280,305)")
        },
        id="prediction-of-the-two-hypotheses",
    ),
    pytest.param(
        "neighbour",
        "neighbour_handover",
        False,
        {
            answer("outlier(d2) outlier(d4) outlier(d7) unexplained(d7) belongs(d2,plant1) "
                   "belongs(d4,plant3) fits(d2,plant1,p1_truss1) fits(d4,plant3,p3_truss2)")
        },
        id="neighbour-hand-over-in-a-three-plant-row",
    ),
]


@pytest.mark.parametrize(("rules", "example", "optimal_only", "expected"), CASES)
def test_example(
    rules: str, example: str, optimal_only: bool, expected: set[frozenset[str]]
) -> None:
    result = solve([rule_file(rules), EXAMPLES / f"{example}.lp"], [], optimal_only=optimal_only)
    assert result.messages == []
    assert {frozenset(map(str, model)) for model in result.models} == expected


@pytest.mark.parametrize(
    ("example", "expected"),
    [
        (
            "decide_after_scan",
            "continue plan(skill_b,h1,truss3) plan(skill_b,h2,truss1) "
            "target(h1,truss3,825,965) target(h2,truss1,280,305) next(skill_b,h2,truss1)",
        ),
        (
            "decide_after_empty_look",
            "refuted(h2,look1,truss1) concluded(h1) continue plan(skill_b,h1,truss3) "
            "next(skill_b,h1,truss3)",
        ),
    ],
)
def test_decide_example(example: str, expected: str) -> None:
    result = solve([rule_file("decide"), EXAMPLES / f"{example}.lp"], [])
    assert result.messages == [] and len(result.models) == 1
    assert answer(expected) <= set(map(str, result.models[0]))


def test_association_example_runs_with_the_clingo_command(tmp_path: Path) -> None:
    completed = subprocess.run(
        [
            sys.executable,
            "-m",
            "clingo",
            str(rule_file("association")),
            str(EXAMPLES / "three_truss_two_detections.lp"),
            "--opt-mode=optN",
            "0",
        ],
        capture_output=True,
        text=True,
        check=False,
        cwd=str(tmp_path),
    )
    assert "OPTIMUM FOUND" in completed.stdout
    assert "info:" not in completed.stderr and "warning:" not in completed.stderr
    assert "assign(d1,truss1) assign(d2,truss2)" in completed.stdout
