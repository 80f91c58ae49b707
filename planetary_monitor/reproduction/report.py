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
    COLUMNS,
    CONVENTIONS,
    GAMMA_RS_BASE,
    GEARSET,
    JUMP_CLAIMS,
    JUMP_TOL,
    PERIOD_SPEEDS,
    SENSITIVITY,
    STUDIES,
    UNCOUPLED,
    UNCOUPLED_GEARSET,
    Settings,
)
from planetary_monitor.reproduction.verdicts import (
    CLAIMS,
    contact_loss_regions,
    contact_loss_width,
    jump_text,
    low_modes,
    settled_text,
)
from planetary_monitor.units import TWO_PI

__all__ = ['FigureWriter', 'write_report', 'render_only', 'SUMMARY_NAME']

SUMMARY_NAME = 'reproduction_summary.json'


class FigureWriter:
    """The ``draw`` callback of :func:`planetary_monitor.reproduction.runs.run_convention`.

    ``writer(file_name, plot_name, *data)`` draws ``planetary_monitor.gearbox.plots.<plot_name>
    (*data)`` and saves it as ``figdir/file_name``; returns the file name.

    Parameters
    ----------
    figdir : Path
        The figures folder (created).
    """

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
        for m in low_modes(results['paper'], 5000.0)
        if any(abs(m['speed_rpm_f_exc'] - c) <= JUMP_TOL * c for c in JUMP_CLAIMS.values())
    ]
    hi = [m for m in ph['modes'] if m['frequency_hz'] > 1000.0]
    txt = (
        "The paper's jump speeds (9100 rpm external, 7100 rpm internal) are where f_m in Hz "
        'equals the single-mesh '
        'estimates sqrt(k/(1/m_es + 1/m_ep)) ≈ 2208 rad/s and sqrt(k_rm/m_ep) ≈ 1732 rad/s '
        '(model-notes item 7); '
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
        'With the inertias as printed (Table 1, model-notes item 8) the rotational equivalent '
        'masses I/r² are '
        f'{ms["rotational"][0]:.0f}–{ms["rotational"][1]:.0f} kg while the translational masses '
        'are '
        f'{ms["translational"][0]:.3g}–{ms["translational"][1]:.3g} kg, and the Eq. 23 mesh '
        'damping '
        f'coefficients ({min(cd.values()):.3g}–{max(cd.values()):.3g} N·s/m) follow from the '
        'heavy rotational '
        f'masses: '
    )
    if hi:
        txt += (
            'the modes above 1 kHz have damping ratios of '
            f'{min(m["damping_ratio"] for m in hi):.2f}–'
            f'{max(m["damping_ratio"] for m in hi):.2f}'
        )
    txt += (
        f', and {ph["n_real_eigenvalues"]} eigenvalues of the linearised system are real '
        '(overdamped motions).'
    )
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
        '| convention | speed (rpm) | f_m (Hz) | f_exc (Hz) | period | mesh | 0.25 f_exc | 0.5 '
        'f_exc | '
        '0.75 f_exc | 1.0 f_exc |',
        '|---|---:|---:|---:|---|---|---|---|---|---|',
    ]
    for conv in [c for c in COLUMNS if c in results]:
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
                    f'| {conv} | {s["speed_rpm"]:g} | {s["mesh_hz"]:.1f} | '
                    f'{s["excitation_hz"]:.2f} | '
                    f'{per} | {m.replace("_", "–")} | ' + ' | '.join(cells) + ' |'
                )
    return lines


