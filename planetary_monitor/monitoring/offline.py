"""Offline analysis of a bag through the very pipeline the live comparison node runs (ROS-free).

:func:`analyze_bag` reads a bag (``bag_io``), feeds every decoded message in bag-time
order to one :class:`~planetary_monitor.monitoring.pipeline.MonitoringPipeline` exactly as
``spectral_comparison_node`` does (vibration, predicted mesh, speed; a message that breaks
the wire format goes to ``pipeline.reject``), with the bag's receive time as the
receiver's clock, and collects the analysis windows and a 1 Hz diagnostics timeline
(what the node would publish). :func:`write_outputs` writes the timeline (JSON, CSV), the
figures and a Markdown report.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planetary_monitor.blocks import SampleBlock, SpeedSample
from planetary_monitor.dsp.spectrum import spectrogram
from planetary_monitor.gearbox.gearset import GearSet
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.io.bag_io import DecodeError, open_bag
from planetary_monitor.io.wire_format import (
    INPUT_SPEED_TOPIC,
    PREDICTED_MESH_TOPIC,
    VIBRATION_TOPIC,
)
from planetary_monitor.monitoring import figures
from planetary_monitor.monitoring.config import WINDOW_CHECK_NAMES
from planetary_monitor.monitoring.pipeline import (
    CHECK_NAMES,
    Baseline,
    MonitoringPipeline,
    PipelineConfig,
    WindowResult,
    check_name,
)
from planetary_monitor.monitoring.trend import trend_values
from planetary_monitor.status import CheckStatus, Level
from planetary_monitor.units import rad_s_to_rpm

__all__ = ['OfflineResult', 'analyze_bag', 'write_outputs', 'exit_code_for', 'EXIT_CODES']

#: Exit status of ``analyze-bag`` by worst level (2 is kept for usage and input errors).
EXIT_CODES = {Level.OK: 0, Level.WARN: 10, Level.STALE: 11, Level.ERROR: 12}

_INPUT_TOPICS = {
    'input vibration': VIBRATION_TOPIC,
    'input speed': INPUT_SPEED_TOPIC,
    'input prediction': PREDICTED_MESH_TOPIC,
}


def _short(topic: str) -> str:
    return topic.lstrip('/')


@dataclass
class OfflineResult:
    """What one bag gave: windows, the 1 Hz timeline, and the context to report it.

    Attributes
    ----------
    bag : str
        The bag's path.
    gearset : GearSet
        The gear set analysed with.
    config : PipelineConfig
        The pipeline configuration.
    windows : list of WindowResult
        Every analysis window, in time order.
    timeline : list of (float, list of CheckStatus)
        ``(time [s], statuses)`` at ``publish_rate_hz``: what the comparison node would
        publish on ``/diagnostics``.
    topics_present : set of str
        The bag's topics (without the leading ``/``).
    speeds : list of (float, float)
        ``(stamp [s], input speed [rpm])`` of every speed message.
    vibration : list of (float, float, ndarray)
        ``(first sample [s], sample rate [Hz], samples of the analysed channel [m/s^2])``
        per block (empty with ``keep_signal=False``).
    decode_errors : int
        Messages that broke the wire format.
    baseline : Baseline or None
        The baseline at the end (given, or learned from the bag).
    start_s : float
        Bag time of the first message [s since the epoch].
    """

    bag: str
    gearset: GearSet
    config: PipelineConfig
    windows: list[WindowResult]
    timeline: list[tuple[float, list[CheckStatus]]]
    topics_present: set[str]
    speeds: list[tuple[float, float]] = field(default_factory=list)
    vibration: list[tuple[float, float, np.ndarray]] = field(default_factory=list)
    decode_errors: int = 0
    baseline: Baseline | None = None
    start_s: float = 0.0

    def evaluated_checks(self) -> list[str]:
        """Check names that count for the verdict: the window checks, and the staleness
        of inputs whose topic is in the bag."""
        names = [check_name(n, self.config.namespace) for n in WINDOW_CHECK_NAMES]
        for short, topic in _INPUT_TOPICS.items():
            if _short(topic) in self.topics_present:
                names.append(check_name(short, self.config.namespace))
        return names

    def levels(self, name: str) -> list[Level]:
        """Levels of one check per analysis window (staleness at each window's end).

        Parameters
        ----------
        name : str
            The published status name (:func:`~planetary_monitor.monitoring.config.check_name`).

        Returns
        -------
        list of Level
            One per window that has the check (empty for an unknown name).
        """
        return [lv for lv in self._window_levels().get(name, [])]

    def window_statuses(self) -> list[tuple[WindowResult, list[CheckStatus]]]:
        """Per analysis window, the statuses that judge it: the window checks, then the
        input staleness checks as the 1 Hz timeline gave them at or after the window end."""
        out = []
        ticks = iter(self.timeline)
        current = None
        for w in self.windows:
            statuses = list(w.statuses)
            for t, tick in ticks:
                current = tick
                if t >= w.end_s:
                    break
            if current is not None:
                statuses += [s for s in current if s.name.split(': ', 1)[1] in _INPUT_TOPICS]
            out.append((w, statuses))
        return out

    def _window_levels(self) -> dict[str, list[Level]]:
        out: dict[str, list[Level]] = {}
        for _, statuses in self.window_statuses():
            for s in statuses:
                out.setdefault(s.name, []).append(s.level)
        return out

    def worst_levels(self) -> dict[str, Level]:
        """The worst level of every check over the windows (STALE for a check never seen).

        Returns
        -------
        dict of str to Level
            Full check name -> worst level (ERROR > STALE > WARN > OK).
        """
        table = self._window_levels()
        return {
            name: Level.worst(table.get(name, [])) if table.get(name) else Level.STALE
            for name in [check_name(n, self.config.namespace) for n in CHECK_NAMES]
        }

    def worst_level(self) -> Level:
        """The verdict: the worst level of the evaluated checks (STALE without windows).

        Returns
        -------
        Level
            The bag's worst level.
        """
        worst = self.worst_levels()
        return (
            Level.worst([worst[n] for n in self.evaluated_checks()])
            if self.windows
            else Level.STALE
        )

    def to_json(self) -> dict:
        """The summary ``analyze-bag --json`` prints.

        Returns
        -------
        dict
            ``bag``, ``gearset``, ``windows``, ``worst_level``, ``decode_errors`` and
            ``checks`` (per check: ``name``, ``worst_level``, ``levels`` per window,
            ``evaluated``).
        """
        table = self._window_levels()
        worst = self.worst_levels()
        checks = []
        for name in [check_name(n, self.config.namespace) for n in CHECK_NAMES]:
            checks.append(
                {
                    'name': name,
                    'worst_level': worst[name].name,
                    'levels': [lv.name for lv in table.get(name, [])],
                    'evaluated': name in self.evaluated_checks(),
                }
            )
        return {
            'bag': self.bag,
            'gearset': self.gearset.name,
            'windows': len(self.windows),
            'worst_level': self.worst_level().name,
            'decode_errors': self.decode_errors,
            'checks': checks,
        }


def analyze_bag(
    bag_path: str | Path,
    gearset: GearSet,
    config: PipelineConfig | None = None,
    baseline: Baseline | None = None,
    *,
    joint: str = 'input_shaft',
    publish_rate_hz: float = 1.0,
    progress: Callable | None = None,
    keep_signal: bool = True,
    keep_spectra: bool = True,
) -> OfflineResult:
    """Run the monitoring pipeline over a bag (see the module docstring).

    Parameters
    ----------
    bag_path : str or Path
        The bag.
    gearset : GearSet
        The gear set monitored.
    config : PipelineConfig, optional
        Pipeline parameters (default the defaults).
    baseline : Baseline, optional
        The healthy reference; without one it is learned from the bag's first windows.
    joint : str, optional
        The joint carrying the input speed (parameter ``input_joint``).
    publish_rate_hz : float, optional
        Rate of the diagnostics timeline [Hz] (the node's ``publish_rate_hz``).
    progress : callable, optional
        A wrapper for the message iterator (e.g. a tqdm factory
        ``lambda it: tqdm(it, total=len(it))``).
    keep_signal : bool, optional
        Keep the analysed channel's samples (for the spectrogram); False keeps none.
    keep_spectra : bool, optional
        Keep every window's spectrum; False keeps the representative window's only (the
        one the spectrum figure shows): memory then grows with the number of windows, not
        with the samples (the fleet analysis runs so).

    Returns
    -------
    OfflineResult
        Windows, timeline and context.

    Raises
    ------
    BagError
        For a bag that cannot be read or has no vibration topic.
    """
    config = config or PipelineConfig()
    pipe = MonitoringPipeline(gearset, config, baseline)
    pipe.keep_windows = -1
    timeline: list[tuple[float, list[CheckStatus]]] = []
    speeds: list[tuple[float, float]] = []
    signal_parts: list[tuple[float, float, np.ndarray]] = []
    decode_errors = 0
    period = 1.0 / publish_rate_hz
    with open_bag(bag_path, require=(VIBRATION_TOPIC,)) as reader:
        present = {_short(t) for t in reader.topics()}
        wanted = [
            t
            for t in (VIBRATION_TOPIC, PREDICTED_MESH_TOPIC, INPUT_SPEED_TOPIC)
            if _short(t) in present
        ]
        messages = reader.decoded(wanted, joint=joint)
        if progress is not None:
            messages = progress(messages)
        start = reader.start_s or 0.0
        thinned, representative = 0, None
        next_tick = start + period
        for topic, t_ns, obj in messages:
            t = t_ns * 1e-9
            while next_tick <= t:
                timeline.append((next_tick, pipe.statuses(next_tick)))
                next_tick += period
            name = _short(topic)
            if isinstance(obj, DecodeError):
                decode_errors += 1
                pipe.reject(t, f'{name}: {obj.reason}')
            elif name == _short(VIBRATION_TOPIC) and isinstance(obj, SampleBlock):
                pipe.add_vibration(obj, received_s=t)
                if not keep_spectra and len(pipe.windows) > thinned:
                    representative = _thin_spectra(pipe.windows, thinned, representative)
                    thinned = len(pipe.windows)
                if keep_signal:
                    idx = (
                        obj.channels.index(config.channel) if config.channel in obj.channels else 0
                    )
                    signal_parts.append(
                        (obj.stamp_s, obj.sample_rate_hz, np.asarray(obj.samples[idx]))
                    )
            elif name == _short(PREDICTED_MESH_TOPIC) and isinstance(obj, SampleBlock):
                pipe.add_predicted(obj, received_s=t)
            elif isinstance(obj, SpeedSample):
                pipe.add_speed(obj.stamp_s, obj.speed_rad_s, received_s=t)
                speeds.append((obj.stamp_s, rad_s_to_rpm(obj.speed_rad_s)))
        end = (reader.end_ns or 0) * 1e-9
        while next_tick <= end + period:
            timeline.append((next_tick, pipe.statuses(next_tick)))
            next_tick += period
    return OfflineResult(
        str(bag_path),
        gearset,
        config,
        pipe.windows,
        timeline,
        present,
        speeds,
        signal_parts,
        decode_errors,
        pipe.baseline,
        start,
    )


def _representative_key(w: WindowResult) -> tuple:
    """The spectrum figure shows the worst sideband window, the latest of equals."""
    return (w.level('sideband fault').severity_order, w.start_s)


def _thin_spectra(windows: list[WindowResult], first_new: int, best: int | None) -> int | None:
    """Drop the spectra of windows[first_new:] and of the former representative window,
    except the (new) representative one; returns its index."""
    for i in range(first_new, len(windows)):
        w = windows[i]
        if w.spectrum is None:
            continue
        if best is None or _representative_key(w) >= _representative_key(windows[best]):
            if best is not None:
                windows[best] = dataclasses.replace(windows[best], spectrum=None)
            best = i
        else:
            windows[i] = dataclasses.replace(w, spectrum=None)
    return best


def exit_code_for(level: Level) -> int:
    """The exit status of ``analyze-bag`` for a worst level (:data:`EXIT_CODES`).

    Parameters
    ----------
    level : Level, int, bytes or str
        The worst level (anything :meth:`Level.parse` takes).

    Returns
    -------
    int
        0 OK, 10 WARN, 11 STALE, 12 ERROR.
    """
    return EXIT_CODES[Level.parse(level)]


# --------------------------------------------------------------------------- outputs
def write_outputs(result: OfflineResult, out_dir: str | Path) -> dict[str, Path]:
    """Timeline (JSON, CSV), figures (PNG) and a Markdown report under ``out_dir``.

    Parameters
    ----------
    result : OfflineResult
        The analysis.
    out_dir : str or Path
        The output folder (created).

    Returns
    -------
    dict of str to Path
        ``timeline_json`` (diagnostics.json), ``timeline_csv``, ``indicators_csv``,
        ``report`` (report.md) and the figures written (``levels_png``, ``spectrum_png``,
        ``spectrogram_png``, ... where there is data for them).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    paths['timeline_json'] = out / 'diagnostics.json'
    paths['timeline_json'].write_text(
        json.dumps(
            {
                'summary': result.to_json(),
                'timeline': [
                    {'time_s': t, 'statuses': [_status_dict(s) for s in statuses]}
                    for t, statuses in result.timeline
                ],
                'windows': [
                    {
                        'start_s': w.start_s,
                        'end_s': w.end_s,
                        'speed_rpm': _num(w.speed_rpm),
                        'axis': w.axis,
                        'statuses': [_status_dict(s) for s in w.statuses],
                        'indicators': {k: _num(v) for k, v in w.indicators.items()},
                    }
                    for w in result.windows
                ],
            },
            indent=1,
        )
        + '\n'
    )
    paths['timeline_csv'] = out / 'diagnostics.csv'
    with paths['timeline_csv'].open('w', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(['time_s', 'check', 'level', 'message'])
        for t, statuses in result.timeline:
            for s in statuses:
                writer.writerow([f'{t:.3f}', s.name, s.level.name, s.message])
    trend = [trend_values(w) for w in result.windows]
    keys = list(dict.fromkeys(k for row in trend for k in row))
    paths['indicators_csv'] = out / 'indicators.csv'
    with paths['indicators_csv'].open('w', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(keys)
        for row in trend:
            writer.writerow([f'{row[k]:.6g}' if k in row else '' for k in keys])
    paths.update(_figures(result, out))
    if trend:
        paths.update(_trend_figure(result, trend, out))
    paths['report'] = out / 'report.md'
    paths['report'].write_text(_markdown(result, paths))
    return paths


def _num(v):
    return v if isinstance(v, (int, float)) and math.isfinite(v) else None


def _status_dict(s: CheckStatus) -> dict:
    return {
        'name': s.name,
        'level': s.level.name,
        'message': s.message,
        'hardware_id': s.hardware_id,
        'values': dict(s.values),
    }


def _figures(result: OfflineResult, out: Path) -> dict[str, Path]:
    paths = {}
    t0 = result.start_s
    # levels over time
    names = [check_name(n, result.config.namespace) for n in CHECK_NAMES]
    times = [t - t0 for t, _ in result.timeline]
    fig, ax = figures.new_figure(1, 1, row_height=3.0)
    figures.plot_levels(ax[0, 0], times, figures.level_series(result.timeline, names))
    ax[0, 0].set_xlabel('bag time (s)')
    paths['levels_png'] = figures.save_figure(fig, out / 'levels.png')
    # spectrum of the representative window: the worst sideband window, else the last
    windows = [w for w in result.windows if w.spectrum is not None]
    if windows:
        w = max(windows, key=_representative_key)
        k = kinematics(result.gearset, w.speed_rpm)
        lines = (
            figures.characteristic_lines(k, shaft_lines=False)
            if result.gearset.is_planetary
            else {f'{h} f_m': h * k.mesh_hz for h in (1, 2, 3)}
        )
        member = w.statuses[2].values_dict().get('likely_member', 'none')
        if member in k.fault_hz:  # the flagged member's first sidebands
            f = k.fault_hz[member]
            lines.update({f'f_m-{member}': k.mesh_hz - f, f'f_m+{member}': k.mesh_hz + f})
        if w.axis == 'order':
            lines = {n: f / k.input_hz for n, f in lines.items()}
        fig, ax = figures.new_figure(1, 1, row_height=4.0)
        figures.plot_spectrum(
            ax[0, 0],
            w.spectrum,
            lines,
            max_x=min(
                w.spectrum.frequency_hz[-1],
                3.5 * (k.mesh_hz if w.axis == 'hz' else k.mesh_hz / k.input_hz),
            ),
            title=f'window {w.start_s - t0:.1f}-{w.end_s - t0:.1f} s at {w.speed_rpm:.0f} rpm '
            f'(sideband check {w.level("sideband fault").name})',
        )
        paths['spectrum_png'] = figures.save_figure(fig, out / 'spectrum.png')
    # spectrogram of the analysed channel against speed
    if result.vibration:
        fs = result.vibration[0][1]
        same = [x for _, f, x in result.vibration if f == fs]
        x = np.concatenate(same)
        x = np.where(np.isfinite(x), x, 0.0)
        nperseg = int(min(max(256, 2 ** round(math.log2(fs / 2))), max(256, x.size // 8)))
        ts, fr, val = spectrogram(x - x.mean(), fs, nperseg=nperseg, overlap=0.5)
        fig, ax = figures.new_figure(1, 1, row_height=4.0)
        speed = None
        if result.speeds:
            st, rpm = np.array(result.speeds).T
            speed = (st - result.vibration[0][0], rpm)
        mesh_per_rpm = kinematics(result.gearset, 1.0).mesh_hz  # f_m is linear in n
        figures.plot_spectrogram(
            ax[0, 0],
            ts,
            fr,
            val,
            speed=speed,
            mesh_hz_per_rpm=mesh_per_rpm,
            max_hz=min(
                fs / 2,
                4 * mesh_per_rpm * (max(r for _, r in result.speeds) if result.speeds else 3000.0),
            ),
            title='spectrogram of the analysed channel, mesh frequency from the speed input',
        )
        paths['spectrogram_png'] = figures.save_figure(fig, out / 'spectrogram.png')
    return paths


def _trend_figure(result: OfflineResult, trend: list[dict], out: Path) -> dict[str, Path]:
    """The condition indicators over time (the records of ``gearbox/indicators``)."""
    t = [row['window_end_s'] - result.start_s for row in trend]

    def series(names):
        return {n: [row.get(n, math.nan) for row in trend] for n in names}

    shafts = list(
        dict.fromkeys(k[: -len('_fm4')] for row in trend for k in row if k.endswith('_fm4'))
    )
    fig, ax = figures.new_figure(4, 1, row_height=2.4)
    figures.plot_trend(
        ax[0, 0],
        t,
        series(('kurtosis', 'crest_factor')),
        title='raw signal: kurtosis and crest factor',
    )
    figures.plot_trend(
        ax[1, 0],
        t,
        series(('velocity_rms_mm_s',)),
        ylabel='mm/s',
        title='ISO 20816 velocity RMS (10-1000 Hz)',
    )
    figures.plot_trend(
        ax[2, 0], t, series([f'{s}_fm4' for s in shafts]), title='FM4 of the synchronous averages'
    )
    figures.plot_trend(
        ax[3, 0],
        t,
        series([f'{s}_na4' for s in shafts]),
        log=True,
        title='NA4 against the baseline variance',
    )
    ax[3, 0].set_xlabel('bag time (s)')
    return {'indicators_png': figures.save_figure(fig, out / 'indicators.png')}


def _indicator_table(result: OfflineResult) -> list[str]:
    """First, last and largest value of every trend indicator (Markdown table rows)."""
    trend = [trend_values(w) for w in result.windows]
    keys = [
        k
        for k in dict.fromkeys(k for row in trend for k in row)
        if k not in ('window_start_s', 'window_end_s')
    ]
    if not keys:
        return []
    rows = [
        '## Condition indicators',
        '',
        '| indicator | first window | last window | largest |',
        '|---|---|---|---|',
    ]
    for k in keys:
        v = [row[k] for row in trend if k in row and math.isfinite(row[k])]
        if v:
            rows.append(f'| {k} | {v[0]:.4g} | {v[-1]:.4g} | {max(v):.4g} |')
    return rows + ['']


def _markdown(result: OfflineResult, paths: dict[str, Path]) -> str:
    doc = result.to_json()
    lines = [
        f'# Analysis of `{Path(result.bag).name}`',
        '',
        f'Gear set `{result.gearset.name}`; {doc["windows"]} analysis windows of '
        f'{result.config.window_s:g} s'
        + (
            f' ({result.config.window_revs:g} input revolutions)'
            if result.config.window_revs
            else ''
        )
        + f'; {doc["decode_errors"]} malformed messages. Worst level: **{doc["worst_level"]}**.',
        '',
        '| check | worst | windows OK / WARN / ERROR / STALE |',
        '|---|---|---|',
    ]
    for c in doc['checks']:
        counts = [c['levels'].count(n) for n in ('OK', 'WARN', 'ERROR', 'STALE')]
        mark = '' if c['evaluated'] else ' (input not in the bag)'
        lines.append(
            f'| {c["name"]}{mark} | {c["worst_level"]} | {" / ".join(map(str, counts))} |'
        )
    lines.append('')
    last = {}
    for w in result.windows:
        for s in w.statuses:
            if s.level != Level.OK or s.name not in last:
                last[s.name] = s
    if last:
        lines += ['Latest notable message per check:', '']
        for name, s in last.items():
            lines.append(f'- {name}: {s.level.name}, {s.message}')
        lines.append('')
    lines += _indicator_table(result)
    for key, title in (
        ('levels_png', 'Diagnostic levels over time'),
        ('spectrum_png', 'Spectrum'),
        ('spectrogram_png', 'Spectrogram'),
        ('indicators_png', 'Condition indicators over time'),
    ):
        if key in paths:
            lines += [f'## {title}', '', f'![{title}]({paths[key].name})', '']
    return '\n'.join(lines)
