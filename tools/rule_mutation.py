"""Rule-mutation check: is every rule of ``rules/*.lp`` load-bearing?

For each rule (constraints and ``#minimize`` included) of each rule file, make mutants:

- *neutralise*: the body is made false (a literal ``mutant_off`` that nothing derives), with the
  head kept ``#defined`` so the program still grounds without clingo's "atom does not occur in any
  rule head" message;
- *drop comparison*: each comparison literal of the body left out, one at a time;
- *drop tolerance*: each tolerance operand (``+ Tol``, ``- Tol``, ``+ K``, ``-Tol``) left out, one
  at a time (``Lo - Tol`` becomes ``Lo``).

Each mutant is the original file with the rule's text replaced by the mutated rule as clingo
prints it, so comments and ``#include``s stay. It runs the rule tests and the query-machine tests
on a copy of ``rules/`` holding the mutated file (``HYPOGRAPH_RULES``, see
``reasoner/resources.py``). A mutant is *killed* when a test fails; a kill where every failing
test failed on a clingo error (a RuleError or a clingo message) is counted apart, as weaker. A
mutant no test kills *survives*, unless ``tools/rule_mutation_equivalent.txt`` lists it as
equivalent (it derives the same atoms on every input), with a reason.

    python tools/rule_mutation.py --jobs 2              # every mutant; exit 1 on a survivor
    python tools/rule_mutation.py --list                # the mutants, without running them
    python tools/rule_mutation.py --files rules/task.lp --markdown mutants.md
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from clingo import Number
from clingo import ast as A

ROOT = Path(__file__).resolve().parent.parent
RULES = ROOT / "rules"
EQUIVALENT_FILE = Path(__file__).resolve().parent / "rule_mutation_equivalent.txt"
TESTS = ("tests/rules", "tests/reasoner/test_query_machine.py", "tests/reasoner/test_association.py")
OFF = "mutant_off"

# Variables that name a tolerance: an operand ``+ Tol`` or ``- K`` widens a range.
TOLERANCE_NAME = re.compile(r"^(Tol\w*|K\d*|Slack\w*)$")
# Text of a failure caused by clingo rejecting the program rather than by a wrong answer.
ERROR_MARKERS = ("RuleError", "info:", "warning:", "unsafe variables", "not occur in any rule head",
                 "operation undefined", "cannot ground", "cannot load rule file")


@dataclass(frozen=True)
class Mutant:
    """One mutated rule file."""

    file: str        # the rule file's name, e.g. "association.lp"
    line: int        # the rule's first line in the original file
    rule: str        # the original rule as clingo prints it
    mutation: str    # "neutralise", "drop `X < Y`", "`(Lo-Tol)` -> `Lo`"
    text: str = field(repr=False)   # the whole mutated file

    @property
    def key(self) -> tuple[str, str, str]:
        """What an equivalence entry names: stable while the rule's text stays the same."""
        return (self.file, self.rule, self.mutation)

    def where(self) -> str:
        return f"{self.file}:{self.line}"


# --- generating mutants ----------------------------------------------------------------------

def _offset(lines: list[bytes], position: A.Position) -> int:
    """Byte offset of a clingo position (1-based line and byte column) in the file."""
    return sum(len(line) for line in lines[: position.line - 1]) + position.column - 1


def _off_literal(location: A.Location) -> A.AST:
    return A.Literal(location, A.Sign.NoSign,
                     A.SymbolicAtom(A.Function(location, OFF, [], 0)))


def _head_signatures(head: A.AST) -> set[tuple[str, int]]:
    """The predicates a rule head defines."""
    literals: list[A.AST] = []
    if head.ast_type == A.ASTType.Literal:
        literals = [head]
    elif head.ast_type in (A.ASTType.Aggregate, A.ASTType.Disjunction):
        literals = [element.literal for element in head.elements]
    elif head.ast_type == A.ASTType.HeadAggregate:
        literals = [element.condition.literal for element in head.elements]
    signatures = set()
    for literal in literals:
        atom = literal.atom
        if atom.ast_type != A.ASTType.SymbolicAtom:
            continue
        symbol = atom.symbol
        if symbol.ast_type == A.ASTType.Function:
            signatures.add((symbol.name, len(symbol.arguments)))
        elif symbol.ast_type == A.ASTType.SymbolicTerm and symbol.symbol.type.name == "Function":
            signatures.add((symbol.symbol.name, len(symbol.symbol.arguments)))
    return signatures


def _is_tolerance(term: A.AST) -> bool:
    return term.ast_type == A.ASTType.Variable and bool(TOLERANCE_NAME.match(term.name))


