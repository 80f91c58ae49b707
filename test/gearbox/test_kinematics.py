"""Kinematics: Table 3 of the paper from Eqs. 9-11, fault and sideband frequencies."""

from __future__ import annotations

import pytest

from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.kinematics import kinematics, rpm_from_mesh_hz, sideband_lines


@pytest.fixture(scope='module')
def gs():
    return load_gearset('dong2021')


# Table 3 (labels f_s and f_c swapped and values rounded in the paper, model-notes item 1).
@pytest.mark.parametrize(
    'rpm, f_s, f_c, f_m',
    [
        (1500, 25.0, 5.0, 360.0),
        (2000, 100 / 3, 20 / 3, 480.0),
        (2500, 125 / 3, 25 / 3, 600.0),
    ],
)
def test_table3_from_equations(gs, rpm, f_s, f_c, f_m):
    k = kinematics(gs, rpm)
    assert k.sun_hz == pytest.approx(f_s, rel=1e-12)
    assert k.carrier_hz == pytest.approx(f_c, rel=1e-12)
    assert k.mesh_hz == pytest.approx(f_m, rel=1e-12)
    assert k.mesh_hz == pytest.approx(0.24 * rpm, rel=1e-12)
    # Eq. 9 both ways: f_m = Z_r f_c = (f_s - f_c) Z_s
    assert k.mesh_hz == pytest.approx((k.sun_hz - k.carrier_hz) * 18, rel=1e-12)


def test_fault_and_planet_frequencies(gs):
    k = kinematics(gs, 1500)
    assert k.fault_hz['sun'] == pytest.approx(3 * 360 / 18)
    assert k.fault_hz['planet'] == pytest.approx(360 / 27)
    assert k.fault_hz['ring'] == pytest.approx(3 * 360 / 72) == pytest.approx(3 * k.carrier_hz)
    assert k.planet_pass_hz == pytest.approx(15.0)
    assert k.planet_spin_hz == pytest.approx(360 / 27)
    assert k.planet_absolute_hz == pytest.approx(5.0 - 360 / 27)
    assert k.gear_ratio == pytest.approx(5.0)
    assert k.fractional_mesh_hz == pytest.approx([90, 180, 270, 360])


def test_sidebands(gs):
    k = kinematics(gs, 1500)
    lines = k.sidebands(n_harmonics=2, n_sidebands=2)
    freqs = sorted(line['frequency_hz'] for line in lines)
    assert freqs == pytest.approx([350, 355, 360, 365, 370, 710, 715, 720, 725, 730])
    assert {(ln['harmonic'], ln['order']) for ln in lines if ln['frequency_hz'] == 365} == {(1, 1)}
    assert all(ln['frequency_hz'] > 0 for ln in sideband_lines(10, 6, 1, 3))
    with pytest.raises(ValueError):
        sideband_lines(10, 1, 0, 1)


def test_inverse_and_bad_speed(gs):
    assert rpm_from_mesh_hz(gs, 480.0) == pytest.approx(2000.0)
    for bad in (-1, float('nan'), float('inf')):
        with pytest.raises(ValueError, match='speed_rpm'):
            kinematics(gs, bad)


def test_other_tooth_numbers():
    gs = load_gearset('lin_parker_1999')  # Z 30/30/90, N 3
    k = kinematics(gs, 600)
    assert k.carrier_hz == pytest.approx(10 * 30 / 120)
    assert k.mesh_hz == pytest.approx(90 * k.carrier_hz)


def test_parallel_stage_kinematics():
    gs = load_gearset('spectraquest_gfd')
    k = kinematics(gs, 1800)
    assert k.input_hz == 30.0 and k.pinion_hz == 30.0
    assert k.gear_hz == pytest.approx(12.0) and k.mesh_hz == pytest.approx(960.0)
    assert k.fault_hz == pytest.approx({'pinion': 30.0, 'gear': 12.0})
    g = load_gearset('spectraquest_gfd', ['geometry.input=gear'])
    k2 = kinematics(g, 720)  # gear shaft at 12 Hz -> pinion at 30 Hz
    assert k2.pinion_hz == pytest.approx(30.0) and k2.mesh_hz == pytest.approx(960.0)
    assert rpm_from_mesh_hz(gs, 960.0) == pytest.approx(1800.0)
