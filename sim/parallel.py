"""Where the episodes of a job run: local worker processes, or the workers of a Dask cluster.

:func:`episode_executor` hands out a :class:`concurrent.futures.Executor` either way, so the
experiment submits its episodes and collects their reports with the same code; :func:`robots_on`
hands out the robots of a row (:mod:`sim.fleet`) either way: spawned processes of this machine,
or one Dask task each. The robot's own function is the same on both.

An episode's result depends only on its scenario, its number and its options (its noise is
seeded per episode), never on the process that runs it, so a cluster gives the reports that
local processes give.

Each process keeps one rig for the episodes it runs (:mod:`sim.worker`): a local worker is
started that way by the pool's initializer, and a Dask worker by the first episode it runs. A
Dask worker running several threads runs one episode at a time, since the rig and pybullet's
connection belong to the process; start workers with ``--nthreads 1`` and as many
``--nworkers`` as cores instead.

Example:
    >>> with episode_executor(jobs=1) as pool:
    ...     pool.submit(sum, [1, 2]).result()
    3
"""

from __future__ import annotations

import multiprocessing
import queue
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any, TypeVar

from reasoner.errors import HypographError, InputError

_T = TypeVar("_T")

CONNECT_TIMEOUT = 10.0
"""Seconds to reach a Dask scheduler before giving up."""

episode_lock = threading.Lock()
"""A process's episodes (and a robot's visits) run one at a time: they share its rig; on a Dask
worker of several threads two of them could otherwise run at once."""


@contextmanager
def episode_executor(jobs: int, scheduler: str | None = None, *,
                     connect_timeout: float = CONNECT_TIMEOUT) -> Iterator[Executor]:
    """An executor for episodes: ``jobs`` local worker processes, or, given the ``scheduler``
    address of a Dask cluster (``tcp://host:8786``), that cluster's workers.

    Raises:
        InputError: the address is not one Dask can read.
        HypographError: no Dask scheduler answers at it within ``connect_timeout`` seconds.
    """
    if scheduler is None:
        from sim import worker

        with ProcessPoolExecutor(max_workers=max(1, jobs), initializer=worker.start) as pool:
            yield pool
        return
    client = connect(scheduler, connect_timeout)
    try:
        yield _DaskExecutor(client)
    finally:
        client.close()


def connect(scheduler: str, timeout: float = CONNECT_TIMEOUT) -> Any:
    """A ``distributed.Client`` of the scheduler at ``scheduler``, or one clear error."""
    try:
        from distributed import Client
        from distributed.comm.addressing import get_address_host_port
    except ImportError:
        raise InputError("--scheduler needs the Dask distributed package: "
                         "pip install 'hypograph[cluster]'") from None
    try:  # read first: a client that failed on a bad address hangs the exit for 20 s
        get_address_host_port(scheduler)
    except (ValueError, TypeError) as error:
        raise InputError(f"--scheduler {scheduler!r} is not a Dask scheduler address "
                         f"({error})") from None
    try:
        return Client(scheduler, timeout=timeout, set_as_default=False)  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError) as error:
        raise HypographError(f"no Dask scheduler answers at {scheduler} within {timeout:g} s "
                         f"({type(error).__name__})") from None


def on_dask_worker(fn: Callable[..., _T], *args: Any) -> _T:
    """Run ``fn(*args)`` on a Dask worker as a local worker process would run it: with the
    process's rig kept for its next episodes, one episode at a time."""
    from sim import worker

    with episode_lock:
        worker.start()
        return fn(*args)


class _DaskExecutor(Executor):
    """The Executor of a Dask client whose tasks run as :func:`on_dask_worker` runs them.

    Every submission is a task of its own (``pure=False``): two episodes with equal arguments
    are still two runs, as in a process pool.
    """

    def __init__(self, client: Any) -> None:
        self._executor = client.get_executor(pure=False)

    def submit(self, fn: Callable[..., _T], /, *args: Any, **kwargs: Any) -> Any:
        if kwargs:
            raise TypeError("episode tasks take positional arguments only")
        return self._executor.submit(on_dask_worker, fn, *args)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._executor.shutdown(wait=wait)


