"""Claims: which robot works which plant of a row, as data in the world model.

Several robots share one world model on a SPARQL server, which does not detect write-write
conflicts, so the assignment is append-only: a robot appends a claim on a plant (a fresh IRI,
its robot, its time) to the claims graph (``CLAIMS_GRAPH``), waits out a settle time and reads
every claim of the run back; ``rules/claims.lp`` names the winner from the claims alone
(earliest, then smallest IRI), so every reader agrees and two robots racing for one plant never
both work it. Robots append heartbeats while they run; a winning claim whose robot fell silent
before its plant was finished is reclaimed by a new claim that names it. A plant is finished
when a task of the run on it ended done or undetermined (``select_finished_plants``).

The settle time is what makes a read after a claim complete: a claim with an earlier time than
this robot's was written before this robot's read, unless its own write took longer than the
settle time, and a robot whose write took that long releases its claim (``hg:releasedAt``)
instead of working the plant. Robots on several hosts need clocks agreeing to well within it.

:class:`ClaimBoard` reads and writes one run's claims for one robot (or for a watcher with no
robot); the quads are built by pure functions that can be checked without a store.

Example:
    >>> from reasoner.world_model import WorldModel
    >>> wm = WorldModel()
    >>> plant = wm.load_plant("three_truss")
    >>> run = start_run(wm, "a row of one")
    >>> robot = NamedNode("https://example.org/robot/1")
    >>> board = ClaimBoard(wm, run, robot)
    >>> claim, _ = board.claim(plant)
    >>> [(c.iri, c.robot) for c in board.state().claims] == [(claim, robot)]
    True
"""

from __future__ import annotations

import datetime as dt
import time
import uuid
from dataclasses import dataclass

from pyoxigraph import Literal, NamedNode, Quad

from reasoner.store import Row
from reasoner.vocabulary import (
    CLAIMS_GRAPH,
    HG,
    HYPOTHESIS_INDEX_GRAPH,
    PROV,
    RDF_TYPE,
    RDFS_LABEL,
    RUN_BASE,
    plant_iri,
)
from reasoner.world_model.session import Session
from reasoner.world_model.terms import integer, node, now, optional_node, text


@dataclass(frozen=True)
class Claim:
    """One claim as read back: on which plant (the tom:Plant IRI), by which robot, its rank
    among the run's claims (earliest first), the claim it reclaims, whether it was released."""

    iri: NamedNode
    plant: NamedNode
    robot: NamedNode
    rank: int
    reclaims: NamedNode | None
    released: bool


@dataclass(frozen=True)
class RowState:
    """What a robot reads before it decides: the run's claims, how long ago (ms, by the reader's
    clock) each robot last showed a sign of life, and the plants finished so far."""

    claims: tuple[Claim, ...]
    ages: dict[NamedNode, int]
    finished: frozenset[NamedNode]


@dataclass(frozen=True)
class RowTask:
    """A task a robot of the run started, and what the world model holds of it."""

    task: NamedNode
    plant: NamedNode
    robot: NamedNode
    executions: int
    families: int
    conclusions: int
    finished: int


def fresh(kind: str) -> NamedNode:
    """A fresh IRI ``…/run/KIND/HEX`` for a run, a claim or a heartbeat."""
    return NamedNode(f"{RUN_BASE}{kind}/{uuid.uuid4().hex}")


def run_quads(run: NamedNode, label: str, started: Literal) -> list[Quad]:
    """The node of a row run, started at ``started``."""
    g = CLAIMS_GRAPH
    return [Quad(run, RDF_TYPE, HG.RowRun, g), Quad(run, RDFS_LABEL, Literal(label), g),
            Quad(run, PROV.startedAtTime, started, g)]


def claim_quads(claim: NamedNode, run: NamedNode, plant: NamedNode, robot: NamedNode,
                at: Literal, *, reclaims: NamedNode | None = None) -> list[Quad]:
    """``robot``'s claim on ``plant`` in ``run``, made at ``at`` (taking over ``reclaims``)."""
    g = CLAIMS_GRAPH
    quads = [Quad(claim, RDF_TYPE, HG.Claim, g), Quad(claim, HG.inRun, run, g),
             Quad(claim, HG.claimsPlant, plant, g), Quad(claim, PROV.wasAttributedTo, robot, g),
             Quad(claim, PROV.generatedAtTime, at, g), Quad(robot, RDF_TYPE, PROV.Agent, g)]
    if reclaims is not None:
        quads.append(Quad(claim, HG.reclaims, reclaims, g))
    return quads


