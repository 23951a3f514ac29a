"""Tracking tomatoes across the viewpoints of one skill execution.

Each viewpoint sees some tomatoes again; an observation within the gate of an existing track is
the same tomato and refines its position (running mean), anything else starts a new track. The
association is greedy, nearest first, and at most one observation of an image joins a track.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from skills.types import Vec3


@dataclass(frozen=True)
class Track:
    """One tracked tomato: mean centre, mean radius and how many images saw it."""

    position: Vec3
    radius: float
    hits: int


class Observed(Protocol):
    """What the tracker consumes: a tomato observation (or a test double)."""

    @property
    def position(self) -> Vec3:
        """Estimated centre, robot base frame."""
        ...

    @property
    def radius(self) -> float:
        """Estimated radius (m)."""
        ...


class TomatoTracker:
    """Merges per-image tomato observations into tracks.

    Args:
        gate: observations closer than this (m) to a track are that tomato.
    """

    def __init__(self, gate: float = 0.03) -> None:
        self.gate = gate
        self._sums: list[npt.NDArray[np.float64]] = []
        self._radii: list[float] = []
        self._hits: list[int] = []

    def update(self, observations: Sequence[Observed]) -> None:
        """Add the observations of one image."""
        points = [np.asarray(o.position, dtype=np.float64) for o in observations]
        radii = [float(o.radius) for o in observations]
        means = [s / h for s, h in zip(self._sums, self._hits, strict=True)]
        pairs = sorted(
            (float(np.linalg.norm(p - m)), i, j)
            for i, p in enumerate(points)
            for j, m in enumerate(means)
        )
        taken_obs: set[int] = set()
        taken_track: set[int] = set()
        for distance, i, j in pairs:
            if distance > self.gate:
                break
            if i in taken_obs or j in taken_track:
                continue
            taken_obs.add(i)
            taken_track.add(j)
            self._sums[j] = self._sums[j] + points[i]
            self._radii[j] += radii[i]
            self._hits[j] += 1
        for i, point in enumerate(points):
            if i not in taken_obs:
                self._sums.append(point.copy())
                self._radii.append(radii[i])
                self._hits.append(1)

    def tracks(self) -> list[Track]:
        """The current tracks, in creation order."""
        out = []
        for total, radius, hits in zip(self._sums, self._radii, self._hits, strict=True):
            mean = total / hits
            out.append(Track((float(mean[0]), float(mean[1]), float(mean[2])), radius / hits,
                             hits))
        return out
