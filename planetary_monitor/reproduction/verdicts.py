"""The claims of the seed paper's Sect. 4 and their verdicts, from the numbers of the runs
(:mod:`planetary_monitor.reproduction.runs`) by fixed rules: each ``verdict_*`` function
takes one convention's results and returns (verdict, what the model gives)."""

from __future__ import annotations

import math

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.gearbox.analyses import MESHES
from planetary_monitor.reproduction.settings import (
    ANCHOR_PROBE_FACTOR,
    JUMP_CLAIMS,
    JUMP_TOL,
    PERIOD_SPEEDS,
)

__all__ = [
    'CLAIMS',
    'REPRODUCED',
    'PARTLY',
    'NOT',
    'explain_speed',
    'contact_story',
    # what explain.py and report.py read of the results, by the same rules as the verdicts
    'anchor_text',
    'backlash_shift',
    'contact_loss_regions',
    'contact_loss_width',
    'is_anchor_mode',
    'is_linear',
    'jump_text',
    'largest_peak_to_peak',
    'low_modes',
    'nonlinear_count',
    'other_jumps',
    'present_peaks',
    'range_text',
    'settled_period',
    'settled_text',
]

REPRODUCED, PARTLY, NOT = 'reproduced', 'partly', 'not reproduced'

#: numpydoc entries of the functions that read the results (see
#: :func:`~planetary_monitor.docstrings.fill_doc`).
_DOC = {
    'results': """\
r : dict
    One convention's results (:func:`planetary_monitor.reproduction.runs.run_convention`).""",
    'case': """\
case : dict
    One case of a study (its ``metrics`` per mesh).""",
    'metrics_by_mesh': """\
metrics_by_mesh : dict
    A sweep's metrics per mesh (``impact_regions``, ``speed_step_rpm``).""",
}


@fill_doc(_DOC)
def is_anchor_mode(r: dict) -> bool:
    """Whether the lowest mode is the rigid train turning on its carrier anchor.

    Its frequency scales as ``sqrt(k_anchor)``: with the anchor stiffness scaled by
    ``ANCHOR_PROBE_FACTOR`` the frequency ratio is ``sqrt(ANCHOR_PROBE_FACTOR)`` within 15 %.
    A model without an anchor (the mesh oscillators) has no such mode.

    Parameters
    ----------
    {results}

    Returns
    -------
    bool
    """
    if not r.get('anchor'):
        return False
    return abs(r['anchor']['ratio'] - math.sqrt(ANCHOR_PROBE_FACTOR)) <= 0.15 * math.sqrt(
        ANCHOR_PROBE_FACTOR
    )


@fill_doc(_DOC)
def anchor_text(r: dict) -> str:
    """What the lowest mode is, from the anchor probe, or ``''`` when it is not the anchor
    mode (:func:`is_anchor_mode`).

    Parameters
    ----------
    {results}

    Returns
    -------
    str
    """
    if not is_anchor_mode(r):
        return ''
    a, f0 = r['anchor'], r['modes'][0]
    return (
        f"the {f0['frequency_hz']:.1f} Hz mode is the whole drive train turning on the carrier's "
        'torsional '
        f"anchor (the gear-set file's output-shaft assumption, {a['stiffness_n_per_m']:.3g} N/m "
        'and '
        f'{a["damping_n_s_per_m"]:.3g} N·s/m, not in the paper: ×{a["ratio"]:.2f} with a '
        f'{ANCHOR_PROBE_FACTOR:g}× stiffer anchor; damping ratio {f0["damping_ratio"]:.2%})'
    )


@fill_doc(_DOC)
def low_modes(r: dict, fmax: float = 1000.0) -> list[dict]:
    """The modes of ``r`` below ``fmax``.

    Parameters
    ----------
    {results}
    fmax : float, optional
        Upper frequency [Hz].

    Returns
    -------
    list of dict
        Its ``modes`` entries with ``frequency_hz < fmax``.
    """
    return [m for m in r['modes'] if m['frequency_hz'] < fmax]


def explain_speed(r: dict, speed_rpm: float, tol: float = 0.08) -> str:
    """Which resonance explains a speed: ``l x f_exc ~ f_mode``.

    With ``f_exc = excitation_hz_per_rpm x speed_rpm``, the harmonic ``l = 1..3`` and mode
    below 1 kHz with the smallest ``|l f_exc - f_mode| / f_mode <= tol``.

    Parameters
    ----------
    r : dict
        One column's results (:func:`~planetary_monitor.reproduction.runs.run_convention`).
    speed_rpm : float
        The input speed [rpm].
    tol : float, optional
        Relative tolerance on the frequency match [-].

    Returns
    -------
    str
        ``'l×f_exc ≈ <f> Hz mode'``, or '' when no harmonic meets a mode.
    """
    f = r['model']['excitation_hz_per_rpm'] * speed_rpm
    best = None
    for m in low_modes(r):
        for ell in (1, 2, 3):
            e = abs(ell * f - m['frequency_hz']) / m['frequency_hz']
            if e <= tol and (best is None or e < best[0]):
                best = (e, ell, m['frequency_hz'])
    return '' if best is None else f'{best[1]}×f_exc ≈ {best[2]:.0f} Hz mode'


