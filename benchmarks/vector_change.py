#!/usr/bin/env python3
"""Does a noise-limited detector reach the faults the pipeline misses?

``coherent_lattice.py`` compares line *powers* with a baseline learned on another run of the
rig; what limits it at high SNR is how much the healthy lines differ between two runs, not
the noise. This benchmark removes the healthy content instead: within one run, where the
shaft angle integrated from the speed input is continuous, it subtracts the complex
synchronous average of a reference record from that of a later record, line by line. What
a healthy machine puts on a line cancels; what is left is the noise of the two averages and
whatever changed, so the statistic's spread under no change follows from the noise alone
and needs no healthy run to set it.

For each member m of the stage (:func:`~planetary_monitor.dsp.tsa.fault_lattice`: its
lattice step gives its period ``p_m`` mesh cycles) the run's first channel is resampled on
the mesh phase integrated from the speed input (16 points per mesh cycle, the pipeline's
resampling) and cut into periods of ``p_m`` cycles aligned on the absolute phase; ``C_k,j``
is the DFT of period k at line j (order ``j / p_m``). Over the periods of a record,

    A_j = mean_k C_k,j,    v_j = sum_k |C_k,j - A_j|^2 / ((K - 1) K),

``v_j`` pooled over the 17 lines around j. With ``R`` the reference record and ``T`` the
record under test,

    z_j = |A_j(T) - A_j(R)|^2 / (v_j(T) + v_j(R)),    Z_m = (sum_j z_j - L) / sqrt(L),

over the L lines of m's lattice within orders 0.25-6 that are neither mesh harmonics nor
harmonics of the input shaft. With no change each ``z_j`` is about exponential with mean 1,
so ``Z_m`` is about standard normal: a fault that adds lines out of the noise raises it by
many units.

The records of every case of the detection evaluation's grid (``detection_eval.make_cases``,
the same rigs and cache): the reference ``REFERENCE_S`` (after the ramp and the load step of
the variants, before the onset) and the record under test ``RECORD_S`` (from just after the
onset to the end of the 30 s that D allows). A healthy run's ``Z_m`` is the spread under no
fault; a faulty case is counted as *reached* when its largest ``Z_m`` exceeds the largest of
every healthy run's, and counted a second time when it exceeds the fixed limit
``Z_LIMIT`` (5) that the noise alone would set. It prints the healthy runs' values, every
faulty case of severity >= 0.1 with whether the pipeline (``detection_eval.run_case``)
detected it, and last

    vector_change healthy_max Z reached K misses_reached M over_z5 K5 misses_over_z5 M5
        of N faults, P misses

(on one line).

The reference is the run's own healthy record, so it is short: the runs are healthy for
15 s, and the ramp and the load step of the variants end at 8 s. Its noise then dominates
the difference (6 s against 29 s). ``--reference`` sets another span; with ``--variant
steady`` (the steady runs only, healthy ones included) it can start at the run's start.

Usage (the rig streams as ``detection_eval.py --cache``)::

    .venv/bin/python benchmarks/vector_change.py --split dev --cache DIR
    .venv/bin/python benchmarks/vector_change.py --variant steady --reference 0.5 14.5 --cache DIR
"""

from __future__ import annotations

import argparse
import functools
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import detection_eval as de  # noqa: E402

from planetary_monitor.dsp import tsa  # noqa: E402
from planetary_monitor.gearbox.kinematics import kinematics  # noqa: E402
from planetary_monitor.units import rad_s_to_hz  # noqa: E402

MEMBERS = ('sun', 'planet', 'ring')
#: The reference record and the record under test [s from the first sample fed].
REFERENCE_S = (de.STEP_S + 0.5, de.ONSET_S - 0.5)
RECORD_S = (de.ONSET_S + 0.5, de.ONSET_S + de.WITHIN_S - 0.5)
SAMPLES_PER_TOOTH = 16
POOL_LINES = 17
ORDERS = (0.25, 6.0)
#: A fixed limit on Z, as the noise alone sets it (one-sided 5 sigma of a standard normal).
Z_LIMIT = 5.0


