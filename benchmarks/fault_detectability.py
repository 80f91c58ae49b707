#!/usr/bin/env python3
"""How strong is each labelled fault against the noise, and does the monitor see it?

The detection evaluation (``detection_eval.py``) draws an SNR and a severity per case; at a
low SNR a low-severity fault may put less energy into the signal than the noise puts into
the same window, and no threshold setting can then find it. This benchmark measures that
limit instead of guessing it. For every faulty case of the grid it runs the case's own rig
twice more **without sensor noise** (``snr_db=inf``; the same rig seed, run seed, housing
modes, machinery lines, speed jitter and gain drift; the case's final speed held, no ramp,
no load step), once healthy and once with the fault from the start, ``SIGNATURE_S`` seconds
each. The two runs differ only by the fault, so their difference ``d`` is the fault's
signature at the sensor, and

    FNR = 10 log10( mean(d^2) / (mean(h^2) 10^(-SNR / 10)) )    [dB]

is the signature's power against the sensor noise that the labelled run adds at its SNR
(``h``: the healthy noise-free run; the rig sets the noise ``SNR`` dB under the channel's
signal power). ``FNR_band`` is the same within the band the gear evidence is read in,
``BAND_ORDERS`` = 0.25-6 x the mesh frequency (the fault lattices; the sidebands of the
first mesh harmonics lie inside it), against the white noise's share of that band,
``(f_hi - f_lo) / (f_s / 2)``: a signature whose energy lies outside the band (the carrier
and planet-pass frequencies, far below the mesh frequency) is invisible to every gear
check. It then runs the detection evaluation's own scoring of the case (the same
pipeline, defaults and baseline as ``detection_eval.py``) and prints, per case, FNR and
whether it was detected, then the detection rate per FNR band, and last one line
``detected_above_db X missed_below_db Y``: the weakest in-band signature (FNR_band)
detected and the strongest missed.

Usage (the noise-free pairs take about 4 min on two cores; ``--cache`` as in
``detection_eval.py``, the same folder may be shared)::

    .venv/bin/python benchmarks/fault_detectability.py --split dev --cache /tmp/rig
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import multiprocessing
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import detection_eval as de  # noqa: E402

from planetary_monitor.gearbox.kinematics import kinematics  # noqa: E402

SIGNATURE_S = 8.0
#: The band of the gear evidence [orders of the mesh frequency].
BAND_ORDERS = (0.25, 6.0)
#: FNR bands [dB] of the summary table (lower edges).
BANDS = (-math.inf, -40.0, -30.0, -20.0, -10.0, 0.0)


def signature_fnr(case: de.Case, cache: Path | None) -> tuple[float, float]:
    """``(FNR, FNR_band)`` [dB] of a faulty case (see the module text)."""
    gearset = de.load_gearset('dong2021')
    quiet = dataclasses.replace(case, snr_db=math.inf)
    cond = de.conditions(quiet, False)
    profile = f'constant:{case.speed_rpm:g}'
    seed = 2 * case.seed_offset + 2
    fault = f'{case.member}:{case.severity:g}@0'
    healthy = de.rig_stream(gearset, profile, '', seed, cond, SIGNATURE_S, cache)[1]
    faulty = de.rig_stream(gearset, profile, fault, seed, cond, SIGNATURE_S, cache)[1]
    h = healthy[:, 0, :].ravel()
    d = faulty[:, 0, :].ravel() - h
    h = h - h.mean()
    noise = float(np.mean(h**2)) * 10.0 ** (-case.snr_db / 10.0)
    mesh_hz = kinematics(gearset, case.speed_rpm).mesh_hz
    lo, hi = BAND_ORDERS[0] * mesh_hz, min(BAND_ORDERS[1] * mesh_hz, 0.5 * de.FS)
    f = np.fft.rfftfreq(d.size, 1.0 / de.FS)
    band = (f >= lo) & (f <= hi)
    spectrum = np.abs(np.fft.rfft(d)) ** 2
    d_band = 2.0 * float(spectrum[band].sum()) / d.size**2  # Parseval: mean square in band
    noise_band = noise * (hi - lo) / (0.5 * de.FS)
    return (
        10.0 * math.log10(float(np.mean(d**2)) / noise),
        10.0 * math.log10(d_band / noise_band),
    )


def run(case: de.Case, cache: Path | None) -> dict:
    result = de.run_case(case, cache)
    result['fnr_db'], result['fnr_band_db'] = signature_fnr(case, cache)
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--split', choices=('dev', 'test'), default='dev')
    ap.add_argument('--seed-base', type=int, help='seed base of the grid (overrides --split)')
    ap.add_argument('--runs-per-cell', type=int, default=4)
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--cache', type=Path, help='keep the rig streams in this folder')
    ap.add_argument('--min-severity', type=float, default=0.1, help='cases scored (as D)')
    args = ap.parse_args(argv)
    seed_base = args.seed_base
    if seed_base is None:
        seed_base = de.DEV_SEEDS if args.split == 'dev' else de.TEST_SEEDS
    cases = [
        c
        for c in de.make_cases(args.runs_per_cell, 0, seed_base)
        if c.member and c.severity >= args.min_severity
    ]
    with multiprocessing.get_context('fork').Pool(args.workers) as pool:
        results = pool.map(functools.partial(run, cache=args.cache), cases, chunksize=1)
    results.sort(key=lambda r: r['fnr_band_db'])
    print('class    sev   rpm    snr_dB variant    fnr_dB  band_dB detected named')
    for r in results:
        c = r['case']
        print(
            f'{c.member:<8} {c.severity:<5g} {c.speed_rpm:<6g} {c.snr_db:<6g} {c.variant:<10} '
            f'{r["fnr_db"]:<7.1f} {r["fnr_band_db"]:<7.1f} {"yes" if r["detected"] else "no":<8} '
            f'{r["named"] or "-"}'
        )
    print()
    print('band_dB        runs detected')
    for lo, hi in zip(BANDS, BANDS[1:] + (math.inf,)):
        cell = [r for r in results if lo <= r['fnr_band_db'] < hi]
        if cell:
            det = sum(r['detected'] for r in cell)
            print(f'{lo:>6g} .. {hi:<6g} {len(cell):<4} {det}')
    detected = [r['fnr_band_db'] for r in results if r['detected']]
    missed = [r['fnr_band_db'] for r in results if not r['detected']]
    print()
    print(f'{len(results)} faulty runs, severity >= {args.min_severity:g} (seed base {seed_base})')
    print(
        f'detected_above_db {min(detected, default=math.nan):.1f} '
        f'missed_below_db {max(missed, default=math.nan):.1f}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
