"""The pipeline against hostile input (issue 14): implausible speeds, failing windows, caps.

Each test here failed on the pipeline before the fix: one implausible speed reading sized the
order-tracking grid at tens of GiB and the failing window was retried on every block for good,
the other checks keeping their last OK.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from gear_signals import BlockStream, gear_signal

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring import window as window_module
from planetary_monitor.monitoring.config import CHECK_NAMES, PipelineConfigError, check_name
from planetary_monitor.monitoring.pipeline import MonitoringPipeline, PipelineConfig
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

RPM = 1500.0
SPECTRAL = ('speed consistency', 'mesh family', 'sideband fault', 'vibration level')


@pytest.fixture(scope='module')
def gs():
    return load_gearset('dong2021')


def by_name(statuses):
    return {s.name.split(': ', 1)[1]: s for s in statuses}


def feed(pipe, stream, seconds, rng, speed_rad_s=None):
    out = []
    for _ in range(int(round(seconds * stream.fs / stream.n))):
        block = stream.next(lambda t: gear_signal(load_gearset('dong2021'), t, RPM, rng=rng), RPM)
        speed = float(rpm_to_rad_s(RPM)) if speed_rad_s is None else speed_rad_s(block)
        pipe.add_speed(block.stamp_s, speed)
        out += pipe.add_vibration(block)
    return out


def test_an_implausible_speed_is_a_data_quality_event_and_analysis_goes_on(gs):
    pipe = MonitoringPipeline(gs, PipelineConfig(window_s=2.0, baseline_windows=2))
    stream = BlockStream()
    rng = np.random.default_rng(1)
    feed(pipe, stream, 3, rng)
    pipe.add_speed(stream.t0, 1e9)  # one absurd JointState, as in the issue
    now = by_name(pipe.statuses(stream.t0))
    assert now['data quality'].level == Level.ERROR
    assert 'implausible' in now['data quality'].message
    assert 'max_speed_rpm' in now['data quality'].message
    res = feed(pipe, stream, 4, rng)
    assert res, 'windows keep coming'
    first = by_name(res[0].statuses)
    assert first['data quality'].level == Level.ERROR
    assert 'implausible readings rejected' in first['data quality'].message
    for r in res:
        assert r.level('speed consistency') == Level.OK
        assert r.speed_rpm == pytest.approx(RPM, rel=1e-6)
    assert res[-1].level('data quality') == Level.OK


def test_a_failing_window_is_dropped_counted_and_stale_never_retried(gs, monkeypatch):
    pipe = MonitoringPipeline(gs, PipelineConfig(window_s=2.0, baseline_windows=2))
    stream = BlockStream()
    rng = np.random.default_rng(2)
    feed(pipe, stream, 3, rng)
    calls = []
    real = window_module.amplitude_spectrum

    def fails_once(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise MemoryError('Unable to allocate 36.7 GiB')
        return real(*args, **kwargs)

    monkeypatch.setattr(window_module, 'amplitude_spectrum', fails_once)
    res = feed(pipe, stream, 3, rng)  # must not raise
    failed, after = res[0], res[1:]
    levels = by_name(failed.statuses)
    for check in SPECTRAL:
        assert levels[check].level == Level.STALE, levels[check]
        assert 'analysis failed (MemoryError: Unable to allocate' in levels[check].message
    assert levels['data quality'].level == Level.ERROR
    assert '1 windows not analysable, dropped' in levels['data quality'].message
    # dropped, not retried: every later window is analysed once and is OK again
    assert len(calls) == len(res)
    assert after and all(r.level('speed consistency') == Level.OK for r in after)
    assert after[-1].level('data quality') == Level.OK
    published = by_name(pipe.statuses(stream.t0))
    assert published['speed consistency'].level == Level.OK


def test_a_failing_check_goes_stale_with_the_reason_the_others_run(gs):
    class Broken:
        name = 'broken'

        def run(self, window, config):
            raise RuntimeError('boom')

        def status(self, config, level, message, values=None):
            from planetary_monitor.status import CheckStatus

            return CheckStatus.make(check_name(self.name), level, message, '', values)

    from planetary_monitor.monitoring.checks import WINDOW_CHECKS

    pipe = MonitoringPipeline(
        gs, PipelineConfig(window_s=2.0), window_checks=(*WINDOW_CHECKS, Broken())
    )
    res = feed(pipe, BlockStream(), 3, np.random.default_rng(3))
    levels = by_name(res[-1].statuses)
    assert levels['broken'].level == Level.STALE
    assert 'the check failed (RuntimeError: boom)' in levels['broken'].message
    assert levels['speed consistency'].level == Level.OK


def test_the_order_tracking_grid_is_capped(gs):
    cfg = PipelineConfig(window_s=2.0, max_spectrum_points=2**16)
    pipe = MonitoringPipeline(gs, cfg)
    stream = BlockStream()
    rng = np.random.default_rng(4)
    # a plausible but steep ramp: order tracking, with a grid of about 2e5 points > 2^16

    def ramp(block):
        return float(rpm_to_rad_s(RPM + 3000.0 * math.sin(block.stamp_s)))

    res = feed(pipe, stream, 4, rng, speed_rad_s=ramp)
    failed = [r for r in res if 'exceeds max_spectrum_points' in r.statuses[0].message]
    assert failed, [r.statuses[0].message for r in res]
    assert all(r.level('sideband fault') == Level.STALE for r in failed)


def test_an_absurd_sample_rate_is_never_buffered(gs):
    pipe = MonitoringPipeline(gs, PipelineConfig(max_spectrum_points=2**20))
    x = np.zeros((1, 1000))
    for seq in range(50):
        block = SampleBlock(seq * 1e-6, 1e9, seq, float(rpm_to_rad_s(RPM)), ('a',), x)
        assert pipe.add_vibration(block) == []
    assert pipe._buffer_n <= 1000  # nothing kept of what cannot be analysed
    dq = by_name(pipe.statuses(1.0))['data quality']
    assert dq.level == Level.ERROR and 'exceeds max_spectrum_points' in dq.message


def test_window_revs_at_a_crawl_is_capped_by_max_window_s(gs):
    pipe = MonitoringPipeline(gs, PipelineConfig(window_revs=16.0, max_window_s=2.0))
    stream = BlockStream()
    res = []
    for _ in range(16):  # 4 s at 1 rpm: 16 revolutions would take 16 minutes
        block = stream.next(lambda t: np.sin(t), 1.0)
        pipe.add_speed(block.stamp_s, float(rpm_to_rad_s(1.0)))
        res += pipe.add_vibration(block)
    assert res and res[0].end_s - res[0].start_s == pytest.approx(2.0)
    assert res[0].level('speed consistency') == Level.STALE  # below min_speed_rpm


@pytest.mark.parametrize(
    'kw, text',
    [
        (dict(max_speed_rpm=0.0), 'max_speed_rpm must be > 0'),
        (dict(max_speed_rpm=50.0), 'max_speed_rpm must be > min_speed_rpm'),
        (dict(max_spectrum_points=10), 'max_spectrum_points must be an integer >= 1024'),
        (dict(namespace='rig 2'), 'namespace must be a ROS namespace'),
    ],
)
def test_bad_limits_are_refused_with_the_reason(kw, text):
    with pytest.raises(PipelineConfigError, match=text):
        PipelineConfig(**kw)


def test_status_names_carry_the_namespace(gs):
    for ns, prefix in (('', 'planetary_monitor: '), ('rig2', 'rig2/planetary_monitor: ')):
        pipe = MonitoringPipeline(gs, PipelineConfig(window_s=2.0, namespace=ns))
        res = feed(pipe, BlockStream(), 3, np.random.default_rng(5))
        names = [s.name for s in pipe.statuses(0.0)]
        assert names[0] == prefix + 'speed consistency'
        assert all(n.startswith(prefix) for n in names) and len(names) == len(CHECK_NAMES)
        assert all(s.name.startswith(prefix) for s in res[-1].statuses)
        assert res[-1].level('speed consistency') == Level.OK
    assert check_name('input speed', '/rig2/') == 'rig2/planetary_monitor: input speed'
