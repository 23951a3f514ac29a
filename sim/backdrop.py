"""The floor and the far wall, drawn into the camera's images by ray casting.

pybullet's CPU renderer walks every pixel of a triangle's screen bounding box, so the floor and
the wall, which fill most of every frame, cost about 60 % of a frame. They are two axis-aligned
rectangles seen from inside the room they bound, so each pixel's ray meets them where a plane
equation says: the rig hides their bodies from the renderer (alpha 0) and :meth:`Backdrop.draw`
writes, wherever a rectangle is nearer than what the renderer drew, the renderer's depth-buffer
value for it and the colour the renderer gives that face under the camera's fixed light. The
result is the renderer's image to float precision in depth (its own float32 arithmetic differs
by a few micrometres at 3 m) and in colour exactly (``tests/sim/test_backdrop.py`` compares
them on several poses).

Only two faces can be seen from inside the room: the floor's top and the wall's front; every
other face of the two boxes faces away from a camera between them (back faces are culled), so
a camera outside the room is refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skills.errors import SkillError

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Face:
    """An axis-aligned rectangle facing the room.

    Attributes:
        axis: the world axis (0 x, 1 y, 2 z) the face is perpendicular to.
        offset: the face's coordinate on ``axis`` (m).
        bounds: per world axis, the ``(low, high)`` extent of the face (m); ``axis``'s unused.
        color: the RGB the renderer draws this face with (its colour shaded by the light).
        body: the pybullet body the face belongs to, for segmentation masks.
    """

    axis: int
    offset: float
    bounds: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
    color: tuple[int, int, int]
    body: int


@dataclass(frozen=True)
class Backdrop:
    """Faces drawn by ray casting, in drawing order (a later face wins a tie, as a body built
    later does in the renderer), all facing the box ``room`` the camera must be in."""

    faces: tuple[Face, ...]
    room: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]

    def draw(self, pose: FloatArray, focal: float, near: float, far: float,
             rgba: npt.NDArray[np.uint8], buffer: FloatArray,
             mask: npt.NDArray[np.int32] | None = None) -> None:
        """Draw the faces into a frame the renderer drew from ``pose`` without them, in place.

        Args:
            pose: 4x4 camera pose (OpenCV optical frame) the frame was rendered from.
            focal: focal length in pixels; near, far: the renderer's clipping planes (m).
            rgba: HxWx4 colour, C-contiguous; buffer: HxW depth-buffer values (0 near, 1 far);
            mask: HxW body ids, if the frame has a segmentation mask.

        Raises:
            SkillError: if the camera is outside the room, where other faces would show.
        """
        eye = pose[:3, 3]
        if not all(low < e < high for e, (low, high) in zip(eye, self.room, strict=True)):
            raise SkillError(f"camera at {np.round(eye, 3).tolist()} is outside the room "
                             "whose floor and wall the backdrop draws")
        height, width = buffer.shape
        # The renderer samples pixel (row r, column c) at normalised device coordinates
        # (2c/W - 1, 1 - 2(H - 1 - r)/H): the ray's optical-frame slope per column and row.
        right = (np.arange(width) - width / 2) / focal
        down = (np.arange(height) - (height / 2 - 1)) / focal
        rotation = pose[:3, :3]  # world ray of a pixel: rotation @ (right, down, 1)
        scale = far / (far - near)
        value = np.full(buffer.shape, 2.0)  # beyond the far plane (1): no face
        drawn = np.zeros(buffer.shape, dtype=np.intp)  # index of the nearest face
        for index, face in enumerate(self.faces):
            # The depth t to the face's plane is D / q, q the ray's component along the
            # axis; the depth-buffer value scale * (1 - near / t) is then affine in (right,
            # down); t < near (clipped) gives a value below 0, t beyond far or behind the
            # camera one above 1, which no drawn pixel's value exceeds.
            a = face.axis
            distance = face.offset - eye[a]
            ratio = scale * near / distance
            face_value = np.add.outer(scale - ratio * (rotation[a, 1] * down + rotation[a, 2]),
                                      -ratio * rotation[a, 0] * right)
            # a later face wins a tie, as a later body does in the renderer's depth test
            inside = (face_value >= 0.0) & (face_value <= value)
            for k in range(3):
                if k == a:
                    continue
                # the hit e_k + t * ray_k within low..high: ray_k - (bound - e_k) q / D
                # against 0 (t > 0), again affine in (right, down)
                for bound, sign in zip(face.bounds[k], (1.0, -1.0), strict=True):
                    c = (bound - eye[k]) / distance
                    coefficients = sign * (rotation[k] - c * rotation[a])
                    inside &= (coefficients[0] * right)[None, :] >= \
                        -(coefficients[1] * down + coefficients[2])[:, None]
            np.copyto(value, face_value, where=inside)
            if index:
                np.copyto(drawn, index, where=inside)
        # in the renderer's float32; nearer than what it drew: the face shows
        value32 = value.astype(np.float32)
        shown = value32 < buffer
        np.minimum(buffer, value32, out=buffer)
        colors = np.array([(*face.color, 255) for face in self.faces], dtype=np.uint8)
        pixels = rgba.view(np.uint32)[:, :, 0]
        np.copyto(pixels, colors.view(np.uint32)[:, 0][drawn], where=shown)
        if mask is not None:
            bodies = np.array([face.body for face in self.faces], dtype=mask.dtype)
            np.copyto(mask, bodies[drawn], where=shown)
