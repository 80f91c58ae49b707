"""Analyses of the nonlinear gear model (ROS-free): steady-state time response with phase
portrait and spectrum, speed sweeps (X_max / X_min with jumps and impact regions),
parameter studies (overlaid sweeps), Poincare bifurcation diagrams, and the metrics the
paper reproduction (``scripts/reproduce_paper.py``) compares with the seed paper's claims.

Everything here returns data (dataclasses with ``to_dict()`` / CSV rows) and draws
matplotlib figures (Agg) with labelled axes and units; the ``planetary-monitor``
subcommands ``simulate``, ``sweep``, ``study`` and ``bifurcation`` are thin wrappers.

Quantities (the conventions of :mod:`planetary_monitor.gearbox.steady_state`):

- X = (delta - e) / b_c, the relative mesh deflection of one planet's mesh in units of the
  nominal length b_c (gear-set ``nondimensional.length_scale_m``), the argument of the
  backlash dead zone; the mesh is in drive-flank contact for X > b / b_c.
- dX/dtau = (delta' - e') / (b_c omega_n), tau = omega_n t (Eq. 13), omega_n of
  :class:`planetary_monitor.gearbox.model.NonlinearModel`.
- The excitation (mesh) frequency of the simulation is f_exc = omega_m / 2 pi: the
  kinematic mesh frequency f_m in the ``physical`` convention, f_m / 2 pi in the
  ``paper`` convention (model-notes item 7). Spectral orders are multiples of f_exc.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planetary_monitor.dsp.spectrum import Spectrum, amplitude_spectrum
from planetary_monitor.errors import AnalysisError
from planetary_monitor.gearbox.gearset import GearSet
from planetary_monitor.gearbox.model import build_model
from planetary_monitor.gearbox.solvers import SimState
from planetary_monitor.gearbox.steady_state import (
    IMPACT_KINDS,
    SteadyState,
    classify_impact,
    steady_state,
)
from planetary_monitor.gearbox.sweep import SweepResult, continuation, sweep
from planetary_monitor.plotting import new_figure
from planetary_monitor.units import TWO_PI

__all__ = [
    'MESHES',
    'meshes_of',
    'sweep_header',
    'MESH_LABELS',
    'FRACTIONS',
    'speed_grid',
    'TimeResponse',
    'time_response',
    'fractional_peaks',
    'plot_time_response',
    'plot_periodicity_grid',
    'plot_spectra_grid',
    'run_sweep',
    'sweep_document',
    'sweep_rows',
    'plot_sweep',
    'Variation',
    'StudyCase',
    'StudyResult',
    'parse_vary',
    'study_cases',
    'run_study',
    'plot_study',
    'BifurcationPoint',
    'BifurcationResult',
    'bifurcation',
    'plot_bifurcation',
    'sweep_metrics',
    'resonance_peaks',
    'write_csv',
    'AnalysisError',
]

MESHES = ('sun_planet', 'ring_planet')
MESH_LABELS = {
    'sun_planet': 'sun–planet (external) mesh',
    'ring_planet': 'ring–planet (internal) mesh',
}
#: the fractional mesh orders of the paper's Tables 4-6
FRACTIONS = (0.25, 0.5, 0.75, 1.0)
#: a fractional spectral line counts as present when it is a local maximum at least
#: PEAK_SNR_DB above the local noise floor and at least PEAK_LEVEL_DB re the 1.0 f_exc line
PEAK_SNR_DB = 10.0
PEAK_LEVEL_DB = -40.0
#: search half-width around r f_exc, as a fraction of f_exc
PEAK_TOLERANCE = 0.04
MAX_POINTS = 20000
X_LABEL = r'$X = (\delta - e)/b_c$ (–)'
V_LABEL = r'$\mathrm{d}X/\mathrm{d}\tau$ (–), $\tau = \omega_n t$'
SPEED_LABEL = 'input speed n (rpm)'
IMPACT_COLOURS = {'single_sided': '#ff7f0e', 'double_sided': '#d62728'}


ProgressFn = Callable[[int], None] | None


def speed_grid(start: float, stop: float, step: float) -> np.ndarray:
    """start, start + step, ..., up to and including ``stop`` (within 1e-9 step)."""
    vals = (start, stop, step)
    if not all(math.isfinite(float(v)) for v in vals):
        raise AnalysisError('speeds must be finite numbers')
    if start <= 0:
        raise AnalysisError(f'--from must be > 0 rpm, got {start:g}')
    if stop < start:
        raise AnalysisError(f'--to ({stop:g}) must be >= --from ({start:g})')
    if step <= 0:
        raise AnalysisError(f'--step must be > 0 rpm, got {step:g}')
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > MAX_POINTS:
        raise AnalysisError(f'{n} speeds is too many (at most {MAX_POINTS}): increase --step')
    return start + step * np.arange(n)


def write_csv(path: str | Path, header: Sequence[str], rows: Iterable[Sequence]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow(
                ['' if v is None else (f'{v:.10g}' if isinstance(v, float) else v) for v in r]
            )
    return path


def meshes_of(model) -> tuple[str, ...]:
    """The mesh groups a model reports: ('sun_planet', 'ring_planet') for the planetary and
    mesh-oscillator kinds, ('mesh',) for a single oscillator."""
    return tuple(model.mesh_groups)


def mesh_label(mesh: str) -> str:
    return MESH_LABELS.get(mesh, f'{mesh} oscillator')


def _excitation_hz_per_rpm(model) -> float:
    return float(model.excitation_omega(1000.0)) / TWO_PI / 1000.0


def _backlash(model, mesh: str, planet: int = 0) -> float:
    """b / b_c of one planet's mesh."""
    idx = model.mesh_groups[mesh][planet]
    return float(model.system.clearance[idx]) / model.length_scale_m


