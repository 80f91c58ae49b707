"""Floquet multipliers of periodic orbits: stability, and how stability is lost.

The multipliers mu_i are the eigenvalues of the monodromy matrix Phi of the Poincare map
over the orbit's period (:mod:`planetary_monitor.gearbox.shooting`; the structural +1 of
neutral directions removed). The orbit is asymptotically stable when max |mu_i| < 1.
Along a branch, stability is lost (or regained) when multipliers cross the unit circle:

- saddle-node (fold, the jumps of a sweep): a real multiplier through +1; the branch turns
  back in speed. Detected from the sign of the speed component of the branch tangent.
- period doubling (flip): a real multiplier through -1; a period-2k orbit branches off.
  Test function det(Phi + I) = prod (mu_i + 1), real, whose sign changes exactly then
  (complex pairs contribute |mu + 1|^2 > 0).
- Neimark-Sacker (torus): a complex pair through |mu| = 1; test: the number of
  non-real multipliers outside the unit circle changes, and so does the number of all
  multipliers outside it (:func:`neimark_sacker_between`: two real multipliers that meet
  off the unit circle and leave it as a complex pair change the first count only).
- grazing: a non-smooth event, not a multiplier crossing: the orbit's extreme deflection
  of a spring with a dead zone touches an edge +-b (contact starts or stops on one flank).
  The multipliers then jump (the map's Jacobian changes discontinuously). Test functions
  x_max - b, x_max + b, x_min - b, x_min + b per spring.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    'IMAG_TOL',
    'is_stable',
    'max_abs',
    'flip_test',
    'torus_count',
    'outside_count',
    'neimark_sacker_between',
    'grazing_tests',
    'critical_multiplier',
]

#: multipliers with |Im mu| <= IMAG_TOL (1 + |mu|) count as real
IMAG_TOL = 1e-7


def max_abs(mult) -> float:
    """Spectral radius of a set of Floquet multipliers, max_i |mu_i|.

    Parameters
    ----------
    mult : array_like of complex
        Floquet multipliers mu_i (dimensionless), e.g. ``PeriodicOrbit.multipliers``.

    Returns
    -------
    float
        max_i |mu_i|; 0 for an empty set (an orbit without non-neutral directions).
    """
    mult = np.asarray(mult)
    return float(np.max(np.abs(mult))) if mult.size else 0.0


def is_stable(mult) -> bool:
    """Asymptotic (linear) stability of a periodic orbit: every |mu_i| < 1.

    Parameters
    ----------
    mult : array_like of complex
        Floquet multipliers, without the structural +1 of neutral directions
        (:func:`planetary_monitor.gearbox.shooting.reduced_multipliers`).

    Returns
    -------
    bool
        True when ``max_abs(mult) < 1``. A multiplier exactly on the unit circle counts as
        unstable.
    """
    return max_abs(mult) < 1.0


def flip_test(mult) -> float:
    """Period-doubling test function det(Phi + I) = prod_i (mu_i + 1).

    Complex-conjugate pairs contribute |mu + 1|^2 > 0, so the value is real for a real
    Phi and changes sign exactly when a real multiplier crosses -1 (a flip bifurcation).
    The product is formed as sign x exp(sum log |mu_i + 1|) so that it neither over- nor
    underflows for many DOF.

    Parameters
    ----------
    mult : array_like of complex
        Floquet multipliers mu_i.

    Returns
    -------
    float
        Real part of prod_i (mu_i + 1) (dimensionless); 1 for an empty set.
    """
    mult = np.asarray(mult, dtype=complex)
    # scale each factor to keep the product in range
    f = mult + 1.0
    sign = np.prod(f / np.maximum(np.abs(f), 1e-300))
    return float(np.real(sign) * np.exp(np.sum(np.log(np.maximum(np.abs(f), 1e-300)))))


def torus_count(mult) -> int:
    """Number of non-real Floquet multipliers outside the unit circle.

    A multiplier counts as non-real when |Im mu| > ``IMAG_TOL`` (1 + |mu|). The count is
    even (conjugate pairs); a change of it along a branch marks a Neimark-Sacker (torus)
    bifurcation.

    Parameters
    ----------
    mult : array_like of complex
        Floquet multipliers mu_i.

    Returns
    -------
    int
        Number of mu_i with |mu_i| > 1 and a non-negligible imaginary part.
    """
    mult = np.asarray(mult, dtype=complex)
    cplx = np.abs(mult.imag) > IMAG_TOL * (1.0 + np.abs(mult))
    return int(np.sum(cplx & (np.abs(mult) > 1.0)))


def outside_count(mult) -> int:
    """Number of Floquet multipliers outside the unit circle, real or not.

    Parameters
    ----------
    mult : array_like of complex
        The multipliers mu_i of one orbit (real ones included).

    Returns
    -------
    int
        Number of mu_i with |mu_i| > 1 (the orbit's unstable dimension).
    """
    return int(np.sum(np.abs(np.asarray(mult, dtype=complex)) > 1.0))


def neimark_sacker_between(mult_a, mult_b) -> bool:
    """Whether a complex pair crossed the unit circle between two orbits of a branch.

    With n_c the number of non-real multipliers outside the unit circle
    (:func:`torus_count`) and n the number of all multipliers outside it
    (:func:`outside_count`): a Neimark-Sacker crossing changes n_c and n by 2; two real
    multipliers that meet off the circle and leave the real axis as a complex pair (or the
    reverse) change n_c but not n, and a real multiplier through +1 or -1 (fold, flip)
    changes n but not n_c. So the test is: n_c and n both differ between the orbits.
    Between orbits far apart several events may combine (e.g. a collision outside the
    circle and a flip); the continuation's steps are short enough that one event per step
    is the rule.

    Parameters
    ----------
    mult_a, mult_b : array_like of complex
        The Floquet multipliers of two neighbouring orbits (same number of them).

    Returns
    -------
    bool
        True when both counts differ.
    """
    pair_moved = torus_count(mult_a) != torus_count(mult_b)
    return pair_moved and outside_count(mult_a) != outside_count(mult_b)


def grazing_tests(x_max, x_min, clearance) -> np.ndarray:
    """Grazing test functions of every spring with a dead zone.

    For spring j with dead-zone half-width b_j the four functions x_max - b, x_max + b,
    x_min - b, x_min + b; a sign change of one of them between neighbouring orbits of a
    branch is a grazing: the orbit's extreme deflection touches an edge +-b, i.e. contact
    on that flank starts or stops.

    Parameters
    ----------
    x_max, x_min : array_like of float, shape (n_springs,)
        Largest and smallest relative deflection x = g.q - e of each spring over the orbit
        [m] (or nondimensional for ``kind: oscillator``).
    clearance : array_like of float, shape (n_springs,)
        Dead-zone half-widths b_j, in the units of x (``SpringSystem.clearance``).

    Returns
    -------
    ndarray, shape (n_springs, 4)
        Columns x_max - b, x_max + b, x_min - b, x_min + b, in the units of x; NaN rows for
        springs without a dead zone (b <= 0).
    """
    b = np.asarray(clearance, dtype=float)
    xm = np.asarray(x_max, dtype=float)
    xn = np.asarray(x_min, dtype=float)
    out = np.stack((xm - b, xm + b, xn - b, xn + b), axis=1)
    out[b <= 0.0] = np.nan
    return out


def critical_multiplier(mult, kind: str) -> complex:
    """The multiplier that takes part in a bifurcation of type ``kind``.

    Parameters
    ----------
    mult : array_like of complex
        Floquet multipliers mu_i.
    kind : {'saddle_node', 'period_doubling', 'neimark_sacker'}
        Bifurcation type: the multiplier closest to +1 (saddle-node), to -1 (period
        doubling), or the non-real multiplier closest to the unit circle (Neimark-Sacker;
        any multiplier when none is non-real).

    Returns
    -------
    complex
        That multiplier; NaN for an empty set.

    Raises
    ------
    ValueError
        If ``kind`` is none of the three.
    """
    mult = np.asarray(mult, dtype=complex)
    if mult.size == 0:
        return complex('nan')
    if kind == 'saddle_node':
        d = np.abs(mult - 1.0)
    elif kind == 'period_doubling':
        d = np.abs(mult + 1.0)
    elif kind == 'neimark_sacker':
        cplx = np.abs(mult.imag) > IMAG_TOL * (1.0 + np.abs(mult))
        d = np.where(cplx, np.abs(np.abs(mult) - 1.0), np.inf)
        if not np.isfinite(d).any():
            d = np.abs(np.abs(mult) - 1.0)
    else:
        raise ValueError(kind)
    return complex(mult[int(np.argmin(d))])
