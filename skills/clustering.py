"""Clustering tracked tomatoes into trusses.

Single-linkage agglomerative clustering: tomatoes closer than ``distance`` (m) end up in one
truss, and chains of such neighbours too, which is how two trusses whose ends come close merge
into one detection, as on the real rig. Clusters with fewer than ``min_tomatoes`` are dropped as
strays.

Knowledge-driven splitting: when the world model says how many tomatoes a truss carries, a
cluster with clearly more (``split_above``) is two or more trusses merged; it is cut into
``round(n / typical)`` clusters on its own tomatoes. Average linkage cuts it first; if one of its
parts still carries more than ``split_above``, that part is not one truss, and Ward's linkage
(which keeps each part compact about its centre) cuts it instead when fewer of its tomatoes lie
beyond: two trusses hanging one above the other, the upper one's lowest tomatoes near the lower
one's top, are cut through their middle by average linkage (5 and 13 tomatoes) where Ward's cuts
them between (10 and 8). A part with fewer tomatoes than a truss carries tells nothing: it may be
a truss a leaf hides in part. The other way round, a leaf across the middle of a truss leaves two
clusters of fewer tomatoes than a truss carries, a tomato's gap apart: together they are one
truss if they carry no more than a truss does (``fragments``).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy.cluster.hierarchy import fcluster, linkage

from skills.types import TrussDetection, Vec3


def _detection(members: npt.NDArray[np.float64]) -> TrussDetection:
    centre = members.mean(axis=0)
    spread = math.sqrt(float(np.mean(np.sum((members - centre) ** 2, axis=1))))
    return TrussDetection(
        position=(float(centre[0]), float(centre[1]), float(centre[2])),
        spread=spread,
        n_tomatoes=len(members),
        tomato_positions=tuple((float(m[0]), float(m[1]), float(m[2])) for m in members),
    )


def split_merged(
    members: npt.NDArray[np.float64], split_above: int, typical: float,
) -> list[npt.NDArray[np.float64]]:
    """Cut a cluster of more than ``split_above`` tomatoes into trusses of about ``typical``,
    none of more than ``split_above`` if a cut (average, else Ward's) gives that."""
    if len(members) <= split_above:
        return [members]
    parts = max(2, round(len(members) / typical))
    cuts = []
    for method in ("average", "ward"):
        labels = fcluster(linkage(members, method=method), t=parts, criterion="maxclust")
        cuts.append([members[labels == label] for label in np.unique(labels)])

    def excess(cut: list[npt.NDArray[np.float64]]) -> int:
        """Tomatoes the parts carry beyond the most a truss may carry."""
        return sum(max(0, len(part) - split_above) for part in cut)

    return min(cuts, key=excess)


FRAGMENT_REACH = 1.5
"""How far apart (in linkage distances, tomato to tomato) the fragments of one truss may lie: the
gap a leaf leaves is narrower than a tomato more. Measured on the simulated plants at the shipped
spacing of 8.5 cm: a truss's fragments on either side of a leaf lie 8.9-9.2 cm apart, the
fragments of two neighbouring trusses (one above the other, or on alternating sides) 14-15 cm."""


def join_fragments(
    clusters: list[npt.NDArray[np.float64]], fewest: int, most: int, reach: float,
) -> list[npt.NDArray[np.float64]]:
    """Join clusters of fewer than ``fewest`` tomatoes, each a part of a truss, into one when
    they lie within ``reach`` (m, tomato to tomato) of each other and together carry no more
    than ``most``: a leaf across a truss hides its middle and leaves two fragments that single
    linkage keeps apart. The nearest pair is joined first, and again, until none is left."""
    out = list(clusters)
    while True:
        pairs = [(float(np.min(np.linalg.norm(a[:, None] - b[None], axis=2))), i, j)
                 for i, a in enumerate(out) for j, b in enumerate(out) if i < j
                 and len(a) < fewest and len(b) < fewest and len(a) + len(b) <= most]
        near = [p for p in pairs if p[0] <= reach]
        if not near:
            return out
        _, i, j = min(near)
        out = [c for k, c in enumerate(out) if k not in (i, j)] + [np.vstack([out[i], out[j]])]


def cluster_trusses(
    tomatoes: list[Vec3], *, distance: float, min_tomatoes: int = 2,
    method: str = "single", split_above: int | None = None, typical: float | None = None,
    fragments: tuple[int, int] | None = None,
) -> list[TrussDetection]:
    """Truss detections from tomato centres (robot frame), lowest truss first.

    Args:
        tomatoes: tomato centres.
        distance: linkage distance threshold (m): tomatoes closer than this are one truss (the
            plant model's largest spacing of neighbouring tomatoes).
        min_tomatoes: smallest cluster that counts as a truss.
        method: scipy linkage method ("single", "average", ...).
        split_above: a cluster with more tomatoes than this is split (None: never).
        typical: tomatoes of a typical truss, for the number of parts (default split_above).
        fragments: the fewest and most tomatoes a truss carries, to join the fragments of a
            truss seen in parts, within one and a half linkage distances of each other (None:
            never).
    """
    points = np.asarray(tomatoes, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        return []
    if len(points) == 1:
        labels = np.array([1])
    else:
        labels = fcluster(linkage(points, method=method), t=distance, criterion="distance")
    clusters = [points[labels == label] for label in np.unique(labels)]
    if fragments is not None:
        clusters = join_fragments(clusters, *fragments, reach=FRAGMENT_REACH * distance)
    detections = []
    for members in clusters:
        parts = [members] if split_above is None else split_merged(
            members, split_above, typical or float(split_above))
        detections += [_detection(part) for part in parts if len(part) >= min_tomatoes]
    return sorted(detections, key=lambda d: d.position[2])
