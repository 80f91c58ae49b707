"""Statistical alarm limits, the stationarity gate and the ISO 20816-1 ALARM (issue 11).

- the baseline learns the spread (mu, sigma) of every statistic the checks compare, on its
  own learning windows (Welford), and keeps it through its file;
- a check's limits are ``max(floor, z sigma)`` over ``mu``;
- a window across a level step is neither compared nor learned, and says why;
- vibration severity: WARN at the baseline velocity plus 25 % of the B/C boundary, zone D
  always ERROR; on a channel declared uncalibrated (``severity_calibrated`` false) not
  evaluated: OK, its velocity RMS reported.
"""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType

import numpy as np
import pytest
from gear_signals import BlockStream, gear_signal

from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.baseline import Baseline, Welford
from planetary_monitor.monitoring.checks import (
    SidebandFault,
    VibrationLevel,
    VibrationSeverity,
    difference_rise_db,
)
from planetary_monitor.monitoring.pipeline import MonitoringPipeline, PipelineConfig
from planetary_monitor.monitoring.window import level_step_db
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

RPM = 1500.0


@pytest.fixture(scope='module')
def gs():
    return load_gearset('dong2021')


def config(**kw):
    base = dict(baseline_windows=4, alarm_k=1, alarm_n=1, clear_windows=1, hysteresis_db=0.0)
    base.update(kw)
    return PipelineConfig(**base)


def feed(pipe, stream, seconds, fn):
    out = []
    for _ in range(int(round(seconds * stream.fs / stream.n))):
        block = stream.next(fn, RPM)
        pipe.add_speed(block.stamp_s, float(rpm_to_rad_s(RPM)))
        out += pipe.add_vibration(block)
    return out


def signal(gs, seed=1, level=1.0):
    rng = np.random.default_rng(seed)
    return lambda t: gear_signal(gs, t, RPM, rng=rng, level=level)


@pytest.fixture(scope='module')
def compared(gs):
    """A healthy window compared with its learned baseline."""
    pipe = MonitoringPipeline(gs, config())
    res = feed(pipe, BlockStream(), 12, signal(gs))
    window = res[-1].window
    assert window.baseline is not None and window.baseline_spread
    return window


def test_welford_is_the_sample_mean_and_deviation():
    x = np.random.default_rng(3).normal(2.0, 0.7, 50)
    w = Welford()
    for v in [*x, math.nan]:
        w.add(float(v))
    assert w.n == 50
    assert w.mean == pytest.approx(np.mean(x))
    assert w.sd == pytest.approx(np.std(x, ddof=1))
    assert Welford().sd == 0.0


def test_the_spread_is_learned_on_the_bins_own_windows_and_saved(tmp_path):
    values = [1.0, 1.1, 0.9, 1.3, 1.05]
    base = Baseline(100.0, len(values))
    for r in values:
        base.learn(1500.0, {'rms': r}, lambda ref, r=r: {'rms': 20 * math.log10(r / ref['rms'])})
    d = 20 * np.log10(np.array(values) / np.median(values))
    mu, sigma = base.spread(1500.0)['rms']
    assert mu == pytest.approx(np.mean(d)) and sigma == pytest.approx(np.std(d, ddof=1))
    assert base.spread(3000.0) == {}
    path = tmp_path / 'b.json'
    base.save(path)
    loaded = Baseline.load(path)
    assert loaded.spread(1500.0)['rms'] == pytest.approx((mu, sigma))
    # a version-1 file (no spread) still loads: its checks use the floors
    doc = base.to_dict()
    doc['version'] = 1
    for b in doc['bins']:
        del b['spread_db']
    assert Baseline.from_dict(doc).spread(1500.0) == {}


def test_the_pipeline_learns_the_spread_of_every_compared_statistic(compared):
    names = set(compared.baseline_spread)
    assert 'rms' in names and 'mesh_h1' in names
    assert {'sideband sun', 'sideband planet', 'sideband ring'} <= names
    assert any(n.startswith('gear sun ') for n in names)
    assert all(sigma >= 0 for _, sigma in compared.baseline_spread.values())


