"""Skill A: planning the upward scan and executing it on a fake rig."""

from __future__ import annotations

import itertools
import math

import pytest

from skills.base import CameraRig
from skills.errors import SkillError
from skills.perception import TrussPerception
from skills.scan import ScanConfig, ScanSkill
from skills.types import Event, RGBDImage, Window

STEM = (0.95, 0.0)
FOV = (math.radians(69.4), math.radians(55.0))   # the L515-like camera of the simulated rig


def planned_positions(config: ScanConfig):
    skill = ScanSkill(TrussPerception())
    skill.configure(config)
    return [view.candidates[0] for view in skill.planned()]


def test_the_fake_rig_satisfies_the_rig_protocol(fake_rig):
    assert isinstance(fake_rig, CameraRig)


def test_the_scan_covers_the_region_with_few_horizontal_viewpoints_on_the_robot_side():
    # ROI of the three-truss model: lowest truss 0.30 m to the highest leaf-removal level 1.10.
    config = ScanConfig(stem_axis=STEM, z_low=0.30, z_high=1.10, fov=FOV)
    views = planned_positions(config)
    assert 3 <= len(views) <= 5
    half = config.fov[1] / 2
    seen = (config.standoff - config.near_side) * math.tan(half)
    heights = [position[2] for position, _ in views]
    assert heights == sorted(heights)
    assert heights[0] - seen <= config.z_low and heights[-1] + seen >= config.z_high
    assert all(b - a <= 2 * seen for a, b in itertools.pairwise(heights))
    for position, target in views:
        assert position[2] == target[2]  # aimed horizontally
        assert math.dist(position[:2], STEM) == pytest.approx(config.standoff)
        assert position[0] < STEM[0]  # between the robot (origin) and the stem
        assert target[:2] == STEM


def test_a_taller_region_needs_more_viewpoints():
    short = planned_positions(ScanConfig(stem_axis=STEM, z_low=0.3, z_high=0.5, fov=FOV))
    tall = planned_positions(ScanConfig(stem_axis=STEM, z_low=0.3, z_high=1.4, fov=FOV))
    assert len(short) == 1
    assert len(tall) > len(short)


@pytest.mark.parametrize(
    ("config", "message"),
    [
        (ScanConfig(stem_axis=STEM, z_low=1.0, z_high=0.5, fov=FOV),
         r"Skill A: z_high 0\.5 is below z_low 1\.0"),
        (ScanConfig(stem_axis=STEM, z_low=float("nan"), z_high=1.0, fov=FOV),
         r"ScanConfig is not finite: .*nan"),
        (ScanConfig(stem_axis=(0.2, 0.0), z_low=0.3, z_high=1.0, fov=FOV),
         "the stem is closer to the robot than the standoff"),
    ],
    ids=["z_high below z_low", "nan height", "stem inside standoff"],
)
def test_an_impossible_configuration_is_a_skill_error(config, message):
    with pytest.raises(SkillError, match=message):
        ScanSkill(TrussPerception()).configure(config)


def test_executing_before_configure_is_a_skill_error(fake_rig):
    with pytest.raises(SkillError, match="configure"):
        ScanSkill(TrussPerception()).execute(fake_rig)


def test_the_scan_finds_the_trusses_in_its_region(make_rig, make_truss):
    centres = [(0.87, 0.0, 0.38), (0.87, 0.02, 0.62), (0.87, -0.02, 0.86)]
    rig = make_rig(spheres=[s for c in centres for s in make_truss(c)])
    skill = ScanSkill(TrussPerception())
    skill.configure(ScanConfig(stem_axis=STEM, z_low=0.30, z_high=1.10, fov=rig.fov()))
    result = skill.execute(rig)
    assert result.skill == "A"
    assert list(result.events) == [Event.COMPLETED]
    assert len(result.detections) == 3
    for detection, centre in zip(result.detections, centres, strict=True):
        assert math.dist(detection.position, centre) < 0.03
    assert result.covered_z is not None
    assert result.covered_z[0] <= 0.30 and result.covered_z[1] >= 1.10


