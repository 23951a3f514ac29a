"""One thread that interrupts a call still running at its deadline.

A clingo solve bounded in time used to run in a thread of its own, so that the caller could wait
for each answer set with a timeout. Every such handover costs a scheduling slice, which on a busy
machine is milliseconds, for a solve that takes a fraction of one. So the solve runs in the
calling thread, and this one thread, started on first use, interrupts it if it is still running
at its deadline (clingo's ``Control.interrupt`` is meant to be called from another thread; one
that comes before the solve starts stops it right at its beginning).

Waking this thread for every call would cost the same handover again, so a call is never
announced to it: while calls come, it looks every :data:`POLL` seconds, which is how late past
its deadline a call may be stopped; after a second without one it sleeps until the next comes.
"""

from __future__ import annotations

import itertools
import os
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Protocol

POLL = 0.05
"""Seconds between two looks at the watched calls (and between two interrupts of a call that is
past its deadline and still running)."""

IDLE = 1.0
"""Seconds without a watched call after which the thread sleeps until the next one."""


class Interruptible(Protocol):
    """What the watchdog can stop: a clingo ``Control``, for one."""

    def interrupt(self) -> None:
        """Stop the running call (or the next one, right at its start)."""


class Watchdog:
    """Interrupts every watched call that is still running at its deadline.

    Example:
        >>> class Call:
        ...     stopped = False
        ...     def interrupt(self) -> None:
        ...         self.stopped = True
        >>> call = Call()
        >>> with Watchdog().watch(call, time.perf_counter() + 0.01):
        ...     time.sleep(0.2)
        >>> call.stopped
        True
    """

    def __init__(self) -> None:
        self._reset()
        os.register_at_fork(after_in_child=self._reset)  # a child process has no such thread

    def _reset(self) -> None:
        self._lock = threading.Condition()
        self._watched: dict[int, tuple[float, Interruptible]] = {}
        self._keys = itertools.count()
        self._thread: threading.Thread | None = None
        self._asleep = True  # the thread waits to be woken (or does not run yet)

    @contextmanager
    def watch(self, call: Interruptible, deadline: float | None) -> Iterator[None]:
        """Interrupt ``call`` if the block still runs at ``deadline`` (a ``time.perf_counter()``
        value; up to :data:`POLL` s later), and again every :data:`POLL` s until it ends.
        None: no deadline, nothing to watch."""
        if deadline is None:
            yield
            return
        with self._lock:
            key = next(self._keys)
            self._watched[key] = (deadline, call)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="watchdog", daemon=True)
                self._thread.start()
            if self._asleep:
                self._asleep = False
                self._lock.notify()
        try:
            yield
        finally:
            with self._lock:
                del self._watched[key]

    def _run(self) -> None:
        last = time.perf_counter()
        with self._lock:
            while True:
                now = time.perf_counter()
                for deadline, call in self._watched.values():
                    if deadline <= now:
                        call.interrupt()
                if self._watched:
                    last = now
                self._asleep = now - last > IDLE
                self._lock.wait(None if self._asleep else POLL)


WATCHDOG = Watchdog()
"""The one watchdog of the process."""
