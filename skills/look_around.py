"""Skill B: look at one predicted truss position from around the stem.

Under a hypothesis the world model predicts where a missing truss should be. A leaf in front of
it hides it from the scan; from the side it shows. The camera visits an arc of viewpoints at the
truss height on the robot's side of the stem, each aimed at the predicted centre. If a viewpoint
is out of the arm's reach, the same azimuth is tried a little higher or lower before it is given
up and reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from skills.base import CameraRig, PlannedView, Skill, check_finite
from skills.errors import SkillError
from skills.types import Event, SkillResult, TrussDetection, Vec3


@dataclass(frozen=True)
class LookAroundConfig:
    """Parameters of Skill B (names as in ``ontology/skills.ttl``).

    Attributes:
        stem_axis: (x, y) of the stem axis, robot base frame.
        target: predicted truss centre, robot base frame.
        z_low, z_high: robot-frame height range where the truss is predicted.
        standoff: horizontal camera distance from the target (m).
        azimuths: arc of viewpoints, radians about the stem from the direction towards the robot.
        elevations: camera height offsets (m) from the target, tried in order per azimuth
            until one is reachable.
        tolerance: a truss detection within ``[z_low - tolerance, z_high + tolerance]`` and
            ``radius`` of the stem axis counts as "found".
        radius: horizontal distance (m) from the stem axis within which a detection is near it.
        fov: (horizontal, vertical) field of view (rad) of the camera: the rig's own.
        near_side: the reported ``covered_z`` is the band seen this much (m) in front of the
            target, which is narrower than at the target: conservative negative evidence.
        fragment_share: of the clusters in the predicted region, one with fewer than this share
            of the largest one's tomatoes is a fragment of it (tomatoes the clustering split off,
            seen from the side behind the others) and is not reported.
        strict_empty: a region counts as seen empty only if no tomato of no other truss was
            tracked in it, not merely no truss detected (a look whose perception leaves out
            small clusters as fragments must not claim empty where it saw part of a truss);
            off, as Algorithm 1 has it, no detection in the region is negative evidence.
    """

    stem_axis: tuple[float, float]
    target: Vec3
    z_low: float
    z_high: float
    fov: tuple[float, float]
    standoff: float = 0.40
    azimuths: tuple[float, ...] = (math.radians(-50.0), math.radians(50.0))
    elevations: tuple[float, ...] = (0.0, 0.1, 0.2, -0.1)
    tolerance: float = 0.05
    radius: float = 0.2
    near_side: float = 0.10
    fragment_share: float = 0.5
    strict_empty: bool = False


class LookAroundSkill(Skill[LookAroundConfig]):
    """Skill B executor: an arc of viewpoints around a predicted truss."""

    name = "B"

    def plan(self, config: LookAroundConfig) -> list[PlannedView]:
        """One planned view per azimuth, each with its height alternatives."""
        check_finite("LookAroundConfig", *config.stem_axis, *config.target, config.z_low,
                     config.z_high, config.standoff, *config.azimuths, *config.elevations)
        if config.z_high < config.z_low:
            raise SkillError(f"Skill B: z_high {config.z_high} is below z_low {config.z_low}")
        if not config.azimuths or not config.elevations or config.standoff <= config.near_side:
            raise SkillError("Skill B needs azimuths, elevations and a standoff beyond near_side")
        sx, sy = config.stem_axis
        tx, ty, tz = config.target
        towards_robot = math.atan2(-sy, -sx)
        views = []
        for azimuth in config.azimuths:
            angle = towards_robot + azimuth
            x = tx + config.standoff * math.cos(angle)
            y = ty + config.standoff * math.sin(angle)
            candidates = tuple(((x, y, tz + dz), config.target) for dz in config.elevations)
            views.append(PlannedView(candidates=candidates,
                                     observes=(config.standoff - config.near_side,
                                               config.fov[1] / 2)))
        return views

    def execute(self, rig: CameraRig) -> SkillResult:
        """The look, and what it can say of its region: with ``strict_empty``, where it tracked
        a tomato of no other truss (``perception.unknown_tomatoes``) but detected no truss,
        something is there - a truss seen in part, its cluster too small to count - so the look
        reports nothing as covered (no negative evidence), though it saw no truss."""
        result = super().execute(rig)
        if self.config.strict_empty and Event.NOTHING_SEEN in result.events and any(
                self._in_region(t) for t in self.perception.unknown_tomatoes()):
            return replace(result, covered_z=None, covered_bands=())
        return result

    def outcome_events(
        self, detections: tuple[TrussDetection, ...], covered_z: tuple[float, float] | None
    ) -> list[str]:
        """``found`` if a detection lies in the predicted region, else ``nothing_seen``."""
        if covered_z is None:
            return []
        return [Event.FOUND if any(self.in_region(d) for d in detections)
                else Event.NOTHING_SEEN]

    def reported(self, detections: tuple[TrussDetection, ...]) -> tuple[TrussDetection, ...]:
        """Only the detections in the predicted region: a targeted look reports the truss it
        looked for, since trusses at the edge of its views are seen partly, from the side, and
        their centroids are biased; and of those, not the fragments of a bigger one."""
        inside = [d for d in detections if self.in_region(d)]
        most = max((d.n_tomatoes for d in inside), default=0)
        return tuple(d for d in inside if d.n_tomatoes >= self.config.fragment_share * most)

    def in_region(self, detection: TrussDetection) -> bool:
        """True if ``detection`` lies near the stem within the predicted height range."""
        return self._in_region(detection.position)

    def _in_region(self, position: Vec3) -> bool:
        c = self.config
        x, y, z = position
        near = math.hypot(x - c.stem_axis[0], y - c.stem_axis[1]) <= c.radius
        return near and c.z_low - c.tolerance <= z <= c.z_high + c.tolerance
