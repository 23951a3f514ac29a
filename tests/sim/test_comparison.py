"""Planners compared on the same episodes: the pooled change, the table, the files."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from reasoner.errors import InputError
from sim.comparison import comparison_markdown, pooled, write_comparison
from sim.experiment import Row, planners_of


def _row(situation: str, views: float, travel: float, tests: int = 20, true: int = 20) -> Row:
    return Row(situation=situation, tests=tests, failed=0, precision_a=100.0, precision_ab=100.0,
               recall_a=67.0, recall_ab=100.0, viewpoints_mean=views, viewpoints_std=0.5,
               outcomes={"true": true, "undetermined": tests - true, "false": 0, "error": 0},
               seconds_mean=0.4, travel_mean=travel, cost_mean=views * 0.5 + travel * 4)


PAPER = [_row("1", 4.0, 0.6), _row("2.1", 6.0, 1.8), _row("2.3", 8.0, 3.0, tests=10)]
INFOGAIN = [_row("1", 3.0, 0.5), _row("2.1", 4.0, 1.0), _row("2.3", 5.0, 1.0, tests=10, true=9)]


def test_pooling_weights_situations_by_their_episodes_and_leaves_out_the_scan_only_ones() -> None:
    views, travel = pooled(PAPER)
    # situation 1 is left out; 2.1 has 20 episodes and 2.3 ten
    assert views == pytest.approx((6.0 * 20 + 8.0 * 10) / 30)
    assert travel == pytest.approx((1.8 * 20 + 3.0 * 10) / 30)
    assert all(math.isnan(v) for v in pooled([_row("1", 4.0, 0.6)]))


def test_the_table_has_a_line_per_situation_and_planner_and_the_change() -> None:
    text = comparison_markdown({"paper": PAPER, "infogain": INFOGAIN})
    assert "| 2.3 | infogain | 10 | 100 | 100 | 9 / 1 / 0 | 5.0 ± 0.5 | 1.00 |" in text
    # (4*20 + 5*10)/30 = 4.33 against (6*20 + 8*10)/30 = 6.67: -35.0 % (to a tenth: the
    # issue's target is 25 %, and -24.6 % must not read as -25 %)
    assert "infogain 4.33 viewpoints" in text and "-35.0 % viewpoints" in text


def test_the_files_are_written(tmp_path: Path) -> None:
    write_comparison(tmp_path, {"paper": PAPER, "infogain": INFOGAIN})
    rows = list(csv.DictReader((tmp_path / "planners.csv").open()))
    assert [(r["situation"], r["planner"]) for r in rows][:2] == [("1", "paper"), ("2.1", "paper")]
    assert rows[-1]["travel_mean"] == "1.000"
    assert (tmp_path / "planners.png").stat().st_size > 10_000
    assert (tmp_path / "planners.md").read_text().startswith("| situation | planner |")


@pytest.mark.parametrize(("text", "planners"), [
    ("paper", ["paper"]), ("paper,infogain", ["paper", "infogain"]),
    (" infogain , paper,infogain", ["infogain", "paper"]),
])
def test_planners_are_read_in_order_once(text: str, planners: list[str]) -> None:
    assert planners_of(text) == planners


@pytest.mark.parametrize("text", ["greedy", "", "paper,random"])
def test_an_unknown_planner_is_one_clear_error(text: str) -> None:
    with pytest.raises(InputError, match="choose from paper, infogain"):
        planners_of(text)
