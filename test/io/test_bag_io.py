"""Tests for planetary_monitor.io.bag_io (ROS-free rosbag2 reading and writing)."""

import gc
import json
import os

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from planetary_monitor.blocks import SampleBlock, SpeedSample
from planetary_monitor.io.bag_io import (
    BagError,
    BagMessage,
    BagWriter,
    DecodeError,
    QosProfile,
    SizedIterator,
    bag_summary,
    iter_with_progress,
    open_bag,
)
from planetary_monitor.io.wire_format import (
    DIAGNOSTIC_ARRAY,
    DIAGNOSTICS_TOPIC,
    FLOAT64_MULTIARRAY,
    INPUT_SPEED_TOPIC,
    JOINT_STATE,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
    rclpy_types,
    rosbags_types,
    to_diagnostic_array,
    to_joint_state,
    to_multiarray,
)
from planetary_monitor.status import CheckStatus, Level

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
ROSBAGS = rosbags_types(TYPESTORE)
NAN = float('nan')
STORAGES = ('mcap', 'sqlite3')
SUFFIX = {'mcap': '.mcap', 'sqlite3': '.db3'}
NS = 1_000_000_000


def make_block(stamp_s=10.25, sequence=0, n_channels=2, n_samples=4, speed=157.0, fill=None):
    samples = (
        np.arange(n_channels * n_samples, dtype=float).reshape(n_channels, n_samples)
        if fill is None
        else np.full((n_channels, n_samples), fill, dtype=float)
    )
    return SampleBlock(
        stamp_s=stamp_s,
        sample_rate_hz=25600.0,
        sequence=sequence,
        input_speed_rad_s=speed,
        channels=tuple(f'ch{i}' for i in range(n_channels)),
        samples=samples,
    )


def all_levels():
    return [
        CheckStatus.make(
            f'planetary_monitor: check {level.name}',
            level,
            f'{level.name} msg',
            'gearbox_1',
            {'value [%]': 3.14159265, 'bad': NAN},
            n=int(level),
        )
        for level in Level
    ]


def write_sample_bag(path, storage='mcap', **kwargs):
    with BagWriter(path, storage=storage, **kwargs) as bag:
        bag.write_block(VIBRATION_TOPIC, make_block(1.0, 0))
        bag.write_speed(INPUT_SPEED_TOPIC, 1.05, 157.08)
        bag.write_block(VIBRATION_TOPIC, make_block(1.1, 1))
        bag.write_diagnostics(DIAGNOSTICS_TOPIC, 1.2, all_levels())
    return path


def storage_file(path):
    (file,) = [p for p in path.iterdir() if p.suffix in ('.mcap', '.db3')]
    return file


def assert_one_line_error(excinfo, path, *fragments):
    text = str(excinfo.value)
    assert '\n' not in text
    assert text.startswith(f'{path}: ')
    for fragment in fragments:
        assert fragment in text, text


# --------------------------------------------------------------------------- round trips


