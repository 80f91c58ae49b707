"""Linear modal analysis: Lin & Parker (1999) validation, mode classes, ring fixed/elastic."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.modal import (
    MODE_TYPES,
    ModalResult,
    class_projectors,
    modal_analysis,
    planet_block_frequencies_hz,
    planets_equally_spaced,
)
from planetary_monitor.gearbox.structure import build_structure

# Lin & Parker 1999, Table 1 system, N = 3 (model-notes; docs/model.md) [Hz]
LP_ROTATIONAL = [0.0, 1475.7, 1930.3, 2658.3, 7462.8, 11775.3]
LP_TRANSLATIONAL = [743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9]


def lin_parker(n: int = 3, *extra: str):
    # 30/30/90 teeth (illustrative, not Lin & Parker's) overlap at N = 6 with the default
    # 60 mm carrier radius; the modal model uses the given I/r^2 directly, so the carrier
    # radius does not enter it and may be widened.
    ov = [f'planets.count={n}'] + (['geometry.carrier_radius_m=0.08'] if n >= 6 else [])
    return load_gearset('lin_parker_1999', ov + list(extra))


def central_dofs(result: ModalResult, coords: tuple[str, ...]) -> list[int]:
    return [
        k
        for k, name in enumerate(result.dof_names)
        if not name.startswith('planet') and name.split('.')[1] in coords
    ]


def planet_block(result: ModalResult, shapes: np.ndarray) -> np.ndarray:
    """(N, 3, m) planet coordinates (zeta, eta, u) of the given mode columns."""
    n = result.n_planets
    idx = [
        [result.dof_names.index(f'planet{i + 1}.{c}') for c in ('zeta', 'eta', 'u')]
        for i in range(n)
    ]
    return np.stack([shapes[row] for row in idx])


# --------------------------------------------------------------------------- Lin & Parker N = 3
@pytest.fixture(scope='module')
def lp3() -> ModalResult:
    return modal_analysis(load_gearset('lin_parker_1999'))


def test_lin_parker_table_n3(lp3):
    assert lp3.ndof == 18 and not lp3.ring_fixed and lp3.equally_spaced and lp3.notes == ()
    rot = [g for g in lp3.groups if g.type == 'rotational']
    tra = [g for g in lp3.groups if g.type == 'translational']
    assert [g.type for g in lp3.groups if g.type not in ('rotational', 'translational')] == []
    assert all(g.multiplicity == 1 for g in rot) and all(g.multiplicity == 2 for g in tra)
    assert rot[0].frequency_hz == 0.0
    for got, ref in zip([g.frequency_hz for g in rot[1:]], LP_ROTATIONAL[1:]):
        assert got == pytest.approx(ref, rel=1e-3)
    assert len(rot) == len(LP_ROTATIONAL) and len(tra) == len(LP_TRANSLATIONAL)
    for got, ref in zip([g.frequency_hz for g in tra], LP_TRANSLATIONAL):
        assert got == pytest.approx(ref, rel=1e-3)
    # all frequencies with repeats, ascending
    ref_all = sorted(LP_ROTATIONAL + 2 * LP_TRANSLATIONAL)
    assert np.all(np.diff(lp3.frequencies_hz) >= 0)
    np.testing.assert_allclose(lp3.frequencies_hz[1:], ref_all[1:], rtol=1e-3)


def test_to_dict_is_the_cli_document(lp3):
    doc = lp3.to_dict()
    assert set(doc) == {'gearset', 'ring_fixed', 'dof', 'modes'}
    assert doc['gearset'] == 'lin_parker_1999' and doc['ring_fixed'] is False and doc['dof'] == 18
    assert len(doc['modes']) == 12
    freqs = [m['frequency_hz'] for m in doc['modes']]
    assert freqs == sorted(freqs) and freqs[0] == 0.0
    assert sum(m['multiplicity'] for m in doc['modes']) == 18
    for m in doc['modes']:
        assert set(m) == {'frequency_hz', 'type', 'multiplicity', 'energy_fraction'}
        assert set(m['energy_fraction']) == {'sun', 'ring', 'carrier', 'planets'}
        assert sum(m['energy_fraction'].values()) == pytest.approx(1.0, abs=3e-4)
    assert json.loads(json.dumps(doc)) == doc


def test_zero_mode_is_the_free_drive_train_rotation(lp3):
    """k_su = k_cu = 0, ring anchored: one mechanism mode, no translation, no mesh or
    bearing deflection."""
    g = lp3.groups[0]
    assert g.frequency_hz == 0.0 and g.type == 'rotational' and g.multiplicity == 1
    phi = lp3.mode_shapes[:, g.indices[0]]
    assert phi @ lp3.stiffness @ phi == pytest.approx(0.0, abs=1e-6)
    assert np.abs(phi[central_dofs(lp3, ('x', 'y'))]).max() < 1e-10


# --------------------------------------------------------------------------- invariants
@pytest.mark.parametrize('name', ['lin_parker_1999', 'dong2021', 'dong2021_consistent'])
def test_mass_normalised_and_orthogonal(name):
    r = modal_analysis(load_gearset(name))
    phi, M, K = r.mode_shapes, np.diag(r.mass), r.stiffness
    w2 = (2 * math.pi * r.frequencies_hz) ** 2
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(r.ndof), atol=1e-9)
    np.testing.assert_allclose(phi.T @ K @ phi, np.diag(w2), atol=1e-9 * w2.max())
    # each group's columns are eigenvectors at its frequency
    for g in r.groups:
        cols = phi[:, list(g.indices)]
        lam = (2 * math.pi * g.frequency_hz) ** 2
        np.testing.assert_allclose(
            K @ cols, lam * (M @ cols), atol=1e-8 * w2.max() * np.abs(M @ cols).max()
        )
    assert sorted(i for g in r.groups for i in g.indices) == list(range(r.ndof))
    assert sum(g.multiplicity for g in r.groups) == r.ndof
    for g in r.groups:
        assert sum(g.energy_fraction.values()) == pytest.approx(1.0)
        assert sum(g.class_fraction.values()) == pytest.approx(1.0)


@pytest.mark.parametrize('name', ['dong2021', 'dong2021_consistent'])
def test_ring_fixed_paper_sets(name):
    r = modal_analysis(load_gearset(name))
    assert r.ring_fixed and r.ndof == 15 and r.n_planets == 3
    assert all(not d.startswith('ring') for d in r.dof_names)
    assert np.all(r.frequencies_hz > 0)  # the carrier torsional anchor removes the 0 Hz mode
    # ring fixed: 2 central members -> 5 rotational, 5 translational pairs, no planet modes
    assert r.count('rotational') == 5 and r.count('translational') == 5
    assert r.count('planet') == 0 and r.count('mixed') == 0
    assert all(g.multiplicity == (2 if g.type == 'translational' else 1) for g in r.groups)
    assert all(g.energy_fraction['ring'] == 0.0 for g in r.groups)


def test_dong2021_lowest_modes():
    """With the soft carrier anchor of the gear-set file: the anchored rigid-train mode,
    then model-notes item 7's lowest torsional modes "near 219 (double), 228 and 384 Hz"."""
    r = modal_analysis(load_gearset('dong2021'))
    low = [(round(g.frequency_hz, 1), g.type, g.multiplicity) for g in r.groups[:5]]
    assert low == [
        (2.4, 'rotational', 1),
        (219.2, 'translational', 2),
        (227.4, 'rotational', 1),
        (384.4, 'rotational', 1),
        (4401.3, 'translational', 2),
    ]


