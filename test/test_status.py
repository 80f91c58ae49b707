"""Tests for planetary_monitor.status (ROS-free diagnostic types)."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planetary_monitor.status import CheckStatus, Level, format_value


def test_level_values_match_diagnostic_status():
    from diagnostic_msgs.msg import DiagnosticStatus

    for level in Level:
        assert bytes([level]) == getattr(DiagnosticStatus, level.name)


@pytest.mark.parametrize(
    'raw, expected',
    [
        (0, Level.OK),
        (1, Level.WARN),
        (2, Level.ERROR),
        (3, Level.STALE),
        (np.uint8(2), Level.ERROR),
        (b'\x00', Level.OK),
        (b'\x03', Level.STALE),
        (bytearray(b'\x01'), Level.WARN),
        ('ok', Level.OK),
        ('Warn', Level.WARN),
        (' ERROR ', Level.ERROR),
        ('stale', Level.STALE),
        (Level.WARN, Level.WARN),
    ],
)
def test_parse_accepts(raw, expected):
    assert Level.parse(raw) is expected


@pytest.mark.parametrize(
    'raw, match',
    [
        (4, 'invalid diagnostic level 4'),
        (-1, 'invalid diagnostic level -1'),
        (b'\x04', 'invalid diagnostic level 4'),
        (b'', 'expected exactly one byte'),
        (b'\x00\x01', 'expected exactly one byte'),
        ('warning', "level name 'warning'"),
        ('1', "level name '1'"),
        (True, 'bool is not a level'),
        (1.0, 'of type float'),
        (None, 'of type NoneType'),
    ],
)
def test_parse_rejects(raw, match):
    with pytest.raises(ValueError, match=match):
        Level.parse(raw)


def test_severity_order_ranks_stale_between_warn_and_error():
    ranked = sorted(Level, key=lambda level: level.severity_order)
    assert ranked == [Level.OK, Level.WARN, Level.STALE, Level.ERROR]


@pytest.mark.parametrize(
    'levels, expected',
    [
        ([], Level.OK),
        ([Level.OK], Level.OK),
        ([Level.OK, Level.WARN], Level.WARN),
        ([Level.WARN, Level.STALE], Level.STALE),
        ([Level.STALE, Level.ERROR], Level.ERROR),
        ([Level.ERROR, Level.STALE, Level.WARN], Level.ERROR),
        ([b'\x01', 'stale', 0], Level.STALE),
    ],
)
def test_worst(levels, expected):
    assert Level.worst(levels) is expected


def test_worst_accepts_generators_and_rejects_bad_levels():
    assert Level.worst(level for level in (Level.OK, Level.WARN)) is Level.WARN
    with pytest.raises(ValueError, match='invalid diagnostic level 7'):
        Level.worst([Level.OK, 7])


@pytest.mark.parametrize(
    'value, text',
    [
        (0.1 + 0.2, '0.3'),
        (3.14159265, '3.14159'),
        (1e-9, '1e-09'),
        (123456789.0, '1.23457e+08'),
        (np.float32(0.5), '0.5'),
        (np.float64(2.0), '2'),
        (float('nan'), 'nan'),
        (float('-inf'), '-inf'),
        (42, '42'),
        (np.int64(-7), '-7'),
        (True, 'True'),
        ('text', 'text'),
        (None, 'None'),
    ],
)
def test_format_value(value, text):
    assert format_value(value) == text


def test_make_orders_mapping_then_keywords_and_formats():
    status = CheckStatus.make(
        'planetary_monitor: speed consistency',
        'warn',
        'drift',
        'gearbox_1',
        {'speed error [%]': 3.14159265, 'rpm': 1500.0},
        samples=2560,
        healthy=False,
    )
    assert status.level is Level.WARN
    assert status.values == (
        ('speed error [%]', '3.14159'),
        ('rpm', '1500'),
        ('samples', '2560'),
        ('healthy', 'False'),
    )
    assert status.values_dict()['rpm'] == '1500'


def test_make_accepts_pairs_and_defaults():
    status = CheckStatus.make('n', 2, 'm', values=[('b', 1), ('a', 2.5)])
    assert status == CheckStatus('n', Level.ERROR, 'm', '', (('b', '1'), ('a', '2.5')))
    assert CheckStatus.make('n', Level.OK, 'm').values == ()


def test_values_dict_last_duplicate_wins():
    status = CheckStatus('n', Level.OK, 'm', 'h', (('k', '1'), ('k', '2')))
    assert status.values_dict() == {'k': '2'}


def test_check_status_normalises_level_and_values():
    status = CheckStatus('n', b'\x03', 'm', 'h', [['k', 'v']])
    assert status.level is Level.STALE
    assert status.values == (('k', 'v'),)


def test_check_status_is_frozen():
    status = CheckStatus('n', Level.OK, 'm', 'h')
    with pytest.raises(dataclasses.FrozenInstanceError):
        status.level = Level.ERROR


@pytest.mark.parametrize(
    'kwargs, error, match',
    [
        ({'name': 1}, TypeError, 'CheckStatus.name must be str'),
        ({'message': None}, TypeError, 'CheckStatus.message must be str'),
        ({'level': 9}, ValueError, 'invalid diagnostic level 9'),
        ({'values': (('k', 1.0),)}, TypeError, 'use CheckStatus.make'),
        ({'values': ('kv',)}, TypeError, r'must be \(key, value\) pairs'),
        ({'values': (('k', 'v', 'x'),)}, TypeError, r'must be \(key, value\) pairs'),
    ],
)
def test_check_status_rejects(kwargs, error, match):
    fields = dict(name='n', level=Level.OK, message='m', hardware_id='h', values=())
    fields.update(kwargs)
    with pytest.raises(error, match=match):
        CheckStatus(**fields)


@settings(max_examples=50, deadline=None)
@given(
    st.dictionaries(
        st.text(min_size=1),
        st.one_of(st.floats(), st.integers(), st.text(), st.booleans()),
        max_size=5,
    )
)
def test_make_values_are_strings_in_order(values):
    status = CheckStatus.make('n', Level.OK, 'm', 'h', values)
    assert [key for key, _ in status.values] == list(values)
    assert all(isinstance(text, str) for _, text in status.values)
