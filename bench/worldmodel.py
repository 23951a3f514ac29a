"""Benchmark: the world-model queries of one query-machine decision, pyoxigraph vs rdflib.

What it measures (DESIGN §10):

* For N plants in ONE store (default N = 1, 100, 1,000, 10,000), every plant gets its prior
  graph (the ``three_truss`` model, validated once and re-based per plant), a pose, and one task
  with a scan execution (3 truss detections), a family of 2 hypotheses (each with a missing
  truss and its predicted range) and a targeted-look execution with a looked region.
* One decision of the query machine runs the read queries it needs, for one random plant
  (those of ``QueryMachine.decision_facts`` and of planning the next skill):
  ``trusses``, ``spacings``, ``leaf_deck``, ``required_trusses``, ``detections``,
  ``executions``, ``hypotheses``, then for every hypothesis ``associations`` and
  ``missing_trusses`` and, for every missing truss, ``predicted_range``, then
  ``looked_regions`` and ``skills`` (15 queries here). On pyoxigraph these are the
  :class:`reasoner.world_model.WorldModel` methods (query and conversion into records); on
  rdflib the same ``.rq`` texts (prepared once, which is rdflib's fastest way), with the same
  graph scoping (a default-graph-scoped query runs on ``dataset.graph(iri)``, a
  ``GRAPH``-pattern query on a ``Dataset(default_union=False)``) and inputs bound with
  ``initBindings``, on an rdflib ``Dataset`` converted once from the pyoxigraph store; both
  must return the same number of rows per query.
* For N > 1 a 1-plant store is built in the same process and its decisions are interleaved
  with the big store's, so "× 1 plant" is robust against background load.
* Reported: median and p95 per decision (ms), per-query medians, load time and RSS growth of
  the pyoxigraph store, and rdflib's median per decision with the ratio rdflib / pyoxigraph.
  Each size runs in a fresh subprocess, so the memory figures are not blurred by earlier sizes.

Targets (PASS/FAIL lines at the end): decision ≤ 1 ms median; at 10,000 plants ≤ 1.5× the
1-plant median; ≥ 50× faster than rdflib at the largest size both ran.

Run from the repository root::

    python bench/worldmodel.py                 # full run: 1, 100, 1,000, 10,000 plants (~4 min)
    python bench/worldmodel.py --quick         # 1 and 100 plants, fewer repeats (< 30 s)
    python bench/worldmodel.py --sizes 1,1000 --repeat 500 --rdflib-max 1000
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
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

try:
    import reasoner  # noqa: F401  (installed, or run from an editable install)
except ImportError:  # a plain source checkout: the repository root is one level up
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pyoxigraph as ox
import rdflib
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.sparql import Query as RdflibQuery

import reasoner.world_model as world_model
from reasoner.records import (
    DetectionRecord,
    ExecutionRecord,
    HypothesisRecord,
    ViewpointRecord,
)
from reasoner.resources import plant_model_path
from reasoner.store import LocalStore
from reasoner.validation import require_valid_plant
from reasoner.vocabulary import (
    HYPOTHESIS_INDEX_GRAPH,
    SKILLS_GRAPH,
    plant_base,
    plant_iri,
    prior_graph,
)
from reasoner.world_model import WorldModel

T = TypeVar("T")

MODEL = "three_truss"
FULL_SIZES = (1, 100, 1_000, 10_000)
QUICK_SIZES = (1, 100)
# the per-query table, in the order one decision runs them
QUERY_ORDER = (
    "trusses", "spacings", "leaf_deck", "required_trusses", "detections", "executions",
    "hypotheses", "associations", "missing_trusses", "predicted_range", "looked_regions",
    "skills",
)
# queries whose default graph is one named graph (the others read named graphs with GRAPH)
DEFAULT_GRAPH_SCOPED = frozenset(
    {"trusses", "spacings", "leaf_deck", "required_trusses", "hypotheses", "skills"})
# query name -> .rq file; the scoping below mirrors reasoner/world_model.py
RQ_FILE = {
    "trusses": "select_trusses", "spacings": "select_spacings",
    "leaf_deck": "select_leaf_deck", "required_trusses": "select_required_trusses",
    "detections": "select_detections", "executions": "select_executions",
    "hypotheses": "select_hypotheses", "associations": "select_associations",
    "missing_trusses": "select_missing_trusses", "predicted_range": "select_predicted_position",
    "looked_regions": "select_looked_regions", "skills": "select_skills",
}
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


class Timer:
    """Times each query call of a decision; keeps every call's duration (s) by query name."""

    def __init__(self) -> None:
        self.calls: dict[str, list[float]] = {}

    def __call__(self, name: str, fn: Callable[..., T], *args: Any) -> T:
        start = time.perf_counter()
        result = fn(*args)
        self.calls.setdefault(name, []).append(time.perf_counter() - start)
        return result


