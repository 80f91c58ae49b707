#!/usr/bin/env python3
"""Reproduce Sect. 4 of the seed paper (Dong et al., Mech. Sci. 12, 1093, 2021) with the
planetary_monitor model and write the report ``paper_reproduction.md`` with its figures.

    python scripts/reproduce_paper.py --out docs            # the full run (minutes)
    python scripts/reproduce_paper.py --out /tmp/r --quick  # smoke test (coarse, seconds)
    python scripts/reproduce_paper.py --out docs --render-only  # rewrite the text from the saved numbers

Writes ``OUT/paper_reproduction.md``, ``OUT/figures/*.png`` and
``OUT/figures/reproduction_summary.json`` (every number the verdict table uses). Both
excitation conventions are run (``excitation.convention=physical`` and ``=paper``,
model-notes item 7). The model is run as it is: nothing here is tuned to match the paper;
the verdicts compare what the model gives with each claim by fixed rules stated in the
report.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from planetary_monitor.gearbox.analyses import (  # noqa: E402
    MESHES,
    bifurcation,
    model_info,
    parse_vary,
    plot_bifurcation,
    plot_periodicity_grid,
    plot_spectra_grid,
    plot_study,
    plot_sweep,
    run_study,
    run_sweep,
    speed_grid,
    study_cases,
    sweep_metrics,
    time_response,
)
from planetary_monitor.gearbox.gearset import load_gearset  # noqa: E402
from planetary_monitor.gearbox.model import build_model  # noqa: E402
from planetary_monitor.plotting import save_figure  # noqa: E402

GEARSET = 'dong2021'
CONTEXT_GEARSET = 'dong2021_consistent'
CONVENTIONS = ('physical', 'paper')
PERIOD_SPEEDS = {2000.0: 3, 4000.0: 2, 8000.0: 1}  # Figs. 3-4
SPECTRUM_SPEEDS = (1500.0, 2000.0, 2500.0)  # Figs. 15-17, Tables 4-6
JUMP_CLAIMS = {'sun_planet': 9100.0, 'ring_planet': 7100.0}  # Fig. 5a, 5b
JUMP_TOL = 0.05  # +-5 % of the claimed speed
SENSITIVITY = 'excitation.mean_force=0.1'  # context run, not used in the verdicts
NO_PLANET_CLEARANCE = 'supports.planet.clearance_m=0'  # diagnostic of non-periodic responses

# Sect. 4.2 parameter sets. Sect. 4.1 gives external k = 0.1, 0.04, 0.05 and internal
# k = 0.05, 0.02, 0.01 (the gear-set file); Figs. 7-9 use external k3 = 0.02.
K3_FIGS_7_9 = 'meshes.sun_planet.stiffness_harmonics[2].amplitude=0.02'
STUDIES = {
    'fig6': dict(
        title='Fig. 6: time-varying mesh stiffness harmonics (both meshes)',
        base=['meshes.sun_planet.damping_ratio=0.035', 'meshes.ring_planet.damping_ratio=0.035'],
        vary=[
            'meshes.*.stiffness_harmonics[0].amplitude=0,0.05,0.1',
            'meshes.*.stiffness_harmonics[1].amplitude=0,0.02,0.04',
            'meshes.*.stiffness_harmonics[2].amplitude=0,0.01,0.05',
        ],
        labels=['k = 0, 0, 0', 'k = 0.05, 0.02, 0.01', 'k = 0.1, 0.04, 0.05'],
    ),
    'fig7': dict(
        title='Fig. 7: mesh damping ratio (both meshes)',
        base=[K3_FIGS_7_9],
        vary=['meshes.*.damping_ratio=0.025,0.04,0.1'],
        labels=None,
    ),
    'fig8': dict(
        title='Fig. 8: external exciting force F_1',
        base=[K3_FIGS_7_9],
        vary=['excitation.mean_force=1,1.25,1.5'],
        labels=None,
    ),
    'fig9': dict(
        title='Fig. 9: backlash (both meshes)',
        base=[K3_FIGS_7_9],
        vary=['meshes.*.backlash_m=10e-6,5e-6,0'],
        labels=['b = 10 µm', 'b = 5 µm', 'b = 0'],
    ),
}


@dataclass
class Settings:
    quick: bool
    speeds: np.ndarray
    study_speeds: np.ndarray
    sweep_transient: int
    sweep_kept: int
    resp_transient: int
    resp_kept: int
    spec_kept: int
    bif_kept: int
    persistence_factor: int

    @classmethod
    def make(cls, quick: bool) -> Settings:
        if quick:
            return cls(
                True,
                speed_grid(1000, 10000, 1500),
                speed_grid(1000, 10000, 1500),
                40,
                16,
                60,
                32,
                64,
                16,
                3,
            )
        return cls(
            False,
            speed_grid(50, 12000, 50),
            speed_grid(100, 12000, 100),
            150,
            50,
            300,
            128,
            256,
            64,
            40,
        )

    def describe(self) -> str:
        s, q = self.speeds, self.study_speeds
        return (
            f'Fig. 5 and bifurcation diagrams: speeds {s[0]:g}–{s[-1]:g} rpm in steps of {s[1] - s[0]:g} rpm '
            f'({len(s)} speeds); parameter studies and the context run: {q[0]:g}–{q[-1]:g} rpm in steps of '
            f'{q[1] - q[0]:g} rpm ({len(q)} speeds); sweeps with continuation up and down; each sweep point {self.sweep_transient} transient + '
            f'{self.sweep_kept} kept excitation periods (the first point of a branch 3× the transient); '
            f'time responses {self.resp_transient} + {self.resp_kept} periods; spectra over '
            f'{self.spec_kept} periods (one Hann window); bifurcation diagrams {self.sweep_transient} + '
            f'{self.bif_kept} periods per speed, speed up'
        )


class Progress:
    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.t0 = time.perf_counter()

    def __call__(self, msg: str) -> None:
        if self.enabled:
            print(f'[{time.perf_counter() - self.t0:7.1f} s] {msg}', file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- runs
def _eigenvalues(model) -> np.ndarray:
    """Eigenvalues [1/s] of the linearised first-order system (all springs engaged, mean
    stiffness): x' = A x with A = [[0, I], [-M^-1 K, -M^-1 C]]."""
    M, K, C = model.system.linear_matrices('all', 'mean')
    n = len(M)
    mi = 1.0 / np.diag(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K * mi[:, None], -C * mi[:, None]]])
    return np.linalg.eigvals(A)


def n_real_eigenvalues(model) -> int:
    """How many eigenvalues of the linearised system are real (overdamped motions)."""
    lam = _eigenvalues(model)
    return int(np.sum(np.abs(lam.imag) <= 1e-6 * np.abs(lam).max()))


def modal_table(model) -> list[dict]:
    """Undamped natural frequencies with the damping ratio of the linearised system (all
    springs engaged, mean stiffness), lowest first; overdamped (real) eigenvalues are left out."""
    lam = _eigenvalues(model)
    cx = lam[lam.imag > 1e-6 * np.abs(lam).max()]
    w = np.abs(cx)
    out, seen = [], []
    for i in np.argsort(w):
        f = float(w[i] / (2 * math.pi))
        if seen and abs(f - seen[-1]) <= 1e-4 * f:
            out[-1]['multiplicity'] += 1
            continue
        seen.append(f)
        out.append(
            {'frequency_hz': f, 'damping_ratio': float(-cx[i].real / w[i]), 'multiplicity': 1}
        )
    return out


def _mass_ranges(model) -> dict:
    """[min, max] of the translational masses and of the rotational equivalent masses
    I / r^2 (the u coordinates) [kg]."""
    names, mass = model.structure.dof_names, model.system.mass
    rot = [float(m) for n, m in zip(names, mass) if n.endswith('.u')]
    tr = [float(m) for n, m in zip(names, mass) if not n.endswith('.u')]
    return {'rotational': [min(rot), max(rot)], 'translational': [min(tr), max(tr)]}


ANCHOR_PROBE_FACTOR = 4.0


def anchor_probe(gs, conv: str, base: dict) -> dict:
    """The lowest mode ``base`` (of the gear-set file, with its carrier torsional anchor)
    against the lowest mode with a 4x stiffer anchor. A mode of the rigid train turning on
    the anchor scales as sqrt(k_anchor), i.e. x2."""
    k = float(gs.supports.carrier.torsional_stiffness_n_per_m)
    stiff = modal_table(
        build_model(
            gs.with_overrides(
                [f'supports.carrier.torsional_stiffness_n_per_m={ANCHOR_PROBE_FACTOR * k!r}']
            ),
            convention=conv,
        )
    )[0]
    return {
        'stiffness_n_per_m': k,
        'damping_n_s_per_m': float(gs.supports.carrier.torsional_damping_n_s_per_m),
        'lowest_mode_hz': base['frequency_hz'],
        'lowest_mode_hz_stiffer_anchor': stiff['frequency_hz'],
        'ratio': stiff['frequency_hz'] / base['frequency_hz'],
    }


def _is_anchor_mode(r: dict) -> bool:
    """Is the lowest mode the rigid train on its carrier anchor? (f ~ sqrt(k_anchor))"""
    return abs(r['anchor']['ratio'] - math.sqrt(ANCHOR_PROBE_FACTOR)) <= 0.15 * math.sqrt(
        ANCHOR_PROBE_FACTOR
    )


