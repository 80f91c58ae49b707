"""Building blocks of the virtual test rig (ROS-free): speed profiles, fault schedules
and the housing transfer path from gear forces to accelerometer signals.

Profiles and faults are given as short strings so they fit a ROS parameter:

- speed profile (rpm): ``constant:1500``; ``ramp:1000:3000:60`` (1000 → 3000 rpm over
  60 s, then held); ``steps:1500@0,2000@20,2500@40`` (rpm@start_s, held until the next).
- fault: ``''`` (healthy) or ``member:severity@start_s`` with member sun|planet|ring,
  severity the relative mesh-stiffness loss (0..1), e.g. ``sun:0.3@20``; several faults
  separated by commas; ``@start_s`` may be left out (from the start).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from planetary_monitor.errors import ProfileError
from planetary_monitor.units import hz_to_rad_s, rpm_to_hz

__all__ = ['SpeedProfile', 'FaultEvent', 'parse_faults', 'HousingPath', 'ProfileError']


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
    """Input speed [rpm] as a function of time [s] (piecewise linear)."""

    times_s: tuple[float, ...]
    speeds_rpm: tuple[float, ...]
    spec: str = ''

    @classmethod
    def parse(cls, spec: str) -> SpeedProfile:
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
        """Speed at time(s) ``t_s`` [rpm]; held constant after the last point."""
        return np.interp(t_s, self.times_s, self.speeds_rpm)

    def revolutions(self, t0_s: float, t1_s: float) -> float:
        """Input-shaft revolutions between two times (exact for the piecewise-linear profile)."""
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
        return self.times_s[-1]


@dataclass(frozen=True)
class FaultEvent:
    member: str
    severity: float
    start_s: float


def parse_faults(spec: str) -> tuple[FaultEvent, ...]:
    """``'sun:0.3@20,ring:0.2'`` → fault events (``''`` → none)."""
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


class HousingPath:
    """Linear transfer from the force on the housing (x, y) [N] to accelerometer signals
    [m/s^2]: for each channel a sum of damped modes

        H(s) = sum_i g_i s^2 / (s^2 + 2 zeta_i w_i s + w_i^2),

    discretised with the bilinear transform (pre-warped at each w_i) and filtered with
    carried state, so consecutive blocks join without transients. Channel c sees the force
    component along its direction: x, y, or a 45° mix for other names.
    """

    def __init__(self, sample_rate_hz: float, channels: tuple[str, ...]):
        self.fs = float(sample_rate_hz)
        self.channels = tuple(channels)
        self._sos = []
        self._zi = []
        self._direction = []
        nyq = self.fs / 2
        for i, name in enumerate(self.channels):
            modes = DEFAULT_MODES.get(name) or tuple(
                Resonance(f * (1 + 0.13 * i), z, g)
                for f, z, g in ((2000.0, 0.04, 0.05), (4500.0, 0.05, 0.03))
            )
            sections = []
            for m in modes:
                if m.frequency_hz >= 0.9 * nyq:
                    continue
                w = hz_to_rad_s(m.frequency_hz)
                # Bilinear transform pre-warped at w: s = k (z - 1) / (z + 1), k = w / tan(w / (2 fs)).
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
