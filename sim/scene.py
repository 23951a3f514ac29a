"""The mock-up plant and its surroundings as pybullet bodies.

Only visual shapes are created: nothing collides or moves, the arm is posed kinematically. The
body ids are kept so tests and scoring can ask which truss a pixel of a segmentation mask shows;
the perception never sees them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.backdrop import Backdrop, Face
from sim.bullet import p
from sim.episode import Episode, LeafInstance

STEM_COLOR = (0.36, 0.42, 0.18, 1.0)
LEAF_COLOR = (0.16, 0.48, 0.12, 1.0)
FLOOR_COLOR = (0.55, 0.55, 0.52, 1.0)
WALL_COLOR = (0.78, 0.80, 0.82, 1.0)
PEDESTAL_COLOR = (0.30, 0.30, 0.32, 1.0)
FLOOR = ((0.5, 0.0, -0.005), (2.5, 2.5, 0.005))
"""Centre and half extents (m) of the floor: its top at z = 0."""
WALL = ((2.6, 0.0, 1.0), (0.01, 2.5, 1.0))
"""Centre and half extents (m) of the far wall behind the plant."""
FLOOR_DRAWN = (134, 134, 127)
"""The floor's top face as the camera's renderer draws it under the camera's light (measured
from a render; ``tests/sim/test_backdrop.py`` checks it)."""
WALL_DRAWN = (153, 158, 162)
"""The wall's front face as the camera's renderer draws it (measured likewise)."""


@dataclass(frozen=True)
class PlantBodies:
    """pybullet body ids of one built plant.

    Attributes:
        stem: the stem pole.
        trusses: per truss of the episode (same order), the ids of its tomatoes.
        leaves: per leaf of the episode, its plate.
        neighbours: in a row, the stems of the neighbouring plants.
    """

    stem: int
    trusses: tuple[tuple[int, ...], ...]
    leaves: tuple[int, ...]
    neighbours: tuple[int, ...] = ()

    def all(self) -> list[int]:
        """Every body id of the plant."""
        return [self.stem, *(b for t in self.trusses for b in t), *self.leaves, *self.neighbours]

    def truss_of(self, body: int) -> int | None:
        """Index of the truss a tomato body belongs to, or None."""
        for i, bodies in enumerate(self.trusses):
            if body in bodies:
                return i
        return None


def build_surroundings(client: int, pedestal_height: float, *, backdrop: bool
                       ) -> tuple[list[int], Backdrop | None]:
    """Floor, a far wall behind the plant and the robot's pedestal; returns their ids.

    With ``backdrop``, the floor and the wall are hidden from the renderer, and the
    :class:`~sim.backdrop.Backdrop` returned draws them into the images instead (a GUI shows
    them as bodies).
    """
    floor = _box(client, *FLOOR, 0.0, FLOOR_COLOR)
    wall = _box(client, *WALL, 0.0, WALL_COLOR)
    pedestal = _box(client, (0.0, 0.0, pedestal_height / 2),
                    (0.15, 0.15, pedestal_height / 2), 0.0, PEDESTAL_COLOR)
    if not backdrop:
        return [floor, wall, pedestal], None
    for body, color in ((floor, FLOOR_COLOR), (wall, WALL_COLOR)):
        p.changeVisualShape(body, -1, rgbaColor=(*color[:3], 0.0), physicsClientId=client)
    return [floor, wall, pedestal], Backdrop(
        faces=(Face(2, FLOOR[0][2] + FLOOR[1][2], _extent(*FLOOR), FLOOR_DRAWN, floor),
               Face(0, WALL[0][0] - WALL[1][0], _extent(*WALL), WALL_DRAWN, wall)),
        room=((FLOOR[0][0] - FLOOR[1][0], WALL[0][0] - WALL[1][0]),
              (-WALL[1][1], WALL[1][1]),
              (FLOOR[0][2] + FLOOR[1][2], WALL[0][2] + WALL[1][2])))


def _extent(center: tuple[float, float, float], half: tuple[float, float, float]
            ) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
    return ((center[0] - half[0], center[0] + half[0]), (center[1] - half[1], center[1] + half[1]),
            (center[2] - half[2], center[2] + half[2]))


def build_plant(client: int, episode: Episode) -> PlantBodies:
    """Create the stem, the trusses' tomatoes and the leaves of ``episode`` (and, in a row, the
    stems of the neighbouring plants)."""
    stem = _stem(client, episode.stem_position, episode.stem_height, episode.stem_radius)
    trusses = []
    for truss in episode.trusses:
        ids = []
        for tomato in truss.tomatoes:
            shape = p.createVisualShape(p.GEOM_SPHERE, radius=tomato.radius,
                                        rgbaColor=(*tomato.color, 1.0), physicsClientId=client)
            ids.append(p.createMultiBody(baseMass=0, baseVisualShapeIndex=shape,
                                         basePosition=list(tomato.center),
                                         physicsClientId=client))
        trusses.append(tuple(ids))
    leaves = tuple(_leaf(client, leaf) for leaf in episode.leaves)
    neighbours = tuple(_stem(client, n.position, n.height, n.radius) for n in episode.neighbours)
    return PlantBodies(stem=stem, trusses=tuple(trusses), leaves=leaves, neighbours=neighbours)


def remove_plant(client: int, bodies: PlantBodies) -> None:
    """Remove a plant built by :func:`build_plant`."""
    for body in bodies.all():
        p.removeBody(body, physicsClientId=client)


def _stem(client: int, position: tuple[float, float], height: float, radius: float) -> int:
    shape = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=height,
                                rgbaColor=STEM_COLOR, physicsClientId=client)
    body: int = p.createMultiBody(baseMass=0, baseVisualShapeIndex=shape,
                                  basePosition=[position[0], position[1], height / 2],
                                  physicsClientId=client)
    return body


def _leaf(client: int, leaf: LeafInstance) -> int:
    width, height = leaf.size
    return _box(client, leaf.center, (0.0015, width / 2, height / 2), leaf.yaw, LEAF_COLOR)


def _box(
    client: int,
    center: tuple[float, float, float],
    half: tuple[float, float, float],
    yaw: float,
    color: tuple[float, float, float, float],
) -> int:
    shape = p.createVisualShape(p.GEOM_BOX, halfExtents=list(half), rgbaColor=color,
                                physicsClientId=client)
    body: int = p.createMultiBody(
        baseMass=0, baseVisualShapeIndex=shape, basePosition=list(center),
        baseOrientation=[0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)],
        physicsClientId=client)
    return body
