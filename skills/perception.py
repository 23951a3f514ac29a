"""Tomato detection in RGB-D images, and the truss perception pipeline of the skills.

The detector sees only what a real camera gives: a colour image, a depth image, intrinsics and
the camera pose. It segments red pixels, separates touching tomatoes (at depth discontinuities,
and at distance-transform peaks when they are side by side), and back-projects each blob into the
robot frame, pushing the visible surface point back by the sphere radius to get the centre.
:class:`TrussPerception` then tracks tomatoes across viewpoints and clusters them into trusses
(the approach of reference [14] of the paper). Its faults are the real ones: a mostly hidden
tomato is missed, two trusses whose tomatoes come close merge, a stray red blob can become a
truss.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from skills.clustering import cluster_trusses
from skills.tracking import TomatoTracker
from skills.types import RGBDImage, TrussDetection, Vec3, Window

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class DetectorConfig:
    """Thresholds of the tomato detector.

    Attributes:
        red_ratio: a tomato pixel's red exceeds green and blue by this factor.
        min_red: and its red channel is at least this bright (0-255).
        min_pixels: smallest blob kept, in pixels of a 320x240 image (scaled with image size).
        depth_edge: depth jump (m) between neighbouring pixels that separates two objects.
        radius_range: plausible tomato radius (m); blobs outside it are rejected.
        depth_range: plausible distance (m) of a tomato from the camera.
        typical_radius: tomato radius (m) used to decide when a blob holds several tomatoes.
    """

    red_ratio: float = 1.8
    min_red: int = 70
    min_pixels: int = 40
    depth_edge: float = 0.012
    radius_range: tuple[float, float] = (0.014, 0.05)
    depth_range: tuple[float, float] = (0.12, 1.6)
    typical_radius: float = 0.0275


@dataclass(frozen=True)
class TomatoObservation:
    """One tomato seen in one image.

    Attributes:
        position: estimated sphere centre, robot base frame.
        radius: estimated radius (m).
        pixels: size of its blob in pixels.
        depth: camera-frame depth (m) of its visible surface.
    """

    position: Vec3
    radius: float
    pixels: int
    depth: float


class TomatoDetector:
    """Finds tomatoes in one RGB-D image.

    Args:
        config: the detector's thresholds.
    """

    def __init__(self, config: DetectorConfig | None = None) -> None:
        self.config = config or DetectorConfig()

    def red_mask(self, rgb: npt.NDArray[np.uint8]) -> BoolArray:
        """Pixels whose colour is tomato red."""
        c = self.config
        r, g, b = (rgb[:, :, i].astype(np.float64) for i in range(3))
        mask: BoolArray = (r >= c.min_red) & (r > c.red_ratio * g) & (r > c.red_ratio * b)
        return mask

    def detect(self, image: RGBDImage) -> list[TomatoObservation]:
        """The tomatoes in ``image``, ordered by blob size (largest first)."""
        c = self.config
        k = image.intrinsics
        depth = np.where(np.isfinite(image.depth) & (image.depth > c.depth_range[0])
                         & (image.depth < c.depth_range[1]), image.depth, np.nan)
        depth = fill_holes(depth)
        mask = self.red_mask(image.rgb) & ~_depth_edges(depth, c.depth_edge)
        labels, _ = ndimage.label(mask)
        scale = (k.width * k.height) / (320 * 240)
        min_pixels = max(4, round(c.min_pixels * scale))
        focal = 0.5 * (k.fx + k.fy)
        found: list[TomatoObservation] = []
        for index, box in enumerate(ndimage.find_objects(labels), start=1):
            if box is None:
                continue
            blob = labels[box] == index
            if int(blob.sum()) < min_pixels:
                continue
            for part in _split(blob, depth[box], focal * c.typical_radius):
                observation = self._observe(part, box, depth, image, min_pixels)
                if observation is not None:
                    found.append(observation)
        return sorted(found, key=lambda o: -o.pixels)

    def _observe(self, part: BoolArray, box: tuple[slice, slice], depth: FloatArray,
                 image: RGBDImage, min_pixels: int) -> TomatoObservation | None:
        c = self.config
        k = image.intrinsics
        pixels = int(part.sum())
        values = depth[box][part]
        values = values[np.isfinite(values)]
        if pixels < min_pixels or values.size < max(3, pixels // 4):
            return None
        rows, cols = np.nonzero(part)
        v = float(rows.mean()) + box[0].start
        u = float(cols.mean()) + box[1].start
        surface = float(np.percentile(values, 15))
        inscribed = float(ndimage.distance_transform_edt(np.pad(part, 1)).max())
        radius_px = max(inscribed, math.sqrt(pixels / math.pi) * 0.9)
        radius = radius_px * surface / (0.5 * (k.fx + k.fy))
        if not c.radius_range[0] <= radius <= c.radius_range[1]:
            return None
        ray = np.array([(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0])
        point = ray * surface + radius * ray / np.linalg.norm(ray)
        pose = image.camera_pose
        centre = pose[:3, :3] @ point + pose[:3, 3]
        return TomatoObservation((float(centre[0]), float(centre[1]), float(centre[2])),
                                 radius, pixels, surface)


@dataclass
class TrussPerception:
    """Detector, tracker and clusterer of one skill execution (implements Perception).

    Attributes:
        detector: finds tomatoes per image.
        track_gate: tomato observations closer than this (m) are one tomato.
        cluster_distance: single-linkage distance (m) that joins tomatoes into one truss.
        min_tomatoes: fewest tomatoes that make a truss.
        split_above: a cluster of more tomatoes is two trusses merged and is split (configured
            from the world model's tomatoes per truss; None: never split).
        typical: tomatoes of a typical truss, for how many parts a merged cluster has.
        known: tomatoes an earlier execution saw on other trusses: tracked and clustered, but
            left out of the trusses (``cluster_trusses``'s ``known``).
        known_gate: a track this near a known tomato is that tomato (two tomatoes never come
            closer than the smallest one's diameter).
    """

    detector: TomatoDetector = field(default_factory=TomatoDetector)
    track_gate: float = 0.03
    cluster_distance: float = 0.085
    min_tomatoes: int = 2
    split_above: int | None = None
    typical: float | None = None
    known: tuple[Vec3, ...] = ()
    known_gate: float = 0.04
    _tracker: TomatoTracker = field(init=False)

    def __post_init__(self) -> None:
        self._tracker = TomatoTracker(self.track_gate)

    def reset(self) -> None:
        """Forget all tracks (a new skill execution starts)."""
        self._tracker = TomatoTracker(self.track_gate)

    def add_image(self, image: RGBDImage) -> None:
        """Detect the tomatoes in ``image`` and merge them into the tracks."""
        self._tracker.update(self.detector.detect(image))

    def tomatoes(self) -> list[Vec3]:
        """Centres of the current tomato tracks."""
        return [t.position for t in self._tracker.tracks()]

    def unknown_tomatoes(self) -> list[Vec3]:
        """The tracks that are not a tomato known to be another truss's (within ``known_gate``
        of one of ``known``)."""
        return [t for t in self.tomatoes()
                if not any(math.dist(t, k) < self.known_gate for k in self.known)]

    def trusses(self) -> list[TrussDetection]:
        """The tracks clustered into truss detections."""
        return cluster_trusses(self.tomatoes(), distance=self.cluster_distance,
                               min_tomatoes=self.min_tomatoes, split_above=self.split_above,
                               typical=self.typical, known=self.known,
                               gate=self.known_gate)


def window_samples(window: Window, step: float = 0.02) -> FloatArray:
    """Points of ``window`` to check, every ``step`` (m): on the vertical patch through its
    centre that faces the robot base (where a camera beside the robot looks from), bottom-up
    in columns from one side to the other."""
    norm = math.hypot(*window.centre)
    across = (-window.centre[1] / norm, window.centre[0] / norm) if norm else (0.0, 1.0)
    lateral = np.arange(-window.half_width, window.half_width + 1e-9, step)
    heights = np.arange(window.z_low, window.z_high + 1e-9, step)
    return np.array([(window.centre[0] + a * across[0], window.centre[1] + a * across[1], z)
                     for a in lateral for z in heights])


def clear_samples(image: RGBDImage, points: FloatArray, clearance: float) -> BoolArray:
    """Which ``points`` (robot frame) ``image`` sees clear: they lie in the image, and the
    depth at their pixel reaches them - nothing nearer than ``clearance`` in front, such as a
    leaf that could hide a truss hanging there. A pixel with no depth return saw free space."""
    pose = image.camera_pose
    camera = (points - pose[:3, 3]) @ pose[:3, :3]
    k = image.intrinsics
    ahead = camera[:, 2] > 0.0
    z = np.where(ahead, camera[:, 2], 1.0)
    u = np.round(k.fx * camera[:, 0] / z + k.cx).astype(int)
    v = np.round(k.fy * camera[:, 1] / z + k.cy).astype(int)
    seen = ahead & (u >= 0) & (u < k.width) & (v >= 0) & (v < k.height)
    u, v = np.where(seen, u, 0), np.where(seen, v, 0)
    depth = image.depth[v, u]
    with np.errstate(invalid="ignore"):
        nearer = np.isfinite(depth) & (depth > 0.0) & (depth < z - clearance)
    clear: BoolArray = seen & ~nearer
    return clear


def fill_holes(depth: FloatArray) -> FloatArray:
    """``depth`` (NaN: no return) with each NaN pixel that most of its 3x3 neighbourhood sees
    given the median of that neighbourhood, no return counting as 0: what
    ``where(isnan(depth) & (smooth > 0), smooth, depth)`` gives for ``smooth`` the 3x3 median
    filter of ``depth`` with NaN as 0 (scipy's ``median_filter``, edges reflected), computed at
    those pixels only. A median of nine is above 0 exactly when five or more of them are, and
    most pixels of a frame are not holes, so the full filter (a third of a frame's detection)
    is not needed."""
    valid = ~np.isnan(depth)
    # how many of each pixel's 3x3 neighbourhood see, by rows then by columns; beyond the edge
    # the edge pixel repeats, as scipy's reflection gives for a 3x3 window
    around = np.pad(valid.view(np.uint8), 1, mode="edge")
    by_rows = around[:-2] + around[1:-1] + around[2:]
    counts = by_rows[:, :-2] + by_rows[:, 1:-1] + by_rows[:, 2:]
    r, c = np.nonzero(~valid & (counts >= 5))
    if r.size == 0:
        return depth
    rows, cols = depth.shape
    near_r = np.clip(r[:, None] + np.array([-1, -1, -1, 0, 0, 0, 1, 1, 1]), 0, rows - 1)
    near_c = np.clip(c[:, None] + np.array([-1, 0, 1, -1, 0, 1, -1, 0, 1]), 0, cols - 1)
    window = np.nan_to_num(depth[near_r, near_c], nan=0.0)
    filled = depth.copy()
    filled[r, c] = np.partition(window, 4, axis=1)[:, 4]
    return filled


def _depth_edges(depth: FloatArray, jump: float) -> BoolArray:
    # Mark the far pixel of every neighbouring pair whose depths differ by more than ``jump``;
    # the near object keeps its pixels. NaN (no return) never makes an edge.
    edges = np.zeros(depth.shape, dtype=bool)
    with np.errstate(invalid="ignore"):
        for a, b, at_a, at_b in ((depth[:-1, :], depth[1:, :], edges[:-1, :], edges[1:, :]),
                                 (depth[:, :-1], depth[:, 1:], edges[:, :-1], edges[:, 1:])):
            step = b - a
            at_b |= step > jump
            at_a |= -step > jump
    return edges


def _split(blob: BoolArray, depth: FloatArray, radius_at_1m: float) -> list[BoolArray]:
    # One blob may hold several side-by-side tomatoes: split it at the peaks of its distance
    # transform, each pixel going to the peak whose inscribed circle it is closest to.
    values = depth[blob]
    values = values[np.isfinite(values)]
    if values.size == 0:
        return [blob]
    expected = radius_at_1m / float(np.median(values))
    if blob.sum() < 1.6 * math.pi * expected**2:
        return [blob]
    distance = ndimage.distance_transform_edt(np.pad(blob, 1))[1:-1, 1:-1]
    size = max(3, int(expected))
    peaks = (distance == ndimage.maximum_filter(distance, size=size)) & (distance >= 0.45 * expected)
    labels, count = ndimage.label(peaks)
    if count <= 1:
        return [blob]
    centres = np.array(ndimage.center_of_mass(peaks, labels, range(1, count + 1)))
    strength = np.array(ndimage.maximum(distance, labels, range(1, count + 1)))
    keep: list[int] = []
    for i in np.argsort(-strength):
        if all(np.hypot(*(centres[i] - centres[j])) > 0.9 * max(strength[i], strength[j])
               for j in keep):
            keep.append(int(i))
    if len(keep) <= 1:
        return [blob]
    rows, cols = np.nonzero(blob)
    points = np.column_stack([rows, cols]).astype(np.float64)
    cost = np.stack([np.hypot(*(points - centres[i]).T) - strength[i] for i in keep])
    owner = np.argmin(cost, axis=0)
    parts = []
    for n in range(len(keep)):
        part = np.zeros_like(blob)
        part[rows[owner == n], cols[owner == n]] = True
        parts.append(part)
    return parts
