"""Prior knowledge: the ontology, the skill descriptions, and one plant model per plant.

Named graphs:

* the ontology graph (``ONTOLOGY_GRAPH``): ``ontology/core.ttl`` and ``ontology/tomato.ttl``;
* the skills graph (``SKILLS_GRAPH``): the skill descriptions of ``ontology/skills.ttl``;
* one model graph per plant model as loaded (``model_graph(hash)``): its validated triples,
  whose relative IRIs resolve against the plant's base IRI, named by their content hash;
* the plant registry (``PLANTS_GRAPH``): ``<plant> hg:model <model graph>``, with each model's
  hash and source file.

A plant name is bound to one model. Every write is append-only, so that several robots can load
at once on one server (Oxigraph detects no write conflicts): two loads of the same model write
the same quads, and two different models under one name write two graphs and two links, which
every later open of that plant (:meth:`PriorGraphs.prior_graph`) refuses, naming both, instead
of reading a merged model.

:class:`PriorGraphs` writes these and reads the model trusses, their spacings, the leaf deck,
the stem and the skills from them.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pyoxigraph as ox
import rdflib
from pyoxigraph import Literal, NamedNode, Quad
from rdflib.compare import to_canonical_graph

from reasoner.errors import InputError
from reasoner.records import LeafDeck, ModelTruss, SkillDescription, Spacing
from reasoner.resources import ontology_dir, plant_model_path
from reasoner.store import Backend, Row
from reasoner.validation import parse_turtle, require_valid_plant
from reasoner.vocabulary import (
    HG,
    OLD_PRIOR_BASE,
    ONTOLOGY_GRAPH,
    PLANTS_GRAPH,
    RDF_TYPE,
    SKILLS_GRAPH,
    SKOLEM_BASE,
    local_name,
    model_graph,
    plant_base,
    plant_iri,
    plant_name,
)
from reasoner.world_model.session import Session
from reasoner.world_model.terms import (
    in_graph,
    integer,
    node,
    optional_float,
    optional_int,
    real,
    text,
)

_ONTOLOGY_FILES = ("core.ttl", "tomato.ttl")


def ontology_quads() -> list[Quad]:
    """The ontology files' triples, in the ontology graph."""
    quads: list[Quad] = []
    for name in _ONTOLOGY_FILES:
        quads += in_graph(parse_turtle(ontology_dir() / name), ONTOLOGY_GRAPH)
    return quads


def skill_quads() -> list[Quad]:
    """The skill descriptions' triples, in the skills graph."""
    return in_graph(parse_turtle(ontology_dir() / "skills.ttl"), SKILLS_GRAPH)


# --- plant models as loaded ---------------------------------------------------------------------


@dataclass(frozen=True)
class PlantModel:
    """A plant model in the world model.

    Attributes:
        graph: the named graph holding its triples.
        digest: its content hash (SHA-256, hex), which names the graph.
        sources: the names of the files it was loaded from.
    """

    graph: NamedNode
    digest: str
    sources: tuple[str, ...] = ()

    def describe(self) -> str:
        """``three_truss.ttl (sha256 1a2b3c4d5e6f)``: its files and the start of its hash."""
        files = ", ".join(self.sources) or "a model of unknown source"
        return f"{files} (sha256 {self.digest[:12]})"


@dataclass(frozen=True)
class PlantLoad:
    """What loading a model under a plant name writes (see :meth:`PriorGraphs.plant_load`).

    Attributes:
        name: the plant name.
        path: the model file.
        model: the model, as it is (or will be) in the world model.
        quads: the quads to write: none if the plant is already loaded from this very model.
    """

    name: str
    path: Path
    model: PlantModel
    quads: list[Quad]

    def describe(self) -> str:
        """``models/p.ttl (sha256 1a2b3c4d5e6f)``: the file as given and the start of its hash."""
        return f"{self.path} (sha256 {self.model.digest[:12]})"

    @property
    def already_loaded(self) -> bool:
        """Whether the plant is loaded from this model already (loading it is a no-op)."""
        return not self.quads


def _has_blank_node(triple: ox.Triple) -> bool:
    return isinstance(triple.subject, ox.BlankNode) or isinstance(triple.object, ox.BlankNode)


