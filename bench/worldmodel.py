"""Benchmark: the world-model queries of one query-machine decision, pyoxigraph vs rdflib.

What it measures (the performance targets):

* For N plants in ONE store (default N = 1, 100, 1,000, 10,000), every plant gets its prior
  graph (the ``three_truss`` model, validated once and re-based per plant), a pose, and one task
  with a scan execution (3 truss detections), a family of 2 hypotheses (each with a missing
  truss and its predicted range) and a targeted-look execution with a looked region.
* One decision for one random plant, timed end to end (median and p95), with every query it
  runs timed too (every read goes through ``WorldModel.select``, which the benchmark wraps):

  - ``--decision facts`` (default): ``QueryMachine.decision_facts`` — exactly what the query
    machine reads before each decision, with its once-per-task prior facts already read;
  - ``--decision reads``: every prior, task and per-hypothesis read method of the WorldModel
    (trusses, spacings, leaf deck, required trusses, detections, executions, hypotheses, the
    associations of each, the current family's state, looked regions, skills).

* rdflib: the queries a pyoxigraph decision ran (same ``.rq`` text, same inputs, same graph
  scope) are replayed on an rdflib ``Dataset`` converted once from the store. The scope is
  emulated: ``default_graph=[g]`` queries ``dataset.graph(g)``; ``named_graphs=[…]`` queries a
  ``Dataset(default_union=False)`` view that shows only those graphs; neither queries the whole
  ``Dataset(default_union=False)``. Inputs are bound with ``initBindings``, queries are prepared
  once (rdflib's fastest way), and every call must return as many rows as on pyoxigraph.
* For N > 1 a 1-plant store is built in the same process and its decisions are interleaved
  with the big store's, so "× 1 plant" is robust against background load.
* Also reported: load time and RSS growth of the pyoxigraph store. Each size runs in a fresh
  subprocess, so the memory figures are not blurred by earlier sizes.

Targets (PASS/FAIL lines at the end): decision ≤ 1 ms median with 1 plant; at 10,000 plants
≤ 1.5× the 1-plant median (judged twice: against the 1-plant store interleaved in the same
process, which isolates the query plans from background load, and against the separate 1-plant
run, which also includes process-wide effects of holding a big store); ≥ 50× faster than rdflib
at the largest size both ran.

Run from the repository root::

    python bench/worldmodel.py                 # full run: 1, 100, 1,000, 10,000 plants
    python bench/worldmodel.py --quick         # 1 and 100 plants, fewer repeats (< 30 s)
    python bench/worldmodel.py --decision reads --sizes 1,1000 --repeat 500
    python bench/worldmodel.py --queries /tmp/rewritten    # try .rq rewrites (same file names)
    python bench/worldmodel.py --markdown bench/WORLDMODEL_RESULTS.md   # also write the tables
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import gc
import json
import math
import os
import platform
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

try:
    import reasoner  # noqa: F401  (installed, or run from an editable install)
except ImportError:  # a plain source checkout: the repository root is one level up
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pyoxigraph as ox
import rdflib
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.sparql import Query as RdflibQuery

import reasoner.world_model.session as session
from reasoner.records import (
    DetectionRecord,
    ExecutionRecord,
    HypothesisRecord,
    ViewpointRecord,
)
from reasoner.resources import plant_model_path
from reasoner.validation import require_valid_plant
from reasoner.vocabulary import plant_base
from reasoner.world_model import WorldModel
from reasoner.world_model.prior import model_quads

MODEL = "three_truss"
FULL_SIZES = (1, 100, 1_000, 10_000)
QUICK_SIZES = (1, 100)
TARGET_MEDIAN_MS = 1.0
TARGET_FLATNESS = 1.5
TARGET_SPEEDUP = 50.0


# --- measuring --------------------------------------------------------------------------------


def rss_mb() -> float:
    """The current resident set size of this process (MB)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # peak, not current


def percentile(values: Sequence[float], q: float) -> float:
    """The ``q`` quantile (0–1) of ``values``, linearly interpolated."""
    ordered = sorted(values)
    if not ordered:
        return math.nan
    pos = q * (len(ordered) - 1)
    lo, hi = math.floor(pos), math.ceil(pos)
    return ordered[lo] + (ordered[hi] - ordered[lo]) * (pos - lo)


@dataclass
class Timer:
    """The duration (s) of every query call of one decision, by query name, in call order."""

    calls: dict[str, list[float]] = field(default_factory=dict)

    def add(self, name: str, seconds: float) -> None:
        self.calls.setdefault(name, []).append(seconds)