def model_info(model) -> dict:
    """Identity of a gear model for JSON documents."""
    gs = model.gearset
    return {
        'gearset': gs.name,
        'source': str(gs.source),
        'overrides': list(gs.overrides),
        'convention': model.convention,
        'excitation_hz_per_rpm': _excitation_hz_per_rpm(model),
        'mesh_hz_per_rpm': float(model.mesh_frequency_hz(1000.0)) / 1000.0,
        'length_scale_m': model.length_scale_m,
        'omega_n_rad_s': float(model.omega_n),
        'kind': gs.kind,
        'meshes_reported': list(meshes_of(model)),
        'backlash_over_bc': {m: _backlash(model, m) for m in meshes_of(model)},
        'model': model.describe(),
    }


# =========================================================================== time response
@dataclass(eq=False)
class TimeResponse:
    """Steady-state response at one speed, for one planet's meshes.

    ``X``/``dX``: {mesh: (S,)} relative deflection and its tau-rate; ``poincare``:
    {mesh: (kept + 1,)} X once per excitation period; ``spectra``: {mesh: Spectrum} of the
    deflection delta - e [um]; ``peaks``: {mesh: [dict per fraction]} (see
    :func:`fractional_peaks`)."""

    model: object
    steady: SteadyState
    speed_rpm: float
    planet: int
    X: dict
    dX: dict
    poincare: dict
    spectra: dict
    peaks: dict

    @property
    def excitation_hz(self) -> float:
        return self.steady.omega / TWO_PI

    @property
    def mesh_hz(self) -> float:
        return float(self.model.mesh_frequency_hz(self.speed_rpm))

    @property
    def time_s(self) -> np.ndarray:
        return self.steady.time_s

    def summary(self) -> dict:
        st = self.steady
        meshes = {}
        for m in meshes_of(self.model):
            b = _backlash(self.model, m, self.planet)
            meshes[m] = {
                'max': float(st.x_max[m][self.planet]),
                'min': float(st.x_min[m][self.planet]),
                'impact': classify_impact(float(st.x_min[m][self.planet]), b),
                'backlash_over_bc': b,
                'per_planet': [
                    {'max': float(a), 'min': float(c), 'impact': imp}
                    for a, c, imp in zip(st.x_max[m], st.x_min[m], st.impact_all[m])
                ],
            }
        return {
            **model_info(self.model),
            'speed_rpm': self.speed_rpm,
            'planet': self.planet + 1,
            'mesh_hz': self.mesh_hz,
            'excitation_hz': self.excitation_hz,
            'period': st.period,
            'period_mismatch': {str(k): v for k, v in st.period_mismatch.items()},
            'meshes': meshes,
            'spectral_peaks': self.peaks,
            'settings': {
                'transient_periods': st.transient_periods,
                'kept_periods': st.kept_periods,
                'samples_per_period': st.samples_per_period,
                'steps_per_period': st.steps_per_period,
                'method': st.method,
            },
        }

    def csv_header(self) -> list[str]:
        cols = ['time_s', 'phase_cycles']
        for m in meshes_of(self.model):
            for i in range(len(self.model.mesh_groups[m])):
                cols += [f'{m}{i + 1}_X', f'{m}{i + 1}_dX_dtau']
        return cols

    def csv_rows(self):
        st = self.steady
        b_c = self.model.length_scale_m
        sp = self.model.springs(st.q, st.v, st.phase_cycles, self.speed_rpm)
        cols = [st.time_s, st.phase_cycles]
        for m in meshes_of(self.model):
            for j in self.model.mesh_groups[m]:
                cols += [sp['x'][j] / b_c, sp['xdot'][j] / (b_c * self.model.omega_n)]
        return zip(*[np.asarray(c, dtype=float).tolist() for c in cols])

    def write_csv(self, path) -> Path:
        return write_csv(path, self.csv_header(), self.csv_rows())


