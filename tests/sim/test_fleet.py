"""Several robots on one row: every plant finished exactly once, even when a robot dies.

The robots are processes sharing one world model on ``oxigraph serve``; the plants are shared
out by claims in the world model alone. Small images (160 px) keep the six-plant row fast.
"""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from pyoxigraph import NamedNode

from reasoner.cli import main
from reasoner.errors import HypographError, SkillError
from reasoner.report import Report
from reasoner.vocabulary import localisation_graph, plant_iri
from reasoner.world_model import WorldModel
from reasoner.world_model.claims import ClaimBoard, RowTask
from sim.fleet import FleetOptions, FleetResult, robot_iri, run_fleet
from sim.row import work_plant
from sim.row_report import format_row_report, row_report
from sim.row_scenario import load_row
from sim.server import OxigraphServer, answers, free_port

ROWS = Path(__file__).resolve().parents[2] / "sim" / "scenarios" / "rows"
ROW_6 = ROWS / "row_6.toml"
SCHEMA = json.loads((Path(__file__).resolve().parents[2] / "docs" / "row_report.schema.json")
                    .read_text(encoding="utf-8"))

_visits = {"count": 0}


def _killed_on_its_second_plant(wm: WorldModel, row: Any, plant: str, *, owner: NamedNode,
                                **options: Any) -> Report:
    """Robot 1 dies by SIGKILL on its second plant, after its task there started; every other
    visit is the real one."""
    _visits["count"] += 1
    if owner.value.endswith("-1") and _visits["count"] == 2:
        wm.start_task(plant, "killed", owner=owner)
        os.kill(os.getpid(), signal.SIGKILL)
    return work_plant(wm, row, plant, owner=owner, **options)


def _failing_on_its_first_plant(wm: WorldModel, row: Any, plant: str, *, owner: NamedNode,
                                **options: Any) -> Report:
    """Robot 1's first visit fails (its task is abandoned, as work_plant's would be); every
    other visit is the real one."""
    if owner.value.endswith("-1"):
        task = wm.start_task(plant, "failed", owner=owner)
        wm.abandon(task, "its run stopped: a simulated fault", owner=owner)
        raise SkillError("a simulated fault")
    return work_plant(wm, row, plant, owner=owner, **options)


