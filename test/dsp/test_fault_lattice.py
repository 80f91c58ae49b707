"""Fault lattices of a planetary stage and the synchronous line power on them, against
analytic signals built in the mesh-phase domain (dsp.tsa.fault_lattice, lattice_powers)."""

from __future__ import annotations

import numpy as np
import pytest

from planetary_monitor.dsp.tsa import (
    RING_REST,
    SUN_COMB,
    TSAError,
    angular_resample,
    fault_lattice,
    lattice_powers,
    planetary_averages,
)

FS = 10_240.0
MESH_HZ = 480.0  # 2000 rpm on Z_s = 18, Z_r = 72
LATTICE = fault_lattice(18, 27, 72, 3)


def test_dong2021_lattices_are_nested_24_72_216():
    # ring N / Z_r = 1/24, sun gcd(N / Z_s, 1 / Z_r) = 1/72, planet gcd(1/27, 1/72) = 1/216
    assert LATTICE.period == 216
    assert dict(LATTICE.step) == {'ring': 9, 'sun': 3, 'planet': 1}
    own = LATTICE.own_bins(np.arange(1, 217))
    assert own['ring'].sum() == 24 and own['sun'].sum() == 48 and own['planet'].sum() == 144
    assert not np.any(own['ring'] & own['sun']) and not np.any(own['sun'] & own['planet'])


def test_a_set_whose_sun_lattice_is_not_the_carrier_lattice():
    # Z_s = 21, Z_p = 18, Z_r = 57, N = 3: sun gcd(1/7, 1/57) = 1/399, planet 1/342,
    # ring 1/19; P = lcm(399, 342, 19) = 2394
    lat = fault_lattice(21, 18, 57, 3)
    assert lat.period == 2394
    assert dict(lat.step) == {'sun': 6, 'planet': 7, 'ring': 126}


def test_the_sun_comb_splits_the_ring_lattice():
    # the sun's unmodulated comb N / Z_s = 1/6 (36/216) lies on the ring's 1/24 (9/216)
    assert dict(LATTICE.comb) == {'sun': 36, 'planet': 8, 'ring': 9}
    j = np.arange(1, 433)
    split = LATTICE.comb_bins(j)
    assert set(split) == {SUN_COMB, RING_REST} == {'sun_comb', 'ring_rest'}  # fixed names
    assert list(j[split['sun_comb']]) == [36, 72, 108, 144, 180, 252, 288, 324, 360, 396]
    assert not np.any(split['sun_comb'] & split['ring_rest'])
    ring = LATTICE.own_bins(j)['ring'] & (j % 216 != 0)
    assert np.array_equal(split['sun_comb'] | split['ring_rest'], ring)  # mesh orders in neither


def test_no_split_where_no_comb_lies_on_the_coarsest_lattice():
    # Z_s = 21, Z_r = 57: the sun comb 1/7 is not on the ring lattice 1/19
    assert fault_lattice(21, 18, 57, 3).comb_bins(np.arange(1, 5000)) == {}


def test_no_split_where_the_planet_comb_lies_on_the_ring_lattice_too():
    # Z_s = 40, Z_p = 20, Z_r = 80, N = 2: the sun comb 2/40 and the planet comb 1/20 are
    # the same lines of the ring lattice 1/40; which member's comb rose cannot be told
    lat = fault_lattice(40, 20, 80, 2)
    assert lat.comb['sun'] == lat.comb['planet'] == 2 * lat.step['ring']
    assert lat.comb_bins(np.arange(1, 5000)) == {}


def _unmodulated_sun_fault(seconds=4.0, depth=0.5, noise=0.005, seed=1):
    """Mesh tone (planet-pass AM) and a sun fault every 6 mesh cycles that every planet's
    path passes at the same gain (no modulation by the carrier angle)."""
    t = np.arange(0, seconds, 1 / FS)
    phi = MESH_HZ * t
    x = (1 + 0.3 * np.cos(3 * 2 * np.pi * phi / 72)) * np.sin(2 * np.pi * phi)
    d = (phi / 6 + 0.5) % 1.0 - 0.5
    x = x * (1 - depth * np.where(np.abs(d) < 0.05, np.cos(np.pi * d / 0.1) ** 2, 0.0))
    return x + noise * np.random.default_rng(seed).standard_normal(t.size), phi


def test_an_unmodulated_sun_fault_raises_its_comb_and_not_the_rest_of_the_ring_lattice():
    # noise 0.1: the comb lines some 10-20 x the noise, under the cap
    x0, phi0 = _signal('', seed=2, noise=0.1)
    x1, phi1 = _unmodulated_sun_fault(seed=3, noise=0.1)
    healthy = lattice_powers(x0, FS, phi0, LATTICE)
    faulty = lattice_powers(x1, FS, phi1, LATTICE)
    comb = faulty['sun_comb'] - healthy['sun_comb']  # added power per line [x noise]
    rest = faulty['ring_rest'] - healthy['ring_rest']  # the fault x planet-pass AM terms
    assert comb > 10.0 and rest < comb / 4, (comb, rest)
    assert abs(10 * np.log10(faulty['sun'] / healthy['sun'])) < 1.0  # no path sidebands


