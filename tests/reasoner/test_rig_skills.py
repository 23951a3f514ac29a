"""The rig's skill executors take what the plant model says of the trusses, not values of their
own: a model with other tomatoes and other trusses configures other skills."""

from __future__ import annotations

import dataclasses

import pytest

from reasoner.rig_skills import RigSkills
from reasoner.skill_request import SkillRequest, look_request, scan_request
from reasoner.world_model import WorldModel
from skills.scan import ScanSkill
from skills.types import MoveResult, RGBDImage, SkillResult, TrussDetection, Vec3
from tests.conftest import DATA


class _OutOfReach:
    """A rig whose arm reaches no viewpoint (the skill plans and reports, nothing is imaged)."""

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        return MoveResult(False, 0.0, 0.0, "out of reach")

    def capture(self) -> RGBDImage:
        raise AssertionError("nothing is reached, so nothing is captured")

    def fov(self) -> tuple[float, float]:
        return (1.21, 0.96)


@pytest.mark.parametrize(
    ("model", "radius_range", "spacing", "split_above", "near_side", "near_axis", "tolerance"),
    [
        ("three_truss", (0.014, 0.05), 0.085, 12, 0.12, 0.19, 0.035),
        (DATA / "cherry_truss.ttl", (0.007, 0.015 / 0.7), 0.04, 22, 0.20, 0.23, 0.015),
    ],
    ids=["three-truss", "cherry-tomatoes"],
)
def test_skills_are_configured_from_the_plant_model(
    model: object, radius_range: tuple[float, float], spacing: float, split_above: int,
    near_side: float, near_axis: float, tolerance: float,
) -> None:
    wm = WorldModel()
    plant = wm.load_plant(model)  # type: ignore[arg-type]
    wm.set_plant_pose(plant, [0.95, 0.0])
    skills = {s.capability: s for s in wm.skills()}
    executors = RigSkills(_OutOfReach())
    scan = scan_request(wm, plant, skills["RegionScan"])
    perception = executors.perception(scan)
    assert perception.detector.config.radius_range == pytest.approx(radius_range)
    assert perception.cluster_distance == pytest.approx(spacing)
    assert perception.split_above == split_above
    assert executors.scan_config(scan).near_side == pytest.approx(near_side)
    truss1 = wm.trusses(plant)[0]
    look = executors.look_config(look_request(wm, plant, skills["TargetedLook"], truss1.iri,
                                              (0.32, 0.42)))
    assert (look.near_side, look.radius, look.tolerance) == pytest.approx(
        (near_side, near_axis, tolerance))


def test_a_scan_plans_its_viewpoints_with_the_model_s_near_side() -> None:
    # trusses hanging farther out come nearer the camera: each viewpoint covers a narrower
    # band, so the same region needs more of them
    counts = {}
    for model in ("three_truss", DATA / "cherry_truss.ttl"):
        wm = WorldModel()
        plant = wm.load_plant(model)
        wm.set_plant_pose(plant, [0.95, 0.0])
        request = scan_request(wm, plant, {s.capability: s for s in wm.skills()}["RegionScan"])
        record = RigSkills(_OutOfReach()).scan(request)
        assert record.events.count("unreachable_viewpoint") == len(record.viewpoints)
        counts[str(model)] = len(record.viewpoints)
        planned = ScanSkill(RigSkills(_OutOfReach()).perception(request)).plan(
            RigSkills(_OutOfReach()).scan_config(request))
        assert len(record.viewpoints) == len(planned)
    assert counts[str(DATA / "cherry_truss.ttl")] > counts["three_truss"]


def test_the_knowledge_driven_scan_covers_the_truss_windows_and_drops_fragments() -> None:
    # three_truss: windows 0.30-0.45, 0.48-0.72, 0.66-0.98 m; the leaf deck up to 1.10 m; trusses
    # of 6-10 tomatoes of up to 3.5 cm radius
    wm = WorldModel()
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0])
    skill = {s.capability: s for s in wm.skills()}["RegionScan"]
    rig = RigSkills(_OutOfReach())
    region, windows = scan_request(wm, plant, skill), scan_request(wm, plant, skill, windows=True)
    assert region.bands is None
    assert windows.bands is not None
    assert [b for band in windows.bands for b in band] == pytest.approx(
        [0.30, 0.45, 0.48, 0.72, 0.66, 0.98])
    views = {name: len(ScanSkill(rig.perception(r)).plan(rig.scan_config(r)))
             for name, r in (("region", region), ("windows", windows))}
    assert views == {"region": 4, "windows": 3}
    assert rig.scan_config(windows).margin == pytest.approx(0.035)
    # a cluster of fewer than half of a truss's 6 tomatoes is a fragment, in that scan only
    assert rig.perception(windows).min_tomatoes == 3
    assert rig.perception(region).min_tomatoes == 2


