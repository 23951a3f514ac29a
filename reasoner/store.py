"""Store backends: one interface over an embedded pyoxigraph store and a SPARQL 1.1 endpoint.

:class:`LocalStore` wraps :class:`pyoxigraph.Store` (in memory, or on disk with a path);
:class:`RemoteStore` speaks the SPARQL 1.1 Protocol to any endpoint (``oxigraph serve`` is the
reference; Virtuoso is tested too). Both run the same query text: inputs are bound with
pyoxigraph ``substitutions=`` locally and with ``VALUES`` blocks remotely, under one rule
(:mod:`reasoner.query_inputs`), and graph scope is chosen by ``default_graph=`` /
``named_graphs=`` (pyoxigraph arguments locally, ``default-graph-uri`` / ``named-graph-uri``
protocol parameters remotely).

Note the protocol rule that both backends follow: when ``default_graph`` is given and
``named_graphs`` is not, a query sees no named graphs (so write queries either with a default
graph or with ``GRAPH`` patterns, not both).

Every query has a time bound (``timeout=`` seconds; None for none). What each backend can do:

* Locally, pyoxigraph cannot interrupt a query, but it hands out solutions lazily: the deadline
  is checked between solutions, so a query that streams (joins, cross products, paths) stops at
  the bound. An operator that must see all its input before its first solution (ORDER BY,
  GROUP BY and aggregates, ASK) is checked when it yields. With ``isolated=True`` the query runs
  in a worker thread instead and the caller stops waiting at the deadline whatever the query
  does; the abandoned evaluation runs on in the background until pyoxigraph yields its next
  solution, and is dropped then (costs a thread switch per query, ~0.1 ms).
* Remotely, connecting, sending and every read of the answer are bounded by the time left, so
  the caller gets the error at the deadline; the connection is closed, and the server stops
  when it next writes (``oxigraph serve --timeout-s`` bounds the server's own work).

On expiry a :class:`~reasoner.errors.QueryError` names the query and its bound, in one line.
"""

from __future__ import annotations

import contextlib
import http.client
import json
import os
import select
import socket
import ssl
import threading
import time
import traceback
import urllib.parse
import weakref
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Protocol, TypeVar

import pyoxigraph as ox

from reasoner.errors import QueryError, StoreError
from reasoner.query_inputs import UnreadableQuery, bind_values, check_inputs

__all__ = ["Backend", "LocalStore", "RemoteStore", "Row", "Term", "bind_values", "insert_data"]

Term = ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple
Row = dict[str, Term]
_T = TypeVar("_T")


class Backend(Protocol):
    """What the world model needs from a store.

    ``name`` names the query in errors (``select_trusses.rq``, or a user's file); ``timeout`` is
    its time bound in seconds (None: unbounded).
    """

    def select(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        named_graphs: Sequence[ox.NamedNode] | None = None,
        name: str = "the query",
        timeout: float | None = None,
        isolated: bool = False,
    ) -> tuple[list[str], list[Row]]:
        """Run a SELECT query; return its variable names and its rows."""
        ...

    def select_serialized(
        self,
        query: str,
        fmt: ox.QueryResultsFormat,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        named_graphs: Sequence[ox.NamedNode] | None = None,
        name: str = "the query",
        timeout: float | None = None,
    ) -> bytes:
        """Run a SELECT query; return its results in a SPARQL 1.1 results format.

        Written by pyoxigraph's serializer on every backend, so the same data gives the same
        document locally and remotely (blank node labels aside).
        """
        ...

    def ask(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        name: str = "the query",
        timeout: float | None = None,
    ) -> bool:
        """Run an ASK query."""
        ...

    def insert(self, quads: Sequence[ox.Quad]) -> None:
        """Add quads in one transaction: all are written or none."""
        ...

    def graphs(self) -> list[ox.NamedNode]:
        """The named graphs in the store."""
        ...

    def dump(self, fmt: ox.RdfFormat, *, prefixes: Mapping[str, str] | None = None) -> bytes:
        """The whole dataset, serialised (TriG, N-Quads or JSON-LD); ``prefixes`` shorten the
        IRIs of the formats that have prefixes (TriG)."""
        ...

    def close(self) -> None:
        """Release the store (flush an on-disk store)."""
        ...


