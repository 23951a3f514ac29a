"""Episodes of an experiment on a Dask cluster (a ``LocalCluster`` of two worker processes) give
exactly the reports of local worker processes; the robots of a row run there as tasks, finish
every plant once with the conclusions of local robot processes, and a robot whose worker is
killed has its plant finished by the other; a scheduler that is not there is one line."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from pyoxigraph import NamedNode

from reasoner.cli import main
from reasoner.errors import HypographError, InputError
from reasoner.report import Report
from reasoner.world_model import WorldModel
from sim.experiment import read_episodes, run_experiment
from sim.fleet import FleetOptions, run_fleet
from sim.parallel import DaskRobots, episode_executor, robots_on
from sim.row import work_plant
from sim.row_report import row_report
from sim.row_scenario import load_row
from sim.server import free_port
from tests.sim.test_fleet import (
    _failing_on_its_first_plant,
    assert_killed_plant_finished_by_the_other,
)

ROW_6 = Path(__file__).resolve().parents[2] / "sim" / "scenarios" / "rows" / "row_6.toml"

distributed = pytest.importorskip("distributed", reason="pip install 'hypograph[cluster]'")


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """Two worker processes of one thread each; yields the scheduler's address."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as local:
        yield local.scheduler_address


def _same(report: Report) -> str:
    """The report but for what differs between any two runs: the task's IRI and the times."""
    kept = {k: v for k, v in report.items() if k != "seconds"}
    return json.dumps(kept, sort_keys=True).replace(str(report["task"]), "TASK")


def test_an_experiment_on_the_cluster_reports_as_local_processes(cluster: str,
                                                                 tmp_path: Path) -> None:
    runs = {}
    for where, scheduler in (("local", None), ("dask", cluster)):
        rows = run_experiment(tmp_path / where, situations="1", episodes=2, jobs=2, width=160,
                              progress=False, scheduler=scheduler)
        assert rows[0].tests == 2
        runs[where] = read_episodes(tmp_path / where / "episodes.jsonl")
    assert sorted(runs["dask"]) == [("1", 0), ("1", 1)]
    for key, local in runs["local"].items():
        assert "error" not in local
        assert _same(runs["dask"][key]) == _same(local)
    assert ((tmp_path / "dask" / "table1.md").read_text()
            == (tmp_path / "local" / "table1.md").read_text())
    with distributed.Client(cluster) as client:  # the episodes ran there, on kept rigs
        kept = client.run(lambda: __import__("sim.worker").worker._reusing)
    assert any(kept.values())


def test_a_scheduler_that_does_not_answer_is_one_error() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(HypographError, match=f"no Dask scheduler answers at tcp://127.0.0.1:"
                                             f"{port} within 1 s"), \
            episode_executor(1, f"tcp://127.0.0.1:{port}", connect_timeout=1):
        pass


