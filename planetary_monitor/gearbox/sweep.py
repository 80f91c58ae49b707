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
    """One speed of one branch."""

    speed_rpm: float
    direction: str
    period: int | None
    meshes: dict  # {mesh: {'max', 'min', 'impact'}} of the reported planet
    amplitude: float = 0.0
    impact_all: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            'speed_rpm': float(self.speed_rpm),
            'direction': self.direction,
            'period': self.period,
            'meshes': {k: dict(v) for k, v in self.meshes.items()},
        }


@dataclass
class Jump:
    mesh: str
    direction: str
    speed_rpm: float
    size: float = 0.0  # D_i in b_c
    from_impact: str = ''
    to_impact: str = ''

    def to_dict(self) -> dict:
        return {'mesh': self.mesh, 'direction': self.direction, 'speed_rpm': float(self.speed_rpm)}


@dataclass
class ImpactRegion:
    mesh: str
    direction: str
    impact: str  # 'single_sided' or 'double_sided' (the worst in the range)
    start_rpm: float
    end_rpm: float

    def to_dict(self) -> dict:
        return {
            'mesh': self.mesh,
            'direction': self.direction,
            'impact': self.impact,
            'start_rpm': float(self.start_rpm),
            'end_rpm': float(self.end_rpm),
        }


@dataclass
class SweepResult:
    """Sweep output; ``to_dict()`` is the CLI JSON: points, jumps, impact_regions, settings."""

    points: list
    jumps: list
    impact_regions: list
    settings: dict = field(default_factory=dict)
    final_states: dict = field(default_factory=dict)

    def branch(self, direction: str) -> list:
        """Points of one branch in ascending speed order."""
        pts = [p for p in self.points if p.direction == direction]
        return sorted(pts, key=lambda p: p.speed_rpm)

    def curve(self, mesh: str, direction: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(speeds, X_max, X_min) of one mesh and branch, ascending speed."""
        pts = self.branch(direction)
        return (
            np.array([p.speed_rpm for p in pts]),
            np.array([p.meshes[mesh]['max'] for p in pts]),
            np.array([p.meshes[mesh]['min'] for p in pts]),
        )

    def to_dict(self) -> dict:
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
    """Continuation sweep of ``model`` over ``speeds_rpm`` (sorted internally).

    ``direction``: 'up', 'down' or 'both' (up and down in parallel threads). ``progress``:
    called as progress(1) after every point (from worker threads, serialised), or an
    object with ``update(n)`` (a tqdm bar). ``planet`` selects whose meshes the points
    report (0 = planet 1). The first point of a branch starts from the static equilibrium
    (unless ``initial_state``) and gets ``first_transient_factor`` x the transient. Other
    arguments as :func:`planetary_monitor.gearbox.steady_state.steady_state`.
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
    """Jumps per the criterion in the module docstring."""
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
    """Contiguous speed ranges (per branch and mesh) whose contact class is not 'none'."""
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
