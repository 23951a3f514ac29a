"""Measurements: tasks, skill executions, their viewpoints, detections and looked regions.

Named graphs: each skill execution is written as its own measurement graph, named by the
execution's IRI (SOSA observations with PROV provenance); a task (one episode about one plant)
is a node in the hypothesis index graph (``HYPOTHESIS_INDEX_GRAPH``). :class:`Measurements`
writes both, append-only, and reads a task's measurement graphs only (found first by
``select_task_graphs``), so its reads stay fast however many tasks the store holds.

A task has an owner (a ``prov:Agent``: a robot, or by default the user on this host) and the
process that runs it. A run that is killed leaves its task unfinished; the owner's next start of
a task on the same plant ends it with an ``hg:Abandonment`` (when, by whom, which start), so the
task reads as ``abandoned`` instead of ``running`` for ever.
"""

from __future__ import annotations

import getpass
import math
import os
import socket
import urllib.parse
import uuid
from collections.abc import Sequence
from dataclasses import dataclass

from pyoxigraph import Literal, NamedNode, Quad

from reasoner.errors import MeasurementError
from reasoner.records import Detection, ExecutionInfo, ExecutionRecord, LookedRegion, TaskInfo
from reasoner.store import Row
from reasoner.vocabulary import (
    AGENT_BASE,
    CAMERA,
    HG,
    HYPOTHESIS_INDEX_GRAPH,
    PROV,
    RDF_TYPE,
    RDFS_LABEL,
    ROBOT_FRAME,
    RUN_BASE,
    SOSA,
    TOM,
    plant_iri,
)
from reasoner.world_model.prior import PriorGraphs
from reasoner.world_model.terms import (
    flag,
    integer,
    node,
    now,
    optional_float,
    optional_node,
    real,
    text,
)
from skills.types import Vec3


def default_owner() -> NamedNode:
    """The owner of the tasks this process starts unless told otherwise: the user on this host
    (``agent/USER@HOST``), so one user's runs on one host abandon each other's leftovers only."""
    try:
        user = getpass.getuser()
    except (KeyError, OSError):  # no name for the user id (e.g. in a container)
        user = f"uid{os.getuid()}"
    name = urllib.parse.quote(f"{user}@{socket.gethostname()}", safe="@")
    return NamedNode(AGENT_BASE + name)


def this_process() -> str:
    """This process, as ``hg:process`` records it: ``PID@HOST``."""
    return f"{os.getpid()}@{socket.gethostname()}"


def process_alive(process: str) -> bool:
    """Whether ``process`` (``PID@HOST``) is another process, still alive, on this host.

    A process on another host cannot be checked, and counts as gone: its owner, who starts a new
    task, says it is. This process counts as gone too: it starts one task after another.
    """
    pid, _, host = process.partition("@")
    if host != socket.gethostname() or not pid.isdigit() or int(pid) == os.getpid():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, but another user's
        return True
    return True


@dataclass(frozen=True)
class Abandonment:
    """How a task that never finished was ended: when, by which agent, why (if said), and by
    which task's start (None if its own run recorded the failure)."""

    at: str
    by: NamedNode
    reason: str
    ender: NamedNode | None


def task_quads(task: NamedNode, plant: str, description: str, started: Literal, *,
               owner: NamedNode | None = None, process: str | None = None,
               planner: str | None = None) -> list[Quad]:
    """The index entry of a task about ``plant``, started at ``started`` by ``owner`` (an agent)
    in ``process`` (``PID@HOST``), choosing its tests with ``planner``."""
    g = HYPOTHESIS_INDEX_GRAPH
    quads = [
        Quad(task, RDF_TYPE, HG.Task, g), Quad(task, HG.concerns, plant_iri(plant), g),
        Quad(task, PROV.startedAtTime, started, g),
    ]
    if description:
        quads.append(Quad(task, RDFS_LABEL, Literal(description), g))
    if owner is not None:
        quads += [Quad(task, PROV.wasAssociatedWith, owner, g), Quad(owner, RDF_TYPE, PROV.Agent, g)]
    if process is not None:
        quads.append(Quad(task, HG.process, Literal(process), g))
    if planner is not None:
        quads.append(Quad(task, HG.planner, Literal(planner), g))
    return quads


