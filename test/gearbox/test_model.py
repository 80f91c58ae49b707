"""Nonlinear model: dead zone, time-varying stiffness/TE, Eq. 23 damping, mesh phasing,
conventions, faults, load mapping, force balance and the compiled right-hand side."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.gearbox.model import (
    BacklashOscillator,
    NonlinearModel,
    build_model,
    dead_zone,
    fault_window,
    reference_rhs,
    spring_state,
)
from planetary_monitor.gearbox.solvers import compiled_rhs, kernel_rhs
from planetary_monitor.gearbox.structure import build_structure

TWO_PI = 2.0 * math.pi

# a gear set whose planets are NOT in phase: Z_s psi_n / 2 pi = 20 n / 3 is not an integer
PHASED = ['geometry.sun_teeth=20', 'geometry.planet_teeth=25', 'geometry.ring_teeth=70']


@pytest.fixture(scope='module')
def dong():
    return build_model('dong2021')


def test_dead_zone():
    b = 1e-5
    x = np.array([-3e-5, -1e-5, -0.5e-5, 0.0, 0.5e-5, 1e-5, 2.5e-5])
    np.testing.assert_allclose(dead_zone(x, b), [-2e-5, 0, 0, 0, 0, 0, 1.5e-5], atol=1e-20)
    np.testing.assert_array_equal(dead_zone(x, 0.0), x)  # b = 0: linear spring


def test_damping_from_ratios_eq23(dong):
    """Eq. 23 with m_e = I / r_b^2: about 2.6e4 (sun-planet) and 3.0e4 N s/m (ring-planet)."""
    gs = dong.gearset
    m_es, m_ep = gs.equivalent_mass_kg('sun'), gs.equivalent_mass_kg('planet')
    c_sp = 2 * 0.025 * math.sqrt(1.16e9 / (1 / m_es + 1 / m_ep))
    c_rp = 2 * 0.025 * math.sqrt(1.03e9 * m_ep)  # ring fixed: 1/m_er = 0
    sy = dong.system
    np.testing.assert_allclose(sy.damping[dong.mesh_groups['sun_planet']], c_sp, rtol=1e-12)
    np.testing.assert_allclose(sy.damping[dong.mesh_groups['ring_planet']], c_rp, rtol=1e-12)
    assert c_sp == pytest.approx(2.6e4, rel=0.02)
    assert c_rp == pytest.approx(3.0e4, rel=0.02)


def test_stiffness_and_te_harmonics(dong):
    """Eq. 20 and Eq. 21 as written in the gear-set file (no phasing in dong2021)."""
    sy = dong.system
    s = np.linspace(0.0, 3.0, 301)
    j = dong.mesh_groups['sun_planet'][1]
    r = dong.mesh_groups['ring_planet'][2]
    k_exp = 1.16e9 * (
        1
        + 0.10 * np.cos(TWO_PI * s)
        + 0.04 * np.cos(2 * TWO_PI * s)
        + 0.05 * np.cos(3 * TWO_PI * s)
    )
    np.testing.assert_allclose(sy.stiffness(s)[j], k_exp, rtol=1e-13)
    kr_exp = 1.03e9 * (
        1
        + 0.05 * np.cos(TWO_PI * s)
        + 0.02 * np.cos(2 * TWO_PI * s)
        + 0.01 * np.cos(3 * TWO_PI * s)
    )
    np.testing.assert_allclose(sy.stiffness(s)[r], kr_exp, rtol=1e-13)
    e_exp = 10e-6 * (
        1
        + 0.05 * np.sin(TWO_PI * s)
        + 0.02 * np.sin(2 * TWO_PI * s)
        + 0.01 * np.sin(3 * TWO_PI * s)
    )
    omega = 2000.0
    e, edot = sy.transmission_error(s, omega)
    np.testing.assert_allclose(e[j], e_exp, rtol=1e-13)
    # de/dt = de/ds * omega / 2 pi
    ds = 1e-6
    num = (
        (sy.transmission_error(s + ds)[0][j] - sy.transmission_error(s - ds)[0][j])
        / (2 * ds)
        * omega
        / TWO_PI
    )
    np.testing.assert_allclose(edot[j], num, rtol=1e-6, atol=1e-12)
    # bearings are constant
    b = dong.spring_index['planet_radial'][0]
    np.testing.assert_allclose(sy.stiffness(s)[b], 0.5e9)


def test_harmonic_phases_are_applied():
    gs = load_gearset(
        'dong2021',
        [
            'meshes.sun_planet.stiffness_harmonics=[{amplitude: 0.1, phase_rad: 0.7}]',
            'meshes.sun_planet.transmission_error.harmonics=[{amplitude: 0.2, phase_rad: -0.3}]',
        ],
    )
    m = build_model(gs)
    s = np.linspace(0, 2, 50)
    j = m.mesh_groups['sun_planet'][0]
    np.testing.assert_allclose(
        m.system.stiffness(s)[j], 1.16e9 * (1 + 0.1 * np.cos(TWO_PI * s + 0.7)), rtol=1e-13
    )
    np.testing.assert_allclose(
        m.system.transmission_error(s)[0][j],
        1e-5 * (1 + 0.2 * np.sin(TWO_PI * s - 0.3)),
        rtol=1e-13,
    )


def test_mesh_phasing_on_and_off():
    s = np.linspace(0.0, 2.0, 401)
    off = build_model(load_gearset('dong2021', PHASED))
    on = build_model(load_gearset('dong2021', PHASED + ['planets.mesh_phasing=true']))
    for m in (off, on):
        assert m.system.n_harmonics == 3
    k_off = off.system.stiffness(s)
    for fam in ('sun_planet', 'ring_planet'):
        idx = off.mesh_groups[fam]
        for n in range(3):
            np.testing.assert_allclose(k_off[idx[n]], k_off[idx[0]])  # all planets in phase
    psi = np.asarray(on.structure.planet_angles_rad)
    g_s = np.mod(20 * psi / TWO_PI, 1.0)
    g_r = np.mod(-70 * psi / TWO_PI, 1.0)
    np.testing.assert_allclose(on.mesh_phase_cycles['sun_planet'], g_s, atol=1e-12)
    np.testing.assert_allclose(on.mesh_phase_cycles['ring_planet'], g_r, atol=1e-12)
    assert sorted(np.round(g_s, 6)) == [0.0, round(1 / 3, 6), round(2 / 3, 6)]
    # equally spaced planets with (Z_s + Z_r) / N integer: ring phases equal sun phases
    np.testing.assert_allclose(np.mod(g_r - g_s + 0.5, 1.0) - 0.5, 0.0, atol=1e-12)
    k_on = on.system.stiffness(s)
    e_on = on.system.transmission_error(s)[0]
    for fam, g in (('sun_planet', g_s), ('ring_planet', g_r)):
        idx = on.mesh_groups[fam]
        for n in range(3):
            # k_n(s) = k_1(s - gamma_n): a lag of gamma_n mesh cycles
            np.testing.assert_allclose(
                k_on[idx[n]], off.system.stiffness(s - g[n])[idx[0]], rtol=1e-12
            )
            np.testing.assert_allclose(
                e_on[idx[n]], off.system.transmission_error(s - g[n])[0][idx[0]], rtol=1e-12
            )
    # dong2021 (Z_s = 18, Z_r = 72, N = 3): the phases are integers, phasing changes nothing
    d_on = build_model(load_gearset('dong2021', ['planets.mesh_phasing=true']))
    np.testing.assert_allclose(d_on.mesh_phase_cycles['sun_planet'], 0.0, atol=1e-12)
    np.testing.assert_allclose(
        d_on.system.stiffness(s), build_model('dong2021').system.stiffness(s)
    )


def test_paper_vs_physical_convention():
    phys = build_model('dong2021', convention='physical')
    paper = build_model('dong2021', convention='paper')
    for rpm in (1000.0, 2500.0, 9100.0):
        fm = kinematics(phys.gearset, rpm).mesh_hz
        assert fm == pytest.approx(0.24 * rpm)
        assert phys.excitation_omega(rpm) == pytest.approx(TWO_PI * fm)
        assert paper.excitation_omega(rpm) == pytest.approx(fm)
        assert phys.excitation_omega(rpm) / paper.excitation_omega(rpm) == pytest.approx(TWO_PI)
        assert phys.excitation_hz(rpm) == pytest.approx(fm)
    # the gear-set key selects it too
    assert (
        build_model(load_gearset('dong2021', ['excitation.convention=paper'])).convention
        == 'paper'
    )
    with pytest.raises(ValueError):
        build_model('dong2021', convention='nonsense')


def test_fault_window_shape():
    x = np.linspace(-2, 2, 40001)
    for eps in (0.3, 1.0, 2.0):
        w = fault_window(x, eps)
        assert w.max() == 1.0 and w[0] == 0.0 and w[-1] == 0.0
        assert np.trapezoid(w, x) == pytest.approx(eps, rel=1e-6)  # same area as the rectangle
        assert fault_window(0.5 * eps, eps) == pytest.approx(0.5)  # FWHM = eps
        assert np.max(np.abs(np.diff(w))) < 5 * (x[1] - x[0]) / eps  # continuous, bounded slope


@pytest.mark.parametrize(
    'member, period, n_entries', [('sun', 18, 3), ('planet', 27, 2), ('ring', 72, 3)]
)
def test_fault_stiffness_window_period(member, period, n_entries):
    gs = load_gearset(
        'dong2021',
        [
            f'faults=[{{member: {member}, severity: 0.4, planet_index: 1, tooth_index: 2, '
            'engagement_fraction: 1.0}]'
        ],
    )
    m = build_model(gs)
    healthy = build_model('dong2021')
    assert m.excitation_period_cycles == period
    s = np.arange(0.0, 3 * period, 0.01)
    ratio = m.system.stiffness(s) / healthy.system.stiffness(s)
    dips = {}
    for j in range(m.system.n_springs):
        r = ratio[j]
        if np.allclose(r, 1.0):
            continue
        assert r.min() == pytest.approx(0.6, abs=1e-9)  # severity 0.4 at full engagement
        # periodic with the fault period, and loaded for eps = 1 mesh period (integral)
        np.testing.assert_allclose(
            r[: int(period / 0.01)], r[int(period / 0.01) : 2 * int(period / 0.01)], atol=1e-9
        )
        assert np.sum(1 - r[: int(period / 0.01)]) * 0.01 == pytest.approx(0.4 * 1.0, rel=1e-3)
        w = 1 - r[: int(period / 0.01)]
        ang = TWO_PI * s[: int(period / 0.01)] / period  # circular centroid of the dip
        dips[m.system.names[j]] = (
            math.atan2(np.sum(w * np.sin(ang)), np.sum(w * np.cos(ang))) / TWO_PI * period
        ) % period
    assert len(dips) == n_entries
    if member == 'sun':  # the faulty sun tooth meets the planets in turn: N f_m / Z_s overall
        t = sorted(dips.values())
        np.testing.assert_allclose(np.diff(t), period / 3, atol=0.02)
        assert dips['sun_planet2'] == pytest.approx(
            2 + 0.5, abs=0.02
        )  # tooth 2 enters planet 2 at s = 2
    elif (
        member == 'ring'
    ):  # each planet passes the faulty ring tooth once per carrier turn: N f_c overall
        t = sorted(dips.values())
        np.testing.assert_allclose(np.diff(t), period / 3, atol=0.02)
        assert dips['ring_planet2'] == pytest.approx(2 + 0.5, abs=0.02)
    else:  # the planet tooth meets the sun and, half a turn later, the ring
        assert set(dips) == {'sun_planet2', 'ring_planet2'}
        assert (dips['ring_planet2'] - dips['sun_planet2']) % period == pytest.approx(
            period / 2, abs=0.02
        )


def test_linear_matrices_match_structure():
    for name in ('dong2021', 'lin_parker_1999'):
        m = build_model(name)
        M, K, _ = m.system.linear_matrices()
        st = build_structure(m.gearset)
        K2 = st.mean_stiffness_matrix(m.gearset)
        np.testing.assert_allclose(K, K2, rtol=0, atol=1e-12 * np.abs(K2).max())
        np.testing.assert_allclose(np.diag(M), st.mass)


def test_state_matrix_is_the_first_order_form():
    """A = [[0, I], [-M^-1 K, -M^-1 C]] of linear_matrices, for each contact and stiffness."""
    sy = build_model('dong2021').system
    n = sy.ndof
    for contact in ('all', 'free'):
        for stiffness in ('mean', 'max'):
            M, K, C = sy.linear_matrices(contact, stiffness)
            A = sy.state_matrix(contact, stiffness)
            assert A.shape == (2 * n, 2 * n)
            np.testing.assert_array_equal(A[:n, :n], 0.0)
            np.testing.assert_array_equal(A[:n, n:], np.eye(n))
            Mi = np.linalg.inv(M)
            np.testing.assert_allclose(A[n:, :n], -Mi @ K, rtol=1e-12, atol=0)
            np.testing.assert_allclose(A[n:, n:], -Mi @ C, rtol=1e-12, atol=0)
    with pytest.raises(ValueError):
        sy.state_matrix('half')


def test_mean_load_mapping(dong):
    """F_1 = T_1 / (b_c w_n^2 m_es r_bs), w_n^2 = k_sm (1/m_es + 1/m_ep); the static state
    shares T_1 / r_bs equally over the sun-planet meshes."""
    gs = dong.gearset
    m_es, m_ep = gs.equivalent_mass_kg('sun'), gs.equivalent_mass_kg('planet')
    w_n = math.sqrt(1.16e9 * (1 / m_es + 1 / m_ep))
    assert dong.omega_n == pytest.approx(w_n)
    assert w_n == pytest.approx(2208, rel=1e-3)  # model-notes item 7
    T1 = 1.0 * 10e-6 * w_n**2 * m_es * gs.base_radius_m('sun')
    assert dong.input_torque_n_m == pytest.approx(T1)
    q, v = dong.static_state()
    sy = dong.system
    x = sy.G @ q - sy.e0
    F = sy.k_mean * dead_zone(x, sy.clearance)
    np.testing.assert_allclose(
        F[dong.mesh_groups['sun_planet']], T1 / gs.base_radius_m('sun') / 3, rtol=1e-9
    )
    # planet torque balance: equal sun and ring mesh forces; carrier anchor carries
    # (1 + Z_r/Z_s) T_1
    np.testing.assert_allclose(
        F[dong.mesh_groups['ring_planet']], F[dong.mesh_groups['sun_planet']], rtol=1e-9
    )
    cu = dong.spring_index['carrier.u']
    assert F[cu] * gs.carrier_radius_m == pytest.approx(5 * T1, rel=1e-9)
    # static: no net force on the housing
    np.testing.assert_allclose(
        dong.housing_force(q, v, 0.0, 2000.0, frame='carrier'), 0.0, atol=1e-6
    )
    # the torque can be scaled directly
    half = build_model('dong2021', mean_force=0.5)
    assert half.input_torque_n_m == pytest.approx(0.5 * T1)


def test_kernel_rhs_equals_reference_rhs():
    rng = np.random.default_rng(3)
    models = [
        build_model('dong2021'),
        build_model(
            load_gearset(
                'dong2021',
                PHASED + ['planets.mesh_phasing=true', 'faults=[{member: sun, severity: 0.3}]'],
            )
        ),
        build_model(load_gearset('lin_parker_1999', ['meshes.sun_planet.backlash_m=5e-6'])),
        BacklashOscillator(),
    ]
    for m in models:
        sy = m.system
        q0, _ = m.static_state()
        for _ in range(5):
            q = q0 + rng.normal(size=sy.ndof) * 2e-5
            v = rng.normal(size=sy.ndof) * 1e-2
            s = rng.uniform(0, 40)
            omega = rng.uniform(500, 5000)
            acc, x = kernel_rhs(sy, s, omega, q, v)
            ref = reference_rhs(1.5, np.r_[q, v], sy, omega, s - omega * 1.5 / TWO_PI, 0.0)
            np.testing.assert_allclose(
                acc, ref[sy.ndof :], rtol=1e-10, atol=1e-12 * np.abs(ref[sy.ndof :]).max()
            )
            np.testing.assert_array_equal(ref[: sy.ndof], v)
            np.testing.assert_allclose(
                x,
                spring_state(sy, s, q, v, omega)['x'][:, 0],
                rtol=1e-12,
                atol=1e-12 * np.abs(x).max(),
            )  # rounding at the largest spring state
            f = compiled_rhs(sy, omega, s - omega * 1.5 / TWO_PI, 0.0)
            np.testing.assert_allclose(
                f(1.5, np.r_[q, v]), ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max()
            )


def _translational_inertia_force(m: NonlinearModel, acc: np.ndarray) -> np.ndarray:
    """sum of m a over all bodies, carrier-frame x, y."""
    st = m.structure
    out = np.zeros(2)
    members = ['sun', 'carrier'] + ([] if st.ring_fixed else ['ring'])
    for mem in members:
        out += st.mass[st.index(f'{mem}.x')] * np.array(
            [acc[st.index(f'{mem}.x')], acc[st.index(f'{mem}.y')]]
        )
    for n, psi in enumerate(st.planet_angles_rad):
        z, e = st.index(f'planet{n + 1}.zeta'), st.index(f'planet{n + 1}.eta')
        er, et = (
            np.array([math.cos(psi), math.sin(psi)]),
            np.array([-math.sin(psi), math.cos(psi)]),
        )
        out += st.mass[z] * (acc[z] * er + acc[e] * et)
    return out


@pytest.mark.parametrize('name', ['dong2021', 'lin_parker_1999'])
def test_housing_force_balances_inertia(name):
    """Newton for the whole train: the forces the housing receives equal minus the sum of
    the bodies' m a (no other external force; the input torque is a pure couple)."""
    m = (
        build_model(name)
        if name == 'dong2021'
        else build_model(
            load_gearset(
                name,
                ['excitation.mean_force=0.3', 'supports.carrier.torsional_stiffness_n_per_m=1e8'],
            )
        )
    )
    sy = m.system
    rng = np.random.default_rng(7)
    q0, _ = m.static_state()
    for _ in range(4):
        q = q0 + rng.normal(size=sy.ndof) * 1e-5
        v = rng.normal(size=sy.ndof) * 1e-2
        s, omega = rng.uniform(0, 10), 3000.0
        acc = reference_rhs(0.0, np.r_[q, v], sy, omega, s)[sy.ndof :]
        F = m.housing_force(q, v, s, 2000.0, frame='carrier')[:, 0]
        np.testing.assert_allclose(
            F + _translational_inertia_force(m, acc), 0.0, atol=1e-9 * np.abs(F).max() + 1e-9
        )
        # the fixed-frame force is the carrier-frame force rotated by the carrier angle
        th = TWO_PI * s / m.gearset.geometry.ring_teeth
        Ff = m.housing_force(q, v, s, 2000.0, frame='fixed')[:, 0]
        np.testing.assert_allclose(
            Ff,
            [math.cos(th) * F[0] - math.sin(th) * F[1], math.sin(th) * F[0] + math.cos(th) * F[1]],
            rtol=1e-12,
            atol=1e-9,
        )


