"""Several robots on one row (``hypograph row``): robots sharing one world model.

Each robot is a process of its own (multiprocessing, spawn), or with ``--scheduler`` a task on
a Dask worker of its own (:mod:`sim.parallel`), with its own world model on the shared SPARQL
endpoint; :func:`robot_main` is the same either way. A robot loops: read the run's claims, let
``rules/claims.lp`` name the next plant (:mod:`reasoner.assignment`), append a claim, wait out
the settle time, read back, and work the plant (:func:`sim.row.work_plant`) only if its claim
won; a robot that lost moves on. A thread of each robot appends heartbeats; a plant whose robot
fell silent before finishing it is reclaimed by another robot, which ends the silent robot's
task there as abandoned. The robots stop when every plant is finished. Nothing is assigned by
this process: it prepares the world model (the plants' models, the run), starts the robots,
relays what they finished, and reads the world model afterwards for the row report
(:mod:`sim.row_report`).

Without an endpoint, :func:`run_fleet` starts ``oxigraph serve`` for the run
(:class:`sim.server.OxigraphServer`) and stops it after: on the loopback address, or with a
scheduler on this machine's address toward it, where the workers of one machine or of its
network reach it. Either way every robot must reach the endpoint, and the fleet checks that
each Dask worker does before the robots start.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pyoxigraph import NamedNode

from reasoner.assignment import assign, try_claim
from reasoner.errors import HypographError, InputError, SkillError, StoreError
from reasoner.planning import DEFAULT_PLANNER
from reasoner.query_machine import QueryMachine
from reasoner.report import Report
from reasoner.rule_engine import Fact
from reasoner.vocabulary import AGENT_BASE, plant_iri
from reasoner.world_model import WorldModel
from reasoner.world_model.claims import ClaimBoard, RowTask, start_run
from sim.parallel import DaskRobots, LocalRobots, episode_lock, robots_on
from sim.row_scenario import RowScenario, load_row
from sim.server import OxigraphServer, answers

MAX_RELEASES = 5
"""A robot whose claims are released this many times in a row stops: its server is too slow for
the settle time (every claim would be released, and nothing worked)."""

Work = Callable[..., Report]
"""One robot's visit of one plant: ``work(wm, row, plant, *, episode, owner, width, planner,
on_step)`` returns the task's report (:func:`sim.row.work_plant`)."""


@dataclass(frozen=True)
class FleetOptions:
    """How the robots work the row.

    Attributes:
        episode: the row's episode (its seed is the row's seed + episode).
        width: image width in pixels.
        planner: how each task chooses its tests.
        beat: seconds between a robot's heartbeats.
        stale_after: a robot silent for longer (s) has stopped: its plant may be reclaimed.
        settle: seconds a robot waits after its claim before reading the claims back; a claim
            whose write took more than half of it is released instead of worked.
        poll: seconds a robot with nothing to claim waits before it reads again.
        deadline: seconds after which the robots still running are stopped and the run fails
            (None: no bound).
    """

    episode: int = 0
    width: int = 320
    planner: str = DEFAULT_PLANNER
    beat: float = 1.0
    stale_after: float = 10.0
    settle: float = 0.05
    poll: float = 0.2
    deadline: float | None = None


@dataclass
class FleetResult:
    """What a fleet run left: the robots' summaries of the plants they finished (in the order
    they finished), the tasks the world model holds, the robots' exits and errors, its size."""

    row: RowScenario
    robots: int
    endpoint: str
    run: NamedNode
    seconds: float
    plants: list[dict[str, Any]]
    tasks: list[RowTask]
    exits: list[int | None]
    errors: list[str]
    triples: int
    graphs: int
    lost_claims: int = 0
    released_claims: int = 0
    reclaims: int = 0
    episode: int = 0


def robot_iri(run: NamedNode, index: int) -> NamedNode:
    """The agent of robot ``index`` (1, 2, …) of ``run``: fresh per run, so a robot of an
    earlier run on the same server is never taken for one of this run."""
    return NamedNode(f"{AGENT_BASE}robot/{run.value.rsplit('/', 1)[-1]}-{index}")


# --- one robot (a process or a Dask task of its own) ----------------------------------------------------------