@dataclass
class Sample:
    """Durations of repeated decisions on one backend."""

    decisions: list[float] = field(default_factory=list)
    timer: Timer = field(default_factory=Timer)
    calls_per_decision: dict[str, int] = field(default_factory=dict)

    def add(self, decide: Callable[[Plant, Timer], T], plant: Plant) -> T:
        """Run and time one decision about ``plant``; return what ``decide`` returned."""
        calls = Timer()
        start = time.perf_counter()
        result = decide(plant, calls)
        self.decisions.append(time.perf_counter() - start)
        for name, durations in calls.calls.items():
            self.timer.calls.setdefault(name, []).extend(durations)
            self.calls_per_decision[name] = len(durations)
        return result

    def summary(self) -> dict[str, Any]:
        ms = [d * 1e3 for d in self.decisions]
        return {
            "repeats": len(ms),
            "median_ms": statistics.median(ms) if ms else math.nan,
            "p95_ms": percentile(ms, 0.95),
            "per_query_ms": {k: statistics.median(v) * 1e3 for k, v in self.timer.calls.items()},
            "calls": self.calls_per_decision,
        }


# --- building the world model -----------------------------------------------------------------

TEMPLATE = "template"


def template_quads() -> list[ox.Quad]:
    """The plant model, parsed and SHACL-validated once, with the base IRI of plant TEMPLATE."""
    return require_valid_plant(plant_model_path(MODEL), plant_base(TEMPLATE))


def rebase(quads: Iterable[ox.Quad], plant: str) -> list[ox.Quad]:
    """The template's quads re-based onto plant ``plant``, in its prior graph.

    This is what ``WorldModel.load_plant`` would load (relative IRIs resolve against the plant's
    base IRI), without validating the same model file again for every plant.
    """
    old, new = plant_base(TEMPLATE), plant_base(plant)
    graph = prior_graph(plant)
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

    return [ox.Quad(term(q.subject), q.predicate, term(q.object), graph) for q in quads]


@dataclass
class Plant:
    """What the query machine knows when it decides about a plant: its name and task."""

    name: str
    task: ox.NamedNode


def skill_iris(wm: WorldModel) -> dict[str, ox.NamedNode]:
    """The skills of the world model by capability (``RegionScan``, ``TargetedLook``)."""
    return {s.capability: s.iri for s in wm.skills()}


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
        looked=records[0].predictions[target], found_empty=True, events=["completed"],
    )
    wm.write_execution(task, look)
    return task


def constant_time_drop(wm: WorldModel) -> None:
    """Make ``wm``'s graph drop O(1) for loading (``LocalStore.drop_graph`` is O(graphs)).

    ``LocalStore.drop_graph`` tests ``graph in store.named_graphs()``, a scan of every named
    graph, and ``set_plant_pose`` drops the localisation graph first: loading N plants costs
    O(N²) (minutes at 10,000 plants). This does the same with ``contains_named_graph``.
    """
    backend = wm.backend
    if not isinstance(backend, LocalStore):
        return
    store = backend._store

    def drop_graph(graph: ox.NamedNode) -> None:
        if store.contains_named_graph(graph):
            store.remove_graph(graph)

    backend.drop_graph = drop_graph  # type: ignore[method-assign]