@pytest.mark.parametrize('sigma, warn, error', [(0.5, 6.0, 12.0), (2.0, 8.0, 16.0)])
def test_limits_are_the_floor_or_z_sigma_over_mu(compared, sigma, warn, error):
    window = dataclasses.replace(
        compared, baseline_spread=MappingProxyType({'rms': (0.25, sigma)})
    )
    cfg = config(warn_z=4.0, error_z=8.0, level_warn_db=6.0, level_error_db=12.0)
    s = VibrationLevel().run(window, cfg).values_dict()
    assert float(s['warn_limit_db']) == pytest.approx(warn)
    assert float(s['error_limit_db']) == pytest.approx(error)
    assert float(s['graded_db']) == pytest.approx(float(s['rise_db']) - 0.25, abs=1e-4)
    # the same excess is a WARN against the floor alone, OK against 4 sigma = 8 dB
    big = dataclasses.replace(
        window,
        indicators=MappingProxyType(
            {**window.indicators, 'rms': window.indicators['rms'] * 10 ** (7.0 / 20)}
        ),
    )
    level = VibrationLevel().run(big, cfg).level
    assert level == (Level.WARN if warn < 7.0 else Level.OK)


def test_level_step_of_a_window():
    x = np.ones(1000)
    x[500:] = 2.0
    assert level_step_db(x) == pytest.approx(20 * math.log10(2.0))
    assert math.isnan(level_step_db(np.zeros(100)))


def test_a_window_across_a_level_step_is_neither_compared_nor_learned(gs):
    pipe = MonitoringPipeline(gs, config())
    stream = BlockStream()
    feed(pipe, stream, 10, signal(gs))
    res = feed(pipe, stream, 10, signal(gs, seed=2, level=1.5))  # +3.5 dB from 10 s
    across = [r for r in res if r.start_s < 10.0 < r.end_s]
    after = [r for r in res if r.start_s >= 10.0]
    assert across and after
    for r in across:
        assert r.window.baseline is None and not r.window.steady
        assert 'operating condition changing (level step' in r.window.baseline_note
        status = {s.name: s for s in r.statuses}['planetary_monitor: vibration level']
        assert 'operating condition changing' in status.message
    assert all(r.window.baseline is not None for r in after)  # compared again once steady
    # a bin still learning does not learn a window across a step
    learner = MonitoringPipeline(gs, config(baseline_windows=50))
    stream = BlockStream()
    res = feed(learner, stream, 8, signal(gs))
    before = learner.baseline.progress(RPM)
    res = feed(learner, stream, 4, signal(gs, seed=2, level=1.5))
    assert learner.baseline.progress(RPM) == before + sum(r.window.steady for r in res)
    assert not all(r.window.steady for r in res)


def severity_window(window, v, v_0=None, steady=True):
    base = None if v_0 is None else MappingProxyType({**window.baseline, 'velocity_rms_mm_s': v_0})
    return dataclasses.replace(
        window,
        indicators=MappingProxyType({**window.indicators, 'velocity_rms_mm_s': v}),
        baseline=base,
        steady=steady,
        baseline_note='' if steady else 'operating condition changing (level step +2.0 dB)',
    )


@pytest.mark.parametrize(
    'v, v_0, steady, level, text',
    [
        (3.3, 3.0, True, Level.OK, 'itself in zone C'),  # ALARM at 3.0 + 0.25 x 2.8 = 3.7
        (3.8, 3.0, True, Level.WARN, 'ALARM at 3.7 mm/s'),
        (1.6, 1.0, True, Level.OK, 'ALARM at 1.7 mm/s'),
        (1.8, 1.0, True, Level.WARN, 'zone B'),  # a change from the machine's normal
        (4.6, 4.0, True, Level.ERROR, 'zone D'),  # zone D: whatever the baseline
        (3.3, None, True, Level.WARN, 'zone C'),  # no baseline: the zones
        (3.3, None, False, Level.OK, 'zone C not judged'),  # a changing condition
        (4.6, None, False, Level.ERROR, 'zone D'),
    ],
)
def test_severity_alarm_over_the_machines_own_baseline(compared, v, v_0, steady, level, text):
    cfg = config()  # group 2, rigid: 1.4 / 2.8 / 4.5 mm/s
    s = VibrationSeverity().run(severity_window(compared, v, v_0, steady), cfg)
    assert s.level == level, s.message
    assert text in s.message


