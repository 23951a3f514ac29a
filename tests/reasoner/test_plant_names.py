"""One name, one model: a plant name is bound to the model it was first loaded from.

Loading the same model again does nothing and says so; another model under that name is an
error naming both files, and the store is unchanged. On a shared server, loads under one name
that race each other leave two models side by side (content-addressed graphs, never merged),
and every later open of that plant is an error naming both.
"""

from __future__ import annotations

import contextlib
import gc
import io
import multiprocessing
import subprocess
import sys
import uuid
from functools import cache
from pathlib import Path
from typing import Any

import pyoxigraph as ox
import pytest

from reasoner.cli import main
from reasoner.errors import InputError
from reasoner.resources import plant_model_path
from reasoner.validation import require_valid_plant
from reasoner.vocabulary import HG, PLANTS_GRAPH, plant_base, plant_iri
from reasoner.world_model import WorldModel
from reasoner.world_model.prior import PlantModel, PriorGraphs, model_quads
from tests.conftest import DATA

THREE = plant_model_path("three_truss")
FOUR = plant_model_path("four_truss")
HYPOGRAPH = Path(sys.executable).parent / "hypograph"


def model_of(path: Path, plant: str) -> tuple[PlantModel, set[ox.Triple]]:
    """The model ``path`` loads as for ``plant``, and the triples of its graph."""
    model, quads = model_quads(plant, require_valid_plant(path, plant_base(plant)), path.name)
    return model, {q.triple for q in quads if q.graph_name == model.graph}


@cache
def short(path: Path, plant: str) -> str:
    """The first 12 hex digits of the model's hash, as messages give them."""
    return model_of(path, plant)[0].digest[:12]


def _quads(path: Path) -> set[ox.Quad]:
    with WorldModel(path=path) as wm:
        quads = set(ox.parse(wm.dump(ox.RdfFormat.N_QUADS), format=ox.RdfFormat.N_QUADS))
    del wm
    gc.collect()  # the store's lock goes with the last reference to it
    return quads


@pytest.fixture
def paths(tmp_path: Path) -> dict[str, str]:
    """A store with three_truss loaded from its file, and model files to load into it."""
    store = tmp_path / "store"
    assert main(["load", str(THREE), "--store", str(store)]) == 0
    copy = tmp_path / "copy.ttl"  # the same triples, written differently
    copy.write_text("# a copy, reformatted\n\n" + THREE.read_text())
    other = tmp_path / "other" / "five_truss.ttl"  # a different model with the same file stem
    other.parent.mkdir()
    other.write_text((DATA / "five_truss.ttl").read_text().replace("0.20 ; hg:zMax 0.30",
                                                                   "0.21 ; hg:zMax 0.30"))
    return {"store": str(store), "three": str(THREE), "four": str(FOUR), "copy": str(copy),
            "five": str(DATA / "five_truss.ttl"), "other": str(other)}


def _fill(text: str, paths: dict[str, str]) -> str:
    for key, value in paths.items():
        text = text.replace("{" + key + "}", value)
    text = text.replace("{h3}", short(THREE, "three_truss"))
    text = text.replace("{h4}", short(FOUR, "three_truss"))
    text = text.replace("{h5}", short(DATA / "five_truss.ttl", "five_truss"))
    return text.replace("{h5x}", short(Path(paths["other"]), "five_truss"))


# (arguments of hypograph load, exit code, stdout, stderr, whether the store changes)
CASES = [
    pytest.param(["{three}"], 0, "three_truss: already loaded from the same model, nothing to do\n",
                 "", False, id="the same model again is a no-op"),
    pytest.param(["{copy}", "--plant", "three_truss"], 0,
                 "three_truss: already loaded from the same model, nothing to do\n", "", False,
                 id="the same triples from another file are the same model"),
    pytest.param(["{four}", "--plant", "three_truss"], 1, "",
                 "hypograph: error: plant 'three_truss' is already loaded from three_truss.ttl "
                 "(sha256 {h3}); {four} (sha256 {h4}) is a different model: load it under a name "
                 "of its own (--plant NAME)\n", False, id="another model under the name"),
    pytest.param(["{five}", "{four}", "--plant", "p"], 1, "",
                 "hypograph: error: --plant names the plant of one model file: load the files "
                 "one by one\n", False, id="--plant with two files"),
    pytest.param(["{five}", "{other}"], 1, "",
                 "hypograph: error: plant 'five_truss' would get two models, {five} (sha256 {h5}) "
                 "and {other} (sha256 {h5x}): load them under names of their own (--plant NAME)\n",
                 False, id="two models with one file stem in one load"),
    pytest.param(["{four}", "--plant", "p2"], 0, "loaded plant 'p2' from {four}\n", "", True,
                 id="another model under its own name"),
]


