"""The report of a row worked by several robots (``hypograph row``, text and ``--json``).

Per plant: its status, outcome, viewpoints and the robot that finished it; then the totals, the
throughput, the world model's size, the decision latency over HTTP and the check of the writes.
That check compares what the robots reported of each task with what the world model holds of
it afterwards, counted by SPARQL (``select_row_tasks.rq``): exactly one finished task per plant,
and as many skill executions, hypothesis families and conclusions per task as its report gave.
A write lost (e.g. overwritten by a concurrent one) or made twice shows as a difference.
The keys are documented in ``docs/report.md``.
"""

from __future__ import annotations

import math
import statistics
from collections import Counter
from collections.abc import Sequence
from typing import Any

from reasoner.report import Report
from reasoner.vocabulary import plant_iri, plant_name
from sim.fleet import FleetResult

CHECKED = ("executions", "families", "conclusions")
"""What the writes check counts per task, in the report and in the world model."""


def percentile(values: Sequence[float], share: float) -> float:
    """The ``share`` percentile of ``values`` (nearest rank: a value that was measured).

    Example:
        >>> percentile([4.0, 1.0, 3.0, 2.0], 0.95), percentile([4.0, 1.0, 3.0, 2.0], 0.5)
        (4.0, 2.0)
    """
    ordered = sorted(values)
    return ordered[max(0, math.ceil(share * len(ordered)) - 1)]


def _latency(samples: Sequence[float]) -> dict[str, Any]:
    if not samples:
        return {"decisions": 0, "median_ms": None, "p95_ms": None}
    return {"decisions": len(samples),
            "median_ms": round(statistics.median(samples) * 1000, 3),
            "p95_ms": round(percentile(samples, 0.95) * 1000, 3)}


def _writes(result: FleetResult, by_task: dict[str, dict[str, Any]]) -> dict[str, Any]:
    finished = Counter(t.plant for t in result.tasks if t.finished)
    mismatches: list[dict[str, Any]] = []
    for t in result.tasks:
        summary = by_task.get(t.task.value)
        if summary is None:
            if t.finished:  # finished, but its robot never said so (e.g. killed right after)
                mismatches.append({"plant": plant_name(t.plant), "task": t.task.value,
                                   "what": "report", "report": None, "world_model": "finished"})
            continue
        held = {"executions": t.executions, "families": t.families, "conclusions": t.conclusions}
        mismatches += [{"plant": summary["plant"], "task": t.task.value, "what": what,
                        "report": summary[what], "world_model": held[what]}
                       for what in CHECKED if summary[what] != held[what]]
    plants = [p.name for p in result.row.plants]
    twice = [p for p in plants if finished[plant_iri(p)] > 1]
    never = [p for p in plants if finished[plant_iri(p)] == 0]
    lost = sum(1 for m in mismatches if m["world_model"] == "finished"
               or (isinstance(m["report"], int) and m["world_model"] < m["report"]))
    duplicated = len(twice) + sum(1 for m in mismatches if isinstance(m["report"], int)
                                  and m["world_model"] > m["report"])
    return {"tasks": len(result.tasks),
            "unfinished_tasks": sum(1 for t in result.tasks if not t.finished),
            "plants_worked_twice": twice, "plants_not_finished": never,
            "mismatches": mismatches, "lost": lost + len(never), "duplicated": duplicated}


