"""Speed sweeps with continuation: up and down branches, jumps, impact regions.

Each branch starts from the static equilibrium (or ``initial_state``) at its first speed;
every further point starts from the previous point's final state (continuation), so
coexisting solutions show up as up/down hysteresis. The up and down branches run in two
threads (the kernels release the GIL). Works with any model following
:class:`planetary_monitor.gearbox.model.DynamicModel` (the gear model, the single-DOF backlash
oscillator used in the tests).

Jump criterion (docs/model.md, "Sweeps"): along one branch, the change
D_i = max(|dX_max|, |dX_min|) between neighbouring speeds i, i+1 of one mesh is a jump when

1. D_i > ``jump_ratio`` (5) x the local trend, the median of D over the up to 3
   neighbouring transitions on each side, and D_i > ``min_jump`` (0.02) x the peak-to-peak
   amplitude range scale of that mesh over the sweep (max over points of X_max - X_min);
   and the contact class changes across the transition (none -> single_sided, ...); or
2. the transition ends a bistable range: at speed i both branches are periodic and differ
   (max(|dX_max|, |dX_min|) between the branches, the hysteresis gap, exceeds
   ``min_jump`` x the scale), at speed i+1 they do not, and D_i >= half the gap at i.
   This catches the jumps at the two folds of a hysteresis loop even when the flank is
   steep at the sweep's resolution; it needs direction='both'.

The jump's ``speed_rpm`` is the first speed on the new branch (i+1 in sweep order).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from planetary_monitor.gearbox.solvers import DEFAULT_METHOD, SimState, run_batch
from planetary_monitor.gearbox.steady_state import PERIOD_TOL, steady_state

__all__ = [
    'SweepPoint',
    'Jump',
    'ImpactRegion',
    'SweepResult',
    'sweep',
    'detect_jumps',
    'impact_regions',
]


@dataclass
class SweepPoint:
    """One speed of one branch of a sweep.

    X is the relative mesh deflection (delta - e) / b_c (nondimensional).

    Attributes
    ----------
    speed_rpm : float
        Input speed [rpm] (Omega for ``kind: oscillator``).
    direction : str
        Branch, ``'up'`` (ascending speeds) or ``'down'``.
    period : int or None
        Period of the response in mesh cycles, None if not periodic.
    meshes : dict
        ``{mesh: {'max': X_max, 'min': X_min, 'impact': contact class}}`` of the reported
        planet (``SteadyState.mesh_summary``).
    amplitude : float, optional
        Largest peak-to-peak X over every mesh of every planet.
    impact_all : dict, optional
        ``{mesh: [contact class per planet]}``.
    """

    speed_rpm: float
    direction: str
    period: int | None
    meshes: dict  # {mesh: {'max', 'min', 'impact'}} of the reported planet
    amplitude: float = 0.0
    impact_all: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON form: ``{'speed_rpm', 'direction', 'period', 'meshes'}``."""
        return {
            'speed_rpm': float(self.speed_rpm),
            'direction': self.direction,
            'period': self.period,
            'meshes': {k: dict(v) for k, v in self.meshes.items()},
        }


@dataclass
class Jump:
    """A jump of a mesh's response along one branch (criterion: module docstring).

    Attributes
    ----------
    mesh : str
        Mesh group (``'sun_planet'``, ``'ring_planet'``, ``'mesh'``).
    direction : str
        Branch on which it was found, ``'up'`` or ``'down'``.
    speed_rpm : float
        First speed on the new branch (the later of the two neighbours in sweep order)
        [rpm].
    size : float, optional
        D_i = max(|dX_max|, |dX_min|) across the transition, in b_c.
    from_impact, to_impact : str, optional
        Contact class before and after the jump.
    """

    mesh: str
    direction: str
    speed_rpm: float
    size: float = 0.0  # D_i in b_c
    from_impact: str = ''
    to_impact: str = ''

    def to_dict(self) -> dict:
        """JSON form: ``{'mesh', 'direction', 'speed_rpm'}``."""
        return {'mesh': self.mesh, 'direction': self.direction, 'speed_rpm': float(self.speed_rpm)}


