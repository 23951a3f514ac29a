"""Skill B: the arc around a predicted truss, its fallbacks and its events."""

from __future__ import annotations

import math

import pytest

from skills.errors import SkillError
from skills.look_around import LookAroundConfig, LookAroundSkill
from skills.perception import TrussPerception
from skills.types import Event, TrussDetection

STEM = (0.95, 0.0)
FOV = (math.radians(69.4), math.radians(55.0))   # the L515-like camera of the simulated rig
TARGET = (0.87, 0.0, 0.40)


def config(**changes) -> LookAroundConfig:
    values = dict(stem_axis=STEM, target=TARGET, z_low=0.34, z_high=0.46, fov=FOV)
    values.update(changes)
    return LookAroundConfig(**values)


def test_the_arc_surrounds_the_target_on_the_robot_side_and_aims_at_it():
    skill = LookAroundSkill(TrussPerception())
    skill.configure(config())
    views = skill.planned()
    assert len(views) == 2
    for view in views:
        position, look_at = view.candidates[0]
        assert look_at == TARGET
        assert position[2] == TARGET[2]
        assert math.dist(position[:2], TARGET[:2]) == pytest.approx(0.40)
        assert position[0] < TARGET[0]  # robot side
    sides = sorted(v.candidates[0][0][1] for v in views)
    assert sides[0] < 0 < sides[1]  # one left, one right
    angle = math.atan2(abs(sides[1]), TARGET[0] - views[0].candidates[0][0][0])
    assert math.degrees(angle) == pytest.approx(50.0, abs=0.1)


def test_a_hidden_truss_in_the_predicted_region_is_found(make_rig, make_truss):
    skill = LookAroundSkill(TrussPerception())
    skill.configure(config())
    result = skill.execute(make_rig(spheres=make_truss(TARGET)))
    assert result.skill == "B"
    assert list(result.events) == [Event.FOUND, Event.COMPLETED]
    assert any(math.dist(d.position, TARGET) < 0.03 for d in result.detections)


def test_nothing_in_the_predicted_region_is_reported_as_nothing_seen(make_rig, make_truss):
    # A truss far above the predicted range does not count.
    skill = LookAroundSkill(TrussPerception())
    skill.configure(config())
    result = skill.execute(make_rig(spheres=make_truss((0.87, 0.0, 0.62))))
    assert Event.NOTHING_SEEN in result.events and Event.FOUND not in result.events
    assert result.covered_z is not None
    assert result.covered_z[0] < 0.34 and result.covered_z[1] > 0.46


def test_tomatoes_in_the_region_too_few_for_a_truss_are_no_negative_evidence(make_rig, make_sphere):
    # two tomatoes where the truss is predicted (the rest hidden): no truss to report, but the
    # region was not seen empty either - a look that claims it empty would refute the truth
    tomatoes = [make_sphere((0.87, -0.02, 0.40), 0.025), make_sphere((0.87, 0.03, 0.43), 0.025)]
    skill = LookAroundSkill(TrussPerception(min_tomatoes=3))
    skill.configure(config(strict_empty=True))
    result = skill.execute(make_rig(spheres=tomatoes))
    assert len(result.tomatoes) == 2 and result.detections == ()
    assert Event.NOTHING_SEEN in result.events
    assert result.covered_z is None and result.covered_bands == ()
    # as Algorithm 1 has it (the paper planner's looks): no truss detected, the region is empty
    skill.configure(config())
    result = skill.execute(make_rig(spheres=tomatoes))
    assert result.covered_z is not None and result.covered_z[0] < 0.34 < 0.46 < result.covered_z[1]
    # the same tomatoes known to be another truss's (seen at the edge of the look): they say
    # nothing of the truss looked for, and the region counts as seen
    known = tuple(t.center for t in tomatoes)
    skill = LookAroundSkill(TrussPerception(min_tomatoes=3, known=known))
    skill.configure(config(strict_empty=True))
    result = skill.execute(make_rig(spheres=tomatoes))
    assert Event.NOTHING_SEEN in result.events
    assert result.covered_z is not None and result.covered_z[0] < 0.34 < 0.46 < result.covered_z[1]


def test_only_the_truss_in_the_predicted_region_is_reported(make_rig, make_truss):
    # A truss beside the arc is seen too, from the side and partly; Skill B reports the truss it
    # looked for.
    skill = LookAroundSkill(TrussPerception())
    skill.configure(config())
    beside = (0.80, 0.25, 0.42)
    result = skill.execute(make_rig(spheres=make_truss(TARGET) + make_truss(beside)))
    assert any(math.dist(d.position, beside) < 0.03 for d in skill.perception.trusses())
    assert len(result.detections) == 1 and math.dist(result.detections[0].position, TARGET) < 0.03


def test_a_fragment_of_a_bigger_cluster_in_the_region_is_not_reported():
    # tomatoes split off the truss looked for, seen from the side behind the others: a cluster
    # of their own in the predicted region, with less than half the tomatoes of the truss
    def cluster(z: float, n: int) -> TrussDetection:
        return TrussDetection((0.87, 0.0, z), 0.03, n, ())

    skill = LookAroundSkill(TrussPerception())
    skill.configure(config())
    truss, fragment, other = cluster(0.40, 8), cluster(0.45, 3), cluster(0.36, 4)
    assert skill.reported((truss, fragment, other)) == (truss, other)
    assert skill.reported((fragment,)) == (fragment,)   # alone, it is what there is
    skill.configure(config(fragment_share=0.0))
    assert skill.reported((truss, fragment, other)) == (truss, fragment, other)


def test_an_unreachable_height_is_retried_higher_before_giving_up(make_rig):
    rig = make_rig(reachable=lambda position: position[2] > TARGET[2] + 0.05)
    skill = LookAroundSkill(TrussPerception())
    skill.configure(config())
    result = skill.execute(rig)
    assert Event.UNREACHABLE_VIEWPOINT not in result.events
    assert result.reached_viewpoints == 2
    assert [v.reached for v in result.viewpoints] == [False, True, False, True]


def test_with_no_reachable_viewpoint_nothing_is_claimed(make_rig):
    skill = LookAroundSkill(TrussPerception())
    skill.configure(config())
    result = skill.execute(make_rig(reachable=lambda position: False))
    assert list(result.events) == [Event.UNREACHABLE_VIEWPOINT, Event.UNREACHABLE_VIEWPOINT,
                                   Event.COMPLETED]
    assert result.covered_z is None
    assert result.detections == ()


def test_an_impossible_configuration_is_a_skill_error():
    with pytest.raises(SkillError, match=r"Skill B: z_high 0\.4 is below z_low 0\.5"):
        LookAroundSkill(TrussPerception()).configure(config(z_low=0.5, z_high=0.4))
    with pytest.raises(SkillError, match=r"LookAroundConfig is not finite: .*inf"):
        LookAroundSkill(TrussPerception()).configure(config(target=(0.87, math.inf, 0.4)))
    with pytest.raises(SkillError, match="Skill B needs azimuths"):
        LookAroundSkill(TrussPerception()).configure(config(azimuths=()))
