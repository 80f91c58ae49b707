"""A node's own periodic thread: the sensor's source reads and the simulator's block
publishing run on one of these instead of an executor timer, so the executor callbacks stay
short (a long callback holds a pool thread of the ``monitor`` process's
``MultiThreadedExecutor`` and the other nodes' callbacks wait behind it).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

__all__ = ['PeriodicThread']


class PeriodicThread:
    """Calls ``tick()`` every ``period_s`` seconds on a daemon thread until :meth:`stop`,
    :meth:`request_stop` or the shutdown of the node's ROS context.

    Ticks keep to a fixed schedule (``time.monotonic``); after a stall the late tick runs at
    once and the schedule restarts from it, so ticks never bunch up. An exception in a tick
    is logged on the node's logger (at most every 10 s) and the thread goes on; one raised
    while the context is shutting down ends the thread quietly.

    Parameters
    ----------
    node : rclpy.node.Node
        The node (its logger, and its context: the thread ends when it shuts down).
    period_s : float
        Tick period [s] (> 0).
    tick : callable
        ``tick()``, on the thread.
    name : str
        The thread's name.
    clock : callable, optional
        ``clock() -> s``, monotonic (default ``time.monotonic``).
    wait : callable, optional
        ``wait(timeout_s) -> stopping`` (default: wait on the stop event); with ``clock``,
        for a schedule tested without real time.
    """

    def __init__(
        self,
        node,
        period_s: float,
        tick: Callable[[], None],
        name: str,
        clock: Callable[[], float] = time.monotonic,
        wait: Callable[[float], bool] | None = None,
    ):
        if not period_s > 0:
            raise ValueError(f'period_s must be > 0, got {period_s!r}')
        self._node = node
        self._period_s = float(period_s)
        self._tick = tick
        self._stopping = threading.Event()
        self._clock = clock
        self._wait = wait or self._stopping.wait
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)

    @property
    def name(self) -> str:
        return self._thread.name

    def start(self) -> PeriodicThread:
        self._thread.start()
        return self

    def request_stop(self) -> None:
        """Stop after the current tick, without waiting (callable from the tick itself)."""
        self._stopping.set()

    def stop(self, timeout_s: float = 5.0) -> None:
        """Stop and join (unless called from the thread itself)."""
        self._stopping.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=timeout_s)

    def _run(self) -> None:
        deadline = self._clock()
        while True:
            deadline += self._period_s
            now = self._clock()
            if deadline < now:
                deadline = now
            if self._wait(deadline - now) or not self._node.context.ok():
                return
            try:
                self._tick()
            except Exception as exc:  # noqa: BLE001 - the thread must outlive one bad tick
                if not self._node.context.ok():
                    return
                self._node.get_logger().error(
                    f'{self.name}: {type(exc).__name__}: {exc}', throttle_duration_sec=10.0
                )
