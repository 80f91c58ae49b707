"""Steady state: Poincare period classification, contact classes, X_max / X_min, time
histories, conventions and faults."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.gearbox import solvers
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.model import BacklashOscillator, build_model
from planetary_monitor.gearbox.steady_state import (
    classify_impact,
    classify_period,
    steady_state,
    steady_states,
)

TWO_PI = 2.0 * math.pi


@pytest.fixture(scope='module', autouse=True)
def compiled():
    solvers.warm_up()


def test_classify_period_synthetic():
    n = np.arange(60)
    amp = 2.0
    p1 = np.c_[np.full(60, 0.3), np.full(60, -0.1)]
    assert classify_period(p1, amp) == 1
    p2 = np.c_[np.where(n % 2, 1.0, -1.0), np.zeros(60)]
    assert classify_period(p2, amp) == 2
    p3 = np.c_[np.sin(TWO_PI * n / 3), np.cos(TWO_PI * n / 3)]
    assert classify_period(p3, amp) == 3
    qp = np.c_[np.sin(TWO_PI * n * (math.sqrt(5) - 1) / 2), np.zeros(60)]  # quasi-periodic
    assert classify_period(qp, amp) is None
    # tolerance is relative to the amplitude: a 0.1 % wobble is still period 1 ...
    assert classify_period(p1 + 1e-3 * amp * 0.5 * np.sin(n)[:, None], amp) == 1
    # ... a 5 % one is not
    assert classify_period(p1 + 0.05 * amp * np.sin(n)[:, None], amp) is None
    # k needs 2 k kept periods; with a fault only multiples of the excitation period count
    assert classify_period(p3[:6], amp) is None
    assert classify_period(p1, amp, base=18) == 18
    p5 = np.c_[np.sin(TWO_PI * n / 5), np.zeros(60)]
    assert classify_period(p5, amp) == 5
    assert classify_period(p5, amp, base=18) is None  # 90 cycles would need 180 samples


def test_classify_impact():
    b = 1.0
    assert classify_impact(1.2, b) == 'none'
    assert classify_impact(0.99, b) == 'single_sided'
    assert classify_impact(-0.5, b) == 'single_sided'
    assert classify_impact(-1.01, b) == 'double_sided'
    assert classify_impact(-5.0, 0.0) == 'none'  # no dead zone: linear mesh


@pytest.fixture(scope='module')
def osc():
    return BacklashOscillator(zeta=0.02, backlash=1.0, mean_force=0.1, alternating_force=0.3)


@pytest.mark.parametrize(
    'omega, period, impact',
    [
        (1.95, 2, 'single_sided'),
        (1.6, None, 'single_sided'),
        (1.0, None, 'double_sided'),
        (3.0, 1, 'none'),
    ],
)
def test_sdof_periods_confirmed_by_reference(osc, omega, period, impact):
    """Period-2, non-periodic and double-sided responses of the backlash oscillator; the
    adaptive reference started from the same state gives the same classification."""
    st = steady_state(osc, omega, 300, 60, 16)
    assert st.period == period
    assert st.impact['mesh'] == impact
    fs = st.final_state
    ref = solvers.integrate_reference(
        osc.system,
        omega,
        np.r_[fs.q, fs.v],
        fs.phase_cycles,
        60,
        rtol=1e-10,
        t_eval=np.arange(61) * TWO_PI / omega,
    )
    pts = np.c_[ref.y[0], ref.y[1] / omega]
    assert classify_period(pts, st.amplitude) == period
    assert classify_impact(float(ref.y[0].min()), 1.0) == impact or period is None


@pytest.fixture(scope='module')
def dong_ss():
    m = build_model('dong2021')
    return m, steady_state(m, 2000.0, 150, 50, 32)


def test_gear_steady_state_physical(dong_ss):
    m, st = dong_ss
    assert st.mesh_hz == pytest.approx(480.0)
    assert st.period == 1
    assert st.impact == {'sun_planet': 'none', 'ring_planet': 'none'}
    S = 50 * 32
    assert st.time_s.shape == (S,) and st.q.shape == (m.ndof, S)
    assert st.mesh_deflection_m['sun_planet'].shape == (3, S)
    np.testing.assert_allclose(np.diff(st.time_s), 1 / (480.0 * 32))
    # all planets equal (no phasing, no fault), and X brackets the static value
    np.testing.assert_allclose(st.x_max['sun_planet'], st.x_max['sun_planet'][0], rtol=1e-9)
    x_static = (m.system.G @ m.static_state()[0] - m.system.e0)[
        m.mesh_groups['sun_planet'][0]
    ] / 1e-5
    assert st.x_min['sun_planet'][0] < x_static < st.x_max['sun_planet'][0]
    assert st.x_max['sun_planet'][0] == pytest.approx(2.198, abs=0.01)
    assert st.x_min['sun_planet'][0] == pytest.approx(1.935, abs=0.01)
    # the sampled history agrees with the tracked extremes (sampling error only)
    X = st.mesh_deflection_m['sun_planet'][0] / 1e-5
    assert (
        X.max() <= st.x_max['sun_planet'][0] + 1e-9 and X.max() > st.x_max['sun_planet'][0] - 0.01
    )
    # one mesh period of Poincare points per kept period
    assert st.poincare['ring_planet'].shape == (3, 51)
    d = st.to_dict('up')
    assert (
        d['period'] == 1
        and d['direction'] == 'up'
        and set(d['meshes']) == {'sun_planet', 'ring_planet'}
    )
    assert set(d['meshes']['sun_planet']) == {'max', 'min', 'impact'}
    assert st.housing_force_n.shape == (2, S)
    assert st.mesh_force_n['sun_planet'].shape == (3, S)
    np.testing.assert_allclose(
        st.mesh_force_n['sun_planet'].mean(), 12598, rtol=0.02
    )  # mean mesh load


def _peak_hz(x, fs):
    x = x - x.mean()
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x))))
    f = np.fft.rfftfreq(len(x), 1 / fs)
    return f[np.argmax(spec)]


def test_spectrum_and_conventions(dong_ss):
    """The response's strongest line is the mesh frequency: f_m physically, f_m / 2 pi in
    the paper convention (model-notes item 7). The paper-convention run is at 2500 rpm
    (f_exc = 95.5 Hz): at 2000 rpm its third harmonic, 229 Hz, sits on the 227 Hz torsional
    mode and outgrows the fundamental."""
    m, st = dong_ss
    fs = 1 / (st.time_s[1] - st.time_s[0])
    assert _peak_hz(st.mesh_deflection_m['sun_planet'][0], fs) == pytest.approx(480.0, rel=0.01)
    paper = build_model('dong2021', convention='paper')
    sp = steady_state(paper, 2500.0, 60, 50, 32)
    assert sp.mesh_hz == pytest.approx(600.0 / TWO_PI)
    fs = 1 / (sp.time_s[1] - sp.time_s[0])
    assert _peak_hz(sp.mesh_deflection_m['sun_planet'][0], fs) == pytest.approx(
        600.0 / TWO_PI, rel=0.01
    )
    H = st.housing_force_n
    assert np.all(np.isfinite(H))


def test_fault_response_period():
    """A sun-tooth fault: the excitation repeats every Z_s = 18 mesh cycles; the Poincare
    classification (once per mesh period) reports period 18, and the kept window is
    extended to 2 x 18 periods."""
    gs = load_gearset(
        'dong2021', ['faults=[{member: sun, severity: 0.3, engagement_fraction: 1.0}]']
    )
    m = build_model(gs)
    assert m.excitation_period_cycles == 18
    st = steady_state(m, 3000.0, 150, 20, 8)
    assert st.kept_periods == 36
    assert st.period == 18
    # the fault lowers the loaded stiffness: the faulty mesh deflects more while engaged
    healthy = steady_state(build_model('dong2021'), 3000.0, 150, 20, 0)
    assert st.x_max['sun_planet'][0] > healthy.x_max['sun_planet'][0]


def test_continuation_and_batch():
    m = build_model('dong2021', mean_force=0.5)
    a = steady_state(m, 3000.0, 100, 20, 0)
    b = steady_state(m, 3000.0, 0, 20, 0, initial_state=a.final_state)
    # continuing from a steady state gives the same steady state immediately
    np.testing.assert_allclose(b.x_max['sun_planet'], a.x_max['sun_planet'], rtol=1e-4)
    assert b.final_state.time_s == pytest.approx(
        a.final_state.time_s + 20 * TWO_PI / m.excitation_omega(3000.0)
    )
    many = steady_states(
        m, [2000.0, 3000.0], transient_periods=100, kept_periods=20, samples_per_period=0
    )
    np.testing.assert_allclose(many[1].x_max['sun_planet'], a.x_max['sun_planet'], rtol=1e-12)
