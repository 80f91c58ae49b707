"""The mesh-line TSA reference (``tsa_reference = 'mesh_line'``) through the pipeline.

A rig without a tachometer knows its speed only nominally (the set point in the block
headers, no speed topic), while the real speed jitters by +-0.5 %: over a 4 s window at
360 Hz that is +-7 mesh cycles, so a mesh phase integrated from the nominal speed smears
every synchronous average. Tracked on the mesh line instead, the averages and their
indicators agree with those referenced to the true speed input, and a tooth fault raises
the gear condition check just the same.
"""

from __future__ import annotations

import numpy as np
import pytest

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.config import PipelineConfig, short_name
from planetary_monitor.monitoring.pipeline import MonitoringPipeline
from planetary_monitor.sources.virtual_rig import VirtualRig
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

FS = 10240.0
RPM = 1500.0
ONSET_S = 8.0
SHAFTS = ('sun', 'planet1', 'planet2', 'planet3', 'ring')
# Agreement of the mesh-line reference with the speed input's, window by window on the
# healthy part (the mesh-line averages also leave out the window's first and last 1/B s,
# B = N f_c / 2 = 7.5 Hz, where the tracked phase is extrapolated).
FM0_REL = 0.10
FM4_REL = 0.15
RESIDUAL_ENERGY_FACTOR = 2.0  # 3 dB


@pytest.fixture(scope='module')
def runs():
    """One rig run (jitter, noise at 30 dB SNR, housing modes; a planet tooth fault from
    8 s) through three pipelines: the true speed input ('speed'), the nominal speed only
    with the mesh-line reference, and the nominal speed only with the speed reference."""
    gs = load_gearset('dong2021')
    rig = VirtualRig(
        gs,
        f'constant:{RPM:g}',
        FS,
        ('accel_x',),
        seed=3,
        fault=f'planet:0.3@{ONSET_S:g}',
        conditions='rig_seed=3,speed_jitter=0.005,snr_db=30,housing_modes=3',
    )
    speed = MonitoringPipeline(gs, PipelineConfig(baseline_windows=4))
    mesh_line = MonitoringPipeline(
        gs, PipelineConfig(baseline_windows=4, tsa_reference='mesh_line')
    )
    nominal = MonitoringPipeline(gs, PipelineConfig(baseline_windows=4))
    out = {'speed': [], 'mesh_line': [], 'nominal': []}
    nominal_rad_s = float(rpm_to_rad_s(RPM))
    for i in range(160):
        chunk = rig.read(1024)
        stamp = i * 1024 / FS
        true = SampleBlock(stamp, FS, i, chunk.speed_rad_s, rig.channels, chunk.samples)
        header = SampleBlock(stamp, FS, i, nominal_rad_s, rig.channels, chunk.samples)
        speed.add_speed(stamp + 0.05, chunk.speed_rad_s)
        out['speed'] += speed.add_vibration(true)
        out['mesh_line'] += mesh_line.add_vibration(header)  # no speed topic at all
        out['nominal'] += nominal.add_vibration(header)
    assert len({len(v) for v in out.values()}) == 1
    return out


def _healthy(runs, name):
    return [w for w in runs[name] if w.end_s <= ONSET_S]


def test_mesh_line_indicators_need_no_speed_input_and_agree_with_the_speed_reference(runs):
    pairs = list(zip(_healthy(runs, 'speed'), _healthy(runs, 'mesh_line')))
    assert len(pairs) >= 4
    for ref, tracked in pairs:
        assert tracked.speed_rpm == pytest.approx(RPM)  # only the nominal speed was known
        a, b = ref.indicators, tracked.indicators
        for s in SHAFTS:
            assert b[f'tsa_{s}_fm0'] == pytest.approx(a[f'tsa_{s}_fm0'], rel=FM0_REL), s
            assert b[f'tsa_{s}_fm4'] == pytest.approx(a[f'tsa_{s}_fm4'], rel=FM4_REL), s
            ratio = b[f'tsa_{s}_residual_m2'] / a[f'tsa_{s}_residual_m2']
            assert 1 / RESIDUAL_ENERGY_FACTOR < ratio < RESIDUAL_ENERGY_FACTOR, (s, ratio)


def test_the_nominal_speed_alone_smears_the_averages(runs):
    # Why the mesh line is needed: integrated from the nominal speed, the mesh phase drifts
    # by cycles within a window and the mesh energy leaks into the residual signal.
    pairs = list(zip(_healthy(runs, 'speed'), _healthy(runs, 'nominal')))
    for ref, smeared in pairs:
        ratios = [
            smeared.indicators[f'tsa_{s}_residual_m2'] / ref.indicators[f'tsa_{s}_residual_m2']
            for s in SHAFTS[:4]
        ]
        assert np.median(ratios) > 3.0, ratios


def test_a_planet_fault_raises_gear_condition_on_the_mesh_line_reference(runs):
    statuses = [
        s
        for w in runs['mesh_line']
        if w.start_s >= ONSET_S  # windows wholly in the fault: alarm_k of alarm_n reached
        for s in w.statuses
        if short_name(s.name) == 'gear condition'
    ]
    assert len(statuses) >= 4
    assert all(s.level in (Level.WARN, Level.ERROR) for s in statuses)
    named = [s.values_dict().get('likely_member') for s in statuses]
    assert np.mean([m == 'planet' for m in named]) > 0.8, named
    before = [
        s.level
        for w in _healthy(runs, 'mesh_line')
        for s in w.statuses
        if short_name(s.name) == 'gear condition'
    ]
    assert set(before) == {Level.OK}
