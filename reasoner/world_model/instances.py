"""The instance graphs: what each plant is known to have, from the visits that concluded.

A robot comes back to a plant every few days. What a concluded visit measured becomes knowledge
about that plant: revision ``n`` of its instance graph (``instance_graph(plant, n)``, whose IRI is
also the revision's) holds the trusses it has (stable IRIs under the plant: a truss keeps its
IRI when the ones below it are harvested), their measured positions in the plant frame with the
time of the visit, what changed against the revision before (``hg:Harvest``,
``hg:NewTruss``, ``hg:Lowering``) and the slots where no new truss set (``hg:NoNewTruss``, a
finding, not a change). Each revision is ``prov:wasDerivedFrom`` the conclusion it came
from and ``prov:wasRevisionOf`` the one before; the current revision is the one no other
revises. Nothing is overwritten or deleted.

A revision is written only from a task that concluded (done), only if it passes the shapes
(``ontology/shapes.ttl``) and the model's coherence (``rules/coherence.lp``: the measured heights
keep the model's spacings) and ``rules/revisit.lp`` finds no truss that moved on its own.

The next task on the plant starts from the current revision: :meth:`Instances.trusses`,
:meth:`Instances.spacings` and :meth:`Instances.required_trusses` then give the known trusses
with the narrow windows ``rules/revisit.lp`` derives (last height, lowered by the model's
lowering per day over the days since, +- a tomato's radius), and the slots new trusses may fill
above the top one, as many as the model's setting rate allows in those days; the association,
the skill requests and the task rules read them as they read the model's. With no revision,
they are the model's.
"""

from __future__ import annotations

import datetime as dt
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from pyoxigraph import Literal, NamedNode, Quad

from reasoner.errors import InputError, ValidationError
from reasoner.records import ModelTruss, Spacing
from reasoner.resources import rule_file
from reasoner.rule_engine import AnswerSet, Fact, atoms, fact, solve
from reasoner.store import Backend
from reasoner.validation import coherence_violations, shacl_violations
from reasoner.vocabulary import (
    HG,
    PROV,
    RDF_TYPE,
    TOM,
    XSD_DATETIME,
    XSD_DOUBLE,
    XSD_INTEGER,
    instance_graph,
    local_name,
    plant_base,
    plant_iri,
)
from reasoner.world_model.frames import Frames
from reasoner.world_model.hypotheses import Hypotheses, conclusion_iri
from reasoner.world_model.measurements import Measurements
from reasoner.world_model.terms import integer, node, optional_node, real, text
from skills.types import Vec3

DAY = dt.timedelta(days=1)
ASSOCIATION_TOLERANCE = 0.02
"""The measurement tolerance (m) the association widens every range by (the query machine's
default): a known truss's distance from the stem axis is its window less it (rules/revisit.lp)."""


def _mm(metres: float) -> int:
    return round(metres * 1000.0)


def _datetime(stamp: str) -> dt.datetime:
    return dt.datetime.fromisoformat(stamp)


def _literal(when: dt.datetime) -> Literal:
    return Literal(when.astimezone(dt.UTC).isoformat(timespec="milliseconds"),
                   datatype=XSD_DATETIME)


@dataclass(frozen=True)
class Revision:
    """One instance revision as read back.

    Attributes:
        iri: the revision (and its graph).
        number: n, 1 for the first visit's.
        visited: when its visit looked at the plant.
        conclusion: the conclusion it was derived from.
        previous: the revision it revises (None for the first).
        current: no other revision revises it.
    """

    iri: NamedNode
    number: int
    visited: dt.datetime
    conclusion: NamedNode
    previous: NamedNode | None
    current: bool


@dataclass(frozen=True)
class KnownTruss:
    """A truss an instance revision knows: where it was measured (plant frame, m)."""

    iri: NamedNode
    position: Vec3
    visited: dt.datetime
    detection: NamedNode | None = None


@dataclass(frozen=True)
class Changes:
    """What a concluded visit changed against the revision before (``rules/revisit.lp``).

    Attributes:
        harvested: the known trusses that are gone.
        new: the trusses that were not known.
        no_new: the slots a new truss could have filled that the visit concluded unfilled.
        lowered: the shared offset every known truss moved down by (m), None without a
            revision before or with no known truss seen again.
        strays: known trusses that moved by more than the slack from that offset.
    """

    harvested: tuple[NamedNode, ...] = ()
    new: tuple[NamedNode, ...] = ()
    no_new: tuple[NamedNode, ...] = ()
    lowered: float | None = None
    strays: tuple[NamedNode, ...] = ()


