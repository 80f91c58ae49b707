"""Alarm semantics (issue 11 item 1): raised on persistence, cleared with hysteresis.

The unit tests drive :class:`~planetary_monitor.monitoring.alarms.Alarm` with statuses of
known levels; the bag test replays a bundled fault bag with the sideband threshold set at the
middle of the fault's own plateau, where the raw window levels flap, and counts the published
level changes.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.io.bundled_bags import BUNDLED_START_S
from planetary_monitor.monitoring.alarms import Alarm
from planetary_monitor.monitoring.checks import SidebandFault, SpeedConsistency
from planetary_monitor.monitoring.offline import analyze_bag
from planetary_monitor.monitoring.pipeline import PipelineConfig
from planetary_monitor.status import CheckStatus, Level

BAGS = Path(__file__).resolve().parents[2] / 'bags'
CFG = PipelineConfig(alarm_k=2, alarm_n=3, clear_windows=2, hysteresis_db=3.0)


def sideband(level, rise_db, limits=(6.0, 12.0)):
    """A raw sideband status graded ``rise_db`` against WARN/ERROR limits ``limits``."""
    return CheckStatus.make(
        'planetary_monitor: sideband fault',
        level,
        f'raw {level.name}',
        '',
        {
            'sun_rise_db': rise_db,
            'graded_db': rise_db,
            'warn_limit_db': limits[0],
            'error_limit_db': limits[1],
        },
    )


def drive(alarm, seq, config=CFG):
    out = []
    for i, (level, rise) in enumerate(seq):
        out.append(alarm.update(sideband(level, rise), float(i), float(i) + 4.0, config))
    return out


def test_a_level_is_raised_after_k_of_n_windows():
    ok, warn = Level.OK, Level.WARN
    seq = [(ok, 0.0), (warn, 7.0), (ok, 0.0), (warn, 7.0), (warn, 7.0)]
    out = drive(Alarm(SidebandFault()), seq)
    assert [s.level for s in out] == [ok, ok, ok, warn, warn]
    assert 'not yet confirmed: 1 of the last 2 windows' in out[1].message
    assert out[1].values_dict()['raw_level'] == 'WARN'
    v = out[3].values_dict()
    assert v['alarm_since_s'] == '1.000000'  # the first window of the run that raised it
    assert float(v['alarm_held_s']) == pytest.approx(6.0)  # to the end of window 3
    assert float(out[4].values_dict()['alarm_held_s']) == pytest.approx(7.0)


def test_it_clears_only_after_clear_windows_below_the_hysteresis():
    W, O = Level.WARN, Level.OK  # noqa: N806, E741
    alarm = Alarm(SidebandFault())
    drive(alarm, [(W, 7.0), (W, 7.0)])
    # 5 dB: under the 6 dB threshold but not by 3 dB -> held
    held = drive(alarm, [(O, 5.0)] * 4)
    assert all(s.level == W for s in held)
    assert 'WARN held since 0.000 s' in held[0].message and '0/2' in held[0].message
    # 2 dB: below by more than the margin -> cleared after two such windows
    cleared = drive(alarm, [(O, 2.0), (O, 2.0), (O, 2.0)])
    assert [s.level for s in cleared] == [W, O, O]
    assert 'alarm_since_s' not in cleared[-1].values_dict()
    # and a single WARN does not raise it again at once
    again = drive(alarm, [(W, 7.0)])
    assert again[0].level == O


def test_error_falls_to_what_the_windows_below_it_still_hold():
    E, W = Level.ERROR, Level.WARN  # noqa: N806
    alarm = Alarm(SidebandFault())
    out = drive(alarm, [(E, 14.0), (E, 14.0), (W, 7.0), (W, 7.0), (W, 7.0)])
    assert [s.level for s in out] == [Level.OK, E, E, W, W]


def test_a_check_without_db_grading_clears_on_levels_alone():
    alarm = Alarm(SpeedConsistency())
    seq = [Level.WARN, Level.WARN, Level.OK, Level.OK]
    s = [CheckStatus.make('planetary_monitor: speed consistency', lv, 'x') for lv in seq]
    out = [alarm.update(x, float(i), float(i) + 1, CFG) for i, x in enumerate(s)]
    assert [x.level for x in out] == [Level.OK, Level.WARN, Level.WARN, Level.OK]


def test_stale_passes_through_and_keeps_the_state():
    alarm = Alarm(SidebandFault())
    drive(alarm, [(Level.WARN, 7.0)] * 2)
    stale = CheckStatus.make('planetary_monitor: sideband fault', Level.STALE, 'not evaluated')
    assert alarm.update(stale, 2.0, 6.0, CFG) is stale
    assert drive(alarm, [(Level.OK, 7.0)])[0].level == Level.WARN


def test_one_of_one_is_the_raw_level():
    cfg = PipelineConfig(alarm_k=1, alarm_n=1, clear_windows=1, hysteresis_db=0.0)
    rng = np.random.default_rng(0)
    levels = [Level(int(x)) for x in rng.integers(0, 3, 40)]
    out = drive(Alarm(SidebandFault()), [(lv, 6.0 * int(lv)) for lv in levels], cfg)
    assert [s.level for s in out] == levels


@pytest.mark.parametrize(
    'kw, text',
    [
        (dict(alarm_k=4, alarm_n=3), 'alarm_k must be <= alarm_n'),
        (dict(clear_windows=0), 'clear_windows must be an integer >= 1'),
        (dict(hysteresis_db=-1.0), 'hysteresis_db must be >= 0'),
    ],
)
def test_bad_alarm_parameters(kw, text):
    with pytest.raises(ValueError, match=text):
        PipelineConfig(**kw)


def changes(levels):
    return sum(1 for a, b in zip(levels, levels[1:]) if a != b)


def test_a_bag_near_its_threshold_does_not_flap():
    """Ring fault bag, sideband WARN threshold at the lower quartile of the fault's own
    plateau (a quarter of its windows under it): the raw window levels flap, the published
    alarm (default persistence and hysteresis) is raised once and held. The limits are the
    floors alone (``warn_z = error_z = 0``), so the threshold is where the test puts it."""
    gs = load_gearset('dong2021')
    bag = BAGS / 'ring_fault_1500rpm'
    floors_only = PipelineConfig(warn_z=0.0, error_z=0.0)
    first = analyze_bag(bag, gs, floors_only, keep_signal=False)
    plateau = [
        float(w.raw_statuses[2].values_dict()['graded_db'])
        for w in first.windows
        if w.start_s - BUNDLED_START_S >= 12.0  # windows wholly after the fault onset
        and 'graded_db' in w.raw_statuses[2].values_dict()
    ]
    threshold = float(np.quantile(plateau, 0.25))
    cfg = dataclasses.replace(
        floors_only, sideband_warn_db=threshold, sideband_error_db=threshold + 100.0
    )
    result = analyze_bag(bag, gs, cfg, keep_signal=False)
    raw = [w.raw_statuses[2].level for w in result.windows]
    published = [w.statuses[2].level for w in result.windows]
    assert changes(raw) >= 3, raw  # the premise: near the threshold the raw levels flap
    assert changes(published) == 1, published  # raised once, then held
    assert published[-1] == Level.WARN
    # the 1 Hz timeline: same rhythm, and it flaps no more than the windows
    ticks = [t for t, _ in result.timeline]
    assert np.allclose(np.diff(ticks), 1.0)
    timeline = [
        {s.name: s for s in st}['planetary_monitor: sideband fault'] for _, st in result.timeline
    ]
    assert changes([s.level for s in timeline]) <= 2  # STALE -> OK -> WARN
    last = timeline[-1].values_dict()
    assert float(last['alarm_held_s']) > 0 and 'alarm_since_s' in last


def test_a_window_not_compared_holds_the_alarm():
    """Windows the check did not compare (learning, a changing operating condition) neither
    count towards raising nor clear an active level."""
    W, O = Level.WARN, Level.OK  # noqa: N806, E741
    alarm = Alarm(SidebandFault())
    drive(alarm, [(W, 7.0), (W, 7.0)])
    paused = CheckStatus.make(
        'planetary_monitor: sideband fault',
        Level.OK,
        'operating condition changing (level step): baseline comparison paused',
        '',
        {'comparison': 'paused'},
    )
    held = [alarm.update(paused, 2.0 + i, 6.0 + i, CFG) for i in range(5)]
    assert all(s.level == W for s in held)
    assert 'WARN held since 0.000 s, comparison paused' in held[0].message
    assert held[-1].values_dict()['raw_level'] == 'OK'
    assert drive(alarm, [(O, 2.0)])[0].level == W  # the first window below counts 1 of 2
    fresh = Alarm(SidebandFault())
    out = [fresh.update(paused, float(i), float(i) + 4, CFG) for i in range(3)]
    assert [s.level for s in out] == [O, O, O]
    assert drive(fresh, [(W, 7.0)])[0].level == O  # paused windows did not count
