"""A duck-typed stand-in for the robot and the simulator: skill executors that see a list of
ground-truth trusses, some hidden from the front by a leaf (visible from the side)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from reasoner.records import DetectionRecord, ExecutionRecord, ViewpointRecord
from reasoner.skill_request import SkillRequest


@dataclass
class FakeTruss:
    position: tuple[float, float, float]
    hidden_from_front: bool = False
    tomatoes: int = 8


@dataclass
class FakeWorld:
    """``reach_up_to``: a look's viewpoints above this height (robot frame z) are out of reach,
    so the camera covers its requested range only up to there. ``sees_clear``: the scan reports
    each window it was asked to check (``request.clear``) seen empty where no truss, hidden or
    not, hangs in it (as the rig's depth check does: a leaf in front is no clear view)."""

    trusses: list[FakeTruss]
    reachable: bool = True
    reach_up_to: float | None = None
    sees_clear: bool = False
    calls: list[str] = field(default_factory=list)

    def scan(self, request: SkillRequest) -> ExecutionRecord:
        self.calls.append("scan")
        n = max(1, math.ceil((request.z_high - request.z_low) / 0.3))
        views = [ViewpointRecord((request.stem_axis[0] - 0.5, 0.0, request.z_low + 0.3 * i),
                                 (request.stem_axis[0], 0.0, request.z_low + 0.3 * i), True)
                 for i in range(n)]
        seen = [DetectionRecord(t.position, 0.02, t.tomatoes) for t in self.trusses
                if not t.hidden_from_front and request.z_low - 0.1 <= t.position[2] <= request.z_high + 0.1]
        record = ExecutionRecord(skill=request.skill.iri, viewpoints=views, detections=seen,
                                 events=["completed"], covered=[(request.z_low, request.z_high)])
        if self.sees_clear:
            record.empty = [heights for window, heights in request.clear
                            if not any(window.z_low <= t.position[2] <= window.z_high
                                       for t in self.trusses)]
        return record

    def look_around(self, request: SkillRequest) -> ExecutionRecord:
        self.calls.append("look_around")
        assert request.target is not None
        views = [ViewpointRecord((request.target[0] - 0.4, side * 0.3, request.target[2]),
                                 request.target, self.reachable, "" if self.reachable else "ik")
                 for side in (-1, 1)]
        top = request.z_high if self.reach_up_to is None else min(request.z_high, self.reach_up_to)
        if not self.reachable or top < request.z_low:
            return ExecutionRecord(skill=request.skill.iri, viewpoints=views,
                                   events=["unreachable_viewpoint"])
        if top < request.z_high:
            views[-1] = ViewpointRecord(views[-1].position, views[-1].look_at, False, "ik")
        seen = [DetectionRecord(t.position, 0.02, t.tomatoes) for t in self.trusses
                if abs(t.position[2] - request.target[2]) < 0.25 and t.position[2] <= top + 0.02]
        inside = any(request.z_low <= d.position[2] <= request.z_high for d in seen)
        return ExecutionRecord(skill=request.skill.iri, viewpoints=views, detections=seen,
                               events=["completed", "found" if inside else "nothing_seen"],
                               covered=[(request.z_low, top)])

    def executors(self) -> dict[str, object]:
        return {"scan": self.scan, "look_around": self.look_around}
