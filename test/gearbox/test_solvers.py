"""Integrators: linear resonances vs the modal model, energy behaviour, fast vs adaptive
reference, simulate() continuity, RK4 stability step."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sl

from planetary_monitor.gearbox import solvers
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.model import BacklashOscillator, build_model
from planetary_monitor.gearbox.solvers import (
    SimState,
    integrate_periods,
    integrate_reference,
    rk4_stability_radius,
    simulate,
    stable_step,
)
from planetary_monitor.gearbox.steady_state import steady_state
from planetary_monitor.gearbox.structure import build_structure

TWO_PI = 2.0 * math.pi

LINEAR = [
    'meshes.sun_planet.backlash_m=0',
    'meshes.ring_planet.backlash_m=0',
    'supports.sun.clearance_m=0',
    'supports.planet.clearance_m=0',
    'meshes.sun_planet.stiffness_harmonics=[]',
    'meshes.ring_planet.stiffness_harmonics=[]',
    'meshes.sun_planet.transmission_error.harmonics=[]',
    'meshes.ring_planet.transmission_error.harmonics=[]',
]
CONSERVATIVE = [
    'meshes.sun_planet.damping_ratio=0',
    'meshes.ring_planet.damping_ratio=0',
    'supports.sun.damping_n_s_per_m=0',
    'supports.planet.damping_n_s_per_m=0',
    'supports.carrier.damping_n_s_per_m=0',
    'supports.carrier.torsional_damping_n_s_per_m=0',
    'meshes.sun_planet.stiffness_harmonics=[]',
    'meshes.ring_planet.stiffness_harmonics=[]',
    'meshes.sun_planet.transmission_error.harmonics=[]',
    'meshes.ring_planet.transmission_error.harmonics=[]',
    'excitation.force_harmonics=[]',
    'supports.sun.clearance_m=0',
    'supports.planet.clearance_m=0',
]


@pytest.fixture(scope='module', autouse=True)
def compiled():
    solvers.warm_up()


def _modal_hz(gs):
    st = build_structure(gs)
    w2 = sl.eigh(st.mean_stiffness_matrix(gs), st.mass_matrix(), eigvals_only=True)
    return np.sqrt(np.clip(w2, 0, None)) / TWO_PI


def test_frf_peaks_on_modal_frequencies():
    """Backlash and clearances zero, constant stiffness: the forced-response peaks of the
    model's own linearised matrices (M, K, C assembled from its springs) fall on the
    eigenfrequencies of structure.mean_stiffness_matrix within 0.5 %. Each mode r is
    driven by the force pattern M phi_r and observed through phi_r' M x (light damping)."""
    gs = load_gearset(
        'dong2021',
        LINEAR
        + [
            'meshes.sun_planet.damping_ratio=1e-4',
            'meshes.ring_planet.damping_ratio=1e-4',
            'supports.sun.damping_n_s_per_m=1',
            'supports.planet.damping_n_s_per_m=1',
            'supports.carrier.damping_n_s_per_m=1',
            'supports.carrier.torsional_damping_n_s_per_m=1',
        ],
    )
    m = build_model(gs)
    M, K, C = m.system.linear_matrices()
    st = build_structure(gs)
    w2, phi = sl.eigh(st.mean_stiffness_matrix(gs), st.mass_matrix())
    f_modes = np.sqrt(w2) / TWO_PI
    assert f_modes[0] < 5.0  # the softly anchored rigid train
    assert f_modes[1:5] == pytest.approx([219.2, 219.2, 227.4, 384.4], abs=0.05)
    for r, f0 in enumerate(f_modes):
        f = f0 * np.linspace(0.98, 1.02, 801)
        w = TWO_PI * f
        force = M @ phi[:, r]
        amp = np.array(
            [abs(phi[:, r] @ M @ np.linalg.solve(K - wi**2 * M + 1j * wi * C, force)) for wi in w]
        )
        i = int(np.argmax(amp))
        assert 0 < i < len(f) - 1, f'no peak near {f0} Hz'
        assert abs(f[i] / f0 - 1) < 0.005, (f0, f[i])


