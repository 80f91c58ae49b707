"""analyze-fleet: bag discovery, verdicts equal analyze-bag's, tables, failures, Dask retries."""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import cloudpickle
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from fleet.fleet_archive import ARCHIVE, HARDWARE_ID, REPO, analyze_bag_json, verdicts
from planetary_monitor.fleet import distributed as fleet_distributed
from planetary_monitor.fleet.discovery import DiscoveryError, bag_labels, find_bags
from planetary_monitor.fleet.task import FleetSettings, analyze_one


# ----------------------------------------------------------------------------- discovery
def test_find_bags_walks_folders_and_keeps_bag_dirs_whole(archive, speed_only_bag):
    bags = find_bags([archive, speed_only_bag, archive / 'rig1'])
    names = [b.name for b in bags]
    assert names == [n for n, _, _ in ARCHIVE] + ['2025-03-04_truncated', 'speed_only']
    # a storage file inside a bag dir is not a bag of its own; a loose one is
    loose = archive.parent / 'loose'
    loose.mkdir(exist_ok=True)
    mcap = next((archive / 'rig1' / '2025-03' / ARCHIVE[0][0]).glob('*.mcap'))
    (loose / 'x.mcap').write_bytes(mcap.read_bytes())
    assert find_bags([loose]) == [loose / 'x.mcap']


def test_find_bags_errors_name_the_path(tmp_path):
    with pytest.raises(DiscoveryError, match='nope: no such file'):
        find_bags([tmp_path / 'nope'])
    with pytest.raises(DiscoveryError, match='no bag found in'):
        find_bags([tmp_path])


def test_bag_labels_are_unique_and_safe(tmp_path):
    bags = [tmp_path / 'rig1' / 'a b', tmp_path / 'rig2' / 'a b', tmp_path / 'rig1' / 'c']
    labels = bag_labels(bags)
    assert labels == ['rig1__a_b', 'rig2__a_b', 'c']


# ----------------------------------------------------------------------------- the run
def test_fleet_verdicts_equal_analyze_bag(fleet_run, archive, capsys):
    out, status, doc = fleet_run
    by_bag = {b['bag']: b for b in doc['bags']}
    assert len(by_bag) == len(ARCHIVE)
    for name, _, _ in ARCHIVE:
        bag = archive / 'rig1' / name[:7] / name
        expected_worst, expected_checks = verdicts(analyze_bag_json(bag, capsys))
        got = by_bag[str(bag)]
        assert got['worst_level'] == expected_worst, name
        assert got['checks'] == expected_checks, name
        assert got['gearbox'] == 'dong2021'
    # the hardware_id the bags carry in their description is the statuses'
    rows = pq.read_table(out / 'bags.parquet').to_pylist()
    assert {r['hardware_id'] for r in rows if r['error'] is None} == {HARDWARE_ID}
    # the archive holds the healthy days and the faulty one, so the comparison has teeth
    assert {b['worst_level'] for b in doc['bags']} == {'OK', 'ERROR'}


def test_fleet_json_document_and_failures(fleet_run, archive, speed_only_bag):
    out, status, doc = fleet_run
    assert set(doc) == {'bags', 'workers', 'elapsed_s', 'failed'}
    assert doc['workers'] == 1 and doc['elapsed_s'] > 0
    for b in doc['bags']:
        assert set(b) == {'bag', 'gearbox', 'worst_level', 'checks'}
    failed = {f['bag']: f['error'] for f in doc['failed']}
    truncated = str(archive / 'rig1' / '2025-03' / '2025-03-04_truncated')
    assert set(failed) == {truncated, str(speed_only_bag)}
    for bag, error in failed.items():
        assert '\n' not in error and error.startswith(bag), error
    assert 'vibration' in failed[str(speed_only_bag)]
    assert status == 1  # some bags failed; the others were analysed
    assert json.loads((out / 'summary.json').read_text()) == doc