def test_two_robots_on_six_plants_finish_every_plant_exactly_once(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # no --endpoint: the run starts its own oxigraph serve and stops it after
    assert main(["row", "--scenario", str(ROW_6), "--robots", "2", "--width", "160",
                 "--json"]) == 0
    out, err = capsys.readouterr()
    report = json.loads(out)
    jsonschema.validate(report, SCHEMA)
    names = [p.name for p in load_row(ROW_6).plants]
    assert [p["plant"] for p in report["plants"]] == names
    assert all(p["status"] in ("done", "undetermined") and p["task"] for p in report["plants"])
    assert len({p["task"] for p in report["plants"]}) == 6
    assert {p["robot"] for p in report["plants"]} == {1, 2}, "both robots worked"
    writes = report["writes"]
    assert (writes["tasks"], writes["unfinished_tasks"]) == (6, 0)
    assert writes["plants_worked_twice"] == writes["plants_not_finished"] == []
    assert writes["mismatches"] == [] and writes["lost"] == writes["duplicated"] == 0
    assert all(p["executions"] >= 1 for p in report["plants"])
    assert report["totals"]["plants"] == 6
    assert report["totals"]["done"] + report["totals"]["undetermined"] == 6
    assert report["decision_latency"]["decisions"] >= 6
    assert report["world_model"]["triples"] > 1000
    assert sum(r["plants"] for r in report["per_robot"]) == 6
    assert [r["exit"] for r in report["per_robot"]] == [0, 0]
    progress = [line for line in err.splitlines() if line.startswith("… [")]
    assert len(progress) == 6 and progress[-1].startswith("… [6/6] plant ")


def test_a_robot_killed_holding_a_claim_has_its_plant_finished_by_the_other(
    endpoint: str,
) -> None:
    row = load_row(ROW_6)
    options = FleetOptions(width=160, beat=0.2, stale_after=1.5, deadline=120)
    result = run_fleet(row, 2, endpoint, options, work=_killed_on_its_second_plant)
    assert result.exits == [-signal.SIGKILL, 0]
    assert_killed_plant_finished_by_the_other(result, endpoint, row)


def assert_killed_plant_finished_by_the_other(result: FleetResult, endpoint: str,
                                              row: Any) -> None:
    """Robot 1 was killed in its task labelled "killed": the task reads as abandoned by robot 2,
    which finished that plant; every plant finished once, robot 1's first plant among them, and
    the writes are whole (robot 1's message of its first plant outlived it)."""
    assert result.reclaims == 1
    killed_robot, other = robot_iri(result.run, 1), robot_iri(result.run, 2)
    wm = WorldModel(endpoint=endpoint)
    (killed,) = [t for t in wm.tasks() if t.label == "killed"]
    assert killed.status == "abandoned"
    abandonment = wm.abandonment(killed.iri)
    assert abandonment is not None and abandonment.by == other
    finished = [t for t in ClaimBoard(wm, result.run).tasks() if t.finished]
    assert sorted(t.plant.value for t in finished) == sorted(plant_iri(p.name).value
                                                             for p in row.plants)
    (redone,) = [t for t in finished if t.plant.value == plant_iri(killed.plant).value]
    assert redone.robot == other
    assert any(t.robot == killed_robot for t in finished), "robot 1 finished its first plant"
    report = row_report(result)
    assert report["writes"]["mismatches"] == []
    assert report["writes"]["lost"] == report["writes"]["duplicated"] == 0
    assert report["writes"]["unfinished_tasks"] == 1
    assert report["claims"]["reclaimed"] == 1
    (entry,) = [p for p in report["plants"] if p["plant"] == killed.plant]
    assert entry["robot"] == 2


def _result(plants: list[dict[str, Any]], tasks: list[RowTask]) -> FleetResult:
    row = load_row(ROW_6)
    return FleetResult(row, 2, "http://127.0.0.1:1", NamedNode("https://example.org/run"), 10.0,
                       plants, tasks, [0, 0], [], 100, 10)


def test_the_writes_check_finds_a_lost_and_a_duplicated_write() -> None:
    names = [p.name for p in load_row(ROW_6).plants]
    plants, tasks = [], []
    for i, name in enumerate(names):
        task = NamedNode(f"https://example.org/task/{i}")
        plants.append({"plant": name, "task": task.value, "robot": 1 + i % 2, "status": "done",
                       "outcome": "true", "viewpoints": 5, "executions": 3, "families": 2,
                       "conclusions": 1, "seconds": 1.0, "decision_seconds": [0.001, 0.003]})
        tasks.append(RowTask(task, plant_iri(name), NamedNode("https://example.org/r"), 3, 2, 1, 1))
    clean = row_report(_result(plants, tasks))["writes"]
    assert (clean["lost"], clean["duplicated"], clean["mismatches"]) == (0, 0, [])
    tasks[0] = RowTask(tasks[0].task, tasks[0].plant, tasks[0].robot, 2, 2, 1, 1)  # one lost
    tasks[1] = RowTask(tasks[1].task, tasks[1].plant, tasks[1].robot, 3, 3, 1, 1)  # one extra
    tasks.append(RowTask(NamedNode("https://example.org/task/again"), tasks[2].plant,
                         tasks[2].robot, 1, 1, 1, 1))  # plant 3 finished twice, unreported
    report = row_report(_result(plants, tasks))
    jsonschema.validate(report, SCHEMA)
    writes = report["writes"]
    assert writes["plants_worked_twice"] == [names[2]]
    assert [(m["plant"], m["what"], m["report"], m["world_model"]) for m in writes["mismatches"]] \
        == [(names[0], "executions", 3, 2), (names[1], "families", 2, 3),
            (names[2], "report", None, "finished")]
    assert (writes["lost"], writes["duplicated"]) == (2, 2)


def test_the_latency_is_the_median_and_95th_percentile_of_every_decision() -> None:
    names = [p.name for p in load_row(ROW_6).plants]
    plants = [{"plant": name, "task": f"https://example.org/task/{i}", "robot": 1,
               "status": "done", "outcome": "true", "viewpoints": 1, "executions": 1,
               "families": 1, "conclusions": 1, "seconds": 1.0,
               "decision_seconds": [0.001 * (10 * i + k) for k in range(1, 11)]}
              for i, name in enumerate(names)]
    latency = row_report(_result(plants, []))["decision_latency"]
    assert latency == {"decisions": 60, "median_ms": 30.5, "p95_ms": 57.0}


@pytest.mark.parametrize(("arguments", "message"), [
    (["--scenario", "no-such-row.toml", "--robots", "2"], "no-such-row.toml: no such row"),
    (["--scenario", str(ROW_6), "--robots", "1", "--episode", "5"], "--episode 5: row"),
    (["--scenario", str(ROW_6), "--liveness-timeout", "2"], "--liveness-timeout 2.0: at least"),
])
def test_bad_input_is_one_line(arguments: list[str], message: str,
                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["row", *arguments]) == 1
    err = capsys.readouterr().err
    assert err.startswith("hypograph: error: ") and message in err and err.count("\n") == 1


def test_no_robots_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["row", "--scenario", str(ROW_6), "--robots", "0"])
    assert stop.value.code == 2
    assert "argument --robots: 0 is not at least 1" in capsys.readouterr().err


