"""The layout of planetary_monitor.nodes (issue 9): params / runtime / param_docs without an
import cycle, and every access to a private rclpy attribute in nodes/runtime.py alone.

Both checks read the source (ast), lazy imports and ``getattr(obj, '_name')`` included, so a
new module or a new private access anywhere in the package is caught.
"""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

pytest.importorskip('rclpy')

import rclpy.client  # noqa: E402
import rclpy.clock  # noqa: E402
import rclpy.context  # noqa: E402
import rclpy.executors  # noqa: E402
import rclpy.node  # noqa: E402
import rclpy.publisher  # noqa: E402
import rclpy.service  # noqa: E402
import rclpy.subscription  # noqa: E402
import rclpy.timer  # noqa: E402

PACKAGE = Path(__file__).resolve().parents[2] / 'planetary_monitor'
RUNTIME = PACKAGE / 'nodes' / 'runtime.py'
RCLPY_CLASSES = (
    rclpy.node.Node,
    rclpy.executors.Executor,
    rclpy.executors.SingleThreadedExecutor,
    rclpy.executors.MultiThreadedExecutor,
    rclpy.context.Context,
    rclpy.publisher.Publisher,
    rclpy.subscription.Subscription,
    rclpy.timer.Timer,
    rclpy.client.Client,
    rclpy.service.Service,
    rclpy.clock.Clock,
)


def _private_names(cls) -> set[str]:
    """Single-underscore attributes of an rclpy class: its members and what it sets on self."""
    names = {n for n in dir(cls) if n.startswith('_') and not n.startswith('__')}
    for klass in cls.__mro__:
        if not klass.__module__.startswith('rclpy'):
            continue
        try:
            tree = ast.parse(inspect.getsource(klass))
        except (OSError, TypeError):  # pragma: no cover - compiled class
            continue
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and isinstance(node.value, ast.Name)
                and node.value.id == 'self'
                and node.attr.startswith('_')
                and not node.attr.startswith('__')
            ):
                names.add(node.attr)
    return names


NODE_PRIVATE = _private_names(rclpy.node.Node)
RCLPY_PRIVATE = set().union(*(_private_names(c) for c in RCLPY_CLASSES))


def _modules():
    for path in sorted(PACKAGE.rglob('*.py')):
        parts = path.relative_to(PACKAGE.parent).with_suffix('').parts
        if parts[-1] == '__init__':
            parts = parts[:-1]
        yield '.'.join(parts), path, ast.parse(path.read_text(), str(path))


def _private_accesses(tree: ast.AST):
    """(line, text) of every private-rclpy access in one module."""
    node_classes = set()
    for cls in ast.walk(tree):
        if isinstance(cls, ast.ClassDef) and any(
            (isinstance(b, ast.Name) and b.id == 'Node')
            or (isinstance(b, ast.Attribute) and b.attr == 'Node')
            for b in cls.bases
        ):
            node_classes.add(cls)
    in_node_class = {
        id(n) for cls in node_classes for n in ast.walk(cls) if isinstance(n, ast.Attribute)
    }
    for n in ast.walk(tree):
        if isinstance(n, ast.Attribute) and n.attr in RCLPY_PRIVATE:
            receiver = n.value.id if isinstance(n.value, ast.Name) else ''
            if receiver not in ('self', 'cls'):
                yield n.lineno, f'.{n.attr}'
            elif id(n) in in_node_class and n.attr in NODE_PRIVATE:
                yield n.lineno, f'self.{n.attr} (a private attribute of rclpy.node.Node)'
        elif (
            isinstance(n, ast.Call)
            and isinstance(n.func, ast.Name)
            and n.func.id in ('getattr', 'setattr', 'hasattr')
            and len(n.args) > 1
            and isinstance(n.args[1], ast.Constant)
            and n.args[1].value in RCLPY_PRIVATE
            and not (isinstance(n.args[0], ast.Name) and n.args[0].id == 'self')
        ):
            yield n.lineno, f'{n.func.id}(..., {n.args[1].value!r})'
        elif isinstance(n, (ast.Import, ast.ImportFrom)):
            mods = [a.name for a in n.names] if isinstance(n, ast.Import) else [n.module or '']
            for mod in mods:
                if mod.startswith('rclpy') and any(p.startswith('_') for p in mod.split('.')):
                    yield n.lineno, f'import {mod}'
                if mod.startswith('rclpy.impl'):
                    yield n.lineno, f'import {mod}'


def test_private_rclpy_attributes_are_read_in_runtime_only():
    assert '_parameter_overrides' in NODE_PRIVATE, 'the scan does not see rclpy.node.Node'
    offenders = []
    found_in_runtime = []
    for _name, path, tree in _modules():
        hits = list(_private_accesses(tree))
        if path == RUNTIME:
            found_in_runtime = hits
        else:
            offenders += [
                f'{path.relative_to(PACKAGE.parent)}:{line}: {text}' for line, text in hits
            ]
    assert not offenders, 'private rclpy access outside nodes/runtime.py:\n' + '\n'.join(offenders)
    # the scan is live: it finds the accesses runtime.py is there for
    texts = ' '.join(t for _, t in found_in_runtime)
    for attr in ('_parameter_overrides', '_declare_parameter_common', '_executor'):
        assert attr in texts, f'the scan missed {attr} in runtime.py'


def _imports(name: str, tree: ast.AST) -> set[str]:
    """Package modules one module imports, at module level or inside functions."""
    out = set()
    package = name.rsplit('.', 1)[0]
    for n in ast.walk(tree):
        if isinstance(n, ast.Import):
            out |= {a.name for a in n.names}
        elif isinstance(n, ast.ImportFrom):
            base = n.module or ''
            if n.level:
                base = '.'.join(package.split('.')[: len(package.split('.')) - n.level + 1])
                base = f'{base}.{n.module}' if n.module else base
            out.add(base)
            out |= {f'{base}.{a.name}' for a in n.names}
    return {m for m in out if m.startswith('planetary_monitor')}


def test_nodes_package_has_no_import_cycle_and_param_docs_is_a_leaf():
    modules = {name: tree for name, _, tree in _modules()}
    graph = {name: _imports(name, tree) & set(modules) - {name} for name, tree in modules.items()}
    nodes = {m for m in modules if m.startswith('planetary_monitor.nodes.')}
    bases = (
        'planetary_monitor.nodes.params',
        'planetary_monitor.nodes.param_tables',
        'planetary_monitor.nodes.runtime',
    )
    assert set(bases) <= nodes
    for base in bases:
        reach, todo = set(), [base]
        while todo:
            for dep in graph[todo.pop()]:
                if dep not in reach:
                    reach.add(dep)
                    todo.append(dep)
        assert base not in reach, f'{base} imports itself back through {sorted(reach & nodes)}'
        node_modules = {m for m in reach if m.endswith('_node') or m.endswith('.monitor')}
        assert not node_modules, f'{base} imports node modules {sorted(node_modules)}'
    importers = [m for m, deps in graph.items() if 'planetary_monitor.nodes.param_docs' in deps]
    assert not importers, f'param_docs is a leaf; imported by {importers}'
    # the docs come from the tables, the tables are data: neither imports a node module
    assert 'planetary_monitor.nodes.param_tables' in graph['planetary_monitor.nodes.param_docs']
    docs_deps = graph['planetary_monitor.nodes.param_docs']
    assert not {m for m in docs_deps if m.endswith('_node')}, sorted(docs_deps)
