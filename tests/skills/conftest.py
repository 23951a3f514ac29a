"""Duck-typed fakes for skill tests: a camera rig without pybullet.

``FakeRig`` satisfies :class:`skills.base.CameraRig`. It "renders" a world of coloured spheres
by ray casting in numpy, so the executors and the detector can be tested on exact geometry, and
it can refuse poses or fail on purpose.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pytest

from skills.types import Intrinsics, MoveResult, RGBDImage, Vec3

RED = (220, 30, 20)


@dataclass
class Sphere:
    center: Vec3
    radius: float
    color: tuple[int, int, int] = RED


def look_at_pose(position: Vec3, look_at: Vec3) -> npt.NDArray[np.float64]:
    """OpenCV optical-frame pose looking from ``position`` at ``look_at``, image upright."""
    forward = np.subtract(look_at, position).astype(float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, np.cross(forward, right), forward])
    pose[:3, 3] = position
    return pose


@dataclass
class FakeRig:
    """A camera that flies anywhere allowed by ``reachable`` and sees ``spheres``."""

    spheres: list[Sphere] = field(default_factory=list)
    reachable: Callable[[Vec3], bool] = lambda position: True
    width: int = 160
    height: int = 120
    vertical_fov: float = math.radians(55.0)
    fail_on_capture: bool = False
    moves: list[tuple[Vec3, Vec3]] = field(default_factory=list)
    pose: npt.NDArray[np.float64] = field(default_factory=lambda: np.eye(4))

    def intrinsics(self) -> Intrinsics:
        focal = (self.height / 2) / math.tan(self.vertical_fov / 2)
        return Intrinsics(focal, focal, (self.width - 1) / 2, (self.height - 1) / 2,
                          self.width, self.height)

    def fov(self) -> tuple[float, float]:
        return self.intrinsics().fov()

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        self.moves.append((position, look_at))
        if not self.reachable(position):
            return MoveResult(False, 0.2, 0.3, "out of reach (fake)")
        self.pose = look_at_pose(position, look_at)
        return MoveResult(True, 0.0, 0.0)

    def capture(self) -> RGBDImage:
        if self.fail_on_capture:
            raise RuntimeError("camera unplugged")
        k = self.intrinsics()
        v, u = np.mgrid[0:self.height, 0:self.width].astype(float)
        rays = np.stack([(u - k.cx) / k.fx, (v - k.cy) / k.fy, np.ones_like(u)], axis=-1)
        depth = np.zeros((self.height, self.width))
        rgb = np.full((self.height, self.width, 3), 150, dtype=np.uint8)
        inverse = np.linalg.inv(self.pose)
        for sphere in self.spheres:
            c = inverse[:3, :3] @ np.asarray(sphere.center) + inverse[:3, 3]
            # |t * ray - c|^2 = r^2, t is the z-depth because ray_z = 1.
            a = np.sum(rays * rays, axis=-1)
            b = -2.0 * rays @ c
            disc = b * b - 4 * a * (c @ c - sphere.radius**2)
            hit = disc >= 0
            t = np.where(hit, (-b - np.sqrt(np.where(hit, disc, 0.0))) / (2 * a), np.inf)
            closer = hit & (t > 0.05) & ((depth == 0) | (t < depth))
            depth[closer] = t[closer]
            rgb[closer] = sphere.color
        return RGBDImage(rgb=rgb, depth=depth, intrinsics=k, camera_pose=self.pose.copy())


def truss_spheres(center: Vec3, count: int = 6, radius: float = 0.025) -> list[Sphere]:
    """A compact ring-and-column truss of ``count`` tomatoes around ``center``."""
    spheres = []
    for i in range(count):
        angle = 2 * math.pi * i / count
        spheres.append(Sphere((center[0] + 0.02 * math.cos(angle),
                               center[1] + 0.045 * math.sin(angle),
                               center[2] + 0.05 * math.cos(angle)), radius))
    return spheres


@pytest.fixture
def fake_rig() -> FakeRig:
    """An empty world; every pose is reachable."""
    return FakeRig()


@pytest.fixture
def make_rig() -> Callable[..., FakeRig]:
    """Factory: ``make_rig(spheres=[...], reachable=lambda p: ..., fail_on_capture=False)``."""
    return FakeRig


@pytest.fixture
def make_truss() -> Callable[..., list[Sphere]]:
    """Factory: ``make_truss(center, count=6, radius=0.025)`` -> spheres of one truss."""
    return truss_spheres


@pytest.fixture
def make_sphere() -> Callable[..., Sphere]:
    """Factory: ``make_sphere(center, radius, color=(220, 30, 20))``."""
    return Sphere
