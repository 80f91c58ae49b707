"""The model runs of the reproduction (computing only): for each excitation convention the
modal table, the time responses of Figs. 3-4, the Fig. 5 sweep, the Sect. 4.2 studies
(Figs. 6-9), the spectra (Figs. 15-17), the bifurcation diagram, and the context and
sensitivity runs. Figures are made through the ``draw`` callback (report.FigureWriter),
so nothing here plots; the result is a JSON-able dict that verdicts and report read."""

from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path

import numpy as np

from planetary_monitor.gearbox.analyses import (
    MESHES,
    bifurcation,
    excitation_hz_per_rpm,
    model_info,
    oscillations_per_period,
    parse_vary,
    regime_map,
    run_study,
    run_sweep,
    study_cases,
    sweep_metrics,
    time_response,
)
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.modal import damped_modes, mesh_mode_shares, n_real_eigenvalues
from planetary_monitor.gearbox.model import build_model
from planetary_monitor.reproduction.settings import (
    ANCHOR_PROBE_FACTOR,
    CONTEXT_GEARSET,
    CONVENTIONS,
    GAMMA_RS_BASE,
    GAMMA_RS_VARY,
    GEARSET,
    MAP_DAMPING_KEY,
    MAP_FORCE_KEY,
    MAP_TE_KEY,
    NO_PLANET_CLEARANCE,
    PERIOD_SPEEDS,
    SENSITIVITY,
    SPECTRUM_SPEEDS,
    STUDIES,
    UNCOUPLED,
    UNCOUPLED_GEARSET,
    Progress,
    Settings,
)

__all__ = ['run_convention', 'run_all', 'anchor_probe', 'ROOT']

#: the source tree (gear-set paths in the report are given relative to it)
ROOT = Path(__file__).resolve().parents[2]


def _mass_ranges(model) -> dict:
    """[min, max] of the translational masses and of the rotational equivalent masses
    I / r^2 (the u coordinates) [kg]."""
    names, mass = model.structure.dof_names, model.system.mass
    rot = [float(m) for n, m in zip(names, mass) if n.endswith('.u')]
    tr = [float(m) for n, m in zip(names, mass) if not n.endswith('.u')]
    return {'rotational': [min(rot), max(rot)], 'translational': [min(tr), max(tr)]}


def anchor_probe(gs, conv: str, base: dict) -> dict:
    """The lowest mode ``base`` (of the gear-set file, with its carrier torsional anchor)
    against the lowest mode with a 4x stiffer anchor.

    A mode of the rigid train turning on the anchor scales as ``f ~ sqrt(k_anchor / m)``,
    so a 4x stiffer anchor doubles it (``ratio`` 2); a mode that does not involve the
    anchor keeps ``ratio`` near 1.

    Parameters
    ----------
    gs : GearSet
        The coupled gear set.
    conv : str
        Excitation convention, ``'physical'`` or ``'paper'``.
    base : dict
        The lowest damped mode of ``gs`` (``frequency_hz`` [Hz]).

    Returns
    -------
    dict
        ``stiffness_n_per_m`` [N/m], ``damping_n_s_per_m`` [N s/m] of the anchor,
        ``lowest_mode_hz``, ``lowest_mode_hz_stiffer_anchor`` [Hz] and their ``ratio``.
    """
    k = float(gs.supports.carrier.torsional_stiffness_n_per_m)
    stiff = damped_modes(
        build_model(
            gs.with_overrides(
                [f'supports.carrier.torsional_stiffness_n_per_m={ANCHOR_PROBE_FACTOR * k!r}']
            ),
            convention=conv,
        ).system
    )[0]
    return {
        'stiffness_n_per_m': k,
        'damping_n_s_per_m': float(gs.supports.carrier.torsional_damping_n_s_per_m),
        'lowest_mode_hz': base['frequency_hz'],
        'lowest_mode_hz_stiffer_anchor': stiff['frequency_hz'],
        'ratio': stiff['frequency_hz'] / base['frequency_hz'],
    }


