"""Pseudo-arclength continuation of periodic orbits in speed, with bifurcation location and
branch switching at period doubling.

Unknowns z = (y0 / sigma_y, lambda / sigma_lambda): the orbit's state at the Poincare
section (:mod:`planetary_monitor.gearbox.shooting`) and the speed lambda (rpm for gear sets,
the excitation frequency Omega for an oscillator), scaled (sigma_y: b_c for coordinates and
b_c omega_ref for velocities; sigma_lambda = |B - A| / 20) so that one unit of arclength
is comparable in both. From a point z_i with unit tangent t_i, the predictor is
z_i + ds t_i and the corrector solves by Newton (Keller 1977)

    phi(y, lambda) - y = 0,        W' (y - y_i) = 0,        t_i . (z - z_i) - ds = 0,

with the monodromy matrix as d phi / d y, a central difference for d phi / d lambda, and W
the neutral directions of the orbit family, if any (:func:`shooting.neutral_basis`).
The tangent t_{i+1} is the null vector of [Phi - I, d phi / d lambda] oriented along t_i.

Step control: the step grows (x 1.5, up to ``ds_max``) after a corrector that converged
in <= 3 iterations, shrinks (x 0.5) after a failure and is retried down to ``ds_min``
(below that the branch ends with the reason recorded); a step is also rejected and halved
when the tangent turns by more than ~25 degrees, a reported mesh extreme moves by more
than ``max_dx`` (units of b_c), or the corrected point lies farther than ds / 2 from the
predictor (the corrector may have jumped to another part of the curve).

Between consecutive points the test functions of :mod:`planetary_monitor.gearbox.floquet`
and the speed component of the tangent are compared; a sign change is located by
safeguarded secant/bisection along the arclength from the earlier point to within
``speed_tol`` in speed (for a fold by the extremum of the cubic Hermite interpolant of
lambda(s), whose error is checked against the corrected point). At a period doubling of
a period-k branch (k < ``max_period_k``), the period-2k branch is started from the
bifurcation point along the critical eigenvector (orthogonalised against the period-k
tangent, so that the corrector cannot fall back onto the old branch) and continued the
same way; it ends where it rejoins the period-k branch, leaves the range or fails.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from planetary_monitor.errors import CorrectorError, ShootingError
from planetary_monitor.gearbox import floquet
from planetary_monitor.gearbox.model import BacklashOscillator
from planetary_monitor.gearbox.shooting import (
    PeriodicOrbit,
    make_orbit,
    neutral_basis,
    orbit_period_cycles,
    poincare_map,
    shoot,
    state_scales,
    system_at,
)
from planetary_monitor.gearbox.solvers import DEFAULT_STEPS
from planetary_monitor.gearbox.steady_state import classify_impact

__all__ = [
    'ContinuationSettings',
    'BranchPoint',
    'Branch',
    'Bifurcation',
    'ContinuationResult',
    'continue_orbits',
    'speed_unit',
    'BIFURCATION_TYPES',
]

BIFURCATION_TYPES = ('saddle_node', 'period_doubling', 'neimark_sacker', 'grazing')


def speed_unit(model) -> str:
    """The unit of a model's continuation parameter lambda.

    Parameters
    ----------
    model : DynamicModel
        The model; a ``speed_unit`` attribute wins when it has one.

    Returns
    -------
    str
        ``'Omega'`` for oscillators (``kind: oscillator``, :class:`BacklashOscillator`),
        whose speed is the nondimensional excitation frequency itself; else ``'rpm'``.
    """
    unit = getattr(model, 'speed_unit', None)
    if unit:
        return str(unit)
    gs = getattr(model, 'gearset', None)
    if gs is not None and getattr(gs, 'kind', 'planetary') == 'oscillator':
        return 'Omega'
    return 'Omega' if isinstance(model, BacklashOscillator) else 'rpm'


@dataclass
class ContinuationSettings:
    """Settings of :func:`continue_orbits`; arclength s is measured in the scaled unknowns
    z = (y / sigma_y, lambda / sigma_lambda) (module docstring).

    Attributes
    ----------
    period_k : int
        Period of the traced orbits, in excitation periods P.
    steps_per_period : int
        TR-BDF2 steps per excitation period of the map (64, the sweep's).
    ds_initial : float
        First arclength step of a branch.
    ds_min : float
        Smallest step; a branch whose corrector fails below it ends.
    ds_max : float
        Largest step.
    max_points : int
        Points per branch before it is ended.
    newton_tol : float
        Absolute tolerance of the scaled residual (b_c, b_c omega_ref units).
    max_newton : int
        Corrector iterations per point.
    speed_tol : float or None
        Tolerance of the located bifurcation speeds (default 0.1 rpm, 1e-4 in Omega).
    max_dx : float
        Largest change of a reported mesh extreme X between neighbouring points [b_c];
        a larger step is halved.
    transient_periods : int
        Excitation periods from the static equilibrium before the first orbit is shot.
    branch_switching : bool
        Start the period-2k branch at a period doubling.
    max_period_k : int
        Largest period followed by branch switching.
    max_branches : int
        Branches traced at most.
    fd_rel : float
        Step of the central difference d phi / d lambda, as a fraction of sigma_lambda.
    events : bool
        Locate dead-zone crossings inside the steps of the map
        (:func:`planetary_monitor.gearbox.shooting.poincare_map`).
    newton_rtol : float
        Relative part of the tolerance, times max |z| (round-off of large coordinates).
    """

    period_k: int = 1
    steps_per_period: int = DEFAULT_STEPS
    ds_initial: float = 0.02
    ds_min: float = 1e-5
    ds_max: float = 0.25
    max_points: int = 2000
    newton_tol: float = 1e-9
    max_newton: int = 15
    speed_tol: float | None = None  # default 0.1 rpm / 1e-4 Omega
    max_dx: float = 0.25
    transient_periods: int = 450
    branch_switching: bool = True
    max_period_k: int = 8
    max_branches: int = 12
    fd_rel: float = 1e-3
    events: bool = True
    newton_rtol: float = 1e-11

    def to_dict(self) -> dict:
        """The settings as a dict (they go into the JSON)."""
        return dict(self.__dict__)


@dataclass
class BranchPoint:
    """One converged orbit on a branch.

    Attributes
    ----------
    z : ndarray, shape (2 ndof + 1,)
        Scaled unknowns (y0 / sigma_y, lambda / sigma_lambda).
    t : ndarray, shape (2 ndof + 1,)
        Unit tangent of the branch at the point, in the scaled unknowns.
    orbit : PeriodicOrbit
        The orbit (state, monodromy matrix, multipliers, extremes).
    dphi_dlambda : ndarray, shape (2 ndof,)
        d phi / d lambda at the orbit (per rpm, or per unit of Omega).
    """

    z: np.ndarray
    t: np.ndarray
    orbit: PeriodicOrbit
    dphi_dlambda: np.ndarray

    @property
    def speed(self) -> float:
        return self.orbit.speed

    @property
    def stable(self) -> bool:
        return self.orbit.stable


@dataclass
class Branch:
    """A branch of periodic orbits traced by continuation.

    Attributes
    ----------
    period_k : int
        Period of its orbits in excitation periods P.
    points : list of BranchPoint
        Its points in arclength order.
    end : str
        Why the trace stopped (range end reached, joined another branch, corrector failure,
        ...).
    parent : int or None
        Index of the branch it was switched from at a period doubling (None for a primary
        branch).
    """

    period_k: int
    points: list = field(default_factory=list)
    end: str = ''
    parent: int | None = None

    def speeds(self) -> np.ndarray:
        """Speeds of the points in arclength order (rpm, or Omega).

        Returns
        -------
        ndarray
            One speed per point; not monotonic across a fold.
        """
        return np.array([p.speed for p in self.points])


@dataclass
class Bifurcation:
    """A bifurcation located on a branch.

    Attributes
    ----------
    type : str
        One of ``BIFURCATION_TYPES``: ``'saddle_node'``, ``'period_doubling'``,
        ``'neimark_sacker'``, ``'grazing'``.
    speed : float
        Located speed (rpm, or Omega), to within ``speed_tol``.
    mesh : str or None
        The spring group that grazes, or the mesh group with the largest deflection in the
        critical eigenvector (the tangent for a fold).
    branch : int
        Index of the branch it was found on.
    multiplier : complex, optional
        The critical Floquet multiplier (NaN for grazing).
    detail : str, optional
        Free-text detail (which edge grazes, how it was located).
    meshes : dict, optional
        ``{mesh: {'max', 'min', 'impact'}}`` of the orbit at the bifurcation.
    """

    type: str
    speed: float
    mesh: str | None
    branch: int
    multiplier: complex = complex('nan')
    detail: str = ''
    #: {mesh: {'max', 'min', 'impact'}} of the orbit at the bifurcation (for plots)
    meshes: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON form: ``{'type', 'speed', 'mesh'}``."""
        return {'type': self.type, 'speed': float(self.speed), 'mesh': self.mesh}


@dataclass
class ContinuationResult:
    """Branches of periodic orbits and the bifurcations found on them.

    Attributes
    ----------
    model : DynamicModel
        The model.
    branches : list of Branch
        Every branch traced, the primary one first.
    bifurcations : list of Bifurcation
        In the order found.
    settings : dict
        The settings, the range, the speed unit and run figures (elapsed time, map
        evaluations).
    elapsed_s : float
        Wall time of the continuation [s].
    planet : int
        Whose meshes the summaries report (0 = planet 1).
    counters : dict
        ``map_evaluations`` and ``points``.
    _problems : dict
        Internal: the per-period correctors, used by :meth:`orbits_at`.
    """

    model: object
    branches: list
    bifurcations: list
    settings: dict
    elapsed_s: float = 0.0
    planet: int = 0
    counters: dict = field(default_factory=dict)
    _problems: dict = field(default_factory=dict, repr=False)

    def mesh_summary(self, orbit: PeriodicOrbit, planet: int | None = None) -> dict:
        """X_max, X_min and the contact class of the reported planet's meshes on one orbit.

        Parameters
        ----------
        orbit : PeriodicOrbit
            The orbit.
        planet : int, optional
            Planet index (0 = planet 1); default the result's ``planet``.

        Returns
        -------
        dict
            ``{mesh: {'max': X_max, 'min': X_min, 'impact': class}}``, X = x / b_c.
        """
        p = self.planet if planet is None else int(planet)
        b_c = float(self.model.length_scale_m)
        out = {}
        for name, idx in self.model.mesh_groups.items():
            j = int(np.asarray(idx)[min(p, len(idx) - 1)])
            xmax = float(orbit.x_max[j]) / b_c
            xmin = float(orbit.x_min[j]) / b_c
            out[name] = {
                'max': xmax,
                'min': xmin,
                'impact': classify_impact(xmin, float(self.model.system.clearance[j]) / b_c),
            }
        return out

    def point_dict(self, pt: BranchPoint) -> dict:
        """JSON form of one branch point.

        Parameters
        ----------
        pt : BranchPoint
            The point.

        Returns
        -------
        dict
            ``{'speed', 'stable', 'floquet_max_abs', 'meshes'}`` (meshes as
            :meth:`mesh_summary`).
        """
        o = pt.orbit
        return {
            'speed': float(o.speed),
            'stable': bool(o.stable),
            'floquet_max_abs': float(o.floquet_max_abs),
            'meshes': self.mesh_summary(o),
        }

    def to_dict(self) -> dict:
        """The CLI JSON: branches (period, points, end), bifurcations, settings."""
        return {
            'branches': [
                {
                    'period': int(b.period_k),
                    'points': [self.point_dict(p) for p in b.points],
                    'end': b.end,
                }
                for b in self.branches
            ],
            'bifurcations': [b.to_dict() for b in self.bifurcations],
            'settings': dict(self.settings),
        }

    def header(self) -> list:
        """Columns of :meth:`rows` (the CSV of the command)."""
        cols = ['branch', 'period', 'speed', 'stable', 'floquet_max_abs']
        for m in self.model.mesh_groups:
            cols += [f'{m}_max', f'{m}_min', f'{m}_impact']
        return cols

    def rows(self):
        """One row per point of every branch, in :meth:`header` order."""
        for bi, b in enumerate(self.branches):
            for p in b.points:
                d = self.point_dict(p)
                row = [bi, b.period_k, d['speed'], int(d['stable']), d['floquet_max_abs']]
                for m in self.model.mesh_groups:
                    row += [d['meshes'][m]['max'], d['meshes'][m]['min'], d['meshes'][m]['impact']]
                yield row

    def curve(self, branch: int, mesh: str):
        """X_max, X_min and stability of one mesh along one branch, in arclength order.

        Parameters
        ----------
        branch : int
            Branch index.
        mesh : str
            Mesh group.

        Returns
        -------
        speeds : ndarray
            Speeds (rpm, or Omega).
        x_max, x_min : ndarray
            Extremes of X = x / b_c of the reported planet's mesh.
        stable : ndarray of bool
            Orbit stability (max |mu| < 1).
        """
        pts = self.branches[branch].points
        ms = [self.mesh_summary(p.orbit)[mesh] for p in pts]
        return (
            np.array([p.speed for p in pts]),
            np.array([m['max'] for m in ms]),
            np.array([m['min'] for m in ms]),
            np.array([p.stable for p in pts]),
        )

    def orbits_at(self, speed: float) -> list:
        """Every orbit of every branch at exactly one speed.

        For each pair of neighbouring points of a branch that brackets ``speed``, a Newton
        correction at that fixed speed from the linearly interpolated point; a pair whose
        correction fails is skipped.

        Parameters
        ----------
        speed : float
            The speed (rpm, or Omega).

        Returns
        -------
        list of tuple
            ``(branch index, PeriodicOrbit)`` per orbit found (several on a fold's S-curve).
        """
        out = []
        for bi, br in enumerate(self.branches):
            pr = self._problems.get(br.period_k)
            if pr is None:
                continue
            pts = br.points
            for i in range(len(pts) - 1):
                a, b = pts[i], pts[i + 1]
                if (a.speed - speed) * (b.speed - speed) > 0 or a.speed == b.speed:
                    continue
                w = (speed - a.speed) / (b.speed - a.speed)
                z = a.z + w * (b.z - a.z)
                z[-1] = speed / pr.sl
                try:
                    pt, _ = pr.correct(z, a.t, fixed_speed=True)
                except CorrectorError:
                    continue
                out.append((bi, pt.orbit))
        return out

    def values_at(self, speeds, mesh: str, stable_only: bool = True) -> list:
        """X_max and X_min of every branch segment that crosses each speed.

        Linearly interpolated between the neighbouring points of a branch that bracket the
        speed (no new orbit is computed; :meth:`orbits_at` does that).

        Parameters
        ----------
        speeds : array_like of float
            Speeds (rpm, or Omega).
        mesh : str
            Mesh group.
        stable_only : bool, optional
            Only segments whose two end points are stable (default True).

        Returns
        -------
        list of list of tuple
            Per speed, the ``(X_max, X_min)`` of every crossing segment.
        """
        out = []
        for sp in np.asarray(speeds, dtype=float):
            vals = []
            for bi in range(len(self.branches)):
                s, xm, xn, st = self.curve(bi, mesh)
                for i in range(len(s) - 1):
                    a, b = s[i], s[i + 1]
                    if (a - sp) * (b - sp) > 0 or a == b:
                        if a == sp == b:
                            vals.append((xm[i], xn[i]))
                        continue
                    if stable_only and not (st[i] and st[i + 1]):
                        continue
                    w = (sp - a) / (b - a)
                    vals.append((xm[i] + w * (xm[i + 1] - xm[i]), xn[i] + w * (xn[i + 1] - xn[i])))
            out.append(vals)
        return out


# --------------------------------------------------------------------------- the solver
class _Problem:
    """Map evaluations, scaled unknowns and the Newton corrector for one period."""

    def __init__(self, model, settings: ContinuationSettings, lo, hi, period_k):
        self.model = model
        self.sysm = model.system
        self.s = settings
        self.k = int(period_k)
        self.P = orbit_period_cycles(model, period_k)
        self.lo, self.hi = float(lo), float(hi)
        mid = 0.5 * (self.lo + self.hi)
        self.omega_ref = float(model.excitation_omega(mid))
        self.sy = state_scales(model, self.omega_ref)
        self.sl = max(abs(self.hi - self.lo) / 20.0, 1e-12)
        self.n = self.sy.size
        self.map_runs = 0

    def z_of(self, y, lam):
        return np.concatenate((y / self.sy, [lam / self.sl]))

    def split(self, z):
        return z[:-1] * self.sy, float(z[-1] * self.sl)

    def run(self, y, lam, jacobian=True):
        self.map_runs += 1
        om = float(self.model.excitation_omega(lam))
        return poincare_map(
            system_at(self.model, lam), om, y, 0.0, self.P, self.s.steps_per_period,
            jacobian=jacobian, events=self.s.events,
        )  # fmt: skip

    def dphi_dlam(self, y, lam, base_y):
        """d phi / d lambda by a central difference with step fd_rel x sigma_lambda (the
        map's round-off, ~1e-11 b_c, must stay far below the step's effect: slow modes with
        multipliers near +1, such as a softly anchored drive train, amplify it)."""
        dl = self.s.fd_rel * self.sl
        r2 = self.run(y, lam + dl, jacobian=False)
        r1 = self.run(y, lam - dl, jacobian=False)
        return (r2.y - r1.y) / (2.0 * dl)

    def jac_rows(self, run, dphi, W):
        """Rows of the scaled Jacobian of (phi - y; W'(y)): (n + r) x (n + 1)."""
        n = self.n
        A = (run.Phi - np.eye(n)) * self.sy[None, :] / self.sy[:, None]
        b = dphi * self.sl / self.sy
        top = np.hstack((A, b[:, None]))
        if W.shape[1]:
            # W' y = 0 in the scaled unknowns: W' diag(sigma_y) z_y = 0, rows normalised
            Ws = W * self.sy[:, None]
            Ws = Ws / np.linalg.norm(Ws, axis=0)[None, :]
            top = np.vstack((top, np.hstack((Ws.T, np.zeros((W.shape[1], 1))))))
        return top

    def tangent(self, run, dphi, W, t_prev):
        rows = self.jac_rows(run, dphi, W)
        M = np.vstack((rows, t_prev[None, :]))
        rhs = np.zeros(M.shape[0])
        rhs[-1] = 1.0
        t = np.linalg.lstsq(M, rhs, rcond=None)[0]
        t /= np.linalg.norm(t)
        if t @ t_prev < 0:
            t = -t
        return t

    def correct(self, z_pred, t, fixed_speed=False):
        """Newton from z_pred on phi(y, lam) - y = 0, W'(y - y_pred) = 0 and either
        t.(z - z_pred) = 0 or (fixed_speed) lam = lam_pred, with a backtracking line
        search on the residual (near a grazing the map's Jacobian is discontinuous and
        undamped Newton can cycle between the two sides). Returns (point, iterations)."""
        s = self.s
        e_lam = np.zeros(self.n + 1)
        e_lam[-1] = 1.0
        last = e_lam if fixed_speed else t

        def constraint(z):
            return float(last @ (z - z_pred))

        def evaluate(z, jacobian):
            y, lam = self.split(z)
            if not (np.all(np.isfinite(y)) and math.isfinite(lam)):
                raise CorrectorError('non-finite iterate')
            run = self.run(y, lam, jacobian=jacobian)
            r = (run.y - y) / self.sy
            if not np.all(np.isfinite(r)):
                raise CorrectorError('non-finite map')
            merit = max(float(np.max(np.abs(r))), abs(constraint(z)))
            return run, r, merit

        z = z_pred.copy()
        run, r, merit = evaluate(z, True)
        for it in range(s.max_newton + 1):
            y, lam = self.split(z)
            res = float(np.max(np.abs(r)))
            W = neutral_basis(self.sysm, run.x_max, run.x_min)
            dphi = self.dphi_dlam(y, lam, run.y)
            tol = s.newton_tol + s.newton_rtol * float(np.max(np.abs(z[:-1])))
            if res <= tol and abs(constraint(z)) <= 1e-9:
                om = float(self.model.excitation_omega(lam))
                orbit = make_orbit(self.model, lam, om, self.k, y, run, it, res)
                t_ref = e_lam if t is None else t
                z = self.z_of(orbit.y0, lam)  # the family's centred member (neutral dirs)
                return BranchPoint(z, self.tangent(run, dphi, W, t_ref), orbit, dphi), it
            if it == s.max_newton:
                break
            rows = self.jac_rows(run, dphi, W)
            M = np.vstack((rows, last[None, :]))
            rhs = np.concatenate((-r, np.zeros(rows.shape[0] - self.n), [-constraint(z)]))
            dz = np.linalg.lstsq(M, rhs, rcond=None)[0]
            step = 1.0
            zt = z + dz
            run_t, r_t, m_t = evaluate(zt, True)
            while m_t >= merit and step > 1.0 / 64:
                step *= 0.5
                zt = z + step * dz
                _, _, m_t = evaluate(zt, False)
            if step < 1.0:
                run_t, r_t, m_t = evaluate(zt, True)
            z, run, r, merit = zt, run_t, r_t, m_t
        raise CorrectorError(f'corrector did not converge (scaled residual {res:.2e})')


def _group_of(model, spring: int) -> str:
    for name, idx in model.mesh_groups.items():
        if spring in set(np.asarray(idx).tolist()):
            return name
    groups = getattr(model, 'spring_index', None) or {}
    for name, idx in groups.items():
        if spring in set(np.atleast_1d(np.asarray(idx)).tolist()):
            return name
    return model.system.names[spring]


def _dominant_mesh(model, w_q) -> str | None:
    """Mesh group with the largest share of the deflection of mode shape w_q."""
    if w_q is None:
        return None
    G = model.system.G
    best, name = -1.0, None
    for gname, idx in model.mesh_groups.items():
        val = float(np.max(np.abs(G[np.asarray(idx)] @ w_q)))
        if val > best:
            best, name = val, gname
    return name


def _eigvec(Phi, target):
    w, V = np.linalg.eig(Phi)
    i = int(np.argmin(np.abs(w - target)))
    return w[i], V[:, i]


def _dlam_ds(pt, t_base):
    return float(pt.t[-1] / max(pt.t @ t_base, 1e-12))


def continue_orbits(
    model,
    start: float,
    stop: float,
    period_k: int = 1,
    settings: ContinuationSettings | None = None,
    planet: int = 0,
    progress: Callable | None = None,
    y0=None,
) -> ContinuationResult:
    """Trace the periodic orbits of a model over a speed range by pseudo-arclength
    continuation.

    Predictor z_i + ds t_i, corrector Newton on phi(y, lambda) - y = 0, W'(y - y_i) = 0,
    t_i . (z - z_i) - ds = 0 (module docstring; docs/continuation.md), with folds, period
    doublings, Neimark-Sacker points and grazings located between neighbouring points and,
    at a period doubling, the period-2k branch traced as well. If the branch from ``start``
    folds back out of the range, a second orbit is shot at ``stop`` and traced downwards
    until it joins the first.

    Parameters
    ----------
    model : DynamicModel
        The model (any kind).
    start, stop : float
        The range (rpm, or Omega for an oscillator; :func:`speed_unit`); stop > start.
    period_k : int, optional
        Period of the primary branch in excitation periods P (default 1).
    settings : ContinuationSettings, optional
        Step control, tolerances, branch switching (defaults as documented there); its
        ``period_k`` and a missing ``speed_tol`` are filled in.
    planet : int, optional
        Whose meshes the summaries report (0 = planet 1).
    progress : callable, optional
        Called with 1 per converged point.
    y0 : array_like, shape (2 ndof,), optional
        Start of the first orbit's Newton iteration at ``start`` (default the state after
        ``settings.transient_periods`` periods from the static equilibrium).

    Returns
    -------
    ContinuationResult
        The branches and bifurcations.

    Raises
    ------
    ValueError
        If ``stop`` is not above ``start``.
    ShootingError
        If the first orbit at ``start`` cannot be found (later failures end a branch, with
        the reason in ``Branch.end``).
    """
    s = settings or ContinuationSettings(period_k=period_k)
    s.period_k = int(period_k)
    if not stop > start:
        raise ValueError(f'stop ({stop}) must be above start ({start})')
    unit = speed_unit(model)
    if s.speed_tol is None:
        s.speed_tol = 0.1 if unit == 'rpm' else 1e-4
    tick = progress or (lambda n: None)
    t0 = time.perf_counter()
    first = shoot(
        model,
        start,
        y0=y0,
        period_k=s.period_k,
        n_per=s.steps_per_period,
        tol=s.newton_tol,
        transient_periods=0 if y0 is not None else s.transient_periods,
        events=s.events,
    )
    result = ContinuationResult(
        model,
        [],
        [],
        {**s.to_dict(), 'from': float(start), 'to': float(stop), 'speed_unit': unit},
        planet=int(planet),
    )
    problems: dict[int, _Problem] = {}

    def problem(k):
        if k not in problems:
            problems[k] = _Problem(model, s, start, stop, k)
        return problems[k]

    pr = problem(s.period_k)
    zf = pr.z_of(first.y0, start)
    p0, _ = pr.correct(zf, None, fixed_speed=True)
    pending = [(s.period_k, p0, None, None)]
    from_stop = False
    while True:
        while pending:
            k, pstart, parent, join = pending.pop(0)
            if parent is not None and _known_orbit(problem(k), pstart, result):
                continue  # a branch already traced (from its other end, or its shifted copy)
            if len(result.branches) >= s.max_branches:
                result.settings['branches_capped'] = True
                break
            bi = len(result.branches)
            br = Branch(k, [pstart], parent=parent)
            result.branches.append(br)
            tick(1)
            _trace(problem(k), br, bi, result, pending, tick, join)
        if from_stop or _reaches(result, s.period_k, stop, s.speed_tol):
            break
        # the period-k branch from `start` did not reach `stop` (it folded back out of the
        # range, or failed): trace the one through `stop` downwards, until it joins
        from_stop = True
        try:
            last = shoot(
                model,
                stop,
                period_k=s.period_k,
                n_per=s.steps_per_period,
                tol=s.newton_tol,
                transient_periods=s.transient_periods,
                events=s.events,
            )
            e = np.zeros(pr.n + 1)
            e[-1] = -1.0
            pb, _ = pr.correct(pr.z_of(last.y0, stop), e, fixed_speed=True)
        except (ShootingError, CorrectorError) as exc:
            result.settings['start_from_stop'] = f'failed: {exc}'
            break
        result.settings['start_from_stop'] = 'traced'
        joins = [
            np.array([_signature(pr, p) for p in b.points])
            for b in result.branches
            if b.period_k == s.period_k
        ]
        pending.append((s.period_k, pb, None, joins))
    result._problems = problems
    result.elapsed_s = time.perf_counter() - t0
    result.counters = {
        'map_evaluations': int(sum(p.map_runs for p in problems.values())),
        'points': int(sum(len(b.points) for b in result.branches)),
    }
    result.settings['elapsed_s'] = result.elapsed_s
    result.settings['map_evaluations'] = result.counters['map_evaluations']
    return result


def _known_orbit(pr: _Problem, pt: BranchPoint, result) -> bool:
    """Whether the period-k orbit at ``pt`` (or the same orbit started k/2 periods
    later, its other Poincare point) lies on a period-k branch already traced."""
    lines = [np.array([p.z for p in b.points]) for b in result.branches if b.period_k == pr.k]
    if not lines:
        return False
    pc = pt.orbit.poincare
    shifted = pr.z_of(pc[(pc.shape[0] - 1) // 2], pt.speed)
    return _near_polyline(pt.z, lines, 0.05) or _near_polyline(shifted, lines, 0.05)


def _reaches(result, k, speed, tol) -> bool:
    return any(
        abs(p.speed - speed) <= tol for b in result.branches if b.period_k == k for p in b.points
    )


def _signature(pr: _Problem, pt: BranchPoint) -> np.ndarray:
    """What identifies an orbit for joining branches: the scaled speed and the meshes'
    extremes in b_c (not the state, nor a floating planet's bearing deflection, which differ
    between members of a family along neutral directions)."""
    b = float(pr.model.length_scale_m)
    idx = np.concatenate([np.asarray(i) for i in pr.model.mesh_groups.values()])
    return np.concatenate(([pt.z[-1]], pt.orbit.x_max[idx] / b, pt.orbit.x_min[idx] / b))


def _near_polyline(z, lines, tol) -> bool:
    for P in lines or ():
        if len(P) == 1:
            if np.linalg.norm(z - P[0]) < tol:
                return True
            continue
        a, b = P[:-1], P[1:]
        d = b - a
        w = np.clip(
            np.einsum('ij,ij->i', z - a, d) / np.maximum(np.einsum('ij,ij->i', d, d), 1e-300), 0, 1
        )
        if np.min(np.linalg.norm(a + w[:, None] * d - z, axis=1)) < tol:
            return True
    return False


def _trace(
    pr: _Problem, br: Branch, bi: int, result: ContinuationResult, pending, tick, join=None
):
    """Walk branch ``br`` from its last point; ``join``: polylines (arrays of z) of other
    branches; the walk stops when it reaches one of them (it is the same branch)."""
    s = pr.s
    ds = s.ds_initial
    pt = br.points[-1]
    while True:
        if len(br.points) >= s.max_points:
            br.end = f'max_points ({s.max_points}) reached'
            return
        try:
            new, its = pr.correct(pt.z + ds * pt.t, pt.t)
        except CorrectorError as exc:
            ds *= 0.5
            if ds < s.ds_min:
                br.end = f'corrector failed near speed {pt.speed:.6g}: {exc}'
                return
            continue
        # step acceptance: turning angle, change of the reported extremes, and how far the
        # corrector went from the predictor (a large move may be a jump to another part of
        # the curve: an S-curve skipped, folds missed)
        cosang = float(new.t @ pt.t)
        dx = _max_dx(result, pt, new)
        moved = _off_family(pr, new, new.z - (pt.z + ds * pt.t))
        if (cosang < 0.9 or dx > s.max_dx or moved > 0.5 * ds or its > 10) and ds > 4 * s.ds_min:
            ds *= 0.5
            continue
        lam = new.speed
        out_of_range = lam > pr.hi or lam < pr.lo
        if out_of_range:
            # land exactly on the range end
            edge = pr.hi if lam > pr.hi else pr.lo
            try:
                zp = pt.z + (new.z - pt.z) * (edge - pt.speed) / (lam - pt.speed)
                zp[-1] = edge / pr.sl
                new, _ = pr.correct(zp, pt.t, fixed_speed=True)
            except CorrectorError:
                br.end = f'left the range at speed {lam:.6g}'
                return
        _events(pr, br, bi, pt, new, result, pending)
        if br.period_k > s.period_k and _collapsed(pr, new):
            br.points.append(new)
            tick(1)
            br.end = f'rejoined the period-{br.period_k // 2} branch at {new.speed:.6g}'
            return
        br.points.append(new)
        tick(1)
        if join is not None and _near_polyline(_signature(pr, new), join, 0.02):
            br.end = f'joined an earlier branch at {new.speed:.6g}'
            return
        if out_of_range:
            br.end = f'reached the range end at {new.speed:.6g}'
            return
        pt = new
        if its <= 3 and cosang > 0.97 and dx < 0.5 * s.max_dx:
            ds = min(ds * 1.5, s.ds_max)
        elif its >= 6:
            ds = max(ds * 0.7, s.ds_min)


def _off_family(pr: _Problem, pt: BranchPoint, dz) -> float:
    """|dz| without its part along the orbit's neutral directions (the family's centred
    member is chosen after convergence, which moves z along them)."""
    W = pt.orbit.neutral
    if W.shape[1] == 0:
        return float(np.linalg.norm(dz))
    Ws = np.vstack((W / pr.sy[:, None], np.zeros((1, W.shape[1]))))
    Q, _ = np.linalg.qr(Ws)
    return float(np.linalg.norm(dz - Q @ (Q.T @ dz)))


def _max_dx(result, a: BranchPoint, b: BranchPoint) -> float:
    ma = result.mesh_summary(a.orbit)
    mb = result.mesh_summary(b.orbit)
    return max(max(abs(ma[m]['max'] - mb[m]['max']), abs(ma[m]['min'] - mb[m]['min'])) for m in ma)


def _collapsed(pr: _Problem, pt: BranchPoint) -> bool:
    """A period-2k orbit that has become period-k (it rejoined its parent branch)."""
    pc = pt.orbit.poincare
    half = (pc.shape[0] - 1) // 2
    gap = np.max(np.abs((pc[half] - pc[0]) / pr.sy))
    return bool(gap < 1e-5)


# --------------------------------------------------------------------------- events
def _events(pr, br, bi, a: BranchPoint, b: BranchPoint, result, pending):
    """Compare the test functions at a and b; locate and record what changed."""
    model = pr.model
    s = pr.s
    found = []
    # fold: speed component of the tangent
    if a.t[-1] * b.t[-1] < 0:
        found.append('saddle_node')
    ma, mb = a.orbit.multipliers, b.orbit.multipliers
    fa, fb = floquet.flip_test(ma), floquet.flip_test(mb)
    if fa * fb < 0:
        found.append('period_doubling')
    if floquet.neimark_sacker_between(ma, mb):
        found.append('neimark_sacker')
    for kind in found:
        try:
            loc = _locate(pr, a, b, kind)
        except CorrectorError as exc:
            loc = None
            detail = f'not located: {exc}'
        else:
            detail = 'located'
        if loc is None:
            lam = 0.5 * (a.speed + b.speed)
            orbit = b.orbit
            w_q = None
        else:
            lam = loc.speed
            orbit = loc.orbit
            w_q = None
        if kind == 'saddle_node':
            w_q = (loc.t if loc is not None else b.t)[: pr.n // 2] * pr.sy[: pr.n // 2]
            mu = floquet.critical_multiplier(orbit.multipliers, kind)
        else:
            mu = floquet.critical_multiplier(orbit.multipliers, kind)
            _, vec = _eigvec(orbit.monodromy, mu)
            w_q = np.real(vec[: pr.n // 2])
        bif = Bifurcation(
            kind, lam, _dominant_mesh(model, w_q), bi, mu, detail, result.mesh_summary(orbit)
        )
        result.bifurcations.append(bif)
        if (
            kind == 'period_doubling'
            and loc is not None
            and s.branch_switching
            and 2 * br.period_k <= s.max_period_k
        ):
            _switch(pr, loc, br, bi, result, pending, bif)
    # grazing: extremes of every dead-zone spring against its edges
    ga = floquet.grazing_tests(a.orbit.x_max, a.orbit.x_min, pr.sysm.clearance)
    gb = floquet.grazing_tests(b.orbit.x_max, b.orbit.x_min, pr.sysm.clearance)
    hit = np.argwhere(ga * gb < 0)
    seen = set()
    for j, c in hit:
        group = _group_of(model, int(j))
        if (group, int(c)) in seen:
            continue
        seen.add((group, int(c)))
        try:
            loc = _locate(pr, a, b, 'grazing', spring=(int(j), int(c)))
            lam = loc.speed
            detail = 'located'
            vals = result.mesh_summary(loc.orbit)
        except CorrectorError as exc:
            w = ga[j, c] / (ga[j, c] - gb[j, c])
            lam = a.speed + w * (b.speed - a.speed)
            detail = f'interpolated: {exc}'
            vals = result.mesh_summary(b.orbit)
        edge = ('x_max', 'x_max', 'x_min', 'x_min')[c] + (' = +b', ' = -b', ' = +b', ' = -b')[c]
        result.bifurcations.append(
            Bifurcation('grazing', lam, group, bi, complex('nan'), f'{edge}; {detail}', vals)
        )


def _test_value(pr, pt: BranchPoint, kind, spring=None, t_base=None) -> float:
    if kind == 'saddle_node':
        return _dlam_ds(pt, t_base)
    if kind == 'period_doubling':
        return floquet.flip_test(pt.orbit.multipliers)
    if kind == 'neimark_sacker':
        m = np.asarray(pt.orbit.multipliers, dtype=complex)
        cplx = np.abs(m.imag) > floquet.IMAG_TOL * (1.0 + np.abs(m))
        if not cplx.any():
            return float('nan')
        return float(np.max(np.abs(m[cplx])) - 1.0)
    j, c = spring
    return float(floquet.grazing_tests(pt.orbit.x_max, pt.orbit.x_min, pr.sysm.clearance)[j, c])


def _locate(pr: _Problem, a: BranchPoint, b: BranchPoint, kind, spring=None) -> BranchPoint:
    """The point between a and b (arclength from a along a's tangent) where the test
    function of ``kind`` vanishes, to within ``speed_tol`` in speed."""
    tol = pr.s.speed_tol
    t = a.t
    sa, sb = 0.0, float(t @ (b.z - a.z))
    sb0 = sb
    pa, pb = a, b
    fa = _test_value(pr, a, kind, spring, t)
    fb = _test_value(pr, b, kind, spring, t)
    if kind == 'neimark_sacker' and not (np.isfinite(fa) and np.isfinite(fb)):
        # the pair is real at one end: bisect on the torus count instead
        fa = 1.0 if floquet.torus_count(a.orbit.multipliers) else -1.0
        fb = 1.0 if floquet.torus_count(b.orbit.multipliers) else -1.0
        kind = 'torus_count'
    best = pa if abs(fa) < abs(fb) else pb
    side = 0
    for _ in range(60):
        if kind == 'saddle_node':
            # extremum of the cubic Hermite of lambda(s) through both ends
            sm, lam_star = _hermite_extremum(sa, pa.z[-1], fa, sb, pb.z[-1], fb)
            lam_star = None if lam_star is None else lam_star * pr.sl
            if sm is None:
                sm = 0.5 * (sa + sb)
        else:
            if abs(pa.speed - pb.speed) <= tol:
                return best
            # Illinois-safeguarded secant
            sm = sb - fb * (sb - sa) / (fb - fa) if fb != fa else 0.5 * (sa + sb)
            if not (sa < sm < sb) or kind == 'torus_count':
                sm = 0.5 * (sa + sb)
        # predictor on the secant through a and b (the same hyperplane t.(z - a) = sm); at
        # a non-smooth point (grazing) the corrector may fail right there: step aside
        # towards the middle of the bracket and retry
        for attempt in range(4):
            try:
                pm, _ = pr.correct(a.z + (sm / sb0) * (b.z - a.z), t)
                break
            except CorrectorError:
                if attempt == 3:
                    raise
                sm = 0.5 * (sm + 0.5 * (sa + sb))
        if kind == 'torus_count':
            fm = 1.0 if floquet.torus_count(pm.orbit.multipliers) else -1.0
        else:
            fm = _test_value(pr, pm, kind, spring, t)
        if kind == 'saddle_node':
            if lam_star is not None and abs(lam_star - pm.speed) <= 0.5 * tol:
                return pm
            if abs(sb - sa) * pr.sl < 1e-3 * tol:
                return pm
        if not np.isfinite(fm):
            raise CorrectorError('test function undefined inside the bracket')
        if fm * fa > 0:
            sa, pa, fa = sm, pm, fm
            if side == -1 and kind != 'saddle_node':
                fb *= 0.5
            side = -1
        else:
            sb, pb, fb = sm, pm, fm
            if side == 1 and kind != 'saddle_node':
                fa *= 0.5
            side = 1
        best = pm
    raise CorrectorError('no convergence in 60 bracketing steps')


def _hermite_extremum(s0, l0, d0, s1, l1, d1):
    """Extremum in (s0, s1) of the cubic Hermite interpolant with values l0, l1 and slopes
    d0, d1 (opposite signs): (s*, lambda*), or (None, None)."""
    h = s1 - s0
    if h <= 0:
        return None, None
    # p(u) = l0 h00 + h d0 h10 + l1 h01 + h d1 h11, u in [0, 1]; p'(u)/h as a quadratic
    a = 3.0 * (2.0 * (l0 - l1) / h + d0 + d1)
    bq = 2.0 * (3.0 * (l1 - l0) / h - 2.0 * d0 - d1)
    c = d0
    roots = []
    if abs(a) < 1e-14 * (abs(bq) + abs(c) + 1e-300):
        if bq != 0:
            roots = [-c / bq]
    else:
        disc = bq * bq - 4 * a * c
        if disc >= 0:
            sq = math.sqrt(disc)
            roots = [(-bq - sq) / (2 * a), (-bq + sq) / (2 * a)]
    roots = [u for u in roots if 0.0 < u < 1.0]
    if not roots:
        return None, None
    u = roots[0]
    h00 = (1 + 2 * u) * (1 - u) ** 2
    h10 = u * (1 - u) ** 2
    h01 = u * u * (3 - 2 * u)
    h11 = u * u * (u - 1)
    return s0 + u * h, l0 * h00 + h * d0 * h10 + l1 * h01 + h * d1 * h11


# --------------------------------------------------------------------------- branch switching
def _switch(pr: _Problem, loc: BranchPoint, br: Branch, bi: int, result, pending, bif):
    """Start the period-2k branch at the period-doubling point ``loc``."""
    model = pr.model
    k2 = 2 * br.period_k
    pr2 = _Problem(model, pr.s, pr.lo, pr.hi, k2)
    orbit = loc.orbit
    mu, vec = _eigvec(orbit.monodromy, -1.0)
    w = np.real(vec) / pr.sy
    w = np.concatenate((w, [0.0]))
    t_old = loc.t
    w = w - (w @ t_old) * t_old
    nrm = np.linalg.norm(w)
    if nrm < 1e-12:
        bif.detail += '; no branch switching (degenerate eigenvector)'
        return
    t_new = w / nrm
    last = None
    for ds in (0.05, 0.02, 0.1, 0.01):
        try:
            p2, _ = pr2.correct(loc.z + ds * t_new, t_new)
        except CorrectorError as exc:
            last = str(exc)
            continue
        if _collapsed(pr2, p2):
            last = 'the corrector returned to the period-k orbit'
            continue
        # orient the tangent away from the bifurcation point
        if p2.t @ (p2.z - loc.z) < 0:
            p2.t = -p2.t
        pending.append((k2, p2, bi, None))
        bif.detail += f'; period-{k2} branch started'
        return
    bif.detail += f'; branch switching failed: {last}'
