"""Several robots on one row: throughput with 1 and with 2 robots, writes, decision latency.

Runs ``hypograph row``'s job (:func:`sim.fleet.run_fleet`) on the same row and episode with one
robot and then with two, each run on its own ``oxigraph serve`` started for it, and prints one
line per run (plants per minute, outcomes, lost and duplicated writes, decision latency over
HTTP) and the throughput ratio. The machine's load average before each run and the cores the
run used on average (CPU seconds of the robots and the server over the wall time) are printed
beside: the robots are CPU-bound (rendering), so other work on the machine lowers the ratio.

    python bench/fleet.py [--row sim/scenarios/rows/row_20.toml] [--width 320] [--robots 1,2]
                          [--repeat N]
    python bench/fleet.py --quick                 # CI smoke: the 6-plant row, small images

On a machine other jobs share, ``--repeat N`` runs the robot counts in turn N times and takes
each count's fastest run for the ratio (the run least slowed by the others).

Targets: 2 robots ≥ 1.6× the throughput of 1 on 2 cores; zero lost or duplicated writes.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
from pathlib import Path

try:
    from sim.fleet import FleetOptions, run_fleet
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from sim.fleet import FleetOptions, run_fleet

from sim.row_report import row_report
from sim.row_scenario import load_row

ROWS = Path(__file__).resolve().parents[1] / "sim" / "scenarios" / "rows"
TARGET_RATIO = 1.6


def _children_cpu() -> float:
    """CPU seconds of this process's finished children (the robots, the server)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--row", default=str(ROWS / "row_20.toml"))
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--episode", type=int, default=0)
    parser.add_argument("--planner", default="paper")
    parser.add_argument("--robots", default="1,2", help="robot counts to run, comma-separated")
    parser.add_argument("--repeat", type=int, default=1, help="runs of each robot count")
    parser.add_argument("--quick", action="store_true", help="the 6-plant row, 160 px wide")
    args = parser.parse_args(argv)
    if args.quick:
        args.row, args.width = str(ROWS / "row_6.toml"), 160
    row = load_row(args.row)
    options = FleetOptions(episode=args.episode, width=args.width, planner=args.planner)
    print(f"row {row.name}, episode {args.episode}: {len(row.plants)} plants, {args.width} px, "
          f"planner {args.planner}, {os.cpu_count()} cores\n")
    print("| robots | s | plants/min | true % | lost | duplicated | decisions "
          "| latency median ms | p95 ms | load before | cores used |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    throughput: dict[int, float] = {}
    clean = True
    counts = [int(n) for n in args.robots.split(",")] * args.repeat
    for robots in counts:
        load = os.getloadavg()[0]
        before = _children_cpu()
        report = row_report(run_fleet(row, robots, None, options))
        cores = (_children_cpu() - before) / report["throughput"]["seconds"]
        t, w, lat = report["totals"], report["writes"], report["decision_latency"]
        throughput[robots] = max(throughput.get(robots, 0.0),
                                 report["throughput"]["plants_per_minute"])
        clean = clean and w["lost"] == w["duplicated"] == 0
        print(f"| {robots} | {report['throughput']['seconds']} "
              f"| {report['throughput']['plants_per_minute']} "
              f"| {t['true_percent']} | {w['lost']} | {w['duplicated']} | {lat['decisions']} "
              f"| {lat['median_ms']} | {lat['p95_ms']} | {load:.1f} | {cores:.2f} |")
    print(f"\nwrites: {'PASS' if clean else 'FAIL'} (zero lost or duplicated)")
    if 1 in throughput and 2 in throughput:
        ratio = throughput[2] / throughput[1]
        verdict = "PASS" if ratio >= TARGET_RATIO else "FAIL"
        best = " (the fastest run of each)" if args.repeat > 1 else ""
        print(f"throughput, 2 robots against 1{best}: {ratio:.2f}x ({verdict}: target "
              f"{TARGET_RATIO}x on 2 cores)")
    return 0 if clean else 1


if __name__ == "__main__":
    sys.exit(main())
