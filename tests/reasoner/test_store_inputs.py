"""Inputs are bound the same way on the embedded store (pyoxigraph ``substitutions=``) and on an
endpoint (``VALUES`` blocks written into the query): a table of queries, each run on both, with
the rows expected; and the inputs a query cannot bind fail on both with one message."""

from __future__ import annotations

from collections.abc import Iterator

import pyoxigraph as ox
import pytest

from reasoner.errors import QueryError
from reasoner.query_inputs import bind_values
from reasoner.store import Backend, LocalStore, RemoteStore, Term
from reasoner.vocabulary import plant_iri
from reasoner.world_model import WorldModel

E = "http://e/"


def _n(name: str) -> ox.NamedNode:
    return ox.NamedNode(E + name)


# a -p-> b -p-> c -p-> a, x -p-> y, and a -q-> "1" in the default graph; a -r-> b in graph g
QUADS = [ox.Quad(_n(s), _n("p"), _n(o)) for s, o in [("a", "b"), ("b", "c"), ("c", "a"), ("x", "y")]]
QUADS += [ox.Quad(_n("a"), _n("q"), ox.Literal("1")), ox.Quad(_n("a"), _n("r"), _n("b"), _n("g"))]
PREFIX = "PREFIX : <http://e/>\n"

# name: (query, inputs, expected rows as {variable: local name}); every case runs on both stores
CASES: dict[str, tuple[str, dict[str, Term], list[dict[str, str]]]] = {
    "a comment saying WHERE { does not move the binding": (
        "SELECT ?x ?o  # ask: SELECT ?o WHERE { ?x :p ?o }\nWHERE { ?x :p ?o }",
        {"x": _n("a")}, [{"x": "a", "o": "b"}]),
    "nor does a string saying WHERE {": (
        "SELECT ?x ?o WHERE { ?x :p ?o FILTER(STR(?o) != 'WHERE { ?x :p ?o }') }",
        {"x": _n("a")}, [{"x": "a", "o": "b"}]),
    "a query without the WHERE keyword": (
        "SELECT ?x ?o { ?x :p ?o }", {"x": _n("b")}, [{"x": "b", "o": "c"}]),
    "FILTER NOT EXISTS sees the input": (
        "SELECT ?x ?s WHERE { ?s :p ?o FILTER NOT EXISTS { ?x :p ?s } }",
        {"x": _n("c")}, [{"x": "c", "s": s} for s in ("b", "c", "x")]),
    "so does a FILTER NOT EXISTS in a nested group": (
        "SELECT ?x ?s WHERE { { ?s :p ?o FILTER NOT EXISTS { ?x :p ?s } } }",
        {"x": _n("c")}, [{"x": "c", "s": s} for s in ("b", "c", "x")]),
    "a FILTER in a UNION branch sees the input": (
        "SELECT ?x ?s WHERE { { ?s :p ?o FILTER(?s = ?x) } UNION { ?s :q ?o } }",
        {"x": _n("a")}, [{"x": "a", "s": "a"}, {"x": "a", "s": "a"}]),
    "a FILTER in a GRAPH group sees the input": (
        "SELECT ?x ?s WHERE { GRAPH ?g { ?s :r ?o FILTER(?s = ?x) } }",
        {"x": _n("a")}, [{"x": "a", "s": "a"}]),
    "a FILTER inside OPTIONAL's nested group sees the input": (
        "SELECT ?x ?s ?v WHERE { ?s :p ?o OPTIONAL { { ?s :p ?v FILTER(?v = ?x) } } }",
        {"x": _n("b")}, [{"x": "b", "s": "a", "v": "b"}, {"x": "b", "s": "b"},
                         {"x": "b", "s": "c"}, {"x": "b", "s": "x"}]),
    "MINUS with the input": (
        "SELECT ?x ?s WHERE { ?s :p ?o MINUS { ?s :p ?x } }",
        {"x": _n("b")}, [{"x": "b", "s": s} for s in ("b", "c", "x")]),
    "a sub-select that projects the input sees it": (
        "SELECT ?x ?o WHERE { { SELECT ?x ?o WHERE { ?s :p ?o FILTER(?s = ?x) } } }",
        {"x": _n("a")}, [{"x": "a", "o": "b"}]),
    "a sub-select that does not project it has its own ?x": (
        "SELECT ?x ?o WHERE { { SELECT ?o WHERE { ?x :p ?o } } }",
        {"x": _n("a")}, [{"x": "a", "o": o} for o in ("a", "b", "c", "y")]),
    "a WHERE clause that is a sub-select": (
        "SELECT ?x ?o WHERE { SELECT ?x ?o WHERE { ?s :p ?o FILTER(?s = ?x) } }",
        {"x": _n("a")}, [{"x": "a", "o": "b"}]),
    "two inputs": (
        "SELECT ?x ?y ?o WHERE { ?x :p ?o . ?o :p ?y }",
        {"x": _n("a"), "y": _n("c")}, [{"x": "a", "y": "c", "o": "b"}]),
    "a literal input": (
        "SELECT ?v ?s WHERE { ?s :q ?v }", {"v": ox.Literal("1")}, [{"v": "1", "s": "a"}]),
    "an input the pattern does not use is still returned": (
        "SELECT ?x ?o WHERE { ?s :p ?o } ORDER BY ?o LIMIT 1",
        {"x": _n("a")}, [{"x": "a", "o": "a"}]),
    "SELECT * with an input its pattern binds": (
        "SELECT * WHERE { ?x :p ?o }", {"x": _n("a")}, [{"x": "a", "o": "b"}]),
    "GROUP BY the input": (
        "SELECT ?x (COUNT(*) AS ?n) WHERE { ?x :p ?o } GROUP BY ?x",
        {"x": _n("a")}, [{"x": "a", "n": "1"}]),
    "a graph name as input": (
        "SELECT ?g ?s WHERE { GRAPH ?g { ?s ?p ?o } }", {"g": _n("nowhere")}, []),
}

