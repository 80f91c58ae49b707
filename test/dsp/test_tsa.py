"""TSA by angular resampling and planet separation, against analytic signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.dsp.tsa import (
    TSAError,
    angular_resample,
    mesh_phase_from_signal,
    mesh_phase_from_speed,
    planet_averages,
    planet_pass_phase,
    planetary_averages,
    synchronous_average,
)

FS = 10_240.0


def test_mesh_phase_from_speed_integrates_a_ramp_exactly():
    # f(t) = 10 + 5 t Hz -> phi(t) = k (10 t + 2.5 t^2); trapezoid is exact for a linear f
    t = np.arange(0, 2.0, 1 / FS)
    phi = mesh_phase_from_speed(t, np.array([0.0, 2.0]), np.array([10.0, 20.0]), 14.4)
    np.testing.assert_allclose(phi, 14.4 * (10 * t + 2.5 * t**2), rtol=0, atol=1e-9)


def test_mesh_phase_from_speed_rejects_a_stopped_shaft():
    t = np.arange(0, 1.0, 1 / FS)
    with pytest.raises(TSAError, match='> 0'):
        mesh_phase_from_speed(t, np.array([0.0]), np.array([0.0]), 14.4)


def test_angular_resampling_turns_a_chirp_into_a_pure_order():
    # x = cos(2 pi phi(t)) with phi from a speed ramp: in the angle domain a cosine of
    # exactly one cycle per samples_per_cycle points
    t = np.arange(0, 3.0, 1 / FS)
    phi = 200.0 * t + 40.0 * t**2  # 200 -> 440 Hz
    x = np.cos(2 * math.pi * phi)
    y, c0 = angular_resample(x, FS, phi, 16)
    expected = np.cos(2 * math.pi * (c0 + np.arange(y.size) / 16))
    inner = slice(64, -64)  # filter edge effects
    assert np.max(np.abs(y[inner] - expected[inner])) < 2e-3


@pytest.mark.parametrize('at', [0, -1])
def test_angular_resampling_never_extrapolates_at_the_record_ends(at):
    # A phase that starts and ends on whole cycles: the grid points at the first and last
    # samples would need a sample beyond the record. An impulse there must not come out
    # amplified (a cubic extrapolation 2 x0 - 3 x1 + 3 x2 - x3 gives 2); Catmull-Rom weights
    # between neighbours sum in magnitude to at most 1.25 (at u = 1/2: -1/16, 9/16, 9/16,
    # -1/16). 0.25 cycles per sample with 8 points per cycle needs no anti-alias filter.
    phi = 0.25 * np.arange(401)  # 0 .. 100 cycles
    x = np.zeros(phi.size)
    x[at] = 1.0
    y, c0 = angular_resample(x, FS, phi, 8)
    assert np.max(np.abs(y)) <= 1.25
    assert c0 >= phi[1] and c0 + y.size / 8 <= phi[-2] + 1e-12


@pytest.mark.parametrize('step', [0.5, 0.7, 1e6])
def test_angular_resampling_refuses_a_cycle_rate_above_nyquist(step):
    # A mesh at or above fs / 2 (0.5 cycles per sample or more) is aliased in the record;
    # resampling it would only interpolate the alias, on a grid of samples_per_cycle * step
    # points per sample (a property test's 1e9 rad/s header once asked for tens of GB).
    phi = step * np.arange(200, dtype=float)
    with pytest.raises(TSAError, match='Nyquist'):
        angular_resample(np.zeros(phi.size), FS, phi, 16)


def test_angular_resampling_takes_a_cycle_rate_just_under_nyquist():
    phi = 0.499 * np.arange(200, dtype=float)
    y, _ = angular_resample(np.cos(2 * math.pi * phi), FS, phi, 4)
    assert y.size == 4 * (math.floor(phi[-2]) - math.ceil(phi[1]))


def test_tsa_keeps_the_synchronous_part_and_divides_noise_variance_by_m():
    rng = np.random.default_rng(1)
    teeth, m, revs = 18, 16, 400
    theta = np.arange(teeth * m * revs) / m  # in mesh cycles
    periodic = np.cos(2 * math.pi * theta) + 0.3 * np.sin(2 * math.pi * theta / teeth)
    sigma = 0.5
    y = periodic + sigma * rng.standard_normal(theta.size)
    avg = synchronous_average(y, teeth, m)
    assert avg.n_averages == revs
    err = avg.average - periodic[: teeth * m]
    # residual noise variance sigma^2 / M (chi-square spread: within 20 %)
    assert np.var(err) == pytest.approx(sigma**2 / revs, rel=0.2)


def test_tsa_aligns_revolutions_on_cycle_zero():
    teeth, m = 5, 8
    theta = np.arange(teeth * m * 10) / m
    y = np.where((theta % teeth) < 1, 1.0, 0.0)  # cycle 0 of every revolution is 1
    # the record starts at cycle 3: the average must still put the pulse in slot 0
    avg = synchronous_average(y[3 * m :], teeth, m, first_cycle=3)
    assert np.all(avg.average[:m] == 1.0) and np.all(avg.average[m:] == 0.0)


def test_mesh_phase_from_signal_tracks_a_frequency_modulated_line():
    t = np.arange(0, 4.0, 1 / FS)
    true = 360.0 * t + 3.6 * np.sin(2 * math.pi * 0.5 * t) / (2 * math.pi * 0.5)  # +-1 %
    x = np.cos(2 * math.pi * true) + 0.05 * np.random.default_rng(2).standard_normal(t.size)
    phi = mesh_phase_from_signal(x, FS, 360.0, 20.0)
    err = (phi - (true - true[0]))[2000:-2000]
    assert np.max(np.abs(err - np.mean(err))) < 0.02  # cycles


def _planetary_record(faulty_planet: int, revs: int = 60):
    """Mesh-phase samples of a 3-planet set: a mesh sine whose amplitude follows each
    planet's pass, plus a pulse on tooth 4 of one planet (only while it meshes)."""
    zp, zr, m = 27, 72, 16
    psi = [0.0, 2 * math.pi / 3, 4 * math.pi / 3]
    cycles = zr * revs
    k = np.repeat(np.arange(cycles), m)
    frac = np.tile(np.arange(m) / m, cycles)
    theta_c = (k + frac) / zr
    y = np.zeros(k.size)
    for i, p in enumerate(psi):
        d = (theta_c + p / (2 * math.pi) - 0.1 + 0.5) % 1.0 - 0.5  # planet 1 passes at 0.1
        gain = np.cos(math.pi * d) ** 8
        tooth = k % zp
        pulse = (tooth == 4) & (np.abs(frac - 0.5) < 0.1) if i == faulty_planet else 0.0
        y += gain * (np.cos(2 * math.pi * (k + frac)) + 2.0 * pulse)
    return y, dict(planet_teeth=zp, ring_teeth=zr, planet_angles_rad=psi, samples_per_tooth=m)


