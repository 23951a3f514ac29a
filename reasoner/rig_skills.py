"""The skill executors of a camera rig, real or simulated.

The query machine asks for a skill with a :class:`~reasoner.skill_request.SkillRequest` (built
from world-model queries); :class:`RigSkills` turns it into the skill's own configuration, runs
Skill A or B on any :class:`skills.base.CameraRig`, and hands back an
:class:`~reasoner.records.ExecutionRecord` for the world model. :class:`TimedRig` counts the
time the rig itself takes (moving the arm, capturing images) apart from perception.

Example, on a rig that reaches nothing:
    >>> from skills.types import MoveResult
    >>> class Unreachable:
    ...     def move_camera(self, position, look_at):
    ...         return MoveResult(False, 0.0, 0.0, "out of reach")
    ...     def capture(self):
    ...         raise AssertionError("never reached")
    ...     def fov(self):
    ...         return (1.2, 0.96)
    >>> rig = TimedRig(Unreachable())
    >>> rig.move_camera((0.5, 0.0, 0.4), (0.9, 0.0, 0.4)).reached, len(rig.moves)
    (False, 1)

and what the world model records of a look that saw nothing between 0.3 and 0.5 m:
    >>> from skills.types import SkillResult
    >>> result = SkillResult("B", viewpoints=(), detections=(), events=("nothing_seen",),
    ...                      covered_z=(0.3, 0.5), covered_bands=((0.3, 0.5),))
    >>> record = execution_record(NamedNode("urn:example:skill"), result)
    >>> record.events, record.covered
    (['nothing_seen'], [(0.3, 0.5)])
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

from pyoxigraph import NamedNode

from reasoner.records import DetectionRecord, ExecutionRecord, ViewpointRecord
from reasoner.skill_request import LookOption, SkillRequest
from skills.base import CameraRig, Skill
from skills.errors import SkillError
from skills.look_around import LookAroundConfig, LookAroundSkill
from skills.perception import DetectorConfig, TomatoDetector, TrussPerception
from skills.scan import ScanConfig, ScanSkill
from skills.types import MoveResult, RGBDImage, SkillResult, Vec3


def execution_record(skill: NamedNode, result: SkillResult) -> ExecutionRecord:
    """What the world model records of one execution of ``skill``, with the height bands the
    camera covered (all that a look which saw nothing can count as empty)."""
    return ExecutionRecord(
        skill=skill,
        viewpoints=[ViewpointRecord(v.position, v.look_at, v.reached, v.reason)
                    for v in result.viewpoints],
        detections=[DetectionRecord(d.position, d.spread, d.n_tomatoes)
                    for d in result.detections],
        events=[str(e) for e in result.events],
        covered=list(result.covered_bands),
    )


class TimedRig:
    """A camera rig whose calls are timed: the seconds of each move and each capture.

    Args:
        rig: the rig to drive.
    """

    def __init__(self, rig: CameraRig) -> None:
        self.rig = rig
        self.seconds = 0.0
        self.moves: list[float] = []
        self.captures: list[float] = []

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        """The rig's move, timed."""
        start = time.perf_counter()
        try:
            return self.rig.move_camera(position, look_at)
        finally:
            self._count(self.moves, start)

    def capture(self) -> RGBDImage:
        """The rig's capture, timed."""
        start = time.perf_counter()
        try:
            return self.rig.capture()
        finally:
            self._count(self.captures, start)

    def fov(self) -> tuple[float, float]:
        """The rig's field of view."""
        return self.rig.fov()

    def _count(self, into: list[float], start: float) -> None:
        elapsed = time.perf_counter() - start
        into.append(elapsed)
        self.seconds += elapsed


