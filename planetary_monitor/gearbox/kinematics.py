"""Kinematics of a planetary stage with the sun as input and the ring fixed.

All frequencies in Hz (cycles per second), the input speed in rpm. Equations of the
seed paper (Dong et al. 2021):

- Eq. 10: sun rotation f_s = n / 60
- Eq. 11: carrier rotation f_c = f_s / (1 + Z_r / Z_s) = f_s Z_s / (Z_s + Z_r)
- Eq. 9:  mesh frequency f_m = Z_r f_c = (f_s - f_c) Z_s

and the standard local-fault frequencies of planetary sets (e.g. Feng & Zuo, MSSP 2012),
as seen by a sensor on the housing:

- sun tooth fault:    N f_m / Z_s  (the faulty tooth meets the N planets once per sun turn
  relative to the carrier)
- planet tooth fault: f_m / Z_p  (once per planet turn relative to the carrier, on one flank;
  the same tooth meets sun and ring, so impacts recur at 2 f_m / Z_p)
- ring tooth fault:   N f_m / Z_r = N f_c  (each planet passes the faulty tooth once per
  carrier turn)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planetary_monitor.gearbox.gearset import GearSet, GearSetError
from planetary_monitor.units import rpm_to_hz

__all__ = [
    'Kinematics',
    'ParallelKinematics',
    'kinematics',
    'FRACTIONAL_MESH_ORDERS',
    'sideband_lines',
    'rpm_from_mesh_hz',
]

#: Fractions of f_m at which the paper's Tables 4-6 report spectral peaks.
FRACTIONAL_MESH_ORDERS = (0.25, 0.5, 0.75, 1.0)


class _MeshLines:
    """The mesh lines shared by both kinds of stage: f_m harmonics, fractions and sidebands
    (needs ``mesh_hz`` and ``sideband_spacing_hz``)."""

    mesh_hz: float
    sideband_spacing_hz: float
    fault_hz: dict[str, float]

    def _describe(self) -> dict:
        raise NotImplementedError

    @property
    def fractional_mesh_hz(self) -> list[float]:
        """0.25, 0.5, 0.75 and 1.0 x f_m (the peaks of the paper's Tables 4-6)."""
        return [k * self.mesh_hz for k in FRACTIONAL_MESH_ORDERS]

    def mesh_harmonics_hz(self, n_harmonics: int = 3) -> list[float]:
        """The mesh harmonics k f_m [Hz], k = 1..n_harmonics.

        Parameters
        ----------
        n_harmonics : int, optional
            Number of harmonics.

        Returns
        -------
        list of float
            k f_m [Hz].
        """
        return [k * self.mesh_hz for k in range(1, n_harmonics + 1)]

    def sidebands(
        self, n_harmonics: int = 3, n_sidebands: int = 3, spacing_hz: float | None = None
    ) -> list[dict]:
        """Mesh harmonics with their sidebands k f_m +- j s.

        Parameters
        ----------
        n_harmonics : int, optional
            Mesh harmonics k = 1..n_harmonics.
        n_sidebands : int, optional
            Sidebands j = 1..n_sidebands on each side.
        spacing_hz : float, optional
            Sideband spacing s [Hz]; default ``sideband_spacing_hz``: the carrier frequency
            f_c of a planetary stage, the input-shaft frequency of a parallel stage.

        Returns
        -------
        list of dict
            As :func:`sideband_lines`.
        """
        s = self.sideband_spacing_hz if spacing_hz is None else spacing_hz
        return sideband_lines(self.mesh_hz, s, n_harmonics, n_sidebands)

    def to_dict(self, n_harmonics: int = 3, n_sidebands: int = 3) -> dict:
        """JSON-ready summary (the `kinematics --json` document).

        Parameters
        ----------
        n_harmonics : int, optional
            Mesh harmonics listed.
        n_sidebands : int, optional
            Sidebands per side and harmonic.

        Returns
        -------
        dict
            Teeth, speeds and every characteristic frequency [Hz].
        """
        return {
            **self._describe(),
            'fault_hz': self.fault_hz,
            'fractional_mesh_hz': self.fractional_mesh_hz,
            'mesh_harmonics': self.sidebands(n_harmonics, n_sidebands),
        }


@dataclass(frozen=True)
class Kinematics(_MeshLines):
    """Characteristic frequencies [Hz] of a planetary stage at one input speed.

    Sun input, ring fixed (Eqs. 9-11 of the paper); the properties give f_s, f_c, f_m and the
    fault frequencies.

    Attributes
    ----------
    speed_rpm : float
        Input (sun) speed n [rev/min].
    sun_teeth, planet_teeth, ring_teeth : int
        Tooth numbers Z_s, Z_p, Z_r.
    n_planets : int
        Number of planets N.
    """

    speed_rpm: float
    sun_teeth: int
    planet_teeth: int
    ring_teeth: int
    n_planets: int

    @property
    def sun_hz(self) -> float:
        """Absolute sun rotation frequency f_s = n / 60 (Eq. 10)."""
        return rpm_to_hz(self.speed_rpm)

    @property
    def input_hz(self) -> float:
        """Input (reference) shaft frequency: the sun's, f_s."""
        return self.sun_hz

    @property
    def sideband_spacing_hz(self) -> float:
        """Spacing of the mesh sidebands of a healthy set: f_c."""
        return self.carrier_hz

    @property
    def carrier_hz(self) -> float:
        """Carrier rotation frequency f_c = f_s Z_s / (Z_s + Z_r) (Eq. 11)."""
        return self.sun_hz * self.sun_teeth / (self.sun_teeth + self.ring_teeth)

    @property
    def mesh_hz(self) -> float:
        """Gear-mesh frequency f_m = Z_r f_c (Eq. 9)."""
        return self.ring_teeth * self.carrier_hz

    @property
    def sun_relative_hz(self) -> float:
        """Sun rotation relative to the carrier, f_s - f_c = f_m / Z_s."""
        return self.sun_hz - self.carrier_hz

    @property
    def planet_spin_hz(self) -> float:
        """Planet spin relative to the carrier, f_m / Z_p (magnitude; opposite to the sun)."""
        return self.mesh_hz / self.planet_teeth

    @property
    def planet_absolute_hz(self) -> float:
        """Planet absolute rotation f_c - f_m / Z_p, signed (positive = sun direction)."""
        return self.carrier_hz - self.planet_spin_hz

    @property
    def planet_pass_hz(self) -> float:
        """Planet-pass frequency N f_c (a housing sensor sees a planet go by)."""
        return self.n_planets * self.carrier_hz

    @property
    def mesh_per_input_rev(self) -> float:
        """Mesh cycles per input (sun) turn, f_m / f_s = Z_s Z_r / (Z_s + Z_r)."""
        return self.sun_teeth * self.ring_teeth / (self.sun_teeth + self.ring_teeth)

    @property
    def gear_ratio(self) -> float:
        """Speed ratio sun : carrier, 1 + Z_r / Z_s."""
        return 1.0 + self.ring_teeth / self.sun_teeth

    @property
    def fault_hz(self) -> dict[str, float]:
        """Local tooth-fault frequencies {'sun', 'planet', 'ring'} [Hz] (module docstring)."""
        return {
            'sun': self.n_planets * self.mesh_hz / self.sun_teeth,
            'planet': self.mesh_hz / self.planet_teeth,
            'ring': self.n_planets * self.mesh_hz / self.ring_teeth,
        }

    def _describe(self) -> dict:
        """The stage's own entries of :meth:`to_dict` (teeth, speeds, frequencies)."""
        return {
            'speed_rpm': self.speed_rpm,
            'kind': 'planetary',
            'teeth': {'sun': self.sun_teeth, 'planet': self.planet_teeth, 'ring': self.ring_teeth},
            'n_planets': self.n_planets,
            'gear_ratio': self.gear_ratio,
            'sun_hz': self.sun_hz,
            'carrier_hz': self.carrier_hz,
            'mesh_hz': self.mesh_hz,
            'sun_relative_hz': self.sun_relative_hz,
            'planet_spin_hz': self.planet_spin_hz,
            'planet_absolute_hz': self.planet_absolute_hz,
            'planet_pass_hz': self.planet_pass_hz,
            'input_hz': self.input_hz,
        }


def sideband_lines(
    mesh_hz: float, spacing_hz: float, n_harmonics: int, n_sidebands: int
) -> list[dict]:
    """Lines k f_m + j s for k = 1..n_harmonics, j = -n_sidebands..n_sidebands.

    Parameters
    ----------
    mesh_hz : float
        Mesh frequency f_m [Hz].
    spacing_hz : float
        Sideband spacing s [Hz].
    n_harmonics : int
        Number of mesh harmonics (>= 1).
    n_sidebands : int
        Sidebands per side (>= 0).

    Returns
    -------
    list of dict
        ``{'harmonic': k, 'order': j, 'frequency_hz': k f_m + j s}`` (j = 0 is the harmonic
        itself); lines at or below 0 Hz are left out.
    """
    if n_harmonics < 1 or n_sidebands < 0:
        raise ValueError('need n_harmonics >= 1 and n_sidebands >= 0')
    out = []
    for k in range(1, n_harmonics + 1):
        for j in range(-n_sidebands, n_sidebands + 1):
            f = k * mesh_hz + j * spacing_hz
            if f > 0:
                out.append({'harmonic': k, 'order': j, 'frequency_hz': f})
    return out


@dataclass(frozen=True)
class ParallelKinematics(_MeshLines):
    """Characteristic frequencies [Hz] of a single parallel-shaft stage.

    The input (reference) shaft turns at n / 60; the pinion shaft at f_1, the gear shaft at
    f_2 = f_1 Z_1 / Z_2, the mesh at f_m = Z_1 f_1 = Z_2 f_2. A local tooth fault on the pinion
    (gear) recurs once per pinion (gear) turn, so its fault frequency, and the spacing of the
    sidebands it raises around the mesh harmonics, is f_1 (f_2).

    Attributes
    ----------
    speed_rpm : float
        Input (reference) shaft speed n [rev/min].
    pinion_teeth, gear_teeth : int
        Tooth numbers Z_1, Z_2.
    input : str
        The input shaft, ``'pinion'`` or ``'gear'``.
    """

    speed_rpm: float
    pinion_teeth: int
    gear_teeth: int
    input: str = 'pinion'

    @property
    def input_hz(self) -> float:
        return rpm_to_hz(self.speed_rpm)

    @property
    def pinion_hz(self) -> float:
        return (
            self.input_hz
            if self.input == 'pinion'
            else self.input_hz * self.gear_teeth / self.pinion_teeth
        )

    @property
    def gear_hz(self) -> float:
        return self.pinion_hz * self.pinion_teeth / self.gear_teeth

    @property
    def mesh_hz(self) -> float:
        return self.pinion_teeth * self.pinion_hz

    @property
    def sideband_spacing_hz(self) -> float:
        return self.input_hz

    @property
    def mesh_per_input_rev(self) -> int:
        """Mesh cycles per input turn, f_m / f_in: the input wheel's tooth count."""
        return self.pinion_teeth if self.input == 'pinion' else self.gear_teeth

    @property
    def fault_hz(self) -> dict[str, float]:
        return {'pinion': self.pinion_hz, 'gear': self.gear_hz}

    def _describe(self) -> dict:
        """The stage's own entries of :meth:`to_dict` (teeth, speeds, frequencies)."""
        return {
            'speed_rpm': self.speed_rpm,
            'kind': 'parallel',
            'teeth': {'pinion': self.pinion_teeth, 'gear': self.gear_teeth},
            'input': self.input,
            'gear_ratio': self.gear_teeth / self.pinion_teeth,
            'input_hz': self.input_hz,
            'pinion_hz': self.pinion_hz,
            'gear_hz': self.gear_hz,
            'mesh_hz': self.mesh_hz,
        }


def kinematics(gearset: GearSet, speed_rpm: float) -> Kinematics | ParallelKinematics:
    """Characteristic frequencies of a gear set at an input speed.

    Parameters
    ----------
    gearset : GearSet
        A planetary, parallel or mesh-oscillator gear set.
    speed_rpm : float
        Input speed n [rev/min] (the sun of a planetary stage; the input shaft of a
        parallel stage), finite and >= 0.

    Returns
    -------
    Kinematics or ParallelKinematics
        The frequencies [Hz].

    Raises
    ------
    ValueError
        For a negative or non-finite speed, or an oscillator gear set (no teeth).
    """
    speed_rpm = float(speed_rpm)
    if not math.isfinite(speed_rpm) or speed_rpm < 0:
        raise ValueError(f'speed_rpm must be finite and >= 0, got {speed_rpm!r}')
    if gearset.kind == 'oscillator':
        raise GearSetError(
            gearset.source, 'kind', 'an oscillator gear set has no gears, hence no kinematics'
        )
    g = gearset.geometry
    if gearset.kind == 'mesh_oscillators':  # the stage's tooth numbers, one planet's meshes
        return Kinematics(speed_rpm, g.sun_teeth, g.planet_teeth, g.ring_teeth, 1)
    if not gearset.is_planetary:
        return ParallelKinematics(speed_rpm, g.pinion_teeth, g.gear_teeth, g.input)
    return Kinematics(speed_rpm, g.sun_teeth, g.planet_teeth, g.ring_teeth, gearset.n_planets)


def rpm_from_mesh_hz(gearset: GearSet, mesh_hz: float) -> float:
    """Input speed at which the mesh frequency is ``mesh_hz`` (inverse of Eqs. 9-11).

    Parameters
    ----------
    gearset : GearSet
        The gear set.
    mesh_hz : float
        Mesh frequency f_m [Hz].

    Returns
    -------
    float
        Input speed n [rev/min].
    """
    return mesh_hz / kinematics(gearset, 1.0).mesh_hz  # f_m is linear in n
