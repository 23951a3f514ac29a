"""Run the clingo rule files on facts built from Python values.

Python never writes rule text: :func:`fact` turns values into clingo symbols, :func:`solve` hands
them to the grounder through the clingo backend together with the rule files from ``rules/``,
and :func:`atoms` turns the shown atoms of each answer set back into plain values. A rule that
reads an atom nothing defines (clingo's "atom does not occur in any rule head") raises
:class:`~reasoner.errors.RuleError`: that is how a misspelt predicate shows up.

Example:
    >>> from reasoner.resources import rule_file
    >>> facts = [
    ...     fact("required", "truss1"),
    ...     fact("concluded", "h1"),
    ...     fact("assoc", "h1", "d1", "truss1"),
    ... ]
    >>> result = solve([rule_file("task")], facts)
    >>> atoms(result.models[0], "done_with", 1)
    [('h1',)]
"""

from __future__ import annotations

import logging
import os
import re
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import clingo
from clingo import ast

from reasoner.errors import RuleError
from reasoner.watchdog import WATCHDOG

_log = logging.getLogger(__name__)

Term = int | str | clingo.Symbol
"""A fact argument: ``int`` becomes a clingo Number, ``str`` a String, a Symbol stays as is."""

Value = int | str
"""An atom argument read back: Number as ``int``, String or constant as ``str``."""

Fact = clingo.Symbol
"""A fact handed to the rules, or an atom of an answer set (build one with :func:`fact`)."""

AnswerSet = frozenset[clingo.Symbol]
"""The shown atoms of one answer set (read them with :func:`atoms`)."""

# Messages that mean rules were read or grounded other than written; they fail the run.
_FATAL = frozenset({clingo.MessageCode.AtomUndefined, clingo.MessageCode.OperationUndefined})


@dataclass(frozen=True)
class SolveStats:
    """How long a :func:`solve` call took, and how big the ground program was.

    Attributes:
        ground_seconds: wall time to load the rule files and ground them with the facts.
        solve_seconds: wall time to enumerate the answer sets.
        rules: ground rules handed to the solver; ``None`` unless ``statistics=True``.
    """

    ground_seconds: float
    solve_seconds: float
    rules: int | None = None


@dataclass(frozen=True)
class SolveResult:
    """The answer sets of one :func:`solve` call.

    Attributes:
        models: the shown atoms of each answer set, in the order clingo found them.
        satisfiable: whether the program has an answer set at all.
        exhausted: whether every answer set was enumerated (False when stopped by max_models).
        stats: timing and size of the run.
        messages: clingo warnings that did not stop the run, one line each.
        timed_out: the time bound ran out before the search ended: ``models`` holds what was
            found by then (with ``optimal_only``, only answer sets already proven optimal), and
            nothing says it is all of them.
    """

    models: list[frozenset[clingo.Symbol]]
    satisfiable: bool
    exhausted: bool
    stats: SolveStats
    messages: list[str] = field(default_factory=list)
    timed_out: bool = False


def term(value: Term) -> clingo.Symbol:
    """The clingo symbol of one fact argument.

    Raises:
        TypeError: for anything but ``int``, ``str`` or a clingo Symbol (``bool`` included, so a
            flag never turns into 0 or 1 by accident).

    Example:
        >>> term(360), term("https://example.org/d1"), term(clingo.Function("truss1"))
        (Number(360), String('https://example.org/d1'), Function('truss1', [], True))
    """
    if isinstance(value, clingo.Symbol):
        return value
    if isinstance(value, bool):
        raise TypeError(f"a fact argument cannot be a bool ({value!r})")
    if isinstance(value, int):
        return clingo.Number(value)
    if isinstance(value, str):
        return clingo.String(value)
    raise TypeError(
        f"a fact argument must be int, str or clingo.Symbol, not {type(value).__name__}"
    )


def constant(name: str) -> Fact:
    """The symbolic constant ``name`` (``region_scan``), as opposed to the string ``"name"``.

    Example:
        >>> str(fact("capability", "https://x/skill/a", constant("region_scan")))
        'capability("https://x/skill/a",region_scan)'
    """
    return clingo.Function(name)