@dataclass
class ImpactRegion:
    """A maximal run of speeds of one branch on which a mesh loses contact.

    Attributes
    ----------
    mesh : str
        Mesh group.
    direction : str
        Branch, ``'up'`` or ``'down'``.
    impact : str
        The worst contact class in the run, ``'single_sided'`` or ``'double_sided'``.
    start_rpm, end_rpm : float
        First and last speed of the run [rpm] (the sweep's grid points, not interpolated).
    """

    mesh: str
    direction: str
    impact: str  # 'single_sided' or 'double_sided' (the worst in the range)
    start_rpm: float
    end_rpm: float

    def to_dict(self) -> dict:
        """JSON form: ``{'mesh', 'direction', 'impact', 'start_rpm', 'end_rpm'}``."""
        return {
            'mesh': self.mesh,
            'direction': self.direction,
            'impact': self.impact,
            'start_rpm': float(self.start_rpm),
            'end_rpm': float(self.end_rpm),
        }


@dataclass
class SweepResult:
    """Result of :func:`sweep`.

    Attributes
    ----------
    points : list of SweepPoint
        Every point of every branch, in computation order (up branch first).
    jumps : list of Jump
        Jumps found by :func:`detect_jumps`.
    impact_regions : list of ImpactRegion
        Contact-loss ranges found by :func:`impact_regions`.
    settings : dict, optional
        The sweep's settings (direction, periods, planet, method, jump criterion).
    final_states : dict, optional
        ``{direction: SimState}`` at the last speed of each branch (to continue from).
    """

    points: list
    jumps: list
    impact_regions: list
    settings: dict = field(default_factory=dict)
    final_states: dict = field(default_factory=dict)

    def branch(self, direction: str) -> list:
        """Points of one branch in ascending speed order.

        Parameters
        ----------
        direction : {'up', 'down'}
            The branch.

        Returns
        -------
        list of SweepPoint
            Empty when the sweep did not run that branch.
        """
        pts = [p for p in self.points if p.direction == direction]
        return sorted(pts, key=lambda p: p.speed_rpm)

    def curve(self, mesh: str, direction: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The frequency-response curve of one mesh on one branch.

        Parameters
        ----------
        mesh : str
            Mesh group.
        direction : {'up', 'down'}
            The branch.

        Returns
        -------
        speeds : ndarray
            Speeds in ascending order [rpm].
        x_max, x_min : ndarray
            X_max and X_min of the reported planet's mesh at those speeds (in b_c).
        """
        pts = self.branch(direction)
        return (
            np.array([p.speed_rpm for p in pts]),
            np.array([p.meshes[mesh]['max'] for p in pts]),
            np.array([p.meshes[mesh]['min'] for p in pts]),
        )

    def to_dict(self) -> dict:
        """The CLI JSON of a sweep: ``{'points', 'jumps', 'impact_regions', 'settings'}``."""
        return {
            'points': [p.to_dict() for p in self.points],
            'jumps': [j.to_dict() for j in self.jumps],
            'impact_regions': [r.to_dict() for r in self.impact_regions],
            'settings': dict(self.settings),
        }


def _progress_fn(progress):
    if progress is None:
        return lambda n: None
    if hasattr(progress, 'update'):
        return progress.update
    return progress


def continuation(
    model,
    speeds_rpm: Sequence[float],
    direction: str,
    transient_periods: int,
    kept_periods: int,
    point: Callable,
    *,
    planet: int = 0,
    progress: Callable | None = None,
    initial_state: SimState | None = None,
    first_transient_factor: float = 3.0,
    workers: int | None = None,
    **steady_kwargs,
) -> dict:
    """Steady states along each branch with continuation in speed: the branch 'up' (ascending
    speeds), 'down' (descending) or both, in parallel threads. Each point starts from the
    previous point's final state; the first point of a branch starts from ``initial_state``
    (default: the static equilibrium, with ``first_transient_factor`` x the transient).

    ``point(speed_rpm, direction, steady) -> item`` makes each branch's items; ``progress``
    is called with 1 (or has ``update(1)``) per point. ``steady_kwargs`` go to
    :func:`planetary_monitor.gearbox.steady_state.steady_state`. Returns ``{direction: (items,
    final state)}`` in the order up, down.
    """
    speeds = np.unique(np.asarray(speeds_rpm, dtype=float))
    if direction not in ('up', 'down', 'both'):
        raise ValueError("direction must be 'up', 'down' or 'both'")
    dirs = ['up', 'down'] if direction == 'both' else [direction]
    lock = threading.Lock()
    tick = _progress_fn(progress)

    def branch(d):
        seq = speeds if d == 'up' else speeds[::-1]
        state = initial_state
        items = []
        for i, sp in enumerate(seq):
            tr = (
                transient_periods
                if (i > 0 or state is not None)
                else int(round(first_transient_factor * transient_periods))
            )
            st = steady_state(
                model,
                float(sp),
                tr,
                kept_periods,
                samples_per_period=0,
                initial_state=state,
                planet=planet,
                **steady_kwargs,
            )
            state = st.final_state
            items.append(point(float(sp), d, st))
            with lock:
                tick(1)
        return items, state

    return dict(zip(dirs, run_batch([lambda d=d: branch(d) for d in dirs], workers)))


def sweep(
    model,
    speeds_rpm: Sequence[float],
    direction: str = 'both',
    transient_periods: int = 150,
    kept_periods: int = 50,
    planet: int = 0,
    progress: Callable | None = None,
    initial_state: SimState | None = None,
    method: str = DEFAULT_METHOD,
    steps_per_period: int | None = None,
    period_tol: float = PERIOD_TOL,
    workers: int | None = None,
    jump_ratio: float = 5.0,
    min_jump: float = 0.02,
    first_transient_factor: float = 3.0,
) -> SweepResult:
    """Speed sweep with continuation: steady states along an up and/or a down branch.

    Each branch starts from the static equilibrium (or ``initial_state``) at its first
    speed with ``first_transient_factor`` x ``transient_periods``; every further point
    starts from the previous point's final state, so coexisting responses show up as
    up/down hysteresis. Jumps and contact-loss ranges are then detected per mesh (module
    docstring; docs/model.md, "Sweeps").

    Parameters
    ----------
    model : DynamicModel
        The model (:func:`planetary_monitor.gearbox.model.build_model`).
    speeds_rpm : sequence of float
        Speeds [rpm] (Omega for ``kind: oscillator``); sorted and de-duplicated.
    direction : {'both', 'up', 'down'}, optional
        Branches to run (default both, in two threads).
    transient_periods : int, optional
        Excitation periods discarded at each point (default 150).
    kept_periods : int, optional
        Excitation periods analysed at each point (default 50).
    planet : int, optional
        Whose meshes the points report (0 = planet 1).
    progress : callable or object with ``update``, optional
        Called as ``progress(1)`` after every point (serialised across the threads), or a
        tqdm-like bar whose ``update(1)`` is called.
    initial_state : SimState, optional
        Start state of both branches (default the static equilibrium).
    method : {'trbdf2', 'rk4'}, optional
        Integrator (default TR-BDF2).
    steps_per_period : int, optional
        Integrator steps per excitation period (default 64 for TR-BDF2).
    period_tol : float, optional
        Relative tolerance of the Poincare period test (default 5e-3).
    workers : int, optional
        Threads for the branches (default
        :func:`planetary_monitor.gearbox.solvers.default_workers`).
    jump_ratio : float, optional
        Criterion 1: a jump exceeds this multiple of the local trend of D (default 5).
    min_jump : float, optional
        Smallest jump, as a fraction of the mesh's largest X_max - X_min over the branch
        (default 0.02).
    first_transient_factor : float, optional
        Transient multiplier for the first point of a branch started without
        ``initial_state`` (default 3).

    Returns
    -------
    SweepResult
        Points, jumps, impact regions, settings and the final state of each branch.

    Raises
    ------
    ValueError
        If ``direction`` is not one of the three.
    """
    branches = continuation(
        model,
        speeds_rpm,
        direction,
        transient_periods,
        kept_periods,
        lambda sp, d, st: SweepPoint(
            sp, d, st.period, st.mesh_summary(), st.amplitude, st.impact_all
        ),
        planet=planet,
        progress=progress,
        initial_state=initial_state,
        first_transient_factor=first_transient_factor,
        workers=workers,
        method=method,
        steps_per_period=steps_per_period,
        period_tol=period_tol,
    )
    points = [p for pts, _ in branches.values() for p in pts]
    finals = {d: st for d, (_, st) in branches.items()}
    jumps = detect_jumps(points, list(model.mesh_groups), jump_ratio=jump_ratio, min_jump=min_jump)
    regions = impact_regions(points, list(model.mesh_groups))
    settings = {
        'direction': direction,
        'transient_periods': int(transient_periods),
        'kept_periods': int(kept_periods),
        'planet': int(planet),
        'method': method,
        'steps_per_period': steps_per_period,
        'jump_ratio': jump_ratio,
        'min_jump': min_jump,
        'period_tol': period_tol,
    }
    return SweepResult(points, jumps, regions, settings, finals)


def detect_jumps(
    points: Sequence[SweepPoint],
    meshes: Sequence[str],
    jump_ratio: float = 5.0,
    min_jump: float = 0.02,
) -> list[Jump]:
    """Jumps of the mesh responses along the branches of a sweep.

    Along each branch, D_i = max(|X_max,i+1 - X_max,i|, |X_min,i+1 - X_min,i|) between
    neighbouring speeds. Transition i is a jump when D_i > ``min_jump`` x (largest X_max -
    X_min of that mesh over the branch) and either (1) D_i > ``jump_ratio`` x the median
    of D over the up to 3 neighbouring transitions on each side and the contact class
    changes, or (2) it ends a bistable range: at i both branches are periodic and differ by
    more than the same threshold, at i+1 they do not, and D_i is at least half that gap.

    Parameters
    ----------
    points : sequence of SweepPoint
        The points of one or both branches.
    meshes : sequence of str
        Mesh groups to examine.
    jump_ratio : float, optional
        Multiple of the local trend for criterion 1 (default 5).
    min_jump : float, optional
        Smallest jump as a fraction of the mesh's amplitude range (default 0.02).

    Returns
    -------
    list of Jump
        Per branch and mesh in speed order; ``speed_rpm`` is the first speed on the new
        branch.
    """
    out: list[Jump] = []
    by_dir: dict[str, list[SweepPoint]] = {}
    for p in points:
        by_dir.setdefault(p.direction, []).append(p)
    for d, pts in by_dir.items():
        pts = sorted(pts, key=lambda p: p.speed_rpm, reverse=(d == 'down'))
        other = {p.speed_rpm: p for p in by_dir.get('down' if d == 'up' else 'up', [])}
        if len(pts) < 2:
            continue
        for mesh in meshes:
            xmax = np.array([p.meshes[mesh]['max'] for p in pts])
            xmin = np.array([p.meshes[mesh]['min'] for p in pts])
            imp = [p.meshes[mesh]['impact'] for p in pts]
            D = np.maximum(np.abs(np.diff(xmax)), np.abs(np.diff(xmin)))
            scale = max(float(np.max(xmax - xmin)), 1e-12)
            thr = min_jump * scale
            # hysteresis gap at every point where both branches are periodic
            gap = np.zeros(len(pts))
            for j, p in enumerate(pts):
                o = other.get(p.speed_rpm)
                if o is not None and p.period is not None and o.period is not None:
                    gap[j] = max(
                        abs(o.meshes[mesh]['max'] - xmax[j]), abs(o.meshes[mesh]['min'] - xmin[j])
                    )
            bist = gap > thr
            found: dict[int, float] = {}
            for i in range(len(D)):
                if D[i] <= thr:
                    continue
                # (1) discontinuity much larger than the local trend, with a contact change
                nb = np.r_[D[max(0, i - 3) : i], D[i + 1 : i + 4]]
                trend = float(np.median(nb)) if nb.size else 0.0
                if D[i] > jump_ratio * trend and imp[i] != imp[i + 1]:
                    found[i] = float(D[i])
                # (2) end of a bistable range: the branch leaves it and joins the other one
                if bist[i] and not bist[i + 1] and D[i] >= 0.5 * gap[i]:
                    found[i] = float(D[i])
            for i, size in sorted(found.items()):
                out.append(Jump(mesh, d, pts[i + 1].speed_rpm, size, imp[i], imp[i + 1]))
    return out


def impact_regions(points: Sequence[SweepPoint], meshes: Sequence[str]) -> list[ImpactRegion]:
    """Maximal speed ranges, per branch and mesh, whose contact class is not ``'none'``.

    Parameters
    ----------
    points : sequence of SweepPoint
        The points of one or both branches.
    meshes : sequence of str
        Mesh groups to examine.

    Returns
    -------
    list of ImpactRegion
        Each with the worst class of its run (``'double_sided'`` over ``'single_sided'``).
    """
    out: list[ImpactRegion] = []
    by_dir: dict[str, list[SweepPoint]] = {}
    for p in points:
        by_dir.setdefault(p.direction, []).append(p)
    for d, pts in by_dir.items():
        pts = sorted(pts, key=lambda p: p.speed_rpm)
        for mesh in meshes:
            run: list[SweepPoint] = []
            for p in pts + [None]:
                hit = p is not None and p.meshes[mesh]['impact'] != 'none'
                if hit:
                    run.append(p)
                    continue
                if run:
                    kinds = {q.meshes[mesh]['impact'] for q in run}
                    worst = 'double_sided' if 'double_sided' in kinds else 'single_sided'
                    out.append(ImpactRegion(mesh, d, worst, run[0].speed_rpm, run[-1].speed_rpm))
                    run = []
    return out
