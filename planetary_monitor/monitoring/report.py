"""The report of a monitoring run, from its bag (ROS-free).

:func:`run_report` reads a bag of the suite's topics and draws one PNG: for every
constant-speed segment of the run, the measured spectrum (analysed channel) with the
predicted mesh-deflection spectrum on a twin axis and the characteristic frequencies
marked; and, below, the levels of every ``/diagnostics`` status over time, as the
comparison node published them. :func:`summarise_diagnostics` condenses the recorded
statuses for the final summary.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.dsp.spectrum import amplitude_spectrum
from planetary_monitor.gearbox.gearset import GearSet
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.io.bag_io import open_bag
from planetary_monitor.io.wire_format import (
    DIAGNOSTICS_TOPIC,
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
)
from planetary_monitor.monitoring import figures
from planetary_monitor.status import CheckStatus, Level
from planetary_monitor.units import rad_s_to_rpm

__all__ = ['RunData', 'load_run', 'run_report', 'summarise_diagnostics', 'speed_segments']


@dataclass
class RunData:
    """The decoded topics of a monitoring run's bag (:func:`load_run`).

    Attributes
    ----------
    start_s : float
        Bag time of the first message [s since the epoch].
    vibration : list of SampleBlock
        ``gearbox/vibration`` blocks [m/s^2].
    predicted : list of SampleBlock
        ``gearbox/predicted_mesh`` blocks [m].
    speeds : list of (float, float)
        ``(stamp [s], input speed [rpm])``.
    diagnostics : list of (float, list of CheckStatus)
        ``(bag time [s], statuses)`` per ``/diagnostics`` message.
    """

    start_s: float
    vibration: list[SampleBlock]
    predicted: list[SampleBlock]
    speeds: list[tuple[float, float]]
    diagnostics: list[tuple[float, list[CheckStatus]]]


def load_run(bag: str | Path) -> RunData:
    """Read the suite's topics of a bag (vibration, prediction and speed in any namespace,
    ``/diagnostics``); messages that break the wire format are skipped.

    Parameters
    ----------
    bag : str or Path
        The bag.

    Returns
    -------
    RunData
        Vibration, prediction, speed and diagnostics, in bag-time order.

    Raises
    ------
    BagError
        For a bag that cannot be read.
    """
    vib, pred, speeds, diags = [], [], [], []
    with open_bag(bag) as reader:
        start = reader.start_s or 0.0
        for topic, t_ns, obj in reader.decoded():
            name = topic.lstrip('/')
            if name.endswith(VIBRATION_TOPIC) and isinstance(obj, SampleBlock):
                vib.append(obj)
            elif name.endswith(PREDICTED_MESH_TOPIC) and isinstance(obj, SampleBlock):
                pred.append(obj)
            elif name.endswith(INPUT_SPEED_TOPIC) and hasattr(obj, 'speed_rad_s'):
                speeds.append((obj.stamp_s, rad_s_to_rpm(obj.speed_rad_s)))
            elif name == DIAGNOSTICS_TOPIC.lstrip('/') and isinstance(obj, tuple):
                diags.append((t_ns * 1e-9, obj[1]))
    return RunData(start, vib, pred, speeds, diags)


def speed_segments(
    speeds: list[tuple[float, float]], tolerance_rpm: float = 5.0, min_s: float = 4.0
) -> list[tuple[float, float, float]]:
    """Constant-speed stretches of a speed record, at least ``min_s`` long.

    A stretch runs while the speed stays within ``tolerance_rpm`` of its first sample.

    Parameters
    ----------
    speeds : list of (float, float)
        ``(stamp [s], speed [rpm])`` in time order.
    tolerance_rpm : float, optional
        Largest departure from the stretch's first speed [rpm].
    min_s : float, optional
        Shortest stretch kept [s].

    Returns
    -------
    list of (float, float, float)
        ``(start [s], end [s], speed [rpm])`` per stretch.
    """
    segments = []
    if not speeds:
        return segments
    t0, r0 = speeds[0]
    last = t0
    for t, r in speeds[1:]:
        if abs(r - r0) > tolerance_rpm:
            if last - t0 >= min_s:
                segments.append((t0, last, r0))
            t0, r0 = t, r
        last = t
    if last - t0 >= min_s:
        segments.append((t0, last, r0))
    return segments


def _segment_signal(blocks: list[SampleBlock], t0: float, t1: float, channel: int = 0):
    chosen = [b for b in blocks if b.stamp_s >= t0 and b.end_stamp_s <= t1]
    if not chosen:
        return None, None
    fs = chosen[0].sample_rate_hz
    chosen = [b for b in chosen if b.sample_rate_hz == fs]
    x = np.concatenate([b.samples[min(channel, b.n_channels - 1)] for b in chosen])
    return np.where(np.isfinite(x), x, 0.0), fs


def run_report(
    bag: str | Path,
    gearset: GearSet,
    out_png: str | Path,
    *,
    data: RunData | None = None,
    max_segments: int = 4,
) -> Path:
    """Draw the run report (see the module docstring) and write it as PNG.

    Each spectrum is taken over the second half of its segment (past the transient of the
    speed change), with the characteristic lines of the gear set at that speed and the
    latest predicted block within 2 % of that speed on the twin axis.

    Parameters
    ----------
    bag : str or Path
        The bag (read unless ``data`` is given).
    gearset : GearSet
        The gear set (characteristic frequencies).
    out_png : str or Path
        The PNG to write.
    data : RunData, optional
        The bag's topics, already read (:func:`load_run`).
    max_segments : int, optional
        Spectra drawn at most (the first constant-speed segments).

    Returns
    -------
    Path
        The PNG written.
    """
    data = data or load_run(bag)
    segments = speed_segments(data.speeds)[:max_segments]
    rows = max(1, len(segments)) + 1
    fig, axes = figures.new_figure(rows, 1, width=11.0, row_height=3.1)
    for i, (t0, t1, rpm) in enumerate(segments):
        ax = axes[i, 0]
        # the second half of the segment: past the transient of the speed change
        mid = t0 + 0.5 * (t1 - t0)
        x, fs = _segment_signal(data.vibration, mid, t1)
        if x is None or x.size < 1024:
            ax.set_title(f'{rpm:.0f} rpm: no vibration data')
            continue
        spec = amplitude_spectrum(x, fs, nperseg=min(x.size, int(2 * fs)))
        pred_spec = None
        pred = [
            b
            for b in data.predicted
            if b.stamp_s >= t0
            and math.isfinite(b.input_speed_rad_s)
            and abs(rad_s_to_rpm(b.input_speed_rad_s) - rpm) < 0.02 * rpm
        ]
        if pred:
            p = pred[-1]
            signal = np.sum(p.samples - p.samples.mean(axis=1, keepdims=True), axis=0)
            pred_spec = amplitude_spectrum(signal, p.sample_rate_hz, nperseg=p.n_samples)
        k = kinematics(gearset, rpm)
        lines = figures.characteristic_lines(k, shaft_lines=False)
        lines.update({f'f_m+{m} fault': k.mesh_hz + f for m, f in k.fault_hz.items()})
        figures.plot_spectrum(
            ax,
            spec,
            lines,
            predicted=pred_spec,
            max_x=min(fs / 2, 3.3 * k.mesh_hz),
            title=f'{rpm:.0f} rpm, {mid - data.start_s:.0f}-{t1 - data.start_s:.0f} s: '
            f'measured (blue, m/s²) and predicted (purple, m) spectra',
        )
    if not segments:
        axes[0, 0].set_title('no constant-speed segment long enough for a spectrum')
    names = sorted({s.name for _, st in data.diagnostics for s in st})
    times = [t - data.start_s for t, _ in data.diagnostics]
    if names:
        figures.plot_levels(
            axes[-1, 0],
            times,
            figures.level_series(data.diagnostics, names),
            title='/diagnostics levels over time (as published)',
        )
    else:
        axes[-1, 0].set_title('no /diagnostics recorded')
    return figures.save_figure(fig, out_png)


def summarise_diagnostics(diagnostics: list[tuple[float, list[CheckStatus]]]) -> dict[str, dict]:
    """Per status name: counts per level, the worst level, the first problem and the last
    message.

    Parameters
    ----------
    diagnostics : list of (float, list of CheckStatus)
        ``(time [s], statuses)`` in time order.

    Returns
    -------
    dict of str to dict
        Per name: ``counts`` (level name -> count), ``worst`` (:class:`Level`),
        ``first_problem_s`` (time of the first WARN or ERROR since the first entry [s], or
        None) and ``last_message``.
    """
    out: dict[str, dict] = defaultdict(
        lambda: {
            'counts': {lv.name: 0 for lv in Level},
            'worst': Level.OK,
            'first_problem_s': None,
            'last_message': '',
        }
    )
    t_start = diagnostics[0][0] if diagnostics else 0.0
    for t, statuses in diagnostics:
        for s in statuses:
            entry = out[s.name]
            entry['counts'][s.level.name] += 1
            entry['worst'] = Level.worst([entry['worst'], s.level])
            if s.level in (Level.WARN, Level.ERROR) and entry['first_problem_s'] is None:
                entry['first_problem_s'] = t - t_start
            entry['last_message'] = s.message
    return dict(out)
