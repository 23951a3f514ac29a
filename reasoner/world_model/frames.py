"""Frames: where the plant is (the localisation graph), and positions composed along chains.

Named graphs: one localisation graph per plant (``localisation_graph(plant)``) holds the poses
of the plant frame in the robot base frame, as the robot's localisation gave them. It is
append-only, like every graph of the world model: each pose is a new ``sosa:Observation`` of the
plant with a fresh IRI, its time and a geometric connection as its result, and the current pose
is the one the query ``select_plant_pose`` picks (the latest; a tie broken by IRI, so every
reader picks the same). Two robots that pose one plant at once on a shared server thus leave two
poses, never one connection with two sets of values. There is no world frame: a position in
another frame is the chain of connections that leads to it (found in the plant's prior graph by
the property-path query ``select_connection_chain``, with the current pose), composed in numpy by
:class:`~reasoner.geometry.FrameGraph`.
"""

from __future__ import annotations

import math
import time
import uuid
from collections.abc import Sequence

import pyoxigraph as ox
from pyoxigraph import Literal, NamedNode, Quad

from reasoner.errors import MeasurementError
from reasoner.geometry import FrameGraph, Position, connection_from_row, yaw_quaternion
from reasoner.store import Backend, Row
from reasoner.vocabulary import (
    HG,
    PROV,
    RDF_TYPE,
    RDFS_LABEL,
    ROBOT_FRAME,
    SOSA,
    localisation_graph,
    plant_base,
    plant_iri,
)
from reasoner.world_model.prior import PriorGraphs
from reasoner.world_model.terms import now
from skills.types import Vec3


def pose_values(position: Sequence[float], yaw: float) -> list[float]:
    """A plant position (x, y[, z]) as three floats; raise if it or ``yaw`` is not finite."""
    values = [float(v) for v in position] + [0.0] * (3 - len(position))
    if not all(math.isfinite(v) for v in [*values, yaw]):
        raise MeasurementError(f"plant pose {values}, yaw {yaw} is not finite")
    return values


def pose_iri(plant: str) -> NamedNode:
    """A fresh IRI for a pose of ``plant``: it starts with the nanosecond it was made, so that of
    two poses recorded in one millisecond the later one sorts last (``select_plant_pose``)."""
    return NamedNode(f"{plant_base(plant)}pose/{time.time_ns():020d}-{uuid.uuid4().hex[:12]}")


def pose_quads(
    plant: str, frame: NamedNode, position: Sequence[float], yaw: float, *,
    pose: NamedNode | None = None, at: Literal | None = None, robot: NamedNode | None = None,
) -> list[Quad]:
    """One pose of ``plant`` for its localisation graph: ``frame`` at ``position`` (x, y, z) and
    ``yaw`` (radians about z) in the robot base frame, as the result (one geometric connection,
    ``POSE/poseInRobotFrame``) of an observation of the plant, ``pose`` (default: a fresh
    :func:`pose_iri`), made ``at`` (default: now) by ``robot`` (``prov:wasAttributedTo``; the
    robot base frame is that robot's: none named, the only robot's)."""
    graph = localisation_graph(plant)
    pose = pose or pose_iri(plant)
    result = NamedNode(pose.value + "/poseInRobotFrame")
    qx, qy, qz, qw = yaw_quaternion(yaw)
    x, y, z = (float(v) for v in position)
    observation: list[tuple[NamedNode, NamedNode | Literal]] = [
        (RDF_TYPE, SOSA.Observation), (SOSA.hasFeatureOfInterest, plant_iri(plant)),
        (SOSA.hasResult, result), (SOSA.resultTime, at or now()),
    ]
    if robot is not None:
        observation.append((PROV.wasAttributedTo, robot))
    connection: list[tuple[NamedNode, NamedNode | Literal]] = [
        (RDF_TYPE, HG.GeometricConnection), (HG.source, ROBOT_FRAME), (HG.target, frame),
        (HG.expressedIn, ROBOT_FRAME), (HG.x, Literal(x)), (HG.y, Literal(y)),
        (HG.z, Literal(z)), (HG.qx, Literal(qx)), (HG.qy, Literal(qy)),
        (HG.qz, Literal(qz)), (HG.qw, Literal(qw)),
    ]
    quads = [Quad(pose, p, o, graph) for p, o in observation]
    quads += [Quad(result, p, o, graph) for p, o in connection]
    quads.append(Quad(ROBOT_FRAME, RDF_TYPE, HG.Frame, graph))
    quads.append(Quad(ROBOT_FRAME, RDFS_LABEL, Literal("robot base frame"), graph))
    return quads


