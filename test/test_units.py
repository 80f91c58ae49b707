"""units: the rpm <-> rad/s <-> Hz conversions, and that the package writes none by hand."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from planetary_monitor import units
from planetary_monitor.units import (
    TWO_PI,
    hz_to_rad_s,
    hz_to_rpm,
    rad_s_to_hz,
    rad_s_to_rpm,
    rpm_to_hz,
    rpm_to_rad_s,
)

PACKAGE = Path(units.__file__).resolve().parent


def test_known_values():
    # 1500 rev/min = 25 rev/s = 50 pi rad/s
    assert rpm_to_hz(1500.0) == pytest.approx(25.0, rel=1e-15)
    assert rpm_to_rad_s(1500.0) == pytest.approx(50.0 * math.pi, rel=1e-15)
    assert rad_s_to_rpm(50.0 * math.pi) == pytest.approx(1500.0, rel=1e-15)
    assert hz_to_rpm(25.0) == pytest.approx(1500.0, rel=1e-15)
    assert rad_s_to_hz(TWO_PI * 360.0) == pytest.approx(360.0, rel=1e-15)
    assert hz_to_rad_s(1.0) == pytest.approx(TWO_PI, rel=1e-15)
    assert TWO_PI == 2.0 * math.pi


def test_round_trips_on_arrays():
    rpm = np.linspace(0.0, 10000.0, 11)
    np.testing.assert_allclose(rad_s_to_rpm(rpm_to_rad_s(rpm)), rpm, rtol=1e-14)
    np.testing.assert_allclose(hz_to_rpm(rpm_to_hz(rpm)), rpm, rtol=1e-14)
    np.testing.assert_allclose(rad_s_to_hz(rpm_to_rad_s(rpm)), rpm_to_hz(rpm), rtol=1e-14)
    np.testing.assert_allclose(hz_to_rad_s(rpm_to_hz(rpm)), rpm_to_rad_s(rpm), rtol=1e-14)


_SPEEDISH = ('rpm', 'rad', 'speed', 'hz', 'omega', 'pi', 'TWO_PI')


def _mentions_speed_or_pi(node: ast.AST) -> bool:
    for sub in ast.walk(node):
        name = (
            sub.id
            if isinstance(sub, ast.Name)
            else sub.attr
            if isinstance(sub, ast.Attribute)
            else None
        )
        if name and any(word in name.lower() for word in (w.lower() for w in _SPEEDISH)):
            return True
    return False


def _hand_written_conversions():
    """Lines of the package (outside units.py) that convert by hand: a 60 multiplying or
    dividing a speed, frequency or pi; 2 * pi written out; TWO_PI defined again."""
    found = []
    for path in sorted(PACKAGE.rglob('*.py')):
        if path == PACKAGE / 'units.py':
            continue
        tree = ast.parse(path.read_text(), filename=str(path))
        where = str(path.relative_to(PACKAGE.parent))
        for node in ast.walk(tree):
            if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Mult, ast.Div)):
                sides = (node.left, node.right)
                for a, b in (sides, sides[::-1]):
                    if isinstance(a, ast.Constant) and a.value in (60, 60.0):
                        if _mentions_speed_or_pi(b):
                            found.append(f'{where}:{node.lineno}: {ast.unparse(node)}')
                    if (
                        isinstance(a, ast.Constant)
                        and a.value in (2, 2.0)
                        and isinstance(b, ast.Attribute)
                        and b.attr == 'pi'
                    ):
                        found.append(f'{where}:{node.lineno}: {ast.unparse(node)}')
            if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == 'TWO_PI' for t in node.targets
            ):
                found.append(f'{where}:{node.lineno}: TWO_PI defined again')
            if isinstance(node, ast.Attribute) and node.attr == 'tau':
                found.append(f'{where}:{node.lineno}: {ast.unparse(node)}')
    return found


def test_the_package_converts_only_through_units():
    assert _hand_written_conversions() == []


def test_the_scan_finds_a_hand_written_conversion(tmp_path, monkeypatch):
    """The scan above can fail: a module with the old pattern is found."""
    (tmp_path / 'pkg').mkdir()
    (tmp_path / 'pkg' / 'units.py').write_text('')
    (tmp_path / 'pkg' / 'old.py').write_text(
        'import math\nTWO_PI = 2 * math.pi\ndef f(speed_rad_s):\n'
        '    return speed_rad_s * 60.0 / TWO_PI\n'
    )
    monkeypatch.setattr(__import__(__name__), 'PACKAGE', tmp_path / 'pkg')
    found = _hand_written_conversions()
    assert len(found) == 3, found
