"""Moving the camera by inverse kinematics: pybullet's solver (the default) and the numpy
damped-least-squares one, each answer checked by pybullet's forward kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.bullet import p
from sim.robot import Arm, ArmConfig

REACHABLE = ((0.55, 0.1, 0.7), (0.95, 0.0, 0.65))
OUT_OF_REACH = ((1.6, 0.0, 0.6), (2.0, 0.0, 0.6))


@pytest.fixture
def client():
    client = p.connect(p.DIRECT)
    yield client
    p.disconnect(client)


@pytest.mark.parametrize("solver", ["pybullet", "dls"])
def test_each_solver_reaches_a_viewpoint_and_refuses_one_out_of_reach(client, solver):
    arm = Arm(client, ArmConfig(ik=solver))
    move = arm.move_camera(*REACHABLE)
    assert move.reached
    pose = arm.camera_pose()
    assert np.linalg.norm(pose[:3, 3] - REACHABLE[0]) <= 0.01
    before = arm.joint_values()
    far = arm.move_camera(*OUT_OF_REACH)
    assert not far.reached and "out of reach" in far.reason
    assert np.allclose(arm.joint_values(), before)  # the arm stays where it was


def test_the_arm_uses_pybullets_solver_by_default(client, monkeypatch):
    arm = Arm(client)
    calls = []
    solve = p.calculateInverseKinematics
    monkeypatch.setattr(p, "calculateInverseKinematics",
                        lambda *a, **k: calls.append(1) or solve(*a, **k))
    assert arm.move_camera(*REACHABLE).reached and calls


def test_a_solution_off_the_pose_is_reported_by_the_forward_kinematics_check(client, monkeypatch):
    arm = Arm(client)
    monkeypatch.setattr(arm, "_bullet_ik", lambda tip, target, seeds: seeds[-1])
    move = arm.move_camera(*REACHABLE)
    assert not move.reached and move.position_error > 0.01
    assert move.reason.startswith("out of reach: best IK leaves")
    assert math.isfinite(move.orientation_error)


def test_an_unknown_solver_is_an_error(client):
    with pytest.raises(ValueError, match="unknown IK solver 'ccd'"):
        Arm(client, ArmConfig(ik="ccd"))
