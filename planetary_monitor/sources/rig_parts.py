"""Building blocks of the virtual test rig (ROS-free): speed profiles, fault schedules
and the housing transfer path from gear forces to accelerometer signals.

Profiles and faults are given as short strings so they fit a ROS parameter:

- speed profile (rpm): ``constant:1500``; ``ramp:1000:3000:60`` (1000 → 3000 rpm over
  60 s, then held); ``steps:1500@0,2000@20,2500@40`` (rpm@start_s, held until the next).
- fault: ``''`` (healthy) or ``member:severity@start_s`` with member sun|planet|ring,
  severity the relative mesh-stiffness loss (0..1), e.g. ``sun:0.3@20``; several faults
  separated by commas; ``@start_s`` may be left out (from the start).
- rig conditions (:class:`RigConditions`): ``''`` (the clean rig) or ``key=value`` pairs
  separated by commas, e.g. ``snr_db=20,speed_jitter=0.005,line_m_s2=0.05,load_steps=1@0;1.3@30``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from planetary_monitor.errors import ProfileError
from planetary_monitor.units import TWO_PI, hz_to_rad_s, rpm_to_hz

__all__ = [
    'SpeedProfile',
    'FaultEvent',
    'parse_faults',
    'HousingPath',
    'ProfileError',
    'RigConditions',
    'SpeedJitter',
    'OtherMachinery',
    'random_modes',
]


def _number(text: str, what: str, spec: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ProfileError(f'{spec!r}: {what} {text!r} is not a number') from None
    if not math.isfinite(v):
        raise ProfileError(f'{spec!r}: {what} must be finite')
    return v


@dataclass(frozen=True)
class SpeedProfile:
    """Input speed [rpm] as a function of time [s] (piecewise linear, held after the end).

    Attributes
    ----------
    times_s : tuple of float
        Break points [s], non-decreasing (a step repeats its time).
    speeds_rpm : tuple of float
        Speeds at the break points [rpm], >= 0.
    spec : str
        The profile string it was parsed from (see the module docstring).
    """

    times_s: tuple[float, ...]
    speeds_rpm: tuple[float, ...]
    spec: str = ''

    @classmethod
    def parse(cls, spec: str) -> SpeedProfile:
        """Parse ``constant:RPM``, ``ramp:FROM_RPM:TO_RPM:DURATION_S`` or
        ``steps:RPM@START_S,...`` (see the module docstring).

        Parameters
        ----------
        spec : str
            The profile string.

        Returns
        -------
        SpeedProfile
            The profile.

        Raises
        ------
        ProfileError
            Naming the problem: unknown kind, a field that is not a finite number, a
            duration <= 0, step times that do not start at 0 and increase, a negative speed.
        """
        text = spec.strip()
        kind, _, rest = text.partition(':')
        kind = kind.strip().lower()
        if kind == 'constant':
            rpm = _number(rest, 'speed', spec)
            times, speeds = (0.0,), (rpm,)
        elif kind == 'ramp':
            parts = rest.split(':')
            if len(parts) != 3:
                raise ProfileError(f'{spec!r}: a ramp is ramp:FROM_RPM:TO_RPM:DURATION_S')
            a, b, d = (
                _number(p, w, spec)
                for p, w in zip(parts, ('start speed', 'end speed', 'duration'))
            )
            if d <= 0:
                raise ProfileError(f'{spec!r}: ramp duration must be > 0')
            times, speeds = (0.0, d), (a, b)
        elif kind == 'steps':
            times_l, speeds_l = [], []
            for item in filter(None, (s.strip() for s in rest.split(','))):
                rpm_text, at, t_text = item.partition('@')
                if not at:
                    raise ProfileError(f'{spec!r}: each step is RPM@START_S, got {item!r}')
                times_l.append(_number(t_text, 'step time', spec))
                speeds_l.append(_number(rpm_text, 'step speed', spec))
            if not times_l:
                raise ProfileError(f'{spec!r}: no steps given')
            if times_l[0] != 0.0 or any(b <= a for a, b in zip(times_l, times_l[1:])):
                raise ProfileError(f'{spec!r}: step times must start at 0 and increase')
            # A step is a jump: duplicate the time points so np.interp holds each level.
            times, speeds = [], []
            for i, (t, v) in enumerate(zip(times_l, speeds_l)):
                if i:
                    times.append(t)
                    speeds.append(speeds_l[i - 1])
                times.append(t)
                speeds.append(v)
            times, speeds = tuple(times), tuple(speeds)
        else:
            raise ProfileError(f'{spec!r}: unknown profile kind {kind!r} (constant, ramp, steps)')
        if any(v < 0 for v in speeds):
            raise ProfileError(f'{spec!r}: speeds must be >= 0 rpm')
        return cls(tuple(times), tuple(speeds), spec)

    def speed_rpm(self, t_s):
        """Speed at time(s) ``t_s`` [rpm]; held constant after the last point.

        Parameters
        ----------
        t_s : float or array_like
            Time(s) since the start of the profile [s].

        Returns
        -------
        float or ndarray
            The speed [rpm], linearly interpolated between the break points.
        """
        return np.interp(t_s, self.times_s, self.speeds_rpm)

    def revolutions(self, t0_s: float, t1_s: float) -> float:
        """Input-shaft revolutions between two times, ``integral_{t0}^{t1} n(t) dt / 60``.

        Exact for the piecewise-linear profile (trapezoids per segment, the last speed held
        after the end and the first before the start).

        Parameters
        ----------
        t0_s, t1_s : float
            The interval [s], ``t0_s <= t1_s``.

        Returns
        -------
        float
            Revolutions [rev].
        """
        t = np.asarray(self.times_s)
        v = np.asarray(self.speeds_rpm)
        total = 0.0
        # segments of the profile, plus the constant extension after the last point
        seg_t = np.concatenate([t, [max(t[-1], t1_s) + 1.0]])
        seg_v = np.concatenate([v, [v[-1]]])
        for a, b, va, vb in zip(seg_t[:-1], seg_t[1:], seg_v[:-1], seg_v[1:]):
            lo, hi = max(a, t0_s), min(b, t1_s)
            if hi <= lo:
                continue
            slope = (vb - va) / (b - a) if b > a else 0.0
            total += (va + slope * (lo - a) + va + slope * (hi - a)) / 2 * (hi - lo)
        if t0_s < t[0]:
            total += v[0] * (min(t[0], t1_s) - t0_s)
        return rpm_to_hz(total)  # integral of n [rev/min] dt [s] -> revolutions

    @property
    def end_s(self) -> float:
        """The last break point [s] (the speed is held after it)."""
        return self.times_s[-1]


@dataclass(frozen=True)
class FaultEvent:
    """One seeded fault of the virtual rig (:func:`parse_faults`).

    Attributes
    ----------
    member : str
        ``'sun'``, ``'planet'`` or ``'ring'``.
    severity : float
        Relative mesh-stiffness loss while the faulty tooth is engaged, within (0, 1].
    start_s : float
        When the fault appears [s], >= 0.
    """

    member: str
    severity: float
    start_s: float


def parse_faults(spec: str) -> tuple[FaultEvent, ...]:
    """``'sun:0.3@20,ring:0.2'`` → fault events (``''`` → none).

    Parameters
    ----------
    spec : str
        ``MEMBER:SEVERITY[@START_S]`` items separated by commas (see the module docstring).

    Returns
    -------
    tuple of FaultEvent
        In the order given.

    Raises
    ------
    ProfileError
        For an unknown member, a severity outside (0, 1], a negative or non-numeric time.
    """
    events = []
    for item in filter(None, (s.strip() for s in spec.split(','))):
        head, at, t_text = item.partition('@')
        member, colon, sev_text = head.partition(':')
        member = member.strip().lower()
        if member not in ('sun', 'planet', 'ring'):
            raise ProfileError(
                f'{spec!r}: fault member must be sun, planet or ring, got {member!r}'
            )
        if not colon:
            raise ProfileError(f'{spec!r}: a fault is MEMBER:SEVERITY[@START_S], got {item!r}')
        severity = _number(sev_text, 'severity', spec)
        if not 0.0 < severity <= 1.0:
            raise ProfileError(f'{spec!r}: severity must be within (0, 1], got {severity:g}')
        start = _number(t_text, 'start time', spec) if at else 0.0
        if start < 0:
            raise ProfileError(f'{spec!r}: fault start time must be >= 0')
        events.append(FaultEvent(member, severity, start))
    return tuple(events)


@dataclass(frozen=True)
class Resonance:
    frequency_hz: float
    damping_ratio: float
    gain_m_s2_per_n: float  # high-frequency accelerance of the mode [m/s^2 per N]


#: Default housing modes per accelerometer axis (a stiff gearbox casing): frequency [Hz],
#: damping ratio, accelerance (the inverse of the modal mass: 20-50 kg of casing). With the
#: mesh-force fluctuations of the bundled sets these give mesh accelerations of 0.1-1 m/s^2.
DEFAULT_MODES = {
    'accel_x': (Resonance(1850.0, 0.04, 0.05), Resonance(4200.0, 0.05, 0.03)),
    'accel_y': (Resonance(2300.0, 0.04, 0.05), Resonance(5100.0, 0.05, 0.025)),
    'accel_z': (Resonance(3100.0, 0.05, 0.04), Resonance(6800.0, 0.06, 0.02)),
}


def random_modes(
    rng: np.random.Generator, n_modes: int, sample_rate_hz: float
) -> tuple[Resonance, ...]:
    """``n_modes`` housing modes of one transfer path, drawn from ``rng``.

    Frequencies log-uniform in 800 Hz .. min(8 kHz, 0.4 fs) (sorted), damping ratios
    uniform in 0.02-0.08, accelerances uniform in 0.02-0.06 m/s^2 per N (17-50 kg of modal
    mass).

    Parameters
    ----------
    rng : numpy.random.Generator
        The random source (the rig's seed).
    n_modes : int
        How many modes.
    sample_rate_hz : float
        The sample rate f_s [Hz] (caps the frequencies at 0.4 f_s).

    Returns
    -------
    tuple of Resonance
        The modes, by increasing frequency.
    """
    top = min(8000.0, 0.4 * float(sample_rate_hz))
    f = np.exp(rng.uniform(math.log(800.0), math.log(max(top, 900.0)), n_modes))
    z = rng.uniform(0.02, 0.08, n_modes)
    g = rng.uniform(0.02, 0.06, n_modes)
    return tuple(Resonance(float(a), float(b), float(c)) for a, b, c in zip(sorted(f), z, g))


class HousingPath:
    """Linear transfer from the force on the housing (x, y) [N] to accelerometer signals
    [m/s^2]: for each channel a sum of damped modes

        H(s) = sum_i g_i s^2 / (s^2 + 2 zeta_i w_i s + w_i^2),

    discretised with the bilinear transform (pre-warped at each w_i) and filtered with
    carried state, so consecutive blocks join without transients. Channel c sees the force
    component along its direction: x, y, or a 45° mix for other names. Modes at or above
    0.9 x Nyquist are left out.

    Parameters
    ----------
    sample_rate_hz : float
        Sample rate f_s [Hz].
    channels : tuple of str
        Accelerometer channels; ``accel_x``/``accel_y``/``accel_z`` get
        :data:`DEFAULT_MODES`, other names two modes near 2 and 4.5 kHz.
    modes : dict of str to tuple of Resonance, optional
        Modes per channel replacing the defaults (e.g. :func:`random_modes`).
    """

    def __init__(
        self,
        sample_rate_hz: float,
        channels: tuple[str, ...],
        modes: dict[str, tuple[Resonance, ...]] | None = None,
    ):
        self.fs = float(sample_rate_hz)
        self.channels = tuple(channels)
        self._sos = []
        self._zi = []
        self._direction = []
        nyq = self.fs / 2
        for i, name in enumerate(self.channels):
            modes_c = (
                (modes or {}).get(name)
                or DEFAULT_MODES.get(name)
                or tuple(
                    Resonance(f * (1 + 0.13 * i), z, g)
                    for f, z, g in ((2000.0, 0.04, 0.05), (4500.0, 0.05, 0.03))
                )
            )
            sections = []
            for m in modes_c:
                if m.frequency_hz >= 0.9 * nyq:
                    continue
                w = hz_to_rad_s(m.frequency_hz)
                # Bilinear transform pre-warped at w: s = k (z - 1) / (z + 1),
                # k = w / tan(w / (2 fs)).
                fs_warped = w / math.tan(w / (2 * self.fs)) / 2
                b, a = signal.bilinear(
                    [m.gain_m_s2_per_n, 0.0, 0.0],
                    [1.0, 2 * m.damping_ratio * w, w * w],
                    fs=fs_warped,
                )
                sections.append(signal.tf2sos(b, a))
            self._sos.append(sections)
            self._zi.append(None)  # set from the first input: start at rest under the mean force
            direction = {'accel_x': (1.0, 0.0), 'accel_y': (0.0, 1.0)}.get(
                name, (math.sqrt(0.5), math.sqrt(0.5))
            )
            self._direction.append(direction)

    def __call__(self, force_xy_n: np.ndarray) -> np.ndarray:
        """(2, n) force [N] → (channels, n) acceleration [m/s^2]; state carried over."""
        fx, fy = np.asarray(force_xy_n, dtype=float)
        out = np.zeros((len(self.channels), fx.size))
        for c, (sections, (dx, dy)) in enumerate(zip(self._sos, self._direction)):
            u = dx * fx + dy * fy
            if self._zi[c] is None:
                # steady state for a constant input u[0]: no start-up ring-down of the modes
                self._zi[c] = [
                    signal.sosfilt_zi(sos) * (u[0] if u.size else 0.0) for sos in sections
                ]
            zis = self._zi[c]
            for j, sos in enumerate(sections):
                y, zis[j] = signal.sosfilt(sos, u, zi=zis[j])
                out[c] += y
        return out


# --------------------------------------------------------------------------- rig conditions
@dataclass(frozen=True)
class RigConditions:
    """What turns the clean virtual rig into a realistic one; every field off by default.

    Attributes
    ----------
    rig_seed : int
        Seed of what makes one rig this rig: its housing modes and how much of each other
        machine every sensor hears (-1: the run's ``seed``). Runs of the same rig share it;
        the run's ``seed`` then draws only the noise and the speed jitter.
    housing_modes : int
        Random housing modes per channel (:func:`random_modes`, drawn from ``rig_seed``);
        0 keeps the fixed default modes.
    snr_db : float
        Broadband sensor noise ``snr_db`` below each channel's reference signal power:
        ``sigma_c = rms_c 10^(-snr_db / 20)``, with ``rms_c`` the RMS of the channel's
        healthy, noise-free vibration of this rig in steady state at
        ``snr_reference_rpm`` (nominal load, no speed jitter, no gain drift; the rig's
        housing path and other machinery included). The noise is so a property of the rig
        and its sensor, the same in every run of the rig whatever its speed profile, faults
        or run seed; ``inf`` leaves only ``noise_m_s2``.
    snr_reference_rpm : float
        The speed of the reference signal power of ``snr_db`` [rpm]; 0 (default): the
        highest speed of the run's profile.
    line_hz, line_m_s2 : float
        Drive-motor electrical vibration: lines at 2, 4, 6 x the mains frequency
        ``line_hz`` [Hz] with amplitudes ``line_m_s2`` x (1, 1/2, 1/3) [m/s^2].
    unbalance_m_s2 : float
        Input-shaft unbalance: a 1x line of this amplitude at 1500 rpm, growing with the
        square of the speed [m/s^2].
    bearing_order, bearing_m_s2 : float
        A bearing defect tone at a non-integer order of the input shaft (e.g. an outer-race
        pass order 3.57) with this amplitude [m/s^2].
    speed_jitter : float
        Relative speed fluctuation: the speed is ``n(t) (1 + j(t))``, ``j`` a sum of eight
        sinusoids of random frequencies (0.05-2 Hz) and phases with peak ``|j| <=
        speed_jitter`` (0.005: about +-0.5 %).
    load_steps : str
        Mean-load factor over time, ``factor@start_s`` separated by ``;`` (``1@0;1.3@30``: 30 %
        more load from 30 s); ``''`` = constant nominal load.
    gain_drift_per_h : float
        Sensor gain drift: channel c's gain is ``1 + d_c t / 3600`` with ``d_c`` drawn
        within ``+-gain_drift_per_h`` (relative change per hour).
    """

    rig_seed: int = -1
    housing_modes: int = 0
    snr_db: float = math.inf
    snr_reference_rpm: float = 0.0
    line_hz: float = 50.0
    line_m_s2: float = 0.0
    unbalance_m_s2: float = 0.0
    bearing_order: float = 3.57
    bearing_m_s2: float = 0.0
    speed_jitter: float = 0.0
    load_steps: str = ''
    gain_drift_per_h: float = 0.0

    def __post_init__(self):
        problems = []
        if not (isinstance(self.housing_modes, int) and 0 <= self.housing_modes <= 12):
            problems.append(
                f'housing_modes must be an integer within 0..12, got {self.housing_modes!r}'
            )
        if not (self.snr_db > -20 and not math.isnan(self.snr_db)):
            problems.append(f'snr_db must be > -20 dB (inf: no added noise), got {self.snr_db!r}')
        for name in (
            'line_hz',
            'line_m_s2',
            'unbalance_m_s2',
            'bearing_order',
            'bearing_m_s2',
            'gain_drift_per_h',
            'snr_reference_rpm',
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                problems.append(f'{name} must be finite and >= 0, got {v!r}')
        if not (math.isfinite(self.speed_jitter) and 0 <= self.speed_jitter < 0.2):
            problems.append(f'speed_jitter must be within [0, 0.2), got {self.speed_jitter!r}')
        if not (isinstance(self.rig_seed, int) and self.rig_seed >= -1):
            problems.append(f'rig_seed must be an integer >= -1, got {self.rig_seed!r}')
        if problems:
            raise ProfileError('rig conditions: ' + '; '.join(problems))
        self.load_profile()  # validates the string

    @property
    def is_clean(self) -> bool:
        """True when every field has its default (the clean rig)."""
        return self == RigConditions()

    @classmethod
    def parse(cls, spec: str) -> RigConditions:
        """``'snr_db=20,speed_jitter=0.005'`` -> RigConditions (``''`` -> the clean rig).

        Parameters
        ----------
        spec : str
            ``KEY=VALUE`` pairs separated by commas, keys the attribute names.

        Returns
        -------
        RigConditions
            The conditions.

        Raises
        ------
        ProfileError
            For an unknown key, a value that is not a number (an integer for
            ``housing_modes`` and ``rig_seed``), or a value out of range.
        """
        kwargs: dict = {}
        names = {f.name: f.type for f in cls.__dataclass_fields__.values()}
        for item in filter(None, (s.strip() for s in spec.split(','))):
            key, eq, value = item.partition('=')
            key = key.strip()
            if not eq or key not in names:
                raise ProfileError(
                    f'{spec!r}: rig conditions are KEY=VALUE with KEY one of '
                    f'{", ".join(names)}; got {item!r}'
                )
            if key == 'load_steps':
                kwargs[key] = value.strip()
            elif key in ('housing_modes', 'rig_seed'):
                try:
                    kwargs[key] = int(value)
                except ValueError:
                    raise ProfileError(
                        f'{spec!r}: housing_modes {value!r} is not an integer'
                    ) from None
            else:
                try:
                    kwargs[key] = float(value)
                except ValueError:
                    raise ProfileError(f'{spec!r}: {key} {value!r} is not a number') from None
        return cls(**kwargs)

    def load_profile(self) -> tuple[tuple[float, float], ...]:
        """``((start_s, factor), ...)`` of the load steps, sorted; ``((0, 1),)`` if none."""
        if not self.load_steps.strip():
            return ((0.0, 1.0),)
        steps = []
        for item in filter(None, (s.strip() for s in self.load_steps.split(';'))):
            f_text, at, t_text = item.partition('@')
            if not at:
                raise ProfileError(f'load_steps {self.load_steps!r}: each step is FACTOR@START_S')
            factor = _number(f_text, 'load factor', self.load_steps)
            start = _number(t_text, 'load step time', self.load_steps)
            if not (0 < factor <= 5) or start < 0:
                raise ProfileError(
                    f'load_steps {self.load_steps!r}: factors within (0, 5], times >= 0'
                )
            steps.append((start, factor))
        steps.sort()
        if steps[0][0] > 0:
            steps.insert(0, (0.0, 1.0))
        return tuple(steps)

    def load_factor(self, t_s: float) -> float:
        """The mean-load factor at a time (the last step started at or before it).

        Parameters
        ----------
        t_s : float
            Time since the start of the run [s].

        Returns
        -------
        float
            The factor on the nominal load [-] (1 before the first step).
        """
        factor = 1.0
        for start, f in self.load_profile():
            if start <= t_s:
                factor = f
        return factor


class SpeedJitter:
    """``j(t) = a sum_i sin(2 pi f_i t + phi_i)`` with eight random ``f_i`` in 0.05-2 Hz
    (log-uniform) and ``a = jitter / 8``, so ``|j| <= jitter`` (a function of time only:
    the same whatever the read lengths). Calling it with ``t_s`` [s] gives ``j`` [-].

    Parameters
    ----------
    jitter : float
        Peak relative speed fluctuation [-] (``RigConditions.speed_jitter``).
    rng : numpy.random.Generator
        Draws the frequencies and phases.
    """

    def __init__(self, jitter: float, rng: np.random.Generator):
        self.amplitude = float(jitter) / 8.0
        self.freq = np.exp(rng.uniform(math.log(0.05), math.log(2.0), 8))
        self.phase = rng.uniform(0, TWO_PI, 8)

    def __call__(self, t_s: float) -> float:
        if self.amplitude == 0:
            return 0.0
        return float(self.amplitude * np.sum(np.sin(TWO_PI * self.freq * t_s + self.phase)))


class OtherMachinery:
    """Lines of other machinery on the rig, per channel [m/s^2]: motor electrical lines
    (2, 4, 6 x mains), input-shaft unbalance (1x, ~speed^2), a bearing tone (a non-integer
    order of the input shaft). Each channel hears each source through a gain drawn in
    0.5-1 and a random phase; shaft-synchronous phases are integrated over the speed.

    Calling it with ``(t0_s, n, fs, speed_rpm)`` gives the next ``(channels, n)`` block
    [m/s^2] at sample rate ``fs`` [Hz] from time ``t0_s`` [s].

    Parameters
    ----------
    conditions : RigConditions
        The amplitudes (``line_m_s2``, ``unbalance_m_s2``, ``bearing_m_s2``), mains
        frequency and bearing order.
    n_channels : int
        Accelerometer channels.
    rng : numpy.random.Generator
        Draws the gains and phases (the rig's seed).
    """

    def __init__(self, conditions: RigConditions, n_channels: int, rng: np.random.Generator):
        self.c = conditions
        self.gain = rng.uniform(0.5, 1.0, (3, n_channels))
        self.phase = rng.uniform(0, TWO_PI, (5, n_channels))
        self._shaft_rev = 0.0  # input-shaft revolutions at the start of the next read

    def __call__(self, t0_s: float, n: int, fs: float, speed_rpm: float) -> np.ndarray:
        c = self.c
        t = t0_s + np.arange(n) / fs
        rev = self._shaft_rev + np.arange(n) * rpm_to_hz(speed_rpm) / fs
        self._shaft_rev += n * rpm_to_hz(speed_rpm) / fs
        out = np.zeros((self.gain.shape[1], n))
        if c.line_m_s2 > 0:
            for j, h in enumerate((2, 4, 6)):
                out += (
                    self.gain[0][:, None]
                    * c.line_m_s2
                    / (j + 1)
                    * np.sin(TWO_PI * h * c.line_hz * t + self.phase[j][:, None])
                )
        if c.unbalance_m_s2 > 0:
            a = c.unbalance_m_s2 * (speed_rpm / 1500.0) ** 2
            out += self.gain[1][:, None] * a * np.sin(TWO_PI * rev + self.phase[3][:, None])
        if c.bearing_m_s2 > 0:
            out += (
                self.gain[2][:, None]
                * c.bearing_m_s2
                * np.sin(TWO_PI * c.bearing_order * rev + self.phase[4][:, None])
            )
        return out
