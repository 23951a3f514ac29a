"""The simulated rig: arm reach, camera geometry, and a scene that matches its scenario."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from sim.camera import CameraModel
from sim.kinematics import rotation_angle
from sim.rig import Rig, RigConfig
from sim.scenario import find_scenario, load_scenario
from skills.base import CameraRig


@pytest.fixture(scope="module")
def rig():
    with Rig(config=RigConfig(camera=CameraModel(width=160, height=120))) as rig:
        yield rig


def episode(name: str, index: int = 0):
    return load_scenario(find_scenario(name)).episode(index)


def side_view(e, z: float, azimuth: float = math.radians(50.0)):
    sx, sy = e.stem_position
    target = (sx - 0.08, sy, z)
    return (target[0] - 0.4 * math.cos(azimuth), 0.4 * math.sin(azimuth), z + 0.1), target


def test_the_rig_is_a_camera_rig(rig):
    assert isinstance(rig, CameraRig)


def test_the_camera_has_l515_like_field_of_view(rig):
    horizontal, vertical = rig.fov()
    assert math.degrees(vertical) == pytest.approx(55.0)
    assert math.degrees(horizontal) == pytest.approx(69.4, abs=1.0)


def test_numpy_kinematics_match_pybullet(rig):
    arm = rig.arm
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(arm.chain.lower, arm.chain.upper)
        arm.set_joints(q)
        state = p.getLinkState(arm.body, arm.tip, computeForwardKinematics=True,
                               physicsClientId=rig.client)
        pose = arm.chain.forward(q)
        assert pose[:3, 3] == pytest.approx(state[4], abs=1e-6)
        rotation = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        assert rotation_angle(pose[:3, :3], rotation) < 1e-6


def test_a_reached_viewpoint_renders_from_the_actual_camera_pose(rig):
    rig.load(episode("1"))
    move = rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6))
    assert move.reached and move.position_error <= 0.01
    assert move.orientation_error <= math.radians(3)
    actual = rig.camera_pose()
    assert actual[:3, 3] == pytest.approx((0.55, 0.0, 0.6), abs=0.01)
    assert actual[:3, 2] == pytest.approx((1.0, 0.0, 0.0), abs=0.05)  # optical axis
    assert actual[:3, 1] == pytest.approx((0.0, 0.0, -1.0), abs=0.05)  # image down
    image = rig.capture()
    assert image.rgb.shape == (120, 160, 3) and image.rgb.dtype == np.uint8
    assert image.depth.shape == (120, 160)
    # The reported pose differs from the actual one only by the small hand-eye error.
    assert np.linalg.norm(image.camera_pose[:3, 3] - actual[:3, 3]) < 0.02


def test_depth_is_metres_along_the_optical_axis(rig):
    # Above the trusses the stem is the only thing in the middle of the image.
    e = episode("1")
    rig.load(e)
    assert rig.move_camera((0.55, 0.0, 1.25), (0.95, 0.0, 1.25)).reached
    image = rig.capture()
    centre = image.depth[55:65, 78:82]
    assert float(np.median(centre)) == pytest.approx(0.40 - e.stem_radius, abs=0.01)


def test_an_unreachable_viewpoint_is_reported_and_the_arm_stays(rig):
    rig.load(episode("1"))
    assert rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6)).reached
    before = rig.camera_pose()
    move = rig.move_camera((1.6, 0.0, 0.6), (2.0, 0.0, 0.6))
    assert not move.reached and "out of reach" in move.reason
    assert move.position_error > 0.01
    assert np.allclose(rig.camera_pose(), before)
    vertical = rig.move_camera((0.6, 0.0, 1.0), (0.6, 0.0, 0.5))
    assert not vertical.reached and "vertical" in vertical.reason


def test_the_scene_matches_the_scenario(rig):
    e = episode("2.1")
    rig.load(e)
    assert rig.plant is not None
    for truss, bodies in zip(e.trusses, rig.plant.trusses, strict=True):
        assert len(bodies) == len(truss.tomatoes)
        for body, tomato in zip(bodies, truss.tomatoes, strict=True):
            position, _ = p.getBasePositionAndOrientation(body, physicsClientId=rig.client)
            assert position == pytest.approx(tomato.center)
    (leaf_body,) = rig.plant.leaves
    position, _ = p.getBasePositionAndOrientation(leaf_body, physicsClientId=rig.client)
    assert position == pytest.approx(e.leaves[0].center)


def test_a_leaf_hides_its_truss_from_the_front_but_not_from_the_side(rig):
    e = episode("2.1")
    rig.load(e)
    z = e.truss("truss1").center[2]
    assert rig.move_camera((0.55, 0.0, z), (0.95, 0.0, z)).reached
    front = rig.visible_tomato_pixels()
    for azimuth in (math.radians(50), math.radians(-50)):
        position, target = side_view(e, z, azimuth)
        assert rig.move_camera(position, target).reached
        side = rig.visible_tomato_pixels()
        assert side[0] > 150
        assert front[0] < 0.1 * side[0]


def test_loading_another_episode_replaces_the_plant(rig):
    rig.load(episode("2.1"))
    first = set(rig.plant.all())
    rig.load(episode("1"))
    assert rig.plant.leaves == ()
    bodies = {p.getBodyUniqueId(i, physicsClientId=rig.client)
              for i in range(p.getNumBodies(physicsClientId=rig.client))}
    assert not (first - set(rig.plant.all())) & bodies


def test_a_reloaded_rig_moves_and_renders_as_a_new_one(rig):
    # the module's rig has served other episodes and left its arm elsewhere
    rig.load(episode("2.1", 1))
    assert rig.move_camera(*side_view(episode("2.1", 1), 0.5)).reached
    target = episode("3.3", 2)
    rig.load(target)
    with Rig(target, rig.config) as new:
        for view in (None, side_view(target, 0.4), ((0.55, 0.0, 0.7), (0.95, 0.0, 0.7))):
            if view is not None:
                assert rig.move_camera(*view) == new.move_camera(*view)
            old_image, new_image = rig.capture(), new.capture()
            assert np.array_equal(old_image.camera_pose, new_image.camera_pose)
            assert np.array_equal(old_image.rgb, new_image.rgb)
            assert np.array_equal(old_image.depth, new_image.depth)