def test_severity_alarm_fraction_zero_is_the_zones(compared):
    cfg = config(severity_alarm_fraction=0.0)
    s = VibrationSeverity().run(severity_window(compared, 3.3, 3.0), cfg)
    assert s.level == Level.WARN


@pytest.mark.parametrize(
    'v, v_0, steady', [(4.6, None, True), (3.8, 3.0, True), (9.0, 1.0, False)]
)
def test_an_uncalibrated_channel_is_not_judged_by_the_zones(compared, v, v_0, steady):
    cfg = config(severity_calibrated=False)
    s = VibrationSeverity().run(severity_window(compared, v, v_0, steady), cfg)
    assert s.level == Level.OK, s.message
    assert s.message.startswith('not evaluated: the channel is declared uncalibrated')
    values = s.values_dict()
    assert values['evaluated'] == 'no: channel not calibrated'
    assert float(values['velocity_rms_mm_s']) == pytest.approx(v)
    assert 'zone' not in values and 'zone' not in s.message


def severity_statuses(gs, **kw):
    pipe = MonitoringPipeline(gs, config(**kw))
    res = feed(pipe, BlockStream(), 12, signal(gs))
    return [
        {st.name: st for st in r.statuses}['planetary_monitor: vibration severity'] for r in res
    ]


def test_an_uncalibrated_channel_never_raises_the_severity_alarm(gs):
    healthy = severity_statuses(gs)
    v = max(float(s.values_dict()['velocity_rms_mm_s']) for s in healthy)
    rough = dict(severity_ab_mm_s=v / 8, severity_bc_mm_s=v / 4, severity_cd_mm_s=v / 2)
    calibrated = severity_statuses(gs, **rough)  # every window in zone D
    assert calibrated and all(s.level == Level.ERROR for s in calibrated)
    uncalibrated = severity_statuses(gs, **rough, severity_calibrated=False)
    assert [s.level for s in uncalibrated] == [Level.OK] * len(calibrated)
    assert [s.values_dict()['velocity_rms_mm_s'] for s in uncalibrated] == [
        s.values_dict()['velocity_rms_mm_s'] for s in calibrated
    ]
    assert all('declared uncalibrated' in s.message for s in uncalibrated)


def test_severity_calibrated_is_a_bool():
    with pytest.raises(ValueError, match='severity_calibrated must be true or false'):
        PipelineConfig(severity_calibrated='false')


@pytest.mark.parametrize(
    'kw, text',
    [
        (dict(warn_z=-1.0), 'warn_z must be >= 0'),
        (dict(warn_z=5.0, error_z=4.0), 'error_z must be >= warn_z'),
        (dict(stationarity_step_db=0.0), 'stationarity_step_db must be > 0'),
        (dict(severity_alarm_fraction=-0.1), 'severity_alarm_fraction must be >= 0'),
    ],
)
def test_bad_limit_parameters(kw, text):
    with pytest.raises(ValueError, match=text):
        PipelineConfig(**kw)


def test_a_sideband_line_in_the_noise_is_measured_no_lower_than_the_noise(compared):
    """A line whose baseline energy sank below the baseline's noise floor (a near-empty
    band) is compared as that floor, not as a ratio of two noise fluctuations."""
    w = compared
    ind, base = dict(w.indicators), dict(w.baseline)
    base['sideband_line0'] = 1e-6 * base['sideband_noise0']
    ratio = SidebandFault._ratios(dataclasses.replace(w, baseline=MappingProxyType(base)), base)
    assert ratio[0] == pytest.approx(
        max(ind['sideband_line0'], base['sideband_noise0']) / base['sideband_noise0']
    )
    assert ratio[0] < 10.0
    # without the noise floors (an older baseline and window) the ratio is unbounded
    old_ind = {k: v for k, v in ind.items() if not k.startswith('sideband_noise')}
    old_base = {k: v for k, v in base.items() if not k.startswith('sideband_noise')}
    old = dataclasses.replace(w, indicators=MappingProxyType(old_ind))
    assert SidebandFault._ratios(old, old_base)[0] > 1e5


