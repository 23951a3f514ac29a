"""The main job on the simulator: one episode of the task (``hypograph run``), or one skill
alone (``hypograph sim``).

Glue only: a scenario is sampled into an episode, the pybullet rig is built, the world model gets
the prior plant model, the plant's pose (as the robot's localisation would give it) and, in its
own graph, the ground truth; then the query machine runs the skills through the rig's executors
(:class:`reasoner.rig_skills.RigSkills`). The report is built and scored in :mod:`sim.report`.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pyoxigraph import NamedNode, Quad

from reasoner.errors import HypographError, InputError
from reasoner.planning import DEFAULT_PLANNER
from reasoner.query_machine import QueryMachine, TaskOutcome
from reasoner.report import Report
from reasoner.report_page import check_page
from reasoner.rig_skills import RigSkills
from reasoner.skill_request import look_request, scan_request
from reasoner.world_model import WorldModel, open_world_model
from sim.camera import CameraModel
from sim.episode import Episode
from sim.episode_pictures import episode_frames, save_episode_frames, skill_frames, write_page
from sim.ground_truth import ground_truth_quads
from sim.images import save_frames
from sim.report import build_report, format_report
from sim.rig import Rig, RigConfig
from sim.scenario import check_against_model, find_scenario, load_scenario
from sim.scenario_spec import Scenario
from sim.scoring import score_detections
from sim.worker import episode_rig

DEFAULT_SCENARIO = "situation_2_1"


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
    if episode < 0:
        raise InputError(f"episode {episode}: an episode is numbered from 0")
    if seed is not None and seed < 0:
        raise InputError(f"seed {seed}: a seed is a non-negative integer")
    scenario = load_scenario(find_scenario(scenario_file))
    sampled = scenario.episode(episode, seed)
    wm = open_world_model(store=store, endpoint=endpoint)
    name = wm.load_plant(scenario.prior_path or scenario.prior, plant)
    check_against_model(scenario, [t.name for t in wm.trusses(name)])
    # the plant's pose enters as the robot's localisation would give it; the trusses never do
    wm.set_plant_pose(name, [*sampled.stem_position, 0.0])
    return EpisodeSetup(wm, name, scenario, sampled)


def run_episode(
    scenario_file: str | Path = DEFAULT_SCENARIO, episode: int = 0, seed: int | None = None, *,
    store: str | None = None, endpoint: str | None = None, plant: str | None = None,
    gui: bool = False, width: int = 320, save_images: str | None = None,
    on_step: Callable[[str], None] | None = None, split_merged: bool = True,
    max_hypotheses: int | None = None, solve_timeout: float | None = None,
    owner: NamedNode | None = None, planner: str = DEFAULT_PLANNER,
    html: str | Path | None = None,
) -> Report:
    """Run one episode and return its report (the JSON object of ``run --json``, plus extras).

    ``planner`` chooses the tests: ``paper`` (Algorithm 2) or ``infogain``
    (``rules/test_selection.lp``); see :class:`reasoner.query_machine.QueryMachine`.

    ``split_merged=False`` runs the perception as configured at design time (the paper's),
    without splitting clusters that hold more tomatoes than the model's trusses carry.
    ``owner`` is the agent the task is run by (the user on this host by default). A run that
    fails after its task started records the task as abandoned, with the error.
    ``save_images`` saves every camera frame (:mod:`sim.images`) and records the files in the
    world model; ``html`` writes the episode's report page there.

    The report's ``seconds`` split the wall time: ``setup`` (scenario, world model, plant
    model), ``rig`` (building the rig, or reloading a worker's: :mod:`sim.worker`), then the
    skills (``simulation``: ``moves`` of the arm and ``images`` rendered; ``perception``) and
    the reasoning (``queries``, ``rules``, ``association``).
    """
    start = time.perf_counter()
    camera = CameraModel(width=width, height=width * 3 // 4)
    images = None if save_images is None else image_folder(save_images)
    page = None if html is None else check_page(Path(html))
    setup = setup_episode(scenario_file, episode, seed, store=store, endpoint=endpoint,
                          plant=plant)
    prepared = time.perf_counter()
    with setup.wm as wm, episode_rig(setup.episode, camera, gui=gui) as rig:
        built = time.perf_counter()
        skills = RigSkills(rig, keep_images=images is not None or page is not None,
                           split_merged=split_merged)
        task = wm.start_task(setup.plant, f"scenario {setup.scenario.name}, episode {episode}",
                             owner=owner, planner=planner)
        sampled = setup.episode
        truth = ground_truth_quads(task, setup.plant, (sampled.scenario, sampled.index,
                                                       sampled.seed), sampled.ground_truth())
        report, result = run_task(wm, task, setup.plant, skills, truth, owner=owner,
                                  on_step=on_step, planner=planner,
                                  max_hypotheses=max_hypotheses, solve_timeout=solve_timeout)
        report["seconds"] = {
            "total": round(time.perf_counter() - start, 3),
            "skills": round(skills.seconds, 3),
            "simulation": round(skills.timed.seconds, 3),
            "moves": round(sum(skills.timed.moves), 3),
            "images": round(sum(skills.timed.captures), 3),
            "perception": round(skills.seconds - skills.timed.seconds, 3),
            "queries": round(result.timing.queries, 4),
            "rules": round(result.timing.rules, 4),
            "association": round(result.timing.association, 4),
            "setup": round(prepared - start, 3),
            "rig": round(built - prepared, 3),
        }
        if images is not None or page is not None:
            frames = episode_frames(wm, task, skills.results)
            if images is not None:
                report["images"] = save_episode_frames(wm, images, frames)
            if page is not None:
                write_page(wm, task, report, frames, page)
    return report


def run_task(
    wm: WorldModel, task: NamedNode, plant: str, skills: RigSkills, truth: list[Quad], *,
    owner: NamedNode | None = None, on_step: Callable[[str], None] | None = None,
    planner: str = DEFAULT_PLANNER, max_hypotheses: int | None = None,
    solve_timeout: float | None = None, first: Callable[[], object] | None = None,
) -> tuple[Report, TaskOutcome]:
    """Run the started ``task`` on ``plant`` with the rig's skills, to its end; return its report
    and how it ended.

    The ground truth (``truth``) goes first, in its own graph, so the stored task can be scored
    afterwards; then ``first`` (e.g. taking in a neighbour's evidence), the query machine and the
    report. A run that fails on the way leaves the task abandoned with the error (re-raised).
    """
    try:
        wm.insert(truth)
        if first is not None:
            first()
        machine = QueryMachine(wm, plant, skills.executors(), on_step=on_step,
                               max_hypotheses=max_hypotheses, solve_timeout=solve_timeout,
                               planner=planner, look_options=skills.look_options)
        result = machine.run(task)
        return build_report(wm, task), result
    except BaseException as error:
        abandon_stopped(wm, task, error, owner)
        raise


def abandon_stopped(wm: WorldModel, task: NamedNode, error: BaseException,
             owner: NamedNode | None) -> None:
    """Record ``task`` as abandoned because ``error`` stopped its run (if the store lets us)."""
    reason = "interrupted" if isinstance(error, KeyboardInterrupt) \
        else f"{type(error).__name__}: {error}"
    # if the store itself failed, the owner's next start abandons the task
    with contextlib.suppress(HypographError):
        wm.abandon(task, f"its run stopped: {reason}", owner=owner)


def image_folder(path: str | Path) -> Path:
    """The folder to save camera frames in, created now, so a bad path fails before the run.

    Raises:
        InputError: if the folder cannot be created or written to, or already holds the frames
            of an earlier run (their lists would no longer match the images).
    """
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"cannot save images to {folder}: {error.strerror or error}") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"cannot save images to {folder}: the folder is not writable")
    if (folder / "rgb.txt").exists():
        raise InputError(f"cannot save images to {folder}: it holds the frames of an earlier "
                         "run (rgb.txt); give an empty or new folder")
    return folder


def cmd_run(args: argparse.Namespace) -> int:
    """``hypograph run``."""
    report = run_episode(
        args.scenario or DEFAULT_SCENARIO, args.episode, args.seed, store=args.store,
        endpoint=args.endpoint, plant=args.plant, gui=args.gui, width=args.width,
        save_images=args.save_images,
        max_hypotheses=args.max_hypotheses, solve_timeout=args.solve_timeout,
        on_step=None if args.json else (lambda line: print(f"… {line}", file=sys.stderr)),
        owner=NamedNode(args.agent) if args.agent else None, planner=args.planner,
        html=args.html,
    )
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0


def cmd_sim(args: argparse.Namespace) -> int:
    """``hypograph sim``: one skill alone on one episode, detections beside the ground truth."""
    camera = CameraModel(width=args.width, height=args.width * 3 // 4)
    images = None if args.save_images is None else image_folder(args.save_images)
    setup = setup_episode(args.scenario, args.episode, args.seed)
    with setup.wm as wm, Rig(setup.episode, RigConfig(camera=camera, gui=args.gui)) as rig:
        skills = RigSkills(rig, keep_images=images is not None)
        by_capability = {s.capability: s for s in wm.skills()}
        if args.skill == "A":
            request = scan_request(wm, setup.plant, by_capability["RegionScan"])
            skills.scan(request)
        else:
            names = {t.name: t for t in wm.trusses(setup.plant)}
            truss = names.get(args.truss or next(iter(names)))
            if truss is None:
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
        if images is not None:
            out["images"] = [str(f) for f in save_frames(images, skill_frames(result))]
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
