"""Tests for planetary_monitor.io.wire_format (rclpy and rosbags message flavours)."""

import array
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, Header

import planetary_monitor.io.wire_format
from planetary_monitor.blocks import MAX_SEQUENCE, SampleBlock, SpeedSample
from planetary_monitor.errors import WireFormatError
from planetary_monitor.io.wire_format import (
    DIAGNOSTIC_ARRAY,
    FLOAT64_MULTIARRAY,
    JOINT_STATE,
    decode_cdr,
    encode_cdr,
    from_diagnostic_array,
    from_multiarray,
    rclpy_types,
    rosbags_types,
    speed_from_joint_state,
    stamp_to_time_fields,
    status_from_message,
    status_to_message,
    time_fields_to_stamp,
    to_diagnostic_array,
    to_joint_state,
    to_multiarray,
)
from planetary_monitor.status import CheckStatus, Level
from planetary_monitor.units import rad_s_to_rpm, rpm_to_rad_s

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
RCLPY = rclpy_types()
ROSBAGS = rosbags_types(TYPESTORE)
NAN = float('nan')

FAST = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def rosbags_cdr_round_trip(msg, typename):
    """Serialize a rosbags message to CDR and back."""
    return TYPESTORE.deserialize_cdr(TYPESTORE.serialize_cdr(msg, typename), typename)


def make_block(n_channels=2, n_samples=3, **overrides):
    fields = dict(
        stamp_s=10.25,
        sample_rate_hz=25600.0,
        sequence=42,
        input_speed_rad_s=157.0,
        channels=tuple(f'ch{i}' for i in range(n_channels)),
        samples=np.arange(n_channels * n_samples, dtype=float).reshape(n_channels, n_samples),
    )
    fields.update(overrides)
    return SampleBlock(**fields)


# --------------------------------------------------------------------------- strategies

channel_names = st.text(
    st.characters(
        codec='utf-8', exclude_characters=',', exclude_categories=('Cs', 'Cc', 'Zs', 'Zl', 'Zp')
    ),
    min_size=1,
    max_size=12,
)


@st.composite
def sample_blocks(draw, max_channels=12, max_samples=40):
    channels = tuple(draw(st.lists(channel_names, min_size=1, max_size=max_channels, unique=True)))
    n_samples = draw(st.integers(1, max_samples))
    samples = draw(
        hnp.arrays(np.float64, (len(channels), n_samples), elements=st.floats(width=64))
    )
    return SampleBlock(
        stamp_s=draw(st.floats(min_value=0.0, max_value=1e12)),
        sample_rate_hz=draw(st.floats(min_value=0.0, exclude_min=True, allow_infinity=False)),
        sequence=draw(st.integers(0, MAX_SEQUENCE)),
        input_speed_rad_s=draw(
            st.one_of(st.just(NAN), st.floats(allow_nan=False, allow_infinity=False))
        ),
        channels=channels,
        samples=samples,
    )


# --------------------------------------------------------------------------- import hygiene


def test_core_imports_without_ros():
    code = (
        'import sys, planetary_monitor.io.wire_format, planetary_monitor.status; '
        'bad = [m for m in ("rclpy", "std_msgs", "sensor_msgs", "diagnostic_msgs", '
        '"rosbags") if m in sys.modules]; print(*bad); sys.exit(bool(bad))'
    )
    package_root = Path(planetary_monitor.io.wire_format.__file__).resolve().parents[2]
    result = subprocess.run(
        [sys.executable, '-c', code], capture_output=True, text=True, check=False, cwd=package_root
    )
    assert result.returncode == 0, result.stdout + result.stderr


# --------------------------------------------------------------------------- units


def test_rpm_rad_s_conversions():
    assert rpm_to_rad_s(60.0) == pytest.approx(2 * math.pi)
    assert rad_s_to_rpm(2 * math.pi) == pytest.approx(60.0)
    rpm = np.array([0.0, 1500.0, -3000.0])
    np.testing.assert_allclose(rad_s_to_rpm(rpm_to_rad_s(rpm)), rpm)


# --------------------------------------------------------------------------- SampleBlock


