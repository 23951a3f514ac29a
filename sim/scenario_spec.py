"""What a scenario specifies, unsampled, and how an episode is drawn from it.

The value types here are built by :mod:`sim.scenario_parser` from a scenario file (the format is
documented in :mod:`sim.scenario`); :meth:`Scenario.episode` samples them into an
:class:`~sim.episode.Episode`. Modules import in one direction: :mod:`sim.episode` ←
this module ← :mod:`sim.scenario_parser` ← :mod:`sim.scenario`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim.episode import (
    Episode,
    LeafInstance,
    TrussInstance,
    leaf_in_front,
    stem_truss_center,
    truss_tomatoes,
)


@dataclass(frozen=True)
class Param:
    """A number that is fixed (``low == high``) or sampled uniformly from ``[low, high]``."""

    low: float
    high: float

    @property
    def fixed(self) -> bool:
        """True if the value does not vary between episodes."""
        return self.low == self.high

    def sample(self, rng: np.random.Generator) -> float:
        """One value; a fixed value draws nothing from ``rng``."""
        return self.low if self.fixed else float(rng.uniform(self.low, self.high))


@dataclass(frozen=True)
class IntParam:
    """An integer that is fixed or sampled uniformly from the inclusive ``[low, high]``."""

    low: int
    high: int

    def sample(self, rng: np.random.Generator) -> int:
        """One value; a fixed value draws nothing from ``rng``."""
        return self.low if self.low == self.high else int(rng.integers(self.low, self.high + 1))


@dataclass(frozen=True)
class PlantSpec:
    """The ``[plant]`` table: stem base position (robot frame) and stem size."""

    position: tuple[Param, Param]
    stem_height: Param
    stem_radius: Param = Param(0.012, 0.012)


@dataclass(frozen=True)
class TrussSpec:
    """One ``[[truss]]`` table, unsampled.

    Exactly one of ``height`` and (``above``, ``spacing``) is set; ``position`` is set exactly
    for extra trusses (``model`` None).
    """

    model: str | None
    height: Param | None
    above: tuple[str, ...]
    spacing: Param | None
    azimuth: Param
    position: tuple[Param, Param] | None
    tomatoes: IntParam
    radius: Param


@dataclass(frozen=True)
class LeafSpec:
    """One ``[[leaf]]`` table, unsampled: in front of trusses, or at an explicit pose."""

    occludes: tuple[str, ...]
    choose: int
    size: tuple[Param, Param]
    distance: Param
    offset: tuple[Param, Param]
    center: tuple[Param, Param, Param] | None
    yaw: Param


@dataclass(frozen=True)
class Scenario:
    """A parsed, validated scenario file; :meth:`episode` samples concrete episodes."""

    name: str
    description: str
    prior: str
    episodes: int
    seed: int
    plant: PlantSpec
    trusses: tuple[TrussSpec, ...]
    leaves: tuple[LeafSpec, ...]
    path: Path | None = None
    prior_path: Path | None = field(default=None, compare=False)

    def episode(self, index: int, seed: int | None = None) -> Episode:
        """Sample episode ``index`` from ``seed + index`` (the scenario's seed by default)."""
        base = self.seed if seed is None else seed
        return sample_episode(self, index, base + index)


def sample_episode(scenario: Scenario, index: int, seed: int) -> Episode:
    """Draw episode ``index`` of ``scenario`` from ``numpy.random.default_rng(seed)``.

    All random values are drawn in file order (plant, trusses, then leaves), so an episode
    depends only on the scenario and the seed.
    """
    rng = np.random.default_rng(seed)
    plant = scenario.plant
    stem = (plant.position[0].sample(rng), plant.position[1].sample(rng))
    stem_height = plant.stem_height.sample(rng)
    stem_radius = plant.stem_radius.sample(rng)
    raw = []
    for truss in scenario.trusses:
        ref = truss.above[int(rng.integers(len(truss.above)))] if truss.above else None
        base = truss.height.sample(rng) if truss.height is not None else None
        spacing = truss.spacing.sample(rng) if truss.spacing is not None else 0.0
        azimuth = truss.azimuth.sample(rng)
        xy = (truss.position[0].sample(rng), truss.position[1].sample(rng)) \
            if truss.position is not None else None
        raw.append((ref, base, spacing, azimuth, xy, truss.tomatoes.sample(rng)))
    by_model = {t.model: i for i, t in enumerate(scenario.trusses) if t.model is not None}
    heights: dict[int, float] = {}

    def height(i: int) -> float:
        if i not in heights:
            ref, base, spacing, *_ = raw[i]
            heights[i] = base if base is not None else height(by_model[str(ref)]) + spacing
        return heights[i]

    trusses = []
    for i, truss in enumerate(scenario.trusses):
        _, _, _, azimuth, xy, count = raw[i]
        z = height(i)
        if xy is None:
            center = stem_truss_center(stem, z, azimuth)
            outward = math.atan2(center[1] - stem[1], center[0] - stem[0])
        else:
            center = (xy[0], xy[1], z)
            outward = math.atan2(-xy[1], -xy[0]) + azimuth
        tomatoes = truss_tomatoes(rng, center, outward, count,
                                  (truss.radius.low, truss.radius.high))
        trusses.append(TrussInstance(truss.model, center, z, azimuth if xy is None else None,
                                     tomatoes))
    leaves = sample_leaves(scenario.leaves, {t.model: t for t in trusses if t.model}, rng)
    return Episode(
        scenario=scenario.name,
        index=index,
        seed=seed,
        prior=scenario.prior,
        stem_position=stem,
        stem_height=stem_height,
        trusses=tuple(trusses),
        leaves=tuple(leaves),
        stem_radius=stem_radius,
    )


def sample_leaves(specs: Sequence[LeafSpec], trusses: Mapping[str, TrussInstance],
                  rng: np.random.Generator) -> list[LeafInstance]:
    """Draw the leaves ``specs`` describe, in front of ``trusses`` (by model name) where they
    occlude one, from ``rng`` in file order."""
    leaves: list[LeafInstance] = []
    for leaf in specs:
        if leaf.center is not None:
            size = (leaf.size[0].sample(rng), leaf.size[1].sample(rng))
            center = (leaf.center[0].sample(rng), leaf.center[1].sample(rng),
                      leaf.center[2].sample(rng))
            leaves.append(LeafInstance(center, size, leaf.yaw.sample(rng)))
            continue
        chosen = rng.choice(len(leaf.occludes), size=leaf.choose, replace=False)
        for k in sorted(int(c) for c in chosen):
            leaves.append(leaf_in_front(
                trusses[leaf.occludes[k]],
                size=(leaf.size[0].sample(rng), leaf.size[1].sample(rng)),
                distance=leaf.distance.sample(rng),
                lateral=leaf.offset[0].sample(rng),
                vertical=leaf.offset[1].sample(rng),
            ))
    return leaves
