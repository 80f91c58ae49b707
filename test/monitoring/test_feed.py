"""monitoring.feed.PipelineFeed (ROS-free): arrival order on its own thread, rejections and
failures counted and reported, the dropped messages reported as lost, statuses under the lock."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.io.wire_format import INPUT_SPEED_TOPIC, VIBRATION_TOPIC
from planetary_monitor.monitoring.feed import PipelineFeed
from planetary_monitor.status import CheckStatus, Level


class FakePipeline:
    """Records the calls (and their thread) in order; fails on a block of sequence 13."""

    config = None

    def __init__(self):
        self.calls, self.threads = [], set()

    def _record(self, *call):
        self.calls.append(call)
        self.threads.add(threading.current_thread().name)

    def add_vibration(self, block, received_s):
        if block.sequence == 13:
            raise FloatingPointError('unlucky block')
        self._record('vibration', block.sequence, received_s)
        return []  # no window completed

    def add_predicted(self, block, received_s):
        self._record('predicted', block.sequence, received_s)

    def add_speed(self, stamp_s, speed_rad_s, received_s):
        self._record('speed', stamp_s, speed_rad_s, received_s)

    def reject(self, now_s, what):
        self._record('reject', now_s, what)

    def count_lost(self, what, n):
        self._record('lost', what, n)

    def statuses(self, now_s):
        return [CheckStatus('planetary_monitor: data quality', Level.OK, f'at {now_s}', 'rig')]


def block(seq, n=100):
    return SampleBlock(seq * 0.1, 1000.0, seq, 150.0, ('accel_x',), np.zeros((1, n)))


@pytest.fixture
def feed():
    made = []

    def make(**kw):
        pipeline = FakePipeline()
        events = []
        f = PipelineFeed(
            pipeline,
            kw.pop('max_messages', 100),
            kw.pop('max_samples', 10_000),
            on_reject=lambda topic, reason: events.append(('reject', topic, reason)),
            on_error=lambda topic, exc: events.append(('error', topic, str(exc))),
            clock=lambda: 42.0,
            name='feed.test',
        )
        made.append(f)
        return f, pipeline, events

    yield make
    for f in made:
        f.close()


def test_messages_reach_the_pipeline_in_arrival_order_on_its_thread(feed):
    f, pipeline, events = feed()
    f.add_speed(0.5, 150.0, 1.0)
    f.add_vibration(block(0), 1.1)
    f.add_predicted(block(0), 1.2)
    f.reject(INPUT_SPEED_TOPIC, 'no joint input_shaft', 1.3)
    assert f.wait_idle(5.0)
    assert pipeline.calls == [
        ('speed', 0.5, 150.0, 1.0),
        ('vibration', 0, 1.1),
        ('predicted', 0, 1.2),
        ('reject', 1.3, 'gearbox/input_speed: no joint input_shaft'),
    ]
    assert pipeline.threads == {'feed.test'}
    assert f.rejected == 1 and events == [('reject', INPUT_SPEED_TOPIC, 'no joint input_shaft')]


def test_a_pipeline_failure_is_reported_and_rejected_and_the_feed_goes_on(feed):
    f, pipeline, events = feed()
    f.add_vibration(block(13), 1.0)
    f.add_vibration(block(14), 1.1)
    assert f.wait_idle(5.0)
    assert events[0] == ('error', VIBRATION_TOPIC, 'unlucky block')
    assert events[1][:2] == ('reject', VIBRATION_TOPIC)
    assert 'not analysable (FloatingPointError: unlucky block)' in events[1][2]
    assert ('vibration', 14, 1.1) in pipeline.calls
    assert any(c[0] == 'reject' and c[1] == 42.0 for c in pipeline.calls)  # the feed's clock
    assert f.rejected == 1


def test_a_full_inbox_drops_the_oldest_and_reports_them_lost(feed):
    f, pipeline, _ = feed(max_messages=4, max_samples=10_000)
    with f.lock:  # the pipeline busy: nothing leaves the inbox
        for seq in range(10):
            f.add_vibration(block(seq), float(seq))
        assert len(f.inbox) <= 4
    assert f.wait_idle(5.0)
    statuses = f.statuses(9.0)
    assert statuses[0].message == 'at 9.0'
    lost = [c for c in pipeline.calls if c[0] == 'lost']
    assert sum(c[2] for c in lost) == f.lost >= 5
    assert 'inbox full, oldest dropped:' in lost[0][1] and 'on gearbox/vibration' in lost[0][1]
    kept = [c[1] for c in pipeline.calls if c[0] == 'vibration']
    assert kept == sorted(kept) and kept[-1] == 9  # the newest kept, in order


def test_reconfigure_and_close(feed):
    f, pipeline, _ = feed()
    f.reconfigure('new config')
    assert pipeline.config == 'new config'
    f.close()
    f.add_speed(0.0, 1.0, 0.0)  # after close: queued, never run
    assert not f.wait_idle(0.05)
