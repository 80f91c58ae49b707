"""``benchmarks/coherent_lattice.py``: the coherent gain of a long record, on an analytic
signal, and its report (no rig run)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from benchmark_modules import load_benchmark

from planetary_monitor.dsp import tsa
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.units import rpm_to_rad_s

cl = load_benchmark('coherent_lattice')
de = cl.de

RPM = 1500.0
POINTS_PER_CYCLE = 256  # the periodic waveform's grid (interpolated onto the samples)


def _stream(seconds: float, line_amplitude: float, seed: int):
    """A rig-like stream at a constant 1500 rpm: unit white noise plus a signature periodic
    in P mesh cycles with equal lines of ``line_amplitude`` on every *planet* own line of
    the pipeline's band, random phases; (speeds per block, samples (blocks, 1, BLOCK))."""
    gearset = load_gearset('dong2021')
    k = kinematics(gearset, RPM)
    lattice = tsa.fault_lattice(k.sun_teeth, k.planet_teeth, k.ring_teeth, k.n_planets)
    p = lattice.period
    rng = np.random.default_rng(seed)
    j = np.arange(1, 6 * p + 1)
    own = j[lattice.own_bins(j)['planet']]
    n = p * POINTS_PER_CYCLE
    spectrum = np.zeros(n // 2 + 1, complex)
    spectrum[own] = line_amplitude * n / 2 * np.exp(2j * np.pi * rng.random(own.size))
    wave = np.fft.irfft(spectrum, n)
    blocks = int(round(seconds * de.FS / de.BLOCK))
    t = np.arange(blocks * de.BLOCK) / de.FS
    cycles = k.mesh_hz * t  # mesh phase at a constant speed [mesh cycles]
    grid = (cycles % p) * POINTS_PER_CYCLE
    x = np.interp(grid, np.arange(n + 1), np.append(wave, wave[0]))
    x = x + rng.standard_normal(t.size)
    speeds = np.full(blocks, float(rpm_to_rad_s(RPM)))
    return speeds, x.reshape(blocks, 1, de.BLOCK), gearset, k


def _noise_mean(periods: int) -> float:
    """Mean of a noise line's ratio ``p_j``: a periodogram bin over the mean of the
    ``n = 2 (M - 1)`` bins around it, F(2, 2n)-distributed, mean ``n / (n - 1)``."""
    n = 2 * (periods - 1)
    return n / (n - 1)


def test_noise_alone_stays_at_the_noise_mean_whatever_the_record_length():
    speeds, samples, gearset, k = _stream(20.0, 0.0, seed=1)
    for length, periods in ((4.0, 6), (20.0, 33)):
        g = cl.record_lattice(speeds, samples, 20.0 - length, 20.0, gearset)
        for member in cl.MEMBERS:
            assert g[member] == pytest.approx(_noise_mean(periods), abs=0.2), (length, g)


def test_a_periodic_signature_gains_as_the_number_of_periods():
    """The planet's lines' excess over the noise, ``G / E[G_noise] - 1``, grows as the
    number M of whole periods in the record (coherent gain): M = 6 in 4 s, 33 in 20 s at
    360 Hz mesh and P = 216 cycles. An incoherent average of the five 4 s records would keep
    that excess."""
    speeds, samples, gearset, k = _stream(20.0, 0.008, seed=2)
    p = tsa.fault_lattice(k.sun_teeth, k.planet_teeth, k.ring_teeth, k.n_planets).period
    short = cl.record_lattice(speeds, samples, 16.0, 20.0, gearset)
    long = cl.record_lattice(speeds, samples, 0.0, 20.0, gearset)
    m_short = int(4.0 * k.mesh_hz) // p
    m_long = int(20.0 * k.mesh_hz) // p
    assert (m_short, m_long) == (6, 33)
    excess_short = short['planet'] / _noise_mean(m_short) - 1.0
    excess_long = long['planet'] / _noise_mean(m_long) - 1.0
    assert 0.3 < excess_short < 1.0, short
    assert excess_long / excess_short == pytest.approx(m_long / m_short, rel=0.2)
    # the signature is on the planet's own lines only: the coarser lattices stay at noise
    assert long['sun'] == pytest.approx(_noise_mean(m_long), abs=0.2)
    assert long['ring'] == pytest.approx(_noise_mean(m_long), abs=0.2)


def test_a_record_outside_the_stream_is_refused_by_name():
    speeds, samples, gearset, _ = _stream(4.0, 0.0, seed=3)
    with pytest.raises(ValueError, match=r'record 2-6 s is not within the stream \(0-4 s\)'):
        cl.record_lattice(speeds, samples, 2.0, 6.0, gearset)


def _result(index, member, severity, detected, rises_by_length):
    case = de.Case(index, member, severity, 1500.0, 20.0, 'steady', 3000)
    records = {}
    for length, (ends, rises) in rises_by_length.items():
        records[length] = (np.asarray(ends, float), np.asarray(rises, float).reshape(-1, 3))
    return {'case': case, 'detected': detected, 'records': records}


def test_report_counts_the_faults_above_the_largest_healthy_record():
    ends = np.arange(20.0, 46.0)
    healthy = _result(48, '', 0.0, False, {20.0: (ends, np.tile([0.5, 1.0, 0.2], (26, 1)))})
    quiet_miss = np.tile([0.0, 0.0, 0.0], (26, 1))
    quiet_miss[-1] = [0.9, 0.1, 0.0]  # under the healthy max 1.0
    loud_miss = np.tile([0.0, 0.0, 0.0], (26, 1))
    loud_miss[-1] = [0.1, 0.2, 1.5]  # over it, on another member's lines
    found = np.tile([0.0, 0.0, 0.0], (26, 1))
    found[-1] = [3.0, 0.0, 0.0]
    results = [
        healthy,
        _result(5, 'sun', 0.1, False, {20.0: (ends, quiet_miss)}),
        _result(6, 'sun', 0.2, False, {20.0: (ends, loud_miss)}),
        _result(7, 'sun', 0.3, True, {20.0: (ends, found)}),
        _result(1, 'sun', 0.05, False, {20.0: (ends, loud_miss)}),  # not scored as D
    ]
    lines = cl.coherent_lines(results)
    assert lines[-1] == (
        'coherent_lattice record_s 20 healthy_max_db 1.00 above_healthy_max 2 '
        'misses_above 1 of 3 faults, 2 misses'
    )
    rows = {line.split()[0]: line.split() for line in lines if line[:1].isdigit()}
    assert set(rows) == {'5', '6', '7'}
    assert rows['5'][-4:] == ['+0.90', '+0.90', 'no', 'sun']
    assert rows['6'][-4:] == ['+0.10', '+1.50', 'yes', 'ring']
    assert rows['7'][-1] == 'sun'


def test_by_member_each_member_against_its_own_healthy_max():
    # Each member is held to its own healthy maximum: a fault under the largest healthy
    # value of all members but over its member's own counts (case 5: sun 0.9 > 0.5).
    ends = np.arange(20.0, 46.0)
    healthy = _result(48, '', 0.0, False, {20.0: (ends, np.tile([0.5, 1.0, 0.2], (26, 1)))})
    quiet = np.zeros((26, 3))
    quiet[-1] = [0.9, 0.1, 0.0]
    under = np.zeros((26, 3))
    under[-1] = [0.4, 0.9, 0.1]  # every member under its own max
    lines = cl.coherent_lines(
        [
            healthy,
            _result(5, 'sun', 0.1, False, {20.0: (ends, quiet)}),
            _result(6, 'ring', 0.1, False, {20.0: (ends, under)}),
        ]
    )
    assert lines[-2] == (
        'coherent_lattice_by_member record_s 20 healthy_max_db 0.50/1.00/0.20 '
        '(sun/planet/ring) above_member_max 1 misses_above 1 of 2 faults, 2 misses'
    )
    assert lines[0].endswith(
        'max of each member sun 0.50 (case 48, 20 dB), planet 1.00 (case 48, 20 dB), '
        'ring 0.20 (case 48, 20 dB)'
    )
    rows = {line.split()[0]: line.split() for line in lines if line[:1].isdigit()}
    assert rows['5'][-1] == 'sun' and rows['6'][-1] == '-'


def test_report_of_nothing_is_refused():
    with pytest.raises(ValueError, match='no results'):
        cl.coherent_lines([])


def test_pre_onset_records_of_faulty_runs_count_as_healthy():
    ends = np.arange(4.0, 46.0)
    rises = np.zeros((ends.size, 3))
    rises[ends <= de.ONSET_S, 1] = 2.0  # before the onset: healthy, and the largest
    rises[ends > de.ONSET_S, 0] = 1.5
    lines = cl.coherent_lines([_result(5, 'sun', 0.1, False, {4.0: (ends, rises)})])
    assert 'max 2.00' in lines[0]
    assert lines[-1].endswith('above_healthy_max 0 misses_above 0 of 1 faults, 1 misses')
    assert math.isfinite(float(lines[-1].split()[4]))
