"""The store session: the generic part of the world model, which knows no named graph.

:class:`Session` opens a store (in memory, on disk, or a SPARQL 1.1 endpoint), runs SELECT and
ASK queries with their inputs bound and their graph scope chosen by argument, writes quads in one
transaction, lists and dumps the named graphs, and mints the fresh IRIs of a task's records. The
classes beside it add what each kind of named graph holds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import cache
from pathlib import Path
from types import TracebackType
from typing import Self

import pyoxigraph as ox
from pyoxigraph import NamedNode, Quad

from reasoner.errors import InputError, QueryError
from reasoner.resources import queries_dir
from reasoner.store import Backend, LocalStore, RemoteStore, Row, Term
from reasoner.vocabulary import PREFIXES
from reasoner.world_model.terms import integer


@cache
def query_text(name: str) -> str:
    """The text of query ``name`` (``select_trusses`` or ``select_trusses.rq``)."""
    path = queries_dir() / (name if name.endswith(".rq") else f"{name}.rq")
    if not path.is_file():
        raise QueryError(f"no query {path.name!r} in {queries_dir()}")
    return path.read_text()


def open_backend(path: str | Path | None = None, endpoint: str | None = None) -> Backend:
    """The store a world model runs on: an endpoint, an on-disk store, or one in memory."""
    if path is not None and endpoint is not None:
        raise InputError("give either a store path or an endpoint, not both")
    return RemoteStore(endpoint) if endpoint else LocalStore(path)


DEFAULT_QUERY_TIMEOUT = 10.0
"""Seconds a query may run (``WorldModel(query_timeout=…)``): a decision's queries take
milliseconds, so this only stops a query that has gone wrong, or a user's that asks too much."""


