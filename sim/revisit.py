"""Revisits (``hypograph revisit``): one plant seen again and again, on one world model.

A revisit scenario is a situation scenario (its plant, trusses and leaves are the first visit)
plus ``[[visit]]`` tables for the visits after it::

    [[visit]]
    days = 3                       # since the visit before
    lowered = [0.04, 0.07]         # m: every truss moves down by one sampled value
    harvested = ["truss1"]         # these trusses are gone
    new = [{ above = "truss3", spacing = [0.20, 0.25], azimuth = [-0.4, 0.4] }]
    [[visit.leaf]]                 # the leaves of this visit, as [[leaf]]
    occludes = "truss2"

A new truss is named ``truss<k>``, k one more than the trusses the plant has had, as the world
model names the truss it finds there. Each visit's episode is built from the one before (the
same tomatoes, moved down; harvested trusses removed; new ones grown), so the simulated truth
follows the plant. The visits run in order on one world model: a visit that concluded becomes the
plant's next instance revision (:mod:`reasoner.world_model.instances`), which the next visit
starts from; the report of each visit gives its viewpoints, outcome, and the changes found
beside the true ones.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from reasoner.errors import InputError, ScenarioError, ValidationError
from reasoner.planning import DEFAULT_PLANNER
from reasoner.report import Report
from reasoner.rig_skills import RigSkills
from reasoner.vocabulary import local_name
from reasoner.world_model import WorldModel, open_world_model
from reasoner.world_model.instances import RevisionOutcome
from sim.camera import CameraModel
from sim.episode import Episode, TrussInstance, stem_truss_center, truss_tomatoes
from sim.ground_truth import ground_truth_quads
from sim.run import run_task
from sim.scenario import check_against_model, read_toml, resolve_prior
from sim.scenario_parser import ScenarioParser
from sim.scenario_spec import IntParam, LeafSpec, Param, Scenario, sample_leaves
from sim.worker import episode_rig

_VISIT_KEYS = {"days", "lowered", "harvested", "new", "leaf"}
_NEW_KEYS = {"above", "spacing", "azimuth", "tomatoes", "radius"}
FIRST_VISIT = dt.datetime(2026, 3, 2, 8, 0, tzinfo=dt.UTC)
"""When the first visit of every simulated revisit happens (the days count from it)."""
LOWERED_TOLERANCE = 0.03
"""How far (m) a found lowering may be off the true one and still count as correct."""


@dataclass(frozen=True)
class NewTrussSpec:
    """A truss that sets between two visits, ``spacing`` above the truss named ``above``."""

    above: str
    spacing: Param
    azimuth: Param
    tomatoes: IntParam
    radius: Param


@dataclass(frozen=True)
class VisitSpec:
    """One ``[[visit]]`` table: what happened since the visit before, and this visit's leaves."""

    days: float
    lowered: Param
    harvested: tuple[str, ...]
    new: tuple[NewTrussSpec, ...]
    leaves: tuple[LeafSpec, ...]


@dataclass(frozen=True)
class RevisitScenario:
    """A parsed revisit scenario: the first visit (a situation scenario), then the others."""

    first: Scenario
    visits: tuple[VisitSpec, ...]

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self.first.name


@dataclass(frozen=True)
class Visit:
    """One sampled visit: its episode (the plant as it is then) and what changed before it."""

    number: int
    days: float
    episode: Episode
    lowered: float = 0.0
    harvested: tuple[str, ...] = ()
    new: tuple[str, ...] = ()


# --- parsing -----------------------------------------------------------------------------


