"""The instance graph on a fake world: each concluded visit of a plant is a revision of what it is
known to have, the next visit starts from it, and the changes (lowered, harvested, new) are
found, recorded and queried."""

from __future__ import annotations

import datetime as dt
import math
from pathlib import Path

import pytest
from pyoxigraph import Literal, NamedNode

from reasoner.errors import ValidationError
from reasoner.query_machine import QueryMachine, TaskOutcome
from reasoner.records import DetectionRecord, ExecutionRecord, HypothesisRecord
from reasoner.report import format_body, task_report
from reasoner.skill_request import LookOption, SkillRequest, scan_request
from reasoner.validation import shacl_violations
from reasoner.vocabulary import instance_graph, local_name, plant_base, plant_iri
from reasoner.world_model import WorldModel
from reasoner.world_model.instances import Changes, KnownTruss, RevisionOutcome, revision_quads
from tests.reasoner.fake_world import FakeTruss, FakeWorld

PLANT = "three_truss"
FIRST = dt.datetime(2026, 3, 2, 8, 0, tzinfo=dt.UTC)
EXAMPLES = Path(__file__).parents[2] / "examples"


def _truss(name: str) -> str:
    return plant_base(PLANT) + name


def _visit(wm: WorldModel, world: FakeWorld, day: int) -> tuple[TaskOutcome, RevisionOutcome]:
    wm.visit_time = FIRST + dt.timedelta(days=day)
    task = wm.start_task(PLANT)
    outcome = QueryMachine(wm, PLANT, world.executors(),  # type: ignore[arg-type]
                           planner="paper").run(task)
    return outcome, wm.revise(PLANT, task)


def _plant(*heights: float, hidden: int | None = None) -> FakeWorld:
    return FakeWorld([FakeTruss((0.87, 0.0, z), hidden_from_front=i == hidden)
                      for i, z in enumerate(heights)])


def test_a_plant_never_revisited_is_looked_for_as_its_model_says(memory_wm: WorldModel) -> None:
    assert memory_wm.current_revision(PLANT) is None
    assert [(t.name, t.z_min, t.z_max) for t in memory_wm.trusses(PLANT)] == [
        ("truss1", 0.30, 0.45), ("truss2", 0.48, 0.72), ("truss3", 0.66, 0.98)]
    assert memory_wm.harvestable(PLANT) == []


def test_a_concluded_visit_is_revision_1_and_the_next_visit_looks_in_narrow_windows(
        memory_wm: WorldModel) -> None:
    outcome, revision = _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    assert outcome.status == "done"
    assert revision.revision == instance_graph(PLANT, 1)
    assert revision.changes == Changes()
    # three days on: each known truss within 0..90 mm below where it was, +- 35 mm; a slot above
    # (at most 0.15 trusses a day: one new truss in three days), required unless seen empty
    memory_wm.visit_time = FIRST + dt.timedelta(days=3)
    windows = {t.name: (round(t.z_min, 3), round(t.z_max, 3)) for t in memory_wm.trusses(PLANT)}
    assert windows == {"truss1": (0.235, 0.395), "truss2": (0.455, 0.615),
                       "truss3": (0.675, 0.835), "truss4": (0.855, 1.115)}
    assert [t.value for t in memory_wm.required_trusses(PLANT)] == [
        _truss("truss1"), _truss("truss2"), _truss("truss3"), _truss("truss4")]
    assert [t.value for t in memory_wm.new_truss_slots(PLANT)] == [_truss("truss4")]


