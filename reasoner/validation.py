"""Checking RDF files before they enter the world model: Turtle syntax, shapes, coherence, OWL.

A plant model is checked in this order, each step only on what the one before let through:

1. syntax: it parses as Turtle (a UTF-8 byte order mark at the start is accepted);
2. shacl: what SHACL cannot say, checked here (it holds triples; its ``:plant`` and trusses are
   under the plant's base IRI, i.e. its IRIs are relative; no length is NaN, which pyshacl
   cannot compare), then the SHACL shapes of ``ontology/shapes.ttl``;
3. coherence: ``rules/coherence.lp`` on the model's height windows and spacings: every truss
   keeps a height it can take, and each pair of trusses that contradicts it is named;
4. owl: consistency with the ontology, the skill descriptions and the standard ontologies they
   build on (``ontology/imports/``: SOSA, SSN, PROV-O), with ``hypograph validate`` only: HermiT
   where Java is installed, else an OWL 2 RL closure (owlrl), whose message names the clash.

Every problem is reported with the file, the node and property it concerns, and a message a
user can act on; nothing is loaded unless the whole file passes.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import math
import shutil
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import pyoxigraph as ox
import rdflib
from pyshacl import validate as shacl_validate
from rdflib.namespace import SH

from reasoner.errors import InputError, ValidationError
from reasoner.resources import ontology_dir, rule_file, rules_dir
from reasoner.rule_engine import Fact, atoms, fact, solve
from reasoner.vocabulary import HG, PREFIXES, RDF_TYPE, TOM

ONTOLOGY_FILES = ("core.ttl", "tomato.ttl")
OWL_FILES = (*ONTOLOGY_FILES, "skills.ttl", "imports/sosa.ttl", "imports/ssn.ttl",
             "imports/prov-o.ttl")
"""What a model is checked for OWL consistency with: ours, and the standards we use, as shipped."""
_BOM = b"\xef\xbb\xbf"
_FLOATS = frozenset({"http://www.w3.org/2001/XMLSchema#double",
                     "http://www.w3.org/2001/XMLSchema#float"})
_PLAIN_NUMBERS = frozenset({rdflib.XSD.integer, rdflib.XSD.decimal})
# the classes of a plant model's own nodes: each must be under the plant's base IRI
_PLANT_PARTS = (TOM.Plant, TOM.Stem, TOM.Truss, TOM.LeafDeck, TOM.Leaf, HG.Frame,
                HG.GeometricConnection)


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

    A UTF-8 byte order mark at the start is skipped: the file is still valid UTF-8 Turtle.

    Raises:
        InputError: if the file is missing or does not parse.
    """
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        data = path.read_bytes()
        data = data[len(_BOM):] if data.startswith(_BOM) else data
        return list(ox.parse(data, format=ox.RdfFormat.TURTLE, base_iri=base_iri))
    except SyntaxError as error:
        raise InputError(f"{path}: Turtle syntax error: {error}") from None
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: cannot read: {error}") from None


# --- naming nodes in messages ----------------------------------------------------------------


def _namespaces(base_iri: str | None) -> list[tuple[str, str]]:
    """(namespace, prefix) pairs to abbreviate IRIs with, longest namespace first."""
    pairs = [(iri, prefix) for prefix, iri in PREFIXES.items()]
    if base_iri:
        pairs.append((base_iri, ""))
    return sorted(pairs, key=lambda pair: -len(pair[0]))


def _abbreviate(text: str, base_iri: str | None) -> str:
    """``text`` with every IRI of a known namespace (and the plant's base) abbreviated."""
    for iri, prefix in _namespaces(base_iri):
        text = text.replace(iri, f"{prefix}:")
    return text


def _short(term: rdflib.term.Node, graph: rdflib.Graph) -> str:
    if isinstance(term, rdflib.URIRef):
        return str(term.n3(graph.namespace_manager))
    if isinstance(term, rdflib.BNode):
        return "[blank node]"
    if isinstance(term, rdflib.Literal) and term.datatype in _PLAIN_NUMBERS:
        return str(term)
    return str(term.n3(graph.namespace_manager))


def _ox_short(term: ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple, base_iri: str | None) -> str:
    if isinstance(term, ox.NamedNode):
        short = _abbreviate(term.value, base_iri)
        return short if short != term.value else str(term)
    if isinstance(term, ox.BlankNode):
        return "[blank node]"
    if isinstance(term, ox.Literal) and term.datatype.value.startswith(PREFIXES["xsd"]):
        return f'"{term.value}"^^xsd:{term.datatype.value[len(PREFIXES["xsd"]):]}'
    return str(term)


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


