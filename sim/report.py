"""The report of a simulated episode (DESIGN §7): read back from the world model, then scored.

:func:`build_report` gives the JSON object of ``hypograph run --json`` (plus extras: the state
after Skill A, the ground truth); :func:`format_report` the same as a person reads it. Scoring
against the ground truth happens here, after the task; the reasoning never sees the ground truth.
"""

from __future__ import annotations

from typing import Any

from reasoner.query_machine import TaskOutcome
from reasoner.world_model import WorldModel
from sim.episode import Episode
from sim.scoring import DetectionScore, local_name, outcome, score_detections

Report = dict[str, Any]
"""A report: the JSON object of DESIGN §7, with extra keys."""


def build_report(wm: WorldModel, result: TaskOutcome, plant: str, episode: Episode) -> Report:
    """The report of a finished task on ``plant``, read back from the world model, and scored
    against the ground truth of the simulated ``episode``."""
    task = result.task
    executions = wm.executions(task)
    labels = {s.iri: s.label.rsplit(" ", 1)[-1] for s in wm.skills()}
    detections = wm.detections(task)
    positions = {d.iri.value: [round(v, 4) for v in d.position] for d in detections}
    skills = []
    for e in executions:
        entry: dict[str, Any] = {"skill": labels.get(e.skill, e.skill.value),
                                 "viewpoints": e.reached, "planned_viewpoints": e.viewpoints,
                                 "events": list(e.events)}
        if e.target is not None:
            entry["truss"] = e.target.value
        if e.hypothesis is not None:
            entry["hypothesis"] = e.hypothesis.value
        skills.append(entry)
    records = {h.value: {d.value: t.value for d, t in r.associations.items()}
               for a in result.associations for h, r in zip(a.hypotheses, a.records, strict=True)}
    infos = wm.hypotheses(task)
    latest = max((h.family_sequence for h in infos), default=0)
    hypotheses: list[dict[str, Any]] = []
    open_hypotheses: list[dict[str, str]] = []
    for h in infos:
        if h.family_sequence == latest or h.state == "refuted":
            assoc = records.get(h.iri.value, {})
            hypotheses.append({"id": h.iri.value, "state": h.state, "associations": dict(assoc)})
            if h.state == "open" and assoc:
                open_hypotheses.append(dict(assoc))
    conclusion: dict[str, Any] | None = None
    concluded = wm.conclusion(task) if result.status == "done" else None
    if concluded is not None:
        hypothesis, anchors = concluded
        conclusion = {"hypothesis": hypothesis.value,
                      "trusses": {t.value: positions[d.value] for t, d in sorted(
                          anchors.items(), key=lambda kv: kv[0].value)}}
    report: Report = {
        "scenario": episode.scenario, "episode": episode.index,
        "seed": episode.seed, "plant": plant, "task": task.value,
        "status": result.status,
        "viewpoints": sum(e.reached for e in executions),
        "skills": skills,
        "detections": [{"id": d.iri.value, "position": positions[d.iri.value],
                        "tomatoes": d.tomatoes} for d in detections],
        "hypotheses": hypotheses,
        "conclusion": conclusion,
    }
    truth = episode.ground_truth()
    score = score_detections([d.position for d in detections], truth)
    concluded_assoc = records.get(str(conclusion["hypothesis"]), {}) if conclusion else None
    report["evaluation"] = {
        "precision": round(score.precision, 4), "recall": round(score.recall, 4),
        "outcome": outcome(result.status, concluded_assoc, open_hypotheses, positions, truth,
                           name_of=local_name),
        **_counts(score),
    }
    # the state after Skill A, from the same episode (issue: Table I's Skill A rows)
    first = executions[0].iri if executions else None
    scan_detections = [d.position for d in detections if d.execution == first]
    after_a = score_detections(scan_detections, truth)
    report["after_skill_a"] = {"viewpoints": executions[0].reached if executions else 0,
                               "precision": round(after_a.precision, 4),
                               "recall": round(after_a.recall, 4), **_counts(after_a)}
    report["ground_truth"] = [{"truss": name, "position": [round(v, 4) for v in xyz]}
                              for name, xyz in truth]
    return report


def _counts(score: DetectionScore) -> dict[str, int]:
    return {"correct_detections": score.correct_detections, "detections": score.detections,
            "detected_trusses": score.detected_trusses, "trusses": score.trusses}


def _short(iri: str) -> str:
    parts = iri.split("/")
    if "run" in parts:
        return "/".join(parts[parts.index("run") + 2:])
    return local_name(iri)


def format_report(report: Report) -> str:
    """The report as a person reads it."""
    lines = [f"scenario {report['scenario']}, episode {report['episode']} (seed {report['seed']}),"
             f" plant {report['plant']}", ""]
    lines.append(f"skills ({report['viewpoints']} viewpoints):")
    for i, s in enumerate(report["skills"], 1):
        target = ""
        if "truss" in s:
            target = f" looking for {local_name(s['truss'])} under {_short(s['hypothesis'])}"
        lines.append(f"  {i}. Skill {s['skill']}{target}: {s['viewpoints']}/{s['planned_viewpoints']}"
                     f" viewpoints, events: {', '.join(s['events']) or '-'}")
    lines += ["", "detections (robot frame, m):"]
    for d in report["detections"]:
        x, y, z = d["position"]
        lines.append(f"  {_short(d['id']):14s} x {x:6.3f}  y {y:6.3f}  z {z:6.3f}")
    if not report["detections"]:
        lines.append("  none")
    lines += ["", "hypotheses:"]
    for h in report["hypotheses"]:
        assoc = ", ".join(f"{_short(d)}→{local_name(t)}" for d, t in h["associations"].items())
        lines.append(f"  {_short(h['id']):22s} {h['state']:10s} {assoc or '(nothing associated)'}")
    lines.append("")
    if report["conclusion"]:
        trusses = ", ".join(f"{local_name(t)} at z {p[2]:.3f}"
                            for t, p in report["conclusion"]["trusses"].items())
        lines.append(f"conclusion: {_short(report['conclusion']['hypothesis'])}: {trusses}")
    else:
        lines.append(f"conclusion: none (status {report['status']})")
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
