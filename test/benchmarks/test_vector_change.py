"""``benchmarks/vector_change.py``: the change statistic on analytic signals, and its report
(no rig run)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from benchmark_modules import load_benchmark

vc = load_benchmark('vector_change')
de = vc.de

FS = 10240.0
MESH_HZ = 360.0  # a constant mesh rate: the phase is exact
PERIOD = 24  # mesh cycles (the ring lattice's period of dong2021)


def _record(seconds: float, seed: int, healthy: float, added: float, from_s: float):
    """Unit white noise, plus a healthy P-periodic signature of amplitude ``healthy`` on
    every line of the period, plus from ``from_s`` another one of amplitude ``added``."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS)) / FS
    phase = MESH_HZ * t
    x = rng.standard_normal(t.size)
    for j in range(6, 6 * PERIOD, 5):  # orders j / 24 within 0.25-6
        arg = 2 * np.pi * j * phase / PERIOD
        x += healthy * np.cos(arg + 0.3 * j)
        x += np.where(t >= from_s, added, 0.0) * np.cos(arg + 1.1 * j)
    return x, phase


def _z(x, phase, reference=(1.0, 7.0), record=(8.0, 20.0)):
    spectra, start, end = vc.period_spectra(x, FS, phase, PERIOD)

    def avg(span):
        return vc.record_average(spectra[(start >= span[0]) & (end <= span[1])])

    lines = vc.member_lines(PERIOD, spectra.shape[1], mesh_per_rev=14.4)
    return vc.change_z(avg(reference), avg(record), lines)


def test_with_no_change_z_is_about_standard_normal():
    zs = [_z(*_record(20.0, seed, healthy=0.0, added=0.0, from_s=math.inf)) for seed in range(8)]
    assert abs(np.mean(zs)) < 1.0 and max(map(abs, zs)) < 4.0


def test_a_strong_healthy_signature_cancels():
    # lines 30 dB over the noise per line in each record, present in both: no change
    zs = [_z(*_record(20.0, seed, healthy=0.5, added=0.0, from_s=math.inf)) for seed in range(4)]
    assert max(map(abs, zs)) < 4.0


def test_a_signature_added_after_the_reference_is_found():
    x, phase = _record(20.0, 1, healthy=0.5, added=0.02, from_s=7.5)
    assert _z(x, phase) > 10.0


def test_a_record_without_a_whole_period_is_refused():
    n = int(0.05 * FS)  # 18 mesh cycles, under one period of 24
    with pytest.raises(ValueError, match='no whole period'):
        vc.period_spectra(np.zeros(n), FS, MESH_HZ * np.arange(n) / FS, PERIOD)


def test_no_line_to_count_is_refused():
    pair = (np.ones(4, complex), np.ones(4))
    with pytest.raises(ValueError, match='no line'):
        vc.change_z(pair, pair, np.zeros(4, bool))


def test_an_average_of_one_period_is_refused():
    with pytest.raises(ValueError, match='at least 2'):
        vc.record_average(np.ones((1, 5), complex))


def _result(index, member, severity, detected, z):
    case = de.Case(index, member, severity, 1500.0, 10.0, 'steady', 1000)
    return {'case': case, 'detected': detected, 'z': dict(zip(vc.MEMBERS, z))}


def test_report_counts_the_faults_over_the_largest_healthy_value():
    results = [
        _result(48, '', 0.0, False, [0.5, 2.5, -1.0]),
        _result(49, '', 0.0, False, [1.0, -0.3, 0.2]),
        _result(5, 'sun', 0.1, False, [2.0, 1.0, 0.0]),  # under 2.5: not reached
        _result(6, 'sun', 0.2, False, [0.0, 0.0, 3.0]),  # over it: a miss reached
        _result(7, 'sun', 0.3, True, [40.0, 9.0, 9.0]),
        _result(1, 'sun', 0.05, False, [9.0, 9.0, 9.0]),  # not scored as D
    ]
    lines = vc.vector_lines(results)
    assert lines[1] == 'healthy runs (2), largest Z +2.5'
    assert lines[-1] == (
        'vector_change healthy_max 2.5 reached 2 misses_reached 1 over_z5 1 '
        'misses_over_z5 0 of 3 faults, 2 misses'
    )
    assert vc.vector_lines(results, z_limit=2.8)[-1].split()[8:11] == [
        '2',
        'misses_over_z2.8',
        '1',
    ]
    rows = {ln.split()[0]: ln.split() for ln in lines if ln[:1].isdigit()}
    assert rows['5'][-2:] == ['no', 'no'] and rows['6'][-2:] == ['no', 'yes']


def test_report_needs_healthy_and_faulty_cases():
    with pytest.raises(ValueError, match='needs healthy runs'):
        vc.vector_lines([_result(48, '', 0.0, False, [0.0, 0.0, 0.0])])
