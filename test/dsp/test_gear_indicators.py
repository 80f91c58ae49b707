"""FM0, FM4, NA4, NB4 and the residual/difference signals against analytic values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.dsp.gear_indicators import (
    RunningVariance,
    difference_signal,
    fm0,
    fm4,
    gear_indicators,
    mesh_envelope,
    na4,
    nb4,
    regular_signal,
    residual_signal,
)
from planetary_monitor.dsp.tsa import SynchronousAverage, TSAError

Z, M = 18, 16
L = Z * M
THETA = np.arange(L) / L  # shaft revolutions


def avg(x):
    return SynchronousAverage('sun', np.asarray(x, dtype=float), Z, M, 10.0)


def test_fm0_of_a_pure_mesh_sinusoid_is_two():
    # PP = 2A, sum of mesh amplitudes = A (Stewart 1977)
    assert fm0(avg(3.0 * np.cos(2 * math.pi * Z * THETA))) == pytest.approx(2.0, rel=1e-12)


def test_fm0_of_two_mesh_harmonics_matches_the_closed_form():
    # cos x + 0.5 cos 2x: max 1.5 at x = 0, min -0.75 at cos x = -1/2 -> PP 2.25, sum 1.5
    # 24 points per tooth sample x = 2 pi / 3 exactly
    x = 2 * math.pi * Z * np.arange(Z * 24) / (Z * 24)
    a = np.cos(x) + 0.5 * np.cos(2 * x)
    assert fm0(SynchronousAverage('sun', a, Z, 24, 1.0)) == pytest.approx(2.25 / 1.5, rel=1e-12)


def test_residual_and_difference_remove_the_right_orders():
    x = 2 * math.pi * THETA
    mesh = np.cos(Z * x) + 0.4 * np.cos(2 * Z * x)
    sidebands = 0.2 * np.cos((Z + 1) * x) + 0.1 * np.cos((2 * Z - 1) * x)
    other = 0.3 * np.sin(5 * x)
    a = 2.0 + mesh + sidebands + other
    np.testing.assert_allclose(residual_signal(avg(a)), sidebands + other, atol=1e-12)
    np.testing.assert_allclose(difference_signal(avg(a)), other, atol=1e-12)
    np.testing.assert_allclose(regular_signal(avg(a)), mesh + sidebands, atol=1e-12)


def test_fm4_of_a_sinusoidal_difference_signal_is_one_and_a_half():
    x = 2 * math.pi * THETA
    a = np.cos(Z * x) + 0.3 * np.cos((Z + 1) * x) + 0.2 * np.sin(7 * x)
    assert fm4(avg(a)) == pytest.approx(1.5, rel=1e-9)


def test_fm4_of_gaussian_noise_is_about_three():
    rng = np.random.default_rng(0)
    values = [
        fm4(SynchronousAverage('x', rng.standard_normal(72 * 32), 72, 32, 1.0)) for _ in range(40)
    ]
    assert np.mean(values) == pytest.approx(3.0, abs=0.1)


def test_na4_of_a_single_spike_matches_the_closed_form():
    # one sample a, L - 1 zeros: m4 / m2^2 = (L^2 - 3L + 3) / (L - 1)
    r = np.zeros(L)
    r[17] = 2.5
    own = float(np.var(r))
    assert na4(r, own) == pytest.approx((L * L - 3 * L + 3) / (L - 1), rel=1e-12)


def test_na4_is_normalised_by_the_running_mean_variance():
    r = np.sin(2 * math.pi * 3 * THETA)  # variance 1/2, kurtosis 1.5
    run = RunningVariance()
    assert run.update(0.5) == 0.5
    assert na4(r, run.mean) == pytest.approx(1.5)
    run.update(1.5)  # mean variance now 1 -> NA4 = m4 = 1.5 * 0.25
    assert na4(r, run.mean) == pytest.approx(1.5 * 0.25)
    run.freeze()  # NA4*: the healthy denominator stays
    run.update(100.0)
    assert run.mean == 1.0 and run.count == 2


def test_nb4_of_an_amplitude_modulated_mesh_is_the_kurtosis_of_a_sinusoid():
    # a = (1 + m cos x) cos(Z x): the mesh-band envelope is 1 + m cos x (kurtosis 1.5)
    x = 2 * math.pi * THETA
    a = (1 + 0.5 * np.cos(x)) * np.cos(Z * x)
    e = mesh_envelope(avg(a))
    np.testing.assert_allclose(e, 1 + 0.5 * np.cos(x), atol=1e-12)
    assert nb4(e, float(np.var(e))) == pytest.approx(1.5, rel=1e-9)


def test_gear_indicators_flag_a_local_defect():
    x = 2 * math.pi * THETA
    healthy = np.cos(Z * x)
    damaged = healthy.copy()
    damaged[5 * M : 5 * M + 4] += 1.5  # a short pulse on tooth 5
    rv, ev = RunningVariance(), RunningVariance()
    g0 = gear_indicators(avg(healthy + 1e-3 * np.sin(3 * x)), rv, ev)
    rv.freeze()
    ev.freeze()
    g1 = gear_indicators(avg(damaged), rv, ev)
    assert g0.fm4 == pytest.approx(1.5, rel=1e-6)
    assert g1.fm4 > 10 and g1.na4 > 100 * g0.na4 and g1.fm0 > g0.fm0
    assert set(g1.as_dict()) >= {'sun_fm0', 'sun_fm4', 'sun_na4', 'sun_nb4'}


def test_a_plain_array_needs_its_tooth_count():
    with pytest.raises(TSAError, match='tooth count'):
        fm4(np.zeros(L))