def fractional_peaks(
    spectrum: Spectrum, excitation_hz: float, fractions: Sequence[float] = FRACTIONS
) -> list[dict]:
    """The spectral lines near r x f_exc (r in ``fractions``): found frequency, amplitude,
    SNR over the local floor, level re the 1.0 f_exc line, and ``present`` (a local maximum
    >= PEAK_SNR_DB over the floor and >= PEAK_LEVEL_DB re the 1.0 f_exc line)."""
    from planetary_monitor.dsp.indicators import peak_near

    f = spectrum.frequency_hz
    a = np.asarray(spectrum.amplitude)
    tol = PEAK_TOLERANCE * excitation_hz

    def near(target):
        return peak_near(
            spectrum,
            target,
            tol,
            floor_halfwidth=max(0.2 * excitation_hz, 5 * spectrum.resolution_hz),
        )

    ref = near(excitation_hz)
    ref_amp = (
        ref.amplitude
        if math.isfinite(ref.amplitude) and ref.amplitude > 0
        else float(np.max(a) or 1.0)
    )
    out = []
    for r in fractions:
        p = near(r * excitation_hz)
        amp = float(p.amplitude) if math.isfinite(p.amplitude) else float('nan')
        level = 20.0 * math.log10(amp / ref_amp) if amp > 0 and ref_amp > 0 else float('-inf')
        present = bool(
            p.index >= 0 and p.found and p.snr_db >= PEAK_SNR_DB and level >= PEAK_LEVEL_DB
        )
        # a local maximum at the window edge is not a line at r f_exc
        if present and abs(p.frequency - r * excitation_hz) > tol:
            present = False
        out.append(
            {
                'fraction': float(r),
                'expected_hz': float(r * excitation_hz),
                'frequency_hz': float(p.frequency),
                'order': float(p.frequency / excitation_hz),
                'amplitude_um': amp,
                'level_db_re_fexc': level,
                'snr_db': float(p.snr_db),
                'present': present,
            }
        )
    del f
    return out