def test_block_properties():
    block = make_block(n_channels=3, n_samples=4, stamp_s=2.0, sample_rate_hz=8.0)
    assert (block.n_channels, block.n_samples) == (3, 4)
    assert block.duration_s == 0.5
    assert block.end_stamp_s == 2.5
    np.testing.assert_array_equal(block.times_s(), [2.0, 2.125, 2.25, 2.375])
    np.testing.assert_array_equal(block.channel('ch1'), [4.0, 5.0, 6.0, 7.0])
    with pytest.raises(KeyError, match="no channel 'nope'"):
        block.channel('nope')


def test_block_samples_are_a_read_only_copy():
    samples = np.zeros((1, 3))
    block = make_block(n_channels=1, samples=samples)
    samples[0, 0] = 99.0
    assert block.samples[0, 0] == 0.0
    with pytest.raises(ValueError):
        block.samples[0, 0] = 1.0


def test_block_equality_treats_nan_as_equal():
    a = make_block(input_speed_rad_s=NAN, samples=np.array([[NAN, 1, 2], [3, 4, NAN]]))
    b = make_block(input_speed_rad_s=NAN, samples=np.array([[NAN, 1, 2], [3, 4, NAN]]))
    assert a == b
    assert a != make_block(input_speed_rad_s=NAN)


