"""What the world model writes, checked on the quads alone (no store): which graph each record
lands in and which nodes it names."""

from __future__ import annotations

import datetime as dt
import math
import re

import pyoxigraph as ox
import pytest
from pyoxigraph import Literal, NamedNode, Quad

from reasoner.errors import MeasurementError
from reasoner.records import DetectionRecord, ExecutionRecord, HypothesisRecord, ViewpointRecord
from reasoner.vocabulary import (
    HG,
    HYPOTHESIS_INDEX_GRAPH,
    PROV,
    RDF_TYPE,
    ROBOT_FRAME,
    SOSA,
    XSD_DATETIME,
    localisation_graph,
)
from reasoner.world_model.frames import pose_quads, pose_values
from reasoner.world_model.hypotheses import (
    conclusion_quads,
    decision_quads,
    family_quads,
    refutation_iri,
    refutation_quads,
)
from reasoner.world_model.measurements import check_execution, execution_quads
from reasoner.world_model.terms import now

RUN = "https://w3id.org/hypograph/run/t0"
TASK = NamedNode(RUN)
SKILL = NamedNode("https://w3id.org/hypograph/skill/a")
TRUSS = {n: NamedNode(f"https://w3id.org/hypograph/plant/p/truss{n}") for n in (1, 2, 3)}
NOW = Literal("2024-01-01T00:00:00+00:00", datatype=XSD_DATETIME)


def _objects(quads: list[Quad], subject: NamedNode, predicate: NamedNode) -> list[ox.Term]:
    return [q.object for q in quads if q.subject == subject and q.predicate == predicate]


def test_an_execution_with_one_detection_is_a_sosa_observation_in_its_own_graph() -> None:
    execution, detection = NamedNode(f"{RUN}/execution/1"), NamedNode(f"{RUN}/detection/1")
    record = ExecutionRecord(SKILL, viewpoints=[ViewpointRecord((0.4, 0.0, 0.5), (0.9, 0, 0.5), True)],
                             detections=[DetectionRecord((0.88, 0.02, 0.6), 0.03, 7)],
                             events=["completed"])
    quads = execution_quads(TASK, execution, 1, record, NOW, detections=[(detection, 1)])
    assert {q.graph_name for q in quads} == {execution}, "everything in the execution's graph"
    assert SOSA.Observation in _objects(quads, detection, RDF_TYPE)
    assert _objects(quads, detection, PROV.wasGeneratedBy) == [execution]
    (result,) = _objects(quads, detection, SOSA.hasResult)
    assert isinstance(result, NamedNode)
    assert _objects(quads, result, HG.source) == [ROBOT_FRAME]
    assert [float(_objects(quads, result, p)[0].value) for p in (HG.x, HG.y, HG.z)] == [0.88, 0.02, 0.6]
    assert _objects(quads, execution, HG.partOfTask) == [TASK]


def test_an_execution_needs_one_iri_per_detection() -> None:
    record = ExecutionRecord(SKILL, detections=[DetectionRecord((0.9, 0, 0.5), 0.02, 5)])
    with pytest.raises(ValueError):
        execution_quads(TASK, NamedNode(f"{RUN}/execution/1"), 1, record, NOW)


def test_a_detection_beyond_the_robot_frame_is_rejected_before_writing() -> None:
    record = ExecutionRecord(SKILL, detections=[DetectionRecord((30.0, 0, 0.5), 0.02, 5)])
    with pytest.raises(MeasurementError, match="outside the robot frame"):
        check_execution(record, max_extent=10.0)


def test_a_refutation_names_the_hypothesis_the_region_and_the_execution() -> None:
    hypothesis = NamedNode(f"{RUN}/family/1/hypothesis/2")
    execution = NamedNode(f"{RUN}/execution/3")
    region = NamedNode(f"{RUN}/execution/3/region")
    quads = refutation_quads(hypothesis, truss=TRUSS[3], region=region, execution=execution)
    refutation = refutation_iri(hypothesis, execution)
    assert refutation == NamedNode(f"{hypothesis.value}/refutation/3")
    assert {q.graph_name for q in quads} == {HYPOTHESIS_INDEX_GRAPH}
    assert _objects(quads, refutation, HG.refutes) == [hypothesis]
    assert _objects(quads, refutation, HG.evidence) == [region]
    assert _objects(quads, refutation, HG.forObject) == [TRUSS[3]]
    assert _objects(quads, refutation, PROV.wasDerivedFrom) == [execution]
    assert _objects(quads, hypothesis, PROV.wasInvalidatedBy) == [execution]


