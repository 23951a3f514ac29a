"""What a crash leaves: a task whose run died is abandoned by its owner's next start on the plant.

The abandonment is new triples only (the task's ``prov:qualifiedEnd``, an ``hg:Abandonment`` with
when, by whom and which start); the task then reads as ``abandoned`` in :meth:`WorldModel.tasks`
and in its report. Only the owner's own tasks on that plant are touched, and not while the
process that runs them is alive.
"""

from __future__ import annotations

import gc
import json
import socket
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from pyoxigraph import NamedNode

from reasoner.cli import main
from reasoner.report import format_body, task_report
from reasoner.world_model import WorldModel
from reasoner.world_model.measurements import default_owner, task_quads
from reasoner.world_model.terms import now

ROOT = Path(__file__).resolve().parents[2]
ROBOT = NamedNode("https://example.org/robot/1")
OTHER = NamedNode("https://example.org/robot/2")


def _status(wm: WorldModel) -> dict[str, str]:
    return {t.label: t.status for t in wm.tasks()}


def test_a_task_left_unfinished_is_abandoned_by_its_owners_next_start(wm: WorldModel) -> None:
    plant = wm.load_plant("three_truss")
    first = wm.start_task(plant, "killed", owner=ROBOT)
    assert _status(wm) == {"killed": "running"}
    second = wm.start_task(plant, "next", owner=ROBOT)
    assert _status(wm) == {"killed": "abandoned", "next": "running"}
    record = wm.abandonment(first)
    assert record is not None and (record.by, record.ender) == (ROBOT, second)
    assert record.at == wm.tasks(second)[0].started, "abandoned when the next task started"
    assert wm.abandonment(second) is None


def test_finished_tasks_and_other_owners_or_plants_are_left_alone(wm: WorldModel) -> None:
    plant = wm.load_plant("three_truss")
    other_plant = wm.load_plant("three_truss", "neighbour")
    done = wm.start_task(plant, "done", owner=ROBOT)
    wm.write_decision(done, rule_files=["decide.lp"], atoms=["done"], queries=[], status="done")
    undetermined = wm.start_task(plant, "undetermined", owner=ROBOT)
    wm.write_decision(undetermined, rule_files=["decide.lp"], atoms=["undetermined"], queries=[],
                      status="undetermined")
    wm.start_task(plant, "another robot's", owner=OTHER)
    wm.start_task(other_plant, "on another plant", owner=ROBOT)
    wm.start_task(plant, "new", owner=ROBOT)
    assert _status(wm) == {"done": "done", "undetermined": "undetermined",
                           "another robot's": "running", "on another plant": "running",
                           "new": "running"}


def test_a_task_whose_process_is_alive_is_not_abandoned(wm: WorldModel) -> None:
    # e.g. two runs of one user on one plant at once: the earlier is still at work
    plant = wm.load_plant("three_truss")
    alive = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        task = NamedNode("https://w3id.org/hypograph/run/still-running")
        wm.insert(task_quads(task, plant, "elsewhere", now(), owner=ROBOT,
                             process=f"{alive.pid}@{socket.gethostname()}"))
        wm.start_task(plant, "here", owner=ROBOT)
        assert _status(wm)["elsewhere"] == "running"
    finally:
        alive.kill()
        alive.wait()
    wm.start_task(plant, "later", owner=ROBOT)
    assert _status(wm) == {"elsewhere": "abandoned", "here": "abandoned", "later": "running"}


def test_the_default_owner_is_the_user_on_this_host(wm: WorldModel) -> None:
    plant = wm.load_plant("three_truss")
    first = wm.start_task(plant, "first")
    wm.start_task(plant, "second")
    record = wm.abandonment(first)
    assert record is not None and record.by == default_owner()
    assert default_owner().value.startswith("https://w3id.org/hypograph/agent/")
    assert default_owner().value.endswith("@" + socket.gethostname())


def test_the_report_of_an_abandoned_task_says_so(memory_wm: WorldModel) -> None:
    first = memory_wm.start_task("three_truss", "killed", owner=ROBOT)
    second = memory_wm.start_task("three_truss", "next", owner=ROBOT)
    report = task_report(memory_wm, first)
    assert report["status"] == "abandoned"
    assert report["abandoned"]["by"] == ROBOT.value
    assert report["abandoned"]["by_task"] == second.value
    lines = format_body(report)
    assert "conclusion: none (status abandoned)" in lines
    assert lines[-1].startswith("abandoned: its run stopped before it finished; recorded at ")
    assert lines[-1].endswith(f" by {ROBOT.value}, when task {second.value} started")
    assert "abandoned" not in task_report(memory_wm, second)


def test_a_process_killed_after_starting_a_task_leaves_it_abandoned_at_the_next_start(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the process dies without closing the store, as under kill -9
    store = tmp_path / "wm"
    script = textwrap.dedent(f"""
        import os, sys
        sys.path.insert(0, {str(ROOT)!r})
        from reasoner.world_model import WorldModel
        wm = WorldModel(path={str(store)!r})
        plant = wm.load_plant("three_truss")
        print(wm.start_task(plant, "killed").value, flush=True)
        os._exit(9)
    """)
    died = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)
    assert died.returncode == 9, died.stderr
    killed = died.stdout.strip()
    with WorldModel(path=store) as wm:
        assert _status(wm) == {"killed": "running"}
        wm.start_task("three_truss", "again")
        assert _status(wm) == {"killed": "abandoned", "again": "running"}
    del wm
    gc.collect()  # the store's lock goes with the last reference to it
    assert main(["report", "--store", str(store), "--task", killed, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["status"] == "abandoned" and report["abandoned"]["reason"]
