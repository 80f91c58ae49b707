#!/usr/bin/env python3
"""Fast sweep vs a plain per-point scipy sweep of the same right-hand side.

Times, in one run:

1. the fast continuation sweep (:func:`planetary_monitor.gearbox.sweep.sweep`, compiled TR-BDF2,
   up and down branches in two threads) over a reduced problem (default: 5 speeds from
   1000 to 10000 rpm, 150 transient + 50 kept mesh periods per point, both directions);
2. the same sweep done point by point with ``scipy.integrate.solve_ivp(method='RK45',
   rtol=1e-6)`` on the plain-numpy right-hand side
   :func:`planetary_monitor.gearbox.model.reference_rhs` (same arrays, same continuation, X from
   64 samples per kept period);

and compares X_max / X_min of planet 1's meshes. Optional: ``--full-sweep`` (the Fig. 5
sweep, 1000-10000 rpm in 50 rpm steps, up and down, 150 + 50 periods) and
``--single-point`` (one steady state at a new speed from the static equilibrium, with a
32-samples-per-period history). The LAST line is ``speedup <ratio> max_rel_diff <d>``.

    .venv/bin/python benchmarks/sweep_vs_scipy.py                 # ~2-3 min (scipy part)
    .venv/bin/python benchmarks/sweep_vs_scipy.py --quick         # ~20 s smoke run
    .venv/bin/python benchmarks/sweep_vs_scipy.py --full-sweep --single-point
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planetary_monitor.gearbox import solvers  # noqa: E402
from planetary_monitor.gearbox.model import build_model, reference_rhs  # noqa: E402
from planetary_monitor.gearbox.steady_state import steady_state  # noqa: E402
from planetary_monitor.gearbox.sweep import sweep  # noqa: E402
from planetary_monitor.units import TWO_PI  # noqa: E402


def scipy_sweep(model, speeds, direction, transient, kept, samples=64, rtol=1e-6):
    """Per-point solve_ivp(RK45) continuation sweep; returns {(dir, speed): {mesh: (max, min)}}."""
    from scipy.integrate import solve_ivp

    sy = model.system
    nd = sy.ndof
    b_c = model.length_scale_m
    scale_q = max(float(np.max(sy.clearance)), float(np.max(np.abs(sy.e0))), 1e-12)
    out = {}
    nfev = 0
    dirs = ['up', 'down'] if direction == 'both' else [direction]
    for d in dirs:
        seq = np.sort(speeds) if d == 'up' else np.sort(speeds)[::-1]
        q, v = model.static_state()
        y = np.r_[q, v]
        s0 = 0.0
        for rpm in seq:
            om = model.excitation_omega(rpm)
            T = TWO_PI / om
            n = transient + kept
            t_eval = T * (transient + np.arange(kept * samples + 1) / samples)
            atol = rtol * np.r_[np.full(nd, scale_q), np.full(nd, scale_q * om)]
            sol = solve_ivp(
                reference_rhs,
                (0.0, n * T),
                y,
                method='RK45',
                rtol=rtol,
                atol=atol,
                t_eval=t_eval,
                args=(sy, om, s0, 0.0),
            )
            nfev += sol.nfev
            s = s0 + om * sol.t / TWO_PI
            e, _ = sy.transmission_error(s)
            res = {}
            for mesh, idx in model.mesh_groups.items():
                j = idx[0]
                X = (sy.G[j] @ sol.y[:nd] - e[j]) / b_c
                res[mesh] = (float(X.max()), float(X.min()))
            out[(d, float(rpm))] = res
            y = sol.y[:, -1].copy()
            s0 = (s0 + n) % model.phase_wrap_cycles
    return out, nfev


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument('--gearset', default='dong2021')
    ap.add_argument('--convention', default=None, choices=(None, 'physical', 'paper'))
    ap.add_argument(
        '--speeds', type=int, default=5, help='number of speeds in [--lo, --hi] (default 5)'
    )
    ap.add_argument('--lo', type=float, default=1000.0)
    ap.add_argument('--hi', type=float, default=10000.0)
    ap.add_argument('--transient', type=int, default=150)
    ap.add_argument('--kept', type=int, default=50)
    ap.add_argument('--direction', default='both', choices=('up', 'down', 'both'))
    ap.add_argument(
        '--threads',
        type=int,
        default=None,
        help='threads for the fast sweep (default min(2, cpus))',
    )
    ap.add_argument('--quick', action='store_true', help='3 speeds, 40 + 20 periods (smoke run)')
    ap.add_argument('--full-sweep', action='store_true', help='also time the full Fig. 5 sweep')
    ap.add_argument(
        '--single-point', action='store_true', help='also time one steady state at a new speed'
    )
    args = ap.parse_args(argv)
    if args.quick:
        args.speeds, args.transient, args.kept = 3, 40, 20

    print(
        f'machine: {os.cpu_count()} cpus, load average {os.getloadavg()[0]:.2f}; numba threads '
        'via Python threads'
    )
    t = time.perf_counter()
    solvers.warm_up()
    print(
        f'kernel compile/cache load: {time.perf_counter() - t:.2f} s '
        '(first run in a fresh checkout compiles; later runs load the numba cache)'
    )
    model = build_model(args.gearset, convention=args.convention)
    speeds = np.linspace(args.lo, args.hi, args.speeds)
    n_points = len(speeds) * (2 if args.direction == 'both' else 1)
    per = args.transient + args.kept
    print(
        f'reduced problem: {args.gearset} ({model.convention}), speeds '
        f'{np.round(speeds, 1).tolist()} rpm, '
        f'{args.direction}, {args.transient} + {args.kept} mesh periods per point, {n_points} '
        'points'
    )

    workers = args.threads
    # one-off per-model set-up (solve ordering, damping matrix, static state, thread pool)
    # outside the timings
    sweep(model, speeds[:1], args.direction, 1, 1, workers=workers)
    t = time.perf_counter()
    fast = sweep(
        model,
        speeds,
        args.direction,
        args.transient,
        args.kept,
        workers=workers,
        first_transient_factor=1.0,
    )
    t_fast = time.perf_counter() - t
    t = time.perf_counter()
    sweep(
        model,
        speeds,
        args.direction,
        args.transient,
        args.kept,
        workers=1,
        first_transient_factor=1.0,
    )
    t_fast1 = time.perf_counter() - t
    print(
        f'fast sweep (TR-BDF2, {solvers.DEFAULT_STEPS} steps/period): {t_fast:.3f} s '
        f'({workers or solvers.default_workers()} threads), {t_fast1:.3f} s on 1 thread, '
        f'{t_fast1 / n_points * 1e3:.1f} ms per {per}-period point'
    )

    t = time.perf_counter()
    ref, nfev = scipy_sweep(model, speeds, args.direction, args.transient, args.kept)
    t_ref = time.perf_counter() - t
    print(
        f'scipy sweep (solve_ivp RK45, rtol 1e-6, numpy rhs): {t_ref:.1f} s, {nfev} rhs calls, '
        f'{t_ref / n_points:.2f} s per point'
    )

    rel = []
    for p in fast.points:
        r = ref[(p.direction, float(p.speed_rpm))]
        for mesh, (mx, mn) in r.items():
            rel.append(abs(p.meshes[mesh]['max'] - mx) / abs(mx))
            rel.append(abs(p.meshes[mesh]['min'] - mn) / abs(mn))
    max_rel = float(max(rel))
    print(f'X_max/X_min agreement: max relative difference {max_rel:.2e} over {len(rel)} values')
    print(
        f'speed-up: {t_ref / t_fast:.0f} ({workers or solvers.default_workers()} threads), '
        f'{t_ref / t_fast1:.0f} (1 thread)'
    )

    if args.full_sweep:
        full = np.arange(1000.0, 10000.0 + 1e-9, 50.0)
        t = time.perf_counter()
        r = sweep(model, full, 'both', 150, 50, workers=workers)
        t_full = time.perf_counter() - t
        print(
            f'full Fig. 5 sweep: {len(full)} speeds x 2 directions, 150 + 50 periods '
            f'(first point of a branch 3 x 150): {t_full:.1f} s; {len(r.jumps)} jumps, '
            f'{len(r.impact_regions)} impact regions'
        )
    if args.single_point:
        t = time.perf_counter()
        st = steady_state(model, 3737.0, 150, 50, 32)
        t_one = time.perf_counter() - t
        print(
            f'single steady state at a new speed (3737 rpm, 150 + 50 periods, 32 samples/period): '
            f'{t_one * 1e3:.0f} ms; period {st.period}, impact {st.impact}'
        )
    print(f'speedup {t_ref / t_fast:.0f} max_rel_diff {max_rel:.2e}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
