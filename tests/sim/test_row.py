"""A row of three plants: the middle plant's task hands the neighbours' trusses it saw to them,
their tasks start with that evidence and use it, and no neighbour's truss is ever concluded as
a truss of the plant being worked on; the row's queries answer "which plant?" and "why not?"."""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path
from typing import Any

import pytest

from reasoner.cli import main
from reasoner.world_model import WorldModel
from sim.row import load_row, prepare_row, sample_row, work_plant
from sim.scoring import CORRECT_DISTANCE

ROW = Path(__file__).parent / "data" / "row_3.toml"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "rows"
PLANT = "https://w3id.org/hypograph/plant/"


@pytest.fixture(scope="module")
def worked(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], str]:
    """plant2 (the middle one), then plant1 and plant3, on a stored world model: the reports by
    plant, and the store."""
    store = str(tmp_path_factory.mktemp("row") / "wm")
    row = load_row(ROW)
    with WorldModel(path=store) as wm:
        prepare_row(wm, row)
        # the paper's planner: its region scan over the whole region sees a truss of each
        # neighbour (the information-gain one scans the truss windows only)
        reports = {name: work_plant(wm, row, name, width=160, planner="paper")
                   for name in ("plant2", "plant1", "plant3")}
    return reports, store


def test_the_middle_plant_hands_each_neighbours_truss_it_saw_to_that_neighbour(
        worked: tuple[dict[str, Any], str]) -> None:
    reports, _ = worked
    handed = {(e["plant"], tuple(e["trusses"])) for e in reports["plant2"]["neighbour_evidence"]}
    assert handed == {("plant1", (f"{PLANT}plant1/truss1",)), ("plant3", (f"{PLANT}plant3/truss2",))}
    assert reports["plant2"]["evaluation"]["outcome"] == "true"


def test_no_neighbours_truss_is_concluded_as_a_truss_of_the_worked_plant(
        worked: tuple[dict[str, Any], str]) -> None:
    reports, _ = worked
    sampled = sample_row(load_row(ROW), 0)
    for name, report in reports.items():
        scene = sampled.visit(sampled.position(name))
        theirs = [t.center for t in scene.trusses if t.plant is not None]
        assert theirs, name  # the neighbours' trusses were in the scene
        for position in report["conclusion"]["trusses"].values():
            assert all(math.dist(position, c) > CORRECT_DISTANCE for c in theirs), (name, position)


def test_the_neighbours_task_starts_with_the_evidence_in_its_own_robot_frame_and_uses_it(
        worked: tuple[dict[str, Any], str]) -> None:
    reports, _ = worked
    sampled = sample_row(load_row(ROW), 0)
    for name, truss in (("plant1", "truss1"), ("plant3", "truss2")):
        report = reports[name]
        (taken,) = report["evidence_taken"]
        position = next(d["position"] for d in report["detections"] if d["id"] == taken)
        # brought through the plant's frame: where the truss is from this visit's base, not
        # where it was from the middle plant's (0.30 m along the row from here)
        scene = sampled.visit(sampled.position(name))
        center = next(t.center for t in scene.trusses if t.plant is None and t.model == truss)
        assert math.dist(position, center) <= CORRECT_DISTANCE, (name, position, center)
        # the conclusion anchors the truss at the handed-over detection
        assert report["conclusion"]["trusses"][f"{PLANT}{name}/{truss}"] == position
        assert report["evaluation"]["outcome"] == "true"
        # and the region scan ran all the same: evidence does not stand in for it
        assert report["skills"][0]["skill"] == "A"


def _rows(capsys: pytest.CaptureFixture[str], query: str, store: str, *binds: str
          ) -> list[dict[str, str]]:
    args = [a for b in binds for a in ("--bind", b)]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["query", str(EXAMPLES / f"{query}.rq"), "--store", store,
                     "--format", "json", *args]) == 0
    bindings = json.loads(out.getvalue())["results"]["bindings"]
    return [{k: v["value"] for k, v in row.items()} for row in bindings]


def _handed(reports: dict[str, Any], plant: str) -> str:
    return str(next(e["detection"] for e in reports["plant2"]["neighbour_evidence"]
                    if e["plant"] == plant))


def test_which_plant_a_detection_belongs_to(worked: tuple[dict[str, Any], str],
                                             capsys: pytest.CaptureFixture[str]) -> None:
    reports, store = worked
    seen = _handed(reports, "plant1")
    (row,) = _rows(capsys, "which_plant", store, f"detection=<{seen}>")
    assert (row["plant"], row["truss"], row["how"]) == (
        f"{PLANT}plant1/plant", f"{PLANT}plant1/truss1", "neighbour evidence")
    # the detection plant1's task made of it is plant1's truss1, and comes from the one above
    (taken,) = reports["plant1"]["evidence_taken"]
    (row,) = _rows(capsys, "which_plant", store, f"detection=<{taken}>")
    assert (row["plant"], row["truss"], row["how"], row["from"]) == (
        f"{PLANT}plant1/plant", f"{PLANT}plant1/truss1", "concluded", seen)
    # one of plant2's own trusses is plant2's
    own = reports["plant2"]["conclusion"]["trusses"]
    position = own[f"{PLANT}plant2/truss1"]
    detection = next(d["id"] for d in reports["plant2"]["detections"] if d["position"] == position)
    (row,) = _rows(capsys, "which_plant", store, f"detection=<{detection}>")
    assert (row["plant"], row["how"]) == (f"{PLANT}plant2/plant", "concluded")


def test_why_a_neighbours_truss_is_not_a_truss_of_the_worked_plant(
        worked: tuple[dict[str, Any], str], capsys: pytest.CaptureFixture[str]) -> None:
    reports, store = worked
    seen = _handed(reports, "plant3")
    truss2 = f"{PLANT}plant2/truss2"
    (row,) = _rows(capsys, "why_not_truss", store, f"detection=<{seen}>", f"truss=<{truss2}>")
    report = reports["plant2"]
    concluded = report["conclusion"]
    instead = next(d["id"] for d in report["detections"]
                   if d["position"] == concluded["trusses"][truss2])
    assert row["hypothesis"] == concluded["hypothesis"] and row["task"] == report["task"]
    assert row["instead"] == instead and row["family"] in row["hypothesis"]
    assert (row["handedTo"], row["fits"]) == (f"{PLANT}plant3/plant", f"{PLANT}plant3/truss2")


def test_the_detections_that_belong_to_a_neighbour(worked: tuple[dict[str, Any], str],
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    reports, store = worked
    rows = _rows(capsys, "neighbour_detections", store)
    assert {(r["seenWhileWorking"], r["neighbour"], r["takenBy"]) for r in rows} == {
        (f"{PLANT}plant2/plant", f"{PLANT}plant1/plant", reports["plant1"]["task"]),
        (f"{PLANT}plant2/plant", f"{PLANT}plant3/plant", reports["plant3"]["task"])}


def test_a_visit_that_fails_leaves_its_task_abandoned_with_the_error(
        monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(self: object, task: object) -> None:
        raise RuntimeError("the arm stopped")

    monkeypatch.setattr("reasoner.query_machine.QueryMachine.run", broken)
    wm = WorldModel()
    row = load_row(ROW)
    prepare_row(wm, row)
    with pytest.raises(RuntimeError, match="the arm stopped"):
        work_plant(wm, row, "plant2", width=160)
    (task,) = wm.tasks()
    assert (task.plant, task.status) == ("plant2", "abandoned")
    abandonment = wm.abandonment(task.iri)
    assert abandonment is not None and "RuntimeError: the arm stopped" in abandonment.reason
