#!/usr/bin/env python3
"""Labelled detection evaluation of the monitoring pipeline (issue 11, item 5).

Runs the very pipeline the comparison node runs (:class:`~planetary_monitor.monitoring.
pipeline.MonitoringPipeline`, default :class:`PipelineConfig` but the rig's declared machine
class for the ISO zones, :data:`RIG_CLASS`; offline, no ROS) on labelled
output of the realistic virtual rig (:class:`~planetary_monitor.sources.rig_parts.
RigConditions`) and on the real SpectraQuest pair in the repository, and prints

1. one line per run (class, severity, speed, SNR, variant, detected, delay, member named);
2. a table per class and severity: runs, detected, median delay after onset, member right;
3. the false-alarm split: which check alarms on the healthy windows, per operating phase
   (steady, ramp / after ramp, before / across / after a load step) and per SNR, published
   and raw (per-window) levels;
4. the SpectraQuest lines;
5. LAST, ``detection_rate D false_alarm_rate F localisation L delay_s T``.

Design (fixed seeds; nothing here is tuned to a run or a file):

- Cases: healthy runs and sun, planet and ring tooth faults at severities 0.05, 0.1, 0.2,
  0.3; each case draws (seed ``seed_base + case``) a speed in 800-3000 rpm, an SNR in
  {10, 20, 30, 40} dB and a variant: ``steady``, ``ramp`` (the speed ramps up from 80 % of
  its final value over the first 8 s, then holds) or ``load step`` (the mean load rises 25 %
  at 8 s, before the onset). Times count from the first sample fed to the pipeline; the
  first 3 s of rig time of every run are discarded (the model's start from its static
  equilibrium, which a real sensor stream does not have).
- Every case is its own rig (``rig_seed``): three random housing modes, motor lines at
  2/4/6 x 50 Hz, a shaft unbalance line, a bearing tone, speed jitter +-0.5 %, sensor gain
  drift, broadband noise at the SNR. The baseline is learned on a separate healthy run of
  the same rig (another run seed: other noise and jitter), 20 s at the final speed, then
  frozen; the labelled run is 45 s with the fault from 15 s.
- An *alarm* is a WARN or ERROR of a condition check (sideband fault, gear condition, mesh
  family, vibration level, vibration severity) in a window that ends after the onset.
  D: the share of faulty runs with severity >= 0.1 alarmed within 30 s of the onset. F: the
  share of healthy windows compared with the baseline (the healthy runs, and the windows of
  the faulty runs that end before the onset) with such an alarm. L: the share of detected
  faults whose named member is right: the member named by the first alarmed window that
  names one (gear condition first, then sideband fault); "unlocalised" counts as wrong.
  T: the median delay [s] from the onset to the end of the first alarmed window.
- SpectraQuest (``bags/gfd_healthy``, ``bags/gfd_broken_tooth``: the whole recordings,
  8.9 s each at the nominal 10 kHz): the rig's own configuration from the bags'
  description (gear set ``spectraquest_gfd``, windows of 16 input-shaft revolutions,
  0.69 s, for a 23 Hz shaft seen through a short recording; every threshold at its
  default), each of the four accelerometers analysed on its own. The baseline is learned
  on the first ``baseline_windows`` stationary windows of the healthy recording; false
  alarms are counted on the healthy windows that share no sample with those (held out,
  :func:`learning_and_held_out`), detection and
  naming on the broken-tooth recording against the frozen baseline; ``any``: a window
  alarmed on any channel. Vibration severity is not evaluated there: the bags' description
  declares the channels uncalibrated (``severity_calibrated`` false, ``GFD_PIPELINE`` of
  ``io/bundled_bags.py``: ISO 20816 needs a calibrated acceleration on a true time base;
  the recordings' units and rate are not documented), so it reports OK and its velocity
  RMS only. Reported on its own lines, not in D/F/L (which
  broken member is the true one is not documented, so the name is reported, not scored).

- Seeds: ``--split dev`` (seed base 1000, the default) is the grid the alarm defaults were
  chosen on (``benchmarks/detection_sweep.py``); ``--split test`` (seed base 2000: other
  rigs, speeds, SNRs, variants and noise) is held out, run once to report them.

Usage (2 worker processes; the full grid, 64 runs, takes about 20 min on two shared cores)::

    .venv/bin/python benchmarks/detection_eval.py --quick   # 1 run per class and severity
    .venv/bin/python benchmarks/detection_eval.py           # the full grid
    .venv/bin/python benchmarks/detection_eval.py --cache /tmp/rig  # keep the rig streams
    .venv/bin/python benchmarks/detection_eval.py --split test      # the held-out seeds

``--noise-levels`` prints instead, per case (``--only`` selects), the noise floor of its
labelled run against its baseline run's (:func:`noise_levels`; seconds, no pipeline)::

    .venv/bin/python benchmarks/detection_eval.py --seed-base 4000 --only 51 57 --noise-levels

``--lattice-integration`` prints instead whether long integration of the gear condition's
fault-lattice evidence (its ``<member>_lattice_rise_db``, averaged over up to the 30 s
after the onset that D allows) separates the faulty cases from the healthy windows
(:func:`lattice_integration_lines`; no scoring)::

    .venv/bin/python benchmarks/detection_eval.py --split dev --cache DIR --lattice-integration
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import hashlib
import math
import multiprocessing
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from planetary_monitor.blocks import SampleBlock  # noqa: E402
from planetary_monitor.gearbox.gearset import load_gearset  # noqa: E402
from planetary_monitor.monitoring.baseline import Baseline  # noqa: E402
from planetary_monitor.monitoring.config import PipelineConfig, short_name  # noqa: E402
from planetary_monitor.monitoring.pipeline import MonitoringPipeline  # noqa: E402
from planetary_monitor.monitoring.trend import LATTICE_TREND_KEYS  # noqa: E402
from planetary_monitor.sources.virtual_rig import VirtualRig  # noqa: E402
from planetary_monitor.status import Level  # noqa: E402

FS = 10240.0
BLOCK = 1024  # 0.1 s blocks, as the sensor node publishes
CLASSES = ('sun', 'planet', 'ring')
SEVERITIES = (0.05, 0.1, 0.2, 0.3)
SNRS = (10.0, 20.0, 30.0, 40.0)
VARIANTS = ('steady', 'ramp', 'load step')
ONSET_S = 15.0
RUN_S = 45.0
BASELINE_S = 20.0
SETTLE_S = 3.0  # rig time discarded at the start of every run (the simulator's start-up)
WITHIN_S = 30.0
#: Seed bases: the development grid (thresholds are chosen on it) and the held-out grid
#: (reported, never tuned on).
DEV_SEEDS = 1000
TEST_SEEDS = 2000
CONDITION_CHECKS = (
    'sideband fault',
    'gear condition',
    'mesh family',
    'vibration level',
    'vibration severity',
)
NAMING_CHECKS = ('gear condition', 'sideband fault')
#: The gear condition's fault-lattice evidence (rise of the finer members' own lines, the
#: first two of the trend's ``LATTICE_TREND_KEYS``): on healthy windows its spread is what
#: ``localisation_margin_db`` must stand above.
LATTICE_RISE_KEYS = LATTICE_TREND_KEYS[:2]
#: The gear condition's graded fault-lattice statistics (``lattice ring``, ``lattice sun
#: comb``: the last two of ``LATTICE_TREND_KEYS``) as its status reports them: their healthy
#: spread is what ``lattice_warn_db`` and ``gear_warn_db`` must stand above.
GRADED_LATTICE_KEYS = LATTICE_TREND_KEYS[2:]
#: The virtual rig's machine class for the ISO 20816 zones of ``vibration severity``: the
#: rig's absolute vibration level is the model's, not a calibrated machine's, and its healthy
#: runs lie anywhere from zone A to D of the default table (group 2, rigid: 1.4/2.8/4.5 mm/s)
#: depending on speed and SNR. A zone table is a property of the machine that its user
#: declares; the rig is declared group 1 on a flexible foundation (3.5/7.1/11 mm/s), the
#: most permissive ISO 20816-3 class, so that its zone D means a really rough machine. Every
#: other parameter is the pipeline's default.
RIG_CLASS = {'severity_group': 1, 'severity_foundation': 'flexible'}
ALARM_LEVELS = (Level.WARN, Level.ERROR)
STEP_S = 8.0  # the ramp's end and the load step [s from the first sample fed]


@dataclass(frozen=True)
class Case:
    index: int
    member: str  # '' = healthy
    severity: float
    speed_rpm: float
    snr_db: float
    variant: str
    seed_base: int = DEV_SEEDS

    @property
    def seed_offset(self) -> int:
        """The case's seed offset: its rig is ``rig_seed = offset + 1``, its baseline and
        labelled runs seeds ``2 offset + 1`` and ``2 offset + 2``."""
        return self.seed_base - DEV_SEEDS + self.index

    @property
    def label(self) -> str:
        return self.member or 'healthy'


def make_cases(runs_per_cell: int, healthy_runs: int, seed_base: int = DEV_SEEDS) -> list[Case]:
    """The labelled grid: ``runs_per_cell`` runs per (class, severity), plus healthy runs;
    speed, SNR and variant drawn per case from its own seed ``seed_base + case``."""
    cells = [(m, s) for m in CLASSES for s in SEVERITIES for _ in range(runs_per_cell)]
    cells += [('', 0.0)] * healthy_runs
    cases = []
    for i, (member, sev) in enumerate(cells):
        rng = np.random.default_rng(seed_base + i)
        speed = float(np.round(rng.uniform(800.0, 3000.0), -1))
        snr = float(SNRS[(i + int(rng.integers(4))) % 4])
        variant = VARIANTS[int(rng.integers(3))]
        cases.append(Case(i, member, sev, speed, snr, variant, seed_base))
    return cases


def conditions(case: Case, load_step: bool) -> str:
    steps = f',load_steps=1@0;1.25@{STEP_S + SETTLE_S:g}' if load_step else ''
    return (
        f'rig_seed={case.seed_offset + 1},housing_modes=3,snr_db={case.snr_db:g},line_hz=50,'
        f'line_m_s2=0.02,unbalance_m_s2=0.05,bearing_m_s2=0.02,speed_jitter=0.005,'
        f'gain_drift_per_h=0.05{steps}'
    )


#: Bump when the rig's or the model's physics change (the cache key follows only the rig's
#: own modules, see :func:`_code_digest`).
RIG_STREAM_VERSION = 1


def _code_digest() -> str:
    """A digest of the rig's own code for the cache key: the syntax trees of
    sources/virtual_rig.py and sources/rig_parts.py without their docstrings (a docstring or
    a layout edit keeps the cache), the gear set and :data:`RIG_STREAM_VERSION`. The model
    under it (gearbox/) is not digested, so that behaviour-preserving edits there keep the
    cache: after a change to the model's physics, bump the version or clear the folder."""
    h = hashlib.sha256(f'v{RIG_STREAM_VERSION}'.encode())
    for name in ('virtual_rig.py', 'rig_parts.py'):
        tree = ast.parse((REPO / 'planetary_monitor' / 'sources' / name).read_text())
        for node in ast.walk(tree):
            body = getattr(node, 'body', None)
            if (
                isinstance(body, list)
                and body
                and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)
            ):
                node.body = body[1:] or [ast.Pass()]
        h.update(name.encode() + ast.dump(tree).encode())
    h.update((REPO / 'config' / 'gearsets' / 'dong2021.yaml').read_bytes())
    return h.hexdigest()[:16]