def _canonical(triples: set[ox.Triple]) -> list[ox.Triple]:
    """The triples with their blank nodes labelled canonically (rdflib's RGDA1), if they have any.

    A parser labels blank nodes afresh on each parse; canonical labels make the same model give
    the same triples, and so the same hash, on every load.
    """
    if not any(_has_blank_node(t) for t in triples):
        return list(triples)
    data = ox.serialize(list(triples), format=ox.RdfFormat.N_TRIPLES) or b""
    canonical = to_canonical_graph(rdflib.Graph().parse(data=data.decode(), format="nt"))
    return [q.triple for q in ox.parse(canonical.serialize(format="nt"),
                                       format=ox.RdfFormat.N_TRIPLES)]


def model_quads(plant: str, quads: Iterable[Quad], source: str) -> tuple[PlantModel, list[Quad]]:
    """The quads that load a parsed, validated model as the prior knowledge of ``plant``.

    The model's triples go into a graph named by their content hash: the SHA-256 of their
    N-Triples lines, sorted, with literals in the canonical form the store keeps (``0.30`` is
    ``0.3``) and blank nodes labelled canonically, then written as IRIs under ``SKOLEM_BASE``
    (so that two loads of one model write the very same quads, on any server). The plant
    registry gets the link ``<plant> hg:model <graph>``, the hash and the source file name.

    Returns:
        The model and every quad to write, the registry's last.

    Example:
        >>> from reasoner.validation import require_valid_plant
        >>> path = plant_model_path("three_truss")
        >>> model, quads = model_quads("p1", require_valid_plant(path, plant_base("p1")), path.name)
        >>> model.describe().startswith("three_truss.ttl (sha256 ")
        True
    """
    stored = ox.Store()  # in memory: it writes literals as every store keeps them
    stored.extend(Quad(t.subject, t.predicate, t.object) for t in _canonical({q.triple for q in quads}))
    triples = [q.triple for q in stored]
    lines = sorted(f"{t.subject} {t.predicate} {t.object} ." for t in triples)
    digest = hashlib.sha256("\n".join(lines).encode()).hexdigest()
    graph = model_graph(digest)

    def iri(term: ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple) -> ox.NamedNode | ox.Literal | ox.Triple:
        return NamedNode(f"{SKOLEM_BASE}{digest}/{term.value}") if isinstance(term, ox.BlankNode) else term

    out = [Quad(iri(t.subject), t.predicate, iri(t.object), graph) for t in triples]  # type: ignore[arg-type]
    out += [
        Quad(graph, RDF_TYPE, HG.PlantModel, PLANTS_GRAPH),
        Quad(graph, HG.contentHash, Literal(digest), PLANTS_GRAPH),
        Quad(graph, HG.sourceFile, Literal(source), PLANTS_GRAPH),
        Quad(plant_iri(plant), HG.model, graph, PLANTS_GRAPH),
    ]
    return PlantModel(graph, digest, (source,)), out


def _models(rows: Sequence[Row]) -> list[PlantModel]:
    found: dict[str, tuple[str, list[str]]] = {}
    for row in rows:
        graph = node(row, "model")
        digest = text(row, "hash") if "hash" in row else local_name(graph)
        sources = found.setdefault(graph.value, (digest, []))[1]
        if "source" in row:
            sources.append(text(row, "source"))
    return [PlantModel(NamedNode(g), digest, tuple(sources)) for g, (digest, sources) in
            sorted(found.items())]


def _two_models(plant: str, models: Sequence[PlantModel]) -> InputError:
    names = " and ".join(m.describe() for m in models)
    return InputError(
        f"plant {plant!r} has {len(models)} models, refused (never merged): {names}; loads "
        f"under one name raced: keep one by deleting the other hg:model link of "
        f"<{plant_iri(plant).value}> from graph <{PLANTS_GRAPH.value}>, or load each under a "
        "name of its own"
    )


