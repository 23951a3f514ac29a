"""reasoner.rule_engine: facts in, answer sets out, and loud failures for misspelt rules."""

from __future__ import annotations

import doctest
import os
import time
from pathlib import Path

import clingo
import pytest

from reasoner import rule_engine
from reasoner.errors import RuleError
from reasoner.resources import rule_file
from reasoner.rule_engine import (
    atoms,
    fact,
    parse_facts,
    read_facts,
    solve,
    write_facts,
)


def _rules(tmp_path: Path, text: str, name: str = "rules.lp") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_docstring_examples_run() -> None:
    outcome = doctest.testmod(rule_engine)
    assert outcome.attempted > 0
    assert outcome.failed == 0


def test_misspelt_input_predicate_raises_rule_error_naming_the_atom() -> None:
    facts = parse_facts("requird(truss1). concluded(h1). assoc(h1, d1, truss1).")
    with pytest.raises(RuleError, match=r"task\.lp:\d+:.*required\(T\)"):
        solve([rule_file("task")], facts)


def test_misspelt_predicate_in_a_rule_file_raises_rule_error_naming_file_and_atom(
    tmp_path: Path,
) -> None:
    rules = _rules(tmp_path, "done :- concluded(H), requried(T).\n")
    with pytest.raises(RuleError, match=r"rules\.lp:1:.*requried\(T\)"):
        solve([rules], [fact("concluded", "h1")])


def test_parse_error_raises_rule_error_with_file_and_line(tmp_path: Path) -> None:
    rules = _rules(tmp_path, "a.\nb :- c d.\n")
    with pytest.raises(RuleError, match=r"rules\.lp:2:"):
        solve([rules], [])


def test_missing_rule_file_raises_rule_error(tmp_path: Path) -> None:
    with pytest.raises(RuleError, match=r"nothing\.lp"):
        solve([tmp_path / "nothing.lp"], [])


def test_string_where_a_number_belongs_raises_rule_error() -> None:
    facts = parse_facts(
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 450). abs_range(t2, 480, 730). "
        'spacing(t1, t2, 180, 280). detection(d1, "360", 80). hypothesis(h, f). assoc(h, d1, t1).'
    )
    with pytest.raises(RuleError, match="operation undefined"):
        solve([rule_file("prediction")], facts)


def test_a_fact_must_be_an_atom() -> None:
    with pytest.raises(RuleError, match="not an atom"):
        solve([rule_file("task")], [clingo.Number(3)])


OPTIMISE = "1 { p(1..3) }. #minimize { 1, X : p(X) }. #show p/1.\n"


def test_optimal_only_enumerates_every_optimal_answer_set_and_nothing_else(tmp_path: Path) -> None:
    result = solve([_rules(tmp_path, OPTIMISE)], [], optimal_only=True)
    assert sorted(atoms(model, "p", 1) for model in result.models) == [[(1,)], [(2,)], [(3,)]]
    assert result.satisfiable
    assert result.exhausted


def test_without_optimal_only_the_improving_answer_sets_come_too(tmp_path: Path) -> None:
    # clingo starts from the empty answer set (atoms false first) and improves to the optimum
    rules = _rules(tmp_path, "{ p(1..3) }. #maximize { X, X : p(X) }. #show p/1.\n")
    result = solve([rules], [])
    sums = [sum(x for (x,) in atoms(model, "p", 1)) for model in result.models]
    assert len(sums) > 1 and sums == sorted(set(sums)) and sums[-1] == 6
    assert [atoms(m, "p", 1) for m in solve([rules], [], optimal_only=True).models] == [
        [(1,), (2,), (3,)]]


def test_max_models_stops_early_and_says_so(tmp_path: Path) -> None:
    result = solve([_rules(tmp_path, OPTIMISE)], [], optimal_only=True, max_models=2)
    assert len(result.models) == 2
    assert not result.exhausted


def test_optimal_only_keeps_every_answer_set_of_a_program_without_minimize(tmp_path: Path) -> None:
    result = solve([_rules(tmp_path, "{ a }. #show a/0.\n")], [], optimal_only=True)
    assert len(result.models) == 2


def test_project_merges_answer_sets_that_show_the_same(tmp_path: Path) -> None:
    rules = _rules(tmp_path, "{ a }. b. #show b/0.\n")
    assert len(solve([rules], []).models) == 2
    assert len(solve([rules], [], project=True).models) == 1


def test_unsatisfiable_rules_give_no_answer_set(tmp_path: Path) -> None:
    result = solve([_rules(tmp_path, "a. :- a.\n")], [])
    assert result.models == []
    assert not result.satisfiable
    assert result.exhausted


def test_statistics_count_the_ground_rules() -> None:
    facts = parse_facts("required(t1). concluded(h1). assoc(h1, d1, t1).")
    result = solve([rule_file("task")], facts, statistics=True)
    assert result.stats.rules is not None and result.stats.rules > 0
    assert result.stats.ground_seconds > 0
    assert solve([rule_file("task")], facts).stats.rules is None