def row_report(result: FleetResult) -> Report:
    """The row report of a fleet run, as one JSON-ready object."""
    finished = {t.task.value for t in result.tasks if t.finished}
    by_task = {s["task"]: s for s in result.plants}
    by_plant = {s["plant"]: s for s in result.plants if s["task"] in finished}
    plants = []
    for p in result.row.plants:
        s = by_plant.get(p.name, {})
        plants.append({"plant": p.name, "status": s.get("status"), "outcome": s.get("outcome"),
                       "viewpoints": s.get("viewpoints"), "robot": s.get("robot"),
                       "task": s.get("task"), "executions": s.get("executions"),
                       "families": s.get("families"), "conclusions": s.get("conclusions"),
                       "seconds": s.get("seconds")})
    outcomes = Counter(p["outcome"] for p in plants if p["outcome"] is not None)
    statuses = Counter(p["status"] for p in plants if p["status"] is not None)
    scored = sum(outcomes.values())
    samples = [x for s in result.plants for x in s["decision_seconds"]]
    worked = Counter(s["robot"] for s in result.plants if s["task"] in finished)
    return {
        "row": result.row.name, "episode": result.episode,
        "robots": result.robots, "endpoint": result.endpoint, "run": result.run.value,
        "plants": plants,
        "totals": {
            "plants": len(plants), "done": statuses["done"],
            "undetermined": statuses["undetermined"],
            "true": outcomes["true"], "false": outcomes["false"],
            "undetermined_outcome": outcomes["undetermined"],
            "true_percent": round(100 * outcomes["true"] / scored, 1) if scored else None,
            "viewpoints": sum(p["viewpoints"] or 0 for p in plants),
        },
        "throughput": {"seconds": round(result.seconds, 2),
                       "plants_per_minute": round(60 * len(plants) / result.seconds, 2)},
        "world_model": {"triples": result.triples, "graphs": result.graphs},
        "decision_latency": _latency(samples),
        "writes": _writes(result, by_task),
        "claims": {"lost": result.lost_claims, "released": result.released_claims,
                   "reclaimed": result.reclaims},
        "per_robot": [{"robot": i, "plants": worked[i], "exit": code}
                      for i, code in enumerate(result.exits, start=1)],
        "errors": result.errors,
    }


def format_row_report(report: Report) -> str:
    """The row report as a person reads it."""
    lines = [f"row {report['row']}, episode {report['episode']}: {report['robots']} robot(s) on "
             f"{report['endpoint']}", "",
             "plant          status        outcome       viewpoints  robot"]
    for p in report["plants"]:
        lines.append(f"  {p['plant']:<13s}{p['status'] or '-':<14s}{p['outcome'] or '-':<14s}"
                     f"{p['viewpoints'] if p['viewpoints'] is not None else '-':>10}  "
                     f"{p['robot'] if p['robot'] is not None else '-'}")
    t, th, wm = report["totals"], report["throughput"], report["world_model"]
    lat, w = report["decision_latency"], report["writes"]
    percent = "" if t["true_percent"] is None else f" ({t['true_percent']} % true)"
    lines += [
        "",
        f"totals: {t['plants']} plants, {t['done']} done, {t['undetermined']} undetermined; "
        f"outcomes {t['true']} true, {t['false']} false, {t['undetermined_outcome']} "
        f"undetermined{percent}; {t['viewpoints']} viewpoints",
        f"throughput: {th['plants_per_minute']} plants per minute ({th['seconds']} s)",
        f"world model: {wm['triples']} triples in {wm['graphs']} graphs",
        "decision latency over HTTP: " + (
            "no decisions" if not lat["decisions"] else
            f"median {lat['median_ms']} ms, p95 {lat['p95_ms']} ms ({lat['decisions']} decisions)"),
        f"writes: {w['tasks']} tasks ({w['unfinished_tasks']} unfinished), {w['lost']} lost, "
        f"{w['duplicated']} duplicated",
        f"claims: {report['claims']['lost']} lost to another robot, "
        f"{report['claims']['released']} released, {report['claims']['reclaimed']} reclaimed; "
        "per robot: " + ", ".join(
            f"robot {r['robot']} {r['plants']} plant(s)"
            + ("" if r["exit"] == 0 else f" (exit {r['exit']})") for r in report["per_robot"]),
    ]
    lines += [f"  mismatch: plant {m['plant']}, {m['what']}: report {m['report']}, world model "
              f"{m['world_model']}" for m in w["mismatches"]]
    lines += [f"error: {e}" for e in report["errors"]]
    return "\n".join(lines)
