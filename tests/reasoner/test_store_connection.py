"""The endpoint backend keeps its HTTP connection: queries share one, a connection the server
closed is opened again, a query is sent again when its reused connection was closed under it
(an update that is not idempotent is not), and a query cut off at its time bound leaves no half
read answer behind for the next."""

from __future__ import annotations

import os
import socket
import socketserver
import threading
from collections.abc import Callable, Iterator

import pyoxigraph as ox
import pytest

from reasoner.errors import QueryError, StoreError
from reasoner.store import RemoteStore

SELECT_ONE = "SELECT ?n WHERE { BIND(1 AS ?n) }"
ANSWERS = {
    "ask": b'{"head":{},"boolean":true}',
    "select": b'{"head":{"vars":["n"]},"results":{"bindings":'
              b'[{"n":{"type":"literal","value":"1"}}]}}',
}


class FakeEndpoint(socketserver.ThreadingTCPServer):
    """An HTTP/1.1 server that answers SPARQL requests with fixed documents, following a script:
    for the k-th request on a connection, ``script(k)`` says "answer", or "drop" (close without
    answering), or "answer-and-close" (answer, then close without saying so)."""

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, script: Callable[[int], str]) -> None:
        super().__init__(("127.0.0.1", 0), Handler)
        self.script = script
        self.requests: list[bytes] = []
        self.connections = 0
        self.closed = threading.Semaphore(0)  # released after each "answer-and-close"

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.server_address[1]}"


class Handler(socketserver.StreamRequestHandler):
    server: FakeEndpoint

    def handle(self) -> None:
        self.server.connections += 1
        k = 0
        while True:
            head = b""
            while not head.endswith(b"\r\n\r\n"):
                byte = self.rfile.read(1)
                if not byte:
                    return
                head += byte
            length = next(int(line.split(b":")[1]) for line in head.split(b"\r\n")
                          if line.lower().startswith(b"content-length"))
            body = self.rfile.read(length)
            self.server.requests.append(body)
            action = self.server.script(k)
            k += 1
            if action == "drop":
                return
            if body.startswith(b"update="):
                self.wfile.write(b"HTTP/1.1 204 No Content\r\nContent-Length: 0\r\n\r\n")
            else:
                answer = ANSWERS["ask" if body.startswith(b"query=ASK") else "select"]
                self.wfile.write(b"HTTP/1.1 200 OK\r\nContent-Type: application/sparql-results"
                                 b"+json\r\nContent-Length: %d\r\n\r\n%s" % (len(answer), answer))
            self.wfile.flush()
            if action == "answer-and-close":
                self.connection.shutdown(socket.SHUT_RDWR)
                self.server.closed.release()
                return


@pytest.fixture
def fake() -> Iterator[Callable[[Callable[[int], str]], FakeEndpoint]]:
    servers: list[FakeEndpoint] = []

    def start(script: Callable[[int], str]) -> FakeEndpoint:
        server = FakeEndpoint(script)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.shutdown()
        server.server_close()


def test_queries_share_one_connection(fake: Callable[[Callable[[int], str]], FakeEndpoint]
                                      ) -> None:
    server = fake(lambda k: "answer")
    store = RemoteStore(server.url)
    for _ in range(5):
        assert store.select(SELECT_ONE)[1] == [{"n": ox.Literal("1")}]
    assert (server.connections, len(server.requests)) == (1, 6)  # the opening ASK and 5


def test_a_connection_the_server_closed_is_opened_again(
        fake: Callable[[Callable[[int], str]], FakeEndpoint]) -> None:
    server = fake(lambda k: "answer-and-close")
    store = RemoteStore(server.url)
    blank = ox.Quad(ox.BlankNode(), ox.NamedNode("http://e/p"), ox.Literal("o"),
                    ox.NamedNode("http://e/g"))
    for _ in range(3):  # an update that must not be sent twice finds its connection closed
        assert server.closed.acquire(timeout=10)  # while it was idle (as servers do)
        store.insert([blank])
    assert server.closed.acquire(timeout=10)
    assert store.select(SELECT_ONE)[1] == [{"n": ox.Literal("1")}]
    assert (server.connections, len(server.requests)) == (5, 5)  # each request sent once


def test_a_query_whose_kept_connection_drops_is_sent_again(
        fake: Callable[[Callable[[int], str]], FakeEndpoint]) -> None:
    server = fake(lambda k: "drop" if k == 1 else "answer")  # the second on each connection
    store = RemoteStore(server.url)
    assert store.select(SELECT_ONE)[1] == [{"n": ox.Literal("1")}]
    assert (server.connections, len(server.requests)) == (2, 3)


def test_an_update_with_blank_nodes_is_not_sent_twice(
        fake: Callable[[Callable[[int], str]], FakeEndpoint]) -> None:
    server = fake(lambda k: "drop" if k == 1 else "answer")
    store = RemoteStore(server.url)
    quad = ox.Quad(ox.BlankNode(), ox.NamedNode("http://e/p"), ox.Literal("o"),
                   ox.NamedNode("http://e/g"))
    with pytest.raises(StoreError, match="does not answer"):
        store.insert([quad])
    assert len(server.requests) == 2  # the opening ASK, the update once
    ground = ox.Quad(ox.NamedNode("http://e/s"), quad.predicate, quad.object, quad.graph_name)
    store.insert([ground])  # a new connection: its second request is dropped, and resent
    store.insert([ground])
    assert len(server.requests) == 5


def test_a_query_cut_off_at_its_bound_leaves_the_connection_clean(endpoint: str) -> None:
    store = RemoteStore(endpoint)
    p = ox.NamedNode("http://e/p")
    store.insert([ox.Quad(ox.NamedNode(f"http://e/s{i}"), p, ox.Literal(str(i)),
                          ox.NamedNode("http://e/g")) for i in range(1500)])
    cross = "SELECT ?a ?b WHERE { GRAPH ?g { ?a <http://e/p> ?x . ?b <http://e/p> ?y } }"
    with pytest.raises(QueryError, match=r"ran past its 0\.3 s time bound"):
        store.select(cross, timeout=0.3)
    assert store.select(SELECT_ONE, timeout=5)[1] == [{"n": ox.Literal(1)}]


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_a_forked_child_opens_its_own_connection(
        fake: Callable[[Callable[[int], str]], FakeEndpoint]) -> None:
    server = fake(lambda k: "answer")
    store = RemoteStore(server.url)
    child = os.fork()
    if child == 0:  # the child: one query, on a connection of its own, and out
        ok = False
        try:
            ok = store.select(SELECT_ONE)[1] == [{"n": ox.Literal("1")}]
        finally:
            os._exit(0 if ok else 1)
    _, status = os.waitpid(child, 0)
    assert os.waitstatus_to_exitcode(status) == 0
    assert store.select(SELECT_ONE)[1] == [{"n": ox.Literal("1")}]  # the parent's still works
    assert (server.connections, len(server.requests)) == (2, 3)
