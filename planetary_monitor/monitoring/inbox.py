"""A bounded, thread-safe FIFO between subscription callbacks and a worker (ROS-free).

:class:`BoundedInbox` holds at most ``max_items`` items and at most ``max_weight`` weight
(for sample blocks: samples). A put that would exceed either bound first drops the oldest
items (a monitor wants the newest data) and counts them per topic; the worker reads and
clears the counts with :meth:`BoundedInbox.take_lost` and reports them. Memory is thus
bounded by ``max_weight`` however fast messages come and however slow the worker is.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Any

__all__ = ['BoundedInbox']


class BoundedInbox:
    """FIFO with a count and a weight bound, dropping the oldest items when full.

    Parameters
    ----------
    max_items : int
        Most items held (>= 1).
    max_weight : int
        Most total weight held (>= 1); one item heavier than this is held alone.
    """

    def __init__(self, max_items: int, max_weight: int):
        if max_items < 1 or max_weight < 1:
            raise ValueError('max_items and max_weight must be >= 1')
        self.max_items = int(max_items)
        self.max_weight = int(max_weight)
        self._items: deque[tuple[str, int, Any]] = deque()
        self._weight = 0
        self._lost: dict[str, int] = {}
        self._unfinished = 0
        self._cond = threading.Condition()

    def put(self, topic: str, item: Any, weight: int = 1) -> int:
        """Append an item, dropping the oldest while the inbox is full.

        Parameters
        ----------
        topic : str
            Where it came from (the lost ones are counted per topic).
        item : object
            The item.
        weight : int, optional
            Its weight (samples) against ``max_weight``.

        Returns
        -------
        int
            How many old items were dropped.
        """
        weight = max(0, int(weight))
        dropped = 0
        with self._cond:
            while self._items and (
                len(self._items) >= self.max_items or self._weight + weight > self.max_weight
            ):
                old_topic, old_weight, _ = self._items.popleft()
                self._weight -= old_weight
                self._unfinished -= 1
                self._lost[old_topic] = self._lost.get(old_topic, 0) + 1
                dropped += 1
            self._items.append((topic, weight, item))
            self._weight += weight
            self._unfinished += 1
            self._cond.notify()
        return dropped

    def get(self, timeout: float | None = None) -> Any:
        """Take the oldest item (blocks).

        Parameters
        ----------
        timeout : float, optional
            Longest wait [s] (None: forever).

        Returns
        -------
        object
            The item, or None after ``timeout`` with nothing.
        """
        with self._cond:
            if not self._cond.wait_for(lambda: self._items, timeout=timeout):
                return None
            _, weight, item = self._items.popleft()
            self._weight -= weight
            return item

    def task_done(self) -> None:
        """The item last taken has been processed."""
        with self._cond:
            self._unfinished -= 1

    @property
    def unfinished(self) -> int:
        """Items put and not yet processed (dropped ones excluded)."""
        return self._unfinished

    def take_lost(self) -> dict[str, int]:
        """Dropped items per topic since the last call (and clear the counts)."""
        with self._cond:
            lost, self._lost = self._lost, {}
        return lost

    def __len__(self) -> int:
        return len(self._items)

    @property
    def weight(self) -> int:
        """The total weight held."""
        return self._weight
