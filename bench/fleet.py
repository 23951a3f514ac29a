"""Several robots on one row: throughput with 1 and with 2 robots, writes, decision latency.

Runs ``hypograph row``'s job (:func:`sim.fleet.run_fleet`) on the same row and episode with one
robot and then with two, each run on its own ``oxigraph serve`` started for it, and prints one
line per run (plants per minute, outcomes, lost and duplicated writes, decision latency over
HTTP) and the throughput ratio. The machine's load average before each run and the cores the
run used on average (CPU seconds of the robots and the server over the wall time) are printed
beside: the robots are CPU-bound (rendering), so other work on the machine lowers the ratio.

    python bench/fleet.py [--row sim/scenarios/rows/row_20.toml] [--width 320] [--robots 1,2]
                          [--repeat N] [--dask]
    python bench/fleet.py --quick                 # CI smoke: the 6-plant row, small images

On a machine other jobs share, ``--repeat N`` runs the robot counts in turn N times and takes
each count's fastest run for the ratio (the run least slowed by the others).

``--dask`` runs every robot count a second time with the robots as tasks on a Dask
``LocalCluster`` of this machine (``hypograph row --scheduler``: one single-threaded worker
process per robot of the largest count, started once before the runs), so the two can be
compared: time, plants per minute, outcomes. The workers' CPU time is counted in the cores used.

Targets: 2 robots ≥ 1.6× the throughput of 1 on 2 cores; zero lost or duplicated writes.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import resource
import sys
from pathlib import Path
from typing import Any

try:
    from sim.fleet import FleetOptions, run_fleet
except ImportError:  # run from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from sim.fleet import FleetOptions, run_fleet

from reasoner.planning import DEFAULT_PLANNER, PLANNERS
from sim.row_report import row_report
from sim.row_scenario import RowScenario, load_row

ROWS = Path(__file__).resolve().parents[1] / "sim" / "scenarios" / "rows"
TARGET_RATIO = 1.6


def _children_cpu() -> float:
    """CPU seconds of this process's finished children (the robots, the server)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _live_children_cpu() -> float:
    """CPU seconds so far of this process's live descendants (the Dask workers, which outlive
    each run, so their time is not in the finished children's)."""
    import psutil

    total = 0.0
    for child in psutil.Process().children(recursive=True):
        try:
            times = child.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += times.user + times.system
    return total


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--row", default=str(ROWS / "row_20.toml"))
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--episode", type=int, default=0)
    parser.add_argument("--planner", choices=PLANNERS, default=DEFAULT_PLANNER)
    parser.add_argument("--robots", default="1,2", help="robot counts to run, comma-separated")
    parser.add_argument("--repeat", type=int, default=1, help="runs of each robot count")
    parser.add_argument("--quick", action="store_true", help="the 6-plant row, 160 px wide")
    parser.add_argument("--dask", action="store_true",
                        help="also run each robot count on a Dask LocalCluster of this machine")
    args = parser.parse_args(argv)
    if args.quick:
        args.row, args.width = str(ROWS / "row_6.toml"), 160
    row = load_row(args.row)
    options = FleetOptions(episode=args.episode, width=args.width, planner=args.planner)
    print(f"row {row.name}, episode {args.episode}: {len(row.plants)} plants, {args.width} px, "
          f"planner {args.planner}, {os.cpu_count()} cores\n")
    print("| robots | where | s | plants/min | true % | lost | duplicated | decisions "
          "| latency median ms | p95 ms | load before | cores used |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    counts = [int(n) for n in args.robots.split(",")]
    with contextlib.ExitStack() as stack:
        places: dict[str, str | None] = {"local": None}
        if args.dask:
            from distributed import LocalCluster

            cluster = stack.enter_context(LocalCluster(  # type: ignore[no-untyped-call]
                n_workers=max(counts), threads_per_worker=1, processes=True,
                dashboard_address=None))
            places["dask"] = cluster.scheduler_address
        throughput, outcomes, clean = _runs(row, options, counts * args.repeat, places)
    print(f"\nwrites: {'PASS' if clean else 'FAIL'} (zero lost or duplicated)")
    best = " (the fastest run of each)" if args.repeat > 1 else ""
    for where in places:
        if (where, 1) in throughput and (where, 2) in throughput:
            ratio = throughput[where, 2] / throughput[where, 1]
            verdict = "PASS" if ratio >= TARGET_RATIO else "FAIL"
            print(f"throughput {where}, 2 robots against 1{best}: {ratio:.2f}x ({verdict}: "
                  f"target {TARGET_RATIO}x on 2 cores)")
    for robots in counts:
        if ("dask", robots) in throughput:
            speed = throughput["dask", robots] / throughput["local", robots]
            print(f"{robots} robot(s), Dask against local: {speed:.2f}x the throughput; "
                  + _differences(outcomes["local", robots] | outcomes["dask", robots]))
    return 0 if clean else 1


def _differences(runs: set[tuple[Any, ...]]) -> str:
    """Which plants' (status, outcome, viewpoints) differ between runs, and how."""
    seen: dict[str, set[tuple[Any, ...]]] = {}
    for run in runs:
        for plant, *result in run:
            seen.setdefault(plant, set()).add(tuple(result))
    differ = {plant: results for plant, results in seen.items() if len(results) > 1}
    if not differ:
        return "every plant's status, outcome and viewpoints the same in every run"
    return "differing between runs: " + "; ".join(
        f"{plant} " + " or ".join("/".join(map(str, r)) for r in sorted(results, key=str))
        for plant, results in sorted(differ.items()))


def _runs(row: RowScenario, options: FleetOptions, counts: list[int],
          places: dict[str, str | None]
          ) -> tuple[dict[tuple[str, int], float], dict[tuple[str, int], set[tuple[Any, ...]]], bool]:
    """Run each robot count in each place (local processes, a Dask scheduler) in turn and print
    a line per run: the best throughput of each, the outcomes per plant of every run, and
    whether every run's writes were clean."""
    throughput: dict[tuple[str, int], float] = {}
    outcomes: dict[tuple[str, int], set[tuple[Any, ...]]] = {}
    clean = True
    for robots in counts:
        for where, scheduler in places.items():
            load = os.getloadavg()[0]
            before = _children_cpu() + (_live_children_cpu() if scheduler else 0.0)
            report = row_report(run_fleet(row, robots, None, options, scheduler=scheduler))
            used = _children_cpu() + (_live_children_cpu() if scheduler else 0.0) - before
            cores = used / report["throughput"]["seconds"]
            t, w, lat = report["totals"], report["writes"], report["decision_latency"]
            key = (where, robots)
            throughput[key] = max(throughput.get(key, 0.0),
                                  report["throughput"]["plants_per_minute"])
            outcomes.setdefault(key, set()).add(tuple(
                (p["plant"], p["status"], p["outcome"], p["viewpoints"]) for p in report["plants"]))
            clean = clean and w["lost"] == w["duplicated"] == 0
            print(f"| {robots} | {where} | {report['throughput']['seconds']} "
                  f"| {report['throughput']['plants_per_minute']} "
                  f"| {t['true_percent']} | {w['lost']} | {w['duplicated']} | {lat['decisions']} "
                  f"| {lat['median_ms']} | {lat['p95_ms']} | {load:.1f} | {cores:.2f} |",
                  flush=True)
    return throughput, outcomes, clean


if __name__ == "__main__":
    sys.exit(main())
