"""Parameters of the monitoring pipeline and the names of its checks (ROS-free).

:class:`PipelineConfig` holds every parameter of the pipeline and of its checks (the
``spectral_comparison_node`` declares one ROS parameter per field, of the same name);
:func:`check_name` is the one function that builds a published status name,
``[<namespace>/]planetary_monitor: <check>``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from planetary_monitor.errors import PipelineConfigError

__all__ = [
    'PipelineConfig',
    'PipelineConfigError',
    'PREFIX',
    'CHECK_NAMES',
    'WINDOW_CHECK_NAMES',
    'INPUT_CHECK_NAMES',
    'DEFAULT_MAX_SPEED_RPM',
    'check_name',
    'short_name',
]

PREFIX = 'planetary_monitor: '
#: Window checks (run on every analysis window), in publication order.
WINDOW_CHECK_NAMES = (
    'speed consistency',
    'mesh family',
    'sideband fault',
    'gear condition',
    'vibration level',
    'vibration severity',
    'data quality',
)
#: Input checks (run at every publication): the freshness of each input.
INPUT_CHECK_NAMES = ('input vibration', 'input speed', 'input prediction')
#: Every check name (without prefix), in publication order.
CHECK_NAMES = WINDOW_CHECK_NAMES + INPUT_CHECK_NAMES

#: Default plausibility limit of the input speed [rpm]. Industrial planetary gearboxes run
#: their input (sun) shaft below about 3 000 rpm (wind-turbine and industrial drives; aero
#: and high-speed sets reach about 15 000 rpm); a reading above 30 000 rpm is a sensor or
#: transport fault, not a speed to size an order-tracking grid by.
DEFAULT_MAX_SPEED_RPM = 30000.0


def check_name(short: str, namespace: str = '') -> str:
    """The published name of check ``short``.

    Parameters
    ----------
    short : str
        The check's short name, e.g. ``'sideband fault'``.
    namespace : str, optional
        The monitored machine's namespace (leading and trailing slashes ignored).

    Returns
    -------
    str
        ``'planetary_monitor: <short>'`` at the root namespace (``namespace=''``), else
        ``'<namespace>/planetary_monitor: <short>'``, one name per machine as
        diagnostic_aggregator analyzers expect.
    """
    ns = namespace.strip('/')
    return f'{ns}/{PREFIX}{short}' if ns else PREFIX + short


def short_name(name: str) -> str:
    """The check part of a published status name (inverse of :func:`check_name`).

    Parameters
    ----------
    name : str
        A published name, e.g. ``'rig2/planetary_monitor: input speed'``.

    Returns
    -------
    str
        The short name (``'input speed'``); ``name`` itself if it has no prefix.
    """
    return name.split(PREFIX, 1)[1] if PREFIX in name else name


@dataclass(frozen=True)
class PipelineConfig:
    """Parameters of the pipeline (the node's parameters of the same names).

    Every field is checked when the object is made (:class:`PipelineConfigError` naming
    each problem). docs/checks.md and docs/alarms.md say how the checks use them.

    Attributes
    ----------
    hardware_id : str
        `hardware_id` of every published DiagnosticStatus (the monitored gearbox); when not given
        or '', the node namespace (`rig2` in `/rig2`; `planetary_gearbox` at the root). Default
        'planetary_gearbox'.
    channel : str
        Vibration channel analysed ('' = the first of the block). Default ''.
    window_s : float
        Analysis window length [s]. Default 4.0.
    window_revs : float
        Analysis window length in input-shaft revolutions (0 = use window_s); keeps the order
        resolution constant across speeds. Default 0.0.
    overlap : float
        Overlap of successive windows, 0 <= overlap < 1. Default 0.75.
    window_function : str
        Spectral window (any scipy.signal.get_window name). Default 'hann'.
    averages : int
        Welch segments per window (50 % overlap). Default 3.
    n_harmonics : int
        Mesh harmonics examined. Default 3.
    n_sidebands : int
        Sidebands per side and harmonic. Default 3.
    speed_tolerance : float
        Relative deviation of the measured from the expected mesh frequency for WARN (ERROR at 3x).
        Default 0.02.
    speed_search_fraction : float
        Search band for the measured mesh frequency, relative to f_m. Default 0.1.
    order_tracking_threshold : float
        Relative speed variation in a window above which the spectrum is order-tracked. Default
        0.01.
    min_snr_db : float
        A spectral line is present this far above the noise floor [dB]. Default 6.0.
    predicted_line_fraction : float
        Predicted lines weaker than this fraction of the strongest are ignored. Default 0.05.
    sideband_warn_db : float
        Floor of the WARN limit of the sideband rise and the mesh-share change over the baseline
        (limit max(floor, warn_z sigma)) [dB]. Default 4.5.
    sideband_error_db : float
        Floor of the ERROR limit of the sideband rise and mesh-share change [dB] (>= warn). Default
        9.0.
    level_warn_db : float
        Floor of the WARN limit of the RMS rise over the baseline [dB]. Default 4.5.
    level_error_db : float
        Floor of the ERROR limit of the RMS rise over the baseline [dB] (>= warn). Default 9.0.
    baseline_windows : int
        Healthy windows learned per speed bin. Default 8.
    baseline_speed_bin_rpm : float
        Width of a baseline speed bin [rpm]. Default 100.0.
    stale_after_s : float
        An input is STALE after this long without a message [s]. Default 3.0.
    stamp_tolerance_s : float
        Block continuity: a block's stamp this far off where the stream's last block ended
        is still continuous (the stamps' jitter); beyond it a timestamp jump [s]. Under half
        a block's duration (else a data-quality event). Default 0.001.
    sample_rate_tolerance : float
        Block continuity: a reported sample rate this far (relative) off the last block's is
        still the same stream; beyond it a sample-rate change. Default 0.0001.
    max_reorder : int
        Block continuity: a sequence number at most this many blocks behind the highest
        received is a duplicate or late block; further back, a restart of the publisher's
        counter. Default 64.
    full_scale : float
        Sensor full scale for clipping detection [m/s^2]; 0 = unknown. Default 0.0.
    clip_warn_fraction : float
        Fraction of clipped samples for a data-quality WARN. Default 0.0001.
    nonfinite_error_fraction : float
        Fraction of NaN/inf samples, and (apart) of samples out of range (beyond
        :data:`~planetary_monitor.dsp.data_quality.MAX_SAMPLE_MAGNITUDE` in magnitude),
        tolerated before a data-quality ERROR. Default 0.0.
    min_speed_rpm : float
        Below this input speed the spectral checks are not run [rpm]. Default 60.0.
    input_delay_s : float
        A window is analysed once this much more data has arrived, so that speed and prediction
        messages up to its end are in [s]. Default 0.5.
    max_speed_rpm : float
        Input speeds beyond this magnitude are implausible: rejected as data-quality events, never
        used [rpm] (default 30000, above any industrial planetary input shaft). Default 30000.0.
    max_window_s : float
        Longest analysis window [s] (caps window_revs at low speed). Default 60.0.
    max_spectrum_points : int
        Most samples in an analysis window and in its order-tracking grid; beyond it the data are
        not analysed (a data-quality event). Default 4194304.
    alarm_k : int
        A level (WARN, ERROR) is raised when it holds in alarm_k of the last alarm_n windows.
        Default 4.
    alarm_n : int
        Windows of the k-of-n persistence rule (>= alarm_k). Default 6.
    clear_windows : int
        An active level clears after this many consecutive windows below it. Default 5.
    hysteresis_db : float
        For the dB-graded checks a window is below a level only this far under its threshold [dB].
        Default 3.0.
    warn_z : float
        Statistical limits: a compared statistic is a WARN beyond max(its check floor *_warn_db,
        warn_z sigma) over its learned mean (sigma: its standard deviation over the baseline
        windows) [-]. Default 6.0.
    error_z : float
        Statistical limits: ERROR beyond max(*_error_db, error_z sigma) (>= warn_z) [-]. Default
        12.0.
    stationarity_step_db : float
        A window whose halves differ in RMS by more than this (a load step, another machine
        starting) is not compared with the baseline nor learned [dB]. Default 1.0.
    namespace : str
        Prefix of the status names: 'rig2' publishes 'rig2/planetary_monitor: <check>' ('' =
        'planetary_monitor: <check>'). Default ''.
    gear_warn_db : float
        Gear condition: floor of the WARN limit of a shaft average's rise (FM4, difference-signal
        moment) over the baseline [dB]. Default 4.5.
    gear_error_db : float
        Gear condition: floor of the ERROR limit of a shaft average rise [dB] (>= warn). Default
        9.0.
    localisation_margin_db : float
        A member is named only when its evidence leads every other member by this much [dB]; else
        the status says 'unlocalised'. Default 3.0.
    fm4_margin_db : float
        Gear condition, localisation by the shaft averages: floor of the margin
        max(fm4_margin_db, warn_z sigma) by which a member's FM4 rise must lead every other
        member's (sigma: the learned spreads of the two FM4 rises in quadrature) to name it
        when its lead in added energy is under localisation_margin_db, and by which another
        member's FM4 rise leading its own leaves it unlocalised (the evidence disagrees)
        [dB]. Default 1.5.
    lattice_margin_db : float
        Localisation on a planetary set: rise of a member's own fault-lattice lines (the winsorised
        mean synchronous line power over noise, against the baseline) that counts as evidence off
        the planet-pass lattice; with none the ring is named [dB]. Default 2.0.
    lattice_warn_db : float
        Gear condition on a planetary set: floor of the WARN limit of the rise of the coarsest
        fault lattice (for a fixed ring the planet-pass lattice, on which every member's fault
        puts energy) over the baseline [dB]. Default 0.8.
    lattice_error_db : float
        Gear condition: floor of the ERROR limit of that rise [dB] (>= warn). Default 3.0.
    lattice_hysteresis_db : float
        Alarm hysteresis of that rise, in place of hysteresis_db when it leads the gear
        condition [dB] (its healthy spread is a tenth of the averages'). Default 0.4.
    tsa_samples_per_tooth : int
        Time-synchronous averages: points per mesh cycle of the angular resampling. Default 16.
    tsa_reference : str
        Mesh phase of the synchronous averages: 'speed' (integrated input speed) or 'mesh_line'
        (tracked on the mesh line, when the speed input is only nominal). Default 'speed'.
    severity_group : int
        ISO 20816-3 machine group for the vibration-severity zones: 1 (300 kW - 50 MW) or 2 (15 -
        300 kW). Default 2.
    severity_foundation : str
        ISO 20816-3 foundation: 'rigid' or 'flexible' (lowest machine-foundation mode below 1.25 x
        the running frequency). Default 'rigid'.
    severity_ab_mm_s : float
        Explicit zone boundary A/B [mm/s RMS]; 0 = from the ISO 20816-3 table. Default 0.0.
    severity_bc_mm_s : float
        Explicit zone boundary B/C [mm/s RMS]; 0 = table. Default 0.0.
    severity_cd_mm_s : float
        Explicit zone boundary C/D [mm/s RMS]; 0 = table. Default 0.0.
    severity_alarm_fraction : float
        Vibration severity: with a baseline, WARN (the ISO 20816-1 ALARM) at the baseline velocity
        plus this fraction of the zone B/C boundary (0 = zone C); zone D is ERROR. Default 0.25.
    severity_f_lo_hz : float
        Lower edge of the velocity band [Hz] (ISO 20816-1: 10). Default 10.0.
    severity_f_hi_hz : float
        Upper edge of the velocity band [Hz] (ISO 20816-1: 1000). Default 1000.0.
    severity_calibrated : bool
        The analysed channel is a calibrated acceleration [m/s^2] on a true time base, so its
        ISO 20816 velocity is in mm/s; False (units or sample rate not known) reports
        vibration severity as not evaluated, OK, with its velocity RMS as a value only.
        Default True.
    """

    hardware_id: str = 'planetary_gearbox'
    channel: str = ''  # analysed vibration channel; '' = the first
    window_s: float = 4.0  # analysis window length [s]
    window_revs: float = 0.0  # window length in input-shaft revolutions (0 = use window_s)
    overlap: float = 0.75  # overlap of successive windows (0 <= overlap < 1)
    window_function: str = 'hann'
    averages: int = 3  # Welch segments per window (50 % overlap)
    n_harmonics: int = 3  # mesh harmonics examined
    n_sidebands: int = 3  # sidebands per side and harmonic
    speed_tolerance: float = 0.02  # relative f_m deviation for WARN (ERROR at 3x)
    speed_search_fraction: float = 0.1  # search band for the measured f_m (relative)
    order_tracking_threshold: float = 0.01  # relative speed variation that switches to orders
    min_snr_db: float = 6.0  # a line is present this far above the floor
    predicted_line_fraction: float = 0.05  # predicted lines weaker than this are ignored
    sideband_warn_db: float = 4.5  # floors of the limits (defaults from the evaluation:
    sideband_error_db: float = 9.0  # docs/detection_evaluation.md, detection_sweep.py)
    level_warn_db: float = 4.5
    level_error_db: float = 9.0
    baseline_windows: int = 8
    baseline_speed_bin_rpm: float = 100.0
    stale_after_s: float = 3.0
    # block continuity (dsp.data_quality.BlockContinuityTracker)
    stamp_tolerance_s: float = 1e-3  # stamp error still continuous (the stamps' jitter) [s]
    sample_rate_tolerance: float = 1e-4  # relative sample-rate difference still the same stream
    max_reorder: int = 64  # blocks back a sequence number is a duplicate / late block
    full_scale: float = 0.0  # sensor full scale (same units); 0 = unknown
    clip_warn_fraction: float = 1e-4
    nonfinite_error_fraction: float = 0.0  # NaN/inf (or out of range) above it: an ERROR
    min_speed_rpm: float = 60.0  # below this the spectral checks are not run
    input_delay_s: float = 0.5  # a window is analysed once this much more data has come,
    #                                        so speed and prediction messages up to its end are in
    max_speed_rpm: float = DEFAULT_MAX_SPEED_RPM  # |speed| above this is rejected as implausible
    max_window_s: float = 60.0  # longest analysis window (window_revs at a low speed) [s]
    max_spectrum_points: int = 2**22  # cap on a window's samples and order-tracking grid
    alarm_k: int = 4  # a level is raised when it holds in alarm_k ...
    alarm_n: int = 6  # ... of the last alarm_n evaluated windows
    clear_windows: int = 5  # and cleared after this many windows below it ...
    hysteresis_db: float = 3.0  # ... by this margin under its threshold (dB-graded checks)
    # statistical limits: a compared statistic's WARN limit is max(<check>_warn_db, warn_z
    # sigma) over its learned mean, ERROR max(<check>_error_db, error_z sigma); sigma is its
    # standard deviation over the baseline's learning windows [dB]
    warn_z: float = 6.0
    error_z: float = 12.0
    # stationarity: a window whose second half's RMS differs from its first half's by more
    # than this is not compared with the baseline (nor learned) [dB]
    stationarity_step_db: float = 1.0
    namespace: str = ''  # status names '<namespace>/planetary_monitor: <check>' ('' = root)
    # gear condition (TSA indicators against the baseline) and localisation
    gear_warn_db: float = 4.5  # rise of FM4 / difference-signal moment of a shaft's average
    gear_error_db: float = 9.0
    localisation_margin_db: float = 3.0  # a member is named when its evidence leads by this
    fm4_margin_db: float = 1.5  # ... or its FM4 rise leads by max(this, warn_z sigma)
    lattice_margin_db: float = 2.0  # rise of a member's own fault-lattice lines that names it
    # rise of the coarsest (planet-pass) fault lattice: WARN / ERROR floors, alarm hysteresis
    lattice_warn_db: float = 0.8
    lattice_error_db: float = 3.0
    lattice_hysteresis_db: float = 0.4
    tsa_samples_per_tooth: int = 16  # angular resampling: points per mesh cycle
    tsa_reference: str = 'speed'  # mesh phase from the 'speed' input or the 'mesh_line'
    # vibration severity (ISO 20816 velocity RMS of the acceleration channel)
    severity_group: int = 2  # ISO 20816-3 machine group: 1 (> 300 kW) or 2 (15-300 kW)
    severity_foundation: str = 'rigid'  # 'rigid' or 'flexible'
    severity_ab_mm_s: float = 0.0  # explicit zone boundaries [mm/s]; 0 = from the table
    severity_bc_mm_s: float = 0.0
    severity_cd_mm_s: float = 0.0
    severity_alarm_fraction: float = 0.25  # ISO 20816-1 ALARM: baseline + this x B/C boundary
    severity_f_lo_hz: float = 10.0  # velocity band [Hz]
    severity_f_hi_hz: float = 1000.0
    severity_calibrated: bool = True  # channel in m/s^2 on a true time base (else not judged)

    def __post_init__(self):
        problems = []
        positive = (
            'window_s',
            'speed_tolerance',
            'speed_search_fraction',
            'order_tracking_threshold',
            'baseline_speed_bin_rpm',
            'stale_after_s',
            'predicted_line_fraction',
            'max_speed_rpm',
            'max_window_s',
            'stationarity_step_db',
        )
        for name in positive:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                problems.append(f'{name} must be > 0 (got {v!r})')
        if not 0.0 <= self.overlap < 1.0:
            problems.append(f'overlap must be within [0, 1) (got {self.overlap!r})')
        for name in (
            'averages',
            'n_harmonics',
            'n_sidebands',
            'baseline_windows',
            'alarm_k',
            'alarm_n',
            'clear_windows',
        ):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                problems.append(f'{name} must be an integer >= 1 (got {v!r})')
        if not isinstance(self.max_spectrum_points, int) or self.max_spectrum_points < 1024:
            problems.append(
                'max_spectrum_points must be an integer >= 1024 '
                f'(got {self.max_spectrum_points!r})'
            )
        if isinstance(self.alarm_k, int) and isinstance(self.alarm_n, int):
            if self.alarm_k > self.alarm_n:
                problems.append(
                    f'alarm_k must be <= alarm_n (got {self.alarm_k} of {self.alarm_n})'
                )
        if self.error_z < self.warn_z:
            problems.append('error_z must be >= warn_z')
        if self.sideband_error_db < self.sideband_warn_db:
            problems.append('sideband_error_db must be >= sideband_warn_db')
        if self.level_error_db < self.level_warn_db:
            problems.append('level_error_db must be >= level_warn_db')
        if (
            isinstance(self.max_speed_rpm, (int, float))
            and self.max_speed_rpm <= self.min_speed_rpm
        ):
            problems.append('max_speed_rpm must be > min_speed_rpm')
        for name in (
            'input_delay_s',
            'window_revs',
            'full_scale',
            'clip_warn_fraction',
            'nonfinite_error_fraction',
            'min_speed_rpm',
            'min_snr_db',
            'hysteresis_db',
            'lattice_hysteresis_db',
            'warn_z',
            'error_z',
            'severity_alarm_fraction',
            'stamp_tolerance_s',
            'sample_rate_tolerance',
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                problems.append(f'{name} must be >= 0 (got {v!r})')
        if (
            not isinstance(self.max_reorder, int)
            or isinstance(self.max_reorder, bool)
            or (self.max_reorder < 0)
        ):
            problems.append(f'max_reorder must be an integer >= 0 (got {self.max_reorder!r})')
        if not isinstance(self.namespace, str) or any(
            ch.isspace() or ch == ':' for ch in self.namespace
        ):
            problems.append(
                'namespace must be a ROS namespace without spaces or colons '
                f'(got {self.namespace!r})'
            )
        if self.gear_error_db < self.gear_warn_db:
            problems.append('gear_error_db must be >= gear_warn_db')
        if not (isinstance(self.gear_warn_db, (int, float)) and self.gear_warn_db > 0):
            problems.append(f'gear_warn_db must be > 0 (got {self.gear_warn_db!r})')
        if not (
            isinstance(self.localisation_margin_db, (int, float))
            and math.isfinite(self.localisation_margin_db)
            and self.localisation_margin_db >= 0
        ):
            problems.append(
                f'localisation_margin_db must be >= 0 (got {self.localisation_margin_db!r})'
            )
        if not (
            isinstance(self.lattice_margin_db, (int, float))
            and math.isfinite(self.lattice_margin_db)
            and self.lattice_margin_db > 0
        ):
            problems.append(f'lattice_margin_db must be > 0 (got {self.lattice_margin_db!r})')
        if not (
            isinstance(self.fm4_margin_db, (int, float))
            and math.isfinite(self.fm4_margin_db)
            and self.fm4_margin_db > 0
        ):
            problems.append(f'fm4_margin_db must be > 0 (got {self.fm4_margin_db!r})')
        if not (
            isinstance(self.lattice_warn_db, (int, float))
            and math.isfinite(self.lattice_warn_db)
            and self.lattice_warn_db > 0
        ):
            problems.append(f'lattice_warn_db must be > 0 (got {self.lattice_warn_db!r})')
        elif not (
            isinstance(self.lattice_error_db, (int, float))
            and self.lattice_error_db >= self.lattice_warn_db
        ):
            problems.append(
                f'lattice_error_db must be >= lattice_warn_db (got {self.lattice_error_db!r})'
            )
        if not isinstance(self.tsa_samples_per_tooth, int) or not (
            4 <= self.tsa_samples_per_tooth <= 256
        ):
            problems.append(
                f'tsa_samples_per_tooth must be an integer within 4..256 '
                f'(got {self.tsa_samples_per_tooth!r})'
            )
        if self.tsa_reference not in ('speed', 'mesh_line'):
            problems.append(
                f"tsa_reference must be 'speed' or 'mesh_line' (got {self.tsa_reference!r})"
            )
        if self.severity_group not in (1, 2):
            problems.append(f'severity_group must be 1 or 2 (got {self.severity_group!r})')
        if self.severity_foundation not in ('rigid', 'flexible'):
            problems.append(
                "severity_foundation must be 'rigid' or 'flexible' "
                f'(got {self.severity_foundation!r})'
            )
        explicit = (self.severity_ab_mm_s, self.severity_bc_mm_s, self.severity_cd_mm_s)
        if any(v != 0 for v in explicit) and not (0 < explicit[0] < explicit[1] < explicit[2]):
            problems.append(
                'severity_ab_mm_s < severity_bc_mm_s < severity_cd_mm_s must all be > 0 '
                f'when given (got {explicit})'
            )
        if not isinstance(self.severity_calibrated, bool):
            problems.append(
                f'severity_calibrated must be true or false (got {self.severity_calibrated!r})'
            )
        if not (0 < self.severity_f_lo_hz < self.severity_f_hi_hz):
            problems.append('0 < severity_f_lo_hz < severity_f_hi_hz is required')
        if problems:
            raise PipelineConfigError('; '.join(problems))

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The names of the parameters, in declaration order."""
        return tuple(f.name for f in fields(cls))
