"""A dump holds the whole dataset, the same on the embedded store and on an endpoint (which is
dumped by one portable SELECT over the named graphs and the default graph, not by a server's own
graph-store extension)."""

from __future__ import annotations

import pyoxigraph as ox
import pytest

from reasoner.store import LocalStore, RemoteStore

E = "http://example.org/"
QUADS = [
    ox.Quad(ox.NamedNode(E + "s"), ox.NamedNode(E + "p"), ox.Literal("in g1"), ox.NamedNode(E + "g1")),
    ox.Quad(ox.NamedNode(E + "s"), ox.NamedNode(E + "p"), ox.Literal("0.5", datatype=ox.NamedNode(
        "http://www.w3.org/2001/XMLSchema#decimal")), ox.NamedNode(E + "g2")),
    ox.Quad(ox.NamedNode(E + "s"), ox.NamedNode(E + "p"), ox.Literal("chez", language="fr")),
    ox.Quad(ox.NamedNode(E + "s"), ox.NamedNode(E + "p"), ox.Literal("in both"), ox.NamedNode(E + "g1")),
    ox.Quad(ox.NamedNode(E + "s"), ox.NamedNode(E + "p"), ox.Literal("in both")),
]


def _named_and_default(data: bytes, fmt: ox.RdfFormat) -> tuple[set[str], set[str]]:
    dataset = list(ox.parse(data, format=fmt))
    named = {str(q) for q in dataset if not isinstance(q.graph_name, ox.DefaultGraph)}
    default = {str(q.triple) for q in dataset if isinstance(q.graph_name, ox.DefaultGraph)}
    return named, default


@pytest.mark.parametrize("fmt", [ox.RdfFormat.TRIG, ox.RdfFormat.N_QUADS])
def test_an_endpoint_dump_holds_the_quads_a_local_dump_holds(endpoint: str,
                                                             fmt: ox.RdfFormat) -> None:
    local, remote = LocalStore(), RemoteStore(endpoint)
    for store in (local, remote):
        store.insert(QUADS)
    named, default = _named_and_default(remote.dump(fmt), fmt)
    local_named, local_default = _named_and_default(local.dump(fmt), fmt)
    assert named == local_named and len(named) == 3
    # the default graph's own triples; one that a named graph holds too is dumped in that graph
    assert default == {str(QUADS[2].triple)}
    assert local_default - default == {str(QUADS[4].triple)}


def test_a_blank_node_keeps_its_identity_across_graphs_in_an_endpoint_dump(endpoint: str) -> None:
    node, p = ox.BlankNode(), ox.NamedNode(E + "p")
    remote = RemoteStore(endpoint)
    remote.insert([ox.Quad(node, p, ox.Literal("a"), ox.NamedNode(E + "g1")),
                   ox.Quad(node, p, ox.Literal("b"), ox.NamedNode(E + "g2"))])
    subjects = {q.subject for q in ox.parse(remote.dump(ox.RdfFormat.N_QUADS),
                                            format=ox.RdfFormat.N_QUADS)}
    assert len(subjects) == 1 and isinstance(next(iter(subjects)), ox.BlankNode)