class _Deadline:
    """The time bound of one query: when it ends, and the error that says so."""

    def __init__(self, name: str, bound: float | None) -> None:
        self.name = name
        self.bound = bound
        self.at = None if bound is None else time.monotonic() + bound

    def left(self) -> float | None:
        """Seconds left (never below a millisecond), or None when unbounded."""
        return None if self.at is None else max(self.at - time.monotonic(), 0.001)

    def passed(self) -> bool:
        return self.at is not None and time.monotonic() >= self.at

    def check(self) -> None:
        if self.passed():
            raise self.error()

    def error(self) -> QueryError:
        return QueryError(f"{self.name} ran past its {self.bound} s time bound (query_timeout)")


def _rows(solutions: ox.QuerySolutions, deadline: _Deadline | None = None,
          stop: threading.Event | None = None) -> tuple[list[str], list[Row]]:
    names = [v.value for v in solutions.variables]
    rows: list[Row] = []
    for solution in solutions:
        if deadline is not None:
            deadline.check()
        if stop is not None and stop.is_set():
            break
        row: Row = {}
        for name in names:
            value = solution[name]
            if value is not None:
                row[name] = value
        rows.append(row)
    if deadline is not None:
        deadline.check()
    return names, rows


def _in_worker(work: Callable[[], _T], deadline: _Deadline, stop: threading.Event) -> _T:
    """Run ``work`` in a daemon thread; stop waiting for it at the deadline."""
    outcome: list[_T] = []
    failure: list[BaseException] = []

    def run() -> None:
        try:
            outcome.append(work())
        except BaseException as error:  # handed to the caller
            # pyoxigraph's results must be dropped by the thread that made them: clear the
            # frames the error holds here, before it crosses to the caller's thread
            seen: BaseException | None = error
            while seen is not None:
                traceback.clear_frames(seen.__traceback__)
                seen = seen.__cause__ or seen.__context__
            failure.append(error)

    worker = threading.Thread(target=run, name=f"query {deadline.name}", daemon=True)
    worker.start()
    worker.join(deadline.left())
    if worker.is_alive():
        stop.set()  # the worker drops the rest when pyoxigraph next yields
        raise deadline.error()
    if failure:
        raise failure[0]
    return outcome[0]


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
        name: str = "the query",
        timeout: float | None = None,
        isolated: bool = False,
    ) -> tuple[list[str], list[Row]]:
        deadline = _Deadline(name, timeout)
        stop = threading.Event()

        def work() -> tuple[list[str], list[Row]]:
            result = self._run(query, substitutions, default_graph, named_graphs, name)
            if not isinstance(result, ox.QuerySolutions):
                raise QueryError(f"{name} is not a SELECT query")
            try:
                return _rows(result, None if isolated else deadline, stop)
            except (RuntimeError, ValueError, OSError) as error:  # raised while evaluating
                raise QueryError(f"query failed: {error}") from None

        if isolated and timeout is not None:
            return _in_worker(work, deadline, stop)
        return work()

    def select_serialized(
        self,
        query: str,
        fmt: ox.QueryResultsFormat,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        named_graphs: Sequence[ox.NamedNode] | None = None,
        name: str = "the query",
        timeout: float | None = None,
    ) -> bytes:
        # the serializer reads every solution in one call: bounded by the worker thread only
        deadline = _Deadline(name, timeout)

        def work() -> bytes:
            result = self._run(query, substitutions, default_graph, named_graphs, name)
            if not isinstance(result, ox.QuerySolutions):
                raise QueryError(f"{name} is not a SELECT query")
            try:
                return _serialized(result, fmt)
            except (RuntimeError, ValueError, OSError) as error:  # raised while evaluating
                raise QueryError(f"query failed: {error}") from None

        if timeout is not None:
            return _in_worker(work, deadline, threading.Event())
        return work()

    def ask(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        name: str = "the query",
        timeout: float | None = None,
    ) -> bool:
        deadline = _Deadline(name, timeout)
        result = self._run(query, substitutions, default_graph, None, name)
        if not isinstance(result, ox.QueryBoolean):
            raise QueryError(f"{name} is not an ASK query")
        deadline.check()  # pyoxigraph answers ASK in one call: checked when it returns
        return bool(result)

    def _run(
        self,
        query: str,
        substitutions: Mapping[str, Term] | None,
        default_graph: Sequence[ox.NamedNode] | None,
        named_graphs: Sequence[ox.NamedNode] | None,
        name: str,
    ) -> ox.QuerySolutions | ox.QueryBoolean | ox.QueryTriples:
        if substitutions:
            with contextlib.suppress(UnreadableQuery):  # pyoxigraph says why, below
                check_inputs(query, substitutions, name)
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

    def graphs(self) -> list[ox.NamedNode]:
        return sorted(
            (g for g in self._store.named_graphs() if isinstance(g, ox.NamedNode)),
            key=lambda g: g.value,
        )

    def dump(self, fmt: ox.RdfFormat, *, prefixes: Mapping[str, str] | None = None) -> bytes:
        data = self._store.dump(format=fmt, prefixes=dict(prefixes or {}))
        return data if data is not None else b""

    def close(self) -> None:
        if self.path is not None:
            self._store.flush()


