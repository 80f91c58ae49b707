#!/usr/bin/env python3
"""Which shaft does the gear condition name on a fixed-axis pair with a broken tooth?

On the SpectraQuest pair (gear set ``spectraquest_gfd``, 32:80 teeth) the gear condition
averages the pinion over whole turns of the pinion and the gear over whole turns of the
gear, both over whole ``lcm(32, 80) = 160``-cycle periods (:func:`~planetary_monitor.dsp.
tsa.pair_averages`), and names the member from those two averages. This benchmark runs the
pipeline (default parameters but 16-revolution windows and an 8-window baseline, as the
rig's own configuration) on a synthetic pair signal (:func:`pair_blocks`: the mesh tone and
its second harmonic, both shaft-rate lines, white noise) in which one tooth of the gear
(``--member gear``) or of the pinion (``--member pinion``) meshes with a transient from
``BROKEN_FROM_S`` on, for each noise seed, and counts the alarmed windows after the onset
(those the gear condition itself grades WARN or ERROR, its ``raw_level``) by the member
the status names (``likely_member``): the faulty one (*right*), the other (*wrong*) or
``unlocalised``. It also counts what the
energy rule alone would have named (``energy_member``: the shaft whose average holds
``localisation_margin_db`` more of the added residual energy than the other), so that one
run shows the rule in force against the energy rule it extends.

Output: per case and seed one line, then per case one line

    pair_localisation member M alarmed N right R wrong W unlocalised U
        energy_right R0 energy_wrong W0 energy_unlocalised U0

(on one line; shares in % of the alarmed windows, pooled over the seeds) and the spread of
the faulty shaft's FM4 lead over the other's in those windows (``fm4_lead_db``: what
``fm4_margin_db`` must stay under), then the healthy runs' (three seeds) alarmed windows
(``healthy_alarmed``, which should be 0) and the spread of the gear's FM4 rise less the
pinion's on their compared windows (what ``fm4_margin_db`` must stand above).

Usage (about 1 min on two cores with the default 10 seeds; ``--amplitude`` and
``--noise-rms`` make the signal harder)::

    .venv/bin/python benchmarks/pair_localisation.py
    .venv/bin/python benchmarks/pair_localisation.py --seeds 0 1 2 --member pinion
    .venv/bin/python benchmarks/pair_localisation.py --noise-rms 0.2
"""

from __future__ import annotations

import argparse
import math
from collections import Counter
from collections.abc import Iterator

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.monitoring.config import short_name
from planetary_monitor.monitoring.pipeline import MonitoringPipeline, PipelineConfig
from planetary_monitor.status import Level
from planetary_monitor.units import rpm_to_rad_s

#: The GFD rig's nominal sampling rate [Hz], input speed [rpm] and the block length.
FS, RPM, BLOCK = 10_000.0, 1394.7, 1000
#: The teeth of the pair (pinion on the input shaft).
PINION_TEETH, GEAR_TEETH = 32, 80
#: Onset of the broken tooth [s] and the run's length [s].
BROKEN_FROM_S, SECONDS = 12.0, 30.0
#: Default amplitude of the broken tooth's transient (the mesh tone's is 1), noise RMS.
PULSE_AMPLITUDE, NOISE_RMS = 2.0, 0.1
MEMBERS = ('gear', 'pinion')
OUTCOMES = ('right', 'wrong', 'unlocalised')
ALARMED = (Level.WARN.name, Level.ERROR.name)


