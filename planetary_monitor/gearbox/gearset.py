"""Gear-set files: the schema, loading, ``--set`` overrides and validation.

A gear-set file is YAML with nested sections and SI units in the key names
(``mass_kg``, ``mean_stiffness_n_per_m``). :data:`SCHEMA` is the single source of
truth: it lists every key with its type, default, constraint and meaning; the
loader rejects a file that does not follow it, naming the file, the dotted key
and the reason, and the schema tables of docs/gearsets.md are generated from it
(:func:`schema_markdown`, written by :mod:`planetary_monitor.gearbox.schema_docs`).

Loading returns a :class:`GearSet`: read-only nested sections with attribute
access (``gs.members.sun.mass_kg``) plus derived geometry (base radii, planet
position angles, equivalent masses ``m_e = I / r_b**2``).
"""

from __future__ import annotations

import copy
import math
import os
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from planetary_monitor.errors import GearSetError
from planetary_monitor.units import TWO_PI

__all__ = [
    'GearSetError',
    'GearSet',
    'Section',
    'SCHEMA',
    'PARALLEL_SCHEMA',
    'PLAUSIBLE_RANGES',
    'plausible_range',
    'plausible_ranges_markdown',
    'OSCILLATOR_SCHEMA',
    'MESH_OSCILLATORS_SCHEMA',
    'KIND_SCHEMAS',
    'DYNAMIC_KINDS',
    'load_gearset',
    'gearset_from_dict',
    'apply_overrides',
    'parse_override',
    'bundled_gearsets',
    'resolve_gearset_path',
    'schema_markdown',
    'yaml_error_text',
    'yaml_load',
]


# --------------------------------------------------------------------------- YAML
class _Loader(yaml.SafeLoader):
    """SafeLoader that reads floats the YAML 1.2 way, so ``1e9`` and ``10e-6`` are
    numbers (PyYAML's YAML 1.1 resolver reads them as strings)."""


_Loader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list('-+0123456789.'),
)


def yaml_load(text: str) -> Any:
    """Parse YAML text the YAML 1.2 way for floats (``1e9``, ``10e-6`` are numbers).

    Parameters
    ----------
    text : str
        YAML document.

    Returns
    -------
    object
        The parsed tree (mappings, lists, scalars); None for an empty document.

    Raises
    ------
    yaml.YAMLError
        On a syntax error (:func:`yaml_error_text` makes it one line).
    """
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader is a SafeLoader


def yaml_error_text(exc: yaml.YAMLError) -> str:
    """One line for a YAML syntax error: ``line L, column C: <problem> (<context>)``.

    PyYAML's own text spans 4-8 lines (the marks with a quoted excerpt of the file); the
    line and column (1-based) and the reason are all a user needs to find it.

    Parameters
    ----------
    exc : yaml.YAMLError
        The error PyYAML raised.

    Returns
    -------
    str
        The message, without the location when PyYAML gives none.
    """
    mark = getattr(exc, 'problem_mark', None) or getattr(exc, 'context_mark', None)
    problem = getattr(exc, 'problem', None) or ''
    context = getattr(exc, 'context', None) or ''
    reason = ' '.join(str(problem or exc).split())
    if context and context != problem:
        reason += f' ({" ".join(str(context).split())})'
    where = f'line {mark.line + 1}, column {mark.column + 1}: ' if mark is not None else ''
    return where + reason


# --------------------------------------------------------------------------- schema
_REQUIRED = object()


@dataclass(frozen=True)
class Field:
    """One key of the schema.

    ``kind`` is one of 'float', 'int', 'bool', 'str', 'float_list', 'section',
    'section_list'. ``check`` returns an error text or None. ``default`` may be
    ``None`` (optional, no value) or :data:`_REQUIRED`.
    """

    kind: str
    doc: str
    default: Any = _REQUIRED
    check: Callable[[Any], str | None] | None = None
    children: Mapping[str, Field] | None = None
    choices: tuple[str, ...] | None = None
    unit: str = ''


def _positive(v):
    return None if v > 0 else f'must be > 0, got {v!r}'


def _non_negative(v):
    return None if v >= 0 else f'must be >= 0, got {v!r}'


def _fraction(v):
    return None if 0.0 <= v <= 1.0 else f'must be within [0, 1], got {v!r}'


def _pressure_angle(v):
    return (
        None if 5.0 <= v <= 45.0 else f'pressure angle must be within [5, 45] degrees, got {v!r}'
    )


def _at_least(n):
    def check(v):
        return None if v >= n else f'must be >= {n}, got {v!r}'

    return check


def _harmonic_amplitude(v):
    return (
        None
        if -1.0 < v < 1.0
        else f'relative harmonic amplitude must be within (-1, 1), got {v!r}'
    )


def _harmonics(doc: str) -> Field:
    return Field(
        'section_list',
        doc,
        default=(),
        children={
            'amplitude': Field(
                'float',
                'relative amplitude of harmonic l (fraction of the mean)',
                check=_harmonic_amplitude,
            ),
            'phase_rad': Field('float', 'phase of harmonic l', default=0.0, unit='rad'),
        },
    )


def _mesh(name: str, eq_stiff: str) -> Field:
    return Field(
        'section',
        f'{name} mesh (every planet has one)',
        children={
            'mean_stiffness_n_per_m': Field(
                'float', f'mean mesh stiffness k_m ({eq_stiff})', check=_positive, unit='N/m'
            ),
            'stiffness_harmonics': _harmonics(
                'harmonics k_l, lambda_l of k(t) = k_m (1 + sum k_l cos(l w_m t + lambda_l)) (Eq. '
                '20)'
            ),
            'damping_ratio': Field(
                'float',
                'mesh damping ratio xi; c = 2 xi sqrt(k_m / (1/m_e1 + 1/m_e2)) (Eq. 23)',
                check=_non_negative,
            ),
            'backlash_m': Field(
                'float',
                'half-width b of the backlash dead zone f(delta) (Eq. 22)',
                check=_non_negative,
                unit='m',
            ),
            'transmission_error': Field(
                'section',
                'static transmission error e(t) = e_0 (1 + sum e_l sin(l w_m t + phi_l)) (Eq. 21)',
                default={},
                children={
                    'mean_m': Field('float', 'mean transmission error e_0', default=0.0, unit='m'),
                    'harmonics': _harmonics('harmonics e_l, phi_l of e(t)'),
                },
            ),
        },
    )


