"""The bundled bags of ``bags/``: what the node suite publishes, made offline (ROS-free).

:func:`make_rig_bag` writes, for one scenario, exactly the topics the suite publishes:
``gearbox/vibration`` blocks from the virtual rig (as ``sensor_node`` does),
``gearbox/input_speed`` with every block, and ``gearbox/predicted_mesh`` blocks of the
healthy model's steady state at the current speed (as ``simulator_node`` does, here one
short block every ``predicted_every_s``). Data-quality events (a NaN burst, dropped
blocks, a sample-rate change) can be injected. :data:`SCENARIOS` lists the bundled set;
``scripts/make_bags.py`` writes them all, with fixed seeds, plus the real SpectraQuest
recordings through the importer.

To stay small (``bags/`` is under 20 MB) the bundled bags use one accelerometer channel at
6400 Hz, which covers three mesh harmonics up to 2500 rpm; the live suite defaults to
three channels at 25.6 kHz.

As ROS tools expect a recording: every stamp and bag time is a real epoch time, from a fixed
date (:data:`BUNDLED_START_S`, 2025-01-01 12:00 UTC), not 1970; the gearbox description
(:mod:`planetary_monitor.io.description`) is stored; :func:`add_diagnostics` adds the
``/diagnostics`` the comparison node publishes (``scripts/make_bags.py`` computes them with
the same pipeline, offline), so a Foxglove or PlotJuggler user sees the verdicts too.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.model import build_model
from planetary_monitor.io.bag_io import BagWriter, open_bag
from planetary_monitor.io.description import GearboxDescription
from planetary_monitor.io.wire_format import (
    DIAGNOSTICS_TOPIC,
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
)
from planetary_monitor.sources import PeriodicResponseSource
from planetary_monitor.sources.prediction import compute_response
from planetary_monitor.sources.virtual_rig import VirtualRig
from planetary_monitor.units import rad_s_to_rpm, rpm_to_rad_s

__all__ = [
    'BUNDLED_START_S',
    'GFD_PIPELINE',
    'add_diagnostics',
    'Scenario',
    'SCENARIOS',
    'make_rig_bag',
    'GFD_RECORDINGS',
    'GFD_REFERENCE_CYCLES_PER_SAMPLE',
    'GFD_NOMINAL_RATE_HZ',
]

#: Start of every bundled bag: 2025-01-01T12:00:00Z [s since the epoch].
BUNDLED_START_S = 1_735_732_800.0
#: Monitoring parameters stored with the SpectraQuest bags: windows of 16 input-shaft
#: revolutions (the recordings are short; orders are exact whatever the true rate), and the
#: channels declared uncalibrated (``severity_calibrated`` false: their units and sample rate
#: are not documented, so an ISO 20816 velocity in mm/s means nothing there and vibration
#: severity reports not evaluated).
GFD_PIPELINE = {'window_revs': 16.0, 'severity_calibrated': False}
#: Input-shaft frequency of the SpectraQuest recordings in cycles per sample (their README).
GFD_REFERENCE_CYCLES_PER_SAMPLE = 0.0023245
#: Nominal sample rate given to them (the real one is not documented; orders are exact).
GFD_NOMINAL_RATE_HZ = 10000.0
GFD_RECORDINGS = {'gfd_healthy': 'h30hz0.csv.gz', 'gfd_broken_tooth': 'b30hz0.csv.gz'}


@dataclass(frozen=True)
class Scenario:
    """One bundled rig bag.

    Attributes
    ----------
    name : str
        The bag's directory name under ``bags/``.
    profile : str
        Speed profile of the virtual rig (:class:`~planetary_monitor.sources.rig_parts.
        SpeedProfile` spec: ``'constant:1500'``, ``'ramp:1000:3000:20'`` [rpm, s]).
    seconds : float
        Length of the recording [s].
    fault : str, optional
        Seeded fault (:func:`~planetary_monitor.sources.rig_parts.parse_faults` spec, e.g.
        ``'sun:0.3@12'``: member, severity, start time [s]); empty for a healthy gearbox.
    seed : int, optional
        Seed of the rig's random parts (noise, jitter), so the bag is reproducible.
    quality : tuple of (str, float), optional
        Data-quality events as ``(kind, time_s)``: ``nan`` (a 50 ms NaN burst), ``drop``
        (three blocks not published) or ``rate`` (the sample rate changes to 5120 Hz from
        then on).
    description : str, optional
        One line for docs/bags.md.
    """

    name: str
    profile: str
    seconds: float
    fault: str = ''
    seed: int = 0
    quality: tuple[tuple[str, float], ...] = field(default=())
    description: str = ''


SCENARIOS = (
    Scenario('healthy_1500rpm', 'constant:1500', 20.0, seed=11, description='healthy, 1500 rpm'),
    Scenario('healthy_2000rpm', 'constant:2000', 20.0, seed=12, description='healthy, 2000 rpm'),
    Scenario('healthy_2500rpm', 'constant:2500', 20.0, seed=13, description='healthy, 2500 rpm'),
    Scenario(
        'ramp_1000_3000rpm',
        'ramp:1000:3000:20',
        20.0,
        seed=14,
        description='healthy, speed ramp 1000 -> 3000 rpm over 20 s',
    ),
    Scenario(
        'sun_fault_1500rpm',
        'constant:1500',
        24.0,
        'sun:0.3@12',
        seed=15,
        description='sun-tooth fault (30 % stiffness loss) from 12 s, 1500 rpm',
    ),
    Scenario(
        'planet_fault_1500rpm',
        'constant:1500',
        24.0,
        'planet:0.3@12',
        seed=16,
        description='planet-tooth fault (30 %) from 12 s, 1500 rpm',
    ),
    Scenario(
        'ring_fault_1500rpm',
        'constant:1500',
        24.0,
        'ring:0.3@12',
        seed=17,
        description='ring-tooth fault (30 %) from 12 s, 1500 rpm',
    ),
    Scenario(
        'data_quality_1500rpm',
        'constant:1500',
        24.0,
        seed=18,
        quality=(('nan', 9.0), ('drop', 13.0), ('rate', 18.0)),
        description='healthy, with a NaN burst at 9 s, 3 dropped blocks at 13 s, '
        'a sample-rate change 6400 -> 5120 Hz at 18 s',
    ),
)


def make_rig_bag(
    path: str | Path,
    scenario: Scenario,
    *,
    gearset: str = 'dong2021',
    sample_rate_hz: float = 6400.0,
    channels: tuple[str, ...] = ('accel_x',),
    block_s: float = 0.1,
    predicted_every_s: float = 2.0,
    predicted_block_s: float = 0.125,
    storage: str = 'mcap',
    overwrite: bool = False,
    start_s: float | None = None,
) -> dict:
    """Write one scenario's bag of the virtual rig: vibration, input speed, predicted mesh.

    Every ``block_s`` a vibration block (bag time: its end, the receive time of a live
    recording) and the input speed at its middle; every ``predicted_every_s`` a block of
    the healthy model's steady-state mesh deflection at the current speed.

    Parameters
    ----------
    path : str or Path
        The bag directory to write.
    scenario : Scenario
        What to record.
    gearset : str, optional
        Gear set name or YAML path (:func:`~planetary_monitor.gearbox.gearset.load_gearset`).
    sample_rate_hz : float, optional
        Vibration sampling rate [Hz].
    channels : tuple of str, optional
        Accelerometer channel names.
    block_s : float, optional
        Length of a vibration block [s].
    predicted_every_s : float, optional
        Interval between predicted-mesh blocks [s].
    predicted_block_s : float, optional
        Length of a predicted-mesh block [s].
    storage : {'mcap', 'sqlite3'}, optional
        Bag storage.
    overwrite : bool, optional
        Replace an existing bag at ``path``.
    start_s : float, optional
        Time of the first sample [s since the epoch] (default :data:`BUNDLED_START_S`).

    Returns
    -------
    dict of str to int
        Messages written per topic.

    Raises
    ------
    BagError
        If the bag cannot be written (see :class:`~planetary_monitor.io.bag_io.BagWriter`).
    """
    start_s = BUNDLED_START_S if start_s is None else float(start_s)
    gs = load_gearset(gearset)
    rig = VirtualRig(
        gs,
        profile=scenario.profile,
        sample_rate_hz=sample_rate_hz,
        channels=channels,
        fault=scenario.fault,
        seed=scenario.seed,
    )
    healthy = build_model(gs)
    events = dict(scenario.quality)
    counts = {VIBRATION_TOPIC: 0, INPUT_SPEED_TOPIC: 0, PREDICTED_MESH_TOPIC: 0}
    fs = sample_rate_hz
    t = 0.0
    seq = 0
    pred_seq = 0
    next_prediction = 0.0
    dropped = 0
    with BagWriter(path, storage=storage, overwrite=overwrite) as writer:
        writer.write_description(
            GearboxDescription.for_loaded(gs, channels=channels), _ns(start_s)
        )
        while t < scenario.seconds - 1e-9:
            if 'rate' in events and t >= events['rate'] and fs == sample_rate_hz:
                fs = 5120.0
                rig = rig.at_sample_rate(fs, scenario.seed + 1000)
            n = int(round(block_s * fs))
            chunk = rig.read(n)
            samples = np.array(chunk.samples)
            if 'nan' in events and t <= events['nan'] < t + block_s:
                samples[:, : int(0.05 * fs)] = np.nan
            speed = chunk.speed_rad_s
            stamp = start_s + t
            stamp_ns = _ns(stamp)
            if 'drop' in events and events['drop'] <= t and dropped < 3:
                dropped += 1  # published by nobody: a gap
            else:
                block = SampleBlock(stamp, fs, seq, speed, tuple(channels), samples)
                writer.write_speed(
                    INPUT_SPEED_TOPIC, stamp + 0.5 * n / fs, speed, receive_time_ns=stamp_ns
                )
                writer.write_block(
                    VIBRATION_TOPIC, block, receive_time_ns=stamp_ns + int(block_s * 1e9)
                )
                counts[VIBRATION_TOPIC] += 1
                counts[INPUT_SPEED_TOPIC] += 1
            if t >= next_prediction - 1e-9:
                rpm = rad_s_to_rpm(speed)
                response = compute_response(healthy, rpm)
                source = PeriodicResponseSource(fs, response)
                m = int(round(predicted_block_s * fs))
                pred = SampleBlock(
                    stamp,
                    fs,
                    pred_seq,
                    float(rpm_to_rad_s(rpm)),
                    source.channels,
                    source.read(m).samples,
                )
                writer.write_block(PREDICTED_MESH_TOPIC, pred, receive_time_ns=stamp_ns + 1000)
                counts[PREDICTED_MESH_TOPIC] += 1
                pred_seq += 1
                next_prediction += predicted_every_s
            seq += 1
            t = round(t + n / fs, 9)
    return counts


def _ns(stamp_s: float) -> int:
    return int(round(stamp_s * 1e9))


def add_diagnostics(
    source: str | Path,
    path: str | Path,
    timeline: Iterable[tuple[float, list]],
    *,
    topic: str = DIAGNOSTICS_TOPIC,
    storage: str = 'mcap',
    overwrite: bool = False,
) -> int:
    """Copy the bag ``source`` to ``path`` with ``/diagnostics`` added.

    Every message of ``source`` is copied raw, with its topic's offered QoS, and the
    gearbox description is kept; each timeline entry becomes one ``DiagnosticArray``, bag
    time = its stamp, merged in time order.

    Parameters
    ----------
    source : str or Path
        The bag to copy.
    path : str or Path
        The new bag.
    timeline : iterable of (float, list of CheckStatus)
        ``(stamp_s [s], statuses)`` in time order, as the comparison node publishes them
        (e.g. the ``timeline`` of an offline analysis of ``source``).
    topic : str, optional
        The diagnostics topic.
    storage : {'mcap', 'sqlite3'}, optional
        Storage of the new bag.
    overwrite : bool, optional
        Replace an existing bag at ``path``.

    Returns
    -------
    int
        The number of diagnostics messages written.

    Raises
    ------
    BagError
        If ``source`` cannot be read or ``path`` cannot be written.
    """
    entries = [(_ns(t), statuses) for t, statuses in timeline]
    with open_bag(source) as reader, BagWriter(path, storage=storage, overwrite=overwrite) as out:
        for name, info in reader.topics().items():
            offered = [(q.reliability, q.durability, q.depth) for q in info.qos]
            out.add_topic(name, info.msgtype, offered=offered or None)
        description = reader.description()
        if description is not None:
            out.set_description_metadata(description)
        stored = ((m.timestamp_ns, 0, m) for m in reader.messages())
        added = ((t_ns, 1, statuses) for t_ns, statuses in entries)
        for t_ns, kind, item in heapq.merge(stored, added, key=lambda e: (e[0], e[1])):
            if kind == 0:
                out.write_raw(item.topic, item.msgtype, t_ns, item.raw)
            else:
                out.write_diagnostics(topic, t_ns / 1e9, item, receive_time_ns=t_ns)
    return len(entries)
