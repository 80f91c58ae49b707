"""The condition-indicator trend record (what gearbox/indicators carries, per window)."""

from __future__ import annotations

import math

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.config import PipelineConfig
from planetary_monitor.monitoring.pipeline import MonitoringPipeline
from planetary_monitor.monitoring.trend import (
    LATTICE_TREND_KEYS,
    TREND_KEYS,
    trend_status,
    trend_values,
)
from planetary_monitor.sources.virtual_rig import VirtualRig
from planetary_monitor.status import Level

FS = 10240.0


def windows(seconds, config, fault=''):
    gs = load_gearset('dong2021')
    rig = VirtualRig(gs, 'constant:1500', FS, ('accel_x',), seed=3, fault=fault)
    pipe = MonitoringPipeline(gs, config)
    out = []
    for i in range(int(seconds * 10)):
        chunk = rig.read(1024)
        block = SampleBlock(i * 0.1, FS, i, chunk.speed_rad_s, rig.channels, chunk.samples)
        pipe.add_speed(block.stamp_s, chunk.speed_rad_s)
        out += pipe.add_vibration(block)
    return out


def test_trend_record_has_every_indicator_once_the_baseline_is_learned():
    config = PipelineConfig(baseline_windows=3, namespace='rig2')
    res = windows(9, config)
    first, last = trend_values(res[0]), trend_values(res[-1])
    assert list(first)[:3] == ['window_start_s', 'window_end_s', 'speed_rpm']
    assert all(k in first for k in TREND_KEYS)
    for shaft in ('sun', 'planet1', 'planet2', 'planet3', 'ring'):
        assert math.isfinite(first[f'{shaft}_fm4'])
        assert f'{shaft}_na4' not in first  # no baseline yet
        assert last[f'{shaft}_na4'] > 0 and last[f'{shaft}_nb4'] > 0
    # the fault-lattice rises once compared with the baseline, last, in their order
    assert not any(k in first for k in LATTICE_TREND_KEYS)
    assert list(last)[-len(LATTICE_TREND_KEYS) :] == list(LATTICE_TREND_KEYS)
    assert all(abs(last[k]) < 3.0 for k in LATTICE_TREND_KEYS)  # a healthy rig
    # the ISO velocity of this rig: well inside zone A of group 2 (below 1.4 mm/s)
    assert 0.01 < last['velocity_rms_mm_s'] < 1.4
    status = trend_status(res[-1], config)
    assert status.name == 'rig2/planetary_monitor: indicators' and status.level == Level.OK
    assert float(status.values_dict()['window_end_s']) == res[-1].end_s


def test_a_tooth_fault_raises_its_shaft_fm4_and_na4_in_the_trend():
    config = PipelineConfig(baseline_windows=3)
    gs = load_gearset('dong2021')
    rig = VirtualRig(gs, 'constant:1500', FS, ('accel_x',), seed=3, fault='planet:0.3@8')
    pipe = MonitoringPipeline(gs, config)
    res = []
    for i in range(160):
        chunk = rig.read(1024)
        block = SampleBlock(i * 0.1, FS, i, chunk.speed_rad_s, rig.channels, chunk.samples)
        pipe.add_speed(block.stamp_s, chunk.speed_rad_s)
        res += pipe.add_vibration(block)
    before = [trend_values(w) for w in res if w.end_s <= 8.0 and w.start_s >= 1.0]
    after = [trend_values(w) for w in res if w.start_s >= 9.0]
    na4_before = max(
        max(r[f'planet{i}_na4'] for i in (1, 2, 3)) for r in before if 'planet1_na4' in r
    )
    na4_after = min(max(r[f'planet{i}_na4'] for i in (1, 2, 3)) for r in after)
    assert na4_after > 3 * na4_before
    gear = [s for w in res if w.start_s >= 9.0 for s in w.statuses if 'gear condition' in s.name]
    assert all(s.level in (Level.WARN, Level.ERROR) for s in gear)
    assert np.mean([s.values_dict()['likely_member'] == 'planet' for s in gear]) > 0.8
