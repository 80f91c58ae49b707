"""Gear-set robustness: plausible ranges, one-line YAML errors, and loading never raising
anything but :class:`GearSetError` (property-based, hypothesis)."""

from __future__ import annotations

import copy
import math

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planetary_monitor.cli import main
from planetary_monitor.errors import PlanetaryMonitorError
from planetary_monitor.gearbox.gearset import (
    PARALLEL_SCHEMA,
    PLAUSIBLE_RANGES,
    SCHEMA,
    GearSetError,
    apply_overrides,
    gearset_from_dict,
    load_gearset,
    plausible_range,
    plausible_ranges_markdown,
)


@pytest.fixture(scope='module')
def raw():
    return load_gearset('dong2021').to_dict()


def _numeric_keys(children, prefix=''):
    for name, field in children.items():
        key = prefix + name
        if field.kind in ('float', 'int'):
            yield key
        elif field.kind == 'float_list':
            yield key + '[i]'
        elif field.kind == 'section':
            yield from _numeric_keys(field.children, key + '.')
        elif field.kind == 'section_list':
            yield from _numeric_keys(field.children, key + '[i].')


@pytest.mark.parametrize('schema', [SCHEMA, PARALLEL_SCHEMA], ids=['planetary', 'parallel'])
def test_every_number_has_a_plausible_range(schema):
    keys = [k.replace('[i]', '[0]') for k in _numeric_keys(schema)]
    missing = [k for k in keys if plausible_range(k) is None]
    assert not missing, f'numbers without a plausible range: {missing}'


def test_ranges_are_documented(repo_root):
    text = (repo_root / 'docs/reliability.md').read_text()
    assert plausible_ranges_markdown() in text, 'regenerate it from plausible_ranges_markdown()'
    assert len(PLAUSIBLE_RANGES) == plausible_ranges_markdown().count('\n| `')


def test_absurd_stiffness_is_rejected_with_one_line(capsys):
    # Defect 5 of issue 14: this exited 0 and `modes` reported 4.2e149 Hz.
    rc = main(['modes', 'dong2021', '--set', 'meshes.sun_planet.mean_stiffness_n_per_m=1e300'])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count('\n') == 1
    assert 'meshes.sun_planet.mean_stiffness_n_per_m' in err and 'plausible range' in err


@pytest.mark.parametrize(
    ('override', 'key'),
    [
        ('geometry.module_m=2.0', 'geometry.module_m'),
        ('members.sun.mass_kg=1e9', 'members.sun.mass_kg'),
        ('supports.planet.clearance_m=0.5', 'supports.planet.clearance_m'),
        ('meshes.ring_planet.stiffness_harmonics[0].phase_rad=100', 'phase_rad'),
        ('planets.count=500', 'planets.count'),
    ],
)
def test_implausible_values_name_key_and_range(override, key):
    with pytest.raises(GearSetError, match='plausible range') as info:
        load_gearset('dong2021', [override])
    assert key in str(info.value) and '\n' not in str(info.value)


def test_range_bounds_are_inclusive(raw):
    tree = copy.deepcopy(raw)
    tree['meshes']['sun_planet']['mean_stiffness_n_per_m'] = 1e12
    assert gearset_from_dict(tree).meshes.sun_planet.mean_stiffness_n_per_m == 1e12


@pytest.mark.parametrize(
    'text',
    [
        'name: x\ngeometry: [1, 2\nplanets: 3\n',
        'name: x\n  geometry: 1\n',
        'name: "unterminated\n',
        'a: b: c\n',
        'name: x\n\tgeometry: 1\n',
    ],
)
def test_yaml_syntax_errors_are_one_line(tmp_path, text, capsys):
    # Defect 6 of issue 14: PyYAML's errors printed 4-8 lines.
    path = tmp_path / 'broken.yaml'
    path.write_text(text)
    with pytest.raises(GearSetError) as info:
        load_gearset(path)
    message = str(info.value)
    assert '\n' not in message
    assert message.startswith(f'{path}: not valid YAML: line ')
    assert ', column ' in message
    assert main(['modes', str(path)]) == 2
    assert capsys.readouterr().err.count('\n') == 1


@pytest.mark.parametrize(
    ('content', 'reason'),
    [(b'name: 2001-02-30\n', 'day is out of range'), (b'\xff\xfe\x00', 'not UTF-8')],
)
def test_unreadable_content_is_a_gearset_error(tmp_path, content, reason):
    path = tmp_path / 'odd.yaml'
    path.write_bytes(content)
    with pytest.raises(GearSetError, match=reason):
        load_gearset(path)


