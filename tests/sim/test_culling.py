"""Bodies hidden from the renderer because the camera cannot see them change no pixel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.culling import body_balls
from sim.rig import Rig
from sim.scenario import find_scenario, load_scenario

VIEWS = [  # (camera position, look-at): front, high, low and side views of the plant
    ((0.55, 0.0, 0.6), (0.95, 0.0, 0.6)),
    ((0.55, 0.0, 1.25), (0.95, 0.0, 1.25)),
    ((0.6, -0.3, 0.3), (0.95, 0.0, 0.2)),
    ((0.7, 0.35, 0.7), (0.95, 0.0, 0.7)),
]


def episode(name: str, index: int = 0):
    return load_scenario(find_scenario(name)).episode(index)


def unculled(e) -> Rig:
    rig = Rig(e)
    rig.culling = None
    return rig


@pytest.mark.parametrize("name", ["2.1", "5.2"])
def test_a_culling_rig_captures_what_a_rig_drawing_everything_captures(name):
    e = episode(name)
    with Rig(episode("4", 1)) as rig, unculled(e) as plain:
        rig.capture()  # culled for the other plant, then reloaded: every colour restored
        rig.load(e)
        hidden = set()
        # the same bodies, under the ids each rig gave its plant
        ids = dict(zip(plain.plant.all(), rig.plant.all(), strict=True))
        renamed = np.vectorize(lambda i: ids.get(i, i))
        for position, look_at in VIEWS:
            assert rig.move_camera(position, look_at).reached
            assert plain.move_camera(position, look_at).reached
            image, want = rig.capture(), plain.capture()
            assert rig.culling is not None
            hidden |= rig.culling._hidden
            assert np.array_equal(image.rgb, want.rgb)
            assert np.array_equal(image.depth, want.depth)
            assert np.array_equal(rig.segmentation(), renamed(plain.segmentation()))
        assert (rig.arm.body, 3) in hidden  # the arm's links, behind the camera
        assert any(body in rig.plant.all() for body, _ in hidden)  # trusses out of view


def test_the_arm_seen_from_outside_is_drawn():
    e = episode("1")
    with Rig(e) as rig, unculled(e) as plain:
        camera = rig.config.camera
        pose = np.eye(4)  # in front of the arm, looking back at it
        forward = np.array([-1.0, 0.0, 0.0])
        pose[:3, :3] = np.column_stack([np.cross(forward, (0.0, 0.0, 1.0)), (0.0, 0.0, -1.0),
                                        forward])
        pose[:3, 3] = (1.6, 0.0, 0.9)
        assert rig.culling is not None
        rig.culling.apply(pose, camera.intrinsics().fx, (camera.width, camera.height),
                          camera.near, camera.far)
        seen = camera.segmentation(rig.client, pose, rig.backdrop)
        assert (seen == rig.arm.body).mean() > 0.01
        assert np.array_equal(seen, camera.segmentation(plain.client, pose, plain.backdrop))


def test_a_bounding_ball_holds_its_shape():
    with Rig(episode("2.1")) as rig:
        balls = {(b.body, b.link): b for b in body_balls(rig.client, rig.plant.stem)}
        (stem,) = balls.values()
        assert stem.radius == pytest.approx(math.hypot(rig.episode.stem_height / 2,
                                                       rig.episode.stem_radius))
        arm = body_balls(rig.client, rig.arm.body)
        assert [b.link for b in arm] == list(range(-1, 7))
        assert all(0.05 < b.radius < 0.4 for b in arm)
