"""Analyses (computing), their figures (plots) and files (export), through the subcommands
simulate, sweep, study and bifurcation. Small speed ranges and short windows: fast."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from planetary_monitor.cli import main
from planetary_monitor.gearbox import analyses, export, plots
from planetary_monitor.gearbox.analyses import (
    AnalysisError,
    parse_vary,
    speed_grid,
    split_values,
    study_cases,
)
from planetary_monitor.gearbox.gearset import load_gearset
from planetary_monitor.gearbox.steady_state import IMPACT_KINDS

PNG = b'\x89PNG\r\n\x1a\n'
SHORT = ['--transient-periods', '20', '--kept-periods', '10']


def _files_ok(out: Path, stem: str) -> dict:
    for ext in ('csv', 'json', 'png'):
        p = out / f'{stem}.{ext}'
        assert p.is_file() and p.stat().st_size > 0, p
    assert (out / f'{stem}.png').read_bytes()[:8] == PNG
    doc = json.loads((out / f'{stem}.json').read_text())
    assert set(doc['files']) == {'csv', 'json', 'png'}
    return doc


def _run_json(capsys, argv) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def _check_sweep_schema(doc, n_speeds, directions):
    assert {'points', 'jumps'} <= set(doc)
    assert len(doc['points']) == n_speeds * len(directions)
    assert {p['direction'] for p in doc['points']} == set(directions)
    for p in doc['points']:
        assert set(p) == {'speed_rpm', 'direction', 'period', 'meshes'}
        assert p['period'] is None or (isinstance(p['period'], int) and p['period'] >= 1)
        assert set(p['meshes']) == {'sun_planet', 'ring_planet'}
        for m in p['meshes'].values():
            assert set(m) == {'max', 'min', 'impact'}
            assert m['impact'] in IMPACT_KINDS
            assert m['max'] >= m['min']
    for j in doc['jumps']:
        assert set(j) == {'mesh', 'direction', 'speed_rpm'}
        assert j['mesh'] in ('sun_planet', 'ring_planet') and j['direction'] in directions


# --------------------------------------------------------------------------- helpers
def test_speed_grid_includes_the_end_and_rejects_bad_ranges():
    assert speed_grid(1000, 2000, 500).tolist() == [1000, 1500, 2000]
    assert speed_grid(1000, 1900, 500).tolist() == [1000, 1500]
    for bad in ((0, 10, 1), (10, 5, 1), (10, 20, 0), (1, 1e9, 1)):
        with pytest.raises(AnalysisError):
            speed_grid(*bad)


def test_split_values_keeps_brackets_and_quotes():
    assert split_values('0.1,0.2') == ['0.1', '0.2']
    assert split_values('[],[{amplitude: 0.1}, {amplitude: 0.2}],"a,b"') == [
        '[]',
        '[{amplitude: 0.1}, {amplitude: 0.2}]',
        '"a,b"',
    ]
    with pytest.raises(AnalysisError):
        split_values('[0.1, 0.2')


def test_parse_vary_wildcard_and_lockstep():
    gs = load_gearset('dong2021')
    v = parse_vary(['meshes.*.damping_ratio=0.025,0.1', 'excitation.mean_force=1,1.5'], gs)
    assert v[0].keys == ('meshes.sun_planet.damping_ratio', 'meshes.ring_planet.damping_ratio')
    cases = study_cases(gs, v)
    assert len(cases) == 2
    assert cases[1].gearset.meshes.ring_planet.damping_ratio == 0.1
    assert cases[1].gearset.meshes.sun_planet.damping_ratio == 0.1
    assert cases[1].gearset.excitation.mean_force == 1.5
    h = parse_vary(['meshes.*.stiffness_harmonics=[],[{amplitude: 0.2}]'], gs)
    c = study_cases(gs, h)
    assert c[0].gearset.meshes.sun_planet.stiffness_harmonics == ()
    assert c[1].gearset.meshes.ring_planet.stiffness_harmonics[0].amplitude == 0.2
    with pytest.raises(AnalysisError, match='lockstep'):
        parse_vary(['meshes.*.damping_ratio=0.025,0.1', 'excitation.mean_force=1,1.25,1.5'], gs)


# --------------------------------------------------------------------------- simulate
def test_simulate_writes_files_and_summary(tmp_path, capsys):
    out = tmp_path / 'sim'
    doc = _run_json(
        capsys,
        [
            'simulate',
            'dong2021',
            '--speed-rpm',
            '2000',
            '--transient-periods',
            '150',
            '--kept-periods',
            '16',
            '--samples-per-period',
            '32',
            '--json',
            '--out',
            str(out),
        ],
    )
    assert _files_ok(out, 'simulate')['period'] == doc['period']
    assert doc['mesh_hz'] == pytest.approx(480.0) and doc['excitation_hz'] == pytest.approx(480.0)
    assert doc['period'] == 1
    for m in ('sun_planet', 'ring_planet'):
        s = doc['meshes'][m]
        assert s['max'] > s['min'] and s['impact'] in IMPACT_KINDS and len(s['per_planet']) == 3
        peaks = doc['spectral_peaks'][m]
        assert [p['fraction'] for p in peaks] == [0.25, 0.5, 0.75, 1.0]
        assert peaks[-1]['present'] and peaks[-1]['frequency_hz'] == pytest.approx(480.0, rel=1e-3)
        assert not any(p['present'] for p in peaks[:3])  # period-1: no fractional lines
    with (out / 'simulate.csv').open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:4] == ['time_s', 'phase_cycles', 'sun_planet1_X', 'sun_planet1_dX_dtau']
    assert len(rows[0]) == 2 + 2 * 2 * 3
    assert len(rows) == 1 + 16 * 32


def test_simulate_paper_convention_and_set(capsys):
    doc = _run_json(
        capsys,
        [
            'simulate',
            'dong2021',
            '--speed-rpm',
            '3000',
            '--convention',
            'paper',
            '--set',
            'meshes.sun_planet.backlash_m=0',
            '--planet',
            '2',
            *SHORT,
            '--samples-per-period',
            '16',
            '--json',
        ],
    )
    assert doc['convention'] == 'paper' and doc['planet'] == 2
    assert doc['excitation_hz'] == pytest.approx(720.0 / (2 * np.pi))
    assert doc['overrides'] == ['meshes.sun_planet.backlash_m=0']
    assert doc['meshes']['sun_planet']['backlash_over_bc'] == 0.0
    assert doc['meshes']['ring_planet']['backlash_over_bc'] == pytest.approx(1.0)


# --------------------------------------------------------------------------- sweep
def test_sweep_json_schema_and_files(tmp_path, capsys):
    out = tmp_path / 'sw'
    doc = _run_json(
        capsys,
        [
            'sweep',
            'dong2021',
            '--from',
            '2000',
            '--to',
            '3000',
            '--step',
            '500',
            *SHORT,
            '--json',
            '--out',
            str(out),
        ],
    )
    _check_sweep_schema(doc, 3, ('up', 'down'))
    assert _files_ok(out, 'sweep')['points'] == doc['points']
    with (out / 'sweep.csv').open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == export.SWEEP_HEADER and len(rows) == 1 + 6
    doc = _run_json(
        capsys,
        [
            'sweep',
            'dong2021',
            '--from',
            '2000',
            '--to',
            '2500',
            '--step',
            '500',
            '--direction',
            'down',
            *SHORT,
            '--json',
        ],
    )
    _check_sweep_schema(doc, 2, ('down',))


def test_sweep_detects_jumps_and_impact_with_a_light_load(tmp_path, capsys):
    """F_1 = 0.1 with a stiff, lightly damped carrier anchor (test_sweep.STIFF_ANCHOR):
    contact is lost near the 234 Hz mode (~1000 rpm, physical): jumps and single-sided
    impact regions are reported (and drawn)."""
    out = tmp_path / 'sw'
    doc = _run_json(
        capsys,
        [
            'sweep',
            'dong2021',
            '--set',
            'excitation.mean_force=0.1',
            '--set',
            'supports.carrier.torsional_stiffness_n_per_m=1e8',
            '--set',
            'supports.carrier.torsional_damping_n_s_per_m=1e3',
            '--from',
            '900',
            '--to',
            '1100',
            '--step',
            '50',
            '--transient-periods',
            '60',
            '--kept-periods',
            '20',
            '--json',
            '--out',
            str(out),
        ],
    )
    _check_sweep_schema(doc, 5, ('up', 'down'))
    assert doc['jumps'], doc['jumps']
    assert any(r['impact'] == 'single_sided' for r in doc['impact_regions'])
    assert any(p['meshes']['sun_planet']['impact'] == 'single_sided' for p in doc['points'])
    _files_ok(out, 'sweep')


def test_sweep_text_output(capsys):
    assert (
        main(
            [
                'sweep',
                'dong2021',
                '--from',
                '2000',
                '--to',
                '2000',
                '--step',
                '1',
                '--direction',
                'up',
                *SHORT,
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert 'jumps: none' in out and '2000.0 up' in out


# --------------------------------------------------------------------------- study
def test_study_overlays_one_curve_set_per_value(tmp_path, capsys):
    out = tmp_path / 'st'
    doc = _run_json(
        capsys,
        [
            'study',
            'dong2021',
            '--vary',
            'meshes.*.damping_ratio=0.025,0.04,0.1',
            '--from',
            '2000',
            '--to',
            '3000',
            '--step',
            '1000',
            '--direction',
            'up',
            *SHORT,
            '--json',
            '--out',
            str(out),
        ],
    )
    assert len(doc['cases']) == 3
    assert doc['vary'][0]['keys'] == [
        'meshes.sun_planet.damping_ratio',
        'meshes.ring_planet.damping_ratio',
    ]
    assert [c['label'] for c in doc['cases']] == [
        'damping_ratio = 0.025',
        'damping_ratio = 0.04',
        'damping_ratio = 0.1',
    ]
    for c in doc['cases']:
        assert len(c['points']) == 2 and set(c['metrics']) == {'sun_planet', 'ring_planet'}
    # more damping, smaller response at the same speeds
    amp = [c['metrics']['sun_planet']['max_peak_to_peak'] for c in doc['cases']]
    assert amp[0] > amp[2]
    _files_ok(out, 'study')
    with (out / 'study.csv').open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == export.STUDY_HEADER and len(rows) == 1 + 3 * 2


def test_plot_study_legend_has_one_entry_per_case():
    gs = load_gearset('dong2021')
    v = parse_vary(['excitation.mean_force=1,1.5'], gs)
    cases = study_cases(gs, v, ['F1 = 1', 'F1 = 1.5'])
    study = analyses.run_study(gs, cases, v, [2000.0, 3000.0], 'both', 10, 6)
    fig = plots.plot_study(study)
    for ax in fig.axes[:2]:
        if not ax.get_xlabel():
            continue
        _, labels = ax.get_legend_handles_labels()
        assert labels == ['F1 = 1', 'F1 = 1.5']
        assert len(ax.get_lines()) == 2 * 2 * 2  # cases x branches x (X_max, X_min)
        assert 'rpm' in ax.get_xlabel() and ax.get_ylabel()


@pytest.mark.parametrize(
    'vary, message',
    [
        ('meshes.*.damping_ratio', 'expected KEY=V1,V2'),
        ('=0.1,0.2', 'expected KEY=V1,V2'),
        ('meshes.*.damping_ratio=0.1,,0.2', 'empty value'),
        ('meshes.*.damping_ratio=[0.1,0.2', 'unbalanced'),
        ('meshes.*.dampin_ratio=0.1,0.2', 'unknown key'),
        ('nosuch.key=1,2', 'unknown key'),
        ('meshes.*.damping_ratio=abc,0.1', 'expected a number'),
    ],
)
def test_study_bad_vary_is_a_one_line_error(vary, message, capsys):
    assert (
        main(
            ['study', 'dong2021', '--vary', vary, '--from', '1000', '--to', '1000', '--step', '1']
        )
        == 2
    )
    err = capsys.readouterr().err.strip()
    assert (
        err.count('\n') == 0
        and err.startswith('planetary-monitor study: error:')
        and message in err
    )


def test_errors_exit_2(capsys):
    for argv in (
        ['sweep', 'dong2021', '--from', '3000', '--to', '1000'],
        ['sweep', 'dong2021', '--planet', '4'],
        [
            'simulate',
            'dong2021',
            '--speed-rpm',
            '1000',
            '--set',
            'meshes.sun_planet.backlash_m=-1',
        ],
        ['bifurcation', 'spectraquest_gfd'],
        ['study', 'dong2021', '--vary', 'excitation.mean_force=1,2', '--label', 'only one'],
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert err.count('\n') == 0 and ': error: ' in err


# --------------------------------------------------------------------------- bifurcation
def test_bifurcation_writes_poincare_points(tmp_path, capsys):
    out = tmp_path / 'bf'
    doc = _run_json(
        capsys,
        [
            'bifurcation',
            'dong2021',
            '--from',
            '2000',
            '--to',
            '3000',
            '--step',
            '500',
            '--transient-periods',
            '20',
            '--kept-periods',
            '8',
            '--json',
            '--out',
            str(out),
        ],
    )
    assert len(doc['points']) == 3 and {p['direction'] for p in doc['points']} == {'up'}
    for p in doc['points']:
        for m in p['meshes'].values():
            assert m['distinct_poincare_points'] >= 1 and m['impact'] in IMPACT_KINDS
    _files_ok(out, 'bifurcation')
    with (out / 'bifurcation.csv').open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == export.BIFURCATION_HEADER
    assert len(rows) == 1 + 3 * 2 * 9  # speeds x meshes x (kept + 1)


def test_oscillations_per_period_counts_maxima_not_poincare_periods():
    from planetary_monitor.gearbox.analyses import oscillations_per_period

    spp, n = 64, 10
    t = np.arange(n * spp) / spp  # in excitation periods
    assert oscillations_per_period(np.cos(2 * np.pi * 3 * t), spp) == pytest.approx(3.0)
    # a period-1 signal with a 2nd harmonic too weak to make its own maxima: 1 per period
    x = np.cos(2 * np.pi * t) + 0.05 * np.cos(2 * np.pi * 2 * t)
    assert oscillations_per_period(x, spp) == pytest.approx(1.0)
    # ... and one strong enough: 2 per period
    x = np.cos(2 * np.pi * t) + 0.8 * np.cos(2 * np.pi * 2 * t)
    assert oscillations_per_period(x, spp) == pytest.approx(2.0)
    assert oscillations_per_period(np.ones(5 * spp), spp) == 0.0


def test_regime_map_of_the_backlash_oscillator():
    """More damping keeps the oscillator in contact over its resonance window; a heavier mean
    load too (X_min rises with F_m)."""
    from planetary_monitor.gearbox.analyses import regime_map

    gs = load_gearset('backlash_oscillator')
    rm = regime_map(
        gs,
        'oscillator.mean_force',
        [0.1, 0.3],
        'oscillator.damping_ratio',
        [0.02, 0.3],
        [0.8, 0.9, 1.0],
        transient_periods=60,
        kept_periods=10,
    )
    z = rm.x_min['mesh']
    assert z.shape == (2, 2) and rm.backlash_over_bc == {'mesh': 1.0}
    assert z[0, 0] < z[0, 1] and z[0, 0] < z[1, 0]
    assert rm.contact_lost['mesh'][0, 0] and not rm.contact_lost['mesh'][1, 1]
    doc = rm.to_dict()
    assert doc['values_a'] == [0.1, 0.3] and len(doc['x_min']['mesh']) == 2
    fig = plots.plot_regime_maps([rm])
    assert len(fig.axes) >= 1