def abandonment_quads(task: NamedNode, abandonment: NamedNode, at: Literal, by: NamedNode, *,
                      ender: NamedNode | None = None, reason: str = "") -> list[Quad]:
    """The end of unfinished ``task``: abandoned at ``at`` by agent ``by`` (new triples only)."""
    g = HYPOTHESIS_INDEX_GRAPH
    quads = [
        Quad(task, PROV.qualifiedEnd, abandonment, g),
        Quad(abandonment, RDF_TYPE, HG.Abandonment, g), Quad(abandonment, RDF_TYPE, PROV.End, g),
        Quad(abandonment, PROV.atTime, at, g), Quad(abandonment, HG.abandonedBy, by, g),
    ]
    if ender is not None:
        quads.append(Quad(abandonment, PROV.hadActivity, ender, g))
    if reason:
        quads.append(Quad(abandonment, HG.reason, Literal(reason), g))
    return quads


def check_point(what: str, point: Sequence[float], max_extent: float) -> None:
    """Raise MeasurementError unless ``point`` is a finite 3-D point within ``max_extent`` (m)
    of the robot base."""
    if len(point) != 3 or not all(math.isfinite(float(v)) for v in point):
        raise MeasurementError(f"{what} {tuple(point)} is not a finite 3-D point")
    if math.dist(point, (0.0, 0.0, 0.0)) > max_extent:
        raise MeasurementError(
            f"{what} {tuple(round(float(v), 3) for v in point)} lies more than "
            f"{max_extent} m from the robot base: outside the robot frame's extent"
        )


def check_execution(record: ExecutionRecord, max_extent: float) -> None:
    """Raise MeasurementError at the first non-finite or out-of-frame value of ``record``."""
    for d in record.detections:
        check_point("detection", d.position, max_extent)
        if not (math.isfinite(d.spread) and d.spread >= 0):
            raise MeasurementError(f"detection spread {d.spread} is not a non-negative number")
    for v in record.viewpoints:
        check_point("viewpoint", v.position, max_extent)
    for band in [record.looked, *record.empty]:
        if band is not None and not (all(math.isfinite(z) for z in band) and band[0] <= band[1]):
            raise MeasurementError(f"looked region {band} is not a finite range")


