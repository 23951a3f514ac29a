"""The ``hypograph`` CLI: validate, query, load, dump; user errors are one line, exit 1."""

from __future__ import annotations

from pathlib import Path

import pyoxigraph as ox
import pytest

from reasoner.cli import main
from reasoner.resources import ontology_dir
from tests.conftest import DATA

TRUSS_QUERY = """PREFIX hg: <https://w3id.org/hypograph/core#>
PREFIX tom: <https://w3id.org/hypograph/tomato#>
SELECT ?plant ?truss ?zMin ?zMax WHERE {
  ?truss a tom:Truss ; hg:partOf ?plant ; hg:rank ?rank .
  ?c hg:target ?truss ; hg:zMin ?zMin ; hg:zMax ?zMax ; hg:source/a tom:Stem .
} ORDER BY ?rank
"""


@pytest.fixture
def truss_query(tmp_path: Path) -> Path:
    path = tmp_path / "trusses.rq"
    path.write_text(TRUSS_QUERY)
    return path


def test_validate_accepts_a_good_model_and_lists_violations(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "--no-owl", str(DATA / "five_truss.ttl")]) == 0
    assert "valid (syntax, shacl, coherence)" in capsys.readouterr().out
    assert main(["validate", "--no-owl", str(DATA / "truss_without_range.ttl"),
                 str(DATA / "negative_spread.ttl")]) == 1
    out = capsys.readouterr().out
    assert "node :truss2, property ^hg:target: a truss needs exactly one height range" in out
    assert "node :truss1OnStem, property hg:spread" in out


def test_load_then_query_a_five_truss_plant_from_a_store(tmp_path: Path, truss_query: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    store = str(tmp_path / "wm")
    assert main(["load", str(DATA / "five_truss.ttl"), "--store", store]) == 0
    assert "loaded plant 'five_truss'" in capsys.readouterr().out
    assert main(["query", str(truss_query), "--store", store, "--plant", "five_truss",
                 "--format", "csv"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "plant,truss,zMin,zMax"  # the SPARQL 1.1 CSV results format: full IRIs
    assert [line.split(",")[1] for line in lines[1:]] == [
        f"https://w3id.org/hypograph/plant/five_truss/truss{i}" for i in range(1, 6)]


def test_query_table_on_the_default_in_memory_plant(truss_query: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["query", str(truss_query)]) == 0
    out = capsys.readouterr().out
    assert "plant:three_truss/truss1" in out and "(3 rows)" in out


def test_load_is_all_or_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    store = str(tmp_path / "wm")
    assert main(["load", str(DATA / "five_truss.ttl"), str(DATA / "negative_spread.ttl"),
                 "--store", store]) == 1
    err = capsys.readouterr().err
    assert err.startswith("hypograph: error: ") and err.count("\n") == 1
    assert main(["dump", "--store", store, "--format", "nquads"]) == 0
    assert "five_truss" not in capsys.readouterr().out


def test_dump_parses_as_trig_with_named_graphs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    store = str(tmp_path / "wm")
    main(["load", str(ontology_dir() / "plants" / "three_truss.ttl"), "--store", store])
    capsys.readouterr()
    out_file = tmp_path / "dump.trig"
    assert main(["dump", "--store", store, "-o", str(out_file)]) == 0
    graphs = {q.graph_name for q in ox.parse(path=str(out_file), format=ox.RdfFormat.TRIG)}
    assert ox.NamedNode("https://w3id.org/hypograph/graph/plants") in graphs


@pytest.mark.parametrize(("argv", "message"), [
    (["query", "missing.rq"], "missing.rq: no such query file"),
    (["load", "x.ttl"], "load needs --store PATH or --endpoint URL"),
    (["query", "QUERY", "--plant", "nope"], "unknown plant 'nope'"),
    (["query", "QUERY", "--endpoint", "http://127.0.0.1:9"], "does not answer"),
])
def test_user_errors_are_one_line_and_exit_1(argv: list[str], message: str, truss_query: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    argv = [str(truss_query) if a == "QUERY" else a for a in argv]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_query_past_its_time_bound_is_one_line_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    slow = tmp_path / "slow.rq"   # a triple cross product of the ontology and the plant model
    slow.write_text("SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i . }")
    assert main(["query", str(slow), "--query-timeout", "0.2"]) == 1
    assert capsys.readouterr().err == (
        f"hypograph: error: {slow}: the query ran past its 0.2 s time bound (query_timeout)\n")
