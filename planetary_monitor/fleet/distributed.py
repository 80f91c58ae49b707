"""The fleet run on ``dask.distributed``: one task per bag, outputs written by the client.

:func:`run_fleet` submits :func:`~planetary_monitor.fleet.task.analyze_one` once per bag to
a Dask cluster, either a ``LocalCluster`` of ``workers`` single-threaded worker processes
on loopback (the pipeline is numpy/scipy work that holds the GIL in places: processes, not
threads, scale it) or an existing scheduler (``tcp://host:port``) whose workers import the
same ``planetary_monitor`` and can read the bag paths. Each result is written as it
arrives (its ``windows.parquet`` part, its figures) and dropped, so the client holds only
one bag's rows at a time; the parts are merged at the end.

Failure handling: a task whose bag is bad raises
:class:`~planetary_monitor.fleet.task.BagTaskError`; its message goes to ``failed`` and the
run goes on. A worker that dies (killed, out of memory) loses its task to the scheduler,
which gives it to another worker, up to ``distributed.scheduler.allowed-failures``
(:data:`ALLOWED_FAILURES`) times; a bag that kills every worker it is given fails as
``KilledWorker``.
"""

from __future__ import annotations

import logging
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import dask
import pyarrow.parquet as pq
from distributed import Client, LocalCluster, as_completed

from planetary_monitor.errors import FleetError, PlanetaryMonitorError
from planetary_monitor.fleet import html_report, tables
from planetary_monitor.fleet.discovery import bag_labels
from planetary_monitor.fleet.task import BagReport, FleetSettings, analyze_one

__all__ = ['ALLOWED_FAILURES', 'FleetError', 'FleetRun', 'run_fleet', 'connect']

#: Times a task may lose its worker before it fails (the scheduler's allowed-failures).
ALLOWED_FAILURES = 3


#: Scheduler settings of the local cluster: a task may lose ALLOWED_FAILURES workers;
#: a worker is given one task per thread at a time (bags take seconds, so nothing is
#: gained by queueing more on it, and a bag that kills its worker takes no queued bag
#: with it). An existing scheduler keeps its own configuration.
_LOCAL_CONFIG = {
    'distributed.scheduler.allowed-failures': ALLOWED_FAILURES,
    'distributed.scheduler.worker-saturation': 1.0,
}


@dataclass
class FleetRun:
    """What a fleet run produced: the ``--json`` document and the files written.

    Attributes
    ----------
    document : dict
        ``bags`` (bag, gearbox, worst level, per-check levels), ``workers``,
        ``elapsed_s`` [s] and ``failed`` (bag, error).
    outputs : dict of str to Path
        ``windows``, ``bags``, ``summary``, ``report``: the files written.
    """

    document: dict
    outputs: dict[str, Path] = field(default_factory=dict)


def connect(workers: int | None = None, scheduler: str | None = None):
    """A ``(client, cluster)`` pair for a fleet run.

    Parameters
    ----------
    workers : int, optional
        Processes of a new loopback ``LocalCluster``, one thread each (default the CPU
        count).
    scheduler : str, optional
        Address of a running Dask scheduler (e.g. ``'tcp://127.0.0.1:8786'``); then no
        cluster is started.

    Returns
    -------
    client : distributed.Client
        The client (not the default one).
    cluster : distributed.LocalCluster or None
        The cluster started, None for ``scheduler``.

    Raises
    ------
    FleetError
        When the scheduler cannot be reached within 20 s.
    """
    if scheduler:
        try:
            return Client(scheduler, timeout='20s', set_as_default=False), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise FleetError(f'cannot reach the Dask scheduler {scheduler}: {exc}') from None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        host='127.0.0.1',
        dashboard_address=None,
        silence_logs=logging.CRITICAL,
    )
    return Client(cluster, set_as_default=False), cluster


def _one_line(exc: BaseException) -> str:
    text = ' '.join(str(exc).split())
    if isinstance(exc, PlanetaryMonitorError):
        return text
    return f'{type(exc).__name__}: {text}' if text else type(exc).__name__