def test_time_domain_resonance_on_modal_frequency():
    """The fast integrator's steady-state mesh-deflection amplitude, excited by the input
    torque harmonic and swept in speed through the 227.4 Hz torsional mode, peaks on the
    modal frequency within 0.5 %; at the peak it matches the linear harmonic response
    within 3 %. (With this light damping, zeta ~ 1 %, the resonance flanks move by ~10 %
    for a 0.1 % frequency error, which is the order of the 64-step scheme's dispersion;
    the flanks are checked within 10 %.)"""
    gs = load_gearset(
        'dong2021',
        LINEAR
        + [
            'meshes.sun_planet.damping_ratio=0.01',
            'meshes.ring_planet.damping_ratio=0.01',
            'supports.sun.damping_n_s_per_m=1e3',
            'supports.planet.damping_n_s_per_m=1e3',
            'supports.carrier.damping_n_s_per_m=1e3',
            'supports.carrier.torsional_damping_n_s_per_m=1e3',
            'excitation.force_harmonics=[{amplitude: 0.01}]',
        ],
    )
    m = build_model(gs)
    f_modes = _modal_hz(gs)
    f_mode = f_modes[np.argmin(np.abs(f_modes - 227.4))]
    assert f_mode == pytest.approx(227.4, abs=0.1)
    M, K, C = m.system.linear_matrices()
    g = m.system.G[m.mesh_groups['sun_planet'][0]]
    rpm_mode = f_mode / 0.24
    speeds = rpm_mode * np.linspace(0.97, 1.03, 13)
    amps, lin = [], []
    state = None
    for rpm in speeds:
        st = steady_state(m, rpm, 300, 20, 0, initial_state=state)
        state = st.final_state
        amps.append(0.5 * (st.x_max['sun_planet'][0] - st.x_min['sun_planet'][0]))
        w = m.excitation_omega(rpm)
        X = np.linalg.solve(K - w**2 * M + 1j * w * C, m.system.fc[0])
        lin.append(abs(g @ X) / m.length_scale_m)
    amps, lin = np.array(amps), np.array(lin)
    np.testing.assert_allclose(amps, lin, rtol=0.10)
    i = int(np.argmax(amps))
    assert amps[i] == pytest.approx(lin.max(), rel=0.03)
    assert 0 < i < len(speeds) - 1
    # parabola through the top three points (log amplitude)
    y = np.log(amps[i - 1 : i + 2])
    x = speeds[i - 1 : i + 2]
    a, b, _ = np.polyfit(x, y, 2)
    f_peak = -b / (2 * a) * 0.24
    assert abs(f_peak / f_mode - 1) < 0.005, (f_peak, f_mode)


def _conservative_pair():
    loaded = build_model(load_gearset('dong2021', CONSERVATIVE))
    free = build_model(load_gearset('dong2021', CONSERVATIVE + ['excitation.mean_force=0.0']))
    q0, _ = loaded.static_state()  # release the load: the train rattles in its backlash
    return free, q0, np.zeros(free.ndof)


def test_energy_conservation_reference():
    """Undamped, unforced, constant stiffness, mesh backlash 10 um: the adaptive reference
    (DOP853, rtol 1e-8) keeps the energy within 1e-6 over 1000 mesh periods (at 10000 rpm)
    while the released train rattles through its backlash (double-sided contact). This
    run needs ~1.7e6 right-hand-side calls, so it uses the compiled right-hand side of the
    same equations (test_model checks it equals the numpy one to rounding)."""
    m, q0, v0 = _conservative_pair()
    sy = m.system
    assert np.all(sy.damping == 0) and np.all(sy.f0 == 0) and sy.n_harmonics == 0
    E0 = sy.energy(q0, v0)
    omega = m.excitation_omega(10000.0)
    n_per = 1000
    r = integrate_reference(
        sy,
        omega,
        np.r_[q0, v0],
        0.0,
        n_per,
        rtol=1e-8,
        rhs='compiled',
        t_eval=np.linspace(0, n_per * TWO_PI / omega, 2001),
    )
    x = sy.G[m.mesh_groups['sun_planet']] @ r.y[: sy.ndof] - sy.e0[0]
    assert np.min(x) < -1e-5 and np.max(x) > 1e-5  # contact loss and back-flank contact
    E = sy.energy(r.y[: sy.ndof], r.y[sy.ndof :])
    assert np.max(np.abs(E / E0 - 1)) < 1e-6


