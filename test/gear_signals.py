"""Synthetic planetary-gear vibration for pipeline tests (McFadden-style AM of the mesh
harmonics), independent of the nonlinear model: carrier rotation modulates the mesh
tone at the planet-pass frequency; a local fault adds modulation at its fault frequency,
seen through the path of the planet that carries it (McFadden & Smith 1985): a ring fault
is met by every planet at the same place under the sensor (constant gain), a sun fault by
each planet in turn at its own angle to the sensor, a planet fault by one planet carried
round the sensor."""

from __future__ import annotations

import numpy as np

from planetary_monitor.blocks import SampleBlock
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.units import rpm_to_rad_s


def fault_pulses(t_s, fault_hz, width_cycles=0.1):
    """A local fault's modulation: a raised-cosine pulse ``width_cycles`` of a fault period
    wide, once per period, peak 1 (a comb of lines at every multiple of ``fault_hz``)."""
    phase = np.mod(t_s * fault_hz, 1.0)
    d = np.minimum(phase, 1.0 - phase) / width_cycles
    return np.where(d < 0.5, 0.5 * (1.0 + np.cos(2 * np.pi * d)), 0.0)


def path_gain(k, t_s, member):
    """Gain of the path from the planet that meets a ``member`` fault to a sensor at angle
    0: ``((1 + cos(angle)) / 2)^2`` of that planet's angle to the sensor (carrier angle
    ``2 pi f_c t`` plus the planet's place ``2 pi i / N``; a sun fault's i-th event is on
    planet ``i mod N``); 1 for a ring fault (the ring is fixed)."""
    t = np.asarray(t_s, dtype=float)
    if member == 'ring':
        return np.ones_like(t)
    angle = 2 * np.pi * k.carrier_hz * t
    if member == 'sun':
        event = np.floor(t * k.fault_hz['sun'] + 0.5)
        angle = angle + 2 * np.pi * np.mod(event, k.n_planets) / k.n_planets
    return (0.5 * (1.0 + np.cos(angle))) ** 2


def gear_signal(
    gearset,
    t_s,
    speed_rpm,
    fault=None,
    fault_depth=0.5,
    noise=0.05,
    rng=None,
    harmonics=(1.0, 0.4, 0.2),
    level=1.0,
):
    """Acceleration-like signal [m/s^2] at times ``t_s`` for a constant speed; a ``fault``
    (member name) modulates the mesh by ``1 - fault_depth x`` :func:`fault_pulses`."""
    k = kinematics(gearset, speed_rpm)
    am = 1.0 + 0.3 * np.cos(2 * np.pi * k.planet_pass_hz * t_s)
    if fault:
        am = am * (
            1.0 - fault_depth * fault_pulses(t_s, k.fault_hz[fault]) * path_gain(k, t_s, fault)
        )
    x = sum(
        a * np.sin(2 * np.pi * (h + 1) * k.mesh_hz * t_s + 0.3 * h)
        for h, a in enumerate(harmonics)
    )
    x = level * am * x
    if noise:
        rng = rng or np.random.default_rng(0)
        x = x + noise * rng.standard_normal(np.shape(t_s))
    return x


class BlockStream:
    """Cuts a signal into consecutive wire-format blocks."""

    def __init__(self, sample_rate_hz=8192.0, block_s=0.25, channels=('accel_x',)):
        self.fs = sample_rate_hz
        self.n = int(round(block_s * sample_rate_hz))
        self.channels = channels
        self.seq = 0
        self.t0 = 0.0

    def next(self, fn, speed_rpm, *, skip=0):
        """The next block of ``fn(t)``; ``skip`` drops that many blocks first (a gap)."""
        for _ in range(skip):
            self.seq += 1
            self.t0 += self.n / self.fs
        t = self.t0 + np.arange(self.n) / self.fs
        x = np.atleast_2d(fn(t))
        if x.shape[0] != len(self.channels):
            x = np.repeat(x[:1], len(self.channels), axis=0)
        block = SampleBlock(
            self.t0, self.fs, self.seq, float(rpm_to_rad_s(speed_rpm)), self.channels, x
        )
        self.seq += 1
        self.t0 += self.n / self.fs
        return block
