"""package.xml is complete for rosdep: every third-party module that the package, its launch
file and its tests import is declared under its rosdep key (exec_depend for the package and
launch file, test_depend or exec_depend for the tests).

The imports are read from the source (ast, lazy imports included), so a new import without a
declaration fails here, and so does a module this table does not know yet.
"""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: import name -> rosdep key (rosdistro's rosdep/base.yaml and python.yaml; '-pip' keys
#: install the PyPI package).
ROSDEP_KEYS = {
    'rclpy': 'rclpy',
    'builtin_interfaces': 'builtin_interfaces',
    'rcl_interfaces': 'rcl_interfaces',
    'rosgraph_msgs': 'rosgraph_msgs',
    'std_msgs': 'std_msgs',
    'sensor_msgs': 'sensor_msgs',
    'diagnostic_msgs': 'diagnostic_msgs',
    'launch': 'launch',
    'launch_ros': 'launch_ros',
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'numba': 'python3-numba',
    'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib',
    'tqdm': 'python3-tqdm',
    'rosbags': 'python3-rosbags-pip',
    'pytest': 'python3-pytest',
    'hypothesis': 'python3-hypothesis',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-ros2-support-pip',
    # not in rosdistro: keys defined in rosdep/planetary_monitor.yaml
    'dask': 'python3-dask-pip',
    'distributed': 'python3-dask-pip',
    'cloudpickle': 'python3-dask-pip',  # a dependency of dask (the fleet tests use it)
    'pyarrow': 'python3-pyarrow-pip',
    'asyncua': 'python3-asyncua-pip',
    'cryptography': 'python3-cryptography',  # OPC UA client certificates (server and tests)
}
#: Optional modules: imported only inside ``try: ... except ImportError`` where used.
OPTIONAL = {'sounddevice'}
#: The tests' own modules: every module under test/ (helpers such as conftest.py,
#: gear_signals.py, ros_install.py, fleet/fleet_archive.py, and test modules that another
#: test imports, as test/nodes/test_node_docstrings.py imports test_docstrings), and the
#: test package fleet.
LOCAL_TEST_MODULES = {p.stem for p in (REPO / 'test').rglob('*.py')} | {'fleet'}


def _declared() -> dict[str, set[str]]:
    root = ET.parse(REPO / 'package.xml').getroot()
    out: dict[str, set[str]] = {}
    for tag in ('depend', 'exec_depend', 'build_depend', 'test_depend'):
        out[tag] = {e.text.strip() for e in root.findall(tag)}
    return out


def _imports(paths) -> dict[str, list[str]]:
    """Top-level third-party module -> where imported ('path:line'); also inside functions."""
    found: dict[str, list[str]] = {}
    for path in paths:
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split('.')[0]
                if top in sys.stdlib_module_names or top == 'planetary_monitor':
                    continue
                found.setdefault(top, []).append(f'{path.relative_to(REPO)}:{node.lineno}')
    return found


def _guarded_imports(paths) -> set[str]:
    """Modules imported inside a ``try`` whose handlers catch ImportError."""
    out = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.Try):
                continue
            caught = ast.unparse(ast.Tuple([h.type for h in node.handlers if h.type], ast.Load()))
            if 'ImportError' not in caught:
                continue
            for inner in node.body:
                for n in ast.walk(inner):
                    if isinstance(n, ast.Import):
                        out |= {a.name.split('.')[0] for a in n.names}
    return out


def _package_sources():
    return sorted((REPO / 'planetary_monitor').rglob('*.py')) + sorted(
        (REPO / 'launch').glob('*.py')
    )


def _check(found: dict[str, list[str]], allowed: set[str], what: str) -> list[str]:
    problems = []
    for module, where in sorted(found.items()):
        if module in OPTIONAL or module in LOCAL_TEST_MODULES:
            continue
        key = ROSDEP_KEYS.get(module)
        if key is None:
            problems.append(
                f'{module} (imported at {where[0]}): unknown here; add its rosdep key to '
                'package.xml and to ROSDEP_KEYS'
            )
        elif key not in allowed:
            problems.append(
                f'{module} (imported at {where[0]}): declare <{what}>{key}</{what}> in package.xml'
            )
    return problems


def test_package_xml_is_valid_format_3_with_an_ament_python_export():
    root = ET.parse(REPO / 'package.xml').getroot()
    assert root.tag == 'package' and root.get('format') == '3'
    assert root.findtext('name') == 'planetary_monitor'
    assert root.find('export').findtext('build_type') == 'ament_python'
    declared = _declared()
    every = [k for tag in declared.values() for k in tag]
    assert len(every) == len(set(every)), 'a key is declared twice'


def test_every_module_the_package_imports_is_an_exec_depend():
    declared = _declared()
    runtime = declared['depend'] | declared['exec_depend']
    found = _imports(_package_sources())
    assert {'rclpy', 'numba', 'rosbags', 'tqdm'} <= set(found), 'the import scan is broken'
    problems = _check(found, runtime, 'exec_depend')
    assert not problems, '\n'.join(problems)


def test_every_module_the_tests_import_is_declared():
    declared = _declared()
    allowed = declared['depend'] | declared['exec_depend'] | declared['test_depend']
    found = _imports(sorted((REPO / 'test').rglob('*.py')))
    assert 'pytest' in found, 'the import scan is broken'
    problems = _check(found, allowed, 'test_depend')
    assert not problems, '\n'.join(problems)


def test_optional_modules_are_only_imported_behind_an_import_error_guard():
    sources = _package_sources()
    found = _imports(sources)
    guarded = _guarded_imports(sources)
    for module in OPTIONAL & set(found):
        assert module in guarded, f'{module} is optional but imported unguarded: {found[module]}'


def test_the_check_catches_an_undeclared_import(tmp_path):
    probe = tmp_path / 'probe.py'
    probe.write_text('import numba\nimport not_a_known_module\n')
    global REPO
    repo, REPO = REPO, tmp_path
    try:
        problems = _check(_imports([probe]), {'python3-numpy'}, 'exec_depend')
    finally:
        REPO = repo
    assert any('declare <exec_depend>python3-numba' in p for p in problems)
    assert any('not_a_known_module' in p and 'unknown' in p for p in problems)
