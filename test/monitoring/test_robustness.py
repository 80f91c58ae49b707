"""The pipeline against hostile input (issue 14): implausible speeds, failing windows, caps.

Each test here failed on the pipeline before the fix: one implausible speed reading sized the
order-tracking grid at tens of GiB and the failing window was retried on every block for good,
the other checks keeping their last OK.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from gear_signals import BlockStream, gear_signal

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.dsp.data_quality import MAX_SAMPLE_MAGNITUDE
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


def spoiled_run(gs, spoil, channels=('accel_x',), seconds=6.0):
    """Windows of a 1500 rpm gear signal whose blocks ``spoil(i, samples)`` rewrites."""
    pipe = MonitoringPipeline(gs, PipelineConfig(window_s=2.0, baseline_windows=2))
    stream = BlockStream(channels=channels)
    rng = np.random.default_rng(11)
    out = []
    for i in range(int(round(seconds * stream.fs / stream.n))):
        block = stream.next(lambda t: gear_signal(gs, t, RPM, rng=rng), RPM)
        block = dataclasses.replace(block, samples=spoil(i, block.samples.copy()))
        pipe.add_speed(block.stamp_s, float(rpm_to_rad_s(RPM)))
        out += pipe.add_vibration(block)
    return out


def after(first, value, last=math.inf):
    """A spoiler: in blocks ``first`` to ``last``, every sample of the first channel is
    ``value(x)``."""

    def spoil(i, x):
        if first <= i <= last:
            x[0] = value(x[0])
        return x

    return spoil


@pytest.mark.filterwarnings('error::RuntimeWarning')
@pytest.mark.parametrize('last', [math.inf, 12])
def test_samples_beyond_the_magnitude_limit_take_the_path_of_non_finite_samples(gs, last):
    """A healthy signal, then the same times 1e200 (a wrong DAQ scale) for good or for one
    block: no numpy warning, and every status as when those samples are NaN, but data quality
    naming them out of range (before: overflow warnings, then every check 'analysis failed
    (ValueError: ... NaN; solver cannot continue.)')."""
    huge = spoiled_run(gs, after(12, lambda x: 1e200 * x, last))
    nan = spoiled_run(gs, after(12, lambda x: np.full_like(x, np.nan), last))
    assert len(huge) == len(nan) >= 4
    if last == 12:  # the windows holding that block (3.0-3.25 s): analysed without it
        partial = [h for h in huge if h.start_s < 3.25 and h.end_s > 3.0]
        assert partial and all(h.spectrum is not None for h in partial)
    for h, n in zip(huge, nan):
        k = h.window.quality.samples - sum(c for _, c in h.window.quality.out_of_range)
        assert k == h.window.quality.samples - n.window.quality.nonfinite
        for hs, ns in zip(h.statuses, n.statuses):
            if hs.name.endswith('data quality'):
                bad = n.window.quality.nonfinite
                text = f'accel_x: {bad} samples beyond 1e+30 in magnitude (out of range)'
                assert hs.message == ns.message.replace(f'{bad} non-finite samples', text)
                assert hs.level == ns.level
            else:
                assert (hs.level, hs.message) == (ns.level, ns.message)
    if last == 12:
        return
    last = by_name(huge[-1].statuses)
    assert huge[-1].spectrum is None  # nothing but out-of-range samples: not analysed
    assert last['data quality'].level == Level.ERROR
    assert 'out of range' in last['data quality'].message
    values = last['data quality'].values_dict()
    assert values['out_of_range_samples'] == str(huge[-1].window.quality.samples)
    assert last['sideband fault'].message == 'not evaluated: too few finite samples'
    assert last['sideband fault'].level == Level.ERROR


@pytest.mark.filterwarnings('error::RuntimeWarning')
def test_out_of_range_samples_of_another_channel_change_nothing_but_data_quality(gs):
    def spoil_second(i, x):
        if i >= 12:
            x[1] = 1e300 * x[1]
        return x

    channels = ('accel_x', 'accel_y')
    spoiled = spoiled_run(gs, spoil_second, channels)
    clean = spoiled_run(gs, lambda i, x: x, channels)
    assert len(spoiled) == len(clean) >= 4
    for s, c in zip(spoiled, clean):
        for ss, cs in zip(s.statuses, c.statuses):
            if not ss.name.endswith('data quality'):
                assert (ss.level, ss.message, ss.values) == (cs.level, cs.message, cs.values)
    dq = by_name(spoiled[-1].statuses)['data quality']
    assert dq.level == Level.ERROR and dq.message.startswith('accel_y: ')
    assert 'out of range' in dq.message and 'accel_x' not in dq.message.split(';')[0]
    assert by_name(clean[-1].statuses)['data quality'].message == 'no data-quality problems'
    assert 'out_of_range_samples' not in by_name(clean[-1].statuses)['data quality'].values_dict()


@pytest.mark.filterwarnings('error::RuntimeWarning')
def test_the_magnitude_limit_is_max_sample_magnitude(gs):
    """A signal whose largest sample is half the limit is analysed (without a warning); one
    whose smallest is twice the limit is out of range."""
    limit = MAX_SAMPLE_MAGNITUDE
    inside = spoiled_run(gs, after(0, lambda x: 0.5 * limit * x / np.max(np.abs(x))), seconds=3)
    beyond = spoiled_run(gs, after(0, lambda x: 2.0 * limit * x / np.min(np.abs(x))), seconds=3)
    assert inside[-1].spectrum is not None and inside[-1].level('speed consistency') == Level.OK
    assert beyond[-1].spectrum is None
    assert beyond[-1].level('data quality') == Level.ERROR


PRED_FS = 8192.0


def predicted_block(stamp_s, samples):
    """A predicted-mesh block at 1500 rpm on one mesh."""
    return SampleBlock(stamp_s, PRED_FS, 0, float(rpm_to_rad_s(RPM)), ('sun_planet_1',), samples)


def good_prediction():
    """A prediction of f_m and a 0.5 f_m line."""
    t = np.arange(4096) / PRED_FS
    return (1e-6 * np.sin(2 * np.pi * 360.0 * t) + 3e-7 * np.sin(2 * np.pi * 180.0 * t))[None, :]


def predicted_run(gs, predictions):
    """Windows of 4 s of a healthy 1500 rpm signal after the predicted-mesh blocks
    ``predictions`` (stamp, samples), and the statuses just after the last of them."""
    pipe = MonitoringPipeline(gs, PipelineConfig(window_s=2.0, baseline_windows=2))
    for stamp_s, samples in predictions:
        pipe.add_predicted(predicted_block(stamp_s, samples))
    at_once = by_name(pipe.statuses(0.5))
    stream = BlockStream()
    rng = np.random.default_rng(11)
    out = []
    for _ in range(int(round(4.0 * stream.fs / stream.n))):
        block = stream.next(lambda t: gear_signal(gs, t, RPM, rng=rng), RPM)
        pipe.add_speed(block.stamp_s, float(rpm_to_rad_s(RPM)))
        out += pipe.add_vibration(block)
    return out, at_once


def spoiled_prediction(kind):
    x = good_prediction()
    if kind == 'nan':
        x[0, :12] = np.nan
    elif kind == 'inf':
        x[0, 5] = -np.inf
    elif kind == 'huge':
        x = 1e200 * x  # x[0, 0] is 0: 4095 samples beyond the limit
    elif kind == 'zeros':
        x[:] = 0.0
    return x


PREDICTION_PROBLEMS = {
    'nan': 'predicted-mesh block: 12 non-finite samples',
    'inf': 'predicted-mesh block: 1 non-finite samples',
    'huge': 'predicted-mesh block: 4095 samples beyond 1e+30 in magnitude',
    'zeros': 'predicted-mesh block: flat (every sample equal), no mesh lines',
}


@pytest.mark.filterwarnings('error::RuntimeWarning')
@pytest.mark.parametrize('kind', sorted(PREDICTION_PROBLEMS))
@pytest.mark.parametrize('good_before', [True, False])
def test_an_unusable_prediction_is_refused_and_the_previous_one_kept(gs, kind, good_before):
    """A predicted-mesh block with NaN, inf, samples beyond MAX_SAMPLE_MAGNITUDE or nothing
    but zeros is refused like an implausible reading: data quality ERROR naming it, at once
    and in the next window, no numpy warning, and the analysis as if it had never come
    (the previous prediction in use; only the baseline learns one window later, as after
    an implausible speed). Before: NaN and inf raised ValueError out of
    add_predicted (offline: analyze-bag stopped), 1e200 overflow warnings then a solver's NaN
    error, and all zeros silently replaced the good prediction by one with no lines."""
    before = [(0.0, good_prediction())] if good_before else []
    spoiled, at_once = predicted_run(gs, before + [(0.5, spoiled_prediction(kind))])
    clean, _ = predicted_run(gs, before)
    problem = PREDICTION_PROBLEMS[kind]
    text = f'1 implausible readings rejected (last: {problem})'
    assert at_once['data quality'].level == Level.ERROR
    assert at_once['data quality'].message == text
    assert len(spoiled) == len(clean) >= 2
    first = by_name(spoiled[0].statuses)['data quality']
    assert first.level == Level.ERROR and first.message == text
    assert first.values_dict()['last_implausible'] == problem
    for s, c in zip(spoiled, clean):  # (the window with the ERROR is not learned from)
        assert s.window.prediction == c.window.prediction
        sf, cf = by_name(s.statuses)['mesh family'], by_name(c.statuses)['mesh family']
        assert (sf.level, sf.values_dict()['source']) == (cf.level, cf.values_dict()['source'])
    family = by_name(spoiled[-1].statuses)['mesh family']
    if good_before:  # the good prediction, with its 0.5 f_m line, is still the family
        assert spoiled[-1].window.prediction.stamp_s == 0.0
        assert spoiled[-1].window.prediction.orders == (0.5, 1.0)
        assert family.values_dict()['source'] == 'prediction'
    else:
        assert spoiled[-1].window.prediction is None
        assert family.values_dict()['source'] == 'kinematics'


@pytest.mark.filterwarnings('error::RuntimeWarning')
def test_a_prediction_problem_is_named_at_the_magnitude_limit(gs):
    x = good_prediction()
    limit = MAX_SAMPLE_MAGNITUDE
    assert window_module.prediction_problem(predicted_block(0.0, x)) == ''
    inside = 0.5 * limit * x / np.max(np.abs(x))
    assert window_module.prediction_problem(predicted_block(0.0, inside)) == ''
    assert window_module.prediction_from_block(predicted_block(0.0, inside), gs, PipelineConfig())
    both = x.copy()
    both[0, :3] = [np.nan, 2.0 * limit, -2.0 * limit]
    assert window_module.prediction_problem(predicted_block(0.0, both)) == (
        'predicted-mesh block: 1 non-finite samples, 2 samples beyond 1e+30 in magnitude'
    )
    assert (
        window_module.prediction_from_block(predicted_block(0.0, both), gs, PipelineConfig())
        is None
    )
    # one flat mesh of two is a mesh without deflection, not a flat block
    two = np.vstack([x, np.full_like(x, 3e-7)])
    block = SampleBlock(0.0, PRED_FS, 0, float(rpm_to_rad_s(RPM)), ('a', 'b'), two)
    assert window_module.prediction_problem(block) == ''
    flat = SampleBlock(0.0, PRED_FS, 0, float(rpm_to_rad_s(RPM)), ('a', 'b'), 0.0 * two + 1e-7)
    assert 'flat' in window_module.prediction_problem(flat)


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
