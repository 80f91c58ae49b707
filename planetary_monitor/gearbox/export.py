"""CSV and JSON export of the gear-model analyses (:mod:`planetary_monitor.gearbox.analyses`):
the files the ``simulate``, ``sweep``, ``study`` and ``bifurcation`` subcommands write.
Computing stays in analyses; this module only lays results out as rows and documents.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from planetary_monitor.gearbox.analyses import (
    MESHES,
    BifurcationResult,
    StudyResult,
    TimeResponse,
    meshes_of,
    model_info,
)
from planetary_monitor.gearbox.sweep import SweepResult

__all__ = [
    'write_csv',
    'sweep_document',
    'sweep_header',
    'sweep_rows',
    'SWEEP_HEADER',
    'STUDY_HEADER',
    'study_header',
    'study_rows',
    'BIFURCATION_HEADER',
    'bifurcation_rows',
    'time_response_header',
    'time_response_rows',
    'write_time_response_csv',
]


def write_csv(path: str | Path, header: Sequence[str], rows: Iterable[Sequence]) -> Path:
    """Write a CSV file: one header row, then the rows.

    Floats are written with 10 significant digits (``'%.10g'``), None as an empty cell,
    everything else as ``str``. Missing parent directories are created; an existing file is
    replaced.

    Parameters
    ----------
    path : str or Path
        The file to write.
    header : sequence of str
        Column names.
    rows : iterable of sequence
        The rows, each as long as ``header``.

    Returns
    -------
    Path
        The path written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow(
                ['' if v is None else (f'{v:.10g}' if isinstance(v, float) else v) for v in r]
            )
    return path


def sweep_document(result: SweepResult, model, speeds_rpm=None) -> dict:
    """The JSON document the ``sweep`` command writes.

    ``SweepResult.to_dict()`` (points, jumps, impact_regions, settings) with the model's
    identity (:func:`planetary_monitor.gearbox.analyses.model_info`: gear set, overrides,
    convention, b_c, excitation per rpm, ...) and the reported planet counted from 1.

    Parameters
    ----------
    result : SweepResult
        The sweep.
    model : DynamicModel
        The model it was computed with.
    speeds_rpm : sequence of float, optional
        The requested speed grid [rpm], recorded as ``speeds_rpm`` when given.

    Returns
    -------
    dict
        JSON-ready document.
    """
    doc = result.to_dict()
    out = {
        **model_info(model),
        'planet': int(doc['settings'].get('planet', 0)) + 1,
        'points': doc['points'],
        'jumps': doc['jumps'],
        'impact_regions': doc['impact_regions'],
        'settings': doc['settings'],
    }
    if speeds_rpm is not None:
        out['speeds_rpm'] = [float(s) for s in speeds_rpm]
    return out


def sweep_header(meshes: Sequence[str] = MESHES) -> list[str]:
    """CSV header of :func:`sweep_rows`.

    Parameters
    ----------
    meshes : sequence of str, optional
        Mesh groups, in column order (default sun-planet, ring-planet).

    Returns
    -------
    list of str
        ``speed_rpm, direction, period`` then ``<mesh>_max, <mesh>_min, <mesh>_impact`` per
        mesh (X_max, X_min in b_c, and the contact class).
    """
    return ['speed_rpm', 'direction', 'period'] + [
        f'{m}_{k}' for m in meshes for k in ('max', 'min', 'impact')
    ]


SWEEP_HEADER = sweep_header()


def sweep_rows(result: SweepResult, prefix: Sequence = ()):
    """CSV rows of a sweep under :func:`sweep_header`: up branch, then down branch, each in
    ascending speed.

    Parameters
    ----------
    result : SweepResult
        The sweep.
    prefix : sequence, optional
        Cells put in front of every row (the study's case index and label).

    Yields
    ------
    list
        ``[*prefix, speed_rpm, direction, period, X_max, X_min, impact, ...]``.
    """
    for d in ('up', 'down'):
        for p in result.branch(d):
            yield [*prefix, float(p.speed_rpm), d, p.period] + [
                p.meshes[m][k] for m in p.meshes for k in ('max', 'min', 'impact')
            ]


