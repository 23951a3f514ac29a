"""Composing geometric connections into positions in a frame (REP 103, metres, radians).

A connection says where its target lies relative to its source, with components expressed in a
frame's axes: exact values, ranges, or a radial range about the source's vertical axis. Frames
are themselves targets of connections (with a rotation quaternion), so the pose of any frame in
any other is found by walking the chain of connections; there is no world frame.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from reasoner.errors import InputError

Vector = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Connection:
    """One geometric connection as read from the world model."""

    iri: str
    source: str
    target: str
    frame: str
    low: tuple[float, float, float]
    high: tuple[float, float, float]
    rotation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    radial: tuple[float, float] | None = None

    @property
    def mean(self) -> Vector:
        return np.asarray((np.asarray(self.low) + np.asarray(self.high)) / 2.0, dtype=float)


@dataclass(frozen=True)
class Position:
    """A position estimate in a frame: the mean and a box of possible values around it."""

    frame: str
    mean: Vector
    low: Vector
    high: Vector

    def __repr__(self) -> str:
        m = ", ".join(f"{v:.3f}" for v in self.mean)
        return f"Position({m} in {self.frame})"


def quaternion_matrix(q: Sequence[float]) -> Vector:
    """Rotation matrix of a quaternion given as (x, y, z, w), as stored (normalised first).

    Raises:
        InputError: the quaternion is zero or not finite, so no rotation.
    """
    values = np.asarray(q, dtype=float)
    norm = float(np.linalg.norm(values))
    if not np.isfinite(norm) or norm < 1e-9:
        raise InputError(f"quaternion {tuple(q)} is not a rotation")
    return np.asarray(Rotation.from_quat(values).as_matrix(), dtype=float)  # scalar last


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a rotation by ``yaw`` radians about z."""
    x, y, z, w = Rotation.from_euler("z", yaw).as_quat()
    return float(x), float(y), float(z), float(w)


class FrameGraph:
    """The connections around some objects, with pose and position look-ups in any frame.

    Example:
        >>> c = Connection("c", source="robot", target="plant", frame="robot",
        ...                low=(1.0, 0.0, 0.0), high=(1.0, 0.0, 0.0))
        >>> FrameGraph([c]).position("plant", "robot").mean.tolist()
        [1.0, 0.0, 0.0]
    """

    def __init__(self, connections: Sequence[Connection]) -> None:
        self._into: dict[str, list[Connection]] = {}
        for connection in connections:
            self._into.setdefault(connection.target, []).append(connection)
        self._poses: dict[tuple[str, str], tuple[Vector, Vector]] = {}
        self._visiting: set[tuple[str, str]] = set()

    def _path(self, node: str, goal: str) -> list[Connection]:
        """The shortest chain of connections from ``goal`` down to ``node`` (breadth first)."""
        queue: deque[tuple[str, list[Connection]]] = deque([(node, [])])
        seen = {node}
        while queue:
            current, path = queue.popleft()
            if current == goal:
                return path
            for connection in self._into.get(current, []):
                if connection.source not in seen:
                    seen.add(connection.source)
                    queue.append((connection.source, [connection, *path]))
        raise InputError(f"no chain of geometric connections links {node} to frame {goal}")

    def pose(self, node: str, goal: str) -> tuple[Vector, Vector]:
        """Rotation matrix and origin of ``node`` in ``goal`` (objects get the identity axes)."""
        if node == goal:
            return np.eye(3), np.zeros(3)
        key = (node, goal)
        if key in self._poses:
            return self._poses[key]
        if key in self._visiting:
            raise InputError(f"the connections of {node} are expressed in a frame that needs {node}")
        self._visiting.add(key)
        rotation, origin = np.eye(3), np.zeros(3)
        for connection in self._path(node, goal):
            axes = self.pose(connection.frame, goal)[0]
            origin = origin + axes @ connection.mean
            rotation = axes @ quaternion_matrix(connection.rotation)
        self._visiting.discard(key)
        self._poses[key] = (rotation, origin)
        return rotation, origin

    def position(self, node: str, goal: str) -> Position:
        """Where ``node`` is in frame ``goal``: mean and a box combining every range on the way."""
        mean, half = np.zeros(3), np.zeros(3)
        for connection in self._path(node, goal):
            axes = self.pose(connection.frame, goal)[0]
            spread = (np.asarray(connection.high) - np.asarray(connection.low)) / 2.0
            if connection.radial is not None:
                spread = spread + np.array([connection.radial[1], connection.radial[1], 0.0])
            mean = mean + axes @ connection.mean
            half = half + np.abs(axes) @ spread
        return Position(goal, mean, mean - half, mean + half)

    def transform(self, point: Sequence[float], from_frame: str, to_frame: str) -> Vector:
        """Express a point given in ``from_frame`` in ``to_frame``."""
        rotation_a, origin_a = self.pose(from_frame, to_frame)
        return np.asarray(rotation_a @ np.asarray(point, dtype=float) + origin_a, dtype=float)

    def inverse_transform(self, point: Sequence[float], frame: str, base: str) -> Vector:
        """Express a point given in ``base`` in ``frame`` (``frame`` must be reachable from base)."""
        rotation, origin = self.pose(frame, base)
        return np.asarray(rotation.T @ (np.asarray(point, dtype=float) - origin), dtype=float)


def connection_from_row(row: Mapping[str, float | str | None]) -> Connection:
    """Build a :class:`Connection` from one row of ``select_connection_chain.rq``.

    A component with an exact value is that value; with a range it is the range; with neither
    it is 0 (the source's own axis, e.g. a truss that may hang on any side of the stem: its
    radial range then widens the horizontal box).
    """

    def component(axis: str) -> tuple[float, float]:
        exact, low, high = row.get(axis), row.get(f"{axis}Min"), row.get(f"{axis}Max")
        if low is not None and high is not None:
            return float(low), float(high)
        if exact is not None:
            return float(exact), float(exact)
        return 0.0, 0.0

    comps = [component(a) for a in ("x", "y", "z")]
    radial = None
    if row.get("radialMax") is not None:
        radial = (float(row.get("radialMin") or 0.0), float(row["radialMax"] or 0.0))
    q = tuple(float(row[k]) if row.get(k) is not None else d  # type: ignore[arg-type]
              for k, d in (("qx", 0.0), ("qy", 0.0), ("qz", 0.0), ("qw", 1.0)))
    return Connection(
        iri=str(row["connection"]),
        source=str(row["source"]),
        target=str(row["target"]),
        frame=str(row["frame"]),
        low=(comps[0][0], comps[1][0], comps[2][0]),
        high=(comps[0][1], comps[1][1], comps[2][1]),
        rotation=(q[0], q[1], q[2], q[3]),
        radial=radial,
    )