@dataclass(frozen=True)
class RevisionOutcome:
    """What :meth:`Instances.revise` did: the revision written (None if it wrote none), its
    changes, and why it wrote none."""

    revision: NamedNode | None
    changes: Changes = field(default_factory=Changes)
    reason: str = ""


@dataclass(frozen=True)
class _View:
    """A plant's trusses for the next task, from its current revision."""

    revision: NamedNode
    trusses: list[ModelTruss]
    spacings: list[Spacing]
    required: list[NamedNode]
    harvestable: list[NamedNode]
    slots: list[NamedNode]


def revision_quads(
    plant: str, number: int, *, conclusion: NamedNode, previous: NamedNode | None,
    visited: dt.datetime, stem: NamedNode, frame: NamedNode,
    trusses: Sequence[KnownTruss], changes: Changes,
) -> list[Quad]:
    """The quads of revision ``number`` of ``plant``'s instance graph (pure: nothing written).

    Example:
        >>> t = KnownTruss(NamedNode("https://x/p/truss1"), (0.08, 0.0, 0.35),
        ...                dt.datetime(2026, 5, 1, tzinfo=dt.UTC))
        >>> quads = revision_quads("p", 1, conclusion=NamedNode("https://x/c"), previous=None,
        ...     visited=t.visited, stem=NamedNode("https://x/p/stem"),
        ...     frame=NamedNode("https://x/p/plantFrame"), trusses=[t], changes=Changes())
        >>> quads[0].graph_name.value
        'https://w3id.org/hypograph/graph/instance/p/1'
    """
    g = instance_graph(plant, number)
    at = _literal(visited)
    q = [
        Quad(g, RDF_TYPE, HG.InstanceRevision, g),
        Quad(g, HG.instanceOf, plant_iri(plant), g),
        Quad(g, HG.revisionNumber, Literal(str(number), datatype=XSD_INTEGER), g),
        Quad(g, HG.visitedAt, at, g),
        Quad(g, PROV.wasDerivedFrom, conclusion, g),
    ]
    if previous is not None:
        q.append(Quad(g, PROV.wasRevisionOf, previous, g))
    for truss in trusses:
        position = NamedNode(f"{g.value}/position/{local_name(truss.iri)}")
        q += [
            Quad(g, HG.knownTruss, truss.iri, g),
            Quad(truss.iri, HG.partOf, plant_iri(plant), g),
            Quad(position, RDF_TYPE, HG.GeometricConnection, g),
            Quad(position, HG.source, stem, g),
            Quad(position, HG.target, truss.iri, g),
            Quad(position, HG.expressedIn, frame, g),
            Quad(position, HG.visitedAt, _literal(truss.visited), g),
        ]
        q += [Quad(position, axis, Literal(repr(float(v)), datatype=XSD_DOUBLE), g)
              for axis, v in zip((HG.x, HG.y, HG.z), truss.position, strict=True)]
        if truss.detection is not None:
            q.append(Quad(position, PROV.wasDerivedFrom, truss.detection, g))
    events: list[tuple[str, NamedNode, NamedNode | None]] = [
        *((f"harvest/{local_name(t)}", HG.Harvest, t) for t in changes.harvested),
        *((f"new/{local_name(t)}", HG.NewTruss, t) for t in changes.new)]
    for name, kind, truss_iri in events:
        change = NamedNode(f"{g.value}/change/{name}")
        q += [Quad(g, HG.records, change, g), Quad(change, RDF_TYPE, kind, g),
              Quad(change, RDF_TYPE, HG.Change, g)]
        if truss_iri is not None:
            q.append(Quad(change, HG.forObject, truss_iri, g))
    for slot in changes.no_new:  # a finding, not a change: the model was not corrected there
        check = NamedNode(f"{g.value}/check/no-new/{local_name(slot)}")
        q += [Quad(g, HG.checked, check, g), Quad(check, RDF_TYPE, HG.NoNewTruss, g),
              Quad(check, HG.forObject, slot, g)]
    if changes.lowered is not None:
        change = NamedNode(f"{g.value}/change/lowering")
        q += [Quad(g, HG.records, change, g), Quad(change, RDF_TYPE, HG.Lowering, g),
              Quad(change, RDF_TYPE, HG.Change, g),
              Quad(change, HG.offset, Literal(repr(changes.lowered), datatype=XSD_DOUBLE), g)]
    return q


