"""launch/monitor.launch.py and config/diagnostic_aggregator.yaml (for real ROS installs).

Without ``launch`` (not on PyPI) the launch file is checked statically: it parses, and it
starts only executables that setup.py installs, with the installed config file. Where
``launch`` is installed, ``generate_launch_description()`` is run as well.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest
import yaml

from planetary_monitor.pipeline import CHECK_NAMES, MonitoringPipeline, check_name
from planetary_monitor.gearset import load_gearset

REPO = Path(__file__).resolve().parents[1]
LAUNCH = REPO / 'launch' / 'monitor.launch.py'
AGGREGATOR = REPO / 'config' / 'diagnostic_aggregator.yaml'


def _console_scripts() -> set[str]:
    tree = ast.parse((REPO / 'setup.py').read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == 'console_scripts':
                    return {ast.literal_eval(v).split('=')[0].strip() for v in value.elts}
    raise AssertionError('no console_scripts in setup.py')


def _keyword_constants(tree: ast.AST, name: str) -> list:
    return [kw.value.value for node in ast.walk(tree) if isinstance(node, ast.Call)
            for kw in node.keywords
            if kw.arg == name and isinstance(kw.value, ast.Constant)]


def test_launch_file_parses_and_starts_installed_executables():
    tree = ast.parse(LAUNCH.read_text(), filename=str(LAUNCH))
    functions = [n.name for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert 'generate_launch_description' in functions
    executables = _keyword_constants(tree, 'executable')
    assert sorted(executables) == ['sensor_node', 'simulator_node', 'spectral_comparison_node']
    assert set(executables) <= _console_scripts()
    # node names = executables, so the /**/<node> sections of monitor.yaml apply
    assert sorted(_keyword_constants(tree, 'name')) == sorted(executables)
    strings = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
               and isinstance(n.value, str)}
    assert 'monitor.yaml' in strings and (REPO / 'config' / 'monitor.yaml').is_file()
    assert 'planetary_monitor' in strings
    declared = [c.args[0].value for c in ast.walk(tree) if isinstance(c, ast.Call)
                and getattr(c.func, 'id', '') == 'DeclareLaunchArgument']
    assert {'gearset', 'source', 'profile', 'namespace'} <= set(declared)


def test_setup_installs_the_launch_and_config_files():
    text = (REPO / 'setup.py').read_text()
    assert "glob('launch/*.launch.py')" in text and "glob('config/*.yaml')" in text
    assert {'simulator_node', 'sensor_node', 'spectral_comparison_node', 'monitor'} \
        <= _console_scripts()


def test_generate_launch_description_with_launch_installed():
    reason = 'launch is not on PyPI; runs on a real ROS install'
    launch = pytest.importorskip('launch', reason=reason)
    if not hasattr(launch, 'LaunchDescription'):
        # only the repository's own launch/ directory, imported as a namespace package
        pytest.skip(reason)
    import importlib.util

    from launch import LaunchDescription
    from launch_ros.actions import Node

    spec = importlib.util.spec_from_file_location('monitor_launch', LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    ld = module.generate_launch_description()
    assert isinstance(ld, LaunchDescription)
    nodes = [e for e in ld.entities if isinstance(e, Node)]
    assert len(nodes) == 3
    names = {a.name for a in ld.get_launch_arguments()}
    assert {'gearset', 'source', 'profile', 'namespace', 'params_file'} <= names


# --------------------------------------------------------------------------- aggregator
def test_diagnostic_aggregator_groups_every_status_under_gearbox():
    doc = yaml.safe_load(AGGREGATOR.read_text())
    params = doc['analyzers']['ros__parameters']
    analyzer = params['gearbox']
    assert analyzer['type'] == 'diagnostic_aggregator/GenericAnalyzer'
    assert analyzer['path'] == 'Gearbox'
    prefixes = analyzer['startswith']
    assert prefixes == ['planetary_monitor']
    assert analyzer['expected'] == [check_name(c) for c in CHECK_NAMES]
    # what the comparison node publishes matches the prefix
    statuses = MonitoringPipeline(load_gearset('dong2021')).statuses(0.0)
    assert len(statuses) == len(CHECK_NAMES)
    for s in statuses:
        assert any(s.name.startswith(p) for p in prefixes), s.name
        assert s.name in analyzer['expected']
