"""The virtual rig: the nonlinear model through the housing path, watched by the pipeline.
Healthy stays OK; each tooth fault drives the sideband check to WARN/ERROR naming the member."""

from __future__ import annotations

import numpy as np
import pytest

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.dsp.spectrum import amplitude_spectrum
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.monitoring.pipeline import MonitoringPipeline, PipelineConfig
from planetary_monitor.sources import SourceError
from planetary_monitor.sources.virtual_rig import VirtualRig
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

FS = 12800.0


def run(rig, seconds, block_s=0.1):
    pipe = MonitoringPipeline(load_gearset('dong2021'), PipelineConfig())
    n = int(FS * block_s)
    results = []
    for i in range(int(seconds / block_s)):
        chunk = rig.read(n)
        block = SampleBlock(i * block_s, FS, i, chunk.speed_rad_s, rig.channels, chunk.samples)
        pipe.add_speed(block.stamp_s, chunk.speed_rad_s)
        results += pipe.add_vibration(block)
    return results


def test_rig_signal_has_the_mesh_family_and_planet_pass_sidebands():
    rig = VirtualRig('dong2021', profile='constant:1500', sample_rate_hz=FS, seed=3)
    rig.read(int(FS))  # settle
    x = rig.read(int(4 * FS)).samples[0]
    spec = amplitude_spectrum(x, FS, nperseg=x.size)
    k = kinematics(load_gearset('dong2021'), 1500)

    def amp(f):
        i = np.argmin(np.abs(spec.frequency_hz - f))
        return spec.amplitude[i - 2 : i + 3].max()

    floor = np.median(spec.amplitude)
    assert amp(k.mesh_hz) > 100 * floor
    assert amp(k.mesh_hz + k.planet_pass_hz) > 10 * floor  # carrier-rotation modulation
    assert 0.01 < np.std(x) < 100  # m/s^2, a plausible level


def test_rig_is_deterministic_and_continuous():
    a = VirtualRig('dong2021', profile='constant:2000', sample_rate_hz=FS, seed=5)
    b = VirtualRig('dong2021', profile='constant:2000', sample_rate_hz=FS, seed=5)
    whole = np.hstack([a.read(1280).samples for _ in range(4)])
    assert np.array_equal(whole, np.hstack([b.read(1280).samples for _ in range(4)]))
    assert a.time_s == pytest.approx(4 * 1280 / FS)


def test_speed_profile_is_followed():
    rig = VirtualRig('dong2021', profile='steps:1500@0,2500@0.5', sample_rate_hz=FS)
    speeds = [rig.read(640).speed_rad_s for _ in range(20)]
    assert speeds[0] == pytest.approx(float(rpm_to_rad_s(1500)))
    assert speeds[-1] == pytest.approx(float(rpm_to_rad_s(2500)))


def test_healthy_rig_stays_ok():
    res = run(VirtualRig('dong2021', profile='constant:1500', sample_rate_hz=FS, seed=1), 20)
    assert len(res) >= 15
    for check in (
        'speed consistency',
        'mesh family',
        'sideband fault',
        'vibration level',
        'data quality',
    ):
        assert {r.level(check) for r in res} == {Level.OK}, check


@pytest.mark.parametrize('member', ['sun', 'planet', 'ring'])
def test_each_tooth_fault_is_flagged_and_named(member):
    rig = VirtualRig(
        'dong2021', profile='constant:1500', sample_rate_hz=FS, seed=2, fault=f'{member}:0.3@12'
    )
    res = run(rig, 22)
    before = [r for r in res if r.end_s <= 12.0]
    after = [r for r in res if r.start_s >= 12.5]
    assert before and after
    assert {r.level('sideband fault') for r in before} == {Level.OK}
    for r in after:
        s = r.statuses[2]
        assert s.level in (Level.WARN, Level.ERROR), s.message
        assert s.values_dict()['likely_member'] == member, s.message


@pytest.mark.parametrize(
    'kwargs, message',
    [
        ({'profile': 'warp:9'}, 'unknown profile kind'),
        ({'fault': 'moon:0.2'}, 'sun, planet or ring'),
        ({'gearset': 'spectraquest_gfd'}, 'not a planetary stage'),
        ({'sample_rate_hz': 0.0}, 'sample_rate_hz must be > 0'),
        ({'noise_m_s2': -1.0}, 'noise_m_s2 must be >= 0'),
    ],
)
def test_bad_settings(kwargs, message):
    with pytest.raises(SourceError, match=message):
        VirtualRig(**kwargs)


