"""Read-only views of a task for pictures and pages: the plant model as a graph, refutations with
the regions that made them, the decisions in order, and the camera frames an episode saved.

The world model's other parts read what the reasoning needs; these read what a person looks at
(``hypograph graph``, ``hypograph report --html``), with the same rule: every read is a shipped
query (``select_model_objects``, ``select_model_connections``, ``select_refutations``,
``select_decisions``, ``select_frame_files``), run here and nowhere else. The one write is
:func:`frame_file_quads`: the files a run saved its frames to, added to each execution's graph.

Example:
    >>> from reasoner.world_model import WorldModel
    >>> wm = WorldModel()
    >>> objects, connections = plant_model(wm, wm.load_plant("three_truss"))
    >>> sorted({o.kind for o in objects})
    ['Frame', 'LeafDeck', 'Plant', 'Stem', 'Truss']
    >>> [c.values for c in connections if c.iri.value.endswith("truss1OnStem")]
    [{'zMin': 0.3, 'zMax': 0.45, 'radialMin': 0.04, 'radialMax': 0.12}]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pyoxigraph import Literal, NamedNode, Quad

from reasoner.vocabulary import HG, HYPOTHESIS_INDEX_GRAPH, localisation_graph
from reasoner.world_model.terms import integer, node, optional_int, optional_node, real, text

if TYPE_CHECKING:
    from reasoner.world_model import WorldModel

_VALUES = ("x", "y", "z", "zMin", "zMax", "radialMin", "radialMax")


@dataclass(frozen=True)
class ModelObject:
    """A node of a plant model: its class's local name (``Truss``, ``Frame``…), a truss's rank,
    and the frame a plant has (``hg:hasFrame``)."""

    iri: NamedNode
    kind: str
    rank: int | None = None
    frame: NamedNode | None = None


@dataclass(frozen=True)
class Connection:
    """A geometric connection: it places ``target`` from ``source``, expressed in ``frame``, by
    ``values`` (``x``…, ``zMin``/``zMax``, ``radialMin``/``radialMax``, metres)."""

    iri: NamedNode
    source: NamedNode
    target: NamedNode
    frame: NamedNode
    values: dict[str, float]


@dataclass(frozen=True)
class RefutationView:
    """A refutation: ``region`` (plant-frame heights ``z_min``..``z_max``), seen empty by
    ``execution`` where ``hypothesis`` predicted ``truss``."""

    hypothesis: NamedNode
    truss: NamedNode
    region: NamedNode
    execution: NamedNode
    z_min: float
    z_max: float


@dataclass(frozen=True)
class DecisionView:
    """One decision of the query machine as recorded: the rules it ran, the atoms they derived,
    the queries it read, the task status it left, when it ended."""

    iri: NamedNode
    sequence: int
    status: str
    ended: str
    rule_files: tuple[str, ...]
    atoms: tuple[str, ...]
    queries: tuple[str, ...]


def plant_model(wm: WorldModel, plant: str) -> tuple[list[ModelObject], list[Connection]]:
    """The objects, frames and connections of ``plant``'s model and its current pose (of the
    poses its localisation recorded)."""
    graphs = [wm.prior_graph(plant), localisation_graph(plant)]
    objects: dict[str, ModelObject] = {}
    for r in wm.select("select_model_objects", default_graph=graphs):
        iri = node(r, "object")
        objects.setdefault(iri.value, ModelObject(iri, text(r, "kind"), optional_int(r, "rank"),
                                                  optional_node(r, "frame")))
    pose = wm.plant_pose(plant)
    rows = [*wm.select("select_model_connections", default_graph=graphs[:1]),
            *([pose] if pose is not None else [])]
    connections = [
        Connection(node(r, "connection"), node(r, "source"), node(r, "target"), node(r, "frame"),
                   {k: real(r, k) for k in _VALUES if k in r})
        for r in rows]
    return list(objects.values()), connections


def refutations(wm: WorldModel, task: NamedNode) -> list[RefutationView]:
    """Every refutation of ``task``'s hypotheses, with the region that made it."""
    graphs = wm.task_graphs(task)
    if not graphs:
        return []
    rows = wm.select("select_refutations", {"task": task},
                     default_graph=[HYPOTHESIS_INDEX_GRAPH], named_graphs=graphs)
    return [RefutationView(node(r, "hypothesis"), node(r, "truss"), node(r, "region"),
                           node(r, "execution"), real(r, "zMin"), real(r, "zMax"))
            for r in rows]


def decisions(wm: WorldModel, task: NamedNode) -> list[DecisionView]:
    """The decisions of ``task`` in the order they were taken."""
    found: dict[str, tuple[int, str, str, dict[str, list[str]]]] = {}
    for r in wm.select("select_decisions", {"task": task}, default_graph=[HYPOTHESIS_INDEX_GRAPH]):
        iri = node(r, "decision").value
        entry = found.setdefault(iri, (integer(r, "sequence"), text(r, "status"),
                                       text(r, "ended") if "ended" in r else "",
                                       {"rule": [], "atom": [], "query": []}))
        kind = text(r, "kind")
        if kind in entry[3]:
            entry[3][kind].append(text(r, "value"))
    return [DecisionView(NamedNode(iri), n, status, ended, tuple(parts["rule"]),
                         tuple(parts["atom"]), tuple(parts["query"]))
            for iri, (n, status, ended, parts) in sorted(found.items(), key=lambda kv: kv[1][0])]


def frame_file_quads(execution: NamedNode, files: Sequence[str]) -> list[Quad]:
    """The quads that record, in ``execution``'s own graph, the files its frames were saved to."""
    return [Quad(execution, HG.imageFile, Literal(f), execution) for f in files]


def frame_files(wm: WorldModel, task: NamedNode) -> list[tuple[NamedNode, str]]:
    """The saved frames of ``task``: (execution, file), in the order of the executions."""
    graphs = wm.task_graphs(task)
    if not graphs:
        return []
    rows = wm.select("select_frame_files", {"task": task}, named_graphs=graphs)
    return [(node(r, "execution"), text(r, "file")) for r in rows]
