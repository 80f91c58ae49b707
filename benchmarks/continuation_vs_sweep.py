#!/usr/bin/env python3
"""Continuation of periodic orbits vs the brute-force up/down sweep (issue 13, item 6).

The Fig. 5 curve of ``dong2021_uncoupled`` (both meshes, 3000-11000 rpm) two ways, with the
same compiled TR-BDF2 kernel (64 steps per mesh period):

1. the brute-force sweep (:func:`planetary_monitor.gearbox.sweep.sweep`): 50 rpm steps, up
   and down (two threads), 150 transient + 50 kept mesh periods per point (3 x 150 for the
   first point of a branch), jumps located to the 50 rpm step;
2. pseudo-arclength continuation (:func:`planetary_monitor.gearbox.arclength.continue_orbits`),
   one thread, folds located to 0.1 rpm.

Two cases: the gear set as shipped (zeta = 0.025: contact loss, no jump) and zeta = 0.02 on
both meshes (softening jumps: the folds). Reported per case: wall time of each, R = sweep /
continuation; d = the worst disagreement at the sweep's periodic points: for each such
point, the nearest stable orbit of the continuation at exactly that speed (Newton at fixed
speed from the branch, not interpolation), max |X_cont - X_sweep| over X_max, X_min and both
meshes, divided by that mesh's X_max - X_min at the point; J = how finely the folds are
located: the largest |n_fold(0.1 rpm) - n_fold(0.001 rpm)| between the default tolerance and
a run 100 x tighter. The LAST line is
``sweep_over_continuation R saddle_node_resolution_rpm J max_rel_diff d`` (R: the smaller of
the two cases, d: the larger, J: from the jump case). Goals: R >= 1, J <= 1, d <= 0.01.

    .venv/bin/python benchmarks/continuation_vs_sweep.py           # ~2-4 min on 2 cores
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planetary_monitor.gearbox.arclength import (  # noqa: E402
    ContinuationSettings,
    continue_orbits,
)
from planetary_monitor.gearbox.gearset import load_gearset  # noqa: E402
from planetary_monitor.gearbox.model import build_model  # noqa: E402
from planetary_monitor.gearbox.sweep import sweep  # noqa: E402

MESHES = ('sun_planet', 'ring_planet')


def worst_disagreement(res, sw):
    worst, n = 0.0, 0
    for p in sw.points:
        if p.period != 1:
            continue
        cands = [o for _, o in res.orbits_at(p.speed_rpm) if o.stable]
        if not cands:
            return float('inf'), n, p.speed_rpm
        best = min(
            max(
                abs(res.mesh_summary(o)[m][k] - p.meshes[m][k])
                / max(p.meshes[m]['max'] - p.meshes[m]['min'], 1e-12)
                for m in MESHES
                for k in ('max', 'min')
            )
            for o in cands
        )
        worst = max(worst, best)
        n += 1
    return worst, n, None


def run_case(label, overrides, start, stop, step):
    model = build_model(load_gearset('dong2021_uncoupled', overrides))
    speeds = np.round(np.arange(start, stop + 0.5 * step, step), 6)
    # compile / load the kernels outside the timings
    continue_orbits(model, 5000.0, 5200.0)
    sweep(model, speeds[:3], 'both', transient_periods=5, kept_periods=5)

    t = time.perf_counter()
    sw = sweep(model, speeds, 'both')
    t_sweep = time.perf_counter() - t
    t = time.perf_counter()
    res = continue_orbits(model, start, stop)
    t_cont = time.perf_counter() - t

    t = time.perf_counter()
    d, n, missing = worst_disagreement(res, sw)
    t_check = time.perf_counter() - t
    folds = sorted(b.speed for b in res.bifurcations if b.type == 'saddle_node')
    J = None
    if folds:
        fine = continue_orbits(model, start, stop, settings=ContinuationSettings(speed_tol=1e-3))
        ff = sorted(b.speed for b in fine.bifurcations if b.type == 'saddle_node')
        if len(ff) == len(folds):
            J = max(abs(a - b) for a, b in zip(folds, ff))
        else:
            J = float('inf')
    print(f'--- {label}')
    print(
        f'sweep: {len(speeds)} speeds x 2 directions, {t_sweep:.2f} s; jumps: '
        + (', '.join(f'{j.mesh} {j.direction} {j.speed_rpm:g}' for j in sw.jumps) or 'none')
    )
    print(
        f'continuation: {res.counters["points"]} points, {res.counters["map_evaluations"]} map '
        f'evaluations, {t_cont:.2f} s'
    )
    for b in res.bifurcations:
        print(f'  {b.type:<16s} {b.speed:10.2f} rpm  {b.mesh}  ({b.detail})')
    print(f'R = {t_sweep / t_cont:.1f}')
    print(
        f'd = {d:.2e} over {n} periodic sweep points (check: {t_check:.1f} s)'
        + (f'; no stable orbit at {missing} rpm' if missing is not None else '')
    )
    print(f'J = {J:.3g} rpm' if J is not None else 'J: no saddle-node in this case')
    return t_sweep / t_cont, d, J


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--from', dest='start', type=float, default=3000.0)
    ap.add_argument('--to', dest='stop', type=float, default=11000.0)
    ap.add_argument('--step', type=float, default=50.0)
    args = ap.parse_args()
    R1, d1, _ = run_case('dong2021_uncoupled as shipped (zeta 0.025)', [], args.start,
                         args.stop, args.step)  # fmt: skip
    jump = [f'meshes.{m}.damping_ratio=0.02' for m in MESHES]
    R2, d2, J = run_case('dong2021_uncoupled, zeta 0.02 (softening jumps)', jump, args.start,
                         args.stop, args.step)  # fmt: skip
    R, d = min(R1, R2), max(d1, d2)
    Jv = float('nan') if J is None else J
    print(
        f'sweep_over_continuation {R:.2f} saddle_node_resolution_rpm {Jv:.3g} max_rel_diff {d:.3g}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
