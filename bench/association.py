"""Benchmark: semantic association end to end, from world-model facts to written hypotheses.

What it measures (the performance targets):

* For (trusses, detections) = (3,2), (3,4), (4,6), (6,8), (10,12), (20,24), (50,60) one world
  model holds one plant posed at (0.95, 0) in the robot frame, one task and one scan execution
  with the case's detections. The 3- and 4-truss cases use the shipped ``three_truss`` and ``four_truss``
  models; larger plants get a generated model (same layout as ``ontology/plants/three_truss.ttl``:
  rank, partOf, physicallyConnectedTo stem, an OnStem connection with zMin/zMax/radialMin/
  radialMax, an Above connection to the previous truss with the spacing 0.18-0.28 m, a leaf
  deck above the top truss; the absolute ranges grow along the chain), written to a temp dir
  and loaded with ``WorldModel.load_plant``.
* Detections (robot frame, seeded): the visible real trusses at heights sampled along the
  model's chain (the lowest in the middle 70 % of its range, each next one 1 cm inside the
  spacing range above the previous) with ±2 mm noise, 6-10 cm in front of the stem; and
  ``D - visible`` outliers, cyclically (see ``OUTLIER_KINDS``) a truss of the neighbouring plant
  0.22 m beside the stem, a split detection 1-2.5 cm off a visible truss (either of the two can
  be that truss: two optimal matchings), and a stray detection on the stem halfway between two
  trusses. (3,2) is the ambiguous scene of the query-machine tests: the top truss is hidden
  (occluded: fewer on-stem detections than trusses) and the two visible ones fit both
  (truss1, truss2) and (truss2, truss3). In (10,12), (20,24) and (50,60) one truss in the middle
  of the chain is hidden too.
* Timed: ``Associator.associate(task)`` end to end (facts from the world model, association.lp,
  prediction.lp, writing the family), after a few warm-up calls, with the garbage collector
  paused during each call. Every repetition associates the same detections of the same task
  again and writes a new family: the store grows by one family per call, which barely matters
  (the "drift" column: median of the last fifth of the calls over the first fifth).
  ``--fresh-task`` instead writes the same scan into a new task before each call (untimed); that
  does matter, since the detections query grows with the number of scans in the store.
* Reported: wall median and p95 (ms), the CPU-time median (process time: robust against other
  load on the machine, which the report flags), the hypotheses written, the ground rules of the
  association program (``statistics=True``, in a separate untimed call), and the median split
  into its parts (WM queries and frame conversion, association.lp, prediction.lp, writing, the
  rest; a separate pass that wraps those calls, so the main timing carries no instrumentation).

Targets (PASS/FAIL lines at the end): ≤ 5 ms median for 4 trusses / 6 detections, ≤ 50 ms for
20 trusses / 24 detections, ≤ 200 ms for 50 trusses / 60 detections.

Run from the repository root::

    python bench/association.py                    # full run (~20-30 s)
    python bench/association.py --quick            # fewer repeats (a few seconds)
    python bench/association.py --rounds 3 --markdown bench/ASSOCIATION_RESULTS.md
    python bench/association.py --profile 4,6      # cProfile of one case, top functions
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import math
import os
import platform
import pstats
import random
import re
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

try:
    import reasoner  # noqa: F401  (installed, or run from an editable install)
except ImportError:  # a plain source checkout: the repository root is one level up
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import clingo
import pyoxigraph
from pyoxigraph import NamedNode

import reasoner.association as association_module
from reasoner.association import Associator
from reasoner.records import DetectionRecord, ExecutionRecord
from reasoner.resources import plant_model_path
from reasoner.world_model import WorldModel

PLANT_X = 0.95
"""The stem base stands at (PLANT_X, 0, 0) in the robot frame."""
SCAN_SKILL = NamedNode("https://w3id.org/hypograph/skill/a")

SHIPPED = {3: "three_truss", 4: "four_truss"}
"""Plant models shipped in ontology/plants/, by number of trusses."""

TARGETS_MS = {(4, 6): 5.0, (20, 24): 50.0, (50, 60): 200.0}
"""Target: median association time with writing the hypotheses."""


@dataclass(frozen=True)
class Case:
    """One benchmark case: T model trusses, D detections, which real trusses are hidden.

    ``heights`` fixes the true truss heights (m) instead of sampling them; the detections still
    get their noise.
    """

    trusses: int
    detections: int
    hidden: tuple[int, ...] = ()  # ranks (1 = lowest) without a detection
    heights: tuple[float, ...] = ()

    @property
    def visible(self) -> int:
        return self.trusses - len(self.hidden)

    @property
    def outliers(self) -> int:
        return self.detections - self.visible

    @property
    def label(self) -> str:
        return f"{self.trusses}/{self.detections}"


CASES = (
    # the ambiguous scene of tests/reasoner/test_query_machine.py: the top truss is hidden and
    # the two visible ones fit both (truss1, truss2) and (truss2, truss3)
    Case(3, 2, hidden=(3,), heights=(0.465, 0.665, 0.90)),
    Case(3, 4),
    Case(4, 6),
    Case(6, 8),
    Case(10, 12, hidden=(5,)),
    Case(20, 24, hidden=(10,)),
    # a row's worth of trusses in one association (the target for several plants at once)
    Case(50, 60, hidden=(25,)),
)

OUTLIER_KINDS = ("beside", "split", "stray")
"""Outliers in this order, cyclically: a truss of the neighbouring plant 0.22 m beside the stem
(off the stem axis: never a candidate); a second detection of a visible truss 1-2.5 cm above or
below it (a split detection: either of the two can be the truss, so two matchings are optimal);
a stray detection on the stem halfway between two trusses (fits no spacing)."""


@dataclass
class Row:
    """The measurements of one case."""

    case: Case
    model: str
    times_ms: list[float]
    cpu_ms: list[float]
    hypotheses: int
    bound_reached: bool
    rules: int | None
    parts_ms: dict[str, float] = field(default_factory=dict)

    @property
    def median(self) -> float:
        return statistics.median(self.times_ms)

    @property
    def p95(self) -> float:
        return percentile(self.times_ms, 0.95)

    @property
    def cpu_median(self) -> float:
        return statistics.median(self.cpu_ms)

    @property
    def drift(self) -> float:
        """Median of the last fifth of the calls over that of the first fifth (store growth)."""
        n = max(1, len(self.times_ms) // 5)
        return statistics.median(self.times_ms[-n:]) / statistics.median(self.times_ms[:n])


def percentile(values: Sequence[float], q: float) -> float:
    """The q-quantile of ``values`` (linear interpolation between order statistics)."""
    ordered = sorted(values)
    pos = (len(ordered) - 1) * q
    lo, hi = math.floor(pos), math.ceil(pos)
    return ordered[lo] + (ordered[hi] - ordered[lo]) * (pos - lo)


# --- plant models ---------------------------------------------------------------------------

FIRST_RANGE = (0.30, 0.45)
"""Height range of the lowest truss (m above the stem base), as in three_truss.ttl."""
SPACING = (0.18, 0.28)
"""Spacing between neighbouring trusses (m): the strong invariant of the model."""
RADIAL = (0.04, 0.12)
"""Distance of a truss centre from the stem axis (m), as in the shipped models."""


def truss_range(rank: int) -> tuple[float, float]:
    """The absolute height range of truss ``rank``: the lowest one's, grown along the chain."""
    lo = FIRST_RANGE[0] + (rank - 1) * SPACING[0]
    hi = FIRST_RANGE[1] + (rank - 1) * SPACING[1]
    return round(lo, 3), round(hi, 3)