def insert_data(quads: Iterable[ox.Quad]) -> str:
    """A SPARQL update that adds ``quads``, built from ``str()`` of pyoxigraph terms.

    It is ``INSERT DATA``, or ``INSERT { … } WHERE { }`` when a quad holds a blank node (the
    same in SPARQL 1.1, and the form Virtuoso accepts blank nodes in).
    """
    by_graph: dict[str, list[str]] = {}
    blank = False
    for quad in quads:
        graph = "" if isinstance(quad.graph_name, ox.DefaultGraph) else str(quad.graph_name)
        by_graph.setdefault(graph, []).append(f"{quad.subject} {quad.predicate} {quad.object} .")
        blank = blank or isinstance(quad.subject, ox.BlankNode) or isinstance(quad.object,
                                                                              ox.BlankNode)
    parts = []
    for graph, triples in by_graph.items():
        body = "\n".join(triples)
        parts.append(f"GRAPH {graph} {{\n{body}\n}}" if graph else body)
    return ("INSERT {\n" if blank else "INSERT DATA {\n") + "\n".join(parts) + (
        "\n} WHERE { }" if blank else "\n}")


# Every quad in one SELECT, so any SPARQL 1.1 server can be dumped (a CONSTRUCT gives triples,
# not quads; Oxigraph's GET /store is its own). The default graph holds what no named graph holds:
# on a server whose default graph is the union of its named graphs (Virtuoso) that is nothing.
_DUMP = """SELECT ?g ?s ?p ?o WHERE {
  { GRAPH ?g { ?s ?p ?o } } UNION { ?s ?p ?o MINUS { GRAPH ?h { ?s ?p ?o } } }
}"""


def _serialized(solutions: ox.QuerySolutions, fmt: ox.QueryResultsFormat) -> bytes:
    data = solutions.serialize(format=fmt)
    return data if data is not None else b""


def _parsed(body: bytes, name: str,
            read: Callable[[ox.QuerySolutions], _T]) -> _T | bool:
    """The boolean of a JSON results document, or ``read`` of its solutions."""
    result = ox.parse_query_results(body, format=ox.QueryResultsFormat.JSON)
    if isinstance(result, ox.QueryBoolean):
        return bool(result)
    if isinstance(result, ox.QuerySolutions):
        return read(result)
    raise QueryError(f"{name} is not a SELECT or ASK query")


def _relabel_blank_nodes(body: bytes) -> bytes:
    """A JSON results document with its blank node labels made valid (``b0``, ``b1``, …).

    Some servers label blank nodes with IRIs of their own (Virtuoso: ``nodeID://b10000``), which
    pyoxigraph refuses; a label only says which results name the same node, so it is renamed.
    """
    document = json.loads(body)
    labels: dict[str, str] = {}
    for binding in document.get("results", {}).get("bindings", []):
        for value in binding.values():
            if value.get("type") == "bnode":
                value["value"] = labels.setdefault(value["value"], f"b{len(labels)}")
    return json.dumps(document).encode()


def _endpoints(url: str) -> tuple[str, str]:
    """The query and update URLs of an endpoint given by its root or its query URL."""
    root = url.rstrip("/")
    if root.endswith("/query"):
        return root, root.removesuffix("/query") + "/update"
    if root.endswith("/sparql"):
        return root, root  # Virtuoso and others: one URL for both
    return root + "/query", root + "/update"


