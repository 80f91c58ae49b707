"""Wire-format codec for planetary_monitor topics (ROS-free core).

This module encodes and decodes the project's message convention (see
``docs/wire_format.md``) without importing rclpy or any message package at
module level.  Decoding is duck-typed and works on both rclpy message objects
and rosbags message dataclasses; encoding takes the message classes as a
:class:`MessageTypes` namespace, built by :func:`rclpy_types` or
:func:`rosbags_types`.

Convention summary:

* ``gearbox/input_speed`` -- ``sensor_msgs/msg/JointState``; the ``velocity``
  [rad/s] of the joint named by parameter ``input_joint`` (default
  ``input_shaft``), time = ``header.stamp``.
* ``gearbox/vibration`` [m/s^2] and ``gearbox/predicted_mesh`` [m] --
  ``std_msgs/msg/Float64MultiArray`` sample blocks: ``layout.dim[0]`` =
  channels (label = comma-separated channel names), ``layout.dim[1]`` =
  samples (label ``sample``), ``layout.data_offset = 4``; ``data`` =
  ``[stamp_s, sample_rate_hz, sequence, input_speed_rad_s]`` followed by the
  samples, channel-major.
* ``/diagnostics`` -- ``diagnostic_msgs/msg/DiagnosticArray``.

Every malformed incoming message is rejected with :class:`WireFormatError`
(a ``ValueError``) whose text names the problem; NaN samples are not a codec
error and pass through unchanged.
"""

from __future__ import annotations

import array
import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from planetary_monitor.blocks import MAX_SEQUENCE, SampleBlock, SpeedSample
from planetary_monitor.blocks import integer as _integer
from planetary_monitor.blocks import real as _real
from planetary_monitor.blocks import validate_channel_names as _validate_channel_names
from planetary_monitor.docstrings import fill_doc
from planetary_monitor.errors import WireFormatError
from planetary_monitor.status import CheckStatus, Level
from planetary_monitor.units import rad_s_to_rpm, rpm_to_rad_s

__all__ = [
    'BLOCK_HEADER_LENGTH',
    'DEFAULT_INPUT_JOINT',
    'DIAGNOSTICS_TOPIC',
    'INDICATORS_TOPIC',
    'DIAGNOSTIC_ARRAY',
    'FLOAT64_MULTIARRAY',
    'INPUT_SPEED_TOPIC',
    'JOINT_STATE',
    'MAX_SEQUENCE',
    'PREDICTED_MESH_TOPIC',
    'SAMPLE_DIM_LABEL',
    'VIBRATION_TOPIC',
    'MessageTypes',
    'SampleBlock',
    'SpeedSample',
    'WireFormatError',
    'decode_cdr',
    'encode_cdr',
    'from_diagnostic_array',
    'from_multiarray',
    'rad_s_to_rpm',
    'rclpy_types',
    'rosbags_types',
    'rpm_to_rad_s',
    'speed_from_joint_state',
    'stamp_to_time_fields',
    'status_from_message',
    'status_to_message',
    'time_fields_to_stamp',
    'to_diagnostic_array',
    'to_joint_state',
    'to_multiarray',
]

# --------------------------------------------------------------------------- constants

VIBRATION_TOPIC = 'gearbox/vibration'
"""Measured vibration sample blocks, m/s^2."""
PREDICTED_MESH_TOPIC = 'gearbox/predicted_mesh'
"""Predicted mesh deflection sample blocks, m."""
INPUT_SPEED_TOPIC = 'gearbox/input_speed'
"""Input shaft speed as ``sensor_msgs/msg/JointState`` velocity, rad/s."""
DIAGNOSTICS_TOPIC = '/diagnostics'
"""Condition-monitoring results as ``diagnostic_msgs/msg/DiagnosticArray``."""
INDICATORS_TOPIC = 'gearbox/indicators'
"""Condition-indicator trend, one ``diagnostic_msgs/msg/DiagnosticArray`` per analysis window
(one status ``planetary_monitor: indicators``; docs/wire_format.md)."""

FLOAT64_MULTIARRAY = 'std_msgs/msg/Float64MultiArray'
JOINT_STATE = 'sensor_msgs/msg/JointState'
DIAGNOSTIC_ARRAY = 'diagnostic_msgs/msg/DiagnosticArray'