def build(n: int, seed: int, *, stock: bool = False) -> tuple[WorldModel, list[Plant], float]:
    """A world model with ``n`` plants and their episodes; also the load time (s).

    Unless ``stock``, graph drops use :func:`constant_time_drop` while loading.
    """
    rng = random.Random(seed)
    template = template_quads()  # parsing and validating once is not part of the load time
    start = time.perf_counter()
    wm = WorldModel()
    if not stock:
        constant_time_drop(wm)
    names = [f"p{i:05d}" for i in range(n)]
    batch: list[ox.Quad] = []
    for name in names:
        batch += rebase(template, name)
        if len(batch) >= 50_000:
            wm.insert(batch)
            batch = []
    if batch:
        wm.insert(batch)
    skills = skill_iris(wm)
    model = wm.trusses(names[0])
    truss_names = [t.name for t in model]
    ranges = {t.name: (t.z_min, t.z_max) for t in model}
    plants = [Plant(name, write_episode(wm, name, skills, truss_names, ranges, rng))
              for name in names]
    return wm, plants, time.perf_counter() - start


# --- one decision on pyoxigraph -------------------------------------------------------------


def decide_oxigraph(wm: WorldModel, plant: Plant, t: Timer) -> None:
    """The world-model reads of one query-machine decision, through the WorldModel API."""
    t("trusses", wm.trusses, plant.name)
    t("spacings", wm.spacings, plant.name)
    t("leaf_deck", wm.leaf_deck, plant.name)
    t("required_trusses", wm.required_trusses, plant.name)
    t("detections", wm.detections, plant.task)
    t("executions", wm.executions, plant.task)
    for h in t("hypotheses", wm.hypotheses, plant.task):
        t("associations", wm.associations, h.iri)
        for truss in t("missing_trusses", wm.missing_trusses, h.iri, plant.name):
            t("predicted_range", wm.predicted_range, h.iri, truss)
    t("looked_regions", wm.looked_regions, plant.task)
    t("skills", wm.skills)


# --- the same queries on rdflib -------------------------------------------------------------


def to_rdflib_dataset(wm: WorldModel) -> rdflib.Dataset:
    """The world model's quads (all named graphs) in an rdflib Dataset (default_union=False)."""
    ds = rdflib.Dataset(default_union=False)
    nodes: dict[Any, Any] = {}
    graphs: dict[str, rdflib.Graph] = {}

    def node(t: Any) -> Any:
        found = nodes.get(t)
        if found is None:
            if isinstance(t, ox.NamedNode):
                found = rdflib.URIRef(t.value)
            elif isinstance(t, ox.BlankNode):
                found = rdflib.BNode(t.value)
            elif t.language:
                found = rdflib.Literal(t.value, lang=t.language)
            elif t.datatype.value == str(rdflib.XSD.string):
                found = rdflib.Literal(t.value)
            else:
                found = rdflib.Literal(t.value, datatype=rdflib.URIRef(t.datatype.value))
            nodes[t] = found
        return found

    def context(g: Any) -> rdflib.Graph:
        found = graphs.get(g.value)
        if found is None:
            found = graphs[g.value] = ds.graph(rdflib.URIRef(g.value))
        return found

    data = wm.dump(ox.RdfFormat.N_QUADS)
    ds.addN((node(q.subject), node(q.predicate), node(q.object), context(q.graph_name))
            for q in ox.parse(data, format=ox.RdfFormat.N_QUADS))
    return ds


# query name -> its input variables, in the order the decision passes them
INPUTS: dict[str, tuple[str, ...]] = {
    "trusses": ("plant",), "spacings": ("plant",), "leaf_deck": ("plant",),
    "required_trusses": ("plant",), "detections": ("task",), "executions": ("task",),
    "hypotheses": ("task",), "associations": ("hypothesis",),
    "missing_trusses": ("hypothesis", "plant", "prior"),
    "predicted_range": ("hypothesis", "truss"), "looked_regions": ("task",), "skills": (),
}


