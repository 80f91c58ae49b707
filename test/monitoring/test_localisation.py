"""The localisation rule (monitoring.checks.decide_member, localise) on synthetic evidence,
and the checks' use of it on windows."""

from __future__ import annotations

import math
from types import MappingProxyType

import pytest

from planetary_monitor.errors import PipelineConfigError
from planetary_monitor.monitoring.checks import (
    LATTICE_ORDER,
    CombEvidence,
    decide_member,
    localise,
)
from planetary_monitor.monitoring.config import PipelineConfig
from planetary_monitor.monitoring.window import QualityCounts, Window


def rises(planet, sun, ring=0.0):
    return {'planet': planet, 'sun': sun, 'ring': ring}


@pytest.mark.parametrize(
    'evidence, member',
    [
        (rises(8.0, 9.0, 5.0), 'planet'),  # a planet fault fills the whole 1/P lattice
        (rises(0.3, 12.0, 6.0), 'sun'),  # a sun fault: its lines, not the planet's
        (rises(1.4, 12.0), 'sun'),  # a planet rise below the margin is no evidence
        (rises(0.2, -0.4, 7.0), 'ring'),  # only the planet-pass lattice: ring by exclusion
        (rises(-3.0, -2.0, -1.0), 'ring'),
        (rises(1.5, 0.0), 'planet'),  # the margin itself counts
        (rises(1.0, 1.8), 'planet'),  # both rose about equally: a weak planet fault
        (rises(0.5, 2.0), 'sun'),  # less than half the sun's rise: not the planet's
    ],
)
def test_the_finest_member_whose_own_lines_rose_is_named(evidence, member):
    named, reason = decide_member(evidence, 1.5)
    assert named == member, reason
    assert reason


def test_the_reason_says_what_was_seen():
    _, reason = decide_member(rises(0.4, 10.0), 1.5)
    assert '+10.0 dB' in reason and 'ring' in reason
    _, reason = decide_member(rises(0.4, 0.2, 9.0), 1.5)
    assert 'ring lattice only' in reason and 'planet +0.4 dB' in reason


@pytest.mark.parametrize('bad', [math.nan, math.inf])
def test_missing_evidence_of_a_finer_member_is_unlocalised(bad):
    named, reason = decide_member(rises(bad, 10.0), 1.5)
    assert named == 'unlocalised' and 'planet' in reason
    named, _ = decide_member({'sun': 3.0, 'ring': 1.0}, 1.5)
    assert named == 'unlocalised'


@pytest.mark.parametrize(
    'comb, member',
    [
        (CombEvidence('sun', 9.0, 8.0, 0.3), 'sun'),  # the sun comb only: a sun fault
        (CombEvidence('sun', 6.0, 3.0, 3.0), 'ring'),  # comb and rest alike: a ring fault
        (CombEvidence('sun', 6.0, 3.0, 1.6), 'ring'),  # more than half the comb's excess
        (CombEvidence('sun', 1.0, 0.3, 0.0), 'ring'),  # a comb rise under the margin
        (CombEvidence('sun', math.nan, 0.0, 0.0), 'ring'),
        (None, 'ring'),
    ],
)
def test_the_sun_comb_on_the_ring_lattice_tells_a_sun_fault_from_a_ring_fault(comb, member):
    named, reason = decide_member(rises(0.2, 0.4, 3.0), 1.5, comb=comb)
    assert named == member, reason
    if member == 'sun':
        assert 'comb' in reason and '+9.0 dB' in reason


def test_the_comb_does_not_override_a_finer_members_own_lines():
    comb = CombEvidence('sun', 9.0, 8.0, 0.0)
    assert decide_member(rises(6.0, 5.0), 1.5, comb=comb)[0] == 'planet'


def test_a_larger_margin_turns_a_weak_finer_rise_into_the_coarsest_member():
    assert decide_member(rises(0.0, 2.0), 1.5)[0] == 'sun'
    assert decide_member(rises(0.0, 2.0), 3.0)[0] == 'ring'
    assert LATTICE_ORDER == ('planet', 'sun', 'ring')


def window(indicators, baseline):
    return Window(
        start_s=0.0,
        end_s=4.0,
        sample_rate_hz=10240.0,
        speed_rpm=1500.0,
        spread_rpm=0.0,
        steady=True,
        axis='hz',
        scale=1.0,
        spectrum=None,
        kinematics=None,
        lines=None,
        indicators=MappingProxyType(indicators),
        baseline=None if baseline is None else MappingProxyType(baseline),
        baseline_note='',
        prediction=None,
        quality=QualityCounts(),
    )


def test_localise_compares_the_window_with_its_baseline():
    base = {'tsa_lattice_planet': 1.0, 'tsa_lattice_sun': 1.0, 'tsa_lattice_ring': 100.0}
    now = {'tsa_lattice_planet': 1.1, 'tsa_lattice_sun': 10.0, 'tsa_lattice_ring': 400.0}
    loc = localise(window(now, base), PipelineConfig())
    assert loc.member == 'sun'
    assert loc.rise_db['sun'] == pytest.approx(10.0)
    assert loc.rise_db['ring'] == pytest.approx(6.02, abs=0.01)
    # the margin is the config's
    loc = localise(window(now, base), PipelineConfig(lattice_margin_db=12.0))
    assert loc.member == 'ring'


def test_localise_reads_the_comb_split_of_window_and_baseline():
    base = {'tsa_lattice_planet': 1.0, 'tsa_lattice_sun': 1.0, 'tsa_lattice_ring': 4.0}
    now = {'tsa_lattice_planet': 1.0, 'tsa_lattice_sun': 1.1, 'tsa_lattice_ring': 4.2}
    base.update(tsa_lattice_sun_comb=1.0, tsa_lattice_ring_rest=4.0)
    loc = localise(
        window({**now, 'tsa_lattice_sun_comb': 9.0, 'tsa_lattice_ring_rest': 4.1}, base),
        PipelineConfig(),
    )
    assert loc.member == 'sun' and loc.comb.excess == pytest.approx(8.0)
    assert loc.comb.rise_db == pytest.approx(9.54, abs=0.01)
    assert loc.comb.rest_excess == pytest.approx(0.1)
    loc = localise(
        window({**now, 'tsa_lattice_sun_comb': 9.0, 'tsa_lattice_ring_rest': 9.0}, base),
        PipelineConfig(),
    )
    assert loc.member == 'ring'
    # a baseline learned before the split existed: no comb evidence, the ring by exclusion
    old = {k: v for k, v in base.items() if not k.endswith(('_comb', '_rest'))}
    loc = localise(
        window({**now, 'tsa_lattice_sun_comb': 9.0, 'tsa_lattice_ring_rest': 4.1}, old),
        PipelineConfig(),
    )
    assert loc.comb is None and loc.member == 'ring'


def test_localise_needs_lattice_evidence_in_window_and_baseline():
    base = {'tsa_lattice_planet': 1.0, 'tsa_lattice_sun': 1.0, 'tsa_lattice_ring': 100.0}
    assert localise(window({}, base), PipelineConfig()) is None
    assert localise(window(base, None), PipelineConfig()) is None
    assert localise(window(base, {'rms': 1.0}), PipelineConfig()) is None


@pytest.mark.parametrize('bad', [0.0, -1.0, math.nan])
def test_the_margin_is_validated(bad):
    with pytest.raises(PipelineConfigError, match='lattice_margin_db'):
        PipelineConfig(lattice_margin_db=bad)
