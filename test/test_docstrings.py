"""numpydoc docstrings of the ROS-free core (issue 9), in the manner of python-control's
``control/tests/docstrings_test.py``.

For every public function and class of the modules listed below (``__all__``, or the public
names the module defines), and every public method of those classes:

* there is a docstring;
* when the callable takes parameters, its numpydoc ``Parameters`` section (for a class: its
  ``Parameters`` or, for a dataclass, ``Attributes`` section, or the ``__init__`` docstring)
  names exactly the parameters of the signature: none missing, none that no longer exists.

``self``/``cls`` are not documented; ``*args``/``**kwargs`` are when they are named in the
section. The list of modules grows as the modules settle; the modules not in it yet are
listed in ``NOT_YET`` with the reason.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

import pytest

#: Modules whose public API is checked.
MODULES = [
    'planetary_monitor.blocks',
    'planetary_monitor.docstrings',
    'planetary_monitor.dsp.data_quality',
    'planetary_monitor.dsp.envelope',
    'planetary_monitor.dsp.gear_indicators',
    'planetary_monitor.dsp.indicators',
    'planetary_monitor.dsp.severity',
    'planetary_monitor.dsp.spectrum',
    'planetary_monitor.dsp.tsa',
    'planetary_monitor.errors',
    'planetary_monitor.fleet.discovery',
    'planetary_monitor.fleet.distributed',
    'planetary_monitor.fleet.html_report',
    'planetary_monitor.fleet.settings',
    'planetary_monitor.fleet.tables',
    'planetary_monitor.fleet.task',
    'planetary_monitor.gearbox.analyses',
    'planetary_monitor.gearbox.arclength',
    'planetary_monitor.gearbox.export',
    'planetary_monitor.gearbox.floquet',
    'planetary_monitor.gearbox.gearset',
    'planetary_monitor.gearbox.kinematics',
    'planetary_monitor.gearbox.modal',
    'planetary_monitor.gearbox.model',
    'planetary_monitor.gearbox.orbit_plots',
    'planetary_monitor.gearbox.plots',
    'planetary_monitor.gearbox.schema_docs',
    'planetary_monitor.gearbox.shooting',
    'planetary_monitor.gearbox.solvers',
    'planetary_monitor.gearbox.steady_state',
    'planetary_monitor.gearbox.structure',
    'planetary_monitor.gearbox.sweep',
    'planetary_monitor.io.bag_io',
    'planetary_monitor.io.bag_recovery',
    'planetary_monitor.io.bundled_bags',
    'planetary_monitor.io.description',
    'planetary_monitor.io.recording_import',
    'planetary_monitor.io.wire_format',
    'planetary_monitor.monitoring.alarms',
    'planetary_monitor.monitoring.baseline',
    'planetary_monitor.monitoring.checks',
    'planetary_monitor.monitoring.comparison',
    'planetary_monitor.monitoring.config',
    'planetary_monitor.monitoring.feed',
    'planetary_monitor.monitoring.figures',
    'planetary_monitor.monitoring.inbox',
    'planetary_monitor.monitoring.offline',
    'planetary_monitor.monitoring.pipeline',
    'planetary_monitor.monitoring.report',
    'planetary_monitor.monitoring.trend',
    'planetary_monitor.monitoring.window',
    'planetary_monitor.plant.opcua_server',
    'planetary_monitor.plotting',
    'planetary_monitor.reproduction.explain',
    'planetary_monitor.reproduction.report',
    'planetary_monitor.reproduction.runs',
    'planetary_monitor.reproduction.settings',
    'planetary_monitor.reproduction.verdicts',
    'planetary_monitor.sources.base',
    'planetary_monitor.sources.daq',
    'planetary_monitor.sources.factory',
    'planetary_monitor.sources.files',
    'planetary_monitor.sources.prediction',
    'planetary_monitor.sources.predictor',
    'planetary_monitor.sources.rig_parts',
    'planetary_monitor.sources.streaming',
    'planetary_monitor.sources.virtual_rig',
    'planetary_monitor.status',
    'planetary_monitor.units',
]

#: Core modules not checked yet: "N gaps" counts their public callables whose Parameters
#: section is missing or incomplete (when this list was made; the note of issue 9).
NOT_YET: dict[str, str] = {}

SECTION = re.compile(
    r'^(?P<indent>[ \t]*)(?P<name>[A-Z][A-Za-z ]+)\n(?P=indent)-{3,}[ \t]*$', re.M
)
ENTRY = re.compile(r'^(?P<names>\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::.*)?$')


def sections(doc: str) -> dict[str, list[str]]:
    """numpydoc sections of a docstring: name -> the names its entries document."""
    doc = inspect.cleandoc(doc)
    heads = list(SECTION.finditer(doc))
    out: dict[str, list[str]] = {}
    for i, head in enumerate(heads):
        end = heads[i + 1].start() if i + 1 < len(heads) else len(doc)
        body = doc[head.end() : end].split('\n')
        indent = head.group('indent')
        names: list[str] = []
        for line in body:
            if not line.strip() or not line.startswith(indent):
                continue
            rest = line[len(indent) :]
            if rest[:1].isspace():
                continue  # the description of an entry
            m = ENTRY.match(rest.rstrip())
            if m:
                names += [n.strip().lstrip('*') for n in m.group('names').split(',')]
        out[head.group('name').strip()] = names
    return out


def _parameters(obj) -> list[str] | None:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):  # builtins without a signature
        return None
    names = []
    for p in sig.parameters.values():
        if p.name in ('self', 'cls'):
            continue
        names.append(p.name)
    return names


def _is_dataclass(cls) -> bool:
    return dataclasses.is_dataclass(cls)


def public_api(module_name: str):
    """(qualified name, object, kind) of every public function, class and method."""
    module = importlib.import_module(module_name)
    names = getattr(module, '__all__', None)
    if names is None:
        names = [
            n
            for n, o in vars(module).items()
            if not n.startswith('_')
            and (inspect.isfunction(o) or inspect.isclass(o))
            and getattr(o, '__module__', None) == module_name
        ]
    for name in names:
        obj = getattr(module, name)
        if inspect.isclass(obj):
            if getattr(obj, '__module__', None) != module_name:
                continue  # re-exported from the module that defines it
            yield f'{module_name}.{name}', obj, 'class'
            # its own methods and those it inherits from the package's private bases (a
            # shared implementation such as gearbox.model._MeshOutputs is public API here)
            owners = [obj] + [
                base
                for base in obj.__mro__[1:]
                if base.__name__.startswith('_')
                and base.__module__.startswith('planetary_monitor')
            ]
            seen: set[str] = set()
            for owner in owners:
                for attr, member in vars(owner).items():
                    if attr.startswith('_') or attr in seen:
                        continue
                    seen.add(attr)
                    if isinstance(member, staticmethod | classmethod):
                        member = member.__func__
                    if inspect.isfunction(member):
                        yield f'{module_name}.{name}.{attr}', getattr(obj, attr), 'method'
        elif inspect.isfunction(obj) and getattr(obj, '__module__', None) == module_name:
            yield f'{module_name}.{name}', obj, 'function'


def problems(qualname: str, obj, kind: str) -> list[str]:
    doc = inspect.getdoc(obj) if kind != 'class' else obj.__doc__
    if kind == 'class' and issubclass(obj, BaseException):
        params = _parameters(obj.__init__) if '__init__' in vars(obj) else []
    elif kind == 'class':
        if getattr(obj, '_is_protocol', False):  # a typing.Protocol: no constructor
            params = []
        elif issubclass(obj, tuple) and hasattr(obj, '_fields'):  # NamedTuple
            params = list(obj._fields)
        elif '__init__' in vars(obj) or _is_dataclass(obj):
            params = _parameters(obj) or []
        else:
            params = []
    else:
        params = _parameters(obj)
        if params is None:
            return []
    if not doc or not doc.strip():
        return [f'{qualname}: no docstring']
    found = sections(doc)
    if kind == 'class':
        init_doc = inspect.getdoc(vars(obj).get('__init__')) if '__init__' in vars(obj) else ''
        found_init = sections(init_doc) if init_doc else {}
        documented = (
            found.get('Parameters')
            or found_init.get('Parameters')
            or found.get('Attributes')
            or []
        )
    else:
        documented = found.get('Parameters', [])
    if not params:
        return []
    out = []
    missing = [p for p in params if p not in documented]
    stale = [d for d in documented if d not in params]
    if missing:
        out.append(f'{qualname}: parameters not documented: {", ".join(missing)}')
    if stale and kind != 'class':
        out.append(f'{qualname}: documented but not parameters: {", ".join(stale)}')
    return out


@pytest.mark.parametrize('module_name', MODULES)
def test_public_api_documents_its_parameters(module_name):
    found = [p for q, o, k in public_api(module_name) for p in problems(q, o, k)]
    assert found == [], '\n'.join(found)


def test_every_core_module_is_checked_or_listed():
    """A new module of the core joins MODULES (or NOT_YET, with its reason)."""
    import pkgutil

    import planetary_monitor

    core = set()
    for info in pkgutil.walk_packages(planetary_monitor.__path__, 'planetary_monitor.'):
        top = info.name.split('.')[1]
        if top in ('nodes', 'commands', 'cli', '__main__') or info.ispkg:
            continue
        core.add(info.name)
    unlisted = sorted(core - set(MODULES) - set(NOT_YET))
    assert unlisted == [], f'add to MODULES or NOT_YET: {unlisted}'


def test_the_checks_can_fail():
    def documented(a, b):
        """Do it.

        Parameters
        ----------
        a : float
            The first [m].
        c : int
            Gone.
        """

    def undocumented(x):
        """Do it without saying with what."""

    assert problems('documented', documented, 'function') == [
        'documented: parameters not documented: b',
        'documented: documented but not parameters: c',
    ]
    assert problems('undocumented', undocumented, 'function') == [
        'undocumented: parameters not documented: x'
    ]
    assert problems('nodoc', lambda x: x, 'function') == ['nodoc: no docstring']


def test_sections_parse_numpydoc():
    doc = """Summary.

    Parameters
    ----------
    x, y : ndarray
        Coordinates [m].
    *args : float
        More.

    Returns
    -------
    float
        The value.
    """
    assert sections(doc) == {'Parameters': ['x', 'y', 'args'], 'Returns': ['float']}
