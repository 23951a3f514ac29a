"""What ``hypograph query --format`` and ``hypograph dump`` write is read by the standard tools:
the SPARQL 1.1 results formats as rdflib parses them (full IRIs, typed literals), and a dump that
parses back to the same quads; the same document from an embedded store and from an endpoint."""

from __future__ import annotations

import io
from pathlib import Path

import pyoxigraph as ox
import pytest
import rdflib
from rdflib.query import Result

from reasoner.cli import main
from tests.conftest import DATA

PLANT = "https://w3id.org/hypograph/plant/five_truss/"
XSD = "http://www.w3.org/2001/XMLSchema#"
QUERY = """PREFIX hg: <https://w3id.org/hypograph/core#>
PREFIX tom: <https://w3id.org/hypograph/tomato#>
SELECT ?truss ?rank ?zMin ?label ?none WHERE {
  ?truss a tom:Truss ; hg:rank ?rank .
  ?c hg:target ?truss ; hg:zMin ?zMin ; hg:source/a tom:Stem .
  BIND(STRLANG(CONCAT("truss ", STR(?rank)), "en") AS ?label)
} ORDER BY ?rank
"""


@pytest.fixture
def stores(tmp_path: Path, endpoint: str, capsys: pytest.CaptureFixture[str]) -> dict[str, list[str]]:
    """The five-truss plant loaded in an on-disk store and on ``oxigraph serve``."""
    folder = str(tmp_path / "wm")
    for where in (["--store", folder], ["--endpoint", endpoint]):
        assert main(["load", str(DATA / "five_truss.ttl"), *where]) == 0
    capsys.readouterr()
    return {"local": ["--store", folder], "remote": ["--endpoint", endpoint]}


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert err == ""
    return out


@pytest.mark.parametrize("fmt", ["json", "xml", "tsv", "csv"])
def test_query_writes_a_sparql_results_document_the_same_on_every_store(
    fmt: str, stores: dict[str, list[str]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    query = tmp_path / "trusses.rq"
    query.write_text(QUERY)
    out = {where: _run(["query", str(query), *argv, "--format", fmt], capsys)
           for where, argv in stores.items()}
    assert out["local"] == out["remote"]
    result = Result.parse(io.StringIO(out["local"]), format=fmt)
    assert [str(v) for v in result.vars] == ["truss", "rank", "zMin", "label", "none"]
    rows = list(result)
    assert [row[0] for row in rows] == [rdflib.URIRef(f"{PLANT}truss{i}") for i in range(1, 6)]
    _, rank, low, label, none = rows[0]
    assert none is None  # unbound is left out, not written as an empty string
    if fmt == "csv":  # the CSV results format has no datatypes: plain strings, by the spec
        assert (rank, low, label) == (rdflib.Literal("1"), rdflib.Literal("0.2"),
                                      rdflib.Literal("truss 1"))
    else:
        assert rank == rdflib.Literal("1", datatype=rdflib.URIRef(XSD + "integer"))
        assert low == rdflib.Literal("0.2", datatype=rdflib.URIRef(XSD + "decimal"))
        assert label == rdflib.Literal("truss 1", lang="en")


def test_json_results_parse_back_to_the_terms_of_the_store(
    stores: dict[str, list[str]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    query = tmp_path / "trusses.rq"
    query.write_text(QUERY)
    out = _run(["query", str(query), *stores["remote"], "--format", "json"], capsys)
    solutions = ox.parse_query_results(out.encode(), format=ox.QueryResultsFormat.JSON)
    assert isinstance(solutions, ox.QuerySolutions)
    first = next(iter(solutions))
    assert first["truss"] == ox.NamedNode(PLANT + "truss1")
    assert first["zMin"] == ox.Literal("0.2", datatype=ox.NamedNode(XSD + "decimal"))


def test_the_table_stays_the_default_for_people(
    stores: dict[str, list[str]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    query = tmp_path / "trusses.rq"
    query.write_text(QUERY)
    out = _run(["query", str(query), *stores["local"]], capsys)
    assert "plant:five_truss/truss1" in out and out.rstrip().endswith("(5 rows)")


def _quads(data: bytes, fmt: ox.RdfFormat) -> set[str]:
    return {str(quad) for quad in ox.parse(data, format=fmt)}


@pytest.mark.parametrize(("fmt", "suffix", "rdf_format", "rdflib_format"), [
    ("trig", "trig", ox.RdfFormat.TRIG, "trig"),
    ("nquads", "nq", ox.RdfFormat.N_QUADS, "nquads"),
    ("jsonld", "jsonld", ox.RdfFormat.JSON_LD, "json-ld"),
])
def test_a_dump_parses_back_to_the_same_quads_on_every_store(
    fmt: str, suffix: str, rdf_format: ox.RdfFormat, rdflib_format: str,
    stores: dict[str, list[str]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    reference = _quads(_run(["dump", *stores["local"], "--format", "nquads"], capsys).encode(),
                       ox.RdfFormat.N_QUADS)
    assert len(reference) > 100
    for where, argv in stores.items():
        out = tmp_path / f"{where}.{suffix}"
        assert _run(["dump", *argv, "--format", fmt, "-o", str(out)], capsys) == ""
        assert _quads(out.read_bytes(), rdf_format) == reference, where
        dataset = rdflib.Dataset()
        dataset.parse(out, format=rdflib_format)
        assert len(dataset) == len(reference), where
        # a dump loads into a store again, in each of its formats
        again = str(tmp_path / f"again-{where}-{fmt}")
        assert main(["load", str(out), "--store", again]) == 0
        capsys.readouterr()
        assert _quads(_run(["dump", "--store", again, "--format", "nquads"], capsys).encode(),
                      ox.RdfFormat.N_QUADS) == reference


def test_a_trig_dump_is_written_with_the_vocabulary_prefixes(
    stores: dict[str, list[str]], capsys: pytest.CaptureFixture[str]
) -> None:
    for argv in stores.values():
        head, body = _run(["dump", *argv], capsys).split("{", 1)
        for prefix in ("hg", "tom", "sosa", "prov", "xsd", "rdfs", "owl"):
            assert f"@prefix {prefix}: <" in head
        assert "hg:GeometricConnection" in body and "<https://w3id.org/hypograph/core#" not in body