class RdflibWorld:
    """The decision's queries on an rdflib Dataset, scoped like reasoner/world_model.py."""

    def __init__(self, ds: rdflib.Dataset) -> None:
        self.ds = ds
        self.prepared: dict[str, RdflibQuery] = {
            name: prepareQuery(world_model.query_text(rq)) for name, rq in RQ_FILE.items()}

    def in_graph(self, name: str, graph: ox.NamedNode, *args: Any) -> list[Any]:
        """A query whose default graph is ``graph`` (pyoxigraph ``default_graph=[graph]``)."""
        scoped = self.ds.graph(rdflib.URIRef(graph.value))
        bindings = dict(zip(INPUTS[name], args, strict=True))
        return list(scoped.query(self.prepared[name], initBindings=bindings))

    def in_dataset(self, name: str, *args: Any) -> list[Any]:
        """A query that reads named graphs with GRAPH patterns (empty default graph)."""
        bindings = dict(zip(INPUTS[name], args, strict=True))
        return list(self.ds.query(self.prepared[name], initBindings=bindings))

    def decide(self, plant: Plant, t: Timer) -> dict[str, int]:
        """The reads of one decision (same chain as :func:`decide_oxigraph`); rows per query."""
        p = rdflib.URIRef(plant_iri(plant.name).value)
        prior = prior_graph(plant.name)
        task = rdflib.URIRef(plant.task.value)
        rows: dict[str, int] = {}

        def run(name: str, *args: Any) -> list[Any]:
            result = (t(name, self.in_graph, name, *args) if name in DEFAULT_GRAPH_SCOPED
                      else t(name, self.in_dataset, name, *args))
            rows[name] = rows.get(name, 0) + len(result)
            return result

        run("trusses", prior, p)
        run("spacings", prior, p)
        run("leaf_deck", prior, p)
        run("required_trusses", prior, p)
        run("detections", task)
        run("executions", task)
        for row in run("hypotheses", HYPOTHESIS_INDEX_GRAPH, task):
            h = row["hypothesis"]
            run("associations", h)
            for m in run("missing_trusses", h, p, rdflib.URIRef(prior.value)):
                run("predicted_range", h, m["truss"])
        run("looked_regions", task)
        run("skills", SKILLS_GRAPH)
        return rows


def oxigraph_rows(wm: WorldModel, plant: Plant) -> dict[str, int]:
    """Rows per query of one decision on pyoxigraph, to check that rdflib gets the same."""
    rows: dict[str, int] = {}

    def add(name: str, n: int) -> None:
        rows[name] = rows.get(name, 0) + n

    add("trusses", len(wm.trusses(plant.name)))
    add("spacings", len(wm.spacings(plant.name)))
    add("leaf_deck", 1)
    add("required_trusses", len(wm.required_trusses(plant.name)))
    add("detections", len(wm.detections(plant.task)))
    add("executions", len(wm.executions(plant.task)))
    hyps = wm.hypotheses(plant.task)
    add("hypotheses", len(hyps))
    for h in hyps:
        add("associations", len(wm.associations(h.iri)))
        missing = wm.missing_trusses(h.iri, plant.name)
        add("missing_trusses", len(missing))
        for m in missing:
            add("predicted_range", int(wm.predicted_range(h.iri, m) is not None))
    add("looked_regions", len(wm.looked_regions(plant.task)))
    add("skills", len(wm.skills()))
    return rows


# --- one size, in its own process -----------------------------------------------------------


@dataclass
class Settings:
    """How much to measure per size (passed to the worker process as JSON)."""

    repeat: int            # pyoxigraph decisions per size, at most …
    min_repeat: int        # … and at least (the time budget may stop in between)
    budget_s: float        # seconds of pyoxigraph decisions per size
    rdflib_max: int        # largest size also run on rdflib (0: never)
    rdflib_repeat: int     # rdflib decisions per size, at most …
    rdflib_budget_s: float  # … within this many seconds, but at least 3
    seed: int = 1
    queries: str | None = None  # a folder of .rq files that override the shipped ones
    stock_load: bool = False    # load with the stock (O(graphs)) LocalStore.drop_graph


def use_queries(folder: Path) -> None:
    """Let the world model (and the rdflib side) read ``folder/NAME.rq`` where it exists."""
    shipped = world_model.query_text

    @functools.cache
    def text(name: str) -> str:
        path = folder / (name if name.endswith(".rq") else f"{name}.rq")
        return path.read_text() if path.is_file() else shipped(name)

    setattr(world_model, "query_text", text)  # noqa: B010  (WorldModel.select looks it up here)


