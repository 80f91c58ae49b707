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
    model_info,
    parse_vary,
    run_study,
    run_sweep,
    study_cases,
    sweep_metrics,
    time_response,
)
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.modal import damped_modes, n_real_eigenvalues
from planetary_monitor.gearbox.model import build_model
from planetary_monitor.reproduction.settings import (
    ANCHOR_PROBE_FACTOR,
    CONTEXT_GEARSET,
    CONVENTIONS,
    GEARSET,
    NO_PLANET_CLEARANCE,
    PERIOD_SPEEDS,
    SENSITIVITY,
    SPECTRUM_SPEEDS,
    STUDIES,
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
    against the lowest mode with a 4x stiffer anchor. A mode of the rigid train turning on
    the anchor scales as sqrt(k_anchor), i.e. x2."""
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


def run_convention(conv: str, st: Settings, draw, log: Progress, gearsets: dict) -> dict:
    """Every run of one excitation convention ('physical' | 'paper') on the gear sets
    ``gearsets`` (name -> GearSet); ``draw(file_name, plot_name, *data)`` makes each figure
    (see :class:`planetary_monitor.reproduction.report.FigureWriter`) and returns its file
    name. Returns the numbers the verdicts and the report use (JSON-able)."""
    gs = gearsets[GEARSET]
    model = build_model(gs, convention=conv)
    modes = damped_modes(model.system)
    res: dict = {
        'convention': conv,
        'model': model_info(model),
        'modes': modes,
        'n_real_eigenvalues': n_real_eigenvalues(model.system),
        'anchor': anchor_probe(gs, conv, modes[0]),
        'pressure_angles_deg': [
            float(gs.geometry.sun_pressure_angle_deg),
            float(gs.geometry.ring_pressure_angle_deg),
        ],
        'masses_kg': _mass_ranges(model),
    }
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
                f'{conv}: {p["speed_rpm"]:g} rpm gives period {p["period"]}: re-running with {long_tr} transient periods'
            )
            r2 = time_response(model, p['speed_rpm'], long_tr, st.resp_kept)
            p['long_transient'] = {
                'transient_periods': long_tr,
                'period': r2.steady.period,
                'dominant_hz': _dominant_lines(r2),
            }
            if r2.steady.period != 1:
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
        f'Fig. 5, frequency response: {GEARSET}, {conv} convention',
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
            convention=conv,
        )
        png = draw(
            f'{key}_{conv}.png',
            'plot_study',
            study,
            f'{spec["title"]}: {GEARSET}, {conv} convention',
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
    if odd:
        log(
            f'{conv}: bifurcation at the {len(odd)} non-period-1 speeds with {NO_PLANET_CLEARANCE}'
        )
        m0 = build_model(gs.with_overrides([NO_PLANET_CLEARANCE]), convention=conv)
        b0 = bifurcation(m0, odd, 'up', st.sweep_transient, st.bif_kept)
        res['bifurcation_without_planet_clearance'] = {
            'override': NO_PLANET_CLEARANCE,
            'periods': _period_summary_points(b0.points),
        }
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
    """Both conventions on the same gear-set data: every gear set is loaded once, its file
    hashed, and a warning logged when a file changed during the run. Returns (results,
    elapsed seconds); ``results['gearset_files']`` records the files and hashes."""
    t0 = time.perf_counter()
    gearsets = {name: load_gearset(name) for name in (GEARSET, CONTEXT_GEARSET)}
    hashes = {name: _file_hash(gs.source) for name, gs in gearsets.items()}
    results = {}
    for conv in CONVENTIONS:
        results[conv] = run_convention(conv, st, draw, log, gearsets)
    elapsed = time.perf_counter() - t0
    changed = [n for n, h in hashes.items() if _file_hash(gearsets[n].source) != h]
    if changed:
        log(
            f'warning: {", ".join(changed)} changed on disk during the run; the report uses '
            f'the versions loaded at the start (sha256 {", ".join(hashes[n][:12] for n in changed)})'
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
