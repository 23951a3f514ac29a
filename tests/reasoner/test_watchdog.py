"""reasoner.watchdog: a call still running at its deadline is interrupted, and only then."""

from __future__ import annotations

import doctest
import threading
import time

from reasoner import watchdog
from reasoner.watchdog import Watchdog


class _Call:
    """Stands for a clingo control: counts its interrupts, and can wait to be interrupted."""

    def __init__(self) -> None:
        self.interrupts = 0
        self.stopped = threading.Event()

    def interrupt(self) -> None:
        self.interrupts += 1
        self.stopped.set()


def test_docstring_examples_run() -> None:
    outcome = doctest.testmod(watchdog)
    assert outcome.attempted > 0 and outcome.failed == 0


def test_a_call_past_its_deadline_is_interrupted_soon_after() -> None:
    call, dog = _Call(), Watchdog()
    start = time.perf_counter()
    with dog.watch(call, start + 0.1):
        assert call.stopped.wait(2.0)
    assert 0.1 <= time.perf_counter() - start < 0.1 + 10 * watchdog.POLL


def test_a_call_that_ends_before_its_deadline_is_left_alone() -> None:
    call, dog = _Call(), Watchdog()
    for _ in range(3):
        with dog.watch(call, time.perf_counter() + 0.2):
            pass
    time.sleep(0.4)
    assert call.interrupts == 0


def test_a_call_still_running_is_interrupted_again() -> None:
    # an interrupt the call did not act on comes again
    call, dog = _Call(), Watchdog()
    with dog.watch(call, time.perf_counter()):
        time.sleep(6 * watchdog.POLL)
    assert call.interrupts >= 2


def test_the_watchdog_wakes_from_its_idle_sleep_for_a_new_call() -> None:
    call, dog = _Call(), Watchdog()
    with dog.watch(_Call(), time.perf_counter() + 10):
        pass
    time.sleep(watchdog.IDLE + 3 * watchdog.POLL)  # long enough to fall asleep
    with dog.watch(call, time.perf_counter() + 0.05):
        assert call.stopped.wait(2.0)


def test_no_deadline_is_not_watched() -> None:
    call, dog = _Call(), Watchdog()
    with dog.watch(call, None):
        time.sleep(2 * watchdog.POLL)
    assert call.interrupts == 0
