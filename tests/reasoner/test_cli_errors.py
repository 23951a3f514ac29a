"""Bad input on the command line: one line on stderr, a non-zero exit, the store untouched.

Each row is what a user typed, the exit code (2: the arguments are wrong; 1: they are well-formed
but cannot be used), and the exact line they read. ``{store}`` is a store with a plant loaded,
which must come out unchanged; ``{new}`` is a path that must still not exist afterwards.
"""

from __future__ import annotations

import gc
import socket
from pathlib import Path

import pyoxigraph as ox
import pytest

import reasoner.cli
from reasoner.cli import main, service_calls
from reasoner.world_model import WorldModel

QUERY = "SELECT ?truss WHERE { ?truss a <https://w3id.org/hypograph/tomato#Truss> }\n"
SERVICE = "SELECT * WHERE {\n  SERVICE <http://127.0.0.1:9/sparql> { ?s ?p ?o }\n}\n"
PLANT_CHARS = r"""(no spaces or any of / # < > " { } | \ ^ `)"""
CASES = [
    pytest.param(["run", "--seed", "-1", "--store", "{store}"], 2,
                 "argument --seed: -1 is negative: a seed is a non-negative integer "
                 "(see hypograph run --help)", id="run --seed -1"),
    pytest.param(["run", "--width", "0", "--store", "{new}"], 2,
                 "argument --width: 0: an image is 16 to 1280 pixels wide "
                 "(see hypograph run --help)", id="run --width 0"),
    pytest.param(["run", "--width", "-5", "--store", "{new}"], 2,
                 "argument --width: -5: an image is 16 to 1280 pixels wide "
                 "(see hypograph run --help)", id="run --width -5"),
    pytest.param(["run", "--width", "5000", "--store", "{new}"], 2,
                 "argument --width: 5000: an image is 16 to 1280 pixels wide "
                 "(see hypograph run --help)", id="run --width 5000"),
    pytest.param(["sim", "--scenario", "1", "--width", "0"], 2,
                 "argument --width: 0: an image is 16 to 1280 pixels wide "
                 "(see hypograph sim --help)", id="sim --width 0"),
    pytest.param(["experiment", "--width", "0", "--out", "{new}"], 2,
                 "argument --width: 0: an image is 16 to 1280 pixels wide "
                 "(see hypograph experiment --help)", id="experiment --width 0"),
    pytest.param(["run", "--episode", "-1", "--store", "{store}"], 2,
                 "argument --episode: -1 is negative: episodes are numbered from 0 "
                 "(see hypograph run --help)", id="run --episode -1"),
    pytest.param(["query", "{query}", "--bind", "x=<a b>"], 2,
                 "argument --bind: 'x=<a b>': <a b> is not an IRI (Invalid IRI code point ' ') "
                 "(see hypograph query --help)", id="--bind x=<a b>"),
    pytest.param(["query", "{query}", "--bind", "x=<>"], 2,
                 "argument --bind: 'x=<>': <> is an empty IRI (see hypograph query --help)",
                 id="--bind x=<>"),
    pytest.param(["query", "{query}", "--bind", "=v"], 2,
                 "argument --bind: '=v': no variable name before '=' (expected VAR=VALUE) "
                 "(see hypograph query --help)", id="--bind =v"),
    pytest.param(["query", "{query}", "--bind", "a b=v"], 2,
                 "argument --bind: 'a b=v': 'a b' is not a SPARQL variable name "
                 "(expected VAR=VALUE) (see hypograph query --help)", id="--bind 'a b=v'"),
    pytest.param(["query", "{query}", "--bind", "x"], 2,
                 "argument --bind: 'x': expected VAR=VALUE (VALUE an <IRI> or a literal) "
                 "(see hypograph query --help)", id="--bind x"),
    pytest.param(["query", "{query}", "--plant", "a b"], 2,
                 f"argument --plant: plant name 'a b' is not usable in an IRI {PLANT_CHARS} "
                 "(see hypograph query --help)", id="query --plant 'a b'"),
    pytest.param(["run", "--plant", "a b", "--store", "{store}"], 2,
                 f"argument --plant: plant name 'a b' is not usable in an IRI {PLANT_CHARS} "
                 "(see hypograph run --help)", id="run --plant 'a b'"),
    pytest.param(["query", "{query}", "--endpoint", "not a url"], 2,
                 "argument --endpoint: 'not a url' is not an http(s) URL "
                 "(e.g. http://127.0.0.1:7878) (see hypograph query --help)",
                 id="--endpoint 'not a url'"),
    pytest.param(["run", "--endpoint", "ftp://host/x"], 2,
                 "argument --endpoint: 'ftp://host/x' is not an http(s) URL "
                 "(e.g. http://127.0.0.1:7878) (see hypograph run --help)", id="--endpoint ftp"),
    pytest.param(["run", "--agent", "a robot", "--store", "{store}"], 2,
                 "argument --agent: 'a robot' is not an IRI: Invalid IRI code point ' ' "
                 "(see hypograph run --help)", id="run --agent 'a robot'"),
    pytest.param(["report", "--store", "{store}", "--task", "a b"], 2,
                 "argument --task: 'a b' is not an IRI: Invalid IRI code point ' ' "
                 "(see hypograph report --help)", id="report --task 'a b'"),
    pytest.param(["query", "{query}", "--graph", "a b"], 2,
                 "argument --graph: 'a b' is not an IRI: Invalid IRI code point ' ' "
                 "(see hypograph query --help)", id="query --graph 'a b'"),
    pytest.param([], 2, "the following arguments are required: command (see hypograph --help)",
                 id="no command"),
    pytest.param(["dump", "--store", "{store}", "-o", "{new}/trig/out.trig"], 1,
                 "cannot write {new}/trig/out.trig: no folder {new}/trig (create it first)",
                 id="dump -o missing folder"),
    pytest.param(["dump", "--store", "{store}", "-o", "{tmp}"], 1,
                 "cannot write {tmp}: it is a folder (give a file name)", id="dump -o folder"),
    pytest.param(["dump", "--store", "{new}"], 1,
                 "no store at {new} (dump only reads: give the folder of an existing store, "
                 "e.g. one written by hypograph load or run --store)", id="dump --store typo"),
    pytest.param(["query", "{query}", "--store", "{new}"], 1,
                 "no store at {new} (query only reads: give the folder of an existing store, "
                 "e.g. one written by hypograph load or run --store)", id="query --store typo"),
    pytest.param(["report", "--store", "{new}"], 1,
                 "no store at {new} (report only reads: give the folder of an existing store, "
                 "e.g. one written by hypograph load or run --store)", id="report --store typo"),
    pytest.param(["query", "{query}", "--store", "{query}"], 1,
                 "{query} is a file, not a store folder", id="query --store FILE"),
    pytest.param(["query", "{service}", "--store", "{store}"], 1,
                 "{service}: line 2: SERVICE <http://127.0.0.1:9/sparql> would send the query to "
                 "another endpoint over HTTP; pass --allow-service to allow federation",
                 id="query with SERVICE"),
    pytest.param(["query", "{service}", "--allow-service"], 1,
                 "{service}: query failed: The port 9 is not allowed for HTTP(S) because it is "
                 "dedicated to an other use", id="query with SERVICE allowed, failing"),
]