def run_fleet(
    bags: list[Path],
    settings: FleetSettings,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_done: Callable[[str, str | None], None] | None = None,
    task: Callable = analyze_one,
    allowed_failures: int = ALLOWED_FAILURES,
) -> FleetRun:
    """Analyse ``bags`` on Dask and write the fleet tables and report.

    ``out_dir`` receives ``windows.parquet`` (one row per window x check), ``bags.parquet``
    (one row per bag), ``summary.json``, ``index.html`` and ``bags/<label>/`` (figures,
    report). A bag that fails is recorded with its error; the others are kept.

    Parameters
    ----------
    bags : list of Path
        The bags (:func:`~planetary_monitor.fleet.discovery.find_bags`).
    settings : FleetSettings
        How every bag is analysed.
    out_dir : str or Path
        The output folder (created).
    workers : int, optional
        Local worker processes (see :func:`connect`).
    scheduler : str, optional
        Address of a running Dask scheduler instead of a local cluster.
    on_done : callable, optional
        ``on_done(bag, error)`` as each bag finishes (error None on success): progress.
    task : callable, optional
        The per-bag task, ``task(bag, settings) -> BagReport``.
    allowed_failures : int, optional
        Worker deaths a task survives on the local cluster.

    Returns
    -------
    FleetRun
        The summary document and the files written.

    Raises
    ------
    FleetError
        When the output folder cannot be written or the scheduler cannot be reached.
    """
    out = Path(out_dir)
    parts_dir = out / '.parts'
    try:
        out.mkdir(parents=True, exist_ok=True)
        shutil.rmtree(parts_dir, ignore_errors=True)
        parts_dir.mkdir()
    except OSError as exc:
        raise FleetError(f'{out}: cannot write the output folder ({exc.strerror})') from None
    labels = dict(zip(map(str, bags), bag_labels(bags)))
    t0 = time.perf_counter()
    config = dict(_LOCAL_CONFIG, **{'distributed.scheduler.allowed-failures': allowed_failures})
    with dask.config.set(config):
        client, cluster = connect(workers, scheduler)
        try:
            n_workers = len(client.scheduler_info().get('workers', {}))
            if scheduler and n_workers == 0:
                client.wait_for_workers(1, timeout=20)
                n_workers = len(client.scheduler_info().get('workers', {}))
            futures = {
                client.submit(
                    task, str(b), settings, key=f'analyze-bag-{i}-{labels[str(b)]}', pure=False
                ): str(b)
                for i, b in enumerate(bags)
            }
            reports: dict[str, dict] = {}
            failed: dict[str, str] = {}
            for future in as_completed(list(futures), loop=client.loop):
                bag = futures.pop(future)
                try:
                    report: BagReport = future.result()
                except Exception as exc:  # noqa: BLE001 - a bag's failure is recorded
                    failed[bag] = _one_line(exc)
                    if on_done:
                        on_done(bag, failed[bag])
                    continue
                finally:
                    future.release()
                reports[bag] = _store(report, labels[bag], out, parts_dir)
                if on_done:
                    on_done(bag, None)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    elapsed = time.perf_counter() - t0
    order = [str(b) for b in bags]
    outputs = {
        'windows': out / 'windows.parquet',
        'bags': out / 'bags.parquet',
        'summary': out / 'summary.json',
        'report': out / 'index.html',
    }
    tables.merge_parts(
        [parts_dir / f'{labels[b]}.parquet' for b in order if b in reports], outputs['windows']
    )
    shutil.rmtree(parts_dir, ignore_errors=True)
    rows = [reports[b] if b in reports else _failed_row(b, labels[b], failed[b]) for b in order]
    pq.write_table(tables.bags_table(rows), outputs['bags'])
    document = {
        'bags': [
            {
                'bag': r['bag'],
                'gearbox': r['gearbox'],
                'worst_level': r['worst_level'],
                'checks': r['checks'],
            }
            for r in rows
            if r['error'] is None
        ],
        'workers': n_workers,
        'elapsed_s': round(elapsed, 3),
        'failed': [{'bag': b, 'error': failed[b]} for b in order if b in failed],
    }
    tables.write_json(outputs['summary'], document)
    html_report.write_report(out, outputs['bags'], outputs['windows'], outputs['report'])
    return FleetRun(document, outputs)


def _store(report: BagReport, label: str, out: Path, parts_dir: Path) -> dict:
    """Write one bag's table part and files; return its bags.parquet row."""
    pq.write_table(report.windows_table, parts_dir / f'{label}.parquet')
    figures = None
    if report.files:
        folder = out / 'bags' / label
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
        for name, data in report.files.items():
            (folder / name).write_bytes(data)
        figures = f'bags/{label}'
    return {
        'bag': report.bag,
        'label': label,
        'gearbox': report.gearbox,
        'hardware_id': report.hardware_id,
        'start': report.start_s,
        'end': report.end_s,
        'windows': report.windows,
        'worst_level': report.worst_level,
        'decode_errors': report.decode_errors,
        'baseline': report.baseline,
        'figures': figures,
        'elapsed_s': report.elapsed_s,
        'warning': report.warning or None,
        'error': None,
        'checks': report.checks,
        'all_checks': report.all_checks,
    }


def _failed_row(bag: str, label: str, error: str) -> dict:
    return {
        'bag': bag,
        'label': label,
        'gearbox': None,
        'hardware_id': None,
        'worst_level': None,
        'error': error,
        'checks': {},
        'all_checks': {},
    }
