"""An arm asked again for a pose it reached before sets the joints it found, without solving."""

from __future__ import annotations

import numpy as np
import pytest

from sim.bullet import p
from sim.rig import Rig

FRONT = ((0.55, 0.0, 0.6), (0.95, 0.0, 0.6))
SIDE = ((0.6, 0.3, 0.7), (0.95, 0.0, 0.7))
AWAY = ((1.6, 0.0, 0.6), (2.0, 0.0, 0.6))


@pytest.fixture
def solves(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Counts the calls of pybullet's IK solver."""
    calls: list[int] = []
    solver = p.calculateInverseKinematics

    def counted(*args: object, **kwargs: object) -> object:
        calls.append(1)
        return solver(*args, **kwargs)

    monkeypatch.setattr(p, "calculateInverseKinematics", counted)
    return calls


def test_a_pose_asked_again_is_reached_as_before_without_solving(solves: list[int]) -> None:
    with Rig() as rig, Rig() as new:
        first = rig.move_camera(*FRONT)
        joints = rig.arm.joint_values()
        rig.move_camera(*SIDE)
        rig.arm.rest()
        solved = len(solves)
        again = rig.move_camera(*FRONT)
        assert len(solves) == solved
        assert again == first and again.reached
        assert np.array_equal(rig.arm.joint_values(), joints)
        # as an arm that never moved there before reaches it
        assert new.move_camera(*FRONT) == first
        assert np.array_equal(new.arm.joint_values(), joints)
        assert np.array_equal(new.camera_pose(), rig.camera_pose())


def test_an_unreachable_pose_asked_again_leaves_the_arm_where_it_is(solves: list[int]) -> None:
    with Rig() as rig:
        refused = rig.move_camera(*AWAY)
        assert rig.move_camera(*SIDE).reached
        joints = rig.arm.joint_values()
        solved = len(solves)
        assert rig.move_camera(*AWAY) == refused and not refused.reached
        assert len(solves) == solved
        assert np.array_equal(rig.arm.joint_values(), joints)
