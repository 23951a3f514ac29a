"""The simulated eye-in-hand RGB-D camera: an L515-like pinhole model rendered by pybullet.

Images come from pybullet's CPU renderer (``ER_TINY_RENDERER``), so they render the same on any
machine without a GPU. Depth is read from the depth buffer, converted to metres along the optical
axis, and made realistic: Gaussian noise that grows with distance, pixels without a return, no
return beyond the sensor's range. Colour gets a little sensor noise too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from reasoner.errors import InputError
from sim.backdrop import Backdrop
from sim.bullet import p
from skills.types import Intrinsics

FloatArray = npt.NDArray[np.float64]

IMAGE_WIDTHS = (16, 1280)
"""The image widths (pixels) the camera renders, inclusive: below, nothing can be detected;
above, pybullet's CPU renderer takes minutes per image (and a negative size aborts it)."""


@dataclass(frozen=True)
class CameraModel:
    """Intrinsics and noise of the simulated camera.

    Attributes:
        width, height: image size in pixels (320x240 like the L515 depth stream at low res).
        vertical_fov: vertical field of view (rad); the horizontal one follows from the aspect
            ratio (55 deg x 4/3 gives about 70 deg, as the L515).
        near, far: clipping planes of the renderer (m).
        max_range: no depth return beyond this distance (m).
        depth_noise: ``(a, b)`` of the depth noise standard deviation ``a + b * z**2`` (m).
        dropout: fraction of pixels without a depth return.
        color_noise: standard deviation of the colour noise (0-255 units).
    """

    width: int = 320
    height: int = 240
    vertical_fov: float = math.radians(55.0)
    near: float = 0.10
    far: float = 4.0
    max_range: float = 2.5
    depth_noise: tuple[float, float] = (0.0015, 0.004)
    dropout: float = 0.01
    color_noise: float = 3.0

    def __post_init__(self) -> None:
        low, high = IMAGE_WIDTHS
        if not (low <= self.width <= high and 1 <= self.height <= high):
            raise InputError(f"image size {self.width}x{self.height}: the width must be "
                             f"{low} to {high} pixels (the height at most {high})")

    def intrinsics(self) -> Intrinsics:
        """The pinhole intrinsics of the rendered images (pixel centres at integers)."""
        focal = (self.height / 2.0) / math.tan(self.vertical_fov / 2.0)
        return Intrinsics(fx=focal, fy=focal, cx=(self.width - 1) / 2.0,
                          cy=(self.height - 1) / 2.0, width=self.width, height=self.height)

    def fov(self) -> tuple[float, float]:
        """Horizontal and vertical field of view (rad)."""
        return self.intrinsics().fov()

    def render(
        self, client: int, camera_pose: FloatArray, rng: np.random.Generator,
        backdrop: Backdrop | None = None,
    ) -> tuple[npt.NDArray[np.uint8], FloatArray]:
        """Render colour and metric depth from ``camera_pose`` (4x4, OpenCV optical frame),
        with ``backdrop``'s faces drawn in (:mod:`sim.backdrop`).

        Returns:
            ``(rgb, depth)``: HxWx3 uint8 and HxW metres, 0 where there is no return.
        """
        rgba, buffer, _ = self._render(client, camera_pose, p.ER_NO_SEGMENTATION_MASK)
        if backdrop is not None:
            backdrop.draw(camera_pose, self.intrinsics().fx, self.near, self.far, rgba, buffer)
        rgb = rgba[:, :, :3]
        # In place, and standard normals scaled: the same numbers from the same draws as
        # ``depth + rng.normal(0, 1, shape) * sigma`` and ``rgb + rng.normal(0, noise, shape)``.
        depth = self.far * self.near / (self.far - (self.far - self.near) * buffer)
        sigma = depth**2
        sigma *= self.depth_noise[1]
        sigma += self.depth_noise[0]
        noise = rng.standard_normal(depth.shape)
        noise *= sigma
        depth += noise
        depth[(depth > self.max_range) | (rng.random(depth.shape) < self.dropout)] = 0.0
        noisy = rng.standard_normal(rgb.shape)
        noisy *= self.color_noise
        noisy += rgb
        return np.clip(noisy, 0, 255, out=noisy).astype(np.uint8), depth

    def segmentation(self, client: int, camera_pose: FloatArray,
                     backdrop: Backdrop | None = None) -> npt.NDArray[np.int32]:
        """Body id per pixel (-1 for background) from ``camera_pose``, ``backdrop``'s faces
        drawn in; for tests and scoring."""
        rgba, buffer, mask = self._render(client, camera_pose, 0)
        if backdrop is not None:
            backdrop.draw(camera_pose, self.intrinsics().fx, self.near, self.far, rgba, buffer,
                          mask)
        return mask

    def _render(
        self, client: int, camera_pose: FloatArray, flags: int
    ) -> tuple[npt.NDArray[np.uint8], FloatArray, npt.NDArray[np.int32]]:
        eye = camera_pose[:3, 3]
        forward = camera_pose[:3, 2]
        up = -camera_pose[:3, 1]
        view = p.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist(),
                                   physicsClientId=client)
        projection = p.computeProjectionMatrixFOV(
            math.degrees(self.vertical_fov), self.width / self.height, self.near, self.far,
            physicsClientId=client)
        _, _, rgba, buffer, mask = p.getCameraImage(
            self.width, self.height, view, projection,
            renderer=p.ER_TINY_RENDERER, flags=flags, shadow=0,
            lightDirection=[-0.6, 0.25, 1.0], lightAmbientCoeff=0.55, lightDiffuseCoeff=0.45,
            lightSpecularCoeff=0.05, physicsClientId=client)
        shape = (self.height, self.width)
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(*shape, 4)
        depth = np.asarray(buffer, dtype=np.float64).reshape(shape)
        return rgba, depth, np.asarray(mask, dtype=np.int32).reshape(shape)