DEFAULT_INPUT_JOINT = 'input_shaft'
"""Default value of the ``input_joint`` parameter (joint carrying the input speed)."""
BLOCK_HEADER_LENGTH = 4
"""``layout.data_offset``: header values before the samples in ``data``."""
SAMPLE_DIM_LABEL = 'sample'
"""Required label of ``layout.dim[1]``."""

_INT32_MAX = 2**31 - 1
_NS_PER_S = 1_000_000_000


#: numpydoc fragments of the message builders (see
#: :func:`~planetary_monitor.docstrings.fill_doc`).
_DOC = {
    'msg_types': """\
msg_types : MessageTypes
    Message classes, from :func:`rclpy_types` or :func:`rosbags_types`: rclpy's or
    rosbags' flavour of the message built.""",
    'frame_id': """\
frame_id : str, optional
    ``header.frame_id``.""",
}


# --------------------------------------------------------------------------- message classes


@dataclass(frozen=True)
class MessageTypes:
    """Message classes used to *build* messages, plus the flavour flag.

    Attribute names follow the ROS type names.  ``is_rclpy`` selects the two
    representation differences between the flavours:

    * ``DiagnosticStatus.level``: rclpy's ``byte`` field takes ``bytes``
      (``bytes([level])``; an ``int`` is silently mis-serialized unless
      ``ROS_PYTHON_CHECK_FIELDS=1``), rosbags takes ``int``;
    * float64 sequences: rclpy takes ``array.array('d')`` (copied with a
      memcpy; a numpy array would be converted element by element), rosbags
      takes a float64 ``numpy.ndarray``.

    Attributes
    ----------
    Float64MultiArray, MultiArrayLayout, MultiArrayDimension : type
        ``std_msgs/msg`` classes of the sample blocks.
    JointState : type
        ``sensor_msgs/msg/JointState`` (the input speed).
    Header : type
        ``std_msgs/msg/Header``.
    Time : type
        ``builtin_interfaces/msg/Time``.
    DiagnosticArray, DiagnosticStatus, KeyValue : type
        ``diagnostic_msgs/msg`` classes of the statuses.
    is_rclpy : bool
        True for rclpy's classes, False for a rosbags typestore's.
    """

    Float64MultiArray: type
    MultiArrayLayout: type
    MultiArrayDimension: type
    JointState: type
    Header: type
    Time: type
    DiagnosticArray: type
    DiagnosticStatus: type
    KeyValue: type
    is_rclpy: bool


@functools.cache
def rclpy_types() -> MessageTypes:
    """Return the rclpy message classes (imported lazily; ``rclpy.init()`` is not needed).

    The ROS message packages are imported here, when messages are built, and nowhere at module
    level: the codec (and the whole core) imports and runs without ROS 2.

    Returns
    -------
    MessageTypes
        rclpy's classes, ``is_rclpy=True`` (one object, cached).

    Raises
    ------
    ImportError
        When the ROS 2 message packages are not installed.
    """
    from builtin_interfaces.msg import Time  # noqa: PLC0415 - ROS only when messages are built
    from diagnostic_msgs.msg import (  # noqa: PLC0415 - ROS only when messages are built
        DiagnosticArray,
        DiagnosticStatus,
        KeyValue,
    )
    from sensor_msgs.msg import JointState  # noqa: PLC0415 - ROS only when messages are built
    from std_msgs.msg import (  # noqa: PLC0415 - ROS only when messages are built
        Float64MultiArray,
        Header,
        MultiArrayDimension,
        MultiArrayLayout,
    )

    return MessageTypes(
        Float64MultiArray=Float64MultiArray,
        MultiArrayLayout=MultiArrayLayout,
        MultiArrayDimension=MultiArrayDimension,
        JointState=JointState,
        Header=Header,
        Time=Time,
        DiagnosticArray=DiagnosticArray,
        DiagnosticStatus=DiagnosticStatus,
        KeyValue=KeyValue,
        is_rclpy=True,
    )


