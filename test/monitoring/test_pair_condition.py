"""The gear condition check on a fixed-axis pair (the SpectraQuest set): the pinion's and
the gear's synchronous averages from the speed input, graded against the baseline, and a
broken tooth named on its shaft from both pieces of evidence (the added energy, the FM4
rise). The signal is ``benchmarks/pair_localisation.py``'s, which counts the names over
noise seeds."""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType

import pytest
from benchmark_modules import load_benchmark

from planetary_monitor.errors import PipelineConfigError
from planetary_monitor.monitoring.checks import GearCondition, shaft_average_verdict
from planetary_monitor.monitoring.pipeline import PipelineConfig
from planetary_monitor.monitoring.trend import trend_values
from planetary_monitor.status import Level

pl = load_benchmark('pair_localisation')
ONSET = pl.BROKEN_FROM_S


def _run(broken: str | None, seed: int = 2, speed_error: float = 0.0, tsa_reference='speed'):
    """(start, gear condition status, result) of the 16-revolution windows of the 32/80
    pair; from ``ONSET`` one tooth of ``broken`` meshes with a transient. The speed input
    reads ``RPM (1 + speed_error)`` (a nominal speed)."""
    config = pl.pair_config(tsa_reference=tsa_reference)
    return pl.run_pair(broken, seed, config, speed_error=speed_error)


@pytest.fixture(scope='module')
def healthy():
    return _run(None)


@pytest.fixture(scope='module', params=[('gear', 2), ('gear', 9), ('pinion', 6)])
def broken(request):
    """Broken-tooth runs (member, seed) in which the energy rule alone leaves windows
    unlocalised (9, 13 and 13 of 97, 97 and 96; ``pair_localisation.py``)."""
    member, seed = request.param
    return member, _run(member, seed)


def test_the_pair_has_both_shaft_averages(healthy):
    values = healthy[-1][1].values_dict()
    trend = trend_values(healthy[-1][2])  # the shafts' FM0/FM4 and NA4/NB4 on the trend
    for shaft in ('pinion', 'gear'):
        # between a sinusoid's 1.5 (the shaft-rate lines) and the noise's 3: no impulse
        assert 1.4 < float(values[f'{shaft}_fm4']) < 3.5
        assert abs(float(values[f'{shaft}_fm4_rise_db'])) < 1.5
        assert trend[f'{shaft}_fm4'] == pytest.approx(float(values[f'{shaft}_fm4']), rel=1e-5)
        assert f'{shaft}_na4' in trend and f'{shaft}_nb4' in trend
    assert {s.level for _, s, _ in healthy} == {Level.OK}


def test_a_broken_tooth_is_graded_and_named_on_its_shaft_in_every_alarmed_window(broken):
    member, results = broken
    after = [s for start, s, _ in results if start >= ONSET]
    alarmed = pl.alarmed_after(results)
    assert len(alarmed) >= 0.9 * len(after)
    assert {v['likely_member'] for v in alarmed} == {member}
    # the energy rule alone leaves some unlocalised (its lead under 3 dB with the noise),
    # names no wrong shaft; the windows it leaves are named by the FM4 lead
    energy = pl.tally(alarmed, member, 'energy_member')
    assert energy['wrong'] == 0 and energy['unlocalised'] > 0
    by_fm4 = [v for v in alarmed if v['energy_member'] == 'unlocalised']
    assert all(0 < float(v['localisation_lead_db']) < 3.0 for v in by_fm4)
    assert all(float(v['fm4_lead_db']) >= float(v['fm4_margin_db']) for v in by_fm4)


def _alarmed_window(results, predicate):
    """The window and status values of the first alarmed window after the onset whose
    values satisfy ``predicate``."""
    for start, s, r in results:
        v = s.values_dict()
        if start >= ONSET and v.get('raw_level') in pl.ALARMED and predicate(v):
            return r.window, v
    raise AssertionError('no such window')