def test_an_unreachable_viewpoint_is_skipped_and_reported(make_rig):
    # The arm cannot reach above 0.9 m: the top viewpoint is skipped, the scan goes on.
    rig = make_rig(reachable=lambda position: position[2] < 0.9)
    skill = ScanSkill(TrussPerception(), keep_images=True)
    skill.configure(ScanConfig(stem_axis=STEM, z_low=0.30, z_high=1.10, fov=FOV))
    result = skill.execute(rig)
    assert result.events.count(Event.UNREACHABLE_VIEWPOINT) == 1
    assert result.events[-1] == Event.COMPLETED
    assert result.reached_viewpoints == len(result.viewpoints) - 1 == len(result.images)
    unreachable = [v for v in result.viewpoints if not v.reached]
    assert unreachable[0].reason and unreachable[0].position[2] > 0.9
    assert result.covered_z is not None and result.covered_z[1] < 1.10


def test_a_gap_in_coverage_shows_in_the_bands(make_rig):
    skill = ScanSkill(TrussPerception())
    skill.configure(ScanConfig(stem_axis=STEM, z_low=0.30, z_high=1.10, fov=FOV, overlap=0.0))
    middle = [v.candidates[0][0][2] for v in skill.planned()][1:-1]
    rig = make_rig(reachable=lambda position: position[2] not in middle)
    result = skill.execute(rig)
    assert len(result.covered_bands) == 2
    assert result.covered_z in result.covered_bands


def test_a_failing_rig_raises_skill_error(make_rig):
    rig = make_rig(fail_on_capture=True)
    skill = ScanSkill(TrussPerception())
    skill.configure(ScanConfig(stem_axis=STEM, z_low=0.30, z_high=1.10, fov=FOV))
    with pytest.raises(SkillError, match="camera unplugged"):
        skill.execute(rig)


def test_the_images_are_kept_only_on_request(make_rig):
    skill = ScanSkill(TrussPerception())
    skill.configure(ScanConfig(stem_axis=STEM, z_low=0.30, z_high=0.5, fov=FOV))
    result = skill.execute(make_rig())
    assert result.images == ()
    keeping = ScanSkill(TrussPerception(), keep_images=True)
    keeping.configure(ScanConfig(stem_axis=STEM, z_low=0.30, z_high=0.5, fov=FOV))
    kept = keeping.execute(make_rig())
    assert len(kept.images) == kept.reached_viewpoints > 0   # one image per viewpoint reached
    assert all(isinstance(i, RGBDImage) for i in kept.images)


WINDOW = Window("t1", (0.87, 0.0), 0.50, 0.70, 0.03)


def _scan_windows(rig, windows=(WINDOW,)):
    skill = ScanSkill(TrussPerception())
    skill.configure(ScanConfig(stem_axis=STEM, z_low=0.30, z_high=1.10, fov=rig.fov(),
                               windows=windows))
    return skill.execute(rig).clear_windows


def test_a_window_seen_clear_with_no_tomato_in_it_is_reported_empty(make_rig):
    assert _scan_windows(make_rig()) == ("t1",)


def test_a_window_behind_a_leaf_is_not_seen_clear(make_rig, make_sphere):
    # a green plate-like blob 10 cm in front of the window hides whatever hangs there
    leaf = make_sphere((0.77, 0.0, 0.60), 0.12, color=(40, 140, 40))
    assert _scan_windows(make_rig(spheres=[leaf])) == ()


def test_a_window_with_a_truss_in_it_is_not_empty(make_rig, make_truss):
    assert _scan_windows(make_rig(spheres=make_truss((0.87, 0.0, 0.60)))) == ()


def test_a_window_no_viewpoint_saw_is_not_seen_clear(make_rig):
    below = Window("t0", (0.87, 0.0), 0.00, 0.15, 0.03)
    assert _scan_windows(make_rig(), (below, WINDOW)) == ("t1",)



def test_a_truss_above_a_window_leaves_it_empty(make_rig, make_truss):
    # the neighbour above, where it hangs, is no tomato in the window
    assert _scan_windows(make_rig(spheres=make_truss((0.87, 0.0, 0.86)))) == ("t1",)


def test_a_neighbours_tomatoes_hanging_into_a_window_leave_it_empty(make_rig, make_truss):
    # the truss above is detected there, its lowest tomato at the window's top
    truss = make_truss((0.87, 0.0, 0.75))
    assert min(s.center[2] for s in truss) <= WINDOW.z_high
    assert _scan_windows(make_rig(spheres=truss)) == ("t1",)


def test_a_loose_tomato_in_a_window_may_be_a_truss_seen_in_part(make_rig, make_sphere):
    # one tomato is no detection, but may be all a leaf left of a truss: not empty
    assert _scan_windows(make_rig(spheres=[make_sphere((0.86, 0.0, 0.60), 0.025)])) == ()
