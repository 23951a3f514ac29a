"""Calibration of the simulator against the paper's Skill A results (DESIGN §8).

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
import functools
import json
import statistics
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

from sim.episode import Episode
from sim.rig import Rig, RigConfig
from sim.scenario import find_scenario, load_scenario
from sim.scenario_spec import Scenario
from sim.scoring import score_detections
from skills.perception import TrussPerception
from skills.scan import ScanConfig, ScanSkill
from skills.types import MoveResult, RGBDImage, Vec3

PAPER_SKILL_A = {
    "1": (97, 97), "2.1": (98, 67), "2.2": (100, 67), "2.3": (91, 33),
    "3.1": (90, 88), "3.2": (90, 86), "3.3": (98, 75),
}
"""The paper's Table I, Skill A row: (precision, recall) in percent per situation."""


@dataclass
class SituationResult:
    """Skill A's aggregated score over the episodes of one situation."""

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
    paper: tuple[int, int] | None = None


@dataclass
class _Timer:
    move: list[float] = field(default_factory=list)
    capture: list[float] = field(default_factory=list)
    detect: list[float] = field(default_factory=list)


class _TimedRig:
    """Duck-typed wrapper that times the rig's calls."""

    def __init__(self, rig: Rig, timer: _Timer) -> None:
        self.rig = rig
        self.timer = timer

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        start = time.perf_counter()
        result = self.rig.move_camera(position, look_at)
        self.timer.move.append(time.perf_counter() - start)
        return result

    def capture(self) -> RGBDImage:
        start = time.perf_counter()
        image = self.rig.capture()
        self.timer.capture.append(time.perf_counter() - start)
        return image

    def fov(self) -> tuple[float, float]:
        return self.rig.fov()


class _TimedPerception(TrussPerception):
    timer: _Timer | None = None

    def add_image(self, image: RGBDImage) -> None:
        start = time.perf_counter()
        super().add_image(image)
        if self.timer is not None:
            self.timer.detect.append(time.perf_counter() - start)


def scan_config(prior: str, episode: Episode, fov: tuple[float, float]) -> ScanConfig:
    """Skill A's configuration from the plant model, as the query machine would build it.

    The region of interest runs from the lowest predicted truss to the highest predicted
    leaf-removal level (plant-frame heights, shifted by the stem base z = 0 to the robot frame).
    """
    z_low, z_high = _model_roi(prior)
    return ScanConfig(stem_axis=episode.stem_position, z_low=z_low, z_high=z_high, fov=fov)


@functools.cache
def _model_roi(prior: str) -> tuple[float, float]:
    from reasoner.world_model import WorldModel

    with WorldModel() as wm:
        plant = wm.load_plant(prior)
        return min(t.z_min for t in wm.trusses(plant)), wm.leaf_deck(plant).z_max


def calibrate(scenario: Scenario, episodes: int, rig: Rig) -> SituationResult:
    """Run Skill A on the first ``episodes`` episodes of ``scenario`` and score it."""
    timer = _Timer()
    perception = _TimedPerception()
    perception.timer = timer
    skill = ScanSkill(perception)
    timed = _TimedRig(rig, timer)
    correct = detections = found = trusses = unreachable = 0
    viewpoints: list[int] = []
    total = 0.0
    for index in range(min(episodes, scenario.episodes)):
        episode = scenario.episode(index)
        rig.load(episode)
        skill.configure(scan_config(scenario.prior, episode, rig.fov()))
        start = time.perf_counter()
        result = skill.execute(timed)
        total += time.perf_counter() - start
        score = score_detections([d.position for d in result.detections], episode.ground_truth())
        correct += score.correct_detections
        detections += score.detections
        found += score.detected_trusses
        trusses += score.trusses
        viewpoints.append(result.reached_viewpoints)
        unreachable += result.events.count("unreachable_viewpoint")
    reached = max(1, sum(viewpoints))
    return SituationResult(
        situation=scenario.name,
        episodes=len(viewpoints),
        precision=100.0 * correct / detections if detections else 100.0,
        recall=100.0 * found / trusses if trusses else 100.0,
        detections=detections,
        viewpoints=statistics.fmean(viewpoints) if viewpoints else 0.0,
        unreachable=unreachable,
        ms_per_viewpoint=1000.0 * total / reached,
        ms_move=1000.0 * statistics.fmean(timer.move) if timer.move else 0.0,
        ms_capture=1000.0 * statistics.fmean(timer.capture) if timer.capture else 0.0,
        ms_detect=1000.0 * statistics.fmean(timer.detect) if timer.detect else 0.0,
        paper=PAPER_SKILL_A.get(scenario.name),
    )


def format_table(results: Sequence[SituationResult]) -> str:
    """A plain-text table of the results beside the paper's Skill A row."""
    lines = ["situation  episodes  precision (paper)  recall (paper)  viewpoints  unreachable"
             "  ms/viewpoint (move capture detect)"]
    for r in results:
        paper_p, paper_r = r.paper if r.paper else ("-", "-")
        lines.append(
            f"{r.situation:>9}  {r.episodes:>8}  {r.precision:>9.0f} {paper_p!s:>7}"
            f"  {r.recall:>6.0f} {paper_r!s:>7}  {r.viewpoints:>10.1f}  {r.unreachable:>11}"
            f"  {r.ms_per_viewpoint:>12.0f} ({r.ms_move:.0f} {r.ms_capture:.0f}"
            f" {r.ms_detect:.0f})")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: run the calibration and print the table (or JSON)."""
    parser = argparse.ArgumentParser(prog="python -m sim.calibration", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=10, help="episodes per situation")
    parser.add_argument("--situations", nargs="*", default=list(PAPER_SKILL_A),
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
