"""Semantic association: all truss detections of a task, matched as a set to the model trusses.

Facts come from world-model queries (model trusses, spacings, detections expressed in the plant
frame, negative evidence); ``rules/association.lp`` enumerates every optimal matching and
``rules/prediction.lp`` says where each matching expects the trusses it leaves missing. Each
matching is written as one hypothesis graph of a new family (PROV links to the detections it was
derived from and to the family it revises).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

from pyoxigraph import NamedNode

from reasoner.errors import InputError
from reasoner.planning import view_set_term
from reasoner.records import HypothesisRecord
from reasoner.resources import rule_file
from reasoner.rule_engine import AnswerSet, Fact, atoms, fact, solve, value
from reasoner.skill_request import TOMATO_TOLERANCE
from reasoner.world_model import WorldModel

_log = logging.getLogger("hypograph")


MAX_HYPOTHESES = 32
"""Default bound on the hypotheses of one family (``--max-hypotheses``)."""

SOLVE_TIMEOUT = 5.0
"""Default bound (s) on one association: matching and prediction (``--solve-timeout``)."""

SEARCH = ("--opt-strategy=usc",)
"""How clingo searches for the optimal matchings: core-guided (it closes in on the fewest
outliers from below, where the default descends through every worse matching first: at 50
trusses / 60 detections a third of the time, and it tells the optimum sooner). The same answer
sets either way."""


def mm(metres: float) -> int:
    """Metres as integer millimetres, the unit of the rules."""
    return round(metres * 1000.0)


@dataclass
class AssociationOutcome:
    """What one association produced.

    Attributes:
        family: the new family; it holds no hypothesis when no matching is consistent with the
            detections and the evidence (the rules then see a family with none possible).
        hypotheses: the hypothesis IRIs of the family, in order.
        records: the matchings written, in the same order.
        bound_reached: the enumeration stopped at ``max_hypotheses``.
        seconds: wall time of facts, solving and writing.
        rules: ground rules of the association program, when statistics were asked for.
        incomplete: the bound that cut the association short (``hypothesis_bound`` or
            ``time_bound``), or None.
    """

    family: NamedNode
    hypotheses: list[NamedNode] = field(default_factory=list)
    records: list[HypothesisRecord] = field(default_factory=list)
    bound_reached: bool = False
    seconds: float = 0.0
    rules: int | None = None
    incomplete: str | None = None

    @property
    def consistent(self) -> bool:
        """Whether some matching is consistent (the family holds a hypothesis)."""
        return bool(self.hypotheses)


class Associator:
    """Matches detections to the model trusses of one plant.

    Args:
        wm: the world model to read from and write to.
        plant: the plant whose model the detections are matched to.
        tolerance: measurement tolerance (m) that widens every range of the model.
        tomato_tolerance: tomatoes a cluster may count beyond a truss's maximum (a tomato
            tracked twice across viewpoints) before it is taken for two merged trusses.
        max_hypotheses: at most this many hypotheses per family; with more optimal matchings
            the family is written incomplete (``hypothesis_bound``).
        solve_timeout: seconds the association may take (matching and prediction together);
            past it the family is written with what was proven by then, incomplete
            (``time_bound``). None: unbounded.

    An incomplete family is never concluded from: the true matching may be among those left
    out (``rules/hypotheses.lp``).
    """

    def __init__(
        self, wm: WorldModel, plant: str, *, tolerance: float = 0.02,
        max_hypotheses: int = MAX_HYPOTHESES, tomato_tolerance: int = TOMATO_TOLERANCE,
        solve_timeout: float | None = SOLVE_TIMEOUT,
    ) -> None:
        if max_hypotheses < 1:
            raise InputError(f"the hypothesis bound must be at least 1, not {max_hypotheses}")
        if solve_timeout is not None and not solve_timeout > 0:
            raise InputError(f"the solve time bound must be a positive number of seconds, "
                             f"not {solve_timeout}")
        self.wm = wm
        self.plant = plant
        self.tolerance = tolerance
        self.tomato_tolerance = tomato_tolerance
        self.max_hypotheses = max_hypotheses
        self.solve_timeout = solve_timeout
        self._model: list[Fact] | None = None

    def model_facts(self) -> list[Fact]:
        """truss/2, abs_range/3, radial_range/3, tomato_range/3, spacing/4 and the tolerances.

        Read once per associator: the prior knowledge does not change during a task.
        """
        if self._model is None:
            self._model = self._query_model_facts()
        return self._model

    def _query_model_facts(self) -> list[Fact]:
        facts = [fact("tolerance", mm(self.tolerance)),
                 fact("tomato_tolerance", self.tomato_tolerance)]
        for t in self.wm.trusses(self.plant):
            facts += [fact("truss", t.iri.value, t.rank),
                      fact("abs_range", t.iri.value, mm(t.z_min), mm(t.z_max))]
            if t.radial_max is not None:
                facts.append(fact("radial_range", t.iri.value, mm(t.radial_min or 0.0),
                                  mm(t.radial_max)))
            if t.tomatoes_max is not None:
                facts.append(fact("tomato_range", t.iri.value, t.tomatoes_min or 1, t.tomatoes_max))
        facts += [fact("spacing", s.lower.value, s.upper.value, mm(s.z_min), mm(s.z_max))
                  for s in self.wm.spacings(self.plant)]
        facts += [fact("harvestable", t.value) for t in self.wm.harvestable(self.plant)]
        facts += [fact("open_slot", t.value) for t in self.wm.new_truss_slots(self.plant)]
        return facts

    def detection_facts(self, task: NamedNode) -> tuple[list[Fact], list[NamedNode]]:
        """detection/3 (height above the stem base, distance from the stem axis) and tomatoes/2."""
        detections = self.wm.detections(task)
        if not detections:
            return [], []
        local = self.wm.stem_coordinates(self.plant, [d.position for d in detections])
        facts = [fact("detection", d.iri.value, mm(z), mm(r))
                 for d, (z, r) in zip(detections, local, strict=True)]
        facts += [fact("tomatoes", d.iri.value, d.tomatoes) for d in detections if d.tomatoes > 0]
        return facts, [d.iri for d in detections]

    def evidence_facts(self, task: NamedNode) -> tuple[list[Fact], list[NamedNode]]:
        """empty/3 for every region a targeted look saw empty (with view_set/2 for a look that
        used some of its viewpoints: evidence.lp weighs a one-sided look), and the regions."""
        regions = [r for r in self.wm.looked_regions(task) if r.empty]
        facts = [fact("empty", r.iri.value, mm(r.z_min), mm(r.z_max)) for r in regions]
        facts += [fact("view_set", r.iri.value, view_set_term(r.views)) for r in regions if r.views]
        return facts, [r.iri for r in regions]

    def associate(
        self,
        task: NamedNode,
        *,
        revises: NamedNode | None = None,
        decision: NamedNode | None = None,
        statistics: bool = False,
    ) -> AssociationOutcome:
        """Match every detection of ``task`` and write the optimal matchings as a new family.

        The family is derived from the detections and the empty regions it was matched with
        (``prov:wasDerivedFrom``); with no consistent matching it holds no hypothesis.
        """
        start = time.perf_counter()
        model = self.model_facts()
        detections, iris = self.detection_facts(task)
        evidence, regions = self.evidence_facts(task)
        result = solve([rule_file("association")], [*model, *detections, *evidence],
                       optimal_only=True, max_models=self.max_hypotheses + 1,
                       statistics=statistics, timeout=self.solve_timeout, options=SEARCH)
        bound = len(result.models) > self.max_hypotheses
        incomplete = "time_bound" if result.timed_out else "hypothesis_bound" if bound else None
        if result.timed_out:
            _log.warning("association ran past its time bound of %s s with %d matching(s) "
                         "proven optimal: the family is incomplete, nothing is concluded from it",
                         self.solve_timeout, len(result.models))
        elif bound:
            _log.warning("association stopped at the bound of %d hypotheses (max_hypotheses): "
                         "the family is incomplete, nothing is concluded from it",
                         self.max_hypotheses)
        if not result.models:
            family, _ = self.wm.write_family(task, [], derived_from=[*iris, *regions],
                                             revises=revises, decision=decision,
                                             incomplete=incomplete)
            return AssociationOutcome(family, seconds=time.perf_counter() - start,
                                      rules=result.stats.rules, incomplete=incomplete)
        order = {iri.value: i for i, iri in enumerate(iris)}
        read = _MatchingReader()
        matchings = [read(m) for m in result.models[: self.max_hypotheses]]
        for _, outliers in matchings:
            outliers.sort(key=order.__getitem__)
        matchings.sort(key=lambda am: sorted((order[d], t) for d, t in am[0].items()))
        left = None if self.solve_timeout is None else max(
            0.001, self.solve_timeout - (time.perf_counter() - start))
        predictions = self._predictions(model, detections, [a for a, _ in matchings], left)
        if predictions is None:
            incomplete = "time_bound"
            _log.warning("prediction ran past the association's time bound of %s s: the family "
                         "is incomplete", self.solve_timeout)
            predictions = [{} for _ in matchings]
        records = [
            HypothesisRecord(
                associations={NamedNode(d): NamedNode(t) for d, t in
                              sorted(assign.items(), key=lambda kv: order[kv[0]])},
                outliers=tuple(NamedNode(d) for d in outliers),
                predictions={NamedNode(t): (lo / 1000.0, hi / 1000.0)
                             for t, (lo, hi) in predictions[i].items()},
            )
            for i, (assign, outliers) in enumerate(matchings)
        ]
        family, hypotheses = self.wm.write_family(task, records, derived_from=[*iris, *regions],
                                                  revises=revises, decision=decision,
                                                  incomplete=incomplete)
        return AssociationOutcome(family, hypotheses, records, bound,
                                  time.perf_counter() - start, result.stats.rules, incomplete)

    @staticmethod
    def _predictions(
        model: list[Fact],
        detections: list[Fact],
        matchings: list[dict[str, str]],
        timeout: float | None,
    ) -> list[dict[str, tuple[int, int]]] | None:
        """Where each matching expects the trusses it leaves missing (mm), via prediction.lp;
        None if that ran past ``timeout``.

        Matchings that leave nothing missing need no prediction, and when none does, the rule
        file is not run at all.
        """
        out: list[dict[str, tuple[int, int]]] = [{} for _ in matchings]
        trusses = sum(1 for f in model if f.name == "truss")
        incomplete = [i for i, assign in enumerate(matchings) if len(assign) < trusses]
        if not incomplete:
            return out
        facts = [*model, *detections]
        for i in incomplete:
            facts.append(fact("hypothesis", i, 0))
            facts += [fact("assoc", i, d, t) for d, t in matchings[i].items()]
        result = solve([rule_file("prediction")], facts, max_models=1, timeout=timeout)
        if result.timed_out or not result.models:
            return None
        for h, t, lo, hi in atoms(result.models[0], "predicted", 4):
            out[int(h)][str(t)] = (int(lo), int(hi))
        return out


class _MatchingReader:
    """Reads the matching of one answer set of association.lp: assign/2 and outlier/1, the only
    atoms it shows.

    One pass over the atoms, with each identifier turned into text once for all answer sets (at
    50 trusses / 60 detections, reading them atom by atom and in clingo's order took a tenth of
    the association).
    """

    def __init__(self) -> None:
        self._names: dict[Fact, str] = {}

    def _name(self, symbol: Fact) -> str:
        name = self._names.get(symbol)
        if name is None:
            name = self._names[symbol] = str(value(symbol))
        return name

    def __call__(self, model: AnswerSet) -> tuple[dict[str, str], list[str]]:
        """The detections each matched to a truss, and the outliers (in no particular order)."""
        assign: dict[str, str] = {}
        outliers: list[str] = []
        for symbol in model:
            arguments = symbol.arguments
            if symbol.name == "assign":
                assign[self._name(arguments[0])] = self._name(arguments[1])
            else:
                outliers.append(self._name(arguments[0]))
        return assign, outliers
