"""The query machine: the paper's Algorithms 1 and 2, with the decisions taken by ASP rules.

Each decision reads the world model (queries), turns the answers into facts, and runs
``rules/decide.lp`` (hypotheses, task, skill plan). What to do next comes from the rules; where
and how from queries; the skill executors are injected by name, as the skill descriptions in the
world model name them. Every decision is recorded in the world model with the rules it ran, the
atoms they derived and the queries it used, so each step can be traced with SPARQL afterwards.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import clingo
from pyoxigraph import NamedNode

from reasoner.association import AssociationOutcome, Associator, mm
from reasoner.errors import RuleError, SkillError
from reasoner.records import DetectionRecord, ExecutionRecord, SkillDescription
from reasoner.resources import rule_file
from reasoner.rule_engine import atoms, fact, solve
from reasoner.skill_request import SkillRequest, look_request, scan_request
from reasoner.world_model import WorldModel

_log = logging.getLogger("hypograph")

CAPABILITIES = {"RegionScan": "region_scan", "TargetedLook": "targeted_look"}
PRIOR_QUERIES = ("select_skills", "select_required_trusses")
DECISION_QUERIES = ("select_task_graphs", "select_executed_skills", "select_current_family",
                    "select_family_state", "select_looked_regions")


SkillExecutor = Callable[[SkillRequest], ExecutionRecord]
"""Runs one skill: gets a request, returns what it saw (viewpoints, detections, events)."""


@dataclass
class Timing:
    """Where the time of an episode went (seconds)."""

    queries: float = 0.0
    rules: float = 0.0
    association: float = 0.0
    skills: float = 0.0


@dataclass
class TaskOutcome:
    """How a task ended."""

    task: NamedNode
    status: str
    concluded: NamedNode | None = None
    decisions: int = 0
    associations: list[AssociationOutcome] = field(default_factory=list)
    timing: Timing = field(default_factory=Timing)


@dataclass(frozen=True)
class _Decision:
    atoms: frozenset[clingo.Symbol]

    def has(self, name: str) -> bool:
        return bool(atoms(self.atoms, name, 0))

    def get(self, name: str, arity: int) -> list[tuple[int | str, ...]]:
        return atoms(self.atoms, name, arity)


def _same_size(a: int, b: int) -> bool:
    """Whether clusters of ``a`` and ``b`` tomatoes can be the same truss seen twice (a cluster
    of two merged trusses is not the same object as one of them seen alone)."""
    return abs(a - b) <= max(3.0, 0.35 * max(a, b))


class QueryMachine:
    """Runs a task on one plant until it is done or no skill is left.

    Args:
        wm: the world model.
        plant: the plant of the task.
        executors: skill executors by the executor name of their description
            (``hg:executorName``), e.g. ``{"scan": …, "look_around": …}``.
        tolerance: measurement tolerance (m) used by the rules.
        max_hypotheses: bound on the hypotheses of one family.
        max_decisions: safety bound on the loop.
        reobserve_radius: a new detection this close (m) to an earlier one of a similar number
            of tomatoes is the same truss seen again (kept, marked, and not matched twice).
        on_step: called after each decision with a one-line description (for progress output).
    """

    def __init__(
        self,
        wm: WorldModel,
        plant: str,
        executors: Mapping[str, SkillExecutor],
        *,
        tolerance: float = 0.02,
        max_hypotheses: int = 32,
        max_decisions: int = 40,
        reobserve_radius: float = 0.06,
        on_step: Callable[[str], None] | None = None,
    ) -> None:
        self.wm = wm
        self.plant = plant
        self.executors = dict(executors)
        self.associator = Associator(wm, plant, tolerance=tolerance, max_hypotheses=max_hypotheses)
        self.max_decisions = max_decisions
        self.reobserve_radius = reobserve_radius
        self.on_step = on_step or (lambda _: None)
        self._prior: list[clingo.Symbol] | None = None
        self._skills: list[SkillDescription] | None = None   # prior, read once per task
        self._ranks: dict[str, int] | None = None

    # --- facts ------------------------------------------------------------------------------

    def prior_facts(self) -> list[clingo.Symbol]:
        """The facts that hold for the whole task (Algorithm 1 queries them before its loop):
        the skills the robot has and what they measure, and the trusses to localise."""
        if self._prior is None:
            facts: list[clingo.Symbol] = []
            for s in self.wm.skills():
                facts.append(fact("skill", s.iri.value))
                if s.capability in CAPABILITIES:
                    facts.append(fact("capability", s.iri.value,
                                      clingo.Function(CAPABILITIES[s.capability])))
            facts += [fact("required", t.value) for t in self.wm.required_trusses(self.plant)]
            self._prior = facts
        return self._prior

    def decision_facts(self, task: NamedNode) -> list[clingo.Symbol]:
        """The facts of one decision, all from world-model queries."""
        facts = list(self.prior_facts())
        graphs = self.wm.task_graphs(task)
        facts += [fact("executed", s.value) for s in self.wm.executed_skills(task, graphs=graphs)]
        for h in self.wm.family_state(task, self.plant):
            facts.append(fact("hypothesis", h.iri.value, h.family.value))
            facts += [fact("assoc", h.iri.value, d.value, t.value)
                      for d, t in h.associations.items()]
            for t, predicted in h.missing.items():
                facts.append(fact("missing", h.iri.value, t.value))
                if predicted is not None:
                    facts.append(fact("predicted", h.iri.value, t.value, mm(predicted[0]),
                                      mm(predicted[1])))
        for r in self.wm.looked_regions(task, graphs=graphs):
            facts.append(fact("looked", r.iri.value, mm(r.z_min), mm(r.z_max)))
            if r.empty:
                facts.append(fact("empty", r.iri.value, mm(r.z_min), mm(r.z_max)))
        return facts

    # --- the loop -----------------------------------------------------------------------------

    def run(self, task: NamedNode) -> TaskOutcome:
        """Run ``task`` to its end; return how it ended."""
        outcome = TaskOutcome(task, "running")
        refuted_recorded: set[str] = set()
        family: NamedNode | None = None
        for _ in range(self.max_decisions):
            t0 = time.perf_counter()
            facts = self.decision_facts(task)
            t1 = time.perf_counter()
            result = solve([rule_file("decide")], facts, max_models=1)
            t2 = time.perf_counter()
            outcome.timing.queries += t1 - t0
            outcome.timing.rules += t2 - t1
            if not result.models:
                raise RuleError("rules/decide.lp has no answer set for the facts of this decision")
            d = _Decision(result.models[0])
            outcome.decisions += 1
            status = "done" if d.has("done") else "undetermined" if d.has("undetermined") else "running"
            shown = sorted(str(a) for a in d.atoms if a.name in (
                "refuted", "concluded", "done", "done_with", "undetermined", "continue", "plan",
                "no_consistent"))
            queries = DECISION_QUERIES if outcome.decisions > 1 else PRIOR_QUERIES + DECISION_QUERIES
            decision = self.wm.write_decision(task, rule_files=["decide.lp"], atoms=shown,
                                              queries=queries, status=status)
            for h, region, truss in d.get("refuted", 3):
                if h not in refuted_recorded:
                    refuted_recorded.add(str(h))
                    execution = NamedNode(str(region).rsplit("/region", 1)[0])
                    self.wm.refute(NamedNode(str(h)), truss=NamedNode(str(truss)),
                                   region=NamedNode(str(region)), execution=execution,
                                   decision=decision)
            if status == "done":
                (h,) = d.get("done_with", 1)[0]
                outcome.concluded = NamedNode(str(h))
                self.wm.conclude(task, outcome.concluded, decision=decision)
                outcome.status = "done"
                self.on_step(f"done: concluded {outcome.concluded.value}")
                return outcome
            if d.get("no_consistent", 1) and family is not None:
                # every hypothesis of the family is refuted: match again, with the evidence
                self.on_step("every hypothesis refuted: associating again with the evidence")
                family = self._associate(task, outcome, family, decision)
                if family is None:
                    outcome.status = "undetermined"
                    return outcome
                continue
            if status == "undetermined":
                outcome.status = "undetermined"
                self.on_step("undetermined: hypotheses remain and no skill is left")
                return outcome
            request = self._next_request(d)
            if request is None:
                outcome.status = "undetermined"
                return outcome
            new = self._execute(task, request, outcome)
            if new or family is None:
                family = self._associate(task, outcome, family, decision)
                if family is None:
                    outcome.status = "undetermined"
                    return outcome
        _log.warning("the task stopped after %d decisions (max_decisions)", self.max_decisions)
        outcome.status = "undetermined"
        return outcome

    def _associate(
        self, task: NamedNode, outcome: TaskOutcome, family: NamedNode | None, decision: NamedNode
    ) -> NamedNode | None:
        result = self.associator.associate(task, revises=family, decision=decision)
        outcome.associations.append(result)
        outcome.timing.association += result.seconds
        if result.family is None:
            self.on_step("no consistent hypothesis: the detections fit no matching to the model")
            return None
        self.on_step(f"association: {len(result.hypotheses)} hypothesis(es)")
        return result.family

    def _skill(self, iri: str) -> SkillDescription:
        if self._skills is None:
            self._skills = self.wm.skills()
        for s in self._skills:
            if s.iri.value == iri:
                return s
        raise RuleError(f"the rules planned {iri}, which the world model does not describe")

    def _next_request(self, d: _Decision) -> SkillRequest | None:
        """Configure the first planned skill from queries (region scan first, lowest truss next)."""
        scans = d.get("plan", 1)
        if scans:
            return scan_request(self.wm, self.plant, self._skill(str(scans[0][0])))
        looks = d.get("plan", 3)
        if not looks:
            return None
        if self._ranks is None:
            self._ranks = {t.iri.value: t.rank for t in self.wm.trusses(self.plant)}
        ranks = self._ranks
        targets = {(str(h), str(t)): (int(lo), int(hi)) for h, t, lo, hi in d.get("target", 4)}
        s, h, t = min(looks, key=lambda p: (ranks.get(str(p[2]), 0), str(p[1])))
        lo, hi = targets[(str(h), str(t))]
        return look_request(self.wm, self.plant, self._skill(str(s)), NamedNode(str(t)),
                            (lo / 1000.0, hi / 1000.0), NamedNode(str(h)))

    def _execute(self, task: NamedNode, request: SkillRequest, outcome: TaskOutcome) -> int:
        """Run the executor named by the skill description; write what it saw. Returns the
        number of new (not re-observed) detections."""
        executor = self.executors.get(request.skill.executor)
        if executor is None:
            raise SkillError(f"no executor registered for {request.skill.label} "
                             f"({request.skill.executor!r})")
        what = request.skill.label + (f" for {request.truss.value.rsplit('/', 1)[-1]}"
                                      if request.truss is not None else "")
        t0 = time.perf_counter()
        record = executor(request)
        outcome.timing.skills += time.perf_counter() - t0
        known = self.wm.detections(task)
        detections = []
        new = 0
        for det in record.detections:
            near = [k for k in known if math.dist(k.position, det.position) < self.reobserve_radius
                    and _same_size(k.tomatoes, det.tomatoes)]
            if near:
                closest = min(near, key=lambda k: math.dist(k.position, det.position))
                detections.append(DetectionRecord(det.position, det.spread, det.tomatoes,
                                                  reobserves=closest.iri))
            else:
                detections.append(det)
                new += 1
        record.detections = detections
        record.hypothesis, record.target, record.looked = (
            request.hypothesis, request.truss, request.looked)
        reached = any(v.reached for v in record.viewpoints)
        record.found_empty = request.looked is not None and reached and "nothing_seen" in record.events
        self.wm.write_execution(task, record)
        self.on_step(f"{what}: {sum(v.reached for v in record.viewpoints)}/{len(record.viewpoints)} "
                     f"viewpoints, {len(detections)} detection(s), {new} new, "
                     f"events {' '.join(dict.fromkeys(record.events)) or '-'}")
        return new
