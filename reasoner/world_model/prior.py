"""Prior knowledge: the ontology, the skill descriptions, and one plant model per plant.

Named graphs:

* the ontology graph (``ONTOLOGY_GRAPH``): ``ontology/core.ttl`` and ``ontology/tomato.ttl``;
* the skills graph (``SKILLS_GRAPH``): the skill descriptions of ``ontology/skills.ttl``;
* one prior graph per plant (``prior_graph(plant)``): its validated plant model, whose relative
  IRIs resolve against the plant's base IRI.

:class:`PriorGraphs` writes each of these once (a graph already there is kept as is) and reads
the model trusses, their spacings, the leaf deck, the stem and the skills from them.
"""

from __future__ import annotations

from pathlib import Path

from pyoxigraph import NamedNode, Quad

from reasoner.errors import InputError
from reasoner.records import LeafDeck, ModelTruss, SkillDescription, Spacing
from reasoner.resources import ontology_dir, plant_model_path
from reasoner.store import Backend, Row
from reasoner.validation import parse_turtle, require_valid_plant
from reasoner.vocabulary import (
    ONTOLOGY_GRAPH,
    SKILLS_GRAPH,
    local_name,
    plant_base,
    plant_iri,
    prior_graph,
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

_PRIOR_PREFIX = prior_graph("").value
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


class PriorGraphs(Session):
    """The ontology, skills and prior graphs: written once, then read.

    The stem row of each plant is cached (a plant's model never changes once loaded); any
    :meth:`insert` forgets it.
    """

    def __init__(self, backend: Backend) -> None:
        super().__init__(backend)
        self._stems: dict[str, Row] = {}

    def _forget(self) -> None:
        self._stems.clear()
        super()._forget()

    # --- loading ------------------------------------------------------------------------

    def ensure_ontology(self) -> None:
        """Load the ontology and the skill descriptions once (skipped if already there)."""
        if not self.has_graph(ONTOLOGY_GRAPH):
            self._write(ontology_quads())
        if not self.has_graph(SKILLS_GRAPH):
            self._write(skill_quads())

    def load_plant(self, model: str | Path, plant: str | None = None) -> str:
        """Validate a plant model (Turtle + SHACL) and load it as plant ``plant``.

        The model's relative IRIs resolve against the plant's base IRI, so one model file can
        describe many plants. Loading is atomic; a plant that is already loaded is kept as is.

        Returns:
            The plant name (default: the model file's stem).

        Raises:
            InputError: unknown model, Turtle syntax error (file and line).
            ValidationError: SHACL violations (each with node, property and message).
        """
        name, quads = self.plant_quads(model, plant)
        if quads:
            self._write(quads)
        return name

    def plant_quads(self, model: str | Path, plant: str | None = None) -> tuple[str, list[Quad]]:
        """Validate a plant model and return its name and quads (none if already loaded)."""
        path = plant_model_path(model)
        name = plant or path.stem
        if not name or any(c in name for c in "/#<> \"{}|\\^`"):
            raise InputError(f"plant name {name!r} is not usable in an IRI")
        graph = prior_graph(name)
        if self.has_graph(graph):
            return name, []
        return name, in_graph(require_valid_plant(path, plant_base(name)), graph)

    def plants(self) -> list[str]:
        """The names of the plants whose prior knowledge is loaded."""
        return [g.value[len(_PRIOR_PREFIX):] for g in self.graphs()
                if g.value.startswith(_PRIOR_PREFIX)]

    def require_plant(self, plant: str) -> None:
        """Raise InputError naming the loaded plants if ``plant`` is not one of them."""
        if not self.has_graph(prior_graph(plant)):
            known = ", ".join(self.plants()) or "none"
            raise InputError(f"unknown plant {plant!r} (loaded plants: {known})")

    # --- reading the plant model ----------------------------------------------------------

    def _plant_select(self, query: str, plant: str) -> list[Row]:
        return self.select(query, {"plant": plant_iri(plant)}, default_graph=[prior_graph(plant)])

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