def heartbeat_quads(beat: NamedNode, run: NamedNode, robot: NamedNode, at: Literal) -> list[Quad]:
    """A sign of life of ``robot`` in ``run`` at ``at``."""
    g = CLAIMS_GRAPH
    return [Quad(beat, RDF_TYPE, HG.Heartbeat, g), Quad(beat, HG.inRun, run, g),
            Quad(beat, PROV.wasAttributedTo, robot, g), Quad(beat, PROV.generatedAtTime, at, g)]


def start_run(wm: Session, label: str) -> NamedNode:
    """Write a new row run (its node only: the robots' claims name it) and return its IRI."""
    run = fresh("row")
    wm.insert(run_quads(run, label, now()))
    return run


def _age_ms(stamp: str, reference: dt.datetime) -> int:
    return int((reference - dt.datetime.fromisoformat(stamp)).total_seconds() * 1000)


class ClaimBoard:
    """The claims of one row run, as one robot reads and writes them.

    Args:
        wm: the world model (on the shared endpoint).
        run: the row run.
        robot: the agent this board claims for; None for a reader that only watches.
    """

    def __init__(self, wm: Session, run: NamedNode, robot: NamedNode | None = None) -> None:
        self.wm = wm
        self.run = run
        self.robot = robot

    def _robot(self) -> NamedNode:
        if self.robot is None:
            raise ValueError("a claim board without a robot only reads")
        return self.robot

    def claim(self, plant: str | NamedNode, *, reclaims: NamedNode | None = None
              ) -> tuple[NamedNode, float]:
        """Append this robot's claim on ``plant`` (a name or the tom:Plant IRI).

        Returns:
            The claim's IRI, and the seconds from taking its time to the end of its write
            (past the settle time, release it: :meth:`release`).
        """
        iri = plant if isinstance(plant, NamedNode) else plant_iri(plant)
        claim = fresh("claim")
        started = time.monotonic()
        self.wm.insert(claim_quads(claim, self.run, iri, self._robot(), now(), reclaims=reclaims))
        return claim, time.monotonic() - started

    def release(self, claim: NamedNode) -> None:
        """Give ``claim`` up unworked: from now on it counts for nothing."""
        self.wm.insert([Quad(claim, HG.releasedAt, now(), CLAIMS_GRAPH)])

    def beat(self) -> None:
        """Append a heartbeat of this robot."""
        self.wm.insert(heartbeat_quads(fresh("heartbeat"), self.run, self._robot(), now()))

    def state(self) -> RowState:
        """The run's claims, the robots' ages and the finished plants, as read now."""
        inputs = {"run": self.run}
        rows = self.wm.select("select_claims", inputs, default_graph=[CLAIMS_GRAPH])
        claims = tuple(
            Claim(node(r, "claim"), node(r, "plant"), node(r, "robot"), rank,
                  optional_node(r, "reclaims"), "released" in r)
            for rank, r in enumerate(rows))
        reference = dt.datetime.now(dt.UTC)
        ages = {node(r, "robot"): _age_ms(text(r, "latest"), reference)
                for r in self.wm.select("select_signs_of_life", inputs,
                                        default_graph=[CLAIMS_GRAPH])}
        finished = frozenset(node(r, "plant") for r in self.wm.select(
            "select_finished_plants", inputs,
            default_graph=[CLAIMS_GRAPH, HYPOTHESIS_INDEX_GRAPH]))
        return RowState(claims, ages, finished)

    def tasks(self) -> list[RowTask]:
        """The tasks the run's robots started, with their executions, families, conclusions
        and finishing decisions as counted in the world model."""
        rows: list[Row] = self.wm.select(
            "select_row_tasks",
            {"run": self.run, "claims": CLAIMS_GRAPH, "index": HYPOTHESIS_INDEX_GRAPH})
        return [RowTask(node(r, "task"), node(r, "plant"), node(r, "robot"),
                        integer(r, "executions"), integer(r, "families"),
                        integer(r, "conclusions"), integer(r, "finished"))
                for r in rows]
