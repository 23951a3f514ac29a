"""Store backends: one interface over an embedded pyoxigraph store and a SPARQL 1.1 endpoint.

:class:`LocalStore` wraps :class:`pyoxigraph.Store` (in memory, or on disk with a path);
:class:`RemoteStore` speaks the SPARQL 1.1 Protocol to any endpoint (the ``oxigraph serve``
server is the reference). Both run the same query text: inputs are bound with pyoxigraph
``substitutions=`` locally and with an inline ``VALUES`` block remotely, and graph scope is chosen
by ``default_graph=`` / ``named_graphs=`` (pyoxigraph arguments locally, ``default-graph-uri`` /
``named-graph-uri`` protocol parameters remotely).

Note the protocol rule that both backends follow: when ``default_graph`` is given and
``named_graphs`` is not, a query sees no named graphs (so write queries either with a default
graph or with ``GRAPH`` patterns, not both).
"""

from __future__ import annotations

import re
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Protocol

import pyoxigraph as ox

from reasoner.errors import QueryError, StoreError

Term = ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple
Row = dict[str, Term]


class Backend(Protocol):
    """What the world model needs from a store."""

    def select(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        named_graphs: Sequence[ox.NamedNode] | None = None,
    ) -> tuple[list[str], list[Row]]:
        """Run a SELECT query; return its variable names and its rows."""
        ...

    def ask(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
    ) -> bool:
        """Run an ASK query."""
        ...

    def insert(self, quads: Sequence[ox.Quad]) -> None:
        """Add quads in one transaction: all are written or none."""
        ...

    def drop_graph(self, graph: ox.NamedNode) -> None:
        """Remove a named graph and its quads."""
        ...

    def graphs(self) -> list[ox.NamedNode]:
        """The named graphs in the store."""
        ...

    def dump(self, fmt: ox.RdfFormat) -> bytes:
        """The whole dataset, serialised (TriG or N-Quads)."""
        ...

    def close(self) -> None:
        """Release the store (flush an on-disk store)."""
        ...


def _rows(solutions: ox.QuerySolutions) -> tuple[list[str], list[Row]]:
    names = [v.value for v in solutions.variables]
    rows: list[Row] = []
    for solution in solutions:
        row: Row = {}
        for name in names:
            value = solution[name]
            if value is not None:
                row[name] = value
        rows.append(row)
    return names, rows


class LocalStore:
    """An embedded pyoxigraph store, in memory (``path=None``) or on disk.

    Example:
        >>> store = LocalStore()
        >>> store.insert([ox.Quad(ox.NamedNode("http://e/s"), ox.NamedNode("http://e/p"),
        ...                       ox.Literal("o"), ox.NamedNode("http://e/g"))])
        >>> store.graphs()
        [<NamedNode value=http://e/g>]
    """

    def __init__(self, path: str | Path | None = None) -> None:
        self.path = None if path is None else Path(path)
        try:
            self._store = ox.Store(None if path is None else str(path))
        except OSError as error:
            raise StoreError(f"cannot open store {path}: {error}") from None

    def select(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        named_graphs: Sequence[ox.NamedNode] | None = None,
    ) -> tuple[list[str], list[Row]]:
        result = self._run(query, substitutions, default_graph, named_graphs)
        if not isinstance(result, ox.QuerySolutions):
            raise QueryError("expected a SELECT query")
        return _rows(result)

    def ask(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
    ) -> bool:
        result = self._run(query, substitutions, default_graph, None)
        if not isinstance(result, ox.QueryBoolean):
            raise QueryError("expected an ASK query")
        return bool(result)

    def _run(
        self,
        query: str,
        substitutions: Mapping[str, Term] | None,
        default_graph: Sequence[ox.NamedNode] | None,
        named_graphs: Sequence[ox.NamedNode] | None,
    ) -> ox.QuerySolutions | ox.QueryBoolean | ox.QueryTriples:
        subs = {ox.Variable(k): v for k, v in (substitutions or {}).items()}
        named: list[ox.NamedNode | ox.BlankNode] | None = (
            list(named_graphs) if named_graphs is not None else None
        )
        if default_graph is not None and named is None:
            named = []
        try:
            return self._store.query(
                query,
                substitutions=subs or None,
                default_graph=list(default_graph) if default_graph is not None else None,
                named_graphs=named,
            )
        except SyntaxError as error:
            raise QueryError(f"SPARQL syntax error: {error}") from None
        except RuntimeError as error:
            message = str(error)
            if "SELECT projection" in message:
                message += " (inputs must be listed in the SELECT clause to be bound)"
            raise QueryError(f"query failed: {message}") from None
        except (ValueError, OSError) as error:
            raise QueryError(f"query failed: {error}") from None

    def insert(self, quads: Sequence[ox.Quad]) -> None:
        try:
            self._store.extend(quads)
        except OSError as error:
            raise StoreError(f"write failed: {error}") from None

    def drop_graph(self, graph: ox.NamedNode) -> None:
        if self._store.contains_named_graph(graph):
            self._store.remove_graph(graph)

    def graphs(self) -> list[ox.NamedNode]:
        return sorted(
            (g for g in self._store.named_graphs() if isinstance(g, ox.NamedNode)),
            key=lambda g: g.value,
        )

    def dump(self, fmt: ox.RdfFormat) -> bytes:
        data = self._store.dump(format=fmt)
        return data if data is not None else b""

    def close(self) -> None:
        if self.path is not None:
            self._store.flush()


