"""What a skill executor is asked to do: a :class:`SkillRequest`, configured from world-model
queries (the ROI of a region scan, the predicted range of a targeted look)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from pyoxigraph import NamedNode

from reasoner.records import ModelTruss, SkillDescription
from reasoner.world_model import WorldModel
from skills.types import Vec3, Window

TOMATO_TOLERANCE = 2
"""Tomatoes a cluster may count beyond the most a truss carries before it is taken for two
trusses merged (a tomato tracked twice across viewpoints): the perception splits above it, and
the association (``tomato_tolerance/1``) rejects such a cluster as one truss."""


@dataclass(frozen=True)
class TrussShape:
    """What the plant model says a truss looks like, for configuring perception and skills.

    Attributes:
        radial: distance (m) of a truss centre from the stem axis, fewest to most.
        tomatoes: tomatoes a truss carries, fewest to most.
        tomato_radius: radius (m) of its tomatoes, smallest to largest.
        tomato_spacing: largest distance (m) between the centres of neighbouring tomatoes.
        tomato_tolerance: tomatoes a cluster may count beyond ``tomatoes[1]`` and still be one
            truss.
    """

    radial: tuple[float, float] | None = None
    tomatoes: tuple[int, int] | None = None
    tomato_radius: tuple[float, float] | None = None
    tomato_spacing: float | None = None
    tomato_tolerance: int = TOMATO_TOLERANCE


@dataclass(frozen=True)
class SkillRequest:
    """What a skill executor is asked to do, configured from world-model queries.

    Heights are given both in the robot frame (``z_low``/``z_high``, for moving the camera) and
    in the plant frame (``looked``, the range a targeted look is aimed at). ``shape`` is what
    the plant model says of the trusses looked for (the whole plant for a scan, the target truss
    for a look); a value the model does not state is None, and the executor falls back to its
    skill's own default. ``bands`` (robot-frame heights) narrows a scan to the windows where the
    model's trusses can be; ``azimuths`` (radians about the stem, 0 towards the robot) narrows a
    look to some of its viewpoints, as the information-gain planner chose, ``elevations`` (m above
    the target) to the camera heights it tries there, and ``views`` names them as the rules do
    (``side(-50)``, ``above(50)``); ``confirms`` is the weak detection a look is aimed at,
    to see its truss better (``rules/quality.lp``). ``others`` are where the detections are
    (robot frame) that ``hypothesis`` matches to other trusses than ``truss``.
    ``clear`` pairs each window a scan checks
    to be seen clear (robot frame: where a known truss of a revisited plant hangs, its tomatoes
    over the heights its window allows) with the window of truss centres it stands for (plant
    frame), which a scan that saw it clear and empty records as seen empty.
    """

    skill: SkillDescription
    plant: str
    stem_axis: tuple[float, float]
    z_low: float
    z_high: float
    target: Vec3 | None = None
    hypothesis: NamedNode | None = None
    truss: NamedNode | None = None
    looked: tuple[float, float] | None = None
    shape: TrussShape = TrussShape()
    bands: tuple[tuple[float, float], ...] | None = None
    azimuths: tuple[float, ...] | None = None
    elevations: tuple[float, ...] | None = None
    views: str | None = None
    confirms: NamedNode | None = None
    others: tuple[Vec3, ...] = ()
    clear: tuple[tuple[Window, tuple[float, float]], ...] = ()


@dataclass(frozen=True)
class LookOption:
    """One set of viewpoints a targeted look may visit: what the information-gain planner weighs.

    Attributes:
        name: how the rules call it: ``arc`` (all the look's viewpoints), ``side(D)`` (the one
            at azimuth D degrees about the stem, 0 towards the robot) or ``above(D)`` (that one
            from the look's higher camera heights, aimed down at the target: over a leaf).
        azimuths: the look's azimuths (radians) it keeps.
        positions: the camera positions it visits, in order (robot frame, m).
        found: robot-frame heights at which the look would report a truss centre: the requested
            range widened by the look's tolerance, within the band its viewpoints cover.
    """

    name: str
    azimuths: tuple[float, ...]
    positions: tuple[Vec3, ...]
    found: tuple[float, float]
    elevations: tuple[float, ...] | None = None
    """The camera heights above the target (m) it tries, in order; None: the look's own."""


def _stem_axis(wm: WorldModel, plant: str) -> tuple[float, float]:
    x, y, _ = wm.stem_point(plant, 0.0)
    return x, y


def _span(lows: list[float | None], highs: list[float | None]) -> tuple[float, float] | None:
    if not highs or any(v is None for v in highs):
        return None
    return (min(v or 0.0 for v in lows), max(v for v in highs if v is not None))


def truss_shape(trusses: Sequence[ModelTruss]) -> TrussShape:
    """The shape of ``trusses`` taken together: the widest ranges the model states for them.

    Example:
        >>> from pyoxigraph import NamedNode
        >>> t = ModelTruss(NamedNode("https://x/t1"), "t1", 1, 0.3, 0.45, 0.04, 0.12, 6, 10,
        ...                0.02, 0.035, 0.085)
        >>> truss_shape([t])
        TrussShape(radial=(0.04, 0.12), tomatoes=(6, 10), tomato_radius=(0.02, 0.035), \
tomato_spacing=0.085, tomato_tolerance=2)
    """
    tomatoes = _span([t.tomatoes_min or 1 for t in trusses], [t.tomatoes_max for t in trusses])
    spacings = [t.tomato_spacing_max for t in trusses]
    return TrussShape(
        radial=_span([t.radial_min for t in trusses], [t.radial_max for t in trusses]),
        tomatoes=None if tomatoes is None else (int(tomatoes[0]), int(tomatoes[1])),
        tomato_radius=_span([t.tomato_radius_min for t in trusses],
                            [t.tomato_radius_max for t in trusses]),
        tomato_spacing=None if not spacings or None in spacings else max(
            v for v in spacings if v is not None),
    )


def scan_request(wm: WorldModel, plant: str, skill: SkillDescription, *,
                 windows: bool = False) -> SkillRequest:
    """A region scan over the ROI from the lowest predicted truss to the highest predicted
    leaf-removal level (both from queries), along the stem; with ``windows``, only over the
    height windows of the model's required trusses (the union of where they can be), and on a
    revisited plant of the slot a new truss may fill."""
    trusses = wm.trusses(plant)
    deck = wm.leaf_deck(plant)
    low = wm.stem_point(plant, min(t.z_min for t in trusses))[2]
    high = wm.stem_point(plant, deck.z_max)[2]
    bands = None
    if windows:
        required = set(wm.required_trusses(plant)) | set(wm.new_truss_slots(plant))
        bands = tuple(sorted((wm.stem_point(plant, t.z_min)[2], wm.stem_point(plant, t.z_max)[2])
                             for t in trusses if t.iri in required)) or None
    return SkillRequest(skill, plant, _stem_axis(wm, plant), low, high,
                        shape=truss_shape(trusses), bands=bands, clear=_clear(wm, plant))


def _clear(wm: WorldModel, plant: str) -> tuple[tuple[Window, tuple[float, float]], ...]:
    """The windows a scan of a revisited plant checks to be seen clear: each harvestable known
    truss where it was measured, its tomatoes (a tomato radius of the model beyond its centre)
    over the heights its window allows now; and each slot a new truss may fill, on the stem
    axis and as wide to either side as the model lets a truss hang from it (its tomatoes
    included), as a new truss may set at any side."""
    known = wm.known_positions(plant)
    harvestable = set(wm.harvestable(plant))
    slots = set(wm.new_truss_slots(plant))
    out = []
    for t in wm.trusses(plant):
        if t.tomato_radius_max is None:
            continue
        radius = t.tomato_radius_max
        if t.iri in known and t.iri in harvestable:
            x, y, _ = known[t.iri]
            low = wm.to_robot_frame(plant, (x, y, t.z_min))
            high = wm.to_robot_frame(plant, (x, y, t.z_max))
            half = radius
        elif t.iri in slots and t.radial_max is not None:
            low, high = wm.stem_point(plant, t.z_min), wm.stem_point(plant, t.z_max)
            half = t.radial_max + radius
        else:
            continue
        window = Window(t.iri.value, (low[0], low[1]), low[2] - radius, high[2] + radius, half)
        out.append((window, (t.z_min, t.z_max)))
    return tuple(out)


def look_request(
    wm: WorldModel, plant: str, skill: SkillDescription, truss: NamedNode,
    looked: tuple[float, float], hypothesis: NamedNode | None = None,
) -> SkillRequest:
    """A targeted look at ``truss``, predicted at heights ``looked`` (plant frame) on the stem."""
    centre = wm.stem_point(plant, sum(looked) / 2.0)
    z_low = wm.stem_point(plant, looked[0])[2]
    z_high = wm.stem_point(plant, looked[1])[2]
    target = [t for t in wm.trusses(plant) if t.iri == truss]
    return SkillRequest(skill, plant, _stem_axis(wm, plant), z_low, z_high, centre, hypothesis,
                        truss, looked, truss_shape(target))


def confirm_request(
    wm: WorldModel, plant: str, skill: SkillDescription, truss: NamedNode, detection: NamedNode,
    height: float, hypothesis: NamedNode | None = None,
) -> SkillRequest:
    """A targeted look at weak ``detection``, which ``hypothesis`` matches to model truss
    ``truss``, ``height`` (plant frame) above the stem base: aimed at it, over a tomato's radius
    above and below (the model's, else 3 cm)."""
    shape = truss_shape([t for t in wm.trusses(plant) if t.iri == truss])
    half = shape.tomato_radius[1] if shape.tomato_radius is not None else 0.03
    request = look_request(wm, plant, skill, truss, (height - half, height + half), hypothesis)
    return replace(request, confirms=detection)
