"""Scoring an episode against its ground truth, as in the paper's section V.C.

Pure functions on plain data: positions are ``(x, y, z)`` sequences in metres (robot base frame),
ground truth is the list from :meth:`sim.episode.Episode.ground_truth` (model truss name or None
for a truss of another plant, and its centre).

- A truss detection is correct if it lies within 6 cm of a real truss (any plant's).
- Precision = correct detections / all detections; 1.0 when there are no detections (nothing
  claimed, nothing wrong; recall then shows the miss).
- Recall = model-plant trusses with a correct detection / model-plant trusses; 1.0 if the
  plant has none.
- A hypothesis (detection id -> model truss) is correct if every association links a detection
  within 6 cm of that very model truss's ground truth (an empty hypothesis claims nothing and is
  not correct); complete if it associates every model truss of the ground truth.
- Outcome: "true" if the status is done and the concluded hypothesis is correct and complete;
  "undetermined" if the status is undetermined and a correct hypothesis is among the open ones;
  "false" otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

Position = Sequence[float]
GroundTruth = Sequence[tuple[str | None, Position]]

CORRECT_DISTANCE = 0.06
"""A detection within this distance (m) of a truss is correct (the paper's truss size)."""


@dataclass(frozen=True)
class DetectionScore:
    """Precision and recall of one set of detections, with the counts behind them."""

    precision: float
    recall: float
    correct_detections: int
    detections: int
    detected_trusses: int
    trusses: int


def _distance(a: Position, b: Position) -> float:
    return math.dist(tuple(a), tuple(b))


def is_correct(detection: Position, truth: GroundTruth,
               distance: float = CORRECT_DISTANCE) -> bool:
    """True if ``detection`` lies within ``distance`` of any real truss."""
    return any(_distance(detection, position) <= distance for _, position in truth)


def score_detections(detections: Sequence[Position], truth: GroundTruth,
                     distance: float = CORRECT_DISTANCE) -> DetectionScore:
    """Precision and recall of ``detections`` against the ground truth.

    Example:
        >>> truth = [("truss1", (0.87, 0.0, 0.35)), ("truss2", (0.87, 0.0, 0.58)),
        ...          (None, (0.95, 0.2, 0.5))]
        >>> s = score_detections([(0.87, 0.01, 0.36), (0.95, 0.21, 0.5), (0.6, 0, 1)], truth)
        >>> round(s.precision, 3), s.recall
        (0.667, 0.5)
    """
    correct = sum(1 for d in detections if is_correct(d, truth, distance))
    model = [position for name, position in truth if name is not None]
    found = sum(1 for position in model
                if any(_distance(d, position) <= distance for d in detections))
    return DetectionScore(
        precision=correct / len(detections) if detections else 1.0,
        recall=found / len(model) if model else 1.0,
        correct_detections=correct,
        detections=len(detections),
        detected_trusses=found,
        trusses=len(model),
    )


def hypothesis_correct(
    associations: Mapping[str, str],
    detections: Mapping[str, Position],
    truth: GroundTruth,
    *,
    name_of: Callable[[str], str] | None = None,
    distance: float = CORRECT_DISTANCE,
) -> bool:
    """True if every association links a detection within ``distance`` of that model truss.

    Args:
        associations: detection id -> model truss (local name, or IRI with ``name_of``).
        detections: detection id -> position.
        truth: the episode's ground truth.
        name_of: maps a model-truss identifier (e.g. an IRI) to its local name (``truss1``);
            identity if omitted.
        distance: correctness distance (m).
    """
    if not associations:
        return False
    where = {name: position for name, position in truth if name is not None}
    for detection, truss in associations.items():
        name = name_of(truss) if name_of else truss
        if name not in where or detection not in detections:
            return False
        if _distance(detections[detection], where[name]) > distance:
            return False
    return True


def hypothesis_complete(associations: Mapping[str, str], truth: GroundTruth, *,
                        name_of: Callable[[str], str] | None = None) -> bool:
    """True if the hypothesis associates every model truss of the ground truth."""
    named = {name_of(t) if name_of else t for t in associations.values()}
    return all(name in named for name, _ in truth if name is not None)


def outcome(
    status: str,
    concluded: Mapping[str, str] | None,
    open_hypotheses: Sequence[Mapping[str, str]],
    detections: Mapping[str, Position],
    truth: GroundTruth,
    *,
    name_of: Callable[[str], str] | None = None,
    distance: float = CORRECT_DISTANCE,
) -> str:
    """The paper's outcome of an episode: "true", "undetermined" or "false".

    Args:
        status: "done" or "undetermined" (the query machine's final status).
        concluded: the associations of the concluded hypothesis when done, else None.
        open_hypotheses: the associations of each hypothesis still open when undetermined.
        detections: detection id -> position, for every detection the hypotheses mention.
        truth: the episode's ground truth.
        name_of: maps model-truss identifiers to local names (identity if omitted).
        distance: correctness distance (m).

    Example:
        >>> truth = [("truss1", (0.87, 0.0, 0.35)), ("truss2", (0.87, 0.0, 0.58))]
        >>> dets = {"d1": (0.87, 0.0, 0.36), "d2": (0.87, 0.0, 0.57)}
        >>> outcome("done", {"d1": "truss1", "d2": "truss2"}, [], dets, truth)
        'true'
        >>> outcome("undetermined", None, [{"d2": "truss1"}, {"d2": "truss2"}], dets, truth)
        'undetermined'
    """
    def correct(h: Mapping[str, str]) -> bool:
        return hypothesis_correct(h, detections, truth, name_of=name_of, distance=distance)

    if status == "done":
        if concluded is not None and correct(concluded) and hypothesis_complete(
                concluded, truth, name_of=name_of):
            return "true"
        return "false"
    if status == "undetermined" and any(correct(h) for h in open_hypotheses):
        return "undetermined"
    return "false"