class _VisitParser(ScenarioParser):
    """The ``[[visit]]`` tables, with the checks and messages of the scenario parser."""

    def visit(self, table: Mapping[str, Any], k: int, names: set[str], ever: int) -> VisitSpec:
        """Visit ``k``'s table; ``names`` (the trusses the plant has before it, of ``ever``
        it ever had) is updated to those it has after."""
        where = f"[[visit]] #{k}: "
        self.keys(table, _VISIT_KEYS, where)
        if "days" not in table:
            raise self.fail(where, "missing key 'days'")
        days = self.number(table["days"], where, "days")
        if days <= 0:
            raise self.fail(where, "key 'days' must be positive")
        lowered = self.param(table.get("lowered", 0.0), where, "lowered")
        if lowered.low < 0:
            raise self.fail(where, "key 'lowered' must not be negative (m down)")
        raw = table.get("harvested", [])
        if not isinstance(raw, list):
            raise self.fail(where, "key 'harvested' must be a list of truss names")
        harvested = tuple(self.string(n, where, "harvested") for n in raw)
        for name in harvested:
            if name not in names:
                raise self.fail(where, f"harvested = {name!r} names no truss the plant has then "
                                       f"(it has: {', '.join(sorted(names))})")
        names -= set(harvested)
        new_raw = table.get("new", [])
        if not isinstance(new_raw, list) or not all(isinstance(n, dict) for n in new_raw):
            raise self.fail(where, "key 'new' must be a list of tables "
                                   "({ above = ..., spacing = [..] })")
        new = []
        for i, entry in enumerate(new_raw, 1):
            at = f"{where}new #{i}: "
            self.keys(entry, _NEW_KEYS, at)
            for key in ("above", "spacing"):
                if key not in entry:
                    raise self.fail(at, f"missing key {key!r}")
            above = self.string(entry["above"], at, "above")
            if above not in names:
                raise self.fail(at, f"above = {above!r} names no truss the plant has then "
                                    f"(it has: {', '.join(sorted(names))})")
            spacing = self.param(entry["spacing"], at, "spacing")
            if spacing.low <= 0:
                raise self.fail(at, "key 'spacing' must be positive")
            new.append(NewTrussSpec(above, spacing, self.param(entry.get("azimuth", 0.0), at,
                                                                 "azimuth"),
                                    self.int_param(entry.get("tomatoes", [6, 10]), at,
                                                   "tomatoes"),
                                    self.param(entry.get("radius", [0.02, 0.035]), at,
                                               "radius")))
            names.add(f"truss{ever + len(new)}")
        leaves = tuple(self.leaf(t, i, f"[[visit]] #{k} [[visit.leaf]]")
                       for i, t in enumerate(self.tables(table, "leaf"), 1))
        for i, leaf in enumerate(leaves, 1):
            for name in leaf.occludes:
                if name not in names:
                    raise self.fail(f"[[visit]] #{k} [[visit.leaf]] #{i}: ",
                                    f"occludes = {name!r} names no truss the plant has then")
        return VisitSpec(days, lowered, harvested, tuple(new), leaves)


