"""Skill A: scan upward along the stem over a region of interest.

The world model predicts the region: from the lowest predicted truss to the highest predicted
leaf-removal level (the paper's ROI), or, knowledge-driven, only the height windows where the
plant model says trusses can be (``bands``), so a plant whose trusses hang in part of the stem is
scanned there. The camera stands on the robot's side of the stem at a fixed standoff, aims
horizontally at the stem axis, and steps upward by the vertical field of view (less an overlap),
so that the whole region is seen with as few viewpoints as possible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from skills.base import CameraRig, PlannedView, Skill, check_finite
from skills.errors import SkillError
from skills.perception import clear_samples, window_samples
from skills.types import MoveResult, RGBDImage, SkillResult, Vec3, Window


@dataclass(frozen=True)
class ScanConfig:
    """Parameters of Skill A (names as in ``ontology/skills.ttl``).

    Attributes:
        stem_axis: (x, y) of the stem axis, robot base frame.
        z_low: lowest robot-frame height to cover (the lowest predicted truss centre).
        z_high: highest robot-frame height to cover (the highest predicted leaf-removal level).
        standoff: horizontal camera distance from the stem axis (m).
        fov: (horizontal, vertical) field of view (rad) of the camera: the rig's own.
        overlap: fraction of the vertical field shared by consecutive viewpoints.
        margin: extra height (m) covered below ``z_low`` and above ``z_high``, for the tomatoes
            of a truss whose centre lies at the edge.
        near_side: how far in front of the stem axis (m) coverage is computed: a truss centre
            hangs up to about this much closer to the camera than the stem.
        bands: if given, the robot-frame height windows to cover instead of the whole
            ``[z_low, z_high]`` (each widened by ``margin``; windows that one viewpoint's band
            would bridge are covered together).
        windows: where trusses known from an earlier visit may hang: each is checked to be
            seen clear (:func:`skills.perception.clear_samples`), and one seen clear with no
            tomato tracked in it is reported seen empty (``SkillResult.clear_windows``).
        clearance: how much nearer than a window (m) the depth must be for it to count as
            blocked (about a tomato's radius: the near side of a truss's tomatoes).
    """

    stem_axis: tuple[float, float]
    z_low: float
    z_high: float
    fov: tuple[float, float]
    standoff: float = 0.40
    overlap: float = 0.2
    margin: float = 0.04
    near_side: float = 0.10
    bands: tuple[tuple[float, float], ...] | None = None
    windows: tuple[Window, ...] = ()
    clearance: float = 0.04


class ScanSkill(Skill[ScanConfig]):
    """Skill A executor: viewpoints stacked along the stem, facing it from the robot's side."""

    name = "A"

    def plan(self, config: ScanConfig) -> list[PlannedView]:
        """Viewpoints bottom-up at heights spaced by the vertical field of view."""
        check_finite("ScanConfig", *config.stem_axis, config.z_low, config.z_high,
                     config.standoff, *config.fov, config.overlap, config.margin)
        if config.z_high < config.z_low:
            raise SkillError(f"Skill A: z_high {config.z_high} is below z_low {config.z_low}")
        if not 0 <= config.overlap < 1 or config.standoff <= config.near_side:
            raise SkillError("Skill A: overlap must be in [0, 1) and standoff beyond near_side")
        sx, sy = config.stem_axis
        distance = math.hypot(sx, sy)
        if distance <= config.standoff:
            raise SkillError("Skill A: the stem is closer to the robot than the standoff")
        ux, uy = -sx / distance, -sy / distance
        seen = config.standoff - config.near_side
        half = config.fov[1] / 2
        band = 2 * seen * math.tan(half)
        step = band * (1 - config.overlap)
        heights: list[float] = []
        for low, high in _merged(config, band):
            heights += _stack(low, high, band, step)
        camera_xy = (sx + ux * config.standoff, sy + uy * config.standoff)
        views = []
        for z in heights:
            position: Vec3 = (camera_xy[0], camera_xy[1], z)
            target: Vec3 = (sx, sy, z)
            views.append(PlannedView(candidates=((position, target),), observes=(seen, half)))
        return views

    def execute(self, rig: CameraRig) -> SkillResult:
        """The scan, and which of the config's windows it saw empty: clear, with no truss
        detected and no loose tomato tracked in them."""
        watch = _Watch(rig, self.config.windows, self.config.clearance)
        result = super().execute(watch)
        clear = watch.clear
        # what may be a truss there: a detection, or a tomato no detection took (a fragment);
        # the tomatoes of a neighbour's detection may hang into the window and are not
        clustered = {t for d in result.detections for t in d.tomato_positions}
        seen = [d.position for d in result.detections]
        seen += [t for t in result.tomatoes if t not in clustered]
        empty = tuple(w.name for w in self.config.windows
                      if w.name in clear and not any(_within(p, w) for p in seen))
        return replace(result, clear_windows=empty)


class _Watch:
    """A rig whose every captured image is checked for the parts of the windows it sees clear;
    a window is seen clear when at most a tenth of it was not (seen only blocked, by a twig or
    the edge of a leaf, or just out of view at an edge: a truss there behind so little would
    still show tomatoes)."""

    BLOCKED = 0.1

    def __init__(self, rig: CameraRig, windows: tuple[Window, ...], clearance: float) -> None:
        self.rig, self.windows, self.clearance = rig, windows, clearance
        self.points = [window_samples(w) for w in windows]
        self.clear_parts = [np.zeros(len(p), dtype=bool) for p in self.points]

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        return self.rig.move_camera(position, look_at)

    def capture(self) -> RGBDImage:
        image = self.rig.capture()
        for i, points in enumerate(self.points):
            self.clear_parts[i] |= clear_samples(image, points, self.clearance)
        return image

    def fov(self) -> tuple[float, float]:
        return self.rig.fov()

    @property
    def clear(self) -> set[str]:
        """The windows seen clear."""
        return {w.name for w, clear in zip(self.windows, self.clear_parts, strict=True)
                if float((~clear).mean()) <= self.BLOCKED}


def _within(point: Vec3, window: Window) -> bool:
    """Whether a truss or tomato centre lies in ``window``: within its heights, and no farther
    from its centre than twice its half width."""
    return (window.z_low <= point[2] <= window.z_high
            and math.dist(point[:2], window.centre) <= 2 * window.half_width)


def _merged(config: ScanConfig, band: float) -> list[tuple[float, float]]:
    """The height windows to cover, widened by the margin, bottom-up; two windows closer than one
    viewpoint's band are one (the viewpoints that cover them would overlap anyway)."""
    windows = [(config.z_low, config.z_high)] if config.bands is None else sorted(config.bands)
    for lo, hi in windows:
        check_finite("ScanConfig band", lo, hi)
        if hi < lo:
            raise SkillError(f"Skill A: band {lo}..{hi} ends below where it starts")
    out: list[tuple[float, float]] = []
    for lo, hi in windows:
        lo, hi = lo - config.margin, hi + config.margin
        if out and lo - out[-1][1] < band:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def _stack(low: float, high: float, band: float, step: float) -> list[float]:
    """Viewpoint heights that cover ``[low, high]`` with bands of ``band``, ``step`` apart at
    most, spread evenly from the lowest to the highest."""
    count = max(1, math.ceil((high - low - band) / step - 1e-9) + 1)
    first = low + band / 2
    last = max(first, high - band / 2)
    if count == 1:
        return [(low + high) / 2] if high - low <= band else [first]
    return [first + (last - first) * i / (count - 1) for i in range(count)]
