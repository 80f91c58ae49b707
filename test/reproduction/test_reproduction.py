"""The reproduction (planetary_monitor.reproduction): its explanations follow the numbers they
explain (each text function is fed a synthetic result and must say what that result shows,
never a sentence written for another outcome), and ``planetary-monitor reproduce --quick``
writes the report, which ``--render-only`` rewrites identically from its summary."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from planetary_monitor.cli import main
from planetary_monitor.reproduction import explain, verdicts
from planetary_monitor.reproduction.settings import CONVENTIONS
from planetary_monitor.reproduction.verdicts import CLAIMS

REPO = Path(__file__).resolve().parents[2]
PNG = b'\x89PNG\r\n\x1a\n'


def metrics(n_jumps=0, jump_speeds=(), regions=(), kinds=('none',), gap=0.0, pp=0.3, x_min=1.8):
    return {
        'n_jumps': n_jumps,
        'jump_speeds_rpm': list(jump_speeds),
        'jumps': [],
        'impact_regions': [
            {'direction': 'up', 'impact': k, 'start_rpm': a, 'end_rpm': e} for a, e, k in regions
        ],
        'speed_step_rpm': 100.0,
        'impact_kinds': list(kinds),
        'hysteresis_gap': gap,
        'max_peak_to_peak': pp,
        'min_x_min': x_min,
        'min_x_min_in_contact': x_min,
        'backlash_over_bc': 1.0,
        'mean_level': 2.1,
    }


def case(label, **kw):
    return {
        'label': label,
        'metrics': {m: metrics(**kw) for m in ('sun_planet', 'ring_planet')},
        'lowest_mode': {'frequency_hz': 2.4, 'damping_ratio': 0.3},
    }


def convention(name, *, fig9=None, bif=None, bif_free=None, sweep=None, anchor_ratio=2.0, f0=2.4):
    r = {
        'convention': name,
        'model': {
            'excitation_hz_per_rpm': 0.24 if name == 'physical' else 0.24 / 6.283185307179586
        },
        'modes': [
            {'frequency_hz': f0, 'damping_ratio': 0.3, 'multiplicity': 1},
            {'frequency_hz': 227.4, 'damping_ratio': 0.033, 'multiplicity': 1},
        ],
        'anchor': {
            'stiffness_n_per_m': 1e6,
            'damping_n_s_per_m': 4e4,
            'lowest_mode_hz': f0,
            'lowest_mode_hz_stiffer_anchor': anchor_ratio * f0,
            'ratio': anchor_ratio,
        },
        'studies': {
            'fig9': {'cases': fig9 or [case('b = 10 µm'), case('b = 5 µm'), case('b = 0')]}
        },
        'bifurcation_periods': bif or {'1': {'count': 240, 'min_rpm': 50.0, 'max_rpm': 12000.0}},
        'sweep': sweep or {m: metrics() for m in ('sun_planet', 'ring_planet')},
    }
    for m in r['modes']:
        m['speed_rpm_f_exc'] = m['frequency_hz'] / r['model']['excitation_hz_per_rpm']
    if bif_free:
        r['bifurcation_without_planet_clearance'] = {
            'override': 'supports.planet.clearance_m=0',
            'periods': bif_free,
        }
    return r


def test_zero_backlash_linear_says_so():
    res = {c: convention(c) for c in CONVENTIONS}
    txt = explain._zero_backlash_text(res)
    assert (
        txt.count('no jump') == 2
        and 'only nonlinearity' not in txt
        and 'contact is lost' not in txt
    )


def test_zero_backlash_with_remaining_jumps_names_them():
    """The case the old canned text got wrong: jumps at b = 0 must be reported, with their
    speeds, and put down to the support clearances (the only nonlinearity left)."""
    fig9 = [
        case(
            'b = 10 µm',
            regions=[(900.0, 1000.0, 'single_sided')],
            kinds=('none', 'single_sided'),
            n_jumps=2,
        ),
        case('b = 5 µm'),
        case('b = 0', n_jumps=3, jump_speeds=(2550.0, 2600.0), gap=0.04),
    ]
    res = {'physical': convention('physical', fig9=fig9), 'paper': convention('paper')}
    txt = explain._zero_backlash_text(res)
    phys, paper = txt.split('; paper:')
    assert '6 jumps at 2550, 2600 rpm' in phys and 'no jump' not in phys
    assert 'support clearances are the only nonlinearity left' in phys
    assert 'no jump' in paper
    assert 'With backlash (physical) contact is lost at 900–1000 rpm' in txt


def test_transition_names_the_planet_bearings_only_when_the_rerun_shows_it():
    odd = {
        '1': {'count': 200, 'min_rpm': 1000.0, 'max_rpm': 12000.0},
        '4': {'count': 30, 'min_rpm': 100.0, 'max_rpm': 1900.0},
        'none': {'count': 10, 'min_rpm': 50.0, 'max_rpm': 950.0},
    }
    cleared = {'1': {'count': 40, 'min_rpm': 50.0, 'max_rpm': 1900.0}}
    still = {
        '1': {'count': 10, 'min_rpm': 50.0, 'max_rpm': 950.0},
        '4': {'count': 30, 'min_rpm': 100.0, 'max_rpm': 1900.0},
    }
    res = {
        'physical': convention('physical', bif=odd, bif_free=cleared),
        'paper': convention('paper', bif=odd, bif_free=still),
    }
    txt = explain._transition_text(res)
    phys, paper = txt.split('Paper:')
    assert 'period-4 at 30 speeds (100–1900 rpm)' in phys and 'not periodic at 10 speeds' in phys
    assert '40 of 40 are period-1' in phys and 'planet bearings rattling' in phys
    assert '10 of 40 are period-1' in paper and 'planet bearings rattling' not in paper
    assert txt.count('never lose contact') == 2


def test_transition_all_period_one():
    res = {c: convention(c) for c in CONVENTIONS}
    assert explain._transition_text(res).count('period-1 at every speed') == 2


def test_contact_story_and_anchor_mode():
    """No contact loss is reported as such; a contact loss at the lowest mode is put down to
    the anchor only when the probe shows that mode scales with the anchor (x2 for 4x)."""
    r = convention('physical')
    assert verdicts.contact_story(r).startswith('physical: no contact loss (smallest X_min 1.80')
    lossy = {
        m: metrics(regions=[(100.0, 100.0, 'double_sided')], kinds=('none', 'double_sided'))
        for m in ('sun_planet', 'ring_planet')
    }
    for ratio, named in ((2.0, True), (1.02, False)):
        r = convention('physical', sweep=lossy, f0=24.0, anchor_ratio=ratio)
        txt = verdicts.contact_story(r)
        assert 'contact is lost only at 100 rpm (double-sided; 1×f_exc ≈ 24 Hz mode)' in txt
        assert ("carrier's torsional anchor" in txt) is named


def test_quick_run_writes_the_table_and_renders_again(tmp_path):
    assert main(['reproduce', '--out', str(tmp_path), '--quick', '--quiet']) == 0
    text = (tmp_path / 'paper_reproduction.md').read_text()
    assert 'quick smoke-test mode' in text
    table = text.split('## Verdicts', 1)[1].split('**In short.**', 1)[0]
    rows = [
        line
        for line in table.splitlines()
        if line.startswith('| ') and line.split('|')[1].strip().isdigit()
    ]
    assert len(rows) == len(CLAIMS)
    for row in rows:
        verdicts = [c.strip() for c in row.split('|') if c.strip().startswith('**')]
        assert len(verdicts) == 3  # coupled physical, coupled paper, uncoupled
        assert all(v.strip('*') in ('reproduced', 'partly', 'not reproduced') for v in verdicts)
    figs = tmp_path / 'figures'
    for name in (
        'fig3_external_physical.png',
        'fig5_sweep_paper.png',
        'fig9_physical.png',
        'spectra_paper.png',
        'bifurcation_physical.png',
    ):
        assert (figs / name).read_bytes()[:8] == PNG
        assert f'figures/{name}' in text
    summary = json.loads((figs / 'reproduction_summary.json').read_text())
    assert set(summary['verdicts']) == {k for k, _, _ in CLAIMS}
    # --render-only rewrites the same report from the saved summary, without running the model
    (tmp_path / 'paper_reproduction.md').unlink()
    assert main(['reproduce', '--out', str(tmp_path), '--render-only']) == 0
    assert (tmp_path / 'paper_reproduction.md').read_text() == text
    assert main(['reproduce', '--out', str(tmp_path / 'nothing'), '--render-only']) == 2
    # the script is a thin entry point to the same command
    proc = subprocess.run(
        [
            sys.executable,
            str(REPO / 'scripts' / 'reproduce_paper.py'),
            '--out',
            str(tmp_path),
            '--render-only',
            '--quiet',
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / 'paper_reproduction.md').read_text() == text


def test_render_only_gives_the_committed_report(tmp_path):
    """docs/paper_reproduction.md is what --render-only makes of its committed summary."""
    figs = tmp_path / 'figures'
    figs.mkdir()
    summary = REPO / 'docs' / 'figures' / 'reproduction_summary.json'
    (figs / summary.name).write_bytes(summary.read_bytes())
    assert main(['reproduce', '--out', str(tmp_path), '--render-only', '--quiet']) == 0
    want = (REPO / 'docs' / 'paper_reproduction.md').read_text()
    assert (tmp_path / 'paper_reproduction.md').read_text() == want
