"""The arm that carries the camera: a KUKA LBR iiwa from ``pybullet_data`` on a pedestal.

Moving the camera is kinematic: inverse kinematics, then the joints are set. The solver is
pybullet's own ``calculateInverseKinematics`` from a few deterministic seed configurations (the
damped-least-squares solver of :mod:`sim.kinematics` is the alternative, ``ArmConfig.ik =
"dls"``; ``bench/ik.py`` compares them). A move is accepted only if pybullet's forward kinematics
puts the camera within the tolerances of the requested pose; otherwise it is reported
unreachable and the arm stays where it was. The camera pose is always read back from pybullet's
link state, so an image is rendered from where the camera really is, not from where it was asked
to be.

A move's outcome depends on the requested pose alone (each seed sets every joint before the
solver starts), so an arm remembers each move it made, by the exact pose asked for: the next
request of that pose (the same scan viewpoints, episode after episode of a worker) sets the
joints it found without solving again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pybullet_data
from scipy.spatial.transform import Rotation

from sim.bullet import p
from sim.kinematics import SerialChain, rotation_angle
from skills.types import MoveResult, Vec3

FloatArray = npt.NDArray[np.float64]


def _default_mount() -> FloatArray:
    # Optical frame in the flange (link 7) frame: looking along the flange axis, mounted 5 cm
    # "above" it (flange -x points up when the arm points the camera forward), image upright.
    mount = np.eye(4)
    mount[:3, :3] = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    mount[:3, 3] = [-0.05, 0.0, 0.06]
    return mount


@dataclass(frozen=True)
class ArmConfig:
    """Which arm, where it stands, where the camera sits on it, and what counts as reached.

    Attributes:
        urdf: URDF path relative to ``pybullet_data`` (or absolute).
        tip_link: the link the camera is mounted on.
        pedestal_height: height of the arm's base above the floor (m); the robot base frame is
            the floor point below it.
        camera_mount: 4x4 pose of the camera's optical frame in the tip link frame.
        position_tolerance: largest accepted camera position error (m).
        orientation_tolerance: largest accepted camera orientation error (rad).
        restarts: number of extra, fixed pseudo-random IK seeds.
        ik: the inverse-kinematics solver: ``"pybullet"`` (its own, from each seed in turn until
            one reaches the tolerances) or ``"dls"`` (:class:`sim.kinematics.SerialChain`).
        ik_iterations: the iterations pybullet's solver may take from one seed.
    """

    urdf: str = "kuka_iiwa/model.urdf"
    tip_link: str = "lbr_iiwa_link_7"
    pedestal_height: float = 0.40
    camera_mount: FloatArray = field(default_factory=_default_mount)
    position_tolerance: float = 0.01
    orientation_tolerance: float = math.radians(3.0)
    restarts: int = 4
    ik: str = "pybullet"
    ik_iterations: int = 200


MOVES_REMEMBERED = 10_000
"""Moves an arm remembers (then it forgets them all and starts again)."""

_REST_POSES = (
    (0.0, 0.6, 0.0, -1.2, 0.0, -1.5, 0.0),
    (0.0, 0.9, 0.0, -1.6, 0.0, -1.3, 0.0),
    (0.0, 0.3, 0.0, -1.6, 0.0, -0.6, 0.0),
    (0.0, -0.3, 0.0, -1.6, 0.0, 0.4, 0.0),
)


def look_at_rotation(position: Vec3, look_at: Vec3) -> FloatArray | None:
    """Optical-frame rotation looking from ``position`` at ``look_at`` with the image upright.

    Returns None when the viewing direction is (nearly) vertical or zero, where "upright" is
    undefined.
    """
    forward = np.subtract(look_at, position).astype(np.float64)
    norm = float(np.linalg.norm(forward))
    if norm < 1e-6:
        return None
    forward /= norm
    right = np.cross(forward, [0.0, 0.0, 1.0])
    if float(np.linalg.norm(right)) < 1e-3:
        return None
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    return np.column_stack([right, down, forward])


class Arm:
    """The arm in one pybullet client, able to point its camera.

    Args:
        client: pybullet physics client id.
        config: arm, mount and tolerances.
    """

    def __init__(self, client: int, config: ArmConfig | None = None) -> None:
        self.client = client
        self.config = config or ArmConfig()
        urdf = Path(self.config.urdf)
        if not urdf.is_absolute():
            urdf = Path(pybullet_data.getDataPath()) / urdf
        base = np.eye(4)
        base[2, 3] = self.config.pedestal_height
        self.body = p.loadURDF(str(urdf), [0.0, 0.0, self.config.pedestal_height],
                               useFixedBase=True, physicsClientId=client)
        self.chain = SerialChain(urdf, self.config.tip_link, base)
        index = {p.getJointInfo(self.body, j, physicsClientId=client)[1].decode(): j
                 for j in range(p.getNumJoints(self.body, physicsClientId=client))}
        self.joints = [index[name] for name in self.chain.names]
        self.tip = next(j for j in range(p.getNumJoints(self.body, physicsClientId=client))
                        if p.getJointInfo(self.body, j, physicsClientId=client)[12].decode()
                        == self.config.tip_link)
        self._mount_inverse = np.linalg.inv(self.config.camera_mount)
        if self.config.ik not in ("pybullet", "dls"):
            raise ValueError(f"unknown IK solver {self.config.ik!r} (pybullet or dls)")
        movable = [j for j in range(p.getNumJoints(self.body, physicsClientId=client))
                   if p.getJointInfo(self.body, j, physicsClientId=client)[2] != p.JOINT_FIXED]
        # pybullet's IK answers one value per movable joint, in joint-index order
        self._ik_order = [movable.index(j) for j in self.joints]
        rng = np.random.default_rng(0)
        self._random_seeds = [rng.uniform(self.chain.lower, self.chain.upper)
                              for _ in range(self.config.restarts)]
        self._moves: dict[tuple[Vec3, Vec3], tuple[FloatArray | None, MoveResult]] = {}
        self.rest()

    def rest(self) -> None:
        """Put the arm in its rest configuration, where it stands when built."""
        self.set_joints(np.array(_REST_POSES[0]))

    def set_joints(self, q: FloatArray) -> None:
        """Put the arm in configuration ``q`` (no dynamics)."""
        for joint, value in zip(self.joints, q, strict=True):
            p.resetJointState(self.body, joint, float(value), physicsClientId=self.client)

    def joint_values(self) -> FloatArray:
        """The current configuration."""
        return np.array([p.getJointState(self.body, j, physicsClientId=self.client)[0]
                         for j in self.joints])

    def camera_pose(self) -> FloatArray:
        """The camera's actual 4x4 pose in the robot base frame, from pybullet's link state."""
        state = p.getLinkState(self.body, self.tip, computeForwardKinematics=True,
                               physicsClientId=self.client)
        tip = np.eye(4)
        tip[:3, :3] = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        tip[:3, 3] = state[4]
        return tip @ self.config.camera_mount

    def move_camera(self, position: Vec3, look_at: Vec3) -> MoveResult:
        """Pose the arm so the camera is at ``position`` looking at ``look_at``, if reachable."""
        rotation = look_at_rotation(position, look_at)
        if rotation is None:
            return MoveResult(False, math.inf, math.inf,
                              "viewing direction is vertical or zero: image roll undefined")
        key = ((*position,), (*look_at,))
        known = self._moves.get(key)
        if known is not None:
            joints, result = known
            if joints is not None:
                self.set_joints(joints)
            return result
        if len(self._moves) >= MOVES_REMEMBERED:
            self._moves.clear()
        target = np.eye(4)
        target[:3, :3] = rotation
        target[:3, 3] = position
        tip_target = target @ self._mount_inverse
        heading = math.atan2(position[1], position[0])
        seeds = [np.array((heading, *rest[1:])) for rest in _REST_POSES] + self._random_seeds
        previous = self.joint_values()
        if self.config.ik == "dls":
            self.set_joints(self.chain.solve(tip_target, seeds).joints)
        else:
            self.set_joints(self._bullet_ik(tip_target, target, seeds))
        actual = self.camera_pose()
        position_error = float(np.linalg.norm(actual[:3, 3] - target[:3, 3]))
        orientation_error = rotation_angle(actual[:3, :3], rotation)
        if (position_error <= self.config.position_tolerance
                and orientation_error <= self.config.orientation_tolerance):
            result = MoveResult(True, position_error, orientation_error)
            self._moves[key] = (self.joint_values(), result)
            return result
        self.set_joints(previous)
        result = MoveResult(
            False, position_error, orientation_error,
            f"out of reach: best IK leaves {position_error * 100:.1f} cm and "
            f"{math.degrees(orientation_error):.1f} deg error",
        )
        self._moves[key] = (None, result)
        return result

    def _bullet_ik(self, tip_target: FloatArray, target: FloatArray,
                   seeds: list[FloatArray]) -> FloatArray:
        """pybullet's IK from each seed in turn: the first solution whose camera pose is within
        the tolerances of ``target``, else the one nearest to it."""
        position = tip_target[:3, 3].tolist()
        orientation = Rotation.from_matrix(tip_target[:3, :3]).as_quat().tolist()  # x, y, z, w
        lower, upper = self.chain.lower, self.chain.upper
        best, best_cost = seeds[0], math.inf
        for seed in seeds:
            self.set_joints(seed)  # the solver starts from the arm's current configuration
            answer = p.calculateInverseKinematics(
                self.body, self.tip, position, orientation, lowerLimits=lower.tolist(),
                upperLimits=upper.tolist(), jointRanges=(upper - lower).tolist(),
                restPoses=seed.tolist(), maxNumIterations=self.config.ik_iterations,
                residualThreshold=1e-5, physicsClientId=self.client)
            q = np.clip(np.asarray(answer, dtype=np.float64)[self._ik_order], lower, upper)
            self.set_joints(q)
            actual = self.camera_pose()
            position_error = float(np.linalg.norm(actual[:3, 3] - target[:3, 3]))
            orientation_error = rotation_angle(actual[:3, :3], target[:3, :3])
            if (position_error <= self.config.position_tolerance
                    and orientation_error <= self.config.orientation_tolerance):
                return q
            cost = position_error + 0.3 * orientation_error  # 1 degree weighs like 5 mm
            if cost < best_cost:
                best, best_cost = q, cost
        return best