def _anchor_text(r: dict) -> str:
    """What the lowest mode is, from the probe, or '' when it is not the anchor mode."""
    if not _is_anchor_mode(r):
        return ''
    a, f0 = r['anchor'], r['modes'][0]
    return (
        f"the {f0['frequency_hz']:.1f} Hz mode is the whole drive train turning on the carrier's torsional "
        f"anchor (the gear-set file's output-shaft assumption, {a['stiffness_n_per_m']:.3g} N/m and "
        f'{a["damping_n_s_per_m"]:.3g} N·s/m, not in the paper: ×{a["ratio"]:.2f} with a '
        f'{ANCHOR_PROBE_FACTOR:g}× stiffer anchor; damping ratio {f0["damping_ratio"]:.2%})'
    )


def run_convention(conv: str, st: Settings, figdir: Path, log: Progress, gearsets: dict) -> dict:
    gs = gearsets[GEARSET]
    model = build_model(gs, convention=conv)
    modes = modal_table(model)
    res: dict = {
        'convention': conv,
        'model': model_info(model),
        'modes': modes,
        'n_real_eigenvalues': n_real_eigenvalues(model),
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
    res['fig3'] = _save(
        plot_periodicity_grid(resps, 'sun_planet'), figdir / f'fig3_external_{conv}.png'
    )
    res['fig4'] = _save(
        plot_periodicity_grid(resps, 'ring_planet'), figdir / f'fig4_internal_{conv}.png'
    )
    # Fig. 5: sweep
    log(f'{conv}: Fig. 5 sweep ({len(st.speeds)} speeds x 2 directions)')
    sw = run_sweep(model, st.speeds, 'both', st.sweep_transient, st.sweep_kept)
    res['fig5'] = _save(
        plot_sweep(sw, model, f'Fig. 5, frequency response: {GEARSET}, {conv} convention'),
        figdir / f'fig5_sweep_{conv}.png',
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
        png = _save(
            plot_study(study, f'{spec["title"]}: {GEARSET}, {conv} convention'),
            figdir / f'{key}_{conv}.png',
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
                    'lowest_mode': modal_table(mo)[0],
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
    res['fig15_17'] = _save(plot_spectra_grid(specs), figdir / f'spectra_{conv}.png')
    # bifurcation diagram
    log(f'{conv}: bifurcation diagram')
    bif = bifurcation(model, st.speeds, 'up', st.sweep_transient, st.bif_kept)
    res['bifurcation'] = _save(plot_bifurcation(bif), figdir / f'bifurcation_{conv}.png')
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
        'modes': modal_table(cm)[:6],
        'sweep': {m: sweep_metrics(csw, m, cm) for m in MESHES},
        'png': _save(
            plot_sweep(
                csw,
                cm,
                f'context: {CONTEXT_GEARSET} (geometry-consistent inertias), {conv} convention',
            ),
            figdir / f'context_{CONTEXT_GEARSET}_{conv}.png',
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
        'png': _save(
            plot_sweep(ssw, sm, f'sensitivity: {GEARSET} with {SENSITIVITY}, {conv} convention'),
            figdir / f'sensitivity_light_load_{conv}.png',
        ),
    }
    return res


def _files_line(results: dict) -> str:
    files = results.get('gearset_files', {})
    return (
        '- Gear-set files: '
        + ', '.join(
            f'`{v["path"]}` (sha256 {v["sha256"][:12]}'
            + (', **changed on disk during the run**' if v['changed_during_run'] else '')
            + ')'
            for v in files.values()
        )
        + '.'
    )


def _file_hash(path) -> str:
    import hashlib

    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return ''


def _save(fig, path: Path) -> str:
    save_figure(fig, path)
    return path.name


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


# --------------------------------------------------------------------------- verdicts
REPRODUCED, PARTLY, NOT = 'reproduced', 'partly', 'not reproduced'


def _low_modes(r: dict, fmax: float = 1000.0) -> list[dict]:
    return [m for m in r['modes'] if m['frequency_hz'] < fmax]


def explain_speed(r: dict, speed_rpm: float, tol: float = 0.08) -> str:
    """'l x f_exc = <mode> Hz' when a harmonic l = 1..3 of the excitation meets one of the
    lowest modes at this speed (within tol), else ''."""
    f = r['model']['excitation_hz_per_rpm'] * speed_rpm
    best = None
    for m in _low_modes(r):
        for l in (1, 2, 3):
            e = abs(l * f - m['frequency_hz']) / m['frequency_hz']
            if e <= tol and (best is None or e < best[0]):
                best = (e, l, m['frequency_hz'])
    return '' if best is None else f'{best[1]}×f_exc ≈ {best[2]:.0f} Hz mode'


def _rng(a: float, e: float) -> str:
    return f'{a:g}' if a == e else f'{a:g}–{e:g}'


def _contact_near(r: dict, speed: float, rel: float = 0.1) -> bool:
    return any(
        x['start_rpm'] * (1 - rel) <= speed <= x['end_rpm'] * (1 + rel)
        for m in MESHES
        for x in r['sweep'][m]['impact_regions']
    )


def _regions(metrics_by_mesh: dict) -> list[tuple[float, float, str]]:
    """Merged contact-loss ranges over meshes and branches: [(start, end, worst kind)]."""
    iv = sorted(
        (x['start_rpm'], x['end_rpm'], x['impact'])
        for m in MESHES
        for x in metrics_by_mesh[m]['impact_regions']
    )
    out: list[list] = []
    for a, b, k in iv:
        if out and a <= out[-1][1] + 1e-9:
            out[-1][1] = max(out[-1][1], b)
            if k == 'double_sided':
                out[-1][2] = k
        else:
            out.append([a, b, k])
    return [tuple(x) for x in out]


def contact_story(r: dict, metrics_by_mesh: dict | None = None) -> str:
    """Where and why contact is lost in one convention's sweep (or no contact loss)."""
    mm = metrics_by_mesh or r['sweep']
    conv = r['convention']
    b = mm['sun_planet']['backlash_over_bc']
    regs = _regions(mm)
    if not regs:
        return (
            f'{conv}: no contact loss (smallest X_min {min(mm[m]["min_x_min"] for m in MESHES):.2f} against the '
            f'contact edge b/b_c = {b:g})'
        )
    parts = []
    for a, e, k in regs:
        why = explain_speed(r, 0.5 * (a + e))
        parts.append(
            _rng(a, e) + f' rpm ({k.replace("_", "-")}' + (f'; {why}' if why else '') + ')'
        )
    rest = min(mm[m]['min_x_min_in_contact'] for m in MESHES)
    txt = f'{conv}: contact is lost only at ' + ', '.join(parts)
    f0 = r['modes'][0]
    if any(f'{f0["frequency_hz"]:.0f} Hz mode' in p for p in parts) and _anchor_text(r):
        txt += ' — ' + _anchor_text(r)
    return txt + f'; everywhere else X_min ≥ {rest:.2f}'


def _settled_period(p: dict):
    """The period after the long-transient re-run where there was one."""
    return p['long_transient']['period'] if 'long_transient' in p else p['period']


def _fmt_settled(items) -> str:
    def name(k):
        return f'period-{k}' if k else 'not periodic'

    out = []
    for p in items:
        s = f'{p["speed_rpm"]:g} rpm: {name(p["period"])}'
        if 'long_transient' in p:
            s += f' ({name(p["long_transient"]["period"])} after {p["long_transient"]["transient_periods"]} transient periods)'
        out.append(s)
    return ', '.join(out)


def verdict_periodicity(r: dict) -> tuple[str, str]:
    got = {p['speed_rpm']: _settled_period(p) for p in r['periodicity']}
    ok = {s: got.get(s) == k for s, k in PERIOD_SPEEDS.items()}
    multi_ok = [s for s, k in PERIOD_SPEEDS.items() if k > 1 and ok[s]]
    v = REPRODUCED if all(ok.values()) else (PARTLY if multi_ok else NOT)
    return v, _fmt_settled(r['periodicity'])


def verdict_transition(r: dict) -> tuple[str, str]:
    per = r['bifurcation_periods']
    multi = {k: v for k, v in per.items() if k not in ('1', 'none')}
    nonp = per.get('none')
    one = per.get('1')
    txt = 'bifurcation run: ' + '; '.join(
        f'{"not periodic" if k == "none" else "period-" + k}: {v["count"]} speeds ({v["min_rpm"]:g}–{v["max_rpm"]:g} rpm)'
        for k, v in per.items()
    )
    lows = [v['max_rpm'] for v in multi.values()] + ([nonp['max_rpm']] if nonp else [])
    top_is_one = one is not None and (not lows or max(lows) < one['max_rpm'])
    n_multi = sum(v['count'] for v in multi.values())
    if multi and top_is_one and n_multi > (nonp['count'] if nonp else 0):
        v = REPRODUCED  # mostly multi-period (not chaotic) below the switch to period-1
    elif (multi or nonp) and top_is_one:
        v = PARTLY
    else:
        v = NOT
    return v, txt


def _jump_text(m: dict) -> str:
    j = (
        ', '.join(
            f'{x["direction"]} {x["speed_rpm"]:g} rpm ({x["from"]}→{x["to"]})' for x in m['jumps']
        )
        or 'no jumps'
    )
    regs = (
        ', '.join(
            f'{x["direction"]} {x["impact"].replace("_", "-")} {x["start_rpm"]:g}–{x["end_rpm"]:g} rpm'
            for x in m['impact_regions']
        )
        or 'no contact loss'
    )
    return f'{j}; {regs}; smallest X_min {m["min_x_min"]:.2f} (contact edge b/b_c = {m["backlash_over_bc"]:g})'


def verdict_jump(r: dict, mesh: str) -> tuple[str, str]:
    m = r['sweep'][mesh]
    claim = JUMP_CLAIMS[mesh]
    near = [x for x in _mesh_jumps(m) if abs(x['speed_rpm'] - claim) <= JUMP_TOL * claim]
    near_imp = [
        x
        for x in m['impact_regions']
        if x['impact'] == 'single_sided'
        and x['start_rpm'] <= claim * (1 + JUMP_TOL)
        and x['end_rpm'] >= claim * (1 - JUMP_TOL)
    ]
    if near and near_imp:
        v = REPRODUCED
    elif _mesh_jumps(m) or m['impact_regions']:
        v = PARTLY
    else:
        v = NOT
    return v, _jump_text(m)


def verdict_superharmonic(r: dict) -> tuple[str, str]:
    m = r['sweep']['ring_planet']
    pk = m['resonance_peaks_rpm']
    if not pk:
        return NOT, 'no resonance peak'
    parts = []
    for p in pk:
        e = explain_speed(r, p)
        parts.append(f'{p:g} rpm' + (f' ({e})' if e else ''))
    txt = 'peaks of X_max−X_min, internal mesh, up branch: ' + ', '.join(parts)
    secondary = [p for p in pk[1:] if explain_speed(r, p)[:1] in ('2', '3')]
    if len(pk) >= 2 and secondary:
        # a super-harmonic *response* of the nonlinear system needs contact loss there
        v = REPRODUCED if any(_contact_near(r, p) for p in secondary) else PARTLY
    elif len(pk) >= 2:
        v = PARTLY
    else:
        v = NOT
    return v, txt


def _mesh_jumps(m: dict) -> list[dict]:
    """The jumps of one mesh that change its contact (into, out of or between contact-loss
    classes): the paper's kind. A none -> none jump is the end of an up/down bistable range
    with the teeth in contact throughout, i.e. from another nonlinearity (support clearance)."""
    return [x for x in m['jumps'] if not (x['from'] == 'none' and x['to'] == 'none')]


def _other_jumps(case) -> int:
    return sum(
        len(case['metrics'][m]['jumps']) - len(_mesh_jumps(case['metrics'][m])) for m in MESHES
    )


def _union_width(metrics_by_mesh: dict) -> float:
    """Width [rpm] of the speeds with contact loss on either mesh and either branch: the
    merged ranges, each widened by one speed step (a single speed counts one step)."""
    step = metrics_by_mesh['sun_planet'].get('speed_step_rpm', 0.0)
    return float(sum(e - a + step for a, e, _ in _regions(metrics_by_mesh)))


def _nonlinear_count(case) -> tuple[int, float]:
    """(jumps that change mesh contact, on both meshes and both branches; width of the
    contact-loss speeds)."""
    jumps = sum(len(_mesh_jumps(case['metrics'][m])) for m in MESHES)
    return jumps, _union_width(case['metrics'])


def _pp(case) -> float:
    return max(case['metrics'][m]['max_peak_to_peak'] for m in MESHES)


def _cases_text(study, extra=None) -> str:
    parts = []
    for c in study['cases']:
        j, w = _nonlinear_count(c)
        o = _other_jumps(c)
        s = (
            f'{c["label"]}: {j} impact jump{"" if j == 1 else "s"}'
            + (f' (+{o} without contact loss)' if o else '')
            + f', contact loss over {w:g} rpm, max X_max−X_min {_pp(c):.2f}'
        )
        if extra:
            s += extra(c)
        parts.append(s)
    return '; '.join(parts)


def verdict_trend(
    study: dict, decreasing_with_index: bool, end_linear: bool = False
) -> tuple[str, str]:
    """The nonlinearity score (jumps + contact-loss width / 1000 rpm) should fall along the
    claimed direction: reproduced if it falls monotonically (and, with ``end_linear``, ends
    with no jumps and no contact loss), partly if it falls overall but not monotonically
    or not to zero, not reproduced if it is zero throughout, constant or rises."""
    score = [j + w / 1e3 for j, w in (_nonlinear_count(c) for c in study['cases'])]
    seq = score if decreasing_with_index else score[::-1]
    txt = _cases_text(study)
    if max(score) == 0:
        return NOT, txt + ' — no impact jump and no contact loss for any value'
    if seq[0] <= seq[-1]:
        return NOT, txt
    mono = all(a >= b for a, b in zip(seq, seq[1:]))
    if mono and (not end_linear or seq[-1] == 0):
        return REPRODUCED, txt
    return PARTLY, txt


def verdict_force(study: dict) -> tuple[str, str]:
    pp = [_pp(c) for c in study['cases']]
    xm = [max(c['metrics'][m]['max_x_max'] for m in MESHES) for c in study['cases']]
    counts = [_nonlinear_count(c) for c in study['cases']]
    txt = _cases_text(
        study, lambda c: f', max X_max {max(c["metrics"][m]["max_x_max"] for m in MESHES):.2f}'
    )
    has_nl = any(j or w for j, w in counts)
    nl_same = len({j for j, _ in counts}) == 1
    amp_up = all(b > a for a, b in zip(pp, pp[1:])) and pp[-1] >= 1.1 * pp[0]
    level_up = all(b > a for a, b in zip(xm, xm[1:]))
    if amp_up and has_nl and nl_same:
        v = REPRODUCED
    elif amp_up or level_up:
        v = PARTLY
    else:
        v = NOT
    return v, txt


def _is_linear(case) -> bool:
    return all(
        case['metrics'][m]['n_jumps'] == 0
        and case['metrics'][m]['impact_kinds'] == ['none']
        and case['metrics'][m]['hysteresis_gap'] < 1e-2
        for m in MESHES
    )


def verdict_zero_backlash(study: dict) -> tuple[str, str]:
    zero = study['cases'][-1]
    gaps = max(zero['metrics'][m]['hysteresis_gap'] for m in MESHES)
    kinds = sorted({k for m in MESHES for k in zero['metrics'][m]['impact_kinds']})
    n = sum(zero['metrics'][m]['n_jumps'] for m in MESHES)
    txt = (
        f'b = 0: {n} jump{"" if n == 1 else "s"}, contact class '
        + ("always 'none'" if kinds == ['none'] else '/'.join(kinds))
        + f', largest up/down difference at periodic points {gaps:.1e}'
    )
    shift = _backlash_shift(study)
    if shift is not None:
        txt += f'; the b = 10 and 5 µm curves equal the b = 0 curve shifted by b/b_c to within {shift:.1e}'
    if _is_linear(zero):
        v = REPRODUCED
    elif not any(_nonlinear_count(zero)):
        v = PARTLY  # no mesh contact loss, but the support clearances leave jumps/hysteresis
    else:
        v = NOT
    return v, txt


def _backlash_shift(study: dict) -> float | None:
    """Largest difference between (X - b/b_c) of the b > 0 cases and X of the b = 0 case
    (max X_max, min X_min, peak-to-peak), when no case loses contact; else None."""
    cs = study['cases']
    if any(_nonlinear_count(c)[0] or _nonlinear_count(c)[1] for c in cs):
        return None
    d = 0.0
    for m in MESHES:
        ref = cs[-1]['metrics'][m]
        for c in cs[:-1]:
            x = c['metrics'][m]
            b = x['backlash_over_bc']
            d = max(
                d,
                abs(x['max_x_max'] - b - ref['max_x_max']),
                abs(x['min_x_min'] - b - ref['min_x_min']),
                abs(x['max_peak_to_peak'] - ref['max_peak_to_peak']),
            )
    return d


def verdict_backlash_trend(study: dict) -> tuple[str, str]:
    cs = study['cases']  # b = 10, 5, 0 um
    counts = [_nonlinear_count(c) for c in cs]
    pp = [_pp(c) for c in cs]
    txt = (
        _cases_text(study) + f'; main peak with b = 10 µm is {pp[0] / pp[-1]:.2f}× that with b = 0'
    )
    nonlin = counts[0][0] + counts[0][1] > 0
    grows = counts[0] >= counts[1] >= counts[2] and counts[0] > counts[2]
    suppressed = pp[0] < pp[-1] * 0.98
    if nonlin and grows and suppressed:
        v = REPRODUCED
    elif nonlin or suppressed:
        v = PARTLY
    else:
        v = NOT
    return v, txt


def _present(s: dict, m: str) -> list[dict]:
    return [p for p in s['peaks'][m] if p['present']]


def verdict_spectra(r: dict) -> tuple[str, str]:
    parts, full, frac_any = [], True, False
    for s in r['spectra']:
        pres = {m: [p['fraction'] for p in _present(s, m)] for m in MESHES}
        for m in MESHES:
            full &= len(pres[m]) == 4
            frac_any |= any(f < 1 for f in pres[m])
        both = sorted(set(pres['sun_planet']) | set(pres['ring_planet']))
        parts.append(
            f'{s["speed_rpm"]:g} rpm: lines at '
            + (', '.join(f'{f:g}' for f in both) or 'none')
            + ' × f_exc'
        )
    v = REPRODUCED if full else (PARTLY if frac_any else NOT)
    return v, '; '.join(parts)


CLAIMS = [
    (
        'periods',
        'Figs. 3–4: period-3, period-2 and period-1 responses at 2000, 4000 and 8000 rpm (both meshes)',
        verdict_periodicity,
    ),
    (
        'transition',
        'Sect. 4.1, conclusion 1: with rising speed the response goes from multi-period to single-period',
        verdict_transition,
    ),
    (
        'jump_ext',
        'Fig. 5a: external (sun–planet) mesh jumps at 9100 rpm from no impact to single-sided impact, '
        'single-sided impact over 9100–9700 rpm',
        lambda r: verdict_jump(r, 'sun_planet'),
    ),
    (
        'jump_int',
        'Fig. 5b: internal (ring–planet) mesh jumps at 7100 rpm into single-sided impact',
        lambda r: verdict_jump(r, 'ring_planet'),
    ),
    (
        'superharmonic',
        'Fig. 5b: besides the main resonance peak, the internal mesh shows a resonance sub-peak '
        '(super-harmonic response)',
        verdict_superharmonic,
    ),
    (
        'fig6',
        'Fig. 6: smaller stiffness harmonics → fewer jumps, narrower single-sided impact range',
        lambda r: verdict_trend(r['studies']['fig6'], decreasing_with_index=False),
    ),
    (
        'fig7',
        'Fig. 7: more mesh damping → jumps shrink and disappear; at ξ = 0.1 no impact, linear behaviour',
        lambda r: verdict_trend(r['studies']['fig7'], decreasing_with_index=True, end_linear=True),
    ),
    (
        'fig8',
        'Fig. 8: larger F_1 → clearly larger response, jumps and impact range basically unchanged',
        lambda r: verdict_force(r['studies']['fig8']),
    ),
    (
        'fig9_zero',
        'Fig. 9: zero backlash gives a linear response curve',
        lambda r: verdict_zero_backlash(r['studies']['fig9']),
    ),
    (
        'fig9_trend',
        'Fig. 9: larger backlash → stronger nonlinearity (jumps, impact range), main resonance peak '
        'suppressed compared with zero backlash',
        lambda r: verdict_backlash_trend(r['studies']['fig9']),
    ),
    (
        'spectra',
        'Figs. 15a–17a, Tables 4–6: spectral peaks at 0.25, 0.5, 0.75 and 1.0 f_m at 1500, 2000 and 2500 rpm',
        verdict_spectra,
    ),
]


# --------------------------------------------------------------------------- explanations
def _quasi_text(r: dict) -> str:
    """What the non-periodic (or transiently multi-period) responses among Figs. 3-4's
    speeds are (one convention)."""
    f0 = r['modes'][0]
    notes = []
    for p in r['periodicity']:
        lt = p.get('long_transient')
        if p['period'] and p['period'] > 1 and lt and lt['period'] != p['period']:
            notes.append(
                f'At {p["speed_rpm"]:g} rpm ({r["convention"]}) the first window looks period-{p["period"]}, '
                f'but after {lt["transient_periods"]} transient periods it is '
                + (f'period-{lt["period"]}' if lt['period'] else 'not periodic')
                + ': a slow transient sampled once per excitation period mimics a multi-period response.'
            )
    odd = [p for p in r['periodicity'] if _settled_period(p) != 1]
    if not odd:
        return ' '.join(notes)
    out = []
    for q in odd:
        k = _settled_period(q)
        lt = q.get('long_transient', {})
        src = lt if lt else q
        lines = [
            l
            for l in src['dominant_hz']['sun_planet']
            if abs(l['order'] - round(l['order'])) > 0.02
        ]
        txt = f'At {q["speed_rpm"]:g} rpm ({r["convention"]}) the response is ' + (
            f'period-{k}' if k else 'not periodic'
        )
        if lt:
            txt += f' after {lt["transient_periods"]} transient periods (a sustained response, not a slow transient)'
        if lines:
            txt += '; its strongest lines off the harmonics of f_exc: ' + ', '.join(
                f'{l["frequency_hz"]:.1f} Hz ({l["order"]:.3f} f_exc)' for l in lines[:2]
            )
        wp = q.get('without_planet_clearance')
        if wp:
            txt += (
                f'. With {wp["override"]} it is '
                + (f'period-{wp["period"]}' if wp['period'] else 'not periodic')
                + f' after {wp["transient_periods"]} periods'
            )
            if wp['period'] == 1:
                a_s, a_r = r['pressure_angles_deg']
                txt += ': the mechanism is the planet bearings rattling in their clearance' + (
                    f' (their radial load is statically zero: with α_s = α_r = {a_s:g}° the radial components of '
                    f'the sun and ring mesh forces cancel; docs/model.md)'
                    if a_s == a_r
                    else ''
                )
        out.append(txt + '.')
    return ' '.join(notes + out)


def summary_text(results: dict, verdicts: dict) -> str:
    count = {
        c: {
            v: sum(1 for x in verdicts.values() if x[c]['verdict'] == v)
            for v in (REPRODUCED, PARTLY, NOT)
        }
        for c in CONVENTIONS
    }
    parts = [
        f'Of the {len(verdicts)} claims, the model reproduces '
        + ' and '.join(f'{count[c][REPRODUCED]} ({c} convention)' for c in CONVENTIONS)
        + ', partly '
        + ' and '.join(f'{count[c][PARTLY]}' for c in CONVENTIONS)
        + ', and does not reproduce '
        + ' and '.join(f'{count[c][NOT]}' for c in CONVENTIONS)
        + '.'
    ]
    where = []
    for c in CONVENTIONS:
        regs = _regions(results[c]['sweep'])
        if regs:
            why = {explain_speed(results[c], 0.5 * (a + e)) for a, e, _ in regs} - {''}
            where.append(
                f'at {", ".join(_rng(a, e) for a, e, _ in regs)} rpm in the {c} convention'
                + (f' ({"; ".join(sorted(why))})' if why else '')
            )
    if where:
        f0 = results['physical']['modes'][0]
        txt = "With the paper's parameters the meshes lose contact only " + ' and '.join(where)
        if any(f'{f0["frequency_hz"]:.0f} Hz mode' in w for w in where) and _anchor_text(
            results['physical']
        ):
            txt += '; ' + _anchor_text(results['physical'])
        txt += (
            '. Every jump and impact of the model, and the nonlinear part of every trend of Figs. 6–9 it shows, '
            'comes from '
            + (
                'that resonance'
                if len(where) == 1 or all(f'{f0["frequency_hz"]:.0f} Hz mode' in w for w in where)
                else 'these resonances'
            )
            + ", not from the paper's 7100/9100 rpm."
        )
        parts.append(txt)
    else:
        jumps = {
            c: sorted({x for m in MESHES for x in results[c]['sweep'][m]['jump_speeds_rpm']})
            for c in CONVENTIONS
        }
        txt = "With the paper's parameters the meshes never lose contact in either convention, so there are no impacts"
        if any(jumps.values()):
            txt += (
                '; the only jumps of the Fig. 5 sweeps ('
                + '; '.join(
                    f'{c}: {", ".join(f"{x:g}" for x in v)} rpm' for c, v in jumps.items() if v
                )
                + ') are up/down branch changes without contact loss'
            )
        else:
            txt += ' and no jumps'
        parts.append(txt + '.')
    multi = {
        c: sorted(k for k in results[c]['bifurcation_periods'] if k not in ('1', 'none'))
        for c in CONVENTIONS
    }
    if any(multi.values()):
        parts.append(
            'Period-k (k ≥ 2) responses appear in the bifurcation runs: '
            + '; '.join(
                f'{c}: '
                + ', '.join(
                    f'period-{k} at {_n_speeds(results[c]["bifurcation_periods"][k]["count"])} '
                    f'({_rng(results[c]["bifurcation_periods"][k]["min_rpm"], results[c]["bifurcation_periods"][k]["max_rpm"])} rpm)'
                    for k in v
                )
                for c, v in multi.items()
                if v
            )
            + '.'
        )
    else:
        parts.append('No period-k (k ≥ 2) response appears anywhere in the bifurcation runs.')
    nonp = [c for c in CONVENTIONS if 'none' in results[c]['bifurcation_periods']]
    if nonp:
        parts.append(
            'Not periodic: '
            + '; '.join(
                f'{c} {_rng(results[c]["bifurcation_periods"]["none"]["min_rpm"], results[c]["bifurcation_periods"]["none"]["max_rpm"])} rpm'
                f' ({results[c]["bifurcation_periods"]["none"]["count"]} speeds)'
                for c in nonp
            )
            + '.'
        )
    spec = [c for c in CONVENTIONS if verdicts['spectra'][c]['verdict'] != NOT]
    parts.append(
        'Fractional spectral lines at 1500–2000–2500 rpm: '
        + ('; '.join(f'{c}: {verdicts["spectra"][c]["model"]}' for c in spec) if spec else 'none')
        + '.'
    )
    return ' '.join(parts)


def _study_story(r: dict, key: str) -> str:
    """One convention's numbers for a study, in case order."""
    st = r['studies'][key]
    cs = st['cases']
    counts = [_nonlinear_count(c) for c in cs]
    conv = r['convention']
    others = [_other_jumps(c) for c in cs]
    other_txt = ''
    if any(others):
        quiet = [o for (j, w), o in zip(counts, others) if o and not (j or w)]
        other_txt = (
            '; '
            + ' / '.join(str(o) for o in others)
            + ' further jumps are ends of up/down bistable ranges '
            'with the teeth in contact'
            + (
                ': where contact is never lost the mesh backlash is never entered, '
                'so they come from the support clearances'
                if quiet
                else ''
            )
        )
    if not any(j or w for j, w in counts):
        return (
            f'{conv}: no contact loss for any value (peak X_max−X_min '
            + ' / '.join(f'{_pp(c):.2f}' for c in cs)
            + ')'
            + other_txt
        )
    regs = sorted({rg for c in cs for rg in _regions(c['metrics'])})
    where = ', '.join(_rng(a, e) for a, e, _ in regs)
    why = {explain_speed(r, 0.5 * (a + e)) for a, e, _ in regs} - {''}
    txt = (
        f'{conv}: impact jumps '
        + ' / '.join(str(j) for j, _ in counts)
        + ', contact loss over '
        + ' / '.join(f'{w:g}' for _, w in counts)
        + ' rpm, peak X_max−X_min '
        + ' / '.join(f'{_pp(c):.2f}' for c in cs)
        + ' (cases in order)'
    )
    if regs:
        txt += f'; the contact loss is at {where} rpm' + (
            f' ({"; ".join(sorted(why))})' if why else ''
        )
    modes = [c.get('lowest_mode') for c in cs]
    f0 = r['modes'][0]['frequency_hz']
    if all(modes) and any(f'{f0:.0f} Hz mode' in w for w in why):
        txt += '; damping ratio of the lowest mode ' + ' / '.join(
            f'{m["damping_ratio"]:.2%}' for m in modes
        )
    return txt + other_txt


def _n_speeds(n: int) -> str:
    return f'{n} speed' + ('' if n == 1 else 's')


def _transition_text(results: dict) -> str:
    """What the non-period-1 points of the bifurcation runs are, from the re-run without the
    planet-bearing clearance."""
    out = []
    for c in CONVENTIONS:
        r = results[c]
        per = r['bifurcation_periods']
        odd = {k: v for k, v in per.items() if k != '1'}
        if not odd:
            out.append(f'{c}: period-1 at every speed')
            continue
        txt = f'{c}: ' + '; '.join(
            f'{"not periodic" if k == "none" else "period-" + k} at {_n_speeds(v["count"])} '
            f'({_rng(v["min_rpm"], v["max_rpm"])} rpm)'
            for k, v in odd.items()
        )
        w = r.get('bifurcation_without_planet_clearance')
        if w:
            wp = w['periods']
            n = sum(v['count'] for v in wp.values())
            n1 = wp.get('1', {}).get('count', 0)
            txt += f'; with {w["override"]} at the same speeds {n1} of {n} are period-1'
            rest = {k: v for k, v in wp.items() if k != '1'}
            if rest:
                txt += (
                    ' ('
                    + '; '.join(
                        f'{"not periodic" if k == "none" else "period-" + k}: {v["count"]} '
                        f'({_rng(v["min_rpm"], v["max_rpm"])} rpm)'
                        for k, v in rest.items()
                    )
                    + ')'
                )
            if n1 >= 0.8 * n:
                txt += (
                    ', so the multi-period and non-periodic responses come from the planet bearings rattling in '
                    'their clearance'
                )
        regs = _regions(r['sweep'])
        txt += (
            '; the Fig. 5 sweep loses mesh contact at '
            + ', '.join(_rng(a, e) for a, e, _ in regs)
            + ' rpm'
            if regs
            else '; the meshes never lose contact, so the mesh backlash the paper credits plays no part'
        )
        out.append(txt)
    return '. '.join(x[0].upper() + x[1:] for x in out) + '.'


def _fig7_anchor_text(results: dict) -> str:
    """Where Fig. 7's contact loss is at the anchor mode: how little the mesh damping ratio damps it."""
    out = []
    for c in CONVENTIONS:
        r = results[c]
        cs = r['studies']['fig7']['cases']
        f0 = r['modes'][0]['frequency_hz']
        regs = sorted({rg for x in cs for rg in _regions(x['metrics'])})
        at_f0 = any(f'{f0:.0f} Hz mode' in explain_speed(r, 0.5 * (a + e)) for a, e, _ in regs)
        if at_f0 and _is_anchor_mode(r) and all(x.get('lowest_mode') for x in cs):
            z = [x['lowest_mode']['damping_ratio'] for x in cs]
            out.append(
                f'{c}: the contact loss is at the {f0:.1f} Hz anchor mode, whose damping ratio only goes '
                f'{z[0]:.2%} → {z[-1]:.2%} over the cases: the anchor, not the mesh, damps it'
            )
    return (' ' + '. '.join(x[0].upper() + x[1:] for x in out) + '.') if out else ''


def _periods_text(results: dict, lossy: list[str], quasi: str) -> str:
    """Figs. 3-4: per convention, period-1 everywhere (and why that is expected) or what the
    other responses are (``quasi``)."""
    out = []
    for c in CONVENTIONS:
        if all(_settled_period(p) == 1 for p in results[c]['periodicity']):
            t = f'{c}: period-1 at all {len(results[c]["periodicity"])} speeds'
            if c not in lossy:
                t += (
                    ' and no contact loss in the sweep: without contact loss, a clearance rattle or a parametric '
                    'instability a gear response has no sub-harmonics of the mesh excitation'
                )
            out.append(t[0].upper() + t[1:] + '.')
    return ' '.join(out + ([quasi] if quasi else []))


def _zero_backlash_text(results: dict) -> str:
    """Fig. 9 with b = 0, per convention, from the study's numbers: linear, or which
    jumps remain (the support clearances are then the only nonlinearity); and where
    the b > 0 cases lose contact."""
    zparts = []
    for c in CONVENTIONS:
        zero = results[c]['studies']['fig9']['cases'][-1]
        zm = zero['metrics']
        if _is_linear(zero):
            zparts.append(
                f'{c}: no jump, no up/down hysteresis where the response is periodic (largest difference '
                f'{max(zm[m]["hysteresis_gap"] for m in MESHES):.1e}), contact class always none'
            )
        else:
            js = sorted({x for m in MESHES for x in zm[m]['jump_speeds_rpm']})
            nj = sum(zm[m]['n_jumps'] for m in MESHES)
            zparts.append(
                f'{c}: {nj} jump{"" if nj == 1 else "s"}'
                + (f' at {", ".join(f"{x:g}" for x in js)} rpm' if js else '')
                + f', up/down difference at periodic points up to '
                f'{max(zm[m]["hysteresis_gap"] for m in MESHES):.2g}, contact classes '
                + '/'.join(sorted({k for m in MESHES for k in zm[m]['impact_kinds']}))
                + ': with the mesh backlash gone, the support clearances are the only nonlinearity left, '
                'so these come from them'
            )
    z = (
        'b = 0 removes the mesh dead zones (the support clearances stay). '
        + '; '.join(zparts)
        + '. '
    )
    lost = {
        c: sorted(
            {
                rg
                for x in results[c]['studies']['fig9']['cases'][:-1]
                for rg in _regions(x['metrics'])
            }
        )
        for c in CONVENTIONS
    }
    for c in CONVENTIONS:
        if lost[c]:
            z += (
                f'With backlash ({c}) contact is lost at {", ".join(_rng(a, e) for a, e, _ in lost[c])} rpm '
                f'(row 10). '
            )
    return z


def reasons(results: dict) -> dict:
    """Why the model differs from the paper, per claim, from the numbers of both runs."""
    ph, pa = results['physical'], results['paper']
    info = ph['model']['model']
    load = info['mean_mesh_load_n']['sun_planet']
    T1 = info['input_torque_n_m']
    b = ph['sweep']['sun_planet']['backlash_over_bc']
    low_txt = ', '.join(f'{m["frequency_hz"]:.1f} Hz' for m in _low_modes(ph))

    def speeds(conv):
        return ', '.join(f'{m["speed_rpm_f_exc"]:.0f}' for m in _low_modes(results[conv]))

    past = min(ph['sweep'][m]['mean_level'] for m in MESHES) - b
    lossy = [c for c in CONVENTIONS if _regions(results[c]['sweep'])]
    half = {
        c: 0.5 * max(results[c]['sweep'][m]['max_peak_to_peak'] for m in MESHES)
        for c in CONVENTIONS
    }
    load_txt = (
        f'F_1 = 1 maps through Eq. 13 to T_1 = {T1:.0f} N·m, a mean mesh force of {load / 1e3:.1f} kN, '
        f'which holds every mesh about {past:.1f} b_c past its backlash; '
    )
    if lossy:
        load_txt += (
            'the dynamic response exceeds that only at the speeds listed ('
            + ', '.join(lossy)
            + ' convention'
            + ('s' if len(lossy) > 1 else '')
            + ').'
        )
    else:
        load_txt += (
            'the largest dynamic half-amplitude of the sweeps, '
            + ' and '.join(f'{half[c]:.2f} b_c ({c})' for c in CONVENTIONS)
            + ', stays below it, so no mesh ever loses contact.'
        )
    stories = {c: contact_story(results[c]) for c in CONVENTIONS}
    contact = (
        '. '.join(stories[c][0].upper() + stories[c][1:] for c in CONVENTIONS) + '. ' + load_txt
    )
    near = {
        c: [
            f'{l}×f_exc meets the {m["frequency_hz"]:.0f} Hz mode (damping ratio {m["damping_ratio"]:.2f}) at '
            f'{m["speed_rpm_f_exc"] / l:.0f} rpm'
            for m in _low_modes(results[c], 5000.0)
            for l in (1, 2, 3)
            if any(abs(m['speed_rpm_f_exc'] / l - x) <= JUMP_TOL * x for x in JUMP_CLAIMS.values())
        ]
        for c in CONVENTIONS
    }
    res_txt = (
        f"The coupled model's lowest modes ({low_txt}) are met by f_exc at {speeds('physical')} rpm "
        f'(physical) and {speeds("paper")} rpm (paper convention); '
    )
    if any(near.values()):
        res_txt += (
            'within ±5 % of 9100 or 7100 rpm: '
            + '; '.join(f'{c}: ' + ', '.join(v) for c, v in near.items() if v)
            + '.'
        )
    else:
        res_txt += (
            'no harmonic l·f_exc (l ≤ 3) meets one of them within ±5 % of 9100 or 7100 rpm, where only the '
            'single-mesh estimates of model-notes item 7 put resonances.'
        )
    sens = []
    for c in CONVENTIONS:
        sens.append(contact_story(results[c], results[c]['sensitivity']['sweep']))
    sens_txt = f' Sensitivity run outside the verdicts, {SENSITIVITY}: ' + '; '.join(sens) + '.'
    quasi = ' '.join(t for t in (_quasi_text(ph), _quasi_text(pa)) if t)

    def nonlinear_anywhere(key):
        return {
            c: any(any(_nonlinear_count(x)) for x in results[c]['studies'][key]['cases'])
            for c in CONVENTIONS
        }

    # Fig. 8: how much the amplitude grows with F_1
    f8 = {c: [_pp(x) for x in results[c]['studies']['fig8']['cases']] for c in CONVENTIONS}
    f8_txt = ', '.join(f'×{v[-1] / v[0]:.2f} ({c})' for c, v in f8.items())
    nl8 = nonlinear_anywhere('fig8')
    # Fig. 9
    shifts = {c: _backlash_shift(results[c]['studies']['fig9']) for c in CONVENTIONS}
    z = _zero_backlash_text(results)
    sh = [c for c in CONVENTIONS if shifts[c] is not None]
    if sh:
        z += (
            f'In the {" and ".join(sh)} convention{"s" if len(sh) > 1 else ""} contact is never lost, so the '
            f'b = 10 and 5 µm curves are the b = 0 curve shifted by b/b_c (f(x) = x − b for x > b): the '
            f'backlash has no other effect.'
        )
    # spectra: are the fractional lines sub-harmonics or a fixed-frequency oscillation?
    spec_notes = []
    for c in CONVENTIONS:
        r = results[c]
        f0 = r['modes'][0]['frequency_hz']
        for sp in r['spectra']:
            for m in MESHES:
                for p in _present(sp, m):
                    if p['fraction'] >= 1:
                        continue
                    note = (
                        f'{c}, {sp["speed_rpm"]:g} rpm, {m.replace("_", "–")}: {p["frequency_hz"]:.2f} Hz '
                        f'= {p["order"]:.3f} f_exc'
                    )
                    if abs(p['order'] - p['fraction']) <= 0.005 * p['fraction']:
                        note += ', an exact sub-harmonic (the response there is ' + (
                            f'period-{sp["period"]}' if sp['period'] else 'not periodic'
                        )
                        same = [q for q in r['periodicity'] if q['speed_rpm'] == sp['speed_rpm']]
                        wp = same[0].get('without_planet_clearance') if same else None
                        if wp and wp['period'] == 1:
                            note += '; from the planet-bearing rattle, row 1'
                        note += ')'
                    else:
                        near = [
                            (l, m0['frequency_hz'])
                            for m0 in _low_modes(r)
                            for l in (1, 2, 3)
                            if abs(p['frequency_hz'] * l - m0['frequency_hz'])
                            <= 0.03 * m0['frequency_hz']
                        ]
                        if near:
                            l, fm = near[0]
                            note += (
                                f' (×{l} = {fm:.1f} Hz mode)'
                                if l > 1
                                else f' (near the {fm:.1f} Hz mode)'
                            )
                    spec_notes.append(note)
        # non-harmonic lines that stay put while f_exc changes are a free oscillation, not sub-harmonics
        fixed = []
        for sp in r['spectra']:
            nh = [
                l['frequency_hz']
                for l in sp['dominant_hz']['sun_planet']
                if abs(l['order'] - round(l['order'])) > 0.02
            ]
            if nh:
                fixed.append((sp['speed_rpm'], min(nh), sp['excitation_hz']))
        if len(fixed) >= 2:
            fs = [f for _, f, _ in fixed]
            fe = [e for _, _, e in fixed]
            if (max(fs) - min(fs)) <= 0.1 * min(fs) and (max(fe) - min(fe)) >= 0.2 * min(fe):
                spec_notes.append(
                    f'{c}: the lowest non-harmonic line stays at {min(fs):.1f}–{max(fs):.1f} Hz at '
                    f'{", ".join(f"{n:g}" for n, _, _ in fixed)} rpm while f_exc changes by '
                    f'{(max(fe) / min(fe) - 1):.0%}: a free oscillation near the {f0:.1f} Hz mode, '
                    f'not a sub-harmonic of the mesh excitation'
                )
    spec = (
        'A period-1 steady state has lines only at whole multiples of f_exc; lines at 0.25/0.5/0.75 f_m need a '
        'period-4 (or quasi-periodic) response. The paper is inconsistent here: it reports a period-3 response '
        'at 2000 rpm (Fig. 3), whose extra lines would be at 1/3 and 2/3 f_m, yet its Table 5 lists quarter '
        'multiples at that speed.'
    )
    if spec_notes:
        spec += ' Lines found: ' + '; '.join(spec_notes) + '.'
    return {
        'periods': _periods_text(results, lossy, quasi),
        'transition': _transition_text(results),
        'jump_ext': contact + ' ' + res_txt + sens_txt,
        'jump_int': contact + ' ' + res_txt + sens_txt,
        'superharmonic': (
            'Secondary peaks lie where a harmonic l = 2, 3 of f_exc meets a mode; the stiffness, error '
            'and force harmonics put l = 2, 3 into the excitation, so such peaks are harmonic '
            "resonances even of the linear model. Counted as the paper's super-harmonic response only "
            'where contact is lost at the secondary peak.'
        ),
        'fig6': ' '.join(_study_story(results[c], 'fig6') + '.' for c in CONVENTIONS),
        'fig7': (
            ' '.join(_study_story(results[c], 'fig7') + '.' for c in CONVENTIONS)
            + _fig7_anchor_text(results)
        ),
        'fig8': (
            f'X_max−X_min grows {f8_txt} for F_1 = 1 → 1.5: the force harmonics are fractions of F_1 and the '
            f'stiffness fluctuation acts on the load-induced deflection (the transmission-error excitation does '
            f'not scale), and X_max rises with the mean load. '
            + ' '.join(_study_story(results[c], 'fig8') + '.' for c in CONVENTIONS)
            + (
                ' Where there are no jumps or impacts, the "unchanged" part of the claim is empty.'
                if not all(nl8.values())
                else ''
            )
        ),
        'fig9_zero': z,
        'fig9_trend': ' '.join(_study_story(results[c], 'fig9') + '.' for c in CONVENTIONS),
        'spectra': spec,
    }


# --------------------------------------------------------------------------- report
def _img(name: str, alt: str) -> str:
    return f'![{alt}](figures/{name})'


def _modes_paragraph(results: dict) -> str:
    """Where the paper's jump speeds sit against the coupled model's modes, and why the
    translational modes are so heavily damped, from the numbers of the physical run."""
    ph = results['physical']
    info = ph['model']['model']
    ms = ph['masses_kg']
    cd = info['mesh_damping_n_s_per_m']
    hz = ph['model']['excitation_hz_per_rpm']
    paper_hz = results['paper']['model']['excitation_hz_per_rpm']
    near = [
        m
        for m in _low_modes(results['paper'], 5000.0)
        if any(abs(m['speed_rpm_f_exc'] - c) <= JUMP_TOL * c for c in JUMP_CLAIMS.values())
    ]
    hi = [m for m in ph['modes'] if m['frequency_hz'] > 1000.0]
    txt = (
        "The paper's jump speeds (9100 rpm external, 7100 rpm internal) are where f_m in Hz equals the single-mesh "
        'estimates sqrt(k/(1/m_es + 1/m_ep)) ≈ 2208 rad/s and sqrt(k_rm/m_ep) ≈ 1732 rad/s (model-notes item 7); '
    )
    if near:
        txt += (
            'in the paper convention the coupled model has modes there: '
            + ', '.join(
                f'{m["frequency_hz"]:.1f} Hz at {m["speed_rpm_f_exc"]:.0f} rpm' for m in near
            )
            + '. '
        )
    else:
        txt += (
            f'the coupled model has no mode within ±{JUMP_TOL:.0%} of them (f_exc there: '
            f'{9100 * paper_hz:.0f} and {7100 * paper_hz:.0f} Hz in the paper convention, '
            f'{9100 * hz:.0f} and {7100 * hz:.0f} Hz in the physical one). '
        )
    txt += (
        f'With the inertias as printed (Table 1, model-notes item 8) the rotational equivalent masses I/r² are '
        f'{ms["rotational"][0]:.0f}–{ms["rotational"][1]:.0f} kg while the translational masses are '
        f'{ms["translational"][0]:.3g}–{ms["translational"][1]:.3g} kg, and the Eq. 23 mesh damping '
        f'coefficients ({min(cd.values()):.3g}–{max(cd.values()):.3g} N·s/m) follow from the heavy rotational '
        f'masses: '
    )
    if hi:
        txt += (
            f'the modes above 1 kHz have damping ratios of {min(m["damping_ratio"] for m in hi):.2f}–'
            f'{max(m["damping_ratio"] for m in hi):.2f}'
        )
    txt += f', and {ph["n_real_eigenvalues"]} eigenvalues of the linearised system are real (overdamped motions).'
    return txt


def _modes_table(results: dict) -> list[str]:
    ph, pa = results['physical']['modes'], results['paper']['modes']
    lines = [
        '| mode (Hz) | multiplicity | damping ratio | speed where f_exc = mode, physical (rpm) | '
        'same, paper convention (rpm) |',
        '|---:|---:|---:|---:|---:|',
    ]
    for a, b in zip(ph[:6], pa[:6]):
        lines.append(
            f'| {a["frequency_hz"]:.1f} | {a["multiplicity"]} | {a["damping_ratio"]:.4f} | '
            f'{a["speed_rpm_f_exc"]:.0f} | {b["speed_rpm_f_exc"]:.0f} |'
        )
    return lines


def _spectra_table(results: dict) -> list[str]:
    lines = [
        '| convention | speed (rpm) | f_m (Hz) | f_exc (Hz) | period | mesh | 0.25 f_exc | 0.5 f_exc | '
        '0.75 f_exc | 1.0 f_exc |',
        '|---|---:|---:|---:|---|---|---|---|---|---|',
    ]
    for conv in CONVENTIONS:
        for s in results[conv]['spectra']:
            for m in MESHES:
                cells = []
                for p in s['peaks'][m]:
                    if p['present']:
                        cells.append(
                            f'**{p["frequency_hz"]:.1f} Hz** ({p["level_db_re_fexc"]:.0f} dB)'
                        )
                    else:
                        cells.append(
                            f'— ({p["level_db_re_fexc"]:.0f} dB)'
                            if math.isfinite(p['level_db_re_fexc'])
                            else '—'
                        )
                per = s['period'] if s['period'] else 'none'
                lines.append(
                    f'| {conv} | {s["speed_rpm"]:g} | {s["mesh_hz"]:.1f} | {s["excitation_hz"]:.2f} | '
                    f'{per} | {m.replace("_", "–")} | ' + ' | '.join(cells) + ' |'
                )
    return lines


def _study_table(results: dict, key: str) -> list[str]:
    lines = [
        '| convention | case | mesh | jumps (both branches) | speeds with contact loss (rpm) | max X_max−X_min | at (rpm) | mean X | '
        'max X_max | min X_min |',
        '|---|---|---|---:|---:|---:|---:|---:|---:|---:|',
    ]
    for conv in CONVENTIONS:
        for c in results[conv]['studies'][key]['cases']:
            for m in MESHES:
                x = c['metrics'][m]
                lines.append(
                    f'| {conv} | {c["label"]} | {m.replace("_", "–")} | {x["n_jumps"]} | '
                    f'{_union_width({mm: x if mm == m else {**x, "impact_regions": []} for mm in MESHES}):g} | '
                    f'{x["max_peak_to_peak"]:.3f} | '
                    f'{x["max_peak_to_peak_at_rpm"]:g} | {x["mean_level"]:.3f} | {x["max_x_max"]:.3f} | '
                    f'{x["min_x_min"]:.3f} |'
                )
    return lines


def _cli_for_study(key: str, spec: dict, conv: str, st: Settings) -> str:
    s = st.study_speeds
    parts = (
        ['planetary-monitor study', GEARSET]
        + [f"--set '{b}'" for b in spec['base']]
        + [f"--vary '{v}'" for v in spec['vary']]
    )
    if spec['labels']:
        parts += [f"--label '{lab}'" for lab in spec['labels']]
    parts += [
        f'--convention {conv}',
        f'--from {s[0]:g} --to {s[-1]:g} --step {s[1] - s[0]:g}',
        f'--transient-periods {st.sweep_transient} --kept-periods {st.sweep_kept}',
        '--out DIR',
    ]
    return ' '.join(parts)


def write_report(out: Path, results: dict, st: Settings, elapsed_s: float, command: str) -> Path:
    rs = reasons(results)
    ph = results['physical']
    sg = st.speeds
    grid = (
        f'--from {sg[0]:g} --to {sg[-1]:g} --step {sg[1] - sg[0]:g} --transient-periods {st.sweep_transient} '
        f'--kept-periods {st.sweep_kept}'
    )
    info = ph['model']
    L: list[str] = []
    L += [
        '# Reproduction of the seed paper, Sect. 4 (Dong et al. 2021)',
        '',
        '<!-- generated by scripts/reproduce_paper.py: edit the script, not this file -->',
        '',
        f'Generated by `{command}` in {elapsed_s / 60:.1f} min'
        + (
            ' (**quick smoke-test mode: coarse grid, short windows — not the reference result**)'
            if st.quick
            else ''
        )
        + '. `python scripts/reproduce_paper.py --out DIR --quick` runs the same pipeline on a coarse grid in '
        'seconds.',
        '',
        'The model is run as it is (gear set `dong2021`: Tables 1–2 with the inertias as printed, the harmonic '
        'sets of Sects. 4.1–4.2); nothing is tuned to match the paper. Every claim of Sect. 4 is checked in both '
        'excitation conventions (model-notes item 7): **physical**, ω_m = 2π f_m, and **paper**, ω_m = f_m '
        "numerically, the units slip that puts the paper's single-mesh resonance estimates at its jump speeds. "
        'In the paper convention the simulated mesh excitation is f_exc = f_m/2π = 0.0382·n Hz; in the physical '
        'one f_exc = f_m = 0.24·n Hz.',
        '',
        '## What was run',
        '',
        _files_line(results),
        f'- Model: {info["model"]["ndof"]} DOF (ring fixed), ω_n = {info["omega_n_rad_s"]:.0f} rad/s, '
        f'F_1 = 1 → input torque T_1 = {info["model"]["input_torque_n_m"]:.0f} N·m, mean mesh force '
        f'{info["model"]["mean_mesh_load_n"]["sun_planet"] / 1e3:.2f} kN per mesh, mesh damping '
        f'{info["model"]["mesh_damping_n_s_per_m"]["sun_planet"]:.3g} / '
        f'{info["model"]["mesh_damping_n_s_per_m"]["ring_planet"]:.3g} N·s/m (sun–planet / ring–planet, Eq. 23), '
        f'backlash b = {info["backlash_over_bc"]["sun_planet"]:g} b_c (b_c = {info["length_scale_m"] * 1e6:g} µm).',
        f'- Grid: {st.describe()}.',
        "- Quantity: X = (δ − e)/b_c of planet 1's meshes (the dead-zone argument; drive-flank contact for "
        'X > b/b_c). Period: smallest k (1..8) with Poincaré points repeating every k excitation periods to '
        '0.5 % of the response amplitude, else "not periodic". Contact: `none` (X_min > b/b_c), '
        '`single_sided` (−b < X_min·b_c ≤ b), `double_sided`. Jumps: `planetary_monitor.gearbox.sweep` criterion '
        '(a discontinuity ≥ 5× the local trend with a change of contact class, or the end of an up/down '
        'bistable range).',
        '- A spectral line at r·f_exc counts as present when it is a local maximum within ±4 % of r·f_exc, '
        '≥ 10 dB over the local floor and ≥ −40 dB re the 1.0 f_exc line.',
        '- Sect. 4.2 parameter sets: Fig. 6 ξ = 0.035 on both meshes and the three harmonic sets applied to both '
        'meshes (the paper does not say which mesh; assumption); Figs. 7–9 external harmonics k = 0.1, 0.04, 0.02 '
        'and internal k = 0.05, 0.02, 0.01 (Sect. 4.1; for Figs. 8–9 the paper lists one set, taken as the '
        'external one); Fig. 7 ξ varied on both meshes (ξ_rp = ξ_sp); Fig. 9 b varied on both meshes, support '
        'clearances unchanged.',
        '',
        '## Verdicts',
        '',
        '| # | claim of the paper | model, physical convention | verdict | model, paper convention | verdict | '
        'why they differ |',
        '|---|---|---|---|---|---|---|',
    ]
    verdicts = {}
    for i, (key, claim, fn) in enumerate(CLAIMS, start=1):
        vph, tph = fn(results['physical'])
        vpa, tpa = fn(results['paper'])
        verdicts[key] = {
            'claim': claim,
            'physical': {'verdict': vph, 'model': tph},
            'paper': {'verdict': vpa, 'model': tpa},
            'reason': rs[key],
        }
        L.append(f'| {i} | {claim} | {tph} | **{vph}** | {tpa} | **{vpa}** | {rs[key]} |')
    L += ['', '**In short.** ' + summary_text(results, verdicts), '']
    L += [
        '',
        '## Why the model and the paper differ',
        '',
        '**Where the resonances fall.** Linearised model (all springs engaged, mean mesh stiffness): undamped '
        'natural frequencies, damping ratios of the eigenvalues, and the input speed at which the simulated mesh '
        'excitation f_exc meets each one (harmonics l f_exc meet it at 1/l of that speed):',
        '',
    ]
    L += _modes_table(results)
    L += [
        '',
        _modes_paragraph(results),
        '',
        '**Where contact is lost.** ' + rs['jump_ext'].split(' The coupled')[0],
        '',
        '**Context: geometry-consistent inertias** (`dong2021_consistent`, model-notes item 8). Its lowest modes: '
        + ', '.join(
            f'{m["frequency_hz"]:.0f} Hz (ζ = {m["damping_ratio"]:.2f})'
            for m in ph['context']['modes'][:4]
        )
        + '. Sweep summary:',
        '',
    ]
    for conv in CONVENTIONS:
        c = results[conv]['context']
        L.append(
            f'- {conv}: '
            + '; '.join(
                f'{m.replace("_", "–")}: {_jump_text(c["sweep"][m])}, max X_max−X_min '
                f'{c["sweep"][m]["max_peak_to_peak"]:.2f} at {c["sweep"][m]["max_peak_to_peak_at_rpm"]:g} rpm'
                for m in MESHES
            )
            + f' ([figure](figures/{c["png"]}))'
        )
    L += [
        '',
        f'**Sensitivity: a lighter load** (`--set {SENSITIVITY}`, T_1 = '
        f'{ph["sensitivity"]["model"]["model"]["input_torque_n_m"]:.0f} N·m; not used in the verdicts). '
        'How F_1 maps to a torque decides whether contact is lost (model-notes item 7):',
        '',
    ]
    for conv in CONVENTIONS:
        c = results[conv]['sensitivity']
        L.append(
            f'- {conv}: '
            + '; '.join(f'{m.replace("_", "–")}: {_jump_text(c["sweep"][m])}' for m in MESHES)
            + f' ([figure](figures/{c["png"]}))'
        )
    L += ['', '## Figures', '']
    L += [
        '### Figs. 3–4: time histories and phase portraits at 2000, 4000, 8000 rpm',
        '',
        'Each row: the last periods of the steady-state window (left) and the phase portrait X vs dX/dτ with '
        'the Poincaré points (red, once per excitation period). Reproduce one panel with '
        '`planetary-monitor simulate dong2021 --speed-rpm 2000 [--convention paper] --out DIR`.',
        '',
    ]
    for conv in CONVENTIONS:
        r = results[conv]
        L += [
            f'{conv} convention — ' + _fmt_settled(r['periodicity']),
            '',
            _img(r['fig3'], f'Fig. 3, external mesh, {conv}'),
            '',
            _img(r['fig4'], f'Fig. 4, internal mesh, {conv}'),
            '',
        ]
    L += [
        '### Fig. 5: X_max / X_min vs speed',
        '',
        'Up branch solid, down branch dashed; jumps would be marked ▲/▼ and impact ranges shaded. '
        f'`planetary-monitor sweep dong2021 {grid} [--convention paper] --out DIR`.',
        '',
    ]
    for conv in CONVENTIONS:
        r = results[conv]
        L += [
            f'{conv} convention: '
            + '; '.join(
                f'{m.replace("_", "–")}: {_jump_text(r["sweep"][m])}, '
                f'resonance peaks at {", ".join(f"{p:g}" for p in r["sweep"][m]["resonance_peaks_rpm"]) or "—"} rpm'
                for m in MESHES
            ),
            '',
            _img(r['fig5'], f'Fig. 5, {conv}'),
            '',
        ]
    for key, spec in STUDIES.items():
        L += [f'### {spec["title"]}', '']
        L += [
            f'Regenerate: `{_cli_for_study(key, spec, "CONV", st)}` with CONV = physical or paper.',
            '',
        ]
        L += _study_table(results, key)
        L += ['']
        for conv in CONVENTIONS:
            L += [_img(results[conv]['studies'][key]['png'], f'{key} {conv}'), '']
    L += [
        '### Figs. 15a–17a and Tables 4–6: spectra at 1500, 2000, 2500 rpm',
        '',
        'Lines found near r·f_exc (bold: present by the rule above; otherwise the level at r·f_exc in dB re the '
        "1.0 f_exc line). The paper's theory values (Tables 4–6) are 89.96/181.75/271.53/360.03 Hz at 1500 rpm, "
        '121.89/241.60/361.49/481.20 Hz at 2000 rpm and 150/301.45/449.45/600.91 Hz at 2500 rpm.',
        '',
    ]
    L += _spectra_table(results)
    L += ['']
    for conv in CONVENTIONS:
        L += [_img(results[conv]['fig15_17'], f'spectra {conv}'), '']
    L += [
        '### Bifurcation diagrams (Poincaré points vs speed)',
        '',
        f'`planetary-monitor bifurcation dong2021 --from {sg[0]:g} --to {sg[-1]:g} --step {sg[1] - sg[0]:g} '
        f'--transient-periods {st.sweep_transient} --kept-periods {st.bif_kept} [--convention paper] --out DIR`.',
        '',
    ]
    for conv in CONVENTIONS:
        r = results[conv]
        L += [
            f'{conv} convention: '
            + '; '.join(
                f'{"not periodic" if k == "none" else "period-" + k}: {v["count"]} '
                f'speeds ({v["min_rpm"]:g}–{v["max_rpm"]:g} rpm)'
                for k, v in r['bifurcation_periods'].items()
            ),
            '',
            _img(r['bifurcation'], f'bifurcation {conv}'),
            '',
        ]
    L += [
        '## The analysis subcommands',
        '',
        'Each writes CSV + JSON + PNG (labelled axes with units) under `--out DIR`, prints one JSON document '
        'with `--json`, takes `--set dotted.key=value` (repeatable), `--convention physical|paper`, `--planet I`, '
        '`--transient-periods`, `--kept-periods` and shows a progress bar on stderr when it is a terminal (or with '
        '`--progress`); errors are one line, exit status 2.',
        '',
        '| command | what | files |',
        '|---|---|---|',
        '| `simulate GEARSET --speed-rpm N [--samples-per-period K] [--show-periods P]` | steady-state time '
        'history, phase portrait with Poincaré points, amplitude spectrum of both meshes; period, X_max/X_min and '
        'contact per mesh (every planet), lines at 0.25/0.5/0.75/1.0 f_exc | `simulate.csv` (time, phase, X and '
        "dX/dτ of every planet's meshes), `simulate.json`, `simulate.png` |",
        '| `sweep GEARSET --from A --to B --step S [--direction up\\|down\\|both]` | X_max/X_min vs speed with '
        'continuation, jumps, impact regions (`none`, `single_sided`, `double_sided`) | `sweep.csv`, `sweep.json` '
        '(`points`, `jumps`, `impact_regions`, `settings`), `sweep.png` |',
        '| `study GEARSET --vary KEY=V1,V2,... [--vary ...] [--label TEXT ...]` | the sweep for each value, '
        'overlaid; `*` in KEY expands over a section (`meshes.*.damping_ratio`), repeated `--vary` change in '
        'lockstep | `study.csv`, `study.json` (per case: metrics, points, jumps), `study.png` |',
        '| `bifurcation GEARSET [--from --to --step]` | Poincaré points (once per excitation period) vs speed | '
        '`bifurcation.csv`, `bifurcation.json` (period and distinct Poincaré points per speed), '
        '`bifurcation.png` |',
        '',
    ]
    L += [
        '## Regenerating',
        '',
        f'`{command}` rewrites this file, the figures under `figures/` and `figures/reproduction_summary.json` '
        '(all numbers behind the tables). The analyses are `planetary_monitor/gearbox/analyses.py`; the subcommands '
        '`simulate`, `sweep`, `study` and `bifurcation` regenerate any single figure.',
        '',
    ]
    path = out / 'paper_reproduction.md'
    path.write_text('\n'.join(L))
    summary = {
        'command': command,
        'elapsed_s': elapsed_s,
        'quick': st.quick,
        'verdicts': verdicts,
        'results': results,
    }
    (out / 'figures' / 'reproduction_summary.json').write_text(
        json.dumps(_plain(summary), indent=1, allow_nan=True)
    )
    return path


def _plain(o):
    if isinstance(o, dict):
        return {str(k): _plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_plain(v) for v in o]
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def render_only(out: Path) -> int:
    """Rewrite the report from the saved summary of an earlier run (same settings, elapsed
    time and command as that run)."""
    path = out / 'figures' / 'reproduction_summary.json'
    try:
        summary = json.loads(path.read_text())
        results, quick = summary['results'], bool(summary['quick'])
        elapsed, command = float(summary['elapsed_s']), str(summary['command'])
    except FileNotFoundError:
        print(
            f'reproduce_paper: {path} not found: run without --render-only first', file=sys.stderr
        )
        return 2
    except (ValueError, KeyError, TypeError) as e:
        print(f'reproduce_paper: {path} is not a reproduction summary ({e})', file=sys.stderr)
        return 2
    report = write_report(out, results, Settings.make(quick), elapsed, command)
    print(f'rewrote {report} from {path}', file=sys.stderr)
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split('\n\n')[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        '--out',
        default='docs',
        help='output folder (default docs): paper_reproduction.md, figures/',
    )
    ap.add_argument(
        '--quick', action='store_true', help='coarse grid and short windows: a smoke test'
    )
    ap.add_argument('--quiet', action='store_true', help='no progress messages on stderr')
    ap.add_argument(
        '--render-only',
        action='store_true',
        help='rewrite OUT/paper_reproduction.md from OUT/figures/reproduction_summary.json of an earlier '
        'run, without running the model (after editing the report text)',
    )
    args = ap.parse_args(argv)
    out = Path(args.out)
    figdir = out / 'figures'
    if args.render_only:
        return render_only(out)
    figdir.mkdir(parents=True, exist_ok=True)
    st = Settings.make(args.quick)
    log = Progress(not args.quiet)
    t0 = time.perf_counter()
    # load every gear set once, so that both conventions run on the same data even if a file
    # changes meanwhile; record the files' hashes and warn when they changed during the run
    gearsets = {name: load_gearset(name) for name in (GEARSET, CONTEXT_GEARSET)}
    hashes = {name: _file_hash(gs.source) for name, gs in gearsets.items()}
    results = {}
    for conv in CONVENTIONS:
        results[conv] = run_convention(conv, st, figdir, log, gearsets)
    elapsed = time.perf_counter() - t0
    changed = [n for n, h in hashes.items() if _file_hash(gearsets[n].source) != h]
    if changed:
        log(
            f'warning: {", ".join(changed)} changed on disk during the run; the report uses the versions loaded '
            f'at the start (sha256 {", ".join(hashes[n][:12] for n in changed)})'
        )
    results['gearset_files'] = {
        n: {
            'path': os.path.relpath(gearsets[n].source, ROOT),
            'sha256': hashes[n],
            'changed_during_run': n in changed,
        }
        for n in gearsets
    }
    command = (
        'python scripts/reproduce_paper.py --out '
        + (str(args.out) if not os.path.isabs(args.out) else 'DIR')
        + (' --quick' if args.quick else '')
    )
    path = write_report(out, results, st, elapsed, command)
    log(f'wrote {path} ({elapsed:.0f} s)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