# A timed decision: run it for a plant, timing its queries into the Timer.
Decide = Callable[["Plant", Timer], object]


@dataclass
class Sample:
    """Durations of repeated decisions on one backend, and of their queries."""

    decisions: list[float] = field(default_factory=list)   # end to end
    queries: list[float] = field(default_factory=list)     # the decision's queries only
    per_query: dict[str, list[float]] = field(default_factory=dict)
    calls_per_decision: dict[str, int] = field(default_factory=dict)

    def add(self, decide: Decide, plant: Plant) -> None:
        """Run and time one decision about ``plant``."""
        calls = Timer()
        start = time.perf_counter()
        decide(plant, calls)
        self.decisions.append(time.perf_counter() - start)
        self.queries.append(sum(sum(d) for d in calls.calls.values()))
        for name, durations in calls.calls.items():
            self.per_query.setdefault(name, []).extend(durations)
            self.calls_per_decision[name] = len(durations)

    def summary(self) -> dict[str, Any]:
        ms = [d * 1e3 for d in self.decisions]
        q = [d * 1e3 for d in self.queries]
        return {
            "repeats": len(ms),
            "decision_ms": statistics.median(ms) if ms else math.nan,
            "median_ms": statistics.median(q) if q else math.nan,
            "p95_ms": percentile(q, 0.95),
            "per_query_ms": {k: statistics.median(v) * 1e3 for k, v in self.per_query.items()},
            "calls": self.calls_per_decision,
        }


# --- building the world model -----------------------------------------------------------------

TEMPLATE = "template"


def template_quads() -> list[ox.Quad]:
    """The plant model, parsed and SHACL-validated once, with the base IRI of plant TEMPLATE."""
    return require_valid_plant(plant_model_path(MODEL), plant_base(TEMPLATE))


def rebase(quads: Iterable[ox.Quad], plant: str) -> list[ox.Quad]:
    """The template's quads re-based onto plant ``plant``, in its model graph (and its link).

    This is what ``WorldModel.load_plant`` would load (relative IRIs resolve against the plant's
    base IRI), without validating the same model file again for every plant.
    """
    old, new = plant_base(TEMPLATE), plant_base(plant)
    memo: dict[Any, Any] = {}

    def term(t: Any) -> Any:
        if t in memo:
            return memo[t]
        if isinstance(t, ox.NamedNode) and t.value.startswith(old):
            mapped: Any = ox.NamedNode(new + t.value[len(old):])
        elif isinstance(t, ox.BlankNode):
            mapped = ox.BlankNode()  # a model's blank nodes are distinct per plant
        else:
            mapped = t
        memo[t] = mapped
        return mapped

    rebased = [ox.Quad(term(q.subject), q.predicate, term(q.object)) for q in quads]
    return model_quads(plant, rebased, f"{MODEL}.ttl")[1]


@dataclass
class Plant:
    """What the query machine knows when it decides about a plant: its name and task."""

    name: str
    task: ox.NamedNode


def write_episode(
    wm: WorldModel, plant: str, skills: dict[str, ox.NamedNode], truss_names: Sequence[str],
    ranges: dict[str, tuple[float, float]], rng: random.Random,
) -> ox.NamedNode:
    """One plant's episode so far: pose, task, scan with 3 detections, 2 hypotheses, a look."""
    x, y = rng.uniform(0.6, 0.9), rng.uniform(-0.2, 0.2)
    wm.set_plant_pose(plant, [x, y], rng.uniform(-0.3, 0.3))
    task = wm.start_task(plant, "benchmark")
    trusses = [ox.NamedNode(plant_base(plant) + n) for n in truss_names]
    heights = [sum(ranges[n]) / 2 for n in truss_names]
    detections = [
        DetectionRecord((x - 0.05, y, heights[0] + rng.gauss(0, 0.01)), 0.02, 5),
        DetectionRecord((x - 0.05, y + 0.02, heights[1] + rng.gauss(0, 0.01)), 0.02, 4),
        DetectionRecord((x + 0.25, y + 0.30, heights[1] - 0.05), 0.03, 3),  # neighbour's truss
    ]
    viewpoints = [ViewpointRecord((x - 0.45, y, 0.3 + 0.15 * i), (x, y, 0.3 + 0.15 * i), True)
                  for i in range(5)]
    scan = ExecutionRecord(skills["RegionScan"], viewpoints=viewpoints, detections=detections,
                           events=["completed"], parameters={"z_low": "0.30", "z_high": "1.10"})
    _, dets = wm.write_execution(task, scan)
    records = []
    for shift in (0, 1):  # det1, det2 matched to trusses (1, 2) or (2, 3); det3 an outlier
        assoc = {dets[k]: trusses[k + shift] for k in range(2) if k + shift < len(trusses)}
        matched = set(assoc.values())
        predictions = {t: ranges[n] for t, n in zip(trusses, truss_names, strict=True)
                       if t not in matched}
        records.append(HypothesisRecord(assoc, outliers=(dets[2],), predictions=predictions))
    _, hyps = wm.write_family(task, records, derived_from=dets)
    target = next(iter(records[0].predictions))
    look = ExecutionRecord(
        skills["TargetedLook"], hypothesis=hyps[0], target=target,
        viewpoints=[ViewpointRecord((x - 0.4, y + dy, 0.8), (x, y, 0.8), dy < 0.2)
                    for dy in (-0.2, 0.0, 0.2)],
        looked=records[0].predictions[target], empty=[records[0].predictions[target]],
        events=["completed"],
    )
    wm.write_execution(task, look)
    return task


