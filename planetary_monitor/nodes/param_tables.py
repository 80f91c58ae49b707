"""The parameter tables of the planetary_monitor nodes: one tuple of :class:`ParamSpec` per node.

The node modules declare their parameters from these tables
(:func:`~planetary_monitor.nodes.params.declare_parameters`), and
:mod:`~planetary_monitor.nodes.param_docs` generates the tables of ``docs/nodes.md`` from
them. The tables are data: this module imports no node module.

- :data:`SENSOR_PARAMS`: ``sensor_node`` (the source and its settings);
- :data:`SIMULATOR_PARAMS`: ``simulator_node``;
- :data:`COMPARISON_PARAMS`: ``spectral_comparison_node``, of which every field of
  :class:`~planetary_monitor.monitoring.config.PipelineConfig` (but :data:`NODE_SET_FIELDS`)
  is a parameter, described in :data:`PIPELINE_PARAM_DOCS`;
- :func:`bridge_specs` / :data:`BRIDGE_PARAMS`: ``opcua_bridge`` (and ``monitor``).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from scipy.signal import get_window

from planetary_monitor.monitoring.comparison import NODE_SET_FIELDS
from planetary_monitor.monitoring.config import DEFAULT_MAX_SPEED_RPM, PipelineConfig
from planetary_monitor.nodes.params import ParamSpec, non_negative, positive
from planetary_monitor.plant.opcua_server import DEFAULT_ENDPOINT
from planetary_monitor.sources import DAQ_DEVICES, SOURCE_KINDS, SourceError, parse_channels

__all__ = [
    'SENSOR_PARAMS',
    'SIMULATOR_PARAMS',
    'COMPARISON_PARAMS',
    'BRIDGE_PARAMS',
    'PIPELINE_PARAM_DOCS',
    'NODE_SET_FIELDS',
    'pipeline_specs',
    'bridge_specs',
    'gearset_specs',
    'input_joint_spec',
]


# --------------------------------------------------------------------------- shared specs
def gearset_specs() -> tuple[ParamSpec, ...]:
    """``gearset`` and ``gearset_overrides``, common to every node."""
    return (
        ParamSpec(
            'gearset',
            'dong2021',
            'gear-set file: a path or the name of a bundled set '
            '(dong2021, dong2021_consistent, lin_parker_1999)',
            read_only=True,
            check=lambda v: None if v.strip() else 'must not be empty',
        ),
        ParamSpec(
            'gearset_overrides',
            (),
            'gear-set overrides `dotted.key=value` (values read '
            'as YAML), e.g. `[meshes.sun_planet.backlash_m=5e-6, supports.sun.clearance_m=1e-5]`',
            kind='string_array',
            read_only=True,
        ),
    )


def input_joint_spec() -> ParamSpec:
    """``input_joint``, common to the nodes that publish or follow the input speed."""
    return ParamSpec(
        'input_joint',
        'input_shaft',
        'joint of `gearbox/input_speed` '
        '(sensor_msgs/JointState) whose velocity [rad/s] is the input speed',
        read_only=True,
        check=lambda v: None if v.strip() else 'must not be empty',
    )


# --------------------------------------------------------------------------- sensor_node
def _channel_names(names) -> str | None:
    try:
        parse_channels(tuple(names), 'channel names')
    except SourceError as exc:
        return str(exc).removeprefix('channel names: ')
    return None


SENSOR_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec(
        'source',
        'virtual_rig',
        'where the samples come from: `virtual_rig` (simulated '
        'rig), `file` (a recording replayed in real time), `daq` (DAQ hardware)',
        read_only=True,
        choices=SOURCE_KINDS,
    ),
    *gearset_specs(),
    input_joint_spec(),
    ParamSpec(
        'sample_rate_hz',
        25600.0,
        'sampling rate [Hz] of the virtual rig and the DAQ '
        '(a file source uses file_sample_rate_hz)',
        range=(1.0, 1.0e6),
        read_only=True,
    ),
    ParamSpec(
        'channels',
        ('accel_x', 'accel_y', 'accel_z'),
        'vibration channel names of the '
        'virtual rig and the DAQ (a file source uses file_channels)',
        kind='string_array',
        read_only=True,
        check=_channel_names,
        constraints='at least one; unique, no commas or edge spaces',
    ),
    ParamSpec(
        'block_rate_hz',
        10.0,
        'blocks published per second; a block holds round(sample rate / block_rate_hz) samples',
        range=(0.1, 1000.0),
        read_only=True,
    ),
    ParamSpec(
        'speed_rate_hz',
        0.0,
        'extra input-speed messages per second, stamped with the '
        'node clock (0 = only one with every block)',
        range=(0.0, 1000.0),
        read_only=True,
    ),
    # virtual rig
    ParamSpec(
        'profile',
        'constant:1500',
        'virtual rig speed profile [rpm]: `constant:RPM`, '
        '`ramp:FROM:TO:SECONDS`, `steps:RPM@START_S,RPM@START_S,...`',
        read_only=True,
    ),
    ParamSpec(
        'noise_m_s2',
        0.05,
        'virtual rig / fake DAQ sensor noise, standard deviation [m/s^2]',
        range=(0.0, 1.0e3),
        read_only=True,
    ),
    ParamSpec(
        'fault',
        '',
        'virtual rig seeded fault `member:severity@start_s` (member sun, '
        "planet or ring; severity 0..1), several separated by commas; '' = healthy",
        read_only=True,
    ),
    ParamSpec(
        'seed', 0, 'virtual rig / fake DAQ random seed', range=(0, 2**31 - 1), read_only=True
    ),
    ParamSpec(
        'rig_conditions',
        '',
        'virtual rig realism, `key=value` pairs separated by commas (rig_seed, housing_modes, '
        'snr_db, snr_reference_rpm, line_hz, line_m_s2, unbalance_m_s2, bearing_order, '
        'bearing_m_s2, '
        'speed_jitter, load_steps=F@T;F@T, gain_drift_per_h; see RigConditions in '
        "sources/rig_parts.py); '' = clean",
        read_only=True,
    ),
    # file
    ParamSpec(
        'file_path',
        '',
        'recording to replay (source file): .csv, .txt, .npy, .npz, .wav or .mat',
        read_only=True,
    ),
    ParamSpec(
        'file_sample_rate_hz',
        0.0,
        'sampling rate of the recording [Hz]; 0 = from the '
        'file (WAV, a MAT rate variable, a CSV time column)',
        range=(0.0, 1.0e6),
        read_only=True,
    ),
    ParamSpec(
        'file_speed_rpm',
        0.0,
        'input speed of the recording [rpm]; 0 = unknown (or '
        'from a CSV speed_rpm / speed_rad_s column)',
        range=(0.0, 1.0e5),
        read_only=True,
    ),
    ParamSpec(
        'file_channels',
        (),
        'channel names of the recording; empty = the CSV header names, else ch0, ch1, ...',
        kind='string_array',
        read_only=True,
        check=lambda v: _channel_names(v) if v else None,
    ),
    ParamSpec(
        'file_loop',
        True,
        'replay the recording in a loop (else publishing stops at its end)',
        read_only=True,
    ),
    ParamSpec(
        'file_scale',
        1.0,
        'factor from file units to m/s^2 (WAV integer PCM is first scaled to [-1, 1))',
        read_only=True,
        check=lambda v: None if math.isfinite(v) and v != 0 else 'must be non-zero',
    ),
    ParamSpec(
        'file_variable',
        '',
        "array to use in a MAT or NPZ file ('' = the only one)",
        read_only=True,
    ),
    # DAQ
    ParamSpec(
        'daq_device',
        'fake',
        'DAQ driver: `fake` (synthetic mesh tones, for tests) or '
        '`sounddevice` (sound card / audio interface; optional package)',
        read_only=True,
        choices=DAQ_DEVICES,
    ),
    ParamSpec(
        'daq_device_name',
        '',
        "sounddevice input device (name or index; '' = default)",
        read_only=True,
    ),
    ParamSpec(
        'daq_scale', 1.0, 'sounddevice: m/s^2 per full-scale unit', read_only=True, check=positive
    ),
    ParamSpec(
        'daq_speed_rpm',
        0.0,
        'input speed [rpm] reported with DAQ data (no tachometer input); 0 = unknown',
        range=(0.0, 1.0e5),
        read_only=True,
    ),
    ParamSpec(
        'daq_fake_rpm',
        0.0,
        'fake DAQ: the speed [rpm] whose mesh harmonics it '
        'generates (1, 2, 3 f_m at 1, 0.5, 0.25 m/s^2); 0 = daq_speed_rpm',
        range=(0.0, 1.0e5),
        read_only=True,
    ),
    ParamSpec(
        'daq_timeout_s',
        1.0,
        'longest wait for DAQ samples in one read [s]',
        range=(0.001, 60.0),
        read_only=True,
    ),
)


# --------------------------------------------------------------------------- simulator_node
SIMULATOR_PARAMS: tuple[ParamSpec, ...] = (
    *gearset_specs(),
    input_joint_spec(),
    ParamSpec(
        'sample_rate_hz',
        25600.0,
        'sampling rate of the predicted blocks [Hz]',
        range=(1.0, 1.0e6),
        read_only=True,
    ),
    ParamSpec(
        'publish_rate_hz',
        10.0,
        'predicted blocks per second; a block holds '
        'round(sample_rate_hz / publish_rate_hz) samples',
        range=(0.1, 1000.0),
        read_only=True,
    ),
    ParamSpec(
        'speed_tolerance_rpm',
        10.0,
        'the response is recomputed when the input speed '
        'moves more than this from the speed it was computed for; also the width of '
        'the cache bins [rpm]',
        range=(0.0, 1.0e4),
        check=positive,
    ),
    ParamSpec(
        'min_speed_rpm',
        60.0,
        'no response is computed below this input speed [rpm]',
        range=(0.0, 1.0e5),
    ),
    ParamSpec(
        'initial_speed_rpm',
        0.0,
        'compute a response for this speed at start-up, '
        'before any speed message (0 = wait for the speed)',
        range=(0.0, 1.0e5),
        read_only=True,
    ),
    ParamSpec(
        'cache_size',
        32,
        'responses kept (least recently used are dropped)',
        range=(1, 10000),
        read_only=True,
    ),
    ParamSpec(
        'samples_per_period',
        32,
        'samples of the computed response per mesh period '
        '(harmonics up to half of it are reproduced)',
        range=(4, 4096),
        read_only=True,
    ),
    ParamSpec(
        'transient_periods',
        150,
        'mesh periods integrated before the steady state is taken',
        range=(0, 100000),
        read_only=True,
    ),
    ParamSpec(
        'kept_periods',
        50,
        'mesh periods of steady state analysed (period detection)',
        range=(1, 100000),
        read_only=True,
    ),
    ParamSpec(
        'max_speed_rpm',
        DEFAULT_MAX_SPEED_RPM,
        'input speeds above this are implausible: rejected (the last good prediction is kept) '
        'and reported as an ERROR on the simulator status [rpm]',
        range=(1.0, 1.0e7),
    ),
    ParamSpec(
        'status_rate_hz',
        1.0,
        "the simulator's own status ('planetary_monitor: simulator') on /diagnostics per "
        'second (0 = none)',
        range=(0.0, 100.0),
        read_only=True,
    ),
    ParamSpec(
        'retry_after_s',
        30.0,
        'a speed bin whose computation failed is retried after this long [s]',
        range=(0.0, 1.0e5),
    ),
)


# ---------------------------------------------------------------- spectral_comparison_node
def _window_ok(name: str) -> str | None:
    try:
        get_window(name, 16)
    except (ValueError, TypeError) as exc:
        return f'is not a scipy.signal window ({exc})'
    return None


# name: (meaning, read_only, range, check)
PIPELINE_PARAM_DOCS: dict[str, tuple[str, bool, tuple[float, float] | None, Any]] = {
    'hardware_id': (
        '`hardware_id` of every published DiagnosticStatus (the monitored gearbox); '
        "when not given or '', the node namespace (`rig2` in `/rig2`; `planetary_gearbox` at "
        'the root)',
        True,
        None,
        None,
    ),
    'channel': ("vibration channel analysed ('' = the first of the block)", True, None, None),
    'window_s': ('analysis window length [s]', True, None, positive),
    'window_revs': (
        'analysis window length in input-shaft revolutions (0 = use window_s); '
        'keeps the order resolution constant across speeds',
        True,
        None,
        non_negative,
    ),
    'overlap': ('overlap of successive windows, 0 <= overlap < 1', True, (0.0, 0.99), None),
    'window_function': (
        'spectral window (any scipy.signal.get_window name)',
        True,
        None,
        _window_ok,
    ),
    'averages': ('Welch segments per window (50 % overlap)', True, (1, 1000), None),
    'n_harmonics': ('mesh harmonics examined', True, (1, 100), None),
    'n_sidebands': ('sidebands per side and harmonic', True, (1, 100), None),
    'speed_tolerance': (
        'relative deviation of the measured from the expected mesh frequency '
        'for WARN (ERROR at 3x)',
        False,
        (0.0, 1.0),
        positive,
    ),
    'speed_search_fraction': (
        'search band for the measured mesh frequency, relative to f_m',
        False,
        (0.0, 1.0),
        positive,
    ),
    'order_tracking_threshold': (
        'relative speed variation in a window above which the spectrum is order-tracked',
        False,
        (0.0, 10.0),
        positive,
    ),
    'min_snr_db': (
        'a spectral line is present this far above the noise floor [dB]',
        False,
        (0.0, 200.0),
        None,
    ),
    'predicted_line_fraction': (
        'predicted lines weaker than this fraction of the strongest are ignored',
        False,
        (0.0, 1.0),
        positive,
    ),
    'sideband_warn_db': (
        'floor of the WARN limit of the sideband rise and the mesh-share change over the '
        'baseline (limit max(floor, warn_z sigma)) [dB]',
        False,
        None,
        None,
    ),
    'sideband_error_db': (
        'floor of the ERROR limit of the sideband rise and mesh-share change [dB] (>= warn)',
        False,
        None,
        None,
    ),
    'level_warn_db': (
        'floor of the WARN limit of the RMS rise over the baseline [dB]',
        False,
        None,
        None,
    ),
    'level_error_db': (
        'floor of the ERROR limit of the RMS rise over the baseline [dB] (>= warn)',
        False,
        None,
        None,
    ),
    'baseline_windows': ('healthy windows learned per speed bin', True, (1, 100000), None),
    'baseline_speed_bin_rpm': ('width of a baseline speed bin [rpm]', True, None, positive),
    'stale_after_s': (
        'an input is STALE after this long without a message [s]',
        False,
        None,
        positive,
    ),
    'stamp_tolerance_s': (
        "block continuity: a block's stamp this far off where the stream's last block ended "
        "is still continuous (the stamps' jitter: raise it above a DAQ's, e.g. a USB DAQ "
        'stamped by an NTP-disciplined host clock); beyond it a timestamp jump, the buffer '
        "restarts [s]; under half a block's duration (else a data-quality event)",
        True,
        (0.0, 1.0),
        None,
    ),
    'sample_rate_tolerance': (
        "block continuity: a reported sample rate this far (relative) off the last block's "
        'is still the same stream (an estimated rate); beyond it a sample-rate change, the '
        'buffer restarts',
        True,
        (0.0, 1.0),
        None,
    ),
    'max_reorder': (
        'block continuity: a sequence number at most this many blocks behind the highest '
        "received is a duplicate or late block (dropped); further back, the publisher's "
        'counter restarted',
        True,
        (0, 100000),
        None,
    ),
    'full_scale': (
        'sensor full scale for clipping detection [m/s^2]; 0 = unknown',
        False,
        None,
        non_negative,
    ),
    'clip_warn_fraction': (
        'fraction of clipped samples for a data-quality WARN',
        False,
        (0.0, 1.0),
        None,
    ),
    'nonfinite_error_fraction': (
        'fraction of NaN/inf samples, and of samples out of range, tolerated before a '
        'data-quality ERROR',
        False,
        (0.0, 1.0),
        None,
    ),
    'min_speed_rpm': (
        'below this input speed the spectral checks are not run [rpm]',
        False,
        None,
        non_negative,
    ),
    'input_delay_s': (
        'a window is analysed once this much more data has arrived, so that speed '
        'and prediction messages up to its end are in [s]',
        True,
        None,
        non_negative,
    ),
    'max_speed_rpm': (
        'input speeds beyond this magnitude are implausible: rejected as data-quality '
        'events, never used [rpm] (default 30000, above any industrial planetary input shaft)',
        False,
        None,
        positive,
    ),
    'max_window_s': (
        'longest analysis window [s] (caps window_revs at low speed)',
        True,
        None,
        positive,
    ),
    'max_spectrum_points': (
        'most samples in an analysis window and in its order-tracking grid; beyond it the '
        'data are not analysed (a data-quality event)',
        True,
        (1024, 2**30),
        None,
    ),
    'alarm_k': (
        'a level (WARN, ERROR) is raised when it holds in alarm_k of the last alarm_n windows',
        True,
        (1, 1000),
        None,
    ),
    'alarm_n': ('windows of the k-of-n persistence rule (>= alarm_k)', True, (1, 1000), None),
    'clear_windows': (
        'an active level clears after this many consecutive windows below it',
        True,
        (1, 1000),
        None,
    ),
    'hysteresis_db': (
        'for the dB-graded checks a window is below a level only this far under its '
        'threshold [dB]',
        False,
        (0.0, 100.0),
        None,
    ),
    'warn_z': (
        'statistical limits: a compared statistic is a WARN beyond max(its check floor '
        '*_warn_db, warn_z sigma) over its learned mean (sigma: its standard deviation over '
        'the baseline windows) [-]',
        False,
        (0.0, 100.0),
        None,
    ),
    'error_z': (
        'statistical limits: ERROR beyond max(*_error_db, error_z sigma) (>= warn_z) [-]',
        False,
        (0.0, 100.0),
        None,
    ),
    'stationarity_step_db': (
        'a window whose halves differ in RMS by more than this (a load step, another machine '
        'starting) is not compared with the baseline nor learned [dB]',
        False,
        None,
        positive,
    ),
    'namespace': (  # not a parameter: the node's own namespace (NODE_SET_FIELDS)
        "prefix of the status names: 'rig2' publishes 'rig2/planetary_monitor: <check>' "
        "('' = 'planetary_monitor: <check>')",
        True,
        None,
        None,
    ),
    'gear_warn_db': (
        "gear condition: floor of the WARN limit of a shaft average's rise (FM4, "
        'difference-signal moment) over the baseline [dB]',
        False,
        None,
        positive,
    ),
    'gear_error_db': (
        'gear condition: floor of the ERROR limit of a shaft average rise [dB] (>= warn)',
        False,
        None,
        None,
    ),
    'localisation_margin_db': (
        'a member is named only when its evidence leads every other member by this much [dB]; '
        "else the status says 'unlocalised'",
        False,
        (0.0, 100.0),
        None,
    ),
    'fm4_margin_db': (
        'gear condition, localisation by the shaft averages: floor of the margin '
        "max(fm4_margin_db, warn_z sigma) by which a member's FM4 rise must lead every other "
        "member's (sigma: the learned spreads of the two FM4 rises in quadrature) to name it "
        'when its lead in added energy is under localisation_margin_db, and by which another '
        "member's FM4 rise leading its own leaves it unlocalised (the evidence disagrees) [dB]",
        False,
        (0.01, 100.0),
        None,
    ),
    'lattice_margin_db': (
        "localisation on a planetary set: rise of a member's own fault-lattice lines (the "
        'winsorised mean synchronous line power over noise, against the baseline) that counts '
        'as evidence off the planet-pass lattice; with none the ring is named [dB]',
        False,
        (0.01, 100.0),
        None,
    ),
    'lattice_warn_db': (
        'gear condition on a planetary set: floor of the WARN limit of the rise of the '
        'coarsest fault lattice (for a fixed ring the planet-pass lattice, on which every '
        "member's fault puts energy) over the baseline [dB]",
        False,
        None,
        positive,
    ),
    'lattice_error_db': (
        'gear condition: floor of the ERROR limit of that rise [dB] (>= warn)',
        False,
        None,
        None,
    ),
    'lattice_hysteresis_db': (
        'alarm hysteresis of that rise, in place of hysteresis_db when it leads the gear '
        "condition [dB] (its healthy spread is a tenth of the averages')",
        False,
        (0.0, 100.0),
        None,
    ),
    'tsa_samples_per_tooth': (
        'time-synchronous averages: points per mesh cycle of the angular resampling',
        True,
        (4, 256),
        None,
    ),
    'tsa_reference': (
        "mesh phase of the synchronous averages: 'speed' (integrated input speed) or "
        "'mesh_line' (tracked on the mesh line, when the speed input is only nominal)",
        True,
        None,
        None,
    ),
    'severity_group': (
        'ISO 20816-3 machine group for the vibration-severity zones: 1 (300 kW - 50 MW) or '
        '2 (15 - 300 kW)',
        False,
        (1, 2),
        None,
    ),
    'severity_foundation': (
        "ISO 20816-3 foundation: 'rigid' or 'flexible' (lowest machine-foundation mode below "
        '1.25 x the running frequency)',
        False,
        None,
        None,
    ),
    'severity_alarm_fraction': (
        'vibration severity: with a baseline, WARN (the ISO 20816-1 ALARM) at the baseline '
        'velocity plus this fraction of the zone B/C boundary (0 = zone C); zone D is ERROR',
        False,
        (0.0, 10.0),
        None,
    ),
    'severity_ab_mm_s': (
        'explicit zone boundary A/B [mm/s RMS]; 0 = from the ISO 20816-3 table',
        False,
        None,
        non_negative,
    ),
    'severity_bc_mm_s': (
        'explicit zone boundary B/C [mm/s RMS]; 0 = table',
        False,
        None,
        non_negative,
    ),
    'severity_cd_mm_s': (
        'explicit zone boundary C/D [mm/s RMS]; 0 = table',
        False,
        None,
        non_negative,
    ),
    'severity_f_lo_hz': (
        'lower edge of the velocity band [Hz] (ISO 20816-1: 10)',
        False,
        None,
        positive,
    ),
    'severity_f_hi_hz': (
        'upper edge of the velocity band [Hz] (ISO 20816-1: 1000)',
        False,
        None,
        positive,
    ),
    'severity_calibrated': (
        'the analysed channel is a calibrated acceleration [m/s^2] on a true time base; '
        'false (units or sample rate not known) reports vibration severity as not '
        'evaluated (OK, never an alarm), with its velocity RMS as a value only',
        False,
        None,
        None,
    ),
}

_TYPES = {'str': str, 'float': float, 'int': int, 'bool': bool}


def pipeline_specs() -> tuple[ParamSpec, ...]:
    """One :class:`ParamSpec` per :class:`PipelineConfig` field, in field order (but the
    fields of :data:`NODE_SET_FIELDS`)."""
    specs = []
    for f in dataclasses.fields(PipelineConfig):
        if f.name in NODE_SET_FIELDS:
            continue
        default = f.default
        type_ = _TYPES.get(f.type if isinstance(f.type, str) else getattr(f.type, '__name__', ''))
        if type_ is float:
            default = float(default)
        doc, read_only, rng, check = PIPELINE_PARAM_DOCS.get(
            f.name,
            (
                'pipeline parameter (see planetary_monitor/monitoring/pipeline.py)',
                True,
                None,
                None,
            ),
        )
        specs.append(ParamSpec(f.name, default, doc, read_only=read_only, range=rng, check=check))
    return tuple(specs)


COMPARISON_PARAMS: tuple[ParamSpec, ...] = (
    *gearset_specs(),
    input_joint_spec(),
    ParamSpec(
        'baseline_file',
        '',
        'healthy baseline to compare with (JSON written by '
        "baseline_save_file or `planetary-monitor`); '' = learn it on line",
        read_only=True,
    ),
    ParamSpec(
        'baseline_save_file',
        '',
        "write the learned baseline here at shutdown ('' = do not)",
        read_only=True,
    ),
    ParamSpec(
        'publish_rate_hz',
        1.0,
        '/diagnostics publication rate [Hz]',
        range=(0.01, 100.0),
        read_only=True,
    ),
    ParamSpec(
        'max_block_samples',
        2**20,
        'blocks with more values than this are rejected before decoding (a data-quality '
        'event); 2^20 holds 10 s of 3 channels at 25.6 kS/s',
        range=(16, 2**28),
        read_only=True,
    ),
    ParamSpec(
        'input_queue_depth',
        100,
        'depth of the reliable keep-last subscription queues of the three inputs (blocks, '
        "predictions, speed): what DDS keeps while the node's executor thread gets no CPU; "
        '100 holds 10 s of 0.1 s blocks (6 MB at 3 channels x 25.6 kS/s); an overflow '
        'drops the oldest, counted as lost under data quality',
        range=(1, 100000),
        read_only=True,
    ),
    ParamSpec(
        'inbox_max_messages',
        1024,
        'messages queued for the pipeline at most; when full the oldest are dropped and '
        'counted as lost under data quality',
        range=(1, 1000000),
        read_only=True,
    ),
    ParamSpec(
        'inbox_max_samples',
        2**22,
        'samples queued for the pipeline at most (bounds its memory: 32 MiB at the default); '
        'when full the oldest messages are dropped and counted as lost',
        range=(16, 2**30),
        read_only=True,
    ),
    *pipeline_specs(),
)


# --------------------------------------------------------------------------- opcua_bridge
def bridge_specs(endpoint_param: str = 'endpoint', default: str = DEFAULT_ENDPOINT):
    """The bridge's parameters.

    Parameters
    ----------
    endpoint_param : str, optional
        Name of the endpoint parameter (in ``monitor``: ``opcua_endpoint``).
    default : str, optional
        Its default (in ``monitor``: ``''``, no OPC UA server).

    Returns
    -------
    tuple of ParamSpec
        The endpoint and the security parameters.
    """
    return (
        ParamSpec(
            endpoint_param,
            default,
            'OPC UA endpoint opc.tcp://HOST:PORT/PATH; 127.0.0.1 serves anonymous clients, '
            'any other address needs the security parameters'
            + ("; '' = no OPC UA server" if not default else ''),
            read_only=True,
        ),
        ParamSpec('certificate', '', 'server certificate file (DER or PEM)', read_only=True),
        ParamSpec('private_key', '', 'private key of the certificate (PEM)', read_only=True),
        ParamSpec('user', '', 'user name clients log in with', read_only=True),
        ParamSpec('password', '', 'its password', read_only=True),
        ParamSpec(
            'allow_anonymous',
            False,
            'serve anonymous unsecured clients on a non-loopback endpoint too',
            read_only=True,
        ),
        ParamSpec(
            'trusted_certificates',
            '',
            "folder of the client certificates allowed to connect ('' = any)",
            read_only=True,
        ),
    )


BRIDGE_PARAMS: tuple[ParamSpec, ...] = bridge_specs()