@pytest.mark.parametrize(("argv", "code", "out", "err", "changes"), CASES)
def test_one_name_one_model(
    argv: list[str], code: int, out: str, err: str, changes: bool, paths: dict[str, str],
    capsys: pytest.CaptureFixture[str],
) -> None:
    before = _quads(Path(paths["store"]))
    capsys.readouterr()
    assert main(["load", *[_fill(a, paths) for a in argv], "--store", paths["store"]]) == code
    captured = capsys.readouterr()
    assert (captured.out, captured.err) == (_fill(out, paths), _fill(err, paths))
    assert (_quads(Path(paths["store"])) != before) is changes


def test_load_plant_binds_the_name_to_its_model(wm: WorldModel) -> None:
    name = wm.load_plant(THREE)
    model, triples = model_of(THREE, name)
    assert wm.prior_graph(name) == model.graph
    assert wm.plant_models(name) == [PlantModel(model.graph, model.digest, ("three_truss.ttl",))]
    before = wm.quad_count()
    assert wm.load_plant(THREE) == name and wm.quad_count() == before
    with pytest.raises(InputError, match=r"already loaded from three_truss\.ttl .* is a different"):
        wm.load_plant(FOUR, name)
    assert wm.quad_count() == before
    _, rows = wm.run_query("SELECT ?g ?s ?p ?o WHERE { GRAPH ?g { ?s ?p ?o } }", {"g": model.graph})
    assert {ox.Triple(r["s"], r["p"], r["o"]) for r in rows} == triples  # type: ignore[arg-type]


def test_a_model_with_blank_nodes_is_the_same_model_on_every_load(tmp_path: Path) -> None:
    # a parser names blank nodes afresh each time: the hash must not depend on those names
    path = tmp_path / "blank.ttl"
    text = (DATA / "five_truss.ttl").read_text()
    path.write_text(text + "\n:truss1 hg:partOf :plant .\n:leafDeck <http://www.w3.org/2000/01/"
                    'rdf-schema#seeAlso> [ <http://www.w3.org/2000/01/rdf-schema#label> "a note" ] .\n')
    store = tmp_path / "store"
    with WorldModel(path=store) as wm:
        wm.load_plant(path)
        count = wm.quad_count()
    del wm
    gc.collect()
    with WorldModel(path=store) as wm:
        assert wm.load_plant(path) == "blank" and wm.quad_count() == count
        assert len(wm.plant_models("blank")) == 1 and len(wm.trusses("blank")) == 5


def test_a_plant_with_two_models_is_refused_on_every_open(wm: WorldModel) -> None:
    # what two loads racing under one name leave: both models, side by side, and two links
    three, _ = model_quads("p", require_valid_plant(THREE, plant_base("p")), "three_truss.ttl")
    four, quads = model_quads("p", require_valid_plant(FOUR, plant_base("p")), "four_truss.ttl")
    wm.load_plant(THREE, "p")
    wm.insert(quads)
    both = " and ".join(m.describe() for m in sorted([three, four], key=lambda m: m.graph.value))
    message = (f"plant 'p' has 2 models, refused (never merged): {both}; loads under one name "
               f"raced: keep one by deleting the other hg:model link of <{plant_iri('p').value}> "
               f"from graph <{PLANTS_GRAPH.value}>, or load each under a name of its own")
    for open_plant in (wm.prior_graph, wm.trusses, wm.spacings, wm.leaf_deck, wm.stem,
                       wm.start_task, wm.require_plant):
        with pytest.raises(InputError) as caught:
            open_plant("p")
        assert str(caught.value) == message
    with pytest.raises(InputError, match="refused"):
        wm.load_plant(THREE, "p")
    assert wm.plants() == ["p"]


