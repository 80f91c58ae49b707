"""The predicted mesh response the simulator publishes (ROS-free).

The steady-state periodic mesh deflections of the nonlinear model at one speed
(:func:`planetary_monitor.steady_state.steady_state`), as one period of a
:class:`~planetary_monitor.sources.PeriodicResponse` that a
:class:`~planetary_monitor.sources.PeriodicResponseSource` tiles on the time axis,
continuously in phase. Used by ``simulator_node`` and by the bundled-bag generator.
"""
from __future__ import annotations

from typing import Any

from .kinematics import kinematics
from .sources import PeriodicResponse
from .wire_format import rpm_to_rad_s

__all__ = ['mesh_channels', 'compute_response', 'response_from_steady_state']


def mesh_channels(n_planets: int) -> tuple[str, ...]:
    """``sun_planet_1..N, ring_planet_1..N``."""
    return (tuple(f'sun_planet_{i + 1}' for i in range(n_planets))
            + tuple(f'ring_planet_{i + 1}' for i in range(n_planets)))


def compute_response(model, speed_rpm: float, **options: Any) -> PeriodicResponse:
    """The steady-state periodic mesh deflections [m] of ``model`` at ``speed_rpm``.

    Adapter between :func:`planetary_monitor.steady_state.steady_state` (``options``:
    ``transient_periods``, ``kept_periods``, ``samples_per_period``) and the node: the last
    period of the kept window of every sun-planet and ring-planet mesh deflection
    (``SteadyState.mesh_deflection_m``; a response that is not periodic contributes its
    whole kept window), laid on the time axis with the kinematic mesh frequency (the
    physical f_m, whatever the model's excitation convention).
    """
    from planetary_monitor.steady_state import steady_state  # noqa: PLC0415 - heavy, lazy
    return response_from_steady_state(model, steady_state(model, speed_rpm, **options))


def response_from_steady_state(model, st) -> PeriodicResponse:
    """:class:`PeriodicResponse` of one period of a ``SteadyState``."""
    import numpy as np
    sp = np.atleast_2d(np.asarray(st.mesh_deflection_m['sun_planet'], dtype=float))
    rp = np.atleast_2d(np.asarray(st.mesh_deflection_m['ring_planet'], dtype=float))
    samples = np.vstack((sp, rp))
    spp = st.samples_per_period
    if spp < 1 or samples.shape[1] < spp:
        raise ValueError('the steady state has no sampled time history (samples_per_period 0)')
    period = int(st.period) if st.period else int(st.kept_periods)
    period = min(period, samples.shape[1] // spp)
    one = samples[:, samples.shape[1] - period * spp:]
    mesh_hz = kinematics(model.gearset, st.speed).mesh_hz
    return PeriodicResponse(mesh_channels(sp.shape[0]), one, float(period), mesh_hz,
                            float(rpm_to_rad_s(st.speed)))