@cache
def _ontology_quads() -> tuple[ox.Quad, ...]:
    return tuple(q for name in ONTOLOGY_FILES for q in parse_turtle(ontology_dir() / name))


# --- step 2: what SHACL cannot say, then the shapes ------------------------------------------


def not_a_number_violations(quads: list[ox.Quad], base_iri: str | None = None) -> list[str]:
    """One line per ``"NaN"`` value: a valid xsd:double, but no length, and pyshacl cannot
    compare it (so the shapes are not run while there is one)."""
    lines = []
    for quad in quads:
        value = quad.object
        if isinstance(value, ox.Literal) and value.datatype.value in _FLOATS:
            try:
                nan = math.isnan(float(value.value))
            except ValueError:
                continue
            if nan:
                lines.append(f"node {_ox_short(quad.subject, base_iri)}, property "
                             f"{_ox_short(quad.predicate, base_iri)}: NaN is not a number: every "
                             f"length must be a finite number (metres) (value {_ox_short(value, base_iri)})")
    return sorted(lines)


def plant_violations(quads: list[ox.Quad], base_iri: str | None = None) -> list[str]:
    """What the shapes cannot say about a plant model as a whole.

    A model must hold triples (an empty file or one with only prefixes is no model), and its
    ``:plant`` and its trusses must be under the plant's base IRI (``base_iri``): a model with
    absolute IRIs parses and may satisfy every shape, but the world model finds no plant under
    the name it was loaded as. Without ``base_iri`` only the first point is checked.
    """
    if not quads:
        return ["no triples: an empty plant model (it needs a :plant with its frame, stem, "
                "trusses and leaf deck; see the README, 'Writing a plant model')"]
    if base_iri is None:
        return []
    typed: dict[str, set[str]] = defaultdict(set)
    outside: list[tuple[int, str]] = []  # (kind, node): the plant first, then its parts
    for quad in quads:
        if (quad.predicate == RDF_TYPE and isinstance(quad.object, ox.NamedNode)
                and quad.object in _PLANT_PARTS):
            typed[quad.object.value].add(str(quad.subject))
            subject = quad.subject
            if not (isinstance(subject, ox.NamedNode) and subject.value.startswith(base_iri)):
                outside.append((_PLANT_PARTS.index(quad.object), str(subject)))
    missing = []
    if str(ox.NamedNode(base_iri + "plant")) not in typed[TOM.Plant.value]:
        missing.append("tom:Plant :plant")
    trusses = typed[TOM.Truss.value]
    if not any(t.startswith(f"<{base_iri}") for t in trusses):
        missing.append("truss")
    if missing:
        line = f"no {' and no '.join(missing)} under the plant's base IRI <{base_iri}>"
        if outside:
            line += (f": the model's IRIs are absolute (e.g. {min(outside)[1]}); write them "
                     "relative to the file (@prefix : <> .)")
        return [line]
    return [f"node {iri}: a truss outside the plant's base IRI <{base_iri}>; write its IRI "
            "relative to the file (@prefix : <> .)"
            for iri in sorted({node for _, node in outside} & trusses)]


def shacl_violations(quads: list[ox.Quad], base_iri: str | None = None) -> list[str]:
    """Validate quads against ``ontology/shapes.ttl``; one line per violation.

    The data graph is an in-memory pyoxigraph store holding the model and the ontology, so
    that pyshacl runs the shapes' SPARQL-based constraints with Oxigraph (rdflib would parse
    each query again for every focus node: seconds instead of milliseconds).
    """
    data = ox.Store()
    data.extend(ox.Quad(q.subject, q.predicate, q.object) for q in [*quads, *_ontology_quads()])
    names = rdflib.Graph()  # only to abbreviate IRIs
    for prefix, iri in PREFIXES.items():
        names.bind(prefix, iri)
    if base_iri:
        names.bind("", base_iri)
    shapes = rdflib.Graph().parse(ontology_dir() / "shapes.ttl", format="turtle")
    conforms, results, _ = shacl_validate(
        data,  # type: ignore[arg-type]  # pyshacl takes a pyoxigraph Store; its hints omit it
        shacl_graph=shapes, inference="none", allow_warnings=True, inplace=True,
    )
    if conforms:
        return []
    lines = []
    assert isinstance(results, rdflib.Graph)
    # the report's own results: a nested shape's (sh:node) come again in their sh:detail
    for result in results.objects(None, SH.result):
        focus = results.value(result, SH.focusNode)
        path = results.value(result, SH.resultPath)
        message = results.value(result, SH.resultMessage)
        value = results.value(result, SH.value)
        where = _short(focus, names) if focus is not None else "?"
        prop = f", property {_path_text(results, path, names)}" if path is not None else ""
        text = _abbreviate(str(message), base_iri) if message is not None else "violates a shape"
        extra = ""
        if value is not None and value != focus:  # a SPARQL constraint's value is its focus
            extra = f" (value {_short(value, names)})"
        lines.append(f"node {where}{prop}: {text}{extra}")
    return sorted(lines)


