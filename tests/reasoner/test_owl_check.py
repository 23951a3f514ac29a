"""The OWL check: our ontology with the standards it builds on (SOSA, SSN, PROV-O, shipped under
``ontology/imports/``), HermiT where Java is installed and OWL 2 RL rules where it is not."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pyoxigraph as ox
import pytest

import reasoner.validation as validation
from reasoner.cli import main
from reasoner.resources import ontology_dir, plant_models
from reasoner.validation import OWL_FILES, owl_violations, property_kind_violations
from reasoner.vocabulary import HG, RDF_TYPE, SOSA, TOM, XSD_DATETIME, plant_base
from reasoner.world_model import open_world_model
from tests.conftest import DATA

needs_java = pytest.mark.skipif(shutil.which("java") is None, reason="HermiT needs Java")
BASE = plant_base("three_truss")
IMPORTS = ontology_dir() / "imports"


def _plant() -> list[ox.Quad]:
    return validation.parse_turtle(plant_models()["three_truss"], BASE)


def _stored_episode(folder: Path) -> list[ox.Quad]:
    """Every quad of an on-disk world model after one episode (fake camera), as dumped."""
    from reasoner.query_machine import QueryMachine
    from tests.reasoner.fake_world import FakeTruss, FakeWorld

    with open_world_model(store=str(folder)) as wm:
        plant = wm.load_plant("three_truss")
        wm.set_plant_pose(plant, [0.95, 0.0])
        task = wm.start_task(plant)
        world = FakeWorld([FakeTruss((0.87, 0, 0.36), hidden_from_front=True),
                           FakeTruss((0.87, 0, 0.58)), FakeTruss((0.87, 0, 0.80))])
        # Algorithm 2, whose look the fake world's look_around answers
        machine = QueryMachine(wm, plant, world.executors(),  # type: ignore[arg-type]
                               planner="paper")
        assert machine.run(task).status == "done"
        return list(ox.parse(wm.dump(ox.RdfFormat.N_QUADS), format=ox.RdfFormat.N_QUADS))


def _without_java(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(validation, "java_path", lambda: None)


def test_the_standard_ontologies_ship_whole_with_their_licence() -> None:
    shipped = {name for name in OWL_FILES if name.startswith("imports/")}
    assert shipped == {"imports/sosa.ttl", "imports/ssn.ttl", "imports/prov-o.ttl"}
    for name, ontology, triples in (("sosa.ttl", "http://www.w3.org/ns/sosa/", 350),
                                    ("ssn.ttl", "http://www.w3.org/ns/ssn/", 525),
                                    ("prov-o.ttl", "http://www.w3.org/ns/prov#", 1139)):
        quads = validation.parse_turtle(IMPORTS / name)
        assert len(quads) == triples, name  # the W3C files as published, not an excerpt
        assert ox.Quad(ox.NamedNode(ontology), RDF_TYPE,
                       ox.NamedNode("http://www.w3.org/2002/07/owl#Ontology")) in quads
    for name in ("sosa.ttl", "ssn.ttl"):
        assert "dcterms:license <http://www.w3.org/Consortium/Legal/2015/copyright-software-and-" \
               "document>" in (IMPORTS / name).read_text()


def test_detections_carry_a_result_time_not_a_literal_phenomenon_time(tmp_path: Path) -> None:
    quads = _stored_episode(tmp_path / "wm")
    detections = {q.subject for q in quads
                  if q.predicate == RDF_TYPE and q.object == SOSA.Observation}
    times = {q.subject: q.object for q in quads if q.predicate == SOSA.resultTime}
    assert detections and set(times) == detections
    for stamp in times.values():
        assert isinstance(stamp, ox.Literal) and stamp.datatype == XSD_DATETIME
        # UTC, to the millisecond at most (the store writes the canonical form: .390 as .39)
        assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d{1,3})?Z", stamp.value)
    assert not any(q.predicate.value.endswith("phenomenonTime") for q in quads)


def test_a_literal_phenomenon_time_is_refused_as_sosa_declares_it_an_object_property() -> None:
    observation = ox.NamedNode(BASE + "observation")
    literal = ox.Literal("2026-01-01T00:00:00.000Z", datatype=XSD_DATETIME)
    lines = property_kind_violations(
        [ox.Quad(observation, ox.NamedNode(SOSA.base + "phenomenonTime"), literal)], BASE)
    assert lines == ['OWL: node :observation, property sosa:phenomenonTime: an object property '
                     'takes an IRI or a blank node, not "2026-01-01T00:00:00.000Z"^^xsd:dateTime']
    assert property_kind_violations([ox.Quad(observation, SOSA.resultTime, literal)]) == []


@needs_java
def test_ours_with_sosa_ssn_prov_skills_a_plant_and_a_stored_episode_is_consistent_for_hermit(
    tmp_path: Path
) -> None:
    quads = _stored_episode(tmp_path / "wm")
    assert owl_violations(quads) == []
    # SSN is in the union: it gives an observation exactly one sensor
    detection = next(q.subject for q in quads if q.object == SOSA.Observation)
    two = [ox.NamedNode(BASE + "sensor1"), ox.NamedNode(BASE + "sensor2")]
    apart = ox.Quad(two[0], ox.NamedNode("http://www.w3.org/2002/07/owl#differentFrom"), two[1])
    clash = [ox.Quad(detection, SOSA.madeBySensor, sensor) for sensor in two] + [
        apart, ox.Quad(detection, RDF_TYPE, SOSA.Observation)]
    assert owl_violations([*_plant(), *clash]) != []


def test_the_skill_descriptions_are_checked_too(monkeypatch: pytest.MonkeyPatch) -> None:
    _without_java(monkeypatch)
    # Skill A is a hg:Skill only in ontology/skills.ttl: the clash needs that file in the union
    skill = ox.NamedNode("https://w3id.org/hypograph/skill/a")
    apart = ox.Quad(HG.Skill, ox.NamedNode("http://www.w3.org/2002/07/owl#disjointWith"), TOM.Truss)
    lines = owl_violations([*_plant(), apart, ox.Quad(skill, RDF_TYPE, TOM.Truss)], BASE)
    assert len(lines) == 1 and "Disjoint classes" in lines[0] and "skill/a" in lines[0]


def test_without_java_validate_runs_the_owl_rl_rules_and_names_the_clash(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))  # a folder without java
    good = DATA / "five_truss.ttl"
    bad = tmp_path / "leafy_truss.ttl"
    bad.write_text(good.read_text() + "\n:truss2 a tom:Leaf .\n")
    assert main(["validate", str(good)]) == 0
    assert capsys.readouterr().out == f"{good}: valid (syntax, shacl, coherence, owl rl)\n"
    assert main(["validate", str(bad)]) == 1
    assert capsys.readouterr().out == (
        f"{bad}: 1 violation(s)\n  OWL: the model is inconsistent with the ontology: Disjoint "
        "classes tom:Truss and tom:Leaf have a common individual :truss2 (OWL 2 RL rules; "
        "install Java for the complete check with HermiT)\n")
