"""The gear condition's fault-lattice statistics: the rise of the planet-pass lattice (graded
from ``lattice_warn_db``, cleared with ``lattice_hysteresis_db``) and of the sun's fault comb
on it (graded from ``gear_warn_db``), on a real window compared with its learned baseline."""

from __future__ import annotations

import dataclasses
from types import MappingProxyType

import numpy as np
import pytest
from gear_signals import BlockStream, gear_signal

from planetary_monitor.errors import PipelineConfigError
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.alarms import Alarm
from planetary_monitor.monitoring.checks import (
    LATTICE_COMB,
    LATTICE_RING,
    LATTICE_STATISTICS,
    GearCondition,
)
from planetary_monitor.monitoring.pipeline import MonitoringPipeline, PipelineConfig
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

RPM = 1500.0


def config(**kw):
    base = dict(baseline_windows=4, alarm_k=1, alarm_n=1, clear_windows=1, hysteresis_db=0.0)
    base.update(kw)
    return PipelineConfig(**base)


@pytest.fixture(scope='module')
def compared():
    """A healthy window of the dong2021 set compared with its learned baseline."""
    gs = load_gearset('dong2021')
    pipe = MonitoringPipeline(gs, config())
    stream, rng = BlockStream(), np.random.default_rng(1)
    res = []
    for _ in range(int(round(12 * stream.fs / stream.n))):
        block = stream.next(lambda t: gear_signal(gs, t, RPM, rng=rng), RPM)
        pipe.add_speed(block.stamp_s, float(rpm_to_rad_s(RPM)))
        res += pipe.add_vibration(block)
    window = res[-1].window
    assert window.baseline is not None
    return window


def raised(window, **rises_db):
    """The window with its lattice indicators raised over the baseline's by ``rises_db``
    (``ring``, ``comb``) [dB], the learned spread left out (the floors alone grade)."""
    ind = dict(window.indicators)
    for name, rise in rises_db.items():
        key = LATTICE_STATISTICS[{'ring': LATTICE_RING, 'comb': LATTICE_COMB}[name]]
        ind[key] = window.baseline[key] * 10 ** (rise / 10)
    return dataclasses.replace(
        window, indicators=MappingProxyType(ind), baseline_spread=MappingProxyType({})
    )


def test_the_baseline_learns_the_spread_of_both_lattice_statistics(compared):
    assert {LATTICE_RING, LATTICE_COMB} <= set(compared.baseline_spread)
    devs = GearCondition().deviations(compared, compared.baseline)
    assert set(LATTICE_STATISTICS) <= set(devs)


def test_the_healthy_window_is_ok(compared):
    s = GearCondition().run(raised(compared, ring=0.0, comb=0.0), config())
    assert s.level == Level.OK, s.message


@pytest.mark.parametrize('rise, level', [(0.5, Level.OK), (1.2, Level.WARN), (3.5, Level.ERROR)])
def test_a_planet_pass_lattice_rise_is_graded_from_lattice_warn_db(compared, rise, level):
    s = GearCondition().run(raised(compared, ring=rise, comb=0.0), config())
    assert s.level == level, s.message
    v = s.values_dict()
    if level != Level.OK:
        assert v['graded_statistic'] == LATTICE_RING
        assert float(v['graded_db']) == pytest.approx(rise, abs=1e-6)
        assert float(v['warn_limit_db']) == pytest.approx(0.8)
        assert float(v['error_limit_db']) == pytest.approx(3.0)
        assert f'lattice ring {rise:+.1f} dB' in s.message
        assert v['likely_member'] in ('sun', 'planet', 'ring', 'unlocalised')


def test_the_floors_are_the_configs(compared):
    s = GearCondition().run(raised(compared, ring=1.2), config(lattice_warn_db=1.5))
    assert s.level == Level.OK, s.message


@pytest.mark.parametrize('rise, level', [(4.0, Level.OK), (5.0, Level.WARN), (9.5, Level.ERROR)])
def test_a_sun_comb_rise_is_graded_from_gear_warn_db(compared, rise, level):
    s = GearCondition().run(raised(compared, ring=0.0, comb=rise), config())
    assert s.level == level, s.message
    if level != Level.OK:
        assert s.values_dict()['graded_statistic'] == LATTICE_COMB
        assert float(s.values_dict()['warn_limit_db']) == pytest.approx(4.5)


def test_the_planet_pass_lattice_clears_with_its_own_hysteresis(compared):
    cfg = config(hysteresis_db=3.0, clear_windows=2)
    check = GearCondition()
    alarm = Alarm(check)
    levels = []
    for i, rise in enumerate([1.2, 0.6, 0.6, 0.3, 0.3]):
        status = check.run(raised(compared, ring=rise, comb=0.0), cfg)
        if rise >= 1.0:
            assert check.hysteresis_db(status, cfg) == pytest.approx(0.4)
        levels.append(alarm.update(status, float(i), i + 4.0, cfg).level)
    # 0.6 dB is under the 0.8 dB limit but not by lattice_hysteresis_db = 0.4: held;
    # two windows at 0.3 dB clear it (with hysteresis_db = 3 dB it would never clear)
    assert levels == [Level.WARN, Level.WARN, Level.WARN, Level.WARN, Level.OK]


def test_every_statistic_must_lie_under_its_own_hysteresis_to_clear(compared):
    cfg = config(hysteresis_db=3.0)
    check = GearCondition()
    # the planet-pass lattice leads (0.3 - 0.8 = -0.5 dB against the comb's 1.6 - 4.5 =
    # -2.9 dB) and lies 0.5 dB under its limit, more than its 0.4 dB hysteresis; the comb is
    # 2.9 dB under its limit, less than the 3 dB of hysteresis_db: not below yet
    status = check.run(raised(compared, ring=0.3, comb=1.6), cfg)
    assert status.level == Level.OK
    assert status.values_dict()['graded_statistic'] == LATTICE_RING
    assert float(status.values_dict()['clear_margin_warn_db']) == pytest.approx(0.1, abs=1e-6)
    assert not check.below(status, 1, cfg)
    status = check.run(raised(compared, ring=0.3, comb=1.4), cfg)
    assert check.below(status, 1, cfg)
    # the averages (unchanged, far under their limits) and the ring lattice under ERROR
    assert check.below(check.run(raised(compared, ring=2.0, comb=0.0), cfg), 2, cfg)
    assert not check.below(check.run(raised(compared, ring=2.7, comb=0.0), cfg), 2, cfg)


@pytest.mark.parametrize(
    'kw, name',
    [
        ({'lattice_warn_db': 0.0}, 'lattice_warn_db'),
        ({'lattice_warn_db': float('nan')}, 'lattice_warn_db'),
        ({'lattice_warn_db': 2.0, 'lattice_error_db': 1.0}, 'lattice_error_db'),
        ({'lattice_hysteresis_db': -0.1}, 'lattice_hysteresis_db'),
    ],
)
def test_the_lattice_parameters_are_validated(kw, name):
    with pytest.raises(PipelineConfigError, match=name):
        PipelineConfig(**kw)
