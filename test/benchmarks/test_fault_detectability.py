"""``benchmarks/fault_detectability.py``: the sensor noise it measures the signatures against
is the labelled run's own, and reading it costs no second reference run of the rig."""

from __future__ import annotations

import numpy as np
import pytest
from benchmark_modules import load_benchmark

from planetary_monitor.sources import virtual_rig

fd = load_benchmark('fault_detectability')
de = fd.de


@pytest.mark.parametrize('variant', ['steady', 'ramp', 'load step'])
def test_rig_noise_is_the_labelled_runs_and_shares_its_reference_run(monkeypatch, variant):
    monkeypatch.setattr(virtual_rig, '_REFERENCE_CACHE', {})
    case = de.Case(3, 'sun', 0.2, 1500.0, 20.0, variant)
    # the labelled rig, built as detection_eval.case_streams / rig_stream build it
    profile = (
        f'ramp:{0.8 * case.speed_rpm:g}:{case.speed_rpm:g}:{de.STEP_S + de.SETTLE_S:g}'
        if variant == 'ramp'
        else f'constant:{case.speed_rpm:g}'
    )
    labelled = de.VirtualRig(
        de.load_gearset('dong2021'),
        profile,
        de.FS,
        ('accel_x',),
        noise_m_s2=0.0,
        fault=f'sun:0.2@{de.ONSET_S + de.SETTLE_S:g}',
        seed=2 * case.seed_offset + 2,
        conditions=de.conditions(case, variant == 'load step'),
    )
    assert len(virtual_rig._REFERENCE_CACHE) == 1
    noise = fd.rig_noise_m_s2(case)
    assert len(virtual_rig._REFERENCE_CACHE) == 1  # the same reference run, not a second one
    assert noise > 0.0
    np.testing.assert_array_equal(noise, labelled.snr_noise_m_s2[0])
