"""The gear condition check on a fixed-axis pair (the SpectraQuest set): the pinion's and
the gear's synchronous averages from the speed input, graded against the baseline, and a
broken gear tooth named on the gear's shaft."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.config import short_name
from planetary_monitor.monitoring.pipeline import MonitoringPipeline, PipelineConfig
from planetary_monitor.monitoring.trend import trend_values
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

FS, RPM, N = 10_000.0, 1394.7, 1000  # the GFD rig's nominal rate and input speed


def _run(
    broken_from_s: float,
    seconds: float = 30.0,
    seed: int = 2,
    speed_error: float = 0.0,
    tsa_reference: str = 'speed',
):
    """(start, gear condition status, trend values) of the 16-revolution windows of a 32/80
    pair, the input shaft at RPM; from ``broken_from_s`` one gear tooth in 80 meshes with a
    transient. The speed input reads ``RPM (1 + speed_error)`` (a nominal speed)."""
    gs = load_gearset('spectraquest_gfd')
    config = PipelineConfig(window_revs=16.0, baseline_windows=8, tsa_reference=tsa_reference)
    pipe = MonitoringPipeline(gs, config)
    header = float(rpm_to_rad_s(RPM * (1.0 + speed_error)))
    rng = np.random.default_rng(seed)
    f1 = RPM / 60.0
    out = []
    for seq in range(int(seconds * FS / N)):
        t = (seq * N + np.arange(N)) / FS
        phi = 32 * f1 * t  # mesh cycles
        x = np.sin(2 * math.pi * phi) + 0.3 * np.sin(2 * math.pi * 2 * phi + 0.4)
        x += 0.2 * np.cos(2 * math.pi * phi / 32) + 0.1 * np.cos(2 * math.pi * phi / 80)
        cycle = np.mod(phi, 80)
        pulse = np.where(cycle < 1.0, np.exp(-4.0 * cycle), 0.0) * np.sin(6 * math.pi * phi)
        x += np.where(t >= broken_from_s, 2.0, 0.0) * pulse + 0.1 * rng.standard_normal(N)
        block = SampleBlock(t[0], FS, seq, header, ('a1',), x[None, :])
        for r in pipe.add_vibration(block):
            status = {short_name(s.name): s for s in r.statuses}['gear condition']
            out.append((r.start_s, status, trend_values(r)))
    return out


@pytest.fixture(scope='module')
def healthy():
    return _run(math.inf)


@pytest.fixture(scope='module')
def broken():
    return _run(12.0)


def test_the_pair_has_both_shaft_averages(healthy):
    values = healthy[-1][1].values_dict()
    trend = healthy[-1][2]  # the shafts' FM0/FM4 and NA4/NB4 on gearbox/indicators
    for shaft in ('pinion', 'gear'):
        # between a sinusoid's 1.5 (the shaft-rate lines) and the noise's 3: no impulse
        assert 1.4 < float(values[f'{shaft}_fm4']) < 3.5
        assert abs(float(values[f'{shaft}_fm4_rise_db'])) < 1.5
        assert trend[f'{shaft}_fm4'] == pytest.approx(float(values[f'{shaft}_fm4']), rel=1e-5)
        assert f'{shaft}_na4' in trend and f'{shaft}_nb4' in trend
    assert {s.level for _, s, _ in healthy} == {Level.OK}


def test_a_broken_gear_tooth_is_graded_and_named_on_the_gear(broken):
    after = [s for start, s, _ in broken if start >= 12.0]
    assert after
    alarmed = [s for s in after if s.level in (Level.WARN, Level.ERROR)]
    assert len(alarmed) >= 0.9 * len(after)
    named = [s.values_dict()['likely_member'] for s in alarmed]
    # never the pinion; in a few windows the gear's lead in added energy (about 7 dB: the
    # pinion's average holds the transient at two places at 1/5 of it) falls under the
    # 3 dB margin with the noise, and the status says unlocalised
    assert set(named) <= {'gear', 'unlocalised'}
    assert named.count('gear') >= 0.8 * len(named)


def _named(results) -> list[str]:
    after = [s for start, s, _ in results if start >= 12.0]
    return [s.values_dict().get('likely_member', '') for s in after if s.level >= Level.WARN]


def test_without_a_tachometer_the_phase_tracked_on_the_mesh_line_keeps_the_gear_named():
    """A recording with a nominal speed only (0.3 % off, as a tachometer-less rig's): the
    phase integrated from it drifts 1.5 mesh cycles over a window and the averages smear;
    tracked on the mesh line (``tsa_reference = 'mesh_line'``) the gear is named as with a
    true speed."""
    nominal = _named(_run(12.0, speed_error=0.003))
    tracked = _named(_run(12.0, speed_error=0.003, tsa_reference='mesh_line'))
    after = sum(1 for start, _, _ in _run(math.inf, speed_error=0.003) if start >= 12.0)
    assert tracked.count('gear') >= 0.8 * after
    assert set(tracked) <= {'gear', 'unlocalised'}
    assert nominal.count('gear') < 0.5 * after