@settings(max_examples=100, deadline=None)
@given(content=st.binary(max_size=64))
def test_loading_arbitrary_bytes_raises_only_gearset_error(tmp_path_factory, content):
    path = tmp_path_factory.mktemp('fuzz') / 'g.yaml'
    path.write_bytes(content)
    with pytest.raises(GearSetError):
        load_gearset(path)


def test_bad_yaml_override_is_one_line():
    with pytest.raises(GearSetError) as info:
        load_gearset('dong2021', ['planets.count=[1, 2'])
    assert '\n' not in str(info.value) and 'line 1, column' in str(info.value)


def test_gearset_error_is_a_planetary_monitor_error():
    assert issubclass(GearSetError, PlanetaryMonitorError)
    assert issubclass(GearSetError, ValueError)


# --------------------------------------------------------------------------- properties

_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)
_values = st.recursive(
    _scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=8,
)


def _paths(tree, prefix=()):
    """Every path into the nested dict/list tree (as tuples of keys and indices)."""
    items = tree.items() if isinstance(tree, dict) else enumerate(tree)
    for key, value in items:
        yield prefix + (key,)
        if isinstance(value, (dict, list)):
            yield from _paths(value, prefix + (key,))


def _numbers(tree, prefix=''):
    """(dotted key, value) of every number in a validated tree."""
    for name, value in tree.items():
        key = prefix + name
        if isinstance(value, dict):
            yield from _numbers(value, key + '.')
        elif isinstance(value, list):
            for i, item in enumerate(value):
                if isinstance(item, dict):
                    yield from _numbers(item, f'{key}[{i}].')
                else:
                    yield f'{key}[{i}]', item
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            yield key, value


@st.composite
def _mutated(draw, base):
    tree = copy.deepcopy(base)
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        paths = list(_paths(tree))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = tree
        for part in path[:-1]:
            parent = parent[part]
        action = draw(st.sampled_from(['replace', 'delete', 'scale', 'add']))
        if action == 'delete':
            del parent[path[-1]]
        elif action == 'scale' and isinstance(parent[path[-1]], (int, float)):
            factor = draw(st.sampled_from([-1.0, 0.0, 1e-300, 1e300, 10.0, math.inf, math.nan]))
            parent[path[-1]] = parent[path[-1]] * factor
        elif action == 'add' and isinstance(parent, dict):
            parent[draw(st.text(max_size=8))] = draw(_values)
        else:
            parent[path[-1]] = draw(_values)
    return tree


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_loading_mutated_trees_raises_only_gearset_error(raw, data):
    tree = data.draw(_mutated(raw))
    try:
        gs = gearset_from_dict(tree, 'fuzz')
    except GearSetError as exc:
        assert '\n' not in str(exc)
        return
    # Accepted: then every number is finite and within its plausible range.
    for key, value in _numbers(gs.to_dict()):
        assert math.isfinite(value), key
        low, high = plausible_range(key)
        assert low <= value <= high, key


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=200))
def test_loading_arbitrary_text_raises_only_gearset_error(tmp_path_factory, text):
    path = tmp_path_factory.mktemp('fuzz') / 'g.yaml'
    path.write_text(text, encoding='utf-8')
    with pytest.raises(GearSetError) as info:
        load_gearset(path)
    assert '\n' not in str(info.value)


@settings(max_examples=200, deadline=None)
@given(
    key=st.sampled_from(
        ['planets.count', 'geometry.module_m', 'faults[0].severity', 'meshes.x', 'a[1].b', '']
    ),
    value=st.text(max_size=20),
)
def test_overrides_raise_only_gearset_error(raw, key, value):
    try:
        tree = apply_overrides(raw, [f'{key}={value}'])
        gearset_from_dict(tree, 'fuzz')
    except GearSetError as exc:
        assert '\n' not in str(exc)


def test_yaml_dump_of_accepted_tree_reloads(tmp_path, raw):
    path = tmp_path / 'again.yaml'
    path.write_text(yaml.safe_dump(raw))
    assert load_gearset(path).to_dict() == raw


def test_unsafe_yaml_tags_are_refused_in_one_line(tmp_path):
    # Probe case: a gear set must never construct Python objects (yaml.SafeLoader).
    path = tmp_path / 'evil.yaml'
    marker = tmp_path / 'ran'
    path.write_text(f'name: !!python/object/apply:os.system ["touch {marker}"]\n')
    with pytest.raises(GearSetError, match='not valid YAML: line 1, column 7') as info:
        load_gearset(path)
    assert '\n' not in str(info.value) and not marker.exists()