def _zero_or_more(doc: str, unit: str) -> Field:
    """An optional float key >= 0 that defaults to 0."""
    return Field('float', doc, default=0.0, check=_non_negative, unit=unit)


def _support(name: str, torsional: bool, clearance: bool = True, required: bool = True) -> Field:
    children = {
        'stiffness_n_per_m': Field(
            'float', f'{name} support stiffness, x and y', check=_positive, unit='N/m'
        ),
        'damping_n_s_per_m': _zero_or_more(f'{name} support damping, x and y', 'N s/m'),
    }
    if clearance:
        children['clearance_m'] = _zero_or_more(
            f'{name} support clearance (dead-zone half-width), x and y', 'm'
        )
    if torsional:
        children['torsional_stiffness_n_per_m'] = _zero_or_more(
            f'{name} torsional stiffness in translational units (k_u acting on u = r theta)',
            'N/m',
        )
        children['torsional_damping_n_s_per_m'] = _zero_or_more(
            f'{name} torsional damping in translational units', 'N s/m'
        )
    return Field(
        'section',
        f'{name} support (bearing)',
        children=children,
        default=_REQUIRED if required else None,
    )


def _member(name: str, required: bool = True) -> Field:
    return Field(
        'section',
        f'{name}: mass and rotary inertia (give inertia_kg_m2 or equivalent_mass_kg)',
        default=_REQUIRED if required else None,
        children={
            'mass_kg': Field('float', f'{name} mass', check=_positive, unit='kg'),
            'inertia_kg_m2': Field(
                'float',
                f'{name} polar moment of inertia I',
                default=None,
                check=_positive,
                unit='kg m^2',
            ),
            'equivalent_mass_kg': Field(
                'float',
                f'{name} I / r^2 (r: base radius; carrier: planet-centre radius)',
                default=None,
                check=_positive,
                unit='kg',
            ),
        },
    )


#: Physics options (off by default; issue 12, docs/model.md "Physics options"), keys of the
#: ``excitation`` section.
PHYSICS_OPTIONS: dict[str, Field] = {
    'force_harmonics_absolute': Field(
        'bool',
        'read f_l as Eq. 14 prints it: absolute, in units of the F_1 = 1 force '
        '(false: relative to F_1, F_m = F_1 (1 + sum f_l cos))',
        default=False,
    ),
    'centrifugal_preload': Field(
        'bool',
        'add the centrifugal planet preload m_p r_c Omega_c^2 (radial, carrier frame; '
        'Omega_c = 2 pi f_c from the input speed)',
        default=False,
    ),
}


SCHEMA: dict[str, Field] = {
    'schema_version': Field(
        'int',
        'gear-set schema version (1)',
        default=1,
        check=lambda v: (
            None if v == 1 else f'unsupported schema version {v!r} (this build reads 1)'
        ),
    ),
    'name': Field(
        'str',
        'short name of the gear set',
        check=lambda v: None if v.strip() else 'must not be empty',
    ),
    'description': Field('str', 'free text', default=''),
    'source': Field('str', 'where the numbers come from', default=''),
    'kind': Field(
        'str',
        'gear-train type: a planetary stage, or a single parallel-shaft stage '
        '(then the keys are those of PARALLEL_SCHEMA)',
        default='planetary',
        choices=('planetary', 'parallel'),
    ),
    'geometry': Field(
        'section',
        'tooth numbers and tooth geometry',
        children={
            'module_m': Field('float', 'normal module', check=_positive, unit='m'),
            'sun_teeth': Field('int', 'sun tooth count Z_s', check=_at_least(6)),
            'planet_teeth': Field('int', 'planet tooth count Z_p', check=_at_least(6)),
            'ring_teeth': Field('int', 'ring tooth count Z_r = Z_s + 2 Z_p', check=_at_least(12)),
            'sun_pressure_angle_deg': Field(
                'float',
                'operating pressure angle alpha_s of the sun-planet mesh',
                check=_pressure_angle,
                unit='deg',
            ),
            'ring_pressure_angle_deg': Field(
                'float',
                'operating pressure angle alpha_r of the ring-planet mesh',
                check=_pressure_angle,
                unit='deg',
            ),
            'carrier_radius_m': Field(
                'float',
                'radius of the planet centres; default module (Z_s + Z_p) / 2',
                default=None,
                check=_positive,
                unit='m',
            ),
        },
    ),
    'planets': Field(
        'section',
        'planet arrangement',
        children={
            'count': Field('int', 'number of planets N', check=_at_least(1)),
            'position_angles_deg': Field(
                'float_list',
                'planet position angles psi_n; default equally spaced 360 n / N',
                default=None,
                unit='deg',
            ),
            'mesh_phasing': Field(
                'bool',
                'apply planet mesh phasing (sun-planet Z_s psi_n / 2 pi, ring-planet Z_r psi_n / '
                '2 pi cycles)',
                default=False,
            ),
            'sun_ring_phase_cycles': Field(
                'float',
                "with mesh phasing: phase of each planet's ring-planet mesh "
                'relative to its sun-planet mesh, in mesh cycles (0: both start together)',
                default=0.0,
                unit='cycles',
            ),
        },
    ),
    'members': Field(
        'section',
        'inertial properties',
        children={
            'sun': _member('sun'),
            'planet': _member('planet (each)'),
            'ring': _member('ring (used when ring.fixed is false)', required=False),
            'carrier': _member('carrier'),
        },
    ),
    'ring': Field(
        'section',
        'ring gear',
        default={},
        children={
            'fixed': Field(
                'bool',
                'ring fixed to the housing (3N+6 DOF, the paper) or elastic (3N+9, Lin-Parker)',
                default=True,
            ),
        },
    ),
    'meshes': Field(
        'section',
        'gear meshes',
        children={
            'sun_planet': _mesh('sun-planet (external)', 'k_sm'),
            'ring_planet': _mesh('ring-planet (internal)', 'k_rm'),
        },
    ),
    'supports': Field(
        'section',
        'bearings; torsional stiffness anchors the free rotation',
        children={
            'sun': _support('sun', torsional=True),
            'planet': _support('planet', torsional=False),
            'carrier': _support('carrier', torsional=True),
            'ring': _support('ring', torsional=True, clearance=False, required=False),
        },
    ),
    'excitation': Field(
        'section',
        'external excitation',
        default={},
        children={
            'convention': Field(
                'str',
                "mesh frequency convention: 'physical' w_m = 2 pi f_m, or 'paper' w_m = f_m "
                'numerically (model-notes item 7)',
                default='physical',
                choices=('physical', 'paper'),
            ),
            'mean_force': Field(
                'float',
                'dimensionless mean force F_1 (Eq. 13-14); T_1 = F_1 b_c w_n^2 m_es r_bs '
                '(docs/model.md)',
                default=1.0,
            ),
            'input_torque_n_m': Field(
                'float',
                'mean input torque on the sun; when given it replaces the F_1 mapping',
                default=None,
                unit='N m',
            ),
            'force_harmonics': _harmonics(
                'harmonics f_l of F_m(t) = F_1 + sum f_l cos(l w_m t) (Eq. 14), relative'
            ),
            **PHYSICS_OPTIONS,
        },
    ),
    'nondimensional': Field(
        'section',
        'scaling',
        default={},
        children={
            'length_scale_m': Field(
                'float',
                'nominal length scale b_c (Eq. 13)',
                default=1e-5,
                check=_positive,
                unit='m',
            ),
        },
    ),
    'faults': Field(
        'section_list',
        'local tooth faults',
        default=(),
        children={
            'member': Field('str', 'faulty member', choices=('sun', 'planet', 'ring')),
            'severity': Field(
                'float',
                'relative mesh-stiffness loss while the faulty tooth is engaged',
                check=_fraction,
            ),
            'planet_index': Field(
                'int',
                'planet carrying the fault, or whose mesh sees a ring fault first',
                default=0,
                check=_non_negative,
            ),
            'tooth_index': Field(
                'int', 'index of the faulty tooth on its gear', default=0, check=_non_negative
            ),
            'engagement_fraction': Field(
                'float',
                'fraction of one tooth-mesh period during which the faulty tooth is loaded',
                default=1.0,
                check=lambda v: None if 0 < v <= 2.0 else f'must be within (0, 2], got {v!r}',
            ),
        },
    ),
}