# --- the robots of a row -------------------------------------------------------------------------


def _exit_with(fn: Callable[..., int], *args: Any) -> None:
    """A local robot process: its exit code is what the robot's function returns."""
    raise SystemExit(fn(*args))


class LocalRobots:
    """The robots as spawned processes of this machine.

    A robot puts its messages on a multiprocessing queue, is running while its process is alive,
    and exits with its process's exit code (negative: killed by that signal).

    Attributes:
        messages: where the robots put their messages (``put``).
        stop: set to ask the robots to stop (``is_set``).
        host: the address a server for the robots listens on (loopback: they run here).
    """

    host = "127.0.0.1"

    def __init__(self) -> None:
        self._context = multiprocessing.get_context("spawn")
        self.messages: Any = self._context.Queue()
        self.stop: Any = self._context.Event()
        self._processes: list[Any] = []

    def unreached(self, endpoint: str) -> list[str]:
        """The robots' hosts the endpoint does not answer from: none, they run on this one."""
        del endpoint
        return []

    def start(self, index: int, fn: Callable[..., int], *args: Any) -> None:
        """Start robot ``index``: ``fn(*args, messages, stop)`` in a process of its own."""
        process = self._context.Process(target=_exit_with,
                                        args=(fn, *args, self.messages, self.stop),
                                        name=f"robot-{index}")
        self._processes.append(process)
        process.start()

    def take(self, timeout: float) -> list[Any]:
        """The next message (waiting up to ``timeout`` s), or none."""
        try:
            return [self.messages.get(timeout=timeout)]
        except queue.Empty:
            return []

    def running(self) -> bool:
        return any(p.is_alive() for p in self._processes)

    def exits(self) -> list[int | None]:
        return [p.exitcode for p in self._processes]

    def failures(self) -> list[str]:
        """Why robots stopped that could not say so themselves: a process tells its own."""
        return []

    def kill(self) -> None:
        """Stop every robot now (SIGKILL)."""
        for process in self._processes:
            if process.is_alive():
                process.kill()

    def close(self) -> None:
        """No robot outlives the run."""
        self.kill()
        for process in (p for p in self._processes if p.pid is not None):
            process.join(timeout=10)


def _dask_robot(fn: Callable[..., int], name: str, *args: Any) -> int:
    """A robot's Dask task: ``fn(*args, messages, stop)`` with the run's queue and stop event.

    They are passed by name and joined here, on the worker: a task's arguments may be unpickled
    on the scheduler, where a queue would connect through a client of the scheduler's own
    process (a ``LocalCluster`` beside a ``Client``), blocking the scheduler's event loop.
    """
    from distributed import Event, Queue

    messages, stop = _channels(name)
    return fn(*args, Queue(messages), Event(stop))  # type: ignore[no-untyped-call]


def _channels(name: str) -> tuple[str, str]:
    """The names of run ``name``'s message queue and stop event on the scheduler."""
    return f"hypograph-{name}-messages", f"hypograph-{name}-stop"


