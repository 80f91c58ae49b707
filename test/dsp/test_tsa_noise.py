"""The white noise left in a synchronous average (dsp.tsa.white_noise_variance,
SynchronousAverage.inverse_count / noise_m2) and the fourth moment without it
(dsp.gear_indicators.noise_corrected_m4), against signals of known variance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.dsp.gear_indicators import noise_corrected_m4
from planetary_monitor.dsp.tsa import (
    planetary_averages,
    synchronous_average,
    white_noise_variance,
)


def test_white_noise_variance_of_white_noise_and_of_lines_in_it():
    rng = np.random.default_rng(1)
    n = 2**16
    noise = 0.3 * rng.standard_normal(n)
    assert white_noise_variance(noise) == pytest.approx(0.09, rel=0.05)
    # 40 strong lines (each 30 dB over the whole noise) take few bins: the median ignores them
    t = np.arange(n)
    lines = sum(10.0 * np.sin(2 * np.pi * (100 + 37 * k) * t / n) for k in range(40))
    assert white_noise_variance(noise + lines) == pytest.approx(0.09, rel=0.05)
    assert math.isnan(white_noise_variance(np.ones(4)))


def test_plain_tsa_keeps_one_over_m_of_the_noise():
    rng = np.random.default_rng(2)
    y = rng.standard_normal(40 * 18 * 16)  # 40 revolutions of 18 cycles, 16 points each
    avg = synchronous_average(y, 18, 16)
    assert avg.n_averages == 40 and avg.inverse_count == pytest.approx(1 / 40)
    assert np.mean(avg.average**2) == pytest.approx(1 / 40, rel=0.15)


def test_the_averages_of_a_stage_carry_the_noise_they_kept():
    rng = np.random.default_rng(3)
    fs, mesh_hz, seconds, sigma = 10_240.0, 480.0, 4.0, 0.2
    t = np.arange(int(seconds * fs)) / fs
    phase = mesh_hz * t
    x = np.sin(2 * np.pi * phase) + sigma * rng.standard_normal(t.size)
    stage = dict(
        sun_teeth=18, planet_teeth=27, ring_teeth=72, planet_angles_rad=[0, 2.0944, 4.18879]
    )
    avgs = planetary_averages(x, fs, phase, **stage)
    pure = planetary_averages(np.sin(2 * np.pi * phase), fs, phase, **stage)
    for name, avg in avgs.items():
        # what the noise left: the average of the noisy record minus the noise-free one
        left = float(np.mean((avg.average - pure[name].average) ** 2))
        assert avg.noise_m2 == pytest.approx(left, rel=0.35), name
        assert 0 < avg.inverse_count < 1


def test_noise_corrected_m4_of_a_sinusoid_in_gaussian_noise():
    rng = np.random.default_rng(4)
    a, sigma = 1.0, 0.5
    t = np.arange(2**18)
    s = a * np.sin(2 * np.pi * t / 64.0)
    x = s + sigma * rng.standard_normal(t.size)
    m2, m4 = float(np.mean(x**2)), float(np.mean(x**4))
    assert m4 == pytest.approx(3 * a**4 / 8 + 6 * (a**2 / 2) * sigma**2 + 3 * sigma**4, rel=0.02)
    assert noise_corrected_m4(m2, m4, sigma**2) == pytest.approx(3 * a**4 / 8, rel=0.03)
    # no noise estimate: no correction
    assert noise_corrected_m4(m2, m4, math.nan) == m4 and noise_corrected_m4(m2, m4, 0.0) == m4
