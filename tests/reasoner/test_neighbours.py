"""Neighbour evidence in the world model: recorded in the neighbour's plant frame, taken in by
the neighbour's next task in that task's robot frame, after the base has moved."""

from __future__ import annotations

import time

import pytest
from pyoxigraph import NamedNode

from reasoner.world_model import WorldModel
from reasoner.world_model.neighbours import Evidence

RUN = "https://w3id.org/hypograph/run/"


def test_evidence_is_brought_through_the_plant_frame_when_the_base_has_moved() -> None:
    wm = WorldModel()
    wm.load_plant("three_truss", "a")
    wm.load_plant("three_truss", "b")
    # visit of b: a stands 0.35 m to the right; a detection of a's truss at (0.95, -0.27, 0.40)
    wm.set_plant_pose("b", [0.95, 0.0, 0.0])
    wm.set_plant_pose("a", [0.95, -0.35, 0.0])
    task_b = wm.start_task("b")
    seen = NamedNode(RUN + "x/detection/1")
    in_a = wm.to_plant_frame("a", (0.95, -0.27, 0.40))
    assert in_a == pytest.approx((0.0, 0.08, 0.40))
    (iri,) = wm.record_evidence(task_b, NamedNode(RUN + "x/family/1"), [(Evidence(
        seen, "a", seen, in_a, 8, 0.03, (NamedNode("https://w3id.org/hypograph/plant/a/truss1"),)),
        NamedNode(RUN + "x/execution/1"))])
    # the base moves on to a: a is now straight ahead; b's evidence lands 8 cm to a's left
    wm.set_plant_pose("a", [0.97, 0.0, 0.0])
    task_a = wm.start_task("a")
    (stored,) = wm.evidence_for(task_a, "a")
    assert (stored.iri, stored.detection, stored.tomatoes) == (iri, seen, 8)
    assert stored.position == pytest.approx(in_a) and len(stored.trusses) == 1
    (taken,) = wm.take_in_evidence(task_a, "a")
    (detection,) = wm.detections(task_a)
    assert detection.iri == taken and detection.tomatoes == 8
    assert detection.position == pytest.approx((0.97, 0.08, 0.40))
    # a task on b takes in nothing; a's next task does not take it in again: task_a has seen a
    # since the evidence was recorded (nothing is deleted: the evidence graph stays)
    assert wm.take_in_evidence(wm.start_task("b"), "b") == []
    time.sleep(0.002)  # task start times are milliseconds
    assert wm.take_in_evidence(wm.start_task("a"), "a") == []
    assert wm.has_graph(iri)