def rig_stream(
    gearset, profile: str, fault: str, seed: int, cond: str, seconds: float, cache: Path | None
) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """``seconds`` of the rig after ``SETTLE_S`` s of rig time that are discarded (the model
    starts from its static equilibrium; a real sensor stream has no such start): the input
    speed per block [rad/s], the samples (blocks, channels, BLOCK) [m/s^2] and the channels.

    With ``cache`` the stream is stored in (and read back from) a file named by a digest of
    every argument and of the rig's code, so that re-scoring the pipeline does not re-run
    the model; the cached stream is bit-identical to a fresh one."""
    key = f'{profile}|{fault}|{seed}|{cond}|{seconds:g}|{SETTLE_S:g}|{FS:g}|{BLOCK}|'
    key += _code_digest()
    path = None
    if cache is not None:
        path = cache / f'{hashlib.sha256(key.encode()).hexdigest()[:24]}.npz'
        if path.exists():
            with np.load(path) as z:
                return z['speeds'], z['samples'], tuple(str(c) for c in z['channels'])
    rig = VirtualRig(
        gearset,
        profile,
        FS,
        ('accel_x',),
        noise_m_s2=0.0,
        fault=fault,
        seed=seed,
        conditions=cond,
    )
    for _ in range(int(round(SETTLE_S * FS / BLOCK))):
        rig.read(BLOCK)
    n = int(round(seconds * FS / BLOCK))
    speeds = np.empty(n)
    samples = np.empty((n, len(rig.channels), BLOCK))
    for i in range(n):
        chunk = rig.read(BLOCK)
        speeds[i] = chunk.speed_rad_s
        samples[i] = chunk.samples
    if path is not None:
        cache.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix('.tmp.npz')
        np.savez(tmp, speeds=speeds, samples=samples, channels=np.array(rig.channels))
        tmp.replace(path)
    return speeds, samples, tuple(rig.channels)


