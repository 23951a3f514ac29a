"""Handing evidence over to the neighbours: after a task on one plant of a row, its left-over
detections that fit a neighbouring plant's model become evidence about that plant.

Facts come from world-model queries: the hypotheses the task ended with and the detections each
leaves unmatched, each such detection in every neighbour's frame (height above its stem base,
distance from its axis) with its tomatoes, and the neighbours' models (windows, radial ranges,
tomatoes per truss). ``rules/neighbour.lp`` decides which detection belongs to which neighbour;
the world model records it (:mod:`reasoner.world_model.neighbours`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pyoxigraph import NamedNode

from reasoner.association import mm
from reasoner.errors import RuleError
from reasoner.resources import rule_file
from reasoner.rule_engine import Fact, atoms, fact, solve
from reasoner.skill_request import TOMATO_TOLERANCE
from reasoner.world_model import WorldModel
from reasoner.world_model.neighbours import Evidence

SOLVE_TIMEOUT = 5.0
"""Bound (s) on the solve of ``rules/neighbour.lp``."""


@dataclass(frozen=True)
class Handed:
    """A detection handed over: to which plant, as which evidence, fitting which trusses."""

    detection: NamedNode
    plant: str
    evidence: NamedNode
    trusses: tuple[NamedNode, ...]


def final_hypotheses(wm: WorldModel, task: NamedNode) -> list[NamedNode]:
    """The hypotheses ``task`` ended with: its conclusion, or the open ones of its current
    family (none before its first association)."""
    concluded = wm.conclusion(task)
    if concluded is not None:
        return [concluded[0]]
    current = wm.current_family(task)
    if current is None:
        return []
    return [h.iri for h in wm.hypotheses(task) if h.family == current.iri and h.state == "open"]


def model_facts(wm: WorldModel, plant: str) -> list[Fact]:
    """abs_range/4, radial_range/4 and tomato_range/4 of ``plant``'s model trusses."""
    facts = []
    for t in wm.trusses(plant):
        facts.append(fact("abs_range", plant, t.iri.value, mm(t.z_min), mm(t.z_max)))
        if t.radial_max is not None:
            facts.append(fact("radial_range", plant, t.iri.value, mm(t.radial_min or 0.0),
                              mm(t.radial_max)))
        if t.tomatoes_max is not None:
            facts.append(fact("tomato_range", plant, t.iri.value, t.tomatoes_min or 1,
                              t.tomatoes_max))
    return facts


def hand_over(
    wm: WorldModel, task: NamedNode, neighbours: Sequence[str], *, tolerance: float = 0.02,
    tomato_tolerance: int = TOMATO_TOLERANCE, timeout: float = SOLVE_TIMEOUT,
) -> list[Handed]:
    """Record as evidence about a neighbour each detection of ``task`` that is no truss of its
    plant under any hypothesis it ended with and fits that neighbour's model alone.

    Args:
        neighbours: the plants posed in the robot frame of this visit, other than the task's.

    Raises:
        RuleError: if ``rules/neighbour.lp`` runs past ``timeout``.
    """
    final = final_hypotheses(wm, task)
    current = wm.current_family(task)
    if not final or not neighbours or current is None:
        return []
    facts = [fact("tolerance", mm(tolerance)), fact("tomato_tolerance", tomato_tolerance)]
    facts += [fact("final", h.value) for h in final]
    left: set[str] = set()
    for h in final:
        for d in wm.outliers(h):
            facts.append(fact("outlier_in", d.value, h.value))
            left.add(d.value)
    detections = [d for d in wm.detections(task) if d.iri.value in left]
    if not detections:
        return []
    facts += [fact("tomatoes", d.iri.value, d.tomatoes) for d in detections if d.tomatoes > 0]
    for plant in neighbours:
        facts += model_facts(wm, plant)
        where = wm.stem_coordinates(plant, [d.position for d in detections])
        facts += [fact("seen_in", d.iri.value, plant, mm(z), mm(r))
                  for d, (z, r) in zip(detections, where, strict=True)]
    result = solve([rule_file("neighbour")], facts, max_models=1, timeout=timeout)
    if result.timed_out or not result.models:
        raise RuleError(f"rules/neighbour.lp gave no answer within {timeout} s: nothing handed "
                        "over")
    model = result.models[0]
    fits: dict[tuple[str, str], list[NamedNode]] = {}
    for det_id, plant_id, truss in atoms(model, "fits", 3):
        fits.setdefault((str(det_id), str(plant_id)), []).append(NamedNode(str(truss)))
    by_iri = {d.iri.value: d for d in detections}
    found = []
    for iri, plant in sorted((str(det_id), str(plant_id))
                             for det_id, plant_id in atoms(model, "belongs", 2)):
        det = by_iri[iri]
        evidence = Evidence(det.iri, plant, det.iri, wm.to_plant_frame(plant, det.position),
                            det.tomatoes, det.spread,
                            tuple(sorted(fits[(iri, plant)], key=lambda t: t.value)))
        found.append((evidence, det.execution))
    iris = wm.record_evidence(task, current.iri, found)
    return [Handed(e.detection, e.plant, iri, e.trusses)
            for (e, _), iri in zip(found, iris, strict=True)]
