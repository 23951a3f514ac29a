"""The report of a task, read from the world model alone.

What ``hypograph run`` prints after an episode, and ``hypograph report`` prints for any task of a
store afterwards: the skills run and their viewpoints, the detections, the hypotheses with their
associations and states, and the conclusion. Nothing here comes from memory, so the report of a
task is the same whether it is printed by the run that did it or rebuilt later from the store
(the simulator adds its score on top: :mod:`sim.report`).

Example:
    >>> from reasoner.world_model import WorldModel
    >>> wm = WorldModel()
    >>> task = wm.start_task(wm.load_plant("three_truss"), "nothing done yet")
    >>> report = task_report(wm, task)
    >>> report["status"], report["viewpoints"], report["conclusion"]
    ('running', 0, None)
"""

from __future__ import annotations

from typing import Any

from pyoxigraph import NamedNode

from reasoner.errors import InputError
from reasoner.planning import cost_seconds, travel
from reasoner.vocabulary import RUN_BASE, local_name
from reasoner.world_model import WorldModel

Report = dict[str, Any]
"""A report: the JSON object of ``hypograph run --json`` (extra keys are allowed)."""


def find_task(wm: WorldModel, task: str | None = None) -> NamedNode:
    """The task ``task`` (an IRI), or the newest task of the store if None.

    Raises:
        InputError: if the store has no such task (or no task at all).
    """
    if task is not None:
        if not wm.tasks(NamedNode(task)):
            raise InputError(f"no task {task} in the world model")
        return NamedNode(task)
    tasks = wm.tasks()
    if not tasks:
        raise InputError("the world model holds no task: run one first (hypograph run --store …)")
    return tasks[-1].iri


def task_report(wm: WorldModel, task: NamedNode) -> Report:
    """The report of ``task`` from the world model: what ran, what was seen, what was concluded.

    ``hypotheses`` are those of the newest family plus every hypothesis refuted on the way
    (earlier families that new detections superseded stay in the store, state ``superseded``);
    ``detections`` leave out re-observations of an earlier detection. A task whose run
    stopped before it finished has status ``abandoned`` and an ``abandoned`` entry: when, by
    which agent, why, and ``by_task``, the task whose start found it unfinished. ``planner`` is
    how the task chose its tests; ``camera_travel`` (m) the length of the camera's path between
    the viewpoints it reached, and ``cost`` (s) that travel at the camera's speed plus a time per
    viewpoint (:mod:`reasoner.planning`).
    """
    (info,) = wm.tasks(task)
    executions = wm.executions(task)
    labels = {s.iri: s.label.rsplit(" ", 1)[-1] for s in wm.skills()}
    detections = wm.detections(task)
    positions = {d.iri.value: [round(v, 4) for v in d.position] for d in detections}
    skills = []
    for e in executions:
        entry: dict[str, Any] = {"skill": labels.get(e.skill, e.skill.value),
                                 "viewpoints": e.reached, "planned_viewpoints": e.viewpoints,
                                 "events": list(e.events), "execution": e.iri.value}
        if e.target is not None:
            entry["truss"] = e.target.value
        if e.hypothesis is not None:
            entry["hypothesis"] = e.hypothesis.value
        skills.append(entry)
    hypotheses = wm.hypotheses(task)
    latest = max((h.family_sequence for h in hypotheses), default=0)
    shown = [{"id": h.iri.value, "state": h.state,
              "associations": {d.value: t.value for d, t in wm.associations(h.iri).items()}}
             for h in hypotheses if h.family_sequence == latest or h.state == "refuted"]
    conclusion: dict[str, Any] | None = None
    concluded = wm.conclusion(task)
    if concluded is not None:
        hypothesis, anchors = concluded
        conclusion = {"hypothesis": hypothesis.value,
                      "trusses": {t.value: positions[d.value] for t, d in sorted(
                          anchors.items(), key=lambda kv: kv[0].value)}}
    status = "done" if concluded is not None else info.status
    extra: Report = {}
    if status == "abandoned":
        abandoned = wm.abandonment(task)
        if abandoned is not None:
            extra["abandoned"] = {"at": abandoned.at, "by": abandoned.by.value,
                                  "reason": abandoned.reason,
                                  "by_task": None if abandoned.ender is None
                                  else abandoned.ender.value}
    revised = wm.task_revision(task)
    if revised is not None:  # a revisited plant: what the conclusion changed in its instance graph
        extra["revision"] = {"revision": revised[0].value, "number": revised[1],
                             "changes": revised[2]}
    viewpoints = sum(e.reached for e in executions)
    metres = travel(wm.camera_path(task))
    return {
        "plant": info.plant, "task": task.value, "label": info.label,
        "status": status, **extra,
        "planner": info.planner or None,
        "viewpoints": viewpoints,
        "camera_travel": round(metres, 3),
        "cost": round(cost_seconds(metres, viewpoints), 2),
        "skills": skills,
        "detections": [{"id": d.iri.value, "position": positions[d.iri.value],
                        "tomatoes": d.tomatoes, "execution": d.execution.value}
                       for d in detections],
        "hypotheses": shown,
        "conclusion": conclusion,
    }