# --- step 3: coherence of the windows and spacings (a rule) ----------------------------------


def _mm(metres: float) -> int:
    return round(metres * 1000.0)


def _metres(mm: int) -> str:
    text = f"{mm / 1000.0:.3f}"
    return text[:-1] if text.endswith("0") else text


def _number(term: ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple | None) -> float | None:
    if not isinstance(term, ox.Literal):
        return None
    try:
        number = float(term.value)
    except ValueError:
        return None
    return number if math.isfinite(number) else None


@dataclass
class _Model:
    """The trusses, windows and spacings of a parsed plant model, in millimetres."""

    ranks: dict[str, int] = field(default_factory=dict)
    windows: dict[str, tuple[int, int]] = field(default_factory=dict)
    spacings: dict[tuple[str, str], str] = field(default_factory=dict)  # (lower, upper) → node
    facts: list[Fact] = field(default_factory=list)


def _coherence_model(quads: list[ox.Quad]) -> _Model:
    types: dict[str, set[str]] = defaultdict(set)
    values: dict[tuple[str, str], list[ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple]]
    values = defaultdict(list)
    for quad in quads:
        subject = str(quad.subject)
        if quad.predicate == RDF_TYPE:
            types[subject].add(str(quad.object))
        values[(subject, quad.predicate.value)].append(quad.object)

    def one(subject: str, prop: ox.NamedNode) -> ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple | None:
        found = values.get((subject, prop.value), [])
        return found[0] if len(found) == 1 else None

    model = _Model()
    truss, stem = str(TOM.Truss), str(TOM.Stem)
    for node, kinds in types.items():
        rank = _number(one(node, HG.rank))
        if truss in kinds and rank is not None:
            model.ranks[node] = int(rank)
    for (node, prop), objects in values.items():
        if prop != HG.source.value or len(objects) != 1:
            continue
        source, target = str(objects[0]), one(node, HG.target)
        lo, hi = _number(one(node, HG.zMin)), _number(one(node, HG.zMax))
        if target is None or lo is None or hi is None or str(target) not in model.ranks:
            continue
        if stem in types.get(source, set()):
            model.windows[str(target)] = (_mm(lo), _mm(hi))
            model.facts.append(fact("abs_range", str(target), _mm(lo), _mm(hi)))
        elif source in model.ranks:
            model.spacings[(source, str(target))] = node
            model.facts.append(fact("spacing", source, str(target), _mm(lo), _mm(hi)))
    model.facts += [fact("truss", node, rank) for node, rank in model.ranks.items()]
    return model


def coherence_violations(quads: list[ox.Quad], base_iri: str | None = None) -> list[str]:
    """Run ``rules/coherence.lp`` on a plant model's windows and spacings; one line per problem.

    Each pair of trusses whose windows the spacings between them contradict gets a line naming
    both, their windows and the spacing; a truss left without a height for another reason gets
    a line of its own. Meant for a model that satisfies the shapes (ranks unique and without
    gaps, each spacing between neighbours): others give facts it does not describe.
    """
    model = _coherence_model(quads)
    if not model.ranks:
        return []
    result = solve([rule_file("coherence")], model.facts, max_models=1)
    answer = result.models[0]

    def name(node: str) -> str:
        if node.startswith("_:"):
            return "[blank node]"
        short = _abbreviate(node[1:-1], base_iri)
        return short if short != node[1:-1] else node

    lines: list[tuple[int, int, str]] = []
    named: set[str] = set()
    for upper, lower, lo, hi in atoms(answer, "incoherent", 4):
        upper, lower, lo, hi = str(upper), str(lower), int(lo), int(hi)
        named |= {upper, lower}
        (a, b), (c, d) = model.windows[upper], model.windows[lower]
        link = model.spacings.get((lower, upper))
        how = (f"spacing {name(link)}" if link is not None else
               f"the spacings from {name(lower)} up to {name(upper)}")
        lines.append((model.ranks[upper], -model.ranks[lower],
                      f"node {name(upper)}: no height in its window {_metres(a)}-{_metres(b)} m "
                      f"is {_metres(lo)}-{_metres(hi)} m above any height of {name(lower)} in its "
                      f"window {_metres(c)}-{_metres(d)} m ({how})"))
    for (node,) in atoms(answer, "empty_window", 1):
        node = str(node)
        if node in named or node not in model.windows:
            continue
        a, b = model.windows[node]
        lines.append((model.ranks[node], 0,
                      f"node {name(node)}: the other trusses' windows and spacings leave no height "
                      f"in its window {_metres(a)}-{_metres(b)} m"))
    return [text for _, _, text in sorted(lines)]