#: Schema of a single parallel-shaft stage (``kind: parallel``): enough for kinematics and
#: the monitoring pipeline (no dynamic model). The input (reference) shaft carries the pinion
#: unless ``geometry.input`` says ``gear``.
PARALLEL_SCHEMA: dict[str, Field] = {
    key: SCHEMA[key] for key in ('schema_version', 'name', 'description', 'source', 'kind')
}
PARALLEL_SCHEMA.update(
    {
        'geometry': Field(
            'section',
            'tooth numbers of the stage',
            children={
                'pinion_teeth': Field('int', 'pinion tooth count Z_1', check=_at_least(6)),
                'gear_teeth': Field('int', 'gear tooth count Z_2', check=_at_least(6)),
                'input': Field(
                    'str',
                    'shaft whose speed is the input (reference) speed',
                    default='pinion',
                    choices=('pinion', 'gear'),
                ),
                'module_m': Field(
                    'float', 'module (informative)', default=None, check=_positive, unit='m'
                ),
            },
        ),
        'faults': Field(
            'section_list',
            'local tooth faults (informative: documents a recording)',
            default=(),
            children={
                'member': Field('str', 'faulty member', choices=('pinion', 'gear')),
                'severity': Field('float', 'fault severity', check=_fraction),
                'tooth_index': Field(
                    'int', 'index of the faulty tooth', default=0, check=_non_negative
                ),
            },
        ),
    }
)


# --------------------------------------------------------------------------- plausible ranges
#: Plausible range ``(low, high)`` (inclusive, in the key's unit) of every number a gear-set
#: file holds, by dotted key (``*`` any one name, ``[i]`` any list index; the first matching
#: pattern applies). A value that passes its type and sign checks but lies outside its range
#: is rejected, naming the key and the range: such numbers are typing errors (a stiffness of
#: 1e300 N/m, a module of 2 m), and a model built from them gives meaningless results
#: (natural frequencies of 1e149 Hz) instead of an error. The ranges span every industrial
#: planetary or parallel stage, from instrument gearheads to multi-megawatt wind turbines,
#: with a decade of margin; they are listed in the schema table (``schema_markdown``).
PLAUSIBLE_RANGES: dict[str, tuple[float, float]] = {
    'schema_version': (1, 1),
    'geometry.module_m': (1e-4, 0.1),
    'geometry.*_teeth': (6, 2000),
    'geometry.*_pressure_angle_deg': (5.0, 45.0),
    'geometry.carrier_radius_m': (1e-4, 10.0),
    'planets.count': (1, 24),
    'planets.position_angles_deg[i]': (0.0, 360.0),
    'planets.sun_ring_phase_cycles': (-1.0, 1.0),
    'members.*.mass_kg': (1e-4, 1e6),
    'members.*.inertia_kg_m2': (1e-10, 1e7),
    'members.*.equivalent_mass_kg': (1e-6, 1e8),
    'meshes.*.mean_stiffness_n_per_m': (1e5, 1e12),
    'meshes.*.damping_ratio': (0.0, 1.0),
    'meshes.*.backlash_m': (0.0, 1e-3),
    'meshes.*.transmission_error.mean_m': (-1e-3, 1e-3),
    '*.amplitude': (-1.0, 1.0),
    '*.phase_rad': (-TWO_PI, TWO_PI),
    'supports.*.stiffness_n_per_m': (1e3, 1e13),
    'supports.*.damping_n_s_per_m': (0.0, 1e8),
    'supports.*.clearance_m': (0.0, 1e-3),
    'supports.*.torsional_stiffness_n_per_m': (0.0, 1e13),
    'supports.*.torsional_damping_n_s_per_m': (0.0, 1e8),
    'excitation.mean_force': (-1e3, 1e3),
    'excitation.input_torque_n_m': (-1e8, 1e8),
    'nondimensional.length_scale_m': (1e-9, 1e-2),
    'faults[i].severity': (0.0, 1.0),
    'faults[i].planet_index': (0, 23),
    'faults[i].tooth_index': (0, 1999),
    'faults[i].engagement_fraction': (0.0, 2.0),
    # kind: oscillator (nondimensional: natural frequency 1, forces in units of k b_c)
    'oscillator.damping_ratio': (0.0, 10.0),
    'oscillator.backlash': (0.0, 1e3),
    'oscillator.mean_force': (-1e3, 1e3),
    'oscillator.alternating_force': (-1e3, 1e3),
}

_INDEX_RE = re.compile(r'\[\d+\]')


