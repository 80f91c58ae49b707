"""errors: one base class for every project error, and the CLI's one-line message for it."""

from __future__ import annotations

import ast
import builtins
import inspect
from pathlib import Path

import pytest

from planetary_monitor import cli, errors
from planetary_monitor.errors import PlanetaryMonitorError

PACKAGE = Path(errors.__file__).resolve().parent
BUILTIN_EXCEPTIONS = {
    name
    for name, obj in vars(builtins).items()
    if isinstance(obj, type) and issubclass(obj, BaseException)
}
ERROR_CLASSES = [getattr(errors, name) for name in errors.__all__]


@pytest.mark.parametrize('cls', ERROR_CLASSES, ids=lambda c: c.__name__)
def test_every_error_class_derives_from_the_base(cls):
    assert inspect.isclass(cls) and issubclass(cls, PlanetaryMonitorError)


def test_the_value_errors_still_are_value_errors():
    # Callers that catch ValueError (bad values) keep working.
    for cls in (errors.GearSetError, errors.SourceError, errors.BagError, errors.BaselineError):
        assert issubclass(cls, ValueError)
    assert issubclass(errors.DaqError, errors.SourceError)


def _exception_classes_outside_errors_py():
    """(module, class, bases) of every class outside errors.py whose base is a built-in
    exception or one of errors.py's classes."""
    found = []
    for path in sorted(PACKAGE.rglob('*.py')):
        if path.name == 'errors.py' and path.parent == PACKAGE:
            continue
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef):
                bases = [b.id if isinstance(b, ast.Name) else ast.unparse(b) for b in node.bases]
                if any(b in BUILTIN_EXCEPTIONS or b in errors.__all__ for b in bases):
                    found.append((str(path.relative_to(PACKAGE)), node.name, bases))
    return found


def test_errors_have_one_home():
    """Every error class of the package lives in errors.py: one derived straight from a
    built-in exception elsewhere would escape the base class (and the CLI's one-line
    message), and one derived from a project error elsewhere is a second home."""
    stray = [(mod, name, bases) for mod, name, bases in _exception_classes_outside_errors_py()]
    assert stray == [], f'define these in planetary_monitor/errors.py: {stray}'


def test_the_modules_reexport_their_errors():
    from planetary_monitor.gearbox import analyses, gearset
    from planetary_monitor.io import bag_io, recording_import
    from planetary_monitor.monitoring import pipeline
    from planetary_monitor.sources import SourceError, daq, rig_parts

    assert gearset.GearSetError is errors.GearSetError
    assert analyses.AnalysisError is errors.AnalysisError
    assert bag_io.BagError is errors.BagError
    assert recording_import.RecordingImportError is errors.RecordingImportError
    assert not hasattr(recording_import, 'ImportError_')
    assert pipeline.BaselineError is errors.BaselineError
    assert SourceError is errors.SourceError and daq.DaqError is errors.DaqError
    assert rig_parts.ProfileError is errors.ProfileError


def _instance(cls):
    if cls is errors.GearSetError:
        return cls('gears.yaml', 'planets.count', 'must be >= 1')
    if cls is errors.BagError:
        return cls('some/bag', 'not a\nrosbag2 bag')
    return cls(f'{cls.__name__} happened')


@pytest.mark.parametrize('cls', ERROR_CLASSES, ids=lambda c: c.__name__)
def test_cli_turns_any_project_error_into_one_line(cls, monkeypatch, capsys):
    from planetary_monitor.commands import kinematics

    def boom(args):
        raise _instance(cls)

    monkeypatch.setattr(kinematics, 'run', boom)
    status = cli.main(['kinematics', 'dong2021', '--speed-rpm', '1500'])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count('\n') == 1 and err.startswith('planetary-monitor kinematics: error: ')
    assert str(_instance(cls)) in err
    assert 'Traceback' not in err


def test_bag_error_message_is_one_line():
    exc = errors.BagError('b', 'first\n  second')
    assert str(exc) == 'b: first second' and exc.problem == 'first second'


def test_debug_shows_the_traceback(monkeypatch):
    from planetary_monitor.commands import kinematics

    def boom(args):
        raise errors.SourceError('x.csv: no such file')

    monkeypatch.setattr(kinematics, 'run', boom)
    with pytest.raises(errors.SourceError):
        cli.main(['--debug', 'kinematics', 'dong2021', '--speed-rpm', '1500'])


def test_a_non_project_error_is_not_swallowed(monkeypatch):
    from planetary_monitor.commands import kinematics

    def boom(args):
        raise ZeroDivisionError('a bug, not bad input')

    monkeypatch.setattr(kinematics, 'run', boom)
    with pytest.raises(ZeroDivisionError):
        cli.main(['kinematics', 'dong2021', '--speed-rpm', '1500'])
