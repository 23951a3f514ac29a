"""The report of a simulated episode: the task's report from the world model, then scored.

:func:`build_report` gives the JSON object of ``hypograph run --json`` (plus extras: the state
after Skill A, the ground truth); :func:`format_report` the same as a person reads it. Both read
the world model alone (the task's report, :mod:`reasoner.report`, and the ground truth the
simulator stored for the task), so ``hypograph report --store PATH`` rebuilds the report of a
stored episode exactly. Scoring against the ground truth happens here, after the task; the
reasoning never sees the ground truth.
"""

from __future__ import annotations

import argparse
import json
from functools import cache
from pathlib import Path

from pyoxigraph import Literal, NamedNode

from reasoner.errors import QueryError
from reasoner.output import write_whole
from reasoner.report import Report, find_task, format_body, task_report
from reasoner.report_page import check_page, page, stored_frames
from reasoner.store import Row
from reasoner.vocabulary import GROUND_TRUTH_GRAPH, local_name, plant_base
from reasoner.world_model import WorldModel, open_world_model
from sim.scoring import DetectionScore, outcome, score_detections
from skills.types import Vec3

_QUERIES = Path(__file__).resolve().parent / "queries"


@cache
def _query(name: str) -> str:
    return (_QUERIES / f"{name}.rq").read_text(encoding="utf-8")


def _text(row: Row, key: str) -> str:
    value = row[key]
    if not isinstance(value, Literal | NamedNode):
        raise QueryError(f"select_ground_truth.rq: ?{key} is not an IRI or a literal")
    return value.value


def stored_truth(wm: WorldModel, task: NamedNode, plant: str | None = None
                 ) -> tuple[tuple[str, int, int], list[tuple[str | None, Vec3]]] | None:
    """The episode ``task`` ran (scenario, index, seed) and its ground truth (model truss name or
    None, centre in the robot frame), as the simulator stored them; None for a task that did
    not run in the simulator. With ``plant`` (the task's), a truss of another plant (a
    neighbour in a row) is None, like an extra truss."""
    _, rows = wm.run_query(_query("select_ground_truth"), {"task": task},
                           default_graph=[GROUND_TRUTH_GRAPH])
    if not rows:
        return None
    first = rows[0]
    episode = (_text(first, "scenario"), int(_text(first, "episode")), int(_text(first, "seed")))
    truth: list[tuple[str | None, Vec3]] = []
    for r in rows:
        if "truth" not in r:
            continue
        truss = local_name(_text(r, "truss")) if "truss" in r else None
        if plant is not None and "truss" in r and not _text(r, "truss").startswith(
                plant_base(plant)):
            truss = None
        truth.append((truss, (float(_text(r, "x")), float(_text(r, "y")), float(_text(r, "z")))))
    return episode, truth


def build_report(wm: WorldModel, task: NamedNode) -> Report:
    """The report of a finished task, from the world model, and scored against the ground
    truth the simulator stored for it (no scenario, episode or evaluation if there is none)."""
    report = task_report(wm, task)
    stored = stored_truth(wm, task, report["plant"])
    if stored is None:
        return report
    (scenario, index, seed), truth = stored
    report = {"scenario": scenario, "episode": index, "seed": seed, **report}
    positions = {d["id"]: tuple(d["position"]) for d in report["detections"]}
    associations = {h["id"]: h["associations"] for h in report["hypotheses"]}
    open_hypotheses = [a for h in report["hypotheses"]
                       if h["state"] == "open" and (a := h["associations"])]
    conclusion = report["conclusion"]
    concluded = associations.get(conclusion["hypothesis"], {}) if conclusion else None
    score = score_detections(list(positions.values()), truth)
    report["evaluation"] = {
        "precision": round(score.precision, 4), "recall": round(score.recall, 4),
        "outcome": outcome(report["status"], concluded, open_hypotheses, positions, truth,
                           name_of=local_name),
        **_counts(score),
    }
    # the state after Skill A, from the same episode (Table I's Skill A rows)
    skills = report["skills"]
    first = skills[0]["execution"] if skills else None
    after_a = score_detections([tuple(d["position"]) for d in report["detections"]
                                if d["execution"] == first], truth)
    report["after_skill_a"] = {"viewpoints": skills[0]["viewpoints"] if skills else 0,
                               "precision": round(after_a.precision, 4),
                               "recall": round(after_a.recall, 4), **_counts(after_a)}
    report["ground_truth"] = [{"truss": name, "position": [round(v, 4) for v in xyz]}
                              for name, xyz in truth]
    return report


def cmd_report(args: argparse.Namespace) -> int:
    """``hypograph report``: the report of a stored task, rebuilt from the world model; with
    ``--html FILE`` also its page, showing the frames its run saved (``--save-images``)."""
    page_file = None if args.html is None else check_page(Path(args.html))
    with open_world_model(store=args.store, endpoint=args.endpoint) as wm:
        task = find_task(wm, args.task)
        report = build_report(wm, task)
        if page_file is not None:
            frames, missing = stored_frames(wm, task)
            write_whole(page_file, page(wm, task, report, frames, missing))
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0


def _counts(score: DetectionScore) -> dict[str, int]:
    return {"correct_detections": score.correct_detections, "detections": score.detections,
            "detected_trusses": score.detected_trusses, "trusses": score.trusses}


def format_report(report: Report) -> str:
    """The report as a person reads it."""
    if "scenario" in report:
        heading = (f"scenario {report['scenario']}, episode {report['episode']} "
                   f"(seed {report['seed']}), plant {report['plant']}")
    else:
        heading = f"task {report['task']}, plant {report['plant']}"
    lines = [heading, "", *format_body(report)]
    ev = report.get("evaluation")
    if ev:
        a = report["after_skill_a"]
        lines.append(f"score: outcome {ev['outcome']}, precision {ev['precision']:.2f}, recall "
                     f"{ev['recall']:.2f} (after Skill A alone: precision {a['precision']:.2f}, "
                     f"recall {a['recall']:.2f})")
        truth = ", ".join(f"{g['truss'] or 'extra'} z {g['position'][2]:.3f}"
                          for g in report["ground_truth"])
        lines.append(f"ground truth: {truth}")
    if "seconds" in report:
        s = report["seconds"]
        lines.append(f"time: {s['total']:.2f} s (skills {s['skills']:.2f} s, queries "
                     f"{s['queries'] * 1000:.1f} ms, rules {s['rules'] * 1000:.1f} ms, "
                     f"association {s['association'] * 1000:.1f} ms)")
    return "\n".join(lines)
