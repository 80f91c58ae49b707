"""The planetary-monitor CLI: JSON documents, human output, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from planetary_monitor.cli import main


def run_cli(*args):
    return subprocess.run(
        [sys.executable, '-m', 'planetary_monitor', *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_kinematics_json_is_one_document():
    proc = run_cli('kinematics', 'dong2021', '--speed-rpm', '2000', '--json')
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    for key in (
        'sun_hz',
        'carrier_hz',
        'mesh_hz',
        'planet_spin_hz',
        'planet_pass_hz',
        'fault_hz',
        'fractional_mesh_hz',
    ):
        assert key in doc
    assert doc['mesh_hz'] == pytest.approx(480.0)
    assert set(doc['fault_hz']) == {'sun', 'planet', 'ring'}
    assert doc['fractional_mesh_hz'] == pytest.approx([120, 240, 360, 480])


def test_kinematics_set_override(capsys):
    assert (
        main(
            [
                'kinematics',
                'lin_parker_1999',
                '--speed-rpm',
                '600',
                '--set',
                'planets.count=4',
                '--json',
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc['n_planets'] == 4 and doc['planet_pass_hz'] == pytest.approx(4 * doc['carrier_hz'])


def test_kinematics_human_output(capsys):
    assert main(['kinematics', 'dong2021', '--speed-rpm', '1500']) == 0
    out = capsys.readouterr().out
    assert 'mesh f_m' in out and '360.0000 Hz' in out


def test_modes_json():
    proc = run_cli('modes', 'lin_parker_1999', '--json')
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    freqs = [m['frequency_hz'] for m in doc['modes']]
    assert freqs == sorted(freqs)
    assert sum(m['multiplicity'] for m in doc['modes']) == 18
    assert all(set(m) >= {'frequency_hz', 'type', 'multiplicity'} for m in doc['modes'])


@pytest.mark.parametrize(
    'args, message',
    [
        (['kinematics', 'nope', '--speed-rpm', '1'], 'not a bundled gear set'),
        (
            ['kinematics', 'dong2021', '--speed-rpm', '1', '--set', 'planets.count=4'],
            'cannot assemble',
        ),
        (
            ['modes', 'dong2021', '--set', 'members.sun.mass_kg=-2'],
            'members.sun.mass_kg: must be > 0',
        ),
        (['kinematics', 'dong2021', '--speed-rpm', '-5'], 'must be a number >= 0'),
    ],
)
def test_errors_are_one_line_without_traceback(args, message):
    proc = run_cli(*args)
    assert proc.returncode == 2
    assert proc.stdout == ''
    lines = proc.stderr.strip().splitlines()
    assert message in proc.stderr
    assert 'Traceback' not in proc.stderr
    assert len([ln for ln in lines if 'error' in ln]) == 1


@pytest.mark.parametrize('text, value', [('false', False), ('False', False), ('true', True)])
def test_a_bool_pipeline_param_reads_the_words(text, value):
    from planetary_monitor.commands.analyze_bag import pipeline_config

    assert pipeline_config([('severity_calibrated', text)]).severity_calibrated is value


def test_a_bool_pipeline_param_rejects_other_text():
    from planetary_monitor.commands.analyze_bag import pipeline_config
    from planetary_monitor.errors import PlanetaryMonitorError

    with pytest.raises(PlanetaryMonitorError, match='severity_calibrated: expected true or false'):
        pipeline_config([('severity_calibrated', 'no')])


@pytest.mark.parametrize('text', ['8.5', 'inf', 'nan', 'eight'])
def test_an_integer_pipeline_param_rejects_what_is_not_an_integer(text):
    from planetary_monitor.commands.analyze_bag import pipeline_config
    from planetary_monitor.errors import PlanetaryMonitorError

    with pytest.raises(PlanetaryMonitorError, match='max_reorder: expected an integer'):
        pipeline_config([('max_reorder', text)])


def test_an_integer_pipeline_param_reads_an_exponent():
    from planetary_monitor.commands.analyze_bag import pipeline_config

    assert pipeline_config([('max_reorder', '1e2')]).max_reorder == 100


def test_analyze_bag_takes_the_continuity_tolerances_as_pipeline_parameters():
    from planetary_monitor.commands.analyze_bag import pipeline_config
    from planetary_monitor.errors import PlanetaryMonitorError

    config = pipeline_config(
        [('stamp_tolerance_s', '0.003'), ('sample_rate_tolerance', '1e-3'), ('max_reorder', '8')]
    )
    assert (config.stamp_tolerance_s, config.sample_rate_tolerance, config.max_reorder) == (
        0.003,
        1e-3,
        8,
    )
    with pytest.raises(PlanetaryMonitorError, match='stamp_tolerance_s must be >= 0'):
        pipeline_config([('stamp_tolerance_s', '-1')])
