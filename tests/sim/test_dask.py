"""Episodes of an experiment on a Dask cluster (a ``LocalCluster`` of two worker processes) give
exactly the reports of local worker processes; a scheduler that is not there is one line."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from reasoner.errors import HypographError, InputError
from reasoner.report import Report
from sim.experiment import read_episodes, run_experiment
from sim.parallel import episode_executor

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
