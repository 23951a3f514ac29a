"""Wall time of one simulated episode per situation, and where it goes.

Runs episodes of the shipped scenarios with ``sim.run.run_episode`` as a worker of
``hypograph experiment`` runs them: one rig for all episodes, reloaded with each plant
(:mod:`sim.worker`), and each plant model validated once (:mod:`reasoner.validation` remembers
it by content, in any process); ``--fresh`` builds a new rig per episode, as a single
``hypograph run`` does. Each episode's wall time is split into setup (scenario, world model
with the ontology, plant model: loaded and validated, or remembered), rig (connecting to
pybullet and loading the arm, or reloading the plant), simulation (moves of the arm, by IK or
to a pose it reached before, and images: rendering RGB-D images with their noise), perception
(tomato detection, tracking, clustering), world-model queries, rules (clingo decisions) and
association (facts, solving, writing the hypotheses); "other" is the rest (ground truth, task
records, the report). A second table times the setup parts alone, new against reused.

    python bench/episode.py [--episodes 3] [--width 320] [--fresh] [--planner paper,infogain]
    python bench/episode.py --quick       # CI smoke: 1 episode of 2 situations, each planner

Each planner (``--planner``, comma-separated; both by default) gets its own table, on the same
episodes, and its own median.

Targets: one episode ≤ 5 s wall on 2 cores; the median episode of Table I ≤ 0.25 s (its situations
weighted by their numbers of tests, as its 200 episodes mix them; the median over the whole
sample, each situation alike, is printed beside it).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

try:
    from sim.run import run_episode
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from sim.run import run_episode

from reasoner.planning import PLANNERS
from reasoner.resources import plant_model_path
from reasoner.validation import model_violations, parse_turtle, require_valid_plant
from reasoner.vocabulary import plant_base
from reasoner.world_model import open_world_model
from sim import worker
from sim.camera import CameraModel
from sim.rig import Rig, RigConfig
from sim.scenario import find_scenario, load_scenario, shipped_scenarios

TABLE_I = ("1", "2.1", "2.2", "2.3", "3.1", "3.2", "3.3", "4")
"""The paper's situations, whose 200 episodes make Table I."""
PARTS = ("setup", "rig", "simulation", "perception", "queries", "rules", "association")
SIMULATION = ("moves", "images")
"""The simulation's parts: moving the arm, rendering (with its noise)."""
MEDIAN_TARGET = 0.25
WALL_TARGET = 5.0


