"""The query machine: the paper's Algorithms 1 and 2, with every decision taken by ASP rules.

Each decision reads the world model (queries), turns the answers into facts, and runs
``rules/decide.lp``: which hypotheses the evidence refutes, whether the detections must be matched
again, whether the task is done, and which skill runs next. Python then does what the rules chose,
in the order ``decide.lp`` documents: where and how comes from queries, and the skill executors
are injected by name, as the skill descriptions in the world model name them. Which new detection
re-observes an earlier one is ``rules/reobservation.lp``'s choice. Every decision is recorded in the
world model with the rules it ran, the atoms they derived and the queries it used, so each step
can be traced with SPARQL afterwards.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from pyoxigraph import NamedNode

from reasoner.association import (
    MAX_HYPOTHESES,
    SOLVE_TIMEOUT,
    AssociationOutcome,
    Associator,
    mm,
)
from reasoner.errors import InputError, RuleError, SkillError
from reasoner.planning import (
    DEFAULT_PLANNER,
    PLANNERS,
    LookOptions,
    confirm_option_facts,
    look_option_facts,
    matched_elsewhere,
    view_set_term,
)
from reasoner.records import ExecutionRecord, LookedRegion, SkillDescription
from reasoner.resources import rule_file
from reasoner.rule_engine import AnswerSet, Fact, Value, atoms, constant, fact, solve
from reasoner.skill_request import (
    LookOption,
    SkillRequest,
    confirm_request,
    look_request,
    scan_request,
)
from reasoner.vocabulary import local_name
from reasoner.world_model import WorldModel

_log = logging.getLogger("hypograph")

CAPABILITIES = {"RegionScan": "region_scan", "TargetedLook": "targeted_look"}
PRIOR_QUERIES = ("select_skills", "select_trusses", "select_required_trusses")
DECISION_QUERIES = ("select_task_graphs", "select_executed_skills", "select_detected",
                    "select_family_inputs", "select_current_family", "select_family_state",
                    "select_looked_regions")
SHOWN = ("refuted", "concluded", "associate", "done", "done_with", "undetermined", "continue",
         "next", "no_consistent", "cut_short", "chosen", "views", "score", "confirm", "weak", "unconfirmed",
         "harvested", "unfilled", "scan_windows", "disputed", "one_side")
"""The atoms of ``decide.lp`` a decision record keeps (the rest follow from them)."""


SkillExecutor = Callable[[SkillRequest], ExecutionRecord]
"""Runs one skill: gets a request, returns what it saw (viewpoints, detections, events)."""


@dataclass
class Timing:
    """Where the time of an episode went (seconds)."""

    queries: float = 0.0
    rules: float = 0.0
    association: float = 0.0


@dataclass
class TaskOutcome:
    """How a task ended; ``reason`` says why when it ended undetermined."""

    task: NamedNode
    status: str
    reason: str = ""
    concluded: NamedNode | None = None
    decisions: int = 0
    associations: list[AssociationOutcome] = field(default_factory=list)
    timing: Timing = field(default_factory=Timing)


class _CutShort(Exception):
    """A solve of the decision itself ran past its time bound."""


_REASONS = {
    "no_consistent": "no hypothesis is consistent with the evidence",
    "no_skill_left": "hypotheses remain and no skill is left",
    "cut_short(time_bound)": "the association ran past its time bound: the family is "
                             "incomplete, nothing is concluded from it",
    "cut_short(hypothesis_bound)": "the association found more optimal matchings than the "
                                   "hypothesis bound: the family is incomplete, nothing is "
                                   "concluded from it",
}


def _why(d: _Decision) -> str:
    reasons = [str(r) for (r,) in d.get("undetermined", 1)]
    return "; ".join(_REASONS.get(r, r) for r in reasons) or "nothing is left to do"


@dataclass(frozen=True)
class _Decision:
    atoms: AnswerSet

    def has(self, name: str) -> bool:
        return bool(atoms(self.atoms, name, 0))

    def get(self, name: str, arity: int) -> list[tuple[Value, ...]]:
        return atoms(self.atoms, name, arity)


class QueryMachine:
    """Runs a task on one plant until it is done or nothing is left to do.

    Args:
        wm: the world model.
        plant: the plant of the task.
        executors: skill executors by the executor name of their description
            (``hg:executorName``), e.g. ``{"scan": …, "look_around": …}``.
        tolerance: measurement tolerance (m) used by the rules.
        max_hypotheses: bound on the hypotheses of one family (None: the world model's
            ``hg:ReasoningBounds`` if it states one, else 32); a family with more is incomplete.
        solve_timeout: bound (s) on each clingo solve (None: the world model's, else 5 s); an
            association past it gives an incomplete family, a decision past it ends the task.
            Either way the task ends undetermined, never concluded from a truncated result.
        max_decisions: safety bound on the loop.
        reobserve_radius: a new detection closer than this (m) to an earlier one of a similar
            size may be the same truss seen again (``rules/reobservation.lp`` decides).
        on_step: called after each decision with a one-line description (for progress output).
        planner: ``paper`` (Algorithm 2: every truss missing under any hypothesis, lowest
            first, the region scan over the paper's ROI) or ``infogain`` (the test that removes
            most uncertainty per unit of cost, ``rules/test_selection.lp``, and the region scan
            over the model's truss windows only; the default, measured better: see the README).
        look_options: the viewpoint sets a targeted look may use (geometry, from the skill
            executors): what the ``infogain`` planner weighs. Without it, that planner knows
            no test but the region scan.
    """

    def __init__(
        self,
        wm: WorldModel,
        plant: str,
        executors: Mapping[str, SkillExecutor],
        *,
        tolerance: float = 0.02,
        max_hypotheses: int | None = None,
        solve_timeout: float | None = None,
        max_decisions: int = 40,
        reobserve_radius: float = 0.06,
        on_step: Callable[[str], None] | None = None,
        planner: str = DEFAULT_PLANNER,
        look_options: LookOptions | None = None,
    ) -> None:
        if planner not in PLANNERS:
            raise InputError(f"planner {planner!r}: choose one of {', '.join(PLANNERS)}")
        self.planner = planner
        self.look_options = look_options
        self.wm = wm
        self.plant = plant
        self.executors = dict(executors)
        configured = wm.reasoning_bounds()
        self.max_hypotheses = (max_hypotheses if max_hypotheses is not None else
                               configured[0] if configured[0] is not None else MAX_HYPOTHESES)
        self.solve_timeout = (solve_timeout if solve_timeout is not None else
                              configured[1] if configured[1] is not None else SOLVE_TIMEOUT)
        self.associator = Associator(wm, plant, tolerance=tolerance,
                                     max_hypotheses=self.max_hypotheses,
                                     solve_timeout=self.solve_timeout)
        self.max_decisions = max_decisions
        self.reobserve_radius = reobserve_radius
        self.on_step = on_step or (lambda _: None)
        self._prior: list[Fact] | None = None
        self._skills: dict[str, SkillDescription] = {}
        self._regions: dict[str, LookedRegion] = {}
        self._family: NamedNode | None = None
        self._options: dict[str, LookOption] = {}
        self._heights: dict[str, float] = {}
        self._matched: set[NamedNode] = set()
        self._remeasured: set[str] = set()

    # --- facts ------------------------------------------------------------------------------

    def prior_facts(self) -> list[Fact]:
        """The facts that hold for the whole task (Algorithm 1 queries them before its loop):
        the skills the robot has and what they measure, the model trusses and their ranks, and
        the trusses to localise."""
        if self._prior is None:
            facts: list[Fact] = []
            for s in self.wm.skills():
                self._skills[s.iri.value] = s
                facts.append(fact("skill", s.iri.value))
                if s.capability in CAPABILITIES:
                    facts.append(fact("capability", s.iri.value, constant(CAPABILITIES[s.capability])))
            facts += [fact("truss", t.iri.value, t.rank) for t in self.wm.trusses(self.plant)]
            facts += [fact("required", t.value) for t in self.wm.required_trusses(self.plant)]
            # a revisited plant's known trusses: seen empty where they should be, harvested
            facts += [fact("harvestable", t.value) for t in self.wm.harvestable(self.plant)]
            # and the slots new trusses may fill: seen empty there, unfilled
            facts += [fact("open_slot", t.value) for t in self.wm.new_truss_slots(self.plant)]
            facts.append(fact("planner", constant(self.planner)))
            facts.append(fact("reobserve_radius", mm(self.reobserve_radius)))
            facts += [fact("tomato_min", t.iri.value, t.tomatoes_min)
                      for t in self.wm.trusses(self.plant) if t.tomatoes_min is not None]
            self._prior = facts
        return self._prior

    def decision_facts(self, task: NamedNode) -> list[Fact]:
        """The facts of one decision, all from world-model queries."""
        facts = list(self.prior_facts())
        reads = self.wm.decision_reads(task)  # one request to an endpoint
        graphs = reads.graphs
        facts += [fact("executed", s.value) for s in reads.executed]
        facts += [fact("detected", d.value) for d in reads.detected]
        current = reads.family
        self._family = None if current is None else current.iri
        if current is not None:
            facts.append(fact("current", current.iri.value))
            facts += [fact("used", current.iri.value, x.value) for x in current.derived_from]
            if current.incomplete is not None:
                facts.append(fact("incomplete", current.iri.value, constant(current.incomplete)))
        predicted = []
        matched: dict[NamedNode, NamedNode] = {}
        for h in reads.states:
            facts.append(fact("hypothesis", h.iri.value, h.family.value))
            facts += [fact("assoc", h.iri.value, d.value, t.value)
                      for d, t in h.associations.items()]
            facts += [fact("predicted", h.iri.value, t.value, mm(lo), mm(hi))
                      for t, (lo, hi) in h.predicted.items()]
            predicted += [(h.iri, t, r) for t, r in h.predicted.items()]
            for d, t in h.associations.items():
                if d not in matched or t.value < matched[d].value:
                    matched[d] = t
        self._matched = set(matched)
        if self.planner == "infogain" and self.look_options is not None and (predicted or matched):
            facts += self._option_facts(task, graphs, predicted, matched)
        for r in reads.regions:
            self._regions[r.iri.value] = r
            facts.append(fact("looked", r.iri.value, mm(r.z_min), mm(r.z_max)))
            if r.views:
                facts.append(fact("view_set", r.iri.value, view_set_term(r.views)))
            if self.planner == "infogain":
                facts.append(fact("region_of", r.iri.value, r.execution.value))
                if r.confirms is not None:
                    facts += [fact("confirm_look", r.execution.value),
                              fact("aimed_at", r.confirms.value, r.execution.value)]
            if r.empty:
                facts.append(fact("empty", r.iri.value, mm(r.z_min), mm(r.z_max)))
        return facts

    def _option_facts(
        self, task: NamedNode, graphs: list[NamedNode],
        predicted: list[tuple[NamedNode, NamedNode, tuple[float, float]]],
        matched: dict[NamedNode, NamedNode],
    ) -> list[Fact]:
        """What the information-gain planner weighs: the detections' quality (tomatoes, height)
        and, from where the camera is, what each look at a prediction or at a matched detection
        would cost (geometry, from the skill executors)."""
        assert self.look_options is not None
        path = self.wm.camera_path(task, graphs=graphs)
        camera = path[-1] if path else None
        detections = [d for d in self.wm.detections(task, graphs=graphs) if d.iri in matched]
        heights = self.wm.stem_coordinates(self.plant, [d.position for d in detections])
        self._heights = {d.iri.value: z for d, (z, _) in zip(detections, heights, strict=True)}
        facts: list[Fact] = []
        for d in detections:
            facts += [fact("tomatoes", d.iri.value, d.tomatoes),
                      fact("detection_z", d.iri.value, mm(self._heights[d.iri.value])),
                      fact("found_in", d.iri.value, d.execution.value)]
        for skill in self._skills.values():
            if CAPABILITIES.get(skill.capability) == "targeted_look":
                more, named = look_option_facts(self.wm, self.plant, skill, self.look_options,
                                                predicted, camera)
                facts += more
                self._options.update(named)
                more, named = confirm_option_facts(
                    self.wm, self.plant, skill, self.look_options,
                    [(d.iri, matched[d.iri], self._heights[d.iri.value]) for d in detections],
                    camera)
                facts += more
                self._options.update(named)
        return facts

    # --- the loop -----------------------------------------------------------------------------

    def decide(self, task: NamedNode, outcome: TaskOutcome) -> tuple[_Decision, NamedNode]:
        """One decision: the facts from queries, ``decide.lp`` on them, recorded in the world
        model. Returns the answer set and the decision's IRI."""
        t0 = time.perf_counter()
        facts = self.decision_facts(task)
        t1 = time.perf_counter()
        result = solve([rule_file("decide")], facts, max_models=1, timeout=self.solve_timeout)
        outcome.timing.queries += t1 - t0
        outcome.timing.rules += time.perf_counter() - t1
        if result.timed_out:
            raise _CutShort(f"rules/decide.lp ran past its time bound of {self.solve_timeout} s")
        if not result.models:
            raise RuleError("rules/decide.lp has no answer set for the facts of this decision")
        d = _Decision(result.models[0])
        outcome.decisions += 1
        status = "done" if d.has("done") else "undetermined" if d.has("undetermined") else "running"
        shown = sorted(str(a) for a in d.atoms if a.name in SHOWN)
        # the queries that ran: on an endpoint the seven decision queries go as one
        read = ("select_decision",) if self.wm.remote else DECISION_QUERIES
        queries: tuple[str, ...] = read if outcome.decisions > 1 else PRIOR_QUERIES + read
        if self.planner == "infogain":
            queries += ("select_camera_path",)
        decision = self.wm.write_decision(task, rule_files=["decide.lp"], atoms=shown,
                                          queries=queries, status=status)
        return d, decision

    def run(self, task: NamedNode) -> TaskOutcome:
        """Run ``task`` to its end; return how it ended."""
        outcome = TaskOutcome(task, "running")
        try:
            return self._run(task, outcome)
        except _CutShort as cut:
            # a decision or a re-observation cut short by its time bound: record it, conclude
            # nothing
            self.wm.write_decision(task, rule_files=[], atoms=["undetermined(cut_short(time_bound))"],
                                   queries=[], status="undetermined")
            outcome.status, outcome.reason = "undetermined", str(cut)
            self.on_step(f"undetermined: {cut}")
            return outcome

    def _run(self, task: NamedNode, outcome: TaskOutcome) -> TaskOutcome:
        refuted: set[tuple[str, str]] = set()
        for _ in range(self.max_decisions):
            d, decision = self.decide(task, outcome)
            for h, region, truss in d.get("refuted", 3):
                if (str(h), str(region)) not in refuted:
                    refuted.add((str(h), str(region)))
                    self.wm.refute(NamedNode(str(h)), truss=NamedNode(str(truss)),
                                   region=NamedNode(str(region)),
                                   execution=self._regions[str(region)].execution,
                                   decision=decision)
            if d.has("associate"):
                self._associate(task, outcome, decision, [str(r) for (r,) in d.get("associate", 1)])
                continue
            if d.has("done"):
                (h,) = d.get("done_with", 1)[0]
                outcome.concluded = NamedNode(str(h))
                self.wm.conclude(task, outcome.concluded, decision=decision)
                outcome.status = "done"
                self.on_step(f"done: concluded {outcome.concluded.value}")
                return outcome
            if d.has("undetermined"):
                outcome.status = "undetermined"
                outcome.reason = _why(d)
                self.on_step(f"undetermined: {outcome.reason}")
                return outcome
            self._execute(task, self._next_request(d))
        _log.warning("the task stopped after %d decisions (max_decisions)", self.max_decisions)
        self.wm.write_decision(task, rule_files=[], atoms=["undetermined(decision_bound)"],
                               queries=[], status="undetermined")
        outcome.status, outcome.reason = "undetermined", "the decision bound was reached"
        return outcome

    def _associate(
        self, task: NamedNode, outcome: TaskOutcome, decision: NamedNode, reasons: list[str]
    ) -> None:
        result = self.associator.associate(task, revises=self._family, decision=decision)
        outcome.associations.append(result)
        outcome.timing.association += result.seconds
        why = ", ".join(r.replace("_", " ") for r in reasons)
        cut = f", cut short by the {result.incomplete.replace('_', ' ')}" if result.incomplete else ""
        if not result.consistent:
            self.on_step(f"association ({why}): no consistent hypothesis"
                         + (cut or ", the detections fit no matching to the model"))
        else:
            self.on_step(f"association ({why}): {len(result.hypotheses)} hypothesis(es){cut}")

    def _skill(self, iri: Value) -> SkillDescription:
        skill = self._skills.get(str(iri))
        if skill is None:
            raise RuleError(f"the rules planned {iri}, which the world model does not describe")
        return skill

    def _next_request(self, d: _Decision) -> SkillRequest:
        """Configure the skill the rules chose to run next (``next/1``, ``next/3`` or
        ``confirm/4``), from the viewpoints ``views/1`` names if it names some."""
        scans = d.get("next", 1)
        if scans:
            return scan_request(self.wm, self.plant, self._skill(scans[0][0]),
                                windows=d.has("scan_windows"))
        looks = d.get("next", 3)
        confirms = d.get("confirm", 4)
        if confirms:
            s, det, t, h = confirms[0]
            # a disputed detection that is not weak is measured anew (reobservation.lp)
            self._remeasured = ({str(x) for (x,) in d.get("disputed", 1)}
                                - {str(x) for (x,) in d.get("weak", 1)})
            request = confirm_request(self.wm, self.plant, self._skill(s), NamedNode(str(t)),
                                      NamedNode(str(det)), self._heights[str(det)],
                                      NamedNode(str(h)))
        elif looks:
            s, h, t = looks[0]
            targets = {(str(hh), str(tt)): (int(lo), int(hi))
                       for hh, tt, lo, hi in d.get("target", 4)}
            lo, hi = targets[(str(h), str(t))]
            request = look_request(self.wm, self.plant, self._skill(s), NamedNode(str(t)),
                                   (lo / 1000.0, hi / 1000.0), NamedNode(str(h)))
            if (str(h), str(t)) in {(str(a), str(b)) for a, b in d.get("one_side", 2)}:
                request = self._one_side(request, d, (str(h), str(t)))
        else:
            raise RuleError("rules/decide.lp continues the task but chose no skill to run next")
        views = d.get("views", 1)
        if not views:
            return request
        option = self._options.get(str(views[0][0]))
        if option is None:
            raise RuleError(f"the rules chose the viewpoints {views[0][0]}, which no look offered")
        return dataclasses.replace(request, azimuths=option.azimuths,
                                   elevations=option.elevations, views=option.name)

    def _one_side(self, request: SkillRequest, d: _Decision,
                  look: tuple[str, str]) -> SkillRequest:
        """A look from one side (``skill_plan.lp``: ``one_side/2``): the first side the look
        offers that ``look``'s hypothesis has not looked at its truss from (``looked_from/3``)."""
        if self.look_options is None:
            return request
        used = {str(v) for h, t, v in d.get("looked_from", 3) if (str(h), str(t)) == look}
        for option in self.look_options(request):
            if option.name.startswith("side(") and option.name not in used:
                return dataclasses.replace(request, azimuths=option.azimuths,
                                           elevations=option.elevations, views=option.name)
        return request

    def reobservations(
        self, task: NamedNode, record: ExecutionRecord, confirms: NamedNode | None = None
    ) -> tuple[dict[int, NamedNode], dict[int, NamedNode]]:
        """Which detections of ``record`` re-observe an earlier detection of ``task``, and which
        supersede the weak one a confirming look was aimed at (``confirms``), by their index in
        ``record.detections`` (``rules/reobservation.lp``)."""
        known = self.wm.detections(task)
        if not known or not record.detections:
            return {}, {}
        facts = [fact("reobserve_radius", mm(self.reobserve_radius))]
        if confirms is not None:
            facts.append(fact("confirming", confirms.value))
            if confirms.value in self._remeasured:
                facts.append(fact("remeasuring", confirms.value))
        facts += [fact("matched", d.value) for d in self._matched]
        facts += [fact("known", k.iri.value, *(mm(v) for v in k.position), k.tomatoes)
                  for k in known]
        facts += [fact("new", i, *(mm(v) for v in det.position), det.tomatoes)
                  for i, det in enumerate(record.detections)]
        result = solve([rule_file("reobservation")], facts, max_models=1,
                       timeout=self.solve_timeout)
        if result.timed_out:
            raise _CutShort(f"rules/reobservation.lp ran past its time bound of "
                            f"{self.solve_timeout} s")
        model = result.models[0]
        return ({int(i): NamedNode(str(k)) for i, k in atoms(model, "reobserves", 2)},
                {int(i): NamedNode(str(k)) for i, k in atoms(model, "supersedes", 2)})

    def seen_empty(self, looked: tuple[float, float],
                   covered: list[tuple[float, float]] | None) -> list[tuple[float, float]]:
        """The parts of ``looked`` (plant frame) inside the bands the camera covered (robot
        frame z, along the stem): all that a look which saw nothing can say is empty."""
        if not covered:
            return []
        axis = self.wm.stem_point(self.plant, 0.0)
        out = []
        for lo, hi in covered:
            (z_lo, _), (z_hi, _) = self.wm.stem_coordinates(
                self.plant, [(axis[0], axis[1], lo), (axis[0], axis[1], hi)])
            part = (max(looked[0], z_lo), min(looked[1], z_hi))
            if part[0] <= part[1]:
                out.append(part)
        return out

    def _execute(self, task: NamedNode, request: SkillRequest) -> None:
        """Run the executor named by the skill description; write what it saw."""
        executor = self.executors.get(request.skill.executor)
        if executor is None:
            raise SkillError(f"no executor registered for {request.skill.label} "
                             f"({request.skill.executor!r})")
        what = request.skill.label + (f" for {local_name(request.truss)}"
                                      if request.truss is not None else "")
        record = executor(dataclasses.replace(
            request, others=matched_elsewhere(self.wm, task, request)))
        again, better = self.reobservations(task, record, request.confirms)
        record.detections = [
            dataclasses.replace(det, reobserves=again.get(i), supersedes=better.get(i))
            for i, det in enumerate(record.detections)]
        record.hypothesis, record.target, record.looked, record.views, record.confirms = (
            request.hypothesis, request.truss, request.looked, request.views, request.confirms)
        # a look at a known detection that saw nothing there had its view blocked: no evidence
        if request.looked is not None and "nothing_seen" in record.events and not request.confirms:
            record.empty = self.seen_empty(request.looked, record.covered)
        self.wm.write_execution(task, record)
        new = len(record.detections) - len(again)
        self.on_step(f"{what}: {sum(v.reached for v in record.viewpoints)}/{len(record.viewpoints)} "
                     f"viewpoints, {len(record.detections)} detection(s), {new} new, "
                     f"events {' '.join(dict.fromkeys(record.events)) or '-'}")