# name: (query, inputs, start of the one message both stores give)
REFUSED: dict[str, tuple[str, dict[str, Term], str]] = {
    "an input not in the SELECT projection": (
        "SELECT ?o WHERE { ?x :p ?o }", {"x": _n("a")},
        "input ?x is not in the SELECT projection of the query"),
    "an input SELECT * does not bind (used in a FILTER only)": (
        "SELECT * WHERE { ?s :p ?o FILTER(?s != ?x) }", {"x": _n("a")},
        "input ?x is not in the SELECT projection of the query"),
    "an input the query assigns itself with BIND": (
        "SELECT ?x WHERE { ?s :p ?o BIND(?s AS ?x) }", {"x": _n("a")},
        "the query assigns ?x itself"),
    "an input the SELECT clause assigns": (
        "SELECT (?o AS ?x) WHERE { ?s :p ?o }", {"x": _n("a")}, "the query assigns ?x itself"),
    "an input copied bare, which pyoxigraph would leave unbound": (
        "SELECT ?x ?y WHERE { ?s :p ?o BIND(?x AS ?y) }", {"x": _n("a")},
        "the query copies input ?x bare"),
}


@pytest.fixture(params=["local", "remote"])
def store(request: pytest.FixtureRequest) -> Iterator[Backend]:
    backend: Backend = (LocalStore() if request.param == "local"
                        else RemoteStore(request.getfixturevalue("endpoint")))
    backend.insert(QUADS)
    yield backend
    backend.close()


def _key(row: dict[str, str]) -> list[tuple[str, str]]:
    return sorted(row.items())


@pytest.mark.parametrize("case", CASES)
def test_an_input_is_bound_the_same_way_on_both_stores(store: Backend, case: str) -> None:
    query, inputs, expected = CASES[case]
    _, rows = store.select(PREFIX + query, substitutions=inputs)
    found = [{k: v.value.removeprefix(E) for k, v in row.items()} for row in rows]
    assert sorted(found, key=_key) == sorted(expected, key=_key)


@pytest.mark.parametrize("case", REFUSED)
def test_an_input_the_query_cannot_bind_is_refused_with_one_message(store: Backend,
                                                                    case: str) -> None:
    query, inputs, message = REFUSED[case]
    with pytest.raises(QueryError, match="^" + message.replace("?", r"\?")):
        store.select(PREFIX + query, substitutions=inputs)


def test_an_ask_query_binds_any_variable(store: Backend) -> None:
    assert store.ask("ASK { ?x <http://e/p> <http://e/b> }", substitutions={"x": _n("a")})
    assert not store.ask("ASK { ?x <http://e/p> <http://e/b> }", substitutions={"x": _n("b")})


def test_the_values_blocks_open_the_where_clause_and_each_group_using_the_input() -> None:
    text = ("SELECT ?t ?d WHERE {  # inputs: ?t. A comment: WHERE { ?t }\n"
            "  ?d <http://e/in> ?t .\n"
            "  FILTER NOT EXISTS { ?d <http://e/seen> ?t }\n"
            "  OPTIONAL { ?d <http://e/size> ?s }\n"
            "}")
    bound = bind_values(text, {"t": _n("task")})
    values = ' VALUES (?t) { (<http://e/task>) }'
    assert bound.count(values) == 2, "the WHERE clause and the NOT EXISTS, not the OPTIONAL"
    assert bound.startswith("SELECT ?t ?d WHERE {" + values + "  # inputs: ?t. A comment: WHERE")
    assert "NOT EXISTS {" + values + " ?d <http://e/seen> ?t }" in bound


def test_a_blank_node_cannot_be_bound_on_an_endpoint() -> None:
    with pytest.raises(QueryError, match="blank node"):
        bind_values("SELECT ?x WHERE { ?x ?p ?o }", {"x": ox.BlankNode()})


def test_a_comment_with_where_keeps_the_binding_in_the_world_model(wm: WorldModel) -> None:
    # an endpoint once got the VALUES block inside this comment, and answered for every plant
    a = wm.load_plant("three_truss", "row1-plant1")
    wm.load_plant("four_truss", "row1-plant2")
    query = """# Which trusses? Think of it as SELECT ?truss WHERE { ?truss hg:partOf ?plant }
PREFIX hg:  <https://w3id.org/hypograph/core#>
PREFIX tom: <https://w3id.org/hypograph/tomato#>
SELECT ?plant ?truss WHERE { ?truss a tom:Truss ; hg:partOf ?plant . }"""
    graphs = wm.graphs()
    _, rows = wm.run_query(query, {"plant": plant_iri(a)}, default_graph=graphs,
                           named_graphs=graphs)
    assert len(rows) == 3
    assert {row["plant"] for row in rows} == {plant_iri(a)}