def test_a_dump_that_would_give_a_plant_a_second_model_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    store, other = tmp_path / "store", tmp_path / "other"
    assert main(["load", str(THREE), "--store", str(store)]) == 0
    assert main(["load", str(FOUR), "--plant", "three_truss", "--store", str(other)]) == 0
    dump = tmp_path / "other.nq"
    assert main(["dump", "--store", str(other), "--format", "nquads", "-o", str(dump)]) == 0
    capsys.readouterr()
    before = _quads(store)
    assert main(["load", str(dump), "--store", str(store)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("hypograph: error: the dataset would give plant 'three_truss' a second "
                          "model: ") and err.count("\n") == 1
    assert _quads(store) == before


# --- on a shared server ----------------------------------------------------------------------


def _race(barrier: Any, argv: list[str], results: Any) -> None:
    """Run ``hypograph ARGV`` after every loader has read the registry (the worst interleaving)."""
    read = PriorGraphs.plant_models
    waiting = [True]

    def plant_models(self: PriorGraphs, plant: str) -> list[PlantModel]:
        models = read(self, plant)
        if waiting.pop() if waiting else False:
            barrier.wait(timeout=120)
        return models

    PriorGraphs.plant_models = plant_models  # type: ignore[method-assign]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    results.put((argv[1], code, err.getvalue()))


def _four_loads_at_once(files: list[Path], plant: str, url: str) -> list[tuple[str, int, str]]:
    context = multiprocessing.get_context("spawn")
    barrier, results = context.Barrier(len(files)), context.Queue()
    workers = [context.Process(target=_race, args=(barrier, ["load", str(f), "--plant", plant,
                                                             "--endpoint", url], results))
               for f in files]
    for worker in workers:
        worker.start()
    outcomes = [results.get(timeout=180) for _ in workers]
    for worker in workers:
        worker.join(timeout=60)
        assert worker.exitcode == 0
    return outcomes


def _graph_triples(wm: WorldModel, graph: ox.NamedNode) -> set[ox.Triple]:
    _, rows = wm.run_query("SELECT ?g ?s ?p ?o WHERE { GRAPH ?g { ?s ?p ?o } }", {"g": graph})
    return {ox.Triple(r["s"], r["p"], r["o"]) for r in rows}  # type: ignore[arg-type]


def test_two_models_loaded_at_once_under_one_name_are_never_merged(
    oxigraph_server: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plant = f"race-{uuid.uuid4().hex[:8]}"
    outcomes = _four_loads_at_once([THREE, FOUR, THREE, FOUR], plant, oxigraph_server)
    wm = WorldModel(endpoint=oxigraph_server)
    models = wm.plant_models(plant)
    assert len(models) == 2
    for path in (THREE, FOUR):  # each model whole in its own graph
        model, triples = model_of(path, plant)
        assert model.graph in [m.graph for m in models]
        assert _graph_triples(wm, model.graph) == triples
    with pytest.raises(InputError) as caught:
        wm.trusses(plant)
    message = str(caught.value)
    assert message.startswith(f"plant {plant!r} has 2 models, refused (never merged): ")
    assert "three_truss.ttl (sha256 " in message and "four_truss.ttl (sha256 " in message
    # the last loader to check sees both; none says it loaded a model others overwrote
    assert any(code == 1 and message in err for _, code, err in outcomes)
    assert all(code == 0 or err == f"hypograph: error: {message}\n" for _, code, err in outcomes)
    # every later open: the error, by the API and on the command line
    with pytest.raises(InputError, match="refused"):
        WorldModel(endpoint=oxigraph_server).start_task(plant)
    query = tmp_path / "trusses.rq"
    query.write_text("SELECT ?prior ?truss WHERE { GRAPH ?prior { ?truss a "
                     "<https://w3id.org/hypograph/tomato#Truss> } }\n")
    capsys.readouterr()
    assert main(["query", str(query), "--plant", plant, "--endpoint", oxigraph_server]) == 1
    assert capsys.readouterr().err == f"hypograph: error: {message}\n"


def test_the_same_model_loaded_at_once_by_four_is_one_prior(oxigraph_server: str) -> None:
    plant = f"same-{uuid.uuid4().hex[:8]}"
    outcomes = _four_loads_at_once([THREE] * 4, plant, oxigraph_server)
    assert [(code, err) for _, code, err in outcomes] == [(0, "")] * 4
    wm = WorldModel(endpoint=oxigraph_server)
    model, triples = model_of(THREE, plant)
    assert wm.plant_models(plant) == [model]
    assert _graph_triples(wm, model.graph) == triples
    assert [t.name for t in wm.trusses(plant)] == ["truss1", "truss2", "truss3"]
    _, rows = wm.run_query("SELECT ?r ?p ?link ?m WHERE { GRAPH ?r { ?p ?link ?m } }",
                           {"r": PLANTS_GRAPH, "p": plant_iri(plant), "link": HG.model})
    assert len(rows) == 1


def test_loads_by_four_hypograph_processes_on_one_server(oxigraph_server: str) -> None:
    # four `hypograph load` processes started together: however they interleave, the plant is
    # never a merged model, and whoever did not get its model in says so, naming both files
    plant = f"cli-{uuid.uuid4().hex[:8]}"
    files = [THREE, FOUR, THREE, FOUR]
    runs = [subprocess.Popen([str(HYPOGRAPH), "load", str(f), "--plant", plant,
                              "--endpoint", oxigraph_server],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for f in files]
    outcomes = [(f, run.wait(timeout=180), run.stderr.read() if run.stderr else "")
                for f, run in zip(files, runs, strict=True)]
    wm = WorldModel(endpoint=oxigraph_server)
    models = wm.plant_models(plant)
    for model in models:  # each graph holds exactly one file's model
        path = THREE if model.sources == ("three_truss.ttl",) else FOUR
        assert _graph_triples(wm, model.graph) == model_of(path, plant)[1]
    if len(models) == 2:
        with pytest.raises(InputError, match=r"has 2 models, refused \(never merged\)"):
            wm.prior_graph(plant)
    else:
        (kept,) = models
        assert [t.rank for t in wm.trusses(plant)] == list(range(1, 4 if "three" in
                                                                 kept.sources[0] else 5))
        for path, code, err in outcomes:
            if path.name not in kept.sources:
                assert code == 1 and "three_truss.ttl" in err and "four_truss.ttl" in err