def time_response(
    model,
    speed_rpm: float,
    transient_periods: int = 300,
    kept_periods: int = 128,
    samples_per_period: int = 64,
    planet: int = 0,
    initial_state: SimState | None = None,
) -> TimeResponse:
    """Steady state at ``speed_rpm`` (after ``transient_periods`` excitation periods from
    the static equilibrium or ``initial_state``), sampled over ``kept_periods`` periods, with
    the phase portrait, Poincare points and the amplitude spectrum of each mesh's deflection
    (one Hann segment over the whole kept window: with an integer number of periods every
    harmonic of f_exc / k for k | kept lies on a bin)."""
    st = steady_state(
        model,
        float(speed_rpm),
        transient_periods=transient_periods,
        kept_periods=kept_periods,
        samples_per_period=samples_per_period,
        planet=planet,
        initial_state=initial_state,
    )
    b_c = model.length_scale_m
    sp = model.springs(st.q, st.v, st.phase_cycles, speed_rpm)
    X, dX, poinc, spectra, peaks = {}, {}, {}, {}, {}
    f_exc = st.omega / TWO_PI
    fs = f_exc * samples_per_period
    for m in meshes_of(model):
        j = model.mesh_groups[m][planet]
        X[m] = sp['x'][j] / b_c
        dX[m] = sp['xdot'][j] / (b_c * model.omega_n)
        poinc[m] = np.asarray(st.poincare[m][planet])
        n = X[m].shape[0]
        spec = amplitude_spectrum(sp['x'][j] * 1e6, fs, window='hann', nperseg=n, overlap=0.0)
        spectra[m] = spec
        peaks[m] = fractional_peaks(spec, f_exc)
    return TimeResponse(model, st, float(speed_rpm), int(planet), X, dX, poinc, spectra, peaks)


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
    _backlash_line(ax, _backlash(resp.model, mesh, resp.planet), resp.X[mesh][-k:])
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
    """Figure: time history, phase portrait (with Poincare points) and amplitude spectrum of
    the sun-planet and ring-planet meshes (columns)."""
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
    """Figs. 3-4 layout: one row per speed, time history and phase portrait of ``mesh``."""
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
    """Figs. 15a-17a layout: one row per speed, spectra of both meshes."""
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


# =========================================================================== sweeps
def run_sweep(
    model,
    speeds_rpm,
    direction: str = 'both',
    transient_periods: int = 150,
    kept_periods: int = 50,
    planet: int = 0,
    progress: ProgressFn = None,
) -> SweepResult:
    """:func:`planetary_monitor.gearbox.sweep.sweep` with the analysis defaults."""
    return sweep(
        model,
        speeds_rpm,
        direction=direction,
        transient_periods=transient_periods,
        kept_periods=kept_periods,
        planet=planet,
        progress=progress,
    )


def sweep_document(result: SweepResult, model, speeds_rpm=None) -> dict:
    """The CLI JSON of a sweep: SweepResult.to_dict() (points, jumps, impact_regions,
    settings) plus the model identity and the speed grid."""
    doc = result.to_dict()
    out = {
        **model_info(model),
        'planet': int(doc['settings'].get('planet', 0)) + 1,
        'points': doc['points'],
        'jumps': doc['jumps'],
        'impact_regions': doc['impact_regions'],
        'settings': doc['settings'],
    }
    if speeds_rpm is not None:
        out['speeds_rpm'] = [float(s) for s in speeds_rpm]
    return out


def sweep_header(meshes: Sequence[str] = MESHES) -> list[str]:
    """CSV header of :func:`sweep_rows` for the given mesh groups."""
    return ['speed_rpm', 'direction', 'period'] + [
        f'{m}_{k}' for m in meshes for k in ('max', 'min', 'impact')
    ]


SWEEP_HEADER = sweep_header()


def sweep_rows(result: SweepResult, prefix: Sequence = ()):
    """CSV rows (see :func:`sweep_header`): up branch then down branch, ascending speed."""
    for d in ('up', 'down'):
        for p in result.branch(d):
            yield [*prefix, float(p.speed_rpm), d, p.period] + [
                p.meshes[m][k] for m in p.meshes for k in ('max', 'min', 'impact')
            ]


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
    """Fig. 5 layout: X_max and X_min vs speed for each mesh (rows), up branch solid, down
    branch dashed, jumps marked (triangles: up, inverted: down), impact regions shaded
    (orange single-sided, red double-sided), contact boundary X = b/b_c dotted."""
    meshes = meshes_of(model)
    fig, axes = new_figure(len(meshes), 1, width=10.0, row_height=3.6)
    hz = _excitation_hz_per_rpm(model)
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
        _backlash_line(ax, _backlash(model, m), allv)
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
        import matplotlib.patches as mpatches

        for kind, c in IMPACT_COLOURS.items():
            if any(x.mesh == m and x.impact == kind for x in result.impact_regions):
                handles.append(
                    mpatches.Patch(color=c, alpha=0.3, label=f'{kind.replace("_", "-")} impact')
                )
        if any(j.mesh == m for j in result.jumps):
            from matplotlib.lines import Line2D

            handles.append(
                Line2D([], [], color='k', ls=':', marker='^', label='jump (▲ up, ▼ down)')
            )
        ax.legend(handles=handles, fontsize=7, loc='best', ncol=2)
        ax.grid(True, alpha=0.3)
    fig.suptitle(title or f'frequency response: {_title(model)}', fontsize=10)
    return fig


