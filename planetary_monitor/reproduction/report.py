"""The reproduction report: ``paper_reproduction.md`` (text and tables from the numbers),
its figures (:class:`FigureWriter`, drawing with :mod:`planetary_monitor.gearbox.plots`) and
``figures/reproduction_summary.json`` (every number behind the tables, from which
:func:`render_only` rewrites the same report without running the model)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from planetary_monitor.errors import UserError
from planetary_monitor.gearbox import plots
from planetary_monitor.gearbox.analyses import MESHES
from planetary_monitor.plotting import save_figure
from planetary_monitor.reproduction.explain import reasons, summary_text
from planetary_monitor.reproduction.settings import (
    CONVENTIONS,
    GEARSET,
    JUMP_CLAIMS,
    JUMP_TOL,
    SENSITIVITY,
    STUDIES,
    Settings,
)
from planetary_monitor.reproduction.verdicts import (
    CLAIMS,
    _fmt_settled,
    _jump_text,
    _low_modes,
    _union_width,
)

__all__ = ['FigureWriter', 'write_report', 'render_only', 'SUMMARY_NAME']

SUMMARY_NAME = 'reproduction_summary.json'


class FigureWriter:
    """The ``draw`` callback of :func:`planetary_monitor.reproduction.runs.run_convention`:
    ``writer(file_name, plot_name, *data)`` draws ``planetary_monitor.gearbox.plots.<plot_name>
    (*data)`` and saves it as ``figdir/file_name``; returns the file name."""

    def __init__(self, figdir: Path):
        self.figdir = Path(figdir)
        self.figdir.mkdir(parents=True, exist_ok=True)

    def __call__(self, name: str, plot: str, *data) -> str:
        save_figure(getattr(plots, plot)(*data), self.figdir / name)
        return name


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
    (out / 'figures' / SUMMARY_NAME).write_text(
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


def render_only(out: Path) -> Path:
    """Rewrite ``out/paper_reproduction.md`` from ``out/figures/reproduction_summary.json`` of
    an earlier run (same settings, elapsed time and command as that run), without running
    the model. Raises :class:`~planetary_monitor.errors.UserError` when the summary is
    missing or is not one."""
    path = out / 'figures' / SUMMARY_NAME
    try:
        summary = json.loads(path.read_text())
        results, quick = summary['results'], bool(summary['quick'])
        elapsed, command = float(summary['elapsed_s']), str(summary['command'])
    except FileNotFoundError:
        raise UserError(f'{path} not found: run without --render-only first') from None
    except (ValueError, KeyError, TypeError) as e:
        raise UserError(f'{path} is not a reproduction summary ({e})') from None
    return write_report(out, results, Settings.make(quick), elapsed, command)