def episode_table(scenarios: list[Path], episodes: int, width: int, planner: str
                  ) -> dict[str, list[float]]:
    """Print the split per situation (medians of its episodes) with ``planner``; return every
    episode's wall, by situation."""
    print("| situation | wall (s) | setup | rig | simulation | moves | images | perception "
          "| queries | rules | association | other | viewpoints | reasoning share |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    walls: dict[str, list[float]] = {}
    for path in scenarios:
        name = load_scenario(path).name
        reports = [run_episode(path, i, width=width, planner=planner) for i in range(episodes)]
        runs = [r["seconds"] for r in reports]
        med = {k: statistics.median(r[k] for r in runs) for k in ("total", *PARTS, *SIMULATION)}
        other = med["total"] - sum(med[k] for k in PARTS)
        reasoning = med["queries"] + med["rules"] + med["association"]
        walls[name] = [r["total"] for r in runs]
        views = statistics.mean(r["viewpoints"] for r in reports)
        ms = {k: f"{med[k] * 1000:.0f} ms" for k in (*PARTS, *SIMULATION)}
        print(f"| {name} | {med['total']:.2f} | {ms['setup']} | {ms['rig']} | "
              f"{med['simulation']:.2f} s | {ms['moves']} | {ms['images']} | "
              f"{med['perception']:.2f} s | {ms['queries']} | "
              f"{ms['rules']} | {ms['association']} | {other * 1000:.0f} ms | {views:.1f} | "
              f"{100 * reasoning / med['total']:.1f} % |")
    return walls


def table_i_median(walls: dict[str, list[float]], tests: dict[str, int]) -> float | None:
    """The median episode of Table I estimated from the sample: each situation of the paper's
    table (1-4) weighted by its number of tests (situation 1 has 60, the others 20), as the
    200 episodes of ``hypograph experiment`` mix them; None if none was run.

    Example: situation 1's episodes count three times each against 2.1's:
        >>> table_i_median({"1": [0.1, 0.2], "2.1": [0.5, 0.6], "5.1": [9.0]},
        ...                {"1": 60, "2.1": 20, "5.1": 20})
        0.2
    """
    weighted = sorted((w, tests[name] / len(ws)) for name, ws in walls.items()
                      if name in TABLE_I for w in ws)
    if not weighted:
        return None
    half, seen = sum(weight for _, weight in weighted) / 2, 0.0
    for wall, weight in weighted:
        seen += weight
        if seen >= half:
            return wall
    return weighted[-1][0]


def _median_ms(action: Callable[[int], object], repeats: int) -> float:
    times = []
    for i in range(repeats):
        start = time.perf_counter()
        action(i)
        times.append(time.perf_counter() - start)
    return 1000 * statistics.median(times)


def setup_table(scenario: Path, width: int, repeats: int) -> None:
    """Print the setup parts of one episode timed alone: what a new episode pays, and what it
    pays in a worker that reuses the rig and remembers the plant model."""
    spec = load_scenario(scenario)
    episodes = [spec.episode(i) for i in range(repeats)]
    camera = CameraModel(width=width, height=width * 3 // 4)
    model = plant_model_path(spec.prior_path or spec.prior)
    base = plant_base(model.stem)
    rig = Rig(episodes[0], RigConfig(camera=camera))
    require_valid_plant(model, base)
    rows = [
        ("scenario: read and sample an episode",
         _median_ms(lambda i: load_scenario(find_scenario(scenario)).episode(i), repeats), None),
        ("world model: open, with the ontology and skills",
         _median_ms(lambda i: open_world_model().close(), repeats), None),
        ("plant model: parse and validate (shapes, coherence)",
         _median_ms(lambda i: model_violations(parse_turtle(model, base), base), repeats),
         _median_ms(lambda i: require_valid_plant(model, base), repeats)),
        ("rig: pybullet world, arm and plant",
         _median_ms(lambda i: Rig(episodes[i], RigConfig(camera=camera)).close(), repeats),
         _median_ms(lambda i: rig.load(episodes[i]), repeats)),
    ]
    rig.close()
    print(f"\nsetup of one episode of {spec.name}, timed alone (median of {repeats}; "
          "reused: a worker's rig reloaded with the plant, the plant model remembered)\n")
    print("| part | new (ms) | reused (ms) |")
    print("|---|---|---|")
    for label, new, reused in rows:
        print(f"| {label} | {new:.1f} | {'—' if reused is None else f'{reused:.1f}'} |")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3, help="episodes per situation")
    parser.add_argument("--width", type=int, default=320, help="image width (height = 3/4)")
    parser.add_argument("--fresh", action="store_true",
                        help="a new rig for every episode, as a single run builds")
    parser.add_argument("--planner", default=",".join(PLANNERS), metavar="P[,P]",
                        help=f"planner(s), comma-separated: {', '.join(PLANNERS)} (default: both)")
    parser.add_argument("--quick", action="store_true", help="1 episode of 2 situations")
    args = parser.parse_args()
    planners = [name.strip() for name in args.planner.split(",")]
    unknown = [name for name in planners if name not in PLANNERS]
    if unknown or not planners:
        parser.error(f"--planner {args.planner}: unknown planner "
                     f"{', '.join(unknown) or '(none)'} (known: {', '.join(PLANNERS)})")
    scenarios = shipped_scenarios()
    episodes = args.episodes
    if args.quick:
        scenarios = [p for p in scenarios if p.stem in ("situation_1", "situation_2_1")]
        episodes = 1
    if not args.fresh:
        worker.start()
    mode = "a new rig per episode" if args.fresh else "a worker's rig and plant models reused"
    load = os.getloadavg()[0]
    print(f"{episodes} episode(s) per situation, {args.width}×{args.width * 3 // 4} images, "
          f"{mode}; load average {load:.2f} at the start\n")
    walls = {}
    for planner in planners:
        print(f"planner {planner}\n")
        walls[planner] = episode_table(scenarios, episodes, args.width, planner)
        print()
    setup_table(scenarios[0], args.width, 3 if args.quick else 10)
    print(f"\nload average {os.getloadavg()[0]:.2f} at the end (1 minute)")
    tests = {load_scenario(p).name: load_scenario(p).episodes for p in scenarios}
    worst = max(max(w) for by in walls.values() for w in by.values())
    for planner, by_situation in walls.items():
        every = [w for ws in by_situation.values() for w in ws]
        print(f"\n{planner}: median episode {statistics.median(every):.2f} s over the sample "
              f"(each situation alike), slowest {max(every):.2f} s")
        median = table_i_median(by_situation, tests)
        if median is None:
            continue
        # the target is Table I's: its 200 episodes, situation 1 three times as many as each other
        print(f"{'PASS' if median <= MEDIAN_TARGET else 'FAIL'}: median episode of Table I ≤ "
              f"{MEDIAN_TARGET} s with {planner} (median {median:.2f} s, each situation weighted "
              f"by its number of tests)")
    print(f"{'PASS' if worst <= WALL_TARGET else 'FAIL'}: one episode ≤ {WALL_TARGET:.0f} s wall "
          f"(slowest {worst:.2f} s)")
    return 0 if worst <= WALL_TARGET else 1


if __name__ == "__main__":
    sys.exit(main())