class _Heart(threading.Thread):
    """Appends the robot's heartbeats (on a world model of its own) until stopped."""

    def __init__(self, endpoint: str, run: NamedNode, robot: NamedNode, beat: float) -> None:
        super().__init__(daemon=True)
        self.board = ClaimBoard(WorldModel(endpoint=endpoint, load_ontology=False), run, robot)
        self.beat = beat
        self.stopped = threading.Event()

    def run(self) -> None:
        while not self.stopped.is_set():
            with contextlib.suppress(HypographError, OSError):  # the next beat may get through
                self.board.beat()
            self.stopped.wait(self.beat)

    def stop(self) -> None:
        """Stop beating (at once, not after the next beat) and let go of the connection."""
        self.stopped.set()
        self.join(timeout=10)
        self.board.wm.close()


@contextlib.contextmanager
def _decision_timer(samples: list[float]) -> Iterator[None]:
    """Time every decision's world-model queries (``QueryMachine.decision_facts``) in this
    robot process: the decision latency over HTTP the row report gives."""
    original = QueryMachine.decision_facts

    def timed(machine: QueryMachine, task: NamedNode) -> list[Fact]:
        start = time.perf_counter()
        try:
            return original(machine, task)
        finally:
            samples.append(time.perf_counter() - start)

    QueryMachine.decision_facts = timed  # type: ignore[method-assign,assignment]
    try:
        yield
    finally:
        QueryMachine.decision_facts = original  # type: ignore[method-assign]


def _summary(wm: WorldModel, report: Report, index: int, robot: NamedNode,
             decisions: list[float]) -> dict[str, Any]:
    """What a robot tells the fleet of a plant it finished (the row report's entry)."""
    task = NamedNode(report["task"])
    family = wm.current_family(task)
    evaluation = report.get("evaluation") or {}
    return {
        "plant": report["plant"], "robot": index, "agent": robot.value, "task": report["task"],
        "status": report["status"], "outcome": evaluation.get("outcome"),
        "viewpoints": report["viewpoints"], "executions": len(report["skills"]),
        "families": 0 if family is None else family.sequence,
        "conclusions": int(report["conclusion"] is not None),
        "detections": len(report["detections"]),
        "seconds": (report.get("seconds") or {}).get("total"),
        "decision_seconds": [round(s, 6) for s in decisions],
    }


def _abandon_stale(wm: WorldModel, board: ClaimBoard, stale: NamedNode, plant: str,
                   robot: NamedNode) -> None:
    """End the tasks on ``plant`` of the robot whose claim ``stale`` was reclaimed."""
    owner = next(c.robot for c in board.state().claims if c.iri == stale)
    for task in wm.unfinished_tasks(plant, owner):
        wm.abandon(task, f"its robot stopped; the plant was reclaimed by {robot.value}",
                   owner=robot)