def feed(pipe: MonitoringPipeline, stream) -> list:
    """A rig stream (:func:`rig_stream`) into the pipeline, as the sensor node publishes it
    (0.1 s blocks, the speed at the middle of each block); stamps count from the first sample
    fed."""
    speeds, samples, channels = stream
    windows = []
    for i in range(len(speeds)):
        stamp = i * BLOCK / FS
        block = SampleBlock(stamp, FS, i, float(speeds[i]), channels, samples[i])
        pipe.add_speed(stamp + 0.5 * BLOCK / FS, float(speeds[i]))
        windows += pipe.add_vibration(block)
    return windows


def _named(status) -> str:
    member = dict(status.values).get('likely_member', '')
    return member if member in CLASSES else ''


def phase_of(case: Case, start_s: float, end_s: float) -> str:
    """The operating phase of a window of the labelled run (for the false-alarm split):
    ``steady``; ``ramp`` / ``after ramp`` (the ramp ends at 8 s); ``before step``,
    ``across step`` (the window holds the load step at 8 s), ``after step``."""
    if case.variant == 'ramp':
        return 'ramp' if start_s < STEP_S else 'after ramp'
    if case.variant == 'load step':
        if end_s <= STEP_S:
            return 'before step'
        return 'across step' if start_s < STEP_S else 'after step'
    return 'steady'


def eval_config(**overrides) -> PipelineConfig:
    """The pipeline's defaults with the rig's declared machine class (:data:`RIG_CLASS`)."""
    return PipelineConfig(**{**RIG_CLASS, **overrides})


def case_streams(case: Case, cache: Path | None = None) -> tuple:
    """The case's two rig streams (:func:`rig_stream`): its healthy baseline run (20 s at
    the final speed) and its labelled run (45 s: the variant's ramp or load step, the fault
    from the onset)."""
    gearset = load_gearset('dong2021')
    base_profile = f'constant:{case.speed_rpm:g}'
    baseline = rig_stream(
        gearset,
        base_profile,
        '',
        2 * case.seed_offset + 1,
        conditions(case, False),
        BASELINE_S,
        cache,
    )
    profile = (
        f'ramp:{0.8 * case.speed_rpm:g}:{case.speed_rpm:g}:{STEP_S + SETTLE_S:g}'
        if case.variant == 'ramp'
        else base_profile
    )
    fault = f'{case.member}:{case.severity:g}@{ONSET_S + SETTLE_S:g}' if case.member else ''
    labelled = rig_stream(
        gearset,
        profile,
        fault,
        2 * case.seed_offset + 2,
        conditions(case, case.variant == 'load step'),
        RUN_S,
        cache,
    )
    return baseline, labelled


def analyse_case(
    case: Case,
    cache: Path | None = None,
    config: PipelineConfig | None = None,
    streams: tuple | None = None,
):
    """Learn the baseline on the case's healthy baseline run, freeze it, and analyse the
    labelled run: ``(pipeline, windows)`` (the labelled run's
    :class:`~planetary_monitor.monitoring.pipeline.WindowResult`), or ``(None, [])`` when the
    baseline run completed no bin. ``streams``: the case's :func:`case_streams` when the
    caller already has them (they are then not read or made again)."""
    gearset = load_gearset('dong2021')
    config = config or eval_config()
    baseline_run, labelled_run = streams or case_streams(case, cache)
    learn = MonitoringPipeline(gearset, config)
    feed(learn, baseline_run)
    if not any(b.learned for b in learn.baseline.bins.values()):
        return None, []
    baseline = Baseline.from_dict(learn.baseline.to_dict())
    pipe = MonitoringPipeline(gearset, config, baseline)
    return pipe, feed(pipe, labelled_run)


#: Bands [Hz] of :func:`noise_levels` (1 kHz each up to the Nyquist frequency).
NOISE_BANDS_HZ = tuple((lo, min(lo + 1000.0, 0.5 * FS)) for lo in range(0, int(0.5 * FS), 1000))


def noise_levels(case: Case, cache: Path | None = None) -> list[float]:
    """The noise floor of the case's labelled run against its baseline run's [dB], per band
    of :data:`NOISE_BANDS_HZ`, then over ``0 .. f_s / 2``.

    The labelled run is taken from ``STEP_S`` (the ramp's end, the load step) to the onset
    ``ONSET_S``: the final speed, no fault, what its baseline run was learned on. In each
    band the floor is the median of the record's periodogram bins (the estimator of
    ``dsp.tsa.white_noise_variance``: the gears' lines and narrow bands hold far fewer than
    half of the bins); the figure is ``10 log10(median_labelled / median_baseline)``, the
    periodograms normalised by their record lengths. Where the rig's broadband noise
    dominates the floor (its SNR low enough, the vibration unchanged: after a ramp to the
    baseline's speed) it is the change of that noise; after a load step, which raises the
    vibration's own broadband part, it is not the noise alone.
    """
    baseline_run, labelled_run = case_streams(case, cache)
    first, last = (int(round(t * FS / BLOCK)) for t in (STEP_S, ONSET_S))
    records = (baseline_run[1][:, 0, :].ravel(), labelled_run[1][first:last, 0, :].ravel())
    medians = []
    for x in records:
        power = np.abs(np.fft.rfft(x - x.mean())) ** 2 / x.size
        f = np.fft.rfftfreq(x.size, 1.0 / FS)
        bands = NOISE_BANDS_HZ + ((0.0, 0.5 * FS),)
        medians.append([float(np.median(power[(f > lo) & (f < hi)])) for lo, hi in bands])
    return [10.0 * math.log10(now / ref) for ref, now in zip(*medians)]


def print_noise_levels(cases: list[Case], workers: int, cache: Path | None) -> None:
    """The ``--noise-levels`` table (:func:`noise_levels` per case)."""
    levels = map_cases(functools.partial(noise_levels, cache=cache), cases, workers)
    print(
        'noise floor (median periodogram level) of the labelled run after the ramp or load '
        "step, before the onset, over its baseline run's [dB]"
    )
    heads = [f'{lo / 1000:g}-{hi / 1000:g}kHz' for lo, hi in NOISE_BANDS_HZ] + ['all']
    print('case class    sev   rpm    snr_dB variant    ' + ' '.join(f'{h:>10}' for h in heads))
    for c, row in zip(cases, levels):
        print(
            f'{c.index:<4} {c.label:<8} {c.severity:<5g} {c.speed_rpm:<6g} {c.snr_db:<6g} '
            f'{c.variant:<10} ' + ' '.join(f'{v:>+10.1f}' for v in row)
        )


