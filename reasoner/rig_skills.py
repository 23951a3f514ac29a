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

import time
from collections.abc import Callable
from typing import Any

from pyoxigraph import NamedNode

from reasoner.records import DetectionRecord, ExecutionRecord, ViewpointRecord
from reasoner.skill_request import SkillRequest
from skills.base import CameraRig, Skill
from skills.look_around import LookAroundConfig, LookAroundSkill
from skills.perception import TrussPerception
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
        keep_images: keep every captured image (for ``--save-images``).
        tomato_slack: how many tomatoes beyond the most a truss carries a cluster may hold
            before it is split (a tomato tracked twice).
        split_merged: split such clusters; off, the perception is the design-time one.

    Attributes:
        timed: the rig, timed.
        results: every skill result, in order.
        images: every kept image, named by execution, skill and viewpoint.
        seconds: wall time spent in the skills (rig and perception).
    """

    def __init__(self, rig: CameraRig, *, keep_images: bool = False, tomato_slack: int = 2,
                 split_merged: bool = True) -> None:
        self.rig = rig
        self.tomato_slack = tomato_slack
        self.split_merged = split_merged
        self.timed = TimedRig(rig)
        self.keep_images = keep_images
        self.images: list[tuple[str, RGBDImage]] = []
        self.results: list[SkillResult] = []
        self.seconds = 0.0

    def _run(self, skill: Skill[Any], config: Any, request: SkillRequest) -> ExecutionRecord:
        start = time.perf_counter()
        skill.configure(config)
        result = skill.execute(self.timed)
        self.seconds += time.perf_counter() - start
        self.results.append(result)
        n = len(self.results)
        self.images += [(f"{n:02d}_{result.skill}_{i:02d}", im) for i, im in enumerate(result.images)]
        record = execution_record(request.skill.iri, result)
        record.parameters = {"z_low": f"{request.z_low:.3f}", "z_high": f"{request.z_high:.3f}",
                             "stem_axis": f"{request.stem_axis[0]:.3f} {request.stem_axis[1]:.3f}"}
        if request.target is not None:
            record.parameters["target"] = " ".join(f"{v:.3f}" for v in request.target)
        return record

    def _perception(self, request: SkillRequest) -> TrussPerception:
        """Perception configured from the world model: a cluster clearly beyond the tomatoes a
        truss carries is split (the slack allows a tomato tracked twice)."""
        if request.tomatoes is None or not self.split_merged:
            return TrussPerception()
        low, high = request.tomatoes
        return TrussPerception(split_above=high + self.tomato_slack, typical=(low + high) / 2)

    def scan(self, request: SkillRequest) -> ExecutionRecord:
        """Skill A over the requested region of interest."""
        config = ScanConfig(stem_axis=request.stem_axis, z_low=request.z_low,
                            z_high=request.z_high, fov=self.rig.fov())
        skill = ScanSkill(self._perception(request), keep_images=self.keep_images)
        return self._run(skill, config, request)

    def look_around(self, request: SkillRequest) -> ExecutionRecord:
        """Skill B around the requested predicted truss position."""
        assert request.target is not None
        config = LookAroundConfig(stem_axis=request.stem_axis, target=request.target,
                                  z_low=request.z_low, z_high=request.z_high, fov=self.rig.fov())
        skill = LookAroundSkill(self._perception(request), keep_images=self.keep_images)
        return self._run(skill, config, request)

    def executors(self) -> dict[str, Callable[[SkillRequest], ExecutionRecord]]:
        """The executors, by the executor names of the skill descriptions."""
        return {"scan": self.scan, "look_around": self.look_around}