class Instances(Hypotheses, Measurements, Frames):
    """The instance graphs of the plants, and the trusses a task on a revisited plant looks for.

    It builds on the other parts: a revision is written from a task's conclusion, detections
    and the plant's frames.

    Attributes:
        visit_time: when the current visit happens (None: now); the days since a plant's
            current revision widen its known trusses' windows. A simulated revisit sets it.
    """

    def __init__(self, backend: Backend) -> None:
        super().__init__(backend)
        self.visit_time: dt.datetime | None = None
        self._views: dict[tuple[str, dt.datetime | None], _View | None] = {}

    def _forget(self) -> None:
        self._views.clear()
        super()._forget()

    # --- reading revisions ------------------------------------------------------------------

    def revisions(self, plant: str) -> list[Revision]:
        """The instance revisions of ``plant``, oldest first."""
        rows = self.select("select_revisions", {"plant": plant_iri(plant)})
        return [Revision(node(r, "revision"), integer(r, "n"), _datetime(text(r, "visited")),
                         node(r, "conclusion"), optional_node(r, "previous"),
                         text(r, "current") == "true") for r in rows]

    def current_revision(self, plant: str) -> Revision | None:
        """The revision of ``plant`` no other revises (of several, the highest number: every
        reader agrees), or None if no visit has concluded yet."""
        current = [r for r in self.revisions(plant) if r.current]
        return max(current, key=lambda r: (r.number, r.iri.value)) if current else None

    def known_trusses(self, revision: NamedNode) -> list[KnownTruss]:
        """The trusses ``revision`` knows, lowest first."""
        rows = self.select("select_known_trusses", {"revision": revision},
                           default_graph=[revision])
        return [KnownTruss(node(r, "truss"), (real(r, "x"), real(r, "y"), real(r, "z")),
                           _datetime(text(r, "visited")), optional_node(r, "detection"))
                for r in rows]

    def truss_history(self, plant: str, truss: NamedNode) -> list[tuple[int, str, float | None,
                                                                         str | None]]:
        """The history of ``truss``: (revision, visit time, height or None, change or None)."""
        rows = self.select("select_truss_history", {"plant": plant_iri(plant), "truss": truss})
        return [(integer(r, "n"), text(r, "visited"), real(r, "z") if "z" in r else None,
                 local_name(node(r, "change")) if "change" in r else None) for r in rows]

    def changes_since(self, plant: str, since: dt.datetime) -> list[tuple[int, str, str,
                                                                          str | None,
                                                                          float | None]]:
        """What changed on ``plant`` after ``since``: (revision, visit time, change, truss
        name or None, offset or None), oldest first."""
        rows = self.select("select_changes_since",
                           {"plant": plant_iri(plant), "since": _literal(since)})
        return [(integer(r, "n"), text(r, "visited"), local_name(node(r, "change")),
                 local_name(node(r, "truss")) if "truss" in r else None,
                 real(r, "offset") if "offset" in r else None) for r in rows]

    def task_revision(self, task: NamedNode) -> tuple[NamedNode, int, list[dict[str, object]]] | None:
        """The revision ``task``'s conclusion became (its IRI, number and the changes it
        recorded: ``{"change": "Harvest", "truss": IRI}``, ``{"change": "Lowering", "offset":
        m}``), or None if it became none."""
        rows = self.select("select_task_revision", {"conclusion": conclusion_iri(task)})
        if not rows:
            return None
        changes: list[dict[str, object]] = []
        for r in rows:
            if "change" not in r:
                continue
            entry: dict[str, object] = {"change": local_name(node(r, "change"))}
            if "truss" in r:
                entry["truss"] = node(r, "truss").value
            if "offset" in r:
                entry["offset"] = round(real(r, "offset"), 4)
            changes.append(entry)
        return node(rows[0], "revision"), integer(rows[0], "n"), changes

    # --- the trusses of the next task -------------------------------------------------------

    def _view(self, plant: str) -> _View | None:
        key = (plant, self.visit_time)
        if key not in self._views:
            current = self.current_revision(plant)
            self._views[key] = None if current is None else self._instance_view(plant, current)
        return self._views[key]

    def _window_facts(self, plant: str, revision: Revision,
                      known: Sequence[KnownTruss]) -> list[Fact]:
        """The facts of ``rules/revisit.lp``'s windows: the known trusses, the days since, the
        model's lowering, setting rate, spacings and slack, and the IRIs new trusses would get
        (one more than a setting rate of one a day could fill: the rules take those it allows)."""
        when = self.visit_time or dt.datetime.now(dt.UTC)
        days = max(0, math.ceil((when - revision.visited) / DAY))
        model = super().trusses(plant)
        radius = max((t.tomato_radius_max or 0.0 for t in model), default=0.0)
        lowering = self.select("select_lowering", {"plant": plant_iri(plant)},
                               default_graph=[self.prior_graph(plant)])
        lo, hi = (real(lowering[0], "lo"), real(lowering[0], "hi")) if lowering else (0.0, 0.0)
        facts = [fact("days", days), fact("lowering", _mm(lo), _mm(hi)), fact("slack", _mm(radius))]
        facts += [fact("slot", s.value, k) for k, s in enumerate(self._slots(plant, days + 1), 1)]
        setting = self.select("select_truss_setting", {"plant": plant_iri(plant)},
                              default_graph=[self.prior_graph(plant)])
        if setting:
            # trusses per 1000 days, as the rules count in integers
            facts.append(fact("setting", _mm(real(setting[0], "rate"))))
        facts += [fact("known", t.iri.value, _mm(t.position[2])) for t in known]
        radial = self.stem_coordinates(plant, [self.to_robot_frame(plant, t.position)
                                               for t in known])
        facts += [fact("known_radial", t.iri.value, _mm(r))
                  for t, (_, r) in zip(known, radial, strict=True)]
        facts.append(fact("tolerance", _mm(ASSOCIATION_TOLERANCE)))
        # how many tomatoes the detection each was measured by held (seen whole or in part), in
        # the task whose conclusion (conclusion_iri) the revision came from
        task = NamedNode(revision.conclusion.value.removesuffix("/conclusion"))
        tomatoes = {d.iri: d.tomatoes for d in self.detections(task)}
        facts += [fact("known_tomatoes", t.iri.value, tomatoes[t.detection]) for t in known
                  if t.detection is not None and t.detection in tomatoes]
        fewest = [t.tomatoes_min for t in model if t.tomatoes_min is not None]
        if fewest:
            facts.append(fact("fewest", min(fewest)))
        facts += [fact("model_spacing", _mm(s.z_min), _mm(s.z_max))
                  for s in super().spacings(plant)]
        return facts

    def _slots(self, plant: str, count: int) -> list[NamedNode]:
        """The IRIs the next ``count`` new trusses of ``plant`` get, in height order:
        ``truss<k>`` under the plant, k counting on from the trusses the model and every
        revision ever named."""
        names = {t.iri.value for t in super().trusses(plant)}
        for revision in self.revisions(plant):
            names |= {t.iri.value for t in self.known_trusses(revision.iri)}
        return [NamedNode(f"{plant_base(plant)}truss{len(names) + k}") for k in range(1, count + 1)]

    def _instance_view(self, plant: str, revision: Revision) -> _View:
        known = self.known_trusses(revision.iri)
        answer = _solve_revisit(self._window_facts(plant, revision, known))
        model = {t.iri.value: t for t in super().trusses(plant)}
        top = max(model.values(), key=lambda t: t.rank)
        radial = {str(t): (int(lo) / 1000.0, int(hi) / 1000.0)
                  for t, lo, hi in atoms(answer, "instance_radial", 3)}
        trusses = []
        for iri, rank, lo, hi in sorted(atoms(answer, "instance_truss", 4), key=lambda a: int(a[1])):
            template = model.get(str(iri), top)
            # a known truss where it was measured from the stem axis; a new one where the model says
            r_lo, r_hi = radial.get(str(iri), (template.radial_min, template.radial_max))
            trusses.append(ModelTruss(
                NamedNode(str(iri)), local_name(str(iri)), int(rank), int(lo) / 1000.0,
                int(hi) / 1000.0, r_lo, r_hi,
                template.tomatoes_min, template.tomatoes_max, template.tomato_radius_min,
                template.tomato_radius_max, template.tomato_spacing_max))
        spacings = [Spacing(NamedNode(str(a)), NamedNode(str(b)), int(lo) / 1000.0,
                            int(hi) / 1000.0)
                    for a, b, lo, hi in atoms(answer, "instance_spacing", 4)]
        return _View(revision.iri, trusses, sorted(spacings, key=lambda s: s.lower.value),
                     [NamedNode(str(t)) for (t,) in atoms(answer, "instance_required", 1)],
                     [NamedNode(str(t)) for (t,) in atoms(answer, "harvestable", 1)],
                     [NamedNode(str(t)) for (t,) in atoms(answer, "open_slot", 1)])

    def trusses(self, plant: str) -> list[ModelTruss]:
        """The trusses a task on ``plant`` looks for, lowest first: the known trusses of its
        current revision in their windows and the slots new ones may fill, else the model's."""
        view = self._view(plant)
        return super().trusses(plant) if view is None else list(view.trusses)

    def spacings(self, plant: str) -> list[Spacing]:
        """The vertical relations between neighbouring trusses: as measured for known ones
        (one shared offset moves them all), else the model's."""
        view = self._view(plant)
        return super().spacings(plant) if view is None else list(view.spacings)

    def required_trusses(self, plant: str) -> list[NamedNode]:
        """The trusses the task must localise: every known truss (or find it harvested) and
        every slot a new truss may fill (or see it unfilled), else the model's below the
        leaf-removal level."""
        view = self._view(plant)
        return super().required_trusses(plant) if view is None else list(view.required)

    def harvestable(self, plant: str) -> list[NamedNode]:
        """The known trusses that may have been harvested since the current revision (none
        without one)."""
        view = self._view(plant)
        return [] if view is None else list(view.harvestable)

    def known_positions(self, plant: str) -> dict[NamedNode, Vec3]:
        """Where the current revision measured each truss it knows (plant frame, m); none
        without a revision."""
        current = self.current_revision(plant)
        return {} if current is None else {t.iri: t.position
                                           for t in self.known_trusses(current.iri)}

    def new_truss_slots(self, plant: str) -> list[NamedNode]:
        """The slots new trusses of a revisited plant may fill, lowest first: required, and
        unfilled only where seen empty (``hypotheses.lp``); none without a revision."""
        view = self._view(plant)
        return [] if view is None else list(view.slots)

    # --- writing a revision -----------------------------------------------------------------

    def revise(self, plant: str, task: NamedNode) -> RevisionOutcome:
        """Write what concluded ``task`` measured as the next revision of ``plant``.

        Nothing is written unless the task concluded (done); the revision is checked with the
        shapes, the model's coherence and ``rules/revisit.lp`` (no truss moved on its own)
        before it is written, all or nothing.

        Raises:
            ValidationError: the revision breaks the shapes or the model's coherence, or a
                truss moved by more than the slack from the plant's shared offset.
        """
        concluded = self.conclusion(task)  # a task has a conclusion only once it is done
        if concluded is None:
            status = next((t.status for t in self.tasks(task)), "unknown")
            return RevisionOutcome(None, reason=f"the task is {status}, not done: no revision "
                                                "from it")
        _, anchors = concluded
        current = self.current_revision(plant)
        known = [] if current is None else self.known_trusses(current.iri)
        when = self.visit_time or dt.datetime.now(dt.UTC)
        detections = {d.iri: d for d in self.detections(task)}
        measured = []
        for truss, detection in sorted(anchors.items(), key=lambda kv: kv[0].value):
            local = self.to_plant_frame(plant, detections[detection].position)
            measured.append(KnownTruss(truss, local, when, detection))
        changes = self.changes(plant, known, measured, self.new_truss_slots(plant))
        number = 1 if current is None else current.number + 1
        quads = revision_quads(
            plant, number, conclusion=conclusion_iri(task),
            previous=None if current is None else current.iri, visited=when,
            stem=self.stem(plant), frame=self._frame(plant), trusses=measured, changes=changes)
        self._check(plant, quads, measured, changes)
        self._write(quads)
        self._views.clear()
        return RevisionOutcome(instance_graph(plant, number), changes)

    def changes(self, plant: str, known: Sequence[KnownTruss],
                measured: Sequence[KnownTruss], slots: Sequence[NamedNode] = ()) -> Changes:
        """What ``measured`` changed against ``known`` (``rules/revisit.lp``), and which of
        ``slots`` (those the visit looked for new trusses in) it left unfilled."""
        if not known:
            return Changes()
        radius = max((t.tomato_radius_max or 0.0 for t in super().trusses(plant)), default=0.0)
        facts = [fact("slack", _mm(radius))]
        facts += [fact("known", t.iri.value, _mm(t.position[2])) for t in known]
        facts += [fact("measured", t.iri.value, _mm(t.position[2])) for t in measured]
        facts += [fact("open_slot", s.value) for s in slots]
        answer = _solve_revisit(facts)
        lowered = atoms(answer, "lowered", 1)
        return Changes(
            harvested=tuple(sorted((NamedNode(str(t)) for (t,) in atoms(answer, "harvested", 1)),
                                   key=lambda n: n.value)),
            new=tuple(sorted((NamedNode(str(t)) for (t,) in atoms(answer, "appeared", 1)),
                             key=lambda n: n.value)),
            no_new=tuple(sorted((NamedNode(str(t)) for (t,) in atoms(answer, "no_new_truss", 1)),
                                key=lambda n: n.value)),
            lowered=int(lowered[0][0]) / 1000.0 if lowered else None,
            strays=tuple(NamedNode(str(t)) for (t,) in atoms(answer, "strays", 1)))

    def _check(self, plant: str, quads: list[Quad], measured: Sequence[KnownTruss],
               changes: Changes) -> None:
        """Refuse a revision that breaks the shapes, the model's spacings (coherence, the
        measured heights as windows of their own) or the shared offset of a lowering."""
        problems = shacl_violations([*quads, *self._context(plant, quads)])
        if changes.strays:
            names = ", ".join(local_name(t) for t in changes.strays)
            problems.append(f"truss {names} moved apart from the plant's shared offset "
                            f"({changes.lowered} m)")
        problems += coherence_violations(self._coherence_quads(plant, measured))
        if problems:
            raise ValidationError(f"revision of plant {plant!r} refused: " + "; ".join(problems))

    def _context(self, plant: str, quads: list[Quad]) -> list[Quad]:
        """What the shapes need to see beside a revision: the types of the conclusion it
        derives from and of the plant frame its positions are expressed in."""
        kinds = {PROV.wasDerivedFrom: HG.Conclusion}
        return [Quad(self._frame(plant), RDF_TYPE, HG.Frame),
                *(Quad(q.object, RDF_TYPE, kinds[q.predicate]) for q in quads
                  if q.predicate in kinds and q.subject == q.graph_name
                  and isinstance(q.object, NamedNode))]

    def _coherence_quads(self, plant: str, measured: Sequence[KnownTruss]) -> list[Quad]:
        """The measured trusses as a model for ``rules/coherence.lp``: each truss a window of
        its height +- the slack, neighbours at the model's widest spacing."""
        model = super().trusses(plant)
        slack = max((t.tomato_radius_max or 0.0 for t in model), default=0.0)
        spacings = super().spacings(plant)
        stem = self.stem(plant)
        q: list[Quad] = []
        ordered = sorted(measured, key=lambda t: t.position[2])
        for rank, truss in enumerate(ordered, 1):
            on_stem = NamedNode(f"{truss.iri.value}#onStem")
            q += [Quad(truss.iri, RDF_TYPE, TOM.Truss),
                  Quad(truss.iri, HG.rank, Literal(str(rank), datatype=XSD_INTEGER)),
                  Quad(on_stem, HG.source, stem), Quad(on_stem, HG.target, truss.iri),
                  Quad(stem, RDF_TYPE, TOM.Stem),
                  Quad(on_stem, HG.zMin, _double(truss.position[2] - slack)),
                  Quad(on_stem, HG.zMax, _double(truss.position[2] + slack))]
        if spacings:
            lo, hi = min(s.z_min for s in spacings), max(s.z_max for s in spacings)
            for lower, upper in itertools.pairwise(ordered):
                link = NamedNode(f"{upper.iri.value}#aboveLower")
                q += [Quad(link, HG.source, lower.iri), Quad(link, HG.target, upper.iri),
                      Quad(link, HG.zMin, _double(lo)), Quad(link, HG.zMax, _double(hi))]
        return q


def _double(value: float) -> Literal:
    return Literal(repr(float(value)), datatype=XSD_DOUBLE)


def _solve_revisit(facts: list[Fact]) -> AnswerSet:
    result = solve([rule_file("revisit")], facts, max_models=1)
    if not result.models:
        raise InputError("rules/revisit.lp has no answer set for the instance graph's facts")
    return result.models[0]