def test_a_fault_that_raises_the_floor_with_its_lines_is_not_masked(compared):
    """A broken tooth's impacts raise a window's noise floor along with its sideband lines:
    the ratio is measured against the baseline's floor, so a 10 dB rise of lines and floor
    together reads +10 dB, as it does with the window's floor unchanged."""
    w = compared
    base = dict(w.baseline)
    n = w.lines.offsets.size
    lines = {
        f'sideband_line{i}': 10.0 * max(base[f'sideband_line{i}'], base[f'sideband_noise{i}'])
        for i in range(n)
    }
    for floor_gain in (1.0, 10.0):
        floors = {f'sideband_noise{i}': floor_gain * base[f'sideband_noise{i}'] for i in range(n)}
        ind = MappingProxyType({**w.indicators, **lines, **floors})
        window = dataclasses.replace(w, indicators=ind)
        assert SidebandFault._ratios(window, base) == pytest.approx(10.0, rel=1e-9)
        # the naming's ratio counts a line only as far as it stands out of the window's
        # floor too: with the floor risen alike, a line that was at the baseline's floor
        # is no evidence of a comb
        naming = SidebandFault._ratios(window, base, window_floor=True)
        at_floor = np.array(
            [base[f'sideband_line{i}'] <= base[f'sideband_noise{i}'] for i in range(n)]
        )
        assert at_floor.any()
        expected = 10.0 if floor_gain == 1.0 else 1.0
        assert naming[at_floor] == pytest.approx(expected, rel=1e-9)


def _difference(m2_signal, noise, m4_signal=None):
    """Indicators of a difference signal: its moments with Gaussian noise of variance
    ``noise`` added (m4 = m4_s + 6 m2_s sigma^2 + 3 sigma^4), and the noise estimate."""
    m4_s = 1.5 * m2_signal**2 if m4_signal is None else m4_signal
    return {
        'tsa_sun_difference_m2': m2_signal + noise,
        'tsa_sun_difference_m4': m4_s + 6 * m2_signal * noise + 3 * noise**2,
        'tsa_sun_noise_m2': noise,
    }


def test_a_noise_floor_change_alone_is_no_difference_rise():
    base = _difference(1.0, 0.5)
    now = _difference(1.0, 0.5 * 10**0.75)  # the noise 7.5 dB up, the gears unchanged
    assert difference_rise_db(now, base, 'sun') == pytest.approx(0.0, abs=1e-9)
    # the uncorrected rise would have read several dB
    assert 0.5 * 10 * math.log10(now['tsa_sun_difference_m4'] / base['tsa_sun_difference_m4']) > 3


def test_a_difference_signal_rising_over_the_noise_is_its_rise():
    base = _difference(1.0, 0.01)
    now = _difference(4.0, 0.01)  # 6 dB more energy, same shape
    assert difference_rise_db(now, base, 'sun') == pytest.approx(6.02, abs=0.05)


def test_a_difference_signal_under_the_noise_is_measured_as_the_noise():
    base = _difference(0.01, 1.0)
    now = _difference(0.02, 1.0)  # a change 20 dB under the noise: not measurable
    assert difference_rise_db(now, base, 'sun') == pytest.approx(0.0, abs=1e-9)


def test_without_a_noise_estimate_the_rise_is_uncorrected():
    base, now = _difference(1.0, 0.5), _difference(2.0, 0.5)
    del base['tsa_sun_noise_m2']  # a baseline learned before the estimate existed
    expected = 5 * math.log10(now['tsa_sun_difference_m4'] / base['tsa_sun_difference_m4'])
    assert difference_rise_db(now, base, 'sun') == pytest.approx(expected)
    assert math.isnan(difference_rise_db(now, {}, 'sun'))
