"""What one decision of the query machine reads about a task, in one request to an endpoint.

A decision reads a task's measurement graphs, the skills it ran, its detections, its current
hypothesis family and that family's hypotheses, and the regions its looks covered: seven
queries, the task's graphs first and the rest scoped to them. On the embedded store a query
costs a tenth of a millisecond and they run as they are. Over HTTP each is a round trip that
wakes the server and then the client; in a chain of three (the graphs, then the family, then its
hypotheses) they were most of a decision's time at 1,000 plants (``bench/ROW_HTTP_RESULTS.md``).
So on an endpoint the seven go as one query, ``select_decision.rq`` (the same patterns as one
UNION, each part scoped by its own patterns and tagged with ``?part``), and its rows are split
here into what the seven give. The facts the rules get are the same either way
(``tests/reasoner/test_decision_reads.py``); only the order of rows that no query orders may
differ, as it differs between stores anyway.
"""

from __future__ import annotations

from dataclasses import dataclass

from pyoxigraph import NamedNode

from reasoner.records import FamilyInfo, HypothesisState, LookedRegion
from reasoner.store import Row
from reasoner.world_model.hypotheses import Hypotheses, family_info, hypothesis_states
from reasoner.world_model.measurements import Measurements, looked_region
from reasoner.world_model.terms import integer, node, real, text

PARTS = ("graph", "skill", "detected", "family", "hypothesis", "state", "region")
"""The parts of ``select_decision.rq``, by the ``?part`` that tags their rows."""


@dataclass(frozen=True)
class DecisionReads:
    """A task's state as one decision reads it (each field as the method of that name gives it:
    ``task_graphs``, ``executed_skills``, ``detected``, ``current_family``, ``family_state``,
    ``looked_regions``)."""

    graphs: list[NamedNode]
    executed: list[NamedNode]
    detected: list[NamedNode]
    family: FamilyInfo | None
    states: list[HypothesisState]
    regions: list[LookedRegion]


class Decisions(Hypotheses, Measurements):
    """The reads of a decision, in one query on an endpoint."""

    def decision_reads(self, task: NamedNode) -> DecisionReads:
        """What a decision on ``task`` reads: seven queries on the embedded store, one request
        to an endpoint."""
        return self._reads_in_one_query(task) if self.remote else self._reads_one_by_one(task)

    def _reads_one_by_one(self, task: NamedNode) -> DecisionReads:
        graphs = self.task_graphs(task)
        return DecisionReads(graphs, self.executed_skills(task, graphs=graphs),
                             self.detected(task, graphs=graphs), self.current_family(task),
                             self.family_state(task), self.looked_regions(task, graphs=graphs))

    def _reads_in_one_query(self, task: NamedNode) -> DecisionReads:
        parts: dict[str, list[Row]] = {part: [] for part in PARTS}
        for r in self.select("select_decision", {"task": task}):
            parts[text(r, "part")].append(r)
        # in the order select_family_inputs gives: the newest family first, then its inputs
        # (unbound first, IRIs as SPARQL orders them: by their text); select_looked_regions's:
        # by height
        families = sorted(parts["family"], key=lambda r: (
            -integer(r, "sequence"), "input" in r, node(r, "input").value if "input" in r else ""))
        regions = sorted(parts["region"], key=lambda r: real(r, "zMin"))
        return DecisionReads(
            graphs=[node(r, "execution") for r in parts["graph"]],
            executed=[node(r, "skill") for r in parts["skill"]],
            detected=[node(r, "detection") for r in parts["detected"]],
            family=family_info(families),
            states=hypothesis_states(parts["hypothesis"], parts["state"]),
            regions=[looked_region(r) for r in regions],
        )
