"""Block continuity through the pipeline: on one stream, a block whose stamp jumps ahead or
back, a repeated sequence number and a skipped one, each with and without the stamp
agreeing. A window never holds samples from both sides of a discontinuity, the event is
counted in the next window's data-quality status, and a restart that loses no samples does
not throw the buffer away."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.pipeline import MonitoringPipeline, PipelineConfig
from planetary_monitor.status import Level

FS, N = 1024.0, 256
D = N / FS  # block duration [s]; a window is four blocks
CONFIG = PipelineConfig(window_s=4 * D, overlap=0.5, input_delay_s=0.0, alarm_k=1, alarm_n=1)
BEFORE, AFTER = 1.0, 2.0  # sine amplitudes before and from the event block on
SEQ0 = 200


@pytest.fixture(scope='module')
def gs():
    return load_gearset('dong2021')


def block(seq, stamp, amplitude, fs=FS):
    t = stamp + np.arange(N) / fs
    x = amplitude * np.sin(2 * np.pi * 64.0 * t)  # whole periods in every window: rms = a/sqrt 2
    return SampleBlock(stamp, fs, seq, 157.08, ('a',), x[None, :])


def run(gs, dseq, dstamp, *, before=3, after=12):
    """``before`` contiguous blocks, then one whose sequence is ``dseq`` and stamp ``dstamp``
    block durations off the next expected ones, then ``after`` blocks continuing it.
    Returns (the event block, the windows completed from it on)."""
    pipe = MonitoringPipeline(gs, CONFIG)
    for i in range(before):
        pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    event = block(SEQ0 + before + dseq, (before + dstamp) * D, AFTER)
    windows = pipe.add_vibration(event)
    for i in range(after):
        windows += pipe.add_vibration(
            block(event.sequence + 1 + i, event.end_stamp_s + i * D, AFTER)
        )
    return event, windows


def rms(window):
    return window.indicators['rms']


def quality(window):
    (status,) = [s for s in window.statuses if s.name.endswith('data quality')]
    return status


# (sequence step beyond +1, stamp step beyond one block [block durations], what it is)
RESTARTED = [
    (0, 0.5, ['1 timestamp jumps']),  # (a) samples lost, the sequence says none
    (0, 20.0, ['1 timestamp jumps']),
    (0, -0.5, ['1 timestamp jumps']),  # (b) overlapping the previous block
    (0, -1.0, ['1 timestamp jumps']),  # (b) the previous block's stamp again
    (0, -3.0, ['1 timestamp jumps']),  # (b) back to the stream's start
    (2, 2.0, ['2 blocks lost']),  # (d) lost blocks, the stamp agrees
    (2, 0.0, ['2 blocks lost', '1 timestamp jumps']),  # (d) lost, the stamp says none
    (2, 5.0, ['2 blocks lost', '1 timestamp jumps']),  # (d) lost, the stamp disagrees
    (-1, 2.0, ['1 timestamp jumps', '1 sequence restarts']),  # (c) repeated, time skipped
    (-1, 0.5, ['1 timestamp jumps', '1 sequence restarts']),
    (-150, 4.0, ['1 timestamp jumps', '1 sequence restarts']),  # far back, time skipped
]


@pytest.mark.parametrize('dseq, dstamp, problems', RESTARTED)
def test_a_discontinuity_restarts_the_buffer_and_is_reported(gs, dseq, dstamp, problems):
    event, windows = run(gs, dseq, dstamp)
    assert windows, 'the analysis resumes after the discontinuity'
    # the three blocks before it never reach a window: none holds samples of both sides
    assert all(rms(w) == pytest.approx(AFTER / math.sqrt(2), rel=1e-6) for w in windows)
    assert windows[0].start_s == pytest.approx(event.stamp_s)
    first = quality(windows[0])
    assert first.level == Level.ERROR
    assert all(p in first.message for p in problems), first.message
    # the three blocks buffered before it were in no window: reported, not lost silently
    assert '0.75 s of buffered samples not analysed' in first.message
    assert first.values_dict()['unanalysed_s'] == '0.75'
    assert quality(windows[-1]).level == Level.OK


def test_only_what_no_window_covered_is_reported_not_analysed(gs):
    # five blocks: the first window covers blocks 0-3; after its hop blocks 2-4 are buffered,
    # of which only block 4 is in no window yet
    event, windows = run(gs, 0, 1.0, before=5)
    assert windows[0].start_s == pytest.approx(event.stamp_s)
    assert '0.25 s of buffered samples not analysed' in quality(windows[0]).message


# repeated or earlier sequence numbers on a block starting where the previous one ended: the
# publisher's counter restarted, no sample was lost, so the buffer goes on
@pytest.mark.parametrize('dseq', [-1, -3, -150])
def test_a_counter_restart_without_a_time_gap_keeps_the_buffer(gs, dseq):
    event, windows = run(gs, dseq, 0.0)
    spanning = [w for w in windows if w.start_s < event.stamp_s < w.end_s]
    assert spanning, 'the samples on both sides are contiguous: one window may hold both'
    first = quality(windows[0])
    assert first.level == Level.ERROR and '1 sequence restarts' in first.message
    assert 'timestamp jumps' not in first.message
    assert first.values_dict()['restarts'] == '1'
    assert quality(windows[-1]).level == Level.OK


@pytest.mark.parametrize('dseq, dstamp', [(-1, -1.0), (-2, -2.0), (-1, -0.5)])
def test_a_duplicate_block_is_counted_and_not_analysed(gs, dseq, dstamp):
    pipe = MonitoringPipeline(gs, CONFIG)
    for i in range(3):
        pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    twice = block(SEQ0 + 3 + dseq, (3 + dstamp) * D, BEFORE)
    bad = SampleBlock(twice.stamp_s, FS, twice.sequence, 157.08, ('a',), np.full((1, N), np.nan))
    assert pipe.add_vibration(bad) == []
    windows = []
    for i in range(3, 12):
        windows += pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    assert windows[0].start_s == 0.0, 'the blocks around it are one stream'
    first = quality(windows[0])
    assert '1 duplicate/out-of-order blocks' in first.message
    assert 'non-finite' not in first.message, 'its samples are never buffered'
    assert all(rms(w) == pytest.approx(BEFORE / math.sqrt(2), rel=1e-6) for w in windows)


def test_a_late_block_is_counted_and_not_analysed(gs):
    pipe = MonitoringPipeline(gs, CONFIG)
    for i in (0, 1, 3):  # 2 missing: the buffer restarts at 3
        pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    late = SampleBlock(2 * D, FS, SEQ0 + 2, 157.08, ('a',), np.full((1, N), np.nan))
    assert pipe.add_vibration(late) == []
    windows = []
    for i in range(4, 12):
        windows += pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    assert windows[0].start_s == pytest.approx(3 * D)
    message = quality(windows[0]).message
    assert '1 blocks lost' in message and '1 duplicate/out-of-order blocks' in message
    assert 'non-finite' not in message


def test_a_stamp_within_the_tolerance_is_no_event(gs):
    event, windows = run(gs, 0, 0.5e-3 / D)
    assert windows[0].start_s == 0.0
    assert {quality(w).level for w in windows} == {Level.OK}


def test_a_sample_rate_within_the_tolerance_is_no_event(gs):
    # a reported rate 1e-6 off the last (an estimated rate): the same stream, not a restart
    pipe = MonitoringPipeline(gs, CONFIG)
    windows, stamp = [], 0.0
    for i in range(12):
        fs = FS * (1 + 1e-6 * (i % 2))
        windows += pipe.add_vibration(block(SEQ0 + i, stamp, BEFORE, fs))
        stamp += N / fs
    assert [w.start_s for w in windows[:2]] == [0.0, pytest.approx(2 * D)]
    assert {quality(w).level for w in windows} == {Level.OK}


def test_a_sample_rate_change_restarts_the_buffer(gs):
    pipe = MonitoringPipeline(gs, CONFIG)
    for i in range(3):
        pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    windows, stamp = [], 3 * D
    for i in range(3, 16):
        windows += pipe.add_vibration(block(SEQ0 + i, stamp, AFTER, 2 * FS))
        stamp += N / (2 * FS)
    assert windows[0].start_s == pytest.approx(3 * D)
    assert all(rms(w) == pytest.approx(AFTER / math.sqrt(2), rel=1e-6) for w in windows)
    first = quality(windows[0]).message
    assert '1 sample-rate changes' in first and '0.75 s of buffered samples not analysed' in first


def test_events_before_a_counter_restart_are_still_reported(gs):
    """Blocks lost, then the counter restarting before the next window: both are counted
    (resynchronising on the restart forgets no earlier event)."""
    pipe = MonitoringPipeline(gs, CONFIG)
    for i in range(3):
        pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    pipe.add_vibration(block(SEQ0 + 5, 5 * D, BEFORE))  # 2 lost, the stamp agrees
    windows = pipe.add_vibration(block(SEQ0 + 5, 6 * D, BEFORE))  # repeated, time goes on
    for i in range(7, 14):
        windows += pipe.add_vibration(block(SEQ0 + i - 1, i * D, BEFORE))
    message = quality(windows[0]).message
    assert '2 blocks lost' in message and '1 sequence restarts' in message, message
    assert windows[0].start_s == pytest.approx(5 * D)


def test_a_discontinuity_is_published_at_once_and_at_the_end_of_the_stream(gs):
    """Between windows (and when the stream ends before the next one) the data-quality
    status already carries what happened since the last window."""
    pipe = MonitoringPipeline(gs, CONFIG)
    for i in range(5):  # a window [0, 1) s, then block 4 in no window yet
        pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))

    def now():
        (status,) = [s for s in pipe.statuses(10.0) if s.name.endswith('data quality')]
        return status

    assert now().level == Level.OK and now().message == 'no data-quality problems'
    pipe.add_vibration(block(SEQ0 + 8, 8 * D, BEFORE))  # 3 blocks lost: the stream ends
    status = now()
    assert status.level == Level.ERROR
    assert '3 blocks lost since the last window' in status.message
    assert '0.25 s of buffered samples not analysed' in status.message
    assert status.values_dict()['missing_blocks'] == '3'
    windows = []
    for i in range(9, 16):  # the stream resumes: the next window reports it, then OK
        windows += pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    assert '3 blocks lost' in quality(windows[0]).message
    assert now().level == Level.OK


def _jittered_stream(gs, config, jitter_s):
    """Twelve contiguous blocks whose stamps are alternately ``jitter_s`` late: the pipeline
    and the windows."""
    pipe = MonitoringPipeline(gs, config)
    windows = []
    for i in range(12):
        windows += pipe.add_vibration(block(SEQ0 + i, i * D + jitter_s * (i % 2), BEFORE))
    return pipe, windows


def test_the_stamp_tolerance_is_a_pipeline_parameter(gs):
    """A DAQ whose stamps jitter by 2 ms: a timestamp jump at every block at the default 1 ms
    tolerance (no window ever completes), one stream with stamp_tolerance_s raised to 3 ms."""
    pipe, windows = _jittered_stream(gs, CONFIG, 2e-3)
    assert windows == []
    (status,) = [s for s in pipe.statuses(10.0) if s.name.endswith('data quality')]
    assert '11 timestamp jumps since the last window' in status.message
    pipe, windows = _jittered_stream(gs, dataclasses.replace(CONFIG, stamp_tolerance_s=3e-3), 2e-3)
    assert windows[0].start_s == 0.0, 'one stream: the buffer never restarted'
    assert {quality(w).level for w in windows} == {Level.OK}


def test_the_rate_tolerance_is_a_pipeline_parameter(gs):
    """Reported rates alternating 1e-3 (relative) apart: rate changes at the default 1e-4,
    one stream with sample_rate_tolerance 2e-3."""
    for tolerance, ok in ((1e-4, False), (2e-3, True)):
        pipe = MonitoringPipeline(gs, dataclasses.replace(CONFIG, sample_rate_tolerance=tolerance))
        windows, stamp = [], 0.0
        for i in range(12):
            fs = FS * (1 + 1e-3 * (i % 2))
            windows += pipe.add_vibration(block(SEQ0 + i, stamp, BEFORE, fs))
            stamp += N / fs
        levels = {quality(w).level for w in windows}
        assert (levels == {Level.OK}) is ok, (tolerance, [quality(w).message for w in windows])


def test_the_reordering_depth_is_a_pipeline_parameter(gs):
    """A block of five blocks back sent again with its own stamp: a duplicate within the
    default 64 blocks of reordering, a restart of the counter (far back, the time went back)
    with max_reorder 2."""
    for depth, expected in ((64, '1 duplicate/out-of-order blocks'), (2, '1 sequence restarts')):
        pipe = MonitoringPipeline(gs, dataclasses.replace(CONFIG, max_reorder=depth))
        for i in range(6):
            pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
        pipe.add_vibration(block(SEQ0, 0.0, BEFORE))
        windows = []
        for i in range(6, 14):
            windows += pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
        messages = [quality(w).message for w in windows]
        assert any(expected in m for m in messages), (depth, messages)


def test_a_retransmission_past_the_received_end_keeps_the_new_samples(gs):
    """A short read: block 3 comes with half its samples, then again, whole, from the same
    stamp. The second half is kept (the overlap dropped, counted as duplicate samples) and
    the stream goes on: one window spans the block, no timestamp jump, nothing lost."""
    pipe = MonitoringPipeline(gs, CONFIG)
    windows = []
    for i in range(3):
        windows += pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    whole = block(SEQ0 + 3, 3 * D, BEFORE)
    short = SampleBlock(whole.stamp_s, FS, whole.sequence, 157.08, ('a',), whole.samples[:, :100])
    windows += pipe.add_vibration(short)
    windows += pipe.add_vibration(whole)
    for i in range(4, 12):
        windows += pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    assert [w.start_s for w in windows[:2]] == [0.0, pytest.approx(2 * D)]
    first = quality(windows[0])
    assert first.level == Level.ERROR
    assert first.message == '100 duplicate samples of 1 retransmitted blocks dropped'
    assert first.values_dict()['duplicate_samples'] == '100'
    assert all(rms(w) == pytest.approx(BEFORE / math.sqrt(2), rel=1e-6) for w in windows)
    assert quality(windows[-1]).level == Level.OK


def test_a_repeated_block_within_the_stamp_tolerance_of_the_end_is_still_a_duplicate(gs):
    """Re-sent with one sample more than received (under the 1 ms tolerance at 1024 Hz): the
    same block again, dropped whole as a duplicate; the next block continues the stream."""
    pipe = MonitoringPipeline(gs, CONFIG)
    for i in range(3):
        pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    again = block(SEQ0 + 2, 2 * D, BEFORE)
    longer = np.concatenate([again.samples, [[np.nan]]], axis=1)
    assert pipe.add_vibration(SampleBlock(2 * D, FS, SEQ0 + 2, 157.08, ('a',), longer)) == []
    windows = []
    for i in range(3, 12):
        windows += pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    assert windows[0].start_s == 0.0
    message = quality(windows[0]).message
    assert message == '1 duplicate/out-of-order blocks', message


def test_a_stamp_tolerance_not_under_half_a_block_is_reported(gs):
    """At 0.2 s, 0.25 s blocks cannot be told from the next ones by their stamps (a block sent
    twice would be a restart that loses nothing): data quality names the parameter."""
    pipe = MonitoringPipeline(gs, dataclasses.replace(CONFIG, stamp_tolerance_s=0.2))
    windows = []
    for i in range(8):
        windows += pipe.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    message = quality(windows[0]).message
    assert quality(windows[0]).level == Level.ERROR
    assert (
        'stamp_tolerance_s 0.2 s is not under half the block duration 0.25 s: repeated, '
        'lost and next blocks cannot be told apart by their stamps'
    ) in message, message
    fine = MonitoringPipeline(gs, dataclasses.replace(CONFIG, stamp_tolerance_s=0.1))
    windows = []
    for i in range(8):
        windows += fine.add_vibration(block(SEQ0 + i, i * D, BEFORE))
    assert {quality(w).level for w in windows} == {Level.OK}