def _without_opening_comments(query: str) -> str:
    """``query`` from its first line that is neither blank nor a comment (before it, a ``#``
    cannot be inside an IRI or a string)."""
    start = 0
    while start < len(query):
        end = query.find("\n", start)
        line = query[start:] if end < 0 else query[start:end]
        if line.strip() and not line.lstrip().startswith("#"):
            break
        start = len(query) if end < 0 else end + 1
    return query[start:]


def _readable(sock: socket.socket) -> bool:
    """Whether ``sock`` has something to read (or its end was closed), without waiting."""
    if hasattr(select, "poll"):  # select() fails on descriptors past 1023
        poller = select.poll()
        poller.register(sock, select.POLLIN)
        return bool(poller.poll(0))
    return bool(select.select([sock], [], [], 0)[0])


class _Connection:
    """One kept-alive HTTP/1.1 connection to an endpoint's host.

    Opening a connection per request cost more than the query (about 1 ms on loopback, against
    0.1 ms for a decision's query on the server), so one is kept per thread and host. A request
    goes out in one write, head and body together: ``http.client`` writes them apart, and the
    second write wakes the server a second time (about 0.1 ms a request on loopback here, and a
    long tail under load). The answer is read by ``http.client``'s own parser.
    """

    def __init__(self, parts: urllib.parse.SplitResult) -> None:
        self.https = parts.scheme == "https"
        self.netloc = parts.netloc
        self.host = parts.hostname or ""
        self.port = parts.port or (443 if self.https else 80)
        self.sock: socket.socket | None = None
        self.pid = os.getpid()  # a forked child opens its own (closing a copy is harmless)

    def is_open(self) -> bool:
        """Whether a kept connection is there and looks usable: an idle connection with
        something to read has been closed by the server (or holds stray bytes), and is closed
        here too."""
        if self.sock is not None and _readable(self.sock):
            self.close()
        return self.sock is not None

    def close(self) -> None:
        if self.sock is not None:
            self.sock.close()
            self.sock = None

    def exchange(self, method: str, target: str, data: bytes, headers: Mapping[str, str],
                 deadline: _Deadline | None, timeout: float) -> tuple[int, str, bytes]:
        """Send one request and read its whole answer: status, reason and body. With a
        deadline every step is bounded by the time left, else by ``timeout``."""
        left = deadline.left() if deadline is not None else None
        bound = timeout if left is None else left
        if self.sock is None:
            sock = socket.create_connection((self.host, self.port), bound)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            if self.https:
                sock = ssl.create_default_context().wrap_socket(sock, server_hostname=self.host)
            self.sock = sock
        sock = self.sock
        sock.settimeout(bound)
        head = [f"{method} {target} HTTP/1.1", f"Host: {self.netloc}",
                *(f"{name}: {value}" for name, value in headers.items()),
                f"Content-Length: {len(data)}", "", ""]
        sock.sendall("\r\n".join(head).encode("latin-1") + data)
        response = http.client.HTTPResponse(sock, method=method)
        try:
            response.begin()
            chunks = []
            while True:
                if deadline is not None:
                    deadline.check()
                    sock.settimeout(deadline.left())
                chunk = response.read1(1 << 16)
                if not chunk:
                    break
                chunks.append(chunk)
        finally:
            response.close()
        if response.will_close:
            self.close()
        return response.status, response.reason, b"".join(chunks)


