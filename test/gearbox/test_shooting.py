"""Shooting and Floquet multipliers (planetary_monitor.gearbox.shooting, floquet): the
monodromy matrix against difference quotients of the map, the linear model against
exp(lambda T), the orbit against long brute-force integration, failures reported."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.linalg import expm

from planetary_monitor.gearbox import floquet
from planetary_monitor.gearbox.model import BacklashOscillator, SpringSystem, build_model
from planetary_monitor.gearbox.shooting import (
    ShootingError,
    neutral_basis,
    poincare_map,
    reduced_multipliers,
    shoot,
)
from planetary_monitor.gearbox.steady_state import steady_state
from planetary_monitor.units import TWO_PI


def _fd_jacobian(system, omega, y, n_per, events, eps=1e-6, scale=None):
    n = y.size
    scale = np.ones(n) if scale is None else scale
    J = np.zeros((n, n))
    for i in range(n):
        d = np.zeros(n)
        d[i] = eps * scale[i]
        yp = poincare_map(system, omega, y + d, 0.0, 1, n_per, jacobian=False, events=events).y
        ym = poincare_map(system, omega, y - d, 0.0, 1, n_per, jacobian=False, events=events).y
        J[:, i] = (yp - ym) / (2 * d[i])
    return J


@pytest.mark.parametrize('events', [False, True])
def test_monodromy_is_the_derivative_of_the_map_across_contact_switches(events):
    m = BacklashOscillator(zeta=0.05, backlash=1.0, mean_force=0.1, alternating_force=0.02)
    W = 0.905  # single-sided impacts: two dead-zone crossings per period
    y = poincare_map(m.system, W, np.array([1.1, 0.0]), 0.0, 400, jacobian=False).y
    run = poincare_map(m.system, W, y, 0.0, 1, 64, events=events)
    assert run.stats['contact_switches'] == 2
    assert run.stats['split_steps'] == (2 if events else 0)
    J = _fd_jacobian(m.system, W, y, 64, events)
    # exact derivative of the fixed-step map; with located crossings the derivative of the
    # crossing instant comes from a difference quotient (about 1e-4 relative)
    tol = 1e-6 if not events else 3e-4
    assert np.max(np.abs(run.Phi - J)) <= tol * np.max(np.abs(J))
    # the located crossings change the map by O(h) only
    assert (
        np.max(np.abs(run.Phi - poincare_map(m.system, W, y, 0.0, 1, 64, events=not events).Phi))
        < 0.1
    )


def test_monodromy_of_the_coupled_model_matches_difference_quotients():
    model = build_model('dong2021')
    om = model.excitation_omega(5000.0)
    q0, v0 = model.static_state()
    y = poincare_map(model.system, om, np.r_[q0, v0], 0.0, 200, jacobian=False).y
    run = poincare_map(model.system, om, y, 0.0, 1)
    b = model.length_scale_m
    scale = np.r_[np.full(model.ndof, b), np.full(model.ndof, b * om)]
    J = _fd_jacobian(model.system, om, y, 64, True, eps=1e-5, scale=scale)
    E = (run.Phi - J) * scale[None, :] / scale[:, None]
    assert np.max(np.abs(E)) < 1e-3 * np.max(np.abs(J * scale[None, :] / scale[:, None]))


def _linear_chain():
    """2-DOF chain without dead zones and without harmonics: a time-invariant system."""
    G = np.array([[1.0, 0.0], [-1.0, 1.0]])
    system = SpringSystem(
        mass=np.array([1.0, 2.0]),
        G=G,
        k_mean=np.array([1.0, 0.5]),
        damping=np.array([0.04, 0.02]),
        clearance=np.zeros(2),
        kc=np.zeros((2, 1)),
        ks=np.zeros((2, 1)),
        e0=np.zeros(2),
        ec=np.zeros((2, 1)),
        es=np.zeros((2, 1)),
        f0=np.array([0.1, 0.0]),
        fc=np.array([[0.05, 0.0]]),
        fs=np.zeros((1, 2)),
        fault_spring=np.zeros(0, dtype=np.int64),
        fault_severity=np.zeros(0),
        fault_period=np.zeros(0),
        fault_center=np.zeros(0),
        fault_width=np.zeros(0),
        names=('a', 'b'),
    )
    return SimpleNamespace(
        system=system,
        mesh_groups={'a': np.array([0]), 'b': np.array([1])},
        length_scale_m=1.0,
        excitation_period_cycles=1,
        excitation_omega=lambda s: float(s),
        static_state=lambda: (np.linalg.solve((G.T * [1.0, 0.5]) @ G, [0.1, 0.0]), np.zeros(2)),
    )


@pytest.mark.parametrize('which', ['oscillator', 'chain'])
def test_floquet_multipliers_of_the_linear_model_are_exp_lambda_T(which):
    if which == 'oscillator':
        model = BacklashOscillator(zeta=0.05, backlash=0.0, mean_force=0.1, alternating_force=0.05)
    else:
        model = _linear_chain()
    M, K, C = model.system.linear_matrices('all')
    n = model.system.ndof
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    W = 0.8
    T = TWO_PI / W
    expected = np.linalg.eigvals(expm(A * T))
    errs = []
    for n_per in (128, 512):
        orbit = shoot(model, W, n_per=n_per)
        mu = orbit.multipliers
        # match each expected multiplier to the nearest computed one
        errs.append(max(float(np.min(np.abs(mu - e))) for e in expected))
        assert orbit.stable and floquet.is_stable(mu)
    assert errs[1] < 2e-4  # = exp(lambda T) to the scheme's accuracy
    assert errs[1] < errs[0] / 8  # and converging at second order (x 16 in theory)


def test_shooting_finds_the_brute_force_steady_state():
    m = BacklashOscillator(zeta=0.05, backlash=1.0, mean_force=0.1, alternating_force=0.05)
    for W in (0.6, 0.9, 1.3):
        st = steady_state(m, W, 600, 20, samples_per_period=0)
        orbit = shoot(m, W)  # from the static equilibrium: Newton does the work
        assert orbit.iterations >= 1
        rng = st.x_max['mesh'][0] - st.x_min['mesh'][0]
        # same map as the sweep without located crossings: the same orbit to rounding
        same = shoot(m, W, y0=orbit.y0, events=False)
        assert abs(same.x_max[0] - st.x_max['mesh'][0]) < 1e-6 * rng
        assert abs(same.x_min[0] - st.x_min['mesh'][0]) < 1e-6 * rng
        # with them, within the fixed-step scheme's error
        assert abs(orbit.x_max[0] - st.x_max['mesh'][0]) < 1e-2 * rng
        assert abs(orbit.x_min[0] - st.x_min['mesh'][0]) < 1e-2 * rng
        assert orbit.stable == (st.period == 1)


def test_shooting_failure_is_reported_not_silent():
    m = BacklashOscillator(zeta=0.05, backlash=1.0, mean_force=0.1, alternating_force=0.05)
    with pytest.raises(ShootingError, match='did not converge'):
        shoot(m, 0.748, y0=np.array([5.0, 3.0]), max_iter=1)


def test_neutral_directions_of_a_floating_planet_are_pinned_and_left_out_of_stability():
    """dong2021 at 5000 rpm: the planets float in their radial bearing clearance; with equal
    pressure angles both lines of action only see u - zeta sin(alpha), so each planet can
    shift along (zeta, u) = (1, sin alpha) without any force: three multipliers at +1."""
    model = build_model('dong2021')
    orbit = shoot(model, 5000.0, transient_periods=200)
    W = orbit.neutral
    assert W.shape[1] == model.n_planets
    assert np.allclose(orbit.monodromy @ W, W, atol=1e-9)
    assert np.sum(np.abs(orbit.all_multipliers - 1.0) < 1e-9) >= model.n_planets
    assert len(orbit.multipliers) == 2 * model.ndof - model.n_planets
    assert orbit.stable  # judged on the others
    assert np.allclose(
        np.sort(np.abs(reduced_multipliers(orbit.monodromy, np.zeros((2 * model.ndof, 0))))),
        np.sort(np.abs(orbit.all_multipliers)),
    )
    # a planet bearing in contact removes its neutral direction
    b = model.system.clearance
    assert neutral_basis(model.system, np.full(b.size, 1.0), np.full(b.size, -1.0)).shape[1] == 0


def test_flip_and_torus_test_functions():
    assert floquet.flip_test([-0.9, 0.3]) > 0 > floquet.flip_test([-1.1, 0.3])
    assert floquet.flip_test([0.5 + 0.5j, 0.5 - 0.5j]) > 0
    assert floquet.torus_count([1.1 * np.exp(0.4j), 1.1 * np.exp(-0.4j)]) == 2
    assert floquet.torus_count([0.9 * np.exp(0.4j), 0.9 * np.exp(-0.4j)]) == 0
    assert floquet.torus_count([1.2, 0.5]) == 0
    g = floquet.grazing_tests([1.2, 0.5], [0.8, 0.1], [1.0, 0.0])
    assert g[0].tolist() == pytest.approx([0.2, 2.2, -0.2, 1.8])
    assert np.isnan(g[1]).all()
    assert math.isclose(floquet.critical_multiplier([0.2, -0.98], 'period_doubling').real, -0.98)