def test_facts_from_python_values_reach_the_rules_as_strings_and_numbers() -> None:
    facts = [
        fact("truss", "https://x/truss1", 1),
        fact("abs_range", "https://x/truss1", 300, 450),
        fact("detection", "https://x/d1", 360, 80),
    ]
    result = solve([rule_file("association")], facts, optimal_only=True)
    assert [atoms(model, "assign", 2) for model in result.models] == [
        [("https://x/d1", "https://x/truss1")]
    ]


def test_bool_is_no_fact_argument() -> None:
    with pytest.raises(TypeError):
        fact("flag", True)


def test_written_facts_read_back_the_same(tmp_path: Path) -> None:
    facts = [fact("detection", 'https://x/d"1', 360, -80), fact("truss", clingo.Function("t1"), 1)]
    path = tmp_path / "facts.lp"
    write_facts(path, facts)
    assert sorted(read_facts(path)) == sorted(facts)


@pytest.mark.parametrize("text", ["a :- b.", "{ a }.", "a :- not b. b :- not a."])
def test_parse_facts_rejects_anything_but_facts(text: str) -> None:
    with pytest.raises(RuleError, match="more than facts"):
        parse_facts(text)


def test_a_solve_past_its_time_bound_stops_and_says_so(tmp_path: Path) -> None:
    # 2^40 answer sets: enumerating them all would take far longer than the bound
    rules = _rules(tmp_path, "{ p(1..40) }.\n#show p/1.")
    result = solve([rules], [], timeout=0.2)
    assert result.timed_out and not result.exhausted
    assert result.stats.ground_seconds + result.stats.solve_seconds < 2.0
    assert len(result.models) > 0  # what was found by then is kept, and marked as partial


def test_a_solve_within_its_time_bound_is_exhausted(tmp_path: Path) -> None:
    rules = _rules(tmp_path, "{ p(1..3) }.\n#show p/1.")
    result = solve([rules], [], timeout=5.0)
    assert not result.timed_out and result.exhausted and len(result.models) == 8



def _settle(*paths: Path, age: float = 3600.0) -> None:
    """Date the files back (by ``age`` s), as a rule file that was not just written is."""
    then = time.time() - age
    for path in paths:
        os.utime(path, (then, then))


def test_a_settled_rule_file_is_parsed_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    rules = _rules(tmp_path, "q :- p.\n#defined p/0.\n")
    _settle(rules)
    calls: list[object] = []
    parse = rule_engine.ast.parse_files
    monkeypatch.setattr(rule_engine.ast, "parse_files",
                        lambda *args, **kwargs: calls.append(args) or parse(*args, **kwargs))
    for _ in range(3):
        solve([rules], [fact("p")])
    assert len(calls) == 1


def test_a_rule_file_just_written_is_parsed_every_time(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # its stamp cannot tell a change that comes within the same clock tick
    rules = _rules(tmp_path, "q :- p.\n#defined p/0.\n")
    calls: list[object] = []
    parse = rule_engine.ast.parse_files
    monkeypatch.setattr(rule_engine.ast, "parse_files",
                        lambda *args, **kwargs: calls.append(args) or parse(*args, **kwargs))
    for _ in range(3):
        solve([rules], [fact("p")])
    assert len(calls) == 3


def test_a_rule_file_changed_on_disk_is_read_again(tmp_path: Path) -> None:
    # a change to the file or to a file it includes shows in the next solve
    part = _rules(tmp_path, "p(1).\n", "part.lp")
    rules = _rules(tmp_path, '#include "part.lp".\nq(X) :- p(X).\n#show q/1.\n')
    _settle(part, rules)
    assert atoms(solve([rules], []).models[0], "q", 1) == [(1,)]
    part.write_text("p(2).\n", encoding="utf-8")
    _settle(part, age=1800.0)
    assert atoms(solve([rules], []).models[0], "q", 1) == [(2,)]
    rules.write_text('#include "part.lp".\nq(X + 1) :- p(X).\n#show q/1.\n', encoding="utf-8")
    _settle(rules, age=1800.0)
    assert atoms(solve([rules], []).models[0], "q", 1) == [(3,)]


def test_parser_warnings_come_with_every_solve(tmp_path: Path) -> None:
    part = _rules(tmp_path, "p.\n", "part.lp")
    rules = _rules(tmp_path, '#include "part.lp".\n#include "part.lp".\n')
    _settle(part, rules)
    first, second = solve([rules], []), solve([rules], [])
    assert first.messages and first.messages == second.messages


def test_an_included_file_without_statements_is_watched_too(tmp_path: Path) -> None:
    part = _rules(tmp_path, "", "part.lp")
    rules = _rules(tmp_path, '#include "part.lp".\n#defined p/0.\n#show p/0.\n')
    _settle(part, rules)
    assert solve([rules], []).models == [frozenset()]
    part.write_text("p.\n", encoding="utf-8")
    _settle(part, age=1800.0)
    assert atoms(solve([rules], []).models[0], "p", 0) == [()]