def pair_blocks(
    broken: str | None,
    seed: int,
    seconds: float = SECONDS,
    speed_error: float = 0.0,
    broken_from_s: float = BROKEN_FROM_S,
    amplitude: float = PULSE_AMPLITUDE,
    noise_rms: float = NOISE_RMS,
) -> Iterator[SampleBlock]:
    """The blocks of a synthetic 32/80 pair, the input shaft (pinion) at ``RPM``.

    ``x = sin(2 pi phi) + 0.3 sin(4 pi phi + 0.4) + 0.2 cos(2 pi phi / 32)
    + 0.1 cos(2 pi phi / 80) + A p(phi) + n``, ``phi = 32 f_1 t`` the mesh phase [cycles],
    ``p`` the broken tooth's transient, ``exp(-4 c) sin(6 pi phi)`` for ``c < 1`` with ``c``
    the mesh cycle within a turn of the broken tooth's shaft (``phi mod 80`` for the gear,
    ``phi mod 32`` for the pinion), from ``broken_from_s`` on; ``n`` white.

    Parameters
    ----------
    broken : str or None
        ``'gear'``, ``'pinion'``, or None (healthy).
    seed : int
        The noise's seed.
    seconds : float, optional
        The run's length [s].
    speed_error : float, optional
        The speed input reads ``RPM (1 + speed_error)`` (a nominal speed).
    broken_from_s : float, optional
        Onset of the broken tooth [s].
    amplitude : float, optional
        ``A`` (the mesh tone's amplitude is 1).
    noise_rms : float, optional
        The noise's RMS.

    Yields
    ------
    SampleBlock
        One channel ``a1``, ``BLOCK`` samples at ``FS``.
    """
    if broken not in (None, *MEMBERS):
        raise ValueError(f'broken must be None or one of {MEMBERS} (got {broken!r})')
    period = {'gear': GEAR_TEETH, 'pinion': PINION_TEETH}.get(broken, 1)
    header = float(rpm_to_rad_s(RPM * (1.0 + speed_error)))
    rng = np.random.default_rng(seed)
    f1 = RPM / 60.0
    for seq in range(int(seconds * FS / BLOCK)):
        t = (seq * BLOCK + np.arange(BLOCK)) / FS
        phi = PINION_TEETH * f1 * t
        x = np.sin(2 * math.pi * phi) + 0.3 * np.sin(2 * math.pi * 2 * phi + 0.4)
        x += 0.2 * np.cos(2 * math.pi * phi / PINION_TEETH)
        x += 0.1 * np.cos(2 * math.pi * phi / GEAR_TEETH)
        if broken is not None:
            cycle = np.mod(phi, period)
            pulse = np.where(cycle < 1.0, np.exp(-4.0 * cycle), 0.0) * np.sin(6 * math.pi * phi)
            x += np.where(t >= broken_from_s, amplitude, 0.0) * pulse
        x += noise_rms * rng.standard_normal(BLOCK)
        yield SampleBlock(t[0], FS, seq, header, ('a1',), x[None, :])


def pair_config(**overrides) -> PipelineConfig:
    """The rig's configuration: 16-revolution windows, an 8-window baseline.

    Parameters
    ----------
    **overrides
        Further :class:`PipelineConfig` fields.
    """
    return PipelineConfig(window_revs=16.0, baseline_windows=8, **overrides)


def run_pair(broken: str | None, seed: int, config: PipelineConfig | None = None, **kwargs):
    """The pipeline's results on :func:`pair_blocks`: ``(start_s, gear condition status,
    result)`` per window.

    Parameters
    ----------
    broken, seed
        As :func:`pair_blocks`.
    config : PipelineConfig, optional
        Default :func:`pair_config`.
    **kwargs
        Further arguments of :func:`pair_blocks`.
    """
    pipe = MonitoringPipeline(load_gearset('spectraquest_gfd'), config or pair_config())
    out = []
    for block in pair_blocks(broken, seed, **kwargs):
        for r in pipe.add_vibration(block):
            status = {short_name(s.name): s for s in r.statuses}['gear condition']
            out.append((r.start_s, status, r))
    return out


def alarmed_after(results, onset_s: float = BROKEN_FROM_S) -> list[dict]:
    """The status values of the windows that start at or after the onset and that the
    check itself graded WARN or ERROR (``raw_level``: a window the alarm holds at its level
    but graded OK names no member).

    Parameters
    ----------
    results : list
        :func:`run_pair`'s.
    onset_s : float, optional
        The onset [s].
    """
    out = []
    for start, s, _ in results:
        v = s.values_dict()
        if start >= onset_s and v.get('raw_level', s.level.name) in ALARMED:
            out.append(v)
    return out