Run = tuple[Callable[[Plant, Timer], object], Sequence[Plant]]


def sample(runs: Sequence[Run], rng: random.Random, most: int, least: int, budget_s: float,
           first: Sample | None = None) -> list[Sample]:
    """Time decisions on random plants, one of each run in turn (order alternating).

    Interleaving the runs (the big store and a 1-plant store) makes their ratio robust against
    background load that changes during the benchmark. The count of each run is between
    ``least`` and ``most``, and stops at ``most`` or when ``budget_s`` is spent.
    """
    out = [first if first is not None and k == 0 else Sample() for k in range(len(runs))]
    deadline = time.perf_counter() + budget_s
    turn = 0
    while len(out[0].decisions) < most and (
            len(out[0].decisions) < least or time.perf_counter() < deadline):
        order = range(len(runs)) if turn % 2 == 0 else range(len(runs) - 1, -1, -1)
        for k in order:
            decide, plants = runs[k]
            out[k].add(decide, rng.choice(plants))
        turn += 1
    return out


def on_oxigraph(wm: WorldModel) -> Callable[[Plant, Timer], None]:
    """One decision on ``wm``, for :func:`sample`."""
    def decide(plant: Plant, t: Timer) -> None:
        decide_oxigraph(wm, plant, t)
    return decide