def rosbags_types(typestore: Any) -> MessageTypes:
    """Return the message classes of a rosbags typestore.

    Parameters
    ----------
    typestore : rosbags.typesys.store.Typestore
        E.g. ``rosbags.typesys.get_typestore(Stores.ROS2_JAZZY)``.

    Returns
    -------
    MessageTypes
        The typestore's classes, ``is_rclpy=False``.

    Raises
    ------
    KeyError
        When the typestore lacks one of the message types.
    """
    types = typestore.types
    return MessageTypes(
        Float64MultiArray=types[FLOAT64_MULTIARRAY],
        MultiArrayLayout=types['std_msgs/msg/MultiArrayLayout'],
        MultiArrayDimension=types['std_msgs/msg/MultiArrayDimension'],
        JointState=types[JOINT_STATE],
        Header=types['std_msgs/msg/Header'],
        Time=types['builtin_interfaces/msg/Time'],
        DiagnosticArray=types[DIAGNOSTIC_ARRAY],
        DiagnosticStatus=types['diagnostic_msgs/msg/DiagnosticStatus'],
        KeyValue=types['diagnostic_msgs/msg/KeyValue'],
        is_rclpy=False,
    )


def _float_sequence(values: np.ndarray, msg_types: MessageTypes) -> Any:
    """Return ``values`` (1-D) in the float64 sequence form the flavour accepts fastest."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    if not msg_types.is_rclpy:
        return values
    out = array.array('d')
    out.frombytes(memoryview(values).cast('B'))
    return out


# --------------------------------------------------------------------------- validation helpers


def _attr(obj: Any, name: str, where: str) -> Any:
    """``getattr`` that reports a missing field as :class:`WireFormatError`."""
    try:
        return getattr(obj, name)
    except AttributeError:
        raise WireFormatError(f'{where} has no field {name!r}') from None


def _string(value: Any, what: str) -> str:
    """Return ``value`` if it is a str, else raise."""
    if not isinstance(value, str):
        raise WireFormatError(f'{what} must be a str, got {value!r}')
    return value


# --------------------------------------------------------------------------- time stamps


def stamp_to_time_fields(stamp_s: float) -> tuple[int, int]:
    """Split a time stamp [s] into ``builtin_interfaces/Time`` ``(sec, nanosec)``.

    ``sec = floor(t)``, ``nanosec = round((t - sec) 1e9)``, carried into ``sec`` so that
    ``0 <= nanosec < 1e9`` always holds.

    Parameters
    ----------
    stamp_s : float
        The time stamp t [s], finite and >= 0.

    Returns
    -------
    sec : int
        Whole seconds [s].
    nanosec : int
        Nanoseconds [ns], in ``[0, 1e9)``.

    Raises
    ------
    WireFormatError
        If the stamp is not a finite, non-negative number or does not fit the int32
        ``sec`` field.
    """
    stamp = _real(stamp_s, 'time stamp')
    if not math.isfinite(stamp) or stamp < 0.0:
        raise WireFormatError(f'time stamp must be finite and >= 0 s, got {stamp!r}')
    sec = math.floor(stamp)
    nanosec = round((stamp - sec) * _NS_PER_S)  # stamp - sec is exact
    if nanosec >= _NS_PER_S:
        sec, nanosec = sec + 1, nanosec - _NS_PER_S
    if sec > _INT32_MAX:
        raise WireFormatError(f'time stamp {stamp!r} s overflows builtin_interfaces/Time.sec')
    return sec, nanosec


def time_fields_to_stamp(sec: int, nanosec: int) -> float:
    """Combine ``builtin_interfaces/Time`` fields into a time stamp, ``t = sec + nanosec / 1e9``.

    Parameters
    ----------
    sec : int
        Whole seconds [s], >= 0.
    nanosec : int
        Nanoseconds [ns], in ``[0, 1e9)``.

    Returns
    -------
    float
        The time stamp t [s].

    Raises
    ------
    WireFormatError
        If the fields are not integers, ``sec < 0`` or ``nanosec`` is outside ``[0, 1e9)``.
    """
    sec = _integer(sec, 'Time.sec')
    nanosec = _integer(nanosec, 'Time.nanosec')
    if sec < 0:
        raise WireFormatError(f'Time.sec must be >= 0, got {sec}')
    if not 0 <= nanosec < _NS_PER_S:
        raise WireFormatError(f'Time.nanosec must be in [0, 1e9), got {nanosec}')
    return sec + nanosec / _NS_PER_S


def _stamp_from_header(msg: Any, where: str) -> float:
    header = _attr(msg, 'header', where)
    stamp = _attr(header, 'stamp', f'{where}.header')
    return time_fields_to_stamp(
        _attr(stamp, 'sec', f'{where}.header.stamp'),
        _attr(stamp, 'nanosec', f'{where}.header.stamp'),
    )


def _header(stamp_s: float, frame_id: str, msg_types: MessageTypes) -> Any:
    sec, nanosec = stamp_to_time_fields(stamp_s)
    return msg_types.Header(stamp=msg_types.Time(sec=sec, nanosec=nanosec), frame_id=frame_id)


# --------------------------------------------------------------------------- sample blocks


@fill_doc(_DOC)
def to_multiarray(block: SampleBlock, msg_types: MessageTypes) -> Any:
    """Encode a :class:`SampleBlock` as a ``std_msgs/msg/Float64MultiArray``.

    ``data = [stamp_s, sample_rate_hz, sequence, input_speed_rad_s, samples...]``, the
    samples channel-major; ``layout.dim = [channels (label: the names joined by commas),
    sample]``, ``data_offset = 4`` (docs/wire_format.md).

    Parameters
    ----------
    block : SampleBlock
        The block to encode (samples in m/s^2 for vibration, m for predicted mesh).
    {msg_types}

    Returns
    -------
    Float64MultiArray
        The block's message, rclpy or rosbags as ``msg_types`` says.
    """
    n_channels, n_samples = block.samples.shape
    header = np.array(
        [block.stamp_s, block.sample_rate_hz, float(block.sequence), block.input_speed_rad_s]
    )
    data = np.concatenate((header, block.samples.reshape(-1)))  # C order = channel-major
    dims = [
        msg_types.MultiArrayDimension(
            label=','.join(block.channels), size=n_channels, stride=n_channels * n_samples
        ),
        msg_types.MultiArrayDimension(label=SAMPLE_DIM_LABEL, size=n_samples, stride=n_samples),
    ]
    layout = msg_types.MultiArrayLayout(dim=dims, data_offset=BLOCK_HEADER_LENGTH)
    data = _float_sequence(data, msg_types)
    if msg_types.is_rclpy:
        # rclpy's constructor would copy ``data`` twice (constructor, then setter).
        msg = msg_types.Float64MultiArray(layout=layout)
        msg.data = data
        return msg
    return msg_types.Float64MultiArray(layout=layout, data=data)


def from_multiarray(msg: Any) -> SampleBlock:
    """Decode and validate a ``Float64MultiArray`` sample block (rclpy or rosbags object).

    Parameters
    ----------
    msg : Float64MultiArray
        The message, rclpy or rosbags (duck-typed).

    Returns
    -------
    SampleBlock
        The block; NaN samples pass through unchanged.

    Raises
    ------
    WireFormatError
        Naming the breach (dimension count, labels, sizes, strides, ``data_offset``, data
        length, header values, channel names ...). Never raises anything else for a
        malformed message.
    """
    layout = _attr(msg, 'layout', 'Float64MultiArray')
    dims = _attr(layout, 'dim', 'layout')
    data_offset = _attr(layout, 'data_offset', 'layout')
    data = _attr(msg, 'data', 'Float64MultiArray')
    try:
        dims = list(dims)
    except TypeError:
        raise WireFormatError(f'layout.dim must be a sequence, got {dims!r}') from None
    if len(dims) != 2:
        raise WireFormatError(
            f'layout.dim must have 2 dimensions (channels, samples), got {len(dims)}'
        )
    channel_dim, sample_dim = dims

    channel_label = _string(
        _attr(channel_dim, 'label', 'layout.dim[0]'), 'layout.dim[0].label (channel names)'
    )
    if not channel_label:
        raise WireFormatError('layout.dim[0].label (channel names) is empty')
    sample_label = _string(_attr(sample_dim, 'label', 'layout.dim[1]'), 'layout.dim[1].label')
    if sample_label != SAMPLE_DIM_LABEL:
        raise WireFormatError(
            f'layout.dim[1].label must be {SAMPLE_DIM_LABEL!r}, got {sample_label!r}'
        )
    channels = tuple(channel_label.split(','))
    _validate_channel_names(channels)

    n_channels = _integer(_attr(channel_dim, 'size', 'layout.dim[0]'), 'layout.dim[0].size')
    n_samples = _integer(_attr(sample_dim, 'size', 'layout.dim[1]'), 'layout.dim[1].size')
    if n_channels != len(channels):
        raise WireFormatError(
            f'layout.dim[0].size is {n_channels} but layout.dim[0].label '
            f'names {len(channels)} channel(s)'
        )
    if n_samples < 1:
        raise WireFormatError(f'layout.dim[1].size (samples) must be >= 1, got {n_samples}')
    sample_stride = _integer(_attr(sample_dim, 'stride', 'layout.dim[1]'), 'layout.dim[1].stride')
    if sample_stride != n_samples:
        raise WireFormatError(
            f'layout.dim[1].stride must equal the number of samples '
            f'({n_samples}), got {sample_stride}'
        )
    channel_stride = _integer(
        _attr(channel_dim, 'stride', 'layout.dim[0]'), 'layout.dim[0].stride'
    )
    if channel_stride != n_channels * n_samples:
        raise WireFormatError(
            f'layout.dim[0].stride must equal channels x samples '
            f'({n_channels * n_samples}), got {channel_stride}'
        )
    data_offset = _integer(data_offset, 'layout.data_offset')
    if data_offset != BLOCK_HEADER_LENGTH:
        raise WireFormatError(
            f'layout.data_offset must be {BLOCK_HEADER_LENGTH} '
            f'(block header length), got {data_offset}'
        )

    try:
        values = np.asarray(data)
    except (TypeError, ValueError) as exc:
        raise WireFormatError(f'data is not a numeric sequence: {exc}') from None
    if values.dtype.kind not in 'fiu' or values.ndim != 1:
        raise WireFormatError(
            f'data must be a 1-D numeric sequence, got dtype '
            f'{values.dtype} with {values.ndim} dimension(s)'
        )
    expected = BLOCK_HEADER_LENGTH + n_channels * n_samples
    if values.size != expected:
        raise WireFormatError(
            f'data length is {values.size}, expected {expected} ({BLOCK_HEADER_LENGTH} header '
            f'values + {n_channels} channels x {n_samples} samples)'
        )
    values = values.astype(np.float64, copy=False)

    stamp, rate, sequence, speed = (float(v) for v in values[:BLOCK_HEADER_LENGTH])
    if not (math.isfinite(sequence) and sequence.is_integer() and 0.0 <= sequence <= MAX_SEQUENCE):
        raise WireFormatError(
            f'header sequence (data[2]) must be an integer in [0, 2**53), got {sequence!r}'
        )
    try:
        return SampleBlock(
            stamp_s=stamp,
            sample_rate_hz=rate,
            sequence=int(sequence),
            input_speed_rad_s=speed,
            channels=channels,
            samples=values[BLOCK_HEADER_LENGTH:].reshape(n_channels, n_samples),
        )
    except WireFormatError as exc:
        raise WireFormatError(f'invalid block header: {exc}') from None


def encode_cdr(block: SampleBlock, typestore: Any) -> bytes:
    """Serialize a block to CDR bytes (``std_msgs/msg/Float64MultiArray``) for a bag.

    Parameters
    ----------
    block : SampleBlock
        The block to encode.
    typestore : rosbags.typesys.store.Typestore
        The bag's typestore (ROS 2 Jazzy).

    Returns
    -------
    bytes
        The CDR-serialized message.
    """
    msg = to_multiarray(block, rosbags_types(typestore))
    return bytes(typestore.serialize_cdr(msg, FLOAT64_MULTIARRAY))


def decode_cdr(raw: bytes | memoryview, typestore: Any) -> SampleBlock:
    """Deserialize CDR bytes of a ``Float64MultiArray`` and decode the block.

    Parameters
    ----------
    raw : bytes or memoryview
        The CDR-serialized message (a bag record's payload).
    typestore : rosbags.typesys.store.Typestore
        The bag's typestore (ROS 2 Jazzy).

    Returns
    -------
    SampleBlock
        The decoded block (:func:`from_multiarray`).

    Raises
    ------
    WireFormatError
        If the bytes are not valid CDR or the block is malformed.
    """
    from rosbags.serde import SerdeError  # noqa: PLC0415 - the codec imports without rosbags

    try:
        msg = typestore.deserialize_cdr(raw, FLOAT64_MULTIARRAY)
    except SerdeError as exc:
        raise WireFormatError(f'invalid CDR for {FLOAT64_MULTIARRAY}: {exc}') from None
    return from_multiarray(msg)


# --------------------------------------------------------------------------- input speed


def speed_from_joint_state(msg: Any, joint_name: str = DEFAULT_INPUT_JOINT) -> SpeedSample:
    """Extract the input speed from a ``sensor_msgs/msg/JointState`` (rclpy or rosbags).

    The speed is ``velocity[i]`` [rad/s] where ``name[i] == joint_name``;
    the time is ``header.stamp``.  Other joints are ignored, so the message may
    come from ros2_control's ``joint_state_broadcaster`` (``/joint_states``).

    Parameters
    ----------
    msg : JointState
        The message, rclpy or rosbags (duck-typed).
    joint_name : str, optional
        The joint carrying the input speed (parameter ``input_joint``).

    Returns
    -------
    SpeedSample
        ``header.stamp`` [s] and the joint's velocity [rad/s].

    Raises
    ------
    WireFormatError
        If the joint is absent or listed twice, ``velocity`` is empty or not the length of
        ``name``, the velocity is not finite, or the stamp is invalid.
    """
    names = _attr(msg, 'name', 'JointState')
    velocities = _attr(msg, 'velocity', 'JointState')
    try:
        names = list(names)
        n_velocities = len(velocities)
    except TypeError:
        raise WireFormatError(
            'JointState.name and JointState.velocity must be sequences'
        ) from None
    count = names.count(joint_name)
    if count == 0:
        shown = ', '.join(repr(n) for n in names[:10]) + (', ...' if len(names) > 10 else '')
        raise WireFormatError(f'joint {joint_name!r} not found in JointState.name [{shown}]')
    if count > 1:
        raise WireFormatError(f'joint {joint_name!r} appears {count} times in JointState.name')
    if n_velocities == 0:
        raise WireFormatError(
            f'JointState.velocity is empty: no velocity for joint {joint_name!r}'
        )
    if n_velocities != len(names):
        raise WireFormatError(
            f'JointState.velocity has {n_velocities} entries but JointState.name has {len(names)}'
        )
    speed = _real(velocities[names.index(joint_name)], f'velocity of joint {joint_name!r}')
    if not math.isfinite(speed):
        raise WireFormatError(f'velocity of joint {joint_name!r} is not finite: {speed!r}')
    return SpeedSample(_stamp_from_header(msg, 'JointState'), speed)


@fill_doc(_DOC)
def to_joint_state(
    stamp_s: float,
    speed_rad_s: float,
    joint_name: str,
    msg_types: MessageTypes,
    frame_id: str = '',
) -> Any:
    """Build a ``sensor_msgs/msg/JointState`` carrying one joint's speed [rad/s].

    ``position`` and ``effort`` are left empty.

    Parameters
    ----------
    stamp_s : float
        ``header.stamp`` [s].
    speed_rad_s : float
        The joint's velocity [rad/s], finite.
    joint_name : str
        The joint's name (``name[0]``).
    {msg_types}
    {frame_id}

    Returns
    -------
    JointState
        One joint's message (rclpy or rosbags, as ``msg_types`` says).

    Raises
    ------
    WireFormatError
        If the speed is not finite or the stamp is invalid.
    """
    speed = _real(speed_rad_s, 'speed_rad_s')
    if not math.isfinite(speed):
        raise WireFormatError(f'speed_rad_s must be finite, got {speed!r}')
    return msg_types.JointState(
        header=_header(stamp_s, frame_id, msg_types),
        name=[joint_name],
        position=_float_sequence(np.empty(0), msg_types),
        velocity=_float_sequence(np.array([speed]), msg_types),
        effort=_float_sequence(np.empty(0), msg_types),
    )


# --------------------------------------------------------------------------- diagnostics


@fill_doc(_DOC)
def status_to_message(status: CheckStatus, msg_types: MessageTypes) -> Any:
    """Build a ``diagnostic_msgs/msg/DiagnosticStatus`` from a :class:`CheckStatus`.

    ``level`` is written as ``bytes([level])`` when ``msg_types.is_rclpy``
    (rclpy's ``byte`` field) and as ``int`` otherwise (rosbags).

    Parameters
    ----------
    status : CheckStatus
        The status (level, name, message, hardware_id, key/value pairs).
    {msg_types}

    Returns
    -------
    DiagnosticStatus
        The status as a message; its ``level`` in the flavour's form.
    """
    level = bytes([int(status.level)]) if msg_types.is_rclpy else int(status.level)
    return msg_types.DiagnosticStatus(
        level=level,
        name=status.name,
        message=status.message,
        hardware_id=status.hardware_id,
        values=[msg_types.KeyValue(key=key, value=value) for key, value in status.values],
    )


def status_from_message(msg: Any) -> CheckStatus:
    """Decode a ``DiagnosticStatus`` (rclpy ``bytes`` level or rosbags ``int`` level).

    Parameters
    ----------
    msg : DiagnosticStatus
        The message, rclpy or rosbags (duck-typed).

    Returns
    -------
    CheckStatus
        The status.

    Raises
    ------
    WireFormatError
        If the level is invalid or a field is missing or not a str.
    """
    raw_level = _attr(msg, 'level', 'DiagnosticStatus')
    try:
        level = Level.parse(raw_level)
    except ValueError as exc:
        raise WireFormatError(f'DiagnosticStatus.level: {exc}') from None
    fields = {
        name: _string(_attr(msg, name, 'DiagnosticStatus'), f'DiagnosticStatus.{name}')
        for name in ('name', 'message', 'hardware_id')
    }
    try:
        entries = list(_attr(msg, 'values', 'DiagnosticStatus'))
    except TypeError:
        raise WireFormatError('DiagnosticStatus.values must be a sequence') from None
    values = tuple(
        (
            _string(_attr(kv, 'key', 'KeyValue'), 'KeyValue.key'),
            _string(_attr(kv, 'value', 'KeyValue'), 'KeyValue.value'),
        )
        for kv in entries
    )
    return CheckStatus(level=level, values=values, **fields)


@fill_doc(_DOC)
def to_diagnostic_array(
    stamp_s: float, statuses: Iterable[CheckStatus], msg_types: MessageTypes, frame_id: str = ''
) -> Any:
    """Build a ``diagnostic_msgs/msg/DiagnosticArray`` stamped at ``stamp_s`` [s].

    Parameters
    ----------
    stamp_s : float
        ``header.stamp`` [s].
    statuses : iterable of CheckStatus
        The statuses, in order.
    {msg_types}
    {frame_id}

    Returns
    -------
    DiagnosticArray
        One array of all the statuses, in order.

    Raises
    ------
    WireFormatError
        If the stamp is invalid.
    """
    return msg_types.DiagnosticArray(
        header=_header(stamp_s, frame_id, msg_types),
        status=[status_to_message(status, msg_types) for status in statuses],
    )


def from_diagnostic_array(msg: Any) -> tuple[float, list[CheckStatus]]:
    """Decode a ``DiagnosticArray`` into ``(stamp_s, statuses)``.

    Parameters
    ----------
    msg : DiagnosticArray
        The message, rclpy or rosbags (duck-typed).

    Returns
    -------
    stamp_s : float
        ``header.stamp`` [s].
    statuses : list of CheckStatus
        The statuses, in order.

    Raises
    ------
    WireFormatError
        If the stamp or any status is malformed.
    """
    stamp = _stamp_from_header(msg, 'DiagnosticArray')
    try:
        entries = list(_attr(msg, 'status', 'DiagnosticArray'))
    except TypeError:
        raise WireFormatError('DiagnosticArray.status must be a sequence') from None
    return stamp, [status_from_message(entry) for entry in entries]
