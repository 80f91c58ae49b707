"""Floquet classification (planetary_monitor.gearbox.floquet) on constructed monodromy
matrices: a complex pair crossing the unit circle (Neimark-Sacker) is told apart from two
real multipliers that meet off the circle and leave it as a complex pair, and from real
multipliers crossing +1 or -1.

The matrices are built with known eigenvalues (a rotation-scaling block r R(theta) beside
real multipliers) and hidden by a fixed similarity transform, so the multipliers come out of
the same eigenvalue computation the shooting uses (``shooting.reduced_multipliers``).
"""

from __future__ import annotations

import numpy as np
import pytest

from planetary_monitor.gearbox import floquet
from planetary_monitor.gearbox.shooting import reduced_multipliers

THETA = 0.9  # rad, the pair's angle: far from the strong resonances 0, pi/2, 2 pi/3, pi
LAMBDA_NS = 1.33  # where |mu| = r(lambda) = 1
RNG = np.random.default_rng(20261215)
S = np.eye(5) + 0.3 * RNG.standard_normal((5, 5))  # a fixed, well-conditioned similarity


def _hidden(block: np.ndarray) -> np.ndarray:
    """S B S^-1: a full matrix with the eigenvalues of B."""
    return S @ block @ np.linalg.inv(S)


def _pair(r: float, theta: float = THETA) -> np.ndarray:
    """2 x 2 real block with the eigenvalues r exp(+-i theta)."""
    c, s = np.cos(theta), np.sin(theta)
    return r * np.array([[c, -s], [s, c]])


def _monodromy_ns(lam: float) -> np.ndarray:
    """A torus family: the pair's modulus r = exp(0.5 (lambda - LAMBDA_NS)) crosses 1 at
    LAMBDA_NS; three real stable multipliers 0.6, -0.3, 0.05 stay put."""
    B = np.zeros((5, 5))
    B[:2, :2] = _pair(np.exp(0.5 * (lam - LAMBDA_NS)))
    B[2:, 2:] = np.diag([0.6, -0.3, 0.05])
    return _hidden(B)


def _multipliers(Phi: np.ndarray) -> np.ndarray:
    return reduced_multipliers(Phi, np.zeros((Phi.shape[0], 0)))


def test_a_complex_pair_through_the_unit_circle_is_a_neimark_sacker_point():
    lams = np.linspace(1.0, 1.6, 13)  # 0.05 apart, LAMBDA_NS between 1.3 and 1.35
    mults = [_multipliers(_monodromy_ns(lam)) for lam in lams]
    stable = [floquet.is_stable(m) for m in mults]
    assert stable == [lam < LAMBDA_NS for lam in lams]
    assert [floquet.torus_count(m) for m in mults] == [0 if lam < LAMBDA_NS else 2 for lam in lams]
    assert [floquet.max_abs(m) for m in mults] == pytest.approx(
        [max(np.exp(0.5 * (lam - LAMBDA_NS)), 0.6) for lam in lams], rel=1e-9
    )
    # exactly one Neimark-Sacker interval, the one that brackets LAMBDA_NS, in both directions
    hits = [
        i for i in range(len(lams) - 1) if floquet.neimark_sacker_between(mults[i], mults[i + 1])
    ]
    assert [(lams[i], lams[i + 1]) for i in hits] == [pytest.approx((1.3, 1.35))]
    i = hits[0]
    assert floquet.neimark_sacker_between(mults[i + 1], mults[i])  # the pair coming back in
    # not mistaken for a flip or a fold: no real multiplier near -1 or +1 moves across
    flips = np.sign([floquet.flip_test(m) for m in mults])
    assert (flips == flips[0]).all()
    folds = np.sign([np.real(np.prod(m - 1.0)) for m in mults])  # det(Phi - I)
    assert (folds == folds[0]).all()
    # the critical multiplier is the pair member, at angle THETA, |mu| at its lambda
    mu = floquet.critical_multiplier(mults[i + 1], 'neimark_sacker')
    assert abs(abs(np.angle(mu)) - THETA) < 1e-9
    assert abs(mu) == pytest.approx(np.exp(0.5 * (lams[i + 1] - LAMBDA_NS)), rel=1e-9)


def test_real_multipliers_meeting_off_the_circle_are_not_a_neimark_sacker_point():
    """[[a, 1], [kappa, a]] has the multipliers a +- sqrt(kappa): real for kappa > 0, the
    complex pair a +- i sqrt(-kappa) for kappa < 0. With a = 1.5 the pair meets and leaves
    the real axis outside the unit circle (|mu| >= 1.5 throughout): the count of non-real
    multipliers outside changes, nothing crosses the circle."""

    def monodromy(kappa, a):
        B = np.zeros((5, 5))
        B[:2, :2] = [[a, 1.0], [kappa, a]]
        B[2:, 2:] = np.diag([0.6, -0.3, 0.05])
        return _hidden(B)

    outside = [_multipliers(monodromy(k, 1.5)) for k in (0.04, -0.04)]
    assert [floquet.torus_count(m) for m in outside] == [0, 2]  # what the count alone sees
    assert [floquet.outside_count(m) for m in outside] == [2, 2]
    assert not floquet.neimark_sacker_between(*outside)
    assert not floquet.neimark_sacker_between(*outside[::-1])
    assert not any(floquet.is_stable(m) for m in outside)
    # the same collision inside the circle (a = 0.5) changes neither count
    inside = [_multipliers(monodromy(k, 0.5)) for k in (0.04, -0.04)]
    assert [floquet.torus_count(m) for m in inside] == [0, 0]
    assert not floquet.neimark_sacker_between(*inside)
    assert all(floquet.is_stable(m) for m in inside)


def test_real_crossings_are_not_a_neimark_sacker_point():
    """A real multiplier through +1 (fold) or -1 (flip), beside a complex pair outside the
    circle that stays outside: the unstable count changes, the torus count does not."""

    def monodromy(real):
        B = np.zeros((5, 5))
        B[:2, :2] = _pair(1.2)
        B[2:, 2:] = np.diag([real, 0.3, 0.05])
        return _hidden(B)

    for before, after in ((0.95, 1.05), (-0.95, -1.05)):
        a, b = _multipliers(monodromy(before)), _multipliers(monodromy(after))
        assert floquet.outside_count(b) == floquet.outside_count(a) + 1
        assert floquet.torus_count(a) == floquet.torus_count(b) == 2
        assert not floquet.neimark_sacker_between(a, b)
    a, b = _multipliers(monodromy(-0.95)), _multipliers(monodromy(-1.05))
    assert floquet.flip_test(a) * floquet.flip_test(b) < 0  # the flip is seen by its own test
