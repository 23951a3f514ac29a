"""The world model on every backend (memory, disk, a real ``oxigraph serve``): the same API,
the same queries, the same answers."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pyoxigraph as ox
import pytest

from reasoner.records import DetectionRecord, ExecutionRecord, HypothesisRecord, ViewpointRecord
from reasoner.store import Row
from reasoner.vocabulary import HG, ROBOT_FRAME, plant_iri
from reasoner.world_model import WorldModel
from tests.conftest import DATA

EXAMPLES = Path(__file__).parents[2] / "examples"


def _example(wm: WorldModel, name: str, **inputs: ox.NamedNode) -> list[Row]:
    """Run ``examples/NAME`` over every graph, as ``hypograph query`` does."""
    graphs = wm.graphs()
    _, rows = wm.run_query((EXAMPLES / name).read_text(), inputs,
                           default_graph=graphs, named_graphs=graphs)
    return rows


def _scene(wm: WorldModel) -> tuple[str, ox.NamedNode, list[ox.NamedNode], dict[str, ox.NamedNode]]:
    """Three-truss plant at x = 0.95 m, one Skill A execution with two detections."""
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0])
    task = wm.start_task(plant)
    record = ExecutionRecord(
        skill=ox.NamedNode("https://w3id.org/hypograph/skill/a"),
        viewpoints=[ViewpointRecord((0.45, 0.0, 0.5), (0.95, 0.0, 0.5), True),
                    ViewpointRecord((0.45, 0.0, 0.9), (0.95, 0.0, 0.9), False, "ik error")],
        detections=[DetectionRecord((0.88, 0.02, 0.60), 0.03, 7),
                    DetectionRecord((0.87, -0.01, 0.82), 0.03, 8)],
        events=["completed", "unreachable_viewpoint"],
    )
    _, detections = wm.write_execution(task, record)
    trusses = {t.name: t.iri for t in wm.trusses(plant)}
    return plant, task, detections, trusses


def test_model_trusses_come_lowest_first_with_their_ranges(wm: WorldModel) -> None:
    plant = wm.load_plant("three_truss")
    trusses = wm.trusses(plant)
    assert [(t.name, t.rank) for t in trusses] == [("truss1", 1), ("truss2", 2), ("truss3", 3)]
    assert (trusses[0].z_min, trusses[0].z_max) == (0.30, 0.45)
    assert trusses[0].radial_max == 0.12
    spacings = wm.spacings(plant)
    assert [(s.lower, s.upper) for s in spacings] == [(trusses[0].iri, trusses[1].iri),
                                                      (trusses[1].iri, trusses[2].iri)]
    assert (spacings[0].z_min, spacings[0].z_max) == (0.18, 0.28)
    deck = wm.leaf_deck(plant)
    assert (deck.z_min, deck.z_max) == (0.95, 1.10)


def test_predicted_truss_positions_in_the_robot_frame(wm: WorldModel) -> None:
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.10], yaw=0.3)
    position = wm.position(plant, wm.trusses(plant)[0].iri)
    assert position.frame == ROBOT_FRAME.value
    assert np.allclose(position.mean, [0.95, 0.10, 0.375])
    assert position.low[2] == pytest.approx(0.30) and position.high[2] == pytest.approx(0.45)
    # the truss may hang on any side: the radial range widens the horizontal box
    assert position.high[0] - position.low[0] == pytest.approx(2 * 0.12 * (math.cos(0.3) + math.sin(0.3)))


def test_points_move_between_robot_and_plant_frames(wm: WorldModel) -> None:
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [1.0, 0.5], yaw=math.pi / 2)
    assert np.allclose(wm.to_plant_frame(plant, (1.0, 0.6, 0.4)), (0.1, 0.0, 0.4))
    assert np.allclose(wm.to_robot_frame(plant, (0.1, 0.0, 0.4)), (1.0, 0.6, 0.4))


def test_detections_and_executions_are_written_and_read_back(wm: WorldModel) -> None:
    _, task, detections, _ = _scene(wm)
    read = wm.detections(task)
    assert [d.iri for d in read] == detections
    assert read[0].position == (0.88, 0.02, 0.60) and read[0].tomatoes == 7
    (execution,) = wm.executions(task)
    assert execution.viewpoints == 2 and execution.reached == 1
    assert set(execution.events) == {"completed", "unreachable_viewpoint"}


def test_paper_queries_about_hypotheses(wm: WorldModel) -> None:
    plant, task, (d1, d2), t = _scene(wm)
    _, (h1, h2) = wm.write_family(task, [
        HypothesisRecord({d1: t["truss1"], d2: t["truss2"]}, predictions={t["truss3"]: (0.78, 0.90)}),
        HypothesisRecord({d1: t["truss2"], d2: t["truss3"]}, predictions={t["truss1"]: (0.32, 0.42)}),
    ], derived_from=[d1, d2])
    # which objects are detected according to hypothesis X?
    assert wm.associations(h1) == {d1: t["truss1"], d2: t["truss2"]}
    # what are the alternatives to X? (a user's query, run as `hypograph query` runs it)
    (row,) = _example(wm, "alternatives.rq", hypothesis=h1)
    assert row["alternative"] == h2
    # which trusses are missing under X, and where should they be?
    (state2,) = [s for s in wm.family_state(task) if s.iri == h2]
    assert state2.predicted == {t["truss1"]: (0.32, 0.42)}
    (row,) = _example(wm, "where_should_truss_be.rq", hypothesis=h2, plant=plant_iri(plant))
    assert row["truss"] == t["truss1"]
    assert [float(row[k].value) for k in ("x", "y", "zLow", "zHigh")] == pytest.approx(
        [0.95, 0.0, 0.32, 0.42])
    states = {h.iri: h.state for h in wm.hypotheses(task)}
    assert states == {h1: "open", h2: "open"}


def test_hypothesis_graphs_are_isolated_from_each_other(wm: WorldModel) -> None:
    _, task, (d1, d2), t = _scene(wm)
    _, (h1, h2) = wm.write_family(task, [HypothesisRecord({d1: t["truss1"]}),
                                         HypothesisRecord({d1: t["truss2"], d2: t["truss3"]})],
                                  derived_from=[d1, d2])
    assert wm.associations(h1) == {d1: t["truss1"]}
    assert wm.associations(h2) == {d1: t["truss2"], d2: t["truss3"]}
    assert h1 in wm.graphs() and h2 in wm.graphs()


def test_refutation_conclusion_and_pruning(wm: WorldModel) -> None:
    _, task, (d1, d2), t = _scene(wm)
    _, (h1, h2) = wm.write_family(task, [HypothesisRecord({d1: t["truss1"], d2: t["truss2"]}),
                                         HypothesisRecord({d1: t["truss2"], d2: t["truss3"]})],
                                  derived_from=[d1, d2])
    look = ExecutionRecord(skill=ox.NamedNode("https://w3id.org/hypograph/skill/b"),
                           hypothesis=h1, target=t["truss3"], looked=(0.70, 0.95),
                           empty=[(0.75, 0.95)], events=["nothing_seen"])
    execution, _ = wm.write_execution(task, look)
    aimed, region = wm.looked_regions(task)
    assert not aimed.empty and (aimed.z_min, aimed.z_max) == (0.70, 0.95)
    assert region.empty and (region.z_min, region.z_max) == (0.75, 0.95)
    wm.refute(h1, truss=t["truss3"], region=region.iri, execution=execution)
    assert {h.iri: h.state for h in wm.hypotheses(task)} == {h1: "refuted", h2: "open"}
    wm.conclude(task, h2)
    assert {h.iri: h.state for h in wm.hypotheses(task)} == {h1: "refuted", h2: "confirmed"}
    # reasoning never deletes: the refuted alternative keeps what it associated
    assert wm.associations(h1) == {d1: t["truss1"], d2: t["truss2"]}
    concluded = wm.conclusion(task)
    assert concluded is not None and concluded[0] == h2
    assert concluded[1] == {t["truss2"]: d1, t["truss3"]: d2}
    assert wm.associations(h2) == {d1: t["truss2"], d2: t["truss3"]}, "the confirmed graph stays"


def test_a_newer_family_supersedes_the_older(wm: WorldModel) -> None:
    _, task, (d1, d2), t = _scene(wm)
    f1, (h1,) = wm.write_family(task, [HypothesisRecord({d1: t["truss1"]})], derived_from=[d1])
    _, (h2,) = wm.write_family(task, [HypothesisRecord({d1: t["truss1"], d2: t["truss2"]})],
                               derived_from=[d1, d2], revises=f1)
    assert {h.iri: h.state for h in wm.hypotheses(task)} == {h1: "superseded", h2: "open"}


def test_a_five_truss_model_from_the_readme_guide_loads_and_answers(wm: WorldModel) -> None:
    plant = wm.load_plant(DATA / "five_truss.ttl")
    assert plant == "five_truss"
    assert [t.rank for t in wm.trusses(plant)] == [1, 2, 3, 4, 5]
    assert len(wm.spacings(plant)) == 4


def test_many_plants_share_one_store_without_mixing(wm: WorldModel) -> None:
    a = wm.load_plant("three_truss", "row1-plant1")
    b = wm.load_plant("four_truss", "row1-plant2")
    assert len(wm.trusses(a)) == 3 and len(wm.trusses(b)) == 4
    assert set(wm.plants()) == {"row1-plant1", "row1-plant2"}
    assert wm.has_graph(wm.prior_graph(a)) and plant_iri(a) != plant_iri(b)


def test_dump_holds_the_named_graphs_and_parses(wm: WorldModel) -> None:
    _scene(wm)
    data = wm.dump(ox.RdfFormat.TRIG)
    dataset = ox.Dataset(ox.parse(data, format=ox.RdfFormat.TRIG))
    graphs = {q.graph_name for q in dataset}
    assert wm.prior_graph("three_truss") in graphs
    assert any(isinstance(g, ox.NamedNode) and "/execution/" in g.value for g in graphs)
    assert HG.TrussDetection in {q.object for q in dataset}


def test_dump_holds_every_quad_of_the_store(wm: WorldModel) -> None:
    _scene(wm)
    for fmt in (ox.RdfFormat.TRIG, ox.RdfFormat.N_QUADS):
        assert len(ox.Dataset(ox.parse(wm.dump(fmt), format=fmt))) == wm.quad_count()
