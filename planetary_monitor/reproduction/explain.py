"""Why the model and the paper differ, claim by claim, in words derived from the numbers of
the runs (never a sentence written for another outcome: test/reproduction checks each text
against synthetic results). :func:`reasons` gives the verdict table's last column,
:func:`summary_text` the "In short" paragraph."""

from __future__ import annotations

from planetary_monitor.gearbox.analyses import MESHES
from planetary_monitor.reproduction.settings import (
    CONVENTIONS,
    JUMP_CLAIMS,
    JUMP_TOL,
    SENSITIVITY,
    UNCOUPLED,
    UNCOUPLED_GEARSET,
)
from planetary_monitor.reproduction.verdicts import (
    NOT,
    PARTLY,
    REPRODUCED,
    anchor_text,
    backlash_shift,
    contact_loss_regions,
    contact_story,
    explain_speed,
    is_anchor_mode,
    is_linear,
    largest_peak_to_peak,
    low_modes,
    nonlinear_count,
    other_jumps,
    present_peaks,
    range_text,
    settled_period,
)

__all__ = ['reasons', 'summary_text']


def _quasi_text(r: dict) -> str:
    """What the non-periodic (or transiently multi-period) responses among Figs. 3-4's
    speeds are (one convention)."""
    notes = []
    for p in r['periodicity']:
        lt = p.get('long_transient')
        if p['period'] and p['period'] > 1 and lt and lt['period'] != p['period']:
            notes.append(
                f'At {p["speed_rpm"]:g} rpm ({r["convention"]}) the first window looks '
                f'period-{p["period"]}, '
                f'but after {lt["transient_periods"]} transient periods it is '
                + (f'period-{lt["period"]}' if lt['period'] else 'not periodic')
                + ': a slow transient sampled once per excitation period mimics a multi-period '
                'response.'
            )
    odd = [p for p in r['periodicity'] if settled_period(p) != 1]
    if not odd:
        return ' '.join(notes)
    out = []
    for q in odd:
        k = settled_period(q)
        lt = q.get('long_transient', {})
        src = lt if lt else q
        lines = [
            line
            for line in src['dominant_hz']['sun_planet']
            if abs(line['order'] - round(line['order'])) > 0.02
        ]
        txt = f'At {q["speed_rpm"]:g} rpm ({r["convention"]}) the response is ' + (
            f'period-{k}' if k else 'not periodic'
        )
        if lt:
            txt += (
                f' after {lt["transient_periods"]} transient periods (a sustained response, '
                'not a slow transient)'
            )
        if lines:
            txt += '; its strongest lines off the harmonics of f_exc: ' + ', '.join(
                f'{line["frequency_hz"]:.1f} Hz ({line["order"]:.3f} f_exc)' for line in lines[:2]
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
                    f' (their radial load is statically zero: with α_s = α_r = {a_s:g}° the '
                    'radial components of '
                    f'the sun and ring mesh forces cancel; docs/model.md)'
                    if a_s == a_r
                    else ''
                )
        out.append(txt + '.')
    return ' '.join(notes + out)


