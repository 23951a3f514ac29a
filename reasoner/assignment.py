"""The assignment of a row's plants to robots: ``rules/claims.lp`` on the claims read back.

Python only turns what :class:`~reasoner.world_model.claims.ClaimBoard` read into facts and the
answer back into an :class:`Assignment`; which claim wins, which robot has stopped, which plant
comes next and whether to wait are the rules'. :func:`try_claim` is one robot's claim of one
plant: append, wait out the settle time, read back, and work the plant only if the claim won.

Example:
    >>> from pyoxigraph import NamedNode
    >>> from reasoner.world_model.claims import ClaimBoard, RowState
    >>> plants = [NamedNode("https://example.org/p1"), NamedNode("https://example.org/p2")]
    >>> me = NamedNode("https://example.org/robot/1")
    >>> empty = RowState(claims=(), ages={}, finished=frozenset())
    >>> assign(empty, plants, me, stale_after=5.0, start=1).next == plants[1]
    True
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from pyoxigraph import NamedNode

from reasoner.errors import RuleError
from reasoner.resources import rule_file
from reasoner.rule_engine import Fact, atoms, fact, solve
from reasoner.world_model.claims import ClaimBoard, RowState


@dataclass(frozen=True)
class Assignment:
    """What the rules make of the row for one robot.

    Attributes:
        holders: the winning claim of each plant that has one (tom:Plant IRI → claim IRI).
        won: the unfinished plants this robot holds.
        next: the plant to claim next (None: nothing to claim now).
        reclaims: the stale claim that holds ``next``, which a claim on it takes over.
        wait: nothing to claim, but plants are unfinished (live robots hold them).
        row_done: every plant is finished.
    """

    holders: dict[NamedNode, NamedNode]
    won: frozenset[NamedNode]
    next: NamedNode | None
    reclaims: NamedNode | None
    wait: bool
    row_done: bool


def claim_facts(state: RowState, plants: Sequence[NamedNode], robot: NamedNode | None, *,
                stale_after: float, start: int = 0) -> list[Fact]:
    """The facts of ``rules/claims.lp``: the row (``plants`` in row order), the claims, the
    robots' ages, the finished plants, this robot and where it starts; ``stale_after`` in s."""
    facts = [fact("plant", p.value, n) for n, p in enumerate(plants)]
    facts += [fact("finished", p.value) for p in state.finished]
    for c in state.claims:
        facts.append(fact("claim", c.iri.value, c.plant.value, c.robot.value, c.rank))
        if c.reclaims is not None:
            facts.append(fact("reclaims", c.iri.value, c.reclaims.value))
        if c.released:
            facts.append(fact("released", c.iri.value))
    facts += [fact("age", r.value, max(0, ms)) for r, ms in state.ages.items()]
    facts.append(fact("stale_after", round(stale_after * 1000)))
    if robot is not None:
        facts += [fact("me", robot.value), fact("start", start)]
    return facts


def assign(state: RowState, plants: Sequence[NamedNode], robot: NamedNode | None, *,
           stale_after: float, start: int = 0) -> Assignment:
    """Solve ``rules/claims.lp`` on ``state`` for ``robot`` (see :func:`claim_facts`)."""
    result = solve([rule_file("claims")],
                   claim_facts(state, plants, robot, stale_after=stale_after, start=start),
                   max_models=1)
    if not result.models:
        raise RuleError("rules/claims.lp has no answer set for the claims of this row")
    model = result.models[0]
    nexts = [NamedNode(str(p)) for (p,) in atoms(model, "next", 1)]
    reclaims = [NamedNode(str(c)) for _, c in atoms(model, "reclaim", 2)]
    return Assignment(
        holders={NamedNode(str(p)): NamedNode(str(c)) for p, c in atoms(model, "holder", 2)},
        won=frozenset(NamedNode(str(p)) for (p,) in atoms(model, "won", 1)),
        next=nexts[0] if nexts else None,
        reclaims=reclaims[0] if reclaims else None,
        wait=bool(atoms(model, "wait", 0)),
        row_done=bool(atoms(model, "row_done", 0)),
    )


def try_claim(board: ClaimBoard, plant: NamedNode, plants: Sequence[NamedNode], *,
              reclaims: NamedNode | None = None, stale_after: float, start: int = 0,
              settle: float) -> Literal["won", "lost", "released"]:
    """Claim ``plant`` for the board's robot and say whether it may work it.

    The claim is read back ``settle`` seconds after it was written, so any claim with an
    earlier time is read too, unless its write took more than half the settle time: a claim
    whose own write took that long is released at once (a reader may have missed it), and
    the robot moves on.

    Returns:
        ``won`` (the claim holds the plant: work it), ``lost`` (another claim does), or
        ``released``.
    """
    robot = board.robot
    claim, took = board.claim(plant, reclaims=reclaims)
    if took > settle / 2:
        board.release(claim)
        return "released"
    time.sleep(settle)
    after = assign(board.state(), plants, robot, stale_after=stale_after, start=start)
    return "won" if after.holders.get(plant) == claim and plant in after.won else "lost"
