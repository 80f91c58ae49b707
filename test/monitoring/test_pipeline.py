"""The monitoring pipeline on synthetic gear vibration: every check, both ways."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gear_signals import BlockStream, gear_signal

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.pipeline import (
    Baseline,
    BaselineError,
    MonitoringPipeline,
    PipelineConfig,
)
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

RPM = 1500.0


@pytest.fixture(scope='module')
def gs():
    return load_gearset('dong2021')


def config(**kw):
    # The checks' own verdicts, window by window: no alarm persistence (test_alarms.py
    # tests the alarm semantics on top of them).
    base = dict(
        window_s=4.0,
        overlap=0.75,
        baseline_windows=4,
        alarm_k=1,
        alarm_n=1,
        clear_windows=1,
        hysteresis_db=0.0,
    )
    base.update(kw)
    return PipelineConfig(**base)


def feed(pipe, stream, seconds, fn, speed_rpm=RPM, speed_input_rpm=None, with_speed=True):
    results = []
    for _ in range(int(round(seconds * stream.fs / stream.n))):
        block = stream.next(fn, speed_rpm)
        if with_speed:
            pipe.add_speed(block.stamp_s, float(rpm_to_rad_s(speed_input_rpm or speed_rpm)))
        results += pipe.add_vibration(block)
    return results


def levels(results, check):
    return [r.level(check) for r in results]


def healthy(gs, seed=1, **kw):
    rng = np.random.default_rng(seed)
    return lambda t: gear_signal(gs, t, RPM, rng=rng, **kw)


def test_healthy_signal_is_all_ok_and_learns_the_baseline(gs):
    pipe = MonitoringPipeline(gs, config())
    res = feed(pipe, BlockStream(), 16, healthy(gs))
    assert len(res) >= 10
    for check in (
        'speed consistency',
        'mesh family',
        'sideband fault',
        'vibration level',
        'data quality',
    ):
        assert set(levels(res, check)) == {Level.OK}, check
    assert pipe.baseline.lookup(RPM) is not None
    assert 'learning baseline' in res[0].statuses[2].message
    last = res[-1].statuses[2]
    assert 'within' in last.message
    assert res[-1].axis == 'hz'
    sc = res[-1].statuses[0].values_dict()
    assert float(sc['measured_mesh']) == pytest.approx(360.0, rel=1e-3)


@pytest.mark.parametrize('member', ['sun', 'planet', 'ring'])
def test_fault_sidebands_name_the_member(gs, member):
    pipe = MonitoringPipeline(gs, config())
    stream = BlockStream()
    feed(pipe, stream, 10, healthy(gs))
    rng = np.random.default_rng(7)
    res = feed(
        pipe, stream, 8, lambda t: gear_signal(gs, t, RPM, fault=member, fault_depth=0.4, rng=rng)
    )
    late = [r for r in res if r.start_s > 11.0]
    assert late
    for r in late:
        s = r.statuses[2]
        assert s.level in (Level.WARN, Level.ERROR), s.message
        assert s.values_dict()['likely_member'] == member
        assert f'{member} fault suspected' in s.message


@pytest.mark.parametrize(
    'factor, level', [(1.04, Level.WARN), (1.09, Level.ERROR), (1.005, Level.OK)]
)
def test_speed_input_against_measured_mesh_frequency(gs, factor, level):
    pipe = MonitoringPipeline(gs, config())
    res = feed(pipe, BlockStream(), 8, healthy(gs), speed_input_rpm=RPM * factor)
    assert set(levels(res, 'speed consistency')) == {level}
    dev = float(res[-1].statuses[0].values_dict()['deviation_relative'])
    assert dev == pytest.approx(1 / factor - 1, abs=2e-3)


def test_missing_mesh_tone(gs):
    pipe = MonitoringPipeline(gs, config())
    rng = np.random.default_rng(3)
    res = feed(pipe, BlockStream(), 6, lambda t: rng.standard_normal(t.size))
    assert set(levels(res, 'mesh family')) == {Level.ERROR}
    assert set(levels(res, 'speed consistency')) == {Level.WARN}
    assert 'no mesh peak' in res[-1].statuses[0].message


def test_a_mesh_above_the_spectrum_is_a_warning_not_a_search(gs):
    # Sampled at 512 Hz, the 360 Hz mesh lies above Nyquist: the speed check says so at
    # once instead of searching a quarter-bin grid over frequencies the spectrum lacks.
    pipe = MonitoringPipeline(gs, config())
    res = feed(pipe, BlockStream(sample_rate_hz=512.0), 5, healthy(gs))
    assert res and set(levels(res, 'speed consistency')) == {Level.WARN}
    assert 'lies above the spectrum' in res[-1].statuses[0].message


@pytest.mark.parametrize(
    'fs, level, measured',
    [
        # top = 0.98 x 384 Hz = 376.3 Hz: the 380 Hz line lies in the anti-alias roll-off
        # band above it, where the search no longer reaches (it searched up to
        # f_m (1 + 0.1) = 396 Hz, clamped to the last bin, and took the line: WARN +5.6 %)
        (768.0, Level.OK, 360.0),
        # top = 392 Hz: the same line lies within the spectrum and the search band
        (800.0, Level.WARN, 380.0),
    ],
)
def test_the_speed_search_stays_below_the_spectrums_top(gs, fs, level, measured):
    # 360 Hz mesh within the search fraction (10 %) of the spectrum's top, and a stronger
    # line at 380 Hz.
    rng = np.random.default_rng(1)

    def fn(t):
        x = gear_signal(gs, t, RPM, rng=rng, harmonics=(1.0,))
        return x + 3.0 * np.sin(2 * np.pi * 380.0 * t)

    pipe = MonitoringPipeline(gs, config())
    res = feed(pipe, BlockStream(sample_rate_hz=fs), 6, fn)
    assert res and set(levels(res, 'speed consistency')) == {level}
    found = float(res[-1].statuses[0].values_dict()['measured_mesh'])
    assert found == pytest.approx(measured, abs=0.5)


def test_missing_harmonic_is_a_warning_when_predicted(gs):
    fs = 8192.0
    t = np.arange(4096) / fs
    pred = (1e-6 * np.sin(2 * np.pi * 360.0 * t) + 3e-7 * np.sin(2 * np.pi * 1080.0 * t))[None, :]
    pipe = MonitoringPipeline(gs, config())
    pipe.add_predicted(SampleBlock(0.0, fs, 0, float(rpm_to_rad_s(RPM)), ('sun_planet_1',), pred))
    res = feed(pipe, BlockStream(), 6, healthy(gs, harmonics=(1.0, 0.4, 0.0)))
    assert set(levels(res, 'mesh family')) == {Level.WARN}
    assert '3 f_m' in res[-1].statuses[1].message
    # without a prediction only f_m is required
    pipe = MonitoringPipeline(gs, config())
    res = feed(pipe, BlockStream(), 6, healthy(gs, harmonics=(1.0, 0.4, 0.0)))
    assert set(levels(res, 'mesh family')) == {Level.OK}


def test_a_weak_predicted_line_is_not_required(gs):
    fs = 8192.0
    t = np.arange(4096) / fs
    pred = (1e-6 * np.sin(2 * np.pi * 360.0 * t) + 6e-8 * np.sin(2 * np.pi * 1080.0 * t))[None, :]
    pipe = MonitoringPipeline(gs, config(min_snr_db=6.0))
    pipe.add_predicted(SampleBlock(0.0, fs, 0, float(rpm_to_rad_s(RPM)), ('sun_planet_1',), pred))
    rng = np.random.default_rng(1)
    # measured: f_m at 1 in strong noise: the predicted 6 % line (x 9 in acceleration) would
    # sit at the floor
    res = feed(
        pipe,
        BlockStream(),
        6,
        lambda t: np.sin(2 * np.pi * 360.0 * t) + 25.0 * rng.standard_normal(t.size),
    )
    assert set(levels(res, 'mesh family')) == {Level.OK}


def test_level_rise_against_baseline(gs):
    pipe = MonitoringPipeline(gs, config(level_warn_db=6.0, level_error_db=12.0))
    stream = BlockStream()
    feed(pipe, stream, 10, healthy(gs))
    rng = np.random.default_rng(5)
    res = feed(pipe, stream, 8, lambda t: gear_signal(gs, t, RPM, rng=rng, level=3.0))
    late = [r for r in res if r.start_s > 11.0]
    assert {r.level('vibration level') for r in late} == {Level.WARN}  # 3x = +9.5 dB
    res = feed(pipe, stream, 8, lambda t: gear_signal(gs, t, RPM, rng=rng, level=6.0))
    assert res[-1].level('vibration level') == Level.ERROR  # 6x = +15.6 dB


def test_nan_burst_gap_and_rate_change_are_data_quality_errors(gs):
    pipe = MonitoringPipeline(gs, config())
    stream = BlockStream()
    fn = healthy(gs)
    feed(pipe, stream, 6, fn)

    def nan_burst(t):
        x = fn(t)
        x[100:300] = np.nan
        return x

    block = stream.next(nan_burst, RPM)
    pipe.add_speed(block.stamp_s, float(rpm_to_rad_s(RPM)))
    res = pipe.add_vibration(block) + feed(pipe, stream, 1, fn)
    assert res and res[0].level('data quality') == Level.ERROR
    assert '200 non-finite samples' in res[0].statuses[-1].message
    # the analysis goes on after the burst
    res = feed(pipe, stream, 6, fn)
    assert (
        res[-1].level('data quality') == Level.OK
        and res[-1].level('speed consistency') == Level.OK
    )
    # two blocks lost
    block = stream.next(fn, RPM, skip=2)
    pipe.add_vibration(block)
    res = feed(pipe, stream, 5, fn)
    assert (
        res[0].level('data quality') == Level.ERROR
        and '2 blocks lost' in res[0].statuses[-1].message
    )
    # a sample-rate change
    changed = SampleBlock(
        stream.t0,
        stream.fs * 2,
        stream.seq,
        block.input_speed_rad_s,
        block.channels,
        np.zeros((1, stream.n)),
    )
    pipe.add_vibration(changed)
    stream.fs *= 2
    stream.seq += 1
    stream.t0 += stream.n / stream.fs
    res = feed(pipe, stream, 5, fn)
    assert (
        res[0].level('data quality') == Level.ERROR
        and 'sample-rate change' in res[0].statuses[-1].message
    )


def test_rejected_messages_count_as_data_quality(gs):
    pipe = MonitoringPipeline(gs, config())
    stream = BlockStream()
    pipe.reject(0.0, 'layout.data_offset is 0, expected 4')
    res = feed(pipe, stream, 7, healthy(gs))
    assert res[0].level('data quality') == Level.ERROR
    assert (
        '1 malformed messages rejected (last: layout.data_offset is 0'
        in res[0].statuses[-1].message
    )
    assert res[-1].level('data quality') == Level.OK


def test_rejections_show_before_any_window(gs):
    pipe = MonitoringPipeline(gs, config())
    pipe.reject(0.0, 'data has 10 values, expected 4 + 3 x 100')
    by = {s.name.split(': ')[1]: s for s in pipe.statuses(0.5)}
    assert by['data quality'].level == Level.ERROR
    assert 'expected 4 + 3 x 100' in by['data quality'].message
    assert by['speed consistency'].level == Level.STALE


def test_clipping_is_a_warning(gs):
    pipe = MonitoringPipeline(gs, config(full_scale=1.5))
    res = feed(pipe, BlockStream(), 6, lambda t: np.clip(healthy(gs)(t), -1.5, 1.5))
    assert set(levels(res, 'data quality')) == {Level.WARN}
    assert 'clipped' in res[-1].statuses[-1].message


def test_staleness_of_each_input(gs):
    pipe = MonitoringPipeline(gs, config(stale_after_s=2.0))
    names = [s.name for s in pipe.statuses(0.0)]
    assert names[-3:] == [
        'planetary_monitor: input vibration',
        'planetary_monitor: input speed',
        'planetary_monitor: input prediction',
    ]
    assert all(s.level == Level.STALE for s in pipe.statuses(0.0))
    stream = BlockStream()
    feed(pipe, stream, 5, healthy(gs))
    now = stream.t0
    by = {s.name.split(': ')[1]: s.level for s in pipe.statuses(now)}
    assert by['input vibration'] == Level.OK and by['input speed'] == Level.OK
    assert by['input prediction'] == Level.STALE
    by = {s.name.split(': ')[1]: s.level for s in pipe.statuses(now + 5.0)}
    assert by['input vibration'] == Level.STALE and by['input speed'] == Level.STALE


def test_no_speed_input_uses_block_header_or_goes_stale(gs):
    pipe = MonitoringPipeline(gs, config())
    res = feed(pipe, BlockStream(), 6, healthy(gs), with_speed=False)
    assert set(levels(res, 'speed consistency')) == {Level.OK}  # header speed
    pipe = MonitoringPipeline(gs, config())
    stream = BlockStream()
    fn = healthy(gs)
    res = []
    for _ in range(24):
        b = stream.next(fn, RPM)
        res += pipe.add_vibration(
            SampleBlock(b.stamp_s, b.sample_rate_hz, b.sequence, math.nan, b.channels, b.samples)
        )
    assert set(levels(res, 'speed consistency')) == {Level.STALE}
    assert 'no input speed' in res[-1].statuses[0].message


def test_prediction_defines_the_family(gs):
    pipe = MonitoringPipeline(gs, config())
    fs = 8192.0
    t = np.arange(4096) / fs
    f_m = 360.0
    pred = (1e-6 * np.sin(2 * np.pi * f_m * t) + 3e-7 * np.sin(2 * np.pi * 0.5 * f_m * t))[None, :]
    pipe.add_predicted(SampleBlock(0.0, fs, 0, float(rpm_to_rad_s(RPM)), ('sun_planet_1',), pred))
    res = feed(pipe, BlockStream(), 6, healthy(gs))  # measured has no 0.5 f_m line
    s = res[-1].statuses[1]
    assert s.values_dict()['source'] == 'prediction'
    assert s.level == Level.WARN and '0.5 f_m' in s.message
    rng = np.random.default_rng(2)
    pipe2 = MonitoringPipeline(gs, config())
    pipe2.add_predicted(SampleBlock(0.0, fs, 0, float(rpm_to_rad_s(RPM)), ('sun_planet_1',), pred))
    res = feed(
        pipe2,
        BlockStream(),
        6,
        lambda t: gear_signal(gs, t, RPM, rng=rng) + 0.5 * np.sin(2 * np.pi * 180.0 * t),
    )
    assert res[-1].level('mesh family') == Level.OK


def test_speed_ramp_switches_to_orders(gs):
    pipe = MonitoringPipeline(gs, config())
    fs = 8192.0
    rng = np.random.default_rng(4)
    seq, t0, n = 0, 0.0, 2048
    res = []
    for _ in range(40):
        t = t0 + np.arange(n) / fs
        rpm = 1400.0 + 20.0 * t  # +20 rpm/s
        phase = 2 * np.pi * 0.24 * (1400.0 * t + 10.0 * t**2)  # integral of f_m = 0.24 rpm
        x = np.sin(phase) + 0.05 * rng.standard_normal(n)
        pipe.add_speed(t0, float(rpm_to_rad_s(rpm[0])))
        res += pipe.add_vibration(
            SampleBlock(t0, fs, seq, float(rpm_to_rad_s(rpm[0])), ('a',), x[None, :])
        )
        seq += 1
        t0 += n / fs
    assert res and all(r.axis == 'order' for r in res)
    assert set(levels(res, 'speed consistency')) == {Level.OK}
    assert float(res[-1].statuses[0].values_dict()['expected_mesh']) == pytest.approx(14.4)


def test_baseline_save_load_and_apply(gs, tmp_path):
    pipe = MonitoringPipeline(gs, config())
    stream = BlockStream()
    feed(pipe, stream, 10, healthy(gs))
    path = tmp_path / 'baseline.json'
    pipe.baseline.save(path)
    loaded = Baseline.load(path)
    assert loaded.frozen and loaded.lookup(RPM) == pytest.approx(pipe.baseline.lookup(RPM))
    pipe2 = MonitoringPipeline(gs, config(), baseline=loaded)
    rng = np.random.default_rng(9)
    res = feed(pipe2, BlockStream(), 6, lambda t: gear_signal(gs, t, RPM, fault='sun', rng=rng))
    assert all(r.level('sideband fault') != Level.OK for r in res)
    stream2 = BlockStream()
    feed(pipe2, stream2, 2, healthy(gs))
    rng = np.random.default_rng(10)
    res = feed(pipe2, stream2, 6, lambda t: gear_signal(gs, t, 2500.0, rng=rng), speed_rpm=2500.0)
    assert 'no baseline for 2500 rpm' in res[-1].statuses[2].message


def test_publisher_restart_is_reported_and_analysis_resumes(gs):
    pipe = MonitoringPipeline(gs, config())
    stream = BlockStream()
    fn = healthy(gs)
    feed(pipe, stream, 6, fn)
    stream.seq = 0  # sensor restarted: sequence from 0, time goes on
    res = feed(pipe, stream, 6, fn)
    assert res, 'analysis must resume after a restart'
    assert (
        res[0].level('data quality') == Level.ERROR
        and '1 sequence restarts' in res[0].statuses[-1].message
    )
    assert res[-1].level('data quality') == Level.OK


@pytest.mark.parametrize(
    'text, message',
    [
        ('{"format": "other"}', 'not a planetary_monitor baseline'),
        ('{"format": "planetary_monitor.baseline", "version": 9}', 'unsupported baseline version'),
        (
            '{"format": "planetary_monitor.baseline", "version": 1, "bin_rpm": 100, '
            '"windows": 4, "bins": []}',
            'no speed bins',
        ),
        (
            '{"format": "planetary_monitor.baseline", "version": 1, "bin_rpm": 100, "windows": 4, '
            '"bins": [{"speed_rpm": 1}]}',
            'malformed baseline',
        ),
        ('not json', 'not JSON'),
    ],
)
def test_bad_baseline_files(tmp_path, text, message):
    path = tmp_path / 'b.json'
    path.write_text(text)
    with pytest.raises(BaselineError, match=message):
        Baseline.load(path)


def test_saving_an_empty_baseline_is_an_error(gs, tmp_path):
    with pytest.raises(BaselineError, match='no speed bin has a complete baseline'):
        MonitoringPipeline(gs, config()).baseline.save(tmp_path / 'x.json')


@pytest.mark.parametrize(
    'kw, message',
    [
        ({'window_s': 0}, 'window_s must be > 0'),
        ({'overlap': 1.0}, 'overlap must be within'),
        ({'averages': 0}, 'averages must be an integer'),
        (
            {'sideband_warn_db': 10, 'sideband_error_db': 5},
            'sideband_error_db must be >= sideband_warn_db',
        ),
        ({'full_scale': -1}, 'full_scale must be >= 0'),
        ({'stamp_tolerance_s': -1e-3}, r'stamp_tolerance_s must be >= 0 \(got -0.001\)'),
        ({'stamp_tolerance_s': math.inf}, 'stamp_tolerance_s must be >= 0'),
        ({'sample_rate_tolerance': -1e-4}, r'sample_rate_tolerance must be >= 0 \(got -0.0001\)'),
        ({'max_reorder': -1}, r'max_reorder must be an integer >= 0 \(got -1\)'),
        ({'max_reorder': 2.5}, 'max_reorder must be an integer >= 0'),
    ],
)
def test_config_validation(kw, message):
    with pytest.raises(ValueError, match=message):
        PipelineConfig(**kw)


def test_analysed_channel_selection(gs):
    pipe = MonitoringPipeline(gs, config(channel='accel_y'))
    stream = BlockStream(channels=('accel_x', 'accel_y'))
    fn = healthy(gs)
    rng = np.random.default_rng(0)
    res = feed(pipe, stream, 6, lambda t: np.vstack([rng.standard_normal(t.size), fn(t)]))
    assert set(levels(res, 'speed consistency')) == {Level.OK}
    pipe = MonitoringPipeline(gs, config(channel='nope'))
    stream = BlockStream()
    res = feed(pipe, stream, 6, fn)
    assert res == []
    by = {s.name.split(': ')[1]: s for s in pipe.statuses(stream.t0)}
    # nothing analysed, and data quality says why at once
    assert by['speed consistency'].level == Level.STALE
    assert by['data quality'].level == Level.ERROR
    assert "channel 'nope' not in the block (accel_x)" in by['data quality'].message


def test_parallel_stage_and_window_in_revolutions():
    gs = load_gearset('spectraquest_gfd')
    cfg = PipelineConfig(window_s=100.0, window_revs=16.0, overlap=0.75, baseline_windows=4)
    pipe = MonitoringPipeline(gs, cfg)
    fs, rpm = 10000.0, 1394.7  # nominal rate; the GFD base line at 0.0023245 cycles/sample
    rng = np.random.default_rng(0)
    f1 = rpm / 60
    seq, t0, n = 0, 0.0, 1000
    res = []
    for _ in range(120):
        t = t0 + np.arange(n) / fs
        x = (1 + 0.2 * np.cos(2 * np.pi * 0.4 * f1 * t)) * np.sin(2 * np.pi * 32 * f1 * t)
        x = x + 0.05 * rng.standard_normal(n)
        res += pipe.add_vibration(
            SampleBlock(t0, fs, seq, float(rpm_to_rad_s(rpm)), ('a1',), x[None, :])
        )
        seq += 1
        t0 += n / fs
    assert res
    assert res[0].end_s - res[0].start_s == pytest.approx(16 / f1, rel=1e-3)  # 16 revolutions
    assert set(levels(res, 'speed consistency')) == {Level.OK}
    assert set(res[-1].indicators) >= {'sideband_pinion', 'sideband_gear', 'rms'}


def test_baseline_of_another_gearset_is_refused(gs, tmp_path):
    other = Baseline(100.0, 4, 'spectraquest_gfd', frozen=True)
    with pytest.raises(
        BaselineError, match="learned on gear set 'spectraquest_gfd', not 'dong2021'"
    ):
        MonitoringPipeline(gs, config(), baseline=other)