_WHERE = re.compile(r"\bWHERE\s*\{", re.IGNORECASE)


def bind_values(query: str, substitutions: Mapping[str, Term]) -> str:
    """Bind inputs of ``query`` with an inline ``VALUES`` block at the start of its WHERE clause.

    Inside the group, every FILTER (including ``NOT EXISTS``) sees the bound values, which is
    what pyoxigraph's substitution gives. The terms are written with ``str()`` of pyoxigraph
    terms, which escapes them correctly.
    """
    if not substitutions:
        return query
    match = _WHERE.search(query)
    if match is None:
        raise QueryError("a query with inputs needs a WHERE { … } clause to bind them remotely")
    names = " ".join(f"?{name}" for name in substitutions)
    values = " ".join(str(term) for term in substitutions.values())
    block = f" VALUES ({names}) {{ ({values}) }} "
    return query[: match.end()] + block + query[match.end() :]


def insert_data(quads: Iterable[ox.Quad]) -> str:
    """A SPARQL ``INSERT DATA`` update for ``quads``, built from ``str()`` of pyoxigraph terms."""
    by_graph: dict[str, list[str]] = {}
    for quad in quads:
        graph = "" if isinstance(quad.graph_name, ox.DefaultGraph) else str(quad.graph_name)
        by_graph.setdefault(graph, []).append(f"{quad.subject} {quad.predicate} {quad.object} .")
    parts = []
    for graph, triples in by_graph.items():
        body = "\n".join(triples)
        parts.append(f"GRAPH {graph} {{\n{body}\n}}" if graph else body)
    return "INSERT DATA {\n" + "\n".join(parts) + "\n}"


class RemoteStore:
    """A SPARQL 1.1 endpoint (Protocol for queries and updates, Graph Store Protocol for dumps).

    ``url`` is the server root (``http://127.0.0.1:7878``) or its query endpoint
    (``…/query``); the update endpoint is ``…/update`` and the graph store ``…/store``, as on
    ``oxigraph serve``.
    """

    def __init__(self, url: str, *, timeout: float = 10.0) -> None:
        root = url.rstrip("/")
        if root.endswith("/query") or root.endswith("/sparql"):
            root = root.rsplit("/", 1)[0]
        self.url = root
        self.timeout = timeout
        self.ask("ASK WHERE { }")  # fail now, with a clear message, if nobody answers

    def _post(self, endpoint: str, params: list[tuple[str, str]], accept: str) -> bytes:
        data = urllib.parse.urlencode(params).encode()
        request = urllib.request.Request(
            f"{self.url}/{endpoint}",
            data=data,
            headers={"Accept": accept, "Content-Type": "application/x-www-form-urlencoded"},
        )
        return self._send(request)

    def _send(self, request: urllib.request.Request) -> bytes:
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                body: bytes = response.read()
                return body
        except urllib.error.HTTPError as error:
            message = error.read().decode(errors="replace").strip().splitlines()
            detail = message[0] if message else error.reason
            if error.code == 400:
                raise QueryError(f"endpoint {self.url} rejected the request: {detail}") from None
            raise StoreError(f"endpoint {self.url} answered {error.code}: {detail}") from None
        except (urllib.error.URLError, OSError) as error:
            reason = getattr(error, "reason", error)
            raise StoreError(f"endpoint {self.url} does not answer: {reason}") from None

    def _query(
        self,
        query: str,
        substitutions: Mapping[str, Term] | None,
        default_graph: Sequence[ox.NamedNode] | None,
        named_graphs: Sequence[ox.NamedNode] | None,
    ) -> bytes:
        params = [("query", bind_values(query, substitutions or {}))]
        params += [("default-graph-uri", g.value) for g in default_graph or []]
        params += [("named-graph-uri", g.value) for g in named_graphs or []]
        return self._post("query", params, "application/sparql-results+json")

    def select(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        named_graphs: Sequence[ox.NamedNode] | None = None,
    ) -> tuple[list[str], list[Row]]:
        body = self._query(query, substitutions, default_graph, named_graphs)
        result = ox.parse_query_results(body, format=ox.QueryResultsFormat.JSON)
        if not isinstance(result, ox.QuerySolutions):
            raise QueryError("expected a SELECT query")
        return _rows(result)

    def ask(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
    ) -> bool:
        body = self._query(query, substitutions, default_graph, None)
        result = ox.parse_query_results(body, format=ox.QueryResultsFormat.JSON)
        if not isinstance(result, ox.QueryBoolean):
            raise QueryError("expected an ASK query")
        return bool(result)

    def insert(self, quads: Sequence[ox.Quad]) -> None:
        if quads:
            self._post("update", [("update", insert_data(quads))], "*/*")

    def drop_graph(self, graph: ox.NamedNode) -> None:
        self._post("update", [("update", f"DROP SILENT GRAPH {graph}")], "*/*")

    def graphs(self) -> list[ox.NamedNode]:
        _, rows = self.select("SELECT DISTINCT ?g WHERE { GRAPH ?g { } }")
        found = [row["g"] for row in rows if isinstance(row.get("g"), ox.NamedNode)]
        return sorted((g for g in found if isinstance(g, ox.NamedNode)), key=lambda g: g.value)

    def dump(self, fmt: ox.RdfFormat) -> bytes:
        request = urllib.request.Request(f"{self.url}/store", headers={"Accept": fmt.media_type})
        return self._send(request)

    def close(self) -> None:
        pass
