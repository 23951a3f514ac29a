"""Reproducing the paper's experiments: Table I and Fig. 9 (``hypograph experiment``).

The shipped scenarios run with their numbers of tests (60, then 20 each) across worker
processes. Every episode's report is appended to ``episodes.jsonl`` as it finishes, so an
interrupted run resumes where it stopped and every figure can be recomputed from that file. The
Skill-A-only rows come from the same episodes (the state after the first region scan). A failed
episode is recorded with its error and counted apart, never dropped: its row's figures pool the
episodes that ran (none: "—"), the table says how many failed and why, and ``hypograph
experiment`` exits non-zero when every episode failed. The paper's Table I comes from its
Algorithm 2, ``planner="paper"`` (``--planner paper``); the default planner is the
information-gain one (:data:`reasoner.planning.DEFAULT_PLANNER`).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import Future, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from tqdm import tqdm

if TYPE_CHECKING:
    from matplotlib.figure import Figure

from reasoner.errors import HypographError, InputError
from reasoner.planning import DEFAULT_PLANNER, PLANNERS
from reasoner.report import Report
from sim.paper import paper_rows
from sim.scenario import load_scenario, shipped_scenarios

OUTCOMES = ("true", "undetermined", "false", "error")


def run_one(path: str, episode: int, width: int, split_merged: bool = True,
            planner: str = DEFAULT_PLANNER) -> Report:
    """Run one episode in a worker; an exception becomes an error record.

    In a worker of :func:`run_experiment`'s pool the episode runs on the worker's rig
    (:mod:`sim.worker`), with its plant model validated once per worker.
    """
    from sim.run import run_episode

    try:
        return run_episode(path, episode, width=width, split_merged=split_merged, planner=planner)
    except Exception as error:  # recorded and counted, never silently dropped
        scenario = load_scenario(path)
        return {"scenario": scenario.name, "episode": episode, "error": f"{type(error).__name__}: {error}"}


def read_episodes(path: Path) -> dict[tuple[str, int], Report]:
    """The reports in ``episodes.jsonl`` by (scenario, episode); the last line of a key wins."""
    done: dict[tuple[str, int], Report] = {}
    if not path.exists():
        return done
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            report = json.loads(line)
            done[(str(report["scenario"]), int(report["episode"]))] = report
        except (json.JSONDecodeError, KeyError, TypeError, ValueError):
            print(f"hypograph: warning: {path}:{number} is not a report; ignored", file=sys.stderr)
    return done


@dataclass
class Row:
    """One situation's line of Table I."""

    situation: str
    tests: int
    failed: int
    precision_a: float
    precision_ab: float
    recall_a: float
    recall_ab: float
    viewpoints_mean: float
    viewpoints_std: float
    outcomes: dict[str, int]
    seconds_mean: float
    errors: tuple[str, ...] = ()
    """``situation#episode: error`` of each failed episode."""
    travel_mean: float = math.nan
    """Camera travel (m) per episode, mean (NaN for reports written before it was recorded)."""
    cost_mean: float = math.nan
    """Cost (s) per episode: travel at the camera's speed plus a time per viewpoint, mean."""


def _ratio(num: int, den: int, episodes: int) -> float:
    """A percentage pooled over ``episodes`` that ran: NaN if none did (nothing to say), 100 if
    they ran and the denominator is 0 (no detection, so no wrong one)."""
    if not episodes:
        return math.nan
    return 100.0 * num / den if den else 100.0


def summarise(situation: str, reports: Sequence[Report]) -> Row:
    """Pool the detections of the episodes that ran (as the paper's percentages do) into one
    row; failed episodes are counted apart (``failed``, ``outcomes["error"]``)."""
    ok = [r for r in reports if "error" not in r]
    a = [r["after_skill_a"] for r in ok]
    ab = [r["evaluation"] for r in ok]
    views = [float(r["viewpoints"]) for r in ok]
    mean = sum(views) / len(views) if views else math.nan
    std = math.sqrt(sum((v - mean) ** 2 for v in views) / (len(views) - 1)) if len(views) > 1 else 0.0
    outcomes = {k: 0 for k in OUTCOMES}
    for r in reports:
        outcomes["error" if "error" in r else r["evaluation"]["outcome"]] += 1
    return Row(
        situation=situation, tests=len(reports), failed=len(reports) - len(ok),
        precision_a=_ratio(sum(x["correct_detections"] for x in a), sum(x["detections"] for x in a),
                           len(ok)),
        precision_ab=_ratio(sum(x["correct_detections"] for x in ab),
                            sum(x["detections"] for x in ab), len(ok)),
        recall_a=_ratio(sum(x["detected_trusses"] for x in a), sum(x["trusses"] for x in a),
                        len(ok)),
        recall_ab=_ratio(sum(x["detected_trusses"] for x in ab), sum(x["trusses"] for x in ab),
                         len(ok)),
        viewpoints_mean=mean, viewpoints_std=std if views else math.nan, outcomes=outcomes,
        seconds_mean=sum(r["seconds"]["total"] for r in ok) / len(ok) if ok else math.nan,
        errors=tuple(f"{situation}#{r['episode']}: {r['error']}" for r in reports if "error" in r),
        travel_mean=_mean([r.get("camera_travel") for r in ok]),
        cost_mean=_mean([r.get("cost") for r in ok]),
    )