def load_revisit(path: str | Path) -> RevisitScenario:
    """Parse and validate a revisit scenario file.

    Raises:
        ScenarioError: one line naming the file, the table and the key that is wrong.
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: no such revisit scenario file")
    data = read_toml(path)
    visits = data.pop("visit", [])
    parser = _VisitParser(path)
    first = resolve_prior(parser.scenario(data), path)
    if not isinstance(visits, list) or not all(isinstance(v, dict) for v in visits) or not visits:
        raise parser.fail("", "a revisit scenario needs [[visit]] tables after the first visit")
    names = {t.model for t in first.trusses if t.model is not None}
    ever = len(names)
    specs = []
    for k, table in enumerate(visits, 2):
        spec = parser.visit(table, k, names, ever)
        ever += len(spec.new)
        specs.append(spec)
    return RevisitScenario(first, tuple(specs))


# --- sampling ------------------------------------------------------------------------------


def _lowered(truss: TrussInstance, by: float) -> TrussInstance:
    """``truss`` moved down by ``by`` (m), tomatoes and all."""
    tomatoes = tuple(replace(t, center=(t.center[0], t.center[1], t.center[2] - by))
                     for t in truss.tomatoes)
    x, y, z = truss.center
    return replace(truss, center=(x, y, z - by), height=truss.height - by, tomatoes=tomatoes)


def visits(scenario: RevisitScenario, index: int = 0) -> list[Visit]:
    """Sample every visit of episode ``index``: the first from the situation scenario, each
    later one from the one before (seeded by the scenario's seed, the episode and the visit)."""
    first = scenario.first.episode(index)
    out = [Visit(1, 0.0, first)]
    ever = sum(1 for t in first.trusses if t.model is not None)
    for k, spec in enumerate(scenario.visits, 2):
        before = out[-1].episode
        rng = np.random.default_rng([scenario.first.seed, index, k])
        by = spec.lowered.sample(rng)
        kept = [_lowered(t, by) for t in before.trusses if t.model not in spec.harvested]
        by_name = {t.model: t for t in kept if t.model is not None}
        new_names = []
        for new in spec.new:
            ever += 1
            name = f"truss{ever}"
            height = by_name[new.above].height + new.spacing.sample(rng)
            azimuth = new.azimuth.sample(rng)
            center = stem_truss_center(before.stem_position, height, azimuth)
            outward = math.atan2(center[1] - before.stem_position[1],
                                 center[0] - before.stem_position[0])
            tomatoes = truss_tomatoes(rng, center, outward, new.tomatoes.sample(rng),
                                      (new.radius.low, new.radius.high))
            truss = TrussInstance(name, center, height, azimuth, tomatoes)
            kept.append(truss)
            by_name[name] = truss
            new_names.append(name)
        leaves = sample_leaves(spec.leaves, by_name, rng)
        episode = replace(before, trusses=tuple(kept), leaves=tuple(leaves))
        out.append(Visit(k, spec.days, episode, by, spec.harvested, tuple(new_names)))
    return out


# --- running -------------------------------------------------------------------------------


def _changes_found(outcome: RevisionOutcome) -> dict[str, Any]:
    changes = outcome.changes
    return {"revision": None if outcome.revision is None else outcome.revision.value,
            "harvested": sorted(local_name(t) for t in changes.harvested),
            "new": sorted(local_name(t) for t in changes.new),
            "no_new": sorted(local_name(t) for t in changes.no_new),
            "lowered": None if changes.lowered is None else round(changes.lowered, 4),
            "reason": outcome.reason}


def _judge(visit: Visit, found: Mapping[str, Any]) -> dict[str, Any]:
    """Whether the changes found are the true ones (None where nothing of that kind happened
    and nothing was found)."""
    if visit.number == 1 or found["revision"] is None:
        return {"harvested": None, "new": None, "lowered": None}
    harvested = None if not visit.harvested and not found["harvested"] else \
        sorted(visit.harvested) == found["harvested"]
    new = None if not visit.new and not found["new"] else sorted(visit.new) == found["new"]
    lowered = None if found["lowered"] is None else \
        abs(found["lowered"] - visit.lowered) <= LOWERED_TOLERANCE
    return {"harvested": harvested, "new": new, "lowered": lowered}


def run_revisit(
    scenario_file: str | Path, episode: int = 0, *, store: str | None = None,
    endpoint: str | None = None, width: int = 320, planner: str = DEFAULT_PLANNER,
    on_step: Callable[[str], None] | None = None, wm: WorldModel | None = None,
) -> Report:
    """Run every visit of episode ``episode`` in order on one world model; report each.

    The plant is named after the scenario and the episode, so that the runs of several
    episodes (or scenarios) on one store keep their plants apart.
    """
    if episode < 0:
        raise InputError(f"episode {episode}: an episode is numbered from 0")
    scenario = load_revisit(scenario_file)
    sampled = visits(scenario, episode)
    camera = CameraModel(width=width, height=width * 3 // 4)
    wm = wm or open_world_model(store=store, endpoint=endpoint)
    plant = wm.load_plant(scenario.first.prior_path or scenario.first.prior,
                          f"revisit-{Path(scenario_file).stem}-{episode}")
    if wm.revisions(plant):
        raise InputError(f"plant {plant!r} already has {len(wm.revisions(plant))} instance "
                         "revision(s) in this store: a revisit run starts from a first visit; "
                         "give a new store, or another --episode")
    check_against_model(scenario.first, [t.name for t in wm.trusses(plant)])
    reports = []
    when = FIRST_VISIT
    for visit in sampled:
        when += dt.timedelta(days=visit.days)
        wm.visit_time = when
        if on_step is not None:
            on_step(f"visit {visit.number}, {when:%Y-%m-%d} ({visit.days:g} days after the last)")
        ep = visit.episode
        wm.set_plant_pose(plant, [*ep.stem_position, 0.0])
        with episode_rig(ep, camera) as rig:
            skills = RigSkills(rig)
            task = wm.start_task(plant, f"revisit {scenario.name}, episode {episode}, visit "
                                        f"{visit.number}", planner=planner)
            truth = ground_truth_quads(task, plant, (ep.scenario, ep.index, ep.seed),
                                       ep.ground_truth())
            report, _ = run_task(wm, task, plant, skills, truth, on_step=on_step,
                                 planner=planner)
        try:
            outcome = wm.revise(plant, task)
        except ValidationError as refused:
            # what the visit measured breaks the model (shapes, spacings, the shared offset): the
            # plant keeps its last revision, the visit says why, and the next visit goes on
            outcome = RevisionOutcome(None, reason=str(refused))
        found = _changes_found(outcome)
        reports.append({
            "visit": visit.number, "days": visit.days, "visited": when.isoformat(),
            "task": task.value, "status": report["status"], "viewpoints": report["viewpoints"],
            "skills": [[s["skill"], s["viewpoints"]] for s in report["skills"]],
            "evaluation": report.get("evaluation"),
            "changes": found,
            "truth": {"harvested": list(visit.harvested), "new": list(visit.new),
                      "lowered": round(visit.lowered, 4)},
            "correct": _judge(visit, found),
        })
    return {"scenario": scenario.name, "episode": episode, "plant": plant, "visits": reports}


def format_revisit(report: Report) -> str:
    """The report of a revisit as a person reads it: one line per visit."""
    lines = [f"revisit {report['scenario']}, episode {report['episode']} (plant "
             f"{report['plant']})", "",
             "visit  days  status        viewpoints  outcome       changes found "
             "(truth)"]
    for v in report["visits"]:
        ev = v["evaluation"] or {}
        found, truth = v["changes"], v["truth"]
        parts = []
        if found["lowered"] is not None:
            parts.append(f"lowered {found['lowered']:.3f} m ({truth['lowered']:.3f})")
        parts.append("harvested " + (", ".join(found["harvested"]) or "-")
                     + f" ({', '.join(truth['harvested']) or '-'})")
        parts.append("new " + (", ".join(found["new"]) or "-")
                     + f" ({', '.join(truth['new']) or '-'})")
        if found["revision"] is None:
            parts = [f"no revision: {found['reason']}"]
        lines.append(f"{v['visit']:>5}  {v['days']:>4g}  {v['status']:<12}  "
                     f"{v['viewpoints']:>10}  {ev.get('outcome', '-'):<12}  "
                     + "; ".join(parts))
    return "\n".join(lines)


def cmd_revisit(args: argparse.Namespace) -> int:
    """``hypograph revisit``."""
    report = run_revisit(args.scenario, args.episode, store=args.store, endpoint=args.endpoint,
                         width=args.width, planner=args.planner,
                         on_step=None if args.json else
                         (lambda line: print(f"… {line}", file=sys.stderr)))
    print(json.dumps(report, indent=2) if args.json else format_revisit(report))
    return 0


def summary(reports: Sequence[Report]) -> dict[str, Any]:
    """The figures of many revisits: viewpoints of later visits against the first, recall,
    changes reported correctly where they occur, false conclusions, revisions from tasks not
    done."""
    first_vp = [r["visits"][0]["viewpoints"] for r in reports]
    later_vp = [v["viewpoints"] for r in reports for v in r["visits"][1:]]

    def recall(vs: Sequence[Mapping[str, Any]]) -> float:
        values = [v["evaluation"]["recall"] for v in vs if v["evaluation"]]
        return float(np.mean(values)) if values else math.nan

    later = [v for r in reports for v in r["visits"][1:]]
    every = [v for r in reports for v in r["visits"]]

    def rate(kind: str) -> tuple[int, int]:
        occur = [v for v in later if v["truth"][kind]]
        return sum(1 for v in occur if v["correct"][kind]), len(occur)

    return {
        "revisits": len(reports), "visits": len(every),
        "first_viewpoints": float(np.mean(first_vp)), "later_viewpoints": float(np.mean(later_vp)),
        "ratio": float(np.mean(later_vp) / np.mean(first_vp)),
        "first_recall": recall([r["visits"][0] for r in reports]), "later_recall": recall(later),
        "harvested": rate("harvested"), "new": rate("new"),
        "lowered": (sum(1 for v in later if v["correct"]["lowered"]),
                    sum(1 for v in later if v["changes"]["lowered"] is not None)),
        "false": sum(1 for v in every if (v["evaluation"] or {}).get("outcome") == "false"),
        "undetermined": sum(1 for v in every if v["status"] != "done"),
        "revisions_not_done": sum(1 for v in every
                                  if v["status"] != "done" and v["changes"]["revision"]),
    }



# --- the experiment's revisit table ----------------------------------------------------------

REVISIT_DIR = Path(__file__).resolve().parent / "scenarios" / "revisits"
"""The revisit scenarios that ship with hypograph (``hypograph experiment`` runs them all)."""


def _one(job: tuple[str, int, int, str]) -> Report:
    path, index, width, planner = job
    return run_revisit(path, index, width=width, planner=planner)


def run_revisit_table(out: Path, *, episodes: int | None = None, jobs: int = 2,
                      width: int = 320, planner: str = DEFAULT_PLANNER) -> str:
    """Run every shipped revisit scenario (``episodes`` each, default the scenario's), write
    ``revisits.jsonl`` (one report per revisit), ``revisits.csv`` and ``revisits.md`` into
    ``out``, and return the table as Markdown."""
    from concurrent.futures import ProcessPoolExecutor

    from sim.worker import start

    files = sorted(REVISIT_DIR.glob("*.toml"))
    work = [(str(f), i, width, planner) for f in files
            for i in range(episodes or load_revisit(f).first.episodes)]
    with ProcessPoolExecutor(max(1, jobs), initializer=start) as pool:
        reports = list(pool.map(_one, work))
    out.mkdir(parents=True, exist_ok=True)
    with (out / "revisits.jsonl").open("w", encoding="utf-8") as stream:
        for report in reports:
            stream.write(json.dumps(report) + "\n")
    by_scenario: dict[str, list[Report]] = {}
    for report in reports:
        by_scenario.setdefault(report["scenario"], []).append(report)
    rows = [(name, summary(group)) for name, group in by_scenario.items()]
    rows.append(("all", summary(reports)))
    header = ["scenario", "revisits", "visits", "viewpoints first", "viewpoints later",
              "later / first", "recall first", "recall later", "harvested found",
              "new found", "lowering within 3 cm", "false", "undetermined",
              "revisions from tasks not done"]

    def cells(s: Mapping[str, Any]) -> list[str]:
        return [str(s["revisits"]), str(s["visits"]), f"{s['first_viewpoints']:.1f}",
                f"{s['later_viewpoints']:.1f}", f"{100 * s['ratio']:.0f} %",
                f"{100 * s['first_recall']:.0f}", f"{100 * s['later_recall']:.0f}",
                "{}/{}".format(*s["harvested"]), "{}/{}".format(*s["new"]),
                "{}/{}".format(*s["lowered"]), str(s["false"]), str(s["undetermined"]),
                str(s["revisions_not_done"])]

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join([name, *cells(s)]) + " |" for name, s in rows]
    table = "\n".join(lines)
    (out / "revisits.md").write_text(table + "\n", encoding="utf-8")
    with (out / "revisits.csv").open("w", encoding="utf-8") as stream:
        stream.write(",".join(h.replace(" ", "_").replace("/", "per") for h in header) + "\n")
        for name, s in rows:
            stream.write(",".join([name, *(c.replace(" %", "") for c in cells(s))]) + "\n")
    return table
