"""Node parameters: start-up errors (one line, exit 2), run-time rejection through the parameter
service, config/monitor.yaml, descriptors and the generated tables of docs/nodes.md."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.pop('ROS_LOCALHOST_ONLY', None)

import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from planetary_monitor.monitoring.pipeline import PipelineConfig  # noqa: E402
from planetary_monitor.nodes import param_docs  # noqa: E402
from planetary_monitor.nodes.params import check_value  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
MONITOR_YAML = REPO / 'config' / 'monitor.yaml'
DOMAIN_ID = 1 + (os.getpid() + 33) % 100


def _env():
    env = dict(os.environ)
    env.pop('ROS_LOCALHOST_ONLY', None)  # its deprecation warning is not ours
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(DOMAIN_ID)
    env['PYTHONUNBUFFERED'] = '1'
    return env


STARTUP_ERRORS = [
    (
        'sensor_node',
        ['-p', 'gearset:=no_such_gearset'],
        r"invalid parameter 'gearset': no_such_gearset: no such file, and not a bundled gear set",
    ),
    (
        'sensor_node',
        ['-p', 'profile:=ramp:1000:fast'],
        r"invalid parameter 'profile': 'ramp:1000:fast': a ramp is "
        r'ramp:FROM_RPM:TO_RPM:DURATION_S',
    ),
    (
        'sensor_node',
        ['-p', 'source:=tape'],
        r"invalid parameter 'source': must be one of virtual_rig, file, daq; got 'tape'",
    ),
    (
        'sensor_node',
        ['-p', 'source:=file', '-p', 'file_path:=/nonexistent/run1.wav'],
        r'source file: /nonexistent/run1.wav: no such file',
    ),
    (
        'sensor_node',
        ['-p', 'block_rate_hz:=0.0'],
        r"invalid parameter 'block_rate_hz': must be within \[0.1, 1000\], got 0.0",
    ),
    (
        'spectral_comparison_node',
        ['-p', 'window_s:=0.0'],
        r"invalid parameter 'window_s': must be > 0, got 0.0",
    ),
    (
        'spectral_comparison_node',
        ['-p', 'window_s:=fast'],
        r"invalid parameter 'window_s': must be of type double",
    ),
    (
        'spectral_comparison_node',
        ['-p', 'stamp_tolerance_s:=-0.002'],
        r"invalid parameter 'stamp_tolerance_s': must be within \[0, 1\], got -0.002",
    ),
    (
        'spectral_comparison_node',
        ['-p', 'baseline_file:=/nonexistent/base.json'],
        r"invalid parameter 'baseline_file': /nonexistent/base.json: cannot read",
    ),
    (
        'spectral_comparison_node',
        ['-p', 'sideband_warn_db:=20.0'],
        r'invalid parameters: sideband_error_db must be >= sideband_warn_db',
    ),
    (
        'simulator_node',
        ['-p', 'gearset_overrides:=[planets.count=0]'],
        r"invalid parameter 'gearset': .*planets.count",
    ),
    (
        'simulator_node',
        ['-p', 'speed_tolerance_rpm:=0.0'],
        r"invalid parameter 'speed_tolerance_rpm': must be > 0, got 0.0",
    ),
    (
        'monitor',
        ['-p', 'source:=daq', '-p', 'window_s:=-1.0'],
        r"invalid parameter 'window_s': must be > 0, got -1.0",
    ),
]


@pytest.fixture(scope='module')
def startup_runs():
    """All the start-up error cases, run in parallel processes (each exits at once)."""
    procs = {}
    try:
        for module, args, _ in STARTUP_ERRORS:
            cmd = [sys.executable, '-m', f'planetary_monitor.nodes.{module}', '--ros-args', *args]
            procs[(module, tuple(args))] = subprocess.Popen(
                cmd,
                env=_env(),
                cwd=REPO,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
            )
        results = {}
        for key, proc in procs.items():
            out, _ = proc.communicate(timeout=180)  # 12 processes at once on a loaded machine
            results[key] = proc.returncode, [ln for ln in out.splitlines() if ln.strip()]
        return results
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.communicate()


@pytest.mark.parametrize(
    'module, args, pattern', STARTUP_ERRORS, ids=[f'{m}:{a[-1]}' for m, a, _ in STARTUP_ERRORS]
)
def test_bad_startup_value_is_one_line_and_exit_2(startup_runs, module, args, pattern):
    import re

    code, lines = startup_runs[(module, tuple(args))]
    assert code == 2, lines
    assert len(lines) == 1, lines
    assert '[FATAL]' in lines[0] and 'Traceback' not in lines[0]
    assert re.search(pattern, lines[0]), lines[0]


def test_integer_for_a_double_is_accepted():
    rclpy_ctx = Context()
    rclpy.init(context=rclpy_ctx, domain_id=DOMAIN_ID, args=['--ros-args', '-p', 'window_s:=2'])
    try:
        from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

        node = SpectralComparisonNode(context=rclpy_ctx)
        assert node.get_parameter('window_s').value == 2.0
        assert node.pipeline.config.window_s == 2.0
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=rclpy_ctx)


def test_the_continuity_tolerances_are_read_only_parameters_of_the_comparison_node():
    args = [
        '-p',
        'stamp_tolerance_s:=0.003',
        '-p',
        'sample_rate_tolerance:=0.001',
        '-p',
        'max_reorder:=8',
    ]
    rclpy_ctx = Context()
    rclpy.init(context=rclpy_ctx, domain_id=DOMAIN_ID, args=['--ros-args', *args])
    try:
        from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

        node = SpectralComparisonNode(context=rclpy_ctx)
        config = node.pipeline.config
        assert (config.stamp_tolerance_s, config.sample_rate_tolerance, config.max_reorder) == (
            0.003,
            0.001,
            8,
        )
        for name in ('stamp_tolerance_s', 'sample_rate_tolerance', 'max_reorder'):
            assert node.describe_parameter(name).read_only, name
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=rclpy_ctx)


def test_severity_calibrated_is_a_bool_parameter_of_the_comparison_node():
    rclpy_ctx = Context()
    args = ['--ros-args', '-p', 'severity_calibrated:=false']
    rclpy.init(context=rclpy_ctx, domain_id=DOMAIN_ID, args=args)
    try:
        from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

        node = SpectralComparisonNode(context=rclpy_ctx)
        param = node.get_parameter('severity_calibrated')
        assert param.type_ == Parameter.Type.BOOL and param.value is False
        assert node.pipeline.config.severity_calibrated is False
        assert node.analysis_description()['pipeline']['severity_calibrated'] is False
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=rclpy_ctx)


def test_run_time_rejection_through_the_parameter_service():
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter_client import AsyncParameterClient

    from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    executor = SingleThreadedExecutor(context=ctx)
    node = SpectralComparisonNode(context=ctx, namespace='/pm_param_test')
    client_node = rclpy.create_node('param_client', context=ctx)
    for n in (node, client_node):
        executor.add_node(n)
    try:
        client = AsyncParameterClient(client_node, '/pm_param_test/spectral_comparison_node')
        end = time.monotonic() + 10
        while not client.services_are_ready() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        assert client.services_are_ready()

        def call(**values):
            future = client.set_parameters([Parameter(k, value=v) for k, v in values.items()])
            executor.spin_until_future_complete(future, timeout_sec=10)
            return future.result().results

        [ok] = call(level_warn_db=3.0)
        assert ok.successful
        assert node.pipeline.config.level_warn_db == 3.0
        [bad] = call(level_error_db=1.0)
        assert not bad.successful
        assert 'level_error_db must be >= level_warn_db' in bad.reason
        assert node.pipeline.config.level_error_db == PipelineConfig().level_error_db  # kept
        [ro] = call(hardware_id='other')
        assert not ro.successful and 'read-only' in ro.reason
        [typ] = call(min_snr_db='loud')
        assert not typ.successful and 'type' in typ.reason.lower()
    finally:
        executor.shutdown()
        client_node.destroy_node()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


# --------------------------------------------------------------------------- monitor.yaml
def _specs():
    return param_docs.all_node_specs()


def test_monitor_yaml_names_only_declared_parameters_with_valid_values():
    doc = yaml.safe_load(MONITOR_YAML.read_text())
    specs = _specs()
    assert list(doc)[-1] == '/**', '/** must come last so that -p after the file wins'
    for section, body in doc.items():
        params = body['ros__parameters']
        if section == '/**':
            names = [{s.name: s for s in v} for v in specs.values()]
            for key, value in params.items():
                owners = [n for n in names if key in n]
                assert owners, f'/**: {key} is no node parameter'
                for n in owners:
                    assert check_value(n[key], value) is None, (key, value)
            continue
        node = section.removeprefix('/**/')
        assert node in specs, section
        by_name = {s.name: s for s in specs[node]}
        for key, value in params.items():
            assert key in by_name, f'{section}: unknown parameter {key}'
            value = tuple(value) if isinstance(value, list) else value
            assert check_value(by_name[key], value) is None, (section, key, value)


def test_monitor_yaml_loads_through_rcl_in_a_namespace():
    from planetary_monitor.nodes.spectral_comparison_node import SpectralComparisonNode

    ctx = Context()
    rclpy.init(
        context=ctx,
        domain_id=DOMAIN_ID,
        args=['--ros-args', '--params-file', str(MONITOR_YAML), '-p', 'window_s:=2.0'],
    )
    try:
        node = SpectralComparisonNode(context=ctx, namespace='/rig1')
        doc = yaml.safe_load(MONITOR_YAML.read_text())
        want = doc['/**/spectral_comparison_node']['ros__parameters']
        for key, value in want.items():
            if key != 'window_s':
                assert node.get_parameter(key).value == value, key
        assert node.get_parameter('window_s').value == 2.0  # -p after the file wins
        assert node.get_parameter('gearset').value == 'dong2021'  # from /**
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_empty_string_array_parameter_and_override():
    from planetary_monitor.nodes.simulator_node import SimulatorNode

    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    try:
        node = SimulatorNode(context=ctx, compute=lambda m, s: None, model=object())
        assert node.get_parameter('gearset_overrides').value == []
        assert node.describe_parameter('gearset_overrides').read_only
        node.destroy_node()
        node = SimulatorNode(
            context=ctx,
            compute=lambda m, s: None,
            model=object(),
            parameter_overrides=[Parameter('gearset_overrides', value=['planets.count=2'])],
        )
        assert node.gearset.n_planets == 2
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


# --------------------------------------------------------------------------- descriptors
def test_descriptors_carry_description_range_and_read_only():
    from planetary_monitor.nodes.sensor_node import SensorNode

    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    try:
        node = SensorNode(context=ctx, parameter_overrides=[Parameter('source', value='daq')])
        d = node.describe_parameter('block_rate_hz')
        assert d.read_only and d.description.startswith('blocks published per second')
        assert (d.floating_point_range[0].from_value, d.floating_point_range[0].to_value) == (
            0.1,
            1000.0,
        )
        d = node.describe_parameter('seed')
        assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (0, 2**31 - 1)
        assert 'one of' in node.describe_parameter('source').additional_constraints
        for spec in _specs()['sensor_node']:
            assert node.describe_parameter(spec.name).description == spec.description
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_every_pipeline_field_is_a_documented_parameter():
    from planetary_monitor.nodes.param_tables import (
        COMPARISON_PARAMS,
        NODE_SET_FIELDS,
        PIPELINE_PARAM_DOCS,
    )

    fields = [f.name for f in dataclasses.fields(PipelineConfig)]
    missing = [f for f in fields if f not in PIPELINE_PARAM_DOCS]
    assert not missing, f'describe these PipelineConfig fields in PIPELINE_PARAM_DOCS: {missing}'
    assert not set(PIPELINE_PARAM_DOCS) - set(fields), 'PIPELINE_PARAM_DOCS names removed fields'
    by_name = {s.name: s for s in COMPARISON_PARAMS}
    assert not NODE_SET_FIELDS & set(by_name), 'the node sets these itself'
    for f in dataclasses.fields(PipelineConfig):
        if f.name in NODE_SET_FIELDS:
            continue
        assert by_name[f.name].default == f.default
        assert check_value(by_name[f.name], by_name[f.name].default) is None, f.name


def test_docs_parameter_tables_are_current():
    text = (REPO / 'docs' / 'nodes.md').read_text()
    assert param_docs.update_docs(text) == text, (
        'docs/nodes.md is out of date: run python -m planetary_monitor.nodes.param_docs'
    )
    for node in _specs():
        assert f'<!-- params:{node}:begin -->' in text


def test_every_source_kind_maps_the_sensor_table():
    """Each kind's parameter mapping (sources.factory) reads only parameters of the sensor
    node's table, and gets a value of every one it reads from the table's defaults."""
    from planetary_monitor.nodes.param_tables import SENSOR_PARAMS
    from planetary_monitor.sources import SOURCE_KINDS, SOURCE_TABLE

    defaults = {s.name: s.default for s in SENSOR_PARAMS}
    assert set(SOURCE_KINDS) == set(next(s for s in SENSOR_PARAMS if s.name == 'source').choices)
    for kind in SOURCE_KINDS:
        for device in ('fake', 'sounddevice'):
            kw = SOURCE_TABLE[kind].keywords(dict(defaults, source=kind, daq_device=device), None)
            assert kw, kind
