"""The contract between skills, the robot (or simulator) and the reasoner.

A skill executor moves an eye-in-hand RGB-D camera through viewpoints, detects tomatoes in the
images, and clusters them into truss detections. It reaches the robot only through the
:class:`CameraRig` protocol, so the same executor runs on the pybullet rig (:mod:`sim.rig`), on a
duck-typed fake in the tests, or on a real arm.

Frames and units: every position is metres in the robot base frame (REP 103: x forward, z up);
heights are robot-frame z, with z = 0 at floor level. A plant-frame height (as the plant model
states it) becomes a robot-frame z by adding the z of the plant's stem base (0 in the shipped
scenarios). Camera poses are 4x4 homogeneous transforms ``T_base_camera`` of the optical frame
in the OpenCV convention (x right, y down, z along the optical axis).

Lifecycle of a :class:`Skill` (py_trees style):

1. ``__init__`` once, with the perception components (constructor injection); no robot yet.
2. ``configure(config)`` each time the skill plan selects the skill; the caller builds the plain
   config dataclass from world-model query results. Pure: plans viewpoints, never moves.
3. ``execute(rig)`` runs the planned viewpoints on the rig and returns a :class:`SkillResult`.
   An unreachable viewpoint is skipped and reported as an event; a rig that fails raises
   :class:`~reasoner.errors.SkillError`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Generic, Protocol, TypeVar, runtime_checkable

import numpy as np
import numpy.typing as npt

from reasoner.errors import HypographError, SkillError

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


@runtime_checkable
class CameraRig(Protocol):
    """An eye-in-hand RGB-D camera on an arm: the only way a skill touches the robot."""

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        """Move the camera to ``position``, optical axis towards ``look_at``, image upright.

        An unreachable pose is reported (``reached=False``), not raised; the camera then stays
        where it was.
        """
        ...

    def capture(self) -> RGBDImage:
        """Take one RGB-D image from the camera's actual pose."""
        ...

    def fov(self) -> tuple[float, float]:
        """Horizontal and vertical field of view in radians."""
        ...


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
    """

    skill: str
    viewpoints: tuple[Viewpoint, ...]
    detections: tuple[TrussDetection, ...]
    events: tuple[str, ...]
    covered_z: tuple[float, float] | None
    covered_bands: tuple[tuple[float, float], ...] = ()
    tomatoes: tuple[Vec3, ...] = ()
    images: tuple[RGBDImage, ...] = field(default=(), repr=False)

    @property
    def reached_viewpoints(self) -> int:
        """How many viewpoints were reached and imaged (what the paper counts)."""
        return sum(1 for v in self.viewpoints if v.reached)


class Perception(Protocol):
    """Turns the images of one skill execution into truss detections (see skills.perception)."""

    def reset(self) -> None:
        """Forget the tomatoes of a previous execution."""
        ...

    def add_image(self, image: RGBDImage) -> None:
        """Detect tomatoes in one image and merge them into the tracks."""
        ...

    def tomatoes(self) -> list[Vec3]:
        """The current tomato tracks."""
        ...

    def trusses(self) -> list[TrussDetection]:
        """Cluster the current tracks into truss detections."""
        ...


ConfigT = TypeVar("ConfigT")


@dataclass(frozen=True)
class PlannedView:
    """A viewpoint to try, with alternatives to try in order if it is unreachable."""

    candidates: tuple[tuple[Vec3, Vec3], ...]
    """``(position, look_at)`` pairs; the first reachable one is imaged."""
    observes: tuple[float, float]
    """Distance (m) in front of the camera at which its covered height band is computed
    (conservatively: the near side of where trusses hang), and its vertical half-FOV (rad)."""


class Skill(ABC, Generic[ConfigT]):
    """Base class of the skill executors.

    Args:
        perception: detector, tracker and clusterer; a fresh
            :class:`skills.perception.TrussPerception` if omitted.
        keep_images: keep the captured images in the result (for reports and debugging).
    """

    name: str = "?"

    def __init__(self, perception: Perception | None = None, *, keep_images: bool = False) -> None:
        if perception is None:
            from skills.perception import TrussPerception

            perception = TrussPerception()
        self.perception = perception
        self.keep_images = keep_images
        self._plan: list[PlannedView] | None = None
        self._config: ConfigT | None = None

    @property
    def config(self) -> ConfigT:
        """The configuration given to :meth:`configure`."""
        if self._config is None:
            raise SkillError(f"skill {self.name} executed before configure()")
        return self._config

    def configure(self, config: ConfigT) -> None:
        """Runs each time the skill plan selects this skill, before :meth:`execute`.

        Validates ``config`` and plans the viewpoints; it does not touch the robot.

        Raises:
            SkillError: if the configuration is impossible (e.g. a non-finite value).
        """
        plan = self.plan(config)
        self._config, self._plan = config, plan

    @abstractmethod
    def plan(self, config: ConfigT) -> list[PlannedView]:
        """The viewpoints to visit for ``config``, in order. Pure; called by configure()."""

    def planned(self) -> list[PlannedView]:
        """The viewpoints planned by the last :meth:`configure`."""
        if self._plan is None:
            raise SkillError(f"skill {self.name} executed before configure()")
        return list(self._plan)

    def execute(self, rig: CameraRig) -> SkillResult:
        """Runs after :meth:`configure`: visit the viewpoints, detect, cluster, report.

        Raises:
            SkillError: if the rig fails (an exception other than an unreachable pose).
        """
        plan = self.planned()
        self.perception.reset()
        viewpoints: list[Viewpoint] = []
        events: list[str] = []
        images: list[RGBDImage] = []
        bands: list[tuple[float, float]] = []
        for view in plan:
            reached = False
            for position, look_at in view.candidates:
                with _rig_errors("move the camera"):
                    move = rig.move_camera(position, look_at)
                viewpoints.append(Viewpoint(position, look_at, move.reached, move.reason,
                                            move.position_error, move.orientation_error))
                if not move.reached:
                    continue
                with _rig_errors("capture an image"):
                    image = rig.capture()
                self.perception.add_image(image)
                if self.keep_images:
                    images.append(image)
                bands.append(_band(image.camera_pose, view.observes))
                reached = True
                break
            if not reached:
                events.append(Event.UNREACHABLE_VIEWPOINT)
        detections = tuple(self.perception.trusses())
        merged = merge_bands(bands)
        covered = max(merged, key=lambda b: b[1] - b[0]) if merged else None
        events.extend(self.outcome_events(detections, covered))
        events.append(Event.COMPLETED)
        return SkillResult(
            skill=self.name,
            viewpoints=tuple(viewpoints),
            detections=detections,
            events=tuple(events),
            covered_z=covered,
            covered_bands=tuple(merged),
            tomatoes=tuple(self.perception.tomatoes()),
            images=tuple(images),
        )

    def outcome_events(
        self, detections: tuple[TrussDetection, ...], covered_z: tuple[float, float] | None
    ) -> list[str]:
        """Skill-specific events after the viewpoints (none by default)."""
        return []


def merge_bands(bands: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Union of height intervals as sorted, disjoint intervals."""
    merged: list[tuple[float, float]] = []
    for lo, hi in sorted(bands):
        if merged and lo <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], hi))
        else:
            merged.append((lo, hi))
    return merged


def check_finite(name: str, *values: float) -> None:
    """Raise SkillError if a configuration value is NaN or infinite."""
    if not all(math.isfinite(v) for v in values):
        raise SkillError(f"skill configuration {name} is not finite: {values}")


def _band(camera_pose: npt.NDArray[np.float64], observes: tuple[float, float]
          ) -> tuple[float, float]:
    # Heights seen at the given horizontal distance by a camera at its actual pose; the optical
    # axis may be tilted, so the band follows the pitch of the actual optical axis.
    distance, half_fov = observes
    axis = camera_pose[:3, 2]
    pitch = math.atan2(float(axis[2]), math.hypot(float(axis[0]), float(axis[1])))
    z = float(camera_pose[2, 3])
    return (z + distance * math.tan(pitch - half_fov), z + distance * math.tan(pitch + half_fov))


@contextmanager
def _rig_errors(what: str) -> Iterator[None]:
    # A rig error of our own hierarchy passes unchanged; anything else becomes a SkillError.
    try:
        yield
    except HypographError:
        raise
    except Exception as error:
        raise SkillError(f"the rig failed to {what}: {error}") from error