def test_planet_pass_phase_is_found_from_the_mesh_energy():
    y, kw = _planetary_record(faulty_planet=-1)
    phase = planet_pass_phase(y, kw['ring_teeth'], 3, kw['samples_per_tooth'])
    # planets 1..3 pass at 0.1, 0.1 + 1/3, ... -> modulo 1/3 the pass phase is 0.1
    assert phase == pytest.approx(0.1, abs=0.01)


@pytest.mark.parametrize('faulty', [0, 1, 2])
def test_planet_separation_puts_a_tooth_pulse_on_its_planet_only(faulty):
    y, kw = _planetary_record(faulty)
    avgs = planet_averages(y, pass_phase_rev=0.1, **kw)
    m = kw['samples_per_tooth']
    # the pulse energy (tooth slot 4, mesh part removed) per planet
    energy = []
    for a in avgs:
        seg = a.average.reshape(kw['planet_teeth'], m)
        base = np.median(seg, axis=0)
        energy.append(float(np.sum((seg[4] - base) ** 2)))
    assert int(np.argmax(energy)) == faulty
    others = [e for i, e in enumerate(energy) if i != faulty]
    assert energy[faulty] > 10 * max(others)


def _three_planet_averages(x, phi):
    """planetary_averages of a 18/27/72 set with three equally spaced planets."""
    return planetary_averages(
        x,
        FS,
        phi,
        sun_teeth=18,
        planet_teeth=27,
        ring_teeth=72,
        planet_angles_rad=[0, 2 * math.pi / 3, 4 * math.pi / 3],
        samples_per_tooth=16,
    )


def test_planetary_averages_have_the_expected_periods():
    t = np.arange(0, 4.0, 1 / FS)
    phi = 360.0 * t
    x = np.cos(2 * math.pi * phi)
    avgs = _three_planet_averages(x, phi)
    assert set(avgs) == {'sun', 'planet1', 'planet2', 'planet3', 'ring'}
    assert avgs['sun'].n_points == 18 * 16 and avgs['ring'].n_points == 24 * 16
    assert avgs['planet2'].n_points == 27 * 16
    # 4 s at 360 Hz: whole cycles 1 .. 1438 between the second and the last-but-one sample;
    # revolutions aligned on cycle 0: sun from cycle 18, (1439 - 18) // 18 = 78, planet
    # passes (24 cycles) from cycle 24, (1439 - 24) // 24 = 58; then whole lcm(18, 72) = 72
    # cycle periods: 76 sun revolutions (multiples of 4), 57 planet passes (of 3)
    assert avgs['sun'].n_averages == 76 and avgs['ring'].n_averages == 57


def test_the_planet_pass_does_not_leak_into_the_sun_average():
    # The mesh tone modulated at the planet pass (N / Z_r = 1/24 per mesh cycle): in the sun
    # average (18 cycles) the modulation is 0.75 cycles per revolution and cancels only over
    # whole multiples of 4 revolutions; otherwise 1/M of it stays, depending on M.
    phi = np.arange(0, 4.0, 1 / FS) * 360.0
    x = np.cos(2 * math.pi * phi) * (1 + 0.5 * np.cos(2 * math.pi * phi / 24))
    avgs = _three_planet_averages(x, phi)
    sun = avgs['sun'].average
    pure = np.cos(2 * math.pi * np.arange(sun.size) / 16)
    assert np.max(np.abs(sun - pure)) < 2e-3  # the resampling's own error
    y, c0 = angular_resample(x, FS, phi, 16)
    leaky = synchronous_average(y, 18, 16, first_cycle=c0)  # 78 revolutions
    assert np.max(np.abs(leaky.average - pure)) > 0.5 / 78 * 0.5


def test_too_short_a_record_is_one_clear_error():
    y = np.zeros(16 * 10)
    with pytest.raises(TSAError, match='less than one revolution'):
        synchronous_average(y, 18, 16, shaft='sun')
