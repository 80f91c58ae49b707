"""monitoring.inbox.BoundedInbox: bounded by count and weight, drops the oldest, counts lost."""

from __future__ import annotations

import threading

import pytest

from planetary_monitor.monitoring.inbox import BoundedInbox


def test_fifo_within_bounds():
    box = BoundedInbox(4, 100)
    for i in range(3):
        assert box.put('a', i, 10) == 0
    assert [box.get() for _ in range(3)] == [0, 1, 2]
    assert box.take_lost() == {}


def test_count_bound_drops_the_oldest_and_counts_per_topic():
    box = BoundedInbox(3, 10**9)
    for i in range(5):
        box.put('vib' if i % 2 == 0 else 'speed', i)
    assert len(box) == 3
    assert [box.get() for _ in range(3)] == [2, 3, 4]
    assert box.take_lost() == {'vib': 1, 'speed': 1}
    assert box.take_lost() == {}  # cleared


def test_weight_bound_keeps_memory_bounded():
    box = BoundedInbox(1000, 1000)
    for i in range(100):
        box.put('vib', i, 300)
        assert box.weight <= 1000
    assert len(box) == 3 and box.take_lost() == {'vib': 97}
    # one item heavier than the bound is held alone, not refused
    box.put('vib', 'huge', 5000)
    assert len(box) == 1 and box.get() == 'huge'


def test_unfinished_counts_processed_not_dropped_items():
    box = BoundedInbox(2, 100)
    for i in range(4):
        box.put('a', i)
    assert box.unfinished == 2
    box.get()
    box.task_done()
    assert box.unfinished == 1


def test_get_blocks_until_an_item_comes():
    box = BoundedInbox(2, 100)
    got = []
    worker = threading.Thread(target=lambda: got.append(box.get()))
    worker.start()
    box.put('a', 'x')
    worker.join(timeout=5)
    assert got == ['x']
    assert box.get(timeout=0.01) is None


def test_bad_bounds():
    with pytest.raises(ValueError, match='>= 1'):
        BoundedInbox(0, 10)
