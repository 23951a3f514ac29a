"""A greenhouse row on the simulator: one visit per plant, the base moving along the row.

The row frame is the robot base frame at the start. At the visit of a plant the base stops with
that plant's stem ``standoff`` in front of it (off by the sampled ``stop`` error), and the scene
is the row seen from there: the worked plant and every plant within ``reach`` along the row,
with their stems, trusses and leaves, in the robot frame of the visit. The poses of those plants
(row-frame position less the base's) enter their localisation graphs as the robot's
localisation would give them; the trusses never do. Then one task runs on the worked plant, and
its outliers that fit a neighbour's model are handed to that neighbour
(:mod:`reasoner.world_model.neighbours`), whose own task starts with them.

:func:`work_plant` is one visit; :func:`run_row` works every plant in order with one robot (the
fleet of several robots is :mod:`sim.fleet`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np
from pyoxigraph import NamedNode

from reasoner.errors import ScenarioError
from reasoner.handover import hand_over
from reasoner.planning import DEFAULT_PLANNER
from reasoner.report import Report
from reasoner.rig_skills import RigSkills
from reasoner.world_model import WorldModel
from sim.camera import CameraModel
from sim.episode import Episode, StemInstance
from sim.ground_truth import ground_truth_quads
from sim.row_scenario import RowScenario, load_row
from sim.run import run_task
from sim.scenario import check_against_model
from sim.scenario_spec import sample_episode
from sim.worker import episode_rig

__all__ = ["RowEpisode", "load_row", "prepare_row", "run_row", "sample_row", "work_plant"]


@dataclass(frozen=True)
class RowEpisode:
    """One sampled episode of a row.

    Attributes:
        row: the row scenario.
        index: the episode's number.
        plants: every plant as built, in the row frame, in row order.
        bases: where the base stops (x, y in the row frame) to work each plant.
    """

    row: RowScenario
    index: int
    plants: tuple[Episode, ...]
    bases: tuple[tuple[float, float], ...]

    def position(self, plant: str) -> int:
        """The index of ``plant`` along the row."""
        return [p.name for p in self.row.plants].index(plant)

    def in_scene(self, k: int) -> list[int]:
        """The plants in the scene of the visit of plant ``k``: it and those within reach."""
        y = self.plants[k].stem_position[1]
        return [j for j, p in enumerate(self.plants)
                if abs(p.stem_position[1] - y) <= self.row.reach]

    def visit(self, k: int) -> Episode:
        """The scene of the visit of plant ``k`` in the robot frame of that visit: plant ``k``'s
        trusses as its model trusses, the neighbours' as theirs (``plant`` set), every stem
        and leaf."""
        bx, by = self.bases[k]
        worked = self.plants[k].shifted(-bx, -by)
        trusses, leaves, stems = list(worked.trusses), list(worked.leaves), []
        for j in self.in_scene(k):
            if j == k:
                continue
            name = self.row.plants[j].name
            other = self.plants[j].shifted(-bx, -by)
            trusses += [replace(t, plant=name) for t in other.trusses]
            leaves += other.leaves
            stems.append(StemInstance(name, other.stem_position, other.stem_height,
                                      other.stem_radius))
        return replace(worked, trusses=tuple(trusses), leaves=tuple(leaves),
                       neighbours=tuple(stems))

    def poses(self, k: int) -> dict[str, tuple[float, float]]:
        """Where each plant in the scene of visit ``k`` stands in that visit's robot frame, as
        localisation gives it (row-frame stem position less the base's)."""
        bx, by = self.bases[k]
        out = {}
        for j in self.in_scene(k):
            x, y = self.plants[j].stem_position
            out[self.row.plants[j].name] = (x - bx, y - by)
        return out


@lru_cache(maxsize=8)
def sample_row(row: RowScenario, episode: int = 0) -> RowEpisode:
    """Sample episode ``episode`` of ``row``: seed ``row.seed + episode`` places the plants along
    the row and the base's stops; plant k's own trusses and leaves are drawn from
    ``(row.seed + episode) * 1000 + k``, so a plant does not change when another is edited."""
    seed = row.seed + episode
    rng = np.random.default_rng(seed)
    plants, y = [], 0.0
    for k, plant in enumerate(row.plants):
        if plant.y is not None:
            y = plant.y.sample(rng)
        elif k > 0:
            assert row.spacing is not None
            y += row.spacing.sample(rng)
        sampled = sample_episode(plant.scenario, episode, seed * 1000 + k)
        plants.append(replace(sampled.shifted(0.0, y), scenario=row.name, prior=plant.prior))
    bases = tuple((p.stem_position[0] - row.standoff + row.stop[0].sample(rng),
                   p.stem_position[1] + row.stop[1].sample(rng)) for p in plants)
    return RowEpisode(row, episode, tuple(plants), bases)


def prepare_row(wm: WorldModel, row: RowScenario, episode: int = 0) -> None:
    """Load every plant's prior model under the plant's name, and check that the trusses the row
    names are the model's. Loading a model a plant already has does nothing, so several robots
    may all call this on one world model.

    Raises:
        ScenarioError: naming the file, the plant and the truss its model does not have.
    """
    del episode  # the models do not depend on the episode; kept for the callers' symmetry
    for i, plant in enumerate(row.plants, 1):
        wm.load_plant(plant.prior_path, plant.name)
        try:
            check_against_model(plant.scenario, [t.name for t in wm.trusses(plant.name)])
        except ScenarioError as error:
            if row.spacing is not None:  # a generated row's plant: the error names its scenario
                raise ScenarioError(f"{row.path}: plant {plant.name}: {error}") from None
            detail = str(error).removeprefix(f"{row.path}: ").replace("[[", "[[plant.", 1)
            raise ScenarioError(f"{row.path}: [[plant]] #{i} ({plant.name}): {detail}") from None


def work_plant(
    wm: WorldModel, row: RowScenario, plant: str, *, episode: int = 0,
    owner: NamedNode | None = None, width: int = 320, planner: str = DEFAULT_PLANNER,
    on_step: Callable[[str], None] | None = None, evidence: bool = True,
) -> Report:
    """One visit: the base to ``plant``, the poses of the plants in view, the plant's task.

    The task starts with the evidence the tasks on its neighbours recorded about ``plant``
    (``evidence_taken``: the detections it became) and ends by handing its own left-over
    detections to the neighbours they fit (``neighbour_evidence``). The plants' models must be
    loaded (:func:`prepare_row`). Returns the report of the task (``run --json``'s object,
    scenario = the row's name) with ``plant``, those two lists and the seconds. With
    ``evidence=False`` the task neither takes evidence in nor hands any over (a plant worked as
    if its neighbours were strangers: the comparison of ``bench/row.py --no-evidence``).
    """
    start = time.perf_counter()
    row.plant(plant)  # a plant the row does not have fails here, naming the row's plants
    sampled = sample_row(row, episode)
    k = sampled.position(plant)
    scene = sampled.visit(k)
    poses = sampled.poses(k)
    for name, (x, y) in poses.items():
        wm.set_plant_pose(name, [x, y, 0.0])
    camera = CameraModel(width=width, height=width * 3 // 4)
    with episode_rig(scene, camera) as rig:
        skills = RigSkills(rig)
        task = wm.start_task(plant, f"row {row.name}, episode {episode}, plant {plant}",
                             owner=owner, planner=planner)
        truth = ground_truth_quads(task, plant, (row.name, episode, scene.seed),
                                   [(t.model, t.center) for t in scene.trusses],
                                   plants=[t.plant for t in scene.trusses])
        taken: list[NamedNode] = []
        report, result = run_task(
            wm, task, plant, skills, truth, owner=owner, on_step=on_step, planner=planner,
            first=(lambda: taken.extend(wm.take_in_evidence(task, plant))) if evidence else None)
    # the task has ended (done or undetermined): what it left over goes to the neighbours
    handed = hand_over(wm, task, [name for name in poses if name != plant]) if evidence else []
    report["plant"] = plant
    report["evidence_taken"] = [d.value for d in taken]
    report["neighbour_evidence"] = [
        {"detection": h.detection.value, "plant": h.plant, "evidence": h.evidence.value,
         "trusses": [t.value for t in h.trusses]} for h in handed]
    report["seconds"] = {"total": round(time.perf_counter() - start, 3),
                         "skills": round(skills.seconds, 3),
                         "association": round(result.timing.association, 4)}
    return report


def run_row(wm: WorldModel, row: RowScenario | str | Path, *, episode: int = 0,
            width: int = 320, planner: str = DEFAULT_PLANNER,
            on_step: Callable[[str], None] | None = None, evidence: bool = True) -> list[Report]:
    """Work every plant of the row in order, with one robot: the reports, in row order."""
    if not isinstance(row, RowScenario):
        row = load_row(row)
    prepare_row(wm, row, episode)
    return [work_plant(wm, row, p.name, episode=episode, width=width, planner=planner,
                       on_step=on_step, evidence=evidence) for p in row.plants]