class Frames(PriorGraphs):
    """The localisation graphs, and positions read along the prior and localisation graphs.

    Chains of connections change only when a plant is loaded or posed, so they are cached until
    this world model does either (a pose another writer records later is seen by a world model
    opened after it).
    """

    def __init__(self, backend: Backend) -> None:
        super().__init__(backend)
        self._chains: dict[tuple[str, str], FrameGraph] = {}
        self._robot: NamedNode | None = None

    @property
    def robot(self) -> NamedNode | None:
        """The robot this world model localises for. Several robots on one world model each
        record the plants they see in their own base frame: a robot's poses name it, and it reads
        its own poses (and those naming no robot), never another robot's. None (one robot, or a
        reader that is no robot): poses name no robot, and the latest of any is read."""
        return self._robot

    @robot.setter
    def robot(self, robot: NamedNode | None) -> None:
        self._robot = robot
        self._chains.clear()

    def _forget(self) -> None:
        self._chains.clear()
        super()._forget()

    def set_plant_pose(self, plant: str, position: Sequence[float], yaw: float = 0.0) -> None:
        """Record where the plant frame is in the robot base frame (from localisation): a new
        pose, which is the current one from now on (earlier poses stay, as a record)."""
        values = pose_values(position, yaw)
        quads = pose_quads(plant, self._frame(plant), values, yaw, robot=self._robot)
        self._write(quads)
        self._chains = {k: v for k, v in self._chains.items() if k[0] != plant}

    def frame_graph(self, plant: str, obj: NamedNode) -> FrameGraph:
        """The connections that place ``obj`` (found by a property-path query), as a graph."""
        key = (plant, obj.value)
        if key not in self._chains:
            self._chains[key] = self._query_frame_graph(plant, obj)
        return self._chains[key]

    def plant_pose(self, plant: str) -> Row | None:
        """The current pose of ``plant`` (a row of ``select_plant_pose``); None before the first."""
        inputs: dict[str, NamedNode] = {"plant": plant_iri(plant)}
        if self._robot is not None:
            inputs["robot"] = self._robot
        rows = self.select("select_plant_pose", inputs, default_graph=[localisation_graph(plant)])
        return rows[0] if rows else None

    def _query_frame_graph(self, plant: str, obj: NamedNode) -> FrameGraph:
        rows = self.select("select_connection_chain", {"object": obj},
                           default_graph=[self.prior_graph(plant)])
        pose = self.plant_pose(plant)
        plain = [{k: (v.value if not isinstance(v, ox.Triple) else str(v)) for k, v in r.items()}
                 for r in [*rows, *([pose] if pose is not None else [])]]
        return FrameGraph([connection_from_row(r) for r in plain])

    def position(self, plant: str, obj: NamedNode, frame: NamedNode = ROBOT_FRAME) -> Position:
        """Where ``obj`` of ``plant`` is predicted to be in ``frame``, from the prior chain."""
        return self.frame_graph(plant, obj).position(obj.value, frame.value)

    def to_plant_frame(self, plant: str, point: Sequence[float]) -> Vec3:
        """A robot-frame point expressed in the plant frame (origin at the stem base)."""
        return self.to_plant_frame_many(plant, [point])[0]

    def to_plant_frame_many(self, plant: str, points: Sequence[Sequence[float]]) -> list[Vec3]:
        """Robot-frame points expressed in the plant frame, with one chain query for all."""
        frame = self._frame(plant)
        graph = self.frame_graph(plant, frame)
        out = []
        for point in points:
            p = graph.inverse_transform(point, frame.value, ROBOT_FRAME.value)
            out.append((float(p[0]), float(p[1]), float(p[2])))
        return out

    def to_robot_frame(self, plant: str, point: Sequence[float]) -> Vec3:
        """A plant-frame point expressed in the robot base frame."""
        frame = self._frame(plant)
        p = self.frame_graph(plant, frame).transform(point, frame.value, ROBOT_FRAME.value)
        return float(p[0]), float(p[1]), float(p[2])

    def stem_point(self, plant: str, height: float) -> Vec3:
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