# --- step 4: OWL ---------------------------------------------------------------------------

_OWL_IMPORTS = ox.NamedNode("http://www.w3.org/2002/07/owl#imports")
_PROPERTY_KINDS = {"http://www.w3.org/2002/07/owl#ObjectProperty": "object",
                   "http://www.w3.org/2002/07/owl#DatatypeProperty": "datatype"}
_ARTICLES = {"object": "an", "datatype": "a"}


def java_path() -> str | None:
    """The Java runtime HermiT runs on, or None (then the OWL RL check runs instead)."""
    return shutil.which("java")


@cache
def _owl_ontology_quads() -> tuple[ox.Quad, ...]:
    return tuple(q for name in OWL_FILES for q in parse_turtle(ontology_dir() / name))


def _owl_triples(quads: Iterable[ox.Quad]) -> bytes:
    """The shipped ontologies plus ``quads`` as one N-Triples document, every graph merged.

    Everything imported is merged already (owlready2 would try to download the imports), and
    literals keep their lexical forms: the world model's millisecond ``xsd:dateTime`` stays one
    (HermiT rejects finer ones).
    """
    triples = {q.triple for q in (*_owl_ontology_quads(), *quads) if q.predicate != _OWL_IMPORTS}
    return ox.serialize(sorted(triples, key=str), format=ox.RdfFormat.N_TRIPLES) or b""


def owl_violations(quads: Iterable[ox.Quad], base_iri: str | None = None) -> list[str]:
    """Check ``quads`` for OWL consistency with the ontology, the skills and their imports.

    First, what OWL 2 DL requires of the data itself: an object property has resources as
    values and a datatype property literals (a literal ``sosa:phenomenonTime`` is no time entity).
    Then with Java, HermiT (owlready2) decides OWL 2 DL consistency and names the unsatisfiable
    classes. Without Java, an OWL 2 RL closure (owlrl) runs instead: it finds the clashes its
    rules can derive (disjoint classes sharing an individual, a functional property with two
    values…) and names each; an ontology it passes may still be inconsistent in OWL 2 DL.
    ``base_iri`` abbreviates the plant's own IRIs in messages.
    """
    quads = list(quads)
    kinds = property_kind_violations(quads, base_iri)
    if kinds:
        return kinds
    data = _owl_triples(quads)
    if java_path() is None:
        return _owl_rl_violations(data, base_iri)
    return _hermit_violations(data)


def property_kind_violations(quads: Iterable[ox.Quad], base_iri: str | None = None) -> list[str]:
    """One line per value of the wrong kind: a literal of an object property, or a resource of a
    datatype property, as the ontology and its imports declare them."""
    quads = list(quads)
    declared: dict[str, str] = {}  # property IRI -> "object" or "datatype"
    for quad in (*_owl_ontology_quads(), *quads):
        if quad.predicate == RDF_TYPE and isinstance(quad.object, ox.NamedNode):
            kind = _PROPERTY_KINDS.get(quad.object.value)
            if kind is not None and isinstance(quad.subject, ox.NamedNode):
                declared[quad.subject.value] = kind
    lines = set()
    for quad in quads:
        kind = declared.get(quad.predicate.value)
        literal = isinstance(quad.object, ox.Literal)
        if (kind == "object" and literal) or (kind == "datatype" and not literal):
            wanted = "an IRI or a blank node" if literal else "a literal"
            lines.add(f"OWL: node {_ox_short(quad.subject, base_iri)}, property "
                      f"{_ox_short(quad.predicate, base_iri)}: {_ARTICLES[kind]} {kind} property "
                      f"takes {wanted}, not {_ox_short(quad.object, base_iri)}")
    return sorted(lines)


