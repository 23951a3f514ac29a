"""Inverse kinematics of the camera arm: pybullet's own solver against the damped-least-squares
one of ``sim.kinematics``, on the same camera poses.

Each pose is a viewpoint as the skills ask for them: the camera 0.30-0.55 m from the stem of the
mock-up plant (1 m ahead of the robot), up to 52 degrees to either side, 0.1-1.35 m high,
looking at the stem. A pose counts as reached only if pybullet's forward kinematics puts the
camera within the arm's tolerances (1 cm, 3 degrees): ``sim.robot.Arm.move_camera`` checks
every solution so, whichever solver made it.

    python bench/ik.py            # 120 poses, the table for the README
    python bench/ik.py --quick    # CI smoke: 20 poses
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

try:
    from sim.bullet import p
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from sim.bullet import p

from sim.robot import Arm, ArmConfig

STEM = (0.95, 0.0)
SOLVERS = ("pybullet", "dls")
Point = tuple[float, float, float]
Pose = tuple[Point, Point]  # camera position, the point it looks at


def camera_poses(count: int, seed: int = 7) -> list[Pose]:
    """``count`` (position, look-at) pairs around the stem, the same for every solver."""
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(count):
        height = float(rng.uniform(0.2, 1.25))
        distance = float(rng.uniform(0.30, 0.55))
        side = float(rng.uniform(-0.9, 0.9))
        position = (STEM[0] - distance * math.cos(side), STEM[1] + distance * math.sin(side),
                    height + float(rng.uniform(-0.1, 0.1)))
        poses.append((position, (STEM[0], STEM[1], height)))
    return poses


def run(solver: str, poses: list[Pose]) -> tuple[list[bool], list[float]]:
    """Which poses the solver reached, and the seconds each move took."""
    client = p.connect(p.DIRECT)
    try:
        arm = Arm(client, ArmConfig(ik=solver))
        reached: list[bool] = []
        seconds: list[float] = []
        for position, look_at in poses:
            start = time.perf_counter()
            reached.append(arm.move_camera(position, look_at).reached)
            seconds.append(time.perf_counter() - start)
        return reached, seconds
    finally:
        p.disconnect(client)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=120, help="camera poses to solve")
    parser.add_argument("--quick", action="store_true", help="20 poses")
    args = parser.parse_args()
    poses = camera_poses(20 if args.quick else args.poses)
    results = {solver: run(solver, poses) for solver in SOLVERS}
    print(f"{len(poses)} camera poses, reached = within 1 cm and 3 deg by pybullet's forward "
          "kinematics\n")
    print("| solver | poses reached | ms per pose (mean) | ms per pose (median) |")
    print("|---|---:|---:|---:|")
    for solver, (reached, seconds) in results.items():
        print(f"| {solver} | {sum(reached)} / {len(poses)} | {1000 * statistics.mean(seconds):.1f} "
              f"| {1000 * statistics.median(seconds):.1f} |")
    (fast, _), (slow, _) = results["pybullet"], results["dls"]
    only = [sum(a and not b for a, b in zip(x, y, strict=True)) for x, y in ((fast, slow), (slow, fast))]
    ratio = statistics.mean(results["dls"][1]) / statistics.mean(results["pybullet"][1])
    print(f"\npybullet reaches {only[0]} pose(s) dls does not, dls {only[1]} that pybullet does "
          f"not; pybullet is {ratio:.1f}x as fast")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