@pytest.mark.parametrize(
    'overrides, match',
    [
        ({'stamp_s': NAN}, 'stamp_s must be finite'),
        ({'stamp_s': -1.0}, 'stamp_s must be finite and >= 0'),
        ({'sample_rate_hz': 0.0}, 'sample_rate_hz must be finite and > 0'),
        ({'sample_rate_hz': math.inf}, 'sample_rate_hz must be finite and > 0'),
        ({'sequence': -1}, r'sequence must be in \[0, 2\*\*53\)'),
        ({'sequence': 2**53}, r'sequence must be in \[0, 2\*\*53\)'),
        ({'sequence': 1.0}, 'sequence must be an integer'),
        ({'sequence': True}, 'sequence must be an integer'),
        ({'input_speed_rad_s': -math.inf}, 'input_speed_rad_s must be finite or NaN'),
        ({'channels': 'ch0,ch1'}, 'not a single str'),
        ({'channels': ()}, 'at least one channel'),
        ({'channels': ('a,b', 'c')}, "'a,b' contains a comma"),
        ({'channels': ('a', 'a')}, 'duplicated channel name'),
        ({'channels': ('a', '')}, 'channel name #1 is empty'),
        ({'channels': ('a', ' b')}, 'leading/trailing whitespace'),
        ({'samples': np.zeros((3, 3))}, r'samples must have shape \(2 channels'),
        ({'samples': np.zeros((2, 0))}, r'samples must have shape \(2 channels, >= 1 samples\)'),
        ({'samples': np.zeros(6)}, 'samples must have shape'),
        ({'samples': [['x', 'y', 'z']] * 2}, 'not a float64 array'),
    ],
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_block_rejects_invalid_fields(overrides, match):
    with pytest.raises(WireFormatError, match=match):
        make_block(**overrides)


# --------------------------------------------------------------------------- encoding layout


def test_layout_is_the_documented_example():
    """The 2-channel, 3-sample example written out in docs/wire_format.md."""
    block = SampleBlock(
        stamp_s=12.5,
        sample_rate_hz=25600.0,
        sequence=7,
        input_speed_rad_s=157.08,
        channels=('ring_x', 'ring_y'),
        samples=np.array([[0.10, 0.20, 0.30], [-1.0, -2.0, -3.0]]),
    )
    for msg_types in (RCLPY, ROSBAGS):
        msg = to_multiarray(block, msg_types)
        assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [
            ('ring_x,ring_y', 2, 6),
            ('sample', 3, 3),
        ]
        assert msg.layout.data_offset == 4
        assert list(msg.data) == [12.5, 25600.0, 7.0, 157.08, 0.10, 0.20, 0.30, -1.0, -2.0, -3.0]


def test_rclpy_data_is_an_array_array_and_rosbags_data_an_ndarray():
    assert isinstance(to_multiarray(make_block(), RCLPY).data, array.array)
    data = to_multiarray(make_block(), ROSBAGS).data
    assert isinstance(data, np.ndarray) and data.dtype == np.float64


# --------------------------------------------------------------------------- round trips


@FAST
@given(sample_blocks())
def test_round_trip_rclpy(block):
    assert from_multiarray(to_multiarray(block, RCLPY)) == block


@FAST
@given(sample_blocks())
def test_round_trip_rosbags_cdr(block):
    assert from_multiarray(to_multiarray(block, ROSBAGS)) == block
    msg = rosbags_cdr_round_trip(to_multiarray(block, ROSBAGS), FLOAT64_MULTIARRAY)
    assert from_multiarray(msg) == block
    assert decode_cdr(encode_cdr(block, TYPESTORE), TYPESTORE) == block


@pytest.mark.parametrize('n_channels, n_samples', [(1, 1), (1, 7), (64, 2), (3, 2560), (3, 25600)])
def test_round_trip_shapes_across_flavours(n_channels, n_samples):
    rng = np.random.default_rng(n_channels * n_samples)
    samples = rng.normal(size=(n_channels, n_samples))
    samples[0, ::5] = NAN
    block = make_block(n_channels=n_channels, n_samples=n_samples, samples=samples)
    # rclpy-serialized bytes are read by rosbags and vice versa.
    raw = serialize_message(to_multiarray(block, RCLPY))
    assert decode_cdr(raw, TYPESTORE) == block
    assert (
        from_multiarray(deserialize_message(encode_cdr(block, TYPESTORE), Float64MultiArray))
        == block
    )


def test_nan_samples_and_unknown_speed_pass_through():
    samples = np.full((2, 3), NAN)
    block = from_multiarray(
        to_multiarray(make_block(samples=samples, input_speed_rad_s=NAN), RCLPY)
    )
    assert np.isnan(block.samples).all()
    assert math.isnan(block.input_speed_rad_s)


def test_decode_accepts_plain_python_sequences():
    msg = SimpleNamespace(
        layout=SimpleNamespace(
            dim=[
                SimpleNamespace(label='a', size=1, stride=2),
                SimpleNamespace(label='sample', size=2, stride=2),
            ],
            data_offset=4,
        ),
        data=[1, 100, 3, NAN, 5, 6],
    )
    block = from_multiarray(msg)
    assert (block.stamp_s, block.sample_rate_hz, block.sequence) == (1.0, 100.0, 3)
    np.testing.assert_array_equal(block.samples, [[5.0, 6.0]])


# --------------------------------------------------------------------------- rejections


def valid_fields():
    """Fields of a valid 2-channel x 3-sample block message, as plain objects."""
    return dict(
        labels=['a,b', 'sample'],
        sizes=[2, 3],
        strides=[6, 3],
        data_offset=4,
        data=[1.0, 100.0, 5.0, NAN, 1, 2, 3, 4, 5, 6],
    )


def fake_msg(labels, sizes, strides, data_offset, data):
    dims = [
        SimpleNamespace(label=lab, size=size, stride=stride)
        for lab, size, stride in zip(labels, sizes, strides)
    ]
    return SimpleNamespace(layout=SimpleNamespace(dim=dims, data_offset=data_offset), data=data)


def header_data(stamp=1.0, rate=100.0, sequence=5.0, speed=NAN):
    return [stamp, rate, sequence, speed, 1, 2, 3, 4, 5, 6]


REJECTIONS = {
    'one dim': (dict(labels=['a,b'], sizes=[2], strides=[6]), 'must have 2 dimensions'),
    'three dims': (
        dict(labels=['a,b', 'sample', 'x'], sizes=[2, 3, 1], strides=[6, 3, 1]),
        'must have 2 dimensions',
    ),
    'sample label': (dict(labels=['a,b', 'samples']), r"dim\[1\]\.label must be 'sample'"),
    'empty channel label': (
        dict(labels=['', 'sample']),
        r'dim\[0\]\.label \(channel names\) is empty',
    ),
    'non-str label': (dict(labels=[7, 'sample']), r'dim\[0\]\.label .* must be a str'),
    'empty channel name': (dict(labels=['a,', 'sample']), 'channel name #1 is empty'),
    'duplicated channel': (dict(labels=['a,a', 'sample']), 'duplicated channel name'),
    'whitespace channel': (dict(labels=['a, b', 'sample']), 'leading/trailing whitespace'),
    'channel count': (
        dict(sizes=[3, 3], strides=[9, 3]),
        r'dim\[0\]\.size is 3 but .* names 2 channel',
    ),
    'zero samples': (dict(sizes=[2, 0], strides=[0, 0]), r'dim\[1\]\.size .* must be >= 1'),
    'float size': (dict(sizes=[2, 3.0]), r'dim\[1\]\.size must be an integer'),
    'sample stride': (dict(strides=[6, 1]), r'dim\[1\]\.stride must equal .* \(3\), got 1'),
    'channel stride': (dict(strides=[3, 3]), r'dim\[0\]\.stride must equal .* \(6\), got 3'),
    'data offset': (dict(data_offset=0), 'data_offset must be 4'),
    'data too short': (dict(data=[1.0, 100.0, 5.0, NAN, 1, 2]), 'data length is 6, expected 10'),
    'data too long': (dict(data=[0.0] * 11), 'data length is 11, expected 10'),
    'data text': (dict(data=['x'] * 10), '1-D numeric sequence'),
    'data 2-D': (dict(data=[[0.0] * 10]), '1-D numeric sequence'),
    'data ragged': (dict(data=[[0.0], [1.0, 2.0]]), 'numeric'),
    'data none': (dict(data=None), '1-D numeric sequence'),
    'fractional sequence': (dict(data=header_data(sequence=1.5)), 'sequence'),
    'negative sequence': (dict(data=header_data(sequence=-1.0)), 'sequence'),
    'nan sequence': (dict(data=header_data(sequence=NAN)), 'sequence'),
    'huge sequence': (dict(data=header_data(sequence=2.0**53)), 'sequence'),
    'zero rate': (dict(data=header_data(rate=0.0)), 'sample_rate_hz must be finite and > 0'),
    'negative rate': (dict(data=header_data(rate=-5.0)), 'sample_rate_hz'),
    'nan rate': (dict(data=header_data(rate=NAN)), 'sample_rate_hz'),
    'inf rate': (dict(data=header_data(rate=math.inf)), 'sample_rate_hz'),
    'nan stamp': (dict(data=header_data(stamp=NAN)), 'stamp_s must be finite'),
    'inf stamp': (dict(data=header_data(stamp=math.inf)), 'stamp_s must be finite'),
    'negative stamp': (dict(data=header_data(stamp=-0.5)), 'stamp_s must be finite and >= 0'),
    'inf speed': (dict(data=header_data(speed=math.inf)), 'input_speed_rad_s'),
}


@pytest.mark.parametrize('changes, match', REJECTIONS.values(), ids=REJECTIONS.keys())
def test_from_multiarray_rejects(changes, match):
    fields = valid_fields()
    fields.update(changes)
    with pytest.raises(WireFormatError, match=match):
        from_multiarray(fake_msg(**fields))


def test_valid_fields_helper_is_valid():
    assert from_multiarray(fake_msg(**valid_fields())).channels == ('a', 'b')


@pytest.mark.parametrize(
    'msg, match',
    [
        (SimpleNamespace(data=[]), "Float64MultiArray has no field 'layout'"),
        (
            SimpleNamespace(layout=SimpleNamespace(dim=[], data_offset=4)),
            "Float64MultiArray has no field 'data'",
        ),
        (
            SimpleNamespace(layout=SimpleNamespace(dim=None, data_offset=4), data=[]),
            'layout.dim must be a sequence',
        ),
        (
            SimpleNamespace(layout=SimpleNamespace(dim=[1, 2], data_offset=4), data=[]),
            r"layout.dim\[0\] has no field 'label'",
        ),
        (None, "has no field 'layout'"),
    ],
    ids=['no layout', 'no data', 'dim not a sequence', 'dim entries', 'none'],
)
def test_from_multiarray_rejects_malformed_structure(msg, match):
    with pytest.raises(WireFormatError, match=match):
        from_multiarray(msg)


@pytest.mark.parametrize('msg_types', [RCLPY, ROSBAGS], ids=['rclpy', 'rosbags'])
def test_real_messages_with_breaches_are_rejected(msg_types):
    msg = to_multiarray(make_block(), msg_types)
    msg.layout.data_offset = 0
    with pytest.raises(WireFormatError, match='data_offset must be 4'):
        from_multiarray(msg)
    msg = to_multiarray(make_block(), msg_types)
    msg.layout.dim[1].label = 'time'
    with pytest.raises(WireFormatError, match="must be 'sample', got 'time'"):
        from_multiarray(msg)


def test_decode_cdr_rejects_garbage_bytes():
    with pytest.raises(WireFormatError, match='invalid CDR'):
        decode_cdr(b'\x00\x01\x00\x00\xff\xff\xff\xff', TYPESTORE)


garbage_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 12),
    st.integers(),
    st.floats(),
    st.text(max_size=6),
    st.sampled_from(['a', 'a,b', 'sample', 'a,a', ',', ' a']),
    st.lists(st.integers(0, 3), max_size=3),
)
garbage_data = st.one_of(
    garbage_scalars,
    st.lists(st.floats(), min_size=0, max_size=16),
    st.lists(garbage_scalars, max_size=12),
    hnp.arrays(hnp.scalar_dtypes(), hnp.array_shapes(min_dims=0, max_dims=2, max_side=12)),
)