STUDY_HEADER = ['case', 'label'] + SWEEP_HEADER


BIFURCATION_HEADER = ['speed_rpm', 'direction', 'period', 'mesh', 'X_poincare']


def study_header(study: StudyResult) -> list[str]:
    """CSV header of :func:`study_rows`: ``case, label`` then the sweep columns.

    Parameters
    ----------
    study : StudyResult
        The study (its first model gives the mesh groups).

    Returns
    -------
    list of str
        The column names.
    """
    return ['case', 'label'] + sweep_header(meshes_of(study.models[0]))


def study_rows(study: StudyResult):
    """CSV rows of a parameter study: one :func:`sweep_rows` block per case.

    Parameters
    ----------
    study : StudyResult
        The study.

    Yields
    ------
    list
        ``[case index, label, speed_rpm, direction, period, X_max, X_min, impact, ...]``.
    """
    for i, (c, r) in enumerate(zip(study.cases, study.results)):
        yield from sweep_rows(r, (i, c.label))


def bifurcation_rows(result: BifurcationResult):
    """CSV rows of a bifurcation diagram (header ``BIFURCATION_HEADER``), one per Poincare
    point.

    Parameters
    ----------
    result : BifurcationResult
        The diagram (:func:`planetary_monitor.gearbox.analyses.bifurcation`).

    Yields
    ------
    list
        ``[speed_rpm, direction, period, mesh, X]``, X = (delta - e) / b_c at the section.
    """
    for p in result.points:
        for m in p.meshes:
            for x in p.poincare[m]:
                yield [p.speed_rpm, p.direction, p.period, m, float(x)]


def time_response_header(resp: TimeResponse) -> list[str]:
    """CSV header of :func:`time_response_rows`.

    Parameters
    ----------
    resp : TimeResponse
        The response (its model gives the mesh groups and planet count).

    Returns
    -------
    list of str
        ``time_s, phase_cycles``, then ``<mesh><n>_X, <mesh><n>_dX_dtau`` for every planet n
        (from 1) of every mesh group.
    """
    cols = ['time_s', 'phase_cycles']
    for m in meshes_of(resp.model):
        for i in range(len(resp.model.mesh_groups[m])):
            cols += [f'{m}{i + 1}_X', f'{m}{i + 1}_dX_dtau']
    return cols


def time_response_rows(resp: TimeResponse):
    """CSV rows of a steady-state time history under :func:`time_response_header`.

    Per sample: time [s] from the start of the kept window, excitation phase s [mesh
    cycles], and for every planet's meshes X = (delta - e) / b_c and dX/dtau =
    (delta' - e') / (b_c omega_n), tau = omega_n t with ``model.omega_n`` [rad/s] the
    model's reference frequency (planetary: the sun-planet mesh frequency of model-notes
    item 5; mesh oscillators: the sun-planet one; an oscillator: 1, tau is its time).

    Parameters
    ----------
    resp : TimeResponse
        The response; it must have been computed with ``samples_per_period`` > 0.

    Returns
    -------
    iterator of tuple of float
        One row per sample.
    """
    st = resp.steady
    model = resp.model
    b_c = model.length_scale_m
    sp = model.springs(st.q, st.v, st.phase_cycles, resp.speed_rpm)
    cols = [st.time_s, st.phase_cycles]
    for m in meshes_of(model):
        for j in model.mesh_groups[m]:
            cols += [sp['x'][j] / b_c, sp['xdot'][j] / (b_c * model.omega_n)]
    return zip(*[np.asarray(c, dtype=float).tolist() for c in cols])


def write_time_response_csv(resp: TimeResponse, path: str | Path) -> Path:
    """Write ``simulate.csv``: :func:`time_response_rows` under :func:`time_response_header`.

    Parameters
    ----------
    resp : TimeResponse
        The response.
    path : str or Path
        The file to write (parents created).

    Returns
    -------
    Path
        The path written.
    """
    return write_csv(path, time_response_header(resp), time_response_rows(resp))