def _mean(values: Sequence[float | None]) -> float:
    """The mean of ``values``; NaN if there is none or one is missing."""
    if not values or any(v is None for v in values):
        return math.nan
    return sum(float(v) for v in values if v is not None) / len(values)


def _fmt(value: float, digits: int = 0) -> str:
    return "—" if math.isnan(value) else f"{value:.{digits}f}"


def table_markdown(rows: Sequence[Row]) -> str:
    """Table I, ours beside the paper's (in brackets), with a note on failed episodes."""
    paper = paper_rows()
    header = ["", *[r.situation for r in rows]]

    def line(label: str, ours: Iterable[str]) -> str:
        return "| " + " | ".join([label, *ours]) + " |"

    def with_paper(r: Row, value: float, key: str, digits: int = 0) -> str:
        theirs = paper.get(r.situation, {}).get(key)
        return _fmt(value, digits) + (f" ({_fmt(theirs, digits)})" if theirs is not None else "")

    out = [line("Situation", header[1:]), "|" + "---|" * len(header),
           line("Nr. of tests", [str(r.tests) + (f" ({r.failed} failed)" if r.failed else "")
                                 for r in rows]),
           line("**Precision** Skill A", [with_paper(r, r.precision_a, "precision_a") for r in rows]),
           line("Skill A&B", [with_paper(r, r.precision_ab, "precision_ab") for r in rows]),
           line("Gain", [with_paper(r, r.precision_ab - r.precision_a, "precision_gain") for r in rows]),
           line("**Recall** Skill A", [with_paper(r, r.recall_a, "recall_a") for r in rows]),
           line("Skill A&B", [with_paper(r, r.recall_ab, "recall_ab") for r in rows]),
           line("Gain", [with_paper(r, r.recall_ab - r.recall_a, "recall_gain") for r in rows]),
           line("**Viewpoints** mean", [with_paper(r, r.viewpoints_mean, "viewpoints_mean", 1)
                                        for r in rows]),
           line("std", [with_paper(r, r.viewpoints_std, "viewpoints_std", 1) for r in rows]),
           line("**Outcome** true", [str(r.outcomes["true"]) for r in rows]),
           line("undetermined", [str(r.outcomes["undetermined"]) for r in rows]),
           line("false", [str(r.outcomes["false"]) for r in rows])]
    failed = [e for r in rows for e in r.errors]
    if failed:
        out.append(line("error (failed to run)", [str(r.outcomes["error"]) for r in rows]))
    note = "\n\nOurs first, the paper's Table I in brackets (percentages; situation 4 is " \
        "qualitative in the paper).\n"
    if failed:
        tests = sum(r.tests for r in rows)
        note += (f"\n**{len(failed)} of {tests} episodes failed to run**: they are counted apart "
                 "(\"failed\", outcome \"error\") and left out of the percentages and viewpoints"
                 + (", so there is no figure (—)" if len(failed) == tests else "")
                 + f". First: {failed[0]} (all in episodes.jsonl).\n")
    return "\n".join(out) + note


