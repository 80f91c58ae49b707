"""launch/monitor.launch.py and config/diagnostic_aggregator.yaml (for real ROS installs).

Without ``launch`` (not on PyPI) the launch file is checked statically (it parses, and it
starts only executables that setup.py installs, with the installed config file) and run
against minimal stand-ins of launch/launch_ros that record what it asks for (every
parameter it sets is one the node declares). Where ``launch`` is installed,
``generate_launch_description()`` is run with the real library as well.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import yaml

from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.pipeline import (
    CHECK_NAMES,
    MonitoringPipeline,
    PipelineConfig,
    check_name,
)

REPO = Path(__file__).resolve().parents[2]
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
    return [
        kw.value.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        for kw in node.keywords
        if kw.arg == name and isinstance(kw.value, ast.Constant)
    ]


def test_launch_file_parses_and_starts_installed_executables():
    tree = ast.parse(LAUNCH.read_text(), filename=str(LAUNCH))
    functions = [n.name for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert 'generate_launch_description' in functions
    executables = _keyword_constants(tree, 'executable')
    assert sorted(executables) == [
        'opcua_bridge',
        'sensor_node',
        'simulator_node',
        'spectral_comparison_node',
    ]
    assert set(executables) <= _console_scripts()
    # node names = executables, so the /**/<node> sections of monitor.yaml apply
    assert sorted(_keyword_constants(tree, 'name')) == sorted(executables)
    strings = {
        n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)
    }
    assert 'monitor.yaml' in strings and (REPO / 'config' / 'monitor.yaml').is_file()
    assert 'planetary_monitor' in strings
    declared = [
        c.args[0].value
        for c in ast.walk(tree)
        if isinstance(c, ast.Call) and getattr(c.func, 'id', '') == 'DeclareLaunchArgument'
    ]
    assert {'gearset', 'source', 'profile', 'namespace'} <= set(declared)


def test_setup_installs_the_launch_and_config_files():
    text = (REPO / 'setup.py').read_text()
    assert "glob('launch/*.launch.py')" in text and "glob('config/*.yaml')" in text
    assert {
        'simulator_node',
        'sensor_node',
        'spectral_comparison_node',
        'monitor',
    } <= _console_scripts()


def test_generate_launch_description_with_launch_installed():
    reason = 'launch is not on PyPI; runs on a real ROS install'
    launch = pytest.importorskip('launch', reason=reason)
    if not hasattr(launch, 'LaunchDescription'):
        # only the repository's own launch/ directory, imported as a namespace package
        pytest.skip(reason)
    import importlib.util

    from launch_ros.actions import Node

    from launch import LaunchDescription

    spec = importlib.util.spec_from_file_location('monitor_launch', LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    ld = module.generate_launch_description()
    assert isinstance(ld, LaunchDescription)
    nodes = [e for e in ld.entities if isinstance(e, Node)]
    assert len(nodes) == 3
    names = {a.name for a in ld.get_launch_arguments()}
    assert {'gearset', 'source', 'profile', 'namespace', 'params_file'} <= names


# --------------------------------------------------------------------------- stub launch
class _Recorder:
    """Stands in for a launch/launch_ros class: keeps its constructor arguments."""

    made: list = []

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs
        type(self).made.append(self)


def _stub_modules():
    """Minimal stand-ins for launch and launch_ros: just enough to run the launch file's
    generate_launch_description() and see what it asks for."""
    import types

    kinds = {}
    mods = {}
    for modname, classes in (
        ('launch', ['LaunchDescription']),
        ('launch.actions', ['DeclareLaunchArgument']),
        ('launch.conditions', ['IfCondition']),
        (
            'launch.substitutions',
            ['LaunchConfiguration', 'PathJoinSubstitution', 'PythonExpression'],
        ),
        ('launch_ros', []),
        ('launch_ros.actions', ['Node']),
        ('launch_ros.substitutions', ['FindPackageShare']),
    ):
        mod = types.ModuleType(modname)
        for cls in classes:
            kinds[cls] = type(cls, (_Recorder,), {'made': []})
            setattr(mod, cls, kinds[cls])
        mods[modname] = mod
    return mods, kinds


def test_launch_description_wires_declared_parameters(monkeypatch):
    """Run generate_launch_description() against stand-ins of launch/launch_ros: each node
    gets the params file first, then only parameters that node declares; every launch
    configuration it reads is a declared argument; the default params file is the
    installed config/monitor.yaml; all nodes share the namespace argument."""
    import importlib.util
    import sys

    from planetary_monitor.nodes.param_docs import all_node_specs

    mods, kinds = _stub_modules()
    for name, mod in mods.items():
        monkeypatch.setitem(sys.modules, name, mod)
    spec = importlib.util.spec_from_file_location('monitor_launch_stub', LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    ld = module.generate_launch_description()
    assert isinstance(ld, kinds['LaunchDescription'])
    entities = ld.args[0]
    declared = {e.args[0]: e for e in entities if isinstance(e, kinds['DeclareLaunchArgument'])}
    nodes = [e for e in entities if isinstance(e, kinds['Node'])]
    specs = all_node_specs()
    assert sorted(n.kwargs['executable'] for n in nodes) == sorted(specs)
    used = {c.args[0] for c in kinds['LaunchConfiguration'].made}
    assert used <= set(declared), used - set(declared)
    for node in nodes:
        exe = node.kwargs['executable']
        assert node.kwargs['package'] == 'planetary_monitor' and node.kwargs['name'] == exe
        assert node.kwargs['namespace'].args[0] == 'namespace'
        first, *overrides = node.kwargs['parameters']
        assert isinstance(first, kinds['LaunchConfiguration']) and first.args[0] == 'params_file'
        names = {s.name for s in specs[exe]} | {'use_sim_time'}  # declared by every rclpy node
        assert all('use_sim_time' in extra for extra in overrides), exe
        for extra in overrides:
            assert set(extra) <= names, (exe, set(extra) - names)
            for key, value in extra.items():
                assert (
                    isinstance(value, kinds['LaunchConfiguration']) and value.args[0] in declared
                ), key
    default = declared['params_file'].kwargs['default_value']
    share, *rest = default.args[0]
    assert isinstance(share, kinds['FindPackageShare']) and share.args == ('planetary_monitor',)
    assert (REPO.joinpath(*rest)).is_file() and rest == ['config', 'monitor.yaml']
    # the launch arguments' defaults are valid values of the parameters they set
    defaults = {
        n: (s.default if not isinstance(s.default, tuple) else list(s.default))
        for exe in specs
        for s in specs[exe]
        for n in [s.name]
    }
    for arg in ('gearset', 'source', 'profile'):
        assert declared[arg].kwargs['default_value'] == defaults[arg], arg
    # several rigs: namespace, hardware_id ('' = the namespace) and use_sim_time are arguments
    assert declared['hardware_id'].kwargs['default_value'] == ''
    assert declared['use_sim_time'].kwargs['default_value'] == 'false'
    [comparison] = [n for n in nodes if n.kwargs['executable'] == 'spectral_comparison_node']
    assert comparison.kwargs['parameters'][1]['hardware_id'].args[0] == 'hardware_id'


# --------------------------------------------------------------------------- aggregator
def test_diagnostic_aggregator_groups_each_rig_of_a_plant_apart():
    """The aggregator config shows a plant of two rigs (/rig1, /rig2): one GenericAnalyzer
    per rig whose prefix and expected names are what that rig's comparison node publishes,
    and no status of one rig matches the other's analyzer."""
    doc = yaml.safe_load(AGGREGATOR.read_text())
    params = doc['analyzers']['ros__parameters']
    analyzers = {k: v for k, v in params.items() if isinstance(v, dict)}
    assert set(analyzers) == {'rig1', 'rig2'}
    published = {
        ns: MonitoringPipeline(load_gearset('dong2021'), PipelineConfig(namespace=ns)).statuses(
            0.0
        )
        for ns in analyzers
    }
    for ns, analyzer in analyzers.items():
        assert analyzer['type'] == 'diagnostic_aggregator/GenericAnalyzer'
        assert analyzer['startswith'] == [f'{ns}/planetary_monitor']
        assert analyzer['expected'] == [check_name(c, ns) for c in CHECK_NAMES]
        for other, statuses in published.items():
            assert len(statuses) == len(CHECK_NAMES)
            for s in statuses:
                mine = any(s.name.startswith(p) for p in analyzer['startswith'])
                assert mine == (other == ns), (ns, s.name)
                assert (s.name in analyzer['expected']) == (other == ns)