def execution_quads(
    task: NamedNode,
    execution: NamedNode,
    n: int,
    record: ExecutionRecord,
    ended: Literal,
    *,
    detections: Sequence[tuple[NamedNode, int]] = (),
) -> list[Quad]:
    """The measurement graph of one skill execution, named ``execution`` (``n``-th of ``task``).

    Args:
        detections: the IRI and sequence number of each of ``record.detections``, in order;
            each becomes a ``sosa:Observation`` whose result is a geometric connection from the
            robot base frame.
        ended: when the execution ended (also the detections' sosa:resultTime).
    """
    if len(detections) != len(record.detections):
        raise ValueError(f"{len(record.detections)} detections need as many IRIs, "
                         f"not {len(detections)}")
    g = execution
    q: list[Quad] = [
        Quad(execution, RDF_TYPE, HG.SkillExecution, g),
        Quad(execution, HG.partOfTask, task, g),
        Quad(execution, HG.executes, record.skill, g),
        Quad(execution, HG.sequence, Literal(n), g),
        Quad(execution, PROV.endedAtTime, ended, g),
    ]
    q += [Quad(execution, HG.event, Literal(e), g) for e in dict.fromkeys(record.events)]
    q += [Quad(execution, HG.parameter, Literal(f"{k}={v}"), g)
          for k, v in sorted(record.parameters.items())]
    if record.hypothesis is not None:
        q.append(Quad(execution, HG.forHypothesis, record.hypothesis, g))
    if record.target is not None:
        q.append(Quad(execution, HG.forObject, record.target, g))
    if record.views is not None:
        q.append(Quad(execution, HG.viewpointSet, Literal(record.views), g))
    if record.confirms is not None:
        q.append(Quad(execution, HG.aimedAtDetection, record.confirms, g))
    for i, v in enumerate(record.viewpoints):
        vp = NamedNode(f"{execution.value}/viewpoint/{i}")
        q += [
            Quad(execution, HG.hasViewpoint, vp, g), Quad(vp, RDF_TYPE, HG.Viewpoint, g),
            Quad(vp, HG.sequence, Literal(i), g), Quad(vp, HG.reached, Literal(v.reached), g),
            Quad(vp, HG.x, Literal(float(v.position[0])), g),
            Quad(vp, HG.y, Literal(float(v.position[1])), g),
            Quad(vp, HG.z, Literal(float(v.position[2])), g),
        ]
    # region/0 is where a targeted look was aimed; region/1… what it saw empty of it
    bands = [] if record.looked is None else [(record.looked, False)]
    bands += [(band, True) for band in record.empty]
    for k, ((lo, hi), empty) in enumerate(bands):
        region = NamedNode(f"{execution.value}/region/{k}")
        q += [
            Quad(execution, HG.lookedAt, region, g), Quad(region, RDF_TYPE, HG.LookedRegion, g),
            Quad(region, HG.zMin, Literal(float(lo)), g),
            Quad(region, HG.zMax, Literal(float(hi)), g),
            Quad(region, HG.foundEmpty, Literal(empty), g),
        ]
    for d, (det, k) in zip(record.detections, detections, strict=True):
        result = NamedNode(det.value + "/result")
        q += [
            Quad(det, RDF_TYPE, HG.TrussDetection, g), Quad(det, RDF_TYPE, SOSA.Observation, g),
            Quad(det, PROV.wasGeneratedBy, execution, g), Quad(det, HG.sequence, Literal(k), g),
            Quad(det, SOSA.madeBySensor, CAMERA, g),
            Quad(det, SOSA.hasFeatureOfInterest, TOM.Truss, g),
            Quad(det, SOSA.hasResult, result, g), Quad(det, SOSA.resultTime, ended, g),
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
        if d.supersedes is not None:
            q.append(Quad(det, HG.supersedes, d.supersedes, g))
    return q


def looked_region(r: Row) -> LookedRegion:
    """A region of a targeted look, from a row of ``select_looked_regions``."""
    return LookedRegion(node(r, "region"), node(r, "execution"), real(r, "zMin"), real(r, "zMax"),
                        flag(r, "empty"), text(r, "views") if "views" in r else "",
                        optional_node(r, "confirms"))


class Measurements(PriorGraphs):
    """Tasks in the index graph, and one measurement graph per skill execution.

    Attributes:
        max_extent: measurements farther than this from the robot base (m) are rejected.
    """

    max_extent: float = 10.0

    def start_task(self, plant: str, description: str = "", *,
                   owner: NamedNode | None = None, planner: str | None = None) -> NamedNode:
        """Start a task (episode) about ``plant``: a fresh IRI in the hypothesis index graph.

        The owner's earlier tasks on ``plant`` that never finished, and whose process is gone,
        are abandoned in the same write (see :meth:`unfinished_tasks`).

        Args:
            owner: the agent (robot) that runs the task; :func:`default_owner` if None.
            planner: how the task chooses its tests (``paper`` or ``infogain``), recorded.
        """
        self.require_plant(plant)
        owner = owner or default_owner()
        task = NamedNode(f"{RUN_BASE}{uuid.uuid4().hex[:16]}")
        started = now()
        quads = task_quads(task, plant, description, started, owner=owner,
                           process=this_process(), planner=planner)
        for earlier in self.unfinished_tasks(plant, owner):
            abandonment, _ = self._mint(task, "abandonment")
            quads += abandonment_quads(earlier, abandonment, started, owner, ender=task,
                                       reason="its run stopped before it finished")
        self._write(quads)
        return task

    def unfinished_tasks(self, plant: str, owner: NamedNode) -> list[NamedNode]:
        """The tasks of ``owner`` on ``plant`` that no decision finished and no abandonment
        ended, leaving out those whose process is still alive on this host."""
        rows = self.select("select_unfinished_tasks", {"plant": plant_iri(plant), "owner": owner},
                           default_graph=[HYPOTHESIS_INDEX_GRAPH])
        return [node(r, "task") for r in rows
                if not ("process" in r and process_alive(text(r, "process")))]

    def abandon(self, task: NamedNode, reason: str, *, owner: NamedNode | None = None) -> None:
        """End ``task``, which its run cannot finish (e.g. an error stopped it), as abandoned
        by ``owner`` (:func:`default_owner` if None) now, for ``reason``."""
        abandonment, _ = self._mint(task, "abandonment")
        self._write(abandonment_quads(task, abandonment, now(), owner or default_owner(),
                                      reason=reason))

    def abandonment(self, task: NamedNode) -> Abandonment | None:
        """How ``task`` was abandoned, or None if it was not."""
        rows = self.select("select_abandonment", {"task": task},
                           default_graph=[HYPOTHESIS_INDEX_GRAPH])
        if not rows:
            return None
        r = rows[0]
        return Abandonment(text(r, "at"), node(r, "by"),
                           text(r, "reason") if "reason" in r else "", optional_node(r, "ender"))

    def tasks(self, task: NamedNode | None = None) -> list[TaskInfo]:
        """The tasks in the world model, oldest first (or just ``task``), and how each stands:
        running, done, undetermined, or abandoned (its run stopped before it finished)."""
        rows = self.select("select_tasks", None if task is None else {"task": task},
                           default_graph=[HYPOTHESIS_INDEX_GRAPH])
        names = {plant_iri(name).value: name for name in self.plants()}
        return [TaskInfo(node(r, "task"), names.get(node(r, "plant").value, node(r, "plant").value),
                         text(r, "label") if "label" in r else "", text(r, "started"),
                         text(r, "status"), text(r, "planner") if "planner" in r else "")
                for r in rows]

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
        check_execution(record, self.max_extent)
        execution, n = self._mint(task, "execution")
        detections = [self._mint(task, "detection") for _ in record.detections]
        self._write(execution_quads(task, execution, n, record, now(), detections=detections))
        return execution, [det for det, _ in detections]

    # --- reading a task's measurement graphs -------------------------------------------------

    def task_graphs(self, task: NamedNode) -> list[NamedNode]:
        """The measurement graphs of ``task``, which the other task queries are scoped to."""
        return [node(r, "execution") for r in self.select("select_task_graphs", {"task": task})]

    def _task_select(self, query: str, task: NamedNode,
                     graphs: Sequence[NamedNode] | None = None) -> list[Row]:
        graphs = self.task_graphs(task) if graphs is None else graphs
        if not graphs:
            return []
        return self.select(query, {"task": task}, named_graphs=graphs)

    def detected(self, task: NamedNode, *, graphs: Sequence[NamedNode] | None = None
                 ) -> list[NamedNode]:
        """The IRIs of the truss detections of ``task`` (re-observations left out), unordered:
        a lighter :meth:`detections` for the decisions."""
        return [node(r, "detection") for r in self._task_select("select_detected", task, graphs)]

    def detections(self, task: NamedNode, *, reobservations: bool = False,
                   graphs: Sequence[NamedNode] | None = None) -> list[Detection]:
        """The truss detections of ``task``, in the order they were made.

        Args:
            reobservations: also return detections that re-observe an earlier one.
            graphs: the task's measurement graphs, if known (else they are queried first).
        """
        graphs = self.task_graphs(task) if graphs is None else graphs
        rows = self._task_select("select_detections", task, graphs)
        if reobservations:
            rows += self._task_select("select_reobservations", task, graphs)
            rows.sort(key=lambda r: integer(r, "sequence"))
        return [
            Detection(
                iri=node(r, "detection"), execution=node(r, "execution"),
                sequence=integer(r, "sequence"),
                position=(real(r, "x"), real(r, "y"), real(r, "z")),
                spread=optional_float(r, "spread") or 0.0,
                tomatoes=int(optional_float(r, "tomatoes") or 0),
            )
            for r in rows
        ]

    def executions(self, task: NamedNode, *, graphs: Sequence[NamedNode] | None = None
                   ) -> list[ExecutionInfo]:
        """The skill executions of ``task``, in order (``graphs``: its task graphs, if known)."""
        out = []
        for r in self._task_select("select_executions", task, graphs):
            events = r.get("events")
            out.append(ExecutionInfo(
                iri=node(r, "execution"), sequence=integer(r, "sequence"),
                skill=node(r, "skill"),
                events=tuple(events.value.split()) if isinstance(events, Literal) else (),
                viewpoints=integer(r, "viewpoints"), reached=integer(r, "reached"),
                hypothesis=optional_node(r, "hypothesis"), target=optional_node(r, "truss"),
            ))
        return out

    def camera_path(self, task: NamedNode, *, graphs: Sequence[NamedNode] | None = None
                    ) -> list[Vec3]:
        """The camera positions ``task``'s skills reached, in the order they were visited."""
        return [(real(r, "x"), real(r, "y"), real(r, "z"))
                for r in self._task_select("select_camera_path", task, graphs)]

    def executed_skills(self, task: NamedNode, *, graphs: Sequence[NamedNode] | None = None
                        ) -> list[NamedNode]:
        """The skills ``task`` has run."""
        return [node(r, "skill") for r in self._task_select("select_executed_skills", task, graphs)]

    def looked_regions(self, task: NamedNode, *, graphs: Sequence[NamedNode] | None = None
                       ) -> list[LookedRegion]:
        """The regions targeted looks of ``task`` covered (plant frame heights)."""
        return [looked_region(r) for r in self._task_select("select_looked_regions", task, graphs)]
