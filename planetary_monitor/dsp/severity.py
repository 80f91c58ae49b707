"""Vibration severity in the terms of ISO 20816 (ROS-free).

ISO 20816-1:2016 rates the broadband vibration of a machine by the RMS of the *velocity*
measured on its non-rotating parts over 10-1000 Hz (for machines above 600 r/min; 2-1000 Hz
below), in mm/s, and sorts it into four evaluation zones:

- **A**: newly commissioned machines;
- **B**: acceptable for unrestricted long-term operation;
- **C**: unsatisfactory for long-term operation; run for a limited period until a
  suitable opportunity for remedial action (our WARN);
- **D**: severe enough to cause damage (our ERROR).

The zone boundaries depend on the machine class; ISO 20816-3 (industrial machines above
15 kW, 120-30 000 r/min) tabulates them by *machine group* and *foundation*:

=========================================  ==========  =====  =====  =====
group                                      foundation   A/B    B/C    C/D
=========================================  ==========  =====  =====  =====
1: 300 kW - 50 MW, or shaft height >= 315   rigid        2.3    4.5    7.1
1                                           flexible     3.5    7.1   11.0
2: 15 - 300 kW, or 160 <= shaft height <315 rigid        1.4    2.8    4.5
2                                           flexible     2.3    4.5    7.1
=========================================  ==========  =====  =====  =====

(mm/s RMS; ISO 10816-3:2009 Table A.1/A.2, kept in ISO 20816-3:2022). A foundation is
*rigid* when the lowest natural frequency of machine and foundation in the measured
direction is at least 25 % above the main excitation (running speed), else *flexible*.
Gear units have their own part (ISO 20816-9 / ISO 8579-2); where it applies, pass its
boundaries as :class:`ZoneBoundaries` explicitly.

The velocity RMS is computed from an acceleration record in the frequency domain:

    v_rms^2 = integral_{f_lo}^{f_hi} S_a(f) / (2 pi f)^2 df

with ``S_a`` the Welch PSD of the acceleration [(m/s^2)^2/Hz] (Hann, 1 s segments or the
record if shorter), which is the RMS of the band-limited integrated signal without the
drift that integrating in time would accumulate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetary_monitor.dsp.spectrum import power_spectral_density
from planetary_monitor.errors import SeverityError
from planetary_monitor.units import hz_to_rad_s

__all__ = [
    'SeverityError',
    'ZoneBoundaries',
    'ISO_20816_3',
    'zone_boundaries',
    'velocity_rms_mm_s',
    'zone',
]


@dataclass(frozen=True)
class ZoneBoundaries:
    """Zone boundaries A/B, B/C, C/D of the velocity RMS [mm/s], increasing.

    Attributes
    ----------
    ab_mm_s, bc_mm_s, cd_mm_s : float
        The boundaries A/B < B/C < C/D [mm/s RMS], finite and > 0.
    source : str
        Where they come from (e.g. the ISO 20816-3 table).
    """

    ab_mm_s: float
    bc_mm_s: float
    cd_mm_s: float
    source: str = ''

    def __post_init__(self):
        values = (self.ab_mm_s, self.bc_mm_s, self.cd_mm_s)
        if not all(math.isfinite(v) and v > 0 for v in values) or not (
            self.ab_mm_s < self.bc_mm_s < self.cd_mm_s
        ):
            raise SeverityError(
                f'zone boundaries must be finite, > 0 and increasing (A/B < B/C < C/D), '
                f'got {values}'
            )


#: ISO 20816-3 zone boundaries [mm/s RMS] by (machine group, foundation).
ISO_20816_3 = {
    (1, 'rigid'): ZoneBoundaries(2.3, 4.5, 7.1, 'ISO 20816-3 group 1, rigid'),
    (1, 'flexible'): ZoneBoundaries(3.5, 7.1, 11.0, 'ISO 20816-3 group 1, flexible'),
    (2, 'rigid'): ZoneBoundaries(1.4, 2.8, 4.5, 'ISO 20816-3 group 2, rigid'),
    (2, 'flexible'): ZoneBoundaries(2.3, 4.5, 7.1, 'ISO 20816-3 group 2, flexible'),
}


def zone_boundaries(group: int, foundation: str) -> ZoneBoundaries:
    """The ISO 20816-3 zone boundaries of a machine group and foundation.

    Parameters
    ----------
    group : int
        Machine group, 1 or 2.
    foundation : str
        ``'rigid'`` or ``'flexible'``.

    Returns
    -------
    ZoneBoundaries
        The boundaries [mm/s RMS].

    Raises
    ------
    SeverityError
        For a group or foundation the standard has no table for.
    """
    key = (int(group), str(foundation).strip().lower())
    if key not in ISO_20816_3:
        raise SeverityError(
            f'no ISO 20816-3 zone table for machine group {group!r}, foundation '
            f'{foundation!r} (groups 1, 2; foundations rigid, flexible)'
        )
    return ISO_20816_3[key]


def velocity_rms_mm_s(
    accel_m_s2: np.ndarray,
    sample_rate_hz: float,
    f_lo_hz: float = 10.0,
    f_hi_hz: float = 1000.0,
) -> float:
    """Band-limited velocity RMS [mm/s] from an acceleration record [m/s^2].

    ``v_rms = 1000 sqrt(sum_{f_lo <= f_k <= f_hi} S_a(f_k) / (2 pi f_k)^2 df)`` (see the
    module docstring). For ``a = A sin(2 pi f t)`` with ``f`` inside the band this is
    ``1000 A / (2 pi f sqrt 2)``.

    Parameters
    ----------
    accel_m_s2 : ndarray
        Finite 1-D acceleration record [m/s^2], at least 1 / f_lo_hz long.
    sample_rate_hz : float
        Sampling rate [Hz]; the band must lie below its Nyquist frequency.
    f_lo_hz, f_hi_hz : float
        Band [Hz] (ISO 20816-1: 10-1000 Hz above 600 r/min, 2-1000 Hz below).
    """
    a = np.asarray(accel_m_s2, dtype=float)
    fs = float(sample_rate_hz)
    if not (0 < f_lo_hz < f_hi_hz):
        raise SeverityError(f'velocity band {f_lo_hz}-{f_hi_hz} Hz: need 0 < f_lo < f_hi')
    if f_hi_hz >= fs / 2:
        raise SeverityError(
            f'velocity band up to {f_hi_hz:g} Hz needs a sample rate above {2 * f_hi_hz:g} Hz '
            f'(got {fs:g} Hz)'
        )
    if a.ndim != 1 or not np.all(np.isfinite(a)):
        raise SeverityError('velocity RMS: need a finite 1-D acceleration record')
    if a.size < 2 * fs / f_lo_hz:
        raise SeverityError(
            f'velocity RMS: a record of {a.size / fs:.3g} s is too short to resolve '
            f'{f_lo_hz:g} Hz (need {2 / f_lo_hz:.3g} s)'
        )
    nperseg = int(min(a.size, max(2 * fs / f_lo_hz, fs)))
    psd = power_spectral_density(a, fs, window='hann', nperseg=nperseg, overlap=0.5)
    f = psd.frequency_hz
    band = (f >= f_lo_hz) & (f <= f_hi_hz)
    v2 = np.sum(psd.amplitude[band] / hz_to_rad_s(f[band]) ** 2) * psd.resolution_hz
    return 1000.0 * math.sqrt(float(v2))


def zone(velocity_mm_s: float, boundaries: ZoneBoundaries) -> str:
    """The evaluation zone of a velocity RMS.

    Parameters
    ----------
    velocity_mm_s : float
        Velocity RMS [mm/s].
    boundaries : ZoneBoundaries
        The zone boundaries [mm/s].

    Returns
    -------
    str
        ``'A'``, ``'B'``, ``'C'`` or ``'D'`` (a value on a boundary belongs to the upper
        zone).

    Raises
    ------
    SeverityError
        For a non-finite velocity.
    """
    v = float(velocity_mm_s)
    if not math.isfinite(v):
        raise SeverityError(f'velocity RMS {velocity_mm_s!r} is not finite')
    if v < boundaries.ab_mm_s:
        return 'A'
    if v < boundaries.bc_mm_s:
        return 'B'
    if v < boundaries.cd_mm_s:
        return 'C'
    return 'D'
