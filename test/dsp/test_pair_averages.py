"""The synchronous averages of a fixed-axis gear pair (pinion and gear shafts), against
analytic signals: each shaft's pattern is recovered, the other shaft's cancels, and a
broken gear tooth shows in the gear's average (FM4) and not in the pinion's."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.dsp.gear_indicators import pair_window_indicators
from planetary_monitor.dsp.tsa import TSAError, pair_averages

FS = 10_240.0
Z1, Z2 = 32, 80  # the SpectraQuest pair: lcm 160 = 5 pinion turns = 2 gear turns
SPT = 16


def _phase(seconds: float, mesh_hz: float = 320.0) -> np.ndarray:
    """Mesh phase [cycles] at a constant mesh rate (10 Hz pinion, 4 Hz gear)."""
    return mesh_hz * np.arange(0.0, seconds, 1.0 / FS)


def test_each_shaft_average_keeps_its_own_pattern_and_cancels_the_other():
    phi = _phase(8.0)
    pinion_angle, gear_angle = 2 * math.pi * phi / Z1, 2 * math.pi * phi / Z2
    pinion_part = 0.3 * np.cos(pinion_angle) + 0.1 * np.sin(3 * pinion_angle)
    gear_part = 0.4 * np.cos(gear_angle + 0.3) + 0.2 * np.cos(3 * gear_angle)
    avgs = pair_averages(pinion_part + gear_part, FS, phi, pinion_teeth=Z1, gear_teeth=Z2)
    assert set(avgs) == {'pinion', 'gear'}
    pin, gear = avgs['pinion'], avgs['gear']
    assert pin.n_points == Z1 * SPT and gear.n_points == Z2 * SPT
    # 8 s: 2559 whole mesh cycles -> 79 pinion turns, whole multiples of 5: 75; 31 gear
    # turns, multiples of 2: 30
    assert pin.n_averages == 75 and gear.n_averages == 30
    a = 2 * math.pi * np.arange(pin.n_points) / pin.n_points
    b = 2 * math.pi * np.arange(gear.n_points) / gear.n_points
    # the averages start at a whole turn (cycle 0 of the phase): the patterns in phase
    np.testing.assert_allclose(pin.average, 0.3 * np.cos(a) + 0.1 * np.sin(3 * a), atol=2e-3)
    np.testing.assert_allclose(
        gear.average, 0.4 * np.cos(b + 0.3) + 0.2 * np.cos(3 * b), atol=2e-3
    )


def test_a_broken_gear_tooth_shows_in_the_gear_average_only():
    rng = np.random.default_rng(4)
    phi = _phase(8.0)
    mesh = np.sin(2 * math.pi * phi)
    # a broken tooth: one mesh cycle of every gear turn meshes with a dip of the tooth
    # stiffness, a short decaying transient at that cycle
    cycle_in_turn = np.mod(phi, Z2)
    pulse = np.where(cycle_in_turn < 1.0, np.exp(-4.0 * cycle_in_turn), 0.0)
    pulse *= np.sin(2 * math.pi * 3.0 * phi)
    noise = 0.1 * rng.standard_normal(phi.size)
    healthy = pair_window_indicators(mesh + noise, FS, phi, pinion_teeth=Z1, gear_teeth=Z2)
    broken = pair_window_indicators(
        mesh + 2.0 * pulse + noise, FS, phi, pinion_teeth=Z1, gear_teeth=Z2
    )
    assert healthy['gear_fm4'] == pytest.approx(3.0, abs=0.5)  # Gaussian difference signal
    assert healthy['pinion_fm4'] == pytest.approx(3.0, abs=0.5)
    # the gear's average holds the transient once per turn at full amplitude; a gear turn
    # is 2.5 pinion turns, so the pinion's average holds it at two places (half a turn
    # apart) at 1/5 of it: the pinion's FM4 rises too, but the gear's much more, and the
    # gear's average holds (1/80 x 2^2) / (2/32 x 0.4^2) = 5 times the added energy
    assert broken['gear_fm4'] > 100.0
    assert broken['gear_fm4'] > 3 * broken['pinion_fm4']
    excess = {
        s: broken[f'{s}_residual_m2'] - healthy[f'{s}_residual_m2'] for s in ('pinion', 'gear')
    }
    assert excess['gear'] / excess['pinion'] == pytest.approx(5.0, rel=0.1)


def test_a_record_shorter_than_a_gear_turn_is_one_clear_error():
    phi = _phase(0.4)  # 128 mesh cycles: two whole pinion turns, no whole gear turn
    with pytest.raises(TSAError, match="'gear'.*less than one revolution"):
        pair_averages(np.sin(2 * math.pi * phi), FS, phi, pinion_teeth=Z1, gear_teeth=Z2)