def test_dong2021_stiff_anchor_modes():
    """A stiff anchor (1e8 N/m) lifts the rigid-train mode to 23.5 Hz and the first
    rotational mode to 234.3 Hz; the planet pair at 219.2 Hz does not involve the anchor."""
    r = modal_analysis(
        load_gearset('dong2021', ['supports.carrier.torsional_stiffness_n_per_m=1e8'])
    )
    low = [(round(g.frequency_hz, 1), g.type, g.multiplicity) for g in r.groups[:4]]
    assert low == [
        (23.5, 'rotational', 1),
        (219.2, 'translational', 2),
        (234.3, 'rotational', 1),
        (384.5, 'rotational', 1),
    ]


# --------------------------------------------------------------------------- N = 4, 5, 6
@pytest.mark.parametrize('n', [4, 5, 6])
def test_lin_parker_classes_for_more_planets(n):
    r = modal_analysis(lin_parker(n))
    assert r.ndof == 3 * n + 9 and r.equally_spaced and r.notes == ()
    assert r.count('mixed') == 0
    # elastic ring: 3 central members -> 6 rotational, 6 translational pairs, 3 planet freqs
    assert r.count('rotational') == 6 and r.count('translational') == 6 and r.count('planet') == 3
    for g in r.groups:
        assert g.multiplicity == {'rotational': 1, 'translational': 2, 'planet': n - 3}[g.type]
    assert sum(g.multiplicity for g in r.groups) == r.ndof
    assert r.groups[0].frequency_hz == 0.0 and r.groups[0].type == 'rotational'