def _hermit_violations(data: bytes) -> list[str]:
    import owlready2

    world = owlready2.World()
    onto = world.get_ontology("https://w3id.org/hypograph/checked#")
    # owlready2 warns on stderr of punned terms of the standards (prov:wasRevisionOf is both an
    # annotation and an object property): nothing the user can act on
    with contextlib.redirect_stderr(io.StringIO()):
        onto.load(fileobj=io.BytesIO(data), format="ntriples")
    try:
        with onto:
            owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
    except owlready2.OwlReadyInconsistentOntologyError:
        inconsistent = [str(c.iri) for c in world.inconsistent_classes()]
        detail = f" (unsatisfiable: {', '.join(inconsistent)})" if inconsistent else ""
        return [f"OWL: the model is inconsistent with the ontology{detail} (HermiT)"]
    unsat = [str(c.iri) for c in world.inconsistent_classes()
             if str(c.iri) != str(owlready2.Nothing.iri)]
    return [f"OWL: class {iri} is unsatisfiable (HermiT)" for iri in unsat]


def _owl_rl_violations(data: bytes, base_iri: str | None) -> list[str]:
    import owlrl

    graph = rdflib.Graph()
    graph.parse(data=data.decode(), format="nt")
    closure = owlrl.OWLRL_Semantics(graph, False, False, rdfs=False)
    closure.closure()
    return [f"OWL: the model is inconsistent with the ontology: {_abbreviate(message, base_iri)} "
            "(OWL 2 RL rules; install Java for the complete check with HermiT)"
            for message in sorted(closure.error_messages)]


# --- the whole check -------------------------------------------------------------------------


def model_violations(quads: list[ox.Quad], base_iri: str | None = None) -> tuple[list[str], list[str]]:
    """Steps 2 and 3 on parsed quads: the violations, and the checks that ran.

    Each step runs only on a model the one before let through: the shapes not on a model with
    a NaN, the coherence rule not on a model that breaks the shapes.
    """
    violations = not_a_number_violations(quads, base_iri)
    if violations:
        return violations, []
    violations = plant_violations(quads, base_iri) + shacl_violations(quads, base_iri)
    if violations:
        return violations, ["shacl"]
    return coherence_violations(quads, base_iri), ["shacl", "coherence"]


def validate_file(
    path: Path, *, base_iri: str | None = None, shapes: bool = True, owl: bool = True
) -> Report:
    """Validate a Turtle file: syntax, then the shapes and the coherence, then OWL consistency.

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
        violations, checks = model_violations(quads, base_iri)
        report.violations += violations
        report.checks += checks
    if owl:
        report.violations += owl_violations(quads, base_iri)
        report.checks.append("owl" if java_path() is not None else "owl rl")
    return report


_VALID_PLANTS: dict[tuple[str, str, str], tuple[ox.Quad, ...]] = {}
"""The quads of each plant model that passed in this process, by (content hash, base IRI,
rules folder)."""


def require_valid_plant(path: Path, base_iri: str) -> list[ox.Quad]:
    """Parse and check a plant model (shapes and coherence); return its quads, or raise.

    A model that passed is remembered by its content for the rest of the process: the episodes
    of an experiment, each with a fresh world model, load the same few models hundreds of times,
    and checking the shapes is most of loading one (tens of milliseconds). A model that fails
    is checked again at every load.

    Raises:
        InputError: the file is missing or does not parse (file and line).
        ValidationError: the model breaks the shapes or is not coherent; the message names the
            file, how many violations and the first, and ``violations`` holds them all.
    """
    key = _content_key(path, base_iri)
    if key in _VALID_PLANTS:
        return list(_VALID_PLANTS[key])
    quads = parse_turtle(path, base_iri)
    violations, _ = model_violations(quads, base_iri)
    if violations:
        raise ValidationError(
            f"{path}: {len(violations)} violation(s), first: {violations[0]}", violations
        )
    if key is not None:
        _VALID_PLANTS[key] = tuple(quads)
    return quads


def _content_key(path: Path, base_iri: str) -> tuple[str, str, str] | None:
    """What a plant model's check depends on and may change within a process: the contents of
    the file and of the shapes, the base IRI and the rules folder (``$HYPOGRAPH_RULES``); None
    if the file cannot be read (:func:`parse_turtle` then says why)."""
    try:
        digest = hashlib.sha256(path.read_bytes())
        digest.update((ontology_dir() / "shapes.ttl").read_bytes())
    except OSError:
        return None
    return digest.hexdigest(), base_iri, str(rules_dir())