def write_outputs(out: Path, rows: Sequence[Row]) -> None:
    """table1.md/.csv, outcomes.csv/.png and viewpoints.png."""
    (out / "table1.md").write_text(table_markdown(rows))
    with (out / "table1.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["situation", "tests", "failed", "precision_a", "precision_ab", "precision_gain",
                    "recall_a", "recall_ab", "recall_gain", "viewpoints_mean", "viewpoints_std"])
        for r in rows:
            w.writerow([r.situation, r.tests, r.failed, f"{r.precision_a:.1f}", f"{r.precision_ab:.1f}",
                        f"{r.precision_ab - r.precision_a:.1f}", f"{r.recall_a:.1f}",
                        f"{r.recall_ab:.1f}", f"{r.recall_ab - r.recall_a:.1f}",
                        f"{r.viewpoints_mean:.2f}", f"{r.viewpoints_std:.2f}"])
    with (out / "outcomes.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["situation", *OUTCOMES])
        for r in rows:
            w.writerow([r.situation, *(r.outcomes[k] for k in OUTCOMES)])
    _plots(out, rows)


def outcome_figure(rows: Sequence[Row]) -> Figure:
    """Fig. 9: per situation, the share of tests concluded true, undetermined or false (and
    failed to run, if any), each part of a bar labelled with its count of tests; the legend
    stands above the axes, where it covers no bar."""
    from matplotlib.figure import Figure

    names = [r.situation for r in rows]
    fig = Figure(figsize=(7, 3.9))
    ax = fig.subplots()
    bottom = [0.0] * len(rows)
    colours = {"true": "#4c9a2a", "undetermined": "#e0a526", "false": "#c0392b", "error": "#555555"}
    for kind in OUTCOMES:
        counts = [r.outcomes[kind] for r in rows]
        share = [100.0 * n / r.tests if r.tests else 0.0 for n, r in zip(counts, rows, strict=True)]
        if kind == "error" and not any(share):
            continue
        bars = ax.bar(names, share, bottom=bottom, label=kind, color=colours[kind])
        for bar, n in zip(bars, counts, strict=True):
            if not n:
                continue
            middle = bar.get_y() + bar.get_height() / 2
            if bar.get_height() >= 4.5:  # the count fits inside its part of the bar
                ax.text(bar.get_x() + bar.get_width() / 2, middle, str(n), ha="center",
                        va="center", fontsize=8, color="black" if kind == "undetermined" else "white")
            else:  # a thin part: its count beside the bar
                ax.text(bar.get_x() + bar.get_width() + 0.04, middle, str(n), ha="left",
                        va="center", fontsize=7, color="black")
        bottom = [b + s for b, s in zip(bottom, share, strict=True)]
    ax.set_xlabel("situation")
    ax.set_ylabel("share of tests (%)")
    ax.set_ylim(0, 100)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=4, fontsize=8, frameon=False)
    fig.suptitle("Conclusion after task execution, in tests (cf. the paper's Fig. 9)", fontsize=10)
    fig.tight_layout()
    return fig


def _plots(out: Path, rows: Sequence[Row]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outcome_figure(rows).savefig(out / "outcomes.png", dpi=120)

    names = [r.situation for r in rows]
    paper = paper_rows()
    fig, ax = plt.subplots(figsize=(7, 3.6))
    x = list(range(len(rows)))
    ax.bar([i - 0.2 for i in x], [r.viewpoints_mean for r in rows], width=0.4,
           yerr=[r.viewpoints_std for r in rows], label="hypograph", color="#2e86c1", capsize=3)
    ax.bar([i + 0.2 for i in x], [paper.get(n, {}).get("viewpoints_mean", math.nan) for n in names],
           width=0.4, yerr=[paper.get(n, {}).get("viewpoints_std", 0.0) for n in names],
           label="paper", color="#aab7b8", capsize=3)
    ax.set_xticks(x, names)
    ax.set_xlabel("situation")
    ax.set_ylabel("viewpoints per test")
    ax.set_title("Viewpoints per situation: mean and standard deviation")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "viewpoints.png", dpi=120)
    plt.close(fig)


def _select(situations: str | None) -> list[tuple[str, Path, int]]:
    found = []
    for path in shipped_scenarios():
        scenario = load_scenario(path)
        found.append((scenario.name, path, scenario.episodes))
    if situations:
        wanted = [s.strip() for s in situations.split(",") if s.strip()]
        known = {name for name, _, _ in found}
        unknown = [w for w in wanted if w not in known]
        if unknown:
            raise InputError(f"unknown situation(s) {', '.join(unknown)} (shipped: {', '.join(sorted(known))})")
        found = [f for f in found if f[0] in wanted]
    return found


