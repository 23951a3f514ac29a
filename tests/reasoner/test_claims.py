"""Claims in the world model: ranked alike by every reader, one winner however robots race.

A claim is appended, never changed; the claims are read back ranked by time, then IRI, and
``rules/claims.lp`` names the winner, so robots that race for one plant agree on which of them
works it. A plant is finished by a task of the run that ended done or undetermined.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest
from pyoxigraph import Literal, NamedNode, Quad

from reasoner.assignment import assign, try_claim
from reasoner.store import Row
from reasoner.vocabulary import XSD_DATETIME, plant_iri
from reasoner.world_model import WorldModel
from reasoner.world_model.claims import ClaimBoard, claim_quads, heartbeat_quads, start_run
from reasoner.world_model.hypotheses import conclusion_quads
from reasoner.world_model.terms import now

R1 = NamedNode("https://example.org/robot/1")
R2 = NamedNode("https://example.org/robot/2")


def _at(stamp: str) -> Literal:
    return Literal(stamp, datatype=XSD_DATETIME)


def _claim(name: str) -> NamedNode:
    return NamedNode(f"https://example.org/claim/{name}")


def test_claims_are_ranked_by_time_then_by_iri(wm: WorldModel) -> None:
    run = start_run(wm, "test row")
    plant = plant_iri("p1")
    wm.insert(claim_quads(_claim("a-late"), run, plant, R1, _at("2026-01-01T12:00:00.002+00:00")))
    wm.insert(claim_quads(_claim("c"), run, plant, R2, _at("2026-01-01T12:00:00.001+00:00")))
    wm.insert(claim_quads(_claim("b"), run, plant, R1, _at("2026-01-01T12:00:00.001+00:00"),
                          reclaims=_claim("c")))
    claims = ClaimBoard(wm, run).state().claims
    assert [(c.iri, c.rank) for c in claims] == [(_claim("b"), 0), (_claim("c"), 1),
                                                 (_claim("a-late"), 2)]
    assert [c.reclaims for c in claims] == [_claim("c"), None, None]


def test_a_claim_of_another_run_is_not_read(wm: WorldModel) -> None:
    first, second = start_run(wm, "first"), start_run(wm, "second")
    ClaimBoard(wm, first, R1).claim("p1")
    assert ClaimBoard(wm, second, R1).state().claims == ()


def test_a_release_is_read_and_the_robots_ages_come_from_their_signs_of_life(
    wm: WorldModel,
) -> None:
    run = start_run(wm, "test row")
    board = ClaimBoard(wm, run, R1)
    claim, took = board.claim("p1")
    assert took >= 0
    board.release(claim)
    old = _at("2020-01-01T00:00:00.000+00:00")
    wm.insert(heartbeat_quads(NamedNode("https://example.org/beat/1"), run, R2, old))
    state = board.state()
    assert [c.released for c in state.claims] == [True]
    assert 0 <= state.ages[R1] < 60_000, "R1's claim is its latest sign of life"
    assert state.ages[R2] > 10**8, "R2's only heartbeat is years old"
    board.beat()
    assert set(board.state().ages) == {R1, R2}


def test_a_plant_is_finished_by_a_task_of_the_run_that_ended(wm: WorldModel) -> None:
    for name in ("p1", "p2", "p3"):
        wm.load_plant("three_truss", name)
    run = start_run(wm, "test row")
    board = ClaimBoard(wm, run, R1)
    for name in ("p1", "p2", "p3"):
        board.claim(name)
    done = wm.start_task("p1", owner=R1)
    wm.write_decision(done, rule_files=["decide.lp"], atoms=["done"], queries=[], status="done")
    undetermined = wm.start_task("p2", owner=R1)
    wm.write_decision(undetermined, rule_files=["decide.lp"], atoms=["undetermined"], queries=[],
                      status="undetermined")
    running = wm.start_task("p3", owner=R1)
    wm.write_decision(running, rule_files=["decide.lp"], atoms=["continue"], queries=[],
                      status="running")
    elsewhere = wm.start_task("p3", owner=R2)  # R2 never claimed in this run
    wm.write_decision(elsewhere, rule_files=["decide.lp"], atoms=["done"], queries=[],
                      status="done")
    assert board.state().finished == {plant_iri("p1"), plant_iri("p2")}
    tasks = {t.task: t for t in board.tasks()}
    assert set(tasks) == {done, undetermined, running}
    assert [tasks[t].finished for t in (done, undetermined, running)] == [1, 1, 0]


EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "rows" / "plants_not_concluded.rq"


def test_the_example_query_lists_the_plants_not_yet_concluded_and_who_claimed_them() -> None:
    wm = WorldModel()
    for name in ("p1", "p2", "p3", "p4", "p5"):
        wm.load_plant("three_truss", name)
    board = ClaimBoard(wm, start_run(wm, "test row"), R1)
    for name in ("p1", "p2", "p5"):
        board.claim(name)
    wm.start_task("p1", owner=R1)  # still running
    undetermined = wm.start_task("p2", owner=R1)
    wm.write_decision(undetermined, rule_files=[], atoms=["undetermined"], queries=[],
                      status="undetermined")
    wm.abandon(wm.start_task("p4", owner=R2), "its run stopped")
    concluded = wm.start_task("p5", owner=R1)
    wm.insert(conclusion_quads(concluded, NamedNode(f"{concluded.value}/family/1/hypothesis/1"),
                               {}, now()))
    _, rows = wm.run_query(EXAMPLE.read_text(), default_graph=wm.graphs(),
                           named_graphs=wm.graphs())
    def value(row: Row, key: str) -> str:
        term = row.get(key)  # an empty GROUP_CONCAT may come back unbound
        return term.value if isinstance(term, Literal) else ""

    assert [(r["plant"], int(value(r, "tasks")), value(r, "states"), value(r, "claimedBy"))
            for r in rows] == [
        (plant_iri("p1"), 1, "running", R1.value),
        (plant_iri("p2"), 1, "undetermined", R1.value),
        (plant_iri("p3"), 0, "", ""),
        (plant_iri("p4"), 1, "abandoned", ""),
    ]


# --- racing on a shared server ---------------------------------------------------------------

SETTLE = 0.2


def _race(barrier: Any, url: str, run: NamedNode, robot: NamedNode, pause: float, delay: float,
          results: Any) -> None:
    """Claim plant p1 ``pause`` s after every racer is about to, the claim's write taking
    ``delay`` s more (a slow network), and tell whether the claim won."""
    wm = WorldModel(endpoint=url, load_ontology=False)
    insert = wm.insert

    def slow_insert(quads: Sequence[Quad]) -> None:
        time.sleep(delay)
        insert(quads)

    wm.insert = slow_insert  # type: ignore[method-assign]
    board = ClaimBoard(wm, run, robot)
    barrier.wait(timeout=120)
    time.sleep(pause)
    attempt = try_claim(board, plant_iri("p1"), [plant_iri("p1")], stale_after=60.0,
                        settle=SETTLE)
    results.put((robot.value, attempt))


# (pause before the claim, delay of its write) per racer, and which racer wins
@pytest.mark.parametrize(("racers", "winner"), [
    # at once: the earlier claim wins, the later reads it back and loses
    (((0.0, 0.0), (0.01, 0.0)), 0),
    # the earlier claim lands after the later one: the settle time lets the later read it back
    (((0.0, 0.06), (0.01, 0.0)), 0),
    # the earlier claim lands after the later was read back: it is released, the later wins
    (((0.0, 0.35), (0.01, 0.0)), 1),
    (((0.0, 0.0), (0.01, 0.0), (0.02, 0.0), (0.03, 0.0)), 0),
], ids=["two-at-once", "earlier-lands-late", "earlier-lands-too-late", "four-at-once"])
def test_robots_claiming_one_plant_at_once_leave_exactly_one_winner(
    endpoint: str, racers: tuple[tuple[float, float], ...], winner: int
) -> None:
    wm = WorldModel(endpoint=endpoint)
    run = start_run(wm, "race")
    robots = [NamedNode(f"https://example.org/robot/{i}") for i in range(len(racers))]
    context = multiprocessing.get_context("spawn")
    barrier, results = context.Barrier(len(robots)), context.Queue()
    workers = [context.Process(target=_race, args=(barrier, endpoint, run, r, *timing, results))
               for r, timing in zip(robots, racers, strict=True)]
    for worker in workers:
        worker.start()
    outcomes = dict(results.get(timeout=180) for _ in workers)
    for worker in workers:
        worker.join(timeout=60)
        assert worker.exitcode == 0
    assert [r.value for r in robots if outcomes[r.value] == "won"] == [robots[winner].value], \
        outcomes
    # and every reader, of any robot or none, names the winner's claim the holder
    state = ClaimBoard(wm, run).state()
    (claim,) = [c.iri for c in state.claims if c.robot == robots[winner]]
    for reader in [None, *robots]:
        holders = assign(state, [plant_iri("p1")], reader, stale_after=60.0).holders
        assert holders == {plant_iri("p1"): claim}
