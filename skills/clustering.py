"""Clustering tracked tomatoes into trusses.

Single-linkage agglomerative clustering: tomatoes closer than ``distance`` (m) end up in one
truss, and chains of such neighbours too, which is how two trusses whose ends come close merge
into one detection, as on the real rig. Clusters with fewer than ``min_tomatoes`` are dropped as
strays.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.cluster.hierarchy import fcluster, linkage

from skills.base import TrussDetection, Vec3


def cluster_trusses(
    tomatoes: list[Vec3], *, distance: float = 0.08, min_tomatoes: int = 2,
    method: str = "single",
) -> list[TrussDetection]:
    """Truss detections from tomato centres (robot frame), lowest truss first.

    Args:
        tomatoes: tomato centres.
        distance: linkage distance threshold (m).
        min_tomatoes: smallest cluster that counts as a truss.
        method: scipy linkage method ("single", "average", ...).
    """
    points = np.asarray(tomatoes, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        return []
    if len(points) == 1:
        labels = np.array([1])
    else:
        labels = fcluster(linkage(points, method=method), t=distance, criterion="distance")
    detections = []
    for label in np.unique(labels):
        members = points[labels == label]
        if len(members) < min_tomatoes:
            continue
        centre = members.mean(axis=0)
        spread = math.sqrt(float(np.mean(np.sum((members - centre) ** 2, axis=1))))
        detections.append(TrussDetection(
            position=(float(centre[0]), float(centre[1]), float(centre[2])),
            spread=spread,
            n_tomatoes=len(members),
            tomato_positions=tuple((float(m[0]), float(m[1]), float(m[2])) for m in members),
        ))
    return sorted(detections, key=lambda d: d.position[2])
