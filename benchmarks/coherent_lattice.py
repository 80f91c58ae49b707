#!/usr/bin/env python3
"""Does one coherent long record reach the faults that the 4 s windows miss?

``detection_eval.py --lattice-integration`` averages the gear condition's per-window
fault-lattice rises over the 30 s that D allows: an *incoherent* integration, whose
deflection grows as the square root of the number of windows. A record of ``R`` seconds
resampled in one piece on the mesh phase integrated from the speed input is a *coherent*
one: the synchronous bins of :func:`~planetary_monitor.dsp.tsa.lattice_powers` gather the
power of a strictly P-periodic signature ``(R / 4 s)^2`` times, the noise bins ``R / 4 s``
times, so a fault line's ratio to the local noise grows as ``R`` (``10 log10(R / 4 s)`` dB:
7.0 dB for 20 s). That holds for a signature that stays the same, in phase and amplitude,
over the record, and for a phase that stays right to a fraction of a tooth over it: on the
virtual rig the speed input is the speed the rig ran each block at, so its integral is the
shaft angle (on a real machine, a speed input from an encoder or a tacho would give that;
one estimated from the vibration would not).

For every case of the detection evaluation's grid (``detection_eval.make_cases``: the same
rigs, runs and cache) and every record length ``R`` of ``--records`` it computes the
stage's lattice powers (:func:`record_lattice`: the pipeline's own resampling, 16 points
per mesh cycle, the input shaft's harmonics left out) of

- the baseline run's last ``R`` seconds (the reference ``G_0``, as the pipeline's frozen
  baseline), and
- every record of ``R`` seconds of the labelled run ending on a whole second,

and each member's rise ``10 log10(G / G_0)`` [dB]. *Healthy* values are the records of the
healthy runs and those of the faulty runs that end before the onset; a faulty case's value
is its record ending ``WITHIN_S`` after the onset (the last that D allows, all after the
onset for ``R`` up to 30 s): its own member's rise and the largest over the members. It
prints, per ``R``, the healthy spread, every faulty case of severity >= 0.1 with whether
the pipeline (``detection_eval.run_case``, default parameters) detected it, and how many
of the faulty cases stand above the largest healthy value (what a detector on that record
could find with no healthy record alarmed). Each member's lattice is also held to its own
healthy maximum (``members_above``: the members whose rise exceeds the largest healthy rise
of that member; the healthy case that holds each maximum and its SNR are printed), as a
detector grading each lattice on its own spread would; the line
``coherent_lattice_by_member`` before the last counts those. Last, one line

    coherent_lattice record_s R... healthy_max_db Y... above_healthy_max K...
        misses_above M... of N faults, P misses

(on one line; one value per record length).

Usage (the rig streams as ``detection_eval.py --cache``; the full grid takes about 10 min on
two cores without a cache)::

    .venv/bin/python benchmarks/coherent_lattice.py --seed-base 3000 --cache DIR
    .venv/bin/python benchmarks/coherent_lattice.py --split dev --records 4 20 --cache DIR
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
from planetary_monitor.units import rad_s_to_hz, rad_s_to_rpm  # noqa: E402

MEMBERS = ('sun', 'planet', 'ring')
#: Record lengths [s] examined by default: the pipeline's window, and two long records.
RECORDS_S = (4.0, 10.0, 20.0)


def record_lattice(
    speeds_rad_s: np.ndarray,
    samples: np.ndarray,
    start_s: float,
    end_s: float,
    gearset,
    samples_per_tooth: int = 16,
) -> dict[str, float]:
    r"""Lattice powers ``G_m`` of one record of a rig stream, resampled in one piece.

    The record is the blocks from ``start_s`` to ``end_s`` of the first channel, mean
    removed. Its mesh phase is the integral of the speed input,
    ``phi_m(t) = (Z_s Z_r / (Z_s + Z_r)) \int f_s dt``
    (:func:`~planetary_monitor.dsp.tsa.mesh_phase_from_speed`, the speed of each block at
    its middle), and ``G_m`` is :func:`~planetary_monitor.dsp.tsa.lattice_powers` over the
    stage's :func:`~planetary_monitor.dsp.tsa.fault_lattice`, the harmonics of the input
    shaft left out, as the pipeline's window does.

    Parameters
    ----------
    speeds_rad_s : ndarray, shape (n_blocks,)
        Input speed of each block [rad/s].
    samples : ndarray, shape (n_blocks, n_channels, block)
        The stream's samples [m/s^2].
    start_s, end_s : float
        The record [s from the stream's first sample]; rounded to whole blocks.
    gearset : GearSet
        The planetary gear set of the rig.
    samples_per_tooth : int
        Points per mesh cycle of the angular resampling.

    Returns
    -------
    dict
        ``{member: G_m}`` for sun, planet and ring.
    """
    block = samples.shape[-1]
    i0 = int(round(start_s * de.FS / block))
    i1 = int(round(end_s * de.FS / block))
    if not 0 <= i0 < i1 <= len(speeds_rad_s):
        raise ValueError(
            f'record_lattice: record {start_s:g}-{end_s:g} s is not within the stream '
            f'(0-{len(speeds_rad_s) * block / de.FS:g} s)'
        )
    x = samples[i0:i1, 0, :].reshape(-1)
    x = x - x.mean()
    speeds = np.asarray(speeds_rad_s[i0:i1], dtype=float)
    k = kinematics(gearset, float(rad_s_to_rpm(float(np.mean(speeds)))))
    mesh_per_rev = k.sun_teeth * k.ring_teeth / (k.sun_teeth + k.ring_teeth)
    stamps = (np.arange(speeds.size) + 0.5) * block / de.FS
    phase = tsa.mesh_phase_from_speed(
        np.arange(x.size) / de.FS, stamps, rad_s_to_hz(speeds), mesh_per_rev
    )
    lattice = tsa.fault_lattice(k.sun_teeth, k.planet_teeth, k.ring_teeth, k.n_planets)
    powers = tsa.lattice_powers(
        x,
        de.FS,
        phase,
        lattice,
        samples_per_tooth=samples_per_tooth,
        exclude_orders=(1.0 / mesh_per_rev,),
    )
    return {m: powers[m] for m in MEMBERS}


def coherent_case(case: de.Case, records_s=RECORDS_S, cache: Path | None = None) -> dict:
    """One case: the pipeline's detection (``detection_eval.run_case``) and, per record
    length, the end times [s] of the labelled run's records and their rises (records,
    members) [dB] against the baseline run's last record of that length. The case's two
    rig streams are read (or made) once, for both."""
    gearset = de.load_gearset('dong2021')
    streams = de.case_streams(case, cache)
    (b_speeds, b_samples, _), (speeds, samples, _) = streams
    base_s = len(b_speeds) * de.BLOCK / de.FS
    run_s = len(speeds) * de.BLOCK / de.FS
    detected = de.run_case(case, cache, streams=streams)['detected']
    out = {'case': case, 'detected': detected, 'records': {}}
    for r in records_s:
        ref = record_lattice(b_speeds, b_samples, base_s - r, base_s, gearset)
        ends = np.arange(math.ceil(r), math.floor(run_s) + 1, 1.0)
        rises = np.array(
            [
                [10.0 * math.log10(g[m] / ref[m]) for m in MEMBERS]
                for g in (record_lattice(speeds, samples, e - r, e, gearset) for e in ends)
            ]
        ).reshape(-1, len(MEMBERS))
        out['records'][float(r)] = (ends, rises)
    return out


def coherent_lines(results: list[dict]) -> list[str]:
    """The report of :func:`coherent_case` results (see the module text); last, the summary
    line ``coherent_lattice record_s ... healthy_max_db ... above_healthy_max ...
    misses_above ... of N faults, P misses``.

    Parameters
    ----------
    results : list of dict
        :func:`coherent_case` of every case (healthy and faulty).
    """
    if not results:
        raise ValueError('coherent_lines: no results')
    lengths = sorted(results[0]['records'])
    faulty = [r for r in results if r['case'].member and r['case'].severity >= 0.1]
    misses = [r for r in faulty if not r['detected']]
    lines, tops, above, above_miss = [], [], [], []
    member_tops, member_above, member_miss = [], [], []
    for length in lengths:
        healthy, owners = [], []
        for r in results:
            ends, rises = r['records'][length]
            keep = ends <= (de.ONSET_S if r['case'].member else np.inf)
            if keep.any():
                healthy.append(rises[keep])
                owners += [r['case']] * int(keep.sum())
        healthy = np.concatenate(healthy) if healthy else np.empty((0, len(MEMBERS)))
        med, p99, top = de.spread(np.max(healthy, axis=1))
        by_member = np.max(healthy, axis=0) if healthy.size else np.full(len(MEMBERS), math.nan)
        tops.append(top)
        member_tops.append(by_member)
        held = [owners[i] for i in np.argmax(healthy, axis=0)] if healthy.size else []
        lines += [
            f'record {length:g} s, coherent: healthy records (healthy runs; faulty runs '
            f'before the onset) {healthy.shape[0]}: max over members median {med:.2f} dB, '
            f'99th percentile {p99:.2f}, max {top:.2f}; max of each member '
            + ', '.join(
                f'{m} {v:.2f} (case {c.index}, {c.snr_db:g} dB)'
                for m, v, c in zip(MEMBERS, by_member, held)
            ),
            'case class    sev   rpm    snr_dB variant    pipeline own_db  max_db  above '
            'members_above',
        ]
        n_above = n_miss = m_above = m_miss = 0
        for r in faulty:
            c = r['case']
            ends, rises = r['records'][length]
            at = np.flatnonzero(np.isclose(ends, de.ONSET_S + de.WITHIN_S))
            row = rises[at[0]] if at.size else np.full(len(MEMBERS), math.nan)
            own, best = row[MEMBERS.index(c.member)], float(np.nanmax(row))
            hit = best > top
            n_above += hit
            n_miss += hit and not r['detected']
            over = [m for m, v, t in zip(MEMBERS, row, by_member) if v > t]
            m_above += bool(over)
            m_miss += bool(over) and not r['detected']
            lines.append(
                f'{c.index:<4} {c.label:<8} {c.severity:<5g} {c.speed_rpm:<6g} '
                f'{c.snr_db:<6g} {c.variant:<10} {"yes" if r["detected"] else "no":<8} '
                f'{own:<+7.2f} {best:<+7.2f} {"yes" if hit else "no":<5} '
                f'{",".join(over) or "-"}'
            )
        above.append(n_above)
        above_miss.append(n_miss)
        member_above.append(m_above)
        member_miss.append(m_miss)
        lines.append('')

    def join(values, fmt='{:g}'):
        return ' '.join(fmt.format(v) for v in values)

    lines.append(
        f'coherent_lattice_by_member record_s {join(lengths)} healthy_max_db '
        + ' '.join('/'.join(f'{v:.2f}' for v in t) for t in member_tops)
        + f' ({"/".join(MEMBERS)}) above_member_max {join(member_above)} misses_above '
        f'{join(member_miss)} of {len(faulty)} faults, {len(misses)} misses'
    )
    lines.append(
        f'coherent_lattice record_s {join(lengths)} healthy_max_db {join(tops, "{:.2f}")} '
        f'above_healthy_max {join(above)} misses_above {join(above_miss)} of '
        f'{len(faulty)} faults, {len(misses)} misses'
    )
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    de.add_grid_arguments(ap)
    de.add_case_arguments(ap)
    ap.add_argument('--records', type=float, nargs='+', default=list(RECORDS_S))
    args = ap.parse_args(argv)
    bad = [r for r in args.records if not 4.0 <= r <= de.BASELINE_S]
    if bad:
        ap.error(f'--records: lengths must lie in 4-{de.BASELINE_S:g} s, got {bad}')
    job = functools.partial(coherent_case, records_s=tuple(args.records), cache=args.cache)
    results = de.map_cases(job, de.grid_cases(args), args.workers)
    for line in coherent_lines(results):
        print(line)
    return 0


if __name__ == '__main__':
    sys.exit(main())