def range_text(a: float, e: float) -> str:
    """``'a'`` when ``a == e``, else ``'a–e'`` (numbers as ``:g``).

    Parameters
    ----------
    a, e : float
        Start and end of the range.

    Returns
    -------
    str
    """
    return f'{a:g}' if a == e else f'{a:g}–{e:g}'


def _contact_near(r: dict, speed: float, rel: float = 0.1) -> bool:
    return any(
        x['start_rpm'] * (1 - rel) <= speed <= x['end_rpm'] * (1 + rel)
        for m in MESHES
        for x in r['sweep'][m]['impact_regions']
    )


@fill_doc(_DOC)
def contact_loss_regions(metrics_by_mesh: dict, meshes=MESHES) -> list[tuple[float, float, str]]:
    """Merged contact-loss ranges over ``meshes`` and both branches.

    Parameters
    ----------
    {metrics_by_mesh}
    meshes : sequence of str, optional
        The meshes merged.

    Returns
    -------
    list of tuple
        ``(start_rpm, end_rpm, worst kind)``, ascending; ``'double_sided'`` wins over
        ``'single_sided'``.
    """
    iv = sorted(
        (x['start_rpm'], x['end_rpm'], x['impact'])
        for m in meshes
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


def contact_story(r: dict, metrics_by_mesh: dict | None = None, meshes=MESHES) -> str:
    """Where and why contact is lost in one convention's sweep (or no contact loss).

    Parameters
    ----------
    r : dict
        One column's results (:func:`~planetary_monitor.reproduction.runs.run_convention`).
    metrics_by_mesh : dict, optional
        Sweep metrics per mesh (default ``r['sweep']``): impact regions [rpm], smallest
        X_min and backlash ``b / b_c`` (nondimensional).
    meshes : sequence of str, optional
        Both meshes, or the one mesh a claim is about (then its own smallest X_min).

    Returns
    -------
    str
        One sentence: the merged contact-loss ranges [rpm], their kind and the resonance
        that explains each (:func:`explain_speed`), and the smallest X_min elsewhere.
    """
    mm = metrics_by_mesh or r['sweep']
    conv = r['convention']
    b = mm[meshes[0]]['backlash_over_bc']
    regs = contact_loss_regions(mm, meshes)
    which = '' if len(meshes) > 1 else f' of the {meshes[0].replace("_", "–")} mesh'
    if not regs:
        return (
            f'{conv}: no contact loss (smallest X_min{which} '
            f'{min(mm[m]["min_x_min"] for m in meshes):.2f} against the '
            f'contact edge b/b_c = {b:g})'
        )
    parts = []
    for a, e, k in regs:
        why = explain_speed(r, 0.5 * (a + e))
        parts.append(
            range_text(a, e) + f' rpm ({k.replace("_", "-")}' + (f'; {why}' if why else '') + ')'
        )
    rest = min(mm[m]['min_x_min_in_contact'] for m in meshes)
    txt = f'{conv}: contact{which} is lost only at ' + ', '.join(parts)
    f0 = r['modes'][0]
    if any(f'{f0["frequency_hz"]:.0f} Hz mode' in p for p in parts) and anchor_text(r):
        txt += ' — ' + anchor_text(r)
    return txt + f'; everywhere else X_min ≥ {rest:.2f}'


def settled_period(p: dict):
    """The Poincaré period of a periodicity result, after the long-transient re-run where
    there was one.

    Parameters
    ----------
    p : dict
        One entry of a convention's ``periodicity``.

    Returns
    -------
    int
        The period (0: not periodic).
    """
    return p['long_transient']['period'] if 'long_transient' in p else p['period']


def settled_text(items) -> str:
    """``'<speed> rpm: period-k'`` of each periodicity result, with the long-transient
    re-run's period where there was one, comma-separated.

    Parameters
    ----------
    items : iterable of dict
        Entries of a convention's ``periodicity``.

    Returns
    -------
    str
    """

    def name(k):
        return f'period-{k}' if k else 'not periodic'

    out = []
    for p in items:
        s = f'{p["speed_rpm"]:g} rpm: {name(p["period"])}'
        if 'long_transient' in p:
            lt = p['long_transient']
            s += f' ({name(lt["period"])} after {lt["transient_periods"]} transient periods)'
        out.append(s)
    return ', '.join(out)


def _oscillation_counts(p: dict) -> set:
    """The oscillations per excitation period of a Figs. 3-4 response, rounded (both
    meshes); empty for results without the count."""
    return {round(v) for v in p.get('oscillations_per_period', {}).values()}


def verdict_periodicity(r: dict) -> tuple[str, str]:
    """Reproduced when the Poincare periods are the claimed 3, 2, 1; partly when some
    multi-period claim holds, or when every response oscillates exactly k times per
    excitation period (k the claimed period: what a period-k label would describe in a
    time history); else not reproduced."""
    got = {p['speed_rpm']: settled_period(p) for p in r['periodicity']}
    ok = {s: got.get(s) == k for s, k in PERIOD_SPEEDS.items()}
    multi_ok = [s for s, k in PERIOD_SPEEDS.items() if k > 1 and ok[s]]
    counts = {p['speed_rpm']: _oscillation_counts(p) for p in r['periodicity']}
    count_ok = all(counts.get(s) == {k} for s, k in PERIOD_SPEEDS.items())
    v = REPRODUCED if all(ok.values()) else (PARTLY if multi_ok or count_ok else NOT)
    txt = settled_text(r['periodicity'])
    if any(counts.values()):
        txt += '; oscillations per excitation period (sun–planet/ring–planet) ' + ', '.join(
            f'{p["speed_rpm"]:g} rpm: '
            + '/'.join(f'{v:.0f}' for v in p['oscillations_per_period'].values())
            for p in r['periodicity']
            if p.get('oscillations_per_period')
        )
    return v, txt


def verdict_transition(r: dict) -> tuple[str, str]:
    per = r['bifurcation_periods']
    multi = {k: v for k, v in per.items() if k not in ('1', 'none')}
    nonp = per.get('none')
    one = per.get('1')
    txt = 'bifurcation run: ' + '; '.join(
        f'{"not periodic" if k == "none" else "period-" + k}: {v["count"]} speeds '
        f'({v["min_rpm"]:g}–{v["max_rpm"]:g} rpm)'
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


def jump_text(m: dict) -> str:
    """One mesh's jumps, contact-loss ranges, smallest ``X_min`` and contact edge, as text.

    Parameters
    ----------
    m : dict
        A sweep's metrics of one mesh.

    Returns
    -------
    str
    """
    j = (
        ', '.join(
            f'{x["direction"]} {x["speed_rpm"]:g} rpm ({x["from"]}→{x["to"]})' for x in m['jumps']
        )
        or 'no jumps'
    )
    regs = (
        ', '.join(
            f'{x["direction"]} {x["impact"].replace("_", "-")} '
            f'{x["start_rpm"]:g}–{x["end_rpm"]:g} rpm'
            for x in m['impact_regions']
        )
        or 'no contact loss'
    )
    return (
        f'{j}; {regs}; smallest X_min {m["min_x_min"]:.2f} '
        f'(contact edge b/b_c = {m["backlash_over_bc"]:g})'
    )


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
    return v, jump_text(m)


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


@fill_doc(_DOC)
def other_jumps(case) -> int:
    """The jumps of a case, on both meshes and branches, that do not change the mesh
    contact (from another nonlinearity, the support clearances).

    Parameters
    ----------
    {case}

    Returns
    -------
    int
    """
    return sum(
        len(case['metrics'][m]['jumps']) - len(_mesh_jumps(case['metrics'][m])) for m in MESHES
    )


@fill_doc(_DOC)
def contact_loss_width(metrics_by_mesh: dict) -> float:
    """Width [rpm] of the speeds with contact loss on either mesh and either branch: the
    merged ranges of :func:`contact_loss_regions`, each widened by one speed step (a single
    speed counts one step).

    Parameters
    ----------
    {metrics_by_mesh}

    Returns
    -------
    float
    """
    step = metrics_by_mesh['sun_planet'].get('speed_step_rpm', 0.0)
    return float(sum(e - a + step for a, e, _ in contact_loss_regions(metrics_by_mesh)))


@fill_doc(_DOC)
def nonlinear_count(case) -> tuple[int, float]:
    """The mesh nonlinearity of a case: the jumps that change mesh contact (both meshes,
    both branches) and the width of the contact-loss speeds (:func:`contact_loss_width`).

    Parameters
    ----------
    {case}

    Returns
    -------
    tuple of (int, float)
        ``(jumps, width_rpm)``.
    """
    jumps = sum(len(_mesh_jumps(case['metrics'][m])) for m in MESHES)
    return jumps, contact_loss_width(case['metrics'])


@fill_doc(_DOC)
def largest_peak_to_peak(case) -> float:
    """The larger of the two meshes' largest peak-to-peak deflection of a case.

    Parameters
    ----------
    {case}

    Returns
    -------
    float
        ``max_peak_to_peak`` [b_c], the larger over the meshes.
    """
    return max(case['metrics'][m]['max_peak_to_peak'] for m in MESHES)


def _cases_text(study, extra=None) -> str:
    parts = []
    for c in study['cases']:
        j, w = nonlinear_count(c)
        o = other_jumps(c)
        s = (
            f'{c["label"]}: {j} impact jump{"" if j == 1 else "s"}'
            + (f' (+{o} without contact loss)' if o else '')
            + f', contact loss over {w:g} rpm, max X_max−X_min {largest_peak_to_peak(c):.2f}'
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
    score = [j + w / 1e3 for j, w in (nonlinear_count(c) for c in study['cases'])]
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
    pp = [largest_peak_to_peak(c) for c in study['cases']]
    xm = [max(c['metrics'][m]['max_x_max'] for m in MESHES) for c in study['cases']]
    counts = [nonlinear_count(c) for c in study['cases']]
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


@fill_doc(_DOC)
def is_linear(case) -> bool:
    """Whether a case behaves as a linear system: no jump, never a contact loss and no
    up/down difference (hysteresis gap under 0.01) on either mesh.

    Parameters
    ----------
    {case}

    Returns
    -------
    bool
    """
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
    shift = backlash_shift(study)
    if shift is not None:
        txt += (
            '; the b = 10 and 5 µm curves equal the b = 0 curve shifted by b/b_c to within '
            f'{shift:.1e}'
        )
    if is_linear(zero):
        v = REPRODUCED
    elif not any(nonlinear_count(zero)):
        v = PARTLY  # no mesh contact loss, but the support clearances leave jumps/hysteresis
    else:
        v = NOT
    return v, txt


def backlash_shift(study: dict) -> float | None:
    """Largest difference between ``X - b/b_c`` of the ``b > 0`` cases and ``X`` of the
    ``b = 0`` case (max ``X_max``, min ``X_min``, peak-to-peak), when no case loses contact.

    Parameters
    ----------
    study : dict
        One study of a convention's results (its ``cases``). (the last one ``b = 0``)

    Returns
    -------
    float or None
        The difference [b_c]; None when a case loses contact or jumps.
    """
    cs = study['cases']
    if any(nonlinear_count(c)[0] or nonlinear_count(c)[1] for c in cs):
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
    counts = [nonlinear_count(c) for c in cs]
    pp = [largest_peak_to_peak(c) for c in cs]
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


def present_peaks(s: dict, m: str) -> list[dict]:
    """The spectral peaks of one mesh that the response has.

    Parameters
    ----------
    s : dict
        One entry of a convention's ``spectra``.
    m : str
        The mesh.

    Returns
    -------
    list of dict
        Its ``peaks[m]`` entries with ``present``.
    """
    return [p for p in s['peaks'][m] if p['present']]


def verdict_spectra(r: dict) -> tuple[str, str]:
    parts, full, frac_any = [], True, False
    for s in r['spectra']:
        pres = {m: [p['fraction'] for p in present_peaks(s, m)] for m in MESHES}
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
        'Figs. 3–4: period-3, period-2 and period-1 responses at 2000, 4000 and 8000 rpm (both '
        'meshes)',
        verdict_periodicity,
    ),
    (
        'transition',
        'Sect. 4.1, conclusion 1: with rising speed the response goes from multi-period to '
        'single-period',
        verdict_transition,
    ),
    (
        'jump_ext',
        'Fig. 5a: external (sun–planet) mesh jumps at 9100 rpm from no impact to single-sided '
        'impact, '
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
        'Fig. 7: more mesh damping → jumps shrink and disappear; at ξ = 0.1 no impact, linear '
        'behaviour',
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
        'Fig. 9: larger backlash → stronger nonlinearity (jumps, impact range), main resonance '
        'peak '
        'suppressed compared with zero backlash',
        lambda r: verdict_backlash_trend(r['studies']['fig9']),
    ),
    (
        'spectra',
        'Figs. 15a–17a, Tables 4–6: spectral peaks at 0.25, 0.5, 0.75 and 1.0 f_m at 1500, 2000 '
        'and 2500 rpm',
        verdict_spectra,
    ),
]
