"""The ontology files: they parse, declare what the code uses, and the plant models validate."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
import rdflib

from reasoner.resources import ontology_dir, plant_models, queries_dir, rules_dir
from reasoner.validation import owl_violations, parse_turtle, shacl_violations, validate_file
from reasoner.vocabulary import HG, PROV, SOSA, TOM, plant_base

ONTOLOGY_FILES = sorted(ontology_dir().glob("*.ttl")) + sorted((ontology_dir() / "plants").glob("*.ttl"))
OWL = rdflib.Namespace("http://www.w3.org/2002/07/owl#")


def _declared() -> rdflib.Graph:
    graph = rdflib.Graph()
    for name in ("core.ttl", "tomato.ttl"):
        graph.parse(ontology_dir() / name, format="turtle")
    return graph


@pytest.mark.parametrize("path", ONTOLOGY_FILES, ids=lambda p: p.name)
def test_every_ontology_file_parses_and_is_a_versioned_ontology(path: Path) -> None:
    graph = rdflib.Graph().parse(path, format="turtle", publicID=plant_base(path.stem))
    ontologies = list(graph.subjects(rdflib.RDF.type, OWL.Ontology))
    assert len(ontologies) == 1, f"{path.name} must declare exactly one owl:Ontology"
    assert graph.value(ontologies[0], OWL.versionInfo) is not None, f"{path.name} has no version"


@pytest.mark.parametrize("name", sorted(plant_models()))
def test_shipped_plant_models_satisfy_the_shapes(name: str) -> None:
    path = plant_models()[name]
    assert shacl_violations(parse_turtle(path, plant_base(name)), plant_base(name)) == []


@pytest.mark.skipif(shutil.which("java") is None, reason="HermiT (OWL check) needs Java")
def test_shipped_plant_model_is_owl_consistent_and_a_contradiction_is_caught(
    tmp_path: Path,
) -> None:
    path = plant_models()["three_truss"]
    quads = parse_turtle(path, plant_base("x"))
    assert owl_violations(quads) == []
    # a truss that is also a leaf contradicts the disjointness axioms of the tomato ontology
    bad = tmp_path / "contradiction.ttl"
    bad.write_text(path.read_text() + "\n:truss1 a tom:Leaf .\n")
    report = validate_file(bad, base_iri=plant_base("x"))
    assert any("inconsistent" in v for v in report.violations)


def test_every_vocabulary_constant_is_declared_with_label_and_comment() -> None:
    graph = _declared()
    for namespace in (HG, TOM):
        for term in sorted(namespace.terms()):
            iri = rdflib.URIRef(namespace.base + term)
            assert (iri, None, None) in graph, f"{namespace.base}{term} is not declared"
            assert graph.value(iri, rdflib.RDFS.label) is not None, f"{term} lacks rdfs:label"
            assert graph.value(iri, rdflib.RDFS.comment) is not None, f"{term} lacks rdfs:comment"
    for namespace in (SOSA, PROV):
        for term in sorted(namespace.terms()):
            iri = rdflib.URIRef(namespace.base + term)
            assert (iri, rdflib.RDFS.label, None) in graph, f"{namespace.base}{term} not declared"


def test_every_term_used_in_queries_rules_and_models_is_declared() -> None:
    graph = _declared()
    declared = {str(s) for s in graph.subjects()}
    used: set[str] = set()
    texts = [p.read_text() for p in queries_dir().glob("*.rq")]
    texts += [p.read_text() for p in (ontology_dir() / "plants").glob("*.ttl")]
    texts += [(ontology_dir() / n).read_text() for n in ("skills.ttl", "shapes.ttl")]
    texts += [p.read_text() for p in Path(__file__).parents[2].glob("examples/*.rq")]
    for text in texts:
        used |= {HG.base + t for t in re.findall(r"\bhg:(\w+)", text)}
        used |= {TOM.base + t for t in re.findall(r"\btom:(\w+)", text)}
    missing = sorted(used - declared)
    assert missing == [], f"terms used but not declared in ontology/*.ttl: {missing}"


def test_data_folders_are_found_relative_to_the_code(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert (ontology_dir() / "core.ttl").is_file()
    assert (queries_dir() / "select_trusses.rq").is_file()
    assert rules_dir().is_dir()
