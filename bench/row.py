"""A greenhouse row worked plant after plant by one robot: outcomes, wrong-plant conclusions, time.

Runs :func:`sim.row.run_row` (one visit per plant, in row order, on one in-memory world model,
one rig reused across the visits as a worker of an experiment reuses it) and scores every
plant's task. A wrong-plant conclusion is a concluded truss position within 6 cm of a truss of
another plant and of none of the worked plant's: a neighbour's truss taken for one's own. The
hand-overs count the detections handed to a neighbour and the neighbours' tasks that concluded
a truss at a detection they took in.

    python bench/row.py [--row sim/scenarios/rows/row_20.toml] [--width 320] [--json FILE]
                        [--store PATH]
    python bench/row.py --quick                  # CI smoke: the 6-plant row, small images

Targets (one robot, sequentially): outcome true ≥ 95 % of the plants, zero wrong-plant
conclusions.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path
from typing import Any

try:
    from sim.row import load_row, run_row, sample_row
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from sim.row import load_row, run_row, sample_row

from reasoner.planning import DEFAULT_PLANNER, PLANNERS
from reasoner.world_model import WorldModel
from sim import worker
from sim.row import RowEpisode
from sim.scoring import CORRECT_DISTANCE

ROWS = Path(__file__).resolve().parents[1] / "sim" / "scenarios" / "rows"


def wrong_plant(report: dict[str, Any], sampled: RowEpisode) -> int:
    """Concluded trusses of ``report``'s plant that are a neighbour's truss."""
    if not report["conclusion"]:
        return 0
    scene = sampled.visit(sampled.position(report["plant"]))
    own = [t.center for t in scene.trusses if t.plant is None]
    theirs = [t.center for t in scene.trusses if t.plant is not None]
    return sum(1 for p in report["conclusion"]["trusses"].values()
               if any(math.dist(p, c) <= CORRECT_DISTANCE for c in theirs)
               and not any(math.dist(p, c) <= CORRECT_DISTANCE for c in own))


def used_evidence(report: dict[str, Any]) -> int:
    """Trusses ``report``'s conclusion anchors at a detection its task took in."""
    if not report["conclusion"]:
        return 0
    taken = {d["id"]: d["position"] for d in report["detections"]
             if d["id"] in set(report["evidence_taken"])}
    return sum(1 for p in report["conclusion"]["trusses"].values() if p in taken.values())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--row", default=str(ROWS / "row_20.toml"))
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--episode", type=int, default=0)
    parser.add_argument("--planner", choices=PLANNERS, default=DEFAULT_PLANNER)
    parser.add_argument("--json", help="write the plants' reports to this file (JSON lines)")
    parser.add_argument("--store", help="keep the world model in this on-disk store (for "
                                        "hypograph query --store) instead of in memory")
    parser.add_argument("--no-evidence", action="store_true",
                        help="hand no evidence over: each plant worked as if alone with strangers")
    parser.add_argument("--quick", action="store_true", help="the 6-plant row, 160 px wide")
    args = parser.parse_args(argv)
    if args.quick:
        args.row, args.width = str(ROWS / "row_6.toml"), 160
    row = load_row(args.row)
    worker.start()  # one rig for every visit, reloaded with each scene
    start = time.perf_counter()
    with WorldModel(path=args.store) as wm:
        reports = run_row(wm, row, episode=args.episode, width=args.width, planner=args.planner,
                          evidence=not args.no_evidence)
    seconds = time.perf_counter() - start
    sampled = sample_row(row, args.episode)
    print(f"row {row.name}, episode {args.episode}: {len(reports)} plants, one robot, "
          f"{args.width} px, planner {args.planner}"
          f"{', no evidence handed over' if args.no_evidence else ''}\n")
    print("| plant | prior | outcome | viewpoints | detections | handed over | taken in "
          "| concluded from evidence | wrong-plant | s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    wrong = used = 0
    for report, plant in zip(reports, row.plants, strict=True):
        w, u = wrong_plant(report, sampled), used_evidence(report)
        wrong, used = wrong + w, used + u
        print(f"| {plant.name} | {plant.prior} | {report['evaluation']['outcome']} "
              f"| {report['viewpoints']} | {len(report['detections'])} "
              f"| {len(report['neighbour_evidence'])} | {len(report['evidence_taken'])} | {u} "
              f"| {w} | {report['seconds']['total']:.2f} |")
    outcomes = [r["evaluation"]["outcome"] for r in reports]
    true = outcomes.count("true")
    print(f"\noutcomes: {true} true ({100 * true / len(reports):.0f} %), "
          f"{outcomes.count('undetermined')} undetermined, {outcomes.count('false')} false; "
          f"wrong-plant conclusions: {wrong}; handed over: "
          f"{sum(len(r['neighbour_evidence']) for r in reports)}, concluded from evidence: "
          f"{used}; viewpoints {sum(r['viewpoints'] for r in reports)} "
          f"(mean {statistics.mean(r['viewpoints'] for r in reports):.1f}); "
          f"{seconds:.1f} s ({60 * len(reports) / seconds:.1f} plants per minute)")
    if args.json:
        Path(args.json).write_text("".join(json.dumps(r) + "\n" for r in reports),
                                   encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
