"""The floor and the wall drawn by ray casting give the renderer's own pixels: colour and body
ids exactly, depth to the renderer's float precision."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from sim.camera import CameraModel
from sim.rig import Rig
from sim.scenario import find_scenario, load_scenario
from sim.scene import FLOOR_COLOR, WALL_COLOR
from skills.errors import SkillError

POSES = [  # (camera position, look-at): front, high, low, side views, towards a wall corner
    ((0.55, 0.0, 0.6), (0.95, 0.0, 0.6)),
    ((0.55, 0.0, 1.25), (0.95, 0.0, 1.25)),
    ((0.5, 0.3, 0.9), (0.95, 0.0, 0.5)),
    ((0.6, -0.3, 0.3), (0.95, 0.0, 0.2)),
    ((0.7, 0.35, 0.7), (0.95, 0.0, 0.7)),
    ((0.6, -0.35, 0.5), (0.95, 0.05, 0.8)),
    ((0.55, 0.6, 0.6), (0.95, 1.2, 0.9)),
]
DEPTH_PRECISION = 2e-5
"""Largest depth difference (m) allowed: the renderer computes in float32, and its depth
buffer's steps are about 1e-5 m at 4 m."""


def metres(camera: CameraModel, buffer: np.ndarray) -> np.ndarray:
    return camera.far * camera.near / (camera.far - (camera.far - camera.near) * buffer)


@pytest.fixture(scope="module")
def rig():
    with Rig(load_scenario(find_scenario("2.1")).episode(0)) as rig:
        rig.culling = None  # every body drawn: the backdrop alone is checked here
        yield rig


def rendered_with_bodies(rig: Rig, pose: np.ndarray):
    """The frame as the renderer draws it with the floor and the wall as bodies."""
    floor, wall, _ = rig.surroundings
    for body, color in ((floor, FLOOR_COLOR), (wall, WALL_COLOR)):
        p.changeVisualShape(body, -1, rgbaColor=color, physicsClientId=rig.client)
    try:
        return rig.config.camera._render(rig.client, pose, 0)
    finally:
        for body, color in ((floor, FLOOR_COLOR), (wall, WALL_COLOR)):
            p.changeVisualShape(body, -1, rgbaColor=(*color[:3], 0.0), physicsClientId=rig.client)


@pytest.mark.parametrize(("position", "look_at"), POSES)
def test_the_backdrop_draws_the_renderers_pixels(rig, position, look_at):
    assert rig.move_camera(position, look_at).reached
    pose = rig.camera_pose()
    camera = rig.config.camera
    want_rgba, want_buffer, want_mask = rendered_with_bodies(rig, pose)
    rgba, buffer, mask = camera._render(rig.client, pose, 0)
    floor, wall, _ = rig.surroundings
    assert not np.isin(mask, (floor, wall)).any()  # hidden from the renderer
    rig.backdrop.draw(pose, camera.intrinsics().fx, camera.near, camera.far, rgba, buffer, mask)
    assert np.isin(want_mask, (floor, wall)).mean() > 0.2  # the check is not vacuous
    assert np.array_equal(mask, want_mask)
    assert np.array_equal(rgba[:, :, :3], want_rgba[:, :, :3])
    assert np.abs(metres(camera, buffer) - metres(camera, want_buffer)).max() < DEPTH_PRECISION
    assert np.array_equal(rig.segmentation(), want_mask)


def test_the_sky_above_the_wall_stays_empty(rig):
    # looking up past the top of the wall: pixels without a body on either render
    assert rig.move_camera((0.6, 0.0, 1.3), (0.95, 0.0, 1.3 + 0.35 * math.tan(0.5))).reached
    pose = rig.camera_pose()
    *_, want_mask = rendered_with_bodies(rig, pose)
    assert (want_mask == -1).any()
    assert np.array_equal(rig.segmentation(), want_mask)


def test_a_camera_outside_the_room_is_refused(rig):
    pose = np.eye(4)
    pose[:3, 3] = (3.0, 0.0, 0.5)
    camera = rig.config.camera
    rgba, buffer, _ = camera._render(rig.client, rig.camera_pose(), 0)
    with pytest.raises(SkillError, match="outside the room"):
        rig.backdrop.draw(pose, camera.intrinsics().fx, camera.near, camera.far, rgba, buffer)


def test_a_face_nearer_than_the_near_plane_is_clipped_as_the_renderer_clips_it(rig):
    # 6 cm before the wall, looking at it obliquely: the renderer clips what is nearer than
    # 10 cm (a pose for the renderer alone: the arm does not reach there)
    camera = rig.config.camera
    pose = np.eye(4)
    forward = np.array([math.cos(0.6), math.sin(0.6), 0.0])
    pose[:3, :3] = np.column_stack([np.cross(forward, (0.0, 0.0, 1.0)), (0.0, 0.0, -1.0),
                                    forward])
    pose[:3, 3] = (2.53, 0.0, 1.0)
    _, want_buffer, want_mask = rendered_with_bodies(rig, pose)
    rgba, buffer, mask = camera._render(rig.client, pose, 0)
    rig.backdrop.draw(pose, camera.intrinsics().fx, camera.near, camera.far, rgba, buffer, mask)
    assert (want_mask == -1).mean() > 0.1 and (want_mask == rig.surroundings[1]).mean() > 0.1
    assert np.array_equal(mask, want_mask)
    assert np.abs(metres(camera, buffer) - metres(camera, want_buffer)).max() < DEPTH_PRECISION
