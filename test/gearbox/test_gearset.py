"""Gear-set files: the bundled files load, and every validation error names file, key, reason."""

from __future__ import annotations

import math

import pytest
import yaml

from planetary_monitor.gearbox.gearset import (
    GearSetError,
    apply_overrides,
    bundled_gearsets,
    gearset_from_dict,
    load_gearset,
    schema_markdown,
)

BUNDLED = ('dong2021', 'dong2021_consistent', 'lin_parker_1999')


@pytest.fixture
def raw(repo_root):
    return yaml.safe_load((repo_root / 'config/gearsets/dong2021.yaml').read_text())


def write(tmp_path, tree, name='bad.yaml'):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(tree))
    return path


def test_bundled_files_are_found_and_load():
    assert set(BUNDLED) <= set(bundled_gearsets())
    for name in BUNDLED:
        gs = load_gearset(name)
        assert gs.name == name
        assert gs.planets.count >= 3


def test_dong2021_holds_the_paper_tables():
    gs = load_gearset('dong2021')
    g = gs.geometry
    assert (g.sun_teeth, g.planet_teeth, g.ring_teeth) == (18, 27, 72)
    assert g.module_m == 0.002 and g.sun_pressure_angle_deg == 20.0
    assert gs.members.sun.mass_kg == 0.122 and gs.members.sun.inertia_kg_m2 == 0.2217
    assert gs.members.planet.inertia_kg_m2 == 0.2209 and gs.members.carrier.mass_kg == 1.26
    assert gs.meshes.sun_planet.mean_stiffness_n_per_m == 1.16e9
    assert gs.meshes.ring_planet.mean_stiffness_n_per_m == 1.03e9
    assert [h.amplitude for h in gs.meshes.sun_planet.stiffness_harmonics] == [0.1, 0.04, 0.05]
    assert [h.amplitude for h in gs.meshes.ring_planet.stiffness_harmonics] == [0.05, 0.02, 0.01]
    assert [h.amplitude for h in gs.excitation.force_harmonics] == [0.05, 0.02, 0.01]
    assert gs.meshes.sun_planet.backlash_m == 10e-6 and gs.supports.sun.clearance_m == 10e-6
    assert gs.meshes.sun_planet.transmission_error.mean_m == 10e-6
    assert gs.excitation.mean_force == 1.0 and gs.ring.fixed is True


def test_consistent_variant_differs_only_in_inertia():
    a = load_gearset('dong2021').to_dict()
    b = load_gearset('dong2021_consistent').to_dict()
    for member in ('sun', 'planet', 'carrier'):
        ia, ib = (
            a['members'][member].pop('inertia_kg_m2'),
            b['members'][member].pop('inertia_kg_m2'),
        )
        assert ib < ia / 100
    for key in ('name', 'description'):
        a.pop(key), b.pop(key)
    assert a == b


def test_derived_geometry():
    gs = load_gearset('dong2021')
    assert gs.base_radius_m('sun') == pytest.approx(0.018 * math.cos(math.radians(20)))
    assert gs.carrier_radius_m == pytest.approx(0.045)
    assert gs.equivalent_mass_kg('sun') == pytest.approx(0.2217 / gs.base_radius_m('sun') ** 2)
    assert gs.planet_angles_rad == pytest.approx((0, 2 * math.pi / 3, 4 * math.pi / 3))
    lp = load_gearset('lin_parker_1999')
    assert lp.equivalent_mass_kg('ring') == 3.0 and lp.ring.fixed is False


def test_overrides_change_values_and_revalidate():
    gs = load_gearset('lin_parker_1999', ['planets.count=4', 'meshes.sun_planet.backlash_m=5e-6'])
    assert gs.planets.count == 4 and gs.meshes.sun_planet.backlash_m == 5e-6
    gs2 = load_gearset('dong2021').with_overrides(['faults[0]={member: sun, severity: 0.3}'])
    assert gs2.faults[0].member == 'sun' and gs2.faults[0].severity == 0.3
    assert gs2.faults[0].planet_index == 0