class RemoteStore:
    """A SPARQL 1.1 endpoint (the Protocol for queries and updates; dumps by a SELECT).

    ``url`` is the server root (``http://127.0.0.1:7878``, as ``oxigraph serve``: queries at
    ``…/query``, updates at ``…/update``), its query URL (``…/query``), or one URL for both
    (``…/sparql``, as Virtuoso); ``update_url`` overrides the update URL. ``timeout`` bounds
    connecting and each read of an update, a listing or a dump (seconds); a query has its own
    bound (see the module). Each thread keeps one HTTP/1.1 connection per host (see
    :class:`_Connection`); :meth:`close` closes them all.
    """

    def __init__(self, url: str, *, timeout: float = 10.0, update_url: str | None = None) -> None:
        parts = urllib.parse.urlsplit(url)
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise StoreError(f"endpoint {url!r} is not an http(s) URL")
        self.url = url.rstrip("/")
        self.query_url, self.update_url = _endpoints(url)
        if update_url is not None:
            self.update_url = update_url
        self.timeout = timeout
        self._local = threading.local()  # each thread's kept-alive connections, by host
        self._lock = threading.Lock()
        # every thread's connections, for close(); a thread's go when it ends
        self._open: weakref.WeakSet[_Connection] = weakref.WeakSet()
        self.ask("ASK WHERE { }", timeout=timeout)  # fail now, clearly, if nobody answers

    def _post(self, url: str, params: list[tuple[str, str]], accept: str,
              deadline: _Deadline | None = None, *, idempotent: bool = True) -> bytes:
        data = urllib.parse.urlencode(params).encode()
        headers = {"Accept": accept, "Content-Type": "application/x-www-form-urlencoded"}
        return self._send("POST", url, data, headers, deadline, idempotent=idempotent)

    def _send(self, method: str, url: str, data: bytes | None, headers: dict[str, str],
              deadline: _Deadline | None, *, idempotent: bool = True) -> bytes:
        """One HTTP exchange on this thread's kept-alive connection to the host of ``url``.

        With a deadline, connecting, sending and every read are bounded by the time left. A
        connection that failed, timed out or was left half read is closed (the next request
        connects again). Servers close idle kept-alive connections whenever they like: an
        ``idempotent`` request (a query; an ``INSERT DATA``, since a store is a set of quads)
        that finds its reused connection closed before any answer is sent once more on a new
        one.
        """
        parts = urllib.parse.urlsplit(url)
        target = parts.path or "/"
        if parts.query:
            target += f"?{parts.query}"
        connections: dict[tuple[str, str], _Connection] = (
            self._local.__dict__.setdefault("connections", {}))
        key = (parts.scheme, parts.netloc)
        connection = connections.get(key)
        if connection is None or connection.pid != os.getpid():
            if connection is not None:  # inherited by a fork: the parent's, to drop, not to share
                connection.close()
            connection = connections[key] = _Connection(parts)
            with self._lock:
                self._open.add(connection)
        while True:
            reused = connection.is_open()
            try:
                status, reason, body = connection.exchange(
                    method, target, data or b"", headers, deadline, self.timeout)
                break
            except (http.client.RemoteDisconnected, BrokenPipeError, ConnectionResetError,
                    ConnectionAbortedError) as error:
                connection.close()
                if not (reused and idempotent):
                    raise StoreError(f"endpoint {self.url} does not answer: {error}") from None
            except TimeoutError:
                connection.close()
                if deadline is not None and deadline.passed():
                    raise deadline.error() from None
                raise StoreError(f"endpoint {self.url} did not answer within {self.timeout} s"
                                 ) from None
            except (OSError, http.client.HTTPException) as error:
                connection.close()
                raise StoreError(f"endpoint {self.url} does not answer: {error}") from None
            except BaseException:  # e.g. the deadline's QueryError: the answer is half read
                connection.close()
                raise
        if status >= 400:
            lines = body.decode(errors="replace").strip().splitlines()
            detail = lines[0] if lines else reason
            if status == 400:
                raise QueryError(f"endpoint {self.url} rejected the request: {detail}")
            raise StoreError(f"endpoint {self.url} answered {status}: {detail}")
        return body

    def _query(
        self,
        query: str,
        substitutions: Mapping[str, Term] | None,
        default_graph: Sequence[ox.NamedNode] | None,
        named_graphs: Sequence[ox.NamedNode] | None,
        name: str,
        timeout: float | None,
    ) -> bytes:
        """The endpoint's JSON results document for ``query``.

        Sent as a form (the Protocol's "query via URL-encoded POST"; Virtuoso 7 never answers a
        query POSTed directly), without the comment lines it opens with: percent-encoding is a
        tenth of a query's time over HTTP, and a shipped query's opening comment is half its
        text.
        """
        text = _without_opening_comments(bind_values(query, substitutions or {}, name))
        params = [("query", text)]
        params += [("default-graph-uri", g.value) for g in default_graph or []]
        params += [("named-graph-uri", g.value) for g in named_graphs or []]
        deadline = _Deadline(name, timeout)
        return self._post(self.query_url, params, "application/sparql-results+json", deadline)

    def _results(self, body: bytes, name: str,
                 read: Callable[[ox.QuerySolutions], _T]) -> _T | bool:
        """The boolean of a JSON results document, or ``read`` of its solutions."""
        try:
            try:
                return _parsed(body, name, read)
            except SyntaxError as error:
                if "bnode" not in str(error):
                    raise
                return _parsed(_relabel_blank_nodes(body), name, read)
        except (SyntaxError, ValueError) as error:
            raise StoreError(f"endpoint {self.url} answered {name} with no SPARQL results: "
                             f"{error}") from None

    def select(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        named_graphs: Sequence[ox.NamedNode] | None = None,
        name: str = "the query",
        timeout: float | None = None,
        isolated: bool = False,
    ) -> tuple[list[str], list[Row]]:
        body = self._query(query, substitutions, default_graph, named_graphs, name, timeout)
        result = self._results(body, name, _rows)
        if isinstance(result, bool):
            raise QueryError(f"{name} is not a SELECT query")
        return result

    def select_serialized(
        self,
        query: str,
        fmt: ox.QueryResultsFormat,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        named_graphs: Sequence[ox.NamedNode] | None = None,
        name: str = "the query",
        timeout: float | None = None,
    ) -> bytes:
        # asked for JSON whatever the format and written again by pyoxigraph: every endpoint
        # then gives the document the embedded store gives
        body = self._query(query, substitutions, default_graph, named_graphs, name, timeout)
        result = self._results(body, name, lambda solutions: _serialized(solutions, fmt))
        if isinstance(result, bool):
            raise QueryError(f"{name} is not a SELECT query")
        return result

    def ask(
        self,
        query: str,
        *,
        substitutions: Mapping[str, Term] | None = None,
        default_graph: Sequence[ox.NamedNode] | None = None,
        name: str = "the query",
        timeout: float | None = None,
    ) -> bool:
        body = self._query(query, substitutions, default_graph, None, name, timeout)
        result = self._results(body, name, _rows)
        if not isinstance(result, bool):
            raise QueryError(f"{name} is not an ASK query")
        return result

    def insert(self, quads: Sequence[ox.Quad]) -> None:
        if quads:
            update = insert_data(quads)
            self._post(self.update_url, [("update", update)], "*/*",
                       idempotent=update.startswith("INSERT DATA"))

    def graphs(self) -> list[ox.NamedNode]:
        _, rows = self.select("SELECT DISTINCT ?g WHERE { GRAPH ?g { } }", name="the graph list")
        found = [row["g"] for row in rows if isinstance(row.get("g"), ox.NamedNode)]
        if not found:  # a server that lists no graph for an empty pattern (Virtuoso): scan
            _, rows = self.select("SELECT DISTINCT ?g WHERE { GRAPH ?g { ?s ?p ?o } }",
                                  name="the graph list")
            found = [row["g"] for row in rows if isinstance(row.get("g"), ox.NamedNode)]
        return sorted((g for g in found if isinstance(g, ox.NamedNode)), key=lambda g: g.value)

    def dump(self, fmt: ox.RdfFormat, *, prefixes: Mapping[str, str] | None = None) -> bytes:
        body = self._query(_DUMP, None, None, None, "the dump", None)
        result = self._results(body, "the dump", _rows)
        if isinstance(result, bool):
            raise StoreError(f"endpoint {self.url} answered the dump with a boolean")
        quads = []
        for row in result[1]:
            g, s, p, o = row.get("g"), row.get("s"), row.get("p"), row.get("o")
            if not isinstance(s, ox.NamedNode | ox.BlankNode | ox.Triple) or o is None:
                continue
            if not isinstance(p, ox.NamedNode):
                continue
            graph = g if isinstance(g, ox.NamedNode | ox.BlankNode) else ox.DefaultGraph()
            quads.append(ox.Quad(s, p, o, graph))
        return ox.serialize(quads, format=fmt, prefixes=dict(prefixes or {})) or b""

    def close(self) -> None:
        """Close the kept-alive connections of every thread."""
        with self._lock:
            for connection in list(self._open):
                connection.close()
