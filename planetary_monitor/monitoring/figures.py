"""Figures (matplotlib, Agg backend; ROS-free): spectra with the characteristic
frequencies marked, diagnostic levels over time, spectrograms against speed.

Every function draws on a given Axes and labels its axes with units, so reports can
compose them; :func:`planetary_monitor.plotting.save_figure` writes a PNG.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from planetary_monitor.dsp.spectrum import Spectrum  # noqa: E402
from planetary_monitor.gearbox.kinematics import Kinematics  # noqa: E402
from planetary_monitor.plotting import new_figure, save_figure  # noqa: E402,F401 (re-exported)
from planetary_monitor.status import Level  # noqa: E402

__all__ = [
    'plot_trend',
    'characteristic_lines',
    'plot_spectrum',
    'plot_levels',
    'plot_spectrogram',
    'save_figure',
    'new_figure',
    'LEVEL_COLOURS',
]

LEVEL_COLOURS = {
    Level.OK: '#2ca02c',
    Level.WARN: '#ff7f0e',
    Level.ERROR: '#d62728',
    Level.STALE: '#7f7f7f',
}


def characteristic_lines(
    k: Kinematics, n_harmonics: int = 3, fractional: bool = True, shaft_lines: bool = True
) -> dict[str, float]:
    """Label → frequency [Hz] of the lines worth marking on a spectrum.

    Parameters
    ----------
    k : Kinematics
        The characteristic frequencies at the window's speed.
    n_harmonics : int, optional
        Mesh harmonics ``h f_m``, h = 1..n_harmonics.
    fractional : bool, optional
        Also ``0.25, 0.5, 0.75 f_m`` (sub-harmonic response).
    shaft_lines : bool, optional
        Also the sun, carrier and planet-pass frequencies and the fault frequencies
        themselves, which sit low in the spectrum.

    Returns
    -------
    dict of str to float
        Label (``'2 f_m'``, ``'N f_c'``, ...) -> frequency [Hz].
    """
    lines = {}
    if shaft_lines:
        lines.update({'f_s': k.sun_hz, 'f_c': k.carrier_hz, 'N f_c': k.planet_pass_hz})
        for name, f in k.fault_hz.items():
            lines[f'f_{name} fault'] = f
    for h in range(1, n_harmonics + 1):
        lines[f'{h} f_m'] = h * k.mesh_hz
    if fractional:
        for frac in (0.25, 0.5, 0.75):
            lines[f'{frac:g} f_m'] = frac * k.mesh_hz
    return lines


def plot_spectrum(
    ax,
    spectrum: Spectrum,
    lines: Mapping[str, float] | None = None,
    *,
    label: str = 'measured',
    unit: str = 'm/s²',
    predicted: Spectrum | None = None,
    predicted_unit: str = 'm',
    max_x: float | None = None,
    log: bool = True,
    title: str | None = None,
) -> None:
    """Amplitude spectrum (log scale) with vertical markers at ``lines``; an optional
    predicted spectrum on a twin axis (its units differ: mesh deflection).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    spectrum : Spectrum
        The measured spectrum (its first channel when multi-channel), Hz or order axis.
    lines : mapping of str to float, optional
        Label -> position in the spectrum's axis units (:func:`characteristic_lines`);
        labels closer than 1.2 % of the axis overprint and are left off (the line stays).
    label : str, optional
        Legend label of the measured spectrum.
    unit : str, optional
        Its amplitude unit (axis label).
    predicted : Spectrum, optional
        The model's spectrum, drawn on the twin axis.
    predicted_unit : str, optional
        Its amplitude unit.
    max_x : float, optional
        Upper end of the axis shown [axis units].
    log : bool, optional
        Logarithmic amplitude axes.
    title : str, optional
        Axes title.
    """
    x = spectrum.frequency_hz
    y = np.asarray(spectrum.amplitude)
    if y.ndim == 2:
        y = y[0]
    if max_x is not None:
        keep = x <= max_x
        x, y = x[keep], y[keep]
    plot = ax.semilogy if log else ax.plot
    plot(x, np.maximum(y, 1e-300), lw=0.8, color='#1f77b4', label=label)
    if log and y.size and np.max(y) > 0:
        positive = y[y > 0]
        ax.set_ylim(max(np.percentile(positive, 5) / 3, np.max(y) * 1e-8), np.max(y) * 3)
    axis_unit = 'order (input shaft)' if spectrum.axis == 'order' else 'frequency (Hz)'
    ax.set_xlabel(axis_unit)
    ax.set_ylabel(f'amplitude ({unit})')
    if predicted is not None:
        twin = ax.twinx()
        px, py = predicted.frequency_hz, np.asarray(predicted.amplitude)
        if py.ndim == 2:
            py = py[0]
        if max_x is not None:
            keep = px <= max_x
            px, py = px[keep], py[keep]
        (twin.semilogy if log else twin.plot)(
            px, np.maximum(py, 1e-300), lw=0.8, color='#9467bd', alpha=0.8, label='predicted'
        )
        if log and py.size and np.max(py) > 0:
            twin.set_ylim(
                np.max(py) * 1e-6, np.max(py) * 3
            )  # the model's numerical floor is not data
        twin.set_ylabel(f'predicted mesh deflection ({predicted_unit})', color='#9467bd')
    if lines:
        top = x[-1] if len(x) else 0.0
        colours = plt.rcParams['axes.prop_cycle'].by_key()['color']
        min_gap = 0.012 * top  # closer labels would overprint: the line stays, unlabelled
        labelled = -math.inf
        for i, (name, f) in enumerate(sorted(lines.items(), key=lambda kv: kv[1])):
            if not (math.isfinite(f) and 0 < f <= top):
                continue
            c = colours[(i + 2) % len(colours)]
            ax.axvline(f, color=c, lw=0.8, ls='--', alpha=0.7)
            if f - labelled >= min_gap:
                ax.text(
                    f,
                    0.98,
                    f' {name}',
                    rotation=90,
                    va='top',
                    ha='right',
                    fontsize=7,
                    color=c,
                    transform=ax.get_xaxis_transform(),
                )
                labelled = f
    ax.grid(True, which='both', alpha=0.3)
    if title:
        ax.set_title(title)


def plot_levels(
    ax,
    times_s: Sequence[float],
    levels: Mapping[str, Sequence[Level]],
    *,
    title: str = 'diagnostic levels over time',
) -> None:
    """One row per check, coloured by level (OK green, WARN orange, ERROR red, STALE grey).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    times_s : sequence of float
        Times of the entries [s], increasing; each bar lasts until the next.
    levels : mapping of str to sequence of Level
        Check name -> its level at each time (:class:`Level`, or what :meth:`Level.parse`
        takes).
    title : str, optional
        Axes title.
    """
    names = list(levels)
    t = np.asarray(times_s, dtype=float)
    if t.size:
        width = np.diff(t, append=t[-1] + (np.median(np.diff(t)) if t.size > 1 else 1.0))
    for row, name in enumerate(names):
        for ti, wi, lv in zip(t, width if t.size else [], levels[name]):
            ax.barh(
                row,
                wi,
                left=ti,
                height=0.8,
                color=LEVEL_COLOURS[Level.parse(lv)],
                edgecolor='none',
            )
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels([n.replace('planetary_monitor: ', '') for n in names], fontsize=8)
    ax.set_xlabel('time (s)')
    ax.invert_yaxis()
    handles = [matplotlib.patches.Patch(color=c, label=lv.name) for lv, c in LEVEL_COLOURS.items()]
    ax.legend(handles=handles, loc='upper left', bbox_to_anchor=(1.0, 1.0), fontsize=8)
    ax.set_title(title)


def plot_trend(
    ax,
    times_s: Sequence[float],
    series: Mapping[str, Sequence[float]],
    *,
    ylabel: str = '',
    title: str = '',
    log: bool = False,
) -> None:
    """Condition indicators over time: one line per series (NaN = no value that window).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    times_s : sequence of float
        Window times [s].
    series : mapping of str to sequence of float
        Name -> value per window (a series without a finite value is not drawn; with none
        drawn, no legend).
    ylabel : str, optional
        Value axis label, with its unit.
    title : str, optional
        Axes title.
    log : bool, optional
        Logarithmic value axis.
    """
    t = np.asarray(times_s, dtype=float)
    drawn = False
    for name, values in series.items():
        v = np.asarray(values, dtype=float)
        if np.any(np.isfinite(v)):
            ax.plot(t, v, marker='.', markersize=3, linewidth=1, label=name)
            drawn = True
    if log:
        ax.set_yscale('log')
    ax.set_xlabel('time (s)')
    if ylabel:
        ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if drawn:
        ax.legend(loc='upper left', bbox_to_anchor=(1.0, 1.0), fontsize=7)
    ax.grid(True, alpha=0.3)


def plot_spectrogram(
    ax,
    times_s: np.ndarray,
    frequency_hz: np.ndarray,
    values: np.ndarray,
    *,
    speed: tuple[np.ndarray, np.ndarray] | None = None,
    mesh_hz_per_rpm: float | None = None,
    unit: str = 'm/s²',
    max_hz: float | None = None,
    title: str = 'spectrogram',
) -> None:
    """Spectrogram in dB, ``20 log10(A / 1 unit)``, the colour scale from the 5th percentile
    to the maximum; with ``speed`` and ``mesh_hz_per_rpm`` the mesh frequency track
    ``f_m(t) = mesh_hz_per_rpm n(t)`` is overlaid.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    times_s : ndarray
        Segment times [s].
    frequency_hz : ndarray
        Bin frequencies [Hz].
    values : ndarray, shape (bins, segments)
        Amplitudes [``unit``].
    speed : (ndarray, ndarray), optional
        ``(times [s], input speed [rpm])``.
    mesh_hz_per_rpm : float, optional
        f_m per rpm of input speed [Hz/rpm].
    unit : str, optional
        Amplitude unit (colour bar label).
    max_hz : float, optional
        Upper end of the frequency axis shown [Hz].
    title : str, optional
        Axes title.
    """
    f = np.asarray(frequency_hz)
    v = np.asarray(values)
    if max_hz is not None:
        keep = f <= max_hz
        f, v = f[keep], v[keep]
    db = 20 * np.log10(np.maximum(v, 1e-12))
    mesh = ax.pcolormesh(
        times_s, f, db, shading='auto', cmap='viridis', vmin=np.percentile(db, 5), vmax=db.max()
    )
    cb = ax.figure.colorbar(mesh, ax=ax)
    cb.set_label(f'amplitude (dB re 1 {unit})')
    if speed is not None and mesh_hz_per_rpm:
        ts, rpm = speed
        ax.plot(
            ts,
            np.asarray(rpm) * mesh_hz_per_rpm,
            color='w',
            lw=1.0,
            ls='--',
            label='f_m from speed',
        )
        ax.legend(loc='upper right', fontsize=8)
    ax.set_xlabel('time (s)')
    ax.set_ylabel('frequency (Hz)')
    ax.set_title(title)


def level_series(
    timeline: Iterable[tuple[float, Sequence]], names: Sequence[str]
) -> dict[str, list[Level]]:
    """Level of every named check at every entry of a ``/diagnostics`` timeline.

    A status holds until the next status of the same name, as a diagnostics monitor shows it:
    ``/diagnostics`` interleaves the arrays of several publishers (the comparison node's checks,
    the simulator's own status), and an array that does not carry a check says nothing about it.

    Parameters
    ----------
    timeline : iterable of (float, sequence of CheckStatus)
        Publication time [s] and the statuses of one published array, in time order.
    names : sequence of str
        The status names to follow.

    Returns
    -------
    dict of str to list of Level
        Per name, one level per timeline entry: the latest status of that name published so
        far, STALE before its first.
    """
    out = {n: [] for n in names}
    held = dict.fromkeys(names, Level.STALE)
    for _, statuses in timeline:
        for s in statuses:
            if s.name in held:
                held[s.name] = s.level
        for n in names:
            out[n].append(held[n])
    return out