def test_outputs_shapes(dong):
    q, v = dong.static_state()
    Q = np.repeat(q[:, None], 5, axis=1)
    V = np.zeros_like(Q)
    s = np.linspace(0, 1, 5)
    d = dong.mesh_deflection(Q, s)
    assert set(d) == {'sun_planet', 'ring_planet'} and d['sun_planet'].shape == (3, 5)
    f = dong.mesh_force(Q, V, s, 2000.0)
    assert f['ring_planet'].shape == (3, 5) and np.all(f['sun_planet'] > 0)
    b = dong.bearing_force(Q, V, s, 2000.0)
    assert b['planet_tangential'].shape == (3, 5) and 'sun.x' in b and 'carrier.u' in b
    assert dong.housing_force(Q, V, s, 2000.0).shape == (2, 5)
    assert dong.describe()['mesh_damping_n_s_per_m']['sun_planet'] == pytest.approx(
        26262.6, rel=1e-4
    )


def test_ring_elastic_option():
    m = build_model('lin_parker_1999')
    assert m.ndof == 18 and not m.structure.ring_fixed
    assert 'ring.x' in m.spring_index and 'ring.u' in m.spring_index
    # ring-planet damping uses the ring's equivalent mass (Eq. 23 with 1/m_er)
    assert np.all(m.system.damping[m.mesh_groups['ring_planet']] == 0.0)  # zeta = 0 in this file
    g = load_gearset('lin_parker_1999', ['meshes.ring_planet.damping_ratio=0.05'])
    c = build_model(g).system.damping[0 + 3]
    assert c == pytest.approx(2 * 0.05 * math.sqrt(5e8 / (1 / 3.0 + 1 / 0.61)))


def test_energy_function():
    osc = BacklashOscillator(backlash=1.0)
    assert osc.system.energy(np.array([3.0]), np.array([2.0])) == pytest.approx(0.5 * 4 + 0.5 * 4)
    assert osc.system.energy(np.array([0.5]), np.array([0.0])) == 0.0
