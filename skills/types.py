"""The plain value types that skills, rigs and their callers exchange.

Frames and units: every position is metres in the robot base frame (REP 103: x forward, z up);
heights are robot-frame z, with z = 0 at floor level. Camera poses are 4x4 homogeneous
transforms ``T_base_camera`` of the optical frame in the OpenCV convention (x right, y down,
z along the optical axis). The contract that uses these types is in :mod:`skills.base`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
import numpy.typing as npt

Vec3 = tuple[float, float, float]
"""A point or vector in metres, robot base frame unless stated otherwise."""


class Event(StrEnum):
    """Skill events; plain strings in JSON (``Event.FOUND == "found"``)."""

    COMPLETED = "completed"
    """Every planned viewpoint was attempted (reached or reported unreachable)."""
    UNREACHABLE_VIEWPOINT = "unreachable_viewpoint"
    """One viewpoint could not be reached; one event per skipped viewpoint."""
    NOTHING_SEEN = "nothing_seen"
    """Skill B saw no truss in the predicted region (negative evidence if it looked)."""
    FOUND = "found"
    """Skill B saw a truss in the predicted region."""


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of an image in pixels (OpenCV convention, origin top-left)."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def fov(self) -> tuple[float, float]:
        """Horizontal and vertical field of view in radians."""
        return (2.0 * math.atan(self.width / (2.0 * self.fx)),
                2.0 * math.atan(self.height / (2.0 * self.fy)))


@dataclass(frozen=True, eq=False)
class RGBDImage:
    """One registered colour and depth image with the camera pose it was taken from.

    Attributes:
        rgb: HxWx3 ``uint8`` colour image.
        depth: HxW depth along the optical axis in metres; 0 or NaN where there is no return.
        intrinsics: the pinhole model of both images.
        camera_pose: 4x4 ``T_base_camera`` of the optical frame (x right, y down, z forward).
    """

    rgb: npt.NDArray[np.uint8]
    depth: npt.NDArray[np.float64]
    intrinsics: Intrinsics
    camera_pose: npt.NDArray[np.float64]


@dataclass(frozen=True)
class MoveResult:
    """What a rig reports after being asked to move the camera.

    Attributes:
        reached: True if the camera is at the requested pose within the rig's tolerance.
        position_error: distance (m) between the requested and the achieved camera position.
        orientation_error: angle (rad) between the requested and the achieved orientation.
        reason: empty when reached, else a short human-readable reason.
    """

    reached: bool
    position_error: float
    orientation_error: float
    reason: str = ""


@dataclass(frozen=True)
class Viewpoint:
    """One viewpoint a skill tried: where, towards what, and whether the rig got there."""

    position: Vec3
    look_at: Vec3
    reached: bool
    reason: str = ""
    position_error: float = 0.0
    orientation_error: float = 0.0


@dataclass(frozen=True)
class Window:
    """Where a truss may hang, for a scan to check that it sees there clear (robot frame, m).

    Attributes:
        name: how the caller names it (handed back in ``SkillResult.clear_windows``).
        centre: (x, y) of the truss's last known position.
        z_low, z_high: the heights its tomatoes may span.
        half_width: how far to either side of ``centre`` (across the view) the check reaches.
    """

    name: str
    centre: tuple[float, float]
    z_low: float
    z_high: float
    half_width: float


@dataclass(frozen=True)
class TrussDetection:
    """A cluster of tracked tomatoes believed to be one truss.

    Attributes:
        position: centroid of its tomatoes, robot base frame.
        spread: RMS distance of its tomatoes from the centroid (m); a measure of its size.
        n_tomatoes: number of tomato tracks in the cluster.
        tomato_positions: the tomato centres, robot base frame.
    """

    position: Vec3
    spread: float
    n_tomatoes: int
    tomato_positions: tuple[Vec3, ...]


@dataclass(frozen=True, eq=False)
class SkillResult:
    """Everything one skill execution measured.

    Attributes:
        skill: the skill's name ("A" for the scan, "B" for the look-around).
        viewpoints: every viewpoint tried, in order, reached or not (including the height
            alternatives Skill B tries before it gives an azimuth up); count the reached ones
            with :attr:`reached_viewpoints`.
        detections: the truss detections of this execution (its own images only).
        events: :class:`Event` values: one ``unreachable_viewpoint`` per planned view given
            up, then Skill B's ``found`` or ``nothing_seen`` (only if a viewpoint was
            reached), then ``completed``.
        covered_z: robot-frame height band ``(lo, hi)`` that the reached viewpoints observed
            near the stem (conservative); the widest contiguous band if there were gaps;
            ``None`` if no viewpoint was reached.
        covered_bands: all contiguous observed height bands, sorted.
        tomatoes: all tomato tracks (centres) of this execution, clustered or not.
        images: the captured images, if the skill was asked to keep them.
        clear_windows: the names of the windows a scan was asked to check (``ScanConfig``)
            that some viewpoint saw clear (the depth at their pixels reaches them: nothing
            nearer that could hide a truss) and in which no tomato was tracked: seen empty.
    """

    skill: str
    viewpoints: tuple[Viewpoint, ...]
    detections: tuple[TrussDetection, ...]
    events: tuple[str, ...]
    covered_z: tuple[float, float] | None
    covered_bands: tuple[tuple[float, float], ...] = ()
    tomatoes: tuple[Vec3, ...] = ()
    images: tuple[RGBDImage, ...] = field(default=(), repr=False)
    clear_windows: tuple[str, ...] = ()

    @property
    def reached_viewpoints(self) -> int:
        """How many viewpoints were reached and imaged (what the paper counts)."""
        return sum(1 for v in self.viewpoints if v.reached)

