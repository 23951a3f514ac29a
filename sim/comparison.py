"""Planners compared on the same episodes (``hypograph experiment --planner paper,infogain``).

Per situation and planner: recall and precision (Skills A and B), the outcomes, viewpoints (mean
and standard deviation), camera travel (m) and seconds per episode; then, over the situations
where the choice of test matters (every situation but :data:`UNPOOLED`, those a region scan
alone settles), how much fewer viewpoints and how much less travel each planner needs than the
first. Written as ``planners.md``, ``planners.csv`` and ``planners.png`` (recall against
viewpoints per situation, one marker per planner).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from sim.experiment import Row

UNPOOLED = ("1", "3.1", "3.2")
"""The paper's situations that a region scan settles alone (no leaf): left out of the pooled
change. Every other situation (2.1, 2.2, 2.3, 3.3, 4 and any new one) is pooled."""


def _f(value: float, digits: int = 1) -> str:
    return "—" if math.isnan(value) else f"{value:.{digits}f}"


def pooled(rows: Sequence[Row]) -> tuple[float, float]:
    """Mean viewpoints and camera travel per episode over the pooled situations' episodes."""
    chosen = [r for r in rows if r.situation not in UNPOOLED and r.tests > r.failed]
    episodes = sum(r.tests - r.failed for r in chosen)
    if not episodes:
        return math.nan, math.nan
    views = sum(r.viewpoints_mean * (r.tests - r.failed) for r in chosen) / episodes
    travel = sum(r.travel_mean * (r.tests - r.failed) for r in chosen) / episodes
    return views, travel


def comparison_markdown(by_planner: Mapping[str, Sequence[Row]]) -> str:
    """The comparison as a Markdown table, and the pooled change against the first planner."""
    lines = ["| situation | planner | tests | recall | precision | true / undet. / false "
             "| viewpoints | travel (m) | s / episode |",
             "|---|---|---|---|---|---|---|---|---|"]
    situations = list(dict.fromkeys(r.situation for rows in by_planner.values() for r in rows))
    for situation in situations:
        for planner, rows in by_planner.items():
            for r in rows:
                if r.situation != situation:
                    continue
                o = r.outcomes
                lines.append(
                    f"| {situation} | {planner} | {r.tests} | {_f(r.recall_ab, 0)} | "
                    f"{_f(r.precision_ab, 0)} | {o['true']} / {o['undetermined']} / {o['false']}"
                    + (f" ({o['error']} failed)" if o["error"] else "")
                    + f" | {_f(r.viewpoints_mean)} ± {_f(r.viewpoints_std)} | "
                    f"{_f(r.travel_mean, 2)} | {_f(r.seconds_mean, 2)} |")
    base_name, base_rows = next(iter(by_planner.items()))
    base_views, base_travel = pooled(base_rows)
    out = "\n".join(lines) + "\n"
    for planner, rows in list(by_planner.items())[1:]:
        views, travel = pooled(rows)
        out += (f"\nOver situations {', '.join(s for s in situations if s not in UNPOOLED)}: "
                f"{planner} {_f(views, 2)} viewpoints and {_f(travel, 2)} m of camera travel per "
                f"episode against {base_name}'s {_f(base_views, 2)} and {_f(base_travel, 2)} m: "
                f"{_f(_change(views, base_views), 1)} % viewpoints, "
                f"{_f(_change(travel, base_travel), 1)} % travel.\n")
    return out


def _change(value: float, base: float) -> float:
    return math.nan if not base or math.isnan(base) else 100.0 * (value - base) / base


def write_comparison(out: Path, by_planner: Mapping[str, Sequence[Row]]) -> None:
    """planners.md, planners.csv and planners.png in ``out``."""
    (out / "planners.md").write_text(comparison_markdown(by_planner))
    with (out / "planners.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["situation", "planner", "tests", "failed", "recall_ab", "precision_ab", "true",
                    "undetermined", "false", "viewpoints_mean", "viewpoints_std", "travel_mean",
                    "cost_mean", "seconds_mean"])
        for planner, rows in by_planner.items():
            for r in rows:
                w.writerow([r.situation, planner, r.tests, r.failed, f"{r.recall_ab:.1f}",
                            f"{r.precision_ab:.1f}", r.outcomes["true"],
                            r.outcomes["undetermined"], r.outcomes["false"],
                            f"{r.viewpoints_mean:.2f}", f"{r.viewpoints_std:.2f}",
                            f"{r.travel_mean:.3f}", f"{r.cost_mean:.2f}", f"{r.seconds_mean:.3f}"])
    _plot(out / "planners.png", by_planner)


def _plot(path: Path, by_planner: Mapping[str, Sequence[Row]]) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4.2))
    ax = fig.subplots()
    markers = ["o", "s", "^", "D"]
    colours = ["#aab7b8", "#2e86c1", "#c0392b", "#4c9a2a"]
    where: dict[str, list[tuple[float, float]]] = {}
    for k, (planner, rows) in enumerate(by_planner.items()):
        xs = [r.viewpoints_mean for r in rows]
        ys = [r.recall_ab for r in rows]
        ax.scatter(xs, ys, marker=markers[k % len(markers)], color=colours[k % len(colours)],
                   s=46, label=planner, zorder=3)
        for r in rows:
            where.setdefault(r.situation, []).append((r.viewpoints_mean, r.recall_ab))
    for situation, points in where.items():
        # an arrow from the first planner's point to each other's, named at the first
        for point in points[1:]:
            ax.annotate("", point, points[0], zorder=1,
                        arrowprops={"arrowstyle": "->", "color": "#999999", "lw": 0.8,
                                    "shrinkA": 4, "shrinkB": 5})
        ax.annotate(situation, points[0], textcoords="offset points", xytext=(5, -3), fontsize=8)
    ax.set_xlabel("viewpoints per episode (mean)")
    ax.set_ylabel("recall, Skills A and B (%)")
    ax.set_title("Recall against viewpoints, per situation: from the first planner to the others",
                 fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
