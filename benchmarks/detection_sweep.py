#!/usr/bin/env python3
"""Alarm settings from the evaluation: D and F of the labelled grid per setting (issue 11).

Each case of ``benchmarks/detection_eval.py`` is analysed once (baseline run, frozen baseline,
labelled run: the analysed windows are kept), then re-judged under every setting of a grid
of check limits (``warn_z``, ``error_z``, the dB floors) and alarm parameters (``alarm_k``,
``alarm_n``, ``clear_windows``, ``hysteresis_db``) with
:meth:`~planetary_monitor.monitoring.pipeline.MonitoringPipeline.judge`: the same checks and
alarms the pipeline runs, on the same windows, without re-analysing them. Parameters that
change the analysis itself (window length, stationarity gate, baseline windows) are not
swept here; they are fixed in :class:`~planetary_monitor.monitoring.config.PipelineConfig`
on physical grounds (docs/alarms.md).

It prints one line per setting, ``D F L T`` as in ``detection_eval.py``, the settings that
meet ``D >= 0.95`` and ``F <= 0.01`` marked, and LAST the chosen setting: the highest D
among the settings with ``F <= 0.01`` (ties: the lower F, the shorter delay, then the
higher floors, the larger ``warn_z`` and the larger hysteresis), or the
lowest F when none reaches it. That is the rule the defaults were chosen by, on the
development seeds only (``--split dev``); the held-out result is
``detection_eval.py --split test``.

Usage::

    .venv/bin/python benchmarks/detection_sweep.py --cache /tmp/rig           # dev grid
    .venv/bin/python benchmarks/detection_sweep.py --cache /tmp/rig --quick   # 15 runs
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import itertools
import math
import multiprocessing
import pickle
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import detection_eval as ev  # noqa: E402

from planetary_monitor.monitoring.config import PipelineConfig  # noqa: E402
from planetary_monitor.monitoring.pipeline import MonitoringPipeline  # noqa: E402

#: The swept limits: (warn_z, floor scale); error_z = 2 warn_z, and every check's WARN and
#: ERROR floors are its default floors times the scale.
LIMITS = tuple(itertools.product((4.0, 6.0, 8.0), (0.35, 0.5, 0.75, 1.0)))
#: The swept alarm parameters: (alarm_k, alarm_n, clear_windows, hysteresis_db).
ALARMS = tuple((k, n, 5, h) for k, n in ((2, 3), (3, 5), (4, 6)) for h in (1.5, 3.0))
FLOORS = (
    'sideband_warn_db',
    'sideband_error_db',
    'level_warn_db',
    'level_error_db',
    'gear_warn_db',
    'gear_error_db',
)


def limit_config(base: PipelineConfig, warn_z: float, scale: float) -> PipelineConfig:
    """``base`` with ``warn_z``, ``error_z = 2 warn_z`` and its floors times ``scale``."""
    floors = {name: scale * getattr(PipelineConfig, name) for name in FLOORS}
    return dataclasses.replace(base, warn_z=warn_z, error_z=2 * warn_z, **floors)


def alarm_config(base: PipelineConfig, k: int, n: int, clear: int, hyst: float):
    return dataclasses.replace(base, alarm_k=k, alarm_n=n, clear_windows=clear, hysteresis_db=hyst)


def sweep_case(case: ev.Case, cache: Path | None) -> dict:
    """One case analysed once and scored under every setting: ``{setting: score}``."""
    pipe, results = ev.analyse_case(case, cache)
    windows = [r.window for r in results]
    out = {}
    for warn_z, scale in LIMITS:
        limits = limit_config(ev.eval_config(), warn_z, scale)
        judge = MonitoringPipeline(pipe.gearset, limits, pipe.baseline) if pipe else None
        raw = [judge.run_checks(w) for w in windows] if judge else []
        for k, n, clear, hyst in ALARMS:
            cfg = alarm_config(limits, k, n, clear, hyst)
            if pipe is None:
                out[(warn_z, scale, k, n, clear, hyst)] = ev.score(case, [])
                continue
            judged = MonitoringPipeline(pipe.gearset, cfg, pipe.baseline)
            published = [judged.publish(w, r) for w, r in zip(windows, raw)]
            out[(warn_z, scale, k, n, clear, hyst)] = ev.score(case, published)
    return out


def figures(results: list[dict]) -> tuple[float, float, float, float]:
    """``(D, F, L, T)`` of a list of :func:`detection_eval.score` results (as
    ``detection_eval.py`` defines them)."""
    faulty = [r for r in results if r['case'].member and r['case'].severity >= 0.1]
    detected = [r for r in faulty if r['detected']]
    hw = sum(r['healthy_windows'] for r in results)
    ha = sum(r['healthy_alarms'] for r in results)
    d = len(detected) / len(faulty) if faulty else math.nan
    f = ha / hw if hw else math.nan
    loc = sum(r['named'] == r['case'].member for r in detected) / len(detected) if detected else 0
    t = float(np.median([r['delay_s'] for r in detected])) if detected else math.nan
    return d, f, loc, t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='1 run per cell, 3 healthy runs')
    ap.add_argument('--only', type=int, nargs='*', help='run only these case indices')
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--cache', type=Path, help='rig streams kept here (see detection_eval.py)')
    ap.add_argument('--split', choices=('dev', 'test'), default='dev')
    ap.add_argument(
        '--results',
        type=Path,
        help='append each finished case here (pickle); with --table, print from this file',
    )
    ap.add_argument(
        '--table', action='store_true', help='print the table of the cases in --results only'
    )
    args = ap.parse_args(argv)
    per_cell, healthy = (1, 3) if args.quick else (4, 16)
    seed_base = ev.DEV_SEEDS if args.split == 'dev' else ev.TEST_SEEDS
    cases = ev.make_cases(per_cell, healthy, seed_base)
    if args.only:
        cases = [c for c in cases if c.index in args.only]
    t0 = time.perf_counter()
    if args.table:
        per_case = []
        with open(args.results, 'rb') as f:
            while True:
                try:
                    per_case.append(pickle.load(f))
                except EOFError:
                    break
        print(f'{len(per_case)} of the {len(cases)} cases finished')
    else:
        # healthy and faulty cases interleaved (a fixed shuffle), so that the cases finished
        # when a sweep is cut short are a fair sample of the grid
        order = np.random.default_rng(0).permutation(len(cases))
        per_case = []
        with multiprocessing.get_context('fork').Pool(args.workers) as pool:
            work = functools.partial(sweep_case, cache=args.cache)
            for res in pool.imap_unordered(work, [cases[i] for i in order], chunksize=1):
                per_case.append(res)
                if args.results:
                    with open(args.results, 'ab') as f:
                        pickle.dump(res, f)
    print('warn_z error_z floors k/n clear hyst_dB    D      F       L     T_s  goals')
    rows = []
    for setting in per_case[0]:
        d, f, loc, t = figures([pc[setting] for pc in per_case])
        warn_z, scale, k, n, clear, hyst = setting
        ok = d >= 0.95 and f <= 0.01
        rows.append((setting, d, f, loc, t))
        print(
            f'{warn_z:<6g} {2 * warn_z:<7g} x{scale:<5g} {k}/{n:<2} {clear:<5} {hyst:<7g} '
            f'{d:.3f}  {f:.4f}  {loc:.3f} {t:<4.1f} {"meets D, F" if ok else ""}'
        )
    within = [r for r in rows if r[2] <= 0.01]
    if within:  # the highest D with F within the goal; ties: lower F, shorter delay, then
        # the more conservative setting (higher floors, larger z, larger hysteresis)
        setting, d, f, loc, t = max(
            within, key=lambda r: (r[1], -r[2], -r[4], r[0][1], r[0][0], r[0][5])
        )
    else:  # none meets F: the lowest F
        setting, d, f, loc, t = min(rows, key=lambda r: (r[2], -r[1]))
    warn_z, scale, k, n, clear, hyst = setting
    print()
    for line in ev.false_alarm_split([pc[setting] for pc in per_case]):
        print(line)
    print()
    print(f'{len(cases)} runs (seed base {seed_base}), {time.perf_counter() - t0:.0f} s')
    print(
        f'chosen warn_z {warn_z:g} error_z {2 * warn_z:g} floors x{scale:g} alarm_k {k} '
        f'alarm_n {n} clear_windows {clear} hysteresis_db {hyst:g}: detection_rate {d:.3f} '
        f'false_alarm_rate {f:.4f} localisation {loc:.3f} delay_s {t:.1f}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
