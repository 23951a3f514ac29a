"""The README's example queries after its own runs return what it says they return."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

from reasoner.cli import main


def _query(example: str, store: Path) -> list[str]:
    """The body rows of ``hypograph query --example NAME`` as a table (heading and count cut)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["query", "--example", example, "--store", str(store),
                     "--plant", "three_truss"]) == 0
    lines = out.getvalue().splitlines()
    assert lines[-1].endswith(("row)", "rows)"))
    return lines[2:-1]


def _run(store: Path, *argv: str) -> None:
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["run", *argv, "--store", str(store), "--width", "160"]) == 0


def test_after_situation_2_1_nothing_is_refuted_and_one_prediction_is_left(tmp_path: Path) -> None:
    _run(tmp_path, "--scenario", "2.1")
    assert _query("why_refuted", tmp_path) == []
    assert _query("alternatives", tmp_path) == []
    (prediction,) = _query("where_should_truss_be", tmp_path)
    assert "family/1/hypothesis/1" in prediction and "truss1" in prediction
    assert len(_query("detected_under_hypothesis", tmp_path)) == 2 + 3   # family 1, family 2


def test_in_episode_14_of_situation_2_3_a_look_refutes_one_of_two_hypotheses(tmp_path: Path) -> None:
    _run(tmp_path, "--scenario", "2.3", "--episode", "14", "--planner", "paper")
    (refuted,) = _query("why_refuted", tmp_path)
    assert refuted.split()[0].endswith("family/1/hypothesis/1") and "Skill B" in refuted
    assert len(_query("alternatives", tmp_path)) == 2
    assert len(_query("where_should_truss_be", tmp_path)) >= 3