def shipped_tomatoes() -> str | None:
    """The tomatoes-per-truss line of the shipped three_truss model, if it has one."""
    text = plant_model_path("three_truss").read_text(encoding="utf-8")
    found = re.search(r"tom:tomatoesMin\s+\d+\s*;\s*tom:tomatoesMax\s+\d+\s*;", text)
    return found.group(0) if found else None


def plant_model_turtle(trusses: int) -> str:
    """A plant model with ``trusses`` trusses, in the format of ontology/plants/three_truss.ttl.

    Tomatoes per truss are modelled as in the shipped model (copied from it, if it has them).
    """
    top_lo, top_hi = truss_range(trusses)
    tomatoes = shipped_tomatoes()
    deck = (round(top_hi - 0.03, 3), round(top_hi + 0.12, 3))
    out = [
        f'# Plant model "truss_{trusses}": generated by bench/association.py ({trusses} trusses).',
        "@prefix :     <> .",
        "@prefix hg:   <https://w3id.org/hypograph/core#> .",
        "@prefix tom:  <https://w3id.org/hypograph/tomato#> .",
        "@prefix owl:  <http://www.w3.org/2002/07/owl#> .",
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .",
        "",
        "<> a owl:Ontology ;",
        '    owl:versionInfo "0.1.0" ;',
        "    owl:imports <https://w3id.org/hypograph/tomato> ;",
        f'    rdfs:label "{trusses}-truss tomato plant (benchmark)" .',
        "",
        ":plant a tom:Plant ;",
        '    rdfs:label "tomato plant" ;',
        "    hg:hasFrame :plantFrame .",
        ":plantFrame a hg:Frame ;",
        '    rdfs:label "plant frame (stem base, z up)" .',
        ":stem a tom:Stem ;",
        '    rdfs:label "stem" ;',
        "    hg:partOf :plant .",
        ":stemAtBase a hg:GeometricConnection ;",
        "    hg:source :plantFrame ; hg:target :stem ; hg:expressedIn :plantFrame ;",
        "    hg:x 0.0 ; hg:y 0.0 ; hg:z 0.0 .",
    ]
    for rank in range(1, trusses + 1):
        lo, hi = truss_range(rank)
        out += [
            "",
            f":truss{rank} a tom:Truss ;",
            f'    rdfs:label "truss {rank}" ;',
            f"    hg:rank {rank} ;",
            *([f"    {tomatoes}"] if tomatoes else []),
            "    hg:partOf :plant ;",
            "    hg:physicallyConnectedTo :stem .",
            f":truss{rank}OnStem a hg:GeometricConnection ;",
            f"    hg:source :stem ; hg:target :truss{rank} ; hg:expressedIn :plantFrame ;",
            f"    hg:zMin {lo:.3f} ; hg:zMax {hi:.3f} ;",
            f"    hg:radialMin {RADIAL[0]:.2f} ; hg:radialMax {RADIAL[1]:.2f} .",
        ]
        if rank > 1:
            out += [
                "",
                f":truss{rank}AboveTruss{rank - 1} a hg:GeometricConnection ;",
                f"    hg:source :truss{rank - 1} ; hg:target :truss{rank} ;"
                " hg:expressedIn :plantFrame ;",
                f"    hg:zMin {SPACING[0]:.2f} ; hg:zMax {SPACING[1]:.2f} .",
            ]
    out += [
        "",
        ":leafDeck a tom:LeafDeck ;",
        '    rdfs:label "leaf-removal level" ;',
        "    hg:partOf :plant .",
        ":leafDeckOnStem a hg:GeometricConnection ;",
        "    hg:source :stem ; hg:target :leafDeck ; hg:expressedIn :plantFrame ;",
        f"    hg:zMin {deck[0]:.3f} ; hg:zMax {deck[1]:.3f} .",
        "",
    ]
    assert top_lo < deck[1]
    return "\n".join(out)


