"""The contract between skills, the robot (or simulator) and whoever runs them.

A skill executor moves an eye-in-hand RGB-D camera through viewpoints, detects tomatoes in the
images, and clusters them into truss detections. It reaches the robot only through the
:class:`CameraRig` protocol, so the same executor runs on the pybullet rig (:mod:`sim.rig`), on a
duck-typed fake in the tests, or on a real arm. The values it exchanges are in :mod:`skills.types`.

A plant-frame height (as the plant model states it) becomes a robot-frame z by adding the z of
the plant's stem base (0 in the shipped scenarios); the caller does that before configuring.

Lifecycle of a :class:`Skill` (py_trees style):

1. ``__init__`` once, with the perception components (constructor injection); no robot yet.
2. ``configure(config)`` each time the skill plan selects the skill; the caller builds the plain
   config dataclass from world-model query results. Pure: plans viewpoints, never moves.
3. ``execute(rig)`` runs the planned viewpoints on the rig and returns a :class:`SkillResult`.
   An unreachable viewpoint is skipped and reported as an event; a rig that fails raises
   :class:`~skills.errors.SkillError`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar, runtime_checkable

import numpy as np
import numpy.typing as npt

from skills.errors import SkillError
from skills.types import Event, MoveResult, RGBDImage, SkillResult, TrussDetection, Vec3, Viewpoint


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

    def unknown_tomatoes(self) -> list[Vec3]:
        """The current tracks that are not tomatoes known to be other trusses'."""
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
        perception: detector, tracker and clusterer, e.g.
            :class:`skills.perception.TrussPerception`.
        keep_images: keep the captured images in the result (for reports and debugging).
    """

    name: str = "?"

    def __init__(self, perception: Perception, *, keep_images: bool = False) -> None:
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
            detections=self.reported(detections),
            events=tuple(events),
            covered_z=covered,
            covered_bands=tuple(merged),
            tomatoes=tuple(self.perception.tomatoes()),
            images=tuple(images),
        )

    def outcome_events(
        self, detections: tuple[TrussDetection, ...], covered_z: tuple[float, float] | None
    ) -> list[str]:
        """Skill-specific events after the viewpoints, from all its detections (none by default)."""
        return []

    def reported(self, detections: tuple[TrussDetection, ...]) -> tuple[TrussDetection, ...]:
        """The detections the result reports, chosen from all that were made (all by default)."""
        return detections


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
    # A rig's own SkillError passes unchanged; anything else becomes a SkillError.
    try:
        yield
    except SkillError:
        raise
    except Exception as error:
        raise SkillError(f"the rig failed to {what}: {error}") from error