def summary_text(results: dict, verdicts: dict) -> str:
    """The report's opening paragraph: how many claims each model reproduces, and why not.

    Parameters
    ----------
    results : dict
        :func:`~planetary_monitor.reproduction.runs.run_all` results, per column
        (``'physical'``, ``'paper'``, ``'uncoupled'``).
    verdicts : dict
        Per claim: ``claim``, ``reason`` and per column ``{'verdict': ..., 'model': ...}``
        (the model's numbers).

    Returns
    -------
    str
        One paragraph (Markdown).
    """
    count = {
        c: {
            v: sum(1 for x in verdicts.values() if x[c]['verdict'] == v)
            for v in (REPRODUCED, PARTLY, NOT)
        }
        for c in CONVENTIONS
    }
    parts = [
        f'Of the {len(verdicts)} claims, the coupled model reproduces '
        + ' and '.join(f'{count[c][REPRODUCED]} ({c} convention)' for c in CONVENTIONS)
        + ', partly '
        + ' and '.join(f'{count[c][PARTLY]}' for c in CONVENTIONS)
        + ', and does not reproduce '
        + ' and '.join(f'{count[c][NOT]}' for c in CONVENTIONS)
        + '.'
    ]
    if all(UNCOUPLED in x for x in verdicts.values()):
        n = {
            v: sum(1 for x in verdicts.values() if x[UNCOUPLED]['verdict'] == v)
            for v in (REPRODUCED, PARTLY, NOT)
        }
        parts.append(
            f'Read as isolated mesh oscillators ({UNCOUPLED_GEARSET}) the paper is reproduced in '
            f'{n[REPRODUCED]}, partly in {n[PARTLY]} and not in {n[NOT]} of them.'
        )
    where = []
    for c in CONVENTIONS:
        regs = contact_loss_regions(results[c]['sweep'])
        if regs:
            why = {explain_speed(results[c], 0.5 * (a + e)) for a, e, _ in regs} - {''}
            where.append(
                f'at {", ".join(range_text(a, e) for a, e, _ in regs)} rpm in the {c} convention'
                + (f' ({"; ".join(sorted(why))})' if why else '')
            )
    if where:
        f0 = results['physical']['modes'][0]
        txt = "With the paper's parameters the meshes lose contact only " + ' and '.join(where)
        if any(f'{f0["frequency_hz"]:.0f} Hz mode' in w for w in where) and anchor_text(
            results['physical']
        ):
            txt += '; ' + anchor_text(results['physical'])
        txt += (
            '. Every jump and impact of the model, and the nonlinear part of every trend of Figs. '
            '6–9 it shows, '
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
        txt = (
            "With the paper's parameters the meshes never lose contact in either convention, "
            'so there are no impacts'
        )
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
    bif = {c: results[c]['bifurcation_periods'] for c in CONVENTIONS}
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
                    f'({range_text(bif[c][k]["min_rpm"], bif[c][k]["max_rpm"])} rpm)'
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
                f'{c} '
                f'{range_text(bif[c]["none"]["min_rpm"], bif[c]["none"]["max_rpm"])} rpm'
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
    counts = [nonlinear_count(c) for c in cs]
    conv = r['convention']
    others = [other_jumps(c) for c in cs]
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
            + ' / '.join(f'{largest_peak_to_peak(c):.2f}' for c in cs)
            + ')'
            + other_txt
        )
    regs = sorted({rg for c in cs for rg in contact_loss_regions(c['metrics'])})
    where = ', '.join(range_text(a, e) for a, e, _ in regs)
    why = {explain_speed(r, 0.5 * (a + e)) for a, e, _ in regs} - {''}
    txt = (
        f'{conv}: impact jumps '
        + ' / '.join(str(j) for j, _ in counts)
        + ', contact loss over '
        + ' / '.join(f'{w:g}' for _, w in counts)
        + ' rpm, peak X_max−X_min '
        + ' / '.join(f'{largest_peak_to_peak(c):.2f}' for c in cs)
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
            f'({range_text(v["min_rpm"], v["max_rpm"])} rpm)'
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
                        f'({range_text(v["min_rpm"], v["max_rpm"])} rpm)'
                        for k, v in rest.items()
                    )
                    + ')'
                )
            if n1 >= 0.8 * n:
                txt += (
                    ', so the multi-period and non-periodic responses come from the planet '
                    'bearings rattling in '
                    'their clearance'
                )
        regs = contact_loss_regions(r['sweep'])
        txt += (
            '; the Fig. 5 sweep loses mesh contact at '
            + ', '.join(range_text(a, e) for a, e, _ in regs)
            + ' rpm'
            if regs
            else '; the meshes never lose contact, so the mesh backlash the paper credits plays '
            'no part'
        )
        out.append(txt)
    return '. '.join(x[0].upper() + x[1:] for x in out) + '.'


def _fig7_anchor_text(results: dict) -> str:
    """Where Fig. 7's contact loss is at the anchor mode: how little the mesh damping ratio
    damps it."""
    out = []
    for c in CONVENTIONS:
        r = results[c]
        cs = r['studies']['fig7']['cases']
        f0 = r['modes'][0]['frequency_hz']
        regs = sorted({rg for x in cs for rg in contact_loss_regions(x['metrics'])})
        at_f0 = any(f'{f0:.0f} Hz mode' in explain_speed(r, 0.5 * (a + e)) for a, e, _ in regs)
        if at_f0 and is_anchor_mode(r) and all(x.get('lowest_mode') for x in cs):
            z = [x['lowest_mode']['damping_ratio'] for x in cs]
            out.append(
                f'{c}: the contact loss is at the {f0:.1f} Hz anchor mode, whose damping ratio '
                'only goes '
                f'{z[0]:.2%} → {z[-1]:.2%} over the cases: the anchor, not the mesh, damps it'
            )
    return (' ' + '. '.join(x[0].upper() + x[1:] for x in out) + '.') if out else ''