def fact(name: str, *args: Term) -> clingo.Symbol:
    """The fact ``name(args...)`` as a clingo symbol.

    Example:
        >>> str(fact("detection", "https://x/d1", 360, 80))
        'detection("https://x/d1",360,80)'
    """
    return clingo.Function(name, [term(arg) for arg in args])


def value(symbol: clingo.Symbol) -> Value:
    """One atom argument as a Python value: Number to ``int``, String or constant to ``str``.

    Any other term (a tuple, a compound term, ``#inf``) comes back as its clingo text.

    Example:
        >>> value(clingo.Number(5)), value(clingo.String("https://x/d1")), value(clingo.Function("t1"))
        (5, 'https://x/d1', 't1')
    """
    if symbol.type is clingo.SymbolType.Number:
        return symbol.number
    if symbol.type is clingo.SymbolType.String:
        return symbol.string
    if symbol.type is clingo.SymbolType.Function and symbol.name and not symbol.arguments:
        return symbol.name if symbol.positive else str(symbol)
    return str(symbol)


def atoms(model: Iterable[clingo.Symbol], name: str, arity: int) -> list[tuple[Value, ...]]:
    """The arguments of every atom ``name/arity`` in ``model``, as values, in clingo's order.

    Example:
        >>> model = frozenset({fact("assign", "d2", 2), fact("assign", "d1", 1), fact("done")})
        >>> atoms(model, "assign", 2), atoms(model, "done", 0), atoms(model, "missing", 1)
        ([('d1', 1), ('d2', 2)], [()], [])
    """
    return [
        tuple(value(arg) for arg in symbol.arguments)
        for symbol in sorted(model)
        if symbol.match(name, arity)
    ]


def solve(
    rule_files: Sequence[Path],
    facts: Iterable[clingo.Symbol],
    *,
    optimal_only: bool = False,
    max_models: int = 0,
    project: bool = False,
    statistics: bool = False,
    timeout: float | None = None,
    options: Sequence[str] = (),
) -> SolveResult:
    """Ground the rule files with the facts and enumerate the answer sets.

    Args:
        rule_files: the ``.lp`` files to load (see :func:`reasoner.resources.rule_file`).
        facts: atoms to add as facts, e.g. from :func:`fact`.
        optimal_only: enumerate all optimal answer sets (clingo ``--opt-mode=optN``) and keep only
            those proven optimal; a program without ``#minimize`` keeps every answer set.
        max_models: stop after this many (kept) answer sets; 0 for all.
        project: enumerate answer sets that differ in their shown atoms only once (clingo
            ``--project``, on ``#project`` directives if the rules have any).
        statistics: also report the number of ground rules (costs about a millisecond).
        timeout: a bound (seconds) on grounding and search together; past it the search is
            stopped and the result says ``timed_out``. (clingo cannot interrupt grounding: a
            grounding that alone runs past the bound is not searched at all.) None: no bound.
        options: further clingo options that change how the answer sets are searched for, not
            which they are (``--opt-strategy=usc``), or set a ``#const`` (``--const=n=5``).

    Returns:
        The shown atoms of each answer set, and how the run went.

    Raises:
        RuleError: if a rule file cannot be read or parsed (the message names file and line),
            if a rule reads an atom that nothing defines or an operation is undefined (a
            misspelt predicate, a missing input, a string where a number belongs), or if a
            fact is not an atom.
    """
    arguments = ["--models=0", *options]
    if optimal_only:
        arguments.append("--opt-mode=optN")
    if project:
        arguments.append("--project=auto")
    messages = _Messages()
    start = time.perf_counter()
    control = clingo.Control(arguments, logger=messages, message_limit=100)
    # Facts go in before the rules are loaded: opened later, the backend makes clingo check the
    # #show directives against an empty program and report them as undefined.
    try:
        with control.backend() as backend:
            for symbol in facts:
                backend.add_rule([backend.add_atom(symbol)])
    except RuntimeError as error:
        raise RuleError(f"a fact is not an atom: {error}") from None
    with ast.ProgramBuilder(control) as builder:
        for path in rule_files:
            for statement in _parsed(path, messages):
                builder.add(statement)
    try:
        control.ground([("base", [])])
    except RuntimeError as error:
        raise RuleError(messages.describe("cannot ground the rules", error)) from None
    if messages.fatal:
        raise RuleError(
            "; ".join(messages.fatal) + " (a misspelt predicate, or an input that was never given?)"
        )
    grounded = time.perf_counter()

    models: list[frozenset[clingo.Symbol]] = []
    stopped = False
    deadline = None if timeout is None else start + timeout
    if deadline is not None and grounded >= deadline:
        return SolveResult(models=[], satisfiable=False, exhausted=False,
                           stats=SolveStats(grounded - start, 0.0, None),
                           messages=list(messages.other), timed_out=True)
    # The search runs in this thread (handing each model over from a thread of its own costs a
    # scheduling slice per model on a busy machine); the watchdog interrupts it at the deadline.
    with WATCHDOG.watch(control, deadline), control.solve(yield_=True) as handle:
        for model in handle:
            if optimal_only and model.cost and not model.optimality_proven:
                continue
            models.append(frozenset(model.symbols(shown=True)))
            if max_models and len(models) >= max_models:
                stopped = True
                break
        outcome = handle.get()
    timed_out = not stopped and bool(outcome.interrupted)
    solved = time.perf_counter()

    rules: int | None = None
    if statistics:
        lp = control.statistics.get("problem", {}).get("lp", {})
        rules = int(lp["rules"]) if "rules" in lp else None
    return SolveResult(
        models=models,
        satisfiable=bool(models) or bool(outcome.satisfiable),
        exhausted=not stopped and not timed_out and bool(outcome.exhausted),
        stats=SolveStats(grounded - start, solved - grounded, rules),
        messages=list(messages.other),
        timed_out=timed_out,
    )