@pytest.mark.parametrize('n', [3, 4, 5, 6])
def test_mode_shapes_have_lin_parker_properties(n):
    """Checked on the shapes themselves, independently of the classifier's projectors."""
    r = modal_analysis(lin_parker(n))
    xy = central_dofs(r, ('x', 'y'))
    u = central_dofs(r, ('u',))
    psi = np.asarray(build_structure(lin_parker(n)).planet_angles_rad)
    for g in r.groups:
        phi = r.mode_shapes[:, list(g.indices)]
        scale = np.abs(phi).max()
        p = planet_block(r, phi)  # (N, 3, m)
        if g.type == 'rotational':  # central members only rotate
            assert np.abs(phi[xy]).max() < 1e-9 * scale
            assert np.abs(p - p[0]).max() < 1e-9 * scale  # all planets move identically
        elif g.type == 'translational':  # central members only translate
            assert np.abs(phi[u]).max() < 1e-9 * scale
            assert np.abs(phi[xy]).max() > 1e-6 * scale
        else:  # planet modes: centre at rest
            assert g.type == 'planet'
            assert np.abs(phi[xy + u]).max() < 1e-9 * scale
            for w in (np.ones(n), np.cos(psi), np.sin(psi)):  # sum_n w_n p_n = 0
                assert np.abs(np.einsum('n,nkm->km', w, p)).max() < 1e-9 * scale


def test_planet_mode_frequencies_do_not_depend_on_n_and_match_the_hand_formula():
    """Planet modes are one planet on its springs with the centre held, so their
    frequencies are the planet-block eigenvalues for every N. With k_sp = k_rp = k and
    alpha_s = alpha_r = a (the Lin-Parker set) the block decouples: eta alone,
    f^2 = (2 k cos^2 a + k_p) / m_p / (2 pi)^2, and (zeta, u) with
    det([[2 k sin^2 a + k_p - w^2 m_p, -2 k sin a], [-2 k sin a, 2 k - w^2 m_u]]) = 0."""
    k, kp, mp, mu, a = 5e8, 1e8, 0.66, 0.61, math.radians(24.6)
    f_eta = math.sqrt((2 * k * math.cos(a) ** 2 + kp) / mp) / (2 * math.pi)
    # quadratic in w^2:
    # mp mu w^4 - (mu (2k s^2 + kp) + 2k mp) w^2 + (2k s^2 + kp) 2k - 4k^2 s^2 = 0
    s2 = math.sin(a) ** 2
    A, B, C = (
        mp * mu,
        -(mu * (2 * k * s2 + kp) + 2 * k * mp),
        (2 * k * s2 + kp) * 2 * k - 4 * k * k * s2,
    )
    roots = [(-B + sgn * math.sqrt(B * B - 4 * A * C)) / (2 * A) for sgn in (-1, 1)]
    hand = sorted([f_eta] + [math.sqrt(w2) / (2 * math.pi) for w2 in roots])
    np.testing.assert_allclose(planet_block_frequencies_hz(lin_parker(3)), hand, rtol=1e-12)
    for n in (4, 5, 6):
        r = modal_analysis(lin_parker(n))
        np.testing.assert_allclose(r.frequencies_of('planet'), hand, rtol=1e-9)


# --------------------------------------------------------------------------- hand checks
def test_single_planet_decoupled_translations():
    """One planet at psi = 0: a sun motion perpendicular to its only line of action,
    (cos a_s, -sin a_s), strains no mesh, so it is an exact mode at sqrt(k_s / m_s);
    likewise the ring along (cos a_r, sin a_r) at sqrt(k_r / m_r)."""
    r = modal_analysis(lin_parker(1))
    assert r.ndof == 12 and r.notes  # N = 1 is outside Lin & Parker's classes
    tr = {round(g.frequency_hz, 6): g for g in r.groups if g.type == 'translational'}
    a = math.radians(24.6)
    for member, k, m, direction in (
        ('sun', 1e8, 0.4, (math.cos(a), -math.sin(a))),
        ('ring', 1e8, 2.35, (math.cos(a), math.sin(a))),
    ):
        f = math.sqrt(k / m) / (2 * math.pi)
        g = min(tr.values(), key=lambda g: abs(g.frequency_hz - f))
        assert g.frequency_hz == pytest.approx(f, rel=1e-10) and g.multiplicity == 1
        phi = r.mode_shapes[:, g.indices[0]]
        ix, iy = r.dof_names.index(f'{member}.x'), r.dof_names.index(f'{member}.y')
        v = phi[[ix, iy]]
        assert abs(v[0] * direction[1] - v[1] * direction[0]) < 1e-9 * np.abs(v).max()
        assert g.energy_fraction[member] == pytest.approx(1.0)


