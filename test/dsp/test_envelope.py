"""Envelope spectrum of an amplitude-modulated mesh tone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetary_monitor.dsp.envelope import envelope, envelope_spectrum
from planetary_monitor.dsp.indicators import peak_near
from planetary_monitor.dsp.tsa import TSAError

FS = 10_240.0
T = np.arange(int(8 * FS)) / FS


def test_envelope_of_an_am_tone_is_its_modulation():
    x = 0.8 * (1 + 0.3 * np.cos(2 * math.pi * 15 * T)) * np.cos(2 * math.pi * 360 * T)
    e = envelope(x, FS, 360.0, 60.0)
    inner = slice(2000, -2000)
    np.testing.assert_allclose(
        e[inner], (0.8 * (1 + 0.3 * np.cos(2 * math.pi * 15 * T)))[inner], atol=2e-3
    )


def test_envelope_spectrum_line_reads_a_times_m():
    # A (1 + m cos 2 pi f_a t) cos 2 pi f_c t -> a line of amplitude A m at f_a
    x = 0.8 * (1 + 0.3 * np.cos(2 * math.pi * 15 * T)) * np.cos(2 * math.pi * 360 * T)
    x += 0.01 * np.random.default_rng(0).standard_normal(T.size)
    spec = envelope_spectrum(x, FS, 360.0, 60.0)
    p = peak_near(spec, 15.0)
    assert p.frequency == pytest.approx(15.0, abs=0.01)
    assert p.amplitude == pytest.approx(0.8 * 0.3, rel=0.01)
    # nothing at a frequency that does not modulate the band
    assert peak_near(spec, 23.0).amplitude < 0.01 * p.amplitude


def test_a_band_outside_the_record_is_one_clear_error():
    with pytest.raises(TSAError, match='must lie within'):
        envelope(np.zeros(T.size), FS, 5000.0, 300.0)