# =========================================================================== studies
@dataclass(frozen=True)
class Variation:
    """One ``--vary KEY=V1,V2,...``: the dotted keys it sets (``*`` expanded) and the values
    (YAML text, applied through the gear-set override mechanism)."""

    text: str
    key: str
    keys: tuple
    values: tuple


def split_values(text: str) -> list[str]:
    """Split on commas outside brackets, braces and quotes: '0,[1, 2],{a: 1}' -> 3 items."""
    out, depth, cur, quote = [], 0, [], None
    pairs = {'[': ']', '{': '}', '(': ')'}
    closers = set(pairs.values())
    for ch in text:
        if quote:
            cur.append(ch)
            if ch == quote:
                quote = None
            continue
        if ch in ('"', "'"):
            quote = ch
        elif ch in pairs:
            depth += 1
        elif ch in closers:
            depth -= 1
            if depth < 0:
                raise AnalysisError(f'unbalanced {ch!r} in {text!r}')
        elif ch == ',' and depth == 0:
            out.append(''.join(cur).strip())
            cur = []
            continue
        cur.append(ch)
    if depth or quote:
        raise AnalysisError(f'unbalanced brackets or quotes in {text!r}')
    out.append(''.join(cur).strip())
    return out


def _expand_key(key: str, tree: dict) -> list[str]:
    """Expand ``*`` path components over the keys of that section of the gear set
    (``meshes.*.damping_ratio`` -> sun_planet and ring_planet)."""
    parts = key.split('.')
    results = ['']
    node_sets = [tree]
    for part in parts:
        new_results, new_nodes = [], []
        for prefix, node in zip(results, node_sets):
            if part == '*':
                if not isinstance(node, dict) or not node:
                    raise AnalysisError(
                        f"--vary {key}: '*' must stand for the keys of a section, and "
                        f'{prefix or "the top level"} is not a section of the gear set'
                    )
                for k in node:
                    new_results.append(f'{prefix}.{k}' if prefix else k)
                    new_nodes.append(node[k])
            else:
                new_results.append(f'{prefix}.{part}' if prefix else part)
                name = part.split('[')[0]
                new_nodes.append(node.get(name) if isinstance(node, dict) else None)
        results, node_sets = new_results, new_nodes
    return results


def parse_vary(texts: Sequence[str], gearset: GearSet) -> list[Variation]:
    """Parse repeated ``--vary KEY=V1,V2,...`` options. Several options vary in lockstep
    and need the same number of values. ``*`` in KEY stands for every key of that section
    (``meshes.*.damping_ratio=0.025,0.04,0.1`` varies both meshes together)."""
    if not texts:
        raise AnalysisError('give at least one --vary KEY=V1,V2,...')
    out: list[Variation] = []
    tree = gearset.to_dict()
    seen: set[str] = set()
    for text in texts:
        key, sep, vals = text.partition('=')
        key = key.strip()
        if not sep or not key:
            raise AnalysisError(
                f'--vary {text!r}: expected KEY=V1,V2,... (e.g. meshes.*.damping_ratio=0.025,0.04)'
            )
        if (
            any(c.isspace() for c in key)
            or key.startswith('.')
            or key.endswith('.')
            or '..' in key
        ):
            raise AnalysisError(f'--vary {text!r}: bad key {key!r}')
        values = split_values(vals)
        if not vals.strip() or any(v == '' for v in values):
            raise AnalysisError(f'--vary {text!r}: empty value in the list')
        keys = tuple(_expand_key(key, tree))
        for k in keys:
            if k in seen:
                raise AnalysisError(f'--vary: key {k} is varied twice')
            seen.add(k)
        out.append(Variation(text, key, keys, tuple(values)))
    n = {len(v.values) for v in out}
    if len(n) != 1:
        raise AnalysisError(
            '--vary options vary in lockstep and need the same number of values; got '
            + ', '.join(f'{v.key}: {len(v.values)}' for v in out)
        )
    return out