class _ToleranceDropper(A.Transformer):
    """Replace the ``target``-th tolerance operand of a rule (counting from 0); record them all."""

    def __init__(self, target: int) -> None:
        self.target = target
        self.found: list[str] = []

    def _hit(self, node: A.AST, replacement: A.AST) -> A.AST:
        index = len(self.found)
        self.found.append(f"`{node}` -> `{replacement}`")
        return replacement if index == self.target else node

    def visit_BinaryOperation(self, node: A.AST) -> A.AST:
        node = node.update(**self.visit_children(node))
        if node.operator_type in (A.BinaryOperator.Plus, A.BinaryOperator.Minus):
            if _is_tolerance(node.right):
                return self._hit(node, node.left)
            if node.operator_type == A.BinaryOperator.Plus and _is_tolerance(node.left):
                return self._hit(node, node.right)
        return node

    def visit_UnaryOperation(self, node: A.AST) -> A.AST:
        node = node.update(**self.visit_children(node))
        if node.operator_type == A.UnaryOperator.Minus and _is_tolerance(node.argument):
            return self._hit(node, A.SymbolicTerm(node.location, Number(0)))
        return node


def _rule_mutations(rule: A.AST) -> list[tuple[str, str, set[tuple[str, int]]]]:
    """(mutation, mutated rule text, predicates to keep #defined) for one rule."""
    location = rule.location
    mutations = [("neutralise", str(rule.update(body=[*rule.body, _off_literal(location)])),
                  _head_signatures(rule.head))]
    for index, literal in enumerate(rule.body):
        if literal.ast_type == A.ASTType.Literal and literal.atom.ast_type == A.ASTType.Comparison:
            body = [*rule.body[:index], *rule.body[index + 1:]]
            mutations.append((f"drop `{literal}`", str(rule.update(body=body)), set()))
    count = _ToleranceDropper(-1)
    count(rule)
    for index, description in enumerate(count.found):
        mutations.append((description, str(_ToleranceDropper(index)(rule)), set()))
    # The same text twice (e.g. one comparison written twice) is one mutant.
    seen: dict[str, int] = {}
    unique = []
    for mutation, text, signatures in mutations:
        seen[mutation] = seen.get(mutation, 0) + 1
        label = mutation if seen[mutation] == 1 else f"{mutation} (#{seen[mutation]})"
        unique.append((label, text, signatures))
    return unique


_DIRECTIVE = re.compile(rb"#(minimize|maximize)\s*\{.*?\}\s*\.", re.DOTALL)


def mutants_of(path: Path) -> list[Mutant]:
    """Every mutant of one rule file."""
    data = path.read_bytes()
    lines = data.splitlines(keepends=True)
    statements: list[A.AST] = []
    A.parse_files([str(path)], statements.append)
    own = [s for s in statements
           if Path(s.location.begin.filename).resolve() == path.resolve()]

    # (start, end, first line, original text, [(mutation, replacement, signatures)])
    spans: list[tuple[int, int, int, str, list[tuple[str, str, set[tuple[str, int]]]]]] = []
    for statement in own:
        if statement.ast_type == A.ASTType.Rule:
            start = _offset(lines, statement.location.begin)
            end = _offset(lines, statement.location.end)
            spans.append((start, end, statement.location.begin.line, str(statement),
                          _rule_mutations(statement)))
    # A #minimize directive is parsed into one weak constraint per element, located inside the
    # braces: neutralise the whole directive, written back as its weak constraints.
    minimizes = [s for s in own if s.ast_type == A.ASTType.Minimize]
    for match in _DIRECTIVE.finditer(data):
        inside = [m for m in minimizes
                  if match.start() <= _offset(lines, m.location.begin) < match.end()]
        if not inside:
            continue
        original = " ".join(str(m) for m in inside)
        off = " ".join(str(m.update(body=[*m.body, _off_literal(m.location)])) for m in inside)
        line = data[: match.start()].count(b"\n") + 1
        spans.append((match.start(), match.end(), line, original, [("neutralise", off, set())]))
        minimizes = [m for m in minimizes if m not in inside]
    for statement in minimizes:   # weak constraints written as :~
        start = _offset(lines, statement.location.begin)
        end = _offset(lines, statement.location.end)
        off = str(statement.update(body=[*statement.body, _off_literal(statement.location)]))
        spans.append((start, end, statement.location.begin.line, str(statement),
                      [("neutralise", off, set())]))

    mutants = []
    for start, end, line, original, mutations in sorted(spans, key=lambda s: s[0]):
        for mutation, replacement, signatures in mutations:
            defined = "".join(f"#defined {name}/{arity}.\n" for name, arity in sorted(signatures))
            if mutation == "neutralise":
                defined = f"#defined {OFF}/0.\n" + defined
            text = (data[:start] + replacement.encode() + data[end:]).decode()
            if defined:
                text = text.rstrip("\n") + "\n\n% mutant: keep the neutralised rule's atoms defined\n"
                text += defined
            mutants.append(Mutant(path.name, line, original, mutation, text))
    return mutants


