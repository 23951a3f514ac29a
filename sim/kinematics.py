"""Forward and inverse kinematics of a serial arm, read from its URDF.

:class:`SerialChain` reads the joint chain (names, axes, limits) from the URDF once; the arm
takes its joint limits from it. Its damped-least-squares IK with deterministic restarts, in
numpy, is the alternative to pybullet's own solver (``sim.robot.ArmConfig.ik = "dls"``):
``bench/ik.py`` finds both reach the same 99 of 120 camera poses, pybullet's about 5 times as
fast, so the arm uses pybullet's. :mod:`sim.robot` checks every answer against pybullet's forward
kinematics, so a wrong solution can only cause a reported "unreachable", never a faked move.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

FloatArray = npt.NDArray[np.float64]


def rpy_matrix(roll: float, pitch: float, yaw: float) -> FloatArray:
    """Rotation matrix of URDF fixed-axis roll, pitch, yaw (``Rz(yaw) Ry(pitch) Rx(roll)``)."""
    return np.asarray(Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix(), dtype=np.float64)


def axis_angle_matrix(axis: FloatArray, angle: float) -> FloatArray:
    """Rotation matrix of ``angle`` radians about the unit vector ``axis``."""
    return np.asarray(Rotation.from_rotvec(np.asarray(axis, dtype=np.float64) * angle)
                      .as_matrix(), dtype=np.float64)


def rotation_vector(rotation: FloatArray) -> FloatArray:
    """The axis-angle vector (axis times angle) of a rotation matrix."""
    return np.asarray(Rotation.from_matrix(rotation).as_rotvec(), dtype=np.float64)


def rotation_angle(a: FloatArray, b: FloatArray) -> float:
    """The angle in radians of the rotation that takes orientation ``b`` to ``a``."""
    return float(Rotation.from_matrix(a @ b.T).magnitude())


@dataclass(frozen=True)
class Joint:
    """One joint of the chain: its fixed origin in the parent link, axis and limits."""

    name: str
    origin: FloatArray
    axis: FloatArray
    movable: bool
    lower: float
    upper: float


@dataclass(frozen=True)
class IKSolution:
    """The best joint configuration found and the pose error it leaves."""

    joints: FloatArray
    position_error: float
    orientation_error: float


class SerialChain:
    """The joints from a URDF's base link to one tip link, with FK and IK in numpy.

    Args:
        urdf: path of the URDF file.
        tip: name of the link whose pose is controlled.
        base: 4x4 pose of the URDF base link in the world (the pedestal top).
    """

    def __init__(self, urdf: Path, tip: str, base: FloatArray) -> None:
        root = ET.parse(urdf).getroot()
        by_child = {j.find("child").get("link"): j for j in root.iter("joint")}  # type: ignore[union-attr]
        chain: list[Joint] = []
        link = tip
        while link in by_child:
            element = by_child[link]
            chain.append(_joint(element))
            link = element.find("parent").get("link")  # type: ignore[union-attr,assignment]
        self.joints = tuple(reversed(chain))
        self.base = np.asarray(base, dtype=np.float64)
        movable = [j for j in self.joints if j.movable]
        self.lower = np.array([j.lower for j in movable])
        self.upper = np.array([j.upper for j in movable])
        self.names = tuple(j.name for j in movable)
        self._axes = np.array([j.axis for j in movable])

    @property
    def dof(self) -> int:
        """Number of movable joints."""
        return len(self.names)

    def forward(self, q: FloatArray) -> FloatArray:
        """Pose (4x4) of the tip link in the world for joint values ``q``."""
        return self._forward(q)[0]

    def _forward(self, q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        pose = self.base.copy()
        axes: list[FloatArray] = []
        origins: list[FloatArray] = []
        turns = iter(Rotation.from_rotvec(self._axes * np.asarray(q)[:, None]).as_matrix())
        for joint in self.joints:
            pose = pose @ joint.origin
            if joint.movable:
                axes.append(pose[:3, :3] @ joint.axis)
                origins.append(pose[:3, 3].copy())
                step = np.eye(4)
                step[:3, :3] = next(turns)
                pose = pose @ step
        return pose, np.array(axes), np.array(origins)

    def jacobian(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Tip pose and the 6xN geometric Jacobian (linear rows first) at ``q``."""
        pose, axes, origins = self._forward(q)
        linear = np.cross(axes, pose[:3, 3] - origins).T
        return pose, np.vstack([linear, axes.T])

    def solve(
        self,
        target: FloatArray,
        seeds: list[FloatArray],
        *,
        iterations: int = 150,
        damping: float = 0.04,
    ) -> IKSolution:
        """Joint values that bring the tip to the 4x4 ``target`` pose, best over the seeds.

        Damped least squares with joint limits enforced by clipping; stops at the first seed
        that converges to 0.1 mm and 0.05 degrees.
        """
        best: IKSolution | None = None
        for seed in seeds:
            solution = self._descend(target, np.clip(seed, self.lower, self.upper), iterations,
                                     damping)
            if best is None or _cost(solution) < _cost(best):
                best = solution
            if best.position_error < 1e-4 and best.orientation_error < np.radians(0.05):
                break
        assert best is not None, "solve() needs at least one seed"
        return best

    def _descend(
        self, target: FloatArray, q: FloatArray, iterations: int, damping: float
    ) -> IKSolution:
        best_norm = np.inf
        stalled = 0
        for _ in range(iterations):
            pose, jac = self.jacobian(q)
            error = np.concatenate(
                [target[:3, 3] - pose[:3, 3], rotation_vector(target[:3, :3] @ pose[:3, :3].T)]
            )
            norm = float(np.linalg.norm(error[:3]) + 0.1 * np.linalg.norm(error[3:]))
            if norm < 1e-5:
                break
            if norm < best_norm * 0.999:
                best_norm, stalled = norm, 0
            else:
                stalled += 1
                if stalled > 15:
                    break
            step = self._step(q, jac, error, damping)
            q = np.clip(q + step, self.lower, self.upper)
        pose = self.forward(q)
        return IKSolution(
            joints=q,
            position_error=float(np.linalg.norm(target[:3, 3] - pose[:3, 3])),
            orientation_error=rotation_angle(target[:3, :3], pose[:3, :3]),
        )

    def _step(self, q: FloatArray, jac: FloatArray, error: FloatArray, damping: float
              ) -> FloatArray:
        # Damped least squares; a joint at its limit that the step would push further out is
        # frozen and the step recomputed without it (a small active-set method).
        free = np.ones(self.dof, dtype=bool)
        step = np.zeros(self.dof)
        for _ in range(self.dof):
            j = jac[:, free]
            step = np.zeros(self.dof)
            step[free] = j.T @ np.linalg.solve(j @ j.T + damping**2 * np.eye(6), error)
            blocked = free & (((q <= self.lower + 1e-9) & (step < 0))
                              | ((q >= self.upper - 1e-9) & (step > 0)))
            if not blocked.any():
                break
            free &= ~blocked
        norm = float(np.linalg.norm(step))
        if norm > 0.4:
            step *= 0.4 / norm
        return step


def _cost(solution: IKSolution) -> float:
    # One degree of orientation error weighs like 5 mm of position error.
    return solution.position_error + 0.3 * solution.orientation_error


def _joint(element: ET.Element) -> Joint:
    origin = np.eye(4)
    tag = element.find("origin")
    if tag is not None:
        xyz = [float(v) for v in tag.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in tag.get("rpy", "0 0 0").split()]
        origin[:3, :3] = rpy_matrix(*rpy)
        origin[:3, 3] = xyz
    kind = element.get("type", "fixed")
    axis_tag = element.find("axis")
    axis = np.array([float(v) for v in (axis_tag.get("xyz", "1 0 0") if axis_tag is not None
                                        else "1 0 0").split()])
    limit = element.find("limit")
    lower = float(limit.get("lower", -np.pi)) if limit is not None else -np.pi
    upper = float(limit.get("upper", np.pi)) if limit is not None else np.pi
    if kind == "continuous":
        lower, upper = -np.pi, np.pi
    return Joint(
        name=element.get("name", ""),
        origin=origin,
        axis=axis / (np.linalg.norm(axis) or 1.0),
        movable=kind in ("revolute", "continuous"),
        lower=lower,
        upper=upper,
    )
