"""Units of the project, in one place: rotational speed and frequency conversions.

Speeds on the wire are rad/s (``sensor_msgs/JointState.velocity``); gear sets, the command
line and the reports speak rev/min; spectra are in Hz. Every conversion goes through here.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    'TWO_PI',
    'hz_to_rad_s',
    'hz_to_rpm',
    'rad_s_to_hz',
    'rad_s_to_rpm',
    'rpm_to_hz',
    'rpm_to_rad_s',
]

#: 2 pi, the one definition of the package (radians per revolution or per cycle).
TWO_PI = 2.0 * math.pi


def rpm_to_rad_s(rpm: float | np.ndarray) -> float | np.ndarray:
    """Convert a rotational speed from rev/min to rad/s: omega = 2 pi n / 60.

    Parameters
    ----------
    rpm : float or ndarray
        Speed n [rev/min].

    Returns
    -------
    float or ndarray
        Speed omega [rad/s].
    """
    return rpm * (TWO_PI / 60.0)


def rad_s_to_rpm(rad_s: float | np.ndarray) -> float | np.ndarray:
    """Convert a rotational speed from rad/s to rev/min: n = 60 omega / (2 pi).

    Parameters
    ----------
    rad_s : float or ndarray
        Speed omega [rad/s].

    Returns
    -------
    float or ndarray
        Speed n [rev/min].
    """
    return rad_s * (60.0 / TWO_PI)


def rpm_to_hz(rpm: float | np.ndarray) -> float | np.ndarray:
    """Convert a shaft speed [rev/min] to its rotation frequency [Hz]: f = n / 60.

    Parameters
    ----------
    rpm : float or ndarray
        Speed n [rev/min].

    Returns
    -------
    float or ndarray
        Rotation frequency f [Hz].
    """
    return rpm / 60.0


def hz_to_rpm(hz: float | np.ndarray) -> float | np.ndarray:
    """Convert a rotation frequency [Hz] to a shaft speed [rev/min]: n = 60 f.

    Parameters
    ----------
    hz : float or ndarray
        Rotation frequency f [Hz].

    Returns
    -------
    float or ndarray
        Speed n [rev/min].
    """
    return hz * 60.0


def rad_s_to_hz(rad_s: float | np.ndarray) -> float | np.ndarray:
    """Convert an angular frequency [rad/s] to a frequency [Hz]: f = omega / (2 pi).

    Parameters
    ----------
    rad_s : float or ndarray
        Angular frequency omega [rad/s].

    Returns
    -------
    float or ndarray
        Frequency f [Hz].
    """
    return rad_s / TWO_PI


def hz_to_rad_s(hz: float | np.ndarray) -> float | np.ndarray:
    """Convert a frequency [Hz] to an angular frequency [rad/s]: omega = 2 pi f.

    Parameters
    ----------
    hz : float or ndarray
        Frequency f [Hz].

    Returns
    -------
    float or ndarray
        Angular frequency omega [rad/s].
    """
    return hz * TWO_PI