@pytest.mark.parametrize('storage', STORAGES)
def test_round_trip_all_types(tmp_path, storage):
    nan_block = SampleBlock(
        2.0,
        25600.0,
        7,
        NAN,
        ('ring_x', 'ring_y'),
        np.array([[0.1, NAN, 0.3], [-1.0, -2.0, np.inf]]),
    )
    path = tmp_path / 'bag'
    with BagWriter(path, storage=storage) as bag:
        bag.write_block(VIBRATION_TOPIC, make_block(1.0, 0))
        bag.write_block(VIBRATION_TOPIC, nan_block)
        bag.write_block(PREDICTED_MESH_TOPIC, make_block(1.0, 0, n_channels=1))
        bag.write_speed(INPUT_SPEED_TOPIC, 1.5, 157.08)
        bag.write_speed(INPUT_SPEED_TOPIC, 2.5, -3.0, joint='motor_joint')
        bag.write_diagnostics(DIAGNOSTICS_TOPIC, 3.0, all_levels())
        assert bag.message_count == 6
        assert bag.counts()['/gearbox/vibration'] == 2

    with open_bag(path) as reader:
        assert reader.storage == storage and reader.has_metadata
        topics = reader.topics()
        assert {name: (info.msgtype, info.count) for name, info in topics.items()} == {
            '/gearbox/vibration': (FLOAT64_MULTIARRAY, 2),
            '/gearbox/predicted_mesh': (FLOAT64_MULTIARRAY, 1),
            '/gearbox/input_speed': (JOINT_STATE, 2),
            '/diagnostics': (DIAGNOSTIC_ARRAY, 1),
        }
        assert reader.message_count == 6
        assert reader.start_s == 1.0
        assert reader.duration_s == pytest.approx(2.0)

        items = list(reader.decoded())
        assert [t for _, t, _ in items] == sorted(t for _, t, _ in items)
        by_topic = {}
        for topic, timestamp, obj in items:
            by_topic.setdefault(topic, []).append((timestamp, obj))
        vib = by_topic['/gearbox/vibration']
        assert vib[0] == (1 * NS, make_block(1.0, 0))
        assert vib[1][0] == 2 * NS and vib[1][1] == nan_block  # NaN-aware equality
        assert np.isnan(vib[1][1].input_speed_rad_s)
        assert np.isnan(vib[1][1].samples[0, 1]) and np.isinf(vib[1][1].samples[1, 2])
        assert by_topic['/gearbox/input_speed'][0] == (1_500_000_000, SpeedSample(1.5, 157.08))
        # the second speed message is for another joint: a DecodeError for input_shaft
        bad = by_topic['/gearbox/input_speed'][1][1]
        assert isinstance(bad, DecodeError) and "joint 'input_shaft' not found" in bad.reason
        stamp, statuses = by_topic['/diagnostics'][0][1]
        assert stamp == 3.0
        assert statuses == all_levels()
        assert [s.level for s in statuses] == [Level.OK, Level.WARN, Level.ERROR, Level.STALE]
        assert reader.decode_errors == {'/gearbox/input_speed': 1}

        # the other joint through the joint parameter
        speeds = [obj for _, _, obj in reader.decoded([INPUT_SPEED_TOPIC], joint='motor_joint')]
        assert isinstance(speeds[0], DecodeError) and speeds[1] == SpeedSample(2.5, -3.0)


@pytest.mark.parametrize('storage', STORAGES)
def test_out_of_order_writes_are_read_in_bag_time_order_ties_in_write_order(tmp_path, storage):
    path = tmp_path / 'bag'
    order = [5, 1, 9, 3, 0, 8, 2, 7, 6, 4]
    with BagWriter(path, storage=storage) as bag:
        for i in order:  # large blocks so the mcap file has several chunks
            bag.write_block(
                VIBRATION_TOPIC, make_block(i * 0.1, i, n_channels=1, n_samples=40_000, fill=i)
            )
        for k in range(4):  # same bag time as block 3
            bag.write_speed(INPUT_SPEED_TOPIC, 0.3, float(k))
    with open_bag(path) as reader:
        items = list(reader.decoded())
    stamps = [t for _, t, _ in items]
    assert stamps == sorted(stamps)
    assert [o.sequence for _, _, o in items if isinstance(o, SampleBlock)] == list(range(10))
    tied = [o for _, t, o in items if t == 300_000_000]
    assert [getattr(o, 'sequence', None) for o in tied] == [3, None, None, None, None]
    assert [o.speed_rad_s for o in tied[1:]] == [0.0, 1.0, 2.0, 3.0]


def test_receive_time_overrides_bag_time(tmp_path):
    path = tmp_path / 'bag'
    with BagWriter(path) as bag:
        bag.write_block(VIBRATION_TOPIC, make_block(1.0), receive_time_ns=1_234_567_890)
        bag.write_speed(INPUT_SPEED_TOPIC, 1.0, 2.0, receive_time_ns=5)
        bag.write_diagnostics(DIAGNOSTICS_TOPIC, 1.0, [], receive_time_ns=6)
        bag.write_speed(INPUT_SPEED_TOPIC, 1_700_000_000.123456789, 2.0)  # epoch stamp
    with open_bag(path) as reader:
        messages = list(reader.messages())
    assert [(m.topic, m.timestamp_ns) for m in messages[:3]] == [
        ('/gearbox/input_speed', 5),
        ('/diagnostics', 6),
        ('/gearbox/vibration', 1_234_567_890),
    ]
    # default bag time is the header stamp, to the nanosecond
    stamp = TYPESTORE.deserialize_cdr(messages[3].raw, JOINT_STATE).header.stamp
    assert messages[3].timestamp_ns == stamp.sec * NS + stamp.nanosec
    assert abs(messages[3].timestamp_ns - 1_700_000_000_123_456_789) < 300  # float64 spacing


