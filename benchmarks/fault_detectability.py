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

    FNR = 10 log10( mean(d^2) / sigma^2 )    [dB]

is the signature's power against the sensor noise that the labelled run adds at its SNR
(``sigma``: the rig's
:attr:`~planetary_monitor.sources.virtual_rig.VirtualRig.snr_noise_m_s2`, ``SNR`` dB under
the rig's healthy steady signal power at the case's speed). ``FNR_band`` is the same
within the band the gear evidence is read in,
``BAND_ORDERS`` = 0.25-6 x the mesh frequency (the fault lattices; the sidebands of the
first mesh harmonics lie inside it), against the white noise's share of that band,
``(f_hi - f_lo) / (f_s / 2)``: a signature whose energy lies outside the band (the carrier
and planet-pass frequencies, far below the mesh frequency) is invisible to every gear
check. It then runs the detection evaluation's own scoring of the case (the same
pipeline, defaults and baseline as ``detection_eval.py``) and prints, per case, FNR and
whether it was detected, then the detection rate per FNR band, and last one line
``detected_above_db X missed_below_db Y``: the weakest in-band signature (FNR_band)
detected and the strongest missed.

With ``--signature-split`` it prints instead, per faulty case, where the noise-free
signature's energy lies among the stage's fault lattices (:func:`signature_split`): the
shares on the mesh harmonics, on the sun's own lattice lines, on the sun's comb and on the
rest of the ring lattice (the split of ``dsp.tsa.FaultLattice.comb_bins``), on the
planet's own lines, and elsewhere (between the lattice lines: what is not periodic in
``P`` mesh cycles). It scores nothing. ``--cases`` selects cases of the grid by index or
class (``--cases 4`` or ``--cases sun``).

Usage (the noise-free pairs take about 4 min on two cores; ``--cache`` as in
``detection_eval.py``, the same folder may be shared)::

    .venv/bin/python benchmarks/fault_detectability.py --split dev --cache /tmp/rig
    .venv/bin/python benchmarks/fault_detectability.py --signature-split --cases sun \\
        --cache /tmp/rig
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

from planetary_monitor.dsp import tsa  # noqa: E402
from planetary_monitor.gearbox.kinematics import kinematics  # noqa: E402
from planetary_monitor.units import rad_s_to_hz  # noqa: E402

SIGNATURE_S = 8.0
#: The band of the gear evidence [orders of the mesh frequency].
BAND_ORDERS = (0.25, 6.0)
#: FNR bands [dB] of the summary table (lower edges).
BANDS = (-math.inf, -40.0, -30.0, -20.0, -10.0, 0.0)


def signature_pair(case: de.Case, cache: Path | None) -> tuple[np.ndarray, ...]:
    """The case's noise-free pair (see the module text): the speed per block [rad/s], the
    healthy record ``h`` and the signature ``d`` (faulty minus healthy) [m/s^2]."""
    gearset = de.load_gearset('dong2021')
    quiet = dataclasses.replace(case, snr_db=math.inf)
    cond = de.conditions(quiet, False)
    profile = f'constant:{case.speed_rpm:g}'
    seed = 2 * case.seed_offset + 2
    fault = f'{case.member}:{case.severity:g}@0'
    speeds, healthy, _ = de.rig_stream(gearset, profile, '', seed, cond, SIGNATURE_S, cache)
    faulty = de.rig_stream(gearset, profile, fault, seed, cond, SIGNATURE_S, cache)[1]
    h = healthy[:, 0, :].ravel()
    return speeds, h, faulty[:, 0, :].ravel() - h


def rig_noise_m_s2(case: de.Case) -> float:
    """The sensor noise the labelled run of a case adds on the recorded channel: the rig's
    :attr:`~planetary_monitor.sources.virtual_rig.VirtualRig.snr_noise_m_s2` [m/s^2].

    The rig built here runs no model of its own: its reference run (the healthy noise-free
    steady RMS that ``snr_db`` is counted from) is kept per process under the same key as
    the case's baseline and labelled rigs' (the run seed, the ramp and the load step do not
    enter it), so it is run once per case and process, by whichever rig comes first; with
    ``--cache`` holding the streams, that is this one."""
    rig = de.VirtualRig(
        de.load_gearset('dong2021'),
        f'constant:{case.speed_rpm:g}',
        de.FS,
        ('accel_x',),
        noise_m_s2=0.0,
        seed=2 * case.seed_offset + 2,
        conditions=de.conditions(case, False),
    )
    return float(rig.snr_noise_m_s2[0])


def signature_fnr(case: de.Case, cache: Path | None) -> tuple[float, float]:
    """``(FNR, FNR_band)`` [dB] of a faulty case (see the module text)."""
    _, _, d = signature_pair(case, cache)
    noise = rig_noise_m_s2(case) ** 2
    mesh_hz = kinematics(de.load_gearset('dong2021'), case.speed_rpm).mesh_hz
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


#: The parts of :func:`signature_split`, in its order.
SPLIT_PARTS = ('mesh', 'sun_own', 'sun_comb', 'ring_rest', 'planet_own', 'elsewhere')