def robot_main(index: int, robots: int, endpoint: str, run: NamedNode, row: RowScenario,
               options: FleetOptions, work: Work | None, messages: Any, stop: Any) -> int:
    """One robot's life: claim, work, next, until every plant of the row is finished.

    The same function whether it runs as a spawned process or as a task on a Dask worker
    (:mod:`sim.parallel`): it tells the fleet on ``messages`` (``put``) each plant it finished,
    each claim it lost, and an error that stopped it, and stops before its next claim once
    ``stop`` is set (``is_set``). A robot that finds signs of life of its own in the run was
    started before (a Dask worker that died while it ran, and the scheduler ran the task
    again): it stops at once, as a second robot of the same name would break the claims.

    Returns:
        0 once the row is finished; 1 after an error (its claim goes stale, and another robot
        reclaims the plant).
    """
    from sim import worker

    worker.start()  # one rig for all of this robot's visits, as an experiment's worker has
    if work is None:
        from sim.row import work_plant

        work = work_plant
    robot = robot_iri(run, index)
    heart: _Heart | None = None
    try:
        with WorldModel(endpoint=endpoint, load_ontology=False) as wm:
            wm.robot = robot  # its poses of the plants it sees are in its own base frame
            board = ClaimBoard(wm, run, robot)
            if robot in board.state().ages:
                raise HypographError("started again after its first run in this run stopped "
                                     "(a Dask worker lost); it stops, and its plant is "
                                     "reclaimed")
            heart = _Heart(endpoint, run, robot, options.beat)
            heart.start()
            plants = [plant_iri(p.name) for p in row.plants]
            names = {plant_iri(p.name): p.name for p in row.plants}
            start = (index - 1) * len(plants) // robots
            samples: list[float] = []
            released = 0
            with _decision_timer(samples):
                while not stop.is_set():
                    now = assign(board.state(), plants, robot, stale_after=options.stale_after,
                                 start=start)
                    if now.row_done:
                        return 0
                    if now.next is None:
                        time.sleep(options.poll)
                        continue
                    attempt = try_claim(board, now.next, plants, reclaims=now.reclaims,
                                        stale_after=options.stale_after, start=start,
                                        settle=options.settle)
                    released = released + 1 if attempt == "released" else 0
                    if released == MAX_RELEASES:
                        raise StoreError(f"{released} claims in a row took longer to write than "
                                         f"half the settle time ({options.settle} s): raise "
                                         "--settle")
                    if attempt != "won":
                        messages.put((attempt, index, names[now.next]))
                        continue
                    if now.reclaims is not None:
                        _abandon_stale(wm, board, now.reclaims, names[now.next], robot)
                        messages.put(("reclaimed", index, names[now.next]))
                    samples.clear()
                    with episode_lock:  # a process's visits share its rig
                        report = work(wm, row, names[now.next], episode=options.episode,
                                      owner=robot, width=options.width,
                                      planner=options.planner, on_step=None)
                    messages.put(("finished", index, _summary(wm, report, index, robot,
                                                              samples)))
            raise HypographError("stopped by the fleet")
    except BaseException as error:
        what = str(error) if isinstance(error, HypographError | SkillError) \
            else f"{type(error).__name__}: {error}"
        messages.put(("error", index, f"robot {index}: {what}"))
        return 1
    finally:  # on a Dask worker the process lives on: its heart must not
        if heart is not None:
            heart.stop()


# --- the fleet -----------------------------------------------------------------------------------


def _check_endpoint(endpoint: str) -> None:
    if not answers(endpoint, timeout=5):
        raise StoreError(f"the endpoint {endpoint} does not answer (is the SPARQL server "
                         "running? e.g. oxigraph serve --location DIR)")


def run_fleet(row: RowScenario, robots: int, endpoint: str | None = None,
              options: FleetOptions | None = None, *, work: Work | None = None,
              prepare: Callable[[WorldModel, RowScenario, int], None] | None = None,
              on_message: Callable[[str, int, Any], None] | None = None,
              scheduler: str | None = None) -> FleetResult:
    """Run ``robots`` robots on ``row`` until every plant is finished.

    Args:
        endpoint: the SPARQL endpoint to share; None starts ``oxigraph serve`` for the run
            (with ``scheduler``, listening on this machine's address toward the scheduler).
        work: one visit of one plant (default :func:`sim.row.work_plant`); a module-level
            function, as the robots are spawned processes or Dask tasks.
        prepare: loads the row's plants into the world model (default
            :func:`sim.row.prepare_row`).
        on_message: called with each robot message (``finished``, ``lost``, ``released``,
            ``reclaimed``, ``error``), the robot's index and its content, as it arrives.
        scheduler: the address of a Dask scheduler: each robot is a task on a worker of its
            own instead of a local process (:func:`sim.parallel.robots_on`).

    Raises:
        InputError: fewer than one robot; a scheduler address Dask cannot read, or a cluster
            with fewer workers than robots.
        StoreError: the endpoint does not answer (from here or from a Dask worker), or the
            server did not start.
        HypographError: the robots stopped with plants unfinished (naming a robot's error);
            no Dask scheduler answers.
    """
    if robots < 1:
        raise InputError(f"--robots {robots}: a row needs at least one robot")
    options = options or FleetOptions()
    if options.stale_after < 3 * options.beat:  # else live robots would reclaim each other
        raise InputError(f"--liveness-timeout {options.stale_after}: at least three heartbeats, "
                         f"{3 * options.beat:g} s")
    if prepare is None:
        from sim.row import prepare_row

        prepare = prepare_row
    with robots_on(scheduler, robots) as fleet, contextlib.ExitStack() as server:
        if endpoint is None:
            endpoint = server.enter_context(OxigraphServer(host=fleet.host)).url
        _check_endpoint(endpoint)
        unreached = fleet.unreached(endpoint)
        if unreached:
            raise StoreError(f"the endpoint {endpoint} does not answer from the Dask worker(s) "
                             f"{', '.join(unreached)}: give --endpoint a SPARQL server every "
                             "worker reaches")
        with WorldModel(endpoint=endpoint) as wm:
            prepare(wm, row, options.episode)
            run = start_run(wm, f"row {row.name}, episode {options.episode}, {robots} robot(s)")
            started = time.perf_counter()
            for i in range(1, robots + 1):
                fleet.start(i, robot_main, i, robots, endpoint, run, row, options, work)
            plants, errors, counts = _relay(fleet, started, options.deadline, on_message)
            errors += fleet.failures()
            exits = fleet.exits()
            seconds = time.perf_counter() - started
            board = ClaimBoard(wm, run)
            tasks = board.tasks()
            finished = {t.plant for t in tasks if t.finished}
            missing = [p.name for p in row.plants if plant_iri(p.name) not in finished]
            if missing:
                why = errors[0] if errors else "no robot said why (exit codes " + ", ".join(
                    str(code) for code in exits) + ")"
                raise HypographError(f"the robots stopped with {len(missing)} plant(s) "
                                     f"unfinished ({', '.join(missing)}): {why}")
            return FleetResult(row, robots, endpoint, run, seconds, plants, tasks, exits,
                               errors, wm.quad_count(), len(wm.graphs()),
                               lost_claims=counts["lost"], released_claims=counts["released"],
                               reclaims=counts["reclaimed"], episode=options.episode)


