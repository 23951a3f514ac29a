"""New trusses of a revisited plant on a fake world: as many slots as the model's setting rate
allows in the days since, each looked for unless seen empty, found behind a leaf, named in
height order, and what a visit found recorded in the revision (a new truss, or none)."""

from __future__ import annotations

import datetime as dt

from pyoxigraph import NamedNode

from reasoner.report import format_body, task_report
from reasoner.world_model import WorldModel
from tests.reasoner.fake_world import FakeTruss, FakeWorld
from tests.reasoner.test_instances import FIRST, PLANT, _plant, _truss, _visit


def _names(nodes: tuple[NamedNode, ...] | list[NamedNode]) -> list[str]:
    return [n.value for n in nodes]


def test_seven_days_on_two_new_trusses_are_found_and_named_in_height_order(
        memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    memory_wm.visit_time = FIRST + dt.timedelta(days=7)
    # at most 0.15 trusses a day: floor(7 x 0.15) + 1 = 2 slots above truss3
    assert _names(memory_wm.new_truss_slots(PLANT)) == [_truss("truss4"), _truss("truss5")]
    # everything 0.15 m lower; truss1 harvested; two new trusses 0.22 m apart on top
    outcome, revision = _visit(memory_wm, _plant(0.43, 0.65, 0.87, 1.09), 7)
    assert outcome.status == "done"
    assert _names(revision.changes.new) == [_truss("truss4"), _truss("truss5")]
    assert _names(revision.changes.harvested) == [_truss("truss1")]
    since = memory_wm.changes_since(PLANT, FIRST + dt.timedelta(days=1))
    assert [(n, truss) for n, _, kind, truss, _ in since if kind == "NewTruss"] == [
        (2, "truss4"), (2, "truss5")]


def test_a_slot_looked_at_and_seen_empty_is_recorded_as_no_new_truss(
        memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    outcome, revision = _visit(memory_wm, _plant(0.31, 0.53, 0.75), 3)
    assert outcome.status == "done"
    assert revision.changes.new == ()
    assert _names(revision.changes.no_new) == [_truss("truss4")]
    report = task_report(memory_wm, outcome.task)
    assert {"change": "NoNewTruss", "truss": _truss("truss4")} in report["revision"]["changes"]
    assert any("no new truss at truss4" in line for line in format_body(report))
    # a finding, not a change: the plant's model was corrected by the lowering alone
    (row,) = memory_wm.select("select_corrected_plants")
    assert int(row["changes"].value) == 1
    # and the next new truss still gets the next number
    assert _names(memory_wm.new_truss_slots(PLANT)) == [_truss("truss4")]


def test_a_new_truss_behind_a_leaf_is_looked_for_and_found(memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    world = FakeWorld([FakeTruss((0.87, 0.0, z)) for z in (0.31, 0.53, 0.75)]
                      + [FakeTruss((0.87, 0.0, 0.97), hidden_from_front=True)])
    outcome, revision = _visit(memory_wm, world, 3)
    assert outcome.status == "done"
    assert world.calls == ["scan", "look_around"]
    assert _names(revision.changes.new) == [_truss("truss4")]


def test_a_slot_the_scan_sees_clear_and_empty_needs_no_look_and_stays_empty_when_matched_again(
        memory_wm: WorldModel) -> None:
    _visit(memory_wm, _plant(0.36, 0.58, 0.80), 0)
    world = _plant(0.32, 0.54, 0.76)
    world.sees_clear = True
    outcome, revision = _visit(memory_wm, world, 3)
    assert (outcome.status, world.calls) == ("done", ["scan"])
    assert _names(revision.changes.no_new) == [_truss("truss4")]
    # truss2 behind a leaf: the look that finds it has the detections matched again, with the
    # slot seen empty as evidence; a matching may leave the slot missing there
    world = _plant(0.28, 0.50, 0.72, hidden=1)
    world.sees_clear = True
    outcome, revision = _visit(memory_wm, world, 6)
    assert (outcome.status, world.calls) == ("done", ["scan", "look_around"])
    assert _names(revision.changes.no_new) == [_truss("truss4")]