def build(n: int, seed: int, *, disk: bool = False) -> tuple[WorldModel, list[Plant], float]:
    """A world model with ``n`` plants and their episodes; also the load time (s).

    With ``disk`` the store is an on-disk pyoxigraph store in a fresh temporary folder.
    """
    rng = random.Random(seed)
    template = template_quads()  # parsing and validating once is not part of the load time
    start = time.perf_counter()
    wm = WorldModel(path=tempfile.mkdtemp(prefix="wm-bench-")) if disk else WorldModel()
    names = [f"p{i:05d}" for i in range(n)]
    batch: list[ox.Quad] = []
    for name in names:
        batch += rebase(template, name)
        if len(batch) >= 50_000:
            wm.insert(batch)
            batch = []
    if batch:
        wm.insert(batch)
    skills = {s.capability: s.iri for s in wm.skills()}
    model = wm.trusses(names[0])
    truss_names = [t.name for t in model]
    ranges = {t.name: (t.z_min, t.z_max) for t in model}
    plants = [Plant(name, write_episode(wm, name, skills, truss_names, ranges, rng))
              for name in names]
    return wm, plants, time.perf_counter() - start


# --- one decision on pyoxigraph -------------------------------------------------------------


@dataclass
class Call:
    """One ``WorldModel.select`` call: its query, inputs, graph scope and row count."""

    name: str
    text: str
    substitutions: dict[str, Any]
    default_graph: list[ox.NamedNode] | None
    named_graphs: list[ox.NamedNode] | None
    rows: int


class Recorder:
    """Wraps ``wm.select`` to time every query by name and, when asked, record the calls.

    Every world-model read goes through ``WorldModel.select``, so this sees exactly the queries a
    decision runs (whatever the query machine's current code asks for), with their scoping.
    """

    def __init__(self, wm: WorldModel) -> None:
        self.timer: Timer | None = None
        self.calls: list[Call] | None = None
        select = wm.select

        def recording_select(
            query: str, substitutions: Mapping[str, Any] | None = None, *,
            default_graph: Sequence[ox.NamedNode] | None = None,
            named_graphs: Sequence[ox.NamedNode] | None = None,
        ) -> list[Any]:
            start = time.perf_counter()
            rows = select(query, substitutions, default_graph=default_graph,
                          named_graphs=named_graphs)
            took = time.perf_counter() - start
            shipped = query.startswith("select_") and "\n" not in query  # as WorldModel.select
            name = query.removesuffix(".rq").removeprefix("select_") if shipped else "(text)"
            if self.timer is not None:
                self.timer.add(name, took)
            if self.calls is not None:
                self.calls.append(Call(
                    name, session.query_text(query) if shipped else query,
                    dict(substitutions or {}),
                    None if default_graph is None else list(default_graph),
                    None if named_graphs is None else list(named_graphs), len(rows)))
            return rows

        wm.select = recording_select  # type: ignore[method-assign]


class Decision:
    """One decision's world-model reads on one world model; ``prepare`` runs untimed first."""

    def __init__(self, wm: WorldModel) -> None:
        self.wm = wm

    def prepare(self, plant: Plant) -> None:
        """Whatever a running task has read before this decision (nothing by default)."""

    def __call__(self, plant: Plant) -> None:
        raise NotImplementedError