def test_namespace_and_topic_matching(tmp_path):
    path = tmp_path / 'bag'
    with BagWriter(path, namespace='/rig1') as bag:
        assert bag.resolve(VIBRATION_TOPIC) == '/rig1/gearbox/vibration'
        bag.write_block(VIBRATION_TOPIC, make_block())
        bag.write_diagnostics(DIAGNOSTICS_TOPIC, 1.0, [])  # absolute: not namespaced
        bag.write_raw(
            'chatter',
            'std_msgs/msg/String',
            1,
            TYPESTORE.serialize_cdr(
                TYPESTORE.types['std_msgs/msg/String'](data='hi'), 'std_msgs/msg/String'
            ),
        )
    with open_bag(path, require=(VIBRATION_TOPIC, DIAGNOSTICS_TOPIC)) as reader:
        assert set(reader.topics()) == {'/rig1/gearbox/vibration', '/diagnostics', '/rig1/chatter'}
        assert [m.topic for m in reader.messages([VIBRATION_TOPIC])] == ['/rig1/gearbox/vibration']
        assert len(reader.messages(['/rig1/gearbox/vibration'])) == 1
        with pytest.raises(BagError, match="no topic '/gearbox/vibration'"):
            reader.messages(['/gearbox/vibration'])
        with pytest.raises(BagError, match="no topic 'gearbox/vibraton'"):
            reader.decoded(['gearbox/vibraton'])
        # decoded() skips types it cannot decode unless asked for them explicitly
        assert {topic for topic, _, _ in reader.decoded()} == {
            '/rig1/gearbox/vibration',
            '/diagnostics',
        }
        with pytest.raises(BagError, match='cannot decode topic /rig1/chatter'):
            reader.decoded(['chatter'])
        (raw,) = reader.messages(['chatter'])
        assert isinstance(raw, BagMessage) and raw.msgtype == 'std_msgs/msg/String'
        assert TYPESTORE.deserialize_cdr(raw.raw, raw.msgtype).data == 'hi'


def test_large_block(tmp_path):
    rng = np.random.default_rng(0)
    block = SampleBlock(
        5.0, 25600.0, 1, 157.0, ('ring_x', 'ring_y', 'ring_z'), rng.standard_normal((3, 25600))
    )
    for storage in STORAGES:
        path = tmp_path / storage
        with BagWriter(path, storage=storage) as bag:
            bag.write_block(VIBRATION_TOPIC, block)
            bag.write_block(VIBRATION_TOPIC, make_block(6.0, 2))
        with open_bag(path) as reader:
            (first, second) = [obj for _, _, obj in reader.decoded()]
        assert first == block and first.samples.shape == (3, 25600)
        assert second == make_block(6.0, 2)


# --------------------------------------------------------------------------- QoS


@pytest.mark.parametrize('storage', STORAGES)
def test_qos_stored_and_read_back(tmp_path, storage):
    path = tmp_path / 'bag'
    with BagWriter(path, storage=storage) as bag:
        bag.add_topic(VIBRATION_TOPIC, FLOAT64_MULTIARRAY, qos='reliable', depth=50)
        bag.add_topic('sensor/raw', FLOAT64_MULTIARRAY, qos='best_effort', depth=5)
        bag.add_topic('config', 'std_msgs/msg/String', durability='transient_local', depth=1)
        bag.write_block(VIBRATION_TOPIC, make_block())
        bag.write_block('sensor/raw', make_block())
        bag.write_speed(INPUT_SPEED_TOPIC, 1.0, 2.0)  # helper defaults: node QoS
        bag.write_block(PREDICTED_MESH_TOPIC, make_block())
    expected = {
        '/gearbox/predicted_mesh': (QosProfile('reliable', 'volatile', 'keep_last', 20),),
        '/gearbox/vibration': (QosProfile('reliable', 'volatile', 'keep_last', 50),),
        '/sensor/raw': (QosProfile('best_effort', 'volatile', 'keep_last', 5),),
        '/config': (QosProfile('reliable', 'transient_local', 'keep_last', 1),),
        '/gearbox/input_speed': (QosProfile('reliable', 'volatile', 'keep_last', 10),),
    }
    with open_bag(path) as reader:
        assert {name: info.qos for name, info in reader.topics().items()} == expected
        assert reader.topics()['/config'].count == 0
    # metadata.yaml holds the rosbag2 v9 spelling that `ros2 bag play` parses
    metadata = (path / 'metadata.yaml').read_text()
    assert 'version: 9' in metadata
    assert 'reliability: best_effort' in metadata and 'durability: transient_local' in metadata
    assert 'history: keep_last' in metadata and 'liveliness: automatic' in metadata
    # ... and so does the storage file itself (read without metadata.yaml)
    (path / 'metadata.yaml').unlink()
    with open_bag(path) as reader:
        assert not reader.has_metadata
        assert {name: info.qos for name, info in reader.topics().items()} == expected