#: Members whose fault-lattice rise the gear condition check reports
#: (``<member>_lattice_rise_db``), in the columns of :func:`lattice_case`'s ``rises``.
LATTICE_MEMBERS = CLASSES
#: ``--lattice-integration``: spans of the healthy windows' sliding means [s]: at most
#: ``WITHIN_S`` long (what D allows after the onset), stepped by ``INTEGRATION_STRIDE_S``,
#: kept when at least ``INTEGRATION_MIN_S`` long (a faulty run has 15 s before its onset).
INTEGRATION_STRIDE_S = 5.0
INTEGRATION_MIN_S = 10.0


def span_means(
    ends_s: np.ndarray,
    rises_db: np.ndarray,
    start_s: float,
    stop_s: float,
    length_s: float = WITHIN_S,
    stride_s: float = INTEGRATION_STRIDE_S,
    min_s: float = INTEGRATION_MIN_S,
) -> tuple[np.ndarray, np.ndarray]:
    r"""Means of each member's per-window rise over sliding spans of window end times.

    Span ``k`` holds the windows whose end lies in ``(a_k, b_k]``, with
    ``a_k = start_s + k stride_s`` and ``b_k = min(a_k + length_s, stop_s)``; spans are
    taken while ``b_k - a_k >= min_s``. In each span, member ``j``'s mean is

    .. math:: \bar r_{kj} = \frac{1}{|W_{kj}|} \sum_{i \in W_{kj}} r_{ij},

    ``W_kj`` the windows of the span whose ``r_ij`` is finite (a window without lattice
    evidence adds nothing); NaN when there is none. Spans that hold no window are dropped.

    Parameters
    ----------
    ends_s : array_like, shape (n,)
        End time of each window [s].
    rises_db : array_like, shape (n, m)
        Each window's rise of each member [dB]; NaN where the window has none.
    start_s, stop_s : float
        The stretch the spans lie in [s] (``(start_s, stop_s]`` of end times).
    length_s, stride_s, min_s : float
        Longest span, step between span starts, shortest span kept [s].

    Returns
    -------
    spans : ndarray, shape (k, 2)
        ``(a_k, b_k)`` of every span kept [s].
    means : ndarray, shape (k, m)
        ``\bar r_kj`` [dB].
    """
    ends = np.asarray(ends_s, dtype=float)
    rises = np.asarray(rises_db, dtype=float).reshape(ends.size, -1)
    if not (length_s > 0 and stride_s > 0 and 0 < min_s <= length_s):
        raise ValueError(
            f'span_means: need 0 < min_s <= length_s and stride_s > 0, got length_s '
            f'{length_s!r}, stride_s {stride_s!r}, min_s {min_s!r}'
        )
    spans, means = [], []
    k = 0
    while True:
        a = start_s + k * stride_s
        b = min(a + length_s, stop_s)
        if b - a < min_s - 1e-9:
            break
        k += 1
        sel = rises[(ends > a) & (ends <= b)]
        if not sel.shape[0]:
            continue
        finite = np.isfinite(sel)
        count = finite.sum(axis=0)
        total = np.where(finite, sel, 0.0).sum(axis=0)
        with np.errstate(invalid='ignore', divide='ignore'):
            means.append(np.where(count > 0, total / np.maximum(count, 1), np.nan))
        spans.append((a, b))
    m = rises.shape[1]
    return np.array(spans, dtype=float).reshape(-1, 2), np.array(means).reshape(-1, m)


def max_over_members(rises_db: np.ndarray) -> np.ndarray:
    """Per row, the largest finite member value [dB]; rows with none are dropped."""
    rises = np.atleast_2d(np.asarray(rises_db, dtype=float))
    keep = np.isfinite(rises).any(axis=1)
    return np.nanmax(rises[keep], axis=1) if keep.any() else np.empty(0)