def test_fleet_windows_table(fleet_run, archive, capsys):
    out, _, doc = fleet_run
    table = pq.read_table(out / 'windows.parquet')
    schema = table.schema
    assert schema.field('window_start').type == pa.timestamp('us', tz='UTC')
    assert schema.field('window_end').type == pa.timestamp('us', tz='UTC')
    for col in ('bag', 'gearbox', 'hardware_id', 'speed_rpm', 'check', 'level', 'message'):
        assert col in schema.names
    for col in ('rms', 'sideband_sun', 'sideband_planet', 'sideband_ring', 'mesh_h1'):
        assert schema.field(col).type == pa.float64()
    rows = table.to_pylist()
    bag = str(archive / 'rig1' / '2025-03' / '2025-03-03_sun_fault')
    mine = [r for r in rows if r['bag'] == bag]
    ref = analyze_bag_json(bag, capsys)
    evaluated = [c for c in ref['checks'] if c['evaluated']]
    assert len(mine) == ref['windows'] * len(evaluated)
    # per check, the levels window by window are analyze-bag's
    for c in evaluated:
        short = c['name'].split(': ', 1)[1]
        levels = [r['level'] for r in mine if r['check'] == short]
        assert levels == c['levels'], short
    # the archive date: 3 March 2025 (window stamps from the message stamps)
    first = min(r['window_start'] for r in mine)
    assert first.strftime('%Y-%m-%d') == '2025-03-03'
    sb = [r for r in mine if r['check'] == 'sideband fault' and r['level'] == 'ERROR']
    assert sb and dict(sb[-1]['values'])['likely_member'] == 'sun'
    assert all(abs(r['speed_rpm'] - 1500) < 5 for r in mine)


def test_fleet_bags_table_and_figures(fleet_run):
    out, _, doc = fleet_run
    rows = pq.read_table(out / 'bags.parquet').to_pylist()
    assert len(rows) == len(ARCHIVE) + 2
    ok = [r for r in rows if r['error'] is None]
    bad = [r for r in rows if r['error'] is not None]
    assert len(ok) == len(ARCHIVE) and len(bad) == 2
    worst = {b['bag']: b['worst_level'] for b in doc['bags']}
    for r in ok:
        assert r['worst_level'] == worst[r['bag']]
        assert r['sideband fault'] in ('OK', 'ERROR')
        assert r['input prediction'] is not None  # the bundled bags carry the prediction
        folder = out / r['figures']
        for name in ('levels.png', 'spectrum.png', 'report.md', 'diagnostics.json'):
            assert (folder / name).stat().st_size > 0, (r['bag'], name)
        assert r['start'].year == 2025 and r['windows'] > 0


def test_no_bag_is_a_usage_error(tmp_path, capsys):
    from planetary_monitor import cli

    assert cli.main(['analyze-fleet', str(tmp_path), '--out', str(tmp_path / 'o')]) == 2
    assert 'no bag found' in capsys.readouterr().err


def test_core_does_not_import_dask():
    # the command line (which imports every command) needs neither Dask nor pyarrow; the
    # fleet's task and report need pyarrow but not Dask
    for modules, banned in (
        ('planetary_monitor.cli', ('dask', 'distributed', 'pyarrow')),
        ('planetary_monitor.fleet.task, planetary_monitor.fleet.html_report', ('dask',)),
    ):
        code = (
            f'import sys, planetary_monitor.cli, {modules}; '
            'planetary_monitor.cli.build_parser(); '
            f'bad = [m for m in sys.modules if m.split(".")[0] in {banned!r}]; '
            'print(bad[:3]); sys.exit(1 if bad else 0)'
        )
        proc = subprocess.run([sys.executable, '-c', code], timeout=60, capture_output=True)
        assert proc.returncode == 0, (modules, proc.stdout, proc.stderr[-500:])


# ----------------------------------------------------------------------------- worker death
def _dies(bag: str, settings: FleetSettings, marker_dir: str, times: int):
    """Kill the worker process the first ``times`` attempts at this bag, then analyse it."""
    marker = Path(marker_dir) / (Path(bag).name + '.attempts')
    attempts = int(marker.read_text()) if marker.exists() else 0
    marker.write_text(str(attempts + 1))
    if attempts < times:
        os._exit(17)
    return analyze_one(bag, settings)


