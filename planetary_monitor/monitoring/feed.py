"""The monitoring pipeline on a worker thread of its own, fed in arrival order (ROS-free).

A :class:`PipelineFeed` is what the spectral-comparison node's callbacks hand their decoded
messages to: they only enqueue (into a :class:`~planetary_monitor.monitoring.inbox.BoundedInbox`
of at most ``max_messages`` messages and ``max_samples`` samples; when full the oldest are
dropped and reported as lost under ``data quality``), so a callback never holds the executor
and memory stays bounded however fast the messages come. The worker runs the
:class:`~planetary_monitor.monitoring.pipeline.MonitoringPipeline` on them one by one; one lock
guards the pipeline between the worker and :meth:`PipelineFeed.statuses`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.io.wire_format import (
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
)
from planetary_monitor.monitoring.config import PipelineConfig
from planetary_monitor.monitoring.inbox import BoundedInbox
from planetary_monitor.monitoring.pipeline import MonitoringPipeline
from planetary_monitor.monitoring.trend import trend_status
from planetary_monitor.status import CheckStatus

__all__ = ['PipelineFeed']

VIBRATION, PREDICTED, SPEED = VIBRATION_TOPIC, PREDICTED_MESH_TOPIC, INPUT_SPEED_TOPIC


def _nothing(*args: Any) -> None:
    """The default callback: nothing."""


class PipelineFeed:
    """A pipeline fed through a bounded inbox by its own worker thread.

    Parameters
    ----------
    pipeline : MonitoringPipeline
        The pipeline (used from the worker thread and under :attr:`lock` only).
    max_messages : int
        Most messages queued.
    max_samples : int
        Most samples queued.
    on_trend : callable, optional
        ``on_trend(end_s, status)``: the trend record (``monitoring.trend``) of every
        completed analysis window, from the worker thread.
    on_reject : callable, optional
        ``on_reject(topic, reason)`` for every message rejected (counted under data quality).
    on_error : callable, optional
        ``on_error(topic, exc)`` when the pipeline fails on a message (then also rejected).
    clock : callable, optional
        ``clock() -> s``: the node clock, for the stamp of a rejection by the worker.
    name : str, optional
        The worker thread's name.
    """

    def __init__(
        self,
        pipeline: MonitoringPipeline,
        max_messages: int,
        max_samples: int,
        *,
        on_trend: Callable[[float, CheckStatus], None] = _nothing,
        on_reject: Callable[[str, str], None] = _nothing,
        on_error: Callable[[str, Exception], None] = _nothing,
        clock: Callable[[], float] = time.time,
        name: str = 'pipeline',
    ):
        self.pipeline = pipeline
        self._on_trend, self._on_reject, self._on_error = on_trend, on_reject, on_error
        self._clock = clock
        self.lock = threading.Lock()
        """Guards the pipeline (held by the worker while it runs a message)."""
        self.inbox = BoundedInbox(max_messages, max_samples)
        self.rejected = 0
        """Messages rejected so far."""
        self.lost = 0
        """Messages dropped from the full inbox so far."""
        self._worker = threading.Thread(target=self._work, name=name, daemon=True)
        self._worker.start()

    # ------------------------------------------------------------------ inputs
    def add_vibration(self, block: SampleBlock, received_s: float) -> None:
        """Queue a measured block.

        Parameters
        ----------
        block : SampleBlock
            The block [m/s^2].
        received_s : float
            Arrival time on the node clock [s] (staleness is judged on it).
        """
        self.inbox.put(
            VIBRATION,
            (VIBRATION, self.pipeline.add_vibration, (block,), received_s),
            block.samples.size,
        )

    def add_predicted(self, block: SampleBlock, received_s: float) -> None:
        """Queue a predicted mesh-deflection block.

        Parameters
        ----------
        block : SampleBlock
            The block [m].
        received_s : float
            Arrival time on the node clock [s].
        """
        self.inbox.put(
            PREDICTED,
            (PREDICTED, self.pipeline.add_predicted, (block,), received_s),
            block.samples.size,
        )

    def add_speed(self, stamp_s: float, speed_rad_s: float, received_s: float) -> None:
        """Queue an input-speed sample.

        Parameters
        ----------
        stamp_s : float
            Its stamp [s].
        speed_rad_s : float
            The input speed [rad/s].
        received_s : float
            Arrival time on the node clock [s].
        """
        args = (stamp_s, speed_rad_s)
        self.inbox.put(SPEED, (SPEED, self.pipeline.add_speed, args, received_s))

    def reject(self, topic: str, reason: str, now_s: float) -> None:
        """Count a message that cannot be used (it reaches data quality in arrival order).

        Parameters
        ----------
        topic : str
            Where it came from.
        reason : str
            Why it is rejected.
        now_s : float
            The node clock [s].
        """
        self.rejected += 1
        self.inbox.put(topic, (topic, self.pipeline.reject, (now_s, f'{topic}: {reason}'), None))
        self._on_reject(topic, reason)

    # ------------------------------------------------------------------ the worker
    def _work(self) -> None:
        """The pipeline's thread: messages in arrival order, until None."""
        while True:
            item = self.inbox.get()
            if item is None:
                return
            topic, call, args, received_s = item
            with self.lock:
                self._report_lost()
                self._guard(topic, call, args, received_s)
            self.inbox.task_done()

    def _guard(self, topic: str, call, args, received_s) -> None:
        """The pipeline must not stop the feed: an exception is reported and rejected.
        Staleness is judged on the node clock at arrival (``received_s``), so replayed
        recordings with old stamps are fresh while they flow."""
        try:
            if received_s is None:
                result = call(*args)
            else:
                result = call(*args, received_s=received_s)
            if topic == VIBRATION and result:
                for window in result:  # one trend record per completed window
                    self._on_trend(window.end_s, trend_status(window, self.pipeline.config))
        except Exception as exc:  # noqa: BLE001
            self._on_error(topic, exc)
            self.reject(topic, f'not analysable ({type(exc).__name__}: {exc})', self._clock())

    def _report_lost(self) -> None:
        """Messages dropped from the full inbox go to the pipeline's data quality (lock held)."""
        lost = self.inbox.take_lost()
        if lost:
            self.lost += sum(lost.values())
            what = ', '.join(f'{n} on {topic}' for topic, n in sorted(lost.items()))
            self.pipeline.count_lost(f'inbox full, oldest dropped: {what}', sum(lost.values()))

    # ------------------------------------------------------------------ outputs
    def statuses(self, now_s: float) -> list[CheckStatus]:
        """The pipeline's statuses (``MonitoringPipeline.statuses``), the lost ones counted.

        Parameters
        ----------
        now_s : float
            The node clock [s].

        Returns
        -------
        list of CheckStatus
            One per check.
        """
        with self.lock:
            self._report_lost()
            return self.pipeline.statuses(now_s)

    def reconfigure(self, config: PipelineConfig) -> None:
        """Give the pipeline a new configuration (between two messages).

        Safe for the fields that may change at run time: the pipeline reads its config at
        every call; the fields that shape its state (window, baseline bins ...) are read-only
        parameters.

        Parameters
        ----------
        config : PipelineConfig
            The new configuration.
        """
        with self.lock:
            self.pipeline.config = config

    def wait_idle(self, timeout_s: float = 10.0) -> bool:
        """Wait until every message queued so far has been through the pipeline.

        Parameters
        ----------
        timeout_s : float, optional
            Longest wait [s].

        Returns
        -------
        bool
            False when the wait timed out.
        """
        deadline = time.monotonic() + timeout_s
        while self.inbox.unfinished:
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    def close(self, timeout_s: float = 30.0) -> None:
        """Stop the worker after the messages queued before.

        Parameters
        ----------
        timeout_s : float, optional
            Longest wait for it [s].
        """
        if self._worker.is_alive():
            self.inbox.put('', None, 0)
            self._worker.join(timeout=timeout_s)
