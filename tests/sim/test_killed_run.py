"""A run killed mid-episode, or stopped by an error, leaves its task abandoned, not running."""

from __future__ import annotations

import gc
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

import sim.run
from reasoner.cli import main
from reasoner.world_model import WorldModel
from sim.run import run_episode
from skills.errors import SkillError

ROOT = Path(__file__).resolve().parents[2]
WIDTH = "160"


def _statuses(store: Path) -> list[str]:
    with WorldModel(path=store) as wm:
        statuses = [t.status for t in wm.tasks()]
    del wm
    gc.collect()  # the store's lock goes with the last reference to it
    return statuses


def test_a_run_killed_after_its_first_decision_is_abandoned_by_the_next_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    store = tmp_path / "wm"
    command = [sys.executable, "-m", "reasoner.cli", "run", "--store", str(store), "--width", WIDTH]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    run = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                           cwd=ROOT, env=env)
    assert run.stderr is not None
    first = run.stderr.readline()   # "… Skill A: …": the first skill ran and was recorded
    os.kill(run.pid, signal.SIGKILL)
    run.wait(timeout=30)
    assert first.startswith("… Skill A"), first
    assert _statuses(store) == ["running"]

    again = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env,
                           timeout=300)
    assert again.returncode == 0, again.stderr
    assert _statuses(store) == ["abandoned", "done"]

    with WorldModel(path=store) as wm:
        killed = wm.tasks()[0].iri.value
    del wm
    gc.collect()
    assert main(["report", "--store", str(store), "--task", killed]) == 0
    out = capsys.readouterr().out
    assert "conclusion: none (status abandoned)" in out
    assert "abandoned: its run stopped before it finished; recorded at " in out


def test_a_run_stopped_by_an_error_records_its_task_abandoned_with_the_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def failing(self: object, task: object) -> None:
        raise SkillError("the arm stopped: emergency stop")

    monkeypatch.setattr(sim.run.QueryMachine, "run", failing)
    store = tmp_path / "wm"
    with pytest.raises(SkillError, match="emergency stop"):
        run_episode("1", store=str(store), width=int(WIDTH))
    gc.collect()
    with WorldModel(path=store) as wm:
        (task,) = wm.tasks()
        record = wm.abandonment(task.iri)
    assert task.status == "abandoned"
    assert record is not None and record.ender is None
    assert record.reason == "its run stopped: SkillError: the arm stopped: emergency stop"
