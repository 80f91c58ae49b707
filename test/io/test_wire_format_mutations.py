"""Property tests of the block codec (issue 14, item 3): any valid block round-trips, any
mutation that breaks the convention is rejected with a reason (a one-line
:class:`WireFormatError`), and no mutation, structural or byte-level, raises anything else."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from rosbags.typesys import Stores, get_typestore

from planetary_monitor.blocks import MAX_SEQUENCE, SampleBlock
from planetary_monitor.errors import WireFormatError
from planetary_monitor.io.wire_format import (
    decode_cdr,
    encode_cdr,
    from_multiarray,
    rosbags_types,
    to_multiarray,
)

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
TYPES = rosbags_types(TYPESTORE)
PROPERTY = settings(max_examples=200, deadline=None, suppress_health_check=list(HealthCheck))

names = st.text(
    st.characters(
        codec='utf-8', exclude_characters=',', exclude_categories=('Cs', 'Cc', 'Zs', 'Zl', 'Zp')
    ),
    min_size=1,
    max_size=8,
)


@st.composite
def blocks(draw):
    channels = tuple(draw(st.lists(names, min_size=1, max_size=6, unique=True)))
    n_samples = draw(st.integers(1, 30))
    return SampleBlock(
        stamp_s=draw(st.floats(min_value=0.0, max_value=1e12)),
        sample_rate_hz=draw(st.floats(min_value=1e-3, max_value=1e7)),
        sequence=draw(st.integers(0, MAX_SEQUENCE)),
        input_speed_rad_s=draw(
            st.one_of(st.just(math.nan), st.floats(allow_nan=False, allow_infinity=False))
        ),
        channels=channels,
        samples=draw(hnp.arrays(np.float64, (len(channels), n_samples))),
    )


def rebuild(msg, *, dims=None, data_offset=None, data=None):
    layout = TYPES.MultiArrayLayout(
        dim=msg.layout.dim if dims is None else dims,
        data_offset=msg.layout.data_offset if data_offset is None else data_offset,
    )
    return TYPES.Float64MultiArray(layout=layout, data=msg.data if data is None else data)


def dim(d, **changes):
    fields = {'label': d.label, 'size': d.size, 'stride': d.stride, **changes}
    return TYPES.MultiArrayDimension(**fields)


def header(msg, index, value):
    data = np.array(msg.data, dtype=np.float64)
    data[index] = value
    return rebuild(msg, data=data)


# Each mutation breaks exactly one rule of docs/wire_format.md.
MUTATIONS = {
    'one dimension': lambda m, d: rebuild(m, dims=[m.layout.dim[0]]),
    'three dimensions': lambda m, d: rebuild(m, dims=[*m.layout.dim, m.layout.dim[1]]),
    'channel size': lambda m, d: rebuild(
        m, dims=[dim(m.layout.dim[0], size=m.layout.dim[0].size + d), m.layout.dim[1]]
    ),
    'sample stride': lambda m, d: rebuild(
        m, dims=[m.layout.dim[0], dim(m.layout.dim[1], stride=m.layout.dim[1].stride + d)]
    ),
    'channel stride': lambda m, d: rebuild(
        m, dims=[dim(m.layout.dim[0], stride=m.layout.dim[0].stride + d), m.layout.dim[1]]
    ),
    'zero samples': lambda m, d: rebuild(
        m, dims=[dim(m.layout.dim[0], stride=0), dim(m.layout.dim[1], size=0, stride=0)]
    ),
    'sample label': lambda m, d: rebuild(
        m, dims=[m.layout.dim[0], dim(m.layout.dim[1], label='samples')]
    ),
    'empty channel label': lambda m, d: rebuild(
        m, dims=[dim(m.layout.dim[0], label=''), m.layout.dim[1]]
    ),
    'duplicate channel': lambda m, d: rebuild(
        m,
        dims=[
            dim(
                m.layout.dim[0],
                label=m.layout.dim[0].label + ',' + m.layout.dim[0].label.split(',')[0],
                size=m.layout.dim[0].size + 1,
                stride=m.layout.dim[0].stride + m.layout.dim[1].size,
            ),
            m.layout.dim[1],
        ],
        data=np.concatenate([m.data, np.zeros(m.layout.dim[1].size)]),
    ),
    'data offset': lambda m, d: rebuild(m, data_offset=m.layout.data_offset + d),
    'data too short': lambda m, d: rebuild(m, data=np.asarray(m.data)[:-1]),
    'data too long': lambda m, d: rebuild(m, data=np.append(m.data, [0.0] * d)),
    'negative stamp': lambda m, d: header(m, 0, -float(d)),
    'stamp NaN': lambda m, d: header(m, 0, math.nan),
    'rate zero': lambda m, d: header(m, 1, 0.0),
    'rate inf': lambda m, d: header(m, 1, math.inf),
    'fractional sequence': lambda m, d: header(m, 2, 0.5),
    'negative sequence': lambda m, d: header(m, 2, -float(d)),
    'huge sequence': lambda m, d: header(m, 2, 2.0**60),
    'speed inf': lambda m, d: header(m, 3, -math.inf),
}


@PROPERTY
@given(blocks())
def test_any_valid_block_round_trips(block):
    assert from_multiarray(to_multiarray(block, TYPES)) == block
    assert decode_cdr(encode_cdr(block, TYPESTORE), TYPESTORE) == block


@PROPERTY
@given(blocks(), st.sampled_from(sorted(MUTATIONS)), st.integers(1, 5))
def test_any_mutated_block_is_rejected_with_a_reason(block, mutation, delta):
    msg = MUTATIONS[mutation](to_multiarray(block, TYPES), delta)
    try:
        decoded = from_multiarray(msg)
    except WireFormatError as exc:
        reason = str(exc)
        assert reason and '\n' not in reason
    else:
        raise AssertionError(f'{mutation}: accepted as {decoded!r}')
    # The same mutation, serialized, is rejected by the bag decoder too (or the CDR is bad).
    try:
        raw = TYPESTORE.serialize_cdr(msg, 'std_msgs/msg/Float64MultiArray')
    except Exception:  # noqa: BLE001 - a mutation rosbags cannot serialize never reaches a bag
        return
    try:
        decode_cdr(raw, TYPESTORE)
    except WireFormatError:
        return
    raise AssertionError(f'{mutation}: accepted from CDR')


@PROPERTY
@given(blocks(), st.data())
def test_any_truncated_cdr_is_rejected(block, data):
    raw = encode_cdr(block, TYPESTORE)
    cut = data.draw(st.integers(0, len(raw) - 1))
    try:
        decode_cdr(raw[:cut], TYPESTORE)
    except WireFormatError as exc:
        assert '\n' not in str(exc)
    else:
        raise AssertionError(f'a prefix of {cut}/{len(raw)} bytes was accepted')


@PROPERTY
@given(blocks(), st.data())
def test_byte_flips_give_a_block_or_a_reason_never_another_exception(block, data):
    raw = bytearray(encode_cdr(block, TYPESTORE))
    for _ in range(data.draw(st.integers(1, 4))):
        raw[data.draw(st.integers(0, len(raw) - 1))] ^= data.draw(st.integers(1, 255))
    try:
        decoded = decode_cdr(bytes(raw), TYPESTORE)
    except WireFormatError as exc:
        assert str(exc) and '\n' not in str(exc)
    else:  # a flip inside the samples (or a label) can leave a valid block
        assert isinstance(decoded, SampleBlock)
        assert decoded.samples.shape == (len(decoded.channels), decoded.n_samples)
