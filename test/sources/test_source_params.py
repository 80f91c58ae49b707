"""The one dispatch on the source kind: ``source_from_params`` maps the sensor node's flat
parameters onto each kind, and ``make_source`` and it share one table (ROS-free)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from planetary_monitor.errors import ProfileError
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.sources import (
    SOURCE_KINDS,
    SOURCE_TABLE,
    DaqSource,
    FakeDaq,
    FileSource,
    SourceError,
    SourceKind,
    make_source,
    source_from_params,
)
from planetary_monitor.sources.factory import FAKE_DAQ_HARMONICS, fake_daq_tones

FS = 1000.0

#: The sensor node's parameters as the node hands them over (the defaults of its table,
#: written out here: core tests do not import the node layer).
SENSOR_VALUES = {
    'source': 'virtual_rig',
    'gearset': 'dong2021',
    'gearset_overrides': (),
    'sample_rate_hz': 25600.0,
    'channels': ('accel_x', 'accel_y', 'accel_z'),
    'profile': 'constant:1500',
    'noise_m_s2': 0.05,
    'fault': '',
    'seed': 0,
    'rig_conditions': '',
    'file_path': '',
    'file_sample_rate_hz': 0.0,
    'file_speed_rpm': 0.0,
    'file_channels': (),
    'file_loop': True,
    'file_scale': 1.0,
    'file_variable': '',
    'daq_device': 'fake',
    'daq_device_name': '',
    'daq_scale': 1.0,
    'daq_speed_rpm': 0.0,
    'daq_fake_rpm': 0.0,
    'daq_timeout_s': 1.0,
}


def values(**changes):
    out = dict(SENSOR_VALUES)
    out.update(changes)
    return out


def test_the_table_names_every_kind_once():
    assert SOURCE_KINDS == ('virtual_rig', 'file', 'daq')
    assert tuple(SOURCE_TABLE) == SOURCE_KINDS
    assert all(isinstance(k, SourceKind) and k.name == name for name, k in SOURCE_TABLE.items())


def test_file_parameters_reach_the_file_source(tmp_path):
    x = np.vstack([np.arange(200.0), -np.arange(200.0)])
    np.save(tmp_path / 'run.npy', x)
    src = source_from_params(
        values(
            source='file',
            file_path=str(tmp_path / 'run.npy'),
            file_sample_rate_hz=FS,
            file_speed_rpm=1200.0,
            file_channels=('left', 'right'),
            file_loop=False,
            file_scale=2.0,
        )
    )
    assert isinstance(src, FileSource)
    assert src.channels == ('left', 'right') and src.sample_rate_hz == FS
    chunk = src.read(300)  # no loop: the file's 200 samples, then the end
    np.testing.assert_allclose(chunk.samples, 2.0 * x)
    assert chunk.speed_rad_s == pytest.approx(1200.0 * 2 * np.pi / 60)


def test_fake_daq_parameters_and_its_mesh_tones():
    gearset = load_gearset('dong2021')
    src = source_from_params(
        values(source='daq', daq_speed_rpm=1500.0, channels=('a', 'b'), sample_rate_hz=2048.0),
        gearset=gearset,
    )
    assert isinstance(src, DaqSource) and isinstance(src.device, FakeDaq)
    assert src.channels == ('a', 'b') and src.sample_rate_hz == 2048.0
    assert src.timeout_s == 1.0
    f_m = kinematics(gearset, 1500.0).mesh_hz  # 1 and 2 f_m below 1024 Hz, not 3 f_m
    assert fake_daq_tones(gearset, 1500.0, 2048.0) == ((f_m, 1.0), (2 * f_m, 0.5))
    assert len(fake_daq_tones(gearset, 1500.0, 25600.0)) == len(FAKE_DAQ_HARMONICS)
    assert fake_daq_tones(gearset, 0.0, 2048.0) == ()
    src.close()


def test_fake_daq_generates_at_daq_fake_rpm_when_given():
    gearset = load_gearset('dong2021')
    kw = SOURCE_TABLE['daq'].keywords(
        values(source='daq', daq_speed_rpm=1500.0, daq_fake_rpm=600.0), gearset
    )
    assert kw['tones'][0][0] == pytest.approx(kinematics(gearset, 600.0).mesh_hz)
    assert kw['speed_rpm'] == 1500.0  # what the source reports stays the DAQ's speed


def test_sounddevice_parameters(monkeypatch):
    kw = SOURCE_TABLE['daq'].keywords(
        values(source='daq', daq_device='sounddevice', daq_device_name='2', daq_scale=9.81),
        None,
    )
    assert kw['device'] == 'sounddevice' and kw['device_name'] == '2' and kw['scale'] == 9.81
    assert 'tones' not in kw  # no gear set needed either
    monkeypatch.setitem(sys.modules, 'sounddevice', None)  # the optional package is missing
    with pytest.raises(SourceError, match=r'^source daq: .*optional package sounddevice'):
        source_from_params(values(source='daq', daq_device='sounddevice'))


def test_virtual_rig_parameters():
    kw = SOURCE_TABLE['virtual_rig'].keywords(
        values(profile='ramp:600:1500:10', fault='sun:0.5@2', rig_conditions='snr_db=30'), None
    )
    assert kw['gearset'].name == 'dong2021'
    assert (kw['profile'], kw['fault'], kw['conditions']) == (
        'ramp:600:1500:10',
        'sun:0.5@2',
        'snr_db=30',
    )
    assert kw['channels'] == ('accel_x', 'accel_y', 'accel_z') and kw['sample_rate_hz'] == 25600


@pytest.mark.parametrize(
    'name, bad',
    [('profile', 'ramp:1000:fast'), ('fault', 'gearbox:2'), ('rig_conditions', 'snr_db')],
)
def test_a_bad_rig_string_names_its_parameter_before_anything_opens(name, bad):
    with pytest.raises(ProfileError, match=rf"^invalid parameter '{name}': "):
        source_from_params(values(**{name: bad}))


def test_errors_name_the_parameter_or_the_kind(tmp_path):
    with pytest.raises(SourceError, match=r"^invalid parameter 'gearset': no_such_gearset: "):
        source_from_params(values(gearset='no_such_gearset'))
    with pytest.raises(SourceError, match=r"^unknown source 'tape' \(expected one of"):
        source_from_params(values(source='tape'))
    missing = tmp_path / 'run1.wav'
    with pytest.raises(SourceError, match=rf'^source file: {missing}: no such file'):
        source_from_params(values(source='file', file_path=str(missing)))


def test_one_table_serves_both_entry_points(monkeypatch):
    """A kind added to the table is opened by make_source and by source_from_params alike:
    there is no second dispatch on the kind."""
    opened = []

    def open_tape(**kw):
        opened.append(kw)
        return FakeDaq(channels=('t',), sample_rate_hz=FS, realtime=False)

    kind = SourceKind('tape', open_tape, lambda v, g: {'reel': v['tape_reel']})
    monkeypatch.setitem(SOURCE_TABLE, 'tape', kind)
    source_from_params(values(source='tape', tape_reel=3))
    make_source('tape', reel=4)
    assert opened == [{'reel': 3}, {'reel': 4}]