@dataclass
class StudyCase:
    label: str
    overrides: tuple
    gearset: GearSet


def _short_key(key: str) -> str:
    parts = key.split('.')
    if len(parts) >= 2 and parts[-2].endswith(']'):
        return '.'.join(parts[-2:])
    return parts[-1]


def study_cases(
    gearset: GearSet, variations: Sequence[Variation], labels: Sequence[str] | None = None
) -> list[StudyCase]:
    """One validated gear set per value index (all variations applied in lockstep).
    Raises GearSetError (bad value, unknown key) before anything runs."""
    n = len(variations[0].values)
    if labels is not None and len(labels) != n:
        raise AnalysisError(f'--label given {len(labels)} times for {n} values')
    cases = []
    for i in range(n):
        ov = tuple(f'{k}={v.values[i]}' for v in variations for k in v.keys)
        gs = gearset.with_overrides(ov)
        if labels is not None:
            label = labels[i]
        else:
            label = ', '.join(f'{_short_key(v.key)} = {v.values[i]}' for v in variations)
        cases.append(StudyCase(label, ov, gs))
    return cases


@dataclass(eq=False)
class StudyResult:
    base: GearSet
    variations: list
    cases: list
    results: list  # SweepResult per case
    models: list
    speeds_rpm: np.ndarray

    def to_dict(self) -> dict:
        return {
            **{
                k: v
                for k, v in model_info(self.models[0]).items()
                if k
                in ('gearset', 'source', 'convention', 'excitation_hz_per_rpm', 'length_scale_m')
            },
            'planet': int(self.results[0].settings.get('planet', 0)) + 1 if self.results else 1,
            'base_overrides': list(self.base.overrides),
            'vary': [
                {'key': v.key, 'keys': list(v.keys), 'values': list(v.values)}
                for v in self.variations
            ],
            'speeds_rpm': [float(s) for s in self.speeds_rpm],
            'cases': [
                {
                    'label': c.label,
                    'overrides': list(c.overrides),
                    'metrics': {m: sweep_metrics(r, m, mo) for m in meshes_of(mo)},
                    'points': r.to_dict()['points'],
                    'jumps': r.to_dict()['jumps'],
                    'impact_regions': r.to_dict()['impact_regions'],
                }
                for c, r, mo in zip(self.cases, self.results, self.models)
            ],
        }

    def rows(self):
        for i, (c, r) in enumerate(zip(self.cases, self.results)):
            yield from sweep_rows(r, (i, c.label))


STUDY_HEADER = ['case', 'label'] + SWEEP_HEADER


def run_study(
    gearset: GearSet,
    cases: Sequence[StudyCase],
    variations,
    speeds_rpm,
    direction: str = 'both',
    transient_periods: int = 150,
    kept_periods: int = 50,
    planet: int = 0,
    convention: str | None = None,
    progress: ProgressFn = None,
) -> StudyResult:
    """A sweep for every case (one after the other; each sweep runs its branches in parallel)."""
    results, models = [], []
    for c in cases:
        model = build_model(c.gearset, convention=convention)
        models.append(model)
        results.append(
            run_sweep(
                model, speeds_rpm, direction, transient_periods, kept_periods, planet, progress
            )
        )
    return StudyResult(
        gearset,
        list(variations),
        list(cases),
        results,
        models,
        np.asarray(speeds_rpm, dtype=float),
    )


def plot_study(study: StudyResult, title: str | None = None):
    """Figs. 6-9 layout: the sweeps of every case overlaid (one colour per case; X_max and
    X_min, up branch solid, down branch dashed; impact points marked x, jumps o)."""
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
        _speed_secondary_axis(ax, _excitation_hz_per_rpm(study.models[0]))
        ax.legend(fontsize=8, loc='best')
        ax.grid(True, alpha=0.3)
    varied = '; '.join(v.key for v in study.variations)
    fig.suptitle(title or f'parameter study ({varied}): {_title(study.models[0])}', fontsize=10)
    return fig