def test_a_lowered_plant_is_one_shared_offset_and_revises_the_revision_before(
        memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    outcome, revision = _visit(memory_wm, _plant(0.31, 0.53, 0.75), 3)
    assert outcome.status == "done"
    assert revision.changes.lowered == pytest.approx(0.05, abs=0.002)
    assert revision.changes.harvested == () and revision.changes.new == ()
    first, second = memory_wm.revisions(PLANT)
    assert (second.previous, second.current, first.current) == (first.iri, True, False)
    assert memory_wm.current_revision(PLANT) == second


def test_harvested_below_and_new_on_top_are_found_recorded_and_no_longer_required(
        any_wm: WorldModel) -> None:
    wm = any_wm  # on the embedded store and on an endpoint alike
    wm.load_plant(PLANT)
    wm.set_plant_pose(PLANT, [0.95, 0.0])
    _visit(wm, _plant(0.36, 0.58, 0.80), 0)
    # truss1 harvested, a new truss set 0.22 m above truss3, everything 0.05 m lower
    outcome, revision = _visit(wm, _plant(0.53, 0.75, 0.97), 4)
    assert outcome.status == "done"
    assert [t.value for t in revision.changes.harvested] == [_truss("truss1")]
    assert [t.value for t in revision.changes.new] == [_truss("truss4")]
    assert revision.changes.no_new == ()
    # the next visit looks for the known trusses, and for a new one above truss4
    assert [t.value for t in wm.required_trusses(PLANT)] == [
        _truss("truss2"), _truss("truss3"), _truss("truss4"), _truss("truss5")]
    history = wm.truss_history(PLANT, NamedNode(_truss("truss1")))
    assert [(n, change) for n, _, _, change in history] == [(1, None), (2, "Harvest")]
    since = wm.changes_since(PLANT, FIRST + dt.timedelta(days=1))
    assert [(n, kind, truss) for n, _, kind, truss, _ in since] == [
        (2, "Harvest", "truss1"), (2, "Lowering", None), (2, "NewTruss", "truss4")]


def test_a_known_truss_hidden_behind_a_leaf_is_found_not_harvested(memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    outcome, revision = _visit(memory_wm, _plant(0.32, 0.54, 0.76, hidden=1), 3)
    assert outcome.status == "done"
    assert revision.changes.harvested == ()
    assert revision.changes.lowered == pytest.approx(0.04, abs=0.002)


def test_a_known_truss_is_looked_for_where_it_was_measured_from_the_stem(
        memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    memory_wm.visit_time = FIRST + dt.timedelta(days=3)
    axis = memory_wm.stem_point(PLANT, 0.0)
    radial = round(math.dist(axis[:2], (0.87, 0.0)), 3)
    # +- the slack (35 mm) less the association's tolerance (20 mm); the slot as the model says
    assert {t.name: (round(t.radial_min or 0, 3), round(t.radial_max or 0, 3))
            for t in memory_wm.trusses(PLANT)} == {
        "truss1": (radial - 0.015, radial + 0.015), "truss2": (radial - 0.015, radial + 0.015),
        "truss3": (radial - 0.015, radial + 0.015), "truss4": (0.04, 0.12)}


def test_a_known_truss_measured_in_part_is_looked_for_twice_the_slack_from_there(
        memory_wm: WorldModel) -> None:
    # truss2 was seen with 5 tomatoes (fewer than the 6 a truss carries): its centre may be off
    world = _plant(0.36, 0.58, 0.80)
    world.trusses[1].tomatoes = 5
    _visit(memory_wm, world, 0)
    memory_wm.visit_time = FIRST + dt.timedelta(days=3)
    axis = memory_wm.stem_point(PLANT, 0.0)
    radial = round(math.dist(axis[:2], (0.87, 0.0)), 3)
    trusses = {t.name: t for t in memory_wm.trusses(PLANT)}
    assert (round(trusses["truss2"].radial_min or 0, 3),
            round(trusses["truss2"].radial_max or 0, 3)) == (radial - 0.05, radial + 0.05)
    assert round(trusses["truss1"].radial_max or 0, 3) == radial + 0.015


def test_a_known_truss_seen_farther_from_the_stem_than_the_slack_is_not_localised(
        memory_wm: WorldModel) -> None:
    # truss2 seen again 5 cm nearer the camera (in part, beside a leaf): not taken for truss2,
    # looked for again, and with no better view the visit concludes nothing
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    world = FakeWorld([FakeTruss((0.87, 0.0, 0.32)), FakeTruss((0.82, 0.0, 0.54)),
                       FakeTruss((0.87, 0.0, 0.76))])
    outcome, revision = _visit(memory_wm, world, 3)
    assert outcome.status == "undetermined"
    assert revision.revision is None
    # a look for truss2, and one at the slot above truss3 (this scan checks no window clear)
    assert world.calls == ["scan", "look_around", "look_around"]


def _sides(request: SkillRequest) -> list[LookOption]:
    return [LookOption("arc", (-0.87, 0.87), (), (0.0, 2.0)),
            LookOption("side(-50)", (-0.87,), (), (0.0, 2.0)),
            LookOption("side(50)", (0.87,), (), (0.0, 2.0))]


def test_a_known_truss_behind_a_leaf_is_looked_for_from_one_side(memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    world = _plant(0.32, 0.54, 0.76, hidden=1)
    executors = world.executors()
    look = executors["look_around"]
    views: list[str | None] = []

    def recorded(request: SkillRequest) -> object:
        views.append(request.views)
        return look(request)  # type: ignore[operator]

    executors["look_around"] = recorded
    memory_wm.visit_time = FIRST + dt.timedelta(days=3)
    task = memory_wm.start_task(PLANT)
    outcome = QueryMachine(memory_wm, PLANT, executors,  # type: ignore[arg-type]
                           look_options=_sides, planner="paper").run(task)
    assert outcome.status == "done"
    # the known truss from one side; the slot above the top (this scan checks no window clear)
    # from all around: no measurement says a new truss is seen from either side alone
    assert views == ["side(-50)", None]


def test_an_undetermined_visit_writes_no_revision(memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    world = _plant(0.32, 0.54, 0.76, hidden=0)
    world.reachable = False  # the look for the hidden truss cannot be made
    outcome, revision = _visit(memory_wm, world, 3)
    assert outcome.status == "undetermined"
    assert revision.revision is None and "not done" in revision.reason
    assert len(memory_wm.revisions(PLANT)) == 1


def test_a_truss_that_moved_on_its_own_is_no_revision(memory_wm: WorldModel) -> None:
    known = [KnownTruss(NamedNode(_truss(f"truss{i}")), (0.08, 0.0, z), FIRST)
             for i, z in ((1, 0.36), (2, 0.58), (3, 0.80))]
    moved = [known[0], known[1], KnownTruss(known[2].iri, (0.08, 0.0, 0.62), FIRST)]
    changes = memory_wm.changes(PLANT, known, moved)
    assert [t.value for t in changes.strays] == [_truss("truss3")]
    with pytest.raises(ValidationError, match="moved apart from the plant's shared offset"):
        memory_wm._check(PLANT, [], moved, changes)


def test_a_revision_that_breaks_the_model_s_spacings_is_refused(memory_wm: WorldModel) -> None:
    # two trusses 0.05 m apart: no spacing of the model (0.18-0.28 m) allows it
    close = [KnownTruss(NamedNode(_truss(f"truss{i}")), (0.08, 0.0, z), FIRST)
             for i, z in ((1, 0.36), (2, 0.41))]
    with pytest.raises(ValidationError, match="truss2"):
        memory_wm._check(PLANT, [], close, Changes())


def test_the_shapes_refuse_a_revision_that_knows_no_truss() -> None:
    quads = revision_quads(PLANT, 1, conclusion=plant_iri(PLANT), previous=None, visited=FIRST,
                           stem=plant_iri(PLANT), frame=plant_iri(PLANT), trusses=[],
                           changes=Changes())
    assert any("knows at least one truss" in line for line in shacl_violations(quads))


def test_the_plants_whose_model_was_corrected(memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    _visit(memory_wm, _plant(0.31, 0.53, 0.75), 3)
    rows = memory_wm.select("select_corrected_plants")
    assert [(r["plant"].value, int(r["revisions"].value), int(r["changes"].value))
            for r in rows] == [(plant_iri(PLANT).value, 2, 1)]


def _example(wm: WorldModel, name: str, **inputs: Literal | NamedNode) -> list[dict[str, str]]:
    _, rows = wm.run_query((EXAMPLES / "revisits" / f"{name}.rq").read_text(), inputs)
    return [{k: local_name(v.value) if isinstance(v, NamedNode) else v.value
             for k, v in row.items()} for row in rows]


def test_the_shipped_queries_of_a_revisited_plant(memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    _visit(memory_wm, _plant(0.31, 0.53, 0.75), 3)
    _visit(memory_wm, _plant(0.48, 0.70, 0.92), 7)
    plant = plant_iri(PLANT)
    history = _example(memory_wm, "truss_history", plant=plant,
                       truss=NamedNode(_truss("truss1")))
    assert [(r["n"], round(float(r["z"]), 2) if "z" in r else r["change"]) for r in history] == [
        ("1", 0.36), ("2", 0.31), ("3", "Harvest")]
    since = _example(memory_wm, "changes_since", plant=plant,
                     since=Literal("2026-03-06T00:00:00Z"))
    assert [(r["n"], r["change"], r.get("truss")) for r in since] == [
        ("3", "Harvest", "truss1"), ("3", "Lowering", None), ("3", "NewTruss", "truss4")]
    (corrected,) = _example(memory_wm, "corrected_plants")
    assert (corrected["revisions"], corrected["changes"]) == ("3", "4")


def test_the_report_of_a_visit_names_what_it_changed(memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    outcome, _ = _visit(memory_wm, _plant(0.53, 0.75, 0.97), 4)
    report = task_report(memory_wm, outcome.task)
    assert report["revision"]["number"] == 2
    assert [c["change"] for c in report["revision"]["changes"]] == [
        "Harvest", "Lowering", "NewTruss"]
    assert "changes (instance revision 2): harvested truss1; lowered 0.050 m; new truss4" in \
        format_body(report)


def test_a_revisit_s_scan_covers_the_known_windows_and_the_slot(memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    memory_wm.visit_time = FIRST + dt.timedelta(days=3)
    (scan,) = [s for s in memory_wm.skills() if s.capability == "RegionScan"]
    bands = scan_request(memory_wm, PLANT, scan, windows=True).bands
    assert bands is not None
    assert [(round(lo, 3), round(hi, 3)) for lo, hi in bands] == [
        (0.235, 0.395), (0.455, 0.615), (0.675, 0.835), (0.855, 1.115)]


def test_a_harvested_truss_below_a_hidden_one_is_harvested_and_the_hidden_one_found(
        memory_wm: WorldModel) -> None:
    # truss1 harvested, truss2 behind a leaf: after the look that saw truss1's window empty,
    # the look that finds truss2 makes the detections be matched again with that evidence
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    outcome, revision = _visit(memory_wm, _plant(0.54, 0.76, hidden=0), 3)
    assert outcome.status == "done"
    assert [t.value for t in revision.changes.harvested] == [_truss("truss1")]
    assert revision.changes.lowered == pytest.approx(0.04, abs=0.002)


def test_revise_refuses_a_conclusion_that_breaks_the_model_and_writes_nothing(
        memory_wm: WorldModel) -> None:
    # a concluded task whose two trusses were measured 0.05 m apart (written by hand: the
    # association would never conclude it)
    task = memory_wm.start_task(PLANT)
    (scan,) = [s for s in memory_wm.skills() if s.capability == "RegionScan"]
    _, detections = memory_wm.write_execution(task, ExecutionRecord(
        skill=scan.iri, detections=[DetectionRecord((0.87, 0.0, 0.36), 0.02, 8),
                                    DetectionRecord((0.87, 0.0, 0.41), 0.02, 8)]))
    _, (hypothesis,) = memory_wm.write_family(task, [HypothesisRecord(
        {detections[0]: NamedNode(_truss("truss1")), detections[1]: NamedNode(_truss("truss2"))})],
        derived_from=detections)
    memory_wm.conclude(task, hypothesis)
    memory_wm.write_decision(task, rule_files=["decide.lp"], atoms=["done"], queries=[],
                             status="done")
    before = memory_wm.quad_count()
    with pytest.raises(ValidationError, match="revision of plant 'three_truss' refused"):
        memory_wm.revise(PLANT, task)
    assert memory_wm.quad_count() == before and memory_wm.revisions(PLANT) == []


def test_a_revisit_s_scan_checks_each_known_truss_where_it_hung_for_free_space(
        memory_wm: WorldModel) -> None:
    (scan,) = [s for s in memory_wm.skills() if s.capability == "RegionScan"]
    assert scan_request(memory_wm, PLANT, scan).clear == ()   # a first visit: nothing known
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    memory_wm.visit_time = FIRST + dt.timedelta(days=3)
    clear = scan_request(memory_wm, PLANT, scan, windows=True).clear
    # the known trusses: where they hung, over their windows, a tomato radius (35 mm) beyond;
    # the seen-empty region is the window of truss centres itself. The slot above: on the stem
    # axis (x 0.95), as wide as a truss hangs from it (0.12 m) and its tomatoes
    assert [(w.name, round(w.centre[0], 2), round(w.z_low, 3), round(w.z_high, 3),
             round(w.half_width, 3), heights) for w, heights in clear] == [
        (_truss("truss1"), 0.87, 0.2, 0.43, 0.035, pytest.approx((0.235, 0.395))),
        (_truss("truss2"), 0.87, 0.42, 0.65, 0.035, pytest.approx((0.455, 0.615))),
        (_truss("truss3"), 0.87, 0.64, 0.87, 0.035, pytest.approx((0.675, 0.835))),
        (_truss("truss4"), 0.95, 0.82, 1.15, 0.155, pytest.approx((0.855, 1.115)))]
