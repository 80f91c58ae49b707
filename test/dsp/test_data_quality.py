"""Tests for planetary_monitor.dsp.data_quality."""

from __future__ import annotations

import numpy as np
import pytest

from planetary_monitor.dsp.data_quality import (
    MAX_SAMPLE_MAGNITUDE,
    BlockContinuityTracker,
    ContinuityCounts,
    assess_samples,
    usable_mask,
)

FS = 25_600.0
N = 4096


def block(n_channels: int = 3, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(N) / FS
    return 0.3 * rng.standard_normal((n_channels, N)) + np.sin(2 * np.pi * 160.0 * t)


# ------------------------------------------------------------ assess_samples
def test_clean_block_is_ok():
    q = assess_samples(block(), full_scale=10.0)
    assert q.ok and q.n_channels == 3
    assert q.summary() == 'ok (3 channels)'
    assert np.all(q.nan_counts == 0) and np.all(q.clip_fractions == 0)
    q2 = assess_samples(block())  # flat-top heuristic: noisy data has no runs
    assert q2.ok and q2.clip_method == 'flat_top'


def test_nan_burst_and_inf_counted_per_channel():
    x = block()
    x[1, 1000:1250] = np.nan  # 250-sample dropout burst
    x[2, 7] = np.inf
    x[2, 8] = -np.inf
    q = assess_samples(x, full_scale=10.0)
    assert not q.ok
    np.testing.assert_array_equal(q.nan_counts, [0, 250, 0])
    np.testing.assert_array_equal(q.inf_counts, [0, 0, 2])
    assert q.nonfinite_channels == (1, 2)
    assert q.channels[1].n_finite == N - 250
    # stats are over the finite samples; a NaN burst is not a dead channel
    assert np.isfinite(q.channels[1].std) and not q.channels[1].flat_line
    assert '1(250)' in q.summary() and '2(2)' in q.summary()


def test_clipping_at_full_scale():
    x = block(2)
    full_scale = 0.8
    clipped = np.clip(x[0], -full_scale, full_scale)
    x[0] = clipped
    q = assess_samples(x, full_scale=full_scale, clip_fraction_threshold=1e-3)
    expected = np.mean(np.abs(clipped) >= full_scale * (1 - 1e-3))
    assert q.clip_method == 'full_scale'
    assert q.channels[0].clip_fraction == pytest.approx(expected)
    assert q.channels[0].clipped and expected > 0.05
    # channel 1 exceeds 0.8 too (it was not clipped by hardware, but samples
    # beyond full scale also count): same rule, reported per channel
    assert q.channels[1].n_clipped == np.sum(np.abs(x[1]) >= full_scale * (1 - 1e-3))
    assert q.clipped_channels == (0, 1)
    # well inside full scale: nothing
    assert not assess_samples(x, full_scale=100.0).clipped_channels


def test_single_sample_at_full_scale_below_threshold():
    x = block(1)
    x[0, 100] = 5.0
    q = assess_samples(x, full_scale=5.0, clip_fraction_threshold=1e-3)
    assert q.channels[0].n_clipped == 1
    assert not q.channels[0].clipped  # 1/4096 < 0.1 %
    assert assess_samples(x, full_scale=5.0, clip_fraction_threshold=0.0).channels[0].clipped


def test_flat_top_clipping_detected_without_full_scale():
    x = block(2)
    x[0] = np.clip(x[0], -0.9, 0.9)  # unknown rail: plateaus at +-0.9
    q = assess_samples(x, full_scale=None, flat_top_min_run=5)
    assert q.clip_method == 'flat_top'
    assert q.clipped_channels == (0,)
    rail = np.abs(x[0]) == 0.9
    # only railed samples in runs >= 5 are counted (noise splits plateaus)
    assert 0 < q.channels[0].n_clipped <= rail.sum()
    assert q.channels[0].clip_fraction > 0.01
    assert q.channels[1].n_clipped == 0
    # a smooth clipped sine: (nearly) every railed sample is in a long plateau
    t = np.arange(N) / FS
    smooth = np.clip(np.sin(2 * np.pi * 160.0 * t), -0.9, 0.9)
    qs = assess_samples(smooth)
    rail = np.abs(smooth) == 0.9
    assert qs.clipped_channels == (0,)
    assert qs.channels[0].n_clipped == rail.sum()


def test_flat_top_run_length_counting_exact():
    x = np.zeros((1, 100))
    x[0, ::2] = np.linspace(-0.5, 0.5, 50)  # varied signal
    x[0, 10:17] = 1.0  # run of 7 at max
    x[0, 40:43] = 1.0  # run of 3 at max: too short
    x[0, 60:66] = -1.0  # run of 6 at min
    q = assess_samples(x, flat_top_min_run=5, clip_fraction_threshold=0.0)
    assert q.channels[0].n_clipped == 7 + 6
    assert q.channels[0].clip_fraction == pytest.approx(0.13)


def test_flat_line_dead_channel():
    x = block(3)
    x[1] = 0.0
    x[2] = np.nan
    q = assess_samples(x)
    assert q.dead_channels == (1, 2)
    # a dead channel is not also reported as flat-top clipped
    assert q.channels[1].n_clipped == 0 and not q.channels[1].clipped
    assert q.channels[1].std == 0.0 and np.isnan(q.channels[2].std)
    assert 'flat-line ch 1,2' in q.summary()


def test_one_dimensional_input_is_one_channel():
    q = assess_samples(np.array([0.0, 1.0, np.nan, 2.0]))
    assert q.n_channels == 1 and q.channels[0].n_nan == 1
    assert q.channels[0].maximum == 2.0 and q.channels[0].minimum == 0.0


@pytest.mark.filterwarnings('error::RuntimeWarning')
def test_samples_beyond_the_magnitude_limit_are_counted_out_of_range_not_in_the_stats():
    x = block()
    clean = x.copy()
    x[1, 100:300] = 1e200  # a wrong DAQ scale: finite, absurd
    x[1, 300] = -2 * MAX_SAMPLE_MAGNITUDE
    x[1, 301] = np.nan
    x[2, 5] = MAX_SAMPLE_MAGNITUDE  # at the limit: still a sample
    q = assess_samples(x, full_scale=10.0)
    np.testing.assert_array_equal(q.out_of_range_counts, [0, 201, 0])
    assert q.out_of_range_channels == (1,)
    ch = q.channels[1]
    assert (ch.n_nan, ch.n_inf, ch.n_out_of_range, ch.n_finite) == (1, 0, 201, N - 202)
    assert ch.n_samples == ch.n_nan + ch.n_inf + ch.n_out_of_range + ch.n_finite
    assert not ch.ok and not q.ok and q.channels[0].ok
    assert q.channels[2].n_out_of_range == 0 and q.channels[2].maximum == MAX_SAMPLE_MAGNITUDE
    # the statistics are over the usable samples only, as with NaN in their place
    as_nan = clean.copy()
    as_nan[1, 100:302] = np.nan
    ref = assess_samples(as_nan, full_scale=10.0).channels[1]
    assert (ch.std, ch.minimum, ch.maximum) == (ref.std, ref.minimum, ref.maximum)
    assert not ch.clipped and not ch.flat_line
    assert 'beyond 1e+30 in magnitude in ch 1(201)' in q.summary()
    assert 'non-finite in ch 1(1)' in q.summary()


@pytest.mark.filterwarnings('error::RuntimeWarning')
def test_a_channel_of_nothing_but_out_of_range_samples_is_dead_like_a_nan_channel():
    x = block(3)
    x[1] = 1e300 * np.sign(x[1])
    x[2] = np.nan
    for method in (None, 10.0):
        q = assess_samples(x, full_scale=method)
        huge, nan = q.channels[1], q.channels[2]
        assert huge.n_out_of_range == N and huge.n_finite == 0
        assert q.dead_channels == (1, 2)
        assert np.isnan(huge.std) and np.isnan(huge.maximum)
        assert (huge.n_clipped, huge.clip_fraction) == (nan.n_clipped, nan.clip_fraction)


def test_usable_mask_is_finite_and_within_the_limit():
    x = np.array([0.0, -1e30, 1e30, 1.0000001e30, -1e200, np.inf, -np.inf, np.nan])
    np.testing.assert_array_equal(
        usable_mask(x), [True, True, True, False, False, False, False, False]
    )


# ------------------------------------------------------- continuity tracker
def feed(tracker: BlockContinuityTracker, seqs, n=N, fs=FS, t0=100.0, rates=None):
    """Feed blocks whose stamps are consistent with their sequence numbers."""
    out = []
    for i, s in enumerate(seqs):
        rate = fs if rates is None else rates[i]
        out.append(tracker.update(s, t0 + s * n / fs, rate, n))
    return out


def test_continuous_stream_is_clean():
    tr = BlockContinuityTracker()
    statuses = feed(tr, range(50))
    assert statuses[0].sequence_status == 'first'
    assert all(s.ok for s in statuses)
    assert tr.total.ok and tr.total.blocks == 50 and tr.total.samples == 50 * N
    assert all(abs(s.stamp_error_s) < 1e-9 for s in statuses[1:])


def test_gap_of_two_blocks_counts_two_missing():
    tr = BlockContinuityTracker()
    statuses = feed(tr, [0, 1, 2, 5, 6])
    gap = statuses[3]
    assert gap.sequence_status == 'gap' and gap.missing_blocks == 2
    # stamps follow the sequence, so the time gap is explained: no discontinuity
    assert not gap.time_discontinuity
    assert tr.window.gaps == 1 and tr.window.missing_blocks == 2
    assert tr.total.missing_blocks == 2


def test_duplicate_and_out_of_order():
    tr = BlockContinuityTracker()
    statuses = feed(tr, [0, 1, 2, 2, 4, 3, 5, 3])
    kinds = [s.sequence_status for s in statuses]
    assert kinds == ['first', 'ok', 'ok', 'duplicate', 'gap', 'out_of_order', 'ok', 'duplicate']
    assert tr.total.duplicates == 2
    assert tr.total.out_of_order == 1
    assert tr.total.missing_blocks == 1  # 3 was missing when 4 arrived
    assert not statuses[3].ok


def test_rate_change_flagged():
    tr = BlockContinuityTracker(rate_tolerance=1e-4)
    rates = [FS, FS, FS * (1 + 5e-5), 12_800.0, 12_800.0]
    statuses = [tr.update(i, 10.0 + i * 0.16, r, N) for i, r in enumerate(rates)]
    assert [s.rate_changed for s in statuses] == [False, False, False, True, False]
    assert tr.total.rate_changes == 1
    assert tr.sample_rate_hz == 12_800.0


def test_timestamp_discontinuity():
    tr = BlockContinuityTracker(stamp_tolerance_s=1e-3)
    dt = N / FS
    stamps = [0.0, dt, 2 * dt + 0.0005, 3 * dt + 0.05, 4 * dt + 0.05, 5 * dt - 1.0]
    statuses = [tr.update(i, s, FS, N) for i, s in enumerate(stamps)]
    assert [s.time_discontinuity for s in statuses] == [False, False, False, True, False, True]
    assert statuses[3].stamp_error_s == pytest.approx(0.0495, abs=1e-9)
    assert statuses[5].stamp_error_s == pytest.approx(-1.05, abs=1e-9)
    assert tr.total.time_discontinuities == 2


def test_window_reset_keeps_totals():
    tr = BlockContinuityTracker()
    feed(tr, [0, 1, 4])
    closed = tr.reset_window()
    assert isinstance(closed, ContinuityCounts)
    assert closed.missing_blocks == 2 and closed.blocks == 3
    assert tr.window.blocks == 0 and tr.window.ok
    feed(tr, [5, 6, 9, 9])
    assert tr.window.missing_blocks == 2 and tr.window.duplicates == 1
    assert tr.window.blocks == 4
    assert tr.total.missing_blocks == 4 and tr.total.duplicates == 1 and tr.total.blocks == 7
    tr.reset()
    assert tr.total.blocks == 0 and tr.last_sequence is None


def test_publisher_restart_and_wraparound():
    tr = BlockContinuityTracker(max_reorder=8)
    statuses = feed(tr, [1000, 1001, 0, 1, 2])
    assert [s.sequence_status for s in statuses] == ['first', 'ok', 'restart', 'ok', 'ok']
    assert tr.total.restarts == 1 and tr.total.duplicates == 0 and tr.total.missing_blocks == 0
    wrap = BlockContinuityTracker(sequence_modulus=2**32)
    seqs = [2**32 - 2, 2**32 - 1, 0, 1]
    st = [wrap.update(s, float(i), 1.0, 1) for i, s in enumerate(seqs)]
    assert [s.sequence_status for s in st] == ['first', 'ok', 'ok', 'ok']
    assert wrap.total.ok


def test_gap_with_inconsistent_stamp_flags_both():
    # block 3 missing, but the stamp of block 4 only advanced by one block:
    # sequence gap AND a timestamp discontinuity of -1 block duration
    tr = BlockContinuityTracker()
    dt = N / FS
    tr.update(0, 0.0, FS, N)
    tr.update(1, dt, FS, N)
    tr.update(2, 2 * dt, FS, N)
    st = tr.update(4, 3 * dt, FS, N)
    assert st.sequence_status == 'gap' and st.missing_blocks == 1
    assert st.time_discontinuity
    assert st.expected_stamp_s == pytest.approx(4 * dt)
    assert st.stamp_error_s == pytest.approx(-dt)
    assert tr.window.time_discontinuities == 1 and tr.window.gaps == 1


def test_a_repeated_or_late_sequence_while_time_goes_on_is_a_restart_checked_by_its_stamp():
    # a duplicate or a late block starts before the end of the last in-sequence block; a
    # repeated number on a block that starts at or after that end is the counter restarting
    tr = BlockContinuityTracker()
    dt = N / FS
    for i in range(3):
        tr.update(i, i * dt, FS, N)
    on = tr.update(2, 3 * dt, FS, N)  # counter repeated, time contiguous: no sample lost
    assert on.sequence_status == 'restart' and not on.time_discontinuity
    assert on.stamp_error_s == pytest.approx(0.0, abs=1e-12)
    assert tr.update(3, 4 * dt, FS, N).sequence_status == 'ok'
    ahead = tr.update(3, 7 * dt, FS, N)  # repeated, and two blocks' time skipped
    assert ahead.sequence_status == 'restart' and ahead.time_discontinuity
    assert ahead.expected_stamp_s == pytest.approx(5 * dt)
    assert ahead.stamp_error_s == pytest.approx(2 * dt)
    late = tr.update(2, 6.5 * dt, FS, N)  # starts before the last block's end: a late block
    dup = tr.update(3, 7 * dt, FS, N)  # the last block again
    assert (late.sequence_status, dup.sequence_status) == ('out_of_order', 'duplicate')
    assert not late.time_discontinuity and not dup.time_discontinuity
    assert (tr.total.restarts, tr.total.time_discontinuities) == (2, 1)
    assert (tr.total.out_of_order, tr.total.duplicates, tr.total.missing_blocks) == (1, 1, 0)


def test_a_restart_far_back_is_checked_by_its_stamp():
    tr = BlockContinuityTracker(max_reorder=8)
    dt = N / FS
    tr.update(1000, 0.0, FS, N)
    tr.update(1001, dt, FS, N)
    on = tr.update(0, 2 * dt, FS, N)  # the counter restarted, the time went on
    assert on.sequence_status == 'restart' and not on.time_discontinuity
    for i in range(1, 20):
        tr.update(i, (2 + i) * dt, FS, N)
    back = tr.update(0, 0.0, FS, N)  # replayed from the start: the time went back
    assert back.sequence_status == 'restart' and back.time_discontinuity
    assert back.stamp_error_s == pytest.approx(-22 * dt)
    assert tr.total.restarts == 2 and tr.total.time_discontinuities == 1


def _three_blocks() -> BlockContinuityTracker:
    tr = BlockContinuityTracker()
    for i in range(3):
        tr.update(i, i * N / FS, FS, N)
    return tr


def test_a_retransmission_extending_past_the_received_end_keeps_its_new_samples():
    # block 2 sent again from its own stamp with 100 samples more (a driver re-sending after
    # a short read): its first N samples were received, the 100 after them are new
    tr = _three_blocks()
    dt = N / FS
    st = tr.update(2, 2 * dt, FS, N + 100)
    assert st.sequence_status == 'retransmission' and not st.ok
    assert st.duplicate_samples == N
    assert not st.time_discontinuity and not st.rate_changed
    assert st.expected_stamp_s == pytest.approx(3 * dt)
    assert (tr.window.retransmissions, tr.window.duplicate_samples) == (1, N)
    assert (tr.window.duplicates, tr.window.restarts) == (0, 0) and not tr.window.ok
    # the stream now ends 100 samples later: the next block continues it there
    nxt = tr.update(3, 3 * dt + 100 / FS, FS, N)
    assert nxt.sequence_status == 'ok' and nxt.ok
    assert nxt.stamp_error_s == pytest.approx(0.0, abs=1e-12)
    assert tr.last_sequence == 3


def test_a_retransmission_is_trimmed_by_its_stamp_and_rate():
    # re-sent from its own stamp, 0.4 ms off (the stamps' jitter), 100 samples longer: the
    # samples before block 2's end, by stamp and rate, are dropped
    tr = _three_blocks()
    dt = N / FS
    stamp = 2 * dt + 0.4e-3
    st = tr.update(2, stamp, FS, N + 100)
    overlap = round((3 * dt - stamp) * FS)  # 4086 samples: 110 new ones
    assert st.sequence_status == 'retransmission' and st.duplicate_samples == overlap
    assert not st.time_discontinuity  # its tail starts within half a sample of the end
    assert tr.window.duplicate_samples == overlap
    # an earlier number re-sent from its stamp past the end is kept the same way; the
    # highest number stays
    end = stamp + (N + 100) / FS
    st = tr.update(1, dt, FS, 2 * N + 500)
    assert st.sequence_status == 'retransmission'
    assert st.duplicate_samples == round((end - dt) * FS)
    assert tr.last_sequence == 2
    assert tr.update(3, dt + (2 * N + 500) / FS, FS, N).ok


@pytest.mark.parametrize(
    'offset_s, extra, status',
    [
        (0.0, 0, 'duplicate'),  # the same block again
        (0.0, 23, 'duplicate'),  # 0.90 ms past the end: within the stamp tolerance
        (0.0, 31, 'retransmission'),  # 1.21 ms past the end
        (0.8e-3, 100, 'retransmission'),  # its stamp jittered within the tolerance
        (1.5e-3, 100, 'duplicate'),  # not from its own stamp: not the same block again
        (0.5 * N / FS, 0, 'duplicate'),  # half a block later than its own stamp
    ],
)
def test_a_retransmission_is_the_block_again_from_its_stamp_past_the_stamp_tolerance(
    offset_s, extra, status
):
    # a repeated number is a retransmission only when it starts at its own stamp and reaches
    # more than the stamp tolerance (1 ms) past the end; else a duplicate, dropped whole
    tr = _three_blocks()
    st = tr.update(2, 2 * N / FS + offset_s, FS, N + extra)
    assert st.sequence_status == status
    assert (tr.window.duplicates, tr.window.retransmissions) == (
        (1, 0) if status == 'duplicate' else (0, 1)
    )


def test_the_tail_of_a_retransmission_is_checked_as_the_next_block():
    # re-sent at another sample rate: trimmed by its own rate, and a rate change
    tr = _three_blocks()
    st = tr.update(2, 2 * N / FS, 2 * FS, 2 * N + 200)
    assert st.sequence_status == 'retransmission' and st.duplicate_samples == 2 * N
    assert st.rate_changed and tr.window.rate_changes == 1
    assert tr.sample_rate_hz == 2 * FS