def test_energy_behaviour_fast_scheme():
    """The fast TR-BDF2 scheme is L-stable and numerically dissipative by design: on the
    same conservative problem its energy never grows and decays by less than 1 % over
    1000 mesh periods (measured 7e-4; RK4 at its default step: 4e-3)."""
    m, q0, v0 = _conservative_pair()
    sy = m.system
    E0 = sy.energy(q0, v0)
    omega = m.excitation_omega(10000.0)
    r = integrate_periods(sy, omega, q0, v0, 0.0, 1000, 1000, track=[0])
    E = sy.energy(r.poincare[:, : sy.ndof].T, r.poincare[:, sy.ndof :].T) / E0
    assert np.max(E) <= 1 + 1e-9
    assert E[-1] > 0.99
    assert abs(E[10] - 1) < 1e-6  # resolved motion: tiny loss per period


@pytest.fixture(scope='module')
def light_model():
    """F_1 = 0.1 with the stiff, lightly damped carrier anchor of test_sweep.STIFF_ANCHOR,
    which has a hysteresis loop with jumps at the 234 Hz mode (the file's soft anchor only
    grazes contact loss there, without jumps)."""
    return build_model(
        load_gearset(
            'dong2021',
            [
                'supports.carrier.torsional_stiffness_n_per_m=1e8',
                'supports.carrier.torsional_damping_n_s_per_m=1e3',
                'excitation.mean_force=0.1',
            ],
        )
    )


def test_fast_vs_reference_three_speeds(light_model):
    """X_max / X_min of the fast integrator within 0.5 % of the adaptive DOP853 reference
    from the same steady-state start, at three speeds; 975 rpm is on the impacting down
    branch of a hysteresis loop (the up branch is not impacting there), right next to the
    down jump at 925-950 rpm (F_1 = 0.1, stiff anchor, physical convention)."""
    m = light_model
    sy = m.system
    st = None
    for rpm in (1100.0, 1050.0, 1000.0, 975.0):  # down-sweep continuation
        st = steady_state(
            m, rpm, 150 if st else 450, 50, 0, initial_state=st.final_state if st else None
        )
    assert st.impact['sun_planet'] == 'single_sided'
    up = None
    for rpm in (900.0, 950.0, 975.0):  # up-sweep continuation
        up = steady_state(
            m, rpm, 150 if up else 450, 50, 0, initial_state=up.final_state if up else None
        )
    assert up.impact['sun_planet'] == 'none'  # bistable at 975 rpm: next to a jump
    starts = [(975.0, st.final_state)]
    for rpm in (1500.0, 4000.0):
        starts.append((rpm, steady_state(m, rpm, 150, 50, 0).final_state))
    track = np.r_[m.mesh_groups['sun_planet'], m.mesh_groups['ring_planet']]
    n_per = 10
    for rpm, fs in starts:
        om = m.excitation_omega(rpm)
        T = TWO_PI / om
        fast = integrate_periods(sy, om, fs.q, fs.v, fs.phase_cycles, n_per, n_per, track=track)
        ref = integrate_reference(
            sy,
            om,
            np.r_[fs.q, fs.v],
            fs.phase_cycles,
            n_per,
            rtol=1e-7,
            t_eval=np.linspace(0, n_per * T, n_per * 256 + 1),
        )
        e, _ = sy.transmission_error(ref.s)
        X = sy.G[track] @ ref.y[: sy.ndof] - e[track]
        for got, want in ((fast.x_max, X.max(axis=1)), (fast.x_min, X.min(axis=1))):
            np.testing.assert_allclose(got, want, rtol=5e-3)