class PriorGraphs(Session):
    """The ontology, skills and prior graphs: written once, then read.

    The prior graph and the stem row of each plant are cached (a plant's model never changes
    once loaded); any :meth:`insert` forgets them.
    """

    def __init__(self, backend: Backend) -> None:
        super().__init__(backend)
        self._stems: dict[str, Row] = {}
        self._priors: dict[str, NamedNode] = {}

    def _forget(self) -> None:
        self._stems.clear()
        self._priors.clear()
        super()._forget()

    # --- loading ------------------------------------------------------------------------

    def ensure_ontology(self) -> None:
        """Load the ontology and the skill descriptions once (skipped if already there)."""
        if not self.has_graph(ONTOLOGY_GRAPH):
            self._write(ontology_quads())
        if not self.has_graph(SKILLS_GRAPH):
            self._write(skill_quads())

    def load_plant(self, model: str | Path, plant: str | None = None) -> str:
        """Validate a plant model (Turtle, shapes, coherence) and load it as plant ``plant``.

        The model's relative IRIs resolve against the plant's base IRI, so one model file can
        describe many plants. Loading is atomic; loading the model a plant is already loaded
        from again does nothing.

        Returns:
            The plant name (default: the model file's stem).

        Raises:
            InputError: unknown model, Turtle syntax error (file and line), a plant already
                loaded from another model (naming both), or a plant that ended up with two
                models because another load under its name raced this one.
            ValidationError: violations of the shapes or of coherence (each with its node).
        """
        load = self.plant_load(model, plant)
        if load.quads:
            self._write(load.quads)
            self._priors.pop(load.name, None)
            self.prior_graph(load.name)  # a load under the same name may have raced this one
        return load.name

    def plant_load(self, model: str | Path, plant: str | None = None) -> PlantLoad:
        """Validate a plant model and say what loading it as plant ``plant`` writes.

        Raises:
            InputError: as :meth:`load_plant`; nothing is written.
            ValidationError: as :meth:`load_plant`.
        """
        path = plant_model_path(model)
        name = plant or path.stem
        if not name or any(c in name for c in "/#<> \"{}|\\^`"):
            raise InputError(f"plant name {name!r} is not usable in an IRI")
        loaded, quads = model_quads(name, require_valid_plant(path, plant_base(name)), path.name)
        load = PlantLoad(name, path, loaded, quads)
        models = self.plant_models(name)
        if not models:
            return load
        if len(models) > 1:
            raise _two_models(name, models)
        if models[0].graph != loaded.graph:
            raise InputError(
                f"plant {name!r} is already loaded from {models[0].describe()}; {load.describe()} "
                "is a different model: load it under a name of its own (--plant NAME)"
            )
        return PlantLoad(name, path, models[0], [])

    def check_plant_links(self, quads: Sequence[Quad]) -> set[str]:
        """The plants a dataset (e.g. a dump) links to a model; raise if one would get two.

        Raises:
            InputError: the dataset links a plant to a model other than the one it has in the
                world model, or to two models (naming both); nothing is written.
        """
        links: dict[str, set[str]] = {}
        for quad in quads:
            if (quad.graph_name == PLANTS_GRAPH and quad.predicate == HG.model
                    and isinstance(quad.subject, NamedNode) and isinstance(quad.object, NamedNode)):
                name = plant_name(quad.subject)
                if name is not None:
                    links.setdefault(name, set()).add(quad.object.value)
        for name, graphs in sorted(links.items()):
            models = {m.graph.value: m for m in self.plant_models(name)}
            every = sorted(graphs | set(models))
            if len(every) > 1:
                described = [models[g] if g in models else PlantModel(NamedNode(g), local_name(g))
                             for g in every]
                raise InputError(f"the dataset would give plant {name!r} a second model: "
                                 + " and ".join(m.describe() for m in described))
        return set(links)

    def plant_models(self, plant: str) -> list[PlantModel]:
        """The models plant ``plant`` was loaded from: none, one, or more if loads raced."""
        rows = self.select("select_plant_models", {"plant": plant_iri(plant)},
                           default_graph=[PLANTS_GRAPH])
        return _models(rows)

    def prior_graph(self, plant: str) -> NamedNode:
        """The named graph holding the prior knowledge of ``plant``: the model it was loaded from.

        This is the one place that resolves a plant to its model; the answer is cached.

        Raises:
            InputError: ``plant`` is not loaded (the message names the loaded plants), or it
                has two models (loads under one name raced): refused, naming both.
        """
        if plant not in self._priors:
            models = self.plant_models(plant)
            if not models:
                raise self._unknown_plant(plant)
            if len(models) > 1:
                raise _two_models(plant, models)
            self._priors[plant] = models[0].graph
        return self._priors[plant]

    def _unknown_plant(self, plant: str) -> InputError:
        """Why ``plant`` has no model: not loaded, or stored in the layout before model graphs
        (one graph per plant, ``OLD_PRIOR_BASE`` + name), which this version does not read."""
        rows = self.select("select_old_priors", {"prefix": Literal(OLD_PRIOR_BASE)})
        old = {local_name(node(r, "graph")): node(r, "graph") for r in rows}
        if plant in old:
            return InputError(
                f"plant {plant!r} is stored in the layout of an earlier version (graph "
                f"<{old[plant].value}>), which this version does not read: load its model again "
                f"(hypograph load MODEL.ttl --plant {plant})")
        known = ", ".join(self.plants()) or "none"
        earlier = (f"; in the layout of an earlier version, which this version does not read: "
                   f"{', '.join(sorted(old))} (load their models again)") if old else ""
        return InputError(f"unknown plant {plant!r} (loaded plants: {known}){earlier}")

    def plants(self) -> list[str]:
        """The names of the plants whose prior knowledge is loaded."""
        names = (plant_name(node(r, "plant"))
                 for r in self.select("select_plants", default_graph=[PLANTS_GRAPH]))
        return [name for name in names if name is not None]

    def require_plant(self, plant: str) -> None:
        """Raise InputError if ``plant`` is not loaded (naming the loaded plants) or has two models."""
        self.prior_graph(plant)

    # --- reading the plant model ----------------------------------------------------------

    def _plant_select(self, query: str, plant: str) -> list[Row]:
        return self.select(query, {"plant": plant_iri(plant)},
                           default_graph=[self.prior_graph(plant)])

    def trusses(self, plant: str) -> list[ModelTruss]:
        """The model trusses of ``plant``, lowest first."""
        return [
            ModelTruss(
                iri=node(r, "truss"), name=local_name(node(r, "truss")), rank=integer(r, "rank"),
                z_min=real(r, "zMin"), z_max=real(r, "zMax"),
                radial_min=optional_float(r, "radialMin"),
                radial_max=optional_float(r, "radialMax"),
                tomatoes_min=optional_int(r, "tomatoesMin"),
                tomatoes_max=optional_int(r, "tomatoesMax"),
                tomato_radius_min=optional_float(r, "tomatoRadiusMin"),
                tomato_radius_max=optional_float(r, "tomatoRadiusMax"),
                tomato_spacing_max=optional_float(r, "tomatoSpacingMax"),
            )
            for r in self._plant_select("select_trusses", plant)
        ]

    def spacings(self, plant: str) -> list[Spacing]:
        """The relative vertical connections between neighbouring trusses of ``plant``."""
        return [Spacing(node(r, "lower"), node(r, "upper"), real(r, "zMin"), real(r, "zMax"))
                for r in self._plant_select("select_spacings", plant)]

    def required_trusses(self, plant: str) -> list[NamedNode]:
        """The trusses the task must localise: those that can hang below the leaf-removal level."""
        return [node(r, "truss") for r in self._plant_select("select_required_trusses", plant)]

    def leaf_deck(self, plant: str) -> LeafDeck:
        """The leaf-removal level of ``plant``."""
        rows = self._plant_select("select_leaf_deck", plant)
        if not rows:
            raise InputError(f"plant {plant!r} has no leaf deck")
        return LeafDeck(node(rows[0], "deck"), real(rows[0], "zMin"), real(rows[0], "zMax"))

    def _stem_row(self, plant: str) -> Row:
        if plant in self._stems:
            return self._stems[plant]
        rows = self._plant_select("select_stem", plant)
        if not rows:
            self.require_plant(plant)
            raise InputError(f"plant {plant!r} has no stem or no frame")
        self._stems[plant] = rows[0]
        return rows[0]

    def stem(self, plant: str) -> NamedNode:
        """The stem of ``plant``."""
        return node(self._stem_row(plant), "stem")

    def _frame(self, plant: str) -> NamedNode:
        """The plant frame of ``plant`` (its origin is the stem base)."""
        return node(self._stem_row(plant), "frame")

    # --- skills -----------------------------------------------------------------------------

    def skills(self) -> list[SkillDescription]:
        """The skills described in the world model."""
        rows = self.select("select_skills", default_graph=[SKILLS_GRAPH])
        return [SkillDescription(node(r, "skill"), text(r, "label"),
                                 local_name(node(r, "capability")), text(r, "executor"))
                for r in rows]