def _quads(path: Path) -> set[ox.Quad]:
    with WorldModel(path=path) as wm:
        quads = set(ox.parse(wm.dump(ox.RdfFormat.N_QUADS), format=ox.RdfFormat.N_QUADS))
    del wm
    gc.collect()  # the store's lock goes with the last reference to it
    return quads


@pytest.fixture
def paths(tmp_path: Path) -> dict[str, str]:
    store = tmp_path / "store"
    with WorldModel(path=store) as wm:
        wm.load_plant("three_truss")
    del wm
    gc.collect()
    (tmp_path / "trusses.rq").write_text(QUERY)
    (tmp_path / "service.rq").write_text(SERVICE)
    return {"store": str(store), "new": str(tmp_path / "new"), "tmp": str(tmp_path),
            "query": str(tmp_path / "trusses.rq"), "service": str(tmp_path / "service.rq")}


def _fill(text: str, paths: dict[str, str]) -> str:
    for key, value in paths.items():
        text = text.replace("{" + key + "}", value)
    return text


def exit_code(argv: list[str]) -> int:
    """What ``hypograph ARGV`` exits with (argparse exits by SystemExit, the commands return)."""
    try:
        return main(argv)
    except SystemExit as exited:
        return int(exited.code or 0)


@pytest.mark.parametrize(("argv", "code", "message"), CASES)
def test_bad_input_is_one_line_and_a_nonzero_exit_and_changes_nothing(
    argv: list[str], code: int, message: str, paths: dict[str, str],
    capsys: pytest.CaptureFixture[str],
) -> None:
    before = _quads(Path(paths["store"]))
    assert exit_code([_fill(a, paths) for a in argv]) == code
    assert capsys.readouterr().err == f"hypograph: error: {_fill(message, paths)}\n"
    assert not Path(paths["new"]).exists(), "nothing is created"
    assert _quads(Path(paths["store"])) == before, "the store is unchanged"


