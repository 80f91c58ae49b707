"""Steady-state response at one speed: transient, Poincare section, period and contact
classification, X_max / X_min and a sampled steady-state time history.

Conventions (docs/model.md, "Steady state"):

- X is the *relative* mesh deflection (delta - e) / b_c, the argument of the backlash
  dead zone (the paper's delta_spi of Eqs. 5-6 includes - e, and Fig. 5 plots its extremes).
- Poincare section: the state at every integer excitation phase s (once per mesh period,
  at a fixed excitation phase). With local faults the excitation period is P mesh cycles
  (``model.excitation_period_cycles``); only multiples of P are then candidate periods, so
  the reported period is k = m P mesh cycles (m = 1..8), and ``kept_periods`` is raised to
  at least 2 P.
- Period: the smallest candidate k with max_i |X_{i+k} - X_i| <= ``period_tol`` x the
  peak-to-peak response amplitude, over every mesh of every planet and all kept samples
  (needs at least 2 k kept periods); None ('not periodic': quasi-periodic or chaotic).
- Contact per mesh: 'none' (X_min > b / b_c: never leaves the drive flank),
  'single_sided' (-b < X_min <= b: enters the backlash), 'double_sided' (X_min <= -b:
  back-flank contact). A mesh without backlash (b = 0) is linear: always 'none'.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from planetary_monitor.gearbox.model import spring_state
from planetary_monitor.gearbox.solvers import (
    DEFAULT_METHOD,
    SimState,
    integrate_periods,
    run_batch,
)
from planetary_monitor.units import TWO_PI

__all__ = [
    'SteadyState',
    'steady_state',
    'steady_states',
    'classify_period',
    'classify_impact',
    'PERIOD_TOL',
    'MAX_PERIOD',
    'IMPACT_KINDS',
]

#: relative tolerance of the Poincare period test (fraction of the peak-to-peak amplitude)
PERIOD_TOL = 5e-3
#: largest period tested (in units of the excitation period)
MAX_PERIOD = 8
IMPACT_KINDS = ('none', 'single_sided', 'double_sided')


def classify_period(
    points: np.ndarray,
    amplitude: float,
    base: int = 1,
    max_period: int = MAX_PERIOD,
    tol: float = PERIOD_TOL,
) -> int | None:
    """Smallest period of a Poincare sequence, in excitation periods.

    Returns the smallest k = m ``base`` (m = 1..``max_period``) with

        max_i |p_{i+k} - p_i| <= tol x amplitude

    over every available pair and every feature (docs/model.md, "Steady state"). A
    candidate needs at least 2 k + 1 samples (n_samples - 1 >= 2 k); the search stops at the
    first candidate that does not fit in the sequence.

    Parameters
    ----------
    points : ndarray, shape (n_samples, n_features)
        Poincare points, one row per excitation period (the steady-state code uses X and
        dX/dphi of every mesh of every planet, nondimensional).
    amplitude : float
        Scale of the tolerance, in the units of ``points`` (the largest peak-to-peak X over
        the meshes); floored at 1e-12.
    base : int, optional
        Excitation period P in mesh cycles (P > 1 with local faults); only multiples of it
        are candidates. Default 1.
    max_period : int, optional
        Largest multiple m tested (default ``MAX_PERIOD`` = 8).
    tol : float, optional
        Relative tolerance (default ``PERIOD_TOL`` = 5e-3).

    Returns
    -------
    int or None
        The period k in mesh cycles, or None when no candidate fits ("not periodic":
        quasi-periodic, chaotic, or an unconverged transient).
    """
    pts = np.asarray(points, dtype=float)
    n = pts.shape[0]
    scale = max(float(amplitude), 1e-12)
    for m in range(1, int(max_period) + 1):
        k = m * int(base)
        if n - 1 < 2 * k:
            break
        d = np.max(np.abs(pts[k:] - pts[:-k]))
        if d <= tol * scale:
            return k
    return None


def classify_impact(x_min: float, backlash: float) -> str:
    """Contact class of a mesh (or bearing) from its smallest relative deflection.

    With b the dead-zone half-width: ``'none'`` when X_min >= b (the drive flank stays in
    contact), ``'single_sided'`` when -b < X_min < b (contact is lost, the back flank is not
    reached), ``'double_sided'`` when X_min <= -b (back-flank contact). The comparisons allow
    a margin of 1e-9 b for round-off.

    Parameters
    ----------
    x_min : float
        Smallest relative deflection (delta - e) over the kept window, in the units of
        ``backlash`` (the steady-state code passes X_min = x_min / b_c and b / b_c).
    backlash : float
        Dead-zone half-width b, same units; b <= 0 (no dead zone, a linear spring) always
        gives ``'none'``.

    Returns
    -------
    str
        One of ``IMPACT_KINDS``: ``'none'``, ``'single_sided'``, ``'double_sided'``.
    """
    if backlash <= 0.0:
        return 'none'
    margin = 1e-9 * backlash
    if x_min <= -backlash - margin:
        return 'double_sided'
    if x_min < backlash - margin:
        return 'single_sided'
    return 'none'


@dataclass(eq=False)
class SteadyState:
    """Steady-state response of a model at one speed (:func:`steady_state`).

    X denotes the relative mesh deflection (delta - e) / b_c, nondimensional (b_c =
    ``model.length_scale_m``); N is the number of springs of a mesh group (planets), S the
    number of samples of the kept window.

    Attributes
    ----------
    model : DynamicModel
        The model it was computed with.
    speed : float
        Input speed [rpm] (the excitation frequency Omega itself for ``kind: oscillator``).
    omega : float
        Excitation frequency w_m [rad/s]; :attr:`mesh_hz` = w_m / 2 pi is the frequency of
        the simulated mesh excitation (= the kinematic f_m in the physical convention).
    planet : int
        Index of the planet whose meshes :attr:`impact` and :meth:`to_dict` report (0 =
        planet 1).
    time_s : ndarray, shape (S,)
        Sample times [s] from the start of the kept window.
    phase_cycles : ndarray, shape (S,)
        Excitation phase s at the samples [mesh cycles].
    q, v : ndarray, shape (ndof, S)
        Sampled coordinates [m] and velocities [m/s] (u = r theta for rotations).
    mesh_deflection_m : dict of str to ndarray, shape (N, S)
        Relative mesh deflections delta - e [m] per mesh group.
    x_max, x_min : dict of str to ndarray, shape (N,)
        Extremes of X over the kept window (parabola-refined between steps).
    poincare : dict of str to ndarray, shape (N, kept_periods + 1)
        X at every integer excitation phase of the kept window.
    period : int or None
        Period in mesh cycles (:func:`classify_period`), None if not periodic.
    impact : dict of str to str
        Contact class (:func:`classify_impact`) of the reported planet's meshes.
    impact_all : dict of str to list of str
        Contact class of every planet's mesh, per group.
    final_state : SimState
        State at the end of the run; pass it as ``initial_state`` to continue.
    transient_periods, kept_periods : int
        Mesh periods integrated before and inside the kept window.
    steps_per_period : int
        Integrator steps per excitation period.
    method : str
        Integrator (``'trbdf2'`` or ``'rk4'``).
    amplitude : float
        Largest peak-to-peak X over the meshes (the scale of the period test).
    period_mismatch : dict of int to float
        For every candidate period k that fits in the window, max |p_{i+k} - p_i| /
        amplitude (the number the period test compared with ``period_tol``).
    """

    model: object
    speed: float
    omega: float
    planet: int
    time_s: np.ndarray
    phase_cycles: np.ndarray
    q: np.ndarray
    v: np.ndarray
    mesh_deflection_m: dict
    x_max: dict
    x_min: dict
    poincare: dict
    period: int | None
    impact: dict
    impact_all: dict
    final_state: SimState
    transient_periods: int
    kept_periods: int
    steps_per_period: int
    method: str
    amplitude: float = 0.0
    period_mismatch: dict = field(default_factory=dict)

    @property
    def mesh_hz(self) -> float:
        return self.omega / TWO_PI

    @property
    def samples_per_period(self) -> int:
        return int(round(len(self.time_s) / self.kept_periods)) if self.kept_periods else 0

    @cached_property
    def mesh_force_n(self) -> dict:
        """Dynamic mesh forces [N]: {mesh: (N, S)}."""
        st = spring_state(self.model.system, self.phase_cycles, self.q, self.v, self.omega)
        return {name: st['force'][idx] for name, idx in self.model.mesh_groups.items()}

    @cached_property
    def housing_force_n(self) -> np.ndarray:
        """Net force on the housing, fixed frame [N], shape (2, S) (gear models only)."""
        return self.model.housing_force(
            self.q, self.v, self.phase_cycles, self.speed, frame='fixed'
        )

    def mesh_summary(self, planet: int | None = None) -> dict:
        """X_max, X_min and the contact class of one planet's meshes.

        Parameters
        ----------
        planet : int, optional
            Planet index (0 = planet 1); default the reported :attr:`planet`.

        Returns
        -------
        dict
            ``{mesh: {'max': X_max, 'min': X_min, 'impact': class}}`` per mesh group, X
            nondimensional (in b_c).
        """
        p = self.planet if planet is None else int(planet)
        b_c = self.model.length_scale_m
        out = {}
        for name, idx in self.model.mesh_groups.items():
            out[name] = {
                'max': float(self.x_max[name][p]),
                'min': float(self.x_min[name][p]),
                'impact': classify_impact(
                    float(self.x_min[name][p]), float(self.model.system.clearance[idx[p]]) / b_c
                ),
            }
        return out

    def to_dict(self, direction: str | None = None) -> dict:
        """The JSON form of a sweep point.

        Parameters
        ----------
        direction : str, optional
            Branch (``'up'``/``'down'``) to record; left out when None.

        Returns
        -------
        dict
            ``{'speed_rpm', ['direction',] 'period', 'meshes'}`` with ``meshes`` as
            :meth:`mesh_summary`.
        """
        d = {'speed_rpm': float(self.speed)}
        if direction is not None:
            d['direction'] = direction
        d['period'] = self.period
        d['meshes'] = self.mesh_summary()
        return d


def _prepare(model, transient_periods, kept_periods):
    P = max(1, int(getattr(model, 'excitation_period_cycles', 1)))
    kept = max(int(kept_periods), 2 * P) if P > 1 else int(kept_periods)
    if kept < 1:
        raise ValueError('kept_periods must be >= 1')
    transient = max(0, int(transient_periods))
    return P, transient, kept


def _finish(model, speed, omega, run, transient, kept, P, planet, method, spp, period_tol):
    sysm = model.system
    b_c = model.length_scale_m
    nd = sysm.ndof
    track_names = list(model.mesh_groups)
    sizes = [len(model.mesh_groups[n]) for n in track_names]
    offs = np.cumsum([0] + sizes)
    x_max = {n: run.x_max[offs[i] : offs[i + 1]] / b_c for i, n in enumerate(track_names)}
    x_min = {n: run.x_min[offs[i] : offs[i + 1]] / b_c for i, n in enumerate(track_names)}
    # Poincare points of every tracked mesh (and its rate, scaled to the same units)
    pq = run.poincare[:, :nd].T
    pv = run.poincare[:, nd:].T
    s_p = run.s - kept + np.arange(kept + 1)
    e, edot = sysm.transmission_error(s_p, omega)
    track = np.concatenate([model.mesh_groups[n] for n in track_names])
    X = (sysm.G[track] @ pq - e[track]) / b_c
    Xd = (sysm.G[track] @ pv - edot[track]) / (b_c * omega)
    poincare = {n: X[offs[i] : offs[i + 1]] for i, n in enumerate(track_names)}
    amplitude = float(max(np.max(x_max[n] - x_min[n]) for n in track_names))
    feats = np.vstack((X, Xd)).T
    period = classify_period(feats, amplitude, base=P, tol=period_tol)
    mism = {}
    for m in range(1, MAX_PERIOD + 1):
        k = m * P
        if feats.shape[0] - 1 >= 2 * k:
            mism[k] = float(np.max(np.abs(feats[k:] - feats[:-k])) / max(amplitude, 1e-12))
    impact_all = {}
    for n in track_names:
        idx = model.mesh_groups[n]
        impact_all[n] = [
            classify_impact(float(x_min[n][j]), float(sysm.clearance[idx[j]]) / b_c)
            for j in range(len(idx))
        ]
    impact = {n: impact_all[n][planet] for n in track_names}
    S = run.samples.shape[0]
    if S:
        t_rel = np.arange(S) * (TWO_PI / omega) / spp
        phase = run.s - kept + np.arange(S) / spp
        qs = run.samples[:, :nd].T.copy()
        vs = run.samples[:, nd:].T.copy()
        e_s, _ = sysm.transmission_error(phase, omega)
        xs = sysm.G @ qs - e_s
        defl = {n: xs[model.mesh_groups[n]] for n in track_names}
    else:
        t_rel = np.zeros(0)
        phase = np.zeros(0)
        qs = np.zeros((nd, 0))
        vs = np.zeros((nd, 0))
        defl = {n: np.zeros((len(model.mesh_groups[n]), 0)) for n in track_names}
    wrap = getattr(model, 'phase_wrap_cycles', None) or P
    final = SimState(run.q.copy(), run.v.copy(), float(run.s % wrap), 0.0)
    return SteadyState(
        model=model,
        speed=float(speed),
        omega=float(omega),
        planet=int(planet),
        time_s=t_rel,
        phase_cycles=phase,
        q=qs,
        v=vs,
        mesh_deflection_m=defl,
        x_max=x_max,
        x_min=x_min,
        poincare=poincare,
        period=period,
        impact=impact,
        impact_all=impact_all,
        final_state=final,
        transient_periods=transient,
        kept_periods=kept,
        steps_per_period=run.n_per,
        method=method,
        amplitude=amplitude,
        period_mismatch=mism,
    )


def steady_state(
    model,
    speed: float,
    transient_periods: int = 150,
    kept_periods: int = 50,
    samples_per_period: int = 32,
    initial_state: SimState | None = None,
    planet: int = 0,
    method: str = DEFAULT_METHOD,
    steps_per_period: int | None = None,
    period_tol: float = PERIOD_TOL,
) -> SteadyState:
    """Steady-state response of ``model`` at one constant speed.

    Integrates ``transient_periods`` excitation periods from ``initial_state`` (default: the
    static equilibrium under the mean load, phase 0), then ``kept_periods`` periods that are
    analysed: extremes of X = (delta - e) / b_c of every mesh, the Poincare section at every
    integer excitation phase s, the period (:func:`classify_period` on X and dX/dphi =
    (delta' - e') / (b_c w_m)), the contact class of every mesh (:func:`classify_impact`)
    and a sampled time history. With local faults (excitation period P > 1 mesh cycles)
    ``kept_periods`` is raised to at least 2 P and only multiples of P are candidate periods.
    Equations of motion: docs/model.md ("The model as implemented"); integrator:
    :func:`planetary_monitor.gearbox.solvers.integrate_periods`.

    Parameters
    ----------
    model : DynamicModel
        Any model of :mod:`planetary_monitor.gearbox.model` (``build_model``).
    speed : float
        Input speed [rpm]; for ``kind: oscillator`` the nondimensional excitation frequency
        Omega.
    transient_periods : int, optional
        Excitation periods discarded as transient (default 150).
    kept_periods : int, optional
        Excitation periods analysed (default 50; at least 1).
    samples_per_period : int, optional
        Uniform samples per kept period of the time history (default 32; 0: none). The step
        count per period is rounded up to a multiple of it.
    initial_state : SimState, optional
        Start state (e.g. the ``final_state`` of the previous speed of a sweep).
    planet : int, optional
        Whose meshes :attr:`SteadyState.impact` and :meth:`SteadyState.to_dict` report (0 =
        planet 1).
    method : {'trbdf2', 'rk4'}, optional
        Fixed-step integrator (default TR-BDF2).
    steps_per_period : int, optional
        Steps per excitation period (TR-BDF2 default 64; RK4 default from its stability
        limit).
    period_tol : float, optional
        Relative tolerance of the period test (default ``PERIOD_TOL`` = 5e-3).

    Returns
    -------
    SteadyState
        The analysed response; ``final_state.time_s`` continues the initial state's time.

    Raises
    ------
    ValueError
        If ``kept_periods`` < 1 or ``method`` is unknown.
    """
    P, transient, kept = _prepare(model, transient_periods, kept_periods)
    omega = float(model.excitation_omega(speed))
    if initial_state is None:
        q0, v0 = model.static_state()
        s0 = 0.0
    else:
        q0, v0, s0 = initial_state.q, initial_state.v, float(initial_state.phase_cycles)
    track = np.concatenate([np.asarray(i) for i in model.mesh_groups.values()])
    spp = int(samples_per_period)
    system_for = getattr(model, 'system_for', None)
    run = integrate_periods(
        system_for(speed) if system_for is not None else model.system,
        omega,
        q0,
        v0,
        s0,
        transient + kept,
        kept,
        track=track,
        samples_per_period=spp,
        n_per=steps_per_period,
        method=method,
    )
    st = _finish(model, speed, omega, run, transient, kept, P, planet, method, spp, period_tol)
    if initial_state is not None:
        st.final_state.time_s = initial_state.time_s + (transient + kept) * TWO_PI / omega
    else:
        st.final_state.time_s = (transient + kept) * TWO_PI / omega
    return st


def steady_states(model, speeds, workers: int | None = None, **kwargs) -> list[SteadyState]:
    """Independent steady states at several speeds, in parallel threads.

    Every point starts from the static equilibrium (or the same ``initial_state`` in
    ``kwargs``): no continuation, unlike :func:`planetary_monitor.gearbox.sweep.sweep`.

    Parameters
    ----------
    model : DynamicModel
        The model.
    speeds : iterable of float
        Input speeds [rpm] (Omega for ``kind: oscillator``).
    workers : int, optional
        Threads (default :func:`planetary_monitor.gearbox.solvers.default_workers`).
    **kwargs
        Passed to :func:`steady_state`.

    Returns
    -------
    list of SteadyState
        One per speed, in the order given.
    """
    jobs = [lambda s=s: steady_state(model, s, **kwargs) for s in speeds]
    return run_batch(jobs, workers)