class ReadsDecision(Decision):
    """``--decision reads``: every prior, task and hypothesis read through the WorldModel API.

    The prior is re-read, the associations of every hypothesis are read one at a time, and
    the current family's missing trusses and predicted ranges in one ``family_state``.
    """

    def __call__(self, plant: Plant) -> None:
        wm = self.wm
        wm.trusses(plant.name)
        wm.spacings(plant.name)
        wm.leaf_deck(plant.name)
        wm.required_trusses(plant.name)
        wm.detections(plant.task)
        wm.executions(plant.task)
        for h in wm.hypotheses(plant.task):
            wm.associations(h.iri)
        wm.family_state(plant.task)
        wm.looked_regions(plant.task)
        wm.skills()


class FactsDecision(Decision):
    """``--decision facts``: ``QueryMachine.decision_facts``, what the machine reads to decide.

    One query machine per plant; its once-per-task prior facts are read in ``prepare`` (as in a
    running task), so a decision runs the machine's per-decision queries only.
    """

    def __init__(self, wm: WorldModel) -> None:
        super().__init__(wm)
        from reasoner.query_machine import QueryMachine

        self.machine_type = QueryMachine
        self.machines: dict[str, QueryMachine] = {}

    def prepare(self, plant: Plant) -> None:
        if plant.name not in self.machines:
            machine = self.machine_type(self.wm, plant.name, {})
            machine.prior_facts()
            self.machines[plant.name] = machine

    def __call__(self, plant: Plant) -> None:
        self.machines[plant.name].decision_facts(plant.task)


DECISIONS: dict[str, type[Decision]] = {"facts": FactsDecision, "reads": ReadsDecision}


class OxigraphRun:
    """Decisions of one kind on one pyoxigraph world model, their queries timed."""

    def __init__(self, wm: WorldModel, kind: str) -> None:
        self.recorder = Recorder(wm)
        self.decision = DECISIONS[kind](wm)

    def prepare(self, plant: Plant) -> None:
        self.decision.prepare(plant)

    def __call__(self, plant: Plant, t: Timer) -> None:
        self.recorder.timer = t
        try:
            self.decision(plant)
        finally:
            self.recorder.timer = None

    def record(self, plant: Plant) -> list[Call]:
        """Run a decision untimed and return the queries it ran (for the rdflib replay)."""
        self.prepare(plant)
        self.recorder.calls = []
        try:
            self.decision(plant)
            return self.recorder.calls
        finally:
            self.recorder.calls = None


# --- the same queries on rdflib -------------------------------------------------------------


def to_rdflib_dataset(wm: WorldModel) -> rdflib.Dataset:
    """The world model's quads (all named graphs) in an rdflib Dataset (default_union=False)."""
    ds = rdflib.Dataset(default_union=False)
    data = wm.dump(ox.RdfFormat.N_QUADS)
    graphs: dict[str, rdflib.Graph] = {}

    def context(g: Any) -> rdflib.Graph:
        found = graphs.get(g.value)
        if found is None:
            found = graphs[g.value] = ds.graph(rdflib.URIRef(g.value))
        return found

    memo: dict[Any, Any] = {}

    def node(t: Any) -> Any:
        found = memo.get(t)
        if found is None:
            found = memo[t] = to_rdflib(t)
        return found

    ds.addN((node(q.subject), node(q.predicate), node(q.object), context(q.graph_name))
            for q in ox.parse(data, format=ox.RdfFormat.N_QUADS))
    return ds


def to_rdflib(t: Any) -> Any:
    """The rdflib term for a pyoxigraph term."""
    if isinstance(t, ox.NamedNode):
        return rdflib.URIRef(t.value)
    if isinstance(t, ox.BlankNode):
        return rdflib.BNode(t.value)
    if isinstance(t, ox.Literal):
        if t.language:
            return rdflib.Literal(t.value, lang=t.language)
        if t.datatype.value == str(rdflib.XSD.string):
            return rdflib.Literal(t.value)
        return rdflib.Literal(t.value, datatype=rdflib.URIRef(t.datatype.value))
    raise TypeError(f"cannot convert {t!r} to rdflib")


