"""Plain value types exchanged with the world model (no behaviour beyond small conveniences)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pyoxigraph import NamedNode

from skills.types import Vec3


@dataclass(frozen=True)
class ModelTruss:
    """A truss of the plant model: its rank (1 = lowest) and height range on the stem (m)."""

    iri: NamedNode
    name: str
    rank: int
    z_min: float
    z_max: float
    radial_min: float | None = None
    radial_max: float | None = None
    tomatoes_min: int | None = None
    tomatoes_max: int | None = None
    tomato_radius_min: float | None = None
    tomato_radius_max: float | None = None
    tomato_spacing_max: float | None = None


@dataclass(frozen=True)
class Spacing:
    """The vertical distance range (m) from truss ``lower`` to the next truss ``upper``."""

    lower: NamedNode
    upper: NamedNode
    z_min: float
    z_max: float


@dataclass(frozen=True)
class LeafDeck:
    """The leaf-removal level of a plant (height range, m above the stem base)."""

    iri: NamedNode
    z_min: float
    z_max: float


@dataclass(frozen=True)
class SkillDescription:
    """A skill as described in the world model: what it can measure, which executor runs it."""

    iri: NamedNode
    label: str
    capability: str
    executor: str


@dataclass(frozen=True)
class ViewpointRecord:
    """A camera viewpoint a skill asked for (robot frame), and whether the arm reached it."""

    position: Vec3
    look_at: Vec3
    reached: bool
    reason: str = ""


@dataclass(frozen=True)
class DetectionRecord:
    """A truss detection to be written: centroid in the robot frame, spread, tomato count, and
    the earlier detection it re-observes (the same truss seen again) or supersedes (a weak one
    that a confirming look saw better)."""

    position: Vec3
    spread: float
    tomatoes: int
    reobserves: NamedNode | None = None
    supersedes: NamedNode | None = None


@dataclass
class ExecutionRecord:
    """Everything one skill execution produced, ready to be written as one measurement graph.

    Attributes:
        covered: the height bands (robot frame z, m) the camera actually observed, as the
            executor reports them; None if it cannot say (then nothing counts as seen empty).
        looked: the height range (plant frame, m above the stem base) a targeted look was aimed
            at, seen or not.
        views: the viewpoint set a targeted look used, as the rules name it (``side(-50)``);
            None for all of the skill's viewpoints.
        confirms: the weak detection a targeted look was aimed at, to see its truss better.
        empty: the parts of ``looked`` the camera covered and saw no truss in (plant frame):
            the negative evidence of this execution, nothing beyond what it saw.
    """

    skill: NamedNode
    viewpoints: list[ViewpointRecord] = field(default_factory=list)
    detections: list[DetectionRecord] = field(default_factory=list)
    events: list[str] = field(default_factory=list)
    covered: list[tuple[float, float]] | None = None
    hypothesis: NamedNode | None = None
    target: NamedNode | None = None
    looked: tuple[float, float] | None = None
    empty: list[tuple[float, float]] = field(default_factory=list)
    views: str | None = None
    confirms: NamedNode | None = None
    parameters: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Detection:
    """A truss detection as read back: IRI, execution, position in the robot frame."""

    iri: NamedNode
    execution: NamedNode
    sequence: int
    position: Vec3
    spread: float
    tomatoes: int


@dataclass(frozen=True)
class TaskInfo:
    """A task as read back: its plant (the plant name), label, start and status (the status of
    its newest decision: running, done or undetermined) and its planner ("" if not recorded)."""

    iri: NamedNode
    plant: str
    label: str
    started: str
    status: str
    planner: str = ""


@dataclass(frozen=True)
class ExecutionInfo:
    """A skill execution as read back, for reports."""

    iri: NamedNode
    sequence: int
    skill: NamedNode
    events: tuple[str, ...]
    viewpoints: int
    reached: int
    hypothesis: NamedNode | None
    target: NamedNode | None


@dataclass(frozen=True)
class LookedRegion:
    """A region a targeted look covered; ``empty`` marks what it saw nothing in; ``views`` names
    the look's viewpoint set (``side(D)`` for one viewpoint, "" or ``arc`` for all around);
    ``confirms`` the weak detection the look was aimed at, if it was a confirmation."""

    iri: NamedNode
    execution: NamedNode
    z_min: float
    z_max: float
    empty: bool
    views: str = ""
    confirms: NamedNode | None = None


@dataclass(frozen=True)
class HypothesisRecord:
    """One matching to be written as a hypothesis graph.

    ``predictions`` are the height ranges (plant frame, m) of the model trusses the matching
    leaves unmatched, given its matched neighbours.
    """

    associations: dict[NamedNode, NamedNode]
    outliers: tuple[NamedNode, ...] = ()
    predictions: dict[NamedNode, tuple[float, float]] = field(default_factory=dict)


@dataclass(frozen=True)
class HypothesisInfo:
    """A hypothesis as read back from the index graph, with its derived state."""

    iri: NamedNode
    family: NamedNode
    family_sequence: int
    sequence: int
    state: str


@dataclass(frozen=True)
class FamilyInfo:
    """A task's current hypothesis family, what it was derived from (detections, regions) and,
    if a bound cut its association short, which (``hypothesis_bound``, ``time_bound``)."""

    iri: NamedNode
    sequence: int
    derived_from: tuple[NamedNode, ...]
    incomplete: str | None = None


@dataclass
class HypothesisState:
    """A hypothesis of the current family: what it associates, and where it predicts the
    trusses it leaves missing (plant-frame height range, m above the stem base)."""

    iri: NamedNode
    family: NamedNode
    associations: dict[NamedNode, NamedNode] = field(default_factory=dict)
    predicted: dict[NamedNode, tuple[float, float]] = field(default_factory=dict)
