"""What the information-gain planner is told: the cost of each candidate test, as facts.

``rules/test_selection.lp`` chooses the test; this module only measures, as the skills already do
for coverage: for every look the rules could plan (a missing truss of a hypothesis, at the range
the hypothesis predicts for it) and every set of viewpoints the look could use
(:meth:`reasoner.rig_skills.RigSkills.look_options`), where it would report a truss and what it
would cost. The cost, in seconds, is the camera's travel from where it is now - straight lines
between successive camera positions at :data:`CAMERA_SPEED` - plus :data:`VIEWPOINT_SECONDS` per
viewpoint; reports give the same travel and cost for a whole episode.

Example: two viewpoints 0.5 m apart, reached from a camera 0.25 m from the first:
    >>> travel([(0.0, 0.0, 0.0), (0.25, 0.0, 0.0), (0.25, 0.5, 0.0)])
    0.75
    >>> cost_seconds(0.75, 2)
    4.0
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

from pyoxigraph import NamedNode

from reasoner.records import SkillDescription
from reasoner.rule_engine import Fact, fact
from reasoner.skill_request import LookOption, SkillRequest, confirm_request, look_request
from reasoner.world_model import WorldModel
from skills.types import Vec3

CAMERA_SPEED = 0.25
"""Metres per second the camera moves between viewpoints (straight lines)."""
VIEWPOINT_SECONDS = 0.5
"""Seconds per viewpoint: settling and capturing an image."""
PLANNERS = ("paper", "infogain")
"""The planners: Algorithm 2 as published, and the information-gain choice."""
DEFAULT_PLANNER = "infogain"
"""The planner a run uses unless told: the one measured better (see the README)."""

LookOptions = Callable[[SkillRequest], Sequence[LookOption]]
"""The viewpoint sets a look could use, from the skill executors (geometry only)."""


def matched_elsewhere(wm: WorldModel, task: NamedNode, request: SkillRequest) -> tuple[Vec3, ...]:
    """Where the detections are (robot frame) that the hypothesis a look is made under matches to
    other trusses than the one it looks for: their tomatoes, seen again from the look's side,
    are theirs (``SkillRequest.others``). Nothing for a scan, or a look under no hypothesis."""
    if request.hypothesis is None or request.truss is None:
        return ()
    others = {d for d, t in wm.associations(request.hypothesis).items() if t != request.truss}
    return tuple(d.position for d in wm.detections(task) if d.iri in others)


def travel(path: Sequence[Vec3]) -> float:
    """Length (m) of the straight lines between successive camera positions of ``path``."""
    return sum(math.dist(a, b) for a, b in itertools.pairwise(path))


def cost_seconds(metres: float, viewpoints: int) -> float:
    """The cost (s) of a test: its camera travel at :data:`CAMERA_SPEED` plus
    :data:`VIEWPOINT_SECONDS` per viewpoint."""
    return metres / CAMERA_SPEED + VIEWPOINT_SECONDS * viewpoints


def look_option_facts(
    wm: WorldModel, plant: str, skill: SkillDescription, options: LookOptions,
    predicted: Sequence[tuple[NamedNode, NamedNode, tuple[float, float]]],
    camera: Vec3 | None,
) -> tuple[list[Fact], dict[str, LookOption]]:
    """The ``look_option/6`` facts of ``skill`` for each predicted ``(hypothesis, truss, range)``
    (plant frame, m), with costs from ``camera`` (the camera's position now; None: travel is
    counted from the first viewpoint), and the options by name.

    Heights enter the rules in millimetres of the plant frame, costs in centiseconds.
    """
    facts: list[Fact] = []
    named: dict[str, LookOption] = {}
    for hypothesis, truss, looked in predicted:
        request = look_request(wm, plant, skill, truss, looked, hypothesis)
        for option in options(request):
            named[option.name] = option
            (lo, _), (hi, _) = wm.stem_coordinates(
                plant, [(*request.stem_axis, option.found[0]), (*request.stem_axis, option.found[1])])
            facts.append(fact("look_option", hypothesis.value, truss.value, view_set_term(option.name),
                              round(lo * 1000), round(hi * 1000), _centiseconds(camera, option)))
    return facts, named


def confirm_option_facts(
    wm: WorldModel, plant: str, skill: SkillDescription, options: LookOptions,
    matched: Sequence[tuple[NamedNode, NamedNode, float]], camera: Vec3 | None,
) -> tuple[list[Fact], dict[str, LookOption]]:
    """The ``confirm_option/3`` facts of ``skill`` for each matched ``(detection, truss,
    height)`` (height in the plant frame, m): what a look aimed at the detection would cost from
    each of its viewpoint sets, and the options by name. Which detections are weak enough to
    confirm, the rules decide."""
    facts: list[Fact] = []
    named: dict[str, LookOption] = {}
    for detection, truss, height in matched:
        request = confirm_request(wm, plant, skill, truss, detection, height)
        for option in options(request):
            named[option.name] = option
            facts.append(fact("confirm_option", detection.value, view_set_term(option.name),
                              _centiseconds(camera, option)))
    return facts, named


def _centiseconds(camera: Vec3 | None, option: LookOption) -> int:
    """The cost of ``option`` from ``camera`` (None: from its first viewpoint), in centiseconds,
    at least 1 (the rules compare costs by cross-multiplying)."""
    path = ([] if camera is None else [camera]) + list(option.positions)
    return max(1, round(cost_seconds(travel(path), len(option.positions)) * 100))


def view_set_term(name: str) -> Fact:
    """How the rules name a viewpoint set: ``"arc"`` -> ``arc``, ``"side(-50)"`` -> ``side(-50)``.

    Example:
        >>> str(view_set_term("side(-50)")), str(view_set_term("arc"))
        ('side(-50)', 'arc')
    """
    head, _, rest = name.partition("(")
    return fact(head, *(int(a) for a in rest.rstrip(")").split(",") if a))