def period_spectra(
    x: np.ndarray, sample_rate_hz: float, phase_cycles: np.ndarray, period: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The DFT of every whole period of ``period`` mesh cycles of a record, aligned on the
    absolute phase (each period starts at a multiple of ``period`` cycles).

    Parameters
    ----------
    x : ndarray, shape (n,)
        The record [signal units].
    sample_rate_hz : float
        Sampling rate [Hz].
    phase_cycles : ndarray, shape (n,)
        The mesh phase at each sample [cycles], strictly increasing.
    period : int
        Period length [mesh cycles].

    Returns
    -------
    spectra : ndarray, shape (K, period * SAMPLES_PER_TOOTH // 2 + 1)
        ``C_k,j``: line j is the order ``j / period``.
    start_s, end_s : ndarray, shape (K,)
        When each period starts and ends [s from the record's first sample].
    """
    y, c0 = tsa.angular_resample(x, sample_rate_hz, phase_cycles, SAMPLES_PER_TOOTH)
    q = period * SAMPLES_PER_TOOTH
    i0 = (math.ceil(c0 / period) * period - c0) * SAMPLES_PER_TOOTH
    k = (y.size - i0) // q
    if k < 1:
        raise ValueError(f'period_spectra: the record holds no whole period of {period} cycles')
    t = np.arange(x.size) / sample_rate_hz
    edges = c0 + (i0 + np.arange(k + 1) * q) / SAMPLES_PER_TOOTH
    times = np.interp(edges, phase_cycles, t)
    spectra = np.fft.rfft(y[i0 : i0 + k * q].reshape(k, q), axis=1)
    return spectra, times[:-1], times[1:]


def record_average(spectra: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(A_j, v_j)`` of the periods of one record: their mean and the variance of that mean,
    pooled over ``POOL_LINES`` lines (see the module text).

    Parameters
    ----------
    spectra : ndarray, shape (K, lines)
        The record's period spectra, K >= 2.
    """
    k = spectra.shape[0]
    if k < 2:
        raise ValueError(f'record_average: {k} period(s); the variance needs at least 2')
    mean = spectra.mean(axis=0)
    var = np.sum(np.abs(spectra - mean) ** 2, axis=0) / ((k - 1) * k)
    return mean, np.convolve(var, np.ones(POOL_LINES) / POOL_LINES, mode='same')


def change_z(
    reference: tuple[np.ndarray, np.ndarray], record: tuple[np.ndarray, np.ndarray], lines
) -> float:
    """``Z = (sum_j z_j - L) / sqrt(L)`` over the lines ``lines`` (see the module text).

    Parameters
    ----------
    reference, record : tuple of ndarray
        ``(A_j, v_j)`` of each record (:func:`record_average`).
    lines : ndarray of bool or int
        The lines counted.
    """
    (a0, v0), (a1, v1) = reference, record
    z = (np.abs(a1 - a0) ** 2 / (v0 + v1))[lines]
    if not z.size:
        raise ValueError('change_z: no line to count')
    return float((z.sum() - z.size) / math.sqrt(z.size))


def member_lines(period: int, n_lines: int, mesh_per_rev: float) -> np.ndarray:
    """The lines of a member's lattice counted by :func:`change_z`: orders ``j / period``
    within ``ORDERS``, no mesh harmonic (j a multiple of ``period``) and no harmonic of the
    input shaft (order ``1 / mesh_per_rev``).

    Parameters
    ----------
    period : int
        The member's period [mesh cycles].
    n_lines : int
        Lines of the period spectra.
    mesh_per_rev : float
        Mesh cycles per input-shaft revolution.
    """
    j = np.arange(n_lines)
    order = j / period
    keep = (order >= ORDERS[0]) & (order <= ORDERS[1]) & (j % period != 0)
    shaft = order * mesh_per_rev  # input-shaft harmonic number
    return keep & (np.abs(shaft - np.round(shaft)) * period / mesh_per_rev > 0.5)


def vector_case(
    case: de.Case, cache: Path | None = None, reference_s: tuple[float, float] = REFERENCE_S
) -> dict:
    """One case: the pipeline's detection and ``Z_m`` of every member (see the module text),
    against the reference record ``reference_s`` [s]."""
    gearset = de.load_gearset('dong2021')
    streams = de.case_streams(case, cache)
    speeds, samples, _ = streams[1]
    detected = de.run_case(case, cache, streams=streams)['detected']
    x = samples[:, 0, :].reshape(-1).astype(float)
    x = x - x.mean()
    stamps = (np.arange(len(speeds)) + 0.5) * de.BLOCK / de.FS
    k = kinematics(gearset, case.speed_rpm)
    mesh_per_rev = k.sun_teeth * k.ring_teeth / (k.sun_teeth + k.ring_teeth)
    phase = tsa.mesh_phase_from_speed(
        np.arange(x.size) / de.FS, stamps, rad_s_to_hz(np.asarray(speeds, float)), mesh_per_rev
    )
    lattice = tsa.fault_lattice(k.sun_teeth, k.planet_teeth, k.ring_teeth, k.n_planets)
    z = {}
    for m in MEMBERS:
        period = lattice.period // lattice.step[m]
        spectra, start, end = period_spectra(x, de.FS, phase, period)

        def record(span, spectra=spectra, start=start, end=end):
            return record_average(spectra[(start >= span[0]) & (end <= span[1])])

        lines = member_lines(period, spectra.shape[1], mesh_per_rev)
        z[m] = change_z(record(reference_s), record(RECORD_S), lines)
    return {'case': case, 'detected': detected, 'z': z}


def vector_lines(
    results: list[dict], z_limit: float = Z_LIMIT, reference_s: tuple = REFERENCE_S
) -> list[str]:
    """The report of :func:`vector_case` results; last, the summary line.

    Parameters
    ----------
    results : list of dict
        :func:`vector_case` of every case (healthy and faulty).
    z_limit : float
        The fixed limit of the second count: a faulty case whose largest ``Z_m`` exceeds it.
    reference_s : tuple of float
        The reference record the results were computed against [s] (for the heading).
    """
    healthy = [r for r in results if not r['case'].member]
    faulty = [r for r in results if r['case'].member and r['case'].severity >= 0.1]
    if not healthy or not faulty:
        raise ValueError('vector_lines: needs healthy runs and faulty cases of severity >= 0.1')

    def row(r):
        c = r['case']
        zs = ' '.join(f'{r["z"][m]:<+9.1f}' for m in MEMBERS)
        return f'{c.index:<4} {c.label:<8} {c.severity:<5g} {c.speed_rpm:<6g} {c.snr_db:<6g} ' + (
            f'{c.variant:<10} {zs}'
        )

    top = max(max(r['z'].values()) for r in healthy)
    head = 'case class    sev   rpm    snr_dB variant    ' + ' '.join(f'{m:<9}' for m in MEMBERS)
    lines = [
        f'vector change of the synchronous averages, reference {reference_s[0]:g}-'
        f'{reference_s[1]:g} s, record {RECORD_S[0]:g}-{RECORD_S[1]:g} s (Z: standard normal '
        'with no change)',
        f'healthy runs ({len(healthy)}), largest Z {top:+.1f}',
        head,
        *map(row, healthy),
        '',
        f'faulty cases, severity >= 0.1 ({len(faulty)}); reached: largest Z over the healthy '
        'largest',
        head + ' pipeline reached',
    ]
    reached = missed = over = missed_over = 0
    for r in faulty:
        best = max(r['z'].values())
        hit = best > top
        reached += hit
        missed += hit and not r['detected']
        over += best > z_limit
        missed_over += best > z_limit and not r['detected']
        lines.append(f'{row(r)} {"yes" if r["detected"] else "no":<8} {"yes" if hit else "no"}')
    misses = sum(not r['detected'] for r in faulty)
    lines.append(
        f'vector_change healthy_max {top:.1f} reached {reached} misses_reached {missed} '
        f'over_z{z_limit:g} {over} misses_over_z{z_limit:g} {missed_over} of {len(faulty)} '
        f'faults, {misses} misses'
    )
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    de.add_grid_arguments(ap)
    de.add_case_arguments(ap)
    ap.add_argument(
        '--variant', choices=de.VARIANTS, help='only the cases of this variant (healthy too)'
    )
    ap.add_argument(
        '--reference',
        type=float,
        nargs=2,
        default=REFERENCE_S,
        metavar=('START', 'END'),
        help='the reference record [s]; it must end before the onset',
    )
    args = ap.parse_args(argv)
    if not 0 <= args.reference[0] < args.reference[1] <= de.ONSET_S:
        ap.error(f'--reference must lie within 0-{de.ONSET_S:g} s, got {args.reference}')
    cases = de.grid_cases(args)
    if args.variant:
        cases = [c for c in cases if c.variant == args.variant]
    reference = tuple(args.reference)
    job = functools.partial(vector_case, cache=args.cache, reference_s=reference)
    results = de.map_cases(job, cases, args.workers)
    for line in vector_lines(results, reference_s=reference):
        print(line)
    return 0


if __name__ == '__main__':
    sys.exit(main())
