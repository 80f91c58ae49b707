"""Figures of the gear-model analyses (matplotlib, Agg): time response, periodicity and
spectra grids (Figs. 3-4, 15-17 of the seed paper), sweeps (Fig. 5), parameter studies
(Figs. 6-9) and bifurcation diagrams, drawn from the data of
:mod:`planetary_monitor.gearbox.analyses` with :func:`planetary_monitor.plotting.new_figure`
(save them with :func:`planetary_monitor.plotting.save_figure`). Every axis is labelled with
its unit; nothing here computes a result.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.patches as mpatches
import numpy as np
from matplotlib.lines import Line2D

from planetary_monitor.gearbox.analyses import (
    BifurcationResult,
    StudyResult,
    TimeResponse,
    backlash_over_bc,
    excitation_hz_per_rpm,
    mesh_label,
    meshes_of,
)
from planetary_monitor.gearbox.sweep import SweepResult
from planetary_monitor.plotting import new_figure

__all__ = [
    'plot_time_response',
    'plot_periodicity_grid',
    'plot_spectra_grid',
    'plot_sweep',
    'plot_study',
    'plot_bifurcation',
    'plot_regime_maps',
]

X_LABEL = r'$X = (\delta - e)/b_c$ (–)'


V_LABEL = r'$\mathrm{d}X/\mathrm{d}\tau$ (–), $\tau = \omega_n t$'


SPEED_LABEL = 'input speed n (rpm)'


IMPACT_COLOURS = {'single_sided': '#ff7f0e', 'double_sided': '#d62728'}


def _title(model, speed_rpm=None) -> str:
    conv = model.convention
    s = f'{model.gearset.name}, {conv} convention'
    if speed_rpm is not None:
        s += f', n = {speed_rpm:g} rpm'
    return s


def _backlash_line(ax, b: float, y: np.ndarray) -> None:
    """Dotted line at the drive-flank contact boundary X = b/b_c when the data come near it."""
    if b <= 0 or y.size == 0:
        return
    lo, hi = float(np.min(y)), float(np.max(y))
    span = max(hi - lo, 1e-9)
    drawn = False
    for level, name in ((b, 'contact edge +b/b_c'), (-b, 'back flank −b/b_c')):
        if lo - 0.5 * span <= level <= hi + 0.5 * span:
            ax.axhline(level, color='k', lw=0.8, ls=':', alpha=0.7)
            ax.text(ax.get_xlim()[0], level, f' {name}', fontsize=7, va='bottom', alpha=0.7)
            drawn = True
    if not drawn and lo > b:
        ax.text(
            0.01,
            0.02,
            f'contact edge X = b/b_c = {b:g} is below the axis (never reached)',
            transform=ax.transAxes,
            fontsize=7,
            alpha=0.8,
            va='bottom',
        )


def _draw_time(ax, resp: TimeResponse, mesh: str, n_show: int) -> None:
    spp = resp.steady.samples_per_period
    k = min(len(resp.time_s), n_show * spp)
    t = resp.time_s[-k:] * 1e3
    ax.plot(t, resp.X[mesh][-k:], lw=0.9)
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel('time in the steady-state window (ms)')
    ax.set_ylabel(X_LABEL)
    _backlash_line(ax, backlash_over_bc(resp.model, mesh, resp.planet), resp.X[mesh][-k:])
    ax.grid(True, alpha=0.3)


def _draw_phase(ax, resp: TimeResponse, mesh: str) -> None:
    ax.plot(resp.X[mesh], resp.dX[mesh], lw=0.6)
    # Poincare points: the samples at integer excitation phase
    spp = resp.steady.samples_per_period
    ax.plot(
        resp.X[mesh][::spp],
        resp.dX[mesh][::spp],
        'o',
        ms=3,
        color='#d62728',
        label='Poincaré points',
    )
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel(V_LABEL)
    ax.legend(loc='upper right', fontsize=7)
    ax.grid(True, alpha=0.3)


def _draw_spectrum(ax, resp: TimeResponse, mesh: str, max_order: float = 3.25) -> None:
    spec = resp.spectra[mesh]
    f_exc = resp.excitation_hz
    f = spec.frequency_hz
    a = np.asarray(spec.amplitude)
    keep = (f > 0) & (f <= max_order * f_exc)
    ax.semilogy(f[keep], np.maximum(a[keep], 1e-300), lw=0.8)
    if np.any(keep) and np.max(a[keep]) > 0:
        top = float(np.max(a[keep]))
        ax.set_ylim(top * 1e-7, top * 3)
    for p in resp.peaks[mesh]:
        c = '#2ca02c' if p['present'] else '#7f7f7f'
        ax.axvline(p['expected_hz'], color=c, ls='--', lw=0.8, alpha=0.7)
        ax.text(
            p['expected_hz'],
            0.97,
            f' {p["fraction"]:g} f_exc' + ('' if p['present'] else ' (absent)'),
            rotation=90,
            va='top',
            ha='right',
            fontsize=7,
            color=c,
            transform=ax.get_xaxis_transform(),
        )
    ax.set_xlim(0.0, max_order * f_exc)
    ax.set_xlabel('frequency of the simulated response (Hz)')
    ax.set_ylabel(r'amplitude of $\delta - e$ (µm)')
    sec = ax.secondary_xaxis('top', functions=(lambda x: x / f_exc, lambda o: o * f_exc))
    sec.set_xlabel(r'order of the mesh excitation, $f / f_\mathrm{exc}$ (–)', fontsize=8)
    ax.grid(True, which='both', alpha=0.3)


def plot_time_response(resp: TimeResponse, n_periods_shown: int = 12):
    """Figure of one steady-state response: time history, phase portrait and spectrum.

    One column per mesh group (sun-planet, ring-planet, or the oscillator's one mesh), rows:
    X(t) over the last ``n_periods_shown`` excitation periods, the phase portrait
    (``resp.dX`` over X) with the Poincare points, and the amplitude spectrum of delta - e
    [um] with the fractional peaks 0.25 ... 1 f_exc marked (green: present, grey: absent)
    and the excitation orders on a secondary axis. X = (delta - e) / b_c (nondimensional).

    Parameters
    ----------
    resp : TimeResponse
        The response (:func:`planetary_monitor.gearbox.analyses.time_response`).
    n_periods_shown : int, optional
        Excitation periods of the time history drawn (default 12).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    meshes = meshes_of(resp.model)
    fig, axes = new_figure(3, len(meshes), width=6.0 * len(meshes), row_height=3.4)
    for c, m in enumerate(meshes):
        _draw_time(axes[0, c], resp, m, n_periods_shown)
        axes[0, c].set_title(f'{mesh_label(m)}, planet {resp.planet + 1}', fontsize=10)
        _draw_phase(axes[1, c], resp, m)
        _draw_spectrum(axes[2, c], resp, m)
    per = resp.steady.period
    fig.suptitle(
        f'{_title(resp.model, resp.speed_rpm)}: f_m = {resp.mesh_hz:.1f} Hz, simulated excitation '
        f'f_exc = {resp.excitation_hz:.2f} Hz, period {per if per else "none (not periodic)"}',
        fontsize=10,
    )
    return fig


def plot_periodicity_grid(responses: Sequence[TimeResponse], mesh: str, n_periods_shown: int = 8):
    """The layout of the paper's Figs. 3-4: one row per speed, time history and phase portrait.

    Parameters
    ----------
    responses : sequence of TimeResponse
        One steady-state response per speed, drawn in the given order.
    mesh : str
        Mesh group to draw (``'sun_planet'``, ``'ring_planet'``, ``'mesh'``).
    n_periods_shown : int, optional
        Excitation periods of each time history (default 8).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    fig, axes = new_figure(len(responses), 2, width=11.0, row_height=3.0)
    for r, resp in enumerate(responses):
        _draw_time(axes[r, 0], resp, mesh, n_periods_shown)
        _draw_phase(axes[r, 1], resp, mesh)
        per = resp.steady.period
        axes[r, 0].set_title(
            f'n = {resp.speed_rpm:g} rpm: period {per if per else "none"}', fontsize=9
        )
        axes[r, 1].set_title(f'n = {resp.speed_rpm:g} rpm: phase portrait', fontsize=9)
    fig.suptitle(f'{mesh_label(mesh)}: {_title(responses[0].model)}', fontsize=10)
    return fig


def plot_spectra_grid(responses: Sequence[TimeResponse]):
    """The layout of the paper's Figs. 15a-17a: one row per speed, the spectra of both meshes.

    Amplitude spectra of the relative mesh deflection delta - e [um] over frequency [Hz],
    with the simulated excitation frequency f_exc in each title.

    Parameters
    ----------
    responses : sequence of TimeResponse
        One steady-state response per speed.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    fig, axes = new_figure(len(responses), 2, width=12.0, row_height=3.2)
    for r, resp in enumerate(responses):
        for c, m in enumerate(meshes_of(resp.model)):
            _draw_spectrum(axes[r, c], resp, m)
            axes[r, c].set_title(
                f'{mesh_label(m)}, n = {resp.speed_rpm:g} rpm '
                f'(f_exc = {resp.excitation_hz:.1f} Hz)',
                fontsize=9,
            )
    fig.suptitle(
        f'amplitude spectra of the mesh deflection: {_title(responses[0].model)}', fontsize=10
    )
    return fig


def _shade_regions(ax, regions, mesh: str, half_step: float = 0.0) -> None:
    """Shade impact ranges, each widened by half a speed step on either side (a range of
    one speed is then visible)."""
    seen = set()
    for r in regions:
        if r.mesh != mesh:
            continue
        key = (r.start_rpm, r.end_rpm, r.impact)
        if key in seen:
            continue
        seen.add(key)
        ax.axvspan(
            r.start_rpm - half_step,
            r.end_rpm + half_step,
            color=IMPACT_COLOURS[r.impact],
            alpha=0.15,
            lw=0,
        )


def _speed_secondary_axis(ax, hz_per_rpm: float) -> None:
    sec = ax.secondary_xaxis('top', functions=(lambda n: n * hz_per_rpm, lambda f: f / hz_per_rpm))
    sec.set_xlabel(r'simulated mesh excitation $f_\mathrm{exc}$ (Hz)', fontsize=8)


def plot_sweep(result: SweepResult, model, title: str | None = None):
    """The layout of the paper's Fig. 5: X_max and X_min against the input speed, per mesh.

    Up branch solid, down branch dashed; jumps marked (triangle up / down), impact regions
    shaded (orange single-sided, red double-sided contact loss) and the contact boundary
    X = b / b_c dotted; the top axis gives the simulated excitation frequency f_exc [Hz].

    Parameters
    ----------
    result : SweepResult
        The sweep (:func:`planetary_monitor.gearbox.sweep.sweep`).
    model : DynamicModel
        The model it was computed with (mesh groups, backlash and b_c, excitation
        convention).
    title : str, optional
        Figure title; default names the gear set.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    meshes = meshes_of(model)
    fig, axes = new_figure(len(meshes), 1, width=10.0, row_height=3.6)
    hz = excitation_hz_per_rpm(model)
    dirs = [d for d in ('up', 'down') if result.branch(d)]
    style = {'up': dict(ls='-', lw=1.1), 'down': dict(ls='--', lw=1.0)}
    for r, m in enumerate(meshes):
        ax = axes[r, 0]
        for d in dirs:
            s, xmax, xmin = result.curve(m, d)
            ax.plot(s, xmax, color='#1f77b4', label=f'$X_\\max$, {d}', **style[d])
            ax.plot(s, xmin, color='#9467bd', label=f'$X_\\min$, {d}', **style[d])
        sp = np.unique([p.speed_rpm for p in result.points])
        _shade_regions(
            ax, result.impact_regions, m, 0.5 * float(np.min(np.diff(sp))) if sp.size > 1 else 0.5
        )
        allv = (
            np.concatenate([np.r_[result.curve(m, d)[1], result.curve(m, d)[2]] for d in dirs])
            if dirs
            else np.zeros(0)
        )
        _backlash_line(ax, backlash_over_bc(model, m), allv)
        for j in result.jumps:
            if j.mesh != m:
                continue
            ax.axvline(j.speed_rpm, color='k', lw=0.7, ls=':', alpha=0.6)
            ax.plot(
                [j.speed_rpm],
                [1.0],
                '^' if j.direction == 'up' else 'v',
                color='k',
                ms=6,
                transform=ax.get_xaxis_transform(),
                clip_on=False,
            )
        ax.set_xlabel(SPEED_LABEL)
        ax.set_ylabel(r'$X_\max$, $X_\min$ (–)')
        ax.set_title(mesh_label(m), fontsize=10, loc='left')
        _speed_secondary_axis(ax, hz)
        handles, labels = ax.get_legend_handles_labels()
        for kind, c in IMPACT_COLOURS.items():
            if any(x.mesh == m and x.impact == kind for x in result.impact_regions):
                handles.append(
                    mpatches.Patch(color=c, alpha=0.3, label=f'{kind.replace("_", "-")} impact')
                )
        if any(j.mesh == m for j in result.jumps):
            handles.append(
                Line2D([], [], color='k', ls=':', marker='^', label='jump (▲ up, ▼ down)')
            )
        ax.legend(handles=handles, fontsize=7, loc='best', ncol=2)
        ax.grid(True, alpha=0.3)
    fig.suptitle(title or f'frequency response: {_title(model)}', fontsize=10)
    return fig


def plot_study(study: StudyResult, title: str | None = None):
    """The layout of the paper's Figs. 6-9: the sweeps of every case of a study overlaid.

    One colour per case; X_max and X_min per mesh, up branch solid and down branch dashed,
    points with contact loss marked x, jumps o.

    Parameters
    ----------
    study : StudyResult
        The parameter study (:func:`planetary_monitor.gearbox.analyses.run_study`).
    title : str, optional
        Figure title; default names the varied keys and the gear set.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    meshes = meshes_of(study.models[0])
    fig, axes = new_figure(len(meshes), 1, width=10.0, row_height=3.8)
    colours = [
        '#1f77b4',
        '#d62728',
        '#2ca02c',
        '#ff7f0e',
        '#9467bd',
        '#8c564b',
        '#e377c2',
        '#17becf',
    ]
    for r, m in enumerate(meshes):
        ax = axes[r, 0]
        for i, (c, res) in enumerate(zip(study.cases, study.results)):
            col = colours[i % len(colours)]
            first = True
            for d, ls in (('up', '-'), ('down', '--')):
                pts = res.branch(d)
                if not pts:
                    continue
                s, xmax, xmin = res.curve(m, d)
                ax.plot(
                    s, xmax, color=col, ls=ls, lw=1.0, label=c.label if first else '_nolegend_'
                )
                ax.plot(s, xmin, color=col, ls=ls, lw=1.0, label='_nolegend_')
                first = False
                hit = np.array([p.meshes[m]['impact'] != 'none' for p in pts])
                if hit.any():
                    ax.plot(s[hit], xmin[hit], 'x', color=col, ms=4, label='_nolegend_')
            for j in res.jumps:
                if j.mesh == m:
                    p = {q.speed_rpm: q for q in res.branch(j.direction)}[j.speed_rpm]
                    ax.plot(
                        [j.speed_rpm],
                        [p.meshes[m]['max']],
                        'o',
                        mfc='none',
                        color=col,
                        ms=6,
                        label='_nolegend_',
                    )
        ax.set_xlabel(SPEED_LABEL)
        ax.set_ylabel(r'$X_\max$, $X_\min$ (–)')
        ax.set_title(
            mesh_label(m) + ' (solid: speed up, dashed: down; x: contact loss, o: jump)',
            fontsize=9,
            loc='left',
        )
        _speed_secondary_axis(ax, excitation_hz_per_rpm(study.models[0]))
        ax.legend(fontsize=8, loc='best')
        ax.grid(True, alpha=0.3)
    varied = '; '.join(v.key for v in study.variations)
    fig.suptitle(title or f'parameter study ({varied}): {_title(study.models[0])}', fontsize=10)
    return fig


def plot_bifurcation(result: BifurcationResult, title: str | None = None):
    """Bifurcation diagram: the Poincare points X against the input speed, per mesh.

    One point per excitation period at the Poincare section (s an integer) of the kept
    window; a period-k response shows k points per speed. Up branch blue, down branch
    orange.

    Parameters
    ----------
    result : BifurcationResult
        The diagram's data (:func:`planetary_monitor.gearbox.analyses.bifurcation`).
    title : str, optional
        Figure title; default names the gear set.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    meshes = meshes_of(result.model)
    fig, axes = new_figure(len(meshes), 1, width=10.0, row_height=3.6)
    colours = {'up': '#1f77b4', 'down': '#ff7f0e'}
    for r, m in enumerate(meshes):
        ax = axes[r, 0]
        for d in ('up', 'down'):
            pts = [p for p in result.points if p.direction == d]
            if not pts:
                continue
            s = np.concatenate([np.full(p.poincare[m].shape, p.speed_rpm) for p in pts])
            x = np.concatenate([p.poincare[m] for p in pts])
            ax.plot(s, x, '.', ms=1.5, color=colours[d], alpha=0.7, label=f'speed {d}')
        ax.set_xlabel(SPEED_LABEL)
        ax.set_ylabel(r'$X$ at the Poincaré section (–)')
        ax.set_title(f'{mesh_label(m)}: one point per excitation period', fontsize=10, loc='left')
        _speed_secondary_axis(ax, excitation_hz_per_rpm(result.model))
        ax.legend(fontsize=8, markerscale=6, loc='best')
        ax.grid(True, alpha=0.3)
    fig.suptitle(title or f'bifurcation diagram: {_title(result.model)}', fontsize=10)
    return fig


def plot_regime_maps(maps: Sequence, titles: Sequence[str] | None = None, suptitle: str = ''):
    """Regime maps: the smallest X_min over a speed window as a colour map over two parameters.

    One panel per (map, mesh); every cell annotated with its value (``(lost)`` where X_min
    <= b / b_c, i.e. the mesh loses contact), the contact edge X_min = b / b_c drawn as a red
    contour.

    Parameters
    ----------
    maps : sequence of RegimeMap
        The maps (:func:`planetary_monitor.gearbox.analyses.regime_map`).
    titles : sequence of str, optional
        One panel title per map; default the gear set's name and convention.
    suptitle : str, optional
        Figure title (none by default).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    panels = [(k, rm, m) for k, rm in enumerate(maps) for m in rm.x_min]
    cols = min(2, len(panels))
    rows = (len(panels) + cols - 1) // cols
    fig, axes = new_figure(rows, cols, width=6.0 * cols, row_height=4.0)
    for n, (k, rm, m) in enumerate(panels):
        ax = axes[n // cols, n % cols]
        z = rm.x_min[m]
        b = rm.backlash_over_bc[m]
        im = ax.imshow(z, origin='lower', aspect='auto', cmap='viridis')
        ax.set_xticks(range(len(rm.values_b)), [f'{v:g}' for v in rm.values_b])
        ax.set_yticks(range(len(rm.values_a)), [f'{v:g}' for v in rm.values_a])
        ax.set_xlabel(rm.key_b)
        ax.set_ylabel(rm.key_a)
        for i in range(z.shape[0]):
            for j in range(z.shape[1]):
                lost = z[i, j] <= b
                ax.text(
                    j,
                    i,
                    f'{z[i, j]:.2f}' + ('\n(lost)' if lost else ''),
                    ha='center',
                    va='center',
                    fontsize=7,
                    color='w' if lost else 'k',
                )
        if np.nanmin(z) < b < np.nanmax(z) and min(z.shape) > 1:
            ax.contour(z, levels=[b], colors='r', linewidths=1.2)
        fig.colorbar(im, ax=ax, label=r'smallest $X_\min$ in the window (–)')
        head = titles[k] if titles else f'{rm.gearset_name}, {rm.convention}'
        ax.set_title(
            f'{head}: {mesh_label(m)}\n{rm.speeds_rpm[0]:.0f}–{rm.speeds_rpm[-1]:.0f} rpm; '
            f'contact edge b/b_c = {b:g} (red)',
            fontsize=8,
            loc='left',
        )
    for n in range(len(panels), rows * cols):
        axes[n // cols, n % cols].set_axis_off()
    if suptitle:
        fig.suptitle(suptitle, fontsize=10)
    return fig