def test_a_query_without_permission_makes_no_http_call(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # a listening socket stands in for a SPARQL endpoint: refused federation never connects
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        server.setblocking(False)
        port = server.getsockname()[1]
        query = tmp_path / "federated.rq"
        query.write_text(f"SELECT * WHERE {{ SERVICE SILENT <http://127.0.0.1:{port}/q> "
                         "{ ?s ?p ?o } }")
        assert main(["query", str(query)]) == 1
        assert "pass --allow-service" in capsys.readouterr().err
        with pytest.raises(BlockingIOError):
            server.accept()


@pytest.mark.parametrize(("query", "calls"), [
    ("SELECT * { SERVICE <http://e/q> { ?s ?p ?o } }", [(1, "<http://e/q>")]),
    ("SELECT * {\n service silent ?endpoint { ?s ?p ?o } }", [(2, "?endpoint")]),
    ("PREFIX e: <http://e/>\nSELECT * { SERVICE e:q { ?s ?p ?o } }", [(2, "e:q")]),
    ("# SERVICE <http://e/q>\nSELECT * { ?s ?p ?o }", []),
    ('SELECT * { ?s ?p "SERVICE <http://e/q>" }', []),
    ("SELECT * { ?s ?p '''a\nSERVICE <http://e/q>''' }", []),
    ("SELECT ?service { ?service a <http://e/SERVICE> ; <http://e/p#SERVICE> ?o }", []),
    ("PREFIX ex: <http://e/>\nSELECT * { ?s ex:service ex:SERVICE }", []),
    ("SELECT * { ?s ?p ?o FILTER (?o < 3) } # a comment with SERVICE", []),
])
def test_service_clauses_are_found_as_tokens_not_as_text(
    query: str, calls: list[tuple[int, str]]
) -> None:
    assert service_calls(query) == calls


def test_an_unexpected_exception_is_one_line_naming_a_bug(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def broken(args: object) -> int:
        raise ValueError("boom")

    monkeypatch.setattr(reasoner.cli, "cmd_dump", broken)
    monkeypatch.delenv("HYPOGRAPH_TRACEBACK", raising=False)
    assert main(["dump"]) == 70
    assert capsys.readouterr().err == (
        "hypograph: error: internal error (a bug, please report it): ValueError: boom "
        "(set HYPOGRAPH_TRACEBACK=1 to see where)\n")


def test_the_help_documents_the_bounds(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "image width in pixels, 16..1280" in text
    assert "a non-negative integer" in text
