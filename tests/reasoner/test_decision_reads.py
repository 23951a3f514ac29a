"""A decision's reads go to an endpoint as one query (``select_decision.rq``), and give what the
seven queries they replace give: on stored episodes of a row (neighbour evidence, an
undetermined plant) and of a revisit (a plant's tasks one after the other), on ``oxigraph
serve``, on the embedded store and (tests/reasoner/test_store_virtuoso.py) on Virtuoso; the
rules' facts are the same whichever store they come from."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pyoxigraph as ox
import pytest

from reasoner.query_machine import QueryMachine
from reasoner.records import DetectionRecord, ExecutionRecord, HypothesisRecord, ViewpointRecord
from reasoner.world_model import WorldModel
from reasoner.world_model.decision import DecisionReads
from reasoner.world_model.terms import integer
from reasoner.world_model.views import decisions
from sim.server import OxigraphServer
from tests.reasoner.fake_world import FakeTruss, FakeWorld

SCENARIOS = Path(__file__).resolve().parents[2] / "sim" / "scenarios"


def canonical(reads: DecisionReads) -> tuple[Any, ...]:
    """What a decision's reads say, in the order that the queries define (the family's inputs,
    the hypotheses by IRI, the regions by height) and as sets where they define none."""
    return (sorted(reads.graphs, key=str), sorted(reads.executed, key=str),
            sorted(reads.detected, key=str), reads.family, reads.states,
            [r.z_min for r in reads.regions], sorted(reads.regions, key=str))


def facts(wm: WorldModel, plant: str, task: ox.NamedNode) -> list[str]:
    return sorted(map(str, QueryMachine(wm, plant, {}).decision_facts(task)))


def cut_short(wm: WorldModel) -> None:
    """A task on a plant of its own whose family's association a bound cut short."""
    plant = wm.load_plant("three_truss", "cut-short")
    wm.set_plant_pose(plant, [0.95, 0.0])
    task = wm.start_task(plant)
    scan = {s.capability: s.iri for s in wm.skills()}["RegionScan"]
    _, detections = wm.write_execution(task, ExecutionRecord(
        scan, viewpoints=[ViewpointRecord((0.5, 0.0, 0.5), (0.95, 0.0, 0.5), True)],
        detections=[DetectionRecord((0.87, 0.0, 0.36), 0.02, 5)], events=["completed"]))
    truss = wm.trusses(plant)[0].iri
    wm.write_family(task, [HypothesisRecord({detections[0]: truss})], derived_from=detections,
                    incomplete="hypothesis_bound")