def plausible_range(key: str) -> tuple[float, float] | None:
    """The plausible ``(low, high)`` of a dotted gear-set key, or None.

    Looked up in :data:`PLAUSIBLE_RANGES` (in SI units, as the key names say); list indices
    match ``[i]`` (``faults[0].severity`` -> ``faults[i].severity``), ``*`` matches one key
    name and a leading ``*.`` any prefix. A value outside the range is rejected on loading
    with a :class:`GearSetError` that names the range.

    Parameters
    ----------
    key : str
        Dotted key, e.g. ``'meshes.sun_planet.backlash_m'``.

    Returns
    -------
    tuple of float or None
        The bounds (inclusive), or None for a key without a range.
    """
    generic = _INDEX_RE.sub('[i]', key)
    for pattern, bounds in PLAUSIBLE_RANGES.items():
        if _pattern_matches(pattern, generic):
            return bounds
    return None


def _pattern_matches(pattern: str, key: str) -> bool:
    """``*`` is one key name; a leading ``*.`` is any prefix (``*.amplitude``)."""

    def regex(text: str) -> str:
        return re.escape(text).replace(r'\*', r'[^.\[\]]+')

    if pattern.startswith('*.'):
        return re.fullmatch(r'(?:.*\.)?' + regex(pattern[2:]), key) is not None
    return re.fullmatch(regex(pattern), key) is not None


def plausible_ranges_markdown() -> str:
    """:data:`PLAUSIBLE_RANGES` as a Markdown table (key pattern, low, high)."""
    rows = ['| key | low | high |', '|---|---|---|']
    rows += [f'| `{k}` | {lo:g} | {hi:g} |' for k, (lo, hi) in PLAUSIBLE_RANGES.items()]
    return '\n'.join(rows)


def _check_plausible(value: float, key: str, src: str) -> None:
    bounds = plausible_range(key)
    if bounds is None:
        return
    low, high = bounds
    if not low <= value <= high:
        raise GearSetError(
            src,
            key,
            f'{value:g} is outside the plausible range [{low:g}, {high:g}] '
            f'(docs/reliability.md lists the ranges); check the value and its unit',
        )


def _oscillator_harmonics(doc: str) -> Field:
    return Field(
        'section_list',
        doc,
        default=(),
        children={
            'amplitude': Field('float', 'amplitude of harmonic l', check=_harmonic_amplitude),
            'phase_rad': Field('float', 'phase of harmonic l', default=0.0, unit='rad'),
        },
    )


#: Schema of one nondimensional backlash oscillator (``kind: oscillator``), time tau and
#: deflection x in the oscillator's own units (natural frequency 1, backlash b):
#: x'' + 2 zeta x' + k(tau) f_b(x) = F_m + F_a cos(Omega tau),
#: k(tau) = 1 + sum_l k_l cos(l Omega tau + lambda_l). Its swept "speed" is Omega itself.
def _kind_field(kind: str, doc: str) -> Field:
    return Field('str', doc, choices=(kind,))


OSCILLATOR_SCHEMA: dict[str, Field] = {
    key: SCHEMA[key] for key in ('schema_version', 'name', 'description', 'source')
}
OSCILLATOR_SCHEMA['kind'] = _kind_field('oscillator', 'one nondimensional backlash oscillator')
OSCILLATOR_SCHEMA['oscillator'] = Field(
    'section',
    "x'' + 2 zeta x' + k(tau) f_b(x) = F_m + F_a cos(Omega tau) (nondimensional; the "
    'swept speed is Omega)',
    children={
        'damping_ratio': Field('float', 'damping ratio zeta', check=_non_negative),
        'backlash': Field(
            'float',
            'half-width b of the dead zone f_b (Eq. 22), nondimensional',
            check=_non_negative,
        ),
        'mean_force': Field('float', 'mean force F_m, nondimensional'),
        'alternating_force': Field('float', 'alternating force amplitude F_a, nondimensional'),
        'stiffness_harmonics': _oscillator_harmonics(
            'harmonics k_l, lambda_l of k(tau) = 1 + sum k_l cos(l Omega tau + lambda_l)'
        ),
    },
)


def _isolated_mesh(name: str) -> Field:
    base = _mesh(name, 'k_sm' if name.startswith('sun') else 'k_rm')
    return Field('section', f'{name} mesh as an isolated oscillator', children=base.children)


#: Schema of ``kind: mesh_oscillators``: every mesh of a planetary stage (sun-planet,
#: ring-planet) as its own isolated single-degree-of-freedom backlash oscillator (the reading
#: of the seed paper under which its Fig. 5 jump speeds come out, docs/model.md). Each mesh
#: m_e x'' + c (x' - e') + k(t) f_b(x - e) = F(t), with m_e = 1 / (1/m_e1 + 1/m_e2) (ring
#: fixed: m_e = m_ep), omega_n^2 = k_m / m_e, c of Eq. 23, F(t) = F_1 b_c k_m (1 + sum f_l
#: cos(l w_m t)); the excitation frequency w_m follows ``excitation.convention``.
MESH_OSCILLATORS_SCHEMA: dict[str, Field] = {
    key: SCHEMA[key] for key in ('schema_version', 'name', 'description', 'source')
}
MESH_OSCILLATORS_SCHEMA.update(
    {
        'kind': _kind_field(
            'mesh_oscillators', "each of a planetary stage's meshes as its own oscillator"
        ),
        'nondimensional': SCHEMA['nondimensional'],
        'geometry': Field(
            'section',
            'tooth numbers (for f_m) and tooth geometry (for the base radii)',
            children={
                k: v for k, v in SCHEMA['geometry'].children.items() if k != 'carrier_radius_m'
            },
        ),
        'members': Field(
            'section',
            'inertial properties of the gears (the equivalent masses m_e = I / r_b^2)',
            children={'sun': _member('sun'), 'planet': _member('planet (each)')},
        ),
        'meshes': Field(
            'section',
            'the two meshes, each its own oscillator',
            children={
                'sun_planet': _isolated_mesh('sun-planet (external)'),
                'ring_planet': _isolated_mesh('ring-planet (internal)'),
            },
        ),
        'excitation': Field(
            'section',
            'excitation of every mesh oscillator',
            default={},
            children={
                k: SCHEMA['excitation'].children[k] for k in ('convention', 'force_harmonics')
            }
            | {'force_harmonics_absolute': PHYSICS_OPTIONS['force_harmonics_absolute']}
            | {
                'mean_force': Field(
                    'float',
                    'dimensionless mean force F_1: mean load F_1 b_c k_m on each mesh '
                    '(F_1 = T_1 / (b_c w_n^2 m_e r_b), Eq. 13)',
                    default=1.0,
                ),
            },
        ),
    }
)