def test_worker_death_is_retried_by_dask(tmp_path, archive):
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    day1 = archive / 'rig1' / '2025-03' / ARCHIVE[0][0]
    day3 = archive / 'rig1' / '2025-03' / ARCHIVE[2][0]
    once = functools.partial(_dies, marker_dir=str(tmp_path), times=1)

    def task(bag, settings):
        # day 1 kills its worker once and then succeeds; day 3 kills every worker
        return once(bag, settings) if bag == str(day1) else _dies(bag, settings, str(tmp_path), 99)

    run = fleet_distributed.run_fleet(
        [day1, day3],
        FleetSettings(figures=False),
        tmp_path / 'out',
        workers=1,
        task=task,
        allowed_failures=1,
    )
    doc = run.document
    assert [b['bag'] for b in doc['bags']] == [str(day1)]
    assert doc['bags'][0]['worst_level'] == 'OK'
    # one death, then a success; Dask may run it again when the worker holding its result
    # is killed by day 3 before the client fetched it (lost results are recomputed)
    assert int((tmp_path / f'{day1.name}.attempts').read_text()) >= 2
    assert [f['bag'] for f in doc['failed']] == [str(day3)]
    assert 'KilledWorker' in doc['failed'][0]['error']
    # it killed at most allowed_failures + 1 workers (a death while another task ran on
    # the same worker counts against both)
    assert 1 <= int((tmp_path / f'{day3.name}.attempts').read_text()) <= 2


# ----------------------------------------------------------------------------- a real cluster
def _dask_cli() -> str:
    exe = Path(sys.executable).with_name('dask')
    assert exe.exists(), 'the dask command line comes with dask[distributed]'
    return str(exe)


def test_same_verdicts_on_a_dask_scheduler_and_worker(tmp_path, archive, capsys):
    """A `dask scheduler` and a `dask worker` started as separate processes on loopback,
    as a plant would start them by hand; analyze-fleet --scheduler gives analyze-bag's
    verdicts."""
    sched_file = tmp_path / 'scheduler.json'
    common = ['--no-dashboard', '--host', '127.0.0.1']
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON='False')
    logs = [open(tmp_path / n, 'w') for n in ('scheduler.log', 'worker.log')]
    procs = [
        subprocess.Popen(
            [_dask_cli(), 'scheduler', '--port', '0', '--scheduler-file', str(sched_file)]
            + common,
            stdout=logs[0],
            stderr=subprocess.STDOUT,
            env=env,
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert sched_file.exists(), (tmp_path / 'scheduler.log').read_text()
        time.sleep(0.2)
        address = json.loads(sched_file.read_text())['address']
        assert address.startswith('tcp://127.0.0.1:')
        procs.append(
            subprocess.Popen(
                [_dask_cli(), 'worker', address, '--nthreads', '1', '--nworkers', '1'] + common,
                stdout=logs[1],
                stderr=subprocess.STDOUT,
                env=env,
                cwd=tmp_path,
            )
        )
        # bundled bags as they are: each carries its gear set (the real SpectraQuest
        # recordings theirs), so the verdicts show the task uses the bag's gearbox
        names = ('gfd_healthy', 'gfd_broken_tooth', 'sun_fault_1500rpm')
        bags = [REPO / 'bags' / n for n in names]
        proc = subprocess.run(
            [
                sys.executable,
                '-m',
                'planetary_monitor',
                'analyze-fleet',
                *map(str, bags),
                '--scheduler',
                address,
                '--out',
                str(tmp_path / 'out'),
                '--json',
                '--no-figures',
            ],
            capture_output=True,
            text=True,
            timeout=300,
            cwd=REPO,
        )
        assert proc.returncode == 0, proc.stderr[-3000:]
        doc = json.loads(proc.stdout)
        assert doc['workers'] == 1 and doc['failed'] == []
        by = {Path(b['bag']).name: b for b in doc['bags']}
        assert by['gfd_healthy']['gearbox'] == 'spectraquest_gfd'
        assert by['gfd_healthy']['worst_level'] == 'OK'
        assert by['gfd_broken_tooth']['worst_level'] == 'ERROR'
        for b in doc['bags']:
            worst, checks = verdicts(analyze_bag_json(b['bag'], capsys))
            assert (b['worst_level'], b['checks']) == (worst, checks), b['bag']
        assert pq.read_table(tmp_path / 'out' / 'windows.parquet').num_rows > 0
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for f in logs:
            f.close()