class DaskRobots:
    """The robots as tasks on the workers of a Dask cluster, one robot per worker.

    A robot puts its messages on a ``distributed.Queue`` (on the scheduler, so the messages of
    a robot whose worker dies are kept), is running while its task is, and its exit code is the
    task's result. A worker that dies while its robot runs shows as a task that erred or that
    the scheduler runs again elsewhere (a robot started again stops at once, :mod:`sim.fleet`);
    either way its claim goes stale and another robot reclaims the plant, as with a killed
    process.
    """

    def __init__(self, client: Any, robots: int, *, timeout: float = CONNECT_TIMEOUT) -> None:
        from distributed import Event, Queue

        self._client = client
        self._name = uuid.uuid4().hex[:12]  # the run's queue, stop event and task keys
        address = client.scheduler.address
        try:
            client.wait_for_workers(robots, timeout=timeout)
        except TimeoutError:
            have = len(client.scheduler_info()["workers"])
            raise InputError(f"--robots {robots}: the Dask cluster at {address} has {have} "
                             f"worker(s) after {timeout:g} s, and each robot needs one of its "
                             "own (start more workers or lower --robots)") from None
        self._workers = sorted(client.scheduler_info()["workers"])
        messages, stop = _channels(self._name)
        self.messages: Any = Queue(messages, client=client)  # type: ignore[no-untyped-call]
        self.stop: Any = Event(stop, client=client)  # type: ignore[no-untyped-call]
        self._futures: list[Any] = []
        from distributed.comm.addressing import get_address_host
        from distributed.utils import get_ip

        self.host: str = get_ip(get_address_host(address))  # type: ignore[no-untyped-call]
        """This machine's address toward the scheduler: where a server for the robots listens
        (the workers of a cluster on one machine, or on its network, reach it there)."""

    def unreached(self, endpoint: str) -> list[str]:
        """The workers the SPARQL endpoint does not answer from (they need it)."""
        from sim.server import answers

        replies = self._client.run(answers, endpoint, 5.0)
        return sorted(worker for worker, answered in replies.items() if not answered)

    def start(self, index: int, fn: Callable[..., int], *args: Any) -> None:
        """Start robot ``index``: ``fn(*args, messages, stop)`` as a task, on a worker of its
        own."""
        worker = self._workers[(index - 1) % len(self._workers)]
        self._futures.append(self._client.submit(
            _dask_robot, fn, self._name, *args, key=f"robot-{index}-{self._name}", pure=False,
            workers=[worker],
            allow_other_workers=True))  # a robot started again after its worker died: anywhere

    def take(self, timeout: float) -> list[Any]:
        """The messages waiting now; if none, wait ``timeout`` s (a get with a timeout logs
        an error on the scheduler each time it expires)."""
        batch: list[Any] = self.messages.get(batch=True)
        if not batch:
            time.sleep(timeout)
        return batch

    def running(self) -> bool:
        return not all(f.done() for f in self._futures)

    def exits(self) -> list[int | None]:
        """The tasks' results; None for a task that erred or was cancelled (its worker lost)."""
        return [f.result() if f.status == "finished" else None for f in self._futures]

    def failures(self) -> list[str]:
        """The robots whose task erred (e.g. ``KilledWorker``: its workers kept dying)."""
        return [f"robot {i}: its Dask task failed ({type(f.exception()).__name__}: "
                f"{f.exception()})" for i, f in enumerate(self._futures, start=1)
                if f.status == "error"]

    def kill(self) -> None:
        """Ask every robot to stop (a running Dask task cannot be interrupted: a robot stops
        before its next claim), and let go of their tasks."""
        self.stop.set()
        self._client.cancel(self._futures)

    def close(self) -> None:
        """Stop robots still running, and release the run's queue on the scheduler."""
        if self.running():
            self.kill()
        self.messages.close()


@contextmanager
def robots_on(scheduler: str | None, robots: int, *,
              connect_timeout: float = CONNECT_TIMEOUT) -> Iterator[LocalRobots | DaskRobots]:
    """The ``robots`` robots of a run: local processes, or, given the ``scheduler``
    address of a Dask cluster, tasks on its workers.

    Raises:
        InputError: the address is not one Dask can read, or the cluster has fewer workers
            than robots.
        HypographError: no Dask scheduler answers at it within ``connect_timeout`` seconds.
    """
    if scheduler is None:
        local = LocalRobots()
        try:
            yield local
        finally:
            local.close()
        return
    client = connect(scheduler, connect_timeout)
    try:
        dask = DaskRobots(client, robots, timeout=connect_timeout)
        try:
            yield dask
        finally:
            dask.close()
    finally:
        client.close()