class ScopedDataset(rdflib.Dataset):
    """A view of an rdflib Dataset's store that shows only some named graphs (and an empty
    default graph): pyoxigraph's ``named_graphs=[…]`` without ``default_graph``."""

    def __init__(self, store: Any, graphs: Iterable[rdflib.URIRef]) -> None:
        super().__init__(store=store, default_union=False)
        self.visible = {g: rdflib.Graph(store=store, identifier=g) for g in graphs}
        self.empty_store = rdflib.Graph().store

    def contexts(self, triple: Any = None) -> Iterator[rdflib.Graph]:  # type: ignore[override]
        for graph in self.visible.values():
            if triple is None or triple in graph:
                yield graph

    def get_context(self, identifier: Any, *args: Any, **kwargs: Any) -> rdflib.Graph:
        found = self.visible.get(identifier)
        return found if found is not None else rdflib.Graph(self.empty_store, identifier)


SHIPPED_QUERY_TEXT = session.query_text  # before any --queries override


class RdflibReplay:
    """Replays recorded pyoxigraph calls on an rdflib Dataset, with the same graph scoping.

    A ``--queries`` override that rdflib cannot parse (e.g. Oxigraph's ``LATERAL``) is replayed
    with the shipped text of that query instead; ``fallbacks`` names those queries.
    """

    def __init__(self, ds: rdflib.Dataset) -> None:
        self.ds = ds
        self.prepared: dict[str, RdflibQuery] = {}
        self.fallbacks: set[str] = set()

    def _prepare(self, call: Call) -> RdflibQuery:
        query = self.prepared.get(call.text)
        if query is None:
            try:
                query = prepareQuery(call.text)
            except Exception:  # rdflib's parser raises pyparsing errors
                if call.name == "(text)":
                    raise
                query = prepareQuery(SHIPPED_QUERY_TEXT(f"select_{call.name}"))
                self.fallbacks.add(call.name)
            self.prepared[call.text] = query
        return query

    def run(self, call: Call) -> int:
        """Run one call; return its row count."""
        query = self._prepare(call)
        bindings = {k: to_rdflib(v) for k, v in call.substitutions.items()}
        target: rdflib.Graph
        if call.default_graph is not None and call.named_graphs is None:
            if len(call.default_graph) != 1:
                raise NotImplementedError("rdflib replay: a default graph of several graphs")
            target = self.ds.graph(rdflib.URIRef(call.default_graph[0].value))
        elif call.default_graph is None and call.named_graphs is not None:
            target = ScopedDataset(self.ds.store,
                                   [rdflib.URIRef(g.value) for g in call.named_graphs])
        elif call.default_graph is None:
            target = self.ds
        else:
            raise NotImplementedError("rdflib replay: both default_graph and named_graphs")
        return len(list(target.query(query, initBindings=bindings)))

    def decide(self, calls: Sequence[Call], t: Timer) -> None:
        """Replay one decision's calls, timing each; they must return the same row counts."""
        for call in calls:
            start = time.perf_counter()
            rows = self.run(call)
            t.add(call.name, time.perf_counter() - start)
            if rows != call.rows:
                raise SystemExit(f"rdflib returns {rows} rows for {call.name}, pyoxigraph "
                                 f"{call.rows} (inputs {call.substitutions})")


# --- one size, in its own process -----------------------------------------------------------


@dataclass
class Settings:
    """How much to measure per size (passed to the worker process as JSON)."""

    decision: str          # "facts" or "reads"
    repeat: int            # pyoxigraph decisions per size, at most …
    min_repeat: int        # … and at least (the time budget may stop in between)
    budget_s: float        # seconds of pyoxigraph decisions per size
    rdflib_max: int        # largest size also run on rdflib (0: never)
    rdflib_repeat: int     # rdflib decisions per size, at most …
    rdflib_budget_s: float  # … within this many seconds, but at least 3
    seed: int = 1
    queries: str | None = None  # a folder of .rq files that override the shipped ones
    disk: bool = False          # on-disk stores instead of in-memory ones


def use_queries(folder: Path) -> None:
    """Let the world model (and the rdflib side) read ``folder/NAME.rq`` where it exists."""
    shipped = session.query_text

    @functools.cache
    def text(name: str) -> str:
        path = folder / (name if name.endswith(".rq") else f"{name}.rq")
        return path.read_text() if path.is_file() else shipped(name)

    setattr(session, "query_text", text)  # noqa: B010  (WorldModel.select looks it up here)


