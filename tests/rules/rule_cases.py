"""Helpers for rule tests: run rule files on the facts of a case, read the answer sets as text.

A case is a plant from ``data/`` (or none) plus a few lines of facts. :func:`run` fails the test
on any clingo message, so a warning in a rule file is as visible as a wrong answer. (A module of
its own rather than conftest.py, so that test files can import it by a name no other folder uses.)
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from reasoner.resources import rule_file
from reasoner.rule_engine import SolveResult, parse_facts, solve

DATA = Path(__file__).parent / "data"


def case_text(plant: str | None, facts: str = "") -> str:
    """The facts of a case: the plant file ``data/PLANT.lp`` (if any) followed by ``facts``."""
    prefix = (DATA / f"{plant}.lp").read_text(encoding="utf-8") if plant else ""
    return prefix + "\n" + facts


def run(
    rules: str | Sequence[str],
    plant: str | None,
    facts: str = "",
    *,
    optimal_only: bool = False,
    max_models: int = 0,
) -> SolveResult:
    """Solve rule files (by name, e.g. ``"association"``) on a case; fail on any clingo message."""
    names = [rules] if isinstance(rules, str) else list(rules)
    result = solve(
        [rule_file(name) for name in names],
        parse_facts(case_text(plant, facts)),
        optimal_only=optimal_only,
        max_models=max_models,
    )
    assert result.messages == [], result.messages
    return result


def answer(text: str) -> frozenset[str]:
    """An expected answer set written as atoms separated by blanks, e.g. ``"assign(d1,t1) done"``."""
    return frozenset(text.split())


def answers(result: SolveResult, *names: str) -> set[frozenset[str]]:
    """Every answer set as a set of atom texts, keeping only the predicates ``names`` if given."""
    return {
        frozenset(str(atom) for atom in model if not names or atom.name in names)
        for model in result.models
    }


def in_all(result: SolveResult) -> frozenset[str]:
    """The atoms (as text) true in every answer set."""
    models = [frozenset(str(atom) for atom in model) for model in result.models]
    return frozenset.intersection(*models) if models else frozenset()


def in_any(result: SolveResult) -> frozenset[str]:
    """The atoms (as text) true in some answer set."""
    return frozenset(str(atom) for model in result.models for atom in model)
