"""One concrete, sampled episode of a scenario: the ground truth the simulator builds.

An :class:`Episode` holds no ranges: every truss has its centre, every tomato its centre, radius
and colour, every leaf its pose and size, all in metres in the robot base frame. The geometry
helpers here turn a truss centre into a cluster of tomatoes whose centroid is exactly that centre,
and a leaf that ``occludes`` a truss into a plate hanging in front of it. Episodes are sampled
from a scenario by :meth:`sim.scenario_spec.Scenario.episode`; this module imports no other of sim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from skills.types import Vec3

TRUSS_OFFSET = 0.08
"""Distance (m) of a truss centre from the stem axis."""


@dataclass(frozen=True)
class Tomato:
    """One tomato: a sphere of ``radius`` at ``center`` with an RGB colour in [0, 1]."""

    center: Vec3
    radius: float
    color: tuple[float, float, float]


@dataclass(frozen=True)
class TrussInstance:
    """A truss as built: which model truss it realises (None for an extra one), and its shape.

    Attributes:
        model: local name in the plant model (``truss1``...), or None for an extra truss.
        center: centroid of its tomatoes, robot base frame.
        height: its centre's height above the stem base (m).
        azimuth: side of the stem it hangs on (rad, 0 towards the robot), None if placed by
            position.
        tomatoes: its tomatoes.
        plant: the neighbouring plant it hangs on, in a row (``model`` is then that plant's
            truss name, and this truss is an extra one for the plant being worked on).
    """

    model: str | None
    center: Vec3
    height: float
    azimuth: float | None
    tomatoes: tuple[Tomato, ...]
    plant: str | None = None

    def shifted(self, dx: float, dy: float) -> TrussInstance:
        """The same truss moved by (``dx``, ``dy``) in the horizontal plane."""
        return replace(self, center=_shift(self.center, dx, dy), tomatoes=tuple(
            replace(t, center=_shift(t.center, dx, dy)) for t in self.tomatoes))


@dataclass(frozen=True)
class LeafInstance:
    """A thin vertical leaf plate.

    Attributes:
        center: centre of the plate, robot base frame.
        size: width and height of the plate (m).
        yaw: direction of the plate's normal about z (rad, robot frame); the plate faces it.
        occludes: local name of the truss it was placed in front of, if any.
    """

    center: Vec3
    size: tuple[float, float]
    yaw: float
    occludes: str | None = None


@dataclass(frozen=True)
class StemInstance:
    """The stem of a neighbouring plant in a row: base (x, y) at z = 0, height, radius."""

    plant: str
    position: tuple[float, float]
    height: float
    radius: float


@dataclass(frozen=True)
class Episode:
    """A sampled episode: the plant as the simulator builds it.

    Attributes:
        scenario: the scenario name ("2.1").
        index: episode number within the scenario.
        seed: the seed it was sampled from (scenario seed + index).
        prior: the plant model it is run against.
        stem_position: (x, y) of the stem base, robot base frame (the stem base is at z = 0).
        stem_height: height of the stem (m).
        stem_radius: radius of the stem (m).
        trusses: every truss, model trusses first in file order.
        leaves: every leaf.
        neighbours: in a row, the stems of the neighbouring plants in the scene (their trusses
            are among ``trusses`` with their ``plant`` set, their leaves among ``leaves``).
    """

    scenario: str
    index: int
    seed: int
    prior: str
    stem_position: tuple[float, float]
    stem_height: float
    trusses: tuple[TrussInstance, ...]
    leaves: tuple[LeafInstance, ...]
    stem_radius: float = 0.012
    neighbours: tuple[StemInstance, ...] = ()

    def ground_truth(self) -> list[tuple[str | None, Vec3]]:
        """``(model truss name or None, centre)`` of every truss, for scoring: a neighbouring
        plant's truss is None (an extra truss for this plant's model)."""
        return [(None if t.plant is not None else t.model, t.center) for t in self.trusses]

    def shifted(self, dx: float, dy: float) -> Episode:
        """The same plant (and neighbours) moved by (``dx``, ``dy``): a change of frame."""
        x, y = self.stem_position
        return replace(
            self, stem_position=(x + dx, y + dy),
            trusses=tuple(t.shifted(dx, dy) for t in self.trusses),
            leaves=tuple(replace(leaf, center=_shift(leaf.center, dx, dy))
                         for leaf in self.leaves),
            neighbours=tuple(replace(n, position=(n.position[0] + dx, n.position[1] + dy))
                             for n in self.neighbours))

    def truss(self, model: str) -> TrussInstance:
        """The truss realising model truss ``model``.

        Raises:
            KeyError: if no truss of this episode realises it.
        """
        for truss in self.trusses:
            if truss.model == model:
                return truss
        raise KeyError(model)


def _shift(point: Vec3, dx: float, dy: float) -> Vec3:
    return (point[0] + dx, point[1] + dy, point[2])


def stem_truss_center(
    stem: tuple[float, float], height: float, azimuth: float, stem_base_z: float = 0.0
) -> Vec3:
    """Centre of a truss ``height`` above the stem base, ``TRUSS_OFFSET`` towards ``azimuth``.

    Azimuth 0 points from the stem towards the robot base (the origin); positive angles turn
    counter-clockwise about z.
    """
    towards_robot = math.atan2(-stem[1], -stem[0])
    angle = towards_robot + azimuth
    return (
        stem[0] + TRUSS_OFFSET * math.cos(angle),
        stem[1] + TRUSS_OFFSET * math.sin(angle),
        stem_base_z + height,
    )


def truss_tomatoes(
    rng: np.random.Generator,
    center: Vec3,
    outward: float,
    count: int,
    radius: tuple[float, float],
) -> tuple[Tomato, ...]:
    """A truss of ``count`` tomatoes whose centroid is exactly ``center``.

    The tomatoes hang along a rachis that leaves the stem in direction ``outward`` (rad about z)
    and slopes steeply down, alternating left and right of it like a real truss; overlaps are
    pushed apart. The shape is what makes clustering hard: two trusses whose ends come close can merge.
    """
    radii = rng.uniform(radius[0], radius[1], size=count)
    slope = rng.uniform(1.0, 2.2)
    axis = np.array([math.cos(outward), math.sin(outward), -slope])
    axis /= np.linalg.norm(axis)
    side = np.cross(axis, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    up = np.cross(side, axis)
    along = (np.arange(count) - (count - 1) / 2.0) * float(np.mean(radii)) * 0.75
    lateral = np.where(np.arange(count) % 2 == 0, 1.0, -1.0) * radii * rng.uniform(0.6, 1.0, count)
    lift = rng.normal(0.0, 0.25, count) * radii
    points = along[:, None] * axis + lateral[:, None] * side + lift[:, None] * up
    points = _separate(points, radii)
    points += np.asarray(center) - points.mean(axis=0)
    colors = [_tomato_color(rng) for _ in range(count)]
    return tuple(
        Tomato((float(p[0]), float(p[1]), float(p[2])), float(r), c)
        for p, r, c in zip(points, radii, colors, strict=True)
    )


def _separate(points: npt.NDArray[np.float64], radii: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    # A few relaxation sweeps so no two spheres overlap by more than 2 mm. (The distance is the
    # square root of the dot product, as ``np.linalg.norm`` takes it, without its checks.)
    points = points.copy()
    sizes = [float(r) for r in radii]
    for _ in range(30):
        moved = False
        for i in range(len(points)):
            for j in range(i + 1, len(points)):
                delta = points[j] - points[i]
                distance = math.sqrt(delta.dot(delta))
                overlap = sizes[i] + sizes[j] - 0.002 - distance
                if overlap > 0:
                    direction = delta / distance if distance > 1e-9 else np.array([0.0, 0.0, 1.0])
                    points[i] -= direction * overlap / 2
                    points[j] += direction * overlap / 2
                    moved = True
        if not moved:
            break
    return points


def _tomato_color(rng: np.random.Generator) -> tuple[float, float, float]:
    # Ripe to turning: deep red to orange-red.
    return (
        float(rng.uniform(0.72, 0.92)),
        float(rng.uniform(0.05, 0.22)),
        float(rng.uniform(0.03, 0.10)),
    )


def leaf_in_front(
    truss: TrussInstance, size: tuple[float, float], distance: float, lateral: float = 0.0,
    vertical: float = 0.0,
) -> LeafInstance:
    """A leaf plate ``distance`` in front of ``truss`` on the line towards the robot base.

    The plate faces the robot, so it hides the truss from viewpoints in front of the plant but
    not from the side. ``lateral`` and ``vertical`` shift it off-centre (m).
    """
    cx, cy, cz = truss.center
    yaw = math.atan2(-cy, -cx)
    normal = np.array([math.cos(yaw), math.sin(yaw)])
    side = np.array([-normal[1], normal[0]])
    xy = np.array([cx, cy]) + normal * distance + side * lateral
    return LeafInstance(
        center=(float(xy[0]), float(xy[1]), cz + vertical),
        size=size,
        yaw=yaw,
        occludes=truss.model,
    )