def test_the_refutation_iri_does_not_depend_on_the_region_iri() -> None:
    hypothesis = NamedNode(f"{RUN}/family/1/hypothesis/1")
    execution = NamedNode(f"{RUN}/execution/4")
    a = refutation_quads(hypothesis, truss=TRUSS[1], region=NamedNode("urn:x:anything"),
                         execution=execution)
    assert a[0].subject == refutation_iri(hypothesis, execution)


def test_each_hypothesis_of_a_family_holds_its_associations_in_its_own_graph() -> None:
    family = NamedNode(f"{RUN}/family/1")
    d1, d2 = NamedNode(f"{RUN}/detection/1"), NamedNode(f"{RUN}/detection/2")
    quads = family_quads(TASK, family, 1, [
        HypothesisRecord({d1: TRUSS[1]}, outliers=(d2,), predictions={TRUSS[2]: (0.5, 0.6)}),
        HypothesisRecord({d1: TRUSS[2], d2: TRUSS[3]}),
    ], derived_from=[d1, d2])
    h1, h2 = (NamedNode(f"{family.value}/hypothesis/{i}") for i in (1, 2))
    in_h1 = [q for q in quads if q.graph_name == h1]
    assert {q.object for q in in_h1 if q.predicate == HG.object} == {TRUSS[1]}
    assert Quad(d2, RDF_TYPE, HG.Outlier, h1) in in_h1
    assert {q.object for q in quads if q.graph_name == h2 and q.predicate == HG.object} == {
        TRUSS[2], TRUSS[3]}
    index = [q for q in quads if q.graph_name == HYPOTHESIS_INDEX_GRAPH]
    assert Quad(h2, HG.inFamily, family, HYPOTHESIS_INDEX_GRAPH) in index
    assert _objects(index, family, PROV.wasGeneratedBy) == [TASK], "no decision: the task"


def test_a_conclusion_anchors_each_association_and_ends_the_task() -> None:
    hypothesis, d1 = NamedNode(f"{RUN}/family/1/hypothesis/1"), NamedNode(f"{RUN}/detection/1")
    decision = NamedNode(f"{RUN}/decision/5")
    quads = conclusion_quads(TASK, hypothesis, {d1: TRUSS[1]}, NOW, decision=decision)
    conclusion = NamedNode(f"{RUN}/conclusion")
    assert _objects(quads, conclusion, HG.confirms) == [hypothesis]
    assert _objects(quads, conclusion, PROV.wasGeneratedBy) == [decision]
    (anchor,) = _objects(quads, conclusion, HG.anchoredAt)
    assert isinstance(anchor, NamedNode)
    assert _objects(quads, anchor, HG.detection) == [d1]
    assert _objects(quads, TASK, PROV.endedAtTime) == [NOW]


def test_a_decision_records_its_rules_atoms_and_queries() -> None:
    decision = NamedNode(f"{RUN}/decision/1")
    quads = decision_quads(TASK, decision, 1, NOW, rule_files=["decide.lp"], atoms=["done"],
                           queries=["select_trusses"], status="done")
    assert _objects(quads, decision, HG.ruleFile) == [Literal("decide.lp")]
    assert _objects(quads, decision, HG.derivedAtom) == [Literal("done")]
    assert _objects(quads, decision, HG.status) == [Literal("done")]


def test_the_plant_pose_is_one_connection_from_the_robot_frame_in_the_localisation_graph() -> None:
    frame = NamedNode("https://w3id.org/hypograph/plant/p/frame")
    quads = pose_quads("p", frame, pose_values([0.95, 0.1], math.pi / 2), math.pi / 2)
    assert {q.graph_name for q in quads} == {localisation_graph("p")}
    (pose,) = {q.subject for q in quads if q.predicate == HG.target}
    assert _objects(quads, pose, HG.source) == [ROBOT_FRAME]
    assert _objects(quads, pose, HG.target) == [frame]
    assert float(_objects(quads, pose, HG.z)[0].value) == 0.0, "z defaults to the floor"
    assert float(_objects(quads, pose, HG.qz)[0].value) == pytest.approx(math.sqrt(0.5))


def test_a_non_finite_plant_pose_is_rejected() -> None:
    with pytest.raises(MeasurementError):
        pose_values([math.nan, 0.0], 0.0)


def test_timestamps_are_utc_xsd_datetimes_to_the_millisecond() -> None:
    # HermiT rejects a finer xsd:dateTime, and the OWL check of a whole world model with it
    stamp = now()
    assert stamp.datatype == XSD_DATETIME
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}\+00:00", stamp.value), stamp.value
    parsed = dt.datetime.fromisoformat(stamp.value)
    assert abs((dt.datetime.now(dt.UTC) - parsed).total_seconds()) < 60