def test_rk4_and_trbdf2_agree(light_model):
    m = light_model
    om = m.excitation_omega(2000.0)
    q, v = m.static_state()
    a = integrate_periods(m.system, om, q, v, 0.0, 60, 20, track=[0, 3], method='rk4')
    b = integrate_periods(m.system, om, q, v, 0.0, 60, 20, track=[0, 3], method='trbdf2')
    np.testing.assert_allclose(a.x_max, b.x_max, rtol=1e-3)
    np.testing.assert_allclose(a.x_min, b.x_min, rtol=1e-3)
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=2e-3 * np.abs(a.q).max())
    with pytest.raises(ValueError):
        integrate_periods(m.system, om, q, v, 0.0, 1, method='euler')


def test_rk4_stability_radius():
    assert rk4_stability_radius(-1.0) == pytest.approx(2.785, abs=1e-3)
    assert rk4_stability_radius(1j) == pytest.approx(2 * math.sqrt(2), abs=1e-6)
    m = build_model('dong2021')
    h = stable_step(m.system)
    assert 3e-6 < h < 5e-6  # model-notes: RK4 needs dt < ~4.6 us


def test_simulate_blocks_are_continuous():
    m = build_model('dong2021', mean_force=0.5)
    one = simulate(m, 3000.0, periods=40, samples_per_period=16)
    a = simulate(m, 3000.0, periods=17, samples_per_period=16)
    b = simulate(m, 3000.0, periods=23, samples_per_period=16, initial_state=a.state)
    assert b.time_s[0] == pytest.approx(a.state.time_s)
    np.testing.assert_allclose(np.r_[a.time_s, b.time_s], one.time_s, atol=1e-12)
    np.testing.assert_allclose(
        np.r_[a.phase_cycles, b.phase_cycles] % 1, one.phase_cycles % 1, atol=1e-9
    )
    xa = np.hstack((a.mesh_deflection_m()['sun_planet'], b.mesh_deflection_m()['sun_planet']))
    np.testing.assert_allclose(
        xa, one.mesh_deflection_m()['sun_planet'], rtol=0, atol=1e-9
    )  # 1e-4 b_c
    np.testing.assert_allclose(
        b.state.q, one.state.q, rtol=0, atol=1e-3 * np.abs(one.state.q).max()
    )
    # arbitrary durations and sample rates, speed changes between blocks
    c = simulate(m, 4000.0, duration_s=0.0123, sample_rate_hz=20000.0, initial_state=b.state)
    assert len(c.time_s) == math.ceil(0.0123 * 20000 - 1e-9)
    np.testing.assert_allclose(np.diff(c.time_s), 5e-5)
    assert c.state.time_s == pytest.approx(b.state.time_s + 0.0123)
    fm = m.excitation_hz(4000.0)
    assert c.state.phase_cycles == pytest.approx(
        (b.state.phase_cycles + fm * 0.0123) % m.phase_wrap_cycles
    )
    H = c.housing_force_n()
    assert H.shape == (2, len(c.time_s)) and np.all(np.isfinite(H))
    assert c.mesh_force_n()['ring_planet'].shape == (3, len(c.time_s))
    with pytest.raises(ValueError):
        simulate(m, 3000.0)


def test_simulate_samples_match_steps():
    """Hermite samples between steps agree with integrating to the sample time."""
    osc = BacklashOscillator(zeta=0.05, mean_force=0.1, alternating_force=0.05)
    r = simulate(osc, 0.8, periods=30, sample_rate_hz=0.8 / TWO_PI * 7.3)  # incommensurate
    s0 = SimState(np.array([1.1]), np.array([0.0]), 0.0, 0.0)
    r = simulate(osc, 0.8, periods=30, sample_rate_hz=0.8 / TWO_PI * 7.3, initial_state=s0)
    t_k = r.time_s[101]
    direct = simulate(osc, 0.8, duration_s=t_k, initial_state=s0, steps_per_period=64)
    assert r.q[0, 101] == pytest.approx(direct.state.q[0], abs=2e-4)


def test_run_batch_threads(light_model):
    m = light_model
    jobs = [
        lambda rpm=rpm: steady_state(m, rpm, 40, 10, 0).x_max['sun_planet'][0]
        for rpm in (1500.0, 2500.0, 3500.0)
    ]
    serial = solvers.run_batch(jobs, workers=1)
    parallel = solvers.run_batch(jobs, workers=2)
    assert serial == parallel
