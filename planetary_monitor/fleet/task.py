"""One bag, one task: the ``analyze-bag`` pipeline reduced to fleet rows (ROS-free, Dask-free).

:func:`analyze_one` is what every fleet task runs, on whichever worker: it resolves the gear
set and parameters the bag is to be analysed with (:func:`resolve_bag`), runs
:func:`~planetary_monitor.monitoring.offline.analyze_bag` (the pipeline of ``analyze-bag``
and of the live comparison node) with the bag streamed message by message and neither the
samples nor the spectra kept (the spectrum of the one window the figure shows excepted),
and returns a :class:`BagReport`: the verdicts, the bag's ``windows.parquet`` rows and its
figures and report as bytes (so that workers need read access to the bags only; the client
writes every output).

A bag that cannot be analysed raises :class:`BagTaskError` with a one-line message naming
the bag and the problem; the fleet run records it and goes on.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa

from planetary_monitor.errors import BagTaskError, DescriptionError, PlanetaryMonitorError
from planetary_monitor.fleet.settings import DEFAULT_GEARSET, FleetSettings
from planetary_monitor.fleet.tables import short_check, windows_table
from planetary_monitor.gearbox.gearset import GearSet, GearSetError, load_gearset
from planetary_monitor.io.bag_io import BagError, open_bag
from planetary_monitor.io.description import GearboxDescription
from planetary_monitor.monitoring.offline import OfflineResult, analyze_bag, write_outputs
from planetary_monitor.monitoring.pipeline import Baseline, BaselineError, PipelineConfig

__all__ = [
    'DEFAULT_GEARSET',
    'FleetSettings',
    'BagReport',
    'BagTaskError',
    'ResolvedBag',
    'resolve_bag',
    'analyze_one',
    'report_from_result',
]


@dataclass
class BagReport:
    """What one task returns: identity, verdicts, table rows and output files of a bag.

    Attributes
    ----------
    bag : str
        The bag's path.
    gearbox : str
        The gear set's name.
    hardware_id : str
        The statuses' hardware id (the configured one when they differ).
    start_s, end_s : float or None
        The bag's first message and last diagnostics tick [s since the epoch]; None for an
        empty analysis.
    windows : int
        Analysis windows.
    worst_level : str
        The worst level of any check (``'OK'``, ``'WARN'``, ``'ERROR'``, ``'STALE'``).
    checks : dict of str to str
        Evaluated checks, short name -> worst level.
    all_checks : dict of str to str or None
        Every check, None where not evaluated.
    decode_errors : int
        Messages that broke the wire format.
    baseline : str
        Where the baseline came from (a path, ``'stored in the bag'``, ``'learned'``).
    windows_table : pyarrow.Table
        :func:`~planetary_monitor.fleet.tables.windows_table` of the bag.
    files : dict of str to bytes
        The analysis outputs (figures, report) by file name.
    elapsed_s : float
        Wall time of the task [s].
    warning : str
        A gear-set mismatch warning, or ''.
    """

    bag: str
    gearbox: str
    hardware_id: str
    start_s: float | None
    end_s: float | None
    windows: int
    worst_level: str
    checks: dict[str, str]
    all_checks: dict[str, str | None]
    decode_errors: int
    baseline: str
    windows_table: pa.Table
    files: dict[str, bytes] = field(default_factory=dict)
    elapsed_s: float = 0.0
    warning: str = ''


@dataclass(frozen=True)
class ResolvedBag:
    """How one bag is analysed (:func:`resolve_bag`).

    Attributes
    ----------
    gearset : GearSet
        The gear set analysed with.
    config : PipelineConfig
        The pipeline configuration.
    stored_baseline : Baseline or None
        The baseline stored with the bag's description, if any (and no gear set given).
    warning : str
        Set when the gear set given differs from the one the bag carries.
    """

    gearset: GearSet
    config: PipelineConfig
    stored_baseline: Baseline | None
    warning: str = ''


def resolve_bag(bag: str | Path, settings: FleetSettings) -> ResolvedBag:
    """Gear set, pipeline configuration and stored baseline for one bag: what
    ``analyze-bag BAG [GEARSET] --param ...`` uses. The bag's gearbox description
    (:mod:`planetary_monitor.io.description`) gives the gear set, the channel and the
    non-default parameters; ``settings.gearset`` replaces its gear set (with a warning
    when it differs), ``settings.params`` override its parameters; a bag without a
    description gets :data:`DEFAULT_GEARSET` and the defaults.

    Parameters
    ----------
    bag : str or Path
        The bag.
    settings : FleetSettings
        Gear set, overrides and parameters given for the fleet.

    Returns
    -------
    ResolvedBag
        Gear set, configuration, stored baseline and warning.

    Raises
    ------
    BagTaskError
        The bag or its description cannot be read, or the gear set, parameters or stored
        baseline are invalid (one line, naming the bag).
    """
    try:
        with open_bag(bag) as reader:
            stored = reader.description()
    except BagError as exc:
        raise BagTaskError(str(exc)) from None
    except DescriptionError as exc:
        raise BagTaskError(f'{bag}: {exc}') from None
    try:
        if settings.gearset is None and stored is not None:
            gearset = stored.gearset()
            if settings.overrides:
                gearset = gearset.with_overrides(list(settings.overrides))
        else:
            gearset = load_gearset(settings.gearset or DEFAULT_GEARSET, list(settings.overrides))
    except (GearSetError, DescriptionError) as exc:
        raise BagTaskError(f'{bag}: {exc}') from None
    fields = set(PipelineConfig.field_names())
    values: dict[str, Any] = {}
    warning = ''
    stored_baseline = None
    if stored is not None:
        values = {k: v for k, v in dict(stored.pipeline).items() if k in fields}
        if stored.channel:
            values.setdefault('channel', stored.channel)
        if settings.gearset is not None:
            given = GearboxDescription.for_loaded(gearset)
            if given.fingerprint != stored.fingerprint:
                warning = (
                    f'the bag was recorded with gear set {stored.label()}; '
                    f'analysed with {given.label()} as given'
                )
        elif stored.baseline is not None:
            try:
                stored_baseline = Baseline.from_dict(
                    stored.baseline, f'{bag}: the stored baseline'
                )
            except BaselineError as exc:
                raise BagTaskError(str(exc)) from None
    values.update(dict(settings.params))
    try:
        config = PipelineConfig(**values)
    except (TypeError, ValueError) as exc:
        raise BagTaskError(f'{bag}: pipeline parameters: {exc}') from None
    return ResolvedBag(gearset, config, stored_baseline, warning)


def _baseline_for(bag: str, resolved: ResolvedBag, settings: FleetSettings):
    """(baseline, where from): --baseline, else --baselines DIR/<hardware_id or gear
    set>.json, else the one stored in the bag, else None (learned from the bag)."""
    gearset, config = resolved.gearset, resolved.config
    path = None
    if settings.baseline:
        path = Path(settings.baseline)
    elif settings.baselines:
        folder = Path(settings.baselines)
        for stem in (config.hardware_id, gearset.name):
            candidate = folder / f'{stem}.json'
            if candidate.is_file():
                path = candidate
                break
    if path is None:
        if resolved.stored_baseline is not None:
            return resolved.stored_baseline, 'stored in the bag'
        return None, 'learned'
    try:
        return Baseline.load(path), str(path)
    except BaselineError as exc:
        raise BagTaskError(f'{bag}: baseline {exc}') from None


def report_from_result(
    result: OfflineResult, bag: str, baseline: str, figures: bool = True
) -> BagReport:
    """Reduce an :class:`~planetary_monitor.monitoring.offline.OfflineResult` to a
    :class:`BagReport` (the verdicts as ``analyze-bag --json`` computes them).

    Parameters
    ----------
    result : OfflineResult
        The bag's analysis.
    bag : str
        The bag's path.
    baseline : str
        Where the baseline came from.
    figures : bool, optional
        Render the figures and report into :attr:`BagReport.files`.

    Returns
    -------
    BagReport
        The report (``elapsed_s`` and ``warning`` left to the caller).
    """
    doc = result.to_json()
    checks, all_checks = {}, {}
    for c in doc['checks']:
        name = short_check(c['name'])
        all_checks[name] = c['worst_level'] if c['evaluated'] else None
        if c['evaluated']:
            checks[name] = c['worst_level']
    hardware_ids = {s.hardware_id for w in result.windows for s in w.statuses}
    hardware_id = hardware_ids.pop() if len(hardware_ids) == 1 else result.config.hardware_id
    files: dict[str, bytes] = {}
    if figures:
        with tempfile.TemporaryDirectory(prefix='pm_fleet_') as tmp:
            for path in write_outputs(result, tmp).values():
                files[path.name] = Path(path).read_bytes()
    times = [t for t, _ in result.timeline]
    return BagReport(
        bag=bag,
        gearbox=result.gearset.name,
        hardware_id=hardware_id,
        start_s=result.start_s if result.timeline or result.windows else None,
        end_s=max(times) if times else None,
        windows=doc['windows'],
        worst_level=doc['worst_level'],
        checks=checks,
        all_checks=all_checks,
        decode_errors=doc['decode_errors'],
        baseline=baseline,
        windows_table=windows_table(result, bag),
        files=files,
    )


def analyze_one(bag: str, settings: FleetSettings) -> BagReport:
    """Analyse one bag of the fleet (see the module docstring).

    Parameters
    ----------
    bag : str
        The bag.
    settings : FleetSettings
        How the fleet is analysed.

    Returns
    -------
    BagReport
        The bag's verdicts, table and files.

    Raises
    ------
    BagTaskError
        the bag cannot be read, has no vibration topic, or its gear set,
        parameters or baseline cannot be used (one line, naming the bag).
    """
    t0 = time.perf_counter()
    bag = str(bag)
    resolved = resolve_bag(bag, settings)
    baseline, baseline_source = _baseline_for(bag, resolved, settings)
    try:
        result = analyze_bag(
            bag,
            resolved.gearset,
            resolved.config,
            baseline,
            joint=settings.joint,
            keep_signal=False,
            keep_spectra=False,
        )
    except BagError as exc:
        raise BagTaskError(str(exc)) from None
    except (BaselineError, PlanetaryMonitorError) as exc:
        raise BagTaskError(f'{bag}: {exc}') from None
    report = report_from_result(result, bag, baseline_source, settings.figures)
    report.warning = resolved.warning
    report.elapsed_s = time.perf_counter() - t0
    return report