def test_elastic_ring_tends_to_fixed_ring():
    """A very stiff ring support (3N+9 model) reproduces the ring-fixed 3N+6 frequencies."""
    stiff = [
        'supports.ring.stiffness_n_per_m=1e13',  # the top of its plausible range
        'supports.ring.torsional_stiffness_n_per_m=1e13',
    ]
    elastic = modal_analysis(lin_parker(4, *stiff))
    fixed = modal_analysis(lin_parker(4, 'ring.fixed=true'))
    assert elastic.ndof == 21 and fixed.ndof == 18 and fixed.ring_fixed
    # k_ring / k_mesh = 2e4 at the top of the plausible stiffness range: the elastic ring
    # lowers the frequencies by O(k_mesh / k_ring) = 5e-5
    np.testing.assert_allclose(
        elastic.frequencies_hz[:18], fixed.frequencies_hz, rtol=2e-4, atol=1e-6
    )
    # ring fixed, N = 4: 5 rotational, 5 translational pairs, 3 planet modes (N - 3 = 1)
    assert (fixed.count('rotational'), fixed.count('translational'), fixed.count('planet')) == (
        5,
        5,
        3,
    )
    assert fixed.groups[0].frequency_hz == 0.0  # k_su = k_cu = 0: the free rotation stays


def test_accidental_coincidence_is_split_by_class():
    """Tune the sun inertia until a rotational mode crosses the highest planet mode
    (different classes do not interact, so they cross exactly): the coincident pair
    is grouped, split into one rotational and one planet entry at the same frequency,
    and the class counts are unchanged."""
    gs = lin_parker(4)
    f_planet = planet_block_frequencies_hz(gs)[2]

    def gap(m_e):
        r = modal_analysis(
            gs.with_overrides([f'members.sun.equivalent_mass_kg={m_e!r}']), rtol=0.0
        )
        return r.frequencies_of('rotational')[4] - f_planet

    m_e = brentq(gap, 2.0, 5.0, xtol=1e-14, rtol=1e-15)
    r = modal_analysis(gs.with_overrides([f'members.sun.equivalent_mass_kg={m_e!r}']))
    near = [g for g in r.groups if abs(g.frequency_hz - f_planet) < 1e-3]
    assert sorted(g.type for g in near) == ['planet', 'rotational']
    assert all(g.multiplicity == 1 for g in near)
    assert (
        r.count('rotational'),
        r.count('translational'),
        r.count('planet'),
        r.count('mixed'),
    ) == (6, 6, 3, 0)
    assert any('coincide' in note for note in r.notes)
    phi, M = r.mode_shapes, np.diag(r.mass)
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(r.ndof), atol=1e-9)


# --------------------------------------------------------------------------- unequal spacing
def test_unequally_spaced_planets_are_reported_and_mixed():
    r = modal_analysis(lin_parker(3, 'planets.position_angles_deg=[0, 100, 230]'))
    assert not r.equally_spaced and any('not equally spaced' in n for n in r.notes)
    assert r.count('mixed') > 0 and set(g.type for g in r.groups) <= set(MODE_TYPES)
    assert sum(g.multiplicity for g in r.groups) == r.ndof == 18
    assert r.groups[0].frequency_hz == 0.0 and r.groups[0].type == 'rotational'
    assert 'notes' in r.to_dict()


def test_diametrically_opposed_planets_keep_rotational_and_planet_modes():
    """With sum exp(i psi_n) = 0 (two opposed pairs) the rotational subspace still
    decouples and its block equals the equally spaced one; planet modes persist for
    any spacing. Translational modes are no longer degenerate."""
    equal = modal_analysis(lin_parker(4))
    pairs = modal_analysis(lin_parker(4, 'planets.position_angles_deg=[0, 80, 180, 260]'))
    assert not pairs.equally_spaced and pairs.count('mixed') == 0
    np.testing.assert_allclose(
        pairs.frequencies_of('rotational'), equal.frequencies_of('rotational'), rtol=1e-9
    )
    np.testing.assert_allclose(
        pairs.frequencies_of('planet'), equal.frequencies_of('planet'), rtol=1e-9
    )
    assert pairs.count('translational') == 12
    assert all(g.multiplicity == 1 for g in pairs.groups)


def test_planets_equally_spaced():
    assert planets_equally_spaced([0.0, 2 * math.pi / 3, 4 * math.pi / 3])
    assert planets_equally_spaced(np.radians([10, 130, 250]))
    assert not planets_equally_spaced(np.radians([0, 100, 230]))


