"""The predicted mesh response the simulator publishes (ROS-free).

The steady-state periodic mesh deflections of the nonlinear model at one speed
(:func:`planetary_monitor.gearbox.steady_state.steady_state`), as one period of a
:class:`~planetary_monitor.sources.PeriodicResponse` that a
:class:`~planetary_monitor.sources.PeriodicResponseSource` tiles on the time axis,
continuously in phase. Used by ``simulator_node`` and by the bundled-bag generator.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.sources.base import SourceChunk, SourceError
from planetary_monitor.units import TWO_PI, rpm_to_rad_s

__all__ = [
    'PeriodicResponse',
    'PeriodicResponseSource',
    'mesh_channels',
    'compute_response',
    'response_from_steady_state',
]


def mesh_channels(n_planets: int) -> tuple[str, ...]:
    """Channel names of the predicted mesh deflections.

    Parameters
    ----------
    n_planets : int
        Number of planets N.

    Returns
    -------
    tuple of str
        ``sun_planet_1..N, ring_planet_1..N``.
    """
    return tuple(f'sun_planet_{i + 1}' for i in range(n_planets)) + tuple(
        f'ring_planet_{i + 1}' for i in range(n_planets)
    )


def compute_response(model, speed_rpm: float, **options: Any) -> PeriodicResponse:
    """The steady-state periodic mesh deflections [m] of ``model`` at ``speed_rpm``.

    Adapter between :func:`planetary_monitor.gearbox.steady_state.steady_state` (``options``:
    ``transient_periods``, ``kept_periods``, ``samples_per_period``) and the node: the last
    period of the kept window of every sun-planet and ring-planet mesh deflection
    (``SteadyState.mesh_deflection_m``; a response that is not periodic contributes its
    whole kept window), laid on the time axis with the kinematic mesh frequency (the
    physical f_m, whatever the model's excitation convention).

    Parameters
    ----------
    model : NonlinearModel
        The gear model.
    speed_rpm : float
        Input speed n [rev/min].
    **options
        Passed to :func:`~planetary_monitor.gearbox.steady_state.steady_state`.

    Returns
    -------
    PeriodicResponse
        One period of the mesh deflections delta - e [m].
    """
    from planetary_monitor.gearbox.steady_state import steady_state  # noqa: PLC0415 - heavy, lazy

    return response_from_steady_state(model, steady_state(model, speed_rpm, **options))


def response_from_steady_state(model, st) -> PeriodicResponse:
    """:class:`PeriodicResponse` of one period of a ``SteadyState``.

    Parameters
    ----------
    model : NonlinearModel
        The model the steady state was computed with.
    st : SteadyState
        The steady state (with a sampled time history).

    Returns
    -------
    PeriodicResponse
        Its last period (its kept window if it is not periodic) of mesh deflections [m].
    """
    sp = np.atleast_2d(np.asarray(st.mesh_deflection_m['sun_planet'], dtype=float))
    rp = np.atleast_2d(np.asarray(st.mesh_deflection_m['ring_planet'], dtype=float))
    samples = np.vstack((sp, rp))
    spp = st.samples_per_period
    if spp < 1 or samples.shape[1] < spp:
        raise ValueError('the steady state has no sampled time history (samples_per_period 0)')
    period = int(st.period) if st.period else int(st.kept_periods)
    period = min(period, samples.shape[1] // spp)
    one = samples[:, samples.shape[1] - period * spp :]
    mesh_hz = kinematics(model.gearset, st.speed).mesh_hz
    return PeriodicResponse(
        mesh_channels(sp.shape[0]), one, float(period), mesh_hz, float(rpm_to_rad_s(st.speed))
    )


# --------------------------------------------------------------------------- predictions
@dataclass(frozen=True)
class PeriodicResponse:
    """One period of a steady-state periodic response, to be laid on a time axis.

    Attributes
    ----------
    channels
        channel names (e.g. ``sun_planet_1, ..., ring_planet_1, ...``).
    samples
        float64 ``(channels, S)``: S equally spaced samples over one period,
        starting at mesh phase 0 (the end point excluded).
    period_cycles
        the period in mesh cycles (1, or more for a subharmonic or a
        fault-modulated response).
    mesh_hz
        the mesh frequency [Hz] that maps mesh cycles to time.
    speed_rad_s
        the input speed the response was computed for [rad/s].
    """

    channels: tuple[str, ...]
    samples: np.ndarray
    period_cycles: float
    mesh_hz: float
    speed_rad_s: float

    @property
    def period_s(self) -> float:
        return self.period_cycles / self.mesh_hz


class PeriodicResponseSource:
    """A :class:`SampleSource` that tiles a :class:`PeriodicResponse` at ``sample_rate_hz``,
    continuously in phase across reads and across response changes.

    The mesh phase s [cycles] advances by ``mesh_hz / sample_rate_hz`` per sample; sample
    ``j`` is the response at phase ``s_j mod period_cycles``, evaluated by trigonometric
    (Fourier) interpolation of the period, keeping only harmonics below the Nyquist
    frequency (so tiling never aliases). :meth:`set_response` switches to a new response
    (e.g. a new speed) at the next sample without a phase jump.

    Parameters
    ----------
    sample_rate_hz : float
        Sample rate of the tiled signal [Hz].
    response : PeriodicResponse, optional
        The first response (else :meth:`set_response` before reading).
    """

    def __init__(self, sample_rate_hz: float, response: PeriodicResponse | None = None):
        self.sample_rate_hz = float(sample_rate_hz)
        self.channels: tuple[str, ...] = ()
        self.response: PeriodicResponse | None = None
        self._phase = 0.0
        self._coef = None
        self._orders = None
        if response is not None:
            self.set_response(response)

    def set_response(self, response: PeriodicResponse) -> None:
        """Switch to a new response at the next sample, without a phase jump.

        Parameters
        ----------
        response : PeriodicResponse
            The response; its channels must be the previous one's.

        Raises
        ------
        SourceError
            For a response without samples, with other channels, or no mesh frequency.
        """
        x = np.asarray(response.samples, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] < 1:
            raise SourceError(f'a periodic response needs (channels, samples), got {x.shape}')
        if self.channels and tuple(response.channels) != self.channels:
            raise SourceError('the channels of a periodic response cannot change')
        if not (response.mesh_hz > 0 and response.period_cycles > 0):
            raise SourceError('a periodic response needs mesh_hz > 0 and period_cycles > 0')
        self.channels = tuple(response.channels)
        n = x.shape[1]
        coef = np.fft.rfft(x, axis=1) / n
        orders = np.arange(coef.shape[1])  # harmonic k of the period
        freq = orders / response.period_s
        weight = np.where(orders == 0, 1.0, 2.0)
        if n % 2 == 0 and coef.shape[1] > 1:
            weight[-1] = 1.0  # the Nyquist term of the period is real
        keep = freq < 0.5 * self.sample_rate_hz
        self._coef = coef[:, keep] * weight[keep]
        self._orders = orders[keep]
        if self.response is not None:
            # continue in phase: same fraction of a mesh cycle
            self._phase = self._phase % 1.0
        self.response = response
        self._phase = self._phase % response.period_cycles

    def read(self, n_samples: int) -> SourceChunk:
        """The next samples of the tiled response.

        Parameters
        ----------
        n_samples : int
            Samples per channel.

        Returns
        -------
        SourceChunk
            Mesh deflections [m] and the speed the response was computed for [rad/s].

        Raises
        ------
        SourceError
            Before a response is set.
        """
        r = self.response
        if r is None:
            raise SourceError('no periodic response set yet')
        step = r.mesh_hz / self.sample_rate_hz
        s = self._phase + step * np.arange(int(n_samples))
        self._phase = (self._phase + step * int(n_samples)) % r.period_cycles
        theta = TWO_PI * np.outer(self._orders, (s % r.period_cycles) / r.period_cycles)
        out = self._coef.real @ np.cos(theta) - self._coef.imag @ np.sin(theta)
        return SourceChunk(out, r.speed_rad_s)

    def close(self) -> None:
        """Nothing to release."""