def test_a_bad_address_is_one_line_and_nothing_written(tmp_path: Path) -> None:
    out = tmp_path / "results"
    done = subprocess.run(
        [sys.executable, "-m", "reasoner.cli", "experiment", "--scheduler", "nowhere://x",
         "--situations", "1", "--episodes", "1", "--out", str(out)],
        capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 1
    assert done.stderr.strip().splitlines() == [
        "hypograph: error: --scheduler 'nowhere://x' is not a Dask scheduler address (unknown "
        "address scheme 'nowhere' (known schemes: ['inproc', 'tcp', 'tls', 'ucx', 'ws', "
        "'wss']))"]
    assert not out.exists()
    with pytest.raises(InputError, match="missing port number"), episode_executor(1, "here"):
        pass


# --- the robots of a row on the cluster --------------------------------------------------------

_visits: dict[str, int] = {}
"""The visits of each robot in this process (a Dask worker's, for the robot it runs)."""


def _killing_its_worker_on_its_second_plant(wm: WorldModel, row: Any, plant: str, *,
                                            owner: NamedNode, **options: Any) -> Report:
    """Robot 1 kills its Dask worker's process (SIGKILL) on its second plant, after its task
    there started; every other visit is the real one."""
    _visits[owner.value] = _visits.get(owner.value, 0) + 1
    if owner.value.endswith("-1") and _visits[owner.value] == 2:
        wm.start_task(plant, "killed", owner=owner)
        os.kill(os.getpid(), signal.SIGKILL)
    return work_plant(wm, row, plant, owner=owner, **options)


def _per_plant(report: Report) -> list[tuple[Any, ...]]:
    """What each plant's visit concluded and how: all but its task's IRI, robot and times."""
    return [(p["plant"], p["status"], p["outcome"], p["viewpoints"], p["executions"],
             p["families"], p["conclusions"]) for p in report["plants"]]


def test_two_robots_on_the_cluster_finish_every_plant_exactly_once(
    cluster: str, capsys: pytest.CaptureFixture[str],
) -> None:
    with distributed.Client(cluster) as client, distributed.get_task_stream(client) as stream:
        assert main(["row", "--scenario", str(ROW_6), "--robots", "2", "--width", "160",
                     "--json", "--scheduler", cluster]) == 0
    ran = {t["key"]: t["worker"] for t in stream.data}
    out, err = capsys.readouterr()
    report = json.loads(out)
    assert [p["plant"] for p in report["plants"]] == [p.name for p in load_row(ROW_6).plants]
    assert all(p["status"] in ("done", "undetermined") and p["task"] for p in report["plants"])
    writes = report["writes"]
    assert (writes["tasks"], writes["unfinished_tasks"]) == (6, 0)
    assert writes["plants_worked_twice"] == writes["plants_not_finished"] == []
    assert writes["mismatches"] == [] and writes["lost"] == writes["duplicated"] == 0
    assert [r["exit"] for r in report["per_robot"]] == [0, 0]
    assert all(r["plants"] >= 1 for r in report["per_robot"]), "both robots worked"
    assert report["errors"] == []
    progress = [line for line in err.splitlines() if line.startswith("… [")]
    assert len(progress) == 6 and progress[-1].startswith("… [6/6] plant ")
    # each robot was a task of the cluster, on a worker of its own
    robots = {key.split("-")[1]: worker for key, worker in ran.items() if key.startswith("robot-")}
    assert sorted(robots) == ["1", "2"] and len(set(robots.values())) == 2


def test_robots_on_the_cluster_conclude_what_local_robot_processes_conclude(
    cluster: str, tmp_path: Path,
) -> None:
    """Same seeds, same conclusions per plant. The row's plants are out of each other's reach:
    a visit with neighbours in view depends on which of them were visited before it (their
    evidence) and on which visits of them overlap it in time (each writes the plants' current
    poses in its own robot frame), so on the real row two runs, local or not, can differ."""
    alone = tmp_path / "row_6_alone.toml"
    alone.write_text(ROW_6.read_text(encoding="utf-8").replace("[row]\n", "[row]\nreach = 0.1\n"),
                     encoding="utf-8")
    row = load_row(alone)
    assert row.reach == 0.1
    options = FleetOptions(width=160)
    local, dask = (row_report(run_fleet(row, 2, None, options, scheduler=where))
                   for where in (None, cluster))
    assert {r["exit"] for r in dask["per_robot"]} == {0}
    assert _per_plant(dask) == _per_plant(local)
    assert {p["status"] for p in local["plants"]} <= {"done", "undetermined"}


def test_a_robot_whose_worker_is_killed_has_its_plant_finished_by_the_other(
    cluster: str, endpoint: str,
) -> None:
    row = load_row(ROW_6)
    options = FleetOptions(width=160, beat=0.2, stale_after=1.5, deadline=120)
    result = run_fleet(row, 2, endpoint, options, work=_killing_its_worker_on_its_second_plant,
                       scheduler=cluster)
    # the scheduler ran robot 1's task again (its worker died): it stopped at once
    assert result.exits == [1, 0]
    assert result.errors == ["robot 1: started again after its first run in this run stopped "
                             "(a Dask worker lost); it stops, and its plant is reclaimed"]
    assert_killed_plant_finished_by_the_other(result, endpoint, row)
    assert [r["plants"] for r in row_report(result)["per_robot"]] == [1, 5]


def test_a_robot_that_fails_on_the_cluster_stops_beating_and_the_other_finishes_the_row(
    cluster: str, endpoint: str,
) -> None:
    # its worker lives on: only if the robot's heartbeats stop with it is its plant reclaimed
    options = FleetOptions(width=160, beat=0.2, stale_after=1.5, deadline=120)
    report = row_report(run_fleet(load_row(ROW_6), 2, endpoint, options,
                                  work=_failing_on_its_first_plant, scheduler=cluster))
    assert report["errors"] == ["robot 1: a simulated fault"]
    assert [(r["plants"], r["exit"]) for r in report["per_robot"]] == [(0, 1), (6, 0)]
    assert report["claims"]["reclaimed"] == 1
    assert report["writes"]["lost"] == report["writes"]["duplicated"] == 0


def _executing(dask_worker: Any) -> int:
    """The tasks a Dask worker's threads run (a cancelled task runs on until it returns)."""
    count: int = dask_worker.state.executing_count
    return count


def test_robots_stopped_by_the_deadline_stop_on_their_workers(cluster: str,
                                                              endpoint: str) -> None:
    options = FleetOptions(width=160, deadline=0.5)
    with pytest.raises(HypographError, match=r"unfinished .*: the row was not finished within "
                                             r"0.5 s"):
        run_fleet(load_row(ROW_6), 2, endpoint, options, scheduler=cluster)
    with distributed.Client(cluster) as client:  # a visit under way ends, then no next claim
        deadline = time.monotonic() + 60
        while any(client.run(_executing).values()) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not any(client.run(_executing).values())
    assert len(WorldModel(endpoint=endpoint).tasks()) < 6, "they stopped before the row's end"


def test_a_cluster_with_fewer_workers_than_robots_is_refused(cluster: str) -> None:
    with pytest.raises(InputError, match=r"^--robots 3: the Dask cluster at tcp://127.0.0.1:\d+ "
                                         r"has 2 worker\(s\) after 1 s, and each robot needs one "
                                         r"of its own"), robots_on(cluster, 3, connect_timeout=1):
        pass


def test_an_endpoint_the_workers_do_not_reach_is_named(cluster: str, endpoint: str) -> None:
    with robots_on(cluster, 2) as robots:
        assert robots.unreached(endpoint) == []
        nowhere = f"http://127.0.0.1:{free_port()}"
        assert len(robots.unreached(nowhere)) == 2


def test_a_row_whose_endpoint_a_worker_does_not_reach_stops_before_writing(
    cluster: str, endpoint: str, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # a worker on another machine: the endpoint answers here, not there
    monkeypatch.setattr(DaskRobots, "unreached", lambda self, url: ["tcp://10.0.0.9:40000"])
    assert main(["row", "--scenario", str(ROW_6), "--robots", "2", "--endpoint", endpoint,
                 "--scheduler", cluster]) == 1
    assert capsys.readouterr().err == (
        f"hypograph: error: the endpoint {endpoint} does not answer from the Dask worker(s) "
        "tcp://10.0.0.9:40000: give --endpoint a SPARQL server every worker reaches\n")
    assert WorldModel(endpoint=endpoint, load_ontology=False).quad_count() == 0


@pytest.mark.parametrize(("scheduler", "message"), [
    ("nowhere://x", "--scheduler 'nowhere://x' is not a Dask scheduler address"),
    ("here", "--scheduler 'here' is not a Dask scheduler address (missing port number"),
])
def test_a_bad_scheduler_of_a_row_is_one_line_and_nothing_written(
    scheduler: str, message: str, endpoint: str, capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["row", "--scenario", str(ROW_6), "--robots", "2", "--endpoint", endpoint,
                 "--scheduler", scheduler]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"hypograph: error: {message}") and err.count("\n") == 1
    assert WorldModel(endpoint=endpoint, load_ontology=False).quad_count() == 0
