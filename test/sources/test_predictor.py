"""The simulator's core (ROS-free): ``MeshPredictor`` follows the speed, computes on its
worker, caches per speed bin, retries failed bins, and reports its status."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from planetary_monitor.sources.prediction import PeriodicResponse, mesh_channels
from planetary_monitor.sources.predictor import MeshPredictor
from planetary_monitor.status import Level
from planetary_monitor.units import rad_s_to_rpm, rpm_to_rad_s

FS = 5120.0
NAME = 'planetary_monitor: simulator'


def response(rpm):
    s = np.arange(32) / 32
    samples = np.vstack([2e-5 + 1e-6 * np.cos(2 * np.pi * s) * (1 + i) for i in range(6)])
    return PeriodicResponse(mesh_channels(3), samples, 1.0, 0.24 * rpm, rpm_to_rad_s(rpm))


class Compute:
    """Records its calls and the threads they run on; fails above ``fail_above`` rpm."""

    def __init__(self, fail_above=1e9):
        self.calls, self.threads, self.fail_above = [], [], fail_above

    def __call__(self, model, rpm):
        self.calls.append(rpm)
        self.threads.append(threading.current_thread().name)
        if rpm > self.fail_above:
            raise FloatingPointError(f'diverged\nat {rpm:g} rpm')
        return response(rpm)


@pytest.fixture
def make():
    made = []

    def make(compute, **settings):
        kw = dict(
            tolerance_rpm=20.0,
            min_speed_rpm=60.0,
            max_speed_rpm=30000.0,
            retry_after_s=30.0,
            cache_size=4,
        )
        kw.update(settings)
        errors = []
        p = MeshPredictor(compute, object(), FS, 512, log_error=errors.append, **kw)
        p.errors = errors
        made.append(p)
        return p

    yield make
    for p in made:
        p.close()


def settle(predictor, now=1.0, timeout=5.0):
    """Poll until no computation is pending; the blocks of the last poll."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        blocks = predictor.poll(now)
        if predictor._future is None:
            return blocks
        time.sleep(0.005)
    raise AssertionError('the computation did not finish')


def served(predictor):
    return round(float(rad_s_to_rpm(predictor.response.speed_rad_s)), 6)


def test_follows_the_speed_with_a_cache_per_bin(make):
    compute = Compute()
    p = make(compute)
    assert p.poll(1.0) == [] and p.status(NAME, 'rig').level == Level.STALE
    p.set_speed(1500.0)
    assert p.status(NAME, 'rig').level in (Level.WARN, Level.OK)  # computing, or done
    settle(p)
    assert compute.calls == [1500.0] and compute.threads[0] == 'predictor.steady_state'
    assert compute.threads[0] != threading.current_thread().name
    assert served(p) == 1500.0
    blocks = p.poll(1.5)
    assert blocks and blocks[-1].n_samples == 512 and blocks[-1].sample_rate_hz == FS
    p.set_speed(-1510.0)  # the magnitude, within the tolerance: no computation
    settle(p)
    p.set_speed(1600.0)
    settle(p)
    p.set_speed(1500.0)  # cached
    settle(p)
    assert compute.calls == [1500.0, 1600.0] and served(p) == 1500.0
    assert p.computations == 2
    status = p.status(NAME, 'rig')
    assert (status.level, status.hardware_id) == (Level.OK, 'rig')
    assert status.message == 'serving the prediction for 1500 rpm'
    assert dict(status.values)['computations'] == '2'


def test_below_min_speed_nothing_is_computed(make):
    compute = Compute()
    p = make(compute, min_speed_rpm=100.0)
    p.set_speed(50.0)
    settle(p)
    assert compute.calls == [] and p.response is None


def test_an_implausible_speed_is_an_error_and_the_prediction_stays(make):
    p = make(Compute())
    p.set_speed(1500.0)
    settle(p)
    p.set_speed(1e6)
    settle(p)
    status = p.status(NAME, 'rig')
    assert status.level == Level.ERROR
    assert 'implausible input speed 1e+06 rpm rejected (max_speed_rpm 30000)' in status.message
    assert status.message.endswith('serving the prediction for 1500 rpm')
    assert served(p) == 1500.0 and len(p.errors) == 1


def test_a_failed_bin_is_an_error_and_retried_after_retry_after_s(make, monkeypatch):
    compute = Compute(fail_above=2000.0)
    p = make(compute, retry_after_s=0.2)
    p.set_speed(2500.0)
    settle(p)
    status = p.status(NAME, 'rig')
    assert status.level == Level.ERROR and p.response is None
    assert 'steady-state computation failed at 2500 rpm: FloatingPointError: diverged at' in (
        status.message
    )  # one line in the status; the log keeps the text
    assert 'diverged\nat' in p.errors[0]
    settle(p)
    assert compute.calls == [2500.0]  # not retried at once
    time.sleep(0.25)
    settle(p)
    assert compute.calls == [2500.0, 2500.0]
    p.ERROR_HOLD_S = 0.0
    assert p.status(NAME, 'rig').level == Level.STALE  # no prediction, no recent error


def test_configure_changes_the_bins(make):
    compute = Compute()
    p = make(compute)
    p.set_speed(1500.0)
    settle(p)
    p.configure(tolerance_rpm=5.0)  # 1500 still served within 5 rpm: nothing to compute
    p.set_speed(1510.0)  # beyond the new tolerance
    settle(p)
    assert compute.calls == [1500.0, 1510.0] and p.tolerance_rpm == 5.0
    with pytest.raises(TypeError, match='cache_size'):
        p.configure(cache_size=2)


def test_the_cache_keeps_the_most_recent(make):
    compute = Compute()
    p = make(compute, cache_size=2)
    for rpm in (1000.0, 1200.0, 1400.0, 1000.0):  # 1000 dropped when 1400 came
        p.set_speed(rpm)
        settle(p)
    assert compute.calls == [1000.0, 1200.0, 1400.0, 1000.0]
