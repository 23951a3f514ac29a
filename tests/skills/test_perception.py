"""Tomato detection and truss perception on exact, ray-cast images (no simulator)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skills.perception import DetectorConfig, TomatoDetector, TrussPerception


def test_a_single_tomato_is_found_at_its_centre(make_rig, make_sphere):
    # The visible surface is pushed back by the estimated radius: the centre comes out, not the
    # front of the sphere.
    rig = make_rig(spheres=[make_sphere((0.9, 0.02, 0.6), 0.03)])
    rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6))
    found = TomatoDetector().detect(rig.capture())
    assert len(found) == 1
    assert math.dist(found[0].position, (0.9, 0.02, 0.6)) < 0.01
    assert found[0].radius == pytest.approx(0.03, abs=0.006)


def test_touching_tomatoes_side_by_side_are_split(make_rig, make_sphere):
    # Same depth, touching in the image: only the distance-transform split separates them.
    centres = [(0.9, -0.026, 0.6), (0.9, 0.026, 0.6)]
    rig = make_rig(spheres=[make_sphere(c, 0.026) for c in centres])
    rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6))
    found = TomatoDetector().detect(rig.capture())
    assert len(found) == 2
    for centre in centres:
        assert min(math.dist(f.position, centre) for f in found) < 0.015


def test_a_tomato_behind_another_is_separated_by_depth(make_rig, make_sphere):
    rig = make_rig(spheres=[make_sphere((0.85, 0.0, 0.6), 0.03),
                            make_sphere((0.93, 0.045, 0.6), 0.03)])
    rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6))
    found = TomatoDetector().detect(rig.capture())
    assert len(found) == 2


def test_tiny_and_green_blobs_are_not_tomatoes(make_rig, make_sphere):
    # A 4 mm red bead is below the pixel and radius limits; a green ball is not red.
    rig = make_rig(spheres=[make_sphere((0.9, 0.0, 0.6), 0.004),
                            make_sphere((0.9, 0.1, 0.6), 0.03, (40, 160, 40))])
    rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6))
    assert TomatoDetector().detect(rig.capture()) == []


def test_a_tomato_beyond_the_depth_range_is_rejected(make_rig, make_sphere):
    rig = make_rig(spheres=[make_sphere((2.5, 0.0, 0.6), 0.05)])
    rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6))
    assert TomatoDetector(DetectorConfig(depth_range=(0.12, 1.6))).detect(rig.capture()) == []


def test_two_views_of_one_truss_give_one_truss_detection(make_rig, make_truss):
    # Tracking merges the second view's tomatoes into the first view's tracks.
    centre = (0.87, 0.0, 0.5)
    rig = make_rig(spheres=make_truss(centre))
    perception = TrussPerception()
    for z in (0.45, 0.6):
        rig.move_camera((0.55, 0.0, z), (0.95, 0.0, z))
        perception.add_image(rig.capture())
    trusses = perception.trusses()
    assert len(trusses) == 1
    assert math.dist(trusses[0].position, centre) < 0.03
    assert trusses[0].n_tomatoes == len(trusses[0].tomato_positions) >= 4


def test_perception_reset_forgets_earlier_tracks(make_rig, make_truss):
    rig = make_rig(spheres=make_truss((0.87, 0.0, 0.5)))
    perception = TrussPerception()
    rig.move_camera((0.55, 0.0, 0.5), (0.95, 0.0, 0.5))
    perception.add_image(rig.capture())
    assert perception.tomatoes()   # tracks to forget
    perception.reset()
    assert perception.tomatoes() == [] and perception.trusses() == []


def test_no_return_pixels_do_not_break_the_detector(make_rig, make_sphere):
    rig = make_rig(spheres=[make_sphere((0.9, 0.0, 0.6), 0.03)])
    rig.move_camera((0.55, 0.0, 0.6), (0.95, 0.0, 0.6))
    image = rig.capture()
    depth = image.depth.copy()
    depth[::3, ::4] = np.nan
    depth[1::5, ::3] = 0.0
    holed = type(image)(image.rgb, depth, image.intrinsics, image.camera_pose)
    assert len(TomatoDetector().detect(holed)) == 1