def tally(values: list[dict], broken: str, key: str = 'likely_member') -> Counter:
    """``right`` / ``wrong`` / ``unlocalised`` counts of the statuses' ``key``.

    Parameters
    ----------
    values : list of dict
        :func:`alarmed_after`'s.
    broken : str
        The faulty member.
    key : str, optional
        ``'likely_member'`` (the rule in force) or ``'energy_member'`` (the energy rule).
    """
    out = Counter(dict.fromkeys(OUTCOMES, 0))
    for v in values:
        named = v.get(key, 'unlocalised')
        out['right' if named == broken else named if named == 'unlocalised' else 'wrong'] += 1
    return out


def fm4_leads(values: list[dict], member: str) -> np.ndarray:
    """``member``'s FM4 rise over the other shaft's, ``<member>_fm4_rise_db -
    <other>_fm4_rise_db`` [dB], of the statuses that report both.

    Parameters
    ----------
    values : list of dict
        Status values (:func:`alarmed_after`'s, or any compared window's).
    member : str
        ``'gear'`` or ``'pinion'``.
    """
    other = MEMBERS[1 - MEMBERS.index(member)]
    keys = (f'{member}_fm4_rise_db', f'{other}_fm4_rise_db')
    return np.array(
        [float(v[keys[0]]) - float(v[keys[1]]) for v in values if all(k in v for k in keys)]
    )


def _spread(k: np.ndarray) -> str:
    if not k.size:
        return 'n 0'
    return f'n {k.size} mean {k.mean():.2f} sd {k.std():.2f} min {k.min():.2f} max {k.max():.2f}'


def _shares(c: Counter, prefix: str = '') -> str:
    n = max(sum(c.values()), 1)
    return ' '.join(f'{prefix}{k} {100.0 * c[k] / n:.1f}' for k in OUTCOMES)


def main(argv=None) -> int:
    """Run the cases and print their figures.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--seeds', type=int, nargs='+', default=list(range(10)))
    p.add_argument('--member', choices=MEMBERS, nargs='+', default=list(MEMBERS))
    p.add_argument(
        '--amplitude', type=float, default=PULSE_AMPLITUDE, help='the transient (mesh tone 1)'
    )
    p.add_argument('--noise-rms', type=float, default=NOISE_RMS)
    a = p.parse_args(argv)
    signal = {'amplitude': a.amplitude, 'noise_rms': a.noise_rms}
    for member in a.member:
        pooled, pooled_energy, leads = Counter(), Counter(), []
        for seed in a.seeds:
            values = alarmed_after(run_pair(member, seed, **signal))
            leads.append(fm4_leads(values, member))
            now, energy = tally(values, member), tally(values, member, 'energy_member')
            pooled.update(now)
            pooled_energy.update(energy)
            print(
                f'member {member} seed {seed} alarmed {len(values)} '
                + ' '.join(f'{k} {now[k]}' for k in now)
                + ' '
                + ' '.join(f'energy_{k} {energy[k]}' for k in energy)
            )
        print(
            f'pair_localisation member {member} alarmed {sum(pooled.values())} '
            f'{_shares(pooled)} {_shares(pooled_energy, "energy_")}'
        )
        print(f'pair_localisation member {member} fm4_lead_db {_spread(np.concatenate(leads))}')
    healthy = [run_pair(None, seed, noise_rms=a.noise_rms) for seed in a.seeds[:3]]
    alarmed = sum(len(alarmed_after(r, 0.0)) for r in healthy)
    compared = [s.values_dict() for r in healthy for _, s, _ in r]  # those with FM4 rises
    print(f'pair_localisation healthy_alarmed {alarmed} (seeds {a.seeds[:3]})')
    print(f'pair_localisation healthy fm4_lead_db {_spread(fm4_leads(compared, "gear"))}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