def test_class_projectors_partition_the_space():
    s = build_structure(lin_parker(5))
    p = class_projectors(s)
    total = sum(p.values())
    np.testing.assert_allclose(total, np.eye(s.ndof), atol=1e-12)
    for a in p.values():
        np.testing.assert_allclose(a @ a, a, atol=1e-12)
    dims = {c: round(float(np.trace(a))) for c, a in p.items()}
    assert dims == {'rotational': 6, 'translational': 12, 'planet': 3 * (5 - 3)}


# --------------------------------------------------------------------------- property test
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.sampled_from([3, 4, 5]),
    ring_fixed=st.booleans(),
    scales=st.lists(st.floats(0.3, 3.0), min_size=8, max_size=8),
    alpha=st.floats(15.0, 30.0),
    anchor=st.sampled_from([0.0, 1e7, 1e9]),
)
def test_class_counts_hold_for_any_parameters(n, ring_fixed, scales, alpha, anchor):
    ms, mp, ks, kr, kb, kp, me_s, me_c = scales
    gs = lin_parker(
        n,
        f'ring.fixed={str(ring_fixed).lower()}',
        f'members.sun.mass_kg={0.4 * ms!r}',
        f'members.planet.mass_kg={0.66 * mp!r}',
        f'members.sun.equivalent_mass_kg={0.39 * me_s!r}',
        f'members.carrier.equivalent_mass_kg={6.29 * me_c!r}',
        f'meshes.sun_planet.mean_stiffness_n_per_m={5e8 * ks!r}',
        f'meshes.ring_planet.mean_stiffness_n_per_m={5e8 * kr!r}',
        f'supports.sun.stiffness_n_per_m={1e8 * kb!r}',
        f'supports.planet.stiffness_n_per_m={1e8 * kp!r}',
        f'supports.carrier.torsional_stiffness_n_per_m={anchor!r}',
        f'geometry.sun_pressure_angle_deg={alpha!r}',
        f'geometry.ring_pressure_angle_deg={alpha + 1.0!r}',
    )
    r = modal_analysis(gs)
    central = 2 if ring_fixed else 3
    assert r.ndof == 3 * n + 3 * central
    assert r.count('mixed') == 0
    assert r.count('rotational') == central + 3
    assert r.count('translational') == central + 3
    assert r.count('planet') == (3 if n >= 4 else 0)
    assert sum(g.multiplicity for g in r.groups) == r.ndof
    assert np.all(np.diff(r.frequencies_hz) >= 0) and np.all(r.frequencies_hz >= 0)
    # the drive train is free (0 Hz) exactly when the carrier is not anchored (k_su = 0)
    assert (r.groups[0].frequency_hz == 0.0) == (anchor == 0.0)
    if n >= 4:
        np.testing.assert_allclose(
            r.frequencies_of('planet'), planet_block_frequencies_hz(gs), rtol=1e-8
        )


# --------------------------------------------------------------------------- damped system
def test_damped_modes_of_a_single_oscillator_are_the_textbook_values():
    from planetary_monitor.gearbox.modal import damped_modes, n_real_eigenvalues
    from planetary_monitor.gearbox.model import BacklashOscillator

    osc = BacklashOscillator(zeta=0.1)
    (m,) = damped_modes(osc.system)
    assert m['frequency_hz'] == pytest.approx(1 / (2 * math.pi))
    assert m['damping_ratio'] == pytest.approx(0.1)
    assert m['damped_frequency_hz'] == pytest.approx(math.sqrt(1 - 0.01) / (2 * math.pi))
    assert n_real_eigenvalues(BacklashOscillator(zeta=2.0).system) == 2


def test_mesh_mode_shares_sum_to_one_and_an_isolated_mesh_amplifies_one_over_two_zeta():
    from planetary_monitor.gearbox.modal import mesh_mode_shares
    from planetary_monitor.gearbox.model import build_model

    iso = mesh_mode_shares(build_model('dong2021_uncoupled'), 'ring_planet')
    own = max(iso, key=lambda r: r['share'])
    assert own['share'] == pytest.approx(1.0)
    assert own['amplification'] == pytest.approx(1 / (2 * 0.025))
    coupled = build_model('dong2021')
    for mesh in ('sun_planet', 'ring_planet'):
        rows = mesh_mode_shares(coupled, mesh)
        assert sum(r['share'] for r in rows) == pytest.approx(1.0, abs=1e-9)
        assert all(r['share'] >= -1e-12 for r in rows)
        # the coupled meshes share their motion among many modes: no mode amplifies like
        # the isolated mesh (issue 12: ~4x against ~20x)
        assert max(r['amplification'] for r in rows) < 0.5 / (2 * 0.025)
