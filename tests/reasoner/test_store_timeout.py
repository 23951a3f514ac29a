"""Every query has a time bound, on the embedded store and on the endpoint: a query past it is
one error naming the query file and the bound, never a hang. The slow query is a cross product
of 1,500 triples with itself (2.25 million pairs)."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pyoxigraph as ox
import pytest

from reasoner.errors import InputError, QueryError
from reasoner.store import Backend, LocalStore, RemoteStore
from reasoner.world_model import DEFAULT_QUERY_TIMEOUT, WorldModel
from reasoner.world_model import session as session_module

P = ox.NamedNode("http://e/p")
TRIPLES = [ox.Quad(ox.NamedNode(f"http://e/s{i}"), P, ox.Literal(str(i)), ox.NamedNode("http://e/g"))
           for i in range(1500)]
CROSS = "SELECT ?a ?b WHERE { GRAPH ?g { ?a <http://e/p> ?x . ?b <http://e/p> ?y } }"
# an aggregate sees all its input before its one row: pyoxigraph cannot be stopped inside it
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?a <http://e/p> ?x . ?b <http://e/p> ?y } }"
BOUND = 0.3


@pytest.fixture(params=["local", "remote"])
def slow_store(request: pytest.FixtureRequest) -> Iterator[Backend]:
    backend: Backend = (LocalStore() if request.param == "local"
                        else RemoteStore(request.getfixturevalue("endpoint")))
    backend.insert(TRIPLES)
    yield backend
    backend.close()


def test_a_streaming_query_stops_at_its_bound(slow_store: Backend) -> None:
    start = time.monotonic()
    with pytest.raises(QueryError, match=r"^slow\.rq ran past its 0\.3 s time bound"):
        slow_store.select(CROSS, name="slow.rq", timeout=BOUND)
    assert time.monotonic() - start < 5, "2.25 million rows were not all read"


def test_an_aggregate_in_a_worker_is_abandoned_at_its_bound(slow_store: Backend) -> None:
    start = time.monotonic()
    with pytest.raises(QueryError, match=r"^count\.rq ran past its 0\.3 s time bound"):
        slow_store.select(COUNT, name="count.rq", timeout=BOUND, isolated=True)
    assert time.monotonic() - start < 2 * BOUND + 1


def test_in_the_calling_thread_an_aggregate_is_refused_when_it_yields() -> None:
    # the honest limit of the embedded store without a worker: the answer comes late, and is
    # refused, never returned
    store = LocalStore()
    store.insert(TRIPLES)
    with pytest.raises(QueryError, match=r"ran past its 0\.01 s time bound"):
        store.select(COUNT, name="count.rq", timeout=0.01)


def test_a_fast_query_within_its_bound_answers(slow_store: Backend) -> None:
    _, rows = slow_store.select("SELECT ?a WHERE { GRAPH ?g { ?a <http://e/p> \"7\" } }",
                                timeout=BOUND, isolated=True)
    assert [r["a"] for r in rows] == [ox.NamedNode("http://e/s7")]


def test_the_world_model_names_the_shipped_query_file(any_wm: WorldModel,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    any_wm.insert(TRIPLES)
    any_wm.query_timeout = BOUND
    shipped = session_module.query_text
    monkeypatch.setattr(session_module, "query_text",
                        lambda name: CROSS if name == "select_detections" else shipped(name))
    with pytest.raises(QueryError) as raised:
        any_wm.select("select_detections")
    assert str(raised.value) == "select_detections.rq ran past its 0.3 s time bound (query_timeout)"


def test_a_users_query_file_is_named_and_stopped_at_the_bound(any_wm: WorldModel) -> None:
    any_wm.insert(TRIPLES)
    any_wm.query_timeout = BOUND
    with pytest.raises(QueryError, match=r"^mine\.rq ran past its 0\.3 s time bound"):
        any_wm.run_query(COUNT, name="mine.rq")


def test_the_time_bound_is_an_option_with_a_default() -> None:
    assert WorldModel(load_ontology=False).query_timeout == DEFAULT_QUERY_TIMEOUT == 10.0
    assert WorldModel(load_ontology=False, query_timeout=None).query_timeout is None
    with pytest.raises(InputError, match="query_timeout must be a positive number"):
        WorldModel(load_ontology=False, query_timeout=0)