def _look_at_truss2(heights: tuple[float, float]) -> SkillRequest:
    """A targeted look at the second truss of the shipped three-truss plant, stem at 0.95 m."""
    wm = WorldModel()
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0])
    skill = {s.capability: s for s in wm.skills()}["TargetedLook"]
    return look_request(wm, plant, skill, wm.trusses(plant)[1].iri, heights)


def test_a_look_from_chosen_viewpoints_drops_fragments_as_the_knowledge_driven_scan_does() -> None:
    rig = RigSkills(_OutOfReach())
    every = _look_at_truss2((0.50, 0.70))
    chosen = dataclasses.replace(every, views="side(-50)")
    # the information-gain planner's look: a cluster of 2 of a truss's 6 tomatoes is a fragment
    assert rig.perception(chosen).min_tomatoes == 3
    # the paper planner's look sees every cluster, as the design-time perception does
    assert rig.perception(every).min_tomatoes == 2


def test_a_look_knows_the_tomatoes_of_the_detections_matched_to_other_trusses() -> None:
    # a scan found clusters at 0.80 m and 0.60 m; the look's hypothesis matches the one at
    # 0.80 m to another truss (request.others): its tomatoes are known to the look, not the other's
    rig = RigSkills(_OutOfReach())
    above = TrussDetection((0.87, 0.0, 0.80), 0.05, 2, ((0.87, 0.0, 0.77), (0.87, 0.0, 0.83)))
    below = TrussDetection((0.87, 0.0, 0.60), 0.05, 2, ((0.87, 0.0, 0.57), (0.87, 0.0, 0.63)))
    rig.results.append(SkillResult("A", (), (below, above), (), None))
    request = _look_at_truss2((0.50, 0.70))
    assert rig.elsewhere(request) == ()
    aimed = dataclasses.replace(request, others=(above.position,))
    assert rig.elsewhere(aimed) == above.tomato_positions
    assert rig.look_perception(aimed).known == above.tomato_positions
    # the design-time perception (the paper's) knows nothing of other trusses
    design = RigSkills(_OutOfReach(), split_merged=False)
    design.results.append(SkillResult("A", (), (below, above), (), None))
    assert design.look_perception(aimed).known == ()


def test_a_tomato_is_known_as_another_truss_s_within_the_smallest_tomato_s_diameter() -> None:
    look = _look_at_truss2((0.50, 0.70))
    assert RigSkills(_OutOfReach()).perception(look).known_gate == pytest.approx(0.04)


def test_a_look_offers_each_side_from_above_from_its_higher_reach_alternatives() -> None:
    rig = RigSkills(_OutOfReach())
    request = _look_at_truss2((0.55, 0.65))
    options = {o.name: o for o in rig.look_options(request)}
    assert sorted(options) == ["above(-50)", "above(50)", "arc", "side(-50)", "side(50)"]
    higher = tuple(e for e in rig.look_config(request).elevations if e > 0)
    for azimuth in (-50, 50):
        side, above = options[f"side({azimuth})"], options[f"above({azimuth})"]
        assert above.azimuths == side.azimuths and above.elevations == higher
        assert side.elevations is None
        # the same place about the stem, higher up, aimed down at the range: it still sees it
        assert above.positions[0][:2] == pytest.approx(side.positions[0][:2])
        assert above.positions[0][2] == pytest.approx(side.positions[0][2] + higher[0])
        assert above.found[0] <= 0.55 and above.found[1] >= 0.65
    # the look from above tries those camera heights, and only those
    chosen = dataclasses.replace(request, azimuths=options["above(50)"].azimuths,
                                 elevations=options["above(50)"].elevations)
    assert rig.look_config(chosen).elevations == higher


def test_only_a_look_from_chosen_viewpoints_claims_empty_strictly() -> None:
    # the information-gain planner's look leaves out fragments: where it tracked tomatoes it
    # claims nothing empty; the paper planner's look, as Algorithm 1, counts no truss as empty
    rig = RigSkills(_OutOfReach())
    every = _look_at_truss2((0.50, 0.70))
    assert not rig.look_config(every).strict_empty
    assert rig.look_config(dataclasses.replace(every, views="side(-50)")).strict_empty