def test_the_evidence_disagreeing_leaves_the_damage_unlocalised(broken):
    """The gear's average holding most of the added energy but the pinion's FM4 rising
    ``fm4_margin_db`` more than the gear's: neither is named."""
    member, results = broken
    other = 'pinion' if member == 'gear' else 'gear'
    window, v = _alarmed_window(results, lambda v: v['energy_member'] == member)
    ind = dict(window.indicators)
    key = f'tsa_{other}_fm4'
    rise = float(v[f'{member}_fm4_rise_db']) + 2.0  # 2 dB over the named one's, margin 1.5
    ind[key] = window.baseline[key] * 10 ** (rise / 10)
    s = GearCondition().run(
        dataclasses.replace(window, indicators=MappingProxyType(ind)), pl.pair_config()
    )
    out = s.values_dict()
    assert s.level >= Level.WARN
    assert out['energy_member'] == member and out['likely_member'] == 'unlocalised'
    assert float(out['fm4_lead_db']) == pytest.approx(-2.0, abs=0.01)
    assert 'FM4 rose 2.0 dB more' in s.message


def test_the_fm4_margin_grows_with_the_learned_spread_of_the_fm4_rises():
    """A window named by its FM4 lead alone is left unlocalised when the baseline's FM4
    rises spread so much that ``warn_z sigma`` exceeds that lead."""
    results = _run('pinion', 6)
    window, v = _alarmed_window(results, lambda v: v['energy_member'] == 'unlocalised')
    assert v['likely_member'] == 'pinion'
    k = float(v['fm4_lead_db'])
    config = pl.pair_config()
    assert float(v['fm4_margin_db']) == config.fm4_margin_db
    sigma = k / config.warn_z  # each rise's spread: together sqrt(2) sigma, over k
    spread = dict(window.baseline_spread)
    for shaft in ('pinion', 'gear'):
        spread[f'gear {shaft} fm4'] = (spread.get(f'gear {shaft} fm4', (0.0, 0.0))[0], sigma)
    s = GearCondition().run(
        dataclasses.replace(window, baseline_spread=MappingProxyType(spread)), config
    )
    out = s.values_dict()
    assert float(out['fm4_margin_db']) == pytest.approx(math.sqrt(2) * k)
    assert out['likely_member'] == 'unlocalised'


@pytest.mark.parametrize(
    'energy, fm4, verdict',
    [
        (3.0, 0.0, (True, 'energy')),  # the energy lead alone, FM4 silent
        (math.inf, -1.4, (True, 'energy')),  # FM4 against it, within its margin
        (math.inf, -1.5, (False, 'disagree')),  # FM4 against it by its margin
        (2.9, 1.5, (True, 'fm4')),  # both for it, FM4 by its margin
        (0.1, 1.5, (True, 'fm4')),
        (0.0, 5.0, (False, 'weak')),  # no energy lead: no agreement
        (-math.inf, 5.0, (False, 'weak')),  # no member gained energy
        (2.9, 1.4, (False, 'weak')),
        (2.9, math.nan, (False, 'weak')),  # no FM4 evidence: the energy rule alone
        (3.0, math.nan, (True, 'energy')),
    ],
)
def test_the_verdict_from_both_pieces_of_evidence(energy, fm4, verdict):
    assert shaft_average_verdict(energy, 3.0, fm4, 1.5) == verdict


@pytest.mark.parametrize('bad', [0.0, -1.0, math.nan, math.inf, '1.5'])
def test_the_fm4_margin_is_validated(bad):
    with pytest.raises(PipelineConfigError, match='fm4_margin_db'):
        PipelineConfig(fm4_margin_db=bad)


def _named(results) -> list[str]:
    return [v.get('likely_member', '') for v in pl.alarmed_after(results)]


def test_without_a_tachometer_the_phase_tracked_on_the_mesh_line_keeps_the_gear_named():
    """A recording with a nominal speed only (0.3 % off, as a tachometer-less rig's): the
    phase integrated from it drifts 1.5 mesh cycles over a window and the averages smear;
    tracked on the mesh line (``tsa_reference = 'mesh_line'``) the gear is named as with a
    true speed."""
    nominal = _named(_run('gear', speed_error=0.003))
    tracked = _named(_run('gear', speed_error=0.003, tsa_reference='mesh_line'))
    after = sum(1 for start, _, _ in _run(None, speed_error=0.003) if start >= ONSET)
    assert tracked.count('gear') >= 0.8 * after
    assert set(tracked) <= {'gear', 'unlocalised'}
    assert nominal.count('gear') < 0.5 * after