@pytest.fixture(scope="module")
def stored() -> Iterator[tuple[WorldModel, WorldModel]]:
    """A server holding a 6-plant row worked by one robot (neighbour evidence taken in, a plant
    undetermined) and the four visits of a revisit (re-observed trusses), both with the paper's
    planner, an episode of the
    information-gain planner (a confirming look, its better detection superseding the weak one,
    a look from one side) and a family cut short; and the same dataset in an embedded store."""
    with OxigraphServer(memory=True) as server:
        runs = [subprocess.Popen([sys.executable, "-m", "reasoner.cli", *args,
                                  "--endpoint", server.url],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
                for args in (["row", "--scenario", str(SCENARIOS / "rows" / "row_6.toml"),
                              "--robots", "1", "--planner", "paper"],
                             ["revisit", "--scenario",
                              str(SCENARIOS / "revisits" / "four_truss_revisits.toml"),
                              "--planner", "paper"],
                             ["run", "--scenario", str(SCENARIOS / "situation_4.toml"),
                              "--episode", "3", "--planner", "infogain"])]
        for run in runs:  # all at once: their plants differ
            _, errors = run.communicate(timeout=600)
            assert run.returncode == 0, errors.decode()[-2000:]
        remote = WorldModel(endpoint=server.url)
        cut_short(remote)
        local = WorldModel()
        local.insert(list(ox.parse(remote.dump(ox.RdfFormat.N_QUADS),
                                   format=ox.RdfFormat.N_QUADS)))
        yield remote, local
        remote.close()


def count(wm: WorldModel, term: str) -> int:
    """How many quads of predicate ``hg:<term>`` the store holds."""
    _, rows = wm.run_query("PREFIX hg: <https://w3id.org/hypograph/core#>\n"
                           f"SELECT (COUNT(*) AS ?n) WHERE {{ GRAPH ?g {{ ?s hg:{term} ?o }} }}")
    return integer(rows[0], "n")


def test_the_stored_episodes_hold_what_a_decision_reads(stored: tuple[WorldModel, WorldModel]
                                                        ) -> None:
    remote, local = stored
    tasks = remote.tasks()
    assert len(tasks) == 12  # 6 plants of the row, 4 visits of one plant, 1 episode, 1 cut short
    assert {t.status for t in tasks} == {"done", "undetermined", "running"}
    reads = [local._reads_one_by_one(t.iri) for t in tasks]
    # a plant's task that started with its neighbour's evidence reads the intake's detections
    assert any("/intake/" in g.value for r in reads for g in r.graphs)
    assert any(r.views for x in reads for r in x.regions)
    assert any(r.confirms for x in reads for r in x.regions)
    assert any(x.family and x.family.incomplete for x in reads)
    assert count(local, "supersedes") and count(local, "reobserves")


def test_one_query_reads_what_the_seven_queries_read(stored: tuple[WorldModel, WorldModel]
                                                     ) -> None:
    remote, local = stored
    for task in remote.tasks():
        expected = canonical(local._reads_one_by_one(task.iri))
        assert expected[3] and expected[4], task  # every stored task has a current family
        assert canonical(remote._reads_in_one_query(task.iri)) == expected, task
        assert canonical(local._reads_in_one_query(task.iri)) == expected, task
        assert canonical(remote._reads_one_by_one(task.iri)) == expected, task


def test_a_decision_on_an_endpoint_gets_the_facts_of_the_embedded_store(
        stored: tuple[WorldModel, WorldModel]) -> None:
    remote, local = stored
    for task in remote.tasks():
        assert facts(remote, task.plant, task.iri) == facts(local, task.plant, task.iri), task


SEVEN = ["select_task_graphs", "select_executed_skills", "select_detected", "select_family_inputs",
         "select_current_family", "select_family_state", "select_looked_regions"]


@pytest.mark.parametrize(("store", "expected"), [("endpoint", ["select_decision"]),
                                                 ("embedded", SEVEN)])
def test_a_decision_is_one_query_on_an_endpoint_and_seven_on_the_embedded_store(
        request: pytest.FixtureRequest, store: str, expected: list[str]) -> None:
    world = FakeWorld([FakeTruss((0.87, 0, 0.36), hidden_from_front=True),
                       FakeTruss((0.87, 0, 0.58)), FakeTruss((0.87, 0, 0.80))])
    remote = store == "endpoint"
    with WorldModel(endpoint=request.getfixturevalue("endpoint")) if remote else WorldModel() as wm:
        plant = wm.load_plant("three_truss")
        wm.set_plant_pose(plant, [0.95, 0.0, 0.0])
        task = wm.start_task(plant)
        # Algorithm 2: the fake world's look_around finds the hidden truss (it offers no look
        # options for the information-gain planner)
        machine = QueryMachine(wm, plant, world.executors(),  # type: ignore[arg-type]
                               planner="paper")
        assert machine.run(task).status == "done"
        # the decision records name the queries that ran
        assert {q for d in decisions(wm, task)[1:] for q in d.queries} == set(expected)
        machine.prior_facts()
        sent: list[str] = []
        select = wm.select

        def recorded(query: str, *args: Any, **kwargs: Any) -> Any:
            sent.append(query)
            return select(query, *args, **kwargs)

        wm.select = recorded  # type: ignore[method-assign]
        assert any(f.name == "hypothesis" for f in machine.decision_facts(task))
        assert sent == expected