def _study_table(results: dict, key: str) -> list[str]:
    lines = [
        '| convention | case | mesh | jumps (both branches) | speeds with contact loss (rpm) | '
        'max X_max−X_min | at (rpm) | mean X | '
        'max X_max | min X_min |',
        '|---|---|---|---:|---:|---:|---:|---:|---:|---:|',
    ]
    for conv in [c for c in COLUMNS if c in results]:
        for c in results[conv]['studies'][key]['cases']:
            for m in MESHES:
                x = c['metrics'][m]
                only_m = {mm: x if mm == m else {**x, 'impact_regions': []} for mm in MESHES}
                lines.append(
                    f'| {conv} | {c["label"]} | {m.replace("_", "–")} | {x["n_jumps"]} | '
                    f'{contact_loss_width(only_m):g} | '
                    f'{x["max_peak_to_peak"]:.3f} | '
                    f'{x["max_peak_to_peak_at_rpm"]:g} | {x["mean_level"]:.3f} | '
                    f'{x["max_x_max"]:.3f} | '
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


# --------------------------------------------------------------------------- issue 12 sections
def _uncoupled_model_lines(results: dict) -> list[str]:
    u = results.get(UNCOUPLED)
    if not u:
        return []
    d = u['model']['model']
    om, rpm = d['mesh_omega_n_rad_s'], d['primary_resonance_rpm']
    return [
        f'- Uncoupled reading (`{UNCOUPLED_GEARSET}`): one oscillator per mesh, m_e = '
        + ' / '.join(f'{v:.0f}' for v in d['equivalent_mass_kg'].values())
        + ' kg, ω_n = '
        + ' / '.join(f'{v:.1f}' for v in om.values())
        + ' rad/s (sun–planet / ring–planet), so Ω = ω_m/ω_n = 1 at '
        + ' / '.join(f'{v:.0f}' for v in rpm.values())
        + ' rpm in the paper convention; mean load F_1 b_c k_m = '
        + ' / '.join(f'{v / 1e3:.1f}' for v in d['mean_mesh_load_n'].values())
        + ' kN, damping '
        + ' / '.join(f'{v:.3g}' for v in d['mesh_damping_n_s_per_m'].values())
        + ' N·s/m (Eq. 23).'
    ]


def _shares_section(results: dict) -> list[str]:
    """Each coupled mode's share of the meshes' motion and the resulting amplification."""
    ph = results['physical']
    sh = ph.get('mesh_shares')
    if not sh:
        return []
    u = results.get(UNCOUPLED)
    zeta = None
    if u:
        zeta = min(m['damping_ratio'] for m in u['modes'])
    lossy = [c for c in CONVENTIONS if contact_loss_regions(results[c]['sweep'])]
    head = 'Why the coupled meshes ' + (
        'never lose contact' if not lossy else 'lose contact so little'
    )
    lines = [
        f'**{head}: how little of each mesh the modes carry.** '
        'A force pair along a mesh deflects it statically by g′K⁻¹g F = Σ_r (g·φ_r)²/ω_r² F; mode '
        'r '
        'carries the share s_r = ((g·φ_r)²/ω_r²)/(g′K⁻¹g) of that (Σ s_r = 1), and at its '
        'resonance it '
        'amplifies the mesh deflection by about A_r = s_r/(2ζ_r) + (1 − s_r) (`gearbox.modal.'
        'mesh_mode_shares`; ζ_r the modal damping ratio). An isolated mesh has s = 1 and A = '
        '1/(2ζ)'
        + (f' = {1 / (2 * zeta):.0f} (ζ = {zeta:g})' if zeta else '')
        + '. The coupled model (planet 1), the modes below 1 kHz and the three largest shares:',
        '',
        '| mesh | mode (Hz) | multiplicity | modal ζ | share s_r | amplification A_r |',
        '|---|---:|---:|---:|---:|---:|',
    ]
    best = {}
    for mesh, rows in sh.items():
        keep = [r for r in rows if r['frequency_hz'] < 1000.0]
        top = sorted(rows, key=lambda r: -r['share'])[:3]
        for r in sorted({id(r): r for r in keep + top}.values(), key=lambda r: r['frequency_hz']):
            lines.append(
                f'| {mesh.replace("_", "–")} | {r["frequency_hz"]:.1f} | {r["multiplicity"]} | '
                f'{r["damping_ratio"]:.3f} | {r["share"]:.3f} | {r["amplification"]:.2f} |'
            )
        best[mesh] = max(rows, key=lambda r: r['amplification'])
    lines += [
        '',
        'The largest resonant amplification of a coupled mesh is '
        + ', '.join(
            f'{b["amplification"]:.1f}× ({m.replace("_", "–")}, {b["frequency_hz"]:.0f} Hz mode, '
            f'share {b["share"]:.2f})'
            for m, b in best.items()
        )
        + (f' against {1 / (2 * zeta):.0f}× for an isolated mesh' if zeta else '')
        + ': the mesh stiffness sits in series with the bearings and the other meshes, and the '
        'lightly damped low modes move the heavy rotational inertias, not the mesh, while the '
        'modes that '
        'do deflect '
        'the mesh are the light translational ones, overdamped by the Eq. 23 mesh damping. '
        + (
            'This, not the mapping of F_1 to a load, is why the coupled model never leaves the '
            'drive '
            'flank at F_1 = 1.'
            if not lossy
            else f'It loses contact only in the {" and ".join(lossy)} sweep (above).'
        ),
        '',
    ]
    return lines


def _osc_cell(p: dict) -> str:
    per = p['period'] if 'long_transient' not in p else p['long_transient']['period']
    n = p.get('oscillations_per_period', {})
    return f'{per or "none"} | ' + ' / '.join(f'{v:.1f}' for v in n.values())


def _oscillation_table(results: dict, cols) -> list[str]:
    lines = [
        '| speed (rpm) | claimed period | '
        + ' | '.join(
            f'{c}: Poincaré period | {c}: oscillations per period (sun–planet / ring–planet)'
            for c in cols
        )
        + ' |',
        '|---:|---:|' + '---:|---:|' * len(cols),
    ]
    by = {c: {p['speed_rpm']: p for p in results[c]['periodicity']} for c in cols}
    for sp, k in PERIOD_SPEEDS.items():
        lines.append(
            f'| {sp:g} | {k} | '
            + ' | '.join(_osc_cell(by[c][sp]) if sp in by[c] else '— | —' for c in cols)
            + ' |'
        )
    return lines


def _uncoupled_section(results: dict) -> list[str]:
    u = results.get(UNCOUPLED)
    if not u:
        return []
    sw = u['sweep']
    regs = {
        m: ', '.join(
            f'{x["direction"]} {x["start_rpm"]:g}–{x["end_rpm"]:g} rpm'
            for x in sw[m]['impact_regions']
        )
        or 'none'
        for m in MESHES
    }
    rpm = u['model']['model']['primary_resonance_rpm']
    kinds = sorted(
        {x['impact'].replace('_', '-') for m in MESHES for x in sw[m]['impact_regions']}
    )
    lost = ' and '.join(
        f'on the {m.replace("_", "–")} mesh at {regs[m]}' for m in MESHES if regs[m] != 'none'
    )
    story = (
        f'the Fig. 5 sweep loses contact ({"/".join(kinds)}) {lost}'
        if lost
        else 'the Fig. 5 sweep does not lose contact on either mesh on this grid'
    )
    return [
        "**The uncoupled reading.** Each mesh on its own with the paper's values: "
        + story
        + f' (Ω = 1 at {rpm["sun_planet"]:.0f} and {rpm["ring_planet"]:.0f} rpm; the paper: '
        '9100 and 7100 rpm). At the '
        'speeds of Figs. 3–4 the response is period-1 in the Poincaré sense but oscillates a '
        'whole number '
        'of times per mesh period where a harmonic l of the excitation meets the mesh frequency '
        '(l·Ω ≈ 1), '
        'which is most likely what the paper calls period-3, -2 and -1:',
        '',
        *_oscillation_table(results, [c for c in COLUMNS if c in results]),
        '',
    ]


def _centrifugal_lines(results: dict) -> list[str]:
    out = []
    for c in CONVENTIONS:
        r = results[c]
        w = r.get('bifurcation_with_centrifugal_preload')
        if not w:
            continue
        n = sum(v['count'] for v in w['periods'].values())
        n1 = w['periods'].get('1', {}).get('count', 0)
        out.append(f'{c}: {n1} of the {n} non-period-1 speeds become period-1')
    if not out:
        return []
    return [
        '**Centrifugal planet preload** (`excitation.centrifugal_preload`, off in the verdict '
        'runs): '
        'm_p r_c Ω_c² pushes each planet outward on its bearing, which otherwise carries no '
        'static radial '
        'load. Re-running the bifurcation speeds that are not period-1 with it: '
        + '; '.join(out)
        + '.',
        '',
    ]


def _gamma_section(results: dict) -> list[str]:
    rows = []
    for c in CONVENTIONS:
        g = results[c].get('gamma_rs')
        if not g:
            continue
        for case in g['cases']:
            for m in MESHES:
                x = case['metrics'][m]
                rows.append(
                    f'| {c} | {case["label"]} | {m.replace("_", "–")} | '
                    f'{", ".join(f"{p:g}" for p in x["resonance_peaks_rpm"][:3]) or "—"} | '
                    f'{x["max_peak_to_peak"]:.3f} | {x["max_peak_to_peak_at_rpm"]:g} | '
                    f'{x["min_x_min"]:.3f} | {len(x["impact_regions"])} |'
                )
    if not rows:
        return []
    figs = ', '.join(
        f'[{c}](figures/{results[c]["gamma_rs"]["png"]})'
        for c in CONVENTIONS
        if results[c].get('gamma_rs')
    )
    return [
        '',
        '## Sensitivity to the sun–ring mesh phase γ_rs',
        '',
        f'With planet mesh phasing on (`--set {GAMMA_RS_BASE}`; the paper ignores phasing, and '
        'for '
        'dong2021 the sun–planet and ring–planet phases of the three planets are whole cycles), '
        'γ_rs '
        '(`planets.sun_ring_phase_cycles`) shifts every ring–planet mesh against its sun–planet '
        'mesh. Up '
        f'sweeps ({figs}):',
        '',
        '| convention | case | mesh | resonance peaks (rpm) | max X_max−X_min | at (rpm) | min '
        'X_min | '
        'contact-loss ranges |',
        '|---|---|---|---|---:|---:|---:|---:|',
        *rows,
        '',
    ]


def _map_text(rm: dict) -> str:
    short = 'ζ' if rm['key_b'].endswith('damping_ratio') else 'e_1'
    parts = []
    for m, z in rm['x_min'].items():
        lost = rm['contact_lost'][m]
        cells = [
            (a, b)
            for i, a in enumerate(rm['values_a'])
            for j, b in enumerate(rm['values_b'])
            if lost[i][j]
        ]
        flat = [v for row in z for v in row]
        parts.append(
            f'{m.replace("_", "–")}: contact lost in {len(cells)} of {len(flat)} cells'
            + (
                ' ('
                + '; '.join(f'F_1 = {a:g}, {short} = {b:g}' for a, b in cells[:6])
                + (', …' if len(cells) > 6 else '')
                + ')'
                if cells
                else f', smallest X_min {min(flat):.2f}'
            )
        )
    return (
        f'F_1 × {short} over {rm["speeds_rpm"][0]:.0f}–{rm["speeds_rpm"][-1]:.0f} rpm: '
        + '; '.join(parts)
    )


def _maps_section(results: dict) -> list[str]:
    out = []
    for c in COLUMNS:
        r = results.get(c)
        if not r or not r.get('regime_maps'):
            continue
        rm = r['regime_maps']
        out += [f'- {c}: ' + '. '.join(_map_text(x) for x in rm['maps']) + '.', '']
        out += [_img(rm['png'], f'regime maps {c}'), '']
    if not out:
        return []
    return [
        '',
        '## Regime maps: where contact is lost',
        '',
        'The smallest X_min of an up sweep over a window around each resonance (the mesh '
        'oscillators: '
        '0.85–1.02 × their Ω = 1 speed; the coupled model: 0.90–1.08 × the speed where f_exc '
        'meets its '
        'lowest oscillating mode above 10 Hz), on a grid of the mean force F_1 against the mesh '
        'damping '
        'ratio ζ (both meshes) and against the first transmission-error harmonic e_1 (both '
        'meshes); the '
        'force harmonics stay relative to F_1. Cells marked "lost" enter the backlash (X_min ≤ '
        'b/b_c):',
        '',
        *out,
    ]


def _inconsistencies(results: dict) -> list[str]:
    """The paper's inconsistencies, with the numbers this run derives where it can."""
    u = results.get(UNCOUPLED)
    slip = ''
    if u:
        rpm = u['model']['model']['primary_resonance_rpm']
        om = u['model']['model']['mesh_omega_n_rad_s']
        slip = (
            f" The isolated meshes' ω_n = {om['sun_planet']:.0f} and {om['ring_planet']:.0f} "
            f'rad/s equal f_m in Hz at {rpm["sun_planet"]:.0f} and {rpm["ring_planet"]:.0f} '
            f'rpm; read physically (ω_m = 2π f_m) they would be at '
            f'{rpm["sun_planet"] / TWO_PI:.0f} and {rpm["ring_planet"] / TWO_PI:.0f} rpm.'
        )
    ms = results['physical'].get('masses_kg') or {}
    rot = ms.get('rotational')
    inertia = (
        f' With them the rotational equivalent masses I/r_b² are {rot[0]:.0f}–{rot[1]:.0f} kg '
        'against '
        f'gear masses of 0.12–0.14 kg.'
        if rot
        else ''
    )
    return [
        '',
        "## The paper's inconsistencies",
        '',
        '1. **Units slip of the speed axis.** Eq. 20 writes cos(b f_m t) with f_m in Hz and no '
        '2π; the jump '
        'speeds of Fig. 5 come out only if ω_m = f_m numerically (the "paper" convention).' + slip,
        "2. **Inertias ~10⁴ × the geometry's.** Table 1 gives 0.2217 and 0.2209 kg·m² for an 18- "
        'and a '
        '27-tooth gear of module 2 and 0.122 / 0.143 kg; a solid disc of that mass and pitch '
        'radius has '
        f'{0.122 * 0.018**2 / 2:.2e} and {0.143 * 0.027**2 / 2:.2e} kg·m² (m r²/2), about '
        f'{0.2217 / (0.122 * 0.018**2 / 2):,.0f} and {0.2209 / (0.143 * 0.027**2 / 2):,.0f} times '
        'less. The '
        'values behave like kg·cm², yet the jump speeds only line up if they are read as printed '
        '(`dong2021_consistent` is the geometry-consistent variant).' + inertia,
        '3. **Eq. 12.** ω_n divides k by (1/m_es + 1/m_ep + 1/m_s + 1/m_p), which is not a mesh '
        'natural '
        'frequency (that is sqrt(k (1/m_e1 + 1/m_e2))), and below it m_es = I_s/r_bs lacks the '
        'square.',
        '4. **Table 3 swaps the labels** of f_s and f_c (and rounds): from Eqs. 9–11 with Z_s = '
        '18, Z_r = '
        '72, f_c = f_s/5 and f_m = 0.24·n Hz exactly.',
        '5. **Period-3 against quarter-order lines.** Fig. 3 calls the 2000 rpm response period-3 '
        '(lines '
        'at 1/3 and 2/3 f_m), Table 5 lists lines at 0.25, 0.5 and 0.75 f_m at that speed (a '
        'period-4 '
        'response); both cannot hold.',
        '6. **Order of the Table 2 stiffnesses.** k_sm = 1.16e9 > k_rm = 1.03e9 N/m; ISO 6336-1 '
        'puts the '
        'internal mesh stiffer than the external one (c_γα ≈ 17 and 25 N/(mm·µm) for these '
        'meshes), and '
        'the values need about 68 and 41 mm of face width, which the paper does not give.',
        '7. **k_3 = 0.05 against 0.02.** Sect. 4.1 gives the external k_3 = 0.05; Figs. 7–9 use '
        '0.02 for '
        'the "same" set (this report follows each section).',
        '8. **f_l absolute or relative.** Eq. 14 writes F_m = F_1 + Σ f_l cos(lΩt), i.e. absolute '
        'harmonic '
        'amplitudes; the text calls f_l coefficients of the expansion of T_1. The same at F_1 = '
        '1; for '
        'Fig. 8 (F_1 = 1.25, 1.5) they differ (`excitation.force_harmonics_absolute`; relative in '
        'the '
        'verdict runs).',
        '9. **The mesh of Fig. 6 is unstated.** The three stiffness-harmonic sets are given once; '
        'this '
        'report applies them to both meshes.',
        '',
    ]


def write_report(out: Path, results: dict, st: Settings, elapsed_s: float, command: str) -> Path:
    """Write ``out/paper_reproduction.md`` and ``out/figures/reproduction_summary.json``.

    The report holds, per claim of the paper, the verdict of each column with its evidence
    and the reasons (:func:`~planetary_monitor.reproduction.explain.reasons`), the tables and
    figures, and how to regenerate them; the summary holds every number behind it (so
    :func:`render_only` can rewrite the report without running the model).

    Parameters
    ----------
    out : Path
        The output folder (its ``figures/`` already holds the figures).
    results : dict
        :func:`~planetary_monitor.reproduction.runs.run_all` results.
    st : Settings
        The settings of the run (grids, periods).
    elapsed_s : float
        Wall time of the run [s].
    command : str
        The command that regenerates the report (quoted in it).

    Returns
    -------
    Path
        The report file.
    """
    rs = reasons(results)
    ph = results['physical']
    sg = st.speeds
    grid = (
        f'--from {sg[0]:g} --to {sg[-1]:g} --step {sg[1] - sg[0]:g} --transient-periods '
        f'{st.sweep_transient} '
        f'--kept-periods {st.sweep_kept}'
    )
    info = ph['model']
    cols = [c for c in COLUMNS if c in results]
    heads = {
        'physical': 'coupled model, physical convention',
        'paper': 'coupled model, paper convention',
        UNCOUPLED: 'uncoupled meshes (paper convention)',
    }
    L: list[str] = []
    L += [
        '# Reproduction of the seed paper, Sect. 4 (Dong et al. 2021)',
        '',
        '<!-- generated by planetary-monitor reproduce (planetary_monitor/reproduction): edit the '
        'code, not this file -->',
        '',
        f'Generated by `{command}` in {elapsed_s / 60:.1f} min'
        + (
            ' (**quick smoke-test mode: coarse grid, short windows — not the reference result**)'
            if st.quick
            else ''
        )
        + '. `planetary-monitor reproduce --out DIR --quick` runs the same pipeline on a coarse '
        'grid in seconds; `--render-only` rewrites this text from '
        '`figures/reproduction_summary.json`.',
        '',
        'The model is run as it is (gear set `dong2021`: Tables 1–2 with the inertias as printed, '
        'the harmonic '
        'sets of Sects. 4.1–4.2); nothing is tuned to match the paper. Every claim of Sect. 4 is '
        'checked in both '
        'excitation conventions (model-notes item 7): **physical**, ω_m = 2π f_m, and **paper**, '
        'ω_m = f_m '
        "numerically, the units slip that puts the paper's single-mesh resonance estimates at its "
        'jump speeds. '
        'In the paper convention the simulated mesh excitation is f_exc = f_m/2π = 0.0382·n Hz; '
        'in the physical '
        'one f_exc = f_m = 0.24·n Hz.',
        '',
    ]
    if UNCOUPLED in results:
        L += [
            'A third column reads the paper as its figures behave: **uncoupled**, each mesh '
            '(sun–planet, '
            f'ring–planet) its own isolated backlash oscillator (`{UNCOUPLED_GEARSET}`, `kind: '
            "mesh_oscillators`, docs/model.md) with the paper's values unchanged and its "
            'convention '
            'ω_m = f_m numerically.',
            '',
        ]
    L += [
        '## What was run',
        '',
        _files_line(results),
        f'- Model: {info["model"]["ndof"]} DOF (ring fixed), ω_n = {info["omega_n_rad_s"]:.0f} '
        'rad/s, '
        f'F_1 = 1 → input torque T_1 = {info["model"]["input_torque_n_m"]:.0f} N·m, mean mesh '
        'force '
        f'{info["model"]["mean_mesh_load_n"]["sun_planet"] / 1e3:.2f} kN per mesh, mesh damping '
        f'{info["model"]["mesh_damping_n_s_per_m"]["sun_planet"]:.3g} / '
        f'{info["model"]["mesh_damping_n_s_per_m"]["ring_planet"]:.3g} N·s/m (sun–planet / '
        'ring–planet, Eq. 23), '
        f'backlash b = {info["backlash_over_bc"]["sun_planet"]:g} b_c (b_c = '
        f'{info["length_scale_m"] * 1e6:g} µm).',
        *_uncoupled_model_lines(results),
        f'- Grid: {st.describe()}.',
        "- Quantity: X = (δ − e)/b_c of planet 1's meshes (the dead-zone argument; drive-flank "
        'contact for '
        'X > b/b_c). Period: smallest k (1..8) with Poincaré points repeating every k excitation '
        'periods to '
        '0.5 % of the response amplitude, else "not periodic". Contact: `none` (X_min > b/b_c), '
        '`single_sided` (−b < X_min·b_c ≤ b), `double_sided`. Jumps: '
        '`planetary_monitor.gearbox.sweep` criterion '
        '(a discontinuity ≥ 5× the local trend with a change of contact class, or the end of an '
        'up/down '
        'bistable range).',
        '- A spectral line at r·f_exc counts as present when it is a local maximum within ±4 % of '
        'r·f_exc, '
        '≥ 10 dB over the local floor and ≥ −40 dB re the 1.0 f_exc line.',
        '- Sect. 4.2 parameter sets: Fig. 6 ξ = 0.035 on both meshes and the three harmonic sets '
        'applied to both '
        'meshes (the paper does not say which mesh; assumption); Figs. 7–9 external harmonics k = '
        '0.1, 0.04, 0.02 '
        'and internal k = 0.05, 0.02, 0.01 (Sect. 4.1; for Figs. 8–9 the paper lists one set, '
        'taken as the '
        'external one); Fig. 7 ξ varied on both meshes (ξ_rp = ξ_sp); Fig. 9 b varied on both '
        'meshes, support '
        'clearances unchanged.',
        '',
        '## Verdicts',
        '',
        '| # | claim of the paper | '
        + ' | '.join(f'{heads[c]} | verdict' for c in cols)
        + ' | why the coupled model differs |',
        '|---|---|' + '---|---|' * len(cols) + '---|',
    ]
    verdicts = {}
    for i, (key, claim, fn) in enumerate(CLAIMS, start=1):
        verdicts[key] = {'claim': claim, 'reason': rs[key]}
        cells = []
        for c in cols:
            v, t = fn(results[c])
            verdicts[key][c] = {'verdict': v, 'model': t}
            cells.append(f'{t} | **{v}**')
        L.append(f'| {i} | {claim} | ' + ' | '.join(cells) + f' | {rs[key]} |')
    L += ['', '**In short.** ' + summary_text(results, verdicts), '']
    L += [
        '',
        '## Why the model and the paper differ',
        '',
        '**Where the resonances fall.** Damped linearised model (all springs engaged, mean mesh '
        'stiffness, the '
        'Eq. 23 and support damping): for each complex eigenvalue pair λ the natural frequency '
        '|λ|/2π, the '
        'damping ratio −Re λ/|λ|, and the input speed at which the simulated mesh excitation '
        'f_exc meets the '
        'natural frequency (harmonics l f_exc meet it at 1/l of that speed):',
        '',
    ]
    L += _modes_table(results)
    L += [
        '',
        _modes_paragraph(results),
        '',
        '**Where contact is lost.** ' + rs['contact'],
        '',
        *_shares_section(results),
        *_uncoupled_section(results),
        *_centrifugal_lines(results),
        '**Context: geometry-consistent inertias** (`dong2021_consistent`, model-notes item 8). '
        'Its lowest modes: '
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
                f'{m.replace("_", "–")}: {jump_text(c["sweep"][m])}, max X_max−X_min '
                f'{c["sweep"][m]["max_peak_to_peak"]:.2f} at '
                f'{c["sweep"][m]["max_peak_to_peak_at_rpm"]:g} rpm'
                for m in MESHES
            )
            + f' ([figure](figures/{c["png"]}))'
        )
    L += [
        '',
        f'**Sensitivity: a lighter load** (`--set {SENSITIVITY}`, T_1 = '
        f'{ph["sensitivity"]["model"]["model"]["input_torque_n_m"]:.0f} N·m; not used in the '
        'verdicts). '
        'How F_1 maps to a torque decides whether contact is lost (model-notes item 7):',
        '',
    ]
    for conv in CONVENTIONS:
        c = results[conv]['sensitivity']
        L.append(
            f'- {conv}: '
            + '; '.join(f'{m.replace("_", "–")}: {jump_text(c["sweep"][m])}' for m in MESHES)
            + f' ([figure](figures/{c["png"]}))'
        )
    L += _gamma_section(results)
    L += _maps_section(results)
    L += _inconsistencies(results)
    L += ['', '## Figures', '']
    L += [
        '### Figs. 3–4: time histories and phase portraits at 2000, 4000, 8000 rpm',
        '',
        'Each row: the last periods of the steady-state window (left) and the phase portrait X vs '
        'dX/dτ with '
        'the Poincaré points (red, once per excitation period). Reproduce one panel with '
        '`planetary-monitor simulate dong2021 --speed-rpm 2000 [--convention paper] --out DIR`.',
        '',
    ]
    for conv in cols:
        r = results[conv]
        L += [
            f'{conv} convention — ' + settled_text(r['periodicity']),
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
    for conv in cols:
        r = results[conv]
        L += [
            f'{conv} convention: '
            + '; '.join(
                f'{m.replace("_", "–")}: {jump_text(r["sweep"][m])}, '
                'resonance peaks at '
                f'{", ".join(f"{p:g}" for p in r["sweep"][m]["resonance_peaks_rpm"]) or "—"} rpm'
                for m in MESHES
            ),
            '',
            _img(r['fig5'], f'Fig. 5, {conv}'),
            '',
        ]
    L += [
        '### Fig. 5, uncoupled reading: the periodic orbits traced by continuation',
        '',
        'Stable branches solid, unstable dashed, bifurcations (saddle-node, period doubling, '
        "grazing) marked, the brute-force up/down sweep overlaid; at the paper's ζ = 0.025 and "
        'at ζ = 0.02 (docs/continuation.md). Regenerate: `planetary-monitor continuation '
        'dong2021_uncoupled --from 3000 --to 11000 --compare-sweep --out DIR` (add `--set '
        'meshes.sun_planet.damping_ratio=0.02 --set meshes.ring_planet.damping_ratio=0.02`).',
        '',
        _img('continuation_dong2021_uncoupled.png', 'continuation, dong2021_uncoupled'),
        '',
        _img('continuation_dong2021_uncoupled_zeta002.png', 'continuation, ζ = 0.02'),
        '',
    ]
    for key, spec in STUDIES.items():
        L += [f'### {spec["title"]}', '']
        L += [
            f'Regenerate: `{_cli_for_study(key, spec, "CONV", st)}` with CONV = physical or '
            'paper.',
            '',
        ]
        L += _study_table(results, key)
        L += ['']
        for conv in cols:
            L += [_img(results[conv]['studies'][key]['png'], f'{key} {conv}'), '']
    L += [
        '### Figs. 15a–17a and Tables 4–6: spectra at 1500, 2000, 2500 rpm',
        '',
        'Lines found near r·f_exc (bold: present by the rule above; otherwise the level at '
        'r·f_exc in dB re the '
        "1.0 f_exc line). The paper's theory values (Tables 4–6) are 89.96/181.75/271.53/360.03 "
        'Hz at 1500 rpm, '
        '121.89/241.60/361.49/481.20 Hz at 2000 rpm and 150/301.45/449.45/600.91 Hz at 2500 rpm.',
        '',
    ]
    L += _spectra_table(results)
    L += ['']
    for conv in cols:
        L += [_img(results[conv]['fig15_17'], f'spectra {conv}'), '']
    L += [
        '### Bifurcation diagrams (Poincaré points vs speed)',
        '',
        f'`planetary-monitor bifurcation dong2021 --from {sg[0]:g} --to {sg[-1]:g} --step '
        f'{sg[1] - sg[0]:g} '
        f'--transient-periods {st.sweep_transient} --kept-periods {st.bif_kept} [--convention '
        'paper] --out DIR`.',
        '',
    ]
    for conv in cols:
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
        'Each writes CSV + JSON + PNG (labelled axes with units) under `--out DIR`, prints one '
        'JSON document '
        'with `--json`, takes `--set dotted.key=value` (repeatable), `--convention '
        'physical|paper`, `--planet I`, '
        '`--transient-periods`, `--kept-periods` and shows a progress bar on stderr when it is a '
        'terminal (or with '
        '`--progress`); errors are one line, exit status 2.',
        '',
        '| command | what | files |',
        '|---|---|---|',
        '| `simulate GEARSET --speed-rpm N [--samples-per-period K] [--show-periods P]` | '
        'steady-state time '
        'history, phase portrait with Poincaré points, amplitude spectrum of both meshes; period, '
        'X_max/X_min and '
        'contact per mesh (every planet), lines at 0.25/0.5/0.75/1.0 f_exc | `simulate.csv` '
        '(time, phase, X and '
        "dX/dτ of every planet's meshes), `simulate.json`, `simulate.png` |",
        '| `sweep GEARSET --from A --to B --step S [--direction up\\|down\\|both]` | X_max/X_min '
        'vs speed with '
        'continuation, jumps, impact regions (`none`, `single_sided`, `double_sided`) | '
        '`sweep.csv`, `sweep.json` '
        '(`points`, `jumps`, `impact_regions`, `settings`), `sweep.png` |',
        '| `study GEARSET --vary KEY=V1,V2,... [--vary ...] [--label TEXT ...]` | the sweep for '
        'each value, '
        'overlaid; `*` in KEY expands over a section (`meshes.*.damping_ratio`), repeated '
        '`--vary` change in '
        'lockstep | `study.csv`, `study.json` (per case: metrics, points, jumps), `study.png` |',
        '| `bifurcation GEARSET [--from --to --step]` | Poincaré points (once per excitation '
        'period) vs speed | '
        '`bifurcation.csv`, `bifurcation.json` (period and distinct Poincaré points per speed), '
        '`bifurcation.png` |',
        '',
    ]
    L += [
        '## Regenerating',
        '',
        f'`{command}` rewrites this file, the figures under `figures/` and '
        '`figures/reproduction_summary.json` '
        '(all numbers behind the tables). The analyses are '
        '`planetary_monitor/gearbox/analyses.py`; the subcommands '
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
    """Rewrite ``out/paper_reproduction.md`` from ``out/figures/reproduction_summary.json``.

    The summary of an earlier run gives the numbers, settings, elapsed time and command; the
    model is not run.

    Parameters
    ----------
    out : Path
        The output folder of the earlier run.

    Returns
    -------
    Path
        The report file.

    Raises
    ------
    UserError
        When the summary is missing or is not a reproduction summary.
    """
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