def sample(runs: Sequence[OxigraphRun], plant_lists: Sequence[Sequence[Plant]],
           rng: random.Random, most: int, least: int, budget_s: float) -> list[Sample]:
    """Time decisions on random plants, one of each run in turn (order alternating).

    Interleaving the runs (the big store and a 1-plant store) makes their ratio robust against
    background load that changes during the benchmark. Each run gets between ``least`` and
    ``most`` decisions; it stops at ``most`` or when ``budget_s`` is spent.
    """
    out = [Sample() for _ in runs]
    deadline = time.perf_counter() + budget_s
    turn = 0
    while len(out[0].decisions) < most and (
            len(out[0].decisions) < least or time.perf_counter() < deadline):
        order = range(len(runs)) if turn % 2 == 0 else range(len(runs) - 1, -1, -1)
        for k in order:
            plant = rng.choice(plant_lists[k])
            runs[k].prepare(plant)
            out[k].add(runs[k], plant)
        turn += 1
    return out


def sample_rdflib(run: OxigraphRun, replay: RdflibReplay, plants: Sequence[Plant],
                  rng: random.Random, most: int, budget_s: float) -> Sample:
    """Replay decisions on rdflib: at least 3, at most ``most``, within ``budget_s``."""
    out = Sample()
    first = Sample()
    calls = run.record(plants[0])
    first.add(lambda _, t: replay.decide(calls, t), plants[0])  # the check; also a warm-up
    if first.decisions[0] >= 1.0:  # slow enough that warming up does not matter: keep it
        out = first
    deadline = time.perf_counter() + budget_s
    while len(out.decisions) < most and (
            len(out.decisions) < 3 or time.perf_counter() < deadline):
        plant = rng.choice(plants)
        calls = run.record(plant)
        out.add(lambda _, t, calls=calls: replay.decide(calls, t), plant)  # type: ignore[misc]
    return out


def run_size(n: int, settings: Settings) -> dict[str, Any]:
    """Build ``n`` plants, time decisions on pyoxigraph, then (if small enough) on rdflib.

    For ``n`` > 1 a 1-plant store is built too (after the memory is measured), and its decisions
    are interleaved with the big store's: ``vs_one`` is the ratio of their medians.
    """
    if settings.queries:
        use_queries(Path(settings.queries))
    gc.collect()
    rss_before = rss_mb()
    wm, plants, load_s = build(n, settings.seed, disk=settings.disk)
    gc.collect()
    rss_after = rss_mb()
    result: dict[str, Any] = {
        "plants": n, "quads": wm.quad_count(), "load_s": load_s,
        "rss_mb": rss_after - rss_before, "loadavg": os.getloadavg()[0],
    }
    rng = random.Random(settings.seed + 1)
    runs = [OxigraphRun(wm, settings.decision)]
    plant_lists = [plants]
    small = None
    if n > 1:
        small, small_plants, _ = build(1, settings.seed, disk=settings.disk)
        runs.append(OxigraphRun(small, settings.decision))
        plant_lists.append(small_plants)
    sample(runs, plant_lists, rng, 20, 20, 0.0)  # warm up
    measured = sample(runs, plant_lists, rng, settings.repeat, settings.min_repeat,
                      settings.budget_s)
    result["oxigraph"] = measured[0].summary()
    one = measured[-1].summary()
    result["one_plant_ms"] = one["median_ms"]
    result["vs_one"] = result["oxigraph"]["median_ms"] / one["median_ms"]
    if small is not None:
        small.close()
    if n <= settings.rdflib_max and settings.rdflib_repeat > 0:
        start = time.perf_counter()
        replay = RdflibReplay(to_rdflib_dataset(wm))
        result["rdflib_load_s"] = time.perf_counter() - start
        result["rdflib"] = sample_rdflib(runs[0], replay, plants, rng, settings.rdflib_repeat,
                                         settings.rdflib_budget_s).summary()
        result["rdflib_fallbacks"] = sorted(replay.fallbacks)
    wm.close()
    return result


# --- reporting ------------------------------------------------------------------------------