@pytest.mark.parametrize(
    'override, key, reason',
    [
        ('members.sun.mass_kg=-1', 'members.sun.mass_kg', 'must be > 0'),
        ('members.planet.mass_kg=0', 'members.planet.mass_kg', 'must be > 0'),
        (
            'meshes.sun_planet.mean_stiffness_n_per_m=0',
            'meshes.sun_planet.mean_stiffness_n_per_m',
            'must be > 0',
        ),
        ('supports.sun.stiffness_n_per_m=-5', 'supports.sun.stiffness_n_per_m', 'must be > 0'),
        ('supports.sun.clearance_m=-1e-6', 'supports.sun.clearance_m', 'must be >= 0'),
        ('meshes.ring_planet.backlash_m=-1e-6', 'meshes.ring_planet.backlash_m', 'must be >= 0'),
        ('geometry.ring_teeth=70', 'geometry.ring_teeth', 'teeth cannot assemble'),
        ('planets.count=4', 'planets.count', 'cannot assemble: \\(Z_s \\+ Z_r\\) / N'),
        ('planets.count=9', 'planets.count', '9 planets overlap'),
        (
            'geometry.sun_pressure_angle_deg=60',
            'geometry.sun_pressure_angle_deg',
            'pressure angle',
        ),
        (
            'geometry.ring_pressure_angle_deg=1',
            'geometry.ring_pressure_angle_deg',
            'pressure angle',
        ),
        ('planets.count=three', 'planets.count', 'expected an integer'),
        ('planets.count=2.5', 'planets.count', 'expected an integer'),
        ('members.sun.mass_kg=true', 'members.sun.mass_kg', 'expected a number'),
        ('planets.mesh_phasing=1', 'planets.mesh_phasing', 'expected true or false'),
        ('meshes.sun_planet.foo=1', 'meshes.sun_planet.foo', 'unknown key'),
        ('members.sun.inertia_kg_m2=null', 'members.sun', 'exactly one of'),
        ('excitation.convention=wrong', 'excitation.convention', 'one of physical, paper'),
        (
            'meshes.sun_planet.stiffness_harmonics[0].amplitude=1.5',
            'stiffness_harmonics\\[0\\].amplitude',
            'within \\(-1, 1\\)',
        ),
        (
            'faults[0]={member: moon, severity: 0.3}',
            'faults\\[0\\].member',
            'one of sun, planet, ring',
        ),
        ('faults[0]={member: sun, severity: 1.5}', 'faults\\[0\\].severity', 'within \\[0, 1\\]'),
        (
            'faults[0]={member: sun, severity: 0.5, tooth_index: 18}',
            'faults\\[0\\].tooth_index',
            'does not exist',
        ),
        (
            'faults[0]={member: planet, severity: 0.5, planet_index: 3}',
            'faults\\[0\\].planet_index',
            'does not exist',
        ),
        (
            'planets.position_angles_deg=[0, 120]',
            'planets.position_angles_deg',
            'lists 2 angles for 3 planets',
        ),
        ('schema_version=2', 'schema_version', 'unsupported schema version'),
        ('ring.fixed=false', 'members.ring', 'required when ring.fixed is false'),
    ],
)
def test_each_validation_error_names_file_key_and_reason(override, key, reason):
    with pytest.raises(GearSetError, match=rf'dong2021\.yaml: .*{key}.*: .*{reason}'):
        load_gearset('dong2021', [override])


def test_missing_key_is_named(tmp_path, raw):
    del raw['meshes']['ring_planet']['mean_stiffness_n_per_m']
    path = write(tmp_path, raw)
    with pytest.raises(
        GearSetError,
        match=r'bad\.yaml: meshes\.ring_planet\.mean_stiffness_n_per_m: missing required key',
    ):
        load_gearset(path)


def test_missing_section_is_named(tmp_path, raw):
    del raw['geometry']
    with pytest.raises(GearSetError, match=r'geometry: missing required key'):
        load_gearset(write(tmp_path, raw))


def test_wrong_section_type(tmp_path, raw):
    raw['planets'] = [3]
    with pytest.raises(GearSetError, match=r'planets: expected a mapping'):
        load_gearset(write(tmp_path, raw))