def run_size(n: int, settings: Settings) -> dict[str, Any]:
    """Build ``n`` plants, time decisions on pyoxigraph, then (if small enough) on rdflib.

    For ``n`` > 1 a 1-plant store is built too (after the memory is measured), and its decisions
    are interleaved with the big store's: ``vs_one`` is the ratio of their medians.
    """
    if settings.queries:
        use_queries(Path(settings.queries))
    gc.collect()
    rss_before = rss_mb()
    wm, plants, load_s = build(n, settings.seed, stock=settings.stock_load)
    gc.collect()
    rss_after = rss_mb()
    assert isinstance(wm.backend, LocalStore)
    result: dict[str, Any] = {
        "plants": n, "quads": len(wm.backend), "load_s": load_s,
        "rss_mb": rss_after - rss_before, "loadavg": os.getloadavg()[0],
    }
    rng = random.Random(settings.seed + 1)
    expected = oxigraph_rows(wm, plants[0])
    runs: list[Run] = [(on_oxigraph(wm), plants)]
    small = None
    if n > 1:
        small, small_plants, _ = build(1, settings.seed, stock=settings.stock_load)
        runs.append((on_oxigraph(small), small_plants))
    sample(runs, rng, 20, 20, 0.0)  # warm up
    measured = sample(runs, rng, settings.repeat, settings.min_repeat, settings.budget_s)
    result["oxigraph"] = measured[0].summary()
    one = measured[-1].summary()
    result["one_plant_ms"] = one["median_ms"]
    result["vs_one"] = result["oxigraph"]["median_ms"] / one["median_ms"]
    if small is not None:
        small.close()
    if n <= settings.rdflib_max and settings.rdflib_repeat > 0:
        start = time.perf_counter()
        world = RdflibWorld(to_rdflib_dataset(wm))
        result["rdflib_load_s"] = time.perf_counter() - start
        first = Sample()
        got = first.add(world.decide, plants[0])  # the check; the warm-up where that matters
        if got != expected:
            raise SystemExit(f"rdflib and pyoxigraph disagree: {got} != {expected}")
        if first.decisions[0] < 1.0:
            first = Sample()
        result["rdflib"] = sample([(world.decide, plants)], rng, settings.rdflib_repeat, 3,
                                  settings.rdflib_budget_s, first)[0].summary()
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
        "| plants | quads | load (s) | RSS growth (MB) | pyoxigraph median (ms) | p95 (ms) | "
        "1-plant median, interleaved (ms) | × 1 plant | rdflib median (ms) | "
        "rdflib / pyoxigraph | repeats (ox / rdflib) | load avg |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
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
            f"| {fmt(o['median_ms'])} | {fmt(o['p95_ms'])} | {fmt(r['one_plant_ms'])} | "
            f"{r['vs_one']:.2f}× | {rd_cells} | {o['repeats']} / {rd['repeats'] if rd else 0} | "
            f"{r['loadavg']:.1f} |"
        )
    head = " | ".join(f"ox {r['plants']:,}" for r in results)
    head += "".join(f" | rdflib {r['plants']:,}" for r in results if r.get("rdflib"))
    cols = len(results) + sum(1 for r in results if r.get("rdflib"))
    lines += ["", "Per-query median (ms per call; calls = calls per decision):", "",
              f"| query | calls | {head} |", "|---|---:|" + "---:|" * cols]
    calls = results[0]["oxigraph"]["calls"]
    for name in QUERY_ORDER:
        cells = [fmt(r["oxigraph"]["per_query_ms"].get(name)) for r in results]
        cells += [fmt(r["rdflib"]["per_query_ms"].get(name), 2) for r in results
                  if r.get("rdflib")]
        lines.append(f"| {name} | {calls.get(name, 0)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def verdicts(results: list[dict[str, Any]]) -> list[tuple[bool | None, str]]:
    """The DESIGN §10 targets as (passed, message); passed is None when not measured.

    The 1-plant median is that of the size-1 run (else the 1-plant store interleaved with the
    smallest size); the 10,000-plant ratio is the interleaved one, robust to background load.
    """
    by_size = {r["plants"]: r for r in results}
    out: list[tuple[bool | None, str]] = []
    smallest = min(results, key=lambda r: r["plants"])
    one = by_size[1]["oxigraph"]["median_ms"] if 1 in by_size else smallest["one_plant_ms"]
    out.append((one <= TARGET_MEDIAN_MS,
                f"decision median ≤ {TARGET_MEDIAN_MS} ms with 1 plant: {one:.3f} ms"))
    if 10_000 in by_size:
        big = by_size[10_000]
        cross = (f"; across runs {big['oxigraph']['median_ms'] / one:.2f}×"
                 if 1 in by_size else "")
        out.append((big["vs_one"] <= TARGET_FLATNESS,
                    f"10,000 plants ≤ {TARGET_FLATNESS}× the 1-plant median: "
                    f"{big['oxigraph']['median_ms']:.3f} / {big['one_plant_ms']:.3f} ms = "
                    f"{big['vs_one']:.2f}× (interleaved{cross})"))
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
    parser.add_argument("--repeat", type=int,
                        help="pyoxigraph decisions per size (default 1000, quick 200); at least "
                        "200 (quick 100) are run even if the 60 s (quick 5 s) budget is spent")
    parser.add_argument("--rdflib-max", type=int,
                        help="largest size also run on rdflib (default 1000, quick 100; 0: none). "
                        "At 1,000 plants one rdflib decision takes ~15 s; at 10,000 it would "
                        "take tens of minutes (GRAPH ?g scans every graph)")
    parser.add_argument("--rdflib-repeat", type=int,
                        help="rdflib decisions per size, at most (default 200, quick 20); at least "
                        "3 are run even if the 20 s (quick 2 s) budget is spent")
    parser.add_argument("--queries", type=Path,
                        help="a folder of .rq files that replace the shipped ones of the same "
                        "name (to measure a query rewrite)")
    parser.add_argument("--stock-load", action="store_true",
                        help="load with the stock LocalStore.drop_graph (O(graphs) per pose)")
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
        repeat=repeat, min_repeat=min(repeat, 100 if quick else 200),
        budget_s=5.0 if quick else 60.0,
        rdflib_max=args.rdflib_max if args.rdflib_max is not None else (100 if quick else 1000),
        rdflib_repeat=args.rdflib_repeat or (20 if quick else 200),
        rdflib_budget_s=2.0 if quick else 20.0, seed=args.seed,
        queries=str(args.queries.resolve()) if args.queries else None,
        stock_load=args.stock_load,
    )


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
    header = (f"World-model queries of one decision ({MODEL}; pyoxigraph {ox.__version__}, "
              f"rdflib {rdflib.__version__}, Python {platform.python_version()}, "
              f"{platform.machine()}; {time.perf_counter() - started:.0f} s wall)")
    if settings.queries:
        header += f"\n\nQueries overridden from {settings.queries}."
    if settings.stock_load:
        header += "\n\nLoaded with the stock LocalStore.drop_graph."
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
