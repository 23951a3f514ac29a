"""Wall time of one simulated episode per situation, and where it goes.

Runs episodes of the shipped scenarios with ``sim.run.run_episode`` and splits each
episode's wall time into simulation (moving the arm by IK and rendering RGB-D images), perception
(tomato detection, tracking, clustering), world-model queries, rules (clingo decisions), and
association (facts, solving, writing the hypotheses); "other" is setup (loading and validating
the plant model, building the pybullet scene) and the report.

    python bench/episode.py [--episodes 3] [--width 320]     # the table for the README
    python bench/episode.py --quick                          # CI smoke: 1 episode, 2 situations

Target: one episode ≤ 5 s wall on 2 cores, reasoning a small share of it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

try:
    from sim.run import run_episode
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from sim.run import run_episode

from sim.scenario import load_scenario, shipped_scenarios

PARTS = ("simulation", "perception", "queries", "rules", "association")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3, help="episodes per situation")
    parser.add_argument("--width", type=int, default=320, help="image width (height = 3/4)")
    parser.add_argument("--quick", action="store_true", help="1 episode of 2 situations")
    args = parser.parse_args()
    scenarios = shipped_scenarios()
    episodes = args.episodes
    if args.quick:
        scenarios = [p for p in scenarios if p.stem in ("situation_1", "situation_2_1")]
        episodes = 1
    print(f"{episodes} episode(s) per situation, {args.width}×{args.width * 3 // 4} images\n")
    print("| situation | wall (s) | simulation | perception | queries | rules | association "
          "| other | viewpoints | reasoning share |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    walls: list[float] = []
    shares: list[float] = []
    for path in scenarios:
        name = load_scenario(path).name
        reports = [run_episode(path, i, width=args.width) for i in range(episodes)]
        runs = [r["seconds"] for r in reports]
        med = {k: statistics.median(r[k] for r in runs) for k in ("total", *PARTS)}
        other = med["total"] - sum(med[k] for k in PARTS)
        reasoning = med["queries"] + med["rules"] + med["association"]
        walls += [r["total"] for r in runs]
        shares.append(reasoning / med["total"])
        views = statistics.mean(r["viewpoints"] for r in reports)
        print(f"| {name} | {med['total']:.2f} | {med['simulation']:.2f} s | "
              f"{med['perception']:.2f} s | {med['queries'] * 1000:.0f} ms | "
              f"{med['rules'] * 1000:.0f} ms | {med['association'] * 1000:.0f} ms | "
              f"{other:.2f} s | {views:.1f} | {100 * reasoning / med['total']:.1f} % |")
    worst = max(walls)
    print(f"\nmedian episode {statistics.median(walls):.2f} s, slowest {worst:.2f} s; "
          f"reasoning (queries + rules + association) {100 * max(shares):.1f} % at most")
    print(f"{'PASS' if worst <= 5.0 else 'FAIL'}: one episode ≤ 5 s wall (slowest {worst:.2f} s)")
    return 0 if worst <= 5.0 else 1


if __name__ == "__main__":
    sys.exit(main())