def spread(values) -> tuple[float, float, float]:
    """``(median, 99th percentile, max)`` of the finite values (NaN each when none)."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if not x.size:
        return math.nan, math.nan, math.nan
    return float(np.median(x)), float(np.percentile(x, 99)), float(x.max())


def lattice_case(case: Case, cache: Path | None = None) -> dict:
    """One case for ``--lattice-integration``: :func:`analyse_case`, detected or not
    (:func:`score`), and of every window compared with the baseline (the windows that
    :func:`score` counts) its end [s] and the gear condition's ``<member>_lattice_rise_db``
    of each of :data:`LATTICE_MEMBERS` [dB] (NaN where the window has none)."""
    _, windows = analyse_case(case, cache)
    scored = score(case, windows)
    ends, rises = [], []
    for w in windows:
        if w.window is None or w.window.baseline is None:
            continue
        levels = {short_name(s.name): s for s in w.statuses}
        gear = levels['gear condition'].values_dict() if 'gear condition' in levels else {}
        ends.append(w.end_s)
        rises.append([float(gear.get(f'{m}_lattice_rise_db', math.nan)) for m in LATTICE_MEMBERS])
    return {
        'case': case,
        'detected': scored['detected'],
        'ends': np.array(ends, dtype=float),
        'rises': np.array(rises, dtype=float).reshape(-1, len(LATTICE_MEMBERS)),
    }


def lattice_integration_lines(results: list[dict]) -> list[str]:
    """The ``--lattice-integration`` lines from :func:`lattice_case` results: the healthy
    windows' per-window rise and sliding means (:func:`span_means`, max over members), the
    30 s mean after the onset of every faulty case of severity >= 0.1, and last
    ``lattice_integration healthy_p99_db X healthy_max_db Y misses_above_healthy_max K of M``
    (K: missed cases whose 30 s mean, max over members, exceeds Y, the largest healthy
    sliding mean)."""
    per_window, means, full = [], [], []
    healthy_runs = 0
    for r in results:
        c = r['case']
        stop = ONSET_S if c.member else RUN_S
        keep = r['ends'] <= stop
        if not keep.any():
            continue
        healthy_runs += 1
        per_window.append(max_over_members(r['rises'][keep]))
        spans, m = span_means(r['ends'][keep], r['rises'][keep], 0.0, stop)
        top = max_over_members(m)
        rows = np.isfinite(m).any(axis=1)
        means.append(top)
        full.append(top[(spans[rows, 1] - spans[rows, 0]) >= WITHIN_S - 1e-9])
    per_window = np.concatenate(per_window) if per_window else np.empty(0)
    means = np.concatenate(means) if means else np.empty(0)
    full = np.concatenate(full) if full else np.empty(0)

    def fmt(x):
        med, p99, top = spread(x)
        return f'{x.size} values: median {med:.2f} dB, 99th percentile {p99:.2f}, max {top:.2f}'

    names = ', '.join(f'{m}_lattice_rise_db' for m in LATTICE_MEMBERS)
    lines = [
        f"lattice integration: the gear condition's fault-lattice rises ({names}) of the "
        'windows compared with the frozen baseline',
        f'healthy windows (healthy runs; faulty runs before the onset at {ONSET_S:g} s), '
        f'{healthy_runs} runs',
        f'  per window, max over members: {fmt(per_window)}',
        f'  sliding means over spans (a, a + {WITHIN_S:g} s] of window ends, a every '
        f'{INTEGRATION_STRIDE_S:g} s from 0, cut at the run end or onset, spans >= '
        f'{INTEGRATION_MIN_S:g} s; each member its mean, max over members: {fmt(means)}',
        f'  of those, the full {WITHIN_S:g} s spans (healthy runs only): {fmt(full)}',
        '',
        f'faulty cases, severity >= 0.1: means over the windows ending in ({ONSET_S:g}, '
        f'{ONSET_S + WITHIN_S:g}] s (the {WITHIN_S:g} s after the onset that D allows)',
        'case class    sev   rpm    snr_dB variant    detected windows own_mean_db max_mean_db',
    ]
    healthy_max = spread(means)[2]
    missed = above = 0
    for r in results:
        c = r['case']
        if not c.member or c.severity < 0.1:
            continue
        spans, m = span_means(
            r['ends'], r['rises'], ONSET_S, ONSET_S + WITHIN_S, WITHIN_S, WITHIN_S, WITHIN_S
        )
        n = int(np.sum((r['ends'] > ONSET_S) & (r['ends'] <= ONSET_S + WITHIN_S)))
        own = m[0, LATTICE_MEMBERS.index(c.member)] if m.shape[0] else math.nan
        top = max_over_members(m)
        top = float(top[0]) if top.size else math.nan
        if not r['detected']:
            missed += 1
            above += int(top > healthy_max)
        lines.append(
            f'{c.index:<4} {c.label:<8} {c.severity:<5g} {c.speed_rpm:<6g} {c.snr_db:<6g} '
            f'{c.variant:<10} {"yes" if r["detected"] else "no":<8} {n:<7} {own:<+11.2f} '
            f'{top:+.2f}'
        )
    p99 = spread(means)[1]
    lines.append(
        f'lattice_integration healthy_p99_db {p99:.2f} healthy_max_db {healthy_max:.2f} '
        f'misses_above_healthy_max {above} of {missed}'
    )
    return lines


def print_lattice_integration(cases: list[Case], workers: int, cache: Path | None) -> None:
    """The ``--lattice-integration`` report (:func:`lattice_integration_lines`)."""
    results = map_cases(functools.partial(lattice_case, cache=cache), cases, workers)
    for line in lattice_integration_lines(results):
        print(line)


def score(case: Case, windows) -> dict:
    """Detection, delay, member named and the healthy windows' alarms of one labelled run
    (``windows``: its WindowResults, published statuses)."""
    if not windows:
        return {
            'case': case,
            'detected': False,
            'delay_s': None,
            'named': 'no baseline',
            'healthy_windows': 0,
            'healthy_alarms': 0,
            'healthy_records': [],
        }
    healthy_windows = healthy_alarms = 0
    lattice_rises: list[float] = []
    graded_rises: dict[str, list[float]] = {k: [] for k in GRADED_LATTICE_KEYS}
    records = []
    first_alarm = None
    named = ''
    for w in windows:
        levels = {short_name(s.name): s for s in w.statuses}
        raw = {short_name(s.name): s for s in w.raw_statuses}
        alarmed = any(
            levels[n].level in (Level.WARN, Level.ERROR) for n in CONDITION_CHECKS if n in levels
        )
        before_onset = not case.member or w.end_s <= ONSET_S
        if before_onset:
            if w.window is not None and w.window.baseline is not None:
                healthy_windows += 1
                healthy_alarms += int(alarmed)
                gear = levels['gear condition'].values_dict()
                lattice_rises += [float(gear[k]) for k in LATTICE_RISE_KEYS if k in gear]
                for k in GRADED_LATTICE_KEYS:
                    if k in gear:
                        graded_rises[k].append(float(gear[k]))
                records.append(
                    (
                        phase_of(case, w.start_s, w.end_s),
                        case.snr_db,
                        tuple(n for n in CONDITION_CHECKS if levels[n].level in ALARM_LEVELS),
                        tuple(n for n in CONDITION_CHECKS if raw[n].level in ALARM_LEVELS),
                    )
                )
            continue
        if w.end_s > ONSET_S + WITHIN_S:
            continue
        if alarmed and first_alarm is None:
            first_alarm = w.end_s - ONSET_S
        if alarmed and not named:
            for n in NAMING_CHECKS:
                if levels[n].level in (Level.WARN, Level.ERROR) and _named(levels[n]):
                    named = _named(levels[n])
                    break
            if not named:
                named = 'unlocalised'
    return {
        'case': case,
        'detected': first_alarm is not None,
        'delay_s': first_alarm,
        'named': named,
        'healthy_windows': healthy_windows,
        'healthy_alarms': healthy_alarms,
        'lattice_rises': lattice_rises,
        'graded_lattice_rises': graded_rises,
        'healthy_records': records,
    }


def run_case(case: Case, cache: Path | None = None, streams: tuple | None = None) -> dict:
    """:func:`analyse_case` and :func:`score` of one case under the default parameters
    (``streams``: the case's :func:`case_streams`, when the caller already has them)."""
    _, windows = analyse_case(case, cache, streams=streams)
    return score(case, windows)


def false_alarm_split(results: list[dict]) -> list[str]:
    """Which check alarms on healthy windows, per operating phase and per SNR: published
    (alarm-filtered) and raw (per-window) counts, ``alarmed/compared``."""
    recs = [r for res in results for r in res['healthy_records']]
    if not recs:
        return ['false-alarm split: no healthy window compared']
    phases = sorted({r[0] for r in recs})
    snrs = sorted({r[1] for r in recs})
    head = f'{"check":<19}' + ''.join(f'{p:>13}' for p in phases)
    head += ''.join(f'{f"{s:g} dB":>10}' for s in snrs) + f'{"raw all":>11}'
    lines = ['false alarms on healthy windows (published level; alarmed/compared)', head]
    for n in CONDITION_CHECKS + ('any',):

        def hit(r, n=n):
            return bool(r[2]) if n == 'any' else n in r[2]

        row = f'{n:<19}'
        for p in phases:
            sel = [r for r in recs if r[0] == p]
            row += f'{f"{sum(map(hit, sel))}/{len(sel)}":>13}'
        for s in snrs:
            sel = [r for r in recs if r[1] == s]
            row += f'{f"{sum(map(hit, sel))}/{len(sel)}":>10}'
        raw = sum(bool(r[3]) if n == 'any' else n in r[3] for r in recs)
        row += f'{f"{raw}/{len(recs)}":>11}'
        lines.append(row)
    return lines


#: The SpectraQuest recordings' four accelerometers (data/gfd/README.md), each analysed.
GFD_CHANNELS = ('a1', 'a2', 'a3', 'a4')
#: The members of the gear set ``spectraquest_gfd`` as its checks name them.
GFD_MEMBERS = "'pinion' = the 32-tooth pinion on the input (f0) shaft, 'gear' = the 80-tooth gear"


def _gfd_alarms(window) -> list[str]:
    levels = {short_name(s.name): s for s in window.statuses}
    return [
        n for n in CONDITION_CHECKS if n in levels and levels[n].level in (Level.WARN, Level.ERROR)
    ]


def learning_and_held_out(windows: list) -> tuple[list, list]:
    """The learning windows of a recording and its held-out ones.

    Learning: the stationary windows (``window.steady``) before the first window compared
    with the baseline (its ``vibration level`` status carries ``baseline_rms``); a window
    the stationarity gate pauses is not learned from, during the learning or after it.
    Held out: the windows that start at or after both the end of the last learning window
    and the first compared window (they share no sample with what was learned), paused or
    not.

    Parameters
    ----------
    windows : list of WindowResult
        The recording's windows, in time order (``MonitoringPipeline`` results).
    """

    def compared(w) -> bool:
        levels = {short_name(s.name): s for s in w.statuses}
        return 'baseline_rms' in dict(levels['vibration level'].values)

    first = min((w.start_s for w in windows if compared(w)), default=math.inf)
    learning = [w for w in windows if w.start_s < first and w.window.steady]
    until = max((w.end_s for w in learning), default=-math.inf)
    return learning, [w for w in windows if w.start_s >= max(until, first)]


def gfd_channel(channel: str) -> dict:
    """One channel of the SpectraQuest pair, held out (see the module docstring).

    The rig's own configuration comes with the bags (their gearbox description: gear set
    ``spectraquest_gfd``, windows of 16 input revolutions; every threshold at its default).
    The pipeline learns its baseline on the first ``baseline_windows`` stationary windows of
    the healthy recording; the healthy windows that share no sample with those are the
    held-out ones whose alarms are false alarms (:func:`learning_and_held_out`); the
    broken-tooth recording is analysed against the frozen baseline.
    """
    from planetary_monitor.io.bag_io import open_bag  # noqa: PLC0415
    from planetary_monitor.monitoring.offline import analyze_bag  # noqa: PLC0415

    bags = REPO / 'bags'
    with open_bag(bags / 'gfd_healthy') as reader:
        description = reader.description()
    gearset = description.gearset()
    config = PipelineConfig(**{**dict(description.pipeline), 'channel': channel})
    opts = dict(keep_signal=False, keep_spectra=False)
    healthy = analyze_bag(bags / 'gfd_healthy', gearset, config, **opts)
    t0 = healthy.windows[0].start_s
    learning, held = learning_and_held_out(healthy.windows)
    learned_until = max(w.end_s for w in learning) if learning else t0
    out = {
        'channel': channel,
        'config': config,
        'learning': len(learning),
        'learned_s': learned_until - t0,
        'held': {w.start_s: bool(_gfd_alarms(w)) for w in held},
        'broken': {},
        'checks': {},
        'named': {},
        'severity_velocity': [
            float(dict(s.values)['velocity_rms_mm_s'])
            for w in held
            for s in w.statuses
            if short_name(s.name) == 'vibration severity' and 'velocity_rms_mm_s' in dict(s.values)
        ],
    }
    if healthy.baseline is None or not any(b.learned for b in healthy.baseline.bins.values()):
        return out
    frozen = Baseline.from_dict(healthy.baseline.to_dict())
    broken = analyze_bag(bags / 'gfd_broken_tooth', gearset, config, frozen, **opts)
    out['evidence'] = {}
    for w in broken.windows:
        hits = _gfd_alarms(w)
        out['broken'][w.start_s] = bool(hits)
        levels = {short_name(s.name): s for s in w.statuses}
        _gfd_evidence(levels, GFD_EVIDENCE, out['evidence'])
        for n in hits:
            out['checks'][n] = out['checks'].get(n, 0) + 1
            if n in NAMING_CHECKS:
                key = f'{n}: {_gfd_named(levels[n])}'
                out['named'][key] = out['named'].get(key, 0) + 1
    # the recordings carry a nominal speed only (no tachometer): the shaft averages again
    # with the mesh phase tracked on the mesh line, baseline and all
    tracked = dataclasses.replace(config, tsa_reference='mesh_line')
    healthy = analyze_bag(bags / 'gfd_healthy', gearset, tracked, **opts)
    frozen = Baseline.from_dict(healthy.baseline.to_dict())
    for w in analyze_bag(bags / 'gfd_broken_tooth', gearset, tracked, frozen, **opts).windows:
        levels = {short_name(s.name): s for s in w.statuses}
        _gfd_evidence(levels, GFD_TRACKED_EVIDENCE, out['evidence'])
    return out


def _gfd_evidence(levels: dict, spec: dict, into: dict) -> None:
    """Append to ``into[key]`` every finite status value ``spec[key] = (check, value)`` of one
    window's statuses ``levels`` (by check name)."""
    for key, (check, value) in spec.items():
        v = dict(levels[check].values).get(value)
        if v is not None and math.isfinite(float(v)):
            into.setdefault(key, []).append(float(v))


#: What the broken-tooth windows show, per channel (the medians are printed): the sideband
#: bands' rise over the baseline (the level's) and out of the window's floor too (the
#: naming's), the rise of each shaft average's FM4 with the mesh phase from the bags' speed;
#: then (``GFD_TRACKED_EVIDENCE``) that rise with the phase tracked on the mesh line.
GFD_EVIDENCE = {
    f'{label} {m}': (check, f'{m}_{value}')
    for label, check, value in (
        ('sideband rise', 'sideband fault', 'rise_db'),
        ('out of the floor', 'sideband fault', 'line_rise_db'),
        ('FM4 rise', 'gear condition', 'fm4_rise_db'),
    )
    for m in ('pinion', 'gear')
}
GFD_TRACKED_EVIDENCE = {
    f'FM4 rise, mesh-line phase {m}': ('gear condition', f'{m}_fm4_rise_db')
    for m in ('pinion', 'gear')
}


def _gfd_named(status) -> str:
    member = dict(status.values).get('likely_member', '')
    return member if member in ('pinion', 'gear') else 'unlocalised'


def _any_channel(per_channel: list[dict]) -> list[bool]:
    starts = sorted({t for d in per_channel for t in d})
    return [any(d.get(t, False) for d in per_channel) for t in starts]


def _counts(counts: dict) -> str:
    return ', '.join(f'{k} {v}' for k, v in sorted(counts.items())) or '-'


def gfd_lines(workers: int = 2) -> list[str]:
    """The SpectraQuest lines: one per channel and one for the four together (a window is
    alarmed when any channel's is), then what the member names mean."""
    with multiprocessing.get_context('fork').Pool(workers) as pool:
        runs = pool.map(gfd_channel, GFD_CHANNELS, chunksize=1)
    first = runs[0]
    lines = [
        f'SpectraQuest GFD pair (real data, {first["config"].window_revs:g}-revolution windows, '
        f'default thresholds): baseline from the first {first["config"].baseline_windows} '
        'stationary healthy windows ('
        + ', '.join(f'{r["channel"]} 0-{r["learned_s"]:.2f} s' for r in runs)
        + '), false alarms on the healthy windows after them',
        'channel held_out false_alarms broken alarmed checks (windows) / member named',
    ]
    for r in runs:
        lines.append(
            f'{r["channel"]:<7} {len(r["held"]):<8} {sum(r["held"].values()):<12} '
            f'{len(r["broken"]):<6} {sum(r["broken"].values()):<7} {_counts(r["checks"])} / '
            f'{_counts(r["named"])}'
        )
    # a window (by its start) alarmed on any channel that analysed it
    held = _any_channel([r['held'] for r in runs])
    broken = _any_channel([r['broken'] for r in runs])
    lines.append(f'{"any":<7} {len(held):<8} {sum(held):<12} {len(broken):<6} {sum(broken)}')
    velocity = ', '.join(
        f'{r["channel"]} {min(r["severity_velocity"]):.2g}-{max(r["severity_velocity"]):.2g}'
        if r['severity_velocity']
        else f'{r["channel"]} -'
        for r in runs
    )
    lines.append(
        'broken-tooth windows, medians [dB] (pinion, gear): sideband rise over the baseline, '
        "out of the window's floor too; shaft-average FM4 rise, phase from the speed and "
        'tracked on the mesh line'
    )
    for r in runs:
        evidence = r.get('evidence', {})
        lines.append(
            f'{r["channel"]:<7} '
            + '  '.join(
                f'{float(np.median(evidence[k])):+.1f}' if evidence.get(k) else '-'
                for k in (*GFD_EVIDENCE, *GFD_TRACKED_EVIDENCE)
            )
        )
    lines += [
        f'members: {GFD_MEMBERS} (0.4 f0); which one is broken is not documented with the '
        'data, so the name is reported, not scored',
        f'the first {first["config"].alarm_k - 1} broken windows cannot alarm yet (a level is '
        f'raised after {first["config"].alarm_k} of {first["config"].alarm_n} windows)',
        (
            'vibration severity not evaluated (severity_calibrated false: units and rate '
            'undocumented)'
            if not first['config'].severity_calibrated
            else 'vibration severity evaluated (the bags declare the channels calibrated)'
        )
        + f'; it read velocity RMS {velocity} (mm/s were the channels m/s^2) on the '
        'held-out healthy windows at the nominal rate',
    ]
    return lines


def confusion_lines(results: list[dict]) -> list[str]:
    """The localisation's confusion matrix over the faults that count in L (detected,
    severity >= 0.1): true member x member named; then L split by severity, SNR and
    variant (right / detected)."""
    counted = [
        r for r in results if r['case'].member and r['case'].severity >= 0.1 and r['detected']
    ]
    named = (*CLASSES, 'unlocalised')
    lines = ['localisation confusion (detected faults, severity >= 0.1; rows true, columns named)']
    lines.append('true     ' + ' '.join(f'{n:<11}' for n in named))
    for member in CLASSES:
        row = [r for r in counted if r['case'].member == member]
        cells = [
            sum((r['named'] if r['named'] in CLASSES else 'unlocalised') == n for r in row)
            for n in named
        ]
        lines.append(f'{member:<8} ' + ' '.join(f'{c:<11}' for c in cells))

    def split(title, key, keys):
        parts = []
        for k in keys:
            cell = [r for r in counted if key(r['case']) == k]
            right = sum(r['named'] == r['case'].member for r in cell)
            parts.append(
                f'{k:g}:{right}/{len(cell)}'
                if isinstance(k, float)
                else f'{k}:{right}/{len(cell)}'
            )
        lines.append(f'localisation by {title}: ' + '  '.join(parts))

    rises = np.abs([x for r in results for x in r.get('lattice_rises', [])])
    margin = PipelineConfig().lattice_margin_db
    if rises.size:
        lines.append(
            f'healthy windows: |lattice rise| of the planet and sun lines, {rises.size} values: '
            f'median {np.median(rises):.2f} dB, 99th percentile '
            f'{np.percentile(rises, 99):.2f} dB, max {rises.max():.2f} dB, '
            f'{int(np.sum(rises >= margin))} at or over lattice_margin_db ({margin:g} dB)'
        )
    for key in GRADED_LATTICE_KEYS:
        x = np.array([v for r in results for v in r.get('graded_lattice_rises', {}).get(key, [])])
        if x.size:
            lines.append(
                f'healthy windows: {key}, {x.size} values: median {np.median(x):+.2f} dB, '
                f'99th percentile {np.percentile(x, 99):+.2f} dB, max {x.max():+.2f} dB'
            )
    split('severity', lambda c: c.severity, [s for s in SEVERITIES if s >= 0.1])
    split('snr_dB', lambda c: c.snr_db, list(SNRS))
    split('variant', lambda c: c.variant, list(VARIANTS))
    return lines


def add_grid_arguments(ap: argparse.ArgumentParser) -> None:
    """The options that choose the labelled grid and how it runs, shared by the benchmarks
    built on it (``detection_eval.py``, ``fault_detectability.py``, ``coherent_lattice.py``):
    ``--split``, ``--seed-base`` (:func:`seed_base_of`), ``--runs-per-cell``, ``--workers``,
    ``--cache``.

    Parameters
    ----------
    ap : argparse.ArgumentParser
        The benchmark's parser.
    """
    ap.add_argument(
        '--split',
        choices=('dev', 'test'),
        default='dev',
        help='dev: the seeds the defaults were chosen on; test: held-out seeds',
    )
    ap.add_argument('--seed-base', type=int, help='seed base of the grid (overrides --split)')
    ap.add_argument('--runs-per-cell', type=int, default=4)
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument(
        '--cache',
        type=Path,
        help='keep the rig streams in this folder (re-scoring then skips the model: ~3x faster); '
        'report final figures from a run without it or with a fresh folder',
    )


def add_case_arguments(ap: argparse.ArgumentParser) -> None:
    """``--healthy-runs`` and ``--only``: how many healthy runs the grid holds and which of its
    cases run (:func:`grid_cases`).

    Parameters
    ----------
    ap : argparse.ArgumentParser
        The benchmark's parser.
    """
    ap.add_argument('--only', type=int, nargs='*', help='run only these case indices')
    ap.add_argument('--healthy-runs', type=int, default=16)


def grid_cases(args: argparse.Namespace, quick: bool = False) -> list[Case]:
    """The grid's cases that the options choose (:func:`add_grid_arguments`,
    :func:`add_case_arguments`): ``--quick`` takes 1 run per cell and 3 healthy runs.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.
    quick : bool
        1 run per cell and 3 healthy runs instead of ``--runs-per-cell`` and
        ``--healthy-runs``.
    """
    per_cell, healthy = (1, 3) if quick else (args.runs_per_cell, args.healthy_runs)
    cases = make_cases(per_cell, healthy, seed_base_of(args))
    return [c for c in cases if c.index in args.only] if args.only else cases


def map_cases(job, cases: list[Case], workers: int) -> list:
    """``job(case)`` of every case, in order, over ``workers`` forked processes.

    Parameters
    ----------
    job : callable
        One case to its result (picklable).
    cases : list of Case
        The cases.
    workers : int
        Worker processes.
    """
    with multiprocessing.get_context('fork').Pool(workers) as pool:
        return pool.map(job, cases, chunksize=1)


def seed_base_of(args: argparse.Namespace) -> int:
    """The grid's seed base from :func:`add_grid_arguments`' options: ``--seed-base``, else
    that of ``--split`` (:data:`DEV_SEEDS`, :data:`TEST_SEEDS`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.
    """
    if args.seed_base is not None:
        return args.seed_base
    return DEV_SEEDS if args.split == 'dev' else TEST_SEEDS


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_grid_arguments(ap)
    ap.add_argument('--quick', action='store_true', help='1 run per cell, 3 healthy runs')
    add_case_arguments(ap)
    ap.add_argument('--no-gfd', action='store_true', help='skip the SpectraQuest pair')
    ap.add_argument(
        '--noise-levels',
        action='store_true',
        help="print each run's broadband noise against its baseline run's, per band (no scoring)",
    )
    ap.add_argument(
        '--lattice-integration',
        action='store_true',
        help='print the fault-lattice rises integrated over up to 30 s, healthy windows against '
        'the 30 s after the onset of every faulty case (no scoring)',
    )
    args = ap.parse_args(argv)
    seed_base = seed_base_of(args)
    cases = grid_cases(args, quick=args.quick)
    if args.noise_levels:
        print_noise_levels(cases, args.workers, args.cache)
        return 0
    if args.lattice_integration:
        print_lattice_integration(cases, args.workers, args.cache)
        return 0
    t0 = time.perf_counter()
    results = map_cases(functools.partial(run_case, cache=args.cache), cases, args.workers)
    elapsed = time.perf_counter() - t0
    print('class    sev   rpm    snr_dB variant    detected delay_s named')
    for r in results:
        c = r['case']
        delay = f'{r["delay_s"]:.1f}' if r['delay_s'] is not None else '-'
        print(
            f'{c.label:<8} {c.severity:<5g} {c.speed_rpm:<6g} {c.snr_db:<6g} {c.variant:<10} '
            f'{"yes" if r["detected"] else "no":<8} {delay:<7} {r["named"] or "-"}'
        )
    print()
    print('class    severity runs detected median_delay_s member_right')
    for member in CLASSES:
        for sev in SEVERITIES:
            cell = [r for r in results if r['case'].member == member and r['case'].severity == sev]
            det = [r for r in cell if r['detected']]
            delays = [r['delay_s'] for r in det]
            right = sum(r['named'] == member for r in det)
            med = f'{float(np.median(delays)):.1f}' if delays else '-'
            print(
                f'{member:<8} {sev:<8g} {len(cell):<4} {len(det):<8} {med:<14} {right}/{len(det)}'
            )
    hw = sum(r['healthy_windows'] for r in results)
    ha = sum(r['healthy_alarms'] for r in results)
    healthy_runs = [r for r in results if not r['case'].member]
    print(
        f'healthy  -        {len(healthy_runs):<4} runs alarmed '
        f'{sum(r["healthy_alarms"] > 0 for r in healthy_runs)}; windows {hw}, alarmed {ha}'
    )
    print()
    for line in confusion_lines(results):
        print(line)
    print()
    for line in false_alarm_split(results):
        print(line)
    if not args.no_gfd:
        print()
        for line in gfd_lines(args.workers):
            print(line)
    faulty = [r for r in results if r['case'].member and r['case'].severity >= 0.1]
    detected = [r for r in faulty if r['detected']]
    d = len(detected) / len(faulty) if faulty else math.nan
    f = ha / hw if hw else math.nan
    loc = sum(r['named'] == r['case'].member for r in detected) / len(detected) if detected else 0
    t = float(np.median([r['delay_s'] for r in detected])) if detected else math.nan
    print()
    print(f'{len(results)} runs (seed base {seed_base}), {elapsed:.0f} s, {args.workers} workers')
    print(
        f'detection_rate {d:.3f} false_alarm_rate {f:.4f} localisation {loc:.3f} delay_s {t:.1f}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
