"""ISO 20816 velocity RMS and zones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.dsp.severity import (
    ISO_20816_3,
    SeverityError,
    ZoneBoundaries,
    velocity_rms_mm_s,
    zone,
    zone_boundaries,
)

FS = 10_240.0
T = np.arange(int(4 * FS)) / FS


@pytest.mark.parametrize('f', [25.0, 120.0, 360.0, 900.0])
def test_velocity_rms_of_an_acceleration_sine(f):
    # a = A sin(2 pi f t) -> v = -A / (2 pi f) cos(...) -> RMS A / (2 pi f sqrt 2)
    a = 2.0 * np.sin(2 * math.pi * f * T)
    expected = 1000 * 2.0 / (2 * math.pi * f * math.sqrt(2))
    assert velocity_rms_mm_s(a, FS) == pytest.approx(expected, rel=0.01)


def test_lines_outside_10_to_1000_hz_do_not_count():
    inside = 1.0 * np.sin(2 * math.pi * 100 * T)
    outside = 5.0 * np.sin(2 * math.pi * 3 * T) + 50.0 * np.sin(2 * math.pi * 2000 * T)
    assert velocity_rms_mm_s(inside + outside, FS) == pytest.approx(
        velocity_rms_mm_s(inside, FS), rel=0.02
    )


def test_zones_follow_the_iso_20816_3_table():
    b = zone_boundaries(2, 'rigid')
    assert (b.ab_mm_s, b.bc_mm_s, b.cd_mm_s) == (1.4, 2.8, 4.5)
    assert [zone(v, b) for v in (0.5, 1.4, 2.79, 2.8, 4.49, 7.0)] == list('ABBCCD')
    assert zone_boundaries(1, 'Flexible') == ISO_20816_3[(1, 'flexible')]


def test_bad_boundaries_and_bands_are_clear_errors():
    with pytest.raises(SeverityError, match='increasing'):
        ZoneBoundaries(2.8, 1.4, 4.5)
    with pytest.raises(SeverityError, match='machine group 3'):
        zone_boundaries(3, 'rigid')
    with pytest.raises(SeverityError, match='sample rate above 2000'):
        velocity_rms_mm_s(np.zeros(4000), 1000.0)
    with pytest.raises(SeverityError, match='too short'):
        velocity_rms_mm_s(np.zeros(100), FS)
