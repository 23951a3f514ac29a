"""What a skill executor is asked to do: a :class:`SkillRequest`, configured from world-model
queries (the ROI of a region scan, the predicted range of a targeted look)."""

from __future__ import annotations

from dataclasses import dataclass

from pyoxigraph import NamedNode

from reasoner.records import XYZ, SkillDescription
from reasoner.world_model import WorldModel


@dataclass(frozen=True)
class SkillRequest:
    """What a skill executor is asked to do, configured from world-model queries.

    Heights are given both in the robot frame (``z_low``/``z_high``, for moving the camera) and
    in the plant frame (``looked``, the range a targeted look is aimed at).
    """

    skill: SkillDescription
    plant: str
    stem_axis: tuple[float, float]
    z_low: float
    z_high: float
    target: XYZ | None = None
    hypothesis: NamedNode | None = None
    truss: NamedNode | None = None
    looked: tuple[float, float] | None = None
    tomatoes: tuple[int, int] | None = None


def _stem_axis(wm: WorldModel, plant: str) -> tuple[float, float]:
    x, y, _ = wm.stem_point(plant, 0.0)
    return x, y


def _tomatoes(wm: WorldModel, plant: str) -> tuple[int, int] | None:
    """The fewest and most tomatoes a truss of the plant carries, if the model says."""
    trusses = wm.trusses(plant)
    if any(t.tomatoes_max is None for t in trusses):
        return None
    return min(t.tomatoes_min or 1 for t in trusses), max(t.tomatoes_max or 1 for t in trusses)


def scan_request(wm: WorldModel, plant: str, skill: SkillDescription) -> SkillRequest:
    """A region scan over the ROI from the lowest predicted truss to the highest predicted
    leaf-removal level (both from queries), along the stem."""
    trusses = wm.trusses(plant)
    deck = wm.leaf_deck(plant)
    low = wm.stem_point(plant, min(t.z_min for t in trusses))[2]
    high = wm.stem_point(plant, deck.z_max)[2]
    return SkillRequest(skill, plant, _stem_axis(wm, plant), low, high,
                        tomatoes=_tomatoes(wm, plant))


def look_request(
    wm: WorldModel, plant: str, skill: SkillDescription, truss: NamedNode,
    looked: tuple[float, float], hypothesis: NamedNode | None = None,
) -> SkillRequest:
    """A targeted look at ``truss``, predicted at heights ``looked`` (plant frame) on the stem."""
    centre = wm.stem_point(plant, sum(looked) / 2.0)
    z_low = wm.stem_point(plant, looked[0])[2]
    z_high = wm.stem_point(plant, looked[1])[2]
    return SkillRequest(skill, plant, _stem_axis(wm, plant), z_low, z_high, centre, hypothesis,
                        truss, looked, _tomatoes(wm, plant))
