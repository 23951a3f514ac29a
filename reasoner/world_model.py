"""The world model: prior knowledge, measurements and hypotheses in named graphs.

One :class:`WorldModel` hides whether the store is in memory, on disk, or a remote SPARQL 1.1
endpoint; the same ``.rq`` queries (in ``reasoner/queries/``) run on all three. Writes are
append-only with fresh IRIs (Oxigraph does not detect write-write conflicts): a detection, a
hypothesis, a refutation or a conclusion is a new node, and states are derived by queries.
Deletion happens only in :meth:`WorldModel.conclude`, which prunes the alternatives.

Example:
    >>> wm = WorldModel()
    >>> plant = wm.load_plant("three_truss")
    >>> [t.name for t in wm.trusses(plant)]
    ['truss1', 'truss2', 'truss3']
"""

from __future__ import annotations

import datetime as dt
import math
import uuid
from collections.abc import Mapping, Sequence
from functools import cache
from pathlib import Path
from types import TracebackType

import numpy as np
import pyoxigraph as ox
from pyoxigraph import Literal, NamedNode, Quad

from reasoner.errors import InputError, MeasurementError, QueryError, StoreError
from reasoner.geometry import FrameGraph, Position, connection_from_row, yaw_quaternion
from reasoner.records import (
    XYZ,
    Detection,
    ExecutionInfo,
    ExecutionRecord,
    HypothesisInfo,
    HypothesisRecord,
    HypothesisState,
    LeafDeck,
    LookedRegion,
    ModelTruss,
    SkillDescription,
    Spacing,
)
from reasoner.resources import ontology_dir, plant_model_path, queries_dir
from reasoner.store import Backend, LocalStore, RemoteStore, Row, Term
from reasoner.validation import parse_turtle, require_valid_plant
from reasoner.vocabulary import (
    CAMERA,
    GROUND_TRUTH_GRAPH,
    HG,
    HYPOTHESIS_INDEX_GRAPH,
    ONTOLOGY_GRAPH,
    PROV,
    RDF_TYPE,
    RDFS_LABEL,
    ROBOT_FRAME,
    RUN_BASE,
    SKILLS_GRAPH,
    SOSA,
    TOM,
    local_name,
    localisation_graph,
    plant_base,
    plant_iri,
    prior_graph,
)

_PRIOR_PREFIX = prior_graph("").value


@cache
def query_text(name: str) -> str:
    """The text of query ``name`` (``select_trusses`` or ``select_trusses.rq``)."""
    path = queries_dir() / (name if name.endswith(".rq") else f"{name}.rq")
    if not path.is_file():
        raise QueryError(f"no query {path.name!r} in {queries_dir()}")
    return path.read_text()


def _float(row: Row, key: str) -> float | None:
    value = row.get(key)
    return None if value is None else float(value.value)  # type: ignore[union-attr]


def _int(row: Row, key: str) -> int | None:
    value = _float(row, key)
    return None if value is None else int(value)


def _req_float(row: Row, key: str) -> float:
    value = _float(row, key)
    if value is None:
        raise QueryError(f"query result lacks ?{key}")
    return value


def _node(row: Row, key: str) -> NamedNode:
    value = row.get(key)
    if not isinstance(value, NamedNode):
        raise QueryError(f"query result lacks the IRI ?{key}")
    return value


def _now() -> Literal:
    return Literal(dt.datetime.now(dt.UTC).isoformat(), datatype=NamedNode(
        "http://www.w3.org/2001/XMLSchema#dateTime"))


