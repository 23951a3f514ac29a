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
a truss a leaf hides in part.

Tomatoes known to be another truss's (``known``: an earlier execution saw them on a truss the
world model has matched) are clustered with the others, so that a merged cluster is cut with all
its tomatoes, and left out of the detections after: a look at one truss that sees the edge of the
next one does not count the neighbour's tomatoes among those of the truss it looks for.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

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


def _near(tomato: npt.NDArray[np.float64], others: npt.NDArray[np.float64], gate: float) -> bool:
    """True if ``tomato`` is within ``gate`` of one of ``others``."""
    return len(others) > 0 and bool(np.linalg.norm(others - tomato, axis=1).min() <= gate)


def cluster_trusses(
    tomatoes: list[Vec3], *, distance: float, min_tomatoes: int = 2,
    method: str = "single", split_above: int | None = None, typical: float | None = None,
    known: Sequence[Vec3] = (), gate: float = 0.03,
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
        known: tomatoes (centres) that are another truss's: one within ``gate`` (m) of a
            tomato is that tomato, left out of the detections once clustered.
    """
    points = np.asarray(tomatoes, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0:
        return []
    if len(points) == 1:
        labels = np.array([1])
    else:
        labels = fcluster(linkage(points, method=method), t=distance, criterion="distance")
    theirs = np.asarray(known, dtype=np.float64).reshape(-1, 3)
    detections = []
    for label in np.unique(labels):
        members = points[labels == label]
        parts = [members] if split_above is None else split_merged(
            members, split_above, typical or float(split_above))
        own = [part[[not _near(t, theirs, gate) for t in part]] for part in parts]
        detections += [_detection(part) for part in own if len(part) >= min_tomatoes]
    return sorted(detections, key=lambda d: d.position[2])