def clingo_application(arguments: Sequence[str]) -> int:
    """Run the stock clingo application (as the ``clingo`` binary would) on ``arguments``;
    returns clingo's exit code (10 satisfiable, 20 unsatisfiable, 30 optimum found)."""
    from clingo.__main__ import PyClingoApplication
    from clingo.application import clingo_main

    code: int = clingo_main(PyClingoApplication(), list(arguments))  # type: ignore[no-untyped-call]
    return code


def parse_facts(text: str) -> list[clingo.Symbol]:
    """The atoms of a text of facts (``#include`` allowed), in clingo's order.

    Meant for tests and debugging: a case's facts read like a facts file.

    Raises:
        RuleError: if the text does not parse or holds anything but facts.

    Example:
        >>> [str(s) for s in parse_facts('truss(t1, 1). detection("https://x/d1", 360, 80).')]
        ['truss(t1,1)', 'detection("https://x/d1",360,80)']
    """
    return _facts_of(lambda control: control.add("base", [], text), "<facts>")


def read_facts(path: Path) -> list[clingo.Symbol]:
    """The atoms of a facts file such as ``rules/examples/*.lp``.

    Raises:
        RuleError: if the file cannot be read, does not parse or holds anything but facts.
    """
    return _facts_of(lambda control: control.load(str(path)), str(path))


def write_facts(path: Path, facts: Iterable[clingo.Symbol]) -> None:
    """Write facts as a ``.lp`` file, one per line, to run a rule file on them with ``clingo``."""
    path.write_text("".join(f"{symbol}.\n" for symbol in facts), encoding="utf-8")


@dataclass(frozen=True)
class _Parsed:
    """One rule file as clingo's parser read it, with what it said and the files it read."""

    statements: tuple[ast.AST, ...]
    messages: tuple[tuple[clingo.MessageCode, str], ...]
    stamps: tuple[tuple[str, int, int, int], ...]


_PARSED: dict[str, _Parsed] = {}

_SETTLED = 1_000_000_000
"""Nanoseconds a file must have been left alone before it was read for its stamp to be trusted
(timestamps are coarse: a file rewritten right after it was read may keep its stamp)."""


