"""Bodies the camera cannot see, hidden from the renderer before each frame.

pybullet's CPU renderer transforms and clips every triangle of every body it is given, in view
or not: the arm's meshes, behind the camera, cost about 2 ms a frame, and the tomatoes of the
trusses above and below the view as much again. A body whose bounding ball lies wholly outside
the view frustum draws no pixel, so hiding it (alpha 0, which the renderer skips) leaves every
pixel as it was; :class:`Culling` hides those and shows the rest again, with their own colours
(``tests/sim/test_culling.py`` compares frames with and without it).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sim.bullet import p

FloatArray = npt.NDArray[np.float64]

MARGIN = 0.002
"""Metres added to every bounding ball, for the renderer's float32 arithmetic."""


@dataclass(frozen=True)
class Ball:
    """A ball that holds one visual shape: its body and link (-1: the base), its centre in the
    link's frame (the URDF's link frame, or the body's base frame for a base) and radius (m)."""

    body: int
    link: int
    centre: tuple[float, float, float]
    radius: float


def body_balls(client: int, body: int) -> list[Ball]:
    """A bounding ball for each visual shape of ``body`` (spheres, boxes, cylinders, meshes).

    Raises:
        ValueError: for another kind of shape (a capsule, a plane), which nothing here builds.
    """
    inertial = p.getDynamicsInfo(body, -1, physicsClientId=client)[3:5]
    to_base = p.invertTransform(*inertial)  # a base's frame is its inertial frame
    balls = []
    for shape in p.getVisualShapeData(body, physicsClientId=client):
        link, kind, dimensions, mesh, offset = shape[1], shape[2], shape[3], shape[4], shape[5]
        if kind == p.GEOM_SPHERE:
            radius = dimensions[0]
        elif kind == p.GEOM_BOX:  # full extents
            radius = 0.5 * math.hypot(*dimensions)
        elif kind == p.GEOM_CYLINDER:  # length, radius
            radius = math.hypot(dimensions[0] / 2, dimensions[1])
        elif kind == p.GEOM_MESH:
            radius = mesh_radius(mesh.decode(), tuple(dimensions))
        else:
            raise ValueError(f"body {body} link {link}: no bounding ball for shape type {kind}")
        if link < 0:
            offset, _ = p.multiplyTransforms(*to_base, offset, (0.0, 0.0, 0.0, 1.0))
        balls.append(Ball(body, link, (offset[0], offset[1], offset[2]),
                          radius))
    return balls


@functools.lru_cache(maxsize=64)
def mesh_radius(path: str | Path, scale: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> float:
    """The largest distance of a Wavefront OBJ mesh's vertices from its origin (m); read once
    per process (the arm's eight meshes take about 12 ms)."""
    largest = 0.0
    with open(path, encoding="utf-8", errors="replace") as mesh:
        for line in mesh:
            if line.startswith("v "):
                x, y, z = (float(value) * s for value, s in zip(line.split()[1:4], scale,
                                                                 strict=True))
                largest = max(largest, x * x + y * y + z * z)
    return math.sqrt(largest)


class Culling:
    """Hides the bodies of ``client`` wholly outside the view before a frame is rendered.

    Bases never move (every body of the rig is static but the arm, which moves by its
    joints), so a base's ball is placed once.

    Args:
        client: the pybullet client.
        balls: a bounding ball for each visual shape that may be hidden; shapes without one
            are always drawn.
    """

    def __init__(self, client: int, balls: list[Ball]) -> None:
        self.client = client
        self.balls: list[Ball] = []
        self._colors: dict[tuple[int, int], tuple[float, float, float, float]] = {}
        self._hidden: set[tuple[int, int]] = set()
        self.add(balls)

    def add(self, balls: list[Ball]) -> None:
        """Cull these shapes too (drawn as they are now until the next :meth:`apply`)."""
        for ball in balls:
            self._colors[(ball.body, ball.link)] = _color(self.client, ball.body, ball.link)
        self._update(self.balls + balls)

    def remove(self, bodies: list[int]) -> None:
        """Stop culling these bodies (about to be removed: their colours are not restored)."""
        gone = set(bodies)
        self._hidden = {key for key in self._hidden if key[0] not in gone}
        self._update([ball for ball in self.balls if ball.body not in gone])

    def _update(self, balls: list[Ball]) -> None:
        self.balls = balls
        self._radii = np.array([ball.radius + MARGIN for ball in balls])
        self._centres = np.array([self._world(ball) for ball in balls]).reshape(-1, 3)
        self._links = [i for i, ball in enumerate(balls) if ball.link >= 0]

    def apply(self, pose: FloatArray, focal: float, size: tuple[int, int],
              near: float, far: float) -> None:
        """Hide what a camera at ``pose`` (4x4, OpenCV optical frame) with ``focal`` (pixels),
        image ``size`` (width, height) and clipping planes ``near``, ``far`` cannot see; show
        the rest."""
        if not self.balls:
            return
        for i in self._links:
            self._centres[i] = self._world(self.balls[i])
        radii = self._radii
        local = (self._centres - pose[:3, 3]) @ pose[:3, :3]  # optical frame
        x, y, z = local.T
        outside = (z + radii < near) | (z - radii > far)
        # the side planes through the optical centre, at half the image's width and height
        for coordinate, half in ((x, size[0] / 2 / focal), (y, size[1] / 2 / focal)):
            norm = math.sqrt(1.0 + half * half)
            outside |= (coordinate - half * z) / norm > radii
            outside |= (-coordinate - half * z) / norm > radii
        for ball, hide in zip(self.balls, outside.tolist(), strict=True):
            key = (ball.body, ball.link)
            if hide == (key in self._hidden):
                continue
            color = self._colors[key]
            p.changeVisualShape(ball.body, ball.link,
                                rgbaColor=(*color[:3], 0.0) if hide else color,
                                physicsClientId=self.client)
            if hide:
                self._hidden.add(key)
            else:
                self._hidden.discard(key)

    def _world(self, ball: Ball) -> tuple[float, float, float]:
        if ball.link < 0:
            position, orientation = p.getBasePositionAndOrientation(
                ball.body, physicsClientId=self.client)
        else:
            state = p.getLinkState(ball.body, ball.link, computeForwardKinematics=True,
                                   physicsClientId=self.client)
            position, orientation = state[4], state[5]
        centre, _ = p.multiplyTransforms(position, orientation, ball.centre, (0, 0, 0, 1))
        return (centre[0], centre[1], centre[2])


def _color(client: int, body: int, link: int) -> tuple[float, float, float, float]:
    for shape in p.getVisualShapeData(body, physicsClientId=client):
        if shape[1] == link:
            r, g, b, a = shape[7]
            return (r, g, b, a)
    raise ValueError(f"body {body} link {link} has no visual shape")