def signature_split(case: de.Case, cache: Path | None) -> dict[str, dict[str, float]]:
    """Shares [%] of the noise-free fault signature's energy on the stage's fault lattices.

    The signature ``d`` (:func:`signature_pair`) is resampled at equal increments of the
    mesh phase (``dsp.tsa.angular_resample``, the phase integrated from the rig's speed per
    block as the pipeline does; enough points per mesh cycle that the grid's anti-alias
    filter stays above 0.45 f_s, so every order of the record is kept) and cut to ``M``
    whole periods of ``P`` mesh cycles (``dsp.tsa.fault_lattice``: P = 216 for dong2021).
    Its one-sided periodogram has the lattice lines (order ``j / P``) at the bins
    ``b = j M``; every bin's energy goes to one part:

    - ``mesh``: the mesh harmonics, j a multiple of P;
    - ``sun_comb``, ``ring_rest``: the ring lattice off the mesh harmonics, split by the
      sun's unmodulated comb (``FaultLattice.comb_bins``; all of it in ``ring_rest`` when
      the set has no split);
    - ``sun_own``, ``planet_own``: the sun's and the planet's own lines
      (``FaultLattice.own_bins``: on their lattice and on no coarser one);
    - ``elsewhere``: the bins between the lattice lines and the mean (b = 0).

    Returns the shares, summing to 100, of all the record's orders (``'all orders'``) and
    of the orders :data:`BAND_ORDERS` alone (``'orders 0.25-6'``: the band the lattice
    evidence ``tsa_lattice_*`` is read in).
    """
    speeds, _, d = signature_pair(case, cache)
    k = kinematics(de.load_gearset('dong2021'), case.speed_rpm)
    lattice = tsa.fault_lattice(k.sun_teeth, k.planet_teeth, k.ring_teeth, k.n_planets)
    mesh_per_rev = k.sun_teeth * k.ring_teeth / (k.sun_teeth + k.ring_teeth)
    shaft_hz = rad_s_to_hz(speeds)
    stamps = (np.arange(speeds.size) + 0.5) * de.BLOCK / de.FS
    phase = tsa.mesh_phase_from_speed(np.arange(d.size) / de.FS, stamps, shaft_hz, mesh_per_rev)
    lowest_mesh_hz = mesh_per_rev * float(shaft_hz.min())
    per_cycle = 2 * math.ceil(0.45 * de.FS / (0.4 * lowest_mesh_hz) / 2 * 1.05)
    y, _ = tsa.angular_resample(d, de.FS, phase, per_cycle)
    p = lattice.period
    m = (y.size // per_cycle) // p
    y = y[: m * p * per_cycle]
    energy = np.abs(np.fft.rfft(y)) ** 2
    energy[1 : (y.size + 1) // 2] *= 2.0  # one-sided: both signs of every order but 0, Nyquist
    b = np.arange(energy.size)
    j, on_line = b // m, b % m == 0
    own = lattice.own_bins(j)
    comb = lattice.comb_bins(j).get(tsa.SUN_COMB, np.zeros(b.size, dtype=bool)) & on_line
    mesh = on_line & (j > 0) & (j % p == 0)
    ring = on_line & own['ring'] & ~mesh & (j > 0)
    masks = {
        'mesh': mesh,
        'sun_own': on_line & own['sun'],
        'sun_comb': comb,
        'ring_rest': ring & ~comb,
        'planet_own': on_line & own['planet'],
    }
    masks['elsewhere'] = ~np.logical_or.reduce(list(masks.values()))
    order = b / (m * p)
    bands = {
        'all orders': np.ones(b.size, dtype=bool),
        f'orders {BAND_ORDERS[0]:g}-{BAND_ORDERS[1]:g}': (order >= BAND_ORDERS[0])
        & (order <= BAND_ORDERS[1]),
    }
    out = {}
    for label, band in bands.items():
        total = float(energy[band].sum())
        out[label] = {n: 100.0 * float(energy[band & masks[n]].sum()) / total for n in SPLIT_PARTS}
    return out


def run(case: de.Case, cache: Path | None) -> dict:
    result = de.run_case(case, cache)
    result['fnr_db'], result['fnr_band_db'] = signature_fnr(case, cache)
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    de.add_grid_arguments(ap)
    ap.add_argument('--min-severity', type=float, default=0.1, help='cases scored (as D)')
    ap.add_argument(
        '--cases',
        help='comma-separated case indices or classes of the grid (e.g. 4,5 or sun); '
        'default: every faulty case',
    )
    ap.add_argument(
        '--signature-split',
        action='store_true',
        help="print where each noise-free signature's energy lies on the fault lattices "
        '(no scoring)',
    )
    args = ap.parse_args(argv)
    seed_base = de.seed_base_of(args)
    cases = [
        c
        for c in de.make_cases(args.runs_per_cell, 0, seed_base)
        if c.member and c.severity >= args.min_severity
    ]
    if args.cases:
        picked = {t.strip() for t in args.cases.split(',') if t.strip()}
        unknown = {t for t in picked if not t.isdigit() and t not in de.CLASSES}
        if unknown:
            ap.error(f'--cases: not a case index or class: {", ".join(sorted(unknown))}')
        cases = [c for c in cases if str(c.index) in picked or c.member in picked]
        if not cases:
            ap.error(f'--cases {args.cases}: no faulty case of the grid with these')
    if args.signature_split:
        return print_split(cases, args.workers, args.cache, seed_base)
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


def print_split(cases: list[de.Case], workers: int, cache: Path | None, seed_base: int) -> int:
    """The ``--signature-split`` table (:func:`signature_split` per case)."""
    with multiprocessing.get_context('fork').Pool(workers) as pool:
        splits = pool.map(functools.partial(signature_split, cache=cache), cases, chunksize=1)
    print("share [%] of the noise-free fault signature's energy (faulty - healthy run)")
    for label in splits[0]:
        print()
        print(f'{label}:')
        print('case class    sev   rpm    ' + ' '.join(f'{n:>10}' for n in SPLIT_PARTS))
        for c, split in zip(cases, splits):
            print(
                f'{c.index:<4} {c.member:<8} {c.severity:<5g} {c.speed_rpm:<6g} '
                + ' '.join(f'{split[label][n]:>10.1f}' for n in SPLIT_PARTS)
            )
    print()
    print(f'{len(cases)} faulty cases (seed base {seed_base})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