def _stamps(files: Iterable[str]) -> tuple[tuple[str, int, int, int], ...] | None:
    """Each file's path, inode, size and modification time; None if one cannot be read."""
    try:
        stats = [(name, os.stat(name)) for name in sorted(files)]
    except OSError:
        return None
    return tuple((name, st.st_ino, st.st_size, st.st_mtime_ns) for name, st in stats)


_INCLUDE = re.compile(rb'#include\s*"([^"]+)"')


def _included(path: Path) -> set[str]:
    """``path`` and every file it names in an ``#include``, recursively (resolved as clingo does:
    beside the including file, else from the working directory), even one that holds no
    statement, which the parsed statements would not name."""
    found: set[str] = set()
    todo = [path.resolve()]
    while todo:
        file = todo.pop()
        if str(file) in found:
            continue
        found.add(str(file))
        try:
            text = file.read_bytes()
        except OSError:
            continue
        for name in _INCLUDE.findall(text):
            relative = Path(name.decode("utf-8", "replace"))
            beside = file.parent / relative
            todo.append((beside if beside.exists() else relative).resolve())
    return found


def _parsed(path: Path, messages: _Messages) -> tuple[ast.AST, ...]:
    """The statements of a rule file and the files it ``#include``s, parsed once per version.

    Parsing is a good part of a small solve (0.4 of 3 ms), a look at the files' stamps a few
    microseconds. A file changed within a second before it was read is parsed again next time.
    The parser's messages come with every call.
    """
    key = os.path.abspath(path)
    cached = _PARSED.get(key)
    if cached is not None and _stamps(name for name, *_ in cached.stamps) == cached.stamps:
        for code, message in cached.messages:
            messages(code, message)
        return cached.statements
    statements: list[ast.AST] = []
    said: list[tuple[clingo.MessageCode, str]] = []

    def log(code: clingo.MessageCode, message: str) -> None:
        said.append((code, message))
        messages(code, message)

    read_at = time.time_ns()
    try:
        ast.parse_files([str(path)], statements.append, logger=log, message_limit=100)
    except RuntimeError as error:
        raise RuleError(messages.describe(f"cannot load rule file {path}", error)) from None
    stamps = _stamps(_included(path) | {str(Path(s.location.begin.filename).resolve())
                                        for s in statements})
    if stamps is not None and all(mtime < read_at - _SETTLED for *_, mtime in stamps):
        _PARSED[key] = _Parsed(tuple(statements), tuple(said), stamps)
    else:
        _PARSED.pop(key, None)
    return tuple(statements)


class _Messages:
    """A clingo logger that keeps the messages, fatal ones apart."""

    def __init__(self) -> None:
        self.fatal: list[str] = []
        self.other: list[str] = []

    def __call__(self, code: clingo.MessageCode, message: str) -> None:
        line = " ".join(part.strip() for part in message.strip().splitlines())
        if code in _FATAL:
            self.fatal.append(line)
        else:
            self.other.append(line)
            if code is not clingo.MessageCode.RuntimeError:
                _log.warning("clingo: %s", line)

    def describe(self, what: str, error: RuntimeError) -> str:
        """One line for a failed clingo call: what failed and clingo's own messages."""
        detail = "; ".join(self.other + self.fatal) or str(error)
        return f"{what}: {detail}"


def _facts_of(add: Callable[[clingo.Control], None], source: str) -> list[clingo.Symbol]:
    messages = _Messages()
    control = clingo.Control([], logger=messages)
    try:
        add(control)
        control.ground([("base", [])])
    except RuntimeError as error:
        raise RuleError(messages.describe(f"cannot read facts from {source}", error)) from None
    if messages.fatal:
        raise RuleError(f"{source} holds more than facts: " + "; ".join(messages.fatal))
    symbols: list[clingo.Symbol] = []
    for atom in control.symbolic_atoms:
        if not atom.is_fact:
            raise RuleError(f"{source} holds more than facts: {atom.symbol} is not a fact")
        symbols.append(atom.symbol)
    return symbols