def rule_files(files: str | None) -> list[Path]:
    """The rule files to mutate: those named (comma-separated) or every ``rules/*.lp``."""
    if not files:
        return sorted(RULES.glob("*.lp"))
    paths = [Path(f.strip()) for f in files.split(",") if f.strip()]
    return [p if p.is_absolute() else (Path.cwd() / p).resolve() for p in paths]


# --- equivalent mutants ----------------------------------------------------------------------

@dataclass(frozen=True)
class Equivalent:
    file: str
    rule: str
    mutation: str
    reason: str


def read_equivalents(path: Path = EQUIVALENT_FILE) -> dict[tuple[str, str, str], Equivalent]:
    """The mutants listed as equivalent: blocks of ``file:``, ``rule:``, ``mutation:``, ``reason:``
    lines separated by blank lines (``#`` starts a comment line)."""
    if not path.is_file():
        return {}
    entries: dict[tuple[str, str, str], Equivalent] = {}
    block: dict[str, str] = {}

    def close() -> None:
        if not block:
            return
        missing = {"file", "rule", "mutation", "reason"} - set(block)
        if missing:
            raise SystemExit(f"{path}: an entry lacks {', '.join(sorted(missing))}: {block}")
        entry = Equivalent(block["file"], block["rule"], block["mutation"], block["reason"])
        entries[(entry.file, entry.rule, entry.mutation)] = entry
        block.clear()

    for raw in path.read_text(encoding="utf-8").splitlines():
        if raw.startswith("#"):
            continue
        if not raw.strip():
            close()
            continue
        key, sep, value = raw.partition(":")
        if sep and key.strip() in ("file", "rule", "mutation", "reason"):
            block[key.strip()] = value.strip()
        elif block:   # a continuation of the previous value
            last = list(block)[-1]
            block[last] += " " + raw.strip()
        else:
            raise SystemExit(f"{path}: cannot read the line {raw!r}")
    close()
    return entries


# --- running mutants -------------------------------------------------------------------------

@dataclass
class Outcome:
    mutant: Mutant
    status: str                 # killed, error, timeout, survived, equivalent, baseline
    by: str = ""                # the first test that failed
    seconds: float = 0.0
    reason: str = ""            # for equivalent mutants


def _includers(name: str) -> set[str]:
    """The rule files that #include ``name``, directly or not."""
    include = re.compile(r'#include\s+"([^"]+)"')
    parents = {p.name: set(include.findall(p.read_text(encoding="utf-8")))
               for p in RULES.glob("*.lp")}
    found: set[str] = set()
    todo = [name]
    while todo:
        child = todo.pop()
        for parent, children in parents.items():
            if child in children and parent not in found:
                found.add(parent)
                todo.append(parent)
    return found


def tests_for(name: str) -> list[str]:
    """The tests to run, those of the mutated file and of the files including it first."""
    files: list[str] = []
    for entry in TESTS:
        path = ROOT / entry
        files += sorted(str(p.relative_to(ROOT)) for p in path.glob("test_*.py")) \
            if path.is_dir() else [entry]
    stems = [Path(name).stem, *sorted(Path(n).stem for n in _includers(name))]
    first = [f for stem in stems for f in files if Path(f).name == f"test_{stem}_lp.py"]
    return first + [f for f in files if f not in first]


def _failures(report: Path) -> list[tuple[str, str]]:
    """(test id, failure text) of each failed test in a JUnit XML report."""
    if not report.is_file():
        return []
    failures = []
    for case in ET.parse(report).getroot().iter("testcase"):
        for problem in (*case.findall("failure"), *case.findall("error")):
            name = f"{case.get('classname', '')}::{case.get('name', '')}"
            failures.append((name, f"{problem.get('message', '')}\n{problem.text or ''}"))
    return failures


def _is_error(text: str) -> bool:
    return any(marker in text for marker in ERROR_MARKERS)