class Session:
    """Queries and writes on one store; the base of every part of the world model.

    Subclasses that cache what they read extend :meth:`_forget`, which runs after every write
    through :meth:`insert` (whose quads may change anything).

    Attributes:
        query_timeout: the time bound of every query, in seconds (None: unbounded).
    """

    def __init__(self, backend: Backend) -> None:
        self._backend = backend
        self._counters: dict[tuple[str, str], int] = {}
        self.query_timeout: float | None = DEFAULT_QUERY_TIMEOUT

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Flush and release the store."""
        self._backend.close()

    @property
    def remote(self) -> bool:
        """Whether the store is a SPARQL endpoint, where every query costs a round trip."""
        return isinstance(self._backend, RemoteStore)

    # --- reading ------------------------------------------------------------------------

    def select(
        self,
        query: str,
        substitutions: Mapping[str, Term] | None = None,
        *,
        default_graph: Sequence[NamedNode] | None = None,
        named_graphs: Sequence[NamedNode] | None = None,
    ) -> list[Row]:
        """Run a SELECT query given by name (a shipped ``.rq``) or as text; return its rows.

        The query is bounded by :attr:`query_timeout`; past it, a
        :class:`~reasoner.errors.QueryError` names the query file and the bound.
        """
        shipped = query.startswith("select_") and "\n" not in query
        text = query_text(query) if shipped else query
        name = (query if query.endswith(".rq") else f"{query}.rq") if shipped else "the query"
        return self._backend.select(
            text, substitutions=substitutions, default_graph=default_graph,
            named_graphs=named_graphs, name=name, timeout=self.query_timeout,
        )[1]

    def run_query(
        self,
        text: str,
        substitutions: Mapping[str, Term] | None = None,
        *,
        default_graph: Sequence[NamedNode] | None = None,
        named_graphs: Sequence[NamedNode] | None = None,
        name: str = "the query",
    ) -> tuple[list[str], list[Row]]:
        """Run a user's SELECT query (its text, e.g. an ``examples/*.rq`` file).

        Inputs are bound by ``substitutions`` (never by formatting them into the text), and the
        graphs it reads are chosen by ``default_graph`` and ``named_graphs``: the store's default
        graph is not the union of the named graphs, so pass ``graphs()`` as both to let a
        query read everything, as ``hypograph query`` does. ``name`` (the file's name) names
        the query in errors.

        The query is bounded by :attr:`query_timeout`, and the caller gets the error at that
        bound whatever the query does (on the embedded store it runs in a worker thread, which
        pyoxigraph cannot interrupt: it is abandoned, and stops when it next yields a row).

        Returns:
            The query's variable names, in its SELECT order, and its rows (unbound variables
            are missing from a row).

        Raises:
            QueryError: a syntax error, a failed evaluation, a query that is not a SELECT, an
                input the query cannot bind, or a query that ran past its time bound.

        Example:
            >>> from reasoner.world_model import WorldModel
            >>> wm = WorldModel()
            >>> plant = wm.load_plant("three_truss")
            >>> names, rows = wm.run_query(
            ...     "SELECT ?truss WHERE { ?truss a <https://w3id.org/hypograph/tomato#Truss> }",
            ...     default_graph=wm.graphs())
            >>> names, len(rows)
            (['truss'], 3)
        """
        return self._backend.select(
            text, substitutions=substitutions, default_graph=default_graph,
            named_graphs=named_graphs, name=name, timeout=self.query_timeout, isolated=True,
        )

    def query_results(
        self,
        text: str,
        fmt: ox.QueryResultsFormat,
        substitutions: Mapping[str, Term] | None = None,
        *,
        default_graph: Sequence[NamedNode] | None = None,
        named_graphs: Sequence[NamedNode] | None = None,
        name: str = "the query",
    ) -> bytes:
        """Run a user's SELECT query as :meth:`run_query` does; return the SPARQL 1.1 results
        document in ``fmt`` (JSON, XML, CSV or TSV), as pyoxigraph writes it on every store.

        Example:
            >>> from reasoner.world_model import WorldModel
            >>> wm = WorldModel()
            >>> print(wm.query_results("SELECT ?n WHERE { BIND(1 AS ?n) }",
            ...                        ox.QueryResultsFormat.TSV).decode(), end="")
            ?n
            1
        """
        return self._backend.select_serialized(
            text, fmt, substitutions=substitutions, default_graph=default_graph,
            named_graphs=named_graphs, name=name, timeout=self.query_timeout,
        )

    def ask(
        self,
        query: str,
        substitutions: Mapping[str, Term] | None = None,
        *,
        default_graph: Sequence[NamedNode] | None = None,
    ) -> bool:
        """Run an ASK query given as text (bounded by :attr:`query_timeout`)."""
        return self._backend.ask(query, substitutions=substitutions, default_graph=default_graph,
                                 name="the ASK query", timeout=self.query_timeout)

    def graphs(self) -> list[NamedNode]:
        """The named graphs in the store."""
        return self._backend.graphs()

    def has_graph(self, graph: NamedNode) -> bool:
        """Whether ``graph`` holds any quad."""
        return self.ask("ASK WHERE { GRAPH ?g { ?s ?p ?o } }", {"g": graph})

    def quad_count(self) -> int:
        """How many quads the store holds, in all its graphs."""
        _, rows = self.run_query("SELECT (COUNT(*) AS ?n) WHERE {\n"
                                 "  { ?s ?p ?o } UNION { GRAPH ?g { ?s ?p ?o } }\n}",
                                 name="the quad count")
        return integer(rows[0], "n")

    def dump(self, fmt: ox.RdfFormat = ox.RdfFormat.TRIG) -> bytes:
        """The whole dataset with its named graphs (TriG, N-Quads or JSON-LD); TriG with the
        vocabulary's prefixes (``hg:``, ``tom:``, ``sosa:``, ``prov:``, ``xsd:``…)."""
        return self._backend.dump(fmt, prefixes=PREFIXES)

    # --- writing ------------------------------------------------------------------------

    def insert(self, quads: Sequence[Quad]) -> None:
        """Write quads in one transaction (used to load several files all or nothing)."""
        self._write(quads)
        self._forget()

    def _write(self, quads: Sequence[Quad]) -> None:
        """Write quads whose effect on the caches the caller handles itself."""
        self._backend.insert(quads)

    def _forget(self) -> None:
        """Drop whatever was cached from earlier reads (nothing here)."""

    def _mint(self, task: NamedNode, kind: str) -> tuple[NamedNode, int]:
        """A fresh IRI ``<task>/<kind>/<n>`` and its sequence number ``n`` (1, 2, …)."""
        key = (task.value, kind)
        self._counters[key] = self._counters.get(key, 0) + 1
        n = self._counters[key]
        return NamedNode(f"{task.value}/{kind}/{n}"), n

    # --- files ------------------------------------------------------------------------------

    def dataset_quads(self, path: Path) -> list[Quad]:
        """Parse a TriG, N-Quads or JSON-LD file (e.g. a dump) into quads, or raise naming the file."""
        formats = {".trig": ox.RdfFormat.TRIG, ".nq": ox.RdfFormat.N_QUADS,
                   ".jsonld": ox.RdfFormat.JSON_LD}
        if path.suffix not in formats:
            raise InputError(f"{path}: expected a .ttl plant model, .trig, .nq or .jsonld file")
        try:
            quads = list(ox.parse(path=str(path), format=formats[path.suffix]))
        except SyntaxError as error:
            raise InputError(f"{path}: syntax error: {error}") from None
        except OSError as error:
            raise InputError(f"{path}: cannot read: {error}") from None
        return quads