def plant_model(trusses: int, folder: Path) -> str | Path:
    """The shipped model name for 3 or 4 trusses, else a generated Turtle file in ``folder``."""
    if trusses in SHIPPED:
        return SHIPPED[trusses]
    path = folder / f"truss_{trusses}.ttl"
    if not path.exists():
        path.write_text(plant_model_turtle(trusses), encoding="utf-8")
    return path


# --- detections -----------------------------------------------------------------------------


def robot_point(rng: random.Random, z: float, radial: float) -> tuple[float, float, float]:
    """A point ``radial`` from the stem axis on the camera's side, ``z`` above the stem base."""
    angle = rng.uniform(-0.5, 0.5)  # the scan sees the front half of the plant
    return (PLANT_X - radial * math.cos(angle), radial * math.sin(angle), z)


def true_heights(wm: WorldModel, plant: str, rng: random.Random) -> list[float]:
    """Truss heights (m) sampled along the model's chain, clear of the range bounds.

    The lowest truss lies in the middle 70 % of its range, each next one 1 cm inside the
    spacing range above the previous one (then clipped to its own range).
    """
    trusses = sorted(wm.trusses(plant), key=lambda t: t.rank)
    spacing = {s.upper: (s.z_min, s.z_max) for s in wm.spacings(plant)}
    first = trusses[0]
    margin = 0.15 * (first.z_max - first.z_min)
    heights = [rng.uniform(first.z_min + margin, first.z_max - margin)]
    for t in trusses[1:]:
        lo, hi = spacing[t.iri]
        z = heights[-1] + rng.uniform(lo + 0.01, hi - 0.01)
        heights.append(min(max(z, t.z_min), t.z_max))
    return heights


