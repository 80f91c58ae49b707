"""The import architecture of planetary_monitor (issue 9, docs/architecture.md).

Every module's imports are read with ``ast`` (lazy imports inside functions included, and
``if TYPE_CHECKING:`` blocks too: they are read by type checkers and tell the same story).
Three rules:

1. no import cycle anywhere in the package;
2. imports only point down the layer order (a module may import its own layer and any layer
   below);
3. nothing outside ``nodes/`` and ``commands/`` imports rclpy (or launch, ament_index), even
   lazily; the ROS message packages only lazily (the wire-format codec builds and reads
   message objects), so that the core imports and runs without ROS 2;
4. no module imports another package module's private (``_name``) names: what two modules
   share has a public, documented name in the module that owns it.
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / 'planetary_monitor'
ROOT = 'planetary_monitor'

#: Bottom to top; the key is the first part after ``planetary_monitor.`` (a module or a
#: sub-package); ``''`` is the package's own ``__init__``.
LAYERS: dict[str, int] = {
    '': 0,
    'units': 0,
    'blocks': 0,
    'errors': 0,
    'status': 0,
    'plotting': 0,
    'docstrings': 0,
    'gearbox': 1,
    'dsp': 1,
    'sources': 2,
    'io': 3,
    'monitoring': 4,
    'reproduction': 5,
    'fleet': 5,
    'plant': 5,
    'nodes': 6,
    'commands': 7,
    'cli': 8,
    '__main__': 8,
}
ROS_ALLOWED = {'nodes', 'commands'}
#: The ROS 2 client library and runtime: only nodes/ and commands/ import them.
ROS_RUNTIME = {'rclpy', 'rpyutils', 'launch', 'launch_ros', 'ament_index_python'}
#: ROS 2 message packages: the core may import them only inside a function.
ROS_MESSAGES = {
    'rcl_interfaces',
    'rosidl_runtime_py',
    'std_msgs',
    'sensor_msgs',
    'diagnostic_msgs',
    'builtin_interfaces',
    'rosgraph_msgs',
}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix('').parts)
    if parts[-1] == '__init__':
        parts = parts[:-1]
    return '.'.join(parts)


@cache
def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob('*.py'))}


def _is_package(name: str) -> bool:
    return modules()[name].name == '__init__.py'


def _resolve(name: str) -> str | None:
    """The package module an imported dotted name refers to (longest existing prefix)."""
    parts = name.split('.')
    while parts:
        candidate = '.'.join(parts)
        if candidate in modules():
            return candidate
        parts.pop()
    return None


def _from_module(node: ast.ImportFrom, package: str) -> str:
    """The absolute name of the module a ``from ... import`` reads (relative ones resolved
    against ``package``, the importing module's package)."""
    if not node.level:
        return node.module or ''
    base = package.split('.')
    base = base[: len(base) - (node.level - 1)]
    return '.'.join(base + ([node.module] if node.module else []))


@cache
def imports(name: str) -> tuple[tuple[str, int, bool], ...]:
    """(imported dotted name, line, inside a function) of every import of a module."""
    tree = ast.parse(modules()[name].read_text(encoding='utf-8'))
    package = name if _is_package(name) else name.rpartition('.')[0]
    found = []

    def visit(node: ast.AST, lazy: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = lazy or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            if isinstance(child, ast.Import):
                found.extend((a.name, child.lineno, lazy) for a in child.names)
            elif isinstance(child, ast.ImportFrom):
                mod = _from_module(child, package)
                for a in child.names:
                    # ``from pkg import sub`` imports the module pkg.sub when there is one.
                    full = f'{mod}.{a.name}'
                    found.append((full if full in modules() else mod, child.lineno, lazy))
            visit(child, inner)

    visit(tree, False)
    return tuple(found)


def internal_graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in modules()}
    for m in modules():
        for target, _, _ in imports(m):
            if target == ROOT or target.startswith(ROOT + '.'):
                dep = _resolve(target)
                if dep and dep != m:
                    graph[m].add(dep)
    return graph


def layer_key(name: str) -> str:
    return name.split('.')[1] if '.' in name else ''


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's algorithm: the components of more than one module (the cycles)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph[v]:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_every_module_has_a_layer():
    unknown = sorted({layer_key(m) for m in modules()} - set(LAYERS))
    assert unknown == [], f'add these to LAYERS here and to docs/architecture.md: {unknown}'


def test_no_import_cycle():
    assert strongly_connected(internal_graph()) == []


def test_imports_point_down_the_layers():
    upward = []
    for m in modules():
        for target, line, lazy in imports(m):
            dep = _resolve(target) if target.startswith(ROOT) else None
            if dep is None or dep == m:
                continue
            if LAYERS[layer_key(dep)] > LAYERS[layer_key(m)]:
                how = 'lazily ' if lazy else ''
                upward.append(f'{m}:{line} imports {how}{dep}')
    assert upward == []


def test_only_nodes_and_commands_import_ros():
    offenders = []
    for m in modules():
        if layer_key(m) in ROS_ALLOWED:
            continue
        for target, line, lazy in imports(m):
            top = target.split('.')[0]
            if top in ROS_RUNTIME or (top in ROS_MESSAGES and not lazy):
                offenders.append(f'{m}:{line} imports {target}' + (' (lazily)' if lazy else ''))
    assert offenders == []


def test_the_core_imports_without_ros():
    """Every core module imports in a process where rclpy and the message packages are
    missing (the rule above, checked by running it)."""
    import subprocess
    import sys

    core = sorted(m for m in modules() if layer_key(m) not in ROS_ALLOWED | {'cli', '__main__'})
    blocked = sorted(ROS_RUNTIME | ROS_MESSAGES)
    code = (
        'import sys\n'
        f'for name in {blocked!r}:\n'
        '    sys.modules[name] = None\n'
        'import importlib\n'
        f'for m in {core!r}:\n'
        '    importlib.import_module(m)\n'
        'print("ok")\n'
    )
    run = subprocess.run(
        [sys.executable, '-c', code],
        cwd=PACKAGE.parent,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0 and run.stdout.strip() == 'ok', run.stderr[-2000:]


def private_imports(name: str) -> list[tuple[str, str, int]]:
    """(owner module, private name, line) of every ``from owner import _name`` of a module
    (lazy ones included) and every ``owner._name`` read through a module it imported."""
    tree = ast.parse(modules()[name].read_text(encoding='utf-8'))
    package = name if _is_package(name) else name.rpartition('.')[0]
    found = []
    bound: dict[str, str] = {}  # local name -> the package module it is bound to

    def private(attr: str) -> bool:
        return attr.startswith('_') and not attr.startswith('__')

    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            mod = _from_module(node, package)
            if mod not in modules():
                continue
            for a in node.names:
                if f'{mod}.{a.name}' in modules():
                    bound[a.asname or a.name] = f'{mod}.{a.name}'
                elif private(a.name):
                    found.append((mod, a.name, node.lineno))
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.asname and a.name in modules():
                    bound[a.asname] = a.name
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and private(node.attr)
            and isinstance(node.value, ast.Name)
            and node.value.id in bound
        ):
            found.append((bound[node.value.id], node.attr, node.lineno))
    return [f for f in found if f[0] != name]


def test_no_module_imports_another_modules_private_names():
    bad = [
        f'{modules()[m].relative_to(PACKAGE.parent)}:{line}: {owner}.{attr}'
        for m in modules()
        for owner, attr, line in private_imports(m)
    ]
    assert not bad, 'private names of another module (give them a public home):\n' + '\n'.join(bad)


def test_the_checks_see_lazy_and_relative_imports(tmp_path, monkeypatch):
    """The rules can fail: a lazy upward import, a cycle and a lazy rclpy import are found."""
    pkg = tmp_path / 'planetary_monitor'
    (pkg / 'gearbox').mkdir(parents=True)
    (pkg / '__init__.py').write_text('')
    (pkg / 'units.py').write_text('def f():\n    import rclpy\n    from .gearbox import a\n')
    (pkg / 'gearbox' / '__init__.py').write_text('')
    (pkg / 'gearbox' / 'a.py').write_text('from planetary_monitor.gearbox import b\n')
    (pkg / 'gearbox' / 'b.py').write_text(
        'from . import a\n\n\ndef g():\n    from .a import _x\n\n    return a._Y\n'
    )
    monkeypatch.setattr(__import__(__name__), 'PACKAGE', pkg)
    modules.cache_clear()
    imports.cache_clear()
    try:
        graph = internal_graph()
        assert graph['planetary_monitor.units'] == {'planetary_monitor.gearbox.a'}
        assert strongly_connected(graph) == [
            ['planetary_monitor.gearbox.a', 'planetary_monitor.gearbox.b']
        ]
        with pytest.raises(AssertionError, match='imports lazily planetary_monitor.gearbox.a'):
            test_imports_point_down_the_layers()
        with pytest.raises(AssertionError, match='rclpy'):
            test_only_nodes_and_commands_import_ros()
        assert private_imports('planetary_monitor.gearbox.b') == [
            ('planetary_monitor.gearbox.a', '_x', 5),
            ('planetary_monitor.gearbox.a', '_Y', 7),
        ]
    finally:
        modules.cache_clear()
        imports.cache_clear()


def test_the_layers_are_the_documented_ones():
    """docs/architecture.md's table names every layer key with its number."""
    text = (PACKAGE.parent / 'docs' / 'architecture.md').read_text(encoding='utf-8')
    for key, layer in LAYERS.items():
        if key:
            assert f'| {layer} |' in text and f'`{key}`' in text, key