# =========================================================================== bifurcation
@dataclass
class BifurcationPoint:
    speed_rpm: float
    direction: str
    period: int | None
    poincare: dict  # {mesh: (kept + 1,) X at the Poincare section}
    meshes: dict  # {mesh: {'max', 'min', 'impact'}}

    def distinct(self, mesh: str, tol: float = 1e-3) -> int:
        """Number of distinct Poincare values (clusters closer than tol x the range merge)."""
        x = np.sort(self.poincare[mesh])
        if x.size == 0:
            return 0
        span = max(float(x[-1] - x[0]), 1e-12)
        amp = max(abs(self.meshes[mesh]['max'] - self.meshes[mesh]['min']), 1e-12)
        return int(1 + np.sum(np.diff(x) > tol * max(span, amp)))


@dataclass
class BifurcationResult:
    points: list
    model: object
    settings: dict

    def to_dict(self) -> dict:
        return {
            **model_info(self.model),
            'planet': self.settings['planet'] + 1,
            'settings': self.settings,
            'points': [
                {
                    'speed_rpm': p.speed_rpm,
                    'direction': p.direction,
                    'period': p.period,
                    'meshes': {
                        m: {**p.meshes[m], 'distinct_poincare_points': p.distinct(m)}
                        for m in p.meshes
                    },
                }
                for p in self.points
            ],
        }

    def rows(self):
        for p in self.points:
            for m in p.meshes:
                for x in p.poincare[m]:
                    yield [p.speed_rpm, p.direction, p.period, m, float(x)]


BIFURCATION_HEADER = ['speed_rpm', 'direction', 'period', 'mesh', 'X_poincare']


def bifurcation(
    model,
    speeds_rpm,
    direction: str = 'up',
    transient_periods: int = 150,
    kept_periods: int = 64,
    planet: int = 0,
    progress: ProgressFn = None,
    first_transient_factor: float = 3.0,
) -> BifurcationResult:
    """Poincare points (X once per excitation period, ``kept_periods`` + 1 of them) vs speed,
    with continuation along each branch as in :func:`planetary_monitor.gearbox.sweep.sweep`."""
    if direction not in ('up', 'down', 'both'):
        raise AnalysisError("direction must be 'up', 'down' or 'both'")
    branches = continuation(
        model,
        speeds_rpm,
        direction,
        transient_periods,
        kept_periods,
        lambda sp, d, st: BifurcationPoint(
            sp,
            d,
            st.period,
            {m: np.asarray(st.poincare[m][planet]) for m in meshes_of(model)},
            st.mesh_summary(),
        ),
        planet=planet,
        progress=progress,
        first_transient_factor=first_transient_factor,
    )
    points = [p for pts, _ in branches.values() for p in sorted(pts, key=lambda q: q.speed_rpm)]
    settings = {
        'direction': direction,
        'transient_periods': int(transient_periods),
        'kept_periods': int(kept_periods),
        'planet': int(planet),
    }
    return BifurcationResult(points, model, settings)


def plot_bifurcation(result: BifurcationResult, title: str | None = None):
    """Poincare points X vs speed for each mesh (rows); up branch blue, down branch orange."""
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
        _speed_secondary_axis(ax, _excitation_hz_per_rpm(result.model))
        ax.legend(fontsize=8, markerscale=6, loc='best')
        ax.grid(True, alpha=0.3)
    fig.suptitle(title or f'bifurcation diagram: {_title(result.model)}', fontsize=10)
    return fig


