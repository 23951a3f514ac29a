"""A store written before plant models moved to content-hashed graphs says so, in one line.

Such a store holds each plant's model in ``…/graph/prior/<plant>``, with no plant registry. This
version does not read it; opening the plant says which graph it found and what to do (load the
model again), instead of "unknown plant".
"""

from __future__ import annotations

from pathlib import Path

import pyoxigraph as ox
import pytest

from reasoner.cli import main
from reasoner.errors import InputError
from reasoner.resources import plant_model_path
from reasoner.world_model import WorldModel
from tests.conftest import DATA

OLD_PLANT = DATA / "old_layout_plant.nq"   # written by the version before model graphs
OLD_GRAPH = "https://w3id.org/hypograph/graph/prior/three_truss"


@pytest.fixture
def old_store(tmp_path: Path) -> Path:
    """An on-disk store holding the three-truss plant as the earlier version stored it."""
    path = tmp_path / "store"
    with WorldModel(path=path) as wm:
        wm.insert(list(ox.parse(path=OLD_PLANT, format=ox.RdfFormat.N_QUADS)))
    return path


def test_a_plant_in_the_old_layout_is_named_with_what_to_do(old_store: Path) -> None:
    with WorldModel(path=old_store) as wm, pytest.raises(InputError) as caught:
        wm.trusses("three_truss")
    assert str(caught.value) == (
        f"plant 'three_truss' is stored in the layout of an earlier version (graph <{OLD_GRAPH}>), "
        "which this version does not read: load its model again "
        "(hypograph load MODEL.ttl --plant three_truss)")


def test_another_plant_is_unknown_and_the_old_ones_are_listed(old_store: Path) -> None:
    with WorldModel(path=old_store) as wm, pytest.raises(InputError) as caught:
        wm.trusses("four_truss")
    assert str(caught.value) == (
        "unknown plant 'four_truss' (loaded plants: none); in the layout of an earlier version, "
        "which this version does not read: three_truss (load their models again)")


def test_the_command_line_says_it_in_one_line(old_store: Path, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    query = tmp_path / "trusses.rq"
    query.write_text("SELECT ?prior ?truss WHERE { GRAPH ?prior { ?truss a "
                     "<https://w3id.org/hypograph/tomato#Truss> } }\n")
    assert main(["query", str(query), "--plant", "three_truss", "--store", str(old_store)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("hypograph: error: plant 'three_truss' is stored in the layout of an "
                          "earlier version") and err.count("\n") == 1


def test_loading_the_model_again_makes_the_plant_usable(old_store: Path) -> None:
    model = plant_model_path("three_truss")
    assert main(["load", str(model), "--plant", "three_truss", "--store", str(old_store)]) == 0
    with WorldModel(path=old_store) as wm:
        assert [t.name for t in wm.trusses("three_truss")] == ["truss1", "truss2", "truss3"]
