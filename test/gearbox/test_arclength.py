"""Pseudo-arclength continuation of periodic orbits (planetary_monitor.gearbox.arclength)
against independent results: a harmonic-balance frequency-response curve of the
Kahraman & Singh (1990) backlash oscillator written here, the brute-force sweep, the
Mathieu instability tongue from scipy-integrated monodromy matrices, and an independent
integration of the period-2 orbits found by branch switching."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

from planetary_monitor.gearbox import floquet
from planetary_monitor.gearbox.arclength import (
    BranchPoint,
    ContinuationSettings,
    _locate,  # the bifurcation locator, driven here on a synthetic branch
    continue_orbits,
)
from planetary_monitor.gearbox.model import BacklashOscillator, build_model
from planetary_monitor.gearbox.sweep import sweep
from planetary_monitor.units import TWO_PI

# Kahraman & Singh (1990) form: x'' + 2 zeta x' + f_b(x) = F_m + F_a cos(Omega t), b = 1
KS = dict(zeta=0.05, backlash=1.0, mean_force=0.1, alternating_force=0.05)


# --------------------------------------------------------------------------- harmonic balance
def _hb_residual(u, zeta, Fm, Fa, H, N=512):
    """Harmonic balance (alternating frequency-time) of the backlash oscillator in
    theta = Omega t: Omega^2 x'' + 2 zeta Omega x' + f_b(x) = F_m + F_a cos(theta);
    u = (c0, a_1..a_H, b_1..b_H, Omega). Returns the 2H + 1 balance residuals."""
    c0, a, b, W = u[0], u[1 : H + 1], u[H + 1 : 2 * H + 1], u[-1]
    th = TWO_PI * np.arange(N) / N
    k = np.arange(1, H + 1)
    C, S = np.cos(np.outer(th, k)), np.sin(np.outer(th, k))
    x = c0 + C @ a + S @ b
    f = x - np.clip(x, -1.0, 1.0)
    f0 = f.mean()
    fa = 2.0 * C.T @ f / N
    fb = 2.0 * S.T @ f / N
    r0 = f0 - Fm
    ra = -(W**2) * k**2 * a + 2 * zeta * W * k * b + fa
    rb = -(W**2) * k**2 * b - 2 * zeta * W * k * a + fb
    ra[0] -= Fa
    return np.r_[r0, ra, rb]


def _hb_jacobian(u, zeta, H, N=512):
    """Exact Jacobian of :func:`_hb_residual`, (2H + 1) x (2H + 2): the dead zone's slope is
    the indicator |x| > 1 on the time grid."""
    a, b, W = u[1 : H + 1], u[H + 1 : 2 * H + 1], u[-1]
    th = TWO_PI * np.arange(N) / N
    k = np.arange(1, H + 1)
    C, S = np.cos(np.outer(th, k)), np.sin(np.outer(th, k))
    B = np.hstack((np.ones((N, 1)), C, S))
    x = B @ u[:-1]
    P = np.vstack((np.ones((1, N)) / N, 2.0 * C.T / N, 2.0 * S.T / N))
    J = np.zeros((2 * H + 1, 2 * H + 2))
    J[:, :-1] = P @ (B * (np.abs(x) > 1.0)[:, None])
    ia, ib = np.arange(1, H + 1), np.arange(H + 1, 2 * H + 1)
    J[ia, ia] += -(W**2) * k**2
    J[ia, ib] += 2 * zeta * W * k
    J[ib, ib] += -(W**2) * k**2
    J[ib, ia] += -2 * zeta * W * k
    J[ia, -1] = -2 * W * k**2 * a + 2 * zeta * k * b
    J[ib, -1] = -2 * W * k**2 * b - 2 * zeta * k * a
    return J


def _hb_extremes(u, H, N=4096):
    th = TWO_PI * np.arange(N) / N
    k = np.arange(1, H + 1)
    x = (
        u[0]
        + np.cos(np.outer(th, k)) @ u[1 : H + 1]
        + np.sin(np.outer(th, k)) @ u[H + 1 : 2 * H + 1]
    )
    return x.max(), x.min()


def harmonic_balance_curve(zeta, Fm, Fa, W0, W1, H=12, ds=0.02, n_max=3000):
    """The whole frequency-response curve (through its folds) by pseudo-arclength on the
    harmonic-balance equations, from the quasi-static linear response at W0 to W1.
    Returns (Omega, X_max, X_min) arrays along the curve."""
    u = np.zeros(2 * H + 2)
    u[0] = 1.0 + Fm
    u[1] = Fa / (1.0 - W0**2)
    u[-1] = W0
    u = fsolve(lambda v: np.r_[_hb_residual(np.r_[v, W0], zeta, Fm, Fa, H)], u[:-1], xtol=1e-12)
    u = np.r_[u, W0]
    t = np.zeros_like(u)
    t[-1] = 1.0
    pts = [u]
    h = ds
    for _ in range(n_max):
        pred = u + h * t

        def eqs(v, pred=pred, t=t):
            return np.r_[_hb_residual(v, zeta, Fm, Fa, H), t @ (v - pred)]

        def jac(v, t=t):
            return np.vstack((_hb_jacobian(v, zeta, H), t[None, :]))

        v = fsolve(eqs, pred, fprime=jac, xtol=1e-12)
        # 1e-6: the sampled dead zone is non-smooth at grazing (a sample crossing the edge)
        if np.max(np.abs(eqs(v))) > 1e-6 or np.linalg.norm(v - pred) > 0.5 * h:
            h *= 0.5
            assert h > 1e-6, 'harmonic balance corrector failed'
            continue
        t_new = (v - u) / np.linalg.norm(v - u)
        u, t = v, t_new
        pts.append(u)
        h = min(2 * h, ds)
        if u[-1] > W1:
            break
    ext = np.array([_hb_extremes(p, H) for p in pts])
    return np.array([p[-1] for p in pts]), ext[:, 0], ext[:, 1]


def _distance_to_polyline(points, line):
    """Distance of each point (n, 2) to the polyline (m, 2)."""
    a, b = line[:-1], line[1:]
    d = b - a
    out = []
    for p in points:
        w = np.clip(np.einsum('ij,ij->i', p - a, d) / np.einsum('ij,ij->i', d, d), 0.0, 1.0)
        out.append(np.min(np.linalg.norm(a + w[:, None] * d - p, axis=1)))
    return np.array(out)


def test_backlash_oscillator_agrees_with_harmonic_balance_through_the_folds():
    """Kahraman & Singh's single-sided-impact frequency response (softening, with two folds
    and an unstable middle branch) by continuation and by an independent harmonic balance:
    every harmonic-balance point lies on the continuation curve within plotting accuracy
    (0.5 % of the axis ranges), in both X_max and X_min."""
    W0, W1 = 0.4, 1.1
    res = continue_orbits(
        BacklashOscillator(**KS), W0, W1, settings=ContinuationSettings(steps_per_period=128)
    )
    assert res.branches[0].end.startswith('reached the range end')
    folds = sorted(b.speed for b in res.bifurcations if b.type == 'saddle_node')
    assert len(folds) == 2  # jump down near 0.450, jump up near 0.748
    s, xmax, xmin, stable = res.curve(0, 'mesh')
    assert not stable.all() and stable.any()
    hw, hmax, hmin = harmonic_balance_curve(0.05, 0.1, 0.05, W0, W1)
    # the harmonic-balance curve folds at the same speeds
    dW = np.diff(hw)
    turns = hw[1:-1][np.sign(dW[1:]) != np.sign(dW[:-1])]
    assert len(turns) == 2
    assert np.max(np.abs(np.sort(turns) - folds)) < 5e-3
    span_w = W1 - W0
    for hx, cx in ((hmax, xmax), (hmin, xmin)):
        span_x = max(cx.max() - cx.min(), 1e-9)
        P = np.c_[hw / span_w, hx / span_x]
        L = np.c_[s / span_w, cx / span_x]
        assert np.max(_distance_to_polyline(P[hw < W1], L)) < 5e-3


@pytest.mark.parametrize(
    'case, start, stop, step',
    [
        ('oscillator', 0.6, 1.0, 0.02),
        ('dong2021_uncoupled', 8600.0, 9800.0, 50.0),
        ('dong2021', 5000.0, 5600.0, 100.0),
    ],
)
def test_every_stable_sweep_point_lies_on_a_stable_branch(case, start, stop, step):
    model = BacklashOscillator(**KS) if case == 'oscillator' else build_model(case)
    res = continue_orbits(model, start, stop)
    speeds = np.round(np.arange(start, stop + 0.5 * step, step), 9)
    sw = sweep(model, speeds, 'both')
    meshes = list(model.mesh_groups)
    checked = 0
    for p in sw.points:
        if p.period != 1:
            continue
        orbits = [o for _, o in res.orbits_at(p.speed_rpm) if o.stable]
        assert orbits, f'no stable orbit at {p.speed_rpm}'
        best = min(
            max(
                abs(res.mesh_summary(o)[m][k] - p.meshes[m][k])
                / max(abs(p.meshes[m]['max'] - p.meshes[m]['min']), 1e-9)
                for m in meshes
                for k in ('max', 'min')
            )
            for o in orbits
        )
        assert best < 0.01, (p.speed_rpm, p.direction, best)
        checked += 1
    assert checked >= len(sw.points) // 2


def test_fold_is_located_to_the_speed_tolerance():
    m = BacklashOscillator(**KS)
    coarse = continue_orbits(m, 0.6, 0.9, settings=ContinuationSettings(speed_tol=1e-4))
    fine = continue_orbits(m, 0.6, 0.9, settings=ContinuationSettings(speed_tol=1e-8))
    f1 = [b for b in coarse.bifurcations if b.type == 'saddle_node']
    f2 = [b for b in fine.bifurcations if b.type == 'saddle_node']
    assert len(f1) == len(f2) == 1
    assert f1[0].detail == 'located'
    assert abs(f1[0].speed - f2[0].speed) <= 1e-4
    assert abs(abs(f1[0].multiplier) - 1.0) < 0.02  # a real multiplier through +1


class _SyntheticBranch:
    """A stand-in for the continuation's problem (``arclength._Problem``) without a map: the
    branch is the curve y = 0.3 sin(2 lambda) in the scaled unknowns z = (y, lambda / sl), its
    corrector puts a point on the curve in the hyperplane t.(z - z_pred) = 0 (as the real one
    does), and the orbit at lambda carries ``multipliers(lambda)``."""

    def __init__(self, multipliers, speed_tol):
        self.s = ContinuationSettings(speed_tol=speed_tol)
        self.sl = 0.05
        self.multipliers = multipliers
        self.corrections = 0

    def point(self, lam):
        z = np.array([0.3 * np.sin(2 * lam), lam / self.sl])
        t = np.array([0.6 * np.cos(2 * lam), 1.0 / self.sl])
        mult = np.asarray(self.multipliers(lam), dtype=complex)
        orbit = SimpleNamespace(speed=lam, multipliers=mult, stable=floquet.is_stable(mult))
        return BranchPoint(z, t / np.linalg.norm(t), orbit, np.zeros(1))

    def correct(self, z_pred, t):
        self.corrections += 1
        lam0 = z_pred[-1] * self.sl
        lam = brentq(lambda lam: t @ (self.point(lam).z - z_pred), lam0 - 0.5, lam0 + 0.5)
        return self.point(lam), 1


def _eig(*blocks):
    return np.concatenate([np.linalg.eigvals(np.atleast_2d(b)) for b in blocks])


@pytest.mark.parametrize(
    ('name', 'lam_a', 'lam_b', 'lam_ns', 'multipliers'),
    [
        # a complex pair at both ends, |mu| = exp(0.5 (lambda - lambda_ns)): the secant on
        # max |mu_complex| - 1
        (
            'pair through |mu| = 1',
            1.0,
            1.5,
            1.2345678,
            lambda lam: _eig(
                np.exp(0.5 * (lam - 1.2345678))
                * np.array([[np.cos(0.9), -np.sin(0.9)], [np.sin(0.9), np.cos(0.9)]]),
                0.6,
            ),
        ),
        # the pair is real (0.6 +- sqrt(kappa), inside) at the first end, complex from
        # kappa < 0 (lambda > 1.1), |mu|^2 = 0.36 - kappa = 1 at lambda = 1.9: the bisection
        # on the torus count
        (
            'real pair turning complex, then through |mu| = 1',
            1.0,
            2.0,
            1.9,
            lambda lam: _eig(np.array([[0.6, 1.0], [-0.8 * (lam - 1.1), 0.6]]), 0.3),
        ),
    ],
)
def test_neimark_sacker_is_located_on_a_synthetic_branch(name, lam_a, lam_b, lam_ns, multipliers):
    """Detection (``floquet.neimark_sacker_between``, as ``arclength._events`` applies it
    between neighbouring points) and location (``arclength._locate``) of a torus point
    whose speed is known, to the speed tolerance. Only the Floquet side of the continuation
    is exercised: no gear model has a known Neimark-Sacker point (docs/continuation.md)."""
    tol = 1e-4
    pr = _SyntheticBranch(multipliers, tol)
    a, b = pr.point(lam_a), pr.point(lam_b)
    assert a.stable and not b.stable
    assert floquet.neimark_sacker_between(a.orbit.multipliers, b.orbit.multipliers)
    assert floquet.flip_test(a.orbit.multipliers) * floquet.flip_test(b.orbit.multipliers) > 0
    loc = _locate(pr, a, b, 'neimark_sacker')
    assert abs(loc.speed - lam_ns) <= tol, name
    assert abs(floquet.max_abs(loc.orbit.multipliers) - 1.0) < 1e-3
    assert pr.corrections < 60


def _mathieu_flip(W, zeta, eps):
    """1 + tr(Phi) + det(Phi) of x'' + 2 zeta x' + (1 + eps cos W t) x = 0 over one period,
    Phi from scipy (DOP853): zero where a multiplier is -1 (the tongue's edges)."""

    def f(t, y):
        x, v, a, b, c, d = y
        k = 1.0 + eps * np.cos(W * t)
        return [v, -2 * zeta * v - k * x, b, -2 * zeta * b - k * a, d, -2 * zeta * d - k * c]

    sol = solve_ivp(
        f, (0.0, TWO_PI / W), [0, 0, 1, 0, 0, 1], method='DOP853', rtol=1e-11, atol=1e-12
    )
    P = np.array([[sol.y[2, -1], sol.y[4, -1]], [sol.y[3, -1], sol.y[5, -1]]])
    return 1.0 + np.trace(P) + np.linalg.det(P)


def test_mathieu_tongue_near_twice_the_natural_frequency():
    """Stiffness harmonic only (no force, no backlash): the trivial orbit loses stability by
    period doubling at the edges of the principal parametric tongue around Omega = 2."""
    zeta, eps = 0.01, 0.2
    m = BacklashOscillator(
        zeta=zeta, backlash=0.0, mean_force=0.0, alternating_force=0.0,
        stiffness_harmonics=((eps, 0.0),),
    )  # fmt: skip
    s = ContinuationSettings(steps_per_period=256, branch_switching=False)
    res = continue_orbits(m, 1.6, 2.4, settings=s)
    pd = sorted(b.speed for b in res.bifurcations if b.type == 'period_doubling')
    assert len(pd) == 2
    lo = brentq(_mathieu_flip, 1.7, 2.0, args=(zeta, eps), xtol=1e-10)
    hi = brentq(_mathieu_flip, 2.0, 2.3, args=(zeta, eps), xtol=1e-10)
    assert abs(pd[0] - lo) < 2e-3 and abs(pd[1] - hi) < 2e-3
    # first-order perturbation theory: 2 -+ sqrt((eps/2)^2 - (4 zeta)^2) ... roughly
    assert lo < 2.0 < hi and 0.15 < hi - lo < 0.25
    for p in res.branches[0].points:
        inside = pd[0] + 1e-3 < p.speed < pd[1] - 1e-3
        outside = p.speed < pd[0] - 1e-3 or p.speed > pd[1] + 1e-3
        if inside:
            assert not p.stable
        elif outside:
            assert p.stable


def test_branch_switching_at_period_doubling_follows_a_true_period_two_orbit():
    """Strong excitation (F_a = F_m): the period-1 orbit flips at Omega ~ 0.337 and 0.352;
    the period-2 branch between them is traced from the first one and rejoins at the other.
    Its orbits are checked by an independent scipy integration of the oscillator."""
    p = dict(KS, alternating_force=0.1)
    m = BacklashOscillator(**p)
    s = ContinuationSettings(max_period_k=2, steps_per_period=256)
    res = continue_orbits(m, 0.3, 0.36, settings=s)
    pds = sorted(b.speed for b in res.bifurcations if b.type == 'period_doubling')
    assert len(pds) >= 2
    two = [b for b in res.branches if b.period_k == 2]
    assert two and len(two[0].points) >= 3
    assert 'rejoined' in two[0].end
    sp = two[0].speeds()
    assert pds[0] - 1e-3 <= sp.min() and sp.max() <= pds[-1] + 1e-3

    def rhs(t, y, W):
        x, v = y
        return [v, p['mean_force'] + p['alternating_force'] * np.cos(W * t) - 2 * p['zeta'] * v
                - (x - np.clip(x, -1.0, 1.0))]  # fmt: skip

    pt = two[0].points[len(two[0].points) // 2]
    W, y0 = pt.speed, pt.orbit.y0
    T = TWO_PI / W
    sol = solve_ivp(rhs, (0, 2 * T), y0, args=(W,), method='DOP853', rtol=1e-11, atol=1e-12,
                    dense_output=True)  # fmt: skip
    back = np.max(np.abs(sol.y[:, -1] - y0))
    half = np.max(np.abs(sol.sol(T) - y0))
    assert back < 3e-2 * half  # returns after two periods, not after one
    assert half > 1e-2


def test_a_family_of_orbits_is_followed_by_its_centred_member():
    """Coupled dong2021, paper convention: the planets float in their radial clearance (a
    family of orbits along neutral directions). The branch keeps the member with the floating
    bearings mid-clearance (it used to drift to a bearing edge near 3015 rpm and stall)."""
    model = build_model('dong2021', convention='paper')
    res = continue_orbits(model, 3000.0, 3300.0)
    assert len(res.branches) == 1 and res.branches[0].end.startswith('reached the range end')
    radial = np.asarray(model.spring_index['planet_radial'])
    b = model.system.clearance[radial]
    for p in res.branches[0].points:
        o = p.orbit
        assert o.neutral.shape[1] == model.n_planets
        mid = 0.5 * (o.x_max[radial] + o.x_min[radial])
        assert np.all(np.abs(mid) < 1e-6 * b)
        assert np.all(o.x_max[radial] <= b) and np.all(o.x_min[radial] >= -b)
