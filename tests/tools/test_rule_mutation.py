"""tools/rule_mutation.py: the mutants of a rule file, and that each still grounds."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import clingo
import pytest

TOOL = Path(__file__).resolve().parents[2] / "tools" / "rule_mutation.py"

PART = """\
% part.lp - included: its rules are not mutated with the including file's.
lim(300, 450).
"""
RULES = """\
% tiny.lp - a detection is ok if its height lies in the limits, widened by the tolerance.
#include "part.lp".
#defined tolerance/1.
#defined det/2.

tol(Tol) :- Tol = #max { X : tolerance(X) ; 0 }.
ok(D) :- det(D, Z), lim(Lo, Hi), tol(Tol),
    Z >= Lo - Tol, Z <= Hi + Tol.   % a comment inside the text span of no rule
bad :- det(_, Z), Z < 0.
:- bad.
#minimize { 1, D : ok(D) }.
#show ok/1.
"""


@pytest.fixture(scope="module")
def tool() -> ModuleType:
    spec = importlib.util.spec_from_file_location("rule_mutation", TOOL)
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    sys.modules["rule_mutation"] = module   # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    (tmp_path / "part.lp").write_text(PART)
    path = tmp_path / "tiny.lp"
    path.write_text(RULES)
    return path


def _solve(path: Path, facts: str) -> tuple[list[str], set[str] | None]:
    """(clingo's messages, the shown atoms of the last optimal answer set or None) of a file."""
    messages: list[str] = []
    control = clingo.Control(["--opt-mode=optN"], logger=lambda _, m: messages.append(m))
    control.load(str(path))
    control.add("base", [], facts)
    control.ground([("base", [])])
    shown: set[str] | None = None
    with control.solve(yield_=True) as handle:
        for model in handle:
            shown = {str(s) for s in model.symbols(shown=True)}
    return messages, shown


def test_every_rule_comparison_and_tolerance_term_of_the_file_itself_is_found(
    tool: ModuleType, tiny: Path
) -> None:
    found = {(m.line, m.mutation) for m in tool.mutants_of(tiny)}
    assert found == {
        (6, "neutralise"),
        (7, "neutralise"),
        (7, "drop `Z >= (Lo-Tol)`"),
        (7, "drop `Z <= (Hi+Tol)`"),
        (7, "`(Lo-Tol)` -> `Lo`"),
        (7, "`(Hi+Tol)` -> `Hi`"),
        (9, "neutralise"),
        (9, "drop `Z < 0`"),
        (10, "neutralise"),
        (11, "neutralise"),   # the #minimize directive
    }   # nothing of part.lp, #include, #defined or #show


def test_each_mutant_keeps_the_rest_of_the_file_and_grounds_without_a_message(
    tool: ModuleType, tiny: Path
) -> None:
    for mutant in tool.mutants_of(tiny):
        assert "% a comment inside" in mutant.text and '#include "part.lp".' in mutant.text
        tiny.write_text(mutant.text)
        messages, _ = _solve(tiny, "det(d1, 310).")
        assert messages == [], (mutant.mutation, mutant.text)


@pytest.mark.parametrize(
    ("line", "mutation", "facts", "original", "mutated"),
    [
        (7, "neutralise", "det(d1, 310).", {"ok(d1)"}, set()),
        (7, "`(Lo-Tol)` -> `Lo`", "det(d1, 290). tolerance(20).", {"ok(d1)"}, set()),
        (7, "drop `Z <= (Hi+Tol)`", "det(d1, 900).", set(), {"ok(d1)"}),
        (11, "neutralise", "", set(), set()),
    ],
)
def test_a_mutant_changes_what_the_rules_derive(
    tool: ModuleType, tiny: Path, line: int, mutation: str, facts: str,
    original: set[str], mutated: set[str],
) -> None:
    assert _solve(tiny, facts)[1] == original
    (mutant,) = [m for m in tool.mutants_of(tiny) if (m.line, m.mutation) == (line, mutation)]
    tiny.write_text(mutant.text)
    assert _solve(tiny, facts)[1] == mutated


def test_the_neutralised_constraint_no_longer_forbids(tool: ModuleType, tiny: Path) -> None:
    assert _solve(tiny, "det(d1, -5).")[1] is None
    (mutant,) = [m for m in tool.mutants_of(tiny) if (m.line, m.mutation) == (10, "neutralise")]
    tiny.write_text(mutant.text)
    assert _solve(tiny, "det(d1, -5).")[1] == set()


def test_equivalence_entries_are_read_by_file_rule_and_mutation(
    tool: ModuleType, tiny: Path, tmp_path: Path
) -> None:
    (mutant,) = [m for m in tool.mutants_of(tiny) if m.mutation == "drop `Z < 0`"]
    listed = tmp_path / "equivalent.txt"
    listed.write_text(
        "# a comment\n\n"
        f"file: tiny.lp\nrule: {mutant.rule}\nmutation: drop `Z < 0`\n"
        "reason: a height is never negative,\n  so bad never holds\n"
    )
    entries = tool.read_equivalents(listed)
    assert entries[mutant.key].reason == "a height is never negative, so bad never holds"


def test_the_tests_of_the_mutated_file_and_of_the_files_including_it_run_first(
    tool: ModuleType,
) -> None:
    files = tool.tests_for("evidence.lp")   # included by association and hypotheses (decide)
    first = {"tests/rules/test_association_lp.py", "tests/rules/test_hypotheses_lp.py",
             "tests/rules/test_decide_lp.py"}
    assert set(files[: len(first)]) == first
    assert len(files) == len(set(files)) and "tests/reasoner/test_query_machine.py" in files
