"""A second SPARQL 1.1 server: the world model on Virtuoso Open Source, started by the test (a
session fixture) when it is installed, skipped with the reason when it is not. Virtuoso's store
is shared by these tests and holds its own system graphs, so each test names its own graphs
and plants."""

from __future__ import annotations

import uuid

import pyoxigraph as ox
import pytest

from reasoner.query_machine import QueryMachine
from reasoner.store import LocalStore, RemoteStore
from reasoner.vocabulary import plant_iri
from reasoner.world_model import WorldModel
from tests.reasoner.fake_world import FakeTruss, FakeWorld
from tests.reasoner.test_decision_reads import canonical


def _unique(kind: str) -> str:
    return f"{kind}-{uuid.uuid4().hex[:8]}"


@pytest.mark.parametrize("fmt", [ox.RdfFormat.TRIG, ox.RdfFormat.N_QUADS])
def test_dump_holds_every_named_graph_with_its_quads(virtuoso_server: str,
                                                     fmt: ox.RdfFormat) -> None:
    store = RemoteStore(virtuoso_server)
    base = f"http://example.org/{_unique('dump')}/"
    g1, g2, p = ox.NamedNode(base + "g1"), ox.NamedNode(base + "g2"), ox.NamedNode(base + "p")
    quads = [ox.Quad(ox.NamedNode(base + "s"), p, ox.Literal("o"), g1),
             ox.Quad(ox.NamedNode(base + "s"), p, ox.Literal("0.25", datatype=ox.NamedNode(
                 "http://www.w3.org/2001/XMLSchema#double")), g2),
             ox.Quad(ox.BlankNode(), p, ox.NamedNode(base + "o"), g2)]
    store.insert(quads)
    assert {g1, g2} <= set(store.graphs())
    dumped = [q for q in ox.parse(store.dump(fmt), format=fmt)
              if isinstance(q.graph_name, ox.NamedNode) and q.graph_name.value.startswith(base)]
    assert sorted(str(q) for q in dumped if not isinstance(q.subject, ox.BlankNode)) == sorted(
        str(q) for q in quads[:2])
    (blank,) = [q for q in dumped if isinstance(q.subject, ox.BlankNode)]
    assert (blank.object, blank.graph_name) == (ox.NamedNode(base + "o"), g2)


def test_the_world_model_binds_inputs_on_virtuoso(virtuoso_server: str) -> None:
    wm = WorldModel(endpoint=virtuoso_server)
    a = wm.load_plant("three_truss", _unique("plant"))
    wm.load_plant("four_truss", _unique("plant"))
    assert [(t.name, t.z_min, t.z_max) for t in wm.trusses(a)] == [
        ("truss1", 0.30, 0.45), ("truss2", 0.48, 0.72), ("truss3", 0.66, 0.98)]
    query = """# Which trusses? SELECT ?truss WHERE { ?truss hg:partOf ?plant }
PREFIX hg:  <https://w3id.org/hypograph/core#>
PREFIX tom: <https://w3id.org/hypograph/tomato#>
SELECT ?plant ?truss WHERE { ?truss a tom:Truss ; hg:partOf ?plant . }"""
    _, rows = wm.run_query(query, {"plant": plant_iri(a)})
    assert len(rows) == 3  # Virtuoso's default graph is the union of its graphs


def test_a_task_runs_to_its_conclusion_on_virtuoso(virtuoso_server: str) -> None:
    wm = WorldModel(endpoint=virtuoso_server)
    plant = wm.load_plant("three_truss", _unique("plant"))
    wm.set_plant_pose(plant, [0.95, 0.0])
    world = FakeWorld([FakeTruss((0.87, 0, 0.36), hidden_from_front=True),
                       FakeTruss((0.87, 0, 0.58)), FakeTruss((0.87, 0, 0.80))])
    # Algorithm 2, whose look the fake world's look_around answers
    outcome = QueryMachine(wm, plant, world.executors(),  # type: ignore[arg-type]
                           planner="paper").run(wm.start_task(plant))
    assert outcome.status == "done" and world.calls == ["scan", "look_around"]
    assert [h.state for h in wm.hypotheses(outcome.task)] == ["superseded", "confirmed"]
    # its decisions read it in one query (select_decision.rq), as the seven queries read it
    assert canonical(wm._reads_in_one_query(outcome.task)) == canonical(
        wm._reads_one_by_one(outcome.task))


@pytest.mark.parametrize("fmt", [ox.QueryResultsFormat.JSON, ox.QueryResultsFormat.TSV])
def test_query_results_from_virtuoso_are_the_document_the_embedded_store_writes(
    virtuoso_server: str, fmt: ox.QueryResultsFormat
) -> None:
    base = f"http://example.org/{_unique('results')}/"
    g, p = ox.NamedNode(base + "g"), ox.NamedNode(base + "p")
    xsd = "http://www.w3.org/2001/XMLSchema#"
    quads = [ox.Quad(ox.NamedNode(base + "s"), p, ox.Literal("1", datatype=ox.NamedNode(xsd + "integer")), g),
             ox.Quad(ox.NamedNode(base + "t"), p, ox.Literal("chez", language="fr"), g),
             ox.Quad(ox.NamedNode(base + "u"), p, ox.Literal("0.25", datatype=ox.NamedNode(xsd + "double")), g)]
    query = "SELECT ?g ?p ?s ?o WHERE { GRAPH ?g { ?s ?p ?o } } ORDER BY ?s"
    documents = []
    for store in (LocalStore(), RemoteStore(virtuoso_server)):
        store.insert(quads)
        documents.append(store.select_serialized(query, fmt, substitutions={"g": g, "p": p}))
    assert documents[0] == documents[1]