def short(iri: str) -> str:
    """An IRI of a task's node without the task (``family/2/hypothesis/1``), else its local name."""
    if iri.startswith(RUN_BASE):
        return iri[len(RUN_BASE):].partition("/")[2] or local_name(iri)
    return local_name(iri)


def format_body(report: Report) -> list[str]:
    """The lines of a report after its heading: skills, detections, hypotheses, conclusion."""
    travelled = (f", camera travel {report['camera_travel']:.2f} m, cost {report['cost']:.1f} s"
                 if "camera_travel" in report else "")
    planner = f", planner {report['planner']}" if report.get("planner") else ""
    lines = [f"skills ({report['viewpoints']} viewpoints{travelled}{planner}):"]
    for i, s in enumerate(report["skills"], 1):
        target = ""
        if "truss" in s:
            target = f" looking for {local_name(s['truss'])} under {short(s['hypothesis'])}"
        lines.append(f"  {i}. Skill {s['skill']}{target}: {s['viewpoints']}/{s['planned_viewpoints']}"
                     f" viewpoints, events: {', '.join(s['events']) or '-'}")
    lines += ["", "detections (robot frame, m):"]
    for d in report["detections"]:
        x, y, z = d["position"]
        lines.append(f"  {short(d['id']):14s} x {x:6.3f}  y {y:6.3f}  z {z:6.3f}")
    if not report["detections"]:
        lines.append("  none")
    lines += ["", "hypotheses:"]
    for h in report["hypotheses"]:
        assoc = ", ".join(f"{short(d)}→{local_name(t)}" for d, t in h["associations"].items())
        lines.append(f"  {short(h['id']):22s} {h['state']:10s} {assoc or '(nothing associated)'}")
    if not report["hypotheses"]:
        lines.append("  none")
    lines.append("")
    if report["conclusion"]:
        trusses = ", ".join(f"{local_name(t)} at z {p[2]:.3f}"
                            for t, p in report["conclusion"]["trusses"].items())
        lines.append(f"conclusion: {short(report['conclusion']['hypothesis'])}: {trusses}")
    else:
        lines.append(f"conclusion: none (status {report['status']})")
    if "revision" in report:
        r = report["revision"]
        words = {"Harvest": "harvested", "NewTruss": "new", "NoNewTruss": "no new truss at",
                 "Lowering": "lowered"}
        said = [f"{words.get(c['change'], c['change'])} "
                + (local_name(c["truss"]) if "truss" in c else f"{c['offset']:.3f} m")
                for c in r["changes"]]
        lines.append(f"changes (instance revision {r['number']}): {'; '.join(said) or 'none'}")
    if "abandoned" in report:
        a = report["abandoned"]
        start = f", when task {a['by_task']} started" if a["by_task"] else ""
        lines.append(f"abandoned: {a['reason'] or 'its run stopped before it finished'}; "
                     f"recorded at {a['at']} by {a['by']}{start}")
    return lines


def format_report(report: Report) -> str:
    """The report as a person reads it."""
    heading = f"task {report['task']}, plant {report['plant']}"
    if report.get("label"):
        heading += f" ({report['label']})"
    return "\n".join([heading, "", *format_body(report)])