class RigSkills:
    """Skill executors that run Skills A and B on a camera rig.

    Args:
        rig: the arm and camera, real or simulated.
        keep_images: keep every captured image in the skill results (for ``--save-images``
            and ``--html``).
        split_merged: split a cluster of clearly more tomatoes than a truss carries (the
            request's ``shape.tomato_tolerance`` beyond the most); off, the perception is the
            design-time one.

    What the plant model says of the trusses (``request.shape``) configures the skills: the
    tomato size sets the detector's radius range and the clustering distance, and the distance
    of a truss from the stem axis sets how near the stem a look's detection must be and the near
    side at which coverage is computed. A value the model does not state keeps the skill's own
    default.

    Attributes:
        timed: the rig, timed.
        results: every skill result, in order.
        seconds: wall time spent in the skills (rig and perception).
    """

    def __init__(self, rig: CameraRig, *, keep_images: bool = False,
                 split_merged: bool = True) -> None:
        self.rig = rig
        self.split_merged = split_merged
        self.timed = TimedRig(rig)
        self.keep_images = keep_images
        self.results: list[SkillResult] = []
        self.seconds = 0.0

    def _run(self, skill: Skill[Any], config: Any, request: SkillRequest) -> ExecutionRecord:
        start = time.perf_counter()
        skill.configure(config)
        result = skill.execute(self.timed)
        self.seconds += time.perf_counter() - start
        self.results.append(result)
        record = execution_record(request.skill.iri, result)
        record.parameters = {"z_low": f"{request.z_low:.3f}", "z_high": f"{request.z_high:.3f}",
                             "stem_axis": f"{request.stem_axis[0]:.3f} {request.stem_axis[1]:.3f}"}
        if request.target is not None:
            record.parameters["target"] = " ".join(f"{v:.3f}" for v in request.target)
        return record

    def perception(self, request: SkillRequest) -> TrussPerception:
        """Perception configured from the plant model: tomatoes of the model's size (a blob
        within 30 % of its radius range), joined into one truss when closer than its tomato
        spacing; a cluster clearly beyond the tomatoes a truss carries is split; and, for a scan
        over the model's truss windows or a look from the viewpoints the information-gain planner
        chose, one of fewer than half the fewest it carries is left out."""
        shape = request.shape
        options: dict[str, Any] = {}
        if shape.tomato_radius is not None:
            low, high = shape.tomato_radius
            options["detector"] = TomatoDetector(DetectorConfig(
                radius_range=(0.7 * low, high / 0.7), typical_radius=(low + high) / 2))
            options["known_gate"] = 2 * low
        if shape.tomato_spacing is not None:
            options["cluster_distance"] = shape.tomato_spacing
        if shape.tomatoes is not None and self.split_merged:
            fewest, most = shape.tomatoes
            options |= {"split_above": most + shape.tomato_tolerance, "typical": (fewest + most) / 2}
        if shape.tomatoes is not None and (request.bands is not None or request.views is not None):
            # the knowledge-driven scan, or a look from the viewpoints the information-gain
            # planner chose: a cluster of fewer than half the tomatoes a truss carries is a
            # fragment (at the edge of a view, or of a truss seen in part), not a truss to match
            options["min_tomatoes"] = max(2, math.ceil(shape.tomatoes[0] / 2))
        return TrussPerception(**options)

    def scan_config(self, request: SkillRequest) -> ScanConfig:
        """Skill A's configuration: the requested region, coverage computed at the nearest a
        truss centre hangs to the camera (the model's largest distance from the stem axis). A
        scan over the model's truss windows covers a tomato's radius beyond each window."""
        options: dict[str, Any] = {}
        if request.shape.radial is not None:
            options["near_side"] = request.shape.radial[1]
        if request.bands is not None and request.shape.tomato_radius is not None:
            # a window bounds where truss centres can be: beyond it, a tomato of the model's size
            options["margin"] = request.shape.tomato_radius[1]
        if request.clear and request.shape.tomato_radius is not None:
            # blocked: something nearer than the near side of a tomato hanging in the window
            options["clearance"] = request.shape.tomato_radius[1]
        return ScanConfig(stem_axis=request.stem_axis, z_low=request.z_low, z_high=request.z_high,
                          fov=self.rig.fov(), bands=request.bands,
                          windows=tuple(w for w, _ in request.clear), **options)

    def look_config(self, request: SkillRequest) -> LookAroundConfig:
        """Skill B's configuration: the predicted position and range; a detection counts as the
        truss looked for within a tomato diameter of the model's radial range (a truss seen
        partly, from the side, has its centroid off to the side by up to about that) and within
        a tomato radius of the predicted heights (which already allow for measurement error)."""
        if request.target is None:
            raise SkillError(f"{request.skill.label}: a targeted look needs a target position")
        shape = request.shape
        options: dict[str, Any] = {}
        tomato = None if shape.tomato_radius is None else shape.tomato_radius[1]
        if shape.radial is not None:
            options["near_side"] = shape.radial[1]
            if tomato is not None:
                options["radius"] = shape.radial[1] + 2 * tomato
        if tomato is not None:
            options["tolerance"] = tomato
        if request.azimuths is not None:
            options["azimuths"] = request.azimuths
        if request.elevations is not None:
            options["elevations"] = request.elevations
        if request.views is not None:
            # the information-gain planner's look leaves out fragments (perception): it claims
            # empty only where it tracked no tomato of no other truss
            options["strict_empty"] = True
        return LookAroundConfig(stem_axis=request.stem_axis, target=request.target,
                                z_low=request.z_low, z_high=request.z_high, fov=self.rig.fov(),
                                **options)

    def look_options(self, request: SkillRequest) -> list[LookOption]:
        """The viewpoint sets a targeted look at ``request`` may use: all its viewpoints
        (``arc``), each alone (``side(D)``), and each alone from the look's higher camera heights
        (``above(D)``: its reach alternatives above the target, aimed down at it), with the
        positions the camera would visit and the heights at which it would report a truss
        (geometry only: nothing moves)."""
        config = self.look_config(request)
        views = LookAroundSkill(self.perception(request)).plan(config)
        seen, half = config.standoff - config.near_side, config.fov[1] / 2
        region = (config.z_low - config.tolerance, config.z_high + config.tolerance)
        target = config.target[2]

        def band(position: Vec3) -> tuple[float, float]:
            # the heights seen a distance ``seen`` in front of a camera aimed at the target
            pitch = math.atan2(target - position[2], config.standoff)
            return (position[2] + seen * math.tan(pitch - half),
                    position[2] + seen * math.tan(pitch + half))

        def option(name: str, keep: list[int], level: int = 0,
                   elevations: tuple[float, ...] | None = None) -> LookOption:
            positions = tuple(views[i].candidates[level][0] for i in keep)
            bands = [band(p) for p in positions]
            low = max(region[0], min(b[0] for b in bands))
            high = min(region[1], max(b[1] for b in bands))
            return LookOption(name, tuple(config.azimuths[i] for i in keep), positions,
                              (low, max(low, high)), elevations)

        out = [option("arc", list(range(len(views))))]
        if len(views) > 1:
            out += [option(f"side({round(math.degrees(a))})", [i])
                    for i, a in enumerate(config.azimuths)]
        higher = [k for k, e in enumerate(config.elevations) if e > 0]
        if higher:
            up = tuple(config.elevations[k] for k in higher)
            out += [option(f"above({round(math.degrees(a))})", [i], higher[0], up)
                    for i, a in enumerate(config.azimuths)]
        return out

    def scan(self, request: SkillRequest) -> ExecutionRecord:
        """Skill A over the requested region of interest."""
        skill = ScanSkill(self.perception(request), keep_images=self.keep_images)
        record = self._run(skill, self.scan_config(request), request)
        # a known truss's window seen clear and empty: negative evidence though seen from the
        # front only, as no leaf stood there (evidence.lp counts it as a look all around)
        seen = set(self.results[-1].clear_windows)
        record.empty = [heights for window, heights in request.clear if window.name in seen]
        return record

    def look_around(self, request: SkillRequest) -> ExecutionRecord:
        """Skill B around the requested predicted truss position."""
        skill = LookAroundSkill(self.look_perception(request), keep_images=self.keep_images)
        return self._run(skill, self.look_config(request), request)

    def look_perception(self, request: SkillRequest) -> TrussPerception:
        """A look's perception: the tomatoes of the earlier executions' detections that the
        look's hypothesis matches to other trusses (``request.others``) are known to it: seen
        again at the edge of its views they are not counted with the truss it looks for (a look
        from one side at a truss sees the next one's lowest or highest tomatoes, which single
        linkage would join to it). Not so the design-time perception."""
        known = self.elsewhere(request) if self.split_merged else ()
        return dataclasses.replace(self.perception(request), known=known)

    def elsewhere(self, request: SkillRequest) -> tuple[Vec3, ...]:
        """The tomatoes of the earlier executions' detections at ``request.others``: other
        trusses' tomatoes (a detection is where the world model recorded it, to a micrometre)."""
        return tuple(t for result in self.results for d in result.detections
                     if any(math.dist(d.position, p) < 1e-6 for p in request.others)
                     for t in d.tomato_positions)

    def executors(self) -> dict[str, Callable[[SkillRequest], ExecutionRecord]]:
        """The executors, by the executor names of the skill descriptions."""
        return {"scan": self.scan, "look_around": self.look_around}
