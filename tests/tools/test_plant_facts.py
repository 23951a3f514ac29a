"""tools/plant_facts.py: the rule tests' plants are the shipped plant models, as the
association sees them."""

from __future__ import annotations

from pathlib import Path

import pytest

from reasoner.association import Associator
from reasoner.resources import plant_models
from reasoner.rule_engine import parse_facts
from reasoner.world_model import WorldModel
from tools import plant_facts

MODELS = sorted(plant_models())


@pytest.mark.parametrize("model", MODELS)
def test_the_committed_fixture_is_a_fresh_generation_from_the_model(model: str) -> None:
    path = plant_facts.FIXTURES / f"{model}.lp"
    assert path.read_text(encoding="utf-8") == plant_facts.fixture_text(model), (
        f"{path} drifted from its plant model: run python tools/plant_facts.py")


@pytest.mark.parametrize("model", MODELS)
def test_the_fixture_holds_the_facts_the_association_hands_to_the_rules(model: str) -> None:
    with WorldModel() as wm:
        plant = wm.load_plant(model)
        facts = Associator(wm, plant).model_facts()
        base = wm.trusses(plant)[0].iri.value.rsplit("/", 1)[0] + "/"
    # the IRIs of the plant's nodes are their local names in the fixture
    expected = sorted(str(f).replace(f'"{base}', "").replace('"', "") for f in facts)
    fixture = (plant_facts.FIXTURES / f"{model}.lp").read_text(encoding="utf-8")
    assert sorted(str(f) for f in parse_facts(fixture)) == expected


def test_check_names_a_fixture_that_differs_and_rewriting_mends_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(plant_facts, "FIXTURES", tmp_path)
    for model in MODELS:
        (tmp_path / f"{model}.lp").write_text(plant_facts.fixture_text(model), encoding="utf-8")
    assert plant_facts.main(["--check"]) == 0
    drifted = tmp_path / f"{MODELS[0]}.lp"
    drifted.write_text(drifted.read_text().replace("abs_range(truss1,", "abs_range(truss1,1"))
    assert plant_facts.main(["--check"]) == 1
    assert capsys.readouterr().err == (
        f"{drifted}: differs from its plant model (run python tools/plant_facts.py)\n")
    assert plant_facts.main([]) == 0 and plant_facts.main(["--check"]) == 0