def test_a_ring_fault_raises_the_comb_and_the_rest_alike():
    x0, phi0 = _signal('', seed=2, noise=0.1)
    x1, phi1 = _signal('ring', seed=3, noise=0.1)
    healthy = lattice_powers(x0, FS, phi0, LATTICE)
    faulty = lattice_powers(x1, FS, phi1, LATTICE)
    comb = faulty['sun_comb'] - healthy['sun_comb']
    rest = faulty['ring_rest'] - healthy['ring_rest']
    assert comb > 5.0 and rest > comb / 2, (comb, rest)
    # orders 0.25-6 (j = 54..1296): multiples of 36, of 9 but not 36, neither of 216
    assert faulty['sun_comb_lines'] == 29 and faulty['ring_rest_lines'] == 104


def test_a_bad_stage_is_one_clear_error():
    with pytest.raises(TSAError, match='>= 1'):
        fault_lattice(18, 27, 72, 0)


def _signal(member, seconds=4.0, depth=0.5, noise=0.005, seed=1):
    """Mesh tone (planet-pass AM) plus a fault's pulse train seen through the planet path:
    ring every 24 cycles at constant gain, sun every 6 cycles on planet k mod 3, planet
    every 27 cycles on one planet; the path gain of a planet at carrier angle a is
    ((1 + cos a) / 2)^2, the carrier turning once per 72 cycles."""
    t = np.arange(0, seconds, 1 / FS)
    phi = MESH_HZ * t  # mesh phase [cycles]
    carrier = 2 * np.pi * phi / 72
    am = 1 + 0.3 * np.cos(3 * carrier)
    x = am * np.sin(2 * np.pi * phi)
    if member:
        period = {'ring': 24, 'sun': 6, 'planet': 27}[member]
        d = (phi / period + 0.5) % 1.0 - 0.5
        pulse = np.where(np.abs(d) < 0.05, np.cos(np.pi * d / 0.1) ** 2, 0.0)
        angle = carrier.copy()
        if member == 'sun':
            angle += 2 * np.pi * (np.floor(phi / 6 + 0.5) % 3) / 3
        gain = np.ones_like(t) if member == 'ring' else (0.5 * (1 + np.cos(angle))) ** 2
        x = x * (1 - depth * pulse * gain)
    x = x + noise * np.random.default_rng(seed).standard_normal(t.size)
    return x, phi


@pytest.mark.parametrize('member', ['ring', 'sun', 'planet'])
def test_a_fault_raises_its_own_lines_and_no_finer_ones(member):
    x0, phi0 = _signal('', seed=2)
    x1, phi1 = _signal(member, seed=3)
    healthy = lattice_powers(x0, FS, phi0, LATTICE)
    faulty = lattice_powers(x1, FS, phi1, LATTICE)
    rise = {m: 10 * np.log10(faulty[m] / healthy[m]) for m in ('planet', 'sun', 'ring')}
    finer = {'ring': ('planet', 'sun'), 'sun': ('planet',), 'planet': ()}[member]
    for m in finer:
        assert abs(rise[m]) < 1.0, (member, rise)
    assert rise[member] > 3.0, (member, rise)
    assert healthy['periods'] == faulty['periods'] == 8.0  # 4 s x 480 Hz / 216 = 8.9


def test_noise_alone_gives_the_same_value_on_every_lattice():
    # p_j = X_j / mean of 2 (M - 1) neighbours: for white noise the same distribution on
    # every line, so the (winsorised) means agree within their scatter (~0.3 dB here)
    x = np.random.default_rng(4).standard_normal(int(4 * FS))
    phi = MESH_HZ * np.arange(x.size) / FS
    out = lattice_powers(x, FS, phi, LATTICE)
    values = [out[m] for m in ('planet', 'sun', 'ring')]
    assert max(values) / min(values) < 10 ** (1.0 / 10)
    assert out['planet_lines'] > out['sun_lines'] > out['ring_lines'] > 0


def test_the_input_shaft_harmonics_are_left_out():
    x, phi = _signal('')
    full = lattice_powers(x, FS, phi, LATTICE)
    cut = lattice_powers(x, FS, phi, LATTICE, exclude_orders=(5 / 72,))
    # the shaft's harmonics h 15/216 lie on the sun lattice (15 = 3 x 5) and the ring's
    # (every ninth, h = 3k): their lines are no longer counted
    assert cut['sun_lines'] < full['sun_lines']
    assert cut['ring_lines'] < full['ring_lines']
    assert cut['planet_lines'] == full['planet_lines']


def test_too_short_a_record_is_one_clear_error():
    x, phi = _signal('', seconds=0.5)  # 240 mesh cycles: one period of 216
    with pytest.raises(TSAError, match='fewer than 2 periods'):
        lattice_powers(x, FS, phi, LATTICE)


def test_a_resampling_passed_in_gives_the_same_powers_and_averages():
    # the window resamples once for the shaft averages and the lattices (resampled=)
    x, phi = _signal('ring', seed=4, noise=0.1)
    shared = angular_resample(x, FS, phi, 16)
    assert lattice_powers(x, FS, phi, LATTICE, resampled=shared) == lattice_powers(
        x, FS, phi, LATTICE
    )
    kw = dict(sun_teeth=18, planet_teeth=27, ring_teeth=72, planet_angles_rad=(0.0, 2.09, 4.19))
    own = planetary_averages(x, FS, phi, **kw)
    given = planetary_averages(x, FS, phi, resampled=shared, **kw)
    assert own.keys() == given.keys()
    for name, avg in own.items():
        np.testing.assert_array_equal(given[name].average, avg.average)
        assert given[name].noise_m2 == avg.noise_m2
