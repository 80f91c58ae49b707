"""planetary_monitor.nodes._periodic.PeriodicThread (the sensor's and simulator's own threads),
against a stand-in node: schedule, errors, stopping."""

from __future__ import annotations

import threading
import time

import pytest

from planetary_monitor.nodes._periodic import PeriodicThread


class FakeContext:
    def __init__(self):
        self.running = True

    def ok(self):
        return self.running


class FakeNode:
    def __init__(self):
        self.errors: list[str] = []
        self.context = FakeContext()

    def get_logger(self):
        return self

    def error(self, msg, throttle_duration_sec=None):
        self.errors.append(msg)


def _wait(cond, timeout_s=3.0):
    end = time.monotonic() + timeout_s
    while not cond():
        assert time.monotonic() < end, 'timed out'
        time.sleep(0.005)


def test_ticks_on_schedule_and_stop_joins():
    node, ticks = FakeNode(), []
    t = PeriodicThread(node, 0.02, lambda: ticks.append(time.monotonic()), 'test.periodic').start()
    _wait(lambda: len(ticks) >= 25)
    t.stop()
    n = len(ticks)
    assert not any(th.name == 'test.periodic' for th in threading.enumerate())
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    assert sum(gaps) / len(gaps) == pytest.approx(0.02, rel=0.25)  # no drift, no bunching
    time.sleep(0.1)
    assert len(ticks) == n


def test_a_stall_does_not_bunch_the_following_ticks():
    """On a simulated clock (the loop run in the test's thread): the late tick runs at once,
    then the schedule restarts from it, the missed ticks are not made up in a burst."""
    node, ticks, now = FakeNode(), [], [0.0]

    def tick():
        ticks.append(now[0])
        if len(ticks) == 3:
            now[0] += 0.2  # the tick stalls: ten periods late
        if len(ticks) == 8:
            t.request_stop()

    def wait(timeout_s):
        now[0] += max(0.0, timeout_s)  # as Event.wait: no waiting backwards
        return t._stopping.is_set()

    t = PeriodicThread(node, 0.02, tick, 'test.stall', clock=lambda: now[0], wait=wait)
    t._run()
    assert ticks == pytest.approx([0.02, 0.04, 0.06, 0.26, 0.28, 0.30, 0.32, 0.34])


def test_an_exception_is_logged_and_the_thread_goes_on():
    node, calls = FakeNode(), []

    def tick():
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError('bad block')

    t = PeriodicThread(node, 0.01, tick, 'test.errors').start()
    _wait(lambda: len(calls) >= 5)
    t.stop()
    assert node.errors == ['test.errors: RuntimeError: bad block']


def test_request_stop_from_the_tick_and_context_shutdown():
    node, calls = FakeNode(), []
    t = PeriodicThread(
        node, 0.01, lambda: (calls.append(1), t.request_stop()), 'test.self_stop'
    ).start()
    _wait(lambda: not t._thread.is_alive())
    assert len(calls) == 1
    node2, calls2 = FakeNode(), []
    t2 = PeriodicThread(node2, 0.01, lambda: calls2.append(1), 'test.shutdown').start()
    _wait(lambda: len(calls2) >= 2)
    node2.context.running = False  # rclpy.shutdown(): the thread ends by itself
    _wait(lambda: not t2._thread.is_alive())
    t2.stop()


def test_rejects_a_non_positive_period():
    with pytest.raises(ValueError, match='period_s'):
        PeriodicThread(FakeNode(), 0.0, lambda: None, 'x')