def _periods_text(results: dict, lossy: list[str], quasi: str) -> str:
    """Figs. 3-4: per convention, period-1 everywhere (and why that is expected) or what the
    other responses are (``quasi``)."""
    out = []
    for c in CONVENTIONS:
        if all(settled_period(p) == 1 for p in results[c]['periodicity']):
            t = f'{c}: period-1 at all {len(results[c]["periodicity"])} speeds'
            if c not in lossy:
                t += (
                    ' and no contact loss in the sweep: without contact loss, a clearance rattle '
                    'or a parametric '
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
        if is_linear(zero):
            zparts.append(
                f'{c}: no jump, no up/down hysteresis where the response is periodic (largest '
                'difference '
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
                + ': with the mesh backlash gone, the support clearances are the only '
                'nonlinearity left, '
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
                for rg in contact_loss_regions(x['metrics'])
            }
        )
        for c in CONVENTIONS
    }
    for c in CONVENTIONS:
        if lost[c]:
            z += (
                f'With backlash ({c}) contact is lost at '
                f'{", ".join(range_text(a, e) for a, e, _ in lost[c])} rpm '
                f'(row 10). '
            )
    return z


def reasons(results: dict) -> dict:
    """Why the model differs from the paper, per claim, from the numbers of both runs.

    Parameters
    ----------
    results : dict
        :func:`~planetary_monitor.reproduction.runs.run_all` results.

    Returns
    -------
    dict
        Claim key -> the explanation (Markdown text).
    """
    ph, pa = results['physical'], results['paper']
    info = ph['model']['model']
    load = info['mean_mesh_load_n']['sun_planet']
    T1 = info['input_torque_n_m']
    b = ph['sweep']['sun_planet']['backlash_over_bc']
    low_txt = ', '.join(f'{m["frequency_hz"]:.1f} Hz' for m in low_modes(ph))

    def speeds(conv):
        return ', '.join(f'{m["speed_rpm_f_exc"]:.0f}' for m in low_modes(results[conv]))

    past = min(ph['sweep'][m]['mean_level'] for m in MESHES) - b
    lossy = [c for c in CONVENTIONS if contact_loss_regions(results[c]['sweep'])]
    half = {
        c: 0.5 * max(results[c]['sweep'][m]['max_peak_to_peak'] for m in MESHES)
        for c in CONVENTIONS
    }
    load_txt = (
        f'F_1 = 1 maps through Eq. 13 to T_1 = {T1:.0f} N·m, a mean mesh force of '
        f'{load / 1e3:.1f} kN, '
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

    def contact_for(meshes):
        stories = {c: contact_story(results[c], meshes=meshes) for c in CONVENTIONS}
        return (
            '. '.join(stories[c][0].upper() + stories[c][1:] for c in CONVENTIONS)
            + '. '
            + load_txt
        )

    near = {
        c: [
            f'{mult}×f_exc meets the {m["frequency_hz"]:.0f} Hz mode (damping ratio '
            f'{m["damping_ratio"]:.2f}) at '
            f'{m["speed_rpm_f_exc"] / mult:.0f} rpm'
            for m in low_modes(results[c], 5000.0)
            for mult in (1, 2, 3)
            if any(
                abs(m['speed_rpm_f_exc'] / mult - x) <= JUMP_TOL * x for x in JUMP_CLAIMS.values()
            )
        ]
        for c in CONVENTIONS
    }
    res_txt = (
        f"The coupled model's lowest modes ({low_txt}) are met by f_exc at {speeds('physical')} "
        'rpm '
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
            'no harmonic l·f_exc (l ≤ 3) meets one of them within ±5 % of 9100 or 7100 rpm, where '
            'only the '
            'single-mesh estimates of model-notes item 7 put resonances.'
        )
    sens = []
    for c in CONVENTIONS:
        sens.append(contact_story(results[c], results[c]['sensitivity']['sweep']))
    sens_txt = f' Sensitivity run outside the verdicts, {SENSITIVITY}: ' + '; '.join(sens) + '.'
    quasi = ' '.join(t for t in (_quasi_text(ph), _quasi_text(pa)) if t)

    def nonlinear_anywhere(key):
        return {
            c: any(any(nonlinear_count(x)) for x in results[c]['studies'][key]['cases'])
            for c in CONVENTIONS
        }

    # Fig. 8: how much the amplitude grows with F_1
    f8 = {
        c: [largest_peak_to_peak(x) for x in results[c]['studies']['fig8']['cases']]
        for c in CONVENTIONS
    }
    f8_txt = ', '.join(f'×{v[-1] / v[0]:.2f} ({c})' for c, v in f8.items())
    nl8 = nonlinear_anywhere('fig8')
    # Fig. 9
    shifts = {c: backlash_shift(results[c]['studies']['fig9']) for c in CONVENTIONS}
    z = _zero_backlash_text(results)
    sh = [c for c in CONVENTIONS if shifts[c] is not None]
    if sh:
        z += (
            f'In the {" and ".join(sh)} convention{"s" if len(sh) > 1 else ""} contact is never '
            'lost, so the '
            'b = 10 and 5 µm curves are the b = 0 curve shifted by b/b_c (f(x) = x − b for x > '
            'b): the '
            f'backlash has no other effect.'
        )
    # spectra: are the fractional lines sub-harmonics or a fixed-frequency oscillation?
    spec_notes = []
    for c in CONVENTIONS:
        r = results[c]
        f0 = r['modes'][0]['frequency_hz']
        for sp in r['spectra']:
            for m in MESHES:
                for p in present_peaks(sp, m):
                    if p['fraction'] >= 1:
                        continue
                    note = (
                        f'{c}, {sp["speed_rpm"]:g} rpm, {m.replace("_", "–")}: '
                        f'{p["frequency_hz"]:.2f} Hz '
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
                            (mult, m0['frequency_hz'])
                            for m0 in low_modes(r)
                            for mult in (1, 2, 3)
                            if abs(p['frequency_hz'] * mult - m0['frequency_hz'])
                            <= 0.03 * m0['frequency_hz']
                        ]
                        if near:
                            mult, fm = near[0]
                            note += (
                                f' (×{mult} = {fm:.1f} Hz mode)'
                                if mult > 1
                                else f' (near the {fm:.1f} Hz mode)'
                            )
                    spec_notes.append(note)
        # non-harmonic lines that stay put while f_exc changes are a free oscillation, not
        # sub-harmonics
        fixed = []
        for sp in r['spectra']:
            nh = [
                line['frequency_hz']
                for line in sp['dominant_hz']['sun_planet']
                if abs(line['order'] - round(line['order'])) > 0.02
            ]
            if nh:
                fixed.append((sp['speed_rpm'], min(nh), sp['excitation_hz']))
        if len(fixed) >= 2:
            fs = [f for _, f, _ in fixed]
            fe = [e for _, _, e in fixed]
            if (max(fs) - min(fs)) <= 0.1 * min(fs) and (max(fe) - min(fe)) >= 0.2 * min(fe):
                spec_notes.append(
                    f'{c}: the lowest non-harmonic line stays at {min(fs):.1f}–{max(fs):.1f} Hz '
                    'at '
                    f'{", ".join(f"{n:g}" for n, _, _ in fixed)} rpm while f_exc changes by '
                    f'{(max(fe) / min(fe) - 1):.0%}: a free oscillation near the {f0:.1f} Hz '
                    'mode, '
                    f'not a sub-harmonic of the mesh excitation'
                )
    spec = (
        'A period-1 steady state has lines only at whole multiples of f_exc; lines at '
        '0.25/0.5/0.75 f_m need a '
        'period-4 (or quasi-periodic) response. The paper is inconsistent here: it reports a '
        'period-3 response '
        'at 2000 rpm (Fig. 3), whose extra lines would be at 1/3 and 2/3 f_m, yet its Table 5 '
        'lists quarter '
        'multiples at that speed.'
    )
    if spec_notes:
        spec += ' Lines found: ' + '; '.join(spec_notes) + '.'
    return {
        'periods': _periods_text(results, lossy, quasi),
        'transition': _transition_text(results),
        'jump_ext': contact_for(('sun_planet',)) + ' ' + res_txt + sens_txt,
        'jump_int': contact_for(('ring_planet',)) + ' ' + res_txt + sens_txt,
        'superharmonic': (
            'Secondary peaks lie where a harmonic l = 2, 3 of f_exc meets a mode; the stiffness, '
            'error '
            'and force harmonics put l = 2, 3 into the excitation, so such peaks are harmonic '
            "resonances even of the linear model. Counted as the paper's super-harmonic response "
            'only '
            'where contact is lost at the secondary peak.'
        ),
        'fig6': ' '.join(_study_story(results[c], 'fig6') + '.' for c in CONVENTIONS),
        'fig7': (
            ' '.join(_study_story(results[c], 'fig7') + '.' for c in CONVENTIONS)
            + _fig7_anchor_text(results)
        ),
        'fig8': (
            f'X_max−X_min grows {f8_txt} for F_1 = 1 → 1.5: the force harmonics are fractions of '
            'F_1 and the '
            'stiffness fluctuation acts on the load-induced deflection (the transmission-error '
            'excitation does '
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
        'contact': contact_for(MESHES),
    }