def _pytest(rules: Path, tests: Sequence[str], report: Path, *, stop_first: bool,
            timeout: float) -> tuple[int | None, list[tuple[str, str]], str]:
    """Run the tests on the rule folder ``rules``: (exit code or None on timeout, failures, output)."""
    env = {**os.environ, "HYPOGRAPH_RULES": str(rules)}
    command = [sys.executable, "-m", "pytest", *tests, "-q", "-p", "no:cacheprovider",
               f"--junitxml={report}", "--no-header", "-o", "junit_logging=no"]
    if stop_first:
        command.append("-x")
    report.unlink(missing_ok=True)
    # A session of its own, so that a timeout also ends what the tests started (a clingo process).
    with subprocess.Popen(command, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, start_new_session=True) as process:
        try:
            output, _ = process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
            return None, [], ""
    return process.returncode, _failures(report), output


def run_mutant(mutant: Mutant, timeout: float) -> Outcome:
    """Run the tests on a copy of ``rules/`` holding the mutated file."""
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="rule-mutant-") as tmp:
        rules = Path(tmp) / "rules"
        shutil.copytree(RULES, rules)
        (rules / mutant.file).write_text(mutant.text, encoding="utf-8")
        tests = tests_for(mutant.file)
        report = Path(tmp) / "report.xml"
        code, failures, output = _pytest(rules, tests, report, stop_first=True, timeout=timeout)
        if code is None:
            return Outcome(mutant, "timeout", f"(no result within {timeout:.0f} s)",
                           time.perf_counter() - start)
        if code == 0:
            return Outcome(mutant, "survived", seconds=time.perf_counter() - start)
        if not failures:   # collection failed, or pytest itself did
            tail = output.strip().splitlines()[-1:] or ["pytest failed"]
            status = "error" if _is_error(output) else "killed"
            return Outcome(mutant, status, tail[0], time.perf_counter() - start)
        by = failures[0][0]
        if not _is_error(failures[0][1]):
            return Outcome(mutant, "killed", by, time.perf_counter() - start)
        # The first failure is a clingo error: does any test notice a wrong answer instead?
        code, failures, _ = _pytest(rules, tests, report, stop_first=False, timeout=timeout)
        answer_failures = [name for name, text in failures if not _is_error(text)]
        if answer_failures:
            return Outcome(mutant, "killed", answer_failures[0], time.perf_counter() - start)
        return Outcome(mutant, "error", by, time.perf_counter() - start)


def run_baseline(timeout: float) -> tuple[bool, float, str]:
    """Whether the tests pass on an unmutated copy of the rules, and how long they take."""
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="rule-mutant-") as tmp:
        rules = Path(tmp) / "rules"
        shutil.copytree(RULES, rules)
        code, failures, output = _pytest(rules, tests_for("none.lp"), Path(tmp) / "report.xml",
                                         stop_first=True, timeout=timeout)
    detail = failures[0][0] if failures else output.strip()[-2000:]
    return code == 0, time.perf_counter() - start, detail


# --- reporting -------------------------------------------------------------------------------

LABEL = {"killed": "killed", "error": "killed only by an error", "timeout": "killed (timeout)",
         "survived": "SURVIVED", "equivalent": "equivalent"}


def summary(outcomes: Sequence[Outcome]) -> dict[str, int]:
    """The counts of the table."""
    count = {status: sum(o.status == status for o in outcomes) for status in LABEL}
    return {
        "mutants": len(outcomes),
        "killed": count["killed"] + count["error"] + count["timeout"],
        "killed only by an error": count["error"],
        "killed by a timeout": count["timeout"],
        "equivalent": count["equivalent"],
        "surviving": count["survived"],
    }


def markdown(outcomes: Sequence[Outcome], stale: Iterable[Equivalent], seconds: float) -> str:
    """The report as Markdown: the table, then each survivor, equivalent and weak kill."""
    counts = summary(outcomes)
    out = ["# Rule mutants", "",
           "| " + " | ".join(counts) + " |", "|" + "---|" * len(counts),
           "| " + " | ".join(str(v) for v in counts.values()) + " |", "",
           f"Run time: {seconds:.0f} s.", ""]
    for status, title in (("survived", "Surviving mutants"), ("equivalent", "Equivalent mutants"),
                          ("error", "Killed only by a clingo error"),
                          ("timeout", "Killed by the timeout")):
        chosen = [o for o in outcomes if o.status == status]
        if not chosen:
            continue
        out += [f"## {title}", ""]
        for o in chosen:
            extra = f" — {o.reason}" if o.reason else (f" — by `{o.by}`" if o.by else "")
            out.append(f"- `{o.mutant.where()}` {o.mutant.mutation} in `{o.mutant.rule}`{extra}")
        out.append("")
    stale = list(stale)
    if stale:
        out += ["## Equivalence entries that match no surviving mutant", ""]
        out += [f"- `{e.file}` {e.mutation} in `{e.rule}`" for e in stale]
        out.append("")
    out += ["## Every mutant", "", "| where | mutation | outcome | first failing test |",
            "|---|---|---|---|"]
    for o in outcomes:
        mutation = o.mutant.mutation.replace("|", "\\|")
        out.append(f"| {o.mutant.where()} | {mutation} | {LABEL[o.status]} | {o.by} |")
    return "\n".join(out) + "\n"