def run_convention(
    conv: str, st: Settings, draw, log: Progress, gearsets: dict, column: str | None = None
) -> dict:
    """Every run of one column of the report on the gear sets ``gearsets`` (name ->
    GearSet): the coupled model in the excitation convention ``conv`` ('physical' |
    'paper'), or, with ``column='uncoupled'``, the mesh-oscillator reading
    (:data:`UNCOUPLED_GEARSET`, its own convention).

    Parameters
    ----------
    conv : str
        Excitation convention, ``'physical'`` or ``'paper'``.
    st : Settings
        Grids and periods of the run.
    draw : callable
        ``draw(file_name, plot_name, *data)`` makes each figure and returns its file name
        (:class:`planetary_monitor.reproduction.report.FigureWriter`).
    log : Progress
        Progress messages.
    gearsets : dict of str to GearSet
        The loaded gear sets, by name.
    column : str, optional
        ``'uncoupled'`` for the mesh-oscillator column; default the column ``conv``.

    Returns
    -------
    dict
        The numbers the verdicts and the report use (JSON-able): model, modes, time
        responses, sweeps, spectra, bifurcation diagrams, studies, regime maps.
    """
    label = column or conv
    coupled = label != UNCOUPLED
    gs = gearsets[GEARSET if coupled else UNCOUPLED_GEARSET]
    model = build_model(gs, convention=conv if coupled else None)
    modes = damped_modes(model.system)
    res: dict = {
        'convention': label,
        'excitation_convention': model.convention,
        'model': model_info(model),
        'modes': modes,
        'n_real_eigenvalues': n_real_eigenvalues(model.system),
        'anchor': anchor_probe(gs, conv, modes[0]) if coupled else None,
        'pressure_angles_deg': [
            float(gs.geometry.sun_pressure_angle_deg),
            float(gs.geometry.ring_pressure_angle_deg),
        ],
        'masses_kg': _mass_ranges(model) if coupled else None,
        'mesh_shares': {m: mesh_mode_shares(model, m) for m in MESHES},
    }
    conv = label
    mconv = conv if coupled else None  # the model's convention (None: the gear set's)
    hz = res['model']['excitation_hz_per_rpm']
    for m in res['modes']:
        m['speed_rpm_f_exc'] = m['frequency_hz'] / hz
    # Figs. 3-4: periodicity
    log(f'{conv}: time responses at {", ".join(f"{s:g}" for s in PERIOD_SPEEDS)} rpm')
    resps = [time_response(model, s, st.resp_transient, st.resp_kept) for s in PERIOD_SPEEDS]
    res['periodicity'] = [
        {
            'speed_rpm': r.speed_rpm,
            'period': r.steady.period,
            'meshes': r.summary()['meshes'],
            'dominant_hz': _dominant_lines(r),
            'oscillations_per_period': {
                m: oscillations_per_period(r.X[m], r.steady.samples_per_period) for m in MESHES
            },
        }
        for r in resps
    ]
    # "not periodic" or period-k > 1 may be a slow transient: re-run those speeds with a much
    # longer transient (and, if it is still not period-1, once more without the planet-bearing
    # clearance, to name the mechanism)
    long_tr = st.persistence_factor * st.resp_transient
    for p in res['periodicity']:
        if p['period'] is None or p['period'] > 1:
            log(
                f'{conv}: {p["speed_rpm"]:g} rpm gives period {p["period"]}: re-running with '
                f'{long_tr} transient periods'
            )
            r2 = time_response(model, p['speed_rpm'], long_tr, st.resp_kept)
            p['long_transient'] = {
                'transient_periods': long_tr,
                'period': r2.steady.period,
                'dominant_hz': _dominant_lines(r2),
            }
            if r2.steady.period != 1 and coupled:
                m0 = build_model(gs.with_overrides([NO_PLANET_CLEARANCE]), convention=conv)
                r3 = time_response(m0, p['speed_rpm'], long_tr, st.resp_kept)
                p['without_planet_clearance'] = {
                    'override': NO_PLANET_CLEARANCE,
                    'transient_periods': long_tr,
                    'period': r3.steady.period,
                }
    res['fig3'] = draw(f'fig3_external_{conv}.png', 'plot_periodicity_grid', resps, 'sun_planet')
    res['fig4'] = draw(f'fig4_internal_{conv}.png', 'plot_periodicity_grid', resps, 'ring_planet')
    # Fig. 5: sweep
    log(f'{conv}: Fig. 5 sweep ({len(st.speeds)} speeds x 2 directions)')
    sw = run_sweep(model, st.speeds, 'both', st.sweep_transient, st.sweep_kept)
    res['fig5'] = draw(
        f'fig5_sweep_{conv}.png',
        'plot_sweep',
        sw,
        model,
        f'Fig. 5, frequency response: {gs.name}, {conv}',
    )
    res['sweep'] = {m: sweep_metrics(sw, m, model) for m in MESHES}
    res['sweep_periods'] = _period_summary(sw)
    # Figs. 6-9: studies
    res['studies'] = {}
    for key, spec in STUDIES.items():
        log(f'{conv}: {spec["title"]}')
        base = gs.with_overrides(spec['base'])
        variations = parse_vary(spec['vary'], base)
        cases = study_cases(base, variations, spec['labels'])
        study = run_study(
            base,
            cases,
            variations,
            st.study_speeds,
            'both',
            st.sweep_transient,
            st.sweep_kept,
            convention=mconv,
        )
        png = draw(
            f'{key}_{conv}.png',
            'plot_study',
            study,
            f'{spec["title"]}: {gs.name}, {conv}',
        )
        res['studies'][key] = {
            'title': spec['title'],
            'png': png,
            'base': spec['base'],
            'vary': spec['vary'],
            'cases': [
                {
                    'label': c.label,
                    'overrides': list(c.overrides),
                    'metrics': {m: sweep_metrics(r, m, mo) for m in MESHES},
                    'lowest_mode': damped_modes(mo.system)[0],
                }
                for c, r, mo in zip(study.cases, study.results, study.models)
            ],
        }
    # Figs. 15-17: spectra
    log(f'{conv}: spectra at {", ".join(f"{s:g}" for s in SPECTRUM_SPEEDS)} rpm')
    specs = [time_response(model, s, st.resp_transient, st.spec_kept) for s in SPECTRUM_SPEEDS]
    res['spectra'] = [
        {
            'speed_rpm': r.speed_rpm,
            'period': r.steady.period,
            'excitation_hz': r.excitation_hz,
            'mesh_hz': r.mesh_hz,
            'peaks': r.peaks,
            'dominant_hz': _dominant_lines(r),
        }
        for r in specs
    ]
    res['fig15_17'] = draw(f'spectra_{conv}.png', 'plot_spectra_grid', specs)
    # bifurcation diagram
    log(f'{conv}: bifurcation diagram')
    bif = bifurcation(model, st.speeds, 'up', st.sweep_transient, st.bif_kept)
    res['bifurcation'] = draw(f'bifurcation_{conv}.png', 'plot_bifurcation', bif)
    res['bifurcation_periods'] = _period_summary_points(bif.points)
    # the same speeds without the planet-bearing clearance where the response is not period-1:
    # names the mechanism of the multi-period and non-periodic points
    odd = [float(p.speed_rpm) for p in bif.points if p.period != 1]
    if odd and coupled:
        log(
            f'{conv}: bifurcation at the {len(odd)} non-period-1 speeds with {NO_PLANET_CLEARANCE}'
        )
        m0 = build_model(gs.with_overrides([NO_PLANET_CLEARANCE]), convention=conv)
        b0 = bifurcation(m0, odd, 'up', st.sweep_transient, st.bif_kept)
        res['bifurcation_without_planet_clearance'] = {
            'override': NO_PLANET_CLEARANCE,
            'periods': _period_summary_points(b0.points),
        }
    if not coupled:
        res['regime_maps'] = _regime_maps(model, gs, st, draw, log, conv)
        return res
    # the centrifugal planet preload (off in the verdict runs) at the same speeds
    if odd:
        log(f'{conv}: bifurcation at the {len(odd)} non-period-1 speeds with centrifugal preload')
        mc = build_model(gs, convention=conv, centrifugal_preload=True)
        bc = bifurcation(mc, odd, 'up', st.sweep_transient, st.bif_kept)
        res['bifurcation_with_centrifugal_preload'] = {
            'periods': _period_summary_points(bc.points)
        }
    # sensitivity to the sun-ring mesh phase gamma_rs (with planet mesh phasing on)
    log(f'{conv}: gamma_rs sensitivity')
    base = gs.with_overrides([GAMMA_RS_BASE])
    variations = parse_vary([GAMMA_RS_VARY], base)
    cases = study_cases(base, variations)
    study = run_study(
        base,
        cases,
        variations,
        st.study_speeds,
        'up',
        st.sweep_transient,
        st.sweep_kept,
        convention=conv,
    )
    res['gamma_rs'] = {
        'base': GAMMA_RS_BASE,
        'vary': GAMMA_RS_VARY,
        'png': draw(
            f'gamma_rs_{conv}.png',
            'plot_study',
            study,
            f'sun-ring mesh phase gamma_rs (planet mesh phasing on): {gs.name}, {conv}',
        ),
        'cases': [
            {
                'label': c.label,
                'overrides': list(c.overrides),
                'metrics': {m: sweep_metrics(r, m, mo) for m in MESHES},
            }
            for c, r, mo in zip(study.cases, study.results, study.models)
        ],
    }
    if conv == 'paper':
        res['regime_maps'] = _regime_maps(model, gs, st, draw, log, conv)
    # context: geometry-consistent inertias (model-notes item 8)
    log(f'{conv}: context sweep of {CONTEXT_GEARSET}')
    cm = build_model(gearsets[CONTEXT_GEARSET], convention=conv)
    csw = run_sweep(cm, st.study_speeds, 'both', st.sweep_transient, st.sweep_kept)
    res['context'] = {
        'gearset': CONTEXT_GEARSET,
        'model': model_info(cm),
        'modes': damped_modes(cm.system)[:6],
        'sweep': {m: sweep_metrics(csw, m, cm) for m in MESHES},
        'png': draw(
            f'context_{CONTEXT_GEARSET}_{conv}.png',
            'plot_sweep',
            csw,
            cm,
            f'context: {CONTEXT_GEARSET} (geometry-consistent inertias), {conv} convention',
        ),
    }
    # sensitivity (not used in the verdicts): a ten times lighter mean load
    log(f'{conv}: sensitivity sweep with {SENSITIVITY}')
    sm = build_model(gs.with_overrides([SENSITIVITY]), convention=conv)
    ssw = run_sweep(sm, st.study_speeds, 'both', st.sweep_transient, st.sweep_kept)
    res['sensitivity'] = {
        'override': SENSITIVITY,
        'model': model_info(sm),
        'sweep': {m: sweep_metrics(ssw, m, sm) for m in MESHES},
        'png': draw(
            f'sensitivity_light_load_{conv}.png',
            'plot_sweep',
            ssw,
            sm,
            f'sensitivity: {GEARSET} with {SENSITIVITY}, {conv} convention',
        ),
    }
    return res