@st.composite
def garbage_messages(draw):
    dims = draw(
        st.one_of(
            garbage_scalars,
            st.lists(
                st.builds(
                    SimpleNamespace,
                    label=garbage_scalars,
                    size=garbage_scalars,
                    stride=garbage_scalars,
                ),
                max_size=3,
            ),
            st.lists(garbage_scalars, max_size=3),
        )
    )
    layout = draw(
        st.one_of(
            garbage_scalars,
            st.builds(SimpleNamespace, dim=st.just(dims), data_offset=garbage_scalars),
        )
    )
    return draw(
        st.one_of(
            garbage_scalars, st.builds(SimpleNamespace, layout=st.just(layout), data=garbage_data)
        )
    )


@st.composite
def near_valid_messages(draw):
    """Mostly valid layouts with a few fields perturbed, to reach the deep checks."""
    fields = valid_fields()
    header = [draw(st.one_of(st.just(valid), st.floats())) for valid in (1.0, 100.0, 5.0, NAN)]
    n_samples = draw(st.one_of(st.just(6), st.integers(0, 10)))
    fields['data'] = header + draw(st.lists(st.floats(), min_size=n_samples, max_size=n_samples))
    if draw(st.booleans()):
        fields['data'] = np.array(fields['data'])
    for key in draw(st.sets(st.sampled_from(['labels', 'sizes', 'strides', 'data_offset']))):
        fields[key] = draw(
            st.lists(garbage_scalars, min_size=2, max_size=2)
            if key != 'data_offset'
            else garbage_scalars
        )
    return fake_msg(**fields)


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.one_of(garbage_messages(), near_valid_messages()))
def test_from_multiarray_never_crashes_on_garbage(msg):
    try:
        block = from_multiarray(msg)
    except WireFormatError:
        return
    assert isinstance(block, SampleBlock)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=120))
