"""Calibration of the simulator against the paper's Skill A results.

Runs Skill A alone on every episode of the shipped situations, scores all its truss detections
against the ground truth with :mod:`sim.scoring`, and prints precision and recall per situation
next to the paper's Skill A row, with the viewpoint count and the time per viewpoint. The
simulator is fair only if it is not easier than the real rig: each number should land within
about 10 points of the paper's.

Usage::

    python -m sim.calibration --episodes 10
    python -m sim.calibration --situations 2.1 2.3 --episodes 20 --json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass

from reasoner.rig_skills import RigSkills
from reasoner.skill_request import scan_request
from reasoner.world_model import WorldModel
from sim.paper import paper_rows
from sim.rig import Rig, RigConfig
from sim.scenario import find_scenario, load_scenario
from sim.scenario_spec import Scenario
from sim.scoring import score_detections


@dataclass
class SituationResult:
    """Skill A's aggregated score over the episodes of one situation.

    The times are means: per reached viewpoint (the whole skill), per move of the arm, per
    capture, and per image for perception (detection, tracking and clustering).
    """

    situation: str
    episodes: int
    precision: float
    recall: float
    detections: int
    viewpoints: float
    unreachable: int
    ms_per_viewpoint: float
    ms_move: float
    ms_capture: float
    ms_detect: float
    paper: tuple[float, float] | None = None


def paper_skill_a() -> dict[str, tuple[float, float]]:
    """The paper's Table I, Skill A row: (precision, recall) in percent per situation."""
    return {name: (row["precision_a"], row["recall_a"]) for name, row in paper_rows().items()}


def calibrate(scenario: Scenario, episodes: int, rig: Rig) -> SituationResult:
    """Run Skill A on the first ``episodes`` episodes of ``scenario`` and score it.

    Skill A is configured as the query machine configures it (its region of interest from the
    plant model, through the world model) and runs with the design-time perception.
    """
    skills = RigSkills(rig, split_merged=False)
    correct = detections = found = trusses = unreachable = 0
    viewpoints: list[int] = []
    with WorldModel() as wm:
        plant = wm.load_plant(scenario.prior_path or scenario.prior)
        scan = next(s for s in wm.skills() if s.capability == "RegionScan")
        for index in range(min(episodes, scenario.episodes)):
            episode = scenario.episode(index)
            rig.load(episode)
            wm.set_plant_pose(plant, [*episode.stem_position, 0.0])
            skills.scan(scan_request(wm, plant, scan))
            result = skills.results[-1]
            score = score_detections([d.position for d in result.detections],
                                     episode.ground_truth())
            correct += score.correct_detections
            detections += score.detections
            found += score.detected_trusses
            trusses += score.trusses
            viewpoints.append(result.reached_viewpoints)
            unreachable += result.events.count("unreachable_viewpoint")
    reached = max(1, sum(viewpoints))
    timed = skills.timed
    images = len(timed.captures)
    return SituationResult(
        situation=scenario.name,
        episodes=len(viewpoints),
        precision=100.0 * correct / detections if detections else 100.0,
        recall=100.0 * found / trusses if trusses else 100.0,
        detections=detections,
        viewpoints=statistics.fmean(viewpoints) if viewpoints else 0.0,
        unreachable=unreachable,
        ms_per_viewpoint=1000.0 * skills.seconds / reached,
        ms_move=1000.0 * statistics.fmean(timed.moves) if timed.moves else 0.0,
        ms_capture=1000.0 * statistics.fmean(timed.captures) if images else 0.0,
        ms_detect=1000.0 * (skills.seconds - timed.seconds) / images if images else 0.0,
        paper=paper_skill_a().get(scenario.name),
    )


def format_table(results: Sequence[SituationResult]) -> str:
    """A plain-text table of the results beside the paper's Skill A row."""
    lines = ["situation  episodes  precision (paper)  recall (paper)  viewpoints  unreachable"
             "  ms/viewpoint (move capture detect)"]
    for r in results:
        paper_p, paper_r = (f"{v:g}" for v in r.paper) if r.paper else ("-", "-")
        lines.append(
            f"{r.situation:>9}  {r.episodes:>8}  {r.precision:>9.0f} {paper_p:>7}"
            f"  {r.recall:>6.0f} {paper_r:>7}  {r.viewpoints:>10.1f}  {r.unreachable:>11}"
            f"  {r.ms_per_viewpoint:>12.0f} ({r.ms_move:.0f} {r.ms_capture:.0f}"
            f" {r.ms_detect:.0f})")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: run the calibration and print the table (or JSON)."""
    parser = argparse.ArgumentParser(prog="python -m sim.calibration", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=10, help="episodes per situation")
    parser.add_argument("--situations", nargs="*", default=list(paper_skill_a()),
                        help="scenario names or files (default: 1 to 3.3)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)
    results = []
    with Rig(config=RigConfig()) as rig:
        for name in args.situations:
            results.append(calibrate(load_scenario(find_scenario(name)), args.episodes, rig))
            if not args.json:
                print(format_table(results[-1:]).splitlines()[-1] if len(results) > 1
                      else format_table(results), flush=True)
    if args.json:
        print(json.dumps([asdict(r) for r in results], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
