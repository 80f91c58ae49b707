"""The virtual test rig: the nonlinear gear model driving a housing transfer path (ROS-free).

A :class:`VirtualRig` is a :class:`~planetary_monitor.sources.SampleSource`: each
:meth:`~VirtualRig.read` integrates the nonlinear model
(:func:`planetary_monitor.gearbox.solvers.simulate`, state carried across reads, so the
response is continuous through speed changes and fault onsets) over the next samples at the
profile's speed, and turns the mesh forces into accelerometer signals:

1. **Transmission path of the planets** (McFadden & Smith 1985): an accelerometer on the
   housing above the ring at angle ``sensor_angle_deg`` hears the ring–planet mesh of
   planet n through a path whose gain depends on the planet's angle to the sensor,
   w_n(t) = ([1 + cos(phi_n(t) − theta_sensor)] / 2)^4 with phi_n = psi_n + carrier angle
   (the carrier angle comes from the model's own phase, so it is exact on any profile).
   The weighted dynamic mesh forces act along each mesh's line of action in the housing
   frame, (−sin(phi_n + alpha_r), cos(phi_n + alpha_r)): this is what produces the
   carrier (planet-pass) sidebands of real planetary gearboxes.
2. **Housing modes**: :class:`~planetary_monitor.sources.rig_parts.HousingPath`, a few damped
   resonances per channel, filtered with carried state.
3. **Sensor noise**: white Gaussian, ``noise_m_s2`` RMS, from a fixed seed.
4. **Rig conditions** (:class:`~planetary_monitor.sources.rig_parts.RigConditions`, all off
   by default, drawn from their own random stream of the seed so the clean rig's output
   does not change): random housing modes per sensor, other machinery (motor lines, shaft
   unbalance, a bearing tone), broadband noise at a chosen SNR, speed jitter, load steps
   (the model's mean load scaled), sensor gain drift.

The speed follows :class:`~planetary_monitor.sources.rig_parts.SpeedProfile`; faults from
:func:`~planetary_monitor.sources.rig_parts.parse_faults` switch the model to one with that tooth
fault at their start time (the gear set's ``faults`` list, with severity as given).
Within a read the speed is held at the profile's value at the read's midpoint; reads are
short (the sensor node reads 0.1 s), so a ramp is followed in steps of that length.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from planetary_monitor.gearbox.gearset import GearSet, gearset_from_dict, load_gearset
from planetary_monitor.gearbox.model import build_model
from planetary_monitor.gearbox.solvers import SimState, simulate, warm_up
from planetary_monitor.sources.base import SourceChunk, SourceError, parse_channels
from planetary_monitor.sources.rig_parts import (
    FaultEvent,
    HousingPath,
    OtherMachinery,
    RigConditions,
    SpeedJitter,
    SpeedProfile,
    parse_faults,
    random_modes,
)
from planetary_monitor.units import rpm_to_rad_s

__all__ = ['VirtualRig', 'WINDOW_POWER']

#: Exponent p of the planet-to-sensor path window w = ((1 + cos(angle)) / 2)^p. p = 1 would
#: not modulate at all for three equally spaced planets (the cos terms cancel); p = 4 gives a
#: window about 80 degrees wide (half power), as a sensor on a stiff ring hears mainly the
#: nearest planet.
WINDOW_POWER = 4


#: The reference run of ``snr_db`` (:func:`_steady_noise_free_rms`): the model's start-up
#: left out, then the RMS over this long a steady record [s].
REFERENCE_SETTLE_S = 3.0
REFERENCE_S = 1.0
_REFERENCE_CACHE: dict[tuple, np.ndarray] = {}


def _steady_noise_free_rms(
    gearset: GearSet,
    speed_rpm: float,
    sample_rate_hz: float,
    channels: tuple[str, ...],
    sensor_angle_deg: float,
    steps_per_period: int | None,
    conditions: RigConditions,
) -> np.ndarray:
    """RMS per channel of a healthy, noise-free, steady run of the rig at ``speed_rpm``
    [m/s^2] (kept per process: the runs of one rig share it)."""
    key = (
        repr(gearset.to_dict()),
        speed_rpm,
        sample_rate_hz,
        channels,
        sensor_angle_deg,
        steps_per_period,
        conditions,
    )
    if key not in _REFERENCE_CACHE:
        rig = VirtualRig(
            gearset,
            f'constant:{speed_rpm!r}',
            sample_rate_hz,
            channels,
            noise_m_s2=0.0,
            seed=0,
            sensor_angle_deg=sensor_angle_deg,
            steps_per_period=steps_per_period,
            conditions=conditions,
        )
        rig.read(int(round(REFERENCE_SETTLE_S * sample_rate_hz)))
        x = rig.read(int(round(REFERENCE_S * sample_rate_hz))).samples
        if len(_REFERENCE_CACHE) >= 32:
            _REFERENCE_CACHE.pop(next(iter(_REFERENCE_CACHE)))
        _REFERENCE_CACHE[key] = np.sqrt(np.mean((x - x.mean(axis=1, keepdims=True)) ** 2, 1))
    return _REFERENCE_CACHE[key]


class VirtualRig:
    """The simulated rig (see the module docstring).

    Parameters
    ----------
    gearset : GearSet or str, optional
        A planetary gear set, or the path or bundled name of one.
    profile : str, optional
        Speed profile (:class:`~planetary_monitor.sources.rig_parts.SpeedProfile` syntax,
        e.g. ``'constant:1500'``, ``'steps:1500@0,2000@20'``) [rev/min, s].
    sample_rate_hz : float, optional
        Sample rate f_s [Hz].
    channels : sequence of str or str, optional
        Accelerometer channels (x, y, z directions of the housing sensor).
    noise_m_s2 : float, optional
        RMS of the white sensor noise [m/s^2].
    fault : str, optional
        Fault schedule (``'sun:0.3@62'``: member, severity, onset [s]); '' for none.
    seed : int, optional
        Seed of the noise (and of the rig's random parts, see ``conditions``).
    sensor_angle_deg : float, optional
        Angle of the sensor on the housing above the ring [deg].
    steps_per_period : int, optional
        Integrator steps per mesh period (default the solver's).
    conditions : RigConditions or str, optional
        The rig's realism (housing modes, other machinery, noise at an SNR, speed jitter,
        load steps, gain drift); '' for a clean rig.

    Raises
    ------
    SourceError
        For a bad setting (naming it), or a gear set that is not a planetary stage.
    """

    def __init__(
        self,
        gearset: GearSet | str = 'dong2021',
        profile: str = 'constant:1500',
        sample_rate_hz: float = 25600.0,
        channels: Sequence[str] | str = ('accel_x', 'accel_y', 'accel_z'),
        noise_m_s2: float = 0.02,
        fault: str = '',
        seed: int = 0,
        sensor_angle_deg: float = 90.0,
        steps_per_period: int | None = None,
        conditions: RigConditions | str = '',
    ):
        try:
            self.gearset = load_gearset(gearset) if isinstance(gearset, str) else gearset
            self.profile = SpeedProfile.parse(profile)
            self.faults: tuple[FaultEvent, ...] = parse_faults(fault)
            self.conditions = (
                RigConditions.parse(conditions) if isinstance(conditions, str) else conditions
            )
        except ValueError as exc:
            raise SourceError(f'virtual rig: {exc}') from None
        if not self.gearset.is_planetary:
            raise SourceError(
                f'virtual rig: gear set {self.gearset.name!r} is not a planetary stage'
            )
        if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
            raise SourceError(f'virtual rig: sample_rate_hz must be > 0, got {sample_rate_hz!r}')
        if not (math.isfinite(noise_m_s2) and noise_m_s2 >= 0):
            raise SourceError(f'virtual rig: noise_m_s2 must be >= 0, got {noise_m_s2!r}')
        self.sample_rate_hz = float(sample_rate_hz)
        self.channels = parse_channels(channels, 'virtual rig: channels')
        self.noise_m_s2 = float(noise_m_s2)
        self.sensor_angle_rad = math.radians(sensor_angle_deg)
        self.steps_per_period = steps_per_period
        warm_up()  # compile the kernels before samples are due (compiling holds the GIL)
        self.seed = int(seed)
        self._rng = np.random.default_rng(seed)
        cond = self.conditions
        # the conditions' own streams: the rig's (modes, machinery) and the run's (jitter)
        rig_seed = int(seed) if cond.rig_seed < 0 else cond.rig_seed
        rig_rng = np.random.default_rng([rig_seed, 20816])
        run_rng = np.random.default_rng([int(seed), 20817])
        modes = (
            {
                c: random_modes(rig_rng, cond.housing_modes, self.sample_rate_hz)
                for c in self.channels
            }
            if cond.housing_modes
            else None
        )
        self._path = HousingPath(self.sample_rate_hz, self.channels, modes)
        self._machinery = OtherMachinery(cond, len(self.channels), rig_rng)
        self._drift = rig_rng.uniform(-1.0, 1.0, len(self.channels)) * cond.gain_drift_per_h
        self._jitter = SpeedJitter(cond.speed_jitter, run_rng)
        self._noise_rng = np.random.default_rng([int(seed), 10])
        self._models: dict[tuple, object] = {}
        self._state: SimState | None = None
        self._t = 0.0
        self._n = 0
        self._alpha_r = self.gearset.ring_pressure_angle_rad
        self._psi = np.asarray(self.gearset.planet_angles_rad)[:, None]
        self.last_speed_rpm = float(self.profile.speed_rpm(0.0))
        # the sensor noise from the rig's reference run, at start-up rather than in a read
        self._snr_sigma = (
            self._snr_reference_rms() * 10.0 ** (-cond.snr_db / 20.0)
            if math.isfinite(cond.snr_db)
            else np.zeros(len(self.channels))
        )

    # ------------------------------------------------------------------ helpers
    def active_faults(self, t_s: float) -> tuple[FaultEvent, ...]:
        """The faults switched on at a time.

        Parameters
        ----------
        t_s : float
            Rig time [s].

        Returns
        -------
        tuple of FaultEvent
            The faults whose onset is at or before ``t_s``.
        """
        return tuple(f for f in self.faults if f.start_s <= t_s)

    def _model(self, faults: tuple[FaultEvent, ...], load: float = 1.0):
        key = (tuple((f.member, f.severity) for f in faults), load)
        if key not in self._models:
            gs = self.gearset
            if faults or load != 1.0:
                raw = gs.to_dict()
                raw['faults'] = list(raw.get('faults', [])) + [
                    {'member': f.member, 'severity': f.severity} for f in faults
                ]
                if load != 1.0:
                    exc = dict(raw.get('excitation') or {})
                    if exc.get('input_torque_n_m') is not None:
                        exc['input_torque_n_m'] = float(exc['input_torque_n_m']) * load
                    else:
                        exc['mean_force'] = float(exc.get('mean_force', 1.0)) * load
                    raw['excitation'] = exc
                gs = gearset_from_dict(raw, gs.source)
            self._models[key] = build_model(gs)
        return self._models[key]

    @property
    def snr_noise_m_s2(self) -> np.ndarray:
        """The standard deviation of the broadband sensor noise of ``snr_db``, per channel,

            sigma_c = rms_c 10^(-snr_db / 20)    [m/s^2],

        with ``rms_c`` the channel's reference RMS (:class:`~planetary_monitor.sources.
        rig_parts.RigConditions`); zeros without ``snr_db``. Computed when the rig is built
        (one short noise-free run of the rig, shared by the rig's runs in a process), so
        that no read of a live source waits for it."""
        return self._snr_sigma

    def _snr_reference_rms(self) -> np.ndarray:
        """Per channel, the RMS of this rig's healthy noise-free vibration in steady state
        at ``conditions.snr_reference_rpm`` (0: the profile's highest speed) [m/s^2]: the
        reference of ``snr_db`` (:class:`~planetary_monitor.sources.rig_parts.
        RigConditions`), shared by every run of the rig: this rig's arguments of the
        reference run, handed to :func:`_steady_noise_free_rms`."""
        cond = self.conditions
        ref = cond.snr_reference_rpm or max(self.profile.speeds_rpm)
        rig_seed = self.seed if cond.rig_seed < 0 else cond.rig_seed
        return _steady_noise_free_rms(
            self.gearset,
            float(ref),
            self.sample_rate_hz,
            self.channels,
            math.degrees(self.sensor_angle_rad),
            self.steps_per_period,
            replace(
                cond,
                rig_seed=rig_seed,
                snr_db=math.inf,
                speed_jitter=0.0,
                load_steps='',
                gain_drift_per_h=0.0,
            ),
        )

    @property
    def time_s(self) -> float:
        """Rig time of the next sample [s]."""
        return self._t

    # ------------------------------------------------------------------ source protocol
    def read(self, n_samples: int) -> SourceChunk:
        """The next samples of every channel and the input speed.

        Parameters
        ----------
        n_samples : int
            Samples per channel.

        Returns
        -------
        SourceChunk
            Accelerations [m/s^2] and the mean input speed over the samples [rad/s].
        """
        n = int(n_samples)
        if n <= 0:
            return SourceChunk(
                np.zeros((len(self.channels), 0)), float(rpm_to_rad_s(self.last_speed_rpm))
            )
        duration = n / self.sample_rate_hz
        t0 = self._t
        t_mid = t0 + duration / 2
        speed_rpm = float(self.profile.speed_rpm(t_mid)) * (1.0 + self._jitter(t_mid))
        self.last_speed_rpm = speed_rpm
        model = self._model(self.active_faults(t0), self.conditions.load_factor(t0))
        if speed_rpm <= 0:
            accel = self._rng.standard_normal((len(self.channels), n)) * self.noise_m_s2
            self._advance(n)
            return SourceChunk(accel, 0.0)
        result = simulate(
            model,
            speed_rpm,
            duration_s=duration,
            initial_state=self._state,
            sample_rate_hz=self.sample_rate_hz,
            steps_per_period=self.steps_per_period,
        )
        self._state = result.state
        forces = result.mesh_force_n()['ring_planet']  # (N, n) along each line of action
        phi = self._psi + model.carrier_angle_rad(result.phase_cycles)[None, :]
        weight = (0.5 * (1.0 + np.cos(phi - self.sensor_angle_rad))) ** WINDOW_POWER
        wf = weight * forces
        fx = np.sum(-np.sin(phi + self._alpha_r) * wf, axis=0)
        fy = np.sum(np.cos(phi + self._alpha_r) * wf, axis=0)
        accel = self._path(np.vstack([fx, fy]))
        cond = self.conditions
        if not cond.is_clean:
            accel += self._machinery(t0, n, self.sample_rate_hz, speed_rpm)
            if math.isfinite(cond.snr_db):
                sigma = self.snr_noise_m_s2
                accel += self._noise_rng.standard_normal(accel.shape) * sigma[:, None]
            if cond.gain_drift_per_h:
                t = t0 + np.arange(n) / self.sample_rate_hz
                accel *= 1.0 + self._drift[:, None] * t[None, :] / 3600.0
        if self.noise_m_s2:
            accel += self._rng.standard_normal(accel.shape) * self.noise_m_s2
        self._advance(n)
        return SourceChunk(accel, float(rpm_to_rad_s(speed_rpm)))

    def at_sample_rate(self, sample_rate_hz: float, seed: int) -> VirtualRig:
        """The same rig, continued from this one's time and model state, at another rate.

        As a DAQ reconfigured mid-run; the housing filters start afresh.

        Parameters
        ----------
        sample_rate_hz : float
            The new sample rate [Hz].
        seed : int
            Seed of the new rig's noise.

        Returns
        -------
        VirtualRig
            The continued rig.
        """
        new = VirtualRig(
            self.gearset,
            self.profile.spec,
            sample_rate_hz,
            self.channels,
            self.noise_m_s2,
            '',
            seed,
            math.degrees(self.sensor_angle_rad),
            self.steps_per_period,
            self.conditions,
        )
        new.faults = self.faults
        new._models = self._models
        new._state = self._state
        new._n = int(round(self._t * new.sample_rate_hz))
        new._t = new._n / new.sample_rate_hz
        return new

    def _advance(self, n: int) -> None:
        self._n += n
        self._t = self._n / self.sample_rate_hz

    def close(self) -> None:
        """Drop the cached models."""
        self._models.clear()