def test_decode_cdr_never_crashes_on_garbage_bytes(raw):
    try:
        decode_cdr(raw, TYPESTORE)
    except WireFormatError:
        pass


# --------------------------------------------------------------------------- JointState


def rclpy_joint_state(names, velocities, sec=3, nanosec=250_000_000):
    return JointState(
        header=Header(stamp=Time(sec=sec, nanosec=nanosec)), name=names, velocity=velocities
    )


def rosbags_joint_state(names, velocities, sec=3, nanosec=250_000_000):
    types = TYPESTORE.types
    msg = types[JOINT_STATE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=''
        ),
        name=names,
        position=np.empty(0),
        velocity=np.array(velocities, dtype=float),
        effort=np.empty(0),
    )
    return rosbags_cdr_round_trip(msg, JOINT_STATE)


JOINT_STATE_FLAVOURS = pytest.mark.parametrize(
    'make_joint_state', [rclpy_joint_state, rosbags_joint_state], ids=['rclpy', 'rosbags']
)


@JOINT_STATE_FLAVOURS
def test_speed_found_among_other_joints(make_joint_state):
    msg = make_joint_state(['sun', 'input_shaft', 'carrier'], [1.0, 157.5, -2.0])
    assert speed_from_joint_state(msg) == SpeedSample(3.25, 157.5)
    assert speed_from_joint_state(msg, 'carrier') == SpeedSample(3.25, -2.0)