def _resonance_windows(model, res_modes, st: Settings) -> dict:
    """Speed windows (rpm) around each mesh's resonance: for the mesh oscillators their
    Omega = 1 speed, for the coupled model the speed where f_exc meets its lowest
    lightly damped mode above 10 Hz (the one its sweeps resonate at)."""
    n = st.map_speeds
    if hasattr(model, 'resonance_rpm'):
        return {
            m: list(np.linspace(0.85, 1.02, n) * rpm) for m, rpm in model.resonance_rpm().items()
        }
    hz = excitation_hz_per_rpm(model)
    f = next(m['frequency_hz'] for m in res_modes if m['frequency_hz'] > 10.0)
    return {'both': list(np.linspace(0.9, 1.08, n) * f / hz)}


def _regime_maps(model, gs, st: Settings, draw, log: Progress, conv: str) -> dict:
    """The smallest X_min over (F_1, zeta) and (F_1, e_1) at the resonance speeds."""
    windows = _resonance_windows(model, damped_modes(model.system), st)
    maps, out = [], []
    for mesh, speeds in windows.items():
        for key_b, values_b in (
            (MAP_DAMPING_KEY, st.map_damping),
            (MAP_TE_KEY, st.map_te),
        ):
            log(f'{conv}: regime map F_1 x {key_b} at {speeds[0]:.0f}-{speeds[-1]:.0f} rpm')
            rm = regime_map(
                gs,
                MAP_FORCE_KEY,
                st.map_force,
                key_b,
                values_b,
                speeds,
                meshes=None if mesh == 'both' else [mesh],
                convention=None if conv == UNCOUPLED else conv,
                transient_periods=st.sweep_transient,
                kept_periods=st.sweep_kept,
            )
            maps.append(rm)
            out.append(rm.to_dict())
    png = draw(
        f'regime_maps_{conv}.png',
        'plot_regime_maps',
        maps,
        None,
        f'smallest X_min at the resonance speeds: {gs.name}, {conv}',
    )
    return {'maps': out, 'png': png}