#: Gear-set kind -> schema.
KIND_SCHEMAS: dict[str, dict[str, Field]] = {
    'planetary': SCHEMA,
    'parallel': PARALLEL_SCHEMA,
    'oscillator': OSCILLATOR_SCHEMA,
    'mesh_oscillators': MESH_OSCILLATORS_SCHEMA,
}
#: Kinds with a dynamic model (simulate, sweep, study, bifurcation).
DYNAMIC_KINDS = ('planetary', 'oscillator', 'mesh_oscillators')


# --------------------------------------------------------------------------- values
class Section(Mapping[str, Any]):
    """A read-only nested section of a gear set, with attribute and item access.

    Parameters
    ----------
    data : mapping
        The section's validated keys and values (nested sections as :class:`Section`).
    path : str, optional
        Dotted prefix of the section (``'meshes.sun_planet.'``), used in error messages.
    """

    __slots__ = ('_data', '_path')

    def __init__(self, data: Mapping[str, Any], path: str = ''):
        object.__setattr__(self, '_data', dict(data))
        object.__setattr__(self, '_path', path)

    def __getattr__(self, name: str) -> Any:
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(f'gear set has no key {self._path + name!r}') from None

    def __setattr__(self, name, value):
        raise AttributeError('gear-set sections are read-only; use apply_overrides')

    def __getitem__(self, key: str) -> Any:
        return self._data[key]

    def __iter__(self):
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return f'Section({self._path or "<root>"}: {", ".join(self._data)})'

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict/list copy (YAML/JSON-serialisable)."""
        return _plain(self)


def _plain(value: Any) -> Any:
    if isinstance(value, Section):
        return {k: _plain(v) for k, v in value._data.items()}
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def _type_name(v: Any) -> str:
    return type(v).__name__ if v is not None else 'null'


def _coerce(field_: Field, value: Any, key: str, src: str) -> Any:
    """Check one value against its field; returns the normalised value."""
    kind = field_.kind
    if kind == 'float':
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise GearSetError(src, key, f'expected a number, got {_type_name(value)} {value!r}')
        value = float(value)
        if not math.isfinite(value):
            raise GearSetError(src, key, f'must be finite, got {value!r}')
    elif kind == 'int':
        if isinstance(value, bool) or not (
            isinstance(value, int) or (isinstance(value, float) and value.is_integer())
        ):
            raise GearSetError(src, key, f'expected an integer, got {_type_name(value)} {value!r}')
        value = int(value)
    elif kind == 'bool':
        if not isinstance(value, bool):
            raise GearSetError(
                src, key, f'expected true or false, got {_type_name(value)} {value!r}'
            )
    elif kind == 'str':
        if not isinstance(value, str):
            raise GearSetError(src, key, f'expected a string, got {_type_name(value)} {value!r}')
        if field_.choices and value not in field_.choices:
            raise GearSetError(
                src, key, f'must be one of {", ".join(field_.choices)}; got {value!r}'
            )
    elif kind == 'float_list':
        if not isinstance(value, (list, tuple)):
            raise GearSetError(
                src, key, f'expected a list of numbers, got {_type_name(value)} {value!r}'
            )
        out = []
        for i, v in enumerate(value):
            out.append(_coerce(Field('float', ''), v, f'{key}[{i}]', src))
        value = tuple(out)
    elif kind == 'section':
        return _validate_section(field_.children, value, key + '.', src)
    elif kind == 'section_list':
        if not isinstance(value, (list, tuple)):
            raise GearSetError(src, key, f'expected a list, got {_type_name(value)} {value!r}')
        return tuple(
            _validate_section(field_.children, v, f'{key}[{i}].', src) for i, v in enumerate(value)
        )
    else:  # pragma: no cover - schema programming error
        raise AssertionError(kind)
    if field_.check is not None:
        problem = field_.check(value)
        if problem:
            raise GearSetError(src, key, problem)
    if kind in ('float', 'int'):
        _check_plausible(value, key, src)
    return value


_KEY_RE = re.compile(r'[A-Za-z0-9_]+')


def _validate_section(children: Mapping[str, Field], data: Any, prefix: str, src: str) -> Section:
    where = prefix.rstrip('.')
    if not isinstance(data, Mapping):
        raise GearSetError(
            src, where, f'expected a mapping of keys, got {_type_name(data)} {data!r}'
        )
    unknown = [k for k in data if k not in children]
    if unknown:
        name = unknown[0]
        shown = name if isinstance(name, str) and _KEY_RE.fullmatch(name) else repr(name)
        raise GearSetError(src, prefix + shown, f'unknown key (known here: {", ".join(children)})')
    out: dict[str, Any] = {}
    for name, fld in children.items():
        key = prefix + name
        if name not in data or data[name] is None:
            if fld.default is _REQUIRED:
                raise GearSetError(src, key, 'missing required key')
            if fld.default is None:
                out[name] = None
            elif fld.kind in ('section',):
                out[name] = _validate_section(fld.children, fld.default, key + '.', src)
            else:
                out[name] = (
                    _coerce(fld, copy.deepcopy(fld.default), key, src)
                    if fld.kind != 'section_list'
                    else ()
                )
            continue
        out[name] = _coerce(fld, data[name], key, src)
    return Section(out, prefix)


# --------------------------------------------------------------------------- gear set
@dataclass(frozen=True)
class GearSet:
    """A validated gear set, with derived geometry in SI units.

    Attribute access falls through to the top-level section (``gs.members.sun.mass_kg``,
    ``gs.kind``).

    Parameters
    ----------
    data : Section
        The validated tree (:func:`gearset_from_dict`).
    source : str, optional
        Where it came from (a file path, ``'<dict>'``), used in error messages.
    overrides : tuple of str, optional
        The ``dotted.key=value`` overrides applied to the file, in order.
    """

    data: Section
    source: str = '<dict>'
    overrides: tuple[str, ...] = field(default=())

    def __getattr__(self, name: str) -> Any:
        # Only called when normal lookup fails: delegate to the top-level section.
        if name in ('data', 'source', 'overrides'):
            raise AttributeError(name)
        return getattr(self.data, name)

    # -- geometry ---------------------------------------------------------------
    @property
    def is_planetary(self) -> bool:
        return self.data.kind == 'planetary'

    @property
    def is_dynamic(self) -> bool:
        """The gear set has a dynamic model (kinds in :data:`DYNAMIC_KINDS`)."""
        return self.data.kind in DYNAMIC_KINDS

    @property
    def n_planets(self) -> int:
        if not self.is_planetary:
            raise GearSetError(self.source, 'kind', f'{self.data.kind} gear sets have no planets')
        return self.data.planets.count

    @property
    def sun_pressure_angle_rad(self) -> float:
        return math.radians(self.data.geometry.sun_pressure_angle_deg)

    @property
    def ring_pressure_angle_rad(self) -> float:
        return math.radians(self.data.geometry.ring_pressure_angle_deg)

    def pitch_radius_m(self, member: str) -> float:
        """Pitch radius r = m Z / 2 of a gear [m] (module m, Z teeth).

        Parameters
        ----------
        member : {'sun', 'planet', 'ring'}
            The gear.

        Returns
        -------
        float
            r [m].
        """
        g = self.data.geometry
        return g.module_m * g[f'{member}_teeth'] / 2.0

    def base_radius_m(self, member: str) -> float:
        """Base radius r_b = (m Z / 2) cos(alpha) [m].

        alpha is the pressure angle of the gear's mesh: the ring's for the ring, the sun's for
        the sun and the planet (the planet's base radius is taken from the sun mesh).

        Parameters
        ----------
        member : {'sun', 'planet', 'ring', 'carrier'}
            The member; for the carrier the planet-centre radius r_c
            (:attr:`carrier_radius_m`), the radius its u = r theta coordinate uses.

        Returns
        -------
        float
            r_b [m].
        """
        if member == 'carrier':
            return self.carrier_radius_m
        alpha = self.ring_pressure_angle_rad if member == 'ring' else self.sun_pressure_angle_rad
        return self.pitch_radius_m(member) * math.cos(alpha)

    @property
    def carrier_radius_m(self) -> float:
        g = self.data.geometry
        if g.carrier_radius_m is not None:
            return g.carrier_radius_m
        return g.module_m * (g.sun_teeth + g.planet_teeth) / 2.0

    @property
    def planet_angles_rad(self) -> tuple[float, ...]:
        """Planet position angles psi_n [rad], measured in the carrier frame."""
        p = self.data.planets
        if p.position_angles_deg is not None:
            return tuple(math.radians(a) for a in p.position_angles_deg)
        return tuple(TWO_PI * n / p.count for n in range(p.count))

    def equivalent_mass_kg(self, member: str) -> float:
        """Rotary inertia in translational units, m_e = I / r_b^2 [kg] (model-notes item 4).

        Parameters
        ----------
        member : {'sun', 'planet', 'ring', 'carrier'}
            The member; its ``equivalent_mass_kg`` when the file gives it, else its
            ``inertia_kg_m2`` over :meth:`base_radius_m` squared.

        Returns
        -------
        float
            m_e [kg].

        Raises
        ------
        GearSetError
            If the member is not in the file.
        """
        m = self.data.members[member]
        if m is None:
            raise GearSetError(self.source, f'members.{member}', 'missing (needed by this model)')
        if m.equivalent_mass_kg is not None:
            return m.equivalent_mass_kg
        return m.inertia_kg_m2 / self.base_radius_m(member) ** 2

    def inertia_kg_m2(self, member: str) -> float:
        """Moment of inertia I = m_e r_b^2 about the member's axis [kg m^2].

        Parameters
        ----------
        member : {'sun', 'planet', 'ring', 'carrier'}
            The member (it must be in the file); its ``inertia_kg_m2`` when given, else its
            ``equivalent_mass_kg`` times :meth:`base_radius_m` squared.

        Returns
        -------
        float
            I [kg m^2].
        """
        m = self.data.members[member]
        if m.inertia_kg_m2 is not None:
            return m.inertia_kg_m2
        return m.equivalent_mass_kg * self.base_radius_m(member) ** 2

    def to_dict(self) -> dict[str, Any]:
        """The validated tree as plain nested dicts and lists (YAML/JSON-serialisable)."""
        return self.data.to_dict()

    def with_overrides(self, overrides: Iterable[str]) -> GearSet:
        """A new gear set with further overrides applied and re-validated.

        Parameters
        ----------
        overrides : iterable of str
            ``dotted.key=value`` texts (:func:`apply_overrides`).

        Returns
        -------
        GearSet
            The new set; its ``overrides`` are this set's followed by the new ones.

        Raises
        ------
        GearSetError
            If an override is malformed or the result fails validation.
        """
        overrides = tuple(overrides)
        raw = apply_overrides(self.to_dict(), overrides, self.source)
        return gearset_from_dict(raw, self.source, self.overrides + overrides)


def _cross_checks(gs: GearSet) -> None:
    src, d = gs.source, gs.data
    g = d.geometry
    _teeth_check(src, g)
    n = d.planets.count
    angles = d.planets.position_angles_deg
    if angles is None:
        if (g.sun_teeth + g.ring_teeth) % n:
            raise GearSetError(
                src,
                'planets.count',
                f'{n} equally spaced planets cannot assemble: (Z_s + Z_r) / N = '
                f'({g.sun_teeth} + {g.ring_teeth}) / {n} is not an integer',
            )
    else:
        if len(angles) != n:
            raise GearSetError(
                src, 'planets.position_angles_deg', f'lists {len(angles)} angles for {n} planets'
            )
        if any(not 0.0 <= a < 360.0 for a in angles) or len(set(angles)) != n:
            raise GearSetError(
                src,
                'planets.position_angles_deg',
                'angles must be distinct and within [0, 360) degrees',
            )
    # Planets must not overlap: centre distance between neighbours > planet tip diameter.
    ang = sorted(gs.planet_angles_rad)
    if n > 1:
        gaps = [(ang[(i + 1) % n] - ang[i]) % TWO_PI or TWO_PI for i in range(n)]
        chord = 2 * gs.carrier_radius_m * math.sin(min(gaps) / 2)
        tip_d = g.module_m * (g.planet_teeth + 2)
        if chord <= tip_d:
            raise GearSetError(
                src,
                'planets.count',
                f'{n} planets overlap: neighbouring centres {chord * 1e3:.2f} mm apart, '
                f'planet tip diameter {tip_d * 1e3:.2f} mm',
            )
    _member_check(src, d.members, ('sun', 'planet', 'ring', 'carrier'))
    if not d.ring.fixed:
        if d.members.ring is None:
            raise GearSetError(src, 'members.ring', 'missing: required when ring.fixed is false')
        if d.supports.ring is None:
            raise GearSetError(src, 'supports.ring', 'missing: required when ring.fixed is false')
    for i, f in enumerate(d.faults):
        if f.member == 'planet' and f.planet_index >= n:
            raise GearSetError(
                src,
                f'faults[{i}].planet_index',
                f'planet {f.planet_index} does not exist (N = {n})',
            )
        teeth = g[f'{f.member}_teeth']
        if f.tooth_index >= teeth:
            raise GearSetError(
                src,
                f'faults[{i}].tooth_index',
                f'tooth {f.tooth_index} does not exist on the {f.member} ({teeth} teeth)',
            )


def _teeth_check(src: str, g) -> None:
    if g.ring_teeth != g.sun_teeth + 2 * g.planet_teeth:
        raise GearSetError(
            src,
            'geometry.ring_teeth',
            f'teeth cannot assemble: Z_r = {g.ring_teeth} but Z_s + 2 Z_p = '
            f'{g.sun_teeth} + 2*{g.planet_teeth} = {g.sun_teeth + 2 * g.planet_teeth}',
        )


def _member_check(src: str, members, names) -> None:
    for member in names:
        m = members[member]
        if m is None:
            continue
        if (m.inertia_kg_m2 is None) == (m.equivalent_mass_kg is None):
            raise GearSetError(
                src,
                f'members.{member}',
                'give exactly one of inertia_kg_m2 and equivalent_mass_kg',
            )


def _mesh_oscillator_checks(gs: GearSet) -> None:
    _teeth_check(gs.source, gs.data.geometry)
    _member_check(gs.source, gs.data.members, ('sun', 'planet'))


def gearset_from_dict(
    raw: Any, source: str = '<dict>', overrides: tuple[str, ...] = ()
) -> GearSet:
    """Validate a parsed gear-set tree against the schema of its ``kind``.

    Checks every key's type, default, constraint and plausible range
    (:data:`KIND_SCHEMAS`, :data:`PLAUSIBLE_RANGES`), then the cross-checks of the kind
    (planetary: the teeth assemble, Z_r = Z_s + 2 Z_p, the planets do not overlap, exactly
    one of inertia and equivalent mass per member, ring data when the ring is elastic,
    faults on existing planets and teeth).

    Parameters
    ----------
    raw : mapping
        The parsed tree (``kind`` defaults to ``'planetary'``).
    source : str, optional
        Where it came from, for the error messages.
    overrides : tuple of str, optional
        Overrides already applied to ``raw``, recorded on the result.

    Returns
    -------
    GearSet
        The validated gear set.

    Raises
    ------
    GearSetError
        Naming the source, the dotted key and the reason of the first problem.
    """
    kind = raw.get('kind', 'planetary') if isinstance(raw, Mapping) else 'planetary'
    if isinstance(kind, str) and kind not in KIND_SCHEMAS:
        raise GearSetError(
            source, 'kind', f'must be one of {", ".join(KIND_SCHEMAS)}; got {kind!r}'
        )
    schema = KIND_SCHEMAS.get(kind, SCHEMA) if isinstance(kind, str) else SCHEMA
    data = _validate_section(schema, raw, '', source)
    gs = GearSet(data, source, tuple(overrides))
    if gs.kind == 'planetary':
        _cross_checks(gs)
    elif gs.kind == 'mesh_oscillators':
        _mesh_oscillator_checks(gs)
    elif gs.kind == 'oscillator':
        pass
    else:
        for i, f in enumerate(gs.faults):
            teeth = gs.geometry[f'{f.member}_teeth']
            if f.tooth_index >= teeth:
                raise GearSetError(
                    source,
                    f'faults[{i}].tooth_index',
                    f'tooth {f.tooth_index} does not exist on the {f.member} ({teeth} teeth)',
                )
    return gs


# --------------------------------------------------------------------------- files
def _config_dirs() -> list[Path]:
    """Where bundled gear sets live: $PLANETARY_MONITOR_CONFIG, the source tree's
    config/ and an installed share/planetary_monitor/config (colcon or pip prefix)."""
    here = Path(__file__).resolve().parents[1]  # the planetary_monitor package folder
    dirs = []
    env = os.environ.get('PLANETARY_MONITOR_CONFIG')
    if env:
        dirs.append(Path(env))
    dirs.append(here.parent / 'config')
    # <prefix>/lib/python3.X/site-packages/planetary_monitor -> <prefix>/share/planetary_monitor
    for up in (here.parents[2], here.parents[3]) if len(here.parents) > 3 else ():
        dirs.append(up / 'share' / 'planetary_monitor' / 'config')
    return [d for d in dirs if d.is_dir()]


def bundled_gearsets() -> dict[str, Path]:
    """Name -> path of every bundled gear-set file."""
    out: dict[str, Path] = {}
    for d in reversed(_config_dirs()):
        for p in sorted((d / 'gearsets').glob('*.yaml')):
            out[p.stem] = p
    return dict(sorted(out.items()))


def resolve_gearset_path(name_or_path: str | os.PathLike) -> Path:
    """The file of a gear set given as a path or as the name of a bundled set.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        An existing file, or a bundled name such as ``'dong2021'``
        (:func:`bundled_gearsets`).

    Returns
    -------
    Path
        The file.

    Raises
    ------
    GearSetError
        If it is neither (the message lists the bundled names).
    """
    p = Path(name_or_path)
    if p.is_file():
        return p
    bundled = bundled_gearsets()
    if str(name_or_path) in bundled:
        return bundled[str(name_or_path)]
    raise GearSetError(
        str(name_or_path),
        '',
        'no such file, and not a bundled gear set (bundled: '
        f'{", ".join(bundled) or "none found"})',
    )


def parse_override(text: str) -> tuple[str, Any]:
    """Parse one ``dotted.key=value`` override; the value is read as YAML.

    Parameters
    ----------
    text : str
        E.g. ``'meshes.sun_planet.backlash_m=5e-6'`` or ``'faults[0].severity=0.3'``;
        numbers, booleans and lists are read as such.

    Returns
    -------
    key : str
        The dotted key.
    value : object
        The parsed value (``''`` for an empty value).

    Raises
    ------
    GearSetError
        If there is no ``=`` or no key, or the value is not valid YAML.
    """
    key, sep, value = text.partition('=')
    key = key.strip()
    if not sep or not key:
        raise GearSetError('--set', text, 'expected dotted.key=value')
    try:
        parsed = yaml_load(value) if value.strip() else ''
    except yaml.YAMLError as exc:
        raise GearSetError(
            '--set', key, f'value {value!r} is not valid YAML: {yaml_error_text(exc)}'
        ) from None
    except (ValueError, TypeError, RecursionError) as exc:
        raise GearSetError('--set', key, f'value {value!r} is not valid YAML: {exc}') from None
    return key, parsed


def _split_key(key: str) -> list[str | int]:
    parts: list[str | int] = []
    for part in key.split('.'):
        name, _, rest = part.partition('[')
        if name:
            parts.append(name)
        while rest:
            idx, _, rest = rest.partition(']')
            if not idx.isdigit():
                raise GearSetError('--set', key, f'bad list index [{idx}]')
            parts.append(int(idx))
            rest = rest.lstrip('[')
    return parts


def apply_overrides(
    raw: Mapping[str, Any], overrides: Iterable[str], source: str = ''
) -> dict[str, Any]:
    """Apply ``dotted.key=value`` overrides to a raw gear-set tree.

    Missing (or null) sections on the way are created; a list grows by one entry when the
    key ends with the index just past its end (``planets.position_angles_deg[3]=270`` on a
    three-planet list). Unknown keys are left for the validation that follows, which names
    them.

    Parameters
    ----------
    raw : mapping
        The parsed tree (not modified).
    overrides : iterable of str
        ``dotted.key=value`` texts (:func:`parse_override`), applied in order.
    source : str, optional
        Where the tree came from (unused in the messages, which name ``--set``).

    Returns
    -------
    dict
        A new tree with the overrides applied.

    Raises
    ------
    GearSetError
        If an override is malformed, indexes past the end of a list or descends into a
        value that is not a section.
    """
    tree = copy.deepcopy(dict(raw))
    for text in overrides:
        key, value = parse_override(text)
        parts = _split_key(key)
        node: Any = tree
        for i, part in enumerate(parts[:-1]):
            nxt = parts[i + 1]
            if isinstance(part, int):
                if not isinstance(node, list) or part >= len(node):
                    raise GearSetError('--set', key, f'list index {part} out of range')
                if node[part] is None:
                    node[part] = [] if isinstance(nxt, int) else {}
                node = node[part]
            else:
                if not isinstance(node, dict):
                    raise GearSetError('--set', key, f'{part!r} is not inside a section')
                if node.get(part) is None:
                    node[part] = [] if isinstance(nxt, int) else {}
                node = node[part]
        last = parts[-1]
        if isinstance(last, int):
            if not isinstance(node, list) or last > len(node):
                raise GearSetError('--set', key, f'list index {last} out of range')
            if last == len(node):
                node.append(value)
            else:
                node[last] = value
        else:
            if not isinstance(node, dict):
                raise GearSetError('--set', key, 'not inside a section')
            node[last] = value
    return tree


def load_gearset(name_or_path: str | os.PathLike, overrides: Iterable[str] = ()) -> GearSet:
    """Load, override and validate a gear-set file.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A path or the name of a bundled gear set (:func:`resolve_gearset_path`).
    overrides : iterable of str, optional
        ``dotted.key=value`` overrides applied before validation.

    Returns
    -------
    GearSet
        The validated gear set.

    Raises
    ------
    GearSetError
        If the file cannot be found or read, is not UTF-8 or not valid YAML, is empty or not
        a mapping, or fails validation; the message names the file, the key and the reason.
    """
    path = resolve_gearset_path(name_or_path)
    src = str(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise GearSetError(src, '', f'cannot read: {exc.strerror}') from None
    except UnicodeDecodeError as exc:
        raise GearSetError(
            src, '', f'not a text file: byte {exc.start} is not UTF-8 ({exc.reason})'
        ) from None
    try:
        raw = yaml_load(text)
    except yaml.YAMLError as exc:
        raise GearSetError(src, '', f'not valid YAML: {yaml_error_text(exc)}') from None
    except (ValueError, TypeError, RecursionError) as exc:  # e.g. a date 2001-02-30
        raise GearSetError(src, '', f'not valid YAML: {exc}') from None
    if raw is None:
        raise GearSetError(src, '', 'the file is empty')
    if not isinstance(raw, dict):
        raise GearSetError(src, '', f'expected a mapping at the top level, got {_type_name(raw)}')
    overrides = tuple(overrides)
    if overrides:
        raw = apply_overrides(raw, overrides, src)
    return gearset_from_dict(raw, src, overrides)


# --------------------------------------------------------------------------- docs
def schema_markdown(schema: Mapping[str, Field] | None = None) -> str:
    """A gear-set schema as a Markdown table: key, type, unit, default, meaning.

    Nested sections are flattened into dotted keys (list sections as ``key[i].``); the
    tables of docs/gearsets.md are generated with it.

    Parameters
    ----------
    schema : mapping of str to Field, optional
        The schema (default :data:`SCHEMA`, the planetary one).

    Returns
    -------
    str
        The table.
    """
    schema = SCHEMA if schema is None else schema
    rows = ['| key | type | unit | default | meaning |', '|---|---|---|---|---|']

    def walk(children: Mapping[str, Field], prefix: str):
        for name, f in children.items():
            key = prefix + name
            if f.default is _REQUIRED:
                default = 'required'
            elif f.default is None:
                default = 'optional'
            elif f.kind in ('section', 'section_list'):
                default = '(defaults)' if f.kind == 'section' else '[]'
            else:
                default = f'`{f.default}`'
            kind = f.kind.replace('_', ' ')
            doc = f.doc.replace('|', '\\|')
            if f.choices:
                doc += ' (one of ' + ', '.join(f'`{c}`' for c in f.choices) + ')'
            rows.append(f'| `{key}` | {kind} | {f.unit} | {default} | {doc} |')
            if f.kind == 'section':
                walk(f.children, key + '.')
            elif f.kind == 'section_list':
                walk(f.children, key + '[i].')

    walk(schema, '')
    return '\n'.join(rows)
