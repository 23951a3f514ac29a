"""Terms in and out of the world model: values read from query rows, literals for writing.

A row is one solution of a SELECT query (variable name → term). The readers raise
:class:`~reasoner.errors.QueryError` naming the variable when a query does not give what the
caller relies on, so a wrong ``.rq`` file fails with a message instead of an ``AttributeError``.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Iterable

from pyoxigraph import Literal, NamedNode, Quad

from reasoner.errors import QueryError
from reasoner.store import Row
from reasoner.vocabulary import XSD_DATETIME


def node(row: Row, key: str) -> NamedNode:
    """The IRI bound to ``?key``."""
    value = row.get(key)
    if not isinstance(value, NamedNode):
        raise QueryError(f"query result lacks the IRI ?{key}")
    return value


def optional_node(row: Row, key: str) -> NamedNode | None:
    """The IRI bound to ``?key``, or None if it is unbound (or not an IRI)."""
    value = row.get(key)
    return value if isinstance(value, NamedNode) else None


def text(row: Row, key: str) -> str:
    """The lexical form of the literal bound to ``?key``."""
    value = row.get(key)
    if not isinstance(value, Literal):
        raise QueryError(f"query result lacks the literal ?{key}")
    return value.value


def optional_float(row: Row, key: str) -> float | None:
    """The number bound to ``?key``, or None if it is unbound."""
    value = row.get(key)
    return None if value is None else float(value.value)  # type: ignore[union-attr]


def optional_int(row: Row, key: str) -> int | None:
    """The number bound to ``?key`` as an integer, or None if it is unbound."""
    value = optional_float(row, key)
    return None if value is None else int(value)


def real(row: Row, key: str) -> float:
    """The number bound to ``?key``."""
    value = optional_float(row, key)
    if value is None:
        raise QueryError(f"query result lacks ?{key}")
    return value


def integer(row: Row, key: str) -> int:
    """The integer bound to ``?key``."""
    return int(text(row, key))


def flag(row: Row, key: str) -> bool:
    """The ``xsd:boolean`` bound to ``?key``."""
    return text(row, key) == "true"


def now() -> Literal:
    """The current time as an ``xsd:dateTime`` literal (UTC), to the millisecond.

    OWL reasoners (HermiT) reject a finer ``xsd:dateTime``, so the microseconds Python has are
    cut: ``2024-05-01T12:00:00.123+00:00``.
    """
    stamp = dt.datetime.now(dt.UTC).isoformat(timespec="milliseconds")
    return Literal(stamp, datatype=XSD_DATETIME)


def in_graph(quads: Iterable[Quad], graph: NamedNode) -> list[Quad]:
    """``quads`` moved into named graph ``graph`` (e.g. a parsed Turtle file's triples)."""
    return [Quad(q.subject, q.predicate, q.object, graph) for q in quads]
