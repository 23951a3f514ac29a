"""The main job: one simulated episode of the task, and its report (DESIGN §7).

Glue only: a scenario is sampled into an episode, the pybullet rig is built, the world model gets
the prior plant model and the plant's pose, and the query machine runs the skills through the
executors defined here (which turn a :class:`~reasoner.query_machine.SkillRequest` into the
skills' own configurations). Scoring against the ground truth happens after the task, in
:func:`build_report`; the reasoning never sees the ground truth.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pyoxigraph import NamedNode

from reasoner.query_machine import QueryMachine, TaskOutcome
from reasoner.records import DetectionRecord, ExecutionRecord, ViewpointRecord
from reasoner.skill_request import SkillRequest, look_request, scan_request
from reasoner.world_model import WorldModel, open_world_model
from sim.camera import CameraModel
from sim.episode import Episode
from sim.rig import Rig, RigConfig
from sim.scenario import check_against_model, find_scenario, load_scenario
from sim.scenario_spec import Scenario
from sim.scoring import DetectionScore, local_name, outcome, score_detections
from skills.base import Skill
from skills.look_around import LookAroundConfig, LookAroundSkill
from skills.perception import TrussPerception
from skills.scan import ScanConfig, ScanSkill
from skills.types import MoveResult, RGBDImage, SkillResult, Vec3

DEFAULT_SCENARIO = "situation_2_1"

Report = dict[str, Any]


def _record(skill: NamedNode, result: SkillResult) -> ExecutionRecord:
    return ExecutionRecord(
        skill=skill,
        viewpoints=[ViewpointRecord(v.position, v.look_at, v.reached, v.reason)
                    for v in result.viewpoints],
        detections=[DetectionRecord(d.position, d.spread, d.n_tomatoes)
                    for d in result.detections],
        events=[str(e) for e in result.events],
    )


class _TimedRig:
    """The rig, with the time spent moving the arm and rendering counted apart."""

    def __init__(self, rig: Rig) -> None:
        self.rig = rig
        self.seconds = 0.0

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        start = time.perf_counter()
        try:
            return self.rig.move_camera(position, look_at)
        finally:
            self.seconds += time.perf_counter() - start

    def capture(self) -> RGBDImage:
        start = time.perf_counter()
        try:
            return self.rig.capture()
        finally:
            self.seconds += time.perf_counter() - start

    def fov(self) -> tuple[float, float]:
        return self.rig.fov()


class SimulatedSkills:
    """Skill executors that run Skills A and B on the pybullet rig.

    Args:
        rig: the simulated arm, camera and plant.
        keep_images: keep every captured image (for ``--save-images``).
    """

    def __init__(self, rig: Rig, *, keep_images: bool = False, tomato_slack: int = 2,
                 split_merged: bool = True) -> None:
        self.rig = rig
        self.tomato_slack = tomato_slack
        self.split_merged = split_merged
        self.timed = _TimedRig(rig)
        self.keep_images = keep_images
        self.images: list[tuple[str, RGBDImage]] = []
        self.results: list[SkillResult] = []
        self.seconds = 0.0

    def _run(self, skill: Skill[Any], config: Any, request: SkillRequest) -> ExecutionRecord:
        start = time.perf_counter()
        skill.configure(config)
        result = skill.execute(self.timed)
        self.seconds += time.perf_counter() - start
        self.results.append(result)
        n = len(self.results)
        self.images += [(f"{n:02d}_{result.skill}_{i:02d}", im) for i, im in enumerate(result.images)]
        record = _record(request.skill.iri, result)
        record.parameters = {"z_low": f"{request.z_low:.3f}", "z_high": f"{request.z_high:.3f}",
                             "stem_axis": f"{request.stem_axis[0]:.3f} {request.stem_axis[1]:.3f}"}
        if request.target is not None:
            record.parameters["target"] = " ".join(f"{v:.3f}" for v in request.target)
        return record

    def _perception(self, request: SkillRequest) -> TrussPerception:
        """Perception configured from the world model: a cluster clearly beyond the tomatoes a
        truss carries is split (the slack allows a tomato tracked twice)."""
        if request.tomatoes is None or not self.split_merged:
            return TrussPerception()
        low, high = request.tomatoes
        return TrussPerception(split_above=high + self.tomato_slack, typical=(low + high) / 2)

    def scan(self, request: SkillRequest) -> ExecutionRecord:
        """Skill A over the requested region of interest."""
        config = ScanConfig(stem_axis=request.stem_axis, z_low=request.z_low,
                            z_high=request.z_high, fov=self.rig.fov())
        skill = ScanSkill(self._perception(request), keep_images=self.keep_images)
        return self._run(skill, config, request)

    def look_around(self, request: SkillRequest) -> ExecutionRecord:
        """Skill B around the requested predicted truss position."""
        assert request.target is not None
        config = LookAroundConfig(stem_axis=request.stem_axis, target=request.target,
                                  z_low=request.z_low, z_high=request.z_high, fov=self.rig.fov())
        skill = LookAroundSkill(self._perception(request), keep_images=self.keep_images)
        return self._run(skill, config, request)

    def executors(self) -> dict[str, Callable[[SkillRequest], ExecutionRecord]]:
        """The executors, by the executor names of the skill descriptions."""
        return {"scan": self.scan, "look_around": self.look_around}


@dataclass
class EpisodeSetup:
    """A world model with the prior and the pose of the plant, and the sampled episode."""

    wm: WorldModel
    plant: str
    scenario: Scenario
    episode: Episode


def setup_episode(
    scenario_file: str | Path, episode: int = 0, seed: int | None = None, *,
    store: str | None = None, endpoint: str | None = None, plant: str | None = None,
) -> EpisodeSetup:
    """Load the scenario, sample the episode, and prepare the world model for it."""
    scenario = load_scenario(find_scenario(scenario_file))
    sampled = scenario.episode(episode, seed)
    wm = open_world_model(store=store, endpoint=endpoint)
    name = wm.load_plant(scenario.prior_path or scenario.prior, plant)
    check_against_model(scenario, [t.name for t in wm.trusses(name)])
    # the plant's pose enters as the robot's localisation would give it; the trusses never do
    wm.set_plant_pose(name, [*sampled.stem_position, 0.0])
    wm.write_ground_truth(name, sampled.ground_truth())
    return EpisodeSetup(wm, name, scenario, sampled)


def run_episode(
    scenario_file: str | Path = DEFAULT_SCENARIO, episode: int = 0, seed: int | None = None, *,
    store: str | None = None, endpoint: str | None = None, plant: str | None = None,
    gui: bool = False, width: int = 320, save_images: str | None = None,
    on_step: Callable[[str], None] | None = None, split_merged: bool = True,
) -> Report:
    """Run one episode and return its report (the JSON object of DESIGN §7, plus extras).

    ``split_merged=False`` runs the perception as configured at design time (the paper's),
    without splitting clusters that hold more tomatoes than the model's trusses carry.
    """
    start = time.perf_counter()
    setup = setup_episode(scenario_file, episode, seed, store=store, endpoint=endpoint,
                          plant=plant)
    camera = CameraModel(width=width, height=width * 3 // 4)
    with setup.wm as wm, Rig(setup.episode, RigConfig(camera=camera, gui=gui)) as rig:
        skills = SimulatedSkills(rig, keep_images=save_images is not None,
                                 split_merged=split_merged)
        task = wm.start_task(setup.plant, f"scenario {setup.scenario.name}, episode {episode}")
        machine = QueryMachine(wm, setup.plant, skills.executors(), on_step=on_step)
        result = machine.run(task)
        report = build_report(wm, setup, result)
        report["seconds"] = {
            "total": round(time.perf_counter() - start, 3),
            "skills": round(skills.seconds, 3),
            "simulation": round(skills.timed.seconds, 3),
            "perception": round(skills.seconds - skills.timed.seconds, 3),
            "queries": round(result.timing.queries, 4),
            "rules": round(result.timing.rules, 4),
            "association": round(result.timing.association, 4),
        }
        if save_images:
            report["images"] = _save_images(Path(save_images), skills.images)
    return report


def _save_images(folder: Path, images: list[tuple[str, RGBDImage]]) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, image in images:
        path = folder / f"{name}_rgb.png"
        plt.imsave(path, image.rgb)
        plt.imsave(folder / f"{name}_depth.png", image.depth, cmap="viridis")
        written.append(str(path))
    return written


def build_report(wm: WorldModel, setup: EpisodeSetup, result: TaskOutcome) -> Report:
    """The report of a finished task, read back from the world model, scored (simulation)."""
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
        "scenario": setup.scenario.name, "episode": setup.episode.index,
        "seed": setup.episode.seed, "plant": setup.plant, "task": task.value,
        "status": result.status,
        "viewpoints": sum(e.reached for e in executions),
        "skills": skills,
        "detections": [{"id": d.iri.value, "position": positions[d.iri.value],
                        "tomatoes": d.tomatoes} for d in detections],
        "hypotheses": hypotheses,
        "conclusion": conclusion,
    }
    truth = setup.episode.ground_truth()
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


# --- readable output -------------------------------------------------------------------------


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


def cmd_run(args: argparse.Namespace) -> int:
    """``hypograph run``."""
    report = run_episode(
        args.scenario or DEFAULT_SCENARIO, args.episode, args.seed, store=args.store,
        endpoint=args.endpoint, plant=args.plant, gui=args.gui, width=args.width,
        save_images=args.save_images,
        on_step=None if args.json else (lambda line: print(f"… {line}", file=sys.stderr)),
    )
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0


def cmd_sim(args: argparse.Namespace) -> int:
    """``hypograph sim``: one skill alone on one episode, detections beside the ground truth."""
    setup = setup_episode(args.scenario, args.episode, args.seed)
    camera = CameraModel(width=args.width, height=args.width * 3 // 4)
    with setup.wm as wm, Rig(setup.episode, RigConfig(camera=camera, gui=args.gui)) as rig:
        skills = SimulatedSkills(rig, keep_images=args.save_images is not None)
        by_capability = {s.capability: s for s in wm.skills()}
        if args.skill == "A":
            request = scan_request(wm, setup.plant, by_capability["RegionScan"])
            skills.scan(request)
        else:
            names = {t.name: t for t in wm.trusses(setup.plant)}
            truss = names.get(args.truss or next(iter(names)))
            if truss is None:
                from reasoner.errors import InputError

                raise InputError(f"unknown model truss {args.truss!r} (model: {', '.join(names)})")
            request = look_request(wm, setup.plant, by_capability["TargetedLook"], truss.iri,
                                   (truss.z_min, truss.z_max))
            skills.look_around(request)
        result = skills.results[-1]
        truth = setup.episode.ground_truth()
        score = score_detections([d.position for d in result.detections], truth)
        out: Report = {
            "scenario": setup.scenario.name, "episode": setup.episode.index,
            "seed": setup.episode.seed, "skill": args.skill,
            "viewpoints": [{"position": list(v.position), "reached": v.reached, "reason": v.reason}
                           for v in result.viewpoints],
            "events": list(result.events),
            "detections": [{"position": [round(c, 4) for c in d.position],
                            "spread": round(d.spread, 4), "tomatoes": d.n_tomatoes}
                           for d in result.detections],
            "ground_truth": [{"truss": n, "position": [round(c, 4) for c in p]} for n, p in truth],
            "evaluation": {"precision": round(score.precision, 4), "recall": round(score.recall, 4)},
        }
        if args.save_images:
            out["images"] = _save_images(Path(args.save_images), skills.images)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(_format_sim(out))
    return 0


def _format_sim(out: Mapping[str, Any]) -> str:
    reached = sum(v["reached"] for v in out["viewpoints"])
    lines = [f"scenario {out['scenario']}, episode {out['episode']}: Skill {out['skill']}, "
             f"{reached}/{len(out['viewpoints'])} viewpoints reached, events "
             f"{', '.join(out['events'])}", "", "detections (robot frame, m)      ground truth"]
    dets = [d["position"] for d in out["detections"]]
    truth = out["ground_truth"]
    for i in range(max(len(dets), len(truth))):
        left = "x {:6.3f} y {:6.3f} z {:6.3f}".format(*dets[i]) if i < len(dets) else ""
        right = ""
        if i < len(truth):
            right = "{:8s} x {:6.3f} y {:6.3f} z {:6.3f}".format(
                truth[i]["truss"] or "extra", *truth[i]["position"])
        lines.append(f"  {left:30s}  {right}")
    ev = out["evaluation"]
    lines.append(f"\nprecision {ev['precision']:.2f}, recall {ev['recall']:.2f}")
    if "images" in out:
        lines.append(f"images: {len(out['images'])} saved")
    return "\n".join(lines)