def test_add_topic_validation(tmp_path):
    with BagWriter(tmp_path / 'bag') as bag:
        name = bag.add_topic(VIBRATION_TOPIC, FLOAT64_MULTIARRAY)
        assert bag.add_topic(name, FLOAT64_MULTIARRAY) == name  # identical: no-op
        with pytest.raises(BagError, match='already added'):
            bag.add_topic(VIBRATION_TOPIC, FLOAT64_MULTIARRAY, qos='best_effort')
        with pytest.raises(BagError, match="'foo_msgs/msg/Bar' .* not in the typestore"):
            bag.add_topic('foo', 'foo_msgs/msg/Bar')
        with pytest.raises(ValueError, match='qos must be'):
            bag.add_topic('x', FLOAT64_MULTIARRAY, qos='sensor_data')
        with pytest.raises(ValueError, match='depth'):
            bag.add_topic('x', FLOAT64_MULTIARRAY, depth=0)
        for bad in ('', 'a b', 'gearbox//vibration', '~/x', '1abc', 'trailing/'):
            with pytest.raises(ValueError, match='invalid topic name'):
                bag.add_topic(bad, FLOAT64_MULTIARRAY)
        bag.add_topic('text', 'std_msgs/msg/String')
        with pytest.raises(BagError, match='cannot write a std_msgs/msg/Float64MultiArray'):
            bag.write_block('text', make_block())
        with pytest.raises(ValueError, match='timestamp_ns'):
            bag.write_raw('text', 'std_msgs/msg/String', -1, b'')
        # an encoding error leaves the writer usable
        with pytest.raises(ValueError, match='finite'):
            bag.write_speed(INPUT_SPEED_TOPIC, 1.0, NAN)
        bag.write_speed(INPUT_SPEED_TOPIC, 1.0, 1.0)
    with open_bag(tmp_path / 'bag') as reader:
        assert reader.message_count == 1
    with pytest.raises(BagError, match="unknown storage 'rosbag1'"):
        BagWriter(tmp_path / 'other', storage='rosbag1')
    with pytest.raises(ValueError, match='namespace'):
        BagWriter(tmp_path / 'other', namespace='rig1')
    assert not (tmp_path / 'other').exists()


# --------------------------------------------------------------------------- writer lifetime


@pytest.mark.parametrize('storage', STORAGES)
@pytest.mark.parametrize('exc_type', [RuntimeError, KeyboardInterrupt])
def test_exception_inside_context_still_leaves_an_openable_bag(tmp_path, storage, exc_type):
    path = tmp_path / 'bag'
    with pytest.raises(exc_type):
        with BagWriter(path, storage=storage) as bag:
            bag.write_block(VIBRATION_TOPIC, make_block(1.0, 0))
            bag.write_block(VIBRATION_TOPIC, make_block(1.1, 1))
            raise exc_type('boom')
    assert bag.closed and (path / 'metadata.yaml').is_file()
    with open_bag(path, require=(VIBRATION_TOPIC,)) as reader:
        assert [o.sequence for _, _, o in reader.decoded()] == [0, 1]


def test_close_is_idempotent_and_writes_after_close_fail(tmp_path):
    path = tmp_path / 'bag'
    bag = BagWriter(path)
    bag.write_block(VIBRATION_TOPIC, make_block())
    bag.close()
    bag.close()
    with bag:  # re-entering a closed writer and leaving it is harmless
        pass
    with pytest.raises(BagError, match='closed'):
        bag.write_block(VIBRATION_TOPIC, make_block())
    with pytest.raises(BagError, match='closed'):
        bag.add_topic('x', FLOAT64_MULTIARRAY)
    assert open_bag(path).message_count == 1


def test_forgotten_close_is_finalised_on_garbage_collection(tmp_path):
    path = tmp_path / 'bag'
    bag = BagWriter(path, storage='mcap')
    bag.write_block(VIBRATION_TOPIC, make_block())
    del bag
    gc.collect()
    with open_bag(path) as reader:
        assert reader.message_count == 1


