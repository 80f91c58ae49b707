"""Speed sweeps: SDOF backlash hysteresis through the same code (checked against the
adaptive reference), no jumps without backlash, jumps and impact regions with it, the
JSON form, progress reporting, planet selection and the jump criterion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.gearbox import solvers
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.model import BacklashOscillator, build_model
from planetary_monitor.gearbox.steady_state import IMPACT_KINDS, steady_state
from planetary_monitor.gearbox.sweep import SweepPoint, detect_jumps, impact_regions, sweep

TWO_PI = 2.0 * math.pi


@pytest.fixture(scope='module', autouse=True)
def compiled():
    solvers.warm_up()


@pytest.fixture(scope='module')
def sdof_sweep():
    osc = BacklashOscillator(zeta=0.05, backlash=1.0, mean_force=0.1, alternating_force=0.05)
    return osc, sweep(osc, np.round(np.arange(0.40, 1.30001, 0.02), 4), 'both', 150, 50)


def test_sdof_hysteresis(sdof_sweep):
    """x'' + 2 zeta x' + f(x) = F_m + F_a cos(W t): softening primary resonance with a
    bistable range; the up sweep jumps up at its right end, the down sweep jumps down at
    its left end, and both jumps coincide with the loss of contact."""
    osc, r = sdof_sweep
    jumps = {(j.direction, j.mesh): j.speed_rpm for j in r.jumps}
    assert set(jumps) == {('up', 'mesh'), ('down', 'mesh')}
    up, down = jumps[('up', 'mesh')], jumps[('down', 'mesh')]
    assert 0.70 <= up <= 0.80 and 0.40 < down <= 0.50 and down < up
    s, xu, nu = r.curve('mesh', 'up')
    _, xd, nd = r.curve('mesh', 'down')
    bist = (s > down) & (s < up)
    assert np.all(xd[bist] - xu[bist] > 0.1)  # the down branch rides the resonant branch
    assert np.all(np.abs(xd[s > up + 0.03] - xu[s > up + 0.03]) < 1e-3)  # unique elsewhere
    regions = {(g.direction, g.impact): (g.start_rpm, g.end_rpm) for g in r.impact_regions}
    assert regions[('up', 'single_sided')][0] == pytest.approx(up, abs=0.05)
    assert regions[('down', 'single_sided')][0] == pytest.approx(down + 0.02, abs=0.021)


def test_sdof_branches_confirmed_by_reference(sdof_sweep):
    """Both coexisting steady states inside the bistable range are attractors of the
    adaptive reference too: started from each branch's state, DOP853 stays on it with
    X_max / X_min within 0.5 %."""
    osc, r = sdof_sweep
    W = 0.60
    for direction in ('up', 'down'):
        # rebuild the branch state at W by continuation (same code as the sweep)
        seq = [x for x in np.round(np.arange(0.40, 1.30001, 0.02), 4)]
        seq = [x for x in seq if x <= W] if direction == 'up' else [x for x in seq[::-1] if x >= W]
        st = None
        for x in seq:
            st = steady_state(
                osc, x, 150 if st else 450, 50, 0, initial_state=st.final_state if st else None
            )
        p = next(p for p in r.points if p.direction == direction and abs(p.speed_rpm - W) < 1e-9)
        assert p.meshes['mesh']['max'] == pytest.approx(st.x_max['mesh'][0], rel=1e-9)
        fs = st.final_state
        ref = solvers.integrate_reference(
            osc.system,
            W,
            np.r_[fs.q, fs.v],
            fs.phase_cycles,
            50,
            rtol=1e-10,
            t_eval=np.linspace(0, 50 * TWO_PI / W, 50 * 256 + 1),
        )
        tail = ref.y[0][-30 * 256 :]
        assert tail.max() == pytest.approx(p.meshes['mesh']['max'], rel=5e-3)
        assert tail.min() == pytest.approx(p.meshes['mesh']['min'], rel=5e-3)


# A stiff, lightly damped carrier anchor (1e8 N/m, 1e3 N s/m): the 234 Hz torsional mode is
# then damped at 1.6 % (3.3 % with the file's soft, damped anchor), and at F_1 = 0.1 the
# backlash gives a clear softening hysteresis loop there, which these tests of the jump and
# impact detection need. (With the file's anchor contact is lost only marginally, no jumps.)
STIFF_ANCHOR = [
    'supports.carrier.torsional_stiffness_n_per_m=1e8',
    'supports.carrier.torsional_damping_n_s_per_m=1e3',
]


def _light(backlash: bool):
    ov = (
        []
        if backlash
        else [
            'meshes.sun_planet.backlash_m=0',
            'meshes.ring_planet.backlash_m=0',
            'supports.sun.clearance_m=0',
            'supports.planet.clearance_m=0',
        ]
    )
    return build_model(load_gearset('dong2021', STIFF_ANCHOR + ov + ['excitation.mean_force=0.1']))


SPEEDS = np.arange(850.0, 1150.1, 25.0)


def test_no_backlash_no_jumps_no_impacts():
    """Zero backlash and clearances: the model is linear, up and down agree, no jumps and
    no impact regions, though the resonance at ~976 rpm is sharp at this resolution."""
    r = sweep(_light(False), SPEEDS, 'both', 150, 30)
    assert r.jumps == [] and r.impact_regions == []
    for mesh in ('sun_planet', 'ring_planet'):
        s, xu, nu = r.curve(mesh, 'up')
        _, xd, nd = r.curve(mesh, 'down')
        np.testing.assert_allclose(xu, xd, rtol=2e-3)
        assert xu.max() - xu.min() > 0.05  # there is a resonance
    assert all(p.period == 1 for p in r.points)
    assert all(p.meshes[m]['impact'] == 'none' for p in r.points for m in p.meshes)


def test_backlash_jumps_and_impact_regions():
    """Same light load with the 10 um backlash: contact loss near the torsional resonance,
    a softening hysteresis loop, jumps on both branches and impact regions."""
    r = sweep(_light(True), SPEEDS, 'both', 150, 30)
    dirs = {(j.direction, j.mesh) for j in r.jumps}
    assert {
        ('up', 'sun_planet'),
        ('down', 'sun_planet'),
        ('up', 'ring_planet'),
        ('down', 'ring_planet'),
    } <= dirs
    up = min(j.speed_rpm for j in r.jumps if j.direction == 'up')
    down = max(j.speed_rpm for j in r.jumps if j.direction == 'down')
    assert down < up  # hysteresis
    assert any(g.impact == 'single_sided' for g in r.impact_regions)
    for g in r.impact_regions:
        assert 850 <= g.start_rpm <= g.end_rpm <= 1150


def test_sweep_json_and_progress():
    m = build_model('dong2021')
    ticks = []

    class Bar:
        n = 0

        def update(self, k):
            self.n += k

    bar = Bar()
    speeds = [3000.0, 2000.0, 4000.0]
    r = sweep(m, speeds, 'both', 40, 10, progress=lambda k: ticks.append(k))
    r2 = sweep(m, speeds, 'up', 40, 10, progress=bar)
    assert sum(ticks) == 6 and bar.n == 3
    d = r.to_dict()
    assert set(d) >= {'points', 'jumps'}
    assert [p['speed_rpm'] for p in d['points']] == [
        2000.0,
        3000.0,
        4000.0,
        4000.0,
        3000.0,
        2000.0,
    ]
    for p in d['points']:
        assert set(p) == {'speed_rpm', 'direction', 'period', 'meshes'}
        assert p['direction'] in ('up', 'down')
        assert p['period'] is None or isinstance(p['period'], int)
        for mesh in ('sun_planet', 'ring_planet'):
            assert set(p['meshes'][mesh]) == {'max', 'min', 'impact'}
            assert p['meshes'][mesh]['impact'] in IMPACT_KINDS
            assert isinstance(p['meshes'][mesh]['max'], float)
    assert [p.speed_rpm for p in r2.points] == [2000.0, 3000.0, 4000.0]
    import json

    json.dumps(d)
    with pytest.raises(ValueError):
        sweep(m, speeds, 'sideways')


def test_planet_selection():
    """With a fault on planet 2 its meshes differ from planet 1's; ``planet`` picks whose
    meshes the points report."""
    gs = load_gearset('dong2021', ['faults=[{member: planet, planet_index: 1, severity: 0.5}]'])
    m = build_model(gs)
    st = steady_state(m, 3000.0, 60, 54, 0)
    assert st.x_max['sun_planet'][1] > st.x_max['sun_planet'][0] + 0.01
    for planet in (0, 1):
        r = sweep(m, [3000.0], 'up', 60, 54, planet=planet, first_transient_factor=1)
        assert r.points[0].meshes['sun_planet']['max'] == pytest.approx(
            st.x_max['sun_planet'][planet], rel=1e-9
        )
        assert r.points[0].period == 27


def _pts(direction, speeds, xmax, xmin, impact=None, period=1):
    impact = impact or ['none'] * len(speeds)
    return [
        SweepPoint(float(s), direction, period, {'m': {'max': a, 'min': b, 'impact': c}})
        for s, a, b, c in zip(speeds, xmax, xmin, impact)
    ]


def test_jump_criterion_synthetic():
    s = np.arange(10.0)
    # a steep but smooth, identical-on-both-branches peak: not a jump
    peak = np.array([1, 1.01, 1.03, 1.1, 1.6, 1.1, 1.03, 1.01, 1, 1])
    pts = _pts('up', s, peak, 2 - peak) + _pts('down', s, peak, 2 - peak)
    assert detect_jumps(pts, ['m']) == []
    # a discontinuity with loss of contact, single branch: a jump at the first new point
    xmax = np.array([1.0, 1.0, 1.01, 1.01, 1.4, 1.41, 1.41, 1.42, 1.42, 1.43])
    imp = ['none'] * 4 + ['single_sided'] * 6
    j = detect_jumps(_pts('up', s, xmax, 2 - xmax, imp), ['m'])
    assert [(x.direction, x.speed_rpm) for x in j] == [('up', 4.0)]
    assert impact_regions(_pts('up', s, xmax, 2 - xmax, imp), ['m'])[0].to_dict() == {
        'mesh': 'm',
        'direction': 'up',
        'impact': 'single_sided',
        'start_rpm': 4.0,
        'end_rpm': 9.0,
    }
    # a hysteresis loop: the branches differ on 3..5; up leaves it at 6, down at 2
    up = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 1.4, 1.3, 1.2])
    dn = np.array([1.0, 1.0, 1.0, 1.8, 1.7, 1.6, 1.5, 1.4, 1.3, 1.2])
    j = detect_jumps(_pts('up', s, up, 2 - up) + _pts('down', s, dn, 2 - dn), ['m'])
    assert sorted((x.direction, x.speed_rpm) for x in j) == [('down', 2.0), ('up', 6.0)]
