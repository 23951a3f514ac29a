"""The skills on the simulated rig: what the detector finds in rendered images."""

from __future__ import annotations

import math

import pytest

from sim.camera import CameraModel
from sim.rig import Rig, RigConfig
from sim.scenario import find_scenario, load_scenario
from sim.scoring import CORRECT_DISTANCE
from skills.look_around import LookAroundConfig, LookAroundSkill
from skills.perception import TrussPerception
from skills.scan import ScanConfig, ScanSkill
from skills.types import Event

# The three-truss model's region of interest: lowest truss 0.30 m, highest leaf-removal level
# 1.10 m (plant frame = robot frame heights here: the stem base is at z = 0).
ROI = (0.30, 1.10)


@pytest.fixture(scope="module")
def rig():
    with Rig(config=RigConfig(camera=CameraModel(width=160, height=120))) as rig:
        yield rig


def scan(rig, e):
    rig.load(e)
    skill = ScanSkill(TrussPerception())
    skill.configure(ScanConfig(stem_axis=e.stem_position, z_low=ROI[0], z_high=ROI[1],
                               fov=rig.fov()))
    return skill.execute(rig)


def nearest(result, point):
    return min((math.dist(d.position, point) for d in result.detections), default=math.inf)


def test_the_scan_finds_every_truss_of_an_unoccluded_plant():
    # Situation 1, episode 0: all three trusses detected within 6 cm, nothing else.
    e = load_scenario(find_scenario("1")).episode(0)
    with Rig(config=RigConfig(camera=CameraModel(width=160, height=120))) as rig:
        result = scan(rig, e)
    assert Event.UNREACHABLE_VIEWPOINT not in result.events
    assert result.reached_viewpoints == 4
    assert len(result.detections) == 3
    for truss in e.trusses:
        assert nearest(result, truss.center) <= CORRECT_DISTANCE


def test_the_scan_misses_the_truss_behind_a_leaf_and_skill_b_finds_it(rig):
    e = load_scenario(find_scenario("2.1")).episode(0)
    result = scan(rig, e)
    hidden = e.truss("truss1")
    assert nearest(result, hidden.center) > CORRECT_DISTANCE
    for name in ("truss2", "truss3"):
        assert nearest(result, e.truss(name).center) <= CORRECT_DISTANCE
    # Where the model predicts truss1, looking from the side shows it.
    sx, sy = e.stem_position
    z = hidden.center[2] + 0.03  # a prediction is never exact
    skill = LookAroundSkill(TrussPerception())
    skill.configure(LookAroundConfig(stem_axis=e.stem_position, target=(sx - 0.08, sy, z),
                                     z_low=z - 0.08, z_high=z + 0.08, fov=rig.fov()))
    look = skill.execute(rig)
    assert Event.FOUND in look.events
    assert nearest(look, hidden.center) <= CORRECT_DISTANCE
    assert look.covered_z is not None and look.covered_z[0] < z < look.covered_z[1]


def test_the_same_seed_gives_the_same_detections(rig):
    e = load_scenario(find_scenario("3.1")).episode(2)
    first = scan(rig, e).detections
    again = scan(rig, e).detections
    assert first == again
    rig.load(e, seed=e.seed + 1000)
    skill = ScanSkill(TrussPerception())
    skill.configure(ScanConfig(stem_axis=e.stem_position, z_low=ROI[0], z_high=ROI[1],
                               fov=rig.fov()))
    other = skill.execute(rig).detections
    assert [d.position for d in other] != [d.position for d in first]  # other noise