def _relay(fleet: LocalRobots | DaskRobots, started: float, deadline: float | None,
           on_message: Callable[[str, int, Any], None] | None
           ) -> tuple[list[dict[str, Any]], list[str], dict[str, int]]:
    """Gather the robots' messages until every robot stopped (or ``deadline`` s passed: then
    stop them): the plants they finished, their errors, their lost, released and reclaimed
    claims."""
    plants: list[dict[str, Any]] = []
    errors: list[str] = []
    counts = {"lost": 0, "released": 0, "reclaimed": 0}
    late = False
    while True:
        stopped = not fleet.running()  # before the take: a message put after is still taken
        batch = fleet.take(0.2)
        if not batch:
            if stopped:
                return plants, errors, counts
            if not late and deadline is not None and time.perf_counter() - started > deadline:
                late = True
                fleet.kill()
                errors.insert(0, f"the row was not finished within {deadline} s")
        for kind, index, content in batch:
            if kind == "finished":
                plants.append(content)
            elif kind == "error":
                errors.append(content)
            elif kind in counts:
                counts[kind] += 1
            if on_message is not None:
                on_message(kind, index, content)


def _progress(total: int) -> Callable[[str, int, Any], None]:
    done = [0]

    def show(kind: str, index: int, content: Any) -> None:
        if kind == "finished":
            done[0] += 1
            outcome = f", {content['outcome']}" if content.get("outcome") else ""
            print(f"… [{done[0]}/{total}] plant {content['plant']}: {content['status']}{outcome}, "
                  f"{content['viewpoints']} viewpoints (robot {index})", file=sys.stderr)
        elif kind == "reclaimed":
            print(f"… robot {index} reclaims plant {content} (its robot stopped)", file=sys.stderr)
        elif kind == "error":
            print(f"… {content}", file=sys.stderr)

    return show


def cmd_row(args: argparse.Namespace) -> int:
    """``hypograph row``."""
    from sim.row_report import format_row_report, row_report

    path = Path(args.scenario)
    if not path.is_file():
        raise InputError(f"{path}: no such row scenario file")
    row = load_row(path)
    if not 0 <= args.episode < row.episodes:
        raise InputError(f"--episode {args.episode}: row {row.name!r} has episodes 0 to "
                         f"{row.episodes - 1}")
    options = FleetOptions(episode=args.episode, width=args.width, planner=args.planner,
                           settle=args.settle, stale_after=args.liveness_timeout)
    result = run_fleet(row, args.robots, args.endpoint, options,
                       on_message=_progress(len(row.plants)), scheduler=args.scheduler)
    report = row_report(result)
    print(json.dumps(report, indent=2) if args.json else format_row_report(report))
    return 0