def print_table(counts: dict[str, int]) -> None:
    width = max(len(k) for k in counts)
    print("\n" + "-" * (width + 8))
    for key, value in counts.items():
        print(f"{key:<{width}}  {value:>5}")
    print("-" * (width + 8))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Mutate each rule of rules/*.lp (neutralise it, drop each comparison and "
                    "tolerance term) and run the rule and query-machine tests on each mutant; "
                    "report every mutant no test kills. Exit 1 if one survives unexplained.")
    parser.add_argument("--jobs", type=int, default=1, help="mutants run at once (default 1)")
    parser.add_argument("--files", help="comma-separated rule files (default: rules/*.lp)")
    parser.add_argument("--list", action="store_true", help="print the mutants, run nothing")
    parser.add_argument("--markdown", type=Path, metavar="FILE", help="also write a report")
    parser.add_argument("--timeout", type=float, default=0,
                        help="seconds before a mutant's tests count as killed by a timeout "
                             "(default: ten times the unmutated run, at least 60)")
    parser.add_argument("--show", metavar="FILE:LINE",
                        help="print the mutated files of the rule at FILE:LINE, run nothing")
    args = parser.parse_args(argv)

    mutants = [m for path in rule_files(args.files) for m in mutants_of(path)]
    equivalents = read_equivalents()
    if args.list:
        for m in mutants:
            mark = "  [equivalent]" if m.key in equivalents else ""
            print(f"{m.where():<20} {m.mutation:<40} {m.rule}{mark}")
        print(f"{len(mutants)} mutants")
        return 0
    if args.show:
        for m in mutants:
            if m.where() == args.show:
                print(f"% ---- {m.where()} {m.mutation}\n{m.text}")
        return 0

    start = time.perf_counter()
    ok, baseline, detail = run_baseline(timeout=600)
    if not ok:
        print(f"the tests fail on the unmutated rules: {detail}", file=sys.stderr)
        return 2
    timeout = args.timeout or max(60.0, 10 * baseline)
    print(f"{len(mutants)} mutants; the tests take {baseline:.1f} s on the unmutated rules",
          flush=True)

    done = 0

    def one(mutant: Mutant) -> Outcome:
        outcome = run_mutant(mutant, timeout)
        entry = equivalents.get(mutant.key)
        if entry and outcome.status == "survived":
            outcome.status, outcome.reason = "equivalent", entry.reason
        return outcome

    def report(outcome: Outcome) -> None:
        nonlocal done
        done += 1
        m = outcome.mutant
        note = outcome.reason or outcome.by
        print(f"[{done}/{len(mutants)}] {LABEL[outcome.status]:<24} {m.where():<18} "
              f"{m.mutation}  ({outcome.seconds:.1f} s) {note}", flush=True)

    outcomes = _map(one, mutants, args.jobs, report)
    seconds = time.perf_counter() - start
    used = {o.mutant.key for o in outcomes if o.status == "equivalent"}
    mutated = {m.file for m in mutants}
    stale = [e for key, e in equivalents.items() if e.file in mutated and key not in used]

    for o in outcomes:
        if o.status == "survived":
            print(f"SURVIVED {o.mutant.where()}: {o.mutant.mutation} in {o.mutant.rule}")
    for e in stale:
        print(f"note: equivalence entry matches no surviving mutant: {e.file} {e.mutation} "
              f"in {e.rule}")
    counts = summary(outcomes)
    print_table(counts)
    print(f"run time {seconds:.0f} s with {args.jobs} job(s)")
    if args.markdown:
        args.markdown.write_text(markdown(outcomes, stale, seconds), encoding="utf-8")
    return 1 if counts["surviving"] else 0


def _map(function: Callable[[Mutant], Outcome], mutants: Sequence[Mutant], jobs: int,
         report: Callable[[Outcome], None]) -> list[Outcome]:
    """``function`` over the mutants, ``jobs`` at a time, reporting each outcome as it comes."""
    results: dict[int, Outcome] = {}
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = {pool.submit(function, m): i for i, m in enumerate(mutants)}
        for future in as_completed(futures):
            outcome = future.result()
            results[futures[future]] = outcome
            report(outcome)
    return [results[i] for i in range(len(mutants))]


if __name__ == "__main__":
    sys.exit(main())
