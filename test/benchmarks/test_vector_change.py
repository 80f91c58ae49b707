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


# ---------------------------------------------------------------------------- the scan
def _unit_draws(lines: np.ndarray, n: int, seed: int) -> list:
    """``n`` pairs of records whose whitened difference is unit circular complex Gaussian
    on every line (``A(R) = 0``, ``v(R) = v(T) = 1/2``)."""
    rng = np.random.default_rng(seed)
    v = np.full(lines.size, 0.5)
    zero = (np.zeros(lines.size, complex), v)
    a = rng.standard_normal((n, lines.size)) + 1j * rng.standard_normal((n, lines.size))
    a /= math.sqrt(2)
    return [(zero, (row, v)) for row in a]


def _ring_lines():
    return vc.member_lines(PERIOD, PERIOD * vc.SAMPLES_PER_TOOTH // 2 + 1, mesh_per_rev=14.4)


def test_the_scan_window_law_has_the_derived_mean_and_variance():
    # sum_i lambda_i = N_w and sum_i lambda_i^2 = N_w + 2 sum_k (N_w - k) |R(k)|^2
    lines = _ring_lines()
    r = np.abs(vc.scan_lags(lines)) ** 2
    for window in (1, 16, 32, 64):
        null = vc.scan_null(lines, window)
        k = np.arange(1, window)
        assert null.mean == pytest.approx(window, rel=1e-9)
        assert null.sd**2 == pytest.approx(window + 2 * np.sum((window - k) * r[k]), rel=1e-9)


def test_the_scan_window_tail_matches_the_exact_gamma_far_out():
    # five equal eigenvalues: E / 2 is Gamma(5), whose tail is exact
    from scipy import special

    null = vc.ScanNull(np.full(5, 2.0), 1.0, 1.0)
    for e in (15.0, 30.0, 60.0, 120.0, 400.0):
        exact = math.log(special.gammaincc(5, e / 2)) if e < 400 else None
        if exact is None:  # past the underflow: the log of the leading asymptotic term
            exact = 4 * math.log(e / 2) - e / 2 - math.log(24) + math.log1p(4 / (e / 2))
        assert null.log_window_tail(e) == pytest.approx(exact, abs=0.03 * abs(exact) + 0.02)


def test_with_no_change_the_scan_upper_tail_is_standard_normal():
    # 400 draws of unit noise on the ring lines (another seed than the calibration's):
    # binomial counts over the normal 5 %, 1 % and 0.1 % points, within 3.2 sigma
    lines = _ring_lines()
    s = np.array([vc.change_scan(r, t, lines, 2) for r, t in _unit_draws(lines, 400, 3)])
    assert 8 <= np.sum(s > 1.645) <= 34  # mean 20, sd 4.4
    assert 0 <= np.sum(s > 2.326) <= 11  # mean 4, sd 2.0
    assert np.sum(s > 3.090) <= 3  # mean 0.4
    assert np.median(s) < 0.5  # the body lies at or under the normal's (see change_scan)


def _burst(phase, period, at, amplitude, width=0.6, order=3.0):
    """A tooth-like transient once per ``period`` mesh cycles, ``at`` cycles into it: a
    Gaussian-windowed tone of ``order`` (sd ``width`` / sqrt(2) mesh cycles)."""
    u = phase % period
    return amplitude * np.exp(-(((u - at) / width) ** 2)) * np.cos(2 * np.pi * order * u)


def _scan_pair(x, phase, period, window_cycles=2, reference=(1.0, 7.0), record=(8.0, 20.0)):
    spectra, start, end = vc.period_spectra(x, FS, phase, period)

    def avg(span):
        return vc.record_average(spectra[(start >= span[0]) & (end <= span[1])])

    lines = vc.member_lines(period, spectra.shape[1], mesh_per_rev=14.4)
    ref, rec = avg(reference), avg(record)
    return (
        vc.change_z(ref, rec, lines),
        vc.change_scan(ref, rec, lines, window_cycles),
        (
            ref,
            rec,
            lines,
        ),
    )


def _noise(seed, seconds=20.0):
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS)) / FS
    return t, MESH_HZ * t, rng.standard_normal(t.size)


def test_a_localised_transient_raises_the_scan_more_than_the_energy():
    # the sun lattice's period (72 cycles): one burst of about 1.2 mesh cycles per period
    # from 7.5 s (Z 4-8 on the energy over these seeds) raises the scan more; a change spread
    # over the period's lines with random phases, as strong on the energy, raises it less
    period = 72
    rng = np.random.default_rng(99)
    phases = rng.uniform(0, 2 * np.pi, 6 * period)
    for seed in range(3):
        t, phase, x = _noise(seed)
        after = t >= 7.5
        z_burst, s_burst, _ = _scan_pair(
            x + after * _burst(phase, period, 30.0, 1.0), phase, period
        )
        spread = sum(
            np.cos(2 * np.pi * j * phase / period + phases[j]) for j in range(18, 6 * period)
        )
        spread *= 0.0057
        z_spread, s_spread, _ = _scan_pair(x + after * spread, phase, period)
        assert s_burst > z_burst + 3.0
        assert z_spread > 4.0 and s_spread < z_spread - 2.0


def test_a_healthy_localised_signature_cancels_in_the_scan():
    # a burst 15 dB over the noise per sample at every period, before and after: no change
    for seed in range(3):
        t, phase, x = _noise(seed)
        _, s, (ref, rec, lines) = _scan_pair(x + _burst(phase, PERIOD, 4.0, 8.0), phase, PERIOD)
        assert s < 3.5
        zero = (np.zeros_like(ref[0]), ref[1])
        assert vc.change_scan(zero, rec, lines) > 20.0  # without the reference it stands out


def test_the_scan_refuses_bad_input_by_name():
    lines = _ring_lines()
    (ref, rec) = _unit_draws(lines, 1, 0)[0]
    with pytest.raises(ValueError, match='window_cycles'):
        vc.change_scan(ref, rec, lines, 0)
    with pytest.raises(ValueError, match='window_cycles'):
        vc.change_scan(ref, rec, lines, 1.5)
    with pytest.raises(ValueError, match='boolean mask'):
        vc.change_scan(ref, rec, np.flatnonzero(lines))
    with pytest.raises(ValueError, match='no line'):
        vc.change_scan(ref, rec, np.zeros(lines.size, bool))
    with pytest.raises(ValueError, match='window 384'):
        vc.scan_null(lines, PERIOD * vc.SAMPLES_PER_TOOTH)
    with pytest.raises(ValueError, match='statistic'):
        vc.vector_case(de.Case(5, 'sun', 0.1, 980.0, 10.0, 'steady', 1000), statistic='peak')
    with pytest.raises(SystemExit):
        vc.main(['--statistic', 'scan', '--scan-cycles', '0'])


def test_report_of_the_scan_names_it_and_its_window():
    results = [
        _result(48, '', 0.0, False, [0.5, 2.5, -1.0]),
        _result(7, 'sun', 0.3, True, [40.0, 9.0, 9.0]),
    ]
    lines = vc.vector_lines(results, scan_cycles=2)
    assert lines[1] == 'healthy runs (1), largest S +2.5'
    assert lines[-1] == (
        'vector_change_scan cycles 2 healthy_max 2.5 reached 1 misses_reached 0 over_z5 1 '
        'misses_over_z5 0 of 1 faults, 0 misses'
    )