def test_unknown_top_level_key(tmp_path, raw):
    raw['colour'] = 'blue'
    with pytest.raises(GearSetError, match=r'colour: unknown key'):
        load_gearset(write(tmp_path, raw))


def test_bad_yaml_empty_and_non_mapping_files(tmp_path):
    (tmp_path / 'broken.yaml').write_text('geometry: [1, 2\n')
    with pytest.raises(GearSetError, match=r'broken\.yaml: not valid YAML'):
        load_gearset(tmp_path / 'broken.yaml')
    (tmp_path / 'empty.yaml').write_text('')
    with pytest.raises(GearSetError, match=r'empty\.yaml: the file is empty'):
        load_gearset(tmp_path / 'empty.yaml')
    (tmp_path / 'list.yaml').write_text('- 1\n- 2\n')
    with pytest.raises(GearSetError, match=r'list\.yaml: expected a mapping at the top level'):
        load_gearset(tmp_path / 'list.yaml')


def test_unknown_name():
    with pytest.raises(
        GearSetError,
        match=r'no_such_set: no such file, and not a bundled gear set \(bundled: .*dong2021, ',
    ):
        load_gearset('no_such_set')


def test_non_finite_numbers_rejected():
    with pytest.raises(GearSetError, match=r'members\.sun\.mass_kg: must be finite'):
        load_gearset('dong2021', ['members.sun.mass_kg=.nan'])


def test_yaml_12_style_floats_are_numbers(tmp_path, raw):
    text = yaml.safe_dump(raw).replace('1160000000.0', '1.16e9')
    path = tmp_path / 'exp.yaml'
    path.write_text(text)
    assert load_gearset(path).meshes.sun_planet.mean_stiffness_n_per_m == 1.16e9


def test_bad_override_syntax():
    with pytest.raises(GearSetError, match=r'expected dotted.key=value'):
        load_gearset('dong2021', ['planets.count'])
    with pytest.raises(GearSetError, match=r'list index 5 out of range'):
        load_gearset('dong2021', ['faults[5].severity=0.1'])


def test_apply_overrides_does_not_modify_input(raw):
    before = yaml.safe_dump(raw)
    out = apply_overrides(raw, ['planets.count=5'])
    assert out['planets']['count'] == 5 and yaml.safe_dump(raw) == before


def test_gearset_from_dict_roundtrip():
    gs = load_gearset('dong2021')
    again = gearset_from_dict(gs.to_dict(), 'copy')
    assert again.to_dict() == gs.to_dict()


def test_schema_markdown_lists_every_key():
    md = schema_markdown()
    for key in (
        'geometry.sun_teeth',
        'planets.count',
        'meshes.sun_planet.stiffness_harmonics[i].phase_rad',
        'supports.carrier.torsional_stiffness_n_per_m',
        'faults[i].severity',
        'excitation.convention',
    ):
        assert f'`{key}`' in md


def test_parallel_stage():
    gs = load_gearset('spectraquest_gfd')
    assert not gs.is_planetary and gs.geometry.pinion_teeth == 32
    with pytest.raises(GearSetError, match=r'geometry\.pinion_teeth: missing required key'):
        gearset_from_dict(
            {'name': 'x', 'kind': 'parallel', 'geometry': {'gear_teeth': 40}}, 'p.yaml'
        )
    with pytest.raises(GearSetError, match=r'planets: unknown key'):
        gearset_from_dict(
            {
                'name': 'x',
                'kind': 'parallel',
                'planets': {'count': 3},
                'geometry': {'pinion_teeth': 20, 'gear_teeth': 40},
            },
            'p.yaml',
        )
    with pytest.raises(GearSetError, match=r'faults\[0\]\.tooth_index: tooth 40 does not exist'):
        load_gearset(
            'spectraquest_gfd', ['faults[0]={member: pinion, severity: 1, tooth_index: 40}']
        )
    with pytest.raises(GearSetError, match='parallel gear sets have no planets'):
        _ = gs.n_planets