# =========================================================================== metrics
def resonance_peaks(
    speeds: np.ndarray, amplitude: np.ndarray, prominence: float = 0.15
) -> list[float]:
    """Speeds of the local maxima of a peak-to-peak amplitude curve whose prominence is at
    least ``prominence`` x the curve's range (scipy.signal.find_peaks), highest first."""
    from scipy.signal import find_peaks

    a = np.asarray(amplitude, dtype=float)
    if a.size < 3 or not np.all(np.isfinite(a)):
        return []
    rng = float(np.max(a) - np.min(a))
    if rng <= 1e-12:
        return []
    # pad so a maximum at the ends counts
    ap = np.r_[np.min(a) - rng, a, np.min(a) - rng]
    idx, props = find_peaks(ap, prominence=prominence * rng)
    idx = idx - 1
    order = np.argsort(-a[idx])
    return [float(speeds[i]) for i in idx[order]]


def sweep_metrics(result: SweepResult, mesh: str, model=None) -> dict:
    """Nonlinearity measures of one mesh in a sweep: jumps, impact ranges (total width in
    rpm, per branch), largest up/down hysteresis gap, the extremes of X_max / X_min over
    both branches, and, on the up branch (else the down branch): the peak-to-peak amplitude
    (max and where), the mean level and the resonance peaks; the periods seen."""
    jumps = [j for j in result.jumps if j.mesh == mesh]
    regs = [r for r in result.impact_regions if r.mesh == mesh]
    speeds = np.array(sorted({p.speed_rpm for p in result.points}))
    step = float(np.min(np.diff(speeds))) if speeds.size > 1 else 0.0
    width = {}
    for d in ('up', 'down'):
        width[d] = float(sum(r.end_rpm - r.start_rpm + step for r in regs if r.direction == d))
    up = result.branch('up') or result.branch('down')
    s, xmax, xmin = result.curve(mesh, up[0].direction) if up else (np.zeros(0),) * 3
    amp = xmax - xmin
    gap = 0.0
    gap_all = 0.0
    if result.branch('up') and result.branch('down'):
        _, a1, b1 = result.curve(mesh, 'up')
        _, a2, b2 = result.curve(mesh, 'down')
        d = np.maximum(np.abs(a1 - a2), np.abs(b1 - b2))
        both = np.array(
            [
                p.period is not None and q.period is not None
                for p, q in zip(result.branch('up'), result.branch('down'))
            ]
        )
        gap_all = float(np.max(d)) if d.size else 0.0
        gap = float(np.max(d[both])) if both.any() else 0.0
    periods = sorted({p.period for p in result.points if p.period is not None})
    n_np = sum(1 for p in result.points if p.period is None)
    impacts = sorted({p.meshes[mesh]['impact'] for p in result.points}, key=IMPACT_KINDS.index)
    free = [p.meshes[mesh]['min'] for p in result.points if p.meshes[mesh]['impact'] == 'none']
    out = {
        'n_jumps': len(jumps),
        'jump_speeds_rpm': sorted({float(j.speed_rpm) for j in jumps}),
        'jumps': [
            {
                'direction': j.direction,
                'speed_rpm': float(j.speed_rpm),
                'from': j.from_impact,
                'to': j.to_impact,
            }
            for j in jumps
        ],
        'impact_regions': [r.to_dict() for r in regs],
        'impact_width_rpm': width,  # per branch: sum of (end - start + step) of its ranges
        'speed_step_rpm': step,
        'impact_kinds': impacts,
        'hysteresis_gap': gap,  # where both branches are periodic
        'hysteresis_gap_all': gap_all,  # including non-periodic points
        'max_peak_to_peak': float(np.max(amp)) if amp.size else float('nan'),
        'max_peak_to_peak_at_rpm': float(s[int(np.argmax(amp))]) if amp.size else float('nan'),
        'mean_level': float(np.mean(0.5 * (xmax + xmin))) if amp.size else float('nan'),
        'max_x_max': float(max(p.meshes[mesh]['max'] for p in result.points))
        if amp.size
        else float('nan'),
        'min_x_min': float(min(p.meshes[mesh]['min'] for p in result.points))
        if amp.size
        else float('nan'),
        'min_x_min_in_contact': float(min(free))
        if free
        else float('nan'),  # over points without contact loss
        'resonance_peaks_rpm': resonance_peaks(s, amp) if amp.size else [],
        'periods': periods,
        'non_periodic_points': n_np,
    }
    if model is not None:
        out['backlash_over_bc'] = _backlash(model, mesh)
    return out