def run_experiment(
    out: Path, *, situations: str | None = None, episodes: int | None = None, jobs: int = 2,
    width: int = 320, progress: bool = True, split_merged: bool = True,
    planner: str = DEFAULT_PLANNER, scheduler: str | None = None,
) -> list[Row]:
    """Run (or resume) the experiment into ``out`` and write its tables and figures; the
    episodes run in ``jobs`` local processes, or on the Dask cluster of ``scheduler``."""
    log = out / "episodes.jsonl"
    selected = _select(situations)
    done = read_episodes(log)
    todo = [(name, str(path), i) for name, path, n in selected for i in range(episodes or n)
            if "error" in done.get((name, i), {"error": ""})]
    start = time.perf_counter()
    if todo:
        from sim.parallel import episode_executor  # each worker keeps one rig for its episodes

        with episode_executor(jobs, scheduler) as pool:  # a cluster that is not there: no files
            out.mkdir(parents=True, exist_ok=True)
            with log.open("a") as sink, tqdm(total=len(todo), desc="episodes", unit="ep",
                                             disable=not progress, file=sys.stderr) as bar:
                futures: dict[Future[Report], tuple[str, int]] = {
                    pool.submit(run_one, path, i, width, split_merged, planner): (name, i)
                    for name, path, i in todo}
                for future in as_completed(futures):
                    report = future.result()
                    sink.write(json.dumps(report) + "\n")
                    sink.flush()
                    done[(str(report["scenario"]), int(report["episode"]))] = report
                    bar.set_postfix_str(f"{report['scenario']}#{report['episode']}",
                                        refresh=False)
                    bar.update()
    out.mkdir(parents=True, exist_ok=True)
    rows = [summarise(name, [done[(name, i)] for i in range(episodes or n) if (name, i) in done])
            for name, _, n in selected]
    write_outputs(out, rows)
    (out / "run.json").write_text(json.dumps({
        "episodes_run": len(todo), "seconds": round(time.perf_counter() - start, 1), "jobs": jobs,
        "scheduler": scheduler,
        "width": width, "split_merged": split_merged, "planner": planner}, indent=2))
    return rows


def planners_of(text: str) -> list[str]:
    """The planners of ``--planner`` (comma-separated), each once, in the order given.

    Raises:
        InputError: for a name that is not a planner, or none at all.
    """
    names = list(dict.fromkeys(p.strip() for p in text.split(",") if p.strip()))
    unknown = [p for p in names if p not in PLANNERS]
    if unknown or not names:
        raise InputError(f"--planner {text!r}: choose from {', '.join(PLANNERS)} "
                         "(comma-separated to compare them on the same episodes)")
    return names


def cmd_experiment(args: argparse.Namespace) -> int:
    """``hypograph experiment``: one planner into ``--out``; several, each into its own folder
    under it (the same episodes and seeds), and their comparison beside them."""
    episodes = 3 if args.quick and args.episodes is None else args.episodes
    width = 160 if args.quick and args.width == 320 else args.width
    if episodes is not None and episodes < 1:
        raise InputError("--episodes must be at least 1")
    planners = planners_of(args.planner)
    start = time.perf_counter()
    by_planner: dict[str, list[Row]] = {}
    try:
        for planner in planners:
            folder = Path(args.out) / planner if len(planners) > 1 else Path(args.out)
            by_planner[planner] = run_experiment(
                folder, situations=args.situations, episodes=episodes, jobs=args.jobs,
                width=width, split_merged=not args.design_time_perception, planner=planner,
                scheduler=args.scheduler)
        if len(planners) > 1:
            from sim.comparison import write_comparison

            write_comparison(Path(args.out), by_planner)
    except OSError as error:
        raise HypographError(f"cannot write to {args.out}: {error}") from None
    for planner, rows in by_planner.items():
        if len(planners) > 1:
            print(f"\n## planner {planner}\n")
        print(table_markdown(rows))
    if len(planners) > 1:
        from sim.comparison import comparison_markdown

        print("\n" + comparison_markdown(by_planner))
        print(f"wrote {args.out}/<planner>/ (episodes.jsonl, table1.md, …) and "
              f"{args.out}/planners.md, planners.csv, planners.png "
              f"in {time.perf_counter() - start:.0f} s")
    else:
        print(f"wrote {args.out}/episodes.jsonl, table1.md, table1.csv, outcomes.csv, "
              f"outcomes.png, viewpoints.png in {time.perf_counter() - start:.0f} s")
    rows = [r for rs in by_planner.values() for r in rs]
    failed, tests = [e for r in rows for e in r.errors], sum(r.tests for r in rows)
    if failed and len(failed) == tests:
        print(f"hypograph: error: every episode failed ({tests} of {tests}), so the table has no "
              f"figures (first: {failed[0]})", file=sys.stderr)
        return 1
    if failed:
        print(f"hypograph: warning: {len(failed)} of {tests} episodes failed and are left out of "
              f"the figures (first: {failed[0]})", file=sys.stderr)
    if not args.situations:  # the whole experiment: the revisit scenarios too, their own table
        from sim.revisit import run_revisit_table

        for planner in planners:
            folder = Path(args.out) / planner if len(planners) > 1 else Path(args.out)
            print(f"\nrevisits ({planner}):\n" + run_revisit_table(
                folder, episodes=episodes, jobs=args.jobs, width=width, planner=planner))
    return 0