class WorldModel:
    """A named-graph world model over pyoxigraph or a SPARQL endpoint.

    Args:
        path: folder of an on-disk store (created if missing); None keeps it in memory.
        endpoint: URL of a SPARQL 1.1 endpoint instead of an embedded store.
        max_extent: measurements farther than this from the robot base (m) are rejected.
    """

    def __init__(
        self,
        *,
        path: str | Path | None = None,
        endpoint: str | None = None,
        max_extent: float = 10.0,
        load_ontology: bool = True,
    ) -> None:
        if path is not None and endpoint is not None:
            raise InputError("give either a store path or an endpoint, not both")
        self.backend: Backend = RemoteStore(endpoint) if endpoint else LocalStore(path)
        self.max_extent = max_extent
        self._counters: dict[tuple[str, str], int] = {}
        # chains of connections change only when a plant is loaded or posed, which this world
        # model does itself (one writer per plant), so they are cached until then
        self._chains: dict[tuple[str, str], FrameGraph] = {}
        self._stems: dict[str, Row] = {}
        if load_ontology:
            self.ensure_ontology()

    def __enter__(self) -> WorldModel:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Flush and release the store."""
        self.backend.close()

    # --- generic queries ----------------------------------------------------------------

    def select(
        self,
        query: str,
        substitutions: Mapping[str, Term] | None = None,
        *,
        default_graph: Sequence[NamedNode] | None = None,
        named_graphs: Sequence[NamedNode] | None = None,
    ) -> list[Row]:
        """Run a SELECT query given by name (a shipped ``.rq``) or as text; return its rows."""
        text = query_text(query) if query.startswith("select_") and "\n" not in query else query
        return self.backend.select(
            text, substitutions=substitutions, default_graph=default_graph,
            named_graphs=named_graphs,
        )[1]

    def graphs(self) -> list[NamedNode]:
        """The named graphs in the store."""
        return self.backend.graphs()

    def has_graph(self, graph: NamedNode) -> bool:
        """Whether ``graph`` holds any quad."""
        return self.backend.ask(
            "ASK WHERE { GRAPH ?g { ?s ?p ?o } }", substitutions={"g": graph}
        )

    def dump(self, fmt: ox.RdfFormat = ox.RdfFormat.TRIG) -> bytes:
        """The whole dataset with its named graphs (TriG or N-Quads)."""
        return self.backend.dump(fmt)

    # --- loading ------------------------------------------------------------------------

    def ensure_ontology(self) -> None:
        """Load the ontology and the skill descriptions once (skipped if already there)."""
        if not self.has_graph(ONTOLOGY_GRAPH):
            quads = []
            for name in ("core.ttl", "tomato.ttl"):
                quads += [Quad(q.subject, q.predicate, q.object, ONTOLOGY_GRAPH)
                          for q in parse_turtle(ontology_dir() / name)]
            self.backend.insert(quads)
        if not self.has_graph(SKILLS_GRAPH):
            skills = parse_turtle(ontology_dir() / "skills.ttl")
            self.backend.insert([Quad(q.subject, q.predicate, q.object, SKILLS_GRAPH)
                                 for q in skills])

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
            self.backend.insert(quads)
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
        quads = require_valid_plant(path, plant_base(name))
        return name, [Quad(q.subject, q.predicate, q.object, graph) for q in quads]

    def insert(self, quads: Sequence[Quad]) -> None:
        """Write quads in one transaction (used to load several files all or nothing)."""
        self.backend.insert(quads)
        self._chains.clear()
        self._stems.clear()

    def dataset_quads(self, path: Path) -> list[Quad]:
        """Parse a TriG or N-Quads file (e.g. a dump) into quads, or raise naming the file."""
        formats = {".trig": ox.RdfFormat.TRIG, ".nq": ox.RdfFormat.N_QUADS}
        if path.suffix not in formats:
            raise InputError(f"{path}: expected a .ttl plant model, .trig or .nq file")
        try:
            quads = list(ox.parse(path=str(path), format=formats[path.suffix]))
        except SyntaxError as error:
            raise InputError(f"{path}: syntax error: {error}") from None
        except OSError as error:
            raise InputError(f"{path}: cannot read: {error}") from None
        return quads

    def plants(self) -> list[str]:
        """The names of the plants whose prior knowledge is loaded."""
        return [g.value[len(_PRIOR_PREFIX):] for g in self.graphs()
                if g.value.startswith(_PRIOR_PREFIX)]

    def require_plant(self, plant: str) -> None:
        """Raise InputError naming the loaded plants if ``plant`` is not one of them."""
        if not self.has_graph(prior_graph(plant)):
            known = ", ".join(self.plants()) or "none"
            raise InputError(f"unknown plant {plant!r} (loaded plants: {known})")

    def set_plant_pose(self, plant: str, position: Sequence[float], yaw: float = 0.0) -> None:
        """Record where the plant frame is in the robot base frame (from localisation).

        The localisation graph holds only the latest pose: it is replaced, by its one owner.
        """
        values = [float(v) for v in position] + [0.0] * (3 - len(position))
        if not all(math.isfinite(v) for v in [*values, yaw]):
            raise MeasurementError(f"plant pose {values}, yaw {yaw} is not finite")
        frame = self._frame(plant)
        graph = localisation_graph(plant)
        node = NamedNode(plant_base(plant) + "poseInRobotFrame")
        qx, qy, qz, qw = yaw_quaternion(yaw)
        triples: list[tuple[NamedNode, NamedNode | Literal]] = [
            (RDF_TYPE, HG.GeometricConnection), (HG.source, ROBOT_FRAME), (HG.target, frame),
            (HG.expressedIn, ROBOT_FRAME), (HG.x, Literal(values[0])), (HG.y, Literal(values[1])),
            (HG.z, Literal(values[2])), (HG.qx, Literal(qx)), (HG.qy, Literal(qy)),
            (HG.qz, Literal(qz)), (HG.qw, Literal(qw)),
        ]
        quads = [Quad(node, p, o, graph) for p, o in triples]
        quads.append(Quad(ROBOT_FRAME, RDF_TYPE, HG.Frame, graph))
        quads.append(Quad(ROBOT_FRAME, RDFS_LABEL, Literal("robot base frame"), graph))
        self.backend.drop_graph(graph)
        self.backend.insert(quads)
        self._chains = {k: v for k, v in self._chains.items() if k[0] != plant}

    # --- prior knowledge ----------------------------------------------------------------

    def trusses(self, plant: str) -> list[ModelTruss]:
        """The model trusses of ``plant``, lowest first."""
        rows = self.select("select_trusses", {"plant": plant_iri(plant)},
                           default_graph=[prior_graph(plant)])
        return [
            ModelTruss(
                iri=_node(r, "truss"), name=local_name(_node(r, "truss")),
                rank=int(r["rank"].value),  # type: ignore[union-attr]
                z_min=_req_float(r, "zMin"), z_max=_req_float(r, "zMax"),
                radial_min=_float(r, "radialMin"), radial_max=_float(r, "radialMax"),
                tomatoes_min=_int(r, "tomatoesMin"), tomatoes_max=_int(r, "tomatoesMax"),
            )
            for r in rows
        ]

    def spacings(self, plant: str) -> list[Spacing]:
        """The relative vertical connections between neighbouring trusses of ``plant``."""
        rows = self.select("select_spacings", {"plant": plant_iri(plant)},
                           default_graph=[prior_graph(plant)])
        return [Spacing(_node(r, "lower"), _node(r, "upper"), _req_float(r, "zMin"),
                        _req_float(r, "zMax")) for r in rows]

    def required_trusses(self, plant: str) -> list[NamedNode]:
        """The trusses the task must localise: those that can hang below the leaf-removal level."""
        rows = self.select("select_required_trusses", {"plant": plant_iri(plant)},
                           default_graph=[prior_graph(plant)])
        return [_node(r, "truss") for r in rows]

    def leaf_deck(self, plant: str) -> LeafDeck:
        """The leaf-removal level of ``plant``."""
        rows = self.select("select_leaf_deck", {"plant": plant_iri(plant)},
                           default_graph=[prior_graph(plant)])
        if not rows:
            raise InputError(f"plant {plant!r} has no leaf deck")
        return LeafDeck(_node(rows[0], "deck"), _req_float(rows[0], "zMin"),
                        _req_float(rows[0], "zMax"))

    def _stem_row(self, plant: str) -> Row:
        if plant in self._stems:
            return self._stems[plant]
        rows = self.select("select_stem", {"plant": plant_iri(plant)},
                           default_graph=[prior_graph(plant)])
        if not rows:
            self.require_plant(plant)
            raise InputError(f"plant {plant!r} has no stem or no frame")
        self._stems[plant] = rows[0]
        return rows[0]

    def stem(self, plant: str) -> NamedNode:
        """The stem of ``plant``."""
        return _node(self._stem_row(plant), "stem")

    def _frame(self, plant: str) -> NamedNode:
        return _node(self._stem_row(plant), "frame")

    def frame_graph(self, plant: str, obj: NamedNode) -> FrameGraph:
        """The connections that place ``obj`` (found by a property-path query), as a graph."""
        key = (plant, obj.value)
        if key not in self._chains:
            self._chains[key] = self._query_frame_graph(plant, obj)
        return self._chains[key]

    def _query_frame_graph(self, plant: str, obj: NamedNode) -> FrameGraph:
        rows = self.select("select_connection_chain", {"object": obj},
                           default_graph=[prior_graph(plant), localisation_graph(plant)])
        plain = [{k: (v.value if not isinstance(v, ox.Triple) else str(v)) for k, v in r.items()}
                 for r in rows]
        return FrameGraph([connection_from_row(r) for r in plain])

    def position(self, plant: str, obj: NamedNode, frame: NamedNode = ROBOT_FRAME) -> Position:
        """Where ``obj`` of ``plant`` is predicted to be in ``frame``, from the prior chain."""
        return self.frame_graph(plant, obj).position(obj.value, frame.value)

    def to_plant_frame(self, plant: str, point: Sequence[float]) -> XYZ:
        """A robot-frame point expressed in the plant frame (origin at the stem base)."""
        return self.to_plant_frame_many(plant, [point])[0]

    def to_plant_frame_many(self, plant: str, points: Sequence[Sequence[float]]) -> list[XYZ]:
        """Robot-frame points expressed in the plant frame, with one chain query for all."""
        frame = self._frame(plant)
        graph = self.frame_graph(plant, frame)
        out = []
        for point in points:
            p = graph.inverse_transform(point, frame.value, ROBOT_FRAME.value)
            out.append((float(p[0]), float(p[1]), float(p[2])))
        return out

    def stem_point(self, plant: str, height: float) -> XYZ:
        """The robot-frame point on the stem axis ``height`` above the stem base."""
        stem, frame = self.stem(plant), self._frame(plant)
        graph = self.frame_graph(plant, stem)
        origin = graph.pose(stem.value, ROBOT_FRAME.value)[1]
        axes = graph.pose(frame.value, ROBOT_FRAME.value)[0]
        p = origin + axes @ [0.0, 0.0, float(height)]
        return float(p[0]), float(p[1]), float(p[2])

    def stem_coordinates(self, plant: str, points: Sequence[Sequence[float]]
                         ) -> list[tuple[float, float]]:
        """Robot-frame points as (height above the stem base, distance from the stem axis)."""
        stem, frame = self.stem(plant), self._frame(plant)
        graph = self.frame_graph(plant, stem)
        rotation, origin = graph.pose(frame.value, ROBOT_FRAME.value)
        base = rotation.T @ (graph.pose(stem.value, ROBOT_FRAME.value)[1] - origin)
        out = []
        for point in points:
            local = graph.inverse_transform(point, frame.value, ROBOT_FRAME.value) - base
            out.append((float(local[2]), float(math.hypot(local[0], local[1]))))
        return out

    def to_robot_frame(self, plant: str, point: Sequence[float]) -> XYZ:
        """A plant-frame point expressed in the robot base frame."""
        frame = self._frame(plant)
        p = self.frame_graph(plant, frame).transform(point, frame.value, ROBOT_FRAME.value)
        return float(p[0]), float(p[1]), float(p[2])

    def skills(self) -> list[SkillDescription]:
        """The skills described in the world model."""
        rows = self.select("select_skills", default_graph=[SKILLS_GRAPH])
        return [SkillDescription(_node(r, "skill"), r["label"].value,  # type: ignore[union-attr]
                                 local_name(_node(r, "capability")),
                                 r["executor"].value) for r in rows]  # type: ignore[union-attr]

    # --- tasks and measurements -----------------------------------------------------------

    def _mint(self, task: NamedNode, kind: str) -> tuple[NamedNode, int]:
        key = (task.value, kind)
        self._counters[key] = self._counters.get(key, 0) + 1
        n = self._counters[key]
        return NamedNode(f"{task.value}/{kind}/{n}"), n

    def start_task(self, plant: str, description: str = "") -> NamedNode:
        """Start a task (episode) about ``plant``: a fresh IRI in the hypothesis index graph."""
        self.require_plant(plant)
        task = NamedNode(f"{RUN_BASE}{uuid.uuid4().hex[:16]}")
        g = HYPOTHESIS_INDEX_GRAPH
        quads = [
            Quad(task, RDF_TYPE, HG.Task, g), Quad(task, HG.concerns, plant_iri(plant), g),
            Quad(task, PROV.startedAtTime, _now(), g),
        ]
        if description:
            quads.append(Quad(task, RDFS_LABEL, Literal(description), g))
        self.backend.insert(quads)
        return task

    def _check_point(self, what: str, point: Sequence[float]) -> None:
        if len(point) != 3 or not all(math.isfinite(float(v)) for v in point):
            raise MeasurementError(f"{what} {tuple(point)} is not a finite 3-D point")
        if math.dist(point, (0.0, 0.0, 0.0)) > self.max_extent:
            raise MeasurementError(
                f"{what} {tuple(round(float(v), 3) for v in point)} lies more than "
                f"{self.max_extent} m from the robot base: outside the robot frame's extent"
            )

    def write_execution(
        self, task: NamedNode, record: ExecutionRecord
    ) -> tuple[NamedNode, list[NamedNode]]:
        """Write one skill execution as its own measurement graph (SOSA + PROV).

        Every measurement is checked first; on a bad one nothing is written.

        Returns:
            The execution IRI and the IRIs of its truss detections, in order.

        Raises:
            MeasurementError: a non-finite or out-of-frame detection or viewpoint.
        """
        for d in record.detections:
            self._check_point("detection", d.position)
            if not (math.isfinite(d.spread) and d.spread >= 0):
                raise MeasurementError(f"detection spread {d.spread} is not a non-negative number")
        for v in record.viewpoints:
            self._check_point("viewpoint", v.position)
        if record.looked is not None and not all(math.isfinite(z) for z in record.looked):
            raise MeasurementError(f"looked region {record.looked} is not finite")
        execution, n = self._mint(task, "execution")
        g = execution
        q: list[Quad] = [
            Quad(execution, RDF_TYPE, HG.SkillExecution, g),
            Quad(execution, HG.partOfTask, task, g),
            Quad(execution, HG.executes, record.skill, g),
            Quad(execution, HG.sequence, Literal(n), g),
            Quad(execution, PROV.endedAtTime, _now(), g),
        ]
        q += [Quad(execution, HG.event, Literal(e), g) for e in dict.fromkeys(record.events)]
        q += [Quad(execution, HG.parameter, Literal(f"{k}={v}"), g)
              for k, v in sorted(record.parameters.items())]
        if record.hypothesis is not None:
            q.append(Quad(execution, HG.forHypothesis, record.hypothesis, g))
        if record.target is not None:
            q.append(Quad(execution, HG.forObject, record.target, g))
        for i, v in enumerate(record.viewpoints):
            vp = NamedNode(f"{execution.value}/viewpoint/{i}")
            q += [
                Quad(execution, HG.hasViewpoint, vp, g), Quad(vp, RDF_TYPE, HG.Viewpoint, g),
                Quad(vp, HG.sequence, Literal(i), g), Quad(vp, HG.reached, Literal(v.reached), g),
                Quad(vp, HG.x, Literal(float(v.position[0])), g),
                Quad(vp, HG.y, Literal(float(v.position[1])), g),
                Quad(vp, HG.z, Literal(float(v.position[2])), g),
            ]
        if record.looked is not None:
            region = NamedNode(f"{execution.value}/region")
            q += [
                Quad(execution, HG.lookedAt, region, g), Quad(region, RDF_TYPE, HG.LookedRegion, g),
                Quad(region, HG.zMin, Literal(float(record.looked[0])), g),
                Quad(region, HG.zMax, Literal(float(record.looked[1])), g),
                Quad(region, HG.foundEmpty, Literal(bool(record.found_empty)), g),
            ]
        detections = []
        for d in record.detections:
            det, k = self._mint(task, "detection")
            result = NamedNode(det.value + "/result")
            detections.append(det)
            q += [
                Quad(det, RDF_TYPE, HG.TrussDetection, g), Quad(det, RDF_TYPE, SOSA.Observation, g),
                Quad(det, PROV.wasGeneratedBy, execution, g), Quad(det, HG.sequence, Literal(k), g),
                Quad(det, SOSA.madeBySensor, CAMERA, g),
                Quad(det, SOSA.hasFeatureOfInterest, TOM.Truss, g),
                Quad(det, SOSA.hasResult, result, g), Quad(det, SOSA.phenomenonTime, _now(), g),
                Quad(det, HG.tomatoCount, Literal(int(d.tomatoes)), g),
                Quad(result, RDF_TYPE, HG.GeometricConnection, g),
                Quad(result, HG.source, ROBOT_FRAME, g), Quad(result, HG.target, det, g),
                Quad(result, HG.expressedIn, ROBOT_FRAME, g),
                Quad(result, HG.x, Literal(float(d.position[0])), g),
                Quad(result, HG.y, Literal(float(d.position[1])), g),
                Quad(result, HG.z, Literal(float(d.position[2])), g),
                Quad(result, HG.spread, Literal(float(d.spread)), g),
            ]
            if d.reobserves is not None:
                q.append(Quad(det, HG.reobserves, d.reobserves, g))
        self.backend.insert(q)
        return execution, detections

    def task_graphs(self, task: NamedNode) -> list[NamedNode]:
        """The measurement graphs of ``task``, which the other task queries are scoped to."""
        return [_node(r, "execution") for r in self.select("select_task_graphs", {"task": task})]

    def _task_select(self, query: str, task: NamedNode,
                     graphs: Sequence[NamedNode] | None = None) -> list[Row]:
        graphs = self.task_graphs(task) if graphs is None else graphs
        if not graphs:
            return []
        return self.select(query, {"task": task}, named_graphs=graphs)

    def detections(self, task: NamedNode, *, reobservations: bool = False) -> list[Detection]:
        """The truss detections of ``task``, in the order they were made.

        Args:
            reobservations: also return detections that re-observe an earlier one.
        """
        rows = self._task_select("select_detections", task)
        if reobservations:
            rows += self._task_select("select_reobservations", task)
            rows.sort(key=lambda r: int(r["sequence"].value))  # type: ignore[union-attr]
        return [
            Detection(
                iri=_node(r, "detection"), execution=_node(r, "execution"),
                sequence=int(r["sequence"].value),  # type: ignore[union-attr]
                position=(_req_float(r, "x"), _req_float(r, "y"), _req_float(r, "z")),
                spread=_float(r, "spread") or 0.0,
                tomatoes=int(_float(r, "tomatoes") or 0),
            )
            for r in rows
        ]

    def executions(self, task: NamedNode, *, graphs: Sequence[NamedNode] | None = None
                   ) -> list[ExecutionInfo]:
        """The skill executions of ``task``, in order (``graphs``: its task graphs, if known)."""
        rows = self._task_select("select_executions", task, graphs)
        out = []
        for r in rows:
            events = r.get("events")
            hyp, target = r.get("hypothesis"), r.get("truss")
            out.append(ExecutionInfo(
                iri=_node(r, "execution"),
                sequence=int(r["sequence"].value),  # type: ignore[union-attr]
                skill=_node(r, "skill"),
                events=tuple(events.value.split()) if events is not None else (),  # type: ignore[union-attr]
                viewpoints=int(r["viewpoints"].value),  # type: ignore[union-attr]
                reached=int(r["reached"].value),  # type: ignore[union-attr]
                hypothesis=hyp if isinstance(hyp, NamedNode) else None,
                target=target if isinstance(target, NamedNode) else None,
            ))
        return out

    def executed_skills(self, task: NamedNode, *, graphs: Sequence[NamedNode] | None = None
                        ) -> list[NamedNode]:
        """The skills ``task`` has run."""
        return [_node(r, "skill") for r in self._task_select("select_executed_skills", task, graphs)]

    def looked_regions(self, task: NamedNode, *, graphs: Sequence[NamedNode] | None = None
                       ) -> list[LookedRegion]:
        """The regions targeted looks of ``task`` covered (plant frame heights)."""
        rows = self._task_select("select_looked_regions", task, graphs)
        return [LookedRegion(_node(r, "region"), _node(r, "execution"), _req_float(r, "zMin"),
                             _req_float(r, "zMax"),
                             r["empty"].value == "true")  # type: ignore[union-attr]
                for r in rows]

    # --- hypotheses -----------------------------------------------------------------------

    def write_family(
        self,
        task: NamedNode,
        hypotheses: Sequence[HypothesisRecord],
        *,
        derived_from: Sequence[NamedNode],
        revises: NamedNode | None = None,
        decision: NamedNode | None = None,
    ) -> tuple[NamedNode, list[NamedNode]]:
        """Write one hypothesis family: an index entry each, and one named graph per hypothesis.

        Returns:
            The family IRI and the hypothesis IRIs (also the names of their graphs), in order.
        """
        family, fn = self._mint(task, "family")
        idx = HYPOTHESIS_INDEX_GRAPH
        q = [
            Quad(family, RDF_TYPE, HG.HypothesisFamily, idx), Quad(family, HG.partOfTask, task, idx),
            Quad(family, HG.sequence, Literal(fn), idx),
            Quad(family, PROV.wasGeneratedBy, decision or task, idx),
        ]
        q += [Quad(family, PROV.wasDerivedFrom, d, idx) for d in derived_from]
        if revises is not None:
            q.append(Quad(family, PROV.wasRevisionOf, revises, idx))
        iris = []
        for i, h in enumerate(hypotheses, 1):
            hyp = NamedNode(f"{family.value}/hypothesis/{i}")
            iris.append(hyp)
            q += [
                Quad(hyp, RDF_TYPE, HG.Hypothesis, hyp),  # names its own graph's subject
                Quad(hyp, RDF_TYPE, HG.Hypothesis, idx), Quad(hyp, RDF_TYPE, PROV.Entity, idx),
                Quad(hyp, HG.inFamily, family, idx), Quad(hyp, HG.sequence, Literal(i), idx),
            ]
            q += [Quad(hyp, PROV.wasDerivedFrom, d, idx) for d in h.associations]
            for j, (det, obj) in enumerate(sorted(h.associations.items(),
                                                  key=lambda kv: kv[1].value)):
                a = NamedNode(f"{hyp.value}/association/{j}")
                q += [Quad(a, RDF_TYPE, HG.Association, hyp), Quad(a, HG.detection, det, hyp),
                      Quad(a, HG.object, obj, hyp)]
            q += [Quad(d, RDF_TYPE, HG.Outlier, hyp) for d in h.outliers]
            for obj, (lo, hi) in sorted(h.predictions.items(), key=lambda kv: kv[0].value):
                p = NamedNode(f"{hyp.value}/prediction/{local_name(obj)}")
                q += [Quad(p, RDF_TYPE, HG.Prediction, hyp), Quad(p, HG.forObject, obj, hyp),
                      Quad(p, HG.zMin, Literal(float(lo)), hyp),
                      Quad(p, HG.zMax, Literal(float(hi)), hyp)]
        self.backend.insert(q)
        return family, iris

    def hypotheses(self, task: NamedNode) -> list[HypothesisInfo]:
        """Every hypothesis of ``task`` with its family and derived state."""
        rows = self.select("select_hypotheses", {"task": task},
                           default_graph=[HYPOTHESIS_INDEX_GRAPH])
        return [HypothesisInfo(_node(r, "hypothesis"), _node(r, "family"),
                               int(r["familySequence"].value),  # type: ignore[union-attr]
                               int(r["sequence"].value),  # type: ignore[union-attr]
                               r["state"].value)  # type: ignore[union-attr]
                for r in rows]

    def family_state(self, task: NamedNode, plant: str) -> list[HypothesisState]:
        """The hypotheses of ``task``'s current family with their associations, missing trusses
        and predictions: one query on the index, one on the family's own graphs."""
        current = self.select("select_current_family", {"task": task},
                              default_graph=[HYPOTHESIS_INDEX_GRAPH])
        if not current:
            return []
        states = {_node(r, "hypothesis").value: HypothesisState(_node(r, "hypothesis"),
                                                                _node(r, "family"))
                  for r in current}
        graphs = [s.iri for s in states.values()]
        rows = self.select("select_family_state", {"prior": prior_graph(plant),
                                                   "plant": plant_iri(plant)},
                           named_graphs=[*graphs, prior_graph(plant)])
        for r in rows:
            state = states[_node(r, "hypothesis").value]
            if "detection" in r:
                state.associations[_node(r, "detection")] = _node(r, "truss")
            elif "missing" in r:
                lo, hi = _float(r, "zMin"), _float(r, "zMax")
                state.missing[_node(r, "missing")] = None if lo is None or hi is None else (lo, hi)
        return sorted(states.values(), key=lambda s: s.iri.value)

    def associations(self, hypothesis: NamedNode) -> dict[NamedNode, NamedNode]:
        """Which objects are detected according to ``hypothesis``: detection → model object."""
        rows = self.select("select_associations", {"hypothesis": hypothesis})
        return {_node(r, "detection"): _node(r, "object") for r in rows}

    def outliers(self, hypothesis: NamedNode) -> list[NamedNode]:
        """The detections ``hypothesis`` leaves unmatched."""
        return [_node(r, "detection")
                for r in self.select("select_outliers", {"hypothesis": hypothesis})]

    def alternatives(self, hypothesis: NamedNode) -> list[NamedNode]:
        """The other hypotheses of ``hypothesis``'s family."""
        rows = self.select("select_alternatives", {"hypothesis": hypothesis},
                           default_graph=[HYPOTHESIS_INDEX_GRAPH])
        return [_node(r, "alternative") for r in rows]

    def missing_trusses(self, hypothesis: NamedNode, plant: str) -> list[NamedNode]:
        """The model trusses of ``plant`` that ``hypothesis`` associates with no detection."""
        rows = self.select("select_missing_trusses", {
            "hypothesis": hypothesis, "plant": plant_iri(plant), "prior": prior_graph(plant)})
        return [_node(r, "truss") for r in rows]

    def predicted_range(self, hypothesis: NamedNode, truss: NamedNode) -> tuple[float, float] | None:
        """The height range (plant frame) where ``truss`` must be under ``hypothesis``."""
        rows = self.select("select_predicted_position", {"hypothesis": hypothesis, "truss": truss})
        if not rows:
            return None
        return _req_float(rows[0], "zMin"), _req_float(rows[0], "zMax")

    def predicted_position(
        self, hypothesis: NamedNode, truss: NamedNode, plant: str,
    ) -> Position | None:
        """Where should ``truss`` be under ``hypothesis``: on the stem axis, in the robot frame,
        between the heights the rules predicted."""
        predicted = self.predicted_range(hypothesis, truss)
        if predicted is None:
            return None
        lo, hi = (np.asarray(self.stem_point(plant, z)) for z in predicted)
        return Position(ROBOT_FRAME.value, (lo + hi) / 2.0, lo, hi)

    def refute(
        self,
        hypothesis: NamedNode,
        *,
        truss: NamedNode,
        region: NamedNode,
        execution: NamedNode,
        decision: NamedNode | None = None,
    ) -> NamedNode:
        """Record that ``region`` (seen empty by ``execution``) refutes ``hypothesis``."""
        refutation = NamedNode(f"{hypothesis.value}/refutation/{local_name(region.value.rsplit('/region', 1)[0])}")
        idx = HYPOTHESIS_INDEX_GRAPH
        q = [
            Quad(refutation, RDF_TYPE, HG.Refutation, idx),
            Quad(refutation, HG.refutes, hypothesis, idx),
            Quad(refutation, HG.forObject, truss, idx),
            Quad(refutation, HG.evidence, region, idx),
            Quad(refutation, PROV.wasDerivedFrom, execution, idx),
            Quad(hypothesis, PROV.wasInvalidatedBy, execution, idx),
        ]
        if decision is not None:
            q.append(Quad(refutation, PROV.wasGeneratedBy, decision, idx))
        self.backend.insert(q)
        return refutation

    def conclude(
        self, task: NamedNode, hypothesis: NamedNode, *, prune: bool = True,
        decision: NamedNode | None = None,
    ) -> NamedNode:
        """Anchor ``hypothesis`` as the conclusion of ``task``; prune the alternatives' graphs.

        The index keeps every hypothesis (and why it was refuted); only the association graphs
        of the hypotheses that were not confirmed are dropped, by the plant's one owner.
        """
        conclusion = NamedNode(f"{task.value}/conclusion")
        idx = HYPOTHESIS_INDEX_GRAPH
        q = [
            Quad(conclusion, RDF_TYPE, HG.Conclusion, idx),
            Quad(conclusion, HG.partOfTask, task, idx),
            Quad(conclusion, HG.confirms, hypothesis, idx),
            Quad(conclusion, PROV.wasDerivedFrom, hypothesis, idx),
            Quad(task, PROV.endedAtTime, _now(), idx),
        ]
        if decision is not None:
            q.append(Quad(conclusion, PROV.wasGeneratedBy, decision, idx))
        for j, (det, obj) in enumerate(sorted(self.associations(hypothesis).items(),
                                              key=lambda kv: kv[1].value)):
            anchor = NamedNode(f"{conclusion.value}/anchor/{j}")
            q += [Quad(conclusion, HG.anchoredAt, anchor, idx),
                  Quad(anchor, RDF_TYPE, HG.Association, idx),
                  Quad(anchor, HG.object, obj, idx), Quad(anchor, HG.detection, det, idx)]
        self.backend.insert(q)
        if prune:
            for info in self.hypotheses(task):
                if info.iri != hypothesis:
                    self.backend.drop_graph(info.iri)
        return conclusion

    def conclusion(self, task: NamedNode) -> tuple[NamedNode, dict[NamedNode, NamedNode]] | None:
        """The confirmed hypothesis of ``task`` and truss → anchoring detection, if concluded."""
        rows = self.select("select_conclusion", {"task": task},
                           default_graph=[HYPOTHESIS_INDEX_GRAPH])
        if not rows:
            return None
        anchors = {_node(r, "truss"): _node(r, "detection") for r in rows if "truss" in r}
        return _node(rows[0], "hypothesis"), anchors

    def write_decision(
        self,
        task: NamedNode,
        *,
        rule_files: Sequence[str],
        atoms: Sequence[str],
        queries: Sequence[str],
        status: str,
        informed_by: Sequence[NamedNode] = (),
    ) -> NamedNode:
        """Record one decision of the query machine: rules run, atoms derived, queries used."""
        decision, n = self._mint(task, "decision")
        idx = HYPOTHESIS_INDEX_GRAPH
        q = [
            Quad(decision, RDF_TYPE, HG.Decision, idx), Quad(decision, HG.partOfTask, task, idx),
            Quad(decision, HG.sequence, Literal(n), idx), Quad(decision, HG.status, Literal(status), idx),
            Quad(decision, PROV.endedAtTime, _now(), idx),
        ]
        q += [Quad(decision, HG.ruleFile, Literal(f), idx) for f in rule_files]
        q += [Quad(decision, HG.derivedAtom, Literal(a), idx) for a in atoms]
        q += [Quad(decision, HG.query, Literal(name), idx) for name in queries]
        q += [Quad(decision, PROV.wasInformedBy, e, idx) for e in informed_by]
        self.backend.insert(q)
        return decision

    def write_ground_truth(
        self, plant: str, trusses: Sequence[tuple[str | None, XYZ]]
    ) -> None:
        """Simulation only: the real truss centres (robot frame), in the ground-truth graph."""
        g = GROUND_TRUTH_GRAPH
        q = []
        for i, (name, xyz) in enumerate(trusses):
            node = NamedNode(f"{plant_base(plant)}groundTruth/{i}")
            q += [Quad(node, RDF_TYPE, HG.GeometricConnection, g),
                  Quad(node, HG.source, ROBOT_FRAME, g), Quad(node, HG.expressedIn, ROBOT_FRAME, g),
                  Quad(node, HG.x, Literal(float(xyz[0])), g),
                  Quad(node, HG.y, Literal(float(xyz[1])), g),
                  Quad(node, HG.z, Literal(float(xyz[2])), g)]
            if name is not None:
                q.append(Quad(node, HG.target, NamedNode(plant_base(plant) + name), g))
        if q:
            self.backend.insert(q)


def open_world_model(
    store: str | Path | None = None, endpoint: str | None = None
) -> WorldModel:
    """Open the world model a CLI user asked for (``--store PATH`` or ``--endpoint URL``)."""
    try:
        return WorldModel(path=store, endpoint=endpoint)
    except StoreError:
        raise
    except OSError as error:
        raise StoreError(f"cannot open store {store or endpoint}: {error}") from None
