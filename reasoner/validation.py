"""Checking RDF files before they enter the world model: Turtle syntax, SHACL shapes, OWL.

Every problem is reported with the file, the node and property it concerns, and a message a
user can act on; nothing is loaded unless the whole file passes.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import pyoxigraph as ox
import rdflib
from pyshacl import validate as shacl_validate
from rdflib.namespace import SH

from reasoner.errors import InputError, ValidationError
from reasoner.resources import ontology_dir
from reasoner.vocabulary import PREFIXES

ONTOLOGY_FILES = ("core.ttl", "tomato.ttl")


@dataclass
class Report:
    """The outcome of validating one file."""

    path: Path
    violations: list[str] = field(default_factory=list)
    checks: list[str] = field(default_factory=list)

    @property
    def valid(self) -> bool:
        return not self.violations


def parse_turtle(path: Path, base_iri: str | None = None) -> list[ox.Quad]:
    """Parse a Turtle file into quads (default graph), or raise naming the file and line.

    Raises:
        InputError: if the file is missing or does not parse.
    """
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        return list(ox.parse(path=str(path), format=ox.RdfFormat.TURTLE, base_iri=base_iri))
    except SyntaxError as error:
        raise InputError(f"{path}: Turtle syntax error: {error}") from None
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: cannot read: {error}") from None


def _short(term: rdflib.term.Node, graph: rdflib.Graph) -> str:
    if isinstance(term, rdflib.URIRef):
        return str(term.n3(graph.namespace_manager))
    if isinstance(term, rdflib.BNode):
        return "[blank node]"
    return str(term.n3())


def _path_text(results: rdflib.Graph, path: rdflib.term.Node | None, data: rdflib.Graph) -> str:
    if isinstance(path, rdflib.URIRef):
        return _short(path, data)
    inverse = results.value(path, SH.inversePath) if path is not None else None
    if isinstance(inverse, rdflib.URIRef):
        return "^" + _short(inverse, data)
    return "(complex path)"


def _rdflib_graph(quads: list[ox.Quad]) -> rdflib.Graph:
    data = ox.serialize([q.triple for q in quads], format=ox.RdfFormat.N_TRIPLES)
    graph = rdflib.Graph()
    if data:
        graph.parse(data=data.decode(), format="nt")
    for prefix, iri in PREFIXES.items():
        graph.bind(prefix, iri)
    return graph


def _ontology_graph() -> rdflib.Graph:
    graph = rdflib.Graph()
    for name in ONTOLOGY_FILES:
        graph.parse(ontology_dir() / name, format="turtle")
    return graph


def shacl_violations(quads: list[ox.Quad], base_iri: str | None = None) -> list[str]:
    """Validate quads against ``ontology/shapes.ttl``; one line per violation."""
    data = _rdflib_graph(quads)
    if base_iri:
        data.bind("", base_iri)
    shapes = rdflib.Graph().parse(ontology_dir() / "shapes.ttl", format="turtle")
    conforms, results, _ = shacl_validate(
        data, shacl_graph=shapes, ont_graph=_ontology_graph(), inference="none",
        allow_warnings=True,
    )
    if conforms:
        return []
    lines = []
    assert isinstance(results, rdflib.Graph)
    for result in results.subjects(rdflib.RDF.type, SH.ValidationResult):
        focus = results.value(result, SH.focusNode)
        path = results.value(result, SH.resultPath)
        message = results.value(result, SH.resultMessage)
        value = results.value(result, SH.value)
        where = _short(focus, data) if focus is not None else "?"
        prop = _path_text(results, path, data)
        text = str(message) if message is not None else "violates a shape"
        extra = f" (value {_short(value, data)})" if value is not None else ""
        lines.append(f"node {where}, property {prop}: {text}{extra}")
    return sorted(lines)


def owl_violations(quads: list[ox.Quad]) -> list[str]:
    """Check the ontology plus ``quads`` for OWL consistency with owlready2's HermiT reasoner.

    owlready2 cannot read Turtle, so everything is converted to RDF/XML with rdflib first.
    HermiT needs Java; without it the check is skipped with a note (returned as ``[]``).

    Raises:
        InputError: if Java is not installed.
    """
    if shutil.which("java") is None:
        raise InputError("the OWL consistency check needs Java (install a JRE, or use --no-owl)")
    import owlready2

    graph = _ontology_graph() + _rdflib_graph(quads)
    # everything imported is merged already; owlready2 would try to download the imports
    graph.remove((None, rdflib.OWL.imports, None))
    with tempfile.TemporaryDirectory() as tmp:
        xml = Path(tmp) / "model.owl"
        graph.serialize(destination=str(xml), format="xml")
        world = owlready2.World()
        onto = world.get_ontology(xml.as_uri()).load()
        try:
            with onto:
                owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
        except owlready2.OwlReadyInconsistentOntologyError:
            inconsistent = [str(c.iri) for c in world.inconsistent_classes()]
            detail = f" (unsatisfiable: {', '.join(inconsistent)})" if inconsistent else ""
            return [f"OWL: the model is inconsistent with the ontology{detail}"]
        unsat = [str(c.iri) for c in world.inconsistent_classes() if str(c.iri) != str(owlready2.Nothing.iri)]
    return [f"OWL: class {iri} is unsatisfiable" for iri in unsat]


def validate_file(
    path: Path, *, base_iri: str | None = None, shapes: bool = True, owl: bool = True
) -> Report:
    """Validate a Turtle file: syntax, then the SHACL shapes, then OWL consistency.

    A syntax error stops the checks (reported as the single violation).
    """
    report = Report(path)
    try:
        quads = parse_turtle(path, base_iri)
    except InputError as error:
        report.violations.append(str(error))
        return report
    report.checks.append("syntax")
    if shapes:
        report.violations += shacl_violations(quads, base_iri)
        report.checks.append("shacl")
    if owl:
        report.violations += owl_violations(quads)
        report.checks.append("owl")
    return report


def require_valid_plant(path: Path, base_iri: str) -> list[ox.Quad]:
    """Parse and SHACL-validate a plant model; return its quads, or raise ValidationError."""
    quads = parse_turtle(path, base_iri)
    violations = shacl_violations(quads, base_iri)
    if violations:
        raise ValidationError(
            f"{path}: {len(violations)} SHACL violation(s), first: {violations[0]}", violations
        )
    return quads