def case_detections(case: Case, heights: Sequence[float], seed: int) -> list[DetectionRecord]:
    """The detections of ``case`` in the robot frame, in scan order (bottom to top), seeded."""
    rng = random.Random(f"{seed}/{case.trusses}/{case.detections}/detections")
    visible = [rank for rank in range(1, case.trusses + 1) if rank not in case.hidden]
    points: list[tuple[float, float, float, int]] = []
    for rank in visible:
        z = heights[rank - 1] + rng.uniform(-0.002, 0.002)
        points.append((*robot_point(rng, z, rng.uniform(0.06, 0.10)), rng.randint(6, 9)))
    for i in range(case.outliers):
        kind = OUTLIER_KINDS[i % len(OUTLIER_KINDS)]
        if kind == "beside":
            z = rng.uniform(heights[0], heights[-1])
            side = 0.22 if (i // len(OUTLIER_KINDS)) % 2 == 0 else -0.22
            points.append((PLANT_X + rng.uniform(-0.03, 0.03), side, z, rng.randint(6, 9)))
        elif kind == "split":
            rank = rng.choice(visible)
            z = heights[rank - 1] + rng.choice((-1.0, 1.0)) * rng.uniform(0.01, 0.025)
            points.append((*robot_point(rng, z, rng.uniform(0.06, 0.10)), rng.randint(2, 4)))
        else:
            k = rng.randrange(case.trusses - 1)
            z = (heights[k] + heights[k + 1]) / 2 + rng.uniform(-0.01, 0.01)
            points.append((*robot_point(rng, z, rng.uniform(0.05, 0.09)), rng.randint(1, 3)))
    points.sort(key=lambda p: p[2])
    return [DetectionRecord((round(x, 4), round(y, 4), round(z, 4)), 0.02, n)
            for x, y, z, n in points]


# --- measuring ------------------------------------------------------------------------------


@dataclass
class Setup:
    """A world model with the case's plant, pose, task and scan."""

    wm: WorldModel
    plant: str
    task: NamedNode
    detections: list[DetectionRecord]

    def new_task(self) -> NamedNode:
        """A fresh task with the same scan (for ``--fresh-task``)."""
        task = self.wm.start_task(self.plant)
        self.wm.write_execution(task, ExecutionRecord(skill=SCAN_SKILL,
                                                      detections=list(self.detections)))
        return task


def build(case: Case, folder: Path, seed: int) -> tuple[Setup, str]:
    """The world model of ``case`` and the name of its plant model."""
    model = plant_model(case.trusses, folder)
    # a synthetic plant of 50 trusses grows taller than a robot frame's plausible 10 m
    wm = WorldModel(max_extent=100.0)
    plant = wm.load_plant(model, f"bench{case.trusses}")
    wm.set_plant_pose(plant, [PLANT_X, 0.0])
    heights = list(case.heights) or true_heights(
        wm, plant, random.Random(f"{seed}/{case.trusses}/{case.detections}/heights"))
    detections = case_detections(case, heights, seed)
    setup = Setup(wm, plant, wm.start_task(plant), detections)
    wm.write_execution(setup.task, ExecutionRecord(skill=SCAN_SKILL, detections=detections))
    return setup, model if isinstance(model, str) else model.name


def measure(case: Case, folder: Path, seed: int, repeat: int, warmup: int,
            fresh_task: bool) -> Row:
    """Time ``associate`` for one case; then count rules and split the time, untimed."""
    setup, model = build(case, folder, seed)
    associator = Associator(setup.wm, setup.plant)
    for _ in range(warmup):
        associator.associate(setup.new_task() if fresh_task else setup.task)
    times: list[float] = []
    cpu: list[float] = []
    gc_was_enabled = gc.isenabled()
    gc.collect()
    gc.disable()  # no collection pauses inside a timed call; collect between calls instead
    try:
        for i in range(repeat):
            task = setup.new_task() if fresh_task else setup.task
            start, start_cpu = time.perf_counter(), time.process_time()
            outcome = associator.associate(task)
            times.append((time.perf_counter() - start) * 1000.0)
            cpu.append((time.process_time() - start_cpu) * 1000.0)
            if i % 50 == 49:
                gc.collect()
    finally:
        if gc_was_enabled:
            gc.enable()
    if not outcome.consistent:
        raise RuntimeError(f"case {case.label}: no consistent matching (check the generator)")
    rules = associator.associate(setup.task, statistics=True).rules
    parts = split(associator, setup, max(10, min(repeat, 50)), fresh_task)
    return Row(case, model, times, cpu, len(outcome.hypotheses), outcome.bound_reached, rules,
               parts)


PARTS = ("queries", "association", "prediction", "writing")


@contextmanager
def instrumented(associator: Associator, clock: dict[str, float]) -> Iterator[None]:
    """Wrap the calls ``associate`` makes, so each adds its CPU time to ``clock[part]``.

    Wrapped: the world-model reads (trusses, spacings, detections, to_plant_frame_many or
    stem_coordinates, looked_regions), ``solve`` as the association module calls it
    (association.lp, or prediction.lp when called from ``_predictions``), and
    ``WorldModel.write_family``. Whatever a refactoring renames is simply not wrapped and ends
    up in "other".
    """
    wm = associator.wm
    restore: list[Callable[[], None]] = []

    def wrap(owner: Any, name: str, part: Callable[..., str] | str) -> None:
        original = getattr(owner, name, None)
        if original is None:
            return

        def timed(*args: Any, **kwargs: Any) -> Any:
            start = time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                key = part(*args, **kwargs) if callable(part) else part
                clock[key] = clock.get(key, 0.0) + time.process_time() - start

        setattr(owner, name, timed)
        if owner is association_module:
            restore.append(lambda: setattr(owner, name, original))
        else:
            restore.append(lambda: delattr(owner, name))  # instance attribute over the method

    def solve_part(rule_files: Sequence[Path], *_: Any, **__: Any) -> str:
        names = {Path(p).stem for p in rule_files}
        return "prediction" if "prediction" in names else "association"

    for name in ("trusses", "spacings", "detections", "to_plant_frame_many", "stem_coordinates",
                 "looked_regions"):
        wrap(wm, name, "queries")
    wrap(wm, "write_family", "writing")
    wrap(association_module, "solve", solve_part)
    try:
        yield
    finally:
        for undo in reversed(restore):
            undo()


def split(associator: Associator, setup: Setup, repeat: int, fresh_task: bool) -> dict[str, float]:
    """The median CPU time of each part of ``associate`` (ms), and the rest as "other"."""
    samples: dict[str, list[float]] = {p: [] for p in (*PARTS, "other")}
    for _ in range(repeat):
        task = setup.new_task() if fresh_task else setup.task
        clock: dict[str, float] = {}
        with instrumented(associator, clock):
            start = time.process_time()
            associator.associate(task)
            total = time.process_time() - start
        for p in PARTS:
            samples[p].append(clock.get(p, 0.0) * 1000.0)
        samples["other"].append((total - sum(clock.values())) * 1000.0)
    return {p: statistics.median(v) for p, v in samples.items()}


def profile(case: Case, folder: Path, seed: int, repeat: int, top: int) -> str:
    """cProfile of ``repeat`` associations of one case: the top functions by cumulative time."""
    setup, _ = build(case, folder, seed)
    associator = Associator(setup.wm, setup.plant)
    for _ in range(5):
        associator.associate(setup.task)
    profiler = cProfile.Profile()
    profiler.enable()
    for _ in range(repeat):
        associator.associate(setup.task)
    profiler.disable()
    lines: list[str] = []

    class Sink:
        def write(self, text: str) -> int:
            lines.append(text)
            return len(text)

    stats = pstats.Stats(profiler, stream=Sink())  # type: ignore[arg-type]
    stats.strip_dirs().sort_stats("cumulative").print_stats(top)
    return "".join(lines)


# --- report ---------------------------------------------------------------------------------


def table(rows: Sequence[Row]) -> str:
    """The results as a markdown table."""
    head = ("| trusses / detections | model | visible / hidden / outliers | median ms | p95 ms "
            "| CPU median ms | drift | hypotheses | ground rules | queries | association "
            "| prediction | writing | other |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        c = r.case
        hyp = f"{r.hypotheses}{' (bound)' if r.bound_reached else ''}"
        parts = " | ".join(f"{r.parts_ms.get(p, 0.0):.2f}" for p in (*PARTS, "other"))
        out.append(
            f"| {c.trusses} / {c.detections} | {r.model} | {c.visible} / {len(c.hidden)} / "
            f"{c.outliers} | {r.median:.2f} | {r.p95:.2f} | {r.cpu_median:.2f} | "
            f"{r.drift:.2f} | {hyp} | {r.rules} | {parts} |"
        )
    return "\n".join(out)


def verdicts(rows: Sequence[Row]) -> list[tuple[str, bool | None]]:
    """One line per performance target, with PASS (True), FAIL (False) or SKIP (None)."""
    by_case = {(r.case.trusses, r.case.detections): r for r in rows}
    out: list[tuple[str, bool | None]] = []
    for (t, d), limit in TARGETS_MS.items():
        r = by_case.get((t, d))
        if r is None:
            out.append((f"{t} trusses / {d} detections ≤ {limit:g} ms median: not run", None))
        else:
            out.append((f"{t} trusses / {d} detections ≤ {limit:g} ms median: "
                        f"{r.median:.2f} ms wall ({r.cpu_median:.2f} ms CPU)", r.median <= limit))
    return out


def environment() -> str:
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    return (f"Python {platform.python_version()}, clingo {clingo.__version__}, "
            f"pyoxigraph {pyoxigraph.__version__}, {platform.machine()} {platform.system()}, "
            f"{os.cpu_count()} CPUs, load average {load}")


def parse_case(text: str) -> Case:
    t, d = (int(v) for v in text.split(","))
    for case in CASES:
        if (case.trusses, case.detections) == (t, d):
            return case
    return Case(t, d, hidden=() if d >= t else tuple(range(1, t - d + 1)))


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description="Benchmark association (facts, solve, writing) against the performance targets.")
    parser.add_argument("--quick", action="store_true", help="fewer repeats (a few seconds)")
    parser.add_argument("--repeat", type=int, help="timed calls per case (default 200, quick 20)")
    parser.add_argument("--rounds", type=int, default=1,
                        help="run every case this often (fresh world models) and report the "
                             "round with the lowest median: steadier on a busy machine")
    parser.add_argument("--seed", type=int, default=1, help="seed of the detections")
    parser.add_argument("--fresh-task", action="store_true",
                        help="associate a fresh task with the same scan in every repetition")
    parser.add_argument("--markdown", type=Path, help="also write the report to this file")
    parser.add_argument("--check", action="store_true", help="exit 1 if a target fails")
    parser.add_argument("--profile", metavar="T,D",
                        help="instead of the table: cProfile of case T trusses, D detections")
    parser.add_argument("--top", type=int, default=30, help="functions shown by --profile")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    if args.rounds < 1:
        raise SystemExit("--rounds must be at least 1")
    repeat = args.repeat or (20 if args.quick else 200)
    warmup = 3 if args.quick else 10
    with tempfile.TemporaryDirectory(prefix="hypograph-bench-") as tmp:
        folder = Path(tmp)
        if args.profile:
            print(profile(parse_case(args.profile), folder, args.seed, repeat, args.top))
            return 0
        best: dict[Case, Row] = {}
        for round_ in range(1, args.rounds + 1):
            for case in CASES:
                row = measure(case, folder, args.seed, repeat, warmup, args.fresh_task)
                print(f"  round {round_}, {case.label}: {row.median:.2f} ms", file=sys.stderr,
                      flush=True)
                if case not in best or row.median < best[case].median:
                    best[case] = row
        rows = [best[case] for case in CASES]
    mode = ("a fresh task with the same scan per call" if args.fresh_task
            else "the same task associated again per call (one new family each)")
    report = [
        "# Association benchmark",
        "",
        f"{environment()}; {repeat} timed calls per case after {warmup} warm-up calls"
        + (f", best of {args.rounds} rounds (lowest median)" if args.rounds > 1 else "") + "; "
        f"{mode}; seed {args.seed}. Times in ms; the part columns are CPU-time medians of a "
        "separate, instrumented pass (queries: WM reads and frame conversion; association: "
        "association.lp load, ground and solve; prediction: prediction.lp likewise; writing: "
        "write_family; other: building facts and records in Python).",
        "",
        table(rows),
        "",
    ]
    busy = [r.case.label for r in rows if r.median > 1.3 * r.cpu_median]
    if busy:
        report += [f"Note: wall time exceeds CPU time by more than 30 % for {', '.join(busy)}: "
                   "the machine was busy, the wall figures are inflated by contention.", ""]
    failed = False
    for text, passed in verdicts(rows):
        word = "SKIP" if passed is None else ("PASS" if passed else "FAIL")
        failed |= passed is False
        report.append(f"- {word}: {text}")
    out = "\n".join(report) + "\n"
    print(out, end="")
    if args.markdown:
        args.markdown.write_text(out, encoding="utf-8")
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