def test_empty_bag_opens(tmp_path):
    for storage in STORAGES:
        with BagWriter(tmp_path / storage, storage=storage):
            pass
        with open_bag(tmp_path / storage) as reader:
            assert reader.topics() == {} and reader.message_count == 0
            assert reader.start_s is None and reader.duration_s == 0.0
            assert list(reader.decoded()) == []


def test_failed_finalisation_never_leaves_an_unopenable_bag(tmp_path):
    path = tmp_path / 'bag'
    bag = BagWriter(path)
    bag.write_block(VIBRATION_TOPIC, make_block())

    def broken_close():
        raise OSError(28, 'No space left on device')

    bag._writer.close = broken_close
    with pytest.raises(BagError) as excinfo:
        bag.close()
    assert_one_line_error(
        excinfo, path, 'could not finalise', 'No space left', f'moved to {path}.incomplete'
    )
    assert not path.exists() and (tmp_path / 'bag.incomplete').is_dir()
    bag.close()  # already finalised (unsuccessfully): nothing more happens

    # inside a with block the body's exception wins, the failure is attached as a note
    path2 = tmp_path / 'bag2'
    with pytest.raises(RuntimeError, match='body') as excinfo:
        with BagWriter(path2) as bag2:
            bag2._writer.close = broken_close
            raise RuntimeError('body')
    assert any('could not finalise' in note for note in excinfo.value.__notes__)
    assert not path2.exists()


def test_existing_output_path(tmp_path):
    path = write_sample_bag(tmp_path / 'bag')
    with pytest.raises(BagError) as excinfo:
        BagWriter(path)
    assert_one_line_error(excinfo, path, 'exists already', 'overwrite=True')
    assert open_bag(path).message_count == 4  # untouched

    with BagWriter(path, overwrite=True, storage='sqlite3') as bag:
        bag.write_speed(INPUT_SPEED_TOPIC, 1.0, 2.0)
    with open_bag(path) as reader:
        assert reader.storage == 'sqlite3' and reader.message_count == 1

    precious = tmp_path / 'results'
    precious.mkdir()
    (precious / 'notes.txt').write_text('keep me')
    with pytest.raises(BagError, match='refusing to overwrite: not a bag directory'):
        BagWriter(precious, overwrite=True)
    a_file = tmp_path / 'file.mcap'
    a_file.write_bytes(b'x')
    with pytest.raises(BagError, match='refusing to overwrite'):
        BagWriter(a_file, overwrite=True)
    assert (precious / 'notes.txt').read_text() == 'keep me' and a_file.exists()


# --------------------------------------------------------------------------- bad bags


