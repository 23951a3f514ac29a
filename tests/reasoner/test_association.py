"""The association step: facts from the world model, all optimal matchings written as a family."""

from __future__ import annotations

import logging

import pyoxigraph as ox
import pytest

from reasoner.association import Associator
from reasoner.records import DetectionRecord, ExecutionRecord
from reasoner.world_model import WorldModel

SKILL_A = ox.NamedNode("https://w3id.org/hypograph/skill/a")
SKILL_B = ox.NamedNode("https://w3id.org/hypograph/skill/b")


def _task(wm: WorldModel, heights: list[float], *, radial: float = 0.08,
          tomatoes: list[int] | None = None) -> ox.NamedNode:
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0])
    task = wm.start_task(plant)
    counts = tomatoes or [8] * len(heights)
    wm.write_execution(task, ExecutionRecord(skill=SKILL_A, detections=[
        DetectionRecord((0.95 - radial, 0.0, z), 0.03, n) for z, n in zip(heights, counts, strict=True)]))
    return task


def test_two_ambiguous_detections_give_a_family_of_two_hypotheses_with_predictions(
    any_wm: WorldModel,
) -> None:
    wm = any_wm
    task = _task(wm, [0.465, 0.665])
    outcome = Associator(wm, "three_truss").associate(task)
    assert outcome.consistent and len(outcome.hypotheses) == 2
    names = [sorted(t.value.rsplit("/", 1)[-1] for t in r.associations.values())
             for r in outcome.records]
    assert names == [["truss1", "truss2"], ["truss2", "truss3"]]
    missing = {next(iter(r.predictions)).value.rsplit("/", 1)[-1]: next(iter(r.predictions.values()))
               for r in outcome.records}
    assert missing["truss3"][0] == pytest.approx(0.825) and missing["truss1"][1] == pytest.approx(0.305)
    # the family is derived from the detections (PROV), and each hypothesis graph holds its own
    rows = wm.select("""PREFIX prov: <http://www.w3.org/ns/prov#>
        SELECT ?family ?d WHERE { GRAPH ?g { ?family prov:wasDerivedFrom ?d } }""",
                     {"family": outcome.family})  # type: ignore[dict-item]
    assert len(rows) == 2
    assert [wm.associations(h) for h in outcome.hypotheses] == [r.associations for r in outcome.records]


def test_hitting_the_hypothesis_bound_warns_and_names_it(any_wm: WorldModel,
                                                        caplog: pytest.LogCaptureFixture) -> None:
    wm = any_wm
    task = _task(wm, [0.465, 0.665])
    with caplog.at_level(logging.WARNING, logger="hypograph"):
        outcome = Associator(wm, "three_truss", max_hypotheses=1).associate(task)
    assert outcome.bound_reached and len(outcome.hypotheses) == 1
    assert "bound of 1 hypotheses (max_hypotheses)" in caplog.text


def test_exactly_as_many_hypotheses_as_the_bound_is_a_complete_family(any_wm: WorldModel) -> None:
    outcome = Associator(any_wm, "three_truss", max_hypotheses=2).associate(
        _task(any_wm, [0.465, 0.665]))
    assert len(outcome.hypotheses) == 2 and not outcome.bound_reached
    assert outcome.incomplete is None


@pytest.mark.parametrize(("count", "outlier"), [(16, True), (12, False)])
def test_a_cluster_with_more_tomatoes_than_the_model_allows_is_two_trusses_not_one(
    memory_wm: WorldModel, count: int, outlier: bool
) -> None:
    # the model's trusses carry 6-10 tomatoes, and a cluster may count 2 more (a tomato tracked
    # twice): 16 are two trusses merged, 12 may be one
    task = _task(memory_wm, [0.375, 0.605, 0.835], tomatoes=[8, count, 8])
    (record,) = Associator(memory_wm, "three_truss").associate(task).records
    middle = memory_wm.detections(task)[1].iri
    assert (middle in record.outliers) is outlier
    assert (middle in record.associations) is not outlier


def test_evidence_that_rules_out_every_matching_gives_no_consistent_hypothesis(
    any_wm: WorldModel,
) -> None:
    wm = any_wm
    task = _task(wm, [])
    # a targeted look saw nothing where truss1 must be, whatever the matching: no hypothesis
    wm.write_execution(task, ExecutionRecord(skill=SKILL_B, looked=(0.25, 0.50), empty=[(0.25, 0.50)],
                                             events=["nothing_seen"]))
    outcome = Associator(wm, "three_truss").associate(task)
    assert not outcome.consistent and outcome.hypotheses == []
    assert wm.hypotheses(task) == []
    # the family is written all the same, derived from the evidence it was matched with, so the
    # rules see that nothing is consistent (and do not match again without new evidence)
    current = wm.current_family(task)
    assert current is not None and current.iri == outcome.family
    (region,) = [r.iri for r in wm.looked_regions(task) if r.empty]
    assert current.derived_from == (region,)