@JOINT_STATE_FLAVOURS
def test_speed_absent_joint(make_joint_state):
    with pytest.raises(WireFormatError, match=r"joint 'input_shaft' not found .*'sun'"):
        speed_from_joint_state(make_joint_state(['sun'], [1.0]))


@JOINT_STATE_FLAVOURS
@pytest.mark.parametrize('bad', [NAN, math.inf, -math.inf])
def test_speed_non_finite_velocity(make_joint_state, bad):
    with pytest.raises(WireFormatError, match="velocity of joint 'input_shaft' is not finite"):
        speed_from_joint_state(make_joint_state(['input_shaft'], [bad]))


@JOINT_STATE_FLAVOURS
def test_speed_missing_velocity(make_joint_state):
    with pytest.raises(WireFormatError, match='JointState.velocity is empty'):
        speed_from_joint_state(make_joint_state(['input_shaft'], []))


@JOINT_STATE_FLAVOURS
def test_speed_velocity_length_mismatch(make_joint_state):
    with pytest.raises(WireFormatError, match='velocity has 1 entries but JointState.name has 2'):
        speed_from_joint_state(make_joint_state(['sun', 'input_shaft'], [1.0]))


@JOINT_STATE_FLAVOURS
def test_speed_duplicated_joint(make_joint_state):
    with pytest.raises(WireFormatError, match="'input_shaft' appears 2 times"):
        speed_from_joint_state(make_joint_state(['input_shaft'] * 2, [1.0, 2.0]))


def test_speed_negative_stamp_rejected():
    msg = rosbags_joint_state(['input_shaft'], [1.0], sec=-1, nanosec=0)
    with pytest.raises(WireFormatError, match='Time.sec must be >= 0'):
        speed_from_joint_state(msg)


@pytest.mark.parametrize('msg_types', [RCLPY, ROSBAGS], ids=['rclpy', 'rosbags'])
def test_to_joint_state_round_trip(msg_types):
    msg = to_joint_state(12.5, 314.0, 'input_shaft', msg_types)
    assert list(msg.name) == ['input_shaft']
    assert len(msg.position) == 0 and len(msg.effort) == 0
    if not msg_types.is_rclpy:
        msg = rosbags_cdr_round_trip(msg, JOINT_STATE)
    assert speed_from_joint_state(msg, 'input_shaft') == SpeedSample(12.5, 314.0)


def test_to_joint_state_rejects_non_finite_speed():
    with pytest.raises(WireFormatError, match='speed_rad_s must be finite'):
        to_joint_state(1.0, NAN, 'input_shaft', RCLPY)


# --------------------------------------------------------------------------- time stamps


@pytest.mark.parametrize(
    'stamp, fields',
    [
        (0.0, (0, 0)),
        (1.5, (1, 500_000_000)),
        (0.1, (0, 100_000_000)),
        (1e-9, (0, 1)),
        (0.9999999999, (1, 0)),
        (41.9999999996, (42, 0)),
        (2**31 - 1 + 0.25, (2**31 - 1, 250_000_000)),
    ],
)
def test_stamp_to_time_fields(stamp, fields):
    assert stamp_to_time_fields(stamp) == fields


@pytest.mark.parametrize(
    'stamp, match',
    [
        (-1e-12, 'finite and >= 0'),
        (NAN, 'finite'),
        (math.inf, 'finite'),
        (2.0**31, 'overflows'),
        ('1.0', 'must be a real number'),
    ],
)
def test_stamp_to_time_fields_rejects(stamp, match):
    with pytest.raises(WireFormatError, match=match):
        stamp_to_time_fields(stamp)


@pytest.mark.parametrize(
    'sec, nanosec, match',
    [
        (-1, 0, 'Time.sec must be >= 0'),
        (0, 1_000_000_000, r'nanosec must be in \[0, 1e9\)'),
        (0, -1, 'nanosec must be in'),
        (1.5, 0, 'Time.sec must be an integer'),
    ],
)
def test_time_fields_to_stamp_rejects(sec, nanosec, match):
    with pytest.raises(WireFormatError, match=match):
        time_fields_to_stamp(sec, nanosec)


