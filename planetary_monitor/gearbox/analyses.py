"""Analyses of the nonlinear gear models (ROS-free): steady-state time response with its
phase portrait and spectrum, speed sweeps (X_max / X_min with jumps and impact regions),
parameter studies (overlaid sweeps), Poincare bifurcation diagrams, and the metrics the
paper reproduction (:mod:`planetary_monitor.reproduction`) compares with the seed paper's
claims.

Everything here computes and returns data (dataclasses with ``to_dict()``); the figures are
drawn by :mod:`planetary_monitor.gearbox.plots` and the CSV/JSON files written by
:mod:`planetary_monitor.gearbox.export`; the ``planetary-monitor`` subcommands ``simulate``,
``sweep``, ``study`` and ``bifurcation`` (planetary_monitor.commands) parse the arguments and
tie the three together. Every function works with any model of
:func:`planetary_monitor.gearbox.model.build_model` (kinds planetary, mesh_oscillators,
oscillator): the meshes reported are the model's ``mesh_groups`` (:func:`meshes_of`).

Quantities (the conventions of :mod:`planetary_monitor.gearbox.steady_state`):

- X = (delta - e) / b_c, the relative mesh deflection of one planet's mesh in units of the
  nominal length b_c (gear-set ``nondimensional.length_scale_m``), the argument of the
  backlash dead zone; the mesh is in drive-flank contact for X > b / b_c.
- dX/dtau = (delta' - e') / (b_c omega_n), tau = omega_n t (Eq. 13), ``model.omega_n``.
- The excitation (mesh) frequency of the simulation is f_exc = omega_m / 2 pi: the
  kinematic mesh frequency f_m in the ``physical`` convention, f_m / 2 pi in the
  ``paper`` convention (model-notes item 7). Spectral orders are multiples of f_exc.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.signal import find_peaks

from planetary_monitor.dsp.indicators import peak_near
from planetary_monitor.dsp.spectrum import Spectrum, amplitude_spectrum
from planetary_monitor.errors import AnalysisError
from planetary_monitor.gearbox.gearset import GearSet, bundled_gearsets
from planetary_monitor.gearbox.model import build_model
from planetary_monitor.gearbox.solvers import SimState
from planetary_monitor.gearbox.steady_state import (
    IMPACT_KINDS,
    SteadyState,
    classify_impact,
    steady_state,
)
from planetary_monitor.gearbox.sweep import SweepResult, continuation, sweep
from planetary_monitor.units import TWO_PI

__all__ = [
    'MESHES',
    'MESH_LABELS',
    'FRACTIONS',
    'meshes_of',
    'mesh_label',
    'model_info',
    'speed_grid',
    'TimeResponse',
    'time_response',
    'fractional_peaks',
    'run_sweep',
    'Variation',
    'StudyCase',
    'StudyResult',
    'parse_vary',
    'split_values',
    'study_cases',
    'run_study',
    'BifurcationPoint',
    'BifurcationResult',
    'bifurcation',
    'sweep_metrics',
    'resonance_peaks',
    'excitation_hz_per_rpm',
    'backlash_over_bc',
    'oscillations_per_period',
    'RegimeMap',
    'regime_map',
    'AnalysisError',
]

MESHES = ('sun_planet', 'ring_planet')


MESH_LABELS = {
    'sun_planet': 'sun–planet (external) mesh',
    'ring_planet': 'ring–planet (internal) mesh',
}


FRACTIONS = (0.25, 0.5, 0.75, 1.0)


PEAK_SNR_DB = 10.0


PEAK_LEVEL_DB = -40.0


PEAK_TOLERANCE = 0.04


MAX_POINTS = 20000


ProgressFn = Callable[[int], None] | None


def speed_grid(start: float, stop: float, step: float) -> np.ndarray:
    """A uniform speed grid start, start + step, ..., up to and including ``stop``.

    ``stop`` is included when it lies on the grid to within 1e-9 step.

    Parameters
    ----------
    start : float
        First speed [rpm], > 0.
    stop : float
        Last speed [rpm], >= start.
    step : float
        Spacing [rpm], > 0.

    Returns
    -------
    ndarray
        The speeds [rpm].

    Raises
    ------
    AnalysisError
        If a value is not finite, start <= 0, stop < start, step <= 0, or the grid would
        have more than ``MAX_POINTS`` (20000) speeds; the message names the CLI option.
    """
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


def meshes_of(model) -> tuple[str, ...]:
    """The mesh groups a model reports, in order.

    Parameters
    ----------
    model : DynamicModel
        The model.

    Returns
    -------
    tuple of str
        ``('sun_planet', 'ring_planet')`` for the planetary and mesh-oscillator kinds,
        ``('mesh',)`` for a single oscillator.
    """
    return tuple(model.mesh_groups)


def mesh_label(mesh: str) -> str:
    """Human-readable name of a mesh group, for figure titles.

    Parameters
    ----------
    mesh : str
        Mesh group.

    Returns
    -------
    str
        E.g. ``'sun–planet (external) mesh'``; ``'<mesh> oscillator'`` for other groups.
    """
    return MESH_LABELS.get(mesh, f'{mesh} oscillator')


def excitation_hz_per_rpm(model) -> float:
    """Simulated mesh-excitation frequency per unit of speed, f_exc / n = w_m / (2 pi n).

    Evaluated at n = 1000 (the excitation is proportional to the speed): 0.24 Hz/rpm for
    dong2021 in the physical convention (f_exc = f_m), 0.24 / 2 pi in the paper convention
    (w_m = f_m numerically, model-notes item 7).

    Parameters
    ----------
    model : DynamicModel
        The model.

    Returns
    -------
    float
        f_exc / n [Hz/rpm].
    """
    return float(model.excitation_omega(1000.0)) / TWO_PI / 1000.0


def backlash_over_bc(model, mesh: str, planet: int = 0) -> float:
    """Nondimensional backlash b / b_c of one planet's mesh: the contact edge of X.

    Parameters
    ----------
    model : DynamicModel
        The model (b from ``system.clearance``, b_c = ``length_scale_m``).
    mesh : str
        Mesh group.
    planet : int, optional
        Planet index (0 = planet 1).

    Returns
    -------
    float
        b / b_c; the mesh is in drive-flank contact while X > b / b_c.
    """
    idx = model.mesh_groups[mesh][planet]
    return float(model.system.clearance[idx]) / model.length_scale_m


def portable_source(source: str) -> str:
    """A gear set's source as a JSON document may keep it: a bundled file as
    ``config/gearsets/<name>.yaml`` (no path of the machine that ran it), anything else as
    given."""
    path = Path(source)
    for name, bundled in bundled_gearsets().items():
        if path.is_file() and bundled.is_file() and path.resolve() == bundled.resolve():
            return f'config/gearsets/{name}.yaml'
    return str(source)


def model_info(model) -> dict:
    """The identity of a model for JSON documents.

    Parameters
    ----------
    model : DynamicModel
        A model built from a gear set (``model.gearset``).

    Returns
    -------
    dict
        Gear-set name, portable source path, overrides, excitation convention, f_exc per
        rpm and f_m per rpm [Hz/rpm], b_c [m], omega_n [rad/s], kind, reported meshes, b / b_c
        per mesh and ``model.describe()``.
    """
    gs = model.gearset
    return {
        'gearset': gs.name,
        'source': portable_source(gs.source),
        'overrides': list(gs.overrides),
        'convention': model.convention,
        'excitation_hz_per_rpm': excitation_hz_per_rpm(model),
        'mesh_hz_per_rpm': float(model.mesh_frequency_hz(1000.0)) / 1000.0,
        'length_scale_m': model.length_scale_m,
        'omega_n_rad_s': float(model.omega_n),
        'kind': gs.kind,
        'meshes_reported': list(meshes_of(model)),
        'backlash_over_bc': {m: backlash_over_bc(model, m) for m in meshes_of(model)},
        'model': model.describe(),
    }


@dataclass(eq=False)
class TimeResponse:
    """Steady-state response at one speed, for one planet's meshes (:func:`time_response`).

    S is the number of samples of the kept window.

    Attributes
    ----------
    model : DynamicModel
        The model.
    steady : SteadyState
        The underlying steady state (all planets, the states, the final state).
    speed_rpm : float
        Input speed [rpm] (Omega for ``kind: oscillator``).
    planet : int
        The planet reported (0 = planet 1).
    X : dict of str to ndarray, shape (S,)
        Relative mesh deflection X = (delta - e) / b_c per mesh.
    dX : dict of str to ndarray, shape (S,)
        dX/dtau = (delta' - e') / (b_c omega_n), tau = omega_n t (Eq. 13).
    poincare : dict of str to ndarray, shape (kept_periods + 1,)
        X at every integer excitation phase.
    spectra : dict of str to Spectrum
        Amplitude spectrum of delta - e [um] over the kept window (one Hann segment).
    peaks : dict of str to list of dict
        The fractional lines r f_exc (:func:`fractional_peaks`).
    """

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
        """JSON summary (the ``simulate --json`` document).

        Returns
        -------
        dict
            :func:`model_info`, speed, planet (from 1), f_m and f_exc [Hz], period, the period
            test's mismatches, per mesh X_max / X_min / contact class / b / b_c (reported planet
            and every planet), the spectral peaks and the integration settings.
        """
        st = self.steady
        meshes = {}
        for m in meshes_of(self.model):
            b = backlash_over_bc(self.model, m, self.planet)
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


def fractional_peaks(
    spectrum: Spectrum, excitation_hz: float, fractions: Sequence[float] = FRACTIONS
) -> list[dict]:
    """The spectral lines at fractions of the excitation frequency, r f_exc.

    For each r: the local maximum within +-4 % of f_exc of r f_exc
    (:func:`planetary_monitor.dsp.indicators.peak_near`, noise floor over +-max(0.2 f_exc,
    5 bins)), its amplitude, SNR over the local floor and level re the line at 1.0 f_exc.
    A line is ``present`` when it is a local maximum inside the window with SNR >= 10 dB and
    level >= -40 dB re the 1.0 f_exc line (the paper's Tables 4-6 list 0.25, 0.5, 0.75 and
    1 f_m).

    Parameters
    ----------
    spectrum : Spectrum
        Amplitude spectrum (of delta - e [um] in :func:`time_response`).
    excitation_hz : float
        Simulated excitation frequency f_exc [Hz].
    fractions : sequence of float, optional
        The r (default 0.25, 0.5, 0.75, 1.0).

    Returns
    -------
    list of dict
        Per r: ``fraction``, ``expected_hz``, ``frequency_hz`` (found), ``order`` (found /
        f_exc), ``amplitude_um``, ``level_db_re_fexc``, ``snr_db``, ``present``.
    """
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
    """Steady-state time response at one speed, with phase portrait and spectra.

    A :func:`planetary_monitor.gearbox.steady_state.steady_state` after
    ``transient_periods`` periods, sampled over ``kept_periods`` periods; per mesh of the
    reported planet X, dX/dtau, the Poincare points and the amplitude spectrum of delta - e
    [um] as one Hann segment over the whole kept window (with an integer number of periods,
    every harmonic of f_exc / k for k dividing ``kept_periods`` lies on a bin), and the
    fractional lines (:func:`fractional_peaks`).

    Parameters
    ----------
    model : DynamicModel
        The model.
    speed_rpm : float
        Input speed [rpm] (Omega for ``kind: oscillator``).
    transient_periods : int, optional
        Excitation periods discarded (default 300).
    kept_periods : int, optional
        Excitation periods analysed (default 128).
    samples_per_period : int, optional
        Samples per excitation period (default 64; the sample rate is f_exc x this).
    planet : int, optional
        The planet reported (0 = planet 1).
    initial_state : SimState, optional
        Start (default the static equilibrium).

    Returns
    -------
    TimeResponse
        The response.
    """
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


def run_sweep(
    model,
    speeds_rpm,
    direction: str = 'both',
    transient_periods: int = 150,
    kept_periods: int = 50,
    planet: int = 0,
    progress: ProgressFn = None,
) -> SweepResult:
    """A speed sweep with the analysis defaults (:func:`planetary_monitor.gearbox.sweep.sweep`).

    Parameters
    ----------
    model : DynamicModel
        The model.
    speeds_rpm : array_like
        Speeds [rpm] (Omega for ``kind: oscillator``).
    direction : {'both', 'up', 'down'}, optional
        Branches (default both).
    transient_periods : int, optional
        Excitation periods discarded per point (default 150).
    kept_periods : int, optional
        Excitation periods analysed per point (default 50).
    planet : int, optional
        Whose meshes the points report (0 = planet 1).
    progress : callable, optional
        Called with 1 after every point.

    Returns
    -------
    SweepResult
        The sweep.
    """
    return sweep(
        model,
        speeds_rpm,
        direction=direction,
        transient_periods=transient_periods,
        kept_periods=kept_periods,
        planet=planet,
        progress=progress,
    )


@dataclass(frozen=True)
class Variation:
    """One ``--vary KEY=V1,V2,...`` option of a parameter study.

    Attributes
    ----------
    text : str
        The option as given.
    key : str
        The dotted key as given (may contain ``*``).
    keys : tuple of str
        The dotted keys it sets, ``*`` expanded over the section's keys.
    values : tuple of str
        The values, as YAML text (applied through the gear-set overrides).
    """

    text: str
    key: str
    keys: tuple
    values: tuple


def split_values(text: str) -> list[str]:
    """Split a value list on the commas outside brackets, braces and quotes.

    Parameters
    ----------
    text : str
        E.g. ``'0,[1, 2],{a: 1}'`` (3 items).

    Returns
    -------
    list of str
        The items, stripped.

    Raises
    ------
    AnalysisError
        On unbalanced brackets or quotes.
    """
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
    """Parse the repeated ``--vary KEY=V1,V2,...`` options of a study.

    Several options vary in lockstep and need the same number of values; ``*`` in KEY stands
    for every key of that section (``meshes.*.damping_ratio=0.025,0.04,0.1`` varies both
    meshes together).

    Parameters
    ----------
    texts : sequence of str
        The options.
    gearset : GearSet
        The base gear set (for expanding ``*``).

    Returns
    -------
    list of Variation
        One per option.

    Raises
    ------
    AnalysisError
        If there is no option, one is malformed (no ``=``, bad key, empty value), a key is
        varied twice, ``*`` does not stand for a section, or the value counts differ.
    """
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
    """One case of a parameter study: a validated gear set with the overrides of one value
    index.

    Attributes
    ----------
    label : str
        Legend label (``--label``, or ``key = value, ...``).
    overrides : tuple of str
        The ``dotted.key=value`` overrides of the case.
    gearset : GearSet
        The base gear set with them applied.
    """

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
    """One validated gear set per value index of the variations (applied in lockstep).

    Every case is validated before anything runs, so a bad value or an unknown key fails
    at once.

    Parameters
    ----------
    gearset : GearSet
        The base gear set.
    variations : sequence of Variation
        From :func:`parse_vary`.
    labels : sequence of str, optional
        One label per case (default ``key = value, ...``).

    Returns
    -------
    list of StudyCase
        The cases.

    Raises
    ------
    AnalysisError
        If the number of labels differs from the number of values.
    GearSetError
        If a case's gear set fails validation.
    """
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
    """Result of :func:`run_study`: one sweep per case.

    Attributes
    ----------
    base : GearSet
        The base gear set.
    variations : list of Variation
        The varied keys and values.
    cases : list of StudyCase
        The cases.
    results : list of SweepResult
        One sweep per case.
    models : list of DynamicModel
        One model per case.
    speeds_rpm : ndarray
        The speed grid [rpm].
    """

    base: GearSet
    variations: list
    cases: list
    results: list  # SweepResult per case
    models: list
    speeds_rpm: np.ndarray

    def to_dict(self) -> dict:
        """The ``study --json`` document.

        Returns
        -------
        dict
            Gear-set identity, planet (from 1), base overrides, the variations, the speeds, and
            per case its label, overrides, :func:`sweep_metrics` per mesh, points, jumps and
            impact regions.
        """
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
    """Run a sweep for every case of a parameter study, one case after the other.

    Each sweep runs its up and down branches in parallel threads.

    Parameters
    ----------
    gearset : GearSet
        The base gear set.
    cases : sequence of StudyCase
        From :func:`study_cases`.
    variations : sequence of Variation
        The variations behind the cases (recorded on the result).
    speeds_rpm : array_like
        Speeds [rpm].
    direction : {'both', 'up', 'down'}, optional
        Branches (default both).
    transient_periods : int, optional
        Excitation periods discarded per point (default 150).
    kept_periods : int, optional
        Excitation periods analysed per point (default 50).
    planet : int, optional
        Whose meshes the points report (0 = planet 1).
    convention : {'physical', 'paper'}, optional
        Excitation convention (default the gear set's).
    progress : callable, optional
        Called with 1 after every point of every sweep.

    Returns
    -------
    StudyResult
        The sweeps.
    """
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


@dataclass
class BifurcationPoint:
    """One speed of a Poincare bifurcation diagram.

    Attributes
    ----------
    speed_rpm : float
        Input speed [rpm].
    direction : str
        Branch, ``'up'`` or ``'down'``.
    period : int or None
        Period in mesh cycles, None if not periodic.
    poincare : dict of str to ndarray, shape (kept_periods + 1,)
        X at the Poincare section, per mesh of the reported planet.
    meshes : dict
        ``{mesh: {'max', 'min', 'impact'}}`` of the reported planet.
    """

    speed_rpm: float
    direction: str
    period: int | None
    poincare: dict  # {mesh: (kept + 1,) X at the Poincare section}
    meshes: dict  # {mesh: {'max', 'min', 'impact'}}

    def distinct(self, mesh: str, tol: float = 1e-3) -> int:
        """Number of distinct Poincare values of one mesh (a period-k response has k).

        Sorted values closer than ``tol`` x max(their range, X_max - X_min) merge into one.

        Parameters
        ----------
        mesh : str
            Mesh group.
        tol : float, optional
            Relative merge distance (default 1e-3).

        Returns
        -------
        int
            The count (0 without points).
        """
        x = np.sort(self.poincare[mesh])
        if x.size == 0:
            return 0
        span = max(float(x[-1] - x[0]), 1e-12)
        amp = max(abs(self.meshes[mesh]['max'] - self.meshes[mesh]['min']), 1e-12)
        return int(1 + np.sum(np.diff(x) > tol * max(span, amp)))


@dataclass
class BifurcationResult:
    """Result of :func:`bifurcation`.

    Attributes
    ----------
    points : list of BifurcationPoint
        Per branch in ascending speed.
    model : DynamicModel
        The model.
    settings : dict
        Direction, transient and kept periods, planet.
    """

    points: list
    model: object
    settings: dict

    def to_dict(self) -> dict:
        """The ``bifurcation --json`` document: model identity, planet (from 1), settings, and per
        point the speed, direction, period and per mesh X_max / X_min / contact class with the
        number of distinct Poincare points.
        """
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
    """Poincare bifurcation diagram: X at the section against the speed.

    ``kept_periods`` + 1 Poincare points per speed, with continuation along each branch as
    in :func:`planetary_monitor.gearbox.sweep.sweep`.

    Parameters
    ----------
    model : DynamicModel
        The model.
    speeds_rpm : array_like
        Speeds [rpm] (Omega for ``kind: oscillator``).
    direction : {'up', 'down', 'both'}, optional
        Branches (default up).
    transient_periods : int, optional
        Excitation periods discarded per point (default 150).
    kept_periods : int, optional
        Excitation periods kept per point (default 64).
    planet : int, optional
        The planet reported (0 = planet 1).
    progress : callable, optional
        Called with 1 after every point.
    first_transient_factor : float, optional
        Transient multiplier of a branch's first point (default 3).

    Returns
    -------
    BifurcationResult
        The points.

    Raises
    ------
    AnalysisError
        If ``direction`` is not one of the three.
    """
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


def resonance_peaks(
    speeds: np.ndarray, amplitude: np.ndarray, prominence: float = 0.15
) -> list[float]:
    """Speeds of the resonance peaks of an amplitude-against-speed curve.

    The local maxima (scipy.signal.find_peaks; the curve padded so that a maximum at either
    end counts) whose prominence is at least ``prominence`` x the curve's range.

    Parameters
    ----------
    speeds : array_like
        Speeds [rpm], ascending.
    amplitude : array_like
        Peak-to-peak amplitude X_max - X_min at those speeds (in b_c).
    prominence : float, optional
        Smallest prominence as a fraction of max - min (default 0.15).

    Returns
    -------
    list of float
        Peak speeds [rpm], highest amplitude first; empty for fewer than 3 points, a flat
        curve or non-finite values.
    """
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
    """Nonlinearity measures of one mesh in a sweep (the numbers the paper reproduction
    compares with the paper's claims).

    Parameters
    ----------
    result : SweepResult
        The sweep.
    mesh : str
        Mesh group.
    model : DynamicModel, optional
        When given, b / b_c of the mesh is added.

    Returns
    -------
    dict
        ``n_jumps``, ``jump_speeds_rpm``, ``jumps``; ``impact_regions``,
        ``impact_width_rpm`` per branch (sum of end - start + one speed step [rpm]),
        ``speed_step_rpm``, ``impact_kinds``; ``hysteresis_gap`` (largest up/down difference
        of X_max or X_min where both are periodic) and ``hysteresis_gap_all``;
        on the up branch (else the down branch) ``max_peak_to_peak``,
        ``max_peak_to_peak_at_rpm``, ``mean_level`` (mean of (X_max + X_min) / 2) and
        ``resonance_peaks_rpm``; over both branches ``max_x_max``, ``min_x_min``,
        ``min_x_min_in_contact``; ``periods`` seen and ``non_periodic_points``. X in b_c.
    """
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
        out['backlash_over_bc'] = backlash_over_bc(model, mesh)
    return out


# =========================================================================== oscillation counts
def oscillations_per_period(
    x: np.ndarray, samples_per_period: int, rel_prominence: float = 0.05
) -> float:
    """Mean number of oscillations of a steady-state signal per excitation period.

    Counts the local maxima of ``x`` whose prominence is at least ``rel_prominence`` times
    its peak-to-peak range (:func:`scipy.signal.find_peaks`), divided by the number of
    excitation periods the signal spans, len(x) / samples_per_period. A period-1 response
    (in the Poincare sense) can oscillate k times per period when the k-th excitation
    harmonic drives it near resonance (k Omega ~ 1): the count tells the two apart.

    Parameters
    ----------
    x : numpy.ndarray
        Samples of the signal over whole excitation periods (e.g. ``TimeResponse.X[mesh]``).
    samples_per_period : int
        Samples per excitation period.
    rel_prominence : float
        Smallest prominence of a counted maximum, as a fraction of max(x) - min(x).

    Returns
    -------
    float
        Oscillations per excitation period (0 for a constant signal).
    """
    x = np.asarray(x, dtype=float)
    n_periods = x.size / float(samples_per_period)
    span = float(np.ptp(x)) if x.size else 0.0
    if n_periods <= 0 or span <= 1e-12:
        return 0.0
    # wrap one period so that a maximum at the window edge counts once
    xx = np.concatenate((x[-samples_per_period:], x, x[:samples_per_period]))
    idx, _ = find_peaks(xx, prominence=rel_prominence * span)
    idx = idx - samples_per_period
    return float(np.sum((idx >= 0) & (idx < x.size)) / n_periods)


# =========================================================================== regime maps
@dataclass(eq=False)
class RegimeMap:
    """The smallest X_min of each mesh over a speed window, on a grid of two parameters
    (:func:`regime_map`).

    Attributes
    ----------
    key_a, key_b : str
        The two varied gear-set keys.
    values_a, values_b : tuple
        Their values.
    speeds_rpm : ndarray
        The speed window [rpm].
    x_min : dict of str to ndarray, shape (len(values_a), len(values_b))
        Smallest X_min = min (delta - e) / b_c per mesh over the window.
    backlash_over_bc : dict of str to float
        b / b_c per mesh; ``contact_lost`` is X_min <= b / b_c.
    gearset_name : str
        The base gear set.
    convention : str
        Excitation convention of the models.
    """

    key_a: str
    values_a: tuple
    key_b: str
    values_b: tuple
    speeds_rpm: np.ndarray
    x_min: dict
    backlash_over_bc: dict
    gearset_name: str
    convention: str

    @property
    def contact_lost(self) -> dict:
        return {m: v <= self.backlash_over_bc[m] for m, v in self.x_min.items()}

    def to_dict(self) -> dict:
        """JSON form: keys, values, speeds, ``x_min`` and ``contact_lost`` per mesh, b / b_c."""
        return {
            'gearset': self.gearset_name,
            'convention': self.convention,
            'key_a': self.key_a,
            'values_a': list(self.values_a),
            'key_b': self.key_b,
            'values_b': list(self.values_b),
            'speeds_rpm': [float(s) for s in self.speeds_rpm],
            'x_min': {m: v.tolist() for m, v in self.x_min.items()},
            'backlash_over_bc': dict(self.backlash_over_bc),
            'contact_lost': {m: v.tolist() for m, v in self.contact_lost.items()},
        }


def regime_map(
    gearset: GearSet,
    key_a: str,
    values_a: Sequence,
    key_b: str,
    values_b: Sequence,
    speeds_rpm,
    meshes: Sequence[str] | None = None,
    convention: str | None = None,
    transient_periods: int = 150,
    kept_periods: int = 50,
    progress: ProgressFn = None,
) -> RegimeMap:
    """Smallest X_min over ``speeds_rpm`` (one up sweep with continuation) for every pair
    of values of two gear-set keys.

    For each (a, b) the gear set gets ``key_a=a`` and ``key_b=b`` (dotted keys; ``*``
    expands over a section as in :func:`parse_vary`, e.g. ``meshes.*.damping_ratio``), its
    model sweeps the window upwards, and the smallest X_min = min (delta - e) / b_c of each
    mesh (planet 1) is kept. X_min <= b / b_c means contact loss in the window.

    Parameters
    ----------
    gearset : GearSet
        The base gear set (any dynamic kind).
    key_a, key_b : str
        The two varied keys.
    values_a, values_b : sequence
        Their values (YAML scalars).
    speeds_rpm : array_like
        The speed window (rpm; Omega for ``kind: oscillator``).
    meshes : sequence of str, optional
        Mesh groups kept (default all).
    convention : str, optional
        'physical' or 'paper' (default the gear set's).
    transient_periods, kept_periods : int
        Excitation periods per sweep point.
    progress : callable, optional
        Called with 1 after every sweep point.

    Returns
    -------
    RegimeMap
    """
    tree = gearset.to_dict()
    keys_a = _expand_key(key_a, tree)
    keys_b = _expand_key(key_b, tree)
    out: dict[str, np.ndarray] = {}
    backlash: dict[str, float] = {}
    conv = None
    for i, a in enumerate(values_a):
        for j, b in enumerate(values_b):
            ov = [f'{k}={a}' for k in keys_a] + [f'{k}={b}' for k in keys_b]
            model = build_model(gearset.with_overrides(ov), convention=convention)
            conv = model.convention
            res = sweep(
                model,
                speeds_rpm,
                direction='up',
                transient_periods=transient_periods,
                kept_periods=kept_periods,
                progress=progress,
            )
            for m in meshes or meshes_of(model):
                out.setdefault(m, np.full((len(values_a), len(values_b)), np.nan))
                out[m][i, j] = min(p.meshes[m]['min'] for p in res.points)
                backlash[m] = backlash_over_bc(model, m)
    return RegimeMap(
        key_a,
        tuple(values_a),
        key_b,
        tuple(values_b),
        np.asarray(speeds_rpm, dtype=float),
        out,
        backlash,
        gearset.name,
        str(conv),
    )