def _file_hash(path) -> str:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return ''


def _dominant_lines(resp, n: int = 4) -> dict:
    """The n strongest spectral lines (local maxima) of each mesh, in Hz and in orders."""
    out = {}
    for m in MESHES:
        sp = resp.spectra[m]
        f, a = sp.frequency_hz, np.asarray(sp.amplitude)
        k = np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])) + 1
        k = k[f[k] > 0]
        k = k[np.argsort(-a[k])][:n]
        out[m] = [
            {
                'frequency_hz': float(f[i]),
                'order': float(f[i] / resp.excitation_hz),
                'amplitude_um': float(a[i]),
            }
            for i in sorted(k, key=lambda i: f[i])
        ]
    return out


def _period_summary(sw) -> dict:
    return _period_summary_points(sw.points)


def _period_summary_points(points) -> dict:
    by: dict = {}
    for p in points:
        key = 'none' if p.period is None else str(p.period)
        by.setdefault(key, []).append(float(p.speed_rpm))
    return {
        k: {'count': len(v), 'min_rpm': min(v), 'max_rpm': max(v)} for k, v in sorted(by.items())
    }


def run_all(st: Settings, draw, log: Progress) -> tuple[dict, float]:
    """Both conventions on the same gear-set data, and the uncoupled column.

    Every gear set is loaded once, its file hashed, and a warning logged when a file changed
    during the run.

    Parameters
    ----------
    st : Settings
        Grids and periods of the run.
    draw : callable
        The figure callback (:class:`planetary_monitor.reproduction.report.FigureWriter`).
    log : Progress
        Progress messages.

    Returns
    -------
    results : dict
        :func:`run_convention` per column; ``results['gearset_files']`` records the files
        and their hashes.
    elapsed_s : float
        Wall time of the model runs [s].
    """
    t0 = time.perf_counter()
    gearsets = {name: load_gearset(name) for name in (GEARSET, CONTEXT_GEARSET, UNCOUPLED_GEARSET)}
    hashes = {name: _file_hash(gs.source) for name, gs in gearsets.items()}
    results = {}
    for conv in CONVENTIONS:
        results[conv] = run_convention(conv, st, draw, log, gearsets)
    results[UNCOUPLED] = run_convention('paper', st, draw, log, gearsets, column=UNCOUPLED)
    elapsed = time.perf_counter() - t0
    changed = [n for n, h in hashes.items() if _file_hash(gearsets[n].source) != h]
    if changed:
        log(
            f'warning: {", ".join(changed)} changed on disk during the run; the report uses '
            'the versions loaded at the start (sha256 '
            f'{", ".join(hashes[n][:12] for n in changed)})'
        )
    results['gearset_files'] = {
        n: {
            'path': os.path.relpath(gearsets[n].source, ROOT),
            'sha256': hashes[n],
            'changed_during_run': n in changed,
        }
        for n in gearsets
    }
    return results, elapsed
