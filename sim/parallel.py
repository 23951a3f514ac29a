"""Where the episodes of a job run: local worker processes, or the workers of a Dask cluster.

:func:`episode_executor` hands out a :class:`concurrent.futures.Executor` either way, so a job
(the experiment, a row's robots) submits its episodes and collects their reports with the same
code. An episode's result depends only on its scenario, its number and its options (its noise is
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

import threading
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any, TypeVar

from reasoner.errors import HypographError, InputError

_T = TypeVar("_T")

CONNECT_TIMEOUT = 10.0
"""Seconds to reach a Dask scheduler before giving up."""

_one_episode = threading.Lock()
"""A Dask worker process's episodes run one at a time: they share its rig."""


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
    client = _connect(scheduler, connect_timeout)
    try:
        yield _DaskExecutor(client)
    finally:
        client.close()


def _connect(scheduler: str, timeout: float) -> Any:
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

    with _one_episode:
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
