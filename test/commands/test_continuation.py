"""``planetary-monitor continuation``: every gear-set kind, the JSON of issue 13, the files
of --out, and one-line errors."""

from __future__ import annotations

import csv
import json

import pytest

from planetary_monitor.cli import main


def _run_json(capsys, *argv):
    assert main(['continuation', *argv, '--json']) == 0
    return json.loads(capsys.readouterr().out)


def _check_schema(doc, meshes):
    assert set(doc) == {'branches', 'bifurcations', 'settings'}
    assert doc['branches']
    for b in doc['branches']:
        assert isinstance(b['period'], int) and b['points']
        for p in b['points']:
            assert set(p) == {'speed', 'stable', 'floquet_max_abs', 'meshes'}
            assert isinstance(p['stable'], bool) and p['floquet_max_abs'] >= 0
            assert set(p['meshes']) == set(meshes)
            for m in p['meshes'].values():
                assert set(m) == {'max', 'min', 'impact'} and m['max'] >= m['min']
    for f in doc['bifurcations']:
        assert set(f) == {'type', 'speed', 'mesh'}
        assert f['type'] in ('saddle_node', 'period_doubling', 'neimark_sacker', 'grazing')


def test_oscillator_kind_finds_the_folds_in_omega(capsys):
    doc = _run_json(capsys, 'backlash_oscillator', '--from', '0.4', '--to', '1.1')
    _check_schema(doc, ['mesh'])
    folds = sorted(f['speed'] for f in doc['bifurcations'] if f['type'] == 'saddle_node')
    assert len(folds) == 2 and 0.44 < folds[0] < 0.46 and 0.74 < folds[1] < 0.76
    assert all(f['mesh'] == 'mesh' for f in doc['bifurcations'])
    assert doc['settings']['speed_unit'] == 'Omega' and doc['settings']['speed_tol'] == 1e-4
    pts = doc['branches'][0]['points']
    assert pts[0]['speed'] == pytest.approx(0.4) and pts[-1]['speed'] == pytest.approx(1.1)
    assert any(not p['stable'] for p in pts)  # the middle branch between the folds


def test_mesh_oscillators_kind_grazes_where_the_sweep_loses_contact(capsys):
    doc = _run_json(capsys, 'dong2021_uncoupled', '--from', '8500', '--to', '9800')
    _check_schema(doc, ['sun_planet', 'ring_planet'])
    graz = [f for f in doc['bifurcations'] if f['type'] == 'grazing']
    assert {f['mesh'] for f in graz} == {'sun_planet'}
    assert len(graz) == 2 and all(8800 < f['speed'] < 9500 for f in graz)
    assert doc['settings']['speed_unit'] == 'rpm' and doc['settings']['speed_tol'] == 0.1


def test_coupled_kind_with_files(tmp_path, capsys):
    out = tmp_path / 'co'
    assert (
        main(
            [
                'continuation',
                'dong2021',
                '--from',
                '5000',
                '--to',
                '5400',
                '--out',
                str(out),
                '--compare-sweep',
                '--sweep-step',
                '200',
            ]
        )  # fmt: skip
        == 0
    )
    text = capsys.readouterr().out
    assert 'branch 0: period 1' in text and 'wrote' in text
    doc = json.loads((out / 'continuation.json').read_text())
    assert set(doc) >= {'branches', 'bifurcations', 'settings', 'files'}
    assert doc['settings']['kind'] == 'planetary'
    rows = list(csv.reader((out / 'continuation.csv').open()))
    assert rows[0][:5] == ['branch', 'period', 'speed', 'stable', 'floquet_max_abs']
    assert len(rows) - 1 == sum(len(b['points']) for b in doc['branches'])
    assert (out / 'continuation.png').stat().st_size > 10_000
    assert len(list(csv.reader((out / 'sweep.csv').open()))) == 1 + 2 * 3


@pytest.mark.parametrize(
    'argv, message',
    [
        (['backlash_oscillator', '--from', '1.0', '--to', '0.5'], 'must be above --from'),
        (['no_such_gearset', '--from', '1', '--to', '2'], 'no_such_gearset'),
        (['backlash_oscillator', '--from', '-1', '--to', '2'], 'positive'),
        (['dong2021', '--from', '3000', '--to', '4000', '--planet', '9'], '--planet 9'),
    ],
)
def test_bad_input_is_one_line(capsys, argv, message):
    try:
        code = main(['continuation', *argv])
    except SystemExit as exc:  # argparse errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) >= 1 and message in err[-1]
    assert 'Traceback' not in ''.join(err)


def test_no_event_location_traces_bearings_touching_every_period(capsys):
    """Centrifugal preload: the planets touch their radial bearing edge every period; the
    sweep's fixed-step map (--no-event-location) traces it in few, regular steps."""
    doc = _run_json(
        capsys, 'dong2021', '--set', 'excitation.centrifugal_preload=true',
        '--from', '3000', '--to', '3400', '--no-event-location',
    )  # fmt: skip
    _check_schema(doc, ['sun_planet', 'ring_planet'])
    assert doc['settings']['events'] is False
    (branch,) = doc['branches']
    assert branch['end'].startswith('reached the range end') and len(branch['points']) < 100