# --------------------------------------------------------------------------- rig conditions
def _record(conditions, seed=4, seconds=2.0, **kwargs):
    rig = VirtualRig(
        'dong2021',
        sample_rate_hz=FS,
        seed=seed,
        conditions=conditions,
        channels=('accel_x',),
        noise_m_s2=0.0,
        **kwargs,
    )
    n = int(FS * 0.1)
    chunks = [rig.read(n) for _ in range(int(seconds / 0.1))]
    return np.hstack([c.samples[0] for c in chunks]), np.array([c.speed_rad_s for c in chunks])


def test_clean_conditions_leave_the_rig_unchanged():
    a, _ = _record('')
    b, _ = _record('rig_seed=3,snr_db=inf')
    assert np.array_equal(a, b)


def test_snr_sets_the_broadband_noise_power():
    # the reference: the healthy noise-free rig in steady state at the profile's top speed
    # (here its only one), after the model's start-up
    clean, _ = _record('rig_seed=1', seconds=4.0)
    noisy, _ = _record('rig_seed=1,snr_db=10', seconds=4.0)
    noise = noisy - clean
    steady = clean[int(3.0 * FS) :]
    snr = 10 * np.log10(np.var(steady) / np.var(noise))
    assert snr == pytest.approx(10.0, abs=0.3)


def _noise(conditions, profile, seed, fault=''):
    clean, _ = _record(f'rig_seed=1,{conditions}', seed=seed, profile=profile, fault=fault)
    noisy, _ = _record(
        f'rig_seed=1,snr_db=10,{conditions}', seed=seed, profile=profile, fault=fault
    )
    return float(np.std(noisy - clean))


def test_the_noise_is_the_rigs_whatever_the_run():
    # a ramp run, a faulty run and another run seed of the same rig get the sensor noise of
    # its steady run at the same top speed: the noise no longer follows the first read
    steady = _noise('', 'constant:1500', seed=4)
    assert _noise('', 'ramp:1200:1500:2', seed=5) == pytest.approx(steady, rel=0.02)
    assert _noise('', 'constant:1500', seed=6, fault='sun:0.3') == pytest.approx(steady, rel=0.02)
    # the reference speed is a parameter: at 1200 rpm the rig's vibration is weaker
    slower = _noise('snr_reference_rpm=1200', 'constant:1500', seed=4)
    assert slower < 0.95 * steady


def test_other_machinery_lines_are_where_they_belong():
    x, _ = _record('line_hz=50,line_m_s2=0.2,unbalance_m_s2=0.2,bearing_m_s2=0.2', seconds=4)
    spec = amplitude_spectrum(x, FS, nperseg=x.size)
    floor = np.median(spec.amplitude)
    for f in (100.0, 200.0, 25.0, 3.57 * 25.0):  # 2x, 4x mains; 1x and the bearing order
        i = np.argmin(np.abs(spec.frequency_hz - f))
        assert spec.amplitude[i - 2 : i + 3].max() > 100 * floor, f


def test_speed_jitter_and_load_steps_and_gain_drift():
    _, speeds = _record('speed_jitter=0.005', seconds=4)
    rel = speeds / rpm_to_rad_s(1500.0) - 1
    assert np.max(np.abs(rel)) <= 0.005 and np.std(rel) > 1e-4
    x, _ = _record('load_steps=1@0;2@1', seconds=2)
    half = int(FS)
    assert np.std(x[half + 2000 :]) > 1.2 * np.std(x[:half])  # more load, more mesh force
    clean, _ = _record('', seconds=1)
    drift, _ = _record('gain_drift_per_h=3600', seed=4, seconds=1)  # 100 % per second
    ratio = drift[-100:] / clean[-100:]
    assert np.all(np.abs(np.abs(ratio - 1)) > 0.1)


def test_housing_modes_belong_to_the_rig_not_the_run():
    a, _ = _record('rig_seed=5,housing_modes=3', seed=1)
    b, _ = _record('rig_seed=5,housing_modes=3', seed=2)
    c, _ = _record('rig_seed=6,housing_modes=3', seed=1)
    assert np.array_equal(a, b)  # without noise or jitter the run seed does not matter
    assert not np.allclose(a, c)


def test_snr_noise_m_s2_is_the_noise_the_rig_adds():
    def rig(conditions):
        return VirtualRig(
            'dong2021', sample_rate_hz=FS, seed=4, conditions=conditions, channels=('accel_x',)
        )

    assert np.array_equal(rig('rig_seed=1').snr_noise_m_s2, [0.0])
    added = _noise('', 'constant:1500', seed=4)
    assert rig('rig_seed=1,snr_db=10').snr_noise_m_s2[0] == pytest.approx(added, rel=0.02)
