"""Property tests of the pipeline (issue 14 item 3): on any sequence of blocks, speeds,
predictions and rejections it never raises, always publishes one status per check, and its
state stays within bounds set by its parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.errors import WireFormatError
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.pipeline import CHECK_NAMES, MonitoringPipeline, PipelineConfig
from planetary_monitor.status import CheckStatus, Level

GEARSET = load_gearset('dong2021')
CONFIG = PipelineConfig(
    window_s=0.25,
    overlap=0.5,
    baseline_windows=2,
    input_delay_s=0.05,
    max_spectrum_points=2**16,
)

speeds = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-400.0, 400.0),  # plausible rad/s, both directions
    st.sampled_from([0.0, 157.08, 1e9, -1e9, 1e-9]),
)
values = st.sampled_from(['sine', 'zeros', 'nan', 'inf', 'huge', 'noise'])
rates = st.sampled_from([1024.0, 4096.0, 8192.0, 1e9, 1e-3])


@st.composite
def vibration(draw):
    n = draw(st.integers(1, 1500))
    return (
        'vib',
        draw(st.integers(-3, 5)),  # sequence step (0: duplicate, < 0: back, > 1: gap)
        draw(st.floats(-2.0, 5.0)),  # stamp step in block durations (a jump when not 1)
        draw(rates),
        n,
        draw(st.integers(1, 3)),
        draw(values),
        draw(speeds),
    )


operations = st.lists(
    st.one_of(
        vibration(),
        st.tuples(st.just('speed'), st.floats(-1.0, 2.0), speeds),
        st.tuples(st.just('pred'), st.integers(1, 600), rates, speeds, values),
        st.tuples(st.just('reject'), st.text(max_size=20)),
        st.tuples(st.just('status'), st.floats(-10.0, 1e6)),
    ),
    max_size=40,
)


def samples(kind, channels, n, t, rng):
    if kind == 'sine':
        x = np.sin(2 * np.pi * 360.0 * t)
    elif kind == 'zeros':
        x = np.zeros(n)
    elif kind == 'nan':
        x = np.full(n, np.nan)
    elif kind == 'inf':
        x = np.where(np.arange(n) % 3 == 0, np.inf, 1.0)
    elif kind == 'huge':
        x = np.full(n, 1e300) * np.sign(np.sin(t * 100.0) + 0.1)
    else:
        x = rng.standard_normal(n)
    return np.repeat(x[None, :], channels, axis=0)


def state_size(pipe: MonitoringPipeline) -> dict[str, int]:
    return {
        'speeds': len(pipe._speeds),
        'predictions': len(pipe._predictions),
        'buffer_samples': pipe._buffer_n,
        'buffer_header_speed': len(pipe._buffer_header_speed),
        'events': len(pipe._events),
        'baseline_bins': len(pipe.baseline.bins),
        'baseline_samples': sum(len(b.samples) for b in pipe.baseline.bins.values()),
        'windows': len(pipe.windows),
    }


def run(ops) -> MonitoringPipeline:
    pipe = MonitoringPipeline(GEARSET, CONFIG)
    rng = np.random.default_rng(0)
    seq, stamp, duration = 0, 0.0, 0.1
    for op in ops:
        if op[0] == 'vib':
            _, dseq, dstamp, fs, n, channels, kind, speed = op
            seq = max(0, seq + dseq)
            stamp = max(0.0, stamp + dstamp * duration)
            duration = n / fs
            t = stamp + np.arange(n) / fs
            names = tuple(f'c{i}' for i in range(channels))
            try:  # what the codec refuses never reaches the pipeline: it is a rejection
                block = SampleBlock(
                    stamp, fs, seq, speed, names, samples(kind, channels, n, t, rng)
                )
            except WireFormatError as exc:
                pipe.reject(stamp, str(exc))
                continue
            results = pipe.add_vibration(block, received_s=stamp)
            assert isinstance(results, list)
        elif op[0] == 'speed':
            pipe.add_speed(stamp + op[1], op[2], received_s=stamp)
        elif op[0] == 'pred':
            _, n, fs, speed, kind = op
            pred = 1e-6 * samples(kind, 1, n, np.arange(n) / fs, rng)
            try:
                block = SampleBlock(stamp, fs, 0, speed, ('sun_planet_1',), pred)
            except WireFormatError as exc:
                pipe.reject(stamp, str(exc))
                continue
            pipe.add_predicted(block)
        elif op[0] == 'reject':
            pipe.reject(stamp, op[1])
        else:
            statuses = pipe.statuses(op[1])
            assert len(statuses) == len(CHECK_NAMES)
        assert_bounded(pipe)
    return pipe


def assert_bounded(pipe: MonitoringPipeline) -> None:
    c = pipe.config
    size = state_size(pipe)
    assert size['speeds'] <= 4096
    assert size['predictions'] <= 64
    assert size['buffer_samples'] <= c.max_spectrum_points + 1500
    assert size['buffer_header_speed'] <= size['buffer_samples'] + 1
    assert size['events'] <= 17
    max_bins = 2 * math.ceil(c.max_speed_rpm / c.baseline_speed_bin_rpm) + 1
    assert size['baseline_bins'] <= max_bins
    assert size['baseline_samples'] <= max_bins * c.baseline_windows
    assert size['windows'] == 0  # live: nothing kept


@example(  # a 1e9 rad/s header on a 1 mHz block once resampled to an angle grid of GB
    [
        ('speed', -0.08, 157.08),
        ('vib', 1, 1.4, 0.001, 129, 1, 'inf', 1e9),
        ('status', 1e-58),
    ]
)
@example(  # windows of 1e300 samples: out of range, as NaN, without a numpy warning (they
    # overflowed the statistics and failed every window with a solver's NaN error)
    [('speed', 0.0, 157.08)]
    + [('vib', 1, 1.0, 4096.0, 1024, 2, 'huge', 157.08), ('speed', 0.25, 157.08)] * 3
    + [('status', 1.0)]
)
@example(  # predicted-mesh blocks of NaN, inf, 1e300 (times 1e-6) or zeros: refused, counted
    # (NaN and inf raised ValueError out of add_predicted, 1e300 overflowed the spectrum)
    [('speed', 0.0, 157.08)]
    + [('pred', 512, 8192.0, 157.08, kind) for kind in ('sine', 'nan', 'inf', 'huge', 'zeros')]
    + [('vib', 1, 1.0, 4096.0, 1024, 1, 'sine', 157.08), ('speed', 0.25, 157.08)] * 3
    + [('status', 1.0)]
)
@pytest.mark.filterwarnings('error::RuntimeWarning')
@settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(operations)
def test_the_pipeline_never_raises_and_stays_bounded(ops):
    pipe = run(ops)
    statuses = pipe.statuses(1e3)
    assert [type(s) for s in statuses] == [CheckStatus] * len(CHECK_NAMES)
    assert all(isinstance(s.level, Level) for s in statuses)


@example(  # one-sample 1000 s blocks whose stamps run ahead of the samples: the header
    # speeds of blocks already hopped off the buffer must not pile up
    [('vib', 0, 1.0, 0.001, 1, 1, 'sine', 0.0), ('vib', 0, 2.0, 0.001, 1, 1, 'sine', 0.0)]
)
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(operations)
def test_repeating_any_input_does_not_grow_the_state(ops):
    """The same input ten times over: the state after the tenth pass is no larger than a
    bound set by the parameters, however long the run (checked after every message)."""
    run(ops * 10)
