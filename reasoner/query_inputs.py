"""The inputs of a SPARQL query: the rule for binding them, and their ``VALUES`` text.

The world model binds a query's inputs by name (``{"task": <…>}``). The embedded store does it
with pyoxigraph's ``substitutions=``; a SPARQL 1.1 endpoint has no such parameter, so
:func:`bind_values` writes the inputs into the query as one-row ``VALUES`` blocks. One rule holds
for both, and :func:`check_inputs` enforces it, with the same message, before either runs:

* A SELECT query binds only variables listed plainly in its SELECT clause (with ``SELECT *``:
  variables its pattern binds); an ASK query may bind any variable. Nothing else has inputs.
* A query may not assign an input itself (``BIND(… AS ?task)``, ``SELECT (… AS ?task)``), nor
  copy it bare (``BIND(?task AS ?t)``: pyoxigraph 0.5 leaves ``?t`` unbound unless a pattern
  binds ``?task`` too, where an endpoint binds it; ``BIND(IRI(?task) AS ?t)`` works on both).
* The value is seen wherever the variable is in scope, as pyoxigraph's substitution sees it:
  a ``VALUES`` block opens the WHERE clause and every group inside it that uses the variable —
  nested groups, OPTIONAL, UNION, GRAPH, MINUS and FILTER (NOT) EXISTS alike — so a FILTER
  deep inside the query sees the input, not only the top-level patterns. A sub-SELECT that does
  not project the variable is left alone (its variable of that name is another variable), and so
  is SERVICE.

The query is read by a small tokeniser that knows comments, strings and IRIs, so nothing inside
them (a comment that says ``WHERE {``) moves a binding; the text is never searched for keywords.

Example:
    >>> from pyoxigraph import NamedNode
    >>> print(bind_values("SELECT ?t ?x WHERE { ?x <http://e/in> ?t }  # not WHERE { here",
    ...                   {"t": NamedNode("http://e/task")}))
    SELECT ?t ?x WHERE { VALUES (?t) { (<http://e/task>) } ?x <http://e/in> ?t }  # not WHERE { here
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from functools import lru_cache

import pyoxigraph as ox

from reasoner.errors import QueryError

Term = ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple

_TOKEN = re.compile(
    r"""
      (?P<space>\s+)
    | (?P<comment>\#[^\n\r]*)
    | (?P<string>'''(?:[^'\\]|\\.|'(?!''))*'''|\"\"\"(?:[^"\\]|\\.|"(?!""))*\"\"\"
                 |'(?:[^'\\\n\r]|\\.)*'|"(?:[^"\\\n\r]|\\.)*")
    | (?P<iri><[^<>"{}|^`\\\x00-\x20]*>)
    | (?P<var>[?$][\w\u00B7\u0300-\u036F\u203F\u2040]+)
    | (?P<word>(?:[\w\-.:%\u00B7-\uFFFF]|\\.)+)
    | (?P<mark>.)
    """,
    re.VERBOSE | re.DOTALL,
)


@dataclass(frozen=True)
class _Token:
    kind: str  # string, iri, var, word or mark ({ } ( ) * and the like)
    text: str
    start: int
    end: int

    @property
    def keyword(self) -> str:
        return self.text.upper() if self.kind == "word" else ""


class UnreadableQuery(QueryError):
    """A query whose structure cannot be followed (its braces do not balance, …)."""


@dataclass
class _Group:
    """A group graph pattern ``{ … }``: what it uses and binds, and the groups inside it."""

    open: int  # offset just after its "{"
    kind: str  # group, exists, minus, service, or subselect (a "{ SELECT … }")
    close: int = -1  # offset of its "}"
    used: set[str] = field(default_factory=set)  # variables anywhere in its own text
    bound: set[str] = field(default_factory=set)  # … in binding positions (patterns, AS, VALUES)
    assigned: set[str] = field(default_factory=set)  # … after AS (BIND or a projection)
    copied: set[str] = field(default_factory=set)  # … copied bare: (?v AS ?other)
    children: list[_Group] = field(default_factory=list)
    projection: frozenset[str] | None = None  # a sub-select's plain variables; None for "*"
    where: _Group | None = None  # a sub-select's WHERE group


@dataclass(frozen=True)
class _Query:
    form: str  # SELECT, ASK, CONSTRUCT, DESCRIBE
    projection: frozenset[str] | None  # None for SELECT * (and for other forms)
    assigned: frozenset[str]  # (… AS ?v) in the SELECT clause
    copied: frozenset[str]  # (?v AS ?other) in the SELECT clause
    where: _Group | None


def _tokens(text: str) -> list[_Token]:
    return [_Token(m.lastgroup or "mark", m.group(), m.start(), m.end())
            for m in _TOKEN.finditer(text) if m.lastgroup not in ("space", "comment")]


class _Reader:
    """Follows the structure of one query, token by token (no semantics beyond scope)."""

    def __init__(self, text: str) -> None:
        self.tokens = _tokens(text)
        self.i = 0

    def peek(self) -> _Token | None:
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def take(self) -> _Token:
        token = self.peek()
        if token is None:
            raise UnreadableQuery("SPARQL syntax error: the query ends inside a group ({ … })")
        self.i += 1
        return token

    def query(self) -> _Query:
        while (token := self.peek()) is not None and token.keyword in ("BASE", "PREFIX"):
            self.i += 3 if token.keyword == "PREFIX" else 2
        token = self.peek()
        form = token.keyword if token is not None else ""
        if form in ("CONSTRUCT", "DESCRIBE"):
            return _Query(form, None, frozenset(), frozenset(), None)
        if form not in ("SELECT", "ASK"):
            raise UnreadableQuery("SPARQL syntax error: expected SELECT, ASK, CONSTRUCT or "
                                  "DESCRIBE after the prefixes")
        self.i += 1
        projection: frozenset[str] | None = None
        assigned: frozenset[str] = frozenset()
        copied: frozenset[str] = frozenset()
        if form == "SELECT":
            projection, assigned, copied = self.projection()
        while (token := self.peek()) is not None and token.text != "{":
            self.i += 1  # FROM <g>, FROM NAMED <g>, WHERE
        if token is None:
            raise UnreadableQuery("SPARQL syntax error: the query has no WHERE clause")
        return _Query(form, projection, assigned, copied, self.group("group"))

    def projection(self) -> tuple[frozenset[str] | None, frozenset[str], frozenset[str]]:
        """Read a SELECT clause up to its WHERE clause: its plain, assigned, copied variables."""
        plain: set[str] = set()
        assigned: set[str] = set()
        copied: set[str] = set()
        star, depth = False, 0
        recent: list[str] = []
        while (token := self.peek()) is not None:
            if depth == 0 and (token.text == "{" or token.keyword in ("WHERE", "FROM")):
                break
            if token.text == "{":  # EXISTS { … } inside an expression
                self.group("exists")
                recent = ["}"]
                continue
            self.i += 1
            if token.text == "(":
                depth += 1
            elif token.text == ")":
                depth -= 1
            elif token.text == "*" and depth == 0:
                star = True
            elif token.kind == "var":
                if recent and recent[-1] == "AS":
                    assigned.add(token.text[1:])
                    copied |= _copy(recent)
                elif depth == 0:
                    plain.add(token.text[1:])
            recent = [*recent[-3:], token.keyword or token.text]
        return (None if star else frozenset(plain)), frozenset(assigned), frozenset(copied)

    def group(self, kind: str) -> _Group:
        """Read a group from its "{" to its "}"."""
        opening = self.take()
        group = _Group(open=opening.end, kind=kind)
        token = self.peek()
        if token is not None and token.keyword == "SELECT":
            self.i += 1
            group.kind = "subselect"
            group.projection, assigned, _ = self.projection()
            group.assigned |= assigned
            while (token := self.peek()) is not None and token.text != "{":
                self.i += 1
            group.where = self.group("group")
            group.children.append(group.where)
        depth = 0
        recent: list[str] = []
        while True:
            token = self.take()
            if token.text == "}":
                group.close = token.start
                return group
            if token.text == "{":
                self.i -= 1
                group.children.append(self.group(_kind_after(recent)))
                recent = ["}"]
                continue
            if token.text == "(":
                depth += 1
            elif token.text == ")":
                depth -= 1
            elif token.kind == "var":
                name = token.text[1:]
                group.used.add(name)
                if recent and recent[-1] == "AS":
                    group.assigned.add(name)
                    group.bound.add(name)
                    group.copied |= _copy(recent)
                elif depth == 0:
                    group.bound.add(name)
            elif token.keyword == "VALUES":
                self.values(group)
                recent = ["}"]
                continue
            recent = [*recent[-3:], token.keyword or token.text]

    def values(self, group: _Group) -> None:
        """Read an inline ``VALUES`` block: its variables bind, its data is skipped."""
        while (token := self.take()).text != "{":
            if token.kind == "var":
                group.used.add(token.text[1:])
                group.bound.add(token.text[1:])
        while self.take().text != "}":
            pass


def _copy(recent: list[str]) -> set[str]:
    """The variable copied bare by the ``(?v AS`` just read, if it is one."""
    if len(recent) >= 3 and recent[-3] == "(" and recent[-2][:1] in "?$":
        return {recent[-2][1:]}
    return set()


def _kind_after(recent: list[str]) -> str:
    """The kind of a group from the tokens just before its "{"."""
    if recent and recent[-1] == "EXISTS":
        return "exists"
    if recent and recent[-1] == "MINUS":
        return "minus"
    if "SERVICE" in recent[-3:-1]:
        return "service"
    return "group"


@lru_cache(maxsize=512)
def _read(query: str) -> _Query:
    return _Reader(query).query()


def _projects(subselect: _Group, name: str) -> bool:
    if subselect.projection is not None:
        return name in subselect.projection
    return subselect.where is not None and _in_scope(subselect.where, name)


def _in_scope(group: _Group, name: str) -> bool:
    """Whether ``group`` binds ``?name`` where the solutions of the group can see it."""
    if group.kind == "subselect":
        return _projects(group, name)
    return name in group.bound or any(
        _in_scope(child, name) for child in group.children if child.kind not in ("exists", "minus"))


def _mentions(group: _Group, name: str) -> bool:
    """Whether ``?name`` (this variable, not a sub-select's own) appears in ``group``."""
    if group.kind == "service":
        return False
    if group.kind == "subselect":
        return group.where is not None and _projects(group, name) and _mentions(group.where, name)
    return name in group.used or any(_mentions(child, name) for child in group.children)


def _assigns(group: _Group, name: str) -> bool:
    if group.kind == "subselect":
        return False  # a sub-select's own (… AS ?name) is joined, not assigned over the input
    return name in group.assigned or any(_assigns(child, name) for child in group.children)


def _copies(group: _Group, name: str) -> bool:
    if group.kind == "subselect":
        return False
    return name in group.copied or any(_copies(child, name) for child in group.children)


def _targets(group: _Group, name: str) -> Iterator[_Group]:
    """The groups inside ``group`` that must open with the binding of ``?name``."""
    if group.kind == "subselect":
        inner = group.where
        if inner is not None and _projects(group, name) and _mentions(inner, name):
            yield inner
            yield from _targets(inner, name)
        return
    for child in group.children:
        if child.kind == "service":
            continue
        if child.kind == "subselect":
            yield from _targets(child, name)
        elif _mentions(child, name):
            yield child
            yield from _targets(child, name)


def check_inputs(query: str, names: Iterable[str], what: str = "the query") -> None:
    """Raise :class:`QueryError` if ``query`` cannot bind the inputs ``names`` (see the rule).

    ``what`` names the query in the message (``select_trusses.rq``, or a user's file).

    Example:
        >>> check_inputs("SELECT ?x WHERE { ?x ?p ?task }", ["task"])
        Traceback (most recent call last):
        ...
        reasoner.errors.QueryError: input ?task is not in the SELECT projection of the query: \
list it after SELECT to bind it
    """
    wanted = tuple(names)
    if wanted:
        _check(query, wanted, what)


@lru_cache(maxsize=512)
def _check(query: str, wanted: tuple[str, ...], what: str) -> None:
    """:func:`check_inputs`, remembered for the queries that pass (a failure is not cached)."""
    parsed = _read(query)
    if parsed.form not in ("SELECT", "ASK") or parsed.where is None:
        raise QueryError(f"{what} has inputs ({', '.join('?' + n for n in wanted)}), "
                         "but only SELECT and ASK queries can bind inputs")
    for name in wanted:
        if name in parsed.assigned or _assigns(parsed.where, name):
            raise QueryError(f"{what} assigns ?{name} itself (… AS ?{name}), so ?{name} "
                             "cannot be an input")
        if name in parsed.copied or _copies(parsed.where, name):
            raise QueryError(f"{what} copies input ?{name} bare (?{name} AS …), which the "
                             f"embedded store leaves unbound: use ?{name} itself, or "
                             f"(IRI(?{name}) AS …)")
        if parsed.form == "ASK":
            continue
        listed = (name in parsed.projection if parsed.projection is not None
                  else _in_scope(parsed.where, name))
        if not listed:
            raise QueryError(f"input ?{name} is not in the SELECT projection of {what}: "
                             "list it after SELECT to bind it")


@lru_cache(maxsize=512)
def _plan(query: str, names: tuple[str, ...]) -> tuple[tuple[int, int, tuple[str, ...]], ...]:
    """Where the bindings go: (open offset, close offset or -1, the inputs bound there)."""
    parsed = _read(query)
    assert parsed.where is not None  # check_inputs ran first
    at: dict[int, tuple[_Group, list[str]]] = {}
    for name in names:
        for group in (parsed.where, *_targets(parsed.where, name)):
            at.setdefault(group.open, (group, []))[1].append(name)
    return tuple((group.open, group.close if group.kind == "subselect" else -1, tuple(bound))
                 for group, bound in sorted(at.values(), key=lambda entry: entry[0].open))


def _data(term: Term) -> str:
    if isinstance(term, ox.BlankNode):
        raise QueryError("a blank node cannot be bound as an input on an endpoint (VALUES "
                         "holds IRIs and literals only)")
    return str(term)


def bind_values(query: str, substitutions: Mapping[str, Term], what: str = "the query") -> str:
    """``query`` with its inputs bound by one-row ``VALUES`` blocks (see the module's rule).

    The terms are written with ``str()`` of pyoxigraph terms, which escapes them correctly.

    Raises:
        QueryError: the query cannot bind these inputs (:func:`check_inputs`), or one is a blank
            node.
    """
    if not substitutions:
        return query
    names = tuple(substitutions)
    check_inputs(query, names, what)
    edits: list[tuple[int, str]] = []
    for opening, closing, bound in _plan(query, names):
        variables = " ".join(f"?{name}" for name in bound)
        values = " ".join(_data(substitutions[name]) for name in bound)
        block = f" VALUES ({variables}) {{ ({values}) }}"
        if closing < 0:
            edits.append((opening, block))
        else:  # "{ SELECT … }" cannot open with VALUES: wrap the sub-select in a group
            edits += [(opening, block + " {"), (closing, "} ")]
    parts, last = [], 0
    for offset, text in sorted(edits, key=lambda edit: edit[0]):
        parts += [query[last:offset], text]
        last = offset
    parts.append(query[last:])
    return "".join(parts)
