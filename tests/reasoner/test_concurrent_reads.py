"""The reads of one decision go to a remote endpoint at once (``WorldModel.submit``), and the
decision's facts are the same as when they are read one after the other."""

from __future__ import annotations

import threading

import pytest

from reasoner.errors import QueryError
from reasoner.query_machine import QueryMachine
from reasoner.world_model import WorldModel
from tests.reasoner.fake_world import FakeTruss, FakeWorld


def test_reads_submitted_to_an_endpoint_run_at_once(endpoint: str) -> None:
    # each read waits for the other: read one after the other, the barrier breaks
    meet = threading.Barrier(2, timeout=10)
    with WorldModel(endpoint=endpoint) as wm:
        first = wm.submit(lambda: (meet.wait(), wm.graphs())[1])
        second = wm.submit(lambda: (meet.wait(), wm.graphs())[1])
        assert first.result() == second.result()


def test_on_an_embedded_store_a_read_runs_at_once_in_the_callers_thread() -> None:
    with WorldModel() as wm:
        read = wm.submit(threading.current_thread)
        assert read.done() and read.result() is threading.current_thread()


def test_a_failed_read_raises_when_its_result_is_taken(endpoint: str) -> None:
    with WorldModel(endpoint=endpoint) as wm:
        failing = wm.submit(lambda: wm.select("SELECT nonsense"))
        with pytest.raises(QueryError):
            failing.result()


def test_a_decision_on_an_endpoint_reads_on_the_reader_threads(endpoint: str) -> None:
    world = FakeWorld([FakeTruss((0.87, 0, 0.36), hidden_from_front=True),
                       FakeTruss((0.87, 0, 0.58)), FakeTruss((0.87, 0, 0.80))])
    with WorldModel(endpoint=endpoint) as wm:
        plant = wm.load_plant("three_truss")
        wm.set_plant_pose(plant, [0.95, 0.0, 0.0])
        task = wm.start_task(plant)
        machine = QueryMachine(wm, plant, world.executors())  # type: ignore[arg-type]
        assert machine.run(task).status == "done"
        threads: list[str] = []
        select = wm.select

        def recorded(*args: object, **kwargs: object) -> object:
            threads.append(threading.current_thread().name)
            return select(*args, **kwargs)  # type: ignore[arg-type]

        wm.select = recorded  # type: ignore[method-assign,assignment]
        facts = machine.decision_facts(task)
        assert any(f.name == "hypothesis" for f in facts)
        readers = [t for t in threads if t.startswith("world-model read")]
        assert len(readers) >= 5, threads
