"""The gearbox description that travels with the data (io/description.py) and its storage in
bags (BagWriter.write_description, BagReader.description), ROS-free."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.errors import DescriptionError, GearSetError
from planetary_monitor.gearbox.gearset import bundled_gearsets, load_gearset
from planetary_monitor.io.bag_io import BagWriter, open_bag
from planetary_monitor.io.description import (
    CUSTOM_DATA_KEY,
    GearboxDescription,
    non_default_fields,
)
from planetary_monitor.monitoring.pipeline import PipelineConfig

T0_NS = 1_735_732_800 * 10**9


def test_round_trip_keeps_the_gear_set_file_verbatim():
    desc = GearboxDescription.for_gearset(
        'spectraquest_gfd',
        channels=('a1', 'a2'),
        channel='a2',
        pipeline={'window_revs': 16.0},
        baseline={'format': 'planetary_monitor.baseline', 'bins': []},
    )
    text = bundled_gearsets()['spectraquest_gfd'].read_text()
    assert desc.gearset_text == text
    assert len(desc.gearset_sha256) == 64
    back = GearboxDescription.from_yaml(desc.to_yaml())
    assert back == desc
    doc = yaml.safe_load(desc.to_yaml())
    assert doc['gearset']['name'] == 'spectraquest_gfd' and doc['gearset']['text'] == text
    assert doc['channel'] == 'a2' and doc['pipeline'] == {'window_revs': 16.0}


def test_the_stored_gear_set_is_rebuilt_without_reading_a_file():
    desc = GearboxDescription.for_gearset('dong2021', ['meshes.sun_planet.backlash_m=5e-6'])
    gs = desc.gearset()
    ref = load_gearset('dong2021', ['meshes.sun_planet.backlash_m=5e-6'])
    assert gs.to_dict() == ref.to_dict() and gs.overrides == ref.overrides
    assert 'stored in the bag' in gs.source
    plain = GearboxDescription.for_gearset('dong2021')
    assert plain.fingerprint != desc.fingerprint  # overrides make another gear set
    assert plain.gearset_sha256 == desc.gearset_sha256  # the same file


@pytest.mark.parametrize(
    'mutate, message',
    [
        (lambda d: d.update(format='something/else/2'), 'unknown format'),
        (lambda d: d['gearset'].pop('text'), 'no gearset.text'),
        (lambda d: d['gearset'].update(text=d['gearset']['text'] + '# edited\n'), 'altered'),
        (lambda d: d.update(baseline=[1, 2]), 'baseline is not a mapping'),
    ],
)
def test_a_bad_description_is_one_clear_error(mutate, message):
    doc = yaml.safe_load(GearboxDescription.for_gearset('dong2021').to_yaml())
    mutate(doc)
    with pytest.raises(DescriptionError, match=message):
        GearboxDescription.from_yaml(yaml.safe_dump(doc), 'bag x')
    with pytest.raises(DescriptionError, match='not valid YAML'):
        GearboxDescription.from_yaml('a: [1,', 'bag x')


def test_a_stored_gear_set_that_does_not_validate_is_a_description_error():
    desc = dataclasses.replace(
        GearboxDescription.for_gearset('dong2021'), gearset_text='kind: planetary\n'
    )
    with pytest.raises(DescriptionError, match='the stored gear set is not valid'):
        desc.gearset()


def test_an_unknown_gear_set_cannot_be_described():
    with pytest.raises(GearSetError, match='no such file'):
        GearboxDescription.for_gearset('no_such_gearset')


def test_non_default_fields():
    assert non_default_fields(PipelineConfig()) == {}
    assert non_default_fields(PipelineConfig(window_revs=16.0, channel='a1')) == {
        'window_revs': 16.0,
        'channel': 'a1',
    }


def test_bag_carries_the_description_as_a_latched_topic_and_in_custom_data(tmp_path):
    desc = GearboxDescription.for_gearset('dong2021', channels=('accel_x',))
    with BagWriter(tmp_path / 'b') as writer:
        writer.write_description(desc, T0_NS)
        writer.write_speed('gearbox/input_speed', T0_NS / 1e9 + 0.05, 157.0)
    meta = yaml.safe_load((tmp_path / 'b' / 'metadata.yaml').read_text())
    info = meta['rosbag2_bagfile_information']
    assert info['ros_distro'] == 'jazzy'
    assert GearboxDescription.from_yaml(info['custom_data'][CUSTOM_DATA_KEY]) == desc
    with open_bag(tmp_path / 'b') as reader:
        [qos] = reader.topics()['/gearbox/description'].qos
        assert (qos.durability, qos.depth) == ('transient_local', 1)
        assert reader.description() == desc
        assert reader.ros_distro == 'jazzy'


def test_custom_data_alone_and_no_description(tmp_path):
    desc = GearboxDescription.for_gearset('lin_parker_1999')
    with BagWriter(tmp_path / 'meta_only') as writer:
        writer.set_description_metadata(desc)
        writer.write_speed('gearbox/input_speed', 1.0, 157.0)
    with open_bag(tmp_path / 'meta_only') as reader:
        assert '/gearbox/description' not in reader.topics()
        assert reader.description() == desc
    with BagWriter(tmp_path / 'none') as writer:
        writer.write_speed('gearbox/input_speed', 1.0, 157.0)
    with open_bag(tmp_path / 'none') as reader:
        assert reader.description() is None


def test_of_two_rigs_in_one_bag_the_description_beside_the_vibration_is_read(tmp_path):
    rig1 = GearboxDescription.for_gearset('dong2021')
    rig2 = GearboxDescription.for_gearset('lin_parker_1999')
    block = SampleBlock(1.0, 1000.0, 0, 157.0, ('a',), np.zeros((1, 10)))
    with BagWriter(tmp_path / 'b') as writer:
        writer.write_description(rig1, T0_NS, topic='/rig1/gearbox/description')
        writer.write_description(rig2, T0_NS + 1, topic='/rig2/gearbox/description')
        writer.write_block('/rig2/gearbox/vibration', block)
    with open_bag(tmp_path / 'b') as reader:
        assert reader.description() == rig2