def test_an_endpoint_that_does_not_answer_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    url = f"http://127.0.0.1:{free_port()}"
    assert main(["row", "--scenario", str(ROW_6), "--robots", "2", "--endpoint", url]) == 1
    err = capsys.readouterr().err
    assert err == f"hypograph: error: the endpoint {url} does not answer (is the SPARQL server " \
                  "running? e.g. oxigraph serve --location DIR)\n"


def test_the_server_of_a_run_is_stopped_and_its_store_removed_after() -> None:
    with OxigraphServer() as server:
        assert answers(server.url)
        store = server.location
        assert store.is_dir()
    assert not answers(server.url) and not store.exists()


def test_a_settle_time_too_short_for_the_server_stops_the_robots_saying_so(
    endpoint: str,
) -> None:
    # every claim takes longer to write than half of 0.1 ms: each is released, none worked
    options = FleetOptions(width=160, settle=0.0001, deadline=120)
    with pytest.raises(HypographError) as stop:
        run_fleet(load_row(ROW_6), 2, endpoint, options)
    message = str(stop.value)
    assert message.startswith("the robots stopped with 6 plant(s) unfinished")
    assert message.endswith("5 claims in a row took longer to write than half the settle time "
                            "(0.0001 s): raise --settle")


def test_a_robot_that_fails_stops_and_the_other_finishes_the_row(endpoint: str) -> None:
    row = load_row(ROW_6)
    options = FleetOptions(width=160, beat=0.2, stale_after=1.5, deadline=120)
    report = row_report(run_fleet(row, 2, endpoint, options, work=_failing_on_its_first_plant))
    jsonschema.validate(report, SCHEMA)
    assert report["errors"] == ["robot 1: a simulated fault"]
    assert [r["exit"] for r in report["per_robot"]] == [1, 0]
    assert [r["plants"] for r in report["per_robot"]] == [0, 6]
    assert report["claims"]["reclaimed"] == 1
    assert report["writes"]["unfinished_tasks"] == 1
    assert report["writes"]["lost"] == report["writes"]["duplicated"] == 0
    assert "error: robot 1: a simulated fault" in format_row_report(report).splitlines()


POSE_ROBOTS = """PREFIX prov: <http://www.w3.org/ns/prov#>
PREFIX sosa: <http://www.w3.org/ns/sosa/>
SELECT ?pose ?robot WHERE { VALUES ?g { %s } GRAPH ?g { ?pose sosa:hasFeatureOfInterest ?plant ;
  sosa:hasResult ?connection . OPTIONAL { ?pose prov:wasAttributedTo ?robot } } }"""


def test_each_robot_records_the_plants_it_sees_in_its_own_name(endpoint: str) -> None:
    """Robots at neighbouring plants both pose both plants, each in its own base frame: every pose
    of the run names its robot, so that neither reads the other's (which once made a plant false
    when two robots met)."""
    row = load_row(ROW_6)
    report = row_report(run_fleet(row, 2, endpoint, FleetOptions(width=160, deadline=120)))
    graphs = " ".join(str(localisation_graph(p.name)) for p in row.plants)
    assert report["writes"]["lost"] == report["writes"]["duplicated"] == 0
    with WorldModel(endpoint=endpoint, load_ontology=False) as wm:
        _, rows = wm.run_query(POSE_ROBOTS % graphs)
    robots = [r.get("robot") for r in rows]
    assert rows and None not in robots, "a pose that names no robot"
    assert len(set(robots)) == 2, "each robot poses the plants it sees"
