"""Gear-set kinds ``oscillator`` and ``mesh_oscillators``: files, validation, the models, the
physics options of the coupled model, and the analysis commands on them (issue 12)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from planetary_monitor.cli import main
from planetary_monitor.gearbox.gearset import (
    GearSetError,
    gearset_from_dict,
    load_gearset,
)
from planetary_monitor.gearbox.model import (
    BacklashOscillator,
    MeshOscillatorModel,
    OscillatorModel,
    build_model,
)
from planetary_monitor.gearbox.steady_state import steady_state


def _oscillator_tree(**osc):
    base = {
        'damping_ratio': 0.05,
        'backlash': 1.0,
        'mean_force': 0.1,
        'alternating_force': 0.05,
        'stiffness_harmonics': [{'amplitude': 0.2, 'phase_rad': 0.3}],
    }
    base.update(osc)
    return {'name': 'osc', 'kind': 'oscillator', 'oscillator': base}


def _uncoupled_tree():
    return load_gearset('dong2021_uncoupled').to_dict()


# --------------------------------------------------------------------------- files
def test_uncoupled_file_natural_frequencies_from_the_paper_data():
    gs = load_gearset('dong2021_uncoupled')
    model = build_model(gs)
    assert isinstance(model, MeshOscillatorModel)
    # Table 1 as printed: m_e = I / r_b^2, r_b = m Z / 2 cos 20 deg
    r_bs = 0.002 * 18 / 2 * math.cos(math.radians(20))
    r_bp = 0.002 * 27 / 2 * math.cos(math.radians(20))
    m_es, m_ep = 0.2217 / r_bs**2, 0.2209 / r_bp**2
    w_sp = math.sqrt(1.16e9 * (1 / m_es + 1 / m_ep))
    w_rp = math.sqrt(1.03e9 / m_ep)
    assert model.mesh_omega_n['sun_planet'] == pytest.approx(w_sp, rel=1e-12)
    assert model.mesh_omega_n['ring_planet'] == pytest.approx(w_rp, rel=1e-12)
    assert w_sp == pytest.approx(2208.5, abs=0.5) and w_rp == pytest.approx(1732.5, abs=0.5)
    # the paper's convention w_m = f_m [Hz] numerically: Omega = 1 where f_m = omega_n
    res = model.resonance_rpm()
    assert res['sun_planet'] == pytest.approx(w_sp / 0.24, rel=1e-9)
    assert model.frequency_ratio(res['ring_planet'])['ring_planet'] == pytest.approx(1.0)
    assert model.convention == 'paper'
    # mean load F_1 b_c k_m and Eq. 23 damping c = 2 xi sqrt(k m_e)
    d = model.describe()
    assert d['mean_mesh_load_n']['sun_planet'] == pytest.approx(1.0 * 10e-6 * 1.16e9)
    m_sp = 1 / (1 / m_es + 1 / m_ep)
    assert d['mesh_damping_n_s_per_m']['sun_planet'] == pytest.approx(
        2 * 0.025 * math.sqrt(1.16e9 * m_sp)
    )


def test_oscillator_kind_is_the_backlash_oscillator():
    gs = gearset_from_dict(_oscillator_tree())
    model = build_model(gs)
    assert isinstance(model, OscillatorModel)
    ref = BacklashOscillator(0.05, 1.0, 0.1, 0.05, ((0.2, 0.3),))
    for name in ('mass', 'G', 'k_mean', 'damping', 'clearance', 'kc', 'ks', 'f0', 'fc', 'fs'):
        np.testing.assert_allclose(getattr(model.system, name), getattr(ref.system, name))
    a = steady_state(model, 0.9, 100, 20)
    b = steady_state(ref, 0.9, 100, 20)
    assert a.x_min['mesh'][0] == pytest.approx(b.x_min['mesh'][0], abs=1e-12)
    assert model.excitation_omega(0.9) == 0.9


@pytest.mark.parametrize(
    'tree, key, reason',
    [
        (_oscillator_tree(damping_ratio=-0.1), 'oscillator.damping_ratio', 'must be >= 0'),
        (_oscillator_tree(backlash='wide'), 'oscillator.backlash', 'expected a number'),
        (
            _oscillator_tree(stiffness_harmonics=[{'amplitude': 1.5}]),
            'oscillator.stiffness_harmonics[0].amplitude',
            'within (-1, 1)',
        ),
        (
            {'name': 'osc', 'kind': 'oscillator', 'oscillator': {'damping_ratio': 0.1}},
            'oscillator.backlash',
            'missing required key',
        ),
        ({'name': 'osc', 'kind': 'oscillator'}, 'oscillator', 'missing required key'),
        (
            {**_oscillator_tree(), 'meshes': {}},
            'meshes',
            'unknown key',
        ),
    ],
)
def test_bad_oscillator_files_name_the_key(tree, key, reason):
    with pytest.raises(GearSetError) as exc:
        gearset_from_dict(tree, 'bad.yaml')
    assert exc.value.key == key
    assert reason in exc.value.reason
    assert str(exc.value).startswith(f'bad.yaml: {key}: ')


def _broken_uncoupled(edit):
    tree = _uncoupled_tree()
    edit(tree)
    return tree


@pytest.mark.parametrize(
    'edit, key, reason',
    [
        (lambda t: t['meshes'].pop('ring_planet'), 'meshes.ring_planet', 'missing required'),
        (lambda t: t.update(supports={}), 'supports', 'unknown key'),
        (
            lambda t: t['meshes']['sun_planet'].update(damping_ratio=-1),
            'meshes.sun_planet.damping_ratio',
            'must be >= 0',
        ),
        (lambda t: t['geometry'].update(ring_teeth=70), 'geometry.ring_teeth', 'cannot assemble'),
        (
            lambda t: t['members']['sun'].update(equivalent_mass_kg=3.0),
            'members.sun',
            'exactly one of',
        ),
        (
            lambda t: t['excitation'].update(convention='hz'),
            'excitation.convention',
            'must be one of',
        ),
    ],
)
def test_bad_mesh_oscillator_files_name_the_key(edit, key, reason):
    with pytest.raises(GearSetError) as exc:
        gearset_from_dict(_broken_uncoupled(edit), 'bad.yaml')
    assert exc.value.key == key
    assert reason in exc.value.reason


def test_bad_kind_and_overrides_are_loader_errors(tmp_path):
    p = tmp_path / 'x.yaml'
    p.write_text('name: x\nkind: pendulum\n')
    with pytest.raises(GearSetError, match=r'x.yaml: kind: must be one of .*oscillator'):
        load_gearset(p)
    with pytest.raises(GearSetError, match='oscillator.damping_ratio: must be >= 0'):
        load_gearset('backlash_oscillator', ['oscillator.damping_ratio=-2'])
    gs = load_gearset('dong2021_uncoupled', ['meshes.sun_planet.damping_ratio=0.04'])
    assert gs.meshes.sun_planet.damping_ratio == 0.04


# --------------------------------------------------------------------------- physics
def test_mesh_oscillator_linear_response_is_the_sdof_formula():
    """b = 0, constant stiffness, no transmission-error harmonics, one force harmonic f_1:
    the steady amplitude is f_1 F_1 / sqrt((1 - Omega^2)^2 + (2 zeta Omega)^2) in b_c."""
    ov = [
        'meshes.sun_planet.backlash_m=0',
        'meshes.sun_planet.stiffness_harmonics=[]',
        'meshes.sun_planet.transmission_error.harmonics=[]',
        'excitation.force_harmonics=[{amplitude: 0.05}]',
    ]
    model = build_model(load_gearset('dong2021_uncoupled', ov))
    zeta = 0.025
    for rpm in (6000.0, 8800.0):
        om = model.frequency_ratio(rpm)['sun_planet']
        # fine steps: near resonance the amplitude is sensitive to the integrator's
        # frequency error (~ (h omega)^2)
        st = steady_state(model, rpm, 400, 20, steps_per_period=256)
        half = 0.5 * (st.x_max['sun_planet'][0] - st.x_min['sun_planet'][0])
        want = 0.05 / math.hypot(1 - om**2, 2 * zeta * om)
        assert half == pytest.approx(want, rel=2e-3)
        # mean deflection past the transmission error: F_1 = 1 b_c
        mid = 0.5 * (st.x_max['sun_planet'][0] + st.x_min['sun_planet'][0])
        assert mid == pytest.approx(1.0, abs=2e-3)


def test_force_harmonics_absolute_against_relative():
    rel = build_model(load_gearset('dong2021_uncoupled'), mean_force=2.0)
    ab = build_model(
        load_gearset('dong2021_uncoupled', ['excitation.force_harmonics_absolute=true']),
        mean_force=2.0,
    )
    np.testing.assert_allclose(ab.system.f0, rel.system.f0)
    np.testing.assert_allclose(ab.system.fc, 0.5 * rel.system.fc)
    # the same through build_model's option, as for the planetary kind
    opt = build_model('dong2021_uncoupled', mean_force=2.0, force_harmonics_absolute=True)
    np.testing.assert_allclose(opt.system.fc, ab.system.fc)
    coupled = build_model('dong2021', mean_force=2.0)
    coupled_abs = build_model('dong2021', mean_force=2.0, force_harmonics_absolute=True)
    np.testing.assert_allclose(coupled_abs.system.fc, 0.5 * coupled.system.fc)


def test_centrifugal_preload_off_by_default_and_m_p_r_c_omega_c_squared():
    off = build_model('dong2021')
    assert off.system_for(3000.0) is off.system
    gs = load_gearset('dong2021')
    on = build_model(gs, centrifugal_preload=True)
    sy = on.system_for(3000.0)
    w_c = 2 * math.pi * 3000.0 / 60 * 18 / 90
    df = sy.f0 - on.system.f0
    zeta = [on.structure.index(f'planet{i + 1}.zeta') for i in range(3)]
    np.testing.assert_allclose(df[zeta], 0.143 * gs.carrier_radius_m * w_c**2)
    assert np.count_nonzero(df) == 3
    # the steady state sees it: the planets sit further out on their bearings
    a = steady_state(off, 3000.0, 30, 4)
    b = steady_state(on, 3000.0, 30, 4)
    assert np.mean(b.q[zeta[0]]) > np.mean(a.q[zeta[0]])


def test_unequal_pressure_angles_enter_the_mesh_directions():
    gs = load_gearset('dong2021', ['geometry.ring_pressure_angle_deg=25'])
    model = build_model(gs)
    st = model.structure
    g = model.system.G[model.mesh_groups['ring_planet'][0]]
    assert g[st.index('planet1.zeta')] == pytest.approx(math.sin(math.radians(25)))
    assert g[st.index('planet1.eta')] == pytest.approx(-math.cos(math.radians(25)))
    gs_ = model.system.G[model.mesh_groups['sun_planet'][0]]
    assert gs_[st.index('planet1.zeta')] == pytest.approx(-math.sin(math.radians(20)))


# --------------------------------------------------------------------------- commands
def test_uncoupled_contact_loss_near_the_paper_jump_speeds():
    """Issue 12's check on a coarse grid: contact loss on the sun-planet mesh near 9200 rpm,
    on the ring-planet mesh near 7200 rpm, none below 6000 rpm."""
    model = build_model('dong2021_uncoupled')
    for rpm, sp, rp in (
        (4000.0, 'none', 'none'),
        (5900.0, 'none', 'none'),
        (7200.0, 'none', 'single_sided'),
        (9200.0, 'single_sided', 'none'),
    ):
        st = steady_state(model, rpm, 300, 20)
        assert (st.impact['sun_planet'], st.impact['ring_planet']) == (sp, rp), rpm


def test_sweep_json_of_the_uncoupled_set_has_the_existing_schema(capsys):
    code = main(
        [
            'sweep',
            'dong2021_uncoupled',
            '--from',
            '7100',
            '--to',
            '7300',
            '--step',
            '50',
            '--direction',
            'both',
            '--json',
        ]
    )
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc['kind'] == 'mesh_oscillators'
    assert set(doc['points'][0]['meshes']) == {'sun_planet', 'ring_planet'}
    assert set(doc['points'][0]['meshes']['sun_planet']) >= {'max', 'min', 'impact'}
    rp = [r for r in doc['impact_regions'] if r['mesh'] == 'ring_planet']
    assert rp and all(7100 <= r['start_rpm'] <= r['end_rpm'] <= 7300 for r in rp)
    assert not [r for r in doc['impact_regions'] if r['mesh'] == 'sun_planet']


def test_oscillator_runs_through_simulate_study_and_bifurcation(tmp_path, capsys):
    assert main(['simulate', 'backlash_oscillator', '--speed-rpm', '0.9', '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    assert list(doc['meshes']) == ['mesh'] and doc['meshes']['mesh']['impact'] == 'single_sided'
    args = ['--from', '0.6', '--to', '1.0', '--step', '0.2', '--json']
    assert main(['bifurcation', 'backlash_oscillator', *args, '--out', str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc['points'][0]['meshes']['mesh']['distinct_poincare_points'] >= 1
    assert (tmp_path / 'bifurcation.png').stat().st_size > 0
    vary = ['--vary', 'oscillator.damping_ratio=0.05,0.2']
    assert main(['study', 'backlash_oscillator', *vary, *args, '--out', str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    heavy, light = doc['cases'][1]['metrics']['mesh'], doc['cases'][0]['metrics']['mesh']
    assert heavy['max_peak_to_peak'] < light['max_peak_to_peak']
    assert (tmp_path / 'study.csv').read_text().splitlines()[0].endswith('mesh_impact')


def test_a_parallel_stage_is_refused_by_the_dynamic_commands(capsys):
    assert main(['simulate', 'spectraquest_gfd', '--speed-rpm', '900']) == 2
    err = capsys.readouterr().err
    assert 'needs a gear set of kind planetary, oscillator, mesh_oscillators' in err


def test_physics_options_as_file_keys():
    gs = load_gearset(
        'dong2021',
        ['excitation.centrifugal_preload=true', 'excitation.force_harmonics_absolute=true'],
    )
    on = build_model(gs, mean_force=2.0)
    assert on.system_for(3000.0) is not on.system
    np.testing.assert_allclose(
        on.system.fc, 0.5 * build_model('dong2021', mean_force=2.0).system.fc
    )
    # the keyword overrides the file
    off = build_model(gs, centrifugal_preload=False)
    assert off.system_for(3000.0) is off.system
    with pytest.raises(
        GearSetError, match='excitation.centrifugal_preload: expected true or false'
    ):
        load_gearset('dong2021', ['excitation.centrifugal_preload=3'])


def test_uncoupled_sun_planet_mesh_at_lower_damping_has_a_softening_hysteresis_loop():
    """zeta = 0.02 (issue 12): the sun-planet oscillator jumps into contact loss going up at a
    higher speed than it jumps back going down (a softening hysteresis loop near 9000 rpm)."""
    from planetary_monitor.gearbox.sweep import sweep

    gs = load_gearset('dong2021_uncoupled', ['meshes.sun_planet.damping_ratio=0.02'])
    res = sweep(build_model(gs), np.arange(8700.0, 9301.0, 50.0), 'both', 150, 50)
    jumps = {j.direction: j.speed_rpm for j in res.jumps if j.mesh == 'sun_planet'}
    assert set(jumps) == {'up', 'down'}
    assert 8800 <= jumps['down'] < jumps['up'] <= 9200
    up = {p.speed_rpm: p.meshes['sun_planet']['impact'] for p in res.branch('up')}
    down = {p.speed_rpm: p.meshes['sun_planet']['impact'] for p in res.branch('down')}
    both_ways = [s for s in up if up[s] != down[s]]
    assert both_ways, 'the branches differ inside the loop'


def test_oscillator_numbers_have_plausible_ranges():
    with pytest.raises(
        GearSetError, match=r'oscillator.damping_ratio: 50 is outside the plausible'
    ):
        gearset_from_dict(_oscillator_tree(damping_ratio=50.0), 'bad.yaml')
    with pytest.raises(GearSetError, match=r'oscillator.mean_force: 1e\+06 is outside'):
        gearset_from_dict(_oscillator_tree(mean_force=1e6), 'bad.yaml')


def test_gear_commands_refuse_the_oscillator_in_one_line(capsys):
    assert main(['kinematics', 'backlash_oscillator', '--speed-rpm', '2000']) == 2
    err = capsys.readouterr().err
    assert 'kind: an oscillator gear set has no gears' in err and 'Traceback' not in err
    assert main(['modes', 'dong2021_uncoupled']) == 2
    assert 'the modal model covers planetary sets only' in capsys.readouterr().err