def fmt(value: float | None, digits: int = 3) -> str:
    """A number for a table cell (``—`` when missing)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    return f"{value:.{digits}f}"


def tables(results: list[dict[str, Any]], rdflib_max: int) -> str:
    """The two markdown tables: per decision and per query."""
    lines = [
        "Medians and p95 are of the decision's queries (the sum of its `WorldModel.select` "
        "calls); \"end to end\" adds what the decision does with the rows.",
        "",
        "| plants | quads | load (s) | RSS growth (MB) | pyoxigraph median (ms) | p95 (ms) | "
        "end to end (ms) | 1-plant median, interleaved (ms) | × 1 plant | rdflib median (ms) | "
        "rdflib / pyoxigraph | repeats (ox / rdflib) | load avg |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        o, rd = r["oxigraph"], r.get("rdflib")
        if rd:
            rd_cells = f"{fmt(rd['median_ms'], 1)} | {rd['median_ms'] / o['median_ms']:.0f}×"
        else:
            why = "not run" if rdflib_max == 0 else f"not run (> {rdflib_max:,} plants)"
            rd_cells = f"{why} | —"
        lines.append(
            f"| {r['plants']:,} | {r['quads']:,} | {fmt(r['load_s'], 2)} | {fmt(r['rss_mb'], 1)} "
            f"| {fmt(o['median_ms'])} | {fmt(o['p95_ms'])} | {fmt(o['decision_ms'])} | "
            f"{fmt(r['one_plant_ms'])} | "
            f"{r['vs_one']:.2f}× | {rd_cells} | {o['repeats']} / {rd['repeats'] if rd else 0} | "
            f"{r['loadavg']:.1f} |"
        )
    head = " | ".join(f"ox {r['plants']:,}" for r in results)
    head += "".join(f" | rdflib {r['plants']:,}" for r in results if r.get("rdflib"))
    cols = len(results) + sum(1 for r in results if r.get("rdflib"))
    lines += ["", "Per-query median (ms per call; calls = calls per decision):", "",
              f"| query | calls | {head} |", "|---|---:|" + "---:|" * cols]
    names: dict[str, int] = {}
    for r in results:
        for name, count in r["oxigraph"]["calls"].items():
            names.setdefault(name, count)
    for name, count in names.items():
        cells = [fmt(r["oxigraph"]["per_query_ms"].get(name)) for r in results]
        cells += [fmt(r["rdflib"]["per_query_ms"].get(name), 2) for r in results
                  if r.get("rdflib")]
        lines.append(f"| {name} | {count} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def verdicts(results: list[dict[str, Any]]) -> list[tuple[bool | None, str]]:
    """The performance targets as (passed, message); passed is None when not measured.

    The 1-plant median is that of the size-1 run (else the 1-plant store interleaved with the
    smallest size). The 10,000-plant ratio is given interleaved (robust to background load) and,
    when size 1 ran too, across the two processes.
    """
    by_size = {r["plants"]: r for r in results}
    out: list[tuple[bool | None, str]] = []
    smallest = min(results, key=lambda r: r["plants"])
    one = by_size[1]["oxigraph"]["median_ms"] if 1 in by_size else smallest["one_plant_ms"]
    out.append((one <= TARGET_MEDIAN_MS,
                f"decision queries ≤ {TARGET_MEDIAN_MS} ms median with 1 plant: {one:.3f} ms"))
    if 10_000 in by_size:
        big = by_size[10_000]
        ms = big["oxigraph"]["median_ms"]
        out.append((big["vs_one"] <= TARGET_FLATNESS,
                    f"10,000 plants ≤ {TARGET_FLATNESS}× the 1-plant median, interleaved in one "
                    f"process: {ms:.3f} / {big['one_plant_ms']:.3f} ms = {big['vs_one']:.2f}×"))
        if 1 in by_size:
            out.append((ms <= TARGET_FLATNESS * one,
                        f"10,000 plants ≤ {TARGET_FLATNESS}× the 1-plant median, separate "
                        f"processes: {ms:.3f} / {one:.3f} ms = {ms / one:.2f}×"))
    else:
        out.append((None, "10,000 plants vs 1 plant: not measured (size 10000 not run)"))
    both = [r for r in results if r.get("rdflib")]
    if both:
        r = max(both, key=lambda r: r["plants"])
        ratio = r["rdflib"]["median_ms"] / r["oxigraph"]["median_ms"]
        out.append((ratio >= TARGET_SPEEDUP,
                    f"≥ {TARGET_SPEEDUP:.0f}× faster than rdflib at {r['plants']:,} plants "
                    f"(the largest size both ran): {ratio:.0f}×"))
    else:
        out.append((None, "rdflib comparison: not run"))
    return out


# --- command line ---------------------------------------------------------------------------


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description="Time the world-model queries of one query-machine decision "
        "(pyoxigraph vs rdflib) for growing numbers of plants in one store.")
    parser.add_argument("--quick", action="store_true",
                        help="1 and 100 plants, fewer repeats (< 30 s)")
    parser.add_argument("--sizes", help="comma-separated plant counts (default 1,100,1000,10000)")
    parser.add_argument("--decision", choices=sorted(DECISIONS), default="facts",
                        help="facts: QueryMachine.decision_facts (default); reads: every prior, "
                        "task and per-hypothesis read method")
    parser.add_argument("--repeat", type=int,
                        help="pyoxigraph decisions per size (default 1000, quick 200); at least "
                        "200 (quick 100) are run even if the 60 s (quick 5 s) budget is spent")
    parser.add_argument("--rdflib-max", type=int,
                        help="largest size also run on rdflib (default 1000, quick 100; 0: none)."
                        " At 10,000 plants rdflib needs minutes per decision wherever a query "
                        "has GRAPH ?g (it evaluates the pattern in every graph)")
    parser.add_argument("--rdflib-repeat", type=int,
                        help="rdflib decisions per size, at most (default 200, quick 20); at least "
                        "3 are run even if the 20 s (quick 2 s) budget is spent")
    parser.add_argument("--queries", type=Path,
                        help="a folder of .rq files that replace the shipped ones of the same "
                        "name (to measure a query rewrite)")
    parser.add_argument("--disk", action="store_true",
                        help="on-disk pyoxigraph stores (in temporary folders) instead of in memory")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--markdown", type=Path, help="also write the report to this file")
    parser.add_argument("--check", action="store_true", help="exit 1 if a target fails")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.sizes:
        args.sizes = [int(s.replace("_", "")) for s in args.sizes.split(",") if s.strip()]
    else:
        args.sizes = list(QUICK_SIZES if args.quick else FULL_SIZES)
    if any(s < 1 for s in args.sizes):
        parser.error("--sizes must be positive plant counts")
    if args.queries is not None and not args.queries.is_dir():
        parser.error(f"--queries {args.queries}: no such folder")
    return args


def settings_from(args: argparse.Namespace) -> Settings:
    """The measurement settings for the command line (quick or full defaults)."""
    quick = args.quick
    repeat = args.repeat or (200 if quick else 1000)
    return Settings(
        decision=args.decision, repeat=repeat, min_repeat=min(repeat, 100 if quick else 200),
        budget_s=5.0 if quick else 60.0,
        rdflib_max=args.rdflib_max if args.rdflib_max is not None else (100 if quick else 1000),
        rdflib_repeat=args.rdflib_repeat or (20 if quick else 200),
        rdflib_budget_s=2.0 if quick else 20.0, seed=args.seed,
        queries=str(args.queries.resolve()) if args.queries else None,
        disk=args.disk,
    )


def source_version() -> str:
    """The repository's commit (``+`` if the working tree differs), or ``unknown``."""
    root = Path(__file__).resolve().parents[1]
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, text=True,
                                capture_output=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, text=True, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + ("+" if dirty.strip() else "")


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    if args.worker is not None:  # one size, in this fresh process; JSON on stdout
        n, settings = json.loads(args.worker)
        print(json.dumps(run_size(n, Settings(**settings))))
        return 0
    settings = settings_from(args)
    started = time.perf_counter()
    results = []
    for n in args.sizes:
        job = json.dumps([n, dataclasses.asdict(settings)])
        print(f"… plants: {n:,}", file=sys.stderr, flush=True)
        done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", job],
                              capture_output=True, text=True, check=False)
        if done.returncode != 0:
            sys.stderr.write(done.stderr)
            print(f"benchmark of {n:,} plants failed (exit {done.returncode})", file=sys.stderr)
            return 2
        results.append(json.loads(done.stdout.strip().splitlines()[-1]))
    header = (f"World-model queries of one decision (`--decision {settings.decision}`; {MODEL}; "
              f"commit {source_version()}; "
              f"pyoxigraph {ox.__version__}, rdflib {rdflib.__version__}, Python "
              f"{platform.python_version()}, {platform.machine()}, {os.cpu_count()} CPUs; "
              f"{time.perf_counter() - started:.0f} s wall)")
    if settings.queries:
        header += f"\n\nQueries overridden from {settings.queries}."
    if settings.disk:
        header += "\n\nOn-disk stores (`--disk`)."
    fallbacks = sorted({q for r in results for q in r.get("rdflib_fallbacks", [])})
    if fallbacks:
        header += ("\n\nrdflib cannot parse the overriding text of "
                   f"{', '.join(fallbacks)}: it ran the shipped text there.")
    report = [header, "", tables(results, settings.rdflib_max), ""]
    failed = False
    for passed, message in verdicts(results):
        word = "SKIP" if passed is None else ("PASS" if passed else "FAIL")
        failed |= passed is False
        report.append(f"{word}: {message}")
    text = "\n".join(report)
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n")
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
