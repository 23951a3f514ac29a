"""A worker of ``hypograph experiment`` runs its episodes on one rig, as if each had a new one."""

from __future__ import annotations

import json

import pytest

from reasoner.report import Report
from sim import worker
from sim.camera import CameraModel
from sim.experiment import run_one
from sim.scenario import find_scenario, load_scenario
from sim.worker import episode_rig

CAMERA = CameraModel(width=160, height=120)


@pytest.fixture
def plain(monkeypatch: pytest.MonkeyPatch) -> None:
    """This test process not a worker (until it calls :func:`sim.worker.start`), and a plain
    process again afterwards, its rigs forgotten."""
    monkeypatch.setattr(worker, "_reusing", False)
    monkeypatch.setattr(worker, "_rigs", {})


def episode(name: str, index: int = 0):
    return load_scenario(find_scenario(name)).episode(index)


def test_outside_a_worker_each_episode_gets_a_new_rig_closed_at_its_end(plain: None) -> None:
    with episode_rig(episode("1"), CAMERA) as first:
        assert first.client >= 0
    with episode_rig(episode("1", 1), CAMERA) as second:
        assert second is not first
    assert first.client < 0 and second.client < 0


def test_a_worker_reloads_its_rig_with_each_episode(plain: None) -> None:
    worker.start()
    with episode_rig(episode("2.1"), CAMERA) as first:
        pass
    later = episode("3.3", 2)
    with episode_rig(later, CAMERA) as second:
        assert second is first and second.client >= 0
        assert second.episode is later and len(second.plant.trusses) == len(later.trusses)


def test_a_worker_drops_the_rig_of_an_episode_that_failed(plain: None) -> None:
    worker.start()
    with pytest.raises(RuntimeError), episode_rig(episode("2.1"), CAMERA) as failed:
        raise RuntimeError("the skill broke")
    assert failed.client < 0
    with episode_rig(episode("2.1"), CAMERA) as next_one:
        assert next_one is not failed and next_one.client >= 0


def _same(report: Report) -> str:
    """The report but for what differs between any two runs: the task's IRI and the times."""
    kept = {k: v for k, v in report.items() if k != "seconds"}
    return json.dumps(kept, sort_keys=True).replace(str(report["task"]), "TASK")


def test_an_episode_on_a_worker_s_rig_reports_as_on_a_new_one(plain: None) -> None:
    path = str(find_scenario("2.1"))
    alone = run_one(path, 3, 160)
    worker.start()
    run_one(str(find_scenario("4")), 1, 160)  # another plant model, its arm left elsewhere
    reused = run_one(path, 3, 160)
    assert "error" not in alone and alone["viewpoints"] > 4  # Skill B ran: the arm moved around
    assert _same(reused) == _same(alone)
