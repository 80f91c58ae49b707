"""Figure of a continuation (:mod:`planetary_monitor.gearbox.arclength`): X_max and X_min of
each mesh along every branch of periodic orbits, stable parts solid and unstable parts
dashed, the bifurcations marked, and optionally the brute-force sweep overlaid. Draws only;
nothing here computes a result.
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D

from planetary_monitor.gearbox.analyses import mesh_label
from planetary_monitor.gearbox.arclength import ContinuationResult
from planetary_monitor.gearbox.sweep import SweepResult
from planetary_monitor.plotting import new_figure

__all__ = ['plot_continuation', 'BIFURCATION_MARKERS']

#: marker and colour per bifurcation type
BIFURCATION_MARKERS = {
    'saddle_node': ('o', '#d62728', 'saddle-node (fold)'),
    'period_doubling': ('s', '#2ca02c', 'period doubling'),
    'neimark_sacker': ('D', '#9467bd', 'Neimark-Sacker'),
    'grazing': ('^', '#ff7f0e', 'grazing'),
}
PERIOD_COLOURS = ('#1f77b4', '#8c564b', '#e377c2', '#17becf')


def _segments(stable):
    """Index ranges [i0, i1] of runs with equal stability (neighbouring runs share a point)."""
    out = []
    i0 = 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[i0]:
            out.append((i0, min(i, len(stable) - 1), bool(stable[i0])))
            i0 = i
    return out


def plot_continuation(
    result: ContinuationResult, sweep: SweepResult | None = None, title: str | None = None
):
    """Figure of a continuation: X_max and X_min of every mesh along every branch.

    One row per mesh group of the model; each branch is drawn in the colour of its period
    k, solid where the orbit is stable (max |mu| < 1) and dashed where it is not, with the
    bifurcations marked at their speed on the branch they were found on. X = (delta - e) /
    b_c is the relative mesh deflection in units of the characteristic length b_c
    (nondimensional x for ``kind: oscillator``). Draws only; the numbers come from
    :func:`planetary_monitor.gearbox.arclength.continue_orbits`.

    Parameters
    ----------
    result : ContinuationResult
        The continuation to draw; the speed axis is the input speed [rpm] or, for an
        oscillator, the excitation frequency Omega (``result.settings['speed_unit']``).
    sweep : SweepResult, optional
        A brute-force sweep over the same range; its up and down points are overlaid as dots
        (the stable responses a sweep finds).
    title : str, optional
        Figure title; default names the gear set.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not shown, not saved).
    """
    model = result.model
    meshes = list(model.mesh_groups)
    fig, axes = new_figure(len(meshes), 1, width=10.0, row_height=3.6)
    unit = result.settings.get('speed_unit', 'rpm')
    xlabel = 'input speed n (rpm)' if unit == 'rpm' else r'excitation frequency $\Omega$ (–)'
    periods = sorted({b.period_k for b in result.branches})
    colour = {k: PERIOD_COLOURS[i % len(PERIOD_COLOURS)] for i, k in enumerate(periods)}
    for r, mesh in enumerate(meshes):
        ax = axes[r, 0]
        for bi, br in enumerate(result.branches):
            if not br.points:
                continue
            s, xmax, xmin, stable = result.curve(bi, mesh)
            for i0, i1, st in _segments(stable):
                kw = dict(color=colour[br.period_k], lw=1.2 if st else 1.0, ls='-' if st else '--')
                ax.plot(s[i0 : i1 + 1], xmax[i0 : i1 + 1], **kw)
                ax.plot(s[i0 : i1 + 1], xmin[i0 : i1 + 1], alpha=0.75, **kw)
        if sweep is not None:
            for d, mk in (('up', '.'), ('down', 'x')):
                sp, smax, smin = sweep.curve(mesh, d)
                if sp.size:
                    ax.plot(sp, smax, mk, color='0.35', ms=3.5, alpha=0.8)
                    ax.plot(sp, smin, mk, color='0.35', ms=3.5, alpha=0.8)
        for b in result.bifurcations:
            if b.mesh is not None and b.mesh != mesh:
                continue
            mk, c, _ = BIFURCATION_MARKERS[b.type]
            vals = b.meshes.get(mesh)
            if vals is None:
                continue
            y = vals['min'] if b.type == 'grazing' and 'x_min' in b.detail else vals['max']
            ax.plot([b.speed], [y], mk, color=c, ms=7, mfc='none', mew=1.6, zorder=5)
        b_edge = float(model.system.clearance[int(np.asarray(model.mesh_groups[mesh])[0])])
        b_edge /= float(model.length_scale_m)
        if b_edge > 0:
            ax.axhline(b_edge, color='k', lw=0.6, ls=':', alpha=0.6)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(r'$X_\max$, $X_\min$ (–)')
        ax.set_title(mesh_label(mesh), fontsize=10, loc='left')
        handles = [
            Line2D([], [], color=colour[k], ls='-', label=f'period {k}, stable') for k in periods
        ]
        handles += [Line2D([], [], color='0.3', ls='--', label='unstable')]
        for t, (mk, c, label) in BIFURCATION_MARKERS.items():
            if any(b.type == t for b in result.bifurcations):
                handles.append(
                    Line2D([], [], ls='', marker=mk, color=c, mfc='none', mew=1.6, label=label)
                )
        if sweep is not None:
            handles.append(Line2D([], [], ls='', marker='.', color='0.35', label='sweep, up'))
            handles.append(Line2D([], [], ls='', marker='x', color='0.35', label='sweep, down'))
        if b_edge > 0:
            handles.append(Line2D([], [], color='k', ls=':', label='contact edge X = b/b_c'))
        ax.legend(handles=handles, fontsize=7, loc='best', ncol=2)
        ax.grid(True, alpha=0.3)
    name = getattr(getattr(model, 'gearset', None), 'name', type(model).__name__)
    fig.suptitle(title or f'periodic orbits by continuation: {name}', fontsize=10)
    return fig
