"""The comparison node's core besides the pipeline (ROS-free): parameters -> PipelineConfig,
run-time changes, the description it adds, the level changes it logs."""

from __future__ import annotations

import dataclasses

import pytest

from planetary_monitor.errors import PipelineConfigError
from planetary_monitor.monitoring.baseline import Baseline
from planetary_monitor.monitoring.comparison import (
    CONFIG_PARAMS,
    NODE_SET_FIELDS,
    LevelChanges,
    analysis_description,
    changed_config,
    config_from_params,
    rig_identity,
)
from planetary_monitor.monitoring.config import PipelineConfig
from planetary_monitor.status import CheckStatus, Level

DEFAULTS = {f.name: f.default for f in dataclasses.fields(PipelineConfig)}


def node_values(**changes):
    """What the node's parameters hold: every config field but the node-set ones, and
    parameters of the node that are not config fields."""
    out = {k: v for k, v in DEFAULTS.items() if k not in NODE_SET_FIELDS}
    out.update(publish_rate_hz=1.0, gearset='dong2021', **changes)
    return out


def test_rig_identity():
    assert rig_identity('/rig2') == ('rig2', 'rig2')
    assert rig_identity('/plant/rig2/') == ('plant/rig2', 'plant/rig2')
    assert rig_identity('/') == ('', 'planetary_gearbox')


def test_config_params_are_the_fields_but_the_node_set_ones():
    assert CONFIG_PARAMS == set(DEFAULTS) - {'namespace'}


@pytest.mark.parametrize(
    'namespace, hardware_id, given, want_ns, want_id',
    [
        ('/', 'planetary_gearbox', False, '', 'planetary_gearbox'),
        ('/rig2', 'planetary_gearbox', False, 'rig2', 'rig2'),  # default: the namespace
        ('/rig2', 'gbx-17', True, 'rig2', 'gbx-17'),  # given: kept
        ('/rig2', '', True, 'rig2', 'rig2'),  # given empty: the namespace
    ],
)
def test_config_from_params_identity(namespace, hardware_id, given, want_ns, want_id):
    config = config_from_params(node_values(hardware_id=hardware_id), namespace, given)
    assert (config.namespace, config.hardware_id) == (want_ns, want_id)


def test_config_from_params_maps_the_fields_and_validates():
    config = config_from_params(node_values(window_s=2.0, channel='accel_y'), '/')
    assert (config.window_s, config.channel) == (2.0, 'accel_y')
    with pytest.raises(PipelineConfigError, match='sideband_error_db must be >= sideband_warn'):
        config_from_params(node_values(sideband_warn_db=20.0), '/')


def test_changed_config():
    config = config_from_params(node_values(), '/rig2')
    assert changed_config(config, {'publish_rate_hz': 2.0}) is config  # not a field
    new = changed_config(config, {'min_snr_db': 3.0, 'publish_rate_hz': 2.0})
    assert new.min_snr_db == 3.0 and new.namespace == 'rig2' and config.min_snr_db != 3.0
    with pytest.raises(PipelineConfigError, match='sideband_error_db must be >= sideband_warn'):
        changed_config(config, {'sideband_warn_db': 20.0})


def test_analysis_description():
    config = config_from_params(node_values(window_s=2.0, hardware_id='gbx'), '/rig2', True)
    assert analysis_description(config) == {'channel': '', 'pipeline': {'window_s': 2.0}}
    baseline = Baseline(bin_rpm=50.0, windows=4, gearset_name='dong2021')
    out = analysis_description(config, baseline)
    assert out['baseline'] == baseline.to_dict()


def status(name, level):
    return CheckStatus(f'planetary_monitor: {name}', level, f'{name} is {level.name}', 'rig')


def test_level_changes_skip_a_quiet_start_and_report_every_change():
    changes = LevelChanges()
    assert changes([status('a', Level.OK), status('b', Level.STALE)]) == []
    assert changes([status('c', Level.WARN)]) == [
        (Level.WARN, 'planetary_monitor: c: WARN: c is WARN')
    ]
    assert changes([status('a', Level.OK), status('c', Level.WARN)]) == []  # no change
    assert changes([status('a', Level.ERROR), status('b', Level.OK)]) == [
        (Level.ERROR, 'planetary_monitor: a: ERROR: a is ERROR'),
        (Level.OK, 'planetary_monitor: b: OK: b is OK'),
    ]