@settings(max_examples=200, deadline=None)
@given(st.floats(min_value=0.0, max_value=2.0**31 - 1))
def test_stamp_round_trip_within_a_nanosecond(stamp):
    sec, nanosec = stamp_to_time_fields(stamp)
    assert 0 <= nanosec < 1_000_000_000
    assert abs(time_fields_to_stamp(sec, nanosec) - stamp) <= 0.5e-9 + 2 * math.ulp(stamp)


# --------------------------------------------------------------------------- diagnostics

STATUSES = [
    CheckStatus.make(
        'planetary_monitor: speed consistency',
        Level.OK,
        'ok',
        'gearbox_1',
        {'speed error [%]': 0.123456789},
        samples=2560,
    ),
    CheckStatus.make('planetary_monitor: data quality', Level.WARN, 'NaN samples', 'gearbox_1'),
    CheckStatus.make(
        'planetary_monitor: spectral match',
        Level.ERROR,
        'sideband 3× model',
        'gearbox_1',
        {'ratio': 3.0},
    ),
    CheckStatus.make('planetary_monitor: input speed', Level.STALE, 'no data', ''),
]


def test_diagnostics_round_trip_rclpy_bytes_level():
    msg = to_diagnostic_array(100.25, STATUSES, RCLPY)
    assert [s.level for s in msg.status] == [b'\x00', b'\x01', b'\x02', b'\x03']
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (100, 250_000_000)
    assert from_diagnostic_array(msg) == (100.25, STATUSES)
    again = deserialize_message(serialize_message(msg), DiagnosticArray)
    assert from_diagnostic_array(again) == (100.25, STATUSES)


def test_diagnostics_round_trip_rosbags_int_level():
    msg = to_diagnostic_array(100.25, STATUSES, ROSBAGS)
    assert [s.level for s in msg.status] == [0, 1, 2, 3]
    assert from_diagnostic_array(rosbags_cdr_round_trip(msg, DIAGNOSTIC_ARRAY)) == (
        100.25,
        STATUSES,
    )


def test_diagnostics_cross_flavour():
    raw = serialize_message(to_diagnostic_array(7.5, STATUSES, RCLPY))
    assert from_diagnostic_array(TYPESTORE.deserialize_cdr(raw, DIAGNOSTIC_ARRAY)) == (
        7.5,
        STATUSES,
    )


def test_empty_diagnostic_array():
    assert from_diagnostic_array(to_diagnostic_array(0.0, [], RCLPY)) == (0.0, [])


@FAST
@given(
    st.text(),
    st.sampled_from(list(Level)),
    st.text(),
    st.text(),
    st.lists(st.tuples(st.text(), st.text()), max_size=4),
)
def test_status_round_trip_property(name, level, message, hardware_id, values):
    status = CheckStatus(name, level, message, hardware_id, tuple(values))
    assert status_from_message(status_to_message(status, RCLPY)) == status
    raw = TYPESTORE.serialize_cdr(
        status_to_message(status, ROSBAGS), 'diagnostic_msgs/msg/DiagnosticStatus'
    )
    msg = TYPESTORE.deserialize_cdr(raw, 'diagnostic_msgs/msg/DiagnosticStatus')
    assert status_from_message(msg) == status


@pytest.mark.parametrize('level', [b'\x07', 9, b'', 'BAD'])
def test_status_from_message_rejects_bad_level(level):
    msg = SimpleNamespace(level=level, name='n', message='m', hardware_id='h', values=[])
    with pytest.raises(WireFormatError, match='DiagnosticStatus.level'):
        status_from_message(msg)


def test_status_from_message_rejects_malformed_fields():
    with pytest.raises(WireFormatError, match='DiagnosticStatus.message must be a str'):
        status_from_message(
            SimpleNamespace(level=0, name='n', message=None, hardware_id='h', values=[])
        )
    with pytest.raises(WireFormatError, match="KeyValue has no field 'value'"):
        status_from_message(
            SimpleNamespace(
                level=0, name='n', message='m', hardware_id='h', values=[SimpleNamespace(key='k')]
            )
        )
    with pytest.raises(WireFormatError, match="DiagnosticStatus has no field 'hardware_id'"):
        status_from_message(SimpleNamespace(level=0, name='n', message='m', values=[]))
