"""Speed profiles, fault schedules and the housing transfer path of the virtual rig."""

from __future__ import annotations

import numpy as np
import pytest

from planetary_monitor.sources.rig_parts import (
    HousingPath,
    ProfileError,
    RigConditions,
    SpeedJitter,
    SpeedProfile,
    parse_faults,
)


def test_profiles():
    assert SpeedProfile.parse('constant:1500').speed_rpm(12.0) == 1500.0
    ramp = SpeedProfile.parse('ramp:1000:3000:60')
    assert list(ramp.speed_rpm([0, 30, 60, 90])) == [1000, 2000, 3000, 3000]
    assert ramp.revolutions(0, 60) == pytest.approx(2000 / 60 * 60)
    steps = SpeedProfile.parse('steps:1500@0,2000@20,2500@40')
    assert list(steps.speed_rpm([0, 19.99, 20, 39.9, 40, 99])) == [
        1500,
        1500,
        2000,
        2000,
        2500,
        2500,
    ]
    assert steps.revolutions(0, 40) == pytest.approx((1500 * 20 + 2000 * 20) / 60)
    assert steps.end_s == 40


@pytest.mark.parametrize(
    'spec, message',
    [
        ('fast:1', 'unknown profile kind'),
        ('ramp:1:2', 'ramp:FROM_RPM:TO_RPM:DURATION_S'),
        ('ramp:1:2:0', 'duration must be > 0'),
        ('steps:1500@5', 'start at 0 and increase'),
        ('steps:1500', 'RPM@START_S'),
        ('constant:x', "speed 'x' is not a number"),
        ('constant:-5', 'speeds must be >= 0'),
        ('steps:', 'no steps given'),
    ],
)
def test_bad_profiles(spec, message):
    with pytest.raises(ProfileError, match=message):
        SpeedProfile.parse(spec)


def test_faults():
    assert parse_faults('') == ()
    (a, b) = parse_faults('sun:0.3@20, ring:0.2')
    assert (a.member, a.severity, a.start_s) == ('sun', 0.3, 20.0)
    assert (b.member, b.start_s) == ('ring', 0.0)
    for bad, msg in (
        ('moon:0.1', 'sun, planet or ring'),
        ('sun', 'MEMBER:SEVERITY'),
        ('sun:2', 'within \\(0, 1\\]'),
        ('sun:0.2@-1', '>= 0'),
    ):
        with pytest.raises(ProfileError, match=msg):
            parse_faults(bad)


def test_housing_path_resonance_and_continuity():
    fs = 25600.0
    path = HousingPath(fs, ('accel_x', 'accel_y', 'accel_z'))
    t = np.arange(int(fs)) / fs
    near = path(np.vstack([np.sin(2 * np.pi * 1850 * t), 0 * t]))
    path2 = HousingPath(fs, ('accel_x', 'accel_y', 'accel_z'))
    far = path2(np.vstack([np.sin(2 * np.pi * 300 * t), 0 * t]))
    assert np.abs(near[0, 5000:]).max() > 50 * np.abs(far[0, 5000:]).max()  # resonance amplifies
    assert np.abs(near[1]).max() == 0.0  # y sees no x force
    # block-wise filtering equals one-shot filtering (state carried)
    u = np.random.default_rng(0).standard_normal((2, 4000))
    whole = HousingPath(fs, ('accel_x',))(u)
    split = HousingPath(fs, ('accel_x',))
    parts = np.hstack([split(u[:, :1234]), split(u[:, 1234:])])
    assert np.allclose(whole, parts)


# --------------------------------------------------------------------------- rig conditions
def test_rig_conditions_parse_and_validate():
    c = RigConditions.parse(
        'snr_db=20, speed_jitter=0.005, housing_modes=3, load_steps=1@0;1.3@30'
    )
    assert (c.snr_db, c.speed_jitter, c.housing_modes) == (20.0, 0.005, 3)
    assert c.load_profile() == ((0.0, 1.0), (30.0, 1.3))
    assert c.load_factor(29.9) == 1.0 and c.load_factor(30.0) == 1.3
    assert RigConditions.parse('').is_clean and not c.is_clean
    for spec, message in (
        ('snr=3', 'KEY=VALUE with KEY one of'),
        ('speed_jitter=0.5', 'speed_jitter must be within'),
        ('housing_modes=x', 'housing_modes'),
        ('load_steps=2', 'FACTOR@START_S'),
        ('line_m_s2=-1', 'line_m_s2 must be finite and >= 0'),
    ):
        with pytest.raises(ProfileError, match=message):
            RigConditions.parse(spec)


def test_speed_jitter_stays_within_its_bound_and_does_not_depend_on_reads():
    j = SpeedJitter(0.005, np.random.default_rng(3))
    values = np.array([j(t) for t in np.arange(0, 600, 0.05)])
    assert np.max(np.abs(values)) <= 0.005 and np.std(values) > 0.0005
    assert j(12.3) == SpeedJitter(0.005, np.random.default_rng(3))(12.3)
