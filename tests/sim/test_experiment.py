"""``hypograph experiment``: pooled Table I rows, resumable runs, failures counted."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import pytest

from reasoner.cli import main
from sim.experiment import read_episodes, run_experiment, summarise, table_markdown


def _report(
    episode: int, outcome: str, *, views: int, a: tuple[int, int, int], ab: tuple[int, int, int]
) -> dict[str, Any]:
    def counts(c: tuple[int, int, int]) -> dict[str, int]:
        return {"correct_detections": c[0], "detections": c[1], "detected_trusses": c[2], "trusses": 3}

    return {"scenario": "2.1", "episode": episode, "viewpoints": views,
            "after_skill_a": counts(a), "evaluation": {"outcome": outcome, **counts(ab)},
            "seconds": {"total": 1.0}}


def test_rows_pool_detections_over_episodes_and_count_failures() -> None:
    reports = [
        _report(0, "true", views=6, a=(2, 2, 2), ab=(3, 3, 3)),
        _report(1, "false", views=8, a=(1, 2, 1), ab=(2, 4, 2)),
        {"scenario": "2.1", "episode": 2, "error": "SkillError: boom"},
    ]
    row = summarise("2.1", reports)
    assert row.tests == 3 and row.failed == 1
    assert row.precision_a == pytest.approx(75.0)      # 3 correct of 4 detections
    assert row.recall_a == pytest.approx(50.0)         # 3 of 6 trusses
    assert row.precision_ab == pytest.approx(500 / 7)  # 5 of 7
    assert row.recall_ab == pytest.approx(500 / 6)
    assert row.viewpoints_mean == 7.0 and row.viewpoints_std == pytest.approx(2 ** 0.5)
    assert row.outcomes == {"true": 1, "undetermined": 0, "false": 1, "error": 1}
    table = table_markdown([row])
    assert "| **Recall** Skill A | 50 (67) |" in table and "3 (1 failed)" in table


def test_a_run_writes_every_output_and_resumes_without_rerunning(tmp_path: Path) -> None:
    out = tmp_path / "results"
    rows = run_experiment(out, situations="1", episodes=1, jobs=1, width=160, progress=False)
    assert rows[0].tests == 1
    for name in ("episodes.jsonl", "table1.md", "table1.csv", "outcomes.csv", "outcomes.png",
                 "viewpoints.png"):
        assert (out / name).stat().st_size > 0, name
    first = (out / "episodes.jsonl").read_text()
    with (out / "table1.csv").open() as f:
        (line,) = list(csv.DictReader(f))
    assert line["situation"] == "1" and line["tests"] == "1"
    run_experiment(out, situations="1", episodes=1, jobs=1, width=160, progress=False)
    assert (out / "episodes.jsonl").read_text() == first, "a finished episode is not run again"
    assert json.loads((out / "run.json").read_text())["episodes_run"] == 0


def test_a_failed_episode_is_run_again_on_resume(tmp_path: Path) -> None:
    log = tmp_path / "episodes.jsonl"
    log.write_text(json.dumps({"scenario": "1", "episode": 0, "error": "interrupted"}) + "\n")
    run_experiment(tmp_path, situations="1", episodes=1, jobs=1, width=160, progress=False)
    assert "error" not in read_episodes(log)[("1", 0)]


def test_unknown_situation_is_a_one_line_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["experiment", "--situations", "9.9", "--out", str(tmp_path)]) == 1
    assert "unknown situation(s) 9.9" in capsys.readouterr().err