@pytest.mark.parametrize('storage', STORAGES)
def test_truncated_storage_file(tmp_path, storage):
    path = tmp_path / 'bag'
    with BagWriter(path, storage=storage) as bag:
        for i in range(20):
            bag.write_block(VIBRATION_TOPIC, make_block(i * 0.1, i, n_samples=2000))
    file = storage_file(path)
    os.truncate(file, file.stat().st_size * 2 // 3)
    with pytest.raises(BagError) as excinfo:
        open_bag(path)
    assert_one_line_error(excinfo, path, 'truncated')


@pytest.mark.parametrize('storage', STORAGES)
def test_garbage_storage_file(tmp_path, storage):
    path = write_sample_bag(tmp_path / 'bag', storage)
    storage_file(path).write_bytes(os.urandom(4096))
    with pytest.raises(BagError) as excinfo:
        open_bag(path)
    assert_one_line_error(excinfo, path, 'corrupt')


@pytest.mark.parametrize('storage', STORAGES)
def test_missing_metadata_reads_the_storage_file(tmp_path, storage):
    path = write_sample_bag(tmp_path / 'bag', storage)
    with open_bag(path) as reader:
        expected = [(m.topic, m.timestamp_ns, m.raw) for m in reader.messages()]
    (path / 'metadata.yaml').unlink()
    with open_bag(path, require=(VIBRATION_TOPIC,)) as reader:
        assert not reader.has_metadata and reader.storage == storage
        assert [(m.topic, m.timestamp_ns, m.raw) for m in reader.messages()] == expected
        assert reader.topics()['/gearbox/vibration'].count == 2
        assert len(reader.messages()) == 4
    # a single storage file can be opened directly, too
    with open_bag(storage_file(path)) as reader:
        assert reader.message_count == 4
    # ... but not when it is ambiguous which file is the bag
    write_sample_bag(tmp_path / 'other', storage)
    os.replace(storage_file(tmp_path / 'other'), path / f'second{SUFFIX[storage]}')
    with pytest.raises(BagError) as excinfo:
        open_bag(path)
    assert_one_line_error(excinfo, path, 'no metadata.yaml and 2 storage files', 'reindex')


def test_missing_metadata_and_truncated_mcap(tmp_path):
    path = write_sample_bag(tmp_path / 'bag')
    (path / 'metadata.yaml').unlink()
    file = storage_file(path)
    os.truncate(file, file.stat().st_size - 10)
    with pytest.raises(BagError) as excinfo:
        open_bag(path)
    assert_one_line_error(excinfo, path, 'truncated MCAP')


def test_invalid_metadata_and_missing_storage_file(tmp_path):
    path = write_sample_bag(tmp_path / 'bag')
    (path / 'metadata.yaml').write_text('rosbag2_bagfile_information: [1, 2\n')
    with pytest.raises(BagError) as excinfo:
        open_bag(path)
    assert_one_line_error(excinfo, path, 'invalid metadata.yaml')
    (path / 'metadata.yaml').write_text('something: else\n')
    with pytest.raises(BagError, match='invalid metadata.yaml'):
        open_bag(path)

    path = write_sample_bag(tmp_path / 'bag2')
    storage_file(path).unlink()
    with pytest.raises(BagError) as excinfo:
        open_bag(path)
    assert_one_line_error(excinfo, path, 'missing')


def test_not_a_bag(tmp_path):
    empty = tmp_path / 'empty'
    empty.mkdir()
    with pytest.raises(BagError) as excinfo:
        open_bag(empty)
    assert_one_line_error(excinfo, empty, 'empty directory')

    with pytest.raises(BagError) as excinfo:
        open_bag(tmp_path / 'missing')
    assert_one_line_error(excinfo, tmp_path / 'missing', 'no such file')

    text = tmp_path / 'notes.txt'
    text.write_text('not a bag')
    with pytest.raises(BagError) as excinfo:
        open_bag(text)
    assert_one_line_error(excinfo, text, 'not a bag')

    other = tmp_path / 'other'
    other.mkdir()
    (other / 'data.csv').write_text('1,2\n')
    with pytest.raises(BagError) as excinfo:
        open_bag(other)
    assert_one_line_error(excinfo, other, 'not a rosbag2 bag')

    fake = tmp_path / 'fake.mcap'
    fake.write_bytes(b'\x00' * 100)
    with pytest.raises(BagError) as excinfo:
        open_bag(fake)
    assert_one_line_error(excinfo, fake, 'corrupt')
    assert isinstance(excinfo.value, ValueError)


def test_required_topics(tmp_path):
    path = tmp_path / 'chatter'
    string = TYPESTORE.types['std_msgs/msg/String']
    with BagWriter(path) as bag:
        for i in range(3):
            bag.write_raw(
                '/chatter',
                'std_msgs/msg/String',
                i,
                TYPESTORE.serialize_cdr(string(data=str(i)), 'std_msgs/msg/String'),
            )
    with pytest.raises(BagError) as excinfo:
        open_bag(path, require=(VIBRATION_TOPIC,))
    assert_one_line_error(
        excinfo,
        path,
        'no planetary_monitor topics',
        'gearbox/vibration',
        '/chatter [std_msgs/msg/String]',
    )
    assert open_bag(path).message_count == 3  # fine when nothing is required

    path = write_sample_bag(tmp_path / 'bag')
    with pytest.raises(BagError) as excinfo:
        open_bag(path, require=(VIBRATION_TOPIC, PREDICTED_MESH_TOPIC))
    assert_one_line_error(excinfo, path, 'missing required topic(s)', 'gearbox/predicted_mesh')

    path = tmp_path / 'wrong_type'
    with BagWriter(path) as bag:
        bag.write_speed(VIBRATION_TOPIC, 1.0, 2.0)
    with pytest.raises(BagError, match='has type sensor_msgs/msg/JointState, expected std_msgs'):
        open_bag(path, require=(VIBRATION_TOPIC,))

    path = tmp_path / 'no_messages'
    with BagWriter(path) as bag:
        bag.add_topic(VIBRATION_TOPIC, FLOAT64_MULTIARRAY)
    with pytest.raises(BagError, match='required topic /gearbox/vibration has no messages'):
        open_bag(path, require=(VIBRATION_TOPIC,))


# --------------------------------------------------------------------------- bad messages


def test_malformed_messages_are_reported_not_raised(tmp_path):
    path = tmp_path / 'bag'
    good = to_multiarray(make_block(1.0, 0), ROSBAGS)
    bad_layout = to_multiarray(make_block(2.0, 1), ROSBAGS)
    bad_layout.layout.data_offset = 0
    bad_level = to_diagnostic_array(3.0, all_levels()[:1], ROSBAGS)
    bad_level.status[0].level = 7
    with BagWriter(path) as bag:
        bag.write_raw(
            VIBRATION_TOPIC,
            FLOAT64_MULTIARRAY,
            1 * NS,
            TYPESTORE.serialize_cdr(good, FLOAT64_MULTIARRAY),
        )
        bag.write_raw(
            VIBRATION_TOPIC,
            FLOAT64_MULTIARRAY,
            2 * NS,
            TYPESTORE.serialize_cdr(bad_layout, FLOAT64_MULTIARRAY),
        )
        bag.write_raw(VIBRATION_TOPIC, FLOAT64_MULTIARRAY, 3 * NS, b'\x00\x01\x00\x00garbage')
        bag.write_raw(INPUT_SPEED_TOPIC, JOINT_STATE, 4 * NS, b'')
        bag.write_raw(
            DIAGNOSTICS_TOPIC,
            DIAGNOSTIC_ARRAY,
            5 * NS,
            TYPESTORE.serialize_cdr(bad_level, DIAGNOSTIC_ARRAY),
        )
        bag.write_block(VIBRATION_TOPIC, make_block(6.0, 3))
    with open_bag(path) as reader:
        items = list(reader.decoded())
        assert len(items) == 6
        assert items[0][2] == make_block(1.0, 0) and items[-1][2] == make_block(6.0, 3)
        errors = [obj for _, _, obj in items[1:5]]
        assert all(isinstance(e, DecodeError) for e in errors)
        assert not isinstance(errors[0], Exception)
        assert [(e.topic, e.timestamp_ns, e.msgtype) for e in errors] == [
            ('/gearbox/vibration', 2 * NS, FLOAT64_MULTIARRAY),
            ('/gearbox/vibration', 3 * NS, FLOAT64_MULTIARRAY),
            ('/gearbox/input_speed', 4 * NS, JOINT_STATE),
            ('/diagnostics', 5 * NS, DIAGNOSTIC_ARRAY),
        ]
        assert 'layout.data_offset must be 4' in errors[0].reason
        assert 'invalid CDR' in errors[1].reason and 'invalid CDR' in errors[2].reason
        assert 'invalid diagnostic level 7' in errors[3].reason
        assert all('\n' not in e.reason for e in errors)
        assert reader.decode_errors == {
            '/gearbox/vibration': 2,
            '/gearbox/input_speed': 1,
            '/diagnostics': 1,
        }


def test_joint_states_from_joint_state_broadcaster(tmp_path):
    path = tmp_path / 'bag'
    msg = ROSBAGS.JointState(
        header=ROSBAGS.Header(stamp=ROSBAGS.Time(sec=3, nanosec=0), frame_id=''),
        name=['wheel', 'motor_joint'],
        position=np.array([0.0, 1.0]),
        velocity=np.array([5.0, 104.7]),
        effort=np.array([]),
    )
    with BagWriter(path) as bag:
        bag.write_raw(
            '/joint_states', JOINT_STATE, 3 * NS, TYPESTORE.serialize_cdr(msg, JOINT_STATE)
        )
    with open_bag(path, require=('/joint_states',)) as reader:
        ((topic, _, speed),) = reader.decoded(['/joint_states'], joint='motor_joint')
    assert topic == '/joint_states' and speed == SpeedSample(3.0, 104.7)


# --------------------------------------------------------------------------- live (rclpy) CDR


@pytest.mark.parametrize('storage', STORAGES)
def test_rclpy_serialized_messages_through_write_raw(tmp_path, storage):
    rclpy_msgs = rclpy_types()
    block = SampleBlock(
        12.5,
        25600.0,
        7,
        157.08,
        ('ring_x', 'ring_y'),
        np.array([[0.1, 0.2, NAN], [-1.0, -2.0, -3.0]]),
    )
    statuses = all_levels()
    raw_block = serialize_message(to_multiarray(block, rclpy_msgs))
    raw_speed = serialize_message(to_joint_state(12.5, 157.08, 'input_shaft', rclpy_msgs))
    raw_diag = serialize_message(to_diagnostic_array(12.6, statuses, rclpy_msgs))
    assert isinstance(raw_block, bytes)
    path = tmp_path / 'live'
    with BagWriter(path, storage=storage) as bag:
        # receive times, as a recorder node would use
        bag.write_raw(VIBRATION_TOPIC, FLOAT64_MULTIARRAY, 12_600_000_000, raw_block)
        bag.write_raw(INPUT_SPEED_TOPIC, JOINT_STATE, 12_500_100_000, raw_speed)
        bag.write_raw(DIAGNOSTICS_TOPIC, DIAGNOSTIC_ARRAY, 12_600_100_000, raw_diag)
    with open_bag(path) as reader:
        items = list(reader.decoded())
        raws = {m.topic: m.raw for m in reader.messages()}
    assert items == [
        ('/gearbox/input_speed', 12_500_100_000, SpeedSample(12.5, 157.08)),
        ('/gearbox/vibration', 12_600_000_000, block),
        ('/diagnostics', 12_600_100_000, (12.6, statuses)),
    ]
    assert raws['/gearbox/vibration'] == raw_block  # stored byte for byte


def test_bags_written_by_bag_writer_deserialize_in_rclpy(tmp_path):
    path = write_sample_bag(tmp_path / 'bag')
    classes = {
        FLOAT64_MULTIARRAY: Float64MultiArray,
        JOINT_STATE: JointState,
        DIAGNOSTIC_ARRAY: DiagnosticArray,
    }
    with open_bag(path) as reader:
        decoded = {
            m.topic: deserialize_message(m.raw, classes[m.msgtype]) for m in reader.messages()
        }
    assert list(decoded['/gearbox/vibration'].data[:4]) == [1.1, 25600.0, 1.0, 157.0]
    assert decoded['/gearbox/input_speed'].name == ['input_shaft']
    assert [s.level for s in decoded['/diagnostics'].status] == [
        b'\x00',
        b'\x01',
        b'\x02',
        b'\x03',
    ]


# --------------------------------------------------------------------------- progress, summary


def test_length_hints_for_progress_bars(tmp_path):
    path = write_sample_bag(tmp_path / 'bag')
    with open_bag(path) as reader:
        messages = reader.messages()
        assert isinstance(messages, SizedIterator) and len(messages) == 4
        assert len(reader.messages([VIBRATION_TOPIC])) == reader.count([VIBRATION_TOPIC]) == 2
        assert len(reader.decoded([DIAGNOSTICS_TOPIC, INPUT_SPEED_TOPIC])) == 2
        bar = iter_with_progress(reader.decoded(), desc='bag', disable=True)
        assert bar.total == 4
        assert len(list(bar)) == 4
        assert len(list(iter_with_progress(iter([1, 2]), disable=True))) == 2


def test_bag_summary(tmp_path):
    path = write_sample_bag(tmp_path / 'bag', 'sqlite3')
    summary = bag_summary(path)
    json.dumps(summary)
    assert summary['storage'] == 'sqlite3' and summary['has_metadata'] is True
    assert summary['message_count'] == 4
    assert summary['start_s'] == 1.0 and summary['end_s'] == 1.2
    assert summary['duration_s'] == pytest.approx(0.2)
    assert list(summary['topics']) == sorted(summary['topics'])
    assert summary['topics']['/gearbox/vibration'] == {
        'type': FLOAT64_MULTIARRAY,
        'count': 2,
        'qos': [
            {
                'reliability': 'reliable',
                'durability': 'volatile',
                'history': 'keep_last',
                'depth': 20,
            }
        ],
    }
    with pytest.raises(BagError):
        bag_summary(tmp_path / 'nothing')


def test_storage_damage_found_while_reading_is_a_bag_error(tmp_path):
    path = tmp_path / 'bag'
    with BagWriter(path, storage='sqlite3') as bag:
        for i in range(20):
            bag.write_block(VIBRATION_TOPIC, make_block(i * 0.1, i, n_samples=2000))
    file = storage_file(path)
    data = bytearray(file.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 8192] = b'\xa5' * 8192  # clobber pages, keep the length
    file.write_bytes(bytes(data))
    with pytest.raises(BagError) as excinfo:
        with open_bag(path) as reader:
            for _ in reader.decoded():
                pass
    assert_one_line_error(excinfo, path, 'corrupt')
